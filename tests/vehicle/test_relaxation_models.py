"""The transient tyre as states of the vehicle models (``relaxation="on"``, vehicle.relaxation):
the option and its layout, equilibria whose lagged slips are the kinematic ones, the steady state
identical with and without relaxation, math / numpy / CasADi and every integrator agreeing
(the batch integrator's jacobian estimate and the compiled path included), and braking to
standstill without creep (pulling away: tests/vehicle/test_low_speed.py). The closed-form
frequency response of the linearised model is in tests/vehicle/test_relaxation.py."""

import numpy as np
import pytest

import vehicle
from vehicle import compiled, relaxation

MODELS = {"single_track": vehicle.single_track, "two_track": vehicle.two_track}
SPEED_M_S = 22.0
CORNERS = relaxation.CORNERS


@pytest.fixture(scope="module", params=sorted(MODELS))
def kind(request):
    return request.param


@pytest.fixture(scope="module")
def relaxed(sedan, kind):
    return MODELS[kind](sedan, relaxation="on")


@pytest.mark.parametrize("bad", ["maybe", True, None, "ON"])
def test_a_bad_choice_is_one_line_naming_the_value_and_the_choices(sedan, kind, bad):
    with pytest.raises(vehicle.VehicleError) as error:
        MODELS[kind](sedan, relaxation=bad)
    message = str(error.value)
    assert "\n" not in message and repr(bad) in message
    assert "'off'" in message and "'on'" in message


def test_the_linear_single_track_refuses_relaxation(sedan):
    with pytest.raises(vehicle.VehicleError, match="linear"):
        vehicle.single_track(sedan, linear=True, relaxation="on")


def test_the_lag_states_come_with_relaxation_only(sedan, kind, relaxed):
    off = MODELS[kind](sedan)
    assert relaxed.relaxation == "on" and off.relaxation == "off"
    assert [n for n in relaxed.state_names if n not in off.state_names] == list(
        relaxation.LAG_STATES)
    assert relaxed.state_names[-3:] == relaxed.path_state_names
    assert set(relaxation.LAG_STATES) <= set(relaxed.dynamic_state_names)
    assert relaxed.states.alpha_lag_rr_rad == relaxed.state_names.index("alpha_lag_rr_rad")


def test_straight_running_holds_the_lags_at_the_kinematic_slips(relaxed):
    x0, u0 = relaxed.straight_running(SPEED_M_S)
    dx = relaxed.rhs(x0, u0)
    s = relaxed.states
    for name in relaxed.dynamic_state_names:
        assert abs(dx[s.index(name)]) < 1e-8, name
    o = relaxed.outputs(x0, u0)
    for c in CORNERS:
        assert x0[s.index(f"kappa_lag_{c}")] == pytest.approx(o[f"slip_ratio_kinematic_{c}"],
                                                              abs=1e-10)
        assert x0[s.index(f"alpha_lag_{c}_rad")] == pytest.approx(
            o[f"slip_angle_kinematic_{c}_rad"], abs=1e-10)
        assert o[f"slip_angle_{c}_rad"] == pytest.approx(o[f"slip_angle_kinematic_{c}_rad"],
                                                         abs=1e-10)
    # the sedan's static toe: the wheels run at slip angles (mirrored), the front drives
    assert abs(x0[s.alpha_lag_fl_rad]) > 1e-4
    assert x0[s.alpha_lag_fl_rad] == pytest.approx(-x0[s.alpha_lag_fr_rad], rel=1e-9)
    assert x0[s.kappa_lag_fl] > 1e-4


@pytest.mark.parametrize("kind, car, options", [
    ("two_track", "rigid", {}), ("two_track", "compliant", {}), ("single_track", "rigid", {}),
    ("single_track", "rigid", {"lateral_load_transfer": False}),
    ("single_track", "compliant", {})],
    ids=["two_track-rigid", "two_track-compliant", "single_track-rigid",
         "single_track-rigid-tyre-pairs", "single_track-compliant"])
def test_the_steady_state_is_the_same_with_and_without_relaxation(sedan, kind, car, options):
    """The one definition (vehicle.steady_state) with the lag states among its unknowns: at
    equilibrium each lag equals its kinematic slip and the tyre is where it is without them.
    The two-track on a rigid car: identical to the solver's tolerance. Where an inner loop stops
    after a fixed number of steps the two equilibria differ by its residual: the single-track's
    load transfer (its slip ratio follows the load at once, its force through the lag: about
    1e-7 of the steer), the compliance steer (whose loop converges in one step when the tyre's
    slip is a state): a few 1e-5 of the steer."""
    tolerance = 1e-4 if car == "compliant" else 1e-9 if kind == "two_track" else 1e-6
    p = sedan.rigid() if car == "rigid" else sedan
    states = {choice: vehicle.steady_state.solve(MODELS[kind](p, relaxation=choice, **options),
                                                 SPEED_M_S, "lateral_acceleration", 5.0)
              for choice in ("off", "on")}
    on, off = states["on"], states["off"]
    assert on.steer_angle_rad == pytest.approx(off.steer_angle_rad, rel=tolerance)
    for name in ("sideslip_angle_rad", "slip_angle_front_rad", "slip_angle_rear_rad",
                 "tyre_force_y_front_n", "wheel_load_fl_n"):
        assert on.outputs[name] == pytest.approx(off.outputs[name], rel=10 * tolerance,
                                                 abs=1e-9), name
    assert on.outputs["lateral_acceleration_m_s2"] == pytest.approx(5.0, rel=1e-9)
    model = MODELS[kind](p, relaxation="on", **options)
    for c in CORNERS:
        assert on.x[model.states.index(f"alpha_lag_{c}_rad")] == pytest.approx(
            on.outputs[f"slip_angle_kinematic_{c}_rad"], rel=1e-8, abs=1e-12)


def _cornering_points(model, rng):
    """Five states around a steady cornering state with the lags away from the kinematic
    slips (so that the lag terms are not zero), and their inputs."""
    x0, u0 = model.steady_cornering(SPEED_M_S, 0.03)
    xs = x0[:, None] * (1.0 + 0.05 * rng.standard_normal((model.n_states, 5)))
    for name in relaxation.LAG_STATES:
        xs[model.states.index(name)] += 0.01 * rng.standard_normal(5)
    us = u0[:, None] * (1.0 + 0.05 * rng.standard_normal((model.n_inputs, 5)))
    return xs, us


def test_math_numpy_and_casadi_agree(relaxed):
    xs, us = _cornering_points(relaxed, np.random.default_rng(3))
    columns = relaxed.rhs(xs, us)
    function = relaxed.casadi_rhs()
    s = relaxed.states
    for k in range(xs.shape[1]):
        floats = relaxed.rhs(xs[:, k], us[:, k])
        np.testing.assert_allclose(columns[:, k], floats, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.asarray(function(xs[:, k], us[:, k])).ravel(), floats,
                                   rtol=1e-10, atol=1e-10)
        # the lag rows are eq. (1): (kinematic slip - lag) V_den / sigma, not zero here
        assert abs(floats[s.alpha_lag_fl_rad]) > 1e-3


def test_the_jacobian_estimate_damps_the_lags_and_knows_their_rates(sedan, kind):
    """The batch integrator's estimate: -V_den/sigma on each lag's diagonal (sigma the tyre's
    relaxation length at its load), on a rigid car the exact jacobian's diagonal (with a
    compliant one the exact adds the compliance steer's d alpha / d alpha', some 10 %)."""
    model = MODELS[kind](sedan.rigid(), relaxation="on")
    x0, u0 = model.steady_cornering(SPEED_M_S, 0.03)
    _, entries = model.rhs_and_jacobian_estimate(x0, u0)
    from vehicle.linearize import jacobians
    exact, _ = jacobians(model, x0, u0)
    diagonal = {}
    for row, col, value in entries:
        if row == col:
            diagonal[row] = diagonal.get(row, 0.0) + float(value)
    for name in relaxation.ALPHA_LAG_STATES:
        i = model.states.index(name)
        assert diagonal[i] < -20.0
        assert diagonal[i] == pytest.approx(exact[i, i], rel=1e-9)


def _steer_step(model):
    x0, u0 = model.straight_running(SPEED_M_S)
    return x0, model.control(0.03, model.longitudinal_command(u0))


def test_every_integrator_reaches_the_same_state(relaxed):
    x0, u = _steer_step(relaxed)
    grid = np.linspace(0.0, 1.0, 21)
    reference = vehicle.simulate_casadi(relaxed, x0, grid, u_grid=u, rtol=1e-11, atol=1e-11)
    assert reference.success
    final = reference.final_state()
    scale = np.maximum(np.abs(final), 1.0)
    ivp = vehicle.simulate(relaxed, x0, 1.0, u, rtol=1e-10, atol=1e-10)
    assert np.max(np.abs(ivp.final_state() - final) / scale) < 1e-7
    for method, dt, tolerance in (("ros2", 4e-3, 5e-4), ("rk4", 2e-3, 1e-5)):
        batch = vehicle.simulate_batch(relaxed, x0[:, None], 1.0, dt, u, method=method,
                                       backend="numpy")
        assert batch.success, batch.message
        assert np.max(np.abs(batch.final_state[:, 0] - final) / scale) < tolerance, method
    # and the relaxation changed the answer: within sigma/V of the step the side forces and
    # the yaw rate have not built up as without it
    off = MODELS["two_track" if "two" in relaxed.name else "single_track"](relaxed.params)
    x_off, u_off = _steer_step(off)
    other = vehicle.simulate(off, x_off, 0.02, u_off, rtol=1e-10, atol=1e-10)
    lagged = vehicle.simulate(relaxed, x0, 0.02, u, rtol=1e-10, atol=1e-10)
    assert lagged.states["yaw_rate_rad_s"][-1] < 0.8 * other.states["yaw_rate_rad_s"][-1]


@pytest.mark.skipif(compiled.find_compiler() is None, reason="no C compiler on this machine")
def test_the_compiled_batch_path_takes_the_numpy_steps(sedan, tmp_path, monkeypatch):
    monkeypatch.setenv(compiled.CACHE_ENV, str(tmp_path))
    model = vehicle.single_track(sedan, relaxation="on", load_transfer=False)
    x0, u = _steer_step(model)
    X0 = np.repeat(x0[:, None], 3, axis=1)
    runs = {backend: vehicle.simulate_batch(model, X0, 0.5, 5e-3, u, backend=backend)
            for backend in ("numpy", "compiled")}
    assert runs["compiled"].backend == "compiled" and runs["compiled"].success
    a, b = runs["compiled"].final_state, runs["numpy"].final_state
    assert np.max(np.abs(a - b) / (np.abs(b) + 1e-3)) < 1e-10


@pytest.mark.parametrize("force, locked", [(-30000.0, True), (-6000.0, False)])
def test_braking_to_standstill_ends_without_creep_or_rolling_back(sedan, force, locked):
    """The two-track on the rigid car (no toe), braked to rest from 20 m/s with the wheels
    locked or not, and held: the low-speed weight (eq. 2) hands the tyre the kinematic slip
    near standstill, so the stop is the damped one of the model without relaxation (the lag
    alone is an undamped carcass spring there: tests/vehicle/test_relaxation.py)."""
    model = vehicle.two_track(sedan.rigid(), relaxation="on")
    x0, _ = model.straight_running(20.0)
    u = model.control(0.0, force)
    result = vehicle.simulate(model, x0, 6.0, lambda t, x: u, rtol=1e-6, atol=1e-6)
    assert result.success, result.message
    assert all(np.all(np.isfinite(v)) for v in result.states.values())
    vx, t = result.states["vx_m_s"], result.t
    slips = np.array([result.outputs[f"slip_ratio_{c}"] for c in CORNERS])
    assert (np.min(slips) < -0.9) == locked
    stopped = t > t[np.argmax(vx < 1e-3)] + 0.5
    assert stopped.any() and abs(vx[-1]) < 1e-6
    assert np.min(vx) > -1e-3                                   # never rolls back
    assert np.max(np.abs(vx[stopped])) < 1e-4                   # no oscillation at rest
    late = t >= t[-1] - 1.0
    assert np.ptp(result.states["x_m"][late]) < 1e-6            # no creep
    for c in CORNERS:
        assert abs(result.states[f"wheel_speed_{c}_rad_s"][-1]) < 1e-4
    # the stop itself is the one without relaxation (the lag lasts sigma/V, some 10 ms)
    off = vehicle.two_track(sedan.rigid())
    x_off, _ = off.straight_running(20.0)
    reference = vehicle.simulate(off, x_off, 6.0, lambda t, x: off.control(0.0, force),
                                 rtol=1e-6, atol=1e-6)
    assert result.states["x_m"][-1] == pytest.approx(reference.states["x_m"][-1], rel=0.01)


def test_the_outputs_report_the_tyre_and_the_kinematic_slips(relaxed):
    xs, us = _cornering_points(relaxed, np.random.default_rng(5))
    o = relaxed.outputs(xs[:, 0], us[:, 0])
    s = relaxed.states
    for c in CORNERS:   # at road speed (weight 0) the tyre answers the lagged slip
        assert o[f"slip_angle_{c}_rad"] == pytest.approx(xs[s.index(f"alpha_lag_{c}_rad"), 0],
                                                         rel=1e-12)
        assert o[f"slip_ratio_{c}"] == pytest.approx(xs[s.index(f"kappa_lag_{c}"), 0],
                                                     rel=1e-12)
        assert o[f"slip_angle_kinematic_{c}_rad"] != pytest.approx(o[f"slip_angle_{c}_rad"],
                                                                   abs=1e-4)


def test_a_right_steer_mirrors_a_left_steer(relaxed):
    """The mirror image with the lag states: left and right swap, the slip angles change sign
    (one batch of the two, so that both take the same steps)."""
    x0, u0 = relaxed.straight_running(SPEED_M_S)
    force = relaxed.longitudinal_command(u0)
    u = np.stack([relaxed.control(0.03, force), relaxed.control(-0.03, force)], axis=1)
    run = vehicle.simulate_batch(relaxed, np.repeat(x0[:, None], 2, axis=1), 0.5, 5e-3, u,
                                 backend="numpy")
    left, right = run.final_state[:, 0], run.final_state[:, 1]
    s = relaxed.states
    swap = {"fl": "fr", "fr": "fl", "rl": "rr", "rr": "rl"}
    odd = ("vy_m_s", "yaw_rate_rad_s", "y_m", "yaw_angle_rad")
    assert left[s.yaw_rate_rad_s] > 0.05 and abs(left[s.alpha_lag_fl_rad]) > 1e-3
    for name in relaxed.state_names:
        image = "_".join(swap.get(word, word) for word in name.split("_"))
        sign = -1.0 if name in odd or name.startswith("alpha_lag_") else 1.0
        scale = max(abs(left[s.index(name)]), 1e-3)
        assert right[s.index(image)] == pytest.approx(sign * left[s.index(name)],
                                                      abs=1e-9 * scale), name
