"""Acceptance: the replay of the paper's simulation 1 (and 2) against what the paper states
of its results in Sec. V. The paper publishes no data, only statements and figures; the
statements we reproduce are tests, those we do not are strict expected failures that
document the disagreement (docs/paper-comparison.md explains each) and will flag a change.

Each statement runs against the paper's own coupling (``coupling="quasi_steady"``: the flow
around each current shape held fixed, in its own time) and against ours (``"unsteady"``: the
flow in physical time, with its added mass), each with its own expected outcome.

The runs use the fast fidelity: in the unsteady coupling it agrees with the paper fidelity
to within 10 % in C_D over 30 s (tests/integration/test_vortex_coupling.py, slow).
"""

import numpy as np
import pytest

from parachute_env.replay.figures import SNAPSHOT_TIMES
from parachute_env.replay.run import run_scenario
from parachute_env.replay.summary import summarize

QS, US = "quasi_steady", "unsteady"
_RUNS = {}


def couplings(quasi_steady=None, unsteady=None):
    """Parametrize a statement over both couplings; a reason given makes that coupling's
    case a strict expected failure (a disagreement, documented); a mark is used as it is."""
    def case(name, reason):
        if reason is None:
            marks = ()
        elif isinstance(reason, str):
            marks = pytest.mark.xfail(strict=True, reason=reason)
        else:
            marks = reason
        return pytest.param(name, marks=marks, id=name)

    return pytest.mark.parametrize("coupling", [case(QS, quasi_steady), case(US, unsteady)])


@pytest.fixture
def sim1(coupling):
    """(with FSI, without FSI, their summaries) for simulation 1 over 10 s, run once per
    coupling (the run without FSI once)."""
    if "nofsi" not in _RUNS:
        _RUNS["nofsi"] = run_scenario("paper1", 10.0, aero="lumped",
                                      snapshot_times=SNAPSHOT_TIMES)
    if coupling not in _RUNS:
        _RUNS[coupling] = run_scenario("paper1", 10.0, aero="vortex", fidelity="fast",
                                       snapshot_times=SNAPSHOT_TIMES, coupling=coupling)
    fsi, nofsi = _RUNS[coupling], _RUNS["nofsi"]
    return fsi, nofsi, summarize(fsi.series), summarize(nofsi.series)


#: the vortex method's random-walk seeds of the ensemble statements: one run of the chaotic
#: flow is one draw, which a change of rounding anywhere redraws
ENSEMBLE_SEEDS = (0, 1, 2, 3)


@pytest.fixture
def sim1_ensemble(coupling, sim1):
    """Simulation 1 over 10 s with FSI for each seed of ENSEMBLE_SEEDS (the first is
    sim1's run), run once per coupling: a list of (run, summary)."""
    key = ("ensemble", coupling)
    if key not in _RUNS:
        runs = [sim1[0]] + [run_scenario("paper1", 10.0, aero="vortex", fidelity="fast",
                                         coupling=coupling, seed=seed)
                            for seed in ENSEMBLE_SEEDS[1:]]
        _RUNS[key] = [(r, summarize(r.series)) for r in runs]
    return _RUNS[key]


def rim_depth(snap):
    body = snap["body_shape"]
    return -0.5 * (body[0, 1] + body[-1, 1])


@pytest.fixture
def sim2_ensemble(coupling):
    """Simulation 2 (10 deg of initial pitch) over 10 s with FSI for each seed of
    ENSEMBLE_SEEDS, run once per coupling: a list of runs."""
    key = ("sim2", coupling)
    if key not in _RUNS:
        _RUNS[key] = [run_scenario("paper2", 10.0, aero="vortex", fidelity="fast",
                                   coupling=coupling, seed=seed) for seed in ENSEMBLE_SEEDS]
    return _RUNS[key]


@couplings()
def test_smoke_replay_runs_complete(sim1):
    # a smoke test: the paper states nothing that this checks
    fsi, nofsi, *_ = sim1
    assert fsi.failure is None and nofsi.failure is None


@couplings(unsteady="disagreement: the unsteady coupling's C_D noise about its trend is "
           "0.3-0.5, 3-5 times the paper's 0.1: its loads change at each flow step, where the "
           "paper's are means over 100 flow iterations at a fixed shape "
           "(docs/paper-comparison.md)")
def test_cd_is_noisy_at_the_size_the_paper_shows(sim1_ensemble):
    # "noisy because of the statistical nature of the vortex method"; "this averaged
    # standard deviation to be of the order of 0.1" (Sec. V): within a factor of two, the
    # noise about the trend averaged over the seeds. In the paper's coupling it is at the
    # edge of that band: 0.050-0.065 per seed over seeds 0-5 at the fast fidelity (0.057 over
    # seeds 0-3), 0.037 in the paper fidelity's replay, below it (docs/paper-comparison.md)
    noise = np.mean([summary["drag_coefficient_noise"] for _, summary in sim1_ensemble])
    assert 0.05 < noise < 0.2


@couplings(quasi_steady="disagreement: in the paper's coupling our C_D starts at the developed "
           "flow's 1.1-1.3 and wanders within 1.0-1.6 with the pitch; it has no start-up "
           "from a low value (docs/paper-comparison.md)",
           unsteady="disagreement: in the unsteady coupling's start from rest the 3D C_D is "
           "largest in the first second (about 70 at 0.1 m/s, the young wake of a flow in "
           "physical time; the force itself is tiny) and falls from there "
           "(docs/paper-comparison.md)")
def test_cd_rises_peaks_and_falls(sim1):
    s = sim1[2]
    t_peak = s["drag_coefficient_peak_time"]
    assert 1.0 < t_peak < 9.0
    cd = sim1[0].series["drag_coefficient"]
    t = sim1[0].series["t"]
    assert cd[np.argmin(np.abs(t - 1.0))] < 0.5 * s["drag_coefficient_peak"]
    assert cd[np.argmin(np.abs(t - 8.0))] < 0.5 * s["drag_coefficient_peak"]


@couplings()
def test_smoke_shape_differs_with_and_without_fsi(sim1):
    # a smoke test: Fig. 11 (5.1 s) shows the two shapes apart but gives no number; the rim
    # depths differ by more than 10 %
    a = rim_depth(sim1[0].snapshots[5.1])
    b = rim_depth(sim1[1].snapshots[5.1])
    assert abs(a - b) > 0.1 * b


@couplings()
def test_smoke_vertical_velocity_increases_from_rest(sim1, coupling):
    # a smoke test of the paper's "initially this velocity increases because u_p = 0"; the
    # quantitative check is the start's acceleration against Newton's law with the air's
    # inertia (tests/integration/test_vortex_coupling.py). Without the flow's added mass
    # (the paper's coupling) the canopy is near its descent speed within 2 s, and from
    # there the speed swings with the cargo's bungee: the increase is over 0.5-2 s there
    t = sim1[0].series["t"]
    v = sim1[0].series["vertical_velocity"]
    times = (0.5, 1.0, 2.0) if coupling == QS else (2.0, 5.0, 8.0)
    a, b, c = (np.interp(x, t, v) for x in times)
    assert 0.0 > a > b > c


@couplings(unsteady="disagreement: C_D near 4 s is about 6 in the unsteady coupling's "
           "start from rest (docs/paper-comparison.md)")
def test_cd_is_about_1_to_1_2_near_4_s(sim1_ensemble):
    # "near 4 s": the mean over 3.5-4.5 s, averaged over the seeds (a single sample of one
    # run is one draw of the flow's noise: 1.16-1.30 at 4.0 s over seeds 0-5); "about 1 to
    # 1.2" read as that range widened by 0.1 on each side, the paper's own noise of C_D
    # ("of the order of 0.1", Sec. V)
    means = []
    for run, _ in sim1_ensemble:
        t, cd = run.series["t"], run.series["drag_coefficient"]
        means.append(cd[(t >= 3.5) & (t <= 4.5)].mean())
    assert 0.9 < np.mean(means) < 1.3


@couplings(quasi_steady="disagreement: C_D's largest value over 1-10 s is one of several of "
           "similar size; it falls within 4.5-5.5 s in none of seeds 0-5 (6.1-8.6 s at the "
           "fast fidelity; 4.7 s in the paper fidelity's replay; docs/paper-comparison.md)",
           unsteady="disagreement: the unsteady coupling's C_D peaks near 1 s "
           "(docs/paper-comparison.md)")
def test_cd_peaks_near_5_s(sim1_ensemble):
    # the peak is a property of the model if most seeds put it near 5 s
    near = [4.5 < summary["drag_coefficient_peak_time"] < 5.5 for _, summary in sim1_ensemble]
    assert sum(near) > len(near) / 2


@couplings(quasi_steady="disagreement: without the flow's added mass the canopy reaches 2.2 "
           "m/s within 2 s; from there the descent swings with the cargo's bungee, so it is "
           "not flat near 5 s (docs/paper-comparison.md)",
           unsteady="disagreement: with FSI the unsteady coupling's vertical velocity has no "
           "plateau near 5 s (docs/paper-comparison.md)")
def test_vertical_velocity_flattens_near_5_s(sim1):
    t = sim1[0].series["t"]
    v = sim1[0].series["vertical_velocity"]
    slope = np.gradient(v, t)
    near5 = (t > 4.5) & (t < 5.5)
    early = (t > 3.0) & (t < 4.0)
    assert np.abs(slope[near5]).mean() < 0.3 * np.abs(slope[early]).mean()


@pytest.mark.parametrize("coupling", [pytest.param(QS, id=QS, marks=pytest.mark.xfail(
    strict=True, reason="disagreement: the standard deviation of C_D over the last 50 flow "
    "iterations is 0.40-0.45 at the fast fidelity (seeds 0-5; 2000 vortices, the paper: "
    "6000; 0.22 at the paper fidelity), and our "
    "viscous method's loads vary from flow step to flow step more than KDP12's "
    "(docs/paper-comparison.md)"))])
def test_cd_iteration_noise_is_the_papers_0_1(sim1):
    # "taking into account the last 50 iterations at each time step ... this averaged
    # standard deviation to be of the order of 0.1" (Sec. V): the same measure, within a
    # factor of two; only the paper's coupling has it
    assert 0.05 < sim1[2]["drag_coefficient_iteration_std"] < 0.2


@couplings(quasi_steady="disagreement: in the paper's coupling simulation 2's pitch does not "
           "damp within 10 s: the largest |pitch| over 7-10 s is 0.75-1.64 times the initial "
           "swing over seeds 0-3 at the fast fidelity (6-11 deg over 5-10 s in the paper "
           "fidelity's replay; docs/paper-comparison.md)")
def test_pitch_oscillation_damps_from_about_4_s(sim2_ensemble):
    # "the pitch oscillation damps as parachute and cargo align, from about 4 s" (Sec. V;
    # simulation 2 starts at 10 deg): in most seeds the largest |pitch| over 7-10 s is
    # under 0.7 of the largest over 0-4 s (the unsteady coupling: 0.24-0.51 over seeds 0-3)
    damped = []
    for run in sim2_ensemble:
        t, pitch = run.series["t"], np.abs(run.series["pitch"])
        damped.append(pitch[(t >= 7.0) & (t <= 10.0)].max()
                      < 0.7 * pitch[(t >= 0.0) & (t <= 4.0)].max())
    assert sum(damped) > len(damped) / 2
