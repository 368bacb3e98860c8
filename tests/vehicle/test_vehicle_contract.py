"""The model contract, for every model and every integrator (in the style of scipy's tests over
every solve_ivp method): straight running is an equilibrium, a right steer mirrors a left steer,
the outputs are complete and carry their units, and the math / numpy / CasADi evaluations of the
one definition agree."""

import re

import numpy as np
import pytest

import vehicle
from vehicle.simulate import SOLVE_IVP_METHODS

MODELS = {
    "single_track": lambda p: vehicle.single_track(p),
    "single_track_linear": lambda p: vehicle.single_track(p, linear=True),
    "two_track": lambda p: vehicle.two_track(p),
}
INTEGRATORS = ([("simulate", method) for method in SOLVE_IVP_METHODS]
               + [("simulate_batch", "ros2"), ("simulate_batch", "rk4"),
                  ("simulate_casadi", "cvodes"), ("simulate_casadi", "idas")])
SPEED_M_S = 22.0
DURATION_S = 1.0
# a unit at the end of every output name (SI), or a dimensionless quantity named as such
UNIT = re.compile(r".*_(m|s|m_s|m_s2|rad|rad_s|n|n_m|1_per_s)$|^slip_ratio(_\w+)?$")
COMMON_OUTPUTS = (
    "speed_m_s", "longitudinal_velocity_m_s", "lateral_velocity_m_s", "yaw_rate_rad_s",
    "sideslip_angle_rad", "lateral_acceleration_m_s2", "longitudinal_acceleration_m_s2",
    "steer_angle_rad", "slip_angle_front_rad", "slip_angle_rear_rad", "axle_load_front_n",
    "axle_load_rear_n", "tyre_force_x_front_n", "tyre_force_y_front_n", "tyre_force_x_rear_n",
    "tyre_force_y_rear_n", "drag_force_n", "rolling_resistance_force_n",
    "load_transfer_residual_m_s2")
CORNER_OUTPUTS = ("wheel_load_{}_n", "slip_angle_{}_rad", "slip_ratio_{}", "tyre_force_x_{}_n",
                  "tyre_force_y_{}_n")
# the states that change sign in a mirror image (all others keep theirs; the wheel speeds swap)
ODD_STATES = ("vy_m_s", "yaw_rate_rad_s", "y_m", "yaw_angle_rad")
MIRRORED_WHEELS = {"fl": "fr", "fr": "fl", "rl": "rr", "rr": "rl"}


@pytest.fixture(scope="module", params=sorted(MODELS))
def model(request, sedan):
    return MODELS[request.param](sedan)


def run(model, integrator, x0, u, duration=DURATION_S):
    """(t, states (n, N) per column of u, outputs) from one integrator for constant inputs u
    (m,) or (m, K): K runs (one batch for simulate_batch, else one run each)."""
    kind, method = integrator
    u = np.asarray(u, dtype=float).reshape(model.n_inputs, -1)
    if kind == "simulate_batch":
        dt = 2e-3 if method == "rk4" and model.name == "two_track" else 4e-3
        x = np.repeat(np.asarray(x0, float)[:, None], u.shape[1], axis=1)
        result = vehicle.simulate_batch(model, x, duration, dt, u, method=method)
        assert result.success, result.message
        states = np.array([result.states[n] for n in model.state_names])   # (n, N, K)
        return result.t, [states[:, :, k] for k in range(u.shape[1])], result.outputs
    runs, outputs = [], None
    for k in range(u.shape[1]):
        if kind == "simulate":
            result = vehicle.simulate(model, x0, duration, u[:, k], method=method, rtol=1e-10,
                                      atol=1e-10, output_dt=0.05)
        else:
            grid = np.linspace(0.0, duration, 21)
            # (tolerances below the default: the mirrored runs pivot the Newton matrices in
            # another order, so they agree to the integrator's global error, not to rounding)
            result = vehicle.simulate_casadi(model, x0, grid, u_grid=u[:, k], solver=method,
                                             rtol=1e-12, atol=1e-12)
        assert result.success, result.message
        runs.append(result.state_array())
        outputs = outputs or result.outputs
    return result.t, runs, outputs


@pytest.mark.parametrize("integrator", INTEGRATORS, ids=lambda i: f"{i[0]}-{i[1]}")
def test_straight_running_is_an_equilibrium(model, integrator):
    x0, u0 = model.straight_running(SPEED_M_S)
    t, (states,), outputs = run(model, integrator, x0, u0)
    s = model.states
    for name in model.dynamic_state_names:
        np.testing.assert_allclose(states[s.index(name)], x0[s.index(name)], rtol=1e-7,
                                   atol=1e-7, err_msg=name)
    np.testing.assert_allclose(states[s.x_m], SPEED_M_S * t, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(states[s.y_m], 0.0, atol=1e-7)
    np.testing.assert_allclose(outputs["lateral_acceleration_m_s2"], 0.0, atol=1e-7)


@pytest.mark.parametrize("integrator", INTEGRATORS, ids=lambda i: f"{i[0]}-{i[1]}")
def test_a_right_steer_mirrors_a_left_steer(model, integrator):
    x0, u0 = model.straight_running(SPEED_M_S)
    force = model.longitudinal_command(u0)
    u = np.stack([model.control(0.03, force), model.control(-0.03, force)], axis=1)
    _, (left, right), _ = run(model, integrator, x0, u)
    s = model.states
    assert left[s.yaw_rate_rad_s, -1] > 0.05         # ISO 8855: a left steer turns left
    for name in model.state_names:
        corner = name[len("wheel_speed_"):-len("_rad_s")] if name.startswith("wheel_") else None
        mirror = f"wheel_speed_{MIRRORED_WHEELS[corner]}_rad_s" if corner else name
        sign = -1.0 if name in ODD_STATES else 1.0
        scale = max(np.abs(left[s.index(name)]).max(), 1e-3)
        np.testing.assert_allclose(right[s.index(mirror)], sign * left[s.index(name)],
                                   rtol=0, atol=1e-8 * scale, err_msg=name)


@pytest.mark.parametrize("integrator", INTEGRATORS, ids=lambda i: f"{i[0]}-{i[1]}")
def test_outputs_are_complete_named_with_units_and_finite(model, integrator):
    x0, u0 = model.straight_running(SPEED_M_S)
    u = model.control(0.02, model.longitudinal_command(u0))
    t, _, outputs = run(model, integrator, x0, u, duration=0.2)
    expected = set(COMMON_OUTPUTS) | {name.format(c) for name in CORNER_OUTPUTS
                                      for c in ("fl", "fr", "rl", "rr")}
    assert expected <= set(outputs), sorted(expected - set(outputs))
    assert set(outputs) == set(model.outputs(x0, u0))
    for name, values in outputs.items():
        assert UNIT.match(name), f"output {name!r} has no unit in its name"
        values = np.asarray(values)
        assert values.shape[0] == t.shape[0] and np.all(np.isfinite(values)), name


def test_every_integrator_reaches_the_same_state(model):
    """The integrators solve the same equations: after a steer step they agree."""
    x0, u0 = model.straight_running(SPEED_M_S)
    u = model.control(0.03, model.longitudinal_command(u0))
    reference = run(model, ("simulate_casadi", "cvodes"), x0, u)[1][0][:, -1]
    scale = np.maximum(np.abs(reference), 1.0)
    for integrator in INTEGRATORS:
        final = run(model, integrator, x0, u)[1][0][:, -1]
        # the fixed-step methods at 4 ms (ros2: second order, rk4: fourth) vs tolerance 1e-10
        tolerance = 5e-4 if integrator[0] == "simulate_batch" else 1e-6
        assert np.max(np.abs(final - reference) / scale) < tolerance, integrator


def test_math_numpy_and_casadi_evaluations_agree(model):
    rng = np.random.default_rng(7)
    x0, u0 = model.steady_cornering(SPEED_M_S, 0.03)
    xs = x0[:, None] * (1.0 + 0.05 * rng.standard_normal((model.n_states, 5)))
    us = u0[:, None] * (1.0 + 0.05 * rng.standard_normal((model.n_inputs, 5)))
    columns = model.rhs(xs, us)                           # numpy, one call for 5 points
    function = model.casadi_rhs()
    outputs_numpy = model.outputs(xs, us)
    outputs_casadi, names = model.casadi_outputs()
    for k in range(xs.shape[1]):
        floats = model.rhs(xs[:, k], us[:, k])            # math backend
        np.testing.assert_allclose(columns[:, k], floats, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.asarray(function(xs[:, k], us[:, k])).ravel(), floats,
                                   rtol=1e-10, atol=1e-10)
        scalar = model.outputs(xs[:, k], us[:, k])
        symbolic = np.asarray(outputs_casadi(xs[:, k], us[:, k])).ravel()
        for j, name in enumerate(names):
            assert outputs_numpy[name][k] == pytest.approx(scalar[name], rel=1e-12, abs=1e-12)
            assert symbolic[j] == pytest.approx(scalar[name], rel=1e-10, abs=1e-10), name


def test_layouts_name_every_entry(model):
    assert model.states.names == model.state_names
    assert model.inputs.names == model.input_names
    assert model.dynamic_states.names == model.dynamic_state_names
    assert model.states.yaw_rate_rad_s == model.state_index("yaw_rate_rad_s")
    with pytest.raises(vehicle.VehicleError, match="yaw_rate_rad_s"):
        model.states.index("yaw_rate")
    with pytest.raises(AttributeError):
        model.states.r_rad_s
    x = model.states.vector(vx_m_s=3.0)
    assert x[model.states.vx_m_s] == 3.0 and np.count_nonzero(x) == 1
    evaluation = model.evaluate(list(x), list(model.control(0.0, 0.0)), vehicle.model._backend.MATH,
                                outputs=True)
    assert isinstance(evaluation, vehicle.Evaluation)
    assert len(evaluation.derivative) == model.n_states and evaluation.jacobian_entries is None
