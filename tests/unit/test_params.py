"""Parameter validation and the paper's values."""

import math

import pytest

from parachute_env import (
    InitialState,
    InvalidParameterError,
    ParachuteParams,
    SolverOptions,
    paper_initial_state,
    paper_params,
)


def test_default_bending_stiffness_is_derived_from_paper_E():
    p = ParachuteParams()
    assert p.bending_stiffness == pytest.approx(1000 * 1.8 * 20**3 / 3)  # 4.8e6 N m^2
    assert p.replace(rod_length=20.0).bending_stiffness == pytest.approx(1000 * 1.8 * 10**3 / 3)
    assert p.replace(bending_stiffness=7.0).bending_stiffness == 7.0


@pytest.mark.parametrize("sim, mass", [(1, 1000.0), (2, 6000.0)])
def test_paper_params(sim, mass):
    p = paper_params(sim)
    assert p.cargo_mass == mass
    assert (p.rod_density, p.rod_length, p.air_density, p.gravity) == (1.8, 40.0, 1.27, 9.8)
    assert (p.cord_rest_length, p.cord_stiffness, p.kinematic_viscosity) == (40.0, 200.0, 1.8e-5)


def test_paper_initial_states():
    s1, s2 = paper_initial_state(1), paper_initial_state(2)
    assert s1.cargo_position == (0.0, -43.0) and s1.cargo_velocity == (1.0, 0.0)
    assert s1.pitch == 0.0
    assert s2.cargo_position == (2.0, -44.0) and s2.cargo_velocity == (0.0, 0.0)
    assert s2.pitch == pytest.approx(math.pi / 18)
    assert s1.canopy_velocity == (0.0, 0.0) == s2.canopy_velocity


@pytest.mark.parametrize("field", ["rod_length", "rod_density", "cord_rest_length",
                                   "cord_stiffness", "cargo_mass", "bending_stiffness"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_nonpositive_or_nonfinite_raises_named_error(field, value):
    with pytest.raises(InvalidParameterError) as info:
        ParachuteParams(**{field: value})
    assert info.value.field == field
    assert field in str(info.value) and repr(value) in str(info.value)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("field", ["gravity", "air_density", "cord_damping"])
def test_negative_raises(field):
    with pytest.raises(InvalidParameterError, match=field):
        ParachuteParams(**{field: -1.0})


def test_wind_and_states_are_validated():
    with pytest.raises(InvalidParameterError, match="wind"):
        ParachuteParams(wind=(1.0, math.nan))
    with pytest.raises(InvalidParameterError, match="cargo_position"):
        InitialState(cargo_position=(0.0,))
    with pytest.raises(InvalidParameterError, match="pitch"):
        InitialState(pitch=math.inf)
    with pytest.raises(InvalidParameterError, match="simulation"):
        paper_params(3)
    with pytest.raises(InvalidParameterError, match="ode_rtol"):
        SolverOptions(ode_rtol=0.0)
    with pytest.raises(InvalidParameterError, match="follower_solver"):
        SolverOptions(follower_solver="cholesky")
    with pytest.raises(InvalidParameterError, match="nodes_per_half"):
        ParachuteParams(nodes_per_half=2)
    with pytest.raises(InvalidParameterError, match="not_a_field"):
        ParachuteParams().replace(not_a_field=1)


def test_params_are_frozen():
    p = ParachuteParams()
    with pytest.raises(AttributeError):
        p.cargo_mass = 5.0


def test_bools_are_not_numbers_and_seeds_are_integers():
    from parachute_env.params import check_finite, check_seed

    with pytest.raises(InvalidParameterError, match="cargo_mass"):
        ParachuteParams(cargo_mass=True)
    with pytest.raises(InvalidParameterError, match="x"):
        check_finite("x", False)
    assert check_seed("seed", None) is None and check_seed("seed", 7) == 7
    for bad in (-1, 1.5, "3", True):
        with pytest.raises(InvalidParameterError, match="seed"):
            check_seed("seed", bad)


def test_flow_config_coerces_its_numbers_and_checks_its_seed():
    from parachute_env.flow import FlowConfig

    cfg = FlowConfig(core_size=1, density=2, reynolds=60, viscosity=0, release_height=1)
    assert all(type(getattr(cfg, name)) is float
               for name in ("core_size", "density", "reynolds", "viscosity", "release_height"))
    assert cfg == FlowConfig(core_size=1.0, density=2.0, reynolds=60.0, release_height=1.0)
    # a number written as text (as YAML reads 1e-3) becomes that number
    assert FlowConfig(core_size="0.02") == FlowConfig()
    for kwargs, field in (({"core_size": "abc"}, "core_size"), ({"density": True}, "density"),
                          ({"seed": "x"}, "seed"), ({"seed": -2}, "seed")):
        with pytest.raises(InvalidParameterError, match=field):
            FlowConfig(**kwargs)
    assert FlowConfig(seed=None).seed is None  # fresh entropy, as numpy's own default
