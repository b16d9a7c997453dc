"""Every chapter in a real browser: JupyterLab + headless Chromium (run alone: pytest -m browser).

For each chapter: open it in this test process's JupyterLab (``worker_lab``, tests/conftest.py),
run it as a person would (Run > Run All Cells), assert that no cell shows an error, take a
screenshot, and in each interactive view move every slider until the picture changes (see
``LabDriver._move_slider``) and assert that each one redrew the figure with a different image.

The slider-to-figure latencies are recorded, not asserted (tests never assert wall-clock
times); ``python bench/browser.py`` runs these tests and prints them against the budgets. Three
notebooks written at test time run as well: a small fixture chapter whose kernelspec names no
installed kernel (JupyterLab asks which kernel to use, and the driver must answer), the bench's
baselines (a one-line plot through the course's own pipeline, and one precomputed picture sent
three ways), and Chapter 4's recorder cell.

The record button (``-k microphone``): Chromium is started with
``--use-fake-ui-for-media-stream`` (the microphone prompt is accepted),
``--use-fake-device-for-media-stream`` and ``--use-file-for-fake-audio-capture=FILE``, so its
"microphone" plays a synthesized drop test. The test presses Record and asserts that the widget
reports the file's impacts (their intervals, to 1 ms: the capture starts at an arbitrary point,
so absolute times differ) and its e. Then the page's ``getUserMedia`` is made to refuse, Record
is pressed again, and the widget must say the microphone was denied.

Where Playwright or Chromium is missing the tests skip and say why; under CI (CI=true) they fail
instead, because CI must run them.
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
    if worker_lab.moves > 1 and any(r.notebook == BASELINE for r in worker_lab.results):
        _run_baseline(worker_lab)  # the bench's baseline again, after the chapters (same run, later load)
    after = sorted(p.name for p in NOTEBOOKS.iterdir()) if NOTEBOOKS.is_dir() else []
    assert after == before, "the browser test wrote into the repository's notebooks/ folder"


# ----- the baselines of bench/browser.py ------------------------------------------------------
BASELINE = "98-baseline-views.ipynb"
_SETUP = '''import ipywidgets as W
import numpy as np
from IPython.display import Image, display
from lifter_lib.plots.lifting import RunView
from lifter_lib.plots.live import LiveFigure, View, new_figure
from lifter_lib.sim import preset, simulate
from lifter_lib.widgets import LiveApp, slider

PNGS = []
for speed in (19.0, 20.0, 21.0):
    v = RunView(new_figure((9, 6)), "open")
    v.update(simulate(preset("open-loop", crank_speed=speed)))
    PNGS.append(LiveFigure(v).png())

def k_slider():
    return W.FloatSlider(value=1.0, min=0.0, max=30.0, step=1.0, description="k [-]", continuous_update=False)

class OneLine(View):
    def __init__(self, fig):
        super().__init__(fig)
        self.ax = fig.add_subplot()
        self.line = self.track(self.ax.plot([], [])[0])
        self.ax.set_ylim(-2, 2)
        fig.subplots_adjust(left=0.15, bottom=0.2)

    def update(self, L1):
        th = np.linspace(0, 2 * np.pi, 200)
        self.line.set_data(th, np.sin(th) * L1 / 0.025)
        self.ax.set_xlim(0, 2 * np.pi)
'''
#: the views, by name: a one-line plot through LiveApp (the floor under every view), then one
#: precomputed PNG (Chapter 5's figure) sent three ways, so that only the transport differs
BASELINE_VIEWS = {
    "baseline": '''LiveApp(lambda L1: L1, OneLine(new_figure((4, 2.5))),
        {"L1": slider(0.025, 0.010, 0.040, 0.001, "L1 [m]", fmt=".3f")})''',
    "output widget": '''def _output_view():
    s, out = k_slider(), W.Output()
    def on(change=None):
        with out:
            out.clear_output(wait=True)
            display(Image(data=PNGS[int(s.value) % 3], format="png"))
    s.observe(on, "value")
    on()
    return W.VBox([s, out])
_output_view()''',
    "image widget": '''def _image_view():
    s, img = k_slider(), W.Image(format="png", value=PNGS[1])
    s.observe(lambda change: setattr(img, "value", PNGS[int(change["new"]) % 3]), "value")
    return W.VBox([s, img])
_image_view()''',
    "display update": '''def _display_view():
    s = k_slider()
    display(s)
    h = display(Image(data=PNGS[1], format="png"), display_id=True)
    s.observe(lambda change: h.update(Image(data=PNGS[int(change["new"]) % 3], format="png")), "value")
_display_view()''',
}


def _run_baseline(lab):
    """Write the baselines' notebook (cell N + 2 is view N) and run it."""
    import nbformat

    v4 = nbformat.v4
    cells = [v4.new_code_cell(_SETUP)] + [v4.new_code_cell(src) for src in BASELINE_VIEWS.values()]
    nbformat.write(v4.new_notebook(cells=cells, metadata={"kernelspec": {
        "display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}}),
        lab.server.root / BASELINE)
    res = lab.driver.run_chapter(BASELINE)
    lab.results.append(res)
    return res


def test_baseline_views_redraw(lab):
    """The baselines bench/browser.py compares every view with. They run first; for the bench
    (more than one timed move per view) the ``lab`` fixture runs them again after the chapters."""
    res = _run_baseline(lab)
    _assert_ran_and_redrew(res)
    assert len(res.views) == len(BASELINE_VIEWS)


@pytest.mark.parametrize("name", NAMES)
def test_chapter_runs_in_jupyterlab_and_sliders_redraw(lab, name):
    res = lab.driver.run_chapter(name)
    lab.results.append(res)
    _assert_ran_and_redrew(res)


def _assert_ran_and_redrew(res) -> None:
    """No cell shows an error or a dialog, and every slider of every view redrew its figure."""
    name = res.notebook
    assert not res.errors, f"{name}: cells show errors: {res.errors}"
    assert res.dialogs == [], f"{name}: unexpected dialogs or news prompt: {res.dialogs}"
    assert res.screenshots and all(os.path.getsize(s) > 10_000 for s in res.screenshots)
    assert all(v.has_figure for v in res.views), f"{name}: a slider view shows no figure"
    unchanged = [f"cell {v.cell}: {v.inert}" for v in res.views if not v.changed]
    assert not unchanged, f"{name}: sliders that did not redraw their figure: {unchanged}"
    for v in res.views:
        for sl in v.sliders:
            print(f"{name} cell {v.cell} slider {sl.label!r} {sl.value_before} -> {sl.value_after}"
                  f" ({sl.steps} step(s)): figure redrawn after {sl.latencies_ms} ms")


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
    (cell,) = [c for c in chapter.cells if c.cell_type == "code" and "W.record_app(" in c.source]
    # 8 s instead of the chapter's few seconds: the 2.2 s file loops three times or more, so one
    # clean repetition is there even if Chromium's capture drops a 10 ms buffer on a busy machine
    source, n = re.subn(r"duration_s=[0-9.]+", "duration_s=8.0", cell.source)
    assert n == 1, cell.source
    v4 = nbformat.v4
    nb = v4.new_notebook(cells=[v4.new_code_cell("from lifter_lib import widgets as W"),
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
        e = float(re.search(r"\nrestitution e = ([0-9.]+)", text).group(1))
        n_used = int(re.search(r"over (\d+) impacts", text).group(1))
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
