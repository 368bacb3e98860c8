"""Two-track model: reduction to the single track, symmetry, equilibria, energy, load transfer."""

import math

import numpy as np
import pytest

import vehicle
from vehicle import suspension
from tests.vehicle.conftest import step_steer


@pytest.fixture(scope="module")
def equal_sides(sedan):
    """Parallel steer, no camber, no resistances, a rigid chassis: the two-track's sides equal
    the bicycle's axle."""
    return sedan.rigid().replace(ackermann_factor=0.0, static_camber_front_rad=0.0,
                         static_camber_rear_rad=0.0, drag_area_m2=0.0,
                         rolling_resistance_coefficient=0.0)


@pytest.mark.parametrize("steer", [0.002, 0.01, 0.03])
def test_without_load_transfer_and_equal_sides_reduces_to_the_single_track(equal_sides, steer):
    single = vehicle.single_track(equal_sides, load_transfer=False)
    double = vehicle.two_track(equal_sides, load_transfer=False)
    xs, _ = single.steady_cornering(25.0, steer)
    xt, _ = double.steady_cornering(25.0, steer)
    for name in ("yaw_rate_rad_s", "vy_m_s"):
        # the sides' different hub speeds (r t / 2 V) and wheel slips are second order
        assert xt[double.state_index(name)] == pytest.approx(xs[single.state_index(name)],
                                                             rel=2e-4 + 0.05 * steer ** 2)


def test_step_steer_transient_reduces_to_the_single_track(equal_sides):
    """In a transient the free wheels' spin inertia adds sum I_w y_i^2 / R^2 to the yaw inertia
    (the inner and outer wheels change speed with the yaw rate); with that the bicycle agrees."""
    p = equal_sides
    extra = p.wheel_inertia_kg_m2 * (2 * (p.track_front_m / 2) ** 2
                                     + 2 * (p.track_rear_m / 2) ** 2) / p.wheel_radius_m ** 2
    single = vehicle.single_track(p.replace(yaw_inertia_kg_m2=p.yaw_inertia_kg_m2 + extra),
                                  load_transfer=False)
    double = vehicle.two_track(equal_sides, load_transfer=False)
    xs, us = single.straight_running(20.0)
    xt, ut = double.straight_running(20.0)
    rs = vehicle.simulate(single, xs, 2.0, step_steer(single, 0.0, 0.01, 0.2), rtol=1e-9)
    rt = vehicle.simulate(double, xt, 2.0, step_steer(double, 0.0, 0.01, 0.2), rtol=1e-9)
    assert rs.success and rt.success
    peak = np.max(np.abs(rs.states["yaw_rate_rad_s"]))
    assert peak > 0.05
    np.testing.assert_allclose(rt.states["yaw_rate_rad_s"], rs.states["yaw_rate_rad_s"],
                               atol=1e-3 * peak)


def test_mirror_symmetry(sedan):
    m = vehicle.two_track(sedan)
    x0, u0 = m.straight_running(25.0)
    force = m.longitudinal_command(u0)
    left = vehicle.simulate(m, x0, 1.5, step_steer(m, force, 0.04, 0.2), rtol=1e-9, atol=1e-9)
    right = vehicle.simulate(m, x0, 1.5, step_steer(m, force, -0.04, 0.2), rtol=1e-9,
                             atol=1e-9)
    assert left.success and right.success
    pairs = [("vx_m_s", "vx_m_s", 1), ("vy_m_s", "vy_m_s", -1),
             ("yaw_rate_rad_s", "yaw_rate_rad_s", -1), ("x_m", "x_m", 1), ("y_m", "y_m", -1),
             ("yaw_angle_rad", "yaw_angle_rad", -1),
             ("wheel_speed_fl_rad_s", "wheel_speed_fr_rad_s", 1),
             ("wheel_speed_rl_rad_s", "wheel_speed_rr_rad_s", 1)]
    for a, b, sign in pairs:
        np.testing.assert_allclose(right.states[b], sign * left.states[a], rtol=1e-6,
                                   atol=1e-7)
    np.testing.assert_allclose(right.outputs["wheel_load_fl_n"], left.outputs["wheel_load_fr_n"],
                               rtol=1e-6)
    # ISO 8855: the left turn has positive yaw rate and lateral acceleration, loads the right
    assert left.states["yaw_rate_rad_s"][-1] > 0
    assert left.outputs["lateral_acceleration_m_s2"][-1] > 3.0
    assert left.outputs["wheel_load_fr_n"][-1] > left.outputs["wheel_load_fl_n"][-1] + 1000


@pytest.mark.parametrize("name", ["midsize_sedan", "suv"])
def test_straight_running_is_an_equilibrium(name):
    p = vehicle.load(name)
    for m in (vehicle.two_track(p), vehicle.single_track(p)):
        x0, u0 = m.straight_running(27.0)
        dx = m.rhs(x0, u0)
        dynamic = [m.state_index(n) for n in m.dynamic_state_names]
        assert np.max(np.abs(dx[dynamic])) < 1e-9
        assert dx[m.state_index("x_m")] == pytest.approx(27.0)
        assert m.longitudinal_command(u0) > 0          # the drive balances drag and rolling
        result = vehicle.simulate(m, x0, 2.0, lambda t, x: u0, rtol=1e-10, atol=1e-10)
        assert result.success
        assert np.max(np.abs(result.final_state()[dynamic] - x0[dynamic])) < 1e-7


def test_coasting_only_decelerates(sedan):
    m = vehicle.two_track(sedan)
    x0, _ = m.straight_running(30.0)
    u = m.control(0.02, 0.0)                              # coasting through a gentle curve
    result = vehicle.simulate(m, x0, 6.0, lambda t, x: u, rtol=1e-8)
    assert result.success
    speed = result.outputs["speed_m_s"]
    assert np.all(np.diff(speed) < 0)
    # kinetic energy of body and wheels never rises
    p = sedan
    wheels = sum(result.states[f"wheel_speed_{c}_rad_s"] ** 2 for c in ("fl", "fr", "rl", "rr"))
    energy = (0.5 * p.mass_kg * speed ** 2
              + 0.5 * p.yaw_inertia_kg_m2 * result.states["yaw_rate_rad_s"] ** 2
              + 0.5 * p.wheel_inertia_kg_m2 * wheels)
    assert np.all(np.diff(energy) < 0)


@pytest.mark.parametrize("chassis", ["rigid", "compliant"])
def test_load_transfer_is_quasi_static_and_converges(sedan, chassis):
    """Sum of loads = m g, moments balance (h m a = transfers x lever arms; with a body that
    rolls, plus the weight's moment m g h' phi of the CG moved out by h' phi), and the fixed
    point of the loads, accelerations and compliance steer is approached superlinearly with the
    iterations."""
    p = sedan.rigid() if chassis == "rigid" else sedan
    steer = 0.04 if chassis == "rigid" else 0.055     # a_y above 5 m/s^2
    residuals = []
    for iterations in (1, 2, 3, 4):
        m = vehicle.two_track(p, load_transfer_iterations=iterations)
        x, u = m.steady_cornering(25.0, steer)
        o = m.outputs(x, u)
        residuals.append(o["load_transfer_residual_m_s2"])
    loads = [o[f"wheel_load_{c}_n"] for c in ("fl", "fr", "rl", "rr")]
    assert sum(loads) == pytest.approx(p.mass_kg * p.gravity_m_s2, rel=1e-12)
    ay = o["lateral_acceleration_m_s2"]
    ax = o["longitudinal_acceleration_m_s2"]
    assert ay > 5.0
    roll_moment = ((loads[1] - loads[0]) * p.track_front_m
                   + (loads[3] - loads[2]) * p.track_rear_m) / 2
    weight = p.mass_kg * p.gravity_m_s2 * suspension.roll_lever_arm_m(p) * o[
        "roll_angle_rad"]
    assert (o["roll_angle_rad"] == 0.0) == (chassis == "rigid")
    assert roll_moment == pytest.approx(p.mass_kg * ay * p.cg_height_m + weight, rel=1e-4)
    pitch_moment = (loads[0] + loads[1] - sum(p.static_axle_loads_n[:1])) * p.wheelbase_m
    assert pitch_moment == pytest.approx(-p.mass_kg * ax * p.cg_height_m, abs=1.0)
    assert residuals[0] < 0.1 and residuals[3] < 1e-4
    assert residuals[1] < residuals[0] / 10 and residuals[2] < residuals[1] / 10
    if chassis == "compliant":
        assert o["compliance_steer_residual_rad"] < 1e-7


def test_control_distributes_drive_and_brake(sedan):
    m = vehicle.two_track(sedan)
    R = sedan.wheel_radius_m
    u = m.control(0.1, -6000.0)
    brake = u[[m.input_index(f"brake_torque_{c}_n_m") for c in ("fl", "fr", "rl", "rr")]]
    assert brake.sum() / R == pytest.approx(6000.0)
    assert (brake[0] + brake[1]) / brake.sum() == pytest.approx(sedan.brake_front_fraction)
    assert not np.any(u[[m.input_index(f"drive_torque_{c}_n_m") for c in ("fl", "rl")]])
    u = m.control(0.1, 2000.0)
    assert u[m.input_index("drive_torque_fl_n_m")] * 2 / R == pytest.approx(2000.0)  # FWD
    assert u[m.input_index("drive_torque_rl_n_m")] == 0.0
    assert m.longitudinal_command(u) == pytest.approx(2000.0)
    batch = m.control(np.array([0.0, 0.1]), np.array([100.0, -100.0]))
    assert batch.shape == (m.n_inputs, 2)


def test_blended_command_split_changes_the_inputs_only_near_zero(sedan):
    """command_blend_n = 50 N (off by default; scenarios.ocp.models turns it on): the wheel
    torques equal the plain split's for |F| >= 50 N; inside, the drive force is the C2 blend
    max_w(F) and the brake force max_w(F) - F, both >= 0, their difference F exactly."""
    plain = vehicle.two_track(sedan)
    smooth = plain.with_options(command_blend_n=50.0)
    assert smooth.smooth_commands and not plain.smooth_commands
    assert plain.command_blend_n == 0.0
    for force in (-6000.0, -50.0, 50.0, 2000.0):
        np.testing.assert_allclose(smooth.control(0.1, force), plain.control(0.1, force),
                                   rtol=1e-12, atol=1e-12)
    R = sedan.wheel_radius_m
    drive_i = [smooth.input_index(f"drive_torque_{c}_n_m") for c in ("fl", "fr", "rl", "rr")]
    brake_i = [smooth.input_index(f"brake_torque_{c}_n_m") for c in ("fl", "fr", "rl", "rr")]
    for force in (-20.0, 0.0, 20.0):
        u = smooth.control(0.1, force)
        t = force / 50.0
        blend = 50.0 * (0.5 * t + 0.1875 + t * t * (0.375 - 0.0625 * t * t))
        assert u[drive_i].sum() / R == pytest.approx(blend, abs=1e-9)
        assert u[brake_i].sum() / R == pytest.approx(blend - force, abs=1e-9)
        assert np.all(u[drive_i] >= 0.0) and np.all(u[brake_i] >= 0.0)
        assert smooth.longitudinal_command(u) == pytest.approx(force, abs=1e-9)
    with pytest.raises(vehicle.VehicleError, match=r"command_blend_n = -1.0 N"):
        plain.with_options(command_blend_n=-1.0)


def test_ackermann_geometry(sedan):
    m = vehicle.two_track(sedan.replace(ackermann_factor=1.0))
    import tyre.backend as bk
    fl, fr, _, _ = m.wheel_steer_angles(0.3, 0.0, bk.MATH)
    assert fl > 0.3 > fr > 0                             # left turn: the left wheel is inner
    L, t = sedan.wheelbase_m, sedan.track_front_m
    assert 1 / math.tan(fr) - 1 / math.tan(fl) == pytest.approx(t / L, rel=1e-12)
    parallel = vehicle.two_track(sedan.replace(ackermann_factor=0.0))
    assert parallel.wheel_steer_angles(0.3, 0.0, bk.MATH)[:2] == pytest.approx((0.3, 0.3))


def test_symmetric_static_camber_gives_no_side_force_in_straight_running(sedan):
    m = vehicle.two_track(sedan)
    x0, u0 = m.straight_running(20.0)
    o = m.outputs(x0, u0)
    assert abs(o["tyre_force_y_fl_n"]) > 20.0               # each tyre has camber force...
    assert o["tyre_force_y_fl_n"] < 0 < o["tyre_force_y_fr_n"]   # negative camber: inwards
    assert o["tyre_force_y_front_n"] == pytest.approx(0.0, abs=1e-9)   # ...which cancel
    assert abs(m.rhs(x0, u0)[m.state_index("yaw_rate_rad_s")]) < 1e-12


def test_casadi_rhs_is_the_same_equations(sedan):
    for m in (vehicle.two_track(sedan), vehicle.single_track(sedan)):
        x, u = m.steady_cornering(20.0, 0.03)
        x = x + 0.01 * np.arange(m.n_states)            # off the equilibrium
        f = m.casadi_rhs()
        np.testing.assert_allclose(np.array(f(x, u)).ravel(), m.rhs(x, u), rtol=1e-12,
                                   atol=1e-12)
        batch = m.rhs(np.repeat(x[:, None], 2, 1), np.repeat(u[:, None], 2, 1))
        np.testing.assert_allclose(batch[:, 1], m.rhs(x, u), rtol=1e-12, atol=1e-12)


def test_steer_beyond_the_limit_is_rejected(sedan):
    m = vehicle.two_track(sedan)
    with pytest.raises(vehicle.VehicleError, match="max_steer_rad"):
        m.control(sedan.max_steer_rad + 0.1, 0.0)
    with pytest.raises(vehicle.VehicleError, match="rear_steer"):
        vehicle.single_track(sedan).control(0.1, 0.0, rear_steer_angle=0.05)


def test_suv_understeers_more_and_loads_its_outer_front_wheel(sedan):
    suv = vehicle.load("suv")
    m = vehicle.two_track(suv)
    x, u = m.steady_cornering(20.0, 0.07)
    o = m.outputs(x, u)
    assert o["lateral_acceleration_m_s2"] > 4.0
    assert o["wheel_load_fr_n"] > 1.5 * o["wheel_load_fl_n"]
    assert max(o[f"wheel_load_{c}_n"] for c in ("fl", "fr", "rl", "rr")) < 12e3
