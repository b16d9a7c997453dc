"""Notebooks are committed clean, and each one carries its generated navigation line."""

from pathlib import Path

import nbformat
import pytest

from lifter_lib import course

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
    assert nb.cells[-1].source == course.navigation(path.name)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_no_sys_path_edits(path):
    text = path.read_text(encoding="utf-8")
    assert "sys.path" not in text
