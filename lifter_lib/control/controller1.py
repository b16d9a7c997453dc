"""Controller 1: from one measured hit to the targets of the next (Section 4, Eqs. 10-21).

:func:`step` estimates the incoming speed from the measured interval, applies the impact law
(Eq. 13), predicts the next hit (Eq. 19), adds the feedforward (Eqs. 14-15) and the time and height
feedback (Eqs. 20-21), and turns the plate's targets into the crank's (Eq. 1 inverted).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace
from functools import cached_property

from .._num import clip, floor, maximum, nonfinite, rint, where
from ..ball.flight import (
    G,
    desired_interval,
    flight,
    flight_from_interval,
    flight_time,
    launch_speed,
)
from ..ball.impact import impact
from ..errors import LifterError, require, require_choice, require_finite, require_positive
from ..machine.linkage import TWO_PI, Linkage, plate_state, rising_angle


@dataclass(frozen=True)
class Controller1Params:
    """Controller 1's parameters; defaults are Section 5's (nominal e 0.65, gains 30/3/10/5).

    Parameters
    ----------
    e : float
        Nominal restitution (Section 5: 0.65).
    Kp, Ki, Kpy, Kiy : float
        Proportional and integral gains of the time loop (Eq. 20) and of the height loop (Eq. 21).
    gain_units : str
        "crank" (corrections of the crank targets, the default) or "plate" (of the plate targets).
    Ypref : float | None
        Hit height [m above the lowest point]; None = the stroke's middle (Eq. 10).
    mass_ratio : float
        m/M of the controller's impact model (0 = Eq. 13, Eq. 12 otherwise).
    t_des_height : str
        "Ypref" (default) or "Yref": the height in Eq. 16.
    y_margin, g, linkage : float, float, Linkage
        Targets stay this fraction of the stroke away from its ends; gravity [m/s^2]; the
        slider-crank (Eq. 1).
    """

    e: float = 0.65
    Kp: float = 30.0
    Ki: float = 3.0
    Kpy: float = 10.0
    Kiy: float = 5.0
    gain_units: str = "crank"
    Ypref: float | None = None
    mass_ratio: float = 0.0
    t_des_height: str = "Ypref"
    y_margin: float = 0.05
    g: float = G
    linkage: Linkage = field(default_factory=Linkage)

    def __post_init__(self):
        for name in ("e", "Kp", "Ki", "Kpy", "Kiy", "mass_ratio"):
            object.__setattr__(self, name, require_finite(f"Controller1Params.{name}", getattr(self, name)))
        require(0.0 < self.e <= 1.0, f"nominal restitution e must be in (0, 1], got {self.e}")
        require(self.mass_ratio >= 0, f"mass_ratio (m/M) must be >= 0, got {self.mass_ratio}")
        require_choice("gain_units", self.gain_units, ("crank", "plate"))
        require_choice("t_des_height", self.t_des_height, ("Ypref", "Yref"))
        m = require_finite("Controller1Params.y_margin", self.y_margin)
        require(0.0 <= m < 0.5, f"y_margin must be in [0, 0.5) (fraction of the stroke), got {m}")
        object.__setattr__(self, "g", require_positive("Controller1Params.g", self.g))
        require(isinstance(self.linkage, Linkage), "linkage must be a lifter_lib.machine.linkage.Linkage")
        yp = 0.5 * self.linkage.stroke if self.Ypref is None else require_finite("Controller1Params.Ypref", self.Ypref)
        lo, hi = self.y_limits
        require(lo <= yp <= hi, f"Ypref = {yp:.4g} m must lie inside the usable stroke [{lo:.4g}, {hi:.4g}] m")
        object.__setattr__(self, "Ypref", yp)

    @cached_property
    def y_limits(self) -> tuple[float, float]:
        """Heights the targets are kept within [m above the lowest point]."""
        s = self.linkage.stroke
        return self.y_margin * s, (1.0 - self.y_margin) * s

    @cached_property
    def theta_refs(self) -> tuple[float, float, float]:
        """Crank angles (rising branch) of Y_pref and of the two ends of the usable stroke [rad]."""
        lo, hi = self.y_limits
        return tuple(rising_angle(float(v) + self.linkage.y_min, *self.linkage.dims) for v in (self.Ypref, lo, hi))

    def without_feedback(self) -> Controller1Params:
        """The same parameters with all four gains zero (Fig. 9: feedforward only, Eqs. 14-15 and 19).

        Returns
        -------
        Controller1Params
        """
        return replace(self, Kp=0.0, Ki=0.0, Kpy=0.0, Kiy=0.0)


def _require_finite_fields(obj) -> None:
    """Refuse a dataclass whose fields are not all finite numbers (naming the field)."""
    for name, value in vars(obj).items():
        if type(value) is not float or not math.isfinite(value):  # the full check, and its message
            require_finite(f"{type(obj).__name__}.{name}", value)


@dataclass(frozen=True)
class Controller1State:
    """What Controller 1 remembers between hits.

    Attributes
    ----------
    k, t_last, y_last : int, float, float
        Hits processed so far; time [s] and height [m] of the previous hit (of the release for k = 0).
    sum_eT, sum_ey : float
        Sums of e_T(j) [s] and e_y(j) [m], j <= k.
    """

    k: int = 0
    t_last: float = 0.0
    y_last: float = 0.0
    sum_eT: float = 0.0
    sum_ey: float = 0.0

    def __post_init__(self):
        _require_finite_fields(self)
        if not (self.k >= 0 and self.k == int(self.k)):
            raise LifterError(f"Controller1State.k (hits so far) must be a whole number >= 0, got {self.k}")

    @classmethod
    def at_release(cls, t_release: float, h_release: float) -> Controller1State:
        """The state before the first hit: the ball leaves (t_release, h_release) at rest.

        Parameters
        ----------
        t_release, h_release : float
            Release time [s] and height [m above the plate's lowest point].

        Returns
        -------
        Controller1State
        """
        return cls(0, t_release, h_release, 0.0, 0.0)


@dataclass(frozen=True)
class Measurement:
    """What the sensors report at a hit.

    Attributes
    ----------
    t, Y, plate_speed : float
        Hit time from the microphone [s], plate height from the potentiometer [m above its lowest]
        and plate speed just before the hit, V_Lf [m/s].
    theta, omega, Hr : float
        Cumulative crank angle [rad] and crank speed [rad/s] at the hit; desired apex [m].
    """

    t: float
    Y: float
    plate_speed: float
    theta: float
    omega: float
    Hr: float

    def __post_init__(self):
        _require_finite_fields(self)


@dataclass(frozen=True)
class Targets:
    """Controller 1's output for the next hit, and the intermediate values (for tables).

    Attributes
    ----------
    t_hit, T_ref : float
        Predicted time of the next hit, t(k) + T_ref, and T_ref (Eq. 19) [s].
    Y_ref, V_ref, M_ref, Vm_ref : float
        The plate's target height (Eq. 21) [m] and speed (Eq. 20) [m/s]; the crank's [rad, rad/s].
    V_bf, V_ba, V_bf_next : float
        The ball's estimated speed before and after this hit (Eq. 13), and before the next [m/s].
    e_T, e_y : float
        This hit's time [s] and height [m] errors (0 on the first hit).
    """

    t_hit: float
    T_ref: float
    Y_ref: float
    V_ref: float
    M_ref: float
    Vm_ref: float
    V_bf: float
    V_ba: float
    V_bf_next: float
    e_T: float
    e_y: float


def feedforward_speed(Hr, Ypref, V_bf_next, e, g=G):
    """Eq. 15: the plate speed V_ref [m/s] that sends a ball arriving at ``V_bf_next`` (< 0) from the
    hit height ``Ypref`` up to ``Hr`` (Eq. 14 solved through Eq. 13 with the nominal ``e``)."""
    return (launch_speed(Hr, Ypref, g) + e * V_bf_next) / (1.0 + e)


def choose_revolution(theta_base, theta_now, omega_now, omega_target, horizon):
    """The cumulative target angle ``theta_base + 2 pi n`` ahead of ``theta_now`` of least energy (Eq. 5).

    Parameters
    ----------
    theta_base, theta_now, omega_now, omega_target, horizon : float or array_like
        The target angle on the rising branch [rad]; the crank's cumulative angle [rad] and speed
        [rad/s] now; its speed wanted at the target, in ``horizon`` [s] (>= 0).

    Returns
    -------
    float or ndarray
        The cumulative target angle M_ref [rad], greater than ``theta_now``.

    Examples
    --------
    The crank at 10 rad turning at 16 rad/s, to be at -0.5 rad (mod 2 pi) at 16 rad/s in 0.46 s:

    >>> round(choose_revolution(-0.5, 10.0, 16.0, 16.0, 0.46), 4)
    18.3496
    """
    want = theta_now + 0.5 * (omega_now + omega_target) * horizon
    M = theta_base + TWO_PI * rint((want - theta_base) / TWO_PI)
    M = M + TWO_PI * where(M <= theta_now, floor((theta_now - M) / TWO_PI) + 1.0, 0.0)
    return where(M <= theta_now, M + TWO_PI, M)  # guard against rounding at the boundary


class Failure(enum.IntEnum):
    """Why :func:`step` could not give targets (0: it could)."""

    NONE = 0
    NOT_AFTER = 1
    NO_ROOT = 2


def _height_target(k, sum_ey, Y, Kpy, Kiy, plate_units, c1: Controller1Params):
    """Eq. 21 in plate or crank units: e_y (0 on the first hit), its new sum, the target's crank
    angle and plate height, and dY/dtheta there (Eq. 1)."""
    lk = c1.linkage
    first = k < 1
    e_y = where(first, 0.0, c1.Ypref - Y)
    sum_ey = where(first, 0.0, sum_ey + e_y)
    lo, hi = c1.y_limits
    th_pref, th_lo, th_hi = c1.theta_refs
    Y_ref_plate = clip(c1.Ypref + Kpy * e_y + Kiy * sum_ey, lo, hi)
    th_ref = clip(th_pref + Kpy * e_y + Kiy * sum_ey, th_lo, th_hi)
    if plate_units is not False:  # (one run in crank units needs no inverse of Eq. 1)
        th_ref = where(plate_units, rising_angle(Y_ref_plate + lk.y_min, *lk.dims), th_ref)
    y_ref, dY = plate_state(th_ref, 1.0, *lk.dims)
    return e_y, sum_ey, th_ref, where(plate_units, Y_ref_plate, y_ref - lk.y_min), dY


def step(k, t_last, y_last, sum_eT, sum_ey, t, Y, plate_speed, theta, omega, Hr, *,
         e, Kp, Ki, Kpy, Kiy, plate_units, c1: Controller1Params) -> dict:
    """Controller 1 (Eqs. 10-21) on floats or arrays over runs: the state's and the measurement's
    fields, per-run ``e`` and gains, and the shared options ``c1``. Returns a dict of the
    :class:`Targets` fields, the new state's fields and ``fail`` (:class:`Failure` codes)."""
    g, Ypref = c1.g, c1.Ypref
    # 1. the flight that just ended (from the previous hit, or the release): V_bf(k) without e
    T_meas = t - t_last
    fail = where(T_meas <= 0, Failure.NOT_AFTER, Failure.NONE)
    V_bf = flight_from_interval(where(T_meas > 0, T_meas, 1.0), y_last, Y, g)[1]
    # 2. Eq. 13 (Eq. 12 when mass_ratio > 0), nominal e
    V_ba = impact(plate_speed, V_bf, e, c1.mass_ratio)
    # 6. the height loop (Eq. 21)
    e_y, sum_ey, th_ref, Y_ref, dY = _height_target(k, sum_ey, Y, Kpy, Kiy, plate_units, c1)
    # 3. Eq. 19 (= Eq. 11): when the ball comes down to the hit height
    T_ref = flight_time(V_ba, Y, Ypref, g)
    bad = (V_ba <= 0) | nonfinite(T_ref)
    fail = where((fail == Failure.NONE) & bad, Failure.NO_ROOT, fail)
    T_ref = where(bad, V_ba / g, T_ref)
    V_bf_next = flight(Y, V_ba, T_ref, g)[1]
    # 5. Eq. 16 and the time error
    y_des = Ypref if c1.t_des_height == "Ypref" else Y_ref
    first = k < 1
    e_T = where(first, 0.0, desired_interval(maximum(Hr, y_des), y_des, g) - T_meas)
    sum_eT = where(first, 0.0, sum_eT + e_T)
    # 4. Eqs. 14-15 (V_bf_next < 0) and Eq. 20, in plate or crank units
    V_ff = feedforward_speed(Hr, Ypref, V_bf_next, e, g)
    feedback = Kp * e_T + Ki * sum_eT
    Vm_ref = where(plate_units, (V_ff + feedback) / dY, V_ff / dY + feedback)
    # 7. which revolution
    M_ref = choose_revolution(th_ref, theta, omega, Vm_ref, T_ref)
    return {"t_hit": t + T_ref, "T_ref": T_ref, "Y_ref": Y_ref, "V_ref": Vm_ref * dY, "M_ref": M_ref,
            "Vm_ref": Vm_ref, "V_bf": V_bf, "V_ba": V_ba, "V_bf_next": V_bf_next, "e_T": e_T, "e_y": e_y,
            "k": k + 1, "t_last": t, "y_last": Y, "sum_eT": sum_eT, "sum_ey": sum_ey, "fail": fail}


class HitImpossible(LifterError):
    """Controller 1 cannot give targets for this hit; ``failure`` says why (:class:`Failure`)."""

    def __init__(self, message: str, failure: Failure):
        super().__init__(message)
        self.failure = failure


def next_targets(state: Controller1State, meas: Measurement, params: Controller1Params):
    """One step of Controller 1: from the hit just measured to the targets of the next (Eqs. 10-21).

    Parameters
    ----------
    state, meas, params : Controller1State, Measurement, Controller1Params
        What Controller 1 remembers, the hit just measured, and its gains and options.

    Returns
    -------
    targets : Targets
        When, where and how fast to hit next (and the crank targets for Controller 2).
    new_state : Controller1State

    Raises
    ------
    HitImpossible
        The hit is not after the previous one, or Eq. 11 has no root (the ball does not come down).
    LifterError
        ``meas.Hr`` not above ``params.Ypref``, or targets that are not finite.

    Examples
    --------
    The first hit, 0.364 s after the ball is released at rest from 0.65 m (Section 5's defaults):

    >>> state = Controller1State.at_release(0.0, 0.65)
    >>> hit = Measurement(t=0.364, Y=0.0, plate_speed=0.0, theta=0.0, omega=0.0, Hr=0.25)
    >>> targets, state = next_targets(state, hit, Controller1Params())
    >>> round(targets.T_ref, 3), round(targets.V_ref, 3), state.k
    (0.46, 0.397, 1)
    """
    f = float
    out = _hit_targets(int(state.k), f(state.t_last), f(state.y_last), f(state.sum_eT), f(state.sum_ey), f(meas.t),
                       f(meas.Y), f(meas.plate_speed), f(meas.theta), f(meas.omega), f(meas.Hr), params)
    targets = Targets(out["t_hit"], out["T_ref"], out["Y_ref"], out["V_ref"], out["M_ref"], out["Vm_ref"], out["V_bf"],
                      out["V_ba"], out["V_bf_next"], out["e_T"], out["e_y"])
    return targets, Controller1State(state.k + 1, out["t_last"], out["y_last"], out["sum_eT"], out["sum_ey"])


def _hit_targets(k, t_last, y_last, sum_eT, sum_ey, t, Y, plate_speed, theta, omega, Hr, p: Controller1Params) -> dict:
    """:func:`next_targets` on floats without its records (the simulator's path): :func:`step`'s dict, every
    value finite, or the same errors."""
    if Hr <= p.Ypref:
        raise LifterError(f"desired height Hr = {Hr:.4g} m must be above the hit height {p.Ypref:.4g} m")
    out = step(k, t_last, y_last, sum_eT, sum_ey, t, Y, plate_speed, theta, omega, Hr, e=p.e, Kp=p.Kp, Ki=p.Ki,
               Kpy=p.Kpy, Kiy=p.Kiy, plate_units=p.gain_units == "plate", c1=p)
    if out["fail"] == Failure.NOT_AFTER:
        raise HitImpossible(f"hit at t = {t:.6g} s is not after the previous one ({t_last:.6g} s)", Failure.NOT_AFTER)
    if out["fail"] == Failure.NO_ROOT:
        raise HitImpossible(
            f"hit could not happen: launched at {out['V_ba']:.4g} m/s from {Y:.4g} m the ball does not "
            f"come down to {p.Ypref:.4g} m (Eq. 11 has no root)", Failure.NO_ROOT)
    if not all(map(math.isfinite, out.values())):
        bad = [key for key, v in out.items() if not math.isfinite(v)]
        raise LifterError(f"Controller 1: the targets of the hit at t = {t:.6g} s are not finite "
                          f"({', '.join(bad)}): the gains, the sums or the measurement are too large")
    return out
