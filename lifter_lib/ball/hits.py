"""The next hit of the ball and the moving plate inside one sample (Sections 4-5).

A hit is a zero of the gap ``ball(t) - plate(t)``: a sign change over the sample, or a grazing
minimum at or below zero; Newton's method refines it inside its bracket.
"""

from __future__ import annotations

import math

import numpy as np

#: The default tolerance of the hit times [s].
XTOL = 1e-13


def next_hit(gap, t0: float, t1: float, xtol: float = XTOL):
    """The first time in ``[t0, t1]`` at which the ball meets the plate (Sections 4-5), or ``None``.

    Parameters
    ----------
    gap : callable
        ``gap(t) -> (g, dg)``: the ball's height minus the plate's [m] and its rate [m/s] at time
        ``t`` (Python floats).
    t0, t1 : float
        The interval, typically one sample (or its part after the last hit) [s].
    xtol : float, optional
        Tolerance of the hit time [s].

    Returns
    -------
    float or None
        The hit time to ``xtol``; ``t0`` when the ball is not above the plate at ``t0``; ``None``
        when they do not meet.

    Examples
    --------
    A ball falling from 5 cm at 1 m/s onto a plate resting at height 0:

    >>> from lifter_lib.ball import flight
    >>> def gap(t):
    ...     return flight(0.05, -1.0, t)
    >>> round(next_hit(gap, 0.0, 0.1), 9)
    0.041537209
    >>> next_hit(gap, 0.0, 0.01) is None
    True
    """
    g1, d1 = gap(t1)
    if g1 > 0.0 and d1 <= 0.0:  # still closing in at the end, above the plate: no hit yet
        return None
    g0, d0 = gap(t0)
    if g1 > 0.0:
        if d0 >= 0.0:  # moving apart all along (the slope has no zero): no grazing minimum
            return None

        def slope(t, _):  # the gap's rate, on the one-entry arrays of the search
            return np.array([gap(float(t[0]))[1]])

        ends = (np.array([v]) for v in (t0, t1, d0, d1))
        tm = float(_slope_roots(slope, *ends, xtol)[0])
        g1 = gap(tm)[0]
        if g1 > 0.0:
            return None
        t1 = tm
    if g0 <= 0.0:
        return t0
    if g1 == 0.0:
        return t1
    return _newton1(gap, t0, t1, g0, g1, xtol)


def _newton1(gap, a: float, b: float, ga: float, gb: float, xtol: float) -> float:
    """Safeguarded Newton on ``gap`` in the bracket ``[a, b]`` (``ga > 0 > gb``), one run."""
    t = a + (b - a) * ga / (ga - gb)
    for _ in range(60):
        f, df = gap(t)
        if f == 0.0:
            return t
        a, b = (t, b) if f > 0.0 else (a, t)
        step = f / df if df != 0.0 else math.inf
        if abs(step) < xtol:  # Newton has converged (its next step is below the tolerance)
            return min(max(t - step, a), b)
        tn = t - step
        if not a < tn < b:
            tn = 0.5 * (a + b)
        if b - a < xtol:
            return tn
        t = tn
    return t


def next_hits(gap, t0, t1, xtol: float = XTOL):
    """:func:`next_hit` for many runs at once (the batched simulator and the open-loop scan)."""
    t0 = np.asarray(t0, dtype=float)
    t1 = np.asarray(t1, dtype=float)
    out = np.full(t0.shape, np.nan)
    below = np.zeros(t0.shape, dtype=bool)
    every = np.arange(t0.size)
    g1, d1 = gap(t1, every)
    i = np.nonzero((g1 <= 0.0) | (d1 > 0.0))[0]  # the others are still closing in, above the plate
    if i.size == 0:
        return out, below
    g0, d0 = gap(t0[i], i)
    g1, d1, b = g1[i], d1[i], t1[i].copy()
    hit = g1 <= 0.0
    graze = np.nonzero(~hit & (d0 < 0.0))[0]
    if graze.size:
        j = i[graze]
        tm = _slope_roots(lambda t, k: gap(t, j[k])[1], t0[j], t1[j], d0[graze], d1[graze], xtol)
        gm = gap(tm, j)[0]
        touch = gm <= 0.0
        b[graze[touch]] = tm[touch]
        g1[graze[touch]] = gm[touch]
        hit[graze[touch]] = True
    low = hit & (g0 <= 0.0)
    out[i[low]] = t0[i[low]]
    below[i[low]] = True
    h = np.nonzero(hit & ~low)[0]
    if h.size:
        out[i[h]] = _newton(gap, i[h], t0[i[h]], b[h], g0[h], g1[h], xtol)
    return out, below


def _newton(gap, idx, a, b, ga, gb, xtol):
    """Safeguarded Newton on ``gap`` in the brackets ``[a, b]`` (``ga > 0 >= gb``), for the runs ``idx``."""
    exact = gb == 0.0
    out = b.copy()
    k = np.nonzero(~exact)[0]  # the entries still iterating, and their compact state
    a, b, idx = a[k], b[k], idx[k]
    t = a + (b - a) * ga[k] / (ga[k] - gb[k])
    for _ in range(60):
        if k.size == 0:
            break
        f, df = gap(t, idx)
        pos = f > 0.0
        a = np.where(pos, t, a)
        b = np.where(pos, b, t)
        step = f / np.where(df != 0.0, df, np.inf)
        conv = (np.abs(step) < xtol) | (f == 0.0)  # Newton's next step is below the tolerance
        tn = t - step
        t = np.where(conv, np.clip(tn, a, b), np.where((a < tn) & (tn < b), tn, 0.5 * (a + b)))
        done = conv | (b - a < xtol)
        out[k[done]] = t[done]
        keep = ~done
        k, a, b, t, idx = k[keep], a[keep], b[keep], t[keep], idx[keep]
    out[k] = t
    return out


def _slope_roots(slope, lo, hi, d_lo, d_hi, xtol):
    """The zeros of ``slope(t, k)`` in ``[lo, hi]`` for the entries ``k`` (``d_lo < 0 < d_hi``),
    by the Illinois method."""
    lo, hi, d_lo, d_hi = lo.copy(), hi.copy(), d_lo.copy(), d_hi.copy()
    side = np.zeros(lo.shape, dtype=int)
    t = 0.5 * (lo + hi)
    todo = np.arange(lo.size)
    for _ in range(100):
        k = todo
        tk = (lo[k] * d_hi[k] - hi[k] * d_lo[k]) / (d_hi[k] - d_lo[k])
        tk = np.where((lo[k] < tk) & (tk < hi[k]), tk, 0.5 * (lo[k] + hi[k]))
        t[k] = tk
        d = slope(tk, k)
        neg = d < 0.0
        d_hi[k] = np.where(neg & (side[k] == -1), 0.5 * d_hi[k], d_hi[k])
        d_lo[k] = np.where(~neg & (side[k] == 1), 0.5 * d_lo[k], d_lo[k])
        lo[k], d_lo[k] = np.where(neg, tk, lo[k]), np.where(neg, d, d_lo[k])
        hi[k], d_hi[k] = np.where(neg, hi[k], tk), np.where(neg, d_hi[k], d)
        side[k] = np.where(neg, -1, 1)
        todo = k[~((hi[k] - lo[k] < xtol) | (d == 0.0))]
        if todo.size == 0:
            break
    return t
