"""The steps both simulators are built from (Sections 4-5), and why a run is lost.

Every function takes floats (the scalar simulator) or arrays over runs (the batched one).
"""

from __future__ import annotations

import enum
import math

import numpy as np

from .._num import maximum
from ..machine.linkage import plate_state
from ..machine.motor import propagate_crank

#: Relative speed after a hit below which a chattering ball is taken to rest on the plate [m/s].
REST_SPEED = 1e-3
#: More hits than this inside one sample also count as a ball at rest (chatter).
MAX_HITS_PER_SAMPLE = 50


class LostReason(enum.IntEnum):
    """Why a run was lost (both simulators; 0 means it was not)."""

    NONE = 0
    FELL = 1
    RESTING = 2
    CEILING = 3
    NO_ROOT = 4
    EARLY = 5
    NOT_AFTER = 6
    BAD_TARGETS = 7

    @property
    def message(self) -> str:
        """The reason in words."""
        return _MESSAGES[self]


_MESSAGES = {
    LostReason.NONE: "",
    LostReason.FELL: "the ball fell past the plate",
    LostReason.RESTING: "the ball came to rest on the plate (no flight after the hit)",
    LostReason.CEILING: "the ball was thrown above the ceiling",
    LostReason.NO_ROOT: "hit could not happen: the ball does not come down to the hit height (Eq. 11 has no root)",
    LostReason.EARLY: "hit could not happen: the predicted hit is before the next update",
    LostReason.NOT_AFTER: "hit is not after the previous one",
    LostReason.BAD_TARGETS: "Controller 1 returned targets Controller 2 cannot use (not finite)",
}


def plate_at(theta0, omega0, u, tau, a, alpha, dims, y_min):
    """The plate's displacement [m] and speed [m/s] a time ``tau`` into a held sample (Eq. 1 of Eq. 9).

    Parameters
    ----------
    theta0, omega0, u, tau : float or array_like
        The crank's angle [rad] and speed [rad/s] at the start of the sample, the held voltage [V]
        and the time into the sample [s].
    a, alpha : float or array_like
        The plant's gain [rad/(V s^2)] and pole [1/s].
    dims, y_min : tuple of float, float
        ``(L, L1, L2)`` of the linkage and the lowest height of P [m] (:attr:`Linkage.y_min`).

    Returns
    -------
    Y, v : float or ndarray
        Displacement above ``y_min`` [m] and speed [m/s].

    Examples
    --------
    >>> from lifter_lib.machine.linkage import Linkage
    >>> lk = Linkage()
    >>> Y, v = plate_at(lk.theta_bottom, 0.0, 0.0, 0.005, 1.0, 0.3, lk.dims, lk.y_min)
    >>> abs(Y) < 1e-12, abs(v) < 1e-12
    (True, True)
    """
    th, om = propagate_crank(theta0, omega0, u, tau, a, alpha)
    y, v = plate_state(th, om, *dims)
    return y - y_min, v


def _apply_hit(v_plate, v_ball, y_hit, e, mass_ratio, ball, impact):
    """The launch speed (the impact law with the *real* e), the apex that follows and its delay."""
    v_out = impact(v_plate, v_ball, e, mass_ratio)
    t_up, rise = ball.rise(maximum(v_out, 0.0))
    if isinstance(v_out, np.ndarray):  # the batched simulator
        return v_out, y_hit + rise, t_up
    return v_out, y_hit + float(rise), float(t_up)


def _sense_hit(t_hit, y_hit, mic_rate, jitter, pot):
    """What the sensors report: the microphone's time, rounded up to its next sample (``mic_rate``
    [Hz], None = exact) plus ``jitter`` [s], and the potentiometer's height plus ``pot`` [m]."""
    if mic_rate is not None:
        ceil = np.ceil if isinstance(t_hit, np.ndarray) else math.ceil
        t_hit = ceil(t_hit * mic_rate - 1e-9) / mic_rate
    return t_hit + jitter, y_hit + pot


def _hit_outcome(v_out, v_plate, apex, hits_in_sample, ceiling):
    """Does the ball fly on after a hit? ``NONE``, ``RESTING`` or ``CEILING`` (codes for arrays)."""
    rest = (v_out - v_plate < REST_SPEED) | (hits_in_sample > MAX_HITS_PER_SAMPLE)
    if isinstance(rest, np.ndarray):
        return np.where(rest, LostReason.RESTING, np.where(apex > ceiling, LostReason.CEILING, LostReason.NONE))
    if rest:
        return LostReason.RESTING
    return LostReason.CEILING if apex > ceiling else LostReason.NONE
