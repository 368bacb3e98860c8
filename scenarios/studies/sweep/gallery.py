"""Gallery scenario ``sweep_cornering_stiffness``: a grid of front x rear cornering-stiffness
factors run as a sweep (batch step steer), with the exact understeer gradient of each pair."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
from vehicle import GRAVITY_M_S2

from scenarios.errors import ScenarioError
from scenarios.registry import Parameter, ScenarioResult, scenario
from scenarios.studies.sweep.cases import base_parameters
from scenarios.studies.sweep.engine import run
from scenarios.studies.sweep.plots import filled_map
from scenarios.studies.sweep.spec import parse_spec

__all__ = ["sweep_cornering_stiffness"]


@scenario("sweep_cornering_stiffness",
          "grid sweep of front x rear cornering-stiffness factors: understeer gradient and "
          "yaw-rate response time maps with the neutral-steer line",
          parameters=(Parameter("model", "single_track", "-", "vehicle model",
                                choices=("single_track", "two_track")),
                      Parameter("count", 9, "-", "grid levels per axle", low=2, high=41),
                      Parameter("low_factor", 0.6, "-", "lowest cornering-stiffness factor",
                                low=0.2, high=1.0),
                      Parameter("high_factor", 1.4, "-", "highest cornering-stiffness factor",
                                low=1.0, high=3.0),
                      Parameter("speed_m_s", 80.0 / 3.6, "m/s", "test speed", low=5.0,
                                high=60.0),
                      Parameter("duration_s", 4.0, "s", "step-steer duration (from t = 0)",
                                low=0.5, high=20.0)))
def sweep_cornering_stiffness(setup, parameters):
    """The step steer runs as a sweep (:func:`run`, one batch per chunk); the understeer
    gradient is the exact linear-range value of the steady-state equations (1 m/s^2)."""
    # imported here, not at the top: the gallery lists sensitivity's scenario after this one
    from scenarios.studies import sensitivity
    spec = parse_spec(_spec_data(setup, parameters), "sweep_cornering_stiffness")
    p = base_parameters(spec)
    with tempfile.TemporaryDirectory() as folder:
        table = run(spec, folder, workers=1, progress=False)
    equations = sensitivity.cached_equations(p, parameters.model, NAMES, parameters.speed_m_s)
    theta = np.stack([table.columns[n] for n in NAMES])
    z, ok, _ = equations.solve(1.0, theta)
    h, _ = equations.metrics(z, 1.0, theta)
    understeer = np.where(ok, h[0] * math.degrees(1.0) * GRAVITY_M_S2, np.nan)
    table.columns["understeer_gradient_deg_per_g"] = understeer
    fig = _maps(table, p.name, parameters)
    centre = int(np.argmin(np.abs(table.columns[NAMES[0]] - 1) + np.abs(table.columns[NAMES[1]]
                                                                        - 1)))
    metrics = {"case_count": len(table), "failed_case_count": int(table.failed().sum()),
               "understeer_gradient_deg_per_g_at_shipped_tyres": float(understeer[centre]),
               "yaw_rate_response_time_s_at_shipped_tyres":
                   float(table.columns["yaw_rate_response_time_s"][centre]),
               "oversteering_case_count": int(np.sum(understeer < 0))}
    columns = {k: v for k, v in table.columns.items()}
    return ScenarioResult(metrics=metrics, columns=columns, figure=fig,
                          inputs={"spec": spec.to_dict()})


NAMES = ("front.cornering_stiffness", "rear.cornering_stiffness")


def _spec_data(setup, parameters) -> dict:
    """The sweep spec (as parsed TOML) of the scenario's setup and parameters. A spec names its
    vehicle and tyres, so the setup's must be names or file paths."""
    front_name, rear_name = setup.axle_tyres()
    vehicle = "midsize_sedan" if setup.vehicle is None else setup.vehicle  # Setup's default
    for what, value in (("vehicle", vehicle), ("front tyre", front_name),
                        ("rear tyre", rear_name)):
        if value is not None and not isinstance(value, (str, Path)):
            raise ScenarioError(f"sweep_cornering_stiffness needs the {what} as a shipped name "
                                f"or a file path (a sweep spec names it); got "
                                f"{type(value).__name__}")
    return {"sweep": {"name": "sweep_cornering_stiffness", "scenario": "step_steer",
                      "model": parameters.model, "vehicle": str(vehicle),
                      "front_tyre": str(front_name or "vehicle"),
                      "rear_tyre": str(rear_name or "vehicle"), "chunk_size": 1000},
            "settings": {"speed_m_s": parameters.speed_m_s, "duration_s": parameters.duration_s,
                         "time_step_s": 0.005},
            "parameter": [{"name": n, "low": parameters.low_factor,
                           "high": parameters.high_factor, "count": parameters.count}
                          for n in NAMES]}


def _maps(table, vehicle_name: str, parameters):
    """Understeer gradient and yaw-rate response time over the front x rear grid, with the
    neutral-steer line."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    levels = np.unique(table.columns[NAMES[0]])
    n = len(levels)
    grid = lambda values: np.asarray(values).reshape(n, n).T  # noqa: E731 - [rear, front]
    understeer = grid(table.columns["understeer_gradient_deg_per_g"])
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
    for ax, key, label in ((axes[0], "understeer_gradient_deg_per_g",
                            "understeer gradient [deg/g]"),
                           (axes[1], "yaw_rate_response_time_s",
                            "yaw-rate response time [s]")):
        values = grid(table.columns[key])
        clipped = key.endswith("_s")     # a few slow, strongly oversteering cases
        top = np.nanpercentile(values, 90) if clipped else np.nanmax(values)
        filled_map(ax, levels, levels, np.minimum(values, top),
                   label + (" (clipped at the 90th percentile)" if clipped else ""))
        if np.nanmin(understeer) < 0 < np.nanmax(understeer):
            line = ax.contour(levels, levels, understeer, levels=[0.0], colors="white",
                              linewidths=2.0)
            ax.clabel(line, fmt={0.0: "neutral steer"}, fontsize=9)
        ax.plot([1.0], [1.0], "r*", ms=12, label="shipped tyres")
        ax.set_xlabel("front cornering-stiffness factor [-]")
        ax.set_ylabel("rear cornering-stiffness factor [-]")
        ax.set_title(label.split(" [")[0] + f" ({parameters.model}, "
                     f"{parameters.speed_m_s * 3.6:.0f} km/h)")
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"Hypothetical tyres on {vehicle_name}: {len(table)} front x rear pairs "
                 f"(step steer to 4 m/s², ISO 7401)")
    fig.tight_layout()
    return fig
