"""Controller 2 (Section 3): open loop, constant and shrinking horizon; the Section 3.3 presets."""

import math

import numpy as np
import pytest

from lifter_lib import report
from lifter_lib.control import rhc
from lifter_lib.control.min_energy import MinEnergyPlan
from lifter_lib.course import checks
from lifter_lib.errors import LifterError
from lifter_lib.machine.motor import Motor


def test_alpha_zero_rh_error_shrinks_with_ts():
    errs = []
    for ts in (0.01, 0.005, 0.0025, 0.00125):
        r = rhc.shrinking_horizon(Motor(alpha=0.0, ts=ts), (0, 0), 4 * math.pi, 5.3 * math.pi, 0.5, N=4)
        errs.append(abs(r.final_angle_error) + abs(r.final_speed_error))
    assert all(e1 > e2 for e1, e2 in zip(errs, errs[1:], strict=False))
    assert errs[-1] < 1e-4


def test_alpha_zero_start_hold_error_shrinks_with_ts():
    errs = [abs(rhc.shrinking_horizon(Motor(alpha=0.0, ts=ts), (0, 0), 12.0, 16.0, 0.5, N=4,
                                      hold="start").final_speed_error) for ts in (0.005, 0.0025, 0.00125)]
    assert errs[0] > errs[1] > errs[2]


def test_alpha_zero_open_loop_follows_the_plan():
    """Without model error the sampled open loop tracks Eqs. 7-8 (mid hold: speed exact at samples)."""
    m = Motor(alpha=0.0, ts=0.005)
    r = rhc.open_loop(m, (1.0, 2.0), 9.0, 5.0, 0.5)
    p = MinEnergyPlan(1.0, 2.0, 9.0, 5.0, 0.5)
    np.testing.assert_allclose(r.speed, p.speed(r.t), atol=1e-10)
    # holding the mid-sample value of a ramp of slope s moves y by s ts^3/12 less per sample
    slope = abs(p.input(1.0) - p.input(0.0))
    bound = len(r.u) * slope * m.ts**3 / 12
    assert np.max(np.abs(r.angle - p.position(r.t))) <= 1.01 * bound


def test_shrinking_horizon_without_model_error_reproduces_open_loop():
    m = Motor(alpha=0.0, ts=0.005)
    ol = rhc.open_loop(m, (0, 0), 12.0, 16.0, 0.5)
    sh = rhc.shrinking_horizon(m, (0, 0), 12.0, 16.0, 0.5, N=10)
    # only the sampling's tiny angle error (see above) is corrected, with gains ~1/tau^2 at the end
    np.testing.assert_allclose(sh.u[:80], ol.u[:80], atol=0.03)
    np.testing.assert_allclose(sh.u, ol.u, atol=0.01 * np.max(np.abs(ol.u)))


def test_replan_instants():
    r = rhc.FIG6.shrinking()
    np.testing.assert_allclose(r.replans, np.arange(10) * 0.05, atol=1e-12)
    assert len(rhc.FIG6.open_loop().replans) == 1
    # dh not a whole number of samples: the plan is recomputed at the next sample
    r = rhc.shrinking_horizon(Motor(ts=0.01), (0, 0), 12.0, 16.0, 0.5, N=4)
    np.testing.assert_allclose(r.replans, [0.0, 0.13, 0.25, 0.38], atol=1e-12)


def test_per_sample_controller_equals_batch():
    sc = rhc.FIG6
    batch = sc.shrinking(hold="mid")
    c = rhc.Controller2(N=sc.N, a_model=sc.a, ts=sc.ts)
    c.start(0.0, sc.x0, sc.yT, sc.vT, sc.T)
    plant, x, us = sc.plant(), sc.x0.copy(), []
    for k in range(len(batch.u)):
        us.append(c.input(k * sc.ts, x))
        x = plant.step(x, us[-1])
    np.testing.assert_allclose(us, batch.u, rtol=1e-12)
    np.testing.assert_allclose(c.replans, batch.replans, atol=1e-12)


def test_per_sample_controller_equals_batch_when_dh_is_not_whole_samples():
    plant = Motor(alpha=0.3, ts=0.01)
    batch = rhc.shrinking_horizon(plant, (0, 0), 12.0, 16.0, 0.5, N=4)
    c = rhc.Controller2(N=4, a_model=1.0, ts=0.01)
    c.start(0.0, (0, 0), 12.0, 16.0, 0.5)
    x, us = np.zeros(2), []
    for k in range(50):
        us.append(c.input(k * 0.01, x))
        x = plant.step(x, us[-1])
    np.testing.assert_allclose(us, batch.u, rtol=1e-12)


def test_fig6_fig7_shapes_of_the_claims():
    ol, rh = rhc.FIG6.open_loop(), rhc.FIG6.shrinking()
    assert abs(ol.final_speed_error) > 3 * abs(rh.final_speed_error)
    r4, r10 = rhc.FIG7.shrinking(N=4), rhc.FIG7.shrinking(N=10)
    assert abs(r4.final_speed_error) < 0.06 * rhc.FIG7.vT
    assert abs(r10.final_speed_error) < abs(r4.final_speed_error)
    assert abs(r10.last_interval_slope) > abs(r4.last_interval_slope)


def test_last_interval_slope_is_minus_a_C1():
    r = rhc.FIG7.with_(alpha=0.0).open_loop()
    C1, _ = MinEnergyPlan(0, 0, rhc.FIG7.yT, rhc.FIG7.vT, 0.5).C
    assert r.last_interval_slope == pytest.approx(-C1, rel=1e-9)


def test_pi_choice_scales_errors_linearly():
    a = rhc.FIG6.shrinking().final_speed_error
    b = rhc.FIG6.with_(pi=math.pi).shrinking().final_speed_error
    assert b / a == pytest.approx(math.pi / 3.14, rel=1e-9)


def test_angles_and_speeds_do_not_depend_on_a():
    r1 = rhc.FIG6.shrinking()
    r5 = rhc.FIG6.with_(a=5.0).shrinking()
    np.testing.assert_allclose(r5.speed, r1.speed, rtol=1e-9)
    np.testing.assert_allclose(r5.angle, r1.angle, rtol=1e-9)
    np.testing.assert_allclose(r5.u, r1.u / 5, rtol=1e-9)


def test_constant_horizon_misses_the_designated_time():
    ch = rhc.FIG6.constant()
    assert abs(ch.final_speed_error) > abs(rhc.FIG6.shrinking().final_speed_error)
    np.testing.assert_allclose(ch.replans, np.arange(10) * 0.05, atol=1e-12)


m = Motor()


@pytest.mark.parametrize("call, word", [
    (lambda: rhc.shrinking_horizon(m, (0, 0), 1, 1, 0.5, N=0), "division number N"),
    (lambda: rhc.shrinking_horizon(m, (0, 0), 1, 1, 0.5, N=2.5), "division number N"),
    (lambda: rhc.shrinking_horizon(m, (0, 0), 1, 1, 0.5, N=100), "update interval dh"),
    (lambda: rhc.shrinking_horizon(m, (0, 0), 1, 1, 0.5, N=200), "sampling time ts"),
    (lambda: rhc.constant_horizon(m, (0, 0), 1, 1, 0.5, dh=0.005), "update interval dh"),
    (lambda: rhc.constant_horizon(m, (0, 0), 1, 1, 0.5, dh=-1), "update interval dh"),
    (lambda: rhc.constant_horizon(m, (0, 0), 1, 1, 0.5, dh=0.1, horizon=0.05), "horizon"),
    (lambda: rhc.open_loop(m, (0, 0), 1, 1, 0.0), "horizon T"),
    (lambda: rhc.open_loop(m, (0, 0), 1, 1, float("nan")), "horizon T"),
    (lambda: rhc.open_loop(m, (0, 0), 1, 1, 0.5012), "whole number of samples ts"),
    (lambda: rhc.open_loop(m, (0, np.nan), 1, 1, 0.5), "x0"),
    (lambda: rhc.open_loop(m, (0, 0), np.inf, 1, 0.5), "yT"),
    (lambda: rhc.open_loop(m, (0, 0), 1, 1, 0.5, hold="end"), "hold"),
    (lambda: rhc.open_loop(m, (0, 0), 1, 1, 0.5, a_model=0), "a_model"),
    (lambda: rhc.open_loop(Motor(ts=0), (0, 0), 1, 1, 0.5), "Motor.ts"),
    (lambda: rhc.FIG6.with_(N=100), "update interval dh"),
    (lambda: rhc.FIG6.with_(ts=0.0), "ts"),
    (lambda: rhc.Controller2(N=0), "division number N"),
    (lambda: rhc.Controller2(ts=0), "ts"),
    (lambda: rhc.Controller2().start(1.0, (0, 0), 1, 1, 0.5), "target time"),
])
def test_invalid_arguments_name_the_problem(call, word):
    with pytest.raises(LifterError, match=word):
        call()


def test_report_rows():
    rows = {c.id: c for c in report.collect_claims()}
    for key in ("fig6_final_speed_error_classical", "fig6_final_speed_error_rh", "fig7_final_speed_error_n4",
                "fig7_final_speed_error_n10", "fig7_last_interval_input_slope_ratio"):
        assert rows[key].holds, rows[key]
        assert rows[key].chapter == "03"
    assert rows["fig6_final_speed_error_classical"].reproduced == pytest.approx(
        rhc.FIG6.open_loop().final_speed_error, abs=1e-4)


def test_checks():
    assert checks.check("3.1", 10, 6 / 0.05**2)
    assert not checks.check("3.1", 10, -6 / 0.05**2)
    assert checks.check("2.2", 0.5)
    p = MinEnergyPlan(*rhc.FIG7.x0, rhc.FIG7.yT, rhc.FIG7.vT, 0.5)
    t = np.linspace(0, 0.5, 200001)
    assert checks.check("2.1", np.trapezoid(p.input(t) ** 2, t))
    assert not checks.check("2.1", 2 * p.energy)


def test_widget_settings_out_of_range_raise_a_message():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lifter_lib.widgets import control as wc

    with pytest.raises(LifterError, match="dh"):
        wc.rhc_runs(N=200)
    with pytest.raises(LifterError, match="whole number of samples"):
        wc.rhc_runs(T=0.52, ts_ms=25.0)
    with pytest.raises(LifterError):
        wc.division_runs(N_large=150)
    assert wc.open_loop_runs(alpha=1.0)[0]
    for app in (wc.rhc_app(), wc.division_app(), wc.open_loop_app()):
        # cheap views: their sliders redraw while dragging (lifter_lib.widgets merges the moves)
        assert all(c.continuous_update for c in app.controls.values() if hasattr(c, "max"))
        assert all("[" in c.description for c in app.controls.values() if hasattr(c, "max"))
    plt.close("all")


def test_inputs_up_to_the_next_update_equal_the_sample_by_sample_inputs():
    sc = rhc.FIG7
    Ad, Bd = sc.plant().discrete
    one = rhc.Controller2(N=4, a_model=sc.a, ts=sc.ts)
    win = rhc.Controller2(N=4, a_model=sc.a, ts=sc.ts)
    for c in (one, win):
        c.start(0.0, sc.x0, sc.yT, sc.vT, sc.T)
    x, buf = sc.x0.copy(), []
    for k in range(120):  # past the target time: the "hold-speed" zeros too
        if not buf:
            buf = win.inputs(k, 120 - k, x)
        u = buf.pop(0)
        assert u == one.input(k * sc.ts, x)
        x = Ad @ x + Bd * u
    assert one.replans == win.replans and len(one.replans) == 4


def test_updates_due_counts_the_same_for_floats_and_arrays():
    t = np.linspace(-0.1, 0.6, 71)
    arr = rhc.updates_due(t, 0.0, 0.125, 4)
    assert [rhc.updates_due(float(x), 0.0, 0.125, 4) for x in t] == arr.tolist()
    assert arr.min() == 0 and arr.max() == 4
    assert rhc.updates_due(0.125 - 1e-10, 0.0, 0.125, 4) == 2  # within 1 ns counts as reached
