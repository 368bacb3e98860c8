"""The shipped sets against the paper: Table 2 (load laws) vs Table 1 (per-load fits), eq. (3)."""

import math

import numpy as np
import pytest

import tyre
from tyre import derived, mf87
from tyre.coefficients import DEG
from tyre.magic_formula import curve, peak_argument, slope

LOADS_N = (2000.0, 4000.0, 6000.0, 8000.0)  # the paper's test loads

# Table 1 of the paper, typed in here independently of the shipped file: (load kN) -> (D, BCD)
TABLE1 = {
    "side_force": {2: (1936, 780.6), 4: (3650, 1038), 6: (5237, 1091), 8: (6677, 1017)},
    "aligning_torque": {2: (-15.53, -9.820), 4: (-48.56, -30.45), 6: (-112.5, -45.39),
                        8: (-191.3, -58.55)},
    "brake_force": {2: (2193, 605.0), 4: (4236, 1224), 6: (6090, 2136), 8: (7711, 2937)},
}
# SI per unit of the paper's slip: N/deg -> N/rad, N/% -> N/1
SLIP_UNIT = {"side_force": DEG, "aligning_torque": DEG, "brake_force": 0.01}


def _table2_relative_errors(c):
    errors = {"D": {}, "BCD": {}}
    for kind, rows in TABLE1.items():
        for load, (d1, bcd1) in rows.items():
            B, C, D, E, _, _ = mf87.load_laws(getattr(c, kind), load * 1000.0)
            errors["D"][kind, load] = abs(D / d1 - 1.0)
            errors["BCD"][kind, load] = abs(B * C * D * SLIP_UNIT[kind] / bcd1 - 1.0)
    return errors


def test_table2_reproduces_table1_peaks_and_stiffnesses(c):
    """Table 2's load laws at 2, 4, 6, 8 kN against Table 1's D and BCD.

    Measured: D within 8.40 % (worst: Mz at 4 kN, -52.64 vs -48.56 N m; all others within 1.2 %),
    BCD within 13.96 % (worst: Mz at 4 kN, -26.20 vs -30.45 N m/deg). Fy at 2 kN: 708.8 N/deg vs
    the printed 780.6, a 9.2 % gap that is a misprint of 708.6 = B*C*D (see the next test).
    The paper says the load laws came "without much loss in accuracy"; the tolerances are just
    above the measured worst cases.
    """
    errors = _table2_relative_errors(c)
    worst_d = max(errors["D"].values())
    worst_bcd = max(errors["BCD"].values())
    print(f"Table 2 vs Table 1: D within {100 * worst_d:.2f} %, BCD within {100 * worst_bcd:.2f} %")
    assert worst_d < 0.085
    assert worst_bcd < 0.140
    # most rows agree far better than the worst one
    assert sorted(errors["D"].values())[-2] < 0.012
    assert errors["BCD"]["side_force", 4] < 0.011 and errors["BCD"]["side_force", 8] < 0.012


def test_table1_file_matches_the_paper_and_bcd_column():
    """The shipped Table 1 file: D and BCD as printed; B*C*D = BCD to print precision except the
    side force at 2 kN, where the print has 780.6 for 0.244*1.50*1936 = 708.6."""
    fits = tyre.per_load_fits("bakker1987_table1")
    for kind, rows in TABLE1.items():
        assert fits.loads_n(kind) == tuple(1000.0 * k for k in rows)
        for load, (d1, bcd1) in rows.items():
            fit = fits.get(kind, load * 1000.0)
            assert fit.D == pytest.approx(d1, rel=1e-12)
            assert fit.stiffness_printed * SLIP_UNIT[kind] == pytest.approx(bcd1, rel=1e-12)
            if (kind, load) == ("side_force", 2):
                assert fit.stiffness * DEG == pytest.approx(708.6, rel=2e-4)
            else:
                assert fit.stiffness == pytest.approx(fit.stiffness_printed, rel=2e-3)


def test_table1_evaluation_in_si_equals_the_formula_in_degrees():
    fits = tyre.per_load_fits("bakker1987_table1")
    # Fy at 4 kN, alpha = 5 deg, evaluated by hand in the paper's units
    B, C, D, E, Sh, Sv = 0.239, 1.19, 3650.0, -0.678, -0.049, -156.0
    x = 5.0 + Sh
    phi = (1 - E) * x + (E / B) * math.atan(B * x)
    expected = D * math.sin(C * math.atan(B * phi)) + Sv
    assert fits.evaluate("side_force", 4000.0, 5.0 * DEG) == pytest.approx(expected, rel=1e-12)
    # Fx at 6 kN, kappa = -10 %
    B, C, D, E, Sv = 0.210, 1.67, 6090.0, 0.686, 80.1
    phi = (1 - E) * -10.0 + (E / B) * math.atan(B * -10.0)
    expected = D * math.sin(C * math.atan(B * phi)) + Sv
    assert fits.evaluate("brake_force", 6000.0, -0.10) == pytest.approx(expected, rel=1e-12)
    # arrays broadcast
    values = fits.evaluate("aligning_torque", 8000.0, np.array([0.0, 0.05]))
    assert values.shape == (2,)


def test_table1_unknown_load_or_characteristic_raises():
    fits = tyre.per_load_fits("bakker1987_table1")
    with pytest.raises(tyre.TyreError, match="5000.0 N.*2000.0"):
        fits.evaluate("side_force", 5000.0, 0.01)
    with pytest.raises(tyre.TyreError, match="camber_force"):
        fits.get("camber_force", 2000.0)
    with pytest.raises(tyre.TyreError, match="no_such_table"):
        tyre.per_load_fits("no_such_table")


@pytest.mark.parametrize("C", [1.3, 1.65, 2.4])
def test_eq3_asymptote(C):
    """eq. (3): for large X, Y -> D sin(pi C / 2) (E = 0)."""
    B, D = 0.2, 1000.0
    assert curve(1e12, B, C, D, 0.0) == pytest.approx(D * math.sin(0.5 * math.pi * C), rel=1e-9)
    assert curve(1e12, B, C, D, -1.5) == pytest.approx(D * math.sin(0.5 * math.pi * C), rel=1e-9)


@pytest.mark.parametrize("fz", LOADS_N)
@pytest.mark.parametrize("kind", ["side_force", "aligning_torque", "brake_force"])
def test_bcd_is_the_slope_at_the_origin_and_d_the_peak(c, kind, fz):
    B, C, D, E, _, _ = mf87.load_laws(getattr(c, kind), fz)
    h = 1e-7
    central = (curve(h, B, C, D, E) - curve(-h, B, C, D, E)) / (2 * h)
    assert central == pytest.approx(B * C * D, rel=1e-8)
    assert slope(0.0, B, C, D, E) == pytest.approx(B * C * D, rel=1e-14)
    x = np.linspace(0.0, 40.0 / B, 400_001)
    y = curve(x, B, C, D, E)
    extreme = y.max() if D > 0 else y.min()
    assert extreme == pytest.approx(D, rel=1e-7)  # grid spacing 1e-4/B


@pytest.mark.parametrize("C", [1.05, 1.3, 1.65, 1.9, 2.4])
@pytest.mark.parametrize("E", [-8.0, -3.0, -1.0, 0.0, 0.5, 0.9])
def test_peak_argument_against_brute_force(C, E):
    u = np.linspace(0.0, 500.0, 5_000_001)
    y = np.sin(C * np.arctan((1 - E) * u + E * np.arctan(u)))
    brute = u[np.argmax(y)]
    assert peak_argument(C, E) == pytest.approx(brute, abs=2 * (u[1] - u[0]))
    # and exactly where C arctan(B phi) = pi/2
    p = peak_argument(C, E)
    assert C * math.atan((1 - E) * p + E * math.atan(p)) == pytest.approx(0.5 * math.pi, abs=1e-13)


def test_derived_peaks_against_brute_force(c):
    for fz in LOADS_N:
        alpha = np.linspace(0.0, 0.5, 500_001)
        fy = mf87.fy0(c, alpha, fz)
        assert derived.peak_slip_angle(c, fz) == pytest.approx(alpha[np.argmax(fy)], abs=2e-6)
        assert derived.peak_side_force(c, fz) == pytest.approx(fy.max(), rel=1e-10)
        kappa = np.linspace(-0.5, 0.0, 500_001)
        fx = mf87.fx0(c, kappa, fz)
        assert derived.peak_slip_ratio(c, fz) == pytest.approx(kappa[np.argmin(fx)], abs=2e-6)
        assert derived.peak_longitudinal_force(c, fz) == pytest.approx(-fx.min(), rel=1e-10)
        mz = mf87.mz0(c, alpha, fz)
        assert derived.peak_aligning_torque(c, fz) == pytest.approx(mz.min(), rel=1e-10)
        assert derived.peak_aligning_slip_angle(c, fz) == pytest.approx(alpha[np.argmin(mz)],
                                                                         abs=2e-6)
        assert derived.side_friction_coefficient(c, fz) * fz == pytest.approx(fy.max(), rel=1e-10)
