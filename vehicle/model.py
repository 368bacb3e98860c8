"""What the single-track and two-track models share: backend dispatch, slip kinematics with the
low-speed treatment, the tyre call, path kinematics and the quasi-static load-transfer solve.

**Backends.** ``rhs(x, u)`` takes a state vector (n,) and input (m,) of floats (evaluated with the
``math`` module: the cheapest path for one vehicle), numpy arrays (n, M) / (m, M) or (m,) (a batch
of M vehicles, broadcasting; also when the tyre's coefficient fields are arrays (M,)) or CasADi
SX/MX vectors (symbolic). One definition of every equation serves all three (tyre.backend).

**Low-speed treatment** (one treatment, width ``low_speed_m_s`` = v0, a model parameter).
The slip ratio and slip angle divide by the wheel's forward speed |V_x|. Below v0 that divisor is
replaced by the C1 blend ``V_den = (V_x^2 + v0^2) / (2 v0)`` (equal to |V_x| in value and slope at
|V_x| = v0, never below v0/2), so

    kappa = (omega R - V_x) / V_den,      alpha = atan2(-V_y, V_den)          (eqs. 16-17)

stay finite at standstill, in reverse and when sliding sideways (|alpha| -> 90 deg). Above v0
they are the exact definitions (linearisations at road speed are untouched). kappa is bounded
below by -1 (the tyre's domain; reached only when a wheel spins backwards against the travel).
Near standstill the tyre then acts as a stiff linear damper on the slip velocity (force
C_kappa V_sx / V_den), which brings a braked or free vehicle to rest without creep or
sign-chatter; the brake is a friction torque regularised the same way (see two_track).

**Load transfer** (quasi-static, the algebraic loop with the accelerations). The wheel loads are
Fz_i = S_i + A_xi a_x + A_yi a_y (static load plus the steady transfer), the accelerations are
a = (sum of tyre forces(Fz) + external forces) / m: an algebraic loop, solved inside every rhs
evaluation by a fixed number of steps written without value branches (so the same code serves
numpy, math and CasADi, and CasADi differentiates through it):

1. the tyres are evaluated at the loads of guessed accelerations (a_x from the force command and
   the resistances, a_y = vx r, both bounded smoothly to 1 g; exact in steady cornering);
2. each tyre force is taken as proportional to its load (F_i(Fz) ~ F_i Fz / Fz_i), which makes
   the loop linear in (a_x, a_y): a closed-form 2x2 solve (Cramer) gives new loads, at which the
   tyres are evaluated again;
3. every further step (``load_transfer_iterations``, default 2) is a secant step: the slope
   dF_i/dFz_i between the last two evaluations replaces F_i/Fz_i (blended smoothly into it where
   the load hardly changed), which captures the tyre's load sensitivity.

Cost: ``load_transfer_iterations + 1`` tyre evaluations per wheel per rhs. Measured at 25 m/s
(tests/vehicle/test_two_track.py::test_load_transfer_is_quasi_static_and_converges): the
remaining acceleration mismatch at a_y = 5.8 m/s^2 is 0.07, 4.5e-4 and 1.1e-5 m/s^2 after 1, 2
and 3 steps; at a_y = 3.2 m/s^2 it is 1.5e-5 m/s^2 after 2 steps.
``outputs()['load_transfer_residual_m_s2']`` reports the mismatch at any state. The batch
integrator may warm-start the loop (``Model.batch_stage``, ``simulate_batch(...,
warm_start_loads=True)``): it starts from the loads of its previous stage and takes one step (two
tyre evaluations per wheel); rhs() never does, it stays a pure function of x and u. Loads are not
clipped: a lifted wheel (Fz <= 0) gets no force from the tyre.

**Chassis** (issue 12: vehicle.suspension, vehicle.steering; the classes in vehicle.chassis,
re-exported here: :class:`CornerChassis`). Each tyre evaluation of that loop also sets the
body's quasi-static roll angle from the loop's a_y (or takes the roll states of
``roll="dynamic"``, :func:`roll_dynamics`), each wheel's camber from it (roll camber) and each
wheel's steer: the commanded steer plus static toe, roll steer, its own lateral-force and
aligning-torque compliance steer and the steering system's compliance under the front kingpin
moments, by one Newton step per evaluation on that compliance loop (:class:`SteerLoop`). The
load solve sees the forces of the next steer step and the forces' direct a_y sensitivity
through the roll (``lateral_sensitivity``), so that both loops converge together: at the
sedan's 0.7 g steady state the residuals after 2 steps are 8e-3 m/s^2 and 3e-5 rad, after 3
steps 5e-4 m/s^2 and 4e-6 rad (``compliance_steer_residual_rad``). A rigid chassis
(``params.rigid()``) leaves all of it out and evaluates exactly as before.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tyre import backend as _backend
from tyre.typing import ArrayLike, Backend

from vehicle.chassis import (LOOP_ACCELERATION_LIMIT_M_S2, LOOP_STEER_LIMIT_RAD, ROLL_MODELS,
                             ROLL_STATES, WHEEL_AXLES, WHEEL_SIDES, CornerChassis, SteerLoop,
                             check_roll_model, is_zero, roll_dynamics, rotated, slip_speed,
                             soft_clamp, split_warm_start, warm_start)
from vehicle.constants import GRAVITY_M_S2
from vehicle.errors import VehicleError
from vehicle.layout import Layout

try:
    import casadi as _ca
except ImportError:  # pragma: no cover
    _ca = None  # type: ignore[assignment]

if TYPE_CHECKING:
    import casadi

    from vehicle.parameters import VehicleParameters


# the public names, in the order of the equations pages (docs/equations); those of the chassis at
# the wheels are defined in vehicle.chassis and importable from here as before
__all__ = [
    "tyres_backend", "check_speed", "check_finite", "named_outputs", "slip_speed", "wheel_slips",
    "cos_sin", "rotated", "path_rates", "Evaluation", "Model", "GUESS_SCALE_M_S2",
    "bounded_guess", "wheel_sum", "load_transfer_solve", "SECANT_LOAD_WIDTH_N",
    "SECANT_DEVIATION_LIMIT", "solve_wheel_loads", "warm_start", "split_warm_start",
    "soft_clamp", "LOOP_ACCELERATION_LIMIT_M_S2", "LOOP_STEER_LIMIT_RAD", "derivative_at_zero",
    "WHEEL_AXLES", "WHEEL_SIDES", "ROLL_MODELS", "ROLL_STATES", "is_zero", "check_roll_model",
    "CornerChassis", "roll_dynamics", "SteerLoop",
]


def tyres_backend(*tyres):
    """The backend for evaluating these tyres at numeric inputs (each tyre's ``backend()``):
    CASADI if one holds symbols, NUMPY if one holds arrays (a batch), MATH otherwise."""
    chosen = [t.backend() for t in tyres]
    for bk in (_backend.CASADI, _backend.NUMPY):
        if any(c is bk for c in chosen):
            return bk
    return _backend.MATH


def check_speed(speed_m_s, what="speed_m_s"):
    """The speed as a float, or VehicleError unless it is a finite number > 0 m/s."""
    try:
        value = float(speed_m_s)
    except (TypeError, ValueError):
        raise VehicleError(f"{what} = {speed_m_s!r}; expected a number of m/s in (0, inf)") \
            from None
    if not (math.isfinite(value) and value > 0.0):
        raise VehicleError(f"{what} = {speed_m_s!r} m/s; expected a finite speed in "
                           f"(0, inf) m/s")
    return value


def check_command_blend(width):
    """The width [N] of the brake/drive split's blend (the models' ``command_blend_n``) as a
    float, or VehicleError unless it is a finite number >= 0 N."""
    if not (isinstance(width, (int, float)) and not isinstance(width, bool)
            and math.isfinite(width) and width >= 0.0):
        raise VehicleError(f"command_blend_n = {width!r} N; expected a finite value >= 0 N")
    return float(width)


def check_command_hold(fraction, limit):
    """The models' ``command_hold_from`` (a fraction of a tyre's peak |Fx0|, or None) as a
    float or None, or VehicleError unless it is None or a number in (0, limit)."""
    if fraction is not None and not (isinstance(fraction, (int, float))
                                     and not isinstance(fraction, bool)
                                     and 0.0 < fraction < limit):
        raise VehicleError(f"command_hold_from = {fraction!r}; expected None or a fraction of "
                           f"the tyre's peak in (0, {limit})")
    return None if fraction is None else float(fraction)


def smooth_positive_part(x, width, bk):
    """max(x, 0) where |x| >= width > 0; between, width (t/2 + 3/16 + 3 t^2/8 - t^4/16) with
    t = x/width, which meets it in value, slope and curvature at t = +-1 (C2, convex)."""
    t = x / width
    t2 = t * t
    inside = width * (0.5 * t + 0.1875 + t2 * (0.375 - 0.0625 * t2))
    return bk.where(x * x < width * width, inside, bk.fmax(x, 0.0))


def command_split(force, width, bk):
    """(drive, brake) [N], both >= 0, of a signed longitudinal command F (> 0 drive, < 0 brake),
    drive - brake = F exactly: drive = max(F, 0), or with the models' ``command_blend_n`` =
    width > 0 its C2 blend :func:`smooth_positive_part` (the split into the drive layout's and
    the brake balance's shares has a slope that jumps at F = 0: a kink for an optimiser)."""
    drive = bk.fmax(force, 0.0) if width == 0.0 else smooth_positive_part(force, width, bk)
    return drive, drive - force


def check_finite(what, value, unit):
    """VehicleError unless every entry of a numeric value is finite (symbols pass through)."""
    if _backend.is_symbolic(value):
        return
    try:
        values = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise VehicleError(f"{what} = {value!r}; expected a finite number of {unit}") from None
    if not np.all(np.isfinite(values)):
        bad = float(values[~np.isfinite(values)].ravel()[0])
        raise VehicleError(f"{what} = {bad!r} {unit}; expected a finite number of {unit}")


def named_outputs(bk, vx, vy, yaw_rate, ax_body, ay_body, steer, axles, drag, rolling,
                  residual, extra=()):
    """The output signals both planar models report under the same names (the contract).

    axles: {"front": (slip angle [rad], axle load [N], Fx [N], Fy [N]), "rear": (...)} with the
    axle's forces in the wheel frame summed over its tyres; extra: further (name, value) pairs
    of the model, placed after the common ones.
    """
    o = {
        "speed_m_s": bk.sqrt(vx * vx + vy * vy),
        "longitudinal_velocity_m_s": vx,
        "lateral_velocity_m_s": vy,
        "yaw_rate_rad_s": yaw_rate,
        "sideslip_angle_rad": bk.atan2(vy, vx),
        "lateral_acceleration_m_s2": ay_body,
        "longitudinal_acceleration_m_s2": ax_body,
        "steer_angle_rad": steer,
    }
    for axle in ("front", "rear"):
        o[f"slip_angle_{axle}_rad"] = axles[axle][0]
    for axle in ("front", "rear"):
        o[f"axle_load_{axle}_n"] = axles[axle][1]
    for axle in ("front", "rear"):
        o[f"tyre_force_x_{axle}_n"] = axles[axle][2]
        o[f"tyre_force_y_{axle}_n"] = axles[axle][3]
    o["drag_force_n"] = drag
    o["rolling_resistance_force_n"] = rolling
    o["load_transfer_residual_m_s2"] = residual
    for name, value in extra:
        o[name] = value
    return o


def wheel_slips(vx_wheel, vy_wheel, rolling_speed, v0, bk):
    """(kappa, alpha, V_den) of a wheel from its hub velocity in the wheel frame (eqs. 16-17)."""
    v_den = slip_speed(vx_wheel, v0, bk)
    kappa = bk.fmax((rolling_speed - vx_wheel) / v_den, -1.0)
    alpha = bk.atan2(-vy_wheel, v_den)
    return kappa, alpha, v_den


def cos_sin(angle, bk):
    """(cos, sin) of an angle [rad]. With numpy arrays through the half-angle tangent
    tau = tan(angle/2): cos = (1 - tau^2)/(1 + tau^2), sin = 2 tau/(1 + tau^2), for any angle
    (numpy's float64 cos and sin are not vectorised and its tan is: about 8x cheaper at
    M = 10 000; equal to a few units in the last place). Floats and CasADi: cos and sin."""
    if bk is not _backend.NUMPY:
        return bk.cos(angle), bk.sin(angle)
    tau = bk.tan(0.5 * angle)
    tau2 = tau * tau
    inverse = 1.0 / (1.0 + tau2)
    return (1.0 - tau2) * inverse, (2.0 * tau) * inverse


def path_rates(vx, vy, yaw_rate, yaw_angle, bk):
    """(dX/dt, dY/dt, dpsi/dt): the body velocity turned into the earth frame."""
    c, s = cos_sin(yaw_angle, bk)
    return vx * c - vy * s, vx * s + vy * c, yaw_rate


@dataclass(frozen=True)
class Evaluation:
    """What one evaluation of a model's equations gives (:meth:`Model.evaluate`).

    derivative: dx/dt as a list in the order of ``model.states`` (floats, numpy arrays or
    CasADi expressions, the backend of the call); outputs: the named signals (dict, SI unit in
    each name) when asked for, else None; jacobian_entries: when asked for (stiffness=True), a
    list of (row, column, value) of a sparse estimate of d(dx/dt)/dx (repeated positions add
    up; rows and columns are positions in ``model.states``), else None; wheel_loads: the wheel
    loads [N] the load-transfer solve ended at (a warm start for the next stage), or None.
    """

    derivative: list
    outputs: dict | None = None
    jacobian_entries: list | None = None
    wheel_loads: list | None = None


class Model:
    """The interface every planar vehicle model keeps (the model contract).

    A model declares its layouts as class attributes ``state_names`` and ``input_names`` (SI
    unit in every name; the states include ``vx_m_s``, ``vy_m_s``, ``yaw_rate_rad_s`` and the
    path states ``x_m``, ``y_m``, ``yaw_angle_rad``), and implements

    * ``evaluate(xs, us, bk, *, outputs=False, stiffness=False, wheel_loads=None,
      load_iterations=None) -> Evaluation``: the equations, once, for lists of states xs and
      inputs us (entries of one backend ``bk``: tyre.backend.MATH floats, NUMPY arrays, or
      CASADI expressions). outputs=True adds the named outputs (at least those of
      :func:`named_outputs`, plus per-corner ``wheel_load_{fl,fr,rl,rr}_n``,
      ``slip_angle_*_rad``, ``slip_ratio_*``, ``tyre_force_{x,y}_*_n``); stiffness=True adds the
      sparse jacobian estimate of the batch integrator; wheel_loads / load_iterations start
      the load-transfer loop from given loads (the batch integrator's warm start, see
      ``supports_warm_start``). No Python ``if`` on values; the same source serves all three
      backends.
    * ``control(steer_angle, longitudinal_force, rear_steer_angle=0.0) -> u`` (steer_angle the
      steering-wheel angle on the road-wheel basis, delta_H / i: the road-wheel angle of a
      rigid steering without compliance) and ``longitudinal_command(u)`` (the force command
      [N] in u);
    * ``straight_running(speed_m_s) -> (x0, u0)`` (an equilibrium of every dynamic state);
    * ``kinematic_state(speed_m_s, yaw_rate_rad_s)``: the state rolling without slip (a guess).

    On top of that this base class gives: the layouts ``states``, ``inputs``,
    ``dynamic_states`` (:class:`vehicle.layout.Layout`), ``control_steering_wheel`` (u from the
    steering-wheel angle), ``steering_ratio``, ``rhs``, ``outputs``, ``casadi_rhs``,
    ``casadi_outputs``, ``batch_stage``, ``rhs_and_jacobian_estimate`` and ``steady_cornering``
    (via :mod:`vehicle.steady_state`). The contract's tests:
    tests/vehicle/test_vehicle_contract.py.
    """

    name: str
    state_names: tuple
    input_names: tuple
    path_state_names = ("x_m", "y_m", "yaw_angle_rad")

    def __init__(self, params: VehicleParameters):
        self.params = params
        self._coefficient_backend = tyres_backend(params.tyre_front, params.tyre_rear)
        # array or symbolic coefficients: never the math path
        self._array_tyres = self._coefficient_backend is not _backend.MATH
        sizes = [t.batch_size for t in (params.tyre_front, params.tyre_rear)
                 if t.batch_size is not None]
        self._tyre_batch_size = max(sizes) if sizes else None
        self._casadi_function: casadi.Function | None = None
        self.states = Layout(self.state_names, "state")
        self.inputs = Layout(self.input_names, "input")
        self.dynamic_states = Layout(self.dynamic_state_names, "dynamic state")

    # ------------------------------------------------------------------ options
    def constructor_options(self) -> dict:
        """The model's constructor options (after ``params``), read back from its attributes of
        the constructor's keyword names: ``type(m)(m.params, **m.constructor_options())`` is the
        same model. VehicleError names an option the class does not keep as an attribute."""
        options = {}
        for name, parameter in list(inspect.signature(type(self).__init__).parameters.items())[2:]:
            if parameter.kind in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD):
                continue
            if not hasattr(self, name):
                raise VehicleError(f"{type(self).__name__}: option {name!r} is not kept as an "
                                   f"attribute of its name")
            options[name] = getattr(self, name)
        return options

    def with_options(self, **changes: object) -> "Model":
        """The same model class on the same parameters, with these constructor options changed
        (the others as this model has them)."""
        options = self.constructor_options()
        unknown = sorted(set(changes) - set(options))
        if unknown:
            raise VehicleError(f"{type(self).__name__} has no option {unknown[0]!r}; its options: "
                               f"{', '.join(options)}")
        options.update(changes)
        return type(self)(self.params, **options)

    # ------------------------------------------------------------------ layout
    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def dynamic_state_names(self) -> tuple:
        return tuple(n for n in self.state_names if n not in self.path_state_names)

    def state_index(self, name: str) -> int:
        return self.states.index(name)

    def input_index(self, name: str) -> int:
        return self.inputs.index(name)

    @property
    def tyres_are_batch(self) -> bool:
        """True when the tyres' coefficients hold arrays (a batch of tyres, numpy only)."""
        return self._coefficient_backend is _backend.NUMPY

    @property
    def tyre_batch_size(self) -> int | None:
        """M when the tyres hold arrays of M coefficients, else None."""
        return self._tyre_batch_size

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r} of {self.params.name!r}>"

    # ------------------------------------------------------------------ dispatch
    def evaluate(self, xs: Sequence, us: Sequence, bk: Backend, *, outputs: bool = False,
                 stiffness: bool = False, wheel_loads: Sequence | None = None,
                 load_iterations: int | None = None) -> Evaluation:
        """The model's equations (see the class docstring); implemented by each model."""
        raise NotImplementedError

    def _evaluate(self, xs, us, bk, outputs=False, stiffness=False, wheel_loads=None,
                  load_iterations=None) -> Evaluation:
        """Private alias of :meth:`evaluate`."""
        return self.evaluate(xs, us, bk, outputs=outputs, stiffness=stiffness,
                             wheel_loads=wheel_loads, load_iterations=load_iterations)

    def _unpack(self, x, u):
        """(state list, input list, backend, pack) for any accepted kind of x and u."""
        n, m = self.n_states, self.n_inputs
        if _backend.is_symbolic(x) or _backend.is_symbolic(u):
            if x.numel() != n or u.numel() != m:
                raise VehicleError(f"symbolic x has {x.numel()} entries and u {u.numel()}; "
                                   f"expected {n} states and {m} inputs")
            xs = [x[i] for i in range(n)]
            us = [u[i] for i in range(m)]
            return xs, us, _backend.CASADI, lambda parts: _ca.vertcat(*parts)
        xa = np.asarray(x, dtype=float)
        ua = np.asarray(u, dtype=float)
        if xa.shape[:1] != (n,) or ua.shape[:1] != (m,):
            raise VehicleError(f"x has shape {xa.shape} and u {ua.shape}; expected ({n},) or "
                               f"({n}, M) states {self.state_names} and ({m},) or ({m}, M) "
                               f"inputs {self.input_names}")
        if xa.ndim == 1 and ua.ndim == 1 and not self._array_tyres:
            return xa.tolist(), ua.tolist(), _backend.MATH, lambda parts: np.array(parts)
        return list(xa), list(ua), _backend.NUMPY, _stack

    def rhs(self, x: ArrayLike, u: ArrayLike) -> ArrayLike:
        """dx/dt for states x and inputs u (see the module docstring for the accepted kinds)."""
        xs, us, bk, pack = self._unpack(x, u)
        return pack(self.evaluate(xs, us, bk).derivative)

    def rhs_and_jacobian_estimate(self, x: ArrayLike, u: ArrayLike
                                  ) -> tuple[ArrayLike, list | None]:
        """(dx/dt, entries): entries a list of (row, column, value) of a sparse estimate of the
        jacobian (repeated positions add up), used by the batch integrator's linearly implicit
        steps (see vehicle.simulate); values broadcast like the states."""
        xs, us, bk, pack = self._unpack(x, u)
        q = self.evaluate(xs, us, bk, stiffness=True)
        return pack(q.derivative), q.jacobian_entries

    # models whose load-transfer loop takes a warm start (batch_stage's wheel_loads)
    supports_warm_start = False

    def batch_stage(self, x: ArrayLike, u: ArrayLike, jacobian: bool = False,
                    wheel_loads: Sequence | None = None, load_iterations: int | None = None
                    ) -> tuple[ArrayLike, list | None, list | None]:
        """One stage of the batch integrator: (dx/dt, jacobian entries or None, wheel loads).

        With wheel_loads (the loads this method returned at a nearby state, e.g. the previous
        stage) the load-transfer loop starts from them instead of from the guessed
        accelerations, and takes load_iterations steps (default: the model's own count).
        This is an approximation of the quasi-static loads chosen by the integrator (its
        accuracy is checked in benchmarks/bench_vehicle.py); rhs() itself never uses it."""
        xs, us, bk, pack = self._unpack(x, u)
        q = self.evaluate(xs, us, bk, stiffness=jacobian, wheel_loads=wheel_loads,
                          load_iterations=load_iterations)
        return pack(q.derivative), q.jacobian_entries, q.wheel_loads

    def outputs(self, x: ArrayLike, u: ArrayLike) -> dict:
        """Named signals (SI; the unit is in each name) for states x and inputs u."""
        xs, us, bk, pack = self._unpack(x, u)
        out = self.evaluate(xs, us, bk, outputs=True).outputs
        assert out is not None      # asked for (the model contract)
        if bk is _backend.MATH:
            return {k: float(v) for k, v in out.items()}
        if bk is _backend.NUMPY:
            shape = np.broadcast_shapes(*(np.shape(v) for v in out.values()))
            return {k: np.broadcast_to(np.asarray(v, dtype=float), shape).copy()
                    for k, v in out.items()}
        return out

    def casadi_rhs(self) -> casadi.Function:
        """casadi.Function("rhs", [x, u], [dx]) on SX symbols (built once, cached)."""
        if self._casadi_function is None:
            if self.tyres_are_batch:
                raise VehicleError("casadi_rhs() needs scalar tyre coefficients; this model's "
                                   "tyres hold arrays (a batch)")
            x = _ca.SX.sym("x", self.n_states)
            u = _ca.SX.sym("u", self.n_inputs)
            self._casadi_function = _ca.Function("rhs", [x, u], [self.rhs(x, u)], ["x", "u"],
                                                 ["dx"])
        return self._casadi_function

    def casadi_outputs(self, names: Sequence[str] | None = None
                       ) -> tuple[casadi.Function, tuple[str, ...]]:
        """casadi.Function("outputs", [x, u], [y]) stacking the named outputs (all if None)."""
        x = _ca.SX.sym("x", self.n_states)
        u = _ca.SX.sym("u", self.n_inputs)
        out = self.outputs(x, u)
        names = tuple(out) if names is None else tuple(names)
        for name in names:
            if name not in out:
                raise VehicleError(f"unknown output {name!r}; expected one of {sorted(out)}")
        y = _ca.vertcat(*[out[k] * _ca.DM.ones(1) if not _backend.is_symbolic(out[k])
                          else out[k] for k in names])
        return _ca.Function("outputs", [x, u], [y], ["x", "u"], ["y"]), names

    # ------------------------------------------------------------------ the steering wheel
    @property
    def steering_ratio(self) -> float:
        """The overall steering ratio i (1): steering-wheel angle over mean road-wheel angle on
        centre (params.steering.ratio)."""
        return self.params.steering.ratio

    def control(self, steer_angle: ArrayLike, longitudinal_force: ArrayLike,
                rear_steer_angle: ArrayLike = 0.0) -> ArrayLike:
        """u from the steer input [rad] (steering-wheel angle on the road-wheel basis), the
        longitudinal force command [N] and the rear steer [rad]; implemented by each model."""
        raise NotImplementedError

    def control_steering_wheel(self, steering_wheel_angle: ArrayLike,
                               longitudinal_force: ArrayLike,
                               rear_steer_angle: ArrayLike = 0.0) -> ArrayLike:
        """u from the steering-wheel angle delta_H [rad] (as ISO 4138, ISO 7401 and FMVSS 126
        specify their inputs), the longitudinal force [N] and the rear steer [rad]:
        ``control(delta_H / i, ...)``. The input steer_angle_rad is the steering-wheel angle
        on the road-wheel basis; the road wheels turn by it plus the compliance steer
        (vehicle.model.CornerChassis). Floats, numpy arrays and CasADi expressions."""
        ratio = self.steering_ratio
        if rear_steer_angle is None or (not _backend.is_symbolic(rear_steer_angle)
                                        and np.all(np.asarray(rear_steer_angle) == 0.0)):
            return self.control(steering_wheel_angle / ratio, longitudinal_force)
        return self.control(steering_wheel_angle / ratio, longitudinal_force, rear_steer_angle)

    # ------------------------------------------------------------------ operating points
    def kinematic_state(self, speed_m_s: ArrayLike, yaw_rate_rad_s: ArrayLike = 0.0
                        ) -> np.ndarray:
        """The state (n,) or (n, M) of the vehicle rolling without slip at forward speed
        speed_m_s [m/s] and yaw rate [rad/s] (path states 0): a guess for the solvers."""
        speed, yaw_rate = np.broadcast_arrays(np.asarray(speed_m_s, dtype=float),
                                              np.asarray(yaw_rate_rad_s, dtype=float))
        x = np.zeros((self.n_states,) + speed.shape)
        x[self.states.vx_m_s] = speed
        x[self.states.yaw_rate_rad_s] = yaw_rate
        return x

    def steady_cornering(self, speed_m_s: float, steer_angle_rad: float,
                         rear_steer_angle_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(x0, u0): steady cornering at forward speed speed_m_s [m/s] (vx held) and steer
        [rad]: every dynamic state's derivative zero, solved for the other dynamic states and
        the longitudinal force command that holds the speed (vehicle.steady_state, mode
        "steer", held_speed "forward"). VehicleError if there is none (tyres saturated)."""
        from vehicle import steady_state
        speed = check_speed(speed_m_s)
        state = steady_state.solve(self, speed, "steer", float(steer_angle_rad),
                                   held_speed="forward",
                                   rear_steer_angle_rad=float(rear_steer_angle_rad))
        return state.x, state.u

    # ------------------------------------------------------------------ helpers
    def state_vector(self, **values: float) -> np.ndarray:
        """A state vector from named values (missing ones are 0)."""
        return self.states.vector(**values)


def _stack(parts):
    arrays = np.broadcast_arrays(*[np.asarray(p, dtype=float) for p in parts])
    return np.stack(arrays)


GUESS_SCALE_M_S2 = GRAVITY_M_S2


def bounded_guess(acceleration, bk):
    """A guessed acceleration bounded smoothly to +-1 g: g tanh(a/g) (the first loads only)."""
    return GUESS_SCALE_M_S2 * bk.tanh(acceleration / GUESS_SCALE_M_S2)


def wheel_sum(values):
    """The sum of per-wheel values: the four wheels (fl, fr, rl, rr) as (fl + fr) + (rl + rr),
    so that a mirror image (left and right swapped, signs flipped) gives the mirrored sum
    exactly; any other count in order."""
    values = list(values)
    if len(values) == 4:
        return (values[0] + values[1]) + (values[2] + values[3])
    total = values[0]
    for v in values[1:]:
        total = total + v
    return total


def load_transfer_solve(k_x, k_y, c_x, c_y, static, coeff_x, coeff_y, mass, force_x, force_y,
                        lateral_sensitivity=0.0):
    """Solve m a = sum_i (c_i + k_i Fz_i) + F_ext, Fz_i = S_i + A_xi a_x + A_yi a_y, for (a_x, a_y).

    Each body-frame tyre force is modelled as affine in its load, F_i = c_i + k_i Fz_i (k in 1, c
    in N); static S_i [N]; coeff_x A_xi, coeff_y A_yi [N per m/s^2]; force_x/y external forces
    [N]. Cramer's rule on the 2x2 system; its determinant is about m^2 (|k| ~ mu and |A| ~ m h/L),
    so it never vanishes. lateral_sensitivity [N per m/s^2]: a further body y force j a_y (the
    sum over the wheels of their direct a_y sensitivity, :func:`solve_wheel_loads`).
    """
    sxx = wheel_sum(k * a for k, a in zip(k_x, coeff_x))
    sxy = wheel_sum(k * a for k, a in zip(k_x, coeff_y))
    syx = wheel_sum(k * a for k, a in zip(k_y, coeff_x))
    syy = wheel_sum(k * a for k, a in zip(k_y, coeff_y)) + lateral_sensitivity
    rx = wheel_sum(k * s + c for k, s, c in zip(k_x, static, c_x)) + force_x
    ry = wheel_sum(k * s + c for k, s, c in zip(k_y, static, c_y)) + force_y
    m11, m12, m21, m22 = mass - sxx, -sxy, -syx, mass - syy
    det = m11 * m22 - m12 * m21
    return (rx * m22 - m12 * ry) / det, (m11 * ry - m21 * rx) / det


SECANT_LOAD_WIDTH_N = 10.0   # below this load change the secant slope blends into F/Fz
SECANT_DEVIATION_LIMIT = 0.5  # a compliant chassis: |secant - F/Fz| below this (N/N)


def solve_wheel_loads(evaluate, static, coeff_x, coeff_y, mass, force_x, force_y, iterations,
                      bk, guess_x=0.0, guess_y=0.0, start_loads=None, lateral_sensitivity=None,
                      acceleration_limit=None):
    """The quasi-static loads consistent with the accelerations they cause (module docstring).

    evaluate(loads, a_x, a_y) -> (tyre forces, body x forces, body y forces) per wheel, with
    a_x, a_y [m/s^2] the accelerations the loads were solved for (the body's roll and the
    compliance steer follow them). Step 1 starts from the loads at the guessed accelerations
    (guess_x, guess_y) [m/s^2] (or from start_loads [N], the batch integrator's warm start:
    the loads solved at a nearby state, evaluated with the guessed accelerations) with each
    force proportional to its load (F_i = (F_i/Fz_i) Fz_i); every
    further step is a secant (quasi-Newton) step with the slope dF_i/dFz_i taken between the
    last two evaluations, blended smoothly into F_i/Fz_i where the load hardly changed
    (width SECANT_LOAD_WIDTH_N). Returns (loads, forces, body_x, body_y) of the last evaluation.

    lateral_sensitivity: per wheel the change of its body y force with a_y [N per m/s^2] that
    does not go through its load (the body's roll steers and cambers the wheels,
    :class:`CornerChassis`): the step's linear model is then F_i = c_i + k_i Fz_i + j_i a_y, the
    secant taken on F_i - j_i a_y.

    acceleration_limit [m/s^2] (optional, given for a compliant chassis): the safeguards of a
    loop whose forces also change with the steer between evaluations (a tyre past its peak
    can make a secant step overshoot wildly): each secant slope stays within
    SECANT_DEVIATION_LIMIT of F_i/Fz_i, and each step's accelerations pass :func:`soft_clamp`
    (identity below the limit, at most limit + width beyond it); the fixed point of a car whose
    tyres reach about 1 g is unchanged.
    """
    n = len(static)
    sensitivity = lateral_sensitivity
    if sensitivity is not None:
        original = evaluate

        def evaluate(loads, ax, ay):      # the forces less their direct a_y part
            forces, body_x, body_y = original(loads, ax, ay)
            return forces, body_x, [body_y[i] - sensitivity[i] * ay for i in range(n)]
    if start_loads is not None:
        loads = list(start_loads)
    else:
        loads = [static[i] + coeff_x[i] * guess_x + coeff_y[i] * guess_y + 0.0 * force_x
                 for i in range(n)]
    forces, body_x, body_y = evaluate(loads, guess_x, guess_y)
    previous = None
    eps2 = SECANT_LOAD_WIDTH_N ** 2
    for _ in range(iterations):
        k_x, k_y, c_x, c_y = [], [], [], []
        for i in range(n):
            floor = bk.fmax(loads[i], 1.0)        # a lifted wheel (load <= 0) has no force
            g_x, g_y = body_x[i] / floor, body_y[i] / floor
            if previous is None:
                kx, ky = g_x, g_y
            else:
                dz = loads[i] - previous[0][i]
                weight = 1.0 / (dz * dz + eps2)
                kx = ((body_x[i] - previous[1][i]) * dz + g_x * eps2) * weight
                ky = ((body_y[i] - previous[2][i]) * dz + g_y * eps2) * weight
                if acceleration_limit is not None:      # a compliant chassis's safeguard
                    kx = g_x + soft_clamp(kx - g_x, SECANT_DEVIATION_LIMIT,
                                          0.25 * SECANT_DEVIATION_LIMIT, bk)
                    ky = g_y + soft_clamp(ky - g_y, SECANT_DEVIATION_LIMIT,
                                          0.25 * SECANT_DEVIATION_LIMIT, bk)
            k_x.append(kx)
            k_y.append(ky)
            c_x.append(body_x[i] - kx * loads[i])
            c_y.append(body_y[i] - ky * loads[i])
        if sensitivity is None:
            ax, ay = load_transfer_solve(k_x, k_y, c_x, c_y, static, coeff_x, coeff_y, mass,
                                         force_x, force_y)
        else:
            ax, ay = load_transfer_solve(k_x, k_y, c_x, c_y, static, coeff_x, coeff_y, mass,
                                         force_x, force_y, wheel_sum(sensitivity))
        if acceleration_limit is not None:
            ax = soft_clamp(ax, acceleration_limit, 0.25 * acceleration_limit, bk)
            ay = soft_clamp(ay, acceleration_limit, 0.25 * acceleration_limit, bk)
        previous = (loads, body_x, body_y)
        loads = [static[i] + coeff_x[i] * ax + coeff_y[i] * ay for i in range(n)]
        forces, body_x, body_y = evaluate(loads, ax, ay)
    if sensitivity is not None:
        body_y = [body_y[i] + sensitivity[i] * ay for i in range(n)]
    return loads, forces, body_x, body_y


def derivative_at_zero(function, h=1e-4):
    """df/dx at 0: central differences at h and h/2 with one Richardson step, error O(h^4)."""
    coarse = (function(h) - function(-h)) / (2.0 * h)
    fine = (function(0.5 * h) - function(-0.5 * h)) / h
    return (4.0 * fine - coarse) / 3.0
