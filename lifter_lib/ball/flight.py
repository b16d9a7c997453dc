"""The ball's flight between hits (Section 4, Eqs. 11, 14, 16).

Heights upward from the plate's lowest point, speeds upward positive. Only gravity acts (the
paper's model) or, with ``Ball(drag=True)``, also quadratic air drag (closed forms with
``v_t = sqrt(g/k)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import require, require_finite, require_positive

G = 9.81  #: gravity used throughout the course [m/s^2]
_NEGLIGIBLE_K = 1e-12  #: drag constants k below this [1/m] are negligible (v_t above 3000 km/s)


def _sqrt(x):
    """``math.sqrt`` for a Python float (the one-run simulator calls it often), else numpy's."""
    if type(x) is float:
        return math.sqrt(x) if x >= 0.0 else math.nan
    return np.sqrt(x)


def flight(h0, v0, t, g=G):
    """The drag-free flight (Section 4): ``h = h0 + v0 t - g t^2/2`` and ``v = v0 - g t``.

    Parameters
    ----------
    h0, v0, t : float or array_like
        Launch height [m], launch speed [m/s] and time since the launch [s].
    g : float, optional
        Gravity [m/s^2].

    Returns
    -------
    h, v : float or ndarray
        Height [m] and speed [m/s] (broadcast).

    Examples
    --------
    >>> h, v = flight(0.0, 2.0, 0.1)
    >>> round(h, 6), round(v, 6)
    (0.15095, 1.019)
    """
    return h0 + t * (v0 - 0.5 * g * t), v0 - g * t


def flight_time(v_launch, y_from, y_to, g=G):
    """Eq. 11: when a ball launched upward comes down to a height, ``{v + sqrt(v^2 - 2 g (y_to - y_from))}/g``.

    Parameters
    ----------
    v_launch, y_from, y_to : float or array_like
        Launch speed V_ba(k) [m/s], launch height Y_p(k) and the height to come down to, Y_pref [m].
    g : float, optional
        Gravity [m/s^2].

    Returns
    -------
    float or ndarray
        The flight time [s]; NaN where the ball never reaches ``y_to``.

    Examples
    --------
    >>> round(flight_time(2.2, 0.021, 0.029), 6)
    0.444856
    """
    disc = v_launch * v_launch - 2.0 * g * (y_to - y_from)
    if type(disc) is float:
        return (v_launch + math.sqrt(disc)) / g if disc >= 0 else math.nan
    ok = disc >= 0
    return np.where(ok, (v_launch + np.sqrt(np.where(ok, disc, 0.0))) / g, np.nan)


def launch_speed(H, y_hit, g=G):
    """Eq. 14: the launch speed from ``y_hit`` whose drag-free apex is ``H``, ``sqrt(2 g (H - y_hit))``.

    Parameters
    ----------
    H, y_hit : float or array_like
        Desired apex H_r and hit height Y_pref [m].
    g : float, optional
        Gravity [m/s^2].

    Returns
    -------
    float or ndarray
        V_ba(k+1) [m/s]; NaN where ``H`` is below ``y_hit``.

    Examples
    --------
    >>> round(launch_speed(0.25, 0.029), 6)
    2.082311
    """
    return _sqrt(2.0 * g * (H - y_hit))


def desired_interval(H, y_hit, g=G):
    """Eq. 16: the interval of a bounce from ``y_hit`` up to ``H`` and back, ``2 sqrt(2 g (H - y_hit)) / g``.

    Parameters
    ----------
    H, y_hit, g
        As for :func:`launch_speed`.

    Returns
    -------
    float or ndarray
        T_des [s].

    Examples
    --------
    >>> round(desired_interval(0.25, 0.029), 6)
    0.424528
    """
    return 2.0 * launch_speed(H, y_hit, g) / g


def flight_from_interval(T, y_from, y_to, g=G):
    """The drag-free flight between two measured hits, without e: ``v_out = (y_to - y_from + g T^2/2) / T``."""
    v_out = (y_to - y_from + 0.5 * g * T * T) / T
    return v_out, v_out - g * T


@dataclass(frozen=True)
class Ball:
    """A ping-pong ball (ITTF 40 mm ball by default).

    Parameters
    ----------
    mass, diameter : float
        [kg] (2.7 g), [m] (40 mm).
    cd : float
        Drag coefficient of a smooth sphere at Re 1e3-2e5 (0.47, an assumption).
    rho : float
        Air density [kg/m^3] (dry air at 20 °C).
    drag : bool
        Include quadratic air drag (the paper's model has none: False).
    g : float
        Gravity [m/s^2].

    Examples
    --------
    >>> round(Ball(drag=True).terminal_speed, 2), round(Ball().apex(0.029, launch_speed(0.25, 0.029)), 12)
    (8.63, 0.25)
    """

    mass: float = 0.0027
    diameter: float = 0.040
    cd: float = 0.47
    rho: float = 1.204
    drag: bool = False
    g: float = G

    def __post_init__(self):
        for name in ("mass", "diameter", "rho", "g"):
            object.__setattr__(self, name, require_positive(f"Ball.{name}", getattr(self, name)))
        cd = require_finite("Ball.cd", self.cd)
        require(cd >= 0, f"Ball.cd (drag coefficient) must be >= 0, got {cd}")
        object.__setattr__(self, "cd", cd)
        require(isinstance(self.drag, (bool, np.bool_)), f"Ball.drag must be True or False, got {self.drag!r}")
        object.__setattr__(self, "drag", bool(self.drag))

    @property
    def k(self) -> float:
        """Drag per unit mass and speed squared, rho C_d A / (2 m) [1/m] (0 when drag is off)."""
        if not self.drag:
            return 0.0
        area = math.pi * self.diameter * self.diameter / 4.0  # a product: inf, not an error, when huge
        return self.rho * self.cd * area / (2.0 * self.mass)

    @property
    def terminal_speed(self) -> float:
        """sqrt(g/k) [m/s]; infinite without drag (or with ``cd = 0``)."""
        return math.inf if not self.drag or self.k == 0.0 else math.sqrt(self.g / self.k)

    @property
    def _plain(self) -> bool:
        return self.k < _NEGLIGIBLE_K  # no drag worth computing: the drag-free formulas

    def state(self, h0: float, v0: float, t: float) -> tuple[float, float]:
        """Height and speed a time ``t >= 0`` after leaving ``h0`` at ``v0`` (floats; :meth:`flight` for arrays).

        Parameters
        ----------
        h0, v0, t : float
            Launch height [m], launch speed [m/s] and time since the launch [s], >= 0.

        Returns
        -------
        h, v : float
        """
        g = self.g
        if self._plain:
            return flight(h0, v0, t, g)
        vt = self.terminal_speed
        c = vt * vt / g
        if v0 > 0.0:
            phi0 = math.atan(v0 / vt)
            t_up = vt * phi0 / g
            if t <= t_up:
                p = phi0 - g * t / vt
                return h0 + c * math.log(math.cos(p) / math.cos(phi0)), vt * math.tan(p)
            h0 = h0 + 0.5 * c * math.log1p((v0 / vt) ** 2)  # the apex
            t -= t_up
            v0 = 0.0
        w0 = -v0
        if w0 < vt:
            psi0 = math.atanh(w0 / vt)
            x = psi0 + g * t / vt
            return h0 - c * (_log_cosh(x) - _log_cosh(psi0)), -vt * math.tanh(x)
        if w0 == vt:
            return h0 - vt * t, -vt
        psi0 = math.atanh(vt / w0)  # coth form: w = vt coth(psi0 + g t / vt)
        x = psi0 + g * t / vt
        return h0 - c * (_log_sinh(x) - _log_sinh(psi0)), -vt / math.tanh(x)

    def flight(self, h0, v0, t):
        """:meth:`state` on arrays (broadcast).

        Parameters
        ----------
        h0, v0, t : float or array_like
            Launch heights [m], speeds [m/s] and times since the launch [s], >= 0.

        Returns
        -------
        h, v : ndarray
        """
        if self._plain:
            return flight(h0, v0, t, self.g)
        return np.vectorize(self.state, otypes=[float, float])(h0, v0, t)

    def apex(self, h0, v0):
        """Highest point of the flight, ``h0 + v0^2 / (2 g)`` (Eq. 14 backwards; see :meth:`rise`).

        Parameters
        ----------
        h0, v0 : float or array_like
            Launch height [m] and speed [m/s]; a falling ball's apex is ``h0``.

        Returns
        -------
        float or ndarray
        """
        out = np.asarray(h0, float) + self.rise(np.maximum(np.asarray(v0, float), 0.0))[1]
        return float(out) if out.ndim == 0 else out

    def above(self, h0, v0, top):
        """When the ball is above ``top`` (the simulators skip the samples it is above the stroke).

        Parameters
        ----------
        h0, v0, top : float (or arrays, without drag)
            Launch height [m], speed [m/s] and the height [m].

        Returns
        -------
        t_up, t_down : float or ndarray
            Times after the launch [s] between which the ball is above ``top``; ``(inf, inf)``
            when it never is (from the launch on).
        """
        if self._plain:
            return _above_plain(h0, v0, top, self.g)
        if v0 <= 0.0:  # falling (or at rest): above until it comes down, from rest only exactly
            return (0.0, float(self.fall(h0 - top)[0])) if (h0 > top and v0 == 0.0) else (math.inf, math.inf)
        top_h = float(self.apex(h0, v0))
        if top_h <= top:
            return math.inf, math.inf
        vt = self.terminal_speed
        phi0 = math.atan(v0 / vt)
        t_up = 0.0
        if h0 < top:
            p = math.acos(min(1.0, math.cos(phi0) * math.exp((top - h0) * self.g / (vt * vt))))
            t_up = (phi0 - p) * vt / self.g
        return t_up, float(self.rise(v0)[0] + self.fall(top_h - top)[0])

    def rise(self, v0):
        """The rise to the apex, with drag ``H = ln(1 + v0^2/v_t^2) v_t^2/(2g)``.

        Parameters
        ----------
        v0 : float or array_like
            Launch speed [m/s], >= 0.

        Returns
        -------
        t_up, H : float or ndarray
            Time to the apex [s] and its height above the launch [m] (the drop test, Chapter 4).
        """
        if type(v0) is not float:
            v0 = np.asarray(v0, dtype=float)
        if self._plain:
            return v0 / self.g, v0 * v0 / (2 * self.g)
        vt = self.terminal_speed
        return (vt / self.g) * np.arctan(v0 / vt), vt**2 / (2 * self.g) * np.log1p((v0 / vt) ** 2)

    def fall(self, H):
        """The fall from rest through a height.

        Parameters
        ----------
        H : float or array_like
            Drop height [m], >= 0.

        Returns
        -------
        t_down, v_land : float or ndarray
            Fall time [s] and landing speed [m/s] (a magnitude).
        """
        H = np.asarray(H, dtype=float)
        if self._plain:
            return np.sqrt(2 * H / self.g), np.sqrt(2 * self.g * H)
        vt = self.terminal_speed
        u = np.minimum(self.g * H / vt**2, 350.0)
        t = (vt / self.g) * np.arcsinh(np.sqrt(np.expm1(2 * u)))  # arccosh(exp(u)), stable for small u
        return t, vt * np.tanh(self.g * t / vt)

    def round_trip(self, v0):
        """The flight up and back to the launch level.

        Parameters
        ----------
        v0 : float or array_like
            Launch speed [m/s], >= 0.

        Returns
        -------
        T, v_land : float or ndarray
            The flight time [s] (without drag ``2 v0 / g``) and the landing speed [m/s].
        """
        t_up, H = self.rise(v0)
        t_down, v_land = self.fall(H)
        return t_up + t_down, v_land

    def launch_speed_for_round_trip(self, T):
        """The inverse of :meth:`round_trip`, by bisection.

        Parameters
        ----------
        T : float or array_like
            Flight time [s], >= 0.

        Returns
        -------
        float or ndarray
            [m/s] (``g T / 2`` without drag).
        """
        T = np.asarray(T, dtype=float)
        if self._plain:
            return self.g * T / 2
        lo = np.zeros_like(T)
        hi = np.full_like(T, 1.0)
        for _ in range(60):  # grow the bracket until it holds T
            short = self.round_trip(hi)[0] < T
            if not short.any():
                break
            hi = np.where(short, hi * 2, hi)
        for _ in range(64):
            mid = 0.5 * (lo + hi)
            longer = self.round_trip(mid)[0] > T
            hi = np.where(longer, mid, hi)
            lo = np.where(longer, lo, mid)
        return 0.5 * (lo + hi)

    def height_from_landing_speed(self, v):
        """The inverse of :meth:`fall`: the drop height from rest.

        Parameters
        ----------
        v : float or array_like
            Landing speed [m/s] (a magnitude; below the terminal speed with drag).

        Returns
        -------
        float or ndarray
            [m] (``v^2 / (2 g)`` without drag).
        """
        v = np.asarray(v, dtype=float)
        if self._plain:
            return v**2 / (2 * self.g)
        vt = self.terminal_speed
        return -(vt**2) / (2 * self.g) * np.log1p(-((v / vt) ** 2))


def _above_plain(h0, v0, top, g):
    """:meth:`Ball.above` without drag: the roots of ``h0 + v0 t - g t^2/2 = top``."""
    disc = v0 * v0 - 2.0 * g * (top - h0)
    if type(disc) is not float:  # arrays (the batched simulator)
        r = np.sqrt(np.maximum(disc, 0.0))
        t_down = (v0 + r) / g
        never = (disc <= 0.0) | (t_down <= 0.0)
        return np.where(never, np.inf, np.maximum((v0 - r) / g, 0.0)), np.where(never, np.inf, t_down)
    if disc <= 0.0:
        return math.inf, math.inf
    r = math.sqrt(disc)
    t_down = (v0 + r) / g
    return (max((v0 - r) / g, 0.0), t_down) if t_down > 0.0 else (math.inf, math.inf)


def _log_cosh(x: float) -> float:
    x = abs(x)
    return x + math.log1p(math.exp(-2.0 * x)) - math.log(2.0)


def _log_sinh(x: float) -> float:
    if x < 20.0:  # directly (also where exp(-2 x) rounds to 1, which the form below cannot take)
        return math.log(math.sinh(x))
    return x + math.log1p(-math.exp(-2.0 * x)) - math.log(2.0)
