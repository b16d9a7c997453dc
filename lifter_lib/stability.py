"""Why the paper's runs work: open-loop and bounce-to-bounce stability (Sections 2.2 and 4).

Two questions the paper leaves to the reader (Chapter 7):

**Open control (Section 2.2).** Why does a crank turning at a constant speed keep the ball
bouncing at a constant height?  Take a plate whose motion repeats with period ``T_p`` and a ball
that meets it once per ``n`` periods at the same phase (a *period-1* orbit).  The ball leaves
with ``v`` and comes back with ``-v`` (``v = g T / 2``, ``T = n T_p``), so the impact law
(Eq. 13, heavy plate) ``v = (1 + e) V_L + e v`` fixes the plate's speed at the hit::

    V_L = (1 - e) / (1 + e) * g T / 2.                                   (period-1 condition)

Linearising the exact impact map (time and outgoing speed of hit k -> hit k+1) about that orbit
gives, with ``A`` the plate's acceleration at the hit (derived in Chapter 7 with sympy)::

    J = [[1, (1 + e)/g], [(1 + e) A, e^2 + (1 + e)^2 A / g]],   det J = e^2,
    trace J = 1 + e^2 + (1 + e)^2 A / g,

so the orbit is stable exactly when ``-2 g (1 + e^2)/(1 + e)^2 < A < 0``: the plate must be
*decelerating* at the hit, but not too hard (Schaal and Atkeson 1993).  At the upper end an
eigenvalue leaves through +1 (the orbit is born in a saddle-node), at the lower end through -1
(period doubling, and on to chaos).  No "high bounce" approximation is needed: the plate's
position repeats, which is all the derivation uses.

* a sinusoid ``A_s sin(w t)``: with Holmes's ``Gamma = A_s w^2 / g`` the window is
  ``pi (1-e)/(1+e) < Gamma < sqrt((pi (1-e)/(1+e))^2 + (2 (1+e^2)/(1+e)^2)^2)`` (Holmes 1982);
* the slider-crank at constant crank speed ``w`` (Eq. 1): ``V_L = Y'(theta) w`` and
  ``A = Y''(theta) w^2``; the period-1 hit angle solves ``Y'(theta) w^2 = (1-e)/(1+e) g pi n``
  and the window in ``w`` follows (:func:`crank_window`).

:func:`open_loop_apexes` iterates the exact impact map (the plate's height is a known function
of time; each next hit is the first root of ball - plate) for many crank speeds at once: the
bifurcation diagram.

**Controller 1 (Section 4, Eqs. 10-21).**  :func:`bounce_map` is the closed loop from one hit to
the next with an *ideal* Controller 2: the crank follows the nominal minimum-energy plan (Eqs.
6-8) exactly from its state at the hit to Controller 1's targets, then coasts at the target
speed.  Its fixed point and Jacobian give the loop's eigenvalues (:func:`controller1_eigenvalues`)
as functions of the gains ``Kp, Ki, Kpy, Kiy``; :func:`loop_polynomials` gives the decoupled
approximation that explains them in one line each.  Controller 1 itself is
:func:`lifter_lib.controller1.next_targets`, reused unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .errors import LifterError, require, require_finite, require_positive
from .kinematics import TWO_PI, Linkage

G = 9.81  # the course's gravity [m/s^2] (same value as lifter_lib.ball.G)


def _check_e(e) -> float:
    e = require_finite("restitution e", e)
    require(0.0 < e < 1.0, f"restitution e must be in (0, 1) for a period-1 orbit, got {e}")
    return e


# ----- open control: the general result -------------------------------------------------------
def schaal_atkeson_bounds(e: float, g: float = G) -> tuple[float, float]:
    """Plate accelerations at the hit [m/s^2] between which period-1 bouncing is stable.

    ``(-2 g (1 + e^2) / (1 + e)^2, 0)`` (Schaal and Atkeson 1993; derived in the module docstring).
    """
    e = _check_e(e)
    g = require_positive("g", g)
    return -2.0 * g * (1.0 + e * e) / (1.0 + e) ** 2, 0.0


def impact_jacobian(e: float, plate_accel, g: float = G) -> np.ndarray:
    """Jacobian of the impact map (hit time, outgoing speed) about a period-1 orbit.

    ``[[1, (1+e)/g], [(1+e) A, e^2 + (1+e)^2 A/g]]`` for plate acceleration ``A`` at the hit
    (Eq. 13 impact law, drag-free flight). Broadcasts over ``plate_accel``: shape (..., 2, 2).
    """
    e = _check_e(e)
    A = np.asarray(plate_accel, dtype=float)
    c = (1.0 + e) / g
    J = np.empty(A.shape + (2, 2))
    J[..., 0, 0] = 1.0
    J[..., 0, 1] = c
    J[..., 1, 0] = (1.0 + e) * A
    J[..., 1, 1] = e * e + (1.0 + e) ** 2 * A / g
    return J


def holmes_window(e: float) -> tuple[float, float]:
    """Holmes's window in ``Gamma = A_s w^2 / g`` for a sinusoidally moving plate (period 1, n = 1).

    Lower end: the period-1 orbit exists (``cos phi = pi (1-e)/((1+e) Gamma) <= 1``);
    upper end: the Schaal-Atkeson bound ``Gamma sin phi = 2 (1+e^2)/(1+e)^2``.
    """
    e = _check_e(e)
    lo = math.pi * (1.0 - e) / (1.0 + e)
    hi = math.hypot(lo, 2.0 * (1.0 + e * e) / (1.0 + e) ** 2)
    return lo, hi


def sinusoid_window_speed(e: float, amplitude: float, g: float = G) -> tuple[float, float]:
    """Holmes's window as plate frequencies [rad/s] for a sinusoid of ``amplitude`` [m]."""
    amplitude = require_positive("amplitude", amplitude)
    lo, hi = holmes_window(e)
    return math.sqrt(lo * g / amplitude), math.sqrt(hi * g / amplitude)


# ----- open control: the slider-crank at constant crank speed -----------------------------------
@dataclass(frozen=True)
class Period1Orbit:
    """A period-1 orbit of the ball on the slider-crank turning at constant speed ``omega``."""

    omega: float  #: crank speed [rad/s]
    n: int  #: crank revolutions per bounce
    theta: float  #: crank angle at the hit, on the rising branch [rad]
    hit_height: float  #: plate displacement at the hit [m above the lowest point]
    plate_speed: float  #: [m/s]
    plate_accel: float  #: [m/s^2]
    ball_speed: float  #: outgoing ball speed g T / 2 [m/s]
    apex: float  #: [m above the lowest point]
    eigenvalues: np.ndarray  #: of :func:`impact_jacobian`
    stable: bool


def _K(e: float, n: int, g: float) -> float:
    """(1-e)/(1+e) g pi n: the period-1 condition reads Y'(theta) w^2 = K."""
    return (1.0 - e) / (1.0 + e) * g * math.pi * n


def crank_period1(omega: float, e: float = 0.63, n: int = 1, linkage: Linkage | None = None,
                  g: float = G) -> list[Period1Orbit]:
    """The period-1 orbits at crank speed ``omega`` (0, 1 or 2 of them; one revolution = 2 pi/w).

    They are the rising-branch angles where ``Y'(theta) omega^2 = (1-e)/(1+e) g pi n``: one before
    the fastest point (plate accelerating: unstable) and one after it (decelerating: stable if
    not decelerating too hard). Default e = 0.63, the real restitution of Section 5.
    """
    from scipy.optimize import brentq

    lk = linkage or Linkage()
    e = _check_e(e)
    omega = require_positive("crank speed omega", omega)
    require(isinstance(n, (int, np.integer)) and n >= 1, f"n must be an integer >= 1, got {n!r}")
    target = _K(e, n, g) / omega**2
    tf = lk.theta_fastest
    out = []
    if lk.dheight(tf) < target:
        return out
    T = TWO_PI * n / omega
    for lo, hi in ((lk.theta_bottom, tf), (tf, lk.theta_top)):
        f = lambda th: lk.dheight(th) - target  # noqa: E731
        if f(lo) * f(hi) > 0:
            continue
        th = brentq(f, lo, hi, xtol=1e-14) if f(lo) != f(hi) else tf
        A = float(lk.d2height(th)) * omega**2
        J = impact_jacobian(e, A, g)
        lam = np.linalg.eigvals(J)
        v = g * T / 2.0
        Y = float(lk.displacement(th))
        out.append(Period1Orbit(omega, int(n), float(th), Y, float(lk.dheight(th)) * omega, A, v,
                                Y + v * v / (2 * g), lam, bool(np.max(np.abs(lam)) < 1.0)))
    return out


def crank_window(e: float = 0.63, n: int = 1, linkage: Linkage | None = None,
                 g: float = G) -> tuple[float, float]:
    """The crank speeds [rad/s] for which the slider-crank has a *stable* period-1 orbit.

    Lower end: the orbit is born at the fastest point (``Y'`` maximal, ``A = 0``, eigenvalue +1):
    ``w = sqrt(K / max Y')``. Upper end: the hit angle has moved far enough past the fastest
    point that ``Y''(theta) w^2 = -2 g (1+e^2)/(1+e)^2`` (eigenvalue -1, period doubling).
    """
    from scipy.optimize import brentq

    lk = linkage or Linkage()
    e = _check_e(e)
    K = _K(e, n, g)
    tf = lk.theta_fastest
    w_lo = math.sqrt(K / float(lk.dheight(tf)))
    a_lo, _ = schaal_atkeson_bounds(e, g)

    # along the decelerating side, parametrise by the hit angle: w(th)^2 = K / Y'(th)
    def accel(th):
        return float(lk.d2height(th)) * K / float(lk.dheight(th)) - a_lo

    th_hi = lk.theta_top - 1e-9
    require(accel(th_hi) < 0, "no period-doubling bound found on the rising branch")
    th = brentq(accel, tf, th_hi, xtol=1e-14)
    return w_lo, math.sqrt(K / float(lk.dheight(th)))


# ----- open control: the exact impact map, many crank speeds at once ----------------------------
@dataclass(frozen=True)
class OpenLoopScan:
    """Apex heights of the exact impact map for a grid of crank speeds (the bifurcation diagram)."""

    omega: np.ndarray  #: crank speeds [rad/s], shape (m,)
    apex: np.ndarray  #: apexes after the transient, (m, keep) [m]; NaN once the ball is lost
    hit_time: np.ndarray  #: the hit times of the kept bounces, (m, keep) [s]
    period: np.ndarray  #: detected period (1, 2, 4, 8), 0 = none found (chaos/long), -1 = lost
    e: float
    transient: int


def _plate_Y(lk: Linkage, th):
    c = lk.alpha - lk.beta * np.cos(th)
    return lk.L1 * np.sin(th) + lk.L2 * np.sqrt(1.0 - c * c) - lk.y_min


def open_loop_apexes(omegas, *, e: float = 0.63, release_height: float = 0.15, theta0=None,
                     transient: int = 150, keep: int = 48, linkage: Linkage | None = None,
                     g: float = G, grid: int = 48, rest_speed: float = 1e-3) -> OpenLoopScan:
    """Iterate the exact impact map of a ball on the slider-crank at constant crank speeds.

    For each crank speed ``w`` the plate is at ``Y(theta0 + w t)`` (Eq. 1, displacement), the ball
    is released at rest from ``release_height`` at t = 0 (as the simulator's open-loop preset:
    plate starting at its lowest point, ``theta0 = theta_bottom``), every hit applies Eq. 13
    with restitution ``e``. The next hit is the first root of ball - plate: the candidates lie
    where the ball is inside the stroke [0, stroke], which is sampled on ``grid`` points per
    crossing and the first sign change refined by bisection to ~1e-13 s. A hit that leaves the
    ball slower than the plate + ``rest_speed`` ends that run (the ball would rest/chatter: NaN).

    Returns the ``keep`` apexes after ``transient`` bounces for each speed, and their period.
    """
    lk = linkage or Linkage()
    e = require_finite("e", e)
    require(0.0 <= e <= 1.0, f"restitution e must be in [0, 1], got {e}")
    w = np.atleast_1d(np.asarray(omegas, dtype=float))
    require(w.ndim == 1 and w.size >= 1 and np.all(np.isfinite(w)) and np.all(w > 0),
            "crank speeds must be a 1-d array of positive finite numbers")
    require(isinstance(transient, (int, np.integer)) and transient >= 0, "transient must be an integer >= 0")
    require(isinstance(keep, (int, np.integer)) and keep >= 2, "keep must be an integer >= 2")
    S = lk.stroke
    m = w.size
    rh = np.broadcast_to(np.asarray(release_height, dtype=float), (m,)).copy()
    th0 = np.broadcast_to(np.asarray(lk.theta_bottom if theta0 is None else theta0, dtype=float), (m,)).copy()
    require(np.all(np.isfinite(rh)) and np.all(np.isfinite(th0)), "release heights and theta0 must be finite")
    require(np.all(rh > _plate_Y(lk, th0)), "the ball must be released above the plate")
    tb = np.zeros(m)  # start of the current flight
    hb = np.full(m, rh)
    vb = np.zeros(m)
    alive = np.ones(m, dtype=bool)
    n_tot = transient + keep
    apex = np.full((m, keep), np.nan)
    times = np.full((m, keep), np.nan)
    s = np.linspace(0.0, 1.0, grid + 1)[1:]  # fractions of each candidate interval

    def gap(tau, idx):
        return hb[idx] + tau * (vb[idx] - 0.5 * g * tau) - _plate_Y(lk, th0[idx] + w[idx] * (tb[idx] + tau))

    for k in range(n_tot):
        idx = np.nonzero(alive)[0]
        if idx.size == 0:
            break
        h, v = hb[idx], vb[idx]
        # ball inside the stroke: first while rising (if it starts below S), then while falling
        t_exit = (v + np.sqrt(v * v + 2 * g * h)) / g  # ball at 0: the plate has been met by then
        disc = v * v - 2 * g * (S - h)
        above = disc > 0  # the ball's apex is above the stroke
        sq = np.sqrt(np.where(above, disc, 0.0))
        t_up = np.where(above & (h < S), (v - sq) / g, 0.0)  # leaves the band upward
        t_up = np.where(above & (h >= S), 0.0, t_up)
        t_in = np.where(above, (v + sq) / g, 0.0)  # enters the band falling (0: always inside)
        found = np.full(idx.size, np.nan)
        lo_b = np.zeros(idx.size)
        hi_b = np.zeros(idx.size)
        for a_, b_ in ((np.zeros(idx.size), t_up), (t_in, t_exit)):
            need = np.isnan(found) & (b_ > a_)
            if not np.any(need):
                continue
            j = np.nonzero(need)[0]
            start = np.maximum(a_[j], 1e-9)
            taus = start[:, None] + (b_[j] - start)[:, None] * s[None, :]
            gv = gap(taus, idx[j][:, None])
            neg = gv <= 0.0
            has = neg.any(axis=1)
            first = np.argmax(neg, axis=1)
            jj = j[has]
            f = first[has]
            hi_b[jj] = taus[has, f]
            lo_b[jj] = np.where(f > 0, taus[has, np.maximum(f - 1, 0)], start[has])
            found[jj] = 1.0
        ok = ~np.isnan(found)
        lost = idx[~ok]
        alive[lost] = False
        idx, lo_b, hi_b = idx[ok], lo_b[ok], hi_b[ok]
        for _ in range(60):
            mid = 0.5 * (lo_b + hi_b)
            pos = gap(mid, idx) > 0.0
            lo_b = np.where(pos, mid, lo_b)
            hi_b = np.where(pos, hi_b, mid)
            if np.all(hi_b - lo_b < 1e-13):
                break
        tau = 0.5 * (lo_b + hi_b)
        tc = tb[idx] + tau
        th = th0[idx] + w[idx] * tc
        Yc = _plate_Y(lk, th)
        vpl = np.asarray(lk.dheight(th)) * w[idx]
        vin = vb[idx] - g * tau
        vout = (1.0 + e) * vpl - e * vin
        stuck = vout - vpl < rest_speed
        alive[idx[stuck]] = False
        tb[idx], hb[idx], vb[idx] = tc, Yc, vout
        if k >= transient:
            good = idx[~stuck]
            apex[good, k - transient] = Yc[~stuck] + np.maximum(vout[~stuck], 0) ** 2 / (2 * g)
            times[good, k - transient] = tc[~stuck]
    apex[~alive] = np.nan
    return OpenLoopScan(w, apex, times, detect_period(apex), float(e), int(transient))


def detect_period(apex: np.ndarray, rtol: float = 1e-6) -> np.ndarray:
    """Smallest p in (1, 2, 4, 8) with apex[i + p] = apex[i] (to ``rtol``) along each row.

    0 = no such p (chaotic or a longer period), -1 = the run was lost (NaN).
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
    w = np.asarray(omega, dtype=float)
    p = np.asarray(period)
    best, cur, start = (0, None), 0, None
    for i, pi in enumerate(p):
        if pi == 1:
            if cur == 0:
                start = i
            cur += 1
            if cur > best[0]:
                best = (cur, (start, i))
        else:
            cur = 0
    if best[1] is None:
        raise LifterError("no period-1 crank speed in this scan")
    i0, i1 = best[1]
    return float(w[i0]), float(w[i1])


# ----- Controller 1 with an ideal Controller 2: the bounce-to-bounce map ------------------------
@dataclass(frozen=True)
class LoopSetup:
    """What the bounce map needs besides Controller 1's parameters.

    Hr        : desired apex [m above the lowest point]
    e_real    : the real restitution (Section 5: 0.63; Controller 1 believes ``c1.e`` = 0.65)
    c1        : :class:`lifter_lib.controller1.Controller1Params` (gains, gain units, nominal e)
    g         : gravity [m/s^2]
    coast_alpha : after its target time the crank coasts with zero input; on the plant
                a/(s(s+alpha)) its speed then decays as exp(-alpha t). 0 (default) is the ideal
                Controller 2's constant speed; the plant's 0.3 shows what the coast adds.
    """

    Hr: float = 0.25
    e_real: float = 0.63
    c1: object = None
    g: float = G
    coast_alpha: float = 0.0

    def __post_init__(self):
        from .controller1 import Controller1Params

        if self.c1 is None:
            object.__setattr__(self, "c1", Controller1Params())
        require(isinstance(self.c1, Controller1Params), "c1 must be a Controller1Params")
        e = require_finite("e_real", self.e_real)
        require(0.0 < e < 1.0, f"e_real must be in (0, 1), got {e}")
        Hr = require_finite("Hr", self.Hr)
        require(Hr > self.c1.Ypref, f"Hr = {Hr:g} m must be above Y_pref = {self.c1.Ypref:.4g} m")
        require(require_finite("coast_alpha", self.coast_alpha) >= 0, "coast_alpha must be >= 0")


#: names of the components of the bounce map's state (after hit k, before Controller 1 acts)
STATE_NAMES = ("theta", "omega", "V_bf", "T", "sum_eT", "sum_ey")


def bounce_map(x, setup: LoopSetup) -> np.ndarray:
    """One bounce of the closed loop with an ideal Controller 2 (Eqs. 10-21 + Eqs. 6-8).

    State ``x`` at hit k: crank angle on the rising branch theta(k) [rad], crank speed omega(k)
    [rad/s], the ball's true incoming speed V_bf(k) [m/s], the measured interval T(k) [s], and
    Controller 1's sums of e_T and e_y *before* hit k [s, m]. Steps:

    1. Controller 1 (``next_targets``, unchanged) at hit k, with a previous hit chosen so that the
       drag-free interval estimate reproduces V_bf(k) exactly;
    2. the real impact (Eq. 13 with ``e_real``): V_ba = (1 + e) Y'(theta) omega - e V_bf;
    3. ideal Controller 2: the crank follows the minimum-energy plan (Eq. 7) from
       (theta, omega) to (M_ref, Vm_ref) in T_ref, then turns on at Vm_ref;
    4. the next hit: the first zero of ball - plate (brentq, 1e-14 s).
    Returns the state at hit k+1.
    """
    from scipy.optimize import brentq

    from .controller1 import Controller1State, Measurement, next_targets
    from .min_energy import coefficients

    p = setup.c1
    lk = p.linkage
    g = p.g
    th, om, vbf, T, sT, sy = (float(v) for v in x)
    Y = float(lk.displacement(th))
    vpl = float(lk.dheight(th)) * om
    # a previous hit at height Y_prev, T ago, that makes the interval estimate equal V_bf:
    # V_bf = (Y - Y_prev + g T^2/2)/T - g T  =>  Y_prev = Y + g T^2/2 - (V_bf + g T) T
    y_prev = Y + 0.5 * g * T * T - (vbf + g * T) * T
    state = Controller1State(k=2, t_last=0.0, y_last=y_prev, sum_eT=sT, sum_ey=sy)
    tg, new = next_targets(state, Measurement(T, Y, vpl, th, om, setup.Hr), p)
    vba = (1.0 + setup.e_real) * vpl - setup.e_real * vbf
    Tr = tg.T_ref
    alc = setup.coast_alpha
    C1, C2 = coefficients(th, om, tg.M_ref, tg.Vm_ref, Tr, 1.0)
    C1, C2 = float(C1), float(C2)

    def crank(tau):
        if tau <= Tr:
            return -C1 * tau**3 / 6 - C2 * tau**2 / 2 + om * tau + th, -C1 * tau**2 / 2 - C2 * tau + om
        if alc > 0:
            d = tau - Tr
            return tg.M_ref + tg.Vm_ref * (-math.expm1(-alc * d)) / alc, tg.Vm_ref * math.exp(-alc * d)
        return tg.M_ref + tg.Vm_ref * (tau - Tr), tg.Vm_ref

    def gap(tau):
        return Y + tau * (vba - 0.5 * g * tau) - float(lk.displacement(crank(tau)[0]))

    # first sign change after the ball has left: scan (vectorised), then refine
    taus = np.linspace(0.2 * Tr, 1.6 * Tr, 561)
    dd = np.maximum(taus - Tr, 0.0)
    coast = tg.M_ref + (tg.Vm_ref * (-np.expm1(-alc * dd)) / alc if alc > 0 else tg.Vm_ref * dd)
    ang = np.where(taus <= Tr, -C1 * taus**3 / 6 - C2 * taus**2 / 2 + om * taus + th, coast)
    gv = Y + taus * (vba - 0.5 * g * taus) - np.asarray(lk.displacement(ang))
    neg = np.nonzero(gv <= 0)[0]
    if neg.size == 0 or neg[0] == 0:
        raise LifterError("bounce map: no next hit found (the loop has left its working range)")
    i = neg[0]
    tau = brentq(gap, taus[i - 1], taus[i], xtol=1e-15, rtol=1e-15)
    thc, omc = crank(tau)
    thc = float(lk.theta_from_displacement(min(max(float(lk.displacement(thc)), 0.0), lk.stroke)))
    # (the hit is on the rising branch: re-express the angle there, so the state is periodic)
    return np.array([thc, omc, vba - g * tau, tau, new.sum_eT, new.sum_ey])


@dataclass(frozen=True)
class LoopAnalysis:
    """Fixed point, Jacobian and eigenvalues of :func:`bounce_map`."""

    fixed_point: np.ndarray  #: in the order of ``names``
    jacobian: np.ndarray
    eigenvalues: np.ndarray  #: sorted by decreasing magnitude
    names: tuple  #: the state components kept (a sum whose gain is zero is dropped)
    apex: float  #: the steady apex [m]
    hit_height: float  #: the steady hit height [m]

    @property
    def spectral_radius(self) -> float:
        return float(np.max(np.abs(self.eigenvalues)))


def _reduced(setup: LoopSetup):
    """Indices of the state kept: drop a sum whose integral gain is zero (it would drift)."""
    keep = [0, 1, 2, 3]
    if setup.c1.Ki != 0.0:
        keep.append(4)
    if setup.c1.Kiy != 0.0:
        keep.append(5)
    return keep


def _initial_guess(setup: LoopSetup) -> np.ndarray:
    p = setup.c1
    lk = p.linkage
    g = p.g
    v = math.sqrt(2 * g * (setup.Hr - p.Ypref))
    th = float(lk.theta_from_displacement(p.Ypref))
    vpl = (1 - setup.e_real) / (1 + setup.e_real) * v  # the period-1 plate speed at Hr
    return np.array([th, vpl / float(lk.dheight(th)), -v, 2 * v / g, 0.0, 0.0])


def analyse_loop(setup: LoopSetup, *, x0=None, iterations: int = 30, h: float = 1e-6) -> LoopAnalysis:
    """Fixed point of :func:`bounce_map` (iterate, then Newton-polish) and its eigenvalues.

    A few iterations bring the state close enough for the Newton polish (fsolve) to converge:
    with the slow Section 5 loop (|lambda| = 0.98) 30 iterations give the same fixed point to
    1e-14 and the same eigenvalues to 1e-8 as 400, at a seventh of the cost (a slider redraws it).

    The Jacobian is taken by central differences with relative step ``h`` on the kept state.
    Unstable loops (e.g. the Section 5 gains read as plate corrections) are handled by starting
    the polish from the fixed point of the same loop with the feedback scaled down (continuation).
    """
    from scipy.optimize import fsolve

    keep = _reduced(setup)
    full = _initial_guess(setup) if x0 is None else np.asarray(x0, dtype=float).copy()

    def F(z):
        xx = full.copy()
        xx[keep] = z
        y = bounce_map(xx, setup)
        return y[keep] - z

    # 1) iterate (stable loops come close), then Newton-polish; 2) if that fails, continuation
    #    from the loop without feedback, scaling the gains up to their values
    def polish(x_start, sub):
        def Fs(z):
            xx = x_start.copy()
            xx[keep] = z
            return bounce_map(xx, sub)[keep] - z

        try:
            z, info, ier, msg = fsolve(Fs, x_start[keep], full_output=True, xtol=1e-13)
            ok = np.all(np.isfinite(z)) and np.max(np.abs(Fs(z))) < 1e-9
        except LifterError:
            ok = False
        if not ok:
            return None
        out = x_start.copy()
        out[keep] = z
        return out

    x = full.copy()
    try:
        for _ in range(iterations):
            xn = bounce_map(x, setup)
            for i in range(6):
                if i not in keep:
                    xn[i] = x[i]
            done = np.max(np.abs(xn - x)) < 1e-13
            x = xn
            if done:
                break
    except LifterError:
        x = full.copy()
    found = polish(x, setup)
    if found is None:
        c1 = setup.c1
        x = full.copy()
        zero = replace(setup, c1=c1.without_feedback())
        for _ in range(iterations):
            x = bounce_map(x, zero)
        x[4:] = 0.0
        for sc in np.linspace(0.05, 1.0, 20):
            sub = replace(setup, c1=replace(c1, Kp=sc * c1.Kp, Ki=sc * c1.Ki, Kpy=sc * c1.Kpy, Kiy=sc * c1.Kiy))
            nxt = polish(x, sub)
            if nxt is None:
                raise LifterError("bounce map: no fixed point found (continuation in the gains failed)")
            x = nxt
        found = x
    full = found
    z = found[keep]
    x = full.copy()
    x[keep] = z
    n = len(keep)
    J = np.empty((n, n))
    for j in range(n):
        step = h * max(1.0, abs(z[j]))
        zp, zm = z.copy(), z.copy()
        zp[j] += step
        zm[j] -= step
        xp, xm = x.copy(), x.copy()
        xp[keep] = zp
        xm[keep] = zm
        J[:, j] = (bounce_map(xp, setup)[keep] - bounce_map(xm, setup)[keep]) / (2 * step)
    lam = np.linalg.eigvals(J)
    lam = lam[np.argsort(-np.abs(lam), kind="stable")]
    lk = setup.c1.linkage
    th, om, vbf = x[0], x[1], x[2]
    Y = float(lk.displacement(th))
    vba = (1 + setup.e_real) * float(lk.dheight(th)) * om - setup.e_real * vbf
    return LoopAnalysis(x[keep], J, lam, tuple(STATE_NAMES[i] for i in keep),
                        Y + vba * vba / (2 * setup.c1.g), Y)


def controller1_eigenvalues(Kp: float, Ki: float, Kpy: float, Kiy: float, *, gain_units: str = "crank",
                            Hr: float = 0.25, e_nominal: float = 0.65, e_real: float = 0.63) -> np.ndarray:
    """Eigenvalues of the bounce map for the given gains (sorted by decreasing magnitude)."""
    from .controller1 import Controller1Params

    c1 = Controller1Params(e=e_nominal, Kp=Kp, Ki=Ki, Kpy=Kpy, Kiy=Kiy, gain_units=gain_units)
    return analyse_loop(LoopSetup(Hr=Hr, e_real=e_real, c1=c1)).eigenvalues


# ----- the decoupled approximation ---------------------------------------------------------------
@dataclass(frozen=True)
class LoopGains:
    """Per-bounce loop gains of the two feedback loops (decoupled approximation).

    time   : g_T = d T(k+2) / d(correction at hit k) = 2 (1 + e) / g * s_T
    height : g_y = d Y_p(k+1) / d(correction at hit k) = s_y * |V_bf| / (|V_bf| + V_L)
    where s_T = s_y = dY/dtheta at the hit for corrections read as crank corrections, 1 for plate
    corrections; the factor |V_bf|/(|V_bf| + V_L) is the part of a higher plate that is not eaten
    by the ball meeting it earlier.
    """

    time: float
    height: float


def loop_gains(setup: LoopSetup) -> LoopGains:
    p = setup.c1
    lk = p.linkage
    g = p.g
    th = float(lk.theta_from_displacement(p.Ypref))
    dY = float(lk.dheight(th))
    v = math.sqrt(2 * g * (setup.Hr - p.Ypref))
    vL = (1 - setup.e_real) / (1 + setup.e_real) * v
    s = dY if p.gain_units == "crank" else 1.0
    return LoopGains(2.0 * (1.0 + setup.e_real) / g * s, s * v / (v + vL))


def loop_polynomials(setup: LoopSetup) -> tuple[np.ndarray, np.ndarray]:
    """Characteristic polynomials (coefficients, highest power first) of the decoupled loops.

    time loop   (the correction made at hit k changes the interval T(k+2)):
        e_T(k+2) = -g_T (Kp e_T(k) + Ki sum_{j<=k} e_T(j))
        =>  z^3 - z^2 + g_T (Kp + Ki) z - g_T Kp = 0
    height loop (the correction made at hit k changes the hit height Y_p(k+1)):
        e_y(k+1) = -g_y (Kpy e_y(k) + Kiy sum_{j<=k} e_y(j))
        =>  z^2 - (1 - g_y (Kpy + Kiy)) z - g_y Kpy = 0
    The full map adds the feedforward's residual memory (e_real vs e) and the couplings.
    """
    p = setup.c1
    lg = loop_gains(setup)
    gT, gy = lg.time, lg.height
    time = np.array([1.0, -1.0, gT * (p.Kp + p.Ki), -gT * p.Kp])
    height = np.array([1.0, -(1.0 - gy * (p.Kpy + p.Kiy)), -gy * p.Kpy])
    return time, height


def decoupled_eigenvalues(setup: LoopSetup) -> np.ndarray:
    """Roots of both :func:`loop_polynomials`, sorted by decreasing magnitude."""
    t, h = loop_polynomials(setup)
    lam = np.concatenate([np.roots(t), np.roots(h)])
    return lam[np.argsort(-np.abs(lam), kind="stable")]


__all__ = ["schaal_atkeson_bounds", "impact_jacobian", "holmes_window", "sinusoid_window_speed",
           "Period1Orbit", "crank_period1", "crank_window", "OpenLoopScan", "open_loop_apexes",
           "detect_period", "period1_interval", "LoopSetup", "STATE_NAMES", "bounce_map",
           "LoopAnalysis", "analyse_loop", "controller1_eigenvalues", "LoopGains", "loop_gains",
           "loop_polynomials", "decoupled_eigenvalues", "orbit_release"]


def orbit_release(omega: float, e: float = 0.63, *, perturb: float = 0.02, linkage: Linkage | None = None,
                  g: float = G) -> tuple[float, float]:
    """A release (height [m], initial crank angle [rad]) that drops the ball onto the period-1 orbit.

    The ball falls from the orbit's apex times ``1 + perturb`` and the crank starts so that it
    reaches the orbit's hit angle when the ball arrives. Where no orbit exists (below the window)
    the marginal orbit of the window's lower end is used. For the bifurcation diagram: each crank
    speed then tests the *local* stability of its own orbit, which is what the window predicts.
    """
    lk = linkage or Linkage()
    orbits = [o for o in crank_period1(omega, e, 1, lk, g)]
    if orbits:
        o = orbits[-1]  # the one past the fastest point
        th, Y, apex = o.theta, o.hit_height, o.apex
    else:
        th = lk.theta_fastest
        Y = float(lk.displacement(th))
        v = g * math.pi / omega
        apex = Y + v * v / (2 * g)
    h = Y + (apex - Y) * (1.0 + perturb)
    t_fall = math.sqrt(2 * (h - Y) / g)
    return h, th - omega * t_fall


# ----- eigenvalues fitted from a simulated run -----------------------------------------------------
def states_from_hits(hit_time, hit_height, plate_speed, ball_speed_before, Hr, c1=None) -> np.ndarray:
    """The bounce map's state (see :data:`STATE_NAMES`) at each hit of a collision table.

    theta from the hit height (rising branch of Eq. 1), omega = plate speed / (dY/dtheta),
    V_bf the ball's speed before the hit, T the interval since the previous hit, and the sums of
    e_T = T_des - T (Eq. 16 with Y_pref) and e_y = Y_pref - Y_p (Eq. 18) over the hits before,
    as Controller 1 forms them (the first hit after the release has no interval: row 0 is
    dropped). Returns an array (n_hits - 1, 6).
    """
    from .controller1 import Controller1Params

    c1 = Controller1Params() if c1 is None else c1
    lk, g = c1.linkage, c1.g
    t = np.asarray(hit_time, float)
    Y = np.asarray(hit_height, float)
    require(t.ndim == 1 and t.size >= 3, "need at least three hits")
    th = np.asarray(lk.theta_from_displacement(np.clip(Y, 0.0, lk.stroke)))
    om = np.asarray(plate_speed, float) / np.asarray(lk.dheight(th))
    T = np.diff(t)
    Tdes = 2.0 * np.sqrt(2.0 * g * (np.asarray(Hr, float)[1:] - c1.Ypref)) / g
    eT = Tdes - T
    ey = c1.Ypref - Y[1:]
    # sums *before* each hit: hit 1 is the first with errors (Controller 1 skips hit 0)
    sT = np.concatenate([[0.0], np.cumsum(eT)[:-1]])
    sy = np.concatenate([[0.0], np.cumsum(ey)[:-1]])
    return np.column_stack([th[1:], om[1:], np.asarray(ball_speed_before, float)[1:], T, sT, sy])


def fit_linear_map(X: np.ndarray, U=None, keep=None) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares fit of x(k+1) = A x(k) + B u(k) + c over a state sequence (rows of X).

    ``U`` (optional, shape (n,) or (n, m)) is a known input (e.g. the desired height Hr at each
    hit); ``keep`` selects the state columns. Returns (A, eigenvalues of A sorted by magnitude).
    Columns are scaled to unit spread before the fit, so the result does not depend on units.
    """
    X = np.asarray(X, float)
    if keep is not None:
        X = X[:, list(keep)]
    n, d = X.shape
    cols = [X[:-1]]
    if U is not None:
        Uu = np.asarray(U, float).reshape(n, -1)
        cols.append(Uu[:-1])
    cols.append(np.ones((n - 1, 1)))
    R = np.hstack(cols)
    require(n - 1 > R.shape[1], f"need more than {R.shape[1]} bounces to fit the map, got {n - 1}")
    sc = np.std(X, axis=0)
    sc = np.where(sc > 0, sc, 1.0)
    Rs = R.copy()
    Rs[:, :d] /= sc
    coef, *_ = np.linalg.lstsq(Rs, X[1:] / sc, rcond=None)
    A = coef[:d].T  # scaled coordinates: similar to the physical A
    lam = np.linalg.eigvals(A)
    lam = lam[np.argsort(-np.abs(lam), kind="stable")]
    return (A * sc[:, None]) / sc[None, :], lam

__all__ += ["states_from_hits", "fit_linear_map"]


@dataclass(frozen=True)
class MapCheck:
    """Eigenvalues of the bounce map against those fitted to a simulated run."""

    predicted: np.ndarray  #: sorted by decreasing magnitude
    fitted: np.ndarray
    dominant: np.ndarray  #: mask of the predicted eigenvalues with |lambda| >= ``min_modulus``
    max_error: float  #: largest | |fitted| - |predicted| | over the dominant ones
    max_error_all: float  #: the same over all eigenvalues
    n_bounces: int


def map_vs_simulator(c1=None, *, Hr: float = 0.25, duration: float = 60.0, amplitude: float = 0.01,
                     every: float = 3.0, seed: int = 1, skip: int = 10, min_modulus: float = 0.3) -> MapCheck:
    """Fit the bounce map to the scalar simulator and compare eigenvalues with :func:`analyse_loop`.

    The simulator (Section 5's run, real Controller 2: N = 4, plant alpha = 0.3) is excited by
    changing Hr every ``every`` s to Hr + U(-amplitude, amplitude) (seeded); the state at each hit
    (:func:`states_from_hits`) is fitted by x(k+1) = A x(k) + B Hr(k) + c after ``skip`` hits.
    Eigenvalues below ``min_modulus`` decay within two bounces and are hardly excited: their
    fitted values change with the excitation, so the headline error is over the dominant ones.
    """
    from .controller1 import Controller1Params
    from .simulator import LiftingSetup, simulate

    c1 = Controller1Params() if c1 is None else c1
    rng = np.random.default_rng(seed)
    hr = ((0.0, Hr),) + tuple((float(t), float(Hr + rng.uniform(-amplitude, amplitude)))
                              for t in np.arange(every, duration, every))
    r = simulate(LiftingSetup(duration=duration, hr=hr, c1=c1))
    require(r.status == "lifting", f"the simulated run was lost: {r.lost_reason}")
    c = r.collisions
    X = states_from_hits(c.measured_time, c.hit_height, c.plate_speed, c.ball_speed_before, c.Hr, c1)
    setup = LoopSetup(Hr=Hr, c1=c1)
    keep = _reduced(setup)
    _, fitted = fit_linear_map(X[skip:], c.Hr[1:][skip:], keep)
    pred = analyse_loop(setup).eigenvalues
    dom = np.abs(pred) >= min_modulus
    d = np.abs(np.abs(fitted) - np.abs(pred))
    return MapCheck(pred, fitted, dom, float(np.max(d[dom])) if dom.any() else 0.0, float(np.max(d)),
                    int(X.shape[0] - skip))


__all__ += ["MapCheck", "map_vs_simulator"]
