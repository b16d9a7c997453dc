"""Synthesized microphone recordings of a ball on the plate (stand-ins for Fig. 2 and Fig. 3).

No recording of the paper's machine exists, so the course renders its own from physics:
:func:`drop_impacts` gives the impact times and speeds of a ball dropped on a plate at rest
(quadratic air drag, restitution e), and :func:`render` a microphone signal for them (damped
plate modes, an echo, noise, mains hum, DC offset, clipping; optionally a potentiometer channel).
The same arguments and seed give the same samples bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ball.flight import Ball
from ..errors import require


@dataclass(frozen=True)
class PlateSound:
    """How the plate and the microphone sound (a made-up but plausible model, used by :func:`render`)."""

    mode_hz: tuple[float, ...] = (1130.0, 2470.0, 3810.0, 5590.0)
    mode_decay_s: tuple[float, ...] = (0.006, 0.004, 0.003, 0.002)
    mode_gain: tuple[float, ...] = (1.0, 0.8, 0.6, 0.4)
    contact_s: float = 0.00005
    gain_per_mps: float = 0.18
    echo_delay_s: float = 0.018
    echo_gain: float = 0.4
    noise_rms: float = 0.0015
    hum_amplitude: float = 0.01
    hum_hz: float = 50.0
    dc_offset: float = 0.02
    clip: float | None = 0.95

    def __post_init__(self):
        n = len(self.mode_hz)
        require(n >= 1 and len(self.mode_decay_s) == n and len(self.mode_gain) == n,
                "PlateSound: mode_hz, mode_decay_s and mode_gain must have the same, non-zero length")
        for name in ("mode_hz", "mode_decay_s", "contact_s", "echo_delay_s", "hum_hz"):
            require(bool(np.all(np.asarray(getattr(self, name)) > 0)), f"PlateSound.{name} must be > 0")


def drop_impacts(drop_height: float, e: float, ball: Ball | None = None, release_time: float = 0.2,
                 min_interval: float = 0.004, max_impacts: int = 200):
    """Impact times [s] and speeds [m/s] of a ball dropped on a plate at rest."""
    if ball is None:
        ball = Ball(drag=True)
    require(0 < e < 1, f"e must be in (0, 1), got {e}")
    t_fall, v = ball.fall(drop_height)
    times = [release_time + float(t_fall)]
    speeds = [float(v)]
    while len(times) < max_impacts:
        T, v_land = ball.round_trip(e * speeds[-1])
        if T < min_interval:
            break
        times.append(times[-1] + float(T))
        speeds.append(float(v_land))
    return np.array(times), np.array(speeds)


def _impact_wave(tau: np.ndarray, sound: PlateSound, amp: float, phases: np.ndarray) -> np.ndarray:
    """The plate's response at times ``tau`` after the contact starts (0 for tau < 0)."""
    out = np.zeros_like(tau)
    on = tau >= 0
    t = tau[on]
    rise = 1.0 - np.exp(-t / sound.contact_s)
    w = np.zeros_like(t)
    for f, d, g, ph in zip(sound.mode_hz, sound.mode_decay_s, sound.mode_gain, phases, strict=True):
        w += g * np.exp(-t / d) * np.sin(2 * np.pi * f * t + ph)
    out[on] = amp * rise * w
    return out


def _add_impacts(x: np.ndarray, t: np.ndarray, t_imp, v_imp, sr: int, sound: PlateSound, rng):
    """Add every impact's plate response and its echo to ``x`` (samples at times ``t``), in place."""
    n = x.size
    tail = 8 * max(sound.mode_decay_s) + sound.echo_delay_s
    for ti, vi in zip(t_imp, v_imp, strict=True):
        phases = rng.uniform(-0.3, 0.3, len(sound.mode_hz))
        amp = sound.gain_per_mps * abs(vi) * rng.uniform(0.9, 1.1)
        if not (ti * sr < n and (ti + tail) * sr > -1):  # it reaches no sample
            continue
        i0 = max(0, int(np.floor(ti * sr)))
        i1 = min(n, int(np.ceil((ti + tail) * sr)) + 1)
        tau = t[i0:i1] - ti
        x[i0:i1] += _impact_wave(tau, sound, amp, phases)
        x[i0:i1] += _impact_wave(tau - sound.echo_delay_s, sound, amp * sound.echo_gain, phases[::-1])


def render(impact_times, impact_speeds, sample_rate: int = 48_000, duration: float | None = None,
           seed: int = 0, sound: PlateSound = PlateSound(), plate_position=None,
           position_range: tuple[float, float] = (0.0, 0.0579)) -> np.ndarray:
    """A synthesized microphone recording (and optionally a potentiometer channel, as in Fig. 3)."""
    t_imp = np.asarray(impact_times, dtype=float)
    v_imp = np.asarray(impact_speeds, dtype=float)
    require(t_imp.shape == v_imp.shape, "impact_times and impact_speeds must be 1-D and of equal length")
    sr = int(sample_rate)
    if duration is None:
        duration = (t_imp.max() if t_imp.size else 0.0) + 0.3
    n = int(round(duration * sr))
    rng = np.random.default_rng(seed)
    t = np.arange(n) / sr
    x = np.zeros(n)
    _add_impacts(x, t, t_imp, v_imp, sr, sound, rng)
    x += sound.noise_rms * rng.standard_normal(n)
    hum_phase = rng.uniform(0, 2 * np.pi)
    x += sound.hum_amplitude * (np.sin(2 * np.pi * sound.hum_hz * t + hum_phase)
                                + np.sin(2 * np.pi * 3 * sound.hum_hz * t + 2 * hum_phase) / 3)
    x += sound.dc_offset
    if sound.clip is not None:
        x = np.clip(x, -sound.clip, sound.clip)
    x = np.clip(x, -1.0, 1.0)
    if plate_position is None:
        return x
    return np.column_stack([x, _potentiometer(plate_position, n, *position_range, rng)])


def _potentiometer(plate_position, n: int, lo: float, hi: float, rng) -> np.ndarray:
    """The potentiometer channel of :func:`render`: ``lo..hi`` [m] mapped to [-0.9, 0.9], noisy."""
    p = np.asarray(plate_position, dtype=float)
    require(p.shape == (n,), f"plate_position must have one sample per audio sample ({n}), got {p.shape}")
    return np.clip(-0.9 + 1.8 * (p - lo) / (hi - lo) + 0.002 * rng.standard_normal(n), -1.0, 1.0)

