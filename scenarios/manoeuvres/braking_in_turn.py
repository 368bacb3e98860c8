"""Braking in a turn (ISO 7975:2019, open-loop test method).

From steady circular driving (radius 100 m, lateral acceleration 5 m/s^2 by default, solved
directly as a steady state) the brakes are applied at a family of constant decelerations with
the steering wheel held. Metrics at the standard times t_n after brake onset (ISO 7975 uses
t_n = 1 s; 0.5 s shown as well): yaw-rate ratio r(t_n)/r_0 and lateral-acceleration ratio
a_y(t_n)/a_y,0 to the unbraked values at onset, sideslip angle and its change from onset, path
deviation from the unbraked circle (radial, positive towards the centre: the car tightens its
line), and the mean deceleration up to t_n.

**The car as equipped** (ISO 7975 tests a car with its brake system, and reports against the
deceleration actually reached): the driver's command goes through the chassis controllers of
vehicle.controls (``brakes``: fixed split, proportioning valve, EBD or ABS, vehicle.brakes;
``esc``, vehicle.esc; the open differential and the engine's drag, vehicle.driveline).

* **Deceleration demand** (``deceleration_source=brakes``): at brake onset the driver releases
  the throttle and asks for the deceleration a, both over ``brake_ramp_s``; the pedal
  controller is the feedforward of vehicle.brakes (the pressure for m a less the aerodynamic
  and rolling resistance) plus a feedback on the speed, a_cmd = max(a s(t) + k (V - V_ref(t)),
  0), V_ref the speed the demanded profile a s(t) gives from the speed at onset, k =
  ``pedal_feedback_gain_1_per_s`` (30 1/s: the error settles within about 0.1 s; the
  feedforward alone misses the tyres' cornering drag, about 0.2 m/s^2 here, and the lag of
  the feedback leaves the reached deceleration at most about 1 % above the demand). Below the tyres'
  limit the car reaches the demand; beyond it the brake system decides (a fixed split locks a
  wheel, ABS holds the slip near its target). A zero demand is the unbraked reference: the
  throttle stays and the circle continues.
* **Reported**: ``deceleration_reached_m_s2``, the mean deceleration (from the speed) over the
  fully developed part [onset + brake_ramp_s, onset + 1 s], and its ratio to the demand;
  ``max_yaw_rate_ratio`` and ``max_sideslip_angle_deg`` over the record after onset (a spin
  shows there), ``min_slip_ratio`` (the lowest of the four wheels' slip ratios; -1 = locked) and
  ``wheel_locked`` (below LOCKED_SLIP_RATIO = -0.5 at any time).
* **Lift-off** (``deceleration_source=lift_off``, one run tagged ``lift_off``): the throttle is
  released over brake_ramp_s and the engine's drag alone decelerates (closed throttle in gear,
  vehicle.driveline); the brakes stay off (ESC, if on, may still brake single wheels).
* ``relaxation`` (default on): the transient tyre (vehicle.relaxation); each tyre's forces lag
  its slip over its relaxation length (sigma/V, 5-30 ms at 80 km/h), which matters for an ABS
  cycle; off: the forces follow the slip at once. ``chassis``/``roll`` as in the other
  manoeuvres (the car's kinematics and compliance, or ``rigid``).
* ``esc`` is off by default: ISO 7975 evaluates the brake system (with esc=on the response is
  the yaw controller's). ``compare_brakes`` runs a second brake system at the same
  decelerations beside ``brakes`` (the gallery: fixed beside ABS); its metric keys are
  prefixed ``brakes_<system>.``, its columns ``brakes_<system>_``.
* **The single-track** (model=single_track) has no wheel speeds: its slip follows the force
  command up to the tyre's peak, an ideal ABS per axle, so it runs brakes=abs only and no ESC
  (vehicle.controls.AxleForceControls; other settings give a one-line error, and a
  ``compare_brakes`` system is left out with a note).

The comparison the paper motivates: the same manoeuvre with the 1987 combined-slip model
(``mf87``) and with the tyre's own pure-slip curves combined by a plain friction ellipse
(``ellipse``, tyre.with_combination("ellipse")), side by side.
"""

from __future__ import annotations

import math

import numpy as np
import tyre
import vehicle
from vehicle import VehicleError, steady_state

from vehicle import controls as vc

from scenarios.analysis import metrics as mx
from scenarios.errors import ScenarioError
from scenarios.registry import (CHASSIS, MODEL, RELAXATION, ROLL, Parameter, ScenarioResult,
                                scenario, vehicle_model)
from scenarios.analysis.steady_state_solver import SteadyStateSolver

DEG = 180.0 / math.pi
BRAKE_SYSTEMS = ("fixed", "proportioning", "ebd", "abs")
LOCKED_SLIP_RATIO = -0.5          # a wheel below -50 % slip counts as locked
STANDARD_TIMES_S = (0.5, 1.0)
CORNERS = ("fl", "fr", "rl", "rr")

LAWS = Parameter("combined_slip", "both", "-",
                 "combined-slip law: the paper's (mf87), a friction ellipse on its pure-slip "
                 "curves (ellipse), or both side by side", choices=("both", "mf87", "ellipse"))


def key_number(value: float) -> str:
    return f"{value:g}".replace(".", "_").replace("-", "minus_")


def initial_circle(m, radius_m, lateral_acceleration_m_s2, sign):
    """The steady state (vehicle.steady_state) on the circle of radius_m [m] with the given
    lateral acceleration [m/s^2]: the speed from the ISO 4138 constant-radius branch, then the
    exact point; sign < 0 gives the right-hand circle (from the mirror image as the guess)."""
    curve = SteadyStateSolver(m).constant_radius(
        radius_m, maximum_m_s2=abs(lateral_acceleration_m_s2) + 0.5)
    ay = curve["lateral_acceleration_m_s2"]
    if ay.max() < abs(lateral_acceleration_m_s2):
        raise ScenarioError(f"lateral acceleration {lateral_acceleration_m_s2:g} m/s^2 is not "
                            f"reachable on a {radius_m:g} m circle (limit {ay.max():.3g} m/s^2); "
                            f"expected a smaller value")
    # the centripetal target on the branch: solve exactly at the interpolated speed
    speed = float(np.interp(abs(lateral_acceleration_m_s2), ay, curve["speed_m_s"]))
    index = int(np.searchsorted(ay, abs(lateral_acceleration_m_s2)))
    try:
        state = steady_state.solve(m, speed, "radius", radius_m,
                                   guess=curve.states[min(index, len(curve) - 1)])
        if sign < 0:
            state = steady_state.solve(m, speed, "radius", -radius_m,
                                       guess=mirror_unknowns(m, state.unknowns(m)))
    except VehicleError as error:
        raise ScenarioError(f"no steady state on the {radius_m:g} m circle at {speed:.3g} m/s "
                            f"({error})") from None
    return state


def mirror_unknowns(m, z):
    """The steady-state unknowns z (vehicle.steady_state.unknowns) of the mirror image, as a
    guess: lateral velocity, yaw rate and steer change sign (the left and right wheel speeds
    would swap; they differ little, Newton corrects them)."""
    layout = steady_state.unknowns(m)
    mirrored = np.array(z, dtype=float)
    mirrored[list(layout.indices("vy_m_s", "yaw_rate_rad_s", "steer_angle_rad"))] *= -1.0
    return mirrored


def circle_of(state):
    """Centre (world, the car at the origin heading along x) and signed radius of the path."""
    beta = state.outputs["sideslip_angle_rad"]
    radius = state.outputs["speed_m_s"] / state.outputs["yaw_rate_rad_s"]   # signed
    heading = beta                                                           # yaw angle 0
    return -radius * math.sin(heading), radius * math.cos(heading), radius


def brake_share(t, onset_s, ramp_s):
    """The share of the demand built up at time t [s]: 0 before onset, a ramp over ramp_s."""
    return min(max((t - onset_s) / ramp_s, 0.0), 1.0)


def reference_speed(t, speed_m_s, deceleration_m_s2, onset_s, ramp_s):
    """V_ref(t) [m/s]: the speed the demanded profile a s(t) gives from speed_m_s at onset."""
    tau = t - onset_s
    if tau <= 0.0:
        return speed_m_s
    if tau <= ramp_s:
        return speed_m_s - deceleration_m_s2 * tau * tau / (2.0 * ramp_s)
    return speed_m_s - deceleration_m_s2 * (tau - 0.5 * ramp_s)


def driver(m, controls, state, deceleration_m_s2, p):
    """controller(t, x) -> u: the steer held, the throttle and the pedal (module docstring)."""
    s = m.states
    steer = float(state.steer_angle_rad)
    throttle = float(state.longitudinal_force_n)
    speed0 = float(state.outputs["speed_m_s"])
    onset, ramp, gain = p.steady_before_s, p.brake_ramp_s, p.pedal_feedback_gain_1_per_s
    if p.deceleration_source == "lift_off":
        def command(t, x):
            share = brake_share(t, onset, ramp)
            return vc.DriverCommand(steer_angle_rad=steer,
                                    longitudinal_force_n=throttle * (1.0 - share),
                                    lift_off=share)
    elif deceleration_m_s2 == 0.0:
        held = vc.DriverCommand(steer_angle_rad=steer, longitudinal_force_n=throttle)

        def command(t, x):
            return held
    else:
        def command(t, x):
            share = brake_share(t, onset, ramp)
            demand = 0.0
            if share > 0.0:
                speed = math.hypot(x[s.vx_m_s], x[s.vy_m_s])
                error = speed - reference_speed(t, speed0, deceleration_m_s2, onset, ramp)
                demand = max(deceleration_m_s2 * share + gain * error, 0.0)
            return vc.DriverCommand(steer_angle_rad=steer,
                                    longitudinal_force_n=throttle * (1.0 - share),
                                    deceleration_m_s2=demand)
    return lambda t, x: controls(np.asarray(x, dtype=float), command(t, x))


def chassis_controls(m, p, brakes):
    """vehicle.controls.chassis of model m; ScenarioError (one line) for what m cannot run."""
    try:
        return vc.chassis(m, brakes=brakes, esc=p.esc == "on")
    except VehicleError as error:
        raise ScenarioError(f"brakes={brakes}, esc={p.esc} with model={p.model}: "
                            f"{error}") from None


def run_family(m, state, controls, p):
    """The family of runs from the steady circle ``state`` of model m with the controls:
    [(demand or None for lift-off, columns, circle, status, message)]."""
    circle = circle_of(state)
    t_end = p.steady_before_s + p.duration_s
    demands = (None,) if p.deceleration_source == "lift_off" else p.decelerations_m_s2
    members = []
    for decel in demands:
        controller = driver(m, controls, state, 0.0 if decel is None else decel, p)
        samples = int(round(t_end / p.sample_time_s)) + 1
        result = vehicle.simulate(m, state.x.copy(), t_end, controller,
                                  t_eval=np.linspace(0.0, t_end, samples),
                                  max_step=p.sample_time_s)
        columns = {k: np.asarray(v) for k, v in result.to_columns().items()}
        columns["lowest_slip_ratio"] = np.min([columns[f"slip_ratio_{c}"] for c in CORNERS],
                                              axis=0)
        columns["deceleration_m_s2"] = -np.gradient(columns["speed_m_s"], columns["time_s"])
        members.append((decel, columns, circle, result.status, result.message))
    return members


def member_metrics(columns, onset, ramp, state, circle, standard_times, status, demand):
    t = columns["time_s"]
    values = {}
    r0 = state.outputs["yaw_rate_rad_s"]
    ay0 = state.outputs["lateral_acceleration_m_s2"]
    beta0 = state.outputs["sideslip_angle_rad"]
    cx, cy, radius = circle
    for tn in standard_times:
        when = onset + tn
        tag = key_number(tn)
        if status != "success" and when > t[-1]:
            for name in ("yaw_rate_ratio", "lateral_acceleration_ratio"):
                values[f"{name}_at_{tag}_s"] = None
            continue
        r = mx.value_at(t, columns["yaw_rate_rad_s"], when)
        ay = mx.value_at(t, columns["lateral_acceleration_m_s2"], when)
        beta = mx.value_at(t, columns["sideslip_angle_rad"], when)
        x = mx.value_at(t, columns["x_m"], when)
        y = mx.value_at(t, columns["y_m"], when)
        vx0 = mx.value_at(t, columns["speed_m_s"], onset)
        v = mx.value_at(t, columns["speed_m_s"], when)
        values[f"yaw_rate_ratio_at_{tag}_s"] = r / r0
        values[f"lateral_acceleration_ratio_at_{tag}_s"] = ay / ay0
        values[f"sideslip_angle_at_{tag}_s_deg"] = beta * DEG
        values[f"sideslip_change_at_{tag}_s_deg"] = (beta - beta0) * DEG
        values[f"path_deviation_at_{tag}_s_m"] = abs(radius) - math.hypot(x - cx, y - cy)
        values[f"mean_deceleration_to_{tag}_s_m_s2"] = (vx0 - v) / tn
    # the deceleration reached: fully developed part of the record up to t_n = 1 s
    begin, end = onset + ramp, onset + 1.0
    reached = None
    if ramp < 0.9 and end <= t[-1]:
        reached = (mx.value_at(t, columns["speed_m_s"], begin)
                   - mx.value_at(t, columns["speed_m_s"], end)) / (end - begin)
    values["deceleration_demanded_m_s2"] = demand
    values["deceleration_reached_m_s2"] = reached
    values["deceleration_reached_ratio"] = (reached / demand if reached is not None and demand
                                            else None)
    after = t >= onset
    values["max_yaw_rate_ratio"] = float(np.max(columns["yaw_rate_rad_s"][after] / r0))
    values["max_sideslip_angle_deg"] = float(np.max(np.abs(columns["sideslip_angle_rad"][after])
                                                    )) * DEG
    lowest = float(np.min(columns["lowest_slip_ratio"]))
    values["min_slip_ratio"] = lowest
    values["wheel_locked"] = bool(lowest < LOCKED_SLIP_RATIO)
    return values


def member_tag(demand):
    return "lift_off" if demand is None else f"deceleration_{key_number(demand)}_m_s2"


HISTORY_KEYS = ("time_s", "x_m", "y_m", "speed_m_s", "yaw_rate_rad_s",
                "lateral_acceleration_m_s2", "longitudinal_acceleration_m_s2",
                "sideslip_angle_rad", "deceleration_m_s2", "lowest_slip_ratio")


@scenario("braking_in_turn",
          "ISO 7975 braking in a turn: yaw-rate/a_y ratios, sideslip, path deviation, deceleration "
          "reached; brake systems (fixed vs ABS), MF87 vs friction ellipse",
          parameters=(
              Parameter("radius_m", 100.0, "m", "radius of the initial circle", 1.0, 10000.0),
              Parameter("lateral_acceleration_m_s2", 5.0, "m/s^2",
                        "lateral acceleration of the initial circle", 0.5, 15.0),
              Parameter("decelerations_m_s2", (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0), "m/s^2",
                        "the family of demanded decelerations", 0.0, 15.0),
              Parameter("brake_ramp_s", 0.2, "s", "time for the demand to build up (and the "
                        "throttle to close)", 0.01, 2.0),
              Parameter("steady_before_s", 0.5, "s", "steady circling before brake onset",
                        0.1, 5.0),
              Parameter("duration_s", 2.0, "s", "record after brake onset", 1.05, 10.0),
              Parameter("sample_time_s", 0.01, "s", "output sample interval (and largest "
                        "integration step)", 0.0005, 0.05),
              Parameter("turn_direction", "left", "-", "direction of the turn",
                        choices=("left", "right")),
              Parameter("brakes", "abs", "-", "brake system (vehicle.brakes); the single track: "
                        "abs only", choices=BRAKE_SYSTEMS),
              Parameter("compare_brakes", "fixed", "-", "a second brake system run beside "
                        "brakes at the same decelerations, or none",
                        choices=("none",) + BRAKE_SYSTEMS),
              Parameter("esc", "off", "-", "yaw-rate ESC (off: ISO 7975 tests the brake "
                        "system)", choices=("on", "off")),
              Parameter("deceleration_source", "brakes", "-", "what decelerates: the brakes at "
                        "each demanded deceleration, or throttle lift-off (engine drag, one run)",
                        choices=("brakes", "lift_off")),
              Parameter("pedal_feedback_gain_1_per_s", 30.0, "1/s", "speed feedback of the "
                        "pedal controller (0: the feedforward alone)", 0.0, 100.0),
              MODEL, LAWS, CHASSIS, ROLL, RELAXATION))
def braking_in_turn(setup, p):
    params = setup.parameters()
    wheelbase = params.wheelbase_m
    if p.radius_m < wheelbase:
        raise ScenarioError(f"parameter radius_m = {p.radius_m:g} m is below the wheelbase "
                            f"{wheelbase:g} m; expected a radius in [{wheelbase:g}, 10000] m")
    laws = ("mf87", "ellipse") if p.combined_slip == "both" else (p.combined_slip,)
    notes = []
    systems = [p.brakes]
    if p.compare_brakes not in ("none", p.brakes):
        if p.deceleration_source == "lift_off":
            notes.append(f"no {p.compare_brakes} comparison: lift-off does not use the brakes")
        elif p.model != "two_track":
            notes.append(f"no {p.compare_brakes}-brake comparison: the {p.model} has no wheel "
                         f"speeds (brakes=abs only)")
        else:
            systems.append(p.compare_brakes)
    chassis_controls(vehicle_model(params, p.model, p.chassis, p.roll, p.relaxation), p,
                     p.brakes)                                  # a bad choice fails first
    sign = 1.0 if p.turn_direction == "left" else -1.0
    metrics, columns, panels, cases = {}, {}, {}, {}
    for law in laws:
        try:
            fitted = setup.parameters(law)
        except tyre.TyreError as error:    # a tyre without this combination law
            if p.combined_slip == "both" and law == "ellipse":
                notes.append(f"no friction-ellipse family: {error}")
                continue
            raise
        m = vehicle_model(fitted, p.model, p.chassis, p.roll, p.relaxation)
        state = initial_circle(m, p.radius_m, p.lateral_acceleration_m_s2, sign)
        prefix = "" if law == laws[0] else f"{law}_"
        metrics[f"{prefix}initial_speed_m_s"] = state.outputs["speed_m_s"]
        metrics[f"{prefix}initial_yaw_rate_rad_s"] = state.outputs["yaw_rate_rad_s"]
        metrics[f"{prefix}initial_steer_angle_deg"] = state.steer_angle_rad * DEG
        metrics[f"{prefix}initial_steering_wheel_angle_deg"] = (state.steer_angle_rad * DEG
                                                                * m.steering_ratio)
        for system in systems:
            members = run_family(m, state, chassis_controls(m, p, system), p)
            brake_prefix = "" if system == systems[0] else f"brakes_{system}."
            column_prefix = "" if system == systems[0] else f"brakes_{system}_"
            family = panels.setdefault(system, {}).setdefault(law, [])
            for demand, member, circle, status, message in members:
                values = member_metrics(member, p.steady_before_s, p.brake_ramp_s, state,
                                        circle, STANDARD_TIMES_S, status, demand)
                tag = member_tag(demand)
                for key, value in values.items():
                    metrics[f"{brake_prefix}{prefix}{tag}.{key}"] = value
                if status != "success":
                    notes.append(f"{system} brakes, {law} {tag}: integration {status}: "
                                 f"{message}")
                cases[f"{column_prefix}{law}_{tag}_"] = {"brakes": system, "combined_slip": law,
                                                         "demanded_deceleration_m_s2":
                                                         None if demand is None else float(demand)}
                for key in HISTORY_KEYS:
                    columns[f"{column_prefix}{law}_{tag}_{key}"] = member[key]
                family.append((demand, member, circle, values))
    if not panels:
        raise ScenarioError("no braking-in-turn family could be run")
    what = ("throttle lift-off (engine drag)" if p.deceleration_source == "lift_off"
            else "brakes at the demanded deceleration")
    title = (f"Braking in a turn (ISO 7975), {params.name}, {p.model}, {p.chassis} chassis, "
             f"ESC {p.esc}:\nR = "
             f"{p.radius_m:g} m, a_y = {p.lateral_acceleration_m_s2:g} m/s², steer held, "
             f"{what} from t = 0")
    return ScenarioResult(metrics, columns, figure(panels, title, p), notes=notes, cases=cases)


# ---------------------------------------------------------------------- the figure

SYSTEM_NAMES = {"fixed": "fixed split", "proportioning": "proportioning valve", "ebd": "EBD",
                "abs": "ABS"}
LAW_STYLES = {"mf87": ("-", "MF87 combined slip (paper)"),
              "ellipse": ("--", "friction ellipse on pure slip")}
SYSTEM_MARKS = {"fixed": ("s", "C3"), "proportioning": ("^", "C2"), "ebd": ("D", "C1"),
                "abs": ("o", "C0")}


def figure(panels, title, p):
    """One column of time histories per brake system (the same y-limits across a row), a
    summary row against the deceleration reached, one legend for the figure."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    systems = sorted(panels, key=BRAKE_SYSTEMS.index)      # fixed left of ABS
    onset, ramp = p.steady_before_s, p.brake_ramp_s
    lift_off = p.deceleration_source == "lift_off"

    def name(system):
        return "throttle lift-off, brakes off" if lift_off else f"{SYSTEM_NAMES[system]} brakes"
    demands = [d for d, *_ in next(iter(panels[systems[0]].values()))]
    colours = dict(zip(demands, plt.cm.plasma(np.linspace(0.0, 0.85, len(demands)))))
    width = 6.3 * max(len(systems), 2)
    fig = plt.figure(figsize=(width, 17.5))
    grid = fig.add_gridspec(5, 2 * len(systems), height_ratios=(1, 1, 1, 1, 1.15))
    fig.suptitle(title, fontsize=12, y=0.995)
    rows = (("yaw_rate_rad_s", DEG, "yaw rate [deg/s]"),
            ("sideslip_angle_rad", DEG, "sideslip angle at CG [deg]"),
            ("deceleration_m_s2", 1.0, "deceleration -dV/dt [m/s²]"),
            ("lowest_slip_ratio", 1.0, "lowest wheel slip ratio [-]"))
    axes = np.empty((len(rows), len(systems)), dtype=object)
    for j, system in enumerate(systems):
        for i, (key, scale, label) in enumerate(rows):
            share = {} if i == 0 and j == 0 else {"sharex": axes[0, 0]}
            if j > 0:
                share["sharey"] = axes[i, 0]
            ax = fig.add_subplot(grid[i, 2 * j:2 * j + 2], **share)
            axes[i, j] = ax
            for law, family in panels[system].items():
                style = LAW_STYLES[law][0]
                for demand, columns, _, _ in family:
                    after = columns["time_s"] >= onset - 0.2
                    ax.plot(columns["time_s"][after] - onset, columns[key][after] * scale,
                            color=colours[demand], ls=style, lw=1.5)
            if key == "deceleration_m_s2" and not lift_off:
                tau = np.linspace(-0.2, p.duration_s, 200)
                for demand in demands:
                    ax.plot(tau, demand * np.clip(tau / ramp, 0.0, 1.0), color=colours[demand],
                            ls=":", lw=1.0)
            if key == "lowest_slip_ratio":
                ax.axhline(LOCKED_SLIP_RATIO, color="0.4", lw=0.8, ls="-.")
                ax.text(p.duration_s, LOCKED_SLIP_RATIO, "locked below ", ha="right",
                        va="bottom", fontsize=8, color="0.3")
            for tn in STANDARD_TIMES_S:
                ax.axvline(tn, color="0.55", lw=0.7, ls="--")
            ax.set_xlabel("time after brake onset [s]")
            ax.set_ylabel(label)
            ax.set_title(f"{name(system)}: {label.split(' [')[0]}", fontsize=10)
            ax.grid(True, alpha=0.35)
    # the summary against the deceleration reached (ISO 7975's presentation)
    summary = (("yaw_rate_ratio_at_1_s", "yaw-rate ratio r(1 s)/r0 [-]"),
               ("path_deviation_at_1_s_m", "path deviation at 1 s [m] (> 0: inwards)"))
    half = len(systems)
    for k, (key, label) in enumerate(summary):
        ax = fig.add_subplot(grid[4, k * half:(k + 1) * half])
        for system in systems:
            marker, colour = SYSTEM_MARKS[system]
            for law, family in panels[system].items():
                x = [v["deceleration_reached_m_s2"] for *_, v in family]
                y = [v[key] for *_, v in family]
                ok = [a is not None and b is not None for a, b in zip(x, y)]
                ax.plot([a for a, o in zip(x, ok) if o], [b for b, o in zip(y, ok) if o],
                        color=colour, marker=marker, ls=LAW_STYLES[law][0], lw=1.4, ms=6)
        ax.set_xlabel("deceleration reached, onset + ramp to 1 s [m/s²]")
        ax.set_ylabel(label)
        ax.set_title(f"ISO 7975 summary: {label.split(' [')[0]}", fontsize=10)
        ax.grid(True, alpha=0.35)
    handles = []
    if not lift_off:
        handles += [Line2D([], [], color=colours[d], lw=2.2, label=f"{d:g} m/s² demanded")
                    for d in demands]
        handles.append(Line2D([], [], color="0.3", ls=":", lw=1.2,
                              label="demanded profile (dotted)"))
    else:
        handles.append(Line2D([], [], color=colours[demands[0]], lw=2.2,
                              label="throttle lift-off"))
    laws = list(dict.fromkeys(law for s in systems for law in panels[s]))
    handles += [Line2D([], [], color="k", ls=LAW_STYLES[law][0], lw=1.5,
                       label=LAW_STYLES[law][1]) for law in laws]
    handles += [Line2D([], [], color=SYSTEM_MARKS[system][1], marker=SYSTEM_MARKS[system][0],
                       ls="none", ms=7, label=f"{name(system)} (summary)")
                for system in systems]
    fig.legend(handles=handles, loc="upper center", ncol=min(len(handles), 6), fontsize=9,
               bbox_to_anchor=(0.5, 0.966), frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.935))
    return fig
