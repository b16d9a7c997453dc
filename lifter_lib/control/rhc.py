"""Controller 2: steering the motor to a crank angle and speed at a given time (Section 3).

The minimum-energy plan of Eqs. 6-8 for the model a/s^2 (Eq. 2), on the plant a/(s(s+alpha))
(Eq. 9): planned once (:func:`open_loop`), on a constant horizon (Fig. 5a) or on the shrinking one
of Section 3.2 (Fig. 5b). :data:`FIG6` and :data:`FIG7` are Section 3.3's scenarios.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import LifterError, require, require_choice, require_finite, require_positive
from ..machine.motor import Motor
from .min_energy import HOLDS, _hold_offset, coefficients, held_input, plan_input

_MAX_SAMPLES = 10_000_000  # the longest whole run of the motor, in samples
_EPS = 1e-9
_SCHEMES = ("classical", "constant", "shrinking")  # the three controllers of Fig. 5 (and Fig. 6)

#: The value of pi the paper types in Section 3.3 ("y(0) = 6.28, 3.14*5.3 ..."), used by the presets.
PRINTED_PI = 3.14


@dataclass(frozen=True)
class MotorRun:
    """A whole run of the motor under one controller.

    Attributes
    ----------
    t, angle, speed : np.ndarray
        Sample instants [s], and the crank's angle [rad] and speed [rad/s] then, shape (n+1,).
    u, replans : np.ndarray
        Input held over [t[k], t[k+1]), shape (n,) [V]; instants at which a plan was made [s].
    target : tuple[float, float, float]
        (yT, vT, T), the terminal state asked for.
    """

    t: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    u: np.ndarray
    replans: np.ndarray
    target: tuple[float, float, float]

    def __post_init__(self):
        n = np.shape(self.t)
        require(len(n) == 1 and n[0] >= 1, f"MotorRun.t must be a 1-d array of sample instants, got shape {n}")
        require(np.shape(self.angle) == n == np.shape(self.speed), f"MotorRun.angle and speed must have the shape of t, {n}")
        require(np.shape(self.u) == (n[0] - 1,), f"MotorRun.u must hold one input per sample, shape ({n[0] - 1},)")
        require(np.ndim(self.replans) == 1 and np.size(self.replans) >= 1, "MotorRun.replans must list the plans made")

    @property
    def final_angle_error(self) -> float:
        """angle(T) - yT [rad]."""
        return float(self.angle[-1] - self.target[0])

    @property
    def final_speed_error(self) -> float:
        """speed(T) - vT [rad/s]."""
        return float(self.speed[-1] - self.target[1])

    @property
    def energy(self) -> float:
        """integral u^2 dt of the applied (held) input [V^2 s] (the cost of Eq. 5)."""
        return float(np.sum(self.u**2 * np.diff(self.t)))

    @property
    def last_interval_slope(self) -> float:
        """Slope du/dt of the held input over the last plan's interval [V/s] (least squares over
        its samples; for an affine plan this is -a C1 of the last plan, Eq. 6)."""
        k0 = int(np.searchsorted(self.t[:-1], self.replans[-1] - _EPS))
        tt, uu = self.t[k0:-1], self.u[k0:]
        if len(uu) < 2:
            raise LifterError("the last update interval holds fewer than two samples; no slope")
        return float(np.polyfit(tt, uu, 1)[0])


def updates_due(t, t0, dh, n):
    """The re-plan schedule of Section 3.2: how many of the ``n`` update instants ``t0 + i dh``
    (``dh = T/N``; ``inf`` for a single plan) are at or before ``t`` (to 1 ns)."""
    x = (t - t0 + _EPS) / dh
    if isinstance(x, float):
        return 0 if x < 0 else (min(math.floor(x) + 1, n) if math.isfinite(x) else n)
    return np.clip(np.floor(x) + 1, 0, n).astype(int)


def _check_N(N) -> int:
    require(isinstance(N, (int, np.integer)) and not isinstance(N, bool) and N >= 1,
            f"division number N must be an integer >= 1, got {N!r}")
    return int(N)


def _check_dh(dh, ts: float) -> float:
    """The paper's rule (Section 3.1, after the first Eq. 9): the update interval dh must exceed ts."""
    dh = require_positive("update interval dh", dh)
    require(dh > ts * (1 + _EPS),
            f"update interval dh = {dh:g} s must be longer than the sampling time ts = {ts:g} s "
            "(Section 3.1: with dh = ts the last plans' coefficients blow up)")
    return dh


def _n_samples(T: float, ts: float) -> int:
    require(T / ts <= _MAX_SAMPLES, f"horizon T = {T:g} s is more than {_MAX_SAMPLES:g} samples of ts = {ts:g} s")
    n = int(round(T / ts))
    require(n >= 1 and abs(n * ts - T) <= 1e-6 * max(T, ts),
            f"horizon T = {T:g} s must be a whole number of samples ts = {ts:g} s")
    return n


class Controller2:
    """Controller 2 sampled (Eqs. 6-8 re-planned from the measured state; 0 V after ``t_final``): one
    plan ("classical"), one every ``dh`` over ``horizon`` ("constant", Fig. 5a) or ``N`` over the time
    left ("shrinking", Fig. 5b). Update instants inside one sample (``dh <= ts``) give one plan."""

    def __init__(self, N: int = 4, a_model: float = 1.0, ts: float = 0.005, hold: str = "mid",
                 scheme: str = "shrinking", dh: float | None = None, horizon: float | None = None):
        require_choice("scheme", scheme, _SCHEMES)
        require_choice("hold", hold, HOLDS)
        if scheme == "constant":
            require(dh is not None, "the constant-horizon scheme needs its update interval dh")
            dh = require_positive("update interval dh", dh)
        self.N = _check_N(N)
        self.hold, self.scheme, self.dh_constant = hold, scheme, dh
        self.horizon = None if horizon is None else require_positive("horizon", horizon)
        self.a_model = require_positive("a_model", a_model)
        self.ts = require_positive("ts", ts)
        self._target = self._plan = None
        self.replans: list[float] = []

    def start(self, t0: float, x0, yT: float, vT: float, t_final: float) -> None:
        """A new target (Eq. 4) ``(yT, vT)`` at ``t_final``; the first plan is made at ``t0`` from ``x0``."""
        T = t_final - t0
        if not (math.isfinite(T) and T > 0):
            raise LifterError(f"target time must be after the start (t_final - t0 = {T:g} s)")
        if self.scheme == "shrinking":
            dh, n = T / self.N, self.N
        elif self.scheme == "constant":
            dh = self.dh_constant
            n = max(1, math.ceil(T / dh - 1e-9))
        else:
            dh, n = math.inf, 1
        self._target = (float(t0), float(yT), float(vT), float(t_final), dh, n)
        self._done = 0
        self._plan = None

    def _replan(self, t: float, x) -> None:
        """Solve Eq. 6 again from the state ``x`` measured at ``t``."""
        t0, yT, vT, tf, _, _ = self._target
        if self.scheme == "constant":
            T = self.horizon if self.horizon is not None else tf - t0
        else:
            T = tf - t
        try:
            C1, C2 = coefficients(float(x[0]), float(x[1]), yT, vT, T, self.a_model)
        except ZeroDivisionError:  # a^2 T^3 below the smallest float
            C1 = C2 = math.inf
        if not (math.isfinite(C1) and math.isfinite(C2)):
            raise LifterError(f"Controller 2: no plan from the state {tuple(x)} to ({yT:g} rad, {vT:g} rad/s) "
                              f"in {T:g} s (Eq. 6 overflows)")
        self._plan = (C1, C2, t)
        self.replans.append(t)

    def _update(self, t: float, x) -> bool:
        """Re-plan if an update instant has been reached; False where the input is 0 V."""
        if self._target is None or t >= self._target[3] - _EPS:
            return False
        t0, _, _, _, dh, n = self._target
        due = updates_due(t, t0, dh, n)
        if due > self._done:
            self._replan(t, x)
            self._done = due
        if self._plan is None:
            self._replan(t, x)
        return True

    def input(self, t: float, x) -> float:
        """The held input [V] over ``[t, t + ts)`` for the measured state ``x`` (0 without a target)."""
        if not self._update(t, x):
            return 0.0
        C1, C2, tp = self._plan
        return held_input(C1, C2, self.a_model, t - tp, self.ts, self.hold)

    def inputs(self, k: int, n: int, x) -> list[float]:
        """The held inputs [V] of the samples ``k, k + 1, ...`` (instants ``k ts``) up to the next update
        instant (1 to ``n`` values), for the state ``x`` measured at ``k ts`` (as :meth:`input`, on floats)."""
        ts = self.ts
        if not self._update(k * ts, x):
            return [0.0] * n
        t0, _, _, tf, dh, n_up = self._target
        t_next = tf if self._done >= n_up else min(tf, t0 + self._done * dh)
        end = t_next - _EPS  # the samples k to k_end - 1 are those before the update
        k_end = min(k + n, max(k + 1, math.ceil(end / ts)))
        while k_end > k + 1 and (k_end - 1) * ts >= end:
            k_end -= 1
        while k_end < k + n and k_end * ts < end:
            k_end += 1
        (C1, C2, tp), a, offset = self._plan, self.a_model, _hold_offset(ts, self.hold)
        return [plan_input(C1, C2, i * ts - tp + offset, a) for i in range(k, k_end)]


def controller2(t0, x0, yT, vT, t_final, *, N=4, a_model=1.0, ts=0.005, hold="mid"):
    """The shrinking-horizon :class:`Controller2` in :func:`lifter_lib.sim.simulate`'s protocol: a
    generator that yields each sample's held input [V] from ``t0`` to ``t_final`` and receives the
    next sample's measured state (``x = yield u``)."""
    c = Controller2(N=N, a_model=a_model, ts=ts, hold=hold)
    c.start(t0, x0, yT, vT, t_final)
    k, x = round(t0 / ts), x0
    while k * ts < t_final - _EPS:
        x = yield c.input(k * ts, x)
        k += 1


class Controller2Bank:
    """:class:`Controller2`'s shrinking-horizon scheme for ``n_runs`` runs at once (arrays over runs;
    ``a_model`` one value or one per run)."""

    def __init__(self, n_runs: int, N: int, a_model, ts: float, hold: str = "mid"):
        self.N, self.ts, self.hold = int(N), float(ts), hold
        self.a_model = np.broadcast_to(np.asarray(a_model, dtype=float), (n_runs,)).copy()
        self.active = np.zeros(n_runs, dtype=bool)
        self.t0, self.yT, self.vT = np.zeros(n_runs), np.zeros(n_runs), np.zeros(n_runs)
        self.tf = np.ones(n_runs)
        self.t_next = np.full(n_runs, np.inf)  #: the next update instant of each run [s]
        self.C1, self.C2, self.tp = np.zeros(n_runs), np.zeros(n_runs), np.zeros(n_runs)

    def start(self, runs, t0: float, yT, vT, t_final) -> None:
        """New targets ``(yT, vT)`` at ``t_final`` for the runs ``runs``, planned from ``t0`` on."""
        self.active[runs] = True
        self.t0[runs], self.yT[runs], self.vT[runs], self.tf[runs] = t0, yT, vT, t_final
        self.t_next[runs] = t0

    def input(self, t: float, theta, omega) -> np.ndarray:
        """Every run's held input [V] over ``[t, t + ts)`` for the measured crank states (0 where a
        run has no target, or is past it)."""
        planning = self.active & (t < self.tf - _EPS)
        r = np.nonzero(planning & (t >= self.t_next - _EPS))[0]  # an update instant has come
        if r.size:
            dh = (self.tf[r] - self.t0[r]) / self.N
            due = updates_due(t, self.t0[r], dh, self.N)
            self.C1[r], self.C2[r] = coefficients(theta[r], omega[r], self.yT[r], self.vT[r], self.tf[r] - t,
                                                  self.a_model[r])
            self.tp[r] = t
            self.t_next[r] = np.where(due < self.N, self.t0[r] + due * dh, np.inf)
        u = held_input(self.C1, self.C2, self.a_model, t - self.tp, self.ts, self.hold)
        return np.where(planning, u, 0.0)


# ----- whole runs of the motor ---------------------------------------------------------------------
def _check_run(plant: Motor, x0, yT, vT, T) -> np.ndarray:
    """The checked initial state of a whole run (a LifterError naming the bad argument)."""
    require(isinstance(plant, Motor), "plant must be a lifter_lib.machine.motor.Motor")
    try:
        x = np.asarray(x0, dtype=float)
    except (TypeError, ValueError):
        x = np.full(1, np.nan)
    require(x.shape == (2,) and bool(np.all(np.isfinite(x))),
            f"x0 must be two finite numbers (angle, speed), got {x0!r}"[:200])
    require_finite("target angle yT", yT)
    require_finite("target speed vT", vT)
    _n_samples(require_positive("horizon T", T), plant.ts)
    return x


def _run(plant: Motor, x0, yT, vT, T, a_model, hold, **scheme) -> MotorRun:
    """Drive ``plant`` from ``x0`` for ``T`` with a :class:`Controller2`, one held sample at a time."""
    controller = Controller2(a_model=plant.a if a_model is None else a_model, ts=plant.ts, hold=hold, **scheme)
    n = _n_samples(T, plant.ts)
    Ad, Bd = plant.discrete
    x = np.empty((n + 1, 2))
    x[0] = x0
    u = np.empty(n)
    controller.start(0.0, x0, yT, vT, T)
    for k in range(n):
        u[k] = plant.saturate(controller.input(k * plant.ts, x[k]))
        x[k + 1] = Ad @ x[k] + Bd * u[k]
    return MotorRun(np.arange(n + 1) * plant.ts, x[:, 0], x[:, 1], u, np.asarray(controller.replans), (yT, vT, T))


def open_loop(plant: Motor, x0, yT, vT, T, *, a_model: float | None = None, hold: str = "mid") -> MotorRun:
    """The classical optimal control: the plan of Eq. 6 from ``x0`` over ``T``, never re-planned.

    Parameters
    ----------
    plant, x0 : Motor, array_like
        The true plant (the second Eq. 9), and its initial angle [rad] and speed [rad/s] (Eq. 3).
    yT, vT, T : float
        Terminal angle [rad] and speed [rad/s] (Eq. 4), and the horizon [s] (whole samples).
    a_model, hold : float, {"mid", "start"}, optional
        The gain of the model ``a / s^2`` (default: the plant's); the hold over a sample.

    Returns
    -------
    MotorRun

    Examples
    --------
    Fig. 7's plan from rest on the plant a/(s (s + 0.3)), never corrected, misses 5.3 pi by 3.5 rad/s:

    >>> run = open_loop(Motor(), (0.0, 0.0), 4 * 3.14, 5.3 * 3.14, 0.5)
    >>> len(run.replans), round(run.final_speed_error, 3)
    (1, -3.527)
    """
    return _run(plant, _check_run(plant, x0, yT, vT, T), yT, vT, T, a_model, hold, scheme="classical")


def constant_horizon(plant: Motor, x0, yT, vT, T, *, horizon: float | None = None, dh: float,
                     a_model: float | None = None, hold: str = "mid") -> MotorRun:
    """Conventional receding horizon (Fig. 5a): every ``dh`` (> ts, Section 3.1), re-plan to
    ``(yT, vT)`` over ``horizon`` (default ``T``); other arguments as for :func:`open_loop`."""
    x0 = _check_run(plant, x0, yT, vT, T)
    horizon = float(T) if horizon is None else require_finite("horizon", horizon)
    dh = _check_dh(dh, plant.ts)
    require(horizon >= dh, f"horizon = {horizon:g} s must be at least the update interval dh = {dh:g} s")
    return _run(plant, x0, yT, vT, T, a_model, hold, scheme="constant", dh=dh, horizon=horizon)


def shrinking_horizon(plant: Motor, x0, yT, vT, T, *, N: int, a_model: float | None = None,
                      hold: str = "mid") -> MotorRun:
    """The paper's receding horizon (Fig. 5b, Section 3.2): at each of ``N`` update instants
    ``i T/N`` Eq. 6 is solved again over the remaining horizon (``T/N`` > ts, Section 3.1)."""
    x0 = _check_run(plant, x0, yT, vT, T)
    N = _check_N(N)
    _check_dh(T / N, plant.ts)
    return _run(plant, x0, yT, vT, T, a_model, hold, N=N)


# ----- the scenarios of Section 3.3 ----------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """A Section 3.3 run: initial (Eq. 3) and terminal (Eq. 4) angle and speed in multiples of ``pi``
    (paper: 3.14, :data:`PRINTED_PI`), horizon ``T``, division number ``N``, sampling time ``ts``,
    and the true plant's pole ``alpha`` and gain ``a`` (second Eq. 9)."""

    name: str
    y0_pi: float
    v0_pi: float
    yT_pi: float = 4.0
    vT_pi: float = 5.3
    T: float = 0.5
    N: int = 10
    ts: float = 0.005
    alpha: float = 0.3
    a: float = 1.0
    pi: float = PRINTED_PI

    def __post_init__(self):
        require(isinstance(self.name, str), f"Scenario.name must be text, got {self.name!r}")
        require_positive("Scenario.pi", self.pi)
        for f in ("y0_pi", "v0_pi", "yT_pi", "vT_pi"):
            require(math.isfinite(require_finite(f"Scenario.{f}", getattr(self, f)) * self.pi),
                    f"Scenario.{f} = {getattr(self, f):g} times pi = {self.pi:g} is not a finite angle or speed")
        require_positive("Scenario.T", self.T)
        _n_samples(self.T, require_positive("Scenario.ts", self.ts))  # T first: a tiny T is a bad T, not a bad dh
        _check_dh(self.T / _check_N(self.N), self.ts)
        self.plant()  # validates a and alpha

    @property
    def x0(self) -> np.ndarray:
        """(y0, v0) [rad, rad/s] (Eq. 3)."""
        return np.array([self.y0_pi * self.pi, self.v0_pi * self.pi])

    @property
    def yT(self) -> float:
        """Terminal angle yT_pi * pi [rad] (Eq. 4)."""
        return self.yT_pi * self.pi

    @property
    def vT(self) -> float:
        """Terminal speed vT_pi * pi [rad/s] (Eq. 4)."""
        return self.vT_pi * self.pi

    def plant(self) -> Motor:
        """The true plant a/(s(s+alpha)) sampled at ts (second Eq. 9)."""
        return Motor(a=self.a, alpha=self.alpha, ts=self.ts)

    def with_(self, **changes) -> Scenario:
        """A copy with some fields changed (``N=10``, ``alpha=0.0``, ...), validated again."""
        unknown = sorted(set(changes) - set(self.__dataclass_fields__))
        require(not unknown, f"Scenario has no field {', '.join(unknown)}; fields are {', '.join(self.__dataclass_fields__)}")
        return replace(self, **changes)

    def open_loop(self, hold: str = "mid") -> MotorRun:
        """The classical optimal control of this scenario (:func:`open_loop`, Eq. 6)."""
        return open_loop(self.plant(), self.x0, self.yT, self.vT, self.T, a_model=self.a, hold=hold)

    def shrinking(self, N: int | None = None, hold: str = "mid") -> MotorRun:
        """The paper's RH control of this scenario (:func:`shrinking_horizon`; N: the scenario's)."""
        return shrinking_horizon(self.plant(), self.x0, self.yT, self.vT, self.T,
                                 N=self.N if N is None else N, a_model=self.a, hold=hold)

    def constant(self, horizon: float | None = None, hold: str = "mid") -> MotorRun:
        """The conventional RH control (:func:`constant_horizon`, Fig. 5a) with dh = T/N, plans of
        length ``horizon`` (default T)."""
        return constant_horizon(self.plant(), self.x0, self.yT, self.vT, self.T, horizon=horizon,
                                dh=self.T / self.N, a_model=self.a, hold=hold)


#: Fig. 6: one revolution from (2 pi, 5.3 pi) to (4 pi, 5.3 pi) in 0.5 s; dh = 50 ms, N = 10.
FIG6 = Scenario("Fig. 6", y0_pi=2.0, v0_pi=5.3, N=10)
#: Fig. 7: from rest (0, 0) to (4 pi, 5.3 pi) in 0.5 s; the paper compares N = 4 (this preset) and 10.
FIG7 = Scenario("Fig. 7", y0_pi=0.0, v0_pi=0.0, N=4)
