"""Plots of the slider-crank (Chapter 1): Eq. 1 over a revolution, and the mechanism beside it in
:class:`MechanismView`, the slider view."""

from __future__ import annotations

import numpy as np

from ..machine.linkage import Linkage
from . import _layout, _new_ax
from .live import View


def _label_y_axes(ay, asl) -> tuple[list, list]:
    """Labels of Y(θ) (left axis) and its slope (right), and their legend entries together."""
    asl.axhline(0, color="C1", lw=0.5)
    ay.set_xlim(-180, 180)
    ay.set_xlabel("crank angle θ [deg]")
    ay.set_ylabel("Y [mm]", color="C0")
    asl.set_ylabel("dY/dθ [mm/rad]", color="C1")
    h1, l1 = ay.get_legend_handles_labels()
    h2, l2 = asl.get_legend_handles_labels()
    return h1 + h2, l1 + l2


def height_and_slope(linkage: Linkage | None = None, ax=None):
    """Plate displacement Y(theta) and dY/dtheta over one revolution (Eq. 1); marks the rising branch.

    Parameters
    ----------
    linkage : Linkage, optional
        The slider-crank (default: the paper's).
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    (matplotlib.axes.Axes, matplotlib.axes.Axes)
        The displacement axes (left) and the slope axes (right).
    """
    k = linkage or Linkage()
    ax = _new_ax(ax, (8, 3.6))
    th = np.linspace(-np.pi, np.pi, 721)
    deg = np.degrees(th)
    ax.plot(deg, 1e3 * k.displacement(th), color="C0", label="displacement Y above lowest point")
    ax.axvspan(np.degrees(k.theta_bottom), np.degrees(k.theta_top), color="C0", alpha=0.08,
               label="rising branch")
    ax2 = ax.twinx()
    ax2.plot(deg, 1e3 * k.dheight(th), color="C1", label="dY/dθ")
    tf = k.theta_fastest
    ax2.plot(np.degrees(tf), 1e3 * k.dheight(tf), "o", color="C1", label="fastest point")
    tm = k.theta_from_displacement(k.stroke / 2)
    ax.plot(np.degrees(tm), 1e3 * k.stroke / 2, "s", color="C0", label="middle of the stroke")
    ax.legend(*_label_y_axes(ax, ax2), loc="lower left", fontsize=8)
    return ax, ax2


class MechanismView(View):
    """The mechanism at one crank angle beside Y(θ) and its slope over a revolution (Chapter 1, Eq. 1)."""

    def __init__(self, fig):
        super().__init__(fig)
        gs = fig.add_gridspec(1, 2, width_ratios=[1, 1.6])
        self.ax_m = am = fig.add_subplot(gs[0, 0])
        self.ax_y = ay = fig.add_subplot(gs[0, 1])
        self.ax_s = asl = ay.twinx()
        # first what only the linkage changes (redrawn when the rod does), then what the angle moves
        self.circle = self.track(am.plot([], [], ":", color="0.6", lw=0.8)[0])
        self.guide = self.track(am.plot([], [], color="0.5", lw=6, alpha=0.3, label="guide")[0])
        self.limits = [self.track(am.axhline(0.0, color="C3", lw=0.6, ls="--")) for _ in range(2)]
        self.span = self.track(ay.axvspan(-1.0, 1.0, color="C0", alpha=0.08, label="rising branch"))
        self.Y = self.track(ay.plot([], [], color="C0", label="displacement Y above lowest point")[0])
        self.mid = self.track(ay.plot([], [], "s", color="C0", label="middle of the stroke")[0])
        self.slope = self.track(asl.plot([], [], color="C1", label="dY/dθ")[0])
        self.fast = self.track(asl.plot([], [], "o", color="C1", label="fastest point")[0])
        self.crank = self.track(am.plot([], [], "-o", color="C0", lw=3, label="crank L1")[0])
        self.rod = self.track(am.plot([], [], "-o", color="C2", lw=2, label="rod L2")[0])
        self.plate = self.track(am.plot([], [], color="C3", lw=5, label="plate")[0])
        self.cursor = self.track(ay.axvline(0.0, color="k", lw=1))
        self.dot = self.track(ay.plot([], [], "ko")[0])
        self._curves = None  # the linkage and the heights the curves show
        am.plot(0, 0, "ks", ms=8)
        am.set_aspect("equal")
        am.set_xlabel("x [m]")
        am.set_ylabel("height above the motor shaft [m]")
        self.on_top(am.legend(loc="upper left", fontsize=7))
        self.on_top(asl.legend(*_label_y_axes(ay, asl), loc="lower left", fontsize=8))
        _layout(fig, left=0.07, right=0.93, bottom=0.13, top=0.9, wspace=0.35)

    def update(self, state):
        k, theta = state["linkage"], float(state["theta"])
        grid, h = np.asarray(state["grid"], float), np.asarray(state["height"], float)
        h_now = float(state["height_now"])
        lowest = float(np.min(h))
        Y, Y_now = 1e3 * (h - lowest), 1e3 * (h_now - lowest)
        if self._curves is None or self._curves[0] != k or not np.array_equal(self._curves[1], h):
            self._curves = (k, h)  # a new rod: the curves change (an unchanged one is left alone)
            self._show_linkage(k, grid, Y)
        (ox, oy), (px, py), (qx, _) = k.joints(theta)
        self.crank.set_data([ox, px], [oy, py])
        self.rod.set_data([px, qx], [py, h_now])
        self.plate.set_data([k.L - 0.03, k.L + 0.03], [h_now, h_now])
        self.cursor.set_xdata([np.degrees(theta)] * 2)
        self.dot.set_data([np.degrees(theta)], [Y_now])
        return self.caption(f"θ = {np.degrees(theta):.0f}°: plate Y = {Y_now:.1f} mm above its lowest point "
                            f"(L1 = {k.L1:g} m, L2 = {k.L2:g} m)")

    def _show_linkage(self, k, grid, Y):
        """The crank circle, the guide, the stroke's limits, Y(θ) and its slope for the linkage ``k``."""
        slope = np.gradient(Y, grid)
        c = np.linspace(0, 2 * np.pi, 100)
        self.circle.set_data(k.L1 * np.cos(c), k.L1 * np.sin(c))
        self.guide.set_data([k.L, k.L], [k.y_min - 0.02, k.y_max + 0.02])
        for line, yy in zip(self.limits, (k.y_min, k.y_max), strict=True):
            line.set_ydata([yy, yy])
        self.ax_m.set_xlim(-0.04, k.L + 0.05)
        self.fit(self.ax_m, "y", [-0.04, k.y_max + 0.03], margin=0.0, shrink=0.8)
        deg = np.degrees(grid)
        self.Y.set_data(deg, Y)
        self.slope.set_data(deg, slope)
        self.span.set_x(np.degrees(k.theta_bottom))
        self.span.set_width(np.degrees(k.theta_top - k.theta_bottom))
        tm = float(k.theta_from_displacement(k.stroke / 2))
        self.mid.set_data([np.degrees(tm)], [np.interp(tm, grid, Y)])
        self.fast.set_data([np.degrees(k.theta_fastest)], [np.interp(k.theta_fastest, grid, slope)])
        self.fit(self.ax_y, "y", Y, floor=0.0)
        self.fit(self.ax_s, "y", slope, [0.0])
