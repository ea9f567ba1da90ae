"""Tune the PD controller's gains by random search on ParachuteDescent-v0.

Run:  python -m agents.tune_pd [--candidates 50] [--seeds 1000 1001 1002 1003] [--scenario random]
                               [--env-kwargs aero=lumped ...]

Runs the env with its defaults (the vortex mode) unless ``--env-kwargs`` says otherwise.
Minimizes RMS pitch + RMS swing (rad) plus 1 per failed episode over the given seeds, with
gains drawn uniformly in [-10, 10]^4 from a seeded Generator. Prints the best gains: those
of the default mode are ``agents.controllers.DEFAULT_PD_GAINS``, those of
``--env-kwargs aero=lumped --candidates 80 --seeds $(seq 1000 1007)`` are ``LUMPED_PD_GAINS``.
"""

from __future__ import annotations

import argparse

import numpy as np

from parachute_env.scenarios import SCENARIOS

from .controllers import PDController
from .evaluate import run_episode
from .kwargs import check_env_kwargs, parse_kwargs


def objective(gains, scenario, seeds, env_kwargs=None) -> float:
    total = 0.0
    for seed in seeds:
        run = run_episode(PDController(gains), scenario, seed, env_kwargs)
        total += (np.sqrt(np.mean(run["pitch"] ** 2)) + np.sqrt(np.mean(run["swing"] ** 2))
                  + float(run["failed"]))
    return total / len(seeds)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m agents.tune_pd", description=__doc__)
    parser.add_argument("--candidates", type=int, default=50)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(1000, 1004)))
    parser.add_argument("--scenario", default="random", choices=SCENARIOS)
    parser.add_argument("--env-kwargs", nargs="*", default=None,
                        help="env arguments key=value, e.g. aero=lumped")
    args = parser.parse_args(argv)
    if args.candidates < 0:
        parser.error(f"--candidates must be >= 0 (got {args.candidates})")
    env_kwargs = check_env_kwargs(parser, parse_kwargs(args.env_kwargs, parser),
                                  reserved=("scenario", "render_mode"))
    rng = np.random.default_rng(0)
    best_gains = (0.0, 0.0, 0.0, 0.0)
    best = objective(best_gains, args.scenario, args.seeds, env_kwargs)
    print(f"passive: {best:.4f}")
    for k in range(args.candidates):
        gains = tuple(float(g) for g in np.round(rng.uniform(-10.0, 10.0, 4), 2))
        value = objective(gains, args.scenario, args.seeds, env_kwargs)
        if value < best:
            best, best_gains = value, gains
            print(f"{k}: {value:.4f} gains {gains}", flush=True)
    print(f"best gains {best_gains}, objective {best:.4f}")
    return best_gains, best


if __name__ == "__main__":
    main()
