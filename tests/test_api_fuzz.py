"""A property-based test of the whole public API with hostile values (issue 14, item 3).

Every name in the ``__all__`` of every lifter_lib module (a module without ``__all__``: every
public function and class it defines) is called with the valid arguments of
tests/api_fuzz_cases.py, one or two of them replaced by a hostile value: NaN, +-inf, 0,
negatives, tiny and huge numbers, wrong types, empty and malformed arrays (hypothesis draws them,
and random floats, integers and arrays). For a class, the constructor is fuzzed, then every
public property and method of a valid instance, and of every instance a hostile constructor call
produced.

Each call must, within its time limit (a timer signal; a longer call is a hang):

* raise :class:`lifter_lib.LifterError` (one clear line), or
* return finite values (every float, array, tuple, list, dict and dataclass field in the result;
  a field whose docstring documents NaN or infinity is listed in its case), and, when the
  hostile value has the same kind as the valid one (a float for a float), a result of the same
  structure as the valid call's (types, tuple lengths, array dimensions).

A callable argument (a gap function, a student's Controller 1, a writer) is replaced by callables
that *return* bad values; a callable that raises is the caller's own error and propagates.

``LIFTER_FUZZ_EXAMPLES`` sets the examples per name (default 6, about half a minute). The examples
are the same on every run (hypothesis derandomized), so the suite is repeatable; set
``LIFTER_FUZZ_RANDOM=1`` to draw fresh ones, e.g. ``LIFTER_FUZZ_RANDOM=1 LIFTER_FUZZ_EXAMPLES=200
python -m pytest tests/test_api_fuzz.py`` before a release. Every failure found so is fixed in the
library, never excluded here.
"""

from __future__ import annotations

import dataclasses
import enum
import importlib
import inspect
import math
import os
import pkgutil
import signal
import sys
import tempfile
import types
import warnings
from pathlib import Path

import api_fuzz_cases as C
import numpy as np
import pytest
from api_fuzz_cases import hostile_values
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import lifter_lib
from lifter_lib.errors import LifterError
from lifter_lib.machine.linkage import Linkage

EXAMPLES = int(os.environ.get("LIFTER_FUZZ_EXAMPLES", "6"))
RANDOM = bool(os.environ.get("LIFTER_FUZZ_RANDOM"))  # fresh examples each run (default: the same ones)

# ----- the public API ---------------------------------------------------------------------------------


def public_modules():
    """Every lifter_lib module but the private ones (``_num``, ``__main__``)."""
    names = ["lifter_lib"] + [m.name for m in pkgutil.walk_packages(lifter_lib.__path__, "lifter_lib.")]
    out = []
    for n in sorted(names):
        if any(part.startswith("_") for part in n.split(".")):
            continue
        out.append(importlib.import_module(n))
    return out


def public_names(mod) -> list[str]:
    names = getattr(mod, "__all__", None)
    if names is None:
        names = [k for k, v in vars(mod).items() if not k.startswith("_")
                 and (inspect.isfunction(v) or inspect.isclass(v)) and v.__module__ == mod.__name__]
    return list(names)


def public_objects() -> dict:
    """``{"module.qualname": object}`` for every public function and class (each once)."""
    seen, out = set(), {}
    for mod in public_modules():
        for name in public_names(mod):
            obj = getattr(mod, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or id(obj) in seen:
                continue
            if not getattr(obj, "__module__", "").startswith("lifter_lib"):
                continue
            seen.add(id(obj))
            out[f"{obj.__module__}.{obj.__qualname__}"] = obj
    return out


def public_members(cls) -> dict:
    """The class's own public methods (``"method"``) and properties (``"property"``)."""
    out = {}
    for klass in cls.__mro__:
        if not klass.__module__.startswith("lifter_lib"):
            continue
        for name, member in vars(klass).items():
            if name.startswith("_") or name in out:
                continue
            if isinstance(member, (property, _cached_property_type())):
                out[name] = "property"
            elif inspect.isfunction(member) or isinstance(member, (classmethod, staticmethod)):
                out[name] = "method"
    return out


def _cached_property_type():
    from functools import cached_property

    return cached_property


PUBLIC = public_objects()


CASES = C.cases()


def targets() -> list[str]:
    """Every name the fuzz test calls: functions, classes and their methods."""
    out = []
    for name, obj in PUBLIC.items():
        out.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            out += [f"{obj.__name__}.{m}" for m, kind in public_members(obj).items() if kind == "method"]
    return out


TARGETS = targets()

# ----- running one call -----------------------------------------------------------------------------
class CallTimeout(BaseException):
    """Raised by the timer signal inside a call that takes too long (a BaseException, so that no
    ``except Exception`` in the library swallows it)."""


def _alarm(signum, frame):
    raise CallTimeout()


#: Wall-clock slack when the suite shares the cores (a pytest-xdist worker, with the browser test
#: and notebook kernels beside it): each call's limit is multiplied by this. A hang never returns.
SLACK = 3.0 if os.environ.get("PYTEST_XDIST_WORKER") else 1.0


def run(fn, args: tuple, kwargs: dict, limit: float):
    """``("ok", value)``, ``("lifter", exc)``, ``("error", exc)`` or ``("timeout", None)``."""
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, limit * SLACK)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return "ok", fn(*args, **kwargs)
    except CallTimeout:
        return "timeout", None
    except LifterError as exc:
        return "lifter", exc
    except Exception as exc:  # noqa: BLE001 - every other exception is the failure we look for
        return "error", exc
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        import matplotlib.pyplot as plt

        plt.close("all")


class _Cwd:
    """Run inside a fresh temporary folder (relative paths of a call land there)."""

    def __enter__(self):
        self.old = os.getcwd()
        self.tmp = tempfile.TemporaryDirectory(prefix="lifter-fuzz-")
        os.chdir(self.tmp.name)
        return Path(self.tmp.name)

    def __exit__(self, *exc):
        os.chdir(self.old)
        self.tmp.cleanup()


# ----- checking a result ----------------------------------------------------------------------------
def nonfinite(value, path: str, allowed: set, seen=None) -> list[str]:
    """Paths of the non-finite numbers in ``value`` that are not documented (``allowed``)."""
    seen = set() if seen is None else seen
    if path in allowed or id(value) in seen or value is None:
        return []
    if isinstance(value, (bool, np.bool_, enum.Enum, str, bytes, int, np.integer)):
        return []
    if isinstance(value, (float, np.floating, complex, np.complexfloating)):
        return [] if np.isfinite(value) else [f"{path} = {value}"]
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            return [] if np.all(np.isfinite(value)) else [f"{path} holds {value[~np.isfinite(value)][:3]}"]
        if value.dtype.kind == "O":
            seen.add(id(value))
            return [p for i, v in enumerate(value.ravel()) for p in nonfinite(v, f"{path}[{i}]", allowed, seen)]
        return []
    seen.add(id(value))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        cls = type(value).__name__
        return [p for f in dataclasses.fields(value)
                for p in nonfinite(getattr(value, f.name), f"{cls}.{f.name}", allowed, seen)]
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in nonfinite(v, f"{path}[{k!r}]", allowed, seen)]
    if isinstance(value, (list, tuple)):
        return [p for i, v in enumerate(value) for p in nonfinite(v, f"{path}[{i}]", allowed, seen)]
    return []


def structure(value, depth: int = 0):
    """The shape of a result: types, tuple lengths and array dimensions (lists by element type)."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return "bool"
    if isinstance(value, enum.Enum):
        return type(value).__name__
    if isinstance(value, (int, np.integer)):
        return "int"
    if isinstance(value, (float, np.floating)):
        return "float"
    if isinstance(value, np.ndarray):
        return ("float" if value.ndim == 0 and value.dtype.kind == "f" else ("array", value.ndim))
    if isinstance(value, tuple) and depth < 3 and not hasattr(value, "_fields"):
        return ("tuple", tuple(structure(v, depth + 1) for v in value))
    return type(value).__name__


def same_structure(a, b) -> bool:
    if a is None or b is None:
        return True  # a documented "nothing" (e.g. no hit in the interval)
    if isinstance(a, tuple) and isinstance(b, tuple) and len(a) == len(b) and a[0] == b[0] == "tuple":
        return len(a[1]) == len(b[1]) and all(same_structure(x, y) for x, y in zip(a[1], b[1], strict=True))
    return a == b


def kind(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "bool"
    if isinstance(v, (int, np.integer)):
        return "int"
    if isinstance(v, (float, np.floating)):
        return "float"
    return "other"


# ----- the cases --------------------------------------------------------------------------------------
def case_for(name: str) -> C.Case:
    assert name in CASES, f"{name} has no valid call in tests/api_fuzz_cases.py"
    return CASES[name]


def short_name(name: str) -> str:
    """``"mean_apex"`` for a function, ``"Class"`` for a class, ``"Class.method"`` for a method."""
    return PUBLIC[name].__qualname__ if name in PUBLIC else name


def callable_for(name: str, case: C.Case):
    """The object to call: the public function or class, or a bound method of a fresh instance."""
    if name in PUBLIC:
        return PUBLIC[name]
    cls_name, method = name.split(".")
    if case.target is not None:
        return case.target()
    return getattr(C.INSTANCES[cls_name](), method)


def arguments_for(name: str, case: C.Case) -> dict:
    """The valid arguments; for a record class without listed ones, the fields of a valid instance."""
    kwargs = case.arguments()
    obj = PUBLIC.get(name)
    if kwargs or not inspect.isclass(obj):
        return kwargs
    inst = C.INSTANCES[obj.__name__]()
    if dataclasses.is_dataclass(obj):
        return {f.name: getattr(inst, f.name) for f in dataclasses.fields(obj) if f.init}
    if hasattr(inst, "_asdict"):
        return dict(inst._asdict())
    return kwargs


def parameters(name: str, fn, kwargs: dict) -> list[str]:
    """The parameters fuzzed: those of the valid call and every other named parameter."""
    names = list(kwargs)
    if inspect.isclass(fn) and issubclass(fn, (enum.Enum, BaseException)):
        return names  # the enum's functional API and the exception's *args are not this class's own
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return names
    for p in sig.parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) or p.name in names:
            continue
        names.append(p.name)
    return names


def split(kwargs: dict):
    """``(args, kwargs)``: the ``"*args"`` entry (an exception's message) becomes positional."""
    if "*args" not in kwargs:
        return (), kwargs
    kwargs = dict(kwargs)
    a = kwargs.pop("*args")
    return (tuple(a) if isinstance(a, (list, tuple)) else (a,)), kwargs


@dataclasses.dataclass
class Baseline:
    status: str
    value: object


_BASELINES: dict[str, Baseline] = {}


def baseline(name: str) -> Baseline:
    """The valid call's result (once per name)."""
    if name not in _BASELINES:
        case = case_for(name)
        with _Cwd():
            fn = callable_for(name, case)
            args, kwargs = split(arguments_for(name, case))
            status, value = run(fn, args, kwargs, case.limit * 3)
        _BASELINES[name] = Baseline(status, value)
    return _BASELINES[name]


def _method_of_class(name: str):
    """``Class.method`` with the signature a fresh instance's bound method has, without building
    the instance (some build figures or run simulations): :func:`parameters` reads only that."""
    cls_name, method = name.split(".")
    cls = next(obj for obj in PUBLIC.values() if inspect.isclass(obj) and obj.__name__ == cls_name)
    raw = inspect.getattr_static(cls, method)
    return types.MethodType(raw, object()) if inspect.isfunction(raw) else getattr(cls, method)


def _fuzz_plan(name: str):
    """(case, parameter names) of a target, worked out in a temporary folder."""
    case = case_for(name)
    with _Cwd():
        fn = callable_for(name, case) if name in PUBLIC or case.target is not None else _method_of_class(name)
        return case, parameters(name, fn, arguments_for(name, case))


PLANS = {name: _fuzz_plan(name) for name in TARGETS if name in CASES}


def verdict(name: str, status: str, value, case: C.Case, same_kind: bool, what: str) -> str | None:
    """A failure message, or None when the call behaved."""
    if status == "timeout":
        return f"{what}: no answer within {case.limit * SLACK:g} s (a hang)"
    if status == "error":
        return f"{what}: raised {type(value).__name__}: {str(value)[:300]}"
    if status == "lifter":
        msg = str(value)
        if not msg.strip() or "\n" in msg.strip():
            return f"{what}: LifterError without a one-line message: {msg!r}"
        return None
    bad = nonfinite(value, short_name(name), set(case.nonfinite))
    if bad:
        return f"{what}: returned non-finite values: {'; '.join(bad[:4])}"
    if same_kind:
        ref = baseline(name)
        if ref.status == "ok" and not same_structure(structure(ref.value), structure(value)):
            return f"{what}: returned {structure(value)}, the valid call returns {structure(ref.value)}"
    return None


def describe(v) -> str:
    r = " ".join(repr(v).split())
    return r if len(r) < 80 else r[:77] + "..."


#: properties documented to give infinity or NaN (checked against their docstrings)
PROPERTY_NONFINITE = {"Ball.terminal_speed": ("Ball.terminal_speed",),
                      "GainScaleScan.spectral_radius": ("GainScaleScan.spectral_radius",)}


def check_instance(obj, cls_name: str, what: str) -> list[str]:
    """Every property and method (with its valid arguments) of an instance a call returned."""
    problems = []
    for member, k in public_members(type(obj)).items():
        full = f"{cls_name}.{member}"
        if k == "property":
            case = C.Case(nonfinite=PROPERTY_NONFINITE.get(full, ()))
            status, value = run(lambda m=member: getattr(obj, m), (), {}, 5.0)
            msg = verdict(full, status, value, case, False, f"{what} then .{member}")
        elif full in CASES and CASES[full].target is None:  # (a target of its own needs its own instance)
            case = CASES[full]
            args, kwargs = split(case.arguments())
            status, value = run(getattr(obj, member), args, kwargs, case.limit)
            msg = verdict(full, status, value, case, False, f"{what} then .{member}({describe(kwargs)})")
        else:
            continue
        if msg:
            problems.append(msg)
    return problems


def _is_class(name: str) -> bool:
    obj = PUBLIC.get(name)
    return inspect.isclass(obj) and not issubclass(obj, (BaseException, enum.Enum))


# ----- the tests ----------------------------------------------------------------------------------------
def test_the_api_is_found():
    assert "lifter_lib.control.min_energy.coefficients" in PUBLIC
    assert "lifter_lib.sim.simulator.simulate" in PUBLIC
    assert "Linkage.theta_from_height" in TARGETS
    assert len(TARGETS) > 200


def test_every_public_name_has_a_valid_call():
    missing = [t for t in TARGETS if t not in CASES]
    assert not missing, f"no valid call in tests/api_fuzz_cases.py for: {missing}"
    stale = [n for n in CASES if n not in TARGETS]
    assert not stale, f"tests/api_fuzz_cases.py has calls for names that are not public: {stale}"
    classes = {obj.__name__ for obj in PUBLIC.values() if inspect.isclass(obj)}
    assert not classes - set(C.INSTANCES), f"no valid instance for {classes - set(C.INSTANCES)}"


@pytest.mark.parametrize("name", TARGETS)
def test_valid_call(name):
    """Each valid call of the table works and returns finite values (the reference of the fuzz)."""
    case = case_for(name)
    ref = baseline(name)
    msg = verdict(name, ref.status, ref.value, case, False, f"valid call {name}")
    assert ref.status == "ok" and msg is None, msg or f"valid call {name} raised {ref.value!r}"


def test_documented_nonfinite_fields():
    """Every NaN or infinity a case allows is documented where it comes from: the docstring of the
    function, method or property, or (for a field) of its class, says NaN or inf."""
    missing = []
    classes = {obj.__name__: obj for obj in PUBLIC.values() if inspect.isclass(obj)}
    paths = [(name, p) for name, case in CASES.items() for p in case.nonfinite]
    paths += [(p, p) for p in PROPERTY_NONFINITE]
    for name, path in paths:
        owner, _, attr = path.partition(".")
        if owner in classes:
            member = inspect.getattr_static(classes[owner], attr, None) if attr else None
            if isinstance(member, (property, _cached_property_type())):
                member = member.fget if isinstance(member, property) else member.func
            doc = inspect.getdoc(member if callable(member) else classes[owner]) or ""
        else:
            doc = inspect.getdoc(PUBLIC[name]) or ""
        if "NaN" not in doc and "inf" not in doc:
            missing.append(f"{name}: {path}")
    assert not missing, f"non-finite results allowed but not documented: {missing}"


WITH_PARAMS = [n for n in TARGETS if n in PLANS and PLANS[n][1]]
WITHOUT_PARAMS = [n for n in TARGETS if n in PLANS and not PLANS[n][1]]


@pytest.fixture(autouse=True)
def _program_name(monkeypatch):
    """``cli.main(None)`` reads sys.argv: let it see only a program name, not pytest's options."""
    monkeypatch.setattr(sys, "argv", ["lifter"])


@pytest.mark.parametrize("name", WITH_PARAMS)
@settings(max_examples=EXAMPLES, deadline=None, database=None, suppress_health_check=list(HealthCheck),
          phases=(Phase.explicit, Phase.generate), derandomize=not RANDOM)  # no shrinking: a hang would be re-run many times
@given(data=st.data())
def test_hostile_values(name, data):
    """One or two arguments of the valid call replaced by hostile values."""
    case, params = PLANS[name]
    chosen = data.draw(st.lists(st.sampled_from(params), min_size=1, max_size=min(2, len(params)), unique=True),
                       label="parameters")
    with _Cwd():
        fn = callable_for(name, case)
        kwargs = arguments_for(name, case)
        valid = dict(kwargs)
        for p in chosen:
            kwargs[p] = data.draw(case.strategies.get(p, hostile_values()), label=p)
        same = all(p in valid and kind(valid[p]) == kind(kwargs[p]) != "other" for p in chosen)
        what = f"{name}({', '.join(f'{p}={describe(kwargs[p])}' for p in chosen)})"
        args, kw = split(kwargs)
        status, value = run(fn, args, kw, case.limit)
        msg = verdict(name, status, value, case, same, what)
        assert msg is None, msg
        if status == "ok" and _is_class(name):
            problems = check_instance(value, PUBLIC[name].__name__, what)
            assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", WITHOUT_PARAMS)
def test_calls_without_parameters(name):
    """A name without parameters: its one call (and the instance it returns) must behave."""
    case = case_for(name)
    with _Cwd():
        status, value = run(callable_for(name, case), (), {}, case.limit)
        msg = verdict(name, status, value, case, False, f"{name}()")
        assert msg is None, msg
        if status == "ok" and _is_class(name):
            problems = check_instance(value, PUBLIC[name].__name__, f"{name}()")
            assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", [n for n in PUBLIC if _is_class(n)])
def test_properties_and_methods_of_a_valid_instance(name):
    cls = PUBLIC[name]
    with _Cwd():
        obj = C.INSTANCES[cls.__name__]()
        problems = check_instance(obj, cls.__name__, f"valid {cls.__name__}")
    assert not problems, "\n".join(problems)


def test_cli_main_does_not_read_pytest_arguments(monkeypatch):
    """``main(None)`` reads sys.argv; under the fuzz test it sees only the program name."""
    monkeypatch.setattr(sys, "argv", ["lifter"])
    from lifter_lib.cli import main

    assert main(None) == 0


# ----- the cases issue 14 lists, one by one -----------------------------------------------------------
def _refused(fn, *words):
    """``fn()`` raises one LifterError line that contains every word (the parameter and the rule)."""
    with pytest.raises(LifterError) as info:
        fn()
    msg = str(info.value)
    assert "\n" not in msg.strip() and all(w in msg for w in words), msg
    return msg


def test_issue14_constant_horizon_with_a_huge_update_interval_gives_a_run():
    from lifter_lib.control.rhc import FIG6, constant_horizon

    run = constant_horizon(FIG6.plant(), FIG6.x0, FIG6.yT, FIG6.vT, FIG6.T, dh=1e9, horizon=2e9)
    assert len(run.replans) == 1 and np.all(np.isfinite(run.speed))  # one plan: dh is longer than the run
    # a plan over 2e9 s asks for almost nothing: the crank coasts on from its initial speed
    assert abs(run.speed[-1] - FIG6.x0[1] * math.exp(-FIG6.alpha * FIG6.T)) < 1e-6


def test_issue14_feedforward_speed_refuses_a_negative_restitution():
    from lifter_lib.control.controller1 import feedforward_speed

    _refused(lambda: feedforward_speed(0.3, 0.03, -2.0, -1), "restitution e", "(0, 1]")


def test_issue14_zero_gravity_is_refused_by_the_open_loop_analysis():
    from lifter_lib.stability.open_loop import crank_period1, impact_jacobian

    _refused(lambda: impact_jacobian(0.63, -1.0, g=0), "gravity g", "> 0")
    _refused(lambda: crank_period1(19.0, g=0), "gravity g", "> 0")


def test_issue14_crank_window_refuses_a_negative_number_of_revolutions():
    from lifter_lib.stability.open_loop import crank_window

    _refused(lambda: crank_window(n=-1), "n (revolutions per bounce)", "whole number in [1,")


def test_issue14_a_rod_too_long_for_its_crank_is_refused():
    _refused(lambda: Linkage(L2=1e200).stroke, "L2", "1e+100")
    _refused(lambda: Linkage(L2=1e7), "rod L2", "times the crank")


def test_issue14_map_vs_simulator_refuses_nan_amplitude_and_zero_interval():
    from lifter_lib.stability.fits import map_vs_simulator

    _refused(lambda: map_vs_simulator(amplitude=math.nan), "amplitude", "finite")
    _refused(lambda: map_vs_simulator(every=0), "every", "> 0")


def test_issue14_choose_revolution_returns_at_once_or_refuses():
    from lifter_lib.control.controller1 import choose_revolution

    status, value = run(lambda: choose_revolution(0.2, 1e20, 10.0, 10.0, 0.5), (), {}, 2.0)
    assert status == "lifter" and "theta_now" in str(value), (status, value)
    status, value = run(lambda: choose_revolution(0.2, 1e8, 10.0, 10.0, 0.5), (), {}, 2.0)
    assert status == "ok" and value > 1e8 and math.isclose(math.remainder(value - 0.2, 2 * math.pi), 0.0, abs_tol=1e-6)


def test_issue14_launch_speed_for_round_trip_refuses_nan():
    from lifter_lib.ball import Ball

    for ball in (Ball(), Ball(drag=True)):
        _refused(lambda b=ball: b.launch_speed_for_round_trip(math.nan), "flight time T", "finite")


def test_issue14_a_nan_measurement_is_refused_before_controller1_sees_it():
    from lifter_lib.control.controller1 import Measurement

    _refused(lambda: Measurement(0.3, math.nan, 0.5, 1.0, 10.0, 0.25), "Measurement.Y", "not finite")


def test_issue14_a_horizon_too_short_for_eq6_is_refused():
    from lifter_lib.control.min_energy import coefficients

    _refused(lambda: coefficients(0, 0, 1, 1, 1e-200), "horizon T", "too short")


def test_issue14_a_channels_first_recording_is_named():
    from lifter_lib.sound.loading import load_recording

    _refused(lambda: load_recording(np.zeros((2, 48_000)), sample_rate=48_000), "channels", "transpose")


def test_issue14_open_control_at_rest_reports_resting():
    from lifter_lib.sim import preset, simulate

    r = simulate(preset("open-loop", crank_speed=0.0, duration=3.0))
    assert r.status == "resting" and r.lost_time is None
