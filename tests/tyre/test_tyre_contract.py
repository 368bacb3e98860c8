"""The tyre contract (issue 11): invariants every tyre class of the registry keeps, tested on every
shipped data file of every registered template and on the friction-ellipse tyre, in the style of
scipy's tests over every solve_ivp method.

Properties, not golden values: zero slip gives zero force, mirror symmetry, combined slip equals
pure slip when one slip is zero, the slip inversion inverts, the stiffnesses are the slopes at
zero slip, the parameter vector reproduces the tyre (and its CasADi jacobian is the finite
difference), variants scale what they name, and numpy, math and CasADi give the same numbers.
Tyres with offsets (a .tir file's ply steer and conicity terms) are mirror symmetric and give no
force at zero slip once their documented ``offset_parameters`` are zero (``without_offsets``).
"""

import warnings

import casadi as ca
import numpy as np
import pytest

import tyre
from tyre import backend, registry

SAMPLES = sorted((registry.template_of(path), path.stem)
                 for path in sorted(tyre.DATA.iterdir())
                 if path.suffix in (".toml", ".tir") and not path.stem.endswith("_table1"))
CASES = [(template, name, "native") for template, name in SAMPLES] + [
    ("MF87", "bakker1987", "ellipse"),
    ("MF61", "MagicFormula61_Parameters", "mounted_left")]   # TYRESIDE 'RIGHT': the mirror
LOAD_FRACTIONS = (0.25, 0.45)     # of the upper end of the tyre's load range
CAMBER_RAD = 0.03
KAPPA = np.array([-0.4, -0.08, -0.01, -1e-4, 0.0, 2e-3, 0.05, 0.3])
ALPHA = np.array([0.0, 1e-4, 0.01, 0.06, 0.3])


def _id(case):
    template, name, law = case
    return f"{template}-{name}" + ("" if law == "native" else f"-{law}")


@pytest.fixture(scope="module", params=CASES, ids=_id)
def t(request):
    template, name, law = request.param
    if law.startswith("mounted_"):
        mounted = tyre.load(name).mounted_on(law.split("_")[1])
        assert mounted.mirrored
        return mounted
    return tyre.load(name).with_combination(law)


def _loads(t):
    return [fraction * t.load_range_n[1] for fraction in LOAD_FRACTIONS]


def _arrays(values):
    return [np.asarray(v, dtype=float) for v in values]


def test_every_registered_template_has_a_sample_and_reads_its_class():
    assert {"MF87", "MF52", "MF61", "MF62"} <= set(registry.templates())
    assert set(registry.templates()) == {template for template, _ in SAMPLES}
    for template, name in SAMPLES:
        t = tyre.load(name)
        assert t.template == template
        assert type(t) is registry.tyre_class(template)
        assert isinstance(t, tyre.Tyre)


def test_backend_of_a_plain_tyre(t):
    assert t.backend() is backend.MATH
    assert t.is_batch is False and t.batch_size is None


def test_zero_slip_gives_zero_force(t):
    free = t.without_offsets()
    for fz in _loads(t):
        for value in free.forces(0.0, 0.0, fz, 0.0):
            assert abs(value) <= 1e-9
        np.testing.assert_allclose(_arrays(free.forces(np.zeros(3), 0.0, np.array(_loads(t) + [fz]),
                                                       0.0)), 0.0, atol=1e-9)
        assert (free.fx0(0.0, fz), free.fy0(0.0, fz), free.mz0(0.0, fz)) == pytest.approx(
            (0.0, 0.0, 0.0), abs=1e-9)
    if not t.offset_parameters:
        assert free is t


def test_mirror_symmetry(t):
    """forces(kappa, -alpha, fz, -gamma) = (Fx, -Fy, -Mz); pure slip likewise."""
    free = t.without_offsets()
    kappa, alpha = KAPPA[:, None], ALPHA[None, :]
    for fz in _loads(t):
        for gamma in (0.0, CAMBER_RAD):
            fx, fy, mz = _arrays(free.forces(kappa, alpha, fz, gamma))
            fx_m, fy_m, mz_m = _arrays(free.forces(kappa, -alpha, fz, -gamma))
            scale = np.max(np.abs(fy))
            np.testing.assert_allclose(fx_m, fx, rtol=1e-13, atol=1e-12 * scale)
            np.testing.assert_allclose(fy_m, -fy, rtol=1e-13, atol=1e-12 * scale)
            np.testing.assert_allclose(mz_m, -mz, rtol=1e-13, atol=1e-12 * scale)
            np.testing.assert_allclose(free.fy0(-ALPHA, fz, -gamma), -free.fy0(ALPHA, fz, gamma),
                                       rtol=1e-13, atol=1e-12 * scale)
            np.testing.assert_allclose(free.mz0(-ALPHA, fz, -gamma), -free.mz0(ALPHA, fz, gamma),
                                       rtol=1e-13, atol=1e-12 * scale)


def test_offsets_are_parameters_and_leave_the_stiffnesses(t):
    assert set(t.offset_parameters) <= set(t.parameter_names)
    free = t.without_offsets()
    for fz in _loads(t):
        assert free.stiffnesses(fz) == t.stiffnesses(fz)


def test_combined_equals_pure_when_one_slip_is_zero(t):
    free = t.without_offsets()
    for fz in _loads(t):
        # alpha = 0 at zero camber: the longitudinal force is Fx0 (offsets or not)
        fx = t.forces(KAPPA, 0.0, fz, 0.0)[0]
        np.testing.assert_allclose(fx, t.fx0(KAPPA, fz), rtol=1e-13, atol=1e-9)
        # kappa = 0: the side force is Fy0 at any camber (offsets or not)
        for gamma in (0.0, CAMBER_RAD):
            fy = t.forces(0.0, ALPHA, fz, gamma)[1]
            np.testing.assert_allclose(fy, t.fy0(ALPHA, fz, gamma), rtol=1e-13, atol=1e-9)
        # kappa = 0: the aligning torque is Mz0 at zero camber (without offsets: an MF 6 tyre
        # adds s Fx, and Fx(kappa = 0) != 0 with offsets)
        mz = free.forces(0.0, ALPHA, fz, 0.0)[2]
        np.testing.assert_allclose(mz, free.mz0(ALPHA, fz, 0.0), rtol=1e-13, atol=1e-9)


def _peak_slips(t, fz):
    """(braking, driving) slip ratio of the largest |Fx0| on each side, from a dense grid."""
    braking = np.linspace(-0.6, 0.0, 60001)
    driving = np.linspace(0.0, 0.6, 60001)
    return (braking[np.argmin(t.fx0(braking, fz))], driving[np.argmax(t.fx0(driving, fz))])


def test_slip_ratio_for_force_inverts_fx0(t):
    for fz in _loads(t):
        braking, driving = _peak_slips(t, fz)
        kappa = np.array([f * braking for f in (0.9, 0.6, 0.3, 0.05)]
                         + [f * driving for f in (0.05, 0.3, 0.6, 0.9)])
        target = t.fx0(kappa, fz)
        for k, f in zip(kappa, target):
            found = t.slip_ratio_for_force(float(f), fz)
            assert abs(t.fx0(found, fz) - f) <= 1e-9 * abs(f), (k, found)
        # the same on numpy arrays (several loads at once) and on CasADi
        found = t.slip_ratio_for_force(target, np.full(kappa.shape, fz))
        np.testing.assert_allclose(t.fx0(found, fz), target, rtol=1e-9)
        x = ca.SX.sym("fx")
        inverse = ca.Function("inverse", [x], [t.slip_ratio_for_force(x, fz)])
        np.testing.assert_allclose(np.array(inverse(target[2])).item(),
                                   t.slip_ratio_for_force(float(target[2]), fz), rtol=1e-13)


def test_stiffnesses_are_the_slopes_at_zero_slip(t):
    """C_alpha: central difference (Richardson); C_kappa: backward difference (Richardson; the
    driving extension of the 1987 model has a continuous slope but not curvature at 0)."""
    free = t.without_offsets()
    for fz in _loads(t):
        c_kappa, c_alpha = t.stiffnesses(fz)
        h = 1e-4
        coarse = (free.fy0(h, fz) - free.fy0(-h, fz)) / (2 * h)
        fine = (free.fy0(h / 2, fz) - free.fy0(-h / 2, fz)) / h
        assert c_alpha == pytest.approx((4 * fine - coarse) / 3, rel=1e-7)
        h = 1e-5
        coarse = (free.fx0(0.0, fz) - free.fx0(-h, fz)) / h
        fine = (free.fx0(0.0, fz) - free.fx0(-h / 2, fz)) / (h / 2)
        assert c_kappa == pytest.approx(2 * fine - coarse, rel=1e-6)
        assert c_alpha == pytest.approx(t.cornering_stiffness(fz), rel=1e-14)
        assert c_kappa == pytest.approx(t.longitudinal_stiffness(fz), rel=1e-14)
    loads = np.array(_loads(t))
    both = t.stiffnesses(loads)
    for i, fz in enumerate(loads):
        assert [float(v[i]) for v in both] == pytest.approx(list(t.stiffnesses(fz)), rel=1e-14)


def test_peak_forces_are_the_largest_pure_slip_forces(t):
    free = t.without_offsets()
    alpha = np.linspace(0.0, 0.8, 80001)
    kappa = np.linspace(-1.0, 0.0, 100001)
    for fz in _loads(t):
        assert free.peak_side_force(fz) == pytest.approx(np.max(free.fy0(alpha, fz)), rel=1e-7)
        assert free.peak_longitudinal_force(fz) == pytest.approx(
            np.max(np.abs(free.fx0(kappa, fz))), rel=1e-7)


def _grid():
    kappa, alpha = np.meshgrid([-0.2, -0.02, 0.0, 0.03], [-0.1, 0.0, 0.02, 0.25])
    return kappa.ravel(), alpha.ravel()


def test_with_parameters_reproduces_the_tyre(t):
    names, vector = t.parameter_names, t.parameter_vector()
    assert len(names) == len(set(names)) == vector.shape[0]
    again = t.with_parameters(vector)
    assert type(again) is type(t) and again.combination == t.combination
    kappa, alpha = _grid()
    for fz in _loads(t):
        for a, b in zip(again.forces(kappa, alpha, fz, CAMBER_RAD),
                        t.forces(kappa, alpha, fz, CAMBER_RAD)):
            np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(again.parameter_vector(), vector)
    with pytest.raises(tyre.TyreError, match=f"expected {len(names)}"):
        t.with_parameters(vector[:-1])


def test_symbolic_parameters_give_the_finite_difference_jacobian(t):
    vector = t.parameter_vector()
    theta = ca.SX.sym("theta", vector.shape[0])
    symbolic = t.with_parameters(theta)
    assert symbolic.backend() is backend.CASADI
    fz = _loads(t)[0]
    point = (-0.03, 0.05, fz, 0.02)
    out = ca.vertcat(*symbolic.forces_unchecked(*point))
    value, jacobian = ca.Function("f", [theta], [out, ca.jacobian(out, theta)])(vector)
    forces = np.array(t.forces(*point))
    np.testing.assert_allclose(np.array(value).ravel(), forces, rtol=1e-13)
    jacobian = np.array(jacobian)
    scale = np.max(np.abs(forces))
    checked = 0
    for i in np.flatnonzero(vector):
        h = 1e-6 * abs(vector[i])
        up, down = vector.copy(), vector.copy()
        up[i] += h
        down[i] -= h
        difference = (np.array(t.with_parameters(up).forces(*point))
                      - np.array(t.with_parameters(down).forces(*point))) / (2 * h)
        np.testing.assert_allclose(jacobian[:, i], difference, rtol=1e-5,
                                   atol=1e-7 * scale / abs(vector[i]),
                                   err_msg=t.parameter_names[i])
        checked += 1
    assert checked >= 20


QUANTITY_EFFECTS = {   # factor 1.2 on the quantity -> the interface values it scales by 1.2
    "cornering_stiffness": ("c_alpha",),
    "longitudinal_stiffness": ("c_kappa",),
    "peak": ("side_peak", "longitudinal_peak"),
    "side_force_peak": ("side_peak",),
    "brake_force_peak": ("longitudinal_peak",),
}


def _quantities(t, fz):
    c_kappa, c_alpha = t.stiffnesses(fz)
    return {"c_kappa": c_kappa, "c_alpha": c_alpha, "side_peak": t.peak_side_force(fz),
            "longitudinal_peak": t.peak_longitudinal_force(fz)}


@pytest.mark.parametrize("quantity", sorted(QUANTITY_EFFECTS))
def test_variant_factors_do_what_they_say(t, quantity):
    assert quantity in t.variant_quantities()
    v = t.variant(**{quantity: 1.2})
    assert type(v) is type(t) and v.combination == t.combination
    low, high = t.load_range_n
    for fz in np.linspace(max(low, 0.05 * high), 0.9 * high, 5):
        before, after = _quantities(t, fz), _quantities(v, fz)
        for key, value in before.items():
            factor = 1.2 if key in QUANTITY_EFFECTS[quantity] else 1.0
            assert after[key] == pytest.approx(factor * value, rel=1e-13), key


def test_variant_batches_symbols_and_refusals(t):
    factors = np.array([1.0, 1.2, 1.4])
    batch = t.variant(cornering_stiffness=factors)
    assert batch.is_batch and batch.batch_size == 3 and batch.backend() is backend.NUMPY
    fz = _loads(t)[0]
    np.testing.assert_allclose(batch.stiffnesses(fz)[1], factors * t.stiffnesses(fz)[1],
                               rtol=1e-13)
    s = ca.SX.sym("s")
    symbolic = t.variant(cornering_stiffness=s)
    assert symbolic.backend() is backend.CASADI
    fy = ca.Function("fy", [s], [symbolic.forces_unchecked(-0.01, 0.03, fz, 0.0)[1]])
    assert float(fy(1.2)) == pytest.approx(
        t.variant(cornering_stiffness=1.2).forces(-0.01, 0.03, fz, 0.0)[1], rel=1e-13)
    with pytest.raises(tyre.TyreError, match="unknown factor 'grip'.*cornering_stiffness"):
        t.variant(grip=1.1)
    with pytest.raises(tyre.TyreError, match="peak = -0.5"):
        t.variant(peak=-0.5)


def test_numpy_math_and_casadi_agree(t):
    kappa, alpha = _grid()
    symbols = ca.SX.sym("k"), ca.SX.sym("a"), ca.SX.sym("f"), ca.SX.sym("g")
    function = ca.Function("forces", list(symbols), [ca.vertcat(*t.forces_unchecked(*symbols))])
    for fz in _loads(t):
        arrays = np.array(t.forces(kappa, alpha, fz, CAMBER_RAD))
        assert arrays.shape == (3, kappa.size)
        for i, (k, a) in enumerate(zip(kappa, alpha)):
            scalar = t.forces_unchecked(float(k), float(a), fz, CAMBER_RAD, backend.MATH)
            assert all(isinstance(v, float) for v in scalar)
            np.testing.assert_allclose(scalar, arrays[:, i], rtol=1e-12, atol=1e-9)
            np.testing.assert_allclose(np.array(function(k, a, fz, CAMBER_RAD)).ravel(),
                                       arrays[:, i], rtol=1e-12, atol=1e-9)
        c = t.stiffnesses(fz, backend.MATH)
        f = ca.SX.sym("fz")
        stiffness = ca.Function("c", [f], [ca.vertcat(*t.stiffnesses(f))])
        np.testing.assert_allclose(np.array(stiffness(fz)).ravel(), c, rtol=1e-13)
        np.testing.assert_allclose(t.stiffnesses(np.array([fz]), backend.NUMPY), np.array(c)[:, None],
                                   rtol=1e-13)


def test_combination_laws_are_listed_and_refused_by_name(t):
    assert t.combination in t.combination_laws() and "native" in t.combination_laws()
    native = t.with_combination("native")
    assert native.combination == t.native_combination
    with pytest.raises(tyre.TyreError, match="unknown combination law 'circle'.*native"):
        t.with_combination("circle")


def test_checked_inputs_name_the_bad_value(t):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(tyre.TyreError, match="slip angle alpha"):
            t.forces(0.0, float("nan"), 4000.0)
        with pytest.raises(tyre.TyreError, match="wheel load fz"):
            t.fx0(0.0, float("inf"))


def test_relaxation_lengths_are_positive_plausible_and_agree_on_backends(t):
    """(sigma_kappa, sigma_alpha) in 0.05-1.5 m at road loads; floats, numpy (several loads and a
    batch of tyres) and CasADi agree; a lifted wheel gets a finite, non-negative length."""
    loads = np.array(_loads(t))
    both = t.relaxation_lengths(loads, backend.NUMPY)
    f = ca.SX.sym("fz")
    symbolic = ca.Function("sigma", [f], [ca.vertcat(*t.relaxation_lengths(f))])
    for i, fz in enumerate(loads):
        lengths = t.relaxation_lengths(float(fz))
        assert all(isinstance(v, float) and 0.05 <= v <= 1.5 for v in lengths), lengths
        np.testing.assert_allclose([v[i] for v in both], lengths, rtol=1e-14)
        np.testing.assert_allclose(np.array(symbolic(fz)).ravel(), lengths, rtol=1e-13)
    assert all(np.isfinite(v) and v >= 0.0 for v in t.relaxation_lengths(0.0))
    batch = t.variant(cornering_stiffness=np.array([0.9, 1.1]))
    for m, factor in enumerate((0.9, 1.1)):
        single = t.variant(cornering_stiffness=factor).relaxation_lengths(loads[0])
        np.testing.assert_allclose([np.broadcast_to(v, (2,))[m]
                                    for v in batch.relaxation_lengths(loads[0])], single,
                                   rtol=1e-14)
