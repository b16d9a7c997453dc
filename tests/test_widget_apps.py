"""Every interactive view of the course draws, follows every control and reports bad values.

Outside a kernel a :class:`lifter_lib.widgets.LiveApp` redraws at once when a control changes, and
an error that is not a LifterError raises, so these tests see what a student's browser would
only show as a message. The nbclient test runs the apps in a real kernel, in full mode, the way
``jupyter nbconvert --execute`` does.
"""

import json
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import nbformat  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lifter_lib import sound as acoustics  # noqa: E402
from lifter_lib.errors import LifterError  # noqa: E402
from lifter_lib.plots.live import LiveFigure, View, new_figure  # noqa: E402
from lifter_lib.widgets import LiveApp, beyond, control, lifting, machine, slider  # noqa: E402
from lifter_lib.widgets import acoustics as wa  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data"
PNG = b"\x89PNG\r\n\x1a\n"


def _detector():
    truth = json.loads((DATA / "drop_test.json").read_text())["impact_times_s"]
    return wa.detector_explorer(acoustics.load_recording(DATA / "drop_test.wav"), truth=truth)


APPS = {
    "01 mechanism": machine.mechanism_app,
    "02 open loop": control.open_loop_app,
    "03 rhc": control.rhc_app,
    "03 division": control.division_app,
    "04 detector": _detector,
    "05 open control": lifting.open_control_app,
    "06 lifting": lifting.lifting_app,
    "07 gains": lambda: beyond.gains_app(duration=4.0),
}


@pytest.fixture(scope="module")
def apps():
    plt.close("all")  # figures other tests left open are not the views'
    built = {name: make() for name, make in APPS.items()}
    yield built
    plt.close("all")


@pytest.mark.parametrize("name", APPS)
def test_app_draws_a_figure_and_leaves_no_pyplot_figure(apps, name):
    app = apps[name]
    assert app.png.startswith(PNG) and len(app.png) > 10_000
    assert not app.error, app.message
    assert all("[" in w.description for w in app.controls.values() if hasattr(w, "max")), "unit in every label"
    assert not plt.get_fignums(), "a live view must not create pyplot figures"


def _candidates(w):
    """Values to try for a control, nearest first (a small move can draw the same picture)."""
    if hasattr(w, "options"):
        return [o for o in w.options if o != w.value]
    steps = [w.value + k * w.step for k in range(1, 16)] + [w.value - k * w.step for k in range(1, 16)]
    return [v for v in steps if w.min <= v <= w.max]


@pytest.mark.parametrize("name", APPS)
def test_every_control_redraws_the_figure(apps, name):
    """Each control, moved from its start, changes the picture (some small moves draw the same one)."""
    app = apps[name]
    for key, w in app.controls.items():
        start, before = w.value, app.png
        for v in _candidates(w):
            w.value = v
            if app.png != before:
                break
        assert app.png != before, f"{name}: moving {key} never changed the figure ({app.message})"
        w.value = start
        assert not app.error, f"{name}, {key} back at {start}: {app.message}"


@pytest.mark.parametrize("name", APPS)
@pytest.mark.parametrize("end", ["min", "max"])
def test_controls_at_their_limits_draw_or_explain(apps, name, end):
    app = apps[name]
    starts = app.values()
    for w in app.controls.values():
        if hasattr(w, "max"):
            w.value = getattr(w, end)  # a non-LifterError would raise here
            assert not app.error or ("Traceback" not in app.message and len(app.message.splitlines()) == 1)
    for key, v in starts.items():
        app.controls[key].value = v
    assert app.refresh(), app.message


def test_rhc_out_of_range_message():
    app = control.rhc_app()
    app.controls["N"].value = 120  # dh = 0.5 s / 120 < ts
    assert app.error and app.message.startswith("Not possible: update interval dh")
    app.controls["N"].value = 10
    assert not app.error and "N = 10" in app.message


def test_apps_run_the_function_they_are_given():
    calls = []

    def my_loop(plant, x0, yT, vT, T, *, N, a_model, hold):
        calls.append(N)
        from lifter_lib.control.rhc import shrinking_horizon

        return shrinking_horizon(plant, x0, yT, vT, T, N=N, a_model=a_model, hold=hold)

    app = control.rhc_app(loop=my_loop)
    app.controls["N"].value = 7
    assert calls == [10, 7] and "N = 7" in app.message

    def broken(plant, x0, yT, vT, T, *, N, a_model, hold):
        return np.zeros(3)[5]

    app = control.rhc_app(loop=broken)  # a student's bug: a message, never a traceback
    assert app.error and app.message.startswith("Error in your function (loop=broken): IndexError:")
    assert app.png == b""


def test_a_function_that_returns_the_wrong_thing_is_told_what_to_return():
    def my_sim(setup):
        return len(setup.hr)  # the number of phases, not the run

    def my_analysis(setup):
        return None  # a stub that forgot to return

    def my_detect(rec, settings):
        return list(acoustics.detect_impacts(rec, settings).times)  # the times, not the Impacts

    def my_bug(setup):
        raise ValueError("first line\nsecond line")

    from lifter_lib.sound.synth import drop_impacts, render

    rec = acoustics.load_recording(render(*drop_impacts(0.3, 0.65), 48_000), 48_000)
    for app, says in [(lifting.lifting_app(simulate=my_sim), "simulate=my_sim returned int; it must return SimResult"),
                      (lifting.open_control_app(simulate=my_sim), "simulate=my_sim returned int; it must return SimResult"),
                      (beyond.gains_app(4.0, analyse=my_analysis), "analyse=my_analysis returned NoneType; it must return LoopAnalysis"),
                      (wa.detector_explorer(rec, detect=my_detect), "detect=my_detect returned list; it must return Impacts"),
                      (lifting.lifting_app(simulate=my_bug), "(simulate=my_bug): ValueError: first line second line")]:
        assert app.error and says in app.message and "\n" not in app.message, app.message


def test_each_app_takes_its_function():
    from lifter_lib.machine.linkage import Linkage
    from lifter_lib.sim import simulate

    seen = []
    lifting.open_control_app(simulate=lambda s: seen.append("sim") or simulate(s))
    machine.mechanism_app(height=lambda k, th: seen.append("height") or Linkage.height(k, th))
    control.open_loop_app(open_loop=lambda *a, **k: seen.append("ol") or control.rhc.open_loop(*a, **k))
    rec = acoustics.load_recording(DATA / "drop_test.wav")
    wa.detector_explorer(rec, detect=lambda r, s: seen.append("detect") or acoustics.detect_impacts(r, s))
    assert {"sim", "height", "ol", "detect"} <= set(seen)
    plt.close("all")


def test_live_png_decodes_to_the_rendered_pixels():
    import io

    from PIL import Image

    live = LiveFigure(_LineView(new_figure((3, 2))))
    live.view.update(1.0)
    img = Image.open(io.BytesIO(live.png()))
    assert img.mode == "RGB"  # the figure is opaque: sent without its alpha channel
    assert np.array_equal(np.asarray(img.convert("RGBA")), live.render())


def test_png_strips_reused_only_where_the_pixels_did_not_change():
    import io
    import struct
    import zlib

    from PIL import Image

    from lifter_lib.plots.live import png_of

    def idat(png):  # the zlib stream of the image, its CRCs checked
        pos, out = 8, b""
        while pos < len(png):
            (n,), kind = struct.unpack(">I", png[pos:pos + 4]), png[pos + 4:pos + 8]
            data = png[pos + 8:pos + 8 + n]
            assert struct.unpack(">I", png[pos + 8 + n:pos + 12 + n])[0] == zlib.crc32(kind + data)
            out += data if kind == b"IDAT" else b""
            pos += 12 + n
        return out

    rgba = np.random.default_rng(7).integers(0, 256, (41, 9, 4), dtype=np.uint8)  # 16 + 16 + 9 rows
    strips: dict = {}
    for changed_row in (None, 20, 40):
        if changed_row is not None:
            rgba[changed_row, 3] ^= 1
        before = {i: part for i, (_, part) in strips.items()}
        png = png_of(rgba, strips)
        rows = np.frombuffer(zlib.decompress(idat(png)), np.uint8).reshape(41, 1 + 4 * 9)  # Adler-32 checked
        assert np.array_equal(rows[:, 1:].reshape(rgba.shape), rgba) and not rows[:, 0].any()
        assert np.array_equal(np.asarray(Image.open(io.BytesIO(png))), rgba)
        again = {i for i, (_, part) in strips.items() if part is before.get(i)}
        assert again == ({0, 16, 32} - {16 * (changed_row // 16)} if changed_row is not None else set())
    assert png_of(rgba) == png  # without a cache: the same bytes


class _LineView(View):
    def __init__(self, fig):
        super().__init__(fig)
        self.ax = fig.add_subplot()
        self.line = self.track(self.ax.plot([], [])[0])
        self.on_top(self.ax.legend([self.line], ["y"]))

    def update(self, k):
        x = np.linspace(0, 1, 50)
        self.line.set_data(x, k * x)
        self.fit(self.ax, "x", x, margin=0)
        self.fit(self.ax, "y", k * x)
        return f"k = {k}"


def test_live_figure_blits_until_the_limits_change():
    view = _LineView(new_figure((3, 2)))
    live = LiveFigure(view)
    view.update(1.0)
    first = live.png()
    view.update(0.9)  # still inside the limits and more than half of them: background reused
    second = live.png()
    assert (live.full_draws, live.blits) == (1, 1) and first != second
    view.update(10.0)  # leaves the limits: full redraw
    live.png()
    assert live.full_draws == 2
    # the blitted picture equals a full draw of the same state
    view.update(0.9)
    fresh = _LineView(new_figure((3, 2)))
    fresh.update(10.0)
    fresh.update(0.9)
    assert fresh.ax.get_ylim() == view.ax.get_ylim()
    assert np.array_equal(LiveFigure(fresh).render(), live.render())


def test_live_figure_keeps_the_unchanged_first_artists_and_draws_the_same_pixels():
    from lifter_lib.plots.machine import MechanismView
    from lifter_lib.widgets.machine import _mechanism_state

    app = machine.mechanism_app()
    view, live = app.view, app.live
    curves = view.dynamic.index(view.crank)  # what only the rod changes is tracked first
    states = [(-28.0, 0.2)]
    # new angles, a rod that keeps the limits, one that changes them, and angles again
    for th, L2 in ((-27.0, 0.2), (-26.0, 0.2), (-26.0, 0.205), (-25.0, 0.205), (-24.0, 0.205), (-24.0, 0.3),
                   (100.0, 0.3), (101.0, 0.3)):
        new_rod = L2 != states[-1][1]
        app.controls["theta_deg"].value, app.controls["L2"].value = th, L2
        states.append((th, L2))
        assert not any(a.stale for a in view.dynamic)
        assert new_rod or live._layer[0] == curves, (th, L2)  # a new angle alone: the curves are not drawn
        fresh = LiveFigure(MechanismView(new_figure(live.fig.get_size_inches())))  # live: no caption drawn
        for state in states:
            fresh.view.update(_mechanism_state(*state))
        assert np.array_equal(fresh.render(), live.render()), (th, L2)
    assert live.full_draws < len(states)
    plt.close("all")


def test_live_app_messages_and_merged_moves():
    k = slider(1.0, 0.0, 5.0, 0.5, "k [-]")
    assert isinstance(slider(1, 0, 5, 1, "n [-]").value, int) and isinstance(k.value, float)

    def compute(k):
        if k == 0:
            raise LifterError("k must not be 0")
        return k

    app = LiveApp(compute, _LineView(new_figure((3, 2))), {"k": k})
    assert app.message == "k = 1.0"
    k.value = 0.0
    assert app.error and app.message == "Not possible: k must not be 0"
    k.value = 2.0
    assert not app.error and app.result == 2.0


def _apps_notebook() -> nbformat.NotebookNode:
    v4 = nbformat.v4
    cells = [v4.new_code_cell("import json\nfrom pathlib import Path\nimport lifter_lib\n"
                              "from lifter_lib import sound as acoustics\n"
                              "from lifter_lib.widgets import acoustics as wa, beyond, control, lifting, machine\n"
                              "DATA = Path(lifter_lib.__file__).resolve().parents[1] / 'data'")]
    calls = ["machine.mechanism_app()", "control.open_loop_app()", "control.rhc_app()",
             "control.division_app()",
             "wa.detector_explorer(acoustics.load_recording(DATA / 'drop_test.wav'), "
             "truth=json.loads((DATA / 'drop_test.json').read_text())['impact_times_s'])",
             "lifting.open_control_app()", "lifting.lifting_app()", "beyond.gains_app(duration=4.0)"]
    cells += [v4.new_code_cell(c) for c in calls]
    return v4.new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "language": "python",
                                                                  "display_name": "Python 3"}})


@pytest.mark.slow
def test_apps_in_a_kernel_in_full_mode_show_their_figures(tmp_path, monkeypatch):
    """In a kernel, outside the test flag: every app cell ends with its figure as a plain PNG output.

    No Output widget is involved (the views used to draw into one, and nbclient's stand-in for it
    sends on the shell channel while the reply is awaited, which stalled chapter 5 now and then),
    so the executed notebook shows the figures without any widget state.
    """
    from nbclient import NotebookClient

    monkeypatch.delenv("LIFTER_UNDER_TEST", raising=False)
    monkeypatch.delenv("MPLBACKEND", raising=False)
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))
    nb = _apps_notebook()
    NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    for cell in nb.cells[1:]:
        kinds = [(o["output_type"], sorted(o.get("data", {}))) for o in cell.outputs]
        assert ("display_data", ["application/vnd.jupyter.widget-view+json", "text/plain"]) in kinds, kinds
        assert ("display_data", ["image/png", "text/plain"]) in kinds, (cell.source, kinds)
        assert not any(o["output_type"] == "error" for o in cell.outputs)
    state = nb.metadata.get("widgets", {}).get("application/vnd.jupyter.widget-state+json", {}).get("state", {})
    assert state and not [m for m in state.values() if m.get("model_name") == "OutputModel"]
    # a static render (nbconvert to HTML) shows every view's figure, with or without widget state
    from nbconvert import HTMLExporter

    for keep_state in (True, False):
        if not keep_state:
            nb.metadata.pop("widgets", None)
        body, _ = HTMLExporter().from_notebook_node(nb)
        assert body.count('src="data:image/png;base64,') == len(nb.cells) - 1


def test_the_live_app_pattern_runs():
    """A LiveApp built by hand around the library's loop (the pattern a chapter follows)."""
    from lifter_lib.control import rhc
    from lifter_lib.plots.control import RunsView
    from lifter_lib.widgets import LiveApp, slider

    def compute(alpha, N):
        sc = rhc.FIG6.with_(alpha=alpha, N=N)
        runs = {"mine": rhc.shrinking_horizon(sc.plant(), sc.x0, sc.yT, sc.vT, sc.T, N=sc.N)}
        return runs, f"N = {sc.N}"

    app = LiveApp(compute, RunsView(new_figure((7, 5)), ["mine"], quantities=("speed", "input")),
                  {"alpha": slider(0.3, 0.0, 3.0, 0.1, "α, plant pole [1/s]", continuous=True),
                   "N": slider(10, 1, 50, 1, "N, divisions [-]")}, user_code={"compute": compute})
    assert app.png.startswith(PNG) and app.message == "N = 10"
    app.controls["N"].max = 200
    app.controls["N"].value = 200  # dh = 2.5 ms < ts
    assert app.error and "dh" in app.message

