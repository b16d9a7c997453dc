"""A record button for Chapter 4: the browser's microphone straight into the analysis.

An anywidget records ``duration_s`` seconds (echo cancellation, noise suppression and gain off) and
sends the samples to the kernel, which runs :func:`lifter_lib.sound.analyze` on them.
"""

from __future__ import annotations

import anywidget
import ipywidgets as W
import numpy as np
import traitlets

from .. import sound as A
from ..errors import LifterError
from .acoustics import draw_analysis, one_line_error, summary

MAX_SECONDS = 60.0

_ESM = r"""
function render({ model, el }) {
  const box = document.createElement("div");
  box.className = "lifter-recorder";
  const btn = document.createElement("button");
  btn.className = "lifter-record-button";
  btn.textContent = "\u25CF Record";
  const status = document.createElement("span");
  status.className = "lifter-recorder-status";
  const result = document.createElement("pre");
  result.className = "lifter-recorder-result";
  box.append(btn, status, result);
  el.append(box);

  let active = null;
  const show = () => {
    status.textContent = model.get("error") || model.get("status");
    status.classList.toggle("lifter-recorder-error", !!model.get("error"));
    result.textContent = model.get("result");
    result.dataset.times = JSON.stringify(model.get("impact_times"));
    btn.textContent = active ? "\u25A0 Stop" : "\u25CF Record";
  };
  model.on("change:status", show);
  model.on("change:result", show);
  model.on("change:error", show);
  model.on("change:impact_times", show);
  show();

  function finish() {
    const a = active;
    if (!a) return;
    active = null;
    a.proc.disconnect();
    a.src.disconnect();
    a.stream.getTracks().forEach((t) => t.stop());
    const all = new Float32Array(a.n);
    let off = 0;
    for (const c of a.chunks) { all.set(c, off); off += c.length; }
    const rate = a.ctx.sampleRate;
    a.ctx.close();
    status.textContent = "Analysing " + (a.n / rate).toFixed(1) + " s ...";
    btn.textContent = "\u25CF Record";
    model.send({ type: "audio", sample_rate: rate, n: a.n }, undefined, [all.buffer]);
  }

  btn.addEventListener("click", async () => {
    if (active) { finish(); return; }
    if (!navigator.mediaDevices || !navigator.mediaDevices.getUserMedia) {
      model.send({ type: "error", name: "NoMediaDevices", message: "navigator.mediaDevices is missing" });
      return;
    }
    let stream;
    try {
      stream = await navigator.mediaDevices.getUserMedia({ audio: {
        echoCancellation: false, noiseSuppression: false, autoGainControl: false, channelCount: 1 } });
    } catch (err) {
      model.send({ type: "error", name: err.name || "Error", message: String(err.message || err) });
      return;
    }
    const ctx = new AudioContext();
    const src = ctx.createMediaStreamSource(stream);
    const proc = ctx.createScriptProcessor(4096, 1, 1);
    const want = Math.round(ctx.sampleRate * model.get("duration_s"));
    active = { ctx, src, proc, stream, chunks: [], n: 0 };
    const a = active;
    proc.onaudioprocess = (ev) => {
      if (active !== a) return;
      const d = ev.inputBuffer.getChannelData(0);
      a.chunks.push(new Float32Array(d));
      a.n += d.length;
      status.textContent = "Recording ... " + (a.n / ctx.sampleRate).toFixed(1) + " s";
      if (a.n >= want) finish();
    };
    src.connect(proc);
    proc.connect(ctx.destination);  // a ScriptProcessor runs only when connected; it outputs silence
    model.set("error", "");
    model.save_changes();
    show();
  });
}
export default { render };
"""

_CSS = """
.lifter-recorder { display: flex; flex-wrap: wrap; gap: 0.6em; align-items: center; font-family: sans-serif; }
.lifter-record-button { font-size: 1.05em; padding: 0.3em 0.9em; border-radius: 4px; cursor: pointer; }
.lifter-recorder-status { color: #333; }
.lifter-recorder-error { color: #b00020; font-weight: bold; }
.lifter-recorder-result { flex-basis: 100%; margin: 0.3em 0 0 0; white-space: pre-wrap; font-size: 0.9em; }
"""

_DENIED = {
    "NotAllowedError": "The browser denied the microphone. Allow it for this page (the microphone icon in the "
                       "address bar) and press Record again - or upload a recording instead.",
    "SecurityError": "The browser denied the microphone for this page. Allow it, or upload a recording instead.",
    "NotFoundError": "No microphone was found. Plug one in, or upload a recording instead.",
    "NotReadableError": "The microphone is busy (another program is using it). Close that program, or upload "
                        "a recording instead.",
    "OverconstrainedError": "This microphone cannot record without processing. Upload a recording instead.",
    "NoMediaDevices": "This page offers no microphone: the browser allows one only on https:// or localhost "
                      "pages. Upload a recording instead.",
}


def microphone_message(name: str, detail: str = "") -> str:
    """The one line shown when the browser refuses the microphone (by the DOMException name)."""
    name = str(name)
    if name in _DENIED:
        return _DENIED[name]
    return f"The microphone could not be opened ({name}: {str(detail)[:120]}). Upload a recording instead."


class Recorder(anywidget.AnyWidget):
    """Record from the browser's microphone and analyse the samples in the kernel."""

    _esm = _ESM
    _css = _CSS
    duration_s = traitlets.Float(4.0).tag(sync=True)
    status = traitlets.Unicode("Press Record, drop the ball near the microphone, and wait.").tag(sync=True)
    result = traitlets.Unicode("").tag(sync=True)
    error = traitlets.Unicode("").tag(sync=True)
    impact_times = traitlets.List(traitlets.Float(), default_value=[]).tag(sync=True)

    def __init__(self, duration_s: float = 4.0, output: W.Output | None = None, **kwargs):
        d = float(duration_s) if isinstance(duration_s, (int, float)) and not isinstance(duration_s, bool) else -1.0
        if not (0.5 <= d <= MAX_SECONDS):
            raise LifterError(f"duration_s must be between 0.5 and {MAX_SECONDS:g} s, got {duration_s!r}")
        if not (output is None or isinstance(output, W.Output)):
            raise LifterError(f"output must be an ipywidgets Output or None, got {output!r:.60}")
        super().__init__(duration_s=d, **kwargs)
        self.analysis = None
        self.output = output
        self.on_msg(self._on_message)

    def _on_message(self, _widget, content, buffers):
        kind = content.get("type") if isinstance(content, dict) else None
        if kind == "error":
            self.error = microphone_message(content.get("name", "Error"), content.get("message", ""))
            self.status = "No recording."
            return
        if kind == "audio":
            if not buffers:
                self.error = "The browser sent no samples."
                return
            samples = np.frombuffer(bytes(buffers[0]), dtype="<f4").astype(np.float64)
            self.receive(samples, content.get("sample_rate"))

    def receive(self, samples, sample_rate):
        """Analyse samples recorded at ``sample_rate`` [Hz]; update the widget; return the Analysis."""
        self.error = ""
        try:
            rate = float(sample_rate)
            a = A.analyze(np.asarray(samples, dtype=float), sample_rate=round(rate), name="microphone recording")
        except Exception as exc:  # noqa: BLE001 - the student sees one line
            self.analysis = None
            self.impact_times = []
            self.result = f"Cannot analyse this recording: {one_line_error(exc)}"
            self.status = "Done - press Record to try again."
            return None
        self.analysis = a
        self.impact_times = [float(t) for t in a.impacts.times]
        self.result = summary(a)
        self.status = "Done - press Record to record again."
        if self.output is not None:
            with self.output:
                self.output.clear_output(wait=True)
                draw_analysis(a)
        return a


def record_app(duration_s: float = 4.0):
    """The record button with an output area for the figure.

    Parameters
    ----------
    duration_s : float
        Seconds per recording (0.5 to 60).

    Returns
    -------
    ipywidgets.VBox
        ``children[0]`` is the :class:`Recorder`.
    """
    out = W.Output()
    return W.VBox([Recorder(duration_s, output=out), out])

