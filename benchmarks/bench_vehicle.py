"""Vehicle-model speed, measured in one run and printed as ratios.

1. Real-time factor (simulated s per wall s) of the two-track model (midsize_sedan, bakker1987)
   on a 10-s step steer (25 m/s, 0.03 rad at t = 1 s): solve_ivp (LSODA) and the fastest path,
   CasADi's cvodes over the whole grid. Accuracy: final state against a tight (1e-12) run.
2. Batch throughput (vehicle-seconds simulated per wall second) of the fixed-step batch
   integrator (ROS2, vehicle.simulate) at M = 1, 100, 10 000, at a step whose accuracy is checked
   in the same run: the final states (t = 10 s) of sampled cases within 1e-4 relative
   (componentwise, |x - x_ref| <= 1e-4 |x_ref|) of tight solve_ivp runs (LSODA, rtol = atol =
   1e-10) of the same cases. M = 10 000 runs 2 s of the manoeuvre (time); its sampled cases are
   checked to equal single-case runs at the same step (the batch is element-wise), so they carry
   the accuracy measured at M = 1 and 100. The same again with ``warm_start_loads=True`` (the
   load-transfer loop warm-started from the last stage: 2 tyre evaluations per wheel and stage
   instead of 3), with its own accuracy check.

Targets (issue 3): two-track >= 200x real time on one core; batch >= 1000 vehicle-s per wall s at
M = 10 000.
"""

from __future__ import annotations

import os
import time

import numpy as np

import vehicle

SPEED = 25.0
STEER = 0.03
STEP_TIME = 1.0
T_END = 10.0
BATCH_DT = 0.008
BATCH_T_END = {1: 10.0, 100: 10.0, 10000: float(os.environ.get("BENCH_VEHICLE_T_LARGE", 2.0))}


def _setup(**options):
    m = vehicle.two_track(vehicle.load("midsize_sedan"), **options)
    x0, u0 = m.straight_running(SPEED)
    return m, x0, m.longitudinal_command(u0)


def _relative(x, reference):
    return float(np.max(np.abs(x - reference) / np.abs(reference)))


def _reference(m, x0, force, steer, t_end, tight="solve_ivp"):
    before, after = m.control(0.0, force), m.control(steer, force)
    if tight == "solve_ivp":
        result = vehicle.simulate(m, x0, t_end, lambda t, x: after if t >= STEP_TIME else before,
                                  rtol=1e-10, atol=1e-10, t_eval=[0.0, t_end])
    else:
        grid = np.linspace(0.0, t_end, 1001)
        u = np.array([after if t >= STEP_TIME else before for t in grid]).T
        result = vehicle.simulate_casadi(m, x0, grid, u_grid=u, rtol=1e-12, atol=1e-12)
    assert result.success, result.message
    return result.final_state()


def real_time_factor():
    m, x0, force = _setup()
    before, after = m.control(0.0, force), m.control(STEER, force)

    def controller(t, x):
        return after if t >= STEP_TIME else before
    grid = np.linspace(0.0, T_END, 1001)
    u_grid = np.array([controller(t, None) for t in grid]).T
    reference = _reference(m, x0, force, STEER, T_END, tight="casadi")
    print(f"two-track, {T_END:g}-s step steer at {SPEED:g} m/s ({STEER} rad at {STEP_TIME} s)")
    rows = []
    for rtol in (1e-8, 1e-6):
        start = time.perf_counter()
        r = vehicle.simulate(m, x0, T_END, controller, rtol=rtol, atol=rtol)
        wall = time.perf_counter() - start
        rows.append((f"solve_ivp LSODA rtol={rtol:g}", wall, _relative(r.final_state(),
                                                                       reference)))
    for rtol in (1e-8, 1e-6):
        start = time.perf_counter()
        vehicle.simulate_casadi(m, x0, grid, u_grid=u_grid, rtol=rtol, atol=rtol)
        first = time.perf_counter() - start
        rows.append((f"CasADi cvodes rtol={rtol:g}, first call (builds)", first, None))
        start = time.perf_counter()
        r = vehicle.simulate_casadi(m, x0, grid, u_grid=u_grid, rtol=rtol, atol=rtol)
        wall = time.perf_counter() - start
        rows.append((f"CasADi cvodes rtol={rtol:g}, built", wall,
                     _relative(r.final_state(), reference)))
    for name, wall, error in rows:
        accuracy = "" if error is None else f"final-state error {error:.1e} rel."
        print(f"  {name:44s} {wall:8.3f} s wall  {T_END / wall:8.1f}x real time  "
              f"{accuracy}  (target >= 200x)")


def batch_throughput():
    m, x0, force = _setup()
    print(f"batch ROS2 at dt = {BATCH_DT} s, step steer; steer angles spread over "
          f"[0.01, {STEER}] rad across the cases")
    grouped = vehicle.two_track(vehicle.load("midsize_sedan"))
    grouped.group_tyre_calls = True
    runs = [(1, m, False), (100, m, False), (10000, m, False), (10000, grouped, False),
            (1, m, True), (100, m, True), (10000, m, True)]
    for M, m, warm in runs:
        if m is grouped:
            print("  with group_tyre_calls = True (the wheels sharing a tyre in one call):")
        if warm and M == 1:
            print("  with warm_start_loads = True (each stage's load-transfer loop starts from the"
                  " last stage's loads, one step):")
        t_end = BATCH_T_END[M]
        steers = np.linspace(0.01, STEER, M) if M > 1 else np.array([STEER])
        X0 = np.repeat(x0[:, None], M, axis=1)
        straight = m.control(np.zeros(M), np.full(M, force))
        turning = m.control(steers, np.full(M, force))

        def controller(t, X):
            return turning if t >= STEP_TIME else straight
        start = time.perf_counter()
        result = vehicle.simulate_batch(m, X0, t_end, BATCH_DT, controller,
                                        save_every=10 ** 9, warm_start_loads=warm)
        wall = time.perf_counter() - start
        samples = sorted({0, M // 2, M - 1})
        if M <= 100:
            errors = [_relative(result.final_state[:, k],
                                _reference(m, x0, force, steers[k], t_end)) for k in samples]
            check = f"max final-state error of cases {samples}: {max(errors):.1e} rel."
        else:
            same = []
            for k in samples:
                single = vehicle.simulate_batch(
                    m, x0, t_end, BATCH_DT, lambda t, X, k=k: turning[:, k] if t >= STEP_TIME
                    else straight[:, k], save_every=10 ** 9, warm_start_loads=warm)
                same.append(_relative(result.final_state[:, k], single.final_state[:, 0]))
            check = (f"cases {samples} equal single-case runs to {max(same):.0e} rel. "
                     f"(so their 10-s accuracy is that of M = 1, 100)")
        print(f"  M = {M:6d}: {M * t_end / wall:9.1f} vehicle-s per wall s "
              f"({t_end:g} s simulated in {wall:.2f} s wall)  {check}"
              + ("   (target >= 1000)" if M == 10000 else ""))


def main():
    real_time_factor()
    batch_throughput()


if __name__ == "__main__":
    main()
