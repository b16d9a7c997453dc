"""Eq. 1 against independent computations: loop closure, finite differences, round trips."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lifter_lib import LifterError, Linkage
from lifter_lib.machine.linkage import plate_height, plate_motion, rising_angle

K = Linkage()
ANGLES = np.linspace(-4 * np.pi, 4 * np.pi, 2001)


def test_paper_numbers():
    # docs/paper-notes.md ("Numbers checked"): 0.14361 .. 0.20156 m, stroke 0.05794 m, -124.85 deg .. 63.61 deg
    assert K.y_min == pytest.approx(0.14361, abs=1e-5)
    assert K.y_max == pytest.approx(0.20156, abs=1e-5)
    assert K.stroke == pytest.approx(0.0579, abs=1e-4)
    assert math.degrees(K.theta_bottom) == pytest.approx(-124.85, abs=0.01)
    assert math.degrees(K.theta_top) == pytest.approx(63.61, abs=0.01)
    assert math.degrees(K.rising_span) == pytest.approx(188.5, abs=0.05)


def test_loop_closure_residual_is_zero_everywhere():
    y = K.height(ANGLES)
    residual = (K.L - K.L1 * np.cos(ANGLES)) ** 2 + (y - K.L1 * np.sin(ANGLES)) ** 2 - K.L2**2
    assert np.max(np.abs(residual)) < 1e-14
    # and the rod end is above the crank pin (the branch Eq. 1 takes)
    assert np.all(y > K.L1 * np.sin(ANGLES))


def test_extremes_by_brute_force():
    th = np.linspace(-np.pi, np.pi, 400001)
    y = K.height(th)
    assert y.min() == pytest.approx(K.y_min, abs=1e-10)
    assert y.max() == pytest.approx(K.y_max, abs=1e-10)
    assert th[np.argmin(y)] == pytest.approx(K.theta_bottom, abs=2e-5)
    assert th[np.argmax(y)] == pytest.approx(K.theta_top, abs=2e-5)


def test_derivatives_match_finite_differences():
    h = 1e-6
    fd1 = (K.height(ANGLES + h) - K.height(ANGLES - h)) / (2 * h)
    assert np.max(np.abs(fd1 - K.dheight(ANGLES))) < 1e-9
    fd2 = (K.dheight(ANGLES + h) - K.dheight(ANGLES - h)) / (2 * h)
    assert np.max(np.abs(fd2 - K.d2height(ANGLES))) < 1e-7


def test_fastest_point_and_mid_stroke():
    # docs/paper-notes.md ("Where the plate is fastest"): max dY/dtheta 0.02709 m/rad at -24.1 deg; mid stroke at -27.73 deg
    assert math.degrees(K.theta_fastest) == pytest.approx(-24.1, abs=0.05)
    assert K.dheight(K.theta_fastest) == pytest.approx(0.02709, abs=1e-5)
    mid = K.theta_from_displacement(K.stroke / 2)
    assert math.degrees(mid) == pytest.approx(-27.73, abs=0.01)
    assert K.dheight(mid) == pytest.approx(0.02705, abs=1e-5)


def test_plate_speed_and_acceleration_chain_rule():
    th, w, wd = 0.3, 16.0, 2.0
    assert K.plate_speed(th, w) == pytest.approx(K.dheight(th) * w)
    assert K.plate_acceleration(th, w, wd) == pytest.approx(K.d2height(th) * w * w + K.dheight(th) * wd)


def test_vectorised_shapes():
    th = np.zeros((3, 4))
    assert K.height(th).shape == (3, 4)
    assert isinstance(K.height(0.1), float)
    assert K.theta_from_displacement(np.linspace(0, K.stroke, 7)).shape == (7,)


def test_inverse_round_trip_on_rising_branch():
    th = np.linspace(K.theta_bottom, K.theta_top, 1001)
    back = K.theta_from_displacement(K.displacement(th))
    assert np.max(np.abs(back - th)) < 1e-6  # the ends are double roots (dy/dtheta = 0)
    inner = th[5:-5]
    assert np.max(np.abs(K.theta_from_displacement(K.displacement(inner)) - inner)) < 1e-9


@settings(max_examples=200, deadline=None)
@given(frac=st.floats(0.0, 1.0))
def test_inverse_property(frac):
    Y = frac * K.stroke
    th = K.theta_from_displacement(Y)
    assert K.theta_bottom - 1e-9 <= th <= K.theta_top + 1e-9
    assert K.displacement(th) == pytest.approx(Y, abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(L=st.floats(0.01, 0.3), L1=st.floats(0.005, 0.1), extra=st.floats(0.001, 0.2))
def test_any_valid_linkage_closes(L, L1, extra):
    k = Linkage(L=L, L1=L1, L2=L + L1 + extra)
    th = np.linspace(-np.pi, np.pi, 97)
    y = k.height(th)
    assert np.all(np.isfinite(y))
    assert np.all((y >= k.y_min - 1e-12) & (y <= k.y_max + 1e-12))
    assert k.stroke > 0


@pytest.mark.parametrize("bad, words", [
    (dict(L2=0.12), "cannot close"),
    (dict(L1=-0.01), "Linkage.L1 must be > 0"),
    (dict(L=float("nan")), "Linkage.L must be finite"),
    (dict(L2="long"), "Linkage.L2 must be a number"),
])
def test_parameter_validation(bad, words):
    with pytest.raises(LifterError, match=words):
        Linkage(**bad)


@pytest.mark.parametrize("y", [0.1, 0.25, float("nan")])
def test_heights_outside_stroke_are_refused(y):
    with pytest.raises(LifterError, match="outside the stroke"):
        K.theta_from_displacement(y - K.y_min)
    with pytest.raises(LifterError, match="outside the stroke"):
        K.theta_from_displacement(np.array([0.01, y - K.y_min]))


def test_the_plain_formulas_agree_with_the_linkage():
    th = np.linspace(-np.pi, np.pi, 11)
    np.testing.assert_array_equal(plate_height(th, *K.dims), K.height(th))
    y, v, a = plate_motion(th, 16.0, 2.0, *K.dims)
    np.testing.assert_allclose(v, K.plate_speed(th, 16.0), rtol=1e-15)
    np.testing.assert_allclose(a, K.plate_acceleration(th, 16.0, 2.0), rtol=1e-15)
    assert isinstance(plate_height(0.3), float) and plate_height(0.3) == pytest.approx(K.height(0.3), rel=1e-15)
    inner = np.linspace(K.theta_bottom, K.theta_top, 101)[5:-5]
    assert np.max(np.abs(rising_angle(K.height(inner), *K.dims) - inner)) < 1e-9
    assert rising_angle(float(K.height(0.2))) == pytest.approx(0.2, abs=1e-9)
