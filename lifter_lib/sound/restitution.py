"""Restitution and heights from the times between impacts (Section 2.1, the paper's e = 0.65).

With the plate at rest and no drag a bounce of launch speed v flies T = 2 v / g and the next
launch speed is e v, so T(k+1) = e T(k): log T(k) = log T(0) + k log e is a straight line in k
whose slope is log e (:func:`fit_log_intervals`). The apex above the plate is g T^2 / 8, the
inverse of Eq. 16 (T = 2 sqrt(2 g H) / g). Only intervals enter, so a constant delay of every
time (a microphone's distance, a codec's priming delay) changes nothing.

:func:`restitution` uses the longest run of impacts that decays like a bouncing ball
(:func:`find_bounce_run`) and adds a drag-corrected e from :class:`~lifter_lib.ball.Ball`.
:func:`bounce_problem` says when a sequence is *not* a bouncing ball (a click track, a
metronome, a plate that moves), :func:`speed_dependent_restitution` fits e as a function of the
impact speed and :func:`compare_drift` weighs air drag against it as the cause of the upward
drift of the interval ratio seen in real recordings.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..ball.flight import Ball, G
from ..errors import (
    LifterError,
    check_fields,
    finite_result,
    require,
    require_array,
    require_finite,
    require_int,
    require_positive,
)
from .loading import float_arrays

#: The drop-test ball: a ping-pong ball with quadratic air drag (lifter_lib.ball.Ball defaults).
BALL_IN_AIR = Ball(drag=True)
#: The detector's default hold-off [s]; a run ends at an interval under 1.2 of it.
DEFAULT_HOLD_OFF_S = 0.025
#: A sequence whose interval ratio is at least this is not a bouncing ball (it would never stop).
MAX_BOUNCE_RATIO = 0.99
#: Fewest impacts in a row that make a bouncing ball: 4 intervals whose 3 ratios agree (random
#: clicks give a run of 4 about one time in five, of 5 about one time in a hundred).
MIN_RUN = 5
#: Fewest bounces (interval ratios) a fitted drift or e(v) line needs for its 95 % interval.
MIN_BOUNCES = 3
#: Longest first interval of a drop test [s]: an apex of g T^2 / 8 = 4.9 m.
MAX_FIRST_INTERVAL_S = 2.0


def as_times(times, what: str = "impact times") -> np.ndarray:
    """``times`` as a 1-D float array of finite, increasing values, or a :class:`LifterError`."""
    t = require_array(what, times, ndim=1)
    require(bool(np.all(np.diff(t) > 0)), f"{what} must increase")
    return t


def _non_negative(name: str, value) -> float:
    x = require_finite(name, value)
    require(x >= 0, f"{name} must be >= 0, got {x}")
    return x


def _as_ball(ball) -> Ball:
    if not isinstance(ball, Ball):
        raise LifterError(f"ball must be a lifter_lib.ball.Ball, got {type(ball).__name__}")
    return ball


@dataclass(frozen=True)
class Restitution:
    """What the intervals between impacts say about e and the heights (made by :func:`restitution`).

    Attributes
    ----------
    intervals : ndarray
        T(k) between impact k and k+1 of the run used [s].
    ratios : ndarray
        T(k+1)/T(k), one estimate of e per bounce when there is no drag and the plate is at
        rest [dimensionless].
    estimate : float
        e from the log-interval regression log T(k) = a + k log e (:func:`fit_log_intervals`)
        [dimensionless]; the paper's Section 2.1 estimate is 0.65.
    ci95 : tuple of float
        95 % interval of ``estimate``, ``(low, high)`` [dimensionless].
    heights_m : ndarray
        Apex height above the plate of each flight without drag, g T(k)^2 / 8 (the inverse of
        Eq. 16) [m].
    drop_height_m : float
        Height of release above the plate without drag, g T(0)^2 / (8 e^2) with e = ``estimate``
        (the first landing speed is the first launch speed over e) [m].
    drag_corrected : float
        e with quadratic air drag (:class:`~lifter_lib.ball.Ball`): the geometric mean over the
        bounces of the launch speed over the landing speed before it, both computed from the
        flight times [dimensionless].
    drag_ci95 : tuple of float
        95 % interval of ``drag_corrected``, ``(low, high)``: a t-interval on the mean of log e
        per bounce [dimensionless].
    drag_ratios : ndarray
        The drag-corrected e of each bounce [dimensionless].
    drag_heights_m : ndarray
        Apex height above the plate of each flight with drag [m].
    drag_drop_height_m : float
        Drop height with drag: the fall from rest whose landing speed is the first launch speed
        over ``drag_corrected`` [m].
    n_used : int
        Impacts used (one run that decays like a bouncing ball).
    ball : Ball
        The ball of the drag correction (its drag coefficient ``cd`` is reported with e).
    first : int
        Index of the first impact used, in the times given to :func:`restitution`.
    launch_speeds : ndarray
        Launch speed of each flight, with drag [m/s].
    landing_speeds : ndarray
        Landing speed of each flight, with drag [m/s].

    Raises
    ------
    LifterError
        When a field is not of its type (numbers finite, arrays 1-D and finite, ``ball`` a
        :class:`~lifter_lib.ball.Ball`), or ``n_used`` or ``first`` is negative.
    """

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
    launch_speeds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    landing_speeds: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self):
        check_fields(self)
        float_arrays(self, "intervals", "ratios", "heights_m", "drag_ratios", "drag_heights_m", "launch_speeds",
                     "landing_speeds")
        for name in ("intervals", "ratios", "heights_m", "drag_ratios", "drag_heights_m", "launch_speeds",
                     "landing_speeds"):
            require(np.ndim(getattr(self, name)) == 1, f"Restitution.{name} must be 1-D, got shape "
                    f"{np.shape(getattr(self, name))}")
        require(self.n_used >= 0 and self.first >= 0,
                f"Restitution.n_used and first must be >= 0, got {self.n_used}, {self.first}")

    @property
    def drag_bias(self) -> float:
        """How much ignoring drag shifts e: ``estimate - drag_corrected`` [dimensionless]."""
        return self.estimate - self.drag_corrected


def fit_log_intervals(intervals) -> tuple[float, tuple[float, float]]:
    """e and its 95 % interval from the straight line log T(k) = a + k log e (least squares).

    This is the log-interval regression. Without drag and with the plate at rest each flight
    lasts twice its launch speed over g and the next launch speed is e times the landing one,
    so every interval is e times the one before (the decay of Fig. 2, from which Section 2.1
    estimates e = 0.65); the logarithms of the intervals then lie on a line of slope log e.
    Fitting that line uses every interval at once, and a constant delay of all times drops out.

    Parameters
    ----------
    intervals : sequence of float
        T(0), T(1), ... [s], all positive, at least 3.

    Returns
    -------
    (float, (float, float))
        e = exp(slope) and its 95 % interval exp(slope -/+ t(0.975, n-2) * its standard
        error) [dimensionless].

    Raises
    ------
    LifterError
        When ``intervals`` is not a 1-D sequence of numbers, holds fewer than 3, a non-finite
        or a non-positive value, or when the fitted slope is not finite.
    """
    T = require_array("intervals", intervals, ndim=1, finite=False)
    require(T.size >= 3, f"a 95 % interval for e needs at least 3 intervals (4 impacts), got {T.size}")
    require(bool(np.all(np.isfinite(T))), "intervals must be finite")
    require(bool(np.all(T > 0)), "intervals must be positive (impact times must increase)")
    k = np.arange(T.size, dtype=float)
    y = np.log(T)
    kc = k - k.mean()
    b = float(np.sum(kc * (y - y.mean())) / np.sum(kc * kc))
    resid = y - y.mean() - b * kc
    se = math.sqrt(float(np.sum(resid * resid)) / (T.size - 2) / float(np.sum(kc * kc)))
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import
    tq = stats.t.ppf(0.975, T.size - 2)
    with np.errstate(over="ignore"):
        out = float(np.exp(b)), (float(np.exp(b - tq * se)), float(np.exp(b + tq * se)))
    require(math.isfinite(out[0]) and all(map(math.isfinite, out[1])),
            "e cannot be fitted to these intervals (the slope of log T(k) is not finite)")
    return out


def bouncing_run(times, min_ratio: float = 0.2, max_ratio: float = 1.02, rel_tol: float = 0.1,
                 min_interval: float = 0.0) -> int:
    """How many of the leading impacts form one decaying bounce sequence.

    A ball bouncing on a plate at rest has a nearly constant interval ratio r(k) = T(k+1)/T(k)
    (e without drag, the relation :func:`fit_log_intervals` fits). The run ends before the first
    ratio that is outside [min_ratio, max_ratio] or further than ``rel_tol`` (relative) from the
    median of the ratios before it. On a plate at rest a ratio above 1 is impossible
    (beyond timing noise); a ratio far from the previous ones means a missed or doubled impact.
    That is what happens in the final chatter, when an interval gets shorter than the hold-off:
    the hidden impact merges two intervals, and the merged one is e(1 + e) times the previous
    (below 1 when e < 0.62, so the range check alone cannot see it). The run also ends before
    the first interval shorter than ``min_interval``: near the hold-off an echo and the next
    bounce can no longer be told apart.

    Parameters
    ----------
    times : sequence of float
        Impact times [s], finite and increasing.
    min_ratio : float
        Smallest interval ratio a bounce may have [dimensionless].
    max_ratio : float
        Largest interval ratio a bounce may have [dimensionless] (a little above 1 for timing
        noise).
    rel_tol : float
        Largest relative distance of a ratio from the median of the ratios before it
        [dimensionless].
    min_interval : float
        Shortest interval the run may hold [s].

    Returns
    -------
    int
        The number of leading impacts to keep; when fewer than 3 come before the first interval
        shorter than ``min_interval``, all of those.

    Raises
    ------
    LifterError
        When ``times`` is not a 1-D sequence of finite, increasing numbers, or a ratio bound,
        ``rel_tol`` or ``min_interval`` is not a finite number >= 0.
    """
    t = as_times(times)
    min_ratio, max_ratio, rel_tol = (_non_negative(n, v) for n, v in
                                     (("min_ratio", min_ratio), ("max_ratio", max_ratio), ("rel_tol", rel_tol)))
    min_interval = _non_negative("min_interval", min_interval)
    T = np.diff(t)
    short = np.flatnonzero(T < min_interval)
    if short.size:
        t = t[: short[0] + 1]
        T = T[: short[0]]
    if t.size < 3:
        return int(t.size)
    r = T[1:] / T[:-1]
    for k, rk in enumerate(r):
        off = rk < min_ratio or rk > max_ratio
        if k >= 1:
            ref = float(np.median(r[:k]))
            off = off or abs(rk - ref) > rel_tol * ref
        if off:
            return k + 2
    return int(t.size)


def find_bounce_run(times, min_interval: float = 0.0) -> tuple[int, int]:
    """``(first, stop)``: the longest run ``times[first:stop]`` that decays like a bounce.

    Runs are found with :func:`bouncing_run` from each possible start (a clap or a knock
    before the drop, or a second drop later in the file, cannot hide the sequence); the longest
    wins, the earliest among equals.

    Parameters
    ----------
    times : sequence of float
        Impact times [s], finite and increasing.
    min_interval : float
        Shortest interval a run may hold [s] (see :func:`bouncing_run`).

    Returns
    -------
    (int, int)
        ``first`` and ``stop``, indices into ``times``; ``(0, 0)`` for no times, ``(0, 1)``
        for one.

    Raises
    ------
    LifterError
        When ``times`` is not a 1-D sequence of finite, increasing numbers, or ``min_interval``
        is not a finite number >= 0.
    """
    t = as_times(times)
    min_interval = _non_negative("min_interval", min_interval)
    best, i = (0, min(t.size, 1)), 0
    while i < t.size - 1:
        n = bouncing_run(t[i:], min_interval=min_interval)
        if n > best[1] - best[0]:
            best = (i, i + n)
        i += max(1, n - 1)
    return best


def restitution(times, ball: Ball = BALL_IN_AIR, g: float = G, trim: bool = True,
                min_interval: float = 1.2 * DEFAULT_HOLD_OFF_S) -> Restitution:
    """e, heights and drop height from impact times [s] (a drop test on a plate at rest).

    Section 2.1 estimates e = 0.65 from the intervals between the peaks of Fig. 2; this is
    that estimate, in three relations:

    * e from the log-interval regression log T(k) = a + k log e (:func:`fit_log_intervals`);
    * the apex of each drag-free flight, g T^2 / 8 (the inverse of Eq. 16 with the hit at the
      plate), and the drop height g T(0)^2 / (8 e^2);
    * with quadratic air drag (``ball``), the launch speed of each flight from its duration
      and the landing speed from the launch speed (:meth:`~lifter_lib.ball.Ball.round_trip`);
      each bounce's e is the next launch speed over the landing speed, and
      ``drag_corrected`` their geometric mean.

    Only intervals enter, so a constant delay of every time changes nothing.

    Parameters
    ----------
    times : sequence of float
        Impact times [s], increasing.
    ball : Ball
        The ball for the drag correction (quadratic drag when ``ball.drag``).
    g : float
        Gravity for the no-drag heights [m/s^2].
    trim : bool
        Use only the longest run that decays like a bounce (:func:`find_bounce_run`, intervals
        of at least ``min_interval``); ``n_used`` and ``first`` in the result say which.
    min_interval : float
        Shortest interval a run may hold [s] (by default 1.2 times the detector's hold-off).

    Returns
    -------
    Restitution
        e without and with drag, their 95 % intervals, heights and drop heights.

    Raises
    ------
    LifterError
        When ``times`` is not a 1-D sequence of finite, increasing numbers, ``ball`` is not a
        :class:`~lifter_lib.ball.Ball`, ``g`` is not positive, ``trim`` not a bool,
        ``min_interval`` not a finite number >= 0, fewer than 4 impacts remain (in
        the run, with ``trim``), or e or the flights cannot be computed from these intervals.
    """
    t = as_times(times)
    ball = _as_ball(ball)
    g = require_positive("g", g)
    require(isinstance(trim, (bool, np.bool_)), f"trim must be True or False, got {trim!r}")
    min_interval = _non_negative("min_interval", min_interval)
    first = 0
    if trim:
        first, stop = find_bounce_run(t, min_interval=min_interval)
        t = t[first:stop]
    require(t.size >= 4, f"estimating e needs at least 4 impacts (3 intervals) in one decaying run, got {t.size}")
    T = np.diff(t)
    ratios = T[1:] / T[:-1]
    est, ci = fit_log_intervals(T)
    heights = g * T**2 / 8
    drop = float(g * T[0] ** 2 / (8 * est**2))
    # with drag: launch speed of each flight from its duration, landing speed from the launch
    v_up = np.asarray(ball.launch_speed_for_round_trip(T), dtype=float)
    _, v_down = ball.round_trip(v_up)
    v_down = np.asarray(v_down, dtype=float)
    le = np.log(v_up[1:] / v_down[:-1])
    m = float(le.mean())
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import
    half = stats.t.ppf(0.975, le.size - 1) * le.std(ddof=1) / math.sqrt(le.size)
    require(math.isfinite(m) and math.isfinite(half), "the flights with drag cannot be computed for these intervals")
    e_drag = math.exp(m)
    drag_h = ball.rise(v_up)[1]
    drag_drop = float(ball.height_from_landing_speed(v_up[0] / e_drag))
    return Restitution(T, ratios, est, ci, heights, drop, e_drag, (math.exp(m - half), math.exp(m + half)),
                       np.exp(le), np.asarray(drag_h, dtype=float), drag_drop, int(t.size), ball, first,
                       v_up, v_down)


def bounce_problem(res: Restitution) -> str:
    """Why the intervals of ``res`` are not those of a ball bouncing on a plate at rest ("" if they are).

    A bouncing ball loses energy at every impact: its interval ratio stays clearly below 1
    (:data:`MAX_BOUNCE_RATIO`), and with air drag accounted for its e is below 1. An evenly
    spaced click train (a metronome, a clock, a lifting run at constant crank speed) fails both;
    a first interval over :data:`MAX_FIRST_INTERVAL_S` would need an apex of metres (g T^2 / 8,
    with the course's g).

    Parameters
    ----------
    res : Restitution
        A result of :func:`restitution`.

    Returns
    -------
    str
        One line naming the problem, or ``""`` when the intervals are a bouncing ball's.

    Raises
    ------
    LifterError
        When ``res`` is not a :class:`Restitution`.
    """
    if not isinstance(res, Restitution):
        raise LifterError(f"expected a Restitution, got {type(res).__name__}")
    if res.estimate >= MAX_BOUNCE_RATIO:
        return (f"not a bouncing ball: the intervals hardly shrink (ratio {res.estimate:.4f} >= "
                f"{MAX_BOUNCE_RATIO}); a ball that keeps its energy would never stop - a metronome, "
                "a click track, or a plate that moves?")
    if res.drag_corrected >= 1:
        return (f"not a bouncing ball: with air drag the ball would have to gain energy at every "
                f"impact (drag-corrected e = {res.drag_corrected:.4f} >= 1)")
    if res.intervals[0] > MAX_FIRST_INTERVAL_S:
        return (f"not a bouncing ball: the first interval, {res.intervals[0]:.2f} s, would need an "
                f"apex of {G * res.intervals[0] ** 2 / 8:.1f} m")
    return ""


# ----- what makes the interval ratio drift --------------------------------------------------------
@dataclass(frozen=True)
class SpeedDependence:
    """Per-bounce e (with drag) against the impact speed, and the line e = intercept + slope v.

    Made by :func:`speed_dependent_restitution`.

    Attributes
    ----------
    impact_speeds : ndarray
        Landing speed before each bounce, with drag [m/s].
    e_k : ndarray
        Drag-corrected e of each bounce [dimensionless].
    intercept : float
        e of the least-squares line at zero impact speed [dimensionless].
    slope : float
        Slope of that line [1/(m/s), i.e. s/m].
    slope_ci95 : tuple of float
        95 % interval of ``slope``, ``(low, high)`` [s/m] (a t-interval with n - 2 degrees of
        freedom, so at least 3 bounces).

    Raises
    ------
    LifterError
        When a field is not of its type (numbers finite, arrays 1-D and finite), the two arrays
        differ in length or hold fewer than 3 bounces.
    """

    impact_speeds: np.ndarray
    e_k: np.ndarray
    intercept: float
    slope: float
    slope_ci95: tuple[float, float]

    def __post_init__(self):
        check_fields(self)
        float_arrays(self, "impact_speeds", "e_k")
        n = np.shape(self.impact_speeds)
        require(len(n) == 1 and n[0] >= MIN_BOUNCES and np.shape(self.e_k) == n,
                f"SpeedDependence: impact_speeds and e_k must be 1-D of one length >= {MIN_BOUNCES}, got shapes "
                f"{n} and {np.shape(self.e_k)}")

    def e_at(self, v):
        """e predicted by the line at an impact speed.

        Parameters
        ----------
        v : float or array_like
            Impact speed [m/s].

        Returns
        -------
        float or ndarray
            ``intercept + slope * v`` [dimensionless].

        Raises
        ------
        LifterError
            When ``v`` is not finite numbers, or so large that the line is not finite.
        """
        x = require_array("e_at: v (impact speed)", v)
        return finite_result("SpeedDependence.e_at", {"v": x}, self.intercept + self.slope * x)


def speed_dependent_restitution(times, ball: Ball = BALL_IN_AIR) -> SpeedDependence:
    """Fit e = a + b v to the per-bounce e against the impact speed v (flights with ``ball``).

    The per-bounce e and the landing speeds are those of :func:`restitution` with air drag
    (launch speed from each flight's duration); the line is an ordinary least-squares fit, its
    slope's interval a t-interval with n - 2 degrees of freedom.

    Parameters
    ----------
    times : sequence of float
        Impact times [s]; the run of :func:`restitution` is used.
    ball : Ball
        The ball whose flights give the speeds (with drag when ``ball.drag``).

    Returns
    -------
    SpeedDependence
        The line and the points it was fitted to.

    Raises
    ------
    LifterError
        Everything :func:`restitution` refuses, and a run of fewer than 5 impacts (3 bounces:
        with 2 the line passes through both points and its slope has no interval).
    """
    res = restitution(times, ball)
    _require_bounces(res, "fitting e against the impact speed")
    v = res.landing_speeds[:-1]
    ek = res.drag_ratios
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import
    fit = stats.linregress(v, ek)
    tq = stats.t.ppf(0.975, v.size - 2)
    return SpeedDependence(v, ek, float(fit.intercept), float(fit.slope),
                           (float(fit.slope - tq * fit.stderr), float(fit.slope + tq * fit.stderr)))


def _is_number(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_)) or (
        isinstance(x, np.ndarray) and x.ndim == 0 and x.dtype.kind in "iuf")


def _require_bounces(res: Restitution, what: str) -> None:
    """A 95 % interval of a fitted slope needs 3 points (n - 2 >= 1 degrees of freedom)."""
    require(res.n_used >= MIN_BOUNCES + 2,
            f"{what} with a 95 % interval needs at least {MIN_BOUNCES + 2} impacts ({MIN_BOUNCES} bounces) in one "
            f"decaying run, got {res.n_used}")


def predict_intervals(first_interval: float, n: int, ball: Ball, e_of_speed: Callable) -> np.ndarray:
    """Intervals of a bounce sequence that starts with ``first_interval`` [s].

    Each flight is a round trip of ``ball`` (:meth:`~lifter_lib.ball.Ball.round_trip`: with
    quadratic air drag when ``ball.drag``, else T = 2 v / g); a ball landing at speed v leaves at
    ``e_of_speed(v) * v`` (the plate is at rest).

    Parameters
    ----------
    first_interval : float
        The first interval [s], positive; the first launch speed is the one whose round trip
        lasts that long.
    n : int
        How many intervals, 1 to 100000.
    ball : Ball
        The ball whose flights are computed.
    e_of_speed : callable
        e [dimensionless] as a function of the landing speed [m/s], e.g. a constant or
        :meth:`SpeedDependence.e_at`.

    Returns
    -------
    ndarray
        ``n`` intervals [s], ``first_interval`` first.

    Raises
    ------
    LifterError
        When ``ball`` is not a :class:`~lifter_lib.ball.Ball`, ``first_interval`` is not
        positive, ``n`` is not an integer in 1..100000, ``e_of_speed`` is not callable or
        returns something other than a number, or a predicted launch speed is not a positive
        finite number.
    """
    ball = _as_ball(ball)
    T0 = require_positive("first_interval", first_interval)
    n = require_int("n (intervals)", n, 1, 100_000)
    require(callable(e_of_speed), f"e_of_speed must be a function of the landing speed, got {e_of_speed!r}")
    v = float(ball.launch_speed_for_round_trip(T0))
    out = [T0]
    for _ in range(n - 1):
        _, v_land = ball.round_trip(v)
        e = e_of_speed(float(v_land))
        require(_is_number(e), f"e_of_speed must return a number, got {e!r}")
        v = float(e) * float(v_land)
        require(math.isfinite(v) and v > 0, f"the predicted launch speed is not positive and finite "
                f"(e_of_speed({float(v_land):.4g}) = {float(e):.4g})")
        out.append(float(ball.round_trip(v)[0]))
    return np.array(out)


@dataclass(frozen=True)
class DriftModel:
    """One explanation of the interval ratios: its predicted ratios and how well they fit.

    Attributes
    ----------
    name : str
        What the model assumes (drag or not, constant e or e depending on the impact speed).
    ratios : ndarray
        The interval ratios T(k+1)/T(k) it predicts [dimensionless].
    slope_per_bounce : float
        Least-squares drift of those ratios per bounce [1/bounce].
    rms : float
        Root-mean-square difference from the observed ratios [dimensionless].

    Raises
    ------
    LifterError
        When a field is not of its type (numbers finite, ``ratios`` 1-D and finite), or
        ``rms`` is negative.
    """

    name: str
    ratios: np.ndarray
    slope_per_bounce: float
    rms: float

    def __post_init__(self):
        check_fields(self)
        float_arrays(self, "ratios")
        require(np.ndim(self.ratios) == 1, f"DriftModel.ratios must be 1-D, got shape {np.shape(self.ratios)}")
        require(self.rms >= 0, f"DriftModel.rms must be >= 0, got {self.rms}")


@dataclass(frozen=True)
class DriftComparison:
    """Observed interval ratios against those each explanation predicts (by :func:`compare_drift`).

    Attributes
    ----------
    observed : ndarray
        The observed interval ratios T(k+1)/T(k) of the run [dimensionless].
    observed_slope : float
        Least-squares drift of the observed ratio per bounce [1/bounce].
    observed_ci95 : tuple of float
        95 % interval of ``observed_slope``, ``(low, high)`` [1/bounce] (a t-interval with
        n - 2 degrees of freedom, so at least 3 ratios).
    models : tuple of DriftModel
        Each explanation with its predicted ratios, their drift and the rms difference from
        ``observed``.
    speed : SpeedDependence
        The fit of e against the impact speed that the third model uses.

    Raises
    ------
    LifterError
        When a field is not of its type (numbers finite, ``observed`` 1-D and finite, ``models``
        a tuple of :class:`DriftModel`), ``observed`` holds fewer than 3 ratios, or a model
        predicts another number of ratios.
    """

    observed: np.ndarray
    observed_slope: float
    observed_ci95: tuple[float, float]
    models: tuple[DriftModel, ...]
    speed: SpeedDependence

    def __post_init__(self):
        check_fields(self)
        float_arrays(self, "observed")
        n = np.shape(self.observed)
        require(len(n) == 1 and n[0] >= MIN_BOUNCES,
                f"DriftComparison.observed must be 1-D with at least {MIN_BOUNCES} ratios, got shape {n}")
        require(all(m.ratios.shape == n for m in self.models),
                f"DriftComparison.models must each predict {n[0]} ratios")


def _slope(y: np.ndarray) -> tuple[float, float]:
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import
    fit = stats.linregress(np.arange(y.size), y)
    return float(fit.slope), float(fit.stderr)


def compare_drift(times, ball: Ball = BALL_IN_AIR) -> DriftComparison:
    """Why does the interval ratio rise along a real sequence? Three models, by numbers.

    1. no drag, constant e (the paper's model): every ratio is e;
    2. air drag (``ball``), constant e = the drag-corrected mean: drag shortens fast flights
       more, so the ratio rises as the bounces slow down;
    3. air drag and e = a + b v fitted to the impact speed (:func:`speed_dependent_restitution`).

    Each model starts from the observed first interval (:func:`predict_intervals`); ``rms`` is
    its rms difference from the observed ratios.

    Parameters
    ----------
    times : sequence of float
        Impact times [s]; the run of :func:`restitution` is used.
    ball : Ball
        A ball with drag (``Ball(drag=True)``); the no-drag model uses the same ball without.

    Returns
    -------
    DriftComparison
        The observed drift and the three models.

    Raises
    ------
    LifterError
        When ``ball`` is not a :class:`~lifter_lib.ball.Ball` or has no drag, everything
        :func:`restitution` refuses, and a run of fewer than 5 impacts (3 ratios: the drift's
        95 % interval needs n - 2 >= 1 degrees of freedom).
    """
    ball = _as_ball(ball)
    if not ball.drag:
        raise LifterError("compare_drift needs a ball with drag (Ball(drag=True))")
    res = restitution(times, ball)
    _require_bounces(res, "the drift of the interval ratio")
    obs = res.ratios
    n = res.intervals.size
    sp = speed_dependent_restitution(times, ball)
    no_drag = Ball(mass=ball.mass, diameter=ball.diameter, cd=ball.cd, rho=ball.rho, drag=False, g=ball.g)
    cases = [("no drag, constant e", no_drag, lambda v: res.estimate),
             ("air drag, constant e", ball, lambda v: res.drag_corrected),
             ("air drag, e depends on impact speed", ball, sp.e_at)]
    models = []
    for name, b, e_of in cases:
        T = predict_intervals(float(res.intervals[0]), n, b, e_of)
        r = T[1:] / T[:-1]
        models.append(DriftModel(name, r, _slope(r)[0], float(np.sqrt(np.mean((r - obs) ** 2)))))
    s, se = _slope(obs)
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import
    tq = stats.t.ppf(0.975, obs.size - 2)
    return DriftComparison(obs, s, (s - tq * se, s + tq * se), tuple(models), sp)


__all__ = ["BALL_IN_AIR", "DEFAULT_HOLD_OFF_S", "DriftComparison", "DriftModel", "MAX_BOUNCE_RATIO",
           "MAX_FIRST_INTERVAL_S", "MIN_BOUNCES", "MIN_RUN", "Restitution", "SpeedDependence", "bounce_problem", "bouncing_run",
           "compare_drift", "find_bounce_run", "fit_log_intervals", "predict_intervals", "restitution",
           "speed_dependent_restitution"]
