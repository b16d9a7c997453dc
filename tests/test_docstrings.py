"""Every public name of lifter_lib has a numpydoc docstring (the house rules).

Public = listed in a module's ``__all__``. Each subpackage's ``__init__`` and each top-level module
has one; an implementation module inside a subpackage has none, and its package re-exports what is
public. Private modules (``_num``) are left out. The rules:

* a function or method with parameters has a ``Parameters`` section that names every parameter
  (``a, b : float`` documents both; ``**changes`` documents ``changes``);
* one that returns a value (by its annotation, or a ``return`` with a value in its source) has a
  ``Returns`` (or ``Yields``) section;
* a class has a ``Parameters`` or ``Attributes`` section naming every field of a dataclass or
  NamedTuple (an enum: its members), and its public methods follow the rules for functions; a
  public property has a docstring;
* where the library implements an equation of the paper, the docstring names it
  (:data:`EQUATIONS`), and every equation a docstring cites exists in the paper (Eqs. 1-21).

Constants cannot carry a docstring and are not checked.
"""

from __future__ import annotations

import dataclasses
import enum
import importlib
import inspect
import pkgutil
import re
import textwrap
from functools import cached_property
from pathlib import Path

import pytest

import lifter_lib

HEADERS = {"Parameters", "Returns", "Yields", "Attributes", "Raises", "Notes", "Examples", "See Also",
           "Other Parameters", "Warns", "References"}
PAPER_EQUATIONS = range(1, 22)  # the paper numbers its equations 1 to 21


def _modules():
    names = ["lifter_lib"] + [m.name for m in pkgutil.walk_packages(lifter_lib.__path__, "lifter_lib.")]
    return [importlib.import_module(n) for n in sorted(names) if not any(p.startswith("_") for p in n.split("."))]


def _public():
    seen, out = set(), {}
    for mod in _modules():
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if id(obj) in seen or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if not getattr(obj, "__module__", "").startswith("lifter_lib"):
                continue
            seen.add(id(obj))
            out[f"{obj.__module__}.{obj.__qualname__}"] = obj
    return out


PUBLIC = _public()


# ----- reading a numpydoc docstring ---------------------------------------------------------------
def sections(doc: str) -> dict[str, list[str]]:
    """``{"Parameters": [lines...], ...}``: the body of each numpydoc section."""
    lines = doc.splitlines()
    out: dict[str, list[str]] = {}
    current = None
    i = 0
    while i < len(lines):
        a = lines[i].strip()
        b = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if a in HEADERS and b and set(b) == {"-"}:
            current = a
            out.setdefault(current, [])
            i += 2
            continue
        if current is not None:
            out[current].append(lines[i])
        i += 1
    return out


_ENTRY = re.compile(r"^(\*{0,2}[A-Za-z_]\w*(?:\s*,\s*\*{0,2}[A-Za-z_]\w*)*)\s*(?::.*)?$")


def documented_names(body: list[str]) -> set[str]:
    """The names a Parameters/Attributes section documents (its unindented entries)."""
    names = set()
    for line in textwrap.dedent("\n".join(body)).splitlines():
        if not line or line[0].isspace():
            continue
        m = _ENTRY.match(line.strip())
        if m:
            names |= {n.strip().lstrip("*") for n in m.group(1).split(",")}
    return names


def _returns_value(fn) -> bool:
    try:
        ann = inspect.signature(fn).return_annotation
    except (TypeError, ValueError):
        return False
    if ann in (None, "None"):
        return False
    if ann is not inspect.Signature.empty:
        return True
    try:
        src = textwrap.dedent(inspect.getsource(fn))
    except (OSError, TypeError):
        return False
    body = src.split('"""', 2)[-1] if src.count('"""') >= 2 else src
    return any(ln.strip().startswith("return ") and ln.strip() != "return None" for ln in body.splitlines())


def function_problems(fn, label: str) -> list[str]:
    doc = inspect.getdoc(fn) or ""
    if not doc.strip():
        return [f"{label}: no docstring"]
    try:
        params = [p for p in inspect.signature(fn).parameters.values() if p.name not in ("self", "cls")]
    except (TypeError, ValueError):
        params = []
    sec = sections(doc)
    out = []
    if params:
        if "Parameters" not in sec:
            out.append(f"{label}: no Parameters section")
        else:
            missing = [p.name for p in params if p.name not in documented_names(sec["Parameters"])]
            if missing:
                out.append(f"{label}: Parameters does not document {', '.join(missing)}")
    if _returns_value(fn) and not ({"Returns", "Yields"} & set(sec)):
        out.append(f"{label}: no Returns section")
    return out


def _fields(cls) -> list[str]:
    if dataclasses.is_dataclass(cls):
        return [f.name for f in dataclasses.fields(cls)]
    if issubclass(cls, tuple) and hasattr(cls, "_fields"):
        return list(cls._fields)
    if issubclass(cls, enum.Enum):
        return [m.name for m in cls]
    return []


def class_problems(cls, label: str) -> list[str]:
    doc = inspect.getdoc(cls) or ""
    if not doc.strip() or doc == inspect.getdoc(object):
        return [f"{label}: no docstring"]
    sec = sections(doc)
    out = []
    if not {"Parameters", "Attributes"} & set(sec):
        out.append(f"{label}: no Parameters or Attributes section")
    else:
        names = documented_names(sec.get("Parameters", []) + sec.get("Attributes", []))
        if not issubclass(cls, BaseException):
            missing = [f for f in _fields(cls) if f not in names]
            if not _fields(cls) and not dataclasses.is_dataclass(cls):  # a plain class: its __init__'s parameters
                try:
                    init = inspect.signature(cls.__init__)
                    missing = [p.name for p in init.parameters.values() if p.name != "self"
                               and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and p.name not in names]
                except (TypeError, ValueError):
                    missing = []
            if missing:
                out.append(f"{label}: Parameters/Attributes do not document {', '.join(missing)}")
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(member, (classmethod, staticmethod)):
            out += function_problems(member.__func__, f"{label}.{name}")
        elif inspect.isfunction(member):
            out += function_problems(member, f"{label}.{name}")
        elif isinstance(member, (property, cached_property)):
            fget = member.fget if isinstance(member, property) else member.func
            if not (inspect.getdoc(fget) or "").strip():
                out.append(f"{label}.{name}: property without a docstring")
    return out


def problems(obj, label: str) -> list[str]:
    return class_problems(obj, label) if inspect.isclass(obj) else function_problems(obj, label)


# ----- the paper's equations --------------------------------------------------------------------------
#: What each building block implements: its docstring must name it (the "one home per formula" table)
EQUATIONS = {
    "lifter_lib.machine.linkage.plate_motion": "Eq. 1",
    "lifter_lib.machine.linkage.plate_height": "Eq. 1",
    "lifter_lib.machine.linkage.rising_angle": "Eq. 1",
    "lifter_lib.machine.linkage.Linkage": "Eq. 1",
    "lifter_lib.machine.motor.propagate_crank": "Eq. 9",
    "lifter_lib.machine.motor.zoh_matrices": "Eq. 9",
    "lifter_lib.machine.motor.Motor": "Eq. 2",
    "lifter_lib.control.min_energy.coefficients": "Eq. 6",
    "lifter_lib.control.min_energy.plan_input": "Eq. 6",
    "lifter_lib.control.min_energy.plan_state": "Eqs. 7-8",
    "lifter_lib.control.min_energy.plan_energy": "Eq. 5",
    "lifter_lib.control.min_energy.held_input": "Eq. 6",
    "lifter_lib.control.min_energy.MinEnergyPlan": "Eqs. 6-8",
    "lifter_lib.control.rhc.updates_due": "Section 3.2",
    "lifter_lib.control.rhc.Controller2": "Eqs. 6-8",
    "lifter_lib.control.rhc.open_loop": "Eq. 6",
    "lifter_lib.control.rhc.constant_horizon": "Fig. 5a",
    "lifter_lib.control.rhc.shrinking_horizon": "Section 3.2",
    "lifter_lib.control.rhc.Scenario": "Section 3.3",
    "lifter_lib.control.controller1.next_targets": "Eqs. 10-21",
    "lifter_lib.control.controller1.step": "Eqs. 10-21",
    "lifter_lib.control.controller1.feedforward_speed": "Eq. 15",
    "lifter_lib.control.controller1.choose_revolution": "Eq. 5",
    "lifter_lib.control.controller1.Targets": "Eq. 19",
    "lifter_lib.ball.flight.flight": "Section 4",
    "lifter_lib.ball.flight.flight_time": "Eq. 11",
    "lifter_lib.ball.flight.launch_speed": "Eq. 14",
    "lifter_lib.ball.flight.desired_interval": "Eq. 16",
    "lifter_lib.ball.impact.impact": "Eq. 12",
    "lifter_lib.sim.stages.plate_at": "Eq. 1",
    "lifter_lib.sim.simulator.simulate": "Section",
    "lifter_lib.stability.open_loop.impact_jacobian": "Eq. 13",
    "lifter_lib.stability.bounce_map.bounce_map": "Eqs. 10-21",
}

_CITED = re.compile(r"\bEqs?\.\s*(\d+)(?:\s*[-–]\s*(\d+))?")


def cited_equations(doc: str) -> list[int]:
    out = []
    for m in _CITED.finditer(doc):
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) else a
        out += list(range(a, b + 1)) if b >= a else [a, b]
    return out


def public_names() -> set[int]:
    """Every public name, constants included: one entry per object, however many modules list it."""
    return {id(getattr(mod, n)) for mod in _modules() for n in getattr(mod, "__all__", ())
            if not inspect.ismodule(getattr(mod, n))}


def test_the_public_api_is_small():
    assert "lifter_lib.control.min_energy.coefficients" in PUBLIC
    assert "lifter_lib.machine.linkage.plate_motion" in PUBLIC
    assert len(public_names()) <= 100, len(public_names())
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert f"({len(public_names())} in all" in readme, "README.md gives another count of public names"


def test_every_package_and_top_level_module_declares_its_public_names():
    missing = [m.__name__ for m in _modules() if not hasattr(m, "__all__")
               and (hasattr(m, "__path__") or m.__name__.count(".") == 1)]
    assert not missing, missing


def _resolve(name):
    module, _, qual = name.rpartition(".")
    return getattr(importlib.import_module(module), qual)


def test_the_section_reader():
    doc = "Summary.\n\nParameters\n----------\na, b : float\n    Two.\n**kw\n    More.\n\nReturns\n-------\nfloat\n"
    sec = sections(doc)
    assert set(sec) == {"Parameters", "Returns"}
    assert documented_names(sec["Parameters"]) == {"a", "b", "kw"}
    assert cited_equations("Eq. 1, Eqs. 7-8 and Eq. 21") == [1, 7, 8, 21]


@pytest.mark.parametrize("name", list(PUBLIC))
def test_numpydoc(name):
    found = problems(PUBLIC[name], name)
    assert not found, "\n".join(found)


@pytest.mark.parametrize("name", sorted(EQUATIONS))
def test_building_blocks_name_their_equation(name):
    doc = inspect.getdoc(_resolve(name)) or ""
    assert EQUATIONS[name] in doc, f"{name} implements {EQUATIONS[name]} but its docstring does not say so"


def test_every_cited_equation_exists_in_the_paper():
    bad = []
    for name, obj in PUBLIC.items():
        docs = [inspect.getdoc(obj) or ""]
        if inspect.isclass(obj):
            docs += [inspect.getdoc(m) or "" for k, m in vars(obj).items() if not k.startswith("_") and callable(m)]
        for doc in docs:
            bad += [f"{name}: Eq. {n}" for n in cited_equations(doc) if n not in PAPER_EQUATIONS]
    assert not bad, f"equations the paper does not have: {bad}"


def test_no_function_is_longer_than_60_lines():
    """No function or method of lifter_lib, public or private, is longer than 60 lines (docstring included)."""
    import ast
    from pathlib import Path

    root = Path(lifter_lib.__file__).parent
    long = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > 60:
                    long.append(f"{path.relative_to(root.parent)}:{node.lineno} {node.name} ({lines} lines)")
    assert not long, long


def test_the_library_stays_small_and_plain():
    """At most 14,000 lines; errors.py at most 150; no pytest inside; no module with both ``f`` and ``_f``."""
    import ast
    from pathlib import Path

    files = sorted(Path(lifter_lib.__file__).parent.rglob("*.py"))
    assert sum(len(f.read_text().splitlines()) for f in files) <= 14_000
    assert len((Path(lifter_lib.__file__).parent / "errors.py").read_text().splitlines()) <= 150
    twins, pytest_users = [], []
    for f in files:
        tree = ast.parse(f.read_text())
        if any(isinstance(n, (ast.Import, ast.ImportFrom)) and "pytest" in ast.unparse(n) for n in ast.walk(tree)):
            pytest_users.append(f.name)
        defs = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
        twins += [f"{f.name}: {d}" for d in defs if not d.startswith("_") and f"_{d}" in defs]
    assert not pytest_users and not twins, (pytest_users, twins)
