"""Condensed collocation: the collocation states eliminated interval by interval, so that the NLP
holds only the mesh states x_k and the controls u_k (8 per interval for VD-OCP-1, not 26).

The discretisation is that of :mod:`scenarios.ocp.transcription` (Lagrange collocation on
Legendre or Radau points, controls piecewise constant, path constraints at the collocation
points); only the elimination differs, so the optimum is the same. On each interval the
collocation equations R(w, z) = 0 (w = (x_k, u_k), z the scaled collocation states) are solved for
z by Newton's method, all intervals at once (steps R_z^-1 R from the compiled interval function),
at every point the NLP solver asks about, starting from the tangent prediction
z_last + z_w (w - w_last) (z_w of the last point with derivatives). Derivatives are exact, by the
implicit-function theorem
(as in the implicit Runge-Kutta integrators with sensitivities of acados; Quirynen et al., "Lifted
implicit integrators for direct optimal control", CDC 2015):

  z_w = -R_z^-1 R_w,                                     first order,
  nu = -R_z^-T Phi_z^T c,  H = [I; z_w]^T (d^2/d(w,z)^2 (c^T Phi + nu^T R)) [I; z_w],  second order,

where Phi(w, z) = (end state, interval time, path values) and c their multipliers. The per-interval
functions (residual and its Jacobians; outputs and Jacobians; the Lagrangian's Hessian) are CasADi
SX of one interval, generated as C on vector lanes and compiled once (vehicle.compiled.compile_map,
cached on disk under the hash of the source, in vehicle.compiled's cache directory, with its
compiler), or evaluated by CasADi's SX virtual machine mapped over the N intervals when no C
compiler is found (``evaluation`` says which). IPOPT receives f, g and these derivatives as CasADi callbacks (its
``grad_f``, ``jac_g`` and ``hess_lag`` options); the model's NLP parameters (e.g. tyre
coefficients) are the NLP's parameter vector, so one build serves a whole sweep.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

import casadi as ca

from scenarios.ocp.problem import OCPError, Problem, SolverOptions, scaled_state_bounds

__all__ = ["Condensed", "build", "EVALUATIONS"]

EVALUATIONS = ("auto", "compiled", "casadi")
AUTO_COMPILE_MIN_INTERVALS = 100   # "auto": compile the interval functions from this N on
NEWTON_TOLERANCE = 1e-12     # max |scaled collocation residual| (residuals are h f / x_scale)
NEWTON_ITERATIONS = 30


# --------------------------------------------------------------------------------------------
# the per-interval functions
# --------------------------------------------------------------------------------------------
def _interval_functions(problem: Problem, xs, us, tau, Cm, Dm, Bm):
    """SX functions of one interval, each of one flat input vector and one flat output vector:

    newton(w, z, k, h, theta)            -> [R; R_z^-1 R] (the residual and the Newton step)
    outputs(w, z, k, h, theta)           -> Phi = [end (scaled), dt, path]
    first(w, z, k, h, theta)             -> [vec(dPhi/dw); vec(R_z^-1); vec(z_w)],
                                            dPhi/dw = Phi_w + Phi_z z_w
    second(w, z, k, h, theta, c, vec(R_z^-1))
                                         -> the upper triangle of the reduced Hessian
                                            [I; z_w]^T d^2(c^T Phi + nu^T R)/d(w,z)^2 [I; z_w]
    guess(w, k, h, theta)                -> z from one explicit Euler step to each point

    The implicit-function theorem's pieces (z_w = -R_z^-1 R_w, nu = -R_z^-T Phi_z^T c and the
    reduction by [I; z_w]) are part of the generated code: R_z^-1 by CasADi's symbolic QR
    (``casadi.solve``: no pivoting needed) in "first", handed to "second", so that the NLP
    callbacks do no per-interval inverses or Hessian reductions in numpy (they did: about a
    third of a solve's time, benchmarks/bench_ocp.py).
    """
    model = problem.model
    nx, nu, d = model.n_states, model.n_controls, len(tau) - 1
    theta = model.parameter_symbols if model.parameter_names else ca.SX(0, 1)
    w = ca.SX.sym("w", nx + nu)
    z = ca.SX.sym("z", nx * d)
    k, h = ca.SX.sym("curvature"), ca.SX.sym("h")
    x = ca.DM(xs) * w[:nx]
    u = ca.DM(us) * w[nx:]
    points = [x] + [ca.DM(xs) * z[j * nx:(j + 1) * nx] for j in range(d)]
    residuals, paths, dt = [], [], 0.0
    for j in range(1, d + 1):
        slope = sum((Cm[r, j] * points[r] for r in range(1, d + 1)), Cm[0, j] * points[0])
        dxds, dtds = model.spatial_derivatives(points[j], u, k)
        residuals.append((h * ca.vertcat(*dxds) - slope) / ca.DM(xs))
        dt = dt + Bm[j] * h * dtds
        if model.path_constraints and model.path_values is not None:
            paths.append(ca.vertcat(*model.path_values(points[j], u)))
    end = sum((Dm[r] * points[r] for r in range(1, d + 1)), Dm[0] * points[0]) / ca.DM(xs)
    R = ca.vertcat(*residuals)
    Phi = ca.vertcat(end, dt, *paths)
    R_z, R_w = ca.jacobian(R, z), ca.jacobian(R, w)
    Phi_z, Phi_w = ca.jacobian(Phi, z), ca.jacobian(Phi, w)
    c = ca.SX.sym("c", Phi.numel())
    nu_ = ca.SX.sym("nu", R.numel())
    wz = ca.vertcat(w, z)
    # the Hessian with the multipliers nu held (a symbol), then nu put in: nu is not
    # differentiated, as the implicit-function theorem's second-order formula asks
    hessian = ca.hessian(ca.dot(c, Phi) + ca.dot(nu_, R), wz)[0]
    inverse = ca.solve(ca.densify(R_z), ca.SX.eye(z.numel()))
    z_w = -ca.mtimes(inverse, R_w)
    # the second-order function takes R_z^-1 as an input (the first-order function's, at the
    # same point): the symbolic QR is generated once, in "first" (half the C to compile)
    given = ca.SX.sym("inverse", z.numel(), z.numel())
    multipliers = -ca.mtimes(given.T, ca.mtimes(Phi_z.T, c))
    T = ca.vertcat(ca.SX.eye(w.numel()), -ca.mtimes(given, R_w))
    reduced = ca.substitute(ca.mtimes([T.T, hessian, T]), nu_, multipliers)
    upper = ca.vertcat(*[reduced[i, j] for j in range(w.numel()) for i in range(j + 1)])
    dense = lambda m: ca.vec(ca.densify(m))
    dxds0, _ = model.spatial_derivatives(x, u, k)
    euler = ca.vertcat(*[w[:nx] + tau[j] * h * ca.vertcat(*dxds0) / ca.DM(xs)
                         for j in range(1, d + 1)])
    base = [w, z, k, h, theta]
    return {
        # the step by one solve, not by the inverse times R (the inverse is 18 solves, and SX
        # keeps them all): the function 27 % faster compiled (155 against 213 us at N = 150)
        "newton": (base, ca.vertcat(R, ca.solve(ca.densify(R_z), R))),
        "outputs": (base, Phi),
        "first": (base, ca.vertcat(dense(Phi_w + ca.mtimes(Phi_z, z_w)), dense(inverse),
                                   dense(z_w))),
        "second": (base + [c, ca.vec(given)], upper),
        "guess": ([w, k, h, theta], euler),
    }, Phi.numel()


class _Mapped:
    """One interval function evaluated at every interval: inputs (N, rows) -> output (N, rows).

    Compiled: the interval's SX as C on vector lanes, W intervals at once
    (:func:`vehicle.compiled.compile_map`: CasADi's C rewritten onto GCC vector types, compiled
    once into vehicle.compiled's cache directory under the hash of its source, a file lock
    between processes; measured 3.4-4.5x CasADi's scalar C on 8 lanes for the Newton, first- and
    second-order functions at N = 150). Else CasADi's SX virtual machine mapped over the N
    intervals (no C compiler, ``evaluation="casadi"``, or "auto" below
    AUTO_COMPILE_MIN_INTERVALS with nothing in the cache)."""

    def __init__(self, name, inputs, output, intervals, evaluation):
        flat_in = ca.vertcat(*inputs)
        self.n_in, self.n_out = flat_in.numel(), output.numel()
        function = ca.Function(f"ocp_{name}", [flat_in], [ca.densify(output)])
        self.kind, self.cached = "casadi", False
        self._lanes = None
        start = time.perf_counter()
        if evaluation in ("auto", "compiled"):
            from vehicle.compiled import CompiledUnavailable, compile_map
            # "auto" compiles for N >= AUTO_COMPILE_MIN_INTERVALS only (a first compilation of
            # the six functions takes about 9 s, more than a small problem's solves save),
            # and loads what is in the cache already for any N
            build = evaluation == "compiled" or intervals >= AUTO_COMPILE_MIN_INTERVALS
            try:
                self._lanes = compile_map(function, missing="compile" if build else "refuse")
                self.kind, self.cached = "compiled", bool(self._lanes.cached)
            except (CompiledUnavailable, OSError, RuntimeError) as error:   # RuntimeError: CasADi
                if evaluation == "compiled":
                    raise OCPError(f"condensed collocation: the compiled evaluation is not "
                                   f"available ({error})") from error
        if self._lanes is None:
            self._map = function.map(intervals)
            # zero-copy calls: numpy arrays (N, rows) are CasADi's (rows, N) in column-major
            self._buffer, self._evaluate = self._map.buffer()
            self._out = np.empty((intervals, self.n_out))
            self._buffer.set_res(0, memoryview(self._out.data))
        self.build_time_s = time.perf_counter() - start

    def __call__(self, stages: np.ndarray) -> np.ndarray:
        """stages (N, n_in), one interval a row -> (N, n_out)."""
        if self._lanes is not None:
            # one thread: the intervals are few (N / W blocks), and a sweep's workers are
            # processes already
            out = self._lanes(np.ascontiguousarray(np.asarray(stages, dtype=float).T),
                              threads=1)[0]
            return np.ascontiguousarray((out[None, :] if out.ndim == 1 else out).T)
        stages = np.ascontiguousarray(stages, dtype=float)
        self._buffer.set_arg(0, memoryview(stages.data))
        self._evaluate()
        return self._out.copy()


# --------------------------------------------------------------------------------------------
# the condensed NLP
# --------------------------------------------------------------------------------------------
@dataclass
class _Point:
    """Everything computed at one NLP point (w, theta), reused by f, g and the derivatives."""

    z: np.ndarray                        # (N, nx d) scaled collocation states
    Phi: np.ndarray                      # (N, m) end state, dt, path values
    first: np.ndarray | None = None      # dPhi/dw (N, m, nw)
    extra: dict = field(default_factory=dict)


class Condensed:
    """The condensed NLP of a :class:`Problem`: variables v = [x_0, u_0, ..., x_N-1, u_N-1, x_N]
    (scaled), constraints g = [gap_0, path_0, ..., gap_N-1, path_N-1], bounds as variable bounds,
    parameters theta = the model's NLP parameters."""

    def __init__(self, problem: Problem, xs, us, mesh, curvature, collocation, evaluation="auto"):
        if evaluation not in EVALUATIONS:
            raise OCPError(f"evaluation {evaluation!r}: valid are {EVALUATIONS}")
        model = problem.model
        self.problem = problem
        self.nx, self.nu = model.n_states, model.n_controls
        tau, Cm, Dm, Bm = collocation
        self.d = len(tau) - 1
        self.N = N = problem.intervals
        self.xs, self.us = xs, us
        self.h = np.diff(mesh)
        self.curvature = np.asarray(curvature, float)
        self.kh = np.stack([self.curvature, self.h], axis=1)
        functions, self.m = _interval_functions(problem, xs, us, tau, Cm, Dm, Bm)
        self.functions = {name: _Mapped(name, inputs, output, N, evaluation)
                          for name, (inputs, output) in functions.items()}
        kinds = {f.kind for f in self.functions.values()}
        self.evaluation = kinds.pop() if len(kinds) == 1 else "mixed"
        self.build_time_compile_s = sum(f.build_time_s for f in self.functions.values())
        self.cached = all(f.cached for f in self.functions.values())
        nw, nz = self.nx + self.nu, self.nx * self.d
        self.nw, self.nz = nw, nz
        self.n_var = N * nw + self.nx
        self.n_path = self.m - self.nx - 1
        self.ng_stage = self.nx + self.n_path
        self.n_con = N * self.ng_stage
        self.next_index = (np.arange(1, N + 1)[:, None] * nw + np.arange(self.nx)[None, :]).ravel()
        self._cache: dict = {}
        self._last_z = self._last_w = None   # the last point's collocation states and stages
        self._last_zw = None          # z_w at the last point with derivatives (the predictor)
        # bounds
        sn, cn = model.state_names, model.control_names
        lbx, ubx = np.full(self.n_var, -np.inf), np.full(self.n_var, np.inf)
        bounded, state_bounds = scaled_state_bounds(problem, xs)
        names = []
        for k in range(N + 1):
            base = k * nw
            for i in bounded:
                lbx[base + i], ubx[base + i] = state_bounds[i]
            names += [f"x[k={k}]:{n}" for n in sn]
            if k < N:
                for i, n in enumerate(cn):
                    if n in problem.control_bounds:
                        lo, hi = problem.control_bounds[n]
                        lbx[base + self.nx + i], ubx[base + self.nx + i] = lo / us[i], hi / us[i]
                names += [f"u[k={k}]:{n}" for n in cn]
        for n, value in problem.initial_state.items():
            i = sn.index(n)
            lbx[i] = ubx[i] = value / xs[i]
        self.lbx, self.ubx, self.variable_names = lbx, ubx, names
        path_lo = np.tile([c.lower for c in model.path_constraints], self.d)
        path_hi = np.tile([c.upper for c in model.path_constraints], self.d)
        self.lbg = np.tile(np.concatenate([np.zeros(self.nx), path_lo]), N)
        self.ubg = np.tile(np.concatenate([np.zeros(self.nx), path_hi]), N)
        rows = []
        for k in range(N):
            rows += [f"collocation_end[k={k}]:{n}" for n in sn]
            rows += [f"path[k={k},point {j + 1}]:{c.name}" for j in range(self.d)
                     for c in model.path_constraints]
        self.rows = rows
        self._quadratic_terms()
        self._sparsity()

    # ---- the objective's quadratic and terminal terms (exact, constant Hessian) --------------
    def _quadratic_terms(self):
        p, model, N, nw, nx = self.problem, self.problem.model, self.N, self.nw, self.nx
        self.time_weight = float(p.time_weight)
        linear = np.zeros(self.n_var)
        for name, weight in p.terminal_weights.items():
            i = model.state_names.index(name)
            linear[N * nw + i] += weight * self.xs[i]
        self.linear = linear
        rows, cols, vals = [], [], []
        for name, weight in p.control_square_weights.items():
            i = model.control_names.index(name)
            idx = np.arange(N) * nw + nx + i
            rows += list(idx); cols += list(idx)
            vals += list(2.0 * weight * self.h * self.us[i] ** 2)
        for name, (weight, scale) in p.control_rate_weights.items():
            i = model.control_names.index(name)
            a = np.arange(N - 1) * nw + nx + i
            b = a + nw
            c = 2.0 * weight * (self.us[i] / scale) ** 2
            rows += list(a) + list(b) + list(a) + list(b)
            cols += list(a) + list(b) + list(b) + list(a)
            vals += [c] * (N - 1) * 2 + [-c] * (N - 1) * 2
        import scipy.sparse as sparse

        Q = sparse.coo_matrix((vals, (rows, cols)), shape=(self.n_var, self.n_var)).tocsr()
        self.Q = Q

    def _quadratic(self, v):
        return 0.5 * float(v @ (self.Q @ v)) + float(self.linear @ v), self.Q @ v + self.linear

    # ---- sparsity of the Jacobian (dense stage blocks + identities) and the Hessian ----------
    def _sparsity(self):
        N, nw, nx, ng = self.N, self.nw, self.nx, self.ng_stage
        # Jacobian nonzeros in our order: per stage, the (ng x nw) block, then the identity
        k = np.arange(N)
        r_block = (k[:, None, None] * ng + np.arange(ng)[None, :, None]) + 0 * np.arange(nw)[None, None, :]
        c_block = (k[:, None, None] * nw + np.arange(nw)[None, None, :]) + 0 * np.arange(ng)[None, :, None]
        r_eye = k[:, None] * ng + np.arange(nx)[None, :]
        c_eye = (k[:, None] + 1) * nw + np.arange(nx)[None, :]
        rows = np.concatenate([r_block.ravel(), r_eye.ravel()])
        cols = np.concatenate([c_block.ravel(), c_eye.ravel()])
        self.jac_sparsity, self.jac_order = _ccs(self.n_con, self.n_var, rows, cols)
        # Hessian (upper triangle): per stage the (nw x nw) block, plus the constant terms
        iu, ju = np.triu_indices(nw)
        hr = (k[:, None] * nw + iu[None, :]).ravel()
        hc = (k[:, None] * nw + ju[None, :]).ravel()
        Q = self.Q.tocoo()
        upper = Q.row <= Q.col
        rows = np.concatenate([hr, Q.row[upper]])
        cols = np.concatenate([hc, Q.col[upper]])
        keys = rows.astype(np.int64) * self.n_var + cols
        unique, inverse = np.unique(keys, return_inverse=True)
        self.hess_unique_inverse = inverse
        self.hess_n_block = hr.size
        self.hess_q_values = Q.data[upper]
        self.hess_sparsity, self.hess_order = _ccs(self.n_var, self.n_var, unique // self.n_var,
                                                   unique % self.n_var)
        # the "second" function's upper triangle comes column by column (for j, for i <= j);
        # upper_order picks its entries in the (iu, ju) order of the stage blocks above
        position = {(i, j): n for n, (i, j) in enumerate((i, j) for j in range(nw)
                                                         for i in range(j + 1))}
        self.upper_order = np.array([position[(i, j)] for i, j in zip(iu, ju)])

    # ---- evaluation at a point ----------------------------------------------------------------
    def _stage_inputs(self, v, theta):
        N, nw = self.N, self.nw
        W = v[:N * nw].reshape(N, nw)
        return W, np.broadcast_to(np.asarray(theta, float)[None, :], (N, len(theta)))

    def point(self, v, theta) -> _Point:
        key = (v.tobytes(), np.asarray(theta, float).tobytes())
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        W, th = self._stage_inputs(v, theta)
        z = self._newton(W, th, self._predicted(W))
        if z is None and self._last_z is not None:   # failed from the prediction: from Euler
            z = self._newton(W, th, None)
        if z is None:
            Phi = np.full((self.N, self.m), np.nan)
            z = np.full((self.N, self.nz), np.nan)
        else:
            self._last_z, self._last_w = z, W.copy()
            Phi = self.functions["outputs"](self._rows(W, z, th))
        point = _Point(z, Phi)
        if len(self._cache) > 8:
            self._cache.clear()
        self._cache[key] = point
        return point

    def _rows(self, W, z, th, *more):
        return np.concatenate([W, z, self.kh, th, *more], axis=1)

    def _predicted(self, W):
        """The collocation states at stages W predicted from the last point's, to first order:
        z_last + z_w (W - W_last), with z_w of the last point whose derivatives were taken (None
        before any point). Measured on VD-OCP-1, N = 150: 3.3 Newton steps per point on
        average; the chord method from the last point that it replaces (R_z^-1 of the last
        derivative point, linear convergence) took 7 residual evaluations per point and failed
        to converge in 27 of 61 points; the solve 11 % faster in CPU time, the same iterations
        and T to 1e-14 s (12 variants of (mu, B))."""
        if self._last_z is None:
            return None
        if self._last_zw is None:
            return self._last_z
        return self._last_z + np.einsum("kij,kj->ki", self._last_zw, W - self._last_w)

    def _newton(self, W, th, z):
        nz = self.nz
        if z is None:
            z = self.functions["guess"](np.concatenate([W, self.kh, th], axis=1))
        for _ in range(NEWTON_ITERATIONS):
            out = self.functions["newton"](self._rows(W, z, th))
            R = out[:, :nz]
            if not np.all(np.isfinite(R)):
                return None
            if np.abs(R).max() < NEWTON_TOLERANCE:
                return z
            step = out[:, nz:]
            if not np.all(np.isfinite(step)):            # a singular R_z
                return None
            z = z - step
            if np.abs(step).max() < 1e-14:
                return z
        return z if np.abs(R).max() < 1e3 * NEWTON_TOLERANCE else None

    def _first(self, v, theta, point):
        """(dPhi/dw (N, m, nw), R_z^-1 (N, nz^2) column by column) at the point (computed
        once; z_w (N, nz, nw) kept for the next point's prediction)."""
        if point.first is None:
            W, th = self._stage_inputs(v, theta)
            out = self.functions["first"](self._rows(W, point.z, th))
            N, m, nw, nz = self.N, self.m, self.nw, self.nz
            inverse = out[:, m * nw:m * nw + nz * nz]
            point.first = (out[:, :m * nw].reshape(N, nw, m).transpose(0, 2, 1), inverse)
            self._last_zw = out[:, m * nw + nz * nz:].reshape(N, nw, nz).transpose(0, 2, 1)
        return point.first

    # ---- the NLP functions -------------------------------------------------------------------
    def f(self, v, theta):
        point = self.point(v, theta)
        quadratic, _ = self._quadratic(v)
        return self.time_weight * float(point.Phi[:, self.nx].sum()) + quadratic

    def g(self, v, theta):
        point = self.point(v, theta)
        nxt = v[self.next_index].reshape(self.N, self.nx)
        gap = nxt - point.Phi[:, :self.nx]
        return np.concatenate([gap, point.Phi[:, self.nx + 1:]], axis=1).ravel()

    def grad_f(self, v, theta):
        """The objective's gradient (kept with the point: CasADi's IPOPT interface asks for it
        twice per iteration)."""
        point = self.point(v, theta)
        if "grad_f" not in point.extra:
            dPhi = self._first(v, theta, point)[0]
            grad = np.zeros(self.n_var)
            grad[:self.N * self.nw] = self.time_weight * dPhi[:, self.nx, :].ravel()
            point.extra["grad_f"] = grad + self._quadratic(v)[1]
        return point.extra["grad_f"]

    def jac_g(self, v, theta):
        point = self.point(v, theta)
        dPhi = self._first(v, theta, point)[0]
        nx = self.nx
        block = np.concatenate([-dPhi[:, :nx, :], dPhi[:, nx + 1:, :]], axis=1)  # (N, ng, nw)
        values = np.concatenate([block.ravel(), np.ones(self.N * nx)])
        return values[self.jac_order]

    def hess_lag(self, v, theta, sigma, lam):
        point = self.point(v, theta)
        N, nx = self.N, self.nx
        lam = lam.reshape(N, self.ng_stage)
        c = np.concatenate([-lam[:, :nx], np.full((N, 1), sigma * self.time_weight),
                            lam[:, nx:]], axis=1)                           # (N, m)
        W, th = self._stage_inputs(v, theta)
        inverse = self._first(v, theta, point)[1]
        reduced = self.functions["second"](self._rows(W, point.z, th, c, inverse))
        values = np.concatenate([reduced[:, self.upper_order].ravel(),
                                 sigma * self.hess_q_values])
        summed = np.bincount(self.hess_unique_inverse, weights=values,
                             minlength=self.hess_sparsity.nnz())
        return summed[self.hess_order]

    # ---- unscaled pieces for the result --------------------------------------------------------
    def unpack(self, v, theta):
        point = self.point(v, theta)
        N, nw, nx, d = self.N, self.nw, self.nx, self.d
        X = np.concatenate([v[:N * nw].reshape(N, nw)[:, :nx], v[None, N * nw:]], axis=0).T
        U = v[:N * nw].reshape(N, nw)[:, nx:].T
        Xc = point.z.reshape(N, d, nx).transpose(2, 0, 1).reshape(nx, N * d)
        dts = point.Phi[:, nx]
        return (X * self.xs[:, None], U * self.us[:, None], dts, self.f(v, theta),
                float(dts.sum()), Xc * self.xs[:, None], self.g(v, theta))


def _ccs(nrow, ncol, rows, cols):
    """A CasADi sparsity of the given (row, col) pairs (no duplicates) and the permutation that
    takes values in the given order to CasADi's column-major order."""
    rows, cols = np.asarray(rows, np.int64), np.asarray(cols, np.int64)
    order = np.lexsort((rows, cols))
    colind = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=ncol))])
    return ca.Sparsity(int(nrow), int(ncol), colind.tolist(), rows[order].tolist()), order


# --------------------------------------------------------------------------------------------
# callbacks for IPOPT
# --------------------------------------------------------------------------------------------
class _Callback(ca.Callback):
    def __init__(self, name, nlp: Condensed, kind):
        ca.Callback.__init__(self)
        self.nlp, self.kind = nlp, kind
        self.n_p = max(len(nlp.problem.model.parameter_names), 0)
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 4 if self.kind == "hess" else 2

    def get_n_out(self):
        return 1 if self.kind in ("f", "g", "hess") else 2

    def get_sparsity_in(self, i):
        nlp = self.nlp
        return [ca.Sparsity.dense(nlp.n_var, 1), ca.Sparsity.dense(self.n_p, 1),
                ca.Sparsity.dense(1, 1), ca.Sparsity.dense(nlp.n_con, 1)][i]

    def get_sparsity_out(self, i):
        nlp = self.nlp
        if self.kind == "f" or (self.kind == "grad" and i == 0):
            return ca.Sparsity.dense(1, 1)
        if self.kind == "grad":
            return ca.Sparsity.dense(nlp.n_var, 1)
        if self.kind == "g" or (self.kind == "jac" and i == 0):
            return ca.Sparsity.dense(nlp.n_con, 1)
        if self.kind == "jac":
            return nlp.jac_sparsity
        return nlp.hess_sparsity

    def has_eval_buffer(self):
        return True

    def eval_buffer(self, arg, res):
        """Zero-copy: arg and res are the nonzeros of the inputs and outputs (memoryviews)."""
        nlp = self.nlp
        v = np.frombuffer(arg[0], dtype=float).copy()
        theta = (np.frombuffer(arg[1], dtype=float).copy() if self.n_p and arg[1] is not None
                 else np.zeros(self.n_p))
        out = [None if r is None else np.frombuffer(r, dtype=float) for r in res]
        if self.kind in ("f", "g", "grad", "jac") and out[0] is not None:
            out[0][:] = nlp.f(v, theta) if self.kind in ("f", "grad") else nlp.g(v, theta)
        if self.kind == "grad" and out[1] is not None:
            out[1][:] = nlp.grad_f(v, theta)
        elif self.kind == "jac" and out[1] is not None:
            out[1][:] = nlp.jac_g(v, theta)
        elif self.kind == "hess" and out[0] is not None:
            sigma = float(np.frombuffer(arg[2], dtype=float)[0]) if arg[2] is not None else 0.0
            lam = (np.frombuffer(arg[3], dtype=float).copy() if arg[3] is not None
                   else np.zeros(nlp.n_con))
            out[0][:] = nlp.hess_lag(v, theta, sigma, lam)
        return 0


@dataclass
class CondensedSolver:
    """What :func:`scenarios.ocp.transcription.solve` needs from a condensed build: the NLP, its
    IPOPT solver and (made on first use) a second one over the same callbacks that starts from
    given multipliers (IPOPT's warm_start_init_point; a neighbour's solution in a sweep)."""

    nlp: Condensed
    solver: ca.Function
    callbacks: list
    make: object = None
    _warm: object = None

    def warm_solver(self):
        if self._warm is None:
            self._warm = self.make(warm=True)
        return self._warm


# IPOPT options of the condensed NLP (options.extra overrides them). Measured on VD-OCP-1,
# N = 150, 24 variants of (mu, B), run alternately in one process: without MUMPS's own scaling
# of the KKT matrix (the NLP is scaled already) and without IPOPT's residual check of each
# linear solve, 21 % less CPU time per solve (0.293 against 0.370 s median), the same
# iterations (44 median, 54 at most) and T equal to 3e-13 s. Dropping second-order corrections
# (max_soc 0) saved 6 % more but changed iterations (up to 70 from 46); not taken.
MUMPS_OPTIONS = {"mumps_scaling": 0, "fast_step_computation": "yes"}


def build(problem: Problem, options: SolverOptions, xs, us, mesh, curvature, collocation,
          evaluation: str = "auto") -> CondensedSolver:
    if options.solver != "ipopt":
        raise OCPError(f"condensed collocation is solved with IPOPT (its derivative callbacks); "
                       f"solver {options.solver!r} needs Transcription(condensed=False)")
    nlp = Condensed(problem, xs, us, mesh, curvature, collocation, evaluation)
    callbacks = [_Callback(f"condensed_{kind}", nlp, kind)
                 for kind in ("f", "g", "grad", "jac", "hess")]
    f_cb, g_cb, grad_cb, jac_cb, hess_cb = callbacks
    x = ca.MX.sym("x", nlp.n_var)
    p = ca.MX.sym("p", len(problem.model.parameter_names))

    def make(warm=False):
        plugin = {"tol": options.tolerance, "max_iter": options.max_iterations,
                  "print_level": options.print_level, "sb": "yes",
                  "linear_solver": options.linear_solver}
        if options.linear_solver == "mumps":
            plugin.update(MUMPS_OPTIONS)
        if warm:   # start from the given multipliers, close to the boundary as the neighbour was
            plugin.update({"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
                           "warm_start_bound_frac": 1e-9, "warm_start_slack_bound_push": 1e-9,
                           "warm_start_slack_bound_frac": 1e-9, "warm_start_mult_bound_push": 1e-9,
                           "mu_init": 1e-6})
        plugin.update(options.extra)
        return ca.nlpsol("ocp_condensed", "ipopt",
                         {"x": x, "p": p, "f": f_cb(x, p), "g": g_cb(x, p)},
                         {"print_time": False, "error_on_fail": False, "calc_lam_p": False, "no_nlp_grad": True,
                          "show_eval_warnings": False,
                          "grad_f": grad_cb, "jac_g": jac_cb, "hess_lag": hess_cb,
                          "ipopt": plugin})
    return CondensedSolver(nlp, make(), callbacks, make)
