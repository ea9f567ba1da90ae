"""Static model (Sec. II): symmetric equilibrium of the rod, the two cords and the cargo.

The rod centre O is held fixed (in the static state the drag at O carries the weight), the
system is symmetric about the vertical through O, and the cargo hangs at (0, -D).

- :func:`equilibrium` solves Eqs. (1)-(2) with the deformed rod: each half is the elastica
  of Eqs. (3)-(7) under its own weight (Eq. 4) and the cord tension T = k (h - h0) e (Eq. 1)
  at its tip, and the cargo balances m_c g = 2 T cos(theta) (Eq. 2).
- :func:`rigid_equilibrium` is the rigid-rod approximation of Eq. (10), h sin(theta) = L/2,
  derived again (the printed Eq. 11 is not dimensionally consistent; docs/model.md):
  m_c g = 2 k (L / (2 sin theta) - h0) cos theta, or, with c = cos theta,
  (L c / 2)^2 = (1 - c^2) (h0 c + m_c g / (2 k))^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import ConvergenceError, InvalidParameterError
from ..params import ParachuteParams
from . import kernels
from .canopy import CanopyShape

__all__ = ["RigidEquilibrium", "StaticEquilibrium", "equilibrium", "rigid_equilibrium"]


@dataclass(frozen=True)
class StaticEquilibrium:
    """Symmetric static equilibrium (SI units).

    Attributes
    ----------
    theta : float
        Cord angle from the vertical, rad.
    tension : float
        Tension of each cord, N.
    cord_length : float
        Stretched cord length h, m.
    cargo_position : ndarray (2,)
        Cargo position relative to O, m.
    shape : CanopyShape
        The deformed rod (body frame = inertial frame here, psi = 0).
    residual : float
        Cargo force balance m_c g - 2 T cos(theta), relative to m_c g.
    """

    theta: float
    tension: float
    cord_length: float
    cargo_position: np.ndarray
    shape: CanopyShape
    residual: float


@dataclass(frozen=True)
class RigidEquilibrium:
    """Rigid-rod approximation (Eq. 10) of the static equilibrium (SI units)."""

    theta: float
    tension: float
    cord_length: float
    cargo_position: np.ndarray
    residual: float


#: the static depth's bracket is widened by halving or doubling at most this many times
_MAX_BRACKET_STEPS = 60


def _cargo_weight(params: ParachuteParams) -> float:
    """m_c g (N): a static equilibrium needs a cargo that loads the cords."""
    if params.gravity <= 0.0:
        raise InvalidParameterError("gravity", params.gravity,
                                    "must be > 0 for a static equilibrium (the cargo's weight "
                                    "is what loads the cords)")
    return params.cargo_mass * params.gravity


def rigid_equilibrium(params: ParachuteParams) -> RigidEquilibrium:
    """Static equilibrium with a straight rigid rod, tips at (+-L/2, 0) (Eq. 10)."""
    half, h0, k = params.half_length, params.cord_rest_length, params.cord_stiffness
    weight = _cargo_weight(params)

    def balance(theta):
        h = half / math.sin(theta)
        return 2.0 * k * max(h - h0, 0.0) * math.cos(theta) - weight

    hi = math.asin(min(1.0, half / h0)) if h0 > half else 0.5 * math.pi
    theta = brentq(balance, 1e-12, hi * (1.0 - 1e-15), xtol=1e-15, rtol=1e-15)
    h = half / math.sin(theta)
    tension = k * (h - h0)
    cargo = np.array([0.0, -h * math.cos(theta)])
    res = (weight - 2.0 * tension * math.cos(theta)) / max(weight, 1e-300)
    return RigidEquilibrium(theta, tension, h, cargo, res)


def _hanging(params: ParachuteParams, theta: np.ndarray, depth: float):
    """Half rod 1 (clamped along +x at O) hanging on cord 1 tied to a cargo at (0, -depth)."""
    d = params.half_length / (params.nodes_per_half - 1)
    q = np.zeros(params.nodes_per_half)
    th, tension, status, _, pivot = kernels.hanging_half(
        theta, 0.0, d, params.bending_stiffness, params.rod_density * params.gravity, q,
        0.0, -depth, params.cord_stiffness, params.cord_rest_length, 0.0, 1e-13, 100)
    if status != kernels.STATUS_CONVERGED or not pivot > 0.0:
        raise ConvergenceError(
            f"static: shape-tension iteration failed at cargo depth {depth:.6g} m "
            f"(status {status}, pivot {pivot:.3g})")
    return th, tension, kernels.rod_nodes(th, d)


def equilibrium(params: ParachuteParams) -> StaticEquilibrium:
    """Symmetric static equilibrium with the deformed rod (Eqs. 1-9).

    For a cargo depth D, the half rod's shape and its cord tension are made consistent
    (T = k (h - h0) with h from the deformed tip); the depth is then found by bracketing the
    cargo balance m_c g = 2 T cos(theta) (Eq. 2).
    """
    weight = _cargo_weight(params)
    warm = [np.zeros(params.nodes_per_half - 1)]

    def balance(depth):
        th, tension, xy = _hanging(params, warm[0], depth)
        warm[0] = th
        tip = xy[-1]
        h = np.hypot(tip[0], tip[1] + depth)
        return 2.0 * tension * (tip[1] + depth) / h - weight

    rigid = rigid_equilibrium(params)
    lo = -0.5 * rigid.cargo_position[1]
    hi = -1.5 * rigid.cargo_position[1] + params.rod_length
    for _ in range(_MAX_BRACKET_STEPS):
        if not balance(lo) > 0.0:
            break
        lo *= 0.5
    else:
        raise ConvergenceError(f"static: no cargo depth below {lo:.3g} m leaves the cords' "
                               "pull under the weight")
    for _ in range(_MAX_BRACKET_STEPS):
        if not balance(hi) < 0.0:
            break
        hi *= 2.0
    else:
        raise ConvergenceError(f"static: no cargo depth up to {hi:.3g} m makes the cords' "
                               "pull reach the weight")
    depth = brentq(balance, lo, hi, xtol=1e-13, rtol=1e-15)
    _, tension, xy = _hanging(params, warm[0], depth)
    tip = xy[-1]
    h = float(np.hypot(tip[0], tip[1] + depth))
    theta = math.atan2(tip[0], tip[1] + depth)
    res = (weight - 2.0 * tension * (tip[1] + depth) / h) / weight
    canopy = CanopyShape(xy, xy * np.array([-1.0, 1.0]), params.rod_density)
    return StaticEquilibrium(theta=theta, tension=tension, cord_length=h,
                             cargo_position=np.array([0.0, -depth]), shape=canopy, residual=res)
