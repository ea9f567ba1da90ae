"""Controllers and the evaluation harness (tiny runs)."""

import numpy as np
import pytest

from agents.controllers import LUMPED_PD_GAINS, PassiveController, PDController, pd_for
from agents.evaluate import COLUMNS, evaluate, main, run_episode


def test_predict_interface_single_and_batch():
    pd = PDController()
    obs = np.zeros(12, dtype=np.float32)
    obs[0] = 0.1
    action, state = pd.predict(obs, deterministic=True)
    assert action.shape == (2,) and action.dtype == np.float32 and state is None
    assert action[0] == pytest.approx(-action[1])
    batch, _ = pd.predict(np.stack([obs, -obs]))
    assert batch.shape == (2, 2)
    np.testing.assert_allclose(batch[0], -batch[1])
    assert np.all(PassiveController().predict(obs)[0] == 0)
    assert np.all(np.abs(PDController((1e3, 0, 0, 0)).predict(obs)[0]) <= 1.0)


def test_pd_damps_pitch_and_swing_against_passive_on_random_scenario():
    # in lumped mode, where the gains were tuned; evaluation seeds differ from the tuning
    # seeds (1000-1007)
    def measure(policy):
        m = evaluate(policy, "random", episodes=3, seed0=20_000, env_kwargs={"aero": "lumped"})
        return m["rms_pitch_deg"] + m["rms_swing_deg"]

    assert measure(PDController(LUMPED_PD_GAINS)) < 0.8 * measure(PassiveController())


def test_evaluation_harness_writes_table_and_plot(tmp_path):
    run = run_episode(PassiveController(), "paper1", 0, {"episode_seconds": 2.0})
    assert run["time"].size == 20 and not run["failed"]
    main(["--episodes", "1", "--scenarios", "paper1", "--out", str(tmp_path)])
    table = (tmp_path / "evaluation.md").read_text().splitlines()
    assert table[0] == "| " + " | ".join(COLUMNS) + " |"
    assert len(table) == 2 + 2  # header, rule, passive, PD
    assert (tmp_path / "evaluation.csv").exists() and (tmp_path / "traces.png").exists()


def test_evaluation_harness_passes_env_kwargs(tmp_path):
    import csv

    def table(*kwargs):
        out = tmp_path / "_".join(kwargs).replace("=", "-")
        main(["--episodes", "1", "--scenarios", "paper2", "--out", str(out),
              "--env-kwargs", "aero=lumped", *kwargs])
        with open(out / "evaluation.csv") as f:
            return {row["controller"]: row for row in csv.DictReader(f)}

    # a 2 s episode has no sample after 10 s: the peak column is NaN
    short = table("episode_seconds=2.0")
    assert len(short) == 2 and short["PD"]["peak_pitch_after_10s_deg"] == "nan"
    # the actuator's stroke reaches the env: PD moves the risers, but not with no stroke
    moving = table("episode_seconds=12.0")
    stuck = table("episode_seconds=12.0", "actuator_stroke=1e-9")
    assert float(moving["PD"]["peak_pitch_after_10s_deg"]) > 0.0
    assert float(moving["PD"]["actuator_travel_m"]) > 0.1
    assert float(stuck["PD"]["actuator_travel_m"]) < 1e-3


def test_evaluation_records_a_playable_video_per_controller(tmp_path):
    iio = pytest.importorskip("imageio.v3")
    pytest.importorskip("moviepy")
    video = tmp_path / "video"
    main(["--episodes", "1", "--scenarios", "paper1", "--out", str(tmp_path / "eval"),
          "--env-kwargs", "aero=lumped", "episode_seconds=2.0", "--video", str(video)])
    for name in ("passive", "PD"):
        path = video / f"{name}-paper1-episode-0.mp4"
        frames = iio.imread(path)  # decodes: the file plays
        # a frame at the reset and one per step of 0.1 s
        assert frames.shape[0] == 21 and frames.shape[-1] == 3
        assert frames.std() > 1.0  # not a blank picture


def test_pd_gains_follow_the_env_mode():
    assert np.array_equal(pd_for({"aero": "lumped"}).gains, LUMPED_PD_GAINS)
    assert not np.array_equal(pd_for({}).gains, LUMPED_PD_GAINS)
    assert np.array_equal(pd_for({"aero": "vortex"}).gains, pd_for().gains)


@pytest.mark.parametrize("argv, message", [
    (["--episodes", "0"], "--episodes must be >= 1"),
    (["--scenarios", "paper3"], "invalid choice"),
    (["--env-kwargs", "scenario=paper2"], "scenario is set by this command"),
    (["--env-kwargs", "aero=bogus"], "aero"),
    (["--policy", "no_such_run"], "--policy"),
])
def test_evaluation_command_line_refuses_bad_settings_before_it_runs(argv, message, capsys,
                                                                     tmp_path):
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(tmp_path / "eval")])
    assert exc.value.code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "eval").exists()
