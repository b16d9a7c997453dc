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


# ----- Instructor tools (issue 7) ----------------------------------------------------------------
# tests/test_exercises.py runs every solution notebook, records each ``checks.ex...`` call (its
# arguments and result) and then calls the check again with wrong answers, which it must reject.
# By default a wrong answer is the last argument (the student's answer) perturbed by 10 % and a
# non-numeric value. A check whose answer is not a number says how to make wrong answers:
#
#     @wrong_answers(lambda L2, answer: [(L2, answer + 0.01)])
#     def exN_something(L2, answer): ...
def wrong_answers(make):
    """Decorator: ``make(*args)`` returns argument tuples that the check must reject.

    ``args`` are the arguments of a call that the check accepted in the solution notebook.
    """

    def mark(fn):
        fn.wrong_answers = make
        return fn

    return mark


def exercise_checks() -> dict:
    """Every check function of this module (names ``ex...``), by name, in source order."""
    import inspect
    import sys

    mod = sys.modules[__name__]
    found = [(inspect.getsourcelines(f)[1], n, f) for n, f in vars(mod).items()
             if n.startswith("ex") and n != "exercise_checks" and inspect.isfunction(f)
             and f.__module__ == __name__]
    return {n: f for _, n, f in sorted(found, key=lambda t: t[0])}
