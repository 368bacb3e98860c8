"""The low-speed treatment: braking to standstill (locked or not), pulling away, a spin-out.

Each case integrates to the end without failure or NaN, and comes to rest without creep."""

import numpy as np
import pytest

import vehicle

CORNERS = ("fl", "fr", "rl", "rr")


@pytest.fixture(scope="module")
def model(sedan):
    return vehicle.two_track(sedan)


@pytest.fixture(scope="module")
def rigid_model(sedan):
    """The rigid car: no static toe, so that its wheels' static camber forces cancel exactly."""
    return vehicle.two_track(sedan.rigid())


def _no_creep(result, seconds=1.0):
    """Position change over the last `seconds` of a result that should be at rest, m."""
    t = result.t
    late = t >= t[-1] - seconds
    return max(np.ptp(result.states["x_m"][late]), np.ptp(result.states["y_m"][late]))


@pytest.mark.parametrize("force, locked", [(-30000.0, True), (-6000.0, False)])
def test_braking_to_standstill(rigid_model, force, locked):
    model = rigid_model
    x0, _ = model.straight_running(20.0)
    u = model.control(0.0, force)
    result = vehicle.simulate(model, x0, 7.0, lambda t, x: u, rtol=1e-6, atol=1e-6)
    assert result.success, result.message
    assert all(np.all(np.isfinite(v)) for v in result.states.values())
    slips = np.array([result.outputs[f"slip_ratio_{c}"] for c in CORNERS])
    assert (np.min(slips) < -0.9) == locked        # locked wheels slide at kappa -> -1
    assert abs(result.states["vx_m_s"][-1]) < 1e-6
    assert np.min(result.states["vx_m_s"]) > -1e-3  # no reversing
    assert _no_creep(result) < 1e-6
    for c in CORNERS:                               # the brake holds the wheels
        assert abs(result.states[f"wheel_speed_{c}_rad_s"][-1]) < 1e-4
    # stopping distance between the ideal (full friction) and half of it
    distance = result.states["x_m"][-1]
    decel = min(-force, 1.1 * model.params.mass_kg * vehicle.GRAVITY_M_S2) / model.params.mass_kg
    assert 0.9 * 20.0 ** 2 / (2 * decel) < distance < 2.2 * 20.0 ** 2 / (2 * decel)


def test_toe_with_camber_creeps_against_held_brakes_as_the_regularised_friction_allows(model):
    """With static toe the wheels' static camber forces (equal and opposite, +-F_gamma) are
    turned by +-toe: a net longitudinal force 2 F_gamma sin(toe) per axle even at rest (the
    steady-state tyre's camber force does not fade at standstill). The regularised brake
    (vehicle.two_track) holds it with a creep of order omega_b F R^2 / (sum of brake torques)
    (the tyres' low-speed slip adds to it): micrometres per second, steady."""
    p = model.params
    x0, _ = model.straight_running(20.0)
    u = model.control(0.0, -6000.0)
    result = vehicle.simulate(model, x0, 7.0, lambda t, x: u, rtol=1e-6, atol=1e-6)
    assert result.success
    o = model.outputs(result.final_state(), u)
    push = sum(o[f"tyre_force_x_{c}_n"] * np.cos(o[f"wheel_steer_angle_{c}_rad"])
               - o[f"tyre_force_y_{c}_n"] * np.sin(o[f"wheel_steer_angle_{c}_rad"])
               for c in CORNERS) - o["tyre_force_x_front_n"] - o["tyre_force_x_rear_n"]
    assert 0.1 < abs(push) < 2.0                           # N: the toe'd camber forces
    brake = sum(u[model.input_index(f"brake_torque_{c}_n_m")] for c in CORNERS)
    creep = model.brake_hold_speed_rad_s * abs(push) * p.wheel_radius_m ** 2 / brake
    final = abs(result.states["vx_m_s"][-1])
    assert 0.5 * creep < final < 2.0 * creep and final < 1e-5
    assert np.ptp(result.states["vx_m_s"][result.t > 6.0]) < 0.01 * final   # steady


def test_standstill_with_brakes_held_against_drive(model):
    x = model.state_vector()                               # at rest
    u = model.control(0.0, 0.0)
    brake = [model.input_index(f"brake_torque_{c}_n_m") for c in CORNERS]
    drive = [model.input_index(f"drive_torque_{c}_n_m") for c in ("fl", "fr")]
    u[brake] = 800.0
    u[drive] = 300.0                                       # less than the brake can hold
    result = vehicle.simulate(model, x, 3.0, lambda t, x: u, rtol=1e-8, atol=1e-9)
    assert result.success
    # the residual creep of the regularised friction: omega_b T_d / sqrt(T_b^2 - T_d^2) R
    wb = model.brake_hold_speed_rad_s
    bound = wb * 300.0 / np.sqrt(800.0 ** 2 - 300.0 ** 2) * model.params.wheel_radius_m
    assert np.max(np.abs(result.states["vx_m_s"])) <= 1.01 * bound
    assert bound < 0.01


@pytest.mark.parametrize("relaxation", ["off", "on"])
def test_pulling_away_from_rest(sedan, relaxation):
    """Also with the transient tyre (vehicle.relaxation: its low-speed weight at rest)."""
    model = vehicle.two_track(sedan, relaxation=relaxation)
    x = model.state_vector()
    u = model.control(0.0, 3000.0)
    result = vehicle.simulate(model, x, 4.0, lambda t, x: u, rtol=1e-6, atol=1e-6)
    assert result.success
    vx = result.states["vx_m_s"]
    assert np.all(np.diff(vx) >= -1e-9)
    # accelerating with the command less the resistances, within the slip's loss
    assert vx[-1] == pytest.approx(3000.0 / model.params.mass_kg * 4.0, rel=0.1)
    assert np.max(np.abs(result.states["yaw_rate_rad_s"])) < 1e-9


def _spin_controller(model):
    rear = [model.input_index(f"brake_torque_{c}_n_m") for c in ("rl", "rr")]

    def controller(t, x):
        u = np.array(model.control(0.15 if t > 0.2 else 0.0, 0.0), dtype=float)
        if np.ndim(u) == 1 and t > 0.2:
            u[rear] = 1500.0                               # handbrake while steering
        return u
    return controller


def test_spin_out_integrates_to_rest(model):
    x0, _ = model.straight_running(25.0)
    result = vehicle.simulate(model, x0, 7.0, _spin_controller(model), rtol=1e-6, atol=1e-6)
    assert result.success, result.message
    psi = result.states["yaw_angle_rad"]
    assert np.max(np.abs(psi)) > np.pi / 2                 # yaw past 90 deg
    beta = result.outputs["sideslip_angle_rad"]
    assert np.max(np.abs(beta)) > np.pi / 2                # sliding sideways and backwards
    assert all(np.all(np.isfinite(v)) for v in result.outputs.values())
    assert result.outputs["speed_m_s"][-1] < 1e-3
    assert _no_creep(result, 0.5) < 1e-4


def test_low_speed_cases_in_the_batch_integrator(model):
    x20, _ = model.straight_running(20.0)
    x25, _ = model.straight_running(25.0)
    X0 = np.stack([x20, model.state_vector(), x25], axis=1)
    locked = model.control(0.0, -30000.0)
    drive = model.control(0.0, 3000.0)
    spin = _spin_controller(model)

    def controller(t, X):
        return np.stack([locked, drive, spin(t, None)], axis=1)
    result = vehicle.simulate_batch(model, X0, 7.0, 0.02, controller, save_every=5)
    assert result.success
    vx = result.final_state[model.state_index("vx_m_s")]
    assert abs(vx[0]) < 1e-6 and abs(vx[2]) < 1e-3 and vx[1] > 10.0
    assert np.max(np.abs(result.states["yaw_angle_rad"][:, 2])) > np.pi / 2
