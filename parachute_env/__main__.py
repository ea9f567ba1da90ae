"""Run one of the paper's simulations and print a table.

    python -m parachute_env [--scenario 1|2] [--seconds 30] [--dt 0.1] [--every 1.0]
                            [--aero lumped|vortex]

The lumped mode (default here) is the paper's run without fluid-structure interaction
(C_D = 1.5, Eq. 17); the vortex mode couples the 2D vortex method (Sec. IV) and adds the 3D
C_D and the vortex count to the table.
"""

from __future__ import annotations

import argparse
import math

from .simulator import Simulator


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m parachute_env", description=__doc__)
    parser.add_argument("--scenario", type=int, choices=(1, 2), default=1,
                        help="the paper's simulation (default 1)")
    parser.add_argument("--seconds", type=float, default=30.0, help="simulated time, s")
    parser.add_argument("--dt", type=float, default=0.1, help="macro step, s")
    parser.add_argument("--every", type=float, default=1.0, help="print interval, s")
    parser.add_argument("--aero", choices=("lumped", "vortex"), default="lumped")
    args = parser.parse_args(argv)
    for name in ("seconds", "dt", "every"):
        value = getattr(args, name)
        if not (math.isfinite(value) and value > 0.0):
            parser.error(f"--{name} must be a finite number > 0 (got {value})")
    sim = Simulator.paper(args.scenario, aero=args.aero)
    vortex = args.aero == "vortex"
    what = ("vortex method" if vortex
            else f"lumped drag (C_D = {sim.params.drag_coefficient})")
    print(f"paper simulation {args.scenario}, {what}")
    print(f"{'t (s)':>6} {'pitch (deg)':>11} {'u_p (m/s)':>10} {'v_p (m/s)':>10} "
          f"{'cargo x-X (m)':>13} {'cargo y-Y (m)':>13} {'T1 (N)':>9} {'T2 (N)':>9} "
          f"{'A_h (m^2)':>9}" + (f" {'C_D':>7} {'vortices':>8}" if vortex else ""))
    steps = round(args.seconds / args.dt)
    every = max(1, round(args.every / args.dt))
    st = sim.state
    for i in range(steps + 1):
        if i % every == 0:
            rel = st.cargo_position - st.canopy_position
            print(f"{st.time:6.1f} {math.degrees(st.pitch):11.3f} {st.canopy_velocity[0]:10.3f} "
                  f"{st.canopy_velocity[1]:10.3f} {rel[0]:13.3f} {rel[1]:13.3f} "
                  f"{st.tension[0]:9.1f} {st.tension[1]:9.1f} {st.projected_area:9.1f}"
                  + (f" {st.drag_coefficient:7.3f} {st.aero.get('n_vortices', 0):8d}"
                     if vortex else ""))
        if i < steps:
            st = sim.step(args.dt)


if __name__ == "__main__":
    main()
