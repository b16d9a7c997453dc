"""The checks on the student's Controller 2 (Chapters 2-3): they accept a correct plan and loop
written the way a student writes them (the plan, and Controller 2 as a generator), and reject the plausible wrong ones, naming the slip.

tests/test_exercises.py replays the solution notebooks' calls with the checks' own
``wrong_answers``; here the wrong functions are written out by hand, as a student would get them
wrong, independently of the library's reference implementations.
"""

from __future__ import annotations

import numpy as np
import pytest
from check_wrong_answers import WRONG

from lifter_lib.control import rhc
from lifter_lib.control.min_energy import coefficients
from lifter_lib.course import checks
from lifter_lib.course.checks import _ch02, _ch03
from lifter_lib.machine.motor import Motor


# ----- a student's plan (Chapter 2), right and wrong ----------------------------------------------
def make_plan(c2_sign=1.0, c_power=2, u_power=1, arrays=True):
    """Eqs. 6-8 typed out; the keyword arguments introduce the slips a student makes."""

    def plan(x0, xf, T, a=1.0):
        y0, v0 = x0
        yT, vT = xf
        C1 = -(6 * v0 * T + 6 * vT * T + 12 * y0 - 12 * yT) / (a**c_power * T**3)
        C2 = c2_sign * (4 * v0 * T + 2 * vT * T + 6 * y0 - 6 * yT) / (a**c_power * T**2)

        def at(t):
            if not arrays:
                t = float(t)
            return (-(a**u_power) * (C1 * t + C2),
                    -a**2 * C1 * t**3 / 6 - a**2 * C2 * t**2 / 2 + v0 * t + y0,
                    -a**2 * C1 * t**2 / 2 - a**2 * C2 * t + v0)

        return at

    return plan


student_plan = make_plan()


def test_ex2_plan_accepts_a_typed_out_plan_and_the_library_backed_one():
    assert checks.check("2.0", student_plan)
    library = _ch02._plan_from(_ch02._lib_c, lambda a: a)
    assert checks.check("2.0", library)


@pytest.mark.parametrize("wrong, slip", [
    (make_plan(c2_sign=-1.0), "sign printed in Eq. 6"),
    (make_plan(c_power=1), "divide by a where Eq. 6 has a^2"),
    (make_plan(u_power=0), "lacks the factor a"),
    (make_plan(u_power=2), "a^2 where it needs a"),
    (make_plan(arrays=False), "array of times"),
])
def test_ex2_plan_rejects_the_misprints_and_names_them(wrong, slip):
    res = checks.check("2.0", wrong)
    assert not res and slip in res.message, res.message


def test_ex2_plan_rejects_badly_shaped_answers_with_a_message():
    cases = [
        (lambda x0, xf, T, a=1.0: (lambda t: (t, t)), "(u, y, v)"),
        (lambda x0, xf, T, a=1.0: 3.0, "function of time"),
        (lambda x0, xf, T, a=1.0: 1 / 0, "ZeroDivisionError"),
        ("plan", "your function itself"),
    ]
    for wrong, words in cases:
        res = checks.check("2.0", wrong)
        assert not res and words in res.message, res.message


def test_ex2_plan_a_plan_right_only_for_long_horizons_is_caught():
    """A plan that clips its horizon to 1 ms (a student 'protecting' against division by zero)."""
    def clipped(x0, xf, T, a=1.0):
        return student_plan(x0, xf, max(T, 1e-3), a)

    res = checks.check("2.0", clipped)
    assert not res and "T = 0.0002 s" in res.message, res.message


def test_ex2_plan_lets_a_stub_raise():
    def stub(x0, xf, T, a=1.0):
        raise NotImplementedError()

    with pytest.raises(NotImplementedError):
        checks.check("2.0", stub)


def test_ex2_plan_wrong_answers_are_all_rejected():
    wrongs = WRONG["2.0"](student_plan)
    assert len(wrongs) >= 3
    for (w,) in wrongs:
        assert not checks.check("2.0", w)


# ----- a student's controller (Chapter 3), right and wrong ----------------------------------------
def make_controller(plan=student_plan, replan=True, full_horizon=False, force_hold=None, clock_from_start=False,
                    every_sample=False, ignore_t0=False, no_return=False):
    """Controller 2 typed out as a generator, as in Chapter 3; the keywords introduce a student's slips."""

    def rh_controller(t0, x0, yT, vT, t_final, *, N=4, a_model=1.0, ts=0.005, scheme="shrinking", dh=None,
                      hold="mid"):
        replans = []
        start = 0.0 if ignore_t0 else t0
        T = t_final - t0
        hold = force_hold or hold
        if scheme == "shrinking":
            dh = T / N
        if scheme == "classical" or not replan:
            dh = np.inf
        if every_sample and scheme != "classical":
            dh = ts
        next_update, x, k = start, x0, 0
        while start + k * ts < start + T - 1e-9:
            t = start + k * ts
            if t >= next_update - 1e-9:
                horizon = (start + T) - t if scheme == "shrinking" and not full_horizon else T
                at, t_plan = plan(x, (yT, vT), horizon, a_model), t
                replans.append(t)
                while next_update <= t + 1e-9:
                    next_update += dh
            s = t if clock_from_start else t - t_plan
            u = at(s)[0] if hold == "start" else at(s + ts / 2)[0]
            x = yield u
            k += 1
        return None if no_return else replans

    return rh_controller


student_controller = make_controller()


def drive(controller, plant, x0, yT, vT, T, **kw):
    """The chapter's rh_loop, typed out: the plant's side of the protocol."""
    n = int(round(T / plant.ts))
    x = np.empty((n + 1, 2))
    x[0] = x0
    u = np.empty(n)
    gen = controller(0.0, x[0].copy(), yT, vT, T, ts=plant.ts, **kw)
    u_next, replans = next(gen), None
    for k in range(n):
        u[k] = u_next
        x[k + 1] = plant.step(x[k], u[k])
        try:
            u_next = gen.send(x[k + 1].copy())
        except StopIteration as stop:
            replans = stop.value
    return rhc.MotorRun(np.arange(n + 1) * plant.ts, x[:, 0], x[:, 1], u, np.array(replans), (yT, vT, T))


def test_ex3_controller_accepts_a_typed_out_controller_and_the_library():
    assert checks.check("3.0", student_controller)
    assert checks.check("3.0", _ch03._library_controller)


def test_the_typed_out_controller_reproduces_figs_6_and_7():
    """Independent of the check: the student's controller and rhc agree on the paper's own settings."""
    for sc, schemes in ((rhc.FIG6, ("classical", "shrinking")), (rhc.FIG7, ("shrinking",))):
        args = (sc.plant(), sc.x0, sc.yT, sc.vT, sc.T)
        for scheme in schemes:
            mine = drive(student_controller, *args, scheme=scheme, N=sc.N)
            ref = sc.open_loop() if scheme == "classical" else sc.shrinking()
            np.testing.assert_allclose(mine.speed, ref.speed, rtol=1e-10)
            np.testing.assert_allclose(mine.replans, ref.replans, atol=1e-12)


@pytest.mark.parametrize("wrong, slip", [
    (make_controller(replan=False), "never re-plans"),
    (make_controller(full_horizon=True), "full horizon"),
    (make_controller(force_hold="start"), "start of each sample"),
    (make_controller(clock_from_start=True), "time since *its* start"),
    (make_controller(every_sample=True), "you re-plan at t ="),
    (make_controller(ignore_t0=True), "you re-plan at t = [0,"),
    (make_controller(no_return=True), "return replans"),
    (make_controller(plan=make_plan(c2_sign=-1.0)), "does checks.check('2.0', plan) accept"),
])
def test_ex3_controller_rejects_plausible_wrong_controllers_and_names_the_slip(wrong, slip):
    res = checks.check("3.0", wrong)
    assert not res and slip in res.message, res.message
    assert "case " in res.message and "t_final" in res.message      # the setting is shown


def test_ex3_controller_rejects_answers_that_are_not_generators():
    def forever(*a, **k):
        while True:
            yield 1.0

    def nan(*a, **k):
        yield float("nan")
        return []

    for wrong, words in ((lambda *a, **k: [1.0, 2.0], "generator"), (lambda *a, **k: [][1], "IndexError"),
                         (42, "your function itself"), (forever, "still yields inputs"), (nan, "NaN")):
        res = checks.check("3.0", wrong)
        assert not res and words in res.message, res.message


def test_ex3_controller_calls_a_function_returning_none_once():
    calls = []

    def none(*args, **kwargs):
        calls.append(args)

    res = checks.check("3.0", none)
    assert not res and "returned None" in res.message and len(calls) <= 2


def test_ex3_controller_lets_a_stub_raise():
    def stub(*args, **kwargs):
        raise NotImplementedError()

    with pytest.raises(NotImplementedError):
        checks.check("3.0", stub)


def test_ex3_controller_wrong_answers_are_all_rejected():
    wrongs = WRONG["3.0"](student_controller)
    assert len(wrongs) >= 3
    for (w,) in wrongs:
        assert not checks.check("3.0", w)


# ----- the numeric exercises -----------------------------------------------------------------------
def test_ex2_start_hold_error_accepts_the_closed_form_prediction():
    """a^2 C1 ts T / 2: the held value exceeds the sample's mean by |du/dt| ts/2 on every sample."""
    sc = rhc.FIG7
    C1, _ = coefficients(*sc.x0, sc.yT, sc.vT, sc.T, sc.a)
    predicted = sc.a**2 * C1 * sc.ts * sc.T / 2
    assert checks.check("2.3", predicted)
    assert not checks.check("2.3", -predicted)
    assert not checks.check("2.3", 0.0)               # the mid-sample hold's error


def test_ex3_smallest_N_matches_an_independent_scan():
    sc = rhc.FIG7
    errs = {N: abs(rhc.shrinking_horizon(Motor(alpha=sc.alpha, ts=sc.ts), sc.x0, sc.yT, sc.vT, sc.T,
                                         N=N, a_model=sc.a).final_speed_error) / sc.vT for N in range(1, 40)}
    smallest = min(N for N, e in errs.items() if e <= 0.01)
    assert checks.check("3.2", 1.0, smallest)
    for wrong in (smallest - 1, smallest + 1, 20):
        assert not checks.check("3.2", 1.0, wrong)


def test_ex3_error_ratio_and_last_gain_against_the_student_functions():
    sc = rhc.FIG6.with_(alpha=0.9)
    args = (sc.plant(), sc.x0, sc.yT, sc.vT, sc.T)
    ratio = (drive(student_controller, *args, N=10).final_speed_error
             / drive(student_controller, *args, scheme="classical").final_speed_error)
    assert checks.check("3.3", 0.9, ratio)
    assert not checks.check("3.3", 0.9, 1 / ratio)
    tau = rhc.FIG7.T / 10
    slope = [(student_plan((0, v), (0, 0), tau)(tau)[0] - student_plan((0, v), (0, 0), tau)(0.0)[0]) / tau
             for v in (0.0, 1.0)]
    assert checks.check("3.1", 10, slope[1] - slope[0])
    assert not checks.check("3.1", 4, slope[1] - slope[0])
