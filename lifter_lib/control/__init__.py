"""The control (Sections 3-4): the minimum-energy plan (Eqs. 3-8), Controller 2's receding horizon
(Section 3.2, Eq. 9) and Controller 1 (Eqs. 10-21)."""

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

__all__ = ["Controller1Params", "Controller1State", "Measurement", "Targets", "next_targets", "choose_revolution",
           "coefficients", "plan_energy", "MotorRun", "open_loop", "FIG6", "FIG7", "PRINTED_PI"]
