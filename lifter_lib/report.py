"""The reproduction report: every claim of the paper that the course recomputes.

Each chapter's provider recomputes its numbers and judges them by :class:`Rule` s; ``verdict`` is
"yes", "borderline" (within :data:`BORDERLINE` of a threshold) or "no".
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .control.rhc import FIG6, FIG7
from .course.chapters import DATA_DIR
from .errors import LifterError, require
from .machine.linkage import Linkage
from .output import _json_safe
from .robustness import integral_gain_scale
from .sim.presets import preset
from .sim.simulator import simulate
from .sim.summaries import phase_peak_errors
from .sound import analyze
from .stability.bounce_map import LoopSetup, loop_gains
from .stability.fits import map_vs_simulator
from .stability.open_loop import crank_window, open_loop_apexes, orbit_release, period1_interval

#: a value within this fraction of its rule's threshold makes the verdict "borderline"
BORDERLINE = 0.10

_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}


@dataclass(frozen=True)
class Rule:
    """One comparison a claim is judged by: ``value op threshold`` (one of <, <=, >, >=)."""

    quantity: str
    value: float
    op: str
    threshold: float

    def __post_init__(self):
        require(self.op in _OPS, f"rule {self.quantity!r}: op must be one of {sorted(_OPS)}, got {self.op!r}")
        object.__setattr__(self, "value", float(self.value))
        object.__setattr__(self, "threshold", float(self.threshold))

    @property
    def passes(self) -> bool:
        """True when ``value op threshold`` (a NaN value never passes)."""
        return not math.isnan(self.value) and bool(_OPS[self.op](self.value, self.threshold))

    @property
    def near(self) -> bool:
        """True when the value lies within :data:`BORDERLINE` of the threshold (relative to it)."""
        if math.isnan(self.value):
            return False
        return abs(self.value - self.threshold) <= BORDERLINE * abs(self.threshold)

    def __str__(self) -> str:
        mark = "" if self.passes else ", FAILS"
        near = f", within {100 * BORDERLINE:g} % of it" if self.near else ""
        return f"{self.quantity} = {self.value:.4g} (needs {self.op} {self.threshold:.4g}{mark}{near})"

    def as_dict(self) -> dict:
        """The rule as JSON-ready values (a NaN or infinite number becomes None)."""
        return {"quantity": self.quantity, "value": _json_safe(self.value), "op": self.op,
                "threshold": _json_safe(self.threshold), "passes": self.passes, "near_threshold": self.near}


@dataclass(frozen=True)
class Claim:
    """One row of the report: ``id``, what the ``paper`` says, what is ``reproduced``, whether it
    ``holds``, a ``note``, the ``chapter`` that reproduces it, its ``rules`` and its preconditions
    ``requires`` (``(what, met)`` pairs). Build rows with :meth:`judged`, which derives ``holds``."""

    id: str
    paper: object
    reproduced: object
    holds: bool
    note: str = ""
    chapter: str = ""
    rules: tuple[Rule, ...] = ()
    requires: tuple[tuple[str, bool], ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "holds", bool(self.holds))
        object.__setattr__(self, "rules", tuple(self.rules))
        object.__setattr__(self, "requires", tuple((w, bool(met)) for w, met in self.requires))
        if self.rules or self.requires:
            judged = all(ok for _, ok in self.requires) and all(r.passes for r in self.rules)
            if judged != self.holds:
                raise LifterError(f"claim {self.id}: holds={self.holds} contradicts its rules and preconditions")

    @classmethod
    def judged(cls, id: str, paper, reproduced, rules: Sequence[Rule], note: str = "", chapter: str = "",
               requires: Sequence[tuple[str, bool]] = ()) -> Claim:
        """A row whose ``holds`` is: every precondition met and every rule passes."""
        holds = all(ok for _, ok in requires) and all(r.passes for r in rules)
        return cls(id, paper, reproduced, holds, note, chapter, rules, requires)

    @property
    def verdict(self) -> str:
        """``"yes"``, ``"borderline"`` or ``"no"`` (see the module docstring)."""
        if not all(ok for _, ok in self.requires):
            return "no"
        if any(not (r.passes or r.near) for r in self.rules):  # a clear failure
            return "no"
        if any(r.near for r in self.rules):
            return "borderline"
        return "yes" if self.holds else "no"

    def rule_text(self) -> str:
        """The rules and unmet preconditions in one line, as the table shows them."""
        parts = [str(r) for r in self.rules]
        parts += [f"NOT MET: {w}" for w, ok in self.requires if not ok]
        return "; ".join(parts)

    def as_dict(self) -> dict:
        """The row as JSON-ready values (a NaN or infinite number of ``reproduced`` becomes None)."""
        return {"id": self.id, "paper": self.paper, "reproduced": _json_safe(self.reproduced), "holds": bool(self.holds),
                "verdict": self.verdict, "rules": [r.as_dict() for r in self.rules],
                "requires": [{"what": w, "met": ok} for w, ok in self.requires],
                "note": self.note, "chapter": self.chapter}


def _chapter1() -> list[Claim]:
    k = Linkage()
    return [Claim.judged("stroke_m", 0.0579, round(k.stroke, 6),
                         [Rule("|stroke - 0.0579 m| [m]", abs(k.stroke - 0.0579), "<=", 1e-4)],
                         "y_max - y_min of Eq. 1 with L=0.1, L1=0.025, L2=0.2 m (the paper prints 4 digits: "
                         "within 0.1 mm)", "01")]


def _chapter3() -> list[Claim]:
    hold = "mid"  # the unbiased hold (Chapter 3); "start" is shown there as a sensitivity
    ol6, rh6 = FIG6.open_loop(hold), FIG6.shrinking(hold=hold)
    r4, r10 = FIG7.shrinking(N=4, hold=hold), FIG7.shrinking(N=10, hold=hold)
    s4, s10 = FIG7.shrinking(N=4, hold="start"), FIG7.shrinking(N=10, hold="start")
    v6, v7 = FIG6.vT, FIG7.vT
    e_ol, e_rh = ol6.final_speed_error, rh6.final_speed_error
    e4, e10 = r4.final_speed_error, r10.final_speed_error
    ratio = r10.last_interval_slope / r4.last_interval_slope
    setting = (f"pi = {FIG6.pi:g} as printed, alpha = {FIG6.alpha:g}, ts = {FIG6.ts * 1e3:g} ms, "
               f"a = {FIG6.a:g}, hold = {hold!r}")
    pct = lambda e, v: f"{100 * e / v:+.2f} % of the target {v:.3f} rad/s"  # noqa: E731
    # rules: the RH error within 6 % of the target speed, and at most a third of the classical
    # error (the classical one then at least 3 x the RH one); the paper gives no numbers
    rel = "|final speed error| / target speed"
    slightly = "N = 4 and N = 10 end with only slightly different final errors"
    return [
        Claim.judged("fig6_final_speed_error_classical", "the classical optimal control deviates from the final speed",
                     round(e_ol, 4), [Rule("|classical error| / |RH error|", abs(e_ol / e_rh), ">=", 3.0)],
                     f"{pct(e_ol, v6)}; {setting}", "03"),
        Claim.judged("fig6_final_speed_error_rh", "the RH control (N = 10, dh = 50 ms) reaches the final speed",
                     round(e_rh, 4), [Rule(rel, abs(e_rh / v6), "<=", 0.06),
                                      Rule("|RH error| / |classical error|", abs(e_rh / e_ol), "<=", 1 / 3)],
                     pct(e_rh, v6), "03"),
        Claim.judged("fig7_final_speed_error_n4", slightly, round(e4, 4), [Rule(rel, abs(e4 / v7), "<=", 0.06)],
                     f"{pct(e4, v7)}; with the biased 'start' hold it is {s4.final_speed_error:+.3f} rad/s "
                     f"({100 * s4.final_speed_error / v7:+.1f} %) because that bias happens to offset the drag "
                     "alpha; pi vs 3.14 scales every error by pi/3.14 and leaves the percentage unchanged", "03"),
        Claim.judged("fig7_final_speed_error_n10", slightly, round(e10, 4), [Rule(rel, abs(e10 / v7), "<=", 0.06)],
                     f"{pct(e10, v7)} ('start' hold: {s10.final_speed_error:+.3f} rad/s); the N = 4 / N = 10 "
                     f"difference is {100 * abs(e4 - e10) / v7:.1f} % of the target", "03"),
        Claim.judged("fig7_last_interval_input_slope_ratio",
                     "the input's slope in the last interval is very great when N = 10", round(ratio, 3),
                     [Rule("slope N = 10 / slope N = 4", ratio, ">", 1.0)],
                     f"least-squares slope of the held input over the last update interval, N = 10 over N = 4 "
                     f"({r10.last_interval_slope:.0f} vs {r4.last_interval_slope:.0f} V/s; the single open-loop "
                     f"plan's slope is {FIG7.open_loop(hold).last_interval_slope:.0f} V/s); the paper gives no "
                     "number, only that N = 10 is much steeper; the correction gains grow like 1/tau^2 but act "
                     "on a smaller error", "03"),
    ]


def _unmet(id: str, paper, what: str, note: str = "", chapter: str = "04") -> Claim:
    """A row that cannot be judged: its precondition ``what`` is not met."""
    return Claim.judged(id, paper, None, [], note, chapter, requires=[(what, False)])


def _chapter4() -> list[Claim]:
    wav = DATA_DIR / "drop_test.wav"
    r = analyze(wav).restitution if wav.exists() else None
    if not wav.exists():
        claims = [_unmet("e_drop_test", 0.65, "data/drop_test.wav exists",
                         "run python data/make_recordings.py")]
    elif r is None:
        claims = [_unmet("e_drop_test", 0.65, "an e from data/drop_test.wav",
                         "no e from data/drop_test.wav")]
    else:
        claims = [Claim.judged(
            "e_drop_test", 0.65, round(r.estimate, 4),
            [Rule("|e estimate - 0.65|", abs(r.estimate - 0.65), "<=", 0.01),
             Rule("|drag-corrected e - 0.65|", abs(r.drag_corrected - 0.65), "<=", 0.01)],
            f"SYNTHESIZED drop test (rendered with e = 0.65, 0.30 m drop, air drag): regression of "
            f"log T on k over {r.n_used} impacts, 95 % [{r.ci95[0]:.4f}, {r.ci95[1]:.4f}]; "
            f"drag-corrected {r.drag_corrected:.4f}. This checks the measurement chain, not the "
            f"paper's plate", "04")]
    real = DATA_DIR / "real" / "pingpong.wav"
    row = ("drop_test_intervals_shrink_geometrically", "T(k+1) = e T(k) (Section 2.1, Fig. 2)")
    if not real.exists():
        return claims + [_unmet(*row, "data/real/pingpong.wav exists")]
    a = analyze(real)
    r = a.restitution
    if r is None:
        return claims + [_unmet(*row, "an e from the real recording",
                                f"no e from the real recording: {a.message}")]
    k = np.arange(r.intervals.size)
    resid = np.log(r.intervals) - np.polyval(np.polyfit(k, np.log(r.intervals), 1), k)
    rms = float(np.sqrt(np.mean(resid**2)))
    claims.append(Claim.judged(
        *row, round(r.estimate, 4),
        [Rule("rms departure of log T from a straight line", rms, "<", 0.02),
         Rule("impacts used", r.n_used, ">=", 20)],
        f"REAL recording (data/real/pingpong.wav, a ping-pong ball on a table, not the paper's plate): "
        f"{r.n_used} impacts, e = {r.estimate:.4f} [{r.ci95[0]:.4f}, {r.ci95[1]:.4f}], log T departs from the "
        f"straight line by {100 * rms:.2f} % rms. The ratio drifts up along the sequence (Chapter 4); e is a "
        f"table's, far above the plate's 0.65", "04"))
    return claims


def _chapter5() -> list[Claim]:
    r = simulate(preset("open-loop"))
    last = r.collisions.apex[-10:]
    spread = float(np.max(last) - np.min(last))
    return [Claim.judged(
        "fig4_open_loop_peak_spread_m", "peak height remains fairly constant (Fig. 4)", round(spread, 9),
        [Rule("max - min of the last 10 peaks [m]", spread, "<", 1e-3)],
        f"preset open-loop (crank at {r.setup.crank_speed:g} rad/s, drop from {r.setup.release_height:g} m): "
        f"max - min of the last 10 peak heights ({float(np.mean(last)):.4f} m on average)", "05",
        requires=[("the ball is still lifted at the end", r.status == "lifting"), ("at least 10 peaks", len(last) == 10)])]


def _chapter6() -> list[Claim]:
    claims: list[Claim] = []
    errs: dict[str, list[float]] = {}
    statement = {"fig9": "short of Hr", "fig10": "closer to Hr, still short", "fig11": "reaches Hr"}
    for name in ("fig9", "fig10", "fig11"):
        r = simulate(preset(name))
        phases = phase_peak_errors(r)
        errs[name] = [e for _, _, e in phases]
        for i, ((hr, mean, err), tag) in enumerate(zip(phases, ("025", "04"), strict=True)):
            tol = 0.01 * hr  # "short of" / "reaches" Hr: an error beyond / within 1 % of Hr
            short = Rule("Hr - mean apex [m]", err, ">", tol)
            closer = Rule("Hr - mean apex [m] (threshold: fig9's error at this Hr)", err, "<", errs["fig9"][i])
            rules = {"fig9": [short], "fig10": [short, closer],
                     "fig11": [Rule("|Hr - mean apex| [m]", abs(err), "<=", tol)]}[name]
            holds = all(x.passes for x in rules)
            note = (f"Hr - mean apex over the last 2 s of the Hr = {hr:g} m phase (mean {mean:.4f} m); "
                    f"status {r.status}")
            if name == "fig11" and not holds:
                c1 = r.setup.c1
                lg = loop_gains(LoopSetup(Hr=hr, e_real=r.setup.e_real, c1=c1))
                note += (f"; NOT reached within the phase: with the gains read as crank-reference corrections "
                         f"the integral actions gain only {c1.Ki * lg.time:.3f} (time, Ki times the time loop's "
                         f"gain) and {c1.Kiy * lg.height:.3f} (height, Kiy times the height loop's) per bounce, "
                         "so the last millimetres take tens of bounces (see fig11_steady_peak_error_m and Chapter 6)")
            claims.append(Claim.judged(f"{name}_peak_error_{tag}_m", statement[name], round(err, 6), rules,
                                       note, "06"))
    order = [Rule(f"|{a} error| at Hr {h} m [m] (threshold: {b}'s error)", abs(errs[a][i]), "<", errs[b][i])
             for i, h in enumerate((0.25, 0.4)) for a, b in (("fig10", "fig9"), ("fig11", "fig10"))]
    claims.append(Claim.judged(
        "lifting_error_order_9_10_11", "Fig. 9 worst, Fig. 10 closer, Fig. 11 at Hr",
        [round(errs[n][i], 4) for i in range(2) for n in ("fig9", "fig10", "fig11")], order,
        "peak errors [m] (fig9, fig10, fig11 at Hr 0.25 m, then at 0.4 m): the error shrinks from 9 to 10 "
        "to 11 in both phases", "06"))
    r = simulate(preset("fig11", duration=60.0, hr=((0.0, 0.25),)))
    (hr, mean, err), = phase_peak_errors(r)
    claims.append(Claim.judged(
        "fig11_steady_peak_error_m", "the ball is lifted at Hr despite the error in e", round(err, 6),
        [Rule("|Hr - mean apex| [m]", abs(err), "<", 2e-3)],
        f"preset fig11 for 60 s at a constant Hr = 0.25 m: Hr - mean apex over the last 2 s "
        f"({mean:.4f} m)", "06", requires=[("the ball is still lifted at the end", r.status == "lifting")]))
    claims.append(_fig11_integral_gain_scale())
    return claims


def _fig11_integral_gain_scale() -> Claim:
    """What Fig. 11 would need: the smallest common factor on Ki and Kiy that reaches Hr in each phase."""
    sc = integral_gain_scale()
    b = sc.base.c1
    about = (f"the smallest common factor s on Ki and Kiy (grid {sc.factors[0]:g}, {sc.factors[1]:g}, ..., "
             f"{sc.factors[-1]:g}; Kp = {b.Kp:g}, Kpy = {b.Kpy:g} unchanged, {b.gain_units} units) with which the "
             f"ball is kept and every phase of the 16 s Section 5 run ends within {100 * sc.tol:g} % of Hr (mean "
             f"apex over the phase's last 2 s); the bounce map's eigenvalues there at each phase's Hr, real e = "
             f"{sc.base.e_real:g}")
    row = ("fig11_integral_gain_scale_to_reach_hr", "the peak reaches Hr in each phase (Fig. 11)")
    found = ("a factor on the grid reaches Hr in every phase", sc.factor is not None)
    if sc.factor is None:
        return _unmet(*row, found[0], f"{about}; no factor on the grid reaches Hr", "06")
    i = int(np.nonzero(sc.factors == sc.factor)[0][0])
    errs = ", ".join(f"{100 * e / h:+.2f} % at {h:g} m" for e, h in zip(sc.errors[i], sc.hr, strict=True))
    eig = "; ".join(f"at Hr {h:g} m {np.round(np.abs(lam), 3).tolist()}" for h, lam in sc.eigenvalues.items())
    return Claim.judged(
        *row, sc.factor, [Rule("bounce-map spectral radius at s (largest over the phases)", sc.spectral_radius, "<", 1.0)],
        f"{about}. Found s = {sc.factor:g} (Ki = {sc.factor * b.Ki:g}, Kiy = {sc.factor * b.Kiy:g}): errors {errs}; "
        f"bounce-map |eigenvalues| {eig}: {'stable' if sc.stable else 'NOT stable'} with the e error", "06",
        requires=[found])


def _chapter7() -> list[Claim]:
    m = map_vs_simulator()
    claims = [Claim.judged(
        "controller1_map_vs_sim_max_eig_error", "(not in the paper)", round(m.max_error, 4),
        [Rule("largest | |fitted lambda| - |map lambda| | over the dominant modes", m.max_error, "<", 0.05)],
        f"Section 5 gains read as crank corrections: |eigenvalues| of the bounce map (ideal Controller 2) "
        f"{np.round(np.abs(m.predicted), 3).tolist()} vs fitted to {m.n_bounces} simulated bounces "
        f"{np.round(np.abs(m.fitted), 3).tolist()}; largest difference over the {int(m.dominant.sum())} modes "
        f"with |lambda| >= 0.3 (the ones that last beyond two bounces); over all modes it is "
        f"{m.max_error_all:.3f} (the fast modes are barely excited and their fit is not reproducible)", "07")]
    w_lo, w_hi = crank_window(0.63)
    step = 0.1  # [rad/s] the scan's grid step; each end of the window must lie within one step
    grid = np.round(np.arange(15.6, 21.61, step), 10)
    rel = np.array([orbit_release(w, 0.63) for w in grid])
    scan = open_loop_apexes(grid, e=0.63, release_height=rel[:, 0], theta0=rel[:, 1], transient=300)
    s_lo, s_hi = period1_interval(grid, scan.period)
    claims.append(Claim.judged(
        "open_loop_window_crank_speed_rad_s", "constant speed found by trial and error (Section 2.2)",
        [round(w_lo, 3), round(w_hi, 3)],
        [Rule("|scanned - predicted lower end| [rad/s]", round(abs(s_lo - w_lo), 9), "<=", step),
         Rule("|scanned - predicted upper end| [rad/s]", round(abs(s_hi - w_hi), 9), "<=", step)],
        f"stable period-1 bouncing (one hit per crank revolution, real e = 0.63): predicted from "
        f"Y'(th) w^2 = (1-e)/(1+e) g pi and the Schaal-Atkeson bound -2g(1+e^2)/(1+e)^2 < Y''(th) w^2 < 0; "
        f"the exact impact map on a {step:g} rad/s grid finds period 1 on [{s_lo:.1f}, {s_hi:.1f}] rad/s", "07"))
    return claims


#: The rows' providers, by the chapter whose notebook reproduces them, in chapter order.
PROVIDERS: dict[str, Callable[[], list[Claim]]] = {
    "01": _chapter1,
    "03": _chapter3,
    "04": _chapter4,
    "05": _chapter5,
    "06": _chapter6,
    "07": _chapter7,
}


def collect_claims(chapter: str | None = None) -> list[Claim]:
    """Recompute the claims, of every chapter or of one.

    Parameters
    ----------
    chapter : str, optional
        A chapter number as in :data:`PROVIDERS` ("03"); default: every chapter, in order.

    Returns
    -------
    list of Claim
    """
    if chapter is not None and chapter not in PROVIDERS:
        raise LifterError(f"no reproduce rows for chapter {chapter!r}; chapters with rows: {', '.join(PROVIDERS)}")
    providers = PROVIDERS.values() if chapter is None else [PROVIDERS[chapter]]
    return [claim for provider in providers for claim in provider()]


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def format_table(claims: list[Claim]) -> str:
    """A plain-text table: claim, paper, reproduced, verdict, rule, note.

    Parameters
    ----------
    claims : list of Claim

    Returns
    -------
    str
        The table, with a last line counting the claims that hold and those that are borderline.
    """
    def verdict(c: Claim) -> str:
        if c.verdict == "borderline":
            return "BORDERLINE (holds)" if c.holds else "BORDERLINE (fails)"
        return "yes" if c.verdict == "yes" else "NO"

    rows = [("claim", "paper", "reproduced", "verdict", "rule", "note")]
    rows += [(c.id, _fmt(c.paper), _fmt(c.reproduced), verdict(c), c.rule_text(), c.note) for c in claims]
    n = len(rows[0]) - 1
    widths = [max(len(r[i]) for r in rows) for i in range(n)]
    lines = []
    for j, r in enumerate(rows):
        lines.append("  ".join(r[i].ljust(widths[i]) for i in range(n)) + "  " + r[n])
        if j == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 4)
    held = sum(c.holds for c in claims)
    near = sum(c.verdict == "borderline" for c in claims)
    lines.append(f"{held} of {len(claims)} claims hold; {near} borderline (a value within "
                 f"{100 * BORDERLINE:g} % of its threshold)")
    return "\n".join(lines)


__all__ = ["collect_claims", "format_table"]
