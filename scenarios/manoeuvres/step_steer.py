"""Step steer (ISO 7401:2011, lateral transient response, step steer input).

From straight running at the test speed (80 km/h by default) the steering-wheel angle (the
model's steer input, on the road-wheel basis: steering-wheel angle over the overall ratio) ramps
in ``ramp_time_s`` (ISO 7401 asks for 10-90 % of the input in at most 0.15 s) to the angle whose
steady state has the target lateral acceleration (4 m/s^2 by default), solved directly with
:mod:`vehicle.steady_state`, and is held. The speed is held by a proportional
speed controller (ISO 7401 holds the throttle; holding the speed makes the steady state that of
the same speed, which is what the gain compares with). Metrics
(:mod:`scenarios.analysis.metrics`): response time (50 % of the steer input to 90 % of the
steady-state response), peak response time, overshoot ratio and steady-state gain, for yaw rate
and lateral acceleration. The gains are per steer input (``yaw_rate_gain_1_per_s``, per rad of
steering-wheel angle over the ratio), per steering-wheel angle
(``yaw_rate_gain_per_steering_wheel_angle_1_per_s``, ISO 7401's) and per mean front road-wheel
angle in the steady state (``yaw_rate_gain_per_road_wheel_angle_1_per_s``, after the compliance
steer); ``steering_wheel_angle_deg`` is the step's steering-wheel angle.

``relaxation`` (default on): the transient tyre (vehicle.relaxation). A tyre's side force builds
up over its relaxation length sigma (0.3-0.6 m for a car tyre), so after a step of steer it lags
by about sigma/V (15-30 ms at 80 km/h): the early response is delayed by about that much
(``*_half_response_time_s``, 50 % of the steer to 50 % of the steady-state response, grows by
0.4-1.5 sigma/V), while the ISO 7401 response time (to 90 %) hardly changes, because the rear
tyres' lag also takes yaw damping away (a larger overshoot, an earlier peak: measured on the
sedan at 80 km/h, 4 m/s^2, 0.155 s with and without). ``relaxation=off`` gives tyre forces that
follow the slip at once (the lateral acceleration then jumps with the steer). The steady state
is the same either way (vehicle.steady_state: at equilibrium the lagged slip is the kinematic
one).
"""

from __future__ import annotations

import math

import numpy as np
from vehicle import VehicleError, steady_state

from scenarios.analysis import metrics as mx
from scenarios.analysis import plots
from scenarios.analysis.driver import SpeedController, simulate
from scenarios.errors import ScenarioError
from scenarios.registry import (CHASSIS, COMBINED_SLIP, MODEL, RELAXATION, ROLL, Parameter,
                                ScenarioResult, scenario, vehicle_model)

DIRECTION = Parameter("steer_direction", "left", "-", "direction of the steer input",
                      choices=("left", "right"))


def target_steady_state(m, speed_m_s, lateral_acceleration_m_s2):
    """The steady state (vehicle.steady_state) of model m at this speed [m/s] with this lateral
    acceleration [m/s^2] (signed), approached from straight running in steps of at most
    0.5 m/s^2 (continuation in a_y), which converges where a cold start may not."""
    steps = max(2, int(abs(lateral_acceleration_m_s2) / 0.5) + 1)
    state = None
    try:
        for ay in np.linspace(0.0, lateral_acceleration_m_s2, steps)[1:]:
            state = steady_state.solve(m, speed_m_s, "lateral_acceleration", ay, guess=state)
    except VehicleError as error:
        raise ScenarioError(f"lateral acceleration {lateral_acceleration_m_s2:g} m/s^2 is not "
                            f"reachable in steady state at {speed_m_s:g} m/s ({error}); "
                            f"expected a smaller value") from None
    return state


def response_marks(t, y, reference, window):
    steady = mx.steady_state_value(t, y, window)
    peak_time, overshoot, peak_value = mx.peak_response(t, y, reference, steady)
    return {"steady": steady, "response_time": mx.response_time(t, y, reference, steady),
            "peak_time": peak_time, "overshoot": overshoot, "peak_value": peak_value}


def run_step(setup, p, params=None):
    """Simulate the step steer; returns (model, result, target steady state, steer angle)."""
    params = params or setup.parameters(p.combined_slip)
    m = vehicle_model(params, p.model, p.chassis, p.roll, p.relaxation)
    sign = 1.0 if p.steer_direction == "left" else -1.0
    target = target_steady_state(m, p.speed_m_s, sign * p.lateral_acceleration_m_s2)
    x0, u0 = m.straight_running(p.speed_m_s)
    force0 = float(m.longitudinal_command(u0))
    steer_end = target.steer_angle_rad
    start = p.steer_start_s

    def fraction(t):
        return min(max((t - start) / p.ramp_time_s, 0.0), 1.0)

    controller = SpeedController(
        m, p.speed_m_s, lambda t: force0 + (target.longitudinal_force_n - force0) * fraction(t),
        lambda t, x: steer_end * fraction(t))
    t_end = start + p.duration_s
    samples = int(round(t_end / p.sample_time_s)) + 1
    result = simulate(m, x0, t_end, controller, "step steer",
                      t_eval=np.linspace(0.0, t_end, samples), max_step=p.sample_time_s)
    return m, result, target, steer_end


@scenario("step_steer",
          "ISO 7401 step steer: yaw-rate and lateral-acceleration response times, overshoot, gain",
          parameters=(
              Parameter("speed_m_s", 22.22, "m/s", "test speed (80 km/h)", 1.0, 90.0),
              Parameter("lateral_acceleration_m_s2", 4.0, "m/s^2",
                        "steady-state lateral acceleration that sets the steer angle", 0.1, 15.0),
              Parameter("ramp_time_s", 0.1, "s", "duration of the steer ramp", 0.01, 1.0),
              Parameter("steer_start_s", 0.5, "s", "straight running before the steer", 0.1, 5.0),
              Parameter("duration_s", 4.0, "s", "record after the steer start", 1.5, 30.0),
              Parameter("steady_window_s", 1.0, "s", "window at the end for the steady state",
                        0.1, 10.0),
              Parameter("sample_time_s", 0.005, "s", "output sample interval", 0.0005, 0.05),
              DIRECTION, MODEL, COMBINED_SLIP, CHASSIS, ROLL, RELAXATION))
def step_steer(setup, p):
    if p.steady_window_s >= p.duration_s - p.ramp_time_s:
        raise ScenarioError(f"parameter steady_window_s = {p.steady_window_s:g} s is invalid; "
                            f"expected less than duration_s - ramp_time_s = "
                            f"{p.duration_s - p.ramp_time_s:g} s")
    m, result, target, steer_end = run_step(setup, p)
    out = result.outputs
    t = np.asarray(result.t)
    steer = np.asarray(out["steer_angle_rad"])
    yaw = np.asarray(out["yaw_rate_rad_s"])
    lateral = np.asarray(out["lateral_acceleration_m_s2"])
    metrics = {}
    metrics.update(mx.step_response_metrics(t, yaw, steer, "yaw_rate", "1_per_s",
                                            p.steady_window_s))
    metrics.update(mx.step_response_metrics(t, lateral, steer, "lateral_acceleration",
                                            "m_s2_per_rad", p.steady_window_s))
    reference = mx.input_reference_time(t, steer)
    for name, y in (("yaw_rate", yaw), ("lateral_acceleration", lateral)):
        steady = mx.steady_state_value(t, y, p.steady_window_s)
        metrics[f"{name}_half_response_time_s"] = mx.response_time(t, y, reference, steady, 0.5)
    metrics["steer_angle_deg"] = math.degrees(steer_end)
    ratio = m.steering_ratio
    metrics["steering_wheel_angle_deg"] = math.degrees(ratio * steer_end)
    for name, unit in (("yaw_rate", "1_per_s"), ("lateral_acceleration", "m_s2_per_rad")):
        metrics[f"{name}_gain_per_steering_wheel_angle_{unit}"] = (
            metrics[f"{name}_gain_{unit}"] / ratio)
    road_wheel = target.outputs["road_wheel_angle_front_rad"]
    metrics["road_wheel_angle_steady_state_deg"] = math.degrees(road_wheel)
    metrics["yaw_rate_gain_per_road_wheel_angle_1_per_s"] = (
        target.outputs["yaw_rate_rad_s"] / road_wheel)
    metrics["roll_angle_steady_state_deg"] = math.degrees(
        mx.steady_state_value(t, np.asarray(out["roll_angle_rad"]), p.steady_window_s))
    metrics["steady_state_solver_yaw_rate_gain_1_per_s"] = (
        target.outputs["yaw_rate_rad_s"] / target.steer_angle_rad)
    metrics["steady_state_solver_lateral_acceleration_gain_m_s2_per_rad"] = (
        target.outputs["lateral_acceleration_m_s2"] / target.steer_angle_rad)
    metrics["sideslip_steady_state_deg"] = math.degrees(
        mx.steady_state_value(t, np.asarray(out["sideslip_angle_rad"]), p.steady_window_s))
    metrics["final_speed_m_s"] = float(np.asarray(out["speed_m_s"])[-1])
    marks = {"reference_time_s": reference,
             "yaw_rate": response_marks(t, yaw, reference, p.steady_window_s),
             "lateral_acceleration": response_marks(t, lateral, reference, p.steady_window_s)}
    columns = result.to_columns()
    title = (f"Step steer (ISO 7401), {m.params.name}, {m.name}, {p.chassis} chassis, "
             f"\n{p.speed_m_s:g} m/s, a_y = {p.lateral_acceleration_m_s2:g} m/s², "
             f"steering-wheel angle {math.degrees(ratio * steer_end):.1f} deg")
    figure = plots.step_steer(t, steer, yaw, lateral, np.asarray(out["sideslip_angle_rad"]),
                              np.asarray(out["speed_m_s"]), marks, title,
                              np.asarray(out["road_wheel_angle_front_rad"]), ratio)
    # plot(ax=...): the simulation's time histories (yaw rate, a_y, sideslip, speed) in ax
    return ScenarioResult(metrics, columns, figure, draw=lambda ax: result.plot(ax=ax))
