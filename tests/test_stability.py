"""Chapter 7: open-loop period-1 theory, the exact impact map and Controller 1's bounce map."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from lifter_lib import LifterError, Linkage
from lifter_lib import stability as st
from lifter_lib.control.controller1 import Controller1Params
from lifter_lib.sim import preset, simulate
from lifter_lib.stability.fits import _fit_linear_map, _states_from_hits
from lifter_lib.stability.open_loop import crank_period1, schaal_atkeson_bounds

LK = Linkage()
G = 9.81


def test_schaal_atkeson_and_holmes_numbers():
    lo, hi = schaal_atkeson_bounds(0.65)
    assert hi == 0.0
    assert lo == pytest.approx(-2 * G * (1 + 0.65**2) / 1.65**2, rel=1e-14)
    assert lo == pytest.approx(-10.25, abs=0.01)  # docs/paper-notes.md: about -10.25 m/s^2
    g_lo, g_hi = st.holmes_window(0.65)
    assert g_lo == pytest.approx(0.666, abs=1e-3) and g_hi == pytest.approx(1.24, abs=5e-3)


@pytest.mark.parametrize("A", [-12.0, -5.0, 0.0, 3.0])
def test_impact_jacobian_area_and_trace(A):
    e = 0.63
    J = st.impact_jacobian(e, A)
    assert np.linalg.det(J) == pytest.approx(e * e, rel=1e-12)
    assert np.trace(J) == pytest.approx(1 + e * e + (1 + e) ** 2 * A / G, rel=1e-12)
    lam = np.abs(np.linalg.eigvals(J))
    lo, hi = schaal_atkeson_bounds(e)
    assert (np.max(lam) < 1) == (lo < A < hi)


def _impact_step(t, v, omega, e, th0=0.0):
    """An independent one-hit map (scalar brentq): hit at time t, ball leaves with v."""
    Y = lambda tt: float(LK.displacement(th0 + omega * tt))  # noqa: E731
    Yc = Y(t)
    gap = lambda tau: Yc + v * tau - 0.5 * G * tau * tau - Y(t + tau)  # noqa: E731
    taus = np.linspace(1e-4, 2 * v / G + 0.2, 4000)
    gv = np.array([gap(x) for x in taus])
    i = int(np.argmax(gv < 0))
    tau = brentq(gap, taus[i - 1], taus[i], xtol=1e-15)
    tn = t + tau
    vpl = float(LK.dheight(th0 + omega * tn)) * omega
    return tn, (1 + e) * vpl - e * (v - G * tau)


def test_crank_period1_eigenvalues_match_a_finite_difference_impact_map():
    e, w = 0.63, 19.0
    orbits = crank_period1(w, e)
    assert len(orbits) == 2
    o = orbits[1]
    assert o.stable and not orbits[0].stable
    t0 = o.theta / w
    tn, vn = _impact_step(t0, o.ball_speed, w, e)
    assert tn - t0 == pytest.approx(2 * math.pi / w, abs=1e-10)
    assert vn == pytest.approx(o.ball_speed, abs=1e-9)
    h = 1e-6
    J = np.empty((2, 2))
    for j, d in enumerate(((h, 0.0), (0.0, h))):
        p = _impact_step(t0 + d[0], o.ball_speed + d[1], w, e)
        m = _impact_step(t0 - d[0], o.ball_speed - d[1], w, e)
        J[:, j] = [(p[0] - m[0]) / (2 * h), (p[1] - m[1]) / (2 * h)]
    lam_fd = np.sort_complex(np.linalg.eigvals(J))
    assert np.allclose(lam_fd, np.sort_complex(o.eigenvalues), atol=1e-5)


def test_crank_window_ends_are_where_eigenvalues_leave_the_unit_circle():
    w_lo, w_hi = st.crank_window(0.63)
    assert 15.5 < w_lo < w_hi < 22
    assert crank_period1(w_lo - 0.01, 0.63) == []
    assert crank_period1(w_lo + 0.01, 0.63)[-1].stable
    assert crank_period1(w_hi - 0.01, 0.63)[-1].stable
    hi = crank_period1(w_hi + 0.01, 0.63)[-1]
    assert not hi.stable and np.min(hi.eigenvalues.real) < -1
    assert hi.plate_accel < schaal_atkeson_bounds(0.63)[0]


def test_impact_map_reproduces_the_simulators_open_loop_hits():
    r = simulate(preset("open-loop"))
    c = r.collisions
    n = len(c)
    scan = st.open_loop_apexes([19.0], e=0.63, release_height=0.15, transient=0, keep=n)
    assert np.max(np.abs(scan.hit_time[0] - c.time)) < 1e-9
    assert np.max(np.abs(scan.apex[0] - c.apex)) < 1e-9


def test_simulated_window_matches_the_predicted_one():
    w_lo, w_hi = st.crank_window(0.63)
    w = np.concatenate([np.arange(15.8, 16.6, 0.1), np.arange(20.7, 21.5, 0.1)])
    R = np.array([st.orbit_release(x, 0.63) for x in w])
    scan = st.open_loop_apexes(w, e=0.63, release_height=R[:, 0], theta0=R[:, 1], transient=300)
    p1 = w[scan.period == 1]
    assert abs(p1.min() - w_lo) <= 0.11 and abs(p1.max() - w_hi) <= 0.11
    # beyond the upper end the orbit has doubled
    assert np.all(scan.period[w > w_hi + 0.05] != 1)


def test_bad_inputs_raise():
    with pytest.raises(LifterError):
        crank_period1(-1.0)
    with pytest.raises(LifterError):
        st.holmes_window(1.0)
    with pytest.raises(LifterError):
        st.open_loop_apexes([0.0])


# ----- Controller 1 ------------------------------------------------------------------------------
def test_fixed_point_reaches_Hr_with_both_integrators():
    a = st.analyse_loop(st.LoopSetup(Hr=0.25))
    assert a.apex == pytest.approx(0.25, abs=1e-9)
    assert a.hit_height == pytest.approx(LK.stroke / 2, abs=1e-9)
    assert a.spectral_radius < 1


def test_section5_gains_diverge_as_plate_corrections_and_converge_as_crank_corrections():
    crank, plate = (st.analyse_loop(st.LoopSetup(c1=Controller1Params(gain_units=u))).eigenvalues
                    for u in ("crank", "plate"))
    assert np.max(np.abs(crank)) < 1 < np.max(np.abs(plate))
    lg = st.loop_gains(st.LoopSetup(c1=Controller1Params(gain_units="plate")))
    assert 30 * lg.time == pytest.approx(10, rel=0.05)  # docs/paper-notes.md: about 10
    lc = st.loop_gains(st.LoopSetup())
    assert 30 * lc.time == pytest.approx(0.27, rel=0.05)  # docs/paper-notes.md: about 0.27


@pytest.mark.parametrize("units", ["crank", "plate"])
def test_decoupled_approximation_is_close_to_the_full_map(units):
    s = st.LoopSetup(c1=Controller1Params(gain_units=units))
    full = np.abs(st.analyse_loop(s).eigenvalues)[:3]
    t, h = st.loop_polynomials(s)
    approx = np.sort(np.abs(np.r_[np.roots(t), np.roots(h)]))[::-1][:3]
    assert np.allclose(full, approx, rtol=0.1)


def test_map_eigenvalues_match_those_fitted_from_the_simulator():
    c1 = Controller1Params()
    rng = np.random.default_rng(1)
    hr = ((0.0, 0.25),) + tuple((float(t), float(0.25 + rng.uniform(-0.01, 0.01))) for t in np.arange(3.0, 60.0, 3.0))
    from lifter_lib.sim import LiftingSetup

    r = simulate(LiftingSetup(duration=60.0, hr=hr, c1=c1))
    c = r.collisions
    X = _states_from_hits(c.measured_time, c.hit_height, c.plate_speed, c.ball_speed_before, c.Hr, c1)
    _, fitted = _fit_linear_map(X[10:], c.Hr[1:][10:])
    pred = st.analyse_loop(st.LoopSetup(c1=c1)).eigenvalues
    dominant = np.abs(pred) >= 0.3
    assert np.max(np.abs(np.abs(fitted[dominant]) - np.abs(pred[dominant]))) < 0.05


def test_chapter7_report_rows_hold():
    from lifter_lib.report import collect_claims

    rows = {c.id: c for c in collect_claims(chapter="07")}
    assert rows["controller1_map_vs_sim_max_eig_error"].holds
    assert rows["controller1_map_vs_sim_max_eig_error"].reproduced < 0.05
    w = rows["open_loop_window_crank_speed_rad_s"]
    assert w.holds and w.reproduced[0] < 19.0 < w.reproduced[1]  # the simulator's open-loop speed is inside


def test_coast_option():
    with pytest.raises(LifterError):
        st.LoopSetup(coast_alpha=-1.0)
    ideal = st.analyse_loop(st.LoopSetup(Hr=0.4, e_real=0.66)).eigenvalues
    coast = st.analyse_loop(st.LoopSetup(Hr=0.4, e_real=0.66, coast_alpha=0.6)).eigenvalues
    assert np.allclose(np.abs(ideal), np.abs(coast), atol=0.005)


def test_orbit_guess_leads_fsolve_to_the_fixed_point_of_analyse_loop():
    """The student's door (Exercise 7.5): fsolve from st.orbit_guess finds analyse_loop's fixed point."""
    from scipy.optimize import fsolve

    from lifter_lib import stability as st_
    from lifter_lib.stability.bounce_map import bounce_map

    for setup in (st_.LoopSetup(), st_.LoopSetup(Hr=0.4, e_real=0.6)):
        x = fsolve(lambda z, s=setup: bounce_map(z, s) - z, st_.orbit_guess(setup), xtol=1e-12)
        assert np.allclose(x, st_.analyse_loop(setup).fixed_point, atol=1e-9)


def test_success_map_greys_the_runs_that_never_settle():
    import matplotlib

    matplotlib.use("Agg")
    from lifter_lib.plots import beyond

    b = np.array([[3.0, np.nan, 5.0], [np.nan, 2.0, 1.0]])
    ax = beyond.success_map([-0.1, 0.0, 0.1], [0.5, 1.0], b, x_label="e error", y_label="scale")
    assert ax.get_xlabel() == "e error" and ax.collections[0].get_array().mask.sum() == 2
