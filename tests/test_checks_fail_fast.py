"""Every check that takes one answer answers a function that returns None quickly: "Not yet", after
calling it at most twice, never by raising (a check that takes a number says it got a function)."""

from __future__ import annotations

import inspect

import pytest

from lifter_lib.course.checks._base import EXERCISES


def _one_answer_checks():
    for key, fn in EXERCISES.items():
        params = inspect.signature(fn).parameters.values()
        required = [p for p in params if p.default is p.empty and p.kind is not p.VAR_POSITIONAL]
        if len(required) == 1:
            yield pytest.param(fn, id=key)


@pytest.mark.parametrize("check", list(_one_answer_checks()))
def test_a_function_returning_none_is_called_at_most_twice(check):
    calls = []

    def returns_none(*args, **kwargs):
        calls.append(args)

    result = check(returns_none)
    assert not result and len(calls) <= 2, (len(calls), result)
    assert "None" in result.message or "function" in result.message, result.message
