"""Vehicle parameters: a typed, frozen dataclass read from TOML and validated at load.

A vehicle file (see vehicle/data/midsize_sedan.toml) holds one value per field below, every key
carrying its SI unit in its name, plus the tyres per axle (``tyre_front``, ``tyre_rear``: a shipped
tyre name or a coefficient file path, relative paths taken from the vehicle file's folder) and an
optional ``[sources]`` table that gives a source or justification for each key. Unknown keys, values
out of range and static wheel loads outside a tyre's ``load_range_n`` raise
:class:`vehicle.VehicleError` naming the file, the key, the value, its unit and the valid range.

Optional keys and what a file without them gets (the only estimates the loader makes; the
estimate is then named in ``sources``):

* ``width_m`` (overall width without mirrors): the widest track + 0.25 m (a tyre's width and the
  body beyond it: ``WIDTH_BEYOND_TRACK_M``);
* ``length_m`` (overall length): the wheelbase + 1.9 m of overhangs (``OVERHANGS_M``, front
  and rear together, typical of passenger cars);
* ``gravity_m_s2``: standard gravity :data:`vehicle.GRAVITY_M_S2`;
* ``[chassis]`` (with ``[chassis.front]``, ``[chassis.rear]``: :class:`vehicle.suspension.Chassis`,
  kinematics and compliance per axle, the roll stiffness, its split, damping and inertia): a
  rigid chassis (no kinematics or compliance, rigid in roll) with the front share of the roll
  stiffness 0.5, or that of a top-level ``roll_stiffness_front_fraction`` (the key of files
  written before the chassis table; with a ``[chassis]`` table it belongs inside it);
* ``[steering]`` (:class:`vehicle.steering.Steering`: ratio, stiffness, trail, scrub radius): a
  rigid steering of ratio 1 (the steering-wheel angle is the road-wheel angle).

``[sources]`` names a chassis or steering key by its dotted path, e.g.
``"chassis.front.roll_steer_deg_per_deg"`` or ``"steering.ratio"``. ``p.rigid()`` is the same car
with a rigid chassis and a rigid steering of the same ratio (the models before issue 12), and
``p.replace(**{"chassis.front.roll_steer_deg_per_deg": 0.12})`` changes one coefficient
(:func:`quantity_names` lists every numeric path).

Tyres per corner. ``p.corner_tyres`` is (front left, front right, rear left, rear right), each
axle's tyre ``mounted_on`` its side: a .tir tyre measured on one side (TYRESIDE) is mirrored on
the other, as MF-Tyre does (:mod:`tyre.mf6_tyre`); a tyre without a side (the 1987 sets) is the
same object on both. The wheel radius: when a tyre's data give an effective rolling radius (a
.tir file) that differs from ``wheel_radius_m`` by more than :data:`WHEEL_RADIUS_TOLERANCE` (5 %)
at the static wheel load, loading and every validated copy warn (:class:`WheelRadiusWarning`,
naming both values and the file): the model's wheel speeds and slip ratios use
``wheel_radius_m``.
"""

from __future__ import annotations

from tyre.files import read_toml

import dataclasses
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tyre
from tyre.typing import ArrayLike

from vehicle import steering as _steering
from vehicle import suspension as _suspension
from vehicle.constants import GRAVITY_M_S2
from vehicle.errors import VehicleError

DATA = Path(__file__).parent / "data"
DRIVE_LAYOUTS = ("front", "rear", "all")
WIDTH_BEYOND_TRACK_M = 0.25   # estimate: overall width = widest track + this
OVERHANGS_M = 1.9             # estimate: overall length = wheelbase + this
WHEEL_RADIUS_TOLERANCE = 0.05  # |wheel_radius_m / tyre's rolling radius - 1| above this warns


class WheelRadiusWarning(UserWarning):
    """The vehicle's wheel radius and its tyre file's rolling radius differ by more than 5 %."""


@dataclass(frozen=True)
class VehicleParameters:
    """A planar vehicle model's data, SI units in every name.

    Geometry and mass: ``mass_kg`` total mass; ``yaw_inertia_kg_m2`` about the vertical axis through
    the CG; ``wheelbase_m``; ``cg_to_front_axle_m`` (a; b = wheelbase - a); ``cg_height_m`` above
    the ground; ``track_front_m``, ``track_rear_m``.
    Roll (lateral load transfer): ``roll_centre_height_front_m`` / ``_rear_m`` above the ground;
    the roll stiffness, its front share (``roll_stiffness_front_fraction``, a read-only alias of
    ``chassis.roll_stiffness_front_fraction``), damping and inertia are in ``chassis``.
    Wheels: ``static_camber_front_rad`` / ``_rear_rad``, SAE sign per side: negative = top of the
    wheel leaning towards the vehicle's centre line, mirrored left/right (the tyre's gamma is
    +camber on the left wheel and -camber on the right, gamma > 0 = top leaning to +y);
    ``wheel_radius_m`` (effective rolling radius); ``wheel_inertia_kg_m2`` spin inertia of one
    wheel with its share of brake and drive line.
    Resistances: ``drag_area_m2`` (c_d A), ``air_density_kg_m3``, ``rolling_resistance_coefficient``
    (1, force per unit wheel load).
    Driveline and brakes: ``drive_layout`` "front" | "rear" | "all"; ``drive_front_fraction`` (1)
    front share of the drive force (used for "all"); ``brake_front_fraction`` (1) front share of
    the brake force (brake balance).
    Steering: ``ackermann_factor`` (1): 0 parallel steer, 1 full Ackermann geometry about the rear
    axle; ``max_steer_rad`` road-wheel steer limit (checked by :meth:`check_steer`).
    Overall dimensions (lane and cone layouts of the manoeuvres): ``width_m`` (without
    mirrors, >= the widest track) and ``length_m`` (> wheelbase).
    ``gravity_m_s2`` (default standard gravity, :data:`vehicle.GRAVITY_M_S2`).
    ``tyre_front``, ``tyre_rear``: :class:`tyre.Tyre` objects.
    ``chassis``: :class:`vehicle.suspension.Chassis` (kinematics and compliance per axle, roll);
    ``steering``: :class:`vehicle.steering.Steering` (ratio and stiffness between the steering
    wheel and the road wheels).
    """

    name: str
    mass_kg: float
    yaw_inertia_kg_m2: float
    wheelbase_m: float
    cg_to_front_axle_m: float
    cg_height_m: float
    track_front_m: float
    track_rear_m: float
    roll_centre_height_front_m: float
    roll_centre_height_rear_m: float
    static_camber_front_rad: float
    static_camber_rear_rad: float
    wheel_radius_m: float
    wheel_inertia_kg_m2: float
    drag_area_m2: float
    air_density_kg_m3: float
    rolling_resistance_coefficient: float
    drive_layout: str
    drive_front_fraction: float
    brake_front_fraction: float
    ackermann_factor: float
    max_steer_rad: float
    width_m: float
    length_m: float
    tyre_front: tyre.Tyre = field(compare=False)
    tyre_rear: tyre.Tyre = field(compare=False)
    chassis: _suspension.Chassis = field(default_factory=_suspension.rigid)
    steering: _steering.Steering = field(default_factory=_steering.rigid)
    gravity_m_s2: float = GRAVITY_M_S2
    description: str = ""
    source: str = ""
    sources: tuple = ()   # ((key, source text), ...) from the file's [sources] table

    # ------------------------------------------------------------------ derived quantities
    @property
    def cg_to_rear_axle_m(self) -> float:
        """b = wheelbase - a, m."""
        return self.wheelbase_m - self.cg_to_front_axle_m

    @property
    def static_axle_loads_n(self) -> tuple[float, float]:
        """(front, rear) static axle loads, N: m g b / L and m g a / L."""
        w = self.mass_kg * self.gravity_m_s2
        return (w * self.cg_to_rear_axle_m / self.wheelbase_m,
                w * self.cg_to_front_axle_m / self.wheelbase_m)

    @property
    def static_wheel_loads_n(self) -> tuple[float, float]:
        """(front, rear) static load of one wheel, N."""
        front, rear = self.static_axle_loads_n
        return 0.5 * front, 0.5 * rear

    @property
    def drive_front_share(self) -> float:
        """Front share of the drive force implied by ``drive_layout``."""
        return {"front": 1.0, "rear": 0.0, "all": self.drive_front_fraction}[self.drive_layout]

    @property
    def roll_stiffness_front_fraction(self) -> float:
        """The front axle's share (1) of the roll stiffness:
        ``chassis.roll_stiffness_front_fraction``."""
        return self.chassis.roll_stiffness_front_fraction

    @property
    def is_rigid(self) -> bool:
        """True when the chassis and the steering are rigid (:meth:`rigid`)."""
        return self.chassis == self.chassis.rigid() and self.steering == self.steering.rigid()

    def source_of(self, key: str) -> str:
        return dict(self.sources).get(key, "")

    @property
    def corner_tyres(self) -> tuple:
        """(front left, front right, rear left, rear right): each axle's tyre mounted on its
        side (:meth:`tyre.Tyre.mounted_on`; module docstring). The same object where no
        mirroring is needed, so ``corner_tyres[0] is corner_tyres[1]`` for a tyre without side."""
        cached = self.__dict__.get("_corner_tyres")
        if cached is None or cached[0] is not self.tyre_front or cached[1] is not self.tyre_rear:
            tyres = tuple(t.mounted_on(side) for t in (self.tyre_front, self.tyre_rear)
                          for side in ("left", "right"))
            cached = (self.tyre_front, self.tyre_rear, tyres)
            self.__dict__["_corner_tyres"] = cached
        return cached[2]

    # ------------------------------------------------------------------ copies
    def replace(self, **changes: Any) -> "VehicleParameters":
        """A validated copy with some fields replaced (tyres may be names, paths or Tyre objects).

        A chassis or steering coefficient is named by its dotted path (``**{"chassis.front.
        roll_steer_deg_per_deg": 0.12, "steering.ratio": 16.0}``, see :func:`quantity_names`);
        ``roll_stiffness_front_fraction`` is ``chassis.roll_stiffness_front_fraction``."""
        changes = dict(changes)
        for key in ("tyre_front", "tyre_rear"):
            if key in changes:
                changes[key] = _as_tyre(changes[key], "replace()", key, Path.cwd())
        if "roll_stiffness_front_fraction" in changes:
            changes["chassis.roll_stiffness_front_fraction"] = changes.pop(
                "roll_stiffness_front_fraction")
        dotted = {k: changes.pop(k) for k in list(changes) if "." in k}
        names = {f.name for f in dataclasses.fields(self)}
        for key in changes:
            if key not in names:
                raise VehicleError(f"replace(): unknown parameter {key!r}; expected one of "
                                   f"{sorted(names | set(quantity_names()))}")
        for key in ("chassis", "steering"):
            kind = _suspension.Chassis if key == "chassis" else _steering.Steering
            if key in changes and not isinstance(changes[key], kind):
                raise VehicleError(f"replace(): {key} = {changes[key]!r}; expected a "
                                   f"{kind.__module__}.{kind.__name__}")
        new = dataclasses.replace(self, **changes)
        if dotted:
            new = dataclasses.replace(new, **_with_paths(new, dotted, "replace()"))
        validate(new, "replace()")
        return new

    def rigid(self) -> "VehicleParameters":
        """The same car with a rigid chassis (no kinematics, compliance or toe; rigid in roll,
        same roll-stiffness split) and a rigid steering of the same ratio: the planar rigid
        body of the models before the chassis (issue 12), for today's results and the
        closed-form checks."""
        return self.replace(chassis=self.chassis.rigid(), steering=self.steering.rigid())

    def with_tyres(self, front: tyre.Tyre | str | Path | None = None,
                   rear: tyre.Tyre | str | Path | None = None) -> "VehicleParameters":
        """A copy with other tyres: each a shipped name, a coefficient file path or a tyre.Tyre."""
        changes = {}
        if front is not None:
            changes["tyre_front"] = front
        if rear is not None:
            changes["tyre_rear"] = rear
        return self.replace(**changes)

    def check_steer(self, steer_angle_rad: ArrayLike) -> None:
        """Raise VehicleError if a numeric road-wheel steer angle exceeds ``max_steer_rad``."""
        import numpy as np
        values = np.abs(np.asarray(steer_angle_rad, dtype=float))
        if values.size == 0:
            return
        finite = values[np.isfinite(values)]      # NaN is reported by the integrators
        value = float(finite.max()) if finite.size else 0.0
        if not value <= self.max_steer_rad:
            raise VehicleError(f"steer angle {value!r} rad exceeds max_steer_rad; expected "
                               f"|steer| <= {self.max_steer_rad:g} rad")


# ---------------------------------------------------------------------- validation

_NUMBER_FIELDS = [f.name for f in dataclasses.fields(VehicleParameters)
                  if f.type in ("float", float)]


def _unit(key: str) -> str:
    for suffix, unit in (("_kg_m2", "kg m^2"), ("_kg_m3", "kg/m^3"), ("_m_s2", "m/s^2"),
                         ("_m2", "m^2"), ("_kg", "kg"), ("_rad", "rad"), ("_m", "m")):
        if key.endswith(suffix):
            return unit
    return "(1)"


def _ranges(p: VehicleParameters) -> dict:
    """key -> (low, high, low_open, high_open) for every numeric field (some depend on others)."""
    inf = math.inf
    cam_f = min(p.tyre_front.camber_max_rad, 0.5)
    cam_r = min(p.tyre_rear.camber_max_rad, 0.5)
    return {
        "mass_kg": (0.0, 1e5, True, False),
        "yaw_inertia_kg_m2": (0.0, 1e6, True, False),
        "wheelbase_m": (0.0, 20.0, True, False),
        "cg_to_front_axle_m": (0.0, p.wheelbase_m, True, True),
        "cg_height_m": (0.0, 5.0, True, False),
        "track_front_m": (0.0, 5.0, True, False),
        "track_rear_m": (0.0, 5.0, True, False),
        "roll_centre_height_front_m": (-0.5, p.cg_height_m, False, False),
        "roll_centre_height_rear_m": (-0.5, p.cg_height_m, False, False),
        "static_camber_front_rad": (-cam_f, cam_f, False, False),
        "static_camber_rear_rad": (-cam_r, cam_r, False, False),
        "wheel_radius_m": (0.0, 2.0, True, False),
        "wheel_inertia_kg_m2": (0.0, 100.0, True, False),
        "drag_area_m2": (0.0, 20.0, False, False),
        "air_density_kg_m3": (0.0, 2.0, True, False),
        "rolling_resistance_coefficient": (0.0, 0.1, False, False),
        "drive_front_fraction": (0.0, 1.0, False, False),
        "brake_front_fraction": (0.0, 1.0, False, False),
        "ackermann_factor": (-1.0, 2.0, False, False),
        "max_steer_rad": (0.0, 1.4, True, False),
        "width_m": (max(p.track_front_m, p.track_rear_m), 6.0, False, False),
        "length_m": (p.wheelbase_m, 30.0, True, False),
        "gravity_m_s2": (0.0, inf, True, True),
    }


def _range_text(low, high, low_open, high_open, unit):
    return f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'} {unit}"


def validate(p: VehicleParameters, where: str) -> None:
    """Raise VehicleError for the first non-physical value (names where, key, value, unit, range)."""
    for key in ("tyre_front", "tyre_rear"):
        if not isinstance(getattr(p, key), tyre.Tyre):
            raise VehicleError(f"{where}: {key} = {getattr(p, key)!r} is not a tyre.Tyre")
    for key, (low, high, low_open, high_open) in _ranges(p).items():
        value = getattr(p, key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise VehicleError(f"{where}: {key} = {value!r} is not a number; expected a value in "
                               f"{_range_text(low, high, low_open, high_open, _unit(key))}")
        ok = (math.isfinite(value) or (high == math.inf and value < math.inf)) and (
            (value > low if low_open else value >= low)
            and (value < high if high_open else value <= high))
        if not ok:
            extra = {"cg_to_front_axle_m": " (the CG must lie between the axles)",
                     "width_m": " (at least the widest track)",
                     "length_m": " (longer than the wheelbase)"}.get(key, "")
            raise VehicleError(f"{where}: {key} = {value!r} {_unit(key)} is out of range{extra}; "
                               f"expected {_range_text(low, high, low_open, high_open, _unit(key))}")
    if not isinstance(p.chassis, _suspension.Chassis):
        raise VehicleError(f"{where}: chassis = {p.chassis!r} is not a vehicle.suspension.Chassis")
    if not isinstance(p.steering, _steering.Steering):
        raise VehicleError(f"{where}: steering = {p.steering!r} is not a "
                           f"vehicle.steering.Steering")
    _suspension.check(p, p.chassis, f"{where}: [chassis]")
    if p.drive_layout not in DRIVE_LAYOUTS:
        raise VehicleError(f"{where}: drive_layout = {p.drive_layout!r}; expected one of "
                           f"{list(DRIVE_LAYOUTS)}")
    for axle, load, t in zip(("front", "rear"), p.static_wheel_loads_n,
                             (p.tyre_front, p.tyre_rear)):
        low, high = t.load_range_n
        if not (low <= load <= high and load > 0.0):
            raise VehicleError(
                f"{where}: static {axle} wheel load {load:.6g} N (from mass_kg = {p.mass_kg!r}, "
                f"cg_to_front_axle_m = {p.cg_to_front_axle_m!r}, wheelbase_m = {p.wheelbase_m!r}) "
                f"is outside the load range of tyre_{axle} {t.name!r}; expected "
                f"[{low:g}, {high:g}] N")
        _check_wheel_radius(p, axle, t, load, where)


def wheel_radius_mismatch(p: VehicleParameters, t, load_n: float):
    """(relative difference, the tyre's effective rolling radius [m]) of ``wheel_radius_m``
    against a tyre's rolling radius at ``load_n`` [N], or None when the tyre gives none (the
    1987 sets) or holds a batch or symbols."""
    if t.is_batch or t.backend().name == "casadi":
        return None
    radius = t.effective_rolling_radius(load_n)
    if radius is None:
        return None
    radius = float(radius)
    return abs(p.wheel_radius_m - radius) / radius, radius


def _check_wheel_radius(p: VehicleParameters, axle: str, t, load_n: float, where: str) -> None:
    """WheelRadiusWarning when wheel_radius_m and the tyre file's rolling radius differ > 5 %."""
    found = wheel_radius_mismatch(p, t, load_n)
    if found is None or not found[0] > WHEEL_RADIUS_TOLERANCE:
        return
    difference, radius = found
    unloaded = (f", UNLOADED_RADIUS {t.unloaded_radius_m:.4g} m"
                if t.unloaded_radius_m is not None else "")
    warnings.warn(WheelRadiusWarning(
        f"{where}: wheel_radius_m = {p.wheel_radius_m:.4g} m differs by {100 * difference:.1f} % "
        f"from the effective rolling radius {radius:.4g} m (at the static {axle} wheel load "
        f"{load_n:.0f} N{unloaded}) of tyre_{axle} {t.source or t.name}; expected within "
        f"{100 * WHEEL_RADIUS_TOLERANCE:g} % (the wheel speeds and slip ratios use "
        f"wheel_radius_m)"), stacklevel=_outside_this_package())


def _outside_this_package() -> int:
    """The stacklevel of the first caller outside vehicle/ (the user's line, in a warning)."""
    import sys
    here = str(Path(__file__).resolve().parent)
    frame, level = sys._getframe(1), 1
    while frame.f_back is not None and frame.f_code.co_filename.startswith(here):
        frame, level = frame.f_back, level + 1
    return level


# ---------------------------------------------------------------------- files

_TEXT_FIELDS = ("name", "description", "source", "drive_layout")
_TYRE_FIELDS = ("tyre_front", "tyre_rear")


def _as_tyre(value, where: str, key: str, folder: Path) -> tyre.Tyre:
    if isinstance(value, tyre.Tyre):
        return value
    if isinstance(value, (str, Path)):
        text = str(value)
        candidate = Path(text)
        if candidate.suffix and not candidate.is_absolute() and (folder / candidate).exists():
            text = str(folder / candidate)
        try:
            return tyre.load(text)
        except tyre.TyreError as error:
            raise VehicleError(f"{where}: {key} = {value!r}: {error}") from None
    raise VehicleError(f"{where}: {key} = {value!r}; expected a shipped tyre name "
                       f"({', '.join(tyre.shipped())}), a coefficient file path or a tyre.Tyre")


def from_dict(data: dict, where: str = "<dict>", folder: Path | None = None) -> VehicleParameters:
    """Build validated parameters from the parsed contents of a vehicle file."""
    folder = folder or Path.cwd()
    fields = {f.name: f for f in dataclasses.fields(VehicleParameters)}
    allowed = (set(fields) - {"sources"}) | {"template", "roll_stiffness_front_fraction"}
    for key in data:
        if key == "sources":
            continue
        if key not in allowed:
            raise VehicleError(f"{where}: unknown key {key!r}; expected one of "
                               f"{sorted(allowed)} (and a [sources] table)")
    template = data.get("template", "planar_vehicle")
    if template != "planar_vehicle":
        raise VehicleError(f"{where}: template = {template!r}; expected \"planar_vehicle\"")
    values: dict[str, Any] = {}
    sources = data.get("sources", {})
    if not isinstance(sources, dict):
        raise VehicleError(f"{where}: sources must be a table of key = \"source text\"")
    sources = dict(sources)
    for name, f in fields.items():
        if name == "sources":
            continue
        if name not in data:
            if f.default is not dataclasses.MISSING or f.default_factory is not \
                    dataclasses.MISSING or name in _ESTIMATED_FIELDS:
                continue
            if name == "name":
                values["name"] = Path(where).stem
                continue
            raise VehicleError(f"{where}: missing key {name!r}"
                               + (f" ({_unit(name)})" if name in _NUMBER_FIELDS else ""))
        value = data[name]
        if name in _TYRE_FIELDS:
            values[name] = _as_tyre(value, where, name, folder)
        elif name in _TEXT_FIELDS:
            if not isinstance(value, str):
                raise VehicleError(f"{where}: {name} = {value!r}; expected a string")
            values[name] = value
        elif name == "chassis":
            values[name] = _suspension.Chassis.from_dict(value, where)
        elif name == "steering":
            values[name] = _steering.Steering.from_dict(value, where)
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise VehicleError(f"{where}: {name} = {value!r}; expected a number in "
                                   f"{_unit(name)}")
            values[name] = float(value)
    if "roll_stiffness_front_fraction" in data:       # a file from before the [chassis] table
        if "chassis" in data:
            raise VehicleError(f"{where}: roll_stiffness_front_fraction belongs in the "
                               f"[chassis] table (chassis.roll_stiffness_front_fraction)")
        fraction = data["roll_stiffness_front_fraction"]
        if isinstance(fraction, bool) or not isinstance(fraction, (int, float)):
            raise VehicleError(f"{where}: roll_stiffness_front_fraction = {fraction!r}; "
                               f"expected a number (1)")
        try:
            values["chassis"] = _suspension.rigid(float(fraction))
        except VehicleError as error:
            raise VehicleError(f"{where}: {error}") from None
        if "roll_stiffness_front_fraction" in sources:
            sources["chassis.roll_stiffness_front_fraction"] = sources.pop(
                "roll_stiffness_front_fraction")
    known = set(fields) | set(quantity_names())
    for key, text in sources.items():
        if key not in known or key in ("sources", "chassis", "steering"):
            raise VehicleError(f"{where}: [sources] names unknown key {key!r}")
        if not isinstance(text, str):
            raise VehicleError(f"{where}: [sources] {key} = {text!r}; expected a string")
    for key, text in (("chassis", "Not in the file: a rigid chassis (no kinematics or "
                                  "compliance, rigid in roll)"),
                      ("steering", "Not in the file: a rigid steering of ratio 1")):
        if key not in data:
            sources.setdefault(key, text)
    for key, estimate, text in _estimates(values):
        if key not in values:
            values[key] = estimate
            sources[key] = text
    values["sources"] = tuple(sorted(sources.items()))
    p = VehicleParameters(**values)
    validate(p, where)
    return p


def quantity_names() -> tuple:
    """Every numeric parameter by its path: the numeric fields (``mass_kg``, ...), then the
    chassis's (``chassis.roll_stiffness_n_m_per_rad``, ``chassis.front.roll_steer_deg_per_deg``,
    ...) and the steering's (``steering.ratio``, ...); each a valid key of
    :meth:`VehicleParameters.replace` and of ``[sources]``."""
    names = list(_NUMBER_FIELDS)
    for f in dataclasses.fields(_suspension.Chassis):
        if f.name in _suspension.AXLES:
            names += [f"chassis.{f.name}.{g.name}"
                      for g in dataclasses.fields(_suspension.AxleCompliance)]
        else:
            names.append(f"chassis.{f.name}")
    names += [f"steering.{f.name}" for f in dataclasses.fields(_steering.Steering)]
    return tuple(names)


def _with_paths(p: VehicleParameters, dotted: dict, where: str) -> dict:
    """{"chassis": ..., "steering": ...} with the dotted-path changes applied."""
    known = set(quantity_names())
    chassis, steering = p.chassis, p.steering
    axles: dict[str, dict[str, Any]] = {}
    for key, value in dotted.items():
        if key not in known or "." not in key:
            raise VehicleError(f"{where}: unknown parameter {key!r}; expected one of "
                               f"{sorted(known)}")
        parts = key.split(".")
        if parts[0] == "steering":
            steering = dataclasses.replace(steering, **{parts[1]: value})
        elif len(parts) == 3:
            axles.setdefault(parts[1], {})[parts[2]] = value
        else:
            chassis = dataclasses.replace(chassis, **{parts[1]: value})
    for axle, changes in axles.items():
        replaced: dict[str, Any] = {axle: dataclasses.replace(chassis.axle(axle), **changes)}
        chassis = dataclasses.replace(chassis, **replaced)
    return {"chassis": chassis, "steering": steering}


_ESTIMATED_FIELDS = ("width_m", "length_m")


def _estimates(values: dict):
    """(key, value, source text) of the optional keys a file may leave out (module
    docstring); only those whose inputs are present."""
    out = [("gravity_m_s2", GRAVITY_M_S2, f"Default (not in the file): standard gravity "
                                           f"{GRAVITY_M_S2} m/s^2 (ISO 80000-3)")]
    if "track_front_m" in values and "track_rear_m" in values:
        out.append(("width_m", max(values["track_front_m"], values["track_rear_m"])
                    + WIDTH_BEYOND_TRACK_M,
                    f"Estimate (not in the file): widest track + {WIDTH_BEYOND_TRACK_M:g} m"))
    if "wheelbase_m" in values:
        out.append(("length_m", values["wheelbase_m"] + OVERHANGS_M,
                    f"Estimate (not in the file): wheelbase + {OVERHANGS_M:g} m of overhangs"))
    return out


def read(path) -> VehicleParameters:
    path = Path(path)
    data = read_toml(path, VehicleError, "vehicle file")
    return from_dict(data, str(path), path.parent)


def shipped() -> list[str]:
    """Names of the vehicles that ship with the package."""
    return sorted(p.stem for p in DATA.glob("*.toml"))


def load(name_or_path: VehicleParameters | str | Path) -> VehicleParameters:
    """A shipped vehicle by name ("midsize_sedan") or a vehicle file (.toml) by path."""
    if isinstance(name_or_path, VehicleParameters):
        return name_or_path
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == "" and (DATA / f"{text}.toml").exists():
        path = DATA / f"{text}.toml"
    if path.suffix.lower() == ".toml":
        return read(path)
    raise VehicleError(f"{text!r} is neither a shipped vehicle ({', '.join(shipped())}) nor a "
                       f".toml vehicle file")
