"""Linearisation: CasADi's exact jacobian against finite differences; closed-form eigenvalues."""

import numpy as np
import pytest

import vehicle
from vehicle.linearize import jacobians


def finite_differences(model, x0, u0, h=1e-6):
    """Central differences of the rhs, columns scaled by max(1, |x|)."""
    def column(vector, k, evaluate):
        step = h * max(1.0, abs(vector[k]))
        plus, minus = vector.copy(), vector.copy()
        plus[k] += step
        minus[k] -= step
        return (evaluate(plus) - evaluate(minus)) / (2 * step)
    A = np.column_stack([column(x0, k, lambda x: model.rhs(x, u0)) for k in range(len(x0))])
    B = np.column_stack([column(u0, k, lambda u: model.rhs(x0, u)) for k in range(len(u0))])
    return A, B


@pytest.mark.parametrize("kind", ["single_track", "two_track"])
@pytest.mark.parametrize("point", ["straight", "cornering"])
def test_exact_jacobian_matches_finite_differences(sedan, kind, point):
    m = getattr(vehicle, kind)(sedan)
    x0, u0 = m.straight_running(25.0) if point == "straight" else m.steady_cornering(25.0, 0.03)
    A, B = jacobians(m, x0, u0)
    A_fd, B_fd = finite_differences(m, x0, u0)
    scale_a = np.abs(A).max()
    np.testing.assert_allclose(A, A_fd, rtol=1e-5, atol=1e-6 * scale_a)
    np.testing.assert_allclose(B, B_fd, rtol=1e-5, atol=1e-6 * np.abs(B).max())


def test_statespace_of_the_linear_single_track_is_the_closed_form(sedan_no_camber):
    """The classical state matrix of the linear bicycle model in (vy, r) at speed V (e.g.
    Pacejka, Tire and Vehicle Dynamics, 2012, ch. 1) and its yaw-rate gain V / (L + K V^2)."""
    p = sedan_no_camber
    m = vehicle.single_track(p, linear=True)
    V = 25.0
    x0, u0 = m.straight_running(V)
    sys = vehicle.linearize(m, x0, u0, states=["vy_m_s", "yaw_rate_rad_s"],
                            inputs=["steer_angle_rad"],
                            outputs=["yaw_rate_rad_s", "lateral_acceleration_m_s2"])
    cf, cr = m.cornering_stiffness_front_n_per_rad, m.cornering_stiffness_rear_n_per_rad
    mass, Iz, a, b = p.mass_kg, p.yaw_inertia_kg_m2, p.cg_to_front_axle_m, p.cg_to_rear_axle_m
    A = np.array([[-(cf + cr) / (mass * V), (b * cr - a * cf) / (mass * V) - V],
                  [(b * cr - a * cf) / (Iz * V), -(a * a * cf + b * b * cr) / (Iz * V)]])
    B = np.array([[cf / mass], [a * cf / Iz]])
    np.testing.assert_allclose(sys.A, A, rtol=1e-10)
    np.testing.assert_allclose(sys.B, B, rtol=1e-10)
    assert sys.input_labels == ["steer_angle_rad"]
    assert sys.output_labels == ["yaw_rate_rad_s", "lateral_acceleration_m_s2"]
    # the steady-state gain of the yaw rate is the closed form V / (L + K V^2)
    L = p.wheelbase_m
    K = mass / L * (b / cf - a / cr)
    gain = float(np.real(np.ravel(sys.dcgain())[0]))
    assert gain == pytest.approx(V / (L + K * V ** 2), rel=1e-9)


def test_two_track_linearisation_is_stable_at_road_speed(sedan):
    m = vehicle.two_track(sedan)
    x0, u0 = m.steady_cornering(25.0, 0.02)
    sys = vehicle.linearize(m, x0, u0, inputs=["steer_angle_rad"],
                            outputs=["yaw_rate_rad_s", "lateral_acceleration_m_s2"])
    assert sys.nstates == 7
    poles = sys.poles()
    assert np.all(poles.real < 0)
    # the wheel-spin modes are the stiff ones (several hundred 1/s at road speed)
    assert np.min(poles.real) < -200.0
    with pytest.raises(vehicle.VehicleError, match="unknown output"):
        vehicle.linearize(m, x0, u0, outputs=["no_such_signal"])
