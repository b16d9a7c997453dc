"""Chapter 4's checks on the student's functions (the impact finder, e with its interval), and the
guards that used to be asserts in the chapter's cells, read from the chapter's run."""

from __future__ import annotations

import re

import numpy as np
import pytest
from check_wrong_answers import WRONG
from check_wrong_answers import finder as frame_finder
from instructor_support import NOTEBOOKS

from lifter_lib.course import checks
from lifter_lib.course.checks import _ch04, _student
from lifter_lib.sound.restitution import fit_log_intervals

CHAPTER = NOTEBOOKS / "04-listening-to-the-ball.ipynb"


# ----- Exercise 4.1: the impact finder ---------------------------------------------------------------
def finder(x, rate, *, peak=False, hold_off=0.03, level=4.0):
    """A finder as a student writes it (not the check's own): a moving rms, a threshold on the
    noise floor, a hold-off, and the first sample out of the noise (or the burst's peak)."""
    x = np.asarray(x, float)
    d = np.diff(x)
    w = max(1, round(0.0005 * rate))
    env = np.sqrt(np.convolve(d**2, np.ones(w) / w, mode="same"))
    noise = np.median(env)
    times, last = [], -np.inf
    for i in np.flatnonzero(env > level * noise):
        if i / rate - last < hold_off:
            continue
        j0 = max(0, i - 2 * w)
        a = np.abs(d[j0:i + round(0.002 * rate)])
        k = int(np.argmax(a)) if peak else int(np.argmax(a > max(4 * noise, 0.2 * a.max())))
        times.append((j0 + k) / rate)
        last = times[-1]
    return np.array(times)


def test_ex4_impacts_accepts_the_tests_finder_and_one_written_differently():
    assert checks.check("4.1", frame_finder)
    res = checks.check("4.1", finder)
    assert res, res.message


@pytest.mark.parametrize(("wrong", "words"), [
    (lambda x, r: finder(x, r, peak=True), ["ms off", "tolerance ±0.1 ms", "not where it starts"]),
    (lambda x, r: finder(x, r, hold_off=0.0), ["is extra", "hold-off"]),
    (lambda x, r: finder(x, r, hold_off=0.015), ["is extra", "hold-off"]),
    (lambda x, r: finder(x, r, level=60.0), ["is missed", "noise floor"]),
    (lambda x, r: finder(x, r)[:-1], ["is missed"]),
    (lambda x, r: finder(x, r) - 3e-4, ["ms off", "early"]),
])
def test_ex4_impacts_rejects_plausible_wrong_finders_naming_the_impact(wrong, words):
    res = checks.check("4.1", wrong)
    assert not res
    assert "case 1 of 3" in res.message and "0.25 m" in res.message, res.message
    for w in words:
        assert w in res.message, res.message


def test_ex4_impacts_the_checks_own_wrong_answers_are_rejected():
    for (wrong,) in WRONG["4.1"](None):
        assert not checks.check("4.1", wrong)


@pytest.mark.parametrize(("ret", "words"), [(None, "None"), ("0.4", "str"), ([[0.4]], "shape"),
                                            ([np.nan], "NaN")])
def test_ex4_impacts_calls_a_bad_function_once_and_names_what_it_returned(ret, words):
    calls = []

    def bad(x, rate):
        calls.append(1)
        return ret

    res = checks.check("4.1", bad)
    assert not res and words in res.message and len(calls) <= 2, (res.message, len(calls))
    assert _student.STATUS["4.1"][0] is False


def test_ex4_impacts_separates_raised_from_returned():
    res = checks.check("4.1", lambda x, rate: 1 / 0)
    assert not res and "raised ZeroDivisionError" in res.message
    assert not checks.check("4.1", "my_impacts")


# ----- Exercise 4.2: e and its interval --------------------------------------------------------------
def e_linregress(times):
    from scipy import stats

    T = np.diff(times)
    fit = stats.linregress(np.arange(T.size), np.log(T))
    q = stats.t.ppf(0.975, T.size - 2)
    return np.exp(fit.slope), (np.exp(fit.slope - q * fit.stderr), np.exp(fit.slope + q * fit.stderr))


def test_ex4_e_interval_accepts_the_library_and_a_linregress_version():
    assert checks.check("4.2", lambda t: fit_log_intervals(np.diff(t)))
    assert checks.check("4.2", e_linregress)


@pytest.mark.parametrize(("wrong", "words"), [
    (lambda t: (1 / e_linregress(t)[0], (1 / e_linregress(t)[1][1], 1 / e_linregress(t)[1][0])), ["expected (e, low, high)"]),
    (_ch04._slip_ratio_mean, ["mean of the ratios"]),
    (_ch04._E_INTERVAL_SLIPS[3][0], ["1.96"]),
    (_ch04._slip_no_exp, ["log e"]),
])
def test_ex4_e_interval_rejects_the_slips_and_names_them(wrong, words):
    res = checks.check("4.2", wrong)
    assert not res and "case 1 of 6" in res.message
    for w in words:
        assert w in res.message, res.message


def test_ex4_e_interval_calls_a_function_returning_none_at_most_twice():
    calls = []
    res = checks.check("4.2", lambda t: calls.append(1))
    assert not res and "None" in res.message and len(calls) <= 2
    res = checks.check("4.2", lambda t: 0.95)
    assert not res and "shape (3,)" in res.message


def test_the_numeric_checks_record_their_verdict():
    checks.check("4.5", 1.0)
    assert _student.STATUS["4.5"][0] is False


# ----- the chapter's guards, read from its run ------------------------------------------------------------
def _out(run, cell_id):
    cell = next(c for c in run.nb.cells if c.get("id") == cell_id)
    return "".join(o.get("text", "") + o.get("data", {}).get("text/markdown", "") for o in cell.outputs)


def _num(pattern, text):
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not in:\n{text}"
    return [float(g) for g in m.groups()]


@pytest.mark.slow
def test_chapter_4_run_shows_what_its_text_says(solution_runs):
    run = solution_runs(CHAPTER)
    assert not run.errors, run.errors
    assert "Correct" in _out(run, "cell-204") and "Correct" in _out(run, "cell-108")
    # your finder against the library on the real recording: the same bounces, a fraction of a ms apart
    mine_n, lib_n, both_n = _num(r"yours: (\d+) impacts; the library's: (\d+); (\d+) found by both", _out(run, "cell-206"))
    assert both_n == mine_n >= 30 and lib_n == 49
    (med,) = _num(r"median ([+-][\d.]+) ms", _out(run, "cell-206"))
    assert 0 < med < 1
    # the hand marks lag the library's onsets by 0.4-4.3 ms, none missed
    lo, hi = _num(r"the library: 30 of 30 marks matched, 0 missed; the marks lag its onsets by ([\d.-]+) to ([\d.-]+) ms",
                  _out(run, "cell-104"))
    assert (lo, hi) == (0.4, 4.3)
    assert "T(k+1)/T(k) = e " in _out(run, "cell-007")
    # e from the student's onsets is the library's to 1e-3; sympy's apex matches the library's heights
    (diff,) = _num(r"difference ([+-][\d.]+)\)", _out(run, "cell-110"))
    assert abs(diff) < 1e-3
    (apex,) = _num(r"largest difference ([\d.e+-]+) m", _out(run, "cell-110"))
    assert apex < 1e-12
    # the drift: compatible with zero, drag gives 30-100 % of it, the models' misfits decrease
    text = _out(run, "cell-113")
    lo_s, hi_s = _num(r"95 % interval ([+-][\d.]+)e-4 \.\. ([+-][\d.]+)e-4\)", text)
    assert lo_s < 0 < hi_s
    s_lo, s_hi = _num(r"slope 95 % ([+-][\d.]+) \.\. ([+-][\d.]+) per m/s", text)
    assert s_lo < 0 < s_hi
    (share,) = _num(r"drag alone gives (\d+) %", text)
    assert 30 < share < 100
    rms = [float(r) for r in re.findall(r"rms misfit ([\d.]+)", text)]
    assert rms[2] < rms[1] < rms[0]
    # the timing spread of e, the drag correction, the lifting run's channel, the CSV round trip
    spreads = [float(s) for s in re.findall(r"spread of e \(std\) = ([\d.]+) %", _out(run, "cell-017"))]
    assert spreads[0] < 0.05 and 0.3 < spreads[1] < 0.8 and spreads[2] > 4
    text = _out(run, "cell-019")
    (corr,) = _num(r"C_d = 0\.47: drag-corrected e = ([\d.]+)", text)
    (hi_e,) = _num(r"regression without drag: e = [\d.]+ \[[\d.]+, ([\d.]+)\]", text)
    assert abs(corr - 0.65) < 0.001 and hi_e < 0.65
    assert "channel picked: 0 " in _out(run, "cell-023")
    (csv,) = _num(r"directly: ([+-][\d.e+-]+)", _out(run, "cell-118"))
    assert abs(csv) < 1e-6
    # the calibration: the kept impacts are timed well
    (share_kept,) = _num(r"kept; ([\d.]+) % of the kept ones", _out(run, "cell-210"))
    assert share_kept >= 95
    # the exercises' printed answers
    (echo,) = _num(r"second burst ([\d.]+) ms", _out(run, "cell-120"))
    assert 8 < echo < 15
    (g,) = _num(r"g ≈ ([\d.]+)", _out(run, "cell-123"))
    assert g < 9.81
