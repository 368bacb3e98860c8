"""Steady states of a vehicle model: the one definition (ISO 4138 quasi-steady state).

    from vehicle import steady_state
    s = steady_state.solve(m, 20.0, "lateral_acceleration", 4.0)     # -> SteadyState
    s.x, s.u, s.steer_angle_rad, s.longitudinal_force_n, s.outputs["yaw_rate_rad_s"]
    b = steady_state.solve_batch(m, 20.0, "lateral_acceleration", [1.0, 4.0, 9.0])
    b.converged, b.steer_angle_rad, b.reason                          # (M,) each

**Unknowns** ``z = (every dynamic state, road-wheel steer angle [rad], longitudinal force
command [N])`` (:func:`unknowns`: their Layout); the path states x, y and yaw angle do not enter
the dynamics and are 0. **Equations** (:func:`residual`, written once for floats, numpy arrays
(nz, M) and CasADi symbols):

    d(dynamic state)/dt = 0                    one row per dynamic state (the model's rhs)
    V - speed = 0                              the held speed: V = sqrt(vx^2 + vy^2) (the path
                                               speed, ISO 4138; held_speed="path") or V = vx
                                               (held_speed="forward", the closed forms' speed)
    one closure, the mode:
      "radius"                 r R - V = 0      (constant radius R [m]: path radius V/r)
      "steer"                  delta - value = 0
      "lateral_acceleration"   a_y - value = 0  (a_y = dv_y/dt + v_x r, the body-axis lateral
                                               acceleration, equal to the output
                                               lateral_acceleration_m_s2)

The speed row and the closure are written with the sign "expression - parameter".

**Solvers.** :func:`solve`: Newton's method with a backtracking (Armijo) line search on the exact
jacobian of :func:`casadi_function` (cached per model and mode), central differences at a point
where that jacobian is not finite (a tyre at exactly zero combined slip), one polishing step
after convergence. :func:`solve_batch`: the same Newton batched over M cases in numpy (also for
models whose tyres hold arrays, then with a forward-difference jacobian on the numpy rhs), by
natural continuation from straight running in ``steps`` equal steps of the target; a case fails,
with a reason, where Newton does not converge or the sign of det(dF/dz) changes on the way (the
branch turned: the target is beyond the limit). A failed case's x, u, steer and force are NaN.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from tyre import backend as _backend
from tyre.typing import ArrayLike

from vehicle.errors import VehicleError
from vehicle.layout import Layout

if TYPE_CHECKING:
    import casadi

    from vehicle.model import Model
    from vehicle.parameters import VehicleParameters

MODES = ("radius", "steer", "lateral_acceleration")
HELD_SPEEDS = ("path", "forward")
UNKNOWN_INPUTS = ("steer_angle_rad", "longitudinal_force_n")

ARMIJO = 1e-4              # sufficient decrease factor of the line search
MIN_STEP_FRACTION = 1e-4   # the line search gives up below this step fraction
BATCH_HALVINGS = 10        # step halvings per batched Newton iteration


# --------------------------------------------------------------------------- definition

def unknowns(model: Model) -> Layout:
    """The Layout of z: the dynamic states, then steer_angle_rad and longitudinal_force_n."""
    layout = model.__dict__.get("_steady_unknowns")
    if layout is None:
        layout = Layout(model.dynamic_state_names + UNKNOWN_INPUTS, "steady-state unknown")
        model.__dict__["_steady_unknowns"] = layout
    return layout


def _check(mode, held_speed):
    if mode not in MODES:
        raise VehicleError(f"steady-state mode {mode!r}; expected one of {MODES}")
    if held_speed not in HELD_SPEEDS:
        raise VehicleError(f"held_speed = {held_speed!r}; expected one of {HELD_SPEEDS}")


def _state_and_input(model, z, rear_steer_angle_rad=0.0):
    """(x, u, steer, force) from z: floats (nz,), numpy (nz, M) or a CasADi vector."""
    z_layout = unknowns(model)
    steer = z[z_layout.steer_angle_rad]
    force = z[z_layout.longitudinal_force_n]
    if _backend.is_symbolic(z):
        import casadi
        parts = [z[z_layout.index(name)] if name in z_layout else 0.0
                 for name in model.state_names]
        x = casadi.vertcat(*parts)
    else:
        z = np.asarray(z, dtype=float)
        x = np.zeros((model.n_states,) + z.shape[1:])
        for name in model.dynamic_state_names:
            x[model.states.index(name)] = z[z_layout.index(name)]
    if rear_steer_angle_rad == 0.0:       # a parameter, not a value of the equations
        u = model.control(steer, force)
    else:
        u = model.control(steer, force, rear_steer_angle_rad)
    return x, u, steer, force


def residual(model: Model, z: ArrayLike, speed_m_s: ArrayLike, mode: str, value: ArrayLike, *,
             held_speed: str = "path", rear_steer_angle_rad: ArrayLike = 0.0) -> ArrayLike:
    """F(z): the steady-state equations of the module docstring, THE definition.

    z: floats (nz,), numpy (nz, M) or a CasADi vector (then F is an expression); speed_m_s [m/s]
    and value (the mode's target: radius [m], steer [rad] or lateral acceleration [m/s^2]) may
    be numbers, arrays over the cases or symbols. Returns a numpy array (nz,) / (nz, M) or a
    CasADi column. A numeric steer beyond max_steer_rad raises VehicleError (model.control).
    """
    _check(mode, held_speed)
    s = model.states
    x, u, steer, force = _state_and_input(model, z, rear_steer_angle_rad)
    dx = model.rhs(x, u)
    vx, vy, yaw_rate = x[s.vx_m_s], x[s.vy_m_s], x[s.yaw_rate_rad_s]
    if held_speed == "path":
        bk = _backend.CASADI if _backend.is_symbolic(x) else _backend.NUMPY
        speed = bk.sqrt(vx * vx + vy * vy)
    else:
        speed = vx
    if mode == "radius":
        closure = yaw_rate * value - speed
    elif mode == "steer":
        closure = steer - value
    else:
        closure = (dx[s.vy_m_s] + vx * yaw_rate) - value
    rows = [dx[s.index(name)] for name in model.dynamic_state_names]
    rows += [speed - speed_m_s, closure]
    if _backend.is_symbolic(x):
        import casadi
        return casadi.vertcat(*rows)
    return np.array(np.broadcast_arrays(*rows))


def casadi_function(model: Model, mode: str, *, held_speed: str = "path",
                    rear_steer_angle_rad: ArrayLike = 0.0,
                    parameters: casadi.SX | None = None) -> casadi.Function:
    """casadi.Function("steady", [z, p], [F, J]) with p = (speed [m/s], value), J = dF/dz exact;
    built once per model, mode, held speed and rear steer (cached on the model).

    parameters: an SX column of the free symbols the model's tyres hold (tyre.with_parameters
    with symbols); it becomes a third input "theta" (then not cached: the caller keeps it).
    """
    _check(mode, held_speed)
    import casadi
    key = (mode, held_speed, float(rear_steer_angle_rad))
    cache = model.__dict__.setdefault("_steady_functions", {})
    if parameters is None and key in cache:
        return cache[key]
    nz = len(unknowns(model))
    z = casadi.SX.sym("z", nz)
    p = casadi.SX.sym("p", 2)
    F = residual(model, z, p[0], mode, p[1], held_speed=held_speed,
                 rear_steer_angle_rad=rear_steer_angle_rad)
    J = casadi.jacobian(F, z)
    if parameters is not None:
        return casadi.Function("steady", [z, p, parameters], [F, J], ["z", "p", "theta"],
                               ["F", "J"])
    function = casadi.Function("steady", [z, p], [F, J], ["z", "p"], ["F", "J"])
    cache[key] = function
    return function


# --------------------------------------------------------------------------- results

@dataclass
class SteadyState:
    """One steady state: the full state x (path states 0), the input u, the steer angle [rad]
    and longitudinal force command [N] that hold it, and the model's named outputs (floats)."""

    x: np.ndarray
    u: np.ndarray
    steer_angle_rad: float
    longitudinal_force_n: float
    outputs: dict

    def unknowns(self, model: Model) -> np.ndarray:
        """z of this state (a warm start for :func:`solve` or a continuation)."""
        return np.concatenate([[self.x[model.states.index(n)] for n in model.dynamic_state_names],
                               [self.steer_angle_rad, self.longitudinal_force_n]])


@dataclass
class BatchSteadyState:
    """Steady states of M cases: z (nz, M) the last iterates; x (n, M), u (m, M),
    steer_angle_rad (M,), longitudinal_force_n (M,) NaN where a case failed; converged (M,)
    bool; reason (M,) str ("" where converged); residual_norm (M,) max-norm of F; the outputs
    (name -> (M,)) computed on first access."""

    model: Model = field(repr=False)
    z: np.ndarray
    x: np.ndarray
    u: np.ndarray
    steer_angle_rad: np.ndarray
    longitudinal_force_n: np.ndarray
    converged: np.ndarray
    reason: np.ndarray
    residual_norm: np.ndarray
    _outputs: dict | None = field(default=None, repr=False)

    def __len__(self):
        return self.z.shape[1]

    @property
    def outputs(self) -> dict:
        if self._outputs is None:
            with np.errstate(all="ignore"):
                self._outputs = self.model.outputs(self.x, self.u)
        return self._outputs


def state_of(model: Model, z: ArrayLike, rear_steer_angle_rad: ArrayLike = 0.0) -> SteadyState:
    """The SteadyState of a converged z (nz,)."""
    z = np.asarray(z, dtype=float)
    x, u, steer, force = _state_and_input(model, z, rear_steer_angle_rad)
    u = np.asarray(u, dtype=float)
    out = {k: float(np.asarray(v, dtype=float)) for k, v in model.outputs(x, u).items()
           if np.ndim(v) == 0}
    return SteadyState(x, u, float(steer), float(force), out)


# --------------------------------------------------------------------------- guesses

def kinematic_guess(model: Model, speed_m_s: ArrayLike, mode: str,
                    value: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """(steer [rad], yaw rate [rad/s]) of the kinematic (slip-free) turn for a mode's target:
    radius R: (L/R, V/R); steer delta: (delta, V delta/L); lateral acceleration a: (L a/V^2,
    a/V). Numbers or arrays."""
    _check(mode, "path")
    L = model.params.wheelbase_m
    value = np.asarray(value, dtype=float) if np.ndim(value) else float(value)
    if mode == "radius":
        return L / value, speed_m_s / value
    if mode == "steer":
        return value, speed_m_s * value / L
    return L * value / speed_m_s ** 2, value / speed_m_s


def kinematic_steer(params: VehicleParameters, radius_m: ArrayLike) -> ArrayLike:
    """The steer [rad] of the slip-free (walking-pace) turn of the centre of gravity on a circle
    of radius_m [m]: the turn centre lies on the rear axle's line, at sqrt(R^2 - b^2) from the
    car's centre line (b the CG to rear-axle distance), so tan(delta) = L / sqrt(R^2 - b^2);
    Ackermann's L/R for R >> L. The steer of the mean front wheel (two-track: exact for
    ackermann_factor = 1). Numbers or arrays, R > b."""
    b = params.cg_to_rear_axle_m
    return np.arctan(params.wheelbase_m / np.sqrt(np.asarray(radius_m, float) ** 2 - b * b))


def smallest_radius_m(params: VehicleParameters) -> float:
    """The radius [m] of the centre of gravity's slip-free turn at the steering's lock
    (:func:`kinematic_steer` at max_steer_rad): sqrt(b^2 + (L / tan(delta_max))^2)."""
    b, L = params.cg_to_rear_axle_m, params.wheelbase_m
    return float(np.hypot(b, L / np.tan(params.max_steer_rad)))


def initial_guess(model: Model, speed_m_s: ArrayLike, steer_angle_rad: ArrayLike = 0.0,
                  yaw_rate_rad_s: ArrayLike = 0.0, cases: int | None = None) -> np.ndarray:
    """z of the vehicle rolling without slip at the speed [m/s] and yaw rate [rad/s]
    (model.kinematic_state), steered by steer_angle_rad, with the force command that balances
    the resistances there. Numbers give (nz,); arrays or cases = M give (nz, M) (also for
    tyres holding arrays)."""
    z_layout = unknowns(model)
    shape = np.broadcast_shapes(np.shape(speed_m_s), np.shape(steer_angle_rad),
                                np.shape(yaw_rate_rad_s), () if cases is None else (int(cases),))
    speed: ArrayLike
    steer: ArrayLike
    yaw_rate: ArrayLike
    zero: ArrayLike
    if shape:
        speed, steer, yaw_rate = (np.broadcast_to(np.asarray(v, dtype=float), shape)
                                  for v in (speed_m_s, steer_angle_rad, yaw_rate_rad_s))
        zero = np.zeros(shape)
    else:
        speed, steer, yaw_rate = float(speed_m_s), float(steer_angle_rad), float(yaw_rate_rad_s)
        zero = 0.0
    x = model.kinematic_state(speed, yaw_rate)
    with np.errstate(all="ignore"):
        dx = np.asarray(model.rhs(x, model.control(zero, zero)), dtype=float)
    z = np.zeros((len(z_layout),) + shape)
    for name in model.dynamic_state_names:
        z[z_layout.index(name)] = x[model.states.index(name)]
    z[z_layout.steer_angle_rad] = steer
    z[z_layout.longitudinal_force_n] = -model.params.mass_kg * dx[model.states.vx_m_s]
    return z


# --------------------------------------------------------------------------- one case

def _numeric_residual(model, z, parameter, mode, held_speed, rear_steer):
    return np.asarray(residual(model, z, parameter[0], mode, parameter[1],
                               held_speed=held_speed, rear_steer_angle_rad=rear_steer),
                      dtype=float)


def _central_jacobian(model, z, parameter, mode, held_speed, rear_steer):
    F = _numeric_residual(model, z, parameter, mode, held_speed, rear_steer)
    J = np.empty((F.size, z.size))
    for j in range(z.size):
        h = 1e-6 * max(1.0, abs(z[j]))
        e = np.zeros_like(z)
        e[j] = h
        J[:, j] = (_numeric_residual(model, z + e, parameter, mode, held_speed, rear_steer)
                   - _numeric_residual(model, z - e, parameter, mode, held_speed, rear_steer)
                   ) / (2 * h)
    return F, J


def newton(model: Model, z0: ArrayLike, speed_m_s: ArrayLike, mode: str, value: ArrayLike, *,
           held_speed: str = "path", rear_steer_angle_rad: ArrayLike = 0.0,
           tolerance: float = 1e-9, max_iterations: int = 40) -> np.ndarray | None:
    """z with |F(z)|_2 < tolerance from the guess z0 (nz,), or None when Newton does not
    converge (the exact jacobian first; central differences where it is not finite)."""
    if model.tyres_are_batch:
        raise VehicleError("steady_state.solve needs scalar tyre coefficients; this model's "
                           "tyres hold arrays (a batch): use steady_state.solve_batch")
    function = casadi_function(model, mode, held_speed=held_speed,
                               rear_steer_angle_rad=rear_steer_angle_rad)
    parameter = np.array([float(speed_m_s), float(value)])
    nonfinite = [False]

    def evaluate(z, exact):
        if exact:
            F, J = function(z, parameter)
            F, J = np.asarray(F, dtype=float).ravel(), np.asarray(J, dtype=float)
            if np.all(np.isfinite(J)):
                return F, J
            nonfinite[0] = True
        return _central_jacobian(model, z, parameter, mode, held_speed, rear_steer_angle_rad)

    z = _newton(evaluate, z0, True, tolerance, max_iterations)
    if z is None and nonfinite[0]:
        z = _newton(evaluate, z0, False, tolerance, max_iterations)
    return z


def row_scale(J: np.ndarray) -> np.ndarray:
    """The row scaling D >= 1 (nz,) or (nz, M) of the Newton iteration: D_i = max_k s_k / s_i
    with s_i the largest |entry| of row i of the jacobian J ((nz, nz) or (M, nz, nz)).

    The Newton step is the same for D F as for F; only the line search's merit |D F| changes.
    Unscaled, the stiff rows (a wheel's spin acceleration, of order R^2 C_kappa / (I_w V) per
    unit of slip) dominate the norm, and a full Newton step that solves the steer row is
    refused for the wheel rows' second-order error. Because D >= 1, |D F| < tolerance implies
    |F| < tolerance."""
    J = np.asarray(J, dtype=float)
    with np.errstate(all="ignore"):
        size = np.abs(J).max(axis=-1)                     # (nz,) or (M, nz)
        size = np.where(np.isfinite(size) & (size > 0.0), size, np.nan)
        scale = np.nanmax(size, axis=-1, keepdims=True) / size
    scale = np.where(np.isfinite(scale), scale, 1.0)
    return scale.T if scale.ndim == 2 else scale


def _newton(evaluate, z0, exact, tolerance, max_iterations):
    z = np.array(z0, dtype=float)
    try:
        F, J = evaluate(z, exact)
    except (ArithmeticError, ValueError):       # VehicleError is a ValueError
        return None
    if not (np.all(np.isfinite(F)) and np.all(np.isfinite(J))):
        return None
    D = row_scale(J)
    unscaled = evaluate

    def evaluate(z, exact):
        F, J = unscaled(z, exact)
        return D * F, D[:, None] * J

    F, J = D * F, D[:, None] * J
    norm = np.linalg.norm(F)
    polished = False
    for _ in range(max_iterations + 1):
        if not np.all(np.isfinite(F)):
            return None
        if norm < tolerance and polished:
            return z
        try:
            step = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError:
            return z if norm < tolerance else None
        if not np.all(np.isfinite(step)):
            return z if norm < tolerance else None
        if norm < tolerance:      # converged: one polishing step, kept if it helps
            polished = True
            try:
                F_p, J_p = evaluate(z + step, exact)
            except (ArithmeticError, ValueError):
                return z
            norm_p = np.linalg.norm(F_p)
            if np.all(np.isfinite(F_p)) and norm_p < norm:
                return z + step
            return z
        scale = 1.0
        while scale > MIN_STEP_FRACTION:
            trial = z + scale * step
            try:
                F_trial, J_trial = evaluate(trial, exact)
            except (ArithmeticError, ValueError):
                F_trial = None
            if F_trial is not None and np.all(np.isfinite(F_trial)):
                norm_trial = np.linalg.norm(F_trial)
                if norm_trial < (1 - ARMIJO * scale) * norm or norm_trial < tolerance:
                    z, F, J, norm = trial, F_trial, J_trial, norm_trial
                    break
            scale *= 0.5
        else:
            return None
    return z if norm < tolerance * 100 else None


REACHABLE_RADIUS_M = 20.0   # the slip-free cold start converges on this radius and above ...
REACHABLE_SPEED_M_S = 3.0   # ... at this speed and above (see reachable)


def _continue(model, z, parameter_of, mode, options, min_step=1e-4):
    """Natural continuation in t from the converged z at t = 0 to t = 1 (parameter_of(t) ->
    (speed, value)), the step halved on failure or beyond the steering's lock and grown after
    success; (the last t reached, its z)."""
    steer_row = unknowns(model).steer_angle_rad
    t, step = 0.0, 0.1
    while t < 1.0:
        t_next = min(1.0, t + step)
        speed, value = parameter_of(t_next)
        z_next = newton(model, z, speed, mode, value, **options)
        if z_next is None or not abs(z_next[steer_row]) <= model.params.max_steer_rad:
            step *= 0.5
            if step < min_step:
                return t, z
            continue
        t, z, step = t_next, z_next, min(2.0 * step, 0.25)
    return 1.0, z


def reachable(model: Model, speed_m_s: ArrayLike, radius_m: ArrayLike,
              **options: Any) -> np.ndarray:
    """z of the steady state on the circle radius_m [m] (signed: < 0 a right turn) at
    speed_m_s [m/s], where Newton from the slip-free guess does not converge (a small radius at
    walking pace: the large steer and the stiff wheel-spin rows make the first step too long):
    Newton converges from the guess at radius max(|R|, REACHABLE_RADIUS_M) and speed max(V,
    REACHABLE_SPEED_M_S); from there natural continuation in speed down to V, then in the
    curvature 1/R to the circle (the kinematic regime, where the steer needed is least).
    VehicleError naming the radius the continuation reached (the steering's lock) otherwise."""
    sign = 1.0 if radius_m > 0 else -1.0
    radius0 = sign * max(abs(radius_m), REACHABLE_RADIUS_M)
    speed0 = max(speed_m_s, REACHABLE_SPEED_M_S)
    steer, yaw_rate = kinematic_guess(model, speed0, "radius", radius0)
    z = newton(model, initial_guess(model, speed0, steer, yaw_rate), speed0, "radius", radius0,
               **options)
    if z is None:
        raise VehicleError(f"no steady state of {model.name} on radius {radius0:g} m at "
                           f"{speed0:g} m/s (the start of the continuation)")
    legs = (("speed", lambda t: (speed0 + t * (speed_m_s - speed0), radius0)),
            ("radius", lambda t: (speed_m_s, 1.0 / (1.0 / radius0 + t * (1.0 / radius_m
                                                                          - 1.0 / radius0)))))
    for what, parameter_of in legs:
        t_end, z = _continue(model, z, parameter_of, "radius", options)
        if t_end < 1.0:
            speed, radius = parameter_of(t_end)
            steer = z[unknowns(model).steer_angle_rad]
            raise VehicleError(
                f"radius {radius_m:g} m is not reachable at {speed_m_s:.3g} m/s: continued in "
                f"{what} from {radius0:g} m at {speed0:g} m/s, the steady states of "
                f"{model.name} end at radius {radius:.3g} m, {speed:.3g} m/s (steer "
                f"{np.degrees(steer):.1f} deg, lock {np.degrees(model.params.max_steer_rad):.1f} "
                f"deg); expected a radius of at least {abs(radius):.3g} m")
    return z


def solve(model: Model, speed_m_s: ArrayLike, mode: str, value: ArrayLike,
          guess: np.ndarray | SteadyState | None = None, tolerance: float = 1e-9,
          max_iterations: int = 40, *, held_speed: str = "path",
          rear_steer_angle_rad: ArrayLike = 0.0) -> SteadyState:
    """One steady state at speed_m_s [m/s] with the mode's target value; guess: z (nz,) or a
    SteadyState (default: :func:`initial_guess` with the kinematic steer and yaw rate, and
    where Newton does not converge from it in the modes "radius" and "lateral_acceleration",
    the circle R (or V^2/a_y) reached by continuation, :func:`reachable`). VehicleError if
    none is found."""
    _check(mode, held_speed)
    options = dict(held_speed=held_speed, rear_steer_angle_rad=rear_steer_angle_rad,
                   tolerance=tolerance, max_iterations=max_iterations)
    cold = guess is None
    if guess is None:
        steer, yaw_rate = kinematic_guess(model, speed_m_s, mode, value)
        guess = initial_guess(model, speed_m_s, steer, yaw_rate)
    elif isinstance(guess, SteadyState):
        guess = guess.unknowns(model)
    z = newton(model, guess, speed_m_s, mode, value, **options)
    radius = (value if mode == "radius" else speed_m_s ** 2 / value
              if mode == "lateral_acceleration" and value != 0.0 else None)
    if z is None and cold and radius is not None and np.isfinite(radius):
        try:
            z = reachable(model, speed_m_s, radius, **options)
        except VehicleError as error:
            if mode == "radius":
                raise
            raise VehicleError(f"lateral acceleration {value:g} m/s^2 at {speed_m_s:g} m/s is a "
                               f"circle of radius {radius:.3g} m: {error}") from None
        if mode != "radius":
            z = newton(model, z, speed_m_s, mode, value, **options)
    if z is None:
        raise VehicleError(f"no steady state of {model.name} at speed {speed_m_s:g} m/s with "
                           f"{mode} = {value:g}; the tyres may be saturated (beyond the limit)")
    return state_of(model, z, rear_steer_angle_rad)


# --------------------------------------------------------------------------- M cases

def batched_newton(z: np.ndarray, g: np.ndarray, J: np.ndarray,
                   residual_norm: Callable[[np.ndarray], np.ndarray],
                   evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                   tolerance: float, iterations: int, eligible: np.ndarray | None = None,
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Damped Newton on M independent systems at once (columns of z (nz, M)), with backtracking.

    g (nz, M) and J (M, nz, nz) are the residual and jacobian at z; ``residual_norm(trial)`` gives
    the max-norm (M,) of the residual at a trial point, ``evaluate(z)`` the pair (g, J) at an
    accepted point (the jacobian is evaluated at accepted points only). A column is iterated while
    it is ``eligible`` and its norm exceeds ``tolerance``; a step is halved up to 10 times until
    the norm falls by the Armijo factor (1 - 1e-4 s) or below the tolerance. A column with a
    non-finite jacobian does not move. Returns (z, norm (M,), g, J) at the last accepted points
    (z is updated in place).
    """
    m, nz = z.shape[1], z.shape[0]
    norm = np.abs(g).max(axis=0)
    norm[~np.isfinite(norm)] = np.inf
    eligible = np.ones(m, bool) if eligible is None else eligible
    for _ in range(iterations):
        active = eligible & (norm > tolerance)
        if not active.any():
            break
        with np.errstate(all="ignore"):
            bad = ~np.all(np.isfinite(J.reshape(m, -1)), axis=1)
            safe = np.where(bad[:, None, None], np.eye(nz), J)
            try:
                step = np.linalg.solve(safe, -g.T[..., None])[..., 0].T
            except np.linalg.LinAlgError:
                step = np.stack([np.linalg.lstsq(safe[i], -g[:, i], rcond=None)[0]
                                 for i in range(m)], axis=1)
        step[:, ~active | bad] = 0.0
        step[~np.isfinite(step)] = 0.0
        scale = np.ones(m)
        accepted = ~active | bad
        for _ in range(BATCH_HALVINGS):
            trial = z + scale * step
            n_t = np.asarray(residual_norm(trial), float).copy()
            n_t[~np.isfinite(n_t)] = np.inf
            better = ~accepted & ((n_t < (1 - ARMIJO * scale) * norm) | (n_t < tolerance))
            z[:, better] = trial[:, better]
            norm[better] = n_t[better]
            accepted |= better
            if accepted.all():
                break
            scale = np.where(accepted, scale, 0.5 * scale)
        if not (accepted & active & ~bad).any():
            break
        g, J = evaluate(z)
    return z, norm, g, J


def _batch_residual(model, z, speed, mode, values, held_speed, compiled=None, jacobian=False):
    """F (nz, M) with the columns whose steer is beyond the steering's reach (or not finite)
    set to inf (model.control would reject them); from ``compiled`` (a
    :class:`vehicle.compiled.steady.SteadyMap`) when given, with ``jacobian`` the pair (F, J
    (M, nz, nz)) of its forward differences (J NaN in the rejected columns)."""
    z_layout = unknowns(model)
    steer_row = z_layout.steer_angle_rad
    outside = ~(np.abs(z[steer_row]) <= model.params.max_steer_rad)
    safe = z.copy()
    safe[steer_row] = np.where(outside, 0.0, z[steer_row])
    safe[:, ~np.all(np.isfinite(safe), axis=0)] = 0.0
    J = None
    with np.errstate(all="ignore"):
        if compiled is None:
            F = np.asarray(residual(model, safe, speed, mode, values, held_speed=held_speed),
                           dtype=float)
        elif jacobian:
            F, J = compiled(safe, speed, values)
        else:
            F = compiled.residual(safe, speed, values)
    F = np.broadcast_to(F, (F.shape[0], z.shape[1])).copy()
    rejected = outside | ~np.all(np.isfinite(z), axis=0)
    F[:, rejected] = np.inf
    if not jacobian:
        return F
    J[rejected] = np.nan          # as the differences of an infinite residual
    return F, J


def _exact_batch(model, mode, held_speed, m):
    cache = model.__dict__.setdefault("_steady_maps", {})
    key = (mode, held_speed, m)
    if key not in cache:
        if len(cache) > 8:
            cache.pop(next(iter(cache)))
        cache[key] = casadi_function(model, mode, held_speed=held_speed).map(m)
    return cache[key]


def solve_batch(model: Model, speed_m_s: ArrayLike, mode: str, values: npt.ArrayLike,
                guess: np.ndarray | None = None, tolerance: float = 1e-9,
                max_iterations: int = 25, *, steps: int = 1, held_speed: str = "path",
                jacobian: str = "auto") -> BatchSteadyState:
    """Steady states of M cases at once (batched numpy Newton, :func:`batched_newton`).

    values (M,): the mode's targets; speed_m_s a number or (M,); the model's tyres may hold
    arrays (M,). Natural continuation in ``steps`` equal steps of the target from guess (z
    (nz, M); default :func:`initial_guess` at the first step's kinematic steer and yaw rate).
    jacobian: "exact" (the mapped :func:`casadi_function`; scalar tyres only), "differences"
    (forward differences of the numpy rhs, step 1e-7 max(1, |z|)), "compiled" (the same
    residual and the same differences, every case and column in one call of compiled C,
    :mod:`vehicle.compiled.steady`: any tyres; CompiledUnavailable without a compiler; about
    3x faster on 10 000 two-track cases, benchmarks/bench_sweep.py) or "auto" (exact when the
    tyres are scalar, else differences). A case converges when the max-norm of F is <= 10
    tolerance at every step and the sign of det(dF/dz) stays that of the first step; reason says
    why one failed.
    """
    _check(mode, held_speed)
    values = np.atleast_1d(np.asarray(values, dtype=float))
    m = values.size
    if model.tyres_are_batch and model.tyre_batch_size not in (None, m):
        raise VehicleError(f"{m} targets for tyres holding {model.tyre_batch_size} cases")
    speed = np.broadcast_to(np.asarray(speed_m_s, dtype=float), (m,)).copy()
    if jacobian == "auto":
        jacobian = "differences" if model.tyres_are_batch else "exact"
    if jacobian not in ("exact", "differences", "compiled"):
        raise VehicleError(f"jacobian = {jacobian!r}; expected 'auto', 'exact', "
                           f"'differences' or 'compiled'")
    if jacobian == "exact" and model.tyres_are_batch:
        raise VehicleError("jacobian='exact' needs scalar tyre coefficients; this model's "
                           "tyres hold arrays")
    z_layout = unknowns(model)
    nz = len(z_layout)
    steps = max(int(steps), 1)
    if mode == "radius":            # continuation in 1/R from straight running to R
        levels = [values * steps / k for k in range(1, steps + 1)]
    else:
        levels = [values * k / steps for k in range(1, steps + 1)]
    if guess is None:
        steer, yaw_rate = kinematic_guess(model, speed, mode, levels[0])
        z = initial_guess(model, speed, steer, yaw_rate, cases=m)
    else:
        z = np.array(np.broadcast_to(np.asarray(guess, dtype=float).reshape(nz, -1), (nz, m)))

    compiled = None
    if jacobian == "compiled":
        from vehicle.compiled.steady import steady_map
        compiled = steady_map(model, mode, held_speed)

    def residual_of(point, level):
        return _batch_residual(model, point, speed, mode, level, held_speed, compiled)

    def g_and_J(point, level):
        if compiled is not None:
            return _batch_residual(model, point, speed, mode, level, held_speed, compiled,
                                   jacobian=True)
        g = _batch_residual(model, point, speed, mode, level, held_speed)
        if jacobian == "exact":
            function = _exact_batch(model, mode, held_speed, m)
            _, J = function(point, np.vstack([speed, np.broadcast_to(level, (m,))]))
            J = np.asarray(J).reshape(nz, m, nz).transpose(1, 0, 2)
            return g, J
        J = np.empty((m, nz, nz))
        for j in range(nz):
            h = 1e-7 * np.maximum(1.0, np.abs(point[j]))
            trial = point.copy()
            trial[j] += h
            J[:, :, j] = ((_batch_residual(model, trial, speed, mode, level, held_speed) - g)
                          / h).T
        return g, J

    ok = np.ones(m, bool)
    reason = np.full(m, "", dtype=object)
    sign0 = None
    norm = np.full(m, np.inf)
    for level in levels:
        g, J = g_and_J(z, level)
        D = row_scale(J)                         # (nz, M), see row_scale

        def scaled(point, level=level, D=D):
            g, J = g_and_J(point, level)
            return D * g, D.T[:, :, None] * J

        z, norm, g, J = batched_newton(
            z, D * g, D.T[:, :, None] * J,
            lambda trial, level=level, D=D: np.abs(  # type: ignore[misc]
                D * residual_of(trial, level)).max(axis=0),
            scaled, tolerance, max_iterations, eligible=ok)
        with np.errstate(all="ignore"):
            sign = np.sign(np.linalg.det(J))
        if sign0 is None:
            sign0 = sign
        converged = norm <= 10 * tolerance
        where = _describe(mode, level)
        lost = ok & ~converged
        reason[lost] = f"unreachable target: no steady state at {where} (Newton did not converge)"
        turned = ok & converged & (sign != sign0)
        reason[turned] = f"unreachable target: the steady-state branch turns before {where}"
        ok &= converged & (sign == sign0)
    steer = np.where(ok, z[z_layout.steer_angle_rad], np.nan)
    force = np.where(ok, z[z_layout.longitudinal_force_n], np.nan)
    x, u, _, _ = _state_and_input(model, np.where(ok, z, 0.0))
    x = np.asarray(x, dtype=float)
    u = np.array(u, dtype=float)
    x[:, ~ok] = np.nan
    u[:, ~ok] = np.nan
    return BatchSteadyState(model, z, x, u, steer, force, ok, reason.astype(str), norm)


def _describe(mode, level):
    level = np.atleast_1d(level)
    text = f"{level[0]:g}" if np.all(level == level[0]) else "the case's target"
    unit = {"radius": "radius {} m", "steer": "steer {} rad",
            "lateral_acceleration": "lateral acceleration {} m/s^2"}[mode]
    return unit.format(text)


__all__ = ["MODES", "HELD_SPEEDS", "unknowns", "residual", "casadi_function", "SteadyState",
           "BatchSteadyState", "state_of", "kinematic_guess", "kinematic_steer",
           "smallest_radius_m", "initial_guess", "newton", "reachable", "solve",
           "solve_batch", "batched_newton", "row_scale"]
