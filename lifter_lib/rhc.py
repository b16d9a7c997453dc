"""Controller 2: steering the motor to a crank angle and speed at a given time (Section 3).

Three ways to apply the minimum-energy plan of Eqs. 6-8 (computed for the nominal model a/s^2,
Eq. 2) to the true plant a/(s(s+alpha)) (the second Eq. 9):

* :func:`open_loop`          - the classical optimal control: plan once at t = 0, never re-plan;
* :func:`constant_horizon`   - conventional receding horizon (Fig. 5a): every ``dh`` re-plan over
                               the same horizon length, so the terminal time keeps moving away;
* :func:`shrinking_horizon`  - the paper's scheme (Fig. 5b, Section 3.2): the horizon T is cut
                               into N update intervals dh = T/N; at each update the state is
                               measured and the plan recomputed over the *remaining* horizon.
                               The last interval's cost is the paper's first Eq. 9.

Between updates the plan's input is applied at every sample ``ts`` through a zero-order hold;
how the continuous plan becomes a held value is the ``hold`` option of
:func:`lifter_lib.min_energy.held_input`. The paper requires dh > ts (Section 3.1, after Eq. 9).

:class:`ShrinkingHorizon` is the same scheme as an object that is asked for one input per
sample; the ball-lifting simulator drives the motor with it between two hits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import LifterError, require
from .min_energy import coefficients, held_input
from .motor import Motor

_EPS = 1e-9


@dataclass(frozen=True)
class MotorRun:
    """A whole run of the motor under one controller.

    t       : sample instants, shape (n+1,) [s]
    angle   : crank angle at each instant, (n+1,) [rad]
    speed   : crank speed at each instant, (n+1,) [rad/s]
    u       : input held over [t[k], t[k+1]), shape (n,) [V]
    replans : instants at which a plan was (re)computed [s]
    target  : (yT, vT, T) the terminal state asked for
    """

    t: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    u: np.ndarray
    replans: np.ndarray
    target: tuple[float, float, float]

    @property
    def final_angle_error(self) -> float:
        return float(self.angle[-1] - self.target[0])

    @property
    def final_speed_error(self) -> float:
        return float(self.speed[-1] - self.target[1])

    @property
    def energy(self) -> float:
        """integral u^2 dt of the applied (held) input [V^2 s]."""
        return float(np.sum(self.u**2 * np.diff(self.t)))


def _n_samples(T: float, ts: float) -> int:
    n = int(round(T / ts))
    require(n >= 1 and abs(n * ts - T) <= 1e-6 * max(T, ts),
            f"horizon T = {T:g} s must be a whole number of samples ts = {ts:g} s")
    return n


def _check_common(plant: Motor, x0, yT, vT, T, hold):
    if not isinstance(plant, Motor):
        raise LifterError("plant must be a lifter_lib.motor.Motor")
    x0 = np.asarray(x0, dtype=float)
    require(x0.shape == (2,) and np.all(np.isfinite(x0)), f"x0 must be two finite numbers (angle, speed), got {x0}")
    for name, v in (("yT", yT), ("vT", vT)):
        require(np.isfinite(v), f"{name} must be finite, got {v}")
    require(np.isfinite(T) and T > 0, f"horizon T must be > 0, got {T}")
    held_input(0.0, 0.0, 1.0, 0.0, 1.0, hold)  # validates the hold name
    return x0, _n_samples(T, plant.ts)


def _drive(plant: Motor, a_model: float, x0, n, replan, hold) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run n samples. ``replan(k, t, x)`` returns (C1, C2, t_plan_start) for a new plan or None."""
    ts = plant.ts
    Ad, Bd = plant.discrete
    x = np.empty((n + 1, 2))
    x[0] = x0
    u = np.empty(n)
    replans = []
    C1 = C2 = t_start = None
    for k in range(n):
        t = k * ts
        new = replan(k, t, x[k])
        if new is not None:
            C1, C2, t_start = new
            replans.append(t)
        u[k] = plant.saturate(held_input(C1, C2, a_model, t - t_start, ts, hold))
        x[k + 1] = Ad @ x[k] + Bd * u[k]
    return x, u, np.asarray(replans)


def open_loop(plant: Motor, x0, yT, vT, T, *, a_model: float | None = None, hold: str = "mid") -> MotorRun:
    """Classical optimal control: the plan of Eq. 6 from x0 over T, applied without feedback."""
    x0, n = _check_common(plant, x0, yT, vT, T, hold)
    a_model = plant.a if a_model is None else a_model

    def replan(k, t, x):
        return (*coefficients(x[0], x[1], yT, vT, T, a_model), 0.0) if k == 0 else None

    x, u, rp = _drive(plant, a_model, x0, n, replan, hold)
    return MotorRun(np.arange(n + 1) * plant.ts, x[:, 0], x[:, 1], u, rp, (yT, vT, T))


def _update_every(dh: float, ts: float) -> int:
    require(np.isfinite(dh) and dh > 0, f"update interval dh must be > 0, got {dh}")
    require(dh > ts * (1 + _EPS),
            f"update interval dh = {dh:g} s must be longer than the sampling time ts = {ts:g} s "
            "(Section 3.1: with dh = ts the last plans' coefficients blow up)")
    m = int(round(dh / ts))
    require(abs(m * ts - dh) <= 1e-6 * dh,
            f"update interval dh = {dh:g} s must be a whole number of samples ts = {ts:g} s")
    return m


def constant_horizon(plant: Motor, x0, yT, vT, T, *, horizon: float | None = None, dh: float,
                     a_model: float | None = None, hold: str = "mid") -> MotorRun:
    """Conventional receding horizon (Fig. 5a): every dh, re-plan to (yT, vT) over ``horizon``.

    The terminal instant slides with time (t_k + horizon), so the state is never forced to the
    target at T; the run stops at T and reports how far it got. ``horizon`` defaults to T.
    """
    x0, n = _check_common(plant, x0, yT, vT, T, hold)
    a_model = plant.a if a_model is None else a_model
    horizon = T if horizon is None else horizon
    require(np.isfinite(horizon) and horizon > 0, f"horizon must be > 0, got {horizon}")
    m = _update_every(dh, plant.ts)

    def replan(k, t, x):
        if k % m:
            return None
        return (*coefficients(x[0], x[1], yT, vT, horizon, a_model), t)

    x, u, rp = _drive(plant, a_model, x0, n, replan, hold)
    return MotorRun(np.arange(n + 1) * plant.ts, x[:, 0], x[:, 1], u, rp, (yT, vT, T))


def shrinking_horizon(plant: Motor, x0, yT, vT, T, *, N: int, a_model: float | None = None,
                      hold: str = "mid") -> MotorRun:
    """The paper's receding horizon (Fig. 5b, Section 3.2) with N update intervals dh = T/N."""
    x0, n = _check_common(plant, x0, yT, vT, T, hold)
    require(isinstance(N, (int, np.integer)) and N >= 1, f"division number N must be an integer >= 1, got {N!r}")
    a_model = plant.a if a_model is None else a_model
    m = _update_every(T / N, plant.ts)

    def replan(k, t, x):
        if k % m:
            return None
        return (*coefficients(x[0], x[1], yT, vT, T - t, a_model), t)

    x, u, rp = _drive(plant, a_model, x0, n, replan, hold)
    return MotorRun(np.arange(n + 1) * plant.ts, x[:, 0], x[:, 1], u, rp, (yT, vT, T))


class ShrinkingHorizon:
    """The paper's scheme as a per-sample controller (used by the ball-lifting simulator).

    ``start(t0, x0, yT, vT, t_final)`` sets a new target; then ``input(t, x)`` is called once per
    sample with the measured state and returns the held input for [t, t + ts). Plans are
    recomputed at t0 + i (t_final - t0)/N, i = 0..N-1 (at the first sample at or after each).
    After t_final, ``input`` returns the last plan's input extrapolated (see ``after_final``):

    after_final = "hold-speed": u that keeps the model's speed (0 for a/s^2) - the default;
                  "extrapolate": keep evaluating the last affine plan.
    """

    def __init__(self, N: int = 4, a_model: float = 1.0, ts: float = 0.005, hold: str = "mid",
                 after_final: str = "hold-speed"):
        require(isinstance(N, (int, np.integer)) and N >= 1, f"division number N must be an integer >= 1, got {N!r}")
        require(after_final in ("hold-speed", "extrapolate"),
                f"after_final must be 'hold-speed' or 'extrapolate', got {after_final!r}")
        held_input(0.0, 0.0, 1.0, 0.0, 1.0, hold)
        self.N, self.a_model, self.ts, self.hold, self.after_final = int(N), float(a_model), float(ts), hold, after_final
        self._target = None
        self.replans: list[float] = []

    def start(self, t0: float, x0, yT: float, vT: float, t_final: float) -> None:
        T = t_final - t0
        require(np.isfinite(T) and T > 0, f"target time must be after the start (t_final - t0 = {T:g} s)")
        self._target = (float(t0), float(yT), float(vT), float(t_final))
        self._next = 0
        self._plan = None

    @property
    def active(self) -> bool:
        return self._target is not None

    def input(self, t: float, x) -> float:
        if self._target is None:
            return 0.0
        t0, yT, vT, tf = self._target
        if t >= tf - _EPS:
            if self.after_final == "hold-speed" or self._plan is None:
                return 0.0
        elif self._next < self.N and t >= t0 + self._next * (tf - t0) / self.N - _EPS:
            C1, C2 = coefficients(x[0], x[1], yT, vT, tf - t, self.a_model)
            self._plan = (float(C1), float(C2), t)
            self.replans.append(t)
            while self._next < self.N and t >= t0 + self._next * (tf - t0) / self.N - _EPS:
                self._next += 1
        if self._plan is None:
            C1, C2 = coefficients(x[0], x[1], yT, vT, tf - t, self.a_model)
            self._plan = (float(C1), float(C2), t)
            self.replans.append(t)
        C1, C2, tp = self._plan
        return float(held_input(C1, C2, self.a_model, t - tp, self.ts, self.hold))
