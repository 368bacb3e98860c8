"""One definition, three backends: numpy, math floats and CasADi agree; CasADi's jacobian is right."""


import casadi as ca
import numpy as np
import pytest

from tyre import derived, ellipse, mf87
from tyre.coefficients import DEG


def _random_inputs(rng, n):
    return (rng.uniform(-0.9, 1.0, n), rng.uniform(-80 * DEG, 80 * DEG, n),
            rng.uniform(500.0, 10000.0, n), rng.uniform(-8 * DEG, 8 * DEG, n))


def _casadi_function(function, c):
    k, a, f, g = (ca.SX.sym(name) for name in ("kappa", "alpha", "fz", "gamma"))
    out = function(c, k, a, f, g)
    out = ca.vertcat(*out) if isinstance(out, tuple) else out
    return ca.Function("f", [k, a, f, g], [out, ca.jacobian(out, ca.vertcat(k, a, f, g))])


FUNCTIONS = {
    "forces": lambda c, k, a, f, g: mf87.forces(c, k, a, f, g),
    "ellipse": lambda c, k, a, f, g: ellipse.forces(c, k, a, f, g, 0.0),
    "ellipse_smooth": lambda c, k, a, f, g: ellipse.forces(c, k, a, f, g, 0.05),
    "pure": lambda c, k, a, f, g: (mf87.fx0(c, k, f), mf87.fy0(c, a, f, g), mf87.mz0(c, a, f, g)),
    "slope": lambda c, k, a, f, g: (derived.cornering_slope(c, a, f, g),),
}


@pytest.mark.parametrize("name", list(FUNCTIONS))
def test_numpy_math_casadi_agree_and_jacobian_matches_finite_differences(c, rng, name):
    function = FUNCTIONS[name]
    fun = _casadi_function(function, c)
    inputs = _random_inputs(rng, 40)
    vectorised = np.atleast_2d(np.array(function(c, *inputs)))
    for i in range(40):
        point = [float(x[i]) for x in inputs]
        scalar = np.array(function(c, *point), dtype=float).ravel()
        assert all(type(v) is float for v in function(c, *point))    # the math backend
        value, jacobian = fun(*point)
        value = np.array(value).ravel()
        scale = np.maximum(np.abs(vectorised[:, i]), 1.0)
        assert np.all(np.abs(scalar - vectorised[:, i]) <= 1e-12 * scale)
        assert np.all(np.abs(value - vectorised[:, i]) <= 1e-12 * scale)
        # central differences, step relative to each input's scale
        steps = (1e-6, 1e-6, 1e-3, 1e-6)
        jacobian = np.array(jacobian)
        for j, h in enumerate(steps):
            plus, minus = list(point), list(point)
            plus[j] += h
            minus[j] -= h
            fd = (np.array(function(c, *plus), dtype=float).ravel()
                  - np.array(function(c, *minus), dtype=float).ravel()) / (2 * h)
            tolerance = 1e-6 * np.abs(fd) + 1e-6 * scale
            assert np.all(np.abs(jacobian[:, j] - fd) <= tolerance), (name, j, jacobian[:, j], fd)


def test_tyre_methods_take_casadi_symbols(paper_tyre):
    k, a = ca.MX.sym("kappa"), ca.MX.sym("alpha")
    fx, fy, mz = paper_tyre.forces(k, a, 4000.0)
    f = ca.Function("f", [k, a], [fx, fy, mz])
    expected = paper_tyre.forces(-0.05, 0.03, 4000.0)
    np.testing.assert_allclose([float(v) for v in f(-0.05, 0.03)], expected, rtol=1e-12)
    fy = paper_tyre.with_combination("ellipse").forces(k, a, 4000.0)[1]
    assert isinstance(fy, ca.MX)


def test_batch_of_tyres_broadcasts(paper_tyre):
    """(M,) coefficient fields (a batch of variants) against (N, M) slips."""
    factors = np.array([0.8, 1.0, 1.2])
    batch = paper_tyre.variant(cornering_stiffness=factors)
    alpha = np.linspace(0.0, 0.1, 5)[:, None] * np.ones(3)
    fx, fy, mz = batch.forces(-0.02, alpha, 4000.0)
    assert fy.shape == (5, 3)
    for m, f in enumerate(factors):
        single = paper_tyre.variant(cornering_stiffness=float(f))
        np.testing.assert_allclose(fy[:, m], single.forces(-0.02, alpha[:, m], 4000.0)[1],
                                   rtol=1e-13)


def test_block_evaluation_equals_one_call(paper_tyre):
    """Tyre.forces evaluates large arrays in blocks (tyre.model.CHUNK_POINTS); same numbers."""
    from tyre import model

    rng = np.random.default_rng(3)
    n = 3 * model.CHUNK_POINTS + 17
    kappa, alpha = rng.uniform(-1.0, 1.0, n), rng.uniform(-1.5, 1.5, n)
    fz = rng.uniform(0.0, 9000.0, n)
    for load in (4000.0, fz):
        blocks = paper_tyre.forces(kappa, alpha, load, 0.03)
        whole = mf87.forces(paper_tyre.coefficients, kappa, alpha, load, 0.03)
        for b, w in zip(blocks, whole):
            np.testing.assert_allclose(b, w, rtol=1e-14, atol=1e-10)
    e = paper_tyre.with_combination("ellipse")
    for b, w in zip(e.forces(kappa, alpha, 4000.0), ellipse.forces(paper_tyre.coefficients, kappa,
                                                                 alpha, 4000.0)):
        np.testing.assert_allclose(b, w, rtol=1e-14, atol=1e-10)
    # broadcasting shapes survive the blocks
    out = paper_tyre.forces(np.zeros((300, 200)), np.full((300, 1), 0.05), 4000.0)
    assert out[1].shape == (300, 200)
    np.testing.assert_allclose(out[1], paper_tyre.fy0(0.05, 4000.0), rtol=1e-13)


@pytest.mark.parametrize("factor", ["cornering_stiffness", "longitudinal_stiffness",
                                    "aligning_stiffness", "peak", "aligning_torque_peak"])
def test_batch_of_tyres_with_scalar_inputs(paper_tyre, factor):
    """Any one coefficient field an array: every method returns (M,) with plain-number inputs
    (the backend is chosen from all fields, not from one representative)."""
    factors = np.array([0.9, 1.0, 1.1])
    batch = paper_tyre.variant(**{factor: factors})
    singles = [paper_tyre.variant(**{factor: float(f)}) for f in factors]
    calls = [lambda t: t.forces(-0.05, 0.04, 4000.0, 0.01), lambda t: t.fy0(0.04, 4000.0),
             lambda t: t.mz0(0.04, 4000.0), lambda t: t.fx0(-0.05, 4000.0),
             lambda t: t.pneumatic_trail(0.04, 4000.0), lambda t: t.peak_slip_angle(4000.0),
             lambda t: t.normalized_basic_curves(0.7, 4000.0),
             lambda t: t.with_combination("ellipse").forces(-0.05, 0.04, 4000.0)]
    def parts(result):
        return result if isinstance(result, tuple) else (result,)

    for call in calls:
        got = np.array([np.broadcast_to(np.asarray(p, dtype=float), (3,))
                        for p in parts(call(batch))])
        for m, single in enumerate(singles):
            expected = np.array([float(p) for p in parts(call(single))])
            np.testing.assert_allclose(got[:, m], expected, rtol=1e-13)
