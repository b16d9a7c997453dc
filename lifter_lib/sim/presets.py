"""The paper's runs as named setups (Sections 2.2 and 5, Figs. 3-4 and 9-11)."""

from __future__ import annotations

from dataclasses import replace

from ..control.controller1 import Controller1Params
from ..errors import LifterError
from .simulator import LiftingSetup

PRESETS = ("fig9", "fig10", "fig11", "open-loop")

#: open control's crank speed [rad/s] and release height [m]: the bounce settles there, one revolution
#: per bounce (Chapter 5's scan, the paper's "trial and error").
OPEN_LOOP_SPEED = 19.0
OPEN_LOOP_RELEASE = 0.15


def preset(name: str, **overrides) -> LiftingSetup:
    """The paper's runs as setups (``overrides`` replace fields, e.g. ``duration=60``).

    Parameters
    ----------
    name : {"fig9", "fig10", "fig11", "open-loop"}
        Section 5's runs: Controller 1 without feedback (fig9), with time feedback (fig10), with time
        and height feedback (fig11); or Section 2.2's open control (the crank at 19 rad/s).
    **overrides
        :class:`LiftingSetup` fields to replace (validated like the setup's own).

    Returns
    -------
    LiftingSetup

    Examples
    --------
    >>> preset("fig10").c1.Kpy, preset("open-loop", duration=2.0).duration
    (0.0, 2.0)
    """
    if name == "fig9":
        s = LiftingSetup(c1=Controller1Params().without_feedback())
    elif name == "fig10":
        s = LiftingSetup(c1=replace(Controller1Params(), Kpy=0.0, Kiy=0.0))
    elif name == "fig11":
        s = LiftingSetup()
    elif name == "open-loop":
        s = LiftingSetup(controller="open", crank_speed=OPEN_LOOP_SPEED, release_height=OPEN_LOOP_RELEASE,
                         duration=10.0, hr=((0.0, 0.25),))
    else:
        raise LifterError(f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}"[:200])
    unknown = sorted(set(overrides) - set(LiftingSetup.__dataclass_fields__))
    if unknown:
        raise LifterError(f"preset {name}: LiftingSetup has no field {', '.join(unknown)}")
    return replace(s, **overrides) if overrides else s
