"""Braking in a turn and sine with dwell with the car's chassis controllers (issue 13): checks
that could fail. ABS keeps the default car stable at every default deceleration where a
fixed brake split locks a wheel and the car yaws and slides far more; the pedal controller reaches the demanded
deceleration below the limit and never exceeds it by more than 1 %; lift-off decelerates by
the resistances plus the engine's drag (hand-checked); sine with dwell at 6.5 A passes FMVSS 126
with ESC and fails without; the single track runs and refuses what it cannot represent."""

import warnings

import pytest

vehicle = pytest.importorskip("vehicle")

import scenarios  # noqa: E402
from scenarios.errors import ScenarioError  # noqa: E402
from scenarios.manoeuvres.braking_in_turn import key_number  # noqa: E402
from vehicle import driveline as vd, steady_state  # noqa: E402

DEFAULT_DECELERATIONS = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0)


def metrics_of(name, settings):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        document, result = scenarios.run(name, scenarios.Setup(), settings)
    import matplotlib.pyplot as plt
    plt.close("all")
    return document["metrics"], document


def tag(decel):
    return f"deceleration_{key_number(decel)}_m_s2."


@pytest.fixture(scope="module")
def fixed_vs_abs():
    """The default car, default circle and decelerations; ABS (primary keys) beside fixed
    (brakes_fixed.), the paper's combined slip; the record kept short (1.2 s after onset)."""
    assert scenarios.get("braking_in_turn").parameter("decelerations_m_s2").default == \
        DEFAULT_DECELERATIONS
    metrics, _ = metrics_of("braking_in_turn", {"combined_slip": "mf87", "duration_s": 1.2,
                                                "sample_time_s": 0.02, "brakes": "abs",
                                                "compare_brakes": "fixed", "esc": "off"})
    return metrics


def test_abs_keeps_the_default_car_stable_where_fixed_brakes_lock_a_wheel(fixed_vs_abs):
    m = fixed_vs_abs
    for decel in DEFAULT_DECELERATIONS:
        key = tag(decel)
        assert m[key + "wheel_locked"] is False, decel
        assert m[key + "min_slip_ratio"] > -0.15, decel          # about the ABS target 0.10
        assert m[key + "max_yaw_rate_ratio"] < 2.0, decel        # bounded: it tightens its line
        assert m[key + "max_sideslip_angle_deg"] < 5.0, decel
    fixed = [m["brakes_fixed." + tag(d) + "wheel_locked"] for d in DEFAULT_DECELERATIONS]
    assert any(fixed), "fixed brakes should lock a wheel at the higher decelerations"
    # where the fixed split first locks a wheel the car yaws far more than with ABS
    first = DEFAULT_DECELERATIONS[fixed.index(True)]
    assert m["brakes_fixed." + tag(first) + "max_yaw_rate_ratio"] > \
        1.2 * m[tag(first) + "max_yaw_rate_ratio"]
    # and slides: its sideslip more than twice ABS's (sedan with its chassis: 7.4 vs 2.9 deg)
    assert m["brakes_fixed." + tag(first) + "max_sideslip_angle_deg"] > \
        2.0 * m[tag(first) + "max_sideslip_angle_deg"]
    # below the first lock the two systems are the same car (no ABS intervention)
    assert m["brakes_fixed." + tag(1.0) + "yaw_rate_ratio_at_1_s"] == pytest.approx(
        m[tag(1.0) + "yaw_rate_ratio_at_1_s"], rel=1e-3)


def test_the_deceleration_reached_follows_the_demand(fixed_vs_abs):
    m = fixed_vs_abs
    for decel in DEFAULT_DECELERATIONS:
        reached = m[tag(decel) + "deceleration_reached_m_s2"]
        assert m[tag(decel) + "deceleration_demanded_m_s2"] == decel
        assert reached <= 1.01 * decel, decel                   # never above the demand + 1 %
        if decel <= 5.0:                                         # below the limit: within 1 %
            assert reached >= 0.99 * decel, decel
        else:                                                    # at the limit ABS still gets
            assert reached >= 0.95 * decel, decel                # most of it
        assert m[tag(decel) + "deceleration_reached_ratio"] == pytest.approx(reached / decel)


def test_lift_off_decelerates_by_the_resistances_and_the_engine_drag(sedan_parameters):
    m, document = metrics_of("braking_in_turn", {"combined_slip": "mf87", "duration_s": 1.1,
                                                 "deceleration_source": "lift_off"})
    p = sedan_parameters
    line = vd.driveline_parameters(p)
    # the throttle's steady force balanced every resistance on the circle; released, those
    # decelerate the car together with the drag torque at the wheels (tanh(...) = 1 at speed)
    state = steady_state.solve(vehicle.two_track(p), m["initial_speed_m_s"], "radius", 100.0)
    expected = (state.longitudinal_force_n + line.engine_drag_torque_n_m / p.wheel_radius_m) \
        / p.mass_kg
    assert m["lift_off.deceleration_reached_m_s2"] == pytest.approx(expected, rel=0.03)
    assert m["lift_off.wheel_locked"] is False and m["lift_off.min_slip_ratio"] > -0.02
    assert m["lift_off.deceleration_demanded_m_s2"] is None
    assert any("lift-off does not use the brakes" in n for n in document["notes"])


@pytest.fixture(scope="module")
def sedan_parameters():
    return vehicle.load("midsize_sedan")


def test_sine_with_dwell_at_6_5_a_passes_with_esc_and_fails_without():
    m, _ = metrics_of("sine_with_dwell", {"amplitude_factors": "6.5", "esc": "both",
                                          "sample_time_s": 0.01, "roll_comparison": False})
    off, on = "esc_off.amplitude_6_5.", "esc_on.amplitude_6_5."
    assert m[off + "passed"] is False and m["esc_off.passed"] is False
    assert m[off + "yaw_rate_ratio_at_1_s_after_completion"] > 0.35          # it spins
    assert m[on + "passed"] is True and m["esc_on.passed"] is True
    assert m[on + "yaw_rate_ratio_at_1_s_after_completion"] <= 0.35
    assert m[on + "yaw_rate_ratio_at_1_75_s_after_completion"] <= 0.20
    assert m[on + "lateral_displacement_at_1_07_s_m"] >= 1.83
    assert m[on + "max_brake_torque_n_m"] > 100.0 and m[off + "max_brake_torque_n_m"] == 0.0
    # the same steer for both (the car's 0.3 g steer)
    assert m[on + "steer_amplitude_deg"] == m[off + "steer_amplitude_deg"]


def test_sine_with_dwell_with_the_roll_degree_of_freedom_passes_with_esc_alike():
    """The body's roll mode (about 1.5-2 Hz) lies above the 0.7 Hz steer: the roll DOF changes
    the ESC car's response by a few per cent, and it passes with either roll model."""
    m, _ = metrics_of("sine_with_dwell", {"amplitude_factors": "6.5", "esc": "on",
                                          "sample_time_s": 0.01, "roll_comparison": True})
    quasi, dynamic = "amplitude_6_5.", "roll_dynamic.amplitude_6_5."
    assert m[quasi + "passed"] is True and m[dynamic + "passed"] is True
    assert m[dynamic + "peak_yaw_rate_deg_s"] == pytest.approx(m[quasi + "peak_yaw_rate_deg_s"],
                                                               rel=0.10)
    assert m[dynamic + "peak_yaw_rate_deg_s"] != m[quasi + "peak_yaw_rate_deg_s"]


def test_the_single_track_runs_abs_and_refuses_the_rest_in_one_line():
    m, document = metrics_of("braking_in_turn", {"model": "single_track", "decelerations": "3",
                                                 "combined_slip": "mf87", "duration_s": 1.05,
                                                 "sample_time_s": 0.02})
    assert m["deceleration_3_m_s2.deceleration_reached_m_s2"] == pytest.approx(3.0, rel=0.01)
    assert any("no fixed-brake comparison" in n for n in document["notes"])
    m, document = metrics_of("sine_with_dwell", {"model": "single_track",
                                                 "amplitude_factors": "3", "sample_time_s": 0.02})
    assert "amplitude_3.passed" in m and any("no ESC run" in n for n in document["notes"])
    for name, settings, words in (
            ("braking_in_turn", {"brakes": "fixed"}, "brakes='fixed' needs the two-track"),
            ("braking_in_turn", {"esc": "on"}, "esc needs the two-track"),
            ("sine_with_dwell", {"esc": "on"}, "esc needs the two-track")):
        with pytest.raises(ScenarioError, match=words) as error:
            metrics_of(name, {"model": "single_track", **settings})
        assert "\n" not in str(error.value)
