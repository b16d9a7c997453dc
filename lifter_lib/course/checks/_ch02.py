"""Exercise checks of Chapter 2 (Section 3.1, Eqs. 2-8): the minimum-energy plan.

Exercise 2.0's ``plan(x0, xf, T, a=1.0)`` (Eqs. 6-8, model ``a / s^2``) returns ``at(t) -> (u, y, v)``,
the input, angle and speed at the time since the plan's start (a float or an array of times).
"""

from __future__ import annotations

import numpy as np

from ...control.min_energy import MinEnergyPlan, coefficients, plan_state
from ...control.rhc import FIG7, open_loop
from ...machine.motor import Motor
from . import _student
from ._base import CheckResult, exercise, number, verdict
from ._student import StudentFailure

#: Relative tolerance of :func:`ex2_plan` (on each of u, y, v, relative to its largest value on the
#: times tried; the library and a correct transcription of Eqs. 6-8 agree to about 1e-13).
PLAN_RTOL = 1e-6
#: Relative tolerance on the terminal state reached by the student's input on the alpha = 0 plant
#: (held at mid-sample over 2000 samples; the hold itself leaves about (ts/T)^2 = 2.5e-7).
PLANT_RTOL = 1e-5


# ----- the cases the chapter never uses -----------------------------------------------------------
def _plan_cases():
    """(x0, xf, T, a): random states and horizons, a != 1, and very short horizons."""
    rng = np.random.default_rng(20050703)
    cases = []
    for _ in range(5):
        x0 = tuple(float(v) for v in rng.normal(0.0, [4.0, 15.0]))
        xf = tuple(float(v) for v in rng.normal(0.0, [12.0, 15.0]))
        cases.append((x0, xf, float(rng.uniform(0.05, 1.5)), float(rng.uniform(0.3, 3.0))))
    cases.append(((1.0, -2.0), (1.5, 3.0), 2e-3, 1.7))      # a very short horizon
    cases.append(((0.0, 16.6), (0.08, 16.6), 2e-4, 0.6))    # shorter still (one 25th of a sample)
    return cases


def _reference(x0, xf, T, a, t):
    p = MinEnergyPlan(x0[0], x0[1], xf[0], xf[1], T, a)
    return p.input(t), p.position(t), p.speed(t)


def _values(plan, x0, xf, T, a, t):
    """The student's (u, y, v) at times ``t``, shape (3, t.size), or :class:`StudentFailure`."""
    at = _student.call(plan, x0, xf, T, a, name="plan")
    if not callable(at):
        raise StudentFailure(f"plan returned {_student.describe(at)}: it should return a function "
                             "of time, at(t) -> (u, y, v)" + (" (is `return at` missing?)" if at is None else ""))
    try:
        out = _student.call(at, t, name="the function at(t) that plan returned")
    except StudentFailure as exc:
        if "raised TypeError" in str(exc) or "raised ValueError" in str(exc):
            raise StudentFailure(f"{exc} (at is called with an array of times: write it with numpy "
                                 "operations, no float(t) or math.sin, so that arrays work)") from None
        raise
    if not isinstance(out, (tuple, list)) or len(out) != 3:
        raise StudentFailure(f"at(t) returned {_student.describe(out)}; it should return (u, y, v), three "
                             f"values each shaped like t {t.shape}")
    return np.stack([_student.as_numbers(q, t.shape, name="at(t)", what=w)
                     for q, w in zip(out, ("u", "y", "v"), strict=True)])


def _scales(ref):
    return np.maximum(np.max(np.abs(ref), axis=1), 1e-300)


def _matches(got, ref, rtol):
    return bool(np.all(np.abs(got - ref) <= rtol * _scales(ref)[:, None]))


def _drive_nominal(plan, x0, xf, T, a, n=2000):
    """The student's input held at mid-sample on the alpha = 0 plant a/s^2: the state at T."""
    ts = T / n
    u = _values(plan, x0, xf, T, a, (np.arange(n) + 0.5) * ts)[0]
    return Motor.nominal(a=a, ts=ts).simulate(x0, u)[-1]


def _first_failure(plan):
    """The message of the first unseen case on which ``plan`` fails, or None (one call per case)."""
    cases = _plan_cases()
    for i, (x0, xf, T, a) in enumerate(cases, 1):
        t = np.linspace(0.0, T, 9)
        where = (f"case {i} of {len(cases)} (x0 = ({x0[0]:.4g}, {x0[1]:.4g}), xf = ({xf[0]:.4g}, {xf[1]:.4g}), "
                 f"T = {T:.4g} s, a = {a:.4g})")
        try:
            got = _values(plan, x0, xf, T, a, t)
        except StudentFailure as exc:
            return f"on {where}: {exc}."
        ref = np.stack(_reference(x0, xf, T, a, t))
        if _matches(got, ref, PLAN_RTOL):
            continue
        hint = next((h for slip, h in _SLIPS if _matches(got, np.stack(slip(x0, xf, T, a)(t)), 1e-6)),
                    "check u(0) = -a C2, y(0) = y0, y(T) = yT, v(T) = vT")
        q, k = np.unravel_index(np.argmax(np.abs(got - ref) / _scales(ref)[:, None]), got.shape)
        name = "uyv"[q]
        return (f"on {where}: at t = {t[k]:.4g} s expected {name} = {ref[q, k]:.6g}, yours is {got[q, k]:.6g} "
                f"(tolerance {PLAN_RTOL:g} of the largest |{name}| on the horizon, {_scales(ref)[q]:.4g}). "
                f"Likely: {hint.rstrip('.')}.")
    x0, xf, T, a = (0.4, -3.0), (7.0, 12.0), 0.3, 2.5
    try:
        end = _drive_nominal(plan, x0, xf, T, a)
    except StudentFailure as exc:
        return f"driving the alpha = 0 plant with your input: {exc}."
    scale = max(abs(xf[0] - x0[0]), abs(xf[1] - x0[1]), abs(xf[0]), abs(xf[1]))
    if not np.allclose(end, xf, rtol=0.0, atol=PLANT_RTOL * scale):
        return (f"your input, held at mid-sample on the alpha = 0 plant a/s^2 (x0 = {x0}, T = {T} s, a = {a}), "
                f"ends at ({end[0]:.6g} rad, {end[1]:.6g} rad/s) instead of {xf} (tolerance {PLANT_RTOL:g} of "
                f"{scale:g}): u must be the input that y'' = a u turns into your y and v.")
    return None


@exercise("2.0", "plan")
def ex2_plan(plan) -> CheckResult:
    """Chapter 2, your plan: ``plan(x0, xf, T, a)`` against Eqs. 6-8 (corrected) on unseen cases."""
    with np.errstate(all="ignore"):
        failure = _first_failure(plan)
    return verdict(failure, f"your plan matches Eqs. 6-8 (corrected) to {PLAN_RTOL:g} on {len(_plan_cases())} "
                   "unseen cases (a != 1, horizons down to 0.2 ms) and its input steers the alpha = 0 "
                   "plant to the target.")


# ----- plausible wrong plans, each with its hint ---------------------------------------------------
def _plan_from(c_fn, u_factor_fn):
    def plan(x0, xf, T, a=1.0):
        C1, C2 = c_fn(x0, xf, T, a)

        def at(t):
            t = np.asarray(t, dtype=float)
            return (-u_factor_fn(a) * (C1 * t + C2), *plan_state(x0[0], x0[1], C1, C2, t, a))

        return at

    return plan


def _lib_c(x0, xf, T, a):
    return coefficients(x0[0], x0[1], xf[0], xf[1], T, a)


_plan_printed_c2 = _plan_from(lambda x0, xf, T, a: (_lib_c(x0, xf, T, a)[0], -_lib_c(x0, xf, T, a)[1]), lambda a: a)
_plan_a_not_a2 = _plan_from(lambda x0, xf, T, a: tuple(a * c for c in _lib_c(x0, xf, T, a)), lambda a: a)
_plan_no_a_in_u = _plan_from(_lib_c, lambda a: 1.0)
_SLIPS = (
    (_plan_printed_c2, "C2 has the sign printed in Eq. 6, which is a misprint: put the terminal conditions "
                       "into Eqs. 7-8 and solve for C2 again (from rest to y_T = 1 in T = 1 needs C2 = -6)."),
    (_plan_a_not_a2, "your C1 and C2 divide by a where Eq. 6 has a^2 (a T^3 and a T^2 instead of "
                     "a^2 T^3 and a^2 T^2)."),
    (_plan_no_a_in_u, "your input lacks the factor a: y'' = a u (Eq. 2) and Eq. 7 give u = -a (C1 t + C2); "
                      "the printed u = -(C1 t + C2) is right only for a = 1."),
    (_plan_from(_lib_c, lambda a: a * a), "your input has a^2 where it needs a: u = -a (C1 t + C2) (Eq. 7's a^2 "
                                          "is a u)."),
)


# ----- exercises -----------------------------------------------------------------------------------
@exercise("2.1", "energy")
def ex2_energy(answer) -> CheckResult:
    """Exercise 2.1: the input energy of Eq. 5 for Fig. 7's plan (rest -> (4 pi, 5.3 pi) in 0.5 s, a = 1)."""
    args = (*FIG7.x0, FIG7.yT, FIG7.vT, FIG7.T, FIG7.a)
    plan = MinEnergyPlan(*args)
    t = np.linspace(0.0, FIG7.T, 20001)
    printed = _plan_printed_c2(FIG7.x0, (FIG7.yT, FIG7.vT), FIG7.T, FIG7.a)(t)[0]
    exact_pi = MinEnergyPlan(0.0, 0.0, 4 * np.pi, 5.3 * np.pi, FIG7.T, FIG7.a).energy
    return number("energy", answer, plan.energy, rel=1e-6, what="the energy [V^2 s]",
                  hint="Integrate u(t)^2 of your plan from 0 to T on a fine grid (pi = 3.14 as in the preset).",
                  slips=[(np.trapezoid(printed**2, t), "the energy of the plan with the printed sign of C2; "
                                                       "does checks.check('2.0', plan) accept your plan?"),
                         (exact_pi, "the boundary values with the exact pi; the preset types 3.14"),
                         (np.trapezoid(np.abs(plan.input(t)), t), "the integral of |u|; Eq. 5 integrates u^2")])


@exercise("2.2", "ratio")
def ex2_input_ratio(answer) -> CheckResult:
    """Exercise 2.2: u(t) with a = 2 divided by u(t) with a = 1, for the same boundary values."""
    r = MinEnergyPlan(0.0, 0.0, 1.0, 0.0, 1.0, a=2.0).input(0.3) / MinEnergyPlan(0.0, 0.0, 1.0, 0.0, 1.0, a=1.0).input(0.3)
    return number("ratio", answer, r, rel=1e-9, what="the ratio u(a=2)/u(a=1)",
                  hint="The angle y'' = a u is fixed by the boundary values; what must u do when a doubles?",
                  slips=[(1 / r, "a doubled gain does not need a doubled voltage: y'' = a u is fixed by the boundary values (or is your ratio upside down?)"),
                         (r * r, "the ratio of C2 alone (1/a^2); u = -a (C1 t + C2) has one more factor a"),
                         (1.0, "no change at all: does your plan's input have the factor a of Eq. 6 corrected?")])


@exercise("2.3", "start_error")
def ex2_start_hold_error(answer) -> CheckResult:
    """Exercise 2.3: Fig. 7's plan held at the *start* of each 5 ms sample on the alpha = 0 motor:
    the final speed error [rad/s] (the mid-sample hold has none)."""
    expected = open_loop(Motor.nominal(a=FIG7.a, ts=FIG7.ts), FIG7.x0, FIG7.yT, FIG7.vT, FIG7.T,
                         hold="start").final_speed_error
    return number("start_error", answer, expected, rel=1e-6, abs_=0.0,
                  what="the final speed error [rad/s]",
                  hint="Each held value is the plan's at the start of its sample, u(k ts) instead of "
                       "u(k ts + ts/2); the crank gets a times the difference, summed over the samples. "
                       "Final speed minus target, so a crank that ends too fast gives a positive error.",
                  slips=[(-expected, "the sign: the error is the final speed minus the target, and a crank "
                                     "that ends too fast gives a positive error"),
                         (100 * expected / FIG7.vT, "that is the error in % of the target speed; the check "
                                                    "wants rad/s")])
