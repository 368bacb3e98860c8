"""The compiled batch path (vehicle.compiled) against numpy, measured in one run.

    ./run bench compiled

1. Build: generating the C of the two-track's ROS2 step from its own equations and compiling it
   once (into a temporary cache: the one-off cost), then loading it from the cache (every later
   run, any process).
2. Batch throughput, two-track step steer (25 m/s, steer spread over [0.01, 0.03] rad) at
   dt = 8 ms with the warm-started load transfer: vehicle-seconds per wall second (and per CPU
   second: the machine may be shared) of numpy and of the compiled path at M = 10 000 on every
   core, their ratio, the two paths' difference; the compiled path also at dt = 20 ms, the
   largest step that keeps the accuracy target. Accuracy: the final states (t = 10 s) of
   sampled cases of an M = 100 compiled run against tight solve_ivp runs (LSODA rtol = atol =
   1e-10), componentwise relative.
3. One vehicle: the 10-s step steer on the compiled path, the inputs known in advance
   (``input_steps``: every step in one call), at dt = 8 ms and at 20 ms (the largest step that
   keeps the 1e-4 accuracy), against CasADi cvodes over the grid (built), with their
   final-state errors against a tight CVODES run (1e-12).
4. Scaling: cost per case and step and memory per case from M = 1 to 100 000 (1 s simulated),
   compiled and numpy, as a table and a log-log plot (results/benchmark_batch_scaling.png).
5. Tyre forces with per-point loads: the inline numpy curve, ``t.forces`` (numpy) and the same
   forces compiled by vehicle.compiled.compile_map on 1 and on every core.

Targets (issue 17): batch >= 10 000 vehicle-s per wall s at M = 10 000 and >= 8x numpy; one
two-track run >= 3 000x real time; forces with per-point loads <= 4x the inline curve.

What bounds the one-vehicle run (session 6, dt = 20 ms: 1 609-1 709x real time): simulate_batch's
Python is 0.8 ms of a 6.2-6.6 ms run, the C loop the rest (about 11.6 us a step). Instructions
of a step by valgrind's callgrind (1 500 steps): libm's atan 38 % (about 52 instructions a call,
276 calls a step: 19 per tyre evaluation, 16 tyre evaluations a step), tan 20 %, atan2 10 %,
exp 3 %, the generated step's own code 30 %; so 3 000x needs fewer or cheaper transcendental
functions per tyre evaluation, not less overhead.
"""

from __future__ import annotations

import os
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

import vehicle
from vehicle import compiled

SPEED, STEER, STEP_TIME = 25.0, 0.03, 1.0
DT = 0.008


def _setup():
    m = vehicle.two_track(vehicle.load("midsize_sedan"))
    x0, u0 = m.straight_running(SPEED)
    return m, x0, m.longitudinal_command(u0)


def _relative(x, reference):
    return float(np.max(np.abs(x - reference) / np.maximum(np.abs(reference), 1e-3)))


def _batch_inputs(m, force, M):
    steers = np.linspace(0.01, STEER, M) if M > 1 else np.array([STEER])
    straight = m.control(np.zeros(M), np.full(M, force))
    turning = m.control(steers, np.full(M, force))
    return steers, (lambda t, X: turning if t >= STEP_TIME else straight)


def build():
    m, _, _ = _setup()
    with tempfile.TemporaryDirectory() as folder:
        previous = os.environ.get(compiled.CACHE_ENV)
        os.environ[compiled.CACHE_ENV] = folder
        try:
            cold = compiled.CompiledIntegrator(m, "ros2", True)
            fresh = dict(compiled._LOADED)
            compiled._LOADED.clear()
            start = time.perf_counter()
            again = compiled.CompiledIntegrator(vehicle.two_track(m.params), "ros2", True)
            load = time.perf_counter() - start
        finally:
            compiled._LOADED.clear()
            compiled._LOADED.update(fresh)
            if previous is None:
                os.environ.pop(compiled.CACHE_ENV, None)
            else:
                os.environ[compiled.CACHE_ENV] = previous
    lib = cold.library
    print(f"build of the two-track ROS2 step (warm-started loads), {lib.width} lanes:")
    print(f"  one-off: symbolic step {cold.symbolic_time_s:.2f} s + C source "
          f"{lib.generate_time_s:.2f} s + compile {lib.compile_time_s:.2f} s = "
          f"{cold.build_time_s:.2f} s  ({lib.command})")
    print(f"  later runs: loaded from the cache in {load:.2f} s (symbolic step and hash "
          f"included; cached = {again.library.cached})")


LARGE_DT = 0.02       # the largest step that keeps the 1e-4 accuracy target (measured below)


def batch(M=10_000, t_end=2.0):
    """Throughput of numpy and compiled at dt = 8 ms, and of compiled at 20 ms, M = 10 000;
    each step's accuracy on M = 100 cases of 10 s against LSODA at 1e-10."""
    m, x0, force = _setup()
    compiled.integrator(m, "ros2", True)                    # built (or loaded) beforehand
    X0 = np.repeat(x0[:, None], M, axis=1)
    _, controller = _batch_inputs(m, force, M)
    rows = {}
    for backend, dt in (("numpy", DT), ("compiled", DT), ("compiled", LARGE_DT)):
        start, start_cpu = time.perf_counter(), time.process_time()
        r = vehicle.simulate_batch(m, X0, t_end, dt, controller, save_every=10 ** 9,
                                   warm_start_loads=True, backend=backend)
        wall = time.perf_counter() - start
        rows[backend, dt] = (r, wall, M * t_end / wall,
                             M * t_end / (time.process_time() - start_cpu))
    numpy_rate, compiled_rate = rows["numpy", DT][2], rows["compiled", DT][2]
    difference = _relative(rows["compiled", DT][0].final_state,
                           rows["numpy", DT][0].final_state)
    ratio = compiled_rate / numpy_rate
    print(f"batch two-track step steer, M = {M}, {t_end:g} s simulated, warm-started loads, "
          f"{compiled.default_threads()} threads for compiled:")
    for (backend, dt), (r, wall, rate, cpu) in rows.items():
        print(f"  {backend:9s} dt = {dt * 1e3:4g} ms {rate:9.0f} vehicle-s per wall s "
              f"({wall:6.2f} s wall; {cpu:6.0f} per CPU s of this process, all its threads)")
    fastest = rows["compiled", LARGE_DT][2]
    print(f"  ratio compiled/numpy at 8 ms {ratio:.1f} (target >= 8: "
          f"{'met' if ratio >= 8 else 'NOT met'}); compiled {compiled_rate / 10_000:.2f} of the "
          f"10 000 target at 8 ms, {fastest / 10_000:.2f} at {LARGE_DT * 1e3:g} ms; the paths "
          f"differ by {difference:.1e} rel.")
    # accuracy of the compiled path itself against tight solve_ivp runs (10 s)
    M = 100
    X0 = np.repeat(x0[:, None], M, axis=1)
    steers, controller = _batch_inputs(m, force, M)
    references = {}
    for k in (0, M // 2, M - 1):
        before, after = m.control(0.0, force), m.control(steers[k], force)
        references[k] = vehicle.simulate(
            m, x0, 10.0, lambda t, x: after if t >= STEP_TIME else before, rtol=1e-10,
            atol=1e-10, t_eval=[0.0, 10.0]).final_state()
    for dt in (DT, LARGE_DT):
        r = vehicle.simulate_batch(m, X0, 10.0, dt, controller, save_every=10 ** 9,
                                   warm_start_loads=True, backend="compiled")
        error = max(_relative(r.final_state[:, k], ref) for k, ref in references.items())
        print(f"  accuracy at dt = {dt * 1e3:g} ms (M = 100, 10 s): final state of cases 0, 50, "
              f"99 within {error:.1e} rel. of LSODA 1e-10 (target 1e-4: "
              f"{'met' if error <= 1e-4 else 'NOT met'})")


SINGLE_DT = (DT, LARGE_DT)


def single(t_end=10.0, repeats=7):
    """One two-track, the 10-s step steer, on the compiled path with the inputs known in
    advance, at dt = 8 ms and 20 ms (ROS2's error grows as dt^2; 20 ms still keeps the final
    state within the 1e-4 target), against CasADi cvodes over the grid."""
    m, x0, force = _setup()
    before, after = m.control(0.0, force), m.control(STEER, force)
    grid = np.linspace(0.0, t_end, 1001)
    u_grid = np.array([after if t >= STEP_TIME else before for t in grid]).T
    reference = vehicle.simulate_casadi(m, x0, grid, u_grid=u_grid, rtol=1e-12,
                                        atol=1e-12).final_state()
    one = compiled.integrator(m, "ros2", True, cases=1)      # scalar lanes for one case
    print(f"one two-track, {t_end:g}-s step steer (best of {repeats}; {one.width} lane, "
          f"build {one.build_time_s:.2f} s, 0 when cached):")
    for dt in SINGLE_DT:
        steps = int(round(t_end / dt))
        u_steps = np.array([after if k * dt >= STEP_TIME else before for k in range(steps)])
        best = best_cpu = np.inf
        for _ in range(repeats):
            start, start_cpu = time.perf_counter(), time.process_time()
            r = vehicle.simulate_batch(m, x0, t_end, dt, None, input_steps=u_steps,
                                       save_every=max(int(round(0.01 / dt)), 1),
                                       warm_start_loads=True, backend="compiled")
            best = min(best, time.perf_counter() - start)
            best_cpu = min(best_cpu, time.process_time() - start_cpu)
        error = _relative(r.final_state[:, 0], reference)
        print(f"  compiled ROS2 dt = {dt * 1e3:4g} ms, inputs in advance: {best * 1e3:7.2f} ms "
              f"wall {t_end / best:6.0f}x real time (CPU {t_end / best_cpu:.0f}x; target >= "
              f"3000: {'met' if t_end / best >= 3000 else 'NOT met'}); final-state error "
              f"{error:.1e} rel. (target 1e-4: {'met' if error <= 1e-4 else 'NOT met'})")
    vehicle.simulate_casadi(m, x0, grid, u_grid=u_grid, rtol=1e-6, atol=1e-6)   # builds
    cvodes = np.inf
    for _ in range(3):
        start = time.perf_counter()
        c = vehicle.simulate_casadi(m, x0, grid, u_grid=u_grid, rtol=1e-6, atol=1e-6)
        cvodes = min(cvodes, time.perf_counter() - start)
    print(f"  CasADi cvodes rtol 1e-6 (built):        {cvodes * 1e3:7.2f} ms wall "
          f"{t_end / cvodes:6.0f}x real time; final-state error "
          f"{_relative(c.final_state(), reference):.1e} rel.")


SCALING_PLOT = Path(__file__).resolve().parents[1] / "results" / "benchmark_batch_scaling.png"
MEMORY_T_END = 0.2


def scaling(sizes=(1, 10, 100, 1000, 10_000, 100_000), numpy_max=10_000, t_end=1.0,
            plot=SCALING_PLOT):
    """Cost against the work: wall time, time per case and step, throughput and peak memory
    per case (tracemalloc: the arrays this process allocates) from M = 1 to 100 000 vehicles,
    compiled and numpy (numpy up to numpy_max), printed and drawn log-log into ``plot``."""
    m, x0, force = _setup()
    integrator = compiled.integrator(m, "ros2", True)
    compiled.integrator(m, "ros2", True, cases=1)          # M = 1 runs on scalar lanes
    steps = int(round(t_end / DT))
    memory_steps = int(round(MEMORY_T_END / DT))
    before, after = m.control(0.0, force), m.control(STEER, force)
    u_steps = np.array([after if k * DT >= 0.2 else before for k in range(steps)])
    print(f"scaling, two-track {t_end:g} s at dt = {DT * 1e3:g} ms, shared inputs, states kept "
          f"every step (compiled: {integrator.width} lanes, {compiled.default_threads()} "
          f"threads; memory: peak of a {MEMORY_T_END:g}-s run, tracemalloc):")
    print(f"  {'backend':9s} {'M':>7s} {'wall [s]':>9s} {'us per case-step':>17s} "
          f"{'vehicle-s / s':>14s} {'per CPU s':>10s} {'bytes per case':>15s}")
    rows = {"compiled": [], "numpy": []}
    for backend, largest in (("compiled", max(sizes)), ("numpy", numpy_max)):
        vehicle.simulate_batch(m, x0[:, None], DT, DT, None, input_steps=u_steps[:1],
                               warm_start_loads=True, backend=backend)      # first-call costs
        for M in (M for M in sizes if M <= largest):
            X0 = np.repeat(x0[:, None], M, axis=1)
            start, start_cpu = time.perf_counter(), time.process_time()
            vehicle.simulate_batch(m, X0, t_end, DT, None, input_steps=u_steps, save_every=1,
                                   warm_start_loads=True, backend=backend)
            wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
            tracemalloc.start()       # apart: tracing slows the numpy path's Python down
            vehicle.simulate_batch(m, X0, MEMORY_T_END, DT, None, save_every=1,
                                   input_steps=u_steps[:memory_steps], warm_start_loads=True,
                                   backend=backend)
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            rows[backend].append((M, M * t_end / wall, M * t_end / cpu, peak / M))
            print(f"  {backend:9s} {M:7d} {wall:9.4f} {wall / (M * steps) * 1e6:17.3f} "
                  f"{M * t_end / wall:14.0f} {M * t_end / cpu:10.0f} {peak / M:15.0f}")
    if plot is not None:
        _plot_scaling(rows, plot)
        print(f"  log-log plot: {plot}")


def _plot_scaling(rows, path):
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    fig, (rate_ax, memory_ax) = plt.subplots(1, 2, figsize=(11, 4.2))
    for backend, marker, colour in (("compiled", "o", "C0"), ("numpy", "s", "C1")):
        M, rate, cpu_rate, memory = np.array(rows[backend]).T
        rate_ax.loglog(M, rate, marker + "-", color=colour, label=f"{backend}, per wall s")
        rate_ax.loglog(M, cpu_rate, marker + ":", color=colour, mfc="none",
                       label=f"{backend}, per CPU s of all its threads")
        memory_ax.loglog(M, memory, marker + "-", color=colour, label=backend)
    rate_ax.axhline(10_000, color="grey", lw=1, ls=":", label="issue 17 target (M = 10 000)")
    rate_ax.set(xlabel="vehicles in the batch M [-]", ylabel="vehicle-seconds per second",
                title=f"throughput, two-track ROS2 dt = {DT * 1e3:g} ms")
    memory_ax.set(xlabel="vehicles in the batch M [-]", ylabel="peak bytes per case",
                  title=f"memory, {MEMORY_T_END:g} s of histories kept every step")
    for ax in (rate_ax, memory_ax):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Batch scaling on {os.cpu_count()} cores (load average "
                 f"{os.getloadavg()[0]:.1f}; benchmarks/bench_compiled.py)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def forces(points=1_000_000, repeats=7):
    import casadi as ca

    import tyre
    from tyre import mf87
    t = tyre.load("bakker1987")
    rng = np.random.default_rng(1)
    alpha = rng.uniform(-0.25, 0.25, points)
    kappa = rng.uniform(-0.3, 0.1, points)
    fz = rng.uniform(2000.0, 8000.0, points)
    B, C, D, E, _, _ = mf87.load_laws(t.coefficients.side_force, 4000.0)
    k, a, f = ca.SX.sym("kappa"), ca.SX.sym("alpha"), ca.SX.sym("fz")
    function = ca.Function("forces", [k, a, f],
                           list(t.forces_unchecked(k, a, f, 0.0, tyre.backend.CASADI)),
                           {"cse": True})
    start = time.perf_counter()
    run = compiled.compile_map(function)
    build_time = time.perf_counter() - start

    def inline():
        bx = B * alpha
        return D * np.sin(C * np.arctan((1.0 - E) * bx + E * np.arctan(bx)))

    cases = {"inline numpy curve (one load)": inline,
             "t.forces, per-point loads (numpy)": lambda: t.forces(kappa, alpha, fz),
             "compiled forces, 1 thread": lambda: run(kappa, alpha, fz, threads=1),
             f"compiled forces, {compiled.default_threads()} threads":
                 lambda: run(kappa, alpha, fz)}
    best = {name: np.inf for name in cases}
    for _ in range(repeats):
        for name, function_ in cases.items():
            start = time.perf_counter()
            function_()
            best[name] = min(best[name], time.perf_counter() - start)
    difference = max(_relative(x, y) for x, y in zip(run(kappa, alpha, fz),
                                                      t.forces(kappa, alpha, fz)))
    reference = best["inline numpy curve (one load)"]
    print(f"tyre forces, {points:.0e} points (compile or load {build_time:.2f} s; compiled vs "
          f"numpy {difference:.1e} rel.):")
    for name, value in best.items():
        ratio = value / reference
        verdict = "met" if ratio <= 4 else "NOT met"
        target = "" if "inline" in name else f"  (target <= 4: {verdict})"
        print(f"  {name:36s} {value / points * 1e9:7.1f} ns/point  {ratio:6.2f}x the curve"
              f"{target}")


def main():
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (ratios are "
          f"measured in this run; absolute numbers scale with the load)")
    if compiled.find_compiler() is None:
        print("no C compiler: nothing to measure (simulate_batch runs numpy)")
        return
    build()
    batch()
    single()
    scaling()
    forces()


if __name__ == "__main__":
    main()
