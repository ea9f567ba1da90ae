"""Learning curves of PPO runs on one common yardstick: RMS pitch + RMS swing of each
checkpoint on fixed evaluation episodes.

Run:  NUMBA_NUM_THREADS=1 python benchmarks/learning_curves.py RUN_DIR [RUN_DIR ...]
          [--episodes 6] [--seed0 30000] [--out runs/study/curves]

An episode's return depends on the episode length, the control step and the discount's
horizon only through the reward's sum, so returns of runs with other episode lengths or
control steps do not compare. This script evaluates every checkpoint of each run folder
(``checkpoints/ppo_<steps>_steps.zip``, written every 100k steps, and the final model) on
the same episodes: 30 s of the random scenario and of paper simulation 2 in the run's own
env (its ``config.yml`` ``env_kwargs``, episode length and scenario replaced), seeds from
``--seed0`` (30000, apart from training, checkpoint selection and evaluate.py's 20000).
Passive and PD rows on the same seeds (the env's defaults) set the scale. It writes
``curves.md`` (a table: run, steps, RMS pitch + swing per scenario, failures),
``curves.csv`` and ``curves.png`` (the curves, one line per run) into ``--out``.
docs/control.md quotes the output for the episode-length and discount study of issue 17.
"""

from __future__ import annotations

import argparse
import csv
import glob
import os
import re
import sys

import yaml

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from agents.controllers import PassiveController, pd_for
from agents.evaluate import evaluate
from agents.ppo import PPOPolicy

SCENARIOS = ("random", "paper2")


def env_kwargs_of(run_dir):
    with open(os.path.join(run_dir, "config.yml")) as f:
        config = yaml.safe_load(f)
    kwargs = dict(config.get("env_kwargs") or {})
    kwargs.pop("scenario", None)
    kwargs["episode_seconds"] = 30.0  # the common yardstick
    return kwargs, config


def checkpoints(run_dir):
    steps = sorted(int(re.search(r"ppo_(\d+)_steps", f).group(1))
                   for f in glob.glob(os.path.join(run_dir, "checkpoints", "ppo_*_steps.zip")))
    return steps


def score(policy, kwargs, args):
    row = {}
    for scenario in SCENARIOS:
        m = evaluate(policy, scenario, args.episodes, args.seed0, kwargs)
        row[scenario] = m["rms_pitch_deg"] + m["rms_swing_deg"]
        row[f"{scenario}_failures"] = m["failures"]
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--episodes", type=int, default=6)
    parser.add_argument("--seed0", type=int, default=30_000)
    parser.add_argument("--out", default=os.path.join("runs", "study", "curves"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for label, policy in (("passive", PassiveController()), ("PD", pd_for())):
        r = score(policy, {"episode_seconds": 30.0}, args)
        rows.append({"run": label, "steps": 0, **r})
        print(f"{label:28s} random {r['random']:6.2f}  paper2 {r['paper2']:6.2f}", flush=True)
    for run_dir in args.runs:
        kwargs, config = env_kwargs_of(run_dir)
        name = os.path.basename(os.path.normpath(run_dir))
        steps_list = checkpoints(run_dir)
        final = int(config.get("n_timesteps", 0))
        for steps in steps_list + ([final] if final not in steps_list else []):
            # the final model where no checkpoint has its step count
            policy = PPOPolicy(run_dir, steps=None if steps not in steps_list else steps)
            r = score(policy, kwargs, args)
            rows.append({"run": name, "steps": steps, "gamma": config.get("gamma"),
                         "env_kwargs": {k: v for k, v in kwargs.items()
                                        if k != "episode_seconds"}, **r})
            print(f"{name:20s} {steps:7d} random {r['random']:6.2f} ({r['random_failures']})"
                  f"  paper2 {r['paper2']:6.2f} ({r['paper2_failures']})", flush=True)
    cols = ["run", "steps", "random", "random_failures", "paper2", "paper2_failures"]
    with open(os.path.join(args.out, "curves.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(args.out, "curves.md"), "w") as f:
        f.write("| run | steps | random: RMS pitch + swing (deg) | failed | paper2 | failed |\n")
        f.write("|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['run']} | {r['steps']} | {r['random']:.2f} | {r['random_failures']} "
                    f"| {r['paper2']:.2f} | {r['paper2_failures']} |\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for ax, scenario in zip(axes, SCENARIOS, strict=True):
        for base in rows[:2]:
            ax.axhline(base[scenario], ls="--" if base["run"] == "passive" else ":",
                       color="k", lw=1, label=base["run"])
        for name in dict.fromkeys(r["run"] for r in rows[2:]):
            pts = [(r["steps"], r[scenario]) for r in rows if r["run"] == name]
            ax.plot(*zip(*pts, strict=True), marker="o", lw=1, label=name)
        ax.set(title=f"{scenario}: {args.episodes} episodes of 30 s", xlabel="training steps",
               ylabel="RMS pitch + RMS swing (deg)")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "curves.png"), dpi=110)


if __name__ == "__main__":
    main()
