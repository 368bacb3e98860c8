"""The chassis in the models (issue 12): each kinematic and compliance term against its hand
derivation on the linear single track, the model-based understeer budget against the closed
form, the single track's and the two-track's budgets against each other, the signs (ISO 8855),
the roll degree of freedom's steady state, the steering-wheel input and the shipped cars.

K below is always d(delta_H / i)/d(a_y) - L/u^2 at straight running [deg/g], read from
vehicle.steady_state by a central difference of +-A_Y (exact for the linear model)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import vehicle
from vehicle import steady_state
from vehicle import steering as st
from vehicle import suspension as sus
from vehicle import understeer_budget as ub
from vehicle.linearize import jacobians

DEG_PER_G = 180.0 / math.pi * vehicle.GRAVITY_M_S2
SPEED = 20.0
A_Y = 0.02


def understeer_gradient(model, speed=SPEED, a=A_Y):
    steer = [steady_state.solve(model, speed, "lateral_acceleration", s * a,
                                held_speed="forward").steer_angle_rad for s in (1, -1)]
    return ((steer[0] - steer[1]) / (2 * a) - model.params.wheelbase_m / speed ** 2) * DEG_PER_G


@pytest.fixture(scope="module")
def plain(sedan):
    """The sedan without static camber, toe and resistances, rigid: the hand derivations'
    car, to which each test adds one term."""
    return sedan.rigid().replace(static_camber_front_rad=0.0, static_camber_rear_rad=0.0,
                                 drag_area_m2=0.0, rolling_resistance_coefficient=0.0)


def with_chassis(p, front=None, rear=None, **changes):
    chassis = p.chassis
    if front:
        chassis = chassis.replace(front=dataclasses.replace(chassis.front, **front))
    if rear:
        chassis = chassis.replace(rear=dataclasses.replace(chassis.rear, **rear))
    return p.replace(chassis=chassis.replace(**changes))


def linear(p, **options):
    return vehicle.single_track(p, linear=True, aligning_torque=False, **options)


# ------------------------------------------------------------- 1. hand derivations

def test_lateral_force_compliance_steer_adds_c_m_l_over_L_per_axle(plain):
    """Without aligning torque the axle forces are Y_f = m b a_y / L, Y_r = m a a_y / L, so a
    compliance c [rad/N] adds c m b / L (front) and c m a / L (rear) to K."""
    p = plain
    m, a, b, L = p.mass_kg, p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m
    base = understeer_gradient(linear(p))
    for axle, lever, coefficient in (("front", b, 0.04), ("rear", a, 0.01)):
        changed = with_chassis(p, **{axle: dict(
            lateral_force_compliance_steer_deg_per_kn=coefficient)})
        c = coefficient * math.pi / 180.0 / 1000.0
        assert understeer_gradient(linear(changed)) - base == pytest.approx(
            c * m * lever / L * DEG_PER_G, rel=1e-8)


def test_roll_steer_adds_its_coefficients_times_the_roll_gradient(plain):
    """K gains (eps_f + eps_r) d(phi)/d(a_y), d(phi)/d(a_y) = m h' / (K_phi - m g h')."""
    p = with_chassis(plain, roll_stiffness_n_m_per_rad=90000.0)
    base = understeer_gradient(linear(p))
    changed = with_chassis(p, front=dict(roll_steer_deg_per_deg=0.10),
                           rear=dict(roll_steer_deg_per_deg=0.05))
    lever = sus.roll_lever_arm_m(p)
    gradient = p.mass_kg * lever / (90000.0 - p.mass_kg * p.gravity_m_s2 * lever)
    assert understeer_gradient(linear(changed)) - base == pytest.approx(
        0.15 * gradient * DEG_PER_G, rel=1e-8)


def test_roll_camber_adds_its_camber_thrust_over_the_cornering_stiffness(plain):
    """K gains G (kappa_f C_gamma,f / C_f - kappa_r C_gamma,r / C_r): understeer at the front,
    oversteer at the rear."""
    p = with_chassis(plain, roll_stiffness_n_m_per_rad=90000.0)
    base = understeer_gradient(linear(p))
    front, rear = sus.axle_tyre_stiffnesses(p)
    G = sus.roll_gradient_rad_per_m_s2(p, p.chassis)
    model = linear(p)
    for axle, tyre, stiffness, sign in (
            ("front", front, model.cornering_stiffness_front_n_per_rad, 1.0),
            ("rear", rear, model.cornering_stiffness_rear_n_per_rad, -1.0)):
        changed = with_chassis(p, **{axle: dict(roll_camber_deg_per_deg=0.8)})
        expected = sign * G * 0.8 * 2 * tyre.camber_stiffness_n_per_rad / stiffness
        delta = understeer_gradient(linear(changed)) - base
        assert delta == pytest.approx(expected * DEG_PER_G, rel=1e-8)
        assert (delta > 0) == (axle == "front")


def test_steering_compliance_with_trail_adds_t_m_b_over_L_k(plain):
    """Without aligning torque the kingpin moment is -t_m Y_f: the road wheels lose
    t_m m b a_y / (L k_s) of the steering-wheel angle over the ratio."""
    p = plain.replace(steering=st.Steering(15.0, 57300.0, 0.02, 0.01))
    base = understeer_gradient(linear(plain))
    assert understeer_gradient(linear(p)) - base == pytest.approx(
        0.02 * p.mass_kg * p.cg_to_rear_axle_m / (p.wheelbase_m * 57300.0) * DEG_PER_G,
        rel=1e-8)


# ------------------------------------------------------------- 2. the budget sums to K

@pytest.mark.parametrize("name", ["midsize_sedan", "suv"])
@pytest.mark.parametrize("chassis", ["compliant", "rigid"])
def test_the_linear_model_is_the_closed_form_term_by_term(name, chassis):
    """The linear single track (lateral load transfer on, aligning torque on) has the closed
    form's K to rounding, and its model-based budget has the closed form's terms (other 0)."""
    p = vehicle.load(name)
    p = p.rigid() if chassis == "rigid" else p
    model = vehicle.single_track(p, linear=True, aligning_torque=True)
    front, rear = model.tyre_stiffnesses
    closed = ub.linear_understeer_budget(p, p.chassis, front, rear, p.steering)
    assert understeer_gradient(model) == pytest.approx(closed.understeer_gradient_deg_per_g,
                                                       rel=1e-9, abs=1e-12)
    budget = ub.of_model(model, SPEED)
    for term, value in closed.terms().items():
        assert budget.terms()[term] == pytest.approx(value, rel=1e-9, abs=1e-12), term
    assert abs(budget.other_deg_per_g) < 1e-10
    assert budget.roll_gradient_deg_per_g == pytest.approx(closed.roll_gradient_deg_per_g,
                                                           rel=1e-12)


@pytest.mark.parametrize("build", [vehicle.single_track, vehicle.two_track])
def test_the_model_budget_sums_to_the_models_understeer_gradient(sedan, build):
    model = build(sedan)
    budget = ub.of_model(model, SPEED)
    total = sum(budget.terms().values()) + budget.other_deg_per_g
    assert budget.understeer_gradient_deg_per_g == pytest.approx(total, rel=1e-14)
    assert total == pytest.approx(understeer_gradient(model), rel=2e-5)
    metrics = budget.metrics()
    assert sum(v for k, v in metrics.items() if k.startswith("understeer_budget.")) == \
        pytest.approx(total, rel=1e-12)


def test_the_nonlinear_single_track_is_the_closed_form_without_static_slip(sedan):
    """Without static toe and camber the tyres run at zero slip in straight running, where the
    closed form linearises them: the nonlinear single track's K (lateral load transfer,
    every compliance, the steering) equals it to 2e-3 deg/g, and nothing is left in other."""
    p = with_chassis(sedan.replace(static_camber_front_rad=0.0, static_camber_rear_rad=0.0,
                                   drag_area_m2=0.0, rolling_resistance_coefficient=0.0),
                     front=dict(static_toe_rad=0.0), rear=dict(static_toe_rad=0.0))
    model = vehicle.single_track(p)
    closed = ub.linear_understeer_budget(p, p.chassis, steering=p.steering)
    assert understeer_gradient(model) == pytest.approx(closed.understeer_gradient_deg_per_g,
                                                       abs=2e-3)
    budget = ub.of_model(model, SPEED)
    assert abs(budget.other_deg_per_g) < 1e-3
    for term, value in closed.terms().items():
        assert budget.terms()[term] == pytest.approx(value, abs=2e-3), term


def test_the_two_track_reduces_to_the_single_track_with_the_same_terms(sedan):
    """Parallel steer, no static toe or camber (so no static forces turned at the track
    offsets), no resistances: the two-track's budget is the single track's term by term."""
    p = with_chassis(sedan.replace(static_camber_front_rad=0.0, static_camber_rear_rad=0.0,
                                   drag_area_m2=0.0, rolling_resistance_coefficient=0.0,
                                   ackermann_factor=0.0),
                     front=dict(static_toe_rad=0.0), rear=dict(static_toe_rad=0.0))
    single = ub.of_model(vehicle.single_track(p), SPEED)
    double = ub.of_model(vehicle.two_track(p), SPEED)
    for term, value in single.terms().items():
        assert double.terms()[term] == pytest.approx(value, abs=1e-3), term
    assert double.understeer_gradient_deg_per_g == pytest.approx(
        single.understeer_gradient_deg_per_g, abs=2e-3)


# ------------------------------------------------------------- 3. signs (ISO 8855)

@pytest.mark.parametrize("axle", ["front", "rear"])
def test_an_axle_steering_out_of_the_turn_understeers_at_the_front_only(sedan, axle):
    """Positive coefficients understeer at both axles: the front steers out of the turn, the
    rear into it (the roll steer outputs' signs in a left turn). A rear axle that steers out
    of the turn (a negative coefficient) oversteers."""
    model = vehicle.two_track(sedan)
    state = steady_state.solve(model, SPEED, "lateral_acceleration", 3.0)
    corner = "fl" if axle == "front" else "rl"
    roll_steer = state.outputs[f"roll_steer_{corner}_rad"]
    assert state.outputs["roll_angle_rad"] > 0.0           # the body rolls out of the turn
    assert (roll_steer < 0.0) == (axle == "front")          # front: right, out of the turn
    base = understeer_gradient(model)
    for coefficient, understeers in ((0.25, True), (-0.25, False)):
        changed = with_chassis(sedan, **{axle: dict(roll_steer_deg_per_deg=coefficient)})
        assert (understeer_gradient(vehicle.two_track(changed)) > base) == understeers


# ------------------------------------------------------------- 4. roll and steering wheel

@pytest.mark.parametrize("build", [vehicle.single_track, vehicle.two_track])
def test_the_roll_degree_of_freedom_has_the_quasi_static_steady_state(sedan, build):
    quasi = build(sedan, load_transfer_iterations=6)
    dynamic = build(sedan, roll="dynamic", load_transfer_iterations=6)
    assert dynamic.state_names[-5:-3] == ("roll_angle_rad", "roll_rate_rad_s")
    a = steady_state.solve(quasi, SPEED, "lateral_acceleration", 5.0)
    b = steady_state.solve(dynamic, SPEED, "lateral_acceleration", 5.0)
    assert b.steer_angle_rad == pytest.approx(a.steer_angle_rad, rel=1e-8)
    assert b.x[dynamic.states.roll_angle_rad] == pytest.approx(a.outputs["roll_angle_rad"],
                                                               rel=1e-8)
    assert b.outputs["wheel_load_fr_n"] == pytest.approx(a.outputs["wheel_load_fr_n"], rel=1e-9)
    assert b.x[dynamic.states.roll_rate_rad_s] == pytest.approx(0.0, abs=1e-12)
    # the linear model exactly
    lin_a = steady_state.solve(vehicle.single_track(sedan, linear=True), SPEED, "steer", 0.02)
    lin_b = steady_state.solve(vehicle.single_track(sedan, linear=True, roll="dynamic"), SPEED,
                               "steer", 0.02)
    assert lin_b.outputs["yaw_rate_rad_s"] == pytest.approx(lin_a.outputs["yaw_rate_rad_s"],
                                                            rel=1e-12)


def test_the_roll_mode_is_damped_and_between_its_limits(sedan):
    """The roll degree of freedom's mode in straight running: the sedan's file derives its
    damper for zeta 0.4 at sqrt((K_phi - m g h') / I) = 1.63 Hz (I about the roll axis, the
    axis held); with the body free to move sideways the inertia is I - m h'^2 (2.1 Hz), and
    the tyres, which resist that motion, add damping."""
    model = vehicle.two_track(sedan, roll="dynamic")
    x0, u0 = model.straight_running(SPEED)
    A, _ = jacobians(model, x0, u0)
    index = list(model.states.indices(*model.dynamic_state_names))
    poles = np.linalg.eigvals(A[np.ix_(index, index)])
    roll = [s for s in poles if s.imag > 0 and 5.0 < abs(s) < 20.0]
    assert roll, poles
    frequency = abs(roll[0]) / (2 * math.pi)
    damping = -roll[0].real / abs(roll[0])
    assert 1.6 < frequency < 2.4 and 0.4 < damping < 0.95


def test_a_rigid_chassis_refuses_the_roll_degree_of_freedom(sedan):
    with pytest.raises(vehicle.VehicleError, match="roll_stiffness_n_m_per_rad"):
        vehicle.two_track(sedan.rigid(), roll="dynamic")
    with pytest.raises(vehicle.VehicleError, match="roll_inertia"):
        vehicle.single_track(with_chassis(sedan, roll_inertia_kg_m2=10.0), roll="dynamic")
    with pytest.raises(vehicle.VehicleError, match="quasi_static"):
        vehicle.single_track(sedan, roll="yes")


@pytest.mark.parametrize("build", [vehicle.single_track, vehicle.two_track])
def test_the_steering_wheel_input_is_the_steer_over_the_ratio(sedan, build):
    model = build(sedan)
    ratio = sedan.steering.ratio
    np.testing.assert_array_equal(model.control_steering_wheel(0.45, 300.0),
                                  model.control(0.45 / ratio, 300.0))
    x, u = model.steady_cornering(SPEED, 0.02)
    o = model.outputs(x, u)
    assert o["steering_wheel_angle_rad"] == pytest.approx(ratio * 0.02, rel=1e-12)
    # the compliance steer of an understeering car: the road wheels turn less than the rack
    assert 0.0 < o["road_wheel_angle_front_rad"] < 0.02
    assert o["steering_compliance_steer_rad"] < 0.0 and o["kingpin_moment_n_m"] < 0.0
    assert o["compliance_steer_residual_rad"] < 1e-7


# ------------------------------------------------------------- 5. the shipped cars

def test_the_shipped_cars_understeer_like_production_cars():
    """ISO 4138 targets of issue 12: the sedan 2-4.5 deg/g, characteristic speed 18-28 m/s; the
    SUV clearly more understeering; both roll at 3-7 deg/g (the closed form, which the models
    match within a few hundredths: tests above)."""
    sedan, suv = vehicle.load("midsize_sedan"), vehicle.load("suv")
    b_sedan = ub.linear_understeer_budget(sedan, sedan.chassis, steering=sedan.steering)
    b_suv = ub.linear_understeer_budget(suv, suv.chassis, steering=suv.steering)
    assert 2.0 <= b_sedan.understeer_gradient_deg_per_g <= 4.5
    assert 18.0 <= b_sedan.characteristic_speed_m_s <= 28.0
    assert b_suv.understeer_gradient_deg_per_g > 1.2 * b_sedan.understeer_gradient_deg_per_g
    for b in (b_sedan, b_suv):
        assert 3.0 <= b.roll_gradient_deg_per_g <= 7.0
        assert 0.6 < (b.understeer_gradient_deg_per_g - b.tyre_cornering_compliance_deg_per_g
                      - b.lateral_load_transfer_deg_per_g - b.aligning_torque_deg_per_g) / \
            b.understeer_gradient_deg_per_g                       # the chassis dominates
    # the rigid variant is the planar rigid body: only tyre, load transfer and aligning torque
    rigid = sedan.rigid()
    b = ub.linear_understeer_budget(rigid, rigid.chassis, steering=rigid.steering)
    assert b.roll_gradient_deg_per_g == 0.0 and b.steering_compliance_deg_per_g == 0.0
    assert b.understeer_gradient_deg_per_g < 1.0
