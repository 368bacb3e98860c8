"""VD-OCP-1 at N = 150 (shared/bench/VD-OCP-1.md): NLP construction time, solve time (median of
3 cold solves from the benchmark's initial guess; wall and CPU), iterations, T against the
reported value, and the same NLP condensed (issue 17), all measured in this one run:
  * ipopt, bounds as constraints  — the reference set-up of section 5 (Opti passes bounds in g);
  * ipopt, simple bounds          — the project default: bounds passed as variable bounds
                                    (CasADi's detect_simple_bounds), a smaller KKT system;
  * fatrop                        — the stage-wise interior-point solver (Riccati recursion) on
                                    the same lifted NLP (stages nx 7, nu 20: the 18 collocation
                                    states count as controls);
  * ipopt, condensed collocation  — the collocation states eliminated per interval by Newton
                                    (scenarios.ocp.condensed): 8 variables per interval instead
                                    of 26, exact derivatives by the implicit-function theorem,
                                    the interval functions compiled to C (cached) — same optimum.
Printed: each configuration's profile (derivative evaluations vs the solver's own linear algebra,
from IPOPT/FATROP's statistics), then the ratios condensed/lifted of solve time (wall, CPU) and
the difference in T and J (the benchmark compares T at the same N and scheme; issue 17 asks 1e-6).
Also a sweep over mu (one build, NLP parameter) against rebuilding the NLP per value.

Measured (2 cores, quiet, session 6): lifted IPOPT 49 iterations, 0.91-0.94 s; FATROP on the lifted
NLP 51 iterations, 0.79 s (4.8 ms per search direction); condensed IPOPT 46 iterations,
0.267-0.280 s (ratio 0.28 to lifted in one run; 0.40-0.56 s in session 4), T and J equal to the
lifted NLP's to 6e-7 / 3e-7 s. The condensed interval functions carry the implicit-function
theorem's pieces (R_z^-1 by symbolic QR, z_w, the multipliers, the reduced Hessian, the Newton
step) and run on vehicle.compiled's 8 vector lanes (3.4-4.5x CasADi's scalar C per function); a
cold build of them 9 s, then cached. Session 6: each point's Newton starts from the tangent
prediction z_last + z_w dW (3.3 steps a point; the chord method it replaced took 7 residuals and
failed in 27 of 61 points), the Newton step is one solve with R_z (not R_z^-1 R: 155 against
213 us), and MUMPS runs without its own scaling and IPOPT without its residual check of each
linear solve (21 % less CPU per solve, the same iterations over 24 (mu, B) variants, T to 3e-13;
on the lifted NLP these options gave nothing, so they are the condensed build's only). What
bounds the condensed solve now (IPOPT's statistics): IPOPT itself 0.12 s of it (0.087 s in the
linear solves: 46 iterations on the 1 206-variable KKT system), the callbacks 0.14-0.15 s; a
0.1-s solve needs a stage-wise solver on the condensed stages AND cheaper evaluations. FATROP on
the condensed stages (nx 7, nu 2, measured with a CasADi rootfinder prototype) spent 1.3 ms per
search direction, but CasADi's FATROP interface takes no user derivative functions (only IPOPT's
has grad_f/jac_g/hess_lag), and the rootfinder's own derivatives cost 44 ms per Hessian; CasADi's
jit of the lifted NLP for FATROP generates 13 MB (expand=False) to 50 MB (expand=True) of C that
gcc -O1 had not compiled after 8 minutes. Other IPOPT options (mu_strategy adaptive, probing, no
NLP scaling, mu_init 1e-2, MUMPS orderings 0/2/4/5/6, max_soc 0): the same or more iterations,
within the noise; IPOPT warm starts from the nominal optimum of a (mu, B) sweep (multipliers
with mu_init 1e-6 ... 1e-2, or the primal point only) took as many or more iterations and ended
in other local minima up to 4.6e-3 s lower in 8 of 16 variants, so sweeps stay cold.
Sweeps: over mu 0.9 ... 0.95 (1-D), neighbour starts 22 iterations against 45 cold, T within
7.7e-7 s of the cold solves; through the sweep engine, Latin-hypercube variants of (mu, B) cold on
2 workers: 40 in 5.6 s (0.14 s a variant), and 1 000 measured directly (BENCH_OCP_SWEEP_CASES=1000)
in 126.2 s = 2.1 min, none failed, 44 iterations median, solve median 0.241 s (target 3 min met;
206.5 s = 3.4 min in session 4).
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


def _cpu_solve(built, repeats=REPEATS):
    """Median wall and CPU time of ``repeats`` cold solves, the last result, the wall times."""
    times, cpu, result = [], [], None
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = ocp.solve(built)
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(times), statistics.median(cpu), result, times


def _measure(label, options):
    built = ocp.build(vd_ocp_1.problem(intervals=150), options)
    median, median_cpu, result, times = _cpu_solve(built)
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




def _condensed_comparison(lifted_options):
    """Lifted vs condensed in this run: solve time ratios and the agreement of T and J."""
    lifted = ocp.build(vd_ocp_1.problem(intervals=150), lifted_options)
    start = time.perf_counter()
    condensed = ocp.build(vd_ocp_1.problem(intervals=150,
                                           transcription=ocp.Transcription(condensed=True)))
    build = time.perf_counter() - start
    nlp = condensed.condensed.nlp
    wall_l, cpu_l, rl, _ = _cpu_solve(lifted)
    wall_c, cpu_c, rc, _ = _cpu_solve(condensed)
    print(f"{'ipopt, condensed collocation':<34} build {build:6.2f} s (interval functions: "
          f"{nlp.evaluation}, {'from the cache' if nlp.cached else 'compiled now'} "
          f"{nlp.build_time_compile_s:.2f} s) | solve median {wall_c:6.3f} s (CPU {cpu_c:.3f}) "
          f"| {rc.iterations:3d} iterations | T = {rc.manoeuvre_time_s:.9f} s | "
          f"J = {rc.objective_s:.9f} s | {rc.status} | {rc.n_variables} variables, "
          f"{rc.n_constraints} constraints")
    _profile(condensed)
    print(f"{'':<34} ratio condensed/lifted (ipopt, simple bounds) in this run: wall "
          f"{wall_c / wall_l:5.2f}, CPU {cpu_c / cpu_l:5.2f} (lifted {wall_l:.3f} s wall, "
          f"{cpu_l:.3f} s CPU, {rl.iterations} iterations); "
          f"|T_condensed - T_lifted| = {abs(rc.manoeuvre_time_s - rl.manoeuvre_time_s):.1e} s, "
          f"|J_condensed - J_lifted| = {abs(rc.objective_s - rl.objective_s):.1e} s "
          f"(issue 17: 1e-6 {'met' if abs(rc.manoeuvre_time_s - rl.manoeuvre_time_s) < 1e-6 else 'NOT met'}); "
          f"ratio solve/0.1-s target: {wall_c / 0.1:.1f} wall, {cpu_c / 0.1:.1f} CPU")


def _sweep_comparison(values=tuple(0.9 + 0.005 * i for i in range(11)), intervals=150):
    """A sweep over mu (issue 17, item 4): the condensed NLP built once (mu an NLP parameter),
    cold starts and neighbour starts, against building and solving the lifted NLP per value
    (on a subset: it is slow); T of the neighbour starts against the cold ones; the CPU time per
    value extrapolated to 1 000 variants on 2 cores (two workers, sweep(..., workers=2))."""
    from scenarios.ocp import studies

    subset = values[::5]
    start, cpu = time.perf_counter(), time.process_time()
    rebuilt = [vd_ocp_1.solve(vd_ocp_1.Parameters(friction_coefficient=mu), intervals)
               for mu in subset]
    t_rebuilt, c_rebuilt = time.perf_counter() - start, time.process_time() - cpu
    measured = {}
    for mode in studies.STARTS:
        start, cpu = time.perf_counter(), time.process_time()
        rows = studies.sweep("friction_coefficient", values, intervals, mode)
        measured[mode] = (rows, time.perf_counter() - start, time.process_time() - cpu)
    cold, t_cold, c_cold = measured["cold"]
    warm, t_warm, c_warm = measured["neighbour"]
    index = {v: i for i, v in enumerate(values)}
    worst = max(abs(cold[index[mu]]["manoeuvre_time_s"] - b.manoeuvre_time_s)
                for mu, b in zip(subset, rebuilt))
    spread = max(abs(w["manoeuvre_time_s"] - c["manoeuvre_time_s"]) for w, c in zip(warm, cold))
    n = len(values)
    print(f"sweep over mu = {values[0]:g} ... {values[-1]:g} ({n} values), N = {intervals}: "
          f"lifted NLP built and solved per value {c_rebuilt / len(subset):.2f} s CPU "
          f"({t_rebuilt / len(subset):.2f} s wall) a value; condensed built once: cold starts "
          f"{c_cold / n:.2f} s CPU ({t_cold / n:.2f} wall) a value, ratio "
          f"{(c_cold / n) / (c_rebuilt / len(subset)):.2f}, max |T - T_rebuilt| = {worst:.1e} s; "
          f"neighbour starts {c_warm / n:.2f} s CPU ({t_warm / n:.2f} wall) a value, ratio "
          f"{(c_warm / n) / (c_rebuilt / len(subset)):.2f}, iterations median "
          f"{statistics.median(r['solver_iteration_count'] for r in warm):.0f} vs cold "
          f"{statistics.median(r['solver_iteration_count'] for r in cold):.0f}, "
          f"max |T_neighbour - T_cold| = {spread:.1e} s (local minima; issue 17 asks 1e-6)")
    print(f"{'':<34} 1 000 variants on 2 cores (workers=2), from the CPU time per value: cold "
          f"{1000 * c_cold / n / 2 / 60:.1f} min, neighbour {1000 * c_warm / n / 2 / 60:.1f} min "
          f"(target 3 min)")


def _sweep_engine(cases=None, intervals=150):
    """The OCP sweep as a user runs it (scenarios.studies.sweep, scenario "vd_ocp_1", issue 17
    item 4): ``cases`` Latin-hypercube variants of mu and B (BENCH_OCP_SWEEP_CASES, default 40),
    cold starts, two worker processes, the compiled interval functions from the cache (a first
    run compiles them once); wall time per variant and the 1 000-variant time it implies
    (measured directly with BENCH_OCP_SWEEP_CASES=1000)."""
    import tempfile

    from scenarios.studies import sweep
    cases = cases or int(os.environ.get("BENCH_OCP_SWEEP_CASES", "40"))
    spec = {"sweep": {"name": "bench_ocp", "scenario": "vd_ocp_1", "design": "latin_hypercube",
                      "samples": cases, "seed": 1, "chunk_size": max(cases // 8, 1)},
            "settings": {"N": intervals, "start": "cold"},
            "parameter": [{"name": "friction_coefficient", "low": 0.8, "high": 1.2},
                          {"name": "stiffness_factor", "low": 8.0, "high": 14.0}]}
    with tempfile.TemporaryDirectory() as folder:
        warm = dict(spec, sweep=dict(spec["sweep"], samples=2, chunk_size=1))
        sweep.run(warm, folder + "/warm", workers=1, progress=False)   # the build, once
        start = time.perf_counter()
        table = sweep.run(spec, folder + "/run", workers=2, progress=False)
        wall = time.perf_counter() - start
    c = table.columns
    per = wall / cases
    print(f"sweep engine, {cases} LHS variants of (mu, B), N = {intervals}, cold, 2 workers: "
          f"{wall:.1f} s wall ({per:.3f} s a variant; solve median "
          f"{statistics.median(c['solve_time_s']):.3f} s, {statistics.median(c['solver_iteration_count']):.0f}"
          f" iterations), {int(table.failed().sum())} failed; 1 000 variants "
          f"{1000 * per / 60:.1f} min (target 3 min: {'met' if 1000 * per <= 180 else 'NOT met'})")


def main():
    print(f"VD-OCP-1, N = 150, collocation Legendre d = 3, tol 1e-8; target solve < "
          f"{TARGET_SOLVE_S} s, T within {TOLERANCE_T * 100:.2f} % of {vd_ocp_1.REFERENCE_TIME_S} s; "
          f"load average now {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (timings scale with it)")
    _measure("ipopt, bounds as constraints", ocp.SolverOptions(detect_simple_bounds=False))
    _measure("ipopt, simple bounds (default)", ocp.SolverOptions(detect_simple_bounds=True))
    _measure("fatrop", ocp.SolverOptions(solver="fatrop"))
    _condensed_comparison(ocp.SolverOptions(detect_simple_bounds=True))
    _sweep_comparison()
    _sweep_engine()


if __name__ == "__main__":
    main()
