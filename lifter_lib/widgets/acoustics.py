"""Widgets for Chapter 4: detector sliders, and analysing a student's own recording or phyphox file.

The detector view is a :class:`~lifter_lib.widgets.LiveApp`. Every other callback turns any failure
into one line in the output area ("Cannot analyse this recording: ..."), never a traceback: a
:class:`~lifter_lib.errors.LifterError` says what is wrong with the file; anything else is reported
by its type and first line.
"""

from __future__ import annotations

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np

from .. import sound as A
from ..errors import LifterError, require
from ..plots.live import new_figure
from ..sound.analysis import Analysis, _text
from ..sound.detection import Impacts, envelope, envelope_from_energy
from ..sound.loading import Recording
from . import LiveApp, returned, show, slider

#: what the upload button accepts: recordings (soundfile or FFmpeg) and phyphox exports
UPLOAD_ACCEPT = ".wav,.flac,.aif,.aiff,.ogg,.oga,.opus,.mp3,.m4a,.mp4,.aac,.webm,.weba,.xlsx,.csv,.zip"


def summary(a: Analysis) -> str:
    """A few lines of text for an :class:`~lifter_lib.sound.analysis.Analysis`.

    Parameters
    ----------
    a : Analysis

    Returns
    -------
    str
        The source, its impact times, e with its 95 % interval, the apex and drop heights, one per line.
    """
    require(isinstance(a, Analysis), f"a must be an Analysis (from analyze), got {type(a).__name__}")
    return _text(a)


def one_line_error(exc: BaseException) -> str:
    """A failure as one line: a LifterError's message, or the type and first line of anything else."""
    if isinstance(exc, LifterError):
        return str(exc).split("\n")[0]
    return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no message'}"


def analyze_and_show(source, name=None, channel=None, sample_rate=None, plot: bool = True):
    """Run the pipeline on a path, bytes, array or Recording; print the summary and draw the figure.

    Parameters
    ----------
    source : path, bytes, array or Recording
    name : str, optional
        The file's name (for bytes: also tells a phyphox export by its suffix).
    channel : int, str or None
    sample_rate : float, optional
        For an array.
    plot : bool
        Draw :func:`~lifter_lib.plots.acoustics.plot_analysis`.

    Returns
    -------
    Analysis or None
        None after printing the one-line message of a file that cannot be analysed.
    """
    try:
        a = A.analyze(source, sample_rate=sample_rate, channel=channel, name=name)
    except Exception as exc:  # noqa: BLE001 - the student sees one line, whatever went wrong
        print(f"Cannot analyse this recording: {one_line_error(exc)}")
        return None
    print(summary(a))
    if plot:
        draw_analysis(a)
    return a


def draw_analysis(a: Analysis) -> None:
    """Show the figure of ``a`` (:func:`~lifter_lib.plots.acoustics.plot_analysis`), or one line why not."""
    from ..plots.acoustics import plot_analysis

    try:
        show(plot_analysis(a))
    except Exception as exc:  # noqa: BLE001
        plt.close("all")
        print(f"(the figure could not be drawn: {one_line_error(exc)})")


def clean_path(text: str) -> str:
    """What a student types or pastes as a path: surrounding spaces and quotes stripped, a
    ``file://`` URL turned into its path, ``~`` expanded."""
    import os
    from urllib.parse import unquote, urlparse

    p = text.strip()
    while len(p) >= 2 and p[0] == p[-1] and p[0] in "\"'":
        p = p[1:-1].strip()
    if p.lower().startswith("file:"):
        u = urlparse(p)
        p = unquote(u.path)
        if u.netloc and u.netloc != "localhost":
            p = f"//{u.netloc}{p}"
    return os.path.expanduser(p)


def upload_app(default_path: str = ""):
    """A file-upload widget and a path field; both go through :func:`analyze_and_show`.

    Parameters
    ----------
    default_path : str
        Shown in the path field.

    Returns
    -------
    ipywidgets.VBox
    """
    up = W.FileUpload(accept=UPLOAD_ACCEPT, multiple=False, description="Upload")
    path = W.Text(value=str(default_path), description="or path:", layout=W.Layout(width="60%"))
    chan = W.Text(value="auto", description="channel:", layout=W.Layout(width="20%"))
    go = W.Button(description="Analyse path")
    out = W.Output()

    def _channel():
        c = chan.value.strip()
        if c in ("", "auto"):
            return None
        try:
            return int(c)
        except ValueError:
            return c

    def on_upload(change):
        with out:
            out.clear_output(wait=True)
            value = change["new"]
            if not value:
                return
            item = value[0]
            analyze_and_show(bytes(item["content"]), name=item.get("name", "upload"), channel=_channel())

    def on_go(_):
        with out:
            out.clear_output(wait=True)
            if not clean_path(path.value):
                print("Type the path of a recording first.")
                return
            analyze_and_show(clean_path(path.value), channel=_channel())

    up.observe(on_upload, names="value")
    go.on_click(on_go)
    return W.VBox([W.HBox([up, chan]), W.HBox([path, go]), out])


def _detector_lines(imp: Impacts, truth=None) -> list[str]:
    """Summary of one detection: how many impacts, missed and extra ones (with ``truth``, an array), and e."""
    line = f"{len(imp)} impacts detected"
    if truth is not None:
        # true impacts before the final chatter (all intervals >= 25 ms) must be found
        short = np.flatnonzero(np.diff(truth) < 0.025)
        lead = truth if short.size == 0 else truth[: short[0] + 1]
        found = imp.times[imp.times < lead[-1] + 0.012]
        m = A.match_impacts(found, lead, 0.003)
        line += (f"; of the {lead.size} true impacts before the final chatter {m.missed} missed, "
                 f"{m.extra} extra detections (echoes or noise) among them")
    lines = [line]
    for label, trim in [("the longest decaying run", True), ("all detected intervals", False)]:
        try:
            r = A.restitution(imp.times, trim=trim)
            lines.append(f"e from {label} ({r.n_used} impacts) = {r.estimate:.4f} "
                         f"(95 % {r.ci95[0]:.4f} .. {r.ci95[1]:.4f})")
        except LifterError as exc:
            lines.append(f"e from {label}: {exc}")
    return lines


def detector_explorer(rec: Recording, truth=None, *, detect=None) -> LiveApp:
    """Sliders for the threshold, the hold-off and the jump: see missed and doubled bounces, and e.

    Parameters
    ----------
    rec : Recording
    truth : array_like, optional
        True impact times [s], drawn in green and used to count missed and extra detections.
    detect : callable, optional
        Signature of :func:`lifter_lib.sound.detect_impacts`
        (``(recording, settings) -> Impacts``); default the library's.

    Returns
    -------
    LiveApp
    """
    from ..plots.acoustics import DetectorView

    truth = None if truth is None else np.asarray(truth, dtype=float)
    user, detect = {"detect": detect}, detect or A.detect_impacts
    energy = envelope(rec).energy  # the band energy per frame: the sliders do not change it
    lines: dict = {}  # the last onsets' summary (a move that finds the same onsets has the same one)

    def compute(threshold_db, hold_off_ms, jump_db):
        s = A.DetectorSettings(threshold_db=threshold_db, hold_off_s=hold_off_ms / 1000, jump_db=jump_db)
        imp = returned(detect(rec, s), Impacts, "detect", detect)
        key = np.asarray(imp.times, dtype=float).tobytes()
        if key not in lines:
            lines.clear()
            lines[key] = _detector_lines(imp, truth)
        return {"impacts": imp, "envelope": envelope_from_energy(energy, rec.sample_rate, rec.subtype, s),
                "hold_off_s": s.hold_off_s, "lines": lines[key]}

    controls = {
        "threshold_db": slider(12.0, 0.0, 60.0, 1.0, "threshold [dB]"),
        "hold_off_ms": slider(25.0, 0.5, 200.0, 0.5, "hold-off [ms]"),
        "jump_db": slider(9.0, 0.0, 42.0, 3.0, "jump [dB]"),  # on clean recordings it matters above ~25 dB
    }
    return LiveApp(compute, DetectorView(new_figure((9, 5)), rec, truth), controls,
                   failure="Cannot detect", user_code=user)

