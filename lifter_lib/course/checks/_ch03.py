"""Exercise checks of Chapter 3 (paper §3.2-3.3, Eq. 9): the receding horizon.

Exercise 3.0's Controller 2 is a generator ``rh_controller(t0, x0, yT, vT, t_final, *, N=4,
a_model=1.0, ts=0.005, scheme="shrinking", dh=None, hold="mid")``: ``x = yield u`` once per sample
from ``t0``, then ``return replans`` once ``t >= t_final`` (the protocol ``simulate(controller2=...)``
accepts); the check compares it with the library's :class:`~lifter_lib.control.rhc.Controller2`.
"""

from __future__ import annotations

import functools
import inspect
from functools import cache

import numpy as np

from ...control.min_energy import coefficients
from ...control.rhc import FIG6, FIG7, Controller2, MotorRun
from ...errors import require_finite, require_int
from ...machine.motor import Motor
from . import _student
from ._base import CheckResult, exercise, number, verdict
from ._student import StudentFailure

#: Relative tolerance of :func:`ex3_controller` on angle, speed and input (relative to each one's
#: largest value in the run); re-plan instants must agree to 1e-9 s.
LOOP_RTOL = 1e-7
_EPS = 1e-9


def _library_controller(t0, x0, yT, vT, t_final, *, N=4, a_model=1.0, ts=0.005, scheme="shrinking", dh=None,
                        hold="mid"):
    """The reference: the library's Controller 2 behind the generator protocol."""
    c = Controller2(N=N, a_model=a_model, ts=ts, hold=hold, scheme=scheme, dh=dh)
    c.start(t0, x0, yT, vT, t_final)
    k, x = 0, x0
    while t0 + k * ts < t_final - _EPS:
        x = yield c.input(t0 + k * ts, x)
        k += 1
    return list(c.replans)


def _cases():
    """Settings the chapter never uses: other plants, gains, horizons, holds, a start t0 > 0, dh off the
    sample grid, a target time off the sample grid. (scheme, plant, t0, x0, yT, vT, t_final, kw)."""
    return [
        ("shrinking", Motor(a=2.0, alpha=0.7, ts=0.004), 0.0, (0.3, -1.2), 5.0, 9.0, 0.36,
         dict(N=3, a_model=1.5, hold="mid")),
        ("shrinking", Motor(a=1.0, alpha=0.5, ts=0.005), 0.35, (-1.0, 4.0), 6.0, 12.0, 0.75,
         dict(N=6, a_model=1.0, hold="mid")),                     # dh = 66.7 ms: not a whole number of samples
        ("classical", Motor(a=1.0, alpha=1.2, ts=0.005), 0.0, (0.0, 2.0), 3.0, 8.0, 0.3,
         dict(a_model=1.0, hold="start")),
        ("constant", Motor(a=1.0, alpha=0.4, ts=0.005), 0.0, (2.0, 10.0), 9.0, 14.0, 0.42,
         dict(dh=0.06, a_model=0.8, hold="mid")),
        ("shrinking", Motor(a=1.0, alpha=0.3, ts=0.005), 0.125, (1.0, 15.0), 8.0, 16.0, 0.5687,
         dict(N=4, a_model=1.0, hold="start")),                   # t_final off the sample grid (a hit's time)
    ]


def _drive(controller, plant, t0, x0, yT, vT, t_final, kw, n_max) -> MotorRun:
    """Run ``controller`` (the generator protocol) on ``plant``; :class:`StudentFailure` says what went wrong."""
    name = "rh_controller"
    if not callable(controller):
        raise StudentFailure(f"pass your function itself ({name}, without brackets), not {_student.describe(controller)}")
    gen = _student.call(functools.partial(controller, **kw, ts=plant.ts), t0, x0, yT, vT, t_final, name=name)
    if not inspect.isgenerator(gen):
        raise StudentFailure(f"{name} returned {_student.describe(gen)}: it should be a generator, a function "
                             "whose loop gives each input with `x = yield u`")

    def step(value):
        try:
            return True, (next(gen) if value is None else gen.send(value))
        except StopIteration as stop:
            return False, stop.value

    x = np.asarray(x0, dtype=float)
    xs, us = [x], []
    going, value = _student.call(step, None, name=name)
    while going:
        if len(us) >= n_max:
            gen.close()
            raise StudentFailure(f"{name} still yields inputs after {n_max} samples, at t = {t0 + n_max * plant.ts:.4g} s, "
                                 f"past t_final = {t_final:g} s: once t >= t_final it should stop (`return replans`)")
        u = float(_student.as_numbers(value, (), name=name, what=f"the input of the sample at t = "
                                                                 f"{t0 + len(us) * plant.ts:.4g} s"))
        us.append(u)
        x = plant.step(x, u)
        xs.append(x)
        going, value = _student.call(step, x.copy(), name=name)
    if value is None:
        raise StudentFailure(f"{name} stopped after {len(us)} samples but returned None: end it with "
                             "`return replans`, the list of instants at which it planned")
    try:
        replans = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise StudentFailure(f"{name} returned {_student.describe(value)} when it stopped; it should return "
                             "replans, a list of times") from None
    xs = np.array(xs)
    if not us or not replans.size:
        raise StudentFailure(f"{name} gave {len(us)} inputs and {replans.size} re-plan instants; it should yield one "
                             "input per sample from t0 until t_final and plan at least once, at t0")
    return MotorRun(t0 + np.arange(len(us) + 1) * plant.ts, xs[:, 0], xs[:, 1], np.array(us), replans,
                    (yT, vT, t_final))


def _reference(scheme, plant, t0, x0, yT, vT, t_final, kw) -> MotorRun:
    return _drive(_library_controller, plant, t0, x0, yT, vT, t_final, dict(kw, scheme=scheme), 10**6)


def _close(got: MotorRun, ref: MotorRun, rtol: float) -> bool:
    if got.u.shape != ref.u.shape or got.angle.shape != ref.angle.shape:
        return False
    same = all(np.allclose(g, r, rtol=0.0, atol=rtol * max(float(np.max(np.abs(r))), 1e-12))
               for g, r in ((got.angle, ref.angle), (got.speed, ref.speed), (got.u, ref.u)))
    return same and got.replans.shape == ref.replans.shape and np.allclose(got.replans, ref.replans, rtol=0, atol=1e-9)


def _slips(scheme, plant, t0, x0, yT, vT, t_final, kw):
    """(the run a likely mistake gives, its hint) for one case."""
    out = []
    if scheme != "classical":
        out.append((dict(kw, scheme="classical"),
                    "your controller never re-plans: at every update instant take the measured state x and call "
                    "plan again from it"))
    if scheme == "shrinking":
        out.append((dict(kw, scheme="constant", dh=(t_final - t0) / kw["N"]),
                    "each re-plan uses the full horizon t_final - t0; the shrinking horizon plans over the time "
                    "that remains, t_final - t (Fig. 5b)"))
    if scheme == "constant":
        out.append((dict(kw, scheme="shrinking", N=round((t_final - t0) / kw["dh"])),
                    "your constant-horizon plans all end at t_final; in Fig. 5a every plan has the same length "
                    "t_final - t0, so it ends at t + (t_final - t0)"))
    other = "start" if kw["hold"] != "start" else "mid"
    out.append((dict(kw, hold=other),
                "you hold the plan's value at the start of each sample; hold = 'mid' asks for its value at the "
                "middle, s + ts/2" if other == "start" else
                "hold = 'start' asks for the plan's value at the start of each sample (you used the middle)"))
    return [(_reference(k.pop("scheme", scheme), plant, t0, x0, yT, vT, t_final, k), hint) for k, hint in out]


def _instants(t: np.ndarray) -> str:
    shown = ", ".join(f"{v:.4g}" for v in t[:6])
    return f"[{shown}{', ...' if t.size > 6 else ''}] s ({t.size} in all)"


def _describe(got: MotorRun, ref: MotorRun) -> str:
    if got.u.shape != ref.u.shape:
        return (f"your controller gave {got.u.size} inputs, Controller 2 {ref.u.size} (one per sample from t0 "
                "while t < t_final)")
    if got.replans.shape != ref.replans.shape or not np.allclose(got.replans, ref.replans, atol=1e-9):
        return (f"you re-plan at t = {_instants(got.replans)}, Controller 2 at {_instants(ref.replans)} "
                "(the first sample at or after each update instant)")
    k = int(np.argmax(np.abs(got.u - ref.u) > LOOP_RTOL * max(float(np.max(np.abs(ref.u))), 1e-12)))
    t = float(ref.t[k])
    said = (f"the inputs first differ in the sample at t = {t:.4g} s: expected {ref.u[k]:.6g} V, yours is "
            f"{got.u[k]:.6g} V (tolerance {LOOP_RTOL:g} of the largest |u|). ")
    if k == 0:
        return said + "Your first plan already differs: does checks.check('2.0', plan) accept your plan?"
    if np.any(np.isclose(ref.replans, t, atol=1e-9)):
        return said + "That is a re-plan instant: evaluate each plan at the time since *its* start, from the state measured there."
    return said + "Between re-plans: check how you hold the plan over a sample, and the time since the plan's start."


def _first_failure(controller):
    cases = _cases()
    for i, (scheme, plant, t0, x0, yT, vT, t_final, kw) in enumerate(cases, 1):
        ref = _reference(scheme, plant, t0, x0, yT, vT, t_final, kw)
        where = (f"case {i} of {len(cases)} (scheme = {scheme!r}, t0 = {t0:g} s, x0 = {x0}, yT = {yT:g}, vT = {vT:g}, "
                 f"t_final = {t_final:g} s, ts = {plant.ts * 1e3:g} ms, "
                 + ", ".join(f"{k} = {v!r}" for k, v in kw.items())
                 + f"; the plant a = {plant.a:g}, alpha = {plant.alpha:g})")
        try:
            got = _drive(controller, plant, t0, x0, yT, vT, t_final, dict(kw, scheme=scheme), ref.u.size + 50)
        except StudentFailure as exc:
            return f"on {where}: {exc}."
        if _close(got, ref, LOOP_RTOL):
            continue
        hint = next((h for slip, h in _slips(scheme, plant, t0, x0, yT, vT, t_final, kw) if _close(got, slip, 1e-6)), "")
        return f"on {where}: " + (f"Likely: {hint}." if hint else _describe(got, ref))
    return None


@exercise("3.0", "rh_controller")
def ex3_controller(rh_controller) -> CheckResult:
    """Exercise 3.0: your Controller 2, the generator ``rh_controller`` (see the module docstring)."""
    with np.errstate(all="ignore"):
        failure = _first_failure(rh_controller)
    return verdict(failure, f"your controller matches the library's Controller 2 to {LOOP_RTOL:g} on {len(_cases())} "
                   "unseen settings (all three schemes, both holds, other plants and model gains, a start "
                   "after 0, a target time off the sample grid).")


# ----- exercises -----------------------------------------------------------------------------------
@exercise("3.1", "gain")
def ex3_last_gain(N, answer) -> CheckResult:
    """Exercise 3.1: change of the last plan's input slope du/dt [V/s] per 1 rad/s of measured speed
    error at the last update of Fig. 7 with division number N (a = 1, T = 0.5 s)."""
    N = require_int("N", N, lo=1, hi=10**6)
    tau = FIG7.T / N
    a = FIG7.a
    one, zero = coefficients(0.0, 1.0, 0.0, 0.0, tau, a), coefficients(0.0, 0.0, 0.0, 0.0, tau, a)
    expected, du0 = (-a * (float(one[i]) - float(zero[i])) for i in (0, 1))  # d(slope)/dv0 and du(0)/dv0
    return number("gain", answer, expected, rel=1e-6, what=f"d(du/dt)/dv0 for N = {N} [V/s per rad/s]",
                  hint="Make two plans over the last interval tau = T/N that differ only in v0 (by 1 rad/s) "
                       "and compare the slopes (u(tau) - u(0))/tau of their inputs.",
                  slips=[(-expected, "the sign: subtract the slope of the plan from v0 = 0 from that of the "
                                     "plan from v0 = 1 rad/s"),
                         (du0, "that is the change of the starting value u(0), not of the slope"),
                         (expected * FIG7.ts, "the change of the input per sample; the check wants V/s")])


@cache
def _fig7_error_percent(N: int) -> float:
    return 100.0 * abs(FIG7.shrinking(N=N).final_speed_error) / FIG7.vT


@exercise("3.2", "smallest")
def ex3_smallest_N(percent, answer) -> CheckResult:
    """Exercise 3.2: the smallest division number N for which the shrinking horizon ends Fig. 7
    within ``percent`` % of the target speed (alpha = 0.3, mid-sample hold)."""
    percent = require_finite("percent", percent)
    n_max = int(round(FIG7.T / FIG7.ts)) - 1          # dh = T/N must stay above ts
    best = next((N for N in range(1, n_max + 1) if _fig7_error_percent(N) <= percent), None)
    if best is None:
        return CheckResult(False, f"no N up to {n_max} ends within {percent} %; ask for a larger percentage")
    return number("smallest", answer, best, rel=0.0, abs_=0.5, what=f"the smallest N within {percent} %",
                  hint="Scan N = 1, 2, 3, ... with your loop and stop at the first final speed error "
                       "within the bound; the error does not fall at every step of N.")


@exercise("3.3", "ratio")
def ex3_error_ratio(alpha, answer) -> CheckResult:
    """Exercise 3.3: on Fig. 6 with the plant pole ``alpha``, the RH control's final speed error
    (N = 10) divided by the classical control's."""
    sc = FIG6.with_(alpha=require_finite("alpha", alpha))
    expected = sc.shrinking().final_speed_error / sc.open_loop().final_speed_error
    at_03 = FIG6.shrinking().final_speed_error / FIG6.open_loop().final_speed_error
    return number("ratio", answer, expected, rel=1e-6, what=f"the error ratio RH / classical at alpha = {alpha}",
                  hint="Run your loop twice on rhc.FIG6.with_(alpha=...).plant(): scheme 'shrinking' with "
                       "N = 10 and scheme 'classical'; divide the two final speed errors.",
                  slips=[(1 / expected, "the ratio upside down: the RH error divided by the classical one"),
                         (at_03, "that is the ratio at alpha = 0.3, Fig. 6's own pole")])
