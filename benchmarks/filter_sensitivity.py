"""Do the vortex coupling's filters set the result? Paper simulations 1 and 2 at the env's
step with the relaxation time constants halved and doubled.

Run:  python benchmarks/filter_sensitivity.py [--seconds 60 45] [--window 20] [--dt 0.1]
                                             [--seeds 0 1 ...] [--only pressure_relaxation]

The defaults are relaxation 0.5 and pressure_relaxation 0.1 per 0.1 s (time constants
0.144 s and 0.95 s); halving a time constant tau makes the fraction per 0.1 s
1 - exp(-0.1 s / (tau / 2)). ``--only`` keeps the default and that filter's cases. Prints,
over the last ``--window`` seconds of each run (default 20): the peak |pitch| and
the RMS pitch (deg), the descent speed (m/s) and the mean 3D C_D, or the failure; with
``--seeds`` (several seeds of the random walk) their means over the seeds, which tell a
filter's effect from the scatter between realizations. docs/model.md (section 10) quotes
its output.
"""

from __future__ import annotations

import argparse
import math

from step_size import figures, line, mean_line  # benchmarks/step_size.py, beside this

DEFAULT = {"relaxation": 0.5, "pressure_relaxation": 0.1}


def fraction(r, factor):
    """The fraction per 0.1 s of a filter whose time constant is ``factor`` times r's."""
    tau = -0.1 / math.log(1.0 - r)
    return 1.0 - math.exp(-0.1 / (factor * tau))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, nargs=2, default=[60.0, 45.0])
    parser.add_argument("--dt", type=float, default=0.1)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--window", type=float, default=20.0)
    parser.add_argument("--only", choices=[*DEFAULT, "two_step_mean"], default=None)
    args = parser.parse_args()
    cases = [("default", {})]
    for name in DEFAULT:
        for factor, label in ((0.5, "halved"), (2.0, "doubled")):
            if args.only in (None, name):
                cases.append((f"{name} tau {label}", {name: fraction(DEFAULT[name], factor)}))
    if args.only in (None, "two_step_mean"):
        cases.append(("no two-step mean", {"two_step_mean": False}))
    for sim_no, seconds in zip((1, 2), args.seconds, strict=True):
        for label, options in cases:
            runs = [figures(sim_no, args.dt, seconds, aero_options={**options, "seed": seed},
                            window=args.window) for seed in args.seeds]
            text = line(runs[0]) if len(runs) == 1 else mean_line(runs, errors=True)
            print(f"simulation {sim_no}, {label:28s}: {text}", flush=True)


if __name__ == "__main__":
    main()
