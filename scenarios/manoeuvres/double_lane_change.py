"""Double lane change through the ISO 3888-2:2011 obstacle-avoidance lane, driven by MacAdam's
optimal preview driver (scenarios/analysis/driver.py) on a planned line through the lane.

Course (ISO 3888-2:2011, 4.1, Figure 1 and Table 1; W is the vehicle width; x along the course,
y to the left): section 1, entry lane, 12 m long, 1.1 W + 0.25 m wide; section 2, 13.5 m, the
change to the left; section 3, side lane, 11 m long, W + 1 m wide, its right boundary 1 m (the
lateral offset) left of the left boundary of section 1; section 4, 12.5 m, the change back;
section 5, exit lane, 12 m long, 1.3 W + 0.25 m wide but at least 3 m, its right boundary in
line with that of section 1; 61 m in all (the standard fixes the lengths; the widths follow the
vehicle width). Cones stand on the lane boundaries of sections 1, 3 and 5 (here every 3 m or
less). ``first_turn=right`` is the mirror image (same course to the right).

Speed: the standard's test method (ISO 3888-2:2011, Annex A) has the driver enter at the chosen
speed and release the accelerator at the entry of the course, coasting through in gear; that is
the default ``speed_control=coast`` (no engine braking is modelled: the car coasts against
rolling resistance and drag). ``hold`` keeps the entry speed with a speed controller.

Driver's line (``path=planned``, the default): the smoothest line through the lane, as a test
driver uses the whole width: lateral positions Y_k on a 0.5 m grid minimise the integral of the
squared path curvature (Y'')^2 plus a small weight on (Y''')^2 (steer rate) plus
``path_peak_weight`` times the peak |Y''| (the lateral acceleration the line demands), subject to the body
rectangle (wheelbase plus overhangs by the vehicle width, tangent to the path at the CG)
clearing every lane boundary by ``path_margin_m``: for a boundary point (x_b, y_b) and every
grid station X_k with x_b - X_k within the body, Y_k + (x_b - X_k) Y'_k -+ W/2 stays on the
lane side of y_b -+ margin (linear in Y, small heading angles; a convex quadratic programme,
solved with HiGHS through CasADi). ``path=centres`` is the lane centre line with quintic
(smootherstep) transitions over sections 2 and 4 - much sharper (for comparison).

Metrics: cones hit (a cone counts when it lies inside the body outline at some instant), the
largest distance of a body corner outside the lane in sections 1, 3 and 5, the peaks of the
steering-wheel angle (the car's overall ratio times the steer input), the mean front road-wheel
angle (after the compliance steer), yaw rate, sideslip, roll angle and lateral acceleration,
the exit speed. ``roll_comparison`` (default on, a compliant chassis) drives the course again
with the other roll model (the roll degree of freedom against the quasi-static roll) and
reports that run's metrics under ``roll_<model>.``: the effect of the body's roll dynamics.
``search_max_speed=true`` bisects on the entry speed for the
highest speed passing without cones (``max_passing_speed_m_s``). ``relaxation`` (default on):
the transient tyre (vehicle.relaxation), whose side force lags the slip angle by about
sigma/V (0.4 m at 20 m/s: 20 ms), which matters at the course's steering frequencies of
0.5-1 Hz; ``relaxation=off`` drives it with forces that follow the slip at once.
"""

from __future__ import annotations

import math

import numpy as np

from scenarios.analysis import plots
from scenarios.analysis.driver import PreviewDriver, SpeedController, simulate
from scenarios.errors import ScenarioError
from scenarios.registry import (CHASSIS, COMBINED_SLIP, MODEL, RELAXATION, ROLL, Parameter,
                                ScenarioResult, scenario, vehicle_model)

DEG = 180.0 / math.pi
LENGTHS_M = (12.0, 13.5, 11.0, 12.5, 12.0)  # ISO 3888-2:2011 Table 1, sections 1-5
LATERAL_OFFSET_M = 1.0                       # ISO 3888-2:2011 Table 1, offset of section 3
GRID_STEP_M = 0.5


def _smootherstep(s):
    s = np.clip(s, 0.0, 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def course(width_m, start_m):
    """Sections (x0, x1, y_low, y_high) of lanes 1, 3, 5, cones, edges, widths and the
    lane-centre reference (see the module docstring for the ISO 3888-2 geometry)."""
    if not (math.isfinite(width_m) and 0.5 <= width_m <= 3.0):
        raise ScenarioError(f"vehicle width = {width_m!r} m is invalid; expected 0.5 to 3 m")
    h1 = 1.1 * width_m + 0.25
    h3 = width_m + 1.0
    h5 = max(1.3 * width_m + 0.25, 3.0)
    edges = np.cumsum((start_m,) + LENGTHS_M)
    low1 = -h1 / 2
    low3 = h1 / 2 + LATERAL_OFFSET_M
    sections = [(edges[0], edges[1], low1, low1 + h1),
                (edges[2], edges[3], low3, low3 + h3),
                (edges[4], edges[5], low1, low1 + h5)]
    cones = []
    for x0, x1, low, high in sections:
        n = int(math.ceil((x1 - x0) / 3.0)) + 1
        for x in np.linspace(x0, x1, n):
            cones += [(x, low), (x, high)]
    centres = [(s[2] + s[3]) / 2 for s in sections]

    def centre_line(x):
        x = np.asarray(x, dtype=float)
        up = _smootherstep((x - edges[1]) / (edges[2] - edges[1]))
        down = _smootherstep((x - edges[3]) / (edges[4] - edges[3]))
        return centres[0] + (centres[1] - centres[0]) * up + (centres[2] - centres[1]) * down

    return {"sections": sections, "cones": np.array(cones), "edges": edges,
            "reference": centre_line, "widths_m": (h1, h3, h5), "centres_m": centres}


def mirrored(track):
    """The same course to the right (y -> -y)."""
    reference = track["reference"]
    return dict(track, sections=[(x0, x1, -high, -low) for x0, x1, low, high in
                                 track["sections"]],
                cones=track["cones"] * np.array([1.0, -1.0]),
                reference=lambda x: -reference(x),
                centres_m=[-c for c in track["centres_m"]])


def planned_line(track, width_m, front_m, rear_m, margin_m, run_out_m=20.0,
                 peak_weight=0.0):
    """The smoothest line (least integral of squared curvature) keeping the body rectangle
    margin_m inside every lane boundary; returns a function x -> y (see module docstring)."""
    import casadi as ca
    from scipy.interpolate import CubicSpline
    edges = track["edges"]
    h = GRID_STEP_M
    x = np.arange(edges[0] - 2 * h, edges[-1] + run_out_m + h / 2, h)
    n = len(x)
    second = np.zeros((n - 2, n))
    third = np.zeros((n - 3, n))
    for k in range(n - 2):
        second[k, k:k + 3] = np.array([1.0, -2.0, 1.0]) / h ** 2
    for k in range(n - 3):
        third[k, k:k + 4] = np.array([-1.0, 3.0, -3.0, 1.0]) / h ** 3
    hessian = 2 * h * (second.T @ second + 0.05 * third.T @ third)
    rows, lower, upper = [], [], []
    centre1 = track["centres_m"][0]
    for k in range(3):                               # enters straight on the lane-1 centre
        row = np.zeros(n)
        row[k] = 1.0
        rows.append(row), lower.append(centre1), upper.append(centre1)
    for k in np.nonzero(x >= edges[-1] + 5.0)[0]:  # straight from 5 m after the exit
        row = np.zeros(n)
        row[k], row[k - 1] = 1.0, -1.0
        rows.append(row), lower.append(0.0), upper.append(0.0)
    points = []
    for x0, x1, low, high in track["sections"]:
        at = track["cones"][:, 0]
        xs = np.unique(np.concatenate([np.arange(x0, x1 + 1e-9, h),
                                       at[(at >= x0 - 1e-9) & (at <= x1 + 1e-9)]]))
        points += [(xb, low, -1.0) for xb in xs] + [(xb, high, 1.0) for xb in xs]
    half = width_m / 2
    for xb, yb, side in points:
        for k in np.nonzero((xb - x >= -rear_m) & (xb - x <= front_m))[0]:
            if 0 < k < n - 1:
                row = np.zeros(n)                    # Y_k + (x_b - X_k) Y'_k (central slope)
                row[k] = 1.0
                row[k + 1] += (xb - x[k]) / (2 * h)
                row[k - 1] -= (xb - x[k]) / (2 * h)
                if side > 0:
                    rows.append(row), lower.append(-np.inf), upper.append(yb - margin_m - half)
                else:
                    rows.append(row), lower.append(yb + margin_m + half), upper.append(np.inf)
    G = np.array(rows)
    # peak curvature: a slack c >= |Y''_k| with a linear cost peak_weight * c (minimax part)
    G = np.hstack([G, np.zeros((len(G), 1))])
    bound = np.hstack([np.vstack([second, -second]), -np.ones((2 * (n - 2), 1))])
    G = np.vstack([G, bound])
    lower += [-np.inf] * (2 * (n - 2))
    upper += [0.0] * (2 * (n - 2))
    hessian = np.pad(hessian, ((0, 1), (0, 1)))
    linear = np.zeros(n + 1)
    linear[-1] = peak_weight
    n_all = n + 1
    solver = ca.conic("line", "highs", {"h": ca.Sparsity.dense(n_all, n_all),
                                          "a": ca.Sparsity.dense(*G.shape)},
                      {"highs": {"output_flag": False}, "error_on_fail": False})
    solution = solver(h=hessian, g=linear, a=G, lba=np.array(lower), uba=np.array(upper))
    everything = np.asarray(solution["x"], dtype=float).ravel()
    values = everything[:n]
    slack = G @ everything
    if not solver.stats().get("success", False) or np.any(slack < np.array(lower) - 1e-6) \
            or np.any(slack > np.array(upper) + 1e-6):
        raise ScenarioError(f"no line keeps the body (width {width_m:.3g} m, length "
                            f"{front_m + rear_m:.3g} m) {margin_m:g} m inside the ISO 3888-2 "
                            f"lane; reduce path_margin_m")
    spline = CubicSpline(x, values, bc_type="clamped")
    lo, hi = x[0], x[-1]

    def line(q):
        q = np.asarray(q, dtype=float)
        return np.where(q < lo, values[0], np.where(q > hi, values[-1],
                                                   spline(np.clip(q, lo, hi))))

    return line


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


class Geometry:
    """Body dimensions of the vehicle parameters [m]: the overall width and length of the
    vehicle file, the overhangs taken equal front and rear."""

    def __init__(self, params):
        self.wheelbase = params.wheelbase_m
        self.a = params.cg_to_front_axle_m
        self.b = self.wheelbase - self.a
        self.width = params.width_m
        overhang = (params.length_m - self.wheelbase) / 2
        self.front, self.rear = self.a + overhang, self.b + overhang


def preview_controller(m, driver, reference, max_steer_rad, force_of):
    """controller(t, x) -> u: MacAdam's steer (clamped at the steering lock) and the force
    force_of(t, x) [N]."""
    ix, iy, iyaw, ivx, ivy, ir = m.states.indices("x_m", "y_m", "yaw_angle_rad", "vx_m_s",
                                                  "vy_m_s", "yaw_rate_rad_s")
    etas = driver.etas

    def steer(t, x):
        speed = max(float(x[ivx]), 1.0)
        yaw = float(x[iyaw])
        forward = speed * math.cos(yaw) - float(x[ivy]) * math.sin(yaw)
        previewed = reference(float(x[ix]) + forward * etas)
        command = driver.steer(float(x[ivy]), float(x[ir]), float(x[iy]), yaw, speed, previewed)
        return max(-max_steer_rad, min(max_steer_rad, command))

    def controller(t, x):
        return np.asarray(m.control(steer(t, x), force_of(t, x)), dtype=float)

    controller.steer = steer
    return controller


def drive(m, params, p, track, reference, geometry, speed_m_s):
    """One run at entry speed speed_m_s: (columns, cones-hit mask, corners, in-course mask)."""
    driver = PreviewDriver.from_parameters(params, speed_m_s, preview_time_s=p.preview_s,
                                           points=p.preview_points)
    ix = m.states.x_m
    x0, u0 = m.straight_running(speed_m_s)
    force0 = float(m.longitudinal_command(u0))
    max_steer = params.max_steer_rad
    entry = p.run_up_m
    if p.speed_control == "hold":
        speed_hold = SpeedController(m, speed_m_s, force0, lambda t, x: 0.0)
        force_of = speed_hold.force
    else:
        def force_of(t, x):
            return force0 if x[ix] < entry else 0.0
    controller = preview_controller(m, driver, reference, max_steer, force_of)
    end = track["edges"][-1] + 15.0
    t_end = end / speed_m_s * 1.3
    samples = int(round(t_end / p.sample_time_s)) + 1
    result = simulate(m, x0, t_end, controller, "double lane change",
                      t_eval=np.linspace(0.0, t_end, samples), max_step=p.sample_time_s)
    data = {k: np.asarray(v) for k, v in result.to_columns().items()}
    keep = data["x_m"] <= end
    data = {k: v[keep] for k, v in data.items()}
    if data["x_m"][-1] < track["edges"][-1]:
        raise ScenarioError(f"the car did not reach the end of the course (stopped at x = "
                            f"{data['x_m'][-1]:.3g} m)")
    g = geometry
    corners = body_corners(data["x_m"], data["y_m"], data["yaw_angle_rad"], g.front, g.rear,
                           g.width / 2)
    hit = cones_hit(track["cones"], data["x_m"], data["y_m"], data["yaw_angle_rad"], g.front,
                    g.rear, g.width / 2)
    in_course = (data["x_m"] >= track["edges"][0] - 1.0) & (data["x_m"] <= track["edges"][-1]
                                                           + 1.0)
    return data, hit, corners, in_course


def run_metrics(m, data, hit, corners, in_course, track, reference):
    """The metrics of one run (module docstring)."""
    inside = lambda key: data[key][in_course]      # noqa: E731
    steer_peak = float(np.max(np.abs(inside("steer_angle_rad"))))
    return {
        "cones_hit_count": int(hit.sum()),
        "passed": bool(hit.sum() == 0),
        "max_deviation_outside_lane_m": violation(track["sections"], corners),
        "peak_road_wheel_steer_angle_deg": float(np.max(np.abs(
            inside("road_wheel_angle_front_rad")))) * DEG,
        "peak_steering_wheel_angle_deg": steer_peak * DEG * m.steering_ratio,
        "peak_yaw_rate_deg_s": float(np.max(np.abs(inside("yaw_rate_rad_s")))) * DEG,
        "peak_sideslip_angle_deg": float(np.max(np.abs(inside("sideslip_angle_rad")))) * DEG,
        "peak_roll_angle_deg": float(np.max(np.abs(inside("roll_angle_rad")))) * DEG,
        "peak_lateral_acceleration_m_s2": float(np.max(np.abs(
            inside("lateral_acceleration_m_s2")))),
        "max_path_deviation_m": float(np.max(np.abs(inside("y_m") - reference(inside("x_m"))))),
        "entry_speed_m_s": float(np.interp(track["edges"][0], data["x_m"], data["speed_m_s"])),
        "exit_speed_m_s": float(np.interp(track["edges"][-1], data["x_m"], data["speed_m_s"])),
    }


def passes(m, params, p, track, reference, geometry, speed_m_s):
    """True when a run at speed_m_s hits no cone (a spin or stop counts as a failure)."""
    try:
        return not drive(m, params, p, track, reference, geometry, speed_m_s)[1].any()
    except ScenarioError:
        return False


def bisect_speed(passing, low_m_s, high_m_s, tolerance_m_s):
    """Bisection on the entry speed in [low, high] to tolerance: the highest speed found for
    which passing(speed) is true (None if the low end fails, the high end if it passes),
    within tolerance below the boundary. It assumes one pass/fail boundary; (speed, passed) of
    every run are returned with it."""
    runs = []

    def check(speed):
        ok = bool(passing(speed))
        runs.append((speed, ok))
        return ok

    low, high = low_m_s, high_m_s
    if not check(low):
        return None, runs
    if check(high):
        return high, runs
    while high - low > tolerance_m_s:
        middle = 0.5 * (low + high)
        if check(middle):
            low = middle
        else:
            high = middle
    return low, runs


@scenario("double_lane_change",
          "ISO 3888-2 double lane change with MacAdam's preview driver: cones hit, peaks, exit "
          "speed, optional highest passing speed",
          parameters=(
              Parameter("speed_m_s", 16.67, "m/s", "entry speed (60 km/h)", 3.0, 60.0),
              Parameter("preview_s", 0.3, "s", "driver's preview time T (MacAdam 1981)",
                        0.1, 3.0),
              Parameter("preview_points", 20, "-", "preview samples over T", 2, 200),
              Parameter("path", "planned", "-",
                        "driver's line: planned (smoothest through the lane) or lane centres",
                        choices=("planned", "centres")),
              Parameter("path_margin_m", 0.05, "m",
                        "clearance of the planned line's body to the lane boundaries", 0.0, 0.5),
              Parameter("path_peak_weight", 0.0, "-",
                        "weight of the peak curvature against its integral square in the "
                        "planned line (0: least integral square only)", 0.0, 100.0),
              Parameter("first_turn", "left", "-", "direction of the first lane change",
                        choices=("left", "right")),
              Parameter("speed_control", "coast", "-",
                        "coast (throttle released at entry, ISO 3888-2 Annex A) or hold the "
                        "speed", choices=("coast", "hold")),
              Parameter("roll_comparison", True, "-",
                        "drive the course again with the other roll model (quasi-static / "
                        "dynamic) and report its metrics under roll_<model>."),
              Parameter("run_up_m", 30.0, "m", "straight running before the course", 5.0, 200.0),
              Parameter("sample_time_s", 0.005, "s", "output sample interval", 0.0005, 0.05),
              Parameter("search_max_speed", False, "-",
                        "bisect on entry speed for the highest speed with no cone hit"),
              Parameter("search_low_m_s", 10.0, "m/s", "lowest speed of the search", 3.0, 60.0),
              Parameter("search_high_m_s", 35.0, "m/s", "highest speed of the search", 3.0,
                        60.0),
              Parameter("search_tolerance_m_s", 0.1, "m/s", "bisection tolerance", 0.01, 5.0),
              MODEL, COMBINED_SLIP, CHASSIS, ROLL, RELAXATION))
def double_lane_change(setup, p):
    if p.search_max_speed and p.search_low_m_s >= p.search_high_m_s:
        raise ScenarioError(f"search_low_m_s = {p.search_low_m_s:g} m/s must be below "
                            f"search_high_m_s = {p.search_high_m_s:g} m/s")
    params = setup.parameters(p.combined_slip)
    m = vehicle_model(params, p.model, p.chassis, p.roll, p.relaxation)
    geometry = Geometry(params)
    track = course(geometry.width, p.run_up_m)
    if p.path == "planned":
        track["reference"] = planned_line(track, geometry.width, geometry.front, geometry.rear,
                                          p.path_margin_m, peak_weight=p.path_peak_weight)
    if p.first_turn == "right":
        track = mirrored(track)
    reference = track["reference"]
    data, hit, corners, in_course = drive(m, params, p, track, reference, geometry, p.speed_m_s)
    metrics = run_metrics(m, data, hit, corners, in_course, track, reference)
    metrics.update({"vehicle_width_m": geometry.width, "lane_widths_m": list(track["widths_m"])})
    comparison = None
    if p.roll_comparison and p.chassis != "rigid":
        other_roll = "dynamic" if p.roll == "quasi_static" else "quasi_static"
        other = vehicle_model(params, p.model, p.chassis, other_roll, p.relaxation)
        run = drive(other, params, p, track, reference, geometry, p.speed_m_s)
        metrics.update({f"roll_{other_roll}.{key}": value
                        for key, value in run_metrics(other, *run, track, reference).items()})
        comparison = (f"roll {other_roll.replace('_', '-')}", run[0])
    notes = []
    if p.search_max_speed:
        best, runs = bisect_speed(
            lambda speed: passes(m, params, p, track, reference, geometry, speed),
            p.search_low_m_s, p.search_high_m_s, p.search_tolerance_m_s)
        metrics["max_passing_speed_m_s"] = best
        metrics["max_passing_speed_km_h"] = None if best is None else best * 3.6
        metrics["search_runs_count"] = len(runs)
        notes.append("max-speed search runs (entry speed m/s, passed): "
                     + ", ".join(f"({s:.3f}, {ok})" for s, ok in runs))
    every = max(1, int(round(0.25 / p.sample_time_s)))
    outlines = [np.vstack([c, c[:1]]) for c in corners[in_course][::every]]
    x_ref = np.linspace(track["edges"][0] - 5, track["edges"][-1] + 5, 400)
    title = (f"Double lane change (ISO 3888-2), {params.name}, {m.name}, {p.chassis} chassis, "
             f"roll {p.roll.replace('_', '-')},\nentry "
             f"{p.speed_m_s:g} m/s, {p.first_turn} first, {p.speed_control}, MacAdam preview "
             f"{p.preview_s:g} s: "
             f"{int(hit.sum())} cones hit")
    if p.search_max_speed:
        best = metrics["max_passing_speed_m_s"]
        title += ("\nno passing speed in the search range" if best is None else
                  f"\nhighest passing entry speed {best:.2f} m/s ({best * 3.6:.1f} km/h)")
    figure = plots.double_lane_change(track, data, outlines, (x_ref, reference(x_ref)), title,
                                      track["cones"][hit], m.steering_ratio, comparison)
    columns = dict(data)
    columns["reference_y_m"] = reference(data["x_m"])
    return ScenarioResult(metrics, columns, figure, notes=notes)
