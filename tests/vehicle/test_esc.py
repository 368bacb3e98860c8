"""ESC (vehicle.esc through vehicle.controls): the reference against the linear single-track,
the sign and mirror symmetry of the yaw moment on the real two-track, the deadband, the wheel it
brakes, the backends, and sine with dwell with and without it."""

import math

import casadi
import numpy as np
import pytest

import vehicle
from vehicle import controls as vc
from vehicle import esc as ve
from tyre import backend as bk

SPEED = 22.0


@pytest.fixture(scope="module")
def model(sedan):
    return vehicle.two_track(sedan)


@pytest.fixture(scope="module")
def with_esc(model):
    return vc.chassis(model, brakes="abs", esc=True)


@pytest.fixture(scope="module")
def without_esc(model):
    return vc.chassis(model, brakes="abs", esc=False)


def test_reference_is_the_linear_single_track_with_the_cars_understeer_gradient(sedan, model):
    """K is the car's as built (chassis, steering, aligning torque): the closed form of the
    budget, within 2 % of the two-track model's own steady state; on the rigid flat car the
    textbook m/L (b/C_f - a/C_r), the linear single-track's steady state exactly."""
    from vehicle import understeer_budget as ub
    esc = ve.esc_parameters(sedan)
    p = sedan
    budget = ub.linear_understeer_budget(p, p.chassis, steering=p.steering)
    assert esc.understeer_gradient_s2_per_m == pytest.approx(
        math.radians(budget.understeer_gradient_deg_per_g) / p.gravity_m_s2, rel=1e-12)
    for steer in (0.005, 0.01):
        state = vehicle.steady_state.solve(model, SPEED, "steer", steer)
        assert ve.reference_yaw_rate(SPEED, steer, p, esc, bk.MATH) == pytest.approx(
            state.outputs["yaw_rate_rad_s"], rel=0.02)
    flat = p.rigid().replace(static_camber_front_rad=0.0, static_camber_rear_rad=0.0)
    linear = vehicle.single_track(flat, linear=True)
    esc_flat = ve.esc_parameters(flat)
    textbook = flat.mass_kg / flat.wheelbase_m * (
        flat.cg_to_rear_axle_m / linear.cornering_stiffness_front_n_per_rad
        - flat.cg_to_front_axle_m / linear.cornering_stiffness_rear_n_per_rad)
    # the aligning torque's share on top (0.81 -> 0.94 deg/g), the chassis' far more
    assert textbook < esc_flat.understeer_gradient_s2_per_m < 1.3 * textbook
    assert esc.understeer_gradient_s2_per_m > 2.0 * esc_flat.understeer_gradient_s2_per_m
    bound = esc.friction_coefficient * p.gravity_m_s2 / SPEED
    assert ve.reference_yaw_rate(SPEED, 0.2, p, esc, bk.MATH) == pytest.approx(bound)
    assert ve.reference_yaw_rate(SPEED, -0.2, p, esc, bk.MATH) == pytest.approx(-bound)


def settled_yaw_acceleration(model, x, controls, command):
    """dr/dt [rad/s^2] of the two-track at state x under the controls once the wheels have
    settled (every wheel speed solved for d(omega)/dt = 0 with the controller in the loop, ABS
    included; the body states held): the brake torques then act through the tyres' forces
    (combined slip, moment arms, steer)."""
    from scipy import optimize
    s = model.states
    wheels = list(s.indices(*vc.WHEEL_SPEED_STATES))

    def residual(omegas):
        z = x.copy()
        z[wheels] = omegas
        return model.rhs(z, controls(z, command))[wheels]

    solution = optimize.root(residual, x[wheels], method="hybr", options={"xtol": 1e-13})
    assert np.max(np.abs(residual(solution.x))) < 1e-6
    z = x.copy()
    z[wheels] = solution.x
    return model.rhs(z, controls(z, command))[s.yaw_rate_rad_s]


def esc_yaw_moment(model, with_esc, without_esc, x, command):
    """Iz times the change of the settled yaw acceleration that ESC's brake torques cause."""
    on = settled_yaw_acceleration(model, x, with_esc, command)
    off = settled_yaw_acceleration(model, x, without_esc, command)
    return model.params.yaw_inertia_kg_m2 * (on - off)


@pytest.mark.parametrize("direction", [1.0, -1.0])
@pytest.mark.parametrize("case", ["oversteer", "understeer"])
def test_yaw_moment_opposes_the_yaw_rate_error_mirror_symmetric(model, with_esc, without_esc,
                                                                direction, case):
    p = model.params
    steer = 0.045                       # steering-wheel angle / ratio (the car understeers)
    esc = with_esc.esc
    r_ref = ve.reference_yaw_rate(SPEED, steer, p, esc, bk.MATH)      # 0.197 rad/s
    assert 0.15 < r_ref < 0.25          # the understeer case keeps yawing the same way
    yaw_rate = r_ref + (0.15 if case == "oversteer" else -0.15)
    moments, torques = [], []
    for sign in (direction, -direction):                            # the mirror image
        x = model.kinematic_state(SPEED, sign * yaw_rate)
        command = vc.DriverCommand(steer_angle_rad=sign * steer)
        moments.append(esc_yaw_moment(model, with_esc, without_esc, x, command))
        signal = with_esc.signals(x, command)
        torques.append([signal[f"esc_brake_torque_{c}_n_m"] for c in vc.CORNERS])
    error = direction * (r_ref - yaw_rate)
    assert np.sign(moments[0]) == np.sign(error)
    assert abs(moments[0]) > 0.5 * esc.gain_n_m_s_per_rad * (0.15 - esc.deadband_rad_s
                                                              - 0.15 * abs(r_ref))
    assert moments[1] == pytest.approx(-moments[0], rel=1e-9)
    np.testing.assert_allclose(torques[1], np.array(torques[0])[[1, 0, 3, 2]], rtol=1e-12)
    # the braked wheel: oversteer the front outer, understeer the rear inner
    left_turn = direction > 0
    wanted = {("oversteer", True): "fr", ("oversteer", False): "fl",
              ("understeer", True): "rl", ("understeer", False): "rr"}[(case, left_turn)]
    braked = vc.CORNERS[int(np.argmax(torques[0]))]
    assert braked == wanted
    assert max(torques[0]) > 0.99 * sum(torques[0])


def test_no_moment_inside_the_deadband(model, with_esc):
    steer = 0.02
    esc = with_esc.esc
    r_ref = ve.reference_yaw_rate(SPEED, steer, model.params, esc, bk.MATH)
    band = max(esc.deadband_rad_s, esc.deadband_fraction * abs(r_ref))
    for offset in (-0.95 * band, 0.95 * band):
        x = model.kinematic_state(SPEED, r_ref + offset)
        signal = with_esc.signals(x, vc.DriverCommand(steer_angle_rad=steer))
        assert signal["esc_yaw_moment_demand_n_m"] == 0.0


def test_never_a_negative_brake_torque_and_the_backends_agree(model, with_esc):
    rng = np.random.default_rng(13)
    count = 400
    x = model.kinematic_state(rng.uniform(0.0, 40.0, count), rng.uniform(-1.0, 1.0, count))
    s = model.states
    x[s.vy_m_s] = rng.uniform(-3.0, 3.0, count)
    for name in vc.WHEEL_SPEED_STATES:
        x[s.index(name)] *= rng.uniform(0.0, 1.2, count)
    command = vc.DriverCommand(steer_angle_rad=rng.uniform(-0.4, 0.4, count),
                               deceleration_m_s2=rng.uniform(0.0, 10.0, count))
    u = with_esc(x, command)
    brakes = u[list(model.inputs.indices(*vc.BRAKE_TORQUE_INPUTS))]
    assert np.all(brakes >= 0.0)
    signal = with_esc.signals(x, command)
    assert all(np.all(signal[f"esc_brake_torque_{c}_n_m"] >= 0.0) for c in vc.CORNERS)
    xs = casadi.SX.sym("x", model.n_states)
    symbolic = casadi.Function("u", [xs], [with_esc(xs, vc.DriverCommand(
        steer_angle_rad=0.1, deceleration_m_s2=3.0))])
    for k in range(5):
        one = vc.DriverCommand(steer_angle_rad=0.1, deceleration_m_s2=3.0)
        u_math = with_esc(x[:, k], one)
        np.testing.assert_allclose(np.array(symbolic(x[:, k])).ravel(), u_math, rtol=1e-12,
                                   atol=1e-9)
        np.testing.assert_allclose(with_esc(x[:, k:k + 1], one)[:, 0], u_math, rtol=1e-12,
                                   atol=1e-9)


def sine_with_dwell(model, controls, amplitude, start=0.5):
    """FMVSS 126 steer (0.7 Hz, 500 ms dwell at the second peak), throttle released; returns
    (yaw-rate ratios at COS + 1.0 and 1.75 s, lateral displacement at BOS + 1.07 s)."""
    quarter, omega = 1.0 / (4 * 0.7), 2 * math.pi * 0.7

    def steer(t):
        tau = t - start
        if tau <= 0.0:
            return 0.0
        if tau <= 3 * quarter:
            return amplitude * math.sin(omega * tau)
        if tau <= 3 * quarter + 0.5:
            return -amplitude
        if tau <= 4 * quarter + 0.5:
            return amplitude * math.sin(omega * (tau - 0.5))
        return 0.0

    completion = start + 4 * quarter + 0.5
    x0, _ = model.straight_running(80 / 3.6)
    r = vehicle.simulate(model, x0, completion + 1.8, controls.controller(
        lambda t: vc.DriverCommand(steer_angle_rad=steer(t), lift_off=1.0)),
        output_dt=0.005, max_step=0.005)
    assert r.success
    t, yaw = r.t, r.states["yaw_rate_rad_s"]
    peak = np.min(yaw[(t > start + 2 * quarter) & (t < completion + 0.3)])
    ratios = [np.interp(completion + d, t, yaw) / peak for d in (1.0, 1.75)]
    return ratios, np.interp(start + 1.07, t, r.states["y_m"])


def test_sine_with_dwell_spins_without_esc_and_passes_with_it(model, with_esc, without_esc):
    from vehicle import steady_state
    state = steady_state.solve(model, 80 / 3.6, "lateral_acceleration",
                               0.3 * vehicle.GRAVITY_M_S2)
    amplitude = 6.5 * state.steer_angle_rad
    ratios_off, _ = sine_with_dwell(model, without_esc, amplitude)
    ratios_on, displacement = sine_with_dwell(model, with_esc, amplitude)
    assert ratios_off[0] > 0.35                       # measured 1.02: it spins
    assert ratios_on[0] < 0.35 and ratios_on[1] < 0.20     # measured 0.00, 0.00
    assert displacement > 1.83                        # measured 2.95 m
