"""Chapters 1-3: the checks fail fast and say why, the references stay out of sight, no answer is
shown before it is asked, and the guards that used to be asserts in the teaching cells hold in the
chapters' runs.

The plan and Controller 2 checks are also pinned in tests/test_checks_controller2.py, Eq. 1's in
tests/test_lesson_checks.py; here: the numeric checks, the "at most twice for None" rule, the
messages the brief names, and what the executed chapters print.
"""

from __future__ import annotations

import ast
import builtins
import math
import re

import nbformat
import numpy as np
import pytest
from instructor_support import NOTEBOOKS

from lifter_lib.control import rhc
from lifter_lib.course import checks
from lifter_lib.course.checks import _student
from lifter_lib.course.checks._ch01 import (
    ex1_longer_rod_stroke,
    ex1_plate_height,
    ex1_rise_angle_deg,
    ex1_stroke,
)
from lifter_lib.course.checks._ch02 import ex2_input_ratio, ex2_plan, ex2_start_hold_error
from lifter_lib.course.checks._ch03 import ex3_controller, ex3_last_gain
from lifter_lib.machine.linkage import Linkage
from lifter_lib.machine.motor import Motor

CH1, CH2, CH3 = (NOTEBOOKS / n for n in ("01-the-lifting-machine.ipynb", "02-minimum-energy-control.ipynb",
                                         "03-receding-horizon.ipynb"))


# ----- functions returning None: at most two calls, and a message that says None ------------------
def _counting_none():
    calls = []

    def fn(*args, **kwargs):
        calls.append(args)

    return fn, calls


@pytest.mark.parametrize("check", [ex1_plate_height, ex2_plan, ex3_controller])
def test_a_function_returning_none_is_called_at_most_twice(check):
    fn, calls = _counting_none()
    res = check(fn)
    assert not res and "None" in res.message and len(calls) <= 2, (res.message, len(calls))
    assert "case 1 of" in res.message                       # the first case, with its inputs


def test_plate_height_accepts_eq1_written_differently():
    def sqrt_form(theta, L, L1, L2):                        # sin(arccos c) = sqrt(1 - c^2), no alpha/beta
        c = (L - L1 * np.cos(theta)) / L2
        return L1 * np.sin(theta) + np.sqrt(L2**2 - (L2 * c) ** 2)

    assert checks.check("1.1", sqrt_form)


def test_plate_height_shows_the_case_expected_yours_and_tolerance():
    def off(theta, L, L1, L2):
        return L1 * np.sin(theta) + L2 * np.sin(np.arccos(L / L2 - L1 / L2 * np.cos(theta))) + 1e-6

    msg = checks.check("1.1", off).message
    assert "theta = 0.7" in msg and "expected" in msg and "yours is" in msg and "abs 1e-12" in msg


def test_plan_accepts_a_plan_solved_numerically():
    """Eqs. 7-8's terminal conditions solved with np.linalg.solve instead of the printed closed form."""
    def plan(x0, xf, T, a=1.0):
        y0, v0 = x0
        M = -(a**2) * np.array([[T**3 / 6, T**2 / 2], [T**2 / 2, T]])
        C1, C2 = np.linalg.solve(M, [xf[0] - y0 - v0 * T, xf[1] - v0])
        return lambda t: (-a * (C1 * t + C2), y0 + v0 * t - a**2 * (C1 * t**3 / 6 + C2 * t**2 / 2),
                          v0 - a**2 * (C1 * t**2 / 2 + C2 * t))

    assert checks.check("2.0", plan)


def test_a_zero_division_inside_the_plan_is_not_called_an_array_problem():
    def plan(x0, xf, T, a=1.0):
        def at(t):
            return 1 / 0, t, t
        return at

    msg = checks.check("2.0", plan).message
    assert "ZeroDivisionError" in msg and "numpy operations" not in msg


def test_the_function_checks_record_their_verdict():
    _student.STATUS.clear()
    checks.check("1.1", lambda th, L, L1, L2: 0 * th)
    checks.check("2.0", lambda x0, xf, T, a=1.0: None)
    assert _student.pending() == [("1.1", "plate_height"), ("2.0", "plan")]
    _student.STATUS.clear()


# ----- numeric answers: tolerance said, slip named, None not called NaN, verdict recorded ---------
def _fig7_start_hold_error():
    """Independent of the library's runs: the held value exceeds the sample's mean by |du/dt| ts/2."""
    sc = rhc.FIG7
    C1 = -(6 * sc.vT * sc.T - 12 * sc.yT) / (sc.a**2 * sc.T**3)     # from rest
    return sc.a**2 * C1 * sc.ts * sc.T / 2


_K = Linkage()
_SPAN = math.degrees(math.atan2(_K.y_max, _K.L) - (math.atan2(_K.y_min, _K.L) - math.pi))
NUMERIC = [
    # (check, fixed args, a right answer, another right answer written differently, [(wrong, words in hint)])
    (ex1_stroke, (), _K.y_max - _K.y_min, math.sqrt(0.225**2 - 0.1**2) - math.sqrt(0.175**2 - 0.1**2),
     [(0.05, "diameter"), (_K.y_max, "y_max"), (1e3 * _K.stroke, "mm")]),
    (ex1_rise_angle_deg, (), _SPAN, math.degrees(_K.rising_span),
     [(360 - _SPAN, "fall"), (math.radians(_SPAN), "radians"), (_SPAN - 180, "half a turn")]),
    (ex1_longer_rod_stroke, (0.3,), math.sqrt(0.325**2 - 0.01) - math.sqrt(0.275**2 - 0.01), Linkage(L2=0.3).stroke,
     [(Linkage().stroke, "paper's rod"), (0.05, "limit")]),
    (ex2_input_ratio, (), 0.5, 1 / 2.0, [(2.0, "doubled voltage"), (0.25, "one more factor a"), (1.0, "factor a")]),
    (ex2_start_hold_error, (), _fig7_start_hold_error(), _fig7_start_hold_error() * (1 + 1e-9),
     [(-_fig7_start_hold_error(), "sign"), (100 * _fig7_start_hold_error() / rhc.FIG7.vT, "%")]),
    (ex3_last_gain, (10,), 6 / (rhc.FIG7.a * (rhc.FIG7.T / 10) ** 2), 2400.0000001,
     [(-2400.0, "sign"), (-4 / (rhc.FIG7.T / 10), "starting value"), (2400 * 0.005, "per sample")]),
]


@pytest.mark.parametrize(("check", "fixed", "right", "other", "wrongs"), NUMERIC, ids=[n[0].__name__ for n in NUMERIC])
def test_numeric_check_accepts_right_answers_and_names_the_slips(check, fixed, right, other, wrongs):
    assert check(*fixed, right), check(*fixed, right).message
    assert check(*fixed, other), check(*fixed, other).message
    assert len(wrongs) >= 2
    for wrong, words in wrongs:
        res = check(*fixed, wrong)
        assert not res and "tolerance" in res.message and words in res.message, res.message
    none = check(*fixed, None)
    assert not none and "None" in none.message and "NaN" not in none.message


def test_the_brief_s_examples():
    msg = checks.check("1.2", 0.057942).message
    assert "tolerance rel 1e-06" in msg and "too small" in msg
    msg = checks.check("2.1", None).message
    assert "NaN" not in msg and "None" in msg


def test_ex2_energy_against_the_polynomial_of_eq5():
    sc = rhc.FIG7
    C1 = -(6 * sc.vT * sc.T - 12 * sc.yT) / sc.T**3
    C2 = (2 * sc.vT * sc.T - 6 * sc.yT) / sc.T**2
    J = C1**2 * sc.T**3 / 3 + C1 * C2 * sc.T**2 + C2**2 * sc.T         # integral of (C1 t + C2)^2, a = 1
    assert checks.check("2.1", J)
    assert not checks.check("2.1", 1.1 * J)
    t = np.linspace(0, sc.T, 20001)
    res = checks.check("2.1", np.trapezoid(np.abs(C1 * t + C2), t))
    assert not res and "|u|" in res.message


def test_ex3_error_ratio_names_the_upside_down_ratio():
    sc = rhc.FIG6.with_(alpha=0.9)
    ratio = sc.shrinking().final_speed_error / sc.open_loop().final_speed_error
    assert checks.check("3.3", 0.9, ratio)
    res = checks.check("3.3", 0.9, 1 / ratio)
    assert not res and "upside down" in res.message
    res = checks.check("3.3", 0.9, rhc.FIG6.shrinking().final_speed_error / rhc.FIG6.open_loop().final_speed_error)
    assert not res and "alpha = 0.3" in res.message


def test_numeric_checks_record_their_verdict():
    _student.STATUS.clear()
    checks.check("1.2", 0.0)
    checks.check("2.2", 0.5)
    assert _student.STATUS == {"1.2": (False, "my_stroke"), "2.2": (True, "ratio")}
    _student.STATUS.clear()


# ----- the references out of sight, no answer before it is asked ----------------------------------
def _cells(path):
    return nbformat.read(path, as_version=4).cells


def _before(path, marker):
    """The cells before the first code cell that contains ``marker``."""
    cells = _cells(path)
    i = next(k for k, c in enumerate(cells) if c.cell_type == "code" and marker in c.source)
    return cells[:i], cells[i]


@pytest.mark.parametrize(("path", "check", "hidden"), [
    (CH1, 'checks.check("1.1", ', ("plate_motion", "plate_height(theta, *k", "k.height", "Linkage.height",
                                        "from lifter_lib.machine.linkage import")),
    (CH2, 'checks.check("2.0", ', ("MinEnergyPlan", "min_energy", "coefficients(", "printed_coefficients", "plan_input")),
    (CH3, 'checks.check("3.0", ', ("shrinking_horizon", "Controller2", "open_loop", "constant_horizon",
                                     ".shrinking(", ".open_loop(", ".constant(", "rhc.FIG6.shrinking", "sc.shrinking")),
])
def test_no_reference_before_the_exercise_s_check(path, check, hidden):
    cells, at = _before(path, check)
    text = "\n".join(c.source for c in cells) + "\n" + at.source.split("### END SOLUTION")[0]
    for name in hidden:
        assert name not in text, f"{path.name}: {name!r} appears before {check}"


def _kept(cell):
    return not {"solution", "discussion"} & set(cell.metadata.get("tags", []))


@pytest.mark.parametrize(("path", "exercise", "answers"), [
    (CH1, 'checks.check("1.3", ', ("188.5", "188.4", "-124.85", "63.61", "124.8")),
    (CH2, 'checks.check("2.2", ', ("1/a", "1 / a", "max |u|", "the coefficients carry")),
    (CH3, 'checks.check("3.1", ', ("6/(a\\tau^2)$ and a speed error", "d slope / d v0", "slope\", \"v0\"")),
])
def test_no_kept_cell_states_the_answer_before_it_is_asked(path, exercise, answers):
    cells, _ = _before(path, exercise)
    text = "\n".join(c.source for c in cells if _kept(c))
    for answer in answers:
        assert answer not in text, f"{path.name}: {answer!r} is stated before {exercise}"


@pytest.mark.parametrize("path", [CH1, CH2, CH3], ids=lambda p: p.name[:2])
def test_no_asserts_in_the_teaching_cells(path):
    bad = [c.id for c in _cells(path) if c.cell_type == "code" and re.search(r"^\s*(assert |np\.testing\.assert)", c.source, re.M)]
    assert not bad, f"{path.name}: asserts in cells {bad}"


@pytest.mark.parametrize("path", [CH1, CH2, CH3], ids=lambda p: p.name[:2])
def test_references_say_paper_or_course_section(path):
    text = "\n".join(c.source for c in _cells(path))
    assert not re.search(r"\bSections? \d", text), re.findall(r".{30}\bSections? \d.{10}", text)


def test_rh_controller_is_self_contained():
    """The capstone imports rh_controller from its solution cell: only numpy, math and plan."""
    cell = next(c for c in _cells(CH3) if c.source.startswith("def rh_controller("))
    src = cell.source.split("\n\n\nchecks.")[0]
    fn = ast.parse(src).body[0]
    bound = {a.arg for a in fn.args.args + fn.args.kwonlyargs}
    bound |= {n.id for n in ast.walk(fn) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    free = {n.id for n in ast.walk(fn) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)} - bound
    assert free - set(dir(builtins)) <= {"math", "np", "plan"}, free
    env = {"math": math, "np": np}
    exec(src, env)
    env["plan"] = lambda x0, xf, T, a=1.0: (lambda t: (0.0 * t + 1.0, 0.0 * t, 0.0 * t))
    gen = env["rh_controller"](0.2, (0.0, 0.0), 1.0, 0.0, 0.2 + 0.1, ts=0.01, N=2)
    u = [next(gen)]
    with pytest.raises(StopIteration) as stop:
        while True:
            u.append(gen.send((0.0, 0.0)))
    assert len(u) == 10 and stop.value.value == pytest.approx([0.2, 0.25])


# ----- the guards that were asserts in the teaching cells, read from the chapters' runs -----------
def _out(run, cell_id):
    cell = next(c for c in run.nb.cells if c.get("id") == cell_id)
    parts = []
    for o in cell.get("outputs", []):
        parts.append(o.get("text", ""))
        parts.append(o.get("data", {}).get("text/plain", ""))
    return "".join(parts)


def _numbers(text, label):
    """Every number that follows ``label`` in ``text``."""
    return [float(m) for m in re.findall(re.escape(label) + r"\s*([-+]?\d[\d.]*(?:e[-+]?\d+)?)", text)]


def test_chapter_1_guards(solution_runs):
    run = solution_runs(CH1)
    assert not run.errors
    diffs = _numbers(_out(run, "cell-005"), ":")
    assert len(diffs) == 3 and max(diffs) < 1e-12, diffs              # derived root = paper = yours = library
    out = _out(run, "cell-007")
    assert "sin(arccos c) - sqrt(1 - c^2) = 0" in out and out.rstrip().endswith("0")
    assert max(_numbers(_out(run, "cell-009"), "differences")) < 1e-10
    assert max(_numbers(_out(run, "cell-011"), "largest difference")) < 1e-12
    out = _out(run, "cell-014")
    above, lost = _numbers(out, "fastest point is")[0], _numbers(out, "loses")[0]
    assert above > 0 and lost < 0.2
    out = _out(run, "cell-016")
    assert abs(_numbers(out, "= ")[1] / math.pi - 5.3) < 0.2 or abs(_numbers(out, "rad/s =")[0] - 5.3) < 0.2
    assert _numbers(out, "plate speed")[0] == _numbers(out, "back to the plate:")[0]
    assert _numbers(_out(run, "cell-018"), "largest difference")[0] < 1e-12
    strokes = [Linkage(L2=r).stroke for r in (0.2, 0.3, 1.0, 10.0)]
    assert all(a > b for a, b in zip(strokes, strokes[1:], strict=False)) and abs(strokes[-1] - 2 * _K.L1) < 1e-5


def test_chapter_2_guards(solution_runs):
    run = solution_runs(CH2)
    assert not run.errors
    assert "u - (-a (C1 t + C2)) = 0" in _out(run, "cell-005")
    assert "y(t) - Eq. 7 = 0" in _out(run, "cell-007") and "v(t) - Eq. 8 = 0" in _out(run, "cell-007")
    out = _out(run, "cell-009")
    assert "C1 derived - printed: 0" in out and "C2 derived + printed: 0" in out
    out = _out(run, "cell-011")
    assert "y(1) = -5" in out and "a*u(corrected) = 0" in out
    assert max(_numbers(_out(run, "cell-015"), "largest difference")) < 1e-9
    out = _out(run, "cell-017")
    mid = [float(x) for x in re.findall(r"mid \[([^\]]*)\]", out)[0].split()]
    start = [float(x) for x in re.findall(r"start \[([^\]]*)\]", out)[0].split()]
    assert all(abs(f - 4) < 0.2 for f in mid) and all(abs(f - 2) < 0.2 for f in start)
    # the peer solver: meets the terminal state, and its distance to the closed form shrinks like ts^2
    rows = [ln.split() for ln in _out(run, "cell-018b").splitlines()[1:] if ln.strip()[:1].isdigit()]
    shrink = [float(r[3]) for r in rows[1:]]
    assert len(rows) == 4 and all(3.5 < f < 4.2 for f in shrink), rows
    assert max(float(r[-1]) for r in rows) < 1e-6 * rhc.FIG7.vT
    out = _out(run, "cell-103")
    assert "a/(s (s + alpha)) = 0" in out and "= [[0, 0], [0, 0]]" in out
    assert "[Matrix([\n[1, t_s],\n[0,   1]]), Matrix([\n[a*t_s**2/2],\n[     a*t_s]])]" in out
    out = _out(run, "cell-105").splitlines()
    rows = [ln.split() for ln in out[1:5]]
    assert all(float(r[3]) < 1e-8 and float(r[4]) < 1e-12 for r in rows), rows
    assert out[5].count("0.0") == 6, out[5]                           # alpha = 0 gives Eq. 2's matrices
    assert max(_numbers(_out(run, "cell-107"), "difference")) < 1e-9 * 300
    out = _out(run, "cell-019")
    assert len(_numbers(out, "rad, speed")) == 3 and max(_numbers(out, "rad, speed") + _numbers(out, "angle")) < 1e-8
    lines = [ln.split() for ln in _out(run, "cell-021").splitlines()[1:]]
    row = next(r for r in lines if r[0] == "0.30")
    assert abs(float(row[1]) - float(row[2])) < 0.1 * abs(float(row[1]))


def test_chapter_3_guards(solution_runs):
    run = solution_runs(CH3)
    assert not run.errors
    last = _out(run, "cell-007").strip().splitlines()[-1]
    assert max(_numbers(last, "difference") + _numbers(last, "s (constant),")) < 1e-9 * 20
    last = _out(run, "cell-009").strip().splitlines()[-1]
    assert "library's" in last and max(abs(v) for v in _numbers(last, "classical") + _numbers(last, "RH")) < 1e-9
    out = _out(run, "cell-011")
    d0, umax = _numbers(out, "u_classical| =")[0], _numbers(out, "of up to")[0]
    assert d0 < 0.01 * umax
    assert abs(_numbers(out, "ratio")[0] - math.pi / 3.14) < 1e-6
    last = _out(run, "cell-013").strip().splitlines()[-1]
    assert "library's" in last and max(abs(v) for v in _numbers(last, "N = 4:") + _numbers(last, "N = 10:")) < 1e-9
    for line in _out(run, "cell-208").splitlines():
        est, err = _numbers(line, "angle =")[0], _numbers(line, "error")[0]
        assert abs(est - err) < 1e-9 * abs(est)
    lines = _out(run, "cell-017").splitlines()
    for line in lines[1:4]:
        assert abs(float(line.split()[2])) < 1e-9                    # the mid hold reaches the target speed
    ratios = [float(x) for x in re.findall(r"\[([^\]]*)\]", lines[-1])[0].split()]
    assert all(1.5 < r < 2.0 for r in ratios) and ratios == sorted(ratios)
    rel = _numbers(_out(run, "cell-019"), "relative difference")
    assert len(rel) == 3 and max(rel) < 1e-4
    assert _numbers(_out(run, "cell-023"), "largest relative difference")[0] < 0.01
    assert _numbers(_out(run, "cell-028"), "library's rows:")[0] < 1e-3
    # the runs of §3.6's table, recomputed here with the library (they were asserts in the cell)
    sc7 = rhc.FIG7
    Ns = (1, 2, 4, 5, 10, 20, 25, 50)
    cost = {}
    for al in (0.3, 0.0):
        s = sc7.with_(alpha=al)
        for N in Ns:
            r = rhc.shrinking_horizon(Motor(alpha=al, ts=s.ts), s.x0, s.yT, s.vT, s.T, N=N, a_model=s.a)
            k = int(round(r.replans[-1] / s.ts))
            cost[al, N] = np.sum(r.u[k:] ** 2) * s.ts
    true, nom = np.array([cost[0.3, N] for N in Ns]), np.array([cost[0.0, N] for N in Ns])
    assert np.all(np.diff(true) < 0) and np.isclose(true[0], nom[0]) and np.all(true[1:] > nom[1:])
    assert np.all(np.diff(true[1:] / nom[1:]) > 0)


def _shown(capsys, fn) -> str:
    """What the course's error handler prints for the error ``fn()`` raises (no shell needed)."""
    try:
        fn()
    except Exception as exc:  # noqa: BLE001
        assert _student._course_error_handler(None, type(exc), exc, exc.__traceback__) is None
    return capsys.readouterr().out


def test_a_failing_cell_is_blamed_on_the_exercise_that_failed(capsys):
    _student.STATUS.clear()
    checks.check("1.1", lambda th, L, L1, L2: 0 * th)   # "Not yet": 1.1 is pending

    def plan(x0, xf, T, a=1.0):                         # Exercise 2.0's stub, never checked
        raise NotImplementedError()

    def cell():                                          # a cell that calls it
        return plan(0, 1, 1)

    text = _shown(capsys, cell)
    assert "Exercise 2.0 is not solved yet: this cell uses `plan`" in text and "still raises NotImplementedError" in text
    assert "`lam` is not written yet" in _shown(capsys, lambda: _raise_in("lam", NotImplementedError()))
    text = _shown(capsys, lambda: exec("raise NotImplementedError()", {}))
    assert "This cell is still to be written" in text      # a cell-level stub (the innermost frame is the cell)
    # a name left undefined by that failure: blamed on the exercise blamed last, not on the first pending one
    _shown(capsys, cell)
    assert "Exercise 2.0" in _shown(capsys, lambda: exec("lam", {}))
    assert "Exercise 1.1" in _shown(capsys, lambda: 1 / 0)  # any other error: the first pending exercise
    _student.STATUS.clear()
    _student._BLAMED.clear()


def _raise_in(name, exc):
    code = compile(f"def {name}():\n    raise exc\n", "<cell>", "exec")
    scope = {"exc": exc}
    exec(code, scope)
    scope[name]()
