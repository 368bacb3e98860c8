"""Exact steady-state sensitivities (CasADi, implicit function theorem) against central differences
of sweep results, and the steady-state metrics against the linear single-track's closed forms."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

vehicle = pytest.importorskip("vehicle")

from scenarios.studies import linear_analysis
from scenarios.studies import sensitivity
from scenarios.studies import sweep  # noqa: E402
from scenarios.errors import ScenarioError  # noqa: E402

G0 = 9.80665
H = 1e-3                     # relative step of the central differences
QUANTITIES = ("front.cornering_stiffness", "rear.cornering_stiffness", "front.peak")


def test_linear_single_track_metrics_equal_the_closed_forms():
    # without drag and rolling resistance the steady state needs (almost) no drive force, and
    # r/delta = (V/L)/(1 + K V^2/L) holds to O(delta^2) with K the closed form of the linear
    # single-track with the car's chassis (vehicle.understeer_budget); on the rigid chassis
    # without static camber K = m/L (b/C_f - a/C_r)
    shipped = vehicle.load("midsize_sedan").replace(drag_area_m2=0.0,
                                                    rolling_resistance_coefficient=0.0)
    flat = shipped.rigid().replace(static_camber_front_rad=0.0, static_camber_rear_rad=0.0)
    cf, cr = linear_analysis.axle_cornering_stiffness(flat)
    L, a = flat.wheelbase_m, flat.cg_to_front_axle_m
    # (the closed form's tyre stiffnesses are central differences: agreement to ~2e-6)
    assert linear_analysis.closed_form_understeer_gradient(flat) == pytest.approx(
        flat.mass_kg / L * ((L - a) / cf - a / cr), rel=1e-5)
    for p in (shipped, flat):
        linear_single_track_metrics_equal_the_closed_forms(p)


def linear_single_track_metrics_equal_the_closed_forms(p):
    speed = 25.0
    result = sensitivity.sensitivities(p, "single_track_linear", (), speed_m_s=speed,
                                       reference_lateral_acceleration_m_s2=0.2)
    L = p.wheelbase_m
    K = linear_analysis.closed_form_understeer_gradient(p)
    assert result.metrics["understeer_gradient_deg_per_g"] == pytest.approx(
        math.degrees(K) * G0, rel=2e-4)
    assert result.metrics["yaw_rate_gain_1_per_s"] == pytest.approx(
        (speed / L) / (1 + K * speed ** 2 / L), rel=2e-4)
    assert result.metrics["characteristic_speed_m_s"] == pytest.approx(math.sqrt(L / K), rel=2e-4)
    assert math.isnan(result.metrics["max_lateral_acceleration_m_s2"])  # linear: no limit


@pytest.fixture(scope="module")
def rear_drive_spec(tmp_path_factory):
    """A rear-wheel-drive copy of the shipped sedan: its steady-state branch ends in a smooth
    fold (a front-drive car's ends where the front tyres' drive-force command saturates)."""
    folder = tmp_path_factory.mktemp("sensitivity")
    source = Path(vehicle.__file__).parent / "data" / "midsize_sedan.toml"
    text = source.read_text().replace('drive_layout = "front"', 'drive_layout = "rear"')
    assert 'drive_layout = "rear"' in text
    (folder / "rear_drive.toml").write_text(text)
    return folder


def assert_derivatives_are_central_differences(exact, columns, quantities):
    """Each exact derivative equals the central difference (step H) of the sweep's table, and
    the point itself (every factor 1) is a row of the table."""
    for j, quantity in enumerate(quantities):
        others = np.all([columns[q] == 1.0 for q in quantities if q != quantity], axis=0)
        up = others & (columns[quantity] == 1.0 + H)
        down = others & (columns[quantity] == 1.0 - H)
        for metric in sensitivity.METRIC_NAMES:
            difference = (columns[metric][up][0] - columns[metric][down][0]) / (2 * H)
            derivative = exact.derivatives[metric][j]
            scale = max(abs(derivative), 1e-3 * abs(exact.metrics[metric]))
            assert abs(derivative - difference) < 1e-3 * scale + 1e-7, (quantity, metric,
                                                                        derivative, difference)
    centre = np.all([columns[q] == 1.0 for q in quantities], axis=0)
    for metric in sensitivity.METRIC_NAMES:
        assert columns[metric][centre][0] == pytest.approx(exact.metrics[metric], rel=1e-9)


def test_exact_sensitivities_match_central_differences_of_a_sweep(rear_drive_spec):
    folder = rear_drive_spec
    spec = {"sweep": {"name": "fd", "scenario": "steady_state", "model": "single_track",
                      "vehicle": "rear_drive.toml", "chunk_size": 64},
            "settings": {"speed_m_s": 22.0, "reference_lateral_acceleration_m_s2": 1.0},
            "parameter": [{"name": q, "values": [1.0 - H, 1.0, 1.0 + H]} for q in QUANTITIES]}
    table = sweep.run(sweep.parse_spec(spec, "fd.toml", folder), folder / "out", workers=1,
                      progress=False)
    assert not table.failed().any(), table.columns["reason"]
    p = vehicle.load(folder / "rear_drive.toml")
    exact = sensitivity.sensitivities(p, "single_track", QUANTITIES, speed_m_s=22.0,
                                      reference_lateral_acceleration_m_s2=1.0)
    assert_derivatives_are_central_differences(exact, table.columns, QUANTITIES)
    # normalised sensitivity = d ln metric / d ln factor
    np.testing.assert_allclose(exact.normalised["understeer_gradient_deg_per_g"],
                               exact.derivatives["understeer_gradient_deg_per_g"]
                               / exact.metrics["understeer_gradient_deg_per_g"])
    # physics signs: a stiffer front tyre lowers understeer, a stiffer rear raises it
    assert exact.derivatives["understeer_gradient_deg_per_g"][0] < 0 < \
        exact.derivatives["understeer_gradient_deg_per_g"][1]


TIR = "MagicFormula61_Parameters"


def test_exact_sensitivities_of_an_mf6_tyre_match_central_differences_of_a_sweep(tmp_path):
    # the same implicit-function derivatives on a .tir (MF 6.1) tyre: its variant() scales the
    # file's lambdas (cornering_stiffness -> LKY, rear.peak -> LMUX and LMUY) with CasADi symbols
    quantities = ("front.cornering_stiffness", "rear.peak")
    spec = {"sweep": {"name": "fd_mf6", "scenario": "steady_state", "model": "single_track",
                      "front_tyre": TIR, "rear_tyre": TIR, "chunk_size": 64},
            "settings": {"speed_m_s": 22.0, "reference_lateral_acceleration_m_s2": 1.0},
            "parameter": [{"name": q, "values": [1.0 - H, 1.0, 1.0 + H]} for q in quantities]}
    table = sweep.run(spec, tmp_path, workers=1, progress=False)
    assert not table.failed().any(), table.columns["reason"]
    p = vehicle.load("midsize_sedan").with_tyres(front=TIR, rear=TIR)
    assert type(p.tyre_front).__name__ == "MF6Tyre"
    exact = sensitivity.sensitivities(p, "single_track", quantities, speed_m_s=22.0,
                                      reference_lateral_acceleration_m_s2=1.0)
    for metric in sensitivity.METRIC_NAMES:
        assert np.all(np.isfinite(exact.derivatives[metric])), metric
    assert_derivatives_are_central_differences(exact, table.columns, quantities)
    # a stiffer front tyre lowers understeer, more rear grip raises the limit
    assert exact.derivatives["understeer_gradient_deg_per_g"][0] < 0
    assert exact.derivatives["max_lateral_acceleration_m_s2"][1] > 0


def test_a_quantity_the_tyre_lacks_is_one_line_at_parse_time():
    # the 1987 tyre's "shape" has no MF 6 counterpart of that name: the spec is refused
    spec = {"sweep": {"name": "bad", "scenario": "steady_state", "front_tyre": TIR,
                      "rear_tyre": TIR},
            "parameter": [{"name": "front.shape", "values": [1.0]}]}
    with pytest.raises(ScenarioError) as info:
        sweep.parse_spec(spec, "bad.toml")
    message = str(info.value)
    assert "\n" not in message and message.startswith("bad.toml")
    assert "parameter[0].name" in message and "'shape'" in message and "LKY" in message
