"""Stability beyond the paper: the open-loop window (Section 2.2), the bounce map of Controller 1
(Section 4) and its eigenvalues against those fitted to simulated runs. (The ``as`` imports are
helpers the chapters reach through this package; they are not in the public list.)
"""

from .bounce_map import (
           LoopAnalysis,
           LoopSetup,
           analyse_loop,
           decoupled_eigenvalues,
           loop_gains,
           loop_polynomials,
)
from .bounce_map import bounce_map as bounce_map
from .bounce_map import controller1_eigenvalues as controller1_eigenvalues
from .bounce_map import orbit_guess as orbit_guess
from .fits import map_vs_simulator
from .open_loop import (
           OpenLoopScan,
           crank_window,
           holmes_window,
           open_loop_apexes,
           schaal_atkeson_bounds,
)
from .open_loop import crank_period1 as crank_period1
from .open_loop import detect_period as detect_period
from .open_loop import impact_jacobian as impact_jacobian
from .open_loop import orbit_release as orbit_release
from .open_loop import period1_interval as period1_interval
from .open_loop import sinusoid_window_speed as sinusoid_window_speed

__all__ = ["LoopAnalysis", "LoopSetup", "OpenLoopScan", "analyse_loop", "crank_window", "decoupled_eigenvalues",
           "holmes_window", "loop_gains", "loop_polynomials", "map_vs_simulator", "open_loop_apexes",
           "schaal_atkeson_bounds"]
