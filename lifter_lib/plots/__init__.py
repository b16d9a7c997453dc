"""Plot helpers, one module per topic. Each takes an optional ``ax`` and returns what it drew;
the slider views' drawings are :class:`lifter_lib.plots.live.View` subclasses.
"""

from __future__ import annotations

__all__ = ["apex_sequences", "bifurcation", "eigenvalues", "fig8", "height_and_slope", "lifting_animation",
           "plot_drift", "plot_horizons", "plot_intervals", "plot_peaks", "plot_run", "plot_runs", "plot_signal",
           "plot_trajectories", "plot_zoom", "sensor_record", "success_map"]


def _layout(fig, *, left=0.08, right=0.97, bottom=0.1, top=0.93, hspace=0.3, wspace=0.3):
    """Fixed margins (fractions of the figure): a cheap stand-in for ``tight_layout``, which
    measures every label before drawing (most of a slider's redraw time)."""
    fig.subplots_adjust(left=left, right=right, bottom=bottom, top=top, hspace=hspace, wspace=wspace)
    return fig


def _new_ax(ax, figsize, **kw):
    """``ax``, or the axes of a new pyplot figure of ``figsize`` [inch]."""
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=figsize, **kw)
    return ax


# the public plots, imported last: their modules import the two helpers above
from .acoustics import plot_drift, plot_intervals, plot_signal, plot_zoom  # noqa: E402
from .animation import lifting_animation  # noqa: E402
from .beyond import apex_sequences, bifurcation, eigenvalues, success_map  # noqa: E402
from .control import plot_horizons, plot_runs  # noqa: E402
from .diagrams import fig8  # noqa: E402
from .lifting import plot_peaks, plot_run, plot_trajectories  # noqa: E402
from .machine import height_and_slope  # noqa: E402
from .sensors import sensor_record  # noqa: E402
