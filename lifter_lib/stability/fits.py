"""The bounce map's eigenvalues against those of a linear map fitted to a simulated run (Section 5)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ball.flight import desired_interval
from ..errors import require, require_positive
from .bounce_map import LoopSetup, _by_magnitude, _reduced, analyse_loop


def _states_from_hits(hit_time, hit_height, plate_speed, ball_speed_before, Hr, c1) -> np.ndarray:
    """The bounce map's state (STATE_NAMES) at each hit of a collision table but the first, with
    the sums of e_T (Eq. 16) and e_y (Eq. 18) over the hits before, as Controller 1 forms them."""
    lk, g = c1.linkage, c1.g
    t, Y = np.asarray(hit_time, float), np.asarray(hit_height, float)
    th = np.asarray(lk.theta_from_displacement(np.clip(Y, 0.0, lk.stroke)))
    om = np.asarray(plate_speed, float) / np.asarray(lk.dheight(th))
    T = np.diff(t)
    eT = desired_interval(np.asarray(Hr, float)[1:], c1.Ypref, g) - T
    ey = c1.Ypref - Y[1:]
    # sums *before* each hit: hit 1 is the first with errors (Controller 1 skips hit 0)
    sT = np.concatenate([[0.0], np.cumsum(eT)[:-1]])
    sy = np.concatenate([[0.0], np.cumsum(ey)[:-1]])
    return np.column_stack([th[1:], om[1:], np.asarray(ball_speed_before, float)[1:], T, sT, sy])


def _fit_linear_map(X, U=None, keep=None):
    """Least-squares fit of x(k+1) = A x(k) + B u(k) + c over the rows of ``X`` (columns ``keep``,
    scaled to unit spread); returns A and its eigenvalues by decreasing magnitude."""
    X = np.asarray(X, float) if keep is None else np.asarray(X, float)[:, list(keep)]
    n, d = X.shape
    cols = [X[:-1]] + ([] if U is None else [np.asarray(U, float).reshape(n, -1)[:-1]]) + [np.ones((n - 1, 1))]
    R = np.hstack(cols)
    require(n - 1 > R.shape[1], f"need more than {R.shape[1]} bounces to fit the map, got {n - 1}")
    sc = np.std(X, axis=0)
    sc = np.where(sc > 0, sc, 1.0)
    Rs = R.copy()
    Rs[:, :d] /= sc
    coef, *_ = np.linalg.lstsq(Rs, X[1:] / sc, rcond=None)
    A = coef[:d].T  # scaled coordinates: similar to the physical A
    return (A * sc[:, None]) / sc[None, :], _by_magnitude(np.linalg.eigvals(A))


@dataclass(frozen=True)
class MapCheck:
    """The bounce map's eigenvalues (``predicted``) against the fitted ones, by decreasing magnitude;
    ``max_error`` is the largest gap in magnitude over the ``dominant`` ones, ``max_error_all`` over all."""

    predicted: np.ndarray
    fitted: np.ndarray
    dominant: np.ndarray
    max_error: float
    max_error_all: float
    n_bounces: int


def map_vs_simulator(c1=None, *, duration: float = 60.0) -> MapCheck:
    """Fit the bounce map (Eqs. 10-21) to the simulator and compare eigenvalues with :func:`analyse_loop`.

    Section 5's run is excited by setting Hr to 0.25 m + U(-1 cm, 1 cm) every 3 s (seed 1); the
    state at each hit after the first 10 is fitted by x(k+1) = A x(k) + B Hr(k) + c. Eigenvalues
    below 0.3 in magnitude are hardly excited, so the headline error is over the dominant ones.

    Parameters
    ----------
    c1 : Controller1Params, optional
        Controller 1's parameters (default: Section 5's).
    duration : float, optional
        The simulated time [s].

    Returns
    -------
    MapCheck

    Examples
    --------
    >>> m = map_vs_simulator(duration=30.0)
    >>> bool(m.max_error < 0.05), m.predicted.size
    (True, 6)
    """
    from ..sim.simulator import LiftingSetup, simulate

    Hr, skip, every = 0.25, 10, 3.0
    setup = LoopSetup(Hr=Hr, c1=c1)  # checks c1
    c1 = setup.c1
    duration = require_positive("duration", duration)
    require(duration / every <= 10_000, f"duration = {duration:g} s: at most 30000 s")
    rng = np.random.default_rng(1)
    hr = ((0.0, Hr),) + tuple((float(t), float(Hr + rng.uniform(-0.01, 0.01))) for t in np.arange(every, duration, every))
    r = simulate(LiftingSetup(duration=duration, hr=hr, c1=c1))
    require(r.status == "lifting", f"the simulated run was not lifting: {r.describe()}")
    c = r.collisions
    require(len(c) - 1 - skip > 8, f"the run has {len(c)} hits: too few to fit the map (duration = {duration:g} s)")
    X = _states_from_hits(c.measured_time, c.hit_height, c.plate_speed, c.ball_speed_before, c.Hr, c1)
    _, fitted = _fit_linear_map(X[skip:], c.Hr[1:][skip:], _reduced(setup))
    pred = analyse_loop(setup).eigenvalues
    dom = np.abs(pred) >= 0.3
    d = np.abs(np.abs(fitted) - np.abs(pred))
    return MapCheck(pred, fitted, dom, float(np.max(d[dom])) if dom.any() else 0.0, float(np.max(d)),
                    int(X.shape[0] - skip))

