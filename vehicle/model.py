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

**Chassis** (issue 12: vehicle.suspension, vehicle.steering; :class:`CornerChassis`). Each tyre
evaluation of that loop also sets the body's quasi-static roll angle from the loop's a_y (or
takes the roll states of ``roll="dynamic"``, :func:`roll_dynamics`), each wheel's camber from it
(roll camber) and each wheel's steer: the commanded steer plus static toe, roll steer, its own
lateral-force and aligning-torque compliance steer and the steering system's compliance under
the front kingpin moments, by one Newton step per evaluation on that compliance loop
(:class:`SteerLoop`). The load solve sees the forces of the next steer step and the forces'
direct a_y sensitivity through the roll (``lateral_sensitivity``), so that both loops converge
together: at the sedan's 0.7 g steady state the residuals after 2 steps are 8e-3 m/s^2 and
3e-5 rad, after 3 steps 5e-4 m/s^2 and 4e-6 rad (``compliance_steer_residual_rad``). A rigid
chassis (``params.rigid()``) leaves all of it out and evaluates exactly as before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tyre import backend as _backend
from tyre.typing import ArrayLike, Backend

from vehicle import suspension as sus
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


def slip_speed(vx, v0, bk):
    """|V_x| above v0, (V_x^2 + v0^2)/(2 v0) below: the low-speed divisor (module docstring)."""
    speed = bk.abs(vx)
    return bk.where(speed > v0, speed, (vx * vx + v0 * v0) / (2.0 * v0))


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


def rotated(cos_sin_pair, angle):
    """(cos, sin) of (a + angle) from (cos a, sin a) and a small angle [rad] (a wheel's steer
    correction), with cos and sin of the small angle by their Taylor polynomials to the 9th
    power: arithmetic only, so floats, numpy and CasADi give the same numbers to rounding;
    exact to rounding for |angle| < 0.1 rad (a car's compliance steer is below 0.02 rad)."""
    c, s = cos_sin_pair
    a2 = angle * angle
    cos_small = 1.0 - a2 * (0.5 - a2 * (1.0 / 24.0 - a2 * (1.0 / 720.0 - a2 / 40320.0)))
    sin_small = angle * (1.0 - a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0 - a2 * (
        1.0 / 5040.0 - a2 / 362880.0))))
    return c * cos_small - s * sin_small, s * cos_small + c * sin_small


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


def warm_start(loads, accelerations, steer, chassis):
    """The warm start a model's evaluation hands to the next stage (Evaluation.wheel_loads):
    the four wheel loads [N]; with a chassis that rolls or steers (:class:`CornerChassis`) also
    the accelerations (a_x, a_y) [m/s^2] they were solved for, and when it steers the four
    steer corrections [rad] the loop ended at."""
    if not (chassis.steers or chassis.cambers_roll):
        return list(loads)
    out = list(loads) + list(accelerations)
    if chassis.steers:
        out += list(steer)
    return out


def split_warm_start(token):
    """(loads, (a_x, a_y), steer corrections or None) of a :func:`warm_start` list."""
    token = list(token)
    return token[:4], (token[4], token[5]), (token[6:10] if len(token) >= 10 else None)


def soft_clamp(value, limit, width, bk):
    """value where |value| <= limit, else sign(value) (limit + width tanh((|value| - limit) /
    width)): C1, the identity below the limit, never beyond limit + width in magnitude."""
    size = bk.abs(value)
    over = bk.fmax(size - limit, 0.0)
    clamped = limit + width * bk.tanh(over / width)
    return bk.where(size <= limit, value, bk.where(value >= 0.0, clamped, -clamped))


# the safeguards of the compliance loops (CornerChassis): far beyond any fixed point
LOOP_ACCELERATION_LIMIT_M_S2 = 2.0 * GRAVITY_M_S2
LOOP_STEER_LIMIT_RAD = 0.15           # a wheel's compliance steer (a car's: below 0.02 rad)


def derivative_at_zero(function, h=1e-4):
    """df/dx at 0: central differences at h and h/2 with one Richardson step, error O(h^4)."""
    coarse = (function(h) - function(-h)) / (2.0 * h)
    fine = (function(0.5 * h) - function(-0.5 * h)) / h
    return (4.0 * fine - coarse) / 3.0



# ------------------------------------------------------------------ the chassis at the wheels

WHEEL_AXLES = ("front", "front", "rear", "rear")    # the wheels fl, fr, rl, rr
WHEEL_SIDES = ("left", "right", "left", "right")
ROLL_MODELS = ("quasi_static", "dynamic")
ROLL_STATES = ("roll_angle_rad", "roll_rate_rad_s")


def is_zero(value) -> bool:
    """True for a numeric parameter equal to 0 (a symbol or an array is never 'zero'): the
    models leave out an effect whose coefficient is exactly 0 (a parameter, not a value of
    the equations)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and value == 0.0


def check_roll_model(roll, params):
    """The roll model name, or VehicleError: "quasi_static" or "dynamic" (the roll degree of
    freedom, which needs a finite roll stiffness and a roll inertia above m h'^2)."""
    if roll not in ROLL_MODELS:
        raise VehicleError(f"roll = {roll!r}; expected one of {ROLL_MODELS}")
    if roll == "dynamic":
        ch = params.chassis
        lever = sus.roll_lever_arm_m(params)
        floor = params.mass_kg * lever * lever
        if not (isinstance(ch.roll_stiffness_n_m_per_rad, (int, float))
                and math.isfinite(ch.roll_stiffness_n_m_per_rad)):
            raise VehicleError(f"roll = 'dynamic' needs a finite "
                               f"chassis.roll_stiffness_n_m_per_rad (N m/rad); "
                               f"{params.name!r} has {ch.roll_stiffness_n_m_per_rad!r} "
                               f"(rigid in roll)")
        if not ch.roll_inertia_kg_m2 > floor:
            raise VehicleError(f"roll = 'dynamic' needs chassis.roll_inertia_kg_m2 (about the "
                               f"roll axis) above m h'^2 = {floor:.4g} kg m^2; {params.name!r} "
                               f"has {ch.roll_inertia_kg_m2!r} kg m^2")
    return roll


def _check_compliance_loop(params, margins) -> None:
    """VehicleError unless the compliance steer's loop is stable at straight running: each
    wheel's steer under its own side force and aligning torque (and, at the front, the steering
    wind-up) must steer it less than one for one, i.e. 1 - slope > 0 at the rear and the front
    block's leading minors > 0. Beyond that the compliance would feed its own force (a loop gain
    of 1 is a singular steady state, above 1 a sign-flipped one). Symbolic coefficients are not
    checked."""
    if any(_backend.is_symbolic(m) for m in margins):
        return
    a11, a22, det, rear_left, rear_right = (float(np.min(np.asarray(m))) for m in margins)
    for axle, ok, margin in (("front", a11 > 0 and a22 > 0 and det > 0, min(a11, a22, det)),
                             ("rear", min(rear_left, rear_right) > 0,
                              min(rear_left, rear_right))):
        if not ok:
            c = getattr(params.chassis, axle)
            raise VehicleError(
                f"the {axle} axle's compliance steer feeds its own force (loop margin "
                f"{margin:.3g} <= 0, with lateral_force_compliance_steer_deg_per_kn = "
                f"{c.lateral_force_compliance_steer_deg_per_kn:g} deg/kN and "
                f"aligning_torque_compliance_steer_deg_per_n_m = "
                f"{c.aligning_torque_compliance_steer_deg_per_n_m:g} deg/(N m) on tyres of "
                f"this cornering stiffness); expected a compliance that steers each wheel by "
                f"less than its own slip")


class CornerChassis:
    """The chassis at a model's four wheels fl, fr, rl, rr (vehicle.suspension,
    vehicle.steering): each wheel's camber from the roll angle, and its steer correction
    Delta_i (static toe, roll steer, lateral-force and aligning-torque compliance steer of its
    own forces, and at the front the steering system's compliance under the kingpin moments of
    both front wheels), added to the commanded steer.

    **The compliance loop.** Delta depends on the tyre forces, which depend on Delta through
    the slip angles (d alpha_i / d Delta_i = 1). Inside the load-transfer loop of
    :func:`solve_wheel_loads` every tyre evaluation takes one Newton step on
    Delta = h(F(Delta)) with the slope of a linear tyre at its static load and camber,
    J = I - dh/dalpha (diagonal at the rear; the rack couples the two fronts: a 2x2 block,
    inverted in closed form; constants of the car, computed once here):

        Delta <- Delta + J^-1 (h(F_last, M_last, phi) - Delta)

    (F_last, M_last the last evaluation's forces), starting from the solution for linear tyres
    at the kinematic slip angles (:meth:`first_steer`). J is the exact slope at straight running,
    so the loop is exact to first order there (the linear range, the understeer budget) after
    one step; elsewhere it contracts by about |dh/dalpha| |1 - C_true/C| per step (the
    ``compliance_steer_residual_rad`` output reports what is left). No value branches: numpy,
    math and CasADi alike.

    ``steers`` is False for a car without toe, kinematic steer or compliance (its models take
    the path of a rigid chassis), ``cambers_roll`` False without roll camber or roll.
    """

    def __init__(self, params, tyres, static_loads, aligning_torque=True, roll="quasi_static"):
        p = params
        ch, st = p.chassis, p.steering
        self.roll = check_roll_model(roll, p)
        on = 1.0 if aligning_torque else 0.0
        self.roll_gradient_rad_per_m_s2 = sus.roll_gradient_rad_per_m_s2(p, ch)
        rolls = roll == "dynamic" or not is_zero(self.roll_gradient_rad_per_m_s2)
        self.static_camber = tuple(sus.wheel_camber_rad(p, ch, a, s, 0.0)
                                   for a, s in zip(WHEEL_AXLES, WHEEL_SIDES))
        self.camber_per_roll = tuple(-ch.axle(a).roll_camber_rad_per_rad for a in WHEEL_AXLES)
        self.toe = tuple(sus.static_toe_steer_rad(ch.axle(a), s)
                         for a, s in zip(WHEEL_AXLES, WHEEL_SIDES))
        self.steer_per_roll = tuple(
            sus.UNDERSTEER_STEER_SIGN[a] * ch.axle(a).roll_steer_rad_per_rad for a in WHEEL_AXLES)
        self.steer_per_force = tuple(
            sus.UNDERSTEER_STEER_SIGN[a] * 2.0
            * ch.axle(a).lateral_force_compliance_steer_rad_per_n for a in WHEEL_AXLES)
        self.steer_per_moment = tuple(
            -on * sus.UNDERSTEER_STEER_SIGN[a]
            * ch.axle(a).aligning_torque_compliance_steer_rad_per_n_m for a in WHEEL_AXLES)
        self.steering_compliance = st.compliance_rad_per_n_m
        self.trail_m, self.scrub_radius_m, self.on = st.mechanical_trail_m, st.scrub_radius_m, on
        self.cambers_roll = rolls and not all(is_zero(c) for c in self.camber_per_roll)
        self.steers = not all(is_zero(v) for v in self.toe + self.steer_per_force
                              + self.steer_per_moment + (self.steering_compliance,))
        self.steers = self.steers or (rolls and not all(is_zero(v) for v in self.steer_per_roll))
        # each tyre linearised at its static load and camber: the slope of the loop
        lin = [sus.tyre_stiffnesses(t, fz, gamma) for t, fz, gamma in
               ((tyres[0], static_loads[0], self.static_camber[0]),
                (tyres[2], static_loads[2], self.static_camber[2]))]
        sigma = (1.0, -1.0, 1.0, -1.0)
        self.cornering_stiffness = tuple(lin[i // 2].cornering_stiffness_n_per_rad
                                         for i in range(4))
        self.aligning_stiffness = tuple(on * lin[i // 2].aligning_stiffness_n_m_per_rad
                                        for i in range(4))
        self.camber_stiffness = tuple(lin[i // 2].camber_stiffness_n_per_rad for i in range(4))
        self.camber_aligning_stiffness = tuple(
            on * lin[i // 2].camber_aligning_stiffness_n_m_per_rad for i in range(4))
        self.static_force = tuple(sigma[i] * lin[i // 2].camber_force_n for i in range(4))
        self.static_moment = tuple(on * sigma[i] * lin[i // 2].camber_moment_n_m for i in range(4))
        self.peak_per_load = tuple(t.peak_side_force(fz) / fz for t, fz in
                                   zip(tyres, static_loads))
        slope = [self.steer_per_force[i] * self.cornering_stiffness[i]
                 + self.steer_per_moment[i] * self.aligning_stiffness[i] for i in range(4)]
        g = [self.steering_compliance * (self.aligning_stiffness[i]
                                         - self.trail_m * self.cornering_stiffness[i])
             for i in range(2)]
        a11, a12 = 1.0 - slope[0] - g[0], -g[1]
        a21, a22 = -g[0], 1.0 - slope[1] - g[1]
        det = a11 * a22 - a12 * a21
        _check_compliance_loop(params, (a11, a22, det, 1.0 - slope[2], 1.0 - slope[3]))
        self._front_inverse = (a22 / det, -a12 / det, -a21 / det, a11 / det)
        self._rear_inverse = (1.0 / (1.0 - slope[2]), 1.0 / (1.0 - slope[3]))
        # d(side force)/d(roll) of each wheel, directly (roll camber) and through the steer
        camber = [self.camber_per_roll[i] if self.cambers_roll else 0.0 for i in range(4)]
        kingpin = sum(self.steering_compliance * (self.camber_aligning_stiffness[i]
                                                  - self.trail_m * self.camber_stiffness[i])
                      * camber[i] for i in range(2))
        cause = [(self.steer_per_roll[i] if rolls else 0.0)
                 + self.steer_per_force[i] * self.camber_stiffness[i] * camber[i]
                 + self.steer_per_moment[i] * self.camber_aligning_stiffness[i] * camber[i]
                 + (kingpin if i < 2 else 0.0) for i in range(4)]
        f11, f12, f21, f22 = self._front_inverse
        turn = [f11 * cause[0] + f12 * cause[1], f21 * cause[0] + f22 * cause[1],
                self._rear_inverse[0] * cause[2], self._rear_inverse[1] * cause[3]]
        self.camber_force_per_roll = tuple(self.camber_stiffness[i] * camber[i]
                                           for i in range(4))
        self.steer_force_per_roll = tuple(self.cornering_stiffness[i] * turn[i]
                                          for i in range(4))

    def lateral_sensitivity(self, directions):
        """Per wheel the change of its side force with a_y through the quasi-static roll
        [N per m/s^2] (the load solve's j_i, :func:`solve_wheel_loads`; directions: each wheel's
        d alpha / d steer, :meth:`directions`), or None when the body does not roll
        quasi-statically (rigid in roll, or the roll degree of freedom)."""
        if self.roll == "dynamic" or is_zero(self.roll_gradient_rad_per_m_s2):
            return None
        if all(is_zero(v) for v in self.camber_force_per_roll + self.steer_force_per_roll):
            return None
        return [self.roll_gradient_rad_per_m_s2 * (self.camber_force_per_roll[i]
                                                   + self.steer_force_per_roll[i]
                                                   * directions[i]) for i in range(4)]

    @staticmethod
    def directions(wheel_speeds_x, low_speed_m_s, bk):
        """d alpha / d steer of each wheel [1]: its forward speed in the wheel frame over the
        low-speed divisor, V_x / V_den (+1 rolling forwards, -1 in reverse, -> 0 at rest):
        the loop's slopes follow it, so that it converges in reverse too."""
        return [v / slip_speed(v, low_speed_m_s, bk) for v in wheel_speeds_x]

    # -------------------------------------------------------------- roll and camber
    def roll_angle_rad(self, lateral_acceleration_m_s2):
        """The quasi-static roll angle [rad] (vehicle.suspension.roll_angle_rad)."""
        return self.roll_gradient_rad_per_m_s2 * lateral_acceleration_m_s2

    def cambers(self, roll_angle_rad):
        """The four wheels' cambers [rad, tyre sign]: static (mirrored) plus roll camber."""
        if not self.cambers_roll:
            return self.static_camber
        return [self.static_camber[i] + self.camber_per_roll[i] * roll_angle_rad
                for i in range(4)]

    # -------------------------------------------------------------- steer
    def kingpin_moment_n_m(self, forces):
        """Sum over the front wheels of the moment about the kingpin [N m] (vehicle.steering):
        M_z - t_m F_y - s r_s F_x; forces: per wheel (F_x, F_y, M_z)."""
        total = 0.0
        for i, side in ((0, 1.0), (1, -1.0)):
            fx, fy, mz = forces[i][0], forces[i][1], forces[i][2]
            total = total + (self.on * mz - self.trail_m * fy - side * self.scrub_radius_m * fx)
        return total

    def steer_parts(self, roll_angle_rad, forces):
        """The parts of each wheel's steer correction [rad, ISO] at these forces: a dict of
        lists (4) "static_toe", "roll_steer", "lateral_force_compliance_steer",
        "aligning_torque_compliance_steer" and "steering_compliance_steer" (the front wheels'
        common M_k / k_s; 0 at the rear)."""
        steering = self.steering_compliance * self.kingpin_moment_n_m(forces)
        zero = 0.0 * roll_angle_rad
        return {"static_toe": list(self.toe),
                "roll_steer": [self.steer_per_roll[i] * roll_angle_rad for i in range(4)],
                "lateral_force_compliance_steer": [self.steer_per_force[i] * forces[i][1]
                                                   for i in range(4)],
                "aligning_torque_compliance_steer": [self.steer_per_moment[i] * forces[i][2]
                                                     for i in range(4)],
                "steering_compliance_steer": [steering, steering, zero, zero]}

    def corrections(self, roll_angle_rad, forces):
        """h(F): each wheel's steer correction [rad] at these forces (the sum of steer_parts)."""
        parts = self.steer_parts(roll_angle_rad, forces)
        return [sum(part[i] for part in parts.values()) for i in range(4)]

    def next_steer(self, roll_angle_rad, steer, forces, ratios=None):
        """One Newton step of the loop (class docstring): Delta + J^-1 (h(F) - Delta); ratios
        (4, optional): each tyre's effective cornering stiffness over its static one
        (:meth:`stiffness_ratios`), which J then uses (the tyre's secant beyond the linear
        range; 1 at straight running). Each correction passes :func:`soft_clamp` at
        LOOP_STEER_LIMIT_RAD (a safeguard far from any fixed point)."""
        h = self.corrections(roll_angle_rad, forces)
        r = [h[i] - steer[i] for i in range(4)]
        if ratios is None:
            f11, f12, f21, f22 = self._front_inverse
            r1, r2 = self._rear_inverse
        else:
            f11, f12, f21, f22, r1, r2 = self._inverse(ratios)
        # (pairs summed first: a mirror image gives the mirrored numbers exactly)
        step = [steer[0] + (f11 * r[0] + f12 * r[1]), steer[1] + (f21 * r[0] + f22 * r[1]),
                steer[2] + r1 * r[2], steer[3] + r2 * r[3]]
        bk = _backend.select(*step)
        return [soft_clamp(v, LOOP_STEER_LIMIT_RAD, 0.25 * LOOP_STEER_LIMIT_RAD, bk)
                for v in step]

    def _inverse(self, ratios):
        """J^-1 (front 2x2 block, rear diagonal) with the stiffnesses scaled by ratios."""
        slope = [(self.steer_per_force[i] * self.cornering_stiffness[i]
                  + self.steer_per_moment[i] * self.aligning_stiffness[i]) * ratios[i]
                 for i in range(4)]
        g = [self.steering_compliance * (self.aligning_stiffness[i]
                                         - self.trail_m * self.cornering_stiffness[i])
             * ratios[i] for i in range(2)]
        a11, a12 = 1.0 - slope[0] - g[0], -g[1]
        a21, a22 = -g[0], 1.0 - slope[1] - g[1]
        det = a11 * a22 - a12 * a21
        return (a22 / det, -a12 / det, -a21 / det, a11 / det, 1.0 / (1.0 - slope[2]),
                1.0 / (1.0 - slope[3]))

    SECANT_SLIP_WIDTH_RAD = 0.002   # below this slip the secant stiffness blends into C

    def stiffness_ratios(self, forces, slip_angles, cambers, bk, directions):
        """Each tyre's secant cornering stiffness (F_y - F_y,lin(0)) / alpha over its static C
        (F_y,lin(0) the linear tyre's force at zero slip: static camber force plus camber
        stiffness times the roll camber), blended into 1 for |alpha| below
        SECANT_SLIP_WIDTH_RAD and bounded to [0.05, 2], times the wheel's direction
        (:meth:`directions`): the loop's slope d F_y / d Delta over C beyond the linear range
        (the forces' loads included)."""
        eps2 = self.SECANT_SLIP_WIDTH_RAD ** 2
        out = []
        for i in range(4):
            c = self.cornering_stiffness[i]
            base = self.static_force[i] + self.camber_stiffness[i] * (cambers[i]
                                                                      - self.static_camber[i])
            alpha = slip_angles[i]
            ratio = ((forces[i][1] - base) * alpha + c * eps2) / (c * (alpha * alpha + eps2))
            out.append(bk.fmin(bk.fmax(ratio, 0.05), 2.0) * directions[i])
        return out

    def anticipated_force_change(self, roll_angle_rad, steer, forces, ratios):
        """Each wheel's side-force change [N] that the next Newton step of the steer will make
        (its effective cornering stiffness times the step): the load-transfer solve takes the
        forces with it, so that the two loops converge together."""
        step = self.next_steer(roll_angle_rad, steer, forces, ratios)
        return [self.cornering_stiffness[i] * ratios[i] * (step[i] - steer[i])
                for i in range(4)]

    def first_steer(self, roll_angle_rad, kinematic_slip_angles, cambers, loads, bk,
                    directions):
        """The loop's start: Delta for tyres with the static camber force and moment, camber
        stiffnesses and a side force C alpha saturating at the peak, F_p tanh(C alpha / F_p)
        (F_p the tyre's peak side force per unit load at its static load, times the load), at
        the kinematic slip angles alpha_i (those of Delta = 0); exact for a linear tyre.
        Returns (Delta, ratios): the stiffness ratios of that saturation times the wheels'
        directions (:meth:`directions`; the step's J)."""
        forces, ratios = [], []
        for i in range(4):
            d_gamma = cambers[i] - self.static_camber[i]
            alpha = kinematic_slip_angles[i]
            peak = self.peak_per_load[i] * bk.fmax(loads[i], 1.0)
            x = self.cornering_stiffness[i] * alpha / peak
            ratio = bk.tanh(x) / bk.where(bk.abs(x) > 1e-6, x, 1.0)
            ratio = bk.where(bk.abs(x) > 1e-6, ratio, 1.0)
            ratios.append(ratio * directions[i])
            forces.append((0.0, self.static_force[i] + self.camber_stiffness[i] * d_gamma
                           + self.cornering_stiffness[i] * ratio * alpha,
                           self.static_moment[i] + self.camber_aligning_stiffness[i] * d_gamma
                           + self.aligning_stiffness[i] * ratio * alpha))
        return self.next_steer(roll_angle_rad, [0.0 * roll_angle_rad] * 4, forces,
                               ratios), ratios

    def outputs(self, roll_angle_rad, steer, forces, corners, bk):
        """The named chassis outputs: per corner the camber is added by the model; here the
        steer parts, the steering compliance, the kingpin moment and the loop's residual."""
        parts = self.steer_parts(roll_angle_rad, forces)
        out = {}
        for key in ("roll_steer", "lateral_force_compliance_steer",
                    "aligning_torque_compliance_steer"):
            for i, corner in enumerate(corners):
                out[f"{key}_{corner}_rad"] = parts[key][i]
        out["steering_compliance_steer_rad"] = parts["steering_compliance_steer"][0]
        out["kingpin_moment_n_m"] = self.kingpin_moment_n_m(forces)
        h = self.corrections(roll_angle_rad, forces)
        residual = 0.0 * roll_angle_rad
        for i in range(4):
            residual = bk.fmax(residual, bk.abs(steer[i] - h[i]))
        out["compliance_steer_residual_rad"] = residual
        return out


def roll_dynamics(params, lateral_force_n, roll_angle_rad, roll_rate_rad_s):
    """d(roll rate)/dt [rad/s^2] of the roll degree of freedom with the body's lateral momentum
    (Segel's yaw-roll model without the roll-yaw product of inertia): the CG moves by -h' phi
    from the roll axis, so sum F_y = m (a - h' phi'') with a the roll axis point's lateral
    acceleration, and about the roll axis I phi'' = m h' a + m g h' phi - K_phi phi - c_phi
    phi' (vehicle.suspension.roll_acceleration_rad_s2 with a given); eliminating a,

        (I - m h'^2) phi'' = h' sum F_y + (m g h' - K_phi) phi - c_phi phi'.

    Its steady state is the quasi-static roll angle m h' a / (K_phi - m g h')."""
    p, ch = params, params.chassis
    lever = sus.roll_lever_arm_m(p)
    inertia = ch.roll_inertia_kg_m2 - p.mass_kg * lever * lever
    return (lever * lateral_force_n
            + (p.mass_kg * p.gravity_m_s2 * lever - ch.roll_stiffness_n_m_per_rad) * roll_angle_rad
            - ch.roll_damping_n_m_s_per_rad * roll_rate_rad_s) / inertia


class SteerLoop:
    """The compliance loop of one evaluation of a model (:class:`CornerChassis`): it carries
    the four wheels' steer corrections from one tyre evaluation of the load-transfer loop
    (:func:`solve_wheel_loads`) to the next.

    commanded_cs: (cos, sin) of each wheel's commanded steer; hubs: each wheel's hub velocity
    (x, y) in body axes [m/s]; start: the warm start's corrections (or None); lag: the
    transient tyre's :class:`vehicle.relaxation.WheelLags` (or None): the tyre then answers a
    steer change only by the low-speed weight W (its slip is alpha' + W (alpha - alpha')), so
    the loop's slopes (the directions) and its start take W and the lagged slips. Per tyre
    evaluation: :meth:`frames` gives the wheels' steer (cos, sin) with the next correction,
    :meth:`load_solve_forces` records the forces and gives the body forces of the next step
    to the load solve."""

    def __init__(self, chassis, commanded_cs, hubs, low_speed_m_s, bk, start=None, lag=None):
        self.chassis, self.commanded_cs, self.bk = chassis, commanded_cs, bk
        self.steer = self.forces = self.ratios = None
        self.start = start
        self.directions = [1.0] * 4
        if chassis.steers:      # the commanded wheel frames: directions, kinematic slips
            frame_x = [c * hub_x + s * hub_y for (c, s), (hub_x, hub_y) in zip(commanded_cs,
                                                                                  hubs)]
            frame_y = [-s * hub_x + c * hub_y for (c, s), (hub_x, hub_y) in zip(commanded_cs,
                                                                                   hubs)]
            self.directions = chassis.directions(frame_x, low_speed_m_s, bk)
            self.kinematic = [-frame_y[i] / slip_speed(frame_x[i], low_speed_m_s, bk)
                              for i in range(4)]
            if lag is not None:     # the tyre's slip: alpha' + W (alpha - alpha')
                w = lag.weights
                self.directions = [w[i] * self.directions[i] for i in range(4)]
                self.kinematic = lag.tyre_slips(self.kinematic, self.kinematic)[1]

    @classmethod
    def started(cls, chassis, commanded_cs, hubs, low_speed_m_s, bk, warm, lag=None):
        """(loop, start loads or None, warm accelerations or None) from an evaluation's
        ``wheel_loads`` argument: the loads alone, or a chassis's warm start (:func:`warm_start`:
        loads, accelerations and steer corrections)."""
        start = accelerations = None
        if warm is not None and len(warm) > 4:
            warm, accelerations, start = split_warm_start(warm)
        return (cls(chassis, commanded_cs, hubs, low_speed_m_s, bk, start, lag), warm,
                accelerations)

    def frames(self, roll_angle_rad, cambers, loads):
        """(cos, sin) of each wheel's steer for this evaluation: the commanded steer turned by
        the loop's next correction (the warm start's, then :meth:`CornerChassis.first_steer`,
        then Newton steps)."""
        chassis = self.chassis
        if self.steer is None and self.start is not None:
            correction, self.start = self.start, None
            self.ratios = self.directions
        elif self.steer is None:
            correction, self.ratios = chassis.first_steer(roll_angle_rad, self.kinematic,
                                                          cambers, loads, self.bk,
                                                          self.directions)
        else:
            correction = chassis.next_steer(roll_angle_rad, self.steer, self.forces,
                                            self.ratios)
        self.steer = correction
        return [rotated(self.commanded_cs[i], correction[i]) for i in range(4)]

    def load_solve_forces(self, roll_angle_rad, forces, slip_angles, cambers, body_x, body_y,
                          cos_d, sin_d):
        """Record this evaluation's tyre forces; return the body forces the load solve is to
        see: those of the next steer step (:meth:`CornerChassis.anticipated_force_change`)."""
        chassis = self.chassis
        self.forces = forces
        self.ratios = chassis.stiffness_ratios(forces, slip_angles, cambers, self.bk,
                                               self.directions)
        change = chassis.anticipated_force_change(roll_angle_rad, self.steer, forces,
                                                  self.ratios)
        return ([body_x[i] - change[i] * sin_d[i] for i in range(4)],
                [body_y[i] + change[i] * cos_d[i] for i in range(4)])

    def lateral_sensitivity(self):
        """The load solve's j_i (:meth:`CornerChassis.lateral_sensitivity`)."""
        return self.chassis.lateral_sensitivity(self.directions)
