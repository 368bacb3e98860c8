"""The ISO 7401 extractors on analytic responses whose response time, peak time and overshoot
are known in closed form (first- and second-order step responses)."""

import math

import numpy as np
import pytest
from scipy import optimize, signal

from scenarios import metrics as mx
from scenarios.errors import ScenarioError

DT = 1e-3


def step_input(t, t0, amplitude=0.02, rise=0.02):
    """A fast symmetric ramp centred on t0, so that its 50 % point is exactly t0."""
    return amplitude * np.clip((t - (t0 - rise / 2)) / rise, 0.0, 1.0)


def test_first_order_response_time_is_tau_ln10_and_no_peak():
    tau, t0, gain = 0.3, 0.5, 7.0
    t = np.arange(0.0, 6.0, DT)
    steer = step_input(t, t0, rise=1e-9)
    y = np.where(t > t0, 1.0 - np.exp(-(t - t0) / tau), 0.0) * gain * 0.02
    result = mx.step_response_metrics(t, y, steer, "yaw_rate", "1_per_s", steady_window_s=0.5)
    assert result["yaw_rate_response_time_s"] == pytest.approx(tau * math.log(10), abs=2e-4)
    assert result["yaw_rate_peak_response_time_s"] is None
    assert result["yaw_rate_overshoot_ratio"] == 0.0
    assert result["yaw_rate_gain_1_per_s"] == pytest.approx(gain, rel=1e-6)


@pytest.mark.parametrize("zeta", [0.3, 0.5, 0.7])
def test_second_order_overshoot_and_peak_time(zeta):
    omega, t0 = 2 * math.pi * 1.2, 0.4
    wd = omega * math.sqrt(1 - zeta ** 2)

    def unit(s):
        s = np.asarray(s, dtype=float)
        return np.where(s > 0, 1 - np.exp(-zeta * omega * s) * (np.cos(wd * s) + zeta /
                        math.sqrt(1 - zeta ** 2) * np.sin(wd * s)), 0.0)

    t = np.arange(0.0, 8.0, DT)
    steer = step_input(t, t0, amplitude=-0.03, rise=1e-9)      # a right-hand step
    y = -4.0 * unit(t - t0)
    result = mx.step_response_metrics(t, y, steer, "lateral_acceleration", "m_s2_per_rad", 1.0)
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))
    assert result["lateral_acceleration_overshoot_ratio"] == pytest.approx(overshoot, abs=1e-5)
    assert result["lateral_acceleration_peak_response_time_s"] == pytest.approx(math.pi / wd,
                                                                               abs=1e-4)
    t90 = optimize.brentq(lambda s: float(unit(s)) - 0.9, 1e-6, math.pi / wd)
    assert result["lateral_acceleration_response_time_s"] == pytest.approx(t90, abs=1e-4)
    assert result["lateral_acceleration_gain_m_s2_per_rad"] == pytest.approx(4.0 / 0.03, rel=1e-4)


def test_reference_time_is_the_50_percent_point_of_a_ramp():
    t = np.arange(0.0, 2.0, DT)
    steer = np.clip((t - 0.5) / 0.2, 0, 1) * 0.05       # ramp 0.5 .. 0.7 s
    assert mx.input_reference_time(t, steer) == pytest.approx(0.6, abs=1e-9)


def test_value_at_and_gradient_on_lines():
    t = np.linspace(0.0, 1.0, 11)
    assert mx.value_at(t, 3 * t + 1, 0.55) == pytest.approx(2.65)
    with pytest.raises(ScenarioError):
        mx.value_at(t, t, 1.5)
    x = np.linspace(0, 4, 41)
    assert mx.linear_gradient(x, 0.25 * x - 1 + 0.01 * (x > 3) * (x - 3) ** 2, 0, 3) == \
        pytest.approx(0.25)


def test_fourier_transfer_of_a_first_order_system():
    tau = 0.2
    t = np.arange(0.0, 20.0, 2e-3)
    u = np.exp(-((t - 2.0) / 0.15) ** 2)                      # a pulse, rich up to ~3 Hz
    _, y, _ = signal.lsim(signal.lti([1.0], [tau, 1.0]), u, t)
    f = np.array([0.2, 0.5, 1.0, 2.0])
    h = mx.single_frequency_transfer(t, u, y, f)
    exact = 1.0 / (1.0 + 2j * np.pi * f * tau)
    assert np.allclose(h, exact, rtol=2e-3)


def test_bad_histories_raise_scenario_error():
    with pytest.raises(ScenarioError):
        mx.steady_state_value([0, 1, 2], [1, 2, 3], window_s=5.0)
    with pytest.raises(ScenarioError):
        mx.response_time([0, 2, 1], [0, 1, 1], 0.0, 1.0)
