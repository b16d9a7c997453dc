"""Exercise checks of Chapter 9 (the capstone): the plate from your Eq. 1 (9.1), and your whole run
against the library's ("9.run"), naming the first of your parts that differs on the library's states."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...ball.flight import flight
from ...ball.hits import next_hit
from ...ball.impact import impact
from ...control.controller1 import Controller1State, Measurement, next_targets
from ...machine.linkage import Linkage, plate_state
from ...machine.motor import propagate_crank
from ...sim.stages import plate_at
from ._base import CheckResult, compared, exercise

_LK = Linkage()
_RNG = np.random.default_rng(20050709)
#: (theta [rad], omega [rad/s]) the chapter never uses: several revolutions, both senses.
_PLATE_CASES = tuple({"theta": float(th), "omega": float(om)}
                     for th, om in zip(_RNG.uniform(-7.0, 19.0, 12), _RNG.uniform(-25.0, 25.0, 12), strict=True))


def _plate(theta, omega):
    y, v = plate_state(theta, omega, *_LK.dims)
    return y - _LK.y_min, v


def _slip_difference(theta, omega):
    h = 1e-6
    d = (_plate(theta + h, 0.0)[0] - _plate(theta, 0.0)[0]) / h
    return _plate(theta, omega)[0], d * omega


_PLATE_SLIPS = (
    (lambda th, om: (plate_state(th, om, *_LK.dims)[0], _plate(th, om)[1]),
     "that is Eq. 1 itself, the height above the motor shaft: Y is measured from the stroke's "
     "lowest point, so subtract y_min = sqrt((L2 - L1)^2 - L^2)"),
    (lambda th, om: (_plate(th, om)[0], _plate(th, 1.0)[1]),
     "that speed is dY/dtheta, per radian: the plate's speed is dY/dtheta times omega"),
    (lambda th, om: (plate_state(th, om, *_LK.dims)[0] - _LK.y_max, _plate(th, om)[1]),
     "Y is measured from the lowest point of the stroke, not from its top"),
    (_slip_difference, "a finite difference is off by about 1e-6 here, and the closed loop grows that: "
                       "differentiate Eq. 1 by the chain rule"),
)


# Exercise 9.1: fn(theta, omega) -> (Y, V), the plate above the stroke's lowest point and its speed (Eq. 1)
ex9_plate = compared("9.1", "my_plate", _PLATE_CASES, _plate, slips=_PLATE_SLIPS, rel=1e-10, abs_=1e-12, what="(Y, V)",
                     right="Y and V match the linkage's on {n} crank states you had not seen (to 1e-10): your Eq. 1 "
                           "now moves the plate.")


# ----- the whole run --------------------------------------------------------------------------
_TOL_T, _TOL_Y, _TOL_V = 1e-9, 1e-9, 1e-8


def _first_departure(mine, ref):
    """(index, what) of the first hit of ``mine`` whose time, height or launch speed departs from
    ``ref``'s, or None."""
    a, b = mine.collisions, ref.collisions
    for i in range(min(len(a), len(b))):
        for what, col, tol, unit in (("time", "time", _TOL_T, "s"), ("height", "hit_height", _TOL_Y, "m"),
                                     ("launch speed", "ball_speed_after", _TOL_V, "m/s")):
            x, y = float(getattr(a, col)[i]), float(getattr(b, col)[i])
            if not abs(x - y) <= tol:
                return i, f"hit {i + 1}: its {what} is {x:.10g} {unit}, the library's {y:.10g} {unit}"
    if len(a) != len(b):
        i = min(len(a), len(b))
        return i, (f"your run has {len(a)} hits ({mine.describe()}), the library's {len(b)}: hit {i + 1} "
                   + ("is missing" if len(a) < len(b) else "is one too many"))
    return None


def _differs(got, want, tol) -> bool:
    try:
        g = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return True
    w = np.asarray(want, dtype=float)
    return g.shape != w.shape or not np.allclose(g, w, rtol=tol, atol=tol)


def _ask(fn, *args):
    """The part's answer, or the message of what went wrong."""
    try:
        return fn(*args), None
    except Exception as exc:  # noqa: BLE001 - the student's code may fail in any way
        return None, f"raised {type(exc).__name__}: {exc}"[:200]


def _said(fn, args, want, tol):
    """What the part did (``raised ...``, ``gives ...``) when its answer is not ``want``, else None."""
    got, err = _ask(fn, *args)
    return err or (f"gives {got!r}" if got is None or _differs(got, want, tol) else None)


def _c2_detail(ref, c2, targets, k, j):
    """How the student's Controller 2 departs from the library's inputs before hit ``j + 1``, or None."""
    s, ts = ref.setup, ref.setup.motor.ts
    k0, x0 = targets
    gen = c2(k0 * ts, np.array([ref.crank_angle[k0], ref.crank_speed[k0]]), *x0, N=s.N,
             a_model=float(s.a_model or s.motor.a), ts=ts)
    for m in range(k0, k + 1):
        want = float(ref.u[m])
        x = np.array([ref.crank_angle[m], ref.crank_speed[m]])
        try:
            u = next(gen) if m == k0 else gen.send(x)
        except StopIteration:
            u = 0.0
        except Exception as exc:  # noqa: BLE001
            return f"at t = {m * ts:.3f} s it raised {type(exc).__name__}: {exc}"[:300]
        if _differs(u, want, 1e-9):
            return (f"at t = {m * ts:.3f} s (before hit {j + 1}), from the measured state "
                    f"({x[0]:.6g} rad, {x[1]:.6g} rad/s), it gives {u!r} V; the "
                    f"library's Controller 2 gives {want:.10g} V")
    return None


def _c1_detail(c1, state, meas, params, tg, new_state, j):
    """How the student's Controller 1 departs from the paper's after hit ``j + 1``, or None."""
    got, err = _ask(c1, state, meas, params)
    try:
        mine = [float(getattr(got[0], n)) for n in ("t_hit", "M_ref", "Vm_ref")]
    except Exception:  # noqa: BLE001 - not (Targets, state)
        mine = None
    want = [float(tg.t_hit), float(tg.M_ref), float(tg.Vm_ref)]
    if err or mine is None or _differs(mine, want, 1e-9):
        return (f"after hit {j + 1} it {err or f'gives (t_hit, M_ref, Vm_ref) = {mine}'}; "
                f"Controller 1 of the paper gives {[round(w, 9) for w in want]}")
    fields = [f.name for f in dataclasses.fields(Controller1State)]
    try:
        kept = [float(getattr(got[1], n)) for n in fields]
    except Exception:  # noqa: BLE001 - not a Controller1State
        kept = None
    right = [float(getattr(new_state, n)) for n in fields]
    if kept is None or _differs(kept, right, 1e-9):
        return (f"after hit {j + 1} the state it keeps for the next hit, "
                f"({', '.join(fields)}) = {kept}, should be {[round(w, 9) for w in right]}")
    return None


def _next_hit_detail(nh, s, t0, j, hv, crank):
    """What the student's ``next_hit`` gets wrong in the sample from ``t0`` of hit ``j`` (or None)."""
    a, alpha, lk, ts = s.motor.a, s.motor.alpha, s.linkage, s.motor.ts

    def gap(t):
        h, v = flight(hv[0], hv[1], t - hv[2], s.ball.g)
        y, w = plate_at(*crank, t - t0, a, alpha, lk.dims, lk.y_min)
        return h - y, v - w
    lo = max(t0, hv[2] + 1e-9)
    want = next_hit(gap, lo, t0 + ts, s.xtol)
    said = _said(nh, (gap, lo, t0 + ts), want, _TOL_T)
    return said and f"in the sample [{lo:.6f}, {t0 + ts:.6f}] s of hit {j + 1} it {said}; the hit is at {want!r} s"


def _impact_detail(im, s, c, j):
    """What the student's ``impact`` gets wrong at hit ``j`` (or None)."""
    args = (float(c.plate_speed[j]), float(c.ball_speed_before[j]), s.e_real, s.mass_ratio_real)
    want = impact(*args)
    said = _said(im, args, want, 1e-10)
    return said and (f"at hit {j + 1} (V_Lf = {args[0]:.6g} m/s, V_bf = {args[1]:.6g} m/s, e = {args[2]:g}) it "
                     f"{said}; Eq. 13 gives {want:.10g} m/s")


def _culprit(ref, machine: dict, plate):
    """The first part that differs on the library's run ``ref``: (hit index, part, what it gave)."""
    s, c = ref.setup, ref.collisions
    a, alpha = s.motor.a, s.motor.alpha
    c1, c2 = machine.get("controller1"), machine.get("controller2")
    fl, im, nh = machine.get("flight"), machine.get("impact"), machine.get("next_hit")
    state = Controller1State.at_release(0.0, float(s.release_height))
    targets = None
    for j in range(len(c)):
        tc = float(c.time[j])
        k = int(np.searchsorted(ref.t, tc, side="right")) - 1
        th_k, om_k, u_k = float(ref.crank_angle[k]), float(ref.crank_speed[k]), float(ref.u[k])
        # the inputs from the last targets to this hit
        if targets is not None and c2 is not None and (detail := _c2_detail(ref, c2, targets, k, j)):
            return j, "controller2", detail
        thc, omc = propagate_crank(th_k, om_k, u_k, tc - ref.t[k], a, alpha)
        want = (float(c.hit_height[j]), float(c.plate_speed[j]))
        if plate is not None and (said := _said(plate, (thc, omc), want, 1e-10)):
            return j, "plate", (f"at hit {j + 1} (theta = {thc:.6g} rad, omega = {omc:.6g} rad/s) it {said}; "
                                f"the linkage gives ({want[0]:.10g} m, {want[1]:.10g} m/s)")
        t_prev, h_prev, v_prev = ((0.0, float(s.release_height), 0.0) if j == 0 else
                                  (float(c.time[j - 1]), float(c.hit_height[j - 1]), float(c.ball_speed_after[j - 1])))
        want = (float(c.hit_height[j]), float(c.ball_speed_before[j]))
        if fl is not None and (said := _said(fl, (h_prev, v_prev, tc - t_prev), want, 1e-10)):
            return j, "flight", (f"on the flight to hit {j + 1} (h0 = {h_prev:.6g} m, v0 = {v_prev:.6g} m/s, "
                                 f"t = {tc - t_prev:.6g} s) it {said}; the exact flight "
                                 f"({want[0]:.10g} m, {want[1]:.10g} m/s)")
        if nh is not None and (detail := _next_hit_detail(nh, s, float(ref.t[k]), j, (h_prev, v_prev, t_prev),
                                                          (th_k, om_k, u_k))):
            return j, "next_hit", detail
        if im is not None and (detail := _impact_detail(im, s, c, j)):
            return j, "impact", detail
        if s.controller != "controller1" or math.isnan(float(c.Y_ref[j])):
            break
        meas = Measurement(float(c.measured_time[j]), float(c.hit_height[j]), float(c.plate_speed[j]), thc, omc,
                           float(c.Hr[j]))
        tg, new_state = next_targets(state, meas, s.c1)
        if c1 is not None and (detail := _c1_detail(c1, state, meas, s.c1, tg, new_state, j)):
            return j, "controller1", detail
        state, targets = new_state, (k + 1, (float(tg.M_ref), float(tg.Vm_ref), float(tg.t_hit)))
    return None


@exercise("9.run", None)
def lifter_run(mine, reference, machine: dict, plate=None, names: dict | None = None) -> CheckResult:
    """The whole run: your machine's hits against the library's, to 1e-9 s, 1e-9 m and 1e-8 m/s."""
    if not all(hasattr(r, "collisions") for r in (mine, reference)):
        return CheckResult(False, "give the two runs simulate returned: yours, then the library's")
    names = names or {}
    dep = _first_departure(mine, reference)
    n = len(reference.collisions)
    if dep is None:
        worst = float(np.max(np.abs(mine.collisions.time - reference.collisions.time))) if n else 0.0
        return CheckResult(True, f"your lifter's {n} hits are the library's: the largest difference in their times "
                                 f"is {worst:.1e} s (at most 1e-9 s).")
    i, what = dep
    found = _culprit(reference, machine, plate)
    if found is None:
        return CheckResult(False, f"{what}, yet each of your parts agrees with the library's on its run: the parts "
                                  "differ in how they work together (a changed setup?).")
    j, part, detail = found
    fn_name, exercise = names.get(part, (part, ""))
    ex = f" (Exercise {exercise})" if exercise else ""
    return CheckResult(False, f"{what}. The first part that differs, run on the library's states: your "
                              f"`{fn_name}`{ex}: {detail}.")
