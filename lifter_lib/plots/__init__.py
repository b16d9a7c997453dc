"""Plot helpers, one module per topic. Each takes an optional ``ax`` and returns what it drew."""


def fixed_layout(fig, *, left=0.08, right=0.97, bottom=0.1, top=0.93, hspace=0.3, wspace=0.3):
    """Place the axes with fixed margins (fractions of the figure).

    A cheap stand-in for ``tight_layout``/``layout="constrained"``, which measure every label
    before drawing (0.1-0.2 s for the course's multi-panel figures: most of a slider's redraw
    time). The defaults leave room for tick labels, axis labels and a one-line suptitle.
    """
    fig.subplots_adjust(left=left, right=right, bottom=bottom, top=top, hspace=hspace, wspace=wspace)
    return fig
