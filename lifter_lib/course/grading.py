"""nbgrader source notebooks from the solution notebooks: ``student-version --nbgrader SRC OUT``.

For an nbgrader course's ``source/ASSIGNMENT/`` folder (cell metadata schema 3): a ``solution``
code cell becomes an autograded answer cell up to its check call, and the check moves to a locked
test cell worth :data:`TEST_POINTS` that asserts its verdict (a wrong answer's falsy
:func:`~lifter_lib.course.checks.check` result fails it); each run of ``discussion`` cells becomes
one hand-graded markdown answer cell (:data:`DISCUSSION_POINTS`) holding the model answer. Every
``grade_id`` is unique and matches ``^[a-zA-Z0-9_-]*$``.
"""

from __future__ import annotations

import ast
import copy
import re

from ..errors import LifterError
from .student import BEGIN, DISCUSSION_TAG, END, SOLUTION_TAG, clear_run, student_notebook, tags

TEST_POINTS = 1
DISCUSSION_POINTS = 2
_CHECK = re.compile(r"checks\.check\(\s*[\"']([\w.]+)[\"']")


def _meta(grade_id: str, *, solution=False, grade=False, locked=False, points=None) -> dict:
    """The cell's nbgrader metadata."""
    meta = {"schema_version": 3, "grade_id": grade_id, "solution": solution, "grade": grade,
            "locked": locked, "task": False}
    if points is not None:
        meta["points"] = points
    return meta


def _split(source: str, where: str) -> tuple[str, str | None, str | None]:
    """``(answer, test, check name)``: the cell up to its check call, and the asserted check."""
    lines = source.splitlines()
    end = max(i for i, ln in enumerate(lines) if ln.strip().startswith(END))
    start = next((i for i in range(end + 1, len(lines)) if lines[i].startswith("checks.")), None)
    if start is None:
        return source, None, None
    tail = "\n".join(lines[start:])
    try:
        last = ast.parse(tail).body[-1]
    except SyntaxError:
        raise LifterError(f"{where}: the check after '{END}' is not valid Python") from None
    if not isinstance(last, ast.Expr):
        raise LifterError(f"{where}: the cell must end with the check call, e.g. checks.check(\"1.2\", answer)")
    tl = tail.splitlines()
    call = "\n".join(tl[last.lineno - 1:last.end_lineno])
    test = tl[:last.lineno - 1] + [f"verdict = {call}", "assert verdict, verdict  # a wrong answer fails this cell",
                                   "verdict"]
    name = _CHECK.match(call.strip())
    return "\n".join(lines[:start]).rstrip(), "\n".join(test), "ex" + name.group(1).replace(".", "_") if name else None


def _id_maker():
    """A function that turns a wanted id into one unique in this notebook."""
    ids: set[str] = set()

    def unique(gid: str) -> str:
        gid = re.sub(r"[^a-zA-Z0-9_-]", "-", gid)
        out, k = gid, 2
        while out in ids:
            out, k = f"{gid}-{k}", k + 1
        ids.add(out)
        return out
    return unique


def nbgrader_notebook(nb, name: str = "notebook"):
    """``(nbgrader source notebook, solution regions)`` of the solution notebook ``nb`` (not modified)."""
    import nbformat

    _, regions = student_notebook(nb, name)  # the same refusals as student-version (markers, exercises)
    nb = copy.deepcopy(nb)
    unique = _id_maker()
    cells, model = [], None  # model: the discussions of the answer cell being filled
    for i, cell in enumerate(nb.cells):
        cell_tags = tags(cell)
        if DISCUSSION_TAG in cell_tags:
            if model is None:
                model, answer = [], nbformat.v4.new_markdown_cell()
                answer.id = cell.id
                answer.metadata["nbgrader"] = _meta(unique(f"discussion-{cell.id}"), solution=True, grade=True,
                                                    points=DISCUSSION_POINTS)
                cells.append(answer)
            model.append(cell.source.strip())
            answer.source = "\n".join(["**Your answer.**", "", BEGIN, "\n\n".join(model), END])
            continue
        model = None
        cells.append(clear_run(cell))
        if SOLUTION_TAG not in cell_tags:
            continue
        if cell.cell_type != "code":  # nbgrader grades a markdown answer by hand
            cell.metadata["nbgrader"] = _meta(unique(f"answer-{cell.id}"), solution=True, grade=True,
                                              points=DISCUSSION_POINTS)
            continue
        cell.source, test, check = _split(cell.source, f"{name}, cell {i + 1}")
        cell.metadata["nbgrader"] = _meta(unique(f"{check}-answer" if check else f"answer-{cell.id}"), solution=True)
        if test is not None:
            tcell = nbformat.v4.new_code_cell(test)
            tcell.id = f"{cell.id}-test"[:64]
            tcell.metadata["nbgrader"] = _meta(unique(f"{check or cell.id}-test"), grade=True, locked=True,
                                               points=TEST_POINTS)
            cells.append(tcell)
    nb.cells = cells
    nb.metadata.pop("widgets", None)
    return nb, regions

