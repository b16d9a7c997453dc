"""Chapter 7's plots and widgets build headless and report bad input as a message."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lifter_lib import robustness  # noqa: E402
from lifter_lib import stability as st  # noqa: E402
from lifter_lib.plots import beyond as plots  # noqa: E402
from lifter_lib.sim import preset  # noqa: E402


def test_plots_return_axes():
    scan = st.open_loop_apexes(np.linspace(17, 22, 6), transient=20, keep=8)
    assert plots.bifurcation(scan, window=st.crank_window()) is not None
    a = st.analyse_loop(st.LoopSetup())
    assert plots.eigenvalues(a.eigenvalues, a.eigenvalues * 1.01) is not None
    m, = robustness.success_maps(preset("fig11", duration=2.0, hr=((0.0, 0.25),)),
                                 [("e_error", [-0.02, 0.0], "gain_scale", [0.5, 1.0])])
    assert m.kept.shape == (2, 2)
    err = np.where(m.kept, 1e3 * np.abs(m.error), np.nan)
    ax = plots.success_map(m.x, m.y, err, m.success, x_label="e error", label="|error| [mm]", vmax=50)
    assert ax.get_xlabel() == "e error" and ax.collections[0].get_clim() == (0.0, 50.0)
    plt.close("all")


def test_gains_app_builds():
    from lifter_lib.widgets.beyond import gains_app

    app = gains_app(duration=2.0)
    assert len(app.children) == 3 and app.result["collisions"] is not None  # two rows of sliders and the caption
    plt.close("all")
