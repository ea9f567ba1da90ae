"""PROTOTYPE, NOT PART OF THE PACKAGE: the most stable vortex coupling tried so far.

Kept so that the next attempt at ``aero="vortex"`` (issue 4) starts from it; see the
CHANGELOG's known problems and the session note. Run it with

    python docs/experiments/vortex_coupling_prototype.py

It couples :class:`parachute_env.flow.VortexFlow` to the simulator in physical time; the
mechanics carries the isotropic flat-plate added mass and added inertia implicitly (through
``Aerodynamics.added_mass``), the loads handed over are the flow's plus m_a a + I_a alpha of
the last step (``AeroLoads.force``/``moment``), the rod's pressure is taken without the
flat-plate acceleration pressure, only the rigid rotation is given to the flow as body
velocity, and loads and pressure are under-relaxed (0.2). Paper simulation 1 runs 200 s at
about 2 ms a step; the pitch decays from 1 to 0.3 deg until about 60 s, then a growing pitch
oscillation (10-19 deg) appears, with or without merging. kappa is fixed at 0.6 here.

Original docstring:
Vortex-method aerodynamics (Sec. IV): the 2D flow around the current rod, coupled.

The flow is computed in the frame that translates with O (axes parallel to the inertial
ones), in physical time: free stream wind - V, the whole rod (end 2 over O to end 1) as the
body, and the rod's rotation and deformation between steps as the body's point velocities.
Its 2D loads per unit span become 3D loads with the scaling of the model notes, kappa A_h / c
(kappa A_v / c for the lift): D = q kappa C_D,2D A_h (Eq. 28), F_L = q kappa C_L,2D A_v
(Eq. 27), M_fs = q kappa C_M,2D A_h c (Eq. 26), and the pressure on the rod (Eq. 29)
kappa (A_h / c) dp(s).

**Added mass.** The flow's force contains its acceleration reaction: scaled to 3D, the
canopy's added mass is some 30 t and its added moment of inertia some 1.5e6 kg m^2, twenty
and a hundred and fifty times those of the canopy itself. Applied explicitly, one step late,
they make the coupling unstable. So the mechanics carries them implicitly (``added_mass``:
the 2D flat-plate values rho pi (l/2)^2 and rho pi (l/2)^4 / 8 of the rim chord l, scaled
like the loads), in place of the paper's entrained air rho_A V(t), and the loads handed to the
ODE are the flow's minus that reaction, m_a a + I_a alpha added back with the last step's
accelerations. The plate has no added mass along itself; the isotropic one in the mechanics
is compensated explicitly, with a loop gain m_a / (m + m_a) < 1, so it stays stable.

The loads are frozen during a step (``smooth = False``), as the paper did.
"""

from __future__ import annotations

import math

import numpy as np

from parachute_env.aero.base import Aerodynamics, AeroLoads, Kinematics
from parachute_env.aero.lumped import stream_direction_body
from parachute_env.flow import FlowConfig, VortexFlow
from parachute_env.params import ParachuteParams
from parachute_env.physics.canopy import CanopyShape, rotation

__all__ = ["VortexAero"]


class VortexAero(Aerodynamics):
    """Vortex-method loads on the canopy.

    Parameters
    ----------
    params : ParachuteParams
        Uses air_density, kinematic_viscosity (the random walk), kappa_3d, nodes_per_half.
    fidelity : str
        "fast" (at most 1000 vortices, default) or "paper" (6000).
    rng : numpy.random.Generator, optional
        Drives the random walk; by default one from ``seed`` at every reset.
    seed : int
        Seed used when no Generator is given.
    **config
        Other :class:`FlowConfig` fields.
    """

    name = "vortex"
    smooth = False

    def __init__(self, params: ParachuteParams, fidelity: str = "fast", rng=None, seed: int = 0,
                 relaxation: float = 0.2, relax_force: float = 1.0, **config):
        self.params = params
        self.config = FlowConfig.fidelity(fidelity, density=params.air_density,
                                          viscosity=params.kinematic_viscosity, **config)
        self._rng_given = rng
        self.seed = seed
        self.relaxation = float(relaxation)
        self.relax_force = float(relax_force)
        self.flow: VortexFlow | None = None
        n = params.nodes_per_half
        # arc-length fractions of the two halves' nodes along the whole rod (end 2 -> end 1)
        self._f1 = 0.5 + 0.5 * np.linspace(0.0, 1.0, n)
        self._f2 = 0.5 - 0.5 * np.linspace(0.0, 1.0, n)

    # ------------------------------------------------------------------ added mass
    def _added(self, shape: CanopyShape) -> tuple[float, float, float]:
        """(3D scale kappa A_h / c, added mass kg, added moment of inertia kg m^2)."""
        tips = shape.tips
        half = 0.5 * float(np.hypot(*(tips[0] - tips[1])))
        scale = 0.6 * math.pi * shape.rim_radius / 2.0  # kappa (pi a c/2)/c
        rho = self.params.air_density
        return scale, scale * rho * math.pi * half**2, scale * rho * math.pi * half**4 / 8.0

    def added_mass(self, shape: CanopyShape) -> tuple[float, float]:
        _, mass, inertia = self._added(shape)
        return mass, inertia

    # ------------------------------------------------------------------ steps
    def _body(self, kin: Kinematics) -> np.ndarray:
        return kin.shape.whole @ rotation(kin.pitch).T

    def reset(self, kinematics: Kinematics) -> AeroLoads:
        rng = self._rng_given if self._rng_given is not None else np.random.default_rng(self.seed)
        self._body_last = self._body(kinematics)
        self.flow = VortexFlow(self._body_last, self.config, rng=rng)
        self.flow.start(kinematics.free_stream)
        self._stream = kinematics.free_stream.copy()
        self._rate = kinematics.pitch_rate
        return self._loads(kinematics, np.zeros(2), 0.0, np.zeros(self.config.n_panels), 0.0)

    def advance(self, dt: float, kinematics: Kinematics) -> AeroLoads:
        kin = kinematics
        body = self._body(kin)
        stream = kin.free_stream
        # the rod's rigid rotation about O; its deformation is quasi-static (geometry only)
        rigid = kin.pitch_rate * np.column_stack([-body[:, 1], body[:, 0]])
        loads = self.flow.advance(dt, stream, body_xy=body, body_velocity=rigid)
        self._body_last = body
        # accelerations of the canopy relative to the air over the step
        accel = -(stream - self._stream) / dt
        alpha = (kin.pitch_rate - self._rate) / dt
        self._stream = stream.copy()
        self._rate = kin.pitch_rate
        return self._loads(kin, loads.force, loads.moment, loads.pressure_jump, loads.width,
                           accel, alpha, loads.n_vortices)

    def _loads(self, kin, force2d, moment2d, dp2d, width, accel=None, alpha=0.0, nv=0):
        shape = kin.shape
        scale, m_add, i_add = self._added(shape)
        area = shape.projected_area(stream_direction_body(kin))
        u = kin.free_stream
        speed = float(np.hypot(*u))
        d = u / speed if speed > 0.0 else np.array([0.0, 1.0])
        e = np.array([-d[1], d[0]])
        side = 0.6 * shape.side_area / width if width > 0.0 else 0.0
        f3 = scale * (force2d @ d) * d + side * (force2d @ e) * e
        m3 = scale * moment2d
        # the mechanics carries the added mass: hand over the flow's loads without it
        force = f3 + (m_add * accel if accel is not None else 0.0)
        moment = m3 + i_add * alpha
        q = 0.5 * self.params.air_density * speed * speed
        # pressure per node of each half, positive along that half's left normal from O
        nodes = self.flow.nodes
        seg = np.hypot(*np.diff(nodes, axis=0).T)
        s_mid = (np.concatenate([[0.0], np.cumsum(seg)[:-1]]) + 0.5 * seg) / seg.sum()
        # ... and the rod's quasi-static shape is loaded without the acceleration pressure
        # (flat plate of the rim chord: 2 rho (n . a) sqrt(h^2 - xi^2) + rho alpha xi sqrt(...))
        if accel is not None:
            body = self._body(kin)
            chord = body[-1] - body[0]
            lc = float(np.hypot(*chord))
            nc = np.array([-chord[1], chord[0]]) / lc
            mid = 0.5 * (nodes[:-1] + nodes[1:])
            tang = np.diff(nodes, axis=0) / seg[:, None]
            normal = np.column_stack([-tang[:, 1], tang[:, 0]])
            xi = (mid - 0.5 * (body[0] + body[-1])) @ (chord / lc)
            root = np.sqrt(np.maximum(0.25 * lc * lc - xi * xi, 0.0))
            rho = self.params.air_density
            dp2d = dp2d + (2.0 * rho * (nc @ accel) + rho * alpha * xi) * root * (normal @ nc)
        dp = scale * dp2d
        q1 = np.interp(self._f1, s_mid, dp)
        q2 = -np.interp(self._f2, s_mid, dp)
        new = np.concatenate([np.asarray(force, dtype=float), [moment], q1, q2])
        if accel is None or self.relaxation >= 1.0:
            self._relaxed = new
        else:
            w = np.full(new.size, self.relaxation)
            w[:3] = self.relax_force
            self._relaxed = self._relaxed + w * (new - self._relaxed)
        r = self._relaxed
        n = q1.size
        # coefficients of the loads handed to the mechanics (relaxed, without the acceleration
        # reaction): 3D over q A_h (A_v for the lift), 2D = 3D / kappa
        cd = float(r[:2] @ d) / (q * area) if q * area > 0.0 else 0.0
        cl = float(r[:2] @ e) / (q * shape.side_area) if q * shape.side_area > 0.0 else 0.0
        cd2 = cd / 0.6
        cl2 = cl / 0.6
        return AeroLoads(drag_area=0.0, force=r[:2].copy(), moment=float(r[2]),
                         drag_coefficient=cd, lift_coefficient=cl, projected_area=area,
                         normal_load=(r[3:3 + n].copy(), r[3 + n:].copy()),
                         extras={"drag_coefficient_2d": cd2, "lift_coefficient_2d": cl2,
                                 "n_vortices": int(nv), "added_mass": m_add})


if __name__ == "__main__":
    from parachute_env.params import paper_initial_state, paper_params
    from parachute_env.simulator import Simulator

    params = paper_params(1)
    sim = Simulator(params, paper_initial_state(1),
                    aero=VortexAero(params, relaxation=0.2, relax_force=0.2))
    for step in range(2000):
        st = sim.step(0.1)
        if step % 100 == 0:
            print(f"t = {st.time:6.1f} s  pitch = {np.degrees(st.pitch):+6.2f} deg  "
                  f"v = {st.canopy_velocity[1]:+5.2f} m/s  vortices = {st.aero['n_vortices']}")
