"""Reading recordings: files, bytes and arrays, in blocks or whole (Section 2.1, Fig. 2).

soundfile (libsndfile) reads WAV, FLAC, AIFF, OGG and MP3; PyAV (FFmpeg) reads the rest, such as
phones' m4a/AAC and browsers' WebM/Opus. A lossy codec may shift every time by a priming delay of a
few ms; the intervals, and so e and the heights, are unaffected. This is the door for recordings:
every problem with a file raises a one-line :class:`~lifter_lib.errors.LifterError`.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LifterError, require, require_int, require_positive

MIN_RATE = 8_000          #: lowest sample rate accepted [Hz]
MAX_RATE = 192_000        #: highest sample rate accepted [Hz]
MIN_DURATION_S = 0.05     #: shortest recording accepted [s]
BLOCK = 1 << 18           #: samples per block when a source is read in blocks (5.5 s at 48 kHz)
#: largest |sample| accepted: full scale is 1, raw int16 counts held as floats reach 32768; far
#: larger values are not audio (and their square, the detector's energy, would overflow)
MAX_SAMPLE = 1e6

#: codecs whose decoded output may be shifted by a priming delay (times shift, intervals do not)
LOSSY_CODECS = ("aac", "mp3", "mp3float", "opus", "libopus", "vorbis", "libvorbis", "mp2", "ac3", "amr_nb",
                "amr_wb", "MPEG_LAYER_I", "MPEG_LAYER_II", "MPEG_LAYER_III", "OPUS", "VORBIS")

#: step between adjacent sample values (full scale 1) of the integer encodings (mu-law and A-law:
#: the step near zero); the detector's noise floor never goes below it
QUANTUM = {"PCM_S8": 2.0**-7, "PCM_U8": 2.0**-7, "int8": 2.0**-7, "uint8": 2.0**-7,
           "ULAW": 2.0**-13, "ALAW": 2.0**-12, "PCM_16": 2.0**-15, "int16": 2.0**-15,
           "PCM_24": 2.0**-23, "PCM_32": 2.0**-31, "int32": 2.0**-31}

_CHANNEL_NAMES = {"left": 0, "right": 1}
#: integer encodings libsndfile reads faster as integers, scaled (the same values as its float64)
_INT_READ = {"PCM_S8": "int16", "PCM_U8": "int16", "PCM_16": "int16", "ULAW": "int16", "ALAW": "int16",
             "PCM_24": "int32", "PCM_32": "int32"}


@dataclass(frozen=True)
class Recording:
    """One channel of audio as float64 samples (full scale 1): the microphone of Section 2.1."""

    samples: np.ndarray
    sample_rate: int
    channel: int = 0
    n_channels: int = 1
    name: str = "array"
    subtype: str = "float64"
    codec: str = "pcm"

    def __post_init__(self):
        try:
            x = np.asarray(self.samples, dtype=float)
        except (TypeError, ValueError):
            raise LifterError("Recording.samples must be real numbers") from None
        object.__setattr__(self, "samples", x)
        require(x.ndim == 1 and x.size >= 1,
                f"Recording.samples must be a 1-D array of at least one sample, got shape {x.shape}")
        require(MIN_RATE <= self.sample_rate <= MAX_RATE,
                f"Recording.sample_rate must be in {MIN_RATE}-{MAX_RATE} Hz, got {self.sample_rate}")
        check_finite(x[:, None], 0, "Recording.samples")
        require(0 <= self.channel < self.n_channels,
                f"Recording.channel must be in [0, {self.n_channels - 1}] (n_channels = {self.n_channels}), "
                f"got {self.channel}")

    @property
    def duration(self) -> float:
        """Length of the recording [s]."""
        return self.samples.size / self.sample_rate

    @property
    def times(self) -> np.ndarray:
        """Time of every sample [s]."""
        return np.arange(self.samples.size) / self.sample_rate

    @property
    def lossy(self) -> bool:
        """True when the codec may shift every time by a priming delay (intervals unaffected)."""
        return _is_lossy(self.codec, self.subtype)


def _checked_recording(samples: np.ndarray, *fields) -> Recording:
    """A :class:`Recording` of float64 samples from a source, checked block by block as they were read
    (``fields``: the constructor's after ``samples``), without the constructor's second pass over them."""
    rec = object.__new__(Recording)
    for name, value in zip(Recording.__dataclass_fields__, (samples, *fields), strict=True):
        object.__setattr__(rec, name, value)
    return rec


def _is_lossy(codec: str, subtype: str) -> bool:
    return codec in LOSSY_CODECS or subtype in LOSSY_CODECS


# ----- sources ---------------------------------------------------------------------------------
class AudioSource:
    """An opened recording (made by :func:`open_audio`): its format, and its samples in blocks."""

    name: str
    sample_rate: int
    n_channels: int
    frames: int | None
    subtype: str
    codec: str
    layout: str = ""

    def blocks(self, size: int | None = None, out: np.ndarray | None = None) -> Iterator[np.ndarray]:
        """The samples in order: float64 blocks ``(n, n_channels)``, ``n <= size`` (default :data:`BLOCK`);
        with ``out`` (``(rows, n_channels)``), each block that fits in it is written there, in its place."""
        at = 0
        for b in self._blocks(BLOCK if size is None else size, out):
            m = b.shape[0]
            if out is not None and at + m <= out.shape[0] and not np.may_share_memory(b, out):
                out[at: at + m] = b
            at += m
            yield b

    def _blocks(self, size: int, out=None) -> Iterator[np.ndarray]:  # (may write the blocks into ``out``)
        raise NotImplementedError

    @property
    def lossy(self) -> bool:
        """True when a priming delay may shift every time (see the module docstring)."""
        return _is_lossy(self.codec, self.subtype)


class _ArraySource(AudioSource):
    def __init__(self, data: np.ndarray, sample_rate: int, name: str, subtype: str):
        self.data, self.sample_rate, self.name, self.subtype = data, sample_rate, name, subtype
        self.n_channels, self.frames = data.shape[1], data.shape[0]
        self.codec = "pcm"

    def _blocks(self, size: int, out=None) -> Iterator[np.ndarray]:
        for i in range(0, self.frames, size):
            yield self.data[i:i + size]


class _SoundfileSource(AudioSource):
    def __init__(self, opener, name: str):
        import soundfile as sf

        self._opener, self.name = opener, name
        try:
            with quiet_stderr(), sf.SoundFile(opener()) as f:
                self.sample_rate, self.n_channels = int(f.samplerate), int(f.channels)
                self.frames, self.subtype, self.codec = int(f.frames), f.subtype, f.format
        except (sf.LibsndfileError, RuntimeError, TypeError, ValueError) as exc:
            raise _Unreadable(_short_error(exc)) from None

    def _blocks(self, size: int, out=None) -> Iterator[np.ndarray]:
        import soundfile as sf

        got, dtype = 0, _INT_READ.get(self.subtype, "float64")
        scale = {"int16": 2.0**-15, "int32": 2.0**-31}.get(dtype)
        try:
            with quiet_stderr():
                f = sf.SoundFile(self._opener())
            with f:
                while True:
                    with quiet_stderr():
                        b = f.read(size, dtype=dtype, always_2d=True)
                    if b.shape[0] == 0:
                        break
                    if scale is not None:  # scaled straight into ``out`` where it fits: no copy
                        fits = out is not None and got + b.shape[0] <= out.shape[0]
                        b = np.multiply(b, scale, out=out[got: got + b.shape[0]] if fits else None)
                    got += b.shape[0]
                    yield b
        except (sf.LibsndfileError, RuntimeError) as exc:
            raise LifterError(f"{self.name} could not be decoded after {got} frames ({_short_error(exc)})") from None
        if self.frames > 0 and got < self.frames and not self.lossy:  # a lossy stream's count is an estimate
            raise LifterError(f"{self.name} is truncated: {got} of {self.frames} frames could be read")


class _PyAVSource(AudioSource):
    def __init__(self, opener, name: str):
        self._opener, self.name = opener, name
        av = _import_av()
        try:
            with quiet_stderr(), av.open(opener(), mode="r") as c:
                if not c.streams.audio:
                    raise _Unreadable("it holds no audio stream")
                s = c.streams.audio[0]
                cc = s.codec_context
                self.sample_rate = int(cc.sample_rate or s.rate or 0)
                self.n_channels = int(cc.channels or 0) if hasattr(cc, "channels") else int(cc.layout.nb_channels)
                self.codec, self.subtype = cc.name, cc.name.upper()  # like soundfile: "OPUS", "AAC", ...
                self.frames = None
                if s.duration and s.time_base:
                    self.frames = int(round(float(s.duration * s.time_base) * self.sample_rate)) or None
        except _Unreadable:
            raise
        except (av.FFmpegError, ValueError, TypeError, OSError, EOFError) as exc:
            raise _Unreadable(_short_error(exc)) from None
        require(self.n_channels >= 1, f"{name}: the audio stream has no channels")

    def _blocks(self, size: int, out=None) -> Iterator[np.ndarray]:
        av = _import_av()
        pending: list[np.ndarray] = []
        n_pending = 0
        try:
            with av.open(self._opener(), mode="r") as c:
                s = c.streams.audio[0]
                for frame in c.decode(s):
                    a = _frame_samples(frame, self.n_channels)
                    if a.size == 0:
                        continue
                    pending.append(a)
                    n_pending += a.shape[0]
                    if n_pending >= size:
                        data = np.concatenate(pending)
                        for i in range(0, data.shape[0] - size + 1, size):
                            yield data[i:i + size]
                        rest = data[(data.shape[0] // size) * size:]
                        pending, n_pending = ([rest] if rest.size else []), rest.shape[0]
        except (av.FFmpegError, ValueError, OSError, EOFError) as exc:
            raise LifterError(f"{self.name} could not be decoded ({_short_error(exc)})") from None
        if pending:
            yield np.concatenate(pending)


def _frame_samples(frame, n_channels: int) -> np.ndarray:
    """A decoded PyAV frame as float64 ``(n, channels)`` in [-1, 1]."""
    a = frame.to_ndarray()
    fmt = frame.format
    if not fmt.is_planar:  # packed: one row, channels interleaved
        a = a.reshape(-1, n_channels).T
    return np.ascontiguousarray(_full_scale(np.asarray(a)).T)


def _full_scale(a: np.ndarray) -> np.ndarray:
    """Samples as float64, integers scaled to [-1, 1) (unsigned 8-bit is centred on 128)."""
    if a.dtype == np.uint8:
        return (a.astype(np.float64) - 128.0) / 128.0
    if np.issubdtype(a.dtype, np.integer):
        info = np.iinfo(a.dtype)
        return a.astype(np.float64) / max(abs(info.min), info.max)
    return a.astype(np.float64, copy=False)


def _import_av():
    try:
        import av
    except ImportError:  # pragma: no cover - av is in environment.txt
        raise LifterError("reading this format needs PyAV: python -m pip install av") from None
    return av


@contextlib.contextmanager
def quiet_stderr():
    """Silence the C libraries' notes (libmpg123's "Note: Illegal Audio-MPEG-Header", FFmpeg's
    warnings) on file descriptor 2 while the block runs; the course says in one line what is wrong."""
    try:
        saved = os.dup(2)
    except OSError:  # no stderr to silence
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


class _Unreadable(Exception):
    """Internal: a decoder cannot read the data (the next decoder is tried)."""


def _short_error(exc: Exception) -> str:
    if getattr(exc, "strerror", None) and type(exc).__module__.startswith("av"):
        return str(exc.strerror)[:160]  # FFmpeg's message without the file name
    msg = str(exc).strip().split("\n")[0]
    msg = msg.rsplit(": ", 1)[-1] if "<_io.BytesIO" in msg or "Error opening" in msg else msg
    return msg[:160] or type(exc).__name__


def _sniff_container(head: bytes) -> str | None:
    """'mp4' or 'matroska' when the first bytes say so (formats libsndfile never reads)."""
    if len(head) >= 12 and head[4:8] == b"ftyp":
        return "mp4"
    if head[:4] == b"\x1a\x45\xdf\xa3":
        return "matroska"  # WebM is Matroska
    if len(head) >= 2 and head[0] == 0xFF and (head[1] & 0xF6) == 0xF0:
        return "adts"  # raw AAC
    return None


def _wav_declared_frames(head: bytes, total_size: int):
    """(frames the RIFF header declares, data stops early?) or None if not a plain RIFF WAV."""
    if len(head) < 12 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
        return None
    pos, block_align = 12, None
    while pos + 8 <= len(head):
        cid, size = head[pos:pos + 4], int.from_bytes(head[pos + 4:pos + 8], "little")
        if cid == b"fmt " and pos + 22 <= len(head):
            block_align = int.from_bytes(head[pos + 20:pos + 22], "little")
        if cid == b"data":
            if not block_align or size in (0, 0xFFFFFFFF):
                return None
            return size // block_align, total_size - pos - 8 < size
        pos += 8 + size + (size & 1)
    return None


def _file_source(opener, head: bytes, total: int, label: str) -> AudioSource:
    """Try soundfile, then PyAV (or the other way round); one line when neither can read it."""
    declared = _wav_declared_frames(head, total)
    if declared is not None and declared[1]:
        raise LifterError(f"{label} is truncated: its header declares {declared[0]} frames but the data stop early")
    # FFmpeg first where libsndfile cannot read the container, and for Ogg Opus, whose "pre-skip"
    # FFmpeg removes and libsndfile does not (every time would come 6.5 ms late)
    first_ffmpeg = _sniff_container(head) or (head[:4] == b"OggS" and b"OpusHead" in head[:200])
    decoders = (_PyAVSource, _SoundfileSource) if first_ffmpeg else (_SoundfileSource, _PyAVSource)
    for dec in decoders:
        with contextlib.suppress(_Unreadable):
            return dec(opener, label)
    raise LifterError(f"{label} is not a recording the course can read: no WAV, FLAC, OGG, MP3, M4A or WebM "
                      "audio was found in it (a damaged file, or not a sound file?)")


def open_audio(source, sample_rate: float | None = None, name: str | None = None) -> AudioSource:
    """Open a recording without decoding it (soundfile first; FFmpeg first for MP4, WebM, AAC, Opus)."""
    require(name is None or isinstance(name, str), f"name must be a string, got {type(name).__name__}")
    if sample_rate is not None:  # a file has its own rate, but a rate given with it must still be one
        require_positive("sample_rate", sample_rate)
    if isinstance(source, (np.ndarray, list, tuple)) and not (
            isinstance(source, (list, tuple)) and source and isinstance(source[0], (bytes, str))):
        return _array_source(source, sample_rate, name or "array")
    if isinstance(source, (str, os.PathLike)):
        path, label = existing_file(source, name)
        total = path.stat().st_size
        require(total > 0, f"{label} is empty (0 bytes)")
        with open(path, "rb") as f:
            head = f.read(1 << 16)
        src = _file_source(lambda: str(path), head, total, label)
    else:
        raw, label = read_bytes(source, name, "audio", "; give a path, bytes or a numpy array")
        src = _file_source(lambda: io.BytesIO(raw), raw[: 1 << 16], len(raw), label)
    require(MIN_RATE <= src.sample_rate <= MAX_RATE,
            f"{src.name}: sample rate {src.sample_rate} Hz is outside {MIN_RATE}-{MAX_RATE} Hz")
    return src


def existing_file(source, name: str | None) -> tuple[Path, str]:
    """``source`` as a path to an existing file, and the name for messages."""
    require(str(source).strip() != "", "no file name given: the path is empty")
    path = Path(source)
    require(path.exists(), f"{path} does not exist")
    require(path.is_file(), f"{path} is not a file")
    return path, name or path.name or str(path)


def read_bytes(source, name: str | None, what: str, hint: str = "") -> tuple[bytes, str]:
    """The bytes of a bytes-like source or a binary file object (not empty), and the name for messages."""
    if hasattr(source, "read"):
        label = name or getattr(source, "name", None) or "file object"
        raw = source.read()
        require(isinstance(raw, (bytes, bytearray)), f"{label} must be opened in binary mode")
    elif isinstance(source, (bytes, bytearray, memoryview)):
        label, raw = name or "uploaded file", source
    else:
        raise LifterError(f"cannot read {what} from a {type(source).__name__}{hint}")
    raw = bytes(raw)
    require(len(raw) > 0, f"{label} is empty (0 bytes)")
    return raw, str(label)


def _array_source(source, sample_rate, label: str) -> _ArraySource:
    require(sample_rate is not None, "a numpy array needs its sample_rate")
    sr = require_positive("sample_rate", sample_rate)
    require(float(sr).is_integer(), f"sample_rate must be a whole number of Hz, got {sr:g}")
    raw = np.asarray(source) if not isinstance(source, np.ndarray) else source
    require(raw.dtype.kind in "biuf", f"the samples must be real numbers, got dtype {raw.dtype}")
    data = _full_scale(raw)
    subtype = str(raw.dtype) if raw.dtype.kind in "iu" else "float64"
    if data.ndim == 1:
        data = data[:, None]
    require(data.ndim == 2, f"{label}: samples must be 1-D or (samples, channels), got shape {data.shape}")
    layout = ""
    if data.shape[0] < data.shape[1] and data.shape[0] <= 32:
        layout = (f" (the array of shape {data.shape} was read as {data.shape[0]} channels first and "
                  f"transposed to {data.shape[::-1]})")
        data = data.T  # channels first: (channels, samples)
    sr = int(sr)
    require(MIN_RATE <= sr <= MAX_RATE, f"{label}: sample rate {sr} Hz is outside {MIN_RATE}-{MAX_RATE} Hz")
    require(data.shape[1] >= 1, f"{label} has no channels")
    src = _ArraySource(data, sr, label, subtype)
    src.layout = layout
    return src


# ----- whole recordings ------------------------------------------------------------------------
def check_duration(n: int, sample_rate: int, label: str) -> None:
    """Refuse an empty recording or one shorter than :data:`MIN_DURATION_S`."""
    require(n > 0, f"{label} holds no samples")
    length = f"{n} sample{'s' * (n != 1)}" if n / sample_rate < 0.001 else f"{n / sample_rate * 1000:.1f} ms"
    require(n / sample_rate >= MIN_DURATION_S,
            f"{label} is too short: {length}, need at least {MIN_DURATION_S * 1000:.0f} ms")


def check_finite(block: np.ndarray, offset: int, label: str) -> tuple[np.ndarray, np.ndarray]:
    """Refuse NaN, infinite or larger than :data:`MAX_SAMPLE` samples, naming the first one; the
    smallest and the largest sample of each channel of ``block`` (not empty)."""
    lo, hi = block.min(axis=0), block.max(axis=0)
    if -MAX_SAMPLE <= lo.min() and hi.max() <= MAX_SAMPLE:
        return lo, hi  # the usual case, in two passes without temporaries (NaN fails both comparisons)
    for bad, what in ((~np.isfinite(block), "NaN or infinite samples ("),
                      (np.abs(block) > MAX_SAMPLE, f"samples beyond {MAX_SAMPLE:g} in size (full scale is 1; ")):
        if bad.any():
            i, c = np.argwhere(bad)[0]
            raise LifterError(f"{label} has {what}first at sample {offset + i}, channel {c})")


def constant_message(label: str, channel: int, value: float) -> str:
    """Why a channel that never changes cannot be analysed: clipped at full scale, or silent."""
    if abs(value) >= 0.99:
        return (f"{label} is clipped: every sample of channel {channel} is at full scale ({value:+.2f}); the "
                "microphone was overloaded or the file is broken - record again with the input level lower")
    return f"{label} is silent (channel {channel} never changes)"


def _read_all(src: AudioSource) -> np.ndarray:
    """Every sample of ``src``, ``(n, channels)`` float64, checked for NaN and length."""
    parts, n = [], 0
    for b in src.blocks():
        check_finite(b, n, src.name)
        parts.append(b)
        n += b.shape[0]
    data = np.concatenate(parts) if parts else np.zeros((0, src.n_channels))
    check_duration(data.shape[0], src.sample_rate, src.name + src.layout)
    return data


def load_recording(source, sample_rate: float | None = None, channel: int | str | None = None,
                   channel_names: tuple[str, ...] | None = None, name: str | None = None) -> Recording:
    """Read a recording and return one channel, whole.

    Parameters
    ----------
    source : path, bytes, file object or array
        See :func:`open_audio`.
    sample_rate : float, optional
        Required for an array.
    channel : int, str or None
        ``None``/``"auto"``: the most impulsive channel; an index; ``"left"``/``"right"`` or a
        name from ``channel_names``.
    channel_names : tuple of str, optional
        Names of the channels, in order.
    name : str, optional
        The name used in messages.

    Returns
    -------
    Recording
        The chosen channel.

    Raises
    ------
    LifterError
        Everything :func:`open_audio` refuses; NaN, infinite or huge samples, a recording shorter
        than :data:`MIN_DURATION_S`, an unknown channel, a silent channel.
    """
    src = open_audio(source, sample_rate, name)
    data = _read_all(src)
    idx = _pick_channel(data, src.sample_rate, channel, channel_names, src.name)
    x = np.ascontiguousarray(data[:, idx], dtype=float)
    require(float(x.max() - x.min()) > 1e-6, constant_message(src.name, idx, float(x[0])) + src.layout)
    return _checked_recording(x, src.sample_rate, idx, src.n_channels, src.name, src.subtype, src.codec)


def _impact_score(x: np.ndarray, sample_rate: int) -> float:
    """How impulsive a channel is: peak band energy (2 ms frames) over its median."""
    from scipy import signal as sps  # here, not at the top: scipy.signal takes 0.5 s to import

    from .detection import _band_sos
    sos = _band_sos(sample_rate, 300.0, 10_000.0)
    y, _ = sps.sosfilt(sos, x, zi=sps.sosfilt_zi(sos) * x[0])
    hop = max(1, int(sample_rate * 0.002))
    n = y.size // hop
    if n < 2:
        return 0.0
    e = (y[: n * hop] ** 2).reshape(n, hop).mean(axis=1)
    return float(e.max() / (np.median(e) + 1e-20))


def resolve_channel(channel, channel_names, n_channels: int, label: str) -> int | None:
    """The channel index asked for, or None for "auto"; refuses unknown names and indices."""
    if channel is None or (isinstance(channel, str) and channel.strip().lower() == "auto"):
        return None
    if isinstance(channel, str):
        names = list(channel_names) if channel_names else []
        if channel in names:
            idx = names.index(channel)
        elif channel.lower() in _CHANNEL_NAMES:
            idx = _CHANNEL_NAMES[channel.lower()]
        else:
            known = names or list(_CHANNEL_NAMES)
            raise LifterError(f"{label}: no channel named {channel!r} (known: {', '.join(known)}, or 'auto')")
    else:
        if isinstance(channel, (bool, np.bool_)) or not isinstance(channel, (int, np.integer, float, np.floating)):
            raise LifterError(f"channel must be an index, a name or 'auto', got {channel!r}")
        idx = require_int("channel", channel)
    require(0 <= idx < n_channels, f"{label} has {n_channels} channel(s); channel {idx} does not exist (first is 0)")
    return idx


def _pick_channel(data: np.ndarray, sample_rate: int, channel, channel_names, label: str) -> int:
    """The channel to analyse: the one asked for, or the most impulsive one."""
    idx = resolve_channel(channel, channel_names, data.shape[1], label)
    if idx is not None:
        return idx
    if data.shape[1] == 1:
        return 0
    return int(np.argmax([_impact_score(data[:, i], sample_rate) for i in range(data.shape[1])]))

