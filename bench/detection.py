"""Benchmark of Chapter 4's impact detector (run: python bench/detection.py).

1. Speed: reading and analysing a 60 s, 48 kHz, 16-bit WAV (30 synthesized drop tests in a row,
   written to a temporary folder), best of 5 runs (CPU time of this process), against the target
   of 0.1 s (goal 0.05 s).
2. Memory: 30-minute, 48 kHz, 16-bit WAVs at three densities of impacts - a drop test every
   minute, every 10 s (12 impacts rendered a drop, 8 of them before the chatter: 240 and 1,440
   timed) and a lifting run's hit every 0.45 s (4,000); one segment rendered and written again and again to a temporary
   folder - each analysed in a fresh process: wall time and peak memory (VmHWM of that process),
   against a 300 MB budget, and the part of it that the imports alone take (VmRSS before the analysis).
2b. Calibration: the detector's confidence against its timing error on the synthesized cases of
   :mod:`lifter_lib.sound.calibration` (every rate, depth and lossy codec): per confidence band,
   the share within 0.5 ms, and the threshold chosen from it.
3. Accuracy on the shipped synthesized recordings (data/*.wav) against their ground truth:
   median onset error (target < 0.1 ms), missed and extra impacts, error in e, time taken - for
   this detector, the phyphox-style detector, the fixed-hop detector and librosa's onset detector
   (librosa is installed for this benchmark only; without it its fields are null).

Only impacts before the final chatter (intervals >= 30 ms) count as ground truth; a detection
counts as matched within 30 ms of a true impact. All numbers come from this one run; the last
line is a JSON object.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lifter_lib import LifterError  # noqa: E402
from lifter_lib import sound as A  # noqa: E402
from lifter_lib.sound import synth as S  # noqa: E402

TOL = 0.03


def resolvable(truth, min_interval=0.03):
    T = np.diff(truth)
    short = np.flatnonzero(T < min_interval)
    return truth if short.size == 0 else truth[: short[0] + 1]


def detect_phyphox(rec, buffer=16384, threshold=0.1, min_delay_s=0.1, max_impacts=6):
    """phyphox's "(In)elastic collision" detector: per buffer, the largest |sample| is a bounce
    if it exceeds ``threshold`` and comes ``min_delay_s`` after the last; ``max_impacts`` kept.
    It times a bounce at its loudest sample, not at its onset."""
    x = np.abs(rec.samples - rec.samples.mean())
    times, last = [], -np.inf
    for i in range(0, x.size, buffer):
        j = int(np.argmax(x[i:i + buffer]))
        t = (i + j) / rec.sample_rate
        if x[i + j] > threshold and t - last > min_delay_s and len(times) < max_impacts:
            times.append(t)
            last = t
    return np.array(times)


def detect_fixed_hop(rec, hop_s=512 / 22050, rise_db=6.0, threshold_db=10.0, hold_off_s=0.025):
    """A frame-based onset detector with a fixed hop (librosa's 23 ms): band energy per hop, an
    onset where the log energy rises by ``rise_db`` and is ``threshold_db`` above the median."""
    from scipy import signal as sps

    sr = rec.sample_rate
    hop = max(1, int(round(hop_s * sr)))
    sos = sps.butter(2, [300.0, min(12_000.0, 0.45 * sr)], btype="bandpass", fs=sr, output="sos")
    y, _ = sps.sosfilt(sos, rec.samples, zi=sps.sosfilt_zi(sos) * rec.samples[0])
    n = y.size // hop
    if n < 3:
        return np.zeros(0)
    le = 10 * np.log10((y[: n * hop] ** 2).reshape(n, hop).mean(axis=1) + 1e-20)
    rise = np.diff(le, prepend=le[0])
    keep, last = [], -np.inf
    for i in np.flatnonzero((rise > rise_db) & (le > np.median(le) + threshold_db)):
        if (i - last) * hop / sr >= hold_off_s:
            keep.append(i)
            last = i
    return np.array(keep, dtype=float) * hop / sr


def librosa_detector():
    try:
        import librosa
    except ImportError:
        return None

    def detect(rec):
        y = librosa.resample(rec.samples - rec.samples.mean(), orig_sr=rec.sample_rate, target_sr=22050)
        t = librosa.onset.onset_detect(y=y, sr=22050, hop_length=512, units="time")
        return np.asarray(t, dtype=float)

    detect.version = librosa.__version__
    return detect


def timed(fn, rec, repeats=3):
    best, out = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn(rec)
        best = min(best, time.perf_counter() - t0)
    return out, best


def evaluate(name, times, truth, elapsed, e_true=None):
    tr = resolvable(np.asarray(truth))
    d = np.asarray(times)
    d_in = d[d < tr[-1] + 0.015]
    m = A.match_impacts(d_in, tr, TOL)
    row = {"detector": name, "impacts": int(d_in.size), "missed": m.missed, "extra": m.extra,
           "median_onset_error_ms": float(np.median(np.abs(m.errors)) * 1000) if m.errors.size else None,
           "seconds": elapsed, "e": None, "e_error": None}
    if e_true is not None:
        try:
            e = A.restitution(d_in).estimate
            row["e"], row["e_error"] = e, e - e_true
        except LifterError as exc:
            row["e_note"] = str(exc)
    return row


#: the three densities of the memory budget: (name, segment [s], impacts per segment)
DENSITIES = (("a drop every minute", 60.0, "drop"), ("a drop every 10 s", 10.0, "drop"),
             ("a hit every 0.45 s (lifting)", 9.0, "lift"))


def write_half_hour(path, segment_s: float, kind: str, sr: int = 48_000) -> int:
    """A 30-minute mono 16-bit WAV: one rendered segment written again and again; its impact count."""
    import soundfile as sf

    sound = S.PlateSound(hum_amplitude=0.0, dc_offset=0.0, clip=None)
    if kind == "lift":
        t = np.arange(0.2, segment_s, 0.45)
        v = np.full(t.size, 1.2)
    else:
        t, v = S.drop_impacts(0.3, 0.65, release_time=0.0)
        t = t + 1.0
    x = S.render(t, v, sr, duration=segment_s, seed=1, sound=sound)
    reps = int(round(1800 / segment_s))
    with sf.SoundFile(path, "w", sr, 1, subtype="PCM_16", format="WAV") as f:
        for _ in range(reps):
            f.write(x)
    return reps * t.size


def thirty_minutes(segment_s: float, kind: str) -> dict:
    """Write a 30-minute file, analyse it in a fresh interpreter, return time and peak memory."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "half_hour.wav"
        n_true = write_half_hour(path, segment_s, kind)
        code = ("import json, time; from lifter_lib import sound as A; import scipy.signal, soundfile\n"
                "base = int(next(l.split()[1] for l in open('/proc/self/status') if l.startswith('VmRSS:')))\n"
                "t0 = time.perf_counter()\n"
                f"a = A.analyze({str(path)!r})\n"
                "dt = time.perf_counter() - t0\n"
                "hwm = int(next(l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM:')))\n"
                "print(json.dumps({'seconds': dt, 'impacts': len(a.impacts), 'status': a.status, 'peak_kb': hwm,"
                " 'base_kb': base}))")
        env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900, env=env)
        if p.returncode != 0:
            raise SystemExit(f"the 30-minute analysis failed: {p.stderr.strip().splitlines()[-1]}")
        d = json.loads(p.stdout)
        d["file_mb"] = path.stat().st_size / 1e6
        d["true_impacts"] = n_true
    d["peak_mb"], d["imports_mb"] = d.pop("peak_kb") * 1024 / 1e6, d.pop("base_kb") * 1024 / 1e6
    return d


def calibration_table() -> dict:
    """The confidence against timing error, by band and by case, and the threshold."""
    from lifter_lib.sound import calibration as C

    cal = A.calibrate()
    default = A.DetectorSettings().min_confidence
    placed = np.isfinite(cal.confidence)
    audible = cal.snr_db >= 5
    eight = np.char.startswith(cal.case.astype(str), "8-bit")
    print(f"calibration: {placed.sum()} of {cal.confidence.size} true impacts placed in {len(C.CASES)} cases "
          f"(SNR {np.nanmax(cal.snr_db):.0f} dB down to {np.nanmin(cal.snr_db):.0f} dB); of those of 5 dB or more, "
          f"{(placed & audible & ~eight).sum()} of {(audible & ~eight).sum()} placed ({(placed & audible & eight).sum()} "
          f"of {(audible & eight).sum()} in the 8-bit files)")
    print(f"  {'confidence':>12s} {'impacts':>7s} {'within 0.5 ms':>13s} {'median err [ms]':>15s} {'largest [ms]':>12s}")
    bands = []
    for lo in np.arange(0.0, 1.0, 0.1):
        m = placed & (cal.confidence >= lo) & (cal.confidence < lo + 0.1 + 1e-9 * (lo > 0.85))
        if not m.any():
            continue
        ok = float(np.mean(cal.error_s[m] <= C.TOLERANCE_S))
        bands.append({"from": round(float(lo), 1), "impacts": int(m.sum()), "share_within_0_5_ms": ok})
        print(f"  {lo:5.1f}-{lo + 0.1:4.1f} {m.sum():9d} {100 * ok:12.0f} % {np.median(cal.error_s[m]) * 1e3:15.3f} "
              f"{cal.error_s[m].max() * 1e3:12.3f}")
    for label in dict.fromkeys(cal.case.tolist()):
        m = placed & (cal.case == label)
        kept = m & (cal.confidence >= cal.threshold)
        print(f"  {label:26s} delay {cal.delay_s[label] * 1e3:6.2f} ms; kept {kept.sum():2d} of {m.sum():2d} placed, "
              f"{100 * np.mean(cal.error_s[kept] <= C.TOLERANCE_S):.0f} % of them within 0.5 ms")
    kept = placed & (cal.confidence >= cal.threshold)
    share = float(np.mean(cal.error_s[kept] <= C.TOLERANCE_S))
    print(f"  threshold: {cal.threshold:g} (the lowest confidence above which >= 95 % lie within 0.5 ms: "
          f"{100 * share:.1f} % of {kept.sum()}, a detection with no true impact near it counted as a miss: "
          f"{(placed & np.isinf(cal.error_s) & np.isnan(cal.snr_db)).sum()} of them); the detector's default is {default:g}")
    return {"threshold": cal.threshold, "default": default, "share_kept_within_0_5_ms": share,
            "bands": bands}


# ----- the floor: the lowest SNR from which every impact is placed within 1 ms -----------------------
FLOOR_SEEDS = tuple(range(21, 34))  #: 13 recordings of each case


def _traced_analyze(raw, suffix):
    """``analyze`` of ``raw``, with the candidate frames and the due-bounce searches it made."""
    from lifter_lib.sound import analysis as AN
    from lifter_lib.sound import detection as D

    trace = {"frames": [], "searches": [], "template": False}
    cand, extend, due = AN.candidate_frames, D.OnsetRefiner.extend, D.OnsetRefiner.due

    def frames(env, sr, settings, span=(0, None), lossy=False):
        f = cand(env, sr, settings, span, lossy)
        trace["frames"] = f * D._frame_hop(settings, sr) / sr
        return f

    def ext(self, x, a, run):
        n0 = len(self.rows)
        extend(self, x, a, run)
        trace["searches"].append((a / self.sr, (a + x.size) / self.sr, len(self.rows) - n0))

    def dues(self):
        trace["template"] = self.template is not None
        return due(self)

    AN.candidate_frames, D.OnsetRefiner.extend, D.OnsetRefiner.due = frames, ext, dues
    try:
        return A.analyze(raw, name=f"floor.{suffix}"), trace
    except LifterError as exc:  # no impact at all
        none = np.zeros(0)
        return SimpleNamespace(impacts=D.Impacts(none, none, none, none, 0), ok=False, message=str(exc)), trace
    finally:
        AN.candidate_frames, D.OnsetRefiner.extend, D.OnsetRefiner.due = cand, extend, due


def _in_file_snr(case, seed, times, delay):
    """Each impact's SNR in the file as written [dB]: the peak of the impact as the file holds it (the
    same recording with no noise and no hum, written the same way) over the rms of the file's own
    noise (the recording with no impacts, written the same way, less its hum and DC)."""
    from lifter_lib.sound import calibration as C

    label, sr, how, clip, hum = case
    x, _, snr = C.fading_bounce(sr, snr_db=(20.0, 5.0), seed=seed, clip=clip, hum=hum)
    sound = S.PlateSound(noise_rms=0.0, hum_amplitude=0.0, dc_offset=0.0, clip=clip, echo_gain=0.3)
    speeds = C.NOISE_RMS * 10 ** (snr / 20) / (1.9 * sound.gain_per_mps)
    clean = S.render(times, speeds, sr, duration=times[-1] + 0.3, seed=seed, sound=sound)
    quiet = S.render(times, 0 * speeds, sr, duration=times[-1] + 0.3, seed=seed,
                     sound=S.PlateSound(noise_rms=C.NOISE_RMS, hum_amplitude=hum, dc_offset=0.0, clip=clip))

    def written(y):  # (a PCM file's impact is its samples: the rounding is the file's noise)
        raw, suffix = C.encode(y, sr, how)
        rec = A.load_recording(raw, name=f"floor.{suffix}")
        return (rec.samples if how in C.ENCODERS or y is quiet else y), rec.sample_rate  # (Opus: 48 kHz)

    q, rate = written(quiet)
    t = np.arange(q.size) / rate
    basis = np.column_stack([np.ones_like(t)] + [f(2 * np.pi * h * 50.0 * t) for h in (1, 3) for f in (np.sin, np.cos)])
    noise = q - basis @ np.linalg.lstsq(basis, q, rcond=None)[0]
    c = written(clean + quiet)[0] - q if how in C.ENCODERS else clean  # (a codec treats a noiseless file otherwise)
    peaks = [np.max(np.abs(c[int((ti + delay) * rate): int((ti + delay + 0.01) * rate)]), initial=0.0) for ti in times]
    return 20 * np.log10(np.maximum(peaks, 1e-12) / np.sqrt(np.mean(noise ** 2)))


def _why(t, err, a, trace, delay, settings):
    """Why the impact at ``t`` (true time + the codec's delay) is not placed within 1 ms."""
    imp = a.impacts
    if np.isfinite(err):
        return f"detected {err * 1e3:+.2f} ms off (onset picker)"
    if len(imp) and np.min(np.abs(imp.times - t)) <= 0.01:
        d = imp.times[np.argmin(np.abs(imp.times - t))] - t
        return f"detected {d * 1e3:+.2f} ms off (onset picker)"
    if imp.weak_times.size and np.min(np.abs(imp.weak_times - t)) <= 0.005:
        return "a candidate, rejected: the onset picker found no onset in its window"
    if np.any(np.abs(np.asarray(trace["frames"]) - t) <= 0.005):
        return "a candidate, rejected: its onset fell before the previous impact's"
    if any(lo < t < hi for lo, hi, _ in trace["searches"]):
        return "not detected: the due-bounce search stopped at or before it (no match that counts where due)"
    if not trace["template"]:
        return "not detected: no candidate, and no due-bounce search (no impact of 20 dB in the onset band to match)"
    return "not detected: no candidate, and no due-bounce search (no run of 3 shrinking intervals before it)"


def floor_table(seeds=FLOOR_SEEDS, cases=None) -> dict:
    """The floor of every case over ``seeds``: 12 impacts from 20 dB down to 5 dB; the lowest SNR from
    which every impact is placed within 1 ms (after the codec's delay), the in-file SNR there, and why
    each impact of 5 dB or more that is not so placed is not."""
    from lifter_lib.sound import calibration as C

    rows, settings = [], A.DetectorSettings()
    for case in cases or C.CASES:
        label, sr, how, clip, hum = case
        floors, no_e, e_err, why, snr_file, false, at5, in_file_ok = [], 0, [], {}, [], 0, [], 0
        for seed in seeds:
            x, times, snr = C.fading_bounce(sr, snr_db=(20.0, 5.0), seed=seed, clip=clip, hum=hum)
            raw, suffix = C.encode(x, sr, how)
            a, trace = _traced_analyze(raw, suffix)
            err, _, extra = C._errors(a.impacts, times, snr, how in C.ENCODERS)
            found = np.isfinite(err)
            delay = float(np.median(err[found & (snr >= 20)])) if how in C.ENCODERS and (found & (snr >= 20)).any() else 0.0
            good = found & (np.abs(err - delay) <= 1e-3)
            miss = np.flatnonzero(~good)
            fl = snr[miss[0] - 1] if miss.size and miss[0] > 0 else (np.inf if miss.size else snr[-1])
            false += extra.size
            if not a.ok or abs(a.restitution.estimate - 0.8) > 0.01:
                no_e += 1
                why.setdefault("e not given", []).append(a.message or f"e = {a.restitution.estimate:.4f}")
            else:
                e_err.append(a.restitution.estimate - 0.8)
            floors.append(fl)
            sf = _in_file_snr(case, seed, times, delay)
            snr_file.append(sf[miss[0] - 1] if miss.size and miss[0] > 0 else sf[-1])
            at5.append(sf[-1])
            in_file_ok += bool(np.all(good[sf >= 5.0]))
            for i in miss:
                r = _why(times[i] + delay, err[i] - delay, a, trace, delay, settings)
                why.setdefault(r, []).append(f"seed {seed}: {snr[i]:.1f} dB (in file {sf[i]:.1f})")
        fa = np.array(floors)
        rows.append({"case": label, "median_floor_db": float(np.median(fa)), "worst_floor_db": float(np.max(fa)),
                     "seeds_floor_5db": int(np.sum(fa <= 5.0 + 1e-9)), "seeds": len(seeds), "seeds_without_e": no_e,
                     "largest_e_error": float(np.max(np.abs(e_err))) if e_err else None, "false_detections": false,
                     "median_floor_in_file_db": float(np.median(snr_file)),
                     "median_in_file_db_of_the_5_db_impact": float(np.median(at5)),
                     "seeds_placing_every_impact_of_5_db_in_the_file": in_file_ok, "why": why})
    print(f"floor: lowest SNR [dB] from which every impact is placed within 1 ms, 20 -> 5 dB, {len(seeds)} seeds "
          "(median, worst seed; seeds at 5 dB; seeds without e within 0.01; largest |e - 0.8|; detections that are no "
          "impact), by the label (peak over the noise added) and in the file (peak as the file holds it over the noise "
          "it holds): the median floor, the impact labelled 5 dB, and the seeds placing every impact of >= 5 dB in the file")
    print(f"  {'case':26s} {'median':>6s} {'worst':>6s} {'at 5 dB':>7s} {'no e':>4s} {'|e err|':>7s} {'false':>5s} "
          f"{'in file: floor, 5 dB':>20s} {'>= 5 dB in file':>15s}")
    for r in rows:
        ee = "-" if r["largest_e_error"] is None else f"{r['largest_e_error']:.4f}"
        print(f"  {r['case']:26s} {r['median_floor_db']:6.1f} {r['worst_floor_db']:6.1f} {r['seeds_floor_5db']:4d}/{r['seeds']:<2d} "
              f"{r['seeds_without_e']:4d} {ee:>7s} {r['false_detections']:5d} {r['median_floor_in_file_db']:12.1f} "
              f"{r['median_in_file_db_of_the_5_db_impact']:7.1f} {r['seeds_placing_every_impact_of_5_db_in_the_file']:10d}/{r['seeds']}")
    for r in rows:
        for reason, where in r["why"].items():
            print(f"    {r['case']}: {reason}: {len(where)}x ({'; '.join(where[:4])}{' ...' if len(where) > 4 else ''})")
    return {"seeds": list(seeds), "cases": rows}


def main() -> int:
    if "--floor" in sys.argv[1:]:  # only the floor table (python bench/detection.py --floor)
        print(json.dumps(floor_table()))
        return 0
    # ----- 1. speed ----------------------------------------------------------------------------
    sr = 48_000
    t1, v1 = S.drop_impacts(0.3, 0.65, release_time=0.0)
    times = np.concatenate([t1 + 2.0 * i for i in range(30)])
    speeds = np.tile(v1, 30)
    x = S.render(times, speeds, sr, duration=60.0, seed=7)
    rec60 = A.load_recording(x, sr)
    per_run = []
    for _ in range(5):
        t0 = time.process_time()
        imp = A.detect_impacts(rec60)
        A.restitution(imp.times[:7])
        per_run.append(time.process_time() - t0)
    mem = min(per_run)
    import tempfile

    import soundfile as sf

    with tempfile.TemporaryDirectory() as tmp:
        wav = Path(tmp) / "minute.wav"
        sf.write(wav, x, sr, subtype="PCM_16")
        full = []
        A.analyze(wav)  # warm up (imports)
        for _ in range(5):
            t0 = time.process_time()  # CPU time: the machine may be shared
            A.analyze(wav)  # read the file, detect, estimate e
            full.append(time.process_time() - t0)
    spm = min(full)
    print(f"speed: 60 s of 48 kHz audio (16-bit WAV) read and analysed in {spm:.4f} s of CPU, best of 5 (median "
          f"{np.median(full):.4f} s) "
          f"(target 0.1 s -> {spm / 0.1:.2f} of the budget; goal 0.05 s); detection alone on the samples in "
          f"memory {mem:.4f} s")
    m60 = A.match_impacts(imp.times, np.concatenate([resolvable(t1) + 2.0 * i for i in range(30)]), 0.003)
    print(f"       on that 60 s file: {len(imp)} impacts, {m60.missed} of the resolvable ones missed, "
          f"median onset error {np.median(np.abs(m60.errors)) * 1e6:.1f} us")

    # ----- 2. thirty minutes in blocks, at three densities of impacts -------------------------------
    longs = []
    for label, seg, kind in DENSITIES:
        d = thirty_minutes(seg, kind)
        d["density"] = label
        longs.append(d)
        print(f"30 minutes of 48 kHz audio (16-bit WAV, {d['file_mb']:.0f} MB), {label}: {d['impacts']} impacts "
              f"found of {d['true_impacts']} rendered ({d['status']}), analysed in {d['seconds']:.1f} s, peak memory "
              f"{d['peak_mb']:.0f} MB (budget 300 MB -> {d['peak_mb'] / 300:.2f} of it; {d['imports_mb']:.0f} MB of it "
              "is the interpreter with numpy, scipy.signal and soundfile loaded)")
    print()
    cal = calibration_table()
    print()

    # ----- 3. accuracy on the shipped recordings ------------------------------------------------
    lib = librosa_detector()
    if lib is None:
        print("librosa is not installed: its fields are null (pip install librosa to compare; bench only)")
    else:
        print(f"librosa {lib.version}: onset_detect at 22.05 kHz, hop 512 (its defaults)")
    rows = []
    for stem in ("drop_test", "lifting_run"):
        truth = json.loads((ROOT / "data" / f"{stem}.json").read_text())
        rec = A.load_recording(ROOT / "data" / f"{stem}.wav", channel=0)
        e_true = truth["e"] if stem == "drop_test" else None
        dets = [("onset (this course)", lambda r: A.detect_impacts(r).times),
                ("phyphox-style", lambda r: detect_phyphox(r)),
                ("fixed hop 23 ms", lambda r: detect_fixed_hop(r))]
        if lib is not None:
            dets.append(("librosa", lib))
        lib_warm = lib(rec) if lib is not None else None  # first call compiles (numba); not timed
        del lib_warm
        for name, fn in dets:
            t, el = timed(fn, rec)
            row = evaluate(name, t, truth["impact_times_s"], el, e_true)
            row["file"] = stem
            rows.append(row)

    print()
    print(f"{'file':12s} {'detector':20s} {'found':>5s} {'missed':>6s} {'extra':>5s} {'median err [ms]':>15s} "
          f"{'e':>7s} {'e - 0.65':>9s} {'time [ms]':>9s}")
    for r in rows:
        err = "-" if r["median_onset_error_ms"] is None else f"{r['median_onset_error_ms']:.4f}"
        e = "-" if r["e"] is None else f"{r['e']:.4f}"
        de = "-" if r["e_error"] is None else f"{r['e_error']:+.4f}"
        print(f"{r['file']:12s} {r['detector']:20s} {r['impacts']:5d} {r['missed']:6d} {r['extra']:5d} {err:>15s} "
              f"{e:>7s} {de:>9s} {r['seconds'] * 1000:9.2f}")

    def pooled(name):
        errs = []
        for stem in ("drop_test", "lifting_run"):
            truth = json.loads((ROOT / "data" / f"{stem}.json").read_text())
            rec = A.load_recording(ROOT / "data" / f"{stem}.wav", channel=0)
            fn = {"onset": lambda r: A.detect_impacts(r).times, "phyphox": lambda r: detect_phyphox(r),
                  "librosa": lib}[name]
            if fn is None:
                return None
            tr = resolvable(np.asarray(truth["impact_times_s"]))
            d = np.asarray(fn(rec))
            errs.append(A.match_impacts(d[d < tr[-1] + 0.015], tr, TOL).errors)
        e = np.concatenate(errs)
        return float(np.median(np.abs(e)) * 1000) if e.size else None

    ours = pooled("onset")
    ph = pooled("phyphox")
    lb = pooled("librosa")
    print()
    print(f"median onset error, both shipped files pooled: this detector {ours:.4f} ms (target < 0.1 ms -> "
          f"{ours / 0.1:.3f} of the budget); phyphox-style {ph:.3f} ms ({ph / ours:.0f}x ours)"
          + ("" if lb is None else f"; librosa {lb:.3f} ms ({lb / ours:.0f}x ours)"))
    byname = {(r["file"], r["detector"]): r for r in rows}
    out = {
        "median_onset_error_ms": ours,
        "seconds_per_minute_of_audio": spm,
        "phyphox_median_onset_error_ms": ph,
        "librosa_median_onset_error_ms": lb,
        "fixed_hop_median_onset_error_ms": byname[("drop_test", "fixed hop 23 ms")]["median_onset_error_ms"],
        "e_error_drop_test": byname[("drop_test", "onset (this course)")]["e_error"],
        "librosa_e_error_drop_test": byname[("drop_test", "librosa")]["e_error"] if lib is not None else None,
        "fixed_hop_e_error_drop_test": byname[("drop_test", "fixed hop 23 ms")]["e_error"],
        "librosa_version": None if lib is None else lib.version,
        "speed_ratio_to_target": spm / 0.1,
        "onset_error_ratio_to_target": ours / 0.1,
        "thirty_minutes": [{k: d[k] for k in ("density", "impacts", "seconds", "peak_mb", "imports_mb")} for d in longs],
        "thirty_minutes_peak_memory_mb": max(d["peak_mb"] for d in longs),
        "thirty_minutes_memory_ratio_to_budget": max(d["peak_mb"] for d in longs) / 300,
        "calibration": cal,
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
