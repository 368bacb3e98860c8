"""Exact sensitivities of steady-state handling metrics to tyre quantities (CasADi, implicit
function theorem), for any tyre model (the tyres' own ``variant`` with symbolic factors).

    from scenarios.studies import sensitivity
    result = sensitivity.sensitivities("midsize_sedan", model="single_track",
                                       quantities=("front.cornering_stiffness",
                                                   "rear.cornering_stiffness", "front.peak"))
    result.metrics["understeer_gradient_deg_per_g"], result.normalised[...]
    sensitivity.bar_chart(result, "sensitivities.png")

**Steady-state equations** (constant speed V, ISO 4138 quasi-steady state): those of
:func:`vehicle.steady_state.residual` in the mode "lateral_acceleration". Unknowns z = (the
model's dynamic states, road-wheel steer angle delta, longitudinal force command F); the path
states do not enter the dynamics. With u = m.control(delta, F):

    g(z, a; theta) = [ d(dynamic states)/dt from m.rhs(x, u) ;  speed - V ;  a_y(x, u) - a ] = 0

where a_y = dv_y/dt + v_x r and theta the tyre factors (CasADi symbols given to the tyres'
``variant``, :func:`scenarios.studies.factors.apply_factors`), so g is m.rhs itself built on
symbols — no second copy of the model.

**Metrics** at a reference lateral acceleration a_ref (default 1 m/s², inside the linear range;
a_ref = 0 exactly is avoided because the combined-slip formula's sqrt(sigma_x^2 + sigma_y^2) is
not differentiable at zero slip, where its exact jacobian is not finite):

* understeer gradient K = d delta/d a_y - L/V^2 at constant speed (SAE J670 / ISO 8855: the
  steer needed beyond the kinematic (Ackermann) steer L/R per unit lateral acceleration);
  d delta/d a = the delta-row of dz/da = -g_z^-1 g_a (implicit function theorem);
* yaw-rate gain r/delta of the steady state at a_ref [1/s];
* sideslip gradient d beta/d a_y at constant speed (``constant_speed_sideslip_gradient_deg_per_g``:
  ISO 4138's constant-speed value, b/V^2 below the constant-radius one that
  steady_state_cornering reports unprefixed; K is the same in both tests in the linear range);
* maximum lateral acceleration: the fold of the branch z(a) (the turning point where g_z is
  singular), solved as the extended system (Moore & Spence 1980, SIAM J. Numer. Anal. 17:567)
  G(z, w, a) = [g ; g_z w ; c^T w - 1] = 0.

**Derivatives** (the implicit function theorem, e.g. Nocedal & Wright, Numerical Optimization,
2nd ed., §A.2): for a metric h(z, a, theta) at a root of g, dh/dtheta = h_theta - h_z g_z^-1
g_theta; K itself contains g_z^-1, so CasADi differentiates that expression symbolically (second
derivatives of m.rhs, exact). For the fold, d a_max/dtheta = -[G_y^-1 G_theta] of the a row.
The test checks them against central differences of sweep results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vehicle import GRAVITY_M_S2

from scenarios.errors import ScenarioError
from scenarios.registry import Parameter, ScenarioResult, scenario
from scenarios.studies.factors import build_model, with_factors

DEG = 180.0 / math.pi
FOLD_NEIGHBOURHOOD = 0.1   # the fold's Newton iterates stay within this many a_step of the
                           # branch's last converged level (or the case has no fold)
CONTINUITY = 0.5           # a march step is accepted only when Newton's correction of the
                           # tangent prediction is at most this fraction of the predicted change
                           # (scaled unknowns): the solution stays on the branch it started on
MAX_CHANGE = 0.01          # and the predicted change of the scaled unknowns is at most this
KINK = 0.005               # (or the correction below this, scaled)


def _casadi():
    import casadi
    return casadi


def with_factor_symbols(p, quantities, symbols):
    """Vehicle parameters p with tyres whose quantities are multiplied by CasADi symbols (the
    tyres' own ``variant``: any tyre model; a quantity a tyre lacks is a one-line
    ScenarioError)."""
    import tyre
    try:
        return with_factors(p, {q: symbols[i] for i, q in enumerate(quantities)})
    except tyre.TyreError as error:
        raise ScenarioError(str(error).splitlines()[0]) from None


class SteadyStateEquations:
    """g(z, a; theta) of the module docstring for vehicle parameters p, model kind and speed,
    with the tyre factors ``quantities`` (sweep parameter names, e.g. "front.cornering_stiffness")
    as symbols (g from :func:`vehicle.steady_state.residual` on the model with symbolic tyres);
    exact metric and derivative Functions, and a Newton solver batched over cases (with the
    cases' factors as the third input of the exact jacobian, many times cheaper than forward
    differences on tyres holding arrays)."""

    def __init__(self, p, model: str = "single_track", quantities=(), speed_m_s: float = 80 / 3.6):
        ca = _casadi()
        from vehicle import steady_state
        self.p, self.model_kind, self.speed_m_s = p, model, float(speed_m_s)
        self.quantities = tuple(quantities)
        if model == "single_track_linear" and self.quantities:
            raise ScenarioError("the linear single-track takes its cornering stiffness from the "
                                "tyre numerically at construction: no tyre sensitivities")
        k = len(self.quantities)
        theta = ca.SX.sym("theta", max(k, 1))
        m = build_model(with_factor_symbols(p, self.quantities, [theta[i] for i in range(k)]),
                        model)
        self.numeric_model = build_model(p, model)
        layout = steady_state.unknowns(m)
        self.z_names = layout.names
        self.nz = nz = len(layout)
        self.steer_index, self.force_index = layout.steer_angle_rad, layout.longitudinal_force_n
        z = ca.SX.sym("z", nz)
        a = ca.SX.sym("a")
        g = steady_state.residual(m, z, self.speed_m_s, "lateral_acceleration", a)
        gz = ca.jacobian(g, z)
        x = ca.vertcat(*[z[layout.index(n)] if n in layout else 0.0 for n in m.state_names])
        out = m.outputs(x, m.control(z[self.steer_index], z[self.force_index]))
        self._g = ca.Function("g", [z, a, theta], [g, gz])
        self._g_only = ca.Function("g_only", [z, a, theta], [g])
        self._symbols = dict(z=z, a=a, theta=theta, g=g, gz=gz, out=out)
        self._built = False
        self._maps: dict[Any, Any] = {}

    def _build_metrics(self):
        """The metric, derivative and fold Functions (built on first use: a step steer needs
        only g)."""
        if self._built:
            return
        ca = _casadi()
        z, a, theta = self._symbols["z"], self._symbols["a"], self._symbols["theta"]
        g, gz, out = self._symbols["g"], self._symbols["gz"], self._symbols["out"]
        nz = self.nz
        ga = ca.jacobian(g, a)
        gt = ca.jacobian(g, theta)
        # metrics at a root (module docstring)
        dz_da = -ca.solve(gz, ga)
        wheelbase = float(self.p.wheelbase_m)
        yaw = out["yaw_rate_rad_s"]
        sideslip = out["sideslip_angle_rad"]
        understeer = dz_da[self.steer_index] - wheelbase / self.speed_m_s ** 2
        gain = yaw / z[self.steer_index]
        sideslip_gradient = ca.jacobian(sideslip, z) @ dz_da
        h = ca.vertcat(understeer, gain, sideslip_gradient)
        dz_dt = -ca.solve(gz, gt)
        dh_dt = ca.jacobian(h, theta) + ca.jacobian(h, z) @ dz_dt
        self._metrics = ca.Function("metrics", [z, a, theta], [h, dh_dt])
        # fold (maximum lateral acceleration): y = (z, w, a), c fixed
        w = ca.SX.sym("w", nz)
        c = ca.SX.sym("c", nz)
        y = ca.vertcat(z, w, a)
        G = ca.vertcat(g, gz @ w, ca.dot(c, w) - 1.0)
        Gy = ca.jacobian(G, y)
        Gt = ca.jacobian(G, theta)
        self._fold = ca.Function("fold", [y, theta, c], [G, Gy])
        self._fold_derivative = ca.Function("fold_derivative", [y, theta, c],
                                            [-ca.solve(Gy, Gt)[2 * nz, :]])
        self._ga = ca.Function("g_a", [z, a, theta], [ga])
        self._built = True

    # ------------------------------------------------------------------ batched evaluation
    def _mapped(self, function, m: int):
        key = (function.name(), m)
        if key not in self._maps:
            self._maps[key] = function.map(m)
        return self._maps[key]

    @staticmethod
    def _blocks(matrix, rows: int, m: int, cols: int) -> np.ndarray:
        """(M, rows, cols) from a mapped Function's (rows, cols*M) output."""
        return np.asarray(matrix).reshape(rows, m, cols).transpose(1, 0, 2)

    def theta(self, factors, m: int) -> np.ndarray:
        k = max(len(self.quantities), 1)
        if factors is None or len(self.quantities) == 0:
            return np.ones((k, m))
        return np.broadcast_to(np.asarray(factors, float).reshape(len(self.quantities), -1),
                               (k, m)).copy()

    def residual(self, z, a, theta):
        m = z.shape[1]
        g, gz = self._mapped(self._g, m)(z, np.broadcast_to(a, (1, m)), theta)
        return np.asarray(g), self._blocks(gz, self.nz, m, self.nz)

    def residual_only(self, z, a, theta):
        m = z.shape[1]
        return np.asarray(self._mapped(self._g_only, m)(z, np.broadcast_to(a, (1, m)), theta))

    def newton(self, z, a, theta, tolerance=1e-9, iterations=25):
        """Solve g(z, a; theta) = 0 for every case (columns) from z: the batched damped Newton
        of vehicle.steady_state (:func:`~vehicle.steady_state.batched_newton`, rows scaled by
        :func:`~vehicle.steady_state.row_scale` as solve_batch does) on the exact jacobian of g
        with the cases' factors theta. a: a number or (1, M). Returns (z, converged (M,), sign of
        det g_z (M,))."""
        from vehicle import steady_state
        m = z.shape[1]
        a = np.broadcast_to(np.asarray(a, float).reshape(1, -1), (1, m))
        z = np.array(z, float)
        g, J = self.residual(z, a, theta)
        D = steady_state.row_scale(J)

        def evaluate(point):
            g, J = self.residual(point, a, theta)
            return D * g, D.T[:, :, None] * J

        z, norm, g, J = steady_state.batched_newton(
            z, D * g, D.T[:, :, None] * J,
            lambda trial: np.abs(D * self.residual_only(trial, a, theta)).max(axis=0),
            evaluate, tolerance, iterations)
        with np.errstate(all="ignore"):
            sign = np.sign(np.linalg.det(J))
        return z, norm <= tolerance * 10, sign

    def solve(self, a_target, theta, steps: int = 4):
        """Steady states at lateral acceleration a_target (same for every case) by natural
        continuation in ``steps`` equal steps from vehicle.steady_state.initial_guess (rolling
        without slip, the kinematic steer). A case fails where Newton does not converge or
        det g_z changes sign (the branch turned: a_target is unreachable). Returns
        (z, ok, reason)."""
        from vehicle import steady_state
        m = theta.shape[1]
        levels = np.linspace(0.0, float(a_target), steps + 1)[1:]
        steer, yaw_rate = steady_state.kinematic_guess(self.numeric_model, self.speed_m_s,
                                                       "lateral_acceleration", levels[0])
        z = steady_state.initial_guess(self.numeric_model, self.speed_m_s, steer, yaw_rate,
                                       cases=m)
        ok = np.ones(m, bool)
        reason = np.full(m, "", dtype=object)
        sign0 = None
        for level in levels:
            z, converged, sign = self.newton(z, level, theta)
            if sign0 is None:
                sign0 = sign
            lost = ok & ~converged
            reason[lost] = (f"unreachable target: no steady state at lateral acceleration "
                            f"{level:g} m/s^2 (Newton did not converge)")
            turned = ok & converged & (sign != sign0)
            reason[turned] = (f"unreachable target: the steady-state branch turns before "
                              f"{level:g} m/s^2")
            ok &= converged & (sign == sign0)
        return z, ok, reason

    def tangent(self, z, a, theta) -> np.ndarray:
        """dz/da = -g_z^-1 g_a (nz, M) at the points z (the branch's tangent, implicit function
        theorem); 0 in a column whose g_z is singular or not finite."""
        m = z.shape[1]
        self._build_metrics()
        a = np.broadcast_to(np.asarray(a, float).reshape(1, -1), (1, m))
        _, J = self.residual(z, a, theta)
        ga = np.asarray(self._mapped(self._ga, m)(z, a, theta))
        t = np.zeros_like(z)
        finite = np.all(np.isfinite(J.reshape(m, -1)), axis=1) & np.all(np.isfinite(ga), axis=0)
        for i in np.flatnonzero(finite):
            try:
                t[:, i] = -np.linalg.solve(J[i], ga[:, i])
            except np.linalg.LinAlgError:
                pass
        t[:, ~np.all(np.isfinite(t), axis=0)] = 0.0
        return t

    def metrics(self, z, a, theta):
        """(understeer gradient [rad/(m/s^2)], yaw-rate gain [1/s], sideslip gradient
        [rad/(m/s^2)]) per case, and their derivatives (M, 3, k) with respect to theta."""
        m = z.shape[1]
        self._build_metrics()
        h, dh = self._mapped(self._metrics, m)(z, np.broadcast_to(a, (1, m)), theta)
        k = max(len(self.quantities), 1)
        return np.asarray(h), self._blocks(dh, 3, m, k)

    def maximum_lateral_acceleration(self, theta, a_start=1.0, a_step=1.0, a_limit=20.0,
                                     refinements=10):
        """a_max per case: march the branch up in a until it fails, bisect the last step
        ``refinements`` times (the last converged level: a_max to a_step/2^refinements); each
        step is a predictor-corrector one (Newton from the tangent prediction, the step accepted
        only close to it, its predicted change bounded: see the comments below), so the march
        stays on the branch it started on and a_max is that branch's first turning point,
        then solve the fold system for the exact turning point and its derivative (Newton from
        the null vector of g_z at the last level, its iterates kept within FOLD_NEIGHBOURHOOD
        a_step of that level; the fold accepted within 2 a_step/2^refinements of it). Where the
        branch ends without a smooth fold (a tyre force command held at its limit, say) the
        bisected level is a_max and its derivative is NaN. Returns (a_max, d a_max/d theta
        (M, k), ok)."""
        m = theta.shape[1]
        self._build_metrics()
        z, ok, _ = self.solve(a_start, theta)
        sign0 = self.newton(z, a_start, theta)[2]
        level = np.full(m, float(a_start))
        step = np.full(m, float(a_step))
        running = ok.copy()
        # predictor-corrector: each step starts Newton from the tangent prediction
        # z + dz/da (a' - a) and is accepted only where Newton converges close to it (the
        # correction at most CONTINUITY times the predicted change, unknowns scaled by their
        # size at a_start plus their change over one a_step there) with det g_z of unchanged
        # sign. Near a fold z(a) ~ z* - c sqrt(a* - a): the correction of a step reaching
        # a fraction x of the way to a* is (2(1 - sqrt(1 - x))/x - 1) of the prediction, 0.5 at
        # x = 0.89, so the steps up the branch pass; a Newton that converges to another part of
        # the solution set (on a slightly asymmetric tyre pair, past the fold and a second
        # turn, same det sign) is far from the prediction and is refused, the step halved.
        tangent = self.tangent(z, level, theta)
        floor = float(a_step) * np.abs(tangent)          # change over one a_step at a_start

        def scale(z):
            with np.errstate(all="ignore"):
                size = np.abs(z) + floor
            return np.where(np.isfinite(size) & (size > 0), size, 1.0)

        size = scale(z)
        smallest = a_step / 2 ** refinements
        rate = np.linalg.norm(tangent / size, axis=0)     # scaled change per unit a
        for _ in range(2000):
            # the predicted change is kept below MAX_CHANGE (the step halved before Newton): near
            # a fold the tangent grows without bound, and a trust region proportional to it
            # would reach the other parts of the solution set
            too_far = running & (step * rate > MAX_CHANGE)
            while too_far.any():
                step[too_far] *= 0.5
                running &= ~(too_far & (step < smallest))
                too_far = running & (step * rate > MAX_CHANGE)
            if not running.any():
                break
            trial_level = np.where(running, level + step, level)
            change = tangent * (trial_level - level)
            prediction = z + change
            trial, converged, sign = self.newton(prediction, trial_level[None, :], theta)
            with np.errstate(all="ignore"):
                correction = np.linalg.norm((trial - prediction) / size, axis=0)
                predicted = np.linalg.norm(change / size, axis=0)
            # (a correction below KINK passes too: where the branch bends sharply, the
            # correction is a fixed fraction of the step and passes once the step is small)
            near = (correction <= np.maximum(CONTINUITY * predicted, KINK)) | (predicted == 0.0)
            good = running & converged & (sign == sign0) & near
            z[:, good], level[good] = trial[:, good], trial_level[good]
            if good.any():
                tangent[:, good] = self.tangent(z, level, theta)[:, good]
                size = scale(z)
                rate = np.linalg.norm(tangent / size, axis=0)
            step[good] = np.minimum(2.0 * step[good], float(a_step))
            shrink = running & ~good
            step[shrink] *= 0.5
            running &= ~(shrink & (step < smallest))
            running &= level < a_limit
        # fold: null vector of g_z at the last point, then Newton on the extended system
        _, J = self.residual(z, level[None, :], theta)
        w = np.stack([np.linalg.svd(J[i])[2][-1] if np.all(np.isfinite(J[i]))
                      else np.ones(self.nz) for i in range(m)], axis=1)
        c = w.copy()
        y = np.vstack([z, w, level[None, :]])
        fold = self._mapped(self._fold, m)
        ny = 2 * self.nz + 1
        # (the start's |G| is tiny, w being the null vector at the last point: the first step,
        # which moves a to the fold, raises it; an iterate is dropped only when it leaves the
        # neighbourhood of the branch's end, not for a norm above the start's)
        active = np.all(np.isfinite(y), axis=0)
        for _ in range(30):
            G, Gy = fold(y, theta, c)
            G = np.asarray(G)
            norm = np.abs(G).max(axis=0)
            active &= np.isfinite(norm) & (np.abs(y[-1] - level) < FOLD_NEIGHBOURHOOD * a_step)
            active &= norm > 1e-10
            if not active.any():
                break
            B = self._blocks(Gy, ny, m, ny)
            for i in np.flatnonzero(active):
                try:
                    y[:, i] = y[:, i] + np.linalg.solve(B[i], -G[:, i])
                except np.linalg.LinAlgError:
                    active[i] = False
        G = np.asarray(fold(y, theta, c)[0])
        # the branch's own fold lies within about the bisection's resolution of its last level
        # (the march's Newton fails from there on); twice that is accepted, so that a case whose
        # march stopped a little short still gets its fold (one case at its bisected level among
        # neighbours at their folds would spoil every difference across the cases)
        fold_ok = ((np.abs(G).max(axis=0) < 1e-8)
                   & (np.abs(y[-1] - level) < 2.0 * a_step / 2 ** refinements))
        derivative = self._blocks(self._mapped(self._fold_derivative, m)(y, theta, c), 1, m,
                                  max(len(self.quantities), 1))[:, 0, :]
        a_max = np.where(fold_ok, y[-1], level)
        derivative = np.where(fold_ok[:, None], derivative, np.nan)
        return a_max, derivative, ok & (level > a_start) & (level < a_limit)


METRIC_NAMES = ("understeer_gradient_deg_per_g", "yaw_rate_gain_1_per_s",
                "max_lateral_acceleration_m_s2")
_TO_DEG_PER_G = DEG * GRAVITY_M_S2       # rad/(m/s^2) -> deg/g


def evaluate(equations: SteadyStateEquations, theta, reference_lateral_acceleration_m_s2=1.0):
    """Metrics and their derivatives for cases theta (k, M): dict name -> (M,), dict name ->
    (M, k), failure reasons (M,)."""
    a_ref = float(reference_lateral_acceleration_m_s2)
    z, ok, reason = equations.solve(a_ref, theta)
    h, dh = equations.metrics(z, a_ref, theta)
    a_max, da_max, ok_max = equations.maximum_lateral_acceleration(theta, a_start=a_ref)
    L = float(equations.p.wheelbase_m)
    K = h[0]
    values = {
        "understeer_gradient_deg_per_g": K * _TO_DEG_PER_G,
        "yaw_rate_gain_1_per_s": h[1],
        "constant_speed_sideslip_gradient_deg_per_g": h[2] * _TO_DEG_PER_G,
        "max_lateral_acceleration_m_s2": np.where(ok_max, a_max, np.nan),
        "characteristic_speed_m_s": np.where(K > 0, np.sqrt(np.abs(L / K)), np.nan),
        "critical_speed_m_s": np.where(K < 0, np.sqrt(np.abs(L / K)), np.nan),
    }
    derivatives = {
        "understeer_gradient_deg_per_g": dh[:, 0, :] * _TO_DEG_PER_G,
        "yaw_rate_gain_1_per_s": dh[:, 1, :],
        "max_lateral_acceleration_m_s2": np.where(ok_max[:, None], da_max, np.nan),
    }
    for name in values:
        values[name] = np.where(ok, values[name], np.nan)
    reason = np.where(ok, reason, reason)
    return values, derivatives, reason.astype(str)


# --------------------------------------------------------------------------------------------
# Built once per process (the sweep's steady_state cases, scenarios.studies.sweep.cases)

_CACHE: dict = {}


def _parameters_key(p) -> str:
    import dataclasses
    plain = [(f.name, getattr(p, f.name)) for f in dataclasses.fields(p)
             if isinstance(getattr(p, f.name), (int, float, str))]
    tyres = (p.tyre_front.coefficients, p.tyre_rear.coefficients)
    return repr((plain, tyres))


def cached_equations(p, model, quantities, speed_m_s) -> SteadyStateEquations:
    """SteadyStateEquations, built once per process for the same inputs (a worker evaluates many
    chunks of one sweep; building the CasADi functions is the expensive part)."""
    key = (_parameters_key(p), model, tuple(quantities), float(speed_m_s))
    if key not in _CACHE:
        if len(_CACHE) > 8:
            _CACHE.clear()
        _CACHE[key] = SteadyStateEquations(p, model, quantities, speed_m_s)
    return _CACHE[key]


# --------------------------------------------------------------------------------------------
# Sensitivities at one point

@dataclass
class SensitivityResult:
    """Metrics at the point, their derivatives d metric/d factor and the normalised (logarithmic)
    sensitivities d ln(metric)/d ln(factor) = factor/metric d metric/d factor."""
    quantities: tuple
    factors: np.ndarray
    metrics: dict
    derivatives: dict
    normalised: dict = field(default_factory=dict)


def sensitivities(vehicle_name="midsize_sedan", model="single_track",
                  quantities=("front.cornering_stiffness", "rear.cornering_stiffness",
                              "front.peak", "rear.peak"),
                  factors=None, speed_m_s=80 / 3.6, reference_lateral_acceleration_m_s2=1.0,
                  front_tyre=None, rear_tyre=None) -> SensitivityResult:
    """Exact derivatives of the steady-state metrics with respect to tyre factors (CasADi, IFT)."""
    import vehicle
    p = vehicle.load(vehicle_name) if isinstance(vehicle_name, str) else vehicle_name
    if front_tyre is not None or rear_tyre is not None:
        p = p.with_tyres(front=front_tyre, rear=rear_tyre)
    quantities = tuple(quantities)
    factors = np.ones(len(quantities)) if factors is None else np.asarray(factors, float)
    equations = cached_equations(p, model, quantities, speed_m_s)
    values, derivatives, reason = evaluate(equations, factors.reshape(-1, 1),
                                           reference_lateral_acceleration_m_s2)
    if reason[0]:
        raise ScenarioError(reason[0])
    metrics = {k: float(v[0]) for k, v in values.items()}
    derivs = {k: v[0] for k, v in derivatives.items()}
    normalised = {k: factors * derivs[k] / metrics[k] for k in derivs}
    return SensitivityResult(quantities, factors, metrics, derivs, normalised)


_LEGEND = {"understeer_gradient_deg_per_g": "understeer gradient (deg/g)",
           "yaw_rate_gain_1_per_s": "yaw-rate gain (1/s)",
           "max_lateral_acceleration_m_s2": "maximum lateral acceleration (m/s²)"}


def bar_chart(result: SensitivityResult, path=None, title=None):
    """Grouped bars of the normalised sensitivities (one group per tyre quantity)."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(11.0, 5.0))
    names = list(result.normalised)
    width = 0.8 / len(names)
    x = np.arange(len(result.quantities))
    for i, name in enumerate(names):
        ax.bar(x + (i - (len(names) - 1) / 2) * width, result.normalised[name], width,
               label=_LEGEND.get(name, name.replace("_", " ")))
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x)
    ax.set_xticklabels([q.replace(".", "\n").replace("_", "\n") for q in result.quantities],
                       fontsize=8)
    ax.set_ylabel("normalised sensitivity d ln(metric) / d ln(factor) [-]")
    ax.set_xlabel("tyre quantity (factor on the coefficients)")
    ax.set_title(title or "Which tyre quantity matters most (steady-state cornering)")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


# --------------------------------------------------------------------------------------------
# Gallery scenario

GALLERY_QUANTITIES = ("front.cornering_stiffness", "rear.cornering_stiffness", "front.peak",
                      "rear.peak", "front.shape", "rear.shape", "front.curvature",
                      "rear.curvature")


@scenario("steady_state_sensitivity",
          "exact sensitivities (CasADi, implicit function theorem) of the understeer gradient, "
          "yaw-rate gain and maximum lateral acceleration to the tyres' typifying quantities",
          parameters=(Parameter("model", "single_track", "-", "vehicle model",
                                choices=("single_track", "two_track")),
                      Parameter("speed_m_s", 80.0 / 3.6, "m/s", "steady-state speed", low=5.0,
                                high=60.0),
                      Parameter("reference_lateral_acceleration_m_s2", 1.0, "m/s^2",
                                "where the linear-range metrics are taken", low=0.05,
                                high=6.0)))
def steady_state_sensitivity(setup, parameters):
    p = setup.parameters()
    quantities, left_out = gallery_quantities(p)
    result = sensitivities(p, parameters.model, quantities,
                           speed_m_s=parameters.speed_m_s,
                           reference_lateral_acceleration_m_s2=
                           parameters.reference_lateral_acceleration_m_s2)
    fig = bar_chart(result, title=f"Normalised sensitivities of steady-state cornering: "
                                  f"{p.name}, {parameters.model}, "
                                  f"{parameters.speed_m_s * 3.6:.0f} km/h")
    metrics = {k: (v if math.isfinite(v) else None) for k, v in result.metrics.items()}
    for name, values in result.normalised.items():
        finite = np.where(np.isfinite(values), np.abs(values), -1.0)
        metrics[f"most_influential_quantity_on_{name}"] = (
            result.quantities[int(np.argmax(finite))] if np.any(finite >= 0) else None)
    columns = {"quantity": np.array(result.quantities)}
    for name in result.derivatives:
        columns[f"d_{name}_per_factor"] = result.derivatives[name]
        columns[f"normalised_{name}"] = result.normalised[name]
    notes = ["normalised sensitivity = d ln(metric) / d ln(factor) at factor 1; NaN for the "
             "maximum lateral acceleration where the steady-state branch ends without a smooth "
             "fold"]
    if left_out:
        notes.append(f"left out (the tyre does not vary them): {', '.join(left_out)}")
    return ScenarioResult(metrics=metrics, columns=columns, figure=fig, notes=notes)


def gallery_quantities(p) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(GALLERY_QUANTITIES the axles' tyres vary, those they do not): an MF 6 tyre has no
    ``shape`` or ``curvature`` of the 1987 kind."""
    tyres = {"front": p.tyre_front, "rear": p.tyre_rear}
    kept = tuple(q for q in GALLERY_QUANTITIES
                 if q.partition(".")[2] in tyres[q.partition(".")[0]].variant_quantities())
    return kept, tuple(q for q in GALLERY_QUANTITIES if q not in kept)
