"""Helpers that let one formula run on Python floats (fast, for the scalar simulator) or on numpy
arrays (the batch and the plots): ``math`` and plain Python for floats, numpy otherwise."""

from __future__ import annotations

import math

import numpy as np


def lib(x):
    """``math`` for a Python float, ``numpy`` for anything else."""
    return math if type(x) is float else np


def where(cond, a, b):
    """``a`` where ``cond`` holds, else ``b`` (``np.where`` for arrays)."""
    if type(cond) is bool:
        return a if cond else b
    return np.where(cond, a, b)


def clip(x, lo, hi):
    """``x`` limited to ``[lo, hi]``."""
    if type(x) is float:
        return min(max(x, lo), hi)
    return np.clip(x, lo, hi)


def maximum(a, b):
    """The larger of ``a`` and ``b``, elementwise."""
    if type(a) is float and type(b) is float:
        return a if a >= b else b
    return np.maximum(a, b)


def floor(x):
    """``floor(x)`` as a float (an array for arrays)."""
    if type(x) is float:
        return float(math.floor(x)) if math.isfinite(x) else x  # inf and NaN stay (as numpy's floor)
    return np.floor(x)


def rint(x):
    """``x`` rounded to the nearest integer, halves to even (as ``np.round``)."""
    if type(x) is float:
        return float(round(x)) if math.isfinite(x) else x  # inf and NaN stay (as numpy's round)
    return np.round(x)


def nonfinite(x):
    """Elementwise: True where ``x`` is NaN or infinite."""
    return not math.isfinite(x) if type(x) is float else ~np.isfinite(x)

