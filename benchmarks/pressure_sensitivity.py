"""How the vortex coupling's step depends on the rod's geometry: why the shape and the flow
are not iterated within a step (docs/model.md, section 10).

Run:  python benchmarks/pressure_sensitivity.py [--simulation 2] [--times 5 20 40] [--seed 0]

At each time (s) of paper simulation 1 or 2 (vortex mode, dt 0.1 s, default filters), at
the first step after it in which the flow steps, the step is redone
(``VortexAero.revise``, ``revisable = True``) around the same shape and around shapes bent
by eps (a displacement of eps (x / a)^2 m normal to the rod's chord, a the rim's half-width)
for eps = 1e-9 to 1e-1 m. Prints the relative change of the step's raw 2D pressure jump,
of its 2D force, and of the pressure handed to the rod (after the filters). Then, from the
same state, the iteration of shape and pressure that an implicit step would need (the shape
solved with the flow's unfiltered pressure, the flow redone around it, Aitken's
relaxation): the largest node displacement (m) and the pressure's relative residual per
iteration. Takes a few seconds.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from parachute_env import ParachuteError
from parachute_env.physics.canopy import CanopyShape
from parachute_env.simulator import Simulator

EPS = (0.0, 1e-9, 1e-6, 1e-3, 1e-1)


def bent(shape, eps, density):
    """``shape`` with a displacement eps (x / a)^2 (m) along the body's y axis."""
    h1, h2 = shape.half1.copy(), shape.half2.copy()
    for h in (h1, h2):
        h[:, 1] += eps * (h[:, 0] / h[-1, 0]) ** 2
    return CanopyShape(h1, h2, density)


def relative(a, b):
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--simulation", type=int, default=2)
    parser.add_argument("--times", type=float, nargs="+", default=[5.0, 20.0, 40.0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--iterations", type=int, default=12)
    args = parser.parse_args()
    sim = Simulator.paper(args.simulation, aero="vortex", aero_options={"seed": args.seed})
    aero = sim.aero
    aero.revisable = True
    density = sim.params.rod_density
    for t in args.times:
        while sim.time < t - 1e-9 or not aero.renewed:
            sim.step(0.1)
        shape = sim._shape
        base = aero.revise(sim._kinematics(shape))
        raw0, force0 = aero.last_flow_loads.pressure_jump.copy(), aero.last_flow_loads.force
        rod0 = np.concatenate(base.normal_load)
        print(f"simulation {args.simulation}, seed {args.seed}, t = {sim.time:.1f} s "
              f"({aero.flow.n_vortices} vortices):")
        for eps in EPS:
            loads = aero.revise(sim._kinematics(bent(shape, eps, density), shape))
            flow = aero.last_flow_loads
            print(f"  eps {eps:7.0e} m: raw pressure {relative(flow.pressure_jump, raw0):6.3f}"
                  f"  force {relative(flow.force, force0):6.3f}"
                  f"  rod load (filtered) {relative(np.concatenate(loads.normal_load), rod0):6.3f}")
        print("  shape-flow iteration (Aitken), per iteration: largest node move (m) / "
              "pressure residual (relative): " + iterate(sim, shape, rod0, args.iterations))


def iterate(sim, shape, start, iterations):
    """The iteration an implicit step would need, from the step's state: the rod's load r,
    starting from ``start`` (the step's filtered load); F(r), the flow's unfiltered
    pressure around the shape solved with r (the flow's step redone around that shape);
    r <- r + w (F(r) - r) with Aitken's w. The shape is solved with the cords' damping rate
    at 0.1 s into the step (the paper's cords have none). Returns the history as text; the
    step is left as it was."""
    aero = sim.aero
    filters = aero.pressure_relaxation, aero.two_step_mean
    aero.pressure_relaxation, aero.two_step_mean = 1.0, False
    y = sim._y.copy()
    loads = aero.revise(sim._kinematics(shape))
    r = start.copy()
    w, last, current, out = 0.5, None, shape, []
    try:
        for _ in range(iterations):
            f = np.concatenate(loads.normal_load)
            res = f - r
            if last is not None and np.any(res != last) and np.any(last):
                d = res - last
                w = -w * float(last @ d) / float(d @ d)
            last, r = res, r + w * res
            n = r.size // 2
            revised, _theta = sim._solve_shape(y, replace(loads, normal_load=(r[:n], r[n:])),
                                               0.1)
            out.append(f"{np.max(np.abs(revised.whole - current.whole)):.1e}/"
                       f"{np.linalg.norm(res) / np.linalg.norm(f):.1e}")
            current = revised
            loads = aero.revise(sim._kinematics(current, shape))
    except ParachuteError as exc:
        out.append(f"failed: {str(exc)[:60]}")
    aero.pressure_relaxation, aero.two_step_mean = filters
    aero.revise(sim._kinematics(shape))  # the step as it was
    return " ".join(out)


if __name__ == "__main__":
    main()
