"""What a finished run says: the mean apex over a window and each Hr phase's error (Section 5).

Each phase is "measured", "short" (less than the window simulated), "no data" (no apex in the
window) or "not reached" (it starts after the run ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import require
from ..output import _json_safe
from .simulator import SimResult

#: the length of the window a phase's mean apex is taken over [s] (Section 5's "last 2 s")
WINDOW = 2.0
_EPS = 1e-9  # [s] slack for float round-off of the window ends


@dataclass(frozen=True)
class PhaseSummary:
    """One Hr phase of a run, measured over its last :data:`WINDOW` seconds."""

    hr: float
    t_start: float
    t_end: float
    data_s: float
    n_apexes: int
    mean_apex: float
    error: float
    status: str
    note: str = ""

    def __iter__(self):  # unpacks as (Hr, mean apex, Hr - mean apex)
        return iter((self.hr, self.mean_apex, self.error))

    def __getitem__(self, i):
        return tuple(self)[i]

    def __len__(self) -> int:
        return 3

    def describe(self) -> str:
        """One line for people: the phase, its mean apex and error, or why there is none."""
        head = f"Hr {self.hr:g} m"
        if self.status == "not reached":
            return f"{head}: not measured: the phase starts at {self.t_start:g} s, when the run has ended"
        span = f"{self.t_start:g}-{self.t_end:g} s"
        if self.status == "no data":
            return f"{head} ({span}): not measured: no apex in the phase's last {WINDOW:g} s ({self.note})"
        text = (f"mean apex {self.mean_apex:.4f} m, error {self.error * 1e3:+.1f} mm "
                f"({self.n_apexes} apex{'es' if self.n_apexes != 1 else ''})")
        if self.status == "short":
            return (f"{head} ({span}): SHORT: only {self.data_s:.2f} s of data, less than the "
                    f"{WINDOW:g} s window; {text}; not comparable with a full phase")
        return f"{head} ({span}): over the phase's last {WINDOW:g} s {text}"

    def as_dict(self) -> dict:
        """JSON-ready: NaN becomes None."""
        return _json_safe({"Hr": self.hr, "t_start": self.t_start, "t_end": self.t_end, "status": self.status,
                           "note": self.note, "window_s": WINDOW, "data_s": self.data_s, "n_apexes": self.n_apexes,
                           "mean_apex": self.mean_apex, "peak_error": self.error})


def _phase_windows(setup) -> list[tuple[float, float, float, float]]:
    """Per Hr phase of ``setup``: its start [s], its Hr [m] and its last :data:`WINDOW` s within the run,
    (from, to) [s]."""
    ends = [t for t, _ in setup.hr[1:]] + [setup.duration]
    return [(t0, h, max(t0, min(t1, setup.duration) - WINDOW), min(t1, setup.duration))
            for (t0, h), t1 in zip(setup.hr, ends, strict=True)]


def phase_summaries(result: SimResult) -> list[PhaseSummary]:
    """Every Hr phase of ``result`` (also those the run never reached) with its mean apex over the
    phase's last :data:`WINDOW` s (Section 5 reads the last 2 s)."""
    require(isinstance(result, SimResult), f"result must be a SimResult (from simulate), got {type(result).__name__}")
    lost = result.lost_time if result.lost_time is not None else math.inf
    out = []
    for t_from, h, w_from, t_end in _phase_windows(result.setup):
        if t_from >= result.setup.duration:
            out.append(PhaseSummary(h, t_from, t_end, 0.0, 0, math.nan, math.nan, "not reached"))
            continue
        c = result.collisions
        sel = (c.apex_time >= w_from) & (c.apex_time <= t_end)
        n = int(np.count_nonzero(sel))
        data = max(0.0, min(t_end, lost) - w_from)
        if n == 0:
            why = (f"the ball was lost at {lost:.3f} s" if lost <= t_end
                   else "the run ended before the ball reached an apex in it")
            out.append(PhaseSummary(h, t_from, t_end, 0.0, 0, math.nan, math.nan, "no data", why))
            continue
        m = float(np.mean(c.apex[sel]))
        status = "measured" if data >= WINDOW - _EPS else "short"
        out.append(PhaseSummary(h, t_from, t_end, data, n, m, h - m, status))
    return out


def phase_peak_errors(result: SimResult) -> list[PhaseSummary]:
    """The phases the run reached, each unpacking as ``(Hr, mean apex, Hr - mean apex)`` over the
    phase's last :data:`WINDOW` s.

    Parameters
    ----------
    result : SimResult
        A simulated run.

    Returns
    -------
    list of PhaseSummary
        Check ``.status`` (``"short"``, ``"no data"``) before comparing a phase with the paper.

    Examples
    --------
    >>> from lifter_lib.sim import preset, simulate
    >>> [(hr, round(mean, 4)) for hr, mean, _ in phase_peak_errors(simulate(preset("fig11", duration=4.0)))]
    [(0.25, 0.2334)]
    """
    return [p for p in phase_summaries(result) if p.status != "not reached"]
