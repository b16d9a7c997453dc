"""The slider-crank that moves the plate (Section 2.1, Eq. 1).

``y = L1 sin theta + L2 sin(arccos(alpha - beta cos theta))``, ``alpha = L/L2``, ``beta = L1/L2``:
the height of P above the shaft (Fig. 1). The functions take floats or numpy arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._num import lib
from ..errors import LifterError, require, require_positive

TWO_PI = 2.0 * np.pi
#: The paper's dimensions (Section 2.1) [m]: guide distance L, crank L1, connecting rod L2.
_L, _L1, _L2 = 0.1, 0.025, 0.2


def _out(x):
    """Return a Python float for 0-d results, the array otherwise."""
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


def plate_motion(theta, omega=0.0, omega_dot=0.0, L=_L, L1=_L1, L2=_L2):
    """Height, velocity and acceleration of the plate's point P for a turning crank (Eq. 1).

    Parameters
    ----------
    theta : float or array_like
        Crank angle [rad], counter-clockwise from the horizontal; any real number.
    omega, omega_dot : float or array_like, optional
        Crank speed [rad/s] and angular acceleration [rad/s^2] (default 0).
    L, L1, L2 : float, optional
        Guide distance, crank and rod lengths [m] (default: the paper's 0.1, 0.025, 0.2).

    Returns
    -------
    y, v, a : float or ndarray
        Height of P above the motor shaft [m], its velocity [m/s] and acceleration [m/s^2].

    Examples
    --------
    At the middle of the paper's stroke, turning at 16 rad/s:

    >>> y, v, a = plate_motion(-0.484, 16.0)
    >>> round(y, 4), round(v, 3), round(a, 2)
    (0.1726, 0.433, 0.36)
    """
    st, ct, c, s, y, dy = _eq1(theta, L, L1, L2)
    d2y = -L1 * st - L1 * (ct * c / s + st * (L1 / L2) * st / (s * s * s))
    return y, dy * omega, d2y * omega * omega + dy * omega_dot


def _eq1(theta, L, L1, L2, slope=True):
    """Eq. 1 and (``slope``) its derivative with the terms they share: sin, cos, c, sqrt(1 - c^2), y, y'."""
    xp = lib(theta)
    st, ct = xp.sin(theta), xp.cos(theta)
    c = L / L2 - (L1 / L2) * ct
    s = xp.sqrt(1.0 - c * c)
    return st, ct, c, s, L1 * st + L2 * s, (L1 * ct - L1 * st * c / s) if slope else None


def plate_state(theta, omega=0.0, L=_L, L1=_L1, L2=_L2):
    """Height and velocity of the plate's point P (Eq. 1), without the acceleration."""
    _, _, _, _, y, dy = _eq1(theta, L, L1, L2)
    return y, dy * omega


def plate_height(theta, L=_L, L1=_L1, L2=_L2):
    """Eq. 1: the height ``y`` [m] of the plate's point P above the motor shaft at crank angle ``theta``."""
    return _eq1(theta, L, L1, L2, slope=False)[4]


def rising_angle(y, L=_L, L1=_L1, L2=_L2):
    """The inverse of Eq. 1 on the rising branch: the crank angle at which P is at height ``y``."""
    K = (L * L + L1 * L1 + y * y - L2 * L2) / (2.0 * L1)
    if type(y) is float:
        r = min(max(K / math.hypot(L, y), -1.0), 1.0)
        return math.atan2(y, L) - math.acos(r)
    return np.arctan2(y, L) - np.arccos(np.clip(K / np.hypot(L, y), -1.0, 1.0))


@dataclass(frozen=True)
class Linkage:
    """Slider-crank dimensions in metres; defaults are the paper's (Section 2.1, Eq. 1).

    Parameters
    ----------
    L, L1, L2 : float
        Distance from the motor shaft to the plate's guide, crank length and rod length [m]
        (paper: 0.1, 0.025, 0.2).

    Examples
    --------
    >>> link = Linkage()
    >>> round(link.stroke, 4), round(link.displacement(link.theta_top), 4)
    (0.0579, 0.0579)
    >>> Linkage(L2=0.1)
    Traceback (most recent call last):
    ...
    lifter_lib.errors.LifterError: Linkage cannot close for every crank angle: need L + L1 < L2 (got L + L1 = 0.125 m, L2 = 0.1 m)
    """

    L: float = _L
    L1: float = _L1
    L2: float = _L2

    def __post_init__(self):
        for name in ("L", "L1", "L2"):
            object.__setattr__(self, name, require_positive(f"Linkage.{name}", getattr(self, name)))
        require(self.L + self.L1 < self.L2, f"Linkage cannot close for every crank angle: need L + L1 < L2 "
                f"(got L + L1 = {self.L + self.L1:g} m, L2 = {self.L2:g} m)")

    @property
    def dims(self) -> tuple[float, float, float]:
        """``(L, L1, L2)``, the last three arguments of :func:`plate_motion` [m]."""
        return self.L, self.L1, self.L2

    def height(self, theta):
        """Eq. 1: height y of P above the motor shaft [m].

        Parameters
        ----------
        theta : float or array_like
            Crank angle [rad].

        Returns
        -------
        float or ndarray
        """
        return _out(plate_height(np.asarray(theta, float), *self.dims))

    def dheight(self, theta):
        """dy/dtheta of Eq. 1 [m/rad], the plate speed per unit crank speed.

        Parameters
        ----------
        theta : float or array_like
            Crank angle [rad].

        Returns
        -------
        float or ndarray
        """
        return _out(plate_state(np.asarray(theta, float), 1.0, *self.dims)[1])

    def d2height(self, theta):
        """d^2y/dtheta^2 of Eq. 1 [m/rad^2].

        Parameters
        ----------
        theta : float or array_like
            Crank angle [rad].

        Returns
        -------
        float or ndarray
        """
        return _out(plate_motion(np.asarray(theta, float), 1.0, 0.0, *self.dims)[2])

    def plate_speed(self, theta, omega):
        """Plate speed (dy/dtheta) omega [m/s] (Eq. 1).

        Parameters
        ----------
        theta, omega : float or array_like
            Crank angle [rad] and speed [rad/s].

        Returns
        -------
        float or ndarray
        """
        return _out(plate_state(np.asarray(theta, float), np.asarray(omega, float), *self.dims)[1])

    def plate_acceleration(self, theta, omega, omega_dot=0.0):
        """Plate acceleration y'' omega^2 + y' omega_dot [m/s^2] (Eq. 1).

        Parameters
        ----------
        theta, omega, omega_dot : float or array_like
            Crank angle [rad], speed [rad/s] and angular acceleration [rad/s^2].

        Returns
        -------
        float or ndarray
        """
        return _out(plate_motion(np.asarray(theta, float), np.asarray(omega, float), np.asarray(omega_dot, float),
                                 *self.dims)[2])

    @cached_property
    def y_min(self) -> float:
        """Lowest height of P (crank and rod folded, |OP| = L2 - L1) [m]."""
        return float(np.sqrt(np.square(self.L2 - self.L1) - np.square(self.L)))  # inf, not an error, if huge

    @cached_property
    def y_max(self) -> float:
        """Highest height of P (crank and rod stretched, |OP| = L2 + L1) [m]."""
        return float(np.sqrt(np.square(self.L2 + self.L1) - np.square(self.L)))

    @property
    def stroke(self) -> float:
        """Travel of the plate, y_max - y_min [m] (paper: 0.0579 m)."""
        return self.y_max - self.y_min

    @cached_property
    def theta_top(self) -> float:
        """Crank angle of the highest plate position, in (-pi, pi] [rad]."""
        return float(np.arctan2(self.y_max, self.L))

    @cached_property
    def theta_bottom(self) -> float:
        """Crank angle of the lowest plate position, in (-pi, pi] [rad]."""
        return float(np.arctan2(self.y_min, self.L) - np.pi)

    @property
    def rising_span(self) -> float:
        """Crank angle swept while the plate rises, theta_top - theta_bottom [rad]."""
        return self.theta_top - self.theta_bottom

    def displacement(self, theta):
        """Plate displacement above its lowest point, Y = y - y_min [m] (Eq. 1).

        Parameters
        ----------
        theta : float or array_like
            Crank angle [rad].

        Returns
        -------
        float or ndarray
        """
        return _out(np.asarray(self.height(theta)) - self.y_min)

    @cached_property
    def theta_fastest(self) -> float:
        """Crank angle on the rising branch where dy/dtheta is largest [rad]."""
        from scipy.optimize import minimize_scalar

        r = minimize_scalar(lambda t: -self.dheight(t), bounds=(self.theta_bottom, self.theta_top),
                            method="bounded", options={"xatol": 1e-12})
        return float(r.x)

    def theta_from_displacement(self, Y):
        """Crank angle on the rising branch for a displacement ``Y`` above the lowest point (Eq. 1 inverted).

        Parameters
        ----------
        Y : float or array_like
            Displacement [m], in [0, stroke]; else a LifterError.

        Returns
        -------
        float or ndarray
            The crank angle [rad].
        """
        Y = np.asarray(Y, dtype=float)
        bad = ~np.isfinite(Y) | (Y < -1e-12) | (Y > self.stroke + 1e-12)
        if np.any(bad):
            first = float(np.atleast_1d(Y)[np.atleast_1d(bad)][0])
            raise LifterError(f"plate displacement {first:.6g} m is outside the stroke [0, {self.stroke:.6g}] m")
        return _out(rising_angle(np.clip(Y + self.y_min, self.y_min, self.y_max), *self.dims))

    def joints(self, theta):
        """The shaft, the crank pin and P at crank angle ``theta``, as (x, y) points [m].

        Parameters
        ----------
        theta : float
            Crank angle [rad].

        Returns
        -------
        shaft, pin, P : tuple of (float, float)
        """
        pin = (self.L1 * np.cos(theta), self.L1 * np.sin(theta))
        return (0.0, 0.0), pin, (self.L, float(self.height(theta)))
