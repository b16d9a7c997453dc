"""Interactive view of Chapter 7: Controller 1's eigenvalues against its gains."""

from __future__ import annotations

from dataclasses import replace
from functools import partial

import ipywidgets as W

from ..errors import LifterError, require_positive
from ..plots.live import new_figure
from . import LiveApp, returned, slider


def _gains_result(Kp, Ki, Kpy, Kiy, e_real, gain_units, *, duration=16.0, simulate=None, analyse=None) -> dict:
    """What :class:`~lifter_lib.plots.beyond.GainsView` draws for one set of gains."""
    from ..sim.presets import preset
    from ..sim.simulator import SimResult
    from ..sim.simulator import simulate as sim_simulate
    from ..stability.bounce_map import LoopAnalysis, LoopSetup, analyse_loop

    simulate, analyse = simulate or sim_simulate, analyse or analyse_loop
    base = preset("fig11", duration=duration)
    c1 = replace(base.c1, Kp=Kp, Ki=Ki, Kpy=Kpy, Kiy=Kiy, gain_units=gain_units)
    s = replace(base, c1=c1, e_real=e_real)
    r = returned(simulate(s), SimResult, "simulate", simulate)
    try:
        an = analyse(LoopSetup(Hr=0.25, e_real=e_real, c1=c1))
    except LifterError as exc:
        lam, head = None, f"Hr = 0.25 m: no fixed point ({exc})"
    else:  # (a wrong return is the student's error, not "no fixed point")
        an = returned(an, LoopAnalysis, "analyse", analyse)
        lam, head = an.eigenvalues, f"Hr = 0.25 m: max |λ| = {an.spectral_radius:.3f}"
    hr_t = [t for t, _ in s.hr] + [s.duration]
    hr_h = [h for _, h in s.hr] + [s.hr[-1][1]]
    return {"eigenvalues": lam, "collisions": r.collisions, "hr": (hr_t, hr_h),
            "caption": f"{head}; simulated run: {r.describe()[:90]}"}


def gains_app(duration: float = 16.0, *, simulate=None, analyse=None) -> LiveApp:
    """Sliders for Kp, Ki, Kpy, Kiy, the gain units and the real e: the bounce map's eigenvalues
    (ideal Controller 2) beside the simulated apex sequence of Section 5's run with those gains.

    Parameters
    ----------
    duration : float
        Simulated time [s].
    simulate, analyse : callable, optional
        As in :func:`_gains_result`; default the library's.

    Returns
    -------
    LiveApp
    """
    from ..plots.beyond import GainsView

    duration = require_positive("gains_app: duration", duration)
    s_ = partial(slider, width="330px")
    controls = {
        "Kp": s_(30.0, 0.0, 80.0, 1.0, "Kp [rad/s per s]"),
        "Ki": s_(3.0, 0.0, 60.0, 1.0, "Ki [rad/s per s]"),
        "Kpy": s_(10.0, -5.0, 40.0, 1.0, "Kpy [rad per m]"),
        "Kiy": s_(5.0, 0.0, 60.0, 1.0, "Kiy [rad per m]"),
        "e_real": s_(0.63, 0.50, 0.80, 0.005, "real e [-]"),
        "gain_units": W.ToggleButtons(options=["crank", "plate"], value="crank", description="gains read as"),
    }

    def compute(**v):
        return _gains_result(**v, duration=duration, simulate=simulate, analyse=analyse)

    return LiveApp(compute, GainsView(new_figure((10, 3.6))), controls,
                   rows=[["Kp", "Ki", "Kpy"], ["Kiy", "e_real", "gain_units"]],
                   failure="Cannot simulate", user_code={"simulate": simulate, "analyse": analyse})
