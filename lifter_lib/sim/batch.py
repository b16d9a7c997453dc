"""Many closed-loop runs at once (beyond the paper): the steps of :func:`~lifter_lib.sim.simulate`
on arrays over runs, without open control, air drag or parts of the user's; it adds ``input_delay``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from ..ball.flight import flight
from ..ball.hits import next_hits
from ..ball.impact import impact
from ..control.controller1 import Failure
from ..control.controller1 import step as controller1_step
from ..control.rhc import Controller2Bank
from ..errors import LifterError, require, require_int
from ..machine.linkage import plate_state
from ..machine.motor import propagate_crank
from .simulator import _COLUMNS, Collisions, LiftingSetup, _student_part
from .stages import LostReason, _apply_hit, _hit_outcome, _sense_hit, plate_at

#: The fields of LiftingSetup, of its Controller1Params and of its Motor that may differ between runs
PER_RUN = ("e_real", "mass_ratio_real", "release_height", "theta0", "a_model", "mic_jitter", "pot_noise", "seed")
PER_RUN_C1 = ("e", "Kp", "Ki", "Kpy", "Kiy", "gain_units")
PER_RUN_MOTOR = ("a", "alpha", "u_max")


@dataclass(frozen=True)
class BatchResult:
    """Collision tables and status of every run of a batch (arrays over runs first)."""

    columns: dict
    n_hits: np.ndarray
    lost: np.ndarray
    lost_time: np.ndarray
    lost_code: np.ndarray

    def collisions(self, i: int) -> Collisions:
        """Run ``i``'s collision table, in the scalar simulator's form."""
        n = int(self.n_hits[i])
        return Collisions(**{k: self.columns[k][i, :n].copy() for k in _COLUMNS})

    def lost_reason(self, i: int) -> str:
        """Why run ``i`` was lost, in words ("" if it was not)."""
        return LostReason(int(self.lost_code[i])).message

    def steady_apex(self, t_from: float, t_to: float) -> np.ndarray:
        """Mean apex [m] of the flights whose apex lies in [t_from, t_to] [s], per run (NaN if none or lost)."""
        ap, at = self.columns["apex"], self.columns["apex_time"]
        m = (at >= t_from) & (at <= t_to)
        with np.errstate(invalid="ignore"):  # no apex in the window: 0 / 0
            out = np.where(m, ap, 0.0).sum(axis=1) / m.sum(axis=1)
        out[self.lost] = np.nan
        return out


def _shared_check(setups) -> LiftingSetup:
    """The scenario every run shares (the first run's), checked against the others."""
    require(len(setups) >= 1 and all(isinstance(s, LiftingSetup) for s in setups),
            "simulate_batch() takes a sequence of at least one LiftingSetup")
    s0 = setups[0]
    require(s0.controller == "controller1", "the batched simulator runs Controller 1 only (use simulate() for open control)")
    require(not s0.ball.drag, "the batched simulator has no air drag (use simulate() with Ball(drag=True))")
    shared = [f.name for f in fields(LiftingSetup) if f.name not in set(PER_RUN) | {"c1", "motor"}]
    shared_c1 = [f"c1.{f.name}" for f in fields(type(s0.c1)) if f.name not in PER_RUN_C1]
    for s in setups[1:]:
        for name in shared + shared_c1 + ["motor.ts"]:
            a, b = s, s0
            for part in name.split("."):
                a, b = getattr(a, part), getattr(b, part)
            require(a == b, f"all runs of a batch must share {name} (run differs: {a!r})"[:200])
    return s0


def simulate_batch(setups: Sequence[LiftingSetup], *, input_delay: int = 0,
                   progress: Callable[[int, int], None] | None = None) -> BatchResult:
    """Run every setup together: :func:`~lifter_lib.sim.simulate` (Sections 4-5) on arrays over runs,
    the same collision tables to the root-finding tolerance.

    Parameters
    ----------
    setups : sequence of LiftingSetup
        The runs.
    input_delay : int, optional
        Samples between computing the motor input and applying it (0: none, as the paper).
    progress : callable, optional
        ``progress(done, total)``, called about a hundred times (e.g. to move a progress bar).

    Returns
    -------
    BatchResult
        Per run: ``lost``, ``n_hits``, ``lost_time``, the collision table ``collisions(i)`` and
        ``steady_apex(t_from, t_to)``.

    Examples
    --------
    >>> from lifter_lib.sim import preset
    >>> B = simulate_batch(vary(preset("fig11", duration=4.0), e_real=[0.6, 0.63]))
    >>> B.lost.tolist(), len(B.collisions(1))
    ([False, False], 9)
    """
    try:
        setups = tuple(setups)
    except TypeError:
        raise LifterError(f"setups must be a sequence of LiftingSetup, got {type(setups).__name__}") from None
    s0 = _shared_check(setups)
    n = int(round(s0.duration / s0.motor.ts))
    input_delay = require_int("input_delay (samples)", input_delay, lo=0, hi=n)
    require(progress is None or callable(progress), f"progress must be a function progress(done, total), got {progress!r}")
    return _Batch(setups, s0, input_delay).run(_student_part("progress", progress, None))


class _Batch:
    """The state of every run of a batch (arrays over runs), and the stages applied to it."""

    def __init__(self, setups, s0: LiftingSetup, input_delay: int):
        R = len(setups)
        self.s0, self.R = s0, R

        def arr(get, dtype=float):
            return np.array([get(s) for s in setups], dtype=dtype)

        lk = s0.linkage
        self.dims, self.y_min, self.top, self.ts = lk.dims, lk.y_min, lk.stroke + 1e-9, s0.motor.ts
        self.c1, self.ball = s0.c1, s0.ball
        self.e_real, self.r_real = arr(lambda s: s.e_real), arr(lambda s: s.mass_ratio_real)
        self.e_nom = arr(lambda s: s.c1.e)
        self.gains = {n: arr(lambda s, n=n: getattr(s.c1, n)) for n in ("Kp", "Ki", "Kpy", "Kiy")}
        self.plate_units = arr(lambda s: s.c1.gain_units == "plate", bool)
        self.a, self.alpha = arr(lambda s: s.motor.a), arr(lambda s: s.motor.alpha)
        self.u_max = arr(lambda s: np.inf if s.motor.u_max is None else s.motor.u_max)
        self.ctrl2 = Controller2Bank(R, int(s0.N), arr(lambda s: float(s.a_model or s.motor.a)), self.ts, s0.hold)
        self.Ad = np.array([s.motor.discrete[0] for s in setups])
        self.Bd = np.array([s.motor.discrete[1] for s in setups])
        self.n_samples = int(round(s0.duration / self.ts))
        self.max_hits = int(s0.duration / 0.05) + 60
        self._noise(setups, arr(lambda s: s.mic_jitter), arr(lambda s: s.pot_noise))
        self.th, self.om = arr(lambda s: s.theta_start), np.zeros(R)
        self.tb, self.hb, self.vb = np.zeros(R), arr(lambda s: float(s.release_height)), np.zeros(R)
        self.t_up, self.t_down = self.ball.above(self.hb, self.vb, self.top)
        y0 = plate_at(self.th, self.om, 0.0, 0.0, self.a, self.alpha, self.dims, self.y_min)[0]
        require(bool(np.all(self.hb > y0)), "a release height is not above the plate")
        self.c1state = {"k": np.zeros(R, dtype=int), "t_last": np.zeros(R), "y_last": self.hb.copy(),
                        "sum_eT": np.zeros(R), "sum_ey": np.zeros(R)}
        self.ubuf = np.zeros((input_delay + 1, R))
        self.cols = {name: np.full((R, self.max_hits), np.nan) for name in _COLUMNS}
        self.n_hits, self.hits_here = np.zeros(R, dtype=int), np.zeros(R, dtype=int)
        self.alive, self.lost_time, self.lost_code = np.ones(R, dtype=bool), np.full(R, np.nan), np.zeros(R, dtype=int)
        self.t_last_hit, self.lo = np.full(R, -1.0), np.zeros(R)

    def _noise(self, setups, jitter, pot) -> None:
        """Each noisy run's normal draws, in the scalar simulator's order (jitter, then pot, per hit)."""
        self.jitter, self.pot = jitter, pot
        self.Z = np.zeros((self.R, 2 * self.max_hits + 4))
        for i in np.nonzero((jitter > 0) | (pot > 0))[0]:
            per = int(jitter[i] > 0) + int(pot[i] > 0)
            z = np.random.default_rng(setups[i].seed).standard_normal(per * self.max_hits + 2)
            self.Z[i, : z.size] = z
        self.zpos = np.zeros(self.R, dtype=int)

    def _lose(self, runs, t, code) -> None:
        self.alive[runs] = False
        self.lost_time[runs] = t
        self.lost_code[runs] = code

    def run(self, progress) -> BatchResult:
        ts, n = self.ts, self.n_samples
        A01, A11 = self.Ad[:, 0, 1].copy(), self.Ad[:, 1, 1].copy()
        B0, B1 = self.Bd[:, 0].copy(), self.Bd[:, 1].copy()
        every = max(1, n // 100)
        for k in range(n):
            if progress is not None and k % every == 0:
                progress(k, n)
            if not self.alive.any():
                break
            t0 = k * ts
            u = np.minimum(np.maximum(self.ctrl2.input(t0, self.th, self.om), -self.u_max), self.u_max)
            if len(self.ubuf) > 1:  # the input computed now is applied input_delay samples later
                self.ubuf[1:] = self.ubuf[:-1].copy()
                self.ubuf[0] = u
                u = self.ubuf[-1].copy()
            cand = np.nonzero(self.alive & ~((self.t_up < t0) & (t0 + ts < self.t_down)))[0]
            if cand.size:
                self.lo[cand] = np.maximum(t0, self.t_last_hit[cand] + 1e-9)
                self.hits_here[cand] = 0
                self._sample(cand, t0, u)
            th, om = self.th, self.om  # the motor step (lost runs keep turning; their tables are closed)
            self.th = th + A01 * om + B0 * u  # Ad = [[1, A01], [0, A11]] (Eq. 9 under a ZOH)
            self.om = A11 * om + B1 * u
        if progress is not None:
            progress(n, n)
        m = int(self.n_hits.max()) if self.R else 0
        return BatchResult({name: v[:, :m] for name, v in self.cols.items()}, self.n_hits, ~self.alive,
                           self.lost_time, self.lost_code)

    def _sample(self, cand, t0: float, u) -> None:
        """Stages 3-5 for the candidate runs: every hit of the sample, in order."""
        te = t0 + self.ts
        while cand.size:
            cand = cand[self.lo[cand] < te - 1e-12]
            if cand.size == 0:
                return
            c = cand

            def g(t, i, c=c):
                r = c[i]
                hb, vb = flight(self.hb[r], self.vb[r], t - self.tb[r], self.ball.g)
                yp, vp = plate_at(self.th[r], self.om[r], u[r], t - t0, self.a[r], self.alpha[r], self.dims, self.y_min)
                return hb - yp, vb - vp

            tc, below = next_hits(g, self.lo[c], np.full(c.size, te), self.s0.xtol)
            self._lose(c[below], tc[below], LostReason.FELL)
            hit = ~below & np.isfinite(tc)
            if not np.any(hit):
                return
            c, tc = c[hit], tc[hit]
            self._hits(c, tc, t0, te, u)
            self.lo[c] = tc + 1e-9
            cand = c[self.alive[c]]

    def _hits(self, c, tc, t0: float, te: float, u) -> None:
        """Stage 4 (apply, sense, outcome) for the runs ``c`` hit at ``tc``, then stage 5."""
        s0 = self.s0
        thc, omc = propagate_crank(self.th[c], self.om[c], u[c], tc - t0, self.a[c], self.alpha[c])
        yc, vpl = plate_state(thc, omc, *self.dims)
        yc = yc - self.y_min
        vin = flight(self.hb[c], self.vb[c], tc - self.tb[c], self.ball.g)[1]
        vout, apex, t_apex = _apply_hit(vpl, vin, yc, self.e_real[c], self.r_real[c], self.ball, impact)
        self.tb[c], self.hb[c], self.vb[c] = tc, yc, vout
        up, down = self.ball.above(yc, vout, self.top)
        self.t_up[c], self.t_down[c] = tc + up, tc + down
        self.t_last_hit[c] = tc
        draws = []
        for sigma in (self.jitter[c], self.pot[c]):  # the next normal draw of each noisy run
            z = np.zeros(c.size)
            w = sigma > 0
            z[w] = sigma[w] * self.Z[c[w], self.zpos[c[w]]]
            self.zpos[c[w]] += 1
            draws.append(z)
        tm, ym = _sense_hit(tc, yc, s0.mic_rate, draws[0], draws[1])
        Hr = s0.hr_at(tm)
        slot = self.n_hits[c]
        prev = slot > 0
        self.cols["actual_next_time"][c[prev], slot[prev] - 1] = tc[prev]
        for name, val in (("time", tc), ("measured_time", tm), ("hit_height", yc), ("plate_speed", vpl),
                          ("ball_speed_before", vin), ("ball_speed_after", vout), ("apex", apex),
                          ("apex_time", tc + t_apex), ("Hr", Hr)):
            self.cols[name][c, slot] = val
        self.n_hits[c] += 1
        self.hits_here[c] += 1
        outcome = _hit_outcome(vout, vpl, apex, self.hits_here[c], s0.ceiling)
        self._lose(c[outcome > 0], tc[outcome > 0], outcome[outcome > 0])
        go = outcome == LostReason.NONE
        if np.any(go):
            self._controller1(c[go], tc[go], tm[go], ym[go], vpl[go], thc[go], omc[go], Hr[go], slot[go], te)

    def _controller1(self, c, tc, tm, ym, vpl, thc, omc, Hr, slot, te: float) -> None:
        """Stage 5: Controller 1 for the runs ``c``; its targets start Controller 2's next plans."""
        st = self.c1state
        out = controller1_step(st["k"][c], st["t_last"][c], st["y_last"][c], st["sum_eT"][c], st["sum_ey"][c],
                               tm, ym, vpl, thc, omc, Hr, e=self.e_nom[c], **{n: g[c] for n, g in self.gains.items()},
                               plate_units=self.plate_units[c], c1=self.c1)
        fail = out["fail"]
        codes = np.where(fail == Failure.NO_ROOT, LostReason.NO_ROOT, LostReason.NOT_AFTER)
        self._lose(c[fail > 0], tc[fail > 0], codes[fail > 0])
        ok = fail == Failure.NONE
        c, tc, slot = c[ok], tc[ok], slot[ok]
        out = {name: value[ok] for name, value in out.items()}
        for name in st:
            st[name][c] = out[name]
        for column, name in (("Y_ref", "Y_ref"), ("V_ref", "V_ref"), ("predicted_next_time", "t_hit")):
            self.cols[column][c, slot] = out[name]
        early = out["t_hit"] <= te + self.ts
        self._lose(c[early], tc[early], LostReason.EARLY)
        go = ~early
        self.ctrl2.start(c[go], te, out["M_ref"][go], out["Vm_ref"][go], out["t_hit"][go])


def vary(base: LiftingSetup, **per_run) -> list[LiftingSetup]:
    """Setups that differ from ``base`` in the given per-run fields (equal-length sequences).

    Parameters
    ----------
    base : LiftingSetup
        The shared scenario.
    **per_run
        Field name -> sequence of values, one per run (all of the same length).

    Returns
    -------
    list of LiftingSetup
        One setup per run (each validated).

    Examples
    --------
    >>> from lifter_lib.sim import preset
    >>> [s.e_real for s in vary(preset("fig11"), e_real=[0.6, 0.62], Kp=[30, 20])]
    [0.6, 0.62]
    """
    require(isinstance(base, LiftingSetup), f"base must be a LiftingSetup, got {type(base).__name__}")
    for name, v in per_run.items():
        require(name in PER_RUN + PER_RUN_C1 + PER_RUN_MOTOR,
                f"{name!r} cannot vary between runs; choose from {PER_RUN + PER_RUN_C1 + PER_RUN_MOTOR}")
        require(not isinstance(v, (str, bytes, dict)) and np.ndim(v) == 1,
                f"{name} must be a sequence of per-run values, got {v!r}"[:200])
    lengths = {len(v) for v in per_run.values()}
    require(len(lengths) <= 1, "all per-run sequences must have the same length")
    out = []
    for i in range(lengths.pop() if lengths else 1):
        values = {k: v[i].item() if isinstance(v[i], np.generic) else v[i] for k, v in per_run.items()}
        s = replace(base, **{k: v for k, v in values.items() if k in PER_RUN})
        c1 = {k: v for k, v in values.items() if k in PER_RUN_C1}
        mo = {k: v for k, v in values.items() if k in PER_RUN_MOTOR}
        out.append(replace(s, c1=replace(s.c1, **c1), motor=replace(s.motor, **mo)) if c1 or mo else s)
    return out
