"""Every exercise check accepts the solution and rejects wrong answers.

Each solution notebook runs once per test session with nbclient (the ``solution_runs`` fixture,
tests/conftest.py), in a kernel where the check of every numbered exercise is
wrapped (tests/record_checks.py): each call is recorded with its verdict, and the check is called
again, right there, with wrong answers made from the call's own arguments. Then:

* the run is clean: no cell raised;
* every check call in a solution notebook returned a truthy :class:`CheckResult`;
* every numbered exercise's check is called, ``checks.check("N.M", ...)``, by at least one solution
  notebook of its own chapter (so a new chapter's checks are covered as soon as they exist);
* each accepted call, repeated with wrong answers, is rejected with a message (not an exception).
  The wrong answers are the exercise's in tests/check_wrong_answers.py, else the check's own slips
  (``wrong_answers``, made by the ``@exercise`` that registers it) or, by default, the last argument
  off by 10 % (by +1 where it is 0); a value that is not a number is always tried as well.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from instructor_support import repo_notebooks
from record_checks import NOT_A_NUMBER, WRONG, wrong_calls

from lifter_lib.course.checks._base import EXERCISES, close_to, exercise

NOTEBOOKS = repo_notebooks()
CHECKS = [key for key in EXERCISES if re.fullmatch(r"\d+\.\d+", key)]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_solution_notebook_passes_its_checks(solution_runs, path):
    run = solution_runs(path)
    assert not run.errors, f"{path.name}: cells that raised: {run.errors}"
    bad = [r for r in run.checks if not (r["is_result"] and r["ok"])]
    assert not bad, f"{path.name}: checks that did not accept the solution: {bad}"


def _accepted_calls(solution_runs, name):
    """The accepted calls of exercise ``name`` ("6.2") in its own chapter's notebook (other chapters'
    calls are checked by :func:`test_solution_notebook_passes_its_checks`)."""
    chapter = f"{int(name.split('.')[0]):02d}-"
    return [(p.name, r) for p in NOTEBOOKS if p.name.startswith(chapter)
            for r in solution_runs(p).checks if r["check"] == name and r["ok"]]


@pytest.mark.parametrize("name", CHECKS)
def test_check_accepts_a_solution_and_rejects_wrong_answers(solution_runs, name):
    calls = _accepted_calls(solution_runs, name)
    assert calls, f"exercise {name} is not called (and accepted) in any solution notebook"
    tried = 0
    for nb_name, rec in calls:
        assert rec["error"] is None, f"{nb_name}: the wrong answers of exercise {name}: {rec['error']}"
        for wrong in rec["wrong"]:
            assert wrong["is_result"], f"exercise {name} returned {wrong['message']!r} for {wrong['args']}"
            assert not wrong["ok"], f"exercise {name} accepted a wrong answer {wrong['args']}"
            assert wrong["message"].strip(), f"exercise {name} gave no message for a wrong answer"
            tried += 1
    assert tried >= 2


def test_default_wrong_answers_perturb_the_last_argument():
    def ex0_plain(a, b):
        return close_to(b, a)

    wrongs = wrong_calls(ex0_plain, (0.3, 0.05), {})
    assert wrongs[0][0][0] == 0.3 and wrongs[0][0][1] == pytest.approx(0.055)
    assert wrongs[1][0] == (0.3, NOT_A_NUMBER)
    assert wrong_calls(ex0_plain, (0.0,), {})[0][0] == (1.0,)
    assert np.allclose(wrong_calls(ex0_plain, (np.array([1.0, 2.0]),), {})[0][0][0], [1.1, 2.2])
    with pytest.raises(AssertionError, match="wrong answers"):
        wrong_calls(ex0_plain, ("a string answer",), {})


def test_exercise_decorator_registers_the_check_and_its_slips_as_wrong_answers():
    def slip(n):
        return n + 1

    try:
        @exercise("0.1", "n", slips=[(slip, "one too many")])
        def ex0_demo(fn):
            return close_to(fn(3), 3, what="n")

        assert EXERCISES["0.1"] is ex0_demo and ex0_demo.what == "n"
        assert ex0_demo(lambda n: n) and not ex0_demo(*ex0_demo.wrong_answers(None)[0])
        assert wrong_calls(ex0_demo, (None,), {}) == [((slip,), {}), ((NOT_A_NUMBER,), {})]
    finally:
        EXERCISES.pop("0.1", None)


def test_the_wrong_answers_table_names_registered_exercises():
    assert set(WRONG) <= set(EXERCISES)
