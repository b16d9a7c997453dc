"""Robustness of the lifting loop (beyond the paper): success maps, a table of model errors,
and the integral-gain factor with which Fig. 11's run reaches Hr.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .ball.flight import Ball
from .errors import LifterError, require, require_positive
from .sim.batch import PER_RUN, PER_RUN_C1, PER_RUN_MOTOR, simulate_batch, vary
from .sim.presets import preset
from .sim.simulator import LiftingSetup, simulate
from .sim.summaries import _phase_windows
from .stability.bounce_map import LoopSetup, analyse_loop

#: Controller 1's gains (the names ``gains`` may set).
GAIN_NAMES = ("Kp", "Ki", "Kpy", "Kiy")

#: gains designed in the Stability chapter (7) from the bounce map (crank units): spectral radius about 0.41 at
#: Hr = 0.25 m and 0.47 at 0.4 m, against 0.98 for Section 5's 30, 3, 10, 5
DESIGNED_GAINS = {"Kp": 8.0, "Ki": 40.0, "Kpy": 0.0, "Kiy": 36.0}


def reach_bounces(apex, time, hr_col, Hr: float, t_from: float, tol: float) -> float:
    """Bounces after ``t_from`` (in the phase of desired height ``Hr``) until every later apex stays within ``tol`` of Hr.

    Parameters
    ----------
    apex, time, hr_col : array_like
        The collision table's apexes [m], hit times [s] and desired heights [m] (NaN: open control).
    Hr, t_from, tol : float
        The phase's desired height [m], its start [s] and the band around Hr [m].

    Returns
    -------
    float
        The number of bounces; NaN when the phase has no hit or never settles (with three good
        bounces left).

    Examples
    --------
    >>> reach_bounces([0.2, 0.24, 0.249, 0.251, 0.25, 0.2502], [0.4, 0.8, 1.2, 1.6, 2.0, 2.4], [0.25] * 6,
    ...               0.25, 0.0, 0.005)
    2.0
    """
    apex, time, hr_col = (np.asarray(v, dtype=float) for v in (apex, time, hr_col))
    idx = np.nonzero((time > t_from) & np.isclose(hr_col, Hr))[0]
    if idx.size == 0:
        return math.nan
    bad = np.nonzero(np.abs(apex[idx] - Hr) > tol)[0]
    if bad.size == 0:
        return 0.0
    return float(bad[-1] + 1) if bad[-1] < idx.size - 3 else math.nan


@dataclass(frozen=True)
class MapResult:
    """A success map over the grids ``x`` and ``y`` of two parameters, arrays shaped (len(y), len(x)): the
    ball ``kept``, its ``error`` Hr - steady apex [m], and ``success`` (kept, and within 1 cm of Hr)."""

    x: np.ndarray
    y: np.ndarray
    kept: np.ndarray
    error: np.ndarray
    success: np.ndarray


SPECIAL_NAMES = ("gain_scale", "a_ratio", "e_error")  #: the grid names :func:`success_maps` adds to :func:`vary`'s


def _grid_fields(base: LiftingSetup, x_name: str, x, y_name: str, y, fixed: dict):
    """The grids as 1-d arrays (names checked), x × y as :func:`vary` keywords, and its shape."""
    names = PER_RUN + PER_RUN_C1 + PER_RUN_MOTOR + SPECIAL_NAMES
    for which, name in (("x_name", x_name), ("y_name", y_name)):
        require(name in names, f"{which} must be one of {', '.join(names)}, got {name!r}")
    require(x_name != y_name, "x_name and y_name must differ")
    x, y = np.atleast_1d(np.asarray(x, dtype=float)), np.atleast_1d(np.asarray(y, dtype=float))
    X, Y = np.meshgrid(x, y)
    per = {}
    for name, vals in ((x_name, X.ravel()), (y_name, Y.ravel())):
        if name == "gain_scale":
            for gname in GAIN_NAMES:
                per[gname] = vals * getattr(base.c1, gname)
        elif name == "a_ratio":
            per["a"] = vals * float(base.a_model or base.motor.a)
        elif name == "e_error":
            per["e_real"] = base.c1.e + vals
        elif name == "seed":
            per["seed"] = np.round(vals).astype(int)
        else:
            per[name] = vals
    for name, v in fixed.items():
        per[name] = np.full(X.size, v)
    return x, y, per, X.shape


def success_maps(base: LiftingSetup, grids, *, progress=None) -> list[MapResult]:
    """Success maps over grids of two per-run fields, from one batch (its cost per sample is shared).

    Parameters
    ----------
    base : LiftingSetup
        The scenario every run starts from (Controller 1, no drag; e.g. ``preset("fig11")``).
    grids : sequence
        ``(x_name, x, y_name, y)`` or ``(x_name, x, y_name, y, fixed)`` per map: the names of two
        fields :func:`~lifter_lib.sim.vary` accepts (or ``gain_scale``, ``a_ratio``, ``e_error``),
        their grids, and a dict of other per-run fields the same for every run.
    progress : callable, optional
        ``progress(done, total)``.

    Returns
    -------
    list of MapResult
        One per grid, in order.
    """
    base = replace(base, a_model=float(base.a_model or base.motor.a))
    specs, setups = [], []
    for g in grids:
        x, y, per, shape = _grid_fields(base, *g[:4], g[4] if len(g) > 4 else {})
        runs = vary(base, **per)
        specs.append((x, y, shape, len(setups), len(runs)))
        setups.extend(runs)
    B = simulate_batch(setups, progress=progress)
    _, hr, t_from, t_end = _phase_windows(base)[-1]
    err = hr - B.steady_apex(t_from, t_end)
    kept = ~B.lost
    ok = kept & (np.abs(err) <= 0.01)
    return [MapResult(x, y, *(v[i0:i0 + n].reshape(shape) for v in (kept, err, ok))) for x, y, shape, i0, n in specs]


def model_error_table(*, gains: dict | None = None) -> list[dict]:
    """The Robustness chapter's table: does Controller 1 still reach Hr under each model error, and how fast?

    Parameters
    ----------
    gains : dict, optional
        Controller 1's gains by name, replacing Section 5's (e.g. :data:`DESIGNED_GAINS`).

    Returns
    -------
    list of dict
        Per case: ``case``, ``status``, ``reason``, and for each phase ``error_<Hr>`` (Hr - mean apex
        over its last 2 s) and ``bounces_<Hr>`` (see :func:`reach_bounces`, within 1 cm of Hr); NaN
        where lost.
    """
    rows = []
    for name, s, delay in _model_error_cases(preset_with_gains(gains)):
        if delay:
            B = simulate_batch([s], input_delay=delay)
            c, lost, reason = B.collisions(0), bool(B.lost[0]), B.lost_reason(0)
        else:
            r = simulate(s)
            c, lost, reason = r.collisions, r.status == "lost", r.lost_reason
        row = {"case": name, "status": "lost" if lost else "lifting", "reason": reason}
        for t0, h, t_from, t1 in _phase_windows(s):
            m = (c.apex_time >= t_from) & (c.apex_time <= t1)
            row[f"error_{h:g}"] = float(h - np.mean(c.apex[m])) if (np.any(m) and not lost) else math.nan
            row[f"bounces_{h:g}"] = reach_bounces(c.apex, c.time, c.Hr, h, t0, 0.01) if not lost else math.nan
        rows.append(row)
    return rows


def _model_error_cases(base: LiftingSetup) -> list:
    """``(name, setup, input delay in samples)`` of each case of :func:`model_error_table`."""
    return [
        ("none (Section 5: e error -0.02 only)", base, 0),
        ("air drag (C_d 0.47, 2.7 g, 40 mm)", replace(base, ball=Ball(drag=True)), 0),
        ("voltage limit 100 V (a = 1 rad/(V s^2))", replace(base, motor=replace(base.motor, u_max=100.0)), 0),
        ("voltage limit 150 V (a = 1 rad/(V s^2))", replace(base, motor=replace(base.motor, u_max=150.0)), 0),
        ("sampling delay 1 sample (5 ms)", base, 1),
        ("sampling delay 2 samples (10 ms)", base, 2),
        ("microphone at 44.1 kHz (quantised)", replace(base, mic_rate=44100.0), 0),
        ("microphone jitter 1 ms (sd)", replace(base, mic_jitter=1e-3, seed=1), 0),
        ("microphone jitter 5 ms (sd)", replace(base, mic_jitter=5e-3, seed=1), 0),
        ("plate m/M = 0.1, controller uses Eq. 13", replace(base, mass_ratio_real=0.1), 0),
        ("plate m/M = 0.3, controller uses Eq. 13", replace(base, mass_ratio_real=0.3), 0),
        ("plate m/M = 0.3, controller uses Eq. 12", replace(base, mass_ratio_real=0.3,
                                                           c1=replace(base.c1, mass_ratio=0.3)), 0),
    ]


def preset_with_gains(gains: dict | None = None) -> LiftingSetup:
    """Section 5's run (preset fig11), optionally with other Controller 1 gains by name (Kp, Ki, Kpy,
    Kiy; e.g. :data:`DESIGNED_GAINS`)."""
    s = preset("fig11")
    if gains is not None:
        unknown = sorted(set(map(str, gains)) - set(GAIN_NAMES))
        require(not unknown, f"gains may set {', '.join(GAIN_NAMES)}, not {', '.join(unknown)}")
        s = replace(s, c1=replace(s.c1, **gains))
    return s


@dataclass(frozen=True)
class GainScaleScan:
    """The scan of :func:`integral_gain_scale`."""

    factors: np.ndarray
    errors: np.ndarray
    hr: tuple
    reached: np.ndarray
    factor: float | None
    tol: float
    eigenvalues: dict
    base: LiftingSetup

    @property
    def spectral_radius(self) -> float:
        """The largest |eigenvalue| over the phases at ``factor`` (NaN when there is none)."""
        if not self.eigenvalues:
            return float("nan")
        return float(max(np.max(np.abs(lam)) for lam in self.eigenvalues.values()))

    @property
    def stable(self) -> bool:
        """A factor was found and the bounce map is stable there at every phase's Hr."""
        return self.factor is not None and self.spectral_radius < 1.0

    def scaled(self, factor: float | None = None) -> LiftingSetup:
        """The base run with both integral gains multiplied by ``factor``."""
        s = self.factor if factor is None else factor
        require(s is not None, "no factor reached Hr on the grid")
        return scale_integral_gains(self.base, s)


def scale_integral_gains(setup: LiftingSetup, factor: float) -> LiftingSetup:
    """``setup`` with Controller 1's Ki and Kiy multiplied by ``factor`` >= 0 (Kp, Kpy unchanged)."""
    require(factor >= 0, f"the integral-gain factor must be >= 0, got {factor:g}")
    return replace(setup, c1=replace(setup.c1, Ki=factor * setup.c1.Ki, Kiy=factor * setup.c1.Kiy))


def integral_gain_scale(base: LiftingSetup | None = None, *, tol: float = 0.01) -> GainScaleScan:
    """The smallest common factor on Ki and Kiy, of 1, 1.05, ..., 15, with which each phase of the run
    ends at Hr (Fig. 11).

    Parameters
    ----------
    base : LiftingSetup, optional
        The run to scale (default: Section 5's, ``preset("fig11")``).
    tol : float, optional
        Allowed |Hr - mean apex| as a fraction of Hr.

    Returns
    -------
    GainScaleScan
    """
    s = preset("fig11") if base is None else base
    require(s.c1.Ki != 0.0 or s.c1.Kiy != 0.0, "both integral gains are zero: no factor can change them")
    tol = require_positive("tol", tol)
    factors = np.round(np.arange(1.0, 15.0 + 0.025, 0.05), 10)
    B = simulate_batch(vary(s, Ki=factors * s.c1.Ki, Kiy=factors * s.c1.Kiy))
    phases = _phase_windows(s)
    errors = np.column_stack([h - B.steady_apex(t_from, t1) for _, h, t_from, t1 in phases])
    hr = tuple(h for _, h in s.hr)
    reached = ~B.lost & np.all(np.abs(errors) <= tol * np.asarray(hr), axis=1)
    hit = np.nonzero(reached)[0]
    factor = float(factors[hit[0]]) if hit.size else None
    eig = {}
    if factor is not None:
        c1 = scale_integral_gains(s, factor).c1
        try:
            eig = {h: analyse_loop(LoopSetup(Hr=h, e_real=s.e_real, c1=c1)).eigenvalues for h in hr}
        except LifterError:  # no fixed point: the map gives no eigenvalues (the row then does not hold)
            eig = {}
    return GainScaleScan(factors, errors, hr, reached, factor, tol, eig, s)


__all__ = ["DESIGNED_GAINS", "integral_gain_scale", "model_error_table", "reach_bounces", "success_maps"]
