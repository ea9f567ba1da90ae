"""Aerodynamic models behind one interface: lumped drag (Eq. 17) and the vortex method (Sec. IV),
coupled in physical time (``VortexAero``) or as the paper did (``QuasiSteadyVortexAero``).

See :class:`parachute_env.aero.base.Aerodynamics`. ``make_aero(name, params)`` builds one.
"""

from __future__ import annotations

from ..errors import InvalidParameterError
from .base import Aerodynamics, AeroLoads, Kinematics
from .lumped import LumpedDrag
from .quasi_steady import QuasiSteadyVortexAero
from .vortex import COUPLINGS, VortexAero

__all__ = ["AERO_MODELS", "COUPLINGS", "AeroLoads", "Aerodynamics", "Kinematics", "LumpedDrag",
           "QuasiSteadyVortexAero", "VortexAero", "make_aero"]

AERO_MODELS = {"lumped": LumpedDrag, "vortex": VortexAero}


def make_aero(aero, params, **kwargs) -> Aerodynamics:
    """An aerodynamic model from its name (``"lumped"``, ``"vortex"``) or an Aerodynamics
    instance."""
    if isinstance(aero, Aerodynamics):
        return aero
    try:
        cls = AERO_MODELS[aero]
    except (KeyError, TypeError):
        raise InvalidParameterError("aero", aero, f"must be one of {sorted(AERO_MODELS)}") from None
    return cls(params, **kwargs)
