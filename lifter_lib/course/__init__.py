"""The course itself: the chapter list and navigation, the exercise checks, student versions and the
"under test" flag."""

import os

from .chapters import CHAPTERS, DATA_DIR, is_navigation_line, navigation, update_navigation


def under_test() -> bool:
    """True when the notebook runs under the test command (``LIFTER_UNDER_TEST=1``).

    Returns
    -------
    bool
        Whether the environment variable ``LIFTER_UNDER_TEST`` is ``"1"``.
    """
    return os.environ.get("LIFTER_UNDER_TEST") == "1"


__all__ = ["CHAPTERS", "DATA_DIR", "is_navigation_line", "navigation", "under_test", "update_navigation"]
