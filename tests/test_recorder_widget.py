"""The record button's kernel side (the browser side: tests/test_browser.py, -k microphone): samples
sent by the browser are analysed like a file; a refused microphone gives one clear line."""

from __future__ import annotations

import numpy as np
import pytest
import soundfile as sf

from lifter_lib import LifterError
from lifter_lib import widgets as W
from lifter_lib.course.chapters import DATA_DIR
from lifter_lib.widgets import recorder as R


def test_samples_from_the_browser_are_analysed():
    x, sr = sf.read(DATA_DIR / "drop_test.wav")
    w = R.Recorder()
    w._on_message(w, {"type": "audio", "sample_rate": float(sr), "n": x.size}, [x.astype("<f4").tobytes()])
    assert w.analysis is not None and w.analysis.ok
    assert "e = 0.64" in w.result and "impacts at" in w.result and w.error == ""
    assert np.allclose(w.impact_times, w.analysis.impacts.times)
    assert abs(w.analysis.restitution.drag_corrected - 0.65) < 0.001


@pytest.mark.parametrize(("name", "words"), [("NotAllowedError", "denied the microphone"),
                                             ("NotFoundError", "No microphone"),
                                             ("NoMediaDevices", "https"),
                                             ("WeirdError", "could not be opened")])
def test_a_refused_microphone_says_so(name, words):
    w = R.Recorder()
    w._on_message(w, {"type": "error", "name": name, "message": "details"}, [])
    assert words in w.error and "\n" not in w.error and w.analysis is None
    assert "upload" in w.error.lower()


def test_bad_recordings_give_one_line():
    w = R.Recorder()
    assert w.receive(np.zeros(100), 48000) is None  # 2 ms
    assert w.result.startswith("Cannot analyse this recording:") and "\n" not in w.result
    assert w.receive(np.full(48000, np.nan), 48000) is None
    assert "NaN" in w.result
    assert w.receive(np.zeros(48000), "fast") is None
    w._on_message(w, {"type": "audio", "sample_rate": 48000}, [])
    assert "no samples" in w.error
    noise = 0.01 * np.random.default_rng(0).standard_normal(48000)
    assert w.receive(noise, 48000) is None and "no impacts" in w.result


def test_duration_is_checked_and_the_app_has_an_output():
    for bad in (0.1, 61, float("nan"), "4", True):
        with pytest.raises(LifterError, match="duration_s"):
            R.Recorder(bad)
    app = W.record_app(3.0)
    assert isinstance(app.children[0], R.Recorder) and app.children[0].duration_s == 3.0
    x, sr = sf.read(DATA_DIR / "drop_test.wav")
    import matplotlib

    matplotlib.use("Agg")
    assert app.children[0].receive(x, sr).ok
