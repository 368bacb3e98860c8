"""ESC: a yaw-rate controller acting through individual wheel brakes.

Written once with the backend namespace ``bk`` (math, numpy, CasADi); no branch on a value.

* **Reference** (Rajamani, Vehicle Dynamics and Control, 2012, sec. 8.5 [T]; van Zanten, SAE
  2000-01-1633, the same structure): the linear single-track's steady yaw rate with the car's
  own understeer gradient K [rad per m/s^2],

      r_lin = V delta / (L + K V^2)

  (delta the steer input, the steering-wheel angle over the ratio; K the car's as built, the
  closed form of the linear single-track with its chassis and aligning torque,
  :func:`understeer_gradient`: on a rigid chassis without camber m/L (b/C_af - a/C_ar)), limited
  by the friction bound |r_ref| <= c_mu mu g / V (c_mu = ``reference_saturation_factor``, 1 by
  default; Rajamani's 0.85 leaves room for the sideslip rate) with a hard clamp (continuous; a
  kink where it binds). V = vx, floored at 1 m/s in the bound.
* **Deadband**: the yaw-rate error e = r_ref - r acts only beyond d = max(d_0, f |r_ref|), as a
  soft threshold e_db = e - clamp(e, -d, d) (continuous, zero inside the band). d_0 = 2.5 deg/s,
  f = 0.15 [E, chassis_data.md 4.3: max(2-3 deg/s, 10-20 %)].
* **Yaw moment**: M = k_psi e_db phi(V), k_psi = 30 kN m per rad/s [E, chassis_data.md 4.3: one
  braked front wheel gives ~3 kN m at mu = 1; saturating it at ~5 deg/s of error needs ~35],
  phi(V) = (1 + tanh((V - V_on)/w_on))/2 the low-speed fade (ESC inactive below about 15 km/h
  [E]).
* **Realisation by braking one side**: M > 0 (more yaw to the left) brakes left wheels, M < 0
  right wheels, |M| = (t/2) F_b per braked wheel, T = 2 R |M| / t (never negative: max(M, 0) and
  max(-M, 0)). The axle: oversteer -> the front outer wheel, understeer -> the rear inner wheel
  (Bosch ESP; chassis_data.md 4.3 [V]). Understeer is e (r + r_ref) > 0 (the car yaws less than
  the reference in its direction; with r = 0 it is r_ref^2 > 0, with r_ref = 0 it is -r^2 < 0,
  oversteer), blended smoothly: rear share w = (1 + tanh(e_db (r + r_ref)/eps^2))/2, eps =
  0.02 rad/s [E]. The side follows from the sign of M, so the outer front (oversteer) and the
  inner rear (understeer) come out of the same rule. The torques go through the brake system
  (vehicle.brakes.wheel_brake_torques: capped at the maximum pressure, then ABS), so ESC never
  locks a wheel when ABS is on.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from vehicle.errors import VehicleError

DEG = math.pi / 180.0


@dataclass(frozen=True)
class EscParameters:
    """ESC data (SI; module docstring for the sources).

    understeer_gradient_s2_per_m: K [rad per m/s^2 = s^2/m] of the reference (the car's own:
      :func:`esc_parameters`).
    friction_coefficient: mu of the reference bound (the car's tyres' peak side-force coefficient
      at the static front load by default; pass the road's for another surface).
    gain_n_m_s_per_rad: k_psi, yaw moment per yaw-rate error [N m per rad/s].
    deadband_rad_s, deadband_fraction: d_0 and f of the deadband max(d_0, f |r_ref|).
    reference_saturation_factor: c_mu of |r_ref| <= c_mu mu g / V.
    activation_speed_m_s, activation_width_m_s: V_on and w_on of the low-speed fade.
    axle_blend_rate_rad_s: eps of the front/rear blend.
    """

    understeer_gradient_s2_per_m: float
    friction_coefficient: float
    gain_n_m_s_per_rad: float = 30000.0
    deadband_rad_s: float = 2.5 * DEG
    deadband_fraction: float = 0.15
    reference_saturation_factor: float = 1.0
    activation_speed_m_s: float = 15.0 / 3.6
    activation_width_m_s: float = 1.0
    axle_blend_rate_rad_s: float = 0.02

    def __post_init__(self):
        for name, low, high, low_open in (
                ("understeer_gradient_s2_per_m", -0.1, 0.1, False),
                ("friction_coefficient", 0.0, 3.0, True),
                ("gain_n_m_s_per_rad", 0.0, 1e6, False),
                ("deadband_rad_s", 0.0, 1.0, False),
                ("deadband_fraction", 0.0, 1.0, False),
                ("reference_saturation_factor", 0.0, 2.0, True),
                ("activation_speed_m_s", 0.0, 100.0, False),
                ("activation_width_m_s", 0.0, 100.0, True),
                ("axle_blend_rate_rad_s", 0.0, 10.0, True)):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and math.isfinite(value) and (
                value > low if low_open else value >= low) and value <= high
            if not ok:
                raise VehicleError(f"EscParameters: {name} = {value!r}; expected a value in "
                                   f"{'(' if low_open else '['}{low:g}, {high:g}]")

    def replace(self, **changes) -> "EscParameters":
        return dataclasses.replace(self, **changes)


def understeer_gradient(vehicle_params) -> float:
    """K [s^2/m = rad per m/s^2] of the car as built: the closed form of the linear single-track
    with its chassis (kinematics, compliance, steering wind-up) and its tyres' aligning torque,
    on the steering-wheel basis (vehicle.understeer_budget.linear_understeer_budget; the
    sedan: 2.71 deg/g, its two-track model's own 2.74 deg/g at 22 m/s). An ESC is calibrated to
    the car's measured steady-state response, so its reference uses the car's K, not the tyres'
    alone (0.81 deg/g for the sedan; m/L (b/C_f - a/C_r) on a rigid chassis without camber)."""
    from vehicle import understeer_budget
    p = vehicle_params
    budget = understeer_budget.linear_understeer_budget(p, p.chassis, steering=p.steering)
    return float(budget.understeer_gradient_s2_per_m)


def esc_parameters(vehicle_params, **changes) -> EscParameters:
    """The ESC of a car: K from its linear single-track, mu from its front tyre (module
    docstring), any field replaced by ``changes``."""
    p = vehicle_params
    values = {}
    if "understeer_gradient_s2_per_m" not in changes:
        values["understeer_gradient_s2_per_m"] = understeer_gradient(p)
    if "friction_coefficient" not in changes:
        load = p.static_wheel_loads_n[0]
        values["friction_coefficient"] = float(p.tyre_front.peak_side_force(load)) / load
    values.update(changes)
    return EscParameters(**values)


def reference_yaw_rate(vx, steer, vehicle_params, esc: EscParameters, bk):
    """r_ref [rad/s]: the linear single-track's yaw rate, clamped at c_mu mu g / V."""
    p = vehicle_params
    linear = vx * steer / (p.wheelbase_m + esc.understeer_gradient_s2_per_m * vx * vx)
    bound = esc.reference_saturation_factor * esc.friction_coefficient * p.gravity_m_s2 \
        / bk.fmax(vx, 1.0)
    return bk.fmax(-bound, bk.fmin(linear, bound))


def yaw_moment_demand(vx, yaw_rate, steer, vehicle_params, esc: EscParameters, bk):
    """(M [N m], r_ref [rad/s], e_db [rad/s]): the corrective yaw moment (module docstring)."""
    r_ref = reference_yaw_rate(vx, steer, vehicle_params, esc, bk)
    error = r_ref - yaw_rate
    band = bk.fmax(esc.deadband_rad_s, esc.deadband_fraction * bk.abs(r_ref))
    outside = error - bk.fmax(-band, bk.fmin(error, band))
    fade = 0.5 * (1.0 + bk.tanh((vx - esc.activation_speed_m_s) / esc.activation_width_m_s))
    return esc.gain_n_m_s_per_rad * outside * fade, r_ref, outside


def wheel_torques_for_yaw_moment(moment, yaw_rate, r_ref, error, vehicle_params,
                                 esc: EscParameters, bk):
    """(T_fl, T_fr, T_rl, T_rr) [N m] >= 0 realising the yaw moment by one side's brakes:
    M > 0 the left wheels, M < 0 the right; the rear share w for understeer."""
    p = vehicle_params
    R = p.wheel_radius_m
    eps = esc.axle_blend_rate_rad_s
    rear = 0.5 * (1.0 + bk.tanh(error * (yaw_rate + r_ref) / (eps * eps)))
    left = bk.fmax(moment, 0.0)
    right = bk.fmax(-moment, 0.0)
    to_front = 2.0 * R / p.track_front_m
    to_rear = 2.0 * R / p.track_rear_m
    return ((1.0 - rear) * left * to_front, (1.0 - rear) * right * to_front,
            rear * left * to_rear, rear * right * to_rear)
