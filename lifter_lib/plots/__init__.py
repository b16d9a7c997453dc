"""Plot helpers, one module per topic. Each takes an optional ``ax`` and returns what it drew;
the slider views' drawings are :class:`lifter_lib.plots.live.View` subclasses.
"""

from __future__ import annotations

__all__: list[str] = []  # the plot functions are listed by their modules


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
