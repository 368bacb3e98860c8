"""tyre.plots: the curves in the CSV columns are the model's, axes are labelled with units."""

import numpy as np
import pytest

from tyre import plots
from tyre.coefficients import DEG


@pytest.fixture(scope="module")
def figures(paper_tyre):
    out = {
        "pure_slip": plots.pure_slip(paper_tyre),
        "slope_and_trail": plots.slope_and_trail(paper_tyre),
        "normalized_basic_curves": plots.normalized_basic_curves(paper_tyre),
        "combined_slip": plots.combined_slip(paper_tyre,
                                             compare_with=paper_tyre.with_combination("ellipse")),
    }
    yield out
    import matplotlib.pyplot as plt
    for fig, _, _ in out.values():
        plt.close(fig)


def test_columns_are_one_length_and_named_with_units(figures):
    units = ("_deg", "_percent", "_n", "_n_m", "_m", "_per_deg", "normalized_slip")
    for name, (fig, columns, metrics) in figures.items():
        assert len({len(v) for v in columns.values()}) == 1, name
        assert all(v.ndim == 1 for v in columns.values())
        for key in columns:
            assert any(u in key for u in units), key
        assert all(np.isfinite(v) for v in metrics.values())
        for ax in fig.axes:
            if ax.axison:
                assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel(), (name, ax.get_title())
                assert ax.get_title()


def test_columns_hold_the_model(figures, paper_tyre):
    _, columns, metrics = figures["pure_slip"]
    alpha = columns["slip_angle_deg"] * DEG
    np.testing.assert_allclose(columns["side_force_n_fz4000n"], paper_tyre.fy0(alpha, 4000.0))
    assert metrics["cornering_stiffness_n_per_deg_fz4000n"] == pytest.approx(
        paper_tyre.cornering_stiffness(4000.0) * DEG)
    _, columns, _ = figures["combined_slip"]
    kappa = columns["slip_ratio_percent"] / 100
    fx, fy, mz = paper_tyre.forces(kappa, 5 * DEG, 4000.0)
    np.testing.assert_allclose(columns["side_force_alpha_5deg_mf87_n"], fy)
    fx, fy, mz = paper_tyre.with_combination("ellipse").forces(kappa, 5 * DEG, 4000.0)
    np.testing.assert_allclose(columns["side_force_alpha_5deg_ellipse_n"], fy)
    _, columns, _ = figures["slope_and_trail"]
    alpha = columns["slip_angle_deg"] * DEG
    np.testing.assert_allclose(columns["pneumatic_trail_m_fz6000n"],
                               paper_tyre.pneumatic_trail(alpha, 6000.0))


class _ForcesOnly:
    """The paper tyre seen only through the generic Tyre interface (no 1987 coefficients)."""

    def __init__(self, tyre):
        self._tyre = tyre
        self.name = "forces only"

    def fx0(self, kappa, fz):
        return self._tyre.fx0(kappa, fz)

    def fy0(self, alpha, fz, gamma=0.0):
        return self._tyre.fy0(alpha, fz, gamma)

    def mz0(self, alpha, fz, gamma=0.0):
        return self._tyre.mz0(alpha, fz, gamma)

    def forces(self, kappa, alpha, fz, gamma=0.0):
        return self._tyre.forces(kappa, alpha, fz, gamma)

    def cornering_stiffness(self, fz, gamma=0.0):
        return self._tyre.cornering_stiffness(fz, gamma)

    def longitudinal_stiffness(self, fz):
        return self._tyre.longitudinal_stiffness(fz)


def test_numeric_path_for_any_tyre_matches_the_1987_closed_forms(paper_tyre):
    """The numerical typifying quantities, slope and trail (used for .tir tyres) against the
    closed forms of tyre.derived on the same curves."""
    generic = _ForcesOnly(paper_tyre)
    fig, _, numeric = plots.pure_slip(generic, loads_n=(4000.0,))
    _, _, closed = plots.pure_slip(paper_tyre, loads_n=(4000.0,))
    for key, value in closed.items():
        tolerance = 0.02 if "slip_" in key and "peak" in key else 1e-3
        assert numeric[key] == pytest.approx(value, rel=tolerance, abs=1e-6), key
    fig2, c_num, _ = plots.slope_and_trail(generic, loads_n=(4000.0,))
    fig3, c_closed, _ = plots.slope_and_trail(paper_tyre, loads_n=(4000.0,))
    np.testing.assert_allclose(c_num["cornering_slope_n_per_deg_fz4000n"],
                               c_closed["cornering_slope_n_per_deg_fz4000n"], rtol=1e-5, atol=1e-3)
    np.testing.assert_allclose(c_num["pneumatic_trail_m_fz4000n"],
                               c_closed["pneumatic_trail_m_fz4000n"], rtol=1e-4, atol=1e-6)
    import matplotlib.pyplot as plt
    for f in (fig, fig2, fig3):
        plt.close(f)


def test_combined_slip_metric_names_have_no_spaces_and_end_in_a_unit(figures):
    _, columns, metrics = figures["combined_slip"]
    for key in list(metrics) + list(columns):
        assert " " not in key and key == key.lower(), key
        assert key.endswith(("_n", "_n_m", "_percent")), key


def test_basic_curves_panels_have_legends(figures):
    fig, _, _ = figures["normalized_basic_curves"]
    assert all(ax.get_legend() is not None for ax in fig.axes)
