"""Minimum-energy control with a fixed terminal state (Eqs. 5-8): boundary conditions, optimality."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lifter_lib.control.min_energy import (
    MinEnergyPlan,
    coefficients,
    held_input,
)
from lifter_lib.errors import LifterError
from lifter_lib.machine.motor import Motor

val = st.floats(-50, 50)


@settings(max_examples=60, deadline=None)
@given(y0=val, v0=val, yT=val, vT=val, T=st.floats(0.05, 5), a=st.floats(0.1, 10))
def test_boundary_conditions(y0, v0, yT, vT, T, a):
    p = MinEnergyPlan(y0, v0, yT, vT, T, a)
    scale = 1 + abs(y0) + abs(yT) + T * (abs(v0) + abs(vT))
    assert p.position(0.0) == pytest.approx(y0, abs=1e-9 * scale)
    assert p.speed(0.0) == pytest.approx(v0, abs=1e-9 * scale)
    assert p.position(T) == pytest.approx(yT, abs=1e-8 * scale)
    assert p.speed(T) == pytest.approx(vT, abs=1e-8 * scale / T)


@settings(max_examples=30, deadline=None)
@given(y0=val, v0=val, yT=val, vT=val, T=st.floats(0.1, 3), a=st.floats(0.2, 5))
def test_trajectory_is_driven_by_the_input(y0, v0, yT, vT, T, a):
    """Eq. 7 is the double integral of a u(t) (Eq. 2): check the acceleration by finite differences."""
    p = MinEnergyPlan(y0, v0, yT, vT, T, a)
    t = np.linspace(0.1 * T, 0.9 * T, 5)
    h = 1e-3 * T
    acc = (p.speed(t + h) - p.speed(t - h)) / (2 * h)
    np.testing.assert_allclose(acc, a * p.input(t), rtol=1e-6, atol=1e-6 * (1 + np.max(np.abs(acc))))


def test_paper_check_values():
    """y0 = v0 = vT = 0, yT = 1, T = a = 1: C1 = 12 and C2 = -6 (the printed C2 gives +6)."""
    assert coefficients(0, 0, 1, 0, 1, 1) == pytest.approx((12.0, -6.0))


def test_printed_c2_misses_the_target():
    C1, C2 = coefficients(0, 0, 1, 0, 1, 1)
    C2 = -C2  # the sign Eq. 6 prints
    y_T = -C1 / 6 - C2 / 2  # Eq. 7 at T = 1 with the printed C2
    assert abs(y_T - 1.0) > 0.5


def test_energy_is_minimal_among_admissible_inputs():
    """Adding any input that keeps the terminal state (orthogonal to 1 and t) costs energy."""
    p = MinEnergyPlan(0.0, 1.0, 3.0, -2.0, 1.0, a=1.0)
    t = np.linspace(0, 1, 20001)
    # w(t) = t^2 - t + 1/6 orthogonal to 1 and (T - t): it does not change y(T), y'(T)
    w = t**2 - t + 1 / 6
    for eps in (0.5, -2.0):
        u = p.input(t) + eps * w
        assert np.trapezoid(u**2, t) > p.energy
    assert np.trapezoid(p.input(t) ** 2, t) == pytest.approx(p.energy, rel=1e-6)


def test_closed_form_matches_least_norm_sampled_problem():
    """The generic least-norm solution of the sampled problem converges to the closed form."""
    diffs = []
    for ts in (0.02, 0.01, 0.005):
        m = Motor.nominal(ts=ts)
        Ad, Bd = m.discrete
        n = int(round(0.5 / ts))
        x0, xT = np.array([2.0, 1.0]), np.array([7.0, 3.0])
        G = np.column_stack([np.linalg.matrix_power(Ad, n - 1 - k) @ Bd for k in range(n)])
        u_ln = np.linalg.lstsq(G, xT - np.linalg.matrix_power(Ad, n) @ x0, rcond=None)[0]
        np.testing.assert_allclose(m.simulate(x0, u_ln)[-1], xT, atol=1e-9)
        C1, C2 = coefficients(*x0, *xT, 0.5, 1.0)
        u_cf = held_input(C1, C2, 1.0, np.arange(n) * ts, ts, "mid")
        diffs.append(np.max(np.abs(u_ln - u_cf)))
    assert diffs[0] > diffs[1] > diffs[2]
    assert diffs[2] < 1e-3 * np.max(np.abs(u_cf))


def test_gain_a_scales_only_the_input():
    p1 = MinEnergyPlan(1, 2, 3, 4, 0.5, a=1.0)
    p3 = MinEnergyPlan(1, 2, 3, 4, 0.5, a=3.0)
    t = np.linspace(0, 0.5, 7)
    np.testing.assert_allclose(p1.position(t), p3.position(t))
    np.testing.assert_allclose(p1.speed(t), p3.speed(t))
    np.testing.assert_allclose(p3.input(t), p1.input(t) / 3)


def test_holds():
    C1, C2, a, ts = 100.0, -5.0, 1.0, 0.01
    t0 = np.array([0.0, 0.2])
    mean = 0.5 * (-a * (C1 * t0 + C2) - a * (C1 * (t0 + ts) + C2))  # the affine input's average
    assert np.allclose(held_input(C1, C2, a, t0, ts, "mid"), mean)
    assert np.allclose(held_input(C1, C2, a, t0, ts, "start"), -a * (C1 * t0 + C2))


@pytest.mark.parametrize("args, word", [((0, 0, 1, 0, 0.0), "T"), ((0, 0, 1, 0, -1.0), "T"),
                                        ((np.nan, 0, 1, 0, 1.0), "y0"), ((0, 0, np.inf, 0, 1.0), "yT"),
                                        ((0, 0, 1, np.nan, 1.0), "vT")])
def test_bad_values(args, word):
    with pytest.raises(LifterError, match=word):
        MinEnergyPlan(*args)


def test_bad_gain_and_a_horizon_too_short():
    with pytest.raises(LifterError, match="gain a"):
        MinEnergyPlan(0, 0, 1, 0, 1.0, a=0.0)
    with pytest.raises(LifterError, match="too short"):
        MinEnergyPlan(0, 0, 1, 0, 1e-120)


def test_formulas_take_arrays():
    C1, C2 = coefficients(np.zeros(3), 0.0, np.array([1.0, 2.0, 3.0]), 0.0, 1.0)
    np.testing.assert_allclose(C1, [12.0, 24.0, 36.0])
    np.testing.assert_allclose(C2, [-6.0, -12.0, -18.0])
