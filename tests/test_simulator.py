"""The hybrid ball-plate simulator (lifter_lib.sim.simulator) against independent computations."""

import importlib.util
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from lifter_lib.ball import Ball, G
from lifter_lib.ball.hits import next_hit
from lifter_lib.cli import main
from lifter_lib.control.controller1 import next_targets
from lifter_lib.errors import LifterError
from lifter_lib.machine.linkage import Linkage
from lifter_lib.machine.motor import Motor
from lifter_lib.sim import LiftingSetup, phase_peak_errors, preset, simulate
from lifter_lib.sim.stages import LostReason

ROOT = Path(__file__).resolve().parents[1]
LK = Linkage()


def _bench():
    spec = importlib.util.spec_from_file_location("bench_simulation", ROOT / "bench" / "simulation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_first_hit_of_a_drop_on_a_plate_at_rest():
    r = simulate(preset("fig11", duration=0.5))
    assert r.collisions.time[0] == pytest.approx(math.sqrt(2 * 0.65 / G), abs=1e-9)
    assert r.collisions.hit_height[0] == pytest.approx(0.0, abs=1e-12)
    assert r.collisions.ball_speed_after[0] == pytest.approx(0.63 * math.sqrt(2 * G * 0.65), rel=1e-9)


def test_drop_with_drag_against_an_ode_solver():
    b = Ball(drag=True)
    r = simulate(preset("fig11", duration=0.5, ball=b))

    def hit(t, y):
        return y[0]

    hit.terminal = True
    sol = solve_ivp(lambda t, y: [y[1], -b.g - b.k * y[1] * abs(y[1])], (0, 1), [0.65, 0.0],
                    events=hit, rtol=1e-12, atol=1e-14)
    assert r.collisions.time[0] == pytest.approx(sol.t_events[0][0], abs=1e-8)
    assert r.collisions.time[0] > math.sqrt(2 * 0.65 / G)


def test_bouncing_on_a_plate_at_rest_obeys_the_drop_test_relations():
    # open control at zero speed: the plate rests at its lowest point; T(k+1) = e T(k), apex g T^2/8
    r = simulate(preset("open-loop", crank_speed=0.0, release_height=0.3, duration=1.5))
    c = r.collisions
    T = np.diff(c.time)[:6]
    np.testing.assert_allclose(T[1:] / T[:-1], 0.63, rtol=1e-7)
    np.testing.assert_allclose(c.apex[:6], G * T**2 / 8, rtol=1e-7)


def test_first_hit_with_a_constant_crank_speed_against_brentq_on_eq1():
    w, th0 = 19.0, 0.3
    r = simulate(preset("open-loop", crank_speed=w, theta0=th0, release_height=0.3, duration=0.5))
    # independent: the crank turns at exactly w (u = alpha w / a holds the speed); numpy Eq. 1
    gap = lambda t: 0.3 - G * t * t / 2 - LK.displacement(th0 + w * t)  # noqa: E731
    grid = np.linspace(0, 0.5, 50001)
    vals = np.array([gap(t) for t in grid])
    i = int(np.argmax(vals <= 0))
    t_ref = brentq(gap, grid[i - 1], grid[i], xtol=1e-14)
    assert r.collisions.time[0] == pytest.approx(t_ref, abs=1e-9)
    np.testing.assert_allclose(r.crank_speed, w, rtol=1e-12)


def test_motor_inside_the_simulator_is_the_exact_zoh_plant():
    r = simulate(preset("fig11", duration=3.0))
    x = r.setup.motor.simulate((r.crank_angle[0], r.crank_speed[0]), r.u)
    np.testing.assert_allclose(x[:-1, 0], r.crank_angle, atol=1e-9)
    np.testing.assert_allclose(x[:-1, 1], r.crank_speed, atol=1e-9)


def test_collision_times_match_solve_ivp_with_events():
    setup = preset("fig11", duration=3.0)
    ref = _bench().solve_ivp_run(setup)
    ours = simulate(setup).collisions.time
    assert len(ref) == len(ours) >= 5
    np.testing.assert_allclose(ours, ref, atol=1e-8)


def test_collision_table_is_consistent():
    r = simulate(preset("fig10"))
    c = r.collisions
    np.testing.assert_array_equal(c.actual_next_time[:-1], c.time[1:])
    assert math.isnan(c.actual_next_time[-1])
    np.testing.assert_allclose(r.ball_at(c.time + 1e-12), c.hit_height, atol=1e-9)
    np.testing.assert_allclose(c.apex[1:], c.hit_height[1:] + c.ball_speed_after[1:] ** 2 / (2 * G), rtol=1e-12)
    assert np.all(c.ball_speed_after > c.plate_speed)
    # the ball never goes through the plate at the sample instants
    assert np.all(r.ball_height - r.plate_height > -1e-9)
    # Controller 1's prediction error is small (ms) but not zero: the nominal e is wrong
    err = (c.predicted_next_time - c.actual_next_time)[1:-1]
    assert np.all(np.abs(err) < 0.03) and np.mean(err) > 0


def test_microphone_quantisation_and_jitter():
    r = simulate(preset("fig11", duration=3.0, mic_rate=44100.0))
    d = r.collisions.measured_time - r.collisions.time
    assert np.all(d >= -1e-12) and np.all(d < 1 / 44100 + 1e-12)
    rj = simulate(preset("fig11", duration=3.0, mic_jitter=1e-4, seed=3))
    assert np.std(rj.collisions.measured_time - rj.collisions.time) > 0
    assert rj.status == "lifting"


@pytest.mark.parametrize("name", ["fig9", "fig10", "fig11", "open-loop"])
def test_presets_lift(name):
    r = simulate(preset(name))
    assert r.status == "lifting" and len(r.collisions) > 15


def test_feedback_improves_in_the_papers_order():
    e = {n: [x for _, _, x in phase_peak_errors(simulate(preset(n)))] for n in ("fig9", "fig10", "fig11")}
    for i in range(2):
        assert e["fig9"][i] > e["fig10"][i] > abs(e["fig11"][i]) > 0


def test_gains_read_as_plate_corrections_diverge():
    s = preset("fig11")
    r = simulate(replace(s, c1=replace(s.c1, gain_units="plate")))
    c = r.collisions
    assert r.status == "lost" or np.max(np.abs(c.apex[3:] - 0.25)) > 0.1


def test_open_loop_peaks_settle():
    c = simulate(preset("open-loop")).collisions
    assert np.ptp(c.apex[-10:]) < 1e-3
    # one crank revolution per bounce
    np.testing.assert_allclose(np.diff(c.time[-5:]), 2 * np.pi / 19.0, rtol=1e-4)


def test_bad_setups():
    with pytest.raises(LifterError, match="unknown preset"):
        preset("fig12")
    with pytest.raises(LifterError, match="Hr"):
        LiftingSetup(hr=((0.0, 0.01),))
    with pytest.raises(LifterError, match="duration"):
        LiftingSetup(duration=-1)
    with pytest.raises(LifterError, match="N must be"):
        LiftingSetup(N=0)
    with pytest.raises(LifterError, match="controller"):
        LiftingSetup(controller="pid")


# ----- the CLI -------------------------------------------------------------------------------------
def test_cli_simulate_json(capsys):
    assert main(["simulate", "--preset", "fig11", "--duration", "3", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "lifting" and len(d["collisions"]) >= 5
    assert {"time", "hit_height", "apex"} <= set(d["collisions"][0])


def test_cli_simulate_table_hr_and_plot(capsys, tmp_path):
    out = tmp_path / "run.png"
    assert main(["simulate", "--preset", "fig9", "--duration", "4", "--hr", "0.3", "--plot", str(out)]) == 0
    assert out.stat().st_size > 1000 and "Hr 0.3 m" in capsys.readouterr().out
    assert main(["simulate", "--preset", "fig9", "--duration", "1", "--plot", str(out)]) == 2
    assert "exists" in capsys.readouterr().err


@pytest.mark.parametrize("argv, words", [
    (["simulate", "--preset", "nope"], "unknown preset"),
    (["simulate"], "required"),
    (["simulate", "--preset", "fig9", "--duration", "-2"], "--duration"),
    (["simulate", "--preset", "fig9", "--duration", "abc"], "invalid float"),
    (["simulate", "--preset", "fig9", "--hr", "0.01"], "Hr"),
])
def test_cli_bad_options(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1


def test_a_grazing_touch_inside_one_sample_is_found():
    # The plate reaches its top 1 ms after the release and then falls away faster than g
    # (25 rad/s), so the gap is positive at both ends of the first sample and dips below 0 inside.
    w, t1, delta = 25.0, 1e-3, 5e-6
    th0 = LK.theta_top - w * t1
    h0 = LK.stroke + delta
    gap = lambda t: h0 - G * t * t / 2 - LK.displacement(th0 + w * t)  # noqa: E731
    assert gap(0.0) > 0 and gap(0.005) > 0
    grid = np.linspace(0, 0.005, 50001)
    vals = np.array([gap(t) for t in grid])
    assert vals.min() < 0
    i = int(np.argmax(vals <= 0))
    t_ref = brentq(gap, grid[i - 1], grid[i], xtol=1e-15)
    r = simulate(preset("open-loop", crank_speed=w, theta0=th0, release_height=h0, duration=0.05))
    assert r.collisions.time[0] == pytest.approx(t_ref, abs=1e-9)


def test_controller1_is_a_plain_callable():
    calls = []

    def mine(state, meas, params):
        calls.append(meas.t)
        return next_targets(state, meas, params)

    base, own = simulate(preset("fig11", duration=4.0)), simulate(preset("fig11", duration=4.0), controller1=mine)
    assert len(calls) == len(own.collisions) and np.array_equal(base.collisions.time, own.collisions.time)


def test_a_controller1_that_returns_nan_or_refuses_loses_the_run_with_a_reason():
    def nan_targets(state, meas, params):
        tg, st = next_targets(state, meas, params)
        return replace(tg, Vm_ref=float("nan")), st

    def refuses(state, meas, params):
        raise LifterError("my controller does not like this hit")

    r = simulate(preset("fig11", duration=4.0), controller1=nan_targets)
    assert r.status == "lost" and r.lost_code == LostReason.BAD_TARGETS and "not finite" in r.lost_reason
    r = simulate(preset("fig11", duration=4.0), controller1=refuses)
    assert r.status == "lost" and "does not like" in r.lost_reason
    with pytest.raises(LifterError, match="controller1 must be a function"):
        simulate(preset("fig11"), controller1=42)


def test_open_control_with_the_crank_at_rest_ends_resting():
    r = simulate(preset("open-loop", crank_speed=0.0, release_height=0.65, duration=3.0))
    assert r.status == "resting" and r.lost_time is None
    late = r.t > r.collisions.time[-1] + 0.01
    assert np.allclose(r.ball_height[late], r.plate_height[late])  # it rides the (still) plate


# ----- an honest status: fewer than two hits is not lifting ------------------------------------------
def test_a_run_that_ends_before_the_first_hit_is_not_hit():
    r = simulate(preset("open-loop", duration=0.1))
    assert r.status == "not hit" and len(r.collisions) == 0 and r.lost_time is None
    assert r.describe() == "not hit: the ball never met the plate in the 0.1 s simulated"


def test_a_flight_with_gravity_the_wrong_way_is_never_hit():
    def upward(h0, v0, t):  # the ball falls up: it never comes back to the plate
        return h0 + v0 * t + 0.5 * G * t * t, v0 + G * t

    r = simulate(preset("fig11", duration=3.0), flight=upward)
    assert r.status == "not hit" and len(r.collisions) == 0


def test_a_run_with_one_hit_is_hit_once():
    r = simulate(preset("fig11", duration=0.5))
    assert len(r.collisions) == 1 and r.status == "hit once"
    assert r.describe().startswith(f"hit once: one hit at {r.collisions.time[0]:.3f} s")
    assert simulate(preset("fig11", duration=1.0)).status == "lifting"  # two hits


def test_the_cli_says_what_happened(capsys):
    assert main(["simulate", "--preset", "open-loop", "--duration", "0.1"]) == 0
    assert "preset open-loop: not hit: the ball never met the plate" in capsys.readouterr().out
    assert main(["simulate", "--preset", "fig11", "--duration", "0.5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "hit once"


@pytest.mark.parametrize("setup", [preset("fig11"), preset("fig9"), preset("open-loop"),
                                   preset("fig11", motor=Motor(ts=0.002), N=10), preset("fig11", motor=Motor(alpha=0.0))],
                         ids=["fig11", "fig9", "open-loop", "ts2-N10", "alpha0"])
def test_samples_the_bounds_skip_hold_no_hit(setup):
    # a hit finder of one's own turns the bounds off: every sample is searched, and finds the same run
    skipped, searched = simulate(setup), simulate(setup, next_hit=next_hit)
    assert skipped.status == searched.status == "lifting"
    np.testing.assert_array_equal(skipped.collisions.time, searched.collisions.time)
    np.testing.assert_array_equal(skipped.u, searched.u)
