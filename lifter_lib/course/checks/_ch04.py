"""Exercise checks of Chapter 4 (paper §2.1, Fig. 2): listening to the ball."""

from __future__ import annotations

import json
import math

import numpy as np

from ...sound import DetectorSettings, detect_impacts, load_recording, restitution, synth
from ...sound.restitution import fit_log_intervals
from ..chapters import DATA_DIR
from . import _student
from ._base import CheckResult, close_to, exercise, verdict

#: An impact is placed right within this of the true onset [s] (Exercise 4.1).
ONSET_TOLERANCE_S = 1e-4


# ----- Exercise 4.1: the impact finder -------------------------------------------------------------
#: (drop height [m], e, sample rate [Hz], seed): the drops the student's finder has not seen.
_DROPS = ((0.25, 0.7, 48_000, 11), (0.18, 0.8, 44_100, 12), (0.3, 0.6, 22_050, 13))


def _drop_cases():
    """Synthesized drops (plate modes, an echo 18 ms after each impact, noise, hum, DC offset,
    clipping; intervals of at least 50 ms), each with its true impact times."""
    cases = []
    for h, e, sr, seed in _DROPS:
        t, v = synth.drop_impacts(h, e, min_interval=0.05)
        cases.append(((h, e, sr, seed), synth.render(t, v, sr, seed=seed), t))
    return cases


def _first_wrong_impact(got, true):
    """The first missed, extra or misplaced impact: (kind, expected time or None, student's or None)."""
    used = np.zeros(got.size, bool)
    for t in true:
        j = int(np.argmin(np.abs(got - t))) if got.size else -1
        if j < 0 or abs(got[j] - t) > 0.005:
            extra = np.flatnonzero(~used & (got < t))
            if extra.size:
                return "extra", None, float(got[extra[0]])
            return "missed", float(t), None
        extra = np.flatnonzero(~used[:j])
        if extra.size:
            return "extra", None, float(got[extra[0]])
        used[j] = True
        if abs(got[j] - t) > ONSET_TOLERANCE_S:
            return "misplaced", float(t), float(got[j])
    extra = np.flatnonzero(~used)
    return ("extra", None, float(got[extra[0]])) if extra.size else None


def _impact_hint(kind, t_true, t_got, true):
    if kind == "extra":
        after = t_got - true[np.argmin(np.abs(true - t_got))]
        if 0.012 < after < 0.025:
            return ("it comes about 18 ms after a bounce: that is the echo. After each impact, ignore "
                    "everything for a hold-off (longer than the echo's delay, shorter than the shortest interval)")
        if abs(after) <= 0.012:
            return ("a second detection in the same burst: after each impact, ignore everything for a hold-off "
                    "(longer than the echo's delay, shorter than the shortest interval)")
        return "a burst of noise crossed your threshold: set it several times above the noise floor (the envelope's median)"
    if kind == "missed":
        return ("a quiet late bounce is below your threshold: set it relative to the noise floor "
                "(a few times the envelope's median), not to the loudest impact")
    if t_got > t_true:
        return ("yours is late: that is where the burst is big (its peak, or a frame's time), not where it "
                "starts; go back to the first sample that stands out of the noise")
    return "yours is early: the onset search starts in the noise; ask for a sample well above the noise's rms"


@exercise("4.1", "my_impacts")
def ex4_impacts(fn) -> CheckResult:
    """Exercise 4.1 (§4.2): the student's ``fn(x, rate) -> impact times [s]`` on synthesized drops
    it has not seen: every true impact found once, within :data:`ONSET_TOLERANCE_S`, nothing else."""
    name = getattr(fn, "__name__", "my_impacts")
    cases = _drop_cases()
    for i, ((h, e, sr, seed), x, true) in enumerate(cases, 1):
        where = (f"case {i} of {len(cases)} (a drop from {h} m with e = {e}, {sr} Hz, "
                 f"{x.size / sr:.2f} s, seed {seed})")
        try:
            out = _student.call(fn, x.copy(), sr, name=name)
            shape = np.shape(out) if isinstance(out, (list, tuple, np.ndarray)) and np.ndim(out) == 1 else (true.size,)
            got = np.sort(_student.as_numbers(out, shape, name=name, what="the impact times"))
        except _student.StudentFailure as exc:
            return verdict(f"on {where}: {exc}.", "")
        wrong = _first_wrong_impact(got, true)
        if wrong is None:
            continue
        kind, t_true, t_got = wrong
        if kind == "missed":
            said = f"the impact at {t_true:.5f} s is missed (nothing of yours within 5 ms)"
        elif kind == "extra":
            near = true[np.argmin(np.abs(true - t_got))]
            said = f"your impact at {t_got:.5f} s is extra " + (
                f"(a second one for the true impact at {near:.5f} s)" if abs(t_got - near) < 0.005
                else "(no true impact within 5 ms)")
        else:
            said = (f"the impact at {t_true:.5f} s is yours at {t_got:.5f} s, "
                    f"{(t_got - t_true) * 1e3:+.3f} ms off (tolerance ±{ONSET_TOLERANCE_S * 1e3:g} ms)")
        return verdict(f"on {where}: {said}. Likely: {_impact_hint(kind, t_true, t_got, true)}.", "")
    return verdict(None, f"every impact of {len(cases)} drops you had not seen is found, once, within "
                   f"{ONSET_TOLERANCE_S * 1e3:g} ms of the true onset.")


def _e_interval_cases():
    """Impact-time sequences the student's function has not seen: geometric intervals with timing
    noise, several lengths and e, an increasing offset (the regression must not care), and one
    with a slow drift of the ratio, as in real recordings."""
    rng = np.random.default_rng(2005)
    cases = []
    for n, e, jitter in [(5, 0.65, 2e-4), (9, 0.8, 5e-4), (14, 0.93, 1e-4), (25, 0.95, 3e-4), (4, 0.5, 1e-3)]:
        T = 0.45 * e ** np.arange(n - 1) * (1 + jitter * rng.standard_normal(n - 1))
        cases.append(12.3 + np.concatenate([[0.0], np.cumsum(T)]))
    T = 0.3 * np.cumprod(np.linspace(0.90, 0.95, 12))
    cases.append(np.concatenate([[0.7], 0.7 + np.cumsum(T)]))
    return cases


def _log_fit(x, dof_less=2, q=None):
    """e and its interval from the line log x(k) = a + k log e, Student's t on n - ``dof_less`` (or ``q``)."""
    from scipy import stats  # here, not at the top: scipy.stats takes 0.5 s to import

    fit = stats.linregress(np.arange(x.size), np.log(x))
    q = stats.t.ppf(0.975, x.size - dof_less) if q is None else q
    return float(np.exp(fit.slope)), (float(np.exp(fit.slope - q * fit.stderr)), float(np.exp(fit.slope + q * fit.stderr)))


def _slip_ratio_mean(times):
    T = np.diff(np.asarray(times, float))
    r = T[1:] / T[:-1]
    return float(r.mean()), (float(r.min()), float(r.max()))


def _slip_no_exp(times):
    e, (lo, hi) = fit_log_intervals(np.diff(times))
    return math.log(e), (math.log(lo), math.log(hi))


_E_INTERVAL_SLIPS = [
    (_slip_no_exp, "your numbers look like log e: take np.exp of the slope (and of its interval ends)"),
    (_slip_ratio_mean, "this is the mean of the ratios T(k+1)/T(k); fit the straight line log T(k) = a + k log e "
                       "instead (np.polyfit or scipy.stats.linregress on k and np.log(T))"),
    (lambda t: _log_fit(t - t[0] + 1e-3), "fit the intervals T(k) = t(k+1) - t(k), not the impact times themselves"),
    (lambda t: _log_fit(np.diff(t), q=1.96),
     "e is right but the interval is too narrow: use Student's t with n - 2 degrees of freedom, "
     "scipy.stats.t.ppf(0.975, n - 2), not 1.96 (n = number of intervals)"),
    (lambda t: _log_fit(np.diff(t), dof_less=1),
     "e is right but the interval is off: a straight line has 2 parameters, so t has n - 2 degrees "
     "of freedom (n = number of intervals), not n - 1"),
]


@exercise("4.2", "e_with_interval", slips=_E_INTERVAL_SLIPS)
def ex4_e_interval(fn) -> CheckResult:
    """Exercise 4.2 (§4.3): the student's ``fn(times) -> (e, (lo, hi))``, e and its 95 % interval by
    the regression of log T(k) on k, on sequences the student has not seen."""
    cases = [{"times": t} for t in _e_interval_cases()]
    failure = _student.first_failure(fn, cases, lambda t: fit_log_intervals(np.diff(t)),
                                     name=getattr(fn, "__name__", "e_with_interval"), rel=1e-6, abs_=1e-9,
                                     slips=_E_INTERVAL_SLIPS, what="(e, low, high)", convert=_as_list)
    return verdict(failure, f"your e and 95 % interval match on {len(cases)} sequences you had not seen.")


def _as_list(out):
    e, (lo, hi) = out
    return e, lo, hi


@exercise("4.3", "total")
def ex4_total_bounce_time(answer_s) -> CheckResult:
    """Exercise 4.3: how long the real ball bounces after the first impact of the run, predicted from
    e and T(0) by the geometric series T(0) (1 + e + e^2 + ...) = T(0) / (1 - e)."""
    r = restitution(detect_impacts(load_recording(DATA_DIR / "real" / "pingpong.wav")).times)
    expected = r.intervals[0] / (1 - r.estimate)
    return close_to(answer_s, expected, rel=3e-3, what="the total bouncing time [s]",
                    hint="Use e (the regression estimate) and the first interval T(0) of the run that "
                         "A.restitution uses; the flights add up to T(0) / (1 - e).")


@exercise("4.4", "echo_ms")
def ex4_echo_delay_ms(answer_ms) -> CheckResult:
    """Exercise 4.4: the delay of the second burst after each bounce of the real recording, found
    with a hold-off short enough to let it through (median over the bounces, in ms)."""
    rec = load_recording(DATA_DIR / "real" / "pingpong.wav")
    t = detect_impacts(rec, DetectorSettings(hold_off_s=0.005)).times
    d = np.diff(t)
    echo = d[(d > 0.008) & (d < 0.035)]
    expected = float(np.median(echo)) * 1000
    return close_to(answer_ms, expected, rel=0.0, abs_=1.0, what="the delay of the second burst [ms]",
                    hint="Detect with A.DetectorSettings(hold_off_s=0.005), take the differences of the "
                         "impact times and the median of those between 8 and 35 ms.")


@exercise("4.5", "g_est")
def ex4_g_from_fall(answer_mps2) -> CheckResult:
    """Exercise 4.5: g from the fall time (release to first detected impact) and the drop height of
    the synthesized drop test, ignoring drag."""
    truth = json.loads((DATA_DIR / "drop_test.json").read_text())
    t1 = float(detect_impacts(load_recording(DATA_DIR / "drop_test.wav")).times[0])
    expected = 2 * truth["drop_height_m"] / (t1 - truth["release_time_s"]) ** 2
    return close_to(answer_mps2, expected, rel=2e-3, what="g from the fall [m/s²]",
                    hint="Fall from rest without drag: h = g t²/2, with t = first detected impact − release time.")
