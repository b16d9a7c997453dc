"""Slider views of Chapters 2-3 (Controller 2): re-run a controller and redraw its runs.

Each app takes the controller function it runs (signature of :func:`lifter_lib.control.rhc.open_loop`
or :func:`lifter_lib.control.rhc.shrinking_horizon`), so the sliders can drive the student's own.
"""

from __future__ import annotations

import ipywidgets as W

from ..control import rhc
from ..control.min_energy import HOLDS
from ..errors import require
from ..plots.control import RunsView
from ..plots.live import new_figure
from . import STYLE, LiveApp, slider

_TS_OPTIONS = (1.0, 2.0, 2.5, 5.0, 10.0, 25.0)


def _run(fn, sc: rhc.Scenario, hold: str, **kw):
    run = fn(sc.plant(), sc.x0, sc.yT, sc.vT, sc.T, a_model=sc.a, hold=hold, **kw)
    require(isinstance(run, rhc.MotorRun), f"{getattr(fn, '__name__', 'the controller')} must return a MotorRun, "
                                           f"got {type(run).__name__}")
    return run


def rhc_runs(alpha=0.3, N=10, ts_ms=5.0, T=0.5, yT_pi=4.0, vT_pi=5.3, y0_pi=2.0, v0_pi=5.3,
             hold="mid", pi=None, *, loop=rhc.shrinking_horizon, open_loop=rhc.open_loop):
    """Classical (open-loop) and RH control of one Section 3.3 setting: ``(runs, title)``."""
    sc = rhc.Scenario("slider", y0_pi=y0_pi, v0_pi=v0_pi, yT_pi=yT_pi, vT_pi=vT_pi, T=T,
                      N=N, ts=ts_ms / 1000.0, alpha=alpha,
                      pi=rhc.PRINTED_PI if pi is None else pi)
    ol, rh = _run(open_loop, sc, hold), _run(loop, sc, hold, N=sc.N)
    title = (f"N = {sc.N}: final speed error classical {ol.final_speed_error:+.3f} rad/s, "
             f"RH {rh.final_speed_error:+.3f} rad/s")
    return {"classical (open loop)": ol, "RH control": rh}, title


def division_runs(N_small=4, N_large=10, alpha=0.3, ts_ms=5.0, hold="mid", *, loop=rhc.shrinking_horizon):
    """Fig. 7 (from rest) with two division numbers."""
    ts = ts_ms / 1000.0
    runs, parts = {}, []
    for key, N in zip(("first N", "second N"), (N_small, N_large), strict=True):
        sc = rhc.FIG7.with_(N=N, alpha=alpha, ts=ts)
        r = _run(loop, sc, hold, N=N)
        runs[key] = r
        parts.append(f"N = {N}: error {r.final_speed_error:+.3f} rad/s, last slope {r.last_interval_slope:.0f} V/s")
    return runs, ", ".join(parts)


def open_loop_runs(alpha=0.3, a=1.0, T=0.5, *, open_loop=rhc.open_loop):
    """Chapter 2: Fig. 6's open-loop plan applied to the model (alpha = 0) and to a plant with pole alpha."""
    runs = {}
    for key, al in (("plant α = 0 (the model)", 0.0), ("plant with the slider's α", alpha)):
        runs[key] = _run(open_loop, rhc.FIG6.with_(alpha=al, a=a, T=T), "mid")
    last = runs["plant with the slider's α"]
    title = (f"open loop, α = {alpha:g} 1/s: final angle error {last.final_angle_error:+.3f} rad, "
             f"speed error {last.final_speed_error:+.3f} rad/s")
    return runs, title


def _hold():
    return W.Dropdown(options=HOLDS, value="mid", description="hold of the plan", style=STYLE)


def rhc_app(*, loop=None, open_loop=None) -> LiveApp:
    """Sliders from Fig. 6's alpha, N, ts, T and terminal state: classical against RH control (Chapter 3).

    Parameters
    ----------
    loop, open_loop : callable, optional
        The controllers run (signatures in the module docstring); default the library's.

    Returns
    -------
    LiveApp
    """
    sc = rhc.FIG6
    user = {"loop": loop, "open_loop": open_loop}
    loop, open_loop = loop or rhc.shrinking_horizon, open_loop or rhc.open_loop
    controls = {
        "alpha": slider(sc.alpha, 0.0, 3.0, 0.1, "α, plant pole [1/s]", continuous=True),
        "N": slider(sc.N, 1, 120, 1, "N, divisions [-]", continuous=True),
        "ts_ms": W.Dropdown(options=sorted({*_TS_OPTIONS, sc.ts * 1000}), value=sc.ts * 1000,
                            description="ts, sampling [ms]", style=STYLE),
        "T": slider(sc.T, 0.1, 1.5, 0.05, "T, horizon [s]", continuous=True),
        "yT_pi": slider(sc.yT_pi, 0.0, 8.0, 0.1, "y(T) [π rad]", continuous=True),
        "vT_pi": slider(sc.vT_pi, 0.0, 10.0, 0.1, "y'(T) [π rad/s]", continuous=True),
        "hold": _hold(),
    }

    def compute(**v):
        return rhc_runs(**v, y0_pi=sc.y0_pi, v0_pi=sc.v0_pi, pi=sc.pi, loop=loop, open_loop=open_loop)

    view = RunsView(new_figure((7, 6.2)), ["classical (open loop)", "RH control"])
    return LiveApp(compute, view, controls, user_code=user)


def division_app(*, loop=None) -> LiveApp:
    """Sliders for the two division numbers of Fig. 7, alpha and ts.

    Parameters
    ----------
    loop : callable, optional
        The RH controller run (signature in the module docstring); default the library's.

    Returns
    -------
    LiveApp
    """
    user, loop = {"loop": loop}, loop or rhc.shrinking_horizon
    controls = {
        "N_small": slider(4, 1, 50, 1, "N (first) [-]", continuous=True),
        "N_large": slider(10, 1, 50, 1, "N (second) [-]", continuous=True),
        "alpha": slider(0.3, 0.0, 3.0, 0.1, "α, plant pole [1/s]", continuous=True),
        "ts_ms": W.Dropdown(options=(1.0, 2.5, 5.0, 10.0), value=5.0, description="ts, sampling [ms]",
                            style=STYLE),
        "hold": _hold(),
    }
    view = RunsView(new_figure((7, 4.4)), ["first N", "second N"], ("speed", "input"))
    return LiveApp(lambda **v: division_runs(**v, loop=loop), view, controls, user_code=user)


def open_loop_app(*, open_loop=None) -> LiveApp:
    """Sliders for the plant pole alpha, the gain a and the horizon T (open-loop plan, Chapter 2).

    Parameters
    ----------
    open_loop : callable, optional
        The open-loop controller run (signature in the module docstring); default the library's.

    Returns
    -------
    LiveApp
    """
    user, open_loop = {"open_loop": open_loop}, open_loop or rhc.open_loop
    controls = {
        "alpha": slider(0.3, 0.0, 3.0, 0.1, "α, plant pole [1/s]", continuous=True),
        "a": W.FloatLogSlider(value=1.0, base=10, min=-1, max=1, step=0.1, description="a, gain [rad/(V s²)]",
                              continuous_update=True, style=STYLE, layout=W.Layout(width="420px")),
        "T": slider(0.5, 0.1, 1.5, 0.05, "T, horizon [s]", continuous=True),
    }
    view = RunsView(new_figure((7, 6.2)), ["plant α = 0 (the model)", "plant with the slider's α"])
    return LiveApp(lambda **v: open_loop_runs(**v, open_loop=open_loop), view, controls, user_code=user)

