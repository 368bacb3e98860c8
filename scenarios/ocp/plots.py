"""Plots of :class:`scenarios.ocp.OCPResult`: path on the road, speed, slip angles, g-g diagram,
tyre-force utilisation and the controls. Any number of results overlay (a study)."""

from __future__ import annotations

import numpy as np
from vehicle import GRAVITY_M_S2   # the g of the g-g diagram's axes (standard gravity)


def _first(result, *names):
    for name in names:
        if name in result.states:
            return result.states[name]
    return None


def figure(results, labels=None, title="Minimum-time corner", speed_state="longitudinal_velocity_m_s",
           offset_state="lateral_offset_m"):
    """A 2 x 4 figure; ``results`` is one OCPResult or a list of them (same road)."""
    import matplotlib.pyplot as plt

    if not isinstance(results, (list, tuple)):
        results = [results]
    labels = labels or [f"{r.model_name}: T = {r.manoeuvre_time_s:.4f} s" for r in results]
    road = results[0].road
    fig, axes = plt.subplots(2, 4, figsize=(21, 9.5))
    ax_path, ax_offset, ax_speed, ax_slip = axes[0]
    ax_gg, ax_use, ax_ctrl, ax_time = axes[1]

    s_fine = np.linspace(0.0, road.length_m, 600)
    for offset, style, name in ((0.0, "k-.", "centre line"),
                                (road.width_m / 2, "k-", "road edge"),
                                (-road.width_m / 2, "k-", None),
                                (road.lateral_limit_m, "k:", "CG limit |n|"),
                                (-road.lateral_limit_m, "k:", None)):
        x, y = road.global_path(s_fine, offset)
        ax_path.plot(x, y, style, lw=0.8, label=name)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (result, label) in enumerate(zip(results, labels)):
        c = colours[i % len(colours)]
        n = _first(result, offset_state)
        x, y = road.global_path(result.s_m, n)
        ax_path.plot(x, y, color=c, lw=1.6, label=label)
        ax_offset.plot(result.s_m, n, color=c, lw=1.4, label=label)
        ax_time.plot(result.s_m, result.time_s, color=c, lw=1.4, label=label)
        speed = result.outputs.get("speed_m_s")
        ax_speed.plot(result.s_points_m, speed, color=c, lw=1.4, label=label)
        ax_slip.plot(result.s_points_m, result.outputs["slip_angle_front_rad"], color=c, lw=1.4,
                     label=f"front, {label}" if len(results) > 1 else "front axle")
        ax_slip.plot(result.s_points_m, result.outputs["slip_angle_rear_rad"], color=c, lw=1.4,
                     ls="--", label=f"rear, {label}" if len(results) > 1 else "rear axle")
        ax_gg.plot(result.outputs["lateral_acceleration_m_s2"] / GRAVITY_M_S2,
                   result.outputs["longitudinal_acceleration_m_s2"] / GRAVITY_M_S2, ".", ms=3,
                   color=c, label=label)
        ax_use.plot(result.s_points_m, result.outputs["friction_utilisation_front"], color=c,
                    lw=1.4, label=f"front, {label}" if len(results) > 1 else "front axle")
        ax_use.plot(result.s_points_m, result.outputs["friction_utilisation_rear"], color=c,
                    lw=1.4, ls="--", label=f"rear, {label}" if len(results) > 1 else "rear axle")
        if "power_fraction" in result.outputs and len(results) == 1:
            ax_use.plot(result.s_points_m, result.outputs["power_fraction"], color="0.5", lw=1.0,
                        ls=":", label="power Fx vx / Pmax")
        steer = result.states.get("steer_angle_rad")
        if steer is not None:
            ax_ctrl.plot(result.s_m, np.degrees(steer), color=c, lw=1.4,
                         label=f"steer, {label}" if len(results) > 1 else "road-wheel steer angle")
        force = result.controls.get("longitudinal_force_n")
        if force is not None:
            twin = getattr(ax_ctrl, "_force_twin", None)
            if twin is None:
                twin = ax_ctrl.twinx()
                ax_ctrl._force_twin = twin
                twin.set_ylabel("longitudinal force command Fx [kN] (dashed)")
            twin.step(result.s_m[:-1], force / 1000.0, where="post", color=c, lw=1.0, ls="--")

    _decorate(axes, road)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _decorate(axes, road):
    """Labels, titles, legends and the road's segment edges of figure()'s 2 x 4 axes."""
    ax_path, ax_offset, ax_speed, ax_slip = axes[0]
    ax_gg, ax_use, ax_ctrl, ax_time = axes[1]
    ax_path.set_aspect("equal")
    ax_path.set_xlabel("global x [m]")
    ax_path.set_ylabel("global y [m]")
    ax_path.set_title("path on the road")
    ax_path.legend(fontsize=7, loc="upper left")
    edges = np.cumsum(road.segment_lengths_m)[:-1]
    ax_offset.axhline(road.lateral_limit_m, color="k", ls=":", lw=0.8, label="CG limit")
    ax_offset.axhline(-road.lateral_limit_m, color="k", ls=":", lw=0.8)
    _label(ax_offset, "lateral offset n (left of centre line +) [m]",
           "line: lateral offset from the centre line")
    _label(ax_time, "time [s]", "elapsed time")
    for ax in (ax_offset, ax_speed, ax_slip, ax_use, ax_ctrl, ax_time):
        for edge in edges:
            ax.axvline(edge, color="0.7", lw=0.8, ls=":")
        ax.set_xlabel("arc length along the centre line s [m]")
        ax.grid(alpha=0.3)
    _label(ax_speed, "speed [m/s]", "speed (dotted lines: arc start and end)")
    _label(ax_slip, "slip angle [rad]", "axle slip angles")
    ax_gg.set_xlabel("lateral acceleration ay [g]")
    ax_gg.set_ylabel("longitudinal acceleration ax [g]")
    ax_gg.set_title("g-g diagram (collocation points)")
    ax_gg.set_aspect("equal", adjustable="datalim")
    ax_gg.grid(alpha=0.3)
    ax_gg.legend(fontsize=7)
    ax_use.set_ylabel("utilisation |F| / peak force [-]")
    ax_use.set_title("tyre-force utilisation (peak: mu Fz, or the tyre's pure Fy peak)",
                     fontsize=10)
    ax_use.set_ylim(bottom=0.0)
    ax_use.legend(fontsize=7, loc="lower left")
    ax_ctrl.set_ylabel("road-wheel steer angle [deg] (solid)")
    ax_ctrl.set_title("controls")
    ax_ctrl.legend(fontsize=7, loc="upper right")


def _label(ax, ylabel: str, title: str):
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7)


def sweep_figure(rows, parameter: str, symbol: str, unit: str, title: str):
    """A sweep (scenarios.ocp.studies.sweep rows): the manoeuvre time and the minimum and exit
    speeds against the swept value, the solver's iterations and time per solve; failed solves
    marked and listed in the legend."""
    import matplotlib.pyplot as plt

    value = np.array([float(r["value"]) for r in rows])
    ok = np.array([str(r["success"]) == "True" for r in rows])
    T = np.array([float(r["manoeuvre_time_s"]) for r in rows])
    iterations = np.array([float(r["solver_iteration_count"]) for r in rows])
    seconds = np.array([float(r["solve_time_s"]) for r in rows])
    vmin = np.array([float(r["minimum_speed_m_s"]) for r in rows])
    vexit = np.array([float(r["exit_speed_m_s"]) for r in rows])
    axis = f"{symbol} ({parameter}) [{unit}]"
    fig, (ax_t, ax_v, ax_s) = plt.subplots(1, 3, figsize=(17, 5.2))
    ax_t.plot(value[ok], T[ok], "o-", color="C0", label="optimal manoeuvre time T")
    if (~ok).any():
        ax_t.plot(value[~ok], T[~ok], "x", color="C3", ms=9,
                  label=f"solver failed ({(~ok).sum()}): last iterate")
    ax_t.set_xlabel(axis)
    ax_t.set_ylabel("manoeuvre time T [s]")
    ax_t.set_title("minimum time through the corner")
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize=8)
    ax_v.plot(value[ok], vmin[ok], "o-", color="C1", label="minimum speed (in the arc)")
    ax_v.plot(value[ok], vexit[ok], "s-", color="C2", label="exit speed (s = 139.3 m)")
    ax_v.set_xlabel(axis)
    ax_v.set_ylabel("longitudinal speed vx [m/s]")
    ax_v.set_title("speeds of the optimal run")
    ax_v.grid(alpha=0.3)
    ax_v.legend(fontsize=8)
    ax_s.bar(value, iterations, width=0.6 * (np.ptp(value) / max(len(value) - 1, 1) or 1.0),
             color=np.where(ok, "C0", "C3"), alpha=0.6, label="IPOPT iterations (bars)")
    ax_s.set_xlabel(axis)
    ax_s.set_ylabel("iterations per solve")
    ax_s.set_title("solver effort per value")
    twin = ax_s.twinx()
    twin.plot(value, seconds, "k.-", label="solve time [s] (line)")
    twin.set_ylabel("solve time per value [s]")
    twin.set_ylim(bottom=0.0)
    handles = ax_s.get_legend_handles_labels()[0] + twin.get_legend_handles_labels()[0]
    ax_s.legend(handles, [h.get_label() for h in handles], fontsize=8, loc="lower right")
    fig.suptitle(title)
    fig.tight_layout()
    return fig
