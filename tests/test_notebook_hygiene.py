"""Notebook hygiene: clean commits, the chapter order, headers, navigation lines, exercises."""

from __future__ import annotations

import re

import nbformat
import pytest
from instructor_support import NOTEBOOKS, repo_notebooks

from lifter_lib import course
from lifter_lib.student import BEGIN, SOLUTION_TAG

PATHS = repo_notebooks()
IDS = [p.name for p in PATHS]


def _read(path):
    return nbformat.read(path, as_version=4)


def test_chapters_and_notebook_files_agree_in_order():
    files = [p.name for p in PATHS]
    chapters = [c[0] for c in course.CHAPTERS]
    missing = [c for c in chapters if c not in files]
    extra = [f for f in files if f not in chapters]
    assert not missing, f"chapters listed in course.CHAPTERS without a notebook: {missing}"
    assert not extra, f"notebooks not listed in course.CHAPTERS: {extra}"
    assert chapters == files, "course.CHAPTERS is not in the notebooks' NN- order"
    assert chapters[0] == "00-start-here.ipynb"
    for name in chapters:
        assert re.fullmatch(r"\d\d-[a-z0-9-]+\.ipynb", name), f"{name} is not NN-short-title.ipynb"


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_committed_without_outputs_or_widget_state(path):
    nb = _read(path)
    nbformat.validate(nb)
    dirty = [i + 1 for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"{path.name}: cells with outputs or execution counts: {dirty}"
    assert "widgets" not in nb.metadata, f"{path.name}: saved widget state in the metadata"
    run_md = [i + 1 for i, c in enumerate(nb.cells) if "execution" in c.metadata]
    assert not run_md, f"{path.name}: cells with execution timing metadata: {run_md}"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_last_cell_is_the_generated_navigation_line(path):
    nb = _read(path)
    last = nb.cells[-1]
    assert last.cell_type == "markdown"
    assert last.source.strip() == course.navigation(path.name), (
        f"{path.name}: last cell should be exactly lifter_lib.course.navigation({path.name!r})")
    for target in re.findall(r"\]\(([^)]+)\)", last.source):
        assert (NOTEBOOKS / target).is_file(), f"{path.name}: navigation links to missing {target}"


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_first_cell_has_title_sections_and_objectives(path):
    first = _read(path).cells[0]
    assert first.cell_type == "markdown"
    text = first.source
    assert re.search(r"^# \S", text, re.M), f"{path.name}: the first cell has no '# ' title"
    assert re.search(r"\b(Section|Sections|Eq\.|Eqs\.|paper)\b", text), (
        f"{path.name}: the first cell names no paper section or equation")
    m = re.search(r"will be able to", text, re.I)
    assert m, f"{path.name}: the first cell has no 'you will be able to' objectives"
    items = re.findall(r"^\s*(?:[-*]|\d+\.)\s+\S", text[m.end():], re.M)
    assert len(items) >= 2, f"{path.name}: fewer than two learning objectives listed"


@pytest.mark.parametrize("path", [p for p in PATHS if not p.name.startswith("00-")],
                         ids=[n for n in IDS if not n.startswith("00-")])
def test_chapter_has_at_least_three_exercises(path):
    nb = _read(path)
    sols = [c for c in nb.cells if SOLUTION_TAG in c.metadata.get("tags", []) and BEGIN in c.source]
    assert len(sols) >= 3, f"{path.name}: {len(sols)} solution cells, need at least 3 exercises"
    assert any(re.search(r"^#+ .*Exercises", c.source, re.M | re.I)
               for c in nb.cells if c.cell_type == "markdown"), f"{path.name}: no Exercises heading"
