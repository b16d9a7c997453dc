"""Widget apps for the notebooks (ipywidgets), one module per topic. Controllers never import this."""

import io

import matplotlib.pyplot as plt


def show(fig) -> None:
    """Display ``fig`` in the current output area as one PNG, then close it.

    Used by every widget callback instead of ``plt.show()``: the inline backend renders a figure
    twice to crop it to a "tight" bounding box, while these figures lay themselves out
    (``tight_layout`` or ``layout="constrained"``), so one render is enough and a slider redraws
    faster (a light PNG compression saves another ~10 ms). Works the same with the Agg backend
    the tests use.
    """
    from IPython.display import Image, display

    buf = io.BytesIO()
    fig.savefig(buf, format="png", pil_kwargs={"compress_level": 1})  # fast PNG encoding
    plt.close(fig)
    display(Image(data=buf.getvalue(), format="png"))
