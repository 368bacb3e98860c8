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

import csv
import dataclasses
import io
import json
import hashlib
import math
import os
import re
import tempfile
from contextvars import ContextVar
from glob import escape as glob_escape
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Callable, overload

import numpy as np

from scenarios.errors import ScenarioError

if TYPE_CHECKING:
    import pandas
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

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


def _padded(a: np.ndarray, rows: int) -> np.ndarray:
    if len(a) == rows:
        return a
    if a.dtype.kind in "fc":
        fill = np.full(rows - len(a), np.nan, a.dtype)
    elif a.dtype.kind in "iub":
        a, fill = a.astype(float), np.full(rows - len(a), np.nan)
    else:
        a, fill = a.astype(object), np.full(rows - len(a), None, object)
    return np.concatenate([a, fill])


def _case_tags(cases: dict):
    """(tag, case values) per case; ScenarioError for a bad declaration."""
    out = []
    for tag, values in cases.items():
        if not isinstance(tag, str) or not tag.strip("_"):
            raise ScenarioError(f"case tag {tag!r} must be a non-empty part of column names")
        if not isinstance(values, dict):
            raise ScenarioError(f"case {tag!r}: its values must be a dict, got {values!r}")
        out.append((tag, values))
    return out


def tidy_columns(columns: dict, cases: dict) -> dict[str, np.ndarray]:
    """Long-format columns of ``columns`` split by the case tags (module docstring).

    Each column belongs to the case whose tag its name contains (the longest tag wins); without
    the tag, its name is the quantity's name in the long table (``mf87_deceleration_1_m_s2_time_s``
    with the tag ``mf87_deceleration_1_m_s2_`` is ``time_s``). The result has the case values
    first (in the order the cases name them), then every quantity; each case contributes as many
    rows as its longest column, shorter columns and quantities it lacks are empty (NaN, or ""
    for text). A column that holds no tag is shared: repeated in every case with that many rows,
    or given rows of its own (empty case values) when no case has its length.
    """
    tags = _case_tags(cases)
    keys: list[str] = []
    for _, values in tags:
        keys += [k for k in values if k not in keys]
    members: dict[int, dict[str, np.ndarray]] = {i: {} for i in range(len(tags))}
    shared: dict[str, np.ndarray] = {}
    for name, value in columns.items():
        array = np.atleast_1d(np.asarray(value))
        best = None
        for i, (tag, _) in enumerate(tags):
            if tag in name and (best is None or len(tag) > len(tags[best][0])):
                best = i
        if best is None:
            shared[name] = array
            continue
        quantity = name.replace(tags[best][0], "_", 1).strip("_").replace("__", "_")
        if quantity in members[best]:
            raise ScenarioError(f"columns {name!r} and another of case {tags[best][0]!r} both "
                                f"become {quantity!r} in the long table")
        members[best][quantity] = array
    blocks = []  # (case values, {quantity: array}, rows)
    for i, (_, values) in enumerate(tags):
        rows = max((len(a) for a in members[i].values()), default=0)
        block = {n: a for n, a in shared.items() if len(a) == rows}   # shared columns first
        block.update(members[i])
        blocks.append((values, block, rows))
    lengths = {rows for _, _, rows in blocks}
    for name, array in shared.items():
        if len(array) not in lengths:
            blocks.append(({}, {name: array}, len(array)))
    quantities: list[str] = []
    for _, block, _ in blocks:
        quantities += [n for n in block if n not in quantities]
    clash = [q for q in quantities if q in keys]
    if clash:
        raise ScenarioError(f"case value {clash[0]!r} is also a column name; rename one")
    out: dict[str, np.ndarray] = {}
    for key in keys:
        texts = [values.get(key) for values, _, _ in blocks]
        numeric = all(v is None or (isinstance(v, (int, float, np.number))
                                    and not isinstance(v, bool)) for v in texts)
        parts = [np.full(rows, np.nan if v is None else float(v)) if numeric else
                 np.full(rows, "" if v is None else str(v), dtype=object)
                 for (values, _, rows), v in zip(blocks, texts)]
        out[key] = np.concatenate(parts) if parts else np.array([])
    for name in quantities:
        parts = []
        for _, block, rows in blocks:
            array = block.get(name)  # type: ignore[assignment]  # None: the block lacks it
            if array is None:
                parts.append(np.full(rows, np.nan))
            else:
                parts.append(_padded(array, rows))
        kinds = {p.dtype.kind for p in parts}
        if kinds <= set("fciub"):
            out[name] = np.concatenate([p.astype(float) for p in parts])
        else:
            out[name] = np.concatenate([p.astype(object) for p in parts])
    return out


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


# --------------------------------------------------------------------------------------------
# Running and writing

def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if value is None or isinstance(value, str):
        return value
    if dataclasses.is_dataclass(value):
        return _jsonable(dataclasses.asdict(value))
    return str(value)


def _csv_text(columns: dict) -> str:
    names_ = list(columns)
    arrays = [np.atleast_1d(np.asarray(columns[n])) for n in names_]
    for n, a in zip(names_, arrays):
        if a.ndim != 1:
            raise ScenarioError(f"CSV column {n} is not one-dimensional (shape {a.shape})")
    rows = max((len(a) for a in arrays), default=0)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names_)
    for i in range(rows):
        row = []
        for a in arrays:
            if i >= len(a):
                row.append("")
                continue
            v = a[i]
            if isinstance(v, (float, np.floating)):
                row.append("" if not math.isfinite(v) else repr(float(v)))
            else:
                row.append(str(v))
        writer.writerow(row)
    return buffer.getvalue()


def package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("magic-formula-vd")
    except PackageNotFoundError:  # not installed: the source tree's version
        return "0.1.0+source"


def file_mode() -> int:
    """The mode a new file gets from open(): 0o666 less the process's umask (read without
    changing it where the platform allows: /proc/self/status)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _temporary(out: Path, target: Path) -> tuple[int, Path]:
    """A temporary file beside target, with the mode open() would give target (mkstemp's is
    0600: colleagues and cluster jobs could not read the result)."""
    from scenarios.validation import temporary_prefix
    fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(target), suffix=".tmp", dir=out)
    try:
        os.fchmod(fd, file_mode())
    except (AttributeError, OSError):  # pragma: no cover - platforms without fchmod
        os.chmod(tmp, file_mode())
    return fd, Path(tmp)


def write_outputs(out_dir: str | os.PathLike[str], name: str, document: dict, columns: dict,
                  figure: Figure | None, cases: dict | None = None) -> list[Path]:
    """Write NAME.json, NAME.csv and NAME.png atomically: all three go to temporary files in
    out_dir first and are renamed only when all three are complete. The files get the mode
    open() would give them (0o666 less the umask). With ``cases`` the CSV is long format
    (:func:`tidy_columns`)."""
    from scenarios.validation import clean_stale_temporaries
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    targets = [out / f"{name}.json", out / f"{name}.csv", out / f"{name}.png"]
    for target in targets:   # left by a write that was killed
        clean_stale_temporaries(out, f".{glob_escape(target.name)}.*.tmp")
    temporaries = []
    try:
        json_text = json.dumps(_jsonable(document), indent=2, allow_nan=False) + "\n"
        csv_text = _csv_text(tidy_columns(columns, cases) if cases else columns)
        for target, text in zip(targets[:2], (json_text, csv_text)):
            fd, tmp = _temporary(out, target)
            temporaries.append(tmp)
            with os.fdopen(fd, "w", encoding="utf-8") as handle:
                handle.write(text)
        fd, tmp = _temporary(out, targets[2])
        os.close(fd)
        temporaries.append(tmp)
        if figure is None:
            raise ScenarioError(f"scenario {name} produced no figure")
        figure.savefig(tmp, format="png", dpi=110)
        for tmp, target in zip(temporaries, targets):
            os.replace(tmp, target)
        temporaries = []
    finally:
        for tmp in temporaries:
            try:
                tmp.unlink()
            except OSError:
                pass
        if figure is not None:
            import matplotlib.pyplot as plt
            plt.close(figure)
    return targets


# --------------------------------------------------------------------------------------------
# Provenance: which files the inputs came from

def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 16), b""):
            digest.update(block)
    return digest.hexdigest()


def _shipped_or_path(spec, folder: Path, suffixes: tuple[str, ...]) -> Path | None:
    """The file a vehicle or tyre spec names: a path as given (relative to folder), or the
    shipped file of that name (tyre/data for .tir or tyre suffixes, vehicle/data for a vehicle);
    None for objects, variants' factors aside."""
    if spec is None or not isinstance(spec, (str, os.PathLike)):
        return None
    text = os.fspath(spec).partition("@")[0]
    path = Path(text)
    if path.suffix:
        return path if path.is_absolute() else folder / path
    package = "vehicle" if suffixes == (".toml",) else "tyre"
    for suffix in suffixes:
        candidate = Path(__file__).resolve().parent.parent / package / "data" / f"{text}{suffix}"
        if candidate.exists():
            return candidate
    return None


def _vehicle_file_tyres(path: Path) -> dict[str, str]:
    """tyre_front/tyre_rear of a vehicle file (names or paths relative to its folder)."""
    import tomllib
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    table = data.get("vehicle", data) if isinstance(data.get("vehicle"), dict) else data
    return {k: v for k, v in table.items() if k in ("tyre_front", "tyre_rear")
            and isinstance(v, str)}


def input_files(setup: "Setup", uses_vehicle: bool = True) -> dict[str, dict]:
    """role -> {"path": absolute path, "sha256": digest} of every file the run's vehicle and
    tyres were read from (shipped files included; objects passed from a script have none)."""
    records: dict[str, Path] = {}
    cwd = Path.cwd()
    front, rear = setup.axle_tyres()
    if uses_vehicle:
        vehicle_path = _shipped_or_path(setup.vehicle or "midsize_sedan", cwd, (".toml",))
        if vehicle_path is not None and vehicle_path.suffix.lower() == ".toml":
            records["vehicle"] = vehicle_path
            own = _vehicle_file_tyres(vehicle_path) if vehicle_path.exists() else {}
            if front is None and "tyre_front" in own:
                front_path = _shipped_or_path(own["tyre_front"], vehicle_path.parent,
                                              (".toml", ".tir"))
                if front_path is not None:
                    records["front_tyre"] = front_path
            if rear is None and "tyre_rear" in own:
                rear_path = _shipped_or_path(own["tyre_rear"], vehicle_path.parent,
                                             (".toml", ".tir"))
                if rear_path is not None:
                    records["rear_tyre"] = rear_path
        for role, spec in (("front_tyre", front), ("rear_tyre", rear)):
            path = _shipped_or_path(spec, cwd, (".toml", ".tir"))
            if path is not None:
                records[role] = path
    else:
        path = _shipped_or_path(front if front is not None else "bakker1987", cwd,
                                (".toml", ".tir"))
        if path is not None:
            records["tyre"] = path
    out = {}
    for role, path in records.items():
        if path.is_file():
            out[role] = {"path": str(path.resolve()), "sha256": _sha256(path)}
    return out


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
