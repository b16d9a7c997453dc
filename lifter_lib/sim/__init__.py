"""The simulators (Sections 2.2 and 5): one run at a time or many batched, and the paper's runs as
presets."""

from .batch import simulate_batch, vary
from .presets import preset
from .simulator import LiftingSetup, SimResult, simulate
from .stages import plate_at
from .summaries import phase_peak_errors

__all__ = ["LiftingSetup", "SimResult", "simulate", "simulate_batch", "vary", "preset", "phase_peak_errors",
           "plate_at"]
