"""Step-size dependence of the coupled simulation: paper simulations 1 and 2 at several steps.

Run:  python benchmarks/step_size.py [--aero vortex|lumped] [--steps 0.1 0.05 0.025 0.0125]
                                     [--seeds 0 1]

For each simulation (1 over 60 s, 2 over 45 s), step and seed of the vortex method's random
walk, prints over the last 20 s: the peak |pitch| and the RMS pitch (deg), the descent speed
(m/s) and the mean 3D C_D, or the time and reason of a failure. docs/model.md (sections 7
and 10) quotes its output. About 1 minute in vortex mode on one core.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from parachute_env import ParachuteError
from parachute_env.simulator import Simulator


def run(sim_no, dt, seconds, aero="vortex", aero_options=None):
    """One run: the figures of its last 20 s as a line, or its failure."""
    sim = Simulator.paper(sim_no, aero=aero, aero_options=aero_options)
    n = round(seconds / dt)
    t = dt * np.arange(1, n + 1)
    pitch, vy, cd = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        try:
            st = sim.step(dt)
        except ParachuteError as exc:
            return f"failed at {sim.time:.2f} s: {str(exc)[:70]}"
        pitch[k], vy[k], cd[k] = np.degrees(st.pitch), st.canopy_velocity[1], st.drag_coefficient
    late = t > seconds - 20.0
    return (f"peak |pitch| {np.abs(pitch[late]).max():6.3f}  RMS pitch "
            f"{np.sqrt(np.mean(pitch[late] ** 2)):6.3f} deg  descent {-vy[late].mean():6.3f} m/s"
            f"  C_D {cd[late].mean():6.3f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aero", default="vortex")
    parser.add_argument("--steps", type=float, nargs="+", default=[0.1, 0.05, 0.025, 0.0125])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    args = parser.parse_args()
    for sim_no, seconds in ((1, 60.0), (2, 45.0)):
        for dt in args.steps:
            for seed in args.seeds:
                start = time.perf_counter()
                options = {"seed": seed} if args.aero == "vortex" else None
                result = run(sim_no, dt, seconds, args.aero, options)
                print(f"simulation {sim_no}, dt {dt:6.4f} s, seed {seed}: {result}  "
                      f"[{time.perf_counter() - start:.0f} s]", flush=True)


if __name__ == "__main__":
    main()
