"""The contract every registered scenario keeps, tested over ``scenarios.names()`` (in the style
of scipy's tests over every solve_ivp method): it runs with small settings and writes complete
outputs (NAME.json with its unit in every metric key, NAME.csv with one column per CSV column of
the result, NAME.png); a manoeuvre with a left/right choice gives the mirror image; one that
starts from straight running stays in that equilibrium until its input starts.

A new scenario fails ``test_every_scenario_has_contract_settings`` until it is given small
settings here (or a reason to be left out).
"""

from __future__ import annotations

import csv
import json
import math
import re
import warnings

import numpy as np
import pytest

import scenarios

# small, fast settings per scenario (the contract does not depend on accuracy)
SMALL = {
    "steady_state_cornering": {"ramp_check": False, "model": "single_track"},
    "step_steer": {"duration_s": 1.6, "steady_window_s": 0.5, "sample_time_s": 0.01,
                   "model": "single_track"},
    "braking_in_turn": {"decelerations_m_s2": "3", "duration_s": 1.1, "model": "single_track",
                        "combined_slip": "mf87", "sample_time_s": 0.02},
    "sine_with_dwell": {"amplitude_factors": "3", "model": "single_track",
                        "sample_time_s": 0.01},
    "frequency_response": {"check": False, "model": "single_track"},
    "double_lane_change": {"model": "single_track", "speed_m_s": 14.0, "sample_time_s": 0.01,
                           "roll_comparison": False},
    "tyre_pure_slip": {"loads_n": "4000"},
    "tyre_slope_and_trail": {"loads_n": "4000"},
    "tyre_basic_curves": {"loads_n": "4000"},
    "tyre_combined_slip": {"alphas_deg": "4"},
    "sweep_cornering_stiffness": {"count": 2, "duration_s": 0.5},
    "steady_state_sensitivity": {},
    "linear_analysis": {"model": "single_track", "max_speed_m_s": 30.0},
    "vd_ocp_1": {"N": 12},
    "vd_ocp_1_fidelity": {"N": 6, "models": "benchmark"},
    "vd_ocp_1_sweep": {"N": 6, "count": 2},
}
# left out, with the reason
SKIP = {
    "vd_ocp_braking_in_turn": "an OCP plus a bisection of braking simulations (~1 min at any N); "
                              "tests/scenarios/test_ocp_braking.py runs it",
    "vd_ocp_1_study": "a series of OCP solves (minutes); tests/scenarios/test_ocp.py covers the "
                      "study runs",
}

MIRROR_WHEEL = {"fl": "fr", "fr": "fl", "rl": "rr", "rr": "rl"}
# the mirror image: scenario -> (parameter, left, right)
MIRROR = {
    "step_steer": ("steer_direction", "left", "right"),
    "braking_in_turn": ("turn_direction", "left", "right"),
    "sine_with_dwell": ("initial_direction", "left", "right"),
    "double_lane_change": ("first_turn", "left", "right"),
}

# straight running until the input starts: scenario -> (column prefix, input start [s])
STRAIGHT = {
    "step_steer": ("", 0.5),               # steer_start_s
    "sine_with_dwell": ("amplitude_3_", 0.5),
    "double_lane_change": ("", 1.5),      # the run-up: 30 m at 14 m/s, the course starts later
}

# every numeric metric key names its unit: one of its words is a unit (SI, deg, km/h, ...) or
# says it is dimensionless (ratio, count, factor, ...); flags and texts are bool/str values
UNIT_WORDS = {"m", "m2", "s", "rad", "deg", "hz", "n", "kg", "g", "km", "h", "j", "w", "percent",
              "ratio", "count", "factor", "fraction"}
# keys of other layers' outputs to be renamed (requested in /work/plan/REQUESTS.md)
RENAME_PENDING = {"cases", "failed_cases", "oversteering_cases",          # sweep (S2): *_count
                  "solver_iterations", "benchmark_solver_iterations",    # ocp (S2): *_count
                  "max_constraint_violation",                            # ocp (S2): its unit
                  "peak_theoretical_slip_x_fz4000n",                     # tyre.plots (T)
                  "peak_theoretical_slip_y_fz4000n"}


def has_unit(key: str) -> bool:
    return bool(set(key.split("_")) & UNIT_WORDS)


def run(name, settings=None, out_dir=None):
    import matplotlib.pyplot as plt
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")            # RangeWarning: clamped tyre inputs
            return scenarios.run(name, scenarios.Setup(), {**SMALL[name], **(settings or {})},
                                 out_dir)
    finally:
        plt.close("all")


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """name -> (document, result, folder): each contract scenario run once, outputs written."""
    folder = tmp_path_factory.mktemp("contract")
    cache = {}

    def get(name):
        if name not in cache:
            document, result = run(name, out_dir=folder)
            cache[name] = (document, result, folder)
        return cache[name]

    return get


def test_every_scenario_has_contract_settings():
    for name in scenarios.names():
        assert (name in SMALL) != (name in SKIP), f"{name}: give it SMALL settings or a SKIP reason"
    assert set(SMALL) | set(SKIP) == set(scenarios.names())


def metric_keys(metrics, prefix=""):
    for key, value in metrics.items():
        if isinstance(value, dict):
            yield from metric_keys(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


@pytest.mark.parametrize("name", sorted(SMALL))
def test_outputs_are_complete(name, outputs):
    document, result, folder = outputs(name)
    # the JSON: inputs, version, metrics; every numeric metric key carries its unit
    written = json.loads((folder / f"{name}.json").read_text())
    assert written == document
    assert written["scenario"] == name and written["package_version"]
    assert written["metrics"], f"{name} has no metrics"
    for key, value in metric_keys(written["metrics"]):
        leaf = key.rsplit(".", 1)[-1]
        if isinstance(value, (bool, str)):
            continue
        assert has_unit(leaf) or leaf in RENAME_PENDING, f"{name}: metric {key!r} has no unit"
    # the CSV: a header of the result's columns, one row per sample of the longest column,
    # shorter columns padded with empty cells (ScenarioResult's documented rule)
    with open(folder / f"{name}.csv", newline="") as handle:
        rows = list(csv.reader(handle))
    cols = result.tidy_columns()   # long format when the scenario declares cases
    assert rows[0] == list(cols), name
    lengths = {k: np.atleast_1d(np.asarray(v)).shape for k, v in cols.items()}
    assert all(len(shape) == 1 for shape in lengths.values()), lengths
    assert len(rows) - 1 == max(shape[0] for shape in lengths.values())
    for j, key in enumerate(cols):
        column = np.atleast_1d(np.asarray(cols[key]))
        assert all(row[j] == "" for row in rows[1 + len(column):]), (name, key)
        if column.dtype.kind == "f":
            cells = [row[j] for row in rows[1:1 + len(column)]]
            assert [c == "" for c in cells] == list(~np.isfinite(column)), (name, key)
    assert (folder / f"{name}.png").stat().st_size > 1000


def numeric(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@pytest.mark.parametrize("name", sorted(MIRROR))
def test_the_mirror_manoeuvre_gives_the_mirror_image(name, outputs):
    parameter, left_value, right_value = MIRROR[name]
    assert scenarios.get(name).parameter(parameter).default == left_value
    left_document, left, _ = outputs(name)
    right_document, right = run(name, {parameter: right_value})
    # every time history is even (speed, x) or odd (yaw rate, y, steer) under the mirror; a
    # wheel's (fl, fr, rl, rr) is its mirror wheel's (left and right swap)
    assert list(right.columns) == list(left.columns)
    odd = set()
    for key, values in left.columns.items():
        mirror_key = re.sub(r"_(fl|fr|rl|rr)(_|$)", lambda g: "_" + MIRROR_WHEEL[g.group(1)]
                            + g.group(2), key)
        a = np.asarray(values, dtype=float)
        b = np.asarray(right.columns[mirror_key], dtype=float)
        scale = max(float(np.max(np.abs(a))), 1e-9)
        tolerance = 1e-5 * scale + 1e-9
        if np.allclose(b, a, rtol=0, atol=tolerance):
            continue
        assert np.allclose(b, -a, rtol=0, atol=tolerance), f"{name}: {key} is not mirrored"
        odd.add(key)
    turning = [k for k in left.columns if k.endswith("yaw_rate_rad_s")]
    assert turning and set(turning) <= odd, f"{name}: the yaw rate does not change sign"
    # every metric keeps its magnitude; the yaw-rate ones that have a sign change it
    for (key, a), (key_b, b) in zip(metric_keys(left_document["metrics"]),
                                    metric_keys(right_document["metrics"])):
        assert key == key_b
        if numeric(a) and numeric(b):
            assert abs(b) == pytest.approx(abs(a), rel=1e-5, abs=1e-7), f"{name}: {key}"
        elif not isinstance(a, list):
            assert a == b, f"{name}: {key}"


@pytest.mark.parametrize("name", sorted(STRAIGHT))
def test_straight_running_is_an_equilibrium_until_the_input(name, outputs):
    prefix, start = STRAIGHT[name]
    _, result, _ = outputs(name)
    columns = {k[len(prefix):]: np.asarray(v, dtype=float) for k, v in result.columns.items()
               if k.startswith(prefix)}
    before = columns["time_s"] < start
    assert before.sum() >= 10, name
    speed = columns["speed_m_s"][before]
    assert np.ptp(speed) <= 1e-7 * speed[0], f"{name}: the speed drifts in straight running"
    for key in ("yaw_rate_rad_s", "lateral_acceleration_m_s2", "y_m", "steer_angle_rad",
                "sideslip_angle_rad"):
        assert np.max(np.abs(columns[key][before])) <= 1e-9, f"{name}: {key} leaves 0"


def test_mirror_table_names_registered_direction_parameters():
    for name, (parameter, left, right) in MIRROR.items():
        choices = scenarios.get(name).parameter(parameter).choices
        assert set(choices) == {left, right}, name
