"""Run inside a notebook's kernel by ``instructor_support.run_solution`` (with ``runpy.run_path``),
before the notebook's first cell: :func:`install` wraps the check of every numbered exercise in the
registry that ``checks.check("N.M", ...)`` reads.

Each call of a check in the notebook then also tries the check's wrong answers, right there in
the kernel, with the call's own arguments (which may be functions the notebook defined), and
appends one JSON-ready record to the list that :func:`install` returns::

    {"check", "ok", "is_result", "message",            # the exercise ("1.2"); what the call returned
     "wrong": [{"args", "ok", "is_result", "message"}], # each wrong answer's verdict
     "error"}                                           # why the wrong answers could not be made

The wrong answers are the exercise's in tests/check_wrong_answers.py, else the check's own slips
(``wrong_answers(*args)``), plus a value that is not a number; or by default the last argument (the
answer) off by 10 % (by +1 where it is 0) and a value that is not a number. The wrapped check returns what the check returned, so the notebook runs as usual.
"""

from __future__ import annotations

import functools
import re
import runpy
from pathlib import Path

import numpy as np

NOT_A_NUMBER = "not a number"
#: exercise -> its wrong answers (loaded by path: this file also runs in a notebook's kernel)
WRONG = runpy.run_path(str(Path(__file__).with_name("check_wrong_answers.py")))["WRONG"]


def wrong_calls(fn, args: tuple, kwargs: dict) -> list[tuple[tuple, dict]]:
    """The ``(args, kwargs)`` of the wrong answers of a call ``fn(*args, **kwargs)`` (module doc)."""
    make = WRONG.get(getattr(fn, "exercise", None)) or getattr(fn, "wrong_answers", None)
    if make is not None:
        return [(tuple(w), {}) for w in make(*args, **kwargs)] + (
            [(args[:-1] + (NOT_A_NUMBER,), kwargs)] if args else [])
    if not args:
        raise AssertionError("the check takes no positional answer; give it wrong answers in tests/check_wrong_answers.py")
    head, answer = args[:-1], args[-1]
    try:
        a = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise AssertionError(f"answer {answer!r} is not numeric; give the check wrong answers in "
                             "tests/check_wrong_answers.py") from None
    off = np.where(a == 0, a + 1.0, a * 1.1)
    off = float(off) if off.ndim == 0 else off
    return [(head + (off,), kwargs), (head + (NOT_A_NUMBER,), kwargs)]


def _verdict(res, result_type) -> dict:
    return {"ok": bool(res), "is_result": isinstance(res, result_type),
            "message": str(getattr(res, "message", res))}


def install() -> list[dict]:
    """Wrap every numbered exercise's check; return the list of records."""
    from lifter_lib.course.checks._base import EXERCISES, CheckResult

    records: list[dict] = []

    def wrap(name, fn):
        @functools.wraps(fn)
        def recorded(*args, **kwargs):
            res = fn(*args, **kwargs)
            rec = {"check": name, **_verdict(res, CheckResult), "wrong": [], "error": None}
            try:
                for wargs, wkw in wrong_calls(fn, tuple(args), kwargs):
                    rec["wrong"].append({"args": repr(wargs)[:200], **_verdict(fn(*wargs, **wkw), CheckResult)})
            except Exception as exc:  # noqa: BLE001 - reported to the test, the notebook goes on
                rec["error"] = f"{type(exc).__name__}: {exc}"[:500]
            records.append(rec)
            return res

        return recorded

    for key, fn in list(EXERCISES.items()):
        if re.fullmatch(r"\d+\.\d+", key):
            EXERCISES[key] = wrap(key, fn)
    return records
