"""Two-body dynamics of canopy and cargo (Secs. III-IV, as the model notes' two-body system).

Generalized coordinates y = (X, Y, psi, xc, yc) and their rates (VX, VY, omega, vxc, vyc):
the position R = (X, Y) of the rod centre O, the pitch psi, and the cargo position, all in
the inertial frame (x horizontal, y up). During one ODE step the rod's shape is frozen in the
body frame, so the canopy is a rigid body (translation of O plus rotation about O) with

- rod mass m_r = rho L and centre-of-mass offset c = Rot(psi) b_cm from O;
- moment of inertia I_O = rho int |r|^2 dl about O (Eq. 16);
- entrained air m_a = rho_A V(t) on the translation (the paper's m = m0 + rho_A V(t)).

Equations (Eqs. 12-15 and 26-28 combined; the aerodynamic force acts at O):

    m_c a_c = T1 + T2 - m_c g j                                         (12)-(13)
    (m_r + m_a) a_O + m_r (alpha x c - omega^2 c) = -T1 - T2 - m_r g j + D + F_L   (17), (27)-(28)
    I_O alpha + m_r c x a_O = sum_i p_i x (-T_i) + c x (-m_r g j) + M_fs      (15), (26)

with T_i = tension(h_i) e_i (Eq. 14), e_i the unit vector from the cargo to rod end i, p_i the
end's offset from O, and a cord that cannot push. The aerodynamic loads are given as
D = q C_D A_h along the free stream u_inf = -(V - wind), F_L = q C_L A_v at +90 deg from it
and M_fs = q C_M A c, with q = rho_A |V - wind|^2 / 2; the products C A are frozen during a
step (Sec. V), the dynamic pressure is not (the force law and the added-mass reaction:
:mod:`parachute_env.aero.force_law`).

The frozen parameters of a step are one numba record of dtype :data:`MECHANICS`, read by
name (``p.cargo_mass``, ``p.body.com``, ``p.aero.drag_area``, ...); the simulator writes it.

The integrator is Dormand-Prince 5(4) with adaptive steps (the paper used a 6th-order
Runge-Kutta at relative error 1e-4).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..aero.force_law import AERO_LOADS, acceleration_reaction, aero_force
from ..records import field_slice
from .kernels import cord_tension

__all__ = ["BODY", "MECHANICS", "N_STATE", "CordState", "cord_forces", "integrate",
           "kinetic_energy", "new_parameters", "rhs", "solve_mass_matrix"]

#: the rod's shape as the mechanics sees it in a step (body frame, SI units); the
#: parameter record holds it at the step's start (``body``) and its rates (``body_rate``)
BODY = np.dtype([
    ("air_mass", np.float64),       # entrained air rho_A V(t) on the translation, kg (Eq. 17)
    ("inertia", np.float64),        # I_O of the rod about O, kg m^2 (Eq. 16)
    ("com", np.float64, (2,)),      # the rod's centre of mass b_cm relative to O, m
    ("ends", np.float64, (2, 2)),   # rod ends 1 and 2 relative to O, m
])

#: the frozen parameters of one ODE step, read by the numba kernels by name
MECHANICS = np.dtype([
    ("rod_mass", np.float64),               # m_r = rho L, kg
    ("cargo_mass", np.float64),             # m_c, kg
    ("cord_stiffness", np.float64),         # k, N/m (Eq. 1)
    ("cord_damping", np.float64),           # c, N s/m
    ("rest_length", np.float64, (2,)),      # h0 of cords 1 and 2, m
    ("gravity", np.float64),                # g, m/s^2
    ("air_density", np.float64),            # rho_A, kg/m^3
    ("wind", np.float64, (2,)),             # steady wind, m/s
    ("body", BODY),                         # the shape at the step's start
    ("body_rate", BODY),                    # its rates through the step, per s
    ("aero", AERO_LOADS),                   # the aerodynamic loads (aero/force_law.py)
])



# the shape entries' float view (a BODY record as a vector of 8)
_AIR_MASS = field_slice(BODY, "air_mass").start
_INERTIA = field_slice(BODY, "inertia").start
_COM_X = field_slice(BODY, "com").start

# state: 10 mechanical entries, then the accumulated work (J) of the aerodynamic loads, of the
# mass-matrix change (entrained air and rod mass redistribution) and of the cords' damping
N_STATE = 13

ODE_OK = 0
ODE_TOO_MANY_STEPS = 1
ODE_NONFINITE = 2


def new_parameters(params=None) -> np.ndarray:
    """A zeroed parameter record array (shape (1,), dtype MECHANICS), with the constants of
    a ``ParachuteParams`` filled in if given. The kernels take this array (not its element:
    numba unboxes a one-record array much faster than a record) and read ``params[0]``."""
    record = np.zeros(1, dtype=MECHANICS)
    if params is not None:
        p = record[0]
        p["cargo_mass"] = params.cargo_mass
        p["cord_stiffness"] = params.cord_stiffness
        p["cord_damping"] = params.cord_damping
        p["gravity"] = params.gravity
        p["air_density"] = params.air_density
        p["wind"] = params.wind
        p["rest_length"] = params.cord_rest_length
    return record


class CordState(NamedTuple):
    """The two cords for a state (SI units; index 0: cord 1, 1: cord 2)."""

    length: tuple        # stretched lengths h_i, m
    tension: tuple       # tensions T_i >= 0, N (Eq. 1, with damping)
    direction: tuple     # unit vectors e_i from the cargo toward rod end i
    rate: tuple          # dh_i/dt, m/s, including the ends' motion in the body frame
    rigid_rate: tuple    # dh_i/dt from the rigid motion alone (drives the damping), m/s


@njit(cache=True)
def _cord(y, p, i, tau, cs, sn):
    om = y[7]
    b, rate = p.body.ends, p.body_rate.ends
    bx = b[i, 0] + tau * rate[i, 0]
    by = b[i, 1] + tau * rate[i, 1]
    px = cs * bx - sn * by
    py = sn * bx + cs * by
    dx = y[0] + px - y[3]
    dy = y[1] + py - y[4]
    h = np.hypot(dx, dy)
    ex = dx / h
    ey = dy / h
    # rate of stretch from the rigid motion, and from the end's own motion in the body
    # frame; the damping force uses the rigid part (an explicit coupling of damping with
    # the quasi-static shape would be unstable for c * compliance > dt)
    hdot = ex * (y[5] - om * py - y[8]) + ey * (y[6] + om * px - y[9])
    rbx = rate[i, 0]
    rby = rate[i, 1]
    hdot_shape = ex * (cs * rbx - sn * rby) + ey * (sn * rbx + cs * rby)
    t = cord_tension(h, p.rest_length[i], p.cord_stiffness, p.cord_damping * hdot)
    return h, t, ex, ey, hdot + hdot_shape, hdot


@njit(cache=True)
def cord_forces(y, params, tau=0.0):
    """Cord geometry and tensions (Eqs. 1, 14) for state y and parameters ``params`` (a
    MECHANICS record array of one), with the rod ends taken at the time ``tau`` (s) in the
    step: a CordState."""
    return _cord_state(y, params[0], tau)


@njit(cache=True)
def _cord_state(y, p, tau):
    cs = np.cos(y[2])
    sn = np.sin(y[2])
    h1, t1, e1x, e1y, r1, q1 = _cord(y, p, 0, tau, cs, sn)
    h2, t2, e2x, e2y, r2, q2 = _cord(y, p, 1, tau, cs, sn)
    return CordState((h1, h2), (t1, t2), ((e1x, e1y), (e2x, e2y)), (r1, r2), (q1, q2))


@njit(cache=True)
def solve_mass_matrix(mt, a02, a12, inertia, am, r0, r1, r2):
    """Accelerations (a_x, a_y, alpha) from the canopy's symmetric 3x3 mass matrix
    [[mt, 0, a02], [0, mt, a12], [a02, a12, I]] plus the added-mass tensor ``am`` (3, 3),
    for the generalized forces (r0, r1, r2): by the Schur complement on the rotation when
    there is no added mass, by Cramer's rule otherwise."""
    axx, axy, ayy = am[0, 0], am[0, 1], am[1, 1]
    axr, ayr, arr = am[0, 2], am[1, 2], am[2, 2]
    if axx == 0.0 and axy == 0.0 and ayy == 0.0 and axr == 0.0 and ayr == 0.0 and arr == 0.0:
        s = inertia - (a02 * a02 + a12 * a12) / mt
        alpha = (r2 - (a02 * r0 + a12 * r1) / mt) / s
        return (r0 - a02 * alpha) / mt, (r1 - a12 * alpha) / mt, alpha
    m00 = mt + axx
    m01 = axy
    m11 = mt + ayy
    m02 = a02 + axr
    m12 = a12 + ayr
    m22 = inertia + arr
    c00 = m11 * m22 - m12 * m12
    c01 = m02 * m12 - m01 * m22
    c02 = m01 * m12 - m02 * m11
    c11 = m00 * m22 - m02 * m02
    c12 = m01 * m02 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    det = m00 * c00 + m01 * c01 + m02 * c02
    return ((c00 * r0 + c01 * r1 + c02 * r2) / det, (c01 * r0 + c11 * r1 + c12 * r2) / det,
            (c02 * r0 + c12 * r1 + c22 * r2) / det)


@njit(cache=True)
def kinetic_energy(y, body, rod_mass, cargo_mass, wx, wy):
    """Kinetic energy (J) of the rigid canopy (rod of mass rod_mass with the shape entries
    ``body``, the float view (8,) of a BODY record), its entrained air (relative to the wind
    (wx, wy), m/s) and the cargo for the state y. The time derivative of this is ``rhs``'s
    ``dkin``."""
    cs = np.cos(y[2])
    sn = np.sin(y[2])
    cx = cs * body[_COM_X] - sn * body[_COM_X + 1]
    cy = sn * body[_COM_X] + cs * body[_COM_X + 1]
    vx, vy, om = y[5], y[6], y[7]
    rvx = vx - wx
    rvy = vy - wy
    hm = 0.5 * rod_mass
    ha = 0.5 * body[_AIR_MASS]
    hc = 0.5 * cargo_mass
    return (hm * vx * vx + hm * vy * vy + rod_mass * om * (cx * vy - cy * vx)
            + 0.5 * body[_INERTIA] * om * om + (ha * rvx * rvx + ha * rvy * rvy)
            + (hc * y[8] * y[8] + hc * y[9] * y[9]))


@njit(cache=True)
def _cords_and_weight(p, c, tau, cs, sn, cx):
    """Eqs. (12)-(15): the force (x, y) and moment about O on the canopy of the cords,
    which pull the rod ends toward the cargo, and of the rod's weight (centre of mass at
    x offset cx from O)."""
    mr, g = p.rod_mass, p.gravity
    b, rate = p.body, p.body_rate
    t1, t2 = c.tension
    (e1x, e1y), (e2x, e2y) = c.direction
    fx = -t1 * e1x - t2 * e2x
    fy = -t1 * e1y - t2 * e2y - mr * g
    b1x = b.ends[0, 0] + tau * rate.ends[0, 0]
    b1y = b.ends[0, 1] + tau * rate.ends[0, 1]
    b2x = b.ends[1, 0] + tau * rate.ends[1, 0]
    b2y = b.ends[1, 1] + tau * rate.ends[1, 1]
    p1x = cs * b1x - sn * b1y
    p1y = sn * b1x + cs * b1y
    p2x = cs * b2x - sn * b2y
    p2y = sn * b2x + cs * b2y
    mo = -(p1x * t1 * e1y - p1y * t1 * e1x) - (p2x * t2 * e2y - p2y * t2 * e2x) - cx * mr * g
    return fx, fy, mo


@njit(cache=True)
def _kinetic_rate(y, mr, mair, mdot, rvx, rvy, c, cdot, inertia, idot, acc, acc_cargo, mc):
    """d/dt of :func:`kinetic_energy` along the motion: rod (centre of mass c from O moving
    at cdot in the body frame), entrained air (mass mair, rate mdot), cargo."""
    vx, vy, om = y[5], y[6], y[7]
    cx, cy = c
    cdx, cdy = cdot
    ax, ay, alpha = acc
    acx, acy = acc_cargo
    vdotc_perp = -vx * cy + vy * cx  # V . (ez x c)
    adotc_perp = -ax * cy + ay * cx
    return (mr * (vx * ax + vy * ay) + mair * (rvx * ax + rvy * ay)
            + 0.5 * mdot * (rvx * rvx + rvy * rvy)
            + mr * (alpha * vdotc_perp + om * adotc_perp - om * om * (vx * cx + vy * cy)
                    + om * (-vx * cdy + vy * cdx))
            + inertia * om * alpha + 0.5 * idot * om * om
            + mc * (y[8] * acx + y[9] * acy))


@njit(cache=True)
def rhs(y, params, tau=0.0):
    """Time derivative of the state y at the time tau (s) after the start of the step, for
    the parameters ``params`` (a MECHANICS record array of one).

    The shape entries (entrained air mass, inertia, centre of mass, rod ends) move linearly
    in tau at their rates ``p.body_rate``, the aerodynamic products at theirs (zero for a
    model whose loads are frozen in a step; :func:`parachute_env.aero.force_law.aero_force`),
    plus a frozen force and moment. The equations are Lagrange's for the rod's kinetic
    energy with its deformation velocity kept to first order (docs/model.md), which keeps
    them Galilean invariant: a Coriolis force -2 m_r omega e_z x dc/dt and a torque
    -dI/dt omega. The air is captured at rest relative to the wind (the d(m)/dt V term of
    d(m V)/dt, Eqs. 17, 27-28); released air leaves at the canopy's velocity.

    Entries 10-12 of y accumulate the work (J) of the non-conservative terms, so that
    kinetic + elastic + bending + gravitational energy minus their sum is conserved: the
    aerodynamic loads, the mass change (energy given to the captured air or taken away by the
    released air, and the rod's exchange with the deformation motion that the quasi-static
    shape omits) and the cords' damping (with the no-push clamp).
    """
    p = params[0]
    cs = np.cos(y[2])
    sn = np.sin(y[2])
    om = y[7]
    mr = p.rod_mass
    b, rate = p.body, p.body_rate
    mair = b.air_mass + tau * rate.air_mass
    # air is captured at rest relative to the wind (a force -dm/dt (V - wind)); released air
    # leaves with the canopy's velocity (no force); the air mass cannot become negative
    mdot = rate.air_mass
    if mair <= 0.0:
        mair = 0.0
        mdot = 0.0
    mt = mr + mair
    g = p.gravity
    bcx = b.com[0] + tau * rate.com[0]
    bcy = b.com[1] + tau * rate.com[1]
    cx = cs * bcx - sn * bcy
    cy = sn * bcx + cs * bcy
    rbx = rate.com[0]
    rby = rate.com[1]
    cdx = cs * rbx - sn * rby
    cdy = sn * rbx + cs * rby
    c = _cord_state(y, p, tau)
    t1, t2 = c.tension
    (e1x, e1y), (e2x, e2y) = c.direction
    fx, fy, mo = _cords_and_weight(p, c, tau, cs, sn, cx)
    rvx = y[5] - p.wind[0]
    rvy = y[6] - p.wind[1]
    # Eqs. (26)-(28): drag, lift and pitching moment
    faero_x, faero_y, maero = aero_force(p.aero, p.air_density, rvx, rvy, tau)
    fx += faero_x
    fy += faero_y
    mo += maero
    # Lagrange's equations with the shape moving at its rates (first order in them):
    # translation  mt a + mr alpha ez x c = F + mr omega^2 c - 2 mr omega ez x cdot - capture (V-w)
    # rotation     I alpha + mr c x a = M - Idot omega
    capture = mdot if mdot > 0.0 else 0.0
    idot = rate.inertia
    r0 = fx + mr * om * om * cx + 2.0 * mr * om * cdy - capture * rvx
    r1 = fy + mr * om * om * cy - 2.0 * mr * om * cdx - capture * rvy
    r2 = mo - idot * om
    a02 = -mr * cy
    a12 = mr * cx
    inertia = b.inertia + tau * rate.inertia
    ax, ay, alpha = solve_mass_matrix(mt, a02, a12, inertia, p.aero.added_mass, r0, r1, r2)
    # the implicit acceleration reaction of the added-mass tensor (an aerodynamic load)
    fax, fay, mar = acceleration_reaction(p.aero, ax, ay, alpha)
    mc = p.cargo_mass
    acx = (t1 * e1x + t2 * e2x) / mc
    acy = (t1 * e1y + t2 * e2y) / mc - g
    # power balance: p_mass = d(kinetic_energy)/dt - power of the applied forces
    vx, vy = y[5], y[6]
    dkin = _kinetic_rate(y, mr, mair, mdot, rvx, rvy, (cx, cy), (cdx, cdy), inertia, idot,
                         (ax, ay, alpha), (acx, acy), mc)
    p_reaction = fax * vx + fay * vy + mar * om
    p_applied = fx * vx + fy * vy + mo * om + p_reaction + mc * (y[8] * acx + y[9] * acy)
    p_cord = 0.0
    for i in range(2):
        stretch = max(c.length[i] - p.rest_length[i], 0.0)
        p_cord -= (c.tension[i] - p.cord_stiffness * stretch) * c.rate[i]
    dy = np.empty(N_STATE)
    dy[0] = y[5]
    dy[1] = y[6]
    dy[2] = y[7]
    dy[3] = y[8]
    dy[4] = y[9]
    dy[5] = ax
    dy[6] = ay
    dy[7] = alpha
    dy[8] = acx
    dy[9] = acy
    dy[10] = faero_x * vx + faero_y * vy + maero * om + p_reaction
    dy[11] = dkin - p_applied
    dy[12] = p_cord
    return dy


# Dormand-Prince 5(4) tableau
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0,
                                -5103.0 / 18656.0)
_B1, _B3, _B4, _B5, _B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
_E1, _E3, _E4, _E5, _E6, _E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0,
                                -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0)


@njit(cache=True)
def integrate(y0, params, duration, h_hint, rtol, atol, max_steps):
    """Integrate the ODE over ``duration`` seconds with adaptive Dormand-Prince 5(4).

    Returns (y, h_next, n_steps, status). ``h_hint`` is the first trial step (s).
    """
    y = y0.copy()
    t = 0.0
    hn = h_hint if h_hint > 0.0 else duration
    k1 = rhs(y, params, t)
    n = 0
    while t < duration:
        if n >= max_steps:
            return y, hn, n, ODE_TOO_MANY_STEPS
        last = t + hn >= duration * (1.0 - 1e-12)
        h = duration - t if last else hn
        k2 = rhs(y + h * (_A21 * k1), params, t + _C2 * h)
        k3 = rhs(y + h * (_A31 * k1 + _A32 * k2), params, t + _C3 * h)
        k4 = rhs(y + h * (_A41 * k1 + _A42 * k2 + _A43 * k3), params, t + _C4 * h)
        k5 = rhs(y + h * (_A51 * k1 + _A52 * k2 + _A53 * k3 + _A54 * k4), params,
                 t + _C5 * h)
        k6 = rhs(y + h * (_A61 * k1 + _A62 * k2 + _A63 * k3 + _A64 * k4 + _A65 * k5), params,
                 t + h)
        ynew = y + h * (_B1 * k1 + _B3 * k3 + _B4 * k4 + _B5 * k5 + _B6 * k6)
        k7 = rhs(ynew, params, t + h)
        err = h * (_E1 * k1 + _E3 * k3 + _E4 * k4 + _E5 * k5 + _E6 * k6 + _E7 * k7)
        enorm = 0.0
        for i in range(10):
            sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
            e = abs(err[i]) / sc
            if e > enorm:
                enorm = e
        n += 1
        if not np.isfinite(enorm):
            hn = 0.25 * h
            if hn < 1e-14 * duration:
                return y, hn, n, ODE_NONFINITE
            continue
        if enorm <= 1.0:
            t = duration if last else t + h
            y = ynew
            k1 = k7
            fac = 5.0 if enorm == 0.0 else min(5.0, 0.9 * enorm ** -0.2)
            hn = max(hn, h * fac) if last else h * fac
        else:
            hn = h * max(0.2, 0.9 * enorm ** -0.2)
    return y, hn, n, ODE_OK
