"""The transient tyre (vehicle.relaxation, issue 13) against closed forms.

* one tyre: integrating eq. (1) for a sinusoidal slip gives the lag's phase atan(2 pi f sigma/V)
  and gain 1/sqrt(1 + (2 pi f sigma/V)^2);
* the linear single-track with lateral relaxation on both axles, written out here by hand (its
  slip-angle lags through vehicle.relaxation.slip_rates), has the frequency response of its
  closed-form transfer functions (derived below) at 0.1-5 Hz;
* at standstill every rate is bounded, the low-speed damping hands the tyre the kinematic slip,
  and a wheel braked to rest through the relaxed tyre stops without oscillating back or creeping;
* floats, numpy and CasADi agree.

The closed forms. With Pf = 1 + s sigma_f/V, Pr = 1 + s sigma_r/V (the lags, alpha' = alpha/P),
axle cornering stiffnesses Cf, Cr, L = a + b, the linear single-track

    m (dvy/dt + V r) = Cf af' + Cr ar',   Iz dr/dt = a Cf af' - b Cr ar',
    af = delta - (vy + a r)/V,   ar = -(vy - b r)/V,   sigma_i dai'/dt = V (ai - ai')

has (Cramer's rule on the Laplace transforms, then multiplied through by Pf Pr; the common factor
Pf Pr of the determinant cancels, since (Cf Pr + Cr Pf)(a^2 Cf Pr + b^2 Cr Pf) - (a Cf Pr -
b Cr Pf)^2 = Cf Cr L^2 Pf Pr):

    r/delta  = Cf (a m s Pr + L Cr/V) / D(s)
    vy/delta = Cf (Iz s Pr + b L Cr/V - a m V Pr) / D(s)
    D(s) = m Iz s^2 Pf Pr + m s (a^2 Cf Pr + b^2 Cr Pf)/V + Iz s (Cf Pr + Cr Pf)/V
           + Cf Cr L^2/V^2 - m (a Cf Pr - b Cr Pf)

which for sigma -> 0 (Pf = Pr = 1) is the textbook single-track (e.g. Mitschke & Wallentowitz).
"""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import tyre
from tyre import backend
from vehicle import relaxation
from vehicle.model import slip_speed, wheel_slips

V0 = 0.5          # the vehicle models' low-speed divisor width, m/s


@pytest.fixture(scope="module")
def paper_tyre():
    return tyre.load("bakker1987")


@pytest.mark.parametrize("frequency_hz", [0.5, 2.0, 5.0, 10.0])
def test_one_tyre_lags_by_atan_of_2_pi_f_sigma_over_v(frequency_hz):
    speed, sigma, amplitude = 20.0, 0.45, 0.02
    omega = 2 * math.pi * frequency_hz

    def rhs(t, x):
        alpha = amplitude * math.sin(omega * t)
        return [relaxation.slip_rates(0.0, alpha, 0.0, x[0], speed, 0.3, sigma)[1]]

    periods = 12
    t_end = periods / frequency_hz
    t = np.linspace(t_end - 4 / frequency_hz, t_end, 4001)   # the last four periods (settled)
    result = solve_ivp(rhs, (0.0, t_end), [0.0], method="DOP853", t_eval=t, rtol=1e-11,
                       atol=1e-14)
    lag = result.y[0]
    # least squares lag = A sin(omega t) + B cos(omega t) over whole periods
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t)])
    (a_coef, b_coef), *_ = np.linalg.lstsq(basis, lag, rcond=None)
    phase = -math.atan2(b_coef, a_coef)                       # lag = G sin(omega t - phase)
    gain = math.hypot(a_coef, b_coef) / amplitude
    assert phase == pytest.approx(relaxation.phase_lag_rad(frequency_hz, speed, sigma), abs=2e-6)
    assert phase == pytest.approx(math.atan(omega * sigma / speed), abs=2e-6)
    assert gain == pytest.approx(1 / math.hypot(1.0, omega * sigma / speed), rel=2e-6)


def _single_track(paper_tyre, speed):
    """Parameters of a mid-size car on the paper's tyre (axle = two tyres at the static load)."""
    m, iz, a, b = 1500.0, 2600.0, 1.15, 1.55
    load_f = m * 9.81 * b / (a + b) / 2
    load_r = m * 9.81 * a / (a + b) / 2
    cf, cr = 2 * paper_tyre.stiffnesses(load_f)[1], 2 * paper_tyre.stiffnesses(load_r)[1]
    sigma_f, sigma_r = paper_tyre.relaxation_lengths(load_f)[1], paper_tyre.relaxation_lengths(
        load_r)[1]
    return dict(m=m, iz=iz, a=a, b=b, cf=cf, cr=cr, sigma_f=sigma_f, sigma_r=sigma_r, v=speed)


def _state_space(p):
    """(A, B) of the linear single-track with relaxation, by CasADi from the hand-written rhs."""
    vy, r, af_lag, ar_lag, delta = (ca.SX.sym(n) for n in ("vy", "r", "af", "ar", "delta"))
    v = p["v"]
    alpha_f = delta - (vy + p["a"] * r) / v
    alpha_r = -(vy - p["b"] * r) / v
    d_af = relaxation.slip_rates(0.0, alpha_f, 0.0, af_lag, v, 0.3, p["sigma_f"])[1]
    d_ar = relaxation.slip_rates(0.0, alpha_r, 0.0, ar_lag, v, 0.3, p["sigma_r"])[1]
    fy_f, fy_r = p["cf"] * af_lag, p["cr"] * ar_lag
    x = ca.vertcat(vy, r, af_lag, ar_lag)
    xdot = ca.vertcat((fy_f + fy_r) / p["m"] - v * r, (p["a"] * fy_f - p["b"] * fy_r) / p["iz"],
                      d_af, d_ar)
    jac = ca.Function("linearised", [x, delta], [ca.jacobian(xdot, x), ca.jacobian(xdot, delta)])
    a_matrix, b_matrix = jac(np.zeros(4), 0.0)
    return np.array(a_matrix), np.array(b_matrix)


def _closed_form(p, s):
    m, iz, a, b, cf, cr, v = (p[k] for k in ("m", "iz", "a", "b", "cf", "cr", "v"))
    length = a + b
    pf, pr = 1 + s * p["sigma_f"] / v, 1 + s * p["sigma_r"] / v
    d = (m * iz * s ** 2 * pf * pr + m * s * (a ** 2 * cf * pr + b ** 2 * cr * pf) / v
         + iz * s * (cf * pr + cr * pf) / v + cf * cr * length ** 2 / v ** 2
         - m * (a * cf * pr - b * cr * pf))
    yaw = cf * (a * m * s * pr + length * cr / v) / d
    lateral = cf * (iz * s * pr + b * length * cr / v - a * m * v * pr) / d
    return yaw, lateral


@pytest.mark.parametrize("speed", [10.0, 25.0, 40.0])
def test_linear_single_track_with_relaxation_has_its_closed_form_response(paper_tyre, speed):
    p = _single_track(paper_tyre, speed)
    assert 0.3 < p["sigma_f"] < 0.5 and 0.3 < p["sigma_r"] < 0.5    # bakker1987 at 3-4 kN
    a_matrix, b_matrix = _state_space(p)
    frequencies = np.logspace(-1, math.log10(5.0), 25)
    for f in frequencies:
        s = 2j * math.pi * f
        x = np.linalg.solve(s * np.eye(4) - a_matrix, b_matrix).ravel()
        yaw, lateral = _closed_form(p, s)
        assert x[1] == pytest.approx(yaw, rel=1e-10)
        assert x[0] == pytest.approx(lateral, rel=1e-10)
    # the relaxation shows: at 5 Hz the yaw response lags further than without it
    without = dict(p, sigma_f=1e-9, sigma_r=1e-9)
    s = 2j * math.pi * 5.0
    assert np.angle(_closed_form(p, s)[0]) < np.angle(_closed_form(without, s)[0]) - 0.05
    # the steady state (s = 0) is the one without relaxation
    assert _closed_form(p, 0.0)[0] == pytest.approx(_closed_form(without, 0.0)[0], rel=1e-12)


def test_bounded_at_standstill_and_damped_at_low_speed():
    kappa, alpha, v_den = wheel_slips(0.0, 0.0, 0.3, V0, backend.MATH)   # a wheel spun at rest
    assert v_den == pytest.approx(V0 / 2) and kappa == pytest.approx(1.2)
    rates = relaxation.slip_rates(kappa, alpha, 0.0, 0.0, v_den, 0.3, 0.4)
    assert rates == pytest.approx((1.2 * 0.25 / 0.3, 0.0))
    # a lifted wheel (sigma -> 0): the rate stays at most V_den / floor
    rate = relaxation.slip_rates(0.1, 0.0, 0.0, 0.0, 20.0, 0.0, 1e-6)[0]
    assert rate == pytest.approx(0.1 * 20.0 / relaxation.RELAXATION_LENGTH_FLOOR_M)
    # the low-speed weight: 1 at rest, 0 from V_low on, continuous with zero slope at both ends
    v_low = relaxation.LOW_SPEED_M_S
    w = relaxation.low_speed_weight
    assert w(0.0) == 1.0 and w(v_low) == 0.0 and w(5.0) == 0.0 and w(-5.0) == 0.0
    assert w(0.5 * v_low) == pytest.approx(0.5) and w(-0.5 * v_low) == pytest.approx(0.5)
    h = 1e-6
    assert (w(v_low - h) - w(v_low)) / h == pytest.approx(0.0, abs=1e-4)
    assert (w(h) - w(0.0)) / h == pytest.approx(0.0, abs=1e-4)
    # the tyre is evaluated at the kinematic slip at rest, at the lagged one above V_low
    assert relaxation.tyre_slips(-0.2, 0.1, -0.05, 0.02, 0.0) == pytest.approx((-0.2, 0.1))
    assert relaxation.tyre_slips(-0.2, 0.1, -0.05, 0.02, 3.0) == (-0.05, 0.02)
    assert relaxation.tyre_slips(-0.2, 0.1, -0.05, 0.02, 0.5 * v_low) == pytest.approx(
        (-0.125, 0.06))


def _locked_wheel_stop(paper_tyre, damping):
    """A quarter car (400 kg) on one locked wheel at 4 kN, from 8 m/s, through the relaxed tyre:
    states (vx, kappa'); the tyre at kappa_tyre (with or without the low-speed damping)."""
    mass, fz = 400.0, 4000.0
    sigma_kappa = paper_tyre.relaxation_lengths(fz)[0]
    v_low = relaxation.LOW_SPEED_M_S if damping else 1e-9

    def rhs(t, x):
        vx, kappa_lag = x
        kappa, _, v_den = wheel_slips(vx, 0.0, 0.0, V0, backend.MATH)
        d_lag = relaxation.slip_rates(kappa, 0.0, kappa_lag, 0.0, v_den, sigma_kappa, 0.4)[0]
        kappa_t, _ = relaxation.tyre_slips(kappa, 0.0, kappa_lag, 0.0, vx, v_low)
        return [paper_tyre.forces_unchecked(kappa_t, 0.0, fz, 0.0, backend.MATH)[0] / mass,
                d_lag]

    t = np.linspace(0.0, 4.0, 4001)
    return solve_ivp(rhs, (0.0, 4.0), [8.0, -1.0], method="LSODA", t_eval=t, rtol=1e-8,
                     atol=1e-10)


def test_a_locked_wheel_stops_without_oscillating_or_creeping(paper_tyre):
    damped = _locked_wheel_stop(paper_tyre, damping=True)
    assert damped.success
    vx = damped.y[0]
    assert np.all(np.isfinite(damped.y))
    assert vx.min() > -1e-3                          # never rolls back
    assert abs(vx[-1]) < 1e-6                        # at rest
    stopped = damped.t > damped.t[np.argmax(vx < 1e-3)] + 1.0
    assert np.ptp(vx[stopped]) < 1e-6                # and stays there
    # the undamped lag alone (the relaxation spring) swings back through zero speed
    undamped = _locked_wheel_stop(paper_tyre, damping=False)
    assert undamped.y[0].min() < -1e-2


def test_backends_agree():
    inputs = (np.array([-0.3, 0.0, 0.2]), np.array([0.1, -0.05, 0.0]),
              np.array([-0.1, 0.01, 0.1]), np.array([0.05, 0.0, -0.02]),
              np.array([0.3, 0.7, 2.0]))
    sigmas = (np.array([0.3, 0.2, 0.01]), np.array([0.4, 0.5, 0.3]))
    vectorised = relaxation.slip_rates(*inputs, *sigmas)
    slips = relaxation.tyre_slips(*inputs[:4], inputs[4])
    symbols = [ca.SX.sym(f"x{i}") for i in range(7)]
    function = ca.Function("f", symbols, [ca.vertcat(
        *relaxation.slip_rates(*symbols), *relaxation.tyre_slips(*symbols[:5]))])
    for i in range(3):
        point = [float(v[i]) for v in inputs + sigmas]
        scalar = relaxation.slip_rates(*point) + relaxation.tyre_slips(*point[:5])
        assert all(type(v) is float for v in scalar)
        expected = [vectorised[0][i], vectorised[1][i], slips[0][i], slips[1][i]]
        np.testing.assert_allclose(scalar, expected, rtol=1e-14)
        np.testing.assert_allclose(np.array(function(*point)).ravel(), expected, rtol=1e-14)
    # the divisor the vehicle models pass (vehicle.model.slip_speed) never reaches zero
    assert slip_speed(0.0, V0, backend.MATH) == pytest.approx(V0 / 2)


def test_lag_rates_use_the_tyre_relaxation_lengths(paper_tyre):
    sigma_kappa, sigma_alpha = paper_tyre.relaxation_lengths(3500.0)
    assert relaxation.lag_rates(paper_tyre, 3500.0, -0.1, 0.05, 0.0, 0.0, 20.0) == \
        pytest.approx((-0.1 * 20.0 / sigma_kappa, 0.05 * 20.0 / sigma_alpha), rel=1e-14)


@pytest.mark.parametrize("lateral_load_transfer", [False, True], ids=["tyre_pairs", "four_tyres"])
@pytest.mark.parametrize("speed", [10.0, 30.0])
def test_linearised_single_track_model_is_the_closed_form(sedan_no_camber, speed,
                                                          lateral_load_transfer):
    """vehicle.single_track(relaxation="on") linearised by vehicle.linearize (CasADi's exact
    jacobian) at straight running: its steer-to-(yaw rate, vy) response is the closed form above
    with the model's axle cornering stiffnesses and the tyres' lateral relaxation lengths at the
    static loads (rigid car without camber, aligning torque, drag or rolling resistance: the
    closed form's assumptions); relaxation "off" is the same closed form with sigma -> 0."""
    import vehicle
    p = sedan_no_camber.replace(drag_area_m2=0.0, rolling_resistance_coefficient=0.0)
    load_f, load_r = p.static_wheel_loads_n
    responses = {}
    for choice in ("on", "off"):
        m = vehicle.single_track(p, relaxation=choice, aligning_torque=False,
                                 lateral_load_transfer=lateral_load_transfer)
        x0, u0 = m.straight_running(speed)
        system = vehicle.linearize(m, x0, u0, inputs=["steer_angle_rad"],
                                   outputs=["yaw_rate_rad_s", "vy_m_s"])
        closed = dict(m=p.mass_kg, iz=p.yaw_inertia_kg_m2, a=p.cg_to_front_axle_m,
                      b=p.cg_to_rear_axle_m, cf=m.cornering_stiffness_front_n_per_rad,
                      cr=m.cornering_stiffness_rear_n_per_rad, v=speed,
                      sigma_f=p.tyre_front.relaxation_lengths(load_f)[1] if choice == "on"
                      else 0.0,
                      sigma_r=p.tyre_rear.relaxation_lengths(load_r)[1] if choice == "on"
                      else 0.0)
        a, b, c, d = (np.asarray(v) for v in (system.A, system.B, system.C, system.D))
        for f in np.logspace(-1, math.log10(5.0), 12):
            s = 2j * math.pi * f
            h = (c @ np.linalg.solve(s * np.eye(len(a)) - a, b) + d).ravel()
            yaw, lateral = _closed_form(closed, s)
            assert h[0] == pytest.approx(yaw, rel=1e-8), (choice, f)
            assert h[1] == pytest.approx(lateral, rel=1e-8), (choice, f)
        responses[choice] = h
    # at 5 Hz the relaxation shows: the yaw rate lags further behind the steer
    assert np.angle(responses["on"][0]) < np.angle(responses["off"][0]) - 0.05
