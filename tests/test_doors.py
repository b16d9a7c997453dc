"""Every public name of lifter_lib driven with hostile values: NaN, +-inf, 0, negative, huge, tiny.

Public names are those in an ``__all__`` (collected as tests/test_docstrings.py does). Each belongs to
exactly one group below, and ``test_every_public_name_is_in_one_group`` fails for a new name in none:

* CONSTRUCTORS, the value objects a person's numbers enter by: each numeric parameter at each hostile
  value gives a one-line ``LifterError`` naming that parameter, or (a finite value) an object whose
  numbers are all finite.
* DOORS, the functions a notebook, a slider, a file or the command line hands a person's values to
  (simulate, analyze, the loaders, the widgets' builders, ``checks.check``, the CLI): the valid call
  works; each number it passes (an argument, or a field of a value object it passes) at each hostile
  value is refused by a one-line ``LifterError`` (naming the argument when the door refuses the value
  itself), or, if finite, accepted with a result holding no inf. A string argument, set to "" and to
  nonsense, gives a result or a one-line ``LifterError``. NaN is refused; in a result it is
  only the library's documented "none" (no next hit, a phase not reached). Never a raw error or a hang.
  ``checks.check`` gets every exercise with each hostile value as every argument, as a number and as a
  function returning it; the CLI, one hostile value of each kind (tests/test_cli_hostile.py: every flag).
  A parameter a door documents as ``callable`` (a person's function: simulate's parts, the widgets'
  functions) is given functions that return NaN, inf, None, a string or a 3x3 array, raise ValueError,
  ZeroDivisionError or NotImplementedError (a stub), or take the wrong number of parameters; one it
  documents as a library object is given a string, None and another object. Each gives a result, or
  one line naming the parameter or the function: a ``LifterError``, or a widget's caption.
* FORMULAS, the paper's equations: plain numpy functions with no guard of their own (the doors above
  are where NaN is refused). (a) Near the documented call, every number scaled by a factor in
  [0.8, 1.25], the result is finite. (b) Any one number at a hostile value, given as a numpy float64
  (Python's own float arithmetic raises ZeroDivisionError where numpy gives inf), returns within the
  time limit without a raw error: NaN or inf in the result is allowed, propagated as numpy does (the
  stability formulas may instead say in one LifterError that a value leaves their range).
* ANALYSES, the library's computations and drawings of its own results (robustness, stability scans,
  the sound analyses, the report, the plots): the valid call, made from the library's own results,
  returns within the time limit (NaN or inf where they document a "none"); each number they take
  (an argument such as ``tol`` or ``dpi``, or a field of a value object) at each hostile value is
  refused at its constructor naming it, or gives a result or a one-line ``LifterError``: never a raw
  error or a hang. Their string arguments (a colour map's name) go to matplotlib as they are.
* RECORDS (results, a formula's state) are frozen dataclasses; ERRORS are ``LifterError``\\ s; the
  CONSTANTS hold only finite numbers, strings and existing paths.

A valid call is derived, never written per name: the first call the name's own Examples doctest makes
(else none), and its signature's defaults, with each parameter still without a value (no default, or
None) made by :data:`ARGUMENTS`: one builder per parameter name, from presets, value objects' defaults
and other public names' valid results.
"""

from __future__ import annotations

import dataclasses
import doctest
import functools
import html
import inspect
import math
import re
import signal
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from cli_support import run_cli
from hypothesis import given, settings
from hypothesis import strategies as st
from test_docstrings import _modules

import lifter_lib
from lifter_lib import LifterError, plots, report, robustness, widgets
from lifter_lib.ball import Ball
from lifter_lib.control.controller1 import Controller1Params
from lifter_lib.control.min_energy import MinEnergyPlan
from lifter_lib.control.rhc import Controller2, Scenario
from lifter_lib.course.checks._base import EXERCISES, CheckResult
from lifter_lib.machine.linkage import Linkage
from lifter_lib.machine.motor import Motor
from lifter_lib.sim import LiftingSetup, simulate
from lifter_lib.sim.simulator import STATUSES
from lifter_lib.sound import DetectorSettings, analyze
from lifter_lib.stability import LoopSetup

HOSTILE = [math.nan, math.inf, -math.inf, 0.0, -1.0, -1e300, 1e300, 1e-300]
HOSTILE_INT = [0, -1, -(2**62), 2**62, 10**400]
HOSTILE_STR = ["", "no such thing"]
FAST = settings(max_examples=12, deadline=None, derandomize=True)


def _public() -> dict:
    out = {}
    for mod in _modules():
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if not inspect.ismodule(obj) and all(obj is not o for o in out.values()):
                assert name not in out, f"two public objects are called {name}"
                out[name] = obj
    return out


PUBLIC = _public()

# ----- the groups ---------------------------------------------------------------------------------
CONSTRUCTORS = {"Linkage", "Motor", "Ball", "Controller1Params", "DetectorSettings", "LiftingSetup", "LoopSetup"}
DOORS = {"simulate", "simulate_batch", "vary", "preset", "analyze", "load_recording", "detect_impacts",
         "figure_target", "save_figure", "under_test", *widgets.__all__}
SPECIAL_DOORS = {"check", "main"}  # driven by their own tests below (every exercise; the CLI's flags)
FORMULAS = {"flight", "flight_time", "launch_speed", "desired_interval", "impact", "next_hit", "next_targets",
            "choose_revolution", "coefficients", "plan_energy", "plate_motion", "plate_at",
            "impact_jacobian", "holmes_window", "crank_window", "orbit_release", "ideal_crank", "orbit_guess",
            "loop_gains", "loop_polynomials"}
ANALYSES = {*plots.__all__, *report.__all__, *(set(robustness.__all__) - {"DESIGNED_GAINS"}),
            "open_loop", "phase_peak_errors", "calibrate", "compare_drift", "match_impacts", "restitution",
            "analyse_loop", "open_loop_apexes", "map_vs_simulator", "detect_period"}
RECORDS = {"Controller1State", "Measurement", "Targets", "MotorRun", "SimResult"}
ERRORS = {"LifterError", "NotSolvedYet"}
CONSTANTS = {n for n, o in PUBLIC.items() if not callable(o)}
GROUPS = [CONSTRUCTORS, DOORS, SPECIAL_DOORS, FORMULAS, ANALYSES, RECORDS, ERRORS, CONSTANTS]


def test_every_public_name_is_in_one_group():
    counted = [n for g in GROUPS for n in g]
    assert sorted(counted) == sorted(PUBLIC), (set(PUBLIC) - set(counted), set(counted) - set(PUBLIC))


# ----- valid calls, derived ----------------------------------------------------------------------
def _example_call(fn):
    """``(args, kwargs)`` of the first call of ``fn`` in its docstring's Examples, or None."""
    calls = []

    def spy(*args, **kwargs):
        calls.append((args, kwargs))
        return fn(*args, **kwargs)

    namespace = {**vars(inspect.getmodule(fn)), fn.__name__: spy}
    for example in doctest.DocTestParser().get_examples(inspect.getdoc(fn) or ""):
        if not calls:
            exec(example.source, namespace)
    return calls[0] if calls else None


@functools.cache
def _audio():
    from lifter_lib.sound.synth import drop_impacts, render

    return render(*drop_impacts(0.1, 0.6), sample_rate=16_000, seed=3)


@functools.cache
def _analysis():
    return analyze(_audio(), sample_rate=16_000)


#: a parameter with no default (or a default None) -> how a valid value is made
ARGUMENTS = {
    "result": lambda: result_of("simulate"), "base": lambda: PUBLIC["preset"]("fig11", duration=2.0),
    "collision_tables": lambda: [result_of("simulate").collisions], "labels": lambda: ["fig11"],
    "source": lambda: str(lifter_lib.course.DATA_DIR / "drop_test.wav"),
    "rec": lambda: _analysis().recording, "a": _analysis, "res": lambda: _analysis().restitution,
    "times": lambda: _analysis().impacts.times, "detected": lambda: _analysis().impacts.times,
    "truth": lambda: _analysis().impacts.times, "onset": lambda: float(_analysis().impacts.times[2]),
    "comparison": lambda: result_of("compare_drift"), "scan": lambda: result_of("open_loop_apexes"),
    "predicted": lambda: result_of("analyse_loop").eigenvalues, "runs": lambda: {"open": result_of("open_loop")},
    "x": lambda: [0.0, 1.0], "y": lambda: [0.0, 1.0, 2.0], "values": lambda: np.ones((3, 2)),
    "claims": lambda: result_of("collect_claims"), "chapter": lambda: "01", "fig": plt.figure,
    "target": lambda: result_of("figure_target"), "path": lambda: Path(_tmp()) / "figure.png",
    "grids": lambda: [("e_real", [0.6, 0.63], "Kp", [20.0, 30.0])], "setup": LoopSetup,
    "e": lambda: 0.63, "plate_accel": lambda: -3.0, "theta": lambda: 0.0, "omega": lambda: 16.0,
    "targets": lambda: result_of("next_targets")[0], "t_from": lambda: 0.5, "t_to": lambda: 1.0,
    "linkage": Linkage, "c1": Controller1Params, "scenario": lambda: PUBLIC["FIG6"],
}


@functools.cache
def _tmp() -> str:
    import atexit
    import shutil
    import tempfile

    folder = tempfile.mkdtemp()
    atexit.register(shutil.rmtree, folder, True)
    return folder


def valid_call(name):
    """The example's call (or none), with the parameters it leaves without a value made by ARGUMENTS."""
    fn = PUBLIC[name]
    args, kwargs = _example_call(fn) or ((), {})
    given = inspect.signature(fn).bind_partial(*args, **kwargs).arguments
    for p in inspect.signature(fn).parameters.values():
        if p.name in ARGUMENTS and given.get(p.name) is None and p.default in (p.empty, None):
            kwargs = {**kwargs, p.name: ARGUMENTS[p.name]()}
    return args, kwargs


@functools.cache
def result_of(name):
    """The result of the valid call of ``name``, made once."""
    args, kwargs = valid_call(name)
    return PUBLIC[name](*args, **kwargs)


# ----- the numbers a call passes, and what a result holds -----------------------------------------
def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, (bool, np.bool_))


def numbers_of(fn, args, kwargs):
    """``(bound arguments, [(parameter, field or None, hostile values), ...])``: each number (or string)
    the call passes (a path counts as a string); a parameter left at None counts when its annotation says float or int."""
    bound = inspect.signature(fn).bind(*args, **kwargs)
    bound.apply_defaults()
    out = []
    for name, v in bound.arguments.items():
        hint = str(bound.signature.parameters[name].annotation).split(" | ")[0]  # "float | None": float
        if _is_number(v) or (v is None and hint in ("float", "int")):
            whole = isinstance(v, (int, np.integer)) or (v is None and hint == "int")
            out.append((name, None, HOSTILE_INT if whole else HOSTILE))
        elif isinstance(v, (str, Path)):  # a file name, as text or a path
            out.append((name, None, HOSTILE_STR))
        if type(v) in BUILD or type(v).__name__ in RECORDS:
            out += [(name, f.name, HOSTILE_INT if isinstance(getattr(v, f.name), int) else HOSTILE)
                    for f in dataclasses.fields(v) if _is_number(getattr(v, f.name))]
    return bound, out


def hostile_calls(fn, args, kwargs, numpy=False):
    """``(label, value, make)`` for each number of the call at each hostile value (a numpy float64 if
    ``numpy``); ``make()`` gives the call's ``(args, kwargs)`` (a value object may raise its LifterError)."""
    bound, numbers = numbers_of(fn, args, kwargs)
    for name, field, values in numbers:
        for bad in (np.float64(b) if numpy and type(b) is float else b for b in values):
            def make(name=name, field=field, bad=bad):
                changed = {k: np.float64(v) if numpy and type(v) is float else v for k, v in bound.arguments.items()}
                changed[name] = bad if field is None else dataclasses.replace(changed[name], **{field: bad})
                b = inspect.BoundArguments(bound.signature, changed)
                return b.args, b.kwargs
            yield field or name, bad, make


def leaves(obj):
    """Every number or numeric array in a result (through dicts, sequences and dataclasses)."""
    if _is_number(obj):
        yield np.asarray(float(obj))
    elif isinstance(obj, np.ndarray) and obj.dtype.kind in "fciu":
        yield obj
    elif isinstance(obj, dict):
        for v in obj.values():
            yield from leaves(v)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            yield from leaves(v)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from leaves(getattr(obj, f.name))


def holds_no_inf(result) -> bool:
    return not any(np.any(np.isinf(x)) for x in leaves(result))


def _names(label: str, message: str) -> bool:
    return label in message or label.replace("_", " ") in message


class _TimeLimit:
    """Fail instead of hanging: SIGALRM after ``seconds``."""

    def __init__(self, seconds: int):
        self.seconds = seconds

    def __enter__(self):
        def _raise(*_):
            raise TimeoutError(f"took more than {self.seconds} s")

        self._old = signal.signal(signal.SIGALRM, _raise)
        signal.alarm(self.seconds)

    def __exit__(self, *exc):
        signal.alarm(0)
        signal.signal(signal.SIGALRM, self._old)
        plt.close("all")


# ----- constructors ----------------------------------------------------------------------------------
#: each constructor (the public ones and the controllers' own) with the arguments it needs besides the one under test
BUILD = {
    Linkage: {}, Motor: {}, Ball: {}, Controller1Params: {}, DetectorSettings: {}, LiftingSetup: {}, LoopSetup: {},
    Controller2: {},
    Scenario: {"name": "a door test", "y0_pi": 2.0, "v0_pi": 5.3},
    MinEnergyPlan: {"y0": 0.0, "v0": 0.0, "yT": 1.0, "vT": 0.0, "T": 1.0},
}


def _numeric_parameters(cls, base):
    """The parameters of ``cls`` whose value (given in ``base`` or by default) is a number."""
    return [p.name for p in inspect.signature(cls).parameters.values() if _is_number(base.get(p.name, p.default))]


def _numbers(obj):
    fields = dataclasses.fields(obj) if dataclasses.is_dataclass(obj) else ()
    names = [f.name for f in fields] or [k for k in vars(obj) if not k.startswith("_")]
    return {n: getattr(obj, n) for n in names if _is_number(getattr(obj, n))}


CASES = [(cls, name, bad) for cls, base in BUILD.items() for name in _numeric_parameters(cls, base)
         for bad in HOSTILE]


def test_every_public_constructor_is_driven():
    assert {c.__name__ for c in BUILD} >= CONSTRUCTORS
    assert all(_numeric_parameters(cls, base) for cls, base in BUILD.items())


@pytest.mark.parametrize(("cls", "name", "bad"), CASES, ids=[f"{c.__name__}.{n}={b!r}" for c, n, b in CASES])
def test_a_constructor_refuses_a_hostile_number_by_name_or_stays_finite(cls, name, bad):
    try:
        obj = cls(**{**BUILD[cls], name: bad})
    except LifterError as err:
        assert name in str(err), f"{cls.__name__}({name}={bad!r}) refused without naming {name}: {err}"
        assert "\n" not in str(err)
        return
    assert math.isfinite(bad), f"{cls.__name__} accepted {name}={bad!r}"
    bad_fields = {k: v for k, v in _numbers(obj).items() if not math.isfinite(v)}
    assert not bad_fields, f"{cls.__name__}({name}={bad!r}) holds {bad_fields}"


# ----- doors -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(DOORS))
def test_a_door_refuses_a_hostile_number_by_name_or_stays_finite(name):
    fn = PUBLIC[name]
    args, kwargs = valid_call(name)
    with _TimeLimit(30), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a widget's first draw may warn; the door is judged by what it returns
        assert holds_no_inf(fn(*args, **kwargs))
        for label, bad, make in hostile_calls(fn, args, kwargs):
            try:
                a, k = make()
                out = fn(*a, **k)
            except LifterError as err:
                assert "\n" not in str(err), err
                top_level = label in inspect.signature(fn).parameters and not isinstance(bad, str)
                assert _names(label, str(err)) or not top_level, f"{name}({label}={bad!r}) refused without naming it: {err}"
                continue
            assert isinstance(bad, str) or math.isfinite(bad), f"{name} accepted {label}={bad!r}"
            assert holds_no_inf(out), f"{name}({label}={bad!r}) returned inf"


# ----- doors given a person's function or a wrong object ---------------------------------------------
#: what a student's function may return instead of a usable value
HOSTILE_RETURNS = {"nan": math.nan, "inf": math.inf, "huge_int": 10**400, "None": None, "a_string": "text", "a_3x3_array": np.ones((3, 3))}
#: what it may raise: a slip, a division by zero, the student version's stub
HOSTILE_RAISES = (ValueError, ZeroDivisionError, NotImplementedError)


def _named(fn, name):
    fn.__name__ = fn.__qualname__ = name
    return fn


def takes_nothing():
    return 0.0


def takes_ten(a, b, c, d, e, f, g, h, i, j):
    return 0.0


def hostile_functions(generator: bool = False) -> list:
    """A student's functions that return each of HOSTILE_RETURNS, raise each of HOSTILE_RAISES, or take the
    wrong number of parameters; with ``generator``, also generator functions that yield each of
    HOSTILE_RETURNS, or raise each of HOSTILE_RAISES after one good input."""
    out = [takes_nothing, takes_ten]
    for label, v in HOSTILE_RETURNS.items():
        def returns(*_, _v=v, **__):
            return _v

        def yields(*_, _v=v, **__):
            yield _v
        out.append(_named(returns, f"returns_{label}"))
        if generator:
            out.append(_named(yields, f"yields_{label}"))
    for error in HOSTILE_RAISES:
        def fails(*_, _e=error, **__):
            raise _e("a slip in the student's code")

        def fails_later(*_, _e=error, **__):
            yield 0.0
            raise _e("a slip in the student's code")
        out.append(_named(fails, f"raises_{error.__name__}"))
        if generator:
            out.append(_named(fails_later, f"later_raises_{error.__name__}"))
    return out


def _documented_types(name) -> dict:
    """``{parameter: the type its numpydoc entry gives}`` (``"callable, optional"`` -> ``"callable"``)."""
    doc, params = inspect.getdoc(PUBLIC[name]) or "", inspect.signature(PUBLIC[name]).parameters
    out = {}
    for names, kind, rest in re.findall(r"^(\w+(?:, \w+)*) : ([^\n]*?)(?:, optional)?\n((?:    .*\n?)*)", doc, re.M):
        out.update({p: kind + (" generator" if "generator" in rest else "") for p in names.split(", ") if p in params})
    return out


#: (door, parameter, generator?) for each parameter a door documents as a callable: a person's function
FUNCTION_CASES = [(n, p, t.endswith("generator")) for n in sorted(DOORS) for p, t in _documented_types(n).items()
                  if t.startswith("callable")]
#: (door, parameter, type) for each parameter documented as one library (or matplotlib) object
OBJECT_CASES = [(n, p, t.split(".")[-1].removeprefix("sequence of ")) for n in sorted(DOORS)
                for p, t in _documented_types(n).items() if re.fullmatch(r"(sequence of )?([\w]+\.)*[A-Z]\w*", t)]
WRONG_OBJECTS = ["no such thing", None, Motor()]  # no door takes a Motor


def _call_with(name, param, value):
    """The door's valid call with ``param`` set to ``value``."""
    fn, (args, kwargs) = PUBLIC[name], valid_call(name)
    bound = inspect.signature(fn).bind(*args, **kwargs)
    bound.arguments[param] = value
    return fn(*bound.args, **bound.kwargs)


def _says_in_one_line(message: str, *names: str) -> None:
    assert "\n" not in message and "Traceback" not in message, message
    assert any(_names(n, message) for n in names), f"{message!r} names none of {names}"


def test_the_doors_that_take_no_number_are_driven_with_functions_or_objects():
    """The doors whose valid call passes no number or string are covered by the two tests below
    (under_test takes nothing: its valid call is the whole of it)."""
    silent = {n for n in DOORS if not numbers_of(PUBLIC[n], *valid_call(n))[1]}
    driven = {n for n, *_ in FUNCTION_CASES + OBJECT_CASES}
    assert silent - driven == {"under_test"}, silent - driven
    assert {"controller1", "controller2", "plate", "flight", "impact", "next_hit"} <= {
        p for n, p, _ in FUNCTION_CASES if n == "simulate"}


@pytest.mark.parametrize(("name", "param", "generator"), FUNCTION_CASES, ids=[f"{n}.{p}" for n, p, _ in FUNCTION_CASES])
def test_a_door_given_a_hostile_function_names_it_in_one_line(name, param, generator, capsys):
    """A result, or one line naming the parameter or the function: a LifterError, or a widget's caption
    (and nothing printed with a traceback)."""
    for bad in hostile_functions(generator):
        with _TimeLimit(30), warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            try:
                out = _call_with(name, param, bad)
            except LifterError as err:
                _says_in_one_line(str(err), param, bad.__name__)
                continue
        if isinstance(out, widgets.LiveApp) and out.error:
            _says_in_one_line(out.message, param, bad.__name__)
            assert html.escape(out.message) in out.caption.value and "Traceback" not in out.caption.value
        else:
            assert holds_no_inf(out), f"{name}({param}={bad.__name__}) returned inf"
    assert "Traceback" not in "".join(capsys.readouterr())


@pytest.mark.parametrize(("name", "param", "wanted"), OBJECT_CASES, ids=[f"{n}.{p}" for n, p, _ in OBJECT_CASES])
def test_a_door_given_a_wrong_object_refuses_it_in_one_line(name, param, wanted):
    """A string, None or another library object where a ``wanted`` is documented: one LifterError naming
    the parameter or the type wanted; None is accepted only as an optional parameter's default."""
    for wrong in WRONG_OBJECTS:
        with _TimeLimit(30), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                _call_with(name, param, wrong)
            except LifterError as err:
                _says_in_one_line(str(err), param, wanted)
                continue
        assert wrong is None and inspect.signature(PUBLIC[name]).parameters[param].default is None, (
            f"{name} accepted {param}={wrong!r}")


@pytest.mark.parametrize("key", sorted(EXERCISES))
def test_check_answers_a_hostile_answer_with_a_verdict_or_a_named_refusal(key):
    """Every argument (the student's answer and the settings they chose) at each hostile value, as a
    number and as a function returning it: a verdict, or a one-line LifterError naming an argument."""
    params = [p.name for p in inspect.signature(EXERCISES[key]).parameters.values() if p.default is p.empty]
    for bad in HOSTILE:
        for answer in (bad, lambda *a, _bad=bad, **k: _bad):
            with _TimeLimit(30), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    result = PUBLIC["check"](key, *[answer] * len(params))
                except LifterError as err:
                    assert "\n" not in str(err) and any(_names(p, str(err)) for p in params), err
                    continue
            assert isinstance(result, CheckResult), result


HOSTILE_SETUPS = [
    {"e_real": 0.0}, {"e_real": 1.0}, {"release_height": 1e-300}, {"release_height": 1e3},
    {"crank_speed": 1e6, "controller": "open"}, {"crank_speed": -50.0, "controller": "open"},
    {"hr": ((0.0, 1e3),)}, {"hr": ((0.0, -1.0),)}, {"c1": Controller1Params(Kp=1e6)},
    {"mic_jitter": 1e6}, {"pot_noise": 1e6}, {"motor": Motor(alpha=1e6)},
]


@pytest.mark.parametrize("changes", HOSTILE_SETUPS, ids=[repr(c)[:50] for c in HOSTILE_SETUPS])
def test_simulate_with_a_hostile_setup_ends_finite_or_refuses_it(changes):
    try:
        setup = LiftingSetup(duration=1.0, **changes)
    except LifterError as err:
        assert "\n" not in str(err)
        return
    with _TimeLimit(60):
        result = simulate(setup)
    assert result.status in STATUSES
    for series in (result.t, result.plate_height, result.crank_angle, result.crank_speed, result.u):
        assert np.all(np.isfinite(series))


@settings(max_examples=40, deadline=None, derandomize=True)
@given(data=st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=64),
    st.just([]),
    st.just([0.0] * 10),
    st.just([1.0] * 4800),
), rate=st.sampled_from([0, -1, math.nan, math.inf, 1, 8000, 48000, 10**12]))
def test_analyze_refuses_hostile_audio_with_one_clear_message(data, rate):
    try:
        result = analyze(np.asarray(data, dtype=float), sample_rate=rate)
    except LifterError as err:
        assert str(err) and "\n" not in str(err)
        return
    assert result.restitution is None or math.isfinite(result.restitution.estimate)


CLI = [  # tests/test_cli_hostile.py drives every flag; here, one hostile value of each kind
    ("simulate", "--preset", "fig11", "--duration", "nan"),
    ("simulate", "--preset", "fig11", "--duration", "inf"),
    ("simulate", "--preset", "fig11", "--duration", "-1"),
    ("simulate", "--preset", "fig11", "--duration", "0"),
    ("simulate", "--preset", "fig11", "--duration", "1e300"),
    ("simulate", "--preset", "fig11", "--hr", "-1"),
    ("simulate", "--preset", "fig11", "--hr", "nan"),
    ("simulate", "--preset", "fig11", "--hr", "1e300"),
    ("simulate", "--preset", "nope"),
    ("analyze", "no-such-file.wav"),
    ("analyze", "no-such-file.wav", "--channel", "-1"),
    ("reproduce", "--chapter", "99"),
]


@pytest.mark.parametrize("argv", CLI, ids=[" ".join(a) for a in CLI])
def test_the_cli_refuses_a_hostile_option_in_one_line(argv):
    done = run_cli(*argv)
    assert done.returncode == 2, (done.returncode, done.stdout[-300:], done.stderr[-300:])
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr


# ----- formulas ----------------------------------------------------------------------------------
def _judged(out):
    """What a formula returns; one that returns a function (``ideal_crank``) by that function at 0.1 s."""
    return out(0.1) if callable(out) else out


@pytest.mark.parametrize("name", sorted(FORMULAS))
@FAST
@given(data=st.data())
def test_a_formula_is_finite_near_its_documented_call(name, data):
    fn = PUBLIC[name]
    bound, numbers = numbers_of(fn, *valid_call(name))
    changed = dict(bound.arguments)
    for param, field, _ in numbers:
        factor = data.draw(st.floats(0.8, 1.25), label=field or param)
        value = changed[param] if field is None else getattr(changed[param], field)
        scaled = type(value)(value * factor) if isinstance(value, float) else value  # counts stay counts
        changed[param] = scaled if field is None else dataclasses.replace(changed[param], **{field: scaled})
    b = inspect.BoundArguments(bound.signature, changed)
    out = _judged(fn(*b.args, **b.kwargs))
    assert all(np.all(np.isfinite(x)) for x in leaves(out)), out


@pytest.mark.parametrize("name", sorted(FORMULAS))
def test_a_formula_given_a_hostile_number_returns_without_raising(name):
    fn = PUBLIC[name]
    for label, _, make in hostile_calls(fn, *valid_call(name), numpy=True):
        with _TimeLimit(10), np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                a, k = make()
            except LifterError as err:  # a value object refused it at its constructor
                assert _names(label, str(err)), err
                continue
            try:
                _judged(fn(*a, **k))
            except LifterError as err:  # a stability formula's own range (e in (0, 1), the loop's working range)
                assert "\n" not in str(err), err


# ----- analyses and drawings ------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(ANALYSES))
def test_an_analysis_of_the_librarys_own_results_works_and_refuses_hostile_numbers_in_one_line(name):
    fn = PUBLIC[name]
    args, kwargs = valid_call(name)
    with _TimeLimit(60), warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        fn(*args, **kwargs)
        for label, bad, make in hostile_calls(fn, args, kwargs):
            if isinstance(bad, str):
                continue
            try:
                a, k = make()
            except LifterError as err:
                assert _names(label, str(err)), err
                continue
            try:
                fn(*a, **k)
            except LifterError as err:
                assert "\n" not in str(err), err


# ----- records, errors, constants -----------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(RECORDS))
def test_a_record_is_a_frozen_dataclass(name):
    cls = PUBLIC[name]
    assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen, name


@pytest.mark.parametrize("name", sorted(ERRORS))
def test_an_error_is_a_lifter_error(name):
    assert issubclass(PUBLIC[name], LifterError) or PUBLIC[name] is LifterError


@pytest.mark.parametrize("name", sorted(CONSTANTS))
def test_a_constant_holds_finite_numbers_strings_or_an_existing_folder(name):
    value = PUBLIC[name]
    if isinstance(value, Path):
        assert value.is_dir(), value
        return
    assert all(np.all(np.isfinite(x)) for x in leaves(value)), value
    assert not dataclasses.is_dataclass(value) or type(value).__dataclass_params__.frozen
