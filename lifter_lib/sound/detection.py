"""Finding impacts in a microphone signal, to a fraction of a sample period (Section 2.1, Fig. 2).

Band energy (300 Hz - 12 kHz) per 0.5 ms frame over an adaptive noise floor gives the loud
candidates (a jump of ``jump_db``), its 4 ms sums over the noise's spread the faint ones; the
loudest wins and holds off the next ``hold_off_s``. An Akaike picker places the onset, on the first
difference for a loud burst (to a fraction of a sample), on the band-passed signal for a faint one;
its SNR gives a confidence, and onsets below ``min_confidence`` are only :attr:`Impacts.weak_times`.
A faint burst (under 12 dB) is timed where the template below matches it best, if within 1.5 ms.
After the last impact of a run whose intervals shrink like a bounce's (and again after those found),
the next is looked for where it is due, t_k + r (t_k - t_(k-1)): the best match of the run's latest
clear impact (its band-passed first 4 ms) within :data:`PREDICT_WINDOW` of it counts if it stands
:data:`MATCH_Z` spreads out (its SNR: the match's) and, below one spread more or if that impact was
clipped, the picker places an onset within 1 ms of it. From five times on, the line log T(k) through
the run (Section 2.1) says when to within w (:func:`_next_due`): a match below one spread more away from
there is none, and one in there needs no picker where it stands sqrt(DUE_Z^2 - 2 ln(W / w)) spreads
out (W: the window's half-width): the largest of N lags of noise grows as sqrt(2 ln N), so a window
ten times narrower holds a false match as often at a bar lowered by 2 ln 10 in z^2 (:data:`DUE_Z`).
Only where the sound is on (:func:`sound_span`: not a codec's priming or padding) is an impact looked for.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import require, require_finite, require_positive
from .loading import QUANTUM, Recording
from .restitution import RUN_HOLD_OFFS

#: the default confidence threshold: from the calibration, see bench/detection.py
#: (``calibrate().threshold``; 0: of every detection, false ones counted as misses, at least 95 %
#: lie within 0.5 ms of a true impact)
MIN_CONFIDENCE = 0.0
#: a faint burst's 4 ms of energy stands this many spreads of the noise's above it per dB of
#: ``threshold_db`` (8 at 12 dB: a codec's or an ADPCM file's own noise reaches 6.5; an impact
#: 10 dB over white noise about 13 at 48 kHz), and ``jump_db`` / 2 above the 4 ms before it
FAINT_Z = 8.0 / 12.0
#: the band [Hz] in which an onset is timed and its SNR measured: where a ball's impact rings
#: (a plate's or table's first modes) and a room's hum and hiss mostly do not
ONSET_BAND_HZ = (600.0, 6000.0)
#: a burst whose first difference stands this far out of the noise's [dB] is timed on it
SHARP_DB = 18.0
#: a due bounce is looked for within this share of its predicted interval (and 2 ms) of where it is due
PREDICT_WINDOW = 0.1
#: ... and counts where its match with the template stands this many of the match's spreads in noise out
#: (4.5: in the few hundred independent lags of a window, noise reaches it about once in a thousand
#: windows; below 5.5 the onset picker must also agree within 1 ms: the match's own onset is the better)
MATCH_Z = 4.5
#: the narrowest window [s] a run's line puts a due bounce in, and the bar (spreads of the match away from
#: its own 8 ms) at the full window that falls as it narrows: in 34,000 searches in the noise of every case
#: of the calibration a noise match counts 5 times in 10,000 with the run's times exact (8 without the line),
#: 8 in 10,000 with 0.3 ms of error in them (8 without)
DUE_MIN_S, DUE_Z = 0.0003, 4.8
#: a lossy codec smears the step where the sound starts or stops (after its priming samples, into
#: its padding) over its transform window: no impact is timed within this many samples of either
CODEC_SETTLE = 2048


@dataclass(frozen=True)
class DetectorSettings:
    """Settings of :func:`detect_impacts` (the steps of the module docstring); defaults suit phones.

    Parameters
    ----------
    band_low_hz, band_high_hz : float
        Band of the energy envelope [Hz] (the high edge is taken as at most 0.45 fs).
    frame_s : float
        Hop and length of the envelope's frames [s], at most 10 ms.
    noise_window_s : float
        Blocks over which the noise floor is tracked [s], at most 600 s.
    noise_quantile : float
        Quantile of the envelope taken as the floor in each block, in (0, 1).
    threshold_db, jump_db, relative_db : float
        A candidate exceeds the local noise floor by ``threshold_db``, the energy of the few ms
        before it by ``jump_db``, and is within ``relative_db`` (<= 0) of the loudest frame [dB].
    hold_off_s : float
        After an impact nothing counts for this long [s], at most 10 s.
    pre_s, post_s : float
        How far before and after the candidate frame the onset is looked for [s], at most 0.1 s.
    start_guard_s : float
        No impact within this of the start of the sound [s], in [0, 1].
    min_confidence : float
        Impacts below this confidence are not reported, in [0, 1]; the default :data:`MIN_CONFIDENCE`
        is the calibrated threshold of :func:`~lifter_lib.sound.calibrate`.

    Raises
    ------
    LifterError
        When a setting is not a finite number or outside its range.
    """

    band_low_hz: float = 300.0
    band_high_hz: float = 12_000.0
    frame_s: float = 0.0005
    noise_window_s: float = 0.5
    noise_quantile: float = 0.2
    threshold_db: float = 12.0
    jump_db: float = 9.0
    relative_db: float = -45.0
    hold_off_s: float = 0.025
    pre_s: float = 0.006
    post_s: float = 0.002
    start_guard_s: float = 0.010
    min_confidence: float = MIN_CONFIDENCE

    def __post_init__(self):
        for name in ("band_low_hz", "band_high_hz", "frame_s", "noise_window_s", "hold_off_s",
                     "pre_s", "post_s"):
            object.__setattr__(self, name, require_positive(f"DetectorSettings.{name}", getattr(self, name)))
        for name in ("threshold_db", "jump_db", "relative_db", "start_guard_s", "min_confidence"):
            object.__setattr__(self, name, require_finite(f"DetectorSettings.{name}", getattr(self, name)))
        q = require_finite("DetectorSettings.noise_quantile", self.noise_quantile)
        require(0 < q < 1, f"DetectorSettings.noise_quantile must be in (0, 1), got {q}")
        require(self.band_low_hz < self.band_high_hz,
                f"DetectorSettings: band_low_hz ({self.band_low_hz:g}) must be below band_high_hz ({self.band_high_hz:g})")
        require(self.relative_db <= 0, f"DetectorSettings.relative_db must be <= 0 dB, got {self.relative_db:g}")
        require(self.frame_s <= 0.01, f"DetectorSettings.frame_s must be <= 10 ms, got {self.frame_s * 1000:g} ms")
        require(self.hold_off_s <= 10, f"DetectorSettings.hold_off_s must be <= 10 s, got {self.hold_off_s:g}")
        require(self.noise_window_s <= 600, f"DetectorSettings.noise_window_s must be <= 600 s, got {self.noise_window_s:g}")
        require(self.pre_s <= 0.1 and self.post_s <= 0.1, "DetectorSettings.pre_s and post_s must be <= 0.1 s")
        require(0 <= self.start_guard_s <= 1, f"DetectorSettings.start_guard_s must be in [0, 1] s, got {self.start_guard_s:g}")
        require(0 <= self.min_confidence <= 1,
                f"DetectorSettings.min_confidence must be in [0, 1], got {self.min_confidence:g}")


@dataclass(frozen=True)
class Impacts:
    """Detected impacts: the collision times that the peaks of Fig. 2 mark."""

    times: np.ndarray
    amplitudes: np.ndarray
    confidence: np.ndarray
    snr_db: np.ndarray
    sample_rate: int
    method: str = "onset"
    weak_times: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __len__(self) -> int:
        return int(self.times.size)

    @property
    def intervals(self) -> np.ndarray:
        """The intervals T(k) = t(k+1) - t(k) between successive impacts [s] (Fig. 2)."""
        return np.diff(self.times)


@dataclass(frozen=True)
class Envelope:
    """The band-limited energy envelope the candidates are found on (for plots)."""

    energy: np.ndarray
    floor: np.ndarray
    threshold: np.ndarray
    frame_s: float

    @property
    def times(self) -> np.ndarray:
        """Time of every frame's centre [s] (computed: an hour of frames is 29 MB)."""
        return (np.arange(self.energy.size) + 0.5) * self.frame_s


@functools.lru_cache
def _band_sos(sample_rate: float, low_hz: float, high_hz: float):
    """Second-order sections of the detector's Butterworth band-pass (high edge <= 0.45 fs)."""
    from scipy import signal as sps  # here, not at the top: scipy.signal takes 0.5 s to import
    high = min(high_hz, 0.45 * sample_rate)
    require(1e-6 * sample_rate <= low_hz < high, f"band_low_hz-band_high_hz {low_hz:g}-{high_hz:g} Hz does not fit a "
                                                f"{sample_rate:g} Hz recording (the low edge is 1e-6 fs or more)")
    return sps.butter(2, [low_hz, high], btype="bandpass", fs=sample_rate, output="sos")


def _frame_hop(settings: DetectorSettings, sample_rate: int) -> int:
    """Samples per envelope frame."""
    return max(1, int(round(settings.frame_s * sample_rate)))


class EnvelopeBuilder:
    """Band energy per frame for every channel, fed block by block (exactly as in one piece)."""

    def __init__(self, sample_rate: int, n_channels: int, settings: DetectorSettings, frames: int | None = None):
        self.sos = _band_sos(sample_rate, settings.band_low_hz, settings.band_high_hz)
        self.hop = _frame_hop(settings, sample_rate)
        self.n_channels, self.n = n_channels, 0
        self.zi = None
        self.rest = np.zeros((0, n_channels))
        # the energy is written into one float32 array (half the memory; the candidates need no
        # more digits), sized from the expected length (``frames`` samples) and grown if need be
        self.buf = np.empty((max(16, (frames or 0) // self.hop + 2), n_channels), dtype=np.float32)
        self.m = 0
        self.first = None
        self.quiet_lead = np.zeros(n_channels, dtype=np.int64)
        self.settled = np.zeros(n_channels, dtype=bool)

    def add(self, block: np.ndarray) -> None:
        """Feed the next block (float64, ``(n, channels)``)."""
        if block.shape[0] == 0:
            return
        from scipy import signal as sps  # here, not at the top: scipy.signal takes 0.5 s to import
        if self.zi is None:  # one 4th-order section: a fifth faster than two biquads, the same to 1e-13
            self.first = block[0].copy()
            self.ba = sps.sos2tf(self.sos)
            self.zi = sps.lfilter_zi(*self.ba)[:, None] * self.first[None, :]
        for c in np.flatnonzero(~self.settled):
            moved = np.flatnonzero(block[:, c] != self.first[c])
            if moved.size:
                self.quiet_lead[c] = self.n + moved[0]
                self.settled[c] = True
            else:
                self.quiet_lead[c] = self.n + block.shape[0]
        if self.n_channels == 1:  # one channel: a 1-D filter is faster
            y, zi = sps.lfilter(*self.ba, block[:, 0], zi=self.zi[:, 0])
            y, self.zi = y[:, None], zi[:, None]
        else:
            y, self.zi = sps.lfilter(*self.ba, block, axis=0, zi=self.zi)
        y2 = np.concatenate([self.rest, y]) if self.rest.size else y
        m = y2.shape[0] // self.hop
        if m:
            if self.m + m > self.buf.shape[0]:
                grown = np.empty((max(2 * self.buf.shape[0], self.m + m), self.n_channels), self.buf.dtype)
                grown[: self.m] = self.buf[: self.m]
                self.buf = grown
            f = y2[: m * self.hop].reshape(m, self.hop, self.n_channels)
            self.buf[self.m: self.m + m] = np.einsum("ijk,ijk->ik", f, f) / self.hop  # mean square, one pass
            self.m += m
        self.rest = y2[m * self.hop:]
        self.n += block.shape[0]

    def energy(self) -> np.ndarray:
        """Energy per frame, shape ``(frames, channels)``."""
        return self.buf[: self.m]


def envelope_from_energy(e: np.ndarray, sample_rate: int, subtype: str, settings: DetectorSettings) -> Envelope:
    """Noise floor and threshold for the energy per frame ``e`` of one channel."""
    hop = _frame_hop(settings, sample_rate)
    require(e.size >= 4, f"the recording is too short for a {settings.frame_s * 1000:g} ms envelope")
    blk = min(e.size, max(4, int(round(settings.noise_window_s / (hop / sample_rate)))))
    nb = max(1, e.size // blk)
    q = np.quantile(e[: nb * blk].reshape(nb, blk), settings.noise_quantile, axis=1)
    centres = (np.arange(nb) + 0.5) * blk
    # float32 and in place: the floor varies slowly, and an hour of envelope is 29 MB an array
    floor = np.empty(e.size, dtype=np.float32)
    for i in range(0, e.size, 1 << 20):
        floor[i: i + (1 << 20)] = np.interp(np.arange(i, min(e.size, i + (1 << 20))), centres, q)
    np.maximum(floor, 1e-14 + 1e-9 * e.max(), out=floor)
    # never below the quantisation noise of the encoding (8-bit files have flat stretches)
    np.maximum(floor, QUANTUM.get(subtype, 0.0) ** 2 / 12, out=floor)
    # a block that is mostly impacts (short recordings) must not raise the floor: cap at the median
    np.minimum(floor, np.median(e) + 1e-14, out=floor)
    thr = floor * np.float32(np.power(10.0, settings.threshold_db / 10))
    np.maximum(thr, e.max() * 10 ** (settings.relative_db / 10), out=thr)
    return Envelope(e, floor, thr, hop / sample_rate)


def envelope(rec: Recording, settings: DetectorSettings = DetectorSettings()) -> Envelope:
    """Band-limited energy per frame of ``rec``, its noise floor and the detection threshold."""
    rec = _as_recording(rec)
    settings = as_settings(settings)
    b = EnvelopeBuilder(rec.sample_rate, 1, settings, rec.samples.size)
    b.add(rec.samples[:, None])
    return envelope_from_energy(b.energy()[:, 0], rec.sample_rate, rec.subtype, settings)


def _as_recording(rec) -> Recording:
    """``rec`` if it is a :class:`Recording`, else a :class:`LifterError`."""
    require(isinstance(rec, Recording), f"rec must be a Recording (from load_recording), got {type(rec).__name__}")
    return rec


def as_settings(settings) -> DetectorSettings:
    """``settings`` if it is a :class:`DetectorSettings`, else a :class:`LifterError`."""
    require(isinstance(settings, DetectorSettings), f"settings must be a DetectorSettings, got {type(settings).__name__}")
    return settings


# ----- candidates --------------------------------------------------------------------------------
def _energy_before(c: np.ndarray, floor: np.ndarray, nb: int, gap: int) -> np.ndarray:
    """Mean energy of the frames ``gap`` to ``gap + nb`` before each frame (the floor where there
    are none), from the energy's cumulative sum ``c`` (0 first); slices, few temporaries."""
    out, n = floor.astype(float), c.size - 1
    full = gap + nb  # frames from here on have the whole window
    if n > full:
        np.subtract(c[nb: n - gap], c[: n - full], out=out[full:])
        out[full:] /= nb
    for i in range(gap + 1, min(full, n)):  # partial windows at the start
        out[i] = c[i - gap] / (i - gap)
    return out


def _faint_frames(c: np.ndarray, nl: int, blk: int, z: float, jump: float) -> np.ndarray:
    """Frames whose energy over the next ``nl`` frames (4 ms; ``c`` its cumulative sum) stands ``z``
    spreads above the noise's and ``jump`` times the 4 ms before it. The noise's mean and spread
    per block of ``blk`` frames from the 10 % and 30 % quantiles (a normal's spread: their gap / 0.757)."""
    n = c.size - nl
    out = np.zeros(c.size - 1, bool)
    for i in range(0, n, 64 * blk):  # 64 blocks at a time: few temporaries for an hour of frames
        j = min(n, i + 64 * blk)
        el = (c[i + nl: j + nl] - c[i:j]) / nl
        nb = max(1, el.size // blk)
        q10, q30 = np.quantile(el[: nb * blk].reshape(nb, -1), [0.1, 0.3], axis=1)
        sg = np.maximum(q30 - q10, 1e-30) / 0.757
        per = np.r_[np.full(nb - 1, blk), el.size - (nb - 1) * blk]  # frames of each block (the last: the rest)
        mu, sg = np.repeat(q30 + 0.524 * sg, per), np.repeat(sg, per)
        before = mu.copy()
        k0 = max(i, nl + 2)
        np.maximum(mu[k0 - i:], (c[k0 - 2: j - 2] - c[k0 - nl - 2: j - nl - 2]) / nl, out=before[k0 - i:])
        out[i:j] = (el > before + z * sg) & (el > jump * before)
    return out


def sound_span(env: Envelope, sample_rate: int, settings: DetectorSettings, quiet_lead: int = 0,
               lossy: bool = False) -> tuple[int, int]:
    """Frames ``[first, stop)`` in which impacts are looked for. The sound comes on at the first frame
    within 0.1 s of the ``quiet_lead`` that reaches 0.3 of the noise floor (a codec's priming samples
    or a recorder starting are far quieter: four ms of real noise are never 5 dB under it) and stops
    after the last such frame (an encoder's padding); the guard inside both ends is ``start_guard_s``
    and, for a lossy codec, :data:`CODEC_SETTLE` samples."""
    hop = _frame_hop(settings, sample_rate)
    n = int(np.ceil((0.1 * sample_rate + CODEC_SETTLE * lossy) / hop))
    q = min(quiet_lead // hop, env.energy.size - 1)
    head = env.energy[q: q + n] >= 0.3 * env.floor[q: q + n]
    tail = env.energy[-n:] >= 0.3 * env.floor[-n:]
    on = q + int(np.argmax(head)) if head.any() else q
    off = env.energy.size - (int(np.argmax(tail[::-1])) if tail.any() else 0)
    guard = int(np.ceil(max(settings.start_guard_s * sample_rate, CODEC_SETTLE * lossy) / hop))
    return on + guard, off - guard


def candidate_frames(env: Envelope, sample_rate: int, settings: DetectorSettings, span=(0, None),
                     lossy: bool = False) -> np.ndarray:
    """First frames of the accepted candidate bursts (in ``span``, from :func:`sound_span`, after the
    hold-off; a lossy codec's pre-echo, up to a hold-off before a louder burst, is none): a loud one's
    0.5 ms frame over the floor and the 4 ms before it, or a faint one's 4 ms (:func:`_faint_frames`)."""
    hop = _frame_hop(settings, sample_rate)
    dt = hop / sample_rate
    first, stop = span
    e = env.energy
    nl = max(2, int(round(0.004 / dt)))
    c, step = np.zeros(e.size + 1), 1 << 18
    for i in range(0, e.size, step):  # in chunks, each on from the sum so far: the same sums, no float64 copy of e
        np.cumsum(np.concatenate([c[i: i + 1], e[i: i + step]]), out=c[i: i + step + 1])
    faint = _faint_frames(c, nl, max(4, int(round(settings.noise_window_s / dt))), FAINT_Z * settings.threshold_db,
                          np.power(10.0, settings.jump_db / 20))
    # Early in the sound, a burst out of a stretch well below the noise floor is its start-up, not an
    # impact (only in its first 0.1 s, so that a recording with a noise gate keeps its later impacts)
    n_early = int(np.ceil(first + 0.1 / dt))
    cand = np.empty(e.size, bool)
    for i in range(0, e.size, step):  # in chunks of frames: no whole-file float64 array of levels
        j, lo = min(e.size, i + step), max(0, i - nl - 2)  # (from ``lo``: the 4 ms before frame i)
        raw = _energy_before(c[lo: j + 1], env.floor[lo: j], nl, 2)[i - lo:]
        early_ok = raw[: max(0, n_early - i)] >= 0.3 * env.floor[i: min(n_early, j)]
        np.maximum(raw, env.floor[i: j], out=raw)
        raw *= np.power(10.0, settings.jump_db / 10)  # now the level a sudden rise must exceed
        np.maximum(raw, env.threshold[i: j], out=raw)  # ... and the threshold: this frame or the next must exceed both
        nxt = e[i + 1: j + 1]
        cand[i: j] = e[i: j] > raw
        cand[i: i + nxt.size] |= nxt > raw[: nxt.size]
        cand[i: i + early_ok.size] &= early_ok
    del c, raw
    faint[:n_early] = False  # a faint burst in a file's first 0.1 s: its start-up, not a bounce
    cand[stop:] = faint[stop:] = False
    hold = settings.hold_off_s / dt
    blocked = np.zeros(e.size + 1, bool)
    accepted: list[int] = []
    span = max(1, int(round(0.003 / dt)))
    before = hold if lossy else 0.2 * hold
    _accept(cand, first, e, span, False, hold, before, blocked, accepted)
    _accept(faint, first, e, nl, True, hold, before, blocked, accepted)  # a faint one: at its loudest frame
    return np.sort(np.array(accepted, dtype=np.int64))


def _accept(cand, guard, e, ext, at_peak: bool, hold, before, blocked, accepted) -> None:
    """Runs of ``cand`` from frame ``guard`` on, loudest (in ``e``, over the run and ``ext`` frames on)
    first, each blocking ``hold`` frames after it and ``before`` before it (a pre-echo is not a
    bounce); appends to ``accepted`` their first frames, or (``at_peak``) their loudest."""
    edges = np.flatnonzero(np.diff(np.concatenate([[False], cand, [False]]).view(np.int8)))  # (int8, not int64)
    starts, stops = edges[::2], np.minimum(edges[1::2] - 1 + ext, e.size)
    keep = starts >= guard
    starts, stops = starts[keep], stops[keep]
    if starts.size == 0:
        return
    strength = np.maximum.reduceat(e, np.minimum(np.column_stack([starts, stops]).ravel(), e.size - 1))[::2]
    strength[stops == e.size] = np.maximum(strength[stops == e.size], e[-1])  # (no copy of e to pad it)
    frames = starts
    if at_peak:  # the first frame of each run's window [start, stop) at its strength: all windows end to end
        n = stops - starts
        idx = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n - starts, n)
        hit = np.flatnonzero(e[idx] == np.repeat(strength, n))
        frames = idx[hit[np.r_[True, np.diff(np.searchsorted(np.cumsum(n), hit, side="right")) > 0]]]
    order = np.argsort(-strength, kind="stable")
    after_n, before_n = int(np.ceil(hold)), int(np.ceil(before))
    for f in frames[order].tolist():  # (Python ints: a loop over every run)
        if not blocked[f]:
            accepted.append(f)
            blocked[max(0, f - before_n + 1): f + after_n] = True


def refine_windows(frames: np.ndarray, hop: int, sample_rate: int, settings: DetectorSettings, n: int):
    """Sample ranges ``(a, b)`` the onset refinement of each candidate frame needs."""
    pre = int(round(settings.pre_s * sample_rate))
    post = int(round(settings.post_s * sample_rate)) + int(0.003 * sample_rate) + 2
    return [(max(0, int(f) * hop - pre), min(n, int(f) * hop + hop + post)) for f in frames]


# ----- onsets --------------------------------------------------------------------------------------
def _pick(d: np.ndarray, rel: np.ndarray, hop: int, sr: int, var_floor: float, clipped_rule: bool):
    """Onset ``k`` (fractional index into each row of ``d``) of the burst near ``rel`` where the
    variance rises (Akaike picker on the row up to 3 samples past its peak, k >= rel - 2 ms), the
    noise rms before it, and which rows have one."""
    m, n = d.shape
    K, rows, ad = np.arange(n), np.arange(m), np.abs(d)
    top = np.argmax(np.where(K >= np.maximum(0, rel - hop)[:, None], ad, -1.0), axis=1)
    end = np.minimum(top + 3, n)  # the row's length for the picker
    k0 = np.maximum(2, rel - int(round(0.002 * sr)))
    ok = (rel - hop < n) & (end >= 8) & (k0 < end - 2)
    lo = int(max(1, k0.min()))  # no k below this is tried in any row
    w = min(n, max(int(end.max()), lo + 2))  # ... and nothing from the rows' last end on is looked at
    d, ad, K = d[:, :w], ad[:, :w], K[:w]
    c1, c2 = np.cumsum(d, axis=1), np.cumsum(d * d, axis=1)
    kk, a1, a2 = K[lo:], c1[:, lo - 1:-1], c2[:, lo - 1:-1]
    n2 = np.maximum(end[:, None] - kk, 1)
    valid = (kk >= k0[:, None]) & (kk <= end[:, None] - 3)
    v1 = a2 / kk - (a1 / kk) ** 2
    v2 = (c2[rows, end - 1][:, None] - a2) / n2 - ((c1[rows, end - 1][:, None] - a1) / n2) ** 2
    tiny = np.maximum(1e-30 + 1e-12 * np.where(valid, v2, -np.inf).max(axis=1, initial=-np.inf), var_floor)[:, None]
    aic = kk * np.log(np.maximum(v1, tiny)) + n2 * np.log(np.maximum(v2, tiny))
    aic[~valid | (v2 <= v1)] = np.inf
    j = np.argmin(aic, axis=1)
    ok &= np.isfinite(aic[rows, j])
    a, b, c = (aic[rows, np.clip(j + s, 0, kk.size - 1)] for s in (-1, 0, 1))
    with np.errstate(invalid="ignore", divide="ignore"):
        den = np.where(np.isfinite(a) & np.isfinite(c) & (j > 0), a - 2 * b + c, 0.0)
        k = kk[j] + np.where(den > 0, np.clip(0.5 * (a - c) / np.where(den > 0, den, 1.0), -0.5, 0.5), 0.0)
    ki = k.astype(int)
    nn = ki - max(1, int(round(0.0002 * sr)))  # the noise before the onset
    ok &= nn >= max(1, int(round(0.001 * sr)))  # enough to say how clearly the burst stands out
    nrms = np.maximum(np.sqrt(np.maximum(c2[rows, np.maximum(nn, 1) - 1], 0) / np.maximum(nn, 1)),
                      max(math.sqrt(var_floor), 1e-15))
    if clipped_rule:  # a clipped burst steps, then rails: its first sample 5 sigma out, if clearly earlier
        out = (K >= np.maximum(2, ki - int(round(0.001 * sr)))[:, None]) & (K <= ki[:, None]) & (ad > 5 * nrms[:, None])
        first = np.argmax(out, axis=1)
        k = np.where(out.any(axis=1) & (first < k - 0.0001 * sr), first, k)
    return ok, k, nrms


def _after_max(x: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Largest |x| of each row from index ``int(k)`` on."""
    return np.where(np.arange(x.shape[1]) >= k.astype(int)[:, None], np.abs(x), 0.0).max(axis=1)


def _refine_rows(w: np.ndarray, y: np.ndarray, rel: np.ndarray, hop: int, sr: int, var_floor: float):
    """Onsets (fractional index into each row), peak amplitudes and SNRs [dB] (in :data:`ONSET_BAND_HZ`)
    of the bursts near ``rel`` in the rows ``w`` (band-passed: ``y``), and which rows have one: a loud
    one timed on the first difference (sharpest), a fainter one on ``y`` (the difference loses some
    10 dB of a 1 kHz mode to hiss)."""
    d = np.diff(w, axis=1)
    sm, n = max(1, int(round(sr / 24_000))), d.shape[1]
    if sm > 1:  # above 24 kHz, a short symmetric average keeps the band below ~12 kHz
        p, s = np.pad(d, ((0, 0), (sm - 1, sm))), (sm - 1) // 2
        d = sum(p[:, s + t: s + t + n] for t in range(sm)) / sm
    ok, k, nrms = _pick(d, rel, hop, sr, var_floor, True)
    sharp = ok & (20 * np.log10(np.maximum(_after_max(d, np.where(ok, k, 0)), 1e-15) / nrms) >= SHARP_DB)
    k = np.where(sharp, k + 1.0, 0.0)
    if not sharp.all():
        ok2, k2, _ = _pick(y[~sharp], rel[~sharp], hop, sr, 0.0, False)
        ok[~sharp], k[~sharp] = ok2, k2
    k = np.where(ok, k, 2.0)
    ki, rows, m03 = k.astype(int), np.arange(w.shape[0]), int(0.003 * sr)
    nn = np.maximum(1, ki - max(1, int(round(0.0002 * sr))))
    yn = y[:, : nn.max()]  # (no column past the last one needed)
    y2 = np.cumsum(yn * yn, axis=1)[rows, nn - 1] / nn
    snr = 20 * np.log10(np.maximum(_after_max(y, k), 1e-15) / np.maximum(np.sqrt(y2), 1e-15))
    K = np.arange(w.shape[1])
    mean = np.cumsum(w[:, : ki.max() + 1], axis=1)[rows, ki] / (ki + 1)
    near = (K >= ki[:, None]) & (K < ki[:, None] + m03)
    peak = np.where(near, np.abs(w - mean[:, None]), 0.0).max(axis=1)
    return ok & (w.shape[1] >= 16), k, peak, snr


def _confidence(snr_db: float) -> float:
    """Confidence of an onset from its SNR [dB]: 0 at 6 dB, 1 at 30 dB, linear between."""
    return min(1.0, max(0.0, (float(snr_db) - 6.0) / 24.0))


def _vertex(mf: np.ndarray, j: int) -> float:
    """Where [samples from ``j``] the parabola through ``mf[j - 1: j + 2]`` peaks (0 if it does not)."""
    den = mf[j - 1] - 2 * mf[j] + mf[j + 1]
    return 0.5 * (mf[j - 1] - mf[j + 1]) / den if den < 0 else 0.0


def _next_due(run, half: float) -> tuple[float, float]:
    """When the bounce after ``run`` (five times [s] or more) is due, and how closely [s]: the next point of
    the line log T(k) through its last 4 to 6 intervals (Section 2.1), within 3 sigma of that prediction
    (at least :data:`DUE_MIN_S`, at most ``half``)."""
    T = np.diff(run[-7:])
    k = np.arange(T.size) - (T.size - 1) / 2
    b, c = np.polyfit(k, np.log(T), 1)
    res = np.log(T) - b * k - c
    kn = (T.size + 1) / 2
    due = math.exp(b * kn + c)
    w = 3 * due * math.sqrt(res @ res / (T.size - 2) * (1 + 1 / T.size + kn * kn / (k @ k)))
    return run[-1] + due, min(half, max(DUE_MIN_S, w))


class OnsetRefiner:
    """Refines candidate frames into onsets, in order, keeping only a few numbers per impact (its
    time, amplitude, confidence and SNR), never the audio around it."""

    def __init__(self, sample_rate: int, subtype: str, settings: DetectorSettings, quiet_lead: int = 0,
                 method: str = "onset", stop: float = math.inf):
        self.sr, self.settings, self.method, self.stop = sample_rate, settings, method, stop
        self.hop = _frame_hop(settings, sample_rate)
        self.var_floor = QUANTUM.get(subtype, 0.0) ** 2 / 6 / 64  # 1/64 of a difference of two roundings
        self.sos = _band_sos(sample_rate, *ONSET_BAND_HZ)
        self.rows: list[tuple] = []
        self.weak: list[float] = []
        self.prev_end = quiet_lead
        self.template, self.best = None, -math.inf

    def add(self, frames: np.ndarray, starts: np.ndarray, w: np.ndarray) -> None:
        """The candidates at ``frames`` (in order), each with a row of ``w``: the samples from
        ``starts`` on around it. An onset must come after the previous one."""
        from scipy import signal as sps  # here, not at the top: scipy.signal takes 0.5 s to import
        y = sps.sosfilt(self.sos, w - w[:, :1], axis=1)
        rel = np.asarray(frames) * self.hop - starts
        got = _refine_rows(w, y, rel, self.hop, self.sr, self.var_floor)
        top, bottom = w.max(axis=1)[:, None], w.min(axis=1)[:, None]  # (for the template, of every row at once)
        rails = np.count_nonzero(w == top, axis=1) + np.count_nonzero(w == bottom, axis=1) > 2  # clipped
        got = [g.tolist() for g in (*got, rails)]  # Python numbers: the loop below is over rows
        for i, (f, a) in enumerate(zip(np.asarray(frames).tolist(), np.asarray(starts).tolist(), strict=True)):
            ok, k, peak, snr, clipped = (g[i] for g in got)
            cut = self.prev_end - a
            if cut > 0:  # the window reaches back before the previous onset: it starts after it
                ok, k, peak, snr = (g[0] for g in _refine_rows(w[i:i + 1, cut:], y[i:i + 1, cut:], rel[i:i + 1] - cut,
                                                               self.hop, self.sr, self.var_floor))
                k += cut
            if not ok or _confidence(snr) < self.settings.min_confidence:
                self.weak.append((a + k if ok else int(f) * self.hop + self.hop / 2) / self.sr)
                continue
            if snr < 12 and self.template is not None and not self.template[3]:  # faint: the picker strays
                k = self._by_match(y[i], k)
            self.rows.append(((a + k) / self.sr, peak, _confidence(snr), snr))
            self.prev_end = int(a + k) + 1
            n = int(round(0.004 * self.sr))
            self.best = max(self.best, snr)  # the latest clear impact (20 dB; until one is, the clearest from 12 dB):
            if snr >= max(12, min(20, self.best)) and int(k) + n <= y.shape[1]:  # the template of faint ones
                self.template = (y[i, int(k): int(k) + n].copy(), k - int(k), peak, clipped)

    def _by_match(self, y: np.ndarray, k: float) -> float:
        """A faint burst's onset ``k`` (into its band-passed row ``y``) where the template matches it best,
        if that is within 1.5 ms (the picker strays by a ms and more below 12 dB; the match does not)."""
        tm, frac = self.template[:2]
        mf = np.correlate(y, tm, "valid")
        j = int(np.argmax(mf))
        if not 0 < j < mf.size - 1 or abs(j + frac - k) > 0.0015 * self.sr:
            return k
        return j + frac + _vertex(mf, j)

    def due(self):
        """For every run of shrinking intervals whose next bounce was not found: the sample range
        ``(a, z)`` after its last impact in which its next bounces are due, and the run's last times
        (three to seven)."""
        t = sorted(float(r[0]) for r in self.rows)  # Python floats: a loop over every impact
        for i in range(2, len(t)) if self.template is not None else ():
            r = (t[i] - t[i - 1]) / (t[i - 1] - t[i - 2])
            p = t[i] + r * (t[i] - t[i - 1]) * (1 + PREDICT_WINDOW) + 0.002
            if 0.3 <= r <= 0.98 and (i + 1 == len(t) or t[i + 1] > p):
                end = t[i] + min(3.0, (t[i] - t[i - 1]) * r / (1 - r) * 1.2 + 0.05)
                z = int(min(end, t[i + 1] - self.settings.hold_off_s if i + 1 < len(t) else end, self.stop) * self.sr)
                j = i - 2  # back along the run while its intervals shrink like a bounce's
                while j > max(0, i - 6) and 0.3 <= (t[j + 1] - t[j]) / (t[j] - t[j - 1]) <= 0.98:
                    j -= 1
                yield (int(t[i] * self.sr), z), np.array(t[j: i + 1])

    def extend(self, x: np.ndarray, a: int, run) -> None:
        """Add the bounces due after ``run`` (its last times [s]) found in ``x`` (samples from index ``a``)."""
        from scipy import signal as sps  # here, not at the top: scipy.signal takes 0.5 s to import
        tm, frac, peak, rails = self.template
        n, sr, run = tm.size, self.sr, list(run)
        r = (run[-1] - run[-2]) / (run[-2] - run[-3])
        while r * (run[-1] - run[-2]) >= RUN_HOLD_OFFS * self.settings.hold_off_s:  # (as a run's intervals)
            T = r * (run[-1] - run[-2])
            lo, hi = (int(round((run[-1] + T + s * (PREDICT_WINDOW * T + 0.002)) * sr)) - a for s in (-1, 1))
            s0 = lo - (hi - lo) - n
            if s0 < 0 or hi + 2 * n > x.size:
                return
            y = sps.sosfilt(self.sos, x[: hi + 2 * n] - x[0])  # only as far as needed: most runs end here
            mf = np.correlate(y[s0:], tm, "valid")
            j = int(np.argmax(mf))
            sg = 1.4826 * float(np.median(np.abs(mf))) + 1e-30
            if not lo - s0 <= j <= hi - s0:
                return
            onset = (a + s0 + j + frac + _vertex(mf, j)) / sr
            snr = 20 * math.log10(max(mf[j], 1e-30) / sg)
            half = (hi - lo) / 2 / sr
            due, w = _next_due(run, half) if len(run) >= 5 else (onset, half)
            if mf[j] < (MATCH_Z + 1) * sg and abs(onset - due) > w:
                return  # a faint match away from where the run's line puts the bounce
            # (its spread without the match's own 8 ms: a faint bounce's lifts the median by 0-30 %)
            z = mf[j] / (1.4826 * float(np.median(np.abs(np.r_[mf[: max(0, j - n)], mf[j + n:]]))) + 1e-30)
            if rails or mf[j] < (MATCH_Z + 1) * sg and not (w < half and z * z >= DUE_Z * DUE_Z - 2 * math.log(half / w)):
                w0 = int(onset * sr) - a - int(self.settings.pre_s * sr)  # the picker must agree within 1 ms
                seg = x[None, w0: w0 + int((self.settings.pre_s + self.settings.post_s + 0.003) * sr)]
                ok, k = _refine_rows(seg, sps.sosfilt(self.sos, seg - seg[:, :1]), np.array([int(onset * sr) - a - w0]),
                                     self.hop, sr, self.var_floor)[:2]
                if mf[j] < MATCH_Z * sg or not ok[0] or abs(a + w0 + k[0] - onset * sr) > 1e-3 * sr:
                    return
            if _confidence(snr) < self.settings.min_confidence:
                return
            self.rows.append((onset, peak * mf[j] / float(tm @ tm), _confidence(snr), snr))
            self.weak = [u for u in self.weak if abs(u - onset) > PREDICT_WINDOW * T + 0.002]
            run.append(onset)

    def impacts(self) -> Impacts:
        """Everything added so far."""
        arr = np.array(sorted(self.rows), dtype=float).reshape(-1, 4)
        return Impacts(arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy(), arr[:, 3].copy(), self.sr,
                       self.method, np.array(self.weak, dtype=float))
