"""Exercise checks of Chapter 6 (paper §4-5, Eqs. 10-21): Controller 1 step by step, and lifting.

The five steps of Controller 1, the whole Controller 1 and the time loop's polynomial: each check
runs the student's function on hidden cases, stops at the first failure and names the usual slip."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache, lru_cache

import numpy as np

from ...ball import G, desired_interval, flight_time, impact, launch_speed
from ...ball.flight import flight_from_interval
from ...control.controller1 import (
    Controller1Params,
    Controller1State,
    Measurement,
    choose_revolution,
    feedforward_speed,
    next_targets,
)
from ...machine.linkage import Linkage, rising_angle
from ...sim.presets import preset
from ...sim.simulator import simulate
from ...stability.bounce_map import LoopSetup, loop_gains, loop_polynomials
from . import _student
from ._base import CheckResult, close_to, compared, exercise, verdict
from ._ch05 import _walk


def _steps_pending(upto: str) -> str:
    """" (Exercise 6.3 still says Not yet ...)" for the step exercises before ``upto`` not solved yet."""
    waiting = [ex for ex, _ in _student.pending() if ex.startswith("6.") and ex < upto]
    if not waiting:
        return ""
    return (f" (Exercise{'s' * (len(waiting) > 1)} {', '.join(waiting)} still say{'s' * (len(waiting) == 1)} "
            "Not yet: fix the steps first, your Controller 1 is made of them.)")


# ----- step 1: the incoming speed V_bf(k) from the last two hits ------------------------------------------
def _incoming(t_prev, y_prev, t, Y, g=G):
    return flight_from_interval(t - t_prev, y_prev, Y, g)[1]


def _launch(t_prev, y_prev, t, Y, g=G):
    return flight_from_interval(t - t_prev, y_prev, Y, g)[0]


_INCOMING_SLIPS = (
    (_launch, "this is the launch speed at hit k-1; the ball arrives at hit k with V_bf = v - g T(k)"),
    (lambda tp, yp, t, Y, g=G: -_incoming(tp, yp, t, Y, g),
     "the sign: V_bf is the speed of a falling ball, negative with upward positive (V_bf = v - g T)"),
    (lambda tp, yp, t, Y, g=G: -0.5 * g * (t - tp),
     "the two hit heights are not the same: -g T/2 holds only for Y_p(k) = Y_p(k-1); solve "
     "Y_p(k) = Y_p(k-1) + v T - g T^2/2 for v first"),
    (lambda tp, yp, t, Y, g=G: _incoming(tp, Y, t, yp, g),
     "the heights the wrong way round: the ball goes from Y_p(k-1) (y_prev) to Y_p(k) (Y)"),
)
_INCOMING_CASES = (
    {"t_prev": 1.2031, "y_prev": 0.0214, "t": 1.6517, "Y": 0.0302},
    {"t_prev": 0.0, "y_prev": 0.65, "t": 0.3641, "Y": 0.0},
    {"t_prev": 3.5, "y_prev": 0.031, "t": 3.9366, "Y": 0.0187},
    {"t_prev": 7.1, "y_prev": 0.0288, "t": 7.62, "Y": 0.0288},
    {"t_prev": 10.017, "y_prev": 0.0122, "t": 10.598, "Y": 0.0405, "g": 9.7803},
)


# Exercise 6.1: fn(t_prev, y_prev, t, Y, g=G) -> V_bf, the speed before hit k from the last two hits
ex6_incoming_speed = compared(
    "6.1", "my_incoming_speed", _INCOMING_CASES, _incoming, slips=_INCOMING_SLIPS, what="V_bf [m/s]",
    right="your V_bf(k) is the flight's on {n} pairs of hits you had not seen (equal and unequal heights, the "
          "drop, another g).")


# ----- step 2: the rebound and the next hit (Eqs. 12-13, 19) -----------------------------------------------
def _prediction(V_bf, V_plate, Y, Ypref, e, mass_ratio=0.0, g=G):
    V_ba = impact(V_plate, V_bf, e, mass_ratio)
    T_ref = flight_time(V_ba, Y, Ypref, g)
    return np.array([V_ba, T_ref, V_ba - g * T_ref])


def _with_vba(V_ba, Y, Ypref, g, earlier=False, swap=False):
    d = Y - Ypref if swap else Ypref - Y
    root = math.sqrt(V_ba * V_ba - 2 * g * d)
    T = (V_ba - root) / g if earlier else (V_ba + root) / g
    return np.array([V_ba, T, V_ba - g * T])


_PREDICTION_SLIPS = (
    (lambda vb, vp, Y, Yr, e, r=0.0, g=G: _with_vba(((1 + e) * r * vp + (1 - r * e) * vb) / (1 + r), Y, Yr, g),
     "Eq. 12 with the masses m and M exchanged (the paper's \"M << m\" read literally); with r = m/M it is "
     "V_ba = ((1 + e) V_Lf + (r - e) V_bf)/(1 + r)"),
    (lambda vb, vp, Y, Yr, e, r=0.0, g=G: _prediction(-vb, vp, Y, Yr, e, r, g),
     "the sign of the ball's term: V_bf < 0, and Eq. 13 subtracts e V_bf (which adds e |V_bf|)"),
    (lambda vb, vp, Y, Yr, e, r=0.0, g=G: _with_vba(impact(vp, vb, e), Y, Yr, g),
     "use the mass ratio: Eq. 12 with m/M = mass_ratio, Eq. 13 only when it is 0"),
    (lambda vb, vp, Y, Yr, e, r=0.0, g=G: _with_vba(impact(vp, vb, e, r), Y, Yr, g, earlier=True),
     "the earlier root of Eq. 19 is the ball going up through Y_pref; the hit is the later one, with + sqrt"),
    (lambda vb, vp, Y, Yr, e, r=0.0, g=G: _with_vba(impact(vp, vb, e, r), Y, Yr, g, swap=True),
     "Eq. 19 has Y_pref - Y_p(k) under the root: the ball starts at Y_p(k) and comes down to Y_pref"),
    (lambda vb, vp, Y, Yr, e, r=0.0, g=G: np.array([*_prediction(vb, vp, Y, Yr, e, r, g)[:2],
                                                    -impact(vp, vb, e, r)]),
     "V_bf(k+1) = -V_ba only if the ball comes down to the height it left; it is V_ba - g T_ref"),
)
_PREDICTION_CASES = (
    {"V_bf": -2.21, "V_plate": 0.43, "Y": 0.0241, "Ypref": 0.02897, "e": 0.65, "mass_ratio": 0.0},
    {"V_bf": -1.87, "V_plate": 0.52, "Y": 0.0335, "Ypref": 0.02897, "e": 0.6, "mass_ratio": 0.0},
    {"V_bf": -2.6, "V_plate": 0.31, "Y": 0.019, "Ypref": 0.025, "e": 0.7, "mass_ratio": 0.02},
    {"V_bf": -3.05, "V_plate": 0.61, "Y": 0.029, "Ypref": 0.031, "e": 0.65, "mass_ratio": 0.3, "g": 9.7803},
)


# Exercise 6.2: fn(V_bf, V_plate, Y, Ypref, e, mass_ratio=0.0, g=G) -> (V_ba, T_ref, V_bf_next), Eqs. 12-13, 19
ex6_prediction = compared(
    "6.2", "my_prediction", _PREDICTION_CASES, _prediction, slips=_PREDICTION_SLIPS, what="(V_ba, T_ref, V_bf_next)",
    right="your rebound, next hit time and arrival speed match Eqs. 12-13 and 19 on {n} hits you had not seen "
          "(light plates among them).")


# ----- step 3: the feedforward plate speed (Eqs. 14-15, the first part of Eq. 20) and T_des (Eq. 16) -----
def _feedforward(Hr, Ypref, V_bf_next, e, g=G):
    return np.array([feedforward_speed(Hr, Ypref, V_bf_next, e, g), desired_interval(Hr, Ypref, g)])


_FEEDFORWARD_SLIPS = (
    (lambda H, Y, vb, e, g=G: np.array([math.sqrt(2 * g * (H - Y) + e * vb) / (1 + e), desired_interval(H, Y, g)]),
     "this is Eq. 20 as printed, with its brace misplaced so that e V_bf sits under the root; the law is "
     "{sqrt(2 g (Hr - Y_pref)) + e V_bf(k+1)}/(1 + e), Eq. 15 (docs/paper-notes.md, item 5)"),
    (lambda H, Y, vb, e, g=G: _feedforward(H, Y, abs(vb), e, g),
     "the V_bf sign: V_bf(k+1) is negative (the ball falls), so + e V_bf subtracts e |V_bf|; you add it"),
    (lambda H, Y, vb, e, g=G: np.array([launch_speed(H, Y, g) + e * vb, desired_interval(H, Y, g)]),
     "divide by (1 + e): Eq. 13 solved for V_Lf is (V_ba + e V_bf)/(1 + e)"),
    (lambda H, Y, vb, e, g=G: np.array([feedforward_speed(H, Y, vb, e, g), launch_speed(H, Y, g) / g]),
     "T_des is the whole bounce, up and back down: 2 sqrt(2 g (Hr - Y_pref))/g (Eq. 16); you give the rise only"),
    (lambda H, Y, vb, e, g=G: np.array([feedforward_speed(H, Y, vb, e, g), desired_interval(H, 0.0, g)]),
     "Eq. 16 measures the bounce from the hit height: Hr - Y_pref, not Hr"),
)
_FEEDFORWARD_CASES = (
    {"Hr": 0.31, "Ypref": 0.02897, "V_bf_next": -2.27, "e": 0.65},
    {"Hr": 0.47, "Ypref": 0.025, "V_bf_next": -2.91, "e": 0.6},
    {"Hr": 0.22, "Ypref": 0.031, "V_bf_next": -1.64, "e": 0.7},
    {"Hr": 0.8, "Ypref": 0.02897, "V_bf_next": -3.4, "e": 0.65, "g": 9.7803},
)


# Exercise 6.3: fn(Hr, Ypref, V_bf_next, e, g=G) -> (V_ff, T_des), Eqs. 14-16 (the feedforward of Eq. 20)
ex6_feedforward = compared(
    "6.3", "my_feedforward", _FEEDFORWARD_CASES, _feedforward, slips=_FEEDFORWARD_SLIPS, what="(V_ff, T_des)",
    right="your feedforward plate speed and T_des match Eqs. 15-16 on {n} cases you had not seen (Hr from 0.22 "
          "to 0.8 m).")


# ----- step 4: the time loop (Eqs. 17 and 20) ----------------------------------------------------------------
def _time_feedback(T, T_des, sum_eT, Kp, Ki):
    e_T = T_des - T
    s = sum_eT + e_T
    return np.array([Kp * e_T + Ki * s, e_T, s])


_TIME_SLIPS = (
    (lambda T, Td, s, Kp, Ki: np.array([Kp * (Td - T) + Ki * s, Td - T, s]),
     "the integral never updates: add this hit's e_T to the sum (sum_eT + e_T), use the new sum and return it"),
    (lambda T, Td, s, Kp, Ki: np.array([Kp * (Td - T) + Ki * s, Td - T, s + Td - T]),
     "the correction uses the sum before this hit; the course's Eq. 17 sums over j <= k: add e_T(k) first"),
    (lambda T, Td, s, Kp, Ki: _time_feedback(Td, T, s, Kp, Ki),
     "the sign of the error: e_T(k) = T_des - T(k) (a ball back too early, T < T_des, needs a faster plate)"),
    (lambda T, Td, s, Kp, Ki: np.array([(Kp + Ki) * (Td - T), Td - T, Td - T]),
     "the sum restarts at every hit: carry it from hit to hit (sum_eT is the sum over the hits before this one)"),
)
_TIME_CASES = (
    {"T": 0.4512, "T_des": 0.4367, "sum_eT": -0.0213, "Kp": 30.0, "Ki": 3.0},
    {"T": 0.5207, "T_des": 0.5301, "sum_eT": 0.0, "Kp": 22.0, "Ki": 7.0},
    {"T": 0.6011, "T_des": 0.5588, "sum_eT": 0.137, "Kp": 12.0, "Ki": 9.0},
    {"T": 0.43, "T_des": 0.43, "sum_eT": -0.052, "Kp": 30.0, "Ki": 30.0},
)


# Exercise 6.4: fn(T, T_des, sum_eT, Kp, Ki) -> (dVm, e_T, new_sum_eT), the PI time loop of Eqs. 17 and 20
ex6_time_feedback = compared(
    "6.4", "my_time_feedback", _TIME_CASES, _time_feedback, slips=_TIME_SLIPS, what="(dVm, e_T, new_sum_eT)",
    right="your time loop matches Eqs. 17 and 20 on {n} hits you had not seen.")


# ----- step 5: the height loop with its limits (Eqs. 18 and 21) ------------------------------------------------
def _height_feedback(Y, sum_ey, Ypref, Kpy, Kiy, theta_refs):
    th_pref, lo, hi = theta_refs
    e_y = Ypref - Y
    s = sum_ey + e_y
    return np.array([min(max(th_pref + Kpy * e_y + Kiy * s, lo), hi), e_y, s])


_HEIGHT_SLIPS = (
    (lambda Y, s, Yr, Kpy, Kiy, th: np.array([th[0] + Kpy * (Yr - Y) + Kiy * (s + Yr - Y), Yr - Y, s + Yr - Y]),
     "the limits are missing: keep theta_ref inside [theta_refs[1], theta_refs[2]] (the usable stroke), "
     "min(max(theta, lo), hi)"),
    (lambda Y, s, Yr, Kpy, Kiy, th: np.array([min(max(th[0] + Kpy * (Yr - Y) + Kiy * s, th[1]), th[2]), Yr - Y, s]),
     "the integral never updates: add this hit's e_y to the sum (sum_ey + e_y), use the new sum and return it"),
    (lambda Y, s, Yr, Kpy, Kiy, th: _height_feedback(Yr, s, Y, Kpy, Kiy, th),
     "the sign of the error: e_y(k) = Y_pref - Y_p(k) (a hit below Y_pref raises the target)"),
    (lambda Y, s, Yr, Kpy, Kiy, th: np.array([min(max(th[0] + Kpy * (Yr - Y) + Kiy * (s + Yr - Y), th[2]), th[1]),
                                              Yr - Y, s + Yr - Y]),
     "the limits the wrong way round: min(max(theta, lo), hi), with lo = theta_refs[1] below hi = theta_refs[2]"),
)


def _height_cases():
    p, q = Controller1Params(), Controller1Params(Ypref=0.022)
    th_p, th_q = tuple(float(x) for x in p.theta_refs), tuple(float(x) for x in q.theta_refs)
    return (
        {"Y": 0.0241, "sum_ey": 0.0162, "Ypref": p.Ypref, "Kpy": 10.0, "Kiy": 5.0, "theta_refs": th_p},
        {"Y": 0.0312, "sum_ey": -0.004, "Ypref": q.Ypref, "Kpy": 14.0, "Kiy": 3.0, "theta_refs": th_q},
        {"Y": 0.0105, "sum_ey": 0.21, "Ypref": p.Ypref, "Kpy": 10.0, "Kiy": 5.0, "theta_refs": th_p},
        {"Y": 0.0551, "sum_ey": -0.35, "Ypref": q.Ypref, "Kpy": 10.0, "Kiy": 5.0, "theta_refs": th_q},
    )


# Exercise 6.5: fn(Y, sum_ey, Ypref, Kpy, Kiy, theta_refs) -> (theta_ref, e_y, new_sum_ey), Eqs. 18 and 21
ex6_height_feedback = compared(
    "6.5", "my_height_feedback", _height_cases, _height_feedback, slips=_HEIGHT_SLIPS,
    what="(theta_ref, e_y, new_sum_ey)",
    right="your height loop matches Eqs. 18 and 21 on {n} hits you had not seen, two of them at the limits.")


# ----- the hits the check replays: recorded from runs the chapter does not show ------------------------
def _recorded(setup, picks):
    """The ``(state, measurement, params)`` Controller 1 saw at the hits ``picks`` of ``setup``'s run."""
    seen = []

    def recorder(state, meas, params):
        seen.append((state, meas, params))
        return next_targets(state, meas, params)

    simulate(setup, controller1=recorder)
    return [seen[i] for i in picks if i < len(seen)]


@lru_cache(maxsize=1)
def _controller1_cases():
    s = preset("fig11")
    runs = (
        # other Hr, a larger e error, microphone jitter and potentiometer noise, other gains
        (replace(s, duration=9.0, hr=((0.0, 0.32), (4.5, 0.21)), e_real=0.60, mic_jitter=4e-4, pot_noise=1.5e-4,
                 seed=7, c1=replace(s.c1, Kp=22.0, Ki=7.0, Kpy=14.0, Kiy=3.0)), (0, 1, 2, 5, 9, 14)),
        # the e error the other way, a higher Hr, a controller that uses Eq. 12 (m/M = 0.02)
        (replace(s, duration=7.0, hr=((0.0, 0.47),), e_real=0.69, mass_ratio_real=0.02,
                 c1=replace(s.c1, e=0.66, mass_ratio=0.02)), (0, 1, 3, 6)),
        # another nominal e, Section 5's gains, the plate starting at Y_pref
        (replace(s, duration=6.0, hr=((0.0, 0.28),), e_real=0.57, plate_start="Ypref", c1=replace(s.c1, e=0.6)),
         (1, 4)),
    )
    return tuple(case for setup, picks in runs for case in _recorded(setup, picks)) + (_fast_plate_case(),)


def _fast_plate_case():
    """A light plate (m/M = 0.3) moving fast under a slow ball, hit above Y_pref: the one case on which the
    impact law with the masses exchanged still launches the ball (so that slip can be told apart)."""
    p = replace(preset("fig11").c1, mass_ratio=0.3, Kp=12.0, Ki=9.0, Kpy=6.0, Kiy=2.0)
    lk, g = p.linkage, p.g
    Y, T, v_in, v_plate = p.Ypref + 0.006, 0.21, -0.6, 1.0
    y_last = Y + 0.5 * g * T * T - T * (v_in + g * T)  # the previous hit that gives V_bf(k) = v_in
    th = float(lk.theta_from_displacement(Y))
    state = Controller1State(k=4, t_last=2.0, y_last=y_last, sum_eT=0.0137, sum_ey=-0.0021)
    return state, Measurement(2.0 + T, Y, v_plate, th + 6 * math.pi, v_plate / float(lk.dheight(th)), 0.36), p


# ----- the slips, each a wrong Controller 1 built from the library's --------------------------------------
def _with_feedforward(state, meas, params, shift):
    """The library's targets with the plate's feedforward speed changed by ``shift(tg)`` [m/s]."""
    tg, new = next_targets(state, meas, params)
    lk = params.linkage
    th_ref = float(rising_angle(tg.Y_ref + lk.y_min, *lk.dims))
    dY = float(lk.dheight(th_ref))
    Vm = tg.Vm_ref + shift(tg) / dY
    M = choose_revolution(th_ref, meas.theta, meas.omega, Vm, tg.T_ref)
    return replace(tg, V_ref=Vm * dY, Vm_ref=Vm, M_ref=M), new


def _incoming_sign(state, meas, params):
    """V_bf(k) with the wrong sign: a previous hit is made up so that the interval estimate gives -V_bf."""
    T = meas.t - state.t_last
    v_in = (meas.Y - state.y_last + 0.5 * params.g * T * T) / T - params.g * T
    y_fake = meas.Y + 0.5 * params.g * T * T - T * (params.g * T - v_in)
    return next_targets(replace(state, y_last=y_fake), meas, params)


def _sum_without_current(state, meas, params):
    """The integral of the errors before this hit only (an extra delay): Ki sum_{j<k} e_T(j)."""
    if state.k < 1:
        return next_targets(state, meas, params)
    e_T = desired_interval(meas.Hr, params.Ypref, params.g) - (meas.t - state.t_last)
    e_y = params.Ypref - meas.Y
    tg, new = next_targets(replace(state, sum_eT=state.sum_eT - e_T, sum_ey=state.sum_ey - e_y), meas, params)
    return tg, replace(new, sum_eT=state.sum_eT + e_T, sum_ey=state.sum_ey + e_y)


def _frozen_integrals(state, meas, params):
    """The sums never updated: the corrections use the old sums, and the new state holds them again."""
    tg, new = _sum_without_current(state, meas, params)
    return tg, replace(new, sum_eT=state.sum_eT, sum_ey=state.sum_ey) if state.k >= 1 else new


def _feedback_at_first_hit(state, meas, params):
    """The loops act on the first hit too, whose 'interval' is the fall from the release."""
    if state.k > 0:
        return next_targets(state, meas, params)
    tg, new = next_targets(replace(state, k=1), meas, params)
    return tg, replace(new, k=1)


def _changed(**options):
    """Controller 1 with its parameters changed."""
    return lambda state, meas, p: next_targets(state, meas, replace(p, **{k: f(p) for k, f in options.items()}))


_C1_SLIPS = (
    (lambda state, meas, p: (next_targets(state, meas, p)[0], state),
     "the new state: return Controller1State(state.k + 1, meas.t, meas.Y, sum_eT, sum_ey), not the "
     "state you were given (the next hit must measure its interval from this one)"),
    (lambda state, meas, p: _with_feedforward(state, meas, p, lambda tg: (
        math.sqrt(2 * p.g * (meas.Hr - p.Ypref) + p.e * tg.V_bf_next) / (1 + p.e)
        - feedforward_speed(meas.Hr, p.Ypref, tg.V_bf_next, p.e, p.g))),
     "Eq. 20 as printed puts e V_bf(k+1) under the root (the brace is misplaced): use "
     "my_feedforward's {sqrt(2 g (Hr - Y_pref)) + e V_bf(k+1)}/(1 + e)"),
    (lambda state, meas, p: _with_feedforward(state, meas, p, lambda tg: -2.0 * p.e * tg.V_bf_next / (1.0 + p.e)),
     "the V_bf sign: in Eqs. 15 and 20 V_bf(k+1) is the predicted incoming speed, which "
     "is negative, so the plate needs (v - e|V_bf|)/(1 + e); you add e|V_bf|"),
    (_incoming_sign, "the V_bf sign: V_bf(k) = v_out - g T(k) is negative (the ball falls onto the plate); with "
                     "the wrong sign Eq. 13 adds e|V_bf| where it must subtract it"),
    (_changed(mass_ratio=lambda p: 1.0 / p.mass_ratio if p.mass_ratio > 0 else 1e12),
     "the impact: this is Eq. 12 with m and M exchanged (the paper's \"M << m\"); use "
     "((1 + e) V_Lf + (m/M - e) V_bf)/(1 + m/M) with m/M = params.mass_ratio"),
    (_frozen_integrals, "the integrals never update: the new state must carry state.sum_eT + e_T and "
                        "state.sum_ey + e_y, and the corrections use these new sums"),
    (lambda state, meas, p: next_targets(replace(state, sum_eT=0.0, sum_ey=0.0), meas, p),
     "the PI loops have lost their memory: the sums of e_T and e_y must be carried from hit to hit "
     "in the new state (state.sum_eT + e_T), not restarted from this hit's error"),
    (_sum_without_current, "the sums leave out this hit's error; the course's Eqs. 17-18 sum over j <= k, so add "
                           "e_T(k) and e_y(k) before using the sums"),
    (_changed(t_des_height=lambda p: "Yref"),
     "Eq. 16 prints Y_ref, but the course (like Eqs. 11, 14 and 15) uses Y_pref, so that T_des stays "
     "put while the height loop moves Y_ref (docs/paper-notes.md, item 7): pass params.Ypref"),
    (_feedback_at_first_hit, "no feedback on the first hit (state.k == 0): its 'interval' is the fall from the "
                             "release, not a bounce, so e_T = e_y = 0 and the sums stay 0"),
    (_changed(gain_units=lambda p: "plate"),
     "the gains' units: add Kp e_T + Ki sum e_T to the crank-speed target [rad/s] and "
     "Kpy e_y + Kiy sum e_y to the crank-angle target [rad], not to the plate's speed and height"),
)

#: (field, where it comes from): checked in this order, so the first difference points at its step
_FIELDS = (
    ("V_bf", "step 1: V_bf(k) = v_out - g T(k), with v_out from the measured interval T(k) = t(k) - t(k-1) and "
             "the two hit heights"),
    ("V_ba", "step 2: Eq. 12 with the nominal e and m/M = params.mass_ratio (Eq. 13 when it is 0)"),
    ("T_ref", "step 3: Eq. 19, the later root, for the ball launched at V_ba from Y_p(k) coming down to Y_pref"),
    ("V_bf_next", "step 3: V_bf(k+1) = V_ba - g T_ref"),
    ("e_T", "step 4: e_T(k) = T_des - T(k), T_des of Eq. 16 at Y_pref (0 on the first hit)"),
    ("e_y", "step 4: e_y(k) = Y_pref - Y_p(k) (0 on the first hit)"),
    ("Y_ref", "step 5: Eq. 21 in crank units: theta_ref = theta(Y_pref) + Kpy e_y + Kiy sum e_y, kept inside "
              "params.theta_refs[1:], and Y_ref the plate's displacement at theta_ref"),
    ("Vm_ref", "step 6: Eq. 20 in crank units: V_ff / (dY/dtheta at theta_ref) + Kp e_T + Ki sum e_T"),
    ("V_ref", "step 6: V_ref = Vm_ref dY/dtheta at theta_ref"),
    ("M_ref", "step 7: M_ref = choose_revolution(theta_ref, theta, omega, Vm_ref, T_ref)"),
    ("t_hit", "t_hit = t(k) + T_ref"),
)
_REQUIRED = ("t_hit", "T_ref", "Y_ref", "V_ref", "M_ref", "Vm_ref")
_STATE = ("k", "t_last", "y_last", "sum_eT", "sum_ey")


def _close(a, b) -> bool:
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    except (TypeError, ValueError, OverflowError):
        return False


def _same_step(got, want) -> bool:
    """Two Controller 1 outputs agree on the targets the simulator uses and on the new state."""
    try:
        tg, st = got
        wt, ws = want
        return (all(_close(getattr(tg, f), getattr(wt, f)) for f in _REQUIRED)
                and all(_close(getattr(st, f), getattr(ws, f)) for f in _STATE))
    except (TypeError, ValueError, AttributeError):
        return False


def _describe(state, meas, params) -> str:
    first = " (the first hit)" if state.k == 0 else ""
    return (f"hit k = {state.k}{first}: t = {meas.t:.4f} s, Y_p = {meas.Y * 1e3:.2f} mm, V_Lf = {meas.plate_speed:.3f} "
            f"m/s, Hr = {meas.Hr:g} m, nominal e = {params.e:g}, m/M = {params.mass_ratio:g}, gains "
            f"{params.Kp:g}/{params.Ki:g}/{params.Kpy:g}/{params.Kiy:g}")


def _first_difference(got, want) -> str:
    try:
        tg, st = got
    except (TypeError, ValueError):
        return "return a pair (targets, new_state): a Targets and a Controller1State"
    missing = [f for f in _REQUIRED if not hasattr(tg, f)] + [f for f in _STATE if not hasattr(st, f)]
    if missing:
        return f"your targets or state lack {', '.join(missing)}: return (Targets(...), Controller1State(...))"
    wt, ws = want
    for name, where in _FIELDS:
        if hasattr(tg, name) and not _close(getattr(tg, name), getattr(wt, name)):
            return f"{name} = {getattr(tg, name)!r}, expected {getattr(wt, name):.9g}. Look at {where}"
    for name in _STATE:
        if not _close(getattr(st, name), getattr(ws, name)):
            return (f"the new state's {name} = {getattr(st, name)!r}, expected {getattr(ws, name):.9g}: the new "
                    "state holds k + 1, t(k), Y_p(k) and the sums including this hit's errors")
    return "the targets differ"


@exercise("6.6", "my_controller1", slips=_C1_SLIPS)
def ex6_controller1(fn) -> CheckResult:
    """Exercise 6.6: the student's Controller 1, ``fn(state, meas, params) -> (targets, new_state)``, made of
    the five steps, against the library's (crank units, the course's options) on twelve hits of three runs
    the chapter never shows and one made-up hit (a light, fast plate)."""
    cases = _controller1_cases()
    failure = _walk(fn, cases, next_targets, _same_step, name="my_controller1", show=lambda c: _describe(*c),
                    slips=_C1_SLIPS, exercise_hint=_first_difference, probe=cases[-1])
    return verdict(failure and failure + _steps_pending("6.6"),
                   f"your Controller 1 gives the course's targets and state on {len(cases)} hits you had "
                   "not seen (other Hr, noise, e errors either way, Eq. 12, first hits).")


# ----- the time loop's characteristic polynomial (Section 6.6) ------------------------------------------
def _one_bounce(gT, Kp, Ki):
    """The old model: a correction shows in the very next interval, e(k+1) = -g_T (Kp e(k) + Ki sum)."""
    return [1.0, gT * (Kp + Ki) - 1.0, -gT * Kp]


_POLY_SLIPS = (
    (_one_bounce, "this is the loop with one bounce of delay; a correction made at hit k changes the plate at "
                  "hit k+1 and so the interval T(k+2): e_T(k+2) = -g_T (Kp e_T(k) + Ki sum_{j<=k} e_T(j))"),
    (lambda gT, Kp, Ki: [1.0, -1.0, -gT * (Kp + Ki), gT * Kp],
     "the sign of the feedback: a positive e_T (the ball came back too early) raises the hit speed, which "
     "lengthens the next interval and so lowers e_T: e_T(k+2) = -g_T (...)"),
    (lambda gT, Kp, Ki: [1.0, -1.0, gT * Kp, gT * (Ki - Kp)],
     "the sum includes the current error (j <= k): differencing gives z^3 - z^2 + g_T (Kp + Ki) z - g_T Kp"),
    (lambda gT, Kp, Ki: [1.0, -1.0, 0.0, gT * (Kp + Ki), -gT * Kp],
     "one bounce too many: the correction at hit k shows in T(k+2), not T(k+3)"),
)


@cache
def _poly_cases() -> dict:
    """(g_T, Kp, Ki) -> the library's time-loop coefficients, for setups the chapter does not use."""
    out = {}
    for Kp, Ki, e_real, units in ((17.0, 8.0, 0.6, "crank"), (30.0, 3.0, 0.63, "plate"), (5.0, 40.0, 0.7, "crank"),
                                  (60.0, 0.0, 0.63, "crank"), (2.0, 1.5, 0.66, "plate")):
        setup = LoopSetup(e_real=e_real, c1=Controller1Params(Kp=Kp, Ki=Ki, gain_units=units))
        out[(loop_gains(setup).time, Kp, Ki)] = loop_polynomials(setup)[0]
    return out


def _normalised(coeffs):
    """Coefficients divided by the leading one, with trailing zeros (factors z) and leading zeros dropped."""
    c = np.trim_zeros(np.trim_zeros(np.asarray(coeffs, dtype=float), "f"), "b")
    if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)):
        raise ValueError("not a flat list of finite coefficients")
    return c / c[0]


# Exercise 6.7: fn(g_T, Kp, Ki) -> the time loop's characteristic polynomial, highest power first
ex6_time_loop_polynomial = compared(
    "6.7", "my_time_loop", lambda: [dict(zip(("g_T", "Kp", "Ki"), k, strict=True)) for k in _poly_cases()],
    lambda gT, Kp, Ki: _poly_cases()[(gT, Kp, Ki)], slips=_POLY_SLIPS, convert=_normalised,
    what="the coefficients (highest power first, divided by the leading one)",
    right="your polynomial matches the bounce map's time loop for {n} gain settings you had not seen.")


# ----- end-of-chapter exercise ----------------------------------------------------------------------------
@exercise("6.8", "the loop gain")
def ex6_time_loop_gain(units, answer) -> CheckResult:
    """Exercise 6.8: the per-bounce gain of the proportional time loop, Kp = 30, e = 0.63 (real)."""
    k = Linkage()
    dY = float(k.dheight(k.theta_from_displacement(k.stroke / 2)))
    base = 30.0 * 2 * (1 + 0.63) / G
    if not isinstance(units, str) or units not in ("crank", "plate"):
        return CheckResult(False, "units must be 'crank' or 'plate'")
    expected = base * dY if units == "crank" else base
    return close_to(answer, expected, rel=2e-3, what=f"the loop gain ({units} units)",
                    hint="(tolerance rel 2e-3) Chain: e_T -> speed target -> plate speed (dY/dtheta at Y_pref in "
                         "crank units, 1 in plate units) -> launch speed (1 + e) -> interval (2/g); a value near "
                         "half of yours forgets that the interval is the rise and the fall (2/g).")
