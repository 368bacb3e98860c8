"""The project's vehicle models (vehicle.single_track / vehicle.two_track) as optimal-control
models in road coordinates — the same equations, called symbolically through ``m.rhs``.

States: the model's dynamic states (``m.dynamic_state_names``: vx, vy, yaw rate and, for the
two-track, the four wheel speeds), then the lateral offset n [m], the heading error xi [rad] and
the road-wheel steer angle delta [rad] (an actuator state, so that the steer *rate* is the
control, as in VD-OCP-1). Controls: steer rate [rad/s] and the total longitudinal force command
[N], turned into the model's inputs by ``m.control`` (drive layout and brake balance).

The model's own path states (x, y, yaw) are replaced by the curvilinear ones: they do not enter
the body equations, so they are passed as zeros and their derivatives dropped;
ds/dt = (vx cos xi - vy sin xi)/(1 - n kappa), dn/dt = vx sin xi + vy cos xi,
dxi/dt = r - kappa ds/dt (VD-OCP-1, section 2).

No friction ellipse is imposed: the tyre model limits the forces itself (the paper's combined
slip). The power limit Fx vx <= P_max is a path constraint; on the single track so is each wheel's
share of the force command against its tyre's pure-slip peak, |F_cmd,wheel| <= 0.98 D(Fz): that
model turns the command into slip through the tyre's inverse (``Tyre.slip_ratio_for_force``),
which holds a command beyond the peak at 0.999 D (``tyre.mf87.FORCE_RATIO_MAX``), a flat spot on
which IPOPT ran 3 000 iterations without converging (results/vd_ocp_1_fidelity.json before
this bound); the margin to 0.999 keeps the slip's slope in the command moderate
(COMMAND_UTILISATION_LIMIT, measured there). The bound holds the final evaluation of the
model's load-transfer loop, not its first two (at guessed loads), whose commands reach 1.12 D:
the model's commands are therefore held smoothly from 0.99 D on, below the inversion's hold
(COMMAND_HOLD_FROM), and the brake/drive split of the command, whose slope jumps at F = 0, is
blended over |F| < 50 N (COMMAND_BLEND_N): both were kinks at the optimum of tyres.peak = 1.05.
The two-track needs no such bound: its wheel torques spin the wheels, and the slip follows;
its brake/drive split of the command (the wheel torques) has the same kink at F = 0 and is
blended over the same |F| < 50 N (vehicle.two_track: command_blend_n).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import casadi as ca

from tyre import backend
from tyre.mf87 import FORCE_RATIO_MAX

from scenarios import ocp

CURVILINEAR_STATES = ("lateral_offset_m", "heading_error_rad", "steer_angle_rad")
CONTROL_NAMES = ("steer_rate_rad_s", "longitudinal_force_n")
CORNERS = (("fl", "front"), ("fr", "front"), ("rl", "rear"), ("rr", "rear"))
# a wheel's force command over its tyre's pure-slip peak on the single track (module
# docstring). Measured on VD-OCP-1, N = 30, IPOPT from the benchmark's optimum: at the
# inversion's own hold (FORCE_RATIO_MAX = 0.999) 3 000 iterations without convergence (lifted
# and condensed); at 0.99 lifted 59 and condensed 74 iterations, but the same condensed NLP with
# tyre factors as parameters (equal to round-off) ran past 400; at 0.98 lifted 70, condensed 52,
# parametric condensed 52 (T = 6.535771 s, equal to 1e-15; all before the command smoothing
# below). d arcsin(r)/dr = 1/sqrt(1 - r^2), the slip's slope in the command, is 22 at 0.999, 7 at
# 0.99, 5 at 0.98. The bound costs about 2 ms of T per 1 % of command (6.53339 s at 0.99).
COMMAND_UTILISATION_LIMIT = 0.98
assert COMMAND_UTILISATION_LIMIT < FORCE_RATIO_MAX
# the single track's command smoothing (vehicle.single_track: command_blend_n, command_hold_from;
# module docstring). Measured on VD-OCP-1, N = 30, sweep tyres.peak 0.9-1.1 (condensed,
# parametric, from the benchmark's optimum): without it 1.05 stopped at 500 iterations (primal
# infeasibility 1e-4..1e-3), its iterates crossing two kinks. (1) The optimum's command on
# interval 11 is 0 N (the neighbours' -180 N at 1.0, +202 N at 1.1), where the brake/drive
# split's slope jumps (front 0.7 -> 0, rear 0.3 -> 1): crossed in 34 of the last 100
# iterations. (2) The 0.999 D hold of the inversion at the loads the load-transfer loop
# guesses (its first two evaluations; commands reach 1.12 D there, the final ones <= 0.98 D):
# rr on interval 1, rl on interval 14 crossed it 15-85 times in 150 iterations. Either alone
# smoothed, 1.05 still fails; both: it converges, and 0.9-1.1 move by < 5e-5 s.
# The two-track (vehicle.two_track: command_blend_n, the same blend of its wheel torques'
# split): without it tyres.peak = 1.05 stopped at 500 iterations (N = 30, Opti, from the
# benchmark's optimum; 0.95 and 1.0 converged), the optimum's command on interval 11 being
# 0 N; in the last 150 iterations it changed sign in 129 of 149 steps (-43 .. +217 N), the
# split's only branch crossed (no other fmax/fmin/abs/where of the model's numpy path
# flipped). With it 1.05 converges in 67 iterations; 0.95 and 1.0 move by < 1e-6 s.
COMMAND_BLEND_N = 50.0
COMMAND_HOLD_FROM = 0.99
POWER_LIMIT_W = 150e3   # VD-OCP-1's P_max


def vd_ocp_1_car(base="midsize_sedan", tyre_name="bakker1987"):
    """VehicleParameters with the VD-OCP-1 car's data (m, Iz, lf, lr, h, drag cA = 0.43 N s^2/m^2,
    rear drive, 70 % front braking, no rolling resistance, no static camber) on the project's
    tyre; the track widths, wheel radius and inertia of ``base`` (needed by the two-track only);
    a rigid chassis (VehicleParameters.rigid(): the benchmark's car has no kinematics or
    compliance, so ``base``'s are left out)."""
    import vehicle

    p = vehicle.load(base)
    return p.replace(name="vd_ocp_1_car", mass_kg=1500.0, yaw_inertia_kg_m2=2500.0,
                     wheelbase_m=2.6, cg_to_front_axle_m=1.2, cg_height_m=0.55,
                     drag_area_m2=2.0 * 0.43 / p.air_density_kg_m3,
                     rolling_resistance_coefficient=0.0, drive_layout="rear",
                     brake_front_fraction=0.7, static_camber_front_rad=0.0,
                     static_camber_rear_rad=0.0, tyre_front=tyre_name,
                     tyre_rear=tyre_name).rigid()


def curvilinear(m, power_limit_w: float = POWER_LIMIT_W,
                name: str | None = None) -> ocp.CurvilinearModel:
    """A :class:`scenarios.ocp.CurvilinearModel` of the vehicle model ``m`` (the single track
    with its commands smoothed, COMMAND_BLEND_N and COMMAND_HOLD_FROM, the two-track with its
    command's split blended over COMMAND_BLEND_N, unless ``m`` has a smoothing of its own)."""
    # the single track's force commands are bounded by its tyres' peaks (module docstring)
    limited = "longitudinal_force_n" in m.input_names
    if not m.smooth_commands:
        hold = {"command_hold_from": COMMAND_HOLD_FROM} if limited else {}
        m = m.with_options(command_blend_n=COMMAND_BLEND_N, **hold)
    dynamic = tuple(m.dynamic_state_names)
    index = {n: m.state_index(n) for n in dynamic}
    nd = len(dynamic)
    i_vx, i_vy, i_r = (dynamic.index(n) for n in ("vx_m_s", "vy_m_s", "yaw_rate_rad_s"))
    wheel_radius = m.params.wheel_radius_m

    def full_state(x, bk):
        parts = [0.0] * m.n_states
        for j, n in enumerate(dynamic):
            parts[index[n]] = x[j]
        if bk is backend.CASADI:
            return ca.vertcat(*parts)
        return np.array([np.asarray(p, float) * np.ones_like(np.asarray(x[0], float)) for p in parts])

    last: list = []     # the last symbolic evaluation: (x, u, outputs), for path_values

    def derivatives(x, u, curvature):
        bk = backend.select(*[x[i] for i in range(nd + 3)], u[0], u[1])
        vx, vy, r = x[i_vx], x[i_vy], x[i_r]
        n, xi, delta = x[nd], x[nd + 1], x[nd + 2]
        inputs = m.control(delta, u[1])
        if limited and bk is backend.CASADI:
            # one evaluation gives the derivatives and the outputs the path values read (the
            # transcriptions ask for both at the same symbols): no second copy of the model
            full = full_state(x, bk)
            evaluation = m.evaluate([full[i] for i in range(m.n_states)],
                                    [inputs[i] for i in range(m.n_inputs)], bk, outputs=True)
            dx = evaluation.derivative
            last[:] = [(x, u, evaluation.outputs)]
        else:
            dx = m.rhs(full_state(x, bk), inputs)
        ds = (vx * bk.cos(xi) - vy * bk.sin(xi)) / (1.0 - n * curvature)
        body = [dx[index[name]] for name in dynamic]
        return body + [vx * bk.sin(xi) + vy * bk.cos(xi), r - curvature * ds, u[0]], ds

    def path_values(x, u):
        power = [u[1] * x[i_vx] / power_limit_w]
        if not limited:
            return power
        if last and last[0][0] is x and last[0][1] is u:
            out = last[0][2]
        else:
            bk = backend.select(*[x[i] for i in range(nd + 3)], u[0], u[1])
            out = m.outputs(full_state(x, bk), m.control(x[nd + 2], u[1]))
        return power + [command_utilisation(out, corner, axle) for corner, axle in CORNERS]

    def command_utilisation(out, corner, axle):
        """A wheel's force command over its tyre's peak |Fx0| at its load."""
        t = m.params.tyre_front if axle == "front" else m.params.tyre_rear
        load = out[f"wheel_load_{corner}_n"]
        return out[f"longitudinal_force_command_{corner}_n"] / t.peak_longitudinal_force(load)

    def outputs(x, u, curvature):
        x = np.asarray(x, float)
        u = np.asarray(u, float)
        inputs = m.control(x[nd + 2], u[1])
        out = m.outputs(full_state(list(x), backend.NUMPY), inputs)
        out = {k: np.asarray(v, float) for k, v in out.items()}
        result = {k: out[k] for k in ("speed_m_s", "slip_angle_front_rad", "slip_angle_rear_rad",
                                      "lateral_acceleration_m_s2",
                                      "longitudinal_acceleration_m_s2")}
        result.update({k: v for k, v in out.items() if k.startswith(("wheel_load_", "slip_ratio_",
                                                                      "tyre_force_"))})
        for axle, tyre_object, corners in (("front", m.params.tyre_front, ("fl", "fr")),
                                           ("rear", m.params.tyre_rear, ("rl", "rr"))):
            use = []
            for c in corners:
                fz = out[f"wheel_load_{c}_n"]
                force = np.hypot(out[f"tyre_force_x_{c}_n"], out[f"tyre_force_y_{c}_n"])
                use.append(force / tyre_object.peak_side_force(np.maximum(fz, 1.0)))
            result[f"friction_utilisation_{axle}"] = np.maximum(*use)
        result["power_fraction"] = u[1] * x[i_vx] / power_limit_w
        if limited:
            for corner, axle in CORNERS:
                result[f"command_utilisation_{corner}"] = command_utilisation(out, corner, axle)
        return result

    scale = []
    for n in dynamic:
        scale.append({"vx_m_s": 20.0, "vy_m_s": 1.0, "yaw_rate_rad_s": 1.0}.get(n, 20.0 / wheel_radius))
    return ocp.CurvilinearModel(
        name=name or f"{m.name} ({m.params.tyre_front.name} tyres)",
        state_names=dynamic + CURVILINEAR_STATES, control_names=CONTROL_NAMES,
        time_derivatives=derivatives,
        path_constraints=(ocp.PathConstraint("power_fraction", -math.inf, 1.0),) + tuple(
            ocp.PathConstraint(f"command_utilisation_{corner}", -COMMAND_UTILISATION_LIMIT,
                               COMMAND_UTILISATION_LIMIT) for corner, _ in CORNERS if limited),
        path_values=path_values, outputs=outputs,
        state_scale=tuple(scale) + (3.0, 0.3, 0.2), control_scale=(1.0, 5000.0))


def problem(m, road: ocp.Road, intervals: int = 150, guess: ocp.OCPResult | None = None,
            initial_speed_m_s: float = 25.0, transcription=ocp.Transcription(),
            power_limit_w: float = POWER_LIMIT_W, steer_limit_rad: float = 0.5,
            force_bounds_n=(-15000.0, 7000.0)) -> ocp.Problem:
    """The VD-OCP-1 problem (bounds, costs, initial state) on vehicle model ``m``.

    guess: a previous solution on the same road and N (states matched by name: vx, vy, r, n, xi,
    delta and the controls; wheel speeds from vx / R); otherwise the benchmark's constant guess.
    """
    cm = curvilinear(m, power_limit_w)
    x0, _ = m.straight_running(initial_speed_m_s)
    dynamic = m.dynamic_state_names
    initial = {n: float(x0[m.state_index(n)]) for n in dynamic}
    initial.update({n: 0.0 for n in CURVILINEAR_STATES})
    names = {"vx_m_s": "longitudinal_velocity_m_s", "vy_m_s": "lateral_velocity_m_s",
             "yaw_rate_rad_s": "yaw_rate_rad_s"}
    R = m.params.wheel_radius_m
    if guess is None:
        initial_guess = {"vx_m_s": 20.0}
        initial_guess.update({n: 20.0 / R for n in dynamic if n.startswith("wheel_speed")})
    else:
        source = guess.states
        initial_guess = {}
        for n in dynamic:
            key = names.get(n, n)
            if key in source:
                initial_guess[n] = source[key]
            elif n in source:
                initial_guess[n] = source[n]
        vx = initial_guess.get("vx_m_s", 20.0)
        for n in dynamic:
            if n.startswith("wheel_speed"):
                initial_guess[n] = np.asarray(vx) / R
        for n in CURVILINEAR_STATES:
            if n in source:
                initial_guess[n] = source[n]
        for n in CONTROL_NAMES:
            if n in guess.controls:
                initial_guess[n] = guess.controls[n]
    return ocp.Problem(
        model=cm, road=road, intervals=intervals, transcription=transcription,
        initial_state=initial,
        state_bounds={"vx_m_s": (5.0, 50.0), "heading_error_rad": (-math.pi / 2, math.pi / 2),
                      "steer_angle_rad": (-steer_limit_rad, steer_limit_rad)},
        control_bounds={"steer_rate_rad_s": (-1.0, 1.0), "longitudinal_force_n": tuple(force_bounds_n)},
        control_square_weights={"steer_rate_rad_s": 1e-4},
        control_rate_weights={"longitudinal_force_n": (1e-4, 1000.0)},
        initial_guess=initial_guess, lateral_offset_state="lateral_offset_m")


def parametric(kind: str, params, factors, road: ocp.Road, intervals: int = 30,
               guess: ocp.OCPResult | None = None, transcription=ocp.Transcription(),
               **options) -> ocp.Problem:
    """:func:`problem` on the project model ``kind`` ("single_track" | "two_track") of vehicle
    parameters ``params``, with tyre factors as the NLP's parameters: ``factors`` are sweep names
    (``front.Q``, ``rear.Q``, ``tyres.Q`` with Q one of the tyre's ``variant_quantities()``;
    1 = the tyre as given), or a mapping of such names to values (the problem's
    ``parameter_values``; else 1 each); the values per solve in ``ocp.solve(..., parameters=...)``.

    The model's tyres take CasADi symbols for the factors (``Tyre.variant`` accepts them), so
    a condensed NLP (``Transcription(condensed=True)``) is built once for every value; the
    Opti formulation puts the problem's ``parameter_values`` into its equations when built.
    The initial state is the straight running of the tyres at those values: the two-track's
    wheel speeds depend on the tyres' slip stiffness (the single track's do not: it has none).
    ``options``: :func:`problem`'s keywords (initial_speed_m_s, power_limit_w, ...)."""
    from scenarios.studies.factors import TYRE_TARGETS, build_model, with_factors

    names = tuple(factors)
    if not names:
        raise ocp.OCPError("parametric: no factors given; use problem() for a fixed model")
    for name in names:   # a name of no axle would change nothing (factors.axle_factors skips it)
        target, _, quantity = str(name).partition(".")
        if target not in TYRE_TARGETS or not quantity:
            raise ocp.OCPError(f"parametric: factor {name!r}; expected front.Q, rear.Q or "
                               f"tyres.Q with Q a quantity of the tyre's variant_quantities()")
    values = ({n: float(v) for n, v in factors.items()} if hasattr(factors, "items")
              else {n: 1.0 for n in names})
    symbols = ca.SX.sym("tyre_factors", len(names))
    power = options.get("power_limit_w", POWER_LIMIT_W)

    def model_at(at):   # the vehicle model with the factors at these values (floats or SX)
        return build_model(with_factors(params, dict(zip(names, at))), kind)

    base = problem(model_at([values[n] for n in names]), road, intervals, guess, **options,
                   transcription=transcription)
    label = base.model.name

    def bind(at):
        return curvilinear(model_at([float(at[n]) for n in names]), power, name=label)

    symbolic = curvilinear(model_at([symbols[i] for i in range(len(names))]), power, name=label)
    model = dataclasses.replace(symbolic, parameter_names=names, parameter_symbols=symbols,
                                bind=bind)
    return dataclasses.replace(base, model=model, parameter_values=values)
