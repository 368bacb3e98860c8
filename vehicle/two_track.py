"""The two-track (four-wheel planar) model with the tyre at every corner.

States ``vx_m_s, vy_m_s, yaw_rate_rad_s, wheel_speed_{fl,fr,rl,rr}_rad_s, x_m, y_m,
yaw_angle_rad`` (with ``roll="dynamic"`` also ``roll_angle_rad, roll_rate_rad_s`` before the
path). Inputs ``steer_angle_rad`` (the steering-wheel angle over the overall ratio: the front
road-wheel steer of the equivalent single track before compliance; the left and right angles
follow from the Ackermann factor, then each wheel's compliance steer is added),
``rear_steer_angle_rad``
(both rear wheels, parallel), ``drive_torque_{fl,fr,rl,rr}_n_m`` (signed) and
``brake_torque_{fl,fr,rl,rr}_n_m`` (magnitude >= 0 of a friction torque).

Corners: i = fl (a, +t_f/2), fr (a, -t_f/2), rl (-b, +t_r/2), rr (-b, -t_r/2) in body axes.

* **Ackermann** (steer delta, factor A, track t, wheelbase L): delta_l = atan2(L sin delta,
  L cos delta - A (t/2) sin delta), delta_r = atan2(L sin delta, L cos delta + A (t/2) sin delta):
  A = 0 parallel steer, A = 1 exact Ackermann (cot delta_r - cot delta_l = t/L), mirror-symmetric.
* **Slips** from the hub velocity v_i = (vx - r y_i, vy + r x_i) turned into the wheel frame
  (eqs. 16-17, kappa = (omega R - V_x)/|V_x|, tan alpha = -V_y/|V_x|) with the low-speed
  treatment of :mod:`vehicle.model` (width ``low_speed_m_s``).
* **Camber**: the tyre's gamma is +static camber on the left wheels and -static camber on the
  right (mirrored), so a symmetric static camber gives no net side force or yaw moment; plus
  the roll camber of the body's roll angle (vehicle.suspension, ``params.chassis``).
* **Steer** of each wheel: the Ackermann angle of the command plus static toe, roll steer, its
  own lateral-force and aligning-torque compliance steer and at the front the steering
  system's compliance (vehicle.model.CornerChassis; ``params.rigid()``: none).
* **Transient tyre** (``relaxation="on"``, vehicle.relaxation): each wheel's lagged slips
  ``kappa_lag_*``, ``alpha_lag_*_rad`` are states, first-order lags of its kinematic slips over
  the tyre's relaxation lengths at its load; the tyre is evaluated at them (blended into the
  kinematic slips below 1 m/s, MF-Tyre's low-speed treatment), so its forces lag the slip by
  sigma/V.
* **Wheel spin**: I_w d(omega)/dt = T_drive - T_brake s(omega) - R Fx, with the brake a friction
  torque regularised as s(omega) = omega / sqrt(omega^2 + omega_b^2), omega_b =
  ``brake_hold_speed_rad_s`` (default 0.05 rad/s): a held brake stops the wheel and holds it
  against any drive torque below the brake torque to within a residual wheel speed
  omega_b T_d / sqrt(T_b^2 - T_d^2) (about 0.03 rad/s at T_d = T_b/2).
* **Body**: m (dvx/dt - vy r) = sum Fx_i + F_drag + F_roll, m (dvy/dt + vx r) = sum Fy_i,
  Iz dr/dt = sum (x_i Fy_i - y_i Fx_i) + sum Mz_i, the wheel forces turned by the wheel's steer.
  Drag F_drag = -rho c_dA vx |vx| / 2 on the body x axis, rolling resistance
  F_roll = -c_rr m g vx/V_den (the low-speed divisor makes it vanish smoothly at rest).
* **Load transfer**: longitudinal m h a_x / L (half per wheel) and lateral per axle
  dFz_j = m a_y (h_j l_j / L + phi_j h' K_phi / (K_phi - m g h')) / t_j, with h_j the roll-centre
  height, l_j the distance of the other axle to the CG, phi_j the roll-stiffness share, h' the
  CG's height above the roll axis and K_phi the roll stiffness (its weight's moment of the rolled
  body included; a body rigid in roll: h'; Milliken & Milliken, Race Car Vehicle Dynamics, 1995,
  ch. 18; Gillespie, Fundamentals of Vehicle Dynamics, 1992, ch. 8;
  vehicle.suspension.lateral_load_transfer_coefficients_n_per_m_s2); with the roll degree of
  freedom the elastic part is phi_j (K_phi phi + c_phi phi') / t_j from the roll states. Solved
  with the accelerations as in :mod:`vehicle.model`. Loads may go negative in a wheel lift;
  the tyre then gives no force.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import optimize

from tyre import backend as _backend
from tyre.typing import ArrayLike, Backend

from vehicle import suspension as sus
from vehicle.errors import VehicleError
from vehicle.layout import Layout
from vehicle.model import (LOOP_ACCELERATION_LIMIT_M_S2, ROLL_STATES, CornerChassis, Evaluation,
                           Model, SteerLoop, bounded_guess, check_command_blend, check_finite,
                           check_roll_model, check_speed, command_split, cos_sin, is_zero,
                           named_outputs, path_rates, roll_dynamics, slip_speed,
                           solve_wheel_loads, warm_start, wheel_slips, wheel_sum)
from vehicle.relaxation import (KAPPA_LAG_STATES, LAG_STATES, WheelLags, check_model,
                                with_lag_states)

if TYPE_CHECKING:
    from vehicle.parameters import VehicleParameters

CORNERS = ("fl", "fr", "rl", "rr")
WHEEL_SPEED_STATES = tuple(f"wheel_speed_{c}_rad_s" for c in CORNERS)
DRIVE_TORQUE_INPUTS = tuple(f"drive_torque_{c}_n_m" for c in CORNERS)
BRAKE_TORQUE_INPUTS = tuple(f"brake_torque_{c}_n_m" for c in CORNERS)


class TwoTrack(Model):
    """Two-track model (see the module docstring). Build it with :func:`two_track`."""

    state_names: tuple[str, ...] = ("vx_m_s", "vy_m_s", "yaw_rate_rad_s", *WHEEL_SPEED_STATES,
                                    "x_m", "y_m", "yaw_angle_rad")
    input_names = ("steer_angle_rad", "rear_steer_angle_rad", *DRIVE_TORQUE_INPUTS,
                   *BRAKE_TORQUE_INPUTS)
    # numpy batches: evaluate the wheels that share a tyre in one stacked call (about 25 % faster
    # at M = 10 000). Off, every case's numbers are the same whatever the batch size (element
    # by element); on, they can differ in the last bits between batch sizes (SIMD lanes).
    group_tyre_calls = False

    def __init__(self, params: VehicleParameters, low_speed_m_s: float = 0.5,
                 brake_hold_speed_rad_s: float = 0.05, load_transfer: bool = True,
                 load_transfer_iterations: int = 2, aligning_torque: bool = True,
                 roll: str = "quasi_static", relaxation: str = "off",
                 command_blend_n: float = 0.0):
        roll = check_roll_model(roll, params)
        self.command_blend_n = check_command_blend(command_blend_n)
        self.relaxation = check_model(relaxation)
        # roll="dynamic": two more dynamic states; relaxation="on": the eight lag states
        self.state_names = with_lag_states(
            ("vx_m_s", "vy_m_s", "yaw_rate_rad_s", *WHEEL_SPEED_STATES)
            + (ROLL_STATES if roll == "dynamic" else ()), self.path_state_names, self.relaxation)
        super().__init__(params)
        self.aligning_torque = bool(aligning_torque)
        if not low_speed_m_s > 0.0:
            raise VehicleError(f"low_speed_m_s = {low_speed_m_s!r} m/s; expected > 0 m/s")
        if not brake_hold_speed_rad_s > 0.0:
            raise VehicleError(f"brake_hold_speed_rad_s = {brake_hold_speed_rad_s!r} rad/s; "
                               f"expected > 0 rad/s")
        if int(load_transfer_iterations) < 1:
            raise VehicleError(f"load_transfer_iterations = {load_transfer_iterations!r}; "
                               f"expected an integer >= 1")
        self.name = "two_track" if roll == "quasi_static" else "two_track_roll"
        self.roll = roll
        self.low_speed_m_s = float(low_speed_m_s)
        self.brake_hold_speed_rad_s = float(brake_hold_speed_rad_s)
        self.load_transfer = bool(load_transfer)
        self.load_transfer_iterations = int(load_transfer_iterations)
        p = params
        a, b, L = p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m
        self.corner_x_m = (a, a, -b, -b)
        self.corner_y_m = (0.5 * p.track_front_m, -0.5 * p.track_front_m,
                           0.5 * p.track_rear_m, -0.5 * p.track_rear_m)
        # each corner's tyre as mounted on its side (p.corner_tyres: a .tir tyre measured on one
        # side is mirrored on the other; the same object where no mirroring is needed)
        self._tyre_objects = objects = p.corner_tyres
        # the wheels that share one tyre object, for one numpy call each (_grouped_forces)
        self._tyre_groups = [tuple(i for i in range(4) if objects[i] is objects[first])
                             for first in range(4)
                             if all(objects[j] is not objects[first] for j in range(first))]
        self._tyres = tuple(t.forces_unchecked for t in self._tyre_objects)
        sf, sr = p.static_wheel_loads_n
        self.static_loads_n = (sf, sf, sr, sr)
        self.chassis = CornerChassis(p, self._tyre_objects, self.static_loads_n,
                                     self.aligning_torque, roll)
        # the static cambers (mirrored): the tyre's gamma is + on the left wheels
        self.camber_rad = self.chassis.static_camber
        # the tyres' (C_kappa, C_alpha) per unit load at the static loads: the batch
        # integrator's jacobian estimate scales them with the load (no per-step load laws)
        estimate_backend = self._coefficient_backend
        self._stiffness_per_load = []
        for t, load in zip(self._tyre_objects, self.static_loads_n):
            c_kappa, c_alpha = t.stiffnesses(load, estimate_backend)
            self._stiffness_per_load.append((c_kappa / load, c_alpha / load))
        m, h = p.mass_kg, p.cg_height_m
        lon = 0.5 * m * h / L
        if roll == "dynamic":
            # the roll-centre part follows a_y; the elastic part, share_j (K phi + c phi')/t_j,
            # follows the roll states (vehicle.suspension.lateral_load_transfer_n)
            lat_f, lat_r = sus.lateral_load_transfer_n(p, p.chassis, 1.0, 0.0)
        else:
            lat_f, lat_r = sus.lateral_load_transfer_coefficients_n_per_m_s2(p, p.chassis)
        # dFz_i = A_xi a_x + A_yi a_y  [N per m/s^2]; a_y > 0 (left turn) loads the right wheels
        self.transfer_x = (-lon, -lon, lon, lon)
        self.transfer_y = (-lat_f, lat_f, -lat_r, lat_r)
        self._roll_lever_m = sus.roll_lever_arm_m(p)

    # ------------------------------------------------------------------ geometry
    def wheel_steer_angles(self, steer: ArrayLike, rear_steer: ArrayLike, bk: Backend
                           ) -> tuple[ArrayLike, ArrayLike, ArrayLike, ArrayLike]:
        """(delta_fl, delta_fr, delta_rl, delta_rr) [rad] with the parametrised Ackermann."""
        p = self.params
        L = p.wheelbase_m
        k = p.ackermann_factor * 0.5 * p.track_front_m
        cos_steer, sin_steer = cos_sin(steer, bk)
        s, c = L * sin_steer, L * cos_steer
        ks = k * sin_steer
        return bk.atan2(s, c - ks), bk.atan2(s, c + ks), rear_steer, rear_steer

    # ------------------------------------------------------------------ equations
    def _grouped_forces(self, kappas, alphas, loads, cambers):
        """The four wheels' tyre forces with numpy arrays, the wheels that share a tyre stacked
        into one call (fewer, larger array operations; the same equations element-wise)."""
        forces = [None] * 4
        for group in self._tyre_groups:
            arrays = np.broadcast_arrays(*[np.asarray(v, dtype=float) for i in group
                                           for v in (kappas[i], alphas[i], loads[i],
                                                     cambers[i])])
            k = np.stack(arrays[0::4])
            a = np.stack(arrays[1::4])
            f = np.stack(arrays[2::4])
            gamma = np.stack(arrays[3::4])
            fx, fy, mz = self._tyres[group[0]](k, a, f, gamma, _backend.NUMPY)
            for j, i in enumerate(group):
                forces[i] = (fx[j], fy[j], mz[j])
        return forces

    supports_warm_start = True

    def evaluate(self, xs: Sequence, us: Sequence, bk: Backend, *, outputs: bool = False,
                 stiffness: bool = False, wheel_loads: Sequence | None = None,
                 load_iterations: int | None = None) -> Evaluation:
        """The equations of the module docstring (the model contract: vehicle.model.Model)."""
        p = self.params
        s, i_ = self.states, self.inputs
        vx, vy, yaw_rate, yaw_angle = (xs[s.vx_m_s], xs[s.vy_m_s], xs[s.yaw_rate_rad_s],
                                       xs[s.yaw_angle_rad])
        omegas = s.select(xs, *WHEEL_SPEED_STATES)
        steer, rear_steer = us[i_.steer_angle_rad], us[i_.rear_steer_angle_rad]
        drive = i_.select(us, *DRIVE_TORQUE_INPUTS)
        brake = i_.select(us, *BRAKE_TORQUE_INPUTS)
        m, R, v0 = p.mass_kg, p.wheel_radius_m, self.low_speed_m_s
        chassis = self.chassis
        dynamic_roll = self.roll == "dynamic"
        if dynamic_roll:
            roll_angle, roll_rate = xs[s.roll_angle_rad], xs[s.roll_rate_rad_s]

        commanded = self.wheel_steer_angles(steer, rear_steer, bk)
        hubs = [(vx - yaw_rate * self.corner_y_m[i], vy + yaw_rate * self.corner_x_m[i])
                for i in range(4)]

        commanded_cs = [cos_sin(d, bk) for d in commanded[:3]]   # both rear wheels alike
        commanded_cs.append(commanded_cs[2])

        def slips(cs):
            """cos, sin of each wheel's steer and its (kappa, alpha, V_den)."""
            out = []
            for i in range(4):
                c, sn = cs[i]
                hub_x, hub_y = hubs[i]
                out.append(wheel_slips(c * hub_x + sn * hub_y, -sn * hub_x + c * hub_y,
                                       omegas[i] * R, v0, bk))
            return [c for c, _ in cs], [sn for _, sn in cs], out

        if not chassis.steers:
            cos_d, sin_d, fixed = slips(commanded_cs)
        memo: dict = {}
        lag = None
        if self.relaxation == "on":     # the transient tyre (vehicle.relaxation)
            lag = WheelLags(s, xs, [c * hub_x + sn * hub_y for (c, sn), (hub_x, hub_y)
                                    in zip(commanded_cs, hubs)], bk)
        loop, wheel_loads, warm_acceleration = SteerLoop.started(chassis, commanded_cs, hubs, v0,
                                                                 bk, wheel_loads, lag)

        def evaluate(loads, ax, ay):
            phi = roll_angle if dynamic_roll else chassis.roll_angle_rad(ay)
            gammas = chassis.cambers(phi)
            if chassis.steers:
                cos_d, sin_d, wheel = slips(loop.frames(phi, gammas, loads))
            else:
                cos_d, sin_d, wheel = memo["cos"], memo["sin"], fixed
            kappas = [w[0] for w in wheel]
            alphas = [w[1] for w in wheel]
            if lag is not None:         # the slips the tyres answer (relaxation eq. 2)
                kappas, alphas = lag.tyre_slips(kappas, alphas)
            if bk is _backend.NUMPY and self.group_tyre_calls:   # one call per group of wheels
                forces = self._grouped_forces(kappas, alphas, loads, gammas)
            else:                           # floats (four scalar calls are cheapest), CasADi
                forces = [self._tyres[i](kappas[i], alphas[i], loads[i], gammas[i], bk)
                          for i in range(4)]
            body_x = [f[0] * cos_d[i] - f[1] * sin_d[i] for i, f in enumerate(forces)]
            body_y = [f[0] * sin_d[i] + f[1] * cos_d[i] for i, f in enumerate(forces)]
            memo.update(forces=forces, cos=cos_d, sin=sin_d, wheel=wheel, roll=phi,
                        cambers=gammas, body=(body_x, body_y), accelerations=(ax, ay),
                        tyre_slips=(kappas, alphas))
            if chassis.steers:      # the load solve sees the forces of the next steer step
                body_x, body_y = loop.load_solve_forces(phi, forces, alphas, gammas, body_x,
                                                        body_y, cos_d, sin_d)
            return forces, body_x, body_y

        if not chassis.steers:
            memo.update(cos=cos_d, sin=sin_d)
        drag = -0.5 * p.air_density_kg_m3 * p.drag_area_m2 * vx * bk.abs(vx)
        rolling = -p.rolling_resistance_coefficient * m * p.gravity_m_s2 * vx / slip_speed(
            vx, v0, bk)
        external_x = drag + rolling
        static = self.static_loads_n
        if dynamic_roll:
            offsets = sus.lateral_load_transfer_n(p, p.chassis, 0.0, roll_angle, roll_rate)
            static = tuple(static[i] + (1.0 if i % 2 else -1.0) * offsets[i // 2]
                           for i in range(4))

        if self.load_transfer:
            loads, forces, body_x, body_y = solve_wheel_loads(
                evaluate, static, self.transfer_x, self.transfer_y, m,
                external_x + 0.0 * vx, 0.0, self.load_transfer_iterations
                if load_iterations is None else load_iterations, bk,
                guess_x=warm_acceleration[0] if warm_acceleration is not None else 0.0
                if wheel_loads is not None else bounded_guess(
                    (sum(drive) - sum(brake[i] * omegas[i] / bk.sqrt(
                        omegas[i] * omegas[i] + self.brake_hold_speed_rad_s ** 2)
                        for i in range(4))) / (R * m) + external_x / m, bk),
                guess_y=warm_acceleration[1] if warm_acceleration is not None else
                bounded_guess(vx * yaw_rate, bk) if wheel_loads is None else 0.0,
                start_loads=wheel_loads, lateral_sensitivity=loop.lateral_sensitivity(),
                acceleration_limit=LOOP_ACCELERATION_LIMIT_M_S2 if chassis.steers
                or chassis.cambers_roll else None)
        else:
            loads = [s_ + 0.0 * vx for s_ in static]
            forces, body_x, body_y = evaluate(loads, 0.0 * vx, bounded_guess(vx * yaw_rate, bk))
        cos_d, sin_d, wheel = memo["cos"], memo["sin"], memo["wheel"]
        body_x, body_y = memo["body"]
        kappas = [w[0] for w in wheel]
        alphas = [w[1] for w in wheel]
        v_dens = [w[2] for w in wheel]
        roll_used = memo["roll"]
        tyre_kappas, tyre_alphas = memo["tyre_slips"]     # = the kinematic ones without lag
        lag_rates = ({} if lag is None else
                     lag.rates(self._tyre_objects, loads, kappas, alphas, v_dens))

        fx_body = wheel_sum(body_x) + external_x
        fy_body = wheel_sum(body_y)
        yaw_moment = wheel_sum(self.corner_x_m[i] * body_y[i] - self.corner_y_m[i] * body_x[i]
                               for i in range(4))
        if self.aligning_torque:
            yaw_moment = yaw_moment + wheel_sum(forces[i][2] for i in range(4))
        ax_body = fx_body / m
        ay_body = fy_body / m
        roll_rates = {}
        lateral = ay_body
        if dynamic_roll:
            roll_acceleration = self._roll_acceleration(fy_body, roll_angle, roll_rate)
            roll_rates = {"roll_angle_rad": roll_rate, "roll_rate_rad_s": roll_acceleration}
            lateral = ay_body + self._roll_lever_m * roll_acceleration   # the roll axis's
        wb = self.brake_hold_speed_rad_s
        wheel_acc = []
        brake_torque = []
        for i in range(4):
            friction = brake[i] * omegas[i] / bk.sqrt(omegas[i] * omegas[i] + wb * wb)
            brake_torque.append(friction)
            wheel_acc.append((drive[i] - friction - R * forces[i][0]) / p.wheel_inertia_kg_m2)
        dx, dy, dpsi = path_rates(vx, vy, yaw_rate, yaw_angle, bk)
        derivative = s.ordered(vx_m_s=ax_body + vy * yaw_rate, vy_m_s=lateral - vx * yaw_rate,
                               yaw_rate_rad_s=yaw_moment / p.yaw_inertia_kg_m2, x_m=dx, y_m=dy,
                               yaw_angle_rad=dpsi, **dict(zip(WHEEL_SPEED_STATES, wheel_acc)),
                               **roll_rates, **lag_rates)
        entries = o = None

        if stiffness:
            # A sparse estimate of the jacobian for the batch integrator's linearly implicit
            # steps (its accuracy sets the error constant, not the order). The stiff part is
            # the slip-ratio channel: sum over wheels of (d rhs / d kappa_i) (d kappa_i / d x),
            # with dFx/dkappa from a forward difference of the tyre at the loads in use; the
            # brake friction's secant slope (which keeps a braked wheel from overshooting zero
            # speed) and cornering-stiffness terms for vy and r on the diagonal.
            entries = []
            step = 1e-6
            Iz, Iw = p.yaw_inertia_kg_m2, p.wheel_inertia_kg_m2
            d_vy = 0.0 * vx
            d_r = 0.0 * vx
            gradients = []
            for i in range(4):
                c_alpha = self._stiffness_per_load[i][1] * bk.fmax(loads[i], 0.0)
                # the tyre's slope dFx/dkappa estimated by the secant F/kappa (the stiffness
                # BCD at kappa = 0): no extra tyre evaluation; always > 0, so that a sliding
                # wheel, or a vehicle sliding to rest, cannot overshoot zero slip speed in the
                # linearly implicit step. With relaxation the tyre's slip moves with the
                # kinematic slip by the low-speed weight W and with the lag state by 1 - W
                # (eq. 2); the lag rows add -V_den/sigma and the kinematic slip's pull
                # (WheelLags.jacobian_entries)
                c_kappa = self._stiffness_per_load[i][0] * bk.fmax(loads[i], 0.0)
                has_slip = bk.abs(tyre_kappas[i]) > 1e-4
                slope = bk.where(has_slip,
                                 forces[i][0] / bk.where(has_slip, tyre_kappas[i], 1.0),
                                 c_kappa)
                slope = bk.fmax(slope, 0.0)
                xi, yi = self.corner_x_m[i], self.corner_y_m[i]
                hub_x = vx - yaw_rate * yi
                hub_y = vy + yaw_rate * xi
                wheel_x = cos_d[i] * hub_x + sin_d[i] * hub_y
                den_slope = bk.where(bk.abs(wheel_x) > v0, bk.sign(wheel_x), wheel_x / v0)
                dkappa = -(1.0 + kappas[i] * den_slope) / v_dens[i]
                wheel = s.index(WHEEL_SPEED_STATES[i])
                # d kappa_i / d (vx, vy, r, omega_i)
                grad: tuple = ((s.vx_m_s, dkappa * cos_d[i]), (s.vy_m_s, dkappa * sin_d[i]),
                        (s.yaw_rate_rad_s, dkappa * (sin_d[i] * xi - cos_d[i] * yi)),
                        (wheel, R / v_dens[i]))
                # d rhs / d kappa_i (through Fx_i in the wheel frame)
                effect = ((s.vx_m_s, slope * cos_d[i] / m), (s.vy_m_s, slope * sin_d[i] / m),
                          (s.yaw_rate_rad_s, slope * (xi * sin_d[i] - yi * cos_d[i]) / Iz),
                          (wheel, -slope * R / Iw))
                weight = 1.0
                if lag is not None:
                    gradients.append(grad)
                    weight = lag.weights[i]
                    grad = tuple((col, weight * b) for col, b in grad) + (
                        (s.index(KAPPA_LAG_STATES[i]), 1.0 - weight),)
                for row, a in effect:
                    for col, b in grad:
                        entries.append((row, col, a * b))
                brake_secant = brake[i] / bk.sqrt(omegas[i] * omegas[i] + wb * wb)
                entries.append((wheel, wheel, -brake_secant / Iw))
                d_vy = d_vy - weight * c_alpha / (m * v_dens[i])
                d_r = d_r - weight * c_alpha * xi * xi / (Iz * v_dens[i])
            entries.append((s.vy_m_s, s.vy_m_s, d_vy))
            entries.append((s.yaw_rate_rad_s, s.yaw_rate_rad_s, d_r))
            if lag is not None:
                entries.extend(lag.jacobian_entries(gradients))

        if outputs:
            if self.load_transfer:
                # the accelerations the loads were solved for vs those the final forces give
                lon = self.transfer_x[2]
                lateral_transfer = self.transfer_y[1] + self.transfer_y[3]
                ax_used = ((loads[2] - static[2]) + (loads[3] - static[3])) / (2.0 * lon)
                error = (ax_body - ax_used) ** 2
                if not is_zero(lateral_transfer):
                    ay_used = ((loads[1] - static[1]) - (loads[0] - static[0])
                               + (loads[3] - static[3]) - (loads[2] - static[2])) / (
                        2.0 * lateral_transfer)
                    error = error + (ay_body - ay_used) ** 2
                residual = bk.sqrt(error)
            else:
                residual = 0.0 * vx
            o = named_outputs(
                bk, vx, vy, yaw_rate, ax_body, ay_body, steer,
                {"front": (0.5 * (tyre_alphas[0] + tyre_alphas[1]), loads[0] + loads[1],
                           forces[0][0] + forces[1][0], forces[0][1] + forces[1][1]),
                 "rear": (0.5 * (tyre_alphas[2] + tyre_alphas[3]), loads[2] + loads[3],
                          forces[2][0] + forces[3][0], forces[2][1] + forces[3][1])},
                drag, rolling, residual, extra=(("rear_steer_angle_rad", rear_steer),))
            angles = ([commanded[i] + loop.steer[i] for i in range(4)] if chassis.steers
                      else list(commanded))
            o.update(self._chassis_outputs(steer, angles, roll_used, memo, loop, forces, bk,
                                           roll_acceleration if dynamic_roll else None))
            for i, corner in enumerate(CORNERS):
                o[f"wheel_steer_angle_{corner}_rad"] = angles[i]
                o[f"wheel_load_{corner}_n"] = loads[i]
                o[f"slip_ratio_{corner}"] = tyre_kappas[i]
                o[f"slip_angle_{corner}_rad"] = tyre_alphas[i]
                o[f"tyre_force_x_{corner}_n"] = forces[i][0]
                o[f"tyre_force_y_{corner}_n"] = forces[i][1]
                o[f"aligning_torque_{corner}_n_m"] = forces[i][2]
                o[f"brake_friction_torque_{corner}_n_m"] = brake_torque[i]
                o[f"drive_torque_{corner}_n_m"] = drive[i]
            if lag is not None:
                o.update(lag.outputs(kappas, alphas))
        warm = warm_start(loads, memo["accelerations"], loop.steer, chassis)
        return Evaluation(derivative, o, entries, warm)

    def _roll_acceleration(self, lateral_force, roll_angle, roll_rate):
        """d(roll rate)/dt [rad/s^2] of the roll degree of freedom (vehicle.suspension):
        (I - m h'^2) phi'' = h' sum F_y + (m g h' - K_phi) phi - c_phi phi' (the inertia about
        the roll axis less the CG's share, the CG's lateral acceleration being the roll axis's
        minus h' phi'')."""
        return roll_dynamics(self.params, lateral_force, roll_angle, roll_rate)

    def _chassis_outputs(self, steer, angles, roll, memo, loop, forces, bk, roll_acceleration):
        """The chassis's named outputs (vehicle.model.CornerChassis.outputs and the angles)."""
        chassis = self.chassis
        o = {"steering_wheel_angle_rad": self.params.steering.ratio * steer,
             "road_wheel_angle_front_rad": 0.5 * (angles[0] + angles[1]),
             "roll_angle_rad": roll + 0.0 * steer}
        if roll_acceleration is not None:
            o["roll_acceleration_rad_s2"] = roll_acceleration
        steers = loop.steer if chassis.steers else [0.0 * steer] * 4
        o.update(chassis.outputs(roll + 0.0 * steer, steers, forces, CORNERS, bk))
        for i, corner in enumerate(CORNERS):
            o[f"camber_{corner}_rad"] = memo["cambers"][i] + 0.0 * steer
        return o

    # ------------------------------------------------------------------ commands
    def wheel_torques(self, longitudinal_force: ArrayLike) -> tuple[tuple, tuple]:
        """(drive torques (4), brake torques (4)) [N m] for a total longitudinal force command [N]
        (> 0 drive by the drive layout, < 0 brake by the brake balance; the brake-balance
        helper): the drive and brake forces of :func:`vehicle.model.command_split` (with
        command_blend_n = w > 0 the same outside |F| < w, twice differentiable at F = 0) times
        the wheel radius. Works on floats, numpy arrays and CasADi expressions."""
        p = self.params
        bk = _backend.select(longitudinal_force)
        if bk is _backend.MATH:
            bk = _backend.NUMPY
        R = p.wheel_radius_m
        drive, brake = command_split(longitudinal_force, self.command_blend_n, bk)
        drive, brake = drive * R, brake * R
        df, bf = p.drive_front_share, p.brake_front_fraction
        drive_t = (0.5 * df * drive, 0.5 * df * drive, 0.5 * (1 - df) * drive,
                   0.5 * (1 - df) * drive)
        brake_t = (0.5 * bf * brake, 0.5 * bf * brake, 0.5 * (1 - bf) * brake,
                   0.5 * (1 - bf) * brake)
        return drive_t, brake_t

    @property
    def smooth_commands(self) -> bool:
        """True when the command's brake/drive split is smoothed (command_blend_n > 0; see
        :func:`two_track`)."""
        return self.command_blend_n > 0.0

    def control(self, steer_angle: ArrayLike, longitudinal_force: ArrayLike,
                rear_steer_angle: ArrayLike = 0.0) -> ArrayLike:
        """Inputs from the high-level command (road-wheel steer [rad], total longitudinal tyre
        force [N], rear steer [rad]); numpy arrays broadcast and stack along the first axis,
        CasADi expressions give a column. A numeric steer beyond max_steer_rad or a non-finite
        numeric argument raises VehicleError."""
        if any(_backend.is_symbolic(v) for v in (steer_angle, longitudinal_force,
                                                 rear_steer_angle)):
            import casadi
            drive, brake = self.wheel_torques(longitudinal_force)
            return casadi.vertcat(steer_angle, rear_steer_angle, *drive, *brake)
        check_finite("steer_angle", steer_angle, "rad")
        check_finite("longitudinal_force", longitudinal_force, "N")
        check_finite("rear_steer_angle", rear_steer_angle, "rad")
        steer, force, rear = np.broadcast_arrays(np.asarray(steer_angle, dtype=float),
                                                 np.asarray(longitudinal_force, dtype=float),
                                                 np.asarray(rear_steer_angle, dtype=float))
        self.params.check_steer(steer)
        self.params.check_steer(rear)
        drive, brake = self.wheel_torques(force)
        return np.stack([steer, rear, *np.broadcast_arrays(*drive, *brake)])

    def longitudinal_command(self, u: ArrayLike) -> ArrayLike:
        """The total longitudinal force command [N] that control() turned into u."""
        u = np.asarray(u, dtype=float)
        R = self.params.wheel_radius_m
        drive = u[list(self.inputs.indices(*DRIVE_TORQUE_INPUTS))].sum(axis=0)
        brake = u[list(self.inputs.indices(*BRAKE_TORQUE_INPUTS))].sum(axis=0)
        return (drive - brake) / R

    def kinematic_state(self, speed_m_s: ArrayLike, yaw_rate_rad_s: ArrayLike = 0.0
                        ) -> np.ndarray:
        """The state (n,) or (n, M) rolling without slip at forward speed speed_m_s [m/s] and
        yaw rate [rad/s]: every wheel at the speed of its hub, omega_i = (vx - r y_i) / R."""
        x = super().kinematic_state(speed_m_s, yaw_rate_rad_s)
        s = self.states
        for name, y in zip(WHEEL_SPEED_STATES, self.corner_y_m):
            x[s.index(name)] = (x[s.vx_m_s] - x[s.yaw_rate_rad_s] * y) / self.params.wheel_radius_m
        return x

    def straight_running(self, speed_m_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(x0, u0): straight running at speed_m_s with the drive balancing the resistances and
        every wheel at its equilibrium slip: an equilibrium of every dynamic state (solved for
        the four wheel speeds and the force command together). speed_m_s [m/s]: finite, > 0."""
        speed = check_speed(speed_m_s)
        R = self.params.wheel_radius_m
        base = self.kinematic_state(speed)
        # unknowns: the four wheel speeds' offsets from rolling [rad/s], the lag states (with
        # relaxation: the kinematic slips) and the force command [N]
        lags = LAG_STATES if self.relaxation == "on" else ()
        unknown = Layout(WHEEL_SPEED_STATES + lags + ("longitudinal_force_n",), "unknown")
        wheels = list(self.states.indices(*WHEEL_SPEED_STATES, *lags))
        offsets = list(unknown.indices(*WHEEL_SPEED_STATES, *lags))
        index = [self.states.vx_m_s] + wheels
        scale = np.array([1.0] + [self.params.wheel_inertia_kg_m2 / R] * len(WHEEL_SPEED_STATES)
                         + [1.0] * len(lags))
        resist = -float(self.rhs(base, self.control(0.0, 0.0))[self.states.vx_m_s]) \
            * self.params.mass_kg

        def state(z):
            x = base.copy()
            x[wheels] = base[wheels] + z[offsets]
            return x

        def residual(z):
            return self.rhs(state(z), self.control(0.0, z[unknown.longitudinal_force_n])
                            )[index] * scale

        solution = optimize.root(residual, unknown.vector(longitudinal_force_n=resist),
                                 method="hybr", options={"xtol": 1e-13})
        if not np.max(np.abs(residual(solution.x))) <= 1e-8:
            raise VehicleError(f"straight running at {speed:g} m/s not found: "
                               f"{solution.message}")
        return state(solution.x), self.control(0.0, solution.x[unknown.longitudinal_force_n])


def two_track(params: VehicleParameters | str, **options: Any) -> TwoTrack:
    """The two-track model of a vehicle (VehicleParameters or a name/path for vehicle.load).

    options: low_speed_m_s (slip regularisation width, default 0.5 m/s), brake_hold_speed_rad_s
    (brake friction regularisation, default 0.05 rad/s), load_transfer (default True),
    load_transfer_iterations (default 2), aligning_torque (default True: the tyres' aligning
    torques act on the yaw moment and the compliance steer), roll ("quasi_static", the default,
    or "dynamic": the roll degree of freedom), relaxation ("off", the default, or "on": the
    transient tyre, vehicle.relaxation: each wheel's lagged slips kappa_lag_*, alpha_lag_*_rad
    as states, the tyre forces at them); command_blend_n (default 0: the command as described
    in :meth:`TwoTrack.wheel_torques`), the smoothing an optimiser needs: the brake/drive split
    of the force command F, whose slope jumps at F = 0 (the drive layout's shares driving, the
    brake balance's braking), blended twice differentiably over |F| < command_blend_n [N]: the
    drive force max_w(F) (vehicle.model.command_split), the brake force
    max_w(F) - F, so that both overlap by at most 0.1875 w at F = 0 and sum to F exactly
    (scenarios.ocp.models).
    """
    from vehicle.parameters import load
    return TwoTrack(load(params), **options)
