"""Controller 1 with an ideal Controller 2: the bounce-to-bounce map (Section 4, Eqs. 10-21).

With an ideal Controller 2 the crank follows the minimum-energy plan (Eqs. 6-8) exactly from the
hit to Controller 1's targets, then coasts. The map's fixed point and Jacobian give the loop's
eigenvalues; :func:`loop_polynomials` is the decoupled approximation that explains them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..ball import Ball, impact
from ..ball.flight import flight, launch_speed
from ..ball.hits import next_hit
from ..control.controller1 import Controller1Params, Controller1State, Measurement, next_targets
from ..control.min_energy import coefficients, plan_state
from ..errors import LifterError, require, require_finite
from ..machine.linkage import plate_state
from ..machine.motor import propagate_crank


# ----- Controller 1 with an ideal Controller 2: the bounce-to-bounce map ------------------------
@dataclass(frozen=True)
class LoopSetup:
    """What the bounce map needs besides Controller 1's parameters.

    Parameters
    ----------
    Hr : float
        Desired apex [m above the lowest point], above ``c1.Ypref``.
    e_real : float
        The real restitution (Section 5: 0.63; Controller 1 believes ``c1.e`` = 0.65).
    c1 : Controller1Params, optional
        Controller 1's gains, gain units and nominal e (default: Section 5's).
    coast_alpha : float
        The pole [1/s] the crank coasts with after its target time (0: the ideal Controller 2's
        constant speed; the plant's 0.3 shows what the coast adds).
    """

    Hr: float = 0.25
    e_real: float = 0.63
    c1: object = None
    coast_alpha: float = 0.0

    def __post_init__(self):
        if self.c1 is None:
            object.__setattr__(self, "c1", Controller1Params())
        require(isinstance(self.c1, Controller1Params), "c1 must be a Controller1Params")
        e = require_finite("e_real", self.e_real)
        require(0.0 < e < 1.0, f"e_real must be in (0, 1), got {e}")
        Hr = require_finite("Hr", self.Hr)
        require(Hr > self.c1.Ypref, f"Hr = {Hr:g} m must be above Y_pref = {self.c1.Ypref:.4g} m")
        require(require_finite("coast_alpha", self.coast_alpha) >= 0, "coast_alpha must be >= 0")


_MAX_FLIGHT = 30.0  #: the longest flight [s] the map follows (Section 5's last about 0.5 s)

#: the components of the bounce map's state (after hit k, before Controller 1 acts)
STATE_NAMES = ("theta", "omega", "V_bf", "T", "sum_eT", "sum_ey")


def bounce_map(x, setup: LoopSetup) -> np.ndarray:
    """The state ``x`` (:data:`STATE_NAMES`) at hit k+1 from hit k, with an ideal Controller 2
    (Eqs. 10-21 with Eqs. 6-8): Controller 1 acts, the ball leaves by Eq. 13 with ``e_real``, the
    crank follows the plan to (M_ref, Vm_ref) in T_ref and coasts; the next hit is the first zero of
    ball - plate (a LifterError when there is none: the loop left its working range).

    >>> import numpy as np
    >>> a = analyse_loop(LoopSetup())
    >>> bool(np.allclose(bounce_map(a.fixed_point, LoopSetup()), a.fixed_point, atol=1e-9))
    True
    """
    p = setup.c1
    lk = p.linkage
    g = p.g
    th, om, vbf, T, sT, sy = (float(v) for v in x)
    Y = float(lk.displacement(th))
    vpl = float(lk.dheight(th)) * om
    y_prev = flight(Y, vbf, -T, g)[0]  # the previous hit: this flight traced back T
    state = Controller1State(k=2, t_last=0.0, y_last=y_prev, sum_eT=sT, sum_ey=sy)
    tg, new = next_targets(state, Measurement(T, Y, vpl, th, om, setup.Hr), p)
    vba = impact(vpl, vbf, setup.e_real)
    Tr = tg.T_ref
    if Tr > _MAX_FLIGHT:  # the hit search steps 2.5 ms up to 1.6 T_ref: keep it bounded
        raise LifterError(f"bounce map: Controller 1 predicts a flight of {Tr:.3g} s (beyond {_MAX_FLIGHT:g} s): "
                          "the loop has left its working range")
    crank = ideal_crank(th, om, tg, setup.coast_alpha)

    def gap(tau):
        thx, omx = crank(tau)
        y, v = plate_state(thx, omx, *lk.dims)
        hb, vb = flight(Y, vba, tau, g)
        return hb - (y - lk.y_min), vb - v

    tau = _first_hit(gap, Tr, Ball(g=g).above(Y, vba, lk.stroke + 1e-9)[1])
    thc, omc = crank(tau)
    thc = float(lk.theta_from_displacement(min(max(float(lk.displacement(thc)), 0.0), lk.stroke)))
    # (the hit is on the rising branch: re-express the angle there, so the state is periodic)
    return np.array([thc, omc, vba - g * tau, tau, new.sum_eT, new.sum_ey])


def ideal_crank(theta: float, omega: float, targets, coast_alpha: float = 0.0):
    """The crank under an ideal Controller 2: the plan (Eqs. 7-8) to the targets, then a coast.

    Parameters
    ----------
    theta, omega : float
        Crank angle [rad] and speed [rad/s] at the hit.
    targets : Targets
        Controller 1's targets for the next hit (``T_ref``, ``M_ref``, ``Vm_ref``).
    coast_alpha : float
        Motor pole [1/s] of the coast after ``T_ref`` (0: constant speed).

    Returns
    -------
    callable
        ``crank(tau) -> (angle, speed)``, tau [s] the time since the hit.
    """
    Tr, M, Vm = targets.T_ref, float(targets.M_ref), float(targets.Vm_ref)
    C1, C2 = (float(c) for c in coefficients(theta, omega, M, Vm, Tr, 1.0))

    def crank(tau):
        if tau <= Tr:
            return plan_state(theta, omega, C1, C2, tau)
        return propagate_crank(M, Vm, 0.0, tau - Tr, 1.0, coast_alpha)
    return crank


def _first_hit(gap, Tr: float, t_down: float, step: float = 0.0025) -> float:
    """The first hit after the ball has left the stroke (or after 0.2 T_ref), searched in steps up to 1.6 T_ref."""
    t = t_down if math.isfinite(t_down) else 0.2 * Tr
    while t < 1.6 * Tr:
        tc = next_hit(gap, t, t + step, 1e-15)
        if tc is not None and tc > t:
            return tc
        if tc is not None:
            break
        t += step
    raise LifterError("bounce map: no next hit found (the loop has left its working range)")


@dataclass(frozen=True)
class LoopAnalysis:
    """Fixed point, Jacobian and eigenvalues of :func:`bounce_map`.

    Attributes
    ----------
    fixed_point : np.ndarray
        The fixed point, in the order of ``names``.
    jacobian : np.ndarray
        The Jacobian of the map on the kept state (central differences).
    eigenvalues : np.ndarray
        Its eigenvalues, sorted by decreasing magnitude.
    names : tuple
        The state components kept (a sum whose gain is zero is dropped).
    apex, hit_height : float
        The steady apex and hit height [m].
    """

    fixed_point: np.ndarray
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    names: tuple
    apex: float
    hit_height: float

    @property
    def spectral_radius(self) -> float:
        """The largest eigenvalue magnitude (the loop is stable below 1)."""
        return float(np.max(np.abs(self.eigenvalues)))


def _reduced(setup: LoopSetup):
    """Indices of the state kept: drop a sum whose integral gain is zero (it would drift)."""
    return [0, 1, 2, 3] + [4] * (setup.c1.Ki != 0.0) + [5] * (setup.c1.Kiy != 0.0)


def orbit_guess(setup: LoopSetup) -> np.ndarray:
    """The drag-free period-1 orbit at Hr: a starting state for the fixed point of the bounce map.

    Parameters
    ----------
    setup : LoopSetup
        Hr, the real e and Controller 1's parameters.

    Returns
    -------
    ndarray
        The state (crank angle, crank speed, ball speed, interval, and the two integral sums).
    """
    p = setup.c1
    lk = p.linkage
    g = p.g
    v = launch_speed(setup.Hr, p.Ypref, g)
    th = float(lk.theta_from_displacement(p.Ypref))
    return np.array([th, _period1_plate_speed(setup.e_real, v) / float(lk.dheight(th)), -v, 2 * v / g, 0.0, 0.0])


def _period1_plate_speed(e, v):
    """The plate speed at the hit that sends a ball arriving at -v back at v (Eq. 13, heavy plate)."""
    return (1 - e) / (1 + e) * v


def _polish(x_start, setup: LoopSetup, keep):
    """A fixed point of the bounce map polished by fsolve from ``x_start``; None if it fails."""
    def F(z):
        xx = x_start.copy()
        xx[keep] = z
        return bounce_map(xx, setup)[keep] - z

    from scipy.optimize import fsolve  # not at the top: it takes 0.45 s to import

    try:
        z, *_ = fsolve(F, x_start[keep], full_output=True, xtol=1e-13)
        if not (np.all(np.isfinite(z)) and np.max(np.abs(F(z))) < 1e-9):
            return None
    except LifterError:
        return None
    out = x_start.copy()
    out[keep] = z
    return out


def _fixed_point(setup: LoopSetup, start, keep):
    """Iterate the map, then polish; if that fails, continue from the loop without feedback, scaling
    the gains up to their values."""
    x, drop = start.copy(), [i for i in range(6) if i not in keep]
    try:
        for _ in range(30):
            xn = bounce_map(x, setup)
            xn[drop] = x[drop]
            done = np.max(np.abs(xn - x)) < 1e-13
            x = xn
            if done:
                break
    except LifterError:
        x = start.copy()
    found = _polish(x, setup, keep)
    if found is not None:
        return found
    c1 = setup.c1
    x = start.copy()
    zero = replace(setup, c1=c1.without_feedback())
    for _ in range(30):
        x = bounce_map(x, zero)
    x[4:] = 0.0
    for sc in np.linspace(0.05, 1.0, 20):
        sub = replace(setup, c1=replace(c1, Kp=sc * c1.Kp, Ki=sc * c1.Ki, Kpy=sc * c1.Kpy, Kiy=sc * c1.Kiy))
        x = _polish(x, sub, keep)
        if x is None:
            raise LifterError("bounce map: no fixed point found (continuation in the gains failed)")
    return x


def analyse_loop(setup: LoopSetup) -> LoopAnalysis:
    """Fixed point of :func:`bounce_map` (Eqs. 10-21; iterate from the drag-free orbit at Hr, then
    Newton-polish) and its eigenvalues (the Jacobian by central differences, relative step 1e-6).

    Unstable loops are reached by continuation from the loop with its feedback scaled down.

    Parameters
    ----------
    setup : LoopSetup
        Hr, the real e and Controller 1's parameters.

    Returns
    -------
    LoopAnalysis

    Examples
    --------
    >>> a = analyse_loop(LoopSetup(Hr=0.25))
    >>> round(a.apex, 6), round(a.spectral_radius, 2)
    (0.25, 0.98)
    """
    require(isinstance(setup, LoopSetup), f"setup must be a LoopSetup, got {type(setup).__name__}")
    keep = _reduced(setup)
    x = _fixed_point(setup, orbit_guess(setup), keep)
    z = x[keep]
    J = np.empty((len(keep), len(keep)))
    for j in range(len(keep)):
        step = 1e-6 * max(1.0, abs(z[j]))
        xp, xm = x.copy(), x.copy()
        xp[keep[j]] += step
        xm[keep[j]] -= step
        J[:, j] = (bounce_map(xp, setup)[keep] - bounce_map(xm, setup)[keep]) / (2 * step)
    require(bool(np.all(np.isfinite(J))), "bounce map: the Jacobian is not finite at the fixed point")
    lk = setup.c1.linkage
    Y = float(lk.displacement(x[0]))
    vba = impact(float(lk.dheight(x[0])) * x[1], x[2], setup.e_real)
    return LoopAnalysis(x[keep], J, _by_magnitude(np.linalg.eigvals(J)), tuple(STATE_NAMES[i] for i in keep), float(Ball(g=setup.c1.g).apex(Y, vba)), Y)


# ----- the decoupled approximation ---------------------------------------------------------------
@dataclass(frozen=True)
class LoopGains:
    """Per-bounce gains of the time and height loops (decoupled approximation of Eqs. 20-21).

    Attributes
    ----------
    time, height : float
        The gains of the time loop (Eq. 20) and of the height loop (Eq. 21).
    """

    time: float
    height: float


def loop_gains(setup: LoopSetup) -> LoopGains:
    """The per-bounce gains of the time and height loops at the steady bounce (decoupled, Eqs. 20-21).

    Parameters
    ----------
    setup : LoopSetup
        Hr, the real e and Controller 1's parameters.

    Returns
    -------
    LoopGains

    Examples
    --------
    >>> round(30 * loop_gains(LoopSetup()).time, 2)
    0.27
    """
    p = setup.c1
    lk = p.linkage
    g = p.g
    th = float(lk.theta_from_displacement(p.Ypref))
    dY = float(lk.dheight(th))
    v = launch_speed(setup.Hr, p.Ypref, g)
    s = dY if p.gain_units == "crank" else 1.0
    return LoopGains(2.0 * (1.0 + setup.e_real) / g * s, s * v / (v + _period1_plate_speed(setup.e_real, v)))


def loop_polynomials(setup: LoopSetup) -> tuple[np.ndarray, np.ndarray]:
    """Characteristic polynomials (highest power first) of the decoupled loops (Eqs. 20-21).

    Parameters
    ----------
    setup : LoopSetup
        Hr, the real e and Controller 1's parameters.

    Returns
    -------
    time, height : ndarray
        The two polynomials' coefficients.
    """
    p = setup.c1
    lg = loop_gains(setup)
    gT, gy = lg.time, lg.height
    time = np.array([1.0, -1.0, gT * (p.Kp + p.Ki), -gT * p.Kp])
    height = np.array([1.0, -(1.0 - gy * (p.Kpy + p.Kiy)), -gy * p.Kpy])
    return time, height


def _by_magnitude(lam):
    """The eigenvalues ``lam`` sorted by decreasing magnitude (ties keep their order)."""
    return lam[np.argsort(-np.abs(lam), kind="stable")]

