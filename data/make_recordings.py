"""Regenerate every synthesized recording in this folder, bit for bit.

    python data/make_recordings.py            # writes into data/ (next to this script)
    python data/make_recordings.py OUTDIR     # writes somewhere else (the tests use a temp folder)

Each recording X.wav gets X.json beside it: the ground truth it was rendered from (impact times
and speeds, e, sample rate, seed, the sound model). Nothing here is measured: these are
SYNTHESIZED recordings, made by lifter_lib.synth from the physics described in data/README.md.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import numpy as np
import soundfile as sf

from lifter_lib.ball import Ball
from lifter_lib.kinematics import Linkage
from lifter_lib.synth import PlateSound, drop_impacts, render

SAMPLE_RATE = 48_000


def _write(out: Path, stem: str, samples: np.ndarray, truth: dict) -> list[Path]:
    wav = out / f"{stem}.wav"
    sf.write(wav, samples, SAMPLE_RATE, subtype="PCM_16", format="WAV")
    js = out / f"{stem}.json"
    js.write_text(json.dumps(truth, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return [wav, js]


def drop_test(out: Path) -> list[Path]:
    """Fig. 2: a ball released from 0.30 m onto the plate at rest, e = 0.65, with air drag."""
    seed, e, h0, ball, sound = 2005, 0.65, 0.30, Ball(drag=True), PlateSound()
    times, speeds = drop_impacts(h0, e, ball, release_time=0.2)
    x = render(times, speeds, SAMPLE_RATE, duration=1.8, seed=seed, sound=sound)
    truth = {
        "synthesized": True, "what": "drop test on the plate at rest (like Fig. 2)",
        "sample_rate": SAMPLE_RATE, "seed": seed, "e": e, "drop_height_m": h0, "release_time_s": 0.2,
        "channels": ["microphone"], "subtype": "PCM_16",
        "impact_times_s": times.tolist(), "impact_speeds_mps": speeds.tolist(),
        "ball": dataclasses.asdict(ball), "sound": dataclasses.asdict(sound),
    }
    return _write(out, "drop_test", x, truth)


def lifting_impacts(omega: float, e: float, drop_height: float, release_time: float, duration: float,
                    linkage: Linkage | None = None, theta0: float = 0.0, g: float = 9.81):
    """A ball on a plate driven by Eq. 1 at constant crank speed ``omega`` [rad/s].

    Heights are measured from the plate's lowest point. The ball flies exactly (no drag) between
    hits; at a hit it leaves with v_out = (1 + e) v_plate - e v_in (plate far heavier than the
    ball, Eq. 13). Hits are found by scanning the gap ball - plate in 0.1 ms steps and refining
    the sign change by bisection. Returns hit times, relative impact speeds |v_in - v_plate|.
    """
    linkage = linkage or Linkage()

    def plate(t):
        return linkage.displacement(theta0 + omega * t)

    def plate_v(t):
        return linkage.plate_speed(theta0 + omega * t, omega)

    t_hit, y_hit, v_hit = release_time, drop_height, 0.0
    times, rel = [], []
    step = 1e-4
    while True:
        ts = t_hit + step * np.arange(1, int(2.0 / step))
        gap = y_hit + v_hit * (ts - t_hit) - 0.5 * g * (ts - t_hit) ** 2 - plate(ts)
        below = np.flatnonzero(gap <= 0)
        if below.size == 0:
            raise RuntimeError("no hit within 2 s")
        j = below[0]
        lo, hi = (ts[j - 1] if j > 0 else t_hit), ts[j]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            gm = y_hit + v_hit * (mid - t_hit) - 0.5 * g * (mid - t_hit) ** 2 - plate(mid)
            lo, hi = (mid, hi) if gm > 0 else (lo, mid)
        t = 0.5 * (lo + hi)
        if t > release_time + duration:
            break
        v_in = v_hit - g * (t - t_hit)
        vp = plate_v(t)
        times.append(t)
        rel.append(abs(v_in - vp))
        t_hit, y_hit, v_hit = t, float(plate(t)), (1 + e) * vp - e * v_in
    return np.array(times), np.array(rel)


def lifting_run(out: Path) -> list[Path]:
    """Fig. 3 (a stand-in): constant crank speed, microphone + plate-position channels."""
    seed, e, omega, h0, duration = 1993, 0.65, 17.0, 0.25, 4.0
    link = Linkage()
    times, rel = lifting_impacts(omega, e, h0, 0.2, duration - 0.4, link)
    n = int(round(duration * SAMPLE_RATE))
    t = np.arange(n) / SAMPLE_RATE
    pos = link.displacement(omega * t)
    x = render(times, rel, SAMPLE_RATE, duration=duration, seed=seed, plate_position=pos,
               position_range=(0.0, link.stroke))
    truth = {
        "synthesized": True,
        "what": "constant-speed lifting run (a stand-in for Fig. 3): plate by Eq. 1 at constant crank "
                "speed, ball in exact drag-free flight between hits, v_out = (1+e) v_plate - e v_in",
        "sample_rate": SAMPLE_RATE, "seed": seed, "e": e, "crank_speed_rad_s": omega,
        "crank_angle_at_t0_rad": 0.0, "drop_height_m": h0, "release_time_s": 0.2,
        "heights_from": "plate's lowest point",
        "channels": ["microphone", "plate position (potentiometer-like, -0.9 at the lowest point, +0.9 at the top)"],
        "subtype": "PCM_16",
        "impact_times_s": times.tolist(), "impact_speeds_mps": rel.tolist(),
        "linkage": dataclasses.asdict(link), "sound": dataclasses.asdict(PlateSound()),
    }
    return _write(out, "lifting_run", x, truth)


def make_all(out) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return drop_test(out) + lifting_run(out)


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    for p in make_all(target):
        print(p.name, p.stat().st_size, "bytes")
