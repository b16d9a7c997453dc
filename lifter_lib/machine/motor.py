"""The DC motor that turns the crank: the model ``a / s^2`` (Eq. 2) and the plant
``a / (s (s + alpha))`` (the second Eq. 9), discretised exactly under a zero-order hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import require, require_finite, require_positive

#: Taylor coefficients of (e^{-x} - 1 + x) / x^2 = sum_k (-x)^k / (k + 2)!, highest power first.
_H = tuple((-1.0) ** k / math.factorial(k + 2) for k in range(8, -1, -1))


def _phi(alpha, t):
    """``(phi1, phi2, exp(-alpha t))`` with ``phi1 = (1 - e^{-alpha t})/alpha`` and
    ``phi2 = (t - phi1)/alpha``, continuous at ``alpha = 0`` (values ``t`` and ``t^2/2``)."""
    x = alpha * t
    if type(x) is float:
        p1 = t * (1.0 - x / 2.0 + x * x / 6.0) if abs(x) < 1e-4 else -math.expm1(-x) / alpha
        p2 = (t * t * (0.5 - x / 6.0 + x * x / 24.0 - x**3 / 120.0) if abs(x) < 1e-3
              else (x + math.expm1(-x)) / (alpha * alpha))
        return p1, p2, math.exp(-x)
    x, t = np.asarray(x, dtype=float), np.asarray(t, dtype=float)
    if x.size and np.max(np.abs(x)) < 0.05:  # one series for all three (every sample of the batch)
        h = _H[0]
        for c in _H[1:]:
            h = h * x + c  # h = (e^{-x} - 1 + x) / x^2, to rounding for |x| < 0.05
        g1 = 1.0 - x * h  # (1 - e^{-x}) / x
        return t * g1, t * t * h, 1.0 - x * g1
    safe = np.where(np.abs(x) < 1e-4, 1.0, alpha)
    p1 = np.where(np.abs(x) < 1e-4, t * (1.0 - x / 2.0 + x * x / 6.0), -np.expm1(-x) / safe)
    safe = np.where(np.abs(x) < 1e-3, 1.0, alpha)
    p2 = np.where(np.abs(x) < 1e-3, t * t * (0.5 - x / 6.0 + x * x / 24.0 - x**3 / 120.0),
                  (x + np.expm1(-x)) / (safe * safe))
    return p1, p2, np.exp(-x)


def propagate_crank(theta0, omega0, u, t, a=1.0, alpha=0.3):
    """The crank's closed-form motion under a held voltage (the second Eq. 9, zero-order hold)."""
    p1, p2, q = _phi(alpha, t)
    return theta0 + omega0 * p1 + a * u * p2, omega0 * q + a * u * p1


def zoh_matrices(a=1.0, alpha=0.3, ts=0.005):
    """``(Ad, Bd)``: the exact zero-order-hold discretisation of ``a / (s (s + alpha))`` (the second
    Eq. 9) over one sample ``ts`` [s]. With ``alpha = 0`` (``a / s^2``) it is a double integrator:

    >>> Ad, Bd = zoh_matrices(1.0, 0.0, 0.005)
    >>> Ad.tolist(), Bd.tolist()
    ([[1.0, 0.005], [0.0, 1.0]], [1.25e-05, 0.005])
    """
    p1, p2, q = _phi(float(alpha), float(ts))
    return np.array([[1.0, p1], [0.0, q]]), np.array([a * p2, a * p1])


@dataclass(frozen=True)
class Motor:
    """Motor ``a / (s (s + alpha))`` sampled at ``ts`` (alpha = 0 gives the nominal Eq. 2).

    Parameters
    ----------
    a : float
        Gain [rad/(V s^2)], not given by the paper (course default 1.0).
    alpha : float
        Pole of the plant [1/s] (paper: 0.3 for the true plant, 0 for the model of Eq. 2).
    ts : float
        Sampling time [s] (paper: 5 ms).
    u_max : float | None
        Optional voltage limit [V] (saturation; None = unlimited, as in the paper).
    """

    a: float = 1.0
    alpha: float = 0.3
    ts: float = 0.005
    u_max: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "a", require_positive("Motor.a", self.a))
        alpha = require_finite("Motor.alpha", self.alpha)
        require(alpha >= 0, f"Motor.alpha must be >= 0 (a stable pole at -alpha), got {alpha}")
        object.__setattr__(self, "alpha", alpha)
        object.__setattr__(self, "ts", require_positive("Motor.ts", self.ts))
        if self.u_max is not None:
            object.__setattr__(self, "u_max", require_positive("Motor.u_max", self.u_max))
        Ad, Bd = zoh_matrices(self.a, self.alpha, self.ts)
        require(bool(np.all(np.isfinite(Ad)) and np.all(np.isfinite(Bd))),
                f"Motor: a = {self.a:g}, alpha = {self.alpha:g}, ts = {self.ts:g} s give a discretisation that overflows")

    @classmethod
    def nominal(cls, a: float = 1.0, ts: float = 0.005) -> Motor:
        """The controller's model a/s^2 (Eq. 2).

        Parameters
        ----------
        a, ts : float, optional
            Gain [rad/(V s^2)] and sampling time [s].

        Returns
        -------
        Motor
            With ``alpha = 0``.
        """
        return cls(a=a, alpha=0.0, ts=ts)

    @cached_property
    def discrete(self) -> tuple[np.ndarray, np.ndarray]:
        """(Ad, Bd) of the exact ZOH discretisation over one sample ``ts`` (:func:`zoh_matrices`)."""
        return zoh_matrices(self.a, self.alpha, self.ts)

    def saturate(self, u):
        """Clip the voltage to +-u_max (identity when u_max is None).

        Parameters
        ----------
        u : float or array_like
            Voltage(s) [V].

        Returns
        -------
        float or ndarray
            The clipped voltage(s) [V].
        """
        if self.u_max is None:
            return u
        return np.clip(u, -self.u_max, self.u_max)

    def step(self, x, u):
        """One sample (Eq. 9 under a zero-order hold): state(s) ``x`` [..., 2] with held input(s) ``u``.

        Parameters
        ----------
        x : array_like, shape (..., 2)
            Crank angle(s) [rad] and speed(s) [rad/s].
        u : float or array_like
            Held voltage(s) [V], broadcast against ``x[..., 0]``.

        Returns
        -------
        ndarray, shape (..., 2)
            The state(s) one sample later.

        Examples
        --------
        >>> Motor(alpha=0.0).step([0.0, 10.0], 2.0).round(9).tolist()
        [0.050025, 10.01]
        """
        Ad, Bd = self.discrete
        u = np.asarray(self.saturate(np.asarray(u, dtype=float)), dtype=float)
        return np.asarray(x, dtype=float) @ Ad.T + u[..., None] * Bd

    def simulate(self, x0, u_sequence) -> np.ndarray:
        """States at every sample for a held input sequence (Eq. 9 under a zero-order hold).

        Parameters
        ----------
        x0 : array_like, shape (2,)
            Initial angle [rad] and speed [rad/s].
        u_sequence : array_like, shape (n,)
            The input held over each sample [V].

        Returns
        -------
        ndarray, shape (n + 1, 2)
            The states at the sample instants.
        """
        u_sequence = np.asarray(u_sequence, dtype=float)
        Ad, Bd = self.discrete
        out = np.empty((len(u_sequence) + 1, 2))
        out[0] = x0
        for k, u in enumerate(self.saturate(u_sequence)):
            out[k + 1] = Ad @ out[k] + Bd * u
        return out
