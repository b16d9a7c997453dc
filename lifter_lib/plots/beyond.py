"""Plots of Chapters 7-8: bifurcation diagram, eigenvalues, success maps, apex sequences."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from . import _layout, _new_ax
from .live import View


def bifurcation(scan, ax=None, window=None, sim_points=None):
    """Apex heights against crank speed (an :class:`lifter_lib.stability.OpenLoopScan`).

    Parameters
    ----------
    scan : lifter_lib.stability.open_loop.OpenLoopScan
        The exact impact map's apexes.
    ax : matplotlib.axes.Axes, optional
    window : (float, float), optional
        The predicted stable interval of crank speeds [rad/s].
    sim_points : (array_like, array_like), optional
        Crank speeds [rad/s] and apexes [m] of simulated runs.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_ax(ax, (9, 4))
    w = np.repeat(scan.omega, scan.apex.shape[1])
    ax.plot(w, 1e3 * scan.apex.ravel(), ",", color="k", alpha=0.6)
    ax.plot([], [], ".", color="k", label="exact impact map")
    if sim_points is not None:
        ax.plot(sim_points[0], 1e3 * np.asarray(sim_points[1]), "o", ms=3, mfc="none", color="C3",
                label="hybrid simulator")
    if window is not None:
        ax.axvspan(*window, color="C2", alpha=0.15, label="predicted stable period 1")
    ax.set_xlabel("crank speed ω [rad/s]")
    ax.set_ylabel("apex above the lowest plate point [mm]")
    ax.legend(loc="upper left", fontsize=8)
    return ax


def _unit_circle(ax):
    """The unit circle and the axes through 0 of a plot of eigenvalues, at equal scales."""
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(np.cos(t), np.sin(t), color="0.6", lw=1)
    ax.axhline(0, color="0.85", lw=0.5)
    ax.axvline(0, color="0.85", lw=0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("Re λ")
    ax.set_ylabel("Im λ")


def eigenvalues(predicted, fitted=None, ax=None, title=""):
    """Eigenvalues in the complex plane with the unit circle (map: crosses, fit: circles).

    Parameters
    ----------
    predicted : array_like of complex
        The bounce map's eigenvalues (at least one, finite).
    fitted : array_like of complex, optional
        Eigenvalues fitted to the simulator.
    ax : matplotlib.axes.Axes, optional
    title : str

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_ax(ax, (4, 4))
    _unit_circle(ax)
    p = np.asarray(predicted)
    ax.plot(p.real, p.imag, "x", ms=9, mew=2, color="C0", label="bounce map (ideal Controller 2)")
    if fitted is not None:
        f = np.asarray(fitted)
        ax.plot(f.real, f.imag, "o", mfc="none", ms=9, color="C3", label="fitted to the simulator")
    lim = max(1.1, 1.1 * float(np.max(np.abs(p))))
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="lower left", fontsize=7)
    return ax


def apex_sequences(collision_tables, labels, ax=None, hr=None):
    """Apex of each flight against its time, for several runs (Hr steps dashed if given).

    Parameters
    ----------
    collision_tables : sequence of lifter_lib.sim.simulator.Collisions
        One per run.
    labels : sequence of str
        One legend entry per run.
    ax : matplotlib.axes.Axes, optional
    hr : (array_like, array_like), optional
        Step times [s] and desired heights [m].

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_ax(ax, (9, 3.4))
    for c, lab in zip(collision_tables, labels, strict=False):
        ax.plot(c.apex_time, 1e3 * c.apex, ".-", ms=4, lw=0.8, label=lab)
    if hr is not None:
        t, h = hr
        ax.step(t, 1e3 * np.asarray(h), where="post", color="k", ls="--", lw=1, label="Hr")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("apex [mm]")
    ax.legend(fontsize=8)
    return ax


def success_map(x, y, values, ok=None, ax=None, x_label=None, y_label=None, label="", cmap="viridis",
                vmax=None):
    """A success map: ``values`` in colour on the grid, NaN grey, and the edge of the region where
    ``ok`` holds (default: where ``values`` is finite) as a black line.

    Parameters
    ----------
    x, y : array_like
        The grids (columns, rows).
    values : array_like, shape (len(y), len(x))
        What the colour shows (bounces to settle, an error in mm, ...); NaN where the run is lost.
    ok : array_like of bool, optional
        The cells that succeed, same shape as ``values``.
    ax : matplotlib.axes.Axes, optional
    x_label, y_label : str, optional
    label : str
        The colour bar's label.
    cmap : str
    vmax : float, optional
        The value at the top of the colour scale.

    Returns
    -------
    matplotlib.axes.Axes
    """
    x, y, v = (np.asarray(a, dtype=float) for a in (x, y, values))
    ok = np.isfinite(v) if ok is None else np.asarray(ok, dtype=bool)
    ax = _new_ax(ax, (5.5, 4.2))
    im = ax.pcolormesh(x, y, np.ma.masked_invalid(v), cmap=cmap, vmin=0 if vmax is not None else None,
                       vmax=vmax, shading="nearest")
    ax.set_facecolor("0.8")
    if x.size > 1 and y.size > 1 and ok.any() and not ok.all():
        ax.contour(x, y, ok.astype(float), levels=[0.5], colors="k", linewidths=1.2)
    plt.colorbar(im, ax=ax, label=label)
    ax.set_xlabel(x_label or "x")
    ax.set_ylabel(y_label or "y")
    return ax


class GainsView(View):
    """Chapter 7's gains view: the bounce map's eigenvalues beside the simulated apex sequence."""

    def __init__(self, fig):
        super().__init__(fig)
        self.ax_e, self.ax_a = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 2.2]})
        ae, aa = self.ax_e, self.ax_a
        _unit_circle(ae)
        self.eig = ae.plot([], [], "x", ms=9, mew=2, color="C0", label="bounce map (ideal Controller 2)")[0]
        self.on_top(ae.legend(loc="lower left", fontsize=7))
        self.apex = aa.plot([], [], ".-", ms=4, lw=0.8, label="simulated")[0]
        self.hr = aa.step([], [], where="post", color="k", ls="--", lw=1, label="Hr")[0]
        self.track(self.hr, self.eig, self.apex)  # Hr first: the gains leave it alone (LiveFigure keeps it)
        aa.set_xlabel("time [s]")
        aa.set_ylabel("apex [mm]")
        self.on_top(aa.legend(fontsize=8, loc="lower right"))
        _layout(fig, left=0.08, right=0.98, bottom=0.13, top=0.95, wspace=0.22)

    def update(self, result):
        lam, c = result["eigenvalues"], result["collisions"]
        if lam is None:
            self.eig.set_data([], [])
            lim = 1.1
        else:
            lam = np.asarray(lam)
            self.eig.set_data(lam.real, lam.imag)
            lim = max(1.1, 1.1 * float(np.max(np.abs(lam))))
        for which in ("x", "y"):
            self.fit(self.ax_e, which, [-lim, lim], margin=0.0, shrink=0.8)
        t_hr, h_hr = result["hr"]
        self.set_data(self.hr, t_hr, 1e3 * np.asarray(h_hr))
        self.apex.set_data(c.apex_time, 1e3 * c.apex)
        self.fit(self.ax_a, "x", [0.0, t_hr[-1]], margin=0.0)
        self.fit(self.ax_a, "y", 1e3 * c.apex, 1e3 * np.asarray(h_hr))
        return self.caption(result["caption"])

