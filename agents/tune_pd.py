"""Tune the PD controller's gains by random search on ParachuteDescent-v0.

Run:  python -m agents.tune_pd [--candidates 80] [--seeds 1000 ... 1007] [--scenario random]

Runs in lumped mode. Minimizes RMS pitch + RMS swing (rad) plus 1 per failed episode over
the given seeds, with
gains drawn uniformly in [-10, 10]^4 from a seeded Generator. Prints the best gains; they are
``agents.controllers.DEFAULT_PD_GAINS``.
"""

from __future__ import annotations

import argparse

import numpy as np

from .controllers import PDController
from .evaluate import run_episode


def objective(gains, scenario, seeds) -> float:
    total = 0.0
    for seed in seeds:
        # tuned in lumped mode (DEFAULT_PD_GAINS); the env's default is the vortex mode
        run = run_episode(PDController(gains), scenario, seed, {"aero": "lumped"})
        total += (np.sqrt(np.mean(run["pitch"] ** 2)) + np.sqrt(np.mean(run["swing"] ** 2))
                  + float(run["failed"]))
    return total / len(seeds)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m agents.tune_pd", description=__doc__)
    parser.add_argument("--candidates", type=int, default=80)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(1000, 1008)))
    parser.add_argument("--scenario", default="random")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    best_gains, best = (0.0, 0.0, 0.0, 0.0), objective((0, 0, 0, 0), args.scenario, args.seeds)
    print(f"passive: {best:.4f}")
    for k in range(args.candidates):
        gains = tuple(np.round(rng.uniform(-10.0, 10.0, 4), 2))
        value = objective(gains, args.scenario, args.seeds)
        if value < best:
            best, best_gains = value, gains
            print(f"{k}: {value:.4f} gains {gains}", flush=True)
    print(f"best gains {best_gains}, objective {best:.4f}")


if __name__ == "__main__":
    main()
