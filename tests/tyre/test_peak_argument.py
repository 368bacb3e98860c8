"""peak_argument (the guess plus Halley/Newton steps) against an independent reference: 60 plain
Newton steps from u = tan(pi/(2C)) (the earlier method, converged far beyond machine precision),
on every backend, over the whole stated range 1.02 <= C <= 2.4, -10 <= E <= 0.99."""

import math

import numpy as np
import pytest

from tyre.magic_formula import peak_argument


def _reference(C, E):
    target = np.tan(0.5 * np.pi / C)
    u = np.array(target, dtype=float)
    for _ in range(60):
        f = (1.0 - E) * u + E * np.arctan(u) - target
        u = u - f / ((1.0 - E) + E / (1.0 + u * u))
    return u


def _grid():
    C = np.linspace(1.02, 2.4, 300)[:, None]
    E = np.concatenate([np.linspace(-10.0, 0.99, 400),
                        [-1e-12, 0.0, 1e-12, 0.9, 0.95, 0.98, 0.99]])[None, :]
    return np.broadcast_arrays(C, E)


def test_machine_precision_over_the_range_numpy():
    C, E = _grid()
    reference = _reference(C, E)
    assert np.max(np.abs(peak_argument(C, E) / reference - 1.0)) < 4e-15


def test_machine_precision_random_points_and_corners(rng):
    C = np.concatenate([rng.uniform(1.02, 2.4, 20000), [1.02, 1.02, 2.4, 2.4]])
    E = np.concatenate([rng.uniform(-10.0, 0.99, 20000), [-10.0, 0.99, -10.0, 0.99]])
    assert np.max(np.abs(peak_argument(C, E) / _reference(C, E) - 1.0)) < 4e-15


def test_is_the_root_and_the_peak():
    """(1-E) u + E arctan(u) = tan(pi/(2C)), i.e. C arctan(B phi) = pi/2 at the peak."""
    C, E = _grid()
    u = peak_argument(C, E)
    assert np.max(np.abs(C * np.arctan((1 - E) * u + E * np.arctan(u)) - 0.5 * np.pi)) < 1e-14


def test_exact_for_zero_curvature():
    for C in (1.02, 1.3, 1.65, 2.4):
        assert peak_argument(C, 0.0) == pytest.approx(math.tan(0.5 * math.pi / C), rel=1e-15)


@pytest.mark.parametrize("C, E", [(1.02, -10.0), (1.02, 0.99), (2.4, -10.0), (2.4, 0.99),
                                  (1.3, 0.3), (1.65, 0.55), (2.4, -4.0)])
def test_math_and_casadi_agree_with_numpy(C, E):
    import casadi as ca
    reference = float(_reference(C, E))
    value = peak_argument(C, E)                   # plain floats: the math backend
    assert isinstance(value, float)
    assert value == pytest.approx(reference, rel=4e-15)
    c, e = ca.SX.sym("C"), ca.SX.sym("E")
    function = ca.Function("peak", [c, e], [peak_argument(c, e)])
    assert float(function(C, E)) == pytest.approx(reference, rel=4e-15)
    # exact derivative through the branch-free steps: du/dE from the implicit function theorem
    jac = ca.Function("d", [c, e], [ca.jacobian(peak_argument(c, e), e)])
    u = reference
    implicit = -(math.atan(u) - u) / ((1 - E) + E / (1 + u * u))
    assert float(jac(C, E)) == pytest.approx(implicit, rel=1e-9)


def test_array_shapes_broadcast():
    C = np.array([1.3, 1.65])[:, None]
    E = np.linspace(-2.0, 0.9, 5)[None, :]
    assert peak_argument(C, E).shape == (2, 5)
    assert peak_argument(1.3, E).shape == (1, 5)
