"""The checks of Chapters 5 and 6 on answers written as a student writes them.

Each check accepts the chapter's solution and a correct answer written differently, rejects plausible
wrong answers naming the slip, and, given a function that returns None, calls it at most twice.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lifter_lib.ball import G
from lifter_lib.control.controller1 import (
    Controller1Params,
    Controller1State,
    Targets,
    choose_revolution,
)
from lifter_lib.course import checks
from lifter_lib.course.checks import _ch05, _ch06


def _check(name, *args):
    """``checks.check`` of the check ``_chNN.<name>``, by its exercise number."""
    return checks.check(getattr(_ch05 if name.startswith("ex5") else _ch06, name).exercise, *args)


# ----- Chapter 6's five steps, as the chapter's solution writes them ------------------------------------------
def incoming(t_prev, y_prev, t, Y, g=G):
    T = t - t_prev
    return (Y - y_prev + 0.5 * g * T**2) / T - g * T


def prediction(V_bf, V_plate, Y, Ypref, e, mass_ratio=0.0, g=G):
    r = mass_ratio
    V_ba = ((1 + e) * V_plate + (r - e) * V_bf) / (1 + r)
    T_ref = (V_ba + math.sqrt(V_ba**2 - 2 * g * (Ypref - Y))) / g
    return V_ba, T_ref, V_ba - g * T_ref


def feedforward(Hr, Ypref, V_bf_next, e, g=G):
    v_up = math.sqrt(2 * g * (Hr - Ypref))
    return (v_up + e * V_bf_next) / (1 + e), 2 * v_up / g


def time_feedback(T, T_des, sum_eT, Kp, Ki):
    e_T = T_des - T
    return Kp * e_T + Ki * (sum_eT + e_T), e_T, sum_eT + e_T


def height_feedback(Y, sum_ey, Ypref, Kpy, Kiy, theta_refs):
    th, lo, hi = theta_refs
    e_y = Ypref - Y
    return min(max(th + Kpy * e_y + Kiy * (sum_ey + e_y), lo), hi), e_y, sum_ey + e_y


def controller1(state, meas, params, steps=None):
    f = {"incoming": incoming, "prediction": prediction, "feedforward": feedforward, "time": time_feedback,
         "height": height_feedback, **(steps or {})}
    g, lk = params.g, params.linkage
    V_bf = f["incoming"](state.t_last, state.y_last, meas.t, meas.Y, g)
    V_ba, T_ref, V_next = f["prediction"](V_bf, meas.plate_speed, meas.Y, params.Ypref, params.e, params.mass_ratio, g)
    V_ff, T_des = f["feedforward"](meas.Hr, params.Ypref, V_next, params.e, g)
    if state.k == 0:
        dVm, e_T, s_T, th, e_y, s_y = 0.0, 0.0, 0.0, params.theta_refs[0], 0.0, 0.0
    else:
        dVm, e_T, s_T = f["time"](meas.t - state.t_last, T_des, state.sum_eT, params.Kp, params.Ki)
        th, e_y, s_y = f["height"](meas.Y, state.sum_ey, params.Ypref, params.Kpy, params.Kiy, params.theta_refs)
    Y_ref, dY = lk.displacement(th), lk.dheight(th)
    Vm = V_ff / dY + dVm
    M = choose_revolution(th, meas.theta, meas.omega, Vm, T_ref)
    return (Targets(meas.t + T_ref, T_ref, Y_ref, Vm * dY, M, Vm, V_bf, V_ba, V_next, e_T, e_y),
            Controller1State(state.k + 1, meas.t, meas.Y, s_T, s_y))


# ----- the same, written differently ----------------------------------------------------------------------------
def incoming_2(t_prev, y_prev, t, Y, g=G):  # the mean speed over the flight, minus half of g T
    T = t - t_prev
    return (Y - y_prev) / T - g * T / 2


def prediction_2(V_bf, V_plate, Y, Ypref, e, mass_ratio=0.0, g=G):  # numpy roots of the flight's quadratic
    r = mass_ratio  # unknowns (V_ba, the plate's speed after): momentum over M, restitution
    V_ba = np.linalg.solve([[r, 1.0], [1.0, -1.0]], [V_plate + r * V_bf, -e * (V_bf - V_plate)])[0]
    T = max(np.roots([-g / 2, V_ba, Y - Ypref]).real)
    return np.array([V_ba, T, V_ba - g * T])


def feedforward_2(Hr, Ypref, V_bf_next, e, g=G):
    return np.array([(np.sqrt(2 * g * (Hr - Ypref)) - e * abs(V_bf_next)) / (1 + e), 2 * np.sqrt(2 * (Hr - Ypref) / g)])


def time_feedback_2(T, T_des, sum_eT, Kp, Ki):
    e = T_des - T
    s = sum_eT + e
    return [(Kp + Ki) * e + Ki * sum_eT, e, s]


def height_feedback_2(Y, sum_ey, Ypref, Kpy, Kiy, theta_refs):
    e = Ypref - Y
    s = sum_ey + e
    return float(np.clip(theta_refs[0] + Kpy * e + Kiy * s, theta_refs[1], theta_refs[2])), e, s


SOLUTIONS = {
    "ex6_incoming_speed": (incoming, incoming_2),
    "ex6_prediction": (prediction, prediction_2),
    "ex6_feedforward": (feedforward, feedforward_2),
    "ex6_time_feedback": (time_feedback, time_feedback_2),
    "ex6_height_feedback": (height_feedback, height_feedback_2),
    "ex6_controller1": (controller1, lambda s, m, p: controller1(s, m, p, {"incoming": incoming_2,
                                                                             "prediction": prediction_2,
                                                                             "feedforward": feedforward_2})),
}


@pytest.mark.parametrize("name", list(SOLUTIONS))
def test_a_step_check_accepts_the_solution_and_a_differently_written_one(name):
    for fn in SOLUTIONS[name]:
        res = _check(name, fn)
        assert res, res.message


# ----- plausible wrong answers, each with the words of its hint -----------------------------------------------
WRONG = {
    "ex6_incoming_speed": [
        (lambda tp, yp, t, Y, g=G: -g * (t - tp) / 2, "not the same"),
        (lambda tp, yp, t, Y, g=G: g * (t - tp) - (Y - yp + 0.5 * g * (t - tp) ** 2) / (t - tp), "the sign"),
        (lambda tp, yp, t, Y, g=G: (Y - yp + 0.5 * g * (t - tp) ** 2) / (t - tp), "launch speed"),
    ],
    "ex6_prediction": [
        (lambda vb, vp, Y, Yr, e, r=0.0, g=G: prediction(-vb, vp, Y, Yr, e, r, g), "sign of the ball's term"),
        (lambda vb, vp, Y, Yr, e, r=0.0, g=G: prediction(vb, vp, Y, Yr, e, 0.0, g), "mass ratio"),
        (lambda vb, vp, Y, Yr, e, r=0.0, g=G: (prediction(vb, vp, Y, Yr, e, r, g)[0],
                                               prediction(vb, vp, Y, Yr, e, r, g)[1], -prediction(vb, vp, Y, Yr, e, r, g)[0]),
         "V_ba - g T_ref"),
    ],
    "ex6_feedforward": [
        (lambda H, Y, vb, e, g=G: (math.sqrt(2 * g * (H - Y) + e * vb) / (1 + e), 2 * math.sqrt(2 * g * (H - Y)) / g),
         "brace misplaced"),
        (lambda H, Y, vb, e, g=G: ((math.sqrt(2 * g * (H - Y)) + e * abs(vb)) / (1 + e), 2 * math.sqrt(2 * g * (H - Y)) / g),
         "V_bf sign"),
        (lambda H, Y, vb, e, g=G: (feedforward(H, Y, vb, e, g)[0], math.sqrt(2 * g * (H - Y)) / g), "rise only"),
    ],
    "ex6_time_feedback": [
        (lambda T, Td, s, Kp, Ki: (Kp * (Td - T) + Ki * s, Td - T, s), "never updates"),
        (lambda T, Td, s, Kp, Ki: time_feedback(Td, T, s, Kp, Ki), "sign of the error"),
    ],
    "ex6_height_feedback": [
        (lambda Y, s, Yr, Kpy, Kiy, th: (th[0] + Kpy * (Yr - Y) + Kiy * (s + Yr - Y), Yr - Y, s + Yr - Y), "limits are missing"),
        (lambda Y, s, Yr, Kpy, Kiy, th: (min(max(th[0] + Kpy * (Yr - Y) + Kiy * s, th[1]), th[2]), Yr - Y, s), "never updates"),
        (lambda Y, s, Yr, Kpy, Kiy, th: height_feedback(Yr, s, Y, Kpy, Kiy, th), "sign of the error"),
    ],
    "ex6_controller1": [
        (lambda s, m, p: (controller1(s, m, p)[0], s), "not the state you were given"),
        (lambda s, m, p: controller1(s, m, p, {"feedforward": WRONG["ex6_feedforward"][0][0]}), "brace is misplaced"),
        (lambda s, m, p: controller1(s, m, p, {"time": WRONG["ex6_time_feedback"][0][0],
                                               "height": WRONG["ex6_height_feedback"][1][0]}), "never update"),
        (lambda s, m, p: controller1(s, m, p, {"feedforward": WRONG["ex6_feedforward"][1][0]}), "V_bf sign"),
    ],
}


@pytest.mark.parametrize("name, i", [(n, i) for n, ws in WRONG.items() for i in range(len(ws))])
def test_a_step_check_names_the_slip_a_student_makes(name, i):
    fn, words = WRONG[name][i]
    res = _check(name, fn)
    assert not res and words in res.message, res.message


def test_the_controller1_check_blames_the_steps_that_are_not_solved_yet():
    from lifter_lib.course.checks import _student

    _student.STATUS.clear()
    checks.check("6.3", WRONG["ex6_feedforward"][0][0])
    try:
        res = checks.check("6.6", WRONG["ex6_controller1"][1][0])
        assert not res and "Exercise 6.3 still says Not yet" in res.message, res.message
    finally:
        checks.check("6.3", feedforward)


def test_the_controller1_check_names_eq16_at_yref():
    def at_yref(s, m, p):  # T_des at the target height Y_ref instead of Y_pref
        tg, new = controller1(s, m, p)
        if s.k == 0:
            return tg, new
        y_ref = p.linkage.displacement(height_feedback(m.Y, s.sum_ey, p.Ypref, p.Kpy, p.Kiy, p.theta_refs)[0])
        return controller1(s, m, p, {"feedforward": lambda H, Y, vb, e, g=G: (feedforward(H, Y, vb, e, g)[0],
                                                                              feedforward(H, y_ref, vb, e, g)[1])})

    res = checks.check("6.6", at_yref)
    assert not res and "Eq. 16 prints Y_ref" in res.message, res.message


# ----- None: at most two calls, and a message that says None ------------------------------------------------------
FUNCTION_CHECKS = ["ex5_flight", "ex5_impact", "ex5_next_hit", "ex6_incoming_speed", "ex6_prediction", "ex6_feedforward",
                   "ex6_time_feedback", "ex6_height_feedback", "ex6_controller1", "ex6_time_loop_polynomial"]


@pytest.mark.parametrize("name", FUNCTION_CHECKS)
def test_a_check_given_a_function_returning_none_calls_it_at_most_twice(name):
    calls = []

    def none(*args):
        calls.append(args)

    res = _check(name, none)
    assert not res and len(calls) <= 2 and "None" in res.message, (len(calls), res.message)


@pytest.mark.parametrize("name", FUNCTION_CHECKS)
def test_a_check_stops_at_the_first_failing_case(name):
    calls = []

    def raises(*args):
        calls.append(args)
        raise ValueError("math domain error")

    res = _check(name, raises)
    assert not res and len(calls) == 1 and "raised ValueError" in res.message and "case 1 of" in res.message


@pytest.mark.parametrize("name", FUNCTION_CHECKS)
def test_a_check_records_its_verdict_for_the_chapters_later_cells(name):
    from lifter_lib.course.checks import _student

    _check(name, lambda *a: None)
    assert any(not ok for ok, _ in _student.STATUS.values())


# ----- the numeric answers: the tolerance is said, and the likely mistake --------------------------------------
@pytest.mark.parametrize("call, words", [
    (lambda: checks.check("5.4", 19.0, 0.63, G * math.pi / 19.0), "tolerance rel 1e-4"),
    (lambda: checks.check("5.5", 0.027, -0.0554), "divides the other way"),
    (lambda: checks.check("6.8", "plate", 30 * (1 + 0.63) / G), "tolerance rel 2e-3"),
])
def test_numeric_checks_say_the_tolerance_and_the_mistake(call, words):
    res = call()
    assert not res and words in res.message, res.message


def test_numeric_checks_accept_the_answer_written_two_ways():
    T = 2 * math.pi / 19.0
    assert checks.check("5.4", 19.0, 0.63, (G * T / 2) * (1 - 0.63) / (1 + 0.63))
    assert checks.check("5.4", 19.0, 0.63, G * math.pi * 0.37 / (19.0 * 1.63))
    assert checks.check("6.8", "plate", 30 * 2 * 1.63 / G)
    assert checks.check("6.8", "plate", 60 * (1 + 0.63) / 9.80665)


def test_the_height_cases_reach_both_limits():
    from lifter_lib.course.checks._ch06 import _height_cases, _height_feedback

    hit = {"lo": False, "hi": False}
    for case in _height_cases():
        th = _height_feedback(*case.values())[0]
        hit["lo"] |= th == case["theta_refs"][1]
        hit["hi"] |= th == case["theta_refs"][2]
    assert all(hit.values())
    assert Controller1Params().theta_refs[1] < Controller1Params().theta_refs[0] < Controller1Params().theta_refs[2]
