"""Suspension kinematics and compliance per axle, the body's roll, the tyres linearised at a wheel.

    from vehicle import suspension as sus
    chassis = sus.Chassis(front=sus.AxleCompliance(roll_steer_deg_per_deg=0.10, ...), rear=...,
                          roll_stiffness_n_m_per_rad=93600.0, roll_stiffness_front_fraction=0.6)
    phi = sus.roll_angle_rad(params, chassis, a_y)                  # quasi-static roll
    d_steer = sus.wheel_steer_correction_rad(chassis, "front", "left", phi, fy, mz)
    gamma = sus.wheel_camber_rad(params, chassis, "front", "left", phi)

Every function is one definition for floats, numpy arrays and CasADi symbols (arithmetic only, no
Python ``if`` on a value); a coefficient may itself be an array or a symbol (sensitivities).

**Axes and signs** (ISO 8855: x forward, y left, z up; a left turn has a_y > 0).

* *Roll angle* phi: the body's rotation about the forward x axis, right-handed, so phi > 0
  turns the body's z axis towards -y: the top of the body leans to the right, the right side
  goes down. In a left turn the d'Alembert force -m a_y acts on the CG at the height
  h' = h - h_axis above the roll axis, a moment M_x = -h' (-m a_y) = +m a_y h' about x: the body
  rolls to the right, *out of the turn*, and **phi > 0 when a_y > 0** (roll gradient > 0).
* *Steer*: ISO yaw sense, > 0 turns the wheel's front to the left. Every steer coefficient of
  :class:`AxleCompliance` is signed **positive = understeer**, which means a different steer
  direction at each end of the car: at the **front** understeer is steer *out of* the turn
  (steer < 0 in a left turn: the front tyres lose slip angle), at the **rear** it is steer *into*
  the turn (steer > 0 in a left turn: the rear wheels follow the fronts, as in same-phase
  four-wheel steer). So "an axle that steers out of the turn understeers" holds for the front;
  a rear axle that steers out of the turn *over*steers (Gillespie 1992, ch. 6, roll steer). In
  ISO steer the change is ``UNDERSTEER_STEER_SIGN[axle] * coefficient * cause`` with
  UNDERSTEER_STEER_SIGN = {front: -1, rear: +1} and each cause signed positive in a left turn:
  the roll angle phi, the lateral force F_y, and the *restoring* aligning torque -M_z (the
  tyre's M_z = -t F_y < 0 in a left turn). A passive rubber compliance yields along the
  moment (steer = +k M_z, k > 0): understeer at the front (coefficient +k) and oversteer at the
  rear (coefficient -k).
* *Camber*: the tyre's gamma (paper sign, DESIGN.md): gamma > 0 = top of the wheel leaning to
  +y; the static camber of :class:`vehicle.VehicleParameters` is mirrored (+ on the left
  wheel, - on the right). ``roll_camber_deg_per_deg`` is the camber change *relative to the
  ground* per unit body roll, positive when the wheel leans with the body: 1 = the wheel leans
  fully with the body (swing-arm of infinite length), 0 = it stays upright (solid axle); the
  body-relative coefficient is this minus 1. Body roll phi tilts every wheel of the axle by
  d gamma = -kappa phi (tyre sign): in a left turn the outer (right) wheel gains positive SAE
  camber, its camber thrust points out of the turn: **a positive roll camber understeers at
  the front and oversteers at the rear** (a physical, not an understeer-signed, coefficient).
* *Toe*: ``static_toe_rad`` per wheel, positive = toe-in (the wheel's front towards the car's
  centre line): steer -toe on the left wheel, +toe on the right.

**Roll** (quasi-static: the steady state of the roll degree of freedom,
:func:`roll_acceleration_rad_s2`):

    K_phi phi = m a_y h' + m g h' phi      =>     phi = m h' a_y / (K_phi - m g h')

with m the vehicle mass, h' = h - h_axis the CG's height above the roll axis (h_axis the roll
axis height under the CG, from the two roll-centre heights) and K_phi the total roll stiffness
(springs and anti-roll bars, at the wheels). **The gravity term m g h' phi is included**: when
the body rolls by phi its CG moves h' phi towards the outside and its weight adds that moment
(the pendulum term of the roll degree of freedom, which the quasi-static limit must reproduce;
8-10 % of the roll gradient of the cars proposed for vehicle/data; it also states the static stability condition K_phi > m g h', checked by
:func:`check`). The whole mass rolls (no sprung/unsprung split, as in the models' load
transfer). ``roll_stiffness_n_m_per_rad = inf`` is a body rigid in roll: phi = 0 and the
elastic load transfer m a_y h' shared by the roll-stiffness split, i.e. the models' load
transfer before this module (:meth:`Chassis.rigid`).

**Lateral load transfer** per axle j (right wheel +, left wheel -): the roll-centre part and the
elastic part, which carries the roll moment (Milliken & Milliken 1995, ch. 18; Gillespie 1992,
ch. 8):

    dFz_j = [m a_y h_j l_j / L + share_j (K_phi phi + c_phi dphi/dt)] / t_j
          = m a_y [h_j l_j / L + share_j h' K_phi / (K_phi - m g h')] / t_j   (quasi-static)

(l_f = b, l_r = a; share_f the front share of the roll stiffness; the roll damping shares the
same split).

The understeer budget built on these definitions is :mod:`vehicle.understeer_budget`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tyre import backend as _backend

from vehicle.constants import GRAVITY_M_S2
from vehicle.errors import VehicleError

if TYPE_CHECKING:
    from vehicle.parameters import VehicleParameters

AXLES = ("front", "rear")
SIDES = ("left", "right")
SIDE_SIGN = {"left": 1.0, "right": -1.0}              # the wheel's y direction
UNDERSTEER_STEER_SIGN = {"front": -1.0, "rear": 1.0}  # ISO steer of understeer in a left turn

DEG = math.pi / 180.0          # rad per degree
PER_KN = 1e-3                  # per N, per kN
DEG_PER_G = 180.0 / math.pi * GRAVITY_M_S2   # (rad per m/s^2) -> deg/g


def _check_number(where, key, value, unit, low, high, low_open=False, high_open=False):
    """VehicleError unless a numeric value lies in the range (symbolic values pass)."""
    if _backend.is_symbolic(value) or isinstance(value, np.ndarray):
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise VehicleError(f"{where}: {key} = {value!r} is not a number ({unit})")
    ok = (value > low if low_open else value >= low) and (value < high if high_open
                                                          else value <= high)
    if not ok or math.isnan(value):
        raise VehicleError(f"{where}: {key} = {value!r} {unit} is out of range; expected "
                           f"{'(' if low_open else '['}{low:g}, {high:g}"
                           f"{')' if high_open else ']'} {unit}")


def _check_name(name, valid, what):
    if name not in valid:
        raise VehicleError(f"unknown {what} {name!r}; expected one of {list(valid)}")


# ------------------------------------------------------------------------------- parameters

@dataclass(frozen=True)
class AxleCompliance:
    """Kinematics and compliance of one axle, in the units of a kinematics-and-compliance rig.

    ``roll_steer_deg_per_deg``: mean steer of the axle's two wheels per unit body roll,
    positive = understeer (front: out of the turn; rear: into the turn).
    ``roll_camber_deg_per_deg``: camber change relative to the ground per unit roll, positive =
    the wheel leans with the body (1 = fully, 0 = upright); understeer at the front, oversteer
    at the rear.
    ``lateral_force_compliance_steer_deg_per_kn``: mean steer per kN of the axle's lateral force
    (both wheels loaded alike), positive = understeer. Each wheel steers with its own force:
    twice this per kN of that wheel's force.
    ``aligning_torque_compliance_steer_deg_per_n_m``: steer of one wheel per N m of that wheel's
    restoring aligning torque -M_z, positive = understeer (a passive compliance is positive at
    the front, negative at the rear; see the module docstring).
    ``static_toe_rad``: static toe of each wheel, positive = toe-in.
    The properties ending in ``_rad_per_*`` give the SI values the equations use.
    """

    roll_steer_deg_per_deg: float = 0.0
    roll_camber_deg_per_deg: float = 0.0
    lateral_force_compliance_steer_deg_per_kn: float = 0.0
    aligning_torque_compliance_steer_deg_per_n_m: float = 0.0
    static_toe_rad: float = 0.0

    RANGES = {   # key -> (low, high, unit): wide physical bounds, not a class's typical values
        "roll_steer_deg_per_deg": (-1.0, 1.0, "deg/deg"),
        "roll_camber_deg_per_deg": (-1.0, 2.0, "deg/deg"),
        "lateral_force_compliance_steer_deg_per_kn": (-1.0, 1.0, "deg/kN"),
        "aligning_torque_compliance_steer_deg_per_n_m": (-0.05, 0.05, "deg/(N m)"),
        "static_toe_rad": (-0.05, 0.05, "rad"),
    }

    def __post_init__(self):
        for key, (low, high, unit) in self.RANGES.items():
            _check_number("AxleCompliance", key, getattr(self, key), unit, low, high)

    @property
    def roll_steer_rad_per_rad(self):
        return self.roll_steer_deg_per_deg

    @property
    def roll_camber_rad_per_rad(self):
        return self.roll_camber_deg_per_deg

    @property
    def lateral_force_compliance_steer_rad_per_n(self):
        return self.lateral_force_compliance_steer_deg_per_kn * DEG * PER_KN

    @property
    def aligning_torque_compliance_steer_rad_per_n_m(self):
        return self.aligning_torque_compliance_steer_deg_per_n_m * DEG

    @classmethod
    def rigid(cls) -> "AxleCompliance":
        """No kinematics, no compliance, no toe."""
        return cls()

    @classmethod
    def from_dict(cls, table: dict, where: str) -> "AxleCompliance":
        """From a TOML table; absent keys are 0 (that effect off), unknown keys raise."""
        values = _numbers(table, [f.name for f in dataclasses.fields(cls)], where)
        try:
            return cls(**values)
        except VehicleError as error:
            raise VehicleError(f"{where}: {error}") from None


ROLL_RIGID = math.inf


@dataclass(frozen=True)
class Chassis:
    """The chassis between the tyres and the body: both axles and the body's roll.

    ``front``, ``rear``: :class:`AxleCompliance`. ``roll_stiffness_n_m_per_rad``: total roll
    stiffness (springs and anti-roll bars, referred to the body; ``inf`` = rigid in roll).
    ``roll_stiffness_front_fraction`` (1): the front axle's share of it (and of the roll
    damping). ``roll_damping_n_m_s_per_rad``: total roll damping (dampers). ``roll_inertia_kg_m2``:
    the rolling body's moment of inertia about the roll axis (the last two only for the roll
    degree of freedom).
    """

    front: AxleCompliance = field(default_factory=AxleCompliance)
    rear: AxleCompliance = field(default_factory=AxleCompliance)
    roll_stiffness_n_m_per_rad: float = ROLL_RIGID
    roll_stiffness_front_fraction: float = 0.5
    roll_damping_n_m_s_per_rad: float = 0.0
    roll_inertia_kg_m2: float = 0.0

    RANGES = {
        "roll_stiffness_n_m_per_rad": (0.0, math.inf, "N m/rad", True, False),
        "roll_stiffness_front_fraction": (0.0, 1.0, "(1)", False, False),
        "roll_damping_n_m_s_per_rad": (0.0, 1e7, "N m s/rad", False, False),
        "roll_inertia_kg_m2": (0.0, 1e6, "kg m^2", False, False),
    }

    def __post_init__(self):
        for key, (low, high, unit, low_open, high_open) in self.RANGES.items():
            _check_number("Chassis", key, getattr(self, key), unit, low, high, low_open,
                          high_open)
        for name in AXLES:
            if not isinstance(getattr(self, name), AxleCompliance):
                raise VehicleError(f"Chassis: {name} = {getattr(self, name)!r} is not an "
                                   f"AxleCompliance")

    def axle(self, name: str) -> AxleCompliance:
        """The compliance of axle "front" or "rear"."""
        _check_name(name, AXLES, "axle")
        return getattr(self, name)

    def roll_stiffness_share(self, name: str):
        """The share (1) of the roll stiffness and damping carried by axle "front" or "rear"."""
        _check_name(name, AXLES, "axle")
        f = self.roll_stiffness_front_fraction
        return f if name == "front" else 1.0 - f

    @property
    def roll_compliance_rad_per_n_m(self):
        """1 / roll stiffness (0 for a body rigid in roll)."""
        k = self.roll_stiffness_n_m_per_rad
        return 1.0 / k

    def rigid(self) -> "Chassis":
        """The rigid variant: no kinematics or compliance, no toe, a body rigid in roll with the
        same roll-stiffness split; its load transfer is that of the models before this module."""
        return dataclasses.replace(self, front=AxleCompliance(), rear=AxleCompliance(),
                                   roll_stiffness_n_m_per_rad=ROLL_RIGID)

    def replace(self, **changes) -> "Chassis":
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_dict(cls, table: dict, where: str) -> "Chassis":
        """From a TOML ``[chassis]`` table with optional sub-tables ``front`` and ``rear``
        (absent keys: rigid in roll, no compliance); unknown keys raise."""
        if not isinstance(table, dict):
            raise VehicleError(f"{where}: [chassis] must be a table")
        rest = {k: v for k, v in table.items() if k not in AXLES}
        names = [f.name for f in dataclasses.fields(cls) if f.name not in AXLES]
        values = _numbers(rest, names, f"{where}: [chassis]")
        for name in AXLES:
            sub = table.get(name, {})
            if not isinstance(sub, dict):
                raise VehicleError(f"{where}: [chassis.{name}] must be a table")
            values[name] = AxleCompliance.from_dict(sub, f"{where}: [chassis.{name}]")
        try:
            return cls(**values)
        except VehicleError as error:
            raise VehicleError(f"{where}: [chassis] {error}") from None


def rigid(roll_stiffness_front_fraction=0.5) -> Chassis:
    """A rigid chassis (no kinematics, compliance or toe; rigid in roll)."""
    return Chassis(roll_stiffness_front_fraction=roll_stiffness_front_fraction)


def _numbers(table, names, where):
    for key in table:
        if key not in names:
            raise VehicleError(f"{where}: unknown key {key!r}; expected one of {sorted(names)}")
    values = {}
    for key, value in table.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise VehicleError(f"{where}: {key} = {value!r}; expected a number")
        values[key] = float(value)
    return values


# ------------------------------------------------------------------------------------- roll

def roll_axis_height_m(params) -> float:
    """Roll axis height under the CG [m]: h_f + (h_r - h_f) a / L from the roll-centre heights."""
    p = params
    return p.roll_centre_height_front_m + (p.roll_centre_height_rear_m
                                           - p.roll_centre_height_front_m) * (
        p.cg_to_front_axle_m / p.wheelbase_m)


def roll_lever_arm_m(params) -> float:
    """h' = CG height - roll axis height [m]."""
    return params.cg_height_m - roll_axis_height_m(params)


def roll_gradient_rad_per_m_s2(params, chassis: Chassis):
    """dphi/da_y = m h' / (K_phi - m g h') [rad per m/s^2], written with the roll compliance
    1/K_phi so that a body rigid in roll gives 0 (module docstring; > 0 by ISO 8855)."""
    w = params.mass_kg * roll_lever_arm_m(params)
    rho = chassis.roll_compliance_rad_per_n_m
    return w * rho / (1.0 - w * params.gravity_m_s2 * rho)


def roll_angle_rad(params, chassis: Chassis, lateral_acceleration_m_s2):
    """Quasi-static roll angle [rad] at the body's lateral acceleration a_y [m/s^2]."""
    return roll_gradient_rad_per_m_s2(params, chassis) * lateral_acceleration_m_s2


def roll_moment_n_m(params, lateral_acceleration_m_s2, roll_angle_rad):
    """Moment about the roll axis [N m] of the d'Alembert force and of the weight of the rolled
    body: m h' (a_y + g phi) (small angles)."""
    w = params.mass_kg * roll_lever_arm_m(params)
    return w * (lateral_acceleration_m_s2 + params.gravity_m_s2 * roll_angle_rad)


def roll_acceleration_rad_s2(params, chassis: Chassis, roll_angle_rad, roll_rate_rad_s,
                             lateral_acceleration_m_s2):
    """The roll degree of freedom: I phi'' = m h' (a_y + g phi) - K_phi phi - c_phi phi'
    [rad/s^2]. Its steady state (phi' = phi'' = 0) is :func:`roll_angle_rad`. Needs a finite
    roll stiffness and a roll inertia > 0."""
    spring = chassis.roll_stiffness_n_m_per_rad * roll_angle_rad
    damper = chassis.roll_damping_n_m_s_per_rad * roll_rate_rad_s
    return (roll_moment_n_m(params, lateral_acceleration_m_s2, roll_angle_rad) - spring
            - damper) / chassis.roll_inertia_kg_m2


def _axle_geometry(params, axle):
    p = params
    if axle == "front":
        return p.roll_centre_height_front_m, p.cg_to_rear_axle_m, p.track_front_m
    return p.roll_centre_height_rear_m, p.cg_to_front_axle_m, p.track_rear_m


def lateral_load_transfer_coefficients_n_per_m_s2(params, chassis: Chassis):
    """(T_f, T_r) [N per m/s^2]: the quasi-static load gained by each right wheel (and lost by
    each left wheel) per unit lateral acceleration (module docstring). A body rigid in roll
    gives the models' earlier m (h_j l_j / L + share_j h') / t_j."""
    p = params
    w = p.mass_kg * roll_lever_arm_m(p)
    elastic = w / (1.0 - w * p.gravity_m_s2 * chassis.roll_compliance_rad_per_n_m)
    out = []
    for axle in AXLES:
        height, lever, track = _axle_geometry(p, axle)
        out.append((p.mass_kg * height * lever / p.wheelbase_m
                    + chassis.roll_stiffness_share(axle) * elastic) / track)
    return tuple(out)


def lateral_load_transfer_n(params, chassis: Chassis, lateral_acceleration_m_s2, roll_angle_rad,
                            roll_rate_rad_s=0.0):
    """(dFz_f, dFz_r) [N] gained by each right wheel with the roll degree of freedom: the
    roll-centre part m a_y h_j l_j / L plus the axle's share of the spring and damper moment
    K_phi phi + c_phi phi', over the track. At the quasi-static roll angle and zero rate it
    equals the coefficients of :func:`lateral_load_transfer_coefficients_n_per_m_s2` times a_y."""
    p = params
    moment = (chassis.roll_stiffness_n_m_per_rad * roll_angle_rad
              + chassis.roll_damping_n_m_s_per_rad * roll_rate_rad_s)
    out = []
    for axle in AXLES:
        height, lever, track = _axle_geometry(p, axle)
        out.append((p.mass_kg * height * lever / p.wheelbase_m * lateral_acceleration_m_s2
                    + chassis.roll_stiffness_share(axle) * moment) / track)
    return tuple(out)


# ------------------------------------------------------------- per-wheel steer and camber

def static_toe_steer_rad(compliance: AxleCompliance, side: str):
    """The wheel's steer [rad, ISO] from static toe: -toe on the left, +toe on the right."""
    _check_name(side, SIDES, "side")
    return -SIDE_SIGN[side] * compliance.static_toe_rad


def roll_steer_rad(chassis: Chassis, axle: str, roll_angle_rad):
    """Steer [rad, ISO] of each wheel of the axle from body roll (understeer-signed eps)."""
    eps = chassis.axle(axle).roll_steer_rad_per_rad
    return UNDERSTEER_STEER_SIGN[axle] * eps * roll_angle_rad


def lateral_force_compliance_steer_rad(chassis: Chassis, axle: str, wheel_lateral_force_n):
    """Steer [rad, ISO] of one wheel under its own lateral force [N] (twice the axle
    coefficient: the axle's mean steer is the coefficient times the axle force)."""
    c = chassis.axle(axle).lateral_force_compliance_steer_rad_per_n
    return UNDERSTEER_STEER_SIGN[axle] * 2.0 * c * wheel_lateral_force_n


def aligning_torque_compliance_steer_rad(chassis: Chassis, axle: str, wheel_aligning_torque_n_m):
    """Steer [rad, ISO] of one wheel under its own aligning torque M_z [N m, tyre sign]."""
    e = chassis.axle(axle).aligning_torque_compliance_steer_rad_per_n_m
    return -UNDERSTEER_STEER_SIGN[axle] * e * wheel_aligning_torque_n_m


def wheel_steer_correction_rad(chassis: Chassis, axle: str, side: str, roll_angle_rad,
                               wheel_lateral_force_n, wheel_aligning_torque_n_m):
    """Everything the suspension adds to a wheel's steer [rad, ISO]: static toe, roll steer,
    lateral-force and aligning-torque compliance steer (the forces of that wheel, tyre axes;
    the steering system's compliance is in :mod:`vehicle.steering`)."""
    return (static_toe_steer_rad(chassis.axle(axle), side)
            + roll_steer_rad(chassis, axle, roll_angle_rad)
            + lateral_force_compliance_steer_rad(chassis, axle, wheel_lateral_force_n)
            + aligning_torque_compliance_steer_rad(chassis, axle, wheel_aligning_torque_n_m))


def axle_steer_correction_rad(chassis: Chassis, axle: str, roll_angle_rad, axle_lateral_force_n,
                              axle_aligning_torque_n_m):
    """The mean of the two wheels' corrections [rad, ISO] (toe cancels) from the axle's lateral
    force and aligning torque (sums over its two wheels): the single-track form."""
    return (roll_steer_rad(chassis, axle, roll_angle_rad)
            + lateral_force_compliance_steer_rad(chassis, axle, 0.5 * axle_lateral_force_n)
            + aligning_torque_compliance_steer_rad(chassis, axle, 0.5 * axle_aligning_torque_n_m))


def wheel_steer_correction_slope(chassis: Chassis, axle: str, cornering_stiffness_n_per_rad,
                                 aligning_stiffness_n_m_per_rad):
    """d(correction)/d(slip angle) of one wheel [1] through its own force and torque (F_y = C
    alpha, M_z = N alpha): the slope of the compliance loop alpha = alpha_kinematic +
    correction(F(alpha)), for a Newton step that is exact in the linear range."""
    a = chassis.axle(axle)
    s = UNDERSTEER_STEER_SIGN[axle]
    return s * (2.0 * a.lateral_force_compliance_steer_rad_per_n * cornering_stiffness_n_per_rad
                - a.aligning_torque_compliance_steer_rad_per_n_m
                * aligning_stiffness_n_m_per_rad)


def roll_camber_rad(chassis: Chassis, axle: str, roll_angle_rad):
    """Camber change [rad, tyre sign] of each wheel of the axle from body roll: -kappa phi."""
    return -chassis.axle(axle).roll_camber_rad_per_rad * roll_angle_rad


def wheel_camber_rad(params, chassis: Chassis, axle: str, side: str, roll_angle_rad):
    """A wheel's camber [rad, tyre sign]: the static camber mirrored (+ left, - right) plus the
    roll camber."""
    _check_name(side, SIDES, "side")
    _check_name(axle, AXLES, "axle")
    static = (params.static_camber_front_rad if axle == "front"
              else params.static_camber_rear_rad)
    return SIDE_SIGN[side] * static + roll_camber_rad(chassis, axle, roll_angle_rad)


def check(params, chassis: Chassis, where: str = "chassis") -> None:
    """VehicleError unless the body is statically stable in roll: K_phi > m g h'."""
    limit = params.mass_kg * params.gravity_m_s2 * roll_lever_arm_m(params)
    _check_number(where, "roll_stiffness_n_m_per_rad", chassis.roll_stiffness_n_m_per_rad,
                  "N m/rad", limit, math.inf, True, False)


# ---------------------------------------------------------------------- tyre linearisation

@dataclass(frozen=True)
class TyreStiffnesses:
    """One tyre of an axle linearised at zero slip, its static load and the static camber of the
    LEFT wheel (tyre sign); the right wheel is its mirror image. Signs are the tyre's (paper):
    M_z = -t F_y, so the aligning stiffness is negative for a restoring torque.

    ``cornering_stiffness_n_per_rad`` C = dF_y/dalpha; ``aligning_stiffness_n_m_per_rad``
    N = dM_z/dalpha; ``camber_stiffness_n_per_rad`` dF_y/dgamma;
    ``camber_aligning_stiffness_n_m_per_rad`` dM_z/dgamma;
    ``cornering_stiffness_load_sensitivity_per_rad`` dC/dF_z [N/rad per N];
    ``aligning_stiffness_load_sensitivity_m_per_rad`` dN/dF_z [N m/rad per N];
    ``camber_force_n`` F_y(0, F_z, gamma_left) [N] and ``camber_moment_n_m``
    M_z(0, F_z, gamma_left) [N m]: the static camber's side force and moment at zero slip (the
    right wheel's are opposite); ``camber_force_load_sensitivity`` their load sensitivity
    dF_y(0, F_z, gamma_left)/dF_z [N/N] and ``camber_moment_load_sensitivity_m``
    dM_z(0, F_z, gamma_left)/dF_z [N m/N].
    """

    cornering_stiffness_n_per_rad: float
    aligning_stiffness_n_m_per_rad: float = 0.0
    camber_stiffness_n_per_rad: float = 0.0
    camber_aligning_stiffness_n_m_per_rad: float = 0.0
    cornering_stiffness_load_sensitivity_per_rad: float = 0.0
    aligning_stiffness_load_sensitivity_m_per_rad: float = 0.0
    camber_force_load_sensitivity: float = 0.0
    camber_moment_load_sensitivity_m: float = 0.0
    camber_force_n: float = 0.0
    camber_moment_n_m: float = 0.0


def tyre_stiffnesses(t, wheel_load_n, camber_rad=0.0, *, slip_step_rad=1e-4, load_step_n=10.0,
                     camber_step_rad=1e-4) -> TyreStiffnesses:
    """:class:`TyreStiffnesses` of a tyre (tyre.Tyre) by central differences of its forces at
    zero slip, load wheel_load_n [N] and camber camber_rad [rad, tyre sign, the left wheel's];
    the stiffnesses are the mean of the two mirrored wheels (+camber, -camber). Evaluated with
    the tyre's own backend (``t.backend()``): floats, arrays for a batch of tyres, CasADi
    expressions for symbolic coefficients (``t.with_parameters``)."""
    bk = t.backend()

    def fy_mz(alpha, fz, gamma):
        _, fy, mz = t.forces_unchecked(0.0, alpha, fz, gamma, bk)
        return fy, mz

    def central(f, x, h):
        (fy1, mz1), (fy0, mz0) = f(x + h), f(x - h)
        return (fy1 - fy0) / (2.0 * h), (mz1 - mz0) / (2.0 * h)

    def mean_slip_slope(fz):
        plus = central(lambda a: fy_mz(a, fz, camber_rad), 0.0, slip_step_rad)
        minus = central(lambda a: fy_mz(a, fz, -camber_rad), 0.0, slip_step_rad)
        return 0.5 * (plus[0] + minus[0]), 0.5 * (plus[1] + minus[1])

    fz, dz = wheel_load_n, load_step_n
    c, n = mean_slip_slope(fz)
    plus = central(lambda g: fy_mz(0.0, fz, g), camber_rad, camber_step_rad)
    minus = central(lambda g: fy_mz(0.0, fz, g), -camber_rad, camber_step_rad)
    c_load, n_load = central(mean_slip_slope, fz, dz)
    f_load, m_load = central(lambda z: fy_mz(0.0, z, camber_rad), fz, dz)
    f_static, m_static = fy_mz(0.0, fz, camber_rad)
    return TyreStiffnesses(
        cornering_stiffness_n_per_rad=c, aligning_stiffness_n_m_per_rad=n,
        camber_stiffness_n_per_rad=0.5 * (plus[0] + minus[0]),
        camber_aligning_stiffness_n_m_per_rad=0.5 * (plus[1] + minus[1]),
        cornering_stiffness_load_sensitivity_per_rad=c_load,
        aligning_stiffness_load_sensitivity_m_per_rad=n_load,
        camber_force_load_sensitivity=f_load, camber_moment_load_sensitivity_m=m_load,
        camber_force_n=f_static, camber_moment_n_m=m_static)


def axle_tyre_stiffnesses(params: VehicleParameters) -> tuple[TyreStiffnesses, TyreStiffnesses]:
    """(front, rear) :class:`TyreStiffnesses` of the vehicle's tyres at their static wheel loads
    and static cambers."""
    loads = params.static_wheel_loads_n
    return (tyre_stiffnesses(params.tyre_front, loads[0], params.static_camber_front_rad),
            tyre_stiffnesses(params.tyre_rear, loads[1], params.static_camber_rear_rad))
