"""Steady-state cornering: the direct solver against closed forms, against a slow-ramp
simulation and against the step steer; left/right mirror symmetry."""

import math
import re

import numpy as np
import pytest

vehicle = pytest.importorskip("vehicle")

import scenarios  # noqa: E402
from scenarios.manoeuvres import steady_state as ss  # noqa: E402
from scenarios.analysis.steady_state_solver import SteadyStateSolver  # noqa: E402

DEG = 180.0 / math.pi


@pytest.fixture(scope="module")
def clean_params():
    """The default car's rigid variant without static camber and resistances: what the closed
    forms assume."""
    return vehicle.load("midsize_sedan").rigid().replace(
        static_camber_front_rad=0.0, static_camber_rear_rad=0.0,
        rolling_resistance_coefficient=0.0, drag_area_m2=0.0)


def axle_properties(p):
    """Cornering stiffness [N/rad] and pneumatic trail [m] of each axle (two tyres) at the
    static wheel loads, by central differences on the tyre's pure-slip functions."""
    h = 1e-5
    out = []
    for t, fz in ((p.tyre_front, p.static_wheel_loads_n[0]), (p.tyre_rear,
                                                              p.static_wheel_loads_n[1])):
        stiffness = 2 * (t.fy0(h, fz) - t.fy0(-h, fz)) / (2 * h)
        aligning = 2 * (t.mz0(h, fz) - t.mz0(-h, fz)) / (2 * h)
        out.append((stiffness, -aligning / stiffness))
    return out


def test_understeer_gradient_matches_the_linear_closed_form(clean_params):
    p = clean_params
    (cf, tf), (cr, tr) = axle_properties(p)
    a, length, m, g = p.cg_to_front_axle_m, p.wheelbase_m, p.mass_kg, p.gravity_m_s2
    b = length - a
    closed = m / length * (b / cf - a / cr) * DEG * g                    # K = m/L (b/Cf - a/Cr)
    # the trails move the points of action of the axle forces: a - tf, b + tr
    with_trail = m / (length - tf + tr) * ((b + tr) / cf - (a - tf) / cr) * DEG * g
    for model, expected in ((vehicle.single_track(p, aligning_torque=False), closed),
                            (vehicle.single_track(p), with_trail)):
        curve = SteadyStateSolver(model).constant_radius(100.0, maximum_m_s2=1.3)
        understeer, _ = ss.gradients(curve, length, g, 1.0)
        assert understeer == pytest.approx(expected, rel=5e-3), model.name
    assert with_trail > closed * 1.05          # the two closed forms differ: the test can fail


def test_max_lateral_acceleration_is_the_front_axle_limit(clean_params):
    """An understeering car without load transfer saturates its front axle first: the limit is
    a_y = 2 D_f / (m b / L), D_f the peak side force of a front tyre at its static load."""
    p = clean_params
    model = vehicle.single_track(p, aligning_torque=False, load_transfer=False)
    curve = SteadyStateSolver(model).constant_radius(100.0)
    fz = p.static_wheel_loads_n[0]
    alpha = np.radians(np.linspace(0.0, 30.0, 30001))
    peak = float(np.max(p.tyre_front.fy0(alpha, fz)))
    limit = 2 * peak / (p.mass_kg * p.cg_to_rear_axle_m / p.wheelbase_m)
    assert curve["lateral_acceleration_m_s2"].max() == pytest.approx(limit, rel=0.02)
    assert "limit" in curve.limit_reason


def test_solver_agrees_with_a_slow_steer_ramp_simulation():
    """A steer ramp lags its steady states by (rate x a time constant): at 0.2 deg/s that is
    several per cent at small steer. Two rates, rho and 2 rho, extrapolated to rate 0
    (Richardson: 2 delta(rho) - delta(2 rho) at the same a_y) remove that first-order lag."""
    p = vehicle.load("midsize_sedan")
    model = vehicle.single_track(p)
    solver = SteadyStateSolver(model)
    speed = 22.22
    curve = solver.constant_speed(speed)
    ay_grid = np.linspace(1.0, 5.5, 19)
    steer_at = {}
    # the ramp ends 5 % beyond the steer of the grid's top (2.8 deg for the rigid car)
    steer_end = 1.05 * float(np.interp(ay_grid[-1], curve["lateral_acceleration_m_s2"],
                                       curve["steer_angle_rad"]))
    for rate_deg_s in (0.2, 0.4):
        result = ss.ramp_simulation(model, solver, speed, steer_end, math.radians(rate_deg_s))
        ay = np.asarray(result.outputs["lateral_acceleration_m_s2"])
        steer = np.asarray(result.outputs["steer_angle_rad"])
        rising = ay > 0.5
        assert np.all(np.diff(ay[rising]) > 0)
        steer_at[rate_deg_s] = np.interp(ay_grid, ay[rising], steer[rising])
    steady = np.interp(ay_grid, curve["lateral_acceleration_m_s2"], curve["steer_angle_rad"])
    raw = np.max(np.abs(steer_at[0.2] / steady - 1))
    extrapolated = 2 * steer_at[0.2] - steer_at[0.4]
    assert np.max(np.abs(extrapolated / steady - 1)) < 3e-3
    assert raw > 0.01            # the lag is real: the extrapolation is what makes them agree


def run(name, settings):
    document, result = scenarios.run(name, scenarios.Setup(), settings)
    return document["metrics"]


def test_step_steer_gain_equals_the_steady_state_gain():
    metrics = run("step_steer", {"model": "single_track", "duration": 3.0, "steady_window": 0.5,
                                 "sample_time": 0.01})
    assert metrics["yaw_rate_gain_1_per_s"] == pytest.approx(
        metrics["steady_state_solver_yaw_rate_gain_1_per_s"], rel=2e-3)
    assert metrics["lateral_acceleration_gain_m_s2_per_rad"] == pytest.approx(
        metrics["steady_state_solver_lateral_acceleration_gain_m_s2_per_rad"], rel=2e-3)
    assert metrics["lateral_acceleration_steady_state_m_s2"] == pytest.approx(4.0, rel=2e-3)


@pytest.mark.parametrize("model", ["single_track", "two_track"])
def test_left_and_right_step_steer_are_mirror_images(model):
    settings = {"model": model, "duration": 2.5, "steady_window": 0.5, "sample_time": 0.01}
    left = run("step_steer", {**settings, "steer_direction": "left"})
    right = run("step_steer", {**settings, "steer_direction": "right"})
    assert left["steer_angle_deg"] > 0 > right["steer_angle_deg"]
    assert left["yaw_rate_steady_state_rad_s"] > 0
    assert right["yaw_rate_steady_state_rad_s"] == pytest.approx(
        -left["yaw_rate_steady_state_rad_s"], rel=1e-6)
    for key in ("yaw_rate_response_time_s", "yaw_rate_gain_1_per_s",
                "lateral_acceleration_response_time_s", "yaw_rate_overshoot_ratio"):
        assert right[key] == pytest.approx(left[key], rel=1e-5, abs=1e-9), key


def test_steady_state_of_a_right_turn_mirrors_the_left():
    model = vehicle.two_track(vehicle.load("midsize_sedan"))
    solver = SteadyStateSolver(model)
    left = solver.solve(20.0, "lateral_acceleration", 5.0)
    right = solver.solve(20.0, "lateral_acceleration", -5.0)
    for key in ("yaw_rate_rad_s", "sideslip_angle_rad", "slip_angle_front_rad",
                "slip_angle_rear_rad"):
        assert right.outputs[key] == pytest.approx(-left.outputs[key], rel=1e-7)
    assert right.steer_angle_rad == pytest.approx(-left.steer_angle_rad, rel=1e-7)


def test_the_understeer_budget_sums_to_the_linear_gradient_and_shows_a_tyre_variant():
    metrics = run("steady_state_cornering", {"ramp_check": False})
    terms = {k: v for k, v in metrics.items() if k.startswith("understeer_budget.")}
    assert len(terms) == 9                         # Bundorf's eight terms and other
    total = metrics["linear_understeer_gradient_deg_per_g"]
    assert sum(terms.values()) == pytest.approx(total, rel=1e-12)
    # the fitted gradients (0 - 2 m/s^2) approach the derivative at a_y = 0
    assert metrics["constant_speed_understeer_gradient_deg_per_g"] == pytest.approx(total,
                                                                                   rel=0.02)
    assert metrics["understeer_gradient_deg_per_g"] == pytest.approx(total, rel=0.02)
    # the sedan reads like a production car (issue 12: 2 - 4.5 deg/g, 18 - 28 m/s)
    assert 2.0 < metrics["understeer_gradient_deg_per_g"] < 4.5
    assert 18.0 < metrics["characteristic_speed_m_s"] < 28.0
    assert metrics["steering_wheel_angle_gradient_deg_per_g"] == pytest.approx(
        vehicle.load("midsize_sedan").steering.ratio * metrics["understeer_gradient_deg_per_g"],
        rel=1e-12)
    assert 4.0 < metrics["roll_gradient_deg_per_g"] < 5.0
    # a softer tyre: more tyre compliance, the same roll steer (a chassis property)
    variant = {k[len("tyre_variant."):]: v for k, v in metrics.items()
               if k.startswith("tyre_variant.")}
    assert variant["understeer_budget.tyre_cornering_compliance_deg_per_g"] > 1.1 * terms[
        "understeer_budget.tyre_cornering_compliance_deg_per_g"]
    assert variant["understeer_budget.roll_steer_deg_per_g"] == pytest.approx(
        terms["understeer_budget.roll_steer_deg_per_g"], rel=1e-6)


def test_chassis_rigid_is_the_planar_rigid_body():
    """--set chassis=rigid: p.rigid() and one tyre pair per axle (the models before issue 12),
    evaluated by the same code as then."""
    metrics = run("steady_state_cornering", {"ramp_check": False, "model": "single_track",
                                             "chassis": "rigid", "budget_tyre_variant": "none"})
    p = vehicle.load("midsize_sedan").rigid()
    model = vehicle.single_track(p, lateral_load_transfer=False)
    assert model.tyre_pairs
    curve = SteadyStateSolver(model).constant_radius(100.0)
    understeer, sideslip = ss.gradients(curve, p.wheelbase_m, p.gravity_m_s2, 2.0)
    assert metrics["understeer_gradient_deg_per_g"] == understeer
    assert metrics["sideslip_gradient_deg_per_g"] == sideslip
    assert metrics["max_lateral_acceleration_m_s2"] == curve["lateral_acceleration_m_s2"].max()
    assert metrics["roll_gradient_deg_per_g"] == 0.0
    for term in ("roll_steer", "roll_camber", "lateral_force_compliance_steer",
                 "aligning_torque_compliance_steer", "steering_compliance",
                 "lateral_load_transfer"):
        assert metrics[f"understeer_budget.{term}_deg_per_g"] == 0.0, term
    assert metrics["road_wheel_understeer_gradient_deg_per_g"] == pytest.approx(understeer,
                                                                                rel=1e-12)
    assert not any(k.startswith("tyre_variant.") for k in metrics)


def test_the_single_track_limit_moves_towards_the_two_tracks():
    """Two tyres per axle at Fz/2 -+ dFz (the default) instead of one pair at Fz/2: the
    bicycle's a_y,max falls from 9 % above the two-track's to about half of that (the rest is
    the two-track's own geometry: the steered wheels' side forces at the track offsets)."""
    p = vehicle.load("midsize_sedan")
    limits = {}
    for key, model in (("two_track", vehicle.two_track(p)),
                       ("single_track", vehicle.single_track(p)),
                       ("pair", vehicle.single_track(p.rigid(), lateral_load_transfer=False)),
                       ("two_track_rigid", vehicle.two_track(p.rigid()))):
        curve = SteadyStateSolver(model).constant_radius(100.0, start_m_s2=5.0,
                                                         lateral_acceleration_step_m_s2=0.5)
        limits[key] = curve["lateral_acceleration_m_s2"].max()
    assert limits["pair"] > 1.08 * limits["two_track_rigid"]
    assert limits["two_track"] < limits["single_track"] < 1.06 * limits["two_track"]


def test_roll_dynamic_step_steer_settles_at_the_quasi_static_gain():
    settings = {"model": "single_track", "duration": 3.0, "steady_window": 0.5,
                "sample_time": 0.01}
    quasi = run("step_steer", settings)
    dynamic = run("step_steer", {**settings, "roll": "dynamic"})
    assert dynamic["yaw_rate_gain_1_per_s"] == pytest.approx(quasi["yaw_rate_gain_1_per_s"],
                                                             rel=2e-3)
    assert dynamic["roll_angle_steady_state_deg"] == pytest.approx(
        quasi["roll_angle_steady_state_deg"], rel=2e-3)
    assert quasi["yaw_rate_gain_per_steering_wheel_angle_1_per_s"] == pytest.approx(
        quasi["yaw_rate_gain_1_per_s"] / vehicle.load("midsize_sedan").steering.ratio, rel=1e-12)
    assert quasi["road_wheel_angle_steady_state_deg"] < quasi["steer_angle_deg"]
    with pytest.raises(scenarios.ScenarioError, match="chassis=compliant"):
        run("step_steer", {**settings, "roll": "dynamic", "chassis": "rigid"})


# ------------------------------------------------------------------ small radii (issue 16)

@pytest.mark.parametrize("kind", ["single_track", "two_track"])
@pytest.mark.parametrize("radius", [5.0, 10.0])
def test_a_small_radius_branch_starts_at_the_kinematic_steer(clean_params, kind, radius):
    """Below 20 m the branch is reached by continuation (speed down, then radius down) and
    starts at walking pace; its steer at a_y -> 0 is the slip-free turn's, tan(delta) =
    L/sqrt(R^2 - b^2) (the two-track with exact Ackermann), which Ackermann's L/R misses by
    1 % (10 m) to 4 % (5 m)."""
    p = clean_params.replace(ackermann_factor=1.0)
    model = getattr(vehicle, kind)(p)
    curve = SteadyStateSolver(model).constant_radius(radius)
    ay, steer = curve["lateral_acceleration_m_s2"], curve["steer_angle_rad"]
    assert curve["speed_m_s"][0] == pytest.approx(1.0, rel=1e-9)       # walking pace
    at_zero = steer[0] - ay[0] * (steer[1] - steer[0]) / (ay[1] - ay[0])
    kinematic = vehicle.steady_state.kinematic_steer(p, radius)
    assert at_zero == pytest.approx(kinematic, rel=5e-5)
    assert abs(p.wheelbase_m / radius / kinematic - 1) > 0.01
    assert curve["yaw_rate_rad_s"] * radius == pytest.approx(curve["speed_m_s"], rel=1e-8)
    assert ay.max() > 7.0 and curve.limit_reason.endswith("(limit)")


def test_small_radius_steady_states_hold_in_a_simulation():
    """The shipped (compliant) two-track car on an 8 m circle: the branch's steer and speed,
    held in a simulation from straight running, settle on the same circle with the same
    lateral acceleration and sideslip, at walking pace and at 4 m/s^2."""
    from scenarios.analysis.driver import SpeedController, simulate
    model = vehicle.two_track(vehicle.load("midsize_sedan"))
    curve = SteadyStateSolver(model).constant_radius(8.0)
    ay = curve["lateral_acceleration_m_s2"]
    for target in (0.1, 4.0):
        i = int(np.argmin(abs(ay - target)))
        state = curve.states[i]
        vx = state.x[model.states.vx_m_s]
        steer = curve["steer_angle_rad"][i]
        x0, _ = model.straight_running(vx)
        controller = SpeedController(model, vx, state.longitudinal_force_n,
                                     lambda t, x: steer * min(t / 2.0, 1.0))
        out = simulate(model, x0, 14.0, controller, "held steer", max_step=0.05,
                       t_eval=np.linspace(0.0, 14.0, 141)).outputs
        radius = out["speed_m_s"][-1] / out["yaw_rate_rad_s"][-1]
        assert radius == pytest.approx(8.0, rel=1e-3), target
        assert out["lateral_acceleration_m_s2"][-1] == pytest.approx(ay[i], rel=2e-3), target
        assert out["sideslip_angle_rad"][-1] == pytest.approx(curve["sideslip_angle_rad"][i],
                                                              rel=2e-3, abs=1e-5), target


def test_a_radius_the_car_cannot_drive_is_refused_in_one_line():
    p = vehicle.load("midsize_sedan")
    smallest = vehicle.steady_state.smallest_radius_m(p)
    # the slip-free turn at the lock: the rear axle's line through the turn centre
    assert smallest == pytest.approx(math.hypot(p.cg_to_rear_axle_m,
                                                p.wheelbase_m / math.tan(p.max_steer_rad)))
    assert vehicle.steady_state.kinematic_steer(p, smallest) == pytest.approx(p.max_steer_rad)
    with pytest.raises(scenarios.ScenarioError, match=r"radius_m = 3 m .* smallest turning "
                                                      r"radius .* 4\.26 m"):
        scenarios.run("steady_state_cornering", settings={"radius_m": "3"})
    # between the slip-free bound and what the two-track reaches (its wheels fight at
    # ackermann_factor 0.5): the solver's own one-line reason
    with pytest.raises(scenarios.ScenarioError, match=r"radius 4\.3 m is not reachable .* end at "
                                                      r"radius 4\.4\d m.*lock 34\.4 deg"):
        SteadyStateSolver(vehicle.two_track(p)).constant_radius(4.3)
    curve = SteadyStateSolver(vehicle.two_track(p)).constant_radius(4.5)
    assert curve.limit_reason == "the steer reaches its lock (limit)"
    assert abs(curve["steer_angle_rad"][-1]) <= p.max_steer_rad


@pytest.mark.parametrize("speed", [1.0, 2.0, 3.0])
def test_the_two_track_steady_state_at_walking_pace_converges_or_refuses_clearly(clean_params,
                                                                                 speed):
    """vehicle.steady_state.solve at 1-3 m/s (issue 16: 'fails at speeds <= 3 m/s'): a small
    lateral acceleration is a small circle, V^2/a_y; its steer is the slip-free turn's plus
    the understeer K a_y (K < 4 deg/g here); a circle inside the lock is refused in one line."""
    p = clean_params.replace(ackermann_factor=1.0)
    model = vehicle.two_track(p)
    for circle in (30.0, 8.0):
        ay = speed ** 2 / circle
        state = vehicle.steady_state.solve(model, speed, "lateral_acceleration", ay)
        assert state.outputs["lateral_acceleration_m_s2"] == pytest.approx(ay, rel=1e-8)
        radius = state.outputs["speed_m_s"] / state.outputs["yaw_rate_rad_s"]
        kinematic = vehicle.steady_state.kinematic_steer(p, radius)
        assert 0.0 < state.steer_angle_rad - kinematic < math.radians(4.0) * ay / 9.81
    with pytest.raises(vehicle.VehicleError) as error:
        vehicle.steady_state.solve(model, speed, "lateral_acceleration", speed ** 2 / 3.0)
    text = str(error.value)
    assert "\n" not in text and "circle of radius 3 m" in text, text
    assert re.search(r"expected a radius of at least 4\.[234]\d m$", text), text


def test_constant_radius_and_constant_speed_gradients_have_distinct_names():
    """Issue 14: ``constant_radius_*`` and ``constant_speed_*`` for each gradient; the keys
    without a prefix keep the constant-radius meaning. The sideslip gradients differ by the
    yaw-velocity term b/V^2 (the slip-free sideslip b r/V grows with a_y only at constant
    speed); the understeer gradients agree (delta - L/R removes the term L/V^2)."""
    metrics = run("steady_state_cornering", {"ramp_check": False, "model": "single_track",
                                             "budget_tyre_variant": "none"})
    for name in ("understeer_gradient", "sideslip_gradient", "steering_wheel_angle_gradient",
                 "roll_gradient"):
        assert metrics[f"constant_radius_{name}_deg_per_g"] == metrics[f"{name}_deg_per_g"]
        assert f"constant_speed_{name}_deg_per_g" in metrics
    p = vehicle.load("midsize_sedan")
    yaw_velocity_term = p.cg_to_rear_axle_m / 22.22 ** 2 * DEG * vehicle.GRAVITY_M_S2
    assert yaw_velocity_term == pytest.approx(1.82, abs=0.01)
    difference = (metrics["constant_speed_sideslip_gradient_deg_per_g"]
                  - metrics["constant_radius_sideslip_gradient_deg_per_g"])
    assert difference == pytest.approx(yaw_velocity_term, rel=0.03)
    assert metrics["constant_speed_understeer_gradient_deg_per_g"] == pytest.approx(
        metrics["constant_radius_understeer_gradient_deg_per_g"], rel=0.03)
    # the steering-wheel angle gradients: ratio x (K + L/V^2) at constant speed (r/V =
    # a_y/(V^2 cos beta) with a_y the body-axis acceleration)
    ratio, L = p.steering.ratio, p.wheelbase_m
    assert metrics["constant_speed_steering_wheel_angle_gradient_deg_per_g"] == pytest.approx(
        ratio * (metrics["constant_speed_understeer_gradient_deg_per_g"]
                 + L / 22.22 ** 2 * DEG * vehicle.GRAVITY_M_S2), rel=2e-5)   # cos(beta)


def test_the_handling_diagram_draws_the_linear_range_fit_with_the_reported_gradient():
    """The steer panel carries the straight line of the reported understeer gradient over the
    linear range, and it lies on the constant-radius branch there (within 0.02 deg at 1 m/s^2,
    the curve's own departure from a line)."""
    import matplotlib.pyplot as plt
    document, result = scenarios.run("steady_state_cornering", scenarios.Setup(),
                                     {"ramp_check": False, "model": "single_track"})
    try:
        lines = [line for line in result.figure.axes[0].get_lines()
                 if line.get_label().startswith("linear range")]
        assert len(lines) == 1
        x, y = (np.asarray(v, dtype=float) for v in lines[0].get_data())
        slope = (y[-1] - y[0]) / (x[-1] - x[0])
        assert slope * vehicle.GRAVITY_M_S2 == pytest.approx(
            document["metrics"]["understeer_gradient_deg_per_g"], rel=1e-6)
        assert "K = " in lines[0].get_label()
        branch = result.figure.axes[0].get_lines()[0]          # constant radius, speed rising
        bx, by = (np.asarray(v, dtype=float) for v in branch.get_data())
        assert "constant radius" in branch.get_label()
        assert np.interp(1.0, x, y) == pytest.approx(np.interp(1.0, bx, by), abs=0.02)
    finally:
        plt.close(result.figure)


def test_the_default_budget_variant_is_left_out_with_a_note_where_it_is_no_tyre():
    """A tyre with 3.5 x the paper's peak runs the ISO 4138 branches; the default budget variant
    (cornering stiffness x 0.85) on top of it would put the side-force peak beyond 90 deg, so it
    is left out with the reason, while asking for that variant explicitly is refused."""
    import matplotlib.pyplot as plt
    setup = scenarios.Setup(tyre="bakker1987@peak=3.5")
    settings = {"ramp_check": False, "model": "single_track"}
    document, result = scenarios.run("steady_state_cornering", setup, settings)
    plt.close(result.figure)
    metrics = document["metrics"]
    assert metrics["understeer_gradient_deg_per_g"] > 0
    assert not any(key.startswith("tyre_variant.") for key in metrics)
    assert any(n.startswith("no tyre-variant budget:") and "90 deg" in n
               for n in document["notes"])
    with pytest.raises(scenarios.ScenarioError, match="budget_tyre_variant"):
        scenarios.run("steady_state_cornering", setup,
                      dict(settings, budget_tyre_variant="cornering_stiffness=0.8"))
