"""The case functions of a sweep: how one chunk of cases is evaluated (in a worker).

``evaluate_chunk(spec, index, inputs)`` runs the spec's scenario on one chunk and records every
failing case with its reason. The scenarios: ``step_steer`` (ISO 7401, one batch integration of
the chunk's cases on array tyres), ``steady_state`` (exact metrics of the steady-state equations,
:mod:`scenarios.studies.sensitivity`), any registered vehicle scenario (case by case, through
scenarios.registry.run) and a custom ``"package.module:function"``. Cases that share their vehicle
parameters (``vehicle.FIELD`` inputs) form one batch (:func:`grouped`).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Callable

import numpy as np

from scenarios.analysis.metrics import lateral_acceleration, step_response
from scenarios.errors import ScenarioError
from scenarios.studies.factors import TYRE_TARGETS, apply_factors, axle_factors, build_model
from scenarios.studies.sweep.spec import OCP_SCENARIOS, SweepSpec, load_parameters, one_line

if TYPE_CHECKING:
    from vehicle import Model, VehicleParameters

__all__ = ["evaluate_chunk", "evaluator", "grouped", "base_parameters", "case_groups",
           "vehicle_changes", "registered_scenario_group", "step_steer_group", "step_steer_cases",
           "steady_state_cases", "straight_running", "steer_for_lateral_acceleration",
           "steady_solve", "AUTO_COMPILED_STEADY_CASES",
           "batch_backend",
           "DEFAULT_TIME_STEP_S", "OUTPUT_INTERVAL_S"]

# "auto" solves a chunk's steady states on the compiled residual from this many cases on (a
# first build costs about 4 s, the numpy differences about 1 ms a case, the compiled ones
# 0.3 ms: benchmarks/bench_sweep.py, two-track)
AUTO_COMPILED_STEADY_CASES = 1000
DEFAULT_TIME_STEP_S = 0.005   # the step steer's batch step (benchmarks/bench_sweep.py: accuracy)
OUTPUT_INTERVAL_S = 0.01      # time histories kept for the metrics (interpolated)


# --------------------------------------------------------------------------------------------
# One chunk

def _custom_function(name: str) -> Callable:
    module_name, _, function_name = name.partition(":")
    try:
        module = importlib.import_module(module_name)
        return getattr(module, function_name)
    except (ImportError, AttributeError) as error:
        raise ScenarioError(f"sweep.scenario = {name!r} cannot be imported ({error})") from None


def evaluator(spec: SweepSpec) -> Callable:
    """The function ``f(inputs, spec) -> dict of (M,) metric arrays`` of the spec's scenario."""
    if ":" in spec.scenario:
        return _custom_function(spec.scenario)
    if spec.scenario in OCP_SCENARIOS:
        return _custom_function(OCP_SCENARIOS[spec.scenario])
    if spec.scenario in EVALUATORS:
        return EVALUATORS[spec.scenario]
    return grouped(registered_scenario_group)


def _call(function, spec, inputs, m):
    result = function(inputs, spec)
    if not isinstance(result, dict):
        raise ScenarioError(f"scenario {spec.scenario} returned {type(result).__name__}, "
                            f"not a dict of metric arrays")
    failure = np.asarray(result.pop("failure", np.full(m, "")), dtype=str)
    metrics = {}
    for key, value in result.items():
        array = np.asarray(value, dtype=float)
        if array.shape != (m,):
            raise ScenarioError(f"metric {key} has shape {array.shape}; expected ({m},)")
        metrics[key] = array
    if failure.shape != (m,):
        raise ScenarioError(f"failure reasons have shape {failure.shape}; expected ({m},)")
    return metrics, failure


def evaluate_chunk(spec: SweepSpec, index: int, inputs: dict) -> dict:
    """Evaluate one chunk of cases (all together); returns its columns as numpy arrays.

    If the batch raises, every case is evaluated on its own so that only the failing ones are
    lost: each is recorded with status "failed" and the reason (exception type and message).
    """
    function = evaluator(spec)
    m = len(next(iter(inputs.values())))
    try:
        metrics, failure = _call(function, spec, dict(inputs), m)
    except Exception as error:  # noqa: BLE001 - any failure of a case is recorded, not raised
        if m == 1:
            metrics, failure = {}, np.array([one_line(error)])
        else:
            parts = [evaluate_chunk(spec, index, {k: v[i:i + 1] for k, v in inputs.items()})
                     for i in range(m)]
            keys = [k for part in parts for k in part if k not in ("status", "reason")]
            keys = list(dict.fromkeys(keys))
            metrics = {k: np.concatenate([part.get(k, np.full(1, np.nan)) for part in parts])
                       for k in keys}
            failure = np.concatenate([part["reason"] for part in parts])
    failed = failure != ""
    for key in metrics:
        metrics[key] = np.where(failed, np.nan, metrics[key])
    columns = dict(metrics)
    columns["status"] = np.where(failed, "failed", "ok")
    columns["reason"] = failure.astype(str)
    return columns


# --------------------------------------------------------------------------------------------
# Groups of cases sharing their vehicle parameters

def vehicle_changes(inputs: dict) -> dict:
    """Vehicle field -> values of the ``vehicle.FIELD`` inputs."""
    return {name.partition(".")[2]: values for name, values in inputs.items()
            if name.startswith("vehicle.")}


def base_parameters(spec: SweepSpec) -> VehicleParameters:
    """vehicle.VehicleParameters of the spec with its tyres (no swept changes)."""
    return load_parameters(spec.vehicle, spec.front_tyre, spec.rear_tyre, spec.source)


def case_groups(inputs: dict) -> list[np.ndarray]:
    """Indices of the cases that share their vehicle parameters (one batch each)."""
    changes = vehicle_changes(inputs)
    m = len(next(iter(inputs.values())))
    if not changes:
        return [np.arange(m)]
    keys = np.stack([np.asarray(v, float) for v in changes.values()], axis=1)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    return [np.flatnonzero(inverse.ravel() == g) for g in range(inverse.max() + 1)]


def grouped(function: Callable[..., dict]) -> Callable[[dict, SweepSpec], dict]:
    """Run ``function(parameters, front_factors, rear_factors, inputs, spec) -> dict`` once per
    group of cases sharing vehicle parameters; a group whose parameters are rejected is failed."""
    def evaluate(inputs: dict, spec: SweepSpec) -> dict:
        m = len(next(iter(inputs.values())))
        base = base_parameters(spec)
        out: dict[str, np.ndarray] = {}
        failure = np.full(m, "", dtype=object)
        for index in case_groups(inputs):
            part = {k: np.asarray(v)[index] for k, v in inputs.items()}
            changes = {k: float(v[0]) for k, v in vehicle_changes(part).items()}
            try:
                p = base.replace(**changes) if changes else base
            except Exception as error:  # noqa: BLE001 - a rejected vehicle: those cases fail
                failure[index] = f"bad vehicle parameters: {one_line(error)}"
                continue
            front, rear = axle_factors(part)
            result = function(p, front, rear, part, spec)
            for key, values in result.items():
                if key == "failure":
                    failure[index] = np.asarray(values, dtype=object)
                    continue
                column = out.setdefault(key, np.full(m, np.nan))
                column[index] = values
        out["failure"] = failure.astype(str)
        return out
    return evaluate


# --------------------------------------------------------------------------------------------
# Registered scenarios, case by case

def registered_scenario_group(p, front, rear, part, spec):
    """Any registered vehicle scenario (e.g. braking_in_turn), one case at a time.

    Slower than the batch scenarios (step_steer, steady_state): each case is one ordinary run of
    the scenario with its hypothetical tyres, through scenarios.registry.run (no files written);
    its numeric metrics become the columns. A case that raises is recorded with its reason.
    """
    from scenarios import registry
    m = len(next(iter(part.values())))
    settings = {k: (str(v) if not isinstance(v, str) else v) for k, v in spec.settings.items()}
    settings.setdefault("model", spec.model)
    columns: dict[str, np.ndarray] = {}
    failure = np.full(m, "", dtype=object)
    for j in range(m):
        case_front = {q: np.asarray(v)[j].item() for q, v in front.items()}
        case_rear = {q: np.asarray(v)[j].item() for q, v in rear.items()}
        try:
            setup = registry.Setup(vehicle=p, front_tyre=apply_factors(p.tyre_front, case_front),
                                   rear_tyre=apply_factors(p.tyre_rear, case_rear))
            document, _ = registry.run(spec.scenario, setup, settings)
        except Exception as error:  # noqa: BLE001 - a failing case is recorded, the sweep goes on
            failure[j] = one_line(error)
            continue
        for key, value in document["metrics"].items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                continue
            columns.setdefault(key, np.full(m, np.nan))[j] = float(value)
    columns["failure"] = failure.astype(str)
    return columns


# --------------------------------------------------------------------------------------------
# Batch step steer (ISO 7401)

def straight_running(model: Model, speed_m_s: float, m: int, backend: str = "numpy",
                     shared: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(X0 (n, M), longitudinal force command (M,)): every case's straight running at the speed,
    the steady state with the steer held at 0 (:func:`vehicle.steady_state.solve_batch`; each
    case with its own tyres when they hold arrays). ScenarioError if a case has none.
    backend, shared: as :func:`steady_solve`."""
    state = steady_solve(model, speed_m_s, "steer", np.zeros(m), backend, shared=shared)
    if not state.converged.all():
        raise ScenarioError(f"no straight running at {speed_m_s:g} m/s: "
                            f"{state.reason[~state.converged][0]}")
    return state.x, state.longitudinal_force_n


def steer_for_lateral_acceleration(model: Model, speed_m_s: float, target_m_s2: float,
                                   m: int, backend: str = "numpy", shared: bool = True
                                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steer (M,) [rad], ok (M,), reason (M,)): the road-wheel steer angle of each case's
    steady turn at lateral acceleration target_m_s2 and constant speed
    (:func:`vehicle.steady_state.solve_batch`, natural continuation in two steps from straight
    running; a case fails with "unreachable target: ..." where there is none)."""
    state = steady_solve(model, speed_m_s, "lateral_acceleration",
                         np.full(m, float(target_m_s2)), backend, steps=2, shared=shared)
    return state.steer_angle_rad, state.converged, state.reason


def steady_solve(model: Model, speed_m_s: float, mode: str, values: np.ndarray, backend: str,
                 steps: int = 1, shared: bool = True):
    """:func:`vehicle.steady_state.solve_batch` of a chunk with forward-difference jacobians
    always (a case's numbers then do not depend on whether its chunk's tyres hold arrays): of
    the numpy residual (backend "numpy"), or of the compiled one (``jacobian="compiled"``,
    :mod:`vehicle.compiled.steady`; backend "compiled"). "auto" takes the compiled one where a
    C compiler is found and either its map is built already or the chunk has
    AUTO_COMPILED_STEADY_CASES cases or more and ``shared`` (its model's structure serves the
    sweep's other chunks: no vehicle parameter swept, whose every group would compile anew).
    The two agree to round-off (3e-14 rad in the steer, benchmarks/bench_sweep.py)."""
    from vehicle import steady_state
    from vehicle.compiled import CompiledUnavailable, find_compiler
    from vehicle.compiled.steady import is_built
    compiled = backend == "compiled" or (backend == "auto" and find_compiler() is not None and (
        is_built(model, mode) or (shared and len(values) >= AUTO_COMPILED_STEADY_CASES)))
    if compiled:
        try:
            return steady_state.solve_batch(model, speed_m_s, mode, values, steps=steps,
                                            jacobian="compiled")
        except CompiledUnavailable:
            if backend == "compiled":
                raise
    return steady_state.solve_batch(model, speed_m_s, mode, values, steps=steps,
                                    jacobian="differences")


def step_steer_group(p, front, rear, part, spec):
    """Step steer of one group of cases (shared vehicle parameters), all in one batch."""
    import vehicle
    s = spec.settings
    m = len(next(iter(part.values())))
    speed = s["speed_m_s"]
    model = build_model(p.with_tyres(front=apply_factors(p.tyre_front, front),
                                     rear=apply_factors(p.tyre_rear, rear)), spec.model)
    backend = batch_backend(spec)
    shared = not vehicle_changes(part)          # tyre factors only: one structure, all chunks
    x0, force = straight_running(model, speed, m, backend, shared)
    steer, ok, reason = steer_for_lateral_acceleration(model, speed,
                                                       s["lateral_acceleration_m_s2"], m,
                                                       backend, shared)
    steer = np.where(ok, steer, 0.0)
    t0, ramp = s["steer_start_s"], s["ramp_duration_s"]

    dt = s["time_step_s"] or DEFAULT_TIME_STEP_S
    steps = max(int(round(s["duration_s"] / dt)), 1)
    dt = s["duration_s"] / steps

    def controller(t, x):
        # the integrator holds the input over a step: the steer of the step's midpoint makes
        # that hold second-order accurate on the ramp (the start of the step gives a lag dt/2)
        t_mid = t + 0.5 * dt
        fraction = min(max((t_mid - t0) / ramp, 0.0), 1.0) if ramp > 0 else float(t_mid >= t0)
        return model.control(steer * fraction, force)

    save_every = max(int(round(OUTPUT_INTERVAL_S / dt)), 1)
    # warm-started load transfer (vehicle.simulate_batch): 2 instead of 3 tyre evaluations per
    # wheel and stage, same accuracy against solve_ivp, results independent of the batch size;
    # the spec's backend ("auto": compiled C where a compiler is found, vehicle.compiled)
    result = vehicle.simulate_batch(model, x0, s["duration_s"], dt, controller,
                                    save_every=save_every, warm_start_loads=True,
                                    backend=backend)
    return _step_steer_metrics(result, steer, ok, reason, t0 + 0.5 * ramp)


def batch_backend(spec: SweepSpec) -> str:
    """The spec's integration backend for batch scenarios: ``sweep.backend`` ("auto", "numpy"
    or "compiled", vehicle.simulate_batch; the CLI's --backend overrides it)."""
    return spec.backend


def _step_steer_metrics(result, steer, ok, reason, reference_time_s: float) -> dict:
    """The ISO 7401 columns of a batch step steer (scenarios.analysis.metrics.step_response of
    the yaw rate and the lateral acceleration, times from the steer's 50 % point)."""
    t = np.asarray(result.t)
    yaw = np.asarray(result.states["yaw_rate_rad_s"])
    ay = lateral_acceleration(t, result.states)
    finite = np.isfinite(yaw).all(axis=0) & np.isfinite(ay).all(axis=0)
    yaw_r = step_response(t, yaw, reference_time_s, steady_window_s=0.0)
    ay_r = step_response(t, ay, reference_time_s, steady_window_s=0.0)
    failure = np.where(ok, "", reason).astype(object)
    failure[ok & (~finite | result.failed)] = "integration failed: non-finite state"
    with np.errstate(all="ignore"):
        return {
            "steer_angle_rad": np.where(ok, steer, np.nan),
            "yaw_rate_response_time_s": yaw_r.response_time_s,
            "yaw_rate_peak_response_time_s": yaw_r.peak_response_time_s,
            "yaw_rate_overshoot_ratio": yaw_r.overshoot_ratio,
            "yaw_rate_gain_1_per_s": yaw_r.steady_state / steer,
            "steady_state_yaw_rate_rad_s": yaw_r.steady_state,
            "lateral_acceleration_response_time_s": ay_r.response_time_s,
            "lateral_acceleration_peak_response_time_s": ay_r.peak_response_time_s,
            "lateral_acceleration_overshoot_ratio": ay_r.overshoot_ratio,
            "steady_state_lateral_acceleration_m_s2": ay_r.steady_state,
            "failure": failure,
        }


def step_steer_cases(inputs: dict, spec: SweepSpec) -> dict:
    """Sweep evaluator (scenario = "step_steer"), see StepSteerSettings."""
    return grouped(step_steer_group)(inputs, spec)


def steady_state_cases(inputs: dict, spec: SweepSpec) -> dict:
    """Sweep evaluator (scenario = "steady_state"): the metrics of
    :func:`scenarios.studies.sensitivity.evaluate` per case."""
    # imported here, not at the top: the gallery lists sensitivity's scenario after the sweep's
    from scenarios.studies import sensitivity

    def group(p, front, rear, part, spec_):
        quantities = tuple(k for k in part if k.partition(".")[0] in TYRE_TARGETS)
        equations = sensitivity.cached_equations(p, spec_.model, quantities,
                                                 spec_.settings["speed_m_s"])
        m = len(next(iter(part.values())))
        theta = (np.stack([np.asarray(part[q], float) for q in quantities]) if quantities
                 else np.ones((1, m)))
        values, _, reasons = sensitivity.evaluate(
            equations, theta, spec_.settings["reference_lateral_acceleration_m_s2"])
        values["failure"] = reasons
        return values

    return grouped(group)(inputs, spec)


EVALUATORS: dict[str, Callable] = {"step_steer": step_steer_cases,
                                   "steady_state": steady_state_cases}
