"""Evaluate controllers on ParachuteDescent-v0 over seeded episodes.

Run:  python -m agents.evaluate [--episodes 20] [--scenarios paper1 paper2 random]
                                [--out runs/evaluation] [--seed0 20000] [--policy RUN_DIR]
                                [--env-kwargs aero=lumped ...] [--video DIR]

The env runs with its defaults (vortex mode) unless ``--env-kwargs`` says otherwise.

Writes ``evaluation.md`` and ``evaluation.csv`` (one row per controller and scenario: mean
return, RMS pitch, RMS swing, peak |pitch| after 10 s, actuator travel, failures) and
``traces.png`` (pitch and swing against time for one seed) into the output folder. With
``--video DIR``, one episode per controller (the last scenario, the first seed) is also
recorded through Gymnasium's ``RecordVideo`` from the env's ``rgb_array`` frames, as
``DIR/<controller>-<scenario>-episode-0.mp4`` (needs moviepy: the ``video`` extra). The
seeds start at ``--seed0`` (20000), away from those used to tune the PD gains (1000-1007),
to train PPO (0, 1) and to select its checkpoints (10000 on).
"""

from __future__ import annotations

import argparse
import csv
import os

import numpy as np

from parachute_env.envs import ParachuteDescentEnv
from parachute_env.scenarios import SCENARIOS

from .controllers import PassiveController, pd_for
from .kwargs import check_env_kwargs, parse_kwargs

__all__ = ["COLUMNS", "evaluate", "load_policy", "markdown_table", "record_video",
           "run_episode"]

COLUMNS = ("controller", "scenario", "episodes", "mean_return", "rms_pitch_deg",
           "rms_swing_deg", "peak_pitch_after_10s_deg", "actuator_travel_m", "failures")


def _cell(value) -> str:
    return f"{value:.3f}" if isinstance(value, float) else str(value)


def table_row(row: dict, columns=COLUMNS, sep=" | ") -> str:
    """One row of the evaluation table (floats with three decimals)."""
    return sep.join(_cell(row[c]) for c in columns)


def markdown_table(rows, columns=COLUMNS) -> str:
    """The evaluation rows as a Markdown table."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + table_row(row, columns) + " |" for row in rows]
    return "\n".join(lines)


def run_episode(policy, scenario: str, seed: int, env_kwargs=None) -> dict:
    """One episode; returns its return, traces (time, pitch, swing, rad) and travel (m)."""
    env = ParachuteDescentEnv(scenario=scenario, **(env_kwargs or {}))
    obs, info = env.reset(seed=seed)
    total, times, pitch, swing = 0.0, [], [], []
    rest = info["rest_lengths"]
    travel = 0.0
    failed = False
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        times.append(info["time"])
        pitch.append(info["pitch"])
        swing.append(info["swing"])
        travel += float(np.abs(info["rest_lengths"] - rest).sum())
        rest = info["rest_lengths"]
        if terminated or truncated:
            failed = bool(terminated)
            break
    return {"return": total, "time": np.array(times), "pitch": np.array(pitch),
            "swing": np.array(swing), "travel": travel, "failed": failed}


def record_video(policy, name: str, scenario: str, seed: int, folder: str,
                 env_kwargs=None) -> str:
    """Record one episode of ``policy`` as an MP4 in ``folder`` (Gymnasium's RecordVideo,
    one frame at the reset and one per step, at 1 / control_dt frames per second); returns
    its path."""
    import warnings

    from gymnasium.wrappers import RecordVideo

    env = ParachuteDescentEnv(scenario=scenario, render_mode="rgb_array", **(env_kwargs or {}))
    prefix = f"{name}-{scenario}"
    with warnings.catch_warnings():
        # one folder for all controllers, each with its own file name prefix
        warnings.filterwarnings("ignore", message=".*Overwriting existing videos.*")
        env = RecordVideo(env, video_folder=folder, name_prefix=prefix,
                          episode_trigger=lambda episode: episode == 0, disable_logger=True)
    obs, _ = env.reset(seed=seed)
    done = False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
    env.close()
    return os.path.join(folder, f"{prefix}-episode-0.mp4")


def evaluate(policy, scenario: str, episodes: int, seed0: int = 20_000,
             env_kwargs=None) -> dict:
    """Metrics over ``episodes`` seeded episodes (angles in degrees, travel in m)."""
    runs = [run_episode(policy, scenario, seed0 + k, env_kwargs) for k in range(episodes)]
    pitch = np.concatenate([r["pitch"] for r in runs])
    swing = np.concatenate([r["swing"] for r in runs])
    late = [np.abs(r["pitch"][r["time"] > 10.0]) for r in runs]
    peak = max((float(x.max()) for x in late if x.size), default=float("nan"))
    return {"episodes": episodes, "mean_return": float(np.mean([r["return"] for r in runs])),
            "rms_pitch_deg": float(np.degrees(np.sqrt(np.mean(pitch**2)))),
            "rms_swing_deg": float(np.degrees(np.sqrt(np.mean(swing**2)))),
            "peak_pitch_after_10s_deg": float(np.degrees(peak)),
            "actuator_travel_m": float(np.mean([r["travel"] for r in runs])),
            "failures": int(sum(r["failed"] for r in runs))}


def load_policy(run_dir: str):
    """The trained policy of a run folder: an RLlib run (``backend: rllib`` in its
    config.yml, :class:`agents.rllib.RLlibPolicy`) or an SB3 one (:class:`agents.ppo.PPOPolicy`)."""
    import yaml

    saved = os.path.join(run_dir, "config.yml")
    if not os.path.exists(saved):
        raise FileNotFoundError(f"{run_dir} is not a run folder (no config.yml)")
    with open(saved) as f:
        backend = (yaml.safe_load(f) or {}).get("backend", "sb3")
    if backend == "rllib":
        from .rllib import RLlibPolicy

        return RLlibPolicy(run_dir)
    from .ppo import PPOPolicy

    return PPOPolicy(run_dir)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m agents.evaluate", description=__doc__)
    parser.add_argument("--episodes", type=int, default=20,
                        help="seeded episodes per controller and scenario (default 20)")
    parser.add_argument("--scenarios", nargs="+", default=["paper1", "paper2", "random"],
                        choices=SCENARIOS)
    parser.add_argument("--out", default=os.path.join("runs", "evaluation"))
    parser.add_argument("--seed0", type=int, default=20_000)
    parser.add_argument("--policy", default=None,
                        help="a PPO run folder to compare too: SB3 (model.zip, "
                             "vecnormalize.pkl) or RLlib (python train.py --backend rllib)")
    parser.add_argument("--env-kwargs", nargs="*", default=None,
                        help="env arguments key=value, e.g. aero=vortex")
    parser.add_argument("--video", default=None, metavar="DIR",
                        help="also record one episode per controller as MP4 into DIR")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be >= 1 (got {args.episodes})")
    if args.seed0 < 0:
        parser.error(f"--seed0 must be >= 0 (got {args.seed0})")
    env_kwargs = check_env_kwargs(parser, parse_kwargs(args.env_kwargs, parser),
                                  reserved=("scenario", "render_mode"))
    policies = {"passive": PassiveController(), "PD": pd_for(env_kwargs)}
    if args.policy is not None:
        try:
            policies["PPO"] = load_policy(args.policy)
        except FileNotFoundError as exc:
            parser.error(f"--policy: {exc}")
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for scenario in args.scenarios:
        for name, policy in policies.items():
            row = {"controller": name, "scenario": scenario,
                   **evaluate(policy, scenario, args.episodes, args.seed0, env_kwargs)}
            rows.append(row)
            print(table_row(row), flush=True)
    with open(os.path.join(args.out, "evaluation.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    with open(os.path.join(args.out, "evaluation.md"), "w") as f:
        f.write(markdown_table(rows) + "\n")
    _traces(policies, args.scenarios[-1], args.seed0, os.path.join(args.out, "traces.png"),
            env_kwargs)
    print(f"wrote {args.out}/evaluation.md, evaluation.csv, traces.png")
    if args.video is not None:
        for name, policy in policies.items():
            path = record_video(policy, name, args.scenarios[-1], args.seed0, args.video,
                                env_kwargs)
            print(f"wrote {path}")


def _traces(policies, scenario, seed, path, env_kwargs=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True)
    for name, policy in policies.items():
        run = run_episode(policy, scenario, seed, env_kwargs)
        axes[0].plot(run["time"], np.degrees(run["pitch"]), label=name)
        axes[1].plot(run["time"], np.degrees(run["swing"]), label=name)
    axes[0].set(ylabel="pitch (deg)", title=f"{scenario}, seed {seed}")
    axes[1].set(ylabel="swing (deg)", xlabel="t (s)")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
