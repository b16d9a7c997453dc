"""Controller 1: from one measured hit to the targets of the next (Section 4, Eqs. 10-21).

At the k-th hit the microphone gives its time t(k) and the potentiometer the plate's height
Y_p(k); the motor's encoder gives the crank angle and speed. Controller 1 turns these into three
plate targets for hit k+1 -- when (T_ref), where (Y_ref) and how fast (V_ref) -- and converts the
last two into crank targets (M_ref, V_mref) with the inverse of Eq. 1 and dy/dtheta. Controller 2
(:class:`lifter_lib.rhc.ShrinkingHorizon`) then drives the motor there.

The steps, with the misprints of the paper fixed (``paper-notes.md`` items 4-8):

1. incoming speed V_bf(k): not measured; estimated from the measured interval T(k) and the two hit
   heights, which fix the drag-free flight without e (:func:`lifter_lib.ball.flight_from_interval`;
   the course's default, the paper only says "estimated").
2. outgoing speed V_ba(k), Eq. 13 with the *nominal* e (Eq. 12 if ``mass_ratio > 0``).
3. next hit time, Eq. 19 (= Eq. 11): T_ref(k+1) = {V_ba + sqrt(V_ba^2 - 2 g (Y_pref - Y_p(k)))}/g.
4. feedforward hit speed, Eqs. 14-15 with V_bf(k+1) = V_ba(k) - g T_ref(k+1) < 0.
5. time feedback, Eqs. 16-17 -> Eq. 20 (brace fixed): e_T(k) = T_des - T(k).
6. height feedback, Eq. 18 -> Eq. 21: e_y(k) = Y_pref - Y_p(k).
7. crank targets: M_ref = theta_rising(Y_ref) + 2 pi n, V_mref = V_ref / (dy/dtheta).

Choices the paper leaves open, each an option of :class:`Controller1Params`:

* ``gain_units``: "crank" (default) adds Kp e_T + Ki sum e_T to the *crank-speed* target [rad/s
  per s] and Kpy e_y + Kiy sum e_y to the *crank-angle* target [rad per m]; "plate" adds them to
  the plate's speed [m/s per s] and height [m per m]. The per-bounce loop gains are about
  Kp (1+e)/g * dy/dtheta ~ 0.27 and Kpy dy/dtheta ~ 0.27 for "crank", but ~10 for "plate" (the
  loops diverge); Chapter 6 shows both.
* ``t_des_height`` (Eq. 16 prints Y_ref, Eqs. 11/14/15 use Y_pref): "Ypref" (default) keeps T_des
  fixed while the height loop moves Y_ref; "Yref" follows Eq. 16 literally.
* ``predict_at``: Eq. 19 predicts the ball's arrival at Y_pref ("Ypref", default, as printed);
  "Yref" predicts its arrival at the corrected target height instead.
* the first hit after the release has no measured bounce interval: its V_bf comes from the
  release (known height and time, zero speed) and neither feedback acts on it.
* the next revolution: among M_ref + 2 pi n the one whose mean speed over the horizon is closest
  to the mean of the present and target crank speeds (that is the n of least plan energy, Eq. 5).
* target heights are kept ``y_margin`` (fraction of the stroke) away from the ends of the stroke,
  where dy/dtheta -> 0 would ask for an unbounded crank speed.

Everything here is a pure function of (state, measurement, params), so it can be linearised and
re-used by a batched simulator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .ball import G
from .errors import LifterError, require, require_finite, require_positive
from .kinematics import TWO_PI, Linkage


@dataclass(frozen=True)
class Controller1Params:
    """Controller 1's parameters; defaults are Section 5's (nominal e 0.65, gains 30/3/10/5)."""

    e: float = 0.65
    Kp: float = 30.0
    Ki: float = 3.0
    Kpy: float = 10.0
    Kiy: float = 5.0
    gain_units: str = "crank"
    Ypref: float | None = None  #: hit height [m above the lowest point]; None = stroke / 2 (Eq. 10)
    mass_ratio: float = 0.0  #: m/M of the controller's impact model (0 = Eq. 13)
    t_des_height: str = "Ypref"
    predict_at: str = "Ypref"
    y_margin: float = 0.05
    g: float = G
    linkage: Linkage = field(default_factory=Linkage)

    def __post_init__(self):
        e = require_finite("Controller1Params.e", self.e)
        require(0.0 < e <= 1.0, f"nominal restitution e must be in (0, 1], got {e}")
        object.__setattr__(self, "e", e)
        for name in ("Kp", "Ki", "Kpy", "Kiy", "mass_ratio"):
            object.__setattr__(self, name, require_finite(f"Controller1Params.{name}", getattr(self, name)))
        require(self.mass_ratio >= 0, f"mass ratio m/M must be >= 0, got {self.mass_ratio}")
        require(self.gain_units in ("crank", "plate"),
                f"gain_units must be 'crank' or 'plate', got {self.gain_units!r}")
        require(self.t_des_height in ("Ypref", "Yref"), f"t_des_height must be 'Ypref' or 'Yref', got {self.t_des_height!r}")
        require(self.predict_at in ("Ypref", "Yref"), f"predict_at must be 'Ypref' or 'Yref', got {self.predict_at!r}")
        m = require_finite("Controller1Params.y_margin", self.y_margin)
        require(0.0 <= m < 0.5, f"y_margin must be in [0, 0.5) (fraction of the stroke), got {m}")
        object.__setattr__(self, "g", require_positive("Controller1Params.g", self.g))
        require(isinstance(self.linkage, Linkage), "linkage must be a lifter_lib.kinematics.Linkage")
        if self.Ypref is None:
            object.__setattr__(self, "Ypref", 0.5 * self.linkage.stroke)
        yp = require_finite("Controller1Params.Ypref", self.Ypref)
        lo, hi = self.y_limits
        require(lo <= yp <= hi, f"Ypref = {yp:.4g} m must lie inside the usable stroke [{lo:.4g}, {hi:.4g}] m")
        object.__setattr__(self, "Ypref", yp)

    @property
    def y_limits(self) -> tuple[float, float]:
        """Heights the targets are kept within [m above the lowest point]."""
        s = self.linkage.stroke
        return self.y_margin * s, (1.0 - self.y_margin) * s

    def without_feedback(self) -> Controller1Params:
        return replace(self, Kp=0.0, Ki=0.0, Kpy=0.0, Kiy=0.0)


@dataclass(frozen=True)
class Controller1State:
    """What Controller 1 remembers between hits."""

    k: int = 0  #: hits processed so far
    t_last: float = 0.0  #: time of the previous hit (the release, for k = 0) [s]
    y_last: float = 0.0  #: height of the previous hit (the release height, for k = 0) [m]
    sum_eT: float = 0.0  #: sum of e_T(j), j <= k [s]
    sum_ey: float = 0.0  #: sum of e_y(j), j <= k [m]

    @classmethod
    def at_release(cls, t_release: float, h_release: float) -> Controller1State:
        """The state before the first hit: the ball leaves (t_release, h_release) at rest."""
        return cls(0, float(t_release), float(h_release), 0.0, 0.0)


@dataclass(frozen=True)
class Measurement:
    """What the sensors report at a hit."""

    t: float  #: hit time from the microphone [s]
    Y: float  #: plate height from the potentiometer [m above the lowest point]
    plate_speed: float  #: plate speed just before the hit, V_Lf [m/s] (from the crank speed)
    theta: float  #: cumulative crank angle at the hit [rad]
    omega: float  #: crank speed at the hit [rad/s]
    Hr: float  #: desired apex [m above the lowest point]


@dataclass(frozen=True)
class Targets:
    """Controller 1's output for the next hit, and the intermediate values (for tables)."""

    t_hit: float  #: absolute predicted time of the next hit, t(k) + T_ref(k+1) [s]
    T_ref: float  #: Eq. 19 [s]
    Y_ref: float  #: Eq. 21 [m]
    V_ref: float  #: Eq. 20 [m/s]
    M_ref: float  #: cumulative crank angle target [rad]
    Vm_ref: float  #: crank speed target [rad/s]
    V_bf: float  #: estimated incoming ball speed at this hit [m/s]
    V_ba: float  #: estimated outgoing ball speed, Eq. 13 [m/s]
    V_bf_next: float  #: predicted incoming speed at the next hit [m/s]
    e_T: float  #: time error of this hit [s] (0 on the first hit)
    e_y: float  #: height error of this hit [m] (0 on the first hit)


def feedforward_speed(Hr: float, Ypref: float, V_bf_next: float, e: float, g: float = G) -> float:
    """Eq. 15: plate speed that sends a ball arriving at V_bf_next (< 0) up to Hr, by Eq. 13."""
    if Hr <= Ypref:
        raise LifterError(f"desired height Hr = {Hr:.4g} m must be above the hit height {Ypref:.4g} m")
    return (math.sqrt(2.0 * g * (Hr - Ypref)) + e * V_bf_next) / (1.0 + e)


def _rising_theta(lk: Linkage, Y: float) -> float:
    """Inverse of Eq. 1 on the rising branch (closed form, floats)."""
    y = Y + lk.y_min
    K = (lk.L**2 + lk.L1**2 + y * y - lk.L2**2) / (2.0 * lk.L1)
    r = max(-1.0, min(1.0, K / math.hypot(lk.L, y)))
    return math.atan2(y, lk.L) - math.acos(r)


def _dY(lk: Linkage, th: float) -> float:
    c = lk.L / lk.L2 - lk.L1 / lk.L2 * math.cos(th)
    s = math.sqrt(1.0 - c * c)
    return lk.L1 * math.cos(th) - lk.L1 * math.sin(th) * c / s


def _Y(lk: Linkage, th: float) -> float:
    c = lk.L / lk.L2 - lk.L1 / lk.L2 * math.cos(th)
    return lk.L1 * math.sin(th) + lk.L2 * math.sqrt(1.0 - c * c) - lk.y_min


def choose_revolution(theta_base: float, theta_now: float, omega_now: float, omega_target: float,
                      horizon: float) -> float:
    """The cumulative target angle theta_base + 2 pi n ahead of theta_now of least plan energy.

    The minimum-energy cost (Eq. 5) grows with the squared distance between the displacement D
    and horizon (omega_now + omega_target)/2, so n is the integer that makes D closest to it
    (and D > 0, so the crank keeps turning forward).
    """
    want = theta_now + 0.5 * (omega_now + omega_target) * horizon
    n = round((want - theta_base) / TWO_PI)
    target = theta_base + TWO_PI * n
    while target <= theta_now:
        target += TWO_PI
    return target


def next_targets(state: Controller1State, meas: Measurement, params: Controller1Params):
    """One step of Controller 1: ``(targets, new_state)`` for the hit just measured.

    Raises :class:`LifterError` if the ball, by the controller's model, cannot come down to the
    hit height (Eq. 11 has no real root) -- "a hit could not happen".
    """
    p = params
    g, e, lk = p.g, p.e, p.linkage
    # 1. the flight that just ended: from the previous hit (or the release) to this one
    T_meas = meas.t - state.t_last
    if T_meas <= 0:
        raise LifterError(f"hit at t = {meas.t:.6g} s is not after the previous one ({state.t_last:.6g} s)")
    v_out_prev = (meas.Y - state.y_last + 0.5 * g * T_meas * T_meas) / T_meas
    V_bf = v_out_prev - g * T_meas
    # 2. Eq. 13 (Eq. 12 when mass_ratio > 0), nominal e
    r = p.mass_ratio
    V_ba = ((1.0 + e) * meas.plate_speed + (r - e) * V_bf) / (1.0 + r)
    # 5-6. errors (only once a full bounce has been measured)
    if state.k >= 1:
        e_y = p.Ypref - meas.Y
        sum_ey = state.sum_ey + e_y
    else:
        e_y, sum_ey = 0.0, 0.0
    lo, hi = p.y_limits
    # Eq. 21: the height target, in plate metres or as a crank-angle correction
    th_pref = _rising_theta(lk, p.Ypref)
    th_lo, th_hi = _rising_theta(lk, lo), _rising_theta(lk, hi)
    if p.gain_units == "plate":
        Y_ref = min(hi, max(lo, p.Ypref + p.Kpy * e_y + p.Kiy * sum_ey))
        th_ref = _rising_theta(lk, Y_ref)
    else:
        th_ref = min(th_hi, max(th_lo, th_pref + p.Kpy * e_y + p.Kiy * sum_ey))
        Y_ref = _Y(lk, th_ref)
    # 3. Eq. 19 (Eq. 11): when the ball comes down to the hit height
    y_pred = p.Ypref if p.predict_at == "Ypref" else Y_ref
    disc = V_ba * V_ba - 2.0 * g * (y_pred - meas.Y)
    if V_ba <= 0 or disc < 0:
        raise LifterError(
            f"hit could not happen: launched at {V_ba:.4g} m/s from {meas.Y:.4g} m the ball does not "
            f"come down to {y_pred:.4g} m (Eq. 11 has no root)")
    T_ref = (V_ba + math.sqrt(disc)) / g
    V_bf_next = V_ba - g * T_ref
    # Eq. 16 and the time error
    if state.k >= 1:
        y_des = p.Ypref if p.t_des_height == "Ypref" else Y_ref
        T_des = 2.0 * math.sqrt(2.0 * g * max(meas.Hr - y_des, 0.0)) / g
        e_T = T_des - T_meas
        sum_eT = state.sum_eT + e_T
    else:
        e_T, sum_eT = 0.0, 0.0
    # 4. Eqs. 14-15 and Eq. 20
    V_ff = feedforward_speed(meas.Hr, p.Ypref, V_bf_next, e, g)
    dY = _dY(lk, th_ref)
    if p.gain_units == "plate":
        V_ref = V_ff + p.Kp * e_T + p.Ki * sum_eT
        Vm_ref = V_ref / dY
    else:
        Vm_ref = V_ff / dY + p.Kp * e_T + p.Ki * sum_eT
        V_ref = Vm_ref * dY
    # 7. which revolution
    M_ref = choose_revolution(th_ref, meas.theta, meas.omega, Vm_ref, T_ref)
    targets = Targets(meas.t + T_ref, T_ref, Y_ref, V_ref, M_ref, Vm_ref, V_bf, V_ba, V_bf_next, e_T, e_y)
    return targets, Controller1State(state.k + 1, meas.t, meas.Y, sum_eT, sum_ey)


__all__ = ["Controller1Params", "Controller1State", "Measurement", "Targets", "next_targets",
           "feedforward_speed", "choose_revolution"]
