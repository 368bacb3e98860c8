"""Optimal braking in a turn: the most deceleration that keeps the car on a given circle.

From steady circling on radius R at lateral acceleration a_y0 (the ISO 7975 initial condition,
as in scenarios.braking_in_turn), the car must stay within |n| <= ``lateral_limit_m`` of the circle
for an arc of length L; the objective is the lowest speed at the end of the arc (time weight 0,
terminal weight 1 on vx), with the benchmark's force-rate regularisation and a steer-rate weight of 1e-2 (100 x the
benchmark's: without it the steer chatters where the final speed does not depend on it).
Model: the VD-OCP-1 single track (shared/bench/VD-OCP-1.md), brake balance 70 % front.

Bound to compare with: a point mass with the friction circle a_t^2 + (v^2/R)^2 <= (mu g)^2 brakes
along v dv/ds = -sqrt((mu g)^2 - v^4/R^2), i.e. v^2 = mu g R sin(phi0 - 2 s/R) with
sin(phi0) = v0^2/(mu g R) — the most any car with friction coefficient mu can do; the single track
falls short of it by its fixed brake balance and its load transfer.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from scenarios import ocp, vd_ocp_1
from scenarios.registry import Parameter, ScenarioResult, scenario

S = vd_ocp_1.STATE_NAMES


def steady_circle(p: vd_ocp_1.Parameters, speed_m_s: float, radius_m: float) -> dict:
    """The steady state of the VD-OCP-1 model on the centre line of a circle (n = xi = 0,
    r = vx / R): vy, delta and Fx from dvx/dt = dvy/dt = dr/dt = 0 (scipy root on the same
    equations the OCP uses)."""
    curvature = 1.0 / radius_m
    r = speed_m_s * curvature

    def residual(z):
        vy, delta, fx = z
        x = [speed_m_s, vy, r, 0.0, 0.0, delta]
        d, _ = vd_ocp_1.time_derivatives(x, [0.0, fx * 1000.0], curvature, p)
        return [d[0], d[1], d[2]]

    guess = [0.0, p.wheelbase_m * curvature, 0.3]
    solution = optimize.root(residual, guess, method="hybr", options={"xtol": 1e-13})
    if not solution.success or max(abs(v) for v in residual(solution.x)) > 1e-9:
        raise ocp.OCPError(f"no steady state at {speed_m_s:g} m/s on a {radius_m:g} m circle "
                           f"({solution.message}); expected a speed below the grip limit")
    vy, delta, fx = solution.x
    return {S[0]: speed_m_s, S[1]: float(vy), S[2]: r, S[3]: 0.0, S[4]: 0.0, S[5]: float(delta),
            "longitudinal_force_n": float(fx * 1000.0)}


def braking_problem(p: vd_ocp_1.Parameters = vd_ocp_1.Parameters(), radius_m: float = 100.0,
                    lateral_acceleration_m_s2: float = 5.0, length_m: float = 20.0,
                    lateral_limit_m: float = 0.5, intervals: int = 60,
                    steer_rate_weight: float = 1e-2) -> ocp.Problem:
    speed = math.sqrt(lateral_acceleration_m_s2 * radius_m)
    steady = steady_circle(p, speed, radius_m)
    road = ocp.Road((length_m,), (1.0 / radius_m,), p.road_width_m, lateral_limit_m)
    base = vd_ocp_1.problem(p, 3)
    guess = {k: v for k, v in steady.items()}
    return ocp.Problem(
        model=base.model, road=road, intervals=intervals, transcription=base.transcription,
        initial_state={k: steady[k] for k in S},
        state_bounds=dict(base.state_bounds), control_bounds=dict(base.control_bounds),
        # the final speed is flat in the steer history on much of the arc: a stronger steer-rate
        # regularisation than the benchmark's 1e-4 removes a chattering (bang-bang) steer
        control_square_weights={"steer_rate_rad_s": steer_rate_weight},
        control_rate_weights=dict(base.control_rate_weights),
        initial_guess=guess, lateral_offset_state=S[3],
        time_weight=0.0, terminal_weights={S[0]: 1.0})


def point_mass_bound(s_m, speed0_m_s, radius_m, mu, g=9.81):
    """Speed [m/s] of the friction-circle point mass braking as hard as it can on the circle."""
    limit = mu * g * radius_m
    phase = math.asin(min(speed0_m_s ** 2 / limit, 1.0)) - 2.0 * np.asarray(s_m) / radius_m
    return np.sqrt(limit * np.sin(np.maximum(phase, 0.0)))


@scenario("vd_ocp_braking_in_turn", "optimal braking on a circle (most deceleration keeping the "
          "car within a lane of the circle), VD-OCP-1 single track, vs the point-mass bound",
          parameters=(Parameter("radius_m", 100.0, "m", "circle radius", low=20.0, high=1000.0),
                      Parameter("lateral_acceleration_m_s2", 5.0, "m/s^2",
                                "initial steady lateral acceleration", low=0.5, high=9.0),
                      Parameter("length_m", 20.0, "m", "arc length of the braking run",
                                low=5.0, high=300.0),
                      Parameter("lateral_limit_m", 0.5, "m", "allowed |n| about the circle",
                                low=0.0, high=3.0),
                      Parameter("N", 60, "-", "intervals", low=3, high=3000),
                      Parameter("mu", 1.0, "-", "friction coefficient", low=0.3, high=2.0)),
          uses_vehicle=False)
def run_braking(setup, values):
    from scenarios import ocp_plots

    p = vd_ocp_1.Parameters().replace(friction_coefficient=values.mu)
    problem = braking_problem(p, values.radius_m, values.lateral_acceleration_m_s2,
                              values.length_m, values.lateral_limit_m, values.N)
    result = ocp.solve(problem)
    vx = result.states[S[0]]
    v0 = float(vx[0])
    bound = point_mass_bound(result.s_m, v0, values.radius_m, values.mu, p.gravity_m_s2)
    mean_deceleration = (v0 ** 2 - vx[-1] ** 2) / (2.0 * values.length_m)
    bound_deceleration = (v0 ** 2 - bound[-1] ** 2) / (2.0 * values.length_m)
    figure = ocp_plots.figure(result, labels=[f"optimal braking: v(L) = {vx[-1]:.3f} m/s"],
                              title=f"Optimal braking on a {values.radius_m:g} m circle from "
                                    f"a_y = {values.lateral_acceleration_m_s2:g} m/s^2, "
                                    f"|n| <= {values.lateral_limit_m:g} m: {result.status}")
    speed_axis = figure.axes[2]
    speed_axis.plot(result.s_m, bound, "k--", lw=1.2, label="point-mass friction-circle bound")
    speed_axis.legend(fontsize=7)
    metrics = {
        "final_speed_m_s": float(vx[-1]),
        "initial_speed_m_s": v0,
        "mean_deceleration_m_s2": float(mean_deceleration),
        "point_mass_bound_final_speed_m_s": float(bound[-1]),
        "point_mass_bound_mean_deceleration_m_s2": float(bound_deceleration),
        "deceleration_ratio_to_bound": float(mean_deceleration / bound_deceleration),
        "manoeuvre_time_s": result.manoeuvre_time_s,
        "solver_status": result.status,
        "solver_iterations": result.iterations,
        "solve_time_s": result.solve_time_s,
        "build_time_s": result.build_time_s,
        "worst_constraint": result.worst_constraint,
    }
    columns = result.to_columns()
    columns["point_mass_bound_speed_m_s"] = bound
    return ScenarioResult(metrics=metrics, columns=columns, figure=figure,
                          notes=[] if result.success else [result.report()])
