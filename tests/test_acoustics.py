"""Chapter 4: loading, impact detection, restitution, drag, synthesized data, the analyze command."""

from __future__ import annotations

import hashlib
import importlib.util
import io
import json
from pathlib import Path

import numpy as np
import pytest
import soundfile as sf
from cli_support import run_cli
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from lifter_lib import LifterError
from lifter_lib import sound as A
from lifter_lib.ball import Ball
from lifter_lib.sound import synth as S
from lifter_lib.sound.restitution import _predict_intervals, _speed_dependence, fit_log_intervals

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
REAL = DATA / "real"  # the real recording ships with the course (data/README.md)


# ----- helpers ---------------------------------------------------------------------------------
def _drop(sr=48_000, h0=0.3, e=0.65, seed=3, **sound):
    t, v = S.drop_impacts(h0, e)
    x = S.render(t, v, sr, duration=float(t[-1]) + 0.2, seed=seed, sound=S.PlateSound(**sound))
    return x, t


def _resolvable(truth, min_interval=0.03):
    """Leading true impacts whose intervals are all >= min_interval (before the final chatter)."""
    T = np.diff(truth)
    short = np.flatnonzero(T < min_interval)
    return truth if short.size == 0 else truth[: short[0] + 1]


def _check_detection(times, truth, tol=1e-4):
    tr = _resolvable(np.asarray(truth))
    m = A.match_impacts(times, tr, 0.003)
    assert m.missed == 0, f"missed {m.missed} of {tr.size}"
    assert np.all(np.abs(m.errors) < tol), np.abs(m.errors).max()
    # nothing extra before the chatter
    assert np.sum(np.asarray(times) < tr[-1] + 0.015) == tr.size
    return m


@pytest.fixture(scope="module")
def drop48():
    return _drop()


# ----- loading: every encoding and rate -------------------------------------------------------
ENCODINGS = [
    ("WAV", "PCM_U8", 3e-4), ("WAV", "PCM_16", 1e-4), ("WAV", "PCM_24", 1e-4), ("WAV", "PCM_32", 1e-4),
    ("WAV", "FLOAT", 1e-4), ("WAV", "DOUBLE", 1e-4), ("WAV", "ULAW", 1e-4), ("WAV", "ALAW", 1e-4),
    ("WAV", "IMA_ADPCM", 1e-4), ("WAV", "MS_ADPCM", 1e-4), ("FLAC", "PCM_S8", 1e-4), ("FLAC", "PCM_16", 1e-4),
    ("FLAC", "PCM_24", 1e-4), ("AIFF", "PCM_16", 1e-4), ("AIFF", "FLOAT", 1e-4), ("OGG", "VORBIS", None),
    ("OGG", "OPUS", None),
]


@pytest.mark.parametrize(("fmt", "subtype", "tol"), ENCODINGS)
def test_every_encoding_loads_and_detects(tmp_path, drop48, fmt, subtype, tol):
    x, truth = drop48
    path = tmp_path / f"drop.{fmt.lower()}"
    sf.write(path, x, 48_000, format=fmt, subtype=subtype)
    rec = A.load_recording(path)
    assert rec.sample_rate == 48_000 and rec.subtype == subtype
    assert rec.samples.dtype == np.float64 and np.abs(rec.samples).max() <= 1.0
    if tol is not None:
        _check_detection(A.detect_impacts(rec).times, truth, tol)
    else:
        _check_lossy(rec, truth)


def _check_lossy(rec, truth):
    """Lossy codecs smear an onset (pre-echo, up to a few ms) and may add a delay: every impact
    is still found once, and e stays within 0.01 of the value from the lossless file."""
    imp = A.detect_impacts(rec)
    tr = _resolvable(np.asarray(truth))
    d = imp.times[imp.times < tr[-1] + 0.015]
    assert d.size == tr.size
    e_lossless = A.restitution(tr).estimate
    assert abs(A.restitution(imp.times).estimate - e_lossless) < 0.01


def test_mp3_where_supported(tmp_path, drop48):
    if "MP3" not in sf.available_formats():
        pytest.skip("this libsndfile has no MP3")
    x, truth = drop48
    path = tmp_path / "drop.mp3"
    sf.write(path, x, 48_000, format="MP3", subtype="MPEG_LAYER_III")
    rec = A.load_recording(path)
    _check_lossy(rec, truth)


@pytest.mark.parametrize("sr", [8_000, 11_025, 16_000, 22_050, 44_100, 48_000, 96_000, 192_000])
def test_every_rate(tmp_path, sr):
    x, truth = _drop(sr=sr, seed=sr)
    path = tmp_path / "d.wav"
    sf.write(path, x, sr, subtype="PCM_16")
    rec = A.load_recording(path)
    assert rec.sample_rate == sr
    # error budget: a few samples at 8 kHz (125 us per sample), 0.1 ms from 16 kHz up
    _check_detection(A.detect_impacts(rec).times, truth, 1e-4 if sr >= 16_000 else 2.5e-4)


def test_channels_auto_index_and_name(tmp_path, drop48):
    x, truth = drop48
    rng = np.random.default_rng(0)
    other = 0.3 * np.sin(2 * np.pi * 3 * np.arange(x.size) / 48_000) + 0.001 * rng.standard_normal(x.size)
    path = tmp_path / "st.wav"
    sf.write(path, np.column_stack([other, x]), 48_000, subtype="PCM_24")
    assert A.load_recording(path).channel == 1  # auto: the channel with the impacts
    assert A.load_recording(path, channel=0).channel == 0
    assert A.load_recording(path, channel="right").channel == 1
    rec = A.load_recording(path, channel="mic", channel_names=("pot", "mic"))
    assert rec.channel == 1 and rec.n_channels == 2
    _check_detection(A.detect_impacts(rec).times, truth)
    with pytest.raises(LifterError, match="channel 2 does not exist"):
        A.load_recording(path, channel=2)
    with pytest.raises(LifterError, match="no channel named"):
        A.load_recording(path, channel="centre")


def test_numpy_arrays_int_and_float(drop48):
    x, truth = drop48
    as_int = np.round(x * 32767).astype(np.int16)
    r1 = A.load_recording(as_int, 48_000)
    assert abs(r1.samples.max() - x.max()) < 1e-4
    _check_detection(A.detect_impacts(r1).times, truth)
    r2 = A.load_recording(np.column_stack([x, x]).astype(np.float32), 48_000.0, channel=1)
    assert r2.channel == 1
    with pytest.raises(LifterError, match="needs its sample_rate"):
        A.load_recording(x)


def test_bytes_and_file_objects(tmp_path, drop48):
    x, _ = drop48
    buf = io.BytesIO()
    sf.write(buf, x, 48_000, format="FLAC", subtype="PCM_16")
    raw = buf.getvalue()
    assert A.load_recording(memoryview(raw), name="up.flac").name == "up.flac"
    assert A.load_recording(io.BytesIO(raw)).sample_rate == 48_000


# ----- bad input: each refused with one line that names it -------------------------------------
def _wav_bytes(x, sr=48_000, subtype="PCM_16"):
    b = io.BytesIO()
    sf.write(b, x, sr, format="WAV", subtype=subtype)
    return b.getvalue()


def test_bad_files(tmp_path, drop48):
    x, _ = drop48
    cases = {}
    cases["missing"] = (tmp_path / "nope.wav", "does not exist")
    (tmp_path / "empty.wav").write_bytes(b"")
    cases["empty"] = (tmp_path / "empty.wav", "is empty")
    (tmp_path / "notes.wav").write_text("these are my lab notes, not audio\n" * 20)
    cases["not audio"] = (tmp_path / "notes.wav", "not a recording the course can read")
    (tmp_path / "trunc.wav").write_bytes(_wav_bytes(x)[: 20_000])
    cases["truncated"] = (tmp_path / "trunc.wav", "truncated")
    y = x.copy()
    y[1000] = np.nan
    (tmp_path / "nan.wav").write_bytes(_wav_bytes(y, subtype="FLOAT"))
    cases["nan"] = (tmp_path / "nan.wav", "NaN or infinite")
    y[1000] = np.inf
    (tmp_path / "inf.wav").write_bytes(_wav_bytes(y, subtype="DOUBLE"))
    cases["inf"] = (tmp_path / "inf.wav", "NaN or infinite")
    (tmp_path / "short.wav").write_bytes(_wav_bytes(x[:500]))
    cases["short"] = (tmp_path / "short.wav", "too short")
    (tmp_path / "silent.wav").write_bytes(_wav_bytes(np.zeros(48_000)))
    cases["silent"] = (tmp_path / "silent.wav", "silent")
    (tmp_path / "folder.wav").mkdir()
    cases["folder"] = (tmp_path / "folder.wav", "not a file")
    cases["no name"] = ("", "no file name given")
    for what, (path, msg) in cases.items():
        with pytest.raises(LifterError, match=msg) as info:
            A.load_recording(path)
        assert "\n" not in str(info.value), what


def test_bad_rates_and_arrays():
    with pytest.raises(LifterError, match="outside 8000-192000"):
        A.load_recording(np.ones(4000) * 0.1, 4000)
    with pytest.raises(LifterError, match="outside 8000-192000"):
        A.load_recording(np.zeros(400_000), 384_000)
    with pytest.raises(LifterError, match="sample_rate must be > 0"):
        A.load_recording(np.zeros(1000), -1)
    with pytest.raises(LifterError, match="NaN"):
        A.load_recording(np.array([0.0, np.nan] * 10_000), 8000)
    with pytest.raises(LifterError, match="shape"):
        A.load_recording(np.zeros((10, 10, 10)), 8000)


def test_no_impacts_is_refused():
    rng = np.random.default_rng(1)
    noise = 0.01 * rng.standard_normal(48_000) + 0.02 * np.sin(2 * np.pi * 50 * np.arange(48_000) / 48_000)
    rec = A.load_recording(noise, 48_000)
    assert len(A.detect_impacts(rec)) == 0
    with pytest.raises(LifterError, match="holds no impacts"):
        A.analyze(rec)


def test_settings_validate():
    with pytest.raises(LifterError, match="hold_off_s"):
        A.DetectorSettings(hold_off_s=0)
    with pytest.raises(LifterError, match="band_low_hz"):
        A.DetectorSettings(band_low_hz=5000, band_high_hz=1000)
    with pytest.raises(LifterError, match="noise_quantile"):
        A.DetectorSettings(noise_quantile=1.5)
    with pytest.raises(LifterError, match="Ball.cd"):
        Ball(cd=-1)


# ----- detection against ground truth ----------------------------------------------------------
def test_shipped_drop_test_against_truth():
    truth = json.loads((DATA / "drop_test.json").read_text())
    rec = A.load_recording(DATA / "drop_test.wav")
    assert rec.sample_rate == truth["sample_rate"]
    imp = A.detect_impacts(rec)
    m = _check_detection(imp.times, truth["impact_times_s"])
    assert np.median(np.abs(m.errors)) < 1e-4
    assert np.all((imp.confidence >= 0) & (imp.confidence <= 1))


def test_shipped_lifting_run_against_truth():
    truth = json.loads((DATA / "lifting_run.json").read_text())
    rec = A.load_recording(DATA / "lifting_run.wav")
    assert rec.channel == 0 and rec.n_channels == 2  # auto-picked the microphone
    imp = A.detect_impacts(rec)
    m = A.match_impacts(imp.times, truth["impact_times_s"], 0.003)
    assert m.missed == 0 and m.extra == 0
    assert np.all(np.abs(m.errors) < 1e-4)
    # steady lifting: the intervals settle at one crank revolution
    T = np.diff(imp.times)[-4:]
    assert np.allclose(T, 2 * np.pi / truth["crank_speed_rad_s"], rtol=0.01)


def test_short_hold_off_counts_the_echo_twice(drop48):
    x, truth = drop48
    rec = A.load_recording(x, 48_000)
    tr = _resolvable(truth)
    short = A.detect_impacts(rec, A.DetectorSettings(hold_off_s=0.005))
    n_short = np.sum(short.times < tr[-1] + 0.015)
    assert n_short > tr.size  # echoes 18 ms after each impact come in as bounces
    echoes = short.times[:, None] - tr[None, :]
    assert np.any(np.isclose(echoes, 0.018, atol=5e-4))


def test_comparison_detectors_are_coarser(drop48):
    """The benchmark's phyphox-style and fixed-hop detectors are an order of magnitude coarser."""
    spec = importlib.util.spec_from_file_location("bench_detection", ROOT / "bench" / "detection.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    x, truth = drop48
    rec = A.load_recording(x, 48_000)
    tr = _resolvable(truth)
    ph = bench.detect_phyphox(rec)
    assert 2 <= len(ph) <= 6
    mp = A.match_impacts(ph, tr, 0.01)
    assert np.all(mp.errors >= 0)  # a peak comes after the onset
    mf = A.match_impacts(bench.detect_fixed_hop(rec), tr, 0.03)
    assert mf.errors.size >= 4
    assert np.max(np.abs(mf.errors)) < 512 / 22050 + 1e-3  # one hop
    ours = A.match_impacts(A.detect_impacts(rec).times, tr, 0.003)
    assert np.median(np.abs(ours.errors)) < 0.2 * np.median(np.abs(mf.errors))


# ----- the real recording (data/real, shipped with the course) ------------------------------------
def test_real_recording():
    rec = A.load_recording(REAL / "pingpong.wav")
    marks = np.loadtxt(REAL / "30_bounces_reference.csv", delimiter=",", skiprows=1, usecols=0) / 1000
    imp = A.detect_impacts(rec)
    span = imp.times[(imp.times > marks[0] - 0.01) & (imp.times < marks[-1] + 0.01)]
    # one detection per marked bounce in the marked span: every bounce found, no echo counted twice
    assert span.size == marks.size == 30
    assert np.all(np.diff(span) > 0.03)
    m = A.match_impacts(imp.times, marks, 0.005)
    assert m.missed == 0
    # The onset precedes the author's hand mark (1 ms resolution, placed by eye on the burst):
    # the marks lie 0.43-4.29 ms after the detected onset (median 1.9 ms), and even the burst's
    # energy peak is up to 2.9 ms before some marks. So the marks cannot check microseconds;
    # 15 of the 30 are within 2 ms of the onset. What is asserted: every mark lies inside the
    # burst that starts at its onset (0-4.5 ms after it).
    assert np.all(m.errors < 0) and np.all(m.errors > -0.0045)
    assert np.sum(np.abs(m.errors) <= 0.002) >= 15
    r = A.restitution(imp.times)
    assert 0.93 <= r.estimate <= 0.96
    assert r.ci95[0] < r.estimate < r.ci95[1]
    assert r.n_used >= 30
    r30 = A.restitution(span)
    assert 0.93 <= r30.estimate <= 0.96
    # the hand marks give the same e as the onsets: their lag cancels in the intervals
    assert abs(fit_log_intervals(np.diff(marks))[0] - fit_log_intervals(np.diff(span))[0]) < 0.001
    # the licence and the credit travel with the files
    assert "Tim Erickson" in (REAL / "LICENSE").read_text() and "MIT" in (REAL / "LICENSE").read_text()
    assert "Tim Erickson" in (DATA / "README.md").read_text()


def test_real_recording_drift_compared():
    """Chapter 4's two explanations of the drift, by numbers: drag predicts a rise of the right
    sign and part of the observed size; the speed-dependent fit is the closest, its slope is
    compatible with zero."""
    c = A.compare_drift(A.detect_impacts(A.load_recording(REAL / "pingpong.wav")).times)
    names = [m.name for m in c.models]
    assert names == ["no drag, constant e", "air drag, constant e", "air drag, e depends on impact speed"]
    assert c.models[0].slope_per_bounce == pytest.approx(0, abs=1e-12)
    assert 0 < c.models[1].slope_per_bounce < c.observed_slope
    assert c.models[2].rms <= c.models[1].rms <= c.models[0].rms
    assert c.observed_ci95[0] < c.observed_slope < c.observed_ci95[1]
    assert c.speed.slope_ci95[0] < c.speed.slope < c.speed.slope_ci95[1]


def test_drift_and_speed_fits_need_three_bounces_for_their_interval():
    """With 4 impacts (2 bounces) the e(v) line and the drift line pass through both points: no
    95 % interval exists, so both refuse; from 5 impacts on the intervals are finite."""
    t, _ = S.drop_impacts(0.3, 0.8)
    with pytest.raises(LifterError, match="at least 5 impacts"):
        _speed_dependence(A.restitution(t[:4]))
    with pytest.raises(LifterError, match="at least 5 impacts"):
        A.compare_drift(t[:4])
    c = A.compare_drift(t[:5])
    assert np.all(np.isfinite(c.observed_ci95)) and np.all(np.isfinite(c.speed.slope_ci95))
    assert c.observed_ci95[0] <= c.observed_slope <= c.observed_ci95[1]


def test_predicted_intervals_with_constant_e_no_drag_are_geometric():
    T = _predict_intervals(0.4, 6, Ball(drag=False), lambda v: 0.7)
    assert np.allclose(T, 0.4 * 0.7 ** np.arange(6), rtol=1e-9)


# ----- restitution and drag ---------------------------------------------------------------------
def test_geometric_intervals_give_e_exactly():
    T = 0.4 * 0.7 ** np.arange(8)
    t = np.concatenate([[0.3], 0.3 + np.cumsum(T)])
    r = A.restitution(t, Ball(drag=False))
    assert r.estimate == pytest.approx(0.7, abs=1e-12)
    assert r.ci95[0] == pytest.approx(0.7, abs=1e-9) and r.ci95[1] == pytest.approx(0.7, abs=1e-9)
    assert np.allclose(r.ratios, 0.7)
    assert np.allclose(r.heights_m, 9.81 * T**2 / 8)
    assert r.drop_height_m == pytest.approx(9.81 * (0.4 / 0.7) ** 2 / 8)
    assert r.drag_corrected == pytest.approx(0.7, abs=1e-9)  # no drag: the same
    assert r.drag_drop_height_m == pytest.approx(r.drop_height_m, rel=1e-9)


def test_noisy_intervals_interval_covers():
    rng = np.random.default_rng(5)
    T = 0.4 * 0.65 ** np.arange(6) * (1 + 0.002 * rng.standard_normal(6))
    lo, hi = fit_log_intervals(T)[1]
    assert lo < 0.65 < hi


def _integrate(ball, v0):
    """Flight time and landing speed by direct numerical integration of dv/dt = -g - k v|v|."""
    def f(t, s):
        return [s[1], -ball.g - ball.k * s[1] * abs(s[1])]

    def land(t, s):
        return s[0]

    land.terminal, land.direction = True, -1
    sol = solve_ivp(f, (0, 10), [0.0, v0], events=land, rtol=1e-11, atol=1e-12, first_step=1e-6)
    return sol.t_events[0][0], -sol.y_events[0][0][1]


@pytest.mark.parametrize("v0", [0.3, 1.5, 4.0, 9.0])
def test_drag_flight_matches_numerical_integration(v0):
    b = Ball(drag=True)
    T, v = b.round_trip(v0)
    Tn, vn = _integrate(b, v0)
    assert T == pytest.approx(Tn, rel=1e-7) and v == pytest.approx(vn, rel=1e-7)
    assert b.launch_speed_for_round_trip(T) == pytest.approx(v0, rel=1e-9)
    assert 8.0 < b.terminal_speed < 9.2


@settings(max_examples=25, deadline=None)
@given(e=st.floats(0.3, 0.95), h0=st.floats(0.05, 1.5), cd=st.floats(0.0, 0.6))
def test_drag_correction_recovers_e(e, h0, cd):
    ball = Ball(cd=cd, drag=True)
    t, _ = S.drop_impacts(h0, e, ball, min_interval=0.02, max_impacts=10)
    if t.size < 4:
        return
    r = A.restitution(t, ball, min_interval=0.0)
    assert r.n_used == t.size
    assert r.drag_corrected == pytest.approx(e, abs=1e-6)
    assert r.drag_drop_height_m == pytest.approx(h0, rel=1e-5)
    assert r.estimate <= e + 1e-9  # ignoring drag can only make e look smaller


def test_restitution_refuses_too_few_or_unordered():
    with pytest.raises(LifterError, match="at least 4 impacts"):
        A.restitution([0.1, 0.5, 0.8])
    with pytest.raises(LifterError, match="increase"):
        A.restitution([0.1, 0.5, 0.4, 0.9, 1.0])


def test_drop_test_e_within_paper_tolerance():
    a = A.analyze(DATA / "drop_test.wav")
    assert abs(a.restitution.estimate - 0.65) <= 0.01
    assert abs(a.restitution.drag_corrected - 0.65) <= 0.001
    assert a.restitution.drag_bias < 0


# ----- the synthesized data regenerate bit for bit ----------------------------------------------
def test_data_regenerates_bit_for_bit(tmp_path):
    spec = importlib.util.spec_from_file_location("make_recordings", DATA / "make_recordings.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    made = mod.make_all(tmp_path)
    assert len(made) >= 4
    for p in made:
        ours = hashlib.sha256(p.read_bytes()).hexdigest()
        shipped = hashlib.sha256((DATA / p.name).read_bytes()).hexdigest()
        assert ours == shipped, p.name
    total = sum(f.stat().st_size for f in DATA.iterdir() if f.is_file())
    assert total < 5_000_000
    assert "synthesized" in (DATA / "README.md").read_text().lower()


# ----- the analyze command ----------------------------------------------------------------------
def _cli(*args, cwd=None):
    return run_cli(*args, cwd=cwd)


def test_cli_json_and_table(tmp_path):
    p = _cli("analyze", str(DATA / "drop_test.wav"), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["sample_rate"] == 48_000
    assert len(d["impacts"]) >= 7 and isinstance(d["impacts"][0]["time"], float)
    r = d["restitution"]
    assert r["ci95"][0] < r["estimate"] < r["ci95"][1] and abs(r["drag_corrected"] - 0.65) < 0.001
    assert len(d["heights_m"]) == r["impacts_used"] - 1
    t = _cli("analyze", str(DATA / "lifting_run.wav"), "--channel", "0")
    # constant intervals: not a bouncing ball, no e, exit code 1
    assert t.returncode == 1 and "impacts" in t.stdout and "not estimated" in t.stdout
    assert "not a bouncing ball" in t.stdout


def test_cli_plot_never_overwrites(tmp_path, capsys):
    from lifter_lib.cli import main

    out = tmp_path / "fig.png"
    p = _cli("analyze", str(DATA / "drop_test.wav"), "--plot", str(out), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 10_000
    before = out.read_bytes()
    assert main(["analyze", str(DATA / "drop_test.wav"), "--plot", str(out)]) == 2
    assert "--force" in capsys.readouterr().err and out.read_bytes() == before
    assert main(["analyze", str(DATA / "drop_test.wav"), "--plot", str(out), "--force"]) == 0
    assert sorted(x.name for x in tmp_path.iterdir()) == ["fig.png"]  # nothing else written
    import matplotlib.pyplot as plt

    plt.close("all")


def test_cli_bad_input_one_line(tmp_path, capsys):
    (tmp_path / "junk.wav").write_bytes(bytes(range(256)) * 40)
    (tmp_path / "empty.ogg").write_bytes(b"")
    rng = np.random.default_rng(2)
    sf.write(tmp_path / "hiss.flac", 0.01 * rng.standard_normal(48_000), 48_000, subtype="PCM_16")
    sf.write(tmp_path / "silent.wav", np.zeros(48_000), 48_000, subtype="PCM_16")
    bad = [
        (["analyze", str(tmp_path / "hiss.flac")], "holds no impacts"),
        (["analyze", str(tmp_path / "silent.wav"), "--json"], "silent"),
        (["analyze", str(tmp_path / "missing.wav")], "does not exist"),
        (["analyze", str(tmp_path / "junk.wav")], "not a recording the course can read"),
        (["analyze", str(tmp_path / "empty.ogg")], "empty"),
        (["analyze", str(DATA / "drop_test.wav"), "--channel", "3"], "does not exist"),
        (["analyze", str(DATA / "drop_test.wav"), "--channel", "x"], "channel number"),
        (["analyze", str(DATA / "drop_test.wav"), "--plot", ""], "needs a file name"),
        (["analyze", str(DATA / "drop_test.wav"), "--plot", str(tmp_path / "out.txt")], "unknown figure format"),
        (["analyze", str(DATA / "drop_test.wav"), "--plot", str(tmp_path / "no" / "f.png")], "does not exist"),
        (["analyze"], "required"),
    ]
    from lifter_lib.cli import main

    for args, msg in bad:
        assert main(args) == 2, args
        out, err = capsys.readouterr()
        assert msg in err, (args, err)
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert out == ""
    # and in a fresh interpreter, for a file of random bytes with a WAV name
    (tmp_path / "noise.wav").write_bytes(np.random.default_rng(0).bytes(5000))
    p = _cli("analyze", str(tmp_path / "noise.wav"))
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "Traceback" not in p.stderr


# ----- report, checks, widgets, notebook -------------------------------------------------------
def test_report_claim_e_drop_test():
    from lifter_lib.report import collect_claims

    c = {x.id: x for x in collect_claims()}["e_drop_test"]
    assert c.paper == 0.65 and c.holds and abs(c.reproduced - 0.65) <= 0.01
    assert "SYNTHESIZED" in c.note and c.chapter == "04"


def test_exercise_checks_accept_right_and_reject_wrong():
    from lifter_lib.course import checks
    from lifter_lib.course.checks._ch04 import ex4_e_interval

    t = A.detect_impacts(A.load_recording(DATA / "drop_test.wav")).times
    truth = json.loads((DATA / "drop_test.json").read_text())
    g = 2 * truth["drop_height_m"] / (t[0] - truth["release_time_s"]) ** 2
    assert checks.check("4.5", g) and not checks.check("4.5", 9.81)
    assert not checks.check("4.5", "nine")
    real = A.detect_impacts(A.load_recording(REAL / "pingpong.wav")).times
    r = A.restitution(real)
    total = r.intervals[0] / (1 - r.estimate)
    assert checks.check("4.3", total) and not checks.check("4.3", total * 1.05)
    assert checks.check("4.2", lambda times: fit_log_intervals(np.diff(times)))
    for slip in ex4_e_interval.wrong_answers(None):
        res = checks.check("4.2", *slip)
        assert not res and "case 1 of" in res.message
    assert not checks.check("4.2", 42)
    assert "raised" in checks.check("4.2", lambda times: 1 / 0).message


def test_widgets_upload_path_and_bad_file(capsys):
    import matplotlib

    matplotlib.use("Agg")
    from lifter_lib.widgets import acoustics as W

    raw = (DATA / "drop_test.wav").read_bytes()
    rec = A.load_recording(DATA / "drop_test.wav")
    a = W.analyze_and_show(raw, name="mine.wav")
    assert a is not None and abs(a.restitution.estimate - 0.65) < 0.01
    assert W.analyze_and_show(str(DATA / "README.md")) is None
    assert W.analyze_and_show(b"") is None
    assert W.analyze_and_show(object()) is None  # anything at all: one line, no traceback
    out = capsys.readouterr().out
    assert "e = 0.64" in out and "not a recording the course can read" in out and "empty" in out
    assert "Traceback" not in out
    app = W.upload_app(str(DATA / "drop_test.wav"))
    assert len(app.children) == 3
    ex = W.detector_explorer(rec, truth=json.loads((DATA / "drop_test.json").read_text())["impact_times_s"])
    labels = [c.description for c in ex.children[:3]]
    assert labels == ["threshold [dB]", "hold-off [ms]", "jump [dB]"]
    assert all(not c.continuous_update for c in ex.children[:3])
    import matplotlib.pyplot as plt

    plt.close("all")


def test_notebook_is_clean_and_navigates():
    import nbformat

    from lifter_lib.course import CHAPTERS
    from lifter_lib.course.chapters import navigation

    name = "04-listening-to-the-ball.ipynb"
    assert name in [c[0] for c in CHAPTERS]
    nb = nbformat.read(ROOT / "notebooks" / name, as_version=4)
    assert nb.cells[-1].cell_type == "markdown" and nb.cells[-1].source == navigation(name)
    for c in nb.cells:
        if c.cell_type == "code":
            assert c.outputs == [] and c.execution_count is None
            if "solution" in c.metadata.get("tags", []):
                src = c.source
                assert "### BEGIN SOLUTION" in src and "checks." in src.split("### END SOLUTION")[1]
    text = " ".join(c.source for c in nb.cells)
    assert "synthesized" in text.lower()


@settings(max_examples=12, deadline=None)
@given(e=st.floats(0.45, 0.85), h0=st.floats(0.1, 0.6), seed=st.integers(0, 10_000),
       sr=st.sampled_from([16_000, 44_100, 48_000, 96_000]))
def test_detector_recovers_e_on_random_drops(e, h0, seed, sr):
    t, v = S.drop_impacts(h0, e)
    x = S.render(t, v, sr, duration=float(t[-1]) + 0.1, seed=seed)
    imp = A.detect_impacts(A.load_recording(x, sr))
    tr = _resolvable(t)
    m = A.match_impacts(imp.times, tr, 0.003)
    assert m.missed == 0 and np.median(np.abs(m.errors)) < 1e-4
    if tr.size >= 4:
        r = A.restitution(imp.times)
        assert r.drag_corrected == pytest.approx(e, abs=0.005)
