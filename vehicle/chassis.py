"""The chassis at a model's four wheels (vehicle.suspension, vehicle.steering): each wheel's
camber from the body's roll and its steer correction from the compliance loop, for both planar
models (:class:`CornerChassis`, one evaluation's loop :class:`SteerLoop`), the roll degree of
freedom (:func:`roll_dynamics`) and the warm start a compliant chassis hands to the next stage
(:func:`warm_start`). How the loop sits inside the load-transfer solve, and what it converges
to, is stated in :mod:`vehicle.model` ("Chassis"), which re-exports every public name here.

The wheel-level pieces the loop needs are defined here, the lowest module that uses them, and
re-exported by :mod:`vehicle.model`: the low-speed divisor :func:`slip_speed` (the low-speed
treatment of vehicle.model's docstring), :func:`rotated` (a wheel's steer turned by its
correction) and :func:`soft_clamp` with the loops' safeguards ``LOOP_*``.
"""

from __future__ import annotations

import math

import numpy as np

from tyre import backend as _backend

from vehicle import suspension as sus
from vehicle.constants import GRAVITY_M_S2
from vehicle.errors import VehicleError

WHEEL_AXLES = ("front", "front", "rear", "rear")    # the wheels fl, fr, rl, rr
WHEEL_SIDES = ("left", "right", "left", "right")
ROLL_MODELS = ("quasi_static", "dynamic")
ROLL_STATES = ("roll_angle_rad", "roll_rate_rad_s")


def slip_speed(vx, v0, bk):
    """|V_x| above v0, (V_x^2 + v0^2)/(2 v0) below: the low-speed divisor (the low-speed
    treatment of :mod:`vehicle.model`'s docstring)."""
    speed = bk.abs(vx)
    return bk.where(speed > v0, speed, (vx * vx + v0 * v0) / (2.0 * v0))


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


def warm_start(loads, accelerations, steer, chassis):
    """The warm start a model's evaluation hands to the next stage
    (vehicle.model.Evaluation.wheel_loads): the four wheel loads [N]; with a chassis that rolls
    or steers (:class:`CornerChassis`) also the accelerations (a_x, a_y) [m/s^2] they were
    solved for, and when it steers the four steer corrections [rad] the loop ended at."""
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
    :func:`vehicle.model.solve_wheel_loads` every tyre evaluation takes one Newton step on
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
        loop = self._loop_matrix((1.0, 1.0, 1.0, 1.0))
        a11, _, _, a22, det, rear_left, rear_right = loop
        _check_compliance_loop(params, (a11, a22, det, rear_left, rear_right))
        inverse = self._inverted(loop)
        self._front_inverse, self._rear_inverse = inverse[:4], inverse[4:]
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
        [N per m/s^2] (the load solve's j_i, :func:`vehicle.model.solve_wheel_loads`;
        directions: each wheel's d alpha / d steer, :meth:`directions`), or None when the body
        does not roll quasi-statically (rigid in roll, or the roll degree of freedom)."""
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

    def _loop_matrix(self, ratios):
        """J = I - dh/dalpha with the stiffnesses scaled by ratios (4): (a11, a12, a21, a22,
        det) of the front 2x2 block (the rack couples the fronts) and the rear diagonal
        (a33, a44); ratios of 1 give the slope of the linear tyres at straight running."""
        slope = [(self.steer_per_force[i] * self.cornering_stiffness[i]
                  + self.steer_per_moment[i] * self.aligning_stiffness[i]) * ratios[i]
                 for i in range(4)]
        g = [self.steering_compliance * (self.aligning_stiffness[i]
                                         - self.trail_m * self.cornering_stiffness[i])
             * ratios[i] for i in range(2)]
        a11, a12 = 1.0 - slope[0] - g[0], -g[1]
        a21, a22 = -g[0], 1.0 - slope[1] - g[1]
        return a11, a12, a21, a22, a11 * a22 - a12 * a21, 1.0 - slope[2], 1.0 - slope[3]

    @staticmethod
    def _inverted(loop):
        """J^-1 of a :meth:`_loop_matrix`: the front block's four entries, the rear
        diagonal's two."""
        a11, a12, a21, a22, det, a33, a44 = loop
        return a22 / det, -a12 / det, -a21 / det, a11 / det, 1.0 / a33, 1.0 / a44

    def _inverse(self, ratios):
        """J^-1 (front 2x2 block, rear diagonal) with the stiffnesses scaled by ratios."""
        return self._inverted(self._loop_matrix(ratios))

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
    acceleration, and about the roll axis I phi'' = m h' (a + g phi) - K_phi phi - c_phi phi'
    (vehicle.suspension.roll_acceleration_rad_s2 at a). With a = a0 + h' phi'', a0 = sum F_y / m,
    that is I phi'' = I phi''_0 + m h'^2 phi'' (phi''_0 the suspension's roll acceleration at
    a0), hence

        phi'' = phi''_0 I / (I - m h'^2),
        (I - m h'^2) phi'' = h' sum F_y + (m g h' - K_phi) phi - c_phi phi'.

    Its steady state is the quasi-static roll angle m h' a / (K_phi - m g h')."""
    p, ch = params, params.chassis
    lever = sus.roll_lever_arm_m(p)
    inertia = ch.roll_inertia_kg_m2
    at_force = sus.roll_acceleration_rad_s2(p, ch, roll_angle_rad, roll_rate_rad_s,
                                            lateral_force_n / p.mass_kg)
    return at_force * (inertia / (inertia - p.mass_kg * lever * lever))


class SteerLoop:
    """The compliance loop of one evaluation of a model (:class:`CornerChassis`): it carries
    the four wheels' steer corrections from one tyre evaluation of the load-transfer loop
    (:func:`vehicle.model.solve_wheel_loads`) to the next.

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
