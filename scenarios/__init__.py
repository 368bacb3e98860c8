"""Standard manoeuvres on the project's vehicle models: metrics, plots, CSV/JSON, the CLI.

    python -m scenarios list
    python -m scenarios run step_steer --set speed=25
    python -m scenarios all                # the gallery into results/

Scripts: ``scenarios.run("step_steer", scenarios.Setup(vehicle="midsize_sedan"), {"speed": 25})``.
Every module of this package that defines scenarios is imported here, so that the registry is
complete after ``import scenarios``; a module that fails to import is recorded in
``IMPORT_ERRORS`` (and reported by the CLI) rather than breaking the others.
"""

from __future__ import annotations

import importlib
import pkgutil

from scenarios.errors import ScenarioError
from scenarios.registry import (COMBINED_SLIP, MODEL, Parameter, ScenarioResult, Setup, get,
                                names, run, scenario)

__all__ = ["ScenarioError", "Parameter", "ScenarioResult", "Setup", "scenario", "get", "names",
           "run", "MODEL", "COMBINED_SLIP", "IMPORT_ERRORS"]

# modules that define no scenarios (helpers) or run as programs; everything else is imported
_NOT_SCENARIOS = {"__main__", "errors", "registry", "metrics", "plots", "vehicle_access",
                  "steady_state_solver"}
# the gallery's order in `list`; modules not named here follow alphabetically
_ORDER = ["steady_state", "step_steer", "braking_in_turn", "sine_with_dwell",
          "frequency_response", "double_lane_change", "tyre_gallery"]

IMPORT_ERRORS: dict[str, str] = {}


def _import_all():
    found = [m.name for m in pkgutil.iter_modules(__path__) if m.name not in _NOT_SCENARIOS]
    ordered = [n for n in _ORDER if n in found] + sorted(n for n in found if n not in _ORDER)
    for module in ordered:
        try:
            importlib.import_module(f"{__name__}.{module}")
        except Exception as error:  # another developer's module must not break the registry
            IMPORT_ERRORS[module] = f"{type(error).__name__}: {error}".splitlines()[0]


_import_all()
