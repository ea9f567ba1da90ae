"""Lumped drag (Eq. 17): the paper's run without fluid-structure interaction.

D = 1/2 rho_A C_D A_h |V_rel| V_rel opposite to V_rel = V - wind, with constant C_D (1.5 in
the paper) and A_h the current projected area of the deformed canopy normal to the relative
wind. No lift, no pitching moment, no pressure on the rod.
"""

from __future__ import annotations

import math

import numpy as np

from ..params import ParachuteParams
from .base import Aerodynamics, AeroLoads, Kinematics

__all__ = ["LumpedDrag", "stream_direction_body"]


def stream_direction_body(kin: Kinematics) -> np.ndarray:
    """Unit free-stream direction in the body frame (+y inertial, upward, when at rest)."""
    u = kin.free_stream
    speed = math.hypot(u[0], u[1])
    ux, uy = (u[0] / speed, u[1] / speed) if speed > 0.0 else (0.0, 1.0)
    c, s = math.cos(kin.pitch), math.sin(kin.pitch)
    return np.array([c * ux + s * uy, -s * ux + c * uy])


class LumpedDrag(Aerodynamics):
    """Constant drag coefficient times the current projected area (Eq. 17)."""

    name = "lumped"
    smooth = True

    def __init__(self, params: ParachuteParams):
        self.params = params

    def _loads(self, kin: Kinematics) -> AeroLoads:
        area = kin.shape.projected_area(stream_direction_body(kin))
        cd = self.params.drag_coefficient
        return AeroLoads(drag_area=cd * area, drag_coefficient=cd, projected_area=area)

    def reset(self, kinematics: Kinematics) -> AeroLoads:
        return self._loads(kinematics)

    def advance(self, dt: float, kinematics: Kinematics) -> AeroLoads:
        return self._loads(kinematics)
