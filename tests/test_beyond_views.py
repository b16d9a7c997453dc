"""Chapter 7's plots and widgets build headless and report bad input as a message."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lifter_lib import robustness  # noqa: E402
from lifter_lib import stability as st  # noqa: E402
from lifter_lib.plots import beyond as plots  # noqa: E402
from lifter_lib.sim import (
    batch,  # noqa: E402
    preset,  # noqa: E402
)


def test_plots_return_axes():
    scan = st.open_loop_apexes(np.linspace(17, 22, 6), transient=20, keep=8)
    assert plots.bifurcation(scan, window=st.crank_window()) is not None
    a = st.analyse_loop(st.LoopSetup())
    assert plots.eigenvalues(a.eigenvalues, a.eigenvalues * 1.01) is not None
    m, = robustness.success_maps(preset("fig11", duration=2.0, hr=((0.0, 0.25),)),
                                 [("e_error", [-0.02, 0.0], "gain_scale", [0.5, 1.0])])
    assert m.kept.shape == (2, 2)
    assert plots.success_map(m) is not None
    txt = plots.markdown_table([{"a": 1.0, "b": float("nan")}], ["a", "b"])
    assert txt.splitlines()[2] == "| 1 | – |"
    plt.close("all")


def test_widgets_build_and_progress_bar_moves():
    from lifter_lib.widgets.beyond import gains_app, progress_bar

    app = gains_app(duration=2.0)
    assert len(app.children) == 2
    bar, cb = progress_bar()
    batch.simulate_batch([preset("fig11", duration=1.0)], progress=cb)
    assert bar.value == bar.max and bar.bar_style == "success"
    plt.close("all")
