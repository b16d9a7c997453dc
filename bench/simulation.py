"""Bench: the lifting simulator against a straightforward scipy.integrate.solve_ivp version.

Both run the same system -- the plant a/(s(s+alpha)) under a zero-order hold, the ball's flight,
the impact law, Controller 1 and Controller 2 -- for the 16 s Section 5 run (preset fig11). The
reference integrates the four ODEs (crank angle and speed, ball height and speed) with DOP853
(rtol 1e-12) sample by sample and finds each hit with solve_ivp's event detection on the gap
ball - plate; the library evaluates closed forms and root-finds the gap inside the samples where a
bound on the plate's rise does not already keep the ball above it.

Both sides are timed alike, interleaved: each round runs the library ``--repeat`` times and the
reference once, and the best time of each side over all rounds is kept (the fastest run is the one
least disturbed by other work on the machine). Prints the two best wall times, their ratio, the
ratio within each round, the ratio of the best CPU times (the process's own, which a busy machine
disturbs less: a long run is interrupted more often than a 5 ms one), the number of hits and the
largest difference between the two collision-time sequences; the last line is a JSON object.

    python bench/simulation.py [--repeat R] [--rounds N]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from lifter_lib.control.controller1 import Controller1State, Measurement, next_targets
from lifter_lib.control.rhc import Controller2
from lifter_lib.errors import LifterError
from lifter_lib.sim import preset, simulate


def solve_ivp_run(setup, rtol=1e-12, atol=1e-14):
    """Collision times of ``setup`` (Controller 1 only) integrated with solve_ivp and events."""
    lk = setup.linkage
    motor = setup.motor
    ts, alpha, a = motor.ts, motor.alpha, motor.a
    g, k_drag = setup.ball.g, setup.ball.k
    e, r = setup.e_real, setup.mass_ratio_real
    ctrl2 = Controller2(N=setup.N, a_model=setup.a_model or a, ts=ts, hold=setup.hold)
    state = Controller1State.at_release(0.0, setup.release_height)
    y = np.array([setup.theta_start, 0.0, setup.release_height, 0.0])

    def gap(t, y, u):
        return y[2] - lk.displacement(y[0])

    gap.terminal = True
    gap.direction = -1

    def rhs(t, y, u):
        return [y[1], -alpha * y[1] + a * u, y[3], -g - k_drag * y[3] * abs(y[3])]

    hits = []
    n = int(round(setup.duration / ts))
    for kk in range(n):
        t0, te = kk * ts, (kk + 1) * ts
        u = ctrl2.input(t0, y[:2])
        t = t0
        while True:
            sol = solve_ivp(rhs, (t, te), y, method="DOP853", rtol=rtol, atol=atol, events=gap, args=(u,))
            if sol.status == 1 and sol.t_events[0].size:
                tc = float(sol.t_events[0][0])
                yc = sol.y_events[0][0].copy()
                vpl = float(lk.dheight(yc[0])) * yc[1]
                yc[3] = ((1 + e) * vpl + (r - e) * yc[3]) / (1 + r)
                yc[2] = float(lk.displacement(yc[0]))
                hits.append(tc)
                try:
                    tg, state = next_targets(state, Measurement(tc, yc[2], vpl, yc[0], yc[1],
                                                                setup.hr_at(tc)), setup.c1)
                except LifterError:
                    return np.asarray(hits)
                ctrl2.start(te, yc[:2], tg.M_ref, tg.Vm_ref, tg.t_hit)
                y, t = yc, tc
                continue
            y = sol.y[:, -1]
            break
    return np.asarray(hits)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=20, help="runs of the library version per round")
    p.add_argument("--rounds", type=int, default=3, help="rounds, each with --repeat library runs and one reference run")
    args = p.parse_args(argv)
    repeat, rounds = max(1, args.repeat), max(1, args.rounds)
    setup = preset("fig11")
    simulate(setup)  # warm-up (imports, caches)
    per_round = []  # the library's best and the reference's time in each round, wall and CPU [s]
    for _ in range(rounds):
        best = cpu = math.inf
        for _ in range(repeat):
            t, c = time.perf_counter(), time.process_time()
            res = simulate(setup)
            best, cpu = min(best, time.perf_counter() - t), min(cpu, time.process_time() - c)
        t, c = time.perf_counter(), time.process_time()
        ref = solve_ivp_run(setup)
        per_round.append((best, time.perf_counter() - t, cpu, time.process_time() - c))
    best, t_ref, cpu, cpu_ref = (min(r[i] for r in per_round) for i in range(4))
    ratios = [r[1] / r[0] for r in per_round]
    ours = res.collisions.time
    m = min(len(ours), len(ref))
    diff = float(np.max(np.abs(ours[:m] - ref[:m]))) if m else math.nan
    print(f"lifter_lib.sim.simulator.simulate (fig11, 16 s, {len(ours)} hits): {best * 1e3:.2f} ms "
          f"(best of {repeat * rounds}, {rounds} rounds of {repeat})")
    print(f"solve_ivp DOP853 rtol 1e-12 with events ({len(ref)} hits): {t_ref * 1e3:.0f} ms (best of {rounds})")
    print(f"ratio {t_ref / best:.0f}x (within each round: {', '.join(f'{r:.0f}x' for r in ratios)}); "
          f"of the CPU times {cpu_ref / cpu:.0f}x ({cpu * 1e3:.2f} ms, {cpu_ref * 1e3:.0f} ms)")
    print(f"largest collision-time difference {diff:.3g} s")
    print(json.dumps({"lifter_s": best, "solve_ivp_s": t_ref, "ratio": t_ref / best, "round_ratios": ratios,
                      "lifter_cpu_s": cpu, "solve_ivp_cpu_s": cpu_ref, "ratio_cpu": cpu_ref / cpu,
                      "rounds": rounds, "repeat": repeat, "max_collision_time_diff_s": diff, "n_hits": len(ours),
                      "n_hits_solve_ivp": len(ref), "duration_s": setup.duration}))


if __name__ == "__main__":
    main()
