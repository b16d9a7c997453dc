"""Slider apps for Chapters 5-6: open control at constant speed, and Controller 1's lifting run."""

from __future__ import annotations

from dataclasses import replace

from ..machine.motor import Motor
from ..plots.lifting import RunView
from ..plots.live import new_figure
from ..sim.presets import preset
from ..sim.simulator import SimResult
from ..sim.simulator import simulate as sim_simulate
from . import LiveApp, returned, slider


def _lifting_setup(e_error=-0.02, Kp=30.0, Ki=3.0, Kpy=10.0, Kiy=5.0, N=4, hr1=0.25, hr2=0.4,
                  alpha=0.3, duration=16.0, gain_units="crank"):
    """The Section 5 setup with the app's knobs."""
    s = preset("fig11")
    c1 = replace(s.c1, Kp=Kp, Ki=Ki, Kpy=Kpy, Kiy=Kiy, gain_units=gain_units)
    motor = Motor(a=s.motor.a, alpha=alpha, ts=s.motor.ts)
    return replace(s, c1=c1, e_real=c1.e + e_error, N=N, hr=((0.0, hr1), (8.0, hr2)), motor=motor,
                   duration=duration)


def lifting_app(*, simulate=None) -> LiveApp:
    """Sliders for the e error, the four gains, N, the two Hr and alpha; redraws Figs. 9-11's panels.

    Parameters
    ----------
    simulate : callable, optional
        Signature of :func:`lifter_lib.sim.simulate` (``setup -> SimResult``); default the
        library's.

    Returns
    -------
    LiveApp
    """
    s = preset("fig11")
    user, simulate = {"simulate": simulate}, simulate or sim_simulate
    controls = {
        "e_error": slider(-0.02, -0.15, 0.15, 0.01, "real e - nominal e [-]", fmt=".3g"),
        "Kp": slider(s.c1.Kp, 0.0, 120.0, 1.0, "Kp [rad/s per s]", fmt=".3g"),
        "Ki": slider(s.c1.Ki, 0.0, 30.0, 0.5, "Ki [rad/s per s]", fmt=".3g"),
        "Kpy": slider(s.c1.Kpy, 0.0, 60.0, 1.0, "Kpy [rad per m]", fmt=".3g"),
        "Kiy": slider(s.c1.Kiy, 0.0, 40.0, 0.5, "Kiy [rad per m]", fmt=".3g"),
        "N": slider(4, 1, 12, 1, "N (updates per flight) [-]"),
        "hr1": slider(0.25, 0.06, 0.8, 0.01, "Hr for t <= 8 s [m]", fmt=".3g"),
        "hr2": slider(0.40, 0.06, 0.8, 0.01, "Hr for t > 8 s [m]", fmt=".3g"),
        "alpha": slider(0.3, 0.0, 3.0, 0.1, "motor pole alpha [1/s]", fmt=".3g"),
    }

    def compute(**v):
        return returned(simulate(_lifting_setup(duration=s.duration, **v)), SimResult, "simulate", simulate)

    return LiveApp(compute, RunView(new_figure((9, 6)), "controller1"), controls,
                   failure="Cannot simulate", user_code=user)


def open_control_app(*, simulate=None) -> LiveApp:
    """Sliders for the constant crank speed, the release height and the simulated time (Section 2.2).

    Parameters
    ----------
    simulate : callable, optional
        As in :func:`lifting_app`; each move re-runs the simulation (on release).

    Returns
    -------
    LiveApp
    """
    user, simulate = {"simulate": simulate}, simulate or sim_simulate
    controls = {
        "crank_speed": slider(19.0, 0.0, 40.0, 0.5, "crank speed [rad/s]", fmt=".3g"),
        "release_height": slider(0.15, 0.02, 1.0, 0.01, "release height [m]", fmt=".3g"),
        "duration": slider(10.0, 1.0, 30.0, 1.0, "simulated time [s]", fmt=".3g"),
    }

    def compute(crank_speed, release_height, duration):
        r = returned(simulate(preset("open-loop", crank_speed=crank_speed, release_height=release_height,
                                     duration=duration)), SimResult, "simulate", simulate)
        return r, f"constant crank speed {crank_speed:g} rad/s: {r.status}, {len(r.collisions)} hits"

    return LiveApp(compute, RunView(new_figure((9, 6)), "open"), controls, failure="Cannot simulate",
                   user_code=user)

