"""The student's parts, read from the chapters they saved (the capstone, Chapter 9).

:func:`load` runs the top-level ``def`` statements of each chapter's solution cells in a fresh
namespace (``np``, ``math``, the earlier chapters' parts, the chapter's imports without the
library's answers). A part that is not written yet, or that uses a name defined elsewhere in the
chapter, gives one line naming the chapter, exercise, function and name (:class:`PartNotReady`).
"""

from __future__ import annotations

import ast
import builtins
import math
import re
import symtable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LifterError
from ..sim import simulate
from .chapters import read_notebook
from .checks._student import NotSolvedYet

#: (chapter file, the functions the capstone takes from it), in reading order.
PARTS = (
    ("01-the-lifting-machine.ipynb", ("plate_height",)),
    ("02-minimum-energy-control.ipynb", ("plan",)),
    ("03-receding-horizon.ipynb", ("rh_controller",)),
    ("05-ball-and-plate.ipynb", ("my_flight", "my_impact", "my_next_hit")),
    ("06-controller-1-and-lifting.ipynb", ("my_controller1",)),
)

#: Library functions that do an exercise's job: a chapter's import of them is left out.
REFERENCES = frozenset({
    "plate_motion", "plate_state", "plate_at", "MinEnergyPlan", "coefficients", "plan_input", "held_input",
    "shrinking_horizon", "Controller2", "controller2", "next_targets", "flight", "impact", "next_hit",
    "simulate",
})

#: simulate's keyword -> the part that fills it.
KEYWORDS = {"controller1": "my_controller1", "controller2": "rh_controller", "flight": "my_flight",
            "impact": "my_impact", "next_hit": "my_next_hit"}

_EXERCISE = re.compile(r"\*\*Exercise\s+(\d+\.\d+)")
_MODULE = "lifter_student_parts"


class PartNotReady(NotSolvedYet):
    """A part the capstone needs is not ready in ``chapter`` (its ``exercise``): ``what`` and ``why``."""

    def __init__(self, chapter: str, exercise: str, what: str, why: str):
        self.chapter, self.exercise, self.what, self.why = chapter, exercise, what, why
        ex = f", Exercise {exercise}" if exercise else ""
        Exception.__init__(self, f"Your lifter needs `{what}` from {chapter}{ex}: {why}. Fix it there, save "
                                 "the notebook (Ctrl+S), then run this cell again.")


@dataclass
class Chapter:
    """One chapter's solution namespace: its ``exercises`` and ``problems`` by function name, and the
    chapter functions each function's body reads (``uses``)."""

    name: str
    namespace: dict
    exercises: dict = field(default_factory=dict)
    problems: dict = field(default_factory=dict)
    uses: dict = field(default_factory=dict)

    def part(self, what: str):
        """The student's function ``what``, or :class:`PartNotReady` saying why not (its own problem,
        or that of a chapter function it reaches)."""
        fn = self.namespace.get(what)
        if not callable(fn):
            raise PartNotReady(self.name, self.exercises.get(what, ""), what, "the chapter has no function "
                               f"`{what}` in its exercises (an older copy of the chapter?)")
        seen, todo = [], [what]
        while todo:
            name = todo.pop(0)
            if name in seen:
                continue
            seen.append(name)
            if name in self.problems:
                raise PartNotReady(self.name, self.exercises.get(name, self.exercises.get(what, "")), what,
                                   self.problems[name] if name == what else f"it calls `{name}`, which "
                                   f"{self.problems[name]}")
            todo += [n for n in self.uses.get(name, ()) if n in self.namespace or n in self.problems]
        return fn


def _global_names(node: ast.FunctionDef) -> list[str]:
    """The global names the function's body reads (its nested functions' included)."""
    table = symtable.symtable(ast.unparse(node), "<part>", "exec").get_children()[0]
    found, todo = [], [table]
    while todo:
        t = todo.pop()
        todo.extend(t.get_children())
        found += [s.get_name() for s in t.get_symbols()
                  if s.is_global() and s.is_referenced() and s.get_name() not in found]
    return found


def _is_stub(node: ast.FunctionDef) -> bool:
    """The body still raises NotImplementedError (the student version's stub)."""
    for n in ast.walk(node):
        if isinstance(n, ast.Raise) and n.exc is not None:
            target = n.exc.func if isinstance(n.exc, ast.Call) else n.exc
            if isinstance(target, ast.Name) and target.id == "NotImplementedError":
                return True
    return False


def _imports_and_solutions(nb):
    """The chapter's import statements (without the library's answers) and its solution functions,
    each with the exercise of the last ``**Exercise N.M`` before it."""
    imports, defs, exercise = [], [], ""
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            exercise = ([exercise] + _EXERCISE.findall(cell.source))[-1]
        if cell.cell_type != "code":
            continue
        code = "\n".join("" if ln.lstrip().startswith(("%", "!")) else ln for ln in cell.source.splitlines())
        try:
            tree = ast.parse(code)
        except SyntaxError:
            continue
        solution = "solution" in cell.get("metadata", {}).get("tags", []) or "checks.check(" in cell.source
        for node in tree.body:
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lifter_lib"):
                node.names = [a for a in node.names if (a.asname or a.name) not in REFERENCES]
                if node.names:
                    imports.append(node)
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                imports.append(node)
            elif isinstance(node, ast.FunctionDef) and solution:
                defs.append((node, exercise))
    return imports, defs


def _run(node, ns: dict, path: Path) -> None:
    """Run one statement of the chapter at ``path`` in ``ns``."""
    exec(compile(ast.Module([node], []), str(path), "exec"), ns)  # noqa: S102 - the student's own chapter


def load_chapter(path, base: dict | None = None, elsewhere: dict | None = None) -> Chapter:
    """The solution namespace of the chapter saved at ``path``, on top of ``base`` (the earlier parts);
    ``elsewhere`` maps an earlier part that is not ready to its chapter, for the message."""
    path, elsewhere = Path(path), elsewhere or {}
    if not path.is_file():
        raise LifterError(f"{path.name} is not in {path.parent}: the capstone reads your chapters from the "
                          "folder of this notebook (open it from there)")
    imports, defs = _imports_and_solutions(read_notebook(path))
    ns = {"__name__": _MODULE, "np": np, "math": math, **(base or {})}
    for node in imports:
        try:
            _run(node, ns, path)
        except Exception:  # noqa: BLE001, S112 - an import the parts do not need (a widget library, ...)
            continue
    chapter = Chapter(path.name, ns)
    for node, exercise in defs:
        chapter.exercises.setdefault(node.name, exercise)
        chapter.uses[node.name] = _global_names(node)
        if _is_stub(node):
            chapter.problems[node.name] = "is not written yet (it still raises NotImplementedError)"
        try:
            _run(node, ns, path)
        except NameError as exc:  # a default value that names a variable of the chapter
            chapter.problems[node.name] = f"uses `{exc.name}`, which is defined elsewhere in the chapter"
    for node, _ in defs:
        missing = [n for n in chapter.uses[node.name] if n not in ns and not hasattr(builtins, n)]
        if node.name in chapter.problems or not missing:
            continue
        if missing[0] in elsewhere:
            chapter.problems[node.name] = f"calls `{missing[0]}`, which is not ready yet in {elsewhere[missing[0]]}"
        else:
            chapter.problems[node.name] = (f"uses `{missing[0]}`, which is defined elsewhere in the chapter "
                                           "(outside its exercises): define it inside the function")
    return chapter


@dataclass
class Parts:
    """The student's parts for the capstone: the loaded ``chapters``, the parts that are ``ready`` and
    the :class:`PartNotReady` of each that is not (``problems``); ``parts.my_flight`` is one part."""

    chapters: dict
    ready: dict
    problems: dict

    def __getattr__(self, name):
        if name in ("chapters", "ready", "problems"):
            raise AttributeError(name)
        if name in self.ready:
            return self.ready[name]
        if name in self.problems:
            raise self.problems[name]
        raise AttributeError(f"the capstone takes no part named {name!r}")

    def get(self, name: str):
        """The part ``name``, or a stand-in that raises its :class:`PartNotReady` when called."""
        if name in self.ready:
            return self.ready[name]
        problem = self.problems[name]

        def not_ready(*args, **kwargs):
            raise problem
        not_ready.__name__ = name
        return not_ready

    def names(self) -> dict:
        """simulate's keyword -> (the student's function, its exercise), for ``checks.check("9.run", ...)``."""
        out = {"plate": ("my_plate", "9.1")}
        for key, fn in KEYWORDS.items():
            ch = self.chapters.get(_chapter_of(fn))
            out[key] = (fn, ch.exercises.get(fn, "") if ch else "")
        return out

    def run(self, setup, plate, **parts):
        """``simulate(setup, plate=plate)`` on the student's machine, ``parts`` replacing some of it;
        a part that fails, or returns what the simulator cannot use, is named (:class:`PartNotReady`)."""
        machine = {**self.machine(), **parts}
        try:
            return simulate(setup, plate=plate, **machine)
        except LifterError as exc:  # the simulator names the part that failed or returned what it cannot use
            key = next((k for k in ("plate", *KEYWORDS) if str(exc).startswith(k)), None)
            if key is None:
                raise
            raise self._blame(key, f"in your lifter's run, {exc}"[:300]) from None

    def _blame(self, key: str, why: str) -> PartNotReady:
        """The course line naming the student's function behind simulate's keyword ``key``."""
        fn, exercise = self.names()[key]
        return PartNotReady("this chapter" if key == "plate" else _chapter_of(fn), exercise, fn, why)

    def machine(self) -> dict:
        """The student's machine as simulate's keywords."""
        self.plan  # noqa: B018 - not ready: its course line
        return {key: getattr(self, fn) for key, fn in KEYWORDS.items()}

    def summary(self) -> str:
        """One line per part: its chapter, and whether it is ready."""
        return "\n".join(f"{n:15s} ({chapter}): " + ("✅ ready" if n in self.ready else f"⛔ {self.problems[n].why}")
                         for chapter, names in PARTS for n in names)


def _chapter_of(fn: str) -> str:
    """The chapter a part comes from."""
    return next(c for c, names in PARTS if fn in names)


def load(folder=None, parts=PARTS) -> Parts:
    """Every part the capstone needs, from the chapters saved in ``folder``.

    Parameters
    ----------
    folder : str or os.PathLike, optional
        The student's folder (default: the working folder, the notebook's).
    parts : sequence, optional
        (chapter file, function names) pairs (default :data:`PARTS`).

    Returns
    -------
    Parts
        Never raises for a part that is not ready: using that part raises its :class:`PartNotReady`.
    """
    folder = Path.cwd() if folder is None else Path(folder)
    chapters, ready, problems = {}, {}, {}
    for name, wanted in parts:
        ch = load_chapter(folder / name, base=dict(ready), elsewhere={w: e.chapter for w, e in problems.items()})
        chapters[name] = ch
        for w in wanted:
            try:
                ready[w] = ch.part(w)
            except PartNotReady as exc:
                problems[w] = exc
    return Parts(chapters, ready, problems)
