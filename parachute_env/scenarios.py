"""Initial conditions and parameters of the environment's scenarios (SI units).

- ``"paper1"``, ``"paper2"``: the paper's two simulations (Sec. V).
- ``"random"``: drawn from a ``numpy.random.Generator`` within the ranges of
  :data:`RANDOM_RANGES` around simulation 1.
"""

from __future__ import annotations

import math

from .errors import InvalidParameterError
from .params import InitialState, ParachuteParams, paper_initial_state, paper_params

__all__ = ["RANDOM_RANGES", "SCENARIOS", "make_scenario"]

SCENARIOS = ("paper1", "paper2", "random")

#: Uniform ranges of the random scenario: (low, high) for each drawn quantity.
RANDOM_RANGES = {
    "pitch": (-math.radians(15.0), math.radians(15.0)),   # rad
    "cargo_x": (-5.0, 5.0),                              # m, relative to O
    "cargo_y": (-50.0, -40.0),                           # m, relative to O
    "cargo_vx": (-1.5, 1.5),                             # m/s
    "cargo_vy": (-1.5, 1.5),                             # m/s
    "cargo_mass": (800.0, 1500.0),                       # kg
    "cord_stiffness": (150.0, 300.0),                    # N/m
    "wind_x": (-2.0, 2.0),                               # m/s, steady horizontal wind
}


def make_scenario(name: str, rng=None, **param_overrides) -> tuple[ParachuteParams, InitialState]:
    """Parameters and initial state of a scenario; ``rng`` (a numpy Generator) is needed for
    "random". Keyword overrides replace ParachuteParams fields after the draw."""
    if name == "paper1" or name == "paper2":
        sim = int(name[-1])
        return paper_params(sim, **param_overrides), paper_initial_state(sim)
    if name != "random":
        raise InvalidParameterError("scenario", name, f"must be one of {SCENARIOS}")
    if rng is None:
        raise InvalidParameterError("rng", rng, "the random scenario needs a numpy Generator")
    draw = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in RANDOM_RANGES.items()}
    params = paper_params(1, cargo_mass=draw["cargo_mass"], cord_stiffness=draw["cord_stiffness"],
                          wind=(draw["wind_x"], 0.0))
    if param_overrides:
        params = params.replace(**param_overrides)
    state = InitialState(pitch=draw["pitch"], cargo_position=(draw["cargo_x"], draw["cargo_y"]),
                         cargo_velocity=(draw["cargo_vx"], draw["cargo_vy"]))
    return params, state
