"""A hypothetical tyre stays a tyre (issue 16): tyre.Tyre.variant refuses factors that break
the 1987 laws somewhere in the load and camber range (bakker1987@peak=10 put the peak slips of
eq. (19) beyond lock and 90 deg, and the combined laws returned Mz ~ 1e302 N m), naming the
factor and its valid range; every factor the validation layer lets through gives finite forces
bounded by the peaks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import tyre
from tyre import typifying
from tyre.coefficients import load_laws
from tyre.magic_formula import curve

BASE = tyre.load("bakker1987")
KAPPA = np.concatenate([-np.geomspace(1.0, 1e-4, 13), [0.0], np.geomspace(1e-4, 1.0, 13)])
ALPHA = np.radians(np.concatenate([-np.geomspace(89.0, 1e-3, 13), [0.0],
                                   np.geomspace(1e-3, 89.0, 13)]))
LOADS = (0.5, 5.0, 300.0, 4000.0, 12000.0)
CAMBERS = (0.0, math.radians(10.0), -math.radians(10.0))


def numeric_peak_slips(c, fz, gamma):
    """(kappa_m, alpha_m [rad]) by a dense search for the largest |value| of the unshifted
    basic curves (eq. 5 with the laws at fz, gamma): independent of peak_argument."""
    Bx, Cx, Dx, Ex, _, _ = load_laws(c.brake_force, fz, 0.0)
    By, Cy, Dy, Ey, _, _ = load_laws(c.side_force, fz, gamma)
    kappa = np.linspace(1e-6, 3.0, 300001)           # beyond lock on purpose
    alpha = np.linspace(1e-6, 3.0, 300001)
    return (kappa[np.argmax(curve(kappa, Bx, Cx, Dx, Ex))],
            alpha[np.argmax(curve(alpha, By, Cy, Dy, Ey))])


def test_peak_10_is_refused_with_the_largest_factor_the_peak_slips_allow():
    with pytest.raises(tyre.TyreError) as error:
        BASE.variant(peak=10.0)
    text = str(error.value)
    assert "\n" not in text and "peak = 10.0" in text and "beyond wheel lock" in text
    bound = float(text.rpartition("expected peak in (0, ")[2].rstrip("]"))
    # B = BCD/(C D) falls as 1/peak, so the peak slips grow as the factor: the bound is the
    # smallest of 1/kappa_m and 90 deg/alpha_m over the loads and cambers (dense search)
    limits = []
    for fz in (1.0, 10.0, 100.0, 2000.0, 4000.0, 8000.0, 12000.0):
        for gamma in (0.0, math.radians(10.0)):
            kappa_m, alpha_m = numeric_peak_slips(BASE.coefficients, max(fz, 1.0), gamma)
            limits += [1.0 / kappa_m, 0.5 * math.pi / alpha_m]
    assert bound == pytest.approx(min(limits), rel=2e-3)
    assert 3.0 < bound < 5.0                         # mu up to about 3.9 for bakker1987
    below = BASE.variant(peak=0.999 * bound)
    fx, fy, mz = below.forces(*np.meshgrid(KAPPA, ALPHA), 4000.0)
    assert np.all(np.isfinite(mz)) and np.abs(mz).max() < 1e3
    with pytest.raises(tyre.TyreError, match="peak"):
        BASE.variant(peak=1.001 * bound)


def test_other_quantities_are_refused_at_their_physical_bounds():
    cases = {"shape": (2.0, "1 < C < 2"), "curvature": (5.0, "E < 1"),
             "load_sensitivity": (10.0, "D > 0"), "cornering_stiffness": (0.1, "90 deg")}
    for key, (value, why) in cases.items():
        with pytest.raises(tyre.TyreError) as error:
            BASE.variant(**{key: value})
        text = str(error.value)
        assert f"{key} = {value!r}" in text and why in text and f"expected {key} in" in text, text
    # shape: C = 1.3 C_factor must stay in (1, 2) and keep the side-force peak before 90 deg
    low, high = typifying._valid_range(BASE.coefficients, {"shape": 2.0}, "shape", 5000.0)
    assert high == pytest.approx(2.0 / BASE.coefficients.side_force.C, rel=1e-6)
    assert 1.0 / BASE.coefficients.side_force.C < low < 1.0


def test_a_batch_names_the_tyre_that_breaks_the_laws():
    with pytest.raises(tyre.TyreError, match=r"tyre 2 of the batch"):
        BASE.variant(peak=np.array([0.8, 1.2, 10.0]))
    batch = BASE.variant(peak=np.array([0.8, 1.2, 3.0]))
    assert batch.is_batch


def bounded(t, fz, gamma):
    """|Fx|, |Fy| <= the larger peak D (+ the camber force) and |Mz| <= its peak plus the
    zero-slip trail times the force plus the carcass term s Fx Fy, at load fz (the lifted-wheel
    scaling below 1 N); finite everywhere."""
    c = t.coefficients
    fz_eval, scale = max(fz, 1.0), min(fz, 1.0) / max(fz, 1.0) if fz < 1.0 else 1.0
    By, Cy, Dy, _, _, Svy = load_laws(c.side_force, fz_eval, gamma)
    Bx, Cx, Dx, _, _, _ = load_laws(c.brake_force, fz_eval, 0.0)
    Bm, Cm, Dm, _, _, Svm = load_laws(c.aligning_torque, fz_eval, gamma)
    force = max(Dx, Dy) + abs(Svy)
    trail = abs(Bm * Cm * Dm) / (By * Cy * Dy)
    moment = abs(Dm) + abs(Svm) + trail * force + abs(
        c.combined.carcass_compliance_difference_m_per_n) * force * force
    fx, fy, mz = t.forces(*np.meshgrid(KAPPA, ALPHA), fz, gamma)
    assert np.all(np.isfinite(fx)) and np.all(np.isfinite(fy)) and np.all(np.isfinite(mz))
    assert np.abs(fx).max() <= 1.05 * scale * force and np.abs(fy).max() <= 1.05 * scale * force
    assert np.abs(mz).max() <= 2.0 * scale * moment


QUANTITIES = (typifying.VARIANT_FACTORS + tuple(typifying.SHAPE_QUANTITIES)
              + ("side_force.a3", "side_force.a5", "side_force.a8", "side_force.a12",
                 "brake_force.a5", "brake_force.a8", "aligning_torque.a3", "aligning_torque.a8",
                 "aligning_torque.a9"))
# the validation layer lets through any finite factor > 0: sample six decades each way
FACTORS = st.floats(-3.0, 3.0).map(lambda e: 10.0 ** e)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.dictionaries(st.sampled_from(QUANTITIES), FACTORS, min_size=1, max_size=3))
def test_any_allowed_factor_is_refused_in_one_line_or_gives_bounded_forces(factors):
    try:
        varied = BASE.variant(**factors)
    except tyre.TyreError as error:
        text = str(error)
        assert "\n" not in text and "expected" in text, text
        assert all(key in text for key in factors), text
        return
    for fz in LOADS:
        for gamma in CAMBERS:
            bounded(varied, fz, gamma)
