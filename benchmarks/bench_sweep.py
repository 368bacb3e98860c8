"""Sweep throughput: hypothetical tyre pairs through the ISO 7401 step steer, cases per wall second.

    ./run bench sweep                      # 10 000 cases per model (BENCH_SWEEP_CASES to change)

1. Accuracy of the batch step (scenarios.studies.sweep.DEFAULT_TIME_STEP_S, vehicle.simulate_batch's
   ROS2) against LSODA at rtol = atol = 1e-10 on the same cases: yaw-rate response time, steady-state
   yaw rate and the final state (relative to its largest component).
2. Throughput of N Latin-hypercube tyre pairs (front and rear cornering stiffness, both peaks) each
   through a 5-s step steer, single-track and two-track, run by scenarios.studies.sweep.run on
   every core (chunks over local processes): cases per wall second, simulated vehicle-seconds per wall
   second, the ratio to the target (10 000 two-track step steers in 60 s on 2 cores).
3. One chunk of 10 000 two-track step steers end to end in one process, numpy against compiled
   (the batch integrator and the steady states, vehicle.compiled), at the sweep's default step and
   at 20 ms (the largest within the 1e-4 final-state accuracy, with its metrics' accuracy against
   LSODA printed first): the issue-17 target of 10 000 step steers in 10 s.
4. Memory at M = 10 000: peak resident memory of one process integrating one batch of 10 000 cases
   (a subprocess, 0.5 s simulated; the kept time histories grow with the duration and are reported
   for 5 s from their size).
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGET_CASES_PER_S = 10_000 / 60.0
LARGE_TIME_STEP_S = 0.02      # the compiled path's largest step within 1e-4 (bench_compiled)


def _spec(model, cases, duration, chunk, time_step_s=0.0):
    return {"sweep": {"name": f"bench_{model}", "scenario": "step_steer", "model": model,
                      "design": "latin_hypercube", "samples": cases, "seed": 1987,
                      "chunk_size": chunk},
            "settings": {"duration_s": duration, "time_step_s": time_step_s},
            "parameter": [{"name": "front.cornering_stiffness", "low": 0.7, "high": 1.3},
                          {"name": "rear.cornering_stiffness", "low": 0.7, "high": 1.3},
                          {"name": "front.peak", "low": 0.85, "high": 1.1},
                          {"name": "rear.peak", "low": 0.85, "high": 1.1}]}


def accuracy(time_step_s=0.0, models=("single_track", "two_track")):
    import vehicle
    from scenarios.analysis import metrics
    from scenarios.studies import sweep
    dt = time_step_s or sweep.DEFAULT_TIME_STEP_S
    print(f"accuracy of the batch step steer (dt = {dt * 1e3:g} ms, ROS2) against LSODA "
          f"rtol=atol=1e-10:")
    for model in models:
        data = _spec(model, 3, 5.0, 3, time_step_s)
        with tempfile.TemporaryDirectory() as folder:
            table = sweep.run(data, folder, workers=1, progress=False)
        spec = sweep.parse_spec(data)
        s = spec.settings
        p = sweep.base_parameters(spec)
        worst = {"response_time_s": 0.0, "yaw_rate_rel": 0.0, "final_state_rel": 0.0}
        for i in range(3):
            factors = {n: table.columns[n][i] for n in table.inputs}
            front, rear = sweep.axle_factors(factors)
            q = p.with_tyres(front=sweep.apply_factors(p.tyre_front, front),
                             rear=sweep.apply_factors(p.tyre_rear, rear))
            m = vehicle.single_track(q) if model == "single_track" else vehicle.two_track(q)
            x0, force = sweep.straight_running(m, s["speed_m_s"], 1)
            steer = table.columns["steer_angle_rad"][i]
            t0, ramp = s["steer_start_s"], s["ramp_duration_s"]

            def controller(t, x):
                return m.control(steer * min(max((t - t0) / ramp, 0.0), 1.0), float(force[0]))

            reference = vehicle.simulate(m, x0[:, 0], 5.0, controller, rtol=1e-10, atol=1e-10,
                                         max_step=0.002, t_eval=np.linspace(0, 5, 5001))
            r = metrics.step_response(
                reference.t, np.asarray(reference.states["yaw_rate_rad_s"])[:, None],
                t0 + 0.5 * ramp, steady_window_s=0.0)
            final, response = r.steady_state, r.response_time_s

            def mid(t, x):
                return m.control(steer * min(max((t + 0.5 * dt - t0) / ramp, 0.0), 1.0),
                                 float(force[0]))

            batch = vehicle.simulate_batch(m, x0, 5.0, dt, mid, save_every=1000)
            dyn = [m.state_names.index(n) for n in m.dynamic_state_names]
            xr = np.array([reference.states[n][-1] for n in m.state_names])[dyn]
            xb = batch.final_state[dyn, 0]
            worst["response_time_s"] = max(worst["response_time_s"], abs(
                table.columns["yaw_rate_response_time_s"][i] - response[0]))
            worst["yaw_rate_rel"] = max(worst["yaw_rate_rel"], abs(
                table.columns["steady_state_yaw_rate_rad_s"][i] / final[0] - 1))
            worst["final_state_rel"] = max(worst["final_state_rel"],
                                           float(np.abs(xb - xr).max() / np.abs(xr).max()))
        print(f"  {model:13s} worst of 3 cases: yaw-rate response time "
              f"{worst['response_time_s'] * 1e3:.2f} ms, steady-state yaw rate "
              f"{worst['yaw_rate_rel']:.1e} relative, final state {worst['final_state_rel']:.1e} "
              f"relative (to its largest component)")


def throughput(model, cases, workers):
    from scenarios.studies import sweep
    chunk = max(cases // (4 * workers), 1)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        table = sweep.run(_spec(model, cases, 5.0, chunk), folder, workers=workers,
                          progress=True)
        wall = time.perf_counter() - start
    failed = int(table.failed().sum())
    rate = cases / wall
    print(f"  {model:13s} {cases} cases x 5 s, {workers} processes, chunks of {chunk}: "
          f"{wall:.1f} s wall, {rate:.1f} cases/s = {5 * rate:.0f} vehicle-s per wall s, "
          f"{failed} failed; ratio to the target ({TARGET_CASES_PER_S:.0f} cases/s): "
          f"{rate / TARGET_CASES_PER_S:.2f}; 10 000 cases would take {10_000 / rate:.0f} s")
    return rate


_MEMORY_PROGRAM = r"""
import json, resource, sys, time
import numpy as np
from scenarios.studies import sweep
model, cases = sys.argv[1], int(sys.argv[2])
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
spec = sweep.parse_spec(json.loads(sys.argv[3]))
inputs = {k: v for k, v in sweep.design(spec).items()}
start = time.perf_counter()
columns = sweep.evaluate_chunk(spec, 0, inputs)
wall = time.perf_counter() - start
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"base_kib": base, "peak_kib": peak, "wall_s": wall,
                  "failed": int((columns["status"] == "failed").sum())}))
"""


def memory(model, cases=10_000, duration=1.0):
    from scenarios.studies import sweep
    data = _spec(model, cases, duration, cases)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", _MEMORY_PROGRAM, model, str(cases),
                          json.dumps(data)], capture_output=True, text=True, env=env,
                         cwd=ROOT, timeout=3600)
    if out.returncode != 0:
        print(f"  {model}: memory run failed: {out.stderr.strip().splitlines()[-1:]}")
        return
    result = json.loads(out.stdout.strip().splitlines()[-1])
    import vehicle
    spec = sweep.parse_spec(data)
    p = sweep.base_parameters(spec)
    m = vehicle.single_track(p) if model == "single_track" else vehicle.two_track(p)
    kept = (5.0 / sweep.OUTPUT_INTERVAL_S + 1) * (m.n_states + m.n_inputs) * cases * 8
    print(f"  {model:13s} one batch of M = {cases}, {duration:g} s simulated: peak resident "
          f"{result['peak_kib'] / 1024:.0f} MiB ({(result['peak_kib'] - result['base_kib']) / 1024:.0f}"
          f" MiB above the imports), {result['wall_s']:.1f} s on one core "
          f"({cases * duration / result['wall_s']:.0f} vehicle-s per wall s); kept histories for "
          f"5 s at {sweep.OUTPUT_INTERVAL_S * 1e3:g} ms: {kept / 2**20:.0f} MiB")


def backends(model="two_track", cases=10_000, time_step_s=0.0):
    """One chunk of ``cases`` two-track step steers end to end in this process (straight
    running and the steer for 4 m/s^2 -- the steady states --, the 5-s integration, the ISO
    metrics: sweep.evaluate_chunk), on the numpy and on the compiled path (vehicle.compiled:
    the batch integrator and the steady states' residual; every core of this process): wall
    times with the steady states' share, their ratio and the largest difference of the metrics
    (target issue 17: 10 000 two-track 5-s step steers in <= 10 s end to end)."""
    from scenarios.studies import sweep
    from scenarios.studies.sweep import cases as sweep_cases
    from vehicle import compiled
    spec = sweep.parse_spec(_spec(model, cases, 5.0, cases, time_step_s))
    inputs = dict(sweep.design(spec))
    rows, columns = {}, {}
    for backend in ("compiled", "numpy"):
        spec = dataclasses.replace(spec, backend=backend)     # the spec's sweep.backend
        if backend == "compiled":          # the one-off build (or the cache) first
            small = {k: np.asarray(v)[:8] for k, v in inputs.items()}
            start = time.perf_counter()
            sweep.evaluate_chunk(spec, 0, small)
            build = time.perf_counter() - start
        spent = [0.0]
        original = sweep_cases.steady_solve

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                spent[0] += time.perf_counter() - start
        sweep_cases.steady_solve = timed
        try:
            start = time.perf_counter()
            columns[backend] = sweep.evaluate_chunk(spec, 0, inputs)
            rows[backend] = (time.perf_counter() - start, spent[0])
        finally:
            sweep_cases.steady_solve = original
    keys = [k for k in columns["numpy"] if k not in ("status", "reason")]
    difference = max(float(np.nanmax(np.abs(columns["compiled"][k] - columns["numpy"][k])
                                     / np.maximum(np.abs(columns["numpy"][k]), 1e-9)))
                     for k in keys)
    dt = spec.settings["time_step_s"] or sweep.DEFAULT_TIME_STEP_S
    print(f"  one chunk of {cases} {model} step steers in one process, dt = {dt * 1e3:g} ms "
          f"({compiled.default_threads()} threads compiled; first 8 cases with the builds or "
          f"cache loads: {build:.1f} s):")
    for backend, (wall, steady) in rows.items():
        print(f"    {backend:9s} {wall:7.1f} s wall ({steady:5.1f} s of it the steady states), "
              f"{cases / wall:7.0f} cases/s"
              + (f"   (target 10 000 in <= 10 s: {'met' if cases / wall >= 1000 else 'NOT met'})"
                 if backend == "compiled" else ""))
    print(f"    ratio numpy/compiled {rows['numpy'][0] / rows['compiled'][0]:.1f}; metrics "
          f"differ by {difference:.1e} rel. at most")


def main():
    cases = int(os.environ.get("BENCH_SWEEP_CASES", "10000"))
    workers = os.cpu_count() or 1
    accuracy()
    print(f"throughput ({cases} Latin-hypercube tyre pairs, ISO 7401 step steer 80 km/h, "
          f"4 m/s^2, 5 s each):")
    rates = {model: throughput(model, cases, workers) for model in ("single_track", "two_track")}
    print(f"  two-track / single-track throughput ratio: "
          f"{rates['two_track'] / rates['single_track']:.2f}")
    backends("two_track", cases)
    # the largest step whose metrics stay within a few ms of LSODA (the accuracy line above)
    accuracy(LARGE_TIME_STEP_S, ("two_track",))
    backends("two_track", cases, LARGE_TIME_STEP_S)
    print("memory:")
    memory_cases = int(os.environ.get("BENCH_SWEEP_MEMORY_CASES", "10000"))
    for model in ("single_track", "two_track"):
        memory(model, memory_cases, 0.5)


if __name__ == "__main__":
    main()
