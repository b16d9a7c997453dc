"""Chapters 5-6: the checks on the student's functions, open control on a student's parts, the
loops' delays against the bounce map, what Fig. 11 needs to reach Hr, and the new figures.

The checks are tried with the library's functions, with solutions written as a student would
write them, with their own wrong answers (their slips) and with the same slips written as
a student would make them (plain formulas, not built from the library).
"""

from __future__ import annotations

import math
import re
from dataclasses import replace

import matplotlib
import numpy as np
import pytest

from lifter_lib.ball import Ball, G, flight, impact
from lifter_lib.ball.hits import next_hit
from lifter_lib.control.controller1 import (
    Controller1State,
    Targets,
    choose_revolution,
    next_targets,
)
from lifter_lib.course import checks
from lifter_lib.course.checks._base import CheckResult
from lifter_lib.course.checks._ch05 import ex5_flight, ex5_impact, ex5_next_hit
from lifter_lib.course.checks._ch06 import ex6_controller1, ex6_time_loop_polynomial
from lifter_lib.errors import LifterError
from lifter_lib.sim import phase_peak_errors, preset, simulate
from lifter_lib.stability import LoopSetup, analyse_loop, loop_gains, loop_polynomials

matplotlib.use("Agg")


# ----- solutions as a student writes them --------------------------------------------------------------
def student_flight(h0, v0, t, g=G):
    return h0 + v0 * t - 0.5 * g * t**2, v0 - g * t


def student_impact(v_plate, v_ball, e, mass_ratio=0.0):
    r = mass_ratio
    return ((1 + e) * v_plate + (r - e) * v_ball) / (1 + r)


def _bisect(f, lo, hi, xtol=1e-12):
    while hi - lo > xtol:
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            lo = mid
        else:
            hi = mid
    return hi


def student_next_hit(gap, t0, t1):
    g0, d0 = gap(t0)
    g1, d1 = gap(t1)
    if g1 > 0:
        if not d0 < 0 < d1:
            return None
        tm = _bisect(lambda t: -gap(t)[1], t0, t1)
        if gap(tm)[0] > 0:
            return None
        t1 = tm
    if g0 <= 0:
        return t0
    return _bisect(lambda t: gap(t)[0], t0, t1)


def student_controller1(state, meas, params, *, slip=None):
    """Controller 1 as the chapter's exercise asks for it; ``slip`` makes one of the usual mistakes."""
    g, e, r, Ypref = params.g, params.e, params.mass_ratio, params.Ypref
    lk = params.linkage
    T = meas.t - state.t_last
    V_bf = (meas.Y - state.y_last + 0.5 * g * T**2) / T - g * T
    if slip == "masses swapped":  # Eq. 12 with m and M exchanged: ((1+e) m V_L + (M - m e) V_bf)/(m + M)
        V_ba = ((1 + e) * r * meas.plate_speed + (1 - r * e) * V_bf) / (1 + r)
    else:
        V_ba = ((1 + e) * meas.plate_speed + (r - e) * V_bf) / (1 + r)
    T_ref = (V_ba + math.sqrt(V_ba**2 - 2 * g * (Ypref - meas.Y))) / g
    V_bf_next = V_ba - g * T_ref
    if state.k == 0 and slip != "feedback on the first hit":
        e_T = e_y = sum_eT = sum_ey = 0.0
    else:
        y_des = meas.Y if slip == "T_des at Y_p" else Ypref
        e_T = 2 * math.sqrt(2 * g * (meas.Hr - y_des)) / g - T
        e_y = Ypref - meas.Y
        if slip == "no memory":
            sum_eT, sum_ey = e_T, e_y
        else:
            sum_eT, sum_ey = state.sum_eT + e_T, state.sum_ey + e_y
    th_pref, th_lo, th_hi = params.theta_refs
    th_ref = min(max(th_pref + params.Kpy * e_y + params.Kiy * sum_ey, th_lo), th_hi)
    Y_ref, dY = lk.displacement(th_ref), lk.dheight(th_ref)
    v_bf = abs(V_bf_next) if slip == "V_bf sign" else V_bf_next
    V_ff = (math.sqrt(2 * g * (meas.Hr - Ypref)) + e * v_bf) / (1 + e)
    Vm_ref = V_ff / dY + params.Kp * e_T + params.Ki * sum_eT
    M_ref = choose_revolution(th_ref, meas.theta, meas.omega, Vm_ref, T_ref)
    targets = Targets(meas.t + T_ref, T_ref, Y_ref, Vm_ref * dY, M_ref, Vm_ref, V_bf, V_ba, V_bf_next, e_T, e_y)
    return targets, Controller1State(state.k + 1, meas.t, meas.Y, sum_eT, sum_ey)


# ----- Chapter 5's checks --------------------------------------------------------------------------------
@pytest.mark.parametrize("check, right", [(ex5_flight, flight), (ex5_flight, student_flight),
                                          (ex5_impact, impact), (ex5_impact, student_impact),
                                          (ex5_next_hit, next_hit), (ex5_next_hit, student_next_hit)])
def test_chapter5_checks_accept_the_library_and_a_students_solution(check, right):
    assert check(right), check(right).message


@pytest.mark.parametrize("check", [ex5_flight, ex5_impact, ex5_next_hit, ex6_controller1,
                                   ex6_time_loop_polynomial])
def test_function_checks_reject_their_wrong_answers_and_non_functions(check):
    slips = check.wrong_answers(None)
    assert len(slips) >= 3
    for (slip,) in slips:
        res = check(slip)
        assert isinstance(res, CheckResult) and not res and res.message.strip()
    assert "pass your function itself" in check(3.0).message
    assert "raised ZeroDivisionError" in check(lambda *a: 1 / 0).message


def test_a_stub_stops_the_cell_instead_of_being_graded():
    def stub(*args):
        raise NotImplementedError()

    for check in (ex5_flight, ex5_impact, ex5_next_hit, ex6_controller1,
                  ex6_time_loop_polynomial):
        with pytest.raises(NotImplementedError):
            check(stub)


def test_flight_check_names_the_slips_a_student_writes():
    cases = {
        "gravity points the wrong way": lambda h0, v0, t: (h0 + v0 * t + 0.5 * G * t**2, v0 + G * t),
        "factor 1/2": lambda h0, v0, t: (h0 + v0 * t - G * t**2, v0 - G * t),
        "shape (2,)": lambda h0, v0, t: h0 + v0 * t - 0.5 * G * t**2,
    }
    for words, fn in cases.items():
        res = checks.check("5.1", fn)
        assert not res and words in res.message, res.message
    # a function that only works on floats fails on the array cases, with the error named
    res = checks.check("5.1", lambda h0, v0, t: (float(h0 + v0 * t - 0.5 * G * t**2), float(v0 - G * t)))
    assert not res and "arrays" in res.message


def test_impact_check_names_the_misprint_and_the_sign():
    def swapped(vp, vb, e, r=0.0):  # the paper's "M << m": m and M exchanged in Eq. 12, written out
        return ((1 + e) * r * vp + (1 - r * e) * vb) / (1 + r)

    def sign(vp, vb, e, r=0.0):
        return ((1 + e) * vp - (r - e) * vb) / (1 + r)

    assert "M << m" in checks.check("5.2", swapped).message
    assert "sign of the ball's term" in checks.check("5.2", sign).message
    assert "mass ratio" in checks.check("5.2", lambda vp, vb, e, r=0.0: (1 + e) * vp - e * vb).message


def test_hit_check_names_the_grazing_slips_a_student_writes():
    def ends_only(gap, t0, t1):  # a sign change between the ends, and nothing else
        if gap(t0)[0] <= 0:
            return t0
        return None if gap(t1)[0] > 0 else _bisect(lambda t: gap(t)[0], t0, t1)

    def minimum(gap, t0, t1):  # finds the grazing minimum but returns it
        g1, d0, d1 = gap(t1)[0], gap(t0)[1], gap(t1)[1]
        if g1 > 0 and d0 < 0 < d1:
            tm = _bisect(lambda t: -gap(t)[1], t0, t1)
            return tm if gap(tm)[0] <= 0 else None
        return ends_only(gap, t0, t1)

    assert "grazing" in checks.check("5.3", ends_only).message
    assert "minimum" in checks.check("5.3", minimum).message
    res = checks.check("5.3", lambda gap, t0, t1: ends_only(gap, t0, t1) if gap(t0)[0] > 0 else None)
    assert not res and "t0" in res.message


def test_the_hit_cases_hold_a_grazing_hit_a_near_miss_and_each_kind_of_sample():
    from lifter_lib.course.checks._ch05 import _hit_cases

    kinds = []
    for _, gap, t0, t1 in _hit_cases():
        t = next_hit(gap, t0, t1)
        grid = np.linspace(t0, t1, 2001)
        g = np.array([gap(s)[0] for s in grid])
        if t is None:
            kinds.append("none (dips)" if gap(t0)[1] < 0 < gap(t1)[1] else "none")
            assert g.min() > 0
        elif t == t0:
            kinds.append("below")
        else:
            kinds.append("graze" if gap(t1)[0] > 0 else "hit")
            assert abs(gap(t)[0]) < 1e-12 and np.all(g[grid < t - 1e-9] > 0)
    assert sorted(set(kinds)) == ["below", "graze", "hit", "none", "none (dips)"]
    assert kinds.count("graze") == 2


# ----- Chapter 6's checks ----------------------------------------------------------------------------------
def test_controller1_check_accepts_the_library_and_a_students_solution():
    assert checks.check("6.6", next_targets)
    assert checks.check("6.6", student_controller1)


@pytest.mark.parametrize("slip, words", [
    ("V_bf sign", "V_bf sign"),
    ("masses swapped", "M << m"),
    ("no memory", "lost their memory"),
    ("feedback on the first hit", "first hit"),
])
def test_controller1_check_names_the_slips_a_student_writes(slip, words):
    res = checks.check("6.6", lambda s, m, p: student_controller1(s, m, p, slip=slip))
    assert not res and words in res.message, res.message


def test_controller1_check_points_at_the_first_wrong_step():
    res = checks.check("6.6", lambda s, m, p: student_controller1(s, m, p, slip="T_des at Y_p"))
    assert not res and "e_T" in res.message and "step 4" in res.message, res.message
    assert "pair (targets, new_state)" in checks.check("6.6", lambda s, m, p: 42).message


def test_controller1_cases_cover_first_hits_noise_both_e_errors_and_eq12():
    from lifter_lib.course.checks._ch06 import _controller1_cases

    cases = _controller1_cases()
    assert len(cases) >= 12
    assert sum(s.k == 0 for s, _, _ in cases) >= 2
    assert {round(m.Hr, 2) for _, m, _ in cases} >= {0.32, 0.21, 0.47}
    assert any(p.mass_ratio > 0 for _, _, p in cases) and len({p.e for _, _, p in cases}) >= 3
    assert any(m.Y > p.Ypref for _, m, p in cases) and any(m.Y < p.Ypref for _, m, p in cases)


def test_time_loop_check_rejects_the_one_bounce_model():
    res = checks.check("6.7", lambda gT, Kp, Ki: [1.0, gT * (Kp + Ki) - 1.0, -gT * Kp])
    assert not res and "one bounce of delay" in res.message
    assert checks.check("6.7", lambda gT, Kp, Ki: np.array([2.0, -2.0, 2 * gT * (Kp + Ki), -2 * gT * Kp]))
    # a factor z (a root at 0) is the same loop
    assert checks.check("6.7", lambda gT, Kp, Ki: [1.0, -1.0, gT * (Kp + Ki), -gT * Kp, 0.0])


def test_the_simulator_runs_a_students_controller1_like_the_librarys():
    for name in ("fig9", "fig11"):
        mine = simulate(preset(name), controller1=student_controller1)
        lib = simulate(preset(name))
        assert len(mine.collisions) == len(lib.collisions) >= 30
        np.testing.assert_allclose(mine.collisions.time, lib.collisions.time, atol=1e-9)


# ----- open control on a student's parts ----------------------------------------------------------------
@pytest.mark.parametrize("overrides", [{}, {"crank_speed": 0.0, "release_height": 0.65, "duration": 2.0},
                                       {"crank_speed": 21.5, "duration": 12.0}])
def test_open_control_on_the_librarys_parts_is_the_librarys_run(overrides):
    s = preset("open-loop", **overrides)
    lib = simulate(s)
    for parts in ({"flight": flight, "impact": impact, "next_hit": next_hit},
                  {"flight": student_flight, "impact": student_impact, "next_hit": student_next_hit}):
        mine = simulate(s, **parts)
        n = len(mine.collisions)
        assert n >= 10 and mine.status == lib.status
        np.testing.assert_allclose(mine.collisions.time, lib.collisions.time[:n], atol=1e-9)
        np.testing.assert_allclose(mine.collisions.apex, lib.collisions.apex[:n], atol=1e-9)
        np.testing.assert_allclose(mine.plate_height, lib.plate_height[:len(mine.t)], atol=1e-12)


def test_the_simulator_refuses_parts_it_cannot_use():
    with pytest.raises(LifterError, match="must be None or a time in the interval"):
        simulate(preset("open-loop"), flight=flight, impact=impact, next_hit=lambda g, a, b: b + 1.0)
    with pytest.raises(LifterError, match="impact returned"):
        simulate(preset("open-loop"), flight=flight, impact=lambda *a: math.nan, next_hit=next_hit)
    with pytest.raises(LifterError, match="drag-free"):
        simulate(replace(preset("open-loop"), ball=Ball(drag=True)), flight=flight)
    with pytest.raises(LifterError, match="impact must be a function"):
        simulate(preset("open-loop"), impact=0.65)
    # a part that returns None or NaN is named by the simulator's door, not a TypeError from inside
    with pytest.raises(LifterError, match="flight returned None"):
        simulate(preset("open-loop"), flight=lambda h0, v0, t: None)
    with pytest.raises(LifterError, match="impact returned None"):
        simulate(preset("open-loop"), impact=lambda *a: None)
    with pytest.raises(LifterError, match="must return 2 numbers"):
        simulate(preset("open-loop"), flight=lambda h0, v0, t: h0)


def test_the_students_parts_run_the_closed_loop_too():
    parts = {"flight": student_flight, "impact": student_impact, "next_hit": student_next_hit}
    mine, lib = simulate(preset("fig11", duration=4.0), **parts), simulate(preset("fig11", duration=4.0))
    np.testing.assert_allclose(mine.collisions.time, lib.collisions.time, atol=1e-9)


# ----- the loops' delays (Chapter 6, Section 6.7) ----------------------------------------------------------
@pytest.mark.parametrize("units", ["crank", "plate"])
@pytest.mark.parametrize("Hr", [0.25, 0.4])
def test_decoupled_loop_roots_match_the_bounce_map_eigenvalues(units, Hr):
    setup = LoopSetup(Hr=Hr, e_real=0.63, c1=replace(preset("fig11").c1, gain_units=units))
    time_poly, height_poly = loop_polynomials(setup)
    gT = loop_gains(setup).time
    c1 = setup.c1
    # the time loop has two bounces of delay: z^3 - z^2 + g_T (Kp + Ki) z - g_T Kp
    np.testing.assert_allclose(time_poly, [1.0, -1.0, gT * (c1.Kp + c1.Ki), -gT * c1.Kp], rtol=1e-12)
    lam = analyse_loop(setup).eigenvalues
    roots = np.concatenate([np.roots(time_poly), np.roots(height_poly)])
    for root in roots:
        near = lam[np.argmin(np.abs(lam - root))]
        assert abs(abs(near) - abs(root)) <= max(0.05, 0.1 * abs(root)), (root, near)
    slow = roots[np.argsort(-np.abs(roots))]
    if units == "crank":  # stable: the two integrators are the slow pair, the fast time-loop pair about 0.5
        assert np.all(np.abs(lam) < 1) and abs(max(np.abs(lam)) - max(np.abs(roots))) < 5e-3
        fast = np.roots(time_poly)[np.abs(np.imag(np.roots(time_poly))) > 0]
        assert len(fast) == 2 and np.all(np.abs(np.abs(fast) - 0.5) < 0.05)
        assert abs(max(np.roots(height_poly).real) - 0.911) < 2e-3
    else:  # the root near -11 is the height loop's, and the time loop diverges with a complex pair
        assert min(np.roots(height_poly).real) < -11 and np.all(np.abs(np.roots(time_poly)) < 3.5)
        assert np.abs(np.roots(time_poly)).max() > 3 and slow[0].real < -11


def test_a_correction_at_hit_k_first_shows_in_the_interval_that_ends_at_hit_k_plus_2():
    """The delay itself, on the bounce map: a change of the time loop's correction made at hit k
    moves the crank speed at hit k+1 and the interval T(k+2), and the interval T(k+1) barely."""
    from lifter_lib.stability.bounce_map import bounce_map

    setup = LoopSetup(Hr=0.25, e_real=0.63, c1=preset("fig11").c1)
    x = analyse_loop(setup).fixed_point  # all six states (both integral gains are non-zero)
    bumped = x.copy()
    bumped[4] += 1e-3 / setup.c1.Ki  # Ki sum e_T: the crank-speed target for hit k+1 rises by 1e-3 rad/s
    a, b = bounce_map(x, setup), bounce_map(bumped, setup)
    a2, b2 = bounce_map(a, setup), bounce_map(b, setup)
    dT1, dT2 = b[3] - a[3], b2[3] - a2[3]
    assert abs(b[1] - a[1]) > 5e-4
    assert abs(dT2) > 50 * abs(dT1)
    assert dT2 == pytest.approx(loop_gains(setup).time * 1e-3, rel=0.15)


# ----- what Fig. 11 needs -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def scan():
    from lifter_lib import robustness

    return robustness.integral_gain_scale()


def test_the_integral_gain_scale_is_the_smallest_factor_that_reaches_hr(scan):
    from lifter_lib import robustness

    assert scan.factor is not None and scan.stable and scan.spectral_radius < 0.8
    i = int(np.nonzero(scan.factors == scan.factor)[0][0])
    assert scan.reached[i] and not scan.reached[:i].any()
    # the batch's phase errors are the scalar simulator's
    for j in (0, i - 1, i):
        r = simulate(robustness.scale_integral_gains(preset("fig11"), scan.factors[j]))
        np.testing.assert_allclose([e for _, _, e in phase_peak_errors(r)], scan.errors[j], atol=1e-9)
    r = simulate(scan.scaled())
    assert r.status == "lifting" and all(abs(e) <= 0.01 * h for h, _, e in phase_peak_errors(r))
    assert scan.scaled().c1.Ki == pytest.approx(3.0 * scan.factor) and scan.scaled().c1.Kp == 30.0
    assert set(scan.eigenvalues) == {0.25, 0.4}


def test_the_reproduce_row_states_its_rule_before_its_number(scan):
    from lifter_lib.report import collect_claims

    row = [c for c in collect_claims(chapter="06") if c.id == "fig11_integral_gain_scale_to_reach_hr"]
    assert len(row) == 1
    c = row[0]
    assert c.reproduced == scan.factor and c.holds is True and c.chapter == "06"
    # the rule is data, fixed before the result: the bounce map must be stable at the factor
    (rule,) = c.rules
    assert (rule.op, rule.threshold) == ("<", 1.0) and rule.value == pytest.approx(scan.spectral_radius)
    assert c.requires == (("a factor on the grid reaches Hr in every phase", True),)
    assert c.note.index("the smallest common factor") < c.note.index(f"s = {scan.factor:g}")


def test_integral_gain_scale_refuses_bad_input():
    from lifter_lib import robustness

    with pytest.raises(LifterError, match="tol"):
        robustness.integral_gain_scale(tol=0.0)
    with pytest.raises(LifterError, match="both integral gains are zero"):
        robustness.integral_gain_scale(preset("fig9"))
    with pytest.raises(LifterError, match="factor"):
        robustness.scale_integral_gains(preset("fig11"), -1.0)


# ----- the figures ----------------------------------------------------------------------------------------
def test_fig8_and_controller1_diagrams_carry_the_papers_symbols():
    import matplotlib.pyplot as plt

    from lifter_lib.plots import diagrams

    ax, ax2 = diagrams.fig8().axes
    text = " ".join(t.get_text() for t in ax.texts)
    for sym in ("Controller 1", "Controller 2", "$H_r$", "$T_{ref}(k+1)$", "$Y_{ref}(k+1)$", "$V_{ref}(k+1)$",
                "$M_{ref}(k+1)$", "$V_{mref}(k+1)$", "$T(k)$", "$Y_p(k)$", "Eq. 1", "Eq. 9"):
        assert sym in text, sym
    text = " ".join(t.get_text() for t in ax2.texts)
    for sym in ("Eq. 13", "Eq. 19", "Eq. 16", "Eq. 17", "Eq. 18", "Eq. 20", "Eq. 21", "$e_T(k)$", "$e_y(k)$",
                "$Y_{pref}$", "z^{-1}", "K_p", "K_{iy}"):
        assert sym in text, sym
    plt.close("all")


def test_sensor_record_puts_each_quantity_on_its_own_axis():
    import matplotlib.pyplot as plt

    from lifter_lib.plots.sensors import sensor_record

    top, bottom = sensor_record(simulate(preset("open-loop")), t_range=(0, 4))
    assert "[mm]" in top.get_ylabel() and "[m/s]" in bottom.get_ylabel()
    assert "/" not in top.get_ylabel().replace("m/s", "")
    plt.close("all")


def test_the_animation_is_small_and_refuses_a_bad_window():
    from lifter_lib.plots.animation import lifting_animation

    r = simulate(preset("fig11"))
    html = lifting_animation(r, 6.0, 7.0, fps=6, dpi=40)
    assert "<script" in html and len(html) < 2_000_000 and html.count("data:image/png;base64") >= 6
    with pytest.raises(LifterError, match="window"):
        lifting_animation(r, 15.0, 20.0)


# ----- what the chapters' runs show (the guards that left the teaching cells) ---------------------------------
def _out(run, cell_id) -> str:
    cell = next(c for c in run.nb.cells if c.get("id") == cell_id)
    return "".join(o.get("text", "") for o in cell.outputs if o.get("output_type") == "stream")


def _numbers(text, pattern):
    import re

    m = re.search(pattern, text)
    assert m, (pattern, text[:500])
    return [float(x) for x in m.groups()]


@pytest.mark.slow
def test_chapter5_run_shows_the_derivations_agree_and_the_students_parts_are_the_librarys(solution_runs):
    from instructor_support import NOTEBOOKS

    run = solution_runs(NOTEBOOKS / "05-ball-and-plate.ipynb")
    assert not run.errors
    for cid in ("cell-004", "ex51-sym", "cell-008", "cell-010", "ex52-sym", "cell-012"):
        text = _out(run, cid)
        assert "minus" in text and not re.search(r"minus[^:]*: (?!0\b)", text), (cid, text)
    (drop,) = _numbers(_out(run, "cell-014"), r"agree to ([0-9.e+-]+) s")
    (ol,) = _numbers(_out(run, "cell-016"), r"the same as the library's to ([0-9.e+-]+) s")
    assert drop < 1e-9 and ol < 1e-9
    lo, a_imp = _numbers(_out(run, "cell-018"), r"at impact (-?[0-9.]+) m/s\^2; stable band \((-?[0-9.]+), 0\)")[::-1]
    assert lo < a_imp < 0
    text = _out(run, "cell-020")
    settled = [float(x) for x in re.search(r"for \[([^\]]*)\] rad/s", text).group(1).split()]
    assert 16.5 <= min(settled) <= 17.5 and 20.5 <= max(settled) <= 21.5
    required, simulated = _numbers(_out(run, "cell-024"), r"required ([0-9.]+) m/s; simulated ([0-9.]+) m/s")
    assert abs(required - 0.368) < 1e-3 and abs(simulated - required) < 1e-3


@pytest.mark.slow
def test_chapter6_run_reproduces_the_librarys_runs_and_the_loop_analysis(solution_runs):
    from instructor_support import NOTEBOOKS

    run = solution_runs(NOTEBOOKS / "06-controller-1-and-lifting.ipynb")
    assert not run.errors
    (v_in,) = _numbers(_out(run, "step1-fig"), r"largest difference ([0-9.e+-]+) m/s")
    assert v_in < 1e-12
    (t9,) = _numbers(_out(run, "cell-009"), r"differ by at most ([0-9.e+-]+) s")
    assert t9 < 1e-9
    errs9 = _numbers(_out(run, "cell-009"), r"short by ([0-9.]+) mm.*\n.*short by ([0-9.]+) mm")
    assert 20 < errs9[0] < 30 and 40 < errs9[1] < 50
    errs11 = _numbers(_out(run, "cell-017"), r"short by ([0-9.]+) mm.*\n.*short by ([0-9.]+) mm")
    assert 12 < errs11[0] < 13.5 and 6.5 < errs11[1] < 7.5
    text = _out(run, "cell-020")
    assert text.count("against the bounce map's: 0.0e+00") == 2
    (rate, slow) = _numbers(_out(run, "cell-022"), r"per bounce ([0-9.]+); slow root of the linearised time loop ([0-9.]+)")
    assert abs(rate - slow) < 0.01 and abs(slow - 0.979) < 2e-3
    text = _out(run, "sec68-scan")
    (s_min,) = _numbers(text, r"smallest factor s = ([0-9.]+)")
    (diff,) = _numbers(text, r"differ from the batch's by ([0-9.e+-]+) m")
    assert 9.5 <= s_min <= 10.0 and diff < 1e-9
    assert "the loop loses stability at s = 1" in _out(run, "sec68-e")
