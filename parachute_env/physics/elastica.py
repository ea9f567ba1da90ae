"""Quasi-static shape of a half rod: the planar inextensible elastica (Eqs. 3-9, 29).

Each half of the canopy's rod is a cantilever clamped at the rod centre O with a free,
moment-free tip (model notes). Eq. (3), dM/dl = F x t with M = B dtheta/ds (Eq. 5), is
discretized as the moment balance of a chain of inextensible segments; see
:mod:`parachute_env.physics.kernels` for the discrete equations. The loads are the cord
tension at the tip (a dead force during a solve), the rod weight rho g per length (Eq. 4)
and a distributed normal pressure load (Eq. 29).

We solve from the moment balance, not from Eq. (9), whose sign is only stable for one
reading of theta (model notes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConvergenceError, InvalidParameterError
from ..params import check_finite, check_integer
from . import kernels

__all__ = ["CantileverShape", "solve_cantilever"]

_TOL = 1e-11  # rad, Newton step at convergence
_MAXITER = 60
_MAX_STEP = 0.5  # rad, largest Newton update
_MIN_LAMBDA_STEP = 1e-6


@dataclass(frozen=True)
class CantileverShape:
    """Equilibrium shape of a cantilever (SI units).

    Attributes
    ----------
    xy : ndarray (n, 2)
        Node positions, m; ``xy[0]`` is the clamp at the origin, ``xy[-1]`` the tip.
    angle : ndarray (n,)
        Tangent angle at the nodes, rad (clamp angle at node 0, mean of the adjacent segments
        inside, the last segment's angle at the tip).
    segment_angle : ndarray (n - 1,)
        Angle of each straight segment, rad: the unknowns of the discrete elastica.
    root_moment : float
        Bending moment B dtheta/ds at the clamp, N m (counter-clockwise positive); equals the
        moment of all loads about the clamp.
    iterations : int
        Newton iterations used (summed over continuation steps).
    """

    xy: np.ndarray
    angle: np.ndarray
    segment_angle: np.ndarray
    root_moment: float
    iterations: int

    @property
    def tip(self) -> np.ndarray:
        """Tip position (x, y), m."""
        return self.xy[-1].copy()


def _validate(length, bending_stiffness, tip_force, clamp_angle, normal_load,
              weight_per_length, n_nodes):
    length = check_finite("length", length)
    if length <= 0:
        raise InvalidParameterError("length", length, "must be > 0")
    b = check_finite("bending_stiffness", bending_stiffness)
    if b <= 0:
        raise InvalidParameterError("bending_stiffness", b, "must be > 0")
    f = np.asarray(tip_force, dtype=float)
    if f.shape != (2,) or not np.all(np.isfinite(f)):
        raise InvalidParameterError("tip_force", tip_force, "must be two finite numbers (Fx, Fy)")
    alpha = check_finite("clamp_angle", clamp_angle)
    w = check_finite("weight_per_length", weight_per_length)
    n_nodes = check_integer("n_nodes", n_nodes, 2)
    if normal_load is None:
        q = np.zeros(int(n_nodes))
    else:
        q = np.asarray(normal_load, dtype=float)
        if q.ndim == 0:
            q = np.full(int(n_nodes), float(q))
        if q.shape != (n_nodes,) or not np.all(np.isfinite(q)):
            raise InvalidParameterError("normal_load", normal_load,
                                        f"must be {n_nodes} finite values (N/m), one per node")
    return length, b, f, alpha, q, w, int(n_nodes)


def _newton(theta, alpha, d, b, f, w, q):
    return kernels.elastica_newton(theta, alpha, d, b, f[0], f[1], w, q, _TOL, _MAXITER,
                                   _MAX_STEP)


def _is_acceptable(status, pivot):
    """Converged and stable: the Jacobian with the loads frozen is positive definite.

    For dead loads this is the Hessian of the potential energy; with a normal (follower) load
    it is the same test with that load frozen in direction, which is what rejects, e.g., the
    straight rod under a large compressive tip force.
    """
    return status == kernels.STATUS_CONVERGED and pivot > 0.0


def _continuation(alpha, d, b, f, w, q):
    """Follow the stable branch from a rod in pure tension to the requested loads.

    The path starts with a tip force of the full magnitude pointing along the clamp tangent
    (straight rod, stable) and turns it to its final direction while the weight and the normal
    load grow from zero. The rod follows the force like a pendulum, so the path stays on the
    stable branch even for forces pointing back toward the clamp.
    """
    fmag = float(np.hypot(f[0], f[1]))
    beta = math.atan2(f[1], f[0]) if fmag > 0.0 else alpha
    turn = math.remainder(beta - alpha, 2.0 * math.pi)
    if turn == -math.pi:
        turn = math.pi
    theta = np.full(q.size - 1, alpha)
    tau = 0.0
    step = 0.05
    iterations = 0
    while tau < 1.0:
        trial = min(1.0, tau + step)
        ang = alpha + trial * turn
        ft = np.array([fmag * math.cos(ang), fmag * math.sin(ang)])
        cand, status, it, piv = _newton(theta, alpha, d, b, ft, trial * w, trial * q)
        iterations += it
        if _is_acceptable(status, piv):
            theta, tau = cand, trial
            step = min(2.0 * step, 0.25)
        else:
            step *= 0.5
            if step < _MIN_LAMBDA_STEP:
                raise ConvergenceError(
                    f"elastica: load continuation stalled at {tau:.6f} of the path "
                    f"(tip_force={tuple(f)}, weight_per_length={w})")
    return theta, iterations


def solve_cantilever(length, bending_stiffness, tip_force, clamp_angle=0.0, normal_load=None,
                     weight_per_length=0.0, n_nodes=64, initial=None) -> CantileverShape:
    """Equilibrium of a planar inextensible cantilever clamped at the origin.

    Parameters
    ----------
    length : float
        Rod length, m.
    bending_stiffness : float
        B = E I, N m^2.
    tip_force : (float, float)
        Dead force (Fx, Fy) on the free tip, N.
    clamp_angle : float
        Tangent angle of the rod at the clamp, rad, from the x axis.
    normal_load : array (n_nodes,) or float, optional
        Distributed load per node, N/m, positive along the left normal of the deformed rod
        (Eq. 29's pressure term). A follower load: it turns with the rod.
    weight_per_length : float
        Weight per unit length, N/m, acting along -y (Eq. 4).
    n_nodes : int
        Number of nodes, clamp and tip included.
    initial : CantileverShape or array (n_nodes - 1,), optional
        Warm start: a previous shape (its angles relative to its clamp are reused) or
        segment angles.

    Returns
    -------
    CantileverShape

    Raises
    ------
    InvalidParameterError
        For a non-positive length or stiffness, non-finite loads or a wrong-sized load array.
    ConvergenceError
        If no stable equilibrium is found. A wrong shape is never returned silently.
    """
    length, b, f, alpha, q, w, n = _validate(length, bending_stiffness, tip_force, clamp_angle,
                                             normal_load, weight_per_length, n_nodes)
    m = n - 1
    d = length / m
    if initial is None:
        theta = np.full(m, alpha)
    elif isinstance(initial, CantileverShape):
        if initial.segment_angle.size != m:
            raise InvalidParameterError("initial", f"{initial.segment_angle.size + 1} nodes",
                                        f"warm start must have {n} nodes")
        theta = initial.segment_angle - initial.angle[0] + alpha
    else:
        theta = np.asarray(initial, dtype=float).copy()
        if theta.shape != (m,) or not np.all(np.isfinite(theta)):
            raise InvalidParameterError("initial", initial, f"must be {m} finite segment angles")
    cand, status, iterations, pivot = _newton(theta, alpha, d, b, f, w, q)
    if _is_acceptable(status, pivot):
        theta = cand
    else:
        theta, more = _continuation(alpha, d, b, f, w, q)
        iterations += more
    residual = kernels.elastica_residual(theta, alpha, d, b, f[0], f[1], w, q)
    scale = b / d + d * (np.hypot(*f) + abs(w) * length + np.abs(q).sum() * d)
    if not np.all(np.isfinite(theta)) or np.max(np.abs(residual)) > 1e-8 * scale:
        raise ConvergenceError(f"elastica: residual {np.max(np.abs(residual)):.3e} N m too large")
    xy = kernels.rod_nodes(theta, d)
    angle = np.empty(n)
    angle[0] = alpha
    angle[1:-1] = 0.5 * (theta[1:] + theta[:-1])
    angle[-1] = theta[-1]
    root_moment = 2.0 * b * (theta[0] - alpha) / d
    return CantileverShape(xy=xy, angle=angle, segment_angle=theta, root_moment=float(root_moment),
                           iterations=int(iterations))
