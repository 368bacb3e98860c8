"""Suspension kinematics and compliance, roll, and the closed-form understeer budget.

The closed form of vehicle.suspension.linear_understeer_budget is checked against an independent
numeric solution: the linear single-track's steady state written wheel by wheel (four tyres,
each at its own load, camber, toe and compliance steer, the steering rack coupling the fronts),
solved as one linear system with numpy at a_y = +h and -h and differenced.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import vehicle
from vehicle import steering as st
from vehicle import suspension as sus
from vehicle import understeer_budget as ub

D = math.pi / 180.0
G_N = vehicle.GRAVITY_M_S2
DEG_PER_G = 180.0 / math.pi * G_N
AXLE_OF = {"fl": "front", "fr": "front", "rl": "rear", "rr": "rear"}
SIDE_OF = {"fl": "left", "fr": "right", "rl": "left", "rr": "right"}
WHEELS = ("fl", "fr", "rl", "rr")


@pytest.fixture(scope="module")
def sedan():
    return vehicle.load("midsize_sedan")


@pytest.fixture(scope="module")
def suv():
    return vehicle.load("suv")


# made-up tyres with every entry non-zero, so that each term of the algebra is exercised
TYRE_F = sus.TyreStiffnesses(60000.0, -1600.0, 5000.0, 140.0, 3.5, -0.4, -0.017, -3e-4,
                             -90.0, -2.5)
TYRE_R = sus.TyreStiffnesses(50000.0, -950.0, 3800.0, 110.0, 9.0, -0.3, -0.029, -7e-4,
                             -100.0, -3.0)


def full_chassis(**changes):
    """Every effect on, at both axles (values of the class, signs mixed on purpose)."""
    chassis = sus.Chassis(
        front=sus.AxleCompliance(0.10, 0.80, 0.04, 0.0007, 0.05 * D),
        rear=sus.AxleCompliance(0.05, 0.60, 0.01, -0.0007, 0.15 * D),
        roll_stiffness_n_m_per_rad=90000.0, roll_stiffness_front_fraction=0.6,
        roll_damping_n_m_s_per_rad=6500.0, roll_inertia_kg_m2=800.0)
    return chassis.replace(**changes)


FULL_STEERING = st.Steering(15.0, 1000.0 / D, 0.02, 0.01)


def with_axle(chassis, axle, **changes):
    return chassis.replace(**{axle: dataclasses.replace(chassis.axle(axle), **changes)})


# ---------------------------------------------------------------- the independent solution

def wheel_level_steady_state(p, chassis, steering, front, rear, lateral_acceleration,
                             speed=20.0, aligning_torque=True, track_preload=False):
    """delta_H / i [rad] of the linear single-track at lateral acceleration a [m/s^2], solved
    wheel by wheel (independent of the closed form). The tyre of each axle is linearised about
    its static load and the left wheel's static camber s (the right wheel its mirror image:
    F_y(alpha, F, gamma) = -F_y(-alpha, F, -gamma)):
        F_y,i = sigma_i (F_y0 + F_y0' dF_i) + (C + C' dF_i) alpha_i + C_g dgamma
    (sigma = +1 left, -1 right), and likewise M_z. Loads from the roll moment balance
    K phi = m h' (a + g phi) and the roll-centre part. The steer of each wheel from the
    per-wheel functions of vehicle.suspension / vehicle.steering (their linear coefficients
    read off at unit inputs). track_preload adds the two-track's yaw moment of the wheels'
    forces turned by their steer at the track offsets (linearised: F_i0 delta_i1 +
    F_i1 delta_i0, F_i0 and delta_i0 the static camber force and toe at a = 0; rigid chassis).
    """
    m, a_cg, b, L, h = (p.mass_kg, p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m,
                        p.cg_height_m)
    u = speed
    r = lateral_acceleration / u
    on = 1.0 if aligning_torque else 0.0
    # --- stage 1: roll and loads (known at a given a)
    h_axis = p.roll_centre_height_front_m + (p.roll_centre_height_rear_m
                                             - p.roll_centre_height_front_m) * a_cg / L
    hp = h - h_axis
    k_phi = chassis.roll_stiffness_n_m_per_rad
    if math.isinf(k_phi):
        phi, spring_moment = 0.0, m * hp * lateral_acceleration
    else:
        phi = m * hp * lateral_acceleration / (k_phi - m * G_N * hp)
        spring_moment = k_phi * phi
    f = chassis.roll_stiffness_front_fraction
    transfer = {
        "front": (m * lateral_acceleration * p.roll_centre_height_front_m * b / L
                  + f * spring_moment) / p.track_front_m,
        "rear": (m * lateral_acceleration * p.roll_centre_height_rear_m * a_cg / L
                 + (1 - f) * spring_moment) / p.track_rear_m}
    tyres = {"front": front, "rear": rear}
    x_of = {"front": a_cg, "rear": -b}
    y_of = {"fl": p.track_front_m / 2, "fr": -p.track_front_m / 2,
            "rl": p.track_rear_m / 2, "rr": -p.track_rear_m / 2}

    names = ["cmd", "beta"] + [f"{q}_{w}" for w in WHEELS for q in ("alpha", "delta", "fy",
                                                                   "mz")]
    col = {n: k for k, n in enumerate(names)}
    rows, rhs = [], []

    def row(coefficients, value=0.0):
        line = np.zeros(len(names))
        for name, c in coefficients.items():
            line[col[name]] += c
        rows.append(line)
        rhs.append(value)

    # zero-order (a = 0) wheel forces and steers, for the track preload
    pre_f, pre_d = {}, {}
    for w in WHEELS:
        axle, side = AXLE_OF[w], SIDE_OF[w]
        t = tyres[axle]
        sigma = 1.0 if side == "left" else -1.0
        ax = chassis.axle(axle)
        dz = -sigma * transfer[axle]            # the left wheel loses load
        dgamma = sus.roll_camber_rad(chassis, axle, phi)
        # tyre (linear in alpha, the load known)
        fy0 = sigma * (t.camber_force_n + t.camber_force_load_sensitivity * dz)
        row({f"fy_{w}": 1.0, f"alpha_{w}": -(t.cornering_stiffness_n_per_rad
                                              + t.cornering_stiffness_load_sensitivity_per_rad
                                              * dz)},
            fy0 + t.camber_stiffness_n_per_rad * dgamma)
        mz0 = on * sigma * (t.camber_moment_n_m + t.camber_moment_load_sensitivity_m * dz)
        row({f"mz_{w}": 1.0, f"alpha_{w}": -on * (t.aligning_stiffness_n_m_per_rad
                                                  + t.aligning_stiffness_load_sensitivity_m_per_rad
                                                  * dz)},
            mz0 + on * t.camber_aligning_stiffness_n_m_per_rad * dgamma)
        # kinematics: alpha = delta - beta - x r / u
        row({f"alpha_{w}": 1.0, f"delta_{w}": -1.0, "beta": 1.0}, -x_of[axle] * r / u)
        # steer: the suspension's correction (linear in phi, F_y, M_z: coefficients at unit
        # inputs) plus, at the front, the command and the steering compliance
        base = sus.wheel_steer_correction_rad(chassis, axle, side, phi, 0.0, 0.0)
        per_fy = sus.wheel_steer_correction_rad(chassis, axle, side, phi, 1.0, 0.0) - base
        per_mz = sus.wheel_steer_correction_rad(chassis, axle, side, phi, 0.0, 1.0) - base
        coefficients = {f"delta_{w}": 1.0, f"fy_{w}": -per_fy, f"mz_{w}": -per_mz}
        if axle == "front":
            coefficients["cmd"] = -1.0
            for v in ("fl", "fr"):
                k0 = st.kingpin_moment_n_m(steering, SIDE_OF[v], 0.0, 0.0, 0.0)
                k_fy = st.kingpin_moment_n_m(steering, SIDE_OF[v], 0.0, 1.0, 0.0) - k0
                k_mz = st.kingpin_moment_n_m(steering, SIDE_OF[v], 0.0, 0.0, 1.0) - k0
                coefficients[f"fy_{v}"] = coefficients.get(f"fy_{v}", 0.0) \
                    - steering.compliance_rad_per_n_m * k_fy
                coefficients[f"mz_{v}"] = coefficients.get(f"mz_{v}", 0.0) \
                    - steering.compliance_rad_per_n_m * k_mz
        row(coefficients, base)
        pre_d[w] = sus.static_toe_steer_rad(ax, side)
        pre_f[w] = sigma * (t.camber_force_n - t.cornering_stiffness_n_per_rad
                            * ax.static_toe_rad)
    # equilibrium: sum F_y = m a; sum x F_y + sum M_z (+ track preload) = 0
    row({f"fy_{w}": 1.0 for w in WHEELS}, m * lateral_acceleration)
    yaw = {f"fy_{w}": x_of[AXLE_OF[w]] for w in WHEELS}
    for w in WHEELS:
        yaw[f"mz_{w}"] = 1.0
    if track_preload:
        # -y_i * (body x force -F_y delta), linearised about the zero-order values
        for w in WHEELS:
            yaw[f"delta_{w}"] = yaw.get(f"delta_{w}", 0.0) + y_of[w] * pre_f[w]
            yaw[f"fy_{w}"] = yaw[f"fy_{w}"] + y_of[w] * pre_d[w]
    row(yaw, 0.0)
    solution = np.linalg.solve(np.array(rows), np.array(rhs))
    return solution[col["cmd"]]


def numeric_understeer_gradient(p, chassis, steering=None, front=TYRE_F, rear=TYRE_R,
                                aligning_torque=True, speed=20.0, h=1e-3, **options):
    """K [deg/g] = d(delta_H/i)/d(a_y) - L/u^2: central differences of the wheel-level solution."""
    steering = st.rigid() if steering is None else steering
    plus = wheel_level_steady_state(p, chassis, steering, front, rear, h, speed,
                                    aligning_torque, **options)
    minus = wheel_level_steady_state(p, chassis, steering, front, rear, -h, speed,
                                     aligning_torque, **options)
    return ((plus - minus) / (2 * h) - p.wheelbase_m / speed ** 2) * DEG_PER_G


def budget(p, chassis, steering=None, front=TYRE_F, rear=TYRE_R, aligning_torque=True):
    return ub.linear_understeer_budget(p, chassis, front, rear, steering,
                                        aligning_torque=aligning_torque)


# ---------------------------------------------------------------------------- the budget

@pytest.mark.parametrize("aligning_torque", [True, False])
@pytest.mark.parametrize("case", ["rigid", "full", "full_rigid_roll", "full_rigid_steering"])
def test_budget_sums_to_the_numeric_understeer_gradient(sedan, case, aligning_torque):
    chassis = {"rigid": sus.rigid(0.6), "full": full_chassis(),
               "full_rigid_roll": full_chassis(roll_stiffness_n_m_per_rad=math.inf),
               "full_rigid_steering": full_chassis()}[case]
    steering = st.rigid(15.0) if case == "full_rigid_steering" else FULL_STEERING
    b = budget(sedan, chassis, steering, aligning_torque=aligning_torque)
    total = sum(b.terms().values())
    assert b.understeer_gradient_deg_per_g == total
    numeric = numeric_understeer_gradient(sedan, chassis, steering,
                                          aligning_torque=aligning_torque)
    assert b.understeer_gradient_deg_per_g == pytest.approx(numeric, rel=1e-9, abs=1e-11)


def test_budget_is_speed_independent_like_the_linear_model(sedan):
    b = budget(sedan, full_chassis(), FULL_STEERING)
    for speed in (10.0, 35.0):
        assert numeric_understeer_gradient(sedan, full_chassis(), FULL_STEERING,
                                           speed=speed) == pytest.approx(
            b.understeer_gradient_deg_per_g, rel=1e-9)


@pytest.mark.parametrize("term, changes", [
    ("roll_steer", dict(front=dict(roll_steer_deg_per_deg=0.0),
                        rear=dict(roll_steer_deg_per_deg=0.0))),
    ("lateral_force_compliance_steer",
     dict(front=dict(lateral_force_compliance_steer_deg_per_kn=0.0),
          rear=dict(lateral_force_compliance_steer_deg_per_kn=0.0))),
    ("aligning_torque_compliance_steer",
     dict(front=dict(aligning_torque_compliance_steer_deg_per_n_m=0.0),
          rear=dict(aligning_torque_compliance_steer_deg_per_n_m=0.0))),
])
def test_a_steer_term_is_what_removing_it_changes(sedan, term, changes):
    """Steer terms do not change the forces: removing one changes K by exactly its term (with
    no static toe and no static camber force, which a per-wheel compliance would yield to)."""
    chassis = full_chassis()
    for axle in sus.AXLES:
        chassis = with_axle(chassis, axle, static_toe_rad=0.0)
    front, rear = (_tyre(t, camber_force_n=0.0, camber_moment_n_m=0.0) for t in (TYRE_F, TYRE_R))
    reduced = chassis
    for axle, values in changes.items():
        reduced = with_axle(reduced, axle, **values)
    full = numeric_understeer_gradient(sedan, chassis, FULL_STEERING, front, rear)
    without = numeric_understeer_gradient(sedan, reduced, FULL_STEERING, front, rear)
    term_value = budget(sedan, chassis, FULL_STEERING, front, rear).terms()[term]
    assert term_value != 0.0
    assert full - without == pytest.approx(term_value, rel=1e-7, abs=1e-10)
    assert budget(sedan, reduced, FULL_STEERING, front, rear).terms()[term] == 0.0


def test_roll_steer_is_what_removing_it_changes_with_static_preload_too(sedan):
    chassis = full_chassis()
    reduced = with_axle(with_axle(chassis, "front", roll_steer_deg_per_deg=0.0), "rear",
                        roll_steer_deg_per_deg=0.0)
    assert numeric_understeer_gradient(sedan, chassis, FULL_STEERING) \
        - numeric_understeer_gradient(sedan, reduced, FULL_STEERING) == pytest.approx(
            budget(sedan, chassis, FULL_STEERING).roll_steer_deg_per_g, rel=1e-7)


def test_per_wheel_compliance_yields_to_the_static_preload(sedan):
    """With static toe and camber forces a per-wheel compliance moves the lateral-load-transfer
    term (the elastic toe); the total stays exact."""
    chassis = full_chassis()
    stiff = with_axle(with_axle(chassis, "front", lateral_force_compliance_steer_deg_per_kn=0.0,
                                aligning_torque_compliance_steer_deg_per_n_m=0.0), "rear",
                      lateral_force_compliance_steer_deg_per_kn=0.0,
                      aligning_torque_compliance_steer_deg_per_n_m=0.0)
    assert budget(sedan, chassis, FULL_STEERING).lateral_load_transfer_deg_per_g != \
        pytest.approx(budget(sedan, stiff, FULL_STEERING).lateral_load_transfer_deg_per_g,
                      rel=1e-6)


def test_steering_compliance_is_what_a_rigid_steering_removes(sedan):
    chassis = full_chassis()
    full = numeric_understeer_gradient(sedan, chassis, FULL_STEERING)
    rigid = numeric_understeer_gradient(sedan, chassis, FULL_STEERING.rigid())
    b = budget(sedan, chassis, FULL_STEERING)
    assert full - rigid == pytest.approx(b.steering_compliance_deg_per_g, rel=1e-7)
    assert b.rigid_steering_understeer_gradient_deg_per_g == pytest.approx(rigid, rel=1e-9)


def _tyre(t, **changes):
    return dataclasses.replace(t, **changes)


NO_LOAD_SENSITIVITY = dict(cornering_stiffness_load_sensitivity_per_rad=0.0,
                           aligning_stiffness_load_sensitivity_m_per_rad=0.0,
                           camber_force_load_sensitivity=0.0,
                           camber_moment_load_sensitivity_m=0.0,
                           camber_force_n=0.0, camber_moment_n_m=0.0)


def test_each_force_term_alone_against_the_numeric_solution(sedan):
    """Terms that change the forces, one at a time (no aligning torque unless it is the term),
    against the numeric K minus the tyre-only numeric K."""
    rigid = sus.rigid(0.6)
    plain_f, plain_r = _tyre(TYRE_F, **NO_LOAD_SENSITIVITY), _tyre(TYRE_R, **NO_LOAD_SENSITIVITY)
    base = numeric_understeer_gradient(sedan, rigid, None, plain_f, plain_r, False)
    # lateral load transfer: static toe and static camber with load-sensitive tyres
    toe = with_axle(with_axle(rigid, "front", static_toe_rad=0.002), "rear", static_toe_rad=0.004)
    b = budget(sedan, toe, None, TYRE_F, TYRE_R, False)
    assert numeric_understeer_gradient(sedan, toe, None, TYRE_F, TYRE_R, False) - base == \
        pytest.approx(b.lateral_load_transfer_deg_per_g, rel=1e-8)
    # roll camber
    camber = full_chassis(front=sus.AxleCompliance(roll_camber_deg_per_deg=0.8),
                          rear=sus.AxleCompliance(roll_camber_deg_per_deg=0.6))
    b = budget(sedan, camber, None, plain_f, plain_r, False)
    assert numeric_understeer_gradient(sedan, camber, None, plain_f, plain_r, False) - base == \
        pytest.approx(b.roll_camber_deg_per_g, rel=1e-8)
    assert b.roll_camber_deg_per_g == pytest.approx(
        b.roll_gradient_deg_per_g * (0.8 * TYRE_F.camber_stiffness_n_per_rad
                                     / TYRE_F.cornering_stiffness_n_per_rad
                                     - 0.6 * TYRE_R.camber_stiffness_n_per_rad
                                     / TYRE_R.cornering_stiffness_n_per_rad), rel=1e-12)
    # aligning torque
    b = budget(sedan, rigid, None, plain_f, plain_r, True)
    assert numeric_understeer_gradient(sedan, rigid, None, plain_f, plain_r, True) - base == \
        pytest.approx(b.aligning_torque_deg_per_g, rel=1e-8)
    assert b.aligning_torque_deg_per_g > 0.0      # restoring torques understeer


def test_hand_derivations_without_aligning_torque(sedan):
    """Each steer term's closed form with no aligning torque (Y_f' = m b/L, Y_r' = m a/L)."""
    p = sedan
    m, a, b_, L = p.mass_kg, p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m
    chassis = full_chassis()
    k = budget(p, chassis, FULL_STEERING, aligning_torque=False)
    G = sus.roll_gradient_rad_per_m_s2(p, chassis)
    c_f = chassis.front.lateral_force_compliance_steer_rad_per_n
    c_r = chassis.rear.lateral_force_compliance_steer_rad_per_n
    assert k.lateral_force_compliance_steer_deg_per_g == pytest.approx(
        (c_f * m * b_ / L + c_r * m * a / L) * DEG_PER_G, rel=1e-12)
    assert k.roll_steer_deg_per_g == pytest.approx((0.10 + 0.05) * G * DEG_PER_G, rel=1e-12)
    assert k.roll_gradient_deg_per_g == pytest.approx(G * DEG_PER_G, rel=1e-12)
    assert k.steering_compliance_deg_per_g == pytest.approx(
        FULL_STEERING.mechanical_trail_m * m * b_ / L / FULL_STEERING.stiffness_n_m_per_rad
        * DEG_PER_G, rel=1e-12)
    assert k.aligning_torque_deg_per_g == 0.0
    assert k.aligning_torque_compliance_steer_deg_per_g == 0.0


def test_rigid_chassis_gives_the_classic_understeer_gradient(sedan):
    """rigid(): K = m/L (b/C_f - a/C_r) with C the axle's (pair's) cornering stiffness."""
    p = sedan
    plain_f, plain_r = _tyre(TYRE_F, **NO_LOAD_SENSITIVITY), _tyre(TYRE_R, **NO_LOAD_SENSITIVITY)
    k = budget(p, full_chassis().rigid(), st.rigid(15.0), plain_f, plain_r, False)
    c_f, c_r = 2 * TYRE_F.cornering_stiffness_n_per_rad, 2 * TYRE_R.cornering_stiffness_n_per_rad
    classic = p.mass_kg / p.wheelbase_m * (p.cg_to_rear_axle_m / c_f
                                           - p.cg_to_front_axle_m / c_r) * DEG_PER_G
    assert k.understeer_gradient_deg_per_g == pytest.approx(classic, rel=1e-13)
    assert k.tyre_cornering_compliance_deg_per_g == k.understeer_gradient_deg_per_g
    assert k.roll_gradient_deg_per_g == 0.0
    assert k.steering_wheel_angle_gradient_deg_per_g == pytest.approx(15.0 * classic)
    assert k.characteristic_speed_m_s == pytest.approx(
        math.sqrt(p.wheelbase_m / (classic / DEG_PER_G)))


def test_rigid_chassis_with_the_shipped_tyre_matches_the_linear_model(sedan):
    """The shipped tyre's linearisation is the linear single-track's axle stiffness."""
    front, rear = sus.axle_tyre_stiffnesses(sedan)
    linear = vehicle.single_track(sedan, linear=True)
    assert 2 * front.cornering_stiffness_n_per_rad == pytest.approx(
        linear.cornering_stiffness_front_n_per_rad, rel=1e-6)
    assert 2 * rear.aligning_stiffness_n_m_per_rad == pytest.approx(
        linear.aligning_stiffness_rear_n_m_per_rad, rel=1e-6)
    t = sedan.tyre_front
    fz = sedan.static_wheel_loads_n[0]
    zero_camber = sus.tyre_stiffnesses(t, fz, 0.0)
    assert zero_camber.cornering_stiffness_n_per_rad == pytest.approx(
        t.cornering_stiffness(fz), rel=1e-6)
    assert zero_camber.camber_force_load_sensitivity == 0.0


def _without_load_sensitivity(p):
    front, rear = sus.axle_tyre_stiffnesses(p)
    return _tyre(front, **NO_LOAD_SENSITIVITY), _tyre(rear, **NO_LOAD_SENSITIVITY)


@pytest.mark.parametrize("name", ["midsize_sedan", "suv"])
@pytest.mark.parametrize("aligning_torque", [True, False])
def test_rigid_closed_form_matches_the_nonlinear_single_track(name, aligning_torque):
    """The nonlinear single-track (rigid car, one tyre pair per axle, no lateral load transfer,
    no longitudinal force: drag and rolling resistance off) at small a_y, central differences of
    vehicle.steady_state, against the closed form without load-transfer effects."""
    p = vehicle.load(name).rigid().replace(drag_area_m2=0.0, rolling_resistance_coefficient=0.0)
    front, rear = _without_load_sensitivity(p)
    closed = budget(p, sus.rigid(p.roll_stiffness_front_fraction), None, front, rear,
                    aligning_torque)
    model = vehicle.single_track(p, aligning_torque=aligning_torque,
                                 lateral_load_transfer=False)
    speed, a = 20.0, 0.05
    steer = [vehicle.steady_state.solve(model, speed, "lateral_acceleration", s * a,
                                        held_speed="forward").steer_angle_rad for s in (1, -1)]
    k_model = ((steer[0] - steer[1]) / (2 * a) - p.wheelbase_m / speed ** 2) * DEG_PER_G
    assert k_model == pytest.approx(closed.understeer_gradient_deg_per_g, abs=2e-5)


@pytest.mark.parametrize("name", ["midsize_sedan", "suv"])
def test_rigid_closed_form_with_track_preload_matches_the_two_track(name):
    """The two-track (rigid car, static camber mirrored, lateral load transfer) at small a_y:
    the closed form's lateral-load-transfer term (static camber force's load sensitivity) plus
    the two-track's own first-order term, the static camber forces turned by the front steer at
    the track offsets (in the wheel-level solution: track_preload=True)."""
    p = vehicle.load(name).rigid().replace(drag_area_m2=0.0, rolling_resistance_coefficient=0.0)
    front, rear = sus.axle_tyre_stiffnesses(p)
    chassis = sus.rigid(p.roll_stiffness_front_fraction)
    speed, a = 20.0, 0.05
    closed = budget(p, chassis, None, front, rear, True)
    numeric = numeric_understeer_gradient(p, chassis, None, front, rear, True, speed,
                                          track_preload=True)
    model = vehicle.two_track(p)
    steer = [vehicle.steady_state.solve(model, speed, "lateral_acceleration", s * a,
                                        held_speed="forward").steer_angle_rad for s in (1, -1)]
    k_model = ((steer[0] - steer[1]) / (2 * a) - p.wheelbase_m / speed ** 2) * DEG_PER_G
    assert closed.lateral_load_transfer_deg_per_g > 0.0
    assert k_model == pytest.approx(numeric, abs=5e-5)
    assert abs(numeric - closed.understeer_gradient_deg_per_g) > 1e-3   # the preload is real


# ---------------------------------------------------------------------------- signs

@pytest.mark.parametrize("axle", sus.AXLES)
@pytest.mark.parametrize("key, value", [("roll_steer_deg_per_deg", 0.1),
                                        ("lateral_force_compliance_steer_deg_per_kn", 0.04),
                                        ("aligning_torque_compliance_steer_deg_per_n_m", 0.001)])
def test_a_positive_steer_coefficient_understeers_at_either_axle(sedan, axle, key, value):
    base = full_chassis()
    lower = with_axle(base, axle, **{key: 0.0})
    higher = with_axle(base, axle, **{key: value})
    k_low = numeric_understeer_gradient(sedan, lower, FULL_STEERING)
    k_high = numeric_understeer_gradient(sedan, higher, FULL_STEERING)
    assert k_high > k_low
    assert budget(sedan, higher, FULL_STEERING).understeer_gradient_deg_per_g > budget(
        sedan, lower, FULL_STEERING).understeer_gradient_deg_per_g


def test_positive_roll_steer_turns_the_front_out_of_and_the_rear_into_a_left_turn(sedan):
    chassis = full_chassis()
    phi = sus.roll_angle_rad(sedan, chassis, 4.0)          # left turn
    assert phi > 0.0                                       # ISO 8855: the body rolls right
    for side in sus.SIDES:
        assert sus.roll_steer_rad(chassis, "front", phi) < 0.0      # steers right: out
        assert sus.roll_steer_rad(chassis, "rear", phi) > 0.0       # steers left: into
        fy = 2000.0                                                  # left-turn side force
        assert sus.lateral_force_compliance_steer_rad(chassis, "front", fy) < 0.0
        assert sus.lateral_force_compliance_steer_rad(chassis, "rear", fy) > 0.0
    # a passive compliance yields along the (restoring, negative) aligning torque: the front
    # coefficient > 0, the rear < 0, both steer the wheel to the right in a left turn
    mz = -60.0
    assert sus.aligning_torque_compliance_steer_rad(chassis, "front", mz) < 0.0
    assert chassis.rear.aligning_torque_compliance_steer_deg_per_n_m < 0.0
    assert sus.aligning_torque_compliance_steer_rad(chassis, "rear", mz) < 0.0


def test_roll_camber_understeers_at_the_front_and_oversteers_at_the_rear(sedan):
    base = full_chassis()
    k0 = numeric_understeer_gradient(sedan, base, FULL_STEERING)
    front = with_axle(base, "front", roll_camber_deg_per_deg=1.0)
    rear = with_axle(base, "rear", roll_camber_deg_per_deg=1.0)
    assert numeric_understeer_gradient(sedan, front, FULL_STEERING) > k0
    assert numeric_understeer_gradient(sedan, rear, FULL_STEERING) < k0
    # the outer (right) wheel of a left turn gains positive SAE camber = -gamma on the right
    phi = sus.roll_angle_rad(sedan, base, 4.0)
    gamma_right = sus.wheel_camber_rad(sedan, base, "front", "right", phi)
    static_right = -sedan.static_camber_front_rad
    assert -(gamma_right - static_right) > 0.0


def test_rear_toe_in_understeers_front_toe_in_oversteers_with_load_sensitive_tyres(sedan):
    base = sus.rigid(0.6)
    k0 = budget(sedan, base).understeer_gradient_deg_per_g
    rear = with_axle(base, "rear", static_toe_rad=0.003)
    front = with_axle(base, "front", static_toe_rad=0.003)
    assert budget(sedan, rear).understeer_gradient_deg_per_g > k0
    assert budget(sedan, front).understeer_gradient_deg_per_g < k0


def test_a_compliant_steering_system_understeers(sedan):
    chassis = full_chassis()
    assert budget(sedan, chassis, FULL_STEERING).understeer_gradient_deg_per_g > budget(
        sedan, chassis, FULL_STEERING.rigid()).understeer_gradient_deg_per_g
    assert budget(sedan, chassis, FULL_STEERING).steering_compliance_deg_per_g > 0.0


def test_per_wheel_corrections_mirror(sedan):
    chassis = full_chassis()
    for axle in sus.AXLES:
        for phi, fy, mz in ((0.02, 1500.0, -40.0), (-0.01, 300.0, 12.0)):
            left = sus.wheel_steer_correction_rad(chassis, axle, "left", phi, fy, mz)
            right = sus.wheel_steer_correction_rad(chassis, axle, "right", -phi, -fy, -mz)
            assert left == pytest.approx(-right, abs=1e-15)
            assert sus.wheel_camber_rad(sedan, chassis, axle, "left", phi) == pytest.approx(
                -sus.wheel_camber_rad(sedan, chassis, axle, "right", -phi), abs=1e-15)
        # the axle form is the mean of its wheels at equal forces
        pair = [sus.wheel_steer_correction_rad(chassis, axle, side, 0.02, 1000.0, -30.0)
                for side in sus.SIDES]
        assert 0.5 * sum(pair) == pytest.approx(
            sus.axle_steer_correction_rad(chassis, axle, 0.02, 2000.0, -60.0), abs=1e-15)
    # toe-in: the left wheel steers right, the right wheel left
    ax = chassis.rear
    assert sus.static_toe_steer_rad(ax, "left") < 0.0 < sus.static_toe_steer_rad(ax, "right")


def test_steer_correction_slope_is_the_linear_derivative():
    chassis = full_chassis()
    c, n = 55000.0, -1500.0
    for axle in sus.AXLES:
        def correction(alpha):
            return sus.wheel_steer_correction_rad(chassis, axle, "left", 0.0, c * alpha,
                                                  n * alpha)
        slope = (correction(1e-3) - correction(-1e-3)) / 2e-3
        assert sus.wheel_steer_correction_slope(chassis, axle, c, n) == pytest.approx(slope)


# ---------------------------------------------------------------------------- roll

def test_roll_gradient_includes_the_gravity_term(sedan):
    chassis = full_chassis()
    m, hp = sedan.mass_kg, sus.roll_lever_arm_m(sedan)
    k = chassis.roll_stiffness_n_m_per_rad
    expected = m * hp / (k - m * sedan.gravity_m_s2 * hp)
    assert sus.roll_gradient_rad_per_m_s2(sedan, chassis) == pytest.approx(expected, rel=1e-13)
    assert expected > m * hp / k
    assert sus.roll_angle_rad(sedan, chassis.rigid(), 5.0) == 0.0
    assert sus.roll_axis_height_m(sedan) == pytest.approx(0.05 + 0.05 * 1.1 / 2.7)


def test_roll_dof_steady_state_is_the_quasi_static_roll(sedan):
    chassis = full_chassis()
    for ay in (-6.0, 0.5, 4.0):
        phi = sus.roll_angle_rad(sedan, chassis, ay)
        assert sus.roll_acceleration_rad_s2(sedan, chassis, phi, 0.0, ay) == pytest.approx(
            0.0, abs=1e-12)
        transfer = sus.lateral_load_transfer_n(sedan, chassis, ay, phi, 0.0)
        coefficients = sus.lateral_load_transfer_coefficients_n_per_m_s2(sedan, chassis)
        assert transfer == pytest.approx(tuple(c * ay for c in coefficients), rel=1e-12)
    # a roll rate loads through the dampers, with the same split
    d = sus.lateral_load_transfer_n(sedan, chassis, 0.0, 0.0, 1.0)
    assert d[0] * sedan.track_front_m == pytest.approx(0.6 * 6500.0)
    assert d[1] * sedan.track_rear_m == pytest.approx(0.4 * 6500.0)
    # rolling out of the turn decelerates when past the quasi-static angle
    phi = sus.roll_angle_rad(sedan, chassis, 4.0)
    assert sus.roll_acceleration_rad_s2(sedan, chassis, 1.1 * phi, 0.0, 4.0) < 0.0


def test_rigid_roll_load_transfer_is_the_models_earlier_formula(sedan):
    p = sedan
    a, b, L, h = p.cg_to_front_axle_m, p.cg_to_rear_axle_m, p.wheelbase_m, p.cg_height_m
    h_axis = p.roll_centre_height_front_m + (p.roll_centre_height_rear_m
                                             - p.roll_centre_height_front_m) * a / L
    f = p.roll_stiffness_front_fraction
    lat_f = p.mass_kg * (p.roll_centre_height_front_m * b / L + f * (h - h_axis)) / p.track_front_m
    lat_r = p.mass_kg * (p.roll_centre_height_rear_m * a / L
                         + (1 - f) * (h - h_axis)) / p.track_rear_m
    assert sus.lateral_load_transfer_coefficients_n_per_m_s2(p, sus.rigid(f)) == pytest.approx(
        (lat_f, lat_r), rel=1e-14)
    # with a finite roll stiffness the elastic part grows by K/(K - m g h')
    chassis = full_chassis()
    k = chassis.roll_stiffness_n_m_per_rad
    grow = k / (k - p.mass_kg * p.gravity_m_s2 * (h - h_axis))
    elastic_f = sus.lateral_load_transfer_coefficients_n_per_m_s2(p, chassis)[0] \
        - p.mass_kg * p.roll_centre_height_front_m * b / L / p.track_front_m
    assert elastic_f == pytest.approx(grow * f * p.mass_kg * (h - h_axis) / p.track_front_m)


def test_roll_stability_check(sedan):
    limit = sedan.mass_kg * sedan.gravity_m_s2 * sus.roll_lever_arm_m(sedan)
    sus.check(sedan, full_chassis())
    with pytest.raises(vehicle.VehicleError, match="roll_stiffness_n_m_per_rad"):
        sus.check(sedan, full_chassis(roll_stiffness_n_m_per_rad=0.9 * limit))


# ---------------------------------------------------------------------------- backends

def test_budget_on_numpy_arrays_is_elementwise(sedan):
    values = np.array([0.0, 0.1, 0.2])
    chassis = full_chassis(front=dataclasses.replace(full_chassis().front,
                                                     roll_steer_deg_per_deg=values))
    stiff = _tyre(TYRE_F, cornering_stiffness_n_per_rad=np.array([55e3, 60e3, 65e3]))
    batch = budget(sedan, chassis, FULL_STEERING, stiff, TYRE_R)
    for i in range(3):
        one = budget(sedan, with_axle(full_chassis(), "front",
                                      roll_steer_deg_per_deg=float(values[i])), FULL_STEERING,
                     _tyre(TYRE_F, cornering_stiffness_n_per_rad=float(
                         stiff.cornering_stiffness_n_per_rad[i])), TYRE_R)
        assert batch.understeer_gradient_deg_per_g[i] == pytest.approx(
            one.understeer_gradient_deg_per_g, rel=1e-14)
    assert batch.characteristic_speed_m_s.shape == (3,)


def test_budget_on_casadi_symbols_gives_exact_sensitivities(sedan):
    casadi = pytest.importorskip("casadi")
    eps = casadi.SX.sym("eps")
    k_s = casadi.SX.sym("k_s")
    chassis = with_axle(full_chassis(), "front", roll_steer_deg_per_deg=eps)
    steering = FULL_STEERING.replace(stiffness_n_m_per_rad=k_s)
    b = budget(sedan, chassis, steering)
    k = b.understeer_gradient_deg_per_g
    f = casadi.Function("k", [eps, k_s], [k, casadi.jacobian(k, eps)])
    value, slope = f(0.1, FULL_STEERING.stiffness_n_m_per_rad)
    assert float(value) == pytest.approx(budget(sedan, full_chassis(), FULL_STEERING)
                                         .understeer_gradient_deg_per_g, rel=1e-13)
    assert float(slope) == pytest.approx(b.roll_gradient_deg_per_g, rel=1e-13)


def test_suspension_functions_on_every_backend(sedan):
    casadi = pytest.importorskip("casadi")
    chassis = full_chassis()
    args = (0.03, 1800.0, -45.0)
    scalar = sus.wheel_steer_correction_rad(chassis, "front", "right", *args)
    arrays = sus.wheel_steer_correction_rad(chassis, "front", "right",
                                            *(np.array([v, v]) for v in args))
    x = casadi.SX.sym("x", 3)
    symbolic = casadi.Function("f", [x], [sus.wheel_steer_correction_rad(
        chassis, "front", "right", x[0], x[1], x[2])])(casadi.DM(args))
    assert np.allclose(arrays, scalar, rtol=1e-15)
    assert float(symbolic) == pytest.approx(scalar, rel=1e-14)
    phi = casadi.SX.sym("phi")
    acc = casadi.Function("a", [phi], [sus.roll_acceleration_rad_s2(sedan, chassis, phi, 0.0,
                                                                    3.0)])
    assert float(acc(sus.roll_angle_rad(sedan, chassis, 3.0))) == pytest.approx(0.0, abs=1e-9)


# ---------------------------------------------------------------------------- parameters

def test_parameters_validate_and_read_tables():
    with pytest.raises(vehicle.VehicleError, match="roll_steer_deg_per_deg"):
        sus.AxleCompliance(roll_steer_deg_per_deg=3.0)
    with pytest.raises(vehicle.VehicleError, match="roll_stiffness_front_fraction"):
        sus.Chassis(roll_stiffness_front_fraction=1.5)
    with pytest.raises(vehicle.VehicleError, match="unknown key 'roll_stear_deg_per_deg'"):
        sus.Chassis.from_dict({"front": {"roll_stear_deg_per_deg": 0.1}}, "car.toml")
    chassis = sus.Chassis.from_dict(
        {"roll_stiffness_n_m_per_rad": 9e4, "front": {"roll_steer_deg_per_deg": 0.1}},
        "car.toml")
    assert chassis.front.roll_steer_deg_per_deg == 0.1
    assert chassis.rear == sus.AxleCompliance()
    assert sus.Chassis.from_dict({}, "car.toml") == sus.rigid()
    rigid = full_chassis().rigid()
    assert rigid.front == rigid.rear == sus.AxleCompliance()
    assert rigid.roll_stiffness_front_fraction == 0.6
    assert math.isinf(rigid.roll_stiffness_n_m_per_rad)
    with pytest.raises(vehicle.VehicleError, match="unknown axle 'middle'"):
        full_chassis().axle("middle")


# ---------------------------------------------------------------- the proposed shipped cars

# the values proposed in /work/plan/C12_integration.md (same numbers)
PROPOSED = {
    "midsize_sedan": (
        {"roll_stiffness_n_m_per_rad": 93640.0, "roll_stiffness_front_fraction": 0.60,
         "roll_damping_n_m_s_per_rad": 6800.0, "roll_inertia_kg_m2": 830.0,
         "front": {"roll_steer_deg_per_deg": 0.10, "roll_camber_deg_per_deg": 0.80,
                   "lateral_force_compliance_steer_deg_per_kn": 0.04,
                   "aligning_torque_compliance_steer_deg_per_n_m": 0.0007,
                   "static_toe_rad": 0.00087},
         "rear": {"roll_steer_deg_per_deg": 0.05, "roll_camber_deg_per_deg": 0.60,
                  "lateral_force_compliance_steer_deg_per_kn": 0.01,
                  "aligning_torque_compliance_steer_deg_per_n_m": -0.0007,
                  "static_toe_rad": 0.00262}},
        {"ratio": 15.0, "stiffness_n_m_per_rad": 57300.0, "mechanical_trail_m": 0.020,
         "scrub_radius_m": 0.010}),
    "suv": (
        {"roll_stiffness_n_m_per_rad": 140000.0, "roll_stiffness_front_fraction": 0.60,
         "roll_damping_n_m_s_per_rad": 11600.0, "roll_inertia_kg_m2": 1640.0,
         "front": {"roll_steer_deg_per_deg": 0.15, "roll_camber_deg_per_deg": 0.75,
                   "lateral_force_compliance_steer_deg_per_kn": 0.06,
                   "aligning_torque_compliance_steer_deg_per_n_m": 0.0007,
                   "static_toe_rad": 0.00087},
         "rear": {"roll_steer_deg_per_deg": 0.12, "roll_camber_deg_per_deg": 0.55,
                  "lateral_force_compliance_steer_deg_per_kn": 0.02,
                  "aligning_torque_compliance_steer_deg_per_n_m": -0.0005,
                  "static_toe_rad": 0.00262}},
        {"ratio": 16.5, "stiffness_n_m_per_rad": 51570.0, "mechanical_trail_m": 0.030,
         "scrub_radius_m": 0.015}),
}


def proposed_budget(name):
    p = vehicle.load(name)
    chassis_table, steering_table = PROPOSED[name]
    chassis = sus.Chassis.from_dict(chassis_table, name)
    steering = st.Steering.from_dict(steering_table, name)
    sus.check(p, chassis)
    return p, chassis, ub.linear_understeer_budget(p, chassis, steering=steering)


def test_proposed_sedan_reads_like_a_production_car():
    p, chassis, b = proposed_budget("midsize_sedan")
    assert 2.0 <= b.understeer_gradient_deg_per_g <= 4.5
    assert 18.0 <= b.characteristic_speed_m_s <= 28.0
    assert 4.0 <= b.roll_gradient_deg_per_g <= 5.0
    assert chassis.roll_stiffness_front_fraction == p.roll_stiffness_front_fraction


def test_proposed_suv_understeers_clearly_more_than_the_sedan():
    _, _, sedan_budget = proposed_budget("midsize_sedan")
    _, _, suv_budget = proposed_budget("suv")
    assert suv_budget.understeer_gradient_deg_per_g > \
        1.25 * sedan_budget.understeer_gradient_deg_per_g
    assert suv_budget.characteristic_speed_m_s < sedan_budget.characteristic_speed_m_s
    assert suv_budget.roll_gradient_deg_per_g > sedan_budget.roll_gradient_deg_per_g


def test_tyre_linearisation_on_symbolic_and_batch_tyres(sedan):
    """tyre_stiffnesses evaluates with the tyre's own backend: CasADi expressions in the
    coefficients of t.with_parameters(theta) (exact sensitivities of the budget to the tyre),
    arrays for a batch of tyres."""
    casadi = pytest.importorskip("casadi")
    t = sedan.tyre_front
    fz, camber = sedan.static_wheel_loads_n[0], sedan.static_camber_front_rad
    numeric = sus.tyre_stiffnesses(t, fz, camber)
    theta = casadi.SX.sym("theta", len(t.parameter_names))
    symbolic = sus.tyre_stiffnesses(t.with_parameters(theta), fz, camber)
    f = casadi.Function("f", [theta], [symbolic.cornering_stiffness_n_per_rad,
                                       symbolic.camber_force_load_sensitivity])
    c, sensitivity = f(t.parameter_vector())
    assert float(c) == pytest.approx(numeric.cornering_stiffness_n_per_rad, rel=1e-12)
    assert float(sensitivity) == pytest.approx(numeric.camber_force_load_sensitivity, rel=1e-9)
    batch = t.variant(cornering_stiffness=np.array([0.9, 1.0, 1.1]))
    stiff = sus.tyre_stiffnesses(batch, fz, camber)
    assert stiff.cornering_stiffness_n_per_rad[1] == pytest.approx(
        numeric.cornering_stiffness_n_per_rad, rel=1e-12)
    rear = sus.tyre_stiffnesses(sedan.tyre_rear, sedan.static_wheel_loads_n[1],
                                sedan.static_camber_rear_rad)
    k = ub.linear_understeer_budget(sedan, sus.rigid(0.6), stiff, rear)
    assert np.all(np.diff(k.understeer_gradient_deg_per_g) < 0.0)   # stiffer front: less K


@pytest.mark.parametrize("kind", ["single_track", "two_track"])
def test_a_compliance_that_feeds_its_own_force_is_refused_in_one_line(kind):
    """1 deg/kN of rear lateral-force compliance steer on the sedan's rear tyres steers each
    wheel by more than its own slip (loop gain 2 c C > 1): no steady state has a meaning, so the
    model refuses it; 0.2 deg/kN is an ordinary car."""
    p = vehicle.load("midsize_sedan")
    stiff = p.replace(**{"chassis.rear.lateral_force_compliance_steer_deg_per_kn": 0.2})
    getattr(vehicle, kind)(stiff)
    loose = p.replace(**{"chassis.rear.lateral_force_compliance_steer_deg_per_kn": 1.0})
    with pytest.raises(vehicle.VehicleError, match="rear axle's compliance steer feeds"):
        getattr(vehicle, kind)(loose)
