"""What the detector's confidence means: its timing error on synthesized recordings.

Each case is a bounce whose impacts fade from a loud first one to barely audible last ones (an
SNR of 40 dB down to 3 dB, as a phone on a kitchen table hears them), written the way a student's
file arrives: 8 to 96 kHz, 8- to 32-bit, clipped, with hum, or through a lossy codec (encoded here
with PyAV's FFmpeg). The detector runs with no confidence threshold; each impact it places is
matched to the truth, after a lossy codec's constant delay (the median error of its loudest
impacts), and a detection with no true impact near it (a start-up pop, a codec's artefact) is an
impact placed infinitely far off. :func:`choose_threshold` then picks the lowest confidence above
which at least :data:`SHARE` of the detections lie within :data:`TOLERANCE_S`: the detector's
default, :data:`~lifter_lib.sound.detection.MIN_CONFIDENCE`. An impact's SNR is its peak over the
noise added before the file is written (:data:`NOISE_RMS`); an 8-bit file's rounding and a voice-rate
codec add noise and drop the plate's high modes, so the file holds less (``bench/detection.py --floor``).
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np

from ..errors import require_int
from .synth import PlateSound, render

TOLERANCE_S = 0.5e-3   #: an impact is "timed well" within this of the truth [s]
SHARE = 0.95           #: ... and the threshold keeps impacts of which at least this share are
NOISE_RMS = 0.002      #: noise of every case [full scale 1]
REPEATS = 3            #: recordings of each case (different noise and impact phases)
GRID = tuple(np.round(np.arange(0.0, 1.0001, 0.05), 2))  #: the thresholds :func:`choose_threshold` tries

#: (label, sample rate [Hz], how it is written, clip level or None, hum amplitude): the cases.
#: "how it is written": a soundfile subtype (PCM_U8, PCM_16, PCM_24, PCM_32, FLOAT) or a codec
#: (aac in m4a, mp3, opus in ogg, vorbis in ogg, mp2, ac3).
CASES = (
    ("16-bit 48 kHz", 48_000, "PCM_16", None, 0.0),
    ("8-bit 8 kHz", 8_000, "PCM_U8", None, 0.0),
    ("24-bit 96 kHz, hum", 96_000, "PCM_24", None, 0.02),
    ("32-bit 44.1 kHz, clipped", 44_100, "PCM_32", 0.3, 0.0),
    ("8-bit 22.05 kHz, clipped", 22_050, "PCM_U8", 0.4, 0.01),
    ("aac (m4a)", 48_000, "aac", None, 0.01),
    ("mp3", 44_100, "mp3", None, 0.0),
    ("opus (ogg)", 48_000, "opus", None, 0.0),
    ("vorbis (ogg)", 44_100, "vorbis", None, 0.0),
    ("mp2", 32_000, "mp2", None, 0.0),
    ("ac3", 48_000, "ac3", None, 0.0),
    ("aac 16 kHz (m4a)", 16_000, "aac", None, 0.0),   # a voice-memo app's rate
    ("opus 16 kHz (ogg)", 16_000, "opus", None, 0.0),  # a messenger's voice note
    ("mp3 8 kHz", 8_000, "mp3", None, 0.01),          # a phone call's rate
)

#: codec -> (container, PyAV encoder, sample format, file suffix)
ENCODERS = {"aac": ("ipod", "aac", "fltp", "m4a"), "mp3": ("mp3", "libmp3lame", "fltp", "mp3"),
            "opus": ("ogg", "libopus", "flt", "ogg"), "vorbis": (None, None, None, "ogg"),
            "mp2": ("mp2", "mp2", "s16", "mp2"), "ac3": ("ac3", "ac3", "fltp", "ac3")}


def fading_bounce(sample_rate: int, snr_db=(40.0, 3.0), n: int = 12, seed: int = 0, clip=None, hum=0.0):
    """A bounce of ``n`` impacts whose peak SNR falls linearly from ``snr_db[0]`` to ``snr_db[1]``."""
    T = 0.42 * 0.8 ** np.arange(n - 1)                      # intervals shrinking like a bounce (e = 0.8)
    times = 0.3 + np.concatenate([[0.0], np.cumsum(T)])
    snr = np.linspace(snr_db[0], snr_db[1], n)
    sound = PlateSound(noise_rms=NOISE_RMS, hum_amplitude=hum, dc_offset=0.0, clip=clip, echo_gain=0.3)
    peak = 1.9 * sound.gain_per_mps                          # the modes' peak per unit speed (about)
    speeds = NOISE_RMS * 10 ** (snr / 20) / peak
    return render(times, speeds, sample_rate, duration=times[-1] + 0.3, seed=seed, sound=sound), times, snr


def encode(x: np.ndarray, sample_rate: int, how: str) -> tuple[bytes, str]:
    """``x`` written as ``how``: a WAV of that soundfile subtype, or encoded with a codec of :data:`ENCODERS`."""
    if how not in ENCODERS or how == "vorbis":  # libsndfile writes Ogg Vorbis (FFmpeg's encoder: stereo only)
        import soundfile as sf

        buf = io.BytesIO()
        sf.write(buf, x, sample_rate, format="OGG" if how == "vorbis" else "WAV", subtype=how.upper())
        return buf.getvalue(), "ogg" if how == "vorbis" else "wav"
    import av

    fmt, codec, sample_fmt, suffix = ENCODERS[how]
    buf = io.BytesIO()
    with av.open(buf, mode="w", format=fmt) as out:
        st = out.add_stream(codec, rate=sample_rate)
        st.layout = "mono"
        st.bit_rate = 96_000
        data = (np.round(np.clip(x, -1, 1 - 2**-15) * 32768).astype(np.int16) if sample_fmt == "s16"
                else x.astype(np.float32))[None, :]
        step = 1152 if codec == "mp2" else 1024
        for i in range(0, data.shape[1], step):
            piece = np.ascontiguousarray(data[:, i:i + step])
            fr = av.AudioFrame.from_ndarray(piece, format=sample_fmt, layout="mono")
            fr.sample_rate = sample_rate
            out.mux(st.encode(fr))
        out.mux(st.encode(None))
    return buf.getvalue(), suffix


@dataclass(frozen=True)
class Calibration:
    """Every true impact and every detection with none near it (SNR NaN, error inf) of the
    calibration: its case, true SNR, confidence (NaN: not placed) and timing error."""

    case: np.ndarray
    snr_db: np.ndarray
    confidence: np.ndarray
    error_s: np.ndarray
    delay_s: dict
    threshold: float
    tolerance_s: float = TOLERANCE_S


def choose_threshold(confidence, error_s, tolerance_s: float = TOLERANCE_S, share: float = SHARE,
                     grid=GRID) -> float:
    """The lowest confidence on ``grid`` above which at least ``share`` of the detections (NaN: an
    impact not placed, left out) lie within ``tolerance_s`` (1.0 if none does)."""
    c, err = np.asarray(confidence, float), np.asarray(error_s, float)
    placed = np.isfinite(c)
    c, err = c[placed], err[placed]
    for g in grid:
        kept = c >= g
        if kept.any() and np.mean(err[kept] <= tolerance_s) >= share:
            return float(g)
    return 1.0


def _errors(imp, times, snr, lossy: bool):
    """Timing error [s] (inf: not placed) and confidence (NaN) of each true impact: the nearest
    detection within 1.5 ms after the constant delay (a lossy codec's: the loud impacts' median);
    and the confidences of the detections that are no true impact's."""
    delay = 0.0
    if lossy and len(imp):  # the shift of the first detections that lines most of them up with the truth
        shifts = (imp.times[:3, None] - times[None, :3]).ravel()
        hits = [np.sum(np.min(np.abs(imp.times[:, None] - times - d), axis=1) <= 1.5e-3) for d in shifts]
        d = shifts[int(np.argmax(hits))]
        near = np.array([imp.times[np.argmin(np.abs(imp.times - d - t))] - t for t in times])
        loud = (snr >= 20) & (np.abs(near - d) <= 1.5e-3)
        delay = float(np.median(near[loud])) if loud.any() else d
    err, conf, used = np.full(times.size, np.inf), np.full(times.size, np.nan), np.zeros(len(imp), bool)
    for i, t in enumerate(times):
        j = int(np.argmin(np.abs(imp.times - delay - t))) if len(imp) else -1
        if j >= 0 and abs(imp.times[j] - delay - t) <= 1.5e-3:
            err[i], conf[i], used[j] = imp.times[j] - t, imp.confidence[j], True
    return err, conf, imp.confidence[~used]


def calibrate(cases=CASES, seed: int = 0, repeats: int = REPEATS) -> Calibration:
    """Run the detector, with no confidence threshold, on every case; see the module docstring.

    Parameters
    ----------
    cases : sequence of tuple
        As :data:`CASES`.
    seed : int
        Of the first case (the others count up from it).
    repeats : int
        How many recordings of each case (seeds ``len(cases)`` apart).

    Returns
    -------
    Calibration
        Per true impact, then per detection that is none (``snr_db`` NaN, ``error_s`` inf):
        ``case``, ``snr_db``, ``confidence`` (NaN: not placed), ``error_s``; and ``delay_s`` by
        case, the chosen ``threshold`` and ``tolerance_s`` ("timed well").
    """
    from . import analysis, detection

    seed, repeats = require_int("seed", seed, lo=0), require_int("repeats", repeats, 1, 100)
    settings = detection.DetectorSettings(min_confidence=0.0)
    rows, delays = [], {}
    for k, (label, sr, how, clip, hum) in enumerate(list(cases) * repeats):
        x, times, snr = fading_bounce(sr, seed=seed + k, clip=clip, hum=hum)
        raw, suffix = encode(x, sr, how)
        imp = analysis.analyze(raw, name=f"calibration.{suffix}", settings=settings).impacts
        err, conf, extra = _errors(imp, times, snr, how in ENCODERS)
        delay = float(np.median(err[(snr >= 20) & np.isfinite(err)])) if how in ENCODERS else 0.0
        delays.setdefault(label, delay)
        rows.append((np.full(times.size + extra.size, label), np.r_[snr, np.full(extra.size, np.nan)],
                     np.r_[conf, extra], np.r_[np.abs(err - delay), np.full(extra.size, np.inf)]))
    case, snr, conf, err = (np.concatenate(c) for c in zip(*rows, strict=True))
    return Calibration(case, snr, conf, err, delays, choose_threshold(conf, err))

