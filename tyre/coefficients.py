"""Typed coefficient sets of the 1987 model, the load laws they define, their units and files.

:func:`load_laws` evaluates what a :class:`Characteristic` states (eqs. 6-13: B, C, D, E and the
camber shifts at a load); :mod:`tyre.mf87` builds the model on it, and :func:`check` uses it to
reject a set whose formula breaks down inside its validity range.

A file stores a set in its own units (the paper's tables use kN, degrees and percent) and says so in
its ``[units]`` table; :func:`read` converts to SI once, so every equation in :mod:`tyre.mf87` works
in N, rad and the dimensionless slip ratio. :func:`write` converts back.

Fields are plain floats for a tyre read from a file; they may also be numpy arrays (a batch of
hypothetical tyres, broadcasting against the slips) or CasADi symbols (sensitivities).
"""

from __future__ import annotations

import dataclasses
import math
import weakref
from dataclasses import dataclass, field
from pathlib import Path

from tyre import backend as _backend
from tyre.base import CHARACTERISTICS
from tyre.errors import TyreError
from tyre.files import read_toml
from tyre.magic_formula import sin_arctan

DEG = math.pi / 180.0

# unit name -> value of one such unit in SI
_UNITS = {
    "load": {"N": 1.0, "kN": 1000.0},
    "slip_angle": {"rad": 1.0, "deg": DEG},
    "slip_ratio": {"1": 1.0, "percent": 0.01},
    "camber": {"rad": 1.0, "deg": DEG},
    "force": {"N": 1.0, "kN": 1000.0},
    "moment": {"N m": 1.0, "kN m": 1000.0},
}
PAPER_UNITS = {"load": "kN", "slip_angle": "deg", "slip_ratio": "percent", "camber": "deg",
               "force": "N", "moment": "N m"}
SI_UNITS = {"load": "N", "slip_angle": "rad", "slip_ratio": "1", "camber": "rad",
            "force": "N", "moment": "N m"}

SIN_ATAN = "sin_atan"   # eq. (7): BCD = a3 sin(a4 arctan(a5 Fz))
EXPONENTIAL = "exp"     # eq. (8): BCD = (a3 Fz^2 + a4 Fz) exp(-a5 Fz)


@dataclass(frozen=True)
class Characteristic:
    """One pure-slip characteristic (Fy, Mz or Fx) of the appendix, in SI.

    With Fz in N, slip in rad (Fy, Mz) or as a ratio (Fx), camber gamma in rad:
      D   = a1 Fz^2 + a2 Fz                            [N or N m]            eq. (6)
      BCD = a3 sin(a4 arctan(a5 Fz))   (stiffness_law "sin_atan", Fy)    eq. (7)
          = (a3 Fz^2 + a4 Fz) exp(-a5 Fz)   ("exp", Mz and Fx)          eq. (8)
      B   = BCD / (C D) * (1 - a12 |gamma|)                              eqs. (10), (13)
      E   = (a6 Fz^2 + a7 Fz + a8) / (1 - a13 |gamma|)                   eq. (11)
      dSh = a9 gamma [rad],  dSv = (a10 Fz^2 + a11 Fz) gamma             eq. (12)
    """

    C: float
    a1: float
    a2: float
    a3: float
    a4: float
    a5: float
    a6: float
    a7: float
    a8: float
    a9: float = 0.0
    a10: float = 0.0
    a11: float = 0.0
    a12: float = 0.0
    a13: float = 0.0
    stiffness_law: str = EXPONENTIAL


@dataclass(frozen=True)
class CombinedSlip:
    """Parameters of the combined cornering-and-braking model (eqs. 14-30), SI.

    The paper gives no values; the defaults are physically plausible choices:

    * ``longitudinal_force_sensitivity_per_n`` (beta of eq. 27, 1/N): the side-force stiffness
      factor becomes B (1 - beta Fx). Default 2.5e-5 1/N: braking at Fx = -3 kN stiffens the
      side-force curve by 7.5 %, the order of the rise seen in the paper's Figs. 19-22.
    * ``lateral_carcass_stiffness_n_per_m`` and ``longitudinal_carcass_stiffness_n_per_m``
      (C_cy, C_cx of eq. 30). Defaults 150 kN/m and 400 kN/m: the range given for passenger-car
      tyres by Pacejka, Tire and Vehicle Dynamics (3rd ed., 2012), ch. 5 and ch. 9 (lateral
      carcass stiffness 100-200 kN/m, longitudinal 2-3 times that). They also set the
      relaxation lengths, sigma = C_kappa/C_cx and C_alpha/C_cy (tyre.mf87.relaxation_lengths).
    * ``direction_factor_centre`` and ``direction_factor_exponent`` shape the direction factor
      eps_d(sigma*) = 1 + (sigma_ym/sigma_xm - 1) w,  w = q^p / (1 + q^p),  q = sigma*/centre,
      p = exponent: 1 at small sigma* (eqs. 21-22), sigma_ym/sigma_xm at large sigma*
      (eqs. 23-24), monotone in between, smooth (p = 2 is a rational function of the slips).
      The paper derives eps_d from measurements (Figs. 17-18); centre 1 places the transition
      at the peak of the normalized basic curves, where partial gives way to total sliding.
    * ``zero_slip_smoothing`` (epsilon, in units of the normalized slip sigma*; default 0, the
      exact model): the direction of the force, sigma*/|sigma*|, has no second derivative at
      zero slip, so an exact Hessian there is undefined (CasADi returns NaN). With epsilon > 0
      |sigma*| is replaced by sqrt(|sigma*|^2 + epsilon^2): the forces become twice
      differentiable everywhere, the slopes at zero slip stay those of eqs. (21)-(22), and pure
      slip is reproduced to a relative 0.5 (epsilon/sigma*)^2. For optimal control
      (IPOPT with exact Hessians) 1e-3 is a good width.
    """

    longitudinal_force_sensitivity_per_n: float = 2.5e-5
    lateral_carcass_stiffness_n_per_m: float = 150e3
    longitudinal_carcass_stiffness_n_per_m: float = 400e3
    direction_factor_centre: float = 1.0
    direction_factor_exponent: float = 2.0
    zero_slip_smoothing: float = 0.0

    @property
    def carcass_compliance_difference_m_per_n(self):
        """s = 1/C_cy - 1/C_cx of eq. (30), m/N."""
        return (1.0 / self.lateral_carcass_stiffness_n_per_m
                - 1.0 / self.longitudinal_carcass_stiffness_n_per_m)


@dataclass(frozen=True)
class Validity:
    """Where the set may be evaluated: wheel load (N) and camber magnitude (rad)."""

    load_min_n: float = 0.0
    load_max_n: float = 10e3
    camber_max_rad: float = 10.0 * DEG


@dataclass(frozen=True)
class MF87Coefficients:
    """A complete 1987 Magic Formula tyre in SI: three characteristics and the combined model."""

    side_force: Characteristic
    aligning_torque: Characteristic
    brake_force: Characteristic
    combined: CombinedSlip = field(default_factory=CombinedSlip)
    validity: Validity = field(default_factory=Validity)
    name: str = "unnamed"
    description: str = ""
    source: str = ""

    def replace(self, **changes) -> "MF87Coefficients":
        return dataclasses.replace(self, **changes)


# the coefficients of each characteristic that a file holds ("side_force.a3", ...): the brake
# force has no camber terms a9..a13
COEFFICIENT_NAMES = tuple(
    f"{kind}.{name}" for kind in CHARACTERISTICS
    for name in ("C",) + tuple(f"a{i}" for i in range(1, 9 if kind == "brake_force" else 14)))


# ----------------------------------------------------------------- the laws of a characteristic

def backend_sample(coefficients):
    """One value that stands for a coefficient set (or one characteristic) in backend.select.

    The first coefficient that is not a plain number (a numpy array of a batch of tyres, a
    CasADi symbol), else 0.0. Every field is looked at, since a variant may make any one of them
    an array; the answer is remembered per (immutable) object for as long as it lives.
    """
    key = id(coefficients)
    cached = _SAMPLES.get(key)
    if cached is not None and cached[0]() is coefficients:
        return cached[1]
    if isinstance(coefficients, MF87Coefficients):
        parts = (coefficients.side_force, coefficients.aligning_torque, coefficients.brake_force)
        values = [backend_sample(part) for part in parts]
        values += list(vars(coefficients.combined).values())
    else:
        values = [v for v in vars(coefficients).values() if not isinstance(v, str)]
    sample = next((v for v in values if not (isinstance(v, (int, float))
                                             and not isinstance(v, bool))), 0.0)
    _SAMPLES[key] = (weakref.ref(coefficients, lambda _, key=key: _SAMPLES.pop(key, None)), sample)
    return sample


_SAMPLES: dict = {}  # id(coefficients) -> (weak reference, backend sample)


def load_laws(char: Characteristic, fz, gamma=0.0, bk=None):
    """B, C, D, E, dSh, dSv of one characteristic at load fz [N] and camber gamma [rad].

    Appendix; eqs. (6)-(13). B is per rad (Fy, Mz) or per unit slip ratio (Fx).
    """
    bk = bk or _backend.select(fz, gamma, backend_sample(char))
    C = char.C
    D = (char.a1 * fz + char.a2) * fz                                   # eq. (6)
    if char.stiffness_law == SIN_ATAN:                                  # a string, not a value
        stiffness = sin_arctan(char.a4, char.a5 * fz, char.a3, bk)      # eq. (7)
    else:
        stiffness = (char.a3 * fz + char.a4) * fz * bk.exp(-char.a5 * fz)  # eq. (8)
    abs_gamma = bk.abs(gamma)
    B = stiffness / (C * D) * (1.0 - char.a12 * abs_gamma)              # eqs. (10), (13)
    E = ((char.a6 * fz + char.a7) * fz + char.a8) / (1.0 - char.a13 * abs_gamma)  # eq. (11)
    Sh = char.a9 * gamma                                                # eq. (12)
    Sv = (char.a10 * fz + char.a11) * fz * gamma                        # eq. (12)
    return B, C, D, E, Sh, Sv


# --------------------------------------------------------------------------- units


def _scales(units: dict, where: str) -> dict:
    scales = {}
    for quantity, table in _UNITS.items():
        unit = units.get(quantity, SI_UNITS[quantity])
        if unit not in table:
            raise TyreError(f"{where}: [units] {quantity} = {unit!r} is not known; "
                            f"expected one of {sorted(table)}")
        scales[quantity] = table[unit]
    return scales


def si_factors(kind: str, units: dict | None = None, where: str = "units") -> dict:
    """coefficient -> the factor that turns its value in ``units`` (the paper's by default) into
    SI, for one characteristic (``kind`` of CHARACTERISTICS); what :func:`read` multiplies by."""
    return _characteristic_scales(kind, _scales(dict(PAPER_UNITS if units is None else units),
                                                where))


def _characteristic_scales(kind: str, s: dict) -> dict:
    """Factor that turns each file coefficient into SI (multiply)."""
    L = s["load"]
    out_unit = s["moment"] if kind == "aligning_torque" else s["force"]
    slip = s["slip_ratio"] if kind == "brake_force" else s["slip_angle"]
    cam = s["camber"]
    law = SIN_ATAN if kind == "side_force" else EXPONENTIAL
    f = {"C": 1.0, "a1": out_unit / L**2, "a2": out_unit / L,
         "a6": 1.0 / L**2, "a7": 1.0 / L, "a8": 1.0,
         "a9": slip / cam, "a10": out_unit / (L**2 * cam), "a11": out_unit / (L * cam),
         "a12": 1.0 / cam, "a13": 1.0 / cam}
    if law == SIN_ATAN:
        f.update(a3=out_unit / slip, a4=1.0, a5=1.0 / L)
    else:
        f.update(a3=out_unit / (slip * L**2), a4=out_unit / (slip * L), a5=1.0 / L)
    return f


_CAMBER_KEYS = ("a9", "a10", "a11", "a12", "a13")
_COMBINED_KEYS = {  # file key -> (field, SI factor given the scales)
    "longitudinal_force_sensitivity_per_kn": ("longitudinal_force_sensitivity_per_n", 1e-3),
    "longitudinal_force_sensitivity_per_n": ("longitudinal_force_sensitivity_per_n", 1.0),
    "lateral_carcass_stiffness_kn_per_m": ("lateral_carcass_stiffness_n_per_m", 1e3),
    "lateral_carcass_stiffness_n_per_m": ("lateral_carcass_stiffness_n_per_m", 1.0),
    "longitudinal_carcass_stiffness_kn_per_m": ("longitudinal_carcass_stiffness_n_per_m", 1e3),
    "longitudinal_carcass_stiffness_n_per_m": ("longitudinal_carcass_stiffness_n_per_m", 1.0),
    "direction_factor_centre": ("direction_factor_centre", 1.0),
    "direction_factor_exponent": ("direction_factor_exponent", 1.0),
    "zero_slip_smoothing": ("zero_slip_smoothing", 1.0),
}


def _number(value, where: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TyreError(f"{where}: {key} = {value!r} is not a finite number")
    return float(value)


def from_dict(data: dict, where: str = "<dict>") -> MF87Coefficients:
    """Build a set from the parsed contents of a coefficient file (see tyre/data/bakker1987.toml)."""
    template = data.get("template", "MF87")   # absent: the 1987 model (tyre.registry)
    if template != "MF87":
        raise TyreError(f"{where}: template = {template!r}; expected \"MF87\"")
    known = {"template", "name", "description", "source", "units", "combined", "validity",
             *CHARACTERISTICS}
    for key in data:
        if key not in known:
            raise TyreError(f"{where}: unknown key {key!r}; expected one of {sorted(known)}")
    s = _scales(data.get("units", {}), where)
    chars = {}
    for kind in CHARACTERISTICS:
        if kind not in data:
            raise TyreError(f"{where}: missing table [{kind}]")
        table = data[kind]
        factors = _characteristic_scales(kind, s)
        allowed = set(factors) - (set(_CAMBER_KEYS) if kind == "brake_force" else set())
        for key in table:
            if key not in allowed:
                raise TyreError(f"{where}: [{kind}] has unknown key {key!r}; "
                                f"expected {sorted(allowed)}")
        values = {}
        for key in ("C", "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8"):
            if key not in table:
                raise TyreError(f"{where}: [{kind}] is missing {key}")
            values[key] = _number(table[key], where, f"[{kind}] {key}") * factors[key]
        for key in _CAMBER_KEYS:
            if key in table:
                values[key] = _number(table[key], where, f"[{kind}] {key}") * factors[key]
        law = SIN_ATAN if kind == "side_force" else EXPONENTIAL
        chars[kind] = Characteristic(stiffness_law=law, **values)
    combined = {}
    for key, value in data.get("combined", {}).items():
        if key not in _COMBINED_KEYS:
            raise TyreError(f"{where}: [combined] has unknown key {key!r}; "
                            f"expected {sorted(_COMBINED_KEYS)}")
        name, factor = _COMBINED_KEYS[key]
        combined[name] = _number(value, where, f"[combined] {key}") * factor
    validity = {}
    for key, value in data.get("validity", {}).items():
        scale = {"load_min": ("load_min_n", s["load"]), "load_max": ("load_max_n", s["load"]),
                 "camber_max": ("camber_max_rad", s["camber"])}
        if key not in scale:
            raise TyreError(f"{where}: [validity] has unknown key {key!r}; "
                            f"expected load_min, load_max, camber_max")
        name, factor = scale[key]
        validity[name] = _number(value, where, f"[validity] {key}") * factor
    coefficients = MF87Coefficients(
        side_force=chars["side_force"], aligning_torque=chars["aligning_torque"],
        brake_force=chars["brake_force"], combined=CombinedSlip(**combined),
        validity=Validity(**validity), name=str(data.get("name", Path(where).stem)),
        description=str(data.get("description", "")), source=str(data.get("source", "")))
    check(coefficients, where)
    return coefficients


def read(path: str | Path) -> MF87Coefficients:
    path = Path(path)
    data = read_toml(path, TyreError, "coefficient file")
    return from_dict(data, str(path))


def to_dict(c: MF87Coefficients, units: dict | None = None) -> dict:
    """The file contents of a set, in ``units`` (the paper's by default)."""
    units = dict(PAPER_UNITS if units is None else units)
    s = _scales(units, "to_dict")
    data = {"template": "MF87", "name": c.name, "description": c.description,
            "source": c.source, "units": units}
    for kind in CHARACTERISTICS:
        char = getattr(c, kind)
        factors = _characteristic_scales(kind, s)
        keys = ["C"] + [f"a{i}" for i in range(1, 9)]
        if kind != "brake_force":
            keys += list(_CAMBER_KEYS)
        data[kind] = {k: float(getattr(char, k)) / factors[k] for k in keys}
    cs = c.combined
    data["combined"] = {
        "longitudinal_force_sensitivity_per_kn": cs.longitudinal_force_sensitivity_per_n * 1e3,
        "lateral_carcass_stiffness_kn_per_m": cs.lateral_carcass_stiffness_n_per_m / 1e3,
        "longitudinal_carcass_stiffness_kn_per_m": cs.longitudinal_carcass_stiffness_n_per_m / 1e3,
        "direction_factor_centre": cs.direction_factor_centre,
        "direction_factor_exponent": cs.direction_factor_exponent,
        "zero_slip_smoothing": cs.zero_slip_smoothing,
    }
    data["validity"] = {"load_min": c.validity.load_min_n / s["load"],
                        "load_max": c.validity.load_max_n / s["load"],
                        "camber_max": c.validity.camber_max_rad / s["camber"]}
    return data


def _toml_value(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(float(value))


def dumps(c: MF87Coefficients, units: dict | None = None) -> str:
    data = to_dict(c, units)
    lines = []
    for key, value in data.items():
        if not isinstance(value, dict):
            lines.append(f"{key} = {_toml_value(value)}")
    for key, value in data.items():
        if isinstance(value, dict):
            lines.append(f"\n[{key}]")
            lines.extend(f"{k} = {_toml_value(v)}" for k, v in value.items())
    return "\n".join(lines) + "\n"


def write(c: MF87Coefficients, path: str | Path, units: dict | None = None) -> Path:
    path = Path(path)
    path.write_text(dumps(c, units))
    return path


def check(c: MF87Coefficients, where: str = "coefficients") -> None:
    """Reject a set whose formula breaks down inside its validity range (numeric sets only):
    the conditions of :func:`law_violation`, then the combined-slip parameters."""
    reason = law_violation(c)
    if reason:
        raise TyreError(f"{where}: {reason}")
    cs = c.combined
    for name in ("lateral_carcass_stiffness_n_per_m", "longitudinal_carcass_stiffness_n_per_m",
                 "direction_factor_centre", "direction_factor_exponent"):
        if not getattr(cs, name) > 0:
            raise TyreError(f"{where}: [combined] {name} = {getattr(cs, name)}; expected > 0")
    if not cs.zero_slip_smoothing >= 0:
        raise TyreError(f"{where}: [combined] zero_slip_smoothing = {cs.zero_slip_smoothing}; "
                        f"expected >= 0 (0 is the exact model)")
    if not cs.longitudinal_force_sensitivity_per_n >= 0:
        raise TyreError(f"{where}: [combined] beta = {cs.longitudinal_force_sensitivity_per_n} "
                        f"1/N; expected >= 0")


# the grid on which the laws' conditions are checked: loads across the validity range (each at
# least 100 N), zero and the largest camber
LAW_CHECK_LOADS = 41


def law_violation(c: MF87Coefficients) -> str:
    """"" or why the set's laws break down inside its validity range: an empty load range; C <=
    0; D, BCD without the paper's signs (< 0 for the aligning torque, > 0 otherwise), B <= 0 or
    E >= 1 at one of LAW_CHECK_LOADS loads from the minimum to the maximum load (each at least
    100 N) at zero and the largest camber; C <= 1 (the side and brake force: the combined model
    needs a peak) or C >= 2 (the side force keeps its sign); the peak slips of eq. (19)
    (:func:`peak_slip_reason`). The first failure in that order (loads, then cambers) is named.
    Numeric sets: each coefficient a float or, for a batch of M tyres, an array (M,) (then the
    message names the first failing point of any tyre)."""
    import numpy as np
    v = c.validity
    if not (0.0 <= v.load_min_n < v.load_max_n):
        return f"validity load range [{v.load_min_n}, {v.load_max_n}] N is empty or negative"
    loads = v.load_min_n + (v.load_max_n - v.load_min_n) * np.arange(LAW_CHECK_LOADS) / (
        LAW_CHECK_LOADS - 1)
    loads = np.maximum(loads, 100.0)
    cambers = np.array([0.0, v.camber_max_rad])
    fz, gamma = loads[:, None, None], cambers[None, :, None]    # (load, camber, tyre)
    for kind in CHARACTERISTICS:
        char = getattr(c, kind)
        if not np.all(np.asarray(char.C) > 0):
            return f"[{kind}] C = {char.C}; expected C > 0"
        with np.errstate(all="ignore"):
            B, C, D, E = load_laws(char, fz, 0.0 * gamma if kind == "brake_force" else gamma,
                                   _backend.NUMPY)[:4]
            sign = -1.0 if kind == "aligning_torque" else 1.0
            good = (sign * D > 0) & (sign * B * C * D > 0) & (E < 1.0) & (B > 0)
        if not np.all(good):
            B, C, D, E, good = np.broadcast_arrays(B, C, D, E, good)
            at = np.unravel_index(int(np.argmin(good)), good.shape)
            i, j = at[0], at[1]
            return (f"[{kind}] gives D = {D[at]:.4g}, BCD = {B[at] * C[at] * D[at]:.4g}, "
                    f"E = {E[at]:.4g} at Fz = {loads[i]:.0f} N, camber {cambers[j] / DEG:.1f} "
                    f"deg; expected {'D < 0, BCD < 0' if sign < 0 else 'D > 0, BCD > 0'}, "
                    f"B > 0 and E < 1 over the validity range (shrink [validity] or correct "
                    f"the coefficient)")
    for kind in ("side_force", "brake_force"):
        if not np.all(np.asarray(getattr(c, kind).C) > 1.0):
            return (f"[{kind}] C = {getattr(c, kind).C}; the combined-slip model needs a "
                    f"peak, C > 1")
    if not np.all(np.asarray(c.side_force.C) < 2.0):
        return (f"[side_force] C = {c.side_force.C}; expected 1 < C < 2 so that the side force "
                f"keeps its sign at large slip")
    return peak_slip_reason(c, v.camber_max_rad)   # eq. (19): the peaks before lock, 90 deg


# a nearly lifted wheel: tyre.mf87 evaluates the laws down to its floor of 1 N
LIFTED_WHEEL_LOADS_N = (1.0, 10.0)


def peak_slip_violation(c: MF87Coefficients, fz, gamma):
    """Where the peak slips of eq. (19) leave the domain of the combined-slip laws, or None.

    The combined model (tyre.mf87) normalises the slips by those at the peaks of the basic
    curves: sigma_xm = kappa_m/(1 - kappa_m) needs the brake-force peak before wheel lock,
    0 < kappa_m < 1, and sigma_ym = tan(alpha_m) the side-force peak before sideways sliding,
    0 < alpha_m < 90 deg; outside, a peak slip turns negative and the laws give nonsense (a set
    whose B = BCD/(C D) is ten times too small: Mz ~ 1e302 N m). fz [N], gamma [rad]: numpy
    arrays that broadcast (fz (K, 1), gamma (1, G)). Returns None or (characteristic, the peak
    slip in the paper's units (1 or deg), its index in the broadcast shape) of the worst point."""
    import numpy as np
    from tyre.magic_formula import peak_argument
    bk = _backend.NUMPY
    fz = np.asarray(fz, dtype=float)
    with np.errstate(all="ignore"):
        Bx, Cx, _, Ex, _, _ = load_laws(c.brake_force, fz, 0.0, bk)
        By, Cy, _, Ey, _, _ = load_laws(c.side_force, fz, gamma, bk)
        kappa_m = peak_argument(Cx, Ex, bk) / Bx
        alpha_m = peak_argument(Cy, Ey, bk) / By
    for kind, value, high, unit in (("brake_force", kappa_m, 1.0, 1.0),
                                    ("side_force", alpha_m, 0.5 * math.pi, 1.0 / DEG)):
        value = np.atleast_1d(value)
        bad = ~((value > 0.0) & (value < high))
        if bad.any():
            size = np.where(bad, np.nan_to_num(np.abs(value), nan=np.inf), -np.inf)
            where = np.unravel_index(int(np.argmax(size)), value.shape)
            return kind, float(value[where] * unit), where
    return None


def peak_slip_reason(c: MF87Coefficients, camber_max_rad=0.0) -> str:
    """"" or why the peak slips of eq. (19) leave the combined laws' domain somewhere from the
    lifted-wheel loads (LIFTED_WHEEL_LOADS_N) to the set's maximum load, at zero and the
    largest camber (:func:`peak_slip_violation`; a numeric set, its coefficients floats or
    arrays (M,) of a batch: then the worst point of any tyre)."""
    import numpy as np
    loads = np.concatenate([LIFTED_WHEEL_LOADS_N, np.linspace(100.0, c.validity.load_max_n, 41)])
    cambers = np.array([0.0, camber_max_rad])
    found = peak_slip_violation(c, loads[:, None, None], cambers[None, :, None])
    if found is None:
        return ""
    kind, value, index = found
    i, j = (tuple(int(k) for k in index) + (0, 0))[:2]
    where = f"Fz = {loads[i]:.0f} N" + (f", camber {cambers[j] / DEG:.0f} deg" if cambers[j]
                                         else "")
    what = (f"the brake-force peak lies at slip ratio {value:.3g} at {where}, beyond wheel lock"
            if kind == "brake_force" else
            f"the side-force peak lies at slip angle {value:.3g} deg at {where}, beyond "
            f"sideways sliding")
    return (f"{what}; the combined-slip laws (eq. 19) need the peak slips at 0 < kappa_m < 1 "
            f"and 0 < alpha_m < 90 deg")
