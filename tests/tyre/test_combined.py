"""Combined cornering and braking (eqs. 14-30): reduction to pure slip, limits, lock, lifted wheel."""

import math

import numpy as np
import pytest

from tyre.coefficients import DEG

LOADS_N = (2000.0, 4000.0, 6000.0, 8000.0)  # the paper's test loads


def _theoretical(kappa, alpha):
    return -kappa / (1 + kappa), -np.tan(alpha) / (1 + kappa)     # eq. (16)


@pytest.mark.parametrize("gamma_deg", [-5.0, 0.0, 3.0, 5.0])
def test_combined_equals_pure_at_zero_slip_ratio_any_camber(paper_tyre, gamma_deg):
    alpha = np.linspace(-np.pi / 2, np.pi / 2, 721)
    gamma = gamma_deg * DEG
    for fz in LOADS_N:
        fx, fy, mz = paper_tyre.forces(0.0, alpha, fz, gamma)
        np.testing.assert_allclose(fx, 0.0, atol=1e-9)
        # exact wherever the camber-shifted slip angle stays within +-90 deg (mf87 holds it
        # there; beyond, a sliver of width a9 |gamma| at sideways sliding, it is held at +-90)
        inside = np.abs(alpha + paper_tyre.coefficients.side_force.a9 * gamma) <= np.pi / 2
        np.testing.assert_allclose(fy[inside], paper_tyre.fy0(alpha, fz, gamma)[inside],
                                   rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(mz[inside], paper_tyre.mz0(alpha, fz, gamma)[inside],
                                   rtol=1e-12, atol=1e-9)
        assert inside.sum() >= len(alpha) - 2


def test_combined_equals_pure_at_zero_slip_angle(paper_tyre):
    kappa = np.concatenate([np.linspace(-1.0, 1.0, 801), [5.0, 50.0]])
    for fz in LOADS_N:
        fx, fy, mz = paper_tyre.forces(kappa, 0.0, fz)
        np.testing.assert_allclose(fx, paper_tyre.fx0(kappa, fz), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(fy, 0.0, atol=1e-9)
        np.testing.assert_allclose(mz, 0.0, atol=1e-9)


@pytest.mark.parametrize("fz", LOADS_N)
def test_small_slip_limits_eqs_21_22(paper_tyre, fz):
    """eqs. (21)-(22): Fx = -C_Fk sigma_x, Fy = -C_Fa sigma_y for small slip in any direction."""
    cfk = paper_tyre.longitudinal_stiffness(fz)
    cfa = paper_tyre.cornering_stiffness(fz)
    for angle in np.linspace(0.0, 2.0 * np.pi, 13):
        kappa, alpha = 1e-6 * math.cos(angle), 1e-6 * math.sin(angle)
        sx, sy = _theoretical(kappa, alpha)
        fx, fy, _ = paper_tyre.forces(kappa, alpha, fz)
        assert fx == pytest.approx(-cfk * sx, rel=1e-4, abs=1e-6)
        assert fy == pytest.approx(-cfa * sy, rel=1e-4, abs=1e-6)


def _equal_friction_tyre(paper_tyre, fz):
    """The paper's tyre with its side-force peak scaled so that the sliding forces are equal at
    fz: Fy0(90 deg) = -Fx0(kappa = -1) (the equal friction coefficient of eqs. 23-24), and
    beta = 0: eq. (27) stiffens the side-force curve under braking, which moves its sliding value
    by ~1e-4 relative, and eqs. (23)-(24) are stated without it."""
    from scipy.optimize import brentq

    from tyre.coefficients import CombinedSlip

    paper_tyre = paper_tyre.replace(combined=CombinedSlip(longitudinal_force_sensitivity_per_n=0.0))

    target = -paper_tyre.fx0(-1.0, fz)

    def gap(f):
        return paper_tyre.variant(side_force_peak=f).fy0(math.pi / 2, fz) - target

    return paper_tyre.variant(side_force_peak=brentq(gap, 0.5, 2.0, xtol=1e-15))


@pytest.mark.parametrize("fz", [2000.0, 6000.0])
def test_large_slip_direction_and_magnitude_eqs_23_24(paper_tyre, fz):
    """eqs. (23)-(24), equal friction mu: at wheel lock (sigma* -> inf) the force is mu Fz
    opposite the slip velocity, i.e. along -(sigma_x, sigma_y), for any slip angle."""
    t = _equal_friction_tyre(paper_tyre, fz)
    mu_fz = -t.fx0(-1.0, fz)
    for alpha in np.linspace(-80.0, 80.0, 17) * DEG:
        fx, fy, _ = t.forces(-1.0, alpha, fz)
        # sigma = (-kappa, -tan alpha)/(1+kappa): direction (1, -tan alpha) at kappa -> -1
        direction = np.array([1.0, -math.tan(alpha)]) / math.hypot(1.0, math.tan(alpha))
        assert fx == pytest.approx(-direction[0] * mu_fz, rel=1e-9)
        assert fy == pytest.approx(-direction[1] * mu_fz, rel=1e-9, abs=1e-6)


def test_lock_and_ninety_degrees_finite_and_opposite_slip_velocity(paper_tyre):
    alphas = np.linspace(-90.0, 90.0, 37) * DEG
    for fz in LOADS_N:
        fx, fy, mz = paper_tyre.forces(-1.0, alphas, fz)
        assert np.all(np.isfinite(fx)) and np.all(np.isfinite(fy)) and np.all(np.isfinite(mz))
        # slip velocity at lock: V_sx = V_x > 0, V_sy = -V_x tan(alpha)  (eq. 17)
        assert np.all(fx[np.abs(alphas) < np.pi / 2 - 1e-9] < 0.0)
        assert np.all(np.sign(fy) == np.sign(np.round(alphas, 12)))
        # direction close to the exact opposite (exact with equal friction, test above); the
        # paper's tyre slides 5-20 % harder sideways than lengthways (Fy0(90 deg) vs Fx0(-1)),
        # which turns the force by at most 5.35 deg (measured, 8 kN, alpha = 40-50 deg)
        inner = np.abs(alphas) < np.pi / 2 - 1e-9
        deviation = np.arctan2(fy, -fx)[inner] - alphas[inner]
        assert np.max(np.abs(deviation)) < 5.5 * DEG
        for kappa in (-1.0, -0.5, 0.0, 0.5):
            for alpha in (-np.pi / 2, np.pi / 2):
                fx, fy, mz = paper_tyre.forces(kappa, alpha, fz)
                assert all(math.isfinite(v) for v in (fx, fy, mz))
                # at 90 deg the slip velocity is purely lateral: the force is purely lateral
                assert abs(fx) < 1e-6 * abs(fy)
                assert np.sign(fy) == np.sign(alpha)


def test_lifted_wheel_gives_zero(paper_tyre):
    for fz in (0.0, -1.0, -5000.0):
        fx, fy, mz = paper_tyre.forces(np.array([-0.1, 0.0, 0.2]), 0.1, fz, 2 * DEG)
        assert np.all(fx == 0.0) and np.all(fy == 0.0) and np.all(mz == 0.0)
        assert paper_tyre.fy0(0.1, fz, 2 * DEG) == 0.0
        assert paper_tyre.mz0(0.1, fz) == 0.0
        assert paper_tyre.fx0(-0.1, fz) == 0.0
    # continuous to zero: small loads give small forces
    assert abs(paper_tyre.forces(-0.1, 0.1, 0.5)[1]) < 1.0


def test_camber_sign(paper_tyre):
    """Table 3 has a11 > 0 for Fy: positive camber gives a positive side force at zero slip."""
    assert paper_tyre.coefficients.side_force.a11 > 0
    for fz in LOADS_N:
        assert paper_tyre.fy0(0.0, fz, 2 * DEG) > 0.0
        assert paper_tyre.fy0(0.0, fz, -2 * DEG) < 0.0
        assert paper_tyre.forces(0.0, 0.0, fz, 2 * DEG)[1] > 0.0
        # the camber thrust of eq. (12) at alpha = -Sh: dSv = (a10 Fz^2 + a11 Fz) gamma
        ch = paper_tyre.coefficients.side_force
        gamma = 3 * DEG
        expected = (ch.a10 * fz + ch.a11) * fz * gamma
        assert paper_tyre.fy0(-ch.a9 * gamma, fz, gamma) == pytest.approx(expected, rel=1e-12)
        # in the paper's units: 14.8 N per kN per degree
        assert expected == pytest.approx(14.8 * fz / 1000 * 3, rel=1e-12)


def test_braking_stiffens_the_side_force_eq_27(paper_tyre):
    """eq. (27): with beta > 0 braking raises the side force at small slip angle."""
    c = paper_tyre.coefficients
    no_beta = paper_tyre.replace(combined=c.combined.__class__(
        longitudinal_force_sensitivity_per_n=0.0))
    fy_beta = paper_tyre.forces(-0.02, 0.5 * DEG, 4000.0)[1]
    fy_none = no_beta.forces(-0.02, 0.5 * DEG, 4000.0)[1]
    assert fy_beta > fy_none


def test_carcass_compliance_term_eq_29_30(paper_tyre):
    """eqs. (29)-(30): Mz = Mz' - s Fx Fy: changing C_cx, C_cy changes Mz by exactly -ds Fx Fy."""
    c = paper_tyre.coefficients
    stiffer = paper_tyre.replace(combined=c.combined.__class__(
        lateral_carcass_stiffness_n_per_m=300e3, longitudinal_carcass_stiffness_n_per_m=500e3))
    kappa, alpha, fz = -0.05, 3 * DEG, 4000.0
    fx, fy, mz = paper_tyre.forces(kappa, alpha, fz)
    fx2, fy2, mz2 = stiffer.forces(kappa, alpha, fz)
    s1 = 1 / 150e3 - 1 / 400e3
    s2 = 1 / 300e3 - 1 / 500e3
    assert (fx2, fy2) == (fx, fy)
    assert mz2 - mz == pytest.approx(-(s2 - s1) * fx * fy, rel=1e-9)
