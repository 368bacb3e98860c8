"""VD-OCP-1 at N = 150 (shared/bench/VD-OCP-1.md): NLP construction time, solve time (median of
3 cold solves from the benchmark's initial guess), iterations, T against the reported value.

Target (issue 6): solved in under 1 s on this machine, T within 0.05 % of 6.1239 s. Three
configurations, all the same NLP:
  * ipopt, bounds as constraints  — the reference set-up of section 5 (Opti passes bounds in g);
  * ipopt, simple bounds          — the project default: bounds passed as variable bounds
                                    (CasADi's detect_simple_bounds), a smaller KKT system;
  * fatrop                        — the stage-wise interior-point solver (Riccati recursion).

Issue 17's target is 0.1 s; each configuration prints a profile of its last solve (derivative
evaluations against the solver's own linear algebra; FATROP's stage sizes and time per search
direction) to show what bounds it. Measured: FATROP's stages are nx 7, nu 20 (the 18
collocation states count as controls), ng 33; about half the time is CasADi's SX evaluation of
the Hessian and jacobian, the other half the 51 search directions. Compiling the expanded NLP's
derivatives is no way out: the Hessian's C is 18 MB and gcc -O1 had not finished after 10 min;
MX with jit took 700 s to build and solved slower (3.0 s).
"""

from __future__ import annotations

import os
import statistics
import time

from scenarios import ocp
from scenarios.ocp import vd_ocp_1

TARGET_SOLVE_S = 1.0
TOLERANCE_T = 5e-4
REPEATS = 3


def _measure(label, options):
    built = ocp.build(vd_ocp_1.problem(intervals=150), options)
    times, cpu, result = [], [], None
    for _ in range(REPEATS):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = ocp.solve(built)
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    median = statistics.median(times)
    median_cpu = statistics.median(cpu)
    error = result.manoeuvre_time_s / vd_ocp_1.REFERENCE_TIME_S - 1.0
    print(f"{label:<34} build {built.build_time_s:6.2f} s | solve median {median:6.3f} s "
          f"(min {min(times):.3f}, max {max(times):.3f}; CPU {median_cpu:.3f}) | "
          f"{result.iterations:3d} iterations | "
          f"T = {result.manoeuvre_time_s:.6f} s ({error * 100:+.4f} % vs 6.1239) | "
          f"J = {result.objective_s:.6f} s | {result.status}")
    print(f"{'':<34} ratio solve/target {median / TARGET_SOLVE_S:5.2f} wall, "
          f"{median_cpu / TARGET_SOLVE_S:5.2f} CPU time "
          f"(target < 1: {'met' if median < TARGET_SOLVE_S else 'NOT met'}); "
          f"|T error|/tolerance {abs(error) / TOLERANCE_T:5.2f} "
          f"({'met' if abs(error) < TOLERANCE_T else 'NOT met'}); "
          f"{result.n_variables} variables, {result.n_constraints} constraints")
    _profile(built)
    return median, result


def _profile(built):
    """Where the last solve's time went (issue 17: what bounds a 0.1-s solve)."""
    stats = built.solver.stats()
    functions = sum(v for k, v in stats.items() if k.startswith("t_wall_nlp"))
    total = stats.get("t_wall_total", float("nan"))
    hessian = stats.get("t_wall_nlp_hess_l", 0.0)
    jacobian = stats.get("t_wall_nlp_jac_g", 0.0)
    line = (f"{'':<34} profile: derivative/function evaluations {functions:.3f} s "
            f"(Hessian {hessian:.3f}, constraint jacobian {jacobian:.3f})")
    inner = stats.get("fatrop")
    if isinstance(inner, dict):
        iterations = max(inner.get("iterations_count", 1), 1)
        line += (f"; FATROP search directions {inner.get('compute_sd_time', 0.0):.3f} s "
                 f"({inner.get('compute_sd_time', 0.0) / iterations * 1e3:.1f} ms per "
                 f"iteration), stage sizes nx {stats['nx'][1]}, nu {stats['nu'][1]}, "
                 f"ng {stats['ng'][1]} over N = {stats['N']}")
    elif total == total:
        line += f"; the rest in IPOPT (linear algebra, MUMPS) {total - functions:.3f} s"
    print(line)


def main():
    print(f"VD-OCP-1, N = 150, collocation Legendre d = 3, tol 1e-8; target solve < "
          f"{TARGET_SOLVE_S} s, T within {TOLERANCE_T * 100:.2f} % of {vd_ocp_1.REFERENCE_TIME_S} s; "
          f"load average now {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (timings scale with it)")
    _measure("ipopt, bounds as constraints", ocp.SolverOptions(detect_simple_bounds=False))
    _measure("ipopt, simple bounds (default)", ocp.SolverOptions(detect_simple_bounds=True))
    _measure("fatrop", ocp.SolverOptions(solver="fatrop"))


if __name__ == "__main__":
    main()
