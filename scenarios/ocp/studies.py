"""Studies on the VD-OCP-1 corner: how the tyre's coefficients change the minimum time and the line.

Each study solves the benchmark problem (shared/bench/VD-OCP-1.md) for a list of values of one
parameter, each from the benchmark's own cold initial guess, and overlays the results. The
corner has several local minima: at mu = 0.8 the cold start ends at T = 6.75379 s, a warm start
from the mu = 1 optimum at 6.74947 s (0.06 % better), a warm start from the mu = 0.6 optimum at
6.7538 s after 1468 iterations. Warm starts (``warm_start=True``, primal guess only, IPOPT's
default barrier start) are therefore off by default: their iteration counts were erratic
(40 to 1500).

* ``variants`` — the benchmark's section 7: mu = 0.8, (C = 1.3, E = 0), B = 6, with the reference;
* ``mu`` (friction coefficient, D = mu Fz), ``B`` (stiffness factor: the cornering stiffness
  C_alpha = B C D at fixed C and D), ``C`` (shape), ``E`` (curvature: the fall-off after the peak);
* ``load_sensitivity`` — q in mu_axle = mu (1 - q (Fz - Fz0)/Fz0): a degressive tyre loses grip
  on the loaded axle under braking/driving load transfer;
* ``balance`` — the rear/front friction ratio (grip balance: < 1 an oversteering car).

``python -m scenarios run vd_ocp_1_study --set study=mu`` writes the overlay plot, the CSV of
every run and the JSON with T per value.

:func:`sweep` (scenario ``vd_ocp_1_sweep``) solves many values of one quantity on one NLP built
once — condensed collocation with the quantity as an NLP parameter — with cold or neighbour
starts, printing progress and writing each finished value to a CSV at once (resumable):
``python -m scenarios run vd_ocp_1_sweep --set parameter=stiffness_factor --set low=6
--set high=14 --set count=17 --set progress_csv=out/B.csv``.

The sweep engine (:mod:`scenarios.studies.sweep`) runs the same NLP from a spec with ``scenario =
"vd_ocp_1"`` (grids and Latin hypercubes over one or several of ``SWEPT``, chunks, resume,
local processes or Dask): :func:`sweep_cases` is its case function, the spec form is in
:mod:`scenarios.studies.sweep.spec`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from scenarios import ocp
from scenarios.ocp import vd_ocp_1
from scenarios.registry import Parameter, ScenarioResult, scenario

STUDIES = {
    "variants": [("reference", {}), ("mu = 0.8", {"friction_coefficient": 0.8}),
                 ("C = 1.3, E = 0", {"shape_factor": 1.3, "curvature_factor": 0.0}),
                 ("B = 6", {"stiffness_factor": 6.0})],
    "mu": [(f"mu = {v:g}", {"friction_coefficient": v}) for v in (0.6, 0.8, 1.0, 1.2)],
    "B": [(f"B = {v:g} (C_alpha/Fz = {v * 1.9:.1f} /rad)", {"stiffness_factor": v})
          for v in (6.0, 8.0, 10.0, 14.0)],
    "C": [(f"C = {v:g}", {"shape_factor": v}) for v in (1.3, 1.6, 1.9)],
    "E": [(f"E = {v:g}", {"curvature_factor": v}) for v in (-0.5, 0.0, 0.5, 0.97)],
    "load_sensitivity": [(f"q = {v:g}", {"load_sensitivity": v}) for v in (0.0, 0.1, 0.2, 0.3)],
    "balance": [(f"mu_r/mu_f = {v:g}", {"rear_friction_ratio": v}) for v in (0.9, 0.95, 1.0, 1.1)],
}


def study(name: str, intervals: int = 150, options: ocp.SolverOptions = ocp.SolverOptions(),
          warm_start: bool = False):
    """[(label, changes, OCPResult)] for one study (see the module docstring)."""
    if name not in STUDIES:
        raise ocp.OCPError(f"study {name!r}: valid are {sorted(STUDIES)}")
    out = []
    previous = None
    for label, changes in STUDIES[name]:
        p = vd_ocp_1.Parameters().replace(**changes)
        problem = vd_ocp_1.problem(p, intervals)
        if warm_start and previous is not None and previous.success:
            problem = ocp.with_guess(problem, previous)
        result = ocp.solve(problem, options)
        if not result.success and warm_start and previous is not None:
            result = ocp.solve(vd_ocp_1.problem(p, intervals), options)   # cold retry
        out.append((label, changes, result))
        previous = result
    return out


def run_name(changes: dict) -> str:
    """A key prefix naming a run by the values it varies: {} -> "reference",
    {"friction_coefficient": 0.8} -> "friction_coefficient_0p8" (minus as "m")."""
    if not changes:
        return "reference"
    parts = [f"{k}_{v:g}".replace(".", "p").replace("-", "m") for k, v in changes.items()]
    return "_".join(parts)


def summary(runs) -> list[dict]:
    rows = []
    for label, changes, r in runs:
        vx = r.states["longitudinal_velocity_m_s"]
        rows.append({"label": label, **{k: v for k, v in changes.items()},
                     "manoeuvre_time_s": r.manoeuvre_time_s, "objective_s": r.objective_s,
                     "solver_status": r.status, "solver_iteration_count": r.iterations,
                     "minimum_speed_m_s": float(vx.min()),
                     "arc_length_at_minimum_speed_m": float(r.s_m[np.argmin(vx)]),
                     "exit_speed_m_s": float(vx[-1]),
                     "peak_front_slip_angle_rad": float(np.abs(r.outputs["slip_angle_front_rad"]).max()),
                     "peak_rear_slip_angle_rad": float(np.abs(r.outputs["slip_angle_rear_rad"]).max()),
                     "apex_arc_length_m": float(r.s_m[np.argmax(r.states["lateral_offset_m"])])})
    return rows


@scenario("vd_ocp_1_study", "VD-OCP-1 corner: minimum time and line vs tyre coefficients "
          "(variants of section 7, mu, B, C, E, load sensitivity, grip balance)",
          parameters=(Parameter("study", "variants", "-", "which study", choices=tuple(STUDIES)),
                      Parameter("N", 150, "-", "intervals in s (a multiple of 3)", low=3, high=3000),
                      Parameter("solver", "ipopt", "-", "NLP solver", choices=ocp.SOLVERS)),
          uses_vehicle=False)
def run_study(setup, values):
    from scenarios.ocp import plots as ocp_plots

    runs = study(values.study, values.N, ocp.SolverOptions(solver=values.solver))
    rows = summary(runs)
    labels = [f"{label}: T = {r.manoeuvre_time_s:.4f} s" for label, _, r in runs]
    figure = ocp_plots.figure([r for _, _, r in runs], labels=labels,
                              title=f"VD-OCP-1 study '{values.study}', N = {values.N}")
    columns = {"arc_length_m": runs[0][2].s_m}
    names = [run_name(changes) for _, changes, _ in runs]
    for name, (label, _, r) in zip(names, runs):
        for key in ("longitudinal_velocity_m_s", "lateral_offset_m", "steer_angle_rad"):
            columns[f"{name}_{key}"] = r.states[key]
        columns[f"{name}_time_s"] = r.time_s
    metrics = {f"{name}_{k}": v for name, row in zip(names, rows) for k, v in row.items()
               if k in ("manoeuvre_time_s", "solver_status", "minimum_speed_m_s", "exit_speed_m_s")}
    metrics["all_solved"] = all(r.success for _, _, r in runs)
    return ScenarioResult(metrics=metrics, columns=columns, figure=figure,
                          inputs={"runs": rows, "benchmark": "shared/bench/VD-OCP-1.md",
                                  "model": vd_ocp_1.MODEL_LINE})


# --------------------------------------------------------------------------------------------
# sweeps: one NLP, built once with the swept quantity as an NLP parameter, solved per value
# --------------------------------------------------------------------------------------------
SWEPT = {"friction_coefficient": ("mu", "-"), "stiffness_factor": ("B", "1/rad"),
         "shape_factor": ("C", "-"), "curvature_factor": ("E", "-"),
         "load_sensitivity": ("q", "-"), "rear_friction_ratio": ("mu_r/mu_f", "-")}
STARTS = ("cold", "neighbour")
SWEEP_COLUMNS = ("value", "manoeuvre_time_s", "objective_s", "solver_status", "success",
                 "solver_iteration_count", "solve_time_s", "start", "minimum_speed_m_s",
                 "exit_speed_m_s", "max_constraint_violation_ratio")


def _typed(row: dict) -> dict:
    """A row read back from the CSV with the types of a fresh one."""
    typed = dict(row)
    for key in SWEEP_COLUMNS:
        if key in ("solver_status", "start"):
            continue
        typed[key] = (row[key] == "True" if key == "success"
                      else int(float(row[key])) if key == "solver_iteration_count"
                      else float(row[key]))
    return typed


def _chunk(arguments):
    """One worker of a parallel sweep: a contiguous run of the values (module level, so that a
    process pool can call it)."""
    parameter, values, intervals, start, out, options = arguments
    return sweep(parameter, values, intervals, start, progress=print, out=out, options=options)


def sweep(parameter: str, values, intervals: int = 150, start: str = "cold", progress=None,
          out=None, options: ocp.SolverOptions = ocp.SolverOptions(),
          workers: int = 1) -> list[dict]:
    """VD-OCP-1 solved for every value of one parameter (a field of vd_ocp_1.Parameters, see
    ``SWEPT``), the NLP built once — condensed collocation with ``parameter`` as its NLP
    parameter — and solved per value (in sorted order).

    start: "cold" — every value from the benchmark's initial guess (the answer of an independent
    cold solve); "neighbour" — from the last solved value's solution and multipliers (IPOPT warm
    start). The corner has many local minima a few 1e-3 s apart: a neighbour start often ends in a
    different (usually lower) one; it takes fewer iterations when the values are close (measured
    at N = 60, mu in steps of 0.05: 18-29 against 36-47 cold).
    progress(line) is called after every value (e.g. print); out: a CSV path written row by row
    (flushed), so finished values are never lost, and read back first: values already in it with
    a successful solve are not solved again (resume). Failures are rows with their status.
    workers > 1: the values split into that many contiguous runs, each solved in its own process
    (its own build; neighbour starts within a run), all appending to ``out`` (one line per write)
    and printing their progress.
    Returns the rows (dicts, ``SWEEP_COLUMNS``) in the order of the values."""
    import csv
    import os

    if parameter not in SWEPT:
        raise ocp.OCPError(f"sweep parameter {parameter!r}: valid are {sorted(SWEPT)}")
    if start not in STARTS:
        raise ocp.OCPError(f"sweep start {start!r}: valid are {STARTS}")
    values = sorted(float(v) for v in values)
    base = vd_ocp_1.Parameters()
    for v in values:   # every value checked before any work (the dataclass's ranges)
        base.replace(**{parameter: v})
    done = {}
    if out is not None and os.path.exists(out):
        with open(out, newline="") as existing:
            for row in csv.DictReader(existing):
                if row.get("success") == "True":
                    done[float(row["value"])] = _typed(row)
    if workers > 1:
        return _parallel(parameter, values, intervals, start, out, options, workers, done)
    problem = vd_ocp_1.problem(base, intervals, ocp.Transcription(condensed=True),
                               parameters=(parameter,))
    built = ocp.build(problem, options)
    handle: Any = None
    if out is not None:
        fresh = not os.path.exists(out) or os.path.getsize(out) == 0
        handle = open(out, "a", newline="")
        writer = csv.DictWriter(handle, fieldnames=SWEEP_COLUMNS)
        if fresh:
            writer.writeheader()
            handle.flush()
    rows: list[dict] = []
    previous: ocp.OCPResult | None = None
    try:
        for i, value in enumerate(values):
            if value in done:
                rows.append(done[value])
                continue
            warm: ocp.OCPResult | None = (previous if start == "neighbour" and previous is not
                                          None and previous.success else None)
            result = ocp.solve(built, parameters={parameter: value}, start=warm)
            vx = result.states["longitudinal_velocity_m_s"]
            row = {"value": value, "manoeuvre_time_s": result.manoeuvre_time_s,
                   "objective_s": result.objective_s, "solver_status": result.status,
                   "success": result.success, "solver_iteration_count": result.iterations,
                   "solve_time_s": result.solve_time_s,
                   "start": "neighbour" if warm is not None else "cold",
                   "minimum_speed_m_s": float(vx.min()), "exit_speed_m_s": float(vx[-1]),
                   "max_constraint_violation_ratio": result.constraint_violation}
            rows.append(row)
            if handle is not None:
                writer.writerow(row)
                handle.flush()
            if progress is not None:
                progress(f"[{i + 1}/{len(values)}] {parameter} = {value:g}: T = "
                         f"{result.manoeuvre_time_s:.6f} s, {result.iterations} iterations, "
                         f"{result.solve_time_s:.2f} s, {result.status}")
            previous = result
    finally:
        if handle is not None:
            handle.close()
    return rows


def _parallel(parameter, values, intervals, start, out, options, workers, done):
    import csv
    import os
    import tempfile
    from concurrent.futures import ProcessPoolExecutor

    todo = [v for v in values if v not in done]
    runs = [list(run) for run in np.array_split(np.array(todo), min(workers, max(len(todo), 1)))
            if len(run)]
    target = out
    if target is None:   # the workers still write somewhere, and the rows come back
        folder = tempfile.mkdtemp(prefix="vd_ocp_sweep_")
        target = os.path.join(folder, "sweep.csv")
    if not os.path.exists(target) or os.path.getsize(target) == 0:
        with open(target, "w", newline="") as handle:
            csv.DictWriter(handle, fieldnames=SWEEP_COLUMNS).writeheader()
    with ProcessPoolExecutor(max_workers=len(runs) or 1) as pool:
        results = list(pool.map(_chunk, [(parameter, [float(v) for v in run], intervals, start,
                                          target, options) for run in runs]))
    rows = {float(r["value"]): r for chunk in results for r in chunk}
    rows.update(done)
    return [rows[v] for v in values]


@scenario("vd_ocp_1_sweep", "VD-OCP-1 corner: minimum time over a swept tyre/vehicle quantity "
          "(one condensed NLP with the quantity as a parameter, solved per value)",
          parameters=(Parameter("parameter", "friction_coefficient", "-", "the swept quantity",
                                choices=tuple(SWEPT)),
                      Parameter("low", 0.8, "-", "first value (in the quantity's unit)"),
                      Parameter("high", 1.2, "-", "last value (in the quantity's unit)"),
                      Parameter("count", 9, "-", "number of values", low=1, high=100000),
                      Parameter("N", 150, "-", "intervals in s (a multiple of 3)", low=3, high=3000),
                      Parameter("start", "cold", "-", "initial point of each solve",
                                choices=STARTS),
                      Parameter("workers", 1, "-", "processes (each solves a contiguous run of "
                                "the values)", low=1, high=64),
                      Parameter("progress_csv", "", "-",
                                "CSV written row by row while the sweep runs and read back to "
                                "resume ('' for none)")),
          uses_vehicle=False)
def run_sweep(setup, values):
    from scenarios.ocp import plots as ocp_plots

    grid = np.linspace(values.low, values.high, values.count)
    rows = sweep(values.parameter, grid, values.N, values.start, progress=print,
                 out=values.progress_csv or None, workers=values.workers)
    symbol, unit = SWEPT[values.parameter]
    figure = ocp_plots.sweep_figure(rows, values.parameter, symbol, unit,
                                    title=f"VD-OCP-1, N = {values.N}: minimum time vs "
                                          f"{symbol} ({values.start} starts)")
    columns = {k: np.array([float(r[k]) for r in rows]) for k in SWEEP_COLUMNS
               if k not in ("solver_status", "start", "success")}
    columns["success"] = np.array([1.0 if str(r["success"]) == "True" else 0.0 for r in rows])
    ok = [r for r in rows if str(r["success"]) == "True"]
    metrics = {"solved_count": len(ok), "failed_count": len(rows) - len(ok),
               "total_solve_time_s": float(sum(float(r["solve_time_s"]) for r in rows)),
               "mean_iteration_count": float(np.mean([float(r["solver_iteration_count"])
                                                      for r in rows])),
               "fastest_manoeuvre_time_s": min((float(r["manoeuvre_time_s"]) for r in ok),
                                               default=None)}
    return ScenarioResult(metrics=metrics, columns=columns, figure=figure,
                          inputs={"parameter": values.parameter, "unit": unit,
                                  "values": [float(v) for v in grid],
                                  "solver_status": [r["solver_status"] for r in rows],
                                  "start": [r["start"] for r in rows],
                                  "benchmark": "shared/bench/VD-OCP-1.md",
                                  "model": vd_ocp_1.MODEL_LINE})


# --------------------------------------------------------------------------------------------
# the sweep engine's hook: ``scenario = "vd_ocp_1"`` in a sweep spec (scenarios.studies.sweep)
# --------------------------------------------------------------------------------------------
SWEEP_SPEC_SETTINGS = {"N": 150, "start": "cold"}     # [settings] of a vd_ocp_1 sweep spec
PROJECT_MODEL_INTERVALS = 30   # settings.N's default on a project model (as vd_ocp_1_fidelity)
SWEEP_SPEC_METRICS = ("manoeuvre_time_s", "objective_s", "solver_iteration_count",
                      "solve_time_s", "neighbour_start", "minimum_speed_m_s", "exit_speed_m_s",
                      "max_constraint_violation_ratio")
_BUILT: dict[tuple, ocp.Built] = {}     # one build per process and (N, swept names)


def sweep_spec_settings(table: dict, where: str = "<spec>", model: str = "benchmark") -> dict:
    """The [settings] of a ``scenario = "vd_ocp_1"`` sweep spec, checked: ``N`` (intervals, a
    multiple of 3 in [3, 3000], default 150 on the benchmark's model, PROJECT_MODEL_INTERVALS
    on a project model) and ``start`` ("cold" | "neighbour", default "cold"); ScenarioError
    (one line, naming the key) otherwise."""
    from scenarios.errors import ScenarioError

    unknown = sorted(set(table) - set(SWEEP_SPEC_SETTINGS))
    if unknown:
        raise ScenarioError(f"{where}: unknown key settings.{unknown[0]} for scenario vd_ocp_1; "
                            f"expected one of {sorted(SWEEP_SPEC_SETTINGS)}")
    defaults = dict(SWEEP_SPEC_SETTINGS)
    if model != "benchmark":
        defaults["N"] = PROJECT_MODEL_INTERVALS
    values = {**defaults, **table}
    n = values["N"]
    if isinstance(n, bool) or not isinstance(n, int) or not 3 <= n <= 3000 or n % 3:
        raise ScenarioError(f"{where}: settings.N = {n!r} must be an integer multiple of 3 in "
                            f"[3, 3000] (intervals; the road has 3 segments)")
    if values["start"] not in STARTS:
        raise ScenarioError(f"{where}: settings.start = {values['start']!r} must be one of "
                            f"{'|'.join(STARTS)}")
    return values


def sweep_spec_parameter(name: str, where: str = "<spec>", label: str = "parameter.name"):
    """A parameter name of a vd_ocp_1 sweep spec: one of ``SWEPT`` (fields of
    vd_ocp_1.Parameters made NLP parameters); ScenarioError naming it and the valid ones."""
    from scenarios.errors import ScenarioError

    if name not in SWEPT:
        raise ScenarioError(f"{where}: {label} = {name!r} is not an NLP parameter of vd_ocp_1; "
                            f"expected one of {sorted(SWEPT)}")


def _built_for(intervals: int, names: tuple[str, ...]) -> ocp.Built:
    key = (intervals, names)
    if key not in _BUILT:
        problem = vd_ocp_1.problem(vd_ocp_1.Parameters(), intervals,
                                   ocp.Transcription(condensed=True), parameters=names)
        _BUILT[key] = ocp.build(problem)
    return _BUILT[key]


def sweep_cases(inputs: dict, spec) -> dict:
    """One chunk of a ``scenario = "vd_ocp_1"`` sweep (the sweep engine's custom-scenario call
    ``function(inputs, spec)``): every case is VD-OCP-1 with the spec's parameters (names of
    ``SWEPT``, values in their own units) as the values of the NLP parameters of one condensed
    NLP, built once per process (``_BUILT``) and solved per case.

    settings.start "cold": each case from the benchmark's initial guess — the answer of an
    independent cold solve, so a chunk's results do not depend on the others (the engine's
    resume guarantee). "neighbour": the chunk's cases solved in sorted order, each from the
    solution and multipliers of the nearest already solved case of the same chunk (distance
    scaled by each parameter's range; the first case of a chunk starts cold), and a failed
    neighbour start retried cold — fewer iterations, but the corner has local minima a few 1e-3
    s apart, so T may differ from a cold solve's by that much. The chunk, not the executor,
    fixes the results either way.
    Metrics ``SWEEP_SPEC_METRICS``; a case whose solve does not succeed is failed with its
    IPOPT status (and T, iterations) as the reason.

    ``sweep.model = "single_track" | "two_track"``: the same corner on a project model
    (:func:`project_model_cases`)."""
    if spec.model != "benchmark":
        return project_model_cases(inputs, spec)
    settings = sweep_spec_settings(dict(spec.settings), spec.source)
    names = tuple(p.name for p in spec.parameters)
    for name in names:
        sweep_spec_parameter(name, spec.source)
    base = vd_ocp_1.Parameters()
    points = np.stack([np.asarray(inputs[n], float) for n in names], axis=1)
    m = len(points)
    for point in points:   # each case checked before any work (the dataclass's ranges)
        base.replace(**dict(zip(names, (float(v) for v in point))))
    built = _built_for(int(settings["N"]), names)
    span = np.array([max(p.high - p.low, 1e-12) for p in spec.parameters])
    out = {k: np.full(m, np.nan) for k in SWEEP_SPEC_METRICS}
    failure = np.full(m, "", dtype=object)
    solved: list[tuple[np.ndarray, ocp.OCPResult]] = []
    order = np.lexsort(points.T[::-1]) if settings["start"] == "neighbour" else range(m)
    for i in order:
        values = {n: float(v) for n, v in zip(names, points[i])}
        warm = None
        if settings["start"] == "neighbour" and solved:
            distance = [float(np.sum(((p - points[i]) / span) ** 2)) for p, _ in solved]
            warm = solved[int(np.argmin(distance))][1]
        result = ocp.solve(built, parameters=values, start=warm)
        if warm is not None and not result.success:
            result, warm = ocp.solve(built, parameters=values), None   # cold retry
        for key, value in _case_metrics(result, warm is not None,
                                        "longitudinal_velocity_m_s").items():
            out[key][i] = value
        failure[i] = _failure(result)
        if result.success:
            solved.append((points[i], result))
    out["failure"] = failure.astype(str)
    return out


def _case_metrics(result: ocp.OCPResult, warm: bool, speed: str) -> dict:
    """SWEEP_SPEC_METRICS of one solved case (``speed``: the model's name of vx)."""
    vx = result.states[speed]
    return {"manoeuvre_time_s": result.manoeuvre_time_s, "objective_s": result.objective_s,
            "solver_iteration_count": result.iterations, "solve_time_s": result.solve_time_s,
            "neighbour_start": float(warm), "minimum_speed_m_s": float(vx.min()),
            "exit_speed_m_s": float(vx[-1]),
            "max_constraint_violation_ratio": result.constraint_violation}


def _failure(result: ocp.OCPResult) -> str:
    """A case's failure reason ("" when the solve succeeded)."""
    return "" if result.success else (f"solver status {result.status} after "
                                      f"{result.iterations} iterations "
                                      f"(T = {result.manoeuvre_time_s:.6f} s)")


# --------------------------------------------------------------------------------------------
# the project's models (``sweep.model = "single_track" | "two_track"``)
# --------------------------------------------------------------------------------------------
_REFERENCE: dict[int, ocp.OCPResult] = {}   # the benchmark's optimum per N (every case's start)
_PROJECT_BUILT: dict[tuple, ocp.Built] = {}   # single track: one condensed NLP per process
# a project-model case's solver options: the Opti NLP unexpanded (the MF87 equations are large,
# as in vd_ocp_1_fidelity), and an iteration cap (measured at N = 15 and 30 on the single track:
# solves that converge take 29-116 iterations; one that does not ran all 3 000, 190 s)
PROJECT_MODEL_OPTIONS = ocp.SolverOptions(expand=False, max_iterations=500)


def _reference(intervals: int) -> ocp.OCPResult:
    """The benchmark model's cold optimum at N (the start of every project-model case, as in
    vd_ocp_1_fidelity: the project models' own constant guess starts at zero slip)."""
    if intervals not in _REFERENCE:
        _REFERENCE[intervals] = vd_ocp_1.solve(intervals=intervals)
    return _REFERENCE[intervals]


def project_model_cases(inputs: dict, spec) -> dict:
    """One chunk of a ``scenario = "vd_ocp_1"`` sweep on a project model (``sweep.model``), the
    spec's vehicle (default ``vd_ocp_1_car``: the benchmark's car data on the project's
    parameters, scenarios.ocp.models.vd_ocp_1_car) and tyres; parameters are the batch
    scenarios' tyre factors (``front.Q``, ``rear.Q``, ``tyres.Q``) and ``vehicle.FIELD``.

    Every case starts from the benchmark model's optimum at the same N ("cold": the same start
    for each case) or, with settings.start "neighbour", from the nearest solved case of its
    chunk (a failed one retried from the benchmark's). A case that fails either way is tried
    once more from its nearest solved case of the chunk (``neighbour_start`` 1 then), so that
    the chunk, not the executor, fixes every answer. IPOPT stops at 500 iterations
    (PROJECT_MODEL_OPTIONS): the single track's NLP converges from some starts and not from
    others (module text of scenarios.ocp.models).
    * single_track: one condensed NLP (scenarios.ocp.condensed) per vehicle group, with the tyre
      factors as its NLP parameters (their CasADi symbols through ``Tyre.variant``), solved per
      case;
    * two_track: the Opti formulation built per case (its factors in the equations; about 1 s
      against a solve of about 10 s at N = 30): the condensed Newton on the collocation states
      does not converge from the benchmark's optimum there, since the wheel-spin states are
      stiff over an interval (measured: the residual stalls at 13-15 from the Euler guess).
    Metrics as :func:`sweep_cases`."""
    from scenarios.ocp import models
    from scenarios.studies.sweep.cases import grouped

    settings = sweep_spec_settings(dict(spec.settings), spec.source, spec.model)
    intervals = int(settings["N"])
    tyre_names = tuple(p.name for p in spec.parameters if not p.name.startswith("vehicle."))
    span = {p.name: max(p.high - p.low, 1e-12) for p in spec.parameters}
    road = vd_ocp_1.road()

    def group(params, front, rear, part, spec_):
        m = len(next(iter(part.values())))
        reference = _reference(intervals)
        factors = [{n: float(np.asarray(part[n])[j]) for n in tyre_names} for j in range(m)]
        built = None
        if spec.model == "single_track" and tyre_names:
            key = (intervals, tyre_names, repr(params))
            if key not in _PROJECT_BUILT:
                _PROJECT_BUILT.clear()      # one vehicle group's NLP at a time
                _PROJECT_BUILT[key] = ocp.build(models.parametric(
                    spec.model, params, tyre_names, road, intervals, guess=reference,
                    transcription=ocp.Transcription(condensed=True)), PROJECT_MODEL_OPTIONS)
            built = _PROJECT_BUILT[key]
        out = {k: np.full(m, np.nan) for k in SWEEP_SPEC_METRICS}
        failure = np.full(m, "", dtype=object)
        solved: list[tuple[dict, ocp.OCPResult]] = []

        def nearest(j):
            distance = [sum(((f[n] - factors[j][n]) / span[n]) ** 2 for n in tyre_names)
                        for f, _ in solved]
            return solved[int(np.argmin(distance))][1]

        def solve(j, warm):
            return _solve_project_case(spec.model, params, factors[j], road, intervals,
                                       reference, built, warm)

        def record(j, result, warm):
            for name, value in _case_metrics(result, warm, "vx_m_s").items():
                out[name][j] = value
            failure[j] = _failure(result)
            if result.success:
                solved.append((factors[j], result))

        retry = []
        for j in range(m):
            warm = nearest(j) if settings["start"] == "neighbour" and solved else None
            result = solve(j, warm)
            if warm is not None and not result.success:
                result, warm = solve(j, None), None        # from the benchmark's optimum
            if not result.success:
                retry.append(j)
            record(j, result, warm is not None)
        for j in retry:   # the failures once more, from their nearest solved case
            if solved:
                result = solve(j, nearest(j))
                if result.success:
                    record(j, result, True)
        out["failure"] = failure.astype(str)
        return out

    return grouped(group)(inputs, spec)


def _solve_project_case(kind, params, factors, road, intervals, reference, built, warm):
    """One project-model case: on the condensed NLP ``built`` (its parameters the factors) or
    an Opti NLP built for these factors; from ``warm`` (a solved neighbour) or the benchmark's
    optimum."""
    from scenarios.ocp import models
    from scenarios.studies.factors import build_model, with_factors

    if built is not None:
        return ocp.solve(built, parameters=factors, start=warm)
    vehicle_model = build_model(with_factors(params, factors), kind)
    problem = models.problem(vehicle_model, road, intervals, guess=warm or reference)
    return ocp.solve(problem, PROJECT_MODEL_OPTIONS)
