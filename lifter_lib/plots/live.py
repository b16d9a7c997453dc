"""Figures that stay alive: one matplotlib figure per interactive view, changed in place.

The static part is drawn once and kept as a background; a move redraws only the dynamic artists.
"""

from __future__ import annotations

import math
import struct
import zlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def new_figure(figsize=(8.0, 3.6), dpi: float = 100) -> Figure:
    """A matplotlib Figure of ``figsize`` [inch] with an Agg canvas, outside pyplot (never shown or
    closed by the inline backend)."""
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def png_of(rgba: np.ndarray, strips: dict | None = None) -> bytes:
    """Encode RGBA pixels (``canvas.buffer_rgba()``) as PNG (RGB when every pixel is opaque).

    Every row keeps PNG filter type 0 (none) and zlib runs at level 1. Pillow tries all five row
    filters on every row; for flat-coloured plots that costs about twice the time and gains
    nothing in size, and the encoding is most of a slider move's time in the kernel.

    The rows are compressed in strips of 16, each a deflate stream of its own ended by a sync
    flush, joined into one zlib stream. ``strips`` (a dict kept from one frame to the next of the
    same figure) holds each strip's rows and bytes: a strip whose pixels did not change
    is not compressed again.
    """
    h, w = rgba.shape[:2]
    c = 3 if rgba[..., 3].min() == 255 else 4  # bytes per pixel
    rows = np.empty((h, 1 + c * w), np.uint8)
    rows[:, 0] = 0  # each row starts with its filter type: none
    for k in range(c):
        rows[:, 1 + k::c] = rgba[..., k]
    strips = {} if strips is None else strips
    for i in range(0, h, 16):
        raw = rows[i:i + 16].tobytes()
        if strips.get(i, (None,))[0] != raw:
            z = zlib.compressobj(1, zlib.DEFLATED, -15)  # raw deflate: no header of its own
            strips[i] = (raw, z.compress(raw) + z.flush(zlib.Z_SYNC_FLUSH))
    # zlib header (deflate, fastest), the strips, an empty last block, the Adler-32 of all rows
    idat = b"\x78\x01" + b"".join(strips[i][1] for i in range(0, h, 16)) + b"\x03\x00" + struct.pack(">I", zlib.adler32(rows))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", w, h, 8, 2 if c == 3 else 6, 0, 0, 0)  # 8-bit RGB(A), no interlace
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


def _nice_limits(lo: float, hi: float, margin: float) -> tuple[float, float]:
    """(lo, hi) widened by ``margin`` of the span and rounded out to 1, 2, 2.5 or 5 times a power of 10."""
    span = hi - lo
    if span <= 0:
        span = abs(lo) * 0.1 or 1.0
        lo, hi = lo - span / 2, hi + span / 2
    lo, hi = lo - margin * span, hi + margin * span
    raw = (hi - lo) / 8
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    return math.floor(lo / step) * step, math.ceil(hi / step) * step


class View:
    """Base of the drawings that follow sliders, on the figure ``fig``."""

    def __init__(self, fig: Figure):
        self.fig = fig
        self.dynamic: list = []
        self.overlays: list = []
        self.live = False  # set by LiveFigure
        self._fitted: set[tuple[int, str]] = set()

    def caption(self, text: str, fontsize: float = 10) -> str:
        """Use ``text`` as the figure's title when shown once (a live view prints it instead); return it."""
        if not self.live:
            self.fig.suptitle(text, fontsize=fontsize)
        return text

    def track(self, *artists):
        """Mark ``artists`` as dynamic (redrawn on every update); return the first."""
        self.dynamic.extend(artists)
        return artists[0] if artists else None

    @staticmethod
    def set_data(line, x, y) -> None:
        """``line.set_data(x, y)`` unless it shows these values already (it then stays unchanged,
        and a :class:`LiveFigure` need not draw it again)."""
        if not (np.array_equal(line.get_xdata(), x) and np.array_equal(line.get_ydata(), y)):
            line.set_data(x, y)

    def on_top(self, *artists):
        """Mark static ``artists`` (legends) to be drawn over the dynamic ones; return the first."""
        self.overlays.extend(artists)
        return artists[0] if artists else None

    def fit(self, ax, which: str = "y", *data, margin: float = 0.05, shrink: float = 0.5,
            floor: float | None = None) -> bool:
        """Sticky autoscale of the ``which`` axis ("x" or "y") of ``ax`` to the finite values in ``data``."""
        v = np.concatenate([np.asarray(d, dtype=float).ravel() for d in data]) if data else np.empty(0)
        v = v[np.isfinite(v)]
        if v.size == 0:
            return False
        lo, hi = float(v.min()), float(v.max())
        if floor is not None:
            lo = min(lo, floor)
        get, set_ = (ax.get_xlim, ax.set_xlim) if which == "x" else (ax.get_ylim, ax.set_ylim)
        cur_lo, cur_hi = sorted(get())
        key = (id(ax), which)
        span = hi - lo
        if key in self._fitted and cur_lo <= lo and hi <= cur_hi and (
                span >= shrink * (cur_hi - cur_lo) or span == 0.0):
            return False
        self._fitted.add(key)
        new = _nice_limits(lo, hi, margin)
        if tuple(new) == (cur_lo, cur_hi):
            return False
        set_(*new)
        return True

    def update(self, result):
        """Change the dynamic artists to show ``result`` (the base view draws nothing).

        Parameters
        ----------
        result : object
            What the view draws (each subclass says what).

        Returns
        -------
        str or None
            The caption, or None.
        """
        return None


class LiveFigure:
    """Render a :class:`View` again and again, redrawing only what changed."""

    def __init__(self, view: View):
        self.view = view
        self.fig = view.fig
        if not isinstance(self.fig.canvas, FigureCanvasAgg):
            FigureCanvasAgg(self.fig)
        view.live = True
        for a in view.dynamic:
            a.set_animated(True)
        self._background = None
        self._overlay_regions: list = []
        self._key = None
        self._layer = None  # (n, pixels after the first n dynamic artists)
        self.full_draws = 0
        self.blits = 0
        self.strips: dict = {}  # the last PNG's compressed strips (:func:`png_of`)

    def _layout_key(self):
        return tuple((ax.get_xlim(), ax.get_ylim(), ax.get_position().bounds, ax.get_visible())
                     for ax in self.fig.axes)

    def render(self) -> np.ndarray:
        """Draw the figure (whole, or only its dynamic artists) and return its RGBA pixels.

        A redraw starts from the background, or from a copy taken after the first dynamic artists
        if none of them has changed since (matplotlib marks a changed artist stale): a view that
        tracks its slowly changing artists first and leaves them alone redraws only the others.
        """
        canvas, dynamic = self.fig.canvas, self.view.dynamic
        steady = next((i for i, a in enumerate(dynamic) if a.stale), len(dynamic))
        if self._background is None or self._layout_key() != self._key:
            canvas.draw()  # animated (dynamic) artists are left out
            self._background = canvas.copy_from_bbox(self.fig.bbox)
            renderer = canvas.get_renderer()
            self._overlay_regions = [canvas.copy_from_bbox(a.get_window_extent(renderer))
                                     for a in self.view.overlays if a.get_visible()]
            self._key = self._layout_key()  # after the draw: fixed-aspect axes settle their box in it
            self.full_draws += 1
            self._layer, start = None, 0
        else:
            if self._layer is not None and self._layer[0] > steady:
                self._layer = None  # one of the artists in the copy has changed
            start, region = self._layer or (0, self._background)
            canvas.restore_region(region)
            self.blits += 1
        self._draw(dynamic[start:steady])
        if steady > start:
            self._layer = (steady, canvas.copy_from_bbox(self.fig.bbox))
        self._draw(dynamic[steady:])
        for region in self._overlay_regions:
            canvas.restore_region(region)
        return np.asarray(canvas.buffer_rgba())

    def _draw(self, artists) -> None:
        for a in artists:
            if a.get_visible():
                (a.axes or self.fig).draw_artist(a)
            a.stale = False  # drawn as it is now (patches do not say so themselves)

    def png(self) -> bytes:
        """:meth:`render`, encoded as PNG."""
        return png_of(self.render(), self.strips)

