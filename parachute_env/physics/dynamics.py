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
step (Sec. V), the dynamic pressure is not.

The integrator is Dormand-Prince 5(4) with adaptive steps (the paper used a 6th-order
Runge-Kutta at relative error 1e-4).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernels import cord_tension

# layout of the frozen-parameter vector pv
P_MROD, P_MAIR, P_INERTIA, P_BCX, P_BCY = 0, 1, 2, 3, 4
P_B1X, P_B1Y, P_B2X, P_B2Y = 5, 6, 7, 8
P_MCARGO, P_K, P_H01, P_H02, P_DAMP, P_G = 9, 10, 11, 12, 13, 14
P_RHOA, P_CDA, P_CLA, P_CMAC, P_WINDX, P_WINDY = 15, 16, 17, 18, 19, 20
N_PARAMS = 21

ODE_OK = 0
ODE_TOO_MANY_STEPS = 1
ODE_NONFINITE = 2


@njit(cache=True)
def cord_forces(y, pv):
    """Cord geometry and tensions for state y.

    Returns (h1, h2, T1, T2, e1x, e1y, e2x, e2y, hdot1, hdot2): lengths (m), tensions (N, >= 0),
    the unit vectors from the cargo toward rod end i, and the lengths' rates (m/s).
    """
    cs = np.cos(y[2])
    sn = np.sin(y[2])
    om = y[7]
    out = np.empty(10)
    for i in range(2):
        bx = pv[P_B1X + 2 * i]
        by = pv[P_B1Y + 2 * i]
        px = cs * bx - sn * by
        py = sn * bx + cs * by
        dx = y[0] + px - y[3]
        dy = y[1] + py - y[4]
        h = np.hypot(dx, dy)
        ex = dx / h
        ey = dy / h
        vtx = y[5] - om * py - y[8]
        vty = y[6] + om * px - y[9]
        hdot = ex * vtx + ey * vty
        t = cord_tension(h, pv[P_H01 + i], pv[P_K], pv[P_DAMP] * hdot)
        out[i] = h
        out[2 + i] = t
        out[4 + 2 * i] = ex
        out[5 + 2 * i] = ey
        out[8 + i] = hdot
    return out


@njit(cache=True)
def rhs(y, pv):
    """Time derivative of the 10-vector y (see module docstring)."""
    cs = np.cos(y[2])
    sn = np.sin(y[2])
    om = y[7]
    mr = pv[P_MROD]
    mt = mr + pv[P_MAIR]
    g = pv[P_G]
    cx = cs * pv[P_BCX] - sn * pv[P_BCY]
    cy = sn * pv[P_BCX] + cs * pv[P_BCY]
    c = cord_forces(y, pv)
    t1, t2 = c[2], c[3]
    e1x, e1y, e2x, e2y = c[4], c[5], c[6], c[7]
    fx = -t1 * e1x - t2 * e2x
    fy = -t1 * e1y - t2 * e2y - mr * g
    p1x = cs * pv[P_B1X] - sn * pv[P_B1Y]
    p1y = sn * pv[P_B1X] + cs * pv[P_B1Y]
    p2x = cs * pv[P_B2X] - sn * pv[P_B2Y]
    p2y = sn * pv[P_B2X] + cs * pv[P_B2Y]
    mo = -(p1x * t1 * e1y - p1y * t1 * e1x) - (p2x * t2 * e2y - p2y * t2 * e2x) - cx * mr * g
    # aerodynamics: free stream u = wind - V
    ux = pv[P_WINDX] - y[5]
    uy = pv[P_WINDY] - y[6]
    umag = np.hypot(ux, uy)
    if umag > 0.0:
        q = 0.5 * pv[P_RHOA] * umag
        fx += q * (pv[P_CDA] * ux - pv[P_CLA] * uy)
        fy += q * (pv[P_CDA] * uy + pv[P_CLA] * ux)
        mo += q * umag * pv[P_CMAC]
    # mass matrix [[mt, 0, -mr cy], [0, mt, mr cx], [-mr cy, mr cx, I]] a = rhs
    r0 = fx + mr * om * om * cx
    r1 = fy + mr * om * om * cy
    r2 = mo
    a02 = -mr * cy
    a12 = mr * cx
    inertia = pv[P_INERTIA]
    # Schur complement on the rotation
    s = inertia - (a02 * a02 + a12 * a12) / mt
    alpha = (r2 - (a02 * r0 + a12 * r1) / mt) / s
    ax = (r0 - a02 * alpha) / mt
    ay = (r1 - a12 * alpha) / mt
    mc = pv[P_MCARGO]
    dy = np.empty(10)
    dy[0] = y[5]
    dy[1] = y[6]
    dy[2] = y[7]
    dy[3] = y[8]
    dy[4] = y[9]
    dy[5] = ax
    dy[6] = ay
    dy[7] = alpha
    dy[8] = (t1 * e1x + t2 * e2x) / mc
    dy[9] = (t1 * e1y + t2 * e2y) / mc - g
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
def integrate(y0, pv, duration, h_hint, rtol, atol, max_steps):
    """Integrate the ODE over ``duration`` seconds with adaptive Dormand-Prince 5(4).

    Returns (y, h_next, n_steps, status). ``h_hint`` is the first trial step (s).
    """
    y = y0.copy()
    t = 0.0
    hn = h_hint if h_hint > 0.0 else duration
    k1 = rhs(y, pv)
    n = 0
    while t < duration:
        if n >= max_steps:
            return y, hn, n, ODE_TOO_MANY_STEPS
        last = t + hn >= duration * (1.0 - 1e-12)
        h = duration - t if last else hn
        k2 = rhs(y + h * (_A21 * k1), pv)
        k3 = rhs(y + h * (_A31 * k1 + _A32 * k2), pv)
        k4 = rhs(y + h * (_A41 * k1 + _A42 * k2 + _A43 * k3), pv)
        k5 = rhs(y + h * (_A51 * k1 + _A52 * k2 + _A53 * k3 + _A54 * k4), pv)
        k6 = rhs(y + h * (_A61 * k1 + _A62 * k2 + _A63 * k3 + _A64 * k4 + _A65 * k5), pv)
        ynew = y + h * (_B1 * k1 + _B3 * k3 + _B4 * k4 + _B5 * k5 + _B6 * k6)
        k7 = rhs(ynew, pv)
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
