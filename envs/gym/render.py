"""``rgb_array`` side view of a vehicle: road, wheels, springs, dampers, body (and seats).

Drawn with matplotlib's Agg canvas on a figure owned by the renderer (no pyplot state).
Vertical motion is exaggerated :data:`EXAGGERATION` times so centimetre-scale suspension
travel is visible; the road is the vehicle's own episode road around it.
"""

from __future__ import annotations

import numpy as np

EXAGGERATION = 5.0
"""Scale of vertical displacements and road elevation in the drawing."""
WIDTH, HEIGHT, DPI = 480, 320, 80
WHEEL_RADIUS, AXLE_HEIGHT, BODY_HEIGHT = 0.3, 0.3, 0.95
"""Drawing geometry [m] (not the simulated vehicle's)."""


def _zigzag(x: float, y0: float, y1: float, turns: int = 6, width: float = 0.08):
    ys = np.linspace(y0, y1, 2 * turns + 3)
    xs = np.full_like(ys, x)
    xs[1:-1] += width * np.where(np.arange(ys.size - 2) % 2 == 0, 1.0, -1.0)
    xs[1], xs[-2] = x, x
    return xs, ys


class SideView:
    """Renderer of one :class:`~suspension_gym.envs.gym.core.BatchedSuspension`."""

    def __init__(self, core) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.core = core
        self.fig = Figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0.02, 0.02, 0.96, 0.88))
        model = core.asm.model
        self.axles = [(-off, sfx) for off, sfx in zip(model.road_offsets, core.asm.corners)]
        self.wheelbase = -min(model.road_offsets)
        params = core.asm.vehicle.params
        self.seats = []
        if core.asm.model.n_road == 2:
            a = params.cg_to_front_axle
            # Drawing frame: front axle at x = 0, forward positive; seats sit behind the CG.
            self.seats = [(-(a + params.front_seat_offset), "_front"),
                          (-(a + params.rear_seat_offset), "_rear")]
            self.cg = a
        else:
            self.cg = 0.0

    def _road(self, i: int, xs: np.ndarray) -> np.ndarray:
        """Elevation at front-axle frame positions ``xs`` [m] (ahead positive), nearest sample."""
        core, ring = self.core, self.core.ring
        q = ring.rates[0]
        first = int(core.first_tick[i]) * ring.S // q
        now = max(int(core.tick), int(core.first_tick[i])) * ring.S // q
        j = np.rint(xs / (core.draws[i].speed * core.asm.sim.h * q)).astype(np.int64) + now
        j = np.clip(j, first, first + (ring.samples - 1) // q)
        return ring.front(i, j)

    def frame(self, i: int) -> np.ndarray:
        """(HEIGHT, WIDTH, 3) uint8 image of vehicle ``i``."""
        core, ax = self.core, self.ax
        sig = core.values((), i)
        k = EXAGGERATION
        ax.clear()
        ax.set_axis_off()
        span = max(1.5, 0.75 * self.wheelbase)
        x_lo, x_hi = -self.wheelbase - span, span
        xs = np.linspace(x_lo, x_hi, 200)
        z = k * self._road(i, xs)
        ax.fill_between(xs, z, -0.6, color="0.55")
        ax.plot(xs, z, color="0.2", lw=1.5)
        pitch = k * sig.get("pitch", 0.0)
        body_center = BODY_HEIGHT + k * sig.get("body_disp", 0.0)

        def body_y(x: float) -> float:
            return body_center + pitch * (x + self.cg)  # pitch > 0 lifts the front

        for x_axle, sfx in self.axles:
            x = -x_axle
            wheel_y = AXLE_HEIGHT + k * sig.get(f"wheel_disp{sfx}", 0.0)
            ax.add_patch(_circle((x, wheel_y), WHEEL_RADIUS, "0.15"))
            ax.add_patch(_circle((x, wheel_y), 0.45 * WHEEL_RADIUS, "0.7"))
            top = body_y(x) - 0.1
            sx, sy = _zigzag(x - 0.12, wheel_y, top)
            ax.plot(sx, sy, color="tab:blue", lw=1.5)
            ax.plot([x + 0.12, x + 0.12], [wheel_y, top], color="tab:gray", lw=1)
            ax.add_patch(_rect((x + 0.07, wheel_y + 0.1), 0.1, 0.5 * (top - wheel_y), "tab:gray"))
            f = sig.get(f"actuator_force{sfx}", 0.0)
            if abs(f) > 1.0:
                ax.annotate("", xy=(x, top + 0.25 * np.sign(f)), xytext=(x, top),
                            arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 2})
        x0, x1 = -self.wheelbase - 0.6, 0.6
        corners = [(x0, body_y(x0) - 0.1), (x1, body_y(x1) - 0.1), (x1, body_y(x1) + 0.25),
                   (x0, body_y(x0) + 0.25)]
        ax.add_patch(_polygon(corners, "tab:orange"))
        for x_seat, sfx in self.seats:
            attach = body_y(x_seat)
            y = attach + 0.3 + k * sig.get(f"seat_disp{sfx}", 0.0) - (attach - BODY_HEIGHT)
            ax.add_patch(_rect((x_seat - 0.15, y), 0.3, 0.15, "tab:green"))
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(-0.6, 1.8)
        ax.set_aspect("equal")
        d = core.draws[i]
        t = (core.tick - core.first_tick[i]) * core.dt
        ax.set_title(f"t = {t:5.2f} s   v = {d.speed:4.1f} m/s   ISO {d.road_class or '-'}"
                     f"   (vertical x{k:g})", fontsize=9)
        self.canvas.draw()
        rgba = np.asarray(self.canvas.buffer_rgba())
        return np.array(rgba[:, :, :3])

    def close(self) -> None:
        self.fig.clear()


def _circle(center, radius, color):
    from matplotlib.patches import Circle

    return Circle(center, radius, color=color)


def _rect(xy, w, h, color):
    from matplotlib.patches import Rectangle

    return Rectangle(xy, w, h, color=color)


def _polygon(points, color):
    from matplotlib.patches import Polygon

    return Polygon(points, closed=True, color=color, alpha=0.9)
