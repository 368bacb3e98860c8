"""VD-OCP-1 against the number of intervals N (issue 17, item 5), measured in one run:

    ./run bench ocp_scaling

For N = 51, 99, 150, 300 and 600 (the road has 3 segments, so N is a multiple of 3: the nearest
to 50 and 100), the condensed transcription (scenarios.ocp.condensed: 8 NLP variables per
interval, compiled interval functions, IPOPT) and the current lifted one (Legendre d = 3,
IPOPT with simple bounds; 26 variables per interval) beside it: build time (formulating the NLP
and creating the solver; for the condensed NLP the interval functions come from the compile
cache after the first build), the median wall and CPU time of cold solves from the benchmark's
initial guess, IPOPT iterations, T, and the memory of the build and solves (peak resident set
above the resident set before the build: the C++ side of CasADi/IPOPT/MUMPS included, which
tracemalloc would not see; freed heap is returned first with malloc_trim and
/proc/self/clear_refs resets the peak: Linux/glibc only, NaN elsewhere).

Writes the table and results/benchmark_ocp_scaling.png (log-log: solve time against N, the
reference slope N^1 drawn through the condensed CPU time at N = 150; build time; memory).

Measured in session 6 (2 cores, quiet, load average 1.1-1.3): CPU per solve, condensed / lifted,
N = 51: 0.16 / 0.29 s, 99: 0.19 / 0.68, 150: 0.27 / 0.91, 300: 0.54 / 1.59, 600: 1.34 / 3.32 s
(session 4, loaded: 0.25 / 0.27, 0.36 / 0.61, 0.51 / 0.87, 1.07-1.14 / 1.74-2.01,
2.14-2.31 / 3.34-4.07) — both close to linear in N (log-log slopes 0.89 condensed, 0.95 lifted:
IPOPT's iterations stay at 41-54 and the banded KKT factorisation is linear in N), the condensed
0.28-0.40 of the lifted from N = 99 on (about 1.8 ms CPU per interval, so 0.1 s at N = 150 is
out of reach for IPOPT on this formulation); build: lifted 0.8 s at N = 51 to 9.4 s at 600
(slope 1.0), condensed 0.6 s at every N (the interval functions do not depend on N and come
from the compile cache: generating their C to find it there is most of it); memory: lifted
about 1.0 MiB per interval, condensed about 0.13-0.22 MiB; T equal to 6e-7 s at N = 150
(2.7e-6 at 600: two local solutions within IPOPT's tol).
"""

from __future__ import annotations

import gc
import os
import statistics
import time
from pathlib import Path

from scenarios import ocp
from scenarios.ocp import vd_ocp_1

INTERVALS = (51, 99, 150, 300, 600)
REPEATS = 3                      # cold solves per configuration (median); 1 at N >= LARGE
LARGE = 300
LIFTED_BUILD_LIMIT_S = 60.0      # skip larger lifted N once a lifted build took this long
PLOT = Path("results") / "benchmark_ocp_scaling.png"
TRANSCRIPTIONS = {"condensed": ocp.Transcription(condensed=True),
                  "lifted": ocp.Transcription("collocation", "legendre", 3)}


def _memory_kib(field: str) -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return 0


def _reset_peak() -> bool:
    """Return freed heap to the system (glibc malloc_trim: else a build reuses the pages the
    previous one freed and shows no growth), then reset the peak resident set (VmHWM)."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass
    try:
        with open("/proc/self/clear_refs", "w") as handle:
            handle.write("5")
        return True
    except OSError:
        return False


def measure(name: str, intervals: int) -> dict:
    """Build and solve VD-OCP-1 at N = intervals with one transcription; the row of the table."""
    gc.collect()
    resettable = _reset_peak()
    before = _memory_kib("VmRSS")
    start = time.perf_counter()
    built = ocp.build(vd_ocp_1.problem(intervals=intervals, transcription=TRANSCRIPTIONS[name]),
                      ocp.SolverOptions(detect_simple_bounds=True))
    build = time.perf_counter() - start
    walls, cpus, result = [], [], None
    for _ in range(REPEATS if intervals < LARGE else 1):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = ocp.solve(built)
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - start_cpu)
    peak = _memory_kib("VmHWM")
    assert result is not None
    row = {"transcription": name, "N": intervals, "build_s": build,
           "solve_s": statistics.median(walls), "solve_cpu_s": statistics.median(cpus),
           "iterations": result.iterations, "T_s": result.manoeuvre_time_s,
           "status": result.status, "variables": result.n_variables,
           "memory_mib": (peak - before) / 1024 if resettable else float("nan")}
    del built, result
    gc.collect()
    return row


def _slope(rows, key):
    """Least-squares slope of log(key) against log(N)."""
    import numpy as np
    n = np.log([r["N"] for r in rows])
    y = np.log([r[key] for r in rows])
    return float(np.polyfit(n, y, 1)[0]) if len(rows) > 1 else float("nan")


def plot(rows, path=PLOT):
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    fig, (solve_ax, build_ax, memory_ax) = plt.subplots(1, 3, figsize=(15, 4.8), layout="constrained")
    styles = {"condensed": ("o", "C0"), "lifted": ("s", "C1")}
    for name, (marker, colour) in styles.items():
        part = [r for r in rows if r["transcription"] == name]
        if not part:
            continue
        n = np.array([r["N"] for r in part], float)
        solve_ax.loglog(n, [r["solve_s"] for r in part], marker + "-", color=colour,
                        label=f"{name}, wall (slope {_slope(part, 'solve_s'):.2f})")
        solve_ax.loglog(n, [r["solve_cpu_s"] for r in part], marker + ":", color=colour,
                        mfc="none", label=f"{name}, CPU (slope {_slope(part, 'solve_cpu_s'):.2f})")
        build_ax.loglog(n, [r["build_s"] for r in part], marker + "-", color=colour,
                        label=f"{name} (slope {_slope(part, 'build_s'):.2f})")
        memory_ax.loglog(n, [max(r["memory_mib"], 1e-2) for r in part], marker + "-",
                         color=colour, label=f"{name} (slope {_slope(part, 'memory_mib'):.2f})")
    anchor = next((r for r in rows if r["transcription"] == "condensed" and r["N"] == 150), None)
    if anchor is not None:
        n = np.array([min(INTERVALS), max(INTERVALS)], float)
        solve_ax.loglog(n, anchor["solve_cpu_s"] * n / 150.0, color="grey", ls="--", lw=1,
                        label="reference: time ∝ N (slope 1)")
    solve_ax.axhline(0.1, color="grey", ls=":", lw=1, label="issue 17 target at N = 150 (0.1 s)")
    solve_ax.set(xlabel="intervals N [-]", ylabel="solve time [s]",
                 title="cold solve (median), IPOPT")
    build_ax.set(xlabel="intervals N [-]", ylabel="build time [s]",
                 title="build (NLP + solver; condensed: cached C)")
    memory_ax.set(xlabel="intervals N [-]", ylabel="peak resident memory above start [MiB]",
                  title="memory of build + solves")
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter
    fig.suptitle(f"VD-OCP-1 scaling with N on {os.cpu_count()} cores (load average "
                 f"{os.getloadavg()[0]:.1f}; benchmarks/bench_ocp_scaling.py)")
    memory_ax.yaxis.set_major_locator(FixedLocator([1, 2, 5, 10, 20, 50, 100, 200, 500, 1000]))
    memory_ax.yaxis.set_major_formatter(ScalarFormatter())
    memory_ax.yaxis.set_minor_locator(NullLocator())
    for ax in (solve_ax, build_ax, memory_ax):
        ax.xaxis.set_major_locator(FixedLocator(INTERVALS))
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_locator(NullLocator())
        ax.legend(fontsize=8, loc="upper left")
        ax.grid(True, which="both", alpha=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    print(f"VD-OCP-1 against N (Legendre d = 3, IPOPT tol 1e-8, cold starts; median of "
          f"{REPEATS} solves below N = {LARGE}, 1 above); load average {os.getloadavg()[0]:.2f} "
          f"on {os.cpu_count()} cores")
    header = (f"  {'transcription':13s} {'N':>4s} {'variables':>9s} {'build [s]':>9s} "
              f"{'solve [s]':>9s} {'CPU [s]':>8s} {'ms per N':>8s} {'iter':>4s} "
              f"{'memory [MiB]':>12s} {'KiB per N':>9s} {'T [s]':>10s}  status")
    print(header)
    rows = []
    measure("condensed", INTERVALS[0])      # compile (or load) the interval functions once
    lifted_ok = True
    for intervals in INTERVALS:
        for name in TRANSCRIPTIONS:
            if name == "lifted" and not lifted_ok:
                print(f"  {name:13s} {intervals:4d}  skipped (the last lifted build took over "
                      f"{LIFTED_BUILD_LIMIT_S:g} s)")
                continue
            row = measure(name, intervals)
            rows.append(row)
            if name == "lifted" and row["build_s"] > LIFTED_BUILD_LIMIT_S:
                lifted_ok = False
            print(f"  {name:13s} {intervals:4d} {row['variables']:9d} {row['build_s']:9.2f} "
                  f"{row['solve_s']:9.3f} {row['solve_cpu_s']:8.3f} "
                  f"{row['solve_s'] / intervals * 1e3:8.2f} {row['iterations']:4d} "
                  f"{row['memory_mib']:12.1f} {row['memory_mib'] * 1024 / intervals:9.0f} "
                  f"{row['T_s']:10.6f}  {row['status']}", flush=True)
    for name in TRANSCRIPTIONS:
        part = [r for r in rows if r["transcription"] == name]
        if part:
            print(f"  {name}: log-log slopes against N: solve {_slope(part, 'solve_s'):.2f} "
                  f"(CPU {_slope(part, 'solve_cpu_s'):.2f}), build {_slope(part, 'build_s'):.2f}")
    for intervals in INTERVALS:
        pair = {r["transcription"]: r for r in rows if r["N"] == intervals}
        if len(pair) == 2:
            c, lifted = pair["condensed"], pair["lifted"]
            print(f"  N = {intervals:3d}: condensed/lifted solve {c['solve_s'] / lifted['solve_s']:.2f} "
                  f"(CPU {c['solve_cpu_s'] / lifted['solve_cpu_s']:.2f}), build "
                  f"{c['build_s'] / lifted['build_s']:.3f}, |T_c - T_l| = "
                  f"{abs(c['T_s'] - lifted['T_s']):.1e} s")
    plot(rows)
    print(f"  log-log plot: {PLOT}")


if __name__ == "__main__":
    main()
