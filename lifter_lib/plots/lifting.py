"""Plots of simulated lifting runs (Chapters 5-6: Figs. 3-4, 9-11)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from . import _layout, _new_ax
from .live import View


def _hr_steps(result):
    s = result.setup
    t = [t for t, _ in s.hr] + [s.duration]
    h = [h for _, h in s.hr]
    return np.repeat(t, 2)[1:-1], np.repeat(h, 2)


def plot_trajectories(result, ax=None, t_range=None):
    """Ball and plate heights against time (Figs. 9-11, upper panel), with Hr dashed.

    Parameters
    ----------
    result : lifter_lib.sim.simulator.SimResult
    ax : matplotlib.axes.Axes, optional
    t_range : (float, float), optional
        The time window shown [s].

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_ax(ax, (9, 3.2))
    s = result.setup
    t_end = result.t[-1] + s.motor.ts if len(result.t) else s.duration
    t = np.arange(0.0, t_end, 1e-3)
    ax.plot(t, result.ball_at(t), lw=1.0, label="ball")
    ax.plot(result.t, result.plate_height, lw=1.0, label="plate")
    if s.controller == "controller1":
        ax.plot(*_hr_steps(result), "k--", lw=0.8, label="$H_r$")
    if result.status == "lost":
        ax.axvline(result.lost_time, color="r", lw=0.8, label="lost")
    if t_range is not None:
        ax.set_xlim(*t_range)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("height above the plate's lowest point [m]")
    ax.legend(loc="upper right", fontsize=8)
    return ax


def plot_peaks(result, ax=None):
    """Apex of each flight against the time of that apex (Fig. 4; Figs. 9-11 against Hr).

    Parameters
    ----------
    result : lifter_lib.sim.simulator.SimResult
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_ax(ax, (9, 3.2))
    c = result.collisions
    ax.plot(c.apex_time, c.apex, "o-", ms=3, lw=0.8, label="apex of each bounce")
    if result.setup.controller == "controller1":
        ax.plot(*_hr_steps(result), "k--", lw=0.8, label="$H_r$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("peak height [m]")
    ax.legend(loc="lower right", fontsize=8)
    return ax


class RunView(View):
    """One lifting run in three stacked panels (Figs. 9-11): heights, peaks, hit heights; a
    ``"controller1"`` run also shows Hr, Y_pref and the height targets. ``update`` takes a SimResult
    or a ``(result, title)`` pair; the caption is the title, or the number of hits and the status."""

    def __init__(self, fig, controller: str = "controller1"):
        super().__init__(fig)
        self.c1 = controller == "controller1"
        self.axes = ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
        self.ball = ax1.plot([], [], lw=1.0, label="ball")[0]
        self.plate = ax1.plot([], [], lw=1.0, label="plate")[0]
        self.lost = self.track(ax1.axvline(0.0, color="r", lw=0.8, label="_lost", visible=False))
        self.peaks = ax2.plot([], [], "o-", ms=3, lw=0.8, label="apex of each bounce")[0]
        self.hits = ax3.plot([], [], "o-", ms=3, lw=0.8, label="hit height $Y_p$")[0]
        self.hr, later = [], [self.ball, self.plate, self.peaks, self.hits]
        if self.c1:  # Hr and Y_pref, which most moves leave alone, are drawn first (LiveFigure keeps them)
            self.hr = [self.track(ax.plot([], [], "k--", lw=0.8, label="$H_r$")[0]) for ax in (ax1, ax2)]
            self.ypref = self.track(ax3.axhline(0.0, color="k", ls="--", lw=0.8, label="$Y_{pref}$"))
            self.yref = ax3.plot([], [], "x", ms=4, label="target $Y_{ref}$")[0]
            later.append(self.yref)
        self.track(*later)
        ax1.set_ylabel("height above the plate's\nlowest point [m]")
        ax2.set_ylabel("peak height [m]")
        ax3.set_ylabel("plate height at the hit [mm]")
        ax3.set_xlabel("time [s]")
        for ax, loc in ((ax1, "upper right"), (ax2, "lower right"), (ax3, "lower right")):
            self.on_top(ax.legend(loc=loc, fontsize=8))
        h = fig.get_figheight()  # [inch]: the margins hold the labels at any height
        _layout(fig, left=0.11, bottom=0.56 / h, top=1 - 0.24 / h, hspace=0.15)

    def update(self, result):
        r, title = result if isinstance(result, tuple) else (result, None)
        s, c = r.setup, r.collisions
        t_end = r.t[-1] + s.motor.ts if len(r.t) else s.duration
        # a 4 ms grid (a pixel is about 20 ms at 16 s) plus the exact hit instants, so every
        # bounce's tip is drawn where the ball meets the plate
        t = np.union1d(np.arange(0.0, t_end, 4e-3), c.time[c.time < t_end])
        ball = r.ball_at(t)
        self.ball.set_data(t, ball)
        self.plate.set_data(r.t, r.plate_height)
        self.lost.set_visible(r.status == "lost")
        if r.status == "lost":
            self.set_data(self.lost, [r.lost_time] * 2, [0, 1])
        self.peaks.set_data(c.apex_time, c.apex)
        self.hits.set_data(c.time, c.hit_height * 1e3)
        heights, peaks, hits = [ball, r.plate_height], [c.apex], [c.hit_height * 1e3]
        if self.c1:
            steps = _hr_steps(r)
            for line in self.hr:
                self.set_data(line, *steps)
            self.set_data(self.ypref, [0, 1], [s.c1.Ypref * 1e3] * 2)
            ok = ~np.isnan(c.Y_ref)
            self.yref.set_data(c.actual_next_time[ok], c.Y_ref[ok] * 1e3)
            heights.append(steps[1])
            peaks.append(steps[1])
            hits += [[s.c1.Ypref * 1e3], c.Y_ref[ok] * 1e3]
        self.fit(self.axes[0], "x", [0.0, s.duration], margin=0.0)
        self.fit(self.axes[0], "y", *heights, floor=0.0)
        self.fit(self.axes[1], "y", *peaks)
        self.fit(self.axes[2], "y", *hits)
        if title is None:
            status = f"lost at {r.lost_time:.2f} s: {r.lost_reason}" if r.status == "lost" else r.status
            title = f"{len(c)} hits, {status}"
        return self.caption(title)


def plot_run(result, title=None):
    """Trajectories, peaks and hit heights of one run, stacked (:class:`RunView`).

    Parameters
    ----------
    result : lifter_lib.sim.simulator.SimResult
    title : str, optional
        Default: the number of hits and the status.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = plt.figure(figsize=(9, 8))
    RunView(fig, result.setup.controller).update((result, title))
    return fig
