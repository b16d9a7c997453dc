"""The one error type for a problem a person can cause, and the few checks the library's doors use.

``LifterError`` is a ``ValueError``; the command line turns it into one line and exit code 2.
"""

from __future__ import annotations

import math
import sys

import numpy as np


class LifterError(ValueError):
    """A bad parameter, file or option, with a one-line message that names it.

    Parameters
    ----------
    *args
        The message, as for any exception (runs of white space in it become one space).
    """

    def __init__(self, *args):
        if len(args) == 1 and isinstance(args[0], str):
            args = (" ".join(args[0].split()),)
        super().__init__(*args)


def require(condition: bool, message: str) -> None:
    """Raise :class:`LifterError` with ``message`` unless ``condition`` holds."""
    if not condition:
        raise LifterError(message)


def _show(value) -> str:
    """A short repr for messages."""
    r = " ".join(repr(value).split())
    return r if len(r) <= 60 else r[:57] + "..."


def _is_real(value) -> bool:
    """True for an int or float (Python or numpy), not a bool."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def require_finite(name: str, value) -> float:
    """Return ``value`` as a float, or raise naming ``name`` if it is not a finite number."""
    if not _is_real(value):
        raise LifterError(f"{name} must be a number, got {_show(value)}")
    try:
        x = float(value)
    except OverflowError:  # an int too large for a float
        raise LifterError(f"{name} must be finite, got {_show(value)}") from None
    if not math.isfinite(x):
        raise LifterError(f"{name} must be finite, got {x}")
    return x


def require_positive(name: str, value) -> float:
    """Return ``value`` as a float, or raise naming ``name`` if it is not finite and > 0."""
    x = require_finite(name, value)
    if x <= 0:
        raise LifterError(f"{name} must be > 0, got {x}")
    return x


def require_int(name: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int, or raise naming ``name`` if it is not a whole number in ``[lo, hi]``."""
    if not (_is_real(value) and abs(value) <= sys.float_info.max and float(value).is_integer()):  # (finite, as a float too)
        raise LifterError(f"{name} must be a whole number, got {_show(value)}")
    n = int(value)
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        span = f"in [{lo}, {hi}]" if lo is not None and hi is not None else (f">= {lo}" if lo is not None else f"<= {hi}")
        raise LifterError(f"{name} must be a whole number {span}, got {_show(n)}")
    return n


def require_choice(name: str, value, choices) -> str:
    """Return ``value``, or raise naming ``name`` and the choices if it is not one of them."""
    if not (isinstance(value, str) and value in choices):
        raise LifterError(f"{name} must be one of {', '.join(repr(c) for c in choices)}, got {_show(value)}")
    return value


__all__ = ["LifterError"]
