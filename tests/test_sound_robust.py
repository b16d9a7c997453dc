"""Real recordings cannot fool the detector or the estimator, one test each:
start-of-file transients, low-confidence impacts, sequences that are not a bouncing ball,
recordings of 50 ms to 0.5 s, the stereo hint, a 30-minute file in blocks, low-SNR impacts."""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
import pytest
import soundfile as sf
from scipy import signal as sps
from sound_support import drop, encode_pyav, resolvable

from lifter_lib import LifterError
from lifter_lib import sound as A
from lifter_lib.cli import main
from lifter_lib.sound import synth as S
from lifter_lib.sound.analysis import _analyze_times

SR = 48_000


def _drop_height_ok(a, h0=0.3):
    assert a.ok, a.message
    assert a.restitution.drag_drop_height_m == pytest.approx(h0, rel=0.05)


# ----- 1. a transient at the very start is not an impact (unless it really is one) ---------------
def _starts():
    x, t = drop(SR, lead=0.05)  # the DC offset (0.02) and hum make every abrupt start a transient
    fade = x.copy()
    fade[:48] *= np.linspace(0, 1, 48)               # a 1 ms fade-in
    pop = x.copy()
    pop[100:110] += 0.8                              # a pop 2 ms in
    padded = np.concatenate([np.zeros(1105), x])     # an encoder's silent padding, then the step
    x8 = sps.resample_poly(x, 1, 6)                  # resampled to 8 kHz
    buf = io.BytesIO()
    sf.write(buf, x8, 8000, format="WAV", subtype="PCM_16")
    return t, {"fade-in": (fade, SR, 0.0), "pop": (pop, SR, 0.0), "padding": (padded, SR, 1105 / SR),
               "8 kHz": (buf.getvalue(), None, 0.0), "mp3": (encode_pyav(x, SR, "mp3"), None, 0.0),
               "m4a": (encode_pyav(x, SR, "m4a"), None, 1024 / SR)}


@pytest.mark.parametrize("case", ["fade-in", "pop", "padding", "8 kHz", "mp3", "m4a"])
def test_start_transient_is_not_an_impact(case):
    t, cases = _starts()
    data, sr, shift = cases[case]
    a = A.analyze(data, sample_rate=sr, name=f"start.{ {'mp3': 'mp3', 'm4a': 'm4a'}.get(case, 'wav') }")
    assert a.impacts.times[0] == pytest.approx(t[0] + shift, abs=1e-3), a.impacts.times[:3]
    _drop_height_ok(a)


@pytest.mark.parametrize("sr", [16_000, 22_050, 44_100, 48_000])
def test_an_aac_file_starts_and_ends_without_a_burst(sr):
    """An AAC stream starts with the encoder's priming samples (1024, near silence) and ends in its
    padding: where the sound (a DC offset, hum, noise) steps out of them and back in, the codec
    smears the step over its window. Neither is an impact: every one reported is a true one (after
    the codec's delay, within 5 ms: a loud impact's pre-echo may shift it by 3 ms), with the
    confidence threshold off."""
    from lifter_lib.sound import calibration as C

    t, v = S.drop_impacts(0.3, 0.65, release_time=0.05)
    t, v = t[:7], v[:7]  # intervals of 30 ms and more
    for dc in (0.0, 0.02, 0.04):
        x = S.render(t, v, sr, duration=float(t[-1]) + 0.3, seed=int(dc * 100), sound=S.PlateSound(dc_offset=dc, clip=None))
        a = A.analyze(C.encode(x, sr, "aac")[0], name="phone.m4a", settings=A.DetectorSettings(min_confidence=0.0))
        err = a.impacts.times - 1024 / sr - t[np.argmin(np.abs(t[:, None] + 1024 / sr - a.impacts.times), axis=0)]
        assert len(a.impacts) == t.size and np.abs(err).max() < 5e-3, (dc, np.round(a.impacts.times, 4))


@pytest.mark.parametrize("sr", [22_050, 44_100])
def test_an_mp2_file_whose_frame_count_is_an_estimate_is_read_to_its_end(sr):
    """libsndfile counts an MPEG stream's frames from its length; decoded, it may give a frame's worth
    fewer. That is not a truncated file: it is read to its end and gives e (synthesized drop, 0.65)."""
    from lifter_lib.sound import calibration as C

    x, t = drop(sr)
    a = A.analyze(C.encode(x, sr, "mp2")[0], name="phone.mp2")
    assert a.restitution is not None and abs(a.restitution.estimate - 0.65) < 0.01, a.restitution


@pytest.mark.parametrize("lead_ms", [15, 30, 60])
def test_an_impact_soon_after_the_start_is_found(lead_ms):
    x, t = drop(SR, lead=0.0)
    i0 = int(round((t[0] - lead_ms / 1000) * SR))
    a = A.analyze(x[i0:], SR)
    assert a.impacts.times[0] == pytest.approx(t[0] - i0 / SR, abs=1e-4)
    assert a.restitution.first == 0


# ----- 2. an impact below the confidence threshold is never used for e ---------------------------
@pytest.mark.parametrize("seed", range(8))
def test_low_confidence_impacts_are_never_used(seed):
    rng = np.random.default_rng(seed)
    t, v = S.drop_impacts(rng.uniform(0.1, 0.5), rng.uniform(0.5, 0.85), release_time=0.1, min_interval=0.03)
    v = v * np.exp(rng.uniform(-3, 0, v.size))  # some bounces far fainter than others
    x = S.render(t, v, SR, duration=float(t[-1]) + 0.2, seed=seed, sound=S.PlateSound(noise_rms=0.004))
    for thr in (0.5, 0.8):
        s = A.DetectorSettings(min_confidence=thr)
        imp = A.detect_impacts(A.load_recording(x, SR), s)
        assert np.all(imp.confidence >= thr)
        a = A.analyze(x, SR, settings=s)
        if a.restitution is not None:
            used = imp.times[a.restitution.first: a.restitution.first + a.restitution.n_used]
            assert np.all(np.isin(np.round(used, 9), np.round(imp.times, 9)))
            conf = imp.confidence[a.restitution.first: a.restitution.first + a.restitution.n_used]
            assert np.all(conf >= thr)


# ----- 3. not a bouncing ball --------------------------------------------------------------------
def _click_train(n, interval, sr=SR, seed=0):
    rng = np.random.default_rng(seed)
    x = 0.002 * rng.standard_normal(int((0.3 + n * interval) * sr))
    for k in range(n):
        i = int((0.2 + k * interval) * sr)
        x[i:i + 200] += 0.6 * np.exp(-np.arange(200) / 30) * np.sin(np.arange(200) * 0.9)
    return x


@pytest.mark.parametrize(("n", "interval"), [(6, 0.4), (500, 0.05)])
def test_click_train_is_not_a_bouncing_ball(tmp_path, capsys, n, interval):
    x = _click_train(n, interval)
    a = A.analyze(x, SR)
    assert len(a.impacts) == n
    assert a.status == "not-bouncing" and a.restitution is None and "not a bouncing ball" in a.message
    sf.write(tmp_path / "clicks.wav", x, SR, subtype="PCM_16")
    assert main(["analyze", str(tmp_path / "clicks.wav")]) == 1
    out, err = capsys.readouterr()
    assert "not a bouncing ball" in out and "restitution e =" not in out and err == ""
    assert main(["analyze", str(tmp_path / "clicks.wav"), "--json"]) == 1
    assert '"restitution": null' in capsys.readouterr().out


def test_intervals_that_do_not_shrink_like_a_bounce():
    growing = np.cumsum(0.1 * 1.1 ** np.arange(10))           # intervals grow
    randoms = [np.cumsum(np.random.default_rng(s).uniform(0.05, 0.5, 12)) for s in range(20)]  # no pattern
    slow = np.concatenate([[0], np.cumsum(1.0 * 0.985 ** np.arange(8))])  # 0.985: drag says e > 1
    for t in [growing, *randoms]:
        a = _analyze_times(t)
        assert a.status == "not-bouncing" and a.restitution is None and "not a bouncing ball" in a.message
    a = _analyze_times(slow)
    assert a.status == "not-bouncing" and "gain energy" in a.message
    assert A.restitution(slow).estimate < 0.99 <= A.restitution(slow).drag_corrected


def _speech(rng, n):
    """Synthesized speech: voiced syllables of 0.1-0.3 s (harmonics of 100-220 Hz) and plosive bursts."""
    t, x, s = np.arange(n) / SR, 0.002 * rng.standard_normal(n), 0.2
    while s < t[-1] - 0.4:
        d, f0 = rng.uniform(0.1, 0.3), rng.uniform(100, 220)
        m = (t >= s) & (t < s + d)
        x[m] += 0.1 * np.sin(np.pi * (t[m] - s) / d) ** 2 * sum(np.sin(2 * np.pi * k * f0 * t[m]) / k for k in range(1, 12))
        if rng.random() < 0.4:
            i = int((s + d) * SR)
            x[i:i + 1440] += 0.05 * rng.standard_normal(1440) * np.hanning(1440)
        s += d + rng.uniform(0.05, 0.2)
    return x


def _music(rng, n):
    """Synthesized music: a note every 0.3 s (a random semitone from 220 Hz, 5 harmonics, 10 ms attack)."""
    t, x = np.arange(n) / SR, 0.002 * rng.standard_normal(n)
    for s in np.arange(0.2, t[-1] - 0.3, 0.3):
        f, tau = 220 * 2 ** (rng.integers(0, 24) / 12), np.maximum(t - s, 0.0)
        x += (t >= s) * 0.1 * np.minimum(tau / 0.01, 1) * np.exp(-tau / 0.3) * sum(
            np.sin(2 * np.pi * k * f * tau) / k**1.5 for k in range(1, 6))
    return x


@pytest.mark.parametrize("how", ["PCM_16", "mp3"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noise_speech_and_music_give_no_e(tmp_path, how, seed):
    """No bounce is made up: noise alone holds no impact, and speech or music (bursts and note attacks
    the detector may time) never gives an e, through a lossy codec too."""
    from lifter_lib.sound.calibration import encode

    rng = np.random.default_rng(seed)
    for kind, x in [("noise", 0.002 * rng.standard_normal(4 * SR)), ("speech", _speech(rng, 4 * SR)),
                    ("music", _music(rng, 4 * SR))]:
        data, suffix = encode(x, SR, how)
        path = tmp_path / f"{kind}.{suffix}"
        path.write_bytes(data)
        try:
            a = A.analyze(path)
        except LifterError as err:  # noise alone: "holds no impacts"
            assert kind == "noise" and "no impacts" in str(err), (kind, err)
            continue
        assert kind != "noise" or len(a.impacts) == 0, (kind, a.impacts.times)
        assert not a.ok and a.restitution is None, (kind, how, seed, a.status)


# ----- 4. recordings of 50 ms to 0.5 s: a clear result or one line --------------------------------
@pytest.mark.parametrize("sr", [8_000, 44_100, 48_000])
def test_short_recordings(tmp_path, capsys, sr):
    import matplotlib

    matplotlib.use("Agg")
    from lifter_lib.widgets import acoustics as W

    rng = np.random.default_rng(sr)
    for ms in (50, 60, 100, 200, 350, 500):
        n = int(sr * ms / 1000)
        for k_imp in (0, 1, 3):
            x = 0.003 * rng.standard_normal(n) + 0.01
            for j in range(k_imp):
                i = int((0.02 + j * 0.1) * sr)
                if i + 50 < n:
                    x[i:i + 50] += 0.5 * np.exp(-np.arange(50) / 10)
            path = tmp_path / f"s{ms}_{k_imp}.wav"
            sf.write(path, x, sr, subtype="PCM_16")
            rc = main(["analyze", str(path)])
            out, err = capsys.readouterr()
            assert rc in (1, 2), (ms, k_imp, rc)
            if rc == 2:
                assert err.count("\n") == 1 and "Traceback" not in err and out == ""
            else:
                assert "impacts" in out and "not estimated" in out and err == ""
            W.analyze_and_show(path.read_bytes(), name=path.name, plot=False)  # shows its result, raises nothing
            shown = capsys.readouterr().out
            assert "Traceback" not in shown and shown.strip()
    with pytest.raises(LifterError, match="too short"):
        A.analyze(np.zeros(int(sr * 0.049)) + 0.1, sr)


# ----- 5. the stereo hint names the other channel -------------------------------------------------
def test_stereo_message_names_the_other_channel(tmp_path, capsys):
    x, _ = drop(SR)
    click = 0.002 * np.random.default_rng(1).standard_normal(x.size)
    click[SR // 2: SR // 2 + 100] += 0.9
    path = tmp_path / "stereo.wav"
    sf.write(path, np.column_stack([click, x]), SR, subtype="PCM_16")
    auto = A.analyze(path)
    assert auto.info.channel == 1 and auto.ok  # auto: the channel whose impacts decay like a bounce
    forced = A.analyze(path, channel=0)
    assert forced.status == "few-impacts" and "channel 1 holds" in forced.message and "--channel 1" in forced.message
    assert main(["analyze", str(path), "--channel", "0"]) == 1
    assert "channel 1 holds" in capsys.readouterr().out
    silent = np.column_stack([0.002 * np.random.default_rng(2).standard_normal(x.size), x])
    sf.write(tmp_path / "hiss.wav", silent, SR, subtype="PCM_16")
    with pytest.raises(LifterError, match="channel 1 holds"):
        A.analyze(tmp_path / "hiss.wav", channel=0)


def test_channels_first_array_is_read():
    x, t = drop(SR)
    a = A.analyze(np.vstack([x, 0.001 * np.ones_like(x)]), SR)
    assert a.ok and a.info.n_channels == 2 and a.info.channel == 0


# ----- 6. a 30-minute 48 kHz file, in blocks, under 500 MB ----------------------------------------
def write_long_recording(path, minutes=30, sr=SR, every_s=60.0):
    """A 30-minute mono 16-bit WAV (synthesized): a drop test every minute, in noise.

    One minute is rendered (the drop 5 s into it) and written ``minutes`` times, so the file costs
    one minute of synthesis; the analysis still reads all of it, block by block.
    """
    t1, v1 = S.drop_impacts(0.3, 0.65, release_time=0.0)
    starts = np.arange(5.0, minutes * 60 - 5, every_s)
    times = np.concatenate([t1 + s for s in starts])
    sound = S.PlateSound(hum_amplitude=0.0, dc_offset=0.0, clip=None)
    minute = S.render(t1 + 5.0, v1, sr, duration=every_s, seed=1, sound=sound)
    with sf.SoundFile(path, "w", sr, 1, subtype="PCM_16", format="WAV") as f:
        for _ in range(int(minutes * 60 / every_s)):
            f.write(minute)
    return times, starts


#: Python source of an expression: this process's peak resident memory [kB] since it started. Linux's
#: ``ru_maxrss`` keeps the parent's high-water mark across fork and exec (a child of a large pytest
#: process would report the parent's size); ``VmHWM`` of /proc/self/status is this image's own.
PEAK_RSS_KB = ("(int(next(l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM:')))"
               " if __import__('os').path.exists('/proc/self/status')"
               " else __import__('resource').getrusage(__import__('resource').RUSAGE_SELF).ru_maxrss)")


@pytest.mark.slow
def test_thirty_minutes_in_blocks_under_300_mb(tmp_path):
    path = tmp_path / "half_hour.wav"
    times, starts = write_long_recording(path)
    code = ("import json, sys; from lifter_lib import sound as A\n"
            f"a = A.analyze({str(path)!r})\n"
            "print(json.dumps({'n': len(a.impacts), 'times': a.impacts.times.tolist(), 'ok': a.ok,"
            " 'e': a.restitution.drag_corrected if a.ok else None, 'kept': a.recording is not None,"
            f" 'rss_kb': {PEAK_RSS_KB}}}))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    import json

    d = json.loads(p.stdout)
    assert d["rss_kb"] * 1024 < 300e6, f"peak memory {d['rss_kb'] / 1024:.0f} MB"
    assert not d["kept"] and d["ok"] and d["e"] == pytest.approx(0.65, abs=0.005)
    t1, _ = S.drop_impacts(0.3, 0.65, release_time=0.0)
    truth = np.concatenate([resolvable(t1) + s for s in starts])
    m = A.match_impacts(d["times"], truth, 0.001)
    assert m.missed == 0 and np.abs(m.errors).max() < 1e-4


def test_blocks_give_the_same_impacts_as_one_piece(tmp_path, monkeypatch):
    """The envelope built block by block, and the onsets read back from the file, equal the
    in-memory result (small blocks, and a recording too long to keep, forced here)."""
    from lifter_lib.sound import analysis, loading

    x, _ = drop(SR)
    whole = A.detect_impacts(A.load_recording(x, SR))
    path = tmp_path / "d.flac"
    sf.write(path, x, SR, subtype="PCM_24")
    monkeypatch.setattr(loading, "BLOCK", 4099)
    monkeypatch.setattr(analysis, "KEEP_S", 0.5)
    a = A.analyze(path)
    assert a.recording is None and a.envelope is not None
    assert np.allclose(a.impacts.times, whole.times, atol=2e-6)


@pytest.mark.parametrize("fmt, subtype", [("WAV", "PCM_U8"), ("WAV", "PCM_16"), ("WAV", "PCM_24"), ("WAV", "PCM_32"),
                                          ("WAV", "ULAW"), ("AIFF", "PCM_S8"), ("AIFF", "ALAW"), ("FLAC", "PCM_24")])
def test_integer_encodings_read_as_libsndfile_reads_them(tmp_path, fmt, subtype):
    """Integer encodings are read as integers and scaled: the very samples of libsndfile's float64."""
    from lifter_lib.sound.loading import open_audio

    x = np.clip(np.random.default_rng(1).standard_normal((5000, 2)) * 0.3, -1, 1)
    x[:2] = [[1, -1], [-1, 1]]  # full scale, both ways
    path = tmp_path / f"x.{fmt.lower()}"
    sf.write(path, x, SR, subtype=subtype, format=fmt)
    got = np.concatenate(list(open_audio(path).blocks(1000)))
    assert np.array_equal(got, sf.read(path, dtype="float64", always_2d=True)[0])


# ----- 7. a low-SNR impact is placed within 1 ms or not reported -----------------------------------
# (the calibrated threshold keeps impacts of which 95 % lie within 0.5 ms - see
# test_calibration.py - and none further off than 1 ms; before, 0.5 ms for every impact, which
# threw away quiet bounces timed well)
@pytest.mark.parametrize("seed", range(40))
def test_low_snr_impact_placed_within_a_ms_or_not_reported(seed):
    rng = np.random.default_rng(seed)
    t0 = rng.uniform(0.1, 0.4)
    speed = 10 ** rng.uniform(-2.5, 0)
    sound = S.PlateSound(noise_rms=10 ** rng.uniform(-3.5, -2), clip=[None, 0.05, 0.2][seed % 3])
    x = S.render(np.array([t0, t0 + 0.4]), np.array([speed, 2.0]), SR, duration=1.0, seed=seed, sound=sound)
    imp = A.detect_impacts(A.load_recording(x, SR))
    near = imp.times[np.abs(imp.times - t0) < 0.02]
    assert near.size <= 1 and (near.size == 0 or abs(near[0] - t0) <= 1e-3), (near - t0) * 1000


@pytest.mark.parametrize("seed", [104, 112, 197, 286])
def test_weak_last_bounce_in_a_clipped_recording(seed):
    """The issue's case: a weak bounce after a loud, clipped one, in its echo; seeds that used to
    misplace it by about 5 ms with confidence 0.5-0.9."""
    rng = np.random.default_rng(seed)
    e, h = rng.uniform(0.5, 0.9), rng.uniform(0.1, 0.6)
    t, v = S.drop_impacts(h, e, release_time=0.1, min_interval=0.03)
    t = t[: rng.integers(3, len(t) + 1)]
    v = v[: len(t)].copy()
    t = np.append(t, t[-1] + rng.uniform(0.026, 0.15))
    v = np.append(v, v[-1] * rng.uniform(0.01, 0.4))
    sound = S.PlateSound(clip=rng.choice([None, 0.3, 0.1, 0.05]), noise_rms=10 ** rng.uniform(-3.5, -1.5),
                         echo_gain=rng.uniform(0, 0.6), echo_delay_s=rng.uniform(0.01, 0.02))
    x = S.render(t, v, SR, duration=float(t[-1]) + 0.3, seed=seed, sound=sound)
    imp = A.detect_impacts(A.load_recording(x, SR))
    for ti in imp.times:
        assert np.min(np.abs(t - ti)) <= 1e-3, (ti, np.min(np.abs(t - ti)))


def test_a_due_bounce_is_placed_within_a_ms_after_clipped_loud_ones(monkeypatch):
    """AAC, loud bounces clipped on one side (DC offset): a faint bounce looked for where it is due
    may match their shape badly (seeds 29 and 53 did, by 1.4-2.2 ms); it is reported only where the
    onset picker agrees within 1 ms, and then it is placed within 1 ms of the truth."""
    from lifter_lib.sound import calibration as C
    from lifter_lib.sound import detection

    due_found = []
    for seed in (14, 29, 35, 47, 53):
        rng = np.random.default_rng(1000 + seed)
        e, h = rng.uniform(0.5, 0.9), rng.uniform(0.1, 0.6)
        t, v = S.drop_impacts(h, e, release_time=0.2, min_interval=0.03)
        v = v * np.exp(-rng.uniform(0.2, 0.8) * np.arange(t.size))
        sound = S.PlateSound(noise_rms=10 ** rng.uniform(-3.3, -2.3), echo_gain=rng.uniform(0, 0.6),
                             echo_delay_s=rng.uniform(0.01, 0.02), clip=0.05, hum_amplitude=rng.uniform(0, 0.02))
        raw = C.encode(S.render(t, v, SR, duration=t[-1] + 0.5, seed=seed, sound=sound), SR, "aac")[0]
        every = A.analyze(raw, name="clipped.m4a").impacts.times
        with monkeypatch.context() as m:
            m.setattr(detection.OnsetRefiner, "due", lambda self: iter(()))
            heard = A.analyze(raw, name="clipped.m4a").impacts.times  # not looking where bounces are due
        delay = np.median([ti - t[np.argmin(np.abs(t - ti))] for ti in heard[heard > 0.1]])
        due_found += [np.min(np.abs(t + delay - ti)) for ti in every[~np.isin(every, heard)]]
    assert len(due_found) >= 3 and max(due_found) <= 1e-3, due_found
