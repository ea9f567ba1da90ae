"""The numbers of a run that Sec. V of the paper talks about (``paperN_summary.json``).

All are computed from the time series that the CSV holds, so they can be checked against it.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

__all__ = ["WINDOWS", "summarize"]

#: C_D windows (s): the paper quotes C_D near 4 s and its peak near 5 s
WINDOWS = ((0.0, 2.0), (2.0, 4.0), (4.0, 6.0), (6.0, 8.0), (8.0, 10.0), (2.0, 10.0))


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _window(t, x, lo, hi):
    mask = (t > lo + 1e-9) & (t <= hi + 1e-9)
    return x[mask]


def _at(t, x, when):
    if t.size == 0 or when > t[-1] + 1e-9:
        return None
    return _num(np.interp(when, t, x))


def envelope(t, pitch):
    """Peaks of |pitch| between its zero crossings: (times s, amplitudes rad)."""
    times, amps = [], []
    sign = np.sign(pitch)
    edges = np.flatnonzero(np.diff(sign) != 0) + 1
    bounds = np.concatenate([[0], edges, [pitch.size]])
    for a, b in itertools.pairwise(bounds.tolist()):
        if b - a < 1:
            continue
        j = a + int(np.argmax(np.abs(pitch[a:b])))
        times.append(float(t[j]))
        amps.append(float(abs(pitch[j])))
    return np.array(times), np.array(amps)


def summarize(series: dict, failure=None) -> dict:
    """Summary of one run's series (see the module docstring)."""
    t = series["t"]
    cd = series["drag_coefficient"]
    cd2 = series["drag_coefficient_2d"]
    out = {"duration": _num(t[-1]) if t.size else 0.0, "failure": failure, "windows": []}
    for lo, hi in WINDOWS:
        w = _window(t, cd, lo, hi)
        w2 = _window(t, cd2, lo, hi)
        if w.size == 0:
            continue
        out["windows"].append({
            "from": lo, "to": hi, "steps": int(w.size),
            "drag_coefficient_mean": _num(w.mean()), "drag_coefficient_std": _num(w.std()),
            "drag_coefficient_2d_mean": _num(np.nanmean(w2)) if np.any(np.isfinite(w2))
            else None,
            "drag_coefficient_2d_std": _num(np.nanstd(w2)) if np.any(np.isfinite(w2))
            else None,
        })
    # noise of C_D about its trend, over t in (2, 10] s: the standard deviation of its second
    # differences over sqrt(6) (white noise of that deviation; a linear trend drops out)
    w = _window(t, cd, 2.0, 10.0)
    out["drag_coefficient_noise"] = _num(np.std(np.diff(w, 2)) / math.sqrt(6.0)) \
        if w.size > 3 else None
    # the quasi-steady coupling's noise as the paper measured it: the standard deviation of
    # C_D over the last 50 flow iterations of each step, averaged over t in (2, 10] s
    it = _window(t, series.get("drag_coefficient_iteration_std", np.full(t.size, np.nan)),
                 2.0, 10.0)
    out["drag_coefficient_iteration_std"] = _num(np.nanmean(it)) \
        if it.size and np.any(np.isfinite(it)) else None
    # the peak of C_D after the start-up (t > 1 s: below it the dynamic pressure is tiny)
    late = t > 1.0
    if np.any(late):
        j = int(np.argmax(np.where(late, cd, -np.inf)))
        out["drag_coefficient_peak"] = _num(cd[j])
        out["drag_coefficient_peak_time"] = _num(t[j])
    times, amps = envelope(t, series["pitch"])
    out["pitch_envelope"] = {"t": times.tolist(), "amplitude": amps.tolist()}
    rate = None
    keep = amps > 1e-9
    if np.count_nonzero(keep) >= 3:
        # log(amplitude) = c - rate t: positive rate, the oscillation decays
        rate = _num(-np.polyfit(times[keep], np.log(amps[keep]), 1)[0])
    out["pitch_decay_rate"] = rate
    out["pitch_rms"] = _num(np.sqrt(np.mean(series["pitch"] ** 2)))
    out["pitch_max_abs"] = [
        {"from": lo, "to": hi, "value": _num(np.abs(_window(t, series["pitch"], lo, hi)).max())}
        for lo, hi in ((0.0, 5.0), (5.0, 10.0), (10.0, 20.0), (20.0, 30.0))
        if _window(t, series["pitch"], lo, hi).size]
    out["vertical_velocity"] = {f"{w:g}": _at(t, series["vertical_velocity"], w)
                                for w in (2.0, 5.0, 8.0)}
    return out
