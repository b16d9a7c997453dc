"""The Chapter 5-6 slider apps: their callbacks run at every slider limit without raising."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from lifter_lib.widgets.lifting import lifting_app, lifting_setup, open_control_app  # noqa: E402


def _text(capsys):
    """Captured stdout without the terminal line-clearing codes some front ends emit."""
    return capsys.readouterr().out.replace("\x1b[2K", "").replace("\r", "")


@pytest.mark.parametrize("make", [lifting_app, open_control_app])
@pytest.mark.parametrize("which", ["min", "max"])
def test_callbacks_at_slider_limits(make, which, capsys):
    app = make()
    capsys.readouterr()  # the first draw, made when the app is built
    kw = {w._kwarg: getattr(w, which) for w in app.kwargs_widgets}
    app.f(**kw)  # the callback itself: any exception other than LifterError would propagate
    out = _text(capsys)
    # either a message, or one figure shown (lifter_lib.widgets.show displays a PNG; outside a
    # kernel IPython's display prints the Image's repr)
    assert out.startswith("Cannot simulate:") or out.startswith("<IPython.core.display.Image object>")
    assert not plt.get_fignums()  # the shown figure was closed


def test_bad_combination_is_a_message(capsys):
    app = lifting_app()
    capsys.readouterr()  # the first draw, made when the app is built
    kw = {w._kwarg: w.value for w in app.kwargs_widgets}
    kw["hr1"] = 0.01  # below Y_pref: the setup refuses it
    app.f(**kw)
    assert _text(capsys).startswith("Cannot simulate: Hr = 0.01 m must be above")


def test_lifting_setup_maps_the_knobs():
    s = lifting_setup(e_error=0.05, Kp=1.0, N=6, hr1=0.3, hr2=0.5, alpha=1.0)
    assert s.e_real == pytest.approx(0.70) and s.c1.Kp == 1.0 and s.N == 6
    assert s.hr == ((0.0, 0.3), (8.0, 0.5)) and s.motor.alpha == 1.0
