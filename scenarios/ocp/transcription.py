"""Minimum-time optimal control along a road, over CasADi ``Opti``: the transcription of a
:class:`~scenarios.ocp.problem.Problem` into an NLP, its solution and an independent check.

The problem (road, curvilinear vehicle model, transcription, bounds, weights, solver options) is
stated in :mod:`scenarios.ocp.problem`. :func:`build` formulates the NLP in named steps: the
road's mesh, the one-interval equations (collocation or multiple shooting), the decision
variables stage by stage, the dynamics mapped over the intervals, the constraints in stage order,
the cost, the initial guess and the solver with its options.

The spatial form dx/ds = (dx/dt)/(ds/dt), dt/ds = 1/(ds/dt) turns the free final time into a fixed
horizon in s (Lot & Biral 2014; Perantoni & Limebeer 2014, "Optimal control for a Formula One
car with variable parameters", Vehicle System Dynamics 52(5)); the manoeuvre time is the
quadrature of dt/ds.

Scaling: decision variables are x/x_scale and u/u_scale; collocation (and shooting) residuals
are divided by x_scale; path constraints are written by the model in normalised form.

:func:`solve` returns an :class:`OCPResult` (states at the mesh, controls per interval, time,
solver status, iterations, timings, the worst constraint violation and its name) that the plots in
:mod:`scenarios.ocp.plots` understand.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

import casadi as ca

from scenarios.ocp.problem import (CurvilinearModel, OCPError, Problem, Road, SolverOptions,
                                   Transcription, scaled_state_bounds)

__all__ = ["OCPResult", "Built", "build", "solve", "collocation_coefficients",
           "simulate_controls", "with_guess", "simulated_guess"]



# --------------------------------------------------------------------------------------------
# result
# --------------------------------------------------------------------------------------------
@dataclass
class OCPResult:
    """The solution (or the last iterate when the solver failed) of a :class:`Problem`.

    s_m (N+1,) mesh arc length; time_s (N+1,) time at the mesh points; states: name -> (N+1,);
    controls: name -> (N,) piecewise constant on [s_k, s_k+1); s_points_m / states_points: the
    collocation (or shooting start) points where path constraints hold; outputs: name -> values
    at those points (from the model's outputs); path: name -> normalised constraint values there.
    """

    model_name: str
    transcription: str
    solver: str
    road: Road
    s_m: np.ndarray
    time_s: np.ndarray
    states: dict
    controls: dict
    curvature_1_m: np.ndarray
    s_points_m: np.ndarray
    states_points: dict
    controls_points: dict
    outputs: dict
    path: dict
    manoeuvre_time_s: float
    objective_s: float
    success: bool
    status: str
    iterations: int
    solve_time_s: float
    build_time_s: float
    constraint_violation: float
    worst_constraint: str
    n_variables: int
    n_constraints: int
    raw: dict | None = None       # the solver's x, lam_g, lam_x (a warm start for the same build)
    parameters: dict = field(default_factory=dict)   # the model's NLP parameters of this solve
    evaluation: str = "casadi"    # how the NLP functions were evaluated (condensed: compiled C)

    def metrics(self) -> dict:
        """Named results, units last; ``max_constraint_violation_ratio`` is the largest excess
        of any constraint row over its bounds. Every row is written in the scaled variables
        (x / x_scale, u / u_scale; path constraints normalised by the model), so it is a ratio
        to the scale of the row's quantity; ``worst_constraint`` names the row."""
        return {
            "manoeuvre_time_s": self.manoeuvre_time_s,
            "objective_s": self.objective_s,
            "solver_iteration_count": self.iterations,
            "solve_time_s": self.solve_time_s,
            "build_time_s": self.build_time_s,
            "solver_status": self.status,
            "max_constraint_violation_ratio": self.constraint_violation,
            "worst_constraint": self.worst_constraint,
            "n_variables": self.n_variables,
            "n_constraints": self.n_constraints,
        }

    def report(self) -> str:
        """One paragraph for a human: status, iterations, the worst constraint."""
        word = "solved" if self.success else "FAILED"
        return (f"{self.model_name} [{self.transcription}, {self.solver}] {word}: status "
                f"{self.status!r} after {self.iterations} iterations, T = {self.manoeuvre_time_s:.6f} s, "
                f"J = {self.objective_s:.6f} s, worst constraint {self.worst_constraint} "
                f"(violation {self.constraint_violation:.3g}), solve {self.solve_time_s:.3f} s, "
                f"build {self.build_time_s:.3f} s")

    def to_columns(self) -> dict:
        """Mesh-point histories as 1-D arrays (controls held: the value on the following
        interval, the last repeated)."""
        columns = {"arc_length_m": self.s_m, "time_s": self.time_s}
        columns.update({name: values for name, values in self.states.items()})
        for name, values in self.controls.items():
            columns[name] = np.append(values, values[-1])
        return columns


# --------------------------------------------------------------------------------------------
# transcription
# --------------------------------------------------------------------------------------------
def collocation_coefficients(degree: int, scheme: str):
    """tau (d+1,), C (d+1, d+1) derivative, D (d+1,) continuity and B (d+1,) quadrature
    coefficients of Lagrange collocation on [0, 1] (the construction of CasADi's
    direct_collocation.py example; Biegler, Nonlinear Programming, SIAM 2010, ch. 10)."""
    tau = np.append(0.0, ca.collocation_points(degree, scheme))
    C = np.zeros((degree + 1, degree + 1))
    D = np.zeros(degree + 1)
    B = np.zeros(degree + 1)
    for j in range(degree + 1):
        p = np.poly1d([1.0])
        for r in range(degree + 1):
            if r != j:
                p *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        D[j] = p(1.0)
        dp = np.polyder(p)
        for r in range(degree + 1):
            C[j, r] = dp(tau[r])
        B[j] = np.polyint(p)(1.0)
    return tau, C, D, B


def _guess(problem: Problem, name: str, count: int, mesh_values: bool):
    value = problem.initial_guess.get(name, 0.0)
    array = np.asarray(value, float)
    if array.ndim == 0:
        return np.full(count, float(array))
    if array.shape != (count,):
        kind = "mesh points (N+1)" if mesh_values else "intervals (N)"
        raise OCPError(f"initial_guess[{name!r}] has shape {array.shape}; expected ({count},) "
                       f"values at the {kind}")
    return array


def _scales(problem: Problem):
    model = problem.model
    xs = np.asarray(model.state_scale if model.state_scale else np.ones(model.n_states), float)
    us = np.asarray(model.control_scale if model.control_scale else np.ones(model.n_controls), float)
    if xs.shape != (model.n_states,) or us.shape != (model.n_controls,) or np.any(xs <= 0) or np.any(us <= 0):
        raise OCPError(f"{model.name}: state_scale needs {model.n_states} and control_scale "
                       f"{model.n_controls} positive entries")
    return xs, us


@dataclass
class Built:
    """An NLP ready to solve: the Opti formulation, the nlpsol, the numeric bounds and guess."""

    problem: Problem
    options: SolverOptions
    opti: ca.Opti | None          # None for the condensed NLP
    solver: ca.Function
    x0: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    unpack: Any                   # ca.Function (Opti) or Condensed.unpack(x, theta)
    rows: list  # the name of every constraint row, in the order of g
    mesh: np.ndarray
    curvature: np.ndarray
    build_time_s: float
    tau: np.ndarray | None
    # condensed collocation only (scenarios.ocp.condensed): variable bounds, their names, and
    # the condensed NLP with its solver; None for the Opti formulation
    lbx: np.ndarray | None = None
    ubx: np.ndarray | None = None
    variable_names: list | None = None
    condensed: Any = None



def build(problem: Problem, options: SolverOptions = SolverOptions()) -> Built:
    """Formulate the NLP with Opti and create the solver (the timed "construction").

    Variables and constraints are laid out stage by stage, as FATROP's structure detection
    needs: [x_0, u_0, x_1, u_1, ..., x_N] where u_k holds the interval's collocation states and
    controls, and g = [gap_0, path_0, gap_1, path_1, ..., path_N]. The interval equations are one
    SX function mapped over the N intervals, so that expansion to SX stays cheap. For FATROP the
    control-rate penalty (which couples u_k-1 and u_k) is made stage-wise by memory states
    z_k = u_k-1 (same optimum; N - 1 more variables per penalised control).
    """
    start = time.perf_counter()
    problem.check()
    xs, us = _scales(problem)
    mesh, curvature = problem.road.mesh(problem.intervals)                    # road
    if problem.transcription.condensed:
        return _build_condensed(problem, options, xs, us, mesh, curvature, start)
    rate_index = [problem.model.control_names.index(n) for n in problem.control_rate_weights]
    memory = len(rate_index) if options.solver == "fatrop" else 0
    interval = _interval(problem.model, problem.transcription, xs,
                         problem.parameter_vector())                           # one interval
    opti = ca.Opti()
    v = _variables(opti, problem, xs, us, memory)                             # variables
    dynamics = _dynamics(interval, v, curvature, np.diff(mesh))               # dynamics
    g, lbg, ubg, names = _constraints(problem, interval, v, dynamics, xs, us, rate_index)
    opti.subject_to(opti.bounded(lbg, g, ubg))
    objective, time_total = _cost(problem, v, dynamics, us, rate_index, np.diff(mesh))
    opti.minimize(objective)
    _set_initial_guess(opti, problem, interval, v, xs, us, rate_index)
    x0 = np.array(opti.value(opti.x, opti.initial())).ravel()
    solver = _nlpsol({"x": opti.x, "f": opti.f, "g": opti.g}, options, lbg == ubg)  # solver
    lbg_opti = np.array(ca.evalf(opti.lbg)).ravel()
    ubg_opti = np.array(ca.evalf(opti.ubg)).ravel()
    if lbg_opti.size != lbg.size:  # pragma: no cover - guards the bookkeeping above
        raise OCPError("internal: constraint bookkeeping does not match Opti")
    pieces = [v.X_all, v.U_all, dynamics.dt_all, objective, time_total]
    if v.Xc_all is not None:
        pieces.append(v.Xc_all)
    unpack = ca.Function("unpack", [opti.x], pieces + [opti.g])
    return Built(problem, options, opti, solver, x0, lbg_opti, ubg_opti, unpack, names, mesh,
                 curvature, time.perf_counter() - start, interval.tau)


def _build_condensed(problem, options, xs, us, mesh, curvature, start) -> Built:
    """The condensed collocation NLP (scenarios.ocp.condensed): variables x_k, u_k only."""
    from scenarios.ocp import condensed

    tr = problem.transcription
    collocation = collocation_coefficients(tr.degree, tr.scheme)
    made = condensed.build(problem, options, xs, us, mesh, curvature, collocation,
                           options.evaluation)
    nlp = made.nlp
    N = problem.intervals
    guess_x = np.stack([_guess(problem, n, N + 1, True) for n in problem.model.state_names])
    guess_u = np.stack([_guess(problem, n, N, False) for n in problem.model.control_names])
    stages = np.concatenate([guess_x[:, :N] / xs[:, None], guess_u / us[:, None]], axis=0)
    x0 = np.concatenate([stages.T.ravel(), guess_x[:, N] / xs])
    x0 = np.clip(x0, nlp.lbx, nlp.ubx)
    return Built(problem, options, None, made.solver, x0, nlp.lbg, nlp.ubg, nlp.unpack,
                 nlp.rows, mesh, curvature, time.perf_counter() - start, collocation[0],
                 nlp.lbx, nlp.ubx, nlp.variable_names, made)


# ---- step: one interval, symbolic (SX) ------------------------------------------------------
@dataclass
class _Interval:
    """The equations of one interval as a CasADi Function of (x_k, [collocation states], u_k,
    curvature, h): collocation -> (residuals, end state, dt, path values at the points);
    shooting -> (end state, dt, path values at x_k)."""

    function: ca.Function
    degree: int                   # collocation degree; 0 for multiple shooting
    n_inner: int                  # collocation states per interval (nx * degree)
    tau: np.ndarray | None        # collocation points on [0, 1] with 0 first
    path_lower: np.ndarray
    path_upper: np.ndarray
    n_path: int


def _interval(model: CurvilinearModel, tr: Transcription, xs: np.ndarray,
              parameters=()) -> _Interval:
    x = ca.SX.sym("x", model.n_states)
    u = ca.SX.sym("u", model.n_controls)
    k = ca.SX.sym("curvature")
    h = ca.SX.sym("h")
    dxds, dtds = model.spatial_derivatives(x, u, k)
    n_path = len(model.path_constraints)
    rhs: Any = [ca.vertcat(*dxds), dtds]
    values: Any = [ca.vertcat(*model.path_values(x, u)) if n_path and model.path_values
                   else ca.SX(0, 1)]
    if model.parameter_names:  # NLP parameters of the model: their values, fixed in this NLP
        theta = ca.DM(parameters)
        symbols: Any = model.parameter_symbols
        rhs = ca.substitute(rhs, [symbols], [theta])
        values = ca.substitute(values, [symbols], [theta])
    f = ca.Function("spatial_rhs", [x, u, k], rhs)
    path = ca.Function("path", [x, u], values)
    lower = np.array([c.lower for c in model.path_constraints], float)
    upper = np.array([c.upper for c in model.path_constraints], float)
    if tr.method == "collocation":
        function, tau = _collocation_interval(f, path, x, u, k, h, tr, ca.DM(1.0 / xs))
        return _Interval(function, tr.degree, model.n_states * tr.degree, tau, lower, upper,
                         n_path)
    return _Interval(_shooting_interval(f, path, x, u, k, h, tr.steps), 0, 0, None, lower,
                     upper, n_path)


def _collocation_interval(f, path, x, u, k, h, tr: Transcription, inv_xs):
    """Lagrange collocation on the interval: residuals h f(x_j) - sum_r C_rj x_r (scaled), the
    end state sum_r D_r x_r, dt = sum_j B_j h dt/ds(x_j) and the path values at the points."""
    tau, Cm, Dm, Bm = collocation_coefficients(tr.degree, tr.scheme)
    d = tr.degree
    xc = ca.SX.sym("xc", x.numel(), d)
    points = [x] + [xc[:, j] for j in range(d)]
    residuals, values, dt = [], [], 0.0
    for j in range(1, d + 1):
        slope = sum((Cm[r, j] * points[r] for r in range(1, d + 1)), Cm[0, j] * points[0])
        fj, qj = f(points[j], u, k)
        residuals.append(inv_xs * (h * fj - slope))
        dt = dt + Bm[j] * h * qj
        values.append(path(points[j], u))
    end = sum((Dm[r] * points[r] for r in range(1, d + 1)), Dm[0] * points[0])
    function = ca.Function("interval", [x, xc, u, k, h],
                           [ca.vertcat(*residuals), end, dt, ca.vertcat(*values)])
    return function, tau


def _shooting_interval(f, path, x, u, k, h, steps: int):
    """RK4 on (x, t) in ``steps`` equal steps; the path values at the interval's start."""
    xk, dt = x, 0.0
    step = h / steps
    for _ in range(steps):
        k1, q1 = f(xk, u, k)
        k2, q2 = f(xk + 0.5 * step * k1, u, k)
        k3, q3 = f(xk + 0.5 * step * k2, u, k)
        k4, q4 = f(xk + step * k3, u, k)
        xk = xk + step / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        dt = dt + step / 6.0 * (q1 + 2 * q2 + 2 * q3 + q4)
    return ca.Function("interval", [x, u, k, h], [xk, dt, path(x, u)])


# ---- step: decision variables, scaled, stage by stage ---------------------------------------
@dataclass
class _Variables:
    """Opti variables per stage (scaled: x/x_scale, u/u_scale) and the unscaled matrices."""

    X: list                       # N+1 states (nx,)
    Z: list                       # N memory states (previous controls; FATROP only)
    Xc: list                      # N collocation states (nx, d)
    U: list                       # N controls (nu,)
    X_all: object                 # (nx, N+1) unscaled
    U_all: object                 # (nu, N) unscaled
    Xc_all: object | None         # (nx, N d) unscaled, collocation only


def _variables(opti, problem: Problem, xs, us, memory: int) -> _Variables:
    model, N = problem.model, problem.intervals
    collocation = problem.transcription.method == "collocation"
    X, Z, Xc, U = [], [], [], []
    for k in range(N + 1):
        X.append(opti.variable(model.n_states))
        if memory and k >= 1:
            Z.append(opti.variable(memory))   # memory state: the previous interval's control
        if k < N:
            if collocation:
                Xc.append(opti.variable(model.n_states, problem.transcription.degree))
            U.append(opti.variable(model.n_controls))
    X_all = ca.diag(xs) @ ca.horzcat(*X)
    U_all = ca.diag(us) @ ca.horzcat(*U)
    Xc_all = ca.diag(xs) @ ca.horzcat(*Xc) if collocation else None
    return _Variables(X, Z, Xc, U, X_all, U_all, Xc_all)


# ---- step: dynamics, the interval equations mapped over the N intervals ---------------------
@dataclass
class _Dynamics:
    residuals: object | None      # (nx d, N) collocation residuals (None for shooting)
    end: object                   # (nx, N) end state of each interval (unscaled)
    dt_all: object                # (1, N) time of each interval
    path: object                  # (n_path [* d], N) path values


def _dynamics(interval: _Interval, v: _Variables, curvature, h) -> _Dynamics:
    N = len(v.U)
    mapped = interval.function.map(N)
    kappa_row, h_row = ca.DM(curvature).T, ca.DM(h).T
    if v.Xc_all is not None:
        residuals, end, dt, path = mapped(v.X_all[:, :N], v.Xc_all, v.U_all, kappa_row, h_row)
        return _Dynamics(residuals, end, dt, path)
    end, dt, path = mapped(v.X_all[:, :N], v.U_all, kappa_row, h_row)
    return _Dynamics(None, end, dt, path)


# ---- step: constraints in stage order --------------------------------------------------------
class _Rows:
    """Constraint blocks with their bounds and a name for every row."""

    def __init__(self):
        self.blocks, self.lower, self.upper, self.names = [], [], [], []

    def add(self, expr, lo, hi, labels):
        self.blocks.append(expr)
        self.lower.append(np.broadcast_to(np.asarray(lo, float), (expr.numel(),)))
        self.upper.append(np.broadcast_to(np.asarray(hi, float), (expr.numel(),)))
        self.names.extend(labels)

    def stacked(self):
        return (ca.vertcat(*self.blocks), np.concatenate(self.lower), np.concatenate(self.upper),
                self.names)


def _constraints(problem: Problem, interval: _Interval, v: _Variables, dynamics: _Dynamics,
                 xs, us, rate_index):
    """g = [gap_0, (memory_0), initial state, collocation_0, path_0, bounds_0, gap_1, ...]
    with lbg, ubg and the row names."""
    model, N, d = problem.model, problem.intervals, interval.degree
    sn, cn = model.state_names, model.control_names
    inv_xs = ca.DM(1.0 / xs)
    fixed = [i for i, n in enumerate(sn) if n in problem.initial_state]
    x_init = np.array([problem.initial_state[sn[i]] for i in fixed], float)
    bounded, state_bounds = scaled_state_bounds(problem, xs)
    bounded_u = [i for i, n in enumerate(cn) if n in problem.control_bounds]
    u_lo = np.array([problem.control_bounds[cn[i]][0] / us[i] for i in bounded_u])
    u_hi = np.array([problem.control_bounds[cn[i]][1] / us[i] for i in bounded_u])
    count = d if d else 1
    path_lo, path_hi = np.tile(interval.path_lower, count), np.tile(interval.path_upper, count)
    rows = _Rows()
    for k in range(N + 1):
        if k < N:  # gap: x_k+1 - F(x_k, u_k) = 0 (scaled; FATROP wants exactly this form)
            rows.add(v.X[k + 1] - inv_xs * dynamics.end[:, k], 0.0, 0.0,
                     [f"{'continuity' if d else 'shooting'}[k={k}]:{n}" for n in sn])
            if v.Z:
                rows.add(v.Z[k] - v.U[k][rate_index], 0.0, 0.0,
                         [f"memory[k={k}]:{cn[i]}" for i in rate_index])
        if k == 0 and fixed:
            rows.add(v.X[0][fixed] - x_init / xs[fixed], 0.0, 0.0,
                     [f"initial_state:{sn[i]}" for i in fixed])
        if k < N and interval.n_inner:
            rows.add(dynamics.residuals[:, k], 0.0, 0.0,
                     [f"collocation[k={k},point {j + 1}]:{n}" for j in range(d) for n in sn])
        if k < N and interval.n_path:
            rows.add(dynamics.path[:, k], path_lo, path_hi,
                     [f"path[k={k}{f',point {j + 1}' if d else ''}]:{c.name}"
                      for j in range(count) for c in model.path_constraints])
        idx = [i for i in bounded if not (k == 0 and i in fixed)]
        if idx:
            lo, hi = zip(*(state_bounds[i] for i in idx))
            rows.add(v.X[k][idx], lo, hi, [f"state_bound[k={k}]:{sn[i]}" for i in idx])
        if k < N and bounded_u:
            rows.add(v.U[k][bounded_u], u_lo, u_hi,
                     [f"control_bound[k={k}]:{cn[i]}" for i in bounded_u])
    return rows.stacked()


# ---- step: cost ------------------------------------------------------------------------------
def _cost(problem: Problem, v: _Variables, dynamics: _Dynamics, us, rate_index, h):
    """(objective, manoeuvre time T): time_weight T + terminal state weights + control squares
    (weighted by the interval lengths) + control-rate penalties (through the memory states when
    the NLP has them)."""
    model, N = problem.model, problem.intervals
    time_total = ca.sum2(dynamics.dt_all)
    objective = problem.time_weight * time_total
    for name, weight in problem.terminal_weights.items():
        objective = objective + weight * v.X_all[model.state_names.index(name), N]
    for name, weight in problem.control_square_weights.items():
        i = model.control_names.index(name)
        objective = objective + weight * ca.dot(ca.DM(h), v.U_all[i, :].T ** 2)
    for j, (name, (weight, scale)) in enumerate(problem.control_rate_weights.items()):
        i = model.control_names.index(name)
        if v.Z:
            previous = ca.horzcat(*v.Z)[j, :] * us[i]
            objective = objective + weight * ca.sumsqr((v.U_all[i, 1:] - previous[:, :N - 1])
                                                       / scale)
        else:
            objective = objective + weight * ca.sumsqr((v.U_all[i, 1:] - v.U_all[i, :-1])
                                                       / scale)
    return objective, time_total


# ---- step: initial guess: mesh values, linear in between at the collocation points ----------
def _set_initial_guess(opti, problem: Problem, interval: _Interval, v: _Variables, xs, us,
                       rate_index):
    model, N, tau = problem.model, problem.intervals, interval.tau
    guess_x = np.stack([_guess(problem, n, N + 1, True) for n in model.state_names])
    guess_u = np.stack([_guess(problem, n, N, False) for n in model.control_names])
    for k in range(N + 1):
        opti.set_initial(v.X[k], guess_x[:, k] / xs)
        if k < N:
            if v.Xc:  # linear between the mesh values
                inner = (guess_x[:, k:k + 1] * (1.0 - tau[None, 1:])
                         + guess_x[:, k + 1:k + 2] * tau[None, 1:])
                opti.set_initial(v.Xc[k], inner / xs[:, None])
            opti.set_initial(v.U[k], guess_u[:, k] / us)
        if v.Z and k >= 1:
            opti.set_initial(v.Z[k - 1], guess_u[rate_index, k - 1] / us[rate_index])


# ---- step: the solver and its options --------------------------------------------------------
def _nlpsol(nlp, options: SolverOptions, equality):
    common = {"expand": options.expand, "print_time": False, "error_on_fail": False}
    if options.jit:
        common.update({"jit": True, "compiler": "shell",
                       "jit_options": {"flags": ["-O1"], "verbose": False}})
    if options.solver == "ipopt":
        plugin = {"tol": options.tolerance, "max_iter": options.max_iterations,
                  "print_level": options.print_level, "sb": "yes",
                  "linear_solver": options.linear_solver}
        plugin.update(options.extra)
        return ca.nlpsol("ocp", "ipopt", nlp, {**common, "ipopt": plugin,
                                               "detect_simple_bounds": options.detect_simple_bounds})
    plugin = {"tol": options.tolerance, "max_iter": options.max_iterations,
              "print_level": options.print_level}
    plugin.update(options.extra)
    return ca.nlpsol("ocp", "fatrop", nlp, {**common, "structure_detection": "auto",
                                            "equality": [bool(e) for e in equality],
                                            "fatrop": plugin, "debug": False})


def solve(problem: Problem | Built, options: SolverOptions = SolverOptions(),
          parameters=None, start: "OCPResult | None" = None) -> OCPResult:
    """Build (unless given a :class:`Built`) and solve; never raises on a solver failure — the
    result says so (``success``, ``status``, ``worst_constraint``).

    parameters: values of the model's NLP parameters (name -> value) for this solve (default: the
    problem's ``parameter_values``); start: a previous result of the same build to start from
    (its primal solution; for the condensed NLP also its multipliers, IPOPT's warm start)."""
    built = problem if isinstance(problem, Built) else build(problem, options)
    values = dict(built.problem.parameter_values)
    values.update(parameters or {})
    # unknown or missing names refused, and the values checked by the model, before the solve
    theta = replace(built.problem, parameter_values=values).parameter_vector()
    built.problem.model.numeric(values)
    if built.condensed is None and theta.size and not np.array_equal(
            theta, built.problem.parameter_vector()):
        # the Opti formulation puts the values into its equations when it is built
        fixed = dict(zip(built.problem.model.parameter_names, built.problem.parameter_vector()))
        raise OCPError(f"parameters {dict(zip(built.problem.model.parameter_names, theta))}: "
                       f"this NLP ({built.problem.transcription.describe()}) was built with "
                       f"{fixed} in its equations; build it again with those values, or use "
                       f"Transcription(condensed=True), whose NLP takes them per solve")
    arguments = {"x0": built.x0, "lbg": built.lbg, "ubg": built.ubg}
    solver = built.solver
    if built.condensed is not None:
        arguments.update(lbx=built.lbx, ubx=built.ubx, p=theta)
        if start is not None and start.raw is not None:
            arguments.update(x0=start.raw["x"], lam_x0=start.raw["lam_x"],
                             lam_g0=start.raw["lam_g"])
            solver = built.condensed.warm_solver()
    elif start is not None and start.raw is not None:
        arguments["x0"] = start.raw["x"]
    begin = time.perf_counter()
    try:
        solution = solver(**arguments)
        stats = solver.stats()
    except RuntimeError as error:  # the plugin threw (e.g. FATROP on a structure it rejects)
        lines = [line for line in str(error).splitlines() if line.strip()]
        reason = next((line for line in reversed(lines) if "Assertion" in line or "mismatch" in line),
                      lines[-1] if lines else "unknown error")
        solution = {"x": built.x0}
        stats = {"return_status": f"solver exception: {reason.strip()}", "success": False,
                 "iter_count": 0}
    solve_time = time.perf_counter() - begin
    return _result(built, solution, stats, solve_time, theta, dict(values))


def _result(built: Built, solution, stats, solve_time, theta=None,
            parameter_values=None) -> OCPResult:
    problem = built.problem
    parameter_values = dict(parameter_values or problem.parameter_values)
    model = problem.model.numeric(parameter_values)
    N = problem.intervals
    xopt = np.array(solution["x"]).ravel()
    parts = built.unpack(xopt) if built.condensed is None else built.unpack(xopt, theta)
    X = np.array(parts[0])
    U = np.array(parts[1])
    dts = np.array(parts[2]).ravel()
    objective = float(parts[3])
    total = float(parts[4])
    g = np.array(parts[-1]).ravel()  # re-evaluated: the solver's g omits detected simple bounds
    lower, upper, names = built.lbg, built.ubg, built.rows
    if built.lbx is not None:   # variable bounds are rows too (as in the Opti formulation)
        g = np.concatenate([g, xopt])
        lower, upper = np.concatenate([lower, built.lbx]), np.concatenate([upper, built.ubx])
        names = list(names) + list(built.variable_names)
    excess = np.maximum(lower - g, g - upper)
    excess = np.where(np.isfinite(excess), excess, 0.0)
    if not np.all(np.isfinite(g)):
        excess = np.where(np.isfinite(g), excess, np.inf)
    worst = int(np.argmax(excess)) if excess.size else 0
    violation = float(max(excess.max(initial=0.0), 0.0))
    worst_name = names[worst] if excess.size else "none"
    raw = None
    if "lam_g" in solution:
        raw = {"x": xopt, "lam_g": np.array(solution["lam_g"]).ravel(),
               "lam_x": np.array(solution["lam_x"]).ravel()}
    mesh = built.mesh
    states = {name: X[i] for i, name in enumerate(model.state_names)}
    controls = {name: U[i] for i, name in enumerate(model.control_names)}
    tr = problem.transcription
    if tr.method == "collocation":
        d = tr.degree
        Xc = np.array(parts[5])  # (nx, N*d)
        h = np.diff(mesh)
        s_points = (mesh[:-1, None] + h[:, None] * built.tau[None, 1:]).ravel()
        points = Xc
        u_points = np.repeat(U, d, axis=1)
        kap_points = np.repeat(built.curvature, d)
    else:
        s_points = mesh[:-1]
        points = X[:, :-1]
        u_points = U
        kap_points = built.curvature
    outputs = {}
    # a failed solve may end on non-finite points (e.g. IPOPT's Invalid_Number_Detected): no
    # outputs then, the status says why (the model's outputs refuse non-finite states)
    finite = bool(np.all(np.isfinite(points)) and np.all(np.isfinite(u_points)))
    if model.outputs is not None and finite:
        outputs = {k: np.asarray(v, float) for k, v in model.outputs(points, u_points, kap_points).items()}
    path = {}
    if model.path_values is not None and model.path_constraints:
        values = model.path_values(points, u_points)
        path = {c.name: np.asarray(v, float) for c, v in zip(model.path_constraints, values)}
    status = stats.get("return_status", "unknown")
    success = bool(stats.get("success", False))
    if built.options.solver == "fatrop" and not isinstance(status, str):  # integer code, 0 = success
        status = "Solve_Succeeded" if status == 0 and success else f"fatrop_return_code_{status}"
    status = str(status)
    iterations = int(stats.get("iter_count", -1))
    return OCPResult(
        model_name=model.name, transcription=tr.describe(), solver=built.options.solver,
        road=problem.road, s_m=mesh, time_s=np.append(0.0, np.cumsum(dts)), states=states,
        controls=controls, curvature_1_m=built.curvature, s_points_m=s_points,
        states_points={name: points[i] for i, name in enumerate(model.state_names)},
        controls_points={name: u_points[i] for i, name in enumerate(model.control_names)},
        outputs=outputs, path=path, manoeuvre_time_s=total, objective_s=objective,
        success=success, status=status, iterations=iterations, solve_time_s=solve_time,
        build_time_s=built.build_time_s, constraint_violation=violation,
        worst_constraint=worst_name, n_variables=int(built.x0.size), n_constraints=int(built.lbg.size),
        raw=raw, parameters=parameter_values, evaluation=(built.condensed.nlp.evaluation
                                                      if built.condensed is not None else "casadi"))


# --------------------------------------------------------------------------------------------
# forward simulation of the optimal controls (independent check)
# --------------------------------------------------------------------------------------------
def simulate_controls(result: OCPResult, model: CurvilinearModel, x0=None, rtol=1e-10, atol=1e-10):
    """Integrate the piecewise-constant optimal controls forward in s with scipy's adaptive RK
    (DOP853), interval by interval, on the model's numeric (math backend) right-hand side.

    Returns (states at the mesh points (n, N+1), time at the mesh points (N+1,)). The spatial
    form is the one the transcription uses; t is integrated as an extra state."""
    from scipy.integrate import solve_ivp

    mesh = result.s_m
    x = np.array([result.states[name][0] for name in model.state_names], float) if x0 is None else np.asarray(x0, float)
    out = [x.copy()]
    t = [0.0]
    for k in range(len(mesh) - 1):
        u = [float(result.controls[name][k]) for name in model.control_names]
        kap = float(result.curvature_1_m[k])

        def fun(s, z, u=u, kap=kap):
            dxds, dtds = model.spatial_derivatives([float(v) for v in z[:-1]], u, kap)
            return [*dxds, dtds]

        sol = solve_ivp(fun, (mesh[k], mesh[k + 1]), np.append(x, t[-1]), method="DOP853",
                        rtol=rtol, atol=atol)
        if sol.status != 0:
            raise OCPError(f"forward simulation failed on interval {k}: {sol.message}")
        x = sol.y[:-1, -1]
        out.append(x.copy())
        t.append(float(sol.y[-1, -1]))
    return np.array(out).T, np.array(t)


def with_guess(problem: Problem, result: OCPResult) -> Problem:
    """The same problem started from a previous solution (a warm start for studies)."""
    guess = dict(result.states)
    guess.update(result.controls)
    guess = {k: v for k, v in guess.items()
             if k in problem.model.state_names or k in problem.model.control_names}
    if len(result.s_m) != problem.intervals + 1:
        raise OCPError("with_guess: the previous result has a different N")
    return replace(problem, initial_guess=guess)


def simulated_guess(problem: Problem, controller, x0=None, rtol=1e-8, atol=1e-8) -> Problem:
    """The problem with an initial guess from a forward simulation in s.

    controller(s, x, curvature) -> u (a sequence of the model's controls, numbers) is integrated
    with the model's numeric spatial right-hand side (scipy DOP853); the guess takes the states
    at the mesh points and the controls at the interval starts. x0 defaults to the problem's
    initial state (free states start at their constant guess)."""
    from scipy.integrate import solve_ivp

    model = problem.model
    mesh, curvature = problem.road.mesh(problem.intervals)
    if x0 is None:
        x0 = [problem.initial_state.get(n, float(np.ravel(problem.initial_guess.get(n, 0.0))[0]))
              for n in model.state_names]
    x = np.asarray(x0, float)
    states, controls = [x.copy()], []
    for k in range(problem.intervals):
        kap = float(curvature[k])
        controls.append([float(v) for v in controller(mesh[k], x, kap)])

        def fun(s, z, kap=kap):
            u = [float(v) for v in controller(s, z, kap)]
            dxds, _ = model.spatial_derivatives([float(v) for v in z], u, kap)
            return dxds

        sol = solve_ivp(fun, (mesh[k], mesh[k + 1]), x, method="DOP853", rtol=rtol, atol=atol)
        if sol.status != 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise OCPError(f"simulated guess: the simulation failed at s = {mesh[k]:.3f} m "
                           f"({sol.message}); try a gentler controller")
        x = sol.y[:, -1]
        states.append(x.copy())
    states = np.array(states).T
    controls = np.array(controls).T
    guess = {n: states[i] for i, n in enumerate(model.state_names)}
    guess.update({n: controls[i] for i, n in enumerate(model.control_names)})
    return replace(problem, initial_guess=guess)
