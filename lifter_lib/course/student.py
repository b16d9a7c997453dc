"""Student versions of the course notebooks: ``python -m lifter_lib student-version SRC OUT [--force]``.

In a cell tagged ``solution``, each region between ``### BEGIN SOLUTION`` and ``### END SOLUTION``
becomes a stub; each run of ``discussion`` cells becomes one :data:`DISCUSSION_PROMPT` cell;
outputs, run metadata and widget state go; local files the markdown shows are copied along.
Everything is checked before anything is written, and no file is written into, or through a link
to, the solution folders.
"""

from __future__ import annotations

import copy
import os
import re
import warnings
from pathlib import Path
from typing import NamedTuple

from ..errors import LifterError
from ..output import OutputTarget, write_files
from .chapters import NOTEBOOKS_DIR, read_notebook

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
SOLUTION_TAG = "solution"
CODE_STUB = ("# YOUR CODE HERE", "raise NotImplementedError()")
TEXT_STUB = ("YOUR ANSWER HERE",)
DISCUSSION_TAG = "discussion"
#: the markdown cell that replaces each run of consecutive ``discussion`` cells
DISCUSSION_PROMPT = "**Your answer.** Write your answer here."
_EXERCISE = re.compile(r"\*\*Exercise\s+\d[\w.]*")
_LINK = re.compile(r"""\]\(\s*<?([^)\s>]+)>?(?:\s+["'][^)]*)?\)|\bsrc\s*=\s*["']([^"']+)["']""")


class Written(NamedTuple):
    """One file written: its path, and the solution regions and discussion cells it lost (0 for a figure)."""

    path: Path
    stubs: int
    discussions: int


def tags(cell) -> list[str]:
    """The cell's tags."""
    return list(cell.get("metadata", {}).get("tags", []))


def clear_run(cell):
    """Remove the cell's outputs, execution count and run metadata (in place); return it."""
    if cell.cell_type == "code":
        cell.outputs, cell.execution_count = [], None
    for key in ("execution", "collapsed", "scrolled", "ExecuteTime"):
        cell.get("metadata", {}).pop(key, None)
    return cell


def _replace_regions(source: str, cell_type: str, where: str) -> tuple[str, int]:
    """``source`` with every BEGIN/END region replaced by a stub, and the number of regions."""
    out: list[str] = []
    regions, inside = 0, False
    for lineno, line in enumerate(source.splitlines(), start=1):
        if line.strip().startswith(BEGIN):
            if inside:
                raise LifterError(f"{where}: line {lineno} opens a solution inside another one "
                                  f"(missing '{END}' before it)")
            inside, regions = True, regions + 1
            indent = line[: len(line) - len(line.lstrip())]
            out.extend(indent + s for s in (CODE_STUB if cell_type == "code" else TEXT_STUB))
        elif line.strip().startswith(END):
            if not inside:
                raise LifterError(f"{where}: line {lineno} has '{END}' without a '{BEGIN}' before it")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise LifterError(f"{where}: '{BEGIN}' is never closed by '{END}'")
    return "\n".join(out), regions


def _discussion_prompt(cell, where: str):
    """The prompt cell that replaces the discussion ``cell`` (refused if it states an exercise)."""
    import nbformat

    m = _EXERCISE.search(cell.source)
    if m:
        raise LifterError(f"{where}: is tagged '{DISCUSSION_TAG}' (removed from the student version) but "
                          f"also states {m.group(0).strip('*')}; move the exercise into a cell of its own")
    prompt = nbformat.v4.new_markdown_cell(DISCUSSION_PROMPT)
    if cell.get("id"):
        prompt.id = cell.id
    return prompt


def _strip_cell(cell, where: str) -> int:
    """Stub the solution regions of ``cell`` and clear its run data in place; return the stub count."""
    tagged = SOLUTION_TAG in tags(cell)
    marked = any(ln.strip().startswith((BEGIN, END)) for ln in cell.source.splitlines())
    if marked and not tagged:
        raise LifterError(f"{where}: has solution markers but is not tagged '{SOLUTION_TAG}'")
    if tagged and not marked:
        raise LifterError(f"{where}: is tagged '{SOLUTION_TAG}' but has no '{BEGIN}' ... '{END}' lines")
    stubs = 0
    if marked:
        cell.source, stubs = _replace_regions(cell.source, cell.cell_type, where)
    clear_run(cell)
    return stubs


def student_notebook(nb, name: str = "notebook"):
    """``(student copy, stubs)`` of the solution notebook ``nb`` (not modified); a LifterError names
    the cell of a misplaced marker or of a discussion cell that states an exercise."""
    nb = copy.deepcopy(nb)
    stubs, cells, after_discussion = 0, [], False
    for i, cell in enumerate(nb.cells):
        where = f"{name}, cell {i + 1}" + (f" (id {cell.id})" if cell.get("id") else "")
        if DISCUSSION_TAG in tags(cell):
            if not after_discussion:
                cells.append(_discussion_prompt(cell, where))
            after_discussion = True
            continue
        after_discussion = False
        stubs += _strip_cell(cell, where)
        cells.append(cell)
    nb.cells = cells
    nb.metadata.pop("widgets", None)
    return nb, stubs


def _referenced_files(nb, folder: Path) -> list[Path]:
    """Local non-notebook files below ``folder`` that markdown cells of ``nb`` show or link to."""
    folder = folder.resolve()
    found = []
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for m in _LINK.finditer(cell.source):
            target = (m.group(1) or m.group(2)).split("#", 1)[0].split("?", 1)[0]
            if not target or ":" in target or target.startswith("/") or target.endswith(".ipynb"):
                continue  # URLs, anchors, absolute paths and other chapters are not copied
            p = (folder / target).resolve()
            if p.is_file() and folder in p.parents and p not in found:
                found.append(p)
    return found


def _notebooks_in(src: Path) -> list[Path]:
    """The notebook ``src``, or the notebooks in the folder ``src``."""
    if src.is_file():
        if src.suffix != ".ipynb":
            raise LifterError(f"{src} is not a notebook (.ipynb)")
        return [src]
    if not src.is_dir():
        raise LifterError(f"{src} does not exist")
    found = sorted(p for p in src.glob("*.ipynb") if p.is_file())
    if not found:
        raise LifterError(f"{src} holds no notebooks (*.ipynb)")
    return found


def _inside(a: Path, b: Path) -> bool:
    """True when ``a`` is ``b`` or lies below it (both resolved)."""
    return a == b or b in a.parents


def _protected_dirs(src: Path) -> list[Path]:
    """The folders no student file may land in: the source's folder and the repository's notebooks/."""
    src_dir = (src if src.is_dir() else src.parent).resolve()
    return [src_dir] + ([NOTEBOOKS_DIR.resolve()] if NOTEBOOKS_DIR.is_dir() else [])


def _check_destination(src: Path, out: Path, force: bool) -> None:
    """Refuse an ``out`` in or around the solution folders, an existing one without ``force``, and a
    missing parent folder."""
    out_r = out.resolve()
    for p in _protected_dirs(src):
        for a, b, how in ((out_r, p, "is (inside)"), (p, out_r, "contains")):
            if _inside(a, b):
                raise LifterError(f"refusing to write student versions into {out}: it {how} the "
                                  f"solution folder {p.name}/; name a separate folder")
    if out.exists() and not out.is_dir():
        raise LifterError(f"{out} exists and is not a folder")
    if out.exists() and not force:
        raise LifterError(f"{out} exists; pass --force to replace the student notebooks in it")
    if not out_r.parent.is_dir():
        raise LifterError(f"folder {out.parent} does not exist")


def _file_id(p: Path) -> tuple[int, int] | None:
    """(device, inode) of the file ``p``, or None if there is none."""
    try:
        return (st := os.stat(p)).st_dev, st.st_ino
    except OSError:
        return None


def _check_target(target: Path, out: Path, protected: list[Path], sources: dict) -> None:
    """Refuse a destination file that leads into the sources, outside ``out``, or onto a folder;
    ``sources`` maps (device, inode) to every source notebook and copied figure."""
    out_r = Path(os.path.realpath(out))
    folder = target.parent
    while folder != out and folder != folder.parent:  # OUT/figures, ...: existing ones must be folders
        if os.path.lexists(folder) and not folder.is_dir():
            raise LifterError(f"refusing to write {target}: {folder} exists and is not a folder")
        folder = folder.parent
    real_dir = Path(os.path.realpath(target.parent))
    for p in protected:
        if _inside(real_dir, p):
            raise LifterError(f"refusing to write {target}: its folder leads into the solution folder "
                              f"{p.name}/ (through a link)")
    if not _inside(real_dir, out_r):
        raise LifterError(f"refusing to write {target}: its folder leads outside {out} (through a link)")
    if not os.path.lexists(target):
        return
    if target.is_dir():
        raise LifterError(f"refusing to write {target}: it is a folder")
    same = sources.get(_file_id(target))
    if same is not None:
        raise LifterError(f"refusing to write {target}: it is the source file {same.name} itself "
                          f"(a link to it); remove the link first")
    real = Path(os.path.realpath(target))
    for p in protected:
        if _inside(real, p):
            raise LifterError(f"refusing to write {target}: it is a link into the solution folder {p.name}/")


def _validate(nb, name: str) -> None:
    """A one-line LifterError naming ``name`` and the first schema problem of ``nb``, if any."""
    import nbformat

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            nbformat.validate(nb)
    except nbformat.ValidationError as exc:
        path = list(getattr(exc, "absolute_path", []) or [])
        where = f"cell {path[1] + 1}: " if len(path) >= 2 and path[0] == "cells" and isinstance(path[1], int) else ""
        problem = (getattr(exc, "message", "") or str(exc)).strip().splitlines()[0]
        raise LifterError(f"{name} is not a valid notebook (nbformat {nb.get('nbformat', '?')} schema): "
                          f"{where}{problem}") from None


def _plan(paths, out, convert):
    """What to write: [(target, writer, stubs, discussions)] (notebooks, then their files) and the files."""
    import nbformat

    plan, assets = [], []
    for p in paths:
        nb = read_notebook(p)
        _validate(nb, p.name)
        snb, stubs = convert(nb, p.name)
        _validate(snb, f"the student version of {p.name}")
        data = nbformat.writes(snb).rstrip("\n").encode("utf-8") + b"\n"
        plan.append((out / p.name, lambda f, data=data: f.write(data), stubs,
                     sum(DISCUSSION_TAG in tags(c) for c in nb.cells)))
        assets += [a for a in _referenced_files(nb, p.parent) if a not in assets]
    base = paths[0].parent.resolve()
    plan += [(out / a.relative_to(base), lambda f, a=a: f.write(a.read_bytes()), 0, 0) for a in assets]
    return plan, assets


def build_student_versions(src, out, force: bool = False, nbgrader: bool = False) -> list[Written]:
    """Write the student version (or with ``nbgrader``, the nbgrader source version) of every
    notebook in ``src`` (a folder or one file) into the folder ``out``; with ``force`` an existing
    ``out`` is reused, its other files left alone. Returns what was written, notebooks first."""
    if nbgrader:
        from .grading import nbgrader_notebook as convert
    else:
        convert = student_notebook
    for what, value in (("SRC", src), ("OUT", out)):
        text = os.fspath(value)
        if not text.strip() or "\0" in text:
            raise LifterError(f"{what} must name a file or folder, got {text!r}"[:200])
    src, out = Path(os.fspath(src)), Path(os.fspath(out))
    paths = _notebooks_in(src)
    _check_destination(src, out, force)
    plan, assets = _plan(paths, out, convert)
    protected = _protected_dirs(src)
    files = assets + [p for d in protected for p in d.glob("*.ipynb") if p.is_file()]
    sources = {fid: p for p in files if (fid := _file_id(p)) is not None}
    for target, *_ in plan:
        _check_target(target, out, protected, sources)
    try:
        out.mkdir(exist_ok=force)
    except FileExistsError:
        raise LifterError(f"{out} appeared while this command ran; pass --force to reuse it") from None
    for target, *_ in plan:
        target.parent.mkdir(parents=True, exist_ok=True)
        _check_target(target, out, protected, sources)  # again, now that the folders exist
    write_files([(OutputTarget(t, force=force), w) for t, w, _, _ in plan])
    return [Written(t, n, d) for t, _, n, d in plan]
