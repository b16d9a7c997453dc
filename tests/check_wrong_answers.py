"""The wrong answers each exercise check must reject, beyond its own slips (tests/record_checks.py).

:data:`WRONG` maps an exercise ("3.0") to ``make(*args, **kwargs)``: given the arguments of an
accepted ``checks.check`` call, the argument tuples of wrong answers. An exercise not in it is tried
with its check's slips (``wrong_answers``, made by ``@exercise``) or, for a number, the answer off
by 10 %. Plain Python, loaded by path: the notebook's kernel runs it too.
"""

from __future__ import annotations

import numpy as np

from lifter_lib.control.min_energy import plan_input, plan_state
from lifter_lib.course.checks import _ch01, _ch07
from lifter_lib.course.checks._ch02 import _lib_c, _plan_a_not_a2, _plan_no_a_in_u, _plan_printed_c2
from lifter_lib.course.checks._ch03 import _library_controller
from lifter_lib.stability.open_loop import crank_window


# ----- Chapter 2: a plan whose function works for floats only ------------------------------------
def plan_frozen(x0, xf, T, a=1.0):
    """A plan whose function works for floats only (``float(t)``): fails on arrays of times."""
    C1, C2 = _lib_c(x0, xf, T, a)
    return lambda t: (float(plan_input(C1, C2, float(t), a)), *plan_state(x0[0], x0[1], C1, C2, float(t), a))


# ----- Chapter 3: plausible wrong controllers -----------------------------------------------------
def never_replans(t0, x0, yT, vT, t_final, *, scheme="shrinking", **kw):
    """Plans once, whatever the scheme."""
    kw.pop("dh", None), kw.pop("N", None)
    return (yield from _library_controller(t0, x0, yT, vT, t_final, scheme="classical", **kw))


def full_horizon(t0, x0, yT, vT, t_final, *, scheme="shrinking", N=4, dh=None, **kw):
    """The shrinking scheme re-plans over the full horizon (it is then the constant horizon, dh = T/N)."""
    if scheme == "shrinking":
        scheme, dh = "constant", (t_final - t0) / N
    return (yield from _library_controller(t0, x0, yT, vT, t_final, scheme=scheme, N=N, dh=dh, **kw))


def start_hold(t0, x0, yT, vT, t_final, *, hold="mid", **kw):
    """Holds the value at the start of the sample whatever ``hold`` asks."""
    return (yield from _library_controller(t0, x0, yT, vT, t_final, hold="start", **kw))


def clock_from_t0(t0, x0, yT, vT, t_final, **kw):
    """Starts its clock at 0 instead of t0: right when t0 = 0, a shorter horizon otherwise."""
    return (yield from _library_controller(0.0, x0, yT, vT, t_final - t0, **kw))


# ----- Chapter 4: a plain impact finder, and its wrong settings ------------------------------------
def finder(x, rate, *, onset=True, hold_off=0.03, level=4.0):
    """The rms of the first difference in 0.5 ms frames, a threshold ``level`` times its median, a
    hold-off, and the first sample of the burst above a fifth of its peak (or the peak itself with
    ``onset=False``)."""
    d = np.diff(np.asarray(x, float))
    hop = max(1, round(0.0005 * rate))
    n = d.size // hop
    env = np.sqrt(np.mean(d[: n * hop].reshape(n, hop) ** 2, axis=1))
    sigma = np.median(env)
    times, last = [], -np.inf
    for f in np.flatnonzero(env > level * sigma):
        if f * hop / rate - last < hold_off:
            continue
        i0 = max(0, (f - 1) * hop)
        a = np.abs(d[i0:(f + 1) * hop + round(0.002 * rate)])
        k = i0 + int(np.argmax(a > max(4 * sigma, 0.2 * a.max())) if onset else np.argmax(a))
        times.append(k / rate)
        last = times[-1]
    return np.array(times)


def _tf(num, den, *dt):
    import control

    return control.tf(num, den, *dt)


WRONG = {
    "1.1": lambda fn: [(slip,) for slip, _ in _ch01._SLIPS] + [(lambda th, L, L1, L2: 0.0 * th,)],
    "1.5": lambda omega, answer: [(omega, -answer), (omega, answer * 1.1), (omega, answer / omega)],
    "2.0": lambda plan: [(_plan_printed_c2,), (_plan_a_not_a2,), (_plan_no_a_in_u,), (plan_frozen,)],
    "3.0": lambda c: [(never_replans,), (full_horizon,), (start_hold,), (clock_from_t0,)],
    "3.2": lambda percent, answer: [(percent, answer - 1), (percent, answer + 1), (percent, 2 * answer)],
    "4.1": lambda fn: [(lambda x, r: finder(x, r, onset=False),), (lambda x, r: finder(x, r, hold_off=0.01),),
                       (lambda x, r: finder(x, r, level=40.0),)],
    "7.1": lambda fn: [(slip,) for slip, _ in _ch07._SLIPS] + [
        (lambda w, e, lk: np.array([]),), (lambda w, e, lk: np.r_[_ch07._hits(w, e, lk), _ch07._hits(w, e, lk) + 2 * np.pi],)],
    "7.6": lambda fn: [(lambda gT, Kp, Ki, dt: _tf([gT * (Kp + Ki), gT * Kp], [1, -1, 0, 0], dt),),
                       (lambda gT, Kp, Ki, dt: _tf([gT * (Kp + Ki), -gT * Kp], [1, -1, 0], dt),),
                       (lambda gT, Kp, Ki, dt: _tf([gT * (Kp + Ki), -gT * Kp], [1, -1, 0, 0]),)],
    "7.7": lambda L2, window: [(L2, tuple(crank_window(0.63))), (L2, window[0]), (L2, (window[0], window[1] * 1.05)),
                               (L2, (window[1], window[0]))],
    "8.2": lambda e_err, answer, *a, **k: [(e_err, answer + 0.05), (e_err, answer + 0.02 if answer < 0.08 else answer - 0.02),
                                           (e_err, "a lot")],
    "8.3": lambda answer: [(answer + 10.0,), (answer - 10.0,), ("fifty",)],
}
