"""The aerodynamic force law that the mechanics applies: the implementation of :class:`AeroLoads`.

An aerodynamic model hands the mechanics an :class:`parachute_env.aero.base.AeroLoads`
after each step; :func:`write_loads` copies it into the numba record :data:`AERO_LOADS`
(a field of the mechanics' parameter record, :data:`parachute_env.physics.dynamics.MECHANICS`),
and the ODE's right-hand side evaluates at every Runge-Kutta stage

- the drag D = q C_D A_h along the free stream u = wind - V (Eq. 28),
- the lift F_L = q C_L A_v at +90 deg (counter-clockwise) from it (Eq. 27),
- the pitching moment M_fs = q C_M A_h c about O (Eq. 26),

with q = rho_A |u|^2 / 2 at that stage, the products C A extrapolated linearly through the
step at their rates (zero for frozen loads), plus a force and moment held constant
(:func:`aero_force`); and the reaction -A (a_O, alpha) of an added-mass tensor A, which the
mechanics carries implicitly in its mass matrix (:func:`acceleration_reaction`). SI units.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..records import field_slice

__all__ = ["AERO_LOADS", "acceleration_reaction", "aero_force", "read_products", "write_loads"]

#: the loads frozen for one ODE step (SI units; inertial axes, about O)
AERO_LOADS = np.dtype([
    ("drag_area", np.float64),            # C_D A_h, m^2
    ("lift_area", np.float64),            # C_L A_v, m^2
    ("moment_volume", np.float64),        # C_M A_h c, m^3
    ("drag_area_rate", np.float64),       # their rates through the step, per s
    ("lift_area_rate", np.float64),
    ("moment_volume_rate", np.float64),
    ("force", np.float64, (2,)),          # N, held constant
    ("moment", np.float64),               # N m, held constant
    ("added_mass", np.float64, (3, 3)),   # kg, kg m, kg m^2: (x, y, rotation about O)
])


_PRODUCTS = slice(field_slice(AERO_LOADS, "drag_area").start,
                  field_slice(AERO_LOADS, "moment_volume").stop)
_RATES = slice(field_slice(AERO_LOADS, "drag_area_rate").start,
               field_slice(AERO_LOADS, "moment_volume_rate").stop)
_FORCE = field_slice(AERO_LOADS, "force")
_MOMENT = field_slice(AERO_LOADS, "moment").start
_ADDED = field_slice(AERO_LOADS, "added_mass")
_NO_ADDED_MASS = np.zeros(9)


def write_loads(flat, loads, rates=(0.0, 0.0, 0.0)) -> None:
    """Copy an ``AeroLoads`` into the float view ``flat`` (18,) of an :data:`AERO_LOADS`
    record, with the rates (per s) of its drag area, lift area and moment volume (each field
    at its place in the float view; tests/unit/test_force_law.py reads them back by name)."""
    flat[_PRODUCTS] = (loads.drag_area, loads.lift_area, loads.moment_volume)
    flat[_RATES] = rates
    flat[_FORCE] = loads.force
    flat[_MOMENT] = loads.moment
    flat[_ADDED] = _NO_ADDED_MASS if loads.added_mass is None else np.ravel(loads.added_mass)


def read_products(flat) -> np.ndarray:
    """(drag_area, lift_area, moment_volume) of the float view of an AERO_LOADS record."""
    return flat[_PRODUCTS].copy()


@njit(cache=True)
def aero_force(a, air_density, rvx, rvy, tau):
    """Force (N, inertial axes) and moment about O (N m) of the loads ``a`` at the time tau
    (s) in the step, for the canopy's velocity relative to the air (rvx, rvy) = V - wind
    (m/s): Eqs. (26)-(28) with q = rho_A |V - wind|^2 / 2, plus the constant force and
    moment."""
    umag = np.hypot(rvx, rvy)
    fx = 0.0
    fy = 0.0
    m = 0.0
    if umag > 0.0:
        q = 0.5 * air_density * umag
        cda = a.drag_area + tau * a.drag_area_rate
        cla = a.lift_area + tau * a.lift_area_rate
        fx = -q * (cda * rvx - cla * rvy)
        fy = -q * (cda * rvy + cla * rvx)
        m = q * umag * (a.moment_volume + tau * a.moment_volume_rate)
    return fx + a.force[0], fy + a.force[1], m + a.moment


@njit(cache=True)
def acceleration_reaction(a, ax, ay, alpha):
    """The reaction -A (a_O, alpha) of the added-mass tensor of ``a`` for the acceleration
    of O (ax, ay; m/s^2) and the angular acceleration alpha (rad/s^2): (N, N, N m)."""
    am = a.added_mass
    return (-(am[0, 0] * ax + am[0, 1] * ay + am[0, 2] * alpha),
            -(am[0, 1] * ax + am[1, 1] * ay + am[1, 2] * alpha),
            -(am[0, 2] * ax + am[1, 2] * ay + am[2, 2] * alpha))
