"""A Fig. 3-like record of a simulated run: the plate's height (the potentiometer) and the
relative speed at each hit (a stand-in for the microphone's loudness).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from . import _layout


def sensor_record(result, axes=None, t_range=None):
    """Two stacked panels: the plate's height [mm] and the hits' relative speed [m/s] against time.

    Parameters
    ----------
    result : lifter_lib.sim.simulator.SimResult
        A simulated run (open control or Controller 1).
    axes : pair of matplotlib.axes.Axes, optional
        Where to draw (default: a new figure with two rows sharing the time axis).
    t_range : (float, float), optional
        The time window [s].

    Returns
    -------
    pair of matplotlib.axes.Axes
    """
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(9, 4.6), sharex=True, height_ratios=(3, 2))
        _layout(fig, left=0.09, bottom=0.11, top=0.92, hspace=0.12)
    top, bottom = axes
    c = result.collisions
    top.plot(result.t, result.plate_height * 1e3, lw=1.0, color="C1")
    top.set_ylabel("plate height [mm]\n(potentiometer)")
    rel = c.ball_speed_after - c.plate_speed
    bottom.vlines(c.measured_time, 0.0, rel, colors="C3", lw=1.4)
    bottom.plot(c.measured_time, rel, "v", color="C3", ms=4)
    bottom.set_ylabel("hit: relative speed\nafter impact [m/s]")
    bottom.set_ylim(0.0, 1.15 * max(float(np.max(rel)) if len(rel) else 1.0, 1e-3))
    bottom.set_xlabel("time [s]")
    if t_range is not None:
        bottom.set_xlim(*t_range)
    return top, bottom

