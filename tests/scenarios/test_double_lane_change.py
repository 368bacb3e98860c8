"""ISO 3888-2 double lane change with MacAdam's preview driver: closed forms of the driver law
on the linear single-track model, the default car passing at 60 km/h, left/right mirror symmetry
and parameter errors."""

import math

import numpy as np
import pytest

vehicle = pytest.importorskip("vehicle")

import scenarios  # noqa: E402
from scenarios.manoeuvres import double_lane_change as dlc  # noqa: E402
from scenarios.analysis.driver import PreviewDriver  # noqa: E402
from scenarios.errors import ScenarioError  # noqa: E402

SPEED_M_S = 60 / 3.6


@pytest.fixture(scope="module")
def sedan():
    return vehicle.load("midsize_sedan")


def test_preview_law_has_zero_steady_state_error_on_an_offset_line(sedan):
    """Closed form: with a constant reference y0 the closed loop dx = A_cl x + b y0 is stable and
    its equilibrium is v_y = r = psi = 0, Y = y0 exactly (the free response of (0, 0, Y, 0) is Y
    at every preview point, so the law gives delta = y0 - Y)."""
    driver = PreviewDriver.from_parameters(sedan, SPEED_M_S, preview_time_s=0.3, points=20)
    for speed in (10.0, SPEED_M_S, 30.0):
        A, b = driver.closed_loop(speed)
        assert np.max(np.linalg.eigvals(A).real) < 0
        equilibrium = -np.linalg.solve(A, b)            # per metre of offset
        assert equilibrium == pytest.approx([0.0, 0.0, 1.0, 0.0], abs=1e-9)


def test_driver_on_linear_single_track_settles_on_the_offset(sedan):
    """The same law steering vehicle.single_track(linear=True) in simulation: 0.5 m offset line
    reached with zero error (to integration accuracy) and no steer left."""
    m = vehicle.single_track(sedan, linear=True)
    driver = PreviewDriver.from_parameters(sedan, SPEED_M_S, preview_time_s=0.3, points=20)
    offset = 0.5
    x0, u0 = m.straight_running(SPEED_M_S)
    force = float(np.asarray(u0)[m.input_names.index("longitudinal_force_n")])
    steady = dlc.preview_controller(m, driver, lambda x: np.full_like(x, offset), 0.6,
                                    lambda t, x: force)
    result = vehicle.simulate(m, x0, 12.0, steady, max_step=0.01)
    assert result.status == "success"
    y = np.asarray(result.states["y_m"])
    assert y[-1] == pytest.approx(offset, abs=1e-4)
    assert abs(float(np.asarray(result.states["yaw_angle_rad"])[-1])) < 1e-5
    final = np.array([np.asarray(result.states[n])[-1] for n in m.state_names])
    assert abs(steady.steer(12.0, final)) < 1e-5


def test_default_car_passes_at_60_km_h_without_cones():
    document, result = scenarios.run("double_lane_change", scenarios.Setup(),
                                     {"speed": SPEED_M_S, "roll_comparison": False})
    m = document["metrics"]
    assert m["cones_hit_count"] == 0 and m["passed"] is True
    assert m["max_deviation_outside_lane_m"] == 0.0
    # the ISO 3888-2 lane for this car's width
    width = m["vehicle_width_m"]
    assert m["lane_widths_m"] == pytest.approx([1.1 * width + 0.25, width + 1.0,
                                                max(1.3 * width + 0.25, 3.0)])
    # coasting (throttle released at entry): the car slows
    assert m["exit_speed_m_s"] < m["entry_speed_m_s"] <= SPEED_M_S + 1e-6
    # the steering-wheel angle: the car's overall ratio times the steer input; the road wheels
    # turn less (the compliance steer of an understeering car takes steer away)
    ratio = vehicle.load("midsize_sedan").steering.ratio
    edges = dlc.course(width, 30.0)["edges"]                      # run_up_m = 30
    x = np.asarray(result.columns["x_m"])
    in_course = (x >= edges[0] - 1.0) & (x <= edges[-1] + 1.0)
    steer = np.asarray(result.columns["steer_angle_rad"])[in_course]
    assert m["peak_steering_wheel_angle_deg"] == pytest.approx(
        ratio * np.degrees(np.max(np.abs(steer))), rel=1e-9)
    assert m["peak_road_wheel_steer_angle_deg"] < m["peak_steering_wheel_angle_deg"] / ratio
    assert 0.0 < m["peak_roll_angle_deg"] < 6.0


def test_right_first_is_the_mirror_image():
    settings = {"model": "single_track", "speed": 14.0, "sample_time": 0.01,
                "roll_comparison": False}
    left, _ = scenarios.run("double_lane_change", scenarios.Setup(), settings)
    right, _ = scenarios.run("double_lane_change", scenarios.Setup(),
                             dict(settings, first_turn="right"))
    for key in ("cones_hit_count", "max_deviation_outside_lane_m", "peak_yaw_rate_deg_s",
                "peak_lateral_acceleration_m_s2", "peak_road_wheel_steer_angle_deg",
                "exit_speed_m_s"):
        assert right["metrics"][key] == pytest.approx(left["metrics"][key], rel=1e-5, abs=1e-7)


def test_planned_line_keeps_the_body_inside_the_lane(sedan):
    """Independent check of the line with the cone detector: a car exactly on the planned line
    (heading along its tangent) hits no cone."""
    g = dlc.Geometry(sedan)
    track = dlc.course(g.width, 30.0)
    line = dlc.planned_line(track, g.width, g.front, g.rear, 0.05)
    x = np.linspace(20.0, 110.0, 3000)
    y = line(x)
    yaw = np.arctan(np.gradient(y, x))
    assert not dlc.cones_hit(track["cones"], x, y, yaw, g.front, g.rear, g.width / 2).any()
    assert y[0] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("settings", [{"speed": -5}, {"preview": 0.0}, {"preview_points": 1},
                                      {"first_turn": "up"}, {"path_margin": 2.0},
                                      {"search_max_speed": "true", "search_low": 20,
                                       "search_high": 15}])
def test_bad_parameters_give_scenario_error(settings):
    with pytest.raises(ScenarioError):
        scenarios.run("double_lane_change", scenarios.Setup(), settings)


def test_driver_rejects_bad_values():
    with pytest.raises(ScenarioError):
        PreviewDriver(np.eye(2), np.ones(2), 10.0, preview_time_s=-1.0)
    with pytest.raises(ScenarioError):
        PreviewDriver(np.eye(2), np.ones(2), math.nan)


@pytest.mark.parametrize("threshold", [12.34, 20.0, 27.9])
def test_speed_bisection_brackets_a_known_threshold(threshold):
    best, runs = dlc.bisect_speed(lambda v: v <= threshold, 10.0, 30.0, 0.05)
    assert threshold - 0.05 <= best <= threshold
    assert all(ok == (v <= threshold) for v, ok in runs)
    assert dlc.bisect_speed(lambda v: False, 10.0, 30.0, 0.05)[0] is None
    assert dlc.bisect_speed(lambda v: True, 10.0, 30.0, 0.05)[0] == 30.0


def test_the_roll_comparison_drives_the_course_with_the_roll_degree_of_freedom():
    document, result = scenarios.run("double_lane_change", scenarios.Setup(),
                                     {"model": "single_track", "speed": 14.0,
                                      "sample_time": 0.01})
    m = document["metrics"]
    assert m["roll_dynamic.passed"] is True
    # the body's roll lags its quasi-static value: similar peaks, not the same run
    assert m["roll_dynamic.peak_roll_angle_deg"] == pytest.approx(m["peak_roll_angle_deg"],
                                                                  rel=0.25)
    assert m["roll_dynamic.peak_steering_wheel_angle_deg"] != m["peak_steering_wheel_angle_deg"]
    assert set(k[len("roll_dynamic."):] for k in m if k.startswith("roll_dynamic.")) <= set(m)
