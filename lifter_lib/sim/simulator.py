"""The ball-and-plate hybrid simulator (Sections 2.2 and 5, Figs. 3-4 and 9-11).

Motor (Eq. 9 under a zero-order hold) and ball advance one sample at a time. Where the ball can
reach the plate, :func:`lifter_lib.ball.hits.next_hit` finds every hit of the exact flight (Eq. 1),
the impact law (Eq. 12/13) uses the *real* restitution and Controller 1 the *nominal* one.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field, fields

import numpy as np

from ..ball.flight import Ball, flight
from ..ball.hits import next_hit
from ..ball.impact import impact as _impact
from ..control.controller1 import (
    Controller1Params,
    Controller1State,
    Failure,
    HitImpossible,
    Measurement,
    _hit_targets,
    next_targets,
)
from ..control.min_energy import HOLDS
from ..control.rhc import Controller2
from ..errors import (
    LifterError,
    require,
    require_choice,
    require_finite,
    require_int,
    require_positive,
)
from ..machine.linkage import Linkage, plate_height, plate_motion, plate_state
from ..machine.motor import Motor, propagate_crank
from .stages import LostReason, _apply_hit, _hit_outcome, _sense_hit, plate_at

#: Section 5's desired heights: Hr = 0.25 m for t <= 8 s, 0.4 m after.
SECTION5_HR = ((0.0, 0.25), (8.0, 0.4))
#: The longest run [s] a setup (and the command line) accepts: about a minute of computing.
MAX_DURATION = 600.0
#: The statuses of a run: two hits or more, none, one, at rest on the plate (open control), lost.
STATUSES = ("lifting", "not hit", "hit once", "resting", "lost")


@dataclass(frozen=True)
class LiftingSetup:
    """Everything one simulated run needs; defaults are Section 5's conditions (Fig. 11).

    Parameters
    ----------
    duration : float
        [s], at most :data:`MAX_DURATION`.
    controller, crank_speed : {"controller1", "open"}, float
        Controller 1 (Section 4) or open control (Section 2.2) at ``crank_speed`` [rad/s].
    c1, hr : Controller1Params, tuple
        Controller 1's parameters, and ``((t_from, Hr), ...)``: Hr applies for t > t_from.
    e_real, mass_ratio_real : float
        The real restitution (Section 5: nominal 0.65 - 0.02) and m/M of the real impact (0: the
        stiff drive of Eq. 13; Eq. 12 otherwise).
    ball, release_height : Ball, float
        The ball (drag off, as the paper), released at rest [m above the plate's lowest point].
    motor : Motor
        The plant a/(s(s+alpha)), alpha 0.3, ts 5 ms.
    a_model, N, hold, after_final : float | None, int, str, str
        Controller 2's gain a (None = the plant's), division number, hold over a sample
        (:func:`~lifter_lib.control.min_energy.held_input`), and "hold-speed": coast after its target.
    plate_start, theta0 : {"bottom", "Ypref"}, float | None
        Where the plate rests before the release, or the initial crank angle [rad].
    mic_rate, mic_jitter, pot_noise, seed : float | None, float, float, int
        The microphone's sample rate [Hz] (None: exact times) and timing jitter [s], the
        potentiometer's noise [m] (standard deviations), and their seed.
    ceiling, xtol : float
        The run is lost if an apex exceeds ``ceiling`` [m]; the collision-time tolerance [s] (<= 1e-6).
    """

    duration: float = 16.0
    controller: str = "controller1"
    c1: Controller1Params = field(default_factory=Controller1Params)
    hr: tuple = SECTION5_HR
    e_real: float = 0.63
    mass_ratio_real: float = 0.0
    ball: Ball = field(default_factory=Ball)
    release_height: float = 0.65
    motor: Motor = field(default_factory=Motor)
    a_model: float | None = None
    N: int = 4
    hold: str = "mid"
    after_final: str = "hold-speed"
    plate_start: str = "bottom"
    crank_speed: float = 0.0
    theta0: float | None = None
    mic_rate: float | None = None
    mic_jitter: float = 0.0
    pot_noise: float = 0.0
    seed: int = 0
    ceiling: float = 5.0
    xtol: float = 1e-13

    def __post_init__(self):
        for name, cls in (("c1", Controller1Params), ("ball", Ball), ("motor", Motor)):
            require(isinstance(getattr(self, name), cls), f"{name} must be a {cls.__name__}")
        for name, choices in (("controller", ("controller1", "open")), ("plate_start", ("bottom", "Ypref")),
                              ("hold", HOLDS), ("after_final", ("hold-speed",))):
            require_choice(name, getattr(self, name), choices)
        ts, ceiling = self.motor.ts, require_positive("ceiling", self.ceiling)
        d = require_positive("duration", self.duration)
        require(d <= MAX_DURATION, f"duration must be at most {MAX_DURATION:g} s, got {d:g}")
        require(d >= ts, f"duration = {d:g} s is shorter than one sample (ts = {ts:g} s)")
        hr = self._checked_hr()
        e = require_finite("e_real", self.e_real)
        require(0.0 <= e <= 1.0, f"real restitution e_real must be in [0, 1], got {e}")
        rh = require_finite("release_height", self.release_height)
        require(0.0 < rh < ceiling, f"release_height must be in (0, {ceiling:g}) m, got {rh:g}")
        w = require_finite("crank_speed", self.crank_speed)
        require(abs(w) * ts <= math.pi, f"crank_speed = {w:g} rad/s turns the crank more than half a revolution "
                                        f"per sample (ts = {ts:g} s): at most {math.pi / ts:.4g} rad/s")
        for name in ("mass_ratio_real", "mic_jitter", "pot_noise"):
            require(require_finite(name, getattr(self, name)) >= 0, f"{name} must be >= 0, got {getattr(self, name)}")
        for name in ("a_model", "mic_rate"):
            if getattr(self, name) is not None:
                require_positive(name, getattr(self, name))
        if self.theta0 is not None:
            require_finite("theta0", self.theta0)
        x = require_positive("xtol", self.xtol)
        require(x <= 1e-6, f"xtol must be <= 1e-6 s (the simulator promises 1 us), got {x:g}")
        checked = {"duration": d, "hr": hr, "e_real": e, "N": require_int("N", self.N, lo=1),
                   "seed": require_int("seed", self.seed, lo=0)}
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    def _checked_hr(self) -> tuple:
        """``hr`` as checked (time, height) pairs: from t = 0, increasing, above Y_pref, below the ceiling."""
        try:
            hr = tuple((require_finite("hr switch time", t), require_finite("Hr", h)) for t, h in self.hr)
        except LifterError:  # a pair whose time or height is not a finite number
            raise
        except (TypeError, ValueError):
            raise LifterError(f"hr must be a sequence of (time, height) pairs, got {self.hr!r}"[:200]) from None
        require(len(hr) >= 1 and hr[0][0] == 0.0, "hr must start with a (0.0, Hr) pair")
        require(all(b[0] > a[0] for a, b in zip(hr, hr[1:], strict=False)), "hr switch times must increase")
        for _, h in hr:
            require(h > self.c1.Ypref, f"Hr = {h:g} m must be above the hit height Y_pref = {self.c1.Ypref:.4g} m")
            require(h < self.ceiling, f"Hr = {h:g} m must be below the ceiling {self.ceiling:g} m")
        return hr

    @property
    def linkage(self) -> Linkage:
        """The slider-crank (Eq. 1), Controller 1's (``c1.linkage``)."""
        return self.c1.linkage

    @property
    def theta_start(self) -> float:
        """The crank angle at t = 0 [rad]: ``theta0``, else where ``plate_start`` puts the plate."""
        if self.theta0 is not None:
            return float(self.theta0)
        lk = self.linkage
        return lk.theta_bottom if self.plate_start == "bottom" else float(lk.theta_from_displacement(self.c1.Ypref))

    def hr_at(self, t):
        """The desired height in force at time ``t`` [m] (the last switch strictly before ``t``).

        Parameters
        ----------
        t : float or ndarray
            Time(s) [s].

        Returns
        -------
        float or ndarray
        """
        switches = [t_from for t_from, _ in self.hr[1:]]
        if isinstance(t, np.ndarray):
            return np.array([h for _, h in self.hr])[np.searchsorted(switches, t, side="left")]
        return self.hr[bisect.bisect_left(switches, t)][1]


@dataclass(frozen=True)
class Collisions:
    """The collision table, one entry per hit [s, m, m/s]: Controller 1's columns (prediction, Hr and
    targets) are NaN for open control, ``actual_next_time`` for the last hit."""

    time: np.ndarray
    measured_time: np.ndarray
    hit_height: np.ndarray
    plate_speed: np.ndarray
    ball_speed_before: np.ndarray
    ball_speed_after: np.ndarray
    predicted_next_time: np.ndarray
    actual_next_time: np.ndarray
    apex: np.ndarray
    apex_time: np.ndarray
    Hr: np.ndarray
    Y_ref: np.ndarray
    V_ref: np.ndarray

    def __len__(self) -> int:
        return len(self.time)

    def rows(self) -> list[dict]:
        """The table as one dict per hit (NaN becomes None, for JSON)."""
        cols = {n: getattr(self, n).tolist() for n in _COLUMNS}
        return [{n: (None if math.isnan(c[i]) else c[i]) for n, c in cols.items()} for i in range(len(self))]


_COLUMNS = tuple(f.name for f in fields(Collisions))


@dataclass(frozen=True)
class SimResult:
    """A simulated run: sampled time series, the collision table and the status.

    Attributes
    ----------
    t : np.ndarray
        Sample instants [s].
    ball_height, plate_height : np.ndarray
        [m above the plate's lowest point].
    crank_angle, crank_speed, u : np.ndarray
        Cumulative [rad], [rad/s], and the motor input held from each instant [V].
    collisions, status, setup : Collisions, str, LiftingSetup
        The collision table, one of :data:`STATUSES`, and the setup that was run.
    lost_time, lost_reason, lost_code : float | None, str, LostReason
        When the run was lost [s] (None if it was not), and why.
    """

    t: np.ndarray
    ball_height: np.ndarray
    plate_height: np.ndarray
    crank_angle: np.ndarray
    crank_speed: np.ndarray
    u: np.ndarray
    collisions: Collisions
    status: str
    lost_time: float | None
    lost_reason: str
    setup: LiftingSetup
    lost_code: LostReason = LostReason.NONE

    def describe(self) -> str:
        """What happened, in words: the status, and for a run that is not lifting, why.

        Returns
        -------
        str
        """
        d, c = self.setup.duration, self.collisions
        if self.status == "lost":
            return f"lost at {self.lost_time:.3f} s ({self.lost_reason})"
        if self.status == "not hit":
            return f"not hit: the ball never met the plate in the {d:g} s simulated"
        if self.status == "hit once":
            return f"hit once: one hit at {c.time[0]:.3f} s and no second one in the {d:g} s simulated"
        return self.status

    def ball_at(self, t) -> np.ndarray:
        """The ball's exact height at any times ``t`` >= 0 (from the collision table's flights).

        Parameters
        ----------
        t : float or array_like
            Times [s].

        Returns
        -------
        ndarray
            Heights [m above the plate's lowest point], one per time.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        require(bool(np.all(t >= 0)), "time t must be >= 0 (the ball is released at t = 0)")
        c = self.collisions
        segments = list(zip(np.concatenate([[0.0], c.time]), np.concatenate([[self.setup.release_height], c.hit_height]),
                            np.concatenate([[0.0], c.ball_speed_after]), strict=True))
        return _heights(t, segments, self.setup.ball)

    def as_dict(self) -> dict:
        """JSON-ready summary: status, loss, duration and the collision table (:meth:`Collisions.rows`).

        Returns
        -------
        dict
        """
        return {"status": self.status, "lost_time": self.lost_time, "lost_reason": self.lost_reason,
                "duration": self.setup.duration, "n_collisions": len(self.collisions),
                "collisions": self.collisions.rows()}


def _heights(t, segments, ball) -> np.ndarray:
    """The ball's height at the instants ``t`` from its list of free flights (start, height, speed)."""
    starts, h0, v0 = np.array(segments, dtype=float).T
    i = np.searchsorted(starts, t, side="right") - 1
    return ball.flight(h0[i], v0[i], t - starts[i])[0]


def _student_part(name: str, fn, n: int | None):
    """``fn``, a part of the user's, made to raise a LifterError naming the part if it fails and (``n``
    given) to return ``n`` finite floats (one for ``n = 1``). None stays None."""
    if fn is None:
        return None

    def part(*args, **kwargs):
        try:
            out = fn(*args, **kwargs)
        except (LifterError, StopIteration):  # a refusal of its own, or a Controller 2 that is done
            raise
        except Exception as exc:  # noqa: BLE001 - the user's code may fail in any way
            raise LifterError(f"{name} raised {type(exc).__name__}: {exc}"[:200]) from None
        if n is None:
            return out
        try:
            vals = [float(out)] if n == 1 else [float(x) for x in out]
        except (TypeError, ValueError, OverflowError):  # (an int too large for a float)
            vals = []
        if len(vals) != n or not all(math.isfinite(x) for x in vals):
            what = repr(out) if len(vals) == n else _what(out)
            message = f"{name} returned {what}"[:80] + f" for the arguments {args!r}"[:100]
            raise LifterError(f"{message}; it must return {'a number' if n == 1 else f'{n} numbers'}")
        return vals[0] if n == 1 else tuple(vals)

    return part


# ----- the simulation -------------------------------------------------------------------------
class _Run:
    """One run of :func:`simulate`: the state that changes, and the steps applied to it."""

    def __init__(self, s: LiftingSetup, controller1, flight, impact, hit_finder, controller2=None, plate=None):
        self.s, self.ball = s, s.ball
        lk, motor = s.linkage, s.motor
        self.dims, self.y_min, self.top = lk.dims, lk.y_min, lk.stroke + 1e-9
        self.ts, self.a, self.alpha, self.u_max = motor.ts, motor.a, motor.alpha, motor.u_max
        Ad, Bd = motor.discrete
        self.A01, self.A11, self.B0, self.B1 = (float(v) for v in (Ad[0, 1], Ad[1, 1], *Bd))  # Ad = [[1, A01], [0, A11]]
        self.g = s.ball.g
        self.rng = np.random.default_rng(s.seed) if s.mic_jitter > 0 or s.pot_noise > 0 else None
        self.open_control = s.controller == "open"
        self.controller1 = next_targets if controller1 is None else controller1
        self.own_flight, self.hit_finder = _student_part("flight", flight, 2), _student_part("next_hit", hit_finder, None)
        self.impact = _impact if impact is None else _student_part("impact", impact, 1)
        self.th, self.om = s.theta_start, (float(s.crank_speed) if self.open_control else 0.0)
        self.u_open = self.alpha * self.om / self.a
        self.ctrl2 = Controller2(N=s.N, a_model=float(s.a_model or self.a), ts=self.ts, hold=s.hold)
        self.own_ctrl2 = _student_part("controller2", controller2, None)
        self.own_plate, self.raw_plate = _student_part("plate", plate, 2), plate
        self.bound = plate is flight is hit_finder is None and not s.ball.drag  # the library's own parts
        self.slope_max = lk.L1 / math.sqrt(1.0 - ((lk.L + lk.L1) / lk.L2) ** 2)  # >= |dY/dtheta| (Eq. 1, |c| <= (L+L1)/L2)
        self.gen = self.c2_target = None  # a controller2 of the user's: its generator, its next target
        at_release = Controller1State.at_release(0.0, float(s.release_height))  # kept as its fields
        self.c1state = tuple(getattr(at_release, name) for name in _STATE_FIELDS)
        self.rows, self.segments = [], []  # the collision table (rows of _COLUMNS); every flight's (start, height, speed)
        self.rest_from = []  # times at which the ball came to rest on the plate (open control)
        self.code, self.lost_time, self.lost_text = LostReason.NONE, None, ""
        self.stuck = self.lifted = self.new_plan = False
        self.t_last_hit, self.t_checked = -1.0, -math.inf
        y0 = self._plate(0.0, 0.0, 0.0)[0]
        if s.release_height <= y0:
            raise LifterError(f"release height {s.release_height:g} m is not above the plate ({y0:.4g} m)")
        self._fly(0.0, float(s.release_height), 0.0)

    def _fly(self, t: float, h: float, v: float) -> None:
        """A free flight starts at ``t``; it is above the stroke from ``t_up`` to ``t_down`` (out of reach)."""
        self.tb, self.hb, self.vb = t, h, v
        up, down = self.ball.above(h, v, self.top)
        self.t_up, self.t_down = t + up, t + down
        self.segments.append((t, h, v))

    def _ball(self, t: float):
        """The ball's height and speed at ``t`` in the current flight."""
        if self.own_flight is not None:
            return self.own_flight(self.hb, self.vb, t - self.tb)  # floats (_student_part)
        if self.ball.drag:
            return self.ball.state(self.hb, self.vb, t - self.tb)
        return flight(self.hb, self.vb, t - self.tb, self.ball.g)

    def _plate(self, t0: float, u: float, t: float):
        """The plate's displacement and speed at ``t`` in the sample that started at ``t0``."""
        if self.own_plate is not None:
            return self.own_plate(*propagate_crank(self.th, self.om, u, t - t0, self.a, self.alpha))
        return plate_at(self.th, self.om, u, t - t0, self.a, self.alpha, self.dims, self.y_min)

    def _gap(self, t0: float, u: float):
        """The gap ball - plate and its rate in the sample from ``t0`` (the current flight)."""
        if self.own_plate is None and self.own_flight is None and not self.ball.drag:  # the fast path
            th, om, a, alpha, dims, y_min = self.th, self.om, self.a, self.alpha, self.dims, self.y_min
            tb, hb, vb, g = self.tb, self.hb, self.vb, self.ball.g

            def gap(t):
                h, v = flight(hb, vb, t - tb, g)
                y, w = plate_at(th, om, u, t - t0, a, alpha, dims, y_min)
                return h - y, v - w
            return gap

        def gap(t):
            h, v = self._ball(t)
            y, w = self._plate(t0, u, t)
            return h - y, v - w
        return gap

    def _lose(self, t: float, code: LostReason, text: str = "") -> None:
        """End the run at ``t`` for the reason ``code`` (``text``: its message, default the code's)."""
        self.code, self.lost_time, self.lost_text = code, float(t), text or code.message

    def _inputs(self, k: int, th: float, om: float, n_left: int) -> list:
        """The held inputs from sample ``k`` to Controller 2's next update (open control: all)."""
        if self.open_control:
            inputs = [self.u_open] * n_left
        elif self.own_ctrl2 is None:
            inputs = self.ctrl2.inputs(k, n_left, (th, om))
        else:
            inputs = [self._own_input(th, om)]
        m = self.u_max
        return inputs if m is None else [max(-m, min(m, u)) for u in inputs]

    def _own_input(self, th: float, om: float) -> float:
        """One sample's input from the user's Controller 2 (the protocol of :func:`simulate`)."""
        x, first = np.array([th, om]), self.c2_target is not None
        if first:  # Controller 1 has just set a target: a new generator
            t0, yT, vT, tf = self.c2_target
            s, self.c2_target = self.s, None
            gen = self.own_ctrl2(t0, x.copy(), yT, vT, tf, N=s.N, a_model=float(s.a_model or self.a), ts=self.ts)
            if not (hasattr(gen, "send") and hasattr(gen, "__next__")):
                raise LifterError(f"controller2 returned {_what(gen)}; it must be a generator (a function with "
                                  "`x = yield u` inside) that yields one input per sample")
            if self.gen is not None:
                self.gen.close()
            self.gen, self.send = gen, _student_part("controller2", gen.send, None)
        if self.gen is None:
            return 0.0
        try:
            u = self.send(None if first else x)  # send(None) starts a generator, as next() does
        except StopIteration:  # the controller is done: 0 V until the next target
            self.gen = None
            return 0.0
        try:
            value = float(u)
        except (TypeError, ValueError, OverflowError):
            value = math.nan
        if not math.isfinite(value):
            raise LifterError(f"controller2 yielded {_what(u)} at t = {self._k * self.ts:.4f} s; it must yield "
                              "one finite number, the input [V] for the sample")
        return value

    def run(self) -> SimResult:
        """Every sample: the held input, the motor step, and the hits where the ball can be hit."""
        ts, n = self.ts, int(round(self.s.duration / self.ts))
        self.times = np.arange(n) * ts  # the sample instants
        A01, A11, B0, B1 = self.A01, self.A11, self.B0, self.B1
        TH, OM, U = [], [], []
        add_th, add_om, th, om, k = TH.append, OM.append, self.th, self.om, 0
        while k < n and not self.code:
            self._k = k
            inputs = self._inputs(k, th, om, n - k)
            if self.bound and self.t_last_hit >= (k - 1) * ts:  # a hit in the sample before
                self._rising(k, om, inputs)
            j, m = 0, len(inputs)
            while j < m and not (self.code or self.new_plan):
                i = self._above(k + j, k + m) - k  # before it, the ball is above the stroke: the motor's step only
                for u in inputs[j:i]:
                    add_th(th)
                    add_om(om)
                    th, om = th + A01 * om + B0 * u, A11 * om + B1 * u
                j = i + 1
                if i < m:  # the ball can be hit (Controller 1 may set targets: a new plan from the next sample)
                    u, t0 = inputs[i], (k + i) * ts
                    add_th(th)
                    add_om(om)
                    self.th, self.om = th, om
                    self._sample(t0, t0 + ts, u)
                    th, om = th + A01 * om + B0 * u, A11 * om + B1 * u
            U.extend(inputs[: len(TH) - len(U)])
            k, self.new_plan = len(TH), False
        TH, OM, U = (np.fromiter(x, float, len(x)) for x in (TH, OM, U))
        return self._result(self.times[: len(TH)], TH, OM, U)

    def _above(self, i: int, i_end: int) -> int:
        """The first sample from ``i`` (or ``i_end``) the ball is not above the stroke all along, or rests in."""
        ts, t_down = self.ts, self.t_down
        if self.stuck or not self.t_up < i * ts:
            return i
        i = max(i, min(i_end, int(t_down / ts) - 2))  # those before are above it (by a whole sample)
        while i < i_end and i * ts + ts < t_down:
            i += 1
        return i

    def _rising(self, k: int, om: float, inputs: list) -> None:
        """After a hit, no hit until the ball is above the stroke (``t_up``) if it stays above a line from the
        hit point at slope_max |omega| (|omega| grows by at most B1 |u| a sample): ball minus line is concave
        and 0 at the hit, so above 0 up to its second zero. ``_above`` then skips to ``t_down``."""
        ts, tb = self.ts, self.tb
        n = math.ceil((self.t_up - k * ts) / ts) if math.isfinite(self.t_up) else 0  # samples until t_up
        if self.t_last_hit != tb or not 0 < n <= len(inputs):
            return
        w = self.slope_max * (max(abs(self.om), abs(om)) + n * self.B1 * max(map(abs, inputs[:n])))
        if 2.0 * (self.vb - w) / self.g > self.t_up - tb:
            self.t_up = tb  # out of reach from the hit on

    def _sample(self, t0: float, te: float, u: float) -> None:
        """Every hit in the sample ``[t0, te]``, in order."""
        lo = max(t0, self.t_last_hit + 1e-9)
        if self.stuck:
            lo = self._ride(t0, te, u, lo)
            if lo is None:
                return
        hits = 0
        while lo < te - 1e-12:
            if self.bound and self._clear(t0, te, u, lo):
                return
            gap = self._gap(t0, u)
            tc = next_hit(gap, lo, te, self.s.xtol) if self.hit_finder is None else self._own_hit(gap, lo, te)
            if tc is None:
                return
            if tc == lo:  # the ball is not above the plate where the search starts
                if self.lifted and lo - self.t_last_hit < 1e-8:
                    self.stuck = True  # the plate caught up at once: the ball never left it
                    self.rest_from.append(lo)
                else:
                    self._lose(lo, LostReason.FELL)
                return
            hits += 1
            self._hit(t0, te, u, tc, hits)
            if self.code or self.stuck:
                return
            lo = tc + 1e-9

    def _clear(self, t0: float, te: float, u: float, lo: float) -> bool:
        """No hit in ``[lo, te]``: the ball (concave) is above a line the plate stays under at both ends, the
        line from where the flight left the plate (or the first sample checked in a row) at slope_max |omega|."""
        om, tb, hb, vb = self.om, self.tb, self.hb, self.vb
        w = self.slope_max * max(abs(om), abs(self.A11 * om + self.B1 * u))
        if self.t_last_hit >= t0:
            self.line = tb, hb
        elif t0 - self.t_checked < 0.5 * self.ts:  # the sample after the last one checked
            w = max(w, self.w_line)
        else:
            self.line = t0, plate_height(self.th, *self.dims) - self.y_min
        self.t_checked, self.w_line, (t_ref, y_ref) = te, w, self.line
        g = self.g
        low = min(flight(hb, vb, lo - tb, g)[0] - w * (lo - t_ref), flight(hb, vb, te - tb, g)[0] - w * (te - t_ref))
        return low - y_ref > 1e-12

    def _own_hit(self, gap, lo: float, te: float):
        """A hit finder of the user's (``next_hit`` without ``xtol``), its answer checked."""
        tc = self.hit_finder(gap, lo, te)
        if tc is not None and not (isinstance(tc, (int, float, np.floating)) and lo <= tc <= te):
            raise LifterError(f"next_hit returned {tc!r}; it must be None or a time in the interval [{lo!r}, {te!r}]")
        return None if tc is None else float(tc)

    def _ride(self, t0: float, te: float, u: float, lo: float):
        """A ball at rest on the plate rides it until the plate decelerates faster than gravity."""
        from scipy.optimize import brentq  # not at the top: it takes 0.45 s to import

        def lift(t):
            thx, omx = propagate_crank(self.th, self.om, u, t - t0, self.a, self.alpha)
            return plate_motion(thx, omx, self.a * u - self.alpha * omx, *self.dims)[2] + self.ball.g

        if lift(te) > 0.0:
            return None
        tl = lo if lift(lo) <= 0.0 else brentq(lift, lo, te, xtol=self.s.xtol)
        self._fly(tl, *self._plate(t0, u, tl))
        self.stuck, self.lifted, self.t_last_hit = False, True, tl
        return tl + 1e-9

    def _hit(self, t0: float, te: float, u: float, tc: float, hits: int) -> None:
        """Apply the hit at ``tc`` (impact, sensors, outcome), then Controller 1."""
        s = self.s
        thc, omc = propagate_crank(self.th, self.om, u, tc - t0, self.a, self.alpha)
        if self.own_plate is None:
            yc, vpl = plate_state(thc, omc, *self.dims)
            yc -= self.y_min
        else:
            yc, vpl = self.own_plate(thc, omc)
        vin = self._ball(tc)[1]
        vout, apex, t_apex = _apply_hit(vpl, vin, yc, s.e_real, s.mass_ratio_real, self.ball, self.impact)
        if not math.isfinite(vout):
            raise LifterError(f"impact returned {vout!r} for a plate at {vpl:.4g} m/s and a ball at {vin:.4g} m/s")
        jitter = float(self.rng.normal(0.0, s.mic_jitter)) if s.mic_jitter > 0 else 0.0
        pot = float(self.rng.normal(0.0, s.pot_noise)) if s.pot_noise > 0 else 0.0
        tm, ym = _sense_hit(tc, yc, s.mic_rate, jitter, pot)
        self._fly(tc, yc, vout)
        self.t_last_hit, self.lifted = tc, False
        if self.rows:
            self.rows[-1][7] = tc  # the previous hit's actual_next_time
        Hr = math.nan if self.open_control else s.hr_at(tm)
        pred = yref = vref = math.nan
        outcome = _hit_outcome(vout, vpl, apex, hits, s.ceiling)
        if outcome == LostReason.RESTING and self.open_control:
            self.stuck = True  # chattering has ended: the ball rests on the plate
            self.rest_from.append(tc)
        elif outcome == LostReason.CEILING:
            self._lose(tc, outcome, f"the ball was thrown above the {s.ceiling:g} m ceiling")
        elif outcome:
            self._lose(tc, outcome)
        elif not self.open_control:
            pred, yref, vref = self._controller1(tc, te, (tm, ym, vpl, thc, omc, Hr))
        self.rows.append([tc, tm, yc, vpl, vin, vout, pred, math.nan, apex, tc + t_apex, Hr, yref, vref])

    def _controller1(self, tc: float, te: float, meas: tuple):
        """Controller 1's targets from the Measurement's fields ``meas`` start Controller 2's next plan (from
        the next sample). The library's own runs on floats, without the records."""
        nan3, own = (math.nan, math.nan, math.nan), self.controller1 is not next_targets
        if own:  # the user's gets the records (a record it cannot take is an error, not a refusal)
            state, meas = Controller1State(*self.c1state), Measurement(*meas)
        try:
            out = self.controller1(state, meas, self.s.c1) if own else _hit_targets(*self.c1state, *meas, self.s.c1)
        except HitImpossible as exc:
            self._lose(tc, LostReason.NO_ROOT if exc.failure == Failure.NO_ROOT else LostReason.NOT_AFTER, str(exc))
            return nan3
        except LifterError as exc:
            self._lose(tc, LostReason.BAD_TARGETS, f"Controller 1 refused the hit: {exc}")
            return nan3
        except Exception as exc:  # noqa: BLE001 - a user's Controller 1 failed: an error, not a refusal
            if not own:
                raise
            raise LifterError(f"controller1 raised {type(exc).__name__}: {exc}"[:200]) from None
        if own:
            tg, state = _targets_of(out)
            out = {name: float(getattr(tg, name)) for name in _TARGET_FIELDS}
            if not all(map(math.isfinite, out.values())):
                self._lose(tc, LostReason.BAD_TARGETS)
                return nan3
            out.update(k=state.k, t_last=state.t_last, y_last=state.y_last, sum_eT=state.sum_eT, sum_ey=state.sum_ey)
        self.c1state = out["k"], out["t_last"], out["y_last"], out["sum_eT"], out["sum_ey"]
        if out["t_hit"] <= te + self.ts:
            self._lose(tc, LostReason.EARLY)
        elif self.own_ctrl2 is None:
            self.ctrl2.start(te, (self.th, self.om), out["M_ref"], out["Vm_ref"], out["t_hit"])
        else:  # the generator starts at the next sample, from the state measured there
            self.c2_target = (te, out["M_ref"], out["Vm_ref"], out["t_hit"])
        self.new_plan = True  # (a lost run ends all the same)
        return out["t_hit"], out["Y_ref"], out["V_ref"]

    def _own_plate_trace(self, TH: np.ndarray) -> np.ndarray:
        """The user's plate height at every sample: one call on the whole array when their function
        takes arrays (plain numpy), else one checked call per sample."""
        try:
            with np.errstate(all="ignore"):
                y = np.asarray(self.raw_plate(TH, np.zeros_like(TH))[0], dtype=float)
            if y.shape == TH.shape and np.all(np.isfinite(y)):
                return y
        except Exception:  # a function written for one number at a time
            pass
        return np.array([self.own_plate(th, 0.0)[0] for th in TH])

    def _result(self, t, TH, OM, U) -> SimResult:
        table = np.array(self.rows, dtype=float).reshape(-1, len(_COLUMNS))
        colls = Collisions(*table.T.copy())
        plate = plate_height(TH, *self.dims) - self.y_min if self.own_plate is None else self._own_plate_trace(TH)
        ball = _heights(t, self.segments, self.ball)
        for t_rest in self.rest_from:  # a resting ball rides the plate until its next flight
            nxt = [seg[0] for seg in self.segments if seg[0] > t_rest]
            ride = (t >= t_rest) & (t < (nxt[0] if nxt else np.inf))
            ball[ride] = plate[ride]
        status = ("lost" if self.code else "resting" if self.open_control and self.stuck
                  else ("not hit", "hit once", "lifting")[min(len(colls), 2)])
        return SimResult(t, ball, plate, TH, OM, U, colls, status, self.lost_time, self.lost_text, self.s, self.code)


_TARGET_FIELDS = ("t_hit", "Y_ref", "V_ref", "M_ref", "Vm_ref")
_STATE_FIELDS = tuple(f.name for f in fields(Controller1State))


def _what(value) -> str:
    """A few words on what a part returned: ``None``, ``a list of 3 items``, ``a str``."""
    if value is None:
        return "None"
    if isinstance(value, (list, tuple)):
        return f"a {type(value).__name__} of {len(value)} item{'s' * (len(value) != 1)}"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    return repr(value)[:60] if isinstance(value, (int, float, np.number)) else f"a {type(value).__name__}"


def _targets_of(out):
    """A Controller 1's answer as (targets, state), or a LifterError saying what is wrong with it."""
    if not (isinstance(out, tuple) and len(out) == 2):
        raise LifterError(f"controller1 must return (targets, new_state) like next_targets, got {out!r}"[:200])
    tg, state = out
    for name in _TARGET_FIELDS:
        v = getattr(tg, name, None)
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise LifterError(f"controller1's targets need a number {name} (as lifter_lib.control.Targets), "
                              f"got {type(tg).__name__}")
    if not isinstance(state, Controller1State):
        raise LifterError(f"controller1 must return a Controller1State as its new state, got {type(state).__name__}")
    return tg, state


def simulate(setup: LiftingSetup | None = None, *, controller1=None, controller2=None, plate=None, flight=None,
             impact=None, next_hit=None) -> SimResult:
    """Simulate one run of the ball-lifting machine (Sections 2.2, 4 and 5; module docstring).

    Parameters
    ----------
    setup : LiftingSetup, optional
        The run (default: Section 5's, Fig. 11).
    controller1 : callable, optional
        ``controller1(state, measurement, params) -> (targets, new_state)``, the signature of
        :func:`lifter_lib.control.controller1.next_targets` (the default).
    controller2 : callable, optional
        A generator function ``controller2(t0, x0, yT, vT, t_final, N=..., a_model=..., ts=...)``,
        started at the sample after each hit from the crank's state ``x0`` towards Controller 1's
        targets; it yields each sample's input [V] and receives the next state (``x = yield u``).
    plate : callable, optional
        Eq. 1: ``plate(theta, omega) -> (Y, V)`` above the stroke's lowest point [m, m/s].
    flight : callable, optional
        The drag-free flight ``flight(h0, v0, t) -> (h, v)`` (:func:`lifter_lib.ball.flight`).
    impact : callable, optional
        The impact law ``impact(v_plate, v_ball, e, mass_ratio) -> v_out`` (Eq. 12/13).
    next_hit : callable, optional
        The hit finder ``next_hit(gap, t0, t1) -> t or None`` (:func:`lifter_lib.ball.hits.next_hit`).

    Returns
    -------
    SimResult
        The sampled series, the collision table and the status (:data:`STATUSES`).

    Raises
    ------
    LifterError
        A part that is not a function or returns what the loop cannot use, or ``flight`` with air
        drag; the message names the part.

    Examples
    --------
    >>> r = simulate(LiftingSetup(duration=2.0))
    >>> r.status, len(r.collisions), round(float(r.collisions.time[0]), 4)
    ('lifting', 4, 0.364)
    >>> simulate(LiftingSetup(duration=0.3)).describe()
    'not hit: the ball never met the plate in the 0.3 s simulated'
    """
    s = LiftingSetup() if setup is None else setup
    require(isinstance(s, LiftingSetup), "simulate() takes a LiftingSetup")
    for name, fn in (("controller1", controller1), ("controller2", controller2), ("plate", plate), ("flight", flight),
                     ("impact", impact), ("next_hit", next_hit)):
        require(fn is None or callable(fn), f"{name} must be a function, got {type(fn).__name__}")
    require(flight is None or not s.ball.drag, "a flight of your own is drag-free: use Ball(drag=False)")
    return _Run(s, controller1, flight, impact, next_hit, controller2, plate).run()
