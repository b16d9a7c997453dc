"""Check functions for the exercises: each says right or wrong, and gives a hint when wrong.

A check returns a :class:`CheckResult`; it is truthy when the answer is right, and it displays
itself in a notebook as one line. Checks compare against values computed from the library, with
a stated tolerance, never against a number typed in here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CheckResult:
    ok: bool
    message: str

    def __bool__(self) -> bool:
        return self.ok

    def __repr__(self) -> str:
        return ("✅ Correct: " if self.ok else "❌ Not yet: ") + self.message

    def _repr_markdown_(self) -> str:
        return ("**✅ Correct:** " if self.ok else "**❌ Not yet:** ") + self.message


def close_to(answer, expected, *, rel=1e-3, abs_=0.0, what="your answer", hint="") -> CheckResult:
    """Generic numeric check: ``answer`` within ``rel`` (relative) or ``abs_`` of ``expected``."""
    try:
        a = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        return CheckResult(False, f"{what} should be a number, got {answer!r}. {hint}".strip())
    e = np.asarray(expected, dtype=float)
    if a.shape != e.shape:
        return CheckResult(False, f"{what} should have shape {e.shape}, got {a.shape}. {hint}".strip())
    if not np.all(np.isfinite(a)):
        return CheckResult(False, f"{what} contains NaN or infinity. {hint}".strip())
    if np.allclose(a, e, rtol=rel, atol=abs_):
        return CheckResult(True, f"{what} matches ({_short(e)}).")
    return CheckResult(False, f"{what} = {_short(a)} is off. {hint}".strip())


def _short(x) -> str:
    x = np.asarray(x, dtype=float)
    if x.ndim == 0:
        return f"{float(x):.6g}"
    return np.array2string(x, precision=4, threshold=6)


# ----- Chapter 1 ---------------------------------------------------------------------------------
def ex1_stroke(answer_m) -> CheckResult:
    """Exercise 1.1: the stroke from the two folded/stretched positions of the linkage."""
    from .kinematics import Linkage

    k = Linkage()
    expected = math.sqrt((k.L2 + k.L1) ** 2 - k.L**2) - math.sqrt((k.L2 - k.L1) ** 2 - k.L**2)
    return close_to(answer_m, expected, rel=1e-6, what="the stroke [m]",
                    hint="At the extremes crank and rod lie on one line: |OP| = L2 ± L1, and P is at x = L.")


def ex1_rise_angle_deg(answer_deg) -> CheckResult:
    """Exercise 1.2: the crank angle swept while the plate rises, in degrees."""
    from .kinematics import Linkage

    k = Linkage()
    return close_to(answer_deg, math.degrees(k.rising_span), rel=1e-4, what="the rising span [deg]",
                    hint="Subtract the crank angle of the lowest point from that of the highest (both from atan2).")


def ex1_longer_rod_stroke(L2, answer_m) -> CheckResult:
    """Exercise 1.3: the stroke for another rod length L2 (the linkage must still close)."""
    from .kinematics import Linkage

    k = Linkage(L2=L2)
    return close_to(answer_m, k.stroke, rel=1e-6, what=f"the stroke for L2 = {L2} m",
                    hint="Use Linkage(L2=...) or the folded/stretched positions again.")


# ----- Chapter 4 ---------------------------------------------------------------------------------
def _drop_test_first_impact():
    import json
    from pathlib import Path

    from .acoustics import detect_impacts, load_recording

    data = Path(__file__).resolve().parents[1] / "data"
    truth = json.loads((data / "drop_test.json").read_text())
    t1 = float(detect_impacts(load_recording(data / "drop_test.wav")).times[0])
    return t1, truth["release_time_s"], truth["drop_height_m"]


def ex4_g_from_fall(answer_mps2) -> CheckResult:
    """Exercise 4.1: g from the fall time (release to first detected impact) and the drop height."""
    t1, t0, h = _drop_test_first_impact()
    expected = 2 * h / (t1 - t0) ** 2
    return close_to(answer_mps2, expected, rel=2e-3, what="g from the fall [m/s²]",
                    hint="Fall from rest without drag: h = g t²/2, with t = first detected impact − release time.")


def ex4_e_first_ratio(answer) -> CheckResult:
    """Exercise 4.2: e from the first two intervals of the drop test (T1/T0)."""
    from pathlib import Path

    from .acoustics import detect_impacts, load_recording

    data = Path(__file__).resolve().parents[1] / "data"
    t = detect_impacts(load_recording(data / "drop_test.wav")).times
    expected = (t[2] - t[1]) / (t[1] - t[0])
    return close_to(answer, expected, rel=1e-4, what="T(1)/T(0)",
                    hint="Take the detected times t0, t1, t2 and divide (t2 - t1) by (t1 - t0).")
