"""Steady-state circular driving (ISO 4138): constant radius with rising speed and constant speed
with rising steer, solved directly as steady states of the model (see
:mod:`scenarios.analysis.steady_state_solver`), cross-checked by a slow steer-ramp simulation.

The cross-check: two slow steer ramps at constant speed (rates rho and 2 rho); their steer at
equal a_y, extrapolated to rate 0, against the constant-speed steady states.

Definitions (ISO 4138:2021; Pacejka, Tyre and Vehicle Dynamics, 3rd ed., sect. 1.3):
  * understeer gradient K = d(delta - L/R)/d(a_y) with R = V/r the path radius (at constant
    radius L/R is constant; at constant speed L/R = L r/V) and delta the steering-wheel angle
    over the overall steering ratio (ISO 4138's steering-wheel basis, the model's steer input);
    reported in deg/g and fitted by least squares over the linear range 0 < a_y <=
    linear_range; ``road_wheel_understeer_gradient_deg_per_g`` the same with the mean front
    road-wheel angle (after the compliance steer); ``steering_wheel_angle_gradient_deg_per_g``
    d(delta_H)/d(a_y) at constant radius (= ratio x K), ``constant_speed_...`` at constant speed;
  * roll gradient d(phi)/d(a_y), deg/g (the body rolls out of the turn: > 0);
  * the understeer budget (Bundorf): ``understeer_budget.<term>_deg_per_g``, K split into the
    tyres' cornering stiffness, lateral load transfer, aligning torque, roll steer, roll camber,
    lateral-force and aligning-torque compliance steer, steering compliance and ``other``,
    computed exactly from the model at straight running at the constant-speed test's speed
    (vehicle.understeer_budget.of_model: CasADi derivatives through vehicle.steady_state);
    they sum to ``linear_understeer_gradient_deg_per_g``, the derivative at a_y = 0 of the
    constant-speed branch's K, which the fitted gradients approach in the linear range. The
    same budget for the tyres varied by ``budget_tyre_variant`` (e.g. cornering_stiffness=0.85)
    under ``tyre_variant.understeer_budget.*``: what the tyre change does and what the chassis
    does with it;
  * sideslip gradient d(beta)/d(a_y), same range, deg/g;
  * **which test**: every gradient is reported for both ISO 4138 tests, under distinct names:
    ``constant_radius_*`` (R held, speed rising) and ``constant_speed_*`` (V held, steer
    rising), e.g. ``constant_radius_understeer_gradient_deg_per_g`` and
    ``constant_speed_understeer_gradient_deg_per_g``. They differ by the yaw-velocity term: at
    constant speed the path curvature r/V grows with a_y, so d(delta)/d(a_y) = K + L/V^2 and
    d(beta)/d(a_y) gains b/V^2 (b the CG to rear-axle distance; the slip-free sideslip b r/V),
    while at constant radius L/R and b/R are constant. K itself agrees in the linear range
    (the delta - L/R definition removes the term); the sideslip gradients do not. The older
    keys without a prefix (``understeer_gradient_deg_per_g``, ``sideslip_gradient_deg_per_g``,
    ``steering_wheel_angle_gradient_deg_per_g``, ``roll_gradient_deg_per_g``) keep meaning the
    constant-radius test's;
  * characteristic speed sqrt(L/K) for K > 0 (the speed of maximum yaw-rate gain),
    critical speed sqrt(-L/K) for K < 0 (the speed at which the yaw-rate gain becomes
    infinite); each null when it does not exist;
  * maximum lateral acceleration: the last steady state of the constant-radius branch (the
    continuation stops where no steady state exists beyond, to 0.005 m/s^2).
"""

from __future__ import annotations

import math

import numpy as np
import vehicle

from scenarios.analysis import metrics as mx
from scenarios.analysis import plots
from scenarios.analysis.driver import SpeedController, simulate
from scenarios.errors import ScenarioError
from scenarios.registry import (CHASSIS, COMBINED_SLIP, MODEL, ROLL, Parameter, ScenarioResult,
                                scenario, vehicle_model)
from scenarios.analysis.steady_state_solver import SteadyStateSolver

DEG = 180.0 / math.pi


def gradients(curve, wheelbase_m, gravity_m_s2, linear_range_m_s2, steer="steer_angle_rad"):
    """(understeer gradient, sideslip gradient) in deg/g of a steady-state branch; steer: the
    column of the steer angle (the input, or "road_wheel_angle_front_rad")."""
    ay = curve["lateral_acceleration_m_s2"]
    curvature = curve["yaw_rate_rad_s"] / curve["speed_m_s"]          # 1/R of the path
    understeer = mx.linear_gradient(ay, curve[steer] - wheelbase_m * curvature,
                                    0.0, linear_range_m_s2)
    sideslip = mx.linear_gradient(ay, curve["sideslip_angle_rad"], 0.0, linear_range_m_s2)
    return understeer * DEG * gravity_m_s2, sideslip * DEG * gravity_m_s2


def gradient_of(curve, key, gravity_m_s2, linear_range_m_s2):
    """d(curve[key])/d(a_y) over the linear range [rad per m/s^2 x deg/g factor]: deg/g."""
    return mx.linear_gradient(curve["lateral_acceleration_m_s2"], curve[key], 0.0,
                              linear_range_m_s2) * DEG * gravity_m_s2


def budget_metrics(model, speed_m_s, prefix=""):
    """The model's understeer budget at straight running (vehicle.understeer_budget.of_model):
    metric keys ``{prefix}understeer_budget.<term>_deg_per_g`` and the terms as a dict."""
    from vehicle import understeer_budget
    try:
        budget = understeer_budget.of_model(model, speed_m_s)
    except vehicle.VehicleError as error:
        raise ScenarioError(f"the understeer budget at {speed_m_s:g} m/s failed: {error}") \
            from None
    terms = dict(budget.terms(), other=budget.other_deg_per_g)
    metrics = {f"{prefix}understeer_budget.{term}_deg_per_g": float(value)
               for term, value in terms.items()}
    return metrics, terms, float(budget.understeer_gradient_deg_per_g), budget


def speeds(understeer_deg_per_g, wheelbase_m, gravity_m_s2):
    """(characteristic speed, critical speed) in m/s; None where it does not exist."""
    k = understeer_deg_per_g / DEG / gravity_m_s2       # rad per m/s^2
    if abs(k) < 1e-12:
        return None, None
    if k > 0:
        return math.sqrt(wheelbase_m / k), None
    return None, math.sqrt(-wheelbase_m / k)


def ramp_simulation(m, solver, speed_m_s, steer_end_rad, rate_rad_s, settle_s=1.0):
    """Constant speed, steer rising slowly from straight running (ISO 4138 ramp method)."""
    x0, u0 = m.straight_running(speed_m_s)
    feed = float(m.longitudinal_command(u0))
    t_end = settle_s + steer_end_rad / rate_rad_s
    steer = lambda t, x: rate_rad_s * max(t - settle_s, 0.0)
    controller = SpeedController(m, speed_m_s, feed, steer)
    result = simulate(m, x0, t_end, controller, "slow steer ramp",
                      t_eval=np.linspace(0.0, t_end, int(t_end * 20) + 1), max_step=0.05)
    return result


BUDGET_TYRE_VARIANT = "cornering_stiffness=0.85"   # the gallery's tyre variant of the budget


def variant_model(m, params, p):
    """The same model with both axles' tyres varied by p.budget_tyre_variant (quantity=factor,
    ...; the variant syntax of the command line, scenarios.validation.tyre_variant)."""
    from scenarios import validation
    spec = p.budget_tyre_variant.strip()
    try:
        base = params.tyre_front.name.partition("@")[0]     # the tyre may be a variant
        _, factors = validation.tyre_variant(f"{base}@{spec}", params.tyre_front)
        varied = params.with_tyres(
            front=params.tyre_front.variant(name=f"{params.tyre_front.name}@{spec}", **factors),
            rear=params.tyre_rear.variant(name=f"{params.tyre_rear.name}@{spec}", **factors))
    except Exception as error:        # tyre.TyreError, vehicle.VehicleError: a one-line reason
        raise ScenarioError(f"parameter budget_tyre_variant = {spec!r}: {error}") from None
    return vehicle_model(varied, p.model, p.chassis, p.roll)


def smallest_radius_check(setup, p):
    """radius_m refused below the car's smallest turning radius (the slip-free turn at the
    steering's lock, vehicle.steady_state.smallest_radius_m), before the run."""
    params = setup.parameters()
    smallest = vehicle.steady_state.smallest_radius_m(params)
    if not p.radius_m >= smallest:
        raise ScenarioError(f"parameter radius_m = {p.radius_m:g} m is below the smallest turning "
                            f"radius of {params.name}, {smallest:.3g} m (slip-free at the "
                            f"steering lock {math.degrees(params.max_steer_rad):.1f} deg); "
                            f"expected a radius in [{smallest:.3g}, 10000] m")


@scenario("steady_state_cornering",
          "ISO 4138 steady circular driving: handling diagram, understeer gradient, max a_y",
          parameters=(
              Parameter("radius_m", 100.0, "m", "constant-radius test radius", None, 10000.0,
                        low_text="the car's smallest turning radius"),
              Parameter("speed_m_s", 22.22, "m/s", "constant-speed test speed (80 km/h)", 1.0,
                        90.0),
              Parameter("linear_range_m_s2", 2.0, "m/s^2",
                        "upper end of the linear range for the gradients", 0.3, 5.0),
              Parameter("ramp_check", True, "-", "cross-check with a slow steer-ramp simulation"),
              Parameter("ramp_rate_deg_s", 0.1, "deg/s",
                        "steer rate of the ramp (steering-wheel angle / ratio)", 0.01, 5.0),
              Parameter("budget_tyre_variant", BUDGET_TYRE_VARIANT, "-",
                        "tyre variant (quantity=factor,... of tyre.Tyre.variant, both axles) "
                        "whose understeer budget is shown beside the car's; none: no variant"),
              MODEL, COMBINED_SLIP, CHASSIS, ROLL), check=smallest_radius_check)
def steady_state_cornering(setup, p):
    params = setup.parameters(p.combined_slip)
    m = vehicle_model(params, p.model, p.chassis, p.roll)
    wheelbase = params.wheelbase_m
    gravity = vehicle.GRAVITY_M_S2
    solver = SteadyStateSolver(m)
    radius = solver.constant_radius(p.radius_m)
    speed = solver.constant_speed(p.speed_m_s)
    for name, curve in (("constant radius", radius), ("constant speed", speed)):
        if curve["lateral_acceleration_m_s2"].max() < p.linear_range_m_s2:
            which = "radius_m" if name == "constant radius" else "speed_m_s"
            raise ScenarioError(f"the {name} branch ends at a_y = "
                                f"{curve['lateral_acceleration_m_s2'].max():.3g} m/s^2, below the "
                                f"linear range {p.linear_range_m_s2:g} m/s^2 "
                                f"({curve.limit_reason}); expected a {which} whose branch "
                                f"passes linear_range_m_s2 (or a smaller linear_range_m_s2)")
    understeer, sideslip = gradients(radius, wheelbase, gravity, p.linear_range_m_s2)
    characteristic, critical = speeds(understeer, wheelbase, gravity)
    understeer_s, sideslip_s = gradients(speed, wheelbase, gravity, p.linear_range_m_s2)
    metrics = {
        "understeer_gradient_deg_per_g": understeer,        # the constant-radius ones, as ever
        "sideslip_gradient_deg_per_g": sideslip,
        "max_lateral_acceleration_m_s2": float(radius["lateral_acceleration_m_s2"].max()),
        "characteristic_speed_m_s": characteristic,
        "critical_speed_m_s": critical,
        "constant_speed_understeer_gradient_deg_per_g": understeer_s,
        "constant_speed_sideslip_gradient_deg_per_g": sideslip_s,
        "constant_speed_max_lateral_acceleration_m_s2":
            float(speed["lateral_acceleration_m_s2"].max()),
        "max_lateral_acceleration_speed_m_s": float(radius["speed_m_s"][-1]),
        "constant_radius_understeer_gradient_deg_per_g": understeer,
        "constant_radius_sideslip_gradient_deg_per_g": sideslip,
    }
    ratio = m.params.steering.ratio
    road_wheel, _ = gradients(radius, wheelbase, gravity, p.linear_range_m_s2,
                              "road_wheel_angle_front_rad")
    metrics["road_wheel_understeer_gradient_deg_per_g"] = road_wheel
    metrics["constant_radius_steering_wheel_angle_gradient_deg_per_g"] = ratio * understeer
    metrics["steering_wheel_angle_gradient_deg_per_g"] = ratio * understeer
    metrics["constant_speed_steering_wheel_angle_gradient_deg_per_g"] = ratio * gradient_of(
        speed, "steer_angle_rad", gravity, p.linear_range_m_s2)
    in_range = speed["lateral_acceleration_m_s2"] <= p.linear_range_m_s2
    metrics["constant_speed_yaw_rate_gain_per_steering_wheel_angle_1_per_s"] = float(
        mx.linear_gradient(speed["steer_angle_rad"][in_range] * ratio,
                           speed["yaw_rate_rad_s"][in_range], 0.0, np.inf))
    metrics["roll_gradient_deg_per_g"] = gradient_of(radius, "roll_angle_rad", gravity,
                                                     p.linear_range_m_s2)
    metrics["constant_radius_roll_gradient_deg_per_g"] = metrics["roll_gradient_deg_per_g"]
    metrics["constant_speed_roll_gradient_deg_per_g"] = gradient_of(
        speed, "roll_angle_rad", gravity, p.linear_range_m_s2)
    budget, terms, total, _ = budget_metrics(m, p.speed_m_s)
    metrics.update(budget)
    metrics["linear_understeer_gradient_deg_per_g"] = total
    budgets, totals = {f"{params.name} ({m.name})": terms}, {f"{params.name} ({m.name})": total}
    notes = []
    variant = None
    if p.budget_tyre_variant.strip().lower() not in ("", "none"):
        try:
            variant = variant_model(m, params, p)
        except ScenarioError as error:
            if p.budget_tyre_variant != BUDGET_TYRE_VARIANT:
                raise                   # asked for: refused in one line
            # the default variant on a tyre it does not suit (e.g. one varied already): the
            # car's own budget stands, the variant's is left out with the reason
            notes.append(f"no tyre-variant budget: {error}")
    if variant is not None:
        budget, terms, total, _ = budget_metrics(variant, p.speed_m_s, "tyre_variant.")
        metrics.update(budget)
        metrics["tyre_variant.linear_understeer_gradient_deg_per_g"] = total
        label = f"tyres {p.budget_tyre_variant}"
        budgets[label], totals[label] = terms, total
    ramp_columns = None
    if p.ramp_check:
        # two ramps, rate rho and 2 rho: a ramp lags its steady states by about rate x a time
        # constant; 2 delta(rho) - delta(2 rho) at the same a_y removes that first-order lag
        ay_s = speed["lateral_acceleration_m_s2"]
        ay_top = 0.9 * ay_s.max()
        steer_top = float(np.interp(ay_top, ay_s, speed["steer_angle_rad"])) * 1.05
        grid = np.linspace(1.0, 0.95 * ay_top, 40)
        at = {}
        for factor in (1.0, 2.0):
            result = ramp_simulation(m, solver, p.speed_m_s, steer_top,
                                     factor * p.ramp_rate_deg_s / DEG)
            out = result.outputs
            ay_ramp = np.asarray(out["lateral_acceleration_m_s2"])
            steer_ramp = np.asarray(out["steer_angle_rad"])
            rising = (ay_ramp > 0.5) & (np.arange(ay_ramp.size) <= np.argmax(ay_ramp))
            if rising.sum() < 5 or ay_ramp[rising].max() < grid[-1]:
                raise ScenarioError("the ramp simulation reached too little lateral "
                                    "acceleration for a cross-check")
            at[factor] = np.interp(grid, ay_ramp[rising], steer_ramp[rising])
            if factor == 1.0:
                ramp_columns = {"steer_angle_rad": steer_ramp,
                                "lateral_acceleration_m_s2": ay_ramp, "time_s": result.t}
        steady = np.interp(grid, ay_s, speed["steer_angle_rad"])
        extrapolated = 2 * at[1.0] - at[2.0]
        metrics["ramp_check_max_steer_difference_deg"] = float(
            np.max(np.abs(at[1.0] - steady)) * DEG)
        metrics["ramp_check_max_relative_steer_difference_ratio"] = float(
            np.max(np.abs(at[1.0] / steady - 1)))
        metrics["ramp_check_extrapolated_max_relative_steer_difference_ratio"] = float(
            np.max(np.abs(extrapolated / steady - 1)))
        metrics["ramp_check_lateral_acceleration_range_m_s2"] = [float(grid[0]),
                                                                 float(grid[-1])]
    columns = {}
    keys = ("speed_m_s", "lateral_acceleration_m_s2", "steer_angle_rad",
            "steering_wheel_angle_rad", "road_wheel_angle_front_rad", "sideslip_angle_rad",
            "yaw_rate_rad_s", "roll_angle_rad", "slip_angle_front_rad", "slip_angle_rear_rad",
            "longitudinal_force_n")
    for prefix, curve in (("constant_radius", radius), ("constant_speed", speed)):
        for key in keys:
            columns[f"{prefix}_{key}"] = curve[key]
    if ramp_columns is not None:
        for key, values in ramp_columns.items():
            columns[f"ramp_{key}"] = values
    title = (f"Steady-state cornering (ISO 4138), {params.name}"
             f", {m.name}, {p.chassis} chassis: K = {understeer:.2f} deg/g, "
             f"steering-wheel angle gradient {ratio * understeer:.1f} deg/g, a_y,max = "
             f"{metrics['max_lateral_acceleration_m_s2']:.2f} m/s²")
    figure = plots.handling_diagram(radius.columns, speed.columns, ramp_columns, title, p.radius_m,
                                    p.speed_m_s, wheelbase, gravity,
                                    gradient_fit=(p.linear_range_m_s2, understeer),
                                    budgets=budgets,
                                    budget_total=totals)
    return ScenarioResult(metrics, columns, figure,
                          inputs={"limit_constant_radius": radius.limit_reason,
                                  "limit_constant_speed": speed.limit_reason}, notes=notes)
