"""Notebooks are committed clean, and each one carries its generated navigation line; the nbclient
runs the notebook tests use record what a real run shows."""

from pathlib import Path

import nbformat
import pytest
from instructor_support import student_errors

from lifter_lib import course
from lifter_lib.course.chapters import navigation

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
FILES = sorted(NOTEBOOKS.glob("*.ipynb"))


def test_chapter_list_matches_files():
    assert [p.name for p in FILES] == [c[0] for c in course.CHAPTERS]


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_committed_without_outputs_counts_or_widget_state(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert "widgets" not in nb.metadata
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{path.name} cell {i} has outputs"
            assert cell.execution_count is None, f"{path.name} cell {i} has an execution count"
        assert "widgets" not in cell.metadata


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_navigation_line_is_generated(path):
    nb = nbformat.read(path, as_version=4)
    assert nb.cells[-1].cell_type == "markdown"
    assert nb.cells[-1].source == navigation(path.name)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_no_sys_path_edits(path):
    text = path.read_text(encoding="utf-8")
    assert "sys.path" not in text


# ----- the nbclient run of a solution notebook, its checks recorded (instructor_support) ---------
def _notebook(folder, name, *cells):
    nb = nbformat.v4.new_notebook(cells=list(cells), metadata={
        "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"}})
    nbformat.write(nb, folder / name)
    return folder / name


def test_solution_run_records_check_calls_and_their_wrong_answers(solution_runs, tmp_path):
    """On a notebook made for it: a check called with the notebook's own function is recorded
    with its verdict and its wrong answers; the notebook's cells and outputs are its own."""
    v4 = nbformat.v4
    path = _notebook(
        tmp_path, "record.ipynb",
        v4.new_code_cell("import numpy as np\nfrom lifter_lib.course import checks"),
        v4.new_code_cell("def height(theta, L, L1, L2):\n"
                         "    return L1 * np.sin(theta) + L2 * np.sin(np.arccos(L / L2 - L1 / L2 * np.cos(theta)))"),
        v4.new_markdown_cell("Predict, then run."),
        v4.new_code_cell("checks.check('1.1', height)"),
        v4.new_code_cell("checks.check('1.2', 0.05)"))
    run = solution_runs(path)
    assert run is solution_runs(path) and run.errors == []
    assert [(r["check"], r["ok"], r["is_result"]) for r in run.checks] == [
        ("1.1", True, True), ("1.2", False, True)]
    wrong = run.checks[0]["wrong"]
    assert len(wrong) >= 5 and not any(w["ok"] for w in wrong) and all(w["message"] for w in wrong)
    assert "Correct" in run.nb.cells[3].outputs[0]["data"]["text/plain"]
    assert len(run.nb.cells) == 5


def test_solution_run_reports_failing_cells_and_runs_on(solution_runs, tmp_path):
    v4 = nbformat.v4
    path = _notebook(tmp_path, "fails.ipynb", v4.new_code_cell("x = 1"),
                     v4.new_code_cell("1 / 0"), v4.new_code_cell("y = x"))
    run = solution_runs(path)
    assert run.errors == [(1, "ZeroDivisionError")]
    assert run.nb.cells[2].execution_count is not None


def test_student_errors_stop_at_the_first_raising_cell(tmp_path):
    v4 = nbformat.v4
    nb = v4.new_notebook(cells=[v4.new_code_cell("x = 1"), v4.new_code_cell("raise NotImplementedError()"),
                                v4.new_code_cell("1 / 0")],
                         metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    assert student_errors(nb, tmp_path) == [(1, "NotImplementedError")]
