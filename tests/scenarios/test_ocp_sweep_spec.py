"""``scenario = "vd_ocp_1"`` in a sweep spec (scenarios.studies.sweep, issue 17 item 4): the sweep
engine solves VD-OCP-1 with the spec's parameters as the NLP parameters of one condensed NLP
(scenarios.ocp.studies.sweep_cases). Checked against H2's scenarios.ocp.studies.sweep and
against independent cold solves of NLPs built with the values as plain numbers."""

from __future__ import annotations

import numpy as np
import pytest

from scenarios import ocp
from scenarios.errors import ScenarioError
from scenarios.ocp import studies, vd_ocp_1
from scenarios.studies import sweep

N = 30
VALUES = [0.9, 1.0, 1.1]


def spec_dict(parameter="friction_coefficient", values=VALUES, settings=None, **extra):
    return {"sweep": {"name": "ocp_test", "scenario": "vd_ocp_1", "chunk_size": 2, **extra},
            "settings": {"N": N, **(settings or {})},
            "parameter": [{"name": parameter, "values": list(values)}]}


@pytest.fixture(scope="module")
def cold_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("ocp_sweep")
    return sweep.run(spec_dict(), out, workers=1, progress=False), out


def test_a_three_value_sweep_equals_the_ocp_sweep_and_cold_solves(cold_table):
    table, out = cold_table
    columns = table.columns
    assert list(columns["status"]) == ["ok"] * 3
    np.testing.assert_array_equal(columns["friction_coefficient"], VALUES)
    rows = studies.sweep("friction_coefficient", VALUES, N, "cold")
    ocp_sweep = np.array([r["manoeuvre_time_s"] for r in rows])
    np.testing.assert_allclose(columns["manoeuvre_time_s"], ocp_sweep, rtol=0, atol=1e-6)
    for value, t in zip(VALUES, columns["manoeuvre_time_s"]):
        cold = ocp.solve(vd_ocp_1.problem(vd_ocp_1.Parameters(friction_coefficient=value), N,
                                          ocp.Transcription(condensed=True)))
        assert cold.success
        assert abs(t - cold.manoeuvre_time_s) < 1e-6
    assert np.all(columns["neighbour_start"] == 0.0)
    assert (out / "chunks" / "chunk_00000.npz").exists() and (out / "chunks" / "chunk_00001.npz").exists()
    assert (out / "table.csv").exists()


def test_neighbour_starts_warm_start_within_a_chunk(tmp_path):
    table = sweep.run(spec_dict(settings={"start": "neighbour"}, chunk_size=3), tmp_path,
                      workers=1, progress=False)
    columns = table.columns
    assert list(columns["status"]) == ["ok"] * 3
    assert list(columns["neighbour_start"]) == [0.0, 1.0, 1.0]   # the first case of the chunk cold
    assert np.all(np.isfinite(columns["manoeuvre_time_s"]))
    # T decreases with grip (the local minima are a few 1e-3 s apart, far less than this)
    assert np.all(np.diff(columns["manoeuvre_time_s"]) < -0.05)


def test_a_bad_parameter_name_is_one_line_naming_it_and_the_valid_ones():
    with pytest.raises(ScenarioError) as error:
        sweep.parse_spec(spec_dict(parameter="front.cornering_stiffness"))
    message = str(error.value)
    assert "\n" not in message
    assert "'front.cornering_stiffness'" in message
    for name in studies.SWEPT:
        assert name in message


@pytest.mark.parametrize("data, words", [
    (spec_dict(settings={"N": 31}), ["settings.N", "31"]),
    (spec_dict(settings={"start": "warm"}), ["settings.start", "warm"]),
    (spec_dict(settings={"speed_m_s": 3.0}), ["settings.speed_m_s", "N", "start"]),
    (spec_dict(vehicle="midsize_sedan"), ["sweep.vehicle", "vd_ocp_1"]),
])
def test_bad_settings_and_keys_are_one_line_errors(data, words):
    with pytest.raises(ScenarioError) as error:
        sweep.parse_spec(data)
    message = str(error.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_a_value_out_of_the_parameter_range_is_a_failed_case(tmp_path):
    table = sweep.run(spec_dict(values=[1.0, -1.0], chunk_size=1), tmp_path, workers=1,
                      progress=False)
    assert list(table.columns["status"]) == ["ok", "failed"]
    assert "friction_coefficient" in table.columns["reason"][1]


def test_a_solve_that_does_not_succeed_is_a_failed_case_with_its_status(tmp_path, monkeypatch):
    import dataclasses

    solve = ocp.solve

    def failing(built, options=ocp.SolverOptions(), parameters=None, start=None):
        result = solve(built, options, parameters, start)
        if parameters and parameters.get("friction_coefficient") == 1.1:
            return dataclasses.replace(result, success=False, status="Maximum_Iterations_Exceeded")
        return result

    monkeypatch.setattr(studies.ocp, "solve", failing)
    table = sweep.run(spec_dict(values=[1.0, 1.1], chunk_size=2), tmp_path, workers=1,
                      progress=False)
    assert list(table.columns["status"]) == ["ok", "failed"]
    assert "Maximum_Iterations_Exceeded" in table.columns["reason"][1]
    assert np.isnan(table.columns["manoeuvre_time_s"][1])


def test_a_grid_over_two_nlp_parameters_equals_cold_solves(tmp_path):
    data = spec_dict(values=[0.9, 1.1])
    data["parameter"].append({"name": "stiffness_factor", "values": [8.0, 12.0]})
    table = sweep.run(data, tmp_path, workers=1, progress=False)
    columns = table.columns
    assert list(columns["status"]) == ["ok"] * 4
    for mu, b, t in zip(columns["friction_coefficient"], columns["stiffness_factor"],
                        columns["manoeuvre_time_s"]):
        p = vd_ocp_1.Parameters(friction_coefficient=float(mu), stiffness_factor=float(b))
        cold = ocp.solve(vd_ocp_1.problem(p, N, ocp.Transcription(condensed=True)))
        assert abs(t - cold.manoeuvre_time_s) < 1e-6
