"""The transient tyre in the scenarios (``--set relaxation=on|off``, issue 13): the step steer's
early response is delayed by about sigma/V with the steady state unchanged, the frequency response
shows both curves with the same low-frequency gain and more phase lag with relaxation at high
frequency, and a bad choice is refused in one line."""

import math

import numpy as np
import pytest

import scenarios
from scenarios import registry

SPEED_M_S = 22.22


def _run(name, settings, vehicle="midsize_sedan"):
    return registry.run(name, registry.Setup(vehicle=vehicle), settings)


@pytest.fixture(scope="module")
def step_steers():
    small = {"model": "single_track", "duration_s": 2.5, "steady_window_s": 0.5}
    return {choice: _run("step_steer", dict(small, relaxation=choice))[0]["metrics"]
            for choice in ("off", "on")}


def test_the_transient_manoeuvres_default_to_relaxation(step_steers):
    for name in ("step_steer", "frequency_response", "double_lane_change"):
        parameters = {p.name: p for p in scenarios.registry.get(name).parameters}
        assert parameters["relaxation"].default == "on", name


def test_step_steer_with_relaxation_is_delayed_by_about_sigma_over_v(step_steers):
    import vehicle
    p = vehicle.load("midsize_sedan")
    sigma_front = p.tyre_front.relaxation_lengths(p.static_wheel_loads_n[0])[1]
    lag_s = sigma_front / SPEED_M_S                               # about 18 ms
    on, off = step_steers["on"], step_steers["off"]
    for name in ("yaw_rate", "lateral_acceleration"):
        delay = on[f"{name}_half_response_time_s"] - off[f"{name}_half_response_time_s"]
        assert 0.3 * lag_s < delay < 1.5 * lag_s, (name, delay, lag_s)
    # the steady state is the same (one definition: the lags at the kinematic slips) ...
    assert on["yaw_rate_gain_1_per_s"] == pytest.approx(off["yaw_rate_gain_1_per_s"], rel=1e-3)
    assert on["steady_state_solver_yaw_rate_gain_1_per_s"] == pytest.approx(
        off["steady_state_solver_yaw_rate_gain_1_per_s"], rel=1e-4)
    # ... and the rear tyres' lag takes yaw damping away: more overshoot, an earlier peak,
    # while the ISO response time (to 90 %) moves by less than the lag itself
    assert on["yaw_rate_overshoot_ratio"] > off["yaw_rate_overshoot_ratio"] + 0.005
    assert on["yaw_rate_peak_response_time_s"] < off["yaw_rate_peak_response_time_s"]
    assert abs(on["yaw_rate_response_time_s"] - off["yaw_rate_response_time_s"]) < lag_s


@pytest.mark.parametrize("vehicle", ["midsize_sedan", "suv"])
def test_frequency_response_shows_both_with_equal_low_frequency_gain(vehicle, tmp_path):
    document, result = registry.run("frequency_response", registry.Setup(vehicle=vehicle),
                                    {"check": False, "model": "single_track"}, out_dir=tmp_path)
    metrics = document["metrics"]
    for name, unit in (("yaw_rate", "1_per_s"), ("lateral_acceleration", "m_s2_per_rad")):
        key = f"{name}_steady_state_gain_{unit}"
        assert metrics[key] == pytest.approx(metrics[f"relaxation_off.{key}"], rel=1e-6)
        # at 1 Hz the lateral acceleration already lags further with relaxation
        phase = f"{name}_phase_at_1_hz_deg"
        assert metrics[phase] < metrics[f"relaxation_off.{phase}"]
    assert metrics["lateral_acceleration_phase_at_1_hz_deg"] < (
        metrics["relaxation_off.lateral_acceleration_phase_at_1_hz_deg"] - 2.0)
    columns = result.columns
    f = np.asarray(columns["frequency_hz"])
    for name in ("yaw_rate", "lateral_acceleration"):
        on = np.asarray(columns[f"{name}_phase_deg"])
        off = np.asarray(columns[f"relaxation_off_{name}_phase_deg"])
        low, high = f < 0.1, f > 3.0
        assert np.max(np.abs(on[low] - off[low])) < 1.0          # deg: the same at 0.1 Hz
        assert np.all(on[high] < off[high] - 5.0)                 # more lag above 3 Hz
        gain_on = np.asarray(columns[f"{name}_gain"])
        gain_off = np.asarray(columns[f"relaxation_off_{name}_gain"])
        assert np.allclose(gain_on[f < 0.06], gain_off[f < 0.06], rtol=1e-3)
    assert (tmp_path / "frequency_response.png").stat().st_size > 10_000


def test_frequency_response_of_the_first_order_lag_itself():
    """The yaw-rate phase difference at high frequency approaches that of the front tyre's own
    lag, atan(2 pi f sigma/V), within a factor: the relaxation the vehicle adds."""
    import vehicle
    from vehicle import relaxation
    p = vehicle.load("midsize_sedan")
    sigma_front = p.tyre_front.relaxation_lengths(p.static_wheel_loads_n[0])[1]
    document, result = _run("frequency_response", {"check": False, "model": "single_track"})
    f = np.asarray(result.columns["frequency_hz"])
    i = int(np.argmin(np.abs(f - 4.0)))
    extra = (result.columns["relaxation_off_yaw_rate_phase_deg"][i]
             - result.columns["yaw_rate_phase_deg"][i])
    own = math.degrees(relaxation.phase_lag_rad(f[i], SPEED_M_S, sigma_front))
    assert 0.5 * own < extra < 2.0 * own


@pytest.mark.parametrize("name", ["step_steer", "frequency_response", "double_lane_change"])
def test_a_bad_relaxation_choice_is_refused_in_one_line(name):
    with pytest.raises(scenarios.ScenarioError) as error:
        _run(name, {"relaxation": "maybe"})
    message = str(error.value)
    assert "\n" not in message and "maybe" in message
    assert "on" in message and "off" in message
