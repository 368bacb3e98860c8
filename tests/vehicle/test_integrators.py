"""solve_ivp, the fixed-step batch integrator and CasADi's cvodes agree; failures are reported."""

import dataclasses

import numpy as np
import pytest

import vehicle
from tests.vehicle.conftest import step_steer

T_END = 2.0


@pytest.fixture(scope="module")
def manoeuvre(sedan):
    m = vehicle.two_track(sedan)
    x0, u0 = m.straight_running(25.0)
    controller = step_steer(m, m.longitudinal_command(u0), 0.03, 0.5)
    t_grid = np.linspace(0.0, T_END, 201)
    u_grid = np.array([controller(t, None) for t in t_grid]).T
    reference = vehicle.simulate(m, x0, T_END, controller, rtol=1e-10, atol=1e-10,
                                 t_eval=t_grid)
    assert reference.success
    return m, x0, controller, t_grid, u_grid, reference


def test_casadi_integrator_agrees_with_solve_ivp(manoeuvre):
    m, x0, controller, t_grid, u_grid, reference = manoeuvre
    grid = vehicle.simulate_casadi(m, x0, t_grid, u_grid=u_grid)
    assert grid.success, grid.message
    np.testing.assert_allclose(grid.state_array(), reference.state_array(), rtol=1e-7,
                               atol=1e-7)
    # and the feedback form (one integrator call per interval) on a shorter grid
    short = t_grid[:41]
    loop = vehicle.simulate_casadi(m, x0, short, controller=controller)
    assert loop.success
    np.testing.assert_allclose(loop.state_array(), reference.state_array()[:, :41], rtol=1e-7,
                               atol=1e-7)
    assert set(grid.outputs) == set(reference.outputs)


def _relative_error(x, reference):
    return np.max(np.abs(x - reference) / (np.abs(reference) + 1e-3))


def test_batch_integrator_agrees_and_is_second_order(manoeuvre):
    m, x0, controller, t_grid, u_grid, reference = manoeuvre
    final = reference.final_state()
    errors = []
    for dt in (0.005, 0.0025):
        batch = vehicle.simulate_batch(m, x0, T_END, dt, controller, save_every=10)
        assert batch.success
        errors.append(_relative_error(batch.final_state[:, 0], final))
    assert errors[1] < 1e-4
    assert 3.0 < errors[0] / errors[1] < 5.0          # halving the step quarters the error


def test_batch_of_many_cases_equals_the_cases_one_by_one(sedan):
    m = vehicle.two_track(sedan)
    x0, u0 = m.straight_running(20.0)
    force = m.longitudinal_command(u0)
    steers = np.array([0.01, -0.02, 0.04])
    X0 = np.repeat(x0[:, None], 3, axis=1)
    U = m.control(steers, force)
    batch = vehicle.simulate_batch(m, X0, 0.5, 0.005, lambda t, X: U)
    for k in range(3):
        single = vehicle.simulate_batch(m, x0, 0.5, 0.005, lambda t, X, k=k: U[:, k])
        np.testing.assert_allclose(batch.final_state[:, k], single.final_state[:, 0],
                                   rtol=1e-10, atol=1e-10)
    assert batch.states["yaw_rate_rad_s"].shape == (len(batch.t), 3)
    assert batch.outputs["wheel_load_fl_n"].shape == (len(batch.t), 3)


def test_batch_with_array_valued_tyres_broadcasts(sedan):
    """A batch of M hypothetical tyres (coefficient fields of shape (M,)) against x (n, M)."""
    t = sedan.tyre_front
    c = t.coefficients
    scale = np.array([0.8, 1.0, 1.25])
    side = dataclasses.replace(c.side_force, a3=c.side_force.a3 * scale)
    batch_tyre = t.replace(side_force=side)
    p = sedan.with_tyres(front=batch_tyre, rear=batch_tyre)
    m = vehicle.two_track(p)
    x0, u0 = vehicle.two_track(sedan).straight_running(20.0)
    X0 = np.repeat(x0[:, None], 3, axis=1)
    u = m.control(0.03, m.longitudinal_command(u0))
    dx = m.rhs(X0, u)
    assert dx.shape == (m.n_states, 3)
    result = vehicle.simulate_batch(m, X0, 0.4, 0.005, lambda t, X: u)
    assert result.success
    for k in range(3):
        single_tyre = t.replace(side_force=dataclasses.replace(c.side_force,
                                                               a3=c.side_force.a3 * scale[k]))
        single = vehicle.two_track(sedan.with_tyres(front=single_tyre, rear=single_tyre))
        np.testing.assert_allclose(dx[:, k], single.rhs(x0, u), rtol=1e-12, atol=1e-12)
        reference = vehicle.simulate_batch(single, x0, 0.4, 0.005, lambda t, X: u)
        np.testing.assert_allclose(result.final_state[:, k], reference.final_state[:, 0],
                                   rtol=1e-10, atol=1e-10)
    # stiffer tyres turn in faster
    r = result.final_state[m.state_index("yaw_rate_rad_s")]
    assert r[0] < r[1] < r[2]


def test_failed_integration_returns_status_and_message(sedan):
    m = vehicle.single_track(sedan)
    x0, u0 = m.straight_running(20.0)

    def broken(t, x):
        if t > 0.1:
            raise RuntimeError("controller lost")
        return u0
    result = vehicle.simulate(m, x0, 1.0, broken)
    assert result.status == "failed" and "controller lost" in result.message
    nan_input = vehicle.simulate(m, x0, 1.0, lambda t, x: np.array([np.nan, 0.0]))
    assert nan_input.status == "failed" and "non-finite" in nan_input.message
    assert vehicle.simulate_casadi(m, x0, [0.0, 1.0], u_grid=np.array([[np.nan], [0.0]])
                                   ).status == "failed"
    batch = vehicle.simulate_batch(m, np.repeat(x0[:, None], 2, 1), 0.1, 0.01,
                                   lambda t, X: np.array([[0.0, np.nan], [0.0, 0.0]]))
    assert batch.status == "failed" and list(batch.failed) == [False, True]
    with pytest.raises(vehicle.VehicleError, match="expected"):
        m.rhs(np.zeros(3), u0)


def test_result_columns_for_csv(manoeuvre):
    *_, reference = manoeuvre
    columns = reference.to_columns()
    assert list(columns)[0] == "time_s"
    n = len(reference.t)
    assert all(np.shape(v) == (n,) for v in columns.values())
    for name in ("vx_m_s", "steer_angle_rad", "wheel_load_fl_n", "slip_ratio_rr",
                 "tyre_force_y_fl_n", "lateral_acceleration_m_s2"):
        assert name in columns
