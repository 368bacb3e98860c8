"""The VD-OCP-1 corner on three models of rising fidelity — what fidelity changes in the optimum.

1. the benchmark's own single track (shared/bench/VD-OCP-1.md): pure MF lateral curves with
   D = mu Fz, friction ellipse per axle, quasi-static longitudinal load transfer;
2. the project's ``vehicle.single_track`` with the ``bakker1987`` tyre (Bakker, Nyborg & Pacejka
   1987: load-dependent coefficients, the paper's combined slip) — no friction ellipse, the tyre
   model limits the forces;
3. the project's ``vehicle.two_track`` with the same tyre: lateral load transfer (wheel loads) and
   wheel-spin states driven by wheel torques (``m.control`` distributes the force command).

The same car data (VD-OCP-1: m, Iz, lf, lr, h, drag, rear drive, 70 % front braking) are put
into the project's vehicle parameters (scenarios.ocp.models.vd_ocp_1_car); the road, bounds,
costs and power limit are the benchmark's. Each project model starts from the benchmark model's
optimum (measured: the two-track from the single track's optimum took 316 iterations, from the
benchmark's 62, to the same T). The project models are solved without SX expansion (their MF87
equations are large; see ocp.SolverOptions.expand).
"""

from __future__ import annotations

import numpy as np

from scenarios import ocp
from scenarios.ocp import models as ocp_vehicle
from scenarios.ocp import vd_ocp_1
from scenarios.registry import Parameter, ScenarioResult, scenario

MODELS = ("benchmark", "single_track", "two_track")


def fidelity(intervals: int = 30, models=MODELS, solver: str = "ipopt"):
    """[(label, OCPResult)] for the chosen models, in order of fidelity."""
    import vehicle

    runs = []
    road = vd_ocp_1.road()
    base = vd_ocp_1.solve(intervals=intervals, options=ocp.SolverOptions(solver=solver))
    if "benchmark" in models:
        runs.append(("VD-OCP-1 model (MF curve, ellipse)", base))
    guess = base
    car = ocp_vehicle.vd_ocp_1_car()
    for kind in ("single_track", "two_track"):
        if kind not in models:
            continue
        m = vehicle.single_track(car) if kind == "single_track" else vehicle.two_track(car)
        problem = ocp_vehicle.problem(m, road, intervals, guess=guess)
        result = ocp.solve(problem, ocp.SolverOptions(solver=solver, expand=False))
        label = ("project single track, bakker1987, MF87 combined slip" if kind == "single_track"
                 else "project two track, bakker1987, wheel loads + wheel spin")
        runs.append((label, result))
    return runs


def _vx(result):
    states = result.states
    return states.get("longitudinal_velocity_m_s", states.get("vx_m_s"))


@scenario("vd_ocp_1_fidelity", "VD-OCP-1 corner on the benchmark model, the project single track "
          "and the two track (bakker1987 tyre): what fidelity changes in the optimum",
          parameters=(Parameter("N", 30, "-", "intervals in s (a multiple of 3)", low=3, high=3000),
                      Parameter("models", "benchmark,single_track,two_track", "-",
                                "models to solve, in order of fidelity", choices=MODELS,
                                kind="subset"),
                      Parameter("solver", "ipopt", "-", "NLP solver", choices=ocp.SOLVERS)),
          uses_vehicle=False)
def run_fidelity(setup, values):
    from scenarios.ocp import plots as ocp_plots
    from scenarios.errors import ScenarioError

    models = tuple(m.strip() for m in values.models.split(",") if m.strip())
    unknown = set(models) - set(MODELS)
    if unknown or not models:
        raise ScenarioError(f"models = {values.models!r}: expected a comma-separated subset of "
                            f"{', '.join(MODELS)}")
    runs = fidelity(values.N, models, values.solver)
    for _, r in runs:  # the plots read the benchmark's state names
        if "vx_m_s" in r.states:
            r.states["longitudinal_velocity_m_s"] = r.states["vx_m_s"]
    labels = [f"{label}: T = {r.manoeuvre_time_s:.4f} s" for label, r in runs]
    figure = ocp_plots.figure([r for _, r in runs], labels=labels,
                              title=f"VD-OCP-1 corner, model fidelity, N = {values.N}")
    metrics, columns = {}, {"arc_length_m": runs[0][1].s_m}
    for (label, r), key in zip(runs, models):
        vx = _vx(r)
        metrics.update({f"{key}_manoeuvre_time_s": r.manoeuvre_time_s,
                        f"{key}_objective_s": r.objective_s,
                        f"{key}_solver_status": r.status,
                        f"{key}_solver_iteration_count": r.iterations,
                        f"{key}_solve_time_s": r.solve_time_s,
                        f"{key}_build_time_s": r.build_time_s,
                        f"{key}_minimum_speed_m_s": float(np.min(vx)),
                        f"{key}_exit_speed_m_s": float(vx[-1]),
                        f"{key}_peak_front_slip_angle_rad":
                            float(np.abs(r.outputs["slip_angle_front_rad"]).max())})
        columns[f"{key}_time_s"] = r.time_s
        columns[f"{key}_speed_m_s"] = vx
        columns[f"{key}_lateral_offset_m"] = r.states["lateral_offset_m"]
    return ScenarioResult(metrics=metrics, columns=columns, figure=figure,
                          inputs={"models": list(models), "car": "VD-OCP-1 data on vehicle "
                                  "parameters (scenarios.ocp.models.vd_ocp_1_car)",
                                  "model": "VD-OCP-1 benchmark single track beside the project's "
                                  "single_track and two_track on its car (rigid chassis, "
                                  "bakker1987 tyres)"})
