"""The staggered rod-cord-cargo simulator of Sec. V.

Each call of :meth:`Simulator.step` advances the system by ``dt`` seconds in three parts:

1. the rigid-body ODE of canopy and cargo with the rod's shape and the aerodynamic loads
   frozen (Eqs. 12-15, 17, 26-28; :mod:`parachute_env.physics.dynamics`), integrated with an
   adaptive Dormand-Prince 5(4) Runge-Kutta;
2. the quasi-static rod shape (Eqs. 7, 29) from the new cord tensions, the rod weight and
   the pressure load, iterating shape and tension to convergence
   (:func:`parachute_env.physics.kernels.hanging_half`); the instantaneous change of the mass
   distribution conserves the canopy's linear and angular momentum (the d(m)/dt term of
   d(m V)/dt = F, with the captured air at rest relative to the wind);
3. the aerodynamic model, advanced with the new geometry and velocities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .aero import Aerodynamics, AeroLoads, Kinematics, make_aero
from .errors import ConvergenceError, InvalidParameterError, SimulationError
from .params import InitialState, ParachuteParams, SolverOptions, paper_initial_state, paper_params
from .physics import dynamics as dyn
from .physics import kernels
from .physics.canopy import CanopyShape, rotation
from .physics.elastica import solve_cantilever

__all__ = ["SimState", "Simulator"]


@dataclass(frozen=True)
class SimState:
    """A snapshot of the simulation (inertial frame, SI units). Arrays are copies.

    Attributes
    ----------
    time : float
        s.
    canopy_position, canopy_velocity : ndarray (2,)
        Position (m) and velocity (vx, vy; m/s) of the rod centre O.
    pitch, pitch_rate : float
        psi (rad) and its rate (rad/s).
    cargo_position, cargo_velocity : ndarray (2,)
        Cargo position (m, inertial) and velocity (m/s).
    cord_lengths, rest_lengths : ndarray (2,)
        Stretched and rest lengths of cords 1 and 2, m.
    tension : ndarray (2,)
        Cord tensions, N.
    shape : ndarray (2n - 1, 2)
        The whole rod in the inertial frame, from end 2 over O to end 1, m.
    drag_coefficient, lift_coefficient : float
        Current 3D coefficients of the aerodynamic model.
    projected_area : float
        A_h, m^2.
    volume : float
        Air volume held in the canopy, m^3.
    aero : dict
        The aerodynamic model's extra diagnostics.
    """

    time: float
    canopy_position: np.ndarray
    canopy_velocity: np.ndarray
    pitch: float
    pitch_rate: float
    cargo_position: np.ndarray
    cargo_velocity: np.ndarray
    cord_lengths: np.ndarray
    rest_lengths: np.ndarray
    tension: np.ndarray
    shape: np.ndarray
    drag_coefficient: float
    lift_coefficient: float
    projected_area: float
    volume: float
    aero: dict


_STATE_FIELDS = {f.name for f in fields(InitialState)}


class Simulator:
    """The coupled rod-cord-cargo system with a pluggable aerodynamic model.

    Parameters
    ----------
    params : ParachuteParams
        Physical parameters.
    initial_state : InitialState, optional
        Initial condition; the cargo position is relative to O. Default: the paper's
        simulation 1.
    aero : str or Aerodynamics
        ``"lumped"`` (Eq. 17) or a model instance.
    options : SolverOptions, optional
        Tolerances of the ODE and the shape iteration.
    """

    def __init__(self, params: ParachuteParams, initial_state: InitialState | None = None,
                 aero: str | Aerodynamics = "lumped", options: SolverOptions | None = None):
        if not isinstance(params, ParachuteParams):
            raise InvalidParameterError("params", params, "must be a ParachuteParams")
        self.params = params
        self.initial_state = initial_state if initial_state is not None else InitialState()
        if not isinstance(self.initial_state, InitialState):
            raise InvalidParameterError("initial_state", initial_state,
                                        "must be an InitialState")
        self.options = options if options is not None else SolverOptions()
        self.aero = make_aero(aero, params)
        p = params
        self._seg = p.half_length / (p.nodes_per_half - 1)
        self._weight = p.rod_density * p.gravity
        self._zero_load = np.zeros(p.nodes_per_half)
        self._wind = np.asarray(p.wind, dtype=float)
        self.reset()

    @classmethod
    def paper(cls, simulation: int = 1, aero: str | Aerodynamics = "lumped",
              options: SolverOptions | None = None, **overrides) -> Simulator:
        """The paper's simulation 1 or 2 (Sec. V). Overrides may name ParachuteParams or
        InitialState fields (``pitch=0.1``, ``cargo_mass=800``, ...)."""
        state_kw = {k: v for k, v in overrides.items() if k in _STATE_FIELDS}
        param_kw = {k: v for k, v in overrides.items() if k not in _STATE_FIELDS}
        return cls(paper_params(simulation, **param_kw),
                   paper_initial_state(simulation, **state_kw), aero=aero, options=options)

    # ------------------------------------------------------------------ set-up
    def reset(self) -> SimState:
        """Return to the initial state: shape from the initial cords without flow, then the
        aerodynamic model's initial loads."""
        s0 = self.initial_state
        p = self.params
        y = np.zeros(10)
        y[0:2] = s0.canopy_position
        y[2] = s0.pitch
        y[3:5] = np.asarray(s0.canopy_position) + np.asarray(s0.cargo_position)
        y[5:7] = s0.canopy_velocity
        y[7] = s0.pitch_rate
        y[8:10] = s0.cargo_velocity
        self._time = 0.0
        self._rest = np.array([p.cord_rest_length, p.cord_rest_length])
        self._theta_rel = [np.zeros(p.nodes_per_half - 1), np.zeros(p.nodes_per_half - 1)]
        self._h_hint = 0.0
        self._shape = CanopyShape.straight(p.half_length, p.nodes_per_half, p.rod_density)
        self._pv = np.zeros(dyn.N_PARAMS)
        self._pv[dyn.P_MCARGO] = p.cargo_mass
        self._pv[dyn.P_K] = p.cord_stiffness
        self._pv[dyn.P_DAMP] = p.cord_damping
        self._pv[dyn.P_G] = p.gravity
        self._pv[dyn.P_RHOA] = p.air_density
        self._pv[dyn.P_WINDX:dyn.P_WINDY + 1] = self._wind
        self._set_rest(self._rest)
        self._set_shape_params(self._shape)
        shape, theta = self._solve_shape(y, None)
        self._theta_rel = theta
        self._shape = shape
        self._set_shape_params(shape)
        self._y = y
        self._loads = self.aero.reset(self._kinematics(shape))
        self._set_loads(self._loads)
        self._state = self._make_state()
        return self._state

    def _set_rest(self, rest):
        self._pv[dyn.P_H01] = rest[0]
        self._pv[dyn.P_H02] = rest[1]

    def _set_shape_params(self, shape: CanopyShape):
        pv = self._pv
        pv[dyn.P_MROD] = shape.mass
        pv[dyn.P_MAIR] = self.params.air_density * max(shape.volume, 0.0)
        pv[dyn.P_INERTIA] = shape.inertia
        pv[dyn.P_BCX], pv[dyn.P_BCY] = shape.com
        pv[dyn.P_B1X], pv[dyn.P_B1Y] = shape.half1[-1]
        pv[dyn.P_B2X], pv[dyn.P_B2Y] = shape.half2[-1]

    def _set_loads(self, loads: AeroLoads):
        for name, value in (("drag_area", loads.drag_area), ("lift_area", loads.lift_area),
                            ("moment_volume", loads.moment_volume)):
            if not math.isfinite(value):
                raise SimulationError(f"aerodynamic model returned {name}={value}")
        self._pv[dyn.P_CDA] = loads.drag_area
        self._pv[dyn.P_CLA] = loads.lift_area
        self._pv[dyn.P_CMAC] = loads.moment_volume

    def _kinematics(self, shape: CanopyShape, previous: CanopyShape | None = None) -> Kinematics:
        y = self._y
        return Kinematics(time=self._time, shape=shape,
                          previous_shape=previous if previous is not None else shape,
                          position=y[0:2].copy(), velocity=y[5:7].copy(), pitch=float(y[2]),
                          pitch_rate=float(y[7]), wind=self._wind)

    # ------------------------------------------------------------------ shape
    def _solve_shape(self, y, loads: AeroLoads | None):
        """Step 2: both halves' quasi-static shapes for the cargo at its new position."""
        p, o = self.params, self.options
        psi = y[2]
        rel = y[3:5] - y[0:2]
        cords = dyn.cord_forces(y, self._pv)
        halves, thetas = [], []
        for i in range(2):
            alpha = psi + (0.0 if i == 0 else math.pi)
            q = self._zero_load if loads is None or loads.normal_load is None \
                else loads.normal_load[i]
            damping = p.cord_damping * cords[8 + i]
            theta0 = self._theta_rel[i] + alpha
            th, _, status, _, pivot = kernels.hanging_half(
                theta0, alpha, self._seg, p.bending_stiffness, self._weight, q, rel[0], rel[1],
                p.cord_stiffness, self._rest[i], damping, o.shape_rtol, o.max_shape_iterations)
            if status != kernels.STATUS_CONVERGED or not pivot > 0.0:
                th = self._solve_half_robust(i, alpha, q, rel, damping)
            thetas.append(th - alpha)
            halves.append(kernels.rod_nodes(th, self._seg) @ rotation(psi))
        return CanopyShape(halves[0], halves[1], p.rod_density), thetas

    def _solve_half_robust(self, i, alpha, q, rel, damping):
        """Fallback of step 2: fixed-point shape-tension iteration with the continuation solver
        of :func:`solve_cantilever` (slow, rarely used)."""
        p, o = self.params, self.options
        shape = None
        tip = kernels.rod_nodes(self._theta_rel[i] + alpha, self._seg)[-1]
        for _ in range(o.max_shape_iterations):
            e = rel - tip
            h = math.hypot(e[0], e[1])
            t = kernels.cord_tension(h, self._rest[i], p.cord_stiffness, damping)
            shape = solve_cantilever(p.half_length, p.bending_stiffness, t * e / h, alpha, q,
                                     self._weight, p.nodes_per_half, initial=shape)
            moved = math.hypot(*(shape.tip - tip))
            tip = shape.tip
            if moved <= o.shape_rtol * self._seg:
                return shape.segment_angle
        raise ConvergenceError(
            f"shape-tension iteration of half rod {i + 1} did not converge in "
            f"{o.max_shape_iterations} iterations (rest length {self._rest[i]:.4g} m)")

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float, rest_lengths=None) -> SimState:
        """Advance by ``dt`` seconds; ``rest_lengths`` (m, two values) sets the cords' rest
        lengths from this step on. Returns the new state.

        Raises InvalidParameterError for a bad dt or rest lengths, ConvergenceError if the ODE
        or the shape iteration fails, SimulationError for a non-finite state. On an error the
        simulator keeps its last good state.
        """
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise InvalidParameterError("dt", dt, "must be a number") from None
        if not (math.isfinite(dt) and dt > 0.0):
            raise InvalidParameterError("dt", dt, "must be finite and > 0")
        if rest_lengths is not None:
            rest = np.asarray(rest_lengths, dtype=float)
            if rest.shape != (2,) or not np.all(np.isfinite(rest)) or np.any(rest <= 0.0):
                raise InvalidParameterError("rest_lengths", rest_lengths,
                                            "must be two finite lengths > 0 (m)")
            self._rest = rest.copy()
            self._set_rest(self._rest)
        o = self.options
        # 1. rigid-body ODE
        y, h_next, _, status = dyn.integrate(self._y, self._pv, dt, self._h_hint, o.ode_rtol,
                                             o.ode_atol, o.max_ode_substeps)
        if status == dyn.ODE_TOO_MANY_STEPS:
            raise ConvergenceError(f"ODE step of {dt} s needed more than {o.max_ode_substeps} "
                                   f"Runge-Kutta substeps at t={self._time:.6g} s")
        if status != dyn.ODE_OK or not np.all(np.isfinite(y)):
            raise SimulationError(f"non-finite state in the ODE step at t={self._time:.6g} s")
        # 2. shape and tension, with momentum-conserving change of the mass distribution
        previous = self._shape
        shape, theta = self._solve_shape(y, self._loads)
        self._remap_velocities(y, previous, shape)
        if not np.all(np.isfinite(y)):
            raise SimulationError(f"non-finite state after the shape update at "
                                  f"t={self._time + dt:.6g} s")
        self._y, self._h_hint, self._theta_rel, self._shape = y, h_next, theta, shape
        self._time += dt
        self._set_shape_params(shape)
        # 3. aerodynamics with the new geometry and velocities
        self._loads = self.aero.advance(dt, self._kinematics(shape, previous))
        self._set_loads(self._loads)
        self._state = self._make_state()
        return self._state

    def _remap_velocities(self, y, old: CanopyShape, new: CanopyShape):
        """Conserve the canopy's momentum p = M(shape) (V, omega) across a shape change."""
        rho_a = self.params.air_density
        w = self._wind
        v = y[5:7]
        om = y[7]
        rot = rotation(y[2])
        c_old = rot @ old.com
        c_new = rot @ new.com
        ma_old = rho_a * max(old.volume, 0.0)
        ma_new = rho_a * max(new.volume, 0.0)
        mr = old.mass
        lin = mr * (v + om * np.array([-c_old[1], c_old[0]])) + ma_old * (v - w) + ma_new * w
        ang = old.inertia * om + mr * (c_old[0] * v[1] - c_old[1] * v[0])
        mt = mr + ma_new
        a = np.array([[mt, 0.0, -mr * c_new[1]], [0.0, mt, mr * c_new[0]],
                      [-mr * c_new[1], mr * c_new[0], new.inertia]])
        sol = np.linalg.solve(a, np.array([lin[0], lin[1], ang]))
        y[5:8] = sol

    # ------------------------------------------------------------------ outputs
    def _make_state(self) -> SimState:
        y = self._y
        cords = dyn.cord_forces(y, self._pv)
        loads = self._loads
        return SimState(
            time=self._time, canopy_position=y[0:2].copy(), canopy_velocity=y[5:7].copy(),
            pitch=float(y[2]), pitch_rate=float(y[7]), cargo_position=y[3:5].copy(),
            cargo_velocity=y[8:10].copy(), cord_lengths=cords[0:2].copy(),
            rest_lengths=self._rest.copy(), tension=cords[2:4].copy(),
            shape=self._shape.world(y[0:2], y[2]), drag_coefficient=loads.drag_coefficient,
            lift_coefficient=loads.lift_coefficient, projected_area=loads.projected_area,
            volume=self._shape.volume, aero=dict(loads.extras))

    @property
    def state(self) -> SimState:
        """The current state."""
        return self._state

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self._time

    @property
    def canopy_shape(self) -> CanopyShape:
        """The rod's current shape in the body frame."""
        return self._shape

    @property
    def loads(self) -> AeroLoads:
        """The aerodynamic loads in force for the next step."""
        return self._loads

    def energy(self) -> dict[str, float]:
        """Mechanical energy (J): kinetic (rod, entrained air relative to the wind, cargo),
        cord elastic, bending and gravitational (zero at y = 0)."""
        p = self.params
        y = self._y
        shape = self._shape
        c = rotation(y[2]) @ shape.com
        v, om = y[5:7], y[7]
        mr = shape.mass
        ma = p.air_density * max(shape.volume, 0.0)
        kin = (0.5 * mr * v @ v + mr * om * (c[0] * v[1] - c[1] * v[0])
               + 0.5 * shape.inertia * om * om + 0.5 * ma * np.sum((v - self._wind) ** 2)
               + 0.5 * p.cargo_mass * y[8:10] @ y[8:10])
        cords = dyn.cord_forces(y, self._pv)
        stretch = np.maximum(cords[0:2] - self._rest, 0.0)
        elastic = 0.5 * p.cord_stiffness * float(stretch @ stretch)
        bending = 0.0
        for th in self._theta_rel:
            dth = np.diff(th)
            bending += 0.5 * p.bending_stiffness / self._seg * (2.0 * th[0] ** 2 + dth @ dth)
        grav = p.gravity * (mr * (y[1] + c[1]) + p.cargo_mass * y[4])
        return {"kinetic": float(kin), "elastic": elastic, "bending": float(bending),
                "gravitational": float(grav),
                "total": float(kin + elastic + bending + grav)}
