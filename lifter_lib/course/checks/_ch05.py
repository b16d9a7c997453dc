"""Exercise checks of Chapter 5 (Sections 2.2 and 4, Eqs. 11-16): ball and plate.

The function checks name the usual slip that matches (each slip a small function built from the
library, next to its hint; the slips are also the checks' wrong answers)."""

from __future__ import annotations

import math

import numpy as np

from ...ball import G, flight
from ...ball.hits import next_hit
from ...ball.impact import impact
from ...errors import require, require_finite, require_positive
from ...machine.linkage import Linkage
from ...sim.stages import plate_at
from . import _student
from ._base import CheckResult, close_to, compared, exercise, verdict


def _walk(fn, cases, reference, same, *, name, show, slips=(), exercise_hint="", probe=None):
    """The message for the first case on which ``fn`` fails, or None: ``fn`` is called once per case
    (through :func:`_student.call`), in order, and the walk stops at the first failure. For outputs that
    :func:`_student.first_failure` cannot compare (``None`` as an answer, a pair of records)."""
    for i, case in enumerate(cases, 1):
        want = reference(*case)
        where = f"case {i} of {len(cases)} ({show(case)})"
        try:
            got = _student.call(fn, *case, name=name)
        except _student.StudentFailure as exc:
            return f"on {where}: {exc}."
        if same(got, want):
            continue
        hint = _slip_of(got, case, slips, same)
        if hint is None and probe is not None and got is not None:
            try:
                hint = _slip_of(_student.call(fn, *probe, name=name), probe, slips, same)
            except _student.StudentFailure:
                hint = None
        if hint is not None:
            return f"on {where}: {name} returned {_student.describe(got)}. Likely: {hint}."
        detail = exercise_hint(got, want) if exercise_hint else f"expected {_student.describe(want)}"
        return f"on {where}: {name} returned {_student.describe(got)}; {detail}."
    return None


def _slip_of(got, case, slips, same):
    """The hint of the first slip that gives ``got`` on ``case``, or None."""
    for slip, hint in slips:
        try:
            alt = slip(*case)
        except Exception:  # noqa: BLE001 - a slip may not be defined on every case
            continue
        if same(got, alt):
            return hint
    return None


# ----- the flight ---------------------------------------------------------------------------------
_FLIGHT_SLIPS = (
    (lambda h0, v0, t: flight(h0, v0, t, -G), "gravity points the wrong way: it pulls the ball down, "
                                              "h = h0 + v0 t - g t²/2 and v = v0 - g t"),
    (lambda h0, v0, t: (flight(h0, v0, t, 2 * G)[0], flight(h0, v0, t)[1]),
     "the height needs the factor 1/2: h = h0 + v0 t - g t²/2"),
    (lambda h0, v0, t: (flight(h0, v0, t)[0], flight(h0, v0, t, -G)[1]),
     "the height is right but the speed grows: v = v0 - g t (upward positive)"),
    (lambda h0, v0, t: flight(h0, v0, t)[0], "return both the height and the speed, as a pair (h, v)"),
)
# the cases: floats, then arrays (a falling launch, a launch from the top of the stroke, ...)
_FLIGHT_CASES = ((0.0213, 1.874, 0.1937), (0.6, 0.0, 0.3641), (0.047, -0.83, 0.0123), (0.019, 3.21, 0.6502),
                 (np.array([0.0, 0.031, 0.055]), np.array([2.4, -1.2, 0.7]), np.array([0.05, 0.21, 0.47])),
                 (0.029, 2.05, np.linspace(0.0, 0.42, 8)))


# Section 5.2: the drag-free flight fn(h0, v0, t) -> (h, v), floats and arrays
ex5_flight = compared("5.1", "my_flight", [dict(zip(("h0", "v0", "t"), c, strict=True)) for c in _FLIGHT_CASES],
                      lambda h0, v0, t: np.asarray(flight(h0, v0, t)), slips=_FLIGHT_SLIPS, what="(h, v)",
                      right="your flight matches the drag-free flight on {n} cases you had not seen, floats and arrays.")


# ----- the impact (Eqs. 12-13) ----------------------------------------------------------------------
def _swapped_masses(v_plate, v_ball, e, mass_ratio=0.0):
    """Eq. 12 with m and M exchanged: Eq. 12 with the ratio M/m; for m/M -> 0 the ball keeps its speed."""
    return impact(v_plate, v_ball, e, 1.0 / mass_ratio) if mass_ratio > 0 else float(v_ball)


_IMPACT_SLIPS = (
    (_swapped_masses, "this is Eq. 12 with the masses m and M exchanged (the paper's \"M << m\" read literally): "
                      "a plate far lighter than the ball cannot stop it. Eq. 13 is the limit m/M -> 0"),
    (lambda vp, vb, e, r=0.0: impact(vp, -vb, e, r), "the sign of the ball's term: V_bf is negative (falling), and "
                                                     "Eq. 13 subtracts e V_bf, which adds e |V_bf|"),
    (lambda vp, vb, e, r=0.0: impact(vp, vb, e, r) - e * vp / (1.0 + r),
     "the plate's term needs the factor (1 + e): V_ba = (1 + e) V_Lf - e V_bf for a heavy plate"),
    (lambda vp, vb, e, r=0.0: impact(vp, vb, e), "use the mass ratio: Eq. 12 with m/M > 0, Eq. 13 only for m/M = 0"),
)
_IMPACT_CASES = ((0.412, -2.27, 0.63, 0.0), (0.09, -0.51, 0.8, 0.0), (0.37, -1.93, 0.65, 0.027),
                 (0.28, -2.6, 0.5, 0.3), (-0.12, -1.1, 0.65, 1.0), (0.52, -3.1, 0.9, 0.0045))


# Section 5.3: the impact law fn(v_plate, v_ball, e, mass_ratio) -> V_ba (Eq. 12; Eq. 13 for mass_ratio = 0)
ex5_impact = compared("5.2", "my_impact", [dict(zip(("V_Lf", "V_bf", "e", "m/M"), c, strict=True)) for c in _IMPACT_CASES],
                      impact, slips=_IMPACT_SLIPS, what="V_ba [m/s]",
                      right="your impact law matches Eqs. 12-13 on {n} cases you had not seen, heavy and light plates.")


# ----- the hit finder -----------------------------------------------------------------------------
_LK = Linkage()


def _gap(h0, v0, tb, th0, om0, u, t0):
    """The gap ball - plate: a ball launched at ``tb`` from ``(h0, v0)``, a crank at ``(th0, om0)``
    at ``t0`` under the held input ``u`` (the plant a/(s(s+0.3)), a = 1)."""

    def gap(t):
        hb, vb = flight(h0, v0, t - tb)
        yp, vp = plate_at(th0, om0, u, t - t0, 1.0, 0.3, _LK.dims, _LK.y_min)
        return hb - yp, vb - vp

    return gap


def _gap_from(dh, vb, age, th0, om0, u, t0):
    """:func:`_gap` for a ball ``dh`` above the plate at ``t0``, falling at ``vb``, launched ``age`` before."""
    yp = plate_at(th0, om0, u, 0.0, 1.0, 0.3, _LK.dims, _LK.y_min)[0]
    v0 = vb + G * age
    return _gap(yp + dh - v0 * age + 0.5 * G * age * age, v0, t0 - age, th0, om0, u, t0)


def _grazing(th0, om0, tm, dh, t0):
    """A ball that moves with a plate decelerating faster than g and is ``dh`` above it at ``t0 + tm``
    (dh < 0: the gap dips below zero inside the sample although it is positive at both ends)."""
    yp, vp = plate_at(th0, om0, 0.0, tm, 1.0, 0.3, _LK.dims, _LK.y_min)
    vb0 = vp + G * tm
    return _gap(yp + dh - vb0 * tm + 0.5 * G * tm * tm, vb0, t0, th0, om0, 0.0, t0)


def _hit_cases():
    """(description, gap, t0, t1): every kind of sample, with the plate moving under a held input."""
    ts = 0.005
    return (
        ("a falling ball meets the rising plate", _gap(0.0322, -2.31, 0.0, -0.42, 17.3, 4.0, 0.0), 0.0, ts),
        ("the same kind of hit in a sample that starts at 0.7315 s",
         _gap_from(0.0061, -2.05, 0.21, 0.1, 18.2, -3.0, 0.7315), 0.7315, 0.7315 + ts),
        ("the ball closes in but is still above the plate at the end", _gap(0.061, -1.9, 0.0, -0.8, 15.0, 0.0, 0.0),
         0.0, ts),
        ("just after a hit: the ball rises faster than the plate", _gap(0.0309, 1.7, 0.2, -0.5, 16.0, 2.0, 0.2),
         0.2 + 1e-9, 0.2 + ts),
        ("a grazing approach: above the plate at both ends, below it in between", _grazing(0.55, 28.0, 0.0021, -2e-7, 0.0),
         0.0, ts),
        ("a near miss: above the plate at both ends and 0.2 um above it in between",
         _grazing(0.3, 32.0, 0.003, 2e-7, 1.1), 1.1, 1.1 + ts),
        ("the ball is below the plate where the search starts", _gap(0.0101, -2.2, 0.0, -0.2, 16.5, 0.0, 0.0), 0.0, ts),
        ("a grazing approach late in a sample", _grazing(0.3, 32.0, 0.003, -2e-7, 2.35), 2.35, 2.35 + ts),
    )


def _slope_zero(gap, t0, t1):
    """Where the gap's slope changes sign in [t0, t1] (the grazing minimum), or None."""
    from scipy.optimize import brentq  # not at the top: it takes 0.45 s to import

    d0, d1 = gap(t0)[1], gap(t1)[1]
    return brentq(lambda t: gap(t)[1], t0, t1, xtol=1e-15) if d0 < 0 < d1 else None


def _at_minimum(gap, t0, t1):
    """Slip: for a grazing approach, the time of the minimum rather than the first contact."""
    t = next_hit(gap, t0, t1)
    if t is None or gap(t1)[0] <= 0:
        return t
    return _slope_zero(gap, t0, t1)


def _second_zero(gap, t0, t1):
    """Slip: for a grazing approach, the zero after the minimum (the ball would already be inside)."""
    from scipy.optimize import brentq  # not at the top: it takes 0.45 s to import

    t = next_hit(gap, t0, t1)
    tm = _slope_zero(gap, t0, t1) if t is not None and gap(t1)[0] > 0 else None
    return t if tm is None else brentq(lambda s: gap(s)[0], tm, t1, xtol=1e-15)


def _minimum_is_a_hit(gap, t0, t1):
    """Slip: every interior minimum counts as a hit, even one above the plate."""
    t = next_hit(gap, t0, t1)
    if t is not None or gap(t0)[0] <= 0:
        return t
    return _slope_zero(gap, t0, t1)


_HIT_SLIPS = (
    (lambda gap, t0, t1: None if gap(t1)[0] > 0 else next_hit(gap, t0, t1),
     "you miss the grazing hit. When the gap is positive at both ends, look at its slope: if it goes from "
     "negative to positive, find the minimum, and if the gap there is <= 0 the hit is the zero before it"),
    (_at_minimum, "for a grazing approach you return the time of the minimum gap; the hit is the first zero, "
                  "before the minimum (find it between t0 and the minimum)"),
    (_second_zero, "for a grazing approach you return the zero after the minimum; the ball meets the plate at "
                   "the first zero, before the minimum"),
    (_minimum_is_a_hit, "you report a hit for a near miss: a minimum of the gap counts only if the gap there "
                        "is <= 0"),
    (lambda gap, t0, t1: None if gap(t0)[0] <= 0 else next_hit(gap, t0, t1),
     "when the ball is not above the plate at t0, return t0 itself (the caller decides what it means)"),
    (lambda gap, t0, t1: None if next_hit(gap, t0, t1) is None else t1,
     "a hit is found, but you return the end of the interval: refine it to the zero of the gap"),
)


def _same_hit(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    try:
        return abs(float(a) - float(b)) <= 1e-9
    except (TypeError, ValueError, OverflowError):
        return False


@exercise("5.3", "my_next_hit", slips=_HIT_SLIPS)
def ex5_next_hit(fn) -> CheckResult:
    """Section 5.5: the student's ``fn(gap, t0, t1) -> t or None`` against
    :func:`lifter_lib.ball.hits.next_hit` on eight samples the chapter never used (a plate under a
    held input, grazing approaches and a near miss among them), to 1e-9 s."""
    cases = _hit_cases()
    kinds = {id(c[1]): c[0] for c in cases}

    def show(case):
        gap, t0, t1 = case
        return f"{kinds[id(gap)]}, t0 = {t0} s, t1 = {t1:.4f} s"

    def differs(got, want):
        if want is None:
            return "there is no hit in this sample, so return None"
        return f"the hit is at t = {want:.12f} s (return the first zero of the gap, to 1e-9 s)"

    failure = _walk(fn, [c[1:] for c in cases], next_hit, _same_hit, name="my_next_hit", show=show,
                    slips=_HIT_SLIPS, exercise_hint=differs)
    return verdict(failure, f"your hit finder agrees with the course's on {len(cases)} samples you had not seen, a "
                   "grazing approach and a near miss among them.")


# ----- end-of-chapter exercises -----------------------------------------------------------------------
@exercise("5.4", "the plate speed")
def ex5_steady_plate_speed(omega, e, answer_m_s) -> CheckResult:
    """Exercise 5.4: plate speed at impact for steady bouncing with one crank revolution per bounce."""
    omega, e = require_positive("omega", omega), require_finite("e", e)
    require(0 < e <= 1, f"the restitution e must be in (0, 1], got {e:g}")
    T = 2 * math.pi / omega
    expected = (G * T / 2) * (1 - e) / (1 + e)
    return close_to(answer_m_s, expected, rel=1e-4, what="the plate speed at impact [m/s]",
                    hint="(tolerance rel 1e-4) Write Eq. 13 with V_ba = gT/2 and V_bf = -gT/2 (T = 2 pi/omega) and "
                         "solve for V_Lf; a value near gT/2 forgets the ball's own term e V_bf.")


@exercise("5.5", "the relative error")
def ex5_heavy_plate_error(mass_ratio, answer) -> CheckResult:
    """Exercise 5.5: relative error of Eq. 13 against Eq. 12 for a 2.1 m/s ball hit by a 0.45 m/s plate."""
    mass_ratio = require_finite("mass_ratio", mass_ratio)
    require(mass_ratio >= 0, f"mass_ratio must be >= 0 (a plate mass), got {mass_ratio:g}")
    e, vl, vb = 0.65, 0.45, -2.1
    expected = (impact(vl, vb, e, 0.0) - impact(vl, vb, e, mass_ratio)) / impact(vl, vb, e, mass_ratio)
    return close_to(answer, expected, rel=1e-3, what=f"the relative error at m/M = {mass_ratio:g}",
                    hint="(tolerance rel 1e-3) (Eq. 13 - Eq. 12) / Eq. 12, with V_Lf = 0.45 m/s, V_bf = -2.1 m/s, "
                         "e = 0.65; a negative value divides the other way round.")
