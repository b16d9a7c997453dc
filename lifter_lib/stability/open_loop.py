"""Why a crank at constant speed keeps the ball bouncing (Section 2.2; Eqs. 1 and 13).

A period-1 orbit (one hit per crank revolution, ``v = g T / 2``) needs the plate speed
``V_L = (1 - e)/(1 + e) g T / 2`` at the hit (Eq. 13, heavy plate). It is stable when the plate
decelerates at the hit, but not faster than ``2 g (1 + e^2)/(1 + e)^2`` (Schaal and Atkeson 1993).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ball import Ball, G, impact
from ..ball.flight import flight
from ..ball.hits import next_hits
from ..errors import LifterError, require, require_finite, require_int, require_positive
from ..machine.linkage import TWO_PI, Linkage, plate_state


def _check_e(e) -> float:
    """``e`` if it is a restitution in (0, 1), else a LifterError."""
    e = require_finite("restitution e", e)
    require(0.0 < e < 1.0, f"restitution e must be in (0, 1) for a period-1 orbit, got {e}")
    return e


def _linkage(linkage) -> Linkage:
    """``linkage``, or the paper's when None."""
    require(linkage is None or isinstance(linkage, Linkage), "linkage must be a lifter_lib.machine.linkage.Linkage")
    return Linkage() if linkage is None else linkage


# ----- open control: the general result -------------------------------------------------------
def schaal_atkeson_bounds(e: float) -> tuple[float, float]:
    """Plate accelerations at the hit [m/s^2], ``(-2 g (1 + e^2) / (1 + e)^2, 0)``, between which
    period-1 bouncing is stable for a restitution e in (0, 1) (Schaal and Atkeson 1993; from Eq. 13).

    >>> round(schaal_atkeson_bounds(0.65)[0], 2)
    -10.25
    """
    e = _check_e(e)
    return -2.0 * G * (1.0 + e * e) / (1.0 + e) ** 2, 0.0


def impact_jacobian(e: float, plate_accel) -> np.ndarray:
    """Jacobian of the impact map (hit time, outgoing speed) about a period-1 orbit (Eq. 13).

    Parameters
    ----------
    e : float
        Restitution coefficient.
    plate_accel : float or array_like
        Plate acceleration [m/s^2] at the hit.

    Returns
    -------
    ndarray
        Shape ``plate_accel.shape + (2, 2)``.
    """
    A = np.asarray(plate_accel, dtype=float)
    c = (1.0 + e) / G
    J = np.empty(A.shape + (2, 2))
    J[..., 0, 0] = 1.0
    J[..., 0, 1] = c
    J[..., 1, 0] = (1.0 + e) * A
    J[..., 1, 1] = e * e + (1.0 + e) ** 2 * A / G
    return J


def holmes_window(e: float) -> tuple[float, float]:
    """Holmes's window in ``Gamma = A_s w^2 / g`` for a sinusoidally moving plate (period 1, Eq. 13).

    Parameters
    ----------
    e : float
        Restitution, in (0, 1).

    Returns
    -------
    lo, hi : float
        The window in Gamma [-].
    """
    e = _check_e(e)
    lo = math.pi * (1.0 - e) / (1.0 + e)
    hi = math.hypot(lo, 2.0 * (1.0 + e * e) / (1.0 + e) ** 2)
    return lo, hi


# ----- open control: the slider-crank at constant crank speed -----------------------------------
@dataclass(frozen=True)
class Period1Orbit:
    """A period-1 orbit of the ball on the slider-crank turning at a constant speed."""

    theta: float
    hit_height: float
    plate_accel: float
    ball_speed: float
    apex: float
    eigenvalues: np.ndarray
    stable: bool


def _K(e: float) -> float:
    """(1-e)/(1+e) g pi: the period-1 condition reads Y'(theta) w^2 = K (Eq. 13)."""
    return (1.0 - e) / (1.0 + e) * G * math.pi


def crank_period1(omega: float, e: float = 0.63, linkage: Linkage | None = None) -> list[Period1Orbit]:
    """The period-1 orbits at crank speed ``omega`` (0, 1 or 2; Eqs. 1 and 13), the accelerating
    (unstable) one first: the rising-branch angles where ``Y'(theta) omega^2 = K``."""
    lk, e = _linkage(linkage), _check_e(e)
    omega = require_positive("crank speed omega", omega)
    target = _K(e) / np.square(omega)  # numpy: inf, not an error, for an extreme omega
    tf = lk.theta_fastest
    out = []
    if lk.dheight(tf) < target:
        return out
    from scipy.optimize import brentq  # not at the top: it takes 0.45 s to import

    T = TWO_PI / omega
    for lo, hi in ((lk.theta_bottom, tf), (tf, lk.theta_top)):
        f = lambda th: lk.dheight(th) - target  # noqa: E731
        if f(lo) * f(hi) > 0:
            continue
        th = brentq(f, lo, hi, xtol=1e-14) if f(lo) != f(hi) else tf
        A = float(lk.d2height(th)) * omega * omega
        require(math.isfinite(A), f"crank speed omega = {omega:g} rad/s: the plate acceleration overflows")
        lam = np.linalg.eigvals(impact_jacobian(e, A))
        v = G * T / 2.0
        Y = float(lk.displacement(th))
        out.append(Period1Orbit(float(th), Y, A, v, Ball().apex(Y, v), lam, bool(np.max(np.abs(lam)) < 1.0)))
    return out


def crank_window(e: float = 0.63, linkage: Linkage | None = None) -> tuple[float, float]:
    """The crank speeds [rad/s] for which the slider-crank has a *stable* period-1 orbit (Eqs. 1, 13).

    Parameters
    ----------
    e : float
        Restitution, in (0, 1).
    linkage : Linkage, optional
        The slider-crank.

    Returns
    -------
    w_lo, w_hi : float
        The window of crank speeds [rad/s].

    Examples
    --------
    >>> [round(w, 1) for w in crank_window(0.63)]
    [16.1, 21.1]
    """
    lk, e = _linkage(linkage), _check_e(e)
    K = _K(e)
    tf = lk.theta_fastest
    w_lo = math.sqrt(K / float(lk.dheight(tf)))
    a_lo, _ = schaal_atkeson_bounds(e)

    # along the decelerating side, parametrise by the hit angle: w(th)^2 = K / Y'(th)
    def accel(th):
        return float(lk.d2height(th)) * K / float(lk.dheight(th)) - a_lo

    th_hi = lk.theta_top - 1e-9
    require(accel(th_hi) < 0 < accel(tf), "no period-doubling bound found on the rising branch")
    from scipy.optimize import brentq  # not at the top: it takes 0.45 s to import

    th = brentq(accel, tf, th_hi, xtol=1e-14)
    return w_lo, math.sqrt(K / float(lk.dheight(th)))


# ----- open control: the exact impact map, many crank speeds at once ----------------------------
@dataclass(frozen=True)
class OpenLoopScan:
    """Apex heights of the exact impact map for a grid of crank speeds (the bifurcation diagram).

    Attributes
    ----------
    omega : np.ndarray
        Crank speeds [rad/s], shape (m,).
    apex, hit_time : np.ndarray
        The apexes [m] and hit times [s] of the kept bounces, (m, keep); NaN once the ball is lost.
    period : np.ndarray
        Detected period (1, 2, 4, 8), 0 = none found, -1 = lost.
    """

    omega: np.ndarray
    apex: np.ndarray
    hit_time: np.ndarray
    period: np.ndarray


def open_loop_apexes(omegas, *, e: float = 0.63, release_height: float = 0.15, theta0=None,
                     transient: int = 150, keep: int = 48) -> OpenLoopScan:
    """Iterate the exact impact map of a ball on the paper's slider-crank at constant crank speeds (Eqs. 1, 13).

    The plate is at ``Y(theta0 + w t)``, the ball released at rest (as the open-loop preset); each
    hit applies Eq. 13; one that leaves the ball less than 1 mm/s faster than the plate ends the
    run (NaN). Hits are searched in 16 pieces per window (:func:`lifter_lib.ball.hits.next_hits`).

    Parameters
    ----------
    omegas, e : array_like, float
        Crank speeds [rad/s], > 0; restitution (default 0.63).
    release_height, theta0 : float or array_like, optional
        Drop height [m] and crank angle at the release [rad] (default: the lowest point).
    transient, keep : int, optional
        Bounces discarded, then kept.

    Returns
    -------
    OpenLoopScan

    Examples
    --------
    >>> open_loop_apexes([19.0], transient=100, keep=8).period.tolist()
    [1]
    """
    lk = Linkage()
    e, w, rh, th0, transient, keep = _scan_inputs(lk, omegas, e, release_height, theta0, transient, keep)
    m = w.size
    tb, hb, vb = np.zeros(m), rh.copy(), np.zeros(m)  # the current flight of each run
    alive = np.ones(m, dtype=bool)
    apex = np.full((m, keep), np.nan)
    times = np.full((m, keep), np.nan)

    def gap(t, idx):
        hh, vv = flight(hb[idx], vb[idx], t - tb[idx])
        y, v = plate_state(th0[idx] + w[idx] * t, w[idx], *lk.dims)
        return hh - (y - lk.y_min), vv - v

    for k in range(transient + keep):
        idx = np.nonzero(alive)[0]
        if idx.size == 0:
            break
        tc = _next_open_loop_hit(gap, idx, tb[idx], hb[idx], vb[idx], lk.stroke)
        alive[idx[np.isnan(tc)]] = False
        idx, tc = idx[~np.isnan(tc)], tc[~np.isnan(tc)]
        Yc, vpl = plate_state(th0[idx] + w[idx] * tc, w[idx], *lk.dims)
        Yc = Yc - lk.y_min
        vout = impact(vpl, flight(hb[idx], vb[idx], tc - tb[idx])[1], e)
        stuck = vout - vpl < 1e-3
        alive[idx[stuck]] = False
        tb[idx], hb[idx], vb[idx] = tc, Yc, vout
        if k >= transient:
            good = idx[~stuck]
            apex[good, k - transient] = Ball().apex(Yc[~stuck], vout[~stuck])
            times[good, k - transient] = tc[~stuck]
    apex[~alive] = np.nan
    return OpenLoopScan(w, apex, times, detect_period(apex))


def _scan_inputs(lk, omegas, e, release_height, theta0, transient, keep):
    """:func:`open_loop_apexes`'s arguments, checked and broadcast."""
    e = require_finite("e", e)
    require(0.0 <= e <= 1.0, f"restitution e must be in [0, 1], got {e}")
    w = np.atleast_1d(np.asarray(omegas, dtype=float))
    require(w.ndim == 1 and w.size >= 1 and bool(np.all(np.isfinite(w) & (w > 0))),
            "crank speeds must be a 1-d array of positive finite numbers")
    transient, keep = require_int("transient", transient, 0, 10**5), require_int("keep", keep, 2, 10**4)
    m = w.size
    rh = np.asarray(release_height, dtype=float)
    th0 = np.asarray(lk.theta_bottom if theta0 is None else theta0, dtype=float)
    for name, x in (("release_height", rh), ("theta0", th0)):
        require((x.ndim == 0 or x.shape == (m,)) and bool(np.all(np.isfinite(x))),
                f"{name} must be one finite value or one per crank speed ({m})")
    rh, th0 = np.broadcast_to(rh, (m,)).copy(), np.broadcast_to(th0, (m,)).copy()
    require(bool(np.all(rh > lk.displacement(th0))), "the ball must be released above the plate")
    return e, w, rh, th0, transient, keep


def _next_open_loop_hit(gap, idx, tb, h, v, S, grid=16):
    """Each run's next hit time (NaN if none): in the stroke just after the launch, else after the
    ball has come back into it. Candidate pieces of each window go, first one first, to the hit finder."""
    t_up, t_in = Ball().above(h, v, S)  # the ball is above the stroke in between
    t_up = np.where(np.isinf(t_up), 0.0, t_up)  # never above: search from its return, i.e. now
    t_in = np.where(np.isinf(t_in), 0.0, t_in)
    t_out = (v + np.sqrt(v * v + 2 * G * h)) / G  # the ball at the lowest point: met by then
    found = np.full(idx.size, np.nan)
    frac = np.linspace(0.0, 1.0, grid + 1)
    for a, b in ((np.full(idx.size, 1e-9), t_up), (np.maximum(t_in, 1e-9), t_out)):
        todo = np.nonzero(np.isnan(found) & (b > a))[0]
        if todo.size == 0:
            continue
        taus = tb[todo, None] + a[todo, None] + (b - a)[todo, None] * frac[None, :]
        gp, dp = gap(taus, idx[todo, None])
        cand = (gp[:, 1:] <= 0.0) | ((dp[:, :-1] < 0.0) & (dp[:, 1:] > 0.0))
        while todo.size:
            has = cand.any(axis=1)
            todo, taus, cand = todo[has], taus[has], cand[has]
            if todo.size == 0:
                break
            j = np.argmax(cand, axis=1)
            rows = np.arange(todo.size)
            tc, _ = next_hits(lambda t, i, r=idx[todo]: gap(t, r[i]), taus[rows, j], taus[rows, j + 1])
            hit = ~np.isnan(tc)
            found[todo[hit]] = tc[hit]
            cand[rows, j] = False  # a grazing piece without contact: try the run's next piece
            todo, taus, cand = todo[~hit], taus[~hit], cand[~hit]
    return found


def detect_period(apex: np.ndarray, rtol: float = 1e-6) -> np.ndarray:
    """The period of each row of apex heights: the smallest p of 1, 2, 4, 8 with apex[i + p] = apex[i].

    Parameters
    ----------
    apex : array_like
        Apex heights [m], one run a row (a 1-D array is one run).
    rtol : float
        Tolerance, relative to the row's largest height.

    Returns
    -------
    numpy.ndarray of int
        One period a row: 0 when none up to 8 fits, -1 when the row holds a non-finite height (ball lost).

    Examples
    --------
    >>> detect_period([0.2, 0.3] * 6).tolist()
    [2]
    """
    a = np.atleast_2d(np.asarray(apex, dtype=float))
    out = np.zeros(a.shape[0], dtype=int)
    lost = np.any(~np.isfinite(a), axis=1)
    for p in (8, 4, 2, 1):
        if a.shape[1] <= p:
            continue
        d = np.max(np.abs(a[:, p:] - a[:, :-p]), axis=1)
        scale = np.max(np.abs(np.where(np.isfinite(a), a, 0.0)), axis=1)
        out = np.where(d <= rtol * scale, p, out)
    out[lost] = -1
    return out


def period1_interval(omega, period) -> tuple[float, float]:
    """The longest run of consecutive grid speeds with period 1: (first, last) [rad/s]."""
    w, best, run = np.asarray(omega, dtype=float), None, None
    for i, pi in enumerate(np.asarray(period)):
        run = None if pi != 1 else (run[0], i) if run else (i, i)
        if run and (best is None or run[1] - run[0] > best[1] - best[0]):
            best = run
    if best is None:
        raise LifterError("no period-1 crank speed in this scan")
    return float(w[best[0]]), float(w[best[1]])


def orbit_release(omega: float, e: float = 0.63) -> tuple[float, float]:
    """A release that drops the ball onto the paper's machine's period-1 orbit, from 2 % above its apex
    (measured from the hit).

    Parameters
    ----------
    omega : float
        Constant crank speed [rad/s].
    e : float
        Restitution coefficient.

    Returns
    -------
    (float, float)
        Release height [m] and initial crank angle [rad].
    """
    lk = Linkage()
    orbits = crank_period1(omega, e, lk)
    if orbits:
        o = orbits[-1]  # the one past the fastest point
        th, Y, top = o.theta, o.hit_height, o.apex
    else:
        th = lk.theta_fastest
        Y = float(lk.displacement(th))
        top = Ball().apex(Y, G * math.pi / omega)
    h = Y + (top - Y) * 1.02
    t_fall = math.sqrt(2 * (h - Y) / G)
    return h, th - omega * t_fall

