"""The whole measurement: recording (or event list) in, impacts, e and heights out (Section 2.1).

:func:`analyze` is what the command line, the widgets and the chapter share. It reads a file in
blocks (the envelope of every channel is built block by block; only a few ms around each
candidate are read again), picks the channel whose impacts decay like a bouncing ball, and ends
in one of :data:`STATUSES`: ``"ok"`` (e with its interval and the heights), ``"few-impacts"``
(fewer than :data:`~lifter_lib.sound.restitution.MIN_RUN`) or ``"not-bouncing"`` (a click
train, a metronome, a plate that moves).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import LifterError, require
from ..output import _json_safe
from . import loading
from .detection import (
    DetectorSettings,
    Envelope,
    EnvelopeBuilder,
    Impacts,
    OnsetRefiner,
    _as_recording,
    as_settings,
    candidate_frames,
    envelope_from_energy,
    refine_windows,
    sound_span,
)
from .loading import (
    BLOCK,
    AudioSource,
    Recording,
    _checked_recording,
    check_duration,
    check_finite,
    constant_message,
    open_audio,
    resolve_channel,
)
from .phyphox import looks_like_phyphox, read_phyphox
from .restitution import (
    DEFAULT_HOLD_OFF_S,
    MIN_RUN,
    RUN_HOLD_OFFS,
    RUN_RATIOS,
    RUN_SPREAD,
    Restitution,
    bounce_problem,
    find_bounce_run,
    restitution,
)

#: recordings up to this long are kept in memory (for plots); longer ones are only streamed (an
#: array is kept whatever its length: it is in memory already) [s]
KEEP_S = 120.0
_DEFAULT = DetectorSettings()
#: the outcomes of an analysis (:attr:`Analysis.status`)
STATUSES = ("ok", "few-impacts", "not-bouncing")


@dataclass(frozen=True)
class SourceInfo:
    """Where an analysis came from."""

    name: str
    kind: str = "audio"
    sample_rate: int | None = None
    channel: int | None = None
    n_channels: int = 1
    duration_s: float = math.nan
    codec: str = "pcm"
    lossy: bool = False


@dataclass(frozen=True)
class Analysis:
    """Everything :func:`analyze` finds in one recording or event list."""

    info: SourceInfo
    impacts: Impacts
    restitution: Restitution | None
    message: str = ""
    status: str = "ok"
    recording: Recording | None = None
    envelope: Envelope | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def ok(self) -> bool:
        """True when e was estimated."""
        return self.status == "ok"

    def as_dict(self) -> dict:
        """A JSON-ready summary (non-finite numbers become None)."""
        imp, info = self.impacts, self.info
        d = {"file": info.name, "kind": info.kind, "sample_rate": info.sample_rate, "channel": info.channel,
             "n_channels": info.n_channels, "duration_s": info.duration_s, "codec": info.codec,
             "status": self.status,
             "impacts": [{"time": t, "amplitude": a, "confidence": c, "snr_db": s}
                         for t, a, c, s in zip(imp.times, imp.amplitudes, imp.confidence, imp.snr_db, strict=True)],
             "faint_bursts_not_used": imp.weak_times.tolist()}
        r = self.restitution
        d["restitution"], d["heights_m"] = None, []
        if r is not None:
            d["restitution"] = {
                "estimate": r.estimate, "ci95": list(r.ci95), "per_bounce": r.ratios.tolist(),
                "drag_corrected": r.drag_corrected, "drag_corrected_ci95": list(r.drag_ci95),
                "drag_bias": r.drag_bias, "drag_coefficient": r.ball.cd, "impacts_used": r.n_used,
                "first_impact_used": r.first}
            d.update(heights_m=r.heights_m.tolist(), heights_drag_m=r.drag_heights_m.tolist(),
                     drop_height_m=r.drop_height_m, drop_height_drag_m=r.drag_drop_height_m)
        d.update({k: v for k, v in (("message", self.message), ("notes", list(self.notes))) if v})
        return _json_safe(d)


def _text(a: Analysis, table: bool = False) -> str:
    """What the widgets (the impact times on the first line) and ``analyze`` (a table of impacts) print."""
    imp, r, info = a.impacts, a.restitution, a.info
    more = " ..." if len(imp) > 12 else ""
    shown = "" if table else " at " + ", ".join(f"{t:.4f}" for t in imp.times[:12]) + more + " s"
    if info.kind == "audio":
        head = (f"{info.name}: {info.sample_rate} Hz, channel {info.channel} of {info.n_channels}, "
                f"{info.duration_s:.3f} s, {len(imp)} impacts{shown}")
    else:
        head = f"{info.name}: {len(imp)} event times{shown}"
    lines = [head]
    if table:
        lines += ["", "  #    time [s]   interval [s]   ratio   amplitude   confidence",
                  "  --   --------   ------------   -----   ---------   ----------"]
        T = imp.intervals
        for i, (t, amp, c) in enumerate(zip(imp.times, imp.amplitudes, imp.confidence, strict=True)):
            iv = f"{T[i - 1]:12.5f}" if i > 0 else " " * 12
            ra = f"{T[i - 1] / T[i - 2]:5.3f}" if i > 1 else " " * 5
            am = f"{amp:9.4f}" if amp == amp else f"{'-':>9}"
            co = f"{c:10.2f}" if c == c else f"{'-':>10}"
            lines.append(f"  {i:<3d}{t:10.5f}   {iv}   {ra}   {am}   {co}")
        lines.append("")
    lines += [f"note: {n}" for n in a.notes]
    if r is None:
        return "\n".join([*lines, f"restitution: not estimated ({a.message})"])
    if r.n_used < len(imp):
        lines.append(f"impacts {r.first} to {r.first + r.n_used - 1} are used: the longest run whose intervals "
                     f"shrink like a bounce (each interval at least {RUN_HOLD_OFFS:g} hold-offs, each ratio in "
                     f"{RUN_RATIOS[0]:g} .. {RUN_RATIOS[1]:g} and within {100 * RUN_SPREAD:g} % of the ratios before it)")
    lines += [
        f"restitution e = {r.estimate:.4f}  (95 % interval {r.ci95[0]:.4f} .. {r.ci95[1]:.4f}; "
        f"regression of log T on k over {r.n_used} impacts)",
        f"with air drag (C_d = {r.ball.cd:g}): e = {r.drag_corrected:.4f} "
        f"(95 % {r.drag_ci95[0]:.4f} .. {r.drag_ci95[1]:.4f}); ignoring drag shifts e by {r.drag_bias:+.4f}",
        "apex heights g T^2/8 [m]: " + ", ".join(f"{h:.4f}" for h in r.heights_m),
        f"drop height: {r.drop_height_m:.4f} m (no drag), {r.drag_drop_height_m:.4f} m (with drag)",
    ]
    return "\n".join(lines)


# ----- matching against ground truth --------------------------------------------------------------
@dataclass(frozen=True)
class Match:
    """Detected impacts paired with true ones (made by :func:`match_impacts`)."""

    errors: np.ndarray
    matched: np.ndarray
    missed: int
    extra: int


def match_impacts(detected, truth, tolerance_s: float = 0.005) -> Match:
    """Pair each true impact, in order, with the nearest unused detection within ``tolerance_s``.

    Parameters
    ----------
    detected, truth : array_like
        Times [s].
    tolerance_s : float
        Largest |detected - true| that counts as a match [s].

    Returns
    -------
    Match
        The timing errors and the counts of missed and extra impacts.
    """
    d, tr = np.asarray(detected, dtype=float), np.asarray(truth, dtype=float)
    used = np.zeros(d.size, bool)
    matched = np.zeros(tr.size, bool)
    errs = []
    for i, t in enumerate(tr if d.size else ()):
        dist = np.abs(d - t)
        dist[used] = np.inf
        j = int(np.argmin(dist))
        if dist[j] <= tolerance_s:
            used[j] = matched[i] = True
            errs.append(d[j] - t)
    return Match(np.array(errs), matched, int((~matched).sum()), int((~used).sum()))


# ----- detection on a source (all channels, in blocks) ---------------------------------------------
@dataclass
class _Scan:
    """What :func:`_scan` found in every channel."""

    impacts: list[Impacts]
    envelopes: list[Envelope]
    kept: np.ndarray | None
    n: int
    silent: np.ndarray
    hi: np.ndarray


def _scan(src: AudioSource, settings: DetectorSettings) -> _Scan:
    """Envelopes of every channel (pass 1), then the onsets of each channel's candidates (pass 2)."""
    sr = src.sample_rate
    b = EnvelopeBuilder(sr, src.n_channels, settings, int(src.frames * 1.01) + BLOCK if src.frames else None)
    size, n = max(b.hop, loading.BLOCK // b.hop * b.hop), 0  # whole frames: no rest to join
    keep_n = int(min(KEEP_S * sr, (src.frames or math.inf) * 1.01 + size))  # (PyAV's frames are a guess)
    data = getattr(src, "data", None)  # an array: already in memory; else kept in ``buf`` if short
    buf = np.empty((keep_n, src.n_channels)) if data is None and (src.frames or 0) <= KEEP_S * sr else None
    lo, hi = np.full(src.n_channels, np.inf), np.full(src.n_channels, -np.inf)
    for blk in src.blocks(size, buf):  # (each block written into ``buf`` too, if it fits)
        bl, bh = check_finite(blk, n, src.name)
        lo, hi = np.minimum(lo, bl), np.maximum(hi, bh)
        b.add(blk)
        n += blk.shape[0]
    check_duration(n, sr, src.name)
    data = buf[:n] if buf is not None and n <= keep_n else data
    energy = b.energy()
    envs = [envelope_from_energy(energy[:, c], sr, src.subtype, settings) for c in range(src.n_channels)]
    spans = [sound_span(envs[c], sr, settings, int(b.quiet_lead[c]), src.lossy) for c in range(src.n_channels)]
    frames = [candidate_frames(envs[c], sr, settings, spans[c], src.lossy) for c in range(src.n_channels)]
    wins = [refine_windows(f, b.hop, sr, settings, n) for f in frames]
    refiners = [OnsetRefiner(sr, src.subtype, settings, int(b.quiet_lead[c]), stop=spans[c][1] * b.hop / sr)
                for c in range(src.n_channels)]
    _refine(src, frames, wins, refiners, data)
    return _Scan([r.impacts() for r in refiners], envs, data, n, (hi - lo) <= 1e-6, hi)


def _refine(src: AudioSource, frames, wins, refiners, data) -> None:
    """Feed every candidate, with the few ms of audio around it, to its channel's refiner; then
    the spans where the bounces after a run are due."""
    if data is not None:
        for c, (fs, ws) in enumerate(zip(frames, wins, strict=True)):
            a, z = np.array(ws, dtype=np.int64).reshape(-1, 2).T
            for g in np.split(np.arange(a.size), np.flatnonzero(np.diff(z - a)) + 1) if a.size else ():
                refiners[c].add(fs[g], a[g], data[:, c][a[g][:, None] + np.arange(z[g[0]] - a[g[0]])])
    else:
        todo = [(a, z, c, int(f)) for c, (fs, ws) in enumerate(zip(frames, wins, strict=True))
                for f, (a, z) in zip(fs, ws, strict=True)]
        for (a, _, c, f), x in _windows(src, todo):
            refiners[c].add(np.array([f]), np.array([a]), x[None])
    seen = set()  # again while bounces are found where due: they may complete runs (never one span twice)
    while due := [(a, z, c, run) for c, r in enumerate(refiners) for (a, z), run in r.due() if (a, z, c) not in seen]:
        seen.update(d[:3] for d in due)
        n0 = sum(len(r.rows) for r in refiners)
        for (a, _, c, run), x in (((d, data[d[0]:d[1], d[2]]) for d in due) if data is not None else _windows(src, due)):
            refiners[c].extend(x, a, run)
        if sum(len(r.rows) for r in refiners) == n0:
            break


def _windows(src: AudioSource, todo):
    """``(item, samples)`` of every ``item = (a, z, channel, ...)`` of ``todo``, in the order of ``a``,
    reading the source block by block and keeping only the last block's tail."""
    todo = sorted(todo, key=lambda d: d[:3])
    if not todo:
        return
    span = max(d[1] - d[0] for d in todo)
    buf, buf0, i = np.zeros((0, src.n_channels)), 0, 0
    for blk in src.blocks():
        keep = max(0, buf.shape[0] - span)
        buf, buf0 = np.concatenate([buf[keep:], blk]), buf0 + keep
        while i < len(todo) and todo[i][1] <= buf0 + buf.shape[0]:
            a, z, c = todo[i][:3]
            yield todo[i], buf[a - buf0: z - buf0, c].copy()
            i += 1
        if i == len(todo):
            break


def _channel_rank(imp: Impacts, env: Envelope) -> tuple:
    """Sort key for the automatic channel choice: longest bounce run, most impacts, most impulsive."""
    run = 0
    if len(imp) >= 2:
        a, z = find_bounce_run(imp.times)
        run = z - a
    score = float(env.energy.max() / max(float(np.median(env.energy)), 1e-14))
    return (run, len(imp), score)


# ----- the pipeline --------------------------------------------------------------------------------
def analyze(source, sample_rate=None, channel=None, settings: DetectorSettings = _DEFAULT,
            name: str | None = None) -> Analysis:
    """Load, detect and estimate: the measurement of Section 2.1 (Fig. 2), as the CLI does it.

    Parameters
    ----------
    source : path, bytes, file object, array or Recording
        A recording in any format :func:`~lifter_lib.sound.loading.open_audio` reads, or a
        phyphox export (``.xlsx``, ``.csv``, ``.zip``), whose event times are used.
    sample_rate : float, optional
        For an array.
    channel : int, str or None
        The channel to analyse; None or "auto": the one whose impacts decay like a bounce.
    settings : DetectorSettings
        The detector's settings; 1.2 ``hold_off_s`` is also the shortest interval of a run.
    name : str, optional
        The name used in messages (for bytes, it tells a phyphox export by its suffix).

    Returns
    -------
    Analysis
        e without and with the drag of a ping-pong ball; ``status`` ``"ok"`` (e estimated), ``"few-impacts"`` or ``"not-bouncing"`` (with a
        ``message`` saying why).

    Raises
    ------
    LifterError
        Arguments of the wrong type; a bad, empty, truncated, too short or silent file or export;
        an unknown channel; a recording without impacts (naming a channel that has more).

    Examples
    --------
    >>> from lifter_lib.sound.synth import drop_impacts, render
    >>> t, v = drop_impacts(0.3, 0.65)
    >>> a = analyze(render(t, v), sample_rate=48_000)
    >>> a.status, len(a.impacts), round(a.restitution.drag_corrected, 2)
    ('ok', 8, 0.65)
    """
    settings = as_settings(settings)
    require(name is None or isinstance(name, str), f"name must be text or None, got {type(name).__name__}")
    if isinstance(source, Recording):
        return _analyze_recording(source, settings)
    if not isinstance(source, np.ndarray) and (looks_like_phyphox(source, name) or (
            isinstance(source, (bytes, bytearray, memoryview)) and bytes(source[:4]) == b"PK\x03\x04")):
        ev = read_phyphox(source, name)
        return _analyze_times(ev.times, name=f"{ev.name} ({ev.table})")
    return _analyze_audio(open_audio(source, sample_rate, name), channel, settings)


def _analyze_audio(src: AudioSource, channel, settings: DetectorSettings) -> Analysis:
    """Scan every channel of ``src``, pick one (the one asked for, or the best bounce run), decide."""
    idx = resolve_channel(channel, None, src.n_channels, src.name)
    scan = _scan(src, settings)
    if idx is None and src.n_channels == 1:
        idx = 0
    if idx is None:
        idx = max(range(src.n_channels), key=lambda c: _channel_rank(scan.impacts[c], scan.envelopes[c]))
    require(not scan.silent[idx], constant_message(src.name, idx, float(scan.hi[idx])))
    rec = None
    if scan.kept is not None:
        rec = _checked_recording(np.ascontiguousarray(scan.kept[:, idx]), src.sample_rate, idx, src.n_channels,
                                src.name, src.subtype, src.codec)
    info = SourceInfo(src.name, "audio", src.sample_rate, idx, src.n_channels, scan.n / src.sample_rate,
                      src.codec, src.lossy)
    others = {c: len(scan.impacts[c]) for c in range(src.n_channels) if c != idx}
    return _decide(info, scan.impacts[idx], settings, rec, scan.envelopes[idx], others)


def _scan_recording(rec: Recording, settings: DetectorSettings) -> _Scan:
    """:func:`_scan` of a loaded recording."""
    src = open_audio(rec.samples, rec.sample_rate, rec.name)
    src.subtype, src.codec = rec.subtype, rec.codec
    return _scan(src, settings)


def detect_impacts(rec: Recording, settings: DetectorSettings = _DEFAULT) -> Impacts:
    """Impact onsets in ``rec`` to a fraction of a sample period (Section 2.1, Fig. 2).

    Parameters
    ----------
    rec : Recording
        One channel (from :func:`~lifter_lib.sound.loading.load_recording`).
    settings : DetectorSettings
        Thresholds, hold-off, guard and confidence.

    Returns
    -------
    Impacts
        Possibly empty; only onsets with confidence >= ``settings.min_confidence``.

    Raises
    ------
    LifterError
        Arguments of the wrong type, a band that does not fit the sample rate, fewer than 4 frames.
    """
    return _scan_recording(_as_recording(rec), as_settings(settings)).impacts[0]


def _analyze_recording(rec: Recording, settings: DetectorSettings) -> Analysis:
    scan = _scan_recording(rec, settings)
    require(not scan.silent[0], constant_message(rec.name, rec.channel, float(scan.hi[0])))
    info = SourceInfo(rec.name, "audio", rec.sample_rate, rec.channel, rec.n_channels, rec.duration,
                      rec.codec, rec.lossy)
    return _decide(info, scan.impacts[0], settings, rec, scan.envelopes[0], {})


def _decide(info: SourceInfo, imp: Impacts, settings: DetectorSettings, rec, env, others) -> Analysis:
    """Restitution, or why there is none, with notes and the other-channel hint."""
    notes = []
    if info.lossy:
        notes.append(f"{info.codec} is a lossy codec: its priming delay may shift every time by the same few "
                     "ms; the intervals, e and the heights are unaffected")
    if imp.weak_times.size:
        notes.append(f"{imp.weak_times.size} burst(s) too faint to time to 0.5 ms (confidence below "
                     f"{settings.min_confidence:g}) are not reported and not used")
    if len(imp) == 0:
        hint = _other_channel_hint(0, others)
        raise LifterError(f"{info.name} holds no impacts (no sudden burst above the noise floor){hint}")
    status, message, res = _restitution_or_reason(imp.times, RUN_HOLD_OFFS * settings.hold_off_s)
    if status == "few-impacts":
        message = _few_timed(len(imp), imp.weak_times.size, settings.min_confidence)
    if status != "ok":
        message += _other_channel_hint(len(imp), others)
    return Analysis(info, imp, res, message, status, rec, env, tuple(notes))


def _restitution_or_reason(times, min_interval: float):
    n = len(times)
    if n < MIN_RUN:
        return "few-impacts", f"only {n} impact(s): e needs at least {MIN_RUN} in a row", None
    a, z = find_bounce_run(times, min_interval=min_interval)
    if z - a < MIN_RUN:
        return ("not-bouncing",
                f"not a bouncing ball: no {MIN_RUN} impacts in a row have intervals that shrink like a bouncing "
                f"ball's (longest run {z - a}; each interval ratio must stay between {RUN_RATIOS[0]:g} and "
                f"{RUN_RATIOS[1]:g} and within {100 * RUN_SPREAD:g} % of the ratios before it) - is the plate "
                "moving?", None)
    res = restitution(times, min_interval=min_interval)
    problem = bounce_problem(res)
    return ("not-bouncing", problem, None) if problem else ("ok", "", res)


def _few_timed(n_timed: int, n_faint: int, min_confidence: float) -> str:
    """Why there is no e when fewer than MIN_RUN impacts were timed well, and what to do."""
    return (f"{n_timed + n_faint} impact(s) heard, {n_timed} timed well enough (confidence >= {min_confidence:g}, "
            f"where 95 % of impacts are placed within 0.5 ms): e needs at least {MIN_RUN} in a row; record "
            "closer to the ball, in a quieter room, or on a harder table (louder, longer bounces)")


def _other_channel_hint(n_here: int, others: dict) -> str:
    better = {c: k for c, k in others.items() if k > n_here}
    if not better:
        return ""
    c = max(better, key=better.get)
    return (f"; channel {c} holds {better[c]} impacts - analyse that channel instead "
            f"(--channel {c}, or channel={c})")


def _analyze_times(times, name: str = "event times") -> Analysis:
    """e with its interval from impact times alone (a phyphox event list): no amplitudes,
    confidences or SNRs; the same shortest interval as for a recording, so both give one run."""
    t = np.asarray(times, dtype=float)
    require(t.size >= 1, f"{name} holds no event times")
    nan = np.full(t.size, np.nan)
    imp = Impacts(t, nan, nan, nan, 0, "event times")
    info = SourceInfo(name, "events", None, None, 1, float(t[-1] - t[0]), "none", False)
    status, message, res = _restitution_or_reason(t, RUN_HOLD_OFFS * DEFAULT_HOLD_OFF_S)
    return Analysis(info, imp, res, message, status)

