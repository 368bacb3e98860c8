"""Bad input and bad files raise TyreError naming the value or key; files round-trip."""

import math
import tomllib

import numpy as np
import pytest

import tyre
from tyre import coefficients
from tyre.coefficients import DEG

PAPER_FILE = tyre.DATA / "bakker1987.toml"


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nan_and_inf_inputs_raise(paper_tyre, bad):
    with pytest.raises(tyre.TyreError, match="slip ratio kappa"):
        paper_tyre.forces(bad, 0.0, 4000.0)
    with pytest.raises(tyre.TyreError, match="slip angle alpha"):
        paper_tyre.fy0(np.array([0.0, bad]), 4000.0)
    with pytest.raises(tyre.TyreError, match="wheel load fz.*N"):
        paper_tyre.mz0(0.0, bad)
    with pytest.raises(tyre.TyreError, match="camber gamma"):
        paper_tyre.forces(0.0, 0.0, 4000.0, np.array([bad]))
    with pytest.raises(tyre.TyreError, match="wheel load"):
        paper_tyre.cornering_stiffness(bad)


def test_out_of_range_inputs_raise(paper_tyre):
    with pytest.raises(tyre.TyreError, match=r"kappa = -1\.5.*\[-1, inf\]"):
        paper_tyre.fx0(-1.5, 4000.0)
    with pytest.raises(tyre.TyreError, match="alpha.*rad"):
        paper_tyre.fy0(2.0, 4000.0)
    with pytest.raises(tyre.TyreError, match="fz.*12000"):
        paper_tyre.forces(0.0, 0.0, 20000.0)
    with pytest.raises(tyre.TyreError, match="camber"):
        paper_tyre.fy0(0.0, 4000.0, 20 * DEG)
    with pytest.raises(tyre.TyreError, match="dtype"):
        paper_tyre.fy0(np.array(["a"]), 4000.0)


def test_derived_quantities_need_a_wheel_on_the_ground(paper_tyre, tmp_path):
    for method in (paper_tyre.cornering_stiffness, paper_tyre.side_friction_coefficient,
                   paper_tyre.peak_slip_ratio):
        with pytest.raises(tyre.TyreError, match=r"wheel load fz = 0.0 N.*\[1, 12000\] N"):
            method(0.0)
    with pytest.raises(tyre.TyreError, match="wheel load fz"):
        paper_tyre.pneumatic_trail(0.1, np.array([4000.0, -10.0]))
    with pytest.raises(tyre.TyreError, match="batch of tyres"):
        paper_tyre.variant(peak=np.array([1.0, 0.9])).save(tmp_path / "batch.toml")


def _paper_dict():
    with open(PAPER_FILE, "rb") as handle:
        return tomllib.load(handle)


def _write(tmp_path, data):
    return coefficients.from_dict(data, str(tmp_path / "bad.toml"))


def test_missing_key(tmp_path):
    data = _paper_dict()
    del data["side_force"]["a3"]
    with pytest.raises(tyre.TyreError, match=r"bad\.toml.*\[side_force\] is missing a3"):
        _write(tmp_path, data)
    data = _paper_dict()
    del data["brake_force"]
    with pytest.raises(tyre.TyreError, match=r"missing table \[brake_force\]"):
        _write(tmp_path, data)


def test_unknown_key(tmp_path):
    data = _paper_dict()
    data["side_force"]["a14"] = 1.0
    with pytest.raises(tyre.TyreError, match="unknown key 'a14'"):
        _write(tmp_path, data)
    data = _paper_dict()
    data["brake_force"]["a11"] = 1.0      # no camber terms for the brake force
    with pytest.raises(tyre.TyreError, match=r"\[brake_force\] has unknown key 'a11'"):
        _write(tmp_path, data)
    data = _paper_dict()
    data["wheel"] = {}
    with pytest.raises(tyre.TyreError, match="unknown key 'wheel'"):
        _write(tmp_path, data)


def test_bad_unit(tmp_path):
    data = _paper_dict()
    data["units"]["slip_angle"] = "grad"
    with pytest.raises(tyre.TyreError, match="slip_angle = 'grad' is not known"):
        _write(tmp_path, data)


@pytest.mark.parametrize("value", ["1011", True, math.nan, [1.0]])
def test_non_number(tmp_path, value):
    data = _paper_dict()
    data["side_force"]["a2"] = value
    with pytest.raises(tyre.TyreError, match=r"\[side_force\] a2 = .* is not a finite number"):
        _write(tmp_path, data)


def test_invalid_toml_and_missing_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("template = \n")
    with pytest.raises(tyre.TyreError, match="broken.toml: not valid TOML"):
        tyre.load(path)
    with pytest.raises(tyre.TyreError, match="no such coefficient file"):
        tyre.load(tmp_path / "absent.toml")
    with pytest.raises(tyre.TyreError, match="neither a shipped tyre"):
        tyre.load("no_such_tyre")


def test_coefficients_that_break_the_formula_are_rejected(tmp_path):
    data = _paper_dict()
    data["side_force"]["a8"] = 1.5     # E > 1 everywhere
    with pytest.raises(tyre.TyreError, match=r"\[side_force\] gives .*E = "):
        _write(tmp_path, data)


@pytest.mark.parametrize("units", [None, coefficients.SI_UNITS])
def test_round_trip(paper_tyre, tmp_path, units):
    path = paper_tyre.save(tmp_path / "copy.toml", units)
    again = tyre.load(path)
    for kind in ("side_force", "aligning_torque", "brake_force"):
        a, b = getattr(paper_tyre.coefficients, kind), getattr(again.coefficients, kind)
        for field in ("C", "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8",
                      "a9", "a10", "a11", "a12", "a13"):
            assert getattr(b, field) == pytest.approx(getattr(a, field), rel=1e-14, abs=1e-300)
        assert a.stiffness_law == b.stiffness_law
    for name in ("longitudinal_force_sensitivity_per_n", "lateral_carcass_stiffness_n_per_m",
                 "longitudinal_carcass_stiffness_n_per_m", "direction_factor_centre",
                 "direction_factor_exponent"):
        assert getattr(again.coefficients.combined, name) == pytest.approx(
            getattr(paper_tyre.coefficients.combined, name), rel=1e-14)
    assert again.load_range_n == pytest.approx(paper_tyre.load_range_n, rel=1e-14)
    x = (-0.07, 0.06, 5000.0, 2 * DEG)
    assert again.forces(*x) == pytest.approx(paper_tyre.forces(*x), rel=1e-13)


def test_per_load_file_errors(tmp_path):
    with open(tyre.DATA / "bakker1987_table1.toml", "rb") as handle:
        good = tomllib.load(handle)
    from tyre import per_load

    data = {**good, "side_force": [dict(good["side_force"][0])]}
    del data["side_force"][0]["Sh"]
    with pytest.raises(tyre.TyreError, match=r"\[\[side_force\]\] #1 is missing Sh"):
        per_load.from_dict(data, "t1.toml")
    data = {**good, "brake_force": [dict(good["brake_force"][0], F=1.0)]}
    with pytest.raises(tyre.TyreError, match="unknown key 'F'"):
        per_load.from_dict(data, "t1.toml")
    data = {**good, "units": dict(good["units"], load="lbf")}
    with pytest.raises(tyre.TyreError, match="load = 'lbf' is not known"):
        per_load.from_dict(data, "t1.toml")
    data = {**good, "aligning_torque": [dict(good["aligning_torque"][0], D="big")]}
    with pytest.raises(tyre.TyreError, match="D = 'big' is not a finite number"):
        per_load.from_dict(data, "t1.toml")
