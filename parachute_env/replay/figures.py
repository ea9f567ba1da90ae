"""The figures of the paper's Sec. V (Figs. 1-12) from two runs, with and without FSI.

matplotlib with the Agg canvas (headless). Time axes share the run's span; units on every
axis. A snapshot's title gives the time it actually shows (the last step at or before the
time asked for, or the end of a shorter run).
"""

from __future__ import annotations

import numpy as np

__all__ = ["FIGURES", "make_figures", "require_matplotlib"]

#: file names per scenario
FIGURES = {
    "paper1": ("fig01_initial_state.png", "fig03_drag_coefficient.png",
               "fig04_vorticity_5.08s.png", "fig05_vorticity_7.58s.png",
               "fig06_vertical_velocity.png", "fig07_rod_shapes.png", "fig09_pressure.png",
               "fig11_shape_with_without_fsi.png", "fig12_pitch_angle.png"),
    "paper2": ("fig02_initial_state.png", "fig08_rod_shapes.png", "fig10_pressure.png"),
}
SHAPE_TIMES = (0.0, 2.7, 5.0)
VORTICITY_TIMES = (5.08, 7.58)
FSI_TIME = 5.1
SNAPSHOT_TIMES = tuple(sorted({*SHAPE_TIMES, *VORTICITY_TIMES, FSI_TIME}))


def _figure(size=(6.4, 3.6)):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(111)


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path)


def _when(snap, asked):
    shown = snap["time"]
    if abs(shown - asked) < 1e-6:
        return f"t = {shown:.2f} s"
    return f"t = {shown:.2f} s (asked {asked:g} s)"


def _time_axis(ax, seconds):
    ax.set_xlim(0.0, seconds)
    ax.set_xlabel("t (s)")
    ax.grid(alpha=0.3)


def _state(path, snap, title):
    fig, ax = _figure((4.8, 5.4))
    shape, cargo = snap["shape"], snap["cargo"]
    ax.plot(shape[:, 0], shape[:, 1], "k-", lw=2.5, label="canopy (rod)")
    for end in (shape[-1], shape[0]):
        ax.plot([end[0], cargo[0]], [end[1], cargo[1]], "-", color="0.45", lw=1)
    ax.plot(cargo[0], cargo[1], "s", color="tab:brown", ms=9, label="cargo")
    ax.plot(0.0, 0.0, "o", color="tab:red", ms=4, label="O")
    _square_limits(ax, np.vstack([shape, cargo[None, :], np.zeros((1, 2))]))
    ax.set_xlabel("x - X (m)")
    ax.set_ylabel("y - Y (m)")
    ax.set_title(f"{title}, {_when(snap, 0.0)}", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    _save(fig, path)


def _square_limits(ax, points, pad=0.1):
    """Equal-aspect limits around the points, padded, in a square box."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max() * (1.0 + pad) + 1.0
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal")


def _shape_axes(ax, title):
    ax.set_xlabel("x along the rod at O (m)")
    ax.set_ylabel("along the canopy axis (m),\nscale exaggerated")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="lower center")
    ax.grid(alpha=0.3)


def _shapes(path, run, nofsi, title):
    fig, ax = _figure((6.4, 3.6))
    colors = ("tab:blue", "tab:orange", "tab:green")
    for c, t in zip(colors, SHAPE_TIMES, strict=True):
        snap = run.snapshots[t]
        b = snap["body_shape"]
        ax.plot(b[:, 0], b[:, 1], "-", color=c, lw=2, label=f"FSI, {_when(snap, t)}")
        if nofsi is not None and t in nofsi.snapshots:
            b0 = nofsi.snapshots[t]["body_shape"]
            ax.plot(b0[:, 0], b0[:, 1], ":", color=c, lw=1.5)
    _shape_axes(ax, f"{title}: rod shapes in the body frame (dotted: without FSI)")
    _save(fig, path)


def _pressure(path, run, title):
    fig, ax = _figure()
    for c, t in zip(("tab:blue", "tab:red"), VORTICITY_TIMES, strict=True):
        snap = run.snapshots[t]
        if snap["pressure"] is None:
            continue
        s, dp = snap["pressure"]
        ax.plot(s, dp, "-", color=c, label=_when(snap, t))
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("arc length from end 2 (m)")
    ax.set_ylabel("pressure jump p_inside - p_outside (Pa)")
    ax.set_title(f"{title}: pressure jump on the canopy (2D flow, with the acceleration "
                 "pressure)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    _save(fig, path)


def _vorticity(path, snap, asked, title):
    fig, ax = _figure((5.6, 5.0))
    v = snap["vortices"]
    if v is not None and len(v):
        pos = v[:, 2] > 0
        ax.scatter(v[pos, 0], v[pos, 1], s=3, c="tab:red", label="counter-clockwise")
        ax.scatter(v[~pos, 0], v[~pos, 1], s=3, c="tab:blue", label="clockwise")
    shape = snap["shape"]
    ax.plot(shape[:, 0], shape[:, 1], "k-", lw=2.5)
    pts = shape if v is None or not len(v) else np.vstack([shape, v[:, :2]])
    _square_limits(ax, pts)
    ax.set_xlabel("x - X (m)")
    ax.set_ylabel("y - Y (m)")
    n = 0 if v is None else len(v)
    ax.set_title(f"{title}: free vortices, {_when(snap, asked)}, N = {n}", fontsize=10)
    ax.legend(fontsize=8, loc="lower right", markerscale=3)
    ax.grid(alpha=0.3)
    _save(fig, path)


def _with_without(path, t, y, t0, y0, ylabel, title, seconds):
    """A time series with FSI (solid) and without (dashed, C_D = 1.5)."""
    fig, ax = _figure()
    ax.plot(t, y, "-", color="tab:blue", label="with FSI")
    ax.plot(t0, y0, "--", color="tab:orange", label="without FSI (C_D = 1.5)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    _time_axis(ax, seconds)
    _save(fig, path)


def require_matplotlib():
    """Raise ParachuteError, with the install command, if matplotlib is missing."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        from ..errors import ParachuteError

        raise ParachuteError("the replay's figures need matplotlib: "
                             "pip install -e '.[plot]'") from None


def make_figures(scenario, run, nofsi, out, seconds):
    """Write the scenario's figures (``FIGURES[scenario]``) into the folder ``out``."""
    require_matplotlib()
    out.mkdir(parents=True, exist_ok=True)
    title = {"paper1": "Simulation 1", "paper2": "Simulation 2"}[scenario]
    written = []

    def path(name):
        written.append(name)
        return out / name

    s, s0 = run.series, nofsi.series
    if scenario == "paper1":
        _state(path("fig01_initial_state.png"), run.snapshots[0.0], f"{title}: initial state")
        fig, ax = _figure()
        ax.plot(s["t"], s["drag_coefficient"], "-", color="tab:blue", label="C_D (3D)")
        ax.plot(s["t"], s["drag_coefficient_2d"], "-", color="tab:gray", lw=0.8,
                label="C_D,2D (sectional)")
        ax.axhline(1.5, color="tab:orange", ls="--", lw=1, label="1.5 (without FSI)")
        ax.set_ylim(-1.0, max(8.0, 1.1 * float(np.nanmax(s["drag_coefficient"]))))
        ax.set_ylabel("drag coefficient (-)")
        ax.set_title(f"{title}: drag coefficient", fontsize=10)
        ax.legend(fontsize=8)
        _time_axis(ax, seconds)
        _save(fig, path("fig03_drag_coefficient.png"))
        for name, t in zip(("fig04_vorticity_5.08s.png", "fig05_vorticity_7.58s.png"),
                           VORTICITY_TIMES, strict=True):
            _vorticity(path(name), run.snapshots[t], t, title)
        _with_without(path("fig06_vertical_velocity.png"), s["t"], s["vertical_velocity"],
                      s0["t"], s0["vertical_velocity"], "canopy vertical velocity (m/s)",
                      f"{title}: vertical velocity of O", seconds)
        _shapes(path("fig07_rod_shapes.png"), run, nofsi, title)
        _pressure(path("fig09_pressure.png"), run, title)
        fig, ax = _figure((6.4, 3.6))
        for r, style, lab in ((run, "-", "with FSI"), (nofsi, "--", "without FSI")):
            snap = r.snapshots[FSI_TIME]
            b = snap["body_shape"]
            ax.plot(b[:, 0], b[:, 1], style, lw=2, label=f"{lab}, {_when(snap, FSI_TIME)}")
        _shape_axes(ax, f"{title}: rod shape with and without FSI (body frame)")
        _save(fig, path("fig11_shape_with_without_fsi.png"))
        _with_without(path("fig12_pitch_angle.png"), s["t"], np.degrees(s["pitch"]),
                      s0["t"], np.degrees(s0["pitch"]), "pitch angle psi (deg)",
                      f"{title}: pitch angle", seconds)
    else:
        _state(path("fig02_initial_state.png"), run.snapshots[0.0], f"{title}: initial state")
        _shapes(path("fig08_rod_shapes.png"), run, nofsi, title)
        _pressure(path("fig10_pressure.png"), run, title)
    return written
