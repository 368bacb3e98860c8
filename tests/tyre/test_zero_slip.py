"""Derivatives of the combined-slip forces at exactly zero slip (tyre.mf87.forces).

The exact model (zero_slip_smoothing = 0) must give CasADi a finite jacobian at kappa = alpha = 0
equal to the small-slip stiffnesses of eqs. (21)-(22); with smoothing epsilon > 0 the Hessian is
finite there too and pure slip is reproduced to the documented relative 0.5 (epsilon/sigma*)^2.
"""

import dataclasses

import casadi as ca
import numpy as np
import pytest

import tyre
from tyre import mf87


@pytest.fixture(scope="module")
def paper():
    return tyre.load("bakker1987")


def smoothed(t, epsilon):
    c = t.coefficients
    return tyre.MF87Tyre(c.replace(combined=dataclasses.replace(c.combined,
                                                                 zero_slip_smoothing=epsilon)))


def _jacobian_and_hessian(t, point, fz=4000.0, gamma=0.0):
    x = ca.SX.sym("x", 2)
    fx, fy, mz = t.forces(x[0], x[1], fz, gamma)
    out = ca.vertcat(fx, fy, mz)
    jac = ca.Function("j", [x], [ca.jacobian(out, x)])
    hes = ca.Function("h", [x], [ca.vertcat(*[ca.hessian(out[i], x)[0] for i in range(3)])])
    return np.array(jac(point)), np.array(hes(point))


@pytest.mark.parametrize("gamma", [0.0, 0.03])
def test_exact_jacobian_at_zero_slip_is_the_small_slip_stiffness(paper, gamma):
    jac, _ = _jacobian_and_hessian(paper, [0.0, 0.0], gamma=gamma)
    assert np.isfinite(jac).all()
    # central differences of the numeric model around the origin
    def f(v):
        return np.array(paper.forces(v[0], v[1], 4000.0, gamma))
    h = 1e-7
    fd = np.column_stack([(f(h * e) - f(-h * e)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-3)
    if gamma == 0.0:
        # eqs. (21)-(22): dFx/dkappa = C_Fkappa, dFy/dalpha = C_Falpha (B modified by eq. 27 at Fx=0)
        Bx, Cx, Dx, *_ = mf87.load_laws(paper.coefficients.brake_force, 4000.0)
        By, Cy, Dy, *_ = mf87.load_laws(paper.coefficients.side_force, 4000.0)
        assert jac[0, 0] == pytest.approx(Bx * Cx * Dx, rel=1e-12)
        assert jac[1, 1] == pytest.approx(By * Cy * Dy, rel=1e-12)


def test_smoothing_gives_finite_hessian_at_zero_slip(paper):
    _, exact_hessian = _jacobian_and_hessian(paper, [0.0, 0.0])
    assert not np.isfinite(exact_hessian).all()  # the cone at zero slip: undefined, as documented
    _, hessian = _jacobian_and_hessian(smoothed(paper, 1e-3), [0.0, 0.0], gamma=0.02)
    assert np.isfinite(hessian).all()


@pytest.mark.parametrize("epsilon", [1e-3, 1e-2])
def test_smoothing_reproduces_pure_slip_to_the_stated_order(paper, epsilon):
    t = smoothed(paper, epsilon)
    sigma_xm, sigma_ym = mf87.peak_slips(paper.coefficients, 4000.0)
    for alpha in (0.02, 0.05, 0.15):
        sigma_star = np.tan(alpha) / sigma_ym
        bound = 0.5 * (epsilon / sigma_star) ** 2 * 1.5 + 1e-12
        fy = t.forces(0.0, alpha, 4000.0)[1]
        assert abs(fy / paper.fy0(alpha, 4000.0) - 1.0) < bound
    for kappa in (-0.02, -0.1, 0.05):
        sigma_star = abs(kappa / (1 + kappa)) / sigma_xm
        bound = 0.5 * (epsilon / sigma_star) ** 2 * 1.5 + 1e-12
        fx = t.forces(kappa, 0.0, 4000.0)[0]
        assert abs(fx / paper.fx0(kappa, 4000.0) - 1.0) < bound


def test_camber_shift_cannot_turn_a_sideways_sliding_tyre_round(paper):
    """alpha + dSh_y is held within +-90 deg: braking at |alpha| -> 90 deg with camber keeps Fx < 0."""
    for sign in (1.0, -1.0):
        fx, fy, _ = paper.forces(-0.1, sign * 1.5707, 4000.0, sign * 0.17)
        assert fx <= 1e-9 and sign * fy > 0.0
