"""Notebook hygiene beyond tests/test_notebooks.py: chapter order and names, the python3 kernelspec,
no run metadata, navigation links that resolve, the header cell, and at least three exercises.

(tests/test_notebooks.py already checks outputs, execution counts, widget state and that the last
cell is exactly ``course.navigation(name)``.)"""

from __future__ import annotations

import re

import nbformat
import pytest
from instructor_support import NOTEBOOKS, repo_notebooks

from lifter_lib import course
from lifter_lib.course.student import BEGIN, END, SOLUTION_TAG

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
def test_python3_kernelspec_and_no_run_metadata(path):
    nb = _read(path)
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3", (
        f"{path.name}: kernelspec must be python3 (otherwise JupyterLab asks for a kernel)")
    run_md = [i + 1 for i, c in enumerate(nb.cells) if "execution" in c.metadata]
    assert not run_md, f"{path.name}: cells with execution timing metadata: {run_md}"


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_navigation_links_resolve(path):
    last = _read(path).cells[-1]
    targets = re.findall(r"\]\(([^)]+)\)", last.source)
    assert targets, f"{path.name}: the last cell has no navigation links"
    for target in targets:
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


EXERCISE = re.compile(r"^\s*(?:\*\*|#+\s*)Exercise\s+(\d+)\.(\d+)", re.M | re.I)


@pytest.mark.parametrize("path", [p for p in PATHS if not p.name.startswith("00-")],
                         ids=[n for n in IDS if not n.startswith("00-")])
def test_chapter_has_at_least_three_exercises_and_checked_solutions(path):
    nb = _read(path)
    md = [c.source for c in nb.cells if c.cell_type == "markdown"]
    assert any(re.search(r"^#+ .*Exercises", t, re.M | re.I) for t in md), (
        f"{path.name}: no Exercises heading")
    numbers = [m.groups() for t in md for m in EXERCISE.finditer(t)]
    assert len(set(numbers)) >= 3, f"{path.name}: {len(set(numbers))} exercises (**Exercise N.M**), need 3"
    chapter = str(int(path.name[:2]))
    assert all(n == chapter for n, _ in numbers), f"{path.name}: exercises numbered {numbers}"
    sols = [c for c in nb.cells if SOLUTION_TAG in c.metadata.get("tags", []) and BEGIN in c.source]
    assert sols, f"{path.name}: no solution cell (tagged '{SOLUTION_TAG}', with {BEGIN})"
    checked = [c for c in sols if c.cell_type == "code"
               and re.search(r"\bchecks\.check\(\"\d+\.\w+\",", c.source.split(END)[-1])]
    assert checked, f"{path.name}: no solution cell ends with a checks.check('N.M', ...) call after {END}"


def test_the_student_versions_hold_no_course_asserts():
    """Teaching cells hold no asserts: the course's guards live in tests/ (at most 3 allowed)."""
    from lifter_lib.course.student import student_notebook

    found = []
    for path in repo_notebooks():
        snb, _ = student_notebook(nbformat.read(path, as_version=4), path.name)
        found += [(path.name, i, ln.strip()) for i, c in enumerate(snb.cells) if c.cell_type == "code"
                  for ln in c.source.splitlines() if re.match(r"\s*assert\b", ln)]
    assert len(found) <= 3, found
