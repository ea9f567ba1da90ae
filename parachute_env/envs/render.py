"""Pictures of the parachute: canopy, cords, cargo, free vortices, C_D readout (matplotlib,
headless with the Agg canvas)."""

from __future__ import annotations

import numpy as np

__all__ = ["Renderer"]


class Renderer:
    """Draws a :class:`parachute_env.simulator.SimState` into an RGB array or a window."""

    def __init__(self, size=(480, 480), human=False):
        try:
            import matplotlib
        except ImportError:
            from ..errors import ParachuteError

            raise ParachuteError("rendering needs matplotlib: pip install -e '.[plot]'") from None

        if not human:
            matplotlib.use("Agg", force=False)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.human = human
        if human:
            import matplotlib.pyplot as plt

            self._plt = plt
            self.fig = plt.figure(figsize=(size[1] / 100, size[0] / 100), dpi=100)
        else:
            self.fig = Figure(figsize=(size[1] / 100, size[0] / 100), dpi=100)
            FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes([0.14, 0.1, 0.82, 0.84])

    def draw(self, state, vortices=None) -> np.ndarray | None:
        ax = self.ax
        ax.clear()
        o = state.canopy_position
        shape = state.shape - o
        cargo = state.cargo_position - o
        if vortices is not None and len(vortices):
            ax.scatter(vortices[:, 0], vortices[:, 1], s=2, c=np.sign(vortices[:, 2]),
                       cmap="bwr", vmin=-1, vmax=1, alpha=0.6)
        ax.plot(shape[:, 0], shape[:, 1], "k-", lw=2.5)
        for end in (shape[-1], shape[0]):
            ax.plot([end[0], cargo[0]], [end[1], cargo[1]], "-", color="0.4", lw=1)
        ax.plot(cargo[0], cargo[1], "s", color="tab:brown", ms=9)
        reach = max(60.0, 1.15 * float(np.hypot(*cargo)))
        ax.set_xlim(-reach, reach)
        ax.set_ylim(-1.6 * reach + 0.4 * reach, 0.4 * reach)
        ax.set_aspect("equal")
        ax.set_xlabel("x - X (m)")
        ax.set_ylabel("y - Y (m)")
        ax.set_title(f"t = {state.time:5.1f} s   C_D = {state.drag_coefficient:.2f}   "
                     f"pitch = {np.degrees(state.pitch):+.1f} deg", fontsize=9)
        if self.human:
            self._plt.pause(0.001)
            return None
        self.fig.canvas.draw()
        rgba = np.asarray(self.fig.canvas.buffer_rgba())
        return rgba[:, :, :3].copy()

    def close(self):
        if self.human:
            self._plt.close(self.fig)
