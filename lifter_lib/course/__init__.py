"""The course: the chapter list and its navigation lines, the data folder and the "under test" flag.

The exercise checks are :mod:`lifter_lib.course.checks`; the capstone reads the student's own parts
with ``lifter_lib.course.parts.load()``.
"""

import os

from .chapters import CHAPTERS, DATA_DIR


def under_test() -> bool:
    """True when the notebook runs under the test command (``LIFTER_UNDER_TEST=1``).

    Returns
    -------
    bool
        Whether the environment variable ``LIFTER_UNDER_TEST`` is ``"1"``.
    """
    return os.environ.get("LIFTER_UNDER_TEST") == "1"


__all__ = ["CHAPTERS", "DATA_DIR", "under_test"]
