"""Plots for Chapter 4 (listening to the ball): signal with impacts, one impact close up,
intervals and e, heights, the drift of the interval ratio. Each takes an optional ``ax`` and
returns it (or the figure)."""

from __future__ import annotations

import textwrap

import matplotlib.pyplot as plt
import numpy as np

from ..errors import require, require_finite, require_positive
from . import _new_ax
from .live import View


def _ax(ax, figsize=(9, 3)):
    return _new_ax(ax, figsize, layout="constrained")


def _marks(ax, times, label, offset=0.0, scale=1.0, **style):
    """Vertical lines at ``times`` (shifted by ``offset``, times ``scale``), one legend entry."""
    if len(times):
        ax.vlines((np.asarray(times) - offset) * scale, 0, 1, transform=ax.get_xaxis_transform(), label=label, **style)


def plot_signal(rec, impacts=None, truth=None, ax=None, title=None):
    """The microphone signal (like Fig. 2) with detected onsets (and true impacts) marked.

    Parameters
    ----------
    rec : lifter_lib.sound.loading.Recording
        The recording.
    impacts : lifter_lib.sound.detection.Impacts, optional
        Detected onsets (red).
    truth : array_like, optional
        True impact times [s] (green).
    ax : matplotlib.axes.Axes, optional
    title : str, optional
        Default: the name, rate and channel.

    Returns
    -------
    matplotlib.axes.Axes
    """
    truth = None if truth is None else np.asarray(truth, dtype=float)
    ax = _ax(ax)
    t = rec.times
    step = max(1, rec.samples.size // 200_000)
    ax.plot(t[::step], rec.samples[::step], lw=0.4, color="0.3")
    if truth is not None:
        _marks(ax, truth, "true impact", color="tab:green", lw=1.5, alpha=0.35)
    if impacts is not None:
        _marks(ax, impacts.times, f"detected ({impacts.method})", color="tab:red", lw=0.8, ls="--")
    ax.set(xlabel="time [s]", ylabel="microphone [full scale]",
           title=title or f"{rec.name}: {rec.sample_rate} Hz, channel {rec.channel}")
    if (impacts is not None and len(impacts)) or truth is not None:
        ax.legend(loc="upper right", fontsize=8)
    return ax


class DetectorView(View):
    """What the detector sees and finds (Chapter 4's slider view), in two panels."""

    def __init__(self, fig, rec, truth=None):
        super().__init__(fig)
        self.ax, self.ax_env = ax, ae = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [1, 1]})
        plot_signal(rec, None, truth=truth, ax=ax)
        ax.set_xlabel("")
        # the energy and its floor first: the sliders leave them as they are, so they are drawn once
        self.energy = self.track(ae.plot([], [], lw=0.6, color="0.3", label="energy")[0])
        self.floor = self.track(ae.plot([], [], lw=0.8, color="C2", label="noise floor")[0])
        self.detected = self.track(ax.vlines([], 0, 1, transform=ax.get_xaxis_transform(), colors="tab:red",
                                             linestyles="--", lw=0.8, label="detected onset"))
        self.on_top(ax.legend(loc="upper right", fontsize=8))
        self.threshold = self.track(ae.plot([], [], "--", lw=1.0, color="C3", label="threshold")[0])
        self.onsets = self.track(ae.vlines([], 0, 1, transform=ae.get_xaxis_transform(), colors="tab:red",
                                           linestyles="--", lw=0.8))
        self.hold = self.track(ae.hlines([], [], [], transform=ae.get_xaxis_transform(), colors="tab:red",
                                         lw=4, alpha=0.35, label="hold-off"))
        ae.set(xlabel="time [s]", ylabel="energy [dB]")
        self.on_top(ae.legend(loc="upper right", fontsize=8, ncols=4))
        fig.subplots_adjust(left=0.08, right=0.97, bottom=0.1, top=0.94, hspace=0.12)

    def update(self, result):
        imp, env = result["impacts"], result["envelope"]
        self.detected.set_segments([[(t, 0.0), (t, 1.0)] for t in imp.times])
        self.onsets.set_segments([[(t, 0.0), (t, 1.0)] for t in imp.times])
        self.hold.set_segments([[(t, 0.96), (t + result["hold_off_s"], 0.96)] for t in imp.times])
        db = [10 * np.log10(np.maximum(v, 1e-20)) for v in (env.energy, env.floor, env.threshold)]
        for line, y in zip((self.energy, self.floor, self.threshold), db, strict=True):
            self.set_data(line, env.times, y)
        self.fit(self.ax_env, "y", *db)
        return self.caption("\n".join(result["lines"]), fontsize=8)


def plot_zoom(rec, onset, impacts=None, truth=None, before=0.002, after=0.006, ax=None):
    """One impact close up, in milliseconds around ``onset``, with its samples.

    Parameters
    ----------
    rec : lifter_lib.sound.loading.Recording
        The recording.
    onset : float
        The instant shown at 0 [s].
    impacts : lifter_lib.sound.detection.Impacts, optional
        Detected onsets (red).
    truth : array_like, optional
        True impact times [s] (green).
    before, after : float
        The window before and after ``onset`` [s].
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    onset, before, after = require_finite("onset", onset), require_positive("before", before), require_positive("after", after)
    require(0.0 <= onset <= rec.duration, f"onset = {onset:g} s must lie inside the recording [0, {rec.duration:g}] s")
    truth = None if truth is None else np.asarray(truth, dtype=float)
    ax = _ax(ax, (6, 3))
    sr = rec.sample_rate
    i0, i1 = max(0, int((onset - before) * sr)), min(rec.samples.size, int((onset + after) * sr))
    tt = (np.arange(i0, i1) / sr - onset) * 1000
    ax.plot(tt, rec.samples[i0:i1], ".-", lw=0.6, ms=2, color="0.3", label="samples")
    if truth is not None:
        _marks(ax, truth[np.abs(truth - onset) < after], "true onset", onset, 1000, color="tab:green", lw=2, alpha=0.5)
    if impacts is not None:
        t = impacts.times
        _marks(ax, t[(t - onset > -before) & (t - onset < after)], "detected onset", onset, 1000, color="tab:red", ls="--")
    ax.set(xlabel=f"time after {onset:.5f} s [ms]", ylabel="microphone [full scale]")
    ax.legend(fontsize=8)
    return ax


def plot_intervals(res, ax=None):
    """log T(k) against k with the fitted line; its slope is log e (Eq. 12 over a bouncing run).

    Parameters
    ----------
    res : lifter_lib.sound.restitution.Restitution
        The estimate of e.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _ax(ax, (5, 3.2))
    k = np.arange(res.intervals.size)
    ax.semilogy(k, res.intervals, "o", label="intervals")
    fit_T0 = np.exp(np.mean(np.log(res.intervals) - k * np.log(res.estimate)))
    ax.semilogy(k, fit_T0 * res.estimate**k, "-", lw=1,
                label=f"fit: e = {res.estimate:.4f} [{res.ci95[0]:.4f}, {res.ci95[1]:.4f}]")
    ax.set(xlabel="bounce k", ylabel="interval T(k) [s]")
    ax.legend(fontsize=8)
    return ax


def _plot_heights(res, ax=None):
    """Apex height per bounce: g T^2/8 without drag and the drag-corrected height."""
    ax = _ax(ax, (5, 3.2))
    k = np.arange(res.heights_m.size)
    ax.bar(k - 0.2, res.heights_m * 100, width=0.4, label="g T²/8 (no drag)")
    ax.bar(k + 0.2, res.drag_heights_m * 100, width=0.4, label=f"with drag (C_d = {res.ball.cd:g})")
    ax.set(xlabel="bounce k", ylabel="apex height [cm]")
    ax.legend(fontsize=8)
    return ax


def _plot_envelope(env, impacts=None, ax=None, title=None):
    """The detector's band energy (as an rms level) with detected onsets: for recordings too
    long to keep in memory, and to see the threshold the detector used."""
    ax = _ax(ax)
    step = max(1, env.energy.size // 200_000)
    ax.semilogy(env.times[::step], np.sqrt(env.energy[::step]) + 1e-12, lw=0.4, color="0.3", label="band rms")
    ax.semilogy(env.times[::step], np.sqrt(env.threshold[::step]), lw=0.8, color="tab:orange", label="threshold")
    if impacts is not None:
        _marks(ax, impacts.times, "detected", color="tab:red", lw=0.8, ls="--")
    ax.set(xlabel="time [s]", ylabel="band rms [full scale]", title=title or "detector envelope")
    ax.legend(loc="upper right", fontsize=8)
    return ax


def _plot_events(impacts, ax=None, title=None):
    """Event times (a phyphox export has no waveform): one stem per event."""
    ax = _ax(ax)
    ax.vlines(impacts.times, 0, 1, color="tab:red", lw=1)
    ax.set(yticks=[], xlabel="time [s]", title=title or f"{len(impacts)} event times")
    return ax


def plot_drift(comparison, ax=None):
    """Observed interval ratios along the sequence against what each explanation predicts.

    Parameters
    ----------
    comparison : lifter_lib.sound.restitution.DriftComparison
        From :func:`lifter_lib.sound.compare_drift`.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _ax(ax, (6.5, 3.4))
    k = np.arange(comparison.observed.size)
    ax.plot(k, comparison.observed, "o", ms=4, color="0.3", label="observed T(k+1)/T(k)")
    for m, style in zip(comparison.models, ["-", "--", "-."], strict=False):
        ax.plot(k, m.ratios, style, lw=1.5, label=f"{m.name} (rms {m.rms:.4f})")
    ax.set(xlabel="bounce k", ylabel="interval ratio")
    ax.legend(fontsize=8)
    return ax


def plot_analysis(a):
    """The CLI's and the widgets' figure: signal (or envelope, or events), intervals and heights."""
    fig = plt.figure(figsize=(10, 6), layout="constrained")
    gs = fig.add_gridspec(2, 2)
    top = fig.add_subplot(gs[0, :])
    if a.recording is not None:
        plot_signal(a.recording, a.impacts, ax=top)
    elif a.envelope is not None:
        _plot_envelope(a.envelope, a.impacts, ax=top, title=f"{a.info.name}: detector envelope")
    else:
        _plot_events(a.impacts, ax=top, title=f"{a.info.name}: {len(a.impacts)} event times")
    if a.restitution is not None:
        plot_intervals(a.restitution, ax=fig.add_subplot(gs[1, 0]))
        _plot_heights(a.restitution, ax=fig.add_subplot(gs[1, 1]))
    else:
        ax = fig.add_subplot(gs[1, :])
        ax.text(0.5, 0.5, "\n".join(textwrap.wrap(a.message, 90)), ha="center", va="center")
        ax.set_axis_off()
    return fig

