"""The checks that take a student's *function* (Chapters 1, 7, 8) and the checks they sit beside:
each accepts a right answer, names the slip of each plausible wrong one, lets the student
version's NotImplementedError through, and agrees with an independent computation.

(tests/test_exercises.py replays every check call of the solution notebooks; these tests pin
the messages and the independent references.)"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from test_checks_ch07_08 import period1_hits, settle_bounces  # the reference answers, written once

from lifter_lib import robustness
from lifter_lib.course import checks
from lifter_lib.course.checks import _ch01, _ch07, _ch08
from lifter_lib.course.checks._ch01 import ex1_plate_height
from lifter_lib.course.checks._ch07 import ex7_period1_hits
from lifter_lib.course.checks._ch08 import ex8_settle_bounces
from lifter_lib.machine.linkage import Linkage, plate_motion
from lifter_lib.sim import preset, simulate
from lifter_lib.stability.open_loop import crank_window


# ----- Chapter 1: Eq. 1 ----------------------------------------------------------------------------
def plate_height(theta, L, L1, L2):
    alpha, beta = L / L2, L1 / L2
    return L1 * np.sin(theta) + L2 * np.sin(np.arccos(alpha - beta * np.cos(theta)))


def test_plate_height_check_accepts_eq1():
    res = checks.check("1.1", plate_height)
    assert res and "other linkages" in res.message


@pytest.mark.parametrize("i, words", [(0, "sign under the arccos"), (1, "degrees and radians"), (2, "wrong branch"),
                                      (3, "swapped"), (4, "displacement")])
def test_plate_height_check_names_each_slip(i, words):
    res = checks.check("1.1", _ch01._SLIPS[i][0])
    assert not res and words in res.message


def test_plate_height_check_other_failures_are_one_line():
    def scalar_only(theta, L, L1, L2):
        return L1 * math.sin(theta) + L2 * math.sqrt(1 - (L / L2 - L1 / L2 * math.cos(theta)) ** 2)

    res = checks.check("1.1", scalar_only)
    assert not res and "raised TypeError" in res.message and "np.sin" in res.message
    assert "pass your function itself" in checks.check("1.1", 0.19).message
    assert not checks.check("1.1", lambda th, L, L1, L2: np.zeros(3))
    assert not checks.check("1.1", lambda th, L, L1, L2: plate_height(th, L, L1, L2) + 1e-9)


def test_function_checks_let_the_stub_stop_the_notebook():
    def stub(*args):
        raise NotImplementedError()

    for check in (ex1_plate_height, ex7_period1_hits, ex8_settle_bounces):
        with pytest.raises(NotImplementedError):
            check(stub)


def test_accel_at_middle_names_the_sign():
    k = Linkage()
    a = plate_motion(k.theta_from_displacement(k.stroke / 2), 16.0, 0.0, *k.dims)[2]
    assert a > 0  # the plate is still speeding up at the middle (Exercise 1.5's answer)
    assert checks.check("1.5", 16.0, a)
    assert "sign" in checks.check("1.5", 16.0, -a).message
    assert not checks.check("1.5", 16.0, a * 16.0)


def test_longer_rods_tend_to_the_crank_diameter():
    """Exercise 1.4's discussion: the stroke falls towards 2 L1 as L2 grows (L stays put)."""
    strokes = [Linkage(L2=r).stroke for r in (0.2, 0.3, 1.0, 10.0, 100.0)]
    assert all(a > b for a, b in zip(strokes, strokes[1:], strict=False))
    assert strokes[-1] == pytest.approx(2 * Linkage().L1, abs=1e-6)


# ----- Chapter 7: period-1 hits ---------------------------------------------------------------------

def test_period1_check_accepts_a_sampled_root_finder():
    assert checks.check("7.1", period1_hits)
    assert checks.check("7.1", lambda w, e, lk: period1_hits(w, e, lk)[::-1])  # any order


@pytest.mark.parametrize("i, words", [(0, "upside down"), (1, "a factor 2"), (2, "a factor 1/2"),
                                       (3, "e where"), (4, "degrees")])
def test_period1_check_names_each_slip(i, words):
    wrong = _ch07._SLIPS[i][0]
    res = checks.check("7.1", wrong)
    assert not res and words in res.message


def test_period1_check_counts_missing_and_extra_hits():
    assert "shape (0,)" in checks.check("7.1", lambda w, e, lk: np.array([])).message
    extra = checks.check("7.1", lambda w, e, lk: np.r_[period1_hits(w, e, lk), period1_hits(w, e, lk) + 2 * np.pi])
    assert "rising branch" in extra.message
    assert "raised" in checks.check("7.1", lambda w, e: 0).message


def test_period1_cases_cover_no_orbit_and_two_orbits():
    counts = [len(_ch07._hits(w, e, lk)) for w, e, lk in _ch07._UNSEEN_ORBITS]
    assert 0 in counts and 2 in counts


def test_crank_window_check():
    lo, hi = crank_window(0.63, linkage=Linkage(L2=0.3))
    assert checks.check("7.7", 0.3, (lo, hi))
    assert "lowest speed first" in checks.check("7.7", 0.3, (hi, lo)).message
    assert not checks.check("7.7", 0.3, crank_window(0.63))
    assert lo > crank_window(0.63)[0] and hi > crank_window(0.63)[1]  # Exercise 7.7: the window moves up


def test_unstable_gain_scale_is_where_the_spectral_radius_crosses_one():
    s = _ch07._unstable_scale()
    assert _ch07._spectral_radius(s * 0.99) < 1.0 < _ch07._spectral_radius(s * 1.01)
    assert checks.check("7.8", s) and not checks.check("7.8", s + 0.05)


# ----- Chapter 8: settling, tolerated e error, voltage limit ------------------------------------------

def test_settle_check_accepts_and_names_each_slip():
    assert checks.check("8.1", settle_bounces)
    for (slip,), (_, what) in zip(_ch08.ex8_settle_bounces.wrong_answers(settle_bounces), _ch08._SETTLE_SLIPS,
                                  strict=True):
        res = checks.check("8.1", slip)
        assert not res and res.message.endswith("Likely: " + what + ".") and "tolerance" in res.message
    assert "raised" in checks.check("8.1", lambda a, h: 0).message


def test_settle_cases_cover_zero_nan_and_counts():
    want = [_ch08._library_settle(*c) for c in _ch08._unseen_sequences()]
    assert 0.0 in want and any(math.isnan(w) for w in want) and any(w > 3 for w in want if not math.isnan(w))


def test_lowest_voltage_is_the_last_limit_that_keeps_the_ball():
    u = _ch08._lowest_voltage()
    base = preset("fig11")
    assert simulate(replace(base, motor=replace(base.motor, u_max=u))).status == "lifting"
    below = simulate(replace(base, motor=replace(base.motor, u_max=u - 10.0)))
    assert below.status == "lost"
    assert checks.check("8.3", u) and not checks.check("8.3", u - 10.0)


def test_success_maps_share_one_batch_and_match_separate_maps():
    base = preset("fig11", duration=3.0, hr=((0.0, 0.25),))
    g1 = ("e_error", [-0.02, 0.0, 0.02], "gain_scale", [0.5, 1.0])
    g2 = ("alpha", [0.0, 3.0], "a_ratio", [1.0], {"mic_jitter": 0.0})
    together = robustness.success_maps(base, [g1, g2])
    apart = [robustness.success_maps(base, [g1])[0], robustness.success_maps(base, [g2])[0]]
    for a, b in zip(together, apart, strict=True):
        assert a.success.shape == b.success.shape
        np.testing.assert_array_equal(a.kept, b.kept)
        np.testing.assert_allclose(a.error, b.error, rtol=0, atol=1e-12)
