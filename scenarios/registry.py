"""Name -> scenario registry, typed parameters and the run that writes NAME.json/.csv/.png.

Another module registers a scenario with the decorator::

    from scenarios.registry import scenario, Parameter, ScenarioResult, MODEL

    @scenario("my_manoeuvre", "one line for `python -m scenarios list`",
              parameters=(Parameter("speed_m_s", 22.0, "m/s", "entry speed", low=1.0, high=80.0),
                          MODEL))
    def my_manoeuvre(setup, p):          # setup: Setup (vehicle and tyres), p: resolved parameters
        ...
        return ScenarioResult(metrics={"max_yaw_rate_rad_s": ...}, columns={...}, figure=fig)

``python -m scenarios run my_manoeuvre --set speed_m_s=30`` then finds it. A parameter is also
settable by its short name without the unit suffix (``--set speed=30``) when that is unambiguous.

A scenario that runs several cases (decelerations, amplitudes, combination laws ...) declares them
in ``ScenarioResult(cases=...)``: the tag that its column names of one case contain, mapped to that
case's values, e.g. ``{"mf87_deceleration_1_m_s2_": {"combined_slip": "mf87",
"deceleration_m_s2": 1.0}}`` for the columns ``mf87_deceleration_1_m_s2_time_s``, .... Its CSV
is then tidy (long format): one column per case value and one per quantity (``time_s``, ...), the
cases' rows one below the other, so ``pandas.read_csv`` and ``groupby`` work on it directly;
``result.columns`` keeps the columns as the scenario wrote them. ``result.to_pandas()`` and
``document.to_pandas()`` give the same tables as DataFrames (``pip install
'magic-formula-vd[pandas]'``).

Every run states the model that made it: ``document["model"]`` (and a line at the foot of the
figure) names the vehicle model, its chassis and the tyres, e.g. "midsize_sedan, two_track,
compliant chassis, bakker1987 tyres" -- ``ScenarioResult.inputs["model"]`` when the scenario
states its own, else the first model the run built through :func:`vehicle_model` (all of them in
``document["models"]`` when there were several), else its ``model`` parameter on the car
(:func:`model_line`), else, for a tyre scenario, the tyre.
"""

from __future__ import annotations

import math
import os
from contextvars import ContextVar
from dataclasses import dataclass, field
from types import SimpleNamespace
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Callable, overload

import numpy as np

from scenarios.errors import ScenarioError
from scenarios.outputs import (_csv_text, _jsonable, _padded, file_mode, input_files,  # noqa: F401
                               package_version, tidy_columns, write_outputs)

if TYPE_CHECKING:
    import pandas
    from matplotlib.axes import Axes

    from tyre import Tyre
    from vehicle import Model, VehicleParameters

__all__ = ["Parameter", "Scenario", "ScenarioResult", "RunDocument", "Setup", "scenario", "get",
           "names", "scenarios", "run", "write_outputs", "tidy_columns", "file_mode",
           "MODEL", "COMBINED_SLIP", "CHASSIS", "ROLL", "RELAXATION", "ScenarioError",
           "tyre_from_spec",
           "vehicle_model", "VEHICLE_MODELS"]

_UNIT_SUFFIXES = ("_m_s2", "_m_s", "_rad_s", "_deg_s", "_deg", "_rad", "_hz", "_s", "_m", "_n",
                  "_kg", "_per_g", "_1_per_s")


@dataclass(frozen=True)
class Parameter:
    """One typed scenario parameter with its default, unit and valid range.

    kind is float, int, str, bool, "floats" (a comma-separated list of floats, e.g. "2,4,6") or
    "subset" (a comma-separated subset of ``choices``, kept as that text).
    For str, ``choices`` lists the valid values; for numbers ``low``/``high`` bound every value
    (``high_text`` names a bound the scenario checks at run time, e.g. the tyre's maximum load).
    """
    name: str
    default: Any
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    kind: Any = None
    high_text: str | None = None   # an upper bound known only at run time ("the tyre's maximum
                                   # load"): shown in the range, checked by the scenario
    low_text: str | None = None    # the same for the lower bound

    def __post_init__(self):
        if self.kind is None:
            default = self.default
            kind = (bool if isinstance(default, bool) else int if isinstance(default, int)
                    else float if isinstance(default, float) else str if isinstance(default, str)
                    else "floats")
            object.__setattr__(self, "kind", kind)

    @property
    def short_name(self) -> str:
        for suffix in _UNIT_SUFFIXES:
            if self.name.endswith(suffix) and len(self.name) > len(suffix):
                return self.name[: -len(suffix)]
        return self.name

    def range_text(self) -> str:
        if self.kind == "subset":
            return "a comma-separated subset of " + "|".join(self.choices or ())
        if self.choices:
            return "one of " + "|".join(self.choices)
        if self.kind is bool:
            return "true|false"
        low = (self.low_text or "-inf") if self.low is None else f"{self.low:g}"
        high = (self.high_text or "inf") if self.high is None else f"{self.high:g}"
        if self.kind is str:
            return "text"
        what = "values" if self.kind == "floats" else "a value"
        return f"{what} in [{low}, {high}] {self.unit}".rstrip()

    def _error(self, value) -> ScenarioError:
        unit = f" {self.unit}" if self.unit and self.unit != "-" else ""
        return ScenarioError(f"parameter {self.name} = {value!r}{unit} is invalid; expected "
                             f"{self.range_text()}")

    def _check_number(self, number: float, raw) -> float:
        if not math.isfinite(number):
            raise self._error(raw)
        if (self.low is not None and number < self.low) or (self.high is not None and
                                                            number > self.high):
            raise self._error(raw)
        return number

    def parse(self, value: Any) -> Any:
        """The typed value of a command-line string (or a Python value); ScenarioError if bad."""
        raw = value
        try:
            if self.kind is bool:
                if isinstance(value, bool):
                    return value
                text = str(value).strip().lower()
                if text in ("1", "true", "yes", "on"):
                    return True
                if text in ("0", "false", "no", "off"):
                    return False
                raise ValueError
            if self.kind == "subset":
                items = [v.strip() for v in str(value).split(",") if v.strip()]
                if not items or any(v not in (self.choices or ()) for v in items):
                    raise ValueError
                return ",".join(items)
            if self.kind is str:
                text = str(value).strip()
                if self.choices and text not in self.choices:
                    raise ValueError
                return text
            if self.kind is int:
                if isinstance(value, float) and not value.is_integer():
                    raise ValueError
                number: float = int(str(value).strip()) if isinstance(value, str) else int(value)
                return int(self._check_number(float(number), raw))
            if self.kind is float:
                number = float(str(value).strip()) if isinstance(value, str) else float(value)
                return self._check_number(number, raw)
            if self.kind == "floats":
                items = (value.replace(";", ",").split(",") if isinstance(value, str)
                         else list(value))
                numbers = tuple(self._check_number(float(str(v).strip()), raw) for v in items
                                if str(v).strip() != "")
                if not numbers:
                    raise ValueError
                return numbers
        except ScenarioError:
            raise
        except (TypeError, ValueError):
            raise self._error(raw) from None
        raise ScenarioError(f"parameter {self.name} has unknown kind {self.kind!r}")


VEHICLE_MODELS = ("single_track", "two_track")
MODEL = Parameter("model", "two_track", "-", "vehicle model", choices=VEHICLE_MODELS)
COMBINED_SLIP = Parameter("combined_slip", "mf87", "-",
                          "tyre combined-slip law: the paper's (mf87) or a friction ellipse on "
                          "its pure-slip curves (ellipse)", choices=("mf87", "ellipse"))
CHASSIS_CHOICES = ("compliant", "rigid")
CHASSIS = Parameter("chassis", "compliant", "-",
                    "the car's chassis (kinematics, compliance, roll, steering stiffness) or a "
                    "rigid one (vehicle.VehicleParameters.rigid(); the single track then with "
                    "one tyre pair per axle: the models before issue 12)",
                    choices=CHASSIS_CHOICES)
ROLL_CHOICES = ("quasi_static", "dynamic")
ROLL = Parameter("roll", "quasi_static", "-",
                 "body roll: quasi-static (the exact limit in steady states) or the roll degree "
                 "of freedom (dynamic)", choices=ROLL_CHOICES)
RELAXATION_CHOICES = ("on", "off")
# the transient tyre (vehicle.relaxation): on by default in the transient manoeuvres, where it
# changes results (a car tyre's relaxation length of 0.3-0.6 m lags its side force by
# atan(2 pi f sigma / V): 5-10 deg at 1 Hz and 80 km/h), off in the steady ones (no effect)
RELAXATION = Parameter("relaxation", "on", "-",
                       "the transient tyre: first-order slip relaxation (lengths from the tyre; "
                       "on) or forces that follow the slip at once (off)",
                       choices=RELAXATION_CHOICES)


@dataclass
class ScenarioResult:
    """What a scenario returns: metrics (unit in each key; None where a metric does not exist),
    columns for the CSV (1-D arrays, equal lengths preferred; shorter ones are padded with empty
    cells), the figure, any extra inputs worth recording in the JSON, and ``cases``: how the
    columns split into cases (tag in the column names -> that case's values; module docstring),
    which makes the CSV tidy (long format)."""
    metrics: dict
    columns: dict
    figure: Any = None
    inputs: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    cases: dict = field(default_factory=dict)
    draw: Callable[[Axes], Any] | None = field(default=None, repr=False)  # see plot()

    def __post_init__(self):
        if not self.cases:  # columns built by a helper may carry their cases (tyre.plots)
            self.cases = dict(getattr(self.columns, "cases", None) or {})

    def plot(self, ax: Axes | None = None) -> Any:
        """The scenario's standard plot, python-control style. Without ``ax``: its figure (the
        one NAME.png holds; :func:`run` has closed it in pyplot, so ``figure.savefig`` works and
        ``plt.show`` does not). With ``ax``: the scenario's main view redrawn into your Axes,
        returning what ``draw`` returns, where the scenario offers one (``draw=`` callable taking
        an Axes); the multi-panel figures of the others cannot go into one Axes, which raises
        ScenarioError -- draw ``columns`` / ``to_pandas()`` yourself there."""
        if ax is None:
            if self.figure is None:
                raise ScenarioError("this scenario result has no figure")
            return self.figure
        if self.draw is None:
            raise ScenarioError("this scenario cannot redraw into ax= (its figure has several "
                                "panels); use result.figure, or plot result.columns into ax")
        return self.draw(ax)

    def tidy_columns(self) -> dict[str, np.ndarray]:
        """The columns as the CSV has them: long format when the result declares cases
        (:func:`tidy_columns`), else as the scenario wrote them."""
        return tidy_columns(self.columns, self.cases) if self.cases else dict(self.columns)

    def to_pandas(self) -> pandas.DataFrame:
        """The CSV's table as a pandas DataFrame (long format when there are cases; columns of
        unequal length padded with NaN, as the CSV leaves those cells empty)."""
        from vehicle.frames import require
        pd = require("pandas", "to_pandas() needs pandas")
        columns = self.tidy_columns()
        arrays = {name: np.atleast_1d(np.asarray(value)) for name, value in columns.items()}
        rows = max((len(a) for a in arrays.values()), default=0)
        return pd.DataFrame({name: _padded(a, rows) for name, a in arrays.items()})


class RunDocument(dict):
    """What :func:`run` returns and writes as NAME.json: a plain dict (``scenario``,
    ``description``, ``package_version``, ``inputs``, ``metrics``, ...) that also gives a table.
    """

    @property
    def metrics(self) -> dict:
        return self["metrics"]

    def to_pandas(self) -> pandas.DataFrame:
        """One row: the scenario, the vehicle and tyres, the parameters and every metric (units
        in the keys) -- ``pandas.concat`` the rows of several runs to compare them."""
        from vehicle.frames import require
        pd = require("pandas", "to_pandas() needs pandas")
        inputs = self.get("inputs", {})
        row: dict[str, Any] = {"scenario": self.get("scenario")}
        for key in ("vehicle", "front_tyre", "rear_tyre", "tyre"):
            if key in inputs:
                row[key] = inputs[key]
        for key, value in (inputs.get("parameters") or {}).items():
            row[key if key not in self["metrics"] else f"parameter.{key}"] = value
        row.update(self["metrics"])
        return pd.DataFrame([row])


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    function: Callable
    parameters: tuple[Parameter, ...]
    uses_vehicle: bool = True
    gallery: bool = True
    check: Callable | None = None   # check(setup, parameters): refuses inputs before the run

    def parameter(self, key: str) -> Parameter:
        for p in self.parameters:
            if p.name == key:
                return p
        matches = [p for p in self.parameters if p.short_name == key]
        if len(matches) == 1:
            return matches[0]
        known = ", ".join(p.name for p in self.parameters) or "none"
        raise ScenarioError(f"unknown parameter {key!r} for scenario {self.name}; known: {known}")

    def resolve(self, settings: dict | None = None) -> SimpleNamespace:
        """The parameters with defaults, overridden by ``settings`` (strings or values)."""
        values = {p.name: p.parse(p.default) for p in self.parameters}
        for key, value in (settings or {}).items():
            p = self.parameter(key)
            values[p.name] = p.parse(value)
        return SimpleNamespace(**values)


_REGISTRY: dict[str, Scenario] = {}


def scenario(name: str, description: str, parameters: Sequence[Parameter] = (),
             uses_vehicle: bool = True, gallery: bool = True, check: Callable | None = None,
             ) -> Callable[[Callable[..., ScenarioResult]], Callable[..., ScenarioResult]]:
    """Decorator: register ``function(setup, parameters) -> ScenarioResult`` under ``name``.

    uses_vehicle=False for scenarios on a tyre alone (the JSON then records the tyre only);
    gallery=False keeps a long study out of ``python -m scenarios all`` (it still runs with
    ``run NAME`` and with ``all --every``); ``check(setup, parameters)`` refuses inputs that
    depend on the vehicle or tyre (a load beyond the tyre's range) before any work or output."""
    if "\n" in description:
        raise ValueError("a scenario description is one line")

    def register(function):
        if name in _REGISTRY and _REGISTRY[name].function is not function:
            existing = _REGISTRY[name].function
            if (existing.__module__, existing.__qualname__) != (function.__module__,
                                                                function.__qualname__):
                raise ValueError(f"scenario {name!r} is already registered by "
                                 f"{existing.__module__}")
        _REGISTRY[name] = Scenario(name, description, function, tuple(parameters), uses_vehicle,
                                   gallery, check)
        return function

    return register


def names() -> list[str]:
    return list(_REGISTRY)


def scenarios() -> list[Scenario]:
    return list(_REGISTRY.values())


def get(name: str) -> Scenario:
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ScenarioError(f"unknown scenario {name!r}; known: {', '.join(_REGISTRY)}") from None


# --------------------------------------------------------------------------------------------
# Vehicle and tyre set-up shared by the scenarios

@overload
def tyre_from_spec(value: None) -> None: ...


@overload
def tyre_from_spec(value: Tyre | str | os.PathLike[str]) -> Tyre: ...


def tyre_from_spec(value: Tyre | str | os.PathLike[str] | None) -> Tyre | None:
    """A tyre from a shipped name, a file path or a tyre.Tyre (returned as it is); None stays
    None. ``NAME@quantity=factor,...`` is a hypothetical variant (tyre.Tyre.variant), e.g.
    ``bakker1987@cornering_stiffness=1.15``; the tyre names the quantities it supports."""
    import tyre
    from scenarios import validation
    if value is None or isinstance(value, tyre.Tyre):
        return value
    text = str(value)
    base, sep, _ = text.partition("@")
    loaded = tyre.load(base)
    if not sep:
        return loaded
    _, factors = validation.tyre_variant(text, loaded)   # TyreError naming a bad field
    return loaded.variant(name=text, **factors)


def vehicle_model(p: VehicleParameters, kind: str = "two_track", chassis: str = "compliant",
                  roll: str = "quasi_static", relaxation: str = "off") -> Model:
    """The vehicle model ``kind`` (single_track | two_track) on vehicle parameters p, with the
    car's chassis or a rigid one (CHASSIS: ``p.rigid()``, and for the single track one tyre
    pair per axle), the roll model (ROLL) and the transient tyre (RELAXATION)."""
    import vehicle
    if kind not in VEHICLE_MODELS:
        raise ScenarioError(f"model = {kind!r} is invalid; expected {'|'.join(VEHICLE_MODELS)}")
    if chassis not in CHASSIS_CHOICES:
        raise ScenarioError(f"chassis = {chassis!r} is invalid; expected "
                            f"{'|'.join(CHASSIS_CHOICES)}")
    if roll not in ROLL_CHOICES:
        raise ScenarioError(f"roll = {roll!r} is invalid; expected {'|'.join(ROLL_CHOICES)}")
    if relaxation not in RELAXATION_CHOICES:
        raise ScenarioError(f"relaxation = {relaxation!r} is invalid; expected "
                            f"{'|'.join(RELAXATION_CHOICES)}")
    options: dict[str, Any] = {"relaxation": relaxation} if relaxation == "on" else {}
    if chassis == "rigid":
        p = p.rigid()
        if kind == "single_track":
            options["lateral_load_transfer"] = False
    if roll == "dynamic":
        if chassis == "rigid":
            raise ScenarioError("roll = dynamic needs a body that rolls; chassis = rigid is "
                                "rigid in roll (expected chassis=compliant)")
        options["roll"] = "dynamic"
    try:
        built = getattr(vehicle, kind)(p, **options)
    except vehicle.VehicleError as error:
        raise ScenarioError(str(error)) from None
    models = _BUILT_MODELS.get()
    if models is not None:      # inside run(): remembered for the run's "model" line
        line = model_line(p, kind, chassis, roll, relaxation)
        if line not in models:
            models.append(line)
    return built


# the model lines of the vehicle models built during one run() (None outside a run)
_BUILT_MODELS: ContextVar[list[str] | None] = ContextVar("built_models", default=None)


def model_line(p: VehicleParameters, kind: str, chassis: str | None = None,
               roll: str = "quasi_static", relaxation: str = "off") -> str:
    """One line naming a vehicle model: "midsize_sedan, two_track, compliant chassis, bakker1987
    tyres" (front / rear when they differ; ", roll DOF", ", relaxation on" when on).
    ``chassis`` None: the car's own (rigid when ``p.is_rigid``)."""
    chassis = chassis or ("rigid" if p.is_rigid else "compliant")
    front, rear = p.tyre_front, p.tyre_rear
    tyres = (f"{front.name} tyres" if front.name == rear.name
             else f"{front.name} front / {rear.name} rear tyres")
    law = getattr(front, "combination", "")
    if law == "ellipse":
        tyres += " (friction ellipse)"
    extra = (", roll DOF" if roll == "dynamic" else "") + (
        ", relaxation on" if relaxation == "on" else "")
    return f"{p.name}, {kind}, {chassis} chassis, {tyres}{extra}"


@dataclass
class Setup:
    """The vehicle and tyres chosen on the command line (names or file paths; None = default).

    ``tyre`` applies to both axles; ``front_tyre``/``rear_tyre`` override it per axle; a tyre
    ``NAME@cornering_stiffness=1.15,peak=0.9`` is a hypothetical variant of NAME. Vehicle
    scenarios call :meth:`parameters` and :meth:`model`; tyre scenarios call :meth:`tyre_object`.
    Tyre objects (tyre.Tyre) and vehicle.VehicleParameters are accepted in place of names, for
    scripts.
    """
    vehicle: Any = "midsize_sedan"
    tyre: Any = None
    front_tyre: Any = None
    rear_tyre: Any = None
    _built: Any = field(default=None, init=False, repr=False, compare=False)

    def axle_tyres(self) -> tuple[Tyre, Tyre]:
        front = self.front_tyre if self.front_tyre is not None else self.tyre
        rear = self.rear_tyre if self.rear_tyre is not None else self.tyre
        return front, rear

    def parameters(self, combination: str = "mf87") -> VehicleParameters:
        """vehicle.VehicleParameters with the chosen tyres, combined by the law ``combination``
        ("mf87": each tyre's own; else tyre.Tyre.with_combination)."""
        import vehicle
        chosen = self.vehicle or "midsize_sedan"
        p = chosen if isinstance(chosen, vehicle.VehicleParameters) else vehicle.load(chosen)
        front, rear = (tyre_from_spec(t) for t in self.axle_tyres())
        if front is not None or rear is not None:
            p = p.with_tyres(front=front, rear=rear)
        if combination != "mf87":
            p = p.with_tyres(front=p.tyre_front.with_combination(combination),
                             rear=p.tyre_rear.with_combination(combination))
        self._built = p
        return p

    def model(self, kind: str = "two_track", combination: str = "mf87", chassis: str = "compliant",
              roll: str = "quasi_static", relaxation: str = "off") -> Model:
        """The vehicle model ``kind`` (single_track | two_track) on :meth:`parameters`, with
        the chassis, roll model and transient tyre of :func:`vehicle_model`."""
        return vehicle_model(self.parameters(combination), kind, chassis, roll, relaxation)

    def tyre_object(self, which: str = "front") -> Tyre:
        front, rear = self.axle_tyres()
        chosen = front if which == "front" else rear
        return tyre_from_spec("bakker1987" if chosen is None else chosen)

    def describe(self) -> dict:
        """Names of the vehicle and tyres (the tyres actually fitted once parameters were built)."""
        front, rear = self.axle_tyres()
        if self._built is not None:
            front, rear = self._built.tyre_front, self._built.tyre_rear
        return {"vehicle": _name(self.vehicle), "front_tyre": _name(front),
                "rear_tyre": _name(rear)}


def _name(value):
    """The name of a choice: text and paths as given, a tyre or vehicle object by its name."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value.name


def _run_model_line(entry: Scenario, setup: Setup, parameters: SimpleNamespace,
                    result: ScenarioResult, built: list[str]) -> str:
    """The "model" of a run's document (module docstring)."""
    if isinstance(result.inputs.get("model"), str):
        return result.inputs["model"]
    if built:
        return built[0]
    if entry.uses_vehicle and setup._built is not None:
        kind = getattr(parameters, "model", None)
        if isinstance(kind, str):
            return model_line(setup._built, kind, getattr(parameters, "chassis", None),
                              getattr(parameters, "roll", "quasi_static"))
        return ""
    if not entry.uses_vehicle:
        t = setup.tyre_object()
        return f"tyre {t.name} ({t.template or type(t).__name__})"
    return ""


def run(name: str, setup: Setup | None = None, settings: dict | None = None,
        out_dir: str | os.PathLike[str] | None = None) -> tuple[RunDocument, ScenarioResult]:
    """Run one scenario; write its outputs into out_dir when given. Returns (document, result)."""
    from scenarios import validation
    entry = get(name)
    setup = setup or Setup()
    parameters = entry.resolve(settings)
    validation.scenario_inputs(entry, setup, parameters)  # every input checked before the
    if out_dir is not None:
        validation.output_directory(out_dir)      # scenario starts, before anything is created
    token = _BUILT_MODELS.set([])
    try:
        result = entry.function(setup, parameters)
        built = _BUILT_MODELS.get() or []
    finally:
        _BUILT_MODELS.reset(token)
    if not isinstance(result, ScenarioResult):
        raise ScenarioError(f"scenario {name} returned {type(result).__name__}, not ScenarioResult")
    model = _run_model_line(entry, setup, parameters, result, built)
    footer = model + (f" (+{len(built) - 1} more: \"models\" in the JSON)" if len(built) > 1
                      else "")
    units = {p.name: p.unit for p in entry.parameters}
    document = {
        "scenario": name,
        "description": entry.description,
        "package_version": package_version(),
        "inputs": {**(setup.describe() if entry.uses_vehicle else
                      {"tyre": setup.describe()["front_tyre"] or "bakker1987"}),
                   "parameters": vars(parameters), "parameter_units": units, **result.inputs,
                   "files": input_files(setup, entry.uses_vehicle)},
        "model": model,
        **({"models": built} if len(built) > 1 else {}),
        "metrics": result.metrics,
    }
    if result.figure is not None and model:
        result.figure.text(0.995, 0.003, f"model: {footer}", ha="right", va="bottom",
                           fontsize=7, color="0.35")
    if result.cases:
        document["csv_format"] = ("long: one row per sample and case; case columns "
                                  + ", ".join(dict.fromkeys(k for v in result.cases.values()
                                                            for k in v)))
    if result.notes:
        document["notes"] = list(result.notes)
    if out_dir is not None:
        write_outputs(out_dir, name, document, result.columns, result.figure, result.cases)
    elif result.figure is not None:
        import matplotlib.pyplot as plt
        plt.close(result.figure)
    return RunDocument(_jsonable(document)), result
