"""Step-size dependence of the coupled simulation: paper simulations 1 and 2 at several steps.

Run:  python benchmarks/step_size.py [--aero vortex|lumped] [--steps 0.1 0.05 0.025 0.0125]
                                     [--seeds 0 1] [--seconds 60 45] [--window 20]

For each simulation (1 over 60 s, 2 over 45 s: ``--seconds``), step and seed of the vortex
method's random walk, prints over the last 20 s (``--window``): the peak |pitch| and the RMS
pitch (deg), the descent speed (m/s) and the mean 3D C_D, or the time and reason of a
failure, and with several seeds their mean over the seeds (with their standard errors).
docs/model.md (sections 7 and 10) quotes its output. About 1 minute in vortex mode on one
core with two seeds.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from parachute_env import ParachuteError
from parachute_env.simulator import Simulator

FIGURES = ("peak_pitch", "rms_pitch", "descent", "cd")


def figures(sim_no, dt, seconds, aero="vortex", aero_options=None, window=20.0):
    """One run's figures over its last ``window`` seconds (a dict of FIGURES: peak |pitch|
    and RMS pitch in deg, descent speed in m/s, mean 3D C_D), or its failure (a str)."""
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
    late = t > seconds - window
    return {"peak_pitch": np.abs(pitch[late]).max(),
            "rms_pitch": np.sqrt(np.mean(pitch[late] ** 2)),
            "descent": -vy[late].mean(), "cd": cd[late].mean()}


def line(f):
    """The figures of :func:`figures` as a line (or the failure)."""
    if isinstance(f, str):
        return f
    return (f"peak |pitch| {f['peak_pitch']:6.3f}  RMS pitch {f['rms_pitch']:6.3f} deg  "
            f"descent {f['descent']:6.3f} m/s  C_D {f['cd']:6.3f}")


def mean_line(runs, errors=False):
    """The mean over seeds of the runs that did not fail, with the failures counted; with
    ``errors``, the standard errors of the mean peak and RMS pitch (deg) too."""
    ok = [f for f in runs if not isinstance(f, str)]
    if not ok:
        return f"all {len(runs)} failed"
    mean = {k: float(np.mean([f[k] for f in ok])) for k in FIGURES}
    text = line(mean) + f"  ({len(ok)} seeds, {len(runs) - len(ok)} failed)"
    if errors and len(ok) > 1:
        se = {k: float(np.std([f[k] for f in ok], ddof=1) / np.sqrt(len(ok)))
              for k in ("peak_pitch", "rms_pitch")}
        text += f"  standard errors: peak {se['peak_pitch']:.2f}, RMS {se['rms_pitch']:.2f} deg"
    return text


def run(sim_no, dt, seconds, aero="vortex", aero_options=None):
    """One run: the figures of its last 20 s as a line, or its failure."""
    return line(figures(sim_no, dt, seconds, aero, aero_options))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aero", default="vortex")
    parser.add_argument("--steps", type=float, nargs="+", default=[0.1, 0.05, 0.025, 0.0125])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--seconds", type=float, nargs=2, default=[60.0, 45.0])
    parser.add_argument("--window", type=float, default=20.0)
    args = parser.parse_args()
    for sim_no, seconds in zip((1, 2), args.seconds, strict=True):
        for dt in args.steps:
            runs = []
            for seed in args.seeds:
                start = time.perf_counter()
                options = {"seed": seed} if args.aero == "vortex" else None
                runs.append(figures(sim_no, dt, seconds, args.aero, options, args.window))
                print(f"simulation {sim_no}, dt {dt:6.4f} s, seed {seed}: {line(runs[-1])}  "
                      f"[{time.perf_counter() - start:.0f} s]", flush=True)
            if len(args.seeds) > 1:
                print(f"simulation {sim_no}, dt {dt:6.4f} s, mean  : "
                      f"{mean_line(runs, errors=True)}")


if __name__ == "__main__":
    main()
