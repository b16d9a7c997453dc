"""Stability beyond the paper: the open-loop window (Section 2.2), the bounce map of Controller 1
(Section 4) and its eigenvalues against those fitted to simulated runs."""

from .bounce_map import (
           LoopSetup,
           analyse_loop,
           ideal_crank,
           loop_gains,
           loop_polynomials,
           orbit_guess,
)
from .fits import map_vs_simulator
from .open_loop import (
           crank_window,
           detect_period,
           holmes_window,
           impact_jacobian,
           open_loop_apexes,
           orbit_release,
)

__all__ = ["LoopSetup", "analyse_loop", "loop_gains", "loop_polynomials", "ideal_crank", "orbit_guess",
           "crank_window", "detect_period", "holmes_window", "impact_jacobian", "open_loop_apexes", "orbit_release",
           "map_vs_simulator"]
