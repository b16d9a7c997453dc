"""The simulators (Sections 2.2 and 5): one run at a time, or many runs batched, and the paper's runs
as presets."""

from .batch import simulate_batch, vary
from .presets import PRESETS, preset
from .simulator import LiftingSetup, SimResult, simulate
from .stages import plate_at
from .summaries import phase_peak_errors, phase_summaries

__all__ = ["LiftingSetup", "PRESETS", "SimResult", "phase_peak_errors", "phase_summaries", "plate_at",
           "preset", "simulate", "simulate_batch", "vary"]
