"""Driveline (vehicle.driveline through vehicle.controls): the open differential's equal
torques, the locked one's equal wheel speeds (in solve_ivp and in the batch integrator through
closed_loop), the torque-bias ratio, the engine drag on lift-off, the AWD split, the backends."""

import casadi
import numpy as np
import pytest

import vehicle
from vehicle import controls as vc
from vehicle import driveline as vd
from tyre import backend as bk

SPEED = 20.0
STEER = 0.04                    # a 3.4 m/s^2 turn at 20 m/s with the open differential


@pytest.fixture(scope="module")
def model(sedan):
    return vehicle.two_track(sedan)


def turning_under_power(model, differential, duration=3.0):
    x0, u0 = model.straight_running(SPEED)
    force = float(model.longitudinal_command(u0)) + 300.0
    controls = vc.chassis(model, brakes="fixed", driveline=differential)
    command = vc.DriverCommand(steer_angle_rad=STEER, longitudinal_force_n=force)
    result = vehicle.simulate(model, x0, duration, controls.controller(command))
    assert result.success
    return result, controls, command, x0


def front_difference(states):
    return states["wheel_speed_fl_rad_s"] - states["wheel_speed_fr_rad_s"]


def test_open_differential_splits_torque_equally(model):
    result, controls, command, _ = turning_under_power(model, "open")
    left, right = result.inputs["drive_torque_fl_n_m"], result.inputs["drive_torque_fr_n_m"]
    np.testing.assert_array_equal(left, right)
    # the wheels roll at nearly their path speeds, t_f r / R apart (measured 0.86 of it: the
    # lighter inner wheel slips more under the same torque)
    late = result.t > 1.0
    kinematic = model.params.track_front_m * result.states["yaw_rate_rad_s"][late] / \
        model.params.wheel_radius_m
    assert np.all(np.abs(front_difference(result.states)[late]) > 0.75 * np.abs(kinematic))
    R = model.params.wheel_radius_m
    np.testing.assert_allclose(left + right, command.longitudinal_force_n * R, rtol=1e-12)
    np.testing.assert_array_equal(result.inputs["drive_torque_rl_n_m"], 0.0)   # front drive


def test_locked_differential_enforces_equal_wheel_speeds(model):
    """The inner and outer front wheels of a 3.4 m/s^2 turn differ by 0.72 rad/s through the
    open differential; the locked one (c = 5000 N m s/rad) leaves below 5 % of that (as the
    coupling's d/(d + 2c) predicts with d = R^2 C_kappa / V ~ 390)."""
    open_run, *_ = turning_under_power(model, "open")
    locked_run, controls, command, x0 = turning_under_power(model, "locked")
    late = locked_run.t > 1.0
    free = np.abs(front_difference(open_run.states)[late]).min()
    locked = np.abs(front_difference(locked_run.states)[late]).max()
    assert locked < 0.05 * free and locked < 0.05
    # the torque goes to the slower (inner) wheel
    assert np.all(locked_run.inputs["drive_torque_fl_n_m"][late]
                  > locked_run.inputs["drive_torque_fr_n_m"][late])
    # the batch integrator at 20 ms with the controller inside the ODE (its coupling implicit)
    loop = vc.closed_loop(controls)
    batch = vehicle.simulate_batch(loop, x0[:, None], 3.0, 0.02, command.vector())
    assert batch.success
    assert front_difference(batch.states)[-1, 0] == pytest.approx(
        front_difference(locked_run.states)[-1], rel=1e-3)


def test_limited_slip_bias_ratio(sedan):
    line = vd.driveline_parameters(sedan, "limited_slip", torque_bias_ratio=2.5)
    total = 800.0
    for difference in (10.0, -10.0):      # 20 widths: tanh = 1 - 1e-17
        omegas = (60.0 + difference, 60.0, 60.0, 60.0)
        fl, fr, rl, rr = vd.wheel_drive_torques(total, omegas, line, bk.MATH)
        slow, fast = (fr, fl) if difference > 0 else (fl, fr)
        assert slow / fast == pytest.approx(2.5, rel=1e-12)
        assert fl + fr == pytest.approx(total)
        assert rl == rr == 0.0
    fl, fr, *_ = vd.wheel_drive_torques(total, (60.0,) * 4, line, bk.MATH)
    assert fl == fr == 0.5 * total                       # no speed difference, no bias


def test_limited_slip_in_a_turn_stays_within_its_bias_ratio(model):
    result, controls, *_ = turning_under_power(model, "limited_slip")
    inner, outer = result.inputs["drive_torque_fl_n_m"], result.inputs["drive_torque_fr_n_m"]
    ratio = inner[result.t > 1.0] / outer[result.t > 1.0]
    assert np.all(ratio > 1.5) and np.all(ratio <= controls.driveline.torque_bias_ratio)


def test_engine_drag_on_lift_off(model):
    """Released throttle at 20 m/s: the extra deceleration over coasting is the drag torque at
    the wheels over the effective mass, T_d0 / (R (m + 4 I_w / R^2)), within 5 %; no drag at
    rest."""
    p = model.params
    x0, _ = model.straight_running(SPEED)
    controls = vc.chassis(model, brakes="fixed")
    decelerations = []
    for lift in (1.0, 0.0):
        r = vehicle.simulate(model, x0, 1.0, controls.controller(vc.DriverCommand(
            lift_off=lift)))
        assert r.success
        decelerations.append(-r.outputs["longitudinal_acceleration_m_s2"][-1])
    R = p.wheel_radius_m
    expected = controls.driveline.engine_drag_torque_n_m / (
        R * (p.mass_kg + 4 * p.wheel_inertia_kg_m2 / R ** 2))           # 0.324 m/s^2
    assert decelerations[0] - decelerations[1] == pytest.approx(expected, rel=0.05)
    assert vd.engine_drag_torque(0.0, controls.driveline, bk.MATH) == 0.0
    rest = model.kinematic_state(0.0)
    u = controls(rest, vc.DriverCommand(lift_off=1.0))
    assert np.all(u[list(model.inputs.indices(*vc.DRIVE_TORQUE_INPUTS))] == 0.0)


def test_awd_split_of_the_suv():
    suv = vehicle.load("suv")
    m = vehicle.two_track(suv)
    controls = vc.chassis(m, brakes="fixed")
    x0, _ = m.straight_running(SPEED)
    u = controls(x0, vc.DriverCommand(drive_torque_n_m=1000.0))
    torques = dict(zip(m.input_names, u))
    front = torques["drive_torque_fl_n_m"] + torques["drive_torque_fr_n_m"]
    rear = torques["drive_torque_rl_n_m"] + torques["drive_torque_rr_n_m"]
    assert front == pytest.approx(400.0) and rear == pytest.approx(600.0)   # 40:60
    assert suv.drive_front_share == 0.40
    np.testing.assert_allclose(u, m.control(0.0, 1000.0 / suv.wheel_radius_m), rtol=1e-12)


@pytest.mark.parametrize("differential", vd.DIFFERENTIALS)
def test_math_numpy_and_casadi_give_the_same_drive_torques(differential):
    suv = vehicle.load("suv")
    m = vehicle.two_track(suv)
    controls = vc.chassis(m, brakes="abs", driveline=differential)
    x, _ = m.straight_running(15.0)
    x = x.copy()
    for name, factor in zip(vc.WHEEL_SPEED_STATES, (1.02, 1.08, 0.99, 1.03)):
        x[m.states.index(name)] *= factor
    command = vc.DriverCommand(drive_torque_n_m=900.0, lift_off=0.5, steer_angle_rad=0.05)
    u_math = controls(x, command)
    u_numpy = controls(np.stack([x, x], axis=1), command)[:, 0]
    xs = casadi.SX.sym("x", m.n_states)
    u_casadi = np.array(casadi.Function("u", [xs], [controls(xs, command)])(x)).ravel()
    np.testing.assert_allclose(u_numpy, u_math, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(u_casadi, u_math, rtol=1e-12, atol=1e-9)
