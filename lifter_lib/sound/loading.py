"""Reading recordings: files, bytes and arrays, in blocks or whole (Section 2.1, Fig. 2).

Two decoders:

* **soundfile** (libsndfile) for WAV, FLAC, AIFF, OGG/Vorbis, OGG/Opus and MP3;
* **PyAV** (FFmpeg, bundled in its wheels) for what libsndfile cannot read: the m4a/AAC files of
  phone recorders and the WebM/Opus files that browsers record, and anything else FFmpeg knows.

A lossy codec (AAC, MP3, Opus, Vorbis) may start its output with a *priming delay* (encoder
padding that the decoder does not fully remove). That shifts every time in the file by the same
few milliseconds; the intervals between impacts, and so e and the heights, are unaffected.
:attr:`Recording.lossy` says when this applies.

:func:`open_audio` opens a source without decoding it; :meth:`AudioSource.blocks` then yields
it in blocks, so an hour-long file never has to fit in memory (the detector works that way).
:func:`load_recording` reads one channel whole. Every problem raises
:class:`~lifter_lib.errors.LifterError` with one line that names it.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LifterError, check_fields, require, require_int, require_positive

MIN_RATE = 8_000          #: lowest sample rate accepted [Hz]
MAX_RATE = 192_000        #: highest sample rate accepted [Hz]
MIN_DURATION_S = 0.05     #: shortest recording accepted [s]
BLOCK = 1 << 18           #: samples per block when a source is read in blocks (5.5 s at 48 kHz)
#: largest |sample| accepted (full scale is 1; a float file may go a little beyond it, an array
#: of raw integer counts held as floats goes to 32768; far larger values are not audio, and the
#: detector's energy, their square, would overflow)
MAX_SAMPLE = 1e6

#: codecs whose decoded output may be shifted by a priming delay (times shift, intervals do not)
LOSSY_CODECS = ("aac", "mp3", "mp3float", "opus", "libopus", "vorbis", "libvorbis", "MPEG_LAYER_III",
                "OPUS", "VORBIS", "mp2", "ac3", "amr_nb", "amr_wb")

#: step between adjacent sample values (full scale 1) of the integer encodings; mu-law and A-law
#: are companded, their step near zero is ~2**-13 and ~2**-12, the coarse end matters for noise
QUANTUM = {"PCM_S8": 2.0**-7, "PCM_U8": 2.0**-7, "int8": 2.0**-7, "uint8": 2.0**-7,
           "ULAW": 2.0**-13, "ALAW": 2.0**-12, "PCM_16": 2.0**-15, "int16": 2.0**-15,
           "PCM_24": 2.0**-23, "PCM_32": 2.0**-31, "int32": 2.0**-31}

_CHANNEL_NAMES = {"left": 0, "right": 1}


@dataclass(frozen=True)
class Recording:
    """One channel of audio as float64 samples (full scale 1), with where it came from.

    Made by :func:`load_recording` and taken by the detectors
    (:func:`~lifter_lib.sound.detection.detect_impacts`). The samples stand for the microphone
    voltage of Section 2.1 (Fig. 2), scaled so that the encoding's full scale is 1.

    Attributes
    ----------
    samples : ndarray
        The samples of the chosen channel, shape ``(n,)``, float64 [full scale 1, dimensionless].
    sample_rate : int
        Samples per second [Hz].
    channel : int
        Which channel of the source this is (0 = first).
    n_channels : int
        How many channels the source had.
    name : str
        File name (or ``"array"``, ``"uploaded file"``, ...), used in messages.
    subtype : str
        The encoding (``"PCM_16"``, ``"float64"``, ...); it sets the quantisation floor the
        detector never goes below.
    codec : str
        The codec the samples were decoded from (``"pcm"`` for raw samples); a lossy one makes
        :attr:`lossy` true.

    Raises
    ------
    LifterError
        When a field is not of its type, ``samples`` is not a 1-D array of finite numbers with
        at least one sample and none beyond :data:`MAX_SAMPLE` in size, ``sample_rate`` is outside :data:`MIN_RATE` to :data:`MAX_RATE`, or
        ``channel`` is not in ``[0, n_channels)``.
    """

    samples: np.ndarray
    sample_rate: int
    channel: int = 0
    n_channels: int = 1
    name: str = "array"
    subtype: str = "float64"
    codec: str = "pcm"

    def __post_init__(self):
        check_fields(self)
        float_arrays(self, "samples")
        require(self.samples.ndim == 1 and self.samples.size >= 1,
                f"Recording.samples must be a 1-D array of at least one sample, got shape {self.samples.shape}")
        require(MIN_RATE <= self.sample_rate <= MAX_RATE,
                f"Recording.sample_rate must be in {MIN_RATE}-{MAX_RATE} Hz, got {self.sample_rate}")
        check_finite(self.samples[:, None], 0, "Recording.samples")
        require(self.n_channels >= 1, f"Recording.n_channels must be >= 1, got {self.n_channels}")
        require(0 <= self.channel < self.n_channels,
                f"Recording.channel must be in [0, {self.n_channels - 1}] (n_channels = {self.n_channels}), "
                f"got {self.channel}")

    @property
    def duration(self) -> float:
        """Length of the recording [s]: samples over the sample rate."""
        return self.samples.size / self.sample_rate

    @property
    def times(self) -> np.ndarray:
        """Time of every sample [s]."""
        return np.arange(self.samples.size) / self.sample_rate

    @property
    def lossy(self) -> bool:
        """True when the codec may shift every time by a priming delay (intervals unaffected)."""
        return _is_lossy(self.codec, self.subtype)


def float_arrays(record, *names: str) -> None:
    """Store the named fields of a frozen record as float arrays (no copy when they are already);
    called after :func:`~lifter_lib.errors.check_fields` has checked that they are numbers."""
    for name in names:
        v = getattr(record, name)
        if not (isinstance(v, np.ndarray) and v.dtype == np.float64):
            if np.iscomplexobj(v):
                raise LifterError(f"{type(record).__name__}.{name} must be real numbers, got complex ones")
            object.__setattr__(record, name, np.asarray(v, dtype=float))


def _is_lossy(codec: str, subtype: str) -> bool:
    return codec in LOSSY_CODECS or subtype in LOSSY_CODECS


# ----- sources ---------------------------------------------------------------------------------
class AudioSource:
    """An opened recording: its format, and its samples in blocks (all channels).

    Use :func:`open_audio` to make one; nothing is decoded until :meth:`blocks` is iterated, so
    a recording longer than the memory can still be analysed. The constructor only records a
    format (the decoders fill it in); a source made by hand holds no samples.

    Parameters
    ----------
    name, sample_rate, n_channels, frames, subtype, codec, decoder
        The attributes below.

    Attributes
    ----------
    name : str
        The name used in messages (the file name, ``"array"``, ``"uploaded file"``, ...).
    sample_rate : int
        Samples per second [Hz], within :data:`MIN_RATE` to :data:`MAX_RATE`.
    n_channels : int
        Number of channels (at least 1).
    frames : int or None
        Samples per channel; None when the container does not say.
    subtype : str
        The encoding (``"PCM_16"``, ``"float64"``, ``"AAC"``, ...).
    codec : str
        The codec or container format the samples are decoded from (``"pcm"`` for an array).
    decoder : str
        ``"soundfile"``, ``"pyav"`` or ``"array"``.

    Raises
    ------
    LifterError
        When a text attribute is not text, ``sample_rate`` is not a whole number of Hz in
        :data:`MIN_RATE` to :data:`MAX_RATE`, ``n_channels`` not a whole number >= 1, or
        ``frames`` neither None nor a whole number >= 0.
    """

    name: str
    sample_rate: int
    n_channels: int
    frames: int | None
    subtype: str
    codec: str
    decoder: str

    def __init__(self, name: str, sample_rate: int, n_channels: int = 1, frames: int | None = None,
                 subtype: str = "float64", codec: str = "pcm", decoder: str = "array"):
        for key, v in (("name", name), ("subtype", subtype), ("codec", codec), ("decoder", decoder)):
            require(isinstance(v, str), f"AudioSource.{key} must be text, got {type(v).__name__}")
        self.name, self.subtype, self.codec, self.decoder = name, subtype, codec, decoder
        self.sample_rate = require_int("AudioSource.sample_rate [Hz]", sample_rate, MIN_RATE, MAX_RATE)
        self.n_channels = require_int("AudioSource.n_channels", n_channels, 1)
        self.frames = None if frames is None else require_int("AudioSource.frames", frames, 0)

    def blocks(self, size: int = BLOCK) -> Iterator[np.ndarray]:
        """The samples in order, one block at a time.

        Parameters
        ----------
        size : int
            Largest number of samples per channel in a block (default :data:`BLOCK`).

        Yields
        ------
        ndarray
            float64 blocks of shape ``(n, n_channels)`` with ``n <= size`` [full scale 1].

        Raises
        ------
        LifterError
            When ``size`` is not a whole number >= 1, the source was not opened by
            :func:`open_audio` (it has no samples), the data cannot be decoded part way, or a
            file holds fewer frames than its header declares (truncated).
        """
        return self._blocks(require_int("blocks: size (samples per block)", size, 1))

    def _blocks(self, size: int) -> Iterator[np.ndarray]:
        raise LifterError(f"{self.name}: this AudioSource holds no samples; open a recording with open_audio")

    @property
    def lossy(self) -> bool:
        """True when a priming delay may shift every time (see the module docstring)."""
        return _is_lossy(self.codec, self.subtype)

    @property
    def duration(self) -> float | None:
        """Length of the recording [s], or None when the container does not say."""
        return None if self.frames is None else self.frames / self.sample_rate


class _ArraySource(AudioSource):
    def __init__(self, data: np.ndarray, sample_rate: int, name: str, subtype: str):
        self.data, self.sample_rate, self.name, self.subtype = data, sample_rate, name, subtype
        self.n_channels, self.frames = data.shape[1], data.shape[0]
        self.codec, self.decoder = "pcm", "array"

    def _blocks(self, size: int) -> Iterator[np.ndarray]:
        for i in range(0, self.frames, size):
            yield self.data[i:i + size]


class _SoundfileSource(AudioSource):
    def __init__(self, opener, name: str):
        import soundfile as sf

        self._opener, self.name, self.decoder = opener, name, "soundfile"
        try:
            with sf.SoundFile(opener()) as f:
                self.sample_rate, self.n_channels = int(f.samplerate), int(f.channels)
                self.frames, self.subtype, self.codec = int(f.frames), f.subtype, f.format
        except (sf.LibsndfileError, RuntimeError, TypeError, ValueError) as exc:
            raise _Unreadable(_short_error(exc)) from None

    def _blocks(self, size: int) -> Iterator[np.ndarray]:
        import soundfile as sf

        got = 0
        try:
            with sf.SoundFile(self._opener()) as f:
                while True:
                    b = f.read(size, dtype="float64", always_2d=True)
                    if b.shape[0] == 0:
                        break
                    got += b.shape[0]
                    yield b
        except (sf.LibsndfileError, RuntimeError) as exc:
            raise LifterError(f"{self.name} could not be decoded after {got} frames ({_short_error(exc)})") from None
        if self.frames > 0 and got < self.frames:
            raise LifterError(f"{self.name} is truncated: {got} of {self.frames} frames could be read")


class _PyAVSource(AudioSource):
    def __init__(self, opener, name: str):
        self._opener, self.name, self.decoder = opener, name, "pyav"
        av = _import_av()
        try:
            with av.open(opener(), mode="r") as c:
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

    def _blocks(self, size: int) -> Iterator[np.ndarray]:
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
    a = np.asarray(a)
    if np.issubdtype(a.dtype, np.integer):
        info = np.iinfo(a.dtype)
        if info.min == 0:  # unsigned 8-bit
            a = (a.astype(np.float64) - 128.0) / 128.0
        else:
            a = a.astype(np.float64) / max(abs(info.min), info.max)
    return np.ascontiguousarray(a.T, dtype=np.float64)


def _import_av():
    try:
        import av
    except ImportError:  # pragma: no cover - av is in environment.txt
        raise LifterError("reading this format needs PyAV: python -m pip install av") from None
    return av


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
    """Try soundfile, then PyAV; one line naming both reasons when neither can read it."""
    declared = _wav_declared_frames(head, total)
    if declared is not None and declared[1]:
        raise LifterError(f"{label} is truncated: its header declares {declared[0]} frames but the data stop early")
    # FFmpeg first where libsndfile cannot read the container, and for Ogg Opus, whose "pre-skip"
    # FFmpeg removes and libsndfile does not (every time would come 6.5 ms late)
    first_ffmpeg = _sniff_container(head) or (head[:4] == b"OggS" and b"OpusHead" in head[:200])
    decoders = (_PyAVSource, _SoundfileSource) if first_ffmpeg else (_SoundfileSource, _PyAVSource)
    reasons = []
    for dec in decoders:
        try:
            return dec(opener, label)
        except _Unreadable as exc:
            reasons.append(f"{'soundfile' if dec is _SoundfileSource else 'FFmpeg'}: {exc}")
    raise LifterError(f"{label} is not an audio file soundfile or FFmpeg can read ({'; '.join(reasons)})")


def open_audio(source, sample_rate: float | None = None, name: str | None = None) -> AudioSource:
    """Open a recording without decoding it.

    Parameters
    ----------
    source : path, bytes, binary file object or array
        A file (WAV, FLAC, AIFF, OGG/Vorbis, OGG/Opus, MP3, m4a/AAC, WebM/Opus, ...), its bytes,
        or samples of shape ``(n,)`` or ``(n, channels)`` (a channels-first ``(channels, n)``
        array with at most 32 rows is transposed). Integer samples are scaled to [-1, 1).
    sample_rate : float, optional
        Required for an array, ignored otherwise.
    name : str, optional
        The name used in messages.

    Returns
    -------
    AudioSource
        Checked: rate within 8-192 kHz, at least one channel. soundfile is tried first, PyAV
        (FFmpeg) first for MP4/m4a, WebM, raw AAC and Ogg Opus.

    Raises
    ------
    LifterError
        With one line naming the problem: a path that does not exist or is not a file, empty
        data, data neither decoder can read (both reasons given), a WAV file whose data stop
        before its header says, a sample rate outside 8-192 kHz, an array without a whole
        positive ``sample_rate`` or whose samples are not real numbers of shape ``(n,)`` or
        ``(n, channels)``, a ``name`` that is not a string, or a source of another type.
    """
    if name is not None and not isinstance(name, str):
        raise LifterError(f"name must be a string, got {type(name).__name__}")
    if isinstance(source, (np.ndarray, list, tuple)) and not (
            isinstance(source, (list, tuple)) and source and isinstance(source[0], (bytes, str))):
        return _array_source(source, sample_rate, name or "array")
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        label = name or path.name or str(path)
        require(path.exists(), f"{path} does not exist")
        require(path.is_file(), f"{path} is not a file")
        total = path.stat().st_size
        require(total > 0, f"{label} is empty (0 bytes)")
        with open(path, "rb") as f:
            head = f.read(1 << 16)
        src = _file_source(lambda: str(path), head, total, label)
    elif isinstance(source, (bytes, bytearray, memoryview)) or hasattr(source, "read"):
        if hasattr(source, "read"):
            label = name or getattr(source, "name", None) or "file object"
            raw = source.read()
            require(isinstance(raw, (bytes, bytearray)), f"{label} must be opened in binary mode")
        else:
            label = name or "uploaded file"
            raw = source
        raw = bytes(raw)
        require(len(raw) > 0, f"{label} is empty (0 bytes)")
        src = _file_source(lambda: io.BytesIO(raw), raw[: 1 << 16], len(raw), str(label))
    else:
        raise LifterError(f"cannot read audio from a {type(source).__name__}; give a path, bytes or a numpy array")
    require(MIN_RATE <= src.sample_rate <= MAX_RATE,
            f"{src.name}: sample rate {src.sample_rate} Hz is outside {MIN_RATE}-{MAX_RATE} Hz")
    return src


def _array_source(source, sample_rate, label: str) -> _ArraySource:
    require(sample_rate is not None, "a numpy array needs its sample_rate")
    sr = require_positive("sample_rate", sample_rate)
    require(float(sr).is_integer(), f"sample_rate must be a whole number of Hz, got {sr:g}")
    raw = np.asarray(source) if not isinstance(source, np.ndarray) else source
    require(raw.dtype.kind in "biuf", f"the samples must be real numbers, got dtype {raw.dtype}")
    try:
        data = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise LifterError("the samples must be numbers") from None
    subtype = "float64"
    if raw.dtype.kind in "iu":
        info = np.iinfo(raw.dtype)
        data = (data - 128.0) / 128.0 if raw.dtype == np.uint8 else data / max(abs(info.min), info.max)
        subtype = str(raw.dtype)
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
    require(n / sample_rate >= MIN_DURATION_S,
            f"{label} is too short: {n / sample_rate * 1000:.1f} ms, need at least {MIN_DURATION_S * 1000:.0f} ms")


def check_finite(block: np.ndarray, offset: int, label: str) -> None:
    """Refuse NaN or infinite samples, naming the first one, and samples beyond :data:`MAX_SAMPLE`."""
    finite = np.isfinite(block)
    if not finite.all():
        bad = np.argwhere(~finite)[0]
        raise LifterError(f"{label} has NaN or infinite samples (first at sample {offset + bad[0]}, channel {bad[1]})")
    if block.size and float(np.abs(block).max()) > MAX_SAMPLE:
        bad = np.argwhere(np.abs(block) > MAX_SAMPLE)[0]
        raise LifterError(f"{label} has samples beyond {MAX_SAMPLE:g} in size (full scale is 1; first at sample "
                          f"{offset + bad[0]}, channel {bad[1]})")


def read_all(src: AudioSource) -> np.ndarray:
    """Every sample of ``src``, ``(n, channels)`` float64, checked for NaN and length."""
    parts, n = [], 0
    for b in src.blocks():
        check_finite(b, n, src.name)
        parts.append(b)
        n += b.shape[0]
    data = np.concatenate(parts) if parts else np.zeros((0, src.n_channels))
    check_duration(data.shape[0], src.sample_rate, src.name + getattr(src, "layout", ""))
    return data


def load_recording(source, sample_rate: float | None = None, channel: int | str | None = None,
                   channel_names: tuple[str, ...] | None = None, name: str | None = None) -> Recording:
    """Read a recording and return one channel as a :class:`Recording`.

    Parameters
    ----------
    source : path, bytes, file object or array
        See :func:`open_audio` (formats, arrays, channels-first arrays).
    sample_rate : float, optional
        Required for an array.
    channel : int, str or None
        ``None``/``"auto"`` picks the most impulsive channel (the one with the impacts); an int
        picks by index; ``"left"``/``"right"`` or a name from ``channel_names`` picks by name.
    channel_names : tuple of str, optional
        Names of the channels, in order.
    name : str, optional
        The name used in messages.

    Returns
    -------
    Recording
        The chosen channel, read whole.

    Raises
    ------
    LifterError
        With one line naming the problem: everything :func:`open_audio` refuses, and also NaN
        or infinite samples or samples beyond :data:`MAX_SAMPLE` in size (the first is named), a recording shorter than
        :data:`MIN_DURATION_S`, an unknown channel name or index, and a silent (constant)
        channel.
    """
    src = open_audio(source, sample_rate, name)
    data = read_all(src)
    idx = pick_channel(data, src.sample_rate, channel, channel_names, src.name)
    x = np.ascontiguousarray(data[:, idx], dtype=float)
    require(float(x.max() - x.min()) > 1e-6,
            f"{src.name} is silent (channel {idx} is constant){getattr(src, 'layout', '')}")
    return Recording(x, src.sample_rate, idx, src.n_channels, src.name, src.subtype, src.codec)


def impact_score(x: np.ndarray, sample_rate: int) -> float:
    """How impulsive a channel is: peak band energy (2 ms frames) over its median."""
    high = min(10_000.0, 0.45 * sample_rate)
    from scipy import signal as sps  # here, not at the top: scipy.signal takes 0.5 s to import
    sos = sps.butter(2, [300.0, high], btype="bandpass", fs=sample_rate, output="sos")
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
        require(float(channel).is_integer(), f"channel must be a whole number, got {channel!r}")
        idx = int(channel)
    require(0 <= idx < n_channels, f"{label} has {n_channels} channel(s); channel {idx} does not exist (first is 0)")
    return idx


def pick_channel(data: np.ndarray, sample_rate: int, channel, channel_names, label: str) -> int:
    """The channel to analyse: the one asked for, or the most impulsive one."""
    idx = resolve_channel(channel, channel_names, data.shape[1], label)
    if idx is not None:
        return idx
    if data.shape[1] == 1:
        return 0
    return int(np.argmax([impact_score(data[:, i], sample_rate) for i in range(data.shape[1])]))


__all__ = ["AudioSource", "MAX_RATE", "MAX_SAMPLE", "MIN_DURATION_S", "MIN_RATE", "Recording", "load_recording", "open_audio"]
