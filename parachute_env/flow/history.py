"""Loads on a fixed body in a uniform stream, over time."""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import BudgetWarning
from ..params import check_finite, check_nonnegative, check_positive, check_vector
from .body import check_polyline
from .config import FlowConfig
from .solver import VortexFlow

__all__ = ["fixed_body_history"]


def fixed_body_history(body_xy, speed, duration, dt=None, rng=None, kick=0.2,
                       kick_duration=3.0, fidelity=None, moment_point=None, **config):
    """Run the vortex method around a fixed body in a stream of ``speed`` along +x.

    Parameters
    ----------
    body_xy : array (n, 2)
        The body, any length unit.
    speed : float
        Free-stream speed U (> 0), in body lengths per time unit of your choice.
    duration : float
        Duration in convective times c/U, c the body's projected width normal to the stream.
    dt : float, optional
        Time step in convective times c/U; default 0.02 S/U for ``creation="no_slip"`` (the
        default method; S the body's arc length, the method's length scale: 0.02 c/U for
        a plate across the stream, more for a shell or an inclined plate), 0.04 c/U for
        ``creation="edges"``.
    rng : numpy.random.Generator, optional
        For the random walk (default from ``config['seed']``).
    kick, kick_duration : float
        A transverse free-stream component kick * speed during the first kick_duration
        convective times breaks the symmetry of the start, as the disturbances of a real flow
        do; an inviscid symmetric start otherwise keeps a symmetric wake for tens of c/U.
        kick = 0 turns it off.
    fidelity : str, optional
        A ``FlowConfig.fidelity`` preset ("fast", "paper", "viscous") that ``config``
        overrides; default: ``FlowConfig``'s defaults.
    moment_point : array (2,), optional
        The point the moments ``cm`` and ``cm_pressure`` are taken about, in the units and
        frame of ``body_xy``; default the body's centre, the midpoint of its two ends.
    **config
        ``FlowConfig`` fields.

    Returns
    -------
    dict of arrays: ``t`` (in c/U), ``cd``, ``cl``, ``cm`` (moment about ``moment_point``,
    from the angular impulse: spoiled once the wake reaches ``far_distance``, after about
    30 S/U, docs/model.md section 12), ``n_vortices``, ``cd_pressure``, ``cl_pressure`` and
    ``cm_pressure`` from the integrated pressure (the moment about the same point),
    ``bound_circulation`` (over U c), whose oscillation shows the alternate shedding, and
    ``near_wake`` (the net circulation of the free vortices within 2 c of the body's
    centre, over U c: it swings between the signs of the vortices forming on the two sides,
    zero for a symmetric wake), ``budget_limited`` (1.0 in the steps where ``max_vortices``
    made the merging reach inside ``merge_distance``; see ``VortexFlow.budget_limited_steps``).

    Warns
    -----
    parachute_env.errors.BudgetWarning
        If any step was budget-limited (``budget_limited``): the loads then depend on
        ``max_vortices``.
    """
    xy = check_polyline(body_xy)
    speed = check_positive("speed", speed)
    duration = check_positive("duration", duration)
    kick = check_finite("kick", kick)
    kick_duration = check_nonnegative("kick_duration", kick_duration)
    cfg = FlowConfig(**config) if fidelity is None else FlowConfig.fidelity(fidelity, **config)
    c = float(np.ptp(xy[:, 1]))
    if c <= 0.0:
        c = float(np.ptp(xy[:, 0]))
    flow = VortexFlow(xy, cfg, rng=rng)
    if dt is None:
        dt = 0.02 * flow.length / c if cfg.creation == "no_slip" else 0.04
    dt = check_positive("dt", dt)
    centre = 0.5 * (xy[0] + xy[-1])
    about = centre if moment_point is None else np.array(check_vector("moment_point",
                                                                      moment_point))
    n = max(1, round(duration / dt))
    step = dt * c / speed
    out = {k: np.empty(n) for k in ("t", "cd", "cl", "cm", "n_vortices", "cd_pressure",
                                    "cl_pressure", "cm_pressure", "bound_circulation",
                                    "near_wake",
                                    "budget_limited")}
    limited_before = 0
    for i in range(n):
        t = (i + 1) * dt
        side = kick * speed if t <= kick_duration else 0.0
        loads = flow.advance(step, (speed, side), moment_point=about)
        q = 0.5 * flow.config.density * speed**2 * loads.width
        out["t"][i] = t
        out["cd"][i] = loads.cd
        out["cl"][i] = loads.cl
        out["cm"][i] = loads.cm
        out["n_vortices"][i] = loads.n_vortices
        out["cd_pressure"][i] = loads.pressure_force[0] / q
        out["cl_pressure"][i] = loads.pressure_force[1] / q
        out["cm_pressure"][i] = loads.pressure_moment / (q * loads.width)
        out["bound_circulation"][i] = loads.circulation["bound"] / (speed * c)
        v = flow.free
        near = np.hypot(v.x - centre[0], v.y - centre[1]) < 2.0 * c
        out["near_wake"][i] = v.g[near].sum() / (speed * c)
        limited = flow.budget_limited_steps
        out["budget_limited"][i] = float(limited > limited_before)
        limited_before = limited
    limited = int(out["budget_limited"].sum())
    if limited:
        warnings.warn(BudgetWarning(
            f"{limited} of {n} steps merged vortices inside merge_distance to stay within "
            f"max_vortices={cfg.max_vortices}: the loads depend on the budget (raise "
            "max_vortices; a smaller dt or more panels release more vortices per c/U)"),
            stacklevel=2)
    return out
