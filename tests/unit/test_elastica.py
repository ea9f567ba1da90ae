"""Unit tests of the elastica solver against analytic solutions and conservation laws."""

import numpy as np
import pytest

from parachute_env.errors import ConvergenceError, InvalidParameterError
from parachute_env.physics import elastica
from parachute_env.physics.elastica import solve_cantilever
from tests.reference import buckled_cantilever, classical_cantilever, cross2

LOADS = [0.1, 0.5, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0]


@pytest.mark.parametrize("load", LOADS)
def test_tip_deflection_matches_elliptic_integral_solution(load):
    x, delta, phi0 = classical_cantilever(load)
    s = solve_cantilever(1.0, 1.0, (0.0, -load), n_nodes=1025)
    assert s.tip[0] == pytest.approx(x, rel=1e-4)
    assert -s.tip[1] == pytest.approx(delta, rel=1e-4)
    assert -s.angle[-1] == pytest.approx(phi0, rel=1e-4)


@pytest.mark.parametrize("load", [1.0, 30.0])
def test_second_order_convergence_with_node_count(load):
    _x, delta, _ = classical_cantilever(load)
    errors = []
    for n in (65, 129, 257, 513):
        s = solve_cantilever(2.0, 3.0, (0.0, -load * 3.0 / 4.0), n_nodes=n)
        errors.append(abs(-s.tip[1] / 2.0 - delta))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1), orders


@pytest.mark.parametrize("direction", np.linspace(0.0, 2 * np.pi, 13)[:-1])
def test_first_integral_holds_for_any_tip_force_direction(direction):
    # B theta'^2 / 2 + t . F = t_tip . F along a rod loaded by a tip force only
    b, f = 2.0, 40.0 * np.array([np.cos(direction), np.sin(direction)])
    s = solve_cantilever(1.0, b, f, clamp_angle=0.3, n_nodes=513)
    th = s.segment_angle
    d = 1.0 / (th.size)
    kappa = np.diff(th) / d
    tmid = 0.5 * (th[1:] + th[:-1])
    invariant = 0.5 * b * kappa**2 + np.cos(tmid) * f[0] + np.sin(tmid) * f[1]
    tip_value = np.cos(s.angle[-1]) * f[0] + np.sin(s.angle[-1]) * f[1]
    assert np.max(np.abs(invariant - tip_value)) < 2e-3 * np.hypot(*f)


def test_root_moment_equals_moment_of_all_loads():
    n, length, w = 101, 3.0, 0.7
    q = np.linspace(2.0, -1.0, n)
    f = np.array([-1.5, 2.5])
    s = solve_cantilever(length, 1.3, f, clamp_angle=-0.4, normal_load=q, weight_per_length=w,
                         n_nodes=n)
    d = length / (n - 1)
    th = s.segment_angle
    mids = s.xy[:-1] + 0.5 * d * np.column_stack([np.cos(th), np.sin(th)])
    qbar = 0.5 * (q[1:] + q[:-1])
    loads = d * (qbar[:, None] * np.column_stack([-np.sin(th), np.cos(th)]))
    loads[:, 1] -= d * w
    moment = cross2(s.tip, f) + np.sum(cross2(mids, loads))
    assert s.root_moment == pytest.approx(moment, rel=1e-10)


@pytest.mark.parametrize("kind", ["pressure", "weight"])
def test_small_uniform_load_matches_beam_theory(kind):
    # tip deflection of a cantilever under a small uniform load: q L^4 / (8 B)
    q0, length, b = 1e-4, 2.0, 5.0
    kw = {"normal_load": np.full(513, q0)} if kind == "pressure" else {"weight_per_length": q0}
    s = solve_cantilever(length, b, (0.0, 0.0), n_nodes=513, **kw)
    expected = q0 * length**4 / (8 * b)
    sign = 1.0 if kind == "pressure" else -1.0
    assert sign * s.tip[1] == pytest.approx(expected, rel=1e-4)


def test_distributed_load_converges_with_node_count():
    length, b = 1.0, 1.0
    tips = []
    ns = [33, 65, 129, 257, 513]
    for n in ns:
        s = solve_cantilever(length, b, (3.0, -2.0), normal_load=np.full(n, 5.0),
                             weight_per_length=4.0, n_nodes=n)
        tips.append(s.tip)
    tips = np.array(tips)
    diffs = np.linalg.norm(np.diff(tips, axis=0), axis=1)
    orders = np.log2(diffs[:-1] / diffs[1:])
    assert np.all(orders > 1.8), orders
    assert diffs[-1] < 1e-5


@pytest.mark.parametrize("direction", np.linspace(0.0, 2 * np.pi, 17)[:-1])
def test_large_load_any_direction_converges_to_stable_aligned_shape(direction):
    # at |F| L^2 / B = 1000 the rod turns to follow the force, whatever its direction
    f = 1000.0 * np.array([np.cos(direction), np.sin(direction)])
    s = solve_cantilever(1.0, 1.0, f, n_nodes=64)
    tip_dir = np.array([np.cos(s.angle[-1]), np.sin(s.angle[-1])])
    assert tip_dir @ f / 1000.0 > 0.99


def test_compressive_axial_load_buckles_instead_of_staying_straight():
    s = solve_cantilever(1.0, 1.0, (-10.0, 0.0), n_nodes=64)
    assert abs(s.tip[1]) > 0.1  # the straight rod is an unstable equilibrium above pi^2/4
    s = solve_cantilever(1.0, 1.0, (-2.0, 0.0), n_nodes=64)  # below the buckling load
    assert np.allclose(s.tip, [1.0, 0.0])


def test_the_buckled_cantilever_converges_to_eulers_elastica_at_second_order():
    # P L^2 / B = 10 (four times the buckling load): the tip turns by 160 deg and lies
    # behind the clamp; the discrete rod's tip against the elliptic-integral solution
    # (x -0.3426, deflection 0.6230, tip angle 160.18 deg), its largest error (lengths in
    # L, the angle in rad) falling four times per halving of the segments (1.1e-4 at 64)
    x, delta, turn = buckled_cantilever(10.0)
    errors = []
    for n in (33, 65, 129):
        s = solve_cantilever(1.0, 1.0, (-10.0, 0.0), n_nodes=n)
        errors.append(max(abs(s.tip[0] - x), abs(abs(s.tip[1]) - delta),
                          abs(abs(s.angle[-1]) - turn)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.8), (errors, orders)
    assert errors[1] < 5e-4


def test_warm_start_reuses_shape_relative_to_clamp():
    a = solve_cantilever(1.0, 1.0, (0.0, -3.0), n_nodes=64)
    b = solve_cantilever(1.0, 1.0, (0.0, -3.0), n_nodes=64, initial=a)
    assert b.iterations <= 2
    np.testing.assert_allclose(a.xy, b.xy, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, field",
    [({"length": -1.0}, "length"), ({"bending_stiffness": 0.0}, "bending_stiffness"),
     ({"tip_force": (np.nan, 0.0)}, "tip_force"), ({"n_nodes": 1}, "n_nodes"),
     ({"normal_load": np.ones(3)}, "normal_load"), ({"clamp_angle": np.inf}, "clamp_angle")],
)
def test_bad_input_raises_named_error(kwargs, field):
    args = {"length": 1.0, "bending_stiffness": 1.0, "tip_force": (0.0, -1.0), "n_nodes": 10}
    args.update(kwargs)
    with pytest.raises(InvalidParameterError, match=field) as info:
        solve_cantilever(**args)
    assert info.value.field == field


def test_unconverged_solve_raises_instead_of_returning_a_shape(monkeypatch):
    monkeypatch.setattr(elastica, "_MAXITER", 1)
    with pytest.raises(ConvergenceError):
        solve_cantilever(1.0, 1.0, (0.0, -1000.0), n_nodes=64)
