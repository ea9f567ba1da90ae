"""Training on Ray RLlib (the distributed extra): a tiny PPO run on a local Ray instance
writes its run folder, and ``agents.evaluate`` evaluates its checkpoint with the SB3 runs'
table. CI installs the extra, so this runs there."""

import os

import numpy as np
import pytest
import yaml

ray = pytest.importorskip("ray", reason="the distributed extra (ray[rllib]) is not installed")


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    from agents.rllib import load_hyperparams, train

    run_dir = str(tmp_path_factory.mktemp("rllib") / "run")
    # lumped mode and 5 s episodes: the test is about the engine, not the policy
    config = load_hyperparams(n_timesteps=2000, num_env_runners=1,
                              env_kwargs={"aero": "lumped", "episode_seconds": 5.0},
                              rollout_fragment_length=500, train_batch_size_per_learner=1000,
                              minibatch_size=250, num_epochs=2, checkpoint_freq=1)
    final = train(config, 3, run_dir, log=lambda *a: None)
    return run_dir, final


def test_a_tiny_rllib_run_keeps_config_progress_and_checkpoints(tiny_run):
    run_dir, final = tiny_run
    with open(os.path.join(run_dir, "config.yml")) as f:
        saved = yaml.safe_load(f)
    assert saved["backend"] == "rllib" and saved["seed"] == 3
    assert saved["env_kwargs"] == {"scenario": "random", "aero": "lumped",
                                   "episode_seconds": 5.0}
    assert "command" in saved
    rows = np.genfromtxt(os.path.join(run_dir, "progress.csv"), delimiter=",", names=True)
    assert rows["env_steps"][-1] >= 2000
    assert np.all(np.isfinite(rows["episode_return_mean"]))
    assert os.path.isdir(final)
    assert os.path.isdir(os.path.join(run_dir, "checkpoints", "iter_0001"))


def test_agents_evaluate_takes_an_rllib_checkpoint(tiny_run, tmp_path):
    from agents.evaluate import evaluate, load_policy, main
    from agents.rllib import RLlibPolicy

    run_dir, _ = tiny_run
    policy = load_policy(run_dir)
    assert isinstance(policy, RLlibPolicy)
    action, _ = policy.predict(np.zeros(12, dtype=np.float32))
    assert action.shape == (2,) and action.dtype == np.float32
    assert np.all(np.abs(action) <= 1.0)
    row = evaluate(policy, "paper1", 1, env_kwargs={"aero": "lumped", "episode_seconds": 5.0})
    assert row["episodes"] == 1 and row["failures"] == 0 and np.isfinite(row["mean_return"])
    out = tmp_path / "eval"
    main(["--episodes", "1", "--scenarios", "paper1", "--policy", run_dir, "--out", str(out),
          "--env-kwargs", "aero=lumped", "episode_seconds=5"])
    table = (out / "evaluation.md").read_text()
    assert "| PPO | paper1 |" in table
