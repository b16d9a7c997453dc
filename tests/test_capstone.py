"""The capstone (Chapter 9): simulate's protocol for Controller 2 and the plate, the parts loader,
the plate check and the whole-run check that names the first part that differs."""

from __future__ import annotations

import math

import nbformat
import numpy as np
import pytest

from lifter_lib.control import rhc
from lifter_lib.course import checks, parts
from lifter_lib.course.checks import _ch09
from lifter_lib.errors import LifterError
from lifter_lib.machine.linkage import plate_state
from lifter_lib.sim import preset, simulate

SETUP = preset("fig11")
LK = SETUP.linkage


def lib_plate(theta, omega):
    y, v = plate_state(theta, omega, *LK.dims)
    return y - LK.y_min, v


@pytest.fixture(scope="module")
def library_run():
    return simulate(SETUP)


# ----- the protocol ---------------------------------------------------------------------------
def test_library_generator_is_the_default_path(library_run):
    mine = simulate(SETUP, controller2=rhc.controller2, plate=lib_plate)
    assert len(mine.collisions) == len(library_run.collisions) == 34
    assert np.max(np.abs(mine.collisions.time - library_run.collisions.time)) <= 1e-9
    assert np.allclose(mine.u, library_run.u, rtol=0, atol=1e-9)
    assert np.allclose(mine.plate_height, library_run.plate_height, atol=1e-12)


def test_a_plate_written_for_one_number_at_a_time_gives_the_same_trace(library_run):
    def scalar_plate(theta, omega):
        return tuple(float(x) for x in lib_plate(float(theta), float(omega)))

    mine = simulate(SETUP, plate=scalar_plate)
    assert np.allclose(mine.plate_height, library_run.plate_height, atol=1e-12)


def test_generator_gets_the_measured_state_and_zero_after_it_returns():
    seen = []

    def recording(t0, x0, yT, vT, t_final, *, N, a_model, ts):
        seen.append((t0, tuple(x0), N, ts))
        gen = rhc.controller2(t0, x0, yT, vT, t_final, N=N, a_model=a_model, ts=ts)
        u = next(gen)
        for _ in range(3):       # three samples of the library's input, then stop early: 0 V
            x = yield u
            u = gen.send(x)

    r = simulate(preset("fig11", duration=2.0), controller2=recording)
    assert seen and all(abs(t0 / 0.005 - round(t0 / 0.005)) < 1e-9 and N == 4 for t0, _, N, _ in seen)
    k0 = round(seen[0][0] / 0.005)
    assert np.isclose(r.crank_angle[k0], seen[0][1][0]) and np.all(r.u[k0 + 4:k0 + 20] == 0.0)


@pytest.mark.parametrize(("kw", "needle"), [
    ({"controller2": lambda *a, **k: None}, "controller2 returned None"),
    ({"controller2": lambda *a, **k: (u for u in [None])}, "controller2 yielded None"),
    ({"controller2": lambda *a, **k: (u for u in [math.nan])}, "controller2 yielded nan"),
    ({"plate": lambda th, om: None}, "plate returned None"),
    ({"plate": lambda th, om: (0.01, math.nan)}, "plate returned"),
    ({"plate": lambda th, om: (1.0, 2.0, 3.0)}, "plate returned a tuple of 3 items"),
    ({"plate": 3.0}, "plate must be a function"),
])
def test_a_part_that_returns_nonsense_is_named(kw, needle):
    with pytest.raises(LifterError, match=needle):
        simulate(preset("fig11", duration=1.0), **kw)


# ----- the parts loader -----------------------------------------------------------------------
def _chapter(folder, name, *sources, imports="import numpy as np\nfrom lifter_lib.ball import G, flight"):
    cells = [nbformat.v4.new_markdown_cell(f"# {name}"), nbformat.v4.new_code_cell("%matplotlib inline\n" + imports)]
    for i, src in enumerate(sources, 1):
        cells.append(nbformat.v4.new_markdown_cell(f"**Exercise 7.{i}** write it"))
        cells.append(nbformat.v4.new_code_cell(src, metadata={"tags": ["solution"]}))
    nbformat.write(nbformat.v4.new_notebook(cells=cells), folder / name)
    return folder / name


def test_a_stub_gives_one_course_line(tmp_path):
    _chapter(tmp_path, "05-x.ipynb", "def my_flight(h0, v0, t, g=G):\n    # YOUR CODE HERE\n    raise NotImplementedError()\n"
                                     "checks.check('5.1', my_flight)")
    got = parts.load(tmp_path, parts=(("05-x.ipynb", ("my_flight",)),))
    assert "my_flight" in got.problems
    with pytest.raises(checks.NotSolvedYet) as exc:
        got.my_flight  # noqa: B018
    text = str(exc.value)
    assert "05-x.ipynb" in text and "Exercise 7.1" in text and "`my_flight`" in text and "not written yet" in text
    with pytest.raises(checks.NotSolvedYet):
        got.get("my_flight")(0.0, 1.0, 0.1)


def test_a_name_from_elsewhere_in_the_chapter_is_named(tmp_path):
    _chapter(tmp_path, "05-x.ipynb", "def my_impact(v_plate, v_ball, e, mass_ratio=0.0):\n"
                                     "    return (1 + e) * v_plate - e * v_ball + offset\n")
    got = parts.load(tmp_path, parts=(("05-x.ipynb", ("my_impact",)),))
    msg = str(got.problems["my_impact"])
    assert "`offset`" in msg and "05-x.ipynb" in msg and "my_impact" in msg


def test_the_library_reference_is_not_imported_and_helpers_come_along(tmp_path):
    _chapter(tmp_path, "05-x.ipynb",
             "def _rise(v0, t, g):\n    return v0 * t - 0.5 * g * t**2\n",
             "def my_flight(h0, v0, t, g=G):\n    ### BEGIN SOLUTION\n    return h0 + _rise(v0, t, g), v0 - g * t\n"
             "    ### END SOLUTION\ncheck(my_flight)",
             "def lazy_flight(h0, v0, t):\n    return flight(h0, v0, t)\n")
    got = parts.load(tmp_path, parts=(("05-x.ipynb", ("my_flight", "lazy_flight")),))
    assert got.my_flight(1.0, 0.0, 1.0) == pytest.approx((1.0 - 0.5 * 9.81, -9.81))
    assert "`flight`" in str(got.problems["lazy_flight"])  # the library's flight is an exercise's job


def rh_source():
    return '''def rh_controller(t0, x0, yT, vT, t_final, *, N=4, a_model=1.0, ts=0.005, scheme="shrinking", dh=None, hold="mid"):
    ### BEGIN SOLUTION
    T = t_final - t0
    k0 = round(t0 / ts)
    updates = [t0 + i * T / N for i in range(N)]
    x, k, done = x0, k0, 0
    while k * ts < t_final - 1e-9:
        t = k * ts
        while done < N and t >= updates[done] - 1e-9:
            at, tp = plan(x, (yT, vT), t_final - t, a_model), t
            done += 1
        x = yield at(t - tp + ts / 2)[0]
        k += 1
    ### END SOLUTION
'''


def test_a_student_generator_from_chapter_3_lifts_like_the_library(tmp_path, library_run):
    plan_src = (
        "def plan(x0, xf, T, a=1.0):\n    y0, v0 = x0\n    yT, vT = xf\n    ### BEGIN SOLUTION\n"
        "    C1 = -(6 * v0 * T + 6 * vT * T + 12 * y0 - 12 * yT) / (a**2 * T**3)\n"
        "    C2 = (4 * v0 * T + 2 * vT * T + 6 * y0 - 6 * yT) / (a**2 * T**2)\n"
        "    return lambda t: (-a * (C2 + C1 * t), None, None)\n    ### END SOLUTION\n")
    _chapter(tmp_path, "02-p.ipynb", plan_src, imports="import numpy as np")
    _chapter(tmp_path, "03-r.ipynb", rh_source(), imports="from lifter_lib.control import min_energy, rhc")
    got = parts.load(tmp_path, parts=(("02-p.ipynb", ("plan",)), ("03-r.ipynb", ("rh_controller",))))
    assert not got.problems
    mine = simulate(SETUP, controller2=got.rh_controller)
    assert len(mine.collisions) == len(library_run.collisions)
    assert np.max(np.abs(mine.collisions.time - library_run.collisions.time)) <= 1e-9


def test_the_capstone_loads_the_course_chapters():
    from lifter_lib.course.chapters import NOTEBOOKS_DIR

    got = parts.load(NOTEBOOKS_DIR)
    assert set(got.ready) >= {"plate_height", "plan", "rh_controller", "my_flight", "my_impact", "my_next_hit",
                              "my_controller1"}
    assert set(got.machine()) == set(parts.KEYWORDS)
    assert got.names()["flight"][1] == "5.1"


# ----- the plate check ------------------------------------------------------------------------
def test_ex9_plate_accepts_the_solution_and_another_correct_form():
    L, L1, L2 = LK.dims

    def by_geometry(theta, omega):       # P from the crank pin: the rod's vertical reach
        dx = L - L1 * np.cos(theta)
        reach = np.sqrt(L2**2 - dx**2)
        y = L1 * np.sin(theta) + reach
        dy = L1 * np.cos(theta) - dx * L1 * np.sin(theta) / reach
        return y - np.sqrt((L2 - L1) ** 2 - L**2), dy * omega

    assert checks.check("9.1", lib_plate)
    assert checks.check("9.1", by_geometry)


@pytest.mark.parametrize("slip", range(len(_ch09._PLATE_SLIPS)))
def test_ex9_plate_names_each_slip(slip):
    fn, hint = _ch09._PLATE_SLIPS[slip]
    res = checks.check("9.1", fn)
    assert not res and hint in res.message and "tolerance" in res.message


def test_ex9_plate_calls_a_none_function_at_most_twice():
    calls = []

    def none(theta, omega):
        calls.append(1)

    res = checks.check("9.1", none)
    assert not res and "None" in res.message and len(calls) <= 2


# ----- the whole-run check --------------------------------------------------------------------
@pytest.fixture(scope="module")
def course_machine():
    from lifter_lib.course.chapters import NOTEBOOKS_DIR

    got = parts.load(NOTEBOOKS_DIR)
    return got, got.machine()


def test_whole_run_agrees_with_correct_parts(course_machine, library_run):
    got, machine = course_machine
    mine = got.run(SETUP, lib_plate)
    res = checks.check("9.run", mine, library_run, machine, lib_plate, names=got.names())
    assert res and "34 hits" in res.message


def test_whole_run_names_a_flight_with_the_wrong_gravity(course_machine, library_run):
    got, machine = course_machine

    def heavy_moon(h0, v0, t, g=9.7):
        return h0 + v0 * t - 0.5 * g * t**2, v0 - g * t

    mine = got.run(SETUP, lib_plate, flight=heavy_moon)
    res = checks.check("9.run", mine, library_run, {**machine, "flight": heavy_moon}, lib_plate, names=got.names())
    assert not res
    assert res.message.startswith("hit 1: its time") and "`my_flight` (Exercise 5.1)" in res.message


def test_whole_run_names_a_controller1_that_never_integrates(course_machine, library_run):
    got, machine = course_machine
    from lifter_lib.control.controller1 import Controller1State, next_targets

    def forgetful(state, meas, params):
        tg, new = next_targets(state, meas, params)
        return tg, Controller1State(new.k, new.t_last, new.y_last, 0.0, 0.0)

    mine = got.run(SETUP, lib_plate, controller1=forgetful)
    res = checks.check("9.run", mine, library_run, {**machine, "controller1": forgetful}, lib_plate, names=got.names())
    assert not res and "`my_controller1`" in res.message


def test_a_part_that_raises_in_the_run_is_named(course_machine):
    got, _ = course_machine

    def broken(v_plate, v_ball, e, mass_ratio=0.0):
        return 1 / 0

    with pytest.raises(checks.NotSolvedYet, match="my_impact.*ZeroDivisionError"):
        got.run(preset("fig11", duration=1.0), lib_plate, impact=broken)


# ----- Chapter 0 ------------------------------------------------------------------------------
def test_chapter0_has_the_symbols_the_rule_and_the_capstone():
    from lifter_lib.course.chapters import NOTEBOOKS_DIR

    text = "\n".join(c.source for c in nbformat.read(NOTEBOOKS_DIR / "00-start-here.ipynb", as_version=4).cells)
    for sym in ("V_bf", "V_ba", "V_Lf", "Y_p", "Y_pref", "Y_ref", "M_ref", "V_mref", "H_r", "| e |", "T_ref", "θ",
                "ω", "| a |", "α", "| ts |", "| N |", "| dh |", "Kp, Ki", "Kpy, Kiy", "| g |"):
        assert sym in text, sym
    assert '"paper §3.3"' in text and '"§3.3"' in text
    assert "| 9 (second) | the \"true\" motor a/(s(s+α)) | 2, 3, 8 |" in text
    assert "09-your-lifter.ipynb" in text
