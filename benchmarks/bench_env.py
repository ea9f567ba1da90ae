"""Benchmark of ParachuteDescent-v0: env steps per second over whole episodes.

Run:  python benchmarks/bench_env.py [--episodes 5] [--json]

Prints the steps per second of ``env.step`` with random actions on one core, averaged over
whole 30 s episodes (300 steps), for each available aerodynamic mode: the best of three
repeats, as the machine's timings vary from run to run. The vortex modes (fast, paper) are
not available yet; the script says so.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from parachute_env.envs import ParachuteDescentEnv


def steps_per_second(episodes, **kwargs):
    env = ParachuteDescentEnv(**kwargs)
    env.reset(seed=0)
    env.step(np.zeros(2))  # compile
    rng = np.random.default_rng(0)
    steps, elapsed = 0, 0.0
    for k in range(episodes):
        env.reset(seed=k)
        done = False
        t = time.perf_counter()
        while not done:
            *_, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 2))
            steps += 1
            done = terminated or truncated
        elapsed += time.perf_counter() - t
    return steps / elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="end with a JSON line")
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    rates = {}
    for scenario in ("paper1", "random"):
        rate = max(steps_per_second(args.episodes, scenario=scenario, aero="lumped")
                   for _ in range(3))
        rates[f"lumped/{scenario}"] = rate
        print(f"lumped, {scenario:7s}: {rate:8.0f} steps/s")
    print("vortex/fast, vortex/paper: not available yet (the vortex coupling is pending)")
    if args.json:
        print(json.dumps(rates))


if __name__ == "__main__":
    main()
