"""Named records for the numba kernels: where a field lies in a record's float view.

The mechanics' frozen parameters are numpy structured records of float64 fields
(:data:`parachute_env.physics.dynamics.MECHANICS`, with :data:`BODY` and
:data:`parachute_env.aero.force_law.AERO_LOADS` inside); the kernels read them by name.
Python code that writes or reads a whole group of fields at once uses the record's float
view (``array.view(np.float64)``) with the slices :func:`field_slice` derives from the dtype,
which is much faster than field-by-field access.
"""

from __future__ import annotations

import numpy as np

__all__ = ["field_slice"]


def field_slice(dtype: np.dtype, *path: str) -> slice:
    """Where the field ``path`` (e.g. ``"aero", "drag_area"``) of a record of the
    all-float64 ``dtype`` lies in the record's float view: a slice of float indices."""
    offset = 0
    for name in path:
        sub, at = dtype.fields[name][:2]
        offset += at
        dtype = sub
    return slice(offset // 8, (offset + dtype.itemsize) // 8)
