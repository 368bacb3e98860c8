"""Single-track model: closed forms of the linear model, the nonlinear model's small-steer limit."""

import math

import numpy as np
import pytest

import vehicle
from tests.vehicle.conftest import step_steer


def paper_cornering_stiffness(t, fz):
    """BCD = a3 sin(a4 arctan(a5 Fz)) (eq. 7), from the coefficients directly, N/rad per tyre."""
    c = t.coefficients.side_force
    return c.a3 * math.sin(c.a4 * math.atan(c.a5 * fz))


def closed_form(p, cf, cr, speed, steer):
    """Steady-state yaw rate and lateral velocity of the linear single-track model:
    r = V delta / (L + K V^2), K = m/L (b/Cf - a/Cr); vy = r (b - a m V^2 / (L Cr))."""
    m, a, b, L = p.mass_kg, p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m
    K = m / L * (b / cf - a / cr)
    r = speed * steer / (L + K * speed ** 2)
    return r, r * (b - a * m * speed ** 2 / (L * cr)), K


def test_linear_cornering_stiffness_is_the_tyres_slope_at_zero_slip(sedan_no_camber):
    m = vehicle.single_track(sedan_no_camber, linear=True)
    ff, fr = sedan_no_camber.static_wheel_loads_n
    assert m.cornering_stiffness_front_n_per_rad == pytest.approx(
        2 * paper_cornering_stiffness(sedan_no_camber.tyre_front, ff), rel=1e-8)
    assert m.cornering_stiffness_rear_n_per_rad == pytest.approx(
        2 * paper_cornering_stiffness(sedan_no_camber.tyre_rear, fr), rel=1e-8)


@pytest.mark.parametrize("speed, steer", [(10.0, 0.05), (25.0, 0.02), (40.0, -0.01)])
def test_linear_steady_state_matches_the_closed_forms(sedan_no_camber, speed, steer):
    p = sedan_no_camber
    m = vehicle.single_track(p, linear=True)
    cf = 2 * paper_cornering_stiffness(p.tyre_front, p.static_wheel_loads_n[0])
    cr = 2 * paper_cornering_stiffness(p.tyre_rear, p.static_wheel_loads_n[1])
    r_expected, vy_expected, K = closed_form(p, cf, cr, speed, steer)
    assert K > 0                                  # the sedan understeers
    x, u = m.steady_cornering(speed, steer)
    assert x[m.state_index("yaw_rate_rad_s")] == pytest.approx(r_expected, rel=1e-9)
    assert x[m.state_index("vy_m_s")] == pytest.approx(vy_expected, rel=1e-9)
    # the understeer gradient read from the steady state: delta = L r / V + K a_y
    ay = m.outputs(x, u)["lateral_acceleration_m_s2"]
    assert (steer - p.wheelbase_m * r_expected / speed) / ay == pytest.approx(K, rel=1e-9)


def test_linear_step_response_settles_to_the_closed_form(sedan_no_camber):
    p = sedan_no_camber
    m = vehicle.single_track(p, linear=True)
    x0, u0 = m.straight_running(20.0)
    _, u_ss = m.steady_cornering(20.0, 0.02)
    result = vehicle.simulate(m, x0, 6.0, lambda t, x: u_ss, rtol=1e-10, atol=1e-10)
    assert result.success
    cf, cr = m.cornering_stiffness_front_n_per_rad, m.cornering_stiffness_rear_n_per_rad
    speed = result.states["vx_m_s"][-1]          # the speed drifts a little in the transient
    r_expected, vy_expected, _ = closed_form(p, cf, cr, speed, 0.02)
    assert result.states["yaw_rate_rad_s"][-1] == pytest.approx(r_expected, rel=1e-5)
    assert result.states["vy_m_s"][-1] == pytest.approx(vy_expected, rel=1e-5)


@pytest.mark.parametrize("aligning_torque", [True, False])
def test_nonlinear_tends_to_linear_at_small_steer(sedan, aligning_torque):
    """The difference vanishes like steer^2. Resistances off: the drive force that holds the
    speed would otherwise lower the front side force (eq. 27, B(1 - beta Fx)) by about 0.5 %.
    The rigid car: with static toe the tyres run off zero slip, where their slope differs from
    the linear model's zero-slip stiffness by about 1e-3 (at first order; vehicle.
    understeer_budget.of_model takes the slopes where the tyres run)."""
    p = sedan.rigid().replace(drag_area_m2=0.0, rolling_resistance_coefficient=0.0)
    linear = vehicle.single_track(p, linear=True, aligning_torque=aligning_torque)
    nonlinear = vehicle.single_track(p, aligning_torque=aligning_torque)
    for steer in (0.002, 0.0005):
        xl, _ = linear.steady_cornering(25.0, steer)
        xn, _ = nonlinear.steady_cornering(25.0, steer)
        for name in ("yaw_rate_rad_s", "vy_m_s"):
            i = linear.state_index(name)
            assert abs(xn[i] / xl[i] - 1) < 300 * steer ** 2, name
    # and differs at large steer (the tyre saturates): the check above could fail
    xl, _ = linear.steady_cornering(25.0, 0.04)
    xn, _ = nonlinear.steady_cornering(25.0, 0.04)
    assert abs(xn[2] / xl[2] - 1) > 0.02


def test_pure_slip_inverse_gives_the_commanded_force_in_straight_running(sedan_no_camber):
    m = vehicle.single_track(sedan_no_camber)
    x0 = m.state_vector(vx_m_s=20.0)
    for force in (-6000.0, -500.0, 800.0, 3000.0):
        o = m.outputs(x0, m.control(0.0, force))
        delivered = o["tyre_force_x_front_n"] + o["tyre_force_x_rear_n"]
        assert delivered == pytest.approx(force, rel=1e-9)


def test_single_track_mirror_symmetry(sedan):
    m = vehicle.single_track(sedan)
    x0, u0 = m.straight_running(25.0)
    left = vehicle.simulate(m, x0, 2.0, step_steer(m, u0[1], 0.04), rtol=1e-9, atol=1e-9)
    right = vehicle.simulate(m, x0, 2.0, step_steer(m, u0[1], -0.04), rtol=1e-9, atol=1e-9)
    for name, sign in (("vx_m_s", 1), ("vy_m_s", -1), ("yaw_rate_rad_s", -1), ("x_m", 1),
                       ("y_m", -1), ("yaw_angle_rad", -1)):
        np.testing.assert_allclose(right.states[name], sign * left.states[name], rtol=1e-6,
                                   atol=1e-8)
    assert left.states["yaw_rate_rad_s"][-1] > 0 and left.outputs[
        "lateral_acceleration_m_s2"][-1] > 0      # ISO 8855: a left turn is positive


def test_smooth_positive_part_meets_max_in_value_slope_and_curvature():
    """max_w(x) of the command split: max(x, 0) for |x| >= w; C2 at x = +-w (one-sided slopes
    and curvatures by differences agree), convex and above max(x, 0) inside."""
    from tyre import backend
    from vehicle.model import smooth_positive_part

    w = 50.0
    f = lambda x: smooth_positive_part(np.asarray(x, float), w, backend.NUMPY)  # noqa: E731
    outside = np.array([-1e4, -w, -w - 1e-9, w, w + 1e-9, 3e3])
    np.testing.assert_array_equal(f(outside), np.maximum(outside, 0.0))
    h = 1e-3
    for edge in (-w, w):
        left = (f(edge) - f(edge - h)) / h, (f(edge) - 2 * f(edge - h) + f(edge - 2 * h)) / h ** 2
        right = (f(edge + h) - f(edge)) / h, (f(edge + 2 * h) - 2 * f(edge + h) + f(edge)) / h ** 2
        assert left[0] == pytest.approx(right[0], abs=1e-4)
        assert left[1] == pytest.approx(right[1], abs=1e-4)
    inside = np.linspace(-w, w, 201)
    assert np.all(f(inside) >= np.maximum(inside, 0.0) - 1e-12)
    assert np.all(np.diff(f(inside), 2) >= -1e-12)
    assert f(0.0) == pytest.approx(3.0 / 16.0 * w)


def test_smoothed_commands_change_the_model_only_near_the_kinks(sedan_no_camber):
    """command_blend_n = 50 N: the model's rhs equals the unsmoothed one's to round-off for
    |F| >= 50 N and the front axle's share of F is b F + (f - b) max_w(F) inside (continuous
    across F = 0); command_hold_from = 0.99: the same below 0.99 of the peak, and commands
    up to 1.05 peaks give pure-slip forces that keep growing with the command, below the tyre's
    own hold at 0.999 D (a flat spot)."""
    plain = vehicle.single_track(sedan_no_camber)
    smooth = plain.with_options(command_blend_n=50.0, command_hold_from=0.99)
    assert smooth.smooth_commands and not plain.smooth_commands
    x0 = plain.state_vector(vx_m_s=20.0, yaw_rate_rad_s=0.05, vy_m_s=0.1)
    for force in (-4000.0, -50.0, 50.0, 2500.0):
        u = plain.control(0.02, force)
        np.testing.assert_allclose(smooth.rhs(x0, u), plain.rhs(x0, u), rtol=1e-12, atol=1e-12)
    p = sedan_no_camber
    b, f = p.brake_front_fraction, p.drive_front_share
    for force in (-20.0, 0.0, 20.0):
        o = smooth.outputs(x0, smooth.control(0.02, force))
        t = force / 50.0
        blend = 50.0 * (0.5 * t + 0.1875 + t * t * (0.375 - 0.0625 * t * t))
        expected = b * force + (f - b) * blend
        assert 2 * o["longitudinal_force_command_fl_n"] == pytest.approx(expected, abs=1e-9)
    from tyre import backend
    t, load = p.tyre_rear, 3500.0
    peak = float(t.peak_longitudinal_force(load))
    ratios = np.array([0.95, 0.985, 1.0, 1.02, 1.05])
    kappa = smooth._slip_ratio(t, -ratios * peak, load, backend.NUMPY)
    delivered = -np.asarray(t.forces(kappa, 0.0 * kappa, load + 0.0 * kappa)[0]) / peak
    plain_kappa = t.slip_ratio_for_force(-ratios[:2] * peak, load)
    np.testing.assert_allclose(kappa[:2], plain_kappa, rtol=1e-12)     # below r0: unchanged
    assert np.all(np.diff(delivered) > 0) and delivered[-1] < 0.999


@pytest.mark.parametrize("options, match", [
    ({"command_blend_n": -1.0}, r"command_blend_n = -1.0 N; expected a finite value >= 0 N"),
    ({"command_blend_n": "50"}, r"command_blend_n = '50' N"),
    ({"command_hold_from": 1.0}, r"command_hold_from = 1.0; expected None or a fraction"),
    ({"command_hold_from": "0.99"}, r"command_hold_from = '0.99'"),
    ({"command_blending": 5.0}, r"no option 'command_blending'"),
])
def test_bad_command_smoothing_is_refused_naming_the_value(sedan_no_camber, options, match):
    with pytest.raises(vehicle.VehicleError, match=match):
        vehicle.single_track(sedan_no_camber).with_options(**options)
