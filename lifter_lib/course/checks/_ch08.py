"""Exercise checks of Chapter 8 (beyond the paper): robustness of the lifting loop."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import numpy as np

from ...errors import require_positive
from ...robustness import preset_with_gains, reach_bounces
from ...sim.batch import simulate_batch, vary
from ...sim.simulator import simulate
from ._base import CheckResult, compared, exercise, number, verdict


# ----- Exercise 8.1: bounces until the apex settles -------------------------------------------
def _library_settle(apex, Hr, tol):
    apex = np.asarray(apex, dtype=float)
    n = apex.size
    return reach_bounces(apex, np.arange(n, dtype=float), np.full(n, Hr), Hr, -1.0, tol)


def _unseen_sequences():
    """Apex sequences [m] the chapter never uses, with their Hr and band: a decaying oscillation,
    an overshoot from above, one that never settles, one settled from the start, one that
    settles only at the very end, one with a single late excursion below Hr."""
    k = np.arange(30)
    return [
        (0.3 - 0.08 * 0.8**k * np.cos(1.3 * k), 0.3, 0.005),
        (0.45 + 0.12 * 0.7**k, 0.45, 0.01),
        (0.25 + 0.02 * np.sin(0.9 * k), 0.25, 0.01),
        (np.full(12, 0.3) + 1e-4 * np.cos(k[:12]), 0.3, 0.002),
        (np.r_[np.full(10, 0.2), np.full(2, 0.25)], 0.25, 0.005),
        (np.r_[np.full(6, 0.4), 0.38, np.full(8, 0.401)], 0.4, 0.005),
    ]


def _outside(apex, Hr, tol):
    return np.nonzero(np.abs(np.asarray(apex) - Hr) > tol)[0]


def _slip_no_nan(apex, Hr, tol):
    bad = _outside(apex, Hr, tol)
    return float(bad[-1] + 1) if bad.size else 0.0


_SETTLE_SLIPS = (
    (lambda a, h, t: next((float(i) for i in np.nonzero(np.abs(np.asarray(a) - h) <= t)[0]), math.nan),
     "that is the first bounce inside the band; the ball may leave it again: count up to the bounce after the "
     "*last* one outside it"),
    (lambda a, h, t: (n := _slip_no_nan(a, h, t)) and (n - 1 if n - 1 < len(a) - 3 else math.nan),
     "off by one: the answer is the index of the last bounce outside the band plus one (the number of bounces "
     "before the ball stays inside)"),
    (lambda a, h, t: _library_settle(np.where(np.asarray(a) < h, h, a), h, t),
     "apexes below Hr count too: compare |apex - Hr| with tol"),
    (_slip_no_nan, "a run that leaves the band within its last three bounces has not settled: return nan"),
    (lambda a, h, t: float(_outside(a, h, t).size),
     "that counts the bounces outside the band; the question is when the ball stays inside"),
    (lambda a, h, t: float(next((i + 1 for i in _outside(np.asarray(a)[::-1], h, t)), 0.0)),
     "that counts from the wrong end (the last bounce backwards): count from the first bounce, up to "
     "the bounce after the last one outside the band"),
)


def _flag(v):
    """A bounce count with NaN ("not settled") as -1, so that it can be compared as a number."""
    v = np.asarray(v, dtype=float)
    return np.where(np.isnan(v), -1.0, v) if v.shape == () else v


# Exercise 8.1: fn(apex, Hr, tol) -> the bounces before every later apex stays within tol of Hr (0: all do;
# NaN: not settled, one of the last three apexes is outside the band)
ex8_settle_bounces = compared(
    "8.1", "settle_bounces", lambda: [{"apex": a, "Hr": h, "tol": t} for a, h, t in _unseen_sequences()],
    _library_settle, slips=_SETTLE_SLIPS, rel=0.0, abs_=1e-9, convert=_flag,
    what="the bounces to settle (-1 stands for nan: not settled)",
    right="your settle_bounces matches the library on {n} apex sequences you had not seen (decaying, overshooting, "
          "never settling, settled, late).")


# ----- Exercise 8.2: a success map of your settle measure, and the tolerated error in e ------------
def _settled_row(e_err: tuple, tol: float) -> np.ndarray:
    """Whether each run of paper §5's 16 s scenario with e_real = e + e_err keeps the ball and settles
    within ``tol`` of 0.4 m after the switch at 8 s (library's count), batched."""
    base = preset_with_gains()
    B = simulate_batch(vary(base, e_real=[base.c1.e + d for d in e_err]))
    ok = np.zeros(len(e_err), dtype=bool)
    for i in range(len(e_err)):
        if not B.lost[i]:
            c = B.collisions(i)
            ok[i] = not math.isnan(reach_bounces(c.apex, c.time, c.Hr, 0.4, 8.0, tol))
    return ok


@cache
def _tolerated(e_err: tuple, tol: float = 0.01) -> tuple[float, float, float]:
    """(below, above, first failure below): the reading of the scale-1 row, walking from 0 down
    (and up) the grid until the first run that does not settle."""
    ok = _settled_row(e_err, tol)
    d = np.asarray(e_err)

    def walk(side):
        idx = [i for i in np.argsort(np.abs(d)) if (d[i] <= 0 if side < 0 else d[i] >= 0)]
        last, first_bad = 0.0, math.nan
        for i in idx:
            if not ok[i]:
                first_bad = abs(float(d[i]))
                break
            last = abs(float(d[i]))
        return last, first_bad
    (below, bad), (above, _) = walk(-1), walk(+1)
    return below, above, bad


@exercise("8.2", "tolerated")
def ex8_tolerated_e_error(e_err, answer, tol: float = 0.01) -> CheckResult:
    """Exercise 8.2: the largest error in e *below* nominal (e_real = e - d, as a positive d) up to
    which every run of your map's grid at gain scale 1 keeps the ball and settles within ``tol``
    of 0.4 m after the switch. The check re-runs that row with the library (batched) on your grid."""
    try:
        grid = tuple(float(v) for v in np.ravel(np.asarray(e_err, dtype=float)))
    except (TypeError, ValueError):
        return verdict("pass your grid of e errors (numbers) first, then your reading.", "")
    if not any(abs(v) < 1e-12 for v in grid):
        return verdict("your grid of e errors should hold 0 (the nominal e), where the "
                       "reading starts.", "")
    below, above, bad = _tolerated(grid, require_positive("tol", tol))
    step = min((abs(a - b) for a, b in zip(sorted(grid), sorted(grid)[1:], strict=False) if abs(a - b) > 0), default=1.0)
    numeric = isinstance(answer, (int, float, np.integer, np.floating)) and not isinstance(answer, bool)
    return number("tolerated", abs(float(answer)) if numeric else answer, below, rel=0.0, abs_=step / 4,
                  what="the tolerated e error",
                  hint="(The tolerance is a quarter of your grid step.) Read the row at gain scale 1 from e error 0 "
                       "downwards (e_real below e) and stop at the first run that is lost or never settles; the answer "
                       "is the last error before it, as a positive number.",
                  slips=[(above, "that is the side above nominal (e_real above e); the question is the side below"),
                         (bad, "that is the first error that fails; the answer is the last one that passes")])


# ----- Exercise 8.3: the lowest voltage limit -------------------------------------------------
@cache
def _lowest_voltage(step: float = 10.0, top: float = 150.0) -> float:
    """Going down from ``top`` in steps of ``step`` volts: the last limit at which Section 5's 16 s
    run (preset fig11, a = 1 rad/(V s^2)) still keeps the ball."""
    base = preset_with_gains()
    u = top
    while u - step > 0 and simulate(replace(base, motor=replace(base.motor, u_max=u - step))).status == "lifting":
        u -= step
    return u


@exercise("8.3", "u_lowest")
def ex8_lowest_voltage(answer_volts) -> CheckResult:
    """Exercise 8.3: the lowest voltage limit (a multiple of 10 V, scanning down from 150 V) at
    which Section 5's run keeps the ball for its 16 s."""
    want = _lowest_voltage()
    return number("u_lowest", answer_volts, want, rel=0.0, abs_=1e-9, what="the lowest voltage limit [V]",
                  hint="(It is exact, a multiple of 10 V.) Lower motor.u_max from 150 V in steps of 10 V "
                       "(dataclasses.replace) and keep the last value at which simulate(...).status is still "
                       "'lifting'.",
                  slips=[(want - 10.0, "that is the first limit at which the ball is lost; keep the last one that "
                                       "still lifts")])
