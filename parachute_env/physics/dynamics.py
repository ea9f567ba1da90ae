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
# rates (per second) of the shape-dependent entries 1-8, for their linear extrapolation in a step
P_RATE = 21
# rates (per second) of the aerodynamic products P_CDA, P_CLA, P_CMAC (zero: frozen loads)
P_AERO_RATE = 29
# a frozen aerodynamic force (N, inertial axes) and moment about O (N m), added to the above
P_FX, P_FY, P_MZ = 32, 33, 34
# an added-mass tensor of the air (inertial axes, about O; frozen in a step): entries
# xx, xy, yy, x-rotation, y-rotation, rotation-rotation (kg, kg m, kg m^2). The mechanics
# carries its acceleration reaction -A (a_O, alpha) implicitly; zero for the lumped model.
P_AM = 35
N_PARAMS = 41
# state: 10 mechanical entries, then the accumulated work (J) of the aerodynamic loads, of the
# mass-matrix change (entrained air and rod mass redistribution) and of the cords' damping
N_STATE = 13

ODE_OK = 0
ODE_TOO_MANY_STEPS = 1
ODE_NONFINITE = 2


@njit(cache=True)
def cord_forces(y, pv, tau=0.0):
    """Cord geometry and tensions for state y.

    Returns (h1, h2, T1, T2, e1x, e1y, e2x, e2y, hdot1, hdot2, hdot_rigid1, hdot_rigid2):
    lengths (m), tensions (N, >= 0), the unit vectors from the cargo toward rod end i, the
    lengths' rates (m/s) including the ends' motion in the body frame (the rates in pv), and
    the rates from the rigid motion alone, which drive the damping. ``tau`` (s) is the time in
    the step at which the rod ends are taken.
    """
    cs = np.cos(y[2])
    sn = np.sin(y[2])
    om = y[7]
    out = np.empty(12)
    for i in range(2):
        bx = pv[P_B1X + 2 * i] + tau * pv[P_RATE + P_B1X - 1 + 2 * i]
        by = pv[P_B1Y + 2 * i] + tau * pv[P_RATE + P_B1Y - 1 + 2 * i]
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
        rbx = pv[P_RATE + P_B1X - 1 + 2 * i]
        rby = pv[P_RATE + P_B1Y - 1 + 2 * i]
        hdot_shape = ex * (cs * rbx - sn * rby) + ey * (sn * rbx + cs * rby)
        t = cord_tension(h, pv[P_H01 + i], pv[P_K], pv[P_DAMP] * hdot)
        out[i] = h
        out[2 + i] = t
        out[4 + 2 * i] = ex
        out[5 + 2 * i] = ey
        out[8 + i] = hdot + hdot_shape
        out[10 + i] = hdot
    return out


@njit(cache=True)
def shape_entry(pv, index, tau):
    """Entry ``index`` (one of P_MAIR..P_B2Y) of pv extrapolated to the time tau in the step."""
    return pv[index] + tau * pv[P_RATE + index - 1]


@njit(cache=True)
def rhs(y, pv, tau=0.0):
    """Time derivative of the state y at the time tau (s) after the start of the step.

    The shape-dependent entries of pv (entrained air mass, inertia, centre of mass, rod ends)
    move linearly in tau at their rates pv[P_RATE:P_AERO_RATE], the aerodynamic products at
    pv[P_AERO_RATE:P_FX] (zero for a model whose loads are frozen in a step), plus a frozen
    force and moment pv[P_FX:P_MZ + 1]. The equations are
    Lagrange's for the
    rod's kinetic energy with its deformation velocity kept to first order (docs/model.md),
    which keeps them Galilean invariant: a Coriolis force -2 m_r omega e_z x dc/dt and a
    torque -dI/dt omega. The air is captured at rest relative to the wind (the d(m)/dt V term
    of d(m V)/dt, Eqs. 17, 27-28); released air leaves at the canopy's velocity.

    Entries 10-12 of y accumulate the work (J) of the non-conservative terms, so that
    kinetic + elastic + bending + gravitational energy minus their sum is conserved: the
    aerodynamic loads, the mass change (energy given to the captured air or taken away by the
    released air, and the rod's exchange with the deformation motion that the quasi-static
    shape omits) and the cords' damping (with the no-push clamp).
    """
    cs = np.cos(y[2])
    sn = np.sin(y[2])
    om = y[7]
    mr = pv[P_MROD]
    mair = shape_entry(pv, P_MAIR, tau)
    # air is captured at rest relative to the wind (a force -dm/dt (V - wind)); released air
    # leaves with the canopy's velocity (no force); the air mass cannot become negative
    mdot = pv[P_RATE + P_MAIR - 1]
    if mair <= 0.0:
        mair = 0.0
        mdot = 0.0
    mt = mr + mair
    g = pv[P_G]
    bcx = shape_entry(pv, P_BCX, tau)
    bcy = shape_entry(pv, P_BCY, tau)
    cx = cs * bcx - sn * bcy
    cy = sn * bcx + cs * bcy
    rbx = pv[P_RATE + P_BCX - 1]
    rby = pv[P_RATE + P_BCY - 1]
    cdx = cs * rbx - sn * rby
    cdy = sn * rbx + cs * rby
    c = cord_forces(y, pv, tau)
    t1, t2 = c[2], c[3]
    e1x, e1y, e2x, e2y = c[4], c[5], c[6], c[7]
    fx = -t1 * e1x - t2 * e2x
    fy = -t1 * e1y - t2 * e2y - mr * g
    b1x = shape_entry(pv, P_B1X, tau)
    b1y = shape_entry(pv, P_B1Y, tau)
    b2x = shape_entry(pv, P_B2X, tau)
    b2y = shape_entry(pv, P_B2Y, tau)
    p1x = cs * b1x - sn * b1y
    p1y = sn * b1x + cs * b1y
    p2x = cs * b2x - sn * b2y
    p2y = sn * b2x + cs * b2y
    mo = -(p1x * t1 * e1y - p1y * t1 * e1x) - (p2x * t2 * e2y - p2y * t2 * e2x) - cx * mr * g
    rvx = y[5] - pv[P_WINDX]
    rvy = y[6] - pv[P_WINDY]
    # aerodynamics: free stream u = wind - V
    umag = np.hypot(rvx, rvy)
    maero = 0.0
    if umag > 0.0:
        q = 0.5 * pv[P_RHOA] * umag
        cda = pv[P_CDA] + tau * pv[P_AERO_RATE]
        cla = pv[P_CLA] + tau * pv[P_AERO_RATE + 1]
        faero_x = -q * (cda * rvx - cla * rvy)
        faero_y = -q * (cda * rvy + cla * rvx)
        maero = q * umag * (pv[P_CMAC] + tau * pv[P_AERO_RATE + 2])
        fx += faero_x
        fy += faero_y
        mo += maero
    else:
        faero_x = 0.0
        faero_y = 0.0
    faero_x += pv[P_FX]
    faero_y += pv[P_FY]
    maero += pv[P_MZ]
    fx += pv[P_FX]
    fy += pv[P_FY]
    mo += pv[P_MZ]
    # Lagrange's equations with the shape moving at its rates (first order in them):
    # translation  mt a + mr alpha ez x c = F + mr omega^2 c - 2 mr omega ez x cdot - capture (V-w)
    # rotation     I alpha + mr c x a = M - Idot omega
    capture = mdot if mdot > 0.0 else 0.0
    idot = pv[P_RATE + P_INERTIA - 1]
    r0 = fx + mr * om * om * cx + 2.0 * mr * om * cdy - capture * rvx
    r1 = fy + mr * om * om * cy - 2.0 * mr * om * cdx - capture * rvy
    r2 = mo - idot * om
    a02 = -mr * cy
    a12 = mr * cx
    inertia = shape_entry(pv, P_INERTIA, tau)
    axx, axy, ayy = pv[P_AM], pv[P_AM + 1], pv[P_AM + 2]
    axr, ayr, arr = pv[P_AM + 3], pv[P_AM + 4], pv[P_AM + 5]
    if axx == 0.0 and axy == 0.0 and ayy == 0.0 and axr == 0.0 and ayr == 0.0 and arr == 0.0:
        # Schur complement on the rotation
        s = inertia - (a02 * a02 + a12 * a12) / mt
        alpha = (r2 - (a02 * r0 + a12 * r1) / mt) / s
        ax = (r0 - a02 * alpha) / mt
        ay = (r1 - a12 * alpha) / mt
    else:
        # the symmetric 3x3 system with the added-mass tensor, by Cramer's rule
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
        ax = (c00 * r0 + c01 * r1 + c02 * r2) / det
        ay = (c01 * r0 + c11 * r1 + c12 * r2) / det
        alpha = (c02 * r0 + c12 * r1 + c22 * r2) / det
    # the implicit acceleration reaction of the added-mass tensor (an aerodynamic load)
    fax = -(axx * ax + axy * ay + axr * alpha)
    fay = -(axy * ax + ayy * ay + ayr * alpha)
    mar = -(axr * ax + ayr * ay + arr * alpha)
    mc = pv[P_MCARGO]
    acx = (t1 * e1x + t2 * e2x) / mc
    acy = (t1 * e1y + t2 * e2y) / mc - g
    # power balance: p_mass = d(rigid kinetic energy)/dt - power of the applied forces
    vx, vy = y[5], y[6]
    vdotc_perp = -vx * cy + vy * cx  # V . (ez x c)
    adotc_perp = -ax * cy + ay * cx
    dkin = (mr * (vx * ax + vy * ay) + mair * (rvx * ax + rvy * ay)
            + 0.5 * mdot * (rvx * rvx + rvy * rvy)
            + mr * (alpha * vdotc_perp + om * adotc_perp - om * om * (vx * cx + vy * cy)
                    + om * (-vx * cdy + vy * cdx))
            + inertia * om * alpha + 0.5 * idot * om * om
            + mc * (y[8] * acx + y[9] * acy))
    p_reaction = fax * vx + fay * vy + mar * om
    p_applied = fx * vx + fy * vy + mo * om + p_reaction + mc * (y[8] * acx + y[9] * acy)
    p_cord = 0.0
    for i in range(2):
        stretch = max(c[i] - pv[P_H01 + i], 0.0)
        p_cord -= (c[2 + i] - pv[P_K] * stretch) * c[8 + i]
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
def integrate(y0, pv, duration, h_hint, rtol, atol, max_steps):
    """Integrate the ODE over ``duration`` seconds with adaptive Dormand-Prince 5(4).

    Returns (y, h_next, n_steps, status). ``h_hint`` is the first trial step (s).
    """
    y = y0.copy()
    t = 0.0
    hn = h_hint if h_hint > 0.0 else duration
    k1 = rhs(y, pv, t)
    n = 0
    while t < duration:
        if n >= max_steps:
            return y, hn, n, ODE_TOO_MANY_STEPS
        last = t + hn >= duration * (1.0 - 1e-12)
        h = duration - t if last else hn
        k2 = rhs(y + h * (_A21 * k1), pv, t + _C2 * h)
        k3 = rhs(y + h * (_A31 * k1 + _A32 * k2), pv, t + _C3 * h)
        k4 = rhs(y + h * (_A41 * k1 + _A42 * k2 + _A43 * k3), pv, t + _C4 * h)
        k5 = rhs(y + h * (_A51 * k1 + _A52 * k2 + _A53 * k3 + _A54 * k4), pv,
                 t + _C5 * h)
        k6 = rhs(y + h * (_A61 * k1 + _A62 * k2 + _A63 * k3 + _A64 * k4 + _A65 * k5), pv,
                 t + h)
        ynew = y + h * (_B1 * k1 + _B3 * k3 + _B4 * k4 + _B5 * k5 + _B6 * k6)
        k7 = rhs(ynew, pv, t + h)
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
