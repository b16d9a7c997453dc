"""Every chapter in a real browser: JupyterLab + headless Chromium (run alone: pytest -m browser).

For each chapter: open it in JupyterLab, run it, assert that no cell shows an error, take a
screenshot, and in each interactive view move every slider until the picture changes (see
``LabDriver._move_slider``) and assert that each one redrew the figure with a different image.

How the chapter runs. In the full suite nbval has already run it, in a kernel of this test
process's JupyterLab (tests/conftest.py): the test writes that run (each cell with nbval's
outputs) into the server's root, opens it, and JupyterLab attaches to the kernel. Only the cells
that show a slider view run again, from the page: a view updates its figure through display ids,
which JupyterLab keeps for live outputs only. Without nbval's run (``-m browser``, or a chapter
nbval did not run here) the test runs the chapter itself: Run > Run All Cells, as a person would.

The slider-to-figure latencies are recorded, not asserted (tests never assert wall-clock
times); ``python bench/browser.py`` prints them against the budgets (median 100 ms, slowest
move 200 ms per view). A small fixture chapter written at test time, so Run All is always
exercised, runs with a kernelspec that names no installed kernel: JupyterLab asks which
kernel to use, and the driver must answer.

The record button (issue 13; ``-k microphone``): Chromium is started with
``--use-fake-ui-for-media-stream`` (the microphone prompt is accepted),
``--use-fake-device-for-media-stream`` and ``--use-file-for-fake-audio-capture=FILE``, so its
"microphone" plays a synthesized drop test. A notebook holding Chapter 4's recorder cell (the
chapter's own source) runs, the test presses Record, and asserts that the widget reports the
file's impacts (their intervals, to 1 ms: the capture starts at an arbitrary point, so absolute
times differ) and its e. Then the page's ``getUserMedia`` is made to refuse, Record is pressed
again, and the widget must say the microphone was denied.

Each chapter's test is in that chapter's pytest-xdist group, with its nbval cells; the fixture
chapter and the microphone test form one more group. Where Playwright or Chromium is missing the
tests skip and say why; under CI (CI=true) they fail instead, because CI must run them.
"""

from __future__ import annotations

import json
import os
import re
import time

import numpy as np
import pytest
from browser_support import missing_requirements
from instructor_support import FIXTURE_NAME, NOTEBOOKS, fixture_chapter, repo_notebooks

pytestmark = pytest.mark.browser

NAMES = [p.name for p in repo_notebooks()]
#: the fixture-chapter and microphone tests: one group, in one worker (its own JupyterLab, or
#: the one nbval's runs use there)
OWN_RUNS = "browser"


@pytest.fixture(scope="module")
def lab(worker_lab):
    """This test process's JupyterLab and headless Chromium (``conftest.worker_lab``)."""
    why = missing_requirements()
    if why:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"browser test cannot run in CI: {why}")
        pytest.skip(f"browser test skipped: {why}")
    before = sorted(p.name for p in NOTEBOOKS.iterdir()) if NOTEBOOKS.is_dir() else []
    yield worker_lab
    after = sorted(p.name for p in NOTEBOOKS.iterdir()) if NOTEBOOKS.is_dir() else []
    assert after == before, "the browser test wrote into the repository's notebooks/ folder"


# each chapter in its nbval group: nbval runs it in this process's JupyterLab, and the test opens
# that run (tests/conftest.py); without nbval's run (pytest -m browser) it runs the chapter itself
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xdist_group(f"notebook-{n[:2]}"))
                                  for n in NAMES])
def test_chapter_runs_in_jupyterlab_and_sliders_redraw(lab, name):
    run = lab.runs.get(name)
    if name in lab.in_lab:  # the chapter executes once: this test must not run it again
        assert run is not None, f"{name}: nbval was to run the chapter in this JupyterLab, and did not"
    if run is not None:
        assert run.complete, (f"{name}: nbval's run of the chapter did not pass ({run.failed or 'cells not run'}):"
                              " see its nbval tests")
        lab.server.write_trusted(name, run.nb)
    res = lab.driver.run_chapter(name, executed=run is not None)
    lab.results.append(res)
    assert not res.errors, f"{name}: cells show errors: {res.errors}"
    assert res.dialogs == [], f"{name}: unexpected dialogs or news prompt: {res.dialogs}"
    assert res.screenshots and all(os.path.getsize(s) > 10_000 for s in res.screenshots)
    assert all(v.has_figure for v in res.views), f"{name}: a slider view shows no figure"
    unchanged = [f"cell {v.cell}: {v.inert}" for v in res.views if not v.changed]
    assert not unchanged, f"{name}: sliders that did not redraw their figure: {unchanged}"
    for v in res.views:
        for sl in v.sliders:
            print(f"{name} cell {v.cell} slider {sl.label!r} {sl.value_before} -> {sl.value_after}"
                  f" ({sl.steps} step(s)): " + (f"figure redrawn after {sl.latencies_ms} ms"
                                              if v.has_figure else "view shows no figure"))


@pytest.mark.xdist_group(OWN_RUNS)
def test_fixture_chapter_with_an_unknown_kernel_runs_once_the_dialog_is_answered(lab):
    """The fixture chapter, its kernelspec naming no installed kernel (by name or language):
    JupyterLab asks which kernel to use, the driver answers Python 3, and the chapter runs and
    redraws its one view."""
    import nbformat

    driver = lab.driver
    nb = nbformat.read(fixture_chapter(driver.server.work), as_version=4)
    nb.metadata["kernelspec"] = {"name": "no-such-kernel", "display_name": "No such kernel",
                                 "language": "no-such-language"}
    nb.metadata.pop("language_info", None)
    nbformat.write(nb, driver.server.root / FIXTURE_NAME)
    res = driver.run_chapter(FIXTURE_NAME)
    lab.results.append(res)
    assert any("kernel" in d.lower() for d in res.dialogs), res.dialogs
    assert not res.errors, res.errors
    assert res.screenshots and all(os.path.getsize(s) > 10_000 for s in res.screenshots)
    (view,) = res.views
    assert view.has_figure and view.changed, view.inert
    assert view.sliders[0].value_after != view.sliders[0].value_before


# ----- the record button ---------------------------------------------------------------------
CHAPTER = "04-listening-to-the-ball.ipynb"
RECORDER = "04-recorder.ipynb"


def _recorder_notebook(root) -> None:
    """``root/RECORDER``: the import of the recorder and Chapter 4's own record_app cell."""
    import nbformat

    chapter = nbformat.read(NOTEBOOKS / CHAPTER, as_version=4)
    (cell,) = [c for c in chapter.cells if c.cell_type == "code" and "R.record_app(" in c.source]
    # 8 s instead of the chapter's few seconds: the 2.2 s file loops three times or more, so one
    # clean repetition is there even if Chromium's capture drops a 10 ms buffer on a busy machine
    source, n = re.subn(r"duration_s=[0-9.]+", "duration_s=8.0", cell.source)
    assert n == 1, cell.source
    v4 = nbformat.v4
    nb = v4.new_notebook(cells=[v4.new_code_cell("from lifter_lib.widgets import recorder as R"),
                                v4.new_code_cell(source)], metadata=chapter.metadata)
    root.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, root / RECORDER)


def _press_record(page, timeout_s=60, error=False):
    """Click Record; wait for a result or an error (``error``: for an error only)."""
    btn = page.locator(".lifter-record-button").first
    btn.wait_for(state="visible", timeout=60_000)
    btn.scroll_into_view_if_needed()
    btn.click()
    result = page.locator(".lifter-recorder-result").first
    status = page.locator(".lifter-recorder-status").first
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if page.locator(".lifter-recorder-error").count() or (not error and result.inner_text().strip()):
            break
        page.wait_for_timeout(200)
    return result.inner_text().strip(), status.inner_text().strip()


@pytest.mark.xdist_group(OWN_RUNS)
def test_record_button_reports_the_microphone_impacts_and_e(lab):
    truth = lab.microphone
    assert truth.ok
    driver = lab.driver
    _recorder_notebook(driver.server.root)
    with driver.opened(RECORDER) as (page, res):
        assert not res.errors, res.errors
        text, status = _press_record(page)
        page.screenshot(path=str(driver.shots / "recorder.png"))
        assert "e = " in text, (text, status)
        shown = json.loads(page.locator(".lifter-recorder-result").first.get_attribute("data-times"))
        e = float(re.search(r"\ne = ([0-9.]+)", text).group(1))
        n_used = int(re.search(r"from (\d+) impacts", text).group(1))
        r = truth.restitution
        # the capture starts anywhere in the looping file and Chromium resamples it (48 to 44.1 kHz):
        # the faintest bounce at the end of the run may be timed in one and not the other
        assert abs(n_used - r.n_used) <= 1, (n_used, r.n_used, text)
        assert e == pytest.approx(r.estimate, abs=0.002), text
        # the intervals of the file's impacts appear in the recording (it may loop: any repetition)
        want = np.diff(truth.impacts.times[r.first:r.first + r.n_used])
        got = np.diff(shown)
        hits = [i for i in range(got.size - want.size + 1) if np.allclose(got[i:i + want.size], want, atol=1e-3)]
        assert hits, (got, want)

        # the browser now refuses the microphone: pressing Record again says so
        page.evaluate("""() => { navigator.mediaDevices.getUserMedia = () =>
            Promise.reject(new DOMException('Permission denied', 'NotAllowedError')); }""")
        _, status = _press_record(page, timeout_s=20, error=True)
        assert "denied the microphone" in status, status
