"""The reference stays out of sight: in every student version, no cell before an exercise's check
imports or calls the library function that does that exercise's job.

The table names, for each exercise's check, the library functions that would give the exercise away. A cell
"uses" one when it imports it from lifter_lib or reaches it as an attribute (``rhc.shrinking_horizon``,
``lk.height``); a student's own function of the same name, called plainly, is not a use.
"""

from __future__ import annotations

import ast

import nbformat
import pytest
from instructor_support import repo_notebooks

from lifter_lib.course.student import student_notebook

GIVE_AWAY = {
    "1.1": {"plate_motion", "plate_height", "plate_state"},
    "2.0": {"MinEnergyPlan", "coefficients", "plan_input", "plan_state"},
    "3.0": {"shrinking_horizon", "constant_horizon", "open_loop", "Controller2", "controller2"},
    "4.1": {"detect_impacts", "analyze", "envelope"},
    "4.2": {"fit_log_intervals", "restitution"},
    "5.1": {"flight"},
    "5.2": {"impact"},
    "5.3": {"next_hit", "next_hits"},
    "6.3": {"feedforward_speed"},
    "6.6": {"next_targets", "step", "feedforward_speed"},
    "7.1": {"crank_period1"},
    "7.3": {"bounce_map"},
    "7.5": {"analyse_loop"},
}


def _uses(source: str) -> set[str]:
    """Names imported from lifter_lib, and attributes reached, in one cell's code."""
    code = "\n".join(ln for ln in source.splitlines() if not ln.lstrip().startswith(("%", "!")))
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return set()
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lifter_lib"):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.Attribute):
            found.add(node.attr)
    return found


def _check_calls(source: str) -> set[str]:
    return {key for key in GIVE_AWAY if f'checks.check("{key}",' in source}


@pytest.mark.parametrize("path", repo_notebooks(), ids=lambda p: p.name)
def test_no_library_answer_before_its_exercise_is_checked(path):
    snb, _ = student_notebook(nbformat.read(path, as_version=4), path.name)
    seen: list[tuple[int, set[str]]] = []
    for i, cell in enumerate(snb.cells):
        if cell.cell_type != "code":
            continue
        for check in _check_calls(cell.source):
            early = [(j, sorted(used & GIVE_AWAY[check])) for j, used in seen if used & GIVE_AWAY[check]]
            assert not early, f"{path.name}: before {check} (cell {i}), cells use the reference: {early}"
        seen.append((i, _uses(cell.source)))


def test_every_listed_check_is_called_in_a_chapter():
    called = set()
    for path in repo_notebooks():
        for cell in nbformat.read(path, as_version=4).cells:
            called |= _check_calls(cell.source) if cell.cell_type == "code" else set()
    assert called == set(GIVE_AWAY), sorted(set(GIVE_AWAY) - called)
