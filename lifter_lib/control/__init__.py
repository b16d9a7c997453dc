"""The control (Sections 3-4): the minimum-energy plan (Eqs. 3-8, :mod:`.min_energy`), Controller 2's
receding horizon (Section 3.2, Eq. 9, :mod:`.rhc`) and Controller 1 (Eqs. 10-21, :mod:`.controller1`)."""

from . import controller1, min_energy, rhc
from .controller1 import (
           Controller1Params,
           Controller1State,
           Measurement,
           Targets,
           choose_revolution,
           next_targets,
)
from .min_energy import coefficients, plan_energy
from .rhc import FIG6, FIG7, PRINTED_PI, MotorRun, open_loop

__all__ = ["controller1", "min_energy", "rhc",
           "Controller1Params", "Controller1State", "Measurement", "Targets", "choose_revolution", "next_targets",
           "coefficients", "plan_energy", "FIG6", "FIG7", "PRINTED_PI", "MotorRun", "open_loop"]
