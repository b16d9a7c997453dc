"""Restitution and heights from the times between impacts (Section 2.1, the paper's e = 0.65).

With the plate at rest and no drag a flight launched at v lasts T = 2 v / g and the next launch
speed is e v, so T(k+1) = e T(k): log T(k) is a straight line in k of slope log e. The apex of a
flight of T is g T^2 / 8 (Eq. 16 read backwards). Only intervals enter, so a constant delay of
every time (a codec's priming delay) changes nothing. With air drag the flights of
:class:`~lifter_lib.ball.Ball` give each bounce's launch and landing speeds instead.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..ball.flight import Ball
from ..errors import require

#: The drop-test ball: a ping-pong ball with quadratic air drag (lifter_lib.ball.Ball defaults).
BALL_IN_AIR = Ball(drag=True)
#: The detector's default hold-off [s]; a run ends at an interval under RUN_HOLD_OFFS of it.
DEFAULT_HOLD_OFF_S = 0.025
RUN_HOLD_OFFS = 1.2
#: A bouncing run's interval ratios lie in RUN_RATIOS, each within RUN_SPREAD of the median before it.
RUN_RATIOS, RUN_SPREAD = (0.2, 1.02), 0.1
#: A sequence whose interval ratio is at least this is not a bouncing ball (it would never stop).
MAX_BOUNCE_RATIO = 0.99
#: Fewest impacts in a row that make a bouncing ball: 4 intervals whose 3 ratios agree (random
#: clicks give a run of 4 about one time in five, of 5 about one time in a hundred).
MIN_RUN = 5
#: Fewest bounces (interval ratios) a fitted drift or e(v) line needs for its 95 % interval.
MIN_BOUNCES = 3
#: Longest first interval of a drop test [s]: an apex of g T^2 / 8 = 4.9 m.
MAX_FIRST_INTERVAL_S = 2.0


@dataclass(frozen=True)
class Restitution:
    """What the intervals between impacts say about e and the heights (made by :func:`restitution`)."""

    intervals: np.ndarray
    ratios: np.ndarray
    estimate: float
    ci95: tuple[float, float]
    heights_m: np.ndarray
    drop_height_m: float
    drag_corrected: float
    drag_ci95: tuple[float, float]
    drag_ratios: np.ndarray
    drag_heights_m: np.ndarray
    drag_drop_height_m: float
    n_used: int = 0
    ball: Ball = field(default_factory=Ball)
    first: int = 0
    landing_speeds: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def drag_bias(self) -> float:
        """How much ignoring drag shifts e: ``estimate - drag_corrected``."""
        return self.estimate - self.drag_corrected


def _t_quantile(dof: int) -> float:
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import
    return float(stats.t.ppf(0.975, dof))


def fit_log_intervals(intervals) -> tuple[float, tuple[float, float]]:
    """e and its 95 % interval from the least-squares line log T(k) = a + k log e (Section 2.1)."""
    T = np.asarray(intervals, dtype=float)
    require(T.ndim == 1 and T.size >= 3,
            f"a 95 % interval for e needs at least 3 intervals (4 impacts), got {T.size}")
    kc = np.arange(T.size) - (T.size - 1) / 2
    y = np.log(T)
    b = float(np.sum(kc * (y - y.mean())) / np.sum(kc * kc))
    resid = y - y.mean() - b * kc
    se = math.sqrt(float(np.sum(resid * resid)) / (T.size - 2) / float(np.sum(kc * kc)))
    tq = _t_quantile(T.size - 2)
    return float(np.exp(b)), (float(np.exp(b - tq * se)), float(np.exp(b + tq * se)))


def _bouncing_run(r: list, i: int, n: int) -> int:
    """How many of the ``n`` impacts from the ``i``-th on (no interval among them too short; ``r``: the
    interval ratios, Python floats) form one decaying bounce sequence."""
    seen: list[float] = []  # the ratios so far, sorted: their median as statistics.median takes it
    for k, rk in enumerate(r[i: i + max(0, n - 2)]):
        off = not RUN_RATIOS[0] <= rk <= RUN_RATIOS[1]
        if k >= 1:
            h = k // 2
            ref = seen[h] if k % 2 else (seen[h - 1] + seen[h]) / 2
            off = off or abs(rk - ref) > RUN_SPREAD * ref
        if off:
            return k + 2
        bisect.insort(seen, rk)
    return n


def find_bounce_run(times, min_interval: float = 0.0) -> tuple[int, int]:
    """``(first, stop)``: the longest run ``times[first:stop]`` that decays like a bounce (the
    earliest among equals; a clap before the drop or a second drop cannot hide it)."""
    t = np.asarray(times, dtype=float)
    T = np.diff(t)
    with np.errstate(divide="ignore", invalid="ignore"):  # (a ratio across a short interval is never used)
        r = (T[1:] / T[:-1]).tolist()  # Python floats: the median of a few numbers is 20x faster
    short = [*np.flatnonzero(T < min_interval).tolist(), T.size]  # a run ends at an interval this short
    best, i = (0, min(t.size, 1)), 0
    while i < t.size - 1:
        j = short[bisect.bisect_left(short, i)]  # the first short interval from i on
        n = _bouncing_run(r, i, j - i + 1)
        if n > best[1] - best[0]:
            best = (i, i + n)
        i += max(1, n - 1)
    return best


def _flights(ball: Ball, T: np.ndarray):
    """Launch speeds, landing speeds and apex heights of round trips lasting ``T`` [s]."""
    v_up = np.asarray(ball.launch_speed_for_round_trip(T), dtype=float)
    v_down = np.asarray(ball.round_trip(v_up)[1], dtype=float)
    return v_up, v_down, np.asarray(ball.rise(v_up)[1], dtype=float)


def restitution(times, ball: Ball = BALL_IN_AIR, trim: bool = True,
                min_interval: float = RUN_HOLD_OFFS * DEFAULT_HOLD_OFF_S) -> Restitution:
    """e, heights and drop height from impact times (a drop test on a plate at rest, Section 2.1).

    e from the regression of log T(k) on k (:func:`fit_log_intervals`); the heights from the
    flights without drag (g T^2 / 8, Eq. 16 read backwards) and with ``ball``'s air drag.

    Parameters
    ----------
    times : array_like
        Impact times [s], increasing.
    ball : Ball
        The ball for the drag correction.
    trim : bool
        Use only the longest run that decays like a bounce (:func:`find_bounce_run`);
        ``n_used`` and ``first`` say which.
    min_interval : float
        Shortest interval a run may hold [s] (RUN_HOLD_OFFS times the detector's hold-off).

    Returns
    -------
    Restitution
        e without and with drag, their 95 % intervals, heights and drop heights.

    Raises
    ------
    LifterError
        When ``times`` does not increase or fewer than 4 impacts remain in the run.

    Examples
    --------
    >>> T = 0.4 * 0.7 ** np.arange(6)
    >>> r = restitution(np.cumsum(np.r_[0.3, T]), Ball(drag=False))
    >>> round(r.estimate, 6), round(float(r.heights_m[0]), 4)
    (0.7, 0.1962)
    """
    t = np.asarray(times, dtype=float)
    require(t.ndim == 1 and bool(np.all(np.diff(t) > 0)), "impact times must increase")
    first = 0
    if trim:
        first, stop = find_bounce_run(t, min_interval=min_interval)
        t = t[first:stop]
    require(t.size >= 4, f"estimating e needs at least 4 impacts (3 intervals) in one decaying run, got {t.size}")
    T = np.diff(t)
    est, ci = fit_log_intervals(T)
    no_drag = replace(ball, drag=False)
    v0, _, heights = _flights(no_drag, T)
    v_up, v_down, drag_h = _flights(ball, T)
    le = np.log(v_up[1:] / v_down[:-1])
    m = float(le.mean())
    half = _t_quantile(le.size - 1) * le.std(ddof=1) / math.sqrt(le.size)
    e_drag = math.exp(m)
    return Restitution(T, T[1:] / T[:-1], est, ci, heights, float(no_drag.height_from_landing_speed(v0[0] / est)),
                       e_drag, (math.exp(m - half), math.exp(m + half)), np.exp(le), drag_h,
                       float(ball.height_from_landing_speed(v_up[0] / e_drag)), int(t.size), ball, first, v_down)


def bounce_problem(res: Restitution) -> str:
    """Why the intervals of ``res`` are not a ball bouncing on a plate at rest ("" if they are):
    a ratio that hardly shrinks (a metronome, a click track), e >= 1 with drag, or a first
    interval over :data:`MAX_FIRST_INTERVAL_S` (an apex of metres)."""
    if res.estimate >= MAX_BOUNCE_RATIO:
        return (f"not a bouncing ball: the intervals hardly shrink (ratio {res.estimate:.4f} >= "
                f"{MAX_BOUNCE_RATIO}); a ball that keeps its energy would never stop - a metronome, "
                "a click track, or a plate that moves?")
    if res.drag_corrected >= 1:
        return (f"not a bouncing ball: with air drag the ball would have to gain energy at every "
                f"impact (drag-corrected e = {res.drag_corrected:.4f} >= 1)")
    if res.intervals[0] > MAX_FIRST_INTERVAL_S:
        return (f"not a bouncing ball: the first interval, {res.intervals[0]:.2f} s, would need an "
                f"apex of {res.heights_m[0]:.1f} m")
    return ""


# ----- what makes the interval ratio drift --------------------------------------------------------
@dataclass(frozen=True)
class SpeedDependence:
    """Per-bounce e (with drag) against the impact speed, and the line e = intercept + slope v."""

    impact_speeds: np.ndarray
    intercept: float
    slope: float
    slope_ci95: tuple[float, float]

    def e_at(self, v):
        """e predicted by the line at impact speed ``v`` [m/s]."""
        return self.intercept + self.slope * np.asarray(v, dtype=float)


def _require_bounces(res: Restitution, what: str) -> None:
    """A 95 % interval of a fitted slope needs 3 points (n - 2 >= 1 degrees of freedom)."""
    require(res.n_used >= MIN_BOUNCES + 2,
            f"{what} with a 95 % interval needs at least {MIN_BOUNCES + 2} impacts ({MIN_BOUNCES} bounces) in one "
            f"decaying run, got {res.n_used}")


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float, tuple[float, float]]:
    """Least-squares line: intercept, slope and the slope's 95 % t-interval."""
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import
    require(np.ptp(x) > 0, f"a line through {x.size} points needs impact speeds that differ, got {x[:3]}...")
    fit = stats.linregress(x, y)
    half = _t_quantile(x.size - 2) * fit.stderr
    return float(fit.intercept), float(fit.slope), (float(fit.slope - half), float(fit.slope + half))


def _speed_dependence(res: Restitution) -> SpeedDependence:
    """Fit e = a + b v to the per-bounce e of ``res`` against the impact speed v."""
    _require_bounces(res, "fitting e against the impact speed")
    v = res.landing_speeds[:-1]
    return SpeedDependence(v, *_line(v, res.drag_ratios))


def _predict_intervals(first_interval: float, n: int, ball: Ball, e_of_speed) -> np.ndarray:
    """``n`` intervals [s] of a bounce sequence of ``ball`` starting with ``first_interval``: a
    ball landing at v leaves at ``e_of_speed(v) * v`` (the plate at rest)."""
    v = float(ball.launch_speed_for_round_trip(first_interval))
    out = [float(first_interval)]
    for _ in range(n - 1):
        v_land = float(ball.round_trip(v)[1])
        v = float(e_of_speed(v_land)) * v_land
        out.append(float(ball.round_trip(v)[0]))
    return np.array(out)


@dataclass(frozen=True)
class DriftModel:
    """One explanation of the interval ratios: its predicted ratios and how well they fit."""

    name: str
    ratios: np.ndarray
    slope_per_bounce: float
    rms: float


@dataclass(frozen=True)
class DriftComparison:
    """Observed interval ratios against those each explanation predicts (by :func:`compare_drift`)."""

    observed: np.ndarray
    observed_slope: float
    observed_ci95: tuple[float, float]
    models: tuple[DriftModel, ...]
    speed: SpeedDependence


def compare_drift(times) -> DriftComparison:
    """Why does the interval ratio rise along a real sequence? Three models, by numbers.

    Parameters
    ----------
    times : array_like
        Impact times [s]; the run of :func:`restitution` is used, with :data:`BALL_IN_AIR`.

    Returns
    -------
    DriftComparison
        The observed drift and the three models.

    Raises
    ------
    LifterError
        When :func:`restitution` refuses the times, or the run holds fewer
        than 5 impacts (the drift's 95 % interval needs 3 ratios).
    """
    ball = BALL_IN_AIR
    res = restitution(times, ball)
    _require_bounces(res, "the drift of the interval ratio")
    obs = res.ratios
    sp = _speed_dependence(res)
    no_drag = replace(ball, drag=False)
    cases = [("no drag, constant e", no_drag, lambda v: res.estimate),
             ("air drag, constant e", ball, lambda v: res.drag_corrected),
             ("air drag, e depends on impact speed", ball, sp.e_at)]
    models = []
    k = np.arange(obs.size)
    for name, b, e_of in cases:
        T = _predict_intervals(float(res.intervals[0]), res.intervals.size, b, e_of)
        r = T[1:] / T[:-1]
        models.append(DriftModel(name, r, _line(k, r)[1], float(np.sqrt(np.mean((r - obs) ** 2)))))
    _, s, ci = _line(k, obs)
    return DriftComparison(obs, s, ci, tuple(models), sp)

