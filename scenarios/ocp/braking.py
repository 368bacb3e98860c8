"""Optimal braking in a turn (the most deceleration that keeps the car on a given circle),
compared with the simulated braking-in-turn manoeuvre on the same car, circle and lane.

Both answers use one model, the VD-OCP-1 single track (shared/bench/VD-OCP-1.md: pure MF lateral
curves with D = mu Fz, friction ellipse per axle, brake balance 70 % front), one initial state and
one lane:

* initial state: steady circling on the centre line of the circle of radius R at lateral
  acceleration a_y0 = v^2/R (the ISO 7975 initial condition, as in scenarios.braking_in_turn).
  "Steady" includes the path: the heading error xi = -atan(vy/vx) makes the velocity tangent to
  the circle (dn/dt = vx sin xi + vy cos xi = 0), so the unbraked car stays at n = 0; the body
  equations give vy, delta and Fx (scipy root on the equations the OCP uses).
* lane: |n| <= ``lateral_limit_m`` over the arc length L; the friction ellipses of both axles
  (the benchmark's path constraints: the model's tyres do not saturate by themselves).

(a) optimal control: the lowest speed at s = L (terminal weight 1 on vx, time weight 0), steering
    free (steer rate in +-1 rad/s), force piecewise constant per interval, with the benchmark's
    force-rate regularisation and a steer-rate weight of 1e-2 (100 x the benchmark's: without it
    the steer chatters where the final speed does not depend on it).
(b) simulation: braking_in_turn's open-loop controller — the steer held at its steady value and
    the longitudinal force command stepped at s = 0 from its steady value F0 to F0 - m a
    (brake_ramp -> 0: a step keeps the command in the OCP's piecewise-constant control set) —
    integrated forward in s (scipy DOP853, the model's numeric right-hand side). The largest
    constant deceleration command a for which the car stays in the lane (|n| <= limit at every
    output point) and within the friction ellipses is found by bisection.
    Variant: the same command with a path-following steer correction
    delta_cmd = delta0 - k_n n - k_xi xi, tracked by the steer actuator at rate
    clip((delta_cmd - delta)/tau, +-1 rad/s).

Why (a) >= (b): the held-steer, constant-force run is a feasible control of the OCP (steer rate 0,
constant Fx within its bounds, zero regularisation cost) from the same initial state under the same
lane and friction constraints, so the OCP's objective is at most its final speed: the optimal final
speed is at most the simulated limit's (up to the collocation error and the constraints being
imposed at the collocation points only).

Bound to compare with: a point mass with the friction circle a_t^2 + (v^2/R)^2 <= (mu g)^2 brakes
along v dv/ds = -sqrt((mu g)^2 - v^4/R^2), i.e. v^2 = mu g R sin(phi0 - 2 s/R) with
sin(phi0) = v0^2/(mu g R) — the most any car with friction coefficient mu can do; the single track
falls short of it by its fixed brake balance and its load transfer.

Not done: the project's ``vehicle.single_track`` (bakker1987 with zero_slip_smoothing = 1e-3,
MF87 combined slip, via scenarios.ocp.models) in this OCP. With the benchmark's force bound
(-15 kN) IPOPT hit 3000 iterations (about 4 minutes at N = 30): the command runs beyond the tyres'
pure-slip peak, where that model holds the force at 0.999 D, a flat spot. With the bound at
-10 kN it converges in 11 iterations (15 s to build the expanded NLP) but brakes at that bound
all along, so the answer is the bound's, not the tyre's. scenarios.ocp.models now bounds each
wheel's command by 0.98 of its tyre's peak D(Fz) (COMMAND_UTILISATION_LIMIT), with which the
VD-OCP-1 corner on that single track converges (61 iterations at N = 30, with the command
smoothing of COMMAND_BLEND_N and COMMAND_HOLD_FROM); this braking OCP has not been moved onto it
yet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize
from scipy.integrate import solve_ivp

from scenarios import ocp
from scenarios.ocp import vd_ocp_1
from scenarios.registry import Parameter, ScenarioResult, scenario

S = vd_ocp_1.STATE_NAMES


def steady_circle(p: vd_ocp_1.Parameters, speed_m_s: float, radius_m: float) -> dict:
    """The steady state of the VD-OCP-1 model on the centre line of a circle at CG speed
    ``speed_m_s``: n = 0, r = v/R, xi = -atan(vy/vx) (velocity tangent to the circle), and vy,
    delta, Fx from dvx/dt = dvy/dt = dr/dt = 0 (scipy root on the equations the OCP uses)."""
    curvature = 1.0 / radius_m
    r = speed_m_s * curvature

    def state(z):
        vy, delta = z[0], z[1]
        vx = math.sqrt(max(speed_m_s ** 2 - vy ** 2, 0.0))
        return [vx, vy, r, 0.0, -math.atan2(vy, vx), delta]

    def residual(z):
        d, _ = vd_ocp_1.time_derivatives(state(z), [0.0, z[2] * 1000.0], curvature, p)
        return [d[0], d[1], d[2]]

    guess = [0.0, p.wheelbase_m * curvature, 0.3]
    solution = optimize.root(residual, guess, method="hybr", options={"xtol": 1e-13})
    if not solution.success or max(abs(v) for v in residual(solution.x)) > 1e-9:
        raise ocp.OCPError(f"no steady state at {speed_m_s:g} m/s on a {radius_m:g} m circle "
                           f"({solution.message}); expected a speed below the grip limit")
    x = state(solution.x)
    values = dict(zip(S, (float(v) for v in x)))
    values["longitudinal_force_n"] = float(solution.x[2] * 1000.0)
    return values


def braking_problem(p: vd_ocp_1.Parameters = vd_ocp_1.Parameters(), radius_m: float = 100.0,
                    lateral_acceleration_m_s2: float = 5.0, length_m: float = 20.0,
                    lateral_limit_m: float = 0.5, intervals: int = 60,
                    steer_rate_weight: float = 1e-2) -> ocp.Problem:
    """The optimal-braking OCP (a) on the circle; initial state from :func:`steady_circle`."""
    speed = math.sqrt(lateral_acceleration_m_s2 * radius_m)
    steady = steady_circle(p, speed, radius_m)
    road = ocp.Road((length_m,), (1.0 / radius_m,), p.road_width_m, lateral_limit_m)
    base = vd_ocp_1.problem(p, 3)
    return ocp.Problem(
        model=base.model, road=road, intervals=intervals, transcription=base.transcription,
        initial_state={k: steady[k] for k in S},
        state_bounds=dict(base.state_bounds), control_bounds=dict(base.control_bounds),
        # the final speed is flat in the steer history on much of the arc: a stronger steer-rate
        # regularisation than the benchmark's 1e-4 removes a chattering (bang-bang) steer
        control_square_weights={"steer_rate_rad_s": steer_rate_weight},
        control_rate_weights=dict(base.control_rate_weights),
        initial_guess=dict(steady), lateral_offset_state=S[3],
        time_weight=0.0, terminal_weights={S[0]: 1.0})


def point_mass_bound(s_m, speed0_m_s, radius_m, mu, gravity_m_s2):
    """Speed [m/s] of the friction-circle point mass braking as hard as it can on the circle
    (friction coefficient mu, gravity gravity_m_s2 [m/s^2]: the problem's own, e.g. VD-OCP-1's
    9.81)."""
    limit = mu * gravity_m_s2 * radius_m
    phase = math.asin(min(speed0_m_s ** 2 / limit, 1.0)) - 2.0 * np.asarray(s_m) / radius_m
    return np.sqrt(limit * np.sin(np.maximum(phase, 0.0)))


# --------------------------------------------------------------------------------------------
# (b) the simulated braking-in-turn manoeuvre and its largest lane-keeping deceleration
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SteerCorrection:
    """Path-following steer delta_cmd = delta0 - k_n n - k_xi xi, tracked by the actuator at
    rate clip((delta_cmd - delta)/tau, -limit, limit). Gains in rad/m and rad/rad, tau in s."""

    offset_gain_rad_m: float = 0.02
    heading_gain_rad_rad: float = 0.5
    time_constant_s: float = 0.05
    rate_limit_rad_s: float = 1.0


@dataclass
class Run:
    """One simulated braking run: s_m, time_s, states (name -> array), Fx [N], steer rate [rad/s],
    friction-ellipse use (max of both axles, 1 = limit), and whether it kept the lane/ellipse."""

    deceleration_m_s2: float
    s_m: np.ndarray
    time_s: np.ndarray
    states: dict
    longitudinal_force_n: float
    steer_rate_rad_s: np.ndarray
    friction_use: np.ndarray
    in_lane: bool
    within_friction: bool
    completed: bool

    @property
    def feasible(self) -> bool:
        return self.completed and self.in_lane and self.within_friction

    @property
    def final_speed_m_s(self) -> float:
        return float(self.states[S[0]][-1])


def simulate_braking(problem: ocp.Problem, p: vd_ocp_1.Parameters, deceleration_m_s2: float,
                     correction: SteerCorrection | None = None, points: int = 401) -> Run:
    """braking_in_turn's open-loop command (a step, see the module docstring) from the problem's
    initial state, integrated in s over the problem's road; checked at ``points`` points."""
    model = problem.model
    x0 = np.array([problem.initial_state[n] for n in S], float)
    force = float(problem.initial_guess["longitudinal_force_n"]) - p.mass_kg * deceleration_m_s2
    delta0 = x0[5]
    kappa = float(problem.road.segment_curvatures_1_m[0])
    length = problem.road.length_m

    def steer_rate(x):
        if correction is None:
            return 0.0
        command = delta0 - correction.offset_gain_rad_m * x[3] - correction.heading_gain_rad_rad * x[4]
        rate = (command - x[5]) / correction.time_constant_s
        return min(max(rate, -correction.rate_limit_rad_s), correction.rate_limit_rad_s)

    def fun(s, z):
        x = [float(v) for v in z[:-1]]
        dxds, dtds = model.spatial_derivatives(x, [steer_rate(x), force], kappa)
        return [*dxds, dtds]

    def stalled(s, z):  # the car stops turning forward (progress rate -> 0): end the run
        return z[0] - 1.0
    stalled.terminal = True

    s_eval = np.linspace(0.0, length, points)
    sol = solve_ivp(fun, (0.0, length), np.append(x0, 0.0), method="DOP853", t_eval=s_eval,
                    rtol=1e-9, atol=1e-9, events=stalled)
    completed = sol.status == 0 and sol.t.size == points
    X = sol.y[:-1]
    states = {n: X[i] for i, n in enumerate(S)}
    u = np.array([[steer_rate(X[:, j]) for j in range(X.shape[1])],
                  np.full(X.shape[1], force)])
    front, rear, _ = vd_ocp_1.path_values(list(X), list(u), p, None)
    use = np.sqrt(np.maximum(np.maximum(front, rear), 0.0))
    limit = problem.road.lateral_limit_m
    return Run(deceleration_m_s2, sol.t, sol.y[-1], states, force, u[0], use,
               in_lane=bool(np.all(np.abs(X[3]) <= limit)),
               within_friction=bool(np.all(use <= 1.0)), completed=completed)


def largest_deceleration(problem: ocp.Problem, p: vd_ocp_1.Parameters,
                         correction: SteerCorrection | None = None, upper_m_s2: float = 15.0,
                         tolerance_m_s2: float = 1e-4) -> tuple[Run, Run]:
    """Bisection on the constant deceleration command: (the largest feasible run, the smallest
    infeasible run found), feasible = in the lane and within the friction ellipses over L."""
    low = simulate_braking(problem, p, 0.0, correction)
    if not low.feasible:
        raise ocp.OCPError(f"the unbraked car already leaves the lane (largest |n| "
                           f"{np.abs(low.states[S[3]]).max():.3g} m, lateral_limit_m = "
                           f"{problem.road.lateral_limit_m:g} m) or the friction ellipse (use "
                           f"{low.friction_use.max():.3g}, limit 1); expected a lane > 0 m and a "
                           f"circle below the grip limit")
    high = simulate_braking(problem, p, upper_m_s2, correction)
    if high.feasible:
        return high, high
    while high.deceleration_m_s2 - low.deceleration_m_s2 > tolerance_m_s2:
        trial = simulate_braking(problem, p, 0.5 * (low.deceleration_m_s2 + high.deceleration_m_s2),
                                 correction)
        if trial.feasible:
            low = trial
        else:
            high = trial
    return low, high


def mean_deceleration(v0, v1, length_m):
    """(v0^2 - v1^2) / (2 L) [m/s^2], the constant deceleration over L with the same end speeds."""
    return (v0 ** 2 - v1 ** 2) / (2.0 * length_m)


def _figure(result, runs, values, bound):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    ax_v, ax_n, ax_f, ax_d = axes.ravel()
    s = result.s_m
    ax_v.plot(s, result.states[S[0]], "k-", lw=2, label="optimal control (steer free)")
    ax_n.plot(s, result.states[S[3]], "k-", lw=2, label="optimal control (steer free)")
    s_u = np.repeat(s, 2)[1:-1]
    ax_f.plot(s_u, np.repeat(result.controls["longitudinal_force_n"], 2) / 1000.0, "k-", lw=2,
              label="optimal control")
    ax_d.plot(s, np.degrees(result.states[S[5]]), "k-", lw=2, label="optimal control")
    for (label, run), style in zip(runs, ("C0-", "C3--", "C2-.")):
        ax_v.plot(run.s_m, run.states[S[0]], style, label=label)
        ax_n.plot(run.s_m, run.states[S[3]], style, label=label)
        ax_f.plot(run.s_m, np.full(run.s_m.shape, run.longitudinal_force_n / 1000.0), style, label=label)
        ax_d.plot(run.s_m, np.degrees(run.states[S[5]]), style, label=label)
    ax_v.plot(s, bound, "k:", lw=1.2, label="point-mass friction-circle bound")
    limit = values.lateral_limit_m
    for sign in (-1, 1):
        ax_n.axhline(sign * limit, color="grey", lw=1, ls=":",
                     label="lane edges" if sign > 0 else None)
    ax_v.set(ylabel="longitudinal velocity vx [m/s]", title="speed")
    ax_n.set(ylabel="lateral offset n [m] (+ left, towards the centre)",
             title=f"lateral offset from the circle (lane |n| <= {limit:g} m)")
    ax_f.set(ylabel="longitudinal force command Fx [kN]", xlabel="arc length s [m]",
             title="brake command")
    ax_d.set(ylabel="road-wheel steer angle delta [deg]", xlabel="arc length s [m]",
             title="steering")
    for ax, where in zip(axes.ravel(), ("lower left", "lower left", "center right", "upper left")):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc=where)
    fig.suptitle(f"Braking in a turn, VD-OCP-1 single track: R = {values.radius_m:g} m, "
                 f"a_y0 = {values.lateral_acceleration_m_s2:g} m/s², L = {values.length_m:g} m, "
                 f"|n| <= {limit:g} m — optimum ({result.status}) vs simulated constant "
                 f"deceleration", fontsize=10)
    fig.tight_layout()
    return fig


@scenario("vd_ocp_braking_in_turn", "optimal braking on a circle (most deceleration keeping the "
          "car within a lane of the circle) vs the largest constant deceleration of the simulated "
          "braking-in-turn manoeuvre (steer held / corrected), VD-OCP-1 single track",
          parameters=(Parameter("radius_m", 100.0, "m", "circle radius", low=20.0, high=1000.0),
                      Parameter("lateral_acceleration_m_s2", 5.0, "m/s^2",
                                "initial steady lateral acceleration", low=0.5, high=9.0),
                      Parameter("length_m", 20.0, "m", "arc length of the braking run",
                                low=5.0, high=300.0),
                      Parameter("lateral_limit_m", 0.5, "m", "allowed |n| about the circle",
                                low=0.01, high=3.0),
                      Parameter("N", 60, "-", "intervals", low=3, high=3000),
                      Parameter("mu", 1.0, "-", "friction coefficient", low=0.3, high=2.0)),
          uses_vehicle=False)
def run_braking(setup, values):
    p = vd_ocp_1.Parameters().replace(friction_coefficient=values.mu)
    problem = braking_problem(p, values.radius_m, values.lateral_acceleration_m_s2,
                              values.length_m, values.lateral_limit_m, values.N)
    result = ocp.solve(problem)
    L = values.length_m
    vx = result.states[S[0]]
    v0 = float(vx[0])
    bound = point_mass_bound(result.s_m, v0, values.radius_m, values.mu, p.gravity_m_s2)
    optimal = mean_deceleration(v0, vx[-1], L)
    held, held_over = largest_deceleration(problem, p)
    above = simulate_braking(problem, p, 1.1 * held.deceleration_m_s2)
    corrected, corrected_over = largest_deceleration(problem, p, SteerCorrection())
    held_mean = mean_deceleration(v0, held.final_speed_m_s, L)
    corrected_mean = mean_deceleration(v0, corrected.final_speed_m_s, L)

    def limit_reason(over):
        return ("lateral offset" if not over.in_lane else
                "friction ellipse" if not over.within_friction else
                "stopped" if not over.completed else "none")

    def reason(run):
        return ("completed" if run.feasible else
                "stopped" if not run.completed else
                "left the lane" if not run.in_lane else "exceeded the friction ellipse")

    runs = [(f"simulated limit, steer held: a = {held.deceleration_m_s2:.3f} m/s²", held),
            (f"simulated, steer held, 1.1 x limit: {reason(above)}", above),
            (f"simulated limit, steer corrected: a = {corrected.deceleration_m_s2:.3f} m/s²",
             corrected)]
    figure = _figure(result, runs, values, bound)
    bound_mean = mean_deceleration(v0, bound[-1], L)
    metrics = {
        "initial_speed_m_s": v0,
        "optimal_final_speed_m_s": float(vx[-1]),
        "optimal_mean_deceleration_m_s2": float(optimal),
        "simulated_max_constant_deceleration_m_s2": held.deceleration_m_s2,
        "simulated_final_speed_m_s": held.final_speed_m_s,
        "simulated_mean_deceleration_m_s2": float(held_mean),
        "simulated_limit_reason": limit_reason(held_over),
        "simulated_max_lateral_offset_m": float(np.abs(held.states[S[3]]).max()),
        "deceleration_ratio_optimal_to_simulated": float(optimal / held.deceleration_m_s2),
        "corrected_max_constant_deceleration_m_s2": corrected.deceleration_m_s2,
        "corrected_final_speed_m_s": corrected.final_speed_m_s,
        "corrected_limit_reason": limit_reason(corrected_over),
        "corrected_max_lateral_offset_m": float(np.abs(corrected.states[S[3]]).max()),
        "corrected_mean_deceleration_m_s2": float(corrected_mean),
        "point_mass_bound_final_speed_m_s": float(bound[-1]),
        "point_mass_bound_mean_deceleration_m_s2": float(bound_mean),
        "deceleration_ratio_to_bound": float(optimal / bound_mean),
        "manoeuvre_time_s": result.manoeuvre_time_s,
        "solver_status": result.status,
        "solver_iteration_count": result.iterations,
        "solve_time_s": result.solve_time_s,
        "build_time_s": result.build_time_s,
        "worst_constraint": result.worst_constraint,
    }
    columns = {"arc_length_m": result.s_m, "optimal_time_s": result.time_s,
               "point_mass_bound_speed_m_s": bound}
    columns.update({f"optimal_{k}": v for k, v in result.states.items()})
    columns.update({f"optimal_{k}": v for k, v in result.controls.items()})
    for key, run in (("simulated_held", held), ("simulated_held_1_1x", above),
                     ("simulated_corrected", corrected)):
        columns[f"{key}_arc_length_m"] = run.s_m
        columns[f"{key}_time_s"] = run.time_s
        for name in (S[0], S[3], S[5]):
            columns[f"{key}_{name}"] = run.states[name]
    return ScenarioResult(metrics=metrics, columns=columns, figure=figure,
                          inputs={"model": "VD-OCP-1 single track (lateral MF curves with D = mu "
                                  "Fz, friction ellipse per axle, 70 % front braking)"},
                          notes=[] if result.success else [result.report()])
