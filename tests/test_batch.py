"""Chapter 7: the batched simulator gives the scalar simulator's collision tables."""

from dataclasses import replace

import numpy as np
import pytest

from lifter_lib import LifterError
from lifter_lib.ball import Ball
from lifter_lib.control.controller1 import (
    Controller1Params,
    Controller1State,
    Measurement,
    next_targets,
)
from lifter_lib.control.controller1 import step as controller1_step
from lifter_lib.robustness import reach_bounces
from lifter_lib.sim import preset, simulate
from lifter_lib.sim.batch import simulate_batch, vary

BASE = preset("fig11")


def _setups():
    s = [
        BASE,
        replace(BASE, e_real=0.60, c1=replace(BASE.c1, Kp=20.0, Ki=2.0)),
        replace(BASE, motor=replace(BASE.motor, alpha=0.6), a_model=0.8),
        replace(BASE, mic_jitter=5e-4, pot_noise=2e-4, seed=7),
        replace(BASE, motor=replace(BASE.motor, u_max=100.0), mass_ratio_real=0.05),
        replace(BASE, c1=BASE.c1.without_feedback(), release_height=0.5, theta0=-1.0),
    ]
    return s


def test_same_collision_tables_as_the_scalar_simulator():
    setups = _setups()
    B = simulate_batch(setups)
    for i, s in enumerate(setups):
        r = simulate(replace(s, xtol=1e-14))
        c = B.collisions(i)
        assert r.status == ("lost" if B.lost[i] else "lifting")
        assert len(c) == len(r.collisions) > 20
        for name in ("time", "measured_time", "predicted_next_time"):
            a, b = getattr(c, name), getattr(r.collisions, name)
            assert np.array_equal(np.isnan(a), np.isnan(b))
            assert np.nanmax(np.abs(a - b)) < 1e-9, (i, name)
        for name in ("hit_height", "plate_speed", "ball_speed_after", "apex", "Y_ref", "V_ref", "Hr"):
            a, b = getattr(c, name), getattr(r.collisions, name)
            assert np.nanmax(np.abs(a - b)) < 1e-7, (i, name)


def test_a_lost_run_is_lost_for_the_same_reason():
    s = replace(BASE, c1=replace(BASE.c1, gain_units="plate"))
    r = simulate(replace(s, xtol=1e-14))
    B = simulate_batch([s, BASE])
    assert r.status == "lost" and B.lost[0] and not B.lost[1]
    assert "ceiling" in r.lost_reason and "ceiling" in B.lost_reason(0)
    assert len(B.collisions(0)) == len(r.collisions)
    assert B.lost_time[0] == pytest.approx(r.lost_time, abs=1e-6)


def test_controller1_step_equals_next_targets():
    rng = np.random.default_rng(3)
    n = 200
    c1 = Controller1Params()
    units = rng.random(n) < 0.5
    Y = rng.uniform(0.01, 0.05, n)
    args = dict(k=rng.integers(0, 3, n), t_last=np.zeros(n), y_last=rng.uniform(0.0, 0.05, n),
                sum_eT=rng.normal(0, 0.02, n), sum_ey=rng.normal(0, 0.005, n))
    t = rng.uniform(0.38, 0.46, n)
    vpl = rng.uniform(0.3, 0.6, n)
    theta = rng.uniform(-1, 0.5, n) + 2 * np.pi * rng.integers(0, 20, n)
    omega = rng.uniform(12, 20, n)
    Hr = rng.uniform(0.2, 0.45, n)
    gains = dict(Kp=rng.uniform(0, 40, n), Ki=rng.uniform(0, 5, n), Kpy=rng.uniform(0, 12, n),
                 Kiy=rng.uniform(0, 6, n), e=rng.uniform(0.55, 0.7, n))
    out = controller1_step(args["k"], args["t_last"], args["y_last"], args["sum_eT"], args["sum_ey"], t, Y, vpl,
                           theta, omega, Hr, plate_units=units, c1=c1, **gains)
    for i in range(n):
        p = replace(c1, gain_units="plate" if units[i] else "crank", **{k: float(v[i]) for k, v in gains.items()})
        st = Controller1State(int(args["k"][i]), 0.0, float(args["y_last"][i]), float(args["sum_eT"][i]),
                              float(args["sum_ey"][i]))
        try:
            tg, new = next_targets(st, Measurement(float(t[i]), float(Y[i]), float(vpl[i]), float(theta[i]),
                                                   float(omega[i]), float(Hr[i])), p)
        except LifterError:
            assert out["fail"][i] != 0
            continue
        assert out["fail"][i] == 0
        for key in ("t_hit", "Y_ref", "V_ref", "M_ref", "Vm_ref"):
            assert out[key][i] == pytest.approx(getattr(tg, key), rel=1e-12, abs=1e-12), key
        assert out["sum_eT"][i] == pytest.approx(new.sum_eT, abs=1e-15)


def test_progress_callback_and_input_delay():
    seen = []
    B0 = simulate_batch([BASE], progress=lambda d, n: seen.append((d, n)))
    assert seen[0][0] == 0 and seen[-1][0] == seen[-1][1] and len(seen) > 50
    assert all(b[0] >= a[0] for a, b in zip(seen, seen[1:], strict=False))
    same = simulate_batch([BASE], input_delay=0)
    assert np.array_equal(same.columns["time"], B0.columns["time"])
    late = simulate_batch([BASE], input_delay=2)
    assert not late.lost[0]
    assert np.max(np.abs(late.columns["time"][0, 5:20] - B0.columns["time"][0, 5:20])) > 1e-4


def test_vary_and_refusals():
    s = vary(BASE, e_real=[0.6, 0.62], Kp=[10, 20], alpha=[0.1, 0.2])
    assert [x.e_real for x in s] == [0.6, 0.62] and s[1].c1.Kp == 20 and s[0].motor.alpha == 0.1
    with pytest.raises(LifterError):
        vary(BASE, duration=[1.0])
    with pytest.raises(LifterError):
        vary(BASE, e_real=[0.6], Kp=[1, 2])
    with pytest.raises(LifterError):
        simulate_batch([BASE, replace(BASE, duration=8.0)])
    with pytest.raises(LifterError):
        simulate_batch([replace(BASE, ball=Ball(drag=True))])
    with pytest.raises(LifterError):
        simulate_batch([preset("open-loop")])
    with pytest.raises(LifterError):
        simulate_batch([BASE], input_delay=-1)


def test_summaries():
    B = simulate_batch([BASE, replace(BASE, c1=BASE.c1.without_feedback())])
    ap = B.steady_apex(6.0, 8.0)
    r = simulate(BASE)

    c = r.collisions
    assert ap[0] == pytest.approx(np.mean(c.apex[(c.apex_time >= 6.0) & (c.apex_time <= 8.0)]), abs=1e-9)
    n = [reach_bounces(c.apex, c.time, c.Hr, 0.25, 0.0, 0.02) for c in (B.collisions(0), B.collisions(1))]
    assert np.isfinite(n[0]) and np.isnan(n[1])  # without feedback the apex stays > 2 cm short
