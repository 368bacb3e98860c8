"""VD-OCP-1: minimum-time 90-degree corner, nonlinear single-track model, Magic-Formula lateral tyres.

Implemented exactly as written in the benchmark definition (shared/bench/VD-OCP-1.md): track
(section 1), model (section 2), problem (section 3), discretisation, scaling and initial guess
(section 4), solver settings (section 5). The lateral tyre is the pure curve of eq. (4)/(5) of
Bakker, Nyborg & Pacejka (1987) with D = mu Fz, evaluated by :func:`tyre.magic_formula.curve` —
a hypothetical tyre of the library, not the full 1987 model.

Smooth forms (benchmark section 2): the drive/brake split uses
Fx+ = (Fx + sqrt(Fx^2 + eps^2))/2 with eps = ``split_smoothing_n`` (100 N), so that the
rear-wheel-drive / brake-balance switch is differentiable for IPOPT.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from tyre import backend
from tyre.magic_formula import curve

from scenarios import ocp

STATE_NAMES = ("longitudinal_velocity_m_s", "lateral_velocity_m_s", "yaw_rate_rad_s",
               "lateral_offset_m", "heading_error_rad", "steer_angle_rad")
CONTROL_NAMES = ("steer_rate_rad_s", "longitudinal_force_n")

MODEL_LINE = ("VD-OCP-1 single track (the benchmark's car; lateral MF curve with D = mu Fz, "
              "friction ellipse per axle)")   # the run's "model" (JSON, figure footer)
REFERENCE_TIME_S = 6.1239       # benchmark section 6, N = 150, Legendre d = 3
REFERENCE_OBJECTIVE_S = 6.1290  # benchmark section 6


@dataclass(frozen=True)
class Parameters:
    """VD-OCP-1 vehicle, tyre and problem data (source: shared/bench/VD-OCP-1.md, sections 1-3)."""

    gravity_m_s2: float = 9.81                  # the benchmark's g (section 1), a datum of the
    #                                             problem, not vehicle.GRAVITY_M_S2
    mass_kg: float = 1500.0
    yaw_inertia_kg_m2: float = 2500.0
    cg_to_front_axle_m: float = 1.2
    cg_to_rear_axle_m: float = 1.4
    cg_height_m: float = 0.55
    drag_coefficient_n_s2_m2: float = 0.43      # cA in F_drag = cA vx^2
    power_limit_w: float = 150e3
    brake_balance_front: float = 0.7            # k_bf, front share of braking
    split_smoothing_n: float = 100.0            # eps of the smooth drive/brake split
    friction_coefficient: float = 1.0           # mu (D = mu Fz)
    stiffness_factor: float = 10.0              # B [1/rad]
    shape_factor: float = 1.9                   # C
    curvature_factor: float = 0.97              # E
    # study extensions (not in the benchmark; the defaults leave it exactly as written)
    load_sensitivity: float = 0.0               # q: mu_axle = mu (1 - q (Fz - Fz0)/Fz0), Fz0 = m g / 2
    rear_friction_ratio: float = 1.0            # mu_rear / mu_front (front/rear grip balance)
    # problem (section 3)
    initial_speed_m_s: float = 25.0
    speed_bounds_m_s: tuple[float, float] = (5.0, 50.0)
    heading_error_limit_rad: float = math.pi / 2
    steer_limit_rad: float = 0.5
    steer_rate_limit_rad_s: float = 1.0
    force_bounds_n: tuple[float, float] = (-15000.0, 7000.0)
    steer_rate_weight: float = 1e-4             # w_delta [s^2/(rad^2 m)] on sum h_k dd_k^2
    force_rate_weight: float = 1e-4             # w_F on sum ((Fx_k - Fx_k-1)/1000 N)^2
    force_rate_scale_n: float = 1000.0
    guess_speed_m_s: float = 20.0               # section 4 initial guess
    # road (section 1)
    entry_length_m: float = 50.0
    arc_radius_m: float = 25.0
    arc_angle_rad: float = math.pi / 2
    exit_length_m: float = 50.0
    road_width_m: float = 8.0
    lateral_limit_m: float = 3.0

    def __post_init__(self):
        checks = [
            ("mass_kg", self.mass_kg > 0, "> 0 kg"),
            ("yaw_inertia_kg_m2", self.yaw_inertia_kg_m2 > 0, "> 0 kg m^2"),
            ("cg_to_front_axle_m", self.cg_to_front_axle_m > 0, "> 0 m"),
            ("cg_to_rear_axle_m", self.cg_to_rear_axle_m > 0, "> 0 m"),
            ("friction_coefficient", 0 < self.friction_coefficient <= 3, "in (0, 3]"),
            ("stiffness_factor", self.stiffness_factor > 0, "> 0 1/rad"),
            ("shape_factor", 0 < self.shape_factor < 2, "in (0, 2)"),
            ("curvature_factor", self.curvature_factor < 1, "< 1"),
            ("load_sensitivity", 0 <= self.load_sensitivity < 1, "in [0, 1)"),
            ("rear_friction_ratio", 0.3 <= self.rear_friction_ratio <= 3, "in [0.3, 3]"),
            ("brake_balance_front", 0 <= self.brake_balance_front <= 1, "in [0, 1]"),
            ("power_limit_w", self.power_limit_w > 0, "> 0 W"),
            ("split_smoothing_n", self.split_smoothing_n > 0, "> 0 N"),
            ("arc_radius_m", self.arc_radius_m > self.lateral_limit_m, "> lateral_limit_m"),
            ("lateral_limit_m", 0 <= self.lateral_limit_m <= self.road_width_m / 2, "in [0, width/2] m"),
        ]
        for name, ok, valid in checks:
            if not ok:
                raise ocp.OCPError(f"VD-OCP-1 parameter {name} = {getattr(self, name)!r}: valid {valid}")

    @property
    def wheelbase_m(self) -> float:
        return self.cg_to_front_axle_m + self.cg_to_rear_axle_m

    def replace(self, **changes) -> "Parameters":
        unknown = set(changes) - set(self.__dataclass_fields__)
        if unknown:
            raise ocp.OCPError(f"VD-OCP-1: unknown parameter(s) {sorted(unknown)}")
        return replace(self, **changes)


def road(p: Parameters = Parameters()) -> ocp.Road:
    """Section 1: straight, left arc of radius R, straight."""
    return ocp.Road((p.entry_length_m, p.arc_radius_m * p.arc_angle_rad, p.exit_length_m),
                    (0.0, 1.0 / p.arc_radius_m, 0.0), p.road_width_m, p.lateral_limit_m)


# --------------------------------------------------------------------------------------------
# model (section 2), one definition for numpy, math and CasADi
# --------------------------------------------------------------------------------------------
def axle_forces(x, u, p: Parameters, bk=None):
    """Drive/brake split, quasi-static load transfer, slip angles and MF lateral forces."""
    vx, vy, r, delta = x[0], x[1], x[2], x[5]
    fx = u[1]
    bk = bk or backend.select(vx, vy, r, delta, fx)
    L = p.wheelbase_m
    drive = 0.5 * (fx + bk.sqrt(fx * fx + p.split_smoothing_n ** 2))    # Fx+
    brake = fx - drive                                                   # Fx-
    fxf = p.brake_balance_front * brake
    fxr = drive + (1.0 - p.brake_balance_front) * brake
    transfer = p.cg_height_m / L * fx
    fzf = p.mass_kg * p.gravity_m_s2 * p.cg_to_rear_axle_m / L - transfer
    fzr = p.mass_kg * p.gravity_m_s2 * p.cg_to_front_axle_m / L + transfer
    alpha_f = delta - bk.atan((vy + p.cg_to_front_axle_m * r) / vx)
    alpha_r = -bk.atan((vy - p.cg_to_rear_axle_m * r) / vx)
    nominal = 0.5 * p.mass_kg * p.gravity_m_s2
    q = p.load_sensitivity
    mu_f = p.friction_coefficient * (1.0 - q * (fzf - nominal) / nominal)
    mu_r = p.friction_coefficient * p.rear_friction_ratio * (1.0 - q * (fzr - nominal) / nominal)
    # eq. (4) of Bakker et al. 1987 with D = mu Fz, no shifts
    fyf = curve(alpha_f, p.stiffness_factor, p.shape_factor, mu_f * fzf, p.curvature_factor, bk=bk)
    fyr = curve(alpha_r, p.stiffness_factor, p.shape_factor, mu_r * fzr, p.curvature_factor, bk=bk)
    return dict(fxf=fxf, fxr=fxr, fzf=fzf, fzr=fzr, fyf=fyf, fyr=fyr,
                alpha_f=alpha_f, alpha_r=alpha_r, mu_f=mu_f, mu_r=mu_r)


def time_derivatives(x, u, curvature, p: Parameters, bk=None):
    """Section 2 equations of motion: (dx/dt for the 6 states, ds/dt)."""
    vx, vy, r, n, xi, delta = (x[i] for i in range(6))
    bk = bk or backend.select(vx, vy, r, n, xi, delta, u[0], u[1])
    F = axle_forces(x, u, p, bk)
    cos_d, sin_d = bk.cos(delta), bk.sin(delta)
    front_lateral = F["fyf"] * cos_d + F["fxf"] * sin_d
    dvx = (F["fxf"] * cos_d - F["fyf"] * sin_d + F["fxr"]
           - p.drag_coefficient_n_s2_m2 * vx * vx) / p.mass_kg + vy * r
    dvy = (front_lateral + F["fyr"]) / p.mass_kg - vx * r
    dr = (p.cg_to_front_axle_m * front_lateral - p.cg_to_rear_axle_m * F["fyr"]) / p.yaw_inertia_kg_m2
    ds = (vx * bk.cos(xi) - vy * bk.sin(xi)) / (1.0 - n * curvature)
    dn = vx * bk.sin(xi) + vy * bk.cos(xi)
    dxi = r - curvature * ds
    ddelta = u[0]
    return [dvx, dvy, dr, dn, dxi, ddelta], ds


PATH_CONSTRAINTS = (ocp.PathConstraint("friction_ellipse_front", -math.inf, 1.0),
                    ocp.PathConstraint("friction_ellipse_rear", -math.inf, 1.0),
                    ocp.PathConstraint("power_fraction", -math.inf, 1.0))


def path_values(x, u, p: Parameters, bk=None):
    """Section 3 path constraints, normalised: the two friction ellipses, Fx vx / Pmax."""
    F = axle_forces(x, u, p, bk)
    df, dr = F["mu_f"] * F["fzf"], F["mu_r"] * F["fzr"]
    front = (F["fxf"] / df) ** 2 + (F["fyf"] / df) ** 2
    rear = (F["fxr"] / dr) ** 2 + (F["fyr"] / dr) ** 2
    return [front, rear, u[1] * x[0] / p.power_limit_w]


def outputs(x, u, curvature, p: Parameters):
    """Named signals (numpy), for plots and CSV."""
    x = [np.asarray(v, float) for v in x]
    u = [np.asarray(v, float) for v in u]
    bk = backend.NUMPY
    F = axle_forces(x, u, p, bk)
    derivatives, ds = time_derivatives(x, u, np.asarray(curvature, float), p, bk)
    vx, vy, r = x[0], x[1], x[2]
    front, rear, power = path_values(x, u, p, bk)
    cos_d, sin_d = np.cos(x[5]), np.sin(x[5])
    ax = (F["fxf"] * cos_d - F["fyf"] * sin_d + F["fxr"] - p.drag_coefficient_n_s2_m2 * vx * vx) / p.mass_kg
    ay = (F["fyf"] * cos_d + F["fxf"] * sin_d + F["fyr"]) / p.mass_kg
    return {
        "speed_m_s": np.hypot(vx, vy),
        "slip_angle_front_rad": F["alpha_f"], "slip_angle_rear_rad": F["alpha_r"],
        "lateral_force_front_n": F["fyf"], "lateral_force_rear_n": F["fyr"],
        "longitudinal_force_front_n": F["fxf"], "longitudinal_force_rear_n": F["fxr"],
        "wheel_load_front_n": F["fzf"], "wheel_load_rear_n": F["fzr"],
        "longitudinal_acceleration_m_s2": ax, "lateral_acceleration_m_s2": ay,
        "friction_utilisation_front": np.sqrt(np.maximum(front, 0.0)),
        "friction_utilisation_rear": np.sqrt(np.maximum(rear, 0.0)),
        "power_fraction": power, "progress_rate_m_s": ds,
    }


def model(p: Parameters = Parameters(), parameters: tuple[str, ...] = ()) -> ocp.CurvilinearModel:
    """The section 2 model. ``parameters``: names of fields of :class:`Parameters` (e.g.
    ("friction_coefficient", "stiffness_factor")) that become NLP parameters — CasADi symbols
    in the equations, their values given per solve (``Problem.parameter_values``), so that one
    built NLP serves a sweep over them. Their values in ``p`` are checked as usual."""
    unknown = [n for n in parameters if n not in Parameters.__dataclass_fields__]
    if unknown:
        raise ocp.OCPError(f"VD-OCP-1: unknown parameter(s) {unknown}")
    symbols = None
    q = p
    if parameters:
        import copy

        import casadi as ca

        symbols = ca.SX.sym("theta", len(parameters))
        q = copy.copy(p)           # the checked values, then symbols in the named fields
        for i, name in enumerate(parameters):
            object.__setattr__(q, name, symbols[i])
    return ocp.CurvilinearModel(
        name="VD-OCP-1 single track",
        state_names=STATE_NAMES, control_names=CONTROL_NAMES,
        time_derivatives=lambda x, u, k: time_derivatives(x, u, k, q),
        path_constraints=PATH_CONSTRAINTS,
        path_values=lambda x, u: path_values(x, u, q),
        outputs=lambda x, u, k: outputs(x, u, k, p),
        state_scale=(20.0, 1.0, 1.0, 3.0, 0.3, 0.2),   # section 4 scaling
        control_scale=(1.0, 5000.0),
        parameter_names=tuple(parameters), parameter_symbols=symbols,
        bind=lambda values: model(p.replace(**values)),
    )


def problem(p: Parameters = Parameters(), intervals: int = 150,
            transcription: ocp.Transcription = ocp.Transcription("collocation", "legendre", 3),
            parameters: tuple[str, ...] = ()) -> ocp.Problem:
    """Section 3 with the section 4 discretisation and initial guess; ``parameters`` as in
    :func:`model` (their values from ``p``)."""
    return ocp.Problem(
        model=model(p, parameters), road=road(p), intervals=intervals, transcription=transcription,
        initial_state={STATE_NAMES[0]: p.initial_speed_m_s, STATE_NAMES[1]: 0.0, STATE_NAMES[2]: 0.0,
                       STATE_NAMES[3]: 0.0, STATE_NAMES[4]: 0.0, STATE_NAMES[5]: 0.0},
        state_bounds={STATE_NAMES[0]: p.speed_bounds_m_s,
                      STATE_NAMES[4]: (-p.heading_error_limit_rad, p.heading_error_limit_rad),
                      STATE_NAMES[5]: (-p.steer_limit_rad, p.steer_limit_rad)},
        control_bounds={CONTROL_NAMES[0]: (-p.steer_rate_limit_rad_s, p.steer_rate_limit_rad_s),
                        CONTROL_NAMES[1]: p.force_bounds_n},
        control_square_weights={CONTROL_NAMES[0]: p.steer_rate_weight},
        control_rate_weights={CONTROL_NAMES[1]: (p.force_rate_weight, p.force_rate_scale_n)},
        initial_guess={STATE_NAMES[0]: p.guess_speed_m_s},
        lateral_offset_state=STATE_NAMES[3],
        parameter_values={n: float(getattr(p, n)) for n in parameters},
    )


def solve(p: Parameters = Parameters(), intervals: int = 150,
          transcription: ocp.Transcription = ocp.Transcription(),
          options: ocp.SolverOptions = ocp.SolverOptions()) -> ocp.OCPResult:
    return ocp.solve(problem(p, intervals, transcription), options)


# --------------------------------------------------------------------------------------------
# the scenario (python -m scenarios run vd_ocp_1 --set N=150 --set mu=0.8 ...)
# --------------------------------------------------------------------------------------------
from scenarios.registry import Parameter, ScenarioResult, scenario  # noqa: E402

SCENARIO_PARAMETERS = (
    Parameter("N", 150, "-", "intervals in s (a multiple of 3)", low=3, high=3000),
    Parameter("mu", 1.0, "-", "friction coefficient (D = mu Fz)", low=0.05, high=3.0),
    Parameter("B", 10.0, "1/rad", "Magic Formula stiffness factor", low=0.1, high=100.0),
    Parameter("C", 1.9, "-", "Magic Formula shape factor", low=0.1, high=1.99),
    Parameter("E", 0.97, "-", "Magic Formula curvature factor", low=-10.0, high=0.999),
    Parameter("solver", "ipopt", "-", "NLP solver", choices=ocp.SOLVERS),
    Parameter("transcription", "collocation", "-", "transcription",
              choices=("collocation", "multiple_shooting")),
    Parameter("scheme", "legendre", "-", "collocation points", choices=("legendre", "radau")),
    Parameter("degree", 3, "-", "collocation degree", low=1, high=9),
    Parameter("steps", 4, "-", "RK4 steps per interval (multiple shooting)", low=1, high=100),
    Parameter("simple_bounds", True, "-",
              "pass variable bounds to the solver as bounds (false: as constraints, like Opti)"),
    Parameter("condensed", False, "-",
              "eliminate the collocation states per interval (same optimum, 8 NLP variables "
              "per interval; IPOPT; scenarios.ocp.condensed)"),
)


def _solver_options(values) -> ocp.SolverOptions:
    return ocp.SolverOptions(solver=values.solver, detect_simple_bounds=values.simple_bounds)


@scenario("vd_ocp_1", "VD-OCP-1 minimum-time 90 deg corner, single track, MF lateral tyres "
          "(optimal control, CasADi/IPOPT)", parameters=SCENARIO_PARAMETERS, uses_vehicle=False)
def run_scenario(setup, values):
    from scenarios.ocp import plots as ocp_plots

    p = Parameters().replace(friction_coefficient=values.mu, stiffness_factor=values.B,
                             shape_factor=values.C, curvature_factor=values.E)
    transcription = ocp.Transcription(values.transcription, values.scheme, values.degree, values.steps,
                                      condensed=values.condensed)
    result = solve(p, values.N, transcription, _solver_options(values))
    metrics = {
        "manoeuvre_time_s": result.manoeuvre_time_s,
        "objective_s": result.objective_s,
        "solver_iteration_count": result.iterations,
        "solve_time_s": result.solve_time_s,
        "build_time_s": result.build_time_s,
        "solver_status": result.status,
        # largest excess over any constraint row's bounds, relative to the row's scale (the
        # rows are written in scaled variables; see scenarios.ocp.OCPResult.metrics)
        "max_constraint_violation_ratio": result.constraint_violation,
        "worst_constraint": result.worst_constraint,
        "minimum_speed_m_s": float(np.min(result.states[STATE_NAMES[0]])),
        "exit_speed_m_s": float(result.states[STATE_NAMES[0]][-1]),
        "peak_front_slip_angle_rad": float(np.max(np.abs(result.outputs["slip_angle_front_rad"]))),
        "n_variables": result.n_variables,
        "n_constraints": result.n_constraints,
        "reference_manoeuvre_time_s": REFERENCE_TIME_S if _is_reference(values) else None,
    }
    notes = []
    if not result.success:
        notes.append(result.report())
    figure = ocp_plots.figure(result, labels=[f"mu={values.mu:g} B={values.B:g} C={values.C:g} "
                                              f"E={values.E:g}: T = {result.manoeuvre_time_s:.4f} s"],
                              title=f"VD-OCP-1, N = {values.N}, {result.transcription}, "
                                    f"{result.solver}: {result.status}")
    columns = result.to_columns()
    columns.update({f"{k}_at_points": v for k, v in result.outputs.items()})
    columns["arc_length_at_points_m"] = result.s_points_m
    return ScenarioResult(metrics=metrics, columns=columns, figure=figure,
                          inputs={"benchmark": "shared/bench/VD-OCP-1.md",
                                  "transcription": result.transcription, "model": MODEL_LINE},
                          notes=notes)


def _is_reference(values) -> bool:
    return (values.N == 150 and values.mu == 1.0 and values.B == 10.0 and values.C == 1.9
            and values.E == 0.97 and values.transcription == "collocation"
            and values.scheme == "legendre" and values.degree == 3)


def path_follower(p: Parameters = Parameters(), speed_m_s: float = 13.0):
    """A simple driver for :func:`scenarios.ocp.simulated_guess`: the steer angle tracks the
    kinematic steer L kappa plus feedback on the lateral offset and heading error, through the
    steer-rate limit; the force command holds ``speed_m_s`` [m/s] (proportional)."""
    def controller(s, x, curvature):
        vx, n, xi, delta = x[0], x[3], x[4], x[5]
        target = p.wheelbase_m * curvature - 0.1 * n - 1.0 * xi
        rate = max(-p.steer_rate_limit_rad_s, min(p.steer_rate_limit_rad_s, 4.0 * (target - delta)))
        force = max(p.force_bounds_n[0], min(p.force_bounds_n[1], 3000.0 * (speed_m_s - vx)))
        return [rate, force]
    return controller
