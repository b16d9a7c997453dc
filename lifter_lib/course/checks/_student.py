"""Calling a student's function, and what happens after a "Not yet".

:func:`call` runs the function once under a time limit and says in one sentence what went wrong;
:func:`first_failure` walks the hidden cases to the first failing one (naming a usual slip when it
explains the value); :data:`STATUS` remembers which exercises were checked, so that a later failing
cell names the exercise that is "Not yet" instead of showing a traceback.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import traceback

import numpy as np

from ...errors import LifterError

#: Seconds a student's function may take on one case before the check stops it.
TIME_LIMIT = 10.0

#: exercise -> (ok, the student's name for the function or answer), as last checked in this kernel.
STATUS: dict[str, tuple[bool, str]] = {}
_BLAMED: list[tuple[str, str]] = []  # the exercise the last failing cell was blamed on


class NotSolvedYet(LifterError):
    """A cell needs an exercise that the student has not solved yet (one line, no traceback).

    Parameters
    ----------
    exercise : str
        The exercise, e.g. ``"5.1"``.
    what : str
        The student's function or answer, e.g. ``"my_flight"``.
    detail : str, optional
        What went wrong in the cell.
    """

    def __init__(self, exercise: str, what: str, detail: str = ""):
        self.exercise, self.what = exercise, what
        tail = f" ({detail})" if detail else ""
        super().__init__(f"Exercise {exercise} is not solved yet: this cell uses `{what}`. "
                         f"Go back to Exercise {exercise}, fix it until its check says Correct, "
                         f"then run this cell again{tail}.")


class StudentFailure(Exception):
    """What went wrong when the student's function was called: one sentence in ``str()``."""


class _TimeUp(BaseException):
    """Raised inside the student's function when its time is up (not an Exception: a bare
    ``except Exception`` in the student's code cannot swallow it)."""


@contextlib.contextmanager
def _time_limit(seconds: float):
    """Interrupt the block after ``seconds`` (main thread, where signals are available)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return

    def ring(signum, frame):
        raise _TimeUp

    old = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def describe(value) -> str:
    """A few words on a value for a message: ``None``, ``a list of 2 items``, ``an array of shape (3,)``."""
    if value is None:
        return "None"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}" if value.ndim else f"{float(value):.6g}"
    if isinstance(value, (list, tuple)):
        return f"a {type(value).__name__} of {len(value)} item{'s' * (len(value) != 1)}"
    if isinstance(value, (bool, np.bool_)):
        return repr(bool(value))
    if isinstance(value, (int, float, np.number)):
        return f"{float(value):.6g}"
    return f"a {type(value).__name__}"


def call(fn, *args, name: str = "your function"):
    """``fn(*args)``, or :class:`StudentFailure` saying what went wrong."""
    if not callable(fn):
        raise StudentFailure(f"pass your function itself ({name}, without brackets), not {describe(fn)}")
    try:
        with _time_limit(TIME_LIMIT):
            return fn(*args)
    except NotImplementedError:
        raise
    except _TimeUp:
        raise StudentFailure(f"{name} took longer than {TIME_LIMIT:g} s on one case and was stopped "
                             "(an endless loop? a loop that never meets its stopping test?)") from None
    except Exception as exc:  # noqa: BLE001 - the student's code may fail in any way
        raise StudentFailure(f"{name} raised {type(exc).__name__}: {exc}") from None


def as_numbers(value, shape, *, name: str = "your function", what: str = "it"):
    """``value`` as a float array of ``shape``, or :class:`StudentFailure` naming what it is instead."""
    if value is None or isinstance(value, (str, bytes, dict)):
        raise StudentFailure(f"{name} returned {describe(value)} for {what}: it should return "
                             f"{'a number' if shape == () else f'numbers of shape {shape}'}"
                             + (" (is a `return` missing?)" if value is None else ""))
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise StudentFailure(f"{name} returned {describe(value)} for {what}, which is not a number") from None
    if a.shape != tuple(shape):
        want = "one number" if shape == () else f"shape {tuple(shape)}"
        raise StudentFailure(f"{name} returned {describe(value)} for {what}; it should be {want}")
    if not np.all(np.isfinite(a)):
        raise StudentFailure(f"{name} returned NaN or infinity for {what} ({short(a)})")
    return a


def short(x, precision=5) -> str:
    """A number, or an array shortened, for a message."""
    x = np.asarray(x, dtype=float)
    return f"{float(x):.6g}" if x.ndim == 0 else np.array2string(x, precision=precision, threshold=6)


def show_case(case: dict) -> str:
    """``h0 = 0.021, v0 = 1.87`` from ``{"h0": 0.021, "v0": 1.87}``, arrays shortened."""
    def one(v):
        if isinstance(v, np.ndarray) or isinstance(v, (int, float, np.number)):
            return short(v)
        return v.__name__ if callable(v) and hasattr(v, "__name__") else repr(v)
    return ", ".join(f"{k} = {one(v)}" for k, v in case.items())


def first_failure(fn, cases, reference, *, name, rel=1e-9, abs_=1e-12, slips=(), what="the result", convert=None):
    """The message for the first case on which ``fn`` fails, or None; ``convert`` turns each output
    (the reference's, the slips' and, when it can, the student's) into the numbers compared."""
    conv = convert or (lambda v: v)
    for i, case in enumerate(cases, 1):
        args = tuple(case.values())
        want = np.asarray(conv(reference(*args)), dtype=float)
        where = f"case {i} of {len(cases)} ({show_case(case)})"
        try:
            out = call(fn, *(a.copy() if isinstance(a, np.ndarray) else a for a in args), name=name)
        except StudentFailure as exc:
            return f"on {where}: {exc}."
        if convert is not None and not (out is None or isinstance(out, (str, bytes, dict))):
            with contextlib.suppress(TypeError, ValueError, IndexError):
                out = convert(out)
        try:
            got = as_numbers(out, want.shape, name=name, what=what)
        except StudentFailure as exc:
            return f"on {where}: {exc}." + _likely(slips, args, out, rel, abs_, conv)
        if np.allclose(got, want, rtol=rel, atol=abs_):
            continue
        tol = f"rel {rel:g}" + (f", abs {abs_:g}" if abs_ else "")
        return (f"on {where}: expected {what} {short(want)}, yours is {short(got)} (tolerance {tol})."
                + _likely(slips, args, got, rel, abs_, conv))
    return None


def _likely(slips, args, got, rel, abs_, conv) -> str:
    """`` Likely: <hint>.`` for the first slip that gives ``got`` on ``args``, else ``""``."""
    try:
        got = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return ""
    for slip, hint in slips:
        try:
            alt = np.asarray(conv(slip(*args)), dtype=float)
        except Exception:  # noqa: BLE001 - a slip may not be defined on every case
            continue
        if alt.shape == got.shape and np.allclose(got, alt, rtol=max(rel, 1e-6), atol=abs_):
            return f" Likely: {hint}."
    return ""


def record(exercise: str, what: str, ok: bool) -> None:
    """Note the verdict of ``exercise`` in this kernel (see :func:`_course_error_handler`)."""
    STATUS[exercise] = (bool(ok), what)


def pending() -> list[tuple[str, str]]:
    """The exercises checked in this kernel whose last verdict was "Not yet", in order."""
    return [(ex, what) for ex, (ok, what) in STATUS.items() if not ok]


def _unsolved_in(tb) -> tuple[str, str] | None:
    """The exercise (and its function's name) of the innermost call in the traceback ``tb`` to an
    exercise's function that has not been checked Correct in this kernel, if any."""
    from ._base import EXERCISES  # (the registry of the checks imports this module)

    names = {fn.what: ex for ex, fn in EXERCISES.items() if fn.what}
    found = None
    for frame, _ in traceback.walk_tb(tb):
        ex = names.get(frame.f_code.co_name)
        if ex is not None and not STATUS.get(ex, (False,))[0]:
            found = ex, frame.f_code.co_name
    return found


def _course_error_handler(shell, etype, evalue, tb, tb_offset=None):
    """IPython's custom exception handler: one course line instead of a traceback when the cell
    failed with :class:`NotSolvedYet`, in an exercise's function that is not Correct yet (a stub
    still raising NotImplementedError, say), or with any error while an exercise is "Not yet"."""
    if isinstance(evalue, NotSolvedYet):
        print(f"⛔ {evalue}")
        return None
    found, stub = _unsolved_in(tb), etype is NotImplementedError
    if stub and not found:  # a stub of the student version with no check of its own
        name = list(traceback.walk_tb(tb))[-1][0].f_code.co_name
        print("⛔ This cell is still to be written: replace `raise NotImplementedError()` with your answer, then run it."
              if name == "<module>" else f"⛔ `{name}` is not written yet (it still raises NotImplementedError): "
              "write it, run its cell, then run this cell again.")
        return None
    if not found and etype is NameError:  # most likely left undefined by the cell that failed last
        found = next(((ex, what) for ex, what in _BLAMED[-1:] if not STATUS.get(ex, (False,))[0]), None)
    found = found or next(iter(pending()), None)
    if found:
        detail = "it still raises NotImplementedError" if stub else f"{etype.__name__}: {evalue}"
        print(f"⛔ {NotSolvedYet(*found, detail[:200])}")
        _BLAMED[:] = [found]
        return None
    return shell.showtraceback((etype, evalue, tb), tb_offset=tb_offset)


def install() -> None:
    """Show course errors as one line in this IPython kernel (nothing happens outside IPython)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is not None:
        shell.set_custom_exc((Exception,), _course_error_handler)
