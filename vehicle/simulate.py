"""Integration: scipy solve_ivp, a fixed-step batch integrator, and CasADi's integrators.

* :func:`simulate` — one vehicle with ``scipy.integrate.solve_ivp`` (LSODA by default: the wheel
  spin makes the two-track stiff, and LSODA switches to BDF where it is). The rhs runs on the
  ``math`` backend (four scalar tyre calls per evaluation: the cheapest path, DESIGN.md).
* :func:`simulate_batch` — M vehicles at once, state array (n, M), one rhs call per stage for
  all cases, fixed step. Default method ``"ros2"``: the two-stage linearly implicit Rosenbrock-W
  method ROS2 of Verwer, Spee, Blom & Hundsdorfer (SIAM J. Sci. Comput. 20, 1999), gamma =
  1 + 1/sqrt(2), second order *for any* approximation of the jacobian (a W-method). The jacobian
  is replaced by the sparse estimate the model gives (``rhs_and_jacobian_estimate``): the
  slip-ratio channel sum_i (d rhs/d kappa_i)(d kappa_i/d x) with the tyre's secant slope
  Fx/kappa (always > 0: a sliding wheel or a vehicle sliding to rest cannot overshoot zero slip
  speed), the brake friction's secant slope, cornering-stiffness terms for vy and r. One small
  element-wise LU factorisation per step serves both stages, and the stiff wheel-spin modes
  (eigenvalues of several hundred to 10^4 1/s near standstill) are damped instead of limiting
  the step. With only the diagonal of that estimate the method dropped to first order in the
  stiff regime (the wheel speeds lag their quasi-steady values); the coupling through the slip
  ratio restores second order (tests/vehicle/test_integrators.py). Measured on a 10-s step steer
  of the two-track (25 m/s, 0.03 rad): final state within 1.9e-5 / 7.2e-5 / 2.6e-4 (worst
  component, relative) of a tight reference at dt = 5 / 10 / 20 ms. ``"rk4"`` (classical
  Runge-Kutta) is offered for comparison; it needs dt of a few ms at road speed and far less
  near standstill. The
  inputs are held over each step (zero-order hold at the step's start). Optional
  ``warm_start_loads=True``: the load-transfer loop of each stage starts from the previous
  stage's wheel loads (about a third less work per step; see :func:`simulate_batch`).
* :func:`simulate_casadi` — the same rhs as a CasADi SX expression in a CasADi integrator
  (CVODES by default, BDF with CasADi's exact jacobian); with an input grid the whole grid runs
  in one call (one integrator with the output grid, inputs piecewise constant over its
  intervals): the fastest single-vehicle path. The integrator is built once per model, grid and
  tolerance and cached on the model (building it takes longer than a 10-s run). With a
  feedback controller, one integrator call
  per interval (never one call per rhs evaluation from Python).

A failed integration returns a result with ``status == "failed"`` and a message, never a
traceback from inside scipy or CasADi.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from scipy.integrate import OdeSolver, solve_ivp

from vehicle.errors import VehicleError
from vehicle.batch_linear import linear_solver as _linear_solver

if TYPE_CHECKING:
    import pandas
    from matplotlib.axes import Axes

    from vehicle.model import Model

GAMMA_ROS2 = 1.0 + 1.0 / math.sqrt(2.0)


@dataclass
class SimulationResult:
    """Time histories of one simulation: t [s], states / inputs / outputs as name -> (N,) arrays."""

    model: str
    t: np.ndarray
    states: dict
    inputs: dict
    outputs: dict
    status: str
    message: str
    rhs_evaluations: int = 0
    wall_time_s: float = 0.0

    @property
    def success(self) -> bool:
        return self.status == "success"

    def state_array(self) -> np.ndarray:
        """States as an (n, N) array in the model's order."""
        return np.array(list(self.states.values()))

    def final_state(self) -> np.ndarray:
        return self.state_array()[:, -1]

    def to_columns(self) -> dict:
        """One flat dict of 1-D arrays (time first) for CSV."""
        columns = {"time_s": self.t}
        for group in (self.states, self.inputs, self.outputs):
            for name, values in group.items():
                if name not in columns:
                    columns[name] = np.asarray(values)
        return columns

    def to_pandas(self) -> pandas.DataFrame:
        """A pandas DataFrame: time_s, every state, input and output (pip install
        'magic-formula-vd[pandas]'; vehicle.frames)."""
        from vehicle import frames
        return frames.to_pandas(self)

    def plot(self, ax: Axes | None = None, names: Sequence[str] | None = None,
             **kwargs: Any) -> np.ndarray:
        """Time histories against t, python-control style: by default yaw rate, lateral
        acceleration, sideslip and speed, one axes per unit (angles in degrees); with ``ax=``
        all on that Axes. ``names``: any state, input or output names. Returns the axes array;
        ``kwargs`` go to ``Axes.plot`` (``degrees=False`` keeps radians). vehicle.plots."""
        from vehicle import plots
        return plots.simulation(self, ax=ax, names=names, **kwargs)


@dataclass
class BatchResult:
    """Time histories of M vehicles: t (N,), states / inputs name -> (N, M) arrays; outputs are
    computed on first access (vectorised over all cases)."""

    model_object: Model = field(repr=False)
    t: np.ndarray
    states: dict
    inputs: dict
    status: str
    message: str
    failed: np.ndarray            # (M,) bool: the cases whose state became non-finite
    final_state: np.ndarray       # (n, M)
    rhs_evaluations: int = 0
    wall_time_s: float = 0.0
    _outputs: dict | None = field(default=None, repr=False)
    backend: str = "numpy"        # which path ran: "numpy" or "compiled"
    backend_reason: str = ""      # why: e.g. the reason the compiled path was not available
    build_time_s: float = 0.0     # generating + compiling the compiled step in this call

    @property
    def model(self) -> str:
        return self.model_object.name

    @property
    def outputs(self) -> dict:
        if self._outputs is None:
            m = self.model_object
            x = np.array([self.states[n] for n in m.state_names])   # (n, N, M)
            u = np.array([self.inputs[n] for n in m.input_names])
            with np.errstate(all="ignore"):
                self._outputs = m.outputs(x, u)
        return self._outputs

    @property
    def success(self) -> bool:
        return self.status == "success"

    def to_pandas(self, cases: Mapping[str, Any] | None = None) -> pandas.DataFrame:
        """Long format: case, the cases= values (name -> (M,)), time_s, every state, input,
        output (vehicle.frames)."""
        from vehicle import frames
        return frames.to_pandas(self, cases)

    def plot(self, ax: Axes | None = None, names: Sequence[str] | None = None,
             cases: Sequence[Any] | Mapping[str, Any] | None = None,
             max_cases: int | None = None, **kwargs: Any) -> np.ndarray:
        """As :meth:`SimulationResult.plot`, one line per case (a colour per case on every
        axes); ``cases``: a label per case or name -> (M,) values, as for :meth:`to_pandas`;
        at most ``max_cases`` (default vehicle.plots.MAX_CASES) cases drawn, with a note
        saying so. vehicle.plots.batch."""
        from vehicle import plots
        return plots.batch(self, ax=ax, names=names, cases=cases, max_cases=max_cases,
                           **kwargs)


class _Abort(Exception):
    pass


def _controller_function(model, controller):
    if callable(controller):
        return controller
    u = np.asarray(controller, dtype=float)
    if u.shape[:1] != (model.n_inputs,):
        raise VehicleError(f"constant input has shape {u.shape}; expected ({model.n_inputs},) "
                           f"inputs {model.input_names}")
    return lambda t, x: u


SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")   # scipy's list
CASADI_SOLVERS = ("cvodes", "idas", "rk", "collocation")


def _check_x0(model, x0, batch=False):
    """x0 as a float array of the model's shape with finite entries, else VehicleError."""
    try:
        x = np.array(x0, dtype=float)
    except (TypeError, ValueError):
        raise VehicleError(f"x0 = {x0!r}; expected numbers, the states {model.state_names}") \
            from None
    if batch and x.ndim == 1:
        x = x[:, None]
    expected = f"({model.n_states}, M)" if batch else f"({model.n_states},)"
    if (x.ndim != (2 if batch else 1)) or x.shape[0] != model.n_states:
        raise VehicleError(f"x0 has shape {np.shape(x0)}; expected {expected} states "
                           f"{model.state_names}")
    bad = ~np.isfinite(x)
    if bad.any():
        row = int(np.argwhere(bad)[0][0])
        raise VehicleError(f"x0 has the non-finite value {float(x[bad].ravel()[0])!r} in state "
                           f"{model.state_names[row]!r}; expected finite values in SI units")
    return x


def _check_controller(model, control, x0, t0=0.0, batch_size=None):
    """Call the controller once at (t0, x0) before integrating: VehicleError naming the problem
    if it raises a VehicleError or returns an input of the wrong shape."""
    try:
        u = np.asarray(control(t0, x0), dtype=float)
    except (TypeError, ValueError) as error:
        raise VehicleError(f"controller(t={t0:g} s, x0) did not return numbers: {error}") \
            from None
    m = model.n_inputs
    allowed = [(m,)] if batch_size is None else [(m,), (m, batch_size)]
    if u.shape not in allowed:
        raise VehicleError(f"controller(t={t0:g} s, x0) returned shape {u.shape}; expected "
                           f"{' or '.join(str(a) for a in allowed)} inputs {model.input_names}")


def _check_tolerances(rtol, atol):
    for name, value in (("rtol", rtol), ("atol", atol)):
        if not (np.all(np.isfinite(value)) and np.all(np.asarray(value) > 0)):
            raise VehicleError(f"{name} = {value!r}; expected a finite tolerance > 0")


def _histories(model, t, x, u):
    states = {name: x[i] for i, name in enumerate(model.state_names)}
    inputs = {name: u[i] for i, name in enumerate(model.input_names)}
    with np.errstate(all="ignore"):
        outputs = model.outputs(x, u) if x.shape[-1] else {}
    return states, inputs, outputs


def _failed(model, message, t=None, x=None, u=None, evaluations=0, wall=0.0):
    n, m = model.n_states, model.n_inputs
    t = np.zeros(0) if t is None else t
    x = np.zeros((n, 0)) if x is None else x
    u = np.zeros((m, 0)) if u is None else u
    states = {name: x[i] for i, name in enumerate(model.state_names)}
    inputs = {name: u[i] for i, name in enumerate(model.input_names)}
    return SimulationResult(model.name, t, states, inputs, {}, "failed", message, evaluations,
                            wall)


def simulate(model: Model, x0: np.ndarray, t_end: float,
             controller: Callable[[float, np.ndarray], npt.ArrayLike] | npt.ArrayLike,
             method: str = "LSODA", rtol: float = 1e-8, atol: float = 1e-8,
             max_step: float = np.inf, t_eval: npt.ArrayLike | None = None,
             output_dt: float = 0.01) -> SimulationResult:
    """Integrate one vehicle from x0 over [0, t_end] with scipy.integrate.solve_ivp.

    controller(t, x) -> u (numpy, shape (m,)) or a constant input array. t_eval defaults to a
    grid of output_dt. Caller mistakes are checked before integrating and raise VehicleError
    (a method not in scipy's list, x0 of the wrong shape or not finite, a controller whose
    output at (0, x0) has the wrong shape, bad tolerances or t_eval). Failures during the
    integration (solver failure, non-finite state, an exception in the controller or the rhs)
    return status "failed" with a message.
    """
    start = time.perf_counter()
    x0 = _check_x0(model, x0)
    if not (np.isfinite(t_end) and t_end > 0):
        raise VehicleError(f"t_end = {t_end!r} s; expected a finite time > 0 s")
    if isinstance(method, str):
        if method not in SOLVE_IVP_METHODS:
            raise VehicleError(f"method = {method!r}; expected one of scipy solve_ivp's "
                               f"{SOLVE_IVP_METHODS} (or an OdeSolver class)")
    elif not (isinstance(method, type) and issubclass(method, OdeSolver)):
        raise VehicleError(f"method = {method!r}; expected one of {SOLVE_IVP_METHODS} or a "
                           f"scipy.integrate.OdeSolver subclass")
    _check_tolerances(rtol, atol)
    if not max_step > 0:
        raise VehicleError(f"max_step = {max_step!r} s; expected > 0 s")
    control = _controller_function(model, controller)
    _check_controller(model, control, x0)
    if t_eval is None:
        if not (np.isfinite(output_dt) and output_dt > 0):
            raise VehicleError(f"output_dt = {output_dt!r} s; expected a finite step > 0 s")
        count = max(int(round(t_end / output_dt)), 1)
        t_eval = np.linspace(0.0, t_end, count + 1)
    t_eval = np.asarray(t_eval, dtype=float)
    if (t_eval.ndim != 1 or not np.all(np.isfinite(t_eval)) or np.any(np.diff(t_eval) < 0)
            or (t_eval.size and (t_eval[0] < 0.0 or t_eval[-1] > t_end))):
        raise VehicleError(f"t_eval must be a sorted 1-D array of times in [0, {t_end!r}] s")
    calls = [0]

    def fun(t, x):
        calls[0] += 1
        u = control(t, x)
        dx = model.rhs(x, u)
        if not np.all(np.isfinite(dx)):
            raise _Abort(f"non-finite state derivative at t = {t:.6g} s")
        return dx

    try:
        with np.errstate(all="ignore"):
            solution = solve_ivp(fun, (0.0, float(t_end)), x0, method=method, rtol=rtol,
                                 atol=atol, max_step=max_step, t_eval=t_eval)
    except _Abort as error:
        return _failed(model, str(error), evaluations=calls[0],
                       wall=time.perf_counter() - start)
    except Exception as error:   # noqa: BLE001 - reported, not raised (contract)
        return _failed(model, f"{type(error).__name__}: {error}", evaluations=calls[0],
                       wall=time.perf_counter() - start)
    t, x = solution.t, solution.y
    try:
        u = np.array([np.asarray(control(tk, x[:, k]), dtype=float) for k, tk in enumerate(t)]
                     ).T.reshape(model.n_inputs, len(t))
    except Exception as error:  # noqa: BLE001
        return _failed(model, f"controller failed: {error}", t, x, None, calls[0])
    status = "success" if solution.status == 0 and np.all(np.isfinite(x)) else "failed"
    message = solution.message if status == "success" or solution.status != 0 else \
        "non-finite state"
    states, inputs, outputs = _histories(model, t, x, u)
    return SimulationResult(model.name, t, states, inputs, outputs, status, str(message),
                            calls[0], time.perf_counter() - start)


# --------------------------------------------------------------------------- batch


BATCH_BACKENDS = ("auto", "numpy", "compiled")
# "auto" compiles when the batch is at least this many case-steps (below it numpy finishes
# before a first compilation would; a library already built in this process is always used)
AUTO_COMPILE_MIN_CASE_STEPS = 200_000


def simulate_batch(model: Model, x0: np.ndarray, t_end: float, dt: float,
                   controller: Callable[[float, np.ndarray], npt.ArrayLike] | npt.ArrayLike | None,
                   method: str = "ros2", save_every: int = 1, warm_start_loads: bool = False,
                   backend: str = "auto", input_steps: np.ndarray | None = None,
                   threads: int | None = None) -> BatchResult:
    """Advance M vehicles (x0: (n, M)) with a fixed step dt [s] to t_end [s].

    controller(t, X) -> U with X (n, M) and U (m, M) or (m,), or a constant input array; or
    None with ``input_steps`` (steps, m) or (steps, m, M): the input held over each step, known
    in advance (open loop; the compiled path then takes every step in one call). One rhs
    call per stage for all cases: "ros2" (default, 2 calls a step, see the module docstring) or
    "rk4" (4 calls). Every save_every-th step is stored (and always the last).

    backend: "numpy" (the equations on arrays, here), "compiled" (the same steps generated as C
    from the model's equations and compiled once, :mod:`vehicle.compiled`; VehicleError if that
    cannot be had) or "auto" (default): compiled when it is available and the batch is large
    enough to repay a first compilation (AUTO_COMPILE_MIN_CASE_STEPS, or the library is already
    loaded), numpy otherwise; a compiled path that was wanted but is unavailable falls back to
    numpy with a RuntimeWarning. ``result.backend`` says which ran, ``result.backend_reason``
    why, ``result.build_time_s`` the generation and compilation time spent in this call
    (0 when the library came from the cache). The two paths agree to rounding (1e-10 relative
    over a 5-s manoeuvre, tests/vehicle/test_compiled.py). threads: cores for the compiled path
    (default: all available, VEHICLE_COMPILED_THREADS).

    warm_start_loads (ros2, models with ``supports_warm_start``; default False): each stage's
    load-transfer loop starts from the wheel loads solved at the previous stage and takes one
    step (2 tyre evaluations per wheel instead of 3), the first stage of all from the model's
    own guess and count: about a third less work per step. The loads then lag the exact
    quasi-static solve by a fraction of their change over a stage (the loop's fixed point is
    the same); benchmarks/bench_vehicle.py measures the accuracy of both against tight
    solve_ivp runs. Element-wise like the rest: a case's result does not depend on M.
    """
    start = time.perf_counter()
    x = _check_x0(model, x0, batch=True)
    if not dt > 0 or not t_end > 0:
        raise VehicleError(f"dt = {dt!r} s, t_end = {t_end!r} s; expected both > 0 s")
    steps = int(round(t_end / dt))
    if steps < 1 or abs(steps * dt - t_end) > 1e-9 * max(1.0, t_end):
        raise VehicleError(f"t_end = {t_end!r} s is not a whole number of steps dt = {dt!r} s")
    if method not in ("ros2", "rk4"):
        raise VehicleError(f"method = {method!r}; expected 'ros2' or 'rk4'")
    if backend not in BATCH_BACKENDS:
        raise VehicleError(f"backend = {backend!r}; expected one of {BATCH_BACKENDS}")
    save_every = max(int(save_every), 1)
    M = x.shape[1]
    if input_steps is not None:
        if controller is not None:
            raise VehicleError("give either controller or input_steps, not both")
        input_steps = np.asarray(input_steps, dtype=float)
        if input_steps.shape[:2] != (steps, model.n_inputs) or input_steps.ndim not in (2, 3) \
                or (input_steps.ndim == 3 and input_steps.shape[2] not in (1, M)):
            raise VehicleError(f"input_steps has shape {input_steps.shape}; expected ({steps}, "
                               f"{model.n_inputs}) or ({steps}, {model.n_inputs}, {M}): one "
                               f"input per step, inputs {model.input_names}")
        if not np.all(np.isfinite(input_steps)):
            raise VehicleError("input_steps holds non-finite values")
        schedule = input_steps

        def control(t, x):
            k = min(int(round(t / dt)), steps - 1)
            return schedule[k]
    else:
        if controller is None:
            raise VehicleError("controller is None; give a controller or input_steps")
        control = _controller_function(model, controller)
    _check_controller(model, control, x, batch_size=M)
    compiled, reason = _compiled_integrator(model, backend, method, warm_start_loads, M,
                                            steps)
    if compiled is not None:
        return _simulate_compiled(compiled, model, x, steps, dt, control, input_steps,
                                  save_every, method, start, reason, threads)
    saved_t, saved_x, saved_u = [], [], []
    evaluations = 0

    def command(t, x):
        u = np.asarray(control(t, x), dtype=float)
        if u.ndim == 1:
            u = np.repeat(u[:, None], M, axis=1)
        return u

    scalar = M == 1 and not model.tyres_are_batch
    warm = bool(warm_start_loads) and method == "ros2" and model.supports_warm_start
    loads = [None]             # the warm start: the wheel loads of the last stage

    def stage(x, u, jacobian):
        """(f, entries, loads) of model.batch_stage, warm-started from the last stage."""
        start_loads = loads[0]
        iterations = None if start_loads is None else 1
        if scalar:
            f, entries, new = model.batch_stage(x[:, 0], u[:, 0], jacobian, start_loads,
                                                iterations)
            f = f[:, None]
        else:
            f, entries, new = model.batch_stage(x, u, jacobian, start_loads, iterations)
        loads[0] = new
        return f, entries

    def rhs(x, u):
        if warm:
            return stage(x, u, False)[0]
        if scalar:
            return model.rhs(x[:, 0], u[:, 0])[:, None]
        return model.rhs(x, u)

    def solver(x, u, h):
        """(f(x), z -> W^-1 z) with W = I - h J for the model's sparse jacobian estimate J:
        Gaussian elimination over the few states the estimate touches, element-wise over the
        batch (no pivoting: W's diagonal is >= 1 for the models' estimates, which damp), the
        factors reused by both stages."""
        if warm:
            f, entries = stage(x, u, True)
        elif scalar:
            f, entries = model.rhs_and_jacobian_estimate(x[:, 0], u[:, 0])
            f = f[:, None]
        else:
            f, entries = model.rhs_and_jacobian_estimate(x, u)
        return f, _linear_solver(entries, h)

    with np.errstate(all="ignore"):
        for k in range(steps):
            t = k * dt
            u = command(t, x)
            if k % save_every == 0:
                saved_t.append(t)
                saved_x.append(x.copy())
                saved_u.append(u)
            if method == "ros2":
                f0, solve = solver(x, u, GAMMA_ROS2 * dt)
                k1 = solve(f0)
                f1 = rhs(x + dt * k1, u)
                k2 = solve(f1 - 2.0 * k1)
                x = x + (1.5 * dt) * k1 + (0.5 * dt) * k2
                evaluations += 2
            else:
                k1 = rhs(x, u)
                k2 = rhs(x + 0.5 * dt * k1, u)
                k3 = rhs(x + 0.5 * dt * k2, u)
                k4 = rhs(x + dt * k3, u)
                x = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
                evaluations += 4
        t = steps * dt
        u = command(t, x)
    saved_t.append(t)
    saved_x.append(x.copy())
    saved_u.append(u)
    failed = ~np.all(np.isfinite(x), axis=0)
    X = np.array(saved_x)          # (N, n, M)
    U = np.array(saved_u)
    states = {name: X[:, i, :] for i, name in enumerate(model.state_names)}
    inputs = {name: U[:, i, :] for i, name in enumerate(model.input_names)}
    status = "failed" if failed.any() else "success"
    message = (f"{int(failed.sum())} of {M} cases became non-finite" if failed.any()
               else f"{steps} steps of {dt:g} s ({method})")
    return BatchResult(model, np.array(saved_t), states, inputs, status, message, failed, x,
                       evaluations, time.perf_counter() - start, backend="numpy",
                       backend_reason=reason)


def _compiled_integrator(model, backend, method, warm, cases, steps):
    """(compiled integrator or None, reason) for simulate_batch's backend choice."""
    if backend == "numpy":
        return None, "backend='numpy' asked for"
    from vehicle import compiled
    if backend == "auto":
        built = compiled.is_loaded(model, method, warm, cases)
        if not built and cases * steps < AUTO_COMPILE_MIN_CASE_STEPS:
            return None, (f"auto: {cases * steps} case-steps, below the "
                          f"{AUTO_COMPILE_MIN_CASE_STEPS} that repay a compilation")
    try:
        integrator = compiled.integrator(model, method, warm, cases=cases)
    except compiled.CompiledUnavailable as error:
        if backend == "compiled":
            raise VehicleError(f"backend='compiled' is not available: {error}") from None
        import warnings
        warnings.warn(f"simulate_batch: the compiled path is not available ({error}); "
                      f"running numpy", RuntimeWarning, stacklevel=3)
        return None, f"compiled path not available: {error}"
    return integrator, f"{backend}: compiled C, {integrator.width} lanes"


def _simulate_compiled(integrator, model, x, steps, dt, control, input_steps, save_every,
                       method, start, reason, threads):
    """simulate_batch on the compiled step (same steps, saves and result as numpy)."""
    build_time = integrator.take_build_time()
    M = x.shape[1]
    n, m = model.n_states, model.n_inputs
    saved_t = [k * dt for k in range(0, steps, save_every)] + [steps * dt]
    with np.errstate(all="ignore"):
        if input_steps is not None:
            X, x = integrator.run(x, input_steps, dt, save_every, threads)
            kept = list(range(0, steps, save_every)) + [steps - 1]
            U = input_steps[kept].reshape(len(kept), m, -1)
            U = np.ascontiguousarray(np.broadcast_to(U, (len(kept), m, M)))
        else:
            step = integrator.stepper(M, dt, threads)
            saved_x, saved_u = [], []
            for k in range(steps):
                u = np.asarray(control(k * dt, x), dtype=float)
                if u.ndim == 1:
                    u = np.repeat(u[:, None], M, axis=1)
                if k % save_every == 0:
                    saved_x.append(x)
                    saved_u.append(u)
                x = step(x, u, k == 0)
            u = np.asarray(control(steps * dt, x), dtype=float)
            if u.ndim == 1:
                u = np.repeat(u[:, None], M, axis=1)
            saved_x.append(x)
            saved_u.append(u)
            X, U = np.array(saved_x), np.array(saved_u)
    failed = ~np.all(np.isfinite(x), axis=0)
    states = {name: X[:, i, :] for i, name in enumerate(model.state_names)}
    inputs = {name: U[:, i, :] for i, name in enumerate(model.input_names)}
    status = "failed" if failed.any() else "success"
    message = (f"{int(failed.sum())} of {M} cases became non-finite" if failed.any()
               else f"{steps} steps of {dt:g} s ({method}, compiled)")
    evaluations = steps * (2 if method == "ros2" else 4)
    return BatchResult(model, np.array(saved_t), states, inputs, status, message, failed,
                       np.ascontiguousarray(x), evaluations, time.perf_counter() - start,
                       backend="compiled", backend_reason=reason, build_time_s=build_time)




def _casadi_integrator(model, solver, t_grid, rtol, atol, options):
    """One CasADi integrator over the whole output grid, the inputs piecewise constant over its
    intervals (CasADi >= 3.6: dae "u", one column per interval)."""
    import casadi as ca
    key = ("grid", solver, t_grid.tobytes(), rtol, atol, repr(sorted((options or {}).items())))
    cache = model.__dict__.setdefault("_casadi_integrators", {})
    if key not in cache:
        x = ca.SX.sym("x", model.n_states)
        u = ca.SX.sym("u", model.n_inputs)
        opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 100000}
        opts.update(options or {})
        if len(cache) > 16:          # a few recent grids per model
            cache.pop(next(iter(cache)))
        cache[key] = ca.integrator("grid", solver, {"x": x, "u": u, "ode": model.rhs(x, u)},
                                   float(t_grid[0]), [float(t) for t in t_grid[1:]], opts)
    return cache[key]


def _casadi_step(model, solver, rtol, atol, options):
    """An integrator over [0, 1] in scaled time with p = (u, interval length)."""
    import casadi as ca
    key = ("step", solver, rtol, atol, repr(sorted((options or {}).items())))
    cache = model.__dict__.setdefault("_casadi_integrators", {})
    if key not in cache:
        x = ca.SX.sym("x", model.n_states)
        u = ca.SX.sym("u", model.n_inputs)
        duration = ca.SX.sym("duration")
        ode = duration * model.rhs(x, u)
        opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 100000}
        opts.update(options or {})
        cache[key] = ca.integrator("step", solver, {"x": x, "p": ca.vertcat(u, duration),
                                                    "ode": ode}, 0.0, 1.0, opts)
    return cache[key]


def simulate_casadi(model: Model, x0: np.ndarray, t_grid: npt.ArrayLike,
                    controller: Callable[[float, np.ndarray], npt.ArrayLike] | None = None,
                    u_grid: np.ndarray | None = None, solver: str = "cvodes",
                    rtol: float = 1e-10, atol: float = 1e-10,
                    options: dict[str, Any] | None = None) -> SimulationResult:
    """Integrate with a CasADi integrator (cvodes or idas) over t_grid [s].

    Either u_grid (m, N-1) or (m, N) — inputs held over each interval, the whole grid run in one
    call — or controller(t, x) -> u evaluated at each interval's start (one integrator call per
    interval). Errors inside CasADi return status "failed" with its message.
    """
    start = time.perf_counter()
    t_grid = np.asarray(t_grid, dtype=float)
    x0 = _check_x0(model, x0)
    if (t_grid.ndim != 1 or len(t_grid) < 2 or not np.all(np.isfinite(t_grid))
            or np.any(np.diff(t_grid) <= 0)):
        raise VehicleError("t_grid must be an increasing 1-D array of at least two finite "
                           "times in s")
    if (controller is None) == (u_grid is None):
        raise VehicleError("give exactly one of controller and u_grid")
    if solver not in CASADI_SOLVERS:
        raise VehicleError(f"solver = {solver!r}; expected one of CasADi's {CASADI_SOLVERS}")
    _check_tolerances(rtol, atol)
    if controller is not None:
        _check_controller(model, _controller_function(model, controller), x0, t_grid[0])
    intervals = len(t_grid) - 1
    durations = np.diff(t_grid)
    try:
        if u_grid is not None:
            u_grid = np.asarray(u_grid, dtype=float)
            if u_grid.ndim == 1:
                u_grid = np.repeat(u_grid[:, None], intervals, axis=1)
            if u_grid.shape[0] != model.n_inputs or u_grid.shape[1] not in (intervals,
                                                                           intervals + 1):
                raise VehicleError(f"u_grid has shape {u_grid.shape}; expected "
                                   f"({model.n_inputs}, {intervals}) or "
                                   f"({model.n_inputs}, {intervals + 1})")
            u_held = u_grid[:, :intervals]
            run = _casadi_integrator(model, solver, t_grid, rtol, atol, options)
            xf = np.array(run(x0=x0, u=u_held)["xf"]).reshape(model.n_states, intervals)
            x = np.hstack([x0[:, None], xf])
            u = np.hstack([u_held, u_held[:, -1:]]) if u_grid.shape[1] == intervals else u_grid
        else:
            control = _controller_function(model, controller)
            step = _casadi_step(model, solver, rtol, atol, options)
            x = np.zeros((model.n_states, intervals + 1))
            u = np.zeros((model.n_inputs, intervals + 1))
            x[:, 0] = x0
            for k in range(intervals):
                u[:, k] = np.asarray(control(t_grid[k], x[:, k]), dtype=float)
                x[:, k + 1] = np.array(step(x0=x[:, k], p=np.append(u[:, k], durations[k]))
                                       ["xf"]).ravel()
            u[:, -1] = np.asarray(control(t_grid[-1], x[:, -1]), dtype=float)
    except VehicleError:
        raise
    except Exception as error:  # noqa: BLE001 - reported, not raised (contract)
        return _failed(model, f"CasADi {solver}: {error}".strip(),
                       wall=time.perf_counter() - start)
    if not np.all(np.isfinite(x)):
        return _failed(model, "non-finite state", t_grid, x, u,
                       wall=time.perf_counter() - start)
    states, inputs, outputs = _histories(model, t_grid, x, u)
    return SimulationResult(model.name, t_grid, states, inputs, outputs, "success",
                            f"CasADi {solver} over {intervals} intervals", 0,
                            time.perf_counter() - start)
