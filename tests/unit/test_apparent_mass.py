"""The canopy's apparent-mass tensor (aero/apparent_mass.py) against closed forms."""

import math

import numpy as np
import pytest

from parachute_env.aero.apparent_mass import (
    ROUND_CANOPY_APPARENT_MASS,
    canopy_apparent_mass,
    disk_apparent_mass,
    hemisphere_air_mass,
    in_body_frame,
)


def flow_like_tensor(pitch, axial=3.0e4, lateral=50.0, coupling=2.0e4, rotation=1.5e6):
    body = np.array([[lateral, 0.0, coupling], [0.0, axial, 0.0], [coupling, 0.0, rotation]])
    return in_body_frame(body, -pitch)  # R(psi) body R(psi)^T: the inertial axes


def test_disk_and_hemisphere_reference_values():
    # Lamb's thin disk: (8/3) rho a^3 = (4/pi) times the hemisphere's air on the diameter
    m, i = disk_apparent_mass(1.2, 20.0)
    assert m / hemisphere_air_mass(1.2, 20.0) == pytest.approx(4.0 / math.pi)
    assert i == pytest.approx(16.0 / 45.0 * 1.2 * 20.0**5)
    assert hemisphere_air_mass(1.0, 1.0) == pytest.approx(2.0 / 3.0 * math.pi)


@pytest.mark.parametrize("pitch", [0.0, 0.4, -1.2])
def test_lateral_air_is_a_point_mass_at_the_cup_centroid(pitch):
    yc, ratio = -2.5, 0.5
    out = in_body_frame(canopy_apparent_mass(flow_like_tensor(pitch), pitch, yc, ratio), pitch)
    base = in_body_frame(flow_like_tensor(pitch), pitch)
    dm = ratio * 3.0e4 - 50.0
    assert out[0, 0] == pytest.approx(ratio * out[1, 1])
    assert out[1, 1] == pytest.approx(3.0e4)  # the axial value is the flow's
    # the air's velocity at (0, yc) along x is v_x - omega yc: coupling -dm yc, transfer dm yc^2
    assert out[0, 2] - base[0, 2] == pytest.approx(-dm * yc)
    assert out[2, 2] - base[2, 2] == pytest.approx(dm * yc**2)
    np.testing.assert_allclose(out[[0, 1, 1], [1, 2, 0]], base[[0, 1, 1], [1, 2, 0]], atol=1e-9)
    full = canopy_apparent_mass(flow_like_tensor(pitch), pitch, yc, ratio)
    np.testing.assert_array_equal(full, full.T)
    assert np.all(np.linalg.eigvalsh(full) > 0.0)


def test_tensor_turns_with_the_canopy():
    # the same canopy at another pitch has the rotated tensor: M(psi) = R M(0) R^T
    m0 = canopy_apparent_mass(flow_like_tensor(0.0), 0.0, -1.0, 0.5)
    m1 = canopy_apparent_mass(flow_like_tensor(0.7), 0.7, -1.0, 0.5)
    np.testing.assert_allclose(in_body_frame(m1, 0.7), m0, rtol=1e-12, atol=1e-6)


def test_a_flow_tensor_with_enough_lateral_mass_is_kept():
    t = flow_like_tensor(0.3, lateral=2.0e4)
    np.testing.assert_allclose(canopy_apparent_mass(t, 0.3, -3.0, 0.5), t, rtol=1e-12)


def test_published_table_ratios():
    # a data-entry regression of the table against the sources' figures: the round-canopy
    # sources' lateral-to-axial ratios span about 1/5 to 1/2 (the issue's and Cockrell's
    # reading of the data: 0.58/3.2 and 0.50/0.99), potential flow's hemispherical shell 0.62
    ratios = {k: lat / ax for k, (ax, lat) in ROUND_CANOPY_APPARENT_MASS.items() if lat}
    measured = [v for k, v in ratios.items() if not k.startswith("potential")]
    assert min(measured) == pytest.approx(0.18, abs=0.01)
    assert max(measured) == pytest.approx(0.505, abs=0.01)
