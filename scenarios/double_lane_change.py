"""Double lane change through the ISO 3888-2:2011 obstacle-avoidance lane, driven by a
path-following driver model.

Course (ISO 3888-2 Table 1; W is the vehicle width; x along the course, y to the left): section 1
entry lane 12 m long, 1.1 W + 0.25 m wide; section 2, 13.5 m, the change to the left; section 3
side lane 11 m long, W + 1 m wide, its right boundary 1 m left of the left boundary of section 1;
section 4, 12.5 m, the change back; section 5 exit lane 12 m long, 1.3 W + 0.25 m wide (at
least 3 m), its right boundary in line with that of section 1; 61 m in all. Cones stand on the
lane boundaries of sections 1, 3 and 5 (here every 3 m or less).

Driver: pure pursuit (Coulter, CMU-RI-TR-92-01, 1992) on a reference line that uses the lane
widths (the left part of lane 1 at its end, the lower part of lanes 3 and 5; a shape-preserving
cubic through those points, see :func:`course`): the look-ahead point lies ``preview_s`` of
travel ahead of the front axle (at least 5 m), and the road-wheel steer is
delta = gain * atan(2 L sin(eta) / l_d), eta the angle of the look-ahead point seen from the
rear axle, l_d its distance; the pose used is the one predicted ``prediction_s`` ahead at the
present velocities and yaw rate (a driver anticipating the car's lag). As ISO 3888-2 prescribes, the throttle is released at the entry
of the course (``speed_control=coast``); ``hold`` keeps the speed with the speed controller.

Metrics: cones hit (a cone counts when it lies inside the body outline at some instant; the
body is the wheelbase plus overhangs by the vehicle width), the largest distance of a body
corner outside the lane in sections 1, 3 and 5, the peaks of steer, yaw rate, sideslip and
lateral acceleration, and the exit speed.
"""

from __future__ import annotations

import math

import numpy as np

from scenarios import plots
from scenarios import vehicle_access as va
from scenarios.errors import ScenarioError
from scenarios.registry import COMBINED_SLIP, MODEL, Parameter, ScenarioResult, scenario

DEG = 180.0 / math.pi
LENGTHS_M = (12.0, 13.5, 11.0, 12.5, 12.0)  # ISO 3888-2 sections 1-5


def course(width_m, start_m):
    """Sections (x0, x1, y_low, y_high) of lanes 1, 3, 5, cones, and the reference path."""
    h1 = 1.1 * width_m + 0.25
    h3 = width_m + 1.0
    h5 = max(1.3 * width_m + 0.25, 3.0)
    edges = np.cumsum((start_m,) + LENGTHS_M)
    low1 = -h1 / 2
    low3 = h1 / 2 + 1.0
    sections = [(edges[0], edges[1], low1, low1 + h1),
                (edges[2], edges[3], low3, low3 + h3),
                (edges[4], edges[5], low1, low1 + h5)]
    cones = []
    for x0, x1, low, high in sections:
        n = int(math.ceil((x1 - x0) / 3.0)) + 1
        for x in np.linspace(x0, x1, n):
            cones += [(x, low), (x, high)]
    centres = [(s[2] + s[3]) / 2 for s in sections]
    room = [((s[2] + width_m / 2), (s[3] - width_m / 2)) for s in sections]   # CG limits
    e = edges
    # the driver's line: lane centre before the course, the left part of lane 1 at its end
    # (the lateral motion starts inside lane 1), the lower part of lane 3 (entered as early
    # as its cones allow), back to the lower part of lane 5; a shape-preserving cubic
    # (PCHIP) through these points, so that its slope is not forced to 0 at the lane ends
    knots = [(e[0] - 100.0, centres[0]), (e[0], centres[0]), (e[1] - 6.0, centres[0]),
             (e[1], room[0][1] - 0.05),
             (e[2], room[1][0] + 0.25), (e[2] + 5.5, room[1][0] + 0.45),
             (e[3], room[1][0] + 0.25),
             (e[4], room[2][0] + 0.45), (e[4] + 5.0, room[2][0] + 0.6),
             (e[5] + 100.0, room[2][0] + 0.6)]
    from scipy.interpolate import PchipInterpolator
    line = PchipInterpolator([k[0] for k in knots], [k[1] for k in knots])

    def reference(x):
        return line(np.asarray(x, dtype=float))

    return {"sections": sections, "cones": np.array(cones), "edges": edges,
            "reference": reference, "widths_m": (h1, h3, h5)}


def body_corners(x, y, yaw, front_m, rear_m, half_width_m):
    """(N, 4, 2) corners of the body rectangle."""
    local = np.array([[front_m, half_width_m], [front_m, -half_width_m],
                      [-rear_m, -half_width_m], [-rear_m, half_width_m]])
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    return np.stack([x[:, None] + c * local[:, 0] - s * local[:, 1],
                     y[:, None] + s * local[:, 0] + c * local[:, 1]], axis=-1)


def cones_hit(cones, x, y, yaw, front_m, rear_m, half_width_m):
    """Boolean per cone: inside the body rectangle at some sample."""
    dx = cones[None, :, 0] - x[:, None]
    dy = cones[None, :, 1] - y[:, None]
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    along = c * dx + s * dy
    across = -s * dx + c * dy
    inside = (along <= front_m) & (along >= -rear_m) & (np.abs(across) <= half_width_m)
    return inside.any(axis=0)


def violation(sections, corners):
    """Largest distance of a body corner outside its lane (0 when clean)."""
    worst = 0.0
    cx, cy = corners[..., 0].ravel(), corners[..., 1].ravel()
    for x0, x1, low, high in sections:
        inside = (cx >= x0) & (cx <= x1)
        if inside.any():
            outside = np.maximum(low - cy[inside], cy[inside] - high)
            worst = max(worst, float(np.max(outside)))
    return max(worst, 0.0)


@scenario("double_lane_change",
          "ISO 3888-2 double lane change with a pure-pursuit driver: cones hit, peaks, exit speed",
          parameters=(
              Parameter("speed_m_s", 16.67, "m/s", "entry speed (60 km/h)", 3.0, 60.0),
              Parameter("preview_s", 0.3, "s", "driver's look-ahead time", 0.1, 3.0),
              Parameter("prediction_s", 0.2, "s",
                        "driver's prediction of the car's pose (lag compensation)", 0.0, 1.0),
              Parameter("steer_gain", 1.0, "-", "driver's steer gain on pure pursuit", 0.2, 3.0),
              Parameter("speed_control", "coast", "-",
                        "coast (throttle released at entry, ISO 3888-2) or hold the speed",
                        choices=("coast", "hold")),
              Parameter("run_up_m", 30.0, "m", "straight running before the course", 5.0, 200.0),
              Parameter("sample_time_s", 0.005, "s", "output sample interval", 0.0005, 0.05),
              MODEL, COMBINED_SLIP))
def double_lane_change(setup, p):
    params = setup.parameters(p.combined_slip)
    m = va.build_model(params, p.model)
    wheelbase = va.wheelbase_m(params)
    a = va.cg_to_front_axle_m(params)
    b = wheelbase - a
    width = va.vehicle_width_m(params)
    overhang = (va.vehicle_length_m(params) - wheelbase) / 2
    front, rear = a + overhang, b + overhang
    track = course(width, p.run_up_m)
    reference = track["reference"]
    max_steer = getattr(params, "max_steer_rad", 0.6)
    ix = va.state_index(m, ("x_m",))
    iy = va.state_index(m, ("y_m",))
    iyaw = va.state_index(m, ("yaw_angle_rad",))
    ivx = va.state_index(m, va.LONGITUDINAL_VELOCITY_STATES)

    ivy = va.state_index(m, ("vy_m_s", "lateral_velocity_m_s", "vy"))
    ir = va.state_index(m, ("yaw_rate_rad_s",))

    def steer(t, x):
        # the pose the car will have after prediction_s at its present velocities (a driver
        # who anticipates the car's lag); pure pursuit from there
        tau = p.prediction_s
        yaw_now = x[iyaw]
        cn, sn = math.cos(yaw_now), math.sin(yaw_now)
        x_now = x[ix] + (x[ivx] * cn - x[ivy] * sn) * tau
        y_now = x[iy] + (x[ivx] * sn + x[ivy] * cn) * tau
        yaw = yaw_now + x[ir] * tau
        c, s = math.cos(yaw), math.sin(yaw)
        x_rear, y_rear = x_now - b * c, y_now - b * s
        distance = max(p.preview_s * max(x[ivx], 1.0), 5.0)
        x_target = x_now + a * c + distance
        y_target = float(reference(x_target))
        dx, dy = x_target - x_rear, y_target - y_rear
        eta = math.atan2(-s * dx + c * dy, c * dx + s * dy)
        look = math.hypot(dx, dy)
        command = p.steer_gain * math.atan(2.0 * wheelbase * math.sin(eta) / look)
        return max(-max_steer, min(max_steer, command))

    x0, u0 = m.straight_running(p.speed_m_s)
    force0 = va.speed_input_force(m, x0, u0)
    entry = p.run_up_m
    if p.speed_control == "hold":
        controller = va.SpeedController(m, p.speed_m_s, force0, steer)
    else:
        def controller(t, x):
            force = force0 if x[ix] < entry else 0.0
            return np.asarray(m.control(steer(t, x), force), dtype=float)
    end = track["edges"][-1] + 15.0
    t_end = end / p.speed_m_s * 1.25
    samples = int(round(t_end / p.sample_time_s)) + 1
    result = va.simulate(m, x0, t_end, controller, "double lane change",
                         t_eval=np.linspace(0.0, t_end, samples), max_step=p.sample_time_s)
    data = {k: np.asarray(v) for k, v in result.to_columns().items()}
    keep = data["x_m"] <= end
    data = {k: v[keep] for k, v in data.items()}
    if data["x_m"][-1] < track["edges"][-1]:
        raise ScenarioError(f"the car did not reach the end of the course (stopped at x = "
                            f"{data['x_m'][-1]:.3g} m)")
    in_course = (data["x_m"] >= track["edges"][0] - 1.0) & (data["x_m"] <= track["edges"][-1] + 1)
    corners = body_corners(data["x_m"], data["y_m"], data["yaw_angle_rad"], front, rear,
                           width / 2)
    hit = cones_hit(track["cones"], data["x_m"], data["y_m"], data["yaw_angle_rad"], front, rear,
                    width / 2)
    worst = violation(track["sections"], corners)
    inside = lambda key: data[key][in_course]
    metrics = {
        "cones_hit": int(hit.sum()),
        "passed": bool(hit.sum() == 0),
        "max_corridor_violation_m": worst,
        "max_steer_angle_deg": float(np.max(np.abs(inside("steer_angle_rad")))) * DEG,
        "max_yaw_rate_deg_s": float(np.max(np.abs(inside("yaw_rate_rad_s")))) * DEG,
        "max_sideslip_angle_deg": float(np.max(np.abs(inside("sideslip_angle_rad")))) * DEG,
        "max_lateral_acceleration_m_s2": float(np.max(np.abs(inside("lateral_acceleration_m_s2")))),
        "max_path_deviation_m": float(np.max(np.abs(inside("y_m") - reference(inside("x_m"))))),
        "entry_speed_m_s": float(np.interp(track["edges"][0], data["x_m"], data["speed_m_s"])),
        "exit_speed_m_s": float(np.interp(track["edges"][-1], data["x_m"], data["speed_m_s"])),
        "vehicle_width_m": width,
        "lane_widths_m": list(track["widths_m"]),
    }
    every = max(1, int(round(0.25 / p.sample_time_s)))
    outlines = [np.vstack([c, c[:1]]) for c in corners[in_course][::every]]
    x_ref = np.linspace(track["edges"][0] - 5, track["edges"][-1] + 5, 400)
    title = (f"Double lane change (ISO 3888-2), {getattr(params, 'name', '')}, {m.name}, entry "
             f"{p.speed_m_s:g} m/s, {p.speed_control}: {int(hit.sum())} cones hit")
    figure = plots.double_lane_change(track, data, outlines, (x_ref, reference(x_ref)), title,
                                      track["cones"][hit])
    columns = dict(data)
    columns["reference_y_m"] = reference(data["x_m"])
    return ScenarioResult(metrics, columns, figure)
