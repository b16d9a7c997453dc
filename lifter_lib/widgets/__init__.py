"""Interactive views of the course: controls that run a function and redraw one live figure.

A :class:`LiveApp` joins ``compute(**values)`` (a LifterError, or any error of the student's functions
``user_code={parameter: function}``, is the caption), a ``view`` (:class:`lifter_lib.plots.live.View`) that
draws its result, and ``controls``, a dict ``{name: widget}``. Moves during a redraw merge into one redraw.
"""

from __future__ import annotations

import asyncio
import base64
import html
import io
import time
import uuid
import weakref

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np

from ..errors import LifterError, require
from ..plots.live import LiveFigure, View, png_of

STYLE = {"description_width": "initial"}


def show(fig) -> None:
    """Display ``fig`` in the current output area as one PNG, then close it."""
    from IPython.display import Image, display

    buf = io.BytesIO()
    fig.savefig(buf, format="png", pil_kwargs={"compress_level": 1})  # fast PNG encoding
    plt.close(fig)
    display(Image(data=buf.getvalue(), format="png"))


def slider(value, lo, hi, step, label, *, continuous: bool = False, fmt: str | None = None,
           width: str = "420px"):
    """A slider labelled ``label`` (unit in brackets): an IntSlider when value, bounds and step are all
    ints, else a FloatSlider; ``continuous`` redraws while dragging, ``fmt`` is its readout format."""
    ints = all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in (value, lo, hi, step))
    value, lo, hi, step = (int(v) if ints else float(v) for v in (value, lo, hi, step))
    kw = dict(value=value, min=lo, max=hi, step=step, description=label,
              continuous_update=continuous, style=STYLE, layout=W.Layout(width=width))
    if fmt is not None:
        kw["readout_format"] = fmt
    return W.IntSlider(**kw) if ints else W.FloatSlider(**kw)


def returned(value, cls, param: str, fn):
    """``value``, what ``fn`` (given as ``param``) returned, if it is a ``cls``; else a LifterError saying so."""
    require(isinstance(value, cls), f"{param}={getattr(fn, '__name__', type(fn).__name__)} returned "
                                    f"{type(value).__name__}; it must return {cls.__name__}")
    return value


def _kernel_event() -> asyncio.AbstractEventLoop | None:
    """The running event loop when called while the kernel handles a front-end message."""
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return None
    try:
        from IPython import get_ipython

        kernel = getattr(get_ipython(), "kernel", None)
        parent = kernel.get_parent("shell") if kernel is not None else {}
    except Exception:  # noqa: BLE001 - no kernel, or an older one: draw at once
        return None
    return loop if parent.get("header", {}).get("msg_type") == "comm_msg" else None


class LiveApp(W.VBox):
    """Controls, a caption and one live figure; see the module docstring for the pattern."""

    #: every app built in this process (weakly held), for the bench's kernel-side timings
    instances: weakref.WeakSet = weakref.WeakSet()

    def __init__(self, compute, view: View, controls: dict, *, rows=None,
                 failure: str = "Not possible", user_code: dict | None = None):
        self.compute, self.view, self.controls = compute, view, dict(controls)
        self.failure, self.user_code = failure, {k: f for k, f in (user_code or {}).items() if f is not None}
        self.live = LiveFigure(view)
        self.png, self.message, self.error, self.result = b"", "", False, None
        self._figure_id = uuid.uuid4().hex
        self._displayed = False
        self._scheduled = False
        self.caption = W.HTML()  # a widget: a new caption is one small comm message, not a new output
        self.timings_ms = {"compute": [], "draw": [], "encode": []}
        LiveApp.instances.add(self)
        rows = rows if rows is not None else [[name] for name in self.controls]
        boxes = [W.HBox([self.controls[n] for n in row]) if len(row) > 1 else self.controls[row[0]]
                 for row in rows]
        super().__init__(children=[*boxes, self.caption])
        for w in self.controls.values():
            w.observe(self._on_change, names="value")
        self.refresh()

    def values(self) -> dict:
        """The controls' current values, by name."""
        return {name: w.value for name, w in self.controls.items()}

    def refresh(self, *, raise_unexpected: bool = True) -> bool:
        """Run ``compute`` on the current values, update the view and show the new figure."""
        t0 = time.perf_counter()
        try:
            result = self.compute(**self.values())
            t1 = time.perf_counter()
            text = self.view.update(result)
        except LifterError as exc:
            self._say(f"{self.failure}: {exc}", error=True)
            return False
        except Exception as exc:
            if raise_unexpected and not self.user_code:
                raise
            who = ", ".join(f"{k}={getattr(f, '__name__', type(f).__name__)}" for k, f in self.user_code.items())
            why = " ".join(str(exc).split())  # one line, whatever the student's message holds
            self._say(f"Error in {f'your function ({who})' if who else 'the view'}: {type(exc).__name__}: {why}", error=True)
            return False
        self.result = result
        pixels = self.live.render()
        t2 = time.perf_counter()
        self.png = png_of(pixels, self.live.strips)
        for key, ms in zip(("compute", "draw", "encode"), (t1 - t0, t2 - t1, time.perf_counter() - t2),
                           strict=True):
            self.timings_ms[key] = self.timings_ms[key][-99:] + [round(1000 * ms, 2)]
        self._say(text or "", figure=True)
        return True

    def _say(self, text: str, error: bool = False, figure: bool = False) -> None:
        """Push the figure to the screen, then set the caption (a message when ``error``)."""
        if self._displayed and figure:
            self._show_figure(update=True)
        self.message, self.error = text, error
        style = "white-space:pre-wrap;font-family:monospace;font-size:12px;min-height:1.4em"
        caption = f'<div style="{style}{";color:#b00000" if error else ""}">{html.escape(text)}</div>'
        if self.caption.value != caption:
            self.caption.value = caption

    def _on_change(self, change) -> None:
        loop = _kernel_event()
        if loop is None:  # a test, or a cell that set a value: draw now
            self.refresh()
            return
        if not self._scheduled:  # else a redraw is waiting: it will use the latest values
            self._scheduled = True
            loop.call_later(0.002, self._flush)

    def _flush(self) -> None:
        self._scheduled = False
        try:
            self.refresh(raise_unexpected=False)
        except Exception as exc:  # noqa: BLE001 - a callback must never die silently
            self._say(f"Error while drawing: {type(exc).__name__}: {exc}", error=True)

    def _show_figure(self, update: bool = False) -> None:
        """Show (or replace) the PNG, with its size in pixels: the page keeps its place while it loads."""
        from IPython.display import display

        w, h = self.live.fig.canvas.get_width_height(physical=True)
        display({"image/png": base64.b64encode(self.png).decode("ascii"),
                 "text/plain": f"<figure: {type(self.view).__name__}>"}, metadata={"image/png": {"width": w, "height": h}},
                raw=True, update=update, display_id=self._figure_id)

    def _ipython_display_(self) -> None:
        """Show the controls and the caption (one widget), then the figure (an output updated in place)."""
        from IPython.display import display

        display(self._repr_mimebundle_(), raw=True)
        self._show_figure()
        self._displayed = True


# the public apps, imported last: their modules import LiveApp, slider and STYLE from here
from .acoustics import analyze_and_show, detector_explorer, summary, upload_app  # noqa: E402
from .beyond import gains_app  # noqa: E402
from .control import division_app, open_loop_app, rhc_app  # noqa: E402
from .lifting import lifting_app, open_control_app  # noqa: E402
from .machine import mechanism_app  # noqa: E402
from .recorder import record_app  # noqa: E402

__all__ = ["analyze_and_show", "detector_explorer", "division_app", "gains_app", "lifting_app", "mechanism_app",
           "open_control_app", "open_loop_app", "record_app", "rhc_app", "summary", "upload_app"]
