"""Hypothesis properties of the 1987 model on the paper's tyre."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import tyre
from tyre import derived, mf87
from tyre.coefficients import DEG

T = tyre.load("bakker1987")
C = T.coefficients
SETTINGS = settings(max_examples=150, deadline=None)

kappas = st.floats(-1.0, 2.0)
alphas = st.floats(-math.pi / 2, math.pi / 2)
loads = st.floats(200.0, 12000.0)
cambers = st.floats(-10 * DEG, 10 * DEG)


@SETTINGS
@given(kappas, alphas, loads)
def test_odd_in_slip_angle_without_camber(kappa, alpha, fz):
    fx, fy, mz = T.forces(kappa, alpha, fz)
    fx2, fy2, mz2 = T.forces(kappa, -alpha, fz)
    assert math.isclose(fx2, fx, rel_tol=1e-12, abs_tol=1e-9)
    assert math.isclose(fy2, -fy, rel_tol=1e-12, abs_tol=1e-9)
    assert math.isclose(mz2, -mz, rel_tol=1e-12, abs_tol=1e-9)
    assert math.isclose(T.fy0(-alpha, fz), -T.fy0(alpha, fz), rel_tol=1e-12, abs_tol=1e-9)
    assert math.isclose(T.mz0(-alpha, fz), -T.mz0(alpha, fz), rel_tol=1e-12, abs_tol=1e-9)


@SETTINGS
@given(st.floats(0.0, 1.0), loads)
def test_brake_force_curve_odd_without_shifts(x, fz):
    """The brake formula itself (no shifts in Table 2) is odd; driving uses it via eq. (16)."""
    B, Cx, D, E, _, _ = mf87.load_laws(C.brake_force, fz)
    from tyre.magic_formula import curve
    assert math.isclose(curve(-x, B, Cx, D, E), -curve(x, B, Cx, D, E), rel_tol=1e-12,
                        abs_tol=1e-9)
    assert math.isclose(T.fx0(-x, fz), curve(-x, B, Cx, D, E), rel_tol=1e-12, abs_tol=1e-9)


@SETTINGS
@given(kappas, alphas, loads)
def test_bounded_by_the_peaks(kappa, alpha, fz):
    dx = derived.peak_longitudinal_force(C, fz)
    dy = derived.peak_side_force(C, fz)
    fx, fy, _ = T.forces(kappa, alpha, fz)
    assert abs(fx) <= dx * (1 + 1e-12)
    assert abs(fy) <= dy * (1 + 1e-12)
    assert abs(T.fx0(kappa, fz)) <= dx * (1 + 1e-12)
    assert abs(T.fy0(alpha, fz)) <= dy * (1 + 1e-12)


@SETTINGS
@given(st.floats(-1.0, 1.0), alphas, loads, cambers)
def test_continuous_at_zero_slip_ratio(kappa_sign, alpha, fz, gamma):
    h = 1e-9 * (1.0 if kappa_sign >= 0 else -1.0)
    at_zero = np.array(T.forces(0.0, alpha, fz, gamma))
    near = np.array(T.forces(h, alpha, fz, gamma))
    # the slopes are bounded by the slip stiffnesses (~1e5 N per unit slip): 1e-9 moves < 1e-3 N
    assert np.all(np.abs(near - at_zero) < 1e-3)


@SETTINGS
@given(kappas, st.floats(-1.0, 1.0), loads)
def test_continuous_at_zero_slip_angle(kappa, alpha_sign, fz):
    h = 1e-9 * (1.0 if alpha_sign >= 0 else -1.0)
    at_zero = np.array(T.forces(kappa, 0.0, fz))
    near = np.array(T.forces(kappa, h, fz))
    assert np.all(np.abs(near - at_zero) < 1e-3)


@SETTINGS
@given(loads, st.floats(1e-3, 1e3), st.floats(1.0001, 10.0))
def test_direction_factor_monotone(fz, sigma_star, ratio):
    """eps_d moves monotonically from 1 (sigma* -> 0) to sigma_ym/sigma_xm (sigma* -> inf)."""
    sigma_xm, sigma_ym = mf87.peak_slips(C, fz)
    e1 = mf87.direction_factor(C, sigma_star**2, 1.0, sigma_xm, sigma_ym)
    e2 = mf87.direction_factor(C, (ratio * sigma_star) ** 2, 1.0, sigma_xm, sigma_ym)
    limit = sigma_ym / sigma_xm
    assert (e2 - e1) * (limit - 1.0) >= 0.0
    assert min(1.0, limit) <= e1 <= max(1.0, limit)
    assert math.isclose(mf87.direction_factor(C, 0.0, 1.0, sigma_xm, sigma_ym), 1.0)
    assert math.isclose(mf87.direction_factor(C, 1.0, 0.0, sigma_xm, sigma_ym), limit)


factors = st.floats(0.3, 3.0)


@SETTINGS
@given(factors, factors, factors, factors, st.floats(100.0, 12000.0))
def test_variant_scales_exactly_its_quantities(cornering, longitudinal, aligning, peak, fz):
    """t.variant(...): BCD and D scale by the factors at any load; C and E stay."""
    from tyre.typifying import variant

    v = variant(C, cornering_stiffness=cornering, longitudinal_stiffness=longitudinal,
                aligning_stiffness=aligning, peak=peak, check=False)  # the mapping, not the limits
    for kind, k_factor, d_factor in (("side_force", cornering, peak),
                                     ("brake_force", longitudinal, peak),
                                     ("aligning_torque", aligning, 1.0)):
        B0, C0, D0, E0, _, _ = mf87.load_laws(getattr(C, kind), fz)
        B1, C1, D1, E1, _, _ = mf87.load_laws(getattr(v, kind), fz)
        assert math.isclose(B1 * C1 * D1, k_factor * B0 * C0 * D0, rel_tol=1e-13)
        assert math.isclose(D1, d_factor * D0, rel_tol=1e-13)
        assert C1 == C0 and E1 == E0


@SETTINGS
@given(st.floats(-1.0, 0.5), st.floats(-1.0, 1.0), loads, cambers)
def test_continuous_where_the_lateral_slip_vanishes_with_camber(kappa, side, fz, gamma):
    """With camber the lateral slip vanishes at alpha = -dSh_y (alpha_y = 0): continuous there."""
    alpha0 = -C.side_force.a9 * gamma
    h = 1e-9 * (1.0 if side >= 0 else -1.0)
    at = np.array(T.forces(kappa, alpha0, fz, gamma))
    near = np.array(T.forces(kappa, alpha0 + h, fz, gamma))
    assert np.all(np.abs(near - at) < 1e-3)
