"""The understeer budget (Bundorf & Leffert, SAE 760713, 1976): the linear-range understeer
gradient K split into what the tyres, the load transfer, the suspension's kinematics and
compliance and the steering system each contribute.

    from vehicle import understeer_budget as ub
    b = ub.of_model(model, 22.0)          # from the model itself (exact CasADi derivatives)
    b.terms(), b.other_deg_per_g, b.understeer_gradient_deg_per_g, b.metrics()
    c = ub.linear_understeer_budget(params, params.chassis, steering=params.steering)

Two definitions that check each other (tests/vehicle/test_understeer_budget.py):

* :func:`of_model` differentiates the model's steady state (vehicle.steady_state, the one
  definition) with respect to the lateral acceleration at straight running, exactly (the
  implicit-function theorem on CasADi's jacobian), and splits the road-wheel kinematics
  K = alpha_f' - alpha_r' - Delta_f' + Delta_r' (' = d/d(a_y), alpha the axles' mean slip
  angles, Delta their steer corrections) into the terms below from the model's own outputs;
  what no term names (the drive force's F_x delta, the two-track's static forces turned at
  the track offsets, combined slip, Ackermann) is ``other``;
* :func:`linear_understeer_budget` is the closed form of the linear single-track with the same
  chassis (derived in its docstring): the model-based budget of the linear single-track equals
  it, term by term.

Terms (deg/g, positive = understeer), :data:`BUDGET_TERMS`: tyre cornering compliance
m (b/C_f - a/C_r)/L; lateral load transfer (the tyres' load sensitivity under the load
transfer); aligning torque (its share of the yaw balance); roll steer; roll camber; lateral-force
compliance steer; aligning-torque compliance steer; steering compliance (the steering system's
wind-up under the kingpin moments). Their sum with ``other`` is K on the steering-wheel basis
(ISO 4138: the steering-wheel angle over the overall ratio); without the steering compliance,
on the road-wheel basis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vehicle import steering as _steering
from vehicle import suspension as sus
from vehicle.suspension import DEG_PER_G

BUDGET_TERMS = ("tyre_cornering_compliance", "lateral_load_transfer", "aligning_torque",
                "roll_steer", "roll_camber", "lateral_force_compliance_steer",
                "aligning_torque_compliance_steer", "steering_compliance")
"""The budget's terms, in the order of Bundorf's table (metric keys
``understeer_budget.<term>_deg_per_g``; ``understeer_budget.other_deg_per_g`` besides)."""

@dataclass(frozen=True)
class UndersteerBudget:
    """The linear understeer gradient split into Bundorf's terms, each in deg/g (positive =
    understeer); floats, numpy arrays or CasADi expressions like the inputs.

    ``understeer_gradient_deg_per_g`` is their sum: K on the steering-wheel basis (the steering
    wheel angle over the overall ratio, ISO 4138, SAE J670),
    ``rigid_steering_understeer_gradient_deg_per_g`` the same without the steering compliance
    (K with a rigid steering system), ``road_wheel_understeer_gradient_deg_per_g`` the
    gradient of the mean front road-wheel angle itself, after all of the front axle's steer
    (K less the front axle's steer terms; its rear steer terms stay).
    ``roll_gradient_deg_per_g`` the body's, ``wheelbase_m``, ``steering_ratio`` (1) for the
    derived quantities.
    """

    tyre_cornering_compliance_deg_per_g: float
    lateral_load_transfer_deg_per_g: float
    aligning_torque_deg_per_g: float
    roll_steer_deg_per_g: float
    roll_camber_deg_per_g: float
    lateral_force_compliance_steer_deg_per_g: float
    aligning_torque_compliance_steer_deg_per_g: float
    steering_compliance_deg_per_g: float
    roll_gradient_deg_per_g: float
    wheelbase_m: float
    steering_ratio: float = 1.0
    other_deg_per_g: float = 0.0
    front_steer_deg_per_g: float = 0.0   # the front axle's part of the suspension's steer terms

    def terms(self) -> dict:
        """term name -> value [deg/g], in the order of BUDGET_TERMS (without ``other``)."""
        return {term: getattr(self, f"{term}_deg_per_g") for term in BUDGET_TERMS}

    @property
    def understeer_gradient_deg_per_g(self):
        """The sum of the terms and ``other``: K [deg/g] on the steering-wheel basis."""
        total = self.other_deg_per_g
        for value in self.terms().values():
            total = total + value
        return total

    @property
    def rigid_steering_understeer_gradient_deg_per_g(self):
        """K [deg/g] less the steering compliance: K with a rigid steering system."""
        return self.understeer_gradient_deg_per_g - self.steering_compliance_deg_per_g

    @property
    def road_wheel_understeer_gradient_deg_per_g(self):
        """d(mean front road-wheel angle - L/R)/d(a_y) [deg/g]: K less the front axle's steer
        (roll steer, compliance steer and steering compliance at the front)."""
        return (self.understeer_gradient_deg_per_g - self.steering_compliance_deg_per_g
                - self.front_steer_deg_per_g)

    @property
    def steering_wheel_angle_gradient_deg_per_g(self):
        """d(steering-wheel angle)/d(a_y) at constant radius [deg/g]: ratio x K."""
        return self.steering_ratio * self.understeer_gradient_deg_per_g

    @property
    def understeer_gradient_s2_per_m(self):
        """K [rad per m/s^2 = s^2/m] on the steering-wheel basis: the sum in SI units."""
        return self.understeer_gradient_deg_per_g / DEG_PER_G

    @property
    def characteristic_speed_m_s(self):
        """sqrt(L / K) [m/s] (K in rad per m/s^2); NaN where K <= 0 (numeric values only)."""
        k = np.asarray(self.understeer_gradient_s2_per_m, dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            v = np.where(k > 0.0, np.sqrt(self.wheelbase_m / np.where(k > 0.0, k, 1.0)), np.nan)
        return float(v) if v.ndim == 0 else v

    def metrics(self) -> dict:
        """Scenario metric keys: understeer_budget.<term>_deg_per_g and the totals."""
        out = {f"understeer_budget.{term}_deg_per_g": value
               for term, value in self.terms().items()}
        out["understeer_budget.other_deg_per_g"] = self.other_deg_per_g
        out["understeer_gradient_deg_per_g"] = self.understeer_gradient_deg_per_g
        out["rigid_steering_understeer_gradient_deg_per_g"] = (
            self.rigid_steering_understeer_gradient_deg_per_g)
        out["road_wheel_understeer_gradient_deg_per_g"] = (
            self.road_wheel_understeer_gradient_deg_per_g)
        out["steering_wheel_angle_gradient_deg_per_g"] = (
            self.steering_wheel_angle_gradient_deg_per_g)
        out["roll_gradient_deg_per_g"] = self.roll_gradient_deg_per_g
        return out


def linear_understeer_budget(params, chassis: sus.Chassis,
                             front: sus.TyreStiffnesses | None = None,
                             rear: sus.TyreStiffnesses | None = None, steering=None, *,
                             aligning_torque=True) -> UndersteerBudget:
    """The exact understeer budget of the LINEAR single-track with this chassis (deg/g).

    params: :class:`vehicle.VehicleParameters` (mass m, a, b, L, CG and roll-centre heights,
    tracks, g); chassis: :class:`vehicle.suspension.Chassis`; front, rear:
    :class:`vehicle.suspension.TyreStiffnesses` of one tyre of each axle (default:
    :func:`vehicle.suspension.axle_tyre_stiffnesses` of params' tyres); steering:
    :class:`vehicle.steering.Steering` (default: rigid); aligning_torque: False = tyres without
    aligning torque (the linear model's default), so N, dM_z/dgamma and their load
    sensitivities are 0.

    **The model.** Steady cornering at speed u and lateral acceleration a_y = u r (small angles,
    no longitudinal force). Axle j (f, r) with its two tyres; the pair's stiffnesses are twice
    one tyre's: C_j = 2C, N_j = 2N, Cg_j = 2 dF_y/dgamma, Ng_j = 2 dM_z/dgamma. Its slip angle
    alpha_j is the mean of the two wheels', alpha_f = delta_f - beta - a r/u and
    alpha_r = delta_r - beta + b r/u, delta_j the mean road-wheel steer. Every quantity is
    linear in a_y; ' below is d/d(a_y) at a_y = 0.

    * Roll: phi' = G = m h' / (K_phi - m g h') (module docstring).
    * Load transfer (right wheel +T_j a_y, left -T_j a_y). The pair's cornering stiffness
      C(F + dF) + C(F - dF) = 2C + O(dF^2) is even in dF: **load transfer alone has no
      first-order effect** (its loss of axle stiffness is of second order, zero in the linear
      range). It acts at first order through the mirrored static settings: in straight running
      the left wheel runs at the static slip angle alpha0 and camber +s, the right at -alpha0
      and -s (toe-in tau: alpha0 = -tau for a rigid suspension). With F_y = sigma F_y0(F_z) +
      C(F_z) alpha per wheel (sigma = +1 left, -1 right; F_y0 = F_y(0, F_z, s) the left wheel's
      static camber force, odd in gamma; C even), the loads F -+ dF add to the axle
          P_j = -2 T_j (alpha0_j C'_j + F'_y0,j),    Q_j = -2 T_j (alpha0_j N'_j + M'_z0,j)
      a side force P_j a_y and a moment Q_j a_y (' = d/dF_z). The wheel's own compliance
      yields to its static force and moment (an elastic toe):
      alpha0 = -tau + k (F_y0 + C alpha0) + q (M_z0 + N alpha0) with k, q its steer
      per N and per N m (:func:`vehicle.suspension.wheel_steer_correction_rad`), so
          alpha0 = (-tau + k F_y0 + q M_z0) / (1 - k C - q N).
    * Roll camber: each wheel's gamma changes by -kappa_j phi: axle force -Cg_j kappa_j phi,
      moment -Ng_j kappa_j phi.
    * Axle force and moment: Y_j = C_j alpha_j - Cg_j kappa_j phi + P_j a_y,
      M_j = N_j alpha_j - Ng_j kappa_j phi + Q_j a_y.
    * Equilibrium: Y_f + Y_r = m a_y, a Y_f - b Y_r + M = 0 (M = M_f + M_r), hence
          Y_f' = (m b - M') / L,     Y_r' = (m a + M') / L,
          alpha_j' = (Y_j' + Cg_j kappa_j G - P_j) / C_j,
      and, putting alpha_j' into M' = sum_j (N_j alpha_j' - Ng_j kappa_j G + Q_j):
          M' [1 + (N_f/C_f - N_r/C_r)/L] = (m/L)(b N_f/C_f + a N_r/C_r)
              + sum_j [N_j (Cg_j kappa_j G - P_j)/C_j - Ng_j kappa_j G + Q_j].
    * Steer. The steering-wheel angle on the road-wheel basis delta_H/i (i the overall ratio)
      becomes the mean front road-wheel angle through the steering compliance 1/k_s under the
      kingpin moment M_f - t_m Y_f (aligning torques and the lateral force on the mechanical
      trail t_m; :mod:`vehicle.steering`), and the suspension adds (ISO steer, understeer-signed
      coefficients eps roll steer, c lateral-force compliance per N of axle force, e
      aligning-torque compliance per N m of one wheel's torque):
          delta_f = delta_H/i + (M_f - t_m Y_f)/k_s - eps_f phi - c_f Y_f + e_f M_f/2
          delta_r =                                 + eps_r phi + c_r Y_r - e_r M_r/2
    * Kinematics: delta_f - delta_r = L r/u + alpha_f - alpha_r, so with L r/u = L a_y/u^2,
          K = d(delta_H/i)/d(a_y) - L/u^2
            = alpha_f' - alpha_r' - (delta_f - delta_H/i)' + delta_r'.

    **The terms** (rad per m/s^2; x 180/pi x g for deg/g), whose sum is K exactly:

    * tyre cornering compliance   m (b/C_f - a/C_r) / L           (the rigid car's K)
    * lateral load transfer       -P_f/C_f + P_r/C_r
    * aligning torque             -M' (1/C_f + 1/C_r) / L          (the torques' share of the yaw
                                  balance: M' < 0 loads the front and unloads the rear)
    * roll camber                 G (kappa_f Cg_f/C_f - kappa_r Cg_r/C_r)
    * roll steer                  G (eps_f + eps_r)
    * lateral-force compliance    c_f Y_f' + c_r Y_r'  (= c_j m l_j/L per axle without aligning
                                  torque: c_f m b/L + c_r m a/L)
    * aligning-torque compliance  -(e_f M_f' + e_r M_r') / 2
                                  (M_j' = N_j alpha_j' - Ng_j kappa_j G + Q_j)
    * steering compliance         (t_m Y_f' - M_f') / k_s

    Y_j', M_j' are the exact gradients of the full model, so the coupling of the terms (e.g. the
    roll camber's aligning torque) lands in the term that acts on the steer it causes, never
    twice. The steer terms do not change the forces: removing the roll steer or the steering
    compliance changes K by exactly its term; removing a per-wheel compliance also changes the
    static slip angle alpha0 it yields to, hence the lateral-load-transfer term (exactly so
    when there is no static toe or camber force).

    The closed form is exact for that model: tests/vehicle/test_suspension.py solves it wheel by
    wheel (four tyres, each compliance on its own wheel's force, the rack coupling the fronts)
    and differences the steady states. Not in it: the two-track's static toe and camber forces
    turned by the steer at the track offsets (a yaw moment sum_j t_j F_pre,j delta_j, F_pre the
    left wheel's static force F_y0 + C alpha0; speed dependent through delta_f = L a_y / u^2 +
    ...), the drive force's share F_x delta of the front side force, and the second-order loss
    of axle stiffness with load transfer.
    """
    p = params
    if front is None or rear is None:
        default_front, default_rear = sus.axle_tyre_stiffnesses(p)
        front = default_front if front is None else front
        rear = default_rear if rear is None else rear
    steering = _steering.rigid() if steering is None else steering
    m, a, b, L = p.mass_kg, p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m
    G = sus.roll_gradient_rad_per_m_s2(p, chassis)
    T = sus.lateral_load_transfer_coefficients_n_per_m_s2(p, chassis)

    axles = {}
    for j, (name, t) in enumerate((("front", front), ("rear", rear))):
        ax = chassis.axle(name)
        q = linear_axle(chassis, name, t, aligning_torque)
        axles[name] = dict(
            q, P=T[j] * q["per_load_y"], Q=T[j] * q["per_load_m"],
            kappa=ax.roll_camber_rad_per_rad, eps=ax.roll_steer_rad_per_rad,
            c=ax.lateral_force_compliance_steer_rad_per_n,
            e=ax.aligning_torque_compliance_steer_rad_per_n_m)
    f, r = axles["front"], axles["rear"]

    # the aligning torques' gradient M' (the one coupled unknown)
    forced = 0.0
    for q in (f, r):
        forced = forced + q["N"] * (q["Cg"] * q["kappa"] * G - q["P"]) / q["C"] \
            - q["Ng"] * q["kappa"] * G + q["Q"]
    moment = ((m / L) * (b * f["N"] / f["C"] + a * r["N"] / r["C"]) + forced) / (
        1.0 + (f["N"] / f["C"] - r["N"] / r["C"]) / L)
    y_f = (m * b - moment) / L
    y_r = (m * a + moment) / L
    for q, y in ((f, y_f), (r, y_r)):
        q["Y"] = y
        q["alpha"] = (y + q["Cg"] * q["kappa"] * G - q["P"]) / q["C"]
        q["M"] = q["N"] * q["alpha"] - q["Ng"] * q["kappa"] * G + q["Q"]

    terms = dict(
        tyre_cornering_compliance=m * (b / f["C"] - a / r["C"]) / L,
        lateral_load_transfer=-f["P"] / f["C"] + r["P"] / r["C"],
        aligning_torque=-moment * (1.0 / f["C"] + 1.0 / r["C"]) / L,
        roll_steer=G * (f["eps"] + r["eps"]),
        roll_camber=G * (f["kappa"] * f["Cg"] / f["C"] - r["kappa"] * r["Cg"] / r["C"]),
        lateral_force_compliance_steer=f["c"] * f["Y"] + r["c"] * r["Y"],
        aligning_torque_compliance_steer=-0.5 * (f["e"] * f["M"] + r["e"] * r["M"]),
        steering_compliance=steering.compliance_rad_per_n_m * (
            steering.mechanical_trail_m * f["Y"] - f["M"]),
    )
    front_steer = G * f["eps"] + f["c"] * f["Y"] - 0.5 * f["e"] * f["M"]
    return UndersteerBudget(**{f"{k}_deg_per_g": v * DEG_PER_G for k, v in terms.items()},
                            roll_gradient_deg_per_g=G * DEG_PER_G, wheelbase_m=L,
                            steering_ratio=steering.ratio,
                            front_steer_deg_per_g=front_steer * DEG_PER_G)


def linear_axle(chassis: sus.Chassis, axle: str, tyre: sus.TyreStiffnesses,
                aligning_torque: bool = True) -> dict:
    """One axle of the linear single-track (the model of :func:`linear_understeer_budget`,
    whose per-axle coefficients the linear vehicle.single_track integrates) from one tyre's
    stiffnesses ``tyre`` (:class:`vehicle.suspension.TyreStiffnesses`): a dict of the pair's
    ``C``, ``N``, ``Cg``, ``Ng`` (twice one tyre's; N and Ng 0 without aligning torque), the
    left wheel's static slip angle ``static_alpha`` [rad] (alpha0 = (-tau + k F_y0 + q M_z0) /
    (1 - k C - q N): toe-in yielded by its own compliance under the static camber force and
    moment and the toe's own force; -toe when rigid), and the axle's side force and moment per
    N of the right wheel's load gain, ``per_load_y`` = -2 (alpha0 C' + F'_y0) [1] and
    ``per_load_m`` = -2 (alpha0 N' + M'_z0) [m] (the budget's P_j, Q_j per T_j a_y)."""
    t = tyre
    on = 1.0 if aligning_torque else 0.0
    slope = sus.wheel_steer_correction_slope(chassis, axle, t.cornering_stiffness_n_per_rad,
                                             on * t.aligning_stiffness_n_m_per_rad)
    static_alpha = sus.wheel_steer_correction_rad(
        chassis, axle, "left", 0.0, t.camber_force_n, on * t.camber_moment_n_m) / (1.0 - slope)
    return dict(
        C=2.0 * t.cornering_stiffness_n_per_rad,
        N=2.0 * on * t.aligning_stiffness_n_m_per_rad,
        Cg=2.0 * t.camber_stiffness_n_per_rad,
        Ng=2.0 * on * t.camber_aligning_stiffness_n_m_per_rad,
        static_alpha=static_alpha,
        per_load_y=-2.0 * (static_alpha * t.cornering_stiffness_load_sensitivity_per_rad
                           + t.camber_force_load_sensitivity),
        per_load_m=-2.0 * on * (static_alpha * t.aligning_stiffness_load_sensitivity_m_per_rad
                                + t.camber_moment_load_sensitivity_m))


# ------------------------------------------------------------------ from the model

OUTPUT_CORNERS = ("fl", "fr", "rl", "rr")


def _budget_functions(model):
    """CasADi Functions (cached on the model): z -> the outputs the budget reads, and their
    jacobian dy/dz (z the steady-state unknowns of vehicle.steady_state)."""
    import casadi
    from vehicle import steady_state
    cache = model.__dict__.get("_budget_functions")
    if cache is not None:
        return cache
    layout = steady_state.unknowns(model)
    z = casadi.SX.sym("z", len(layout))
    x, u, _, _ = steady_state._state_and_input(model, z)
    out = model.outputs(x, u)
    names = ["roll_angle_rad", "steering_compliance_steer_rad"]
    for corner in OUTPUT_CORNERS:
        names += [f"{key}_{corner}{unit}" for key, unit in (
            ("slip_angle", "_rad"), ("slip_ratio", ""), ("wheel_load", "_n"), ("camber", "_rad"),
            ("aligning_torque", "_n_m"), ("roll_steer", "_rad"),
            ("lateral_force_compliance_steer", "_rad"),
            ("aligning_torque_compliance_steer", "_rad"))]
    y = casadi.vertcat(*[casadi.SX(out.get(name, 0.0)) for name in names])
    function = casadi.Function("budget_outputs", [z], [y, casadi.jacobian(y, z)])
    cache = (function, {name: k for k, name in enumerate(names)})
    model.__dict__["_budget_functions"] = cache
    return cache


def _tyre_slopes(t, kappa, alpha, load, camber):
    """(dF_y/dalpha, dF_y/dgamma, dF_y/dF_z) [N/rad, N/rad, N/N] of tyre t at this operating
    point, exact (CasADi)."""
    import casadi
    from tyre import backend as _backend
    v = casadi.SX.sym("v", 3)
    _, fy, _ = t.forces_unchecked(kappa, v[0], v[1], v[2], _backend.CASADI)
    slope = casadi.Function("slope", [v], [casadi.jacobian(fy, v)])
    row = np.asarray(slope([alpha, load, camber]), dtype=float).ravel()
    return row[0], row[2], row[1]


def of_model(model, speed_m_s) -> UndersteerBudget:
    """The understeer budget of a vehicle model at straight running and forward speed speed_m_s
    [m/s] (module docstring), exactly: z' = dz/d(a_y) at a_y = 0 from the steady state of
    vehicle.steady_state (mode "lateral_acceleration", the forward speed held) by the
    implicit-function theorem on its exact jacobian, y' = (dy/dz) z' for the model's outputs, and
    each tyre's slopes at its own operating point. K = (steer angle)' - L/u^2 (the steer input
    being the steering-wheel angle over the ratio); the terms (rad per m/s^2 before the deg/g
    factor), with C_j the sum of the axle's tyres' dF_y/dalpha:

    * tyre cornering compliance m (b/C_f - a/C_r)/L;
    * aligning torque -M' (1/C_f + 1/C_r)/L, M' the summed aligning torques' (0 when the model's
      yaw balance has none);
    * lateral load transfer -sum_f (dF_y/dF_z) F_z'/C_f + sum_r (dF_y/dF_z) F_z'/C_r;
    * roll camber -sum_f (dF_y/dgamma) gamma'/C_f + sum_r (dF_y/dgamma) gamma'/C_r;
    * roll steer, lateral-force and aligning-torque compliance steer: -(mean front part)' +
      (mean rear part)' of the steer corrections; steering compliance -(M_k/k_s)';
    * other: K less all of them (combined slip, the drive force's F_x delta, a two-track's
      static forces turned at the track offsets, Ackermann, the loops' residuals).

    At walking pace "other" dominates: its two named parts act through the steer per unit a_y,
    L/u^2. The sedan's front-drive force (its rolling resistance, about 171 N, all at the front)
    turned by the steer gives -F_x L/(u^2 C_f), about -2.24/u^2 deg/g; a two-track's static
    camber/toe side forces at +-t/2 about +2.1/u^2. So K is -8.2 deg/g (single track) at
    0.5 m/s, 2.03 at 2 m/s and 2.73 at 22 m/s; finite differences of the steady state agree at
    every speed, so these are the equations' values, not a numerical artefact. They are
    gradients at a_y -> 0, which at such speeds (a_y at full lock about 0.05 m/s^2 at 0.5 m/s)
    describe no reachable corner: read the budget at road speeds.
    """
    from vehicle import steady_state
    from vehicle.model import check_speed
    speed = check_speed(speed_m_s)
    p = model.params
    state = steady_state.solve(model, speed, "lateral_acceleration", 0.0, held_speed="forward")
    z0 = state.unknowns(model)
    function = steady_state.casadi_function(model, "lateral_acceleration", held_speed="forward")
    _, J = function(z0, np.array([speed, 0.0]))
    J = np.asarray(J, dtype=float)
    rhs = np.zeros(len(z0))
    rhs[-1] = 1.0                         # the closure row is a_y - value: dF/dvalue = -e_last
    dz = np.linalg.solve(J, rhs)
    outputs, index = _budget_functions(model)
    y, dy = outputs(z0)
    y = np.asarray(y, dtype=float).ravel()
    slope = np.asarray(dy, dtype=float) @ dz
    value = lambda name: y[index[name]]         # noqa: E731
    rate = lambda name: slope[index[name]]      # noqa: E731
    layout = steady_state.unknowns(model)
    m, a, b, L = p.mass_kg, p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m
    K = dz[layout.steer_angle_rad] - L / speed ** 2
    tyres = p.corner_tyres          # each mounted on its side (TYRESIDE)
    own = getattr(model, "budget_tyre_slopes", None)
    slopes = own(value) if own is not None else None
    if slopes is None:
        slopes = [_tyre_slopes(t, value(f"slip_ratio_{c}"), value(f"slip_angle_{c}_rad"),
                               value(f"wheel_load_{c}_n"), value(f"camber_{c}_rad"))
                  for t, c in zip(tyres, OUTPUT_CORNERS)]
    C = (slopes[0][0] + slopes[1][0], slopes[2][0] + slopes[3][0])
    sides = ((0, 1), (2, 3))
    with_torque = getattr(model, "aligning_torque", True)
    moment = sum(rate(f"aligning_torque_{c}_n_m") for c in OUTPUT_CORNERS) if with_torque \
        else 0.0

    def axle_sum(j, position, name, unit):
        return sum(slopes[k][position] * rate(f"{name}_{OUTPUT_CORNERS[k]}{unit}")
                   for k in sides[j])

    def steer(name, axle=None):
        front = 0.5 * (rate(f"{name}_fl_rad") + rate(f"{name}_fr_rad"))
        rear = 0.5 * (rate(f"{name}_rl_rad") + rate(f"{name}_rr_rad"))
        return {None: -front + rear, "front": -front}[axle]

    terms = dict(
        tyre_cornering_compliance=m * (b / C[0] - a / C[1]) / L,
        lateral_load_transfer=(-axle_sum(0, 2, "wheel_load", "_n") / C[0]
                               + axle_sum(1, 2, "wheel_load", "_n") / C[1]),
        aligning_torque=-moment * (1.0 / C[0] + 1.0 / C[1]) / L,
        roll_steer=steer("roll_steer"),
        roll_camber=(-axle_sum(0, 1, "camber", "_rad") / C[0]
                     + axle_sum(1, 1, "camber", "_rad") / C[1]),
        lateral_force_compliance_steer=steer("lateral_force_compliance_steer"),
        aligning_torque_compliance_steer=steer("aligning_torque_compliance_steer"),
        steering_compliance=-rate("steering_compliance_steer_rad"),
    )
    other = K - sum(terms.values())
    front_steer = sum(steer(name, "front") for name in (
        "roll_steer", "lateral_force_compliance_steer", "aligning_torque_compliance_steer"))
    return UndersteerBudget(**{f"{k}_deg_per_g": v * DEG_PER_G for k, v in terms.items()},
                            roll_gradient_deg_per_g=rate("roll_angle_rad") * DEG_PER_G,
                            wheelbase_m=L, steering_ratio=p.steering.ratio,
                            other_deg_per_g=other * DEG_PER_G,
                            front_steer_deg_per_g=front_steer * DEG_PER_G)
