"""The compiled batch path (vehicle.compiled) takes the numpy path's steps: same states to
rounding for every model, method and warm start, batches of tyres included; it is cached on disk
(a second build loads, no compilation) and, where no C compiler is found, simulate_batch falls
back to numpy and says so. Libraries are compiled into a temporary cache for these tests."""

import importlib
import warnings

import numpy as np
import pytest

import tyre
import vehicle
from vehicle import compiled

simulate_module = importlib.import_module("vehicle.simulate")   # vehicle.simulate: the function

pytestmark = pytest.mark.skipif(compiled.find_compiler() is None,
                                reason="no C compiler on this machine")

TOLERANCE = 1e-10
T_END = 1.0
DT = 0.005


@pytest.fixture(autouse=True, scope="module")
def temporary_cache(tmp_path_factory):
    patch = pytest.MonkeyPatch()
    patch.setenv(compiled.CACHE_ENV, str(tmp_path_factory.mktemp("compiled")))
    yield
    patch.undo()


def _relative(a, b):
    return float(np.max(np.abs(a - b) / (np.abs(b) + 1e-3)))


def _step_steer_batch(model, M, start=None):
    x0, u0 = (start or model).straight_running(25.0)
    force = model.longitudinal_command(u0)
    steers = np.linspace(0.01, 0.04, M)
    X0 = np.repeat(x0[:, None], M, axis=1)
    straight = model.control(np.zeros(M), np.full(M, force))
    turning = model.control(steers, np.full(M, force))
    return X0, lambda t, X: turning if t >= 0.2 else straight


def _states(result):
    return np.array(list(result.states.values()))


# smaller models where the point is only the method (each compilation takes seconds)
@pytest.mark.parametrize("build, method, warm", [
    (lambda p: vehicle.two_track(p), "ros2", True),
    (lambda p: vehicle.two_track(p, load_transfer_iterations=1), "ros2", False),
    (lambda p: vehicle.single_track(p, load_transfer=False), "rk4", False)],
    ids=["two_track-ros2-warm",
                                                              "two_track-ros2", "single_track-rk4"])
def test_compiled_equals_numpy(sedan, build, method, warm):
    m = build(sedan)
    X0, controller = _step_steer_batch(m, 5)       # 5: not a whole number of lanes
    runs = {backend: vehicle.simulate_batch(m, X0, T_END, DT, controller, method=method,
                                            save_every=10, warm_start_loads=warm,
                                            backend=backend)
            for backend in ("numpy", "compiled")}
    assert runs["compiled"].backend == "compiled" and runs["numpy"].backend == "numpy"
    assert runs["compiled"].success
    np.testing.assert_array_equal(runs["compiled"].t, runs["numpy"].t)
    assert _relative(_states(runs["compiled"]), _states(runs["numpy"])) < TOLERANCE
    assert _relative(runs["compiled"].final_state, runs["numpy"].final_state) < TOLERANCE
    for name in m.input_names:
        np.testing.assert_array_equal(runs["compiled"].inputs[name], runs["numpy"].inputs[name])


def test_a_batch_of_tyres_compiled_equals_numpy(sedan):
    factors = np.linspace(0.8, 1.2, 6)
    front = sedan.tyre_front.variant(cornering_stiffness=factors)
    rear = sedan.tyre_rear.variant(peak=factors[::-1])
    model = vehicle.single_track(sedan.with_tyres(front=front, rear=rear),
                                 load_transfer_iterations=1)
    X0, controller = _step_steer_batch(model, 6, start=vehicle.single_track(sedan))
    runs = [vehicle.simulate_batch(model, X0, T_END, DT, controller, save_every=20,
                                   warm_start_loads=True, backend=backend)
            for backend in ("numpy", "compiled")]
    assert runs[1].backend == "compiled"
    assert _relative(_states(runs[1]), _states(runs[0])) < TOLERANCE
    # only the coefficients that differ between the cases are inputs of the compiled step
    _, theta, values = compiled.symbolic_model(model)
    assert theta.numel() == values.shape[0] < len(front.parameter_names)
    assert values.shape[1] == 6


def test_open_loop_inputs_run_in_one_call_and_equal_numpy(sedan):
    m = vehicle.two_track(sedan)
    x0, u0 = m.straight_running(25.0)
    steps = int(round(T_END / DT))
    force = m.longitudinal_command(u0)
    t = np.arange(steps) * DT
    u_steps = np.array([m.control(0.03 * min(tk / 0.3, 1.0), force) for tk in t])   # (steps, m)
    X0 = np.repeat(x0[:, None], 2, axis=1)          # inputs shared by the cases
    runs = [vehicle.simulate_batch(m, X0, T_END, DT, None, input_steps=u_steps, save_every=7,
                                   warm_start_loads=True, backend=backend)
            for backend in ("numpy", "compiled")]
    assert runs[1].backend == "compiled"
    np.testing.assert_array_equal(runs[0].t, runs[1].t)
    assert _relative(_states(runs[1]), _states(runs[0])) < TOLERANCE
    for name in m.input_names:
        np.testing.assert_array_equal(runs[0].inputs[name], runs[1].inputs[name])
    # per-case inputs (steps, m, M)
    M = 3
    per_case = np.repeat(u_steps[:, :, None], M, axis=2) * np.array([1.0, 0.5, 0.25])
    X0 = np.repeat(x0[:, None], M, axis=1)
    runs = [vehicle.simulate_batch(m, X0, T_END, DT, None, input_steps=per_case,
                                   warm_start_loads=True, backend=backend, save_every=50)
            for backend in ("numpy", "compiled")]
    assert _relative(_states(runs[1]), _states(runs[0])) < TOLERANCE


def test_library_is_cached_across_models_and_processes(sedan):
    first = compiled.integrator(vehicle.two_track(sedan), "ros2", True)
    again = compiled.integrator(vehicle.two_track(sedan), "ros2", True)   # a new model object
    assert again.library is first.library
    compiled._LOADED.clear()                                 # as a new process would start
    reloaded = compiled.integrator(vehicle.two_track(sedan), "ros2", True)
    assert reloaded.library.cached and reloaded.library.build_time_s == 0.0
    assert reloaded.library.path == first.library.path


def test_without_a_compiler_auto_falls_back_to_numpy_and_says_so(sedan, monkeypatch):
    monkeypatch.setenv(compiled.COMPILER_ENV, "none")
    monkeypatch.setattr(simulate_module, "AUTO_COMPILE_MIN_CASE_STEPS", 0)
    assert compiled.find_compiler() is None
    m = vehicle.two_track(sedan)
    X0, controller = _step_steer_batch(m, 2)
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        result = vehicle.simulate_batch(m, X0, 0.1, DT, controller, backend="auto")
    assert result.success and result.backend == "numpy"
    assert "no C compiler" in result.backend_reason
    with pytest.raises(vehicle.VehicleError, match="no C compiler"):
        vehicle.simulate_batch(m, X0, 0.1, DT, controller, backend="compiled")


def test_auto_keeps_numpy_for_small_batches_and_a_model_that_is_not_symbolic(sedan):
    m = vehicle.two_track(sedan)
    X0, controller = _step_steer_batch(m, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        small = vehicle.simulate_batch(m, X0, 0.1, DT, controller)      # backend="auto"
    assert small.backend == "numpy" and "case-steps" in small.backend_reason
    with pytest.raises(vehicle.VehicleError, match="backend"):
        vehicle.simulate_batch(m, X0, 0.1, DT, controller, backend="jax")
    closed = vehicle.controls.closed_loop(vehicle.controls.chassis(m, brakes="fixed"))
    x0, c0 = closed.straight_running(25.0)
    with pytest.raises(vehicle.VehicleError, match="not available"):
        vehicle.simulate_batch(closed, x0, 0.1, DT, c0, backend="compiled")


def test_mf6_tyre_and_one_case_on_scalar_lanes(sedan):
    t = tyre.load("MagicFormula61_Parameters")
    m = vehicle.two_track(sedan.with_tyres(front=t, rear=t), load_transfer_iterations=1)
    X0, controller = _step_steer_batch(m, 1)
    runs = [vehicle.simulate_batch(m, X0, 0.3, DT, controller, backend=backend)
            for backend in ("numpy", "compiled")]
    assert _relative(_states(runs[1]), _states(runs[0])) < TOLERANCE
    assert compiled.integrator(m, "ros2", False, cases=1).width == 1


def test_models_of_one_structure_share_their_step_and_keep_their_own_cases(sedan):
    # a sweep's chunks: the same quantities varied, other values; one build serves them all
    def chunk(factors, **options):
        tyres = sedan.with_tyres(front=sedan.tyre_front.variant(cornering_stiffness=factors),
                                 rear=sedan.tyre_rear.variant(peak=factors[::-1]))
        return vehicle.single_track(tyres, load_transfer_iterations=1, **options)
    first, second = chunk(np.linspace(0.8, 1.2, 3)), chunk(np.linspace(0.7, 0.9, 3))
    assert compiled.integrator(second, "ros2", True).library is \
        compiled.integrator(first, "ros2", True).library
    assert compiled.is_loaded(chunk(np.linspace(0.9, 1.1, 3)), "ros2", True)  # "auto" uses it
    X0, controller = _step_steer_batch(second, 3, start=vehicle.single_track(sedan))
    runs = [vehicle.simulate_batch(second, X0, T_END, DT, controller, save_every=20,
                                   warm_start_loads=True, backend=backend)
            for backend in ("numpy", "compiled")]
    assert _relative(_states(runs[1]), _states(runs[0])) < TOLERANCE
    # another varied quantity, or another option, is another structure
    other = vehicle.single_track(sedan.with_tyres(front=sedan.tyre_front.variant(
        peak=np.linspace(0.8, 1.2, 3))), load_transfer_iterations=1)
    keys = {compiled.codegen.structure_key(m) for m in
            (first, second, other, chunk(np.linspace(0.8, 1.2, 3), load_transfer=False))}
    assert len(keys) == 3


def test_a_bad_thread_count_is_one_line(monkeypatch):
    from vehicle.compiled import THREADS_ENV, default_threads
    for value in ("abc", "0", "-2"):
        monkeypatch.setenv(THREADS_ENV, value)
        with pytest.raises(vehicle.VehicleError, match=THREADS_ENV):
            default_threads()
    monkeypatch.setenv(THREADS_ENV, "3")
    assert default_threads() == 3


def test_compiled_steady_states_equal_the_numpy_differences(sedan):
    """solve_batch(jacobian="compiled"): the same residual and forward differences in compiled
    C (vehicle.compiled.steady) give the numpy path's steady states, batch tyres included;
    and each case is its own steady state (an independent scalar solve with exact jacobian)."""
    from vehicle import steady_state
    factors = np.linspace(0.8, 1.2, 5)                       # 5: not a whole number of lanes
    front = sedan.tyre_front.variant(cornering_stiffness=factors)
    model = vehicle.single_track(sedan.with_tyres(front=front))
    targets = np.linspace(1.0, 5.0, 5)
    runs = {jacobian: steady_state.solve_batch(model, 22.0, "lateral_acceleration", targets,
                                               steps=2, jacobian=jacobian)
            for jacobian in ("differences", "compiled")}
    assert runs["compiled"].converged.all() and runs["differences"].converged.all()
    np.testing.assert_allclose(runs["compiled"].steer_angle_rad,
                               runs["differences"].steer_angle_rad, rtol=1e-10)
    np.testing.assert_allclose(runs["compiled"].x, runs["differences"].x, rtol=1e-9,
                               atol=1e-9)
    one = sedan.with_tyres(front=sedan.tyre_front.variant(cornering_stiffness=factors[1]))
    alone = steady_state.solve(vehicle.single_track(one), 22.0, "lateral_acceleration",
                               targets[1])
    assert abs(alone.steer_angle_rad - runs["compiled"].steer_angle_rad[1]) < 1e-9
    # a steer beyond the steering's reach is refused per case, not evaluated
    far = steady_state.solve_batch(model, 22.0, "lateral_acceleration",
                                   np.array([2.0, 2.0, 2.0, 2.0, 40.0]), jacobian="compiled")
    assert far.converged.tolist() == [True, True, True, True, False]
    assert "unreachable target" in far.reason[4]


def test_compiled_steady_states_without_a_compiler_are_one_line(sedan, monkeypatch):
    from vehicle import steady_state
    monkeypatch.setenv(compiled.COMPILER_ENV, "none")
    model = vehicle.single_track(sedan)
    with pytest.raises(compiled.CompiledUnavailable, match="no C compiler"):
        steady_state.solve_batch(model, 22.0, "steer", np.zeros(2), jacobian="compiled")


def test_compiled_steady_states_of_scalar_tyres_equal_the_exact_solve(sedan):
    """Scalar tyres: no coefficient is an input of the compiled residual (theta has 0 rows); its
    differences land on the steady states of the exact-jacobian Newton."""
    from vehicle import steady_state
    model = vehicle.single_track(sedan)
    targets = np.array([0.5, 3.0, 6.0])
    compiled_run = steady_state.solve_batch(model, 25.0, "lateral_acceleration", targets,
                                            steps=2, jacobian="compiled")
    exact = steady_state.solve_batch(model, 25.0, "lateral_acceleration", targets, steps=2,
                                     jacobian="exact")
    assert compiled_run.converged.all() and exact.converged.all()
    np.testing.assert_allclose(compiled_run.steer_angle_rad, exact.steer_angle_rad, rtol=1e-9)


def test_the_sweeps_auto_steady_states_choose_by_size_structure_and_compiler(sedan,
                                                                              monkeypatch):
    """scenarios.studies.sweep.cases.steady_solve: "auto" compiles from the threshold on when
    the chunk's structure serves the other chunks (shared), not for a one-off vehicle group,
    and falls back to the numpy differences without a compiler; the steady states agree."""
    from scenarios.studies.sweep import cases
    from vehicle.compiled.steady import is_built
    front = sedan.tyre_front.variant(cornering_stiffness=np.array([0.9, 1.1]))
    make = lambda: vehicle.single_track(sedan.with_tyres(front=front))   # noqa: E731
    monkeypatch.setattr(cases, "AUTO_COMPILED_STEADY_CASES", 2)
    one_off = make()
    plain = cases.steady_solve(one_off, 22.0, "steer", np.zeros(2), "auto", shared=False)
    assert not is_built(one_off, "steer")
    shared = make()
    fast = cases.steady_solve(shared, 22.0, "steer", np.zeros(2), "auto", shared=True)
    assert is_built(shared, "steer")
    np.testing.assert_allclose(fast.x, plain.x, rtol=1e-9, atol=1e-9)
    monkeypatch.setenv(compiled.COMPILER_ENV, "none")
    fallback = make()
    again = cases.steady_solve(fallback, 22.0, "steer", np.zeros(2), "auto", shared=True)
    assert not is_built(fallback, "steer")
    np.testing.assert_array_equal(again.x, plain.x)
    with pytest.raises(compiled.CompiledUnavailable, match="no C compiler"):
        cases.steady_solve(fallback, 22.0, "steer", np.zeros(2), "compiled")


def test_compile_map_refuses_sparse_functions_and_misshapen_inputs():
    import casadi as ca
    x = ca.SX.sym("x", 2)
    with pytest.raises(ValueError, match="output 0 not dense"):
        compiled.compile_map(ca.Function("sparse", [x], [ca.vertcat(x[0], ca.SX(1, 1))]))
    run = compiled.compile_map(ca.Function("square", [x], [x * x]))
    np.testing.assert_array_equal(run(np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]))[0],
                                  [[1.0, 4.0, 9.0], [16.0, 25.0, 36.0]])
    with pytest.raises(ValueError, match=r"input 0 has shape \(3,\); expected \(2, 3\)"):
        run(np.array([1.0, 2.0, 3.0]))
