"""Exercise checks of Chapter 7 (beyond the paper): stability of open control and of Controller 1."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from ...control.controller1 import Controller1Params
from ...machine.linkage import Linkage
from ...stability.bounce_map import LoopSetup, analyse_loop, bounce_map, orbit_guess
from ...stability.open_loop import crank_period1, crank_window
from . import _student
from ._base import CheckResult, compared, exercise, number, verdict

# Cases the chapter never uses: (crank speed [rad/s], restitution, linkage). They include a speed
# with no orbit (below the window), orbits on other linkages and restitutions, two orbits close
# to each other just above the window's lower end, and fast cranks, at which each slip below
# still finds (wrong) orbits, so that the check can name it: they come first, as the check stops at the first
# case that fails.
_UNSEEN_ORBITS = (
    (70.0, 0.60, Linkage()),
    (40.0, 0.50, Linkage()),
    (17.3, 0.60, Linkage()),
    (15.0, 0.63, Linkage()),
    (24.0, 0.70, Linkage(L2=0.25)),
    (20.5, 0.55, Linkage(L1=0.03, L2=0.22)),
    (16.2, 0.63, Linkage()),
    (30.0, 0.80, Linkage(L=0.08, L1=0.02, L2=0.15)),
)


def _hits(omega, e, lk, K_factor=1.0):
    """The library's period-1 hit angles (Y'(theta) omega^2 = K), with K scaled by ``K_factor``."""
    return np.array([o.theta for o in crank_period1(omega / math.sqrt(K_factor), e, lk)])


# the slips, each as the hit angles it would produce: (function of (omega, e, linkage), hint)
_SLIPS = (
    (lambda w, e, lk: _hits(w, e, lk, ((1 + e) / (1 - e)) / ((1 - e) / (1 + e))),
     "the restitution ratio is upside down: the period-1 condition has (1 - e)/(1 + e), not (1 + e)/(1 - e)"),
    (lambda w, e, lk: _hits(w, e, lk, 2.0),
     "a factor 2 in the period: one revolution lasts T = 2 pi / omega and the ball leaves at g T / 2, "
     "so Y'(theta) omega^2 = (1-e)/(1+e) g pi"),
    (lambda w, e, lk: _hits(w, e, lk, 0.5), "a factor 1/2 in the period: one revolution lasts T = 2 pi / omega, not pi / omega"),
    (lambda w, e, lk: _hits(w, e, lk, e / ((1 - e) / (1 + e))),
     "e where (1 - e)/(1 + e) belongs: the ball must leave as fast as it arrived, v = (1 + e) V_L - e (-v)"),
    (lambda w, e, lk: np.degrees(_hits(w, e, lk)), "the angles are in degrees; return radians"),
)


def _sorted_angles(out):
    return np.sort(np.atleast_1d(np.asarray(out, dtype=float)).ravel())


# Exercise 7.1: fn(omega, e, linkage) -> the crank angles [rad] of the period-1 hits, in any order
ex7_period1_hits = compared(
    "7.1", "period1_hits", [{"omega": w, "e": e, "lk": lk} for w, e, lk in _UNSEEN_ORBITS], _hits, slips=_SLIPS,
    rel=0.0, abs_=1e-6, what="the hit angles [rad] (one per period-1 hit, on the rising branch)", convert=_sorted_angles,
    right="the period-1 hits match the library in {n} cases you had not seen (other speeds, restitutions and "
          "linkages, one with no orbit).")


@exercise("7.2", "w_lowest")
def ex7_lowest_crank_speed(answer_rad_s) -> CheckResult:
    """Exercise 7.2: the lowest constant crank speed with a period-1 orbit (one hit per revolution, e = 0.63)."""
    want = crank_window(0.63)[0]
    return number("w_lowest", answer_rad_s, want, rel=2e-3, what="the lowest crank speed [rad/s]",
                  hint="Period 1 needs Y'(θ) ω² = (1-e)/(1+e) g π somewhere on the rising branch; "
                       "Y' is largest at Linkage().theta_fastest.",
                  slips=[(want * math.sqrt(2.0), "a factor 2 in the period (T = 2π/ω, the ball leaves at gT/2)"),
                         (want**2, "ω² where ω belongs (take the square root)")])


@exercise("7.7", "window_long")
def ex7_crank_window(L2, window) -> CheckResult:
    """Exercise 7.7: the stable open-loop window (lowest, highest crank speed [rad/s]) for a rod
    of length ``L2`` [m] (real e = 0.63, one hit per revolution)."""
    try:
        lo, hi = (float(x) for x in window)
    except (TypeError, ValueError):
        return verdict("give the window as two numbers (lowest, highest) in rad/s.", "")
    want = crank_window(0.63, linkage=Linkage(L2=L2))
    if lo > hi:
        return verdict("give the lowest speed first, then the highest.", "")
    return number("window_long", [lo, hi], list(want), rel=1e-3, what=f"the window for L2 = {L2:g} m [rad/s]",
                  hint="st.crank_window(0.63, linkage=Linkage(L2=...)) gives both ends.",
                  slips=[(list(crank_window(0.63)), "that is the window of the default rod (L2 = 0.2 m); pass "
                                                    "linkage=Linkage(L2=0.3)")])


def _spectral_radius(scale: float) -> float:
    p = Controller1Params()
    c1 = replace(p, Kp=p.Kp * scale, Ki=p.Ki * scale, Kpy=p.Kpy * scale, Kiy=p.Kiy * scale)
    return analyse_loop(LoopSetup(Hr=0.25, c1=c1)).spectral_radius


@cache
def _unstable_scale() -> float:
    """The common factor on Section 5's gains (crank units, Hr = 0.25 m) where the bounce map's
    spectral radius crosses 1, from a coarse scan and a root search (to 1e-3)."""
    scales = np.geomspace(1.0, 8.0, 6)
    radii = [_spectral_radius(s) for s in scales]
    j = next(i for i, r in enumerate(radii) if r > 1.0)
    from scipy.optimize import brentq  # not at the top: it takes 0.45 s to import

    return brentq(lambda s: _spectral_radius(s) - 1.0, scales[j - 1], scales[j], xtol=1e-3)


@exercise("7.8", "scale_limit")
def ex7_unstable_gain_scale(answer) -> CheckResult:
    """Exercise 7.8: the common factor on all four of Section 5's gains (crank units) at which the
    bounce map (ideal Controller 2, Hr = 0.25 m) stops being stable (spectral radius 1)."""
    return number("scale_limit", answer, _unstable_scale(), rel=0.0, abs_=0.02,
                  what="the gain scale at the stability limit",
                  hint="Scale Kp, Ki, Kpy, Kiy together (Hr = 0.25 m, crank units), compute "
                       "st.analyse_loop(...).spectral_radius and find where it crosses 1 (scipy.optimize.brentq, "
                       "or bisection); a scale where it is still below 1, or one from the plate units, is off.")


# ----- Exercise 7.3: the student's bounce map ------------------------------------------------------
def _map_cases():
    """States of the map the chapter never uses: each unseen setup's drag-free orbit, perturbed, with
    sums that are not zero."""
    dx = (np.array([0.004, 0.3, 0.02, -0.004, 0.01, -0.002]), np.array([-0.003, -0.4, -0.03, 0.006, -0.02, 0.003]))
    return [{"x": orbit_guess(s) + d, "setup": s} for s in _UNSEEN_LOOPS for d in dx]


_MAP_SLIPS = (
    (lambda x, s: bounce_map(x, replace(s, e_real=s.c1.e)),
     "the impact uses Controller 1's nominal e (setup.c1.e); the real ball bounces with setup.e_real"),
    (lambda x, s: np.r_[bounce_map(x, s)[:4], np.asarray(x, dtype=float)[4:]],
     "the sums are not updated: return Controller 1's new sum_eT and sum_ey (the state it returns), not the old ones"),
    (lambda x, s: bounce_map(x, s)[[0, 1, 3, 2, 4, 5]],
     "V_bf and T are swapped: the state is (theta, omega, V_bf, T, sum_eT, sum_ey)"),
    (lambda x, s: bounce_map(x, s)[[1, 0, 2, 3, 4, 5]],
     "theta and omega are swapped: the state is (theta, omega, V_bf, T, sum_eT, sum_ey)"),
    (lambda x, s: np.r_[bounce_map(x, s)[:2], bounce_map(x, s)[2] + s.c1.g * bounce_map(x, s)[3], bounce_map(x, s)[3:]],
     "V_bf is the ball's speed just before the next hit, v+ - g tau, not the speed it left with"),
)


_TURN_SLIPS = tuple((lambda x, s, k=k: bounce_map(x, s) + np.r_[2 * math.pi * k, np.zeros(5)],
                     f"the angle is {k:d} whole turns off: re-express it on the rising branch "
                     "(lk.theta_from_displacement(lk.displacement(theta))), so that the state can repeat")
                    for k in (-4, -3, -2, -1, 1, 2, 3, 4))

# Exercise 7.3: fn(x, setup) -> the state at the next hit (the bounce map with an ideal Controller 2)
ex7_bounce_map = compared(
    "7.3", "my_bounce_map", _map_cases, bounce_map, slips=_MAP_SLIPS + _TURN_SLIPS,
    rel=1e-7, abs_=1e-8, what="the state at the next hit",
    right="your map gives the library's next state on {n} states and setups you had not seen (other Hr, real e "
          "and gains, sums that are not zero).")


# ----- Exercises 7.3-7.6: the bounce map, its Jacobian, its eigenvalues, the time loop's root locus ----
_A_LIN = np.array([[0.9, -0.4, 0.1], [0.25, 0.3, -1.2], [0.05, 0.7, 0.6]])


def linear_map(x):
    """A linear map that is not symmetric (its transpose is another map)."""
    return _A_LIN @ np.asarray(x, dtype=float) + np.array([0.1, -0.2, 0.3])


def curved_map(x):
    """A nonlinear map of two variables to three."""
    x0, x1 = np.asarray(x, dtype=float)
    return np.array([x0**2 * np.sin(x1), np.exp(0.3 * x0) + x1**3, x0 * x1])


def _curved_jacobian(x):
    x0, x1 = x
    return np.array([[2 * x0 * np.sin(x1), x0**2 * np.cos(x1)],
                     [0.3 * np.exp(0.3 * x0), 3 * x1**2],
                     [x1, x0]])


@dataclass(frozen=True, repr=False)
class _Setup(LoopSetup):
    """A LoopSetup that shows itself in one short line in a check's message."""

    def __repr__(self):
        p = self.c1
        return (f"LoopSetup(Hr={self.Hr:g}, e_real={self.e_real:g}, "
                f"c1 with Kp, Ki, Kpy, Kiy = {p.Kp:g}, {p.Ki:g}, {p.Kpy:g}, {p.Kiy:g})")


#: Setups of the bounce map the chapter never uses (all four gains and both integrators on).
_UNSEEN_LOOPS = (
    _Setup(Hr=0.32, e_real=0.61, c1=Controller1Params(Kp=20.0, Ki=5.0, Kpy=8.0, Kiy=6.0)),
    _Setup(Hr=0.38, e_real=0.66, c1=Controller1Params(Kp=12.0, Ki=25.0, Kpy=2.0, Kiy=20.0)),
    _Setup(Hr=0.22, e_real=0.60),
)


@cache
def _loop(i: int):
    return analyse_loop(_UNSEEN_LOOPS[i])


def _bounce_map_case(i: int):
    """The case for :func:`ex7_jacobian`: the library's bounce map of an unseen setup, at its fixed point."""
    setup = _UNSEEN_LOOPS[i]

    def bounce_map_of_an_unseen_setup(x):
        return bounce_map(x, setup)
    return bounce_map_of_an_unseen_setup


def _jacobian_cases():
    return [{"f": linear_map, "x": np.array([0.3, -1.2, 2.0])},
            {"f": curved_map, "x": np.array([1.3, 0.4])},
            {"f": _bounce_map_case(0), "x": _loop(0).fixed_point}]


def _jacobian_reference(f, x):
    if f is linear_map:
        return _A_LIN
    if f is curved_map:
        return _curved_jacobian(x)
    return _loop(0).jacobian


def _jacobian_right(f, x, h=1e-6):
    """Central differences with a relative step (what the exercise asks for)."""
    x = np.asarray(x, dtype=float)
    cols = []
    for j in range(x.size):
        s = h * max(1.0, abs(x[j]))
        d = np.zeros_like(x)
        d[j] = s
        cols.append((np.asarray(f(x + d)) - np.asarray(f(x - d))) / (2 * s))
    return np.column_stack(cols)


_JACOBIAN_SLIPS = (
    (lambda f, x, h=1e-6: _jacobian_right(f, x).T,
     "rows and columns are swapped: row i holds the derivatives of output i, column j those with respect to x[j] "
     "(np.column_stack of the difference columns, or J[:, j] = ...)"),
    (lambda f, x, h=1e-6: 2 * _jacobian_right(f, x),
     "central differences divide by 2 h (x + h and x - h are 2 h apart)"),
    (lambda f, x, h=1e-6: 0.5 * _jacobian_right(f, x),
     "a one-sided difference (f(x + h) - f(x)) is divided by h, a central one by 2 h"),
)


# Exercise 7.4: fn(f, x, h=1e-6) -> the Jacobian J[i, j] = d f_i / d x_j by finite differences
ex7_jacobian = compared(
    "7.4", "jacobian", _jacobian_cases, _jacobian_reference, slips=_JACOBIAN_SLIPS, rel=1e-4, abs_=1e-6,
    what="the Jacobian",
    right="your Jacobian matches on a linear map, a nonlinear one and the bounce map of a setup you had not seen "
          "(against the library's analysis of it).")


def _as_pairs(lam):
    """Eigenvalues as rows (real, imag), sorted by decreasing magnitude, then by imaginary part."""
    lam = np.asarray(lam, dtype=complex).ravel()
    order = np.lexsort((lam.imag, -np.round(np.abs(lam), 8)))
    return np.column_stack([lam.real[order], lam.imag[order]])


_EIG_SLIPS = (
    (lambda s: np.linalg.eigvals(_jacobian_right(lambda x: bounce_map(x, s), orbit_guess(s))),
     "that is the Jacobian at the starting guess: differentiate at the fixed point (after fsolve)"),
    (lambda s: _loop(_UNSEEN_LOOPS.index(s)).eigenvalues - 1.0,
     "those are the eigenvalues of bounce_map(x) - x (the function given to fsolve), each 1 too small: "
     "differentiate the map itself"),
)


# Exercise 7.5: fn(setup) -> the eigenvalues of the bounce map (ideal Controller 2) at its fixed point
ex7_loop_eigenvalues = compared(
    "7.5", "loop_eigenvalues", [{"setup": s} for s in _UNSEEN_LOOPS], lambda s: _loop(_UNSEEN_LOOPS.index(s)).eigenvalues,
    slips=_EIG_SLIPS, rel=0.0, abs_=1e-4, what="the eigenvalues (rows: real, imaginary part)", convert=_as_pairs,
    right="your eigenvalues match the library's analysis of the bounce map on {n} setups you had not seen (other "
          "Hr, real e and gains).")


def _time_poly(gT, Kp, Ki):
    return np.array([1.0, -1.0, gT * (Kp + Ki), -gT * Kp])


_TIME_SLIPS = (
    (lambda gT, Kp, Ki: np.array([1.0, -1.0, gT * (Kp + Ki), gT * Kp]),
     "the sign of Kp: the closed loop is z^3 - z^2 + g_T (Kp + Ki) z - g_T Kp, so the numerator is "
     "g_T ((Kp + Ki) z - Kp)"),
    (lambda gT, Kp, Ki: np.array([1.0, -1.0, gT * (Kp + Ki), -gT * Ki]),
     "Kp and Ki are swapped in the constant term: it is -g_T Kp"),
    (lambda gT, Kp, Ki: np.array([1.0, -1.0 + gT * (Kp + Ki), -gT * Kp]),
     "the two-bounce delay is missing: a correction at hit k shows in T(k+2), so the denominator is "
     "z^2 (z - 1)"),
)

#: (g_T, Kp, Ki, dt) the chapter never uses
_UNSEEN_TIME_LOOPS = ((0.012, 25.0, 4.0, 0.45), (0.02, 8.0, 40.0, 0.6), (0.005, 60.0, 1.0, 0.3))


def _closed_loop(tf):
    """Coefficients of 1 + L(z) = 0 (den + num, highest power first), normalised."""
    num = np.atleast_1d(np.squeeze(np.asarray(tf.num[0][0], dtype=float)))
    den = np.atleast_1d(np.squeeze(np.asarray(tf.den[0][0], dtype=float)))
    n = max(num.size, den.size)
    p = np.pad(den, (n - den.size, 0)) + np.pad(num, (n - num.size, 0))
    p = np.trim_zeros(p, "f")
    return p / p[0]


@exercise("7.6", "time_loop")
def ex7_time_loop(fn) -> CheckResult:
    """Exercise 7.6: the student's ``fn(gT, Kp, Ki, dt)`` -> the time loop's open-loop transfer
    function ``L(z)`` (python-control, discrete with sample time ``dt``) whose closed loop
    ``1 + L(z) = 0`` is ``z^3 - z^2 + g_T (Kp + Ki) z - g_T Kp``."""
    import control

    def problem(L, gT, Kp, Ki, dt):
        if not isinstance(L, control.TransferFunction):
            return (f"time_loop returned {_student.describe(L)}; it should return a transfer function, "
                    "control.tf(num, den, dt)" + (" (is a `return` missing?)" if L is None else ""))
        if not control.isdtime(L, strict=True) or not math.isclose(float(L.dt), dt):
            return (f"the transfer function has dt = {L.dt!r}; the loop runs bounce by bounce, so make it "
                    f"discrete with the sample time given, control.tf(num, den, dt) with dt = {dt:g}")
        if L.ninputs != 1 or L.noutputs != 1:
            return "make one transfer function with one input and one output"
        got, want = _closed_loop(L), _time_poly(gT, Kp, Ki)
        if got.shape == want.shape and np.allclose(got, want, rtol=1e-9, atol=1e-12):
            return None
        hint = next((h for slip, h in _TIME_SLIPS
                     if slip(gT, Kp, Ki).shape == got.shape and np.allclose(got, slip(gT, Kp, Ki), rtol=1e-9, atol=1e-12)),
                    "")
        return (f"1 + L(z) = 0 should be z^3 - z^2 + g_T (Kp + Ki) z - g_T Kp, coefficients "
                f"{np.round(want, 6).tolist()}; yours gives {np.round(got, 6).tolist()} (tolerance rel 1e-9)"
                + (f". Likely: {hint}" if hint else ""))

    failure = None
    for i, (gT, Kp, Ki, dt) in enumerate(_UNSEEN_TIME_LOOPS, 1):
        where = f"on case {i} of {len(_UNSEEN_TIME_LOOPS)} ({_student.show_case({'gT': gT, 'Kp': Kp, 'Ki': Ki, 'dt': dt})})"
        try:
            said = problem(_student.call(fn, gT, Kp, Ki, dt, name="time_loop"), gT, Kp, Ki, dt)
        except _student.StudentFailure as exc:
            said = str(exc)
        if said:
            failure = f"{where}: {said}."
            break
    return verdict(failure, f"your loop's closed-loop polynomial is the time loop's on {len(_UNSEEN_TIME_LOOPS)} "
                   "cases you had not seen.")
