"""Static model (Sec. II): force balance, rigid limit, Eq. (10)-(11) re-derived."""

import math

import numpy as np
import pytest

from parachute_env.params import paper_params
from parachute_env.physics.static import equilibrium, rigid_equilibrium


@pytest.mark.parametrize("sim", [1, 2])
def test_static_balance_residual(sim):
    p = paper_params(sim)
    eq = equilibrium(p)
    assert abs(eq.residual) <= 1e-8
    # Eq. (1)-(2) from the returned values, independently of the solver's own residual
    tip = eq.shape.half1[-1]
    e = (tip - eq.cargo_position) / np.linalg.norm(tip - eq.cargo_position)
    assert eq.cord_length == pytest.approx(np.linalg.norm(tip - eq.cargo_position), rel=1e-12)
    assert eq.tension == pytest.approx(p.cord_stiffness * (eq.cord_length - p.cord_rest_length),
                                       rel=1e-9)
    assert 2 * eq.tension * e[1] == pytest.approx(p.cargo_mass * p.gravity, rel=1e-8)
    assert math.atan2(e[0], e[1]) == pytest.approx(eq.theta, abs=1e-12)


def test_rigid_approximation_solves_rederived_quartic():
    p = paper_params(1)
    r = rigid_equilibrium(p)
    c = math.cos(r.theta)
    lhs = (p.half_length * c) ** 2
    rhs = (1 - c**2) * (p.cord_rest_length * c + p.cargo_mass * p.gravity
                        / (2 * p.cord_stiffness)) ** 2
    assert lhs == pytest.approx(rhs, rel=1e-12)
    assert r.cord_length * math.sin(r.theta) == pytest.approx(p.half_length)  # Eq. (10)
    # regression: the code's own angle for simulation 1 (17.717 deg, docs/model.md section 4;
    # the quartic above is the physics check)
    assert math.degrees(r.theta) == pytest.approx(17.7, abs=0.05)


def test_deformed_model_tends_to_rigid_one_for_a_stiff_rod():
    p = paper_params(1)
    rigid = rigid_equilibrium(p)
    diffs = []
    for b in (4.8e6, 4.8e8, 4.8e10):
        eq = equilibrium(p.replace(bending_stiffness=b))
        diffs.append(abs(eq.theta - rigid.theta))
    assert diffs[-1] < 1e-9
    # A tip drop (~1/B) only lowers the cargo with it; theta moves with the tip's inward
    # shift h sin(theta) = x_tip, which is second order in the deflection: ~1/B^2.
    assert diffs[1] / diffs[2] == pytest.approx(1e4, rel=0.02)


def test_symmetric_shape_and_cup():
    eq = equilibrium(paper_params(2))
    np.testing.assert_allclose(eq.shape.half2, eq.shape.half1 * [-1, 1])
    assert eq.shape.volume > 0.0 and eq.shape.half1[-1, 1] < 0.0


def test_no_static_equilibrium_without_weight():
    from parachute_env import InvalidParameterError

    for solve in (rigid_equilibrium, equilibrium):
        with pytest.raises(InvalidParameterError, match="gravity"):
            solve(paper_params(1, gravity=0.0))
