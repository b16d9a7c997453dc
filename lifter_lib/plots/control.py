"""Plots for Controller 2 (Section 3): the horizons of Fig. 5 and runs like Figs. 6-7."""

from __future__ import annotations

import numpy as np

from ..errors import require_int, require_positive
from . import _layout
from .live import View


def plot_horizons(T: float = 0.5, N: int = 4, axes=None):
    """Fig. 5: the interval each plan covers, (a) constant horizon T, (b) shrinking to t = T.

    Parameters
    ----------
    T : float
        The horizon [s].
    N : int
        The division number [-].
    axes : pair of matplotlib.axes.Axes, optional
        Where to draw (a) and (b).

    Returns
    -------
    (matplotlib.figure.Figure, list of matplotlib.axes.Axes)
    """
    import matplotlib.pyplot as plt

    T, N = require_positive("T", T), require_int("N", N, 1, 100)
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7, 4.2), sharex=True)
    ax_a, ax_b = axes
    fig = ax_a.figure
    dh = T / N
    for ax, shrinking in ((ax_a, False), (ax_b, True)):
        for i in range(N):
            t0 = i * dh
            end = T if shrinking else t0 + T
            ax.plot([t0, end], [i, i], color="0.6", lw=2)
            ax.plot([t0, t0 + dh], [i, i], color="C0" if shrinking else "C1", lw=6, solid_capstyle="butt")
            ax.plot([end], [i], marker="|", ms=12, color="k")
        ax.axvline(T, color="k", ls="--", lw=1)
        ax.set_ylabel("update i")
        ax.set_yticks(range(N))
        ax.invert_yaxis()
    ax_a.set_title(f"(a) conventional: constant horizon T = {T:g} s, terminal time moves away")
    ax_b.set_title(f"(b) paper: horizon T - i dh shrinks to the fixed end T (dh = {dh:g} s)")
    ax_b.set_xlabel("time t [s]")
    ax_a.set_xlim(-0.02 * T, 2 * T)
    _layout(fig, left=0.1, bottom=0.12, top=0.92, hspace=0.45)
    return fig, [ax_a, ax_b]


_RUN_LABELS = {"speed": "speed y' [rad/s]", "angle": "angle y [rad]", "input": "input u [V]"}


class RunsView(View):
    """Runs of the motor against time (Figs. 6-7), one panel per quantity ("speed", "angle", "input"),
    one legend entry per run in ``labels``; dotted lines at the re-plans if ``show_replans``. It draws
    on ``axes`` if given, else on ``fig``."""

    def __init__(self, fig, labels, quantities=("speed", "angle", "input"), show_replans=True,
                 axes=None):
        super().__init__(fig)
        self.quantities, self.labels = tuple(quantities), list(labels)
        if axes is None:
            axes = fig.subplots(len(self.quantities), 1, sharex=True, squeeze=False)[:, 0]
        self.axes = list(np.ravel(axes))
        self.show_replans = bool(show_replans)
        self.curves = []  # per run: one artist per quantity
        self.replans = []
        for j, label in enumerate(self.labels):
            row = []
            for ax, q in zip(self.axes, self.quantities, strict=True):
                if q == "input":
                    row.append(ax.stairs([0.0], [0.0, 1.0], color=f"C{j}", label=label, baseline=None))
                else:
                    row.append(ax.plot([], [], color=f"C{j}", label=label)[0])
            self.curves.append(row)
            if show_replans:
                last = self.axes[-1]
                self.replans.append(last.vlines([], 0, 1, transform=last.get_xaxis_transform(),
                                                colors=f"C{j}", linestyles=":", lw=0.8, alpha=0.6))
        # the re-plans first: a move of alpha leaves them alone, and LiveFigure keeps them drawn
        self.track(*self.replans, *[a for row in self.curves for a in row])
        self.targets = {}
        for ax, q in zip(self.axes, self.quantities, strict=True):
            if q == "speed":
                self.targets["speed_line"] = self.track(ax.axhline(0.0, color="k", ls="--", lw=1,
                                                                   label="target speed"))
                self.targets["speed"] = self.track(ax.plot([], [], "kx", ms=8)[0])
            elif q == "angle":
                self.targets["angle"] = self.track(ax.plot([], [], "kx", ms=8, label="target angle")[0])
            ax.set_ylabel(_RUN_LABELS[q])
            ax.grid(alpha=0.3)
        self.on_top(self.axes[0].legend(loc="upper right", fontsize=8))
        self.axes[-1].set_xlabel("time t [s]")
        h = fig.get_figheight()
        _layout(fig, left=0.13, bottom=0.3 / h + 0.05, top=1 - 0.2 / h, hspace=0.25)

    def update(self, result):
        runs, title = result if isinstance(result, tuple) else (result, "")
        runs = list(runs.values())
        per_panel = {q: [] for q in self.quantities}
        for run, row, j in zip(runs, self.curves, range(len(runs)), strict=True):
            for artist, q in zip(row, self.quantities, strict=True):
                if q == "input":
                    artist.set_data(run.u, run.t)
                    per_panel[q].append(run.u)
                else:
                    y = run.speed if q == "speed" else run.angle
                    artist.set_data(run.t, y)
                    per_panel[q].append(y)
            if self.show_replans:
                tr = np.asarray(run.replans)[1:] if len(run.replans) > 1 else np.empty(0)
                if not np.array_equal([seg[0, 0] for seg in self.replans[j].get_segments()], tr):
                    self.replans[j].set_segments([[(t, 0.0), (t, 1.0)] for t in tr])
        yT, vT, T = runs[0].target
        if "speed" in self.targets:
            self.targets["speed_line"].set_ydata([vT, vT])
            self.targets["speed"].set_data([T], [vT])
            per_panel["speed"].append([vT])
        if "angle" in self.targets:
            self.targets["angle"].set_data([T], [yT])
            per_panel["angle"].append([yT])
        self.fit(self.axes[0], "x", *[r.t for r in runs], margin=0.0)
        for ax, q in zip(self.axes, self.quantities, strict=True):
            self.fit(ax, "y", *per_panel[q])
        return self.caption(title)


def plot_runs(runs: dict, axes=None, quantities=("speed", "angle", "input"), show_replans=True):
    """Runs against time, one panel per quantity (:class:`RunsView` drawn once).

    Parameters
    ----------
    runs : dict
        Label -> :class:`lifter_lib.control.rhc.MotorRun`.
    axes : sequence of matplotlib.axes.Axes, optional
        One per quantity (default: a new figure).
    quantities : sequence of {"speed", "angle", "input"}
    show_replans : bool
        Dotted lines at the re-plan instants.

    Returns
    -------
    (matplotlib.figure.Figure, list of matplotlib.axes.Axes)
    """
    import matplotlib.pyplot as plt

    height = 2.4 * len(quantities)  # [inch]
    fig = plt.figure(figsize=(7, height)) if axes is None else np.ravel(axes)[0].figure
    view = RunsView(fig, list(runs), quantities, show_replans, axes=axes)
    view.update(runs)
    return fig, view.axes

