"""PPO on Ray RLlib over ParachuteDescent-v0: training that scales past one machine.

Run:  python train.py --backend rllib [--address auto|HOST:PORT] [--env-runners K]
                      [--threads-per-runner T] [--timesteps N] [--seed S]
                      [--env-kwargs key=value ...] [--out DIR] [--eval-episodes E]

Needs the ``distributed`` extra (``pip install -e ".[distributed]"``). Without
``--address`` it starts a local Ray instance; with it, it joins a running cluster
(``ray start --head`` on one node, ``ray start --address HEAD:6379`` on the others; README
"Training on a Ray cluster"). The env is registered in Ray's registry under its Gymnasium
id; each env runner builds it with ``gymnasium.make`` from the run's ``env_kwargs``, its
observations scaled by their bounds into [-1, 1] (:func:`scaled_env`), and runs with
``--threads-per-runner`` numba threads (default 1, so K runners use K cores) and one BLAS
thread.

Hyperparameters come from ``agents/hyperparams/ppo_rllib.yml`` (keyed by env id). The run
folder (default ``runs/rllib_ppo_<seed>``) keeps ``config.yml`` (resolved config, seed,
command line, ``backend: rllib``), ``progress.csv`` (per training iteration: env steps,
mean episode return, seconds, env steps per second), ``checkpoints/iter_NNNN`` and the final
``checkpoint/``. ``python -m agents.evaluate --policy RUN_DIR`` evaluates it with the same
table as the SB3 runs (:class:`RLlibPolicy`).
"""

from __future__ import annotations

import csv
import os
import sys
import time

import numpy as np
import yaml

from parachute_env import ENV_ID
from parachute_env.errors import SimulationError

__all__ = ["HYPERPARAMS", "RLlibPolicy", "algorithm_config", "load_hyperparams", "scaled_env",
           "train"]

HYPERPARAMS = os.path.join(os.path.dirname(__file__), "hyperparams", "ppo_rllib.yml")
# the YAML keys that set up the run; the others go to PPOConfig.training
RUN_KEYS = ("env_kwargs", "n_timesteps", "num_env_runners", "rollout_fragment_length",
            "checkpoint_freq", "fcnet_hiddens")


def load_hyperparams(env_id: str = ENV_ID, path: str = HYPERPARAMS, **overrides) -> dict:
    """The YAML entry for ``env_id`` in ``ppo_rllib.yml``, with overrides
    (:func:`agents.ppo.load_hyperparams`: ``env_kwargs`` merged, None ignored)."""
    from .ppo import load_hyperparams as load

    return load(env_id, path, **overrides)


def observation_scale() -> np.ndarray:
    """The observations' scale: the larger bound of each entry in magnitude."""
    from parachute_env.envs.descent import OBSERVATION_BOUNDS

    return np.array([max(abs(b[2]), abs(b[3])) for b in OBSERVATION_BOUNDS], dtype=np.float32)


def scaled_env(env_config: dict):
    """ParachuteDescent-v0 built with ``env_config`` as its keyword arguments, observations
    divided by :func:`observation_scale` (into [-1, 1]). The creator Ray's registry calls on
    every env runner."""
    import gymnasium as gym
    from gymnasium.wrappers import TransformObservation

    import parachute_env  # noqa: F401  (registers the env in this worker)

    env = gym.make(ENV_ID, **dict(env_config))
    scale = observation_scale()
    space = gym.spaces.Box(env.observation_space.low / scale,
                           env.observation_space.high / scale, dtype=np.float32)
    return TransformObservation(env, lambda obs: (obs / scale).astype(np.float32), space)


def algorithm_config(config: dict, seed: int):
    """RLlib's PPOConfig for ``config`` (from :func:`load_hyperparams`) and ``seed``."""
    from ray.rllib.algorithms.ppo import PPOConfig

    training = {k: v for k, v in config.items() if k not in RUN_KEYS}
    return (PPOConfig()
            .environment(ENV_ID, env_config=dict(config["env_kwargs"]))
            .env_runners(num_env_runners=int(config["num_env_runners"]),
                         rollout_fragment_length=int(config["rollout_fragment_length"]))
            .training(**training)
            .rl_module(model_config={"fcnet_hiddens": list(config["fcnet_hiddens"])})
            .debugging(seed=seed))


def train(config: dict, seed: int, run_dir: str, address: str | None = None,
          threads_per_runner: int = 1, log=print) -> str:
    """Train PPO on RLlib with ``config`` (from :func:`load_hyperparams`) and write the run
    folder; returns the final checkpoint's path. Starts a local Ray unless ``address`` names
    a cluster ("auto": the one this node belongs to)."""
    import ray
    from ray.tune.registry import register_env

    os.makedirs(run_dir, exist_ok=True)
    with open(os.path.join(run_dir, "config.yml"), "w") as f:
        yaml.safe_dump({**config, "backend": "rllib", "env_id": ENV_ID, "seed": seed,
                        "address": address, "threads_per_runner": threads_per_runner,
                        "command": " ".join(sys.argv)}, f, sort_keys=False)
    # threads per env runner: numba's parallel kernels and BLAS, in every Ray worker
    env_vars = {"NUMBA_NUM_THREADS": str(threads_per_runner), "PARACHUTE_ENV_BLAS_THREADS": "1"}
    started = not ray.is_initialized()
    if started:
        kwargs = {"address": address} if address else {"num_cpus": max(
            2, int(config["num_env_runners"]) + 1)}
        ray.init(runtime_env={"env_vars": env_vars}, include_dashboard=False,
                 log_to_driver=False, **kwargs)
    register_env(ENV_ID, scaled_env)
    algo = algorithm_config(config, seed).build_algo()
    total = int(config["n_timesteps"])
    every = int(config.get("checkpoint_freq", 10))
    path = os.path.join(run_dir, "progress.csv")
    steps, iteration, t0 = 0, 0, time.perf_counter()
    try:
        with open(path, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["iteration", "env_steps", "episode_return_mean", "seconds",
                             "env_steps_per_second"])
            while steps < total:
                result = algo.train()
                iteration += 1
                if "num_env_steps_sampled_lifetime" not in result:
                    raise SimulationError("RLlib's training result has no "
                                          "num_env_steps_sampled_lifetime: the steps cannot "
                                          "be counted (another RLlib API?)")
                before, steps = steps, int(result["num_env_steps_sampled_lifetime"])
                if steps <= before:
                    raise SimulationError(f"RLlib iteration {iteration} sampled no "
                                          f"environment steps ({steps} in all)")
                ret = result.get("env_runners", {}).get("episode_return_mean", float("nan"))
                elapsed = time.perf_counter() - t0
                writer.writerow([iteration, steps, ret, f"{elapsed:.3f}",
                                 f"{steps / elapsed:.1f}"])
                f.flush()
                log(f"iteration {iteration}: {steps} env steps, mean return {ret}, "
                    f"{steps / elapsed:.0f} env steps/s")
                if every > 0 and iteration % every == 0:
                    algo.save(os.path.abspath(os.path.join(run_dir, "checkpoints",
                                                           f"iter_{iteration:04d}")))
        final = os.path.abspath(os.path.join(run_dir, "checkpoint"))
        algo.save(final)
    finally:
        algo.stop()
        if started:
            ray.shutdown()
    return final


class RLlibPolicy:
    """A trained RLlib PPO policy as a controller: ``predict(obs)`` returns the mean action
    (deterministic) of the checkpoint's RL module for a raw env observation (scaled here as
    in training). ``path``: a run folder (its ``checkpoint/``) or a checkpoint."""

    def __init__(self, path: str):
        from ray.rllib.core.rl_module.rl_module import RLModule

        checkpoint = os.path.join(path, "checkpoint") if os.path.isfile(
            os.path.join(path, "config.yml")) else path
        module_dir = os.path.join(checkpoint, "learner_group", "learner", "rl_module",
                                  "default_policy")
        self.module = RLModule.from_checkpoint(os.path.abspath(module_dir))
        self.scale = observation_scale()

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        import torch

        obs = np.asarray(observation, dtype=np.float32) / self.scale
        with torch.no_grad():
            out = self.module.forward_inference({"obs": torch.as_tensor(obs[None])})
        logits = out["action_dist_inputs"][0].numpy()
        mean = logits[: logits.size // 2]  # a diagonal Gaussian: means, then log-stds
        return np.clip(mean, -1.0, 1.0).astype(np.float32), state
