"""Hypothetical tyres: coefficient sets built from, or changed through, typifying quantities.

The paper's purpose (SAE 870421, introduction and conclusion): the coefficients "describe the
typifying quantities of a tyre, such as slip stiffnesses at zero slip and force and torque peak
values", so that "one might then easily model a hypothetical tyre". Two tools:

* :func:`hypothetical` builds an :class:`~tyre.coefficients.MF87Coefficients` from typifying
  quantities at a nominal load Fz0, mapped exactly (closed form) onto the load laws a1..a8 of the
  appendix; :func:`typifying` is its inverse (read the quantities off an existing set).
* :func:`variant` multiplies typifying quantities of an existing set by factors and changes
  nothing else: stiffness B C D by ``*_stiffness`` at every load, peak D by ``*peak`` at every
  load, C and E untouched (B = BCD/(C D), eq. 10, follows); ``shape`` and ``curvature`` scale
  C and E of the side force, and a coefficient name (``side_force.a3``) scales that coefficient
  alone (:data:`VARIANT_QUANTITIES` lists them all). Factors may be numpy arrays (M,): the
  coefficient fields become (M,) arrays, a batch of M tyres that broadcasts against slips; or
  CasADi symbols: the coefficients become expressions (exact sensitivities).

The mapping (Fz in N, everything SI; "sensitivity" is the logarithmic derivative d ln y/d ln Fz
at Fz0, 1 meaning proportional to the load):

* peak, eq. (6), D = a1 Fz^2 + a2 Fz, from D0 and sensitivity s_D:
  a1 = (s_D - 1) D0/Fz0^2,  a2 = (2 - s_D) D0/Fz0.  (friction mu = D/Fz, dmu/dFz = a1.)
* cornering stiffness, eq. (7), BCD = a3 sin(a4 arctan(a5 Fz)), from K0, the load Fz_m at which
  BCD is largest (a4 arctan(a5 Fz_m) = pi/2, needs a4 > 1) and a4:
  a5 = tan(pi/(2 a4))/Fz_m,  a3 = K0/sin(a4 arctan(a5 Fz0))   (a3 is then the maximum, as the
  paper remarks of Table 2).
* longitudinal and aligning stiffness, eq. (8), BCD = (a3 Fz^2 + a4 Fz) exp(-a5 Fz), from K0,
  sensitivity s_K and a5: with r = s_K - 1 + a5 Fz0 and P = K0 exp(a5 Fz0),
  a3 = r P/Fz0^2,  a4 = (1 - r) P/Fz0.
* curvature, eq. (11), E = a6 Fz^2 + a7 Fz + a8, from E0, E' = dE/dFz and E'' = d2E/dFz2 /2 at
  Fz0:  a6 = E'',  a7 = E' - 2 E'' Fz0,  a8 = E0 - E' Fz0 + E'' Fz0^2.
* shape C, eq. (9), is taken as given.

Signs are the paper's (Table 1): the aligning torque's peak and stiffness are negative
(Mz = -t Fy).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tyre import backend as _backend
from tyre import coefficients as _coefficients
from tyre.base import CHARACTERISTICS, check_factor, factor_label
from tyre.coefficients import (COEFFICIENT_NAMES, EXPONENTIAL, SIN_ATAN, Characteristic,
                               CombinedSlip, MF87Coefficients, Validity)
from tyre.errors import TyreError
from tyre.typing import ArrayLike


@dataclass(frozen=True)
class CharacteristicQuantities:
    """Typifying quantities of one characteristic at the nominal load (SI, the paper's signs).

    stiffness: B C D [N/rad (Fy), N m/rad (Mz, < 0), N per unit slip ratio (Fx)];
    peak: D [N, or N m < 0 for Mz]; shape: C [1]; curvature: E [1];
    peak_load_sensitivity: d ln D/d ln Fz [1] (1: constant friction coefficient);
    curvature_load_slope_per_n: dE/dFz [1/N]; curvature_load_curvature_per_n2: (1/2) d2E/dFz2.
    Side force (eq. 7): stiffness_maximum_load_n, the load [N] where B C D is largest, and
    stiffness_load_shape, a4 of eq. (7) (> 1).
    Brake force and aligning torque (eq. 8): stiffness_load_sensitivity, d ln BCD/d ln Fz [1],
    and stiffness_decay_per_n, a5 of eq. (8) [1/N].
    """

    stiffness: ArrayLike
    peak: ArrayLike
    shape: ArrayLike
    curvature: ArrayLike
    peak_load_sensitivity: ArrayLike = 1.0
    curvature_load_slope_per_n: ArrayLike = 0.0
    curvature_load_curvature_per_n2: ArrayLike = 0.0
    stiffness_maximum_load_n: ArrayLike | None = None
    stiffness_load_shape: ArrayLike | None = None
    stiffness_load_sensitivity: ArrayLike | None = None
    stiffness_decay_per_n: ArrayLike = 0.0

    def replace(self, **changes: Any) -> "CharacteristicQuantities":
        return dataclasses.replace(self, **changes)

    @classmethod
    def with_friction(cls, nominal_load_n: float, friction_coefficient: ArrayLike,
                      friction_load_sensitivity_per_n: ArrayLike = 0.0,
                      **quantities: ArrayLike) -> CharacteristicQuantities:
        """Quantities with the peak given as a friction coefficient mu = D/Fz [1] at the nominal
        load and its load sensitivity dmu/dFz [1/N] (eq. 6: mu = a1 Fz + a2, so dmu/dFz = a1):
        peak = mu Fz0, peak_load_sensitivity = 1 + (dmu/dFz) Fz0/mu."""
        return cls(peak=friction_coefficient * nominal_load_n,
                   peak_load_sensitivity=1.0 + friction_load_sensitivity_per_n * nominal_load_n
                   / friction_coefficient, **quantities)


def _characteristic(kind: str, q: CharacteristicQuantities, fz0: float,
                    camber: Characteristic | None) -> Characteristic:
    D0, sD = q.peak, q.peak_load_sensitivity
    a1 = (sD - 1.0) * D0 / fz0**2                                      # eq. (6)
    a2 = (2.0 - sD) * D0 / fz0
    if kind == "side_force":                                           # eq. (7)
        if q.stiffness_maximum_load_n is None or q.stiffness_load_shape is None:
            raise TyreError("side_force quantities need stiffness_maximum_load_n [N] and "
                            "stiffness_load_shape (a4 of eq. 7, > 1)")
        a4 = q.stiffness_load_shape
        if not np.all(np.asarray(a4) > 1.0):
            raise TyreError(f"side_force stiffness_load_shape = {a4!r}; expected > 1 (eq. 7 has "
                            f"a maximum only then)")
        if not np.all(np.asarray(q.stiffness_maximum_load_n) > 0.0):
            raise TyreError(f"side_force stiffness_maximum_load_n = "
                            f"{q.stiffness_maximum_load_n!r} N; expected > 0")
        a5 = np.tan(0.5 * math.pi / a4) / q.stiffness_maximum_load_n
        a3 = q.stiffness / np.sin(a4 * np.arctan(a5 * fz0))
        law = SIN_ATAN
    else:                                                              # eq. (8)
        if q.stiffness_load_sensitivity is None:
            raise TyreError(f"{kind} quantities need stiffness_load_sensitivity "
                            f"(d ln BCD/d ln Fz at the nominal load)")
        a5 = q.stiffness_decay_per_n
        r = q.stiffness_load_sensitivity - 1.0 + a5 * fz0
        P = q.stiffness * np.exp(a5 * fz0)
        a3 = r * P / fz0**2
        a4 = (1.0 - r) * P / fz0
        law = EXPONENTIAL
    E0, E1, E2 = q.curvature, q.curvature_load_slope_per_n, q.curvature_load_curvature_per_n2
    a6, a7, a8 = E2, E1 - 2.0 * E2 * fz0, E0 - E1 * fz0 + E2 * fz0**2  # eq. (11)
    camber_terms = {}
    if camber is not None and kind != "brake_force":
        camber_terms = {k: getattr(camber, k) for k in ("a9", "a10", "a11", "a12", "a13")}
    return Characteristic(C=q.shape, a1=_plain(a1), a2=_plain(a2), a3=_plain(a3), a4=_plain(a4),
                          a5=_plain(a5), a6=_plain(a6), a7=_plain(a7), a8=_plain(a8),
                          stiffness_law=law, **camber_terms)


def _plain(value):
    """numpy 0-d results back to float, so a scalar tyre has float fields."""
    array = np.asarray(value)
    return float(array) if array.ndim == 0 else array


def hypothetical(nominal_load_n: float, side_force: CharacteristicQuantities,
                 aligning_torque: CharacteristicQuantities, brake_force: CharacteristicQuantities,
                 camber: MF87Coefficients | None = None, combined: CombinedSlip | None = None,
                 validity: Validity | None = None, name: str = "hypothetical",
                 description: str = "", check: bool = True) -> MF87Coefficients:
    """A coefficient set with exactly these typifying quantities at ``nominal_load_n`` [N].

    The camber coefficients a9..a13 are taken from ``camber`` (an existing set) or are zero; the
    combined-slip parameters and validity default to :class:`CombinedSlip` and
    :class:`Validity`. With ``check`` the set is validated over its load range (numeric sets).
    """
    fz0 = float(nominal_load_n)
    if not (math.isfinite(fz0) and fz0 > 0):
        raise TyreError(f"nominal_load_n = {nominal_load_n!r} N; expected a finite load > 0 N")
    chars = {}
    for kind, q in zip(CHARACTERISTICS, (side_force, aligning_torque, brake_force)):
        for f in dataclasses.fields(q):
            value = getattr(q, f.name)
            if value is not None and not np.all(np.isfinite(np.asarray(value, dtype=float))):
                raise TyreError(f"{kind} {f.name} = {value!r}; expected finite values")
        chars[kind] = _characteristic(kind, q, fz0, getattr(camber, kind, None))
    c = MF87Coefficients(side_force=chars["side_force"], aligning_torque=chars["aligning_torque"],
                         brake_force=chars["brake_force"], combined=combined or CombinedSlip(),
                         validity=validity or Validity(), name=name, description=description,
                         source=f"tyre.hypothetical at nominal load {fz0:g} N")
    if check:
        _check_batch(c, name)
    return c


def typifying(c: MF87Coefficients, nominal_load_n: float) -> dict:
    """The typifying quantities of a set at ``nominal_load_n`` [N]: the inverse of hypothetical().

    Returns {"side_force": ..., "aligning_torque": ..., "brake_force": ...} of
    :class:`CharacteristicQuantities`; hypothetical(fz0, **typifying(c, fz0)) gives back a1..a8.
    """
    fz0 = float(nominal_load_n)
    out = {}
    for kind in CHARACTERISTICS:
        ch = getattr(c, kind)
        D0 = (ch.a1 * fz0 + ch.a2) * fz0
        dD = 2.0 * ch.a1 * fz0 + ch.a2
        common = dict(peak=D0, shape=ch.C, peak_load_sensitivity=dD * fz0 / D0,
                      curvature=(ch.a6 * fz0 + ch.a7) * fz0 + ch.a8,
                      curvature_load_slope_per_n=2.0 * ch.a6 * fz0 + ch.a7,
                      curvature_load_curvature_per_n2=ch.a6)
        if ch.stiffness_law == SIN_ATAN:
            K0 = ch.a3 * np.sin(ch.a4 * np.arctan(ch.a5 * fz0))
            out[kind] = CharacteristicQuantities(
                stiffness=_plain(K0), stiffness_load_shape=ch.a4,
                stiffness_maximum_load_n=_plain(np.tan(0.5 * math.pi / ch.a4) / ch.a5), **common)
        else:
            P = (ch.a3 * fz0 + ch.a4) * fz0
            K0 = P * np.exp(-ch.a5 * fz0)
            sensitivity = (2.0 * ch.a3 * fz0 + ch.a4) * fz0 / P - ch.a5 * fz0
            out[kind] = CharacteristicQuantities(
                stiffness=_plain(K0), stiffness_load_sensitivity=_plain(sensitivity),
                stiffness_decay_per_n=ch.a5, **common)
    return out


VARIANT_FACTORS = ("cornering_stiffness", "longitudinal_stiffness", "aligning_stiffness", "peak",
                   "side_force_peak", "brake_force_peak", "aligning_torque_peak",
                   "load_sensitivity")

# quantities that scale coefficient fields of the side force directly: its shape C (eq. 9) and
# its curvature E at every load (eq. 11: a6, a7, a8 together)
SHAPE_QUANTITIES = {"shape": (("side_force", "C"),),
                    "curvature": (("side_force", "a6"), ("side_force", "a7"),
                                  ("side_force", "a8"))}

# every name variant() takes: typifying quantities, shape quantities, single coefficients
VARIANT_QUANTITIES = VARIANT_FACTORS + tuple(SHAPE_QUANTITIES) + COEFFICIENT_NAMES

# Load at which a load_sensitivity variant keeps the friction coefficients (the middle of the
# paper's 2-8 kN measurements); variant(..., load_sensitivity_reference_n=...) changes it.
LOAD_SENSITIVITY_REFERENCE_N = 5000.0


def load_sensitivity_changes(ch: Characteristic, factor: ArrayLike,
                             reference_load_n: float) -> dict[str, ArrayLike]:
    """a1, a2 of a characteristic whose load sensitivity of friction is multiplied by ``factor``.

    With D = a1 Fz^2 + a2 Fz (eq. 6) the friction coefficient is mu = D/Fz = a1 Fz + a2 and its
    load sensitivity dmu/dFz = a1. Scaling a1 by the factor and moving a2 by (1 - factor) a1 Fz0
    keeps mu (and D) at the reference load Fz0 and changes nothing else (B C D, C, E follow).
    Works on floats, arrays and CasADi symbols alike (linear in the factor).
    """
    return {"a1": ch.a1 * factor, "a2": ch.a2 + (1.0 - factor) * ch.a1 * reference_load_n}


def variant(c: MF87Coefficients, name: str | None = None,
            load_sensitivity_reference_n: float = LOAD_SENSITIVITY_REFERENCE_N, check: bool = True,
            **factors: ArrayLike) -> MF87Coefficients:
    """The set with typifying quantities multiplied by factors, at every load; nothing else changes.

    Factors (1 = unchanged; a float, a numpy array (M,) for a batch of M tyres, or a CasADi
    symbol):
      cornering_stiffness     B C D of Fy (eq. 7: a3)
      longitudinal_stiffness  B C D of Fx (eq. 8: a3, a4)
      aligning_stiffness      B C D of Mz (eq. 8: a3, a4)
      peak                    D of Fy and Fx (eq. 6: a1, a2), i.e. the friction coefficients
      side_force_peak, brake_force_peak, aligning_torque_peak   D of one characteristic
      load_sensitivity        dmu/dFz of Fy and Fx (eq. 6: a1), mu kept at
                              load_sensitivity_reference_n (see load_sensitivity_changes)
      shape, curvature        C (eq. 9) and E (eq. 11: a6, a7, a8) of the side force
      side_force.a3, ...      one coefficient of :data:`tyre.coefficients.COEFFICIENT_NAMES`
    Without shape, curvature or coefficient factors, C, E, the shifts and the combined-slip
    parameters are kept; B = BCD/(C D) follows (eq. 10).

    With ``check`` (numeric factors) a variant that is no tyre somewhere in the load and camber
    range (:func:`physical_violation`: D or BCD changing sign, E >= 1, C out of range, or a
    peak slip of eq. (19) beyond wheel lock or 90 deg, as ``peak = 10`` puts it) is refused by
    a TyreError naming the factors and each one's valid range, the others as given.
    """
    for key in factors:
        if key not in VARIANT_QUANTITIES:
            raise TyreError(f"variant: unknown factor {key!r}; expected one of "
                            f"{list(VARIANT_FACTORS + tuple(SHAPE_QUANTITIES))} or a coefficient "
                            f"CHARACTERISTIC.NAME of {list(COEFFICIENT_NAMES)}")
    f = {key: check_factor(key, factors.get(key, 1.0)) for key in VARIANT_FACTORS}
    direct = {key: check_factor(key, value) for key, value in factors.items()
              if key not in VARIANT_FACTORS}
    if not (math.isfinite(load_sensitivity_reference_n) and load_sensitivity_reference_n > 0):
        raise TyreError(f"variant: load_sensitivity_reference_n = "
                        f"{load_sensitivity_reference_n!r} N; expected a load > 0 N")

    def scaled(ch: Characteristic, stiffness, peak, sensitivity=1.0):
        ch = dataclasses.replace(ch, **load_sensitivity_changes(ch, sensitivity,
                                                                load_sensitivity_reference_n))
        changes = {"a1": ch.a1 * peak, "a2": ch.a2 * peak}
        if ch.stiffness_law == SIN_ATAN:
            changes["a3"] = ch.a3 * stiffness                               # eq. (7)
        else:
            changes.update(a3=ch.a3 * stiffness, a4=ch.a4 * stiffness)      # eq. (8)
        return dataclasses.replace(ch, **changes)

    chars = {
        "side_force": scaled(c.side_force, f["cornering_stiffness"],
                             f["peak"] * f["side_force_peak"], f["load_sensitivity"]),
        "brake_force": scaled(c.brake_force, f["longitudinal_stiffness"],
                              f["peak"] * f["brake_force_peak"], f["load_sensitivity"]),
        "aligning_torque": scaled(c.aligning_torque, f["aligning_stiffness"],
                                  f["aligning_torque_peak"])}
    for key, factor in direct.items():
        fields = SHAPE_QUANTITIES.get(key) or (tuple(key.split(".")),)
        for kind, field in fields:
            chars[kind] = dataclasses.replace(chars[kind],
                                              **{field: getattr(chars[kind], field) * factor})
    label = factor_label({**f, **direct})
    varied = c.replace(**chars, name=name or (f"{c.name} ({label})" if label else c.name),
                       source=f"tyre.variant of {c.name}: {label or 'unchanged'}")
    if check:
        _check_variant(c, varied, factors, load_sensitivity_reference_n)
    return varied


# --------------------------------------------------------------------------------------------
# A variant must stay a tyre: the laws' conditions over the load and camber range

def physical_violation(c: MF87Coefficients, where: str = "") -> str | None:
    """Why the set is no tyre somewhere in its load and camber range, or None: the conditions
    of :func:`tyre.coefficients.check` (D and BCD with the paper's signs, B > 0, E < 1,
    1 < C (< 2 for the side force), the peak slips of eq. (19) before lock and 90 deg:
    :func:`tyre.coefficients.peak_slip_reason`), for each tyre of a batch. Numeric sets."""
    try:
        _check_batch(c, where)
    except TyreError as error:
        return str(error)
    return None


def _check_variant(c: MF87Coefficients, varied: MF87Coefficients, factors: dict,
                   reference_n: float) -> None:
    """TyreError naming the factors and the valid range of each (found by bisection, the other
    factors as given) when the varied set breaks a law's condition (:func:`physical_violation`)
    where the original set keeps them. Symbolic factors are not checked."""
    if any(_backend.is_symbolic(v) for v in factors.values()):
        return
    given = ", ".join(f"{k} = {np.asarray(v).tolist()!r}" for k, v in factors.items())
    reason = physical_violation(varied, f"variant {given} of {c.name}")
    if reason is None or physical_violation(c) is not None:
        return        # a set that breaks them as loaded is the file's problem (coefficients.check)
    ranges = []
    for key, value in factors.items():
        if np.ndim(value) == 0:
            low, high = _valid_range(c, factors, key, reference_n)
            if math.isnan(low):
                continue        # no value of this factor helps, the others as given
            ranges.append(f"{key} in {_range_text(low, high)}")
    hint = f"; expected {' and '.join(ranges)}" if ranges else ""
    hint += " (each with the other factors as given)" if len(ranges) > 1 else ""
    if not ranges:           # no one factor mends it: each one's range alone
        alone = [f"{key} in {_range_text(*_valid_range(c, {key: 1.0}, key, reference_n))}"
                 for key in factors]
        hint = f"; expected factors that keep them (each alone: {', '.join(alone)})"
    raise TyreError(f"{reason}{hint}")


def _range_text(low, high) -> str:
    opening = "(0" if low == 0 else f"[{low:.4g}"
    return f"{opening}, {'inf)' if math.isinf(high) else f'{high:.4g}]'}"


def _valid_range(c, factors, key, reference_n, span=1e6, steps=40):
    """(low, high) of the factor ``key`` for which the variant keeps the laws' conditions, the
    other factors as given: bisection in log(factor) from the nearest valid point (1, or the
    given value) outwards to 1/span and span; 0 and inf where the condition never fails."""
    def ok(value):
        try:
            trial = variant(c, None, reference_n, check=False, **{**factors, key: value})
        except TyreError:
            return False
        return physical_violation(trial) is None

    start = 1.0 if ok(1.0) else None
    if start is None:
        return math.nan, math.nan
    bounds = []
    for end, none in ((1.0 / span, 0.0), (span, math.inf)):
        if ok(end):
            bounds.append(none)
            continue
        good, bad = math.log(start), math.log(end)
        for _ in range(steps):
            middle = 0.5 * (good + bad)
            good, bad = (middle, bad) if ok(math.exp(middle)) else (good, middle)
        bounds.append(math.exp(good))
    return bounds[0], bounds[1]


# the coefficients of a characteristic a batch may vary (a variant's factors): all of them
_BATCH_FIELDS = ("C",) + tuple(f"a{i}" for i in range(1, 14))


def _batch_passes(c: MF87Coefficients) -> bool:
    """True when every tyre of a batch passes what :func:`tyre.coefficients.check` asks of the
    fields a batch varies (_BATCH_FIELDS), all tyres at once on arrays: the conditions of
    :func:`tyre.coefficients.law_violation`. False: some tyre may fail (the caller checks them
    one by one for the message)."""
    return not _coefficients.law_violation(c)


def _check_batch(c: MF87Coefficients, where: str) -> None:
    """coefficients.check for a scalar set; for a batch, its first tyre (the fields every tyre
    shares) and all tyres at once on arrays (:func:`_batch_passes`), and only when that finds a
    fault each tyre in turn, so that the message names the first tyre that fails."""
    fields = [(kind, getattr(c, kind)) for kind in CHARACTERISTICS]
    sizes = {np.size(getattr(ch, k)) for _, ch in fields for k in _BATCH_FIELDS}
    size = max(sizes)
    if size == 1:
        _coefficients.check(c, where)
        return
    first = range(1) if _batch_passes(c) else range(size)
    for i in first:
        def pick(ch):
            return dataclasses.replace(ch, **{
                k: float(np.broadcast_to(getattr(ch, k), (size,))[i]) for k in _BATCH_FIELDS})
        single = c.replace(side_force=pick(c.side_force), brake_force=pick(c.brake_force),
                           aligning_torque=pick(c.aligning_torque))
        _coefficients.check(single, f"{where} (tyre {i} of the batch)")
