"""Ball flight and the impact law (lifter_lib.ball, Eqs. 11-16)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from lifter_lib.ball import (
    Ball,
    G,
    desired_interval,
    flight_time,
    impact,
    launch_speed,
)
from lifter_lib.ball.flight import flight_from_interval
from lifter_lib.errors import LifterError


def test_drag_free_flight_is_the_parabola():
    b = Ball()
    h, v = b.flight(0.1, 2.0, np.array([0.0, 0.1, 0.3]))
    t = np.array([0.0, 0.1, 0.3])
    np.testing.assert_allclose(h, 0.1 + 2.0 * t - G * t**2 / 2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(v, 2.0 - G * t, atol=1e-15)


@pytest.mark.parametrize("v0", [3.0, 0.5, 0.0, -1.5])
def test_drag_flight_matches_an_ode_solver(v0):
    b = Ball(drag=True)
    t = np.linspace(0.0, 0.8, 17)
    sol = solve_ivp(lambda _, y: [y[1], -b.g - b.k * y[1] * abs(y[1])], (0, 0.8), [0.2, v0],
                    t_eval=t, rtol=1e-12, atol=1e-14)
    h, v = b.flight(0.2, v0, t)
    np.testing.assert_allclose(h, sol.y[0], atol=1e-9)
    np.testing.assert_allclose(v, sol.y[1], atol=1e-9)


def test_drag_faster_than_terminal_speed_slows_down():
    b = Ball(drag=True)
    vt = b.terminal_speed
    sol = solve_ivp(lambda _, y: [y[1], -b.g - b.k * y[1] * abs(y[1])], (0, 0.5), [1.0, -1.5 * vt],
                    t_eval=[0.5], rtol=1e-12, atol=1e-14)
    h, v = b.state(1.0, -1.5 * vt, 0.5)
    assert abs(h - sol.y[0, 0]) < 1e-9 and abs(v - sol.y[1, 0]) < 1e-9


def test_terminal_speed_is_near_the_notes_value():
    # docs/paper-notes.md ("Air drag"): 8.4-8.8 m/s for C_d 0.45-0.5
    assert 8.3 < Ball(drag=True).terminal_speed < 8.9
    assert Ball().k == 0.0 and math.isinf(Ball().terminal_speed)


def test_apex_without_and_with_drag():
    b = Ball()
    assert b.apex(0.02, 2.0) == pytest.approx(0.02 + 4.0 / (2 * G), rel=1e-14)
    bd = Ball(drag=True)
    h_top, v_top = bd.state(0.02, 2.0, float(bd.rise(2.0)[0]))
    assert abs(v_top) < 1e-12 and bd.apex(0.02, 2.0) == pytest.approx(h_top, abs=1e-13)
    assert bd.apex(0.02, 2.0) < b.apex(0.02, 2.0)


@given(vl=st.floats(-2, 2), vb=st.floats(-5, 1), e=st.floats(0, 1), r=st.floats(1e-4, 10))
@settings(max_examples=200, deadline=None)
def test_eq12_conserves_momentum_and_restitution(vl, vb, e, r):
    # M V_L + m V_b = M V_L' + m V_ba ; V_ba - V_L' = -e (V_b - V_L)
    vba = impact(vl, vb, e, r)
    vl2 = vl + r * (vb - vba)  # the free plate's speed after the hit, from the momentum balance
    assert vl + r * vb == pytest.approx(float(vl2) + r * vba, abs=1e-9)
    assert vba - float(vl2) == pytest.approx(-e * (vb - vl), abs=1e-9)


def test_eq12_tends_to_eq13_for_a_heavy_plate():
    vl, vb, e = 0.45, -2.1, 0.65
    eq13 = (1 + e) * vl - e * vb  # Eq. 13 as printed
    errs = [abs(impact(vl, vb, e, r) - eq13) for r in (1e-1, 1e-2, 1e-3, 1e-4)]
    assert errs[-1] < 1e-3 and all(b < a / 5 for a, b in zip(errs, errs[1:], strict=False))
    assert impact(vl, vb, e, 0.0) == pytest.approx(eq13, rel=1e-15)
    # heavy ball (the paper's literal "M << m") does NOT give Eq. 13: the ball keeps its speed
    assert impact(vl, vb, e, 1e6) == pytest.approx(vb, abs=1e-5)


def test_restitution_energy_for_a_plate_at_rest():
    # plate at rest: bounce speed e |v|, so height ratio e^2 and interval ratio e
    v_in = -math.sqrt(2 * G * 0.3)
    v_out = impact(0.0, v_in, 0.65)
    assert v_out == pytest.approx(0.65 * abs(v_in))
    assert Ball().apex(0.0, v_out) == pytest.approx(0.65**2 * 0.3)


def test_flight_relations_eq11_14_16():
    v = launch_speed(0.25, 0.029)
    assert Ball().apex(0.029, v) == pytest.approx(0.25)
    assert flight_time(v, 0.029, 0.029) == pytest.approx(desired_interval(0.25, 0.029))
    T = flight_time(2.2, 0.02, 0.029)
    h, _ = Ball().state(0.02, 2.2, T)
    assert h == pytest.approx(0.029, abs=1e-12)
    v_out, v_in = flight_from_interval(T, 0.02, 0.029)
    assert v_out == pytest.approx(2.2) and v_in == pytest.approx(2.2 - G * T)
    assert math.isnan(flight_time(0.1, 0.0, 0.5))  # the ball never comes down to 0.5 m
    assert math.isnan(launch_speed(0.01, 0.029))  # an apex below the hit height
    assert Ball().apex(0.029, launch_speed(0.25, 0.029)) == pytest.approx(0.25)
    assert Ball().apex(0.1, -2.0) == 0.1  # a falling ball's highest point is where it is


@pytest.mark.parametrize("bad, word", [({"mass": -1}, "Ball.mass"), ({"cd": -0.1}, "Ball.cd"),
                                       ({"g": float("nan")}, "Ball.g"), ({"drag": "yes"}, "Ball.drag")])
def test_bad_parameters(bad, word):
    with pytest.raises(LifterError, match=word):
        Ball(**bad)
