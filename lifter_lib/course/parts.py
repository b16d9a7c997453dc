"""The student's parts, read from the chapters they saved (the capstone, Chapter 9).

:func:`load` executes the top-level ``def`` statements of a chapter's solution cells in a fresh
namespace (``np``, ``math``, the earlier chapters' parts, the chapter's own imports without the
library's answers). A part not written yet, missing, or using a name defined elsewhere in the
chapter gives one line naming the chapter, exercise, function and name (:class:`PartNotReady`).
:data:`PARTS` lists the parts the capstone uses.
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


class PartNotReady(NotSolvedYet):
    """A part the capstone needs is not ready in the student's chapter (one course line).

    Parameters
    ----------
    chapter : str
        The chapter's file name.
    exercise : str
        Its exercise (``"5.1"``), or ``""`` when the chapter does not say.
    what : str
        The function.
    why : str
        What is missing.
    """

    def __init__(self, chapter: str, exercise: str, what: str, why: str):
        self.chapter, self.exercise, self.what, self.why = chapter, exercise, what, why
        ex = f", Exercise {exercise}" if exercise else ""
        Exception.__init__(self, f"Your lifter needs `{what}` from {chapter}{ex}: {why}. Fix it there, save "
                                 "the notebook (Ctrl+S), then run this cell again.")


@dataclass
class Chapter:
    """One chapter's solution namespace, as loaded from its notebook file.

    Attributes
    ----------
    name : str
        The file name.
    namespace : dict
        Everything its solution cells define, with the imports they run on.
    exercises : dict
        Function name -> the exercise that asks for it (``"5.1"``).
    problems : dict
        Function name -> why it cannot run yet (a stub, a missing name).
    """

    name: str
    namespace: dict
    exercises: dict = field(default_factory=dict)
    problems: dict = field(default_factory=dict)

    def part(self, what: str):
        """The student's function ``what``, or :class:`PartNotReady` saying why not.

        Parameters
        ----------
        what : str
            The function's name.

        Returns
        -------
        callable
        """
        fn = self.namespace.get(what)
        if not callable(fn):
            raise PartNotReady(self.name, self.exercises.get(what, ""), what, "the chapter has no function "
                               f"`{what}` in its exercises (an older copy of the chapter?)")
        for name in _calls(what, self.namespace, self.problems):
            if name in self.problems:
                raise PartNotReady(self.name, self.exercises.get(name, self.exercises.get(what, "")), what,
                                   self.problems[name] if name == what else f"it calls `{name}`, which "
                                   f"{self.problems[name]}")
        return fn


def _calls(what: str, ns: dict, problems: dict) -> list[str]:
    """``what`` and the chapter's functions it reaches through its global names, in order."""
    seen, todo = [], [what]
    while todo:
        name = todo.pop(0)
        if name in seen:
            continue
        seen.append(name)
        fn = ns.get(name)
        code = getattr(fn, "__code__", None)
        if code is not None and getattr(fn, "__module__", None) == _MODULE:
            todo.extend(n for n in _global_names(code) if n in ns or n in problems)
    return seen


def _global_names(code) -> set[str]:
    names = set(code.co_names)
    for c in code.co_consts:
        if hasattr(c, "co_names"):
            names |= _global_names(c)
    return names


_MODULE = "lifter_student_parts"


def _magic_free(source: str) -> str:
    """The cell's code with IPython's ``%magic`` and ``!shell`` lines blanked (kept for line numbers)."""
    return "\n".join("" if ln.lstrip().startswith(("%", "!")) else ln for ln in source.splitlines())


def _parse(source: str):
    try:
        return ast.parse(_magic_free(source))
    except SyntaxError:
        return None


def _is_solution(cell) -> bool:
    return "solution" in cell.get("metadata", {}).get("tags", []) or "checks.check(" in cell.source


def _is_stub(node: ast.FunctionDef) -> bool:
    """The body still raises NotImplementedError (the student version's stub)."""
    for n in ast.walk(node):
        if isinstance(n, ast.Raise) and n.exc is not None:
            target = n.exc.func if isinstance(n.exc, ast.Call) else n.exc
            if isinstance(target, ast.Name) and target.id == "NotImplementedError":
                return True
    return False


def _missing_globals(node: ast.FunctionDef, ns: dict) -> list[str]:
    """Global names the function's body uses that neither the namespace nor Python defines."""
    table = symtable.symtable(ast.unparse(node), "<part>", "exec").get_children()[0]
    found, todo = [], [table]
    while todo:
        t = todo.pop()
        todo.extend(t.get_children())
        for sym in t.get_symbols():
            name = sym.get_name()
            if sym.is_global() and sym.is_referenced() and name not in ns and not hasattr(builtins, name) \
                    and name not in found:
                found.append(name)
    return found


def _exercise_of(cells, i: int) -> str:
    """The exercise a solution cell answers: the last ``**Exercise N.M`` of the markdown before it."""
    for c in reversed(cells[:i]):
        if c.cell_type == "markdown":
            m = _EXERCISE.findall(c.source)
            if m:
                return m[-1]
    return ""


def _read_notebook(path: Path):
    """The notebook at ``path``, or a LifterError saying why it cannot be read."""
    import nbformat

    from ..errors import LifterError

    if not path.is_file():
        raise LifterError(f"{path.name} is not in {path.parent}: the capstone reads your chapters from the "
                          "folder of this notebook (open it from there)")
    try:
        return nbformat.read(path, as_version=4)
    except Exception as exc:  # noqa: BLE001 - nbformat raises several types for a broken file
        raise LifterError(f"{path.name} is not a readable notebook ({type(exc).__name__})") from None


def _imports_and_solutions(nb):
    """The chapter's import statements and its solution functions (node, exercise)."""
    imports, defs = [], []
    for i, cell in enumerate(nb.cells):
        tree = _parse(cell.source) if cell.cell_type == "code" else None
        if tree is None:
            continue
        for node in tree.body:
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lifter_lib"):
                node.names = [a for a in node.names if (a.asname or a.name) not in REFERENCES]
                if node.names:
                    imports.append(node)
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                imports.append(node)
            elif isinstance(node, ast.FunctionDef) and _is_solution(cell):
                defs.append((node, _exercise_of(nb.cells, i)))
    return imports, defs


def load_chapter(path, base: dict | None = None, elsewhere: dict | None = None) -> Chapter:
    """The solution namespace of the chapter saved at ``path`` (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The notebook file.
    base : dict, optional
        Names to start from (the parts of earlier chapters); the chapter's own definitions win.
    elsewhere : dict, optional
        Name -> the chapter of an earlier part that is not ready (for the message).

    Returns
    -------
    Chapter

    Raises
    ------
    LifterError
        The file is missing or not a notebook.
    """
    path = Path(path)
    nb = _read_notebook(path)
    ns = {"__name__": _MODULE, "np": np, "math": math, **(base or {})}
    imports, defs = _imports_and_solutions(nb)
    for node in imports:
        try:
            exec(compile(ast.Module([node], []), str(path), "exec"), ns)  # noqa: S102 - the student's own chapter
        except Exception:  # noqa: BLE001, S112 - an import the parts do not need (a widget library, ...)
            continue
    chapter = Chapter(path.name, ns)
    for node, exercise in defs:
        chapter.exercises.setdefault(node.name, exercise)
        if _is_stub(node):
            chapter.problems[node.name] = "is not written yet (it still raises NotImplementedError)"
        try:
            exec(compile(ast.Module([node], []), str(path), "exec"), ns)  # noqa: S102
        except NameError as exc:  # a default value that names a variable of the chapter
            chapter.problems[node.name] = f"uses `{exc.name}`, which is defined elsewhere in the chapter"
    for node, _ in defs:
        if node.name not in chapter.problems:
            missing = _missing_globals(node, ns)
            if missing and missing[0] in (elsewhere or {}):
                chapter.problems[node.name] = (f"calls `{missing[0]}`, which is not ready yet in "
                                               f"{elsewhere[missing[0]]}")
            elif missing:
                chapter.problems[node.name] = (f"uses `{missing[0]}`, which is defined elsewhere in the chapter "
                                               "(outside its exercises): define it inside the function")
    return chapter


@dataclass
class Parts:
    """The student's parts for the capstone, with what is not ready yet.

    Attributes
    ----------
    chapters : dict
        Chapter file -> :class:`Chapter`.
    ready : dict
        Function name -> the student's function, for the parts that are ready.
    problems : dict
        Function name -> the :class:`PartNotReady` that says why it is not.
    """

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
        """The part ``name``, or a stand-in that raises its :class:`PartNotReady` when called.

        Parameters
        ----------
        name : str

        Returns
        -------
        callable
        """
        if name in self.ready:
            return self.ready[name]
        problem = self.problems[name]

        def not_ready(*args, **kwargs):
            raise problem
        not_ready.__name__ = name
        return not_ready

    def names(self) -> dict:
        """simulate's keyword -> (your function's name, its exercise), for ``checks.check("9.run", ...)``.

        Returns
        -------
        dict
        """
        out = {"plate": ("my_plate", "9.1")}
        for key, fn in KEYWORDS.items():
            ch = next(c for c, names in PARTS if fn in names)
            out[key] = (fn, self.chapters[ch].exercises.get(fn, "") if ch in self.chapters else "")
        return out

    def run(self, setup, plate, **parts):
        """``simulate(setup, plate=plate, **machine)`` on your machine; a part that fails is named.

        Parameters
        ----------
        setup : LiftingSetup
        plate : callable
            Your ``plate(theta, omega) -> (Y, V)``.
        **parts
            Parts to use instead of yours (for an experiment).

        Returns
        -------
        SimResult

        Raises
        ------
        PartNotReady
            A part is not ready, raised an error, or returned what the simulator cannot use.
        """
        from ..errors import LifterError
        from ..sim import simulate

        machine = {**self.machine()[0], **parts}
        try:
            return simulate(setup, plate=plate, **machine)
        except PartNotReady:
            raise
        except NotImplementedError:
            raise
        except LifterError as exc:
            key = next((k for k in ("plate", *KEYWORDS) if str(exc).startswith(k)), None)
            if key is None:
                raise
            raise self._blame(key, f"the simulator refused what it gave: {exc}") from None
        except Exception as exc:  # noqa: BLE001 - the student's code may fail in any way
            codes = {getattr(fn, "__code__", None): k for k, fn in {**machine, "plate": plate}.items()}
            tb, key = exc.__traceback__, None
            while tb is not None:
                key = codes.get(tb.tb_frame.f_code, key)
                tb = tb.tb_next
            if key is None:
                raise
            raise self._blame(key, f"in your lifter's run it raised {type(exc).__name__}: {exc}"[:300]) from None

    def _blame(self, key: str, why: str) -> PartNotReady:
        fn, exercise = self.names()[key]
        ch = "this chapter" if key == "plate" else next(c for c, names in PARTS if fn in names)
        return PartNotReady(ch, exercise, fn, why)

    def machine(self) -> tuple[dict, list[str]]:
        """The student's machine as :func:`~lifter_lib.sim.simulate`'s keywords, and notes.

        Returns
        -------
        (dict, list of str)
            ``controller1, controller2, flight, impact, next_hit`` and the notes (none today).
        """
        self.plan  # noqa: B018 - not ready: its course line
        return {"controller1": self.my_controller1, "controller2": self.rh_controller, "flight": self.my_flight,
                "impact": self.my_impact, "next_hit": self.my_next_hit}, []

    def summary(self) -> str:
        """One line per part: its chapter, and whether it is ready.

        Returns
        -------
        str
        """
        lines = []
        for chapter, names in PARTS:
            for n in names:
                mark = "✅ ready" if n in self.ready else f"⛔ {self.problems[n].why}"
                lines.append(f"{n:15s} ({chapter}): {mark}")
        return "\n".join(lines)


def load(folder=None, parts=PARTS) -> Parts:
    """Every part the capstone needs, from the chapters saved in ``folder`` (default: this folder).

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


__all__ = ["KEYWORDS", "PARTS", "REFERENCES", "Chapter", "PartNotReady", "Parts", "load", "load_chapter"]
