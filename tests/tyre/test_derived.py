"""Derived quantities: stiffnesses in SI, slope (Figs. 9-10), trail (Figs. 11-12), Fig. 15."""

import math

import numpy as np
import pytest

from tyre import derived, mf87
from tyre.coefficients import DEG

LOADS_N = (2000.0, 4000.0, 6000.0, 8000.0)  # the paper's test loads


def test_stiffnesses_in_si_against_table2_by_hand(paper_tyre):
    """Table 2 at 4 kN evaluated by hand in the paper's units, then converted to SI."""
    fz = 4.0  # kN
    bcd_y = 1078 * math.sin(1.82 * math.atan(0.208 * fz))              # N/deg, eq. (7)
    bcd_x = (49.6 * fz**2 + 226 * fz) * math.exp(-0.069 * fz)          # N/%, eq. (8)
    bcd_m = (-1.86 * fz**2 - 2.73 * fz) * math.exp(-0.110 * fz)        # N m/deg
    assert paper_tyre.cornering_stiffness(4000.0) == pytest.approx(bcd_y / DEG, rel=1e-12)
    assert paper_tyre.longitudinal_stiffness(4000.0) == pytest.approx(bcd_x * 100, rel=1e-12)
    assert paper_tyre.aligning_stiffness(4000.0) == pytest.approx(bcd_m / DEG, rel=1e-12)
    # camber reduces B by (1 - a12 |gamma|), eq. (13): 0.022 per degree
    assert paper_tyre.cornering_stiffness(4000.0, 5 * DEG) == pytest.approx(
        bcd_y / DEG * (1 - 0.022 * 5), rel=1e-12)
    assert paper_tyre.side_friction_coefficient(4000.0) == pytest.approx(
        (-22.1 * 16 + 1011 * 4) / 4000.0, rel=1e-12)
    assert paper_tyre.longitudinal_friction_coefficient(4000.0) == pytest.approx(
        (-21.3 * 16 + 1144 * 4) / 4000.0, rel=1e-12)


@pytest.mark.parametrize("gamma", [0.0, 4 * DEG])
def test_cornering_slope_is_the_derivative(paper_tyre, gamma):
    alpha = np.linspace(-0.6, 0.6, 241)
    h = 1e-6
    for fz in LOADS_N:
        fd = (paper_tyre.fy0(alpha + h, fz, gamma) - paper_tyre.fy0(alpha - h, fz, gamma)) / (2 * h)
        np.testing.assert_allclose(paper_tyre.cornering_slope(alpha, fz, gamma), fd,
                                   rtol=1e-6, atol=1e-3)
        # at the origin (no camber) it is the cornering stiffness; zero at the peak
        if gamma == 0.0:
            assert paper_tyre.cornering_slope(0.0, fz) == pytest.approx(
                paper_tyre.cornering_stiffness(fz), rel=1e-14)
            assert abs(paper_tyre.cornering_slope(paper_tyre.peak_slip_angle(fz), fz)) < 1e-6


def test_pneumatic_trail_and_its_limit(paper_tyre):
    for fz in LOADS_N:
        limit = -paper_tyre.aligning_stiffness(fz) / paper_tyre.cornering_stiffness(fz)
        assert paper_tyre.pneumatic_trail(0.0, fz) == pytest.approx(limit, rel=1e-14)
        # continuous through the limit: just outside the switch the ratio gives the same value
        for a in (1e-7, 2e-6, 1e-5):
            assert paper_tyre.pneumatic_trail(a, fz) == pytest.approx(limit, rel=1e-8)
            assert paper_tyre.pneumatic_trail(-a, fz) == pytest.approx(limit, rel=1e-8)
        alpha = np.linspace(0.01, 0.3, 30)
        np.testing.assert_allclose(paper_tyre.pneumatic_trail(alpha, fz),
                                   -paper_tyre.mz0(alpha, fz) / paper_tyre.fy0(alpha, fz),
                                   rtol=1e-14)
    # a trail of a few centimetres, growing with load (Fig. 11 of the paper)
    trails = [paper_tyre.pneumatic_trail(0.0, fz) for fz in LOADS_N]
    assert all(0.005 < t < 0.1 for t in trails) and trails == sorted(trails)
    # with camber the ratio is used at small alpha too (Fy0 does not vanish there)
    t_cambered = paper_tyre.pneumatic_trail(0.0, 4000.0, 3 * DEG)
    assert t_cambered == pytest.approx(-paper_tyre.mz0(0.0, 4000.0, 3 * DEG)
                                       / paper_tyre.fy0(0.0, 4000.0, 3 * DEG), rel=1e-14)


@pytest.mark.parametrize("fz", LOADS_N)
def test_normalized_basic_curves_peak_at_one(paper_tyre, fz):
    """Fig. 15: against sigma* both basic curves peak at sigma* = 1, at their peak values D."""
    s = np.linspace(0.0, 4.0, 400_001)
    fx, fy = paper_tyre.normalized_basic_curves(s, fz)
    assert s[np.argmax(fx)] == pytest.approx(1.0, abs=2e-5)
    assert s[np.argmax(fy)] == pytest.approx(1.0, abs=2e-5)
    assert fx.max() == pytest.approx(paper_tyre.peak_longitudinal_force(fz), rel=1e-9)
    assert fy.max() == pytest.approx(paper_tyre.peak_side_force(fz), rel=1e-9)
    # the slope at the origin: dFx0/dsigma* = C_Fk sigma_xm (eq. 21)
    sigma_xm, sigma_ym = mf87.peak_slips(paper_tyre.coefficients, fz)
    fx_small, fy_small = paper_tyre.normalized_basic_curves(1e-7, fz)
    assert fx_small / 1e-7 == pytest.approx(paper_tyre.longitudinal_stiffness(fz) * sigma_xm,
                                            rel=1e-5)
    assert fy_small / 1e-7 == pytest.approx(paper_tyre.cornering_stiffness(fz) * sigma_ym,
                                            rel=1e-5)


def test_peak_slips_are_those_of_the_curves(paper_tyre):
    """sigma_xm, sigma_ym of eq. (19) from the brute-force peaks via eq. (16)."""
    for fz in LOADS_N:
        sigma_xm, sigma_ym = mf87.peak_slips(paper_tyre.coefficients, fz)
        kappa_m = paper_tyre.peak_slip_ratio(fz)
        assert sigma_xm == pytest.approx(-kappa_m / (1 + kappa_m), rel=1e-14)
        assert sigma_ym == pytest.approx(math.tan(paper_tyre.peak_slip_angle(fz)), rel=1e-14)
        assert derived.theoretical_slip(kappa_m, 0.0)[0] == pytest.approx(sigma_xm, rel=1e-14)
