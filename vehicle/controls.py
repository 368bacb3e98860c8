"""The chassis controllers between the driver's command and the model's inputs, as the ECUs sit
between pedal and calipers: brake system (vehicle.brakes), ESC (vehicle.esc), driveline
(vehicle.driveline), composed into one pure function u = controls(x, command).

    import vehicle
    from vehicle import controls as vc
    m = vehicle.two_track("midsize_sedan")
    controls = vc.chassis(m, brakes="abs", esc=True, driveline="open")
    u = controls(x, vc.DriverCommand(steer_angle_rad=0.02, deceleration_m_s2=6.0))
    vc.chassis(vehicle.single_track(p), brakes="abs")   # axle forces: AxleForceControls
    result = vehicle.simulate(m, x0, 5.0, controls.controller(lambda t: vc.DriverCommand(...)))
    loop = vc.closed_loop(controls)       # a model whose inputs are the driver's command
    vehicle.simulate_batch(loop, X0, 5.0, 0.005, C)   # controller inside the ODE, implicit
    controls.signals(x, command)          # slips, pressure, ESC reference and moment

**The command** (:class:`DriverCommand`; every field a float, a numpy array over a batch or a
CasADi expression, all additive, default 0): road-wheel ``steer_angle_rad`` and
``rear_steer_angle_rad``; ``longitudinal_force_n``, today's signed total tyre-force command
(> 0: drive torque F R through the driveline, < 0: brake torque |F| R through the brake
system; with "fixed" brakes, the open differential and no lift-off exactly
``TwoTrack.control``'s torques, up to the pressure cap); ``deceleration_m_s2`` (>= 0, the pedal
law of vehicle.brakes); ``brake_pressure_bar`` (>= 0, a direct pressure); ``drive_torque_n_m``
(>= 0, total at the wheels); ``lift_off`` in [0, 1] (closed-throttle share: engine drag).

**One evaluation**: drive torques = driveline(T_req - lift T_drag); the driver's pressure = the
pressure for fmax(-F, 0) R + the pedal law's torque (which counts the engine drag as a retarding
torque) + the direct pressure; ESC's wheel torques added; the brake system's valve, cap, EBD
and ABS; the steer passed through. No Python ``if`` on a value: the options are structural
(chosen at construction). The backend follows the inputs (tyre.backend): a state (n,) with
float commands runs on ``math`` (the cheapest path inside solve_ivp), arrays on numpy (a batch
(n, M)), any CasADi argument symbolically.

**The single-track** (no wheel-spin states, a total longitudinal force input):
``chassis(single_track_model, brakes="abs")`` gives :class:`AxleForceControls`, the same
command mapped to that force; its brakes are an ideal ABS per axle (the model holds a
command beyond the tyre's peak at the peak), so ``brakes`` other than "abs", ``esc=True`` or
a locked/limited-slip differential raise VehicleError naming the two-track.

**Zero-order hold.** vehicle.simulate calls controller(t, x) inside the rhs (the loops are part
of the ODE: LSODA/BDF handle the stiff ABS and locked-differential modes); simulate_casadi
with a controller and simulate_batch hold u over an interval/step. For stiff loops there use
:func:`closed_loop`: the controller inside the ODE, and for the batch integrator the
controller's own jacobian in the wheel speeds added to the model's sparse estimate (forward
differences of the controller, four extra controller calls a stage), so the ABS and coupling
modes are integrated linearly implicitly at any step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from tyre import backend as _backend
from tyre.typing import ArrayLike

from vehicle import brakes as _brakes
from vehicle import driveline as _driveline
from vehicle import esc as _esc
from vehicle.errors import VehicleError
from vehicle.layout import Layout

CORNERS = ("fl", "fr", "rl", "rr")
WHEEL_SPEED_STATES = tuple(f"wheel_speed_{c}_rad_s" for c in CORNERS)
DRIVE_TORQUE_INPUTS = tuple(f"drive_torque_{c}_n_m" for c in CORNERS)
BRAKE_TORQUE_INPUTS = tuple(f"brake_torque_{c}_n_m" for c in CORNERS)
COMMAND_NAMES = ("steer_angle_rad", "rear_steer_angle_rad", "longitudinal_force_n",
                 "deceleration_m_s2", "brake_pressure_bar", "drive_torque_n_m", "lift_off")


@dataclass(frozen=True)
class DriverCommand:
    """The driver's command (module docstring); SI, every field additive, default 0."""

    steer_angle_rad: ArrayLike = 0.0
    rear_steer_angle_rad: ArrayLike = 0.0
    longitudinal_force_n: ArrayLike = 0.0
    deceleration_m_s2: ArrayLike = 0.0
    brake_pressure_bar: ArrayLike = 0.0
    drive_torque_n_m: ArrayLike = 0.0
    lift_off: ArrayLike = 0.0

    def values(self) -> list:
        """The fields in the order of COMMAND_NAMES."""
        return [getattr(self, name) for name in COMMAND_NAMES]

    def vector(self) -> np.ndarray:
        """The fields as a float vector (7,) or (7, M) (the closed loop's input)."""
        return np.stack(np.broadcast_arrays(*[np.asarray(v, dtype=float)
                                              for v in self.values()]))

    @classmethod
    def from_vector(cls, c) -> "DriverCommand":
        """From a vector in COMMAND_NAMES order (floats, numpy rows or CasADi entries)."""
        return cls(*[c[i] for i in range(len(COMMAND_NAMES))])

    def replace(self, **changes) -> "DriverCommand":
        return dataclasses.replace(self, **changes)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def has_wheels(model) -> bool:
    """Whether a model has per-wheel speeds and drive/brake torque inputs (the two-track)."""
    return all(n in model.states for n in WHEEL_SPEED_STATES) and all(
        n in model.inputs for n in DRIVE_TORQUE_INPUTS + BRAKE_TORQUE_INPUTS)


class ChassisControls:
    """u = controls(x, command): brakes, ESC and driveline of one model (module docstring).
    Build it with :func:`chassis`."""

    def __init__(self, model, brake: _brakes.BrakeParameters, esc, driveline):
        missing = [n for n in WHEEL_SPEED_STATES if n not in model.states] + [
            n for n in DRIVE_TORQUE_INPUTS + BRAKE_TORQUE_INPUTS if n not in model.inputs]
        if missing and not isinstance(self, AxleForceControls):
            raise VehicleError(f"chassis controls need a model with per-wheel speeds and "
                               f"drive/brake torque inputs (the two-track); {model!r} lacks "
                               f"{missing}")
        self.model = model
        self.params = model.params
        self.brake = brake
        self.esc = esc                     # EscParameters or None (off)
        self.driveline = driveline

    def __repr__(self):
        esc = "on" if self.esc is not None else "off"
        d = self.driveline
        return (f"<ChassisControls brakes={self.brake.system!r} esc={esc} differentials="
                f"{d.differential_front!r}/{d.differential_rear!r} of {self.model!r}>")

    # ------------------------------------------------------------------ the equations
    def evaluate(self, xs, command: DriverCommand, bk):
        """(inputs: name -> value of the model's inputs, signals: name -> value) for the state
        as a list in the model's state order and a command, on backend bk."""
        p = self.params
        s = self.model.states
        vx, vy, yaw_rate = xs[s.vx_m_s], xs[s.vy_m_s], xs[s.yaw_rate_rad_s]
        omegas = [xs[s.index(n)] for n in WHEEL_SPEED_STATES]
        c = command
        R = p.wheel_radius_m
        steer, rear_steer = c.steer_angle_rad, c.rear_steer_angle_rad
        force = c.longitudinal_force_n

        # driveline
        dl = self.driveline
        drag = c.lift_off * _driveline.engine_drag_torque(
            _driveline.carrier_speed(omegas, dl), dl, bk)
        engine = bk.fmax(force, 0.0) * R + c.drive_torque_n_m - drag
        drive = _driveline.wheel_drive_torques(engine, omegas, dl, bk)

        # brakes: the driver's pressure
        b = self.brake
        torque_demand = bk.fmax(-force, 0.0) * R + _brakes.pedal_torque(
            c.deceleration_m_s2, vx, p, b, bk, other_retarding_torque_n_m=drag)
        pressure = bk.fmin(_brakes.pressure_for_torque(torque_demand, b, bk)
                           + bk.fmax(c.brake_pressure_bar, 0.0), b.maximum_pressure_bar)
        slips = _brakes.braking_slips(vx, vy, yaw_rate, omegas, steer, rear_steer, p,
                                      b.slip_reference_speed_m_s, bk)
        signals = {"brake_pressure_bar": pressure + 0.0 * vx,
                   "engine_torque_n_m": engine + 0.0 * vx}
        zero = 0.0 * vx
        extra = (zero, zero, zero, zero)
        if self.esc is not None:
            moment, r_ref, error = _esc.yaw_moment_demand(vx, yaw_rate, steer, p, self.esc, bk)
            extra = _esc.wheel_torques_for_yaw_moment(moment, yaw_rate, r_ref, error, p,
                                                      self.esc, bk)
            signals.update(esc_reference_yaw_rate_rad_s=r_ref, esc_yaw_rate_error_rad_s=error,
                           esc_yaw_moment_demand_n_m=moment)
        brake = _brakes.wheel_brake_torques(pressure, slips, b, bk, extra)
        for corner, slip, t_esc in zip(CORNERS, slips, extra):
            signals[f"braking_slip_estimate_{corner}"] = slip
            signals[f"esc_brake_torque_{corner}_n_m"] = t_esc
        inputs = {"steer_angle_rad": steer + zero, "rear_steer_angle_rad": rear_steer + zero}
        inputs.update(zip(DRIVE_TORQUE_INPUTS, drive))
        inputs.update(zip(BRAKE_TORQUE_INPUTS, brake))
        return inputs, signals

    # ------------------------------------------------------------------ dispatch
    def _unpack(self, x, command):
        """(state list, backend, pack) for x (n,) / (n, M) numeric or CasADi and the command."""
        n = self.model.n_states
        values = command.values()
        if _backend.is_symbolic(x) or any(_backend.is_symbolic(v) for v in values):
            import casadi
            if _backend.is_symbolic(x) and x.numel() != n:
                raise VehicleError(f"symbolic x has {x.numel()} entries; expected {n} states")
            return [x[i] for i in range(n)], _backend.CASADI, lambda parts: casadi.vertcat(
                *parts)
        xa = np.asarray(x, dtype=float)
        if xa.shape[:1] != (n,):
            raise VehicleError(f"x has shape {xa.shape}; expected ({n},) or ({n}, M) states "
                               f"{self.model.state_names}")
        if xa.ndim == 1 and all(_is_number(v) for v in values) \
                and not self.model.tyres_are_batch:
            return xa.tolist(), _backend.MATH, lambda parts: np.array(parts, dtype=float)
        return list(xa), _backend.NUMPY, _stack

    def _command(self, command, bk):
        if not isinstance(command, DriverCommand):
            raise VehicleError(f"command = {command!r}; expected a vehicle.controls."
                               f"DriverCommand")
        if bk is _backend.NUMPY:
            return DriverCommand(*[np.asarray(v, dtype=float) if not _is_number(v) else v
                                   for v in command.values()])
        return command

    def __call__(self, x, command: DriverCommand):
        """The model's input u for state x and the driver's command (module docstring)."""
        xs, bk, pack = self._unpack(x, command)
        inputs, _ = self.evaluate(xs, self._command(command, bk), bk)
        return pack(self.model.inputs.ordered(**inputs))

    def signals(self, x, command: DriverCommand) -> dict:
        """The controllers' internal signals (slip estimates, pressure, ESC reference, error,
        moment and wheel torques), name -> value of the call's backend."""
        xs, bk, _ = self._unpack(x, command)
        return self.evaluate(xs, self._command(command, bk), bk)[1]

    def controller(self, command):
        """controller(t, x) -> u for vehicle.simulate / simulate_batch / simulate_casadi:
        command a DriverCommand (constant) or a function t -> DriverCommand."""
        if isinstance(command, DriverCommand):
            return lambda t, x: self(x, command)
        if callable(command):
            return lambda t, x: self(x, command(t))
        raise VehicleError(f"command = {command!r}; expected a DriverCommand or a function "
                           f"of time returning one")


class AxleForceControls(ChassisControls):
    """The chassis controls of a model without wheel-spin states (the single-track: inputs
    steer and the total longitudinal force, split by the drive layout and the brake balance).

    Its slip ratio follows the force command and a command beyond the tyre's pure-slip peak is
    held at the peak (vehicle.single_track): the brakes of such a model are an ideal anti-lock
    system on each axle with the car's fixed balance, so only ``brakes="abs"`` describes it
    (a fixed, proportioning or EBD system can lock a wheel, which this model cannot show), it
    has no individual wheel brakes for ESC and no differential (``driveline="open"``). The
    command maps to the force F = longitudinal_force_n + (drive_torque_n_m - lift T_drag(vx/R))
    / R - (the pedal law with no wheel-spin inertia + direct pressure)/R, the brake part capped
    at the four wheels' torque at the maximum pressure. The engine drag on lift-off goes
    through the model's brake balance, not its driven axle (a model limitation).
    """

    def evaluate(self, xs, command: DriverCommand, bk):
        p = self.params
        vx = xs[self.model.states.vx_m_s]
        c = command
        R = p.wheel_radius_m
        zero = 0.0 * vx
        drag = c.lift_off * _driveline.engine_drag_torque(vx / R, self.driveline, bk)
        engine = bk.fmax(c.longitudinal_force_n, 0.0) * R + c.drive_torque_n_m - drag
        b = self.brake
        g_total = 2.0 * (b.front_torque_per_pressure_n_m_per_bar
                         + b.rear_torque_per_pressure_n_m_per_bar)
        torque = bk.fmax(-c.longitudinal_force_n, 0.0) * R + _brakes.pedal_torque(
            c.deceleration_m_s2, vx, p, b, bk, other_retarding_torque_n_m=drag,
            spin_inertia_kg_m2=0.0) + g_total * bk.fmax(c.brake_pressure_bar, 0.0)
        brake = bk.fmin(torque, g_total * b.maximum_pressure_bar)
        inputs = {"steer_angle_rad": c.steer_angle_rad + zero,
                  "longitudinal_force_n": (engine - brake) / R + zero}
        signals = {"brake_pressure_bar": brake / g_total + zero,
                   "engine_torque_n_m": engine + zero}
        return inputs, signals

    def __call__(self, x, command: DriverCommand):
        rear = getattr(command, "rear_steer_angle_rad", 0.0)
        if not _backend.is_symbolic(rear) and np.any(np.asarray(rear, dtype=float) != 0.0):
            raise VehicleError(f"rear_steer_angle_rad = {rear!r}; {self.model!r} has no rear "
                               f"steer (expected 0 rad)")
        return super().__call__(x, command)


def _stack(parts):
    return np.stack(np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in parts]))


def chassis(model, brakes="abs", esc=False, driveline="open", *, brake_parameters=None,
            esc_parameters=None, driveline_parameters=None) -> ChassisControls:
    """The chassis controllers of a two-track model (or of a single-track: AxleForceControls,
    brakes="abs" only, no ESC, driveline "open"; module docstring).

    brakes: "fixed" | "proportioning" | "ebd" | "abs" (vehicle.brakes.brake_parameters of the
    car); esc: True/False (vehicle.esc.esc_parameters of the car); driveline: "open" | "locked"
    | "limited_slip" on both axles (vehicle.driveline.driveline_parameters of the car). The
    *_parameters arguments replace a default by a typed parameter object (e.g.
    ``brake_parameters=vehicle.brakes.brake_parameters(p, "abs", abs_target_slip=0.08)``,
    ``esc_parameters=vehicle.esc.esc_parameters(p, friction_coefficient=0.3)``).
    """
    p = model.params
    brake = brake_parameters if brake_parameters is not None else _brakes.brake_parameters(
        p, brakes)
    if esc_parameters is not None:
        esc_object = esc_parameters
    else:
        esc_object = _esc.esc_parameters(p) if esc else None
    line = driveline_parameters if driveline_parameters is not None else \
        _driveline.driveline_parameters(p, driveline)
    if has_wheels(model):
        return ChassisControls(model, brake, esc_object, line)
    if "longitudinal_force_n" not in model.inputs:
        raise VehicleError(f"chassis controls need the two-track's wheel inputs or a "
                           f"longitudinal_force_n input; {model!r} has {model.input_names}")
    name = getattr(model, "name", type(model).__name__)
    if brake.system != "abs":
        raise VehicleError(f"brakes={brake.system!r} needs the two-track: the {name} has no "
                           f"wheel speeds (its brakes are an ideal ABS per axle: brakes='abs')")
    if esc_object is not None:
        raise VehicleError(f"esc needs the two-track: the {name} has no individual wheel "
                           f"brakes")
    if (line.differential_front, line.differential_rear) != ("open", "open"):
        raise VehicleError(f"driveline={driveline!r} needs the two-track: the {name} has no "
                           f"differential (expected 'open')")
    return AxleForceControls(model, brake, None, line)


# ---------------------------------------------------------------------- closed loop

class ClosedLoop:
    """The model with its chassis controllers inside the ODE: states those of the model, inputs
    the driver's command (COMMAND_NAMES). Serves vehicle.simulate, simulate_batch (rhs,
    rhs_and_jacobian_estimate) and simulate_casadi (symbolic rhs). Build it with
    :func:`closed_loop`."""

    path_state_names = ("x_m", "y_m", "yaw_angle_rad")
    supports_warm_start = False
    input_names = COMMAND_NAMES

    def __init__(self, controls: ChassisControls):
        self.controls = controls
        self.model = controls.model
        self.params = self.model.params
        self.name = f"{self.model.name}+chassis"
        self.state_names = self.model.state_names
        self.states = self.model.states
        self.dynamic_states = self.model.dynamic_states
        self.dynamic_state_names = self.model.dynamic_state_names
        self.inputs = Layout(COMMAND_NAMES, "command")

    def __repr__(self):
        return f"<ClosedLoop {self.controls!r}>"

    n_states = property(lambda self: self.model.n_states)
    n_inputs = property(lambda self: len(COMMAND_NAMES))
    tyres_are_batch = property(lambda self: self.model.tyres_are_batch)

    def state_index(self, name):
        return self.states.index(name)

    def input_index(self, name):
        return self.inputs.index(name)

    def model_input(self, x, c):
        """The inner model's input u for state x and command vector c."""
        return self.controls(x, DriverCommand.from_vector(c))

    def rhs(self, x, c):
        return self.model.rhs(x, self.model_input(x, c))

    def outputs(self, x, c) -> dict:
        """The model's outputs, its inputs (``model_input_*``) and the controllers' signals."""
        command = DriverCommand.from_vector(c)
        u = self.controls(x, command)
        out = dict(self.model.outputs(x, u))
        for i, name in enumerate(self.model.input_names):
            out[f"model_input_{name}"] = u[i]
        out.update(self.controls.signals(x, command))
        if not _backend.is_symbolic(x):
            shape = np.shape(out["speed_m_s"])
            out = {k: np.broadcast_to(np.asarray(v, dtype=float), shape).copy()
                   if shape else float(v) for k, v in out.items()}
        return out

    def rhs_and_jacobian_estimate(self, x, c):
        """The model's estimate at u = controls(x, c) plus the controller's part in the wheel
        speeds: d(dω_i/dt)/dω_j = (dT_drive,i/dω_j - s(ω_i) dT_brake,i/dω_j)/I_w, with the
        brake friction's regularised sign s (two_track) and forward differences of u."""
        m = self.model
        u = self.model_input(x, c)
        f, entries = m.rhs_and_jacobian_estimate(x, u)
        if not has_wheels(m):                 # axle forces: no stiff controller loop
            return f, entries
        x = np.asarray(x, dtype=float)
        wheels = [m.states.index(n) for n in WHEEL_SPEED_STATES]
        drive_rows = [m.inputs.index(n) for n in DRIVE_TORQUE_INPUTS]
        brake_rows = [m.inputs.index(n) for n in BRAKE_TORQUE_INPUTS]
        inertia = m.params.wheel_inertia_kg_m2
        hold = m.brake_hold_speed_rad_s
        u = np.asarray(u, dtype=float)
        entries = list(entries)
        for j, wheel in zip(range(4), wheels):
            step = 1e-6 * (1.0 + np.abs(x[wheel]))
            shifted = x.copy()
            shifted[wheel] = x[wheel] + step
            du = (np.asarray(self.model_input(shifted, c), dtype=float) - u) / step
            for i, row in enumerate(wheels):
                omega = x[row]
                sign = omega / np.sqrt(omega * omega + hold * hold)
                entries.append((row, wheel, (du[drive_rows[i]] - sign * du[brake_rows[i]])
                                / inertia))
        return f, entries

    def straight_running(self, speed_m_s):
        """(x0, c0): the model's straight running with the command that holds the speed."""
        x0, u0 = self.model.straight_running(speed_m_s)
        command = DriverCommand(longitudinal_force_n=float(self.model.longitudinal_command(u0)))
        return x0, command.vector()


def closed_loop(controls: ChassisControls) -> ClosedLoop:
    """The model of ``controls`` with the controllers inside its ODE (see :class:`ClosedLoop`)."""
    return ClosedLoop(controls)
