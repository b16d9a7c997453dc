"""Stability beyond the paper: the open-loop window (Section 2.2), the bounce map of Controller 1
(Section 4) and the eigenvalues fitted to simulated runs."""

from .bounce_map import (
    LoopAnalysis,
    LoopSetup,
    analyse_loop,
    bounce_map,
    controller1_eigenvalues,
    decoupled_eigenvalues,
    ideal_crank,
    loop_gains,
    loop_polynomials,
    orbit_guess,
)
from .fits import map_vs_simulator
from .open_loop import (
    OpenLoopScan,
    crank_period1,
    crank_window,
    detect_period,
    holmes_window,
    impact_jacobian,
    open_loop_apexes,
    orbit_release,
    period1_interval,
    schaal_atkeson_bounds,
    sinusoid_window_speed,
)

__all__ = ["LoopAnalysis", "LoopSetup", "OpenLoopScan", "analyse_loop", "bounce_map", "controller1_eigenvalues",
           "crank_period1", "crank_window", "decoupled_eigenvalues", "detect_period", "holmes_window", "ideal_crank",
           "impact_jacobian", "loop_gains", "loop_polynomials", "map_vs_simulator", "open_loop_apexes",
           "orbit_guess", "orbit_release", "period1_interval", "schaal_atkeson_bounds", "sinusoid_window_speed"]
