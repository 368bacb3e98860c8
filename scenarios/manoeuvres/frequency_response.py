"""Frequency response to steering (ISO 7401:2011, random/sinusoidal input; here from the model).

The model is linearised about straight running at the test speed (vehicle.linearize: CasADi's
exact jacobian into a python-control StateSpace); the steer input direction is that of
m.control (d u / d steer), so the same code serves models whose inputs are torques. Gain and
phase of yaw rate and lateral acceleration per road-wheel steer angle follow from
control.frequency_response. The check: one nonlinear simulation of a small-amplitude linear
chirp (f0 -> f1, ending at a zero of the steer, then a quiet tail so the response decays), from
which the transfer at chosen frequencies is the ratio of the Fourier integrals of the response
and of the steer (exact for a linear system that starts and ends at rest). The speed is held by
the speed controller (at straight running lateral and longitudinal motion decouple to first
order, so this does not change the lateral transfer). Gains are per steer input (steering-wheel
angle over the overall ratio, the model's input); the steady-state gains per steering-wheel
angle are reported besides (``*_steady_state_gain_per_steering_wheel_angle_*``). With
``roll=dynamic`` the roll mode enters the response.

``relaxation`` (default on): the transient tyre (vehicle.relaxation). A tyre of relaxation
length sigma follows a slip of frequency f with the lag 1/(1 + j 2 pi f sigma/V): a car tyre's
0.3-0.6 m give 5-10 deg of phase at 1 Hz and 80 km/h, of the order of the yaw rate's own phase
there, and the gain above the yaw resonance falls faster; the steady-state gains are the same.
``relaxation_comparison`` (default on) linearises the car with the other choice as well: a
dashed second curve in the plot, its columns ``relaxation_<choice>_*`` and its metrics under
``relaxation_<choice>.`` (e.g. ``relaxation_off.yaw_rate_phase_at_1_hz_deg``).
"""

from __future__ import annotations

import math

import numpy as np
import vehicle

from scenarios.analysis import metrics as mx
from scenarios.analysis import plots
from scenarios.analysis.driver import SpeedController, simulate
from scenarios.errors import ScenarioError
from scenarios.registry import (CHASSIS, COMBINED_SLIP, MODEL, RELAXATION, ROLL, Parameter,
                                ScenarioResult, scenario, vehicle_model)

OUTPUTS = ("yaw_rate_rad_s", "lateral_acceleration_m_s2")


def steer_system(m, speed_m_s):
    """python-control StateSpace from the steer input (steering-wheel angle / ratio) to (yaw
    rate, lateral acceleration)."""
    import control
    x0, u0 = m.straight_running(speed_m_s)
    force = float(m.longitudinal_command(u0))
    system = vehicle.linearize(m, x0, u0, outputs=list(OUTPUTS))
    h = 1e-6
    direction = (np.asarray(m.control(h, force), dtype=float) -
                 np.asarray(m.control(-h, force), dtype=float)) / (2 * h)
    if not np.all(np.isfinite(system.A)):
        raise ScenarioError("the linearisation has non-finite entries (straight running)")
    B = np.asarray(system.B) @ direction[:, None]
    D = np.asarray(system.D) @ direction[:, None]
    return control.ss(system.A, B, system.C, D, inputs=["steer_angle_rad"],
                      outputs=list(OUTPUTS)), x0, u0, force


def resonance(frequency_hz, gain, dc):
    i = int(np.argmax(gain))
    if gain[i] > dc * 1.001 and 0 < i < len(gain) - 1:
        return float(frequency_hz[i]), float(gain[i] / dc)
    return None, 1.0


def bandwidth(frequency_hz, gain, dc):
    """Lowest frequency at which the gain falls 3 dB below its steady-state value."""
    below = np.nonzero(gain < dc / math.sqrt(2.0))[0]
    if below.size == 0 or below[0] == 0:
        return None
    i = below[0]
    f0, f1 = math.log(frequency_hz[i - 1]), math.log(frequency_hz[i])
    g0, g1 = gain[i - 1], gain[i]
    level = dc / math.sqrt(2.0)
    return float(math.exp(f0 + (f1 - f0) * (g0 - level) / (g0 - g1)))


def chirp_run(m, x0, force, speed, amplitude, f0, f1, duration_s, tail_s, sample_s):
    """Linear chirp of steer from rest; returns (t, steer, yaw rate, lateral acceleration)."""
    cycles = math.ceil(duration_s * 0.5 * (f0 + f1))
    duration = cycles / (0.5 * (f0 + f1))          # the phase ends at a whole number of cycles
    rate = (f1 - f0) / duration
    start = 0.5

    def steer(t, x=None):
        tau = t - start
        if tau <= 0.0 or tau >= duration:
            return 0.0
        return amplitude * math.sin(2 * math.pi * (f0 * tau + 0.5 * rate * tau * tau))

    controller = SpeedController(m, speed, force, steer)
    t_end = start + duration + tail_s
    result = simulate(m, x0, t_end, controller, "swept-sine run",
                      t_eval=np.linspace(0.0, t_end, int(round(t_end / sample_s)) + 1),
                      max_step=sample_s)
    out = result.outputs
    return (np.asarray(result.t), np.asarray(out["steer_angle_rad"]),
            np.asarray(out["yaw_rate_rad_s"]), np.asarray(out["lateral_acceleration_m_s2"]))


def linear_response(m, speed_m_s, frequency_hz):
    """The linearised model's steer response at straight running: (system, x0, force [N],
    values (2, F) complex at frequency_hz [Hz] for (yaw rate, lateral acceleration), their
    steady-state gains (2,), metrics)."""
    import control
    system, x0, u0, force = steer_system(m, speed_m_s)
    response = control.frequency_response(system, 2 * np.pi * frequency_hz, squeeze=False)
    values = np.asarray(response.complex)[:, 0, :]
    dc = np.asarray(control.dcgain(system), dtype=float).ravel()
    metrics = {}
    for k, (name, unit_key) in enumerate((("yaw_rate", "1_per_s"),
                                          ("lateral_acceleration", "m_s2_per_rad"))):
        gain = np.abs(values[k])
        phase = np.degrees(np.unwrap(np.angle(values[k])))
        peak_f, peak_ratio = resonance(frequency_hz, gain, abs(dc[k]))
        metrics[f"{name}_steady_state_gain_{unit_key}"] = float(dc[k])
        metrics[f"{name}_steady_state_gain_per_steering_wheel_angle_{unit_key}"] = float(
            dc[k] / m.steering_ratio)
        metrics[f"{name}_peak_gain_frequency_hz"] = peak_f
        metrics[f"{name}_peak_to_steady_gain_ratio"] = peak_ratio
        metrics[f"{name}_bandwidth_hz"] = bandwidth(frequency_hz, gain, abs(dc[k]))
        for f_at in (0.5, 1.0):
            tag = f"{f_at:g}".replace(".", "_")
            g = complex(np.interp(f_at, frequency_hz, values[k].real) +
                        1j * np.interp(f_at, frequency_hz, values[k].imag))
            metrics[f"{name}_gain_ratio_at_{tag}_hz"] = abs(g) / abs(dc[k])
            metrics[f"{name}_phase_at_{tag}_hz_deg"] = float(np.interp(f_at, frequency_hz,
                                                                       phase))
    poles = control.poles(system)
    complex_poles = [s for s in poles if s.imag > 1e-9]
    if complex_poles:
        s = min(complex_poles, key=abs)
        metrics["yaw_natural_frequency_hz"] = abs(s) / (2 * math.pi)
        metrics["yaw_damping_ratio"] = -s.real / abs(s)
    else:
        metrics["yaw_natural_frequency_hz"] = None
        metrics["yaw_damping_ratio"] = None
    return system, x0, force, values, dc, metrics


@scenario("frequency_response",
          "Yaw-rate and a_y gain/phase vs steer frequency (python-control), checked by a "
          "nonlinear swept sine",
          parameters=(
              Parameter("speed_m_s", 22.22, "m/s", "test speed (80 km/h)", 1.0, 90.0),
              Parameter("frequency_min_hz", 0.05, "Hz", "lowest plotted frequency", 0.001, 1.0),
              Parameter("frequency_max_hz", 5.0, "Hz", "highest plotted frequency", 0.5, 50.0),
              Parameter("check", True, "-", "cross-check with a nonlinear swept-sine run"),
              Parameter("chirp_start_hz", 0.1, "Hz", "swept sine: start frequency", 0.02, 2.0),
              Parameter("chirp_end_hz", 3.0, "Hz", "swept sine: end frequency", 0.2, 10.0),
              Parameter("chirp_duration_s", 30.0, "s", "swept sine: sweep duration", 2.0, 300.0),
              Parameter("chirp_lateral_acceleration_m_s2", 0.5, "m/s^2",
                        "swept sine: steady-state a_y of its steer amplitude", 0.01, 3.0),
              Parameter("relaxation_comparison", True, "-",
                        "linearise the car again with the other relaxation choice (on / off): "
                        "a second curve, its metrics under relaxation_<choice>."),
              MODEL, COMBINED_SLIP, CHASSIS, ROLL, RELAXATION))
def frequency_response(setup, p):
    import control
    if p.frequency_min_hz >= p.frequency_max_hz:
        raise ScenarioError(f"parameter frequency_min_hz = {p.frequency_min_hz:g} Hz is invalid; "
                            f"expected less than frequency_max_hz = {p.frequency_max_hz:g} Hz")
    if p.chirp_start_hz >= p.chirp_end_hz:
        raise ScenarioError(f"parameter chirp_start_hz = {p.chirp_start_hz:g} Hz is invalid; "
                            f"expected less than chirp_end_hz = {p.chirp_end_hz:g} Hz")
    params = setup.parameters(p.combined_slip)
    m = vehicle_model(params, p.model, p.chassis, p.roll, p.relaxation)
    frequency = np.logspace(math.log10(p.frequency_min_hz), math.log10(p.frequency_max_hz), 400)
    system, x0, force, values, dc, metrics = linear_response(m, p.speed_m_s, frequency)
    labels = {"yaw_rate": ("1_per_s", "1/s"), "lateral_acceleration": ("m_s2_per_rad",
                                                                        "(m/s^2)/rad")}
    columns = {"frequency_hz": frequency}
    for k, name in enumerate(labels):
        columns[f"{name}_gain"] = np.abs(values[k])
        columns[f"{name}_phase_deg"] = np.degrees(np.unwrap(np.angle(values[k])))
    others = {}
    if p.relaxation_comparison:     # the same car with the other transient-tyre choice
        other = "off" if p.relaxation == "on" else "on"
        m_other = vehicle_model(params, p.model, p.chassis, p.roll, other)
        *_, values_other, _, metrics_other = linear_response(m_other, p.speed_m_s, frequency)
        metrics.update({f"relaxation_{other}.{key}": value
                        for key, value in metrics_other.items()})
        for k, name in enumerate(labels):
            columns[f"relaxation_{other}_{name}_gain"] = np.abs(values_other[k])
            columns[f"relaxation_{other}_{name}_phase_deg"] = np.degrees(
                np.unwrap(np.angle(values_other[k])))
        others[f"linearised model, relaxation {other}"] = {
            label: values_other[k] for k, label in enumerate(plots_labels())}
    checks = {}
    if p.check:
        amplitude = p.chirp_lateral_acceleration_m_s2 / abs(dc[1])
        t, steer, yaw, lateral = chirp_run(m, x0, force, p.speed_m_s, amplitude,
                                           p.chirp_start_hz, p.chirp_end_hz,
                                           p.chirp_duration_s, 5.0, 0.005)
        f_check = np.geomspace(p.chirp_start_hz * 1.5, p.chirp_end_hz / 1.3, 12)
        worst_gain, worst_phase = 0.0, 0.0
        for k, (name, signal) in enumerate((("yaw_rate", yaw), ("lateral_acceleration",
                                                                lateral))):
            h = mx.single_frequency_transfer(t, steer, signal, f_check)
            linear = np.asarray(control.frequency_response(system[k, 0], 2 * np.pi * f_check,
                                                           squeeze=True).complex)
            checks[list(plots_labels())[k]] = (f_check, h)
            worst_gain = max(worst_gain, float(np.max(np.abs(np.abs(h) / np.abs(linear) - 1))))
            dphase = np.degrees(np.angle(h / linear))
            worst_phase = max(worst_phase, float(np.max(np.abs(dphase))))
            columns[f"check_{name}_frequency_hz"] = f_check
            columns[f"check_{name}_gain"] = np.abs(h)
            columns[f"check_{name}_phase_deg"] = np.degrees(np.angle(h))
        metrics["check_max_gain_difference_ratio"] = worst_gain
        metrics["check_max_phase_difference_deg"] = worst_phase
        metrics["check_steer_amplitude_deg"] = math.degrees(amplitude)
    responses = {label: (values[k], unit) for k, (label, unit) in
                 enumerate(zip(plots_labels(), ("1/s", "(m/s²)/rad")))}
    title = (f"Frequency response to steering, {params.name}, {m.name}, {p.chassis} chassis, "
             f"{p.speed_m_s:g} m/s (straight running)\nsteer input: steering-wheel angle / "
             f"overall ratio; tyre relaxation {p.relaxation}"
             + (", dashed: the other choice" if others else ""))
    figure = plots.bode(frequency, responses, checks, title,
                        f"linearised model, relaxation {p.relaxation}", others)
    return ScenarioResult(metrics, columns, figure)


def plots_labels():
    return ("yaw rate", "lateral acceleration")
