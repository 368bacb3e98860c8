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
    np.testing.assert_allclose(columns["side_force_n_alpha5deg_mf87"], fy)
    fx, fy, mz = paper_tyre.with_combination("ellipse").forces(kappa, 5 * DEG, 4000.0)
    np.testing.assert_allclose(columns["side_force_n_alpha5deg_ellipse"], fy)
    _, columns, _ = figures["slope_and_trail"]
    alpha = columns["slip_angle_deg"] * DEG
    np.testing.assert_allclose(columns["pneumatic_trail_m_fz6000n"],
                               paper_tyre.pneumatic_trail(alpha, 6000.0))
