"""Train the SB3 PPO baseline on ParachuteDescent-v0 (python train.py, parachute-train).

Run:  python train.py [--timesteps N] [--seed S] [--n-envs K] [--env-kwargs key=value ...]
                      [--out DIR] [--init-from RUN_DIR] [--resume RUN_DIR]
                      [--hyperparams key=value ...]
      python train.py --backend rllib [--address auto|HOST:PORT] [--env-runners K]
                      [--threads-per-runner T] ...   (Ray RLlib: agents/rllib.py)

Hyperparameters come from ``agents/hyperparams/ppo.yml`` (RL Zoo style); the options override
them. The run folder (default ``runs/ppo_<seed>``) keeps config.yml (resolved config, seed,
command line), model.zip, vecnormalize.pkl, checkpoints, the evaluation log, monitor logs, a
learning-curve PNG and an evaluation table against the passive and PD controllers.

Seeds: the training envs take seed, ..., seed + n_envs - 1, the checkpoint selection's
evaluation seed + 10000, the final table 20000 on; so seed + n_envs <= 10000 keeps the
three apart.
"""

from __future__ import annotations

import argparse
import glob
import os

import numpy as np

from .kwargs import check_env_kwargs, parse_kwargs

#: the training seeds stay below it (the checkpoint selection evaluates from it on)
SEED_LIMIT = 10_000


def learning_curve(run_dir: str, path: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    for f in sorted(glob.glob(os.path.join(run_dir, "monitor", "*.monitor.csv"))):
        data = np.genfromtxt(f, delimiter=",", skip_header=2)
        if data.ndim < 2 or data.shape[0] == 0:
            continue
        steps = np.cumsum(data[:, 1])
        ax.plot(steps, data[:, 0], lw=0.8, label=os.path.basename(f).split(".")[0])
    ax.set(xlabel="environment steps (per env)", ylabel="episode return",
           title="PPO on ParachuteDescent-v0")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _hyperparams(parser, items) -> dict:
    """``--hyperparams key=value ...``: YAML overrides; run keys that have their own option
    (or that the run sets itself) are refused so that one setting has one owner."""
    out = parse_kwargs(items, parser, option="--hyperparams")
    owned = {"env_kwargs": "--env-kwargs", "n_timesteps": "--timesteps", "n_envs": "--n-envs",
             "seed": "--seed", "device": "the run (cpu)", "verbose": "the run (0)"}
    for key in out:
        if key in owned:
            parser.error(f"--hyperparams: {key} is set by {owned[key]}")
    return out


def _check_counts(parser, args):
    """The counts of the command line: positive, or >= 0 where 0 means none."""
    for name, value, least in (("--timesteps", args.timesteps, 1), ("--n-envs", args.n_envs, 1),
                               ("--eval-episodes", args.eval_episodes, 0),
                               ("--seed", args.seed, 0), ("--env-runners", args.env_runners, 0),
                               ("--threads-per-runner", args.threads_per_runner, 1)):
        if value is not None and value < least:
            parser.error(f"{name} must be >= {least} (got {value})")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=None,
                        help="environment steps in all (default: the YAML's n_timesteps)")
    parser.add_argument("--seed", type=int, default=None,
                        help="the run's seed (default 0; seed + n_envs <= 10000)")
    parser.add_argument("--n-envs", type=int, default=None,
                        help="parallel envs (default: the YAML's n_envs)")
    parser.add_argument("--env-kwargs", nargs="*", default=None, metavar="KEY=VALUE",
                        help="arguments of the env, e.g. aero=lumped scenario=paper2")
    parser.add_argument("--hyperparams", nargs="*", default=None, metavar="KEY=VALUE",
                        help="override entries of the YAML (e.g. gamma=0.995 n_steps=2048), "
                             "like RL Zoo's option of the same name (here key=value)")
    parser.add_argument("--out", default=None,
                        help="run folder (default runs/ppo_<seed>, runs/rllib_ppo_<seed>)")
    parser.add_argument("--eval-episodes", type=int, default=5,
                        help="episodes per controller and scenario of the final table "
                             "(default 5; 0: none)")
    parser.add_argument("--init-from", default=None,
                        help="run folder to fine-tune from (model.zip, vecnormalize.pkl)")
    parser.add_argument("--resume", default=None, metavar="RUN_DIR",
                        help="continue a run from its newest checkpoint (its config and seed; "
                             "--timesteps may raise the total)")
    parser.add_argument("--backend", choices=("sb3", "rllib"), default="sb3",
                        help="Stable-Baselines3 (default) or Ray RLlib (the distributed "
                             "extra)")
    parser.add_argument("--address", default=None,
                        help="rllib: a running Ray cluster ('auto' or HOST:PORT); default: "
                             "a local Ray")
    parser.add_argument("--env-runners", type=int, default=None,
                        help="rllib: env runners (parallel workers)")
    parser.add_argument("--threads-per-runner", type=int, default=None,
                        help="rllib: numba threads per env runner (default 1)")
    args = parser.parse_args(argv)
    _check_counts(parser, args)
    if args.backend == "rllib":
        return _train_rllib(parser, args)
    given = [name for name, value in (("--address", args.address),
                                      ("--env-runners", args.env_runners),
                                      ("--threads-per-runner", args.threads_per_runner))
             if value is not None]
    if given:
        parser.error(f"{', '.join(given)}: options of --backend rllib")

    from parachute_env.errors import InvalidParameterError

    from .ppo import PPOPolicy, load_hyperparams, load_run_config, train

    if args.resume is not None:
        given = [name for name, value in (("--seed", args.seed), ("--n-envs", args.n_envs),
                                          ("--env-kwargs", args.env_kwargs),
                                          ("--hyperparams", args.hyperparams),
                                          ("--out", args.out), ("--init-from", args.init_from))
                 if value is not None]
        if given:
            parser.error(f"--resume continues a run with its own config and seed: "
                         f"{', '.join(given)} cannot change it (only --timesteps can)")
        run_dir = args.resume
        try:
            config, seed = load_run_config(run_dir)
        except FileNotFoundError as exc:
            parser.error(f"--resume: {exc}")
        if args.timesteps is not None:
            config["n_timesteps"] = args.timesteps
        args.seed = seed
    else:
        args.seed = 0 if args.seed is None else args.seed
        try:
            config = load_hyperparams(n_timesteps=args.timesteps, n_envs=args.n_envs,
                                      env_kwargs=parse_kwargs(args.env_kwargs, parser),
                                      **_hyperparams(parser, args.hyperparams))
        except InvalidParameterError as exc:
            parser.error(str(exc))
        check_env_kwargs(parser, config["env_kwargs"])
        if args.seed + int(config["n_envs"]) > SEED_LIMIT:
            parser.error(f"--seed {args.seed} with {config['n_envs']} envs reaches the "
                         f"checkpoint selection's seeds ({SEED_LIMIT} on): seed + n_envs "
                         f"must be <= {SEED_LIMIT}")
        run_dir = args.out or os.path.join("runs", f"ppo_{args.seed}")
        if os.path.exists(os.path.join(run_dir, "config.yml")):
            parser.error(f"{run_dir} holds a run already (config.yml): continue it with "
                         "--resume, or choose another --out")
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401

        progress = True
    except ImportError:
        progress = False
    try:
        train(config, args.seed, run_dir, progress_bar=progress, init_from=args.init_from,
              resume=args.resume is not None)
    except InvalidParameterError as exc:
        parser.error(str(exc))
    learning_curve(run_dir, os.path.join(run_dir, "learning_curve.png"))
    if args.eval_episodes > 0:
        write_evaluation(run_dir, config, "PPO", PPOPolicy(run_dir), args.eval_episodes)
    print(f"run folder: {run_dir}")


def write_evaluation(run_dir: str, config: dict, name: str, policy, episodes: int):
    """Evaluate ``policy`` against the passive and PD controllers on the random scenario and
    paper simulation 2 in the run's env (``evaluation.md`` in the run folder, printed)."""
    from .controllers import PassiveController, pd_for
    from .evaluate import evaluate, markdown_table

    policies = {"passive": PassiveController(), "PD": pd_for(config["env_kwargs"]),
                name: policy}
    env_kwargs = {k: v for k, v in config["env_kwargs"].items() if k != "scenario"}
    rows = [{"controller": label, "scenario": scenario,
             **evaluate(p, scenario, episodes, 20_000, env_kwargs)}
            for scenario in ("random", "paper2") for label, p in policies.items()]
    table = markdown_table(rows)
    with open(os.path.join(run_dir, "evaluation.md"), "w") as f:
        f.write(table + "\n")
    print(table)


def _train_rllib(parser, args):
    given = [name for name, value in (("--resume", args.resume), ("--init-from", args.init_from),
                                      ("--hyperparams", args.hyperparams),
                                      ("--n-envs", args.n_envs)) if value is not None]
    if given:
        parser.error(f"{', '.join(given)}: options of the SB3 backend (RLlib's settings are "
                     "in agents/hyperparams/ppo_rllib.yml and --env-runners)")
    from .rllib import RLlibPolicy, load_hyperparams, train

    args.seed = 0 if args.seed is None else args.seed
    config = load_hyperparams(n_timesteps=args.timesteps, num_env_runners=args.env_runners,
                              env_kwargs=parse_kwargs(args.env_kwargs, parser))
    check_env_kwargs(parser, config["env_kwargs"])
    run_dir = args.out or os.path.join("runs", f"rllib_ppo_{args.seed}")
    train(config, args.seed, run_dir, address=args.address,
          threads_per_runner=1 if args.threads_per_runner is None else args.threads_per_runner)
    if args.eval_episodes > 0:
        write_evaluation(run_dir, config, "PPO (RLlib)", RLlibPolicy(run_dir),
                         args.eval_episodes)
    print(f"run folder: {run_dir}")


if __name__ == "__main__":
    main()
