"""Minimum-energy control with a fixed terminal state (Section 3.1, Eqs. 3-8).

For y'' = a u (Eq. 2) the least-energy input (Eq. 5) is ``u(t) = -a (C1 t + C2)`` (Eq. 6, with the
factor ``a`` added and C2 with the sign opposite to the printed one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import require, require_finite, require_positive

HOLDS = ("mid", "start")  #: the ways a sampled controller can hold the plan's input


def coefficients(y0, v0, yT, vT, T, a=1.0):
    """C1 and C2 of the minimum-energy input (Eq. 6, the sign of C2 corrected).

    Parameters
    ----------
    y0, v0, yT, vT : float or array_like
        Initial (Eq. 3) and terminal (Eq. 4) angle [rad] and speed [rad/s].
    T, a : float or array_like
        Horizon [s] and the gain of the model ``a / s^2`` (Eq. 2) [rad/(V s^2)], both > 0.

    Returns
    -------
    C1, C2 : float or ndarray
        [V/s] and [V] per unit ``a``.

    Examples
    --------
    >>> coefficients(0.0, 0.0, 1.0, 0.0, 1.0)
    (12.0, -6.0)
    """
    a2T2 = a * a * T * T
    C1 = -(6.0 * (v0 + vT) * T + 12.0 * (y0 - yT)) / (a2T2 * T)
    C2 = (4.0 * v0 * T + 2.0 * vT * T + 6.0 * (y0 - yT)) / a2T2
    return C1, C2


def plan_input(C1, C2, t, a=1.0):
    """The input ``u(t) = -a (C1 t + C2)`` [V] (Eq. 6 with the factor ``a`` that Eq. 7 implies)."""
    return -a * (C1 * t + C2)


def plan_state(y0, v0, C1, C2, t, a=1.0):
    """Angle [rad] and speed [rad/s] along the minimum-energy plan (Eqs. 7-8)."""
    a2 = a * a
    return (-a2 * C1 * t**3 / 6.0 - a2 * C2 * t * t / 2.0 + v0 * t + y0,
            -a2 * C1 * t * t / 2.0 - a2 * C2 * t + v0)


def plan_energy(C1, C2, T, a=1.0):
    """The cost of Eq. 5, ``a^2 (C1^2 T^3/3 + C1 C2 T^2 + C2^2 T)`` [V^2 s].

    Parameters
    ----------
    C1, C2, T, a : float or array_like
        From :func:`coefficients`, the horizon [s] and the model gain [rad/(V s^2)].

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> plan_energy(*coefficients(0.0, 0.0, 1.0, 0.0, 1.0), 1.0)
    12.0
    """
    return a * a * (C1 * C1 * T**3 / 3.0 + C1 * C2 * T * T + C2 * C2 * T)


def held_input(C1, C2, a, t0, ts, hold: str = "mid"):
    """The voltage a zero-order hold applies over the sample ``[t0, t0 + ts]`` of the plan (Eq. 6)."""
    return plan_input(C1, C2, t0 + _hold_offset(ts, hold), a)


def _hold_offset(ts: float, hold: str) -> float:
    """Where in a sample of ``ts`` [s] the hold takes the plan's input: its middle ("mid") or its start."""
    return 0.5 * ts if hold == "mid" else 0.0


@dataclass(frozen=True)
class MinEnergyPlan:
    """The minimum-energy trajectory (Eqs. 6-8) from (y0, v0) to (yT, vT) [rad, rad/s] in time T [s]
    for the model gain ``a`` [rad/(V s^2)]; checked when built.

    Examples
    --------
    >>> p = MinEnergyPlan(y0=0.0, v0=0.0, yT=1.0, vT=0.0, T=1.0)
    >>> p.C, float(p.position(1.0)), float(p.speed(1.0)), p.energy
    ((12.0, -6.0), 1.0, 0.0, 12.0)
    """

    y0: float
    v0: float
    yT: float
    vT: float
    T: float
    a: float = 1.0

    def __post_init__(self):
        for name in ("y0", "v0", "yT", "vT"):
            require_finite(f"minimum-energy plan: {name}", getattr(self, name))
        require_positive("minimum-energy plan: horizon T", self.T)
        require_positive("minimum-energy plan: gain a", self.a)
        try:
            with np.errstate(all="ignore"):
                values = (*self.C, self.energy)
        except (OverflowError, ZeroDivisionError):  # Python floats raise where numpy gives inf
            values = (math.inf,)
        require(all(math.isfinite(v) for v in values),
                f"minimum-energy plan: the coefficients of Eq. 6 overflow: horizon T = {self.T:g} s too short for "
                f"y0 = {self.y0:g}, v0 = {self.v0:g}, yT = {self.yT:g}, vT = {self.vT:g}, a = {self.a:g}")

    @property
    def C(self) -> tuple[float, float]:
        """``(C1, C2)`` of Eq. 6 (:func:`coefficients`)."""
        return tuple(float(c) for c in coefficients(self.y0, self.v0, self.yT, self.vT, self.T, self.a))

    def input(self, t):
        """u(t) [V] (Eq. 6, corrected), ``t`` [s] from the plan's start (float or array)."""
        return plan_input(*self.C, np.asarray(t, dtype=float), self.a)

    def position(self, t):
        """y(t) [rad] (Eq. 7), ``t`` [s] from the plan's start (float or array)."""
        return plan_state(self.y0, self.v0, *self.C, np.asarray(t, dtype=float), self.a)[0]

    def speed(self, t):
        """y'(t) [rad/s] (Eq. 8), ``t`` [s] from the plan's start (float or array)."""
        return plan_state(self.y0, self.v0, *self.C, np.asarray(t, dtype=float), self.a)[1]

    @property
    def energy(self) -> float:
        """The cost of Eq. 5 [V^2 s] (:func:`plan_energy`)."""
        return float(plan_energy(*self.C, self.T, self.a))
