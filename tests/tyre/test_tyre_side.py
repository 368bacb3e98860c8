"""TYRESIDE of a .tir file (issue 14): a tyre measured on one side of the car, mounted on the other,
is mirrored as MF-Tyre/Adams Tire mirror it -- "with respect to slip angle zero":
Fx'(k, a, g) = Fx(k, -a, -g), Fy' = -Fy(k, -a, -g), Mz' = -Mz(...), Mx' = -Mx(...), My' = My(...).

The shipped MF 6.1/6.2 samples have conicity and ply steer (Fy != 0 at zero slip), so a mirror
that did nothing, or flipped only the inputs, fails these tests."""

import warnings

import casadi as ca
import numpy as np
import pytest

import tyre
import tyre.mfeval
from tyre import backend, tir
from tyre.mf6_tyre import MF6Tyre

RIGHT = "MagicFormula61_Parameters"     # TYRESIDE = 'RIGHT'
LEFT = "PacejkaBook_Defaults"           # TYRESIDE = 'Left'
ALPHA = np.array([-0.25, -0.08, -0.01, 0.0, 0.004, 0.03, 0.2])
KAPPA = np.array([-0.3, -0.05, 0.0, 0.02, 0.15])


@pytest.fixture(scope="module")
def right():
    return tyre.load(RIGHT)


@pytest.fixture(scope="module")
def left_mounted(right):
    return right.mounted_on("left")


def test_the_side_is_read_from_tyreside():
    assert tyre.load(RIGHT).side == "right"
    assert tyre.load(LEFT).side == "left"                         # 'Left': any case
    assert tyre.load("MagicFormula52_Parameters").side is None    # no TYRESIDE
    assert tyre.load("bakker1987").side is None                   # the 1987 tables have none
    assert not tyre.load(RIGHT).mirrored


def test_mounted_on_its_own_side_is_itself_and_the_other_side_a_cached_mirror(right):
    assert right.mounted_on("right") is right
    assert right.mounted_on("RIGHT") is right
    mirror = right.mounted_on("left")
    assert mirror is not right and mirror.mirrored and mirror.side == "left"
    assert mirror.measured_side == "right"
    assert right.mounted_on("left") is mirror                 # one object: the models group by it
    assert mirror.mounted_on("right") is right                # the mirror's mirror
    assert mirror.mounted_on("left") is mirror
    assert "mirrored" in repr(mirror) and "mirrored" not in repr(right)
    paper = tyre.load("bakker1987")
    assert paper.mounted_on("left") is paper and paper.mounted_on("right") is paper
    no_side = tyre.load("MagicFormula52_Parameters")
    assert no_side.mounted_on("left") is no_side


@pytest.mark.parametrize("bad", ["middle", "", None, 1])
def test_a_bad_side_is_a_one_line_error_naming_it(right, bad):
    for t in (right, tyre.load("bakker1987")):
        with pytest.raises(tyre.TyreError, match=r"tyre side = .*expected 'left' or 'right'") \
                as error:
            t.mounted_on(bad)
        assert "\n" not in str(error.value) and repr(bad) in str(error.value)


def test_the_shipped_sample_is_asymmetric_so_the_mirror_is_visible(right, left_mounted):
    fz = 4000.0
    fy0 = float(right.fy0(0.0, fz))
    assert abs(fy0) > 20.0                                   # conicity/ply steer: ~ -50 N
    assert float(left_mounted.fy0(0.0, fz)) == pytest.approx(-fy0, rel=1e-14)
    # not the same curve: a mirrored tyre is not the original with alpha negated only
    assert np.max(np.abs(left_mounted.fy0(ALPHA, fz) - right.fy0(-ALPHA, fz))) > 40.0


@pytest.mark.parametrize("fz", [2500.0, 6000.0])
def test_pure_slip_mirrors_at_zero_camber(right, left_mounted, fz):
    # the mirrored tyre's Fy(-alpha) = -Fy(alpha) of the original, Mz likewise, Fx unchanged
    np.testing.assert_array_equal(left_mounted.fy0(-ALPHA, fz), -right.fy0(ALPHA, fz))
    np.testing.assert_array_equal(left_mounted.mz0(-ALPHA, fz), -right.mz0(ALPHA, fz))
    np.testing.assert_array_equal(left_mounted.fx0(KAPPA, fz), right.fx0(KAPPA, fz))


def test_combined_slip_and_camber_mirror(right, left_mounted):
    kappa, alpha = (v.ravel() for v in np.meshgrid(KAPPA, ALPHA))
    for gamma in (-0.04, 0.0, 0.03):
        fx_m, fy_m, mz_m = left_mounted.forces(kappa, alpha, 4500.0, gamma)
        fx, fy, mz = right.forces(kappa, -alpha, 4500.0, -gamma)
        np.testing.assert_array_equal(fx_m, fx)
        np.testing.assert_array_equal(fy_m, -fy)
        np.testing.assert_array_equal(mz_m, -mz)
    # camber alone: the camber force of the mirror is the original's at -gamma, negated
    assert float(left_mounted.fy0(0.0, 4500.0, 0.05)) == pytest.approx(
        -float(right.fy0(0.0, 4500.0, -0.05)), rel=1e-14)


def test_moments_of_the_steady_state_mirror(right, left_mounted):
    s_m = left_mounted.steady_state(-0.04, 0.06, 5000.0, 0.02, speed_m_s=25.0)
    s = right.steady_state(-0.04, -0.06, 5000.0, -0.02, speed_m_s=25.0)
    assert abs(s.overturning_moment_nm) > 1.0
    assert s_m.overturning_moment_nm == pytest.approx(-s.overturning_moment_nm, rel=1e-14)
    assert s_m.rolling_resistance_moment_nm == pytest.approx(s.rolling_resistance_moment_nm,
                                                             rel=1e-14)
    assert s_m.lateral_force_n == pytest.approx(-s.lateral_force_n, rel=1e-14)
    assert s_m.aligning_torque_nm == pytest.approx(-s.aligning_torque_nm, rel=1e-14)
    assert s_m.residual_torque_nm == pytest.approx(-s.residual_torque_nm, rel=1e-14)
    for name in ("cornering_stiffness_n_per_rad", "longitudinal_slip_stiffness_n",
                 "pneumatic_trail_m", "effective_rolling_radius_m", "loaded_radius_m"):
        assert getattr(s_m, name) == pytest.approx(getattr(s, name), rel=1e-12), name


def test_stiffnesses_and_relaxation_are_the_same_and_the_peak_is_the_mirrors(right,
                                                                               left_mounted):
    fz = 4000.0
    assert left_mounted.stiffnesses(fz) == pytest.approx(right.stiffnesses(fz), rel=1e-14)
    assert left_mounted.relaxation_lengths(fz) == pytest.approx(right.relaxation_lengths(fz),
                                                                rel=1e-14)
    # the largest side force of each tyre is its own curve's maximum (they differ by 2 |SVy|)
    alpha = np.linspace(-0.6, 0.6, 60001)
    for t in (right, left_mounted):
        assert t.peak_side_force(fz) == pytest.approx(np.max(t.fy0(alpha, fz)), rel=1e-7)
    assert abs(right.peak_side_force(fz) - left_mounted.peak_side_force(fz)) > 50.0


def test_the_validity_ranges_mirror_with_the_tyre():
    text = (tyre.DATA / f"{RIGHT}.tir").read_text()
    for old, new in (("ALPMIN                   =    -0.96", "ALPMIN = -0.1"),
                     ("ALPMAX                   =    0.96", "ALPMAX = 0.2")):
        assert old in text
        text = text.replace(old, new)
    as_file = MF6Tyre(tyre.mf6.parameters_from_tir(tir.parse(text, "asym.tir")),
                      tir.parse(text, "asym.tir"), ranges="raise")
    assert as_file.validity.slip_angle_rad == (-0.2, 0.1)     # project signs: alpha = -alpha_W
    mirror = as_file.mounted_on("left")
    assert mirror.validity.slip_angle_rad == (-0.1, 0.2)
    mirror.fy0(0.15, 4000.0)                                  # inside the mirrored range
    with pytest.raises(tyre.TyreError, match="slip angle alpha = 0.15 rad"):
        as_file.fy0(0.15, 4000.0)


def test_copies_keep_the_mounting(left_mounted):
    for copy in (left_mounted.variant(cornering_stiffness=1.1), left_mounted.with_ranges(
            "extrapolate"), left_mounted.with_pressure(2.4e5), left_mounted.without_offsets(),
            left_mounted.with_parameters(left_mounted.parameter_vector())):
        assert copy.mirrored and copy.side == "left"
    # without offsets the two sides are the same tyre
    free_m, free = left_mounted.without_offsets(), tyre.load(RIGHT).without_offsets()
    np.testing.assert_allclose(free_m.fy0(ALPHA, 4000.0), free.fy0(ALPHA, 4000.0),
                               rtol=1e-12, atol=1e-9)


def test_backends_agree_on_the_mirrored_tyre(left_mounted):
    k, a, z, g = ca.SX.sym("k"), ca.SX.sym("a"), ca.SX.sym("z"), ca.SX.sym("g")
    function = ca.Function("f", [k, a, z, g],
                           [ca.vertcat(*left_mounted.forces_unchecked(k, a, z, g, backend.CASADI))])
    for point in ((-0.05, 0.04, 4000.0, 0.01), (0.02, -0.1, 5500.0, -0.02)):
        symbolic = np.asarray(function(*point)).ravel()
        numeric = [float(v) for v in left_mounted.forces_unchecked(*point, backend.MATH)]
        np.testing.assert_allclose(symbolic, numeric, rtol=1e-12)


def test_a_saved_mirror_keeps_the_measured_side(left_mounted, tmp_path):
    path = left_mounted.save(tmp_path / "saved.tir")
    again = tyre.load(path)
    assert again.side == "right" and not again.mirrored       # the coefficients are as measured
    assert float(again.mounted_on("left").fy0(0.05, 4000.0)) == pytest.approx(
        float(left_mounted.fy0(0.05, 4000.0)), rel=1e-12)


def _with_tyreside(value, tmp_path):
    text = (tyre.DATA / f"{RIGHT}.tir").read_text().replace("'RIGHT'", value)
    path = tmp_path / "side.tir"
    path.write_text(text)
    return path


def test_symmetric_has_no_side_and_a_bad_tyreside_names_the_file_line(tmp_path):
    t = tyre.load(_with_tyreside("'SYMMETRIC'", tmp_path))
    assert t.side is None and t.mounted_on("left") is t and t.mounted_on("right") is t
    with pytest.raises(tyre.TyreError, match=r"side\.tir:15: TYRESIDE = 'FRONT'; expected one "
                                             r"of 'LEFT', 'RIGHT', 'SYMMETRIC'"):
        tyre.load(_with_tyreside("'FRONT'", tmp_path))


def test_mfeval_evaluates_the_file_as_written_and_a_mounted_tyre_mirrored(right, left_mounted):
    inputs = np.array([[4000.0, -0.05, 0.05, 0.02, 0.0, 20.0],
                       [5000.0, 0.02, -0.1, -0.01, 0.0, 20.0]])
    flipped = inputs.copy()
    flipped[:, 2:4] *= -1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        as_file = tyre.mfeval.evaluate_columns(RIGHT, flipped)
        mounted = tyre.mfeval.evaluate_columns(left_mounted, inputs)
        by_object = tyre.mfeval.evaluate_columns(right, flipped)
    for name in ("Fy", "Mx", "Mz", "Mzr", "alpha", "gamma"):
        np.testing.assert_allclose(mounted[name], -as_file[name], rtol=1e-13, err_msg=name)
    for name in ("Fx", "My", "Re", "Rl", "Kya", "Kxk", "t", "muy"):
        np.testing.assert_allclose(mounted[name], as_file[name], rtol=1e-13, err_msg=name)
    np.testing.assert_array_equal(by_object["Fy"], as_file["Fy"])
    # project call, ISO-W through MFeval: Fy of the mounted tyre's forces(kappa, -alpha_W, ...)
    fy = left_mounted.forces(inputs[:, 1], -inputs[:, 2], inputs[:, 0], -inputs[:, 3])[1]
    np.testing.assert_allclose(mounted["Fy"], fy, rtol=1e-13)
