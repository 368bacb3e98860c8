"""The .tir tyre (Magic Formula 5.2, 6.1, 6.2) behind the project's :class:`tyre.Tyre` interface.

    t = tyre.load("MagicFormula61_Parameters")     # or any .tir path
    fx, fy, mz = t.forces(kappa, alpha, fz, gamma)  # N, N, N m
    s = t.steady_state(kappa, alpha, fz, gamma, speed_m_s=20.0)   # + Mx, My, radii, stiffnesses

Signs. The project's slip angle and camber follow the 1987 paper (DESIGN.md): positive alpha gives
positive Fy (tan alpha = -V_sy/V_x) and positive gamma leans the wheel top towards +y. A .tir file
uses ISO-W as MF-Tyre/MFeval do: tan alpha_W = +V_sy/|V_x| and gamma_W positive leaning towards -y.
So the equations of :mod:`tyre.mf6` are evaluated at alpha_W = -alpha, gamma_W = -gamma; the axes
(x forward, y left, z up) are the same, so Fx, Fy, Mz, Mx, My are returned unchanged. The inputs
kappa, Fz and the outputs need no conversion.

Tyre side. TYRESIDE of the [MODEL] section says on which side of the vehicle (or test bench) the
tyre was measured: 'LEFT' or 'RIGHT' (:attr:`MF6Tyre.side` "left"/"right"); absent or 'SYMMETRIC'
the tyre has no side (None). ``tyre.load`` evaluates the file as written, as MFeval does (its
reference values for the 'RIGHT' MF 6.1 sample are matched in tests/tyre/test_mf6.py).
:meth:`MF6Tyre.mounted_on` gives the tyre as mounted on a side of the car: on the other side than
it was measured it is mirrored, as MF-Tyre and Adams Tire do ("the tyre characteristics are
mirrored with respect to slip angle zero": conicity, ply steer and every other asymmetric term
change sign together) -- the y axis of the wheel reflected::

    Fx'(kappa, alpha, gamma) =  Fx(kappa, -alpha, -gamma)     My' =  My(...)
    Fy'(kappa, alpha, gamma) = -Fy(kappa, -alpha, -gamma)     Mx' = -Mx(...)
    Mz'(kappa, alpha, gamma) = -Mz(kappa, -alpha, -gamma)

in either sign convention (it maps alpha -> -alpha and gamma -> -gamma whichever way they are
counted); the validity ranges of alpha and gamma mirror with it, slip stiffnesses and radii do
not change. 'SYMMETRIC' is not symmetrised here (Adams zeroes the offsets: use
``without_offsets()``). A vehicle mounts each corner's tyre on its side
(:attr:`vehicle.VehicleParameters.corner_tyres`).

Inflation pressure is a tyre attribute (``pressure_pa``, default INFLPRES of the file;
:meth:`MF6Tyre.with_pressure`); MF 5.2 has none.

Validity ranges ([*_RANGE] sections) -- ``ranges`` of the tyre:

* ``"clamp"`` (default; the published MF-Tyre/MFeval behaviour): inputs outside the file's ranges
  are clamped as :mod:`tyre.mf6` states (kappa, alpha, gamma, Fz <= FZMAX, pressure; FZMIN in Mz,
  Mx, My). The checked methods report it: a :class:`RangeWarning` names the input, the value and
  the range. :meth:`MF6Tyre.forces_unchecked` clamps without a report (inner loops);
  :meth:`MF6Tyre.out_of_range` lists what would be clamped.
* ``"raise"``: an input outside a range raises :class:`tyre.TyreError` (a lifted wheel, Fz <= 0,
  is always allowed and gives zero force).
* ``"extrapolate"``: no range clamps (MFeval useMode 2xx).
Always: Fz -> max(Fz, 0), the curvature factors E <= 1, |alpha| < 90 deg and |gamma| < 90 deg.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from tyre import backend as _backend
from tyre import mf6
from tyre import tir as _tir
from tyre.errors import TyreError
from tyre.base import SIDES, Tyre, check_factor, check_side, factor_label, unsupported_quantities
from tyre.base import check_numeric as _check_numeric
from tyre.registry import register, template_of_version
from tyre.typing import ArrayLike, Backend

RANGE_MODES = ("clamp", "raise", "extrapolate")
TYRESIDE_VALUES = ("LEFT", "RIGHT", "SYMMETRIC")   # what a file's TYRESIDE may say

# variant factor -> the scaling factors (lambda) it multiplies; keyword names as MF87Tyre.variant
VARIANT_SCALING = {
    "cornering_stiffness": ("LKY",),        # Kya (4.E25); also the trail slopes Bt, Br (4.E40, 4.E45)
    "longitudinal_stiffness": ("LKX",),     # Kxk (4.E15)
    "peak": ("LMUX", "LMUY"),               # mux, muy (4.E13), (4.E23): Dx, Dy; B follows (4.E16, 26)
    "side_force_peak": ("LMUY",),
    "brake_force_peak": ("LMUX",),
    "aligning_torque_peak": ("LTR", "LRES"),  # Dt (4.E42) and Dr (4.E47): Mz0 scales at gamma = 0
    "camber_stiffness": ("LKYC",),          # Kyg0 (4.E30), SVyg (4.E28)
}

VARIANT_QUANTITIES = tuple(VARIANT_SCALING) + mf6.SCALING_FACTORS

# MF6Tyre.offset_parameters: the coefficients that shift the pure-slip curves off the origin
# (PHX*, PVX*, PHY*, PVY*: 4.E17-18, 4.E27, 4.E29; QHZ*: 4.E35; QDZ6-7: Mzr at zero camber, 4.E47)
# or break mirror symmetry in another way: PEY3 (4.E24), RHX1 (4.E57), RVY1-2 (4.E67), RBY3
# (4.E62), QBZ4, QDZ3 (A58, A60), QEZ4 (4.E44), SSZ1 (A56). With them zero,
# forces(kappa, -alpha, fz, -gamma) = (Fx, -Fy, -Mz) to the last bit (tests/tyre/test_contract.py).
OFFSET_PARAMETERS = ("PHX1", "PHX2", "PVX1", "PVX2", "PHY1", "PHY2", "PVY1", "PVY2", "PEY3",
                     "RHX1", "RVY1", "RVY2", "RBY3", "QHZ1", "QHZ2", "QBZ4", "QDZ3", "QEZ4",
                     "QDZ6", "QDZ7", "SSZ1")

# MF6Tyre.parameter_names: every field but the version key and the validity ranges
PARAMETER_NAMES = tuple(key for key in mf6.FIELDS
                        if key != "FITTYP" and key not in mf6.RANGE_FIELDS)


class RangeWarning(UserWarning):
    """An input lay outside the validity range of a .tir file and was clamped to it."""


def measured_side(tir) -> str | None:
    """The side a .tir file was measured on, from TYRESIDE: "left", "right", or None (absent or
    'SYMMETRIC'); another value raises TyreError naming the file and line."""
    if tir is None:
        return None
    entry = tir.entry("TYRESIDE")
    if entry is None:
        return None
    value = entry.value
    text = value.strip().upper() if isinstance(value, str) else None
    if text not in TYRESIDE_VALUES:
        raise TyreError(f"{tir.where('TYRESIDE')}: TYRESIDE = {value!r}; expected one of "
                        f"{', '.join(repr(v) for v in TYRESIDE_VALUES)}")
    return None if text == "SYMMETRIC" else text.lower()


@dataclass(frozen=True)
class Validity:
    """The file's validity ranges in the project's conventions (SI; alpha, gamma sign-flipped)."""

    slip_ratio: tuple
    slip_angle_rad: tuple
    camber_rad: tuple
    load_n: tuple
    pressure_pa: tuple


@dataclass(frozen=True)
class SteadyState:
    """Everything :meth:`MF6Tyre.steady_state` evaluates, SI, project axes and signs."""

    longitudinal_force_n: object
    lateral_force_n: object
    aligning_torque_nm: object
    overturning_moment_nm: object
    rolling_resistance_moment_nm: object
    cornering_stiffness_n_per_rad: object      # dFy/dalpha at the shifted origin, > 0 (= -Kya_W)
    longitudinal_slip_stiffness_n: object      # Kxk, N per unit slip ratio
    longitudinal_friction: object              # mux
    lateral_friction: object                   # muy
    pneumatic_trail_m: object                  # t of combined slip (4.E73)
    residual_torque_nm: object                 # Mzr (4.E75)
    angular_speed_rad_s: object                # Omega with Omega R_e = V (1 + kappa)
    effective_rolling_radius_m: object         # R_e(Fz, Omega)
    loaded_radius_m: object                    # R_l(Fz, Fx, Fy, gamma, Omega)
    contact_half_length_m: object              # a (paper eq. 9)
    contact_half_width_m: object               # b (paper eq. 10)


@register("MF52", "MF61", "MF62")
class MF6Tyre(Tyre):
    """A tyre of a .tir property file: Magic Formula 5.2, 6.1 or 6.2 (:mod:`tyre.mf6`)."""

    file_suffixes = (".tir",)
    combination = native_combination = "mf6"
    offset_parameters = OFFSET_PARAMETERS

    def __init__(self, parameters: Any, tir: _tir.TirFile | None = None, ranges: str = "clamp",
                 pressure_pa: float | None = None, mirrored: bool = False):
        if ranges not in RANGE_MODES:
            raise TyreError(f"ranges = {ranges!r}; expected one of {RANGE_MODES}")
        self.coefficients = parameters
        self.tir = tir
        self.name = parameters.name
        self.version = parameters.version
        self.template = template_of_version(parameters.version)
        self.ranges = ranges
        # the side of the measurement (TYRESIDE) and the side this object stands for
        self.measured_side = measured_side(tir)
        if mirrored and self.measured_side is None:
            raise TyreError(f"{self.name}: mirrored = True needs a tyre side; the file gives no "
                            f"TYRESIDE 'LEFT' or 'RIGHT'")
        self.mirrored = bool(mirrored)
        self.side = (self.measured_side if not mirrored
                     else SIDES[1 - SIDES.index(self.measured_side)])
        # Fy, Mz, Mx = sign * (file's); alpha_W = -sign * alpha, gamma_W = -sign * gamma
        self._lateral_sign = -1.0 if self.mirrored else 1.0
        p = parameters
        if self.mirrored:   # alpha_W = alpha, gamma_W = gamma: the file's ranges as they are
            self.validity = Validity((p.KPUMIN, p.KPUMAX), (p.ALPMIN, p.ALPMAX),
                                     (p.CAMMIN, p.CAMMAX), (p.FZMIN, p.FZMAX),
                                     (p.PRESMIN, p.PRESMAX))
        else:
            self.validity = Validity((p.KPUMIN, p.KPUMAX), (-p.ALPMAX, -p.ALPMIN),
                                     (-p.CAMMAX, -p.CAMMIN), (p.FZMIN, p.FZMAX),
                                     (p.PRESMIN, p.PRESMAX))
        self.load_range_n = (p.FZMIN, p.FZMAX)
        self.camber_max_rad = max(abs(p.CAMMIN), abs(p.CAMMAX))
        self.unloaded_radius_m = p.UNLOADED_RADIUS
        self.source = str(getattr(tir, "source", "")) if tir is not None else ""
        if pressure_pa is None:
            pressure_pa = p.INFLPRES
        elif self.version == "5.2":
            raise TyreError(f"{self.name}: MF 5.2 has no inflation pressure terms; "
                            f"pressure_pa = {pressure_pa!r} cannot be set")
        _check_numeric("inflation pressure", pressure_pa, "Pa", 0.0, math.inf)
        self.pressure_pa = pressure_pa
        if self.version != "5.2":
            self._report("inflation pressure", pressure_pa, "Pa", self.validity.pressure_pa)

    # ------------------------------------------------------------------ construction

    @classmethod
    def read(cls, path: str | Path, ranges: str = "clamp") -> "MF6Tyre":
        """The tyre of a .tir file."""
        tir = _tir.read(path)
        return cls(mf6.parameters_from_tir(tir), tir, ranges)

    def _copy(self, parameters=None, **changes):
        kwargs = dict(parameters=parameters or self.coefficients, tir=self.tir, ranges=self.ranges,
                      pressure_pa=None if self.version == "5.2" else self.pressure_pa,
                      mirrored=self.mirrored)
        kwargs.update(changes)
        return MF6Tyre(**kwargs)

    def mounted_on(self, side: str) -> "MF6Tyre":
        """This tyre mounted on the ``side`` ("left" or "right") of a vehicle: itself when it
        was measured on that side or has no side (TYRESIDE absent or 'SYMMETRIC'), else the
        mirrored tyre (module docstring; the same object on every call, and its own mirror's
        mirror is this tyre)."""
        side = check_side(side)
        if self.side is None or side == self.side:
            return self
        cached = self.__dict__.get("_mirror")
        if cached is None:
            cached = self._copy(mirrored=not self.mirrored)
            cached.__dict__["_mirror"] = self
            self.__dict__["_mirror"] = cached
        return cached

    def with_pressure(self, pressure_pa: float) -> "MF6Tyre":
        """This tyre at another inflation pressure [Pa] (MF 6.x)."""
        return self._copy(pressure_pa=pressure_pa)

    def with_ranges(self, ranges: str) -> "MF6Tyre":
        """This tyre with another treatment of the validity ranges ("clamp", "raise", "extrapolate")."""
        return self._copy(ranges=ranges)

    def replace(self, **changes: Any) -> "MF6Tyre":
        """A copy with some coefficients (fields of :class:`tyre.mf6.MF6Parameters`) replaced."""
        unknown = [k for k in changes if k not in mf6.FIELDS and k != "name"]
        if unknown:
            raise TyreError(f"{self.name}: unknown coefficient(s) {unknown}")
        return self._copy(dataclasses.replace(self.coefficients, **changes))

    def variant_quantities(self) -> tuple[str, ...]:
        """The factors of :data:`VARIANT_SCALING` (named as for the 1987 tyre), then every
        scaling factor of the file by its own name (``LMUY``, ``LKY``, ...)."""
        return VARIANT_QUANTITIES

    def variant(self, name: str | None = None, scaling: Mapping[str, ArrayLike] | None = None,
                **factors: ArrayLike) -> "MF6Tyre":
        """A hypothetical tyre through the scaling factors (lambda) of the file.

        Factors multiply the file's scaling factors (1 = unchanged; a float, a numpy array (M,)
        for a batch of M tyres, or a CasADi symbol), with the keyword names of
        :meth:`tyre.MF87Tyre.variant`: cornering_stiffness (LKY), longitudinal_stiffness (LKX),
        peak (LMUX and LMUY), side_force_peak (LMUY), brake_force_peak (LMUX),
        aligning_torque_peak (LTR and LRES: the trail and residual torque peaks, so Mz0 scales at
        zero camber), camber_stiffness (LKYC); or a scaling factor by its name (``LEY=0.9``;
        ``scaling={"LEY": 0.9}`` is the same). The effect of each lambda is the published model's
        (Pacejka 2012, sec. 4.3.2): e.g. LKY also scales the trail slope Bt, LMUY divides it, so
        the trail keeps its shape against Fy. ``aligning_stiffness`` of the 1987 tyre has no
        separate lambda in MF 6 (the trail slope is tied to LKY/LMUY) and is refused.
        """
        factors = {**factors, **(scaling or {})}
        unsupported_quantities(
            self, factors, "; MF 6 has no separate lambda for the aligning stiffness (use "
            "aligning_torque_peak or LTR)" if "aligning_stiffness" in factors else "")
        multipliers: dict[str, object] = {}
        for key, value in factors.items():
            factor = check_factor(key, value)
            for field in VARIANT_SCALING.get(key, (key,)):
                multipliers[field] = multipliers.get(field, 1.0) * factor
        p = self.coefficients
        changes = {f: getattr(p, f) * m for f, m in multipliers.items()}
        changes["name"] = name or f"{p.name} {factor_label(factors)}"
        varied = dataclasses.replace(p, **changes)
        if not any(_backend.is_symbolic(v) for v in multipliers.values()):
            # a hypothetical tyre must keep physical pure-slip laws over the file's loads
            reason = mf6.physical_violation(varied, reference=p, pressure=self.pressure_pa)
            if reason:
                raise TyreError(f"variant {factor_label(factors) or 'x1'} of {p.name}: {reason}")
        return self._copy(varied)

    # ------------------------------------------------------------------ parameters

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """The coefficients of the file (SI, named as in it) except FITTYP and the validity
        ranges: scaling factors L*, P*/Q*/R*/S* coefficients, dimensions and stiffnesses."""
        return PARAMETER_NAMES

    def _parameter_values(self) -> list:
        return [getattr(self.coefficients, key) for key in PARAMETER_NAMES]

    def with_parameters(self, vector: ArrayLike) -> "MF6Tyre":
        """This tyre (same file, ranges mode, pressure) with the coefficients of ``vector``
        (numeric or CasADi SX/MX) in the order of :attr:`parameter_names`."""
        values = dict(zip(PARAMETER_NAMES, self._vector_entries(vector)))
        return self._copy(dataclasses.replace(self.coefficients, **values))

    def save(self, path: str | Path) -> Path:
        """Write a .tir file (SI) with this tyre's coefficients; unknown keys of the source kept."""
        p = self.coefficients
        values: dict[str, Any] = {}
        for key in mf6.FIELDS:
            value = getattr(p, key)
            if not isinstance(value, float):
                raise TyreError(f"{self.name}: {key} = {value!r} is not a number; a batch or "
                                f"symbolic tyre cannot be saved")
            if not math.isfinite(value):
                continue  # an unbounded range: the file says nothing
            if self.tir is not None and self.tir.entry(key) is None:
                if key in p.defaults_applied and value == mf6.DEFAULTS.get(key):
                    continue  # still the default: leave the file as it was
                section = "SCALING_COEFFICIENTS" if key.startswith("L") else "COEFFICIENTS"
                values[key] = (section, value)
                continue
            values[key] = value
        if self.version != "5.2":
            values["INFLPRES"] = float(self.pressure_pa)
        base = self.tir or _tir.parse("[MODEL]\n", self.name)
        return _tir.write(base.replace_values(values), path)

    # ------------------------------------------------------------------ checks

    def _report(self, what, value, unit, bounds, mode=None):
        """Clamp mode: warn when a numeric input leaves its range; raise mode: raise."""
        mode = mode or self.ranges
        if mode == "extrapolate" or _backend.is_symbolic(value):
            return
        array = np.asarray(value, dtype=float)
        if array.size == 0:
            return
        low, high = float(array.min()), float(array.max())
        lo, hi = bounds
        if low >= lo and high <= hi:
            return
        bad = low if low < lo else high
        message = (f"{self.name}: {what} = {bad!r} {unit} is outside the file's validity range "
                   f"[{lo:g}, {hi:g}] {unit}")
        if mode == "raise":
            raise TyreError(message)
        warnings.warn(RangeWarning(message + "; clamped to it (MF-Tyre behaviour)"), stacklevel=4)

    def out_of_range(self, kappa: ArrayLike = 0.0, alpha: ArrayLike = 0.0,
                     fz: ArrayLike | None = None, gamma: ArrayLike = 0.0) -> list[str]:
        """Messages for the numeric inputs that the ranges would clamp (empty: none)."""
        out = []
        for what, value, unit, bounds in self._items(kappa, alpha, fz, gamma):
            try:
                self._report(what, value, unit, bounds, mode="raise")
            except TyreError as error:
                out.append(str(error))
        return out

    def _items(self, kappa, alpha, fz, gamma):
        v = self.validity
        items = []
        if kappa is not None:
            items.append(("slip ratio kappa", kappa, "(1)", v.slip_ratio))
        if alpha is not None:
            items.append(("slip angle alpha", alpha, "rad", v.slip_angle_rad))
        if fz is not None:
            # a lifted wheel (Fz <= 0) is not out of range; loads below FZMIN are only reported
            # through Mz/Mx/My's low-load treatment, which the docstring states
            fz_loaded = np.asarray(fz, dtype=float) if not _backend.is_symbolic(fz) else fz
            items.append(("wheel load fz", fz_loaded, "N", (-math.inf, v.load_n[1])))
        if gamma is not None:
            items.append(("camber gamma", gamma, "rad", v.camber_rad))
        return items

    def _check(self, kappa=None, alpha=None, fz=None, gamma=None):
        if kappa is not None:
            _check_numeric("slip ratio kappa", kappa, "(1)")
        if alpha is not None:
            _check_numeric("slip angle alpha", alpha, "rad", -0.5 * math.pi + 1e-9,
                           0.5 * math.pi - 1e-9)
        if fz is not None:
            _check_numeric("wheel load fz", fz, "N")
        if gamma is not None:
            _check_numeric("camber gamma", gamma, "rad", -0.5 * math.pi + 1e-9,
                           0.5 * math.pi - 1e-9)
        for what, value, unit, bounds in self._items(kappa, alpha, fz, gamma):
            self._report(what, value, unit, bounds)

    @property
    def _mode(self):
        return "extrapolate" if self.ranges == "extrapolate" else "clamp"

    # ------------------------------------------------------------------ the interface

    def _prepared(self, kappa, alpha, fz, gamma, bk):
        p = self.coefficients
        if self.mirrored:   # a flag of the tyre, not a value: alpha_W = alpha, gamma_W = gamma
            return mf6.prepare(p, kappa, alpha, fz, gamma, self.pressure_pa, self._mode, bk)
        return mf6.prepare(p, kappa, -alpha, fz, -gamma, self.pressure_pa, self._mode, bk)

    def fx0(self, kappa: ArrayLike, fz: ArrayLike) -> ArrayLike:
        """Pure-slip longitudinal force [N] (4.E9) at zero camber."""
        self._check(kappa=kappa, fz=fz)
        bk = _backend.select(kappa, fz, *mf6.witnesses(self.coefficients))
        kappa, _, fz, _, pressure, *_ = self._prepared(kappa, 0.0, fz, 0.0, bk)
        return mf6.fx0(self.coefficients, kappa, fz, 0.0, pressure, bk)

    def fy0(self, alpha: ArrayLike, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Pure-slip side force [N] (4.E19)."""
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        bk = _backend.select(alpha, fz, gamma, *mf6.witnesses(self.coefficients))
        _, alpha_w, fz, gamma_w, pressure, *_ = self._prepared(0.0, alpha, fz, gamma, bk)
        fy = mf6.fy0(self.coefficients, alpha_w, fz, gamma_w, pressure, bk)
        return -fy if self.mirrored else fy

    def mz0(self, alpha: ArrayLike, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Pure-slip aligning torque [N m] (4.E31)."""
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        bk = _backend.select(alpha, fz, gamma, *mf6.witnesses(self.coefficients))
        _, alpha_w, fz, gamma_w, pressure, fz_mz, _, _ = self._prepared(0.0, alpha, fz, gamma, bk)
        mz = mf6.mz0(self.coefficients, alpha_w, fz, gamma_w, pressure, fz_mz, bk)
        return -mz if self.mirrored else mz

    def forces_unchecked(self, kappa: ArrayLike, alpha: ArrayLike, fz: ArrayLike,
                         gamma: ArrayLike = 0.0,
                         bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
        """:meth:`forces` without input checks or range reports (the ranges still clamp)."""
        if self.mirrored:   # module docstring: the file's tyre reflected in its wheel plane
            fx, fy, mz = mf6.forces(self.coefficients, kappa, alpha, fz, gamma, self.pressure_pa,
                                    self._mode, bk)
            return fx, -fy, -mz
        return mf6.forces(self.coefficients, kappa, -alpha, fz, -gamma, self.pressure_pa,
                          self._mode, bk)

    def steady_state(self, kappa: ArrayLike, alpha: ArrayLike, fz: ArrayLike,
                     gamma: ArrayLike = 0.0, speed_m_s: ArrayLike | None = None) -> SteadyState:
        """All steady-state outputs at forward speed ``speed_m_s`` [m/s] (default LONGVL)."""
        self._check(kappa=kappa, alpha=alpha, fz=fz, gamma=gamma)
        p = self.coefficients
        speed = p.LONGVL if speed_m_s is None else speed_m_s
        _check_numeric("forward speed", speed, "m/s", 0.0, math.inf)
        s = self._lateral_sign
        out = mf6.steady_state(p, kappa, -s * alpha, fz, -s * gamma, self.pressure_pa, speed,
                               self._mode)
        bk = _backend.select(kappa, alpha, fz, gamma, speed, *mf6.witnesses(p))
        kappa_c, _, fz_c, gamma_w, pressure, fz_mz, _, _ = self._prepared(kappa, alpha, fz, gamma, bk)
        omega = mf6.angular_speed(p, kappa, fz_c, speed, pressure, bk=bk)
        re = mf6.effective_rolling_radius(p, fz_c, omega, pressure, bk)
        rl = mf6.loaded_radius(p, fz_mz, out.longitudinal_force_n, out.lateral_force_n, gamma_w,
                               omega, pressure, bk=bk)
        a, b = mf6.contact_patch(p, fz_c, pressure, bk)
        return SteadyState(out.longitudinal_force_n, s * out.lateral_force_n,
                           s * out.aligning_torque_nm, s * out.overturning_moment_nm,
                           out.rolling_resistance_moment_nm,
                           -out.cornering_stiffness_n_per_rad, out.longitudinal_slip_stiffness_n,
                           out.longitudinal_friction, out.lateral_friction,
                           out.pneumatic_trail_m, s * out.residual_torque_nm, omega, re, rl, a, b)

    def effective_rolling_radius(self, fz: ArrayLike,
                                 speed_m_s: ArrayLike | None = None) -> ArrayLike:
        """R_e [m] at load fz [N] rolling freely (kappa = 0) at ``speed_m_s`` (default LONGVL),
        this pressure: :func:`tyre.mf6.effective_rolling_radius` with Omega R_e = V."""
        self._check(fz=fz)
        p = self.coefficients
        speed = p.LONGVL if speed_m_s is None else speed_m_s
        _check_numeric("forward speed", speed, "m/s", 0.0, math.inf)
        bk = _backend.select(fz, speed, *mf6.witnesses(p))
        _, _, fz_c, _, pressure, *_ = self._prepared(0.0, 0.0, fz, 0.0, bk)
        omega = mf6.angular_speed(p, 0.0, fz_c, speed, pressure, bk=bk)
        return mf6.effective_rolling_radius(p, fz_c, omega, pressure, bk)

    def stiffnesses(self, fz: ArrayLike, bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
        """(|Kxk| (4.E15), |Kya| (4.E25)) at load fz [N], zero slip and camber, this pressure."""
        out = mf6.zero_slip(self.coefficients, fz, 0.0, self.pressure_pa, self._mode,
                            bk or self._select(fz))
        return out.longitudinal_stiffness_n, out.cornering_stiffness_n_per_rad

    def relaxation_lengths(self, fz: ArrayLike,
                           bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
        """(sigma_kappa, sigma_alpha) [m] at load fz [N], zero slip and camber, this pressure:
        MF 5.2 from PTX1-3, PTY1-2 (and LSGKP, LSGAL), MF 6.1/6.2 as |Kxk|/C_x, |Kya|/C_y with
        the carcass stiffnesses LONGITUDINAL_STIFFNESS, LATERAL_STIFFNESS (PCFX1-3, PCFY1-3), as
        MFeval computes them (:func:`tyre.mf6.relaxation_lengths`). A file without those keys
        raises TyreError (they have no published default)."""
        missing = [key for key in mf6.RELAXATION_KEYS[self.version]
                   if key in self.coefficients.defaults_applied]
        if missing:
            raise TyreError(f"{self.name}: MF {self.version} file lacks {', '.join(missing)}, "
                            f"which its relaxation lengths need (no published default)")
        return mf6.relaxation_lengths(self.coefficients, fz, self.pressure_pa, self._mode,
                                      bk or self._select(fz))

    def peak_side_force(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Largest Fy0 [N]: Dy + SVy (4.E22, 4.E29) at load fz [N], camber gamma [rad]."""
        self._check(fz=fz, gamma=gamma)
        return mf6.zero_slip(self.coefficients, fz, -self._lateral_sign * gamma, self.pressure_pa,
                             self._mode, self._select(fz, gamma),
                             mirrored=self.mirrored).peak_side_force_n

    def peak_longitudinal_force(self, fz: ArrayLike) -> ArrayLike:
        """Largest |Fx0| [N]: Dx + |SVx| (4.E12, 4.E18) at load fz [N]."""
        self._check(fz=fz)
        return mf6.zero_slip(self.coefficients, fz, 0.0, self.pressure_pa, self._mode,
                             self._select(fz)).peak_longitudinal_force_n

    def cornering_stiffness(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """dFy/dalpha [N/rad] at the shifted origin, -Kya of the file's axes (4.E25)."""
        return self.steady_state(0.0, 0.0, fz, gamma).cornering_stiffness_n_per_rad

    def longitudinal_stiffness(self, fz: ArrayLike) -> ArrayLike:
        """Kxk [N per unit slip ratio] (4.E15)."""
        return self.steady_state(0.0, 0.0, fz, 0.0).longitudinal_slip_stiffness_n

    def __repr__(self):
        side = (f", side={self.side!r}" + (" (mirrored)" if self.mirrored else "")
                if self.side else "")
        return f"<MF6Tyre {self.name!r} MF {self.version}, ranges={self.ranges!r}{side}>"
