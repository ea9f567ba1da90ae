"""Benchmark of PPO on Ray RLlib over ParachuteDescent-v0: env steps sampled per second.

Run:  python benchmarks/bench_rllib.py [--iterations 3] [--json]   (the distributed extra)

For 1 and 2 env runners (one numba thread each, on a local Ray), lumped and vortex/fast
mode (random scenario, 30 s episodes), it builds the algorithm, runs ``--iterations``
training iterations of 2048 env steps and prints the env steps sampled per second of
training (sampling and the PPO update together, the first iteration excluded: it holds
the numba compilation in each runner). The machine's timings vary by 30 % with host load.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time

from agents.rllib import algorithm_config, load_hyperparams, scaled_env


def rate(runners: int, env_kwargs: dict, iterations: int) -> float:
    import ray
    from ray.tune.registry import register_env

    from parachute_env import ENV_ID

    ray.init(num_cpus=max(2, runners + 1), include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"NUMBA_NUM_THREADS": "1",
                                       "PARACHUTE_ENV_BLAS_THREADS": "1"}})
    register_env(ENV_ID, scaled_env)
    config = load_hyperparams(num_env_runners=runners, env_kwargs=env_kwargs,
                              rollout_fragment_length=2048 // runners,
                              train_batch_size_per_learner=2048)
    algo = algorithm_config(config, 0).build_algo()
    try:
        first = algo.train()
        t0, s0 = time.perf_counter(), first["num_env_steps_sampled_lifetime"]
        for _ in range(iterations):
            last = algo.train()
        return (last["num_env_steps_sampled_lifetime"] - s0) / (time.perf_counter() - t0)
    finally:
        algo.stop()
        ray.shutdown()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    os.environ.setdefault("RAY_TMPDIR", tempfile.gettempdir())
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    out = {}
    for mode, kwargs in (("lumped", {"aero": "lumped"}), ("vortex/fast", {})):
        for runners in (1, 2):
            r = rate(runners, kwargs, args.iterations)
            out[f"{mode}/{runners}"] = r
            print(f"{mode:11s}, {runners} env runner(s): {r:7.0f} env steps/s", flush=True)
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
