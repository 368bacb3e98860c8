"""The single-track (bicycle) model: vx, vy, yaw rate and the path; the tyres at each axle.

States ``vx_m_s, vy_m_s, yaw_rate_rad_s, x_m, y_m, yaw_angle_rad`` (body axes ISO 8855, the path in
the earth frame; with ``roll="dynamic"`` also ``roll_angle_rad, roll_rate_rad_s`` before the
path); inputs ``steer_angle_rad`` (the steering-wheel angle on the road-wheel basis, delta_H / i:
with a rigid steering and no compliance it is the front road-wheel angle) and
``longitudinal_force_n`` (total longitudinal tyre force command, > 0 drive, < 0 brake), split
between the axles by the drive layout (driving) and the brake balance (braking).

Equations (planar rigid body, body axes; the sums over each axle's tyres, delta_i the steer of
tyre i):

    m (dvx/dt - vy r) = sum_i (Fx_i cos(delta_i) - Fy_i sin(delta_i)) + F_drag + F_roll
    m (dvy/dt + vx r) = sum_i (Fx_i sin(delta_i) + Fy_i cos(delta_i))
    Iz dr/dt          = a (front axle's body y force) - b (rear's) + sum_i Mz_i

**The tyres of an axle.** Each axle carries two tyres, both at the axle's centre (one track)
and at the axle's kinematic slip, the static camber mirrored (+gamma left, -gamma right; their
camber forces cancel in straight running). With ``lateral_load_transfer=True`` (the default)
they carry Fz/2 -+ dFz(a_y), the lateral load transfer of the two-track
(vehicle.suspension.lateral_load_transfer_coefficients_n_per_m_s2), so that the bicycle's limit
agrees with the two-track's; False keeps one load Fz/2 for both (the single-track before issue
12). Quasi-static longitudinal load transfer Fzf = m g b/L - m h a_x / L (Fzr the complement),
solved with the accelerations as described in :mod:`vehicle.model`.

**Chassis** (``params.chassis``, ``params.steering``: vehicle.suspension, vehicle.steering;
:class:`vehicle.chassis.CornerChassis`): each tyre's camber follows the roll angle (roll camber),
its steer the commanded steer plus static toe, roll steer, its own lateral-force and
aligning-torque compliance steer and, at the front, the steering system's wind-up under the
kingpin moments of both front tyres. The roll angle is quasi-static (m h' a_y / (K_phi - m g
h'), ``roll="quasi_static"``, the default) or a degree of freedom (``roll="dynamic"``, see
vehicle.chassis.roll_dynamics, the load transfer then through the roll moment). A rigid chassis
(``params.rigid()``) without lateral load transfer is the model before issue 12, evaluated by
the same code as then.

**Longitudinal force to slip** (there are no wheel-spin states). Each tyre's slip ratio is the one
that gives the commanded longitudinal force (half the axle's share) in *pure* slip, from the
tyre's own inverse ``t.slip_ratio_for_force`` (tyre.Tyre: a closed form where the tyre model has
one, e.g. eq. (5) for the 1987 tyre with commands beyond its peak D held at 0.999 D; a fixed
number of safeguarded Newton steps on its pure-slip force otherwise, e.g. an MF 6.x ``.tir``
tyre, a command beyond the peak ending at the peak's slip). The tyre's
*combined* model (eqs. 14-30) is then evaluated at that kappa and the tyre's slip angle: in
cornering the delivered longitudinal force falls below the command and the side force is reduced,
as the paper's combined model prescribes for a given slip ratio. Outputs report both.
For an optimiser (``command_blend_n``, ``command_hold_from``; off by default, used by
scenarios.ocp.models), two kinks of this chain are smoothed: the split's slope jumps at F = 0
(front share f driving, b braking), so F_front = b F + (f - b) max_w(F), max_w the C2 quartic
blend of max(F, 0) over |F| < w (vehicle.model.command_split), equal outside it; and a wheel's
command beyond r0 of its tyre's peak |Fx0| is eased by a tanh (vehicle.chassis.soft_clamp) to
stay below COMMAND_HOLD_LIMIT (0.999) of it, so that the tyre's own hold is never reached.

**Transient tyre** (``relaxation="on"``, nonlinear model only; vehicle.relaxation): each tyre's
lagged slips ``kappa_lag_*``, ``alpha_lag_*_rad`` are states, first-order lags over the tyre's
relaxation lengths of its slip angle and of the slip ratio that gives its share of the command;
the tyre is evaluated at them (the kinematic slips below 1 m/s), so its forces lag by sigma/V.

``aligning_torque`` (default: True for the nonlinear model, False for the linear one) adds the
tyres' aligning torques to the yaw moment and to the compliance steer (the linear model:
Mz = N alpha with the tyre pair's aligning stiffness N at zero slip).

``linear=True``: per axle Fy = C_alpha alpha + the camber force of the roll camber + the
first-order effect of the lateral load transfer on the mirrored static settings, Mz likewise
(the linearisation of vehicle.understeer_budget.linear_understeer_budget, whose closed form is
then this model's exact understeer gradient), with the cornering and aligning stiffnesses of
the tyre pair (derivative at zero slip at the static axle load and static camber), small-angle
kinematics alpha_f = delta + Delta_f - (vy + a r)/vx, alpha_r = Delta_r - (vy - b r)/vx, the axle's
mean steer correction Delta (vehicle.suspension.axle_steer_correction_rad and the steering
compliance) solved in closed form, the longitudinal command applied directly; with a rigid
chassis the closed forms of the steady state hold exactly: r/delta = (vx/L) / (1 + K vx^2 / L),
K = m/L (b/C_af - a/C_ar) (understeer gradient, rad per m/s^2).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import optimize

from tyre import backend as _backend
from tyre.mf87 import FORCE_RATIO_MAX
from tyre.typing import ArrayLike, Backend

from vehicle import suspension as sus
from vehicle import understeer_budget
from vehicle.chassis import soft_clamp
from vehicle.errors import VehicleError
from vehicle.model import (LOOP_ACCELERATION_LIMIT_M_S2, ROLL_STATES, CornerChassis, Evaluation,
                           Model, SteerLoop, bounded_guess, check_command_blend, check_command_hold,
                           check_finite, check_roll_model, check_speed, command_split, cos_sin,
                           derivative_at_zero, is_zero, named_outputs, path_rates, roll_dynamics,
                           slip_speed, solve_wheel_loads, warm_start, wheel_sum)
from vehicle.relaxation import LAG_STATES, WheelLags, check_model, with_lag_states

if TYPE_CHECKING:
    from vehicle.parameters import VehicleParameters

CORNERS = ("fl", "fr", "rl", "rr")
# command_hold_from: a wheel's command is held below this fraction of its tyre's peak |Fx0|
# (below the 1987 tyre's own hold, tyre.mf87.FORCE_RATIO_MAX)
COMMAND_HOLD_LIMIT = FORCE_RATIO_MAX


class SingleTrack(Model):
    """Single-track model (see the module docstring). Build it with :func:`single_track`."""

    state_names: tuple[str, ...] = ("vx_m_s", "vy_m_s", "yaw_rate_rad_s", "x_m", "y_m",
                                    "yaw_angle_rad")
    input_names = ("steer_angle_rad", "longitudinal_force_n")

    def __init__(self, params: VehicleParameters, linear: bool = False,
                 low_speed_m_s: float = 0.5, load_transfer: bool = True,
                 load_transfer_iterations: int = 2, aligning_torque: bool | None = None,
                 lateral_load_transfer: bool = True, roll: str = "quasi_static",
                 relaxation: str = "off", command_blend_n: float = 0.0,
                 command_hold_from: float | None = None):
        roll = check_roll_model(roll, params)
        self.command_blend_n = check_command_blend(command_blend_n)
        self.command_hold_from = check_command_hold(command_hold_from, COMMAND_HOLD_LIMIT)
        self.relaxation = check_model(relaxation)
        if self.relaxation == "on" and linear:
            raise VehicleError("relaxation = 'on' needs the nonlinear single-track (linear="
                               "False): the linear one has no tyres whose slips could lag")
        # roll="dynamic": two more dynamic states; relaxation="on": the eight lag states
        self.state_names = with_lag_states(
            ("vx_m_s", "vy_m_s", "yaw_rate_rad_s") + (ROLL_STATES if roll == "dynamic" else ()),
            self.path_state_names, self.relaxation)
        super().__init__(params)
        self.aligning_torque = (not linear) if aligning_torque is None else bool(aligning_torque)
        if not low_speed_m_s > 0.0:
            raise VehicleError(f"low_speed_m_s = {low_speed_m_s!r} m/s; expected > 0 m/s")
        if int(load_transfer_iterations) < 1:
            raise VehicleError(f"load_transfer_iterations = {load_transfer_iterations!r}; "
                               f"expected an integer >= 1")
        self.linear = bool(linear)
        self.low_speed_m_s = float(low_speed_m_s)
        self.load_transfer = bool(load_transfer)
        self.lateral_load_transfer = bool(lateral_load_transfer) and self.load_transfer
        self.load_transfer_iterations = int(load_transfer_iterations)
        self.roll = roll
        self.name = ("single_track_linear" if linear else "single_track") + (
            "_roll" if roll == "dynamic" else "")
        p = params
        self._tyre_objects = (p.tyre_front, p.tyre_rear)
        # each axle's (left, right) tyre as mounted on its side (p.corner_tyres: a .tir tyre
        # measured on one side is mirrored on the other); the same object for a tyre without side
        corners = p.corner_tyres
        self._tyre = tuple((corners[2 * j].forces_unchecked, corners[2 * j + 1].forces_unchecked)
                           for j in range(2))
        self._same_pair = tuple(corners[2 * j] is corners[2 * j + 1] for j in range(2))
        self._camber = (p.static_camber_front_rad, p.static_camber_rear_rad)
        self.cornering_stiffness_front_n_per_rad, self.cornering_stiffness_rear_n_per_rad = (
            self._axle_cornering_stiffness(0), self._axle_cornering_stiffness(1))
        self.aligning_stiffness_front_n_m_per_rad, self.aligning_stiffness_rear_n_m_per_rad = (
            self._axle_cornering_stiffness(0, 2), self._axle_cornering_stiffness(1, 2))
        sf, sr = p.static_wheel_loads_n
        self.static_loads_n = (sf, sf, sr, sr)
        self._wheel_tyres = corners
        self.chassis = CornerChassis(p, self._wheel_tyres, self.static_loads_n,
                                     self.aligning_torque, roll)
        L, h = p.wheelbase_m, p.cg_height_m
        lon = 0.5 * p.mass_kg * h / L
        self.transfer_x = (-lon, -lon, lon, lon)
        if roll == "dynamic":   # the roll-centre part; the elastic part follows the roll states
            lat_f, lat_r = sus.lateral_load_transfer_n(p, p.chassis, 1.0, 0.0)
        else:
            lat_f, lat_r = sus.lateral_load_transfer_coefficients_n_per_m_s2(p, p.chassis)
        if not self.lateral_load_transfer:
            lat_f = lat_r = 0.0
        self.transfer_y = (-lat_f, lat_f, -lat_r, lat_r)
        self._roll_lever_m = sus.roll_lever_arm_m(p)
        # the model before issue 12: one tyre pair per axle, rigid chassis, no lateral transfer
        self.tyre_pairs = (not self.lateral_load_transfer and not self.chassis.steers
                           and not self.chassis.cambers_roll and roll == "quasi_static")
        if self.linear:
            self._linear = self._linear_coefficients()

    # ------------------------------------------------------------------ commands to slip
    @property
    def smooth_commands(self) -> bool:
        """True when the command's split or its hold is smoothed (command_blend_n > 0 or
        command_hold_from set; see :func:`single_track`)."""
        return self.command_blend_n > 0.0 or self.command_hold_from is not None

    def _slip_ratio(self, t, command, load, bk):
        """The slip ratio of tyre t for a wheel's command [N] at its load [N] (the tyre's pure-
        slip inverse); with command_hold_from = r0 a command beyond r0 of the tyre's peak |Fx0|
        first passes soft_clamp to below COMMAND_HOLD_LIMIT of it (the same below r0, twice
        differentiable at r0)."""
        r0 = self.command_hold_from
        if r0 is not None:
            peak = t.peak_longitudinal_force(bk.fmax(load, 1.0))
            command = peak * soft_clamp(command / peak, r0, COMMAND_HOLD_LIMIT - r0, bk)
        return t.slip_ratio_for_force(command, load, bk)

    # ------------------------------------------------------------------ tyre pair of an axle
    def _axle_cornering_stiffness(self, axle, component=1):
        """d(Fy of the axle's two tyres)/d(alpha) at alpha = 0, static load, static camber [N/rad]
        (component=2: the aligning torque's slope, N m/rad)."""
        fz = self.params.static_wheel_loads_n[axle]
        left, right = self._tyre[axle]
        gamma = self._camber[axle]
        bk = self._coefficient_backend

        def side_force(alpha):
            return (left(0.0, alpha, fz, gamma, bk)[component]
                    + right(0.0, alpha, fz, -gamma, bk)[component])
        return derivative_at_zero(side_force)

    def _pair_forces(self, axle, slips, fz_axle, bk):
        """(Fx, Fy, Mz) of the axle's two tyres (camber mirrored) in the wheel frame, each at its
        own slips: ((kappa_left, alpha_left), (kappa_right, alpha_right)) (the lagged ones)."""
        left, right = self._tyre[axle]
        gamma = self._camber[axle]
        fz = 0.5 * fz_axle
        (k1, a1), (k2, a2) = slips
        fx1, fy1, mz1 = left(k1, a1, fz, gamma, bk)
        fx2, fy2, mz2 = right(k2, a2, fz, -gamma, bk)
        return fx1 + fx2, fy1 + fy2, mz1 + mz2

    def _axle_forces(self, axle, kappa, alpha, fz_axle, bk):
        """(Fx, Fy, Mz) of the axle's two tyres (camber mirrored) in the wheel frame."""
        left, right = self._tyre[axle]
        gamma = self._camber[axle]
        fz = 0.5 * fz_axle
        if (self._same_pair[axle] and isinstance(gamma, (int, float))
                and gamma == 0.0):   # parameters, not state values: one tyre, twice
            fx, fy, mz = left(kappa, alpha, fz, 0.0, bk)
            return 2.0 * fx, 2.0 * fy, 2.0 * mz
        fx1, fy1, mz1 = left(kappa, alpha, fz, gamma, bk)
        fx2, fy2, mz2 = right(kappa, alpha, fz, -gamma, bk)
        return fx1 + fx2, fy1 + fy2, mz1 + mz2

    @property
    def tyre_stiffnesses(self) -> tuple:
        """(front, rear) vehicle.suspension.TyreStiffnesses of one tyre of each axle as the
        linear model uses them (its cornering and aligning stiffnesses are half the pair's)."""
        return self._linear_tyres

    def _linear_coefficients(self):
        """The linear model's per-axle coefficients (module docstring; the closed form of
        vehicle.understeer_budget.linear_understeer_budget written for a time step)."""
        import dataclasses
        p, ch, st = self.params, self.params.chassis, self.params.steering
        tyres = []
        for j, t in enumerate(sus.axle_tyre_stiffnesses(p)):
            c = (self.cornering_stiffness_front_n_per_rad,
                 self.cornering_stiffness_rear_n_per_rad)[j]
            n = (self.aligning_stiffness_front_n_m_per_rad,
                 self.aligning_stiffness_rear_n_m_per_rad)[j]
            tyres.append(dataclasses.replace(t, cornering_stiffness_n_per_rad=0.5 * c,
                                             aligning_stiffness_n_m_per_rad=0.5 * n))
        self._linear_tyres = tuple(tyres)
        G = sus.roll_gradient_rad_per_m_s2(p, ch) if self.roll == "quasi_static" else 0.0
        coefficients = []
        for j, (name, t) in enumerate(zip(sus.AXLES, tyres)):
            ax = ch.axle(name)
            # the tyre pair's stiffnesses, the left wheel's static slip angle (toe yielded by
            # its own compliance), the axle force and moment per N of the right wheel's load gain
            axle = understeer_budget.linear_axle(ch, name, t, self.aligning_torque)
            static_alpha = axle["static_alpha"]
            per_load_y, per_load_m = ((axle["per_load_y"], axle["per_load_m"])
                                      if self.lateral_load_transfer else (0.0, 0.0))
            sign = sus.UNDERSTEER_STEER_SIGN[name]
            per_force = sign * ax.lateral_force_compliance_steer_rad_per_n
            per_moment = -0.5 * sign * ax.aligning_torque_compliance_steer_rad_per_n_m
            if name == "front":
                per_force = per_force - st.compliance_rad_per_n_m * st.mechanical_trail_m
                per_moment = per_moment + st.compliance_rad_per_n_m
            coefficients.append(dict(
                C=axle["C"], N=axle["N"],
                camber_force=-axle["Cg"] * ax.roll_camber_rad_per_rad,
                camber_moment=-axle["Ng"] * ax.roll_camber_rad_per_rad,
                per_load_y=per_load_y, per_load_m=per_load_m,
                steer_per_roll=sign * ax.roll_steer_rad_per_rad,
                per_force=per_force, per_moment=per_moment, transfer=self.transfer_y[2 * j + 1],
                G=G, static_alpha=static_alpha, static_camber=self._camber[j],
                roll_camber=ax.roll_camber_rad_per_rad,
                suspension_per_force=sign * ax.lateral_force_compliance_steer_rad_per_n,
                suspension_per_moment=(-0.5 * sign
                                       * ax.aligning_torque_compliance_steer_rad_per_n_m),
                wheel_slopes=(t.cornering_stiffness_n_per_rad, t.camber_stiffness_n_per_rad,
                              -0.5 * per_load_y)))
        return coefficients

    def budget_tyre_slopes(self, values: Any) -> list | None:
        """Per corner (dF_y/dalpha, dF_y/dgamma, dF_y/dF_z) of the tyres as this model has them
        (vehicle.understeer_budget.of_model): the linear model's own coefficients (its wheels'
        load sensitivity the first-order effect on the mirrored static settings, + on the left
        wheel); None for the nonlinear model (the tyres' own slopes at their operating point)."""
        if not self.linear:
            return None
        out = []
        for k in range(4):
            c, cg, cz = self._linear[k // 2]["wheel_slopes"]
            out.append((c, cg, cz if k % 2 == 0 else -cz))
        return out

    def _linear_corners(self, ay, roll_angle, load_offsets, alphas, forces, moments, vx):
        """The linear model's per-corner outputs: the loads with the lateral transfer it
        represents, each wheel's slip (the axle's plus the left wheel's static slip, mirrored),
        camber and steer parts, half the axle's aligning torque."""
        st = self.params.steering
        out = {}
        for j, (q, axle) in enumerate(zip(self._linear, ("front", "rear"))):
            gain = q["transfer"] * ay + (0.0 if self.roll == "quasi_static" else load_offsets[j])
            static = 0.5 * self.params.static_axle_loads_n[j]
            for side, sigma, corner in ((0, 1.0, "fl" if j == 0 else "rl"),
                                        (1, -1.0, "fr" if j == 0 else "rr")):
                out[f"wheel_load_{corner}_n"] = static - sigma * gain
                out[f"slip_angle_{corner}_rad"] = alphas[j] + sigma * q["static_alpha"]
                out[f"camber_{corner}_rad"] = (sigma * q["static_camber"]
                                               - q["roll_camber"] * roll_angle + 0.0 * vx)
                out[f"aligning_torque_{corner}_n_m"] = 0.5 * moments[j]
                out[f"roll_steer_{corner}_rad"] = q["steer_per_roll"] * roll_angle + 0.0 * vx
                out[f"lateral_force_compliance_steer_{corner}_rad"] = (
                    q["suspension_per_force"] * forces[j])
                out[f"aligning_torque_compliance_steer_{corner}_rad"] = (
                    q["suspension_per_moment"] * moments[j])
        out["steering_compliance_steer_rad"] = st.compliance_rad_per_n_m * (
            moments[0] - st.mechanical_trail_m * forces[0])
        return out

    def _linear_axles(self, kinematic, roll_angle, load_offsets, bk):
        """(a_y [m/s^2], per axle (alpha, Delta, Y, M)) of the linear model: everything linear
        in a_y, solved in closed form (module docstring). roll_angle None: quasi-static."""
        parts = []
        for j, q in enumerate(self._linear):
            if roll_angle is None:     # quasi-static: phi = G a_y, load gain T a_y
                ya = q["camber_force"] * q["G"] + q["per_load_y"] * q["transfer"]
                ma = q["camber_moment"] * q["G"] + q["per_load_m"] * q["transfer"]
                ra = q["steer_per_roll"] * q["G"]
                yo = mo = ro = 0.0
            else:                      # the roll states: phi given, the elastic load gain
                ya, ma, ra = q["per_load_y"] * q["transfer"], q["per_load_m"] * q["transfer"], 0.0
                yo = q["camber_force"] * roll_angle + q["per_load_y"] * load_offsets[j]
                mo = q["camber_moment"] * roll_angle + q["per_load_m"] * load_offsets[j]
                ro = q["steer_per_roll"] * roll_angle
            u, w = q["per_force"], q["per_moment"]
            d = 1.0 - u * q["C"] - w * q["N"]
            # Delta = A a + B alpha_kinematic + E
            A = (ra + u * ya + w * ma) / d
            B = (u * q["C"] + w * q["N"]) / d
            E = (ro + u * yo + w * mo) / d
            parts.append((A, B, E, ya, ma, yo, mo))
        total_a = 0.0
        total_0 = 0.0
        for j, q in enumerate(self._linear):
            A, B, E, ya, ma, yo, mo = parts[j]
            total_a = total_a + q["C"] * A + ya
            total_0 = total_0 + q["C"] * ((1.0 + B) * kinematic[j] + E) + yo
        ay = total_0 / (self.params.mass_kg - total_a)
        axles = []
        for j, q in enumerate(self._linear):
            A, B, E, ya, ma, yo, mo = parts[j]
            delta = A * ay + B * kinematic[j] + E
            alpha = kinematic[j] + delta
            axles.append((alpha, delta, q["C"] * alpha + ya * ay + yo,
                          q["N"] * alpha + ma * ay + mo))
        return ay, axles

    # ------------------------------------------------------------------ equations
    def evaluate(self, xs: Sequence, us: Sequence, bk: Backend, *, outputs: bool = False,
                 stiffness: bool = False, wheel_loads: Sequence | None = None,
                 load_iterations: int | None = None) -> Evaluation:
        """The equations of the module docstring (the model contract: vehicle.model.Model)."""
        p = self.params
        s, i = self.states, self.inputs
        vx, vy, yaw_rate, yaw_angle = (xs[s.vx_m_s], xs[s.vy_m_s], xs[s.yaw_rate_rad_s],
                                       xs[s.yaw_angle_rad])
        steer, force = us[i.steer_angle_rad], us[i.longitudinal_force_n]
        m, a, b, L, h = (p.mass_kg, p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m,
                         p.cg_height_m)
        v0 = self.low_speed_m_s
        static_f, static_r = p.static_axle_loads_n
        dynamic_roll = self.roll == "dynamic"
        roll_angle = roll_rate = None
        offsets = (0.0, 0.0)
        if dynamic_roll:
            roll_angle, roll_rate = xs[s.roll_angle_rad], xs[s.roll_rate_rad_s]
            offsets = sus.lateral_load_transfer_n(p, p.chassis, 0.0, roll_angle, roll_rate)
            if not self.lateral_load_transfer:
                offsets = (0.0 * roll_angle, 0.0 * roll_angle)

        # the front axle's share: the drive layout's of the drive, the brake balance's of the brake
        drive, brake = command_split(force, self.command_blend_n, bk)
        command_f = p.drive_front_share * drive - p.brake_front_fraction * brake
        command_r = force - command_f
        drag = -0.5 * p.air_density_kg_m3 * p.drag_area_m2 * vx * bk.abs(vx)
        v_den_body = slip_speed(vx, v0, bk)
        rolling = -p.rolling_resistance_coefficient * m * p.gravity_m_s2 * vx / v_den_body
        external = drag + rolling
        cos_d, sin_d = cos_sin(steer, bk)
        vy_front = vy + a * yaw_rate
        vy_rear = vy - b * yaw_rate
        chassis_out = None
        lag, lag_rates = None, {}

        if self.linear:
            ay_lin, axles = self._linear_axles(
                (steer - vy_front / vx, -vy_rear / vx), roll_angle, offsets, bk)
            (alpha_f, delta_f, fy_f, mz_f), (alpha_r, delta_r, fy_r, mz_r) = axles
            fx_f, fx_r = command_f, command_r
            if not self.aligning_torque:
                mz_f, mz_r = 0.0 * vx, 0.0 * vx
            fx_body = force + external
            fy_body = fy_f + fy_r
            yaw_moment = a * fy_f - b * fy_r + mz_f + mz_r
            load_f, load_r = static_f + 0.0 * vx, static_r + 0.0 * vx
            kappa_f = kappa_r = 0.0 * vx
            residual = 0.0 * vx
            v_den_f = v_den_r = vx
            loads = [0.5 * load_f, 0.5 * load_f, 0.5 * load_r, 0.5 * load_r]
            wheel = None
            roll_used = (self._linear[0]["G"] * ay_lin if roll_angle is None else roll_angle)
            chassis_out = {"road_wheel_angle_front_rad": steer + delta_f,
                           "road_wheel_angle_rear_rad": delta_r}
            # per corner: the wheels this linear axle stands for (the budget reads them)
            corner_values = self._linear_corners(ay_lin, roll_used, offsets, (alpha_f, alpha_r),
                                                 (fy_f, fy_r), (mz_f, mz_r), vx)
            chassis_out.update(corner_values)
        elif self.tyre_pairs:
            vx_wheel_f = vx * cos_d + vy_front * sin_d
            vy_wheel_f = -vx * sin_d + vy_front * cos_d
            v_den_f = slip_speed(vx_wheel_f, v0, bk)
            v_den_r = v_den_body
            slips = {}
            alpha_f = bk.atan2(-vy_wheel_f, v_den_f)
            alpha_r = bk.atan2(-vy_rear, v_den_r)
            if self.relaxation == "on":     # each tyre of a pair with its own lag states
                lag = WheelLags(s, xs, [vx_wheel_f, vx_wheel_f, vx, vx], bk)

            def evaluate(load_f, load_r):
                kf = self._slip_ratio(p.tyre_front, 0.5 * command_f, 0.5 * load_f, bk)
                kr = self._slip_ratio(p.tyre_rear, 0.5 * command_r, 0.5 * load_r, bk)
                if lag is None:
                    ff = self._axle_forces(0, kf, alpha_f, load_f, bk)
                    fr = self._axle_forces(1, kr, alpha_r, load_r, bk)
                    return kf, kr, ff, fr
                kt, at = lag.tyre_slips((kf, kf, kr, kr), (alpha_f, alpha_f, alpha_r, alpha_r))
                slips["tyre"] = (kt, at)
                ff = self._pair_forces(0, ((kt[0], at[0]), (kt[1], at[1])), load_f, bk)
                fr = self._pair_forces(1, ((kt[2], at[2]), (kt[3], at[3])), load_r, bk)
                return kf, kr, ff, fr

            transfer = m * h / L    # N per m/s^2 of longitudinal acceleration

            def evaluate_loads(loads, ax, ay):
                kf, kr, ff, fr = evaluate(loads[0], loads[1])
                slips["kappa"] = (kf, kr)
                body_x = [ff[0] * cos_d - ff[1] * sin_d, fr[0]]
                return (ff, fr), body_x, [0.0 * vx, 0.0 * vx]

            if self.load_transfer:
                axle_loads, (ff, fr), _, _ = solve_wheel_loads(
                    evaluate_loads, (static_f, static_r), (-transfer, transfer), (0.0, 0.0), m,
                    external + 0.0 * vx, 0.0, self.load_transfer_iterations
                    if load_iterations is None else load_iterations, bk,
                    guess_x=0.0 if wheel_loads is not None else bounded_guess(
                        (force + external) / m, bk),
                    start_loads=wheel_loads)
            else:
                axle_loads, ((ff, fr), _, _) = ((static_f, static_r),
                                                evaluate_loads((static_f, static_r), 0.0, 0.0))
            load_f, load_r = axle_loads[0] + 0.0 * vx, axle_loads[1] + 0.0 * vx
            kappa_f, kappa_r = slips["kappa"]
            if lag is not None:     # eq. (1) towards the axle's kinematic slips
                lag_rates = lag.rates(self._wheel_tyres, (0.5 * load_f, 0.5 * load_f,
                                                          0.5 * load_r, 0.5 * load_r),
                                      (kappa_f, kappa_f, kappa_r, kappa_r),
                                      (alpha_f, alpha_f, alpha_r, alpha_r),
                                      (v_den_f, v_den_f, v_den_r, v_den_r))
                lag_outputs = lag.outputs((kappa_f, kappa_f, kappa_r, kappa_r),
                                          (alpha_f, alpha_f, alpha_r, alpha_r))
                kt, at = slips["tyre"]      # the outputs: the tyres' (mean of each pair)
                kappa_f, kappa_r = 0.5 * (kt[0] + kt[1]), 0.5 * (kt[2] + kt[3])
                alpha_f, alpha_r = 0.5 * (at[0] + at[1]), 0.5 * (at[2] + at[3])
            (fx_f, fy_f, mz_f), (fx_r, fy_r, mz_r) = ff, fr
            if not self.aligning_torque:
                mz_f, mz_r = 0.0 * vx, 0.0 * vx
            fx_body = fx_f * cos_d - fy_f * sin_d + fx_r + external
            fy_body = fx_f * sin_d + fy_f * cos_d + fy_r
            yaw_moment = a * (fx_f * sin_d + fy_f * cos_d) - b * fy_r + mz_f + mz_r
            if self.load_transfer:
                residual = (static_f - fx_body / m * transfer) - load_f
                residual = residual / transfer
            else:
                residual = 0.0 * vx
            loads = [0.5 * load_f, 0.5 * load_f, 0.5 * load_r, 0.5 * load_r]
            wheel = None
            roll_used = 0.0 * vx
        else:
            (loads, wheel, fx_body, fy_body, yaw_moment, residual, v_den_f, v_den_r,
             roll_used) = self._four_tyres(vx, vy_front, vy_rear, steer, command_f, command_r,
                                           external, roll_angle, offsets, wheel_loads,
                                           load_iterations, force, yaw_rate, bk, xs)
            forces = wheel["forces"]
            lag, lag_rates = wheel["lag"], wheel["lag_rates"]
            lag_outputs = wheel["lag_outputs"]
            load_f, load_r = loads[0] + loads[1], loads[2] + loads[3]
            fx_f, fy_f = forces[0][0] + forces[1][0], forces[0][1] + forces[1][1]
            fx_r, fy_r = forces[2][0] + forces[3][0], forces[2][1] + forces[3][1]
            mz_f, mz_r = forces[0][2] + forces[1][2], forces[2][2] + forces[3][2]
            if not self.aligning_torque:
                mz_f, mz_r = 0.0 * vx, 0.0 * vx
            alpha_f = 0.5 * (wheel["alphas"][0] + wheel["alphas"][1])
            alpha_r = 0.5 * (wheel["alphas"][2] + wheel["alphas"][3])
            kappa_f = 0.5 * (wheel["kappas"][0] + wheel["kappas"][1])
            kappa_r = 0.5 * (wheel["kappas"][2] + wheel["kappas"][3])

        ax_body = fx_body / m
        ay_body = fy_body / m
        lateral = ay_body
        roll_rates = {}
        if dynamic_roll:
            roll_acceleration = roll_dynamics(p, fy_body, roll_angle, roll_rate)
            roll_rates = {"roll_angle_rad": roll_rate, "roll_rate_rad_s": roll_acceleration}
            lateral = ay_body + self._roll_lever_m * roll_acceleration   # the roll axis's
        dx, dy, dpsi = path_rates(vx, vy, yaw_rate, yaw_angle, bk)
        derivative = s.ordered(vx_m_s=ax_body + vy * yaw_rate, vy_m_s=lateral - vx * yaw_rate,
                               yaw_rate_rad_s=yaw_moment / p.yaw_inertia_kg_m2, x_m=dx, y_m=dy,
                               yaw_angle_rad=dpsi, **roll_rates, **lag_rates)
        entries = o = None
        if stiffness:
            if self.linear:
                c_f = self.cornering_stiffness_front_n_per_rad
                c_r = self.cornering_stiffness_rear_n_per_rad
            elif self.tyre_pairs:
                c_f = 2.0 * p.tyre_front.stiffnesses(0.5 * load_f, bk)[1]
                c_r = 2.0 * p.tyre_rear.stiffnesses(0.5 * load_r, bk)[1]
            else:
                c_f = (p.tyre_front.stiffnesses(loads[0], bk)[1]
                       + p.tyre_front.stiffnesses(loads[1], bk)[1])
                c_r = (p.tyre_rear.stiffnesses(loads[2], bk)[1]
                       + p.tyre_rear.stiffnesses(loads[3], bk)[1])
            if lag is not None:     # the tyres follow the kinematic slip by W (relaxation)
                c_f, c_r = lag.weights[0] * c_f, lag.weights[2] * c_r
            entries = [
                (s.vy_m_s, s.vy_m_s, -(c_f + c_r) / (m * bk.abs(v_den_f))),
                (s.yaw_rate_rad_s, s.yaw_rate_rad_s,
                 -(a * a * c_f + b * b * c_r) / (p.yaw_inertia_kg_m2 * bk.abs(v_den_r)))]
            if lag is not None:
                entries.extend(lag.jacobian_entries())
        if outputs:
            o = named_outputs(
                bk, vx, vy, yaw_rate, ax_body, ay_body, steer,
                {"front": (alpha_f, load_f, fx_f, fy_f), "rear": (alpha_r, load_r, fx_r, fy_r)},
                drag, rolling, residual,
                extra=(("longitudinal_force_command_n", force),
                       # each wheel's half of its axle's command, as the slip inversion gets it
                       ("longitudinal_force_command_fl_n", 0.5 * command_f + 0.0 * vx),
                       ("longitudinal_force_command_fr_n", 0.5 * command_f + 0.0 * vx),
                       ("longitudinal_force_command_rl_n", 0.5 * command_r + 0.0 * vx),
                       ("longitudinal_force_command_rr_n", 0.5 * command_r + 0.0 * vx),
                       ("slip_ratio_front", kappa_f),
                       ("slip_ratio_rear", kappa_r), ("aligning_torque_front_n_m", mz_f),
                       ("aligning_torque_rear_n_m", mz_r)))
            o["steering_wheel_angle_rad"] = p.steering.ratio * steer
            if lag is not None:
                o.update(lag_outputs)
            o["roll_angle_rad"] = roll_used + 0.0 * vx
            if dynamic_roll:
                o["roll_acceleration_rad_s2"] = roll_acceleration
            if wheel is None:
                for corner, axle_name in (("fl", "front"), ("fr", "front"), ("rl", "rear"),
                                          ("rr", "rear")):
                    o[f"wheel_load_{corner}_n"] = 0.5 * o[f"axle_load_{axle_name}_n"]
                    o[f"slip_angle_{corner}_rad"] = o[f"slip_angle_{axle_name}_rad"]
                    o[f"slip_ratio_{corner}"] = o[f"slip_ratio_{axle_name}"]
                    o[f"tyre_force_x_{corner}_n"] = 0.5 * o[f"tyre_force_x_{axle_name}_n"]
                    o[f"tyre_force_y_{corner}_n"] = 0.5 * o[f"tyre_force_y_{axle_name}_n"]
                    o[f"aligning_torque_{corner}_n_m"] = 0.5 * o[
                        f"aligning_torque_{axle_name}_n_m"]
                    sign = 1.0 if corner in ("fl", "rl") else -1.0
                    o[f"camber_{corner}_rad"] = sign * self._camber[
                        0 if axle_name == "front" else 1] + 0.0 * vx
                if chassis_out is None:
                    o["road_wheel_angle_front_rad"] = steer + 0.0 * vx
                    for corner in CORNERS:
                        o[f"wheel_steer_angle_{corner}_rad"] = (steer if corner[0] == "f"
                                                                else 0.0) + 0.0 * vx
                else:
                    o.update(chassis_out)          # the linear model's corners
                    for corner in CORNERS:
                        o[f"wheel_steer_angle_{corner}_rad"] = (
                            chassis_out["road_wheel_angle_front_rad"] if corner[0] == "f"
                            else chassis_out["road_wheel_angle_rear_rad"])
            else:
                angles = wheel["angles"]
                o["road_wheel_angle_front_rad"] = 0.5 * (angles[0] + angles[1])
                for k, corner in enumerate(CORNERS):
                    o[f"wheel_steer_angle_{corner}_rad"] = angles[k]
                    o[f"wheel_load_{corner}_n"] = loads[k]
                    o[f"slip_angle_{corner}_rad"] = wheel["alphas"][k]
                    o[f"slip_ratio_{corner}"] = wheel["kappas"][k]
                    o[f"tyre_force_x_{corner}_n"] = wheel["forces"][k][0]
                    o[f"tyre_force_y_{corner}_n"] = wheel["forces"][k][1]
                    o[f"aligning_torque_{corner}_n_m"] = wheel["forces"][k][2]
                    o[f"camber_{corner}_rad"] = wheel["cambers"][k] + 0.0 * vx
                steers = wheel["steer"] if self.chassis.steers else [0.0 * vx] * 4
                o.update(self.chassis.outputs(roll_used + 0.0 * vx, steers, wheel["forces"],
                                              CORNERS, bk))
        return Evaluation(derivative, o, entries,
                          [load_f, load_r] if wheel is None else wheel["warm"])

    def _four_tyres(self, vx, vy_front, vy_rear, steer, command_f, command_r, external,
                    roll_angle, offsets, wheel_loads, load_iterations, force, yaw_rate, bk,
                    xs):
        """Two tyres per axle, each at its own load, camber and steer (module docstring); with
        relaxation each at its lagged slips (memo "lag", "lag_rates", "lag_outputs")."""
        p = self.params
        m, v0 = p.mass_kg, self.low_speed_m_s
        chassis = self.chassis
        commanded = (steer, steer, 0.0 * vx, 0.0 * vx)
        hubs = ((vx, vy_front), (vx, vy_front), (vx, vy_rear), (vx, vy_rear))
        commands = (0.5 * command_f, 0.5 * command_f, 0.5 * command_r, 0.5 * command_r)

        front_cs = cos_sin(steer, bk)
        commanded_cs = [front_cs, front_cs, (1.0 + 0.0 * vx, 0.0 * vx), (1.0 + 0.0 * vx, 0.0 * vx)]

        def slips(cs):
            """cos, sin and (alpha, V_den) of each tyre."""
            out = []
            for k in range(4):
                c, sn = cs[k]
                hub_x, hub_y = hubs[k]
                v_den = slip_speed(c * hub_x + sn * hub_y, v0, bk)
                out.append((bk.atan2(-(-sn * hub_x + c * hub_y), v_den), v_den))
            return [c for c, _ in cs], [sn for _, sn in cs], out

        if not chassis.steers:
            fixed = slips(commanded_cs)
        memo: dict = {}
        lag = None
        if self.relaxation == "on":     # the transient tyre (vehicle.relaxation)
            lag = WheelLags(self.states, xs, [c * hub_x + sn * hub_y for (c, sn), (hub_x, hub_y)
                                              in zip(commanded_cs, hubs)], bk)
        loop, wheel_loads, warm_acceleration = SteerLoop.started(chassis, commanded_cs, hubs, v0,
                                                                 bk, wheel_loads, lag)

        def evaluate(loads, ax, ay):
            phi = roll_angle if roll_angle is not None else chassis.roll_angle_rad(ay)
            gammas = chassis.cambers(phi)
            if chassis.steers:
                cos_d, sin_d, wheel = slips(loop.frames(phi, gammas, loads))
                angles = [commanded[k] + loop.steer[k] for k in range(4)]
            else:
                cos_d, sin_d, wheel = fixed
                angles = commanded
            alphas = [w[0] for w in wheel]
            kappas = [self._slip_ratio(self._wheel_tyres[k], commands[k], loads[k], bk)
                      for k in range(4)]
            memo["kinematic"] = (kappas, alphas)
            if lag is not None:         # the slips the tyres answer (relaxation eq. 2)
                kappas, alphas = lag.tyre_slips(kappas, alphas)
            forces = [self._tyre[k // 2][k % 2](kappas[k], alphas[k], loads[k], gammas[k], bk)
                      for k in range(4)]
            body_x = [f[0] * cos_d[k] - f[1] * sin_d[k] for k, f in enumerate(forces)]
            body_y = [f[0] * sin_d[k] + f[1] * cos_d[k] for k, f in enumerate(forces)]
            memo.update(forces=forces, alphas=alphas, kappas=kappas, cambers=gammas, roll=phi,
                        angles=angles, v_dens=[w[1] for w in wheel], body=(body_x, body_y),
                        accelerations=(ax, ay))
            if chassis.steers:      # the load solve sees the forces of the next steer step
                body_x, body_y = loop.load_solve_forces(phi, forces, alphas, gammas, body_x,
                                                        body_y, cos_d, sin_d)
            return forces, body_x, body_y

        static = self.static_loads_n
        if roll_angle is not None:
            static = tuple(static[k] + (1.0 if k % 2 else -1.0) * offsets[k // 2]
                           for k in range(4))
        guess_y = bounded_guess(vx * yaw_rate, bk)
        guess_x = bounded_guess((force + external) / m, bk)
        if warm_acceleration is not None:
            guess_x, guess_y = warm_acceleration
        if self.load_transfer:
            loads, _, _, _ = solve_wheel_loads(
                evaluate, static, self.transfer_x, self.transfer_y, m, external + 0.0 * vx, 0.0,
                self.load_transfer_iterations if load_iterations is None else load_iterations,
                bk, guess_x=guess_x, guess_y=guess_y,
                start_loads=wheel_loads, lateral_sensitivity=loop.lateral_sensitivity(),
                acceleration_limit=LOOP_ACCELERATION_LIMIT_M_S2 if chassis.steers
                or chassis.cambers_roll else None)
        else:
            loads = [s_ + 0.0 * vx for s_ in static]
            evaluate(loads, 0.0 * vx, guess_y)
        body_x, body_y = memo["body"]
        fx_body = wheel_sum(body_x) + external
        fy_body = wheel_sum(body_y)
        a, b = p.cg_to_front_axle_m, p.cg_to_rear_axle_m
        yaw_moment = a * (body_y[0] + body_y[1]) - b * (body_y[2] + body_y[3])
        if self.aligning_torque:
            yaw_moment = yaw_moment + wheel_sum(f[2] for f in memo["forces"])
        if self.load_transfer:
            lon = self.transfer_x[2]
            ax_used = ((loads[2] - static[2]) + (loads[3] - static[3])) / (2.0 * lon)
            error = (fx_body / m - ax_used) ** 2
            lateral_transfer = self.transfer_y[1] + self.transfer_y[3]
            if not is_zero(lateral_transfer):
                ay_used = ((loads[1] - static[1]) - (loads[0] - static[0])
                           + (loads[3] - static[3]) - (loads[2] - static[2])) / (
                    2.0 * lateral_transfer)
                error = error + (fy_body / m - ay_used) ** 2
            residual = bk.sqrt(error)
        else:
            residual = 0.0 * vx
        v_dens = memo["v_dens"]
        memo["warm"] = warm_start(loads, memo["accelerations"], loop.steer, chassis)
        memo["steer"] = loop.steer
        memo["lag"], memo["lag_rates"], memo["lag_outputs"] = lag, {}, {}
        if lag is not None:             # eq. (1) towards the kinematic slips
            kinematic_kappas, kinematic_alphas = memo["kinematic"]
            memo["lag_rates"] = lag.rates(self._wheel_tyres, loads, kinematic_kappas,
                                          kinematic_alphas, v_dens)
            memo["lag_outputs"] = lag.outputs(kinematic_kappas, kinematic_alphas)
        return (loads, memo, fx_body, fy_body, yaw_moment, residual,
                0.5 * (v_dens[0] + v_dens[1]), 0.5 * (v_dens[2] + v_dens[3]), memo["roll"])

    # ------------------------------------------------------------------ commands
    def control(self, steer_angle: ArrayLike, longitudinal_force: ArrayLike,
                rear_steer_angle: ArrayLike = 0.0) -> ArrayLike:
        """Inputs (steer_angle_rad, longitudinal_force_n) from the high-level command.

        steer_angle: the steering-wheel angle on the road-wheel basis delta_H / i [rad] (the
        road-wheel angle with a rigid steering and no compliance; see control_steering_wheel).
        The single-track has no rear steer; a numeric non-zero rear_steer_angle is rejected.
        Works on floats, numpy arrays (stacked along the first axis) and CasADi expressions; a
        numeric steer beyond max_steer_rad or a non-finite numeric argument raises VehicleError.
        """
        check_finite("rear_steer_angle", rear_steer_angle, "rad")
        if not _backend.is_symbolic(rear_steer_angle) and np.any(np.asarray(rear_steer_angle)):
            raise VehicleError(f"rear_steer_angle = {rear_steer_angle!r} rad; the single-track "
                               f"model has no rear steer (expected 0 rad)")
        if _backend.is_symbolic(steer_angle) or _backend.is_symbolic(longitudinal_force):
            import casadi
            return casadi.vertcat(steer_angle, longitudinal_force)
        check_finite("steer_angle", steer_angle, "rad")
        check_finite("longitudinal_force", longitudinal_force, "N")
        steer, force = np.broadcast_arrays(np.asarray(steer_angle, dtype=float),
                                           np.asarray(longitudinal_force, dtype=float))
        self.params.check_steer(steer)
        return np.stack([steer, force])

    def longitudinal_command(self, u: ArrayLike) -> ArrayLike:
        """The total longitudinal force command [N] in u."""
        return np.asarray(u, dtype=float)[self.inputs.longitudinal_force_n]

    def straight_running(self, speed_m_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(x0, u0): straight running at speed_m_s [m/s] (finite, > 0), the longitudinal command
        balancing the resistances so that x0 is an equilibrium (solved, not estimated)."""
        speed_m_s = check_speed(speed_m_s)
        x0 = self.state_vector(vx_m_s=speed_m_s)
        index = self.state_index("vx_m_s")

        def command(force):
            return self.inputs.vector(longitudinal_force_n=force)

        def acceleration(force):
            return float(self.rhs(x0, command(force))[index])
        resist = -acceleration(0.0) * self.params.mass_kg
        if resist == 0.0:
            return x0, command(0.0)
        if self.relaxation == "off":
            low, high = 0.0, 2.0 * resist
            force = optimize.brentq(acceleration, min(low, high), max(low, high), xtol=1e-12,
                                    rtol=1e-14)
            return x0, command(force)
        # the lag states at the kinematic slips (static toe, the drive's slip), solved with
        # the force command (the tyres' forces follow the lag states, not the command)
        rows = [index] + list(self.states.indices(*LAG_STATES))

        def residual(z):
            x = x0.copy()
            x[rows[1:]] = z[1:]
            return self.rhs(x, command(z[0]))[rows]
        solution = optimize.root(residual, np.r_[resist, np.zeros(len(LAG_STATES))],
                                 method="hybr", options={"xtol": 1e-13})
        if not np.max(np.abs(residual(solution.x))) <= 1e-8:
            raise VehicleError(f"straight running at {speed_m_s:g} m/s not found: "
                               f"{solution.message}")
        x0[rows[1:]] = solution.x[1:]
        return x0, command(solution.x[0])


def single_track(params: VehicleParameters | str, linear: bool = False,
                 **options: Any) -> SingleTrack:
    """The single-track model of a vehicle (VehicleParameters or a name/path for vehicle.load).

    options: low_speed_m_s (the slip regularisation width, default 0.5 m/s), load_transfer
    (default True), load_transfer_iterations (default 2), aligning_torque (default: not linear),
    lateral_load_transfer (default True: two tyres per axle at Fz/2 -+ dFz(a_y)), roll
    ("quasi_static", the default, or "dynamic": the roll degree of freedom), relaxation ("off",
    the default, or "on": the transient tyre, vehicle.relaxation: each tyre's lagged slips
    kappa_lag_*, alpha_lag_*_rad as states, its forces at them; nonlinear model only);
    command_blend_n [N] and command_hold_from (defaults 0 and None: off), the smoothing of the
    command's split and of the tyre's hold that an optimiser needs (module docstring).
    """
    from vehicle.parameters import load
    return SingleTrack(load(params), linear=linear, **options)
