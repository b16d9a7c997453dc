"""The exercise checks: ``checks.check("6.2", my_prediction)`` says right or wrong, and why.

A check compares your function (on cases the chapter never shows) or your value with the library,
to a stated tolerance, and names the likely slip; its :class:`~._base.CheckResult` shows itself as
one line. The checks live in one private module per chapter (``_ch01`` ... ``_ch09``), each
registered under the exercise number the chapter prints.
"""

from __future__ import annotations

from . import _ch01, _ch02, _ch03, _ch04, _ch05, _ch06, _ch07, _ch08, _ch09, _student  # noqa: F401 - they register
from ._base import check
from ._student import NotSolvedYet

_student.install()  # in a notebook: after a "Not yet", a later failing cell names the exercise

__all__ = ["check", "NotSolvedYet"]
