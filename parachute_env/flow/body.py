"""The body seen by the vortex method: an open polyline of panels clustered toward both
sharp edges.

The input polyline (any number of points >= 2, any length unit) is resampled at the arc
length fractions f_k = (1 - cos(pi k / M)) / 2, k = 0..M: panels are short at both edges,
where the sheet strength of a sharp edge is singular, and long in the middle. For a moving
or deforming body the same fractions are used every step, so the nodes follow material points
of an inextensible rod.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidParameterError
from . import kernels

__all__ = ["check_polyline", "cosine_fractions", "panel_geometry", "resample"]


def cosine_fractions(n_panels: int) -> np.ndarray:
    """Arc-length fractions of the M + 1 nodes, clustered toward both ends."""
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(n_panels + 1) / n_panels))


def check_polyline(xy, name: str = "body_xy") -> np.ndarray:
    """Validate a polyline (n >= 2 finite points, no zero-length segment, no self-crossing)."""
    arr = np.asarray(xy, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2:
        raise InvalidParameterError(name, f"array of shape {arr.shape}",
                                    "must be (n, 2) with n >= 2 points")
    status, index = kernels.polyline_status(np.ascontiguousarray(arr))
    if status == kernels.POLYLINE_NONFINITE:
        raise InvalidParameterError(name, "non-finite coordinates", "must be finite")
    if status == kernels.POLYLINE_ZERO_SEGMENT:
        raise InvalidParameterError(name, f"segment {index} of zero length",
                                    "consecutive points must differ")
    if status == kernels.POLYLINE_CROSSES:
        raise InvalidParameterError(name, "a self-intersecting polyline",
                                    "the body must not cross itself")
    return arr


def _arc(xy):
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    return s


def resample(xy, fractions, values=None):
    """Points of the polyline at the given arc-length fractions (and values given per input
    point, e.g. velocities (n, 2), interpolated linearly in arc length)."""
    s = _arc(xy)
    target = fractions * s[-1]
    pts = np.column_stack([np.interp(target, s, xy[:, 0]), np.interp(target, s, xy[:, 1])])
    if values is None:
        return pts
    vals = np.column_stack([np.interp(target, s, values[:, k]) for k in range(values.shape[1])])
    return pts, vals


def panel_geometry(nodes):
    """Collocation points (panel midpoints), unit tangents, left normals and lengths
    (:func:`kernels.panel_arrays`)."""
    return kernels.panel_arrays(np.ascontiguousarray(nodes, dtype=float))
