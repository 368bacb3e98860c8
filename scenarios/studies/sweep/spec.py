"""The sweep spec: a TOML file (or its parsed dict) checked key by key into a SweepSpec.

Format (TOML; every key is checked, an unknown key is a one-line error naming it)::

    [sweep]
    name = "cornering_stiffness_map"  # names the default output directory ./results/sweeps/NAME
    scenario = "step_steer"           # step_steer | steady_state (batch) | any registered vehicle
                                      #  scenario (braking_in_turn, ...: case by case, its own
                                      #  --set parameters in [settings]) | vd_ocp_1 (optimal
                                      #  control, see below) | "package.module:function"
    model = "two_track"               # single_track | two_track (vd_ocp_1: also benchmark)
    vehicle = "midsize_sedan"         # shipped vehicle name or a .toml path (relative to the spec)
    front_tyre = "bakker1987"         # shipped tyre name or a coefficient file path; "vehicle"
    rear_tyre = "bakker1987"          #  (the default) keeps the vehicle file's own tyres
    design = "grid"                   # grid (every combination) | latin_hypercube
    samples = 100                     # latin_hypercube only: number of cases
    seed = 0                          # latin_hypercube only: scipy.stats.qmc seed
    chunk_size = 256                  # cases per chunk (the chunks, not the workers, fix results)
    backend = "auto"                  # batch integration: "numpy", "compiled" (C generated from
                                      #  the model's equations, compiled once and cached; needs a
                                      #  C compiler) or "auto" (compiled where available and
                                      #  worth it, else numpy); the CLI's --backend overrides it

    [settings]                        # the scenario's settings (see StepSteerSettings,
    speed_m_s = 22.222                #  SteadyStateSettings below; custom scenarios get the dict)

    [[parameter]]                     # one table per swept quantity
    name = "front.cornering_stiffness"
    values = [0.8, 1.0, 1.2]          # grid: explicit levels ...
    # low = 0.6, high = 1.4, count = 9  ... or evenly spaced levels (grid), or the range (LHS)
    # scale = "linear" | "log"          spacing of low..high (default linear)

Parameter names: ``front.Q``, ``rear.Q`` or ``tyres.Q`` (both axles, one value) where Q is a
quantity the axle's tyre varies, a factor (1 = the tyre as loaded): one of its
``variant_quantities()`` (``t.variant(Q=factor)``; checked when the spec is read). For the 1987
tyre: ``cornering_stiffness``, ``longitudinal_stiffness``, ``aligning_stiffness``, ``peak``,
``side_force_peak``, ``brake_force_peak``, ``aligning_torque_peak``, ``load_sensitivity`` (d mu/dFz
of Fy and Fx, mu kept at 5 kN), ``shape`` (C of the side force), ``curvature`` (E of the side
force at every load) or a coefficient such as ``side_force.a3``; for an MF 6 tyre the same
typifying names (through its scaling factors) or a scaling factor such as ``LMUY``.
``vehicle.FIELD`` sets a field of ``vehicle.VehicleParameters`` to the value (SI, the field's own
unit); cases sharing vehicle values are integrated as one batch.

Scenarios: ``step_steer`` (:class:`StepSteerSettings`; ISO 7401 metrics such as
``yaw_rate_response_time_s``, ``yaw_rate_overshoot_ratio``, ``yaw_rate_gain_1_per_s``, the same for
lateral acceleration), ``steady_state`` (:class:`SteadyStateSettings`;
``understeer_gradient_deg_per_g``, ``yaw_rate_gain_1_per_s``, ``constant_speed_sideslip_gradient_deg_per_g`` (at the sweep's constant speed: it differs from the constant-radius gradient by b/V^2),
``max_lateral_acceleration_m_s2``, ``characteristic_speed_m_s`` / ``critical_speed_m_s``). A custom
scenario ``"package.module:function"`` is called as ``function(inputs, spec)`` with inputs a dict
parameter name -> (M,) array (one chunk) and returns a dict of (M,) metric arrays, optionally with
``"failure"``: (M,) reasons ("" for a good case).

Optimal control: ``scenario = "vd_ocp_1"`` sweeps the VD-OCP-1 minimum-time corner
(:mod:`scenarios.ocp.studies`, :func:`scenarios.ocp.studies.sweep_cases`) over quantities of the
benchmark's own car and tyres, which become the NLP parameters of one condensed NLP built once
per worker process and solved per case::

    [sweep]
    name = "ocp_grip"
    scenario = "vd_ocp_1"             # no model, vehicle, front_tyre, rear_tyre, backend keys:
    chunk_size = 25                   #  the benchmark's car; progress and the chunk files
                                      #  advance a chunk at a time
    [settings]
    N = 150                           # intervals (a multiple of 3), default 150
    start = "cold"                    # cold (every case independent) | neighbour (from the
                                      #  nearest solved case of the same chunk; local minima)
    [[parameter]]
    name = "friction_coefficient"     # friction_coefficient (mu), stiffness_factor (B, 1/rad),
    low = 0.8                         #  shape_factor (C), curvature_factor (E),
    high = 1.2                        #  load_sensitivity (q), rear_friction_ratio (mu_r/mu_f):
    count = 9                         #  values in their own units, not factors

On the project's models: ``model = "single_track"`` or ``"two_track"`` under [sweep] solves the
same corner on ``vehicle.single_track`` / ``vehicle.two_track``
(:func:`scenarios.ocp.studies.project_model_cases`); ``vehicle`` (default ``"vd_ocp_1_car"``, the
benchmark's car data on the project's parameters), ``front_tyre`` and ``rear_tyre`` apply, the
parameters are the tyre factors and ``vehicle.FIELD`` of the batch scenarios, ``settings.N``
defaults to 30. The single track's NLP is built once per vehicle group with the tyre factors as
NLP parameters; the two-track's per case::

    [sweep]
    name = "ocp_single_track_grip"
    scenario = "vd_ocp_1"
    model = "single_track"            # benchmark (default) | single_track | two_track
    [[parameter]]
    name = "tyres.peak"               # a factor, 1 = the tyre as loaded
    values = [0.9, 1.0, 1.1]

Metrics: ``manoeuvre_time_s``, ``objective_s``, ``solver_iteration_count``, ``solve_time_s``,
``neighbour_start`` (1 when warm-started), ``minimum_speed_m_s``, ``exit_speed_m_s``,
``max_constraint_violation_ratio``; a solve that does not succeed is a failed case whose reason
names the solver status.

Shipped specs (scenarios/data/*.toml) are found by name: ``python -m scenarios sweep
cornering_stiffness_map`` (:func:`shipped_specs` lists them); any other argument is a file path,
relative to the current folder. Paths inside a spec are relative to the spec's own folder.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scenarios.errors import ScenarioError
from scenarios.studies.factors import TYRE_TARGETS
from scenarios.validation import OCP_CAR, load_vehicle as load_parameters, one_line

__all__ = ["SweepSpec", "SweepParameter", "StepSteerSettings", "SteadyStateSettings",
           "load_spec", "parse_spec", "shipped_specs", "spec_path", "SHIPPED_SPECS", "load_parameters", "one_line", "registered_scenarios",
           "BATCH_SCENARIOS", "OCP_SCENARIOS", "OCP_MODELS", "OCP_CAR", "DESIGNS", "MODELS",
           "SETTINGS_CLASSES"]

DESIGNS = ("grid", "latin_hypercube")
SHIPPED_SPECS = Path(__file__).resolve().parents[2] / "data"   # scenarios/data
MODELS = ("single_track", "two_track")
BATCH_SCENARIOS = ("step_steer", "steady_state")   # evaluated a batch at a time (sweep.cases)
OCP_SCENARIOS = {"vd_ocp_1": "scenarios.ocp.studies:sweep_cases"}   # optimal control: NLP
_OCP_UNUSED_KEYS = ("vehicle", "front_tyre", "rear_tyre", "backend")  # parameters
OCP_MODELS = ("benchmark",) + MODELS   # vd_ocp_1's sweep.model: its own car, or a project model

_SWEEP_KEYS = {"name", "scenario", "model", "vehicle", "front_tyre", "rear_tyre", "design",
               "samples", "seed", "chunk_size", "backend"}
_PARAMETER_KEYS = {"name", "values", "low", "high", "count", "scale"}


# --------------------------------------------------------------------------------------------
# Scenario settings (typed; the spec's [settings] table fills them)

@dataclass(frozen=True)
class StepSteerSettings:
    """ISO 7401 step steer from straight running, one batch of cases integrated together.

    The road-wheel steer angle of each case is the one that gives ``lateral_acceleration_m_s2``
    in steady cornering at ``speed_m_s`` (solved per case; a case whose tyres cannot reach it is
    recorded as failed: "unreachable target"). The steer ramps linearly from 0 at
    ``steer_start_s`` to that angle in ``ramp_duration_s``; the longitudinal force command is held
    at its straight-running value.
    """
    speed_m_s: float = 80.0 / 3.6              # ISO 7401 default test speed, 80 km/h
    lateral_acceleration_m_s2: float = 4.0     # ISO 7401 steady-state target
    steer_start_s: float = 0.2
    ramp_duration_s: float = 0.1               # ISO 7401: as fast as possible (0.15 s at the wheel)
    duration_s: float = 5.0
    time_step_s: float = 0.0                   # 0: DEFAULT_TIME_STEP_S (5 ms)


@dataclass(frozen=True)
class SteadyStateSettings:
    """Steady-state cornering at constant speed with rising steer (ISO 4138, constant speed).

    Metrics are exact properties of the steady-state equations (:mod:`scenarios.studies.sensitivity`):
    the understeer gradient and the yaw-rate gain at ``reference_lateral_acceleration_m_s2``
    (inside the linear range), the maximum lateral acceleration (the fold of the steady-state
    branch) and the characteristic or critical speed of the linear range. The reference is
    above 0 (default 1 m/s^2): at exactly zero slip the combined-slip formula is not
    differentiable.
    """
    speed_m_s: float = 80.0 / 3.6
    reference_lateral_acceleration_m_s2: float = 1.0


_SETTINGS_RANGES = {  # name -> (low, high), SI
    "speed_m_s": (1.0, 90.0),
    "lateral_acceleration_m_s2": (0.05, 15.0),
    "steer_start_s": (0.0, 10.0),
    "ramp_duration_s": (0.0, 2.0),
    "duration_s": (0.1, 120.0),
    "time_step_s": (0.0, 0.1),
    "reference_lateral_acceleration_m_s2": (0.05, 15.0),
}
SETTINGS_CLASSES = {"step_steer": StepSteerSettings, "steady_state": SteadyStateSettings}


# --------------------------------------------------------------------------------------------
# Spec

@dataclass(frozen=True)
class SweepParameter:
    """One swept quantity: grid levels (``levels``) and the range it spans (``low``, ``high``)."""
    name: str
    levels: tuple[float, ...]
    low: float
    high: float
    scale: str = "linear"

    @property
    def target(self) -> str:
        return self.name.split(".", 1)[0]

    @property
    def quantity(self) -> str:
        return self.name.split(".", 1)[1]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep spec (see the module docstring for the file format)."""
    name: str
    scenario: str
    model: str
    vehicle: str
    front_tyre: str
    rear_tyre: str
    design: str
    samples: int
    seed: int
    chunk_size: int
    settings: dict
    parameters: tuple[SweepParameter, ...]
    source: str = "<dict>"
    backend: str = "auto"      # vehicle.simulate_batch's backend for the batch scenarios

    @property
    def n_cases(self) -> int:
        if self.design == "grid":
            return int(np.prod([len(p.levels) for p in self.parameters]))
        return self.samples

    def digest(self) -> str:
        """SHA-256 of everything that determines the table (not the source path, nor the
        backend: numpy and compiled agree to rounding, so either may resume the other's run)."""
        data = dataclasses.asdict(self)
        data.pop("source")
        data.pop("backend")
        text = json.dumps(data, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()

    def to_dict(self) -> dict:
        data = dataclasses.asdict(self)
        data["parameters"] = [dataclasses.asdict(p) for p in self.parameters]
        return data


def _fail(where: str, message: str):
    raise ScenarioError(f"{where}: {message}")


def _check_keys(table: dict, allowed: set, where: str, prefix: str):
    for key in table:
        if key not in allowed:
            _fail(where, f"unknown key {prefix + key!r}; expected one of {sorted(allowed)}")


def _string(table, key, where, prefix, default=None, choices=None):
    value = table.get(key, default)
    if value is None:
        _fail(where, f"missing key {prefix}{key} (a string)")
    if not isinstance(value, str) or not value:
        _fail(where, f"{prefix}{key} = {value!r} must be a non-empty string")
    if choices and value not in choices:
        _fail(where, f"{prefix}{key} = {value!r} must be one of {'|'.join(choices)}")
    return value


def _integer(table, key, where, prefix, default, low, high=2**31):
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        _fail(where, f"{prefix}{key} = {value!r} must be an integer in [{low}, {high}]")
    return value


def _real(value, where, label, low=-math.inf, high=math.inf, unit=""):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not low <= value <= high:
        unit = f" {unit}" if unit else ""
        _fail(where, f"{label} = {value!r}{unit} must be a finite number in [{low:g}, {high:g}]"
                     f"{unit}")
    return float(value)


def _backend(sweep: dict, where: str) -> str:
    """sweep.backend: one of vehicle.simulate.BATCH_BACKENDS (default "auto")."""
    from vehicle.simulate import BATCH_BACKENDS
    value = sweep.get("backend", "auto")
    if value not in BATCH_BACKENDS:
        _fail(where, f"sweep.backend = {value!r}; expected one of {'|'.join(BATCH_BACKENDS)}")
    return value


def _check_parameter_name(name: str, scenario: str, where: str, label: str,
                          ocp_model: str | None = None):
    """The form of a parameter name; a tyre quantity is checked against the spec's tyres
    themselves (:func:`_check_tyre_quantities`), a vehicle field against VehicleParameters.
    vd_ocp_1 on its benchmark car takes the benchmark's own quantities; on a project model the
    tyre quantities and vehicle fields of the batch scenarios."""
    if scenario in OCP_SCENARIOS and ocp_model in (None, "benchmark"):
        from scenarios.ocp import studies
        studies.sweep_spec_parameter(name, where, label)
        return
    target, _, quantity = name.partition(".")
    custom = ":" in scenario
    if target in TYRE_TARGETS and quantity:
        return
    if target == "vehicle" and quantity:
        fields = _vehicle_fields()
        if quantity not in fields:
            _fail(where, f"{label} = {name!r}: vehicle parameters have no field {quantity!r}; "
                         f"expected one of {sorted(fields)}")
        return
    if custom and name:
        return
    _fail(where, f"{label} = {name!r} must be front.QUANTITY, rear.QUANTITY, tyres.QUANTITY or "
                 f"vehicle.FIELD")


def _vehicle_fields() -> set[str]:
    """Field names of vehicle.VehicleParameters."""
    from vehicle import VehicleParameters
    return {f.name for f in dataclasses.fields(VehicleParameters)}


def _check_tyre_quantities(spec: "SweepSpec"):
    """Every tyre parameter names a quantity its axle's tyre varies (``t.variant_quantities()``:
    the 1987 tyre's typifying quantities and coefficients, an MF 6 tyre's scaling factors)."""
    if not any(p.target in TYRE_TARGETS for p in spec.parameters):
        return
    p = load_parameters(spec.vehicle, spec.front_tyre, spec.rear_tyre, spec.source)
    tyres = {"front": p.tyre_front, "rear": p.tyre_rear}
    for index, parameter in enumerate(spec.parameters):
        axles = {"front": ("front",), "rear": ("rear",), "tyres": ("front", "rear")}.get(
            parameter.target, ())
        for axle in axles:
            supported = tyres[axle].variant_quantities()
            if parameter.quantity not in supported:
                _fail(spec.source, f"parameter[{index}].name = {parameter.name!r}: the {axle} "
                                   f"tyre {tyres[axle].name} ({type(tyres[axle]).__name__}) has "
                                   f"no quantity {parameter.quantity!r}; expected one of "
                                   f"{list(supported)}")


def registered_scenarios() -> tuple[str, ...]:
    """Scenarios of the registry that a sweep can run case by case (those on a vehicle)."""
    from scenarios import registry
    return tuple(e.name for e in registry.scenarios() if e.uses_vehicle)


def _parse_parameter(entry, index: int, spec_design: str, scenario: str, where: str,
                     ocp_model: str | None = None):
    prefix = f"parameter[{index}]."
    if not isinstance(entry, dict):
        _fail(where, f"parameter[{index}] must be a table ([[parameter]])")
    _check_keys(entry, _PARAMETER_KEYS, where, prefix)
    name = _string(entry, "name", where, prefix)
    _check_parameter_name(name, scenario, where, f"{prefix}name", ocp_model)
    scale = _string(entry, "scale", where, prefix, "linear", ("linear", "log"))
    if "values" in entry:
        for key in ("low", "high", "count"):
            if key in entry:
                _fail(where, f"{prefix}{key} cannot be given together with {prefix}values")
        if spec_design != "grid":
            _fail(where, f"{prefix}values is for design = \"grid\"; a latin_hypercube needs "
                         f"{prefix}low and {prefix}high")
        values = entry["values"]
        if not isinstance(values, list) or not values:
            _fail(where, f"{prefix}values = {values!r} must be a non-empty list of numbers")
        levels = tuple(_real(v, where, f"{prefix}values[{i}]") for i, v in enumerate(values))
        if len(set(levels)) != len(levels):
            _fail(where, f"{prefix}values = {values!r} repeats a value")
        return SweepParameter(name, levels, min(levels), max(levels), scale)
    for key in ("low", "high"):
        if key not in entry:
            _fail(where, f"missing key {prefix}{key} (or give {prefix}values)")
    low = _real(entry["low"], where, f"{prefix}low")
    high = _real(entry["high"], where, f"{prefix}high")
    if not high > low:
        _fail(where, f"{prefix}high = {high!r} must exceed {prefix}low = {low!r}")
    if scale == "log" and low <= 0.0:
        _fail(where, f"{prefix}low = {low!r} must be positive for scale = \"log\"")
    if spec_design == "grid":
        count = _integer(entry, "count", where, prefix, None if "count" in entry else -1, 2, 10**6)
        if scale == "log":
            levels = tuple(float(v) for v in np.geomspace(low, high, count))
        else:
            levels = tuple(float(v) for v in np.linspace(low, high, count))
        return SweepParameter(name, levels, low, high, scale)
    if "count" in entry:
        _fail(where, f"{prefix}count is for design = \"grid\"; a latin_hypercube takes "
                     f"sweep.samples")
    return SweepParameter(name, (), low, high, scale)


def _parse_settings(scenario: str, table, where: str, ocp_model: str | None = None) -> dict:
    if not isinstance(table, dict):
        _fail(where, "settings must be a table ([settings])")
    if scenario in OCP_SCENARIOS:
        from scenarios.ocp import studies
        return studies.sweep_spec_settings(table, where, ocp_model or "benchmark")
    cls = SETTINGS_CLASSES.get(scenario)
    if cls is None and scenario in registered_scenarios():  # checked by the scenario's own parameters
        from scenarios import registry
        try:
            registry.get(scenario).resolve({k: str(v) if not isinstance(v, str) else v
                                             for k, v in table.items()})
        except ScenarioError as error:
            _fail(where, f"settings: {error}")
        return dict(table)
    if cls is None:  # a custom scenario gets its settings as given
        return dict(table)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    _check_keys(table, set(fields), where, "settings.")
    values = {}
    for name, f in fields.items():
        low, high = _SETTINGS_RANGES[name]
        value = table.get(name, f.default)
        values[name] = _real(value, where, f"settings.{name}", low, high)
    return values


def _resolve_path(text: str, base: Path) -> str:
    """A shipped name stays a name; a path (has a suffix) is made absolute relative to the spec."""
    path = Path(text)
    if path.suffix and not path.is_absolute():
        return str((base / path).resolve())
    return text


def parse_spec(data: dict, where: str = "<dict>", base: Path | None = None) -> SweepSpec:
    """Validate the parsed contents of a spec file; ScenarioError (one line, naming the key)."""
    base = Path(base) if base is not None else Path.cwd()
    if not isinstance(data, dict):
        _fail(where, "a sweep spec is a TOML document")
    _check_keys(data, {"sweep", "settings", "parameter"}, where, "")
    if "sweep" not in data:
        _fail(where, "missing table [sweep]")
    sweep = data["sweep"]
    if not isinstance(sweep, dict):
        _fail(where, "sweep must be a table ([sweep])")
    _check_keys(sweep, _SWEEP_KEYS, where, "sweep.")
    scenario = _string(sweep, "scenario", where, "sweep.")
    if ":" not in scenario and scenario not in BATCH_SCENARIOS and scenario not in \
            OCP_SCENARIOS and scenario not in registered_scenarios():
        _fail(where, f"sweep.scenario = {scenario!r} must be one of "
                     f"{'|'.join(BATCH_SCENARIOS)} (batch), a registered scenario "
                     f"({'|'.join(registered_scenarios())}), {'|'.join(OCP_SCENARIOS)} "
                     f"(optimal control) or \"package.module:function\"")
    ocp_model = None
    if scenario in OCP_SCENARIOS:
        ocp_model = _string(sweep, "model", where, "sweep.", "benchmark", OCP_MODELS)
        unused = _OCP_UNUSED_KEYS if ocp_model == "benchmark" else ("backend",)
        for key in unused:
            if key in sweep:
                why = ("it solves the benchmark's own car and tyres; sweep their quantities "
                       "with [[parameter]], or choose model = \"single_track\" or "
                       "\"two_track\"" if ocp_model == "benchmark"
                       else "an NLP is solved, not a batch integrated")
                _fail(where, f"sweep.{key} does not apply to scenario {scenario} with model = "
                             f"\"{ocp_model}\" ({why})")
    design_name = _string(sweep, "design", where, "sweep.", "grid", DESIGNS)
    parameters_raw = data.get("parameter", [])
    if not isinstance(parameters_raw, list) or not parameters_raw:
        _fail(where, "missing [[parameter]] tables: a sweep varies at least one quantity")
    parameters = tuple(_parse_parameter(p, i, design_name, scenario, where, ocp_model)
                       for i, p in enumerate(parameters_raw))
    names_ = [p.name for p in parameters]
    for name in names_:
        if names_.count(name) > 1:
            _fail(where, f"parameter name {name!r} appears twice")
    tyre_targets = {p.quantity: set() for p in parameters if p.target in TYRE_TARGETS}
    for p in parameters:
        if p.target in TYRE_TARGETS:
            tyre_targets[p.quantity].add(p.target)
    for quantity, targets in tyre_targets.items():
        if "tyres" in targets and len(targets) > 1:
            _fail(where, f"parameter tyres.{quantity} cannot be combined with front.{quantity} or "
                         f"rear.{quantity}")
    if design_name == "latin_hypercube":
        samples = _integer(sweep, "samples", where, "sweep.", None if "samples" in sweep else -1,
                           1, 10**8)
    else:
        if "samples" in sweep:
            _fail(where, "sweep.samples is for design = \"latin_hypercube\"; a grid's size is "
                         "the product of the parameters' counts")
        samples = int(np.prod([len(p.levels) for p in parameters]))
    spec = SweepSpec(
        name=_string(sweep, "name", where, "sweep."),
        scenario=scenario,
        model=ocp_model or _string(sweep, "model", where, "sweep.", "two_track", MODELS),
        vehicle=_resolve_path(_string(sweep, "vehicle", where, "sweep.", OCP_CAR if ocp_model
                                      else "midsize_sedan"), base),
        front_tyre=_resolve_path(_string(sweep, "front_tyre", where, "sweep.", "vehicle"), base),
        rear_tyre=_resolve_path(_string(sweep, "rear_tyre", where, "sweep.", "vehicle"), base),
        design=design_name,
        samples=samples,
        seed=_integer(sweep, "seed", where, "sweep.", 0, 0, 2**63 - 1),
        chunk_size=_integer(sweep, "chunk_size", where, "sweep.", 256, 1, 10**7),
        backend=_backend(sweep, where),
        settings=_parse_settings(scenario, data.get("settings", {}), where, ocp_model),
        parameters=parameters,
        source=where,
    )
    if spec.n_cases > 10**8:
        _fail(where, f"the design has {spec.n_cases} cases; at most 1e8 are supported")
    from scenarios import validation
    validation.sweep_spec(spec)     # factors > 0, vehicle and tyres exist (before any case)
    _check_tyre_quantities(spec)
    return spec


def shipped_specs() -> list[str]:
    """Names of the sweep specs that ship with the package (scenarios/data/NAME.toml)."""
    return sorted(p.stem for p in SHIPPED_SPECS.glob("*.toml"))


def spec_path(path_or_name) -> Path:
    """The spec file: an existing path as given (relative to the current folder), else the
    shipped spec of that name; ScenarioError naming both when it is neither."""
    path = Path(path_or_name)
    if path.exists():
        return path
    text = str(path_or_name)
    stem = text[:-5] if text.endswith(".toml") else text
    if "/" not in stem and "\\" not in stem and (SHIPPED_SPECS / f"{stem}.toml").exists():
        return SHIPPED_SPECS / f"{stem}.toml"
    raise ScenarioError(f"{text}: no such sweep spec file (relative to {Path.cwd()}) and no "
                        f"shipped spec of that name; shipped: {', '.join(shipped_specs())}")


def load_spec(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and validate a spec file (TOML), or a shipped spec by name (:func:`spec_path`)."""
    from scenarios.validation import text_file
    path = spec_path(path)
    text = text_file(path, "sweep spec (TOML)")   # readable, UTF-8
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{path}: not valid TOML ({error})") from None
    return parse_spec(data, str(path), path.parent)
