"""Issue 14: every run states the model that made it -- document["model"] and a line at the foot of
the figure (the gallery's PNGs), naming the vehicle model, its chassis and the tyres."""

import warnings
from types import SimpleNamespace

import pytest

import scenarios
import vehicle
from scenarios import registry

STEP = {"duration_s": 1.6, "steady_window_s": 0.5, "sample_time_s": 0.01}


def _footer(result):
    return [t.get_text() for t in result.figure.texts if t.get_text().startswith("model: ")]


def test_a_vehicle_scenario_names_model_chassis_and_tyres():
    document, result = scenarios.run("step_steer", scenarios.Setup(),
                                     {**STEP, "model": "single_track", "chassis": "rigid",
                                      "relaxation": "off"})
    assert document["model"] == "midsize_sedan, single_track, rigid chassis, bakker1987 tyres"
    assert _footer(result) == [f"model: {document['model']}"]
    document, _ = scenarios.run("step_steer", scenarios.Setup(),
                                {**STEP, "model": "two_track", "relaxation": "on"})
    assert document["model"] == ("midsize_sedan, two_track, compliant chassis, bakker1987 tyres, "
                                 "relaxation on")


def test_different_axle_tyres_are_both_named():
    setup = scenarios.Setup(rear_tyre="bakker1987@cornering_stiffness=1.15")
    document, _ = scenarios.run("step_steer", setup, {**STEP, "model": "single_track"})
    assert ("bakker1987 front / bakker1987@cornering_stiffness=1.15 rear tyres"
            in document["model"])


def test_a_tyre_scenario_names_the_tyre():
    document, result = scenarios.run("tyre_pure_slip", scenarios.Setup(), {"loads_n": "4000"})
    assert document["model"] == "tyre bakker1987 (MF87)"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # RangeWarning of the .tir file's ranges
        document, _ = scenarios.run("tyre_pure_slip",
                                    scenarios.Setup(tyre="MagicFormula61_Parameters"),
                                    {"loads_n": "4000"})
    assert document["model"] == "tyre MagicFormula61_Parameters (MF61)"


def test_the_scenarios_own_statement_wins_then_the_built_models_then_the_parameter():
    entry = scenarios.get("step_steer")
    setup = scenarios.Setup()
    setup.parameters()
    values = SimpleNamespace(model="single_track")
    own = registry.ScenarioResult(metrics={}, columns={}, inputs={"model": "the benchmark car"})
    assert registry._run_model_line(entry, setup, values, own, ["built"]) == "the benchmark car"
    plain = registry.ScenarioResult(metrics={}, columns={})
    assert registry._run_model_line(entry, setup, values, plain, ["first", "second"]) == "first"
    assert registry._run_model_line(entry, setup, values, plain, []) == (
        "midsize_sedan, single_track, compliant chassis, bakker1987 tyres")


def test_model_line_of_a_friction_ellipse_and_a_rolling_body():
    p = vehicle.load("midsize_sedan")
    ellipse = p.with_tyres(front=p.tyre_front.with_combination("ellipse"),
                           rear=p.tyre_rear.with_combination("ellipse"))
    assert registry.model_line(ellipse, "two_track", roll="dynamic") == (
        "midsize_sedan, two_track, compliant chassis, bakker1987 tyres (friction ellipse), "
        "roll DOF")
    assert registry.model_line(p.rigid(), "single_track").startswith(
        "midsize_sedan, single_track, rigid chassis")


def test_models_are_remembered_only_inside_a_run():
    p = vehicle.load("midsize_sedan")
    registry.vehicle_model(p, "single_track")             # outside run(): nothing to record
    assert registry._BUILT_MODELS.get() is None


@pytest.mark.parametrize("name", ["steady_state_cornering"])
def test_a_run_with_several_models_lists_them(name):
    document, _ = scenarios.run(name, scenarios.Setup(), {"ramp_check": False,
                                                          "model": "single_track"})
    models = document["models"]        # the car and the budget's tyre variant
    assert len(models) == 2 and document["model"] == models[0]
    assert "@cornering_stiffness=0.85" in models[1]
    assert all(line.startswith("midsize_sedan, single_track") for line in models)
