"""Pictures of the parachute (matplotlib, headless with the Agg canvas).

A frame has the canopy close up with the free vortices around it (the main panel, about two
rod lengths wide: the canopy stays visible however far the cords stretch), the whole system
(canopy, cords, cargo) in an inset, and a readout of the time, the pitch, C_D and the riser
actuators' rest lengths (their commands, when given).
"""

from __future__ import annotations

import numpy as np

__all__ = ["Renderer"]


class Renderer:
    """Draws a :class:`parachute_env.simulator.SimState` into an RGB array or a window.

    Parameters
    ----------
    size : (int, int)
        Frame height and width, pixels.
    human : bool
        Draw into a matplotlib window instead of an array.
    """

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
        self.ax = self.fig.add_axes([0.13, 0.1, 0.84, 0.78])
        self.inset = self.fig.add_axes([0.70, 0.12, 0.26, 0.34])

    def draw(self, state, vortices=None, commands=None) -> np.ndarray | None:
        """One frame of ``state`` (SI units) with the free vortices (N, 3: x, y, circulation,
        relative to the canopy's centre O) and the actuators' commanded rest lengths (m)."""
        o = state.canopy_position
        shape = state.shape - o
        cargo = state.cargo_position - o
        self._close_up(shape, cargo, vortices)
        self._whole(shape, cargo)
        rest = state.rest_lengths
        text = (f"t = {state.time:5.1f} s   pitch = {np.degrees(state.pitch):+5.1f} deg   "
                f"C_D = {state.drag_coefficient:5.2f}\n"
                f"rest lengths {rest[0]:5.2f} / {rest[1]:5.2f} m")
        if commands is not None:
            text += f"   commands {commands[0]:5.2f} / {commands[1]:5.2f} m"
        self.ax.set_title(text, fontsize=8, loc="left")
        if self.human:
            self._plt.pause(0.001)
            return None
        self.fig.canvas.draw()
        rgba = np.asarray(self.fig.canvas.buffer_rgba())
        return rgba[:, :, :3].copy()

    def _close_up(self, shape, cargo, vortices):
        ax = self.ax
        ax.clear()
        half = 1.1 * float(np.max(np.hypot(shape[:, 0], shape[:, 1])))
        if vortices is not None and len(vortices):
            ax.scatter(vortices[:, 0], vortices[:, 1], s=3, c=np.sign(vortices[:, 2]),
                       cmap="bwr", vmin=-1, vmax=1, alpha=0.6)
        ax.plot(shape[:, 0], shape[:, 1], "k-", lw=2.5)
        # the cords leave the frame toward the cargo
        for end in (shape[-1], shape[0]):
            ax.plot([end[0], cargo[0]], [end[1], cargo[1]], "-", color="0.4", lw=1)
        ax.set_xlim(-2.0 * half, 2.0 * half)
        ax.set_ylim(-2.4 * half, 1.6 * half)
        ax.set_aspect("equal")
        ax.set_xlabel("x - X (m)")
        ax.set_ylabel("y - Y (m)")

    def _whole(self, shape, cargo):
        ax = self.inset
        ax.clear()
        ax.plot(shape[:, 0], shape[:, 1], "k-", lw=1.5)
        for end in (shape[-1], shape[0]):
            ax.plot([end[0], cargo[0]], [end[1], cargo[1]], "-", color="0.4", lw=0.8)
        ax.plot(cargo[0], cargo[1], "s", color="tab:brown", ms=5)
        reach = max(30.0, 1.1 * float(np.hypot(*cargo)))
        ax.set_xlim(-0.6 * reach, 0.6 * reach)
        ax.set_ylim(-1.1 * reach, 0.2 * reach)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title("whole system", fontsize=7)

    def close(self):
        if self.human:
            self._plt.close(self.fig)
