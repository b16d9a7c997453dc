"""Student versions: no solution survives, they run up to the first stub, the CLI refuses misuse."""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import nbformat
import pytest
from instructor_support import FIXTURE_NAME, fixture_chapter, repo_notebooks, student_errors

from lifter_lib.cli import main
from lifter_lib.course.student import (
    BEGIN,
    CODE_STUB,
    DISCUSSION_PROMPT,
    DISCUSSION_TAG,
    END,
    SOLUTION_TAG,
    TEXT_STUB,
    build_student_versions,
    student_notebook,
)
from lifter_lib.errors import LifterError


def _lines(nb, inside_solutions: bool) -> set[str]:
    """Stripped lines inside (or outside) the BEGIN/END solution regions, over all cells."""
    lines, inside = set(), False
    for c in nb.cells:
        for ln in c.source.splitlines():
            if ln.strip().startswith(BEGIN):
                inside = True
            elif ln.strip().startswith(END):
                inside = False
            elif inside == inside_solutions and (ln.strip() or not inside_solutions):
                lines.add(ln.strip())
    return lines


def _solution_lines(nb) -> set[str]:
    """The non-blank lines strictly between BEGIN and END markers."""
    return _lines(nb, True)


def _other_lines(nb) -> set[str]:
    """Lines outside the solution regions (they may legitimately repeat a solution line)."""
    return _lines(nb, False)


DISCUSSION_FIXTURE = "98-discussion-fixture.ipynb"


def discussion_chapter(folder: Path) -> Path:
    """A chapter with ``discussion`` cells: one after a checked exercise (followed by a rubric, so
    two in a row), one after a markdown solution. Its answers appear nowhere else in it."""
    v4 = nbformat.v4
    disc = {"tags": [DISCUSSION_TAG]}
    cells = [
        v4.new_markdown_cell("# 98 Discussion fixture\n\nPaper: Section 2.1, Eq. 1."),
        v4.new_code_cell("from lifter_lib import Linkage\nfrom lifter_lib.course import checks\n\nk = Linkage()"),
        v4.new_markdown_cell("**Exercise 98.1 (computed).** Compute the stroke of the plate."),
        v4.new_code_cell("### BEGIN SOLUTION\nstroke = k.y_max - k.y_min\nprint(f'{stroke * 1e3:.1f} mm')\n"
                         "### END SOLUTION\nchecks.check('1.2', stroke)", metadata={"tags": [SOLUTION_TAG]}),
        v4.new_markdown_cell("*Discussion.* The stroke is 57.9 mm, a little more than twice the crank "
                             "(2 x 25 = 50 mm), because the rod tilts while it turns.", metadata=disc),
        v4.new_markdown_cell("*Rubric.* Full marks for 57.9 mm with its unit; half marks for 0.0579 alone.",
                             metadata=disc),
        v4.new_markdown_cell("**Exercise 98.2 (explain).** Why is the stroke longer than twice the crank?"),
        v4.new_markdown_cell("### BEGIN SOLUTION\nThe guide offset L adds 7.9 mm to the crank's diameter.\n"
                             "### END SOLUTION", metadata={"tags": [SOLUTION_TAG]}),
        v4.new_markdown_cell("*Discussion.* 2400 V/s per rad/s, positive: a crank that turns too fast "
                             "gets a plan that starts lower.", metadata=disc),
        v4.new_markdown_cell("That is all for this fixture."),
    ]
    nb = v4.new_notebook(cells=cells, metadata={
        "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
        "language_info": {"name": "python"}})
    path = Path(folder) / DISCUSSION_FIXTURE
    nbformat.write(nb, path)
    return path


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """Student versions of every repo notebook plus the two fixture chapters, built once."""
    src = tmp_path_factory.mktemp("solutions")
    for p in repo_notebooks():
        shutil.copy(p, src / p.name)
    fixture_chapter(src)
    discussion_chapter(src)
    out = tmp_path_factory.mktemp("student") / "OUT"
    build_student_versions(src, out)
    return src, out


NAMES = [p.name for p in repo_notebooks()] + [FIXTURE_NAME, DISCUSSION_FIXTURE]


def _discussion_runs(nb) -> int:
    """How many runs of consecutive ``discussion`` cells ``nb`` has (each becomes one prompt)."""
    flags = [DISCUSSION_TAG in c.metadata.get("tags", []) for c in nb.cells]
    return sum(f and (i == 0 or not flags[i - 1]) for i, f in enumerate(flags))


@pytest.mark.parametrize("name", NAMES)
def test_no_solution_line_survives(built, name):
    src, out = built
    sol = nbformat.read(src / name, as_version=4)
    stu = nbformat.read(out / name, as_version=4)
    n_disc = sum(DISCUSSION_TAG in c.metadata.get("tags", []) for c in sol.cells)
    assert len(stu.cells) == len(sol.cells) - n_disc + _discussion_runs(sol)
    assert sum(c.source == DISCUSSION_PROMPT for c in stu.cells) == _discussion_runs(sol)
    text = "\n".join(c.source for c in stu.cells)
    assert BEGIN not in text and END not in text
    leaked = (_solution_lines(sol) - _other_lines(sol)) & {ln.strip() for ln in text.splitlines()}
    assert not leaked, f"solution lines left in the student version of {name}: {sorted(leaked)}"
    n_regions = sum(c.source.count(BEGIN) for c in sol.cells)
    assert text.count(CODE_STUB[1]) + text.count("YOUR ANSWER HERE") == n_regions
    for c in stu.cells:
        if c.cell_type == "code":
            assert c.outputs == [] and c.execution_count is None
    assert "widgets" not in stu.metadata


@pytest.mark.parametrize("name", NAMES)
def test_student_version_stops_at_first_stub(built, name):
    """The student version, run top to bottom with nbclient, raises first at its first stub."""
    _, out = built
    nb = nbformat.read(out / name, as_version=4)
    stubs = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and CODE_STUB[1] in c.source]
    errors = student_errors(nb, out)
    if not stubs:
        assert not errors  # no exercise to answer: the whole notebook runs cleanly
        return
    assert errors and errors[0][1] == "NotImplementedError", errors
    assert [i for i, _ in errors] == [stubs[0]], f"first error in cell {errors[0][0]}, first stub {stubs[0]}"
    shown = "".join(o.get("text", "") for o in nb.cells[stubs[0]].outputs)
    assert shown.startswith("⛔") and "NotImplementedError" in shown, shown  # one course line, no traceback


def test_fixture_solution_runs_cleanly(built, solution_runs):
    """The fixture's solution version runs without error (so the stub is what stops the student's)."""
    src, _ = built
    run = solution_runs(src / FIXTURE_NAME)
    assert not run.errors and [r["check"] for r in run.checks] == ["1.2", "1.3"]


# ----- the stripping rules ----------------------------------------------------------------------
def _nb(*cells):
    return nbformat.v4.new_notebook(cells=list(cells))


def _sol(src):
    return nbformat.v4.new_code_cell(src, metadata={"tags": ["solution"]})


def test_stub_keeps_lines_around_the_region_and_indentation():
    nb = _nb(_sol("def f(x):\n    ### BEGIN SOLUTION\n    return 2 * x\n    ### END SOLUTION\n"
                  "checks.check('1.2', f(1))"))
    out, n = student_notebook(nb, "t.ipynb")
    assert n == 1
    assert out.cells[0].source == ("def f(x):\n    # YOUR CODE HERE\n    raise NotImplementedError()\n"
                                   "checks.check('1.2', f(1))")
    assert nb.cells[0].source.count("return 2 * x") == 1  # input untouched


def test_markdown_solution_becomes_placeholder():
    md = nbformat.v4.new_markdown_cell("Answer:\n### BEGIN SOLUTION\nIt rises.\n### END SOLUTION",
                                       metadata={"tags": ["solution"]})
    out, n = student_notebook(_nb(md), "t.ipynb")
    assert (n, out.cells[0].source) == (1, "Answer:\nYOUR ANSWER HERE")


def test_outputs_counts_and_widget_state_are_cleared():
    c = nbformat.v4.new_code_cell("1 + 1", execution_count=3,
                                  outputs=[nbformat.v4.new_output("execute_result", {"text/plain": "2"},
                                                                  execution_count=3)])
    c.metadata["execution"] = {"iopub.status.busy": "2026-01-01"}
    nb = _nb(c)
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}}}
    out, _ = student_notebook(nb, "t.ipynb")
    assert out.cells[0].outputs == [] and out.cells[0].execution_count is None
    assert "execution" not in out.cells[0].metadata and "widgets" not in out.metadata


@pytest.mark.parametrize("src, needle", [
    ("### BEGIN SOLUTION\nx = 1\n", "never closed"),
    ("x = 1\n### END SOLUTION\n", "without a"),
    ("### BEGIN SOLUTION\n### BEGIN SOLUTION\nx=1\n### END SOLUTION\n", "inside another"),
])
def test_unbalanced_markers_name_notebook_and_cell(src, needle):
    nb = _nb(nbformat.v4.new_markdown_cell("# t"), _sol(src))
    with pytest.raises(LifterError, match=needle) as exc:
        student_notebook(nb, "07-broken.ipynb")
    assert "07-broken.ipynb, cell 2" in str(exc.value)


def test_markers_outside_a_solution_cell_are_refused():
    nb = _nb(nbformat.v4.new_code_cell("### BEGIN SOLUTION\nx = 1\n### END SOLUTION"))
    with pytest.raises(LifterError, match="not tagged 'solution'"):
        student_notebook(nb, "t.ipynb")


def test_solution_cell_without_markers_is_refused():
    with pytest.raises(LifterError, match="no '### BEGIN SOLUTION'"):
        student_notebook(_nb(_sol("x = 1")), "t.ipynb")


# ----- no answer value and no discussion sentence reaches a student -----------------
_NUMBER = re.compile(r"\d+(?:[.,]\d+)*(?:[eE][-+]?\d+)?")
_SENTENCE_END = re.compile(r"(?<=[.!?:;])\s+|\n+")
_MARKUP = re.compile(r"[*_`#>$|]+")


def _removed_and_kept(nb) -> tuple[str, str]:
    """Text of the solution notebook that the student version must drop, and text it keeps:
    whole ``discussion`` cells and the lines inside BEGIN/END regions are dropped."""
    removed, kept = [], []
    for c in nb.cells:
        if DISCUSSION_TAG in c.metadata.get("tags", []):
            removed.append(c.source)
            continue
        inside = False
        for ln in c.source.splitlines():
            if ln.strip().startswith(BEGIN):
                inside = True
            elif ln.strip().startswith(END):
                inside = False
            else:
                (removed if inside else kept).append(ln)
    return "\n".join(removed), "\n".join(kept)


def _plain(text: str) -> str:
    return " ".join(_MARKUP.sub(" ", text).split())


def _sentences(text: str) -> set[str]:
    """Sentences (and code lines) of at least four words, markup removed."""
    out = set()
    for part in _SENTENCE_END.split(text):
        p = _plain(part)
        if len(p.split()) >= 4:
            out.add(p)
    return out


def _numbers(text: str) -> set[str]:
    """Every number written in ``text`` (without its sign), e.g. '2400', '57.9', '1e-8'."""
    return set(_NUMBER.findall(text))


@pytest.mark.parametrize("name", NAMES)
def test_no_answer_value_or_discussion_sentence_survives(built, name):
    """Sentences and numbers of the solution and discussion text, minus what the
    student keeps anyway (the text around the regions, the other cells), never reach the student."""
    src, out = built
    sol = nbformat.read(src / name, as_version=4)
    stu = nbformat.read(out / name, as_version=4)
    removed, kept = _removed_and_kept(sol)
    student = "\n".join(c.source for c in stu.cells)
    allowed = kept + "\n" + "\n".join(CODE_STUB + TEXT_STUB) + "\n" + DISCUSSION_PROMPT
    sentences = _sentences(removed) - _sentences(allowed)
    flat = _plain(student)
    leaked = sorted(x for x in sentences if x in flat)
    assert not leaked, f"{name}: discussion or solution sentences left in the student version: {leaked}"
    numbers = _numbers(removed) - _numbers(allowed)
    leaked_numbers = sorted(numbers & _numbers(student))
    assert not leaked_numbers, f"{name}: answer values left in the student version: {leaked_numbers}"
    for c in stu.cells:
        assert not c.get("attachments"), f"{name}: a cell kept attachments"
        assert DISCUSSION_TAG not in c.metadata.get("tags", [])


def test_the_leak_test_sees_the_discussion_fixtures_answers(built):
    """The fixture's answers are really in its removed text (so the leak test above has work to do)."""
    src, out = built
    removed, kept = _removed_and_kept(nbformat.read(src / DISCUSSION_FIXTURE, as_version=4))
    assert {"2400", "57.9", "0.0579", "7.9"} <= _numbers(removed) - _numbers(kept)
    text = (out / DISCUSSION_FIXTURE).read_text()
    assert "2400" not in text and "57.9" not in text and "Rubric" not in text
    assert "Exercise 98.2" in text  # the exercises themselves stay


def test_discussion_cells_become_one_prompt_per_run_keeping_the_first_id():
    disc = {"tags": [DISCUSSION_TAG]}
    cells = [nbformat.v4.new_markdown_cell("**Exercise 1.** Why?"),
             nbformat.v4.new_markdown_cell("Because of 42.", metadata=disc),
             nbformat.v4.new_markdown_cell("Rubric: 42 or nothing.", metadata=disc),
             nbformat.v4.new_code_cell("x = 1"),
             nbformat.v4.new_code_cell("print(42)", metadata=disc)]
    nb = _nb(*cells)
    out, n = student_notebook(nb, "t.ipynb")
    assert n == 0
    assert [c.source for c in out.cells] == ["**Exercise 1.** Why?", DISCUSSION_PROMPT, "x = 1", DISCUSSION_PROMPT]
    assert out.cells[1].id == cells[1].id and out.cells[3].id == cells[4].id
    assert out.cells[3].cell_type == "markdown"
    assert len(nb.cells) == 5  # input untouched
    nbformat.validate(out)


def test_a_discussion_cell_may_also_hold_solution_markers():
    md = nbformat.v4.new_markdown_cell("### BEGIN SOLUTION\n42\n### END SOLUTION",
                                       metadata={"tags": [SOLUTION_TAG, DISCUSSION_TAG]})
    out, _ = student_notebook(_nb(md), "t.ipynb")
    assert [c.source for c in out.cells] == [DISCUSSION_PROMPT]


def test_a_discussion_cell_that_states_an_exercise_is_refused():
    md = nbformat.v4.new_markdown_cell("*Discussion.* It is 99.\n\n**Exercise 3.2 (computed).** Find N.",
                                       metadata={"tags": [DISCUSSION_TAG]})
    with pytest.raises(LifterError, match=r"t.ipynb, cell 2 .*Exercise 3.2.*cell of its own"):
        student_notebook(_nb(nbformat.v4.new_markdown_cell("# t"), md), "t.ipynb")


# ----- the command line -------------------------------------------------------------------------
@pytest.fixture()
def src(tmp_path):
    d = tmp_path / "solutions"
    d.mkdir()
    fixture_chapter(d)
    return d


def test_cli_writes_student_versions(src, tmp_path, capsys):
    out = tmp_path / "OUT"
    assert main(["student-version", str(src), str(out)]) == 0
    assert (out / FIXTURE_NAME).is_file()
    assert "2 solutions replaced" in capsys.readouterr().out


def test_cli_refuses_existing_folder_without_force_and_replaces_only_its_notebooks(src, tmp_path, capsys):
    out = tmp_path / "OUT"
    out.mkdir()
    (out / "notes.txt").write_text("instructor notes")
    (out / FIXTURE_NAME).write_text("old")
    assert main(["student-version", str(src), str(out)]) == 2
    assert "exists; pass --force" in capsys.readouterr().err
    assert (out / FIXTURE_NAME).read_text() == "old"
    assert main(["student-version", str(src), str(out), "--force"]) == 0
    assert nbformat.read(out / FIXTURE_NAME, as_version=4).cells
    assert (out / "notes.txt").read_text() == "instructor notes"


@pytest.mark.parametrize("where", ["same", "inside", "parent"])
def test_cli_refuses_to_write_into_or_around_the_solutions(src, where, capsys):
    out = {"same": src, "inside": src / "student", "parent": src.parent}[where]
    assert main(["student-version", str(src), str(out), "--force"]) == 2
    assert "refusing to write student versions" in capsys.readouterr().err
    assert sorted(p.name for p in src.iterdir()) == [FIXTURE_NAME]


def test_cli_refuses_the_repository_notebooks_folder(src, capsys):
    from lifter_lib.course.chapters import NOTEBOOKS_DIR as nbdir

    if not nbdir.is_dir():
        pytest.skip("lifter_lib is not running from a checkout with a notebooks/ folder")
    before = sorted(p.name for p in nbdir.iterdir())
    assert main(["student-version", str(src), str(nbdir / "student"), "--force"]) == 2
    assert "refusing" in capsys.readouterr().err
    assert sorted(p.name for p in nbdir.iterdir()) == before


def test_cli_refuses_a_folder_without_notebooks(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["student-version", str(empty), str(tmp_path / "OUT")]) == 2
    assert "holds no notebooks" in capsys.readouterr().err
    assert not (tmp_path / "OUT").exists()


def test_cli_bad_notebook_writes_nothing(src, tmp_path, capsys):
    bad = nbformat.v4.new_notebook(cells=[_sol("### BEGIN SOLUTION\nx = 1")])
    nbformat.write(bad, src / "00-aaa.ipynb")
    out = tmp_path / "OUT"
    assert main(["student-version", str(src), str(out)]) == 2
    err = capsys.readouterr().err
    assert "00-aaa.ipynb, cell 1" in err and "never closed" in err
    assert not out.exists()


def test_cli_missing_source(tmp_path, capsys):
    assert main(["student-version", str(tmp_path / "nope"), str(tmp_path / "OUT")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_files_shown_by_markdown_are_copied_along(tmp_path):
    src = tmp_path / "solutions"
    (src / "figures").mkdir(parents=True)
    (src / "figures" / "machine.png").write_bytes(b"\x89PNG fake")
    (src / "notes.txt").write_text("not referenced")
    md = nbformat.v4.new_markdown_cell(
        "![the machine](figures/machine.png) see [next](01-next.ipynb), "
        "[web](https://example.org/x.png) and <img src=\"figures/machine.png\" width=200>")
    nbformat.write(_nb(md), src / "00-a.ipynb")
    out = tmp_path / "OUT"
    written = [w.path.relative_to(out).as_posix() for w in build_student_versions(src, out)]
    assert written == ["00-a.ipynb", "figures/machine.png"]
    assert (out / "figures" / "machine.png").read_bytes() == b"\x89PNG fake"
    assert not (out / "notes.txt").exists()


def test_cli_single_chapter(src, tmp_path, capsys):
    out = tmp_path / "assignment"
    assert main(["student-version", str(src / FIXTURE_NAME), str(out)]) == 0
    assert [p.name for p in out.iterdir()] == [FIXTURE_NAME]
    assert main(["student-version", str(tmp_path / "x.txt"), str(tmp_path / "o2")]) == 2


# ----- never through a link, never over the source, check before writing -------------
def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _tree(folder: Path) -> dict[str, bytes | str]:
    """Every entry below ``folder``: file contents, or 'link -> target' for symbolic links."""
    out = {}
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder).as_posix()
        if p.is_symlink():
            out[rel] = f"link -> {os.readlink(p)}"
        elif p.is_file():
            out[rel] = p.read_bytes()
    return out


@pytest.mark.parametrize("kind", ["symlink", "hardlink"])
def test_force_refuses_a_target_that_is_a_link_to_the_source(src, tmp_path, kind, capsys):
    out = tmp_path / "OUT"
    out.mkdir()
    (os.symlink if kind == "symlink" else os.link)(src / FIXTURE_NAME, out / FIXTURE_NAME)
    before = _tree(src)
    assert main(["student-version", str(src), str(out), "--force"]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "refusing to write" in line and FIXTURE_NAME in line
    assert _tree(src) == before
    assert (src / FIXTURE_NAME).read_text().count(BEGIN) == 2  # the solutions are still there


def _figure_chapter(folder: Path) -> None:
    (folder / "figures").mkdir(parents=True)
    (folder / "figures" / "machine.png").write_bytes(b"\x89PNG fake")
    md = nbformat.v4.new_markdown_cell("![the machine](figures/machine.png)")
    nbformat.write(_nb(md), folder / "00-a.ipynb")


@pytest.mark.parametrize("where", ["into the source", "outside OUT"])
def test_force_refuses_a_figures_folder_that_leads_elsewhere(tmp_path, where, capsys):
    src = tmp_path / "solutions"
    _figure_chapter(src)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "OUT"
    out.mkdir()
    os.symlink(src / "figures" if where == "into the source" else elsewhere, out / "figures")
    before_src, before_out = _tree(src), _tree(out)
    assert main(["student-version", str(src), str(out), "--force"]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "refusing to write" in line and ("solution folder" if where == "into the source" else "outside") in line
    assert _tree(src) == before_src and _tree(out) == before_out  # no notebook written either
    assert list(elsewhere.iterdir()) == []


def test_force_replaces_a_link_to_elsewhere_without_writing_through_it(src, tmp_path, capsys):
    other = tmp_path / "other.ipynb"
    other.write_text("not to be touched")
    out = tmp_path / "OUT"
    out.mkdir()
    os.symlink(other, out / FIXTURE_NAME)
    assert main(["student-version", str(src), str(out), "--force"]) == 0
    assert other.read_text() == "not to be touched"
    assert not (out / FIXTURE_NAME).is_symlink()
    assert nbformat.read(out / FIXTURE_NAME, as_version=4).cells
    assert sorted(p.name for p in out.iterdir()) == [FIXTURE_NAME]  # no temporary file left


def test_out_as_a_link_to_the_source_is_refused(src, tmp_path, capsys):
    link = tmp_path / "OUT"
    os.symlink(src, link)
    before = _tree(src)
    assert main(["student-version", str(src), str(link), "--force"]) == 2
    assert "refusing to write student versions" in _one_line(capsys.readouterr().err)
    assert _tree(src) == before


def test_a_target_that_is_a_folder_is_refused_before_anything_is_written(src, tmp_path, capsys):
    d = src / "00-first.ipynb"
    nbformat.write(_nb(nbformat.v4.new_markdown_cell("# first")), d)
    out = tmp_path / "OUT"
    (out / FIXTURE_NAME).mkdir(parents=True)  # the second notebook's target is a folder
    assert main(["student-version", str(src), str(out), "--force"]) == 2
    assert "is a folder" in _one_line(capsys.readouterr().err)
    assert not (out / "00-first.ipynb").exists()  # the first one was not written either


def test_schema_invalid_notebook_is_one_line_and_writes_nothing(src, tmp_path, capsys):
    import json

    nb = json.loads((src / FIXTURE_NAME).read_text())
    nb["cells"][1]["extra"] = 1
    (src / "50-bad.ipynb").write_text(json.dumps(nb))
    out = tmp_path / "OUT"
    assert main(["student-version", str(src), str(out)]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "50-bad.ipynb" in line and "not a valid notebook" in line and "cell 2" in line and "extra" in line
    assert not out.exists()


def test_written_files_are_complete_and_leave_no_temporary_files(tmp_path):
    src = tmp_path / "solutions"
    _figure_chapter(src)
    fixture_chapter(src)
    out = tmp_path / "OUT"
    written = build_student_versions(src, out)
    assert [w.path.relative_to(out).as_posix() for w in written] == [
        "00-a.ipynb", FIXTURE_NAME, "figures/machine.png"]
    assert [(w.stubs, w.discussions) for w in written] == [(0, 0), (2, 0), (0, 0)]
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == [
        "00-a.ipynb", FIXTURE_NAME, "figures", "figures/machine.png"]
    for w in written[:2]:
        nbformat.validate(nbformat.read(w.path, as_version=4))
    assert (out / FIXTURE_NAME).stat().st_mode & 0o777 == 0o666 & ~_umask()


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def test_cli_reports_removed_discussions(tmp_path, capsys):
    src = tmp_path / "solutions"
    src.mkdir()
    discussion_chapter(src)
    assert main(["student-version", str(src), str(tmp_path / "OUT")]) == 0
    assert "2 solutions replaced by stubs, 3 discussion cells removed" in capsys.readouterr().out
