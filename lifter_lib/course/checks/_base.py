"""What every exercise check is built from: the verdict, the numeric comparison and the registry
that :func:`check` reads (each chapter module registers its checks with :func:`exercise`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _student


@dataclass(frozen=True)
class CheckResult:
    """The verdict of an exercise check: truthy when the answer is right, with one line for the student."""

    ok: bool
    message: str

    def __post_init__(self):
        object.__setattr__(self, "ok", bool(self.ok))

    def __bool__(self) -> bool:
        return self.ok

    def __repr__(self) -> str:
        return ("✅ Correct: " if self.ok else "❌ Not yet: ") + self.message

    def _repr_markdown_(self) -> str:
        return ("**✅ Correct:** " if self.ok else "**❌ Not yet:** ") + self.message


def verdict(failure: str | None, right: str) -> CheckResult:
    """Right (saying ``right``) when ``failure`` is None, else wrong saying ``failure``."""
    return CheckResult(failure is None, right if failure is None else failure)


def close_to(answer, expected, *, rel=1e-3, abs_=0.0, what="your answer", hint="") -> CheckResult:
    """``answer`` within ``rel`` (relative) or ``abs_`` of ``expected``, same shape, all finite.

    >>> close_to(0.0579, 0.05791, what="the stroke [m]")
    ✅ Correct: the stroke [m] matches (0.05791).
    """
    e = np.asarray(expected, dtype=float)
    if answer is None:
        return CheckResult(False, f"{what} is None: give the value the cell computed (is an assignment or "
                                  f"a `return` missing?). {hint}".strip())
    try:
        a = np.asarray(answer, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return CheckResult(False, f"{what} should be a number, got {answer!r}. {hint}".strip())
    if a.shape != e.shape:
        return CheckResult(False, f"{what} should have shape {e.shape}, got {a.shape}. {hint}".strip())
    if not np.all(np.isfinite(a)):
        return CheckResult(False, f"{what} contains NaN or infinity. {hint}".strip())
    if np.allclose(a, e, rtol=rel, atol=abs_):
        return CheckResult(True, f"{what} matches ({_student.short(e, 4)}).")
    tol = f"relative {rel:g}" + (f", absolute {abs_:g}" if abs_ else "")
    return CheckResult(False, f"{what} = {_student.short(a, 4)} is off by more than the tolerance ({tol}). "
                              f"{hint}".strip())


def number(name: str, answer, expected, *, rel: float, abs_: float = 0.0, what: str, hint: str = "",
           slips=()) -> CheckResult:
    """A numeric answer against ``expected``: says too large or too small, and the slip ``(value, hint)`` it matches."""
    tol = f"rel {rel:g}" + (f", abs {abs_:g}" if abs_ else "")
    if answer is None or callable(answer) or isinstance(answer, (str, bytes, dict)):
        return CheckResult(False, f"`{name}` is {_student.describe(answer)}; it should be a number, {what}"
                                  + (" (was it assigned? a function that prints returns None)" if answer is None else ""))
    res = close_to(answer, expected, rel=rel, abs_=abs_, what=what)
    if not res and np.shape(answer) == np.shape(expected) and np.all(np.isfinite(np.asarray(answer, float))):
        a, e = np.asarray(answer, dtype=float), np.asarray(expected, dtype=float)
        way = ("too large" if a > e else "too small") if a.ndim == 0 else "off"
        likely = next((h for v, h in slips if np.allclose(a, v, rtol=max(rel, 1e-6), atol=abs_)), "")
        return CheckResult(False, f"{what} = {_student.short(a)} is {way} (tolerance {tol}). "
                                  + (f"Likely: {likely}." if likely else hint))
    return res if res else CheckResult(False, f"{res.message} {hint}".strip())


# ----- the registry ----------------------------------------------------------------------------------
#: exercise key ("6.2") -> its check; each check has ``what``, the student's name for the answer.
EXERCISES: dict = {}


def exercise(key: str, what: str | None, slips=None):
    """Decorator: register the check of Exercise ``key``; its ``slips`` (each a wrong function and its
    hint) are the wrong answers it must reject, ``fn.wrong_answers(*args)`` -> argument tuples."""
    def register(fn):
        fn.exercise, fn.what = key, what
        if slips is not None:
            fn.wrong_answers = lambda *args, **kwargs: [(s,) for s, _ in slips]
        EXERCISES[key] = fn
        return fn
    return register


def compared(key: str, name: str, cases, reference, *, right: str, slips=(), **options):
    """Register the check of Exercise ``key``: the student's function ``name`` against ``reference`` on
    ``cases`` (:func:`_student.first_failure`, with ``options``); ``right`` may say ``{n}``, the number of cases."""
    def run(fn) -> CheckResult:
        todo = cases() if callable(cases) else cases
        with np.errstate(all="ignore"):
            failure = _student.first_failure(fn, todo, reference, name=name, slips=slips, **options)
        return verdict(failure, right.format(n=len(todo)))
    run.__name__ = run.__qualname__ = f"check_{key}"
    return exercise(key, name, slips=slips)(run)


def check(exercise: str, *args, **kwargs) -> CheckResult:
    """Check your answer to an exercise: ``checks.check("6.2", my_prediction)``.

    Parameters
    ----------
    exercise : str
        The exercise's number as the chapter prints it, e.g. ``"1.2"`` (``"9.run"``: the whole run
        of Chapter 9).
    *args, **kwargs
        What the exercise's check cell passes: your function or your value, and any setting it names.

    Returns
    -------
    CheckResult
        Truthy when right; it shows itself as one line, with what is off and the likely slip when
        it is not.
    """
    fn = EXERCISES.get(exercise) if isinstance(exercise, str) else None
    if fn is None:
        chapter = str(exercise).split(".")[0]
        same = sorted((k for k in EXERCISES if k.split(".")[0] == chapter), key=lambda k: k.zfill(6))
        known = (f"Chapter {chapter}'s checked exercises are {', '.join(same)}" if same
                 else f"the checked exercises are {', '.join(EXERCISES)}")
        return CheckResult(False, f"there is no check for exercise {exercise!r}: {known} "
                                  "(give the number as a string, checks.check(\"1.2\", answer)).")
    res = fn(*args, **kwargs)
    if fn.what is not None:
        _student.record(exercise, fn.what, res.ok)
    return res
