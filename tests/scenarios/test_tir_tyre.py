"""Every cheap scenario on a .tir (MF 6.1) tyre: it runs, or it refuses in one line with a
ScenarioError (a 1987-specific scenario) -- never an AttributeError or another traceback."""

import warnings

import pytest

import scenarios
from scenarios.errors import ScenarioError

TIR = "MagicFormula61_Parameters"
# the optimal-control scenarios are left out (minutes each); the others get small settings
# linear_analysis is left out too: ~36 s on a .tir tyre (31 speeds x linearisations of the MF 6.1
# equations), it uses only the vehicle interface and ran here when this test was written
# sweep_cornering_stiffness is left out too: it runs on a .tir tyre, but 14 s even with count=2,
# duration_s=0.5 (the MF 6.1 slip inversion in every rhs call); 2 s on bakker1987, where
# tests/scenarios/test_scenario_contract.py runs it
SKIP = {"vd_ocp_1", "vd_ocp_braking_in_turn", "vd_ocp_1_fidelity", "vd_ocp_1_study",
        "vd_ocp_1_sweep", "linear_analysis", "sweep_cornering_stiffness"}
SMALL = {
    "steady_state_cornering": {"ramp_check": False},
    "step_steer": {"duration_s": 1.5, "model": "single_track"},
    "braking_in_turn": {"decelerations_m_s2": "2", "duration_s": 1.5, "model": "single_track"},
    "sine_with_dwell": {"amplitude_factors": "3", "model": "single_track"},
    "frequency_response": {"check": False},
    "sweep_cornering_stiffness": {"count": 2},
    "tyre_pure_slip": {"loads_n": "4000"},
    "tyre_slope_and_trail": {"loads_n": "4000"},
}
# must refuse: a construction of the 1987 model itself (its normalized slip)
NEEDS_MF87 = {"tyre_basic_curves"}
# must run: they use the tyre interface only (forces; parameter vectors for the sensitivities)
RUNS = {"tyre_pure_slip", "tyre_slope_and_trail", "tyre_combined_slip",
        "steady_state_sensitivity"}

CHEAP = [n for n in scenarios.names() if n not in SKIP]


@pytest.mark.parametrize("name", CHEAP)
def test_scenario_on_a_tir_tyre_runs_or_refuses_in_one_line(name):
    import matplotlib.pyplot as plt
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")     # RangeWarning: clamped inputs are reported
            document, result = scenarios.run(name, scenarios.Setup(tyre=TIR), SMALL.get(name))
    except ScenarioError as error:
        message = str(error)
        assert "parameter" not in message, f"test settings invalid: {message}"
        assert message and "\n" not in message, message
        assert name not in RUNS, message
        if name in NEEDS_MF87:
            assert "needs a 1987 (MF87) tyre" in message and TIR in message, message
            assert "MF 6.1" in message, message
        return
    finally:
        plt.close("all")
    assert name not in NEEDS_MF87, f"{name} ran on a .tir tyre"
    assert document["metrics"], name
    # the .tir tyre was used, not the default
    if not scenarios.get(name).uses_vehicle:
        assert document["inputs"]["tyre"] == TIR
