"""The standard plots of the scenarios: handling diagram, step-steer histories, braking-in-turn
family and paths, frequency-response Bode, double lane change with cones. Every axis is labelled
with its unit, every figure has a title and legends."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DEG = 180.0 / math.pi


def figure(rows, columns, title, width=11.0, height=7.5):
    fig, axes = plt.subplots(rows, columns, figsize=(width, height), squeeze=False)
    fig.suptitle(title, fontsize=12)
    for ax in axes.flat:
        ax.grid(True, alpha=0.35)
    return fig, axes


def finish(fig):
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig


def handling_diagram(radius, speed, ramp, title, radius_m, speed_m_s, wheelbase_m, gravity,
                     gradient_fit=None, budgets=None, budget_total=None):
    """radius, speed: dicts of arrays from the steady-state solver; ramp: dict or None;
    gradient_fit: (upper end of the linear range [m/s²], the reported understeer gradient
    [deg/g]) to draw the linear-range line of that slope through the constant-radius points of
    the range, or None;
    budgets: {label: {term: deg/g}} (the understeer budgets, a third column of the figure,
    :func:`understeer_budget_bars`) or None; budget_total: {label: K [deg/g]}."""
    if budgets:
        fig = plt.figure(figsize=(16.0, 8.0))
        fig.suptitle(title, fontsize=12)
        grid = fig.add_gridspec(2, 3, width_ratios=(1.0, 1.0, 1.1))
        axes = np.array([[fig.add_subplot(grid[i, j]) for j in range(2)] for i in range(2)])
        for ax in axes.flat:
            ax.grid(True, alpha=0.35)
        understeer_budget_bars(fig.add_subplot(grid[:, 2]), budgets, budget_total)
    else:
        fig, axes = figure(2, 2, title, height=8.0)
    ax = axes[0, 0]
    ay_r = radius["lateral_acceleration_m_s2"]
    ax.plot(ay_r, radius["steer_angle_rad"] * DEG, "C0-", lw=2,
            label=f"constant radius {radius_m:g} m (speed rising)")
    if "road_wheel_angle_front_rad" in radius and not np.allclose(
            radius["road_wheel_angle_front_rad"], radius["steer_angle_rad"]):
        ax.plot(ay_r, radius["road_wheel_angle_front_rad"] * DEG, "C0--", lw=1,
                label="  its mean front road-wheel angle (after compliance)")
    ax.plot(ay_r, np.full_like(ay_r, wheelbase_m / radius_m * DEG), "C0:",
            label=f"Ackermann steer L/R = {wheelbase_m / radius_m * DEG:.2f} deg")
    ay_s = speed["lateral_acceleration_m_s2"]
    ax.plot(ay_s, speed["steer_angle_rad"] * DEG, "C1-", lw=2,
            label=f"constant speed {speed_m_s:g} m/s (steer rising)")
    ax.plot(ay_s, wheelbase_m * ay_s / speed_m_s ** 2 * DEG, "C1:",
            label="Ackermann steer L a_y / V^2")
    if ramp is not None:
        ax.plot(ramp["lateral_acceleration_m_s2"], ramp["steer_angle_rad"] * DEG, "k--", lw=1,
                label="slow steer ramp simulation (0.1 deg/s)")
    if gradient_fit is not None:
        top, gradient = gradient_fit
        inside = (ay_r >= 0.0) & (ay_r <= top)
        if np.any(inside):
            slope = gradient / gravity                       # deg per m/s^2
            offset = float(np.mean(radius["steer_angle_rad"][inside] * DEG
                                   - slope * ay_r[inside]))
            span = np.array([0.0, min(2.5 * top, float(np.max(ay_r)))])
            ax.plot(span, offset + slope * span, color="0.25", lw=1.2, ls="-.",
                    label=f"linear range 0-{top:g} m/s²: K = {gradient:.2f} deg/g")
            ax.axvspan(0.0, top, color="0.85", alpha=0.5, lw=0)
    ax.set_xlabel("lateral acceleration a_y [m/s²]")
    ax.set_ylabel("steering-wheel angle / overall ratio [deg]")
    ax.set_title("Steer angle (road-wheel basis)")
    low_end = float(np.min(radius["steer_angle_rad"])) * DEG
    if low_end > 0.3 * ax.get_ylim()[1]:     # a small radius's branch lies high: room above
        ax.set_ylim(top=1.75 * ax.get_ylim()[1])
    ax.legend(fontsize=7.5, loc="upper left")

    ax = axes[0, 1]
    ax.plot(ay_r, radius["sideslip_angle_rad"] * DEG, "C0-", lw=2, label="constant radius")
    ax.plot(ay_s, speed["sideslip_angle_rad"] * DEG, "C1-", lw=2, label="constant speed")
    ax.set_xlabel("lateral acceleration a_y [m/s²]")
    ax.set_ylabel("vehicle sideslip angle at CG [deg]")
    ax.set_title("Sideslip angle")
    ax.legend(fontsize=8)

    ax = axes[1, 0]
    ax.plot(ay_r, radius["slip_angle_front_rad"] * DEG, "C2-", lw=2, label="front axle (const. R)")
    ax.plot(ay_r, radius["slip_angle_rear_rad"] * DEG, "C3-", lw=2, label="rear axle (const. R)")
    ax.plot(ay_s, speed["slip_angle_front_rad"] * DEG, "C2--", lw=1, label="front axle (const. V)")
    ax.plot(ay_s, speed["slip_angle_rear_rad"] * DEG, "C3--", lw=1, label="rear axle (const. V)")
    ax.set_xlabel("lateral acceleration a_y [m/s²]")
    ax.set_ylabel("axle slip angle [deg]")
    ax.set_title("Axle slip angles")
    ax.legend(fontsize=8)

    ax = axes[1, 1]
    diff_r = (radius["slip_angle_front_rad"] - radius["slip_angle_rear_rad"]) * DEG
    diff_s = (speed["slip_angle_front_rad"] - speed["slip_angle_rear_rad"]) * DEG
    ax.plot(diff_r, ay_r / gravity, "C0-", lw=2, label="constant radius")
    ax.plot(diff_s, ay_s / gravity, "C1-", lw=2, label="constant speed")
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel("front minus rear axle slip angle, alpha_f - alpha_r [deg]")
    ax.set_ylabel("lateral acceleration a_y / g [1]")
    ax.set_title("Handling diagram (right of 0: understeer)")
    ax.legend(fontsize=8)
    return finish(fig)


BUDGET_LABELS = {
    "tyre_cornering_compliance": "tyre cornering stiffness",
    "lateral_load_transfer": "lateral load transfer",
    "aligning_torque": "aligning torque",
    "roll_steer": "roll steer",
    "roll_camber": "roll camber",
    "lateral_force_compliance_steer": "lateral-force compliance steer",
    "aligning_torque_compliance_steer": "aligning-torque compliance steer",
    "steering_compliance": "steering compliance",
    "other": "other (drive force, track, combined slip)",
}


def understeer_budget_bars(ax, budgets, totals=None):
    """Horizontal bars of understeer budgets (Bundorf): budgets {label: {term: deg/g}} side by
    side per term (the first label is the car, further ones e.g. a tyre variant); totals
    {label: K [deg/g]} as the last group. Positive = understeer."""
    labels = list(budgets)
    terms = [t for t in BUDGET_LABELS if any(t in b for b in budgets.values())]
    rows = terms + (["total"] if totals else [])
    height = 0.8 / len(labels)
    y = np.arange(len(rows))[::-1]
    for k, label in enumerate(labels):
        values = [budgets[label].get(t, 0.0) for t in terms]
        if totals:
            values.append(totals.get(label, sum(values)))
        offset = (k - (len(labels) - 1) / 2) * height
        bars = ax.barh(y - offset, values, height=height * 0.95, color=f"C{k}", label=label)
        for bar, value in zip(bars, values):
            ax.text(bar.get_width(), bar.get_y() + bar.get_height() / 2, f" {value:+.2f}",
                    va="center", ha="left" if value >= 0 else "right", fontsize=7)
    ax.set_yticks(y)
    ax.set_yticklabels([BUDGET_LABELS.get(t, "understeer gradient K (sum)") for t in rows],
                       fontsize=8)
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.set_xlabel("contribution to K [deg/g] (> 0: understeer)")
    ax.set_title("Understeer budget (Bundorf), linear range")
    lo, hi = ax.get_xlim()
    ax.set_xlim(min(lo, 0.0) - 0.15 * (hi - lo), hi + 0.2 * (hi - lo))
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(True, axis="x", alpha=0.35)
    return ax


def mark_response(ax, t_reference, steady, response_time, peak_time, peak_value, colour):
    """Steady-state line, 90 % level, response-time and peak markers of ISO 7401."""
    ax.axhline(steady, color=colour, lw=0.8, ls=":", label="steady state")
    ax.axhline(0.9 * steady, color="0.5", lw=0.6, ls="--", label="90 % of steady state")
    if response_time is not None:
        ax.axvline(t_reference + response_time, color="0.3", lw=0.8, ls="-.",
                   label=f"response time {response_time:.3f} s")
    if peak_time is not None:
        ax.plot([t_reference + peak_time], [peak_value], "kv",
                label=f"peak at +{peak_time:.3f} s")


def step_steer(t, steer, yaw_rate, lateral, sideslip, speed, marks, title, road_wheel=None,
               steering_ratio=1.0):
    """Step-steer histories: inputs and responses against time (degrees for angles); steer:
    the steering-wheel angle on the road-wheel basis (the input), road_wheel: the mean front
    road-wheel angle after compliance (or None)."""
    fig, axes = figure(2, 2, title, height=7.8)
    ax = axes[0, 0]
    ax.plot(t, steer * DEG, "C0", lw=2,
            label=f"steering-wheel angle / {steering_ratio:g} (the input)")
    if road_wheel is not None:
        ax.plot(t, road_wheel * DEG, "C0--", lw=1, label="mean front road-wheel angle")
    ax.axvline(marks["reference_time_s"], color="0.3", lw=0.8, ls="-.",
               label="50 % of steer input (t = 0 of ISO 7401)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("steer angle [deg]")
    ax.set_title("Steer input")
    twin = ax.twinx()
    twin.plot(t, speed, "C7", lw=1, label="speed")
    twin.set_ylabel("speed [m/s]", color="C7")
    twin.ticklabel_format(useOffset=False)
    twin.set_ylim(min(speed) - 0.5, max(speed) + 0.5)
    lines = ax.get_legend_handles_labels()
    lines2 = twin.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="center right")
    for ax, values, key, label, unit, colour in (
            (axes[0, 1], yaw_rate * DEG, "yaw_rate", "yaw rate", "deg/s", "C1"),
            (axes[1, 0], lateral, "lateral_acceleration", "lateral acceleration", "m/s²", "C2")):
        scale = DEG if key == "yaw_rate" else 1.0
        ax.plot(t, values, colour, lw=2, label=label)
        mark_response(ax, marks["reference_time_s"], marks[key]["steady"] * scale,
                      marks[key]["response_time"], marks[key]["peak_time"],
                      marks[key]["peak_value"] * scale, colour)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{label} [{unit}]")
        ax.set_title(f"{label[0].upper()}{label[1:]}: overshoot "
                     f"{100 * marks[key]['overshoot']:.1f} %")
        ax.legend(fontsize=8, loc="lower right")
    ax = axes[1, 1]
    ax.plot(t, sideslip * DEG, "C3", lw=2, label="sideslip angle at CG")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("sideslip angle [deg]")
    ax.set_title("Sideslip angle")
    ax.legend(fontsize=8)
    return finish(fig)


def braking_in_turn(families, title, onset_s, standard_times):
    """families: {law label: [(deceleration, columns dict, circle (cx, cy, R)), ...]}; one
    column of panels per combined-slip law, side by side, shared axes per row."""
    laws = list(families)
    fig, axes = plt.subplots(5, len(laws), figsize=(6.0 * len(laws) + 1.5, 17.0), squeeze=False)
    for row in range(3):  # the same scale left and right for the histories
        for ax in axes[row, 1:]:
            ax.sharey(axes[row, 0])
    fig.suptitle(title, fontsize=12)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(v) for v in families.values())))
    rows = (("yaw_rate_rad_s", DEG, "yaw rate [deg/s]"),
            ("lateral_acceleration_m_s2", 1.0, "lateral acceleration [m/s²]"),
            ("sideslip_angle_rad", DEG, "sideslip angle at CG [deg]"))
    for j, law in enumerate(laws):
        for i, (key, scale, label) in enumerate(rows):
            ax = axes[i, j]
            for colour, (decel, columns, _) in zip(colours, families[law]):
                ax.plot(columns["time_s"] - onset_s, columns[key] * scale, color=colour,
                        lw=1.6, label=f"{decel:g} m/s²")
            for tn in standard_times:
                ax.axvline(tn, color="0.5", lw=0.7, ls="--")
            ax.set_xlabel("time after brake onset [s]")
            ax.set_ylabel(label)
            ax.set_title(f"{law}: {label.split(' [')[0]}")
            ax.grid(True, alpha=0.35)
            ax.legend(fontsize=7, title="deceleration", title_fontsize=7, ncol=2)
        ax = axes[3, j]
        cx, cy, radius = families[law][0][2]
        onset_index = None
        extent = []
        for colour, (decel, columns, circle) in zip(colours, families[law]):
            after = columns["time_s"] >= onset_s
            ax.plot(columns["x_m"][after], columns["y_m"][after], color=colour, lw=1.6,
                    label=f"{decel:g} m/s²")
            extent.append(np.hypot(columns["x_m"][after] - cx, columns["y_m"][after] - cy))
            onset_index = np.argmax(after)
        first = families[law][0][1]
        theta_start = math.atan2(first["y_m"][onset_index] - cy, first["x_m"][onset_index] - cx)
        theta_end = math.atan2(first["y_m"][-1] - cy, first["x_m"][-1] - cx)
        sweep = (theta_end - theta_start + math.pi) % (2 * math.pi) - math.pi
        arc = theta_start + np.linspace(0.0, 1.15, 200) * sweep
        ax.plot(cx + abs(radius) * np.cos(arc), cy + abs(radius) * np.sin(arc), "k:", lw=1.2,
                label="unbraked circle")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"{law}: paths after brake onset")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7, ncol=2)
        ax = axes[4, j]
        for colour, (decel, columns, circle) in zip(colours, families[law]):
            after = columns["time_s"] >= onset_s
            deviation = abs(radius) - np.hypot(columns["x_m"] - cx, columns["y_m"] - cy)
            ax.plot(columns["time_s"][after] - onset_s, deviation[after], color=colour, lw=1.6,
                    label=f"{decel:g} m/s²")
        for tn in standard_times:
            ax.axvline(tn, color="0.5", lw=0.7, ls="--")
        ax.set_xlabel("time after brake onset [s]")
        ax.set_ylabel("path deviation towards the centre [m]")
        ax.set_title(f"{law}: deviation from the unbraked circle")
        ax.legend(fontsize=7, ncol=2)
        for ax in axes[:, j]:
            ax.grid(True, alpha=0.35)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return fig


def bode(frequency_hz, responses, checks, title, main_label="linearised model", others=None):
    """responses: {label: (complex array, unit)} from the linear model; checks: {label:
    (frequencies, complex array)} from the nonlinear swept-sine run; others: {curve label:
    {label: complex array}}, further linear models drawn dashed (e.g. without relaxation)."""
    labels = list(responses)
    fig, axes = figure(2, len(labels), title, height=7.5)
    for j, label in enumerate(labels):
        values, unit = responses[label]
        gain, phase = axes[0, j], axes[1, j]
        gain.semilogx(frequency_hz, np.abs(values), "C0", lw=2, label=main_label)
        phase.semilogx(frequency_hz, np.degrees(np.unwrap(np.angle(values))), "C0", lw=2,
                       label=main_label)
        for k, (curve, curves) in enumerate((others or {}).items()):
            gain.semilogx(frequency_hz, np.abs(curves[label]), f"C{k + 1}", lw=1.6, ls="--",
                          label=curve)
            phase.semilogx(frequency_hz, np.degrees(np.unwrap(np.angle(curves[label]))),
                           f"C{k + 1}", lw=1.6, ls="--", label=curve)
        if label in checks:
            f, h = checks[label]
            gain.semilogx(f, np.abs(h), "C3o", ms=4, label="nonlinear swept sine")
            gain.set_ylim(bottom=0.0)
            reference = np.interp(f[0], frequency_hz, np.unwrap(np.angle(values)))
            ph = np.unwrap(np.angle(h))
            ph += 2 * np.pi * np.round((reference - ph[0]) / (2 * np.pi))
            phase.semilogx(f, np.degrees(ph), "C3o", ms=4, label="nonlinear swept sine")
        gain.set_xlabel("steer frequency [Hz]")
        gain.set_ylabel(f"gain per steer input [{unit}]")
        gain.set_title(f"{label}: gain")
        phase.set_xlabel("steer frequency [Hz]")
        phase.set_ylabel("phase [deg]")
        phase.set_title(f"{label}: phase")
        gain.legend(fontsize=8)
        phase.legend(fontsize=8)
        gain.grid(True, which="both", alpha=0.3)
        phase.grid(True, which="both", alpha=0.3)
    return finish(fig)


def sine_with_dwell(runs, marks, title):
    """runs: [(label, columns)], marks: dict of times (s) relative to the record."""
    fig, axes = figure(2, 2, title, height=8.0)
    colours = plt.cm.plasma(np.linspace(0.0, 0.8, len(runs)))
    panels = ((axes[0, 0], "steer_angle_rad", DEG, "road-wheel steer angle [deg]", "Steer input"),
              (axes[0, 1], "yaw_rate_rad_s", DEG, "yaw rate [deg/s]", "Yaw rate"),
              (axes[1, 0], "lateral_acceleration_m_s2", 1.0, "lateral acceleration [m/s²]",
               "Lateral acceleration"),
              (axes[1, 1], "y_m", 1.0, "lateral displacement of the CG [m]",
               "Lateral displacement"))
    for ax, key, scale, label, name in panels:
        for colour, (run_label, columns) in zip(colours, runs):
            ax.plot(columns["time_s"], columns[key] * scale, color=colour, lw=1.6,
                    label=run_label)
        for when, text, style in ((marks["completion_s"], "completion of steer", "-."),
                                  (marks["completion_s"] + 1.0, "COS + 1.00 s", "--"),
                                  (marks["completion_s"] + 1.75, "COS + 1.75 s", ":")):
            ax.axvline(when, color="0.35", lw=0.9, ls=style, label=text)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(label)
        ax.set_title(name)
        ax.legend(fontsize=7, ncol=2)
    ax = axes[1, 1]
    ax.axvline(marks["displacement_s"], color="C2", lw=0.9, ls="--",
               label="BOS + 1.07 s")
    ax.axhline(1.83, color="C2", lw=0.8, ls=":", label="1.83 m (FMVSS 126 minimum)")
    ax.legend(fontsize=7, ncol=2)
    return finish(fig)


def double_lane_change(course, columns, outlines, reference, title, hit_cones,
                       steering_ratio=1.0, comparison=None):
    """course: dict of sections and cones; columns: time histories with x_m, y_m ...;
    comparison: (label, columns) of a second run drawn thin (e.g. the other roll model)."""
    fig = plt.figure(figsize=(12.5, 8.5))
    fig.suptitle(title, fontsize=12)
    grid = fig.add_gridspec(2, 2, height_ratios=(1.2, 1.0))
    ax = fig.add_subplot(grid[0, :])
    for (x0, x1, low, high) in course["sections"]:
        ax.plot([x0, x1], [low, low], color="C1", lw=1.0)
        ax.plot([x0, x1], [high, high], color="C1", lw=1.0)
    cones = course["cones"]
    ax.plot(cones[:, 0], cones[:, 1], "^", color="C1", ms=6, label="cones (ISO 3888-2 lane)")
    if len(hit_cones):
        ax.plot(hit_cones[:, 0], hit_cones[:, 1], "x", color="red", ms=10, mew=2,
                label=f"cones hit: {len(hit_cones)}")
    ax.plot(reference[0], reference[1], "k--", lw=0.8, label="driver's reference path")
    ax.plot(columns["x_m"], columns["y_m"], "C0", lw=2, label="path of the CG")
    if comparison is not None:
        ax.plot(comparison[1]["x_m"], comparison[1]["y_m"], "C6", lw=1.2,
                label=f"path of the CG, {comparison[0]}")
    for i, outline in enumerate(outlines):
        ax.plot(outline[:, 0], outline[:, 1], color="C0", lw=0.7, alpha=0.6,
                label="body outline" if i == 0 else None)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Course and path (note the different x and y scales)")
    ax.legend(fontsize=8, loc="upper left", ncol=2)
    ax.set_ylim(min(-1.5, ax.get_ylim()[0]), ax.get_ylim()[1] + 1.5)
    ax.grid(True, alpha=0.35)
    x = columns["x_m"]
    left = fig.add_subplot(grid[1, 0])
    left.plot(x, columns["steer_angle_rad"] * DEG * steering_ratio / 10, "C2", lw=1.8,
              label="steering-wheel angle / 10 [deg]")
    left.plot(x, columns["sideslip_angle_rad"] * DEG, "C3", lw=1.8, label="sideslip [deg]")
    if "roll_angle_rad" in columns:
        left.plot(x, columns["roll_angle_rad"] * DEG, "C8", lw=1.5, label="roll angle [deg]")
    if comparison is not None:
        other = comparison[1]
        left.plot(other["x_m"], other["steer_angle_rad"] * DEG * steering_ratio / 10, "C2",
                  lw=0.8, ls="--", label=f"steering-wheel angle / 10, {comparison[0]}")
        if "roll_angle_rad" in other:
            left.plot(other["x_m"], other["roll_angle_rad"] * DEG, "C8", lw=0.8, ls="--",
                      label=f"roll angle, {comparison[0]}")
    left.set_xlabel("x [m]")
    left.set_ylabel("angle [deg]")
    left.set_title("Steer, sideslip and roll angles")
    left.legend(fontsize=8)
    left.grid(True, alpha=0.35)
    right = fig.add_subplot(grid[1, 1])
    right.plot(x, columns["lateral_acceleration_m_s2"], "C4", lw=1.8,
               label="lateral acceleration [m/s²]")
    right.plot(x, columns["yaw_rate_rad_s"] * DEG / 10, "C5", lw=1.8, label="yaw rate / 10 [deg/s]")
    right.plot(x, columns["speed_m_s"], "C7", lw=1.2, label="speed [m/s]")
    if comparison is not None:
        other = comparison[1]
        right.plot(other["x_m"], other["lateral_acceleration_m_s2"], "C4", lw=0.8, ls="--",
                   label=f"lateral acceleration, {comparison[0]}")
        right.plot(other["x_m"], other["yaw_rate_rad_s"] * DEG / 10, "C5", lw=0.8, ls="--",
                   label=f"yaw rate / 10, {comparison[0]}")
    right.set_xlabel("x [m]")
    right.set_ylabel("m/s², deg/s / 10, m/s")
    right.set_title("Lateral acceleration, yaw rate, speed")
    right.legend(fontsize=8)
    right.grid(True, alpha=0.35)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig
