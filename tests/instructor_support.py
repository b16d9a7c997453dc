"""Helpers shared by the notebook tests: the notebook list, nbclient runs of solution and student
versions, a fixture chapter (pytest puts tests/ on sys.path; see tests/README.md)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import nbformat

REPO = Path(__file__).resolve().parents[1]
NOTEBOOKS = REPO / "notebooks"
CELL_TIMEOUT = 300  # seconds per cell, as nbval's --nbval-cell-timeout


def repo_notebooks() -> list[Path]:
    """Every committed notebook, in file order (which is reading order: NN-title.ipynb)."""
    return sorted(NOTEBOOKS.glob("*.ipynb"))


def execute(nb, cwd: Path, *, allow_errors: bool = False):
    """Run ``nb`` in a fresh python3 kernel with working folder ``cwd``; return the client.

    Raises nbclient's ``CellExecutionError`` at the first failing cell unless ``allow_errors``.
    The kernel inherits MPLBACKEND=Agg and LIFTER_UNDER_TEST=1 (set by the root conftest.py).
    """
    from nbclient import NotebookClient

    for attempt in (1, 2):
        client = NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                                allow_errors=allow_errors, resources={"metadata": {"path": str(cwd)}})
        try:
            client.execute()
            return client
        except RuntimeError as exc:  # the kernel never started: jupyter_client's random ports can
            if attempt == 2 or not str(exc).startswith(_NO_KERNEL):  # collide between workers
                raise


_NO_KERNEL = ("Kernel didn't respond", "Kernel died before replying")


def error_cells(nb) -> list[tuple[int, dict]]:
    """``[(cell index, error output), ...]`` for every code cell whose outputs hold an error."""
    found = []
    for i, c in enumerate(nb.cells):
        for o in c.get("outputs", []) if c.cell_type == "code" else []:
            if o.get("output_type") == "error":
                found.append((i, o))
    return found


# ----- a solution notebook run with its checks recorded -----------------------------------------
RECORDER = Path(__file__).with_name("record_checks.py")


@dataclass
class SolutionRun:
    """One nbclient run of a solution notebook (:func:`run_solution`)."""

    path: Path
    nb: object  # the executed notebook: each cell with its outputs
    checks: list[dict]  # one record per ``checks.check("N.M", ...)`` call, in order (tests/record_checks.py)
    errors: list[tuple[int, str]]  # (cell index, exception name) of every cell that raised


def run_solution(path: Path) -> SolutionRun:
    """Run the notebook file ``path`` in its own folder, its exercise checks recorded.

    Before its first cell a cell wraps the checks (``tests/record_checks.py``); after its last
    cell one prints the records as JSON. Every cell runs, even after one that raised.
    """
    nb = nbformat.read(path, as_version=4)
    v4 = nbformat.v4
    nb.cells.insert(0, v4.new_code_cell(f"import runpy\n_lifter_records = runpy.run_path({str(RECORDER)!r})['install']()"))
    nb.cells.append(v4.new_code_cell("import json\nprint(json.dumps(_lifter_records))"))
    execute(nb, path.parent, allow_errors=True)
    first, last = nb.cells.pop(0), nb.cells.pop()
    bad = [o for c in (first, last) for o in c.outputs if o.get("output_type") == "error"]
    if bad:
        raise RuntimeError(f"recording the checks of {path.name} failed: {bad}")
    errors = [(i, o["ename"]) for i, o in error_cells(nb)]
    text = "".join(o.get("text", "") for o in last.outputs if o.get("output_type") == "stream")
    return SolutionRun(path, nb, json.loads(text.strip().splitlines()[-1]), errors)


def student_errors(nb, cwd: Path) -> list[tuple[int, str]]:
    """Run the student version ``nb`` top to bottom in ``cwd`` (nbclient stops at the first cell
    that raises); ``[(cell index, exception name)]`` of the cells that raised, whether they show a
    traceback or the course's one line instead."""
    from nbclient.exceptions import CellExecutionError

    found = {}
    try:
        execute(nb, cwd)
    except CellExecutionError as exc:
        ran = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and c.get("execution_count")]
        found[ran[-1]] = exc.ename
    return sorted({**found, **{i: out["ename"] for i, out in error_cells(nb)}}.items())


# ----- a small chapter-like notebook, written at test time ---------------------------------------
FIXTURE_NAME = "99-fixture-chapter.ipynb"


def fixture_chapter(folder: Path) -> Path:
    """Write a self-made chapter (slider view, plot, two solution cells) into ``folder``.

    It lets the student-version and browser machinery be tested even before the real chapters
    exist; it uses only the library's Chapter 1 checks.
    """
    v4 = nbformat.v4
    cells = [
        v4.new_markdown_cell("# 99 Fixture chapter\n\nPaper: Section 2.1, Eq. 1.\n\n"
                             "After this chapter you will be able to:\n- move a slider\n- run a check"),
        v4.new_code_cell("import matplotlib.pyplot as plt\nimport numpy as np\n"
                         "from ipywidgets import FloatSlider, interact\n\n"
                         "from lifter_lib import LifterError, Linkage\nfrom lifter_lib.course import checks"),
        v4.new_code_cell(
            "def view(L1=0.025):\n"
            "    try:\n"
            "        k = Linkage(L1=L1)\n"
            "    except LifterError as exc:\n"
            "        print(exc)\n"
            "        return\n"
            "    th = np.linspace(0, 2 * np.pi, 200)\n"
            "    fig, ax = plt.subplots(figsize=(4, 2.5))\n"
            "    ax.plot(th, k.displacement(th))\n"
            "    ax.set_xlabel('crank angle [rad]')\n"
            "    ax.set_ylabel('Y [m]')\n"
            "    plt.show()\n\n"
            "interact(view, L1=FloatSlider(value=0.025, min=0.010, max=0.040, step=0.001,\n"
            "                              description='L1 [m]', continuous_update=False,\n"
            "                              readout_format='.3f'));"),
        v4.new_markdown_cell("## Exercises\n\n**1.** Compute the stroke."),
        v4.new_code_cell("k = Linkage()\n### BEGIN SOLUTION\nstroke = k.y_max - k.y_min\n"
                         "### END SOLUTION\nchecks.check('1.2', stroke)", metadata={"tags": ["solution"]}),
        v4.new_markdown_cell("**2.** The rising span in degrees."),
        v4.new_code_cell("### BEGIN SOLUTION\nspan = np.degrees(k.theta_top - k.theta_bottom)\n"
                         "### END SOLUTION\nchecks.check('1.3', span)",
                         metadata={"tags": ["solution"]}),
    ]
    nb = v4.new_notebook(cells=cells, metadata={
        "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
        "language_info": {"name": "python"}})
    path = Path(folder) / FIXTURE_NAME
    nbformat.write(nb, path)
    return path
