"""Sine with dwell (FMVSS No. 126, 49 CFR 571.126 S7.9; UN Regulation No. 140 annex 3).

From straight running at 80 km/h the throttle is released at the beginning of steer (BOS; in
gear: the engine's drag, vehicle.driveline) and the steering-wheel angle follows a 0.7 Hz sine:
three quarters of a cycle (to the second peak), a 500 ms dwell at that peak, the last quarter
back to zero. The amplitude is a multiple ("scalar", 1.5 ... 6.5 in the standard) of the
steering-wheel angle that gives 0.3 g in steady state at the test speed (the standard finds it
with a slowly increasing steer; here the steady state is solved directly). The model's steer
input is the steering-wheel angle over the overall ratio (issue 12: the road wheels turn by it
plus the compliance steer of the chassis; ``chassis=rigid`` for the planar rigid car); the
metrics give it in steering-wheel degrees (``steering_wheel_angle_for_0_3_g_deg``,
``amplitude_*.steering_wheel_amplitude_deg``) beside the road-wheel basis
(``steer_for_0_3_g_deg``). ``relaxation`` (default on): the transient tyre (vehicle.relaxation),
each tyre's forces lag its slip over its relaxation length (sigma/V, 5-30 ms at 80 km/h), which
matters for a 0.7 Hz steer and the ESC's brake pulses; off: the forces follow the slip at once.
``roll_comparison`` (default on, a compliant chassis) runs the largest amplitude again with the
other roll model (the roll degree of freedom against the quasi-static roll) and reports it under
``roll_<model>.``: the effect of the body's roll dynamics. Metrics per amplitude:
  * yaw-rate ratios psi_dot(COS + 1.00 s)/psi_dot_peak and psi_dot(COS + 1.75 s)/psi_dot_peak,
    with COS the completion of steer and psi_dot_peak the first peak of yaw rate after the
    steer reversal (the standard's limits: at most 0.35 and 0.20, S5.2.1 and S5.2.2);
  * lateral displacement of the CG 1.07 s after BOS from the initial line (at least 1.83 m for
    vehicles up to 3500 kg, for scalars >= 5, S5.2.3);
  * ``passed``: all of these (the displacement only for scalars >= 5).

The test is one of ESC-equipped cars: ``esc=on|off|both`` runs the car with the yaw-rate ESC of
vehicle.esc (acting through the brakes of ``brakes``, vehicle.brakes; ABS by default) and/or
without it. With both (the default, the gallery's) the metric keys are prefixed ``esc_on.`` /
``esc_off.`` and the columns ``esc_on_`` / ``esc_off_``; with one setting they are not.
The single-track has no individual wheel brakes: it runs esc=off only (esc=on is a one-line
error; with both the ESC run is left out with a note).
"""

from __future__ import annotations

import math

import numpy as np
import vehicle
from vehicle import VehicleError
from vehicle import controls as vc

from scenarios.analysis import metrics as mx
from scenarios.errors import ScenarioError
from scenarios.registry import (CHASSIS, COMBINED_SLIP, MODEL, RELAXATION, ROLL, Parameter,
                                ScenarioResult, scenario, vehicle_model)
from scenarios.manoeuvres.step_steer import target_steady_state

FREQUENCY_HZ = 0.7
DWELL_S = 0.5
RATIO_LIMITS = {1.0: 0.35, 1.75: 0.20}
DISPLACEMENT_TIME_S = 1.07
DISPLACEMENT_MIN_M = 1.83
DISPLACEMENT_FROM_FACTOR = 5.0
START_S = 0.5
BRAKE_SYSTEMS = ("fixed", "proportioning", "ebd", "abs")
CORNERS = ("fl", "fr", "rl", "rr")


def steer_profile(amplitude, start_s):
    """Road-wheel steer as a function of time; the profile of FMVSS 126 S7.9.3."""
    quarter = 1.0 / (4 * FREQUENCY_HZ)
    omega = 2 * math.pi * FREQUENCY_HZ

    def steer(t, x=None):
        tau = t - start_s
        if tau <= 0.0:
            return 0.0
        if tau <= 3 * quarter:
            return amplitude * math.sin(omega * tau)
        if tau <= 3 * quarter + DWELL_S:
            return -amplitude
        if tau <= 4 * quarter + DWELL_S:
            return amplitude * math.sin(omega * (tau - DWELL_S))
        return 0.0

    return steer, start_s + 4 * quarter + DWELL_S


def key_number(value):
    return f"{value:g}".replace(".", "_")


def driver(controls, steer, force0, start_s):
    """controller(t, x): the steer profile; the throttle holds the speed until BOS, then it is
    released (lift-off: the engine's drag)."""
    def controller(t, x):
        if t < start_s:
            command = vc.DriverCommand(steer_angle_rad=float(steer(t)),
                                       longitudinal_force_n=force0)
        else:
            command = vc.DriverCommand(steer_angle_rad=float(steer(t)), lift_off=1.0)
        return controls(np.asarray(x, dtype=float), command)
    return controller


def amplitude_metrics(t, data, factor, amplitude, sign, completion):
    """The FMVSS 126 values of one run (module docstring)."""
    yaw = data["yaw_rate_rad_s"]
    # the first yaw-rate peak after the steer reversal: the extreme of the sign of the
    # second half wave between the reversal and completion of steer + 1 s
    reversal = START_S + 1.0 / (4 * FREQUENCY_HZ) * 2
    mask = (t >= reversal) & (t <= completion + 1.0)
    index = np.nonzero(mask)[0][np.argmax(-sign * yaw[mask])]
    peak = float(yaw[index])
    values = {"steer_amplitude_deg": math.degrees(abs(amplitude)),
              "peak_yaw_rate_deg_s": math.degrees(peak)}
    passed = True
    for after, limit in RATIO_LIMITS.items():
        ratio = mx.value_at(t, yaw, completion + after) / peak
        values[f"yaw_rate_ratio_at_{key_number(after)}_s_after_completion"] = ratio
        values[f"yaw_rate_ratio_at_{key_number(after)}_s_passed"] = bool(ratio <= limit)
        passed = passed and ratio <= limit
    displacement = sign * mx.value_at(t, data["y_m"], START_S + DISPLACEMENT_TIME_S)
    values["lateral_displacement_at_1_07_s_m"] = displacement
    if factor >= DISPLACEMENT_FROM_FACTOR:
        values["lateral_displacement_passed"] = bool(displacement >= DISPLACEMENT_MIN_M)
        passed = passed and displacement >= DISPLACEMENT_MIN_M
    values["max_sideslip_angle_deg"] = math.degrees(float(np.max(np.abs(
        data["sideslip_angle_rad"]))))
    values["max_brake_torque_n_m"] = float(np.max([data.get(f"brake_torque_{c}_n_m", 0.0 * t)
                                                   for c in CORNERS]))
    values["passed"] = bool(passed)
    return values


@scenario("sine_with_dwell",
          "FMVSS 126 / UN R140 sine with dwell with and without ESC: yaw-rate ratios 1.0/1.75 s "
          "after steer, lateral displacement, pass/fail",
          parameters=(
              Parameter("speed_m_s", 22.22, "m/s", "entry speed (80 km/h)", 5.0, 60.0),
              Parameter("amplitude_factors", (3.0, 5.0, 6.5), "-",
                        "steer amplitudes as multiples of the 0.3 g steady-state steer", 0.1,
                        20.0),
              Parameter("initial_direction", "left", "-", "direction of the first half wave",
                        choices=("left", "right")),
              Parameter("sample_time_s", 0.005, "s", "output sample interval", 0.0005, 0.05),
              Parameter("esc", "both", "-", "yaw-rate ESC (vehicle.esc): on, off or both side "
                        "by side (the single track: off only)", choices=("on", "off", "both")),
              Parameter("brakes", "abs", "-", "brake system ESC acts through (vehicle.brakes)",
                        choices=BRAKE_SYSTEMS),
              Parameter("roll_comparison", True, "-",
                        "run the largest amplitude again with the other roll model (quasi-static"
                        " / dynamic) and report it under roll_<model>. (compliant chassis)"),
              MODEL, COMBINED_SLIP, CHASSIS, ROLL, RELAXATION))
def sine_with_dwell(setup, p):
    params = setup.parameters(p.combined_slip)
    m = vehicle_model(params, p.model, p.chassis, p.roll, p.relaxation)
    settings = ("off", "on") if p.esc == "both" else (p.esc,)
    notes = []
    controls = {}
    for setting in settings:
        try:
            controls[setting] = vc.chassis(m, brakes=p.brakes, esc=setting == "on")
        except VehicleError as error:
            if p.esc == "both" and setting == "on":
                notes.append(f"no ESC run: {error}")
                continue
            raise ScenarioError(f"esc={p.esc}, brakes={p.brakes} with model={p.model}: "
                                f"{error}") from None
    settings = tuple(controls)
    reference = target_steady_state(m, p.speed_m_s, 0.3 * vehicle.GRAVITY_M_S2)
    steer_03g = reference.steer_angle_rad
    sign = 1.0 if p.initial_direction == "left" else -1.0
    max_steer = params.max_steer_rad
    ratio = m.steering_ratio
    metrics = {"steer_for_0_3_g_deg": math.degrees(steer_03g),
               "steering_wheel_angle_for_0_3_g_deg": math.degrees(steer_03g) * ratio}
    runs, columns, cases = {}, {}, {}
    completion = None
    for factor in p.amplitude_factors:
        if abs(factor * steer_03g) > max_steer:
            raise ScenarioError(f"amplitude factor {factor:g} gives a steer of "
                                f"{math.degrees(abs(factor * steer_03g)):.3g} deg beyond the "
                                f"vehicle's max_steer_rad {math.degrees(max_steer):.3g} deg; "
                                f"expected a factor up to {max_steer / steer_03g:.3g}")
    def run_one(model, control, factor):
        """(values, data) of one amplitude on model under control, or (None, message)."""
        amplitude = sign * factor * steer_03g
        steer, completion = steer_profile(amplitude, START_S)
        t_end = completion + 2.0
        samples = int(round(t_end / p.sample_time_s)) + 1
        start, start_u = model.straight_running(p.speed_m_s)
        result = vehicle.simulate(model, start, t_end,
                                  driver(control, steer, float(model.longitudinal_command(
                                      start_u)), START_S),
                                  t_eval=np.linspace(0.0, t_end, samples),
                                  max_step=p.sample_time_s)
        data = {k: np.asarray(v) for k, v in result.to_columns().items()}
        t = data["time_s"]
        if result.status != "success" or t[-1] < completion + 1.75 - 1e-9:
            return None, f"{result.status}: {result.message}", completion
        values = amplitude_metrics(t, data, factor, amplitude, sign, completion)
        values["steering_wheel_amplitude_deg"] = math.degrees(abs(amplitude)) * ratio
        data["steering_wheel_angle_rad"] = data["steer_angle_rad"] * ratio
        return values, data, completion

    for setting in settings:
        prefix = f"esc_{setting}." if len(settings) > 1 else ""
        column_prefix = f"esc_{setting}_" if len(settings) > 1 else ""
        runs[setting] = []
        for factor in p.amplitude_factors:
            tag = f"{prefix}amplitude_{key_number(factor)}"
            values, data, completion = run_one(m, controls[setting], factor)
            if values is None:
                metrics[f"{tag}.integration"] = data
                continue
            for key, value in values.items():
                metrics[f"{tag}.{key}"] = value
            runs[setting].append((factor, values, data))
            cases[f"{column_prefix}amplitude_{key_number(factor)}_"] = {
                "esc": setting, "amplitude_factor": float(factor)}
            for key in ("time_s", "steering_wheel_angle_rad", "steer_angle_rad", "yaw_rate_rad_s",
                        "lateral_acceleration_m_s2", "sideslip_angle_rad", "speed_m_s", "x_m",
                        "y_m"):
                columns[f"{column_prefix}amplitude_{key_number(factor)}_{key}"] = data[key]
        if runs[setting]:
            metrics[f"{prefix}passed" if prefix else "all_passed"] = all(
                v["passed"] for _, v, _ in runs[setting])
    # the body's roll dynamics: the largest amplitude again with the other roll model
    comparison = {}
    if p.roll_comparison and p.chassis != "rigid":
        other_roll = "dynamic" if p.roll == "quasi_static" else "quasi_static"
        other = vehicle_model(params, p.model, p.chassis, other_roll, p.relaxation)
        factor = max(p.amplitude_factors)
        for setting in settings:
            prefix = f"esc_{setting}." if len(settings) > 1 else ""
            tag = f"roll_{other_roll}.{prefix}amplitude_{key_number(factor)}"
            control = vc.chassis(other, brakes=p.brakes, esc=setting == "on")
            values, data, _ = run_one(other, control, factor)
            if values is None:
                metrics[f"{tag}.integration"] = data
                continue
            metrics.update({f"{tag}.{key}": value for key, value in values.items()})
            comparison[setting] = (f"roll {other_roll.replace('_', '-')}, {factor:g} A", data)
    if not any(runs.values()):
        raise ScenarioError("no sine-with-dwell run completed")
    title = (f"Sine with dwell (FMVSS 126), {params.name}, {m.name}, {p.chassis} chassis, "
             f"{p.speed_m_s:g} m/s,\n0.7 Hz, 0.5 s dwell, throttle released at BOS, {p.brakes} "
             f"brakes; steering wheel for 0.3 g: "
             f"{metrics['steering_wheel_angle_for_0_3_g_deg']:.1f} deg")
    return ScenarioResult(metrics, columns, figure(runs, completion, title, comparison),
                          notes=notes, cases=cases)


# ---------------------------------------------------------------------- the figure

def figure(runs, completion, title, comparison=None):
    """One column per ESC setting (the same y-limits across a row), the FMVSS 126 limits and
    times marked, a pass/fail table, one legend; ``comparison`` {setting: (label, data)}: the
    other roll model's run, dashed black."""
    comparison = comparison or {}
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    settings = [s for s in ("off", "on") if runs.get(s)]
    factors = list(dict.fromkeys(f for s in settings for f, _, _ in runs[s]))
    colours = dict(zip(factors, plt.cm.plasma(np.linspace(0.0, 0.8, len(factors)))))
    fig, axes = plt.subplots(5, len(settings), figsize=(6.6 * len(settings) + 0.8, 18.0),
                             squeeze=False, sharex=True, sharey="row",
                             gridspec_kw={"height_ratios": (1, 1, 1, 1, 0.55)})
    fig.suptitle(title, fontsize=12, y=0.995)
    rows = (("steering_wheel_angle_rad", 180 / math.pi, "steering-wheel angle [deg]"),
            ("yaw_rate_rad_s", 180 / math.pi, "yaw rate [deg/s]"),
            ("sideslip_angle_rad", 180 / math.pi, "sideslip angle at CG [deg]"),
            ("y_m", 1.0, "lateral displacement of the CG [m]"))
    marks = ((completion, "-.", "completion of steer (COS)"),
             (completion + 1.0, "--", "COS + 1.00 s (ratio <= 0.35)"),
             (completion + 1.75, ":", "COS + 1.75 s (ratio <= 0.20)"))
    for j, setting in enumerate(settings):
        for i, (key, scale, label) in enumerate(rows):
            ax = axes[i, j]
            for factor, _, data in runs[setting]:
                ax.plot(data["time_s"], data[key] * scale, color=colours[factor], lw=1.6)
            if setting in comparison:
                data = comparison[setting][1]
                ax.plot(data["time_s"], data[key] * scale, color="k", lw=1.0, ls="--")
            for when, style, _ in marks:
                ax.axvline(when, color="0.35", lw=0.9, ls=style)
            if key == "y_m":
                ax.axvline(START_S + DISPLACEMENT_TIME_S, color="C2", lw=0.9, ls="--")
                for s in (1.0, -1.0):
                    ax.axhline(s * DISPLACEMENT_MIN_M, color="C2", lw=0.8, ls=":")
            ax.set_ylabel(label)
            ax.set_title(f"ESC {setting}: {label.split(' [')[0]}", fontsize=10)
            ax.grid(True, alpha=0.35)
        axes[3, j].set_xlabel("time [s]")
        axes[3, j].xaxis.set_tick_params(labelbottom=True)
        # the pass/fail table
        table_ax = axes[4, j]
        table_ax.axis("off")
        cells = []
        for factor, values, _ in runs[setting]:
            displacement = values["lateral_displacement_at_1_07_s_m"]
            ratios = [round(values[f"yaw_rate_ratio_at_{key_number(after)}_s_after_completion"],
                            2) + 0.0 for after in RATIO_LIMITS]          # + 0.0: no "-0.00"
            cells.append([f"{factor:g} A", *[f"{r:.2f}" for r in ratios],
                          f"{displacement:.2f}" + ("" if factor >= DISPLACEMENT_FROM_FACTOR
                                                  else " (n/a)"),
                          "PASS" if values["passed"] else "FAIL"])
        table = table_ax.table(cellText=cells, colLabels=["amplitude", "ratio COS+1.00 s",
                                                         "ratio COS+1.75 s", "Y(BOS+1.07 s) [m]",
                                                         "FMVSS 126"],
                               loc="upper center", cellLoc="center")
        table.auto_set_font_size(False)
        table.set_fontsize(9)
        table.scale(1.0, 1.5)
        for row, (_, values, _) in enumerate(runs[setting], start=1):
            table[row, 4].set_facecolor("#c8ecc8" if values["passed"] else "#f5c6c6")
        table_ax.set_title(f"ESC {setting}: FMVSS 126 limits (ratios <= 0.35 / 0.20, "
                           f"Y >= 1.83 m from 5 A)", fontsize=10)
    handles = [Line2D([], [], color=colours[f], lw=2.2, label=f"{f:g} x steer(0.3 g)")
               for f in factors]
    handles += [Line2D([], [], color="0.35", ls=style, lw=1.0, label=text)
                for _, style, text in marks]
    if comparison:
        handles.append(Line2D([], [], color="k", ls="--", lw=1.0,
                              label=next(iter(comparison.values()))[0]))
    handles.append(Line2D([], [], color="C2", ls="--", lw=1.0, label="BOS + 1.07 s"))
    handles.append(Line2D([], [], color="C2", ls=":", lw=1.0, label="1.83 m minimum"))
    fig.legend(handles=handles, loc="upper center", ncol=4, fontsize=9,
               bbox_to_anchor=(0.5, 0.968), frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig
