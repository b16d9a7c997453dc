"""Chapters 7 and 8: the checks of the student's bounce map, Jacobian, loop eigenvalues, time loop, settle
measure and success-map reading (each accepts a right answer and one written differently, names
the plausible slips, calls a function returning None at most twice), and the guards that used to
be asserts in the chapters' cells, read from the chapters' runs."""

from __future__ import annotations

import re
from dataclasses import replace

import control
import numpy as np
import pytest
from instructor_support import NOTEBOOKS
from scipy.optimize import brentq, fsolve, root

from lifter_lib import stability as st
from lifter_lib.ball import G, flight, impact
from lifter_lib.ball.hits import next_hit
from lifter_lib.control.controller1 import Controller1State, Measurement, next_targets
from lifter_lib.course import checks
from lifter_lib.course.checks import _ch07, _ch08, _student
from lifter_lib.course.checks._ch07 import (
    ex7_bounce_map,
    ex7_jacobian,
    ex7_loop_eigenvalues,
    ex7_period1_hits,
    ex7_time_loop,
)
from lifter_lib.course.checks._ch08 import ex8_settle_bounces
from lifter_lib.stability.bounce_map import bounce_map, ideal_crank


def jacobian(f, x, h=1e-6):
    x = np.asarray(x, dtype=float)
    cols = []
    for j in range(x.size):
        s = h * max(1.0, abs(x[j]))
        step = np.zeros_like(x)
        step[j] = s
        cols.append((np.asarray(f(x + step)) - np.asarray(f(x - step))) / (2 * s))
    return np.column_stack(cols)


def jacobian_rows(f, x, h=1e-6):
    """Written differently: an absolute step, filled into an empty matrix row by row."""
    x = np.asarray(x, dtype=float)
    n = np.asarray(f(x)).size
    J = np.empty((n, x.size))
    for j in range(x.size):
        e = np.eye(x.size)[j] * h
        fp, fm = np.asarray(f(x + e)), np.asarray(f(x - e))
        for i in range(n):
            J[i, j] = (fp[i] - fm[i]) / (2 * h)
    return J


def my_bounce_map(x, setup):
    p = setup.c1
    lk, g = p.linkage, p.g
    th, om, vbf, T, sum_eT, sum_ey = (float(v) for v in x)
    Y = float(lk.displacement(th))
    v_plate = float(lk.dheight(th)) * om
    state = Controller1State(k=2, t_last=0.0, y_last=Y + 0.5 * g * T**2 - (vbf + g * T) * T, sum_eT=sum_eT, sum_ey=sum_ey)
    targets, new = next_targets(state, Measurement(T, Y, v_plate, th, om, setup.Hr), p)
    v_out = impact(v_plate, vbf, setup.e_real)
    crank = ideal_crank(th, om, targets, setup.coast_alpha)

    def gap(tau):
        th_c, om_c = crank(tau)
        h, v = flight(Y, v_out, tau, g)
        return h - float(lk.displacement(th_c)), v - float(lk.dheight(th_c)) * om_c

    t = v_out / g
    while (tau := next_hit(gap, t, t + 0.0025, 1e-15)) is None:
        t += 0.0025
    th_c, om_c = crank(tau)
    th_c = float(lk.theta_from_displacement(np.clip(lk.displacement(th_c), 0.0, lk.stroke)))
    return np.array([th_c, om_c, v_out - g * tau, tau, new.sum_eT, new.sum_ey])


def bounce_map_other(x, setup):
    """Written differently: the hit by brentq on the height gap alone (scanned in 5 ms steps from the
    apex), the angle brought back to the rising branch by whole turns, a list returned."""
    p = setup.c1
    lk, g = p.linkage, p.g
    th, om, vbf, T, s1, s2 = x
    Y = lk.displacement(th)
    vp = lk.dheight(th) * om
    meas = Measurement(t=T, Y=Y, plate_speed=vp, theta=th, omega=om, Hr=setup.Hr)
    st1 = Controller1State(k=2, t_last=0.0, y_last=Y - vbf * T - 0.5 * g * T**2, sum_eT=s1, sum_ey=s2)
    tg, new = next_targets(st1, meas, p)
    vb = (1 + setup.e_real) * vp - setup.e_real * vbf
    crank = ideal_crank(th, om, tg, setup.coast_alpha)
    h = lambda t: Y + vb * t - 0.5 * g * t * t - lk.displacement(crank(t)[0])  # noqa: E731
    a = vb / g
    while h(a + 0.005) > 0:
        a += 0.005
    tau = brentq(h, a, a + 0.005, xtol=1e-15)
    th1, om1 = crank(tau)
    lo = lk.theta_bottom
    th1 = lo + (th1 - lo) % (2 * np.pi)
    return [th1, om1, vb - g * tau, tau, new.sum_eT, new.sum_ey]


def loop_eigenvalues(setup):
    f = lambda x: bounce_map(x, setup)  # noqa: E731
    x = fsolve(lambda x: f(x) - x, st.orbit_guess(setup), xtol=1e-12)
    lam = np.linalg.eigvals(jacobian(f, x))
    return lam[np.argsort(-np.abs(lam))]


def loop_eigenvalues_other(setup):
    """Written differently: iterate the map, polish with scipy's root, eigenvalues unsorted."""
    x = st.orbit_guess(setup)
    for _ in range(10):
        x = bounce_map(x, setup)
    x = root(lambda z: bounce_map(z, setup) - z, x, tol=1e-13).x
    return np.linalg.eig(jacobian_rows(lambda z: bounce_map(z, setup), x, 1e-7))[0]


def time_loop(gT, Kp, Ki, dt):
    return control.tf([gT * (Kp + Ki), -gT * Kp], [1.0, -1.0, 0.0, 0.0], dt)


def time_loop_other(gT, Kp, Ki, dt):
    z = control.tf([1.0, 0.0], [1.0], dt)
    return gT * ((Kp + Ki) * z - Kp) / (z**2 * (z - 1))


def period1_hits(omega, e, lk):
    K = (1 - e) / (1 + e) * G * np.pi
    th = np.linspace(lk.theta_bottom, lk.theta_top, 20001)
    f = lk.dheight(th) * omega**2 - K
    i = np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]
    return th[i] - f[i] * (th[i + 1] - th[i]) / (f[i + 1] - f[i])


def settle_bounces(apex, Hr, tol):
    apex = np.asarray(apex, dtype=float)
    outside = np.nonzero(np.abs(apex - Hr) > tol)[0]
    if outside.size == 0:
        return 0
    if outside[-1] >= apex.size - 3:
        return np.nan
    return int(outside[-1] + 1)


def settle_bounces_loop(apex, Hr, tol):
    """Written differently: walk back from the end."""
    n = len(apex)
    k = n
    while k > 0 and abs(apex[k - 1] - Hr) <= tol:
        k -= 1
    if k == 0:
        return 0.0
    return float("nan") if k > n - 3 else float(k)


RIGHT = [
    (ex7_period1_hits, period1_hits, lambda w, e, lk: period1_hits(w, e, lk)[::-1]),
    (ex7_bounce_map, my_bounce_map, bounce_map_other),
    (ex7_jacobian, jacobian, jacobian_rows),
    (ex7_loop_eigenvalues, loop_eigenvalues, loop_eigenvalues_other),
    (ex7_time_loop, time_loop, time_loop_other),
    (ex8_settle_bounces, settle_bounces, settle_bounces_loop),
]


@pytest.mark.parametrize(("check", "right", "other"), RIGHT, ids=lambda v: getattr(v, "__name__", ""))
def test_each_check_accepts_the_solution_and_one_written_differently(check, right, other):
    assert check(right), check(right).message
    assert check(other), check(other).message


@pytest.mark.parametrize("check", [r[0] for r in RIGHT], ids=lambda v: v.__name__)
def test_a_function_returning_none_is_called_at_most_twice(check):
    calls = []

    def none(*args):
        calls.append(args)

    res = check(none)
    assert not res and "None" in res.message and len(calls) <= 2


def _with(fix):
    """my_bounce_map with one slip: ``fix(x, setup, right)`` -> the wrong next state."""
    return lambda x, setup: fix(x, setup, my_bounce_map(x, setup))


@pytest.mark.parametrize(("wrong", "words"), [
    (lambda x, s: my_bounce_map(x, replace(s, e_real=s.c1.e)), "nominal e"),
    (_with(lambda x, s, y: np.r_[y[:4], x[4:]]), "sums are not updated"),
    (_with(lambda x, s, y: y[[0, 1, 3, 2, 4, 5]]), "V_bf and T are swapped"),
    (_with(lambda x, s, y: np.r_[y[0] + 4 * np.pi, y[1:]]), "whole turns off"),
])
def test_bounce_map_check_names_the_slips(wrong, words):
    res = checks.check("7.3", wrong)
    assert not res and words in res.message and "tolerance" in res.message
    assert _student.STATUS["7.3"][0] is False


@pytest.mark.parametrize(("wrong", "words"), [
    (lambda f, x, h=1e-6: jacobian(f, x, h).T, "rows and columns are swapped"),
    (lambda f, x, h=1e-6: 2 * jacobian(f, x, h), "divide by 2 h"),
])
def test_jacobian_check_names_the_slips(wrong, words):
    res = checks.check("7.4", wrong)
    assert not res and words in res.message and "tolerance" in res.message


def test_loop_eigenvalue_check_names_the_slips():
    at_guess = checks.check("7.5",
        lambda s: np.linalg.eigvals(jacobian(lambda x: bounce_map(x, s), st.orbit_guess(s))))
    assert not at_guess and "starting guess" in at_guess.message

    def residual(s):
        F = lambda x: bounce_map(x, s) - x  # noqa: E731
        return np.linalg.eigvals(jacobian(F, fsolve(F, st.orbit_guess(s), xtol=1e-12)))

    res = checks.check("7.5", residual)
    assert not res and "1 too small" in res.message
    assert "LoopSetup(Hr=0.32" in res.message  # the case in one short line


@pytest.mark.parametrize(("wrong", "words"), [
    (lambda gT, Kp, Ki, dt: control.tf([gT * (Kp + Ki), gT * Kp], [1, -1, 0, 0], dt), "the sign of Kp"),
    (lambda gT, Kp, Ki, dt: control.tf([gT * (Kp + Ki), -gT * Ki], [1, -1, 0, 0], dt), "swapped"),
    (lambda gT, Kp, Ki, dt: control.tf([gT * (Kp + Ki), -gT * Kp], [1, -1, 0], dt), "delay is missing"),
    (lambda gT, Kp, Ki, dt: control.tf([gT * (Kp + Ki), -gT * Kp], [1, -1, 0, 0]), "discrete"),
    (lambda gT, Kp, Ki, dt: [gT * (Kp + Ki), -gT * Kp], "transfer function"),
    (lambda gT, Kp, Ki, dt: 1 / 0, "raised ZeroDivisionError"),
])
def test_time_loop_check_names_the_slips(wrong, words):
    res = checks.check("7.6", wrong)
    assert not res and words in res.message


def test_period1_check_names_slips_even_when_the_count_differs():
    res = checks.check("7.1", _ch07._SLIPS[0][0])
    assert not res and "upside down" in res.message
    assert "degrees" in checks.check("7.1", lambda w, e, lk: np.degrees(period1_hits(w, e, lk))).message
    assert "raised TypeError" in checks.check("7.1", lambda w, e: 0).message


def test_settle_check_names_the_wrong_end_and_the_missing_nan():
    def wrong_end(apex, Hr, tol):
        out = np.nonzero(np.abs(np.asarray(apex)[::-1] - Hr) > tol)[0]
        return 0 if out.size == 0 else int(out[0] + 1)

    assert "wrong end" in checks.check("8.1", wrong_end).message
    assert "return nan" in checks.check("8.1", _ch08._slip_no_nan).message
    res = checks.check("8.1", lambda a, h: 0)
    assert "raised TypeError" in res.message


def test_tolerated_e_error_check_reads_the_row_and_names_the_slips():
    grid = np.linspace(-0.12, 0.12, 7)
    below, above, bad = _ch08._tolerated(tuple(grid))
    assert below >= 0.02 and bad > below  # the paper's -0.02 is tolerated
    assert checks.check("8.2", grid, below) and checks.check("8.2", grid, -below)
    res = checks.check("8.2", grid, bad)
    assert not res and "first error that fails" in res.message and "tolerance" in res.message
    if not np.isclose(above, below):
        assert "side above nominal" in checks.check("8.2", grid, above).message
    assert "should hold 0" in checks.check("8.2", grid + 0.01, below).message


@pytest.mark.parametrize(("call", "exercise"), [
    (lambda: checks.check("7.2", 1.0), "7.2"),
    (lambda: checks.check("7.7", 0.3, st.crank_window(0.63)), "7.7"),
    (lambda: checks.check("8.2", np.linspace(-0.12, 0.12, 7), 0.3), "8.2"),
])
def test_numeric_checks_record_their_verdict_and_say_the_tolerance(call, exercise):
    res = call()
    assert not res and "tolerance" in res.message
    assert _student.STATUS[exercise][0] is False


def test_lowest_crank_speed_names_the_factor_two():
    w = st.crank_window(0.63)[0]
    assert "factor 2" in checks.check("7.2", w * np.sqrt(2)).message
    assert "default rod" in checks.check("7.7", 0.3, st.crank_window(0.63)).message


# ----- the guards of the chapters, read from their runs -------------------------------------------
def _out(run, cell_id) -> str:
    cell = next(c for c in run.nb.cells if c.get("id") == cell_id)
    return "".join(o.get("text", "") for o in cell.outputs if o.get("output_type") == "stream")


def _num(pattern, text) -> float:
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not in {text[:500]!r}"
    return float(m.group(1))


@pytest.mark.slow
def test_chapter7_run_shows_what_the_course_promises(solution_runs):
    run = solution_runs(NOTEBOOKS / "07-stability.ipynb")
    assert run.errors == []
    assert "det J - e^2 = 0" in _out(run, "cell-005") and _num(r"largest difference (\S+)", _out(run, "cell-005")) < 1e-12
    assert _num(r"differs by (\S+)\)", _out(run, "cell-007")) < 1e-12
    hits = _out(run, "cell-007d")
    assert re.findall(r"stable: (\w+)", hits) == ["False", "True"]
    ys = [float(y) for y in re.findall(r"hit at Y = +([\d.]+) mm", hits)]
    assert ys[1] > _num(r"middle of the stroke: ([\d.]+) mm", hits)
    win = _out(run, "cell-009")
    lo, hi = _num(r"for ([\d.]+) < omega", win), _num(r"< omega < ([\d.]+)", win)
    step = _num(r"grid step ([\d.]+)", win)
    assert abs(_num(r"stable from ([\d.]+)", win) - lo) <= step and abs(_num(r"to ([\d.]+) rad/s \(grid", win) - hi) <= step
    bif = _out(run, "cell-011")
    assert abs(_num(r"impact map finds  \[([\d.]+),", bif) - lo) <= 0.1
    assert abs(_num(r"impact map finds  \[[\d.]+, ([\d.]+)\]", bif) - hi) <= 0.1
    assert _num(r"lost \(resting on the plate\) at (\d+) %", bif) > 50
    periods = {float(w): int(p) for w, p in re.findall(r"([\d.]+): (-?\d+)", bif.split("simulator periods:")[1])}
    assert all(p == 1 for w, p in periods.items() if lo + 0.1 < w < hi - 0.05)
    assert all(p != 1 for w, p in periods.items() if w > hi + 0.1)
    assert _num(r"analyse_loop's eigenvalues: (\S+)", _out(run, "cell-013")) < 1e-6
    slow = _out(run, "cell-013b")
    lam1, secs = _num(r"\|lambda\| = ([\d.]+)", slow), _num(r"bounces = (\d+) s", slow)
    assert lam1 > 0.95 and secs > 8 and _num(r"is ([\d.]+) cm short", slow) > 0.5
    dec = _out(run, "cell-015")
    assert _num(r"coefficient difference (\S+)", dec) < 1e-12 and _num(r"two slowest differ by (\S+)", dec) < 0.01
    assert _num(r"distance ([\d.]+)", _out(run, "cell-015v")) < 0.01  # the slowest root, printed first
    plate = _out(run, "cell-017")
    assert float(re.search(r"\|eigenvalues\| = \[\s*([\d.]+)", plate).group(1)) > 1
    assert _num(r"\|λ\| >= 0.3: ([\d.]+)", _out(run, "cell-019")) < 0.02
    des = _out(run, "cell-021")
    assert re.search(r"paper §5  : bounces .*: never \(0.25 m\), never", des)
    n = [int(float(v)) for v in re.search(r"designed  : bounces .*: (\S+) \(0.25 m\), (\S+) \(0.4", des).groups()]
    assert max(n) <= 8
    fitted = float(re.search(r"fitted \|λ\|: \[\s*([\d.]+)", des).group(1))
    assert fitted > float(re.search(r"map \|λ\|: +\[\s*([\d.]+)", des).group(1))


@pytest.mark.slow
def test_chapter8_run_shows_what_the_course_promises(solution_runs):
    run = solution_runs(NOTEBOOKS / "08-robustness.ipynb")
    assert run.errors == []
    for hits_s, hits_b, d in re.findall(r"(\d+) hits \(batch (\d+)\), largest collision-time difference (\S+) s",
                                        _out(run, "cell-025")):
        assert hits_s == hits_b and float(d) < 1e-9
    for n, lib in re.findall(r"after (\S+) bounces \(the library counts (\S+)\)", _out(run, "cell-025d")):
        assert n == lib
    assert "the paper's -0.02 is inside it" in _out(run, "cell-027b")
    m2 = _out(run, "cell-029")
    assert _num(r"up to ([\d.]+) 1/s", m2) >= 1.0 and _num(r"weaker.*: (\d+)% of the runs lost", m2) > 50
    assert _num(r"(\d+)% kept but outside", m2) > 50
    assert _num(r"grows by (\S+) mm per ms", _out(run, "cell-031")) > 0
    t = _out(run, "cell-034a")
    assert abs(_num(r"designed gains: ([+-][\d.]+) cm at 0.25 m", t)) < 0.5
    assert _num(r"cm at 0.25 m, ([+-][\d.]+) cm at 0.4 m", t) < -1.0
    assert "lifting, errors" in t and "5 ms jitter never (designed gains: never)" in t
    assert t.count("'lost', 'lost'") == 2
    assert "window 16.07-21.07 rad/s, open-loop preset 19 rad/s" in _out(run, "cell-034c")
    lost = _out(run, "cell-038b")
    assert 8.0 < _num(r"lost at ([\d.]+) s", lost) < 10.0
