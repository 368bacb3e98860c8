"""Linear handling analysis against the closed forms of the linear single-track: the textbook
two-degree-of-freedom forms on the rigid car (``p.rigid()``), and the chassis' understeer
gradient (vehicle.understeer_budget's closed form) on the car as shipped."""

from __future__ import annotations

import math

import numpy as np
import pytest

vehicle = pytest.importorskip("vehicle")

from scenarios.studies import linear_analysis as la  # noqa: E402

OVERSTEER = {"rear.cornering_stiffness": 0.6}          # oversteers the rigid car
OVERSTEER_COMPLIANT = {"rear.cornering_stiffness": 0.45}  # and the car with its chassis


@pytest.fixture(scope="module")
def sedan():
    """The rigid planar sedan without static camber: the textbook closed forms hold exactly
    (with static camber, the single track's lateral load transfer acts at first order through
    the mirrored camber forces, vehicle.understeer_budget; without it the pair's stiffness is
    even in the load transfer)."""
    return vehicle.load("midsize_sedan").rigid().replace(static_camber_front_rad=0.0,
                                                         static_camber_rear_rad=0.0)


@pytest.fixture(scope="module")
def compliant_sedan():
    return vehicle.load("midsize_sedan")


@pytest.mark.parametrize("factors", [None, OVERSTEER])
@pytest.mark.parametrize("speed", [8.0, 22.0, 45.0])
def test_eigenvalues_equal_roots_of_the_closed_form_polynomial(sedan, factors, speed):
    m = la.model_with_factors(sedan, "single_track", factors, linear=True)
    x0, u0 = m.straight_running(speed)
    sys = vehicle.linearize(m, x0, u0, states=list(la.LATERAL_STATES),
                            inputs=["steer_angle_rad"])
    cf, cr = la.axle_cornering_stiffness(sedan, factors)
    polynomial = la.closed_form_polynomial(sedan, cf, cr, x0[m.state_index("vx_m_s")])
    np.testing.assert_allclose(np.poly(np.asarray(sys.A)), polynomial, rtol=1e-9)
    # and the pair picked out of the full linearisation is the same
    full = la.linear_system(m, x0, u0)
    np.testing.assert_allclose(np.sort_complex(la.lateral_pair(full, sedan.wheelbase_m)),
                               np.sort_complex(np.roots(polynomial)), rtol=1e-9)


def test_critical_speed_equals_the_closed_form(sedan):
    cf, cr = la.axle_cornering_stiffness(sedan, OVERSTEER)
    closed = la.closed_form_critical_speed(sedan, cf, cr)
    assert a_cf_exceeds_b_cr(sedan, cf, cr)
    numeric = la.critical_speed(sedan, "single_track", OVERSTEER, linear=True)
    assert numeric == pytest.approx(closed, rel=1e-9)
    K = sedan.mass_kg * ((sedan.wheelbase_m - sedan.cg_to_front_axle_m) * cr
                         - sedan.cg_to_front_axle_m * cf) / (sedan.wheelbase_m * cf * cr)
    assert closed == pytest.approx(math.sqrt(-sedan.wheelbase_m / K), rel=1e-12)
    # understeering tyres: stable at every speed, no critical speed
    assert math.isnan(la.critical_speed(sedan, "single_track", None, linear=True))
    assert math.isnan(la.closed_form_critical_speed(sedan, *la.axle_cornering_stiffness(sedan)))


def a_cf_exceeds_b_cr(p, cf, cr):
    return p.cg_to_front_axle_m * cf > (p.wheelbase_m - p.cg_to_front_axle_m) * cr


def test_compliant_critical_speed_is_sqrt_minus_L_over_the_chassis_understeer_gradient(
        compliant_sedan, sedan):
    """With kinematics and compliance the linear model's det A still vanishes where the
    steady-state yaw gain diverges, u^2 = -L/K, K the closed form of the budget; the chassis
    understeers, so the 0.6 variant that oversteers the rigid car at 33 m/s is stable with it up
    to far above road speeds."""
    p = compliant_sedan
    closed = la.closed_form_critical_speed_of(p, OVERSTEER_COMPLIANT)
    numeric = la.critical_speed(p, "single_track", OVERSTEER_COMPLIANT, linear=True)
    assert numeric == pytest.approx(closed, rel=1e-6)
    assert 20.0 < closed < 40.0
    # the 0.6 variant is all but neutral with the chassis: its boundary lies far above 80 m/s
    assert la.closed_form_critical_speed_of(p, OVERSTEER) > 150.0
    assert math.isnan(la.critical_speed(p, "single_track", OVERSTEER, linear=True))
    # the rigid car: the budget's K is the textbook m (b C_r - a C_f)/(L C_f C_r)
    cf, cr = la.axle_cornering_stiffness(sedan, OVERSTEER)
    # (the budget's stiffnesses are central differences, step 1e-4 rad: O(h^2) ~ 1e-8)
    assert la.closed_form_critical_speed_of(sedan, OVERSTEER) == pytest.approx(
        la.closed_form_critical_speed(sedan, cf, cr), rel=1e-7)


def test_nonlinear_models_lose_stability_near_the_linear_critical_speed(sedan):
    """Like-for-like (the linear single-track against its closed form) is asserted to 1e-9 in
    test_critical_speed_equals_the_closed_form. The full nonlinear models differ from the linear
    single-track in kind: the aligning torque of the tyres (pneumatic trail) is a stabilising yaw
    moment and the longitudinal load transfer and drive force change the axle stiffnesses at the
    operating point. So only a band is asserted here: the boundary lies above the closed form
    (measured +11 % single-track, +14 % two-track) but within +25 %, and below it every model is
    stable."""
    cf, cr = la.axle_cornering_stiffness(sedan, OVERSTEER)
    closed = la.closed_form_critical_speed(sedan, cf, cr)
    for model in ("single_track", "two_track"):
        v = la.critical_speed(sedan, model, OVERSTEER, points=8)
        assert 1.0 * closed < v < 1.25 * closed, (model, v, closed)
        assert la.largest_real_part(sedan, model, 0.5 * v, OVERSTEER) < 0


def test_scenario_reports_the_shipped_car_and_the_variant_separately():
    """The shipped car understeers (K > 0): no critical speed of its own; the closed form
    of the oversteering variant is reported under the variant's name, to 1e-3 of the
    closed form recomputed here from the axle stiffnesses (like-for-like: linear single-track,
    on the rigid chassis, where it is the textbook form)."""
    import scenarios
    document, result = scenarios.run("linear_analysis", scenarios.Setup(),
                                     {"model": "single_track", "max_speed_m_s": 20.0,
                                      "chassis": "rigid",
                                      "oversteer_rear_cornering_stiffness": 0.6})
    import matplotlib.pyplot as plt
    plt.close(result.figure)
    metrics = document["metrics"]
    assert metrics["critical_speed_m_s"] is None
    # 80 km/h lies above max_speed_m_s = 20: no mode metrics there (not those of 20 m/s)
    assert metrics["natural_frequency_at_80_km_h_hz"] is None
    assert metrics["damping_ratio_at_80_km_h"] is None
    assert metrics["oversteer_variant_rear_cornering_stiffness_factor"] == 0.6
    p = scenarios.Setup().parameters().rigid()
    # the closed form (K of the budget) against the linearised linear single-track, an
    # independent method (eigenvalues crossing zero, Brent)
    closed = metrics["oversteer_variant_critical_speed_closed_form_m_s"]
    assert metrics["oversteer_variant_critical_speed_linear_single_track_m_s"] == pytest.approx(
        closed, rel=1e-6)
    # the rigid car's tyres alone oversteer by the textbook K = m (b C_r - a C_f)/(L C_f C_r)
    flat = p.replace(static_camber_front_rad=0.0, static_camber_rear_rad=0.0)
    cf, cr = la.axle_cornering_stiffness(flat, OVERSTEER)
    assert flat.mass_kg * (flat.cg_to_rear_axle_m * cr - flat.cg_to_front_axle_m * cf) < 0
    # the nonlinear model's boundary lies above the linear one (aligning torque, see above)
    assert metrics["oversteer_variant_critical_speed_m_s"] > closed
    # the CSV is long format: every row complete, each table's abscissa grid its own
    columns = result.columns
    assert len({len(v) for v in columns.values()}) == 1
    assert all(str(v) != "" for v in columns["quantity"])
    assert np.all(np.isfinite(columns["value"].astype(float)))
    tables = set(columns["table"])
    assert tables == {"modes_over_speed", "oversteer_variant_over_speed",
                      "modes_over_lateral_acceleration"}


def test_linear_system_equals_vehicle_linearize(sedan):
    m = la.model_with_factors(sedan, "two_track")
    x0, u0 = m.straight_running(27.0)
    a = la.linear_system(m, x0, u0)
    b = vehicle.linearize(m, x0, u0, inputs=["steer_angle_rad"], outputs=list(la.OUTPUTS))
    from vehicle.linearize import jacobians
    A, B = jacobians(m, x0, u0)
    si = [m.state_index(n) for n in m.dynamic_state_names]
    np.testing.assert_allclose(a.A, A[np.ix_(si, si)], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(a.B, B[np.ix_(si, [m.input_index("steer_angle_rad")])],
                               rtol=1e-12, atol=1e-12)
    for name in "ABCD":
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("omega, zeta", [(3.0, 0.4), (2.0, 1.0), (5.0, 1.7)])
def test_frequency_and_damping_of_a_known_pair(omega, zeta):
    pair = np.roots([1.0, 2 * zeta * omega, omega ** 2])
    w, z = la.frequency_and_damping(pair)
    assert w == pytest.approx(omega, rel=1e-12) and z == pytest.approx(zeta, rel=1e-7)


def test_bode_low_frequency_gain_is_the_steady_state_yaw_gain(sedan):
    speed = 20.0
    m = la.model_with_factors(sedan, "single_track", linear=True)
    x0, u0 = m.straight_running(speed)
    magnitude, phase = la.bode_data(la.linear_system(m, x0, u0), [1e-4])
    cf, cr = la.axle_cornering_stiffness(sedan)
    L, a = sedan.wheelbase_m, sedan.cg_to_front_axle_m
    K = sedan.mass_kg / L * ((L - a) / cf - a / cr)
    assert magnitude[0] == pytest.approx((speed / L) / (1 + K * speed ** 2 / L), rel=1e-6)
    assert abs(phase[0]) < 0.01


def test_bode_low_frequency_gain_of_the_compliant_car_uses_its_budget_gradient(compliant_sedan):
    """The chassis lowers the yaw gain: (u/L)/(1 + K u^2/L) with the budget's K (2.2 deg/g of
    the linear model) instead of the tyres' 0.8 deg/g."""
    speed, p = 20.0, compliant_sedan
    m = la.model_with_factors(p, "single_track", linear=True)
    x0, u0 = m.straight_running(speed)
    magnitude, _ = la.bode_data(la.linear_system(m, x0, u0), [1e-4])
    K, L = la.closed_form_understeer_gradient(p), p.wheelbase_m
    assert magnitude[0] == pytest.approx((speed / L) / (1 + K * speed ** 2 / L), rel=1e-5)
    assert K > 2.0 * la.closed_form_understeer_gradient(p.rigid())


def test_oversteer_factor_range_is_the_rear_tyres_own():
    """The advertised range of oversteer_rear_cornering_stiffness is what runs: its lower end
    is the rear tyre's own (the factor below which its variant is no tyre, found by the tyre's
    check, tyre.typifying); that end runs, and a factor below it (as the 0.2 once advertised) is
    refused before the run, in one line naming the tyre's valid range."""
    import matplotlib.pyplot as plt

    import scenarios
    from tyre import typifying
    parameter = scenarios.get("linear_analysis").parameter("oversteer_rear_cornering_stiffness")
    assert parameter.low is None and parameter.high == 1.0
    assert la.OVERSTEER_FACTOR_LOW_TEXT in parameter.range_text()
    rear = scenarios.Setup().parameters().tyre_rear
    low, _ = typifying._valid_range(rear.coefficients, {"cornering_stiffness": 1.0},
                                    "cornering_stiffness", typifying.LOAD_SENSITIVITY_REFERENCE_N)
    assert 0.2 < low < OVERSTEER_COMPLIANT["rear.cornering_stiffness"]
    settings = {"model": "single_track", "max_speed_m_s": 20.0}
    document, result = scenarios.run("linear_analysis", scenarios.Setup(),
                                     {**settings, "oversteer_rear_cornering_stiffness": low})
    plt.close(result.figure)
    metrics = document["metrics"]
    assert metrics["oversteer_variant_rear_cornering_stiffness_factor"] == low
    assert 5.0 < metrics["oversteer_variant_critical_speed_closed_form_m_s"] < 80.0
    for below in (0.999 * low, 0.2):
        with pytest.raises(scenarios.ScenarioError) as refused:
            scenarios.run("linear_analysis", scenarios.Setup(),
                          {**settings, "oversteer_rear_cornering_stiffness": below})
        message = str(refused.value)
        assert "\n" not in message
        assert message.startswith(f"parameter oversteer_rear_cornering_stiffness = {below:g} ")
        assert f"expected cornering_stiffness in [{low:.4g}, inf)" in message
