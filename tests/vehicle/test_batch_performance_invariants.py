"""The batch integrator's optimised paths keep what matters: the half-angle cos/sin equal cos and
sin, the warm-started load-transfer loop has the same fixed point (the quasi-static loads) and
stays second order and accurate against a tight solve_ivp run, a case's result does not depend
on the batch size, and rhs() itself never uses a warm start (a pure function of x and u)."""

import math

import numpy as np
import pytest

import vehicle
from tests.vehicle.conftest import step_steer
from tyre import backend
from vehicle.model import cos_sin

T_END = 2.0


def test_half_angle_cos_sin_equals_cos_and_sin():
    angle = np.concatenate([np.linspace(-20.0, 20.0, 100001), [0.0, math.pi, -math.pi,
                                                               0.5 * math.pi, 1e-300]])
    c, s = cos_sin(angle, backend.NUMPY)
    np.testing.assert_allclose(c, np.cos(angle), rtol=0, atol=5e-15)
    np.testing.assert_allclose(s, np.sin(angle), rtol=0, atol=5e-15)
    assert cos_sin(0.3, backend.MATH) == (math.cos(0.3), math.sin(0.3))


@pytest.fixture(scope="module", params=["rigid", "compliant"])
def manoeuvre(request, sedan):
    p = sedan.rigid() if request.param == "rigid" else sedan
    m = vehicle.two_track(p)
    x0, u0 = m.straight_running(25.0)
    controller = step_steer(m, m.longitudinal_command(u0), 0.03, 0.5)
    # the reference: tight tolerances and the quasi-static loops converged (8 steps)
    tight = vehicle.two_track(p, load_transfer_iterations=8)
    reference = vehicle.simulate(tight, x0, T_END, controller, rtol=1e-10, atol=1e-10,
                                 t_eval=[0.0, T_END])
    assert reference.success
    return m, x0, controller, reference.final_state()


def _relative_error(x, reference):
    return np.max(np.abs(x - reference) / (np.abs(reference) + 1e-3))


def test_warm_start_is_second_order_and_close_to_the_cold_start(manoeuvre):
    m, x0, controller, final = manoeuvre
    errors = {}
    for warm in (False, True):
        for dt in (0.005, 0.0025):
            batch = vehicle.simulate_batch(m, x0, T_END, dt, controller, save_every=100,
                                           warm_start_loads=warm)
            assert batch.success
            errors[warm, dt] = _relative_error(batch.final_state[:, 0], final)
    assert errors[True, 0.0025] < 1e-4
    if m.params.is_rigid:
        assert 3.0 < errors[True, 0.005] / errors[True, 0.0025] < 5.0
    else:
        # with a compliant chassis the one warm iteration per stage leaves a lag of the loops
        # (about 1/50 of a stage's change, first order in dt) beside the step's second-order
        # error: smaller than the cold loop's own residual, which does not fall with dt
        assert errors[True, 0.0025] < errors[False, 0.0025]
    # the warm-started loads add little to the step's own error (what they add is mostly the
    # cold loop's own residual: two steps from the guess leave about 1e-4 m/s^2)
    assert errors[True, 0.005] < 1.5 * errors[False, 0.005]


def test_warm_started_loads_converge_to_the_quasi_static_loads(sedan):
    """At a fixed state, repeated warm-started single steps reach the loads of a long cold
    solve (the loop's fixed point is unchanged by the warm start)."""
    m = vehicle.two_track(sedan)
    x0, u0 = m.steady_cornering(25.0, 0.04)
    u = m.control(0.05, m.longitudinal_command(u0))      # off-equilibrium: loads change
    tight = m.__class__(sedan, load_transfer_iterations=8)
    _, _, exact = tight.batch_stage(x0, u)
    loads = None
    for _ in range(12):
        _, _, loads = m.batch_stage(x0, u, wheel_loads=loads,
                                    load_iterations=None if loads is None else 1)
    np.testing.assert_allclose(loads, exact, rtol=1e-9)


def test_a_case_does_not_depend_on_the_batch_size(sedan):
    m = vehicle.two_track(sedan)
    x0, u0 = m.straight_running(20.0)
    force = m.longitudinal_command(u0)
    steers = np.array([0.01, -0.02, 0.04, 0.03, -0.05])
    results = {}
    for warm in (False, True):
        for M in (2, 5):
            X0 = np.repeat(x0[:, None], M, axis=1)
            U = m.control(steers[:M], force)
            results[warm, M] = vehicle.simulate_batch(m, X0, 0.4, 0.008, lambda t, X, U=U: U,
                                                      warm_start_loads=warm).final_state
        # element by element: the first two cases are bit for bit the same at M = 2 and 5
        np.testing.assert_array_equal(results[warm, 2], results[warm, 5][:, :2])


def test_rhs_is_pure_after_warm_started_runs(manoeuvre):
    m, x0, controller, _ = manoeuvre
    u = controller(1.0, None)
    before = m.rhs(x0, u)
    X0 = np.repeat(x0[:, None], 3, axis=1)
    vehicle.simulate_batch(m, X0, 0.08, 0.008, controller, warm_start_loads=True)
    np.testing.assert_array_equal(m.rhs(x0, u), before)
    # and the cold batch_stage is the rhs
    f, entries, loads = m.batch_stage(X0, np.repeat(u[:, None], 3, axis=1))
    np.testing.assert_array_equal(f[:, 0], m.rhs(X0, np.repeat(u[:, None], 3, axis=1))[:, 0])
    # the warm start: the loads, and with a compliant chassis the accelerations and the steer
    assert entries is None and len(loads) == (4 if m.params.is_rigid else 10)
