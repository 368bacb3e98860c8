"""Fitting the 1987 Magic Formula to measured tyre data, the way the paper did.

Bakker, Nyborg & Pacejka (SAE 870421), "FITTING MEASURED DATA" and the sections on the influence of
vertical load and camber, in three steps:

1. **Per-curve fits** (Table 1): each measured characteristic -- side force Fy or aligning torque Mz
   against the slip angle, brake force Fx against the slip ratio, at one load and camber -- gets its
   own B, C, D, E and shifts Sh, Sv (eq. 5). :func:`fit_curve`.
2. **Load and camber laws** (Tables 2 and 3): "after processing the raw data again (corrected for the
   earlier determined horizontal and vertical shifts)", a1..a8 (eqs. 6-11) and a9..a13 (eqs. 12-13)
   are fitted to all loads and cambers of a characteristic at once, started from regressions on the
   per-curve values. The shifts found at zero camber (ply steer, conicity, rolling resistance) are
   removed from the data, as in the paper, so the resulting tyre has none; the shifts caused by
   camber are what a9, a10, a11 describe. :func:`fit_characteristic`.
3. **Combined slip**: beta of eq. (27), the direction-factor shape (``CombinedSlip``) and, when Mz is
   measured, the compliance difference s of eq. (30), from combined cornering-and-braking data, with
   the pure-slip laws held fixed. :func:`fit_combined`.

:func:`fit_tyre` runs all three on a :class:`Measurements` set (read from CSV by :func:`read_csv`)
and returns a :class:`TyreFit` holding an :class:`~tyre.coefficients.MF87Coefficients` that
:func:`tyre.coefficients.write` stores and :func:`tyre.load` reads back.

Treatments, stated once:

* **Loss.** Every fit minimises a robust loss (``soft_l1`` by default, ``huber`` or ``linear`` on
  request) with :func:`scipy.optimize.least_squares` (method ``trf``, bounds). The loss scale is
  twice a robust noise estimate (1.4826 x the median absolute residual of a first, plain
  least-squares pass, then of the first robust pass) for a curve, three times the median per-curve residual share for the laws.
* **Weights in the law fits.** Each point's residual is divided by the peak |D| of its curve, so
  every load counts by its relative error, not its absolute size.
* **Standard errors** come from the jacobian at the solution (central differences), weighted as the
  robust loss weights the points (iteratively reweighted least squares): cov = s^2 (J' W J)^-1 with
  W = rho'(z), s^2 = sum(W r^2)/(n - p).
* **Poorly determined coefficients** are reported as warnings: a relative standard error above 25 %
  (of max(1, |E|) for E, a share of the peak slip for Sh and of the peak for Sv), a coefficient at a
  bound, a pair correlated beyond |r| = 0.995 (the load laws' a3, a4, a5 often are: their forces are
  determined, the individual values are not), or data that never pass the peak.
* **Brake force and driving slip.** The model (:mod:`tyre.mf87`) evaluates Fx at the signed braking
  slip kappa/(1 + kappa + |kappa|) (kappa itself when braking); the fits use the same abscissa, so a
  data set with driving slip is fitted by the curve the model evaluates.
* **One-sided data** (a braking sweep from 0 to lock): Sh and Sv cannot be told apart from one side
  of the origin, so Sh is held at 0 and Sv alone takes the offset (the paper's Table 1 does the
  same for Fx; its Sv is the rolling resistance).
* **Non-finite model values** during the search (a trial load law with D = 0) are replaced by a
  large residual, so the optimiser steps back instead of failing.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from tyre import backend as _backend
from tyre import coefficients as _coefficients
from tyre import mf87
from tyre.coefficients import (DEG, EXPONENTIAL, PAPER_UNITS, SIN_ATAN, Characteristic,
                               CombinedSlip, MF87Coefficients, Validity)
from tyre.errors import TyreError
from tyre.magic_formula import curve

__all__ = [
    "Measurements", "CurveFit", "CharacteristicFit", "CombinedFit", "TyreFit", "COLUMNS",
    "QUANTITIES", "PAPER_SHAPE_FACTORS", "read_csv", "write_csv", "sample", "curves",
    "start_values", "fit_curve", "fit_characteristic", "fit_combined", "fit_tyre", "plot",
]

_NP = _backend.NUMPY

QUANTITIES = ("side_force", "aligning_torque", "brake_force")
_COLUMN_OF = {"side_force": "fy_n", "aligning_torque": "mz_nm", "brake_force": "fx_n"}
_SLIP_OF = {"side_force": "alpha_rad", "aligning_torque": "alpha_rad", "brake_force": "kappa"}
_SYMBOL = {"side_force": "Fy", "aligning_torque": "Mz", "brake_force": "Fx"}
_OUTPUT_UNIT = {"side_force": "N", "aligning_torque": "N m", "brake_force": "N"}
_SLIP_UNIT = {"side_force": "rad", "aligning_torque": "rad", "brake_force": "1"}
# The shape factors the paper settles on, eq. (9).
PAPER_SHAPE_FACTORS = {"side_force": 1.30, "aligning_torque": 2.40, "brake_force": 1.65}
# Bounds on C that keep each curve physical: a peak (C > 1); Fy and Fx keep their sign at large
# slip (C < 2); Mz may reverse (the pneumatic trail turns negative) but not beyond -D (C < 3).
_SHAPE_BOUNDS = {"side_force": (1.0, 2.0), "aligning_torque": (1.0, 3.0),
                 "brake_force": (1.0, 2.0)}
_EXPECTED_SIGN = {"side_force": 1.0, "aligning_torque": -1.0, "brake_force": 1.0}

# CSV column name -> (field of Measurements, factor to SI). Names are matched case-insensitively.
COLUMNS = {
    "alpha_rad": ("alpha_rad", 1.0), "alpha_deg": ("alpha_rad", DEG),
    "kappa": ("kappa", 1.0), "kappa_percent": ("kappa", 0.01),
    "fz_n": ("fz_n", 1.0), "fz_kn": ("fz_n", 1e3),
    "gamma_rad": ("gamma_rad", 1.0), "gamma_deg": ("gamma_rad", DEG),
    "fx_n": ("fx_n", 1.0), "fx_kn": ("fx_n", 1e3),
    "fy_n": ("fy_n", 1.0), "fy_kn": ("fy_n", 1e3),
    "mz_nm": ("mz_nm", 1.0), "mz_knm": ("mz_nm", 1e3),
}

# A slip below these is "zero" when rows are sorted into pure-slip curves.
SLIP_ANGLE_TOLERANCE_RAD = 1e-3   # 0.057 deg
SLIP_RATIO_TOLERANCE = 1e-3       # 0.1 %
LOAD_GAP_N = 300.0                # loads closer than this (sorted) belong to one nominal load
CAMBER_GAP_RAD = 0.5 * DEG        # likewise for camber
MIN_CURVE_POINTS = 8              # fewer points: no per-curve fit (the points still enter the laws)
MIN_LOADS = 3                     # eqs. (7), (8), (11) have three coefficients each

_RELATIVE_ERROR_LIMIT = 0.25
# least_squares' trust-region solver: "exact" (an SVD of the jacobian each step) for small
# problems, "lsmr" (iterative, no SVD) for the load-law fits with thousands of residuals
_LSMR_ABOVE = 5000
_CORRELATION_LIMIT = 0.995


# =========================================================================== data


@dataclass(frozen=True)
class Measurements:
    """Measured (or another model's) steady-state tyre data, one row per point, SI.

    ``alpha_rad`` slip angle, ``kappa`` slip ratio (< 0 braking), ``fz_n`` wheel load (> 0),
    ``gamma_rad`` camber; the forces ``fx_n``, ``fy_n`` [N] and ``mz_nm`` [N m] may be None when
    not measured. Tyre axes ISO-W (positive alpha gives positive Fy; Mz = -t Fy).
    """

    alpha_rad: np.ndarray
    kappa: np.ndarray
    fz_n: np.ndarray
    gamma_rad: np.ndarray
    fx_n: np.ndarray | None = None
    fy_n: np.ndarray | None = None
    mz_nm: np.ndarray | None = None
    source: str = "<measurements>"
    lines: tuple | None = field(default=None, repr=False)   # file line of each row, for messages

    def _row(self, i: int) -> str:
        return f"line {self.lines[i]}" if self.lines is not None else f"row {i}"

    def __post_init__(self):
        n = None
        for name in ("alpha_rad", "kappa", "fz_n", "gamma_rad", "fx_n", "fy_n", "mz_nm"):
            value = getattr(self, name)
            if value is None:
                continue
            array = np.asarray(value, dtype=float)
            if array.ndim != 1:
                raise TyreError(f"{self.source}: {name} must be one-dimensional; got shape "
                                f"{array.shape}")
            if n is None:
                n = array.size
            elif array.size != n:
                raise TyreError(f"{self.source}: {name} has {array.size} values, expected {n}")
            bad = np.flatnonzero(~np.isfinite(array))
            if bad.size:
                raise TyreError(f"{self.source}: {name} is not finite in {self._row(bad[0])} "
                                f"({bad.size} rows in all); remove or repair those rows")
            object.__setattr__(self, name, array)
        if not n:
            raise TyreError(f"{self.source}: no data rows")
        if self.fx_n is None and self.fy_n is None and self.mz_nm is None:
            raise TyreError(f"{self.source}: no force column; expected at least one of fx_n, fy_n, "
                            f"mz_nm")
        self._range("fz_n", "N", 0.0, math.inf, open_low=True)
        self._range("alpha_rad", "rad", -0.5 * math.pi, 0.5 * math.pi, open_low=True,
                    open_high=True)
        self._range("kappa", "(1)", -1.0, math.inf)
        self._range("gamma_rad", "rad", -0.5 * math.pi, 0.5 * math.pi, open_low=True,
                    open_high=True)

    def _range(self, name, unit, low, high, open_low=False, open_high=False):
        array = getattr(self, name)
        bad = (array <= low if open_low else array < low) | (array >= high if open_high
                                                              else array > high)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            lo = "(" if open_low else "["
            hi = ")" if open_high else "]"
            raise TyreError(f"{self.source}: {name} = {float(array[i])!r} {unit} in {self._row(i)} "
                            f"is out of range; expected {lo}{low:g}, {high:g}{hi} {unit}")

    def __len__(self):
        return self.fz_n.size

    def output(self, quantity: str) -> np.ndarray | None:
        return getattr(self, _COLUMN_OF[quantity])


def read_csv(path, ignore=()) -> Measurements:
    """Measurements from a CSV file with a header row naming the columns (see :data:`COLUMNS`).

    SI names: ``alpha_rad, kappa, fz_n, gamma_rad, fx_n, fy_n, mz_nm``; other units by name:
    ``alpha_deg, kappa_percent, fz_kn, gamma_deg, fx_kn, fy_kn, mz_knm``. ``fz`` is required; a
    slip column may be absent (then that slip is 0 on every row), as may ``gamma`` (0) and the
    forces a data set lacks, but Fy and Mz need ``alpha`` and Fx needs ``kappa``. Lines starting
    with ``#`` are comments. A column not in the mapping is an error unless named in ``ignore``;
    an empty or non-numeric cell is an error naming its line (nothing is dropped silently).
    """
    path = Path(path)
    ignore = {name.strip().lower() for name in ignore}
    try:
        handle = open(path, newline="")
    except OSError as error:
        raise TyreError(f"{path}: cannot read measurements: {error.strerror}") from None
    with handle:
        rows = [(number, row) for number, row in enumerate(csv.reader(handle), start=1)
                if row and any(cell.strip() for cell in row) and not row[0].lstrip().startswith("#")]
    if not rows:
        raise TyreError(f"{path}: empty file; expected a header row and data rows")
    header_line, header = rows[0]
    names = [cell.strip().lower() for cell in header]
    fields: dict[str, tuple[int, float, str]] = {}
    for index, name in enumerate(names):
        if name in ignore:
            continue
        if name not in COLUMNS:
            raise TyreError(f"{path}: line {header_line}: unknown column {header[index].strip()!r}; "
                            f"expected names from {', '.join(COLUMNS)} (or pass it to ignore)")
        target, factor = COLUMNS[name]
        if target in fields:
            raise TyreError(f"{path}: line {header_line}: columns {fields[target][2]!r} and "
                            f"{name!r} both give {target}; keep one")
        fields[target] = (index, factor, name)
    if "fz_n" not in fields:
        raise TyreError(f"{path}: missing the wheel-load column fz_n (or fz_kn)")
    if "alpha_rad" not in fields and "kappa" not in fields:
        raise TyreError(f"{path}: missing a slip column: alpha_rad (alpha_deg) or kappa "
                        f"(kappa_percent)")
    for quantity, column in _COLUMN_OF.items():
        slip = _SLIP_OF[quantity]
        if column in fields and slip not in fields:
            raise TyreError(f"{path}: column {fields[column][2]!r} needs the slip column {slip} "
                            f"({'alpha_deg' if slip == 'alpha_rad' else 'kappa_percent'})")
    data = {target: np.empty(len(rows) - 1) for target in fields}
    for k, (line, row) in enumerate(rows[1:]):
        if len(row) != len(header):
            raise TyreError(f"{path}: line {line} has {len(row)} cells; the header has "
                            f"{len(header)}")
        for target, (index, factor, name) in fields.items():
            cell = row[index].strip()
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise TyreError(f"{path}: line {line}: {name} = {cell!r} is not a finite number; "
                                f"remove or repair the row")
            data[target][k] = value * factor
    n = len(rows) - 1
    zeros = np.zeros(n)
    return Measurements(alpha_rad=data.get("alpha_rad", zeros), kappa=data.get("kappa", zeros),
                        fz_n=data["fz_n"], gamma_rad=data.get("gamma_rad", zeros),
                        fx_n=data.get("fx_n"), fy_n=data.get("fy_n"), mz_nm=data.get("mz_nm"),
                        source=str(path), lines=tuple(line for line, _ in rows[1:]))


def write_csv(data: Measurements, path) -> Path:
    """Write measurements with the SI header of :func:`read_csv`."""
    path = Path(path)
    columns = ["alpha_rad", "kappa", "fz_n", "gamma_rad"] + [
        c for c in ("fx_n", "fy_n", "mz_nm") if getattr(data, c) is not None]
    table = np.column_stack([getattr(data, c) for c in columns])
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([[repr(float(v)) for v in row] for row in table])
    return path


def sample(tyre, loads_n, alpha_rad=(), kappa=(), cambers_rad=(0.0,), combined_alpha_rad=(),
           combined_kappa=None) -> Measurements:
    """Measurements produced by a tyre model (any :class:`tyre.Tyre`), the paper's test programme.

    Pure cornering: an ``alpha_rad`` sweep at every load and camber. Pure braking: a ``kappa``
    sweep at every load, zero camber. Combined: a ``combined_kappa`` sweep (``kappa`` by default)
    at each slip angle of ``combined_alpha_rad``, every load, zero camber. All rows are evaluated
    with ``tyre.forces`` (which equals the pure-slip formulas when a slip is 0).
    """
    blocks = []
    alpha_rad = np.asarray(alpha_rad, dtype=float)
    kappa = np.asarray(kappa, dtype=float)
    combined_kappa = kappa if combined_kappa is None else np.asarray(combined_kappa, dtype=float)
    for fz in loads_n:
        for gamma in cambers_rad:
            if alpha_rad.size:
                blocks.append((alpha_rad, np.zeros_like(alpha_rad), fz, gamma))
        if kappa.size:
            blocks.append((np.zeros_like(kappa), kappa, fz, 0.0))
        for alpha in combined_alpha_rad:
            blocks.append((np.full_like(combined_kappa, alpha), combined_kappa, fz, 0.0))
    if not blocks:
        raise TyreError("sample: no sweep requested; give alpha_rad, kappa or combined slips")
    a = np.concatenate([b[0] for b in blocks])
    k = np.concatenate([b[1] for b in blocks])
    fz = np.concatenate([np.full(b[0].size, float(b[2])) for b in blocks])
    g = np.concatenate([np.full(b[0].size, float(b[3])) for b in blocks])
    fx, fy, mz = tyre.forces(k, a, fz, g)
    return Measurements(alpha_rad=a, kappa=k, fz_n=fz, gamma_rad=g, fx_n=np.asarray(fx, float),
                        fy_n=np.asarray(fy, float), mz_nm=np.asarray(mz, float),
                        source=f"sample of {getattr(tyre, 'name', 'tyre')}")


# =========================================================================== curves


@dataclass(frozen=True)
class Curve:
    """One measured characteristic: the rows of a pure-slip sweep at one nominal load and camber."""

    quantity: str
    load_n: float
    camber_rad: float
    rows: np.ndarray


def _clusters(values: np.ndarray, gap: float) -> np.ndarray:
    """Label of each value: sorted values split wherever consecutive ones differ by more than gap."""
    order = np.argsort(values, kind="stable")
    breaks = np.concatenate([[0], np.cumsum(np.diff(values[order]) > gap)])
    labels = np.empty(values.size, dtype=int)
    labels[order] = breaks
    return labels


def _pure_rows(data: Measurements, quantity: str) -> np.ndarray:
    if quantity == "brake_force":
        return np.abs(data.alpha_rad) <= SLIP_ANGLE_TOLERANCE_RAD
    return np.abs(data.kappa) <= SLIP_RATIO_TOLERANCE


def _combined_rows(data: Measurements) -> np.ndarray:
    return ((np.abs(data.alpha_rad) > SLIP_ANGLE_TOLERANCE_RAD)
            & (np.abs(data.kappa) > SLIP_RATIO_TOLERANCE))


def curves(data: Measurements, quantity: str) -> list[Curve]:
    """The pure-slip curves of one quantity, grouped by nominal load and camber.

    Pure cornering rows have |kappa| <= SLIP_RATIO_TOLERANCE, pure braking rows |alpha| <=
    SLIP_ANGLE_TOLERANCE_RAD; loads within LOAD_GAP_N and cambers within CAMBER_GAP_RAD of their
    sorted neighbours form one nominal value (the mean is reported; the fits use each row's own).
    """
    if data.output(quantity) is None:
        return []
    rows = np.flatnonzero(_pure_rows(data, quantity))
    if rows.size == 0:
        return []
    load_label = _clusters(data.fz_n[rows], LOAD_GAP_N)
    camber_label = _clusters(data.gamma_rad[rows], CAMBER_GAP_RAD)
    out = []
    for label in sorted(set(zip(load_label, camber_label))):
        members = rows[(load_label == label[0]) & (camber_label == label[1])]
        slip = getattr(data, _SLIP_OF[quantity])[members]
        if np.ptp(slip) == 0.0:   # e.g. the zero-slip points of combined sweeps: not a curve
            continue
        out.append(Curve(quantity, float(data.fz_n[members].mean()),
                         float(data.gamma_rad[members].mean()), members[np.argsort(slip, kind="stable")]))
    return out


def _abscissa(quantity: str, slip):
    """The slip the curve is a function of: alpha, or the signed braking slip for Fx (mf87)."""
    if quantity == "brake_force":
        return mf87._signed_braking_slip(np.asarray(slip, dtype=float), _NP)
    return np.asarray(slip, dtype=float)


# =========================================================================== least squares


def _rho_prime(z: np.ndarray, loss: str) -> np.ndarray:
    """Derivative of scipy's loss rho(z), z = (r/f)^2: the IRLS weight of each residual."""
    if loss == "linear":
        return np.ones_like(z)
    if loss == "soft_l1":
        return 1.0 / np.sqrt(1.0 + z)
    if loss == "huber":
        return np.where(z <= 1.0, 1.0, 1.0 / np.sqrt(np.maximum(z, 1.0)))
    raise TyreError(f"loss = {loss!r}; expected 'soft_l1', 'huber' or 'linear'")


def _jacobian(fun, q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Central-difference jacobian, one-sided at a bound."""
    r0 = fun(q)
    J = np.empty((r0.size, q.size))
    for i in range(q.size):
        h = 1e-6 * (abs(q[i]) + 1e-3)
        up = q.copy()
        dn = q.copy()
        up[i] = min(q[i] + h, upper[i])
        dn[i] = max(q[i] - h, lower[i])
        J[:, i] = (fun(up) - fun(dn)) / (up[i] - dn[i])
    return J


@dataclass
class _Solution:
    p: np.ndarray                  # all parameters (free and fixed)
    covariance: np.ndarray         # of the free parameters
    free: np.ndarray               # indices of the free parameters
    residuals: np.ndarray          # unweighted, at the solution
    at_bound: list                 # indices (into p) of free parameters at a bound
    success: bool
    message: str
    cost: float


def _finite(r: np.ndarray) -> np.ndarray:
    return np.nan_to_num(r, nan=1e6, posinf=1e6, neginf=-1e6)


def _solve(residual, p0, lower, upper, free_mask, loss, f_scale) -> _Solution:
    """least_squares over the free parameters of p, then the IRLS covariance at the solution."""
    p0 = np.asarray(p0, dtype=float)
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    free = np.flatnonzero(free_mask)

    def fun(q):
        p = p0.copy()
        p[free] = q
        return _finite(residual(p))

    lo, hi = lower[free], upper[free]
    span = np.where(np.isfinite(hi - lo), hi - lo, np.abs(p0[free]) + 1.0)
    q0 = np.clip(p0[free], lo + 1e-9 * span, hi - 1e-9 * span)
    _rho_prime(np.zeros(1), loss)  # validates the loss name
    r0_size = fun(q0).size
    try:
        result = least_squares(fun, q0, bounds=(lo, hi), loss=loss, f_scale=f_scale,
                               x_scale="jac", method="trf", max_nfev=50 * (q0.size + 1),
                               tr_solver="lsmr" if q0.size * r0_size > _LSMR_ABOVE else "exact")
    except (ValueError, np.linalg.LinAlgError) as error:
        raise TyreError(f"fit failed to start: {error}") from None
    q = result.x
    r = fun(q)
    J = _jacobian(fun, q, lo, hi)
    w = _rho_prime((r / f_scale) ** 2, loss)
    dof = max(r.size - q.size, 1)
    s2 = float(np.sum(w * r * r) / dof)
    covariance = s2 * np.linalg.pinv(J.T @ (w[:, None] * J))
    at_bound = [int(free[i]) for i in range(q.size)
                if (np.isfinite(lo[i]) and q[i] - lo[i] <= 1e-6 * span[i])
                or (np.isfinite(hi[i]) and hi[i] - q[i] <= 1e-6 * span[i])]
    p = p0.copy()
    p[free] = q
    return _Solution(p, covariance, free, r, at_bound, bool(result.success), str(result.message),
                     float(result.cost))


def _correlation_warnings(names, covariance, where) -> list[str]:
    sd = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    out = []
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = covariance / np.outer(sd, sd)
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > _CORRELATION_LIMIT:
                out.append(f"{where}: {names[i]} and {names[j]} are strongly correlated "
                           f"(r = {corr[i, j]:+.4f}); they are not separately determined by these "
                           f"data (the forces they give are)")
    return out


# =========================================================================== per-curve fits


@dataclass(frozen=True)
class CurveFit:
    """A Table-1 fit of one curve, eq. (5), SI.

    B [1/rad or 1/(unit slip ratio)], C, D [N or N m], E, Sh [rad or 1], Sv [N or N m];
    ``standard_errors`` in the same units (0 for a held coefficient, named in ``fixed``);
    ``rms`` [N or N m] of the residuals, ``rms_share_of_peak`` = rms/|D|; ``warnings`` name the
    poorly determined coefficients. ``slip`` and ``measured`` are the data (the slip column of the
    quantity: alpha [rad] or kappa), ``start`` the starting values read off the data.
    """

    quantity: str
    load_n: float
    camber_rad: float
    B: float
    C: float
    D: float
    E: float
    Sh: float
    Sv: float
    standard_errors: dict
    rms: float
    rms_share_of_peak: float
    fixed: tuple = ()
    warnings: tuple = ()
    success: bool = True
    slip: np.ndarray = field(default=None, repr=False)
    measured: np.ndarray = field(default=None, repr=False)
    start: dict = field(default_factory=dict, repr=False)

    @property
    def stiffness(self) -> float:
        """BCD: the slope at the (shifted) origin, N/rad, N m/rad or N per unit slip ratio."""
        return self.B * self.C * self.D

    @property
    def n_points(self) -> int:
        return 0 if self.measured is None else int(self.measured.size)

    def evaluate(self, slip):
        """The fitted curve at slip angles [rad] (Fy, Mz) or slip ratios (Fx)."""
        x = _abscissa(self.quantity, slip)
        return curve(x, self.B, self.C, self.D, self.E, self.Sh, self.Sv, _NP)

    def in_paper_units(self) -> dict:
        """B, C, D, E, Sh, Sv, BCD with slip in deg (Fy, Mz) or percent (Fx): Table 1's units."""
        unit = 0.01 if self.quantity == "brake_force" else DEG
        return {"B": self.B * unit, "C": self.C, "D": self.D, "E": self.E, "Sh": self.Sh / unit,
                "Sv": self.Sv, "BCD": self.stiffness * unit}


def start_values(quantity: str, slip, measured) -> dict:
    """Starting values read off the data (the paper's meaning of each coefficient).

    D from the peak, BCD from the slope at the origin, C from the value at the largest slip taken
    as the asymptote of eq. (3), y_inf = D sin(pi C / 2), so C = 2 - (2/pi) arcsin(y_inf/D); E from
    the peak position, (1-E) u + E arctan(u) = tan(pi/(2C)) at u = B x_m. For data on both sides of
    the origin Sv is the mid-value of the two peaks and Sh = (Y(0) - Sv)/BCD; for one-sided data
    Sh = 0 and Sv = Y(0). Returns B, C, D, E, Sh, Sv (SI), ``one_sided`` and ``peak_passed``.
    """
    x = _abscissa(quantity, slip)
    y = np.asarray(measured, dtype=float)
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    extent = np.max(np.abs(x))
    if extent == 0.0:
        raise TyreError(f"{_SYMBOL[quantity]} curve: every point has zero slip")
    n_pos = int(np.sum(x > 0.02 * extent))
    n_neg = int(np.sum(x < -0.02 * extent))
    one_sided = min(n_pos, n_neg) < 3 or min(x.max(), -x.min()) < 0.2 * extent
    # value and slope at the origin: a cubic through the points well inside the peak
    k = max(4, x.size // 20)
    near = np.argsort(np.abs(x), kind="stable")[:k]
    Sv = float(y[near[0]])                         # rough, to locate the peak
    if not one_sided:
        Sv = 0.5 * (float(y.max()) + float(y.min()))
    i_peak = int(np.argmax(np.abs(y - Sv)))
    x_peak_guess = abs(x[i_peak]) or extent
    close = np.abs(x) <= 0.4 * x_peak_guess
    if np.unique(x[close]).size < 4:
        close = np.zeros(x.size, bool)
        close[near[:4]] = True
    degree = min(3, np.unique(x[close]).size - 1)
    if degree >= 1:
        poly = np.polyfit(x[close], y[close], degree)
        stiffness, y_origin = float(poly[-2]), float(poly[-1])
    else:
        stiffness, y_origin = 0.0, float(y[near[0]])
    if one_sided:
        Sv = y_origin
    if stiffness == 0.0 or not math.isfinite(stiffness):
        stiffness = (y[i_peak] - Sv) / (x[i_peak] or extent)
    sign = 1.0 if stiffness > 0 else -1.0
    Sh = 0.0 if one_sided else (y_origin - Sv) / stiffness
    u = x + Sh
    # g > 0 on the first (rising) branch of either side
    g = sign * (y - Sv) * np.sign(u)
    if one_sided:
        D = sign * float(np.max(np.abs(y - Sv)))
        side = np.sign(u[np.argmax(np.abs(u))]) or 1.0
    else:
        D = sign * 0.5 * (float(g[u > 0].max()) + float(g[u < 0].max()))
        side = 1.0 if u.max() >= -u.min() else -1.0
    if not (math.isfinite(D) and abs(D) > 0.0 and math.isfinite(stiffness)):
        raise TyreError(f"{_SYMBOL[quantity]} curve: the values do not vary with the slip (peak "
                        f"{D!r}); nothing to fit")
    on_side = side * u > 0
    i_m = int(np.flatnonzero(on_side)[np.argmax(g[on_side])])
    x_m = abs(u[i_m])
    far = np.abs(u[on_side])
    peak_passed = bool(far.max() > 1.25 * x_m)
    low, high = _SHAPE_BOUNDS[quantity]
    if peak_passed:
        outer = np.argsort(far)[-3:]
        ratio = float(np.mean(g[on_side][outer])) / abs(D)
        C = 2.0 - (2.0 / math.pi) * math.asin(min(1.0, max(-1.0, ratio)))   # eq. (3) inverted
    else:
        C = PAPER_SHAPE_FACTORS[quantity]
    C = min(max(C, low + 0.02), high - 0.02)
    B = abs(stiffness / (C * D))
    if peak_passed:
        bu = B * x_m
        target = math.tan(0.5 * math.pi / C)
        E = (bu - target) / (bu - math.atan(bu)) if bu > 1e-6 else 0.0
        E = min(max(E, -10.0), 0.9)
    else:
        E = 0.0
    return {"B": B, "C": C, "D": D, "E": E, "Sh": Sh, "Sv": Sv, "one_sided": bool(one_sided),
            "peak_passed": bool(peak_passed)}


_CURVE_NAMES = ("B", "C", "D", "E", "Sh", "Sv")


def fit_curve(quantity: str, slip, measured, load_n: float = math.nan, camber_rad: float = 0.0,
              shape_factor: float | None = None, loss: str = "soft_l1") -> CurveFit:
    """Fit B, C, D, E, Sh, Sv of eq. (5) to one measured curve (Table 1).

    ``quantity`` is "side_force" or "aligning_torque" (slip = alpha [rad]) or "brake_force" (slip =
    kappa); ``measured`` in N or N m. ``shape_factor`` holds C at a value (e.g. eq. 9) instead of
    fitting it. Bounds: B > 0, C within the physical range of the quantity (1 < C < 2 for Fy and
    Fx, 1 < C < 3 for Mz), D of the sign of the slope at the origin and within 0.2-5 times its
    starting value, E in [-30, 0.999], |Sh| below a fifth of the largest slip, |Sv| below twice
    the starting D. The fit starts from :func:`start_values` and from the typical C of eq. (9),
    keeping the better, first with a plain and then with the robust loss.
    """
    if quantity not in QUANTITIES:
        raise TyreError(f"quantity = {quantity!r}; expected one of {', '.join(QUANTITIES)}")
    slip = np.asarray(slip, dtype=float)
    y = np.asarray(measured, dtype=float)
    symbol = _SYMBOL[quantity]
    where = f"{symbol} at {load_n / 1e3:.3g} kN, camber {camber_rad / DEG:.3g} deg"
    if slip.shape != y.shape or slip.ndim != 1:
        raise TyreError(f"{where}: slip and measured values must be 1-D of one length; got "
                        f"{slip.shape} and {y.shape}")
    if not (np.isfinite(slip).all() and np.isfinite(y).all()):
        raise TyreError(f"{where}: slip or measured values are not finite")
    n_free = 6 - (shape_factor is not None)
    if y.size < max(MIN_CURVE_POINTS, n_free + 2):
        raise TyreError(f"{where}: {y.size} points; a curve fit needs at least "
                        f"{max(MIN_CURVE_POINTS, n_free + 2)}")
    low_c, high_c = _SHAPE_BOUNDS[quantity]
    if shape_factor is not None and not (low_c < shape_factor < high_c):
        raise TyreError(f"{where}: shape factor C = {shape_factor}; expected {low_c} < C < {high_c}")
    x = _abscissa(quantity, slip)
    start = start_values(quantity, slip, y)
    x_ref = float(np.max(np.abs(x)))
    y_ref = float(np.max(np.abs(y))) or 1.0
    xn, yn = x / x_ref, y / y_ref

    def residual(p):
        return curve(xn, p[0], p[1], p[2], p[3], p[4], p[5], _NP) - yn

    D0 = start["D"] / y_ref
    lower = np.array([0.0, low_c, min(0.2 * D0, 5 * D0), -30.0, -0.2, -2 * abs(D0)])
    upper = np.array([np.inf, high_c, max(0.2 * D0, 5 * D0), 0.999, 0.2, 2 * abs(D0)])
    free = np.ones(6, bool)
    fixed = []
    if shape_factor is not None:
        free[1] = False
        fixed.append("C")
    if start["one_sided"]:
        free[4] = False
        fixed.append("Sh")
    starts = []
    c_candidates = [shape_factor] if shape_factor is not None else [start["C"]]
    if shape_factor is None and abs(start["C"] - PAPER_SHAPE_FACTORS[quantity]) > 0.05:
        c_candidates.append(PAPER_SHAPE_FACTORS[quantity])
    for k, C in enumerate(c_candidates):
        B = abs(start["B"] * start["C"] / C)
        E = start["E"] if k == 0 else 0.0
        starts.append(np.array([B * x_ref, C, D0, E, start["Sh"] / x_ref, start["Sv"] / y_ref]))
    best = None
    for p0 in starts:
        solution = _solve(residual, p0, lower, upper, free, "linear", 1.0)
        if best is None or solution.cost < best.cost:
            best = solution
    if loss != "linear":
        for _ in range(2):  # the noise estimate from the plain fit is biased by outliers: twice
            sigma = 1.4826 * float(np.median(np.abs(best.residuals)))
            f_scale = max(2.0 * sigma, 1e-6)
            best = _solve(residual, best.p, lower, upper, free, loss, f_scale)
    p = best.p
    scale = np.array([1.0 / x_ref, 1.0, y_ref, 1.0, x_ref, y_ref])
    values = dict(zip(_CURVE_NAMES, p * scale))
    se = dict.fromkeys(_CURVE_NAMES, 0.0)
    sd = np.sqrt(np.clip(np.diag(best.covariance), 0.0, None))
    for k, i in enumerate(best.free):
        se[_CURVE_NAMES[i]] = float(sd[k] * scale[i])
    rms = float(np.sqrt(np.mean((best.residuals * y_ref) ** 2)))
    peak = abs(values["D"])
    warnings = []
    if not best.success:
        warnings.append(f"{where}: the optimiser stopped without converging ({best.message})")
    if not start["peak_passed"]:
        warnings.append(f"{where}: the data do not pass the peak; D, C and E are extrapolated "
                        f"and poorly determined")
    slip_unit = "%" if quantity == "brake_force" else "deg"
    to_display = 100.0 if quantity == "brake_force" else 1.0 / DEG
    peak_slip = _peak_slip(values)
    limits = {"B": _RELATIVE_ERROR_LIMIT * values["B"], "C": _RELATIVE_ERROR_LIMIT * values["C"],
              "D": _RELATIVE_ERROR_LIMIT * peak,
              "E": _RELATIVE_ERROR_LIMIT * max(1.0, abs(values["E"])),
              "Sh": 0.1 * peak_slip, "Sv": 0.05 * peak}
    for name in _CURVE_NAMES:
        if name in fixed:
            continue
        if se[name] > abs(limits[name]):
            shown = (f"{values[name] * to_display:.4g} +- {se[name] * to_display:.2g} {slip_unit}"
                     if name == "Sh" else f"{values[name]:.4g} +- {se[name]:.2g}")
            warnings.append(f"{where}: {name} = {shown} is poorly determined")
    for i in best.at_bound:
        warnings.append(f"{where}: {_CURVE_NAMES[i]} = {values[_CURVE_NAMES[i]]:.4g} is at its "
                        f"bound; the curve may not describe these data")
    free_names = [_CURVE_NAMES[i] for i in best.free]
    warnings += _correlation_warnings(free_names, best.covariance, where)
    return CurveFit(quantity=quantity, load_n=float(load_n), camber_rad=float(camber_rad),
                    standard_errors=se, rms=rms, rms_share_of_peak=rms / peak if peak else math.inf,
                    fixed=tuple(fixed), warnings=tuple(warnings), success=best.success,
                    slip=slip, measured=y, start=start,
                    **{k: float(v) for k, v in values.items()})


def _peak_slip(values) -> float:
    """|x| at the peak of a curve (without shifts), from tyre.magic_formula.peak_argument."""
    from tyre.magic_formula import peak_argument
    if values["C"] <= 1.0:
        return math.inf
    return float(peak_argument(values["C"], values["E"], _backend.MATH) / values["B"])


# =========================================================================== load and camber laws


def _paper_factors(quantity: str) -> dict:
    """Factor that turns each coefficient in the paper's units (kN, deg, %) into SI."""
    return _coefficients._characteristic_scales(
        quantity, _coefficients._scales(PAPER_UNITS, "paper units"))


@dataclass(frozen=True)
class CurveQuality:
    """How well the load and camber laws describe one curve (Figs. 6-8)."""

    quantity: str
    load_n: float
    camber_rad: float
    n_points: int
    rms: float                    # N or N m
    rms_share_of_peak: float      # rms / |D(Fz)| of the laws


@dataclass(frozen=True)
class CharacteristicFit:
    """The load (Table 2) and camber (Table 3) laws of one characteristic, fitted to all its curves.

    ``characteristic`` in SI (tyre.coefficients.Characteristic); ``parameters`` and
    ``standard_errors`` of the fitted coefficients in the paper's units (kN, deg, percent, as in
    the tables and the coefficient file); ``fixed`` the coefficients held; ``shifts`` the
    zero-camber shifts removed from the data, per load: (load_n, Sh [rad or 1], Sv [N or N m]);
    ``curves`` the per-curve quality; ``rms_share_of_peak`` over all points.
    """

    quantity: str
    characteristic: Characteristic
    parameters: dict
    standard_errors: dict
    fixed: tuple
    curves: tuple
    rms_share_of_peak: float
    shifts: tuple
    shift_standard_errors: tuple = ()
    warnings: tuple = ()
    slip: np.ndarray = field(default=None, repr=False)        # all rows used, corrected for shifts
    corrected: np.ndarray = field(default=None, repr=False)
    fz_n: np.ndarray = field(default=None, repr=False)
    gamma_rad: np.ndarray = field(default=None, repr=False)
    curve_index: np.ndarray = field(default=None, repr=False)

    def evaluate(self, slip, fz_n, gamma_rad=0.0):
        """The laws' curve (no zero-camber shifts) at slip [rad or 1], load [N], camber [rad]."""
        return _law_curve(self.characteristic, self.quantity, _abscissa(self.quantity, slip),
                          np.asarray(fz_n, float), np.asarray(gamma_rad, float))


def _law_curve(char: Characteristic, quantity: str, x, fz, gamma):
    gamma = gamma if quantity != "brake_force" else 0.0 * gamma
    B, C, D, E, Sh, Sv = mf87.load_laws(char, fz, gamma, _NP)
    return curve(x, B, C, D, E, Sh, Sv, _NP)


def _interp_shift(shifts, fz):
    """Zero-camber shifts Sh, Sv at loads fz from (load_n, Sh, Sv) rows: linear in load between."""
    rows = sorted(shifts)
    loads = [r[0] for r in rows]
    return np.interp(fz, loads, [r[1] for r in rows]), np.interp(fz, loads, [r[2] for r in rows])


def _curve_shifts(curve_fits):
    """(load_n, Sh, Sv) of the zero-camber per-curve fits."""
    return tuple((c.load_n, c.Sh, c.Sv) for c in curve_fits if abs(c.camber_rad) < CAMBER_GAP_RAD)


def _stiffness_law_start(quantity: str, fz_kn: np.ndarray, stiffness: np.ndarray):
    """a3, a4, a5 of eq. (7) or (8) fitted to per-curve BCD values (paper units).

    Variable projection: a3 (eq. 7) or a3, a4 (eq. 8) enter linearly, so a grid over the
    nonlinear ones with linear least squares for the rest finds the global optimum; a small
    nonlinear refinement follows.
    """
    best = (math.inf, None)
    if quantity == "side_force":
        for a4 in np.linspace(0.2, 2.0, 19):
            for a5 in np.geomspace(0.01, 5.0, 40):
                basis = np.sin(a4 * np.arctan(a5 * fz_kn))
                a3 = float(basis @ stiffness / (basis @ basis))
                cost = float(np.sum((a3 * basis - stiffness) ** 2))
                if a3 > 0 and cost < best[0]:
                    best = (cost, np.array([a3, a4, a5]))
        model = lambda p: p[0] * np.sin(p[1] * np.arctan(p[2] * fz_kn))
        bounds = ([0.0, 0.0, 0.0], [np.inf, 2.0, 10.0])
    else:
        for a5 in np.concatenate([[0.0], np.geomspace(1e-3, 2.0, 60)]):
            basis = np.column_stack([fz_kn ** 2, fz_kn]) * np.exp(-a5 * fz_kn)[:, None]
            coef, *_ = np.linalg.lstsq(basis, stiffness, rcond=None)
            cost = float(np.sum((basis @ coef - stiffness) ** 2))
            if cost < best[0]:
                best = (cost, np.array([coef[0], coef[1], a5]))
        model = lambda p: (p[0] * fz_kn ** 2 + p[1] * fz_kn) * np.exp(-p[2] * fz_kn)
        bounds = ([-np.inf, -np.inf, 0.0], [np.inf, np.inf, 10.0])
    p0 = best[1]
    span = np.array(bounds[1]) - np.array(bounds[0])
    p0 = np.clip(p0, np.array(bounds[0]) + 1e-9 * np.where(np.isfinite(span), span, 1),
                 np.array(bounds[1]) - 1e-9 * np.where(np.isfinite(span), span, 1))
    result = least_squares(lambda p: model(p) - stiffness, p0, bounds=bounds, x_scale="jac")
    return result.x


def fit_characteristic(data: Measurements, quantity: str, curve_fits=None,
                       shape_factor: float | None = None, loss: str = "soft_l1",
                       fit_camber: bool | None = None,
                       refine_shifts: bool = True) -> CharacteristicFit:
    """Fit the load laws (eqs. 6-11) and camber laws (eqs. 12-13) of one characteristic.

    All pure-slip rows of the quantity, at every load and camber, enter one least-squares problem,
    corrected first for the zero-camber shifts of the per-curve fits (``curve_fits``; fitted here
    when None), interpolated linearly in load. Starting values: D, E at zero camber regressed on
    Fz (eqs. 6, 11), BCD fitted with eq. (7) or (8), C the median of the per-curve values (or the
    given ``shape_factor``, held); a9 from the camber shifts Delta Sh = Sh - Sh(0) (eq. 12), a10,
    a11 from Delta Sv, a12 from the ratio B(gamma)/B(0) (eq. 13), a13 (Mz only; the paper keeps
    it 0 for Fy) from E(0)/E(gamma). Camber laws are fitted when the data hold cambered curves
    (``fit_camber`` None) and held at 0 otherwise. Needs at least three loads at zero camber.

    ``refine_shifts``: the zero-camber shifts (Sh, Sv per load) start from the per-curve fits and
    are refined together with the laws (they are nuisance parameters: this keeps each curve's
    noise out of the correction; default), or are held at the per-curve values, which is the
    paper's procedure ("corrected for the earlier determined horizontal and vertical shifts").
    """
    symbol = _SYMBOL[quantity]
    if data.output(quantity) is None:
        raise TyreError(f"{data.source}: no {_COLUMN_OF[quantity]} column for the {symbol} laws")
    groups = curves(data, quantity)
    if not groups:
        raise TyreError(f"{data.source}: no pure-slip {symbol} curve (rows with "
                        f"{'alpha = 0' if quantity == 'brake_force' else 'kappa = 0'})")
    if curve_fits is None:
        curve_fits = [fit_curve(quantity, getattr(data, _SLIP_OF[quantity])[g.rows],
                                data.output(quantity)[g.rows], g.load_n, g.camber_rad,
                                None, loss)
                      for g in groups if g.rows.size >= MIN_CURVE_POINTS]
    curve_fits = [c for c in curve_fits if c.quantity == quantity]
    if quantity == "brake_force":
        zero = list(curve_fits)
    else:
        zero = [c for c in curve_fits if abs(c.camber_rad) < CAMBER_GAP_RAD]
    loads = sorted({round(c.load_n) for c in zero})
    if len(loads) < MIN_LOADS:
        shown = ", ".join(f"{fz:.0f}" for fz in loads) or "none"
        raise TyreError(f"{data.source}: the {symbol} load laws (eqs. 6-11) need curves at "
                        f"{MIN_LOADS} or more loads{' at zero camber' if quantity != 'brake_force' else ''}; "
                        f"found {len(loads)} ({shown} N)")
    sign = np.sign(np.median([c.D for c in zero]))
    if sign != _EXPECTED_SIGN[quantity]:
        raise TyreError(
            f"{data.source}: {symbol} {'falls' if sign < 0 else 'rises'} with "
            f"{'kappa' if quantity == 'brake_force' else 'alpha'} at the origin; the 1987 model "
            f"(ISO-W axes, Mz = -t Fy, kappa < 0 braking) expects it to "
            f"{'rise' if _EXPECTED_SIGN[quantity] > 0 else 'fall'}: check the sign convention of "
            f"{_COLUMN_OF[quantity]}")
    factors = _paper_factors(quantity)
    fz_kn = np.array([c.load_n for c in zero]) / 1e3
    slip_unit = factors["a9"] / factors["a12"] if quantity != "brake_force" else 0.01
    # --- starting values, paper units
    start = {}
    basis = np.column_stack([fz_kn ** 2, fz_kn])
    start["a1"], start["a2"] = np.linalg.lstsq(basis, [c.D for c in zero], rcond=None)[0]  # eq. (6)
    start["a3"], start["a4"], start["a5"] = _stiffness_law_start(
        quantity, fz_kn, np.array([c.stiffness * slip_unit for c in zero]))               # (7), (8)
    start["a6"], start["a7"], start["a8"] = np.linalg.lstsq(
        np.column_stack([fz_kn ** 2, fz_kn, np.ones_like(fz_kn)]), [c.E for c in zero],
        rcond=None)[0]                                                                     # eq. (11)
    start["C"] = float(np.median([c.C for c in zero])) if shape_factor is None else shape_factor
    low_c, high_c = _SHAPE_BOUNDS[quantity]
    start["C"] = min(max(start["C"], low_c + 0.01), high_c - 0.01)
    cambered = [c for c in curve_fits if abs(c.camber_rad) >= CAMBER_GAP_RAD]
    if fit_camber is None:
        fit_camber = bool(cambered) and quantity != "brake_force"
    rows_all = np.concatenate([g.rows for g in groups])
    gamma_max_deg = float(np.max(np.abs(data.gamma_rad[rows_all]))) / DEG
    names = ["C", "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8"]
    if fit_camber:
        if not cambered:
            raise TyreError(f"{data.source}: the {symbol} camber laws need curves at nonzero camber")
        names += ["a9", "a10", "a11", "a12"] + (["a13"] if quantity == "aligning_torque" else [])
        shift_h, shift_v = _interp_shift(_curve_shifts(curve_fits),
                                         np.array([c.load_n for c in cambered]))
        g_deg = np.array([c.camber_rad for c in cambered]) / DEG
        f_kn = np.array([c.load_n for c in cambered]) / 1e3
        d_sh = (np.array([c.Sh for c in cambered]) - shift_h) / slip_unit
        d_sv = np.array([c.Sv for c in cambered]) - shift_v
        start["a9"] = float(d_sh @ g_deg / (g_deg @ g_deg))                                  # (12)
        if len(set(np.round(f_kn, 1))) >= 2:
            start["a10"], start["a11"] = np.linalg.lstsq(
                np.column_stack([f_kn ** 2 * g_deg, f_kn * g_deg]), d_sv, rcond=None)[0]
        else:
            start["a10"], start["a11"] = 0.0, float(d_sv @ (f_kn * g_deg)
                                                    / ((f_kn * g_deg) @ (f_kn * g_deg)))
        ratios_b, ratios_e = [], []
        for c in cambered:
            ref = min(zero, key=lambda z: abs(z.load_n - c.load_n))
            if abs(ref.load_n - c.load_n) <= LOAD_GAP_N:
                ratios_b.append((1.0 - c.B / ref.B) / abs(c.camber_rad / DEG))
                if c.E != 0 and abs(ref.E) > 0.1:
                    ratios_e.append((1.0 - ref.E / c.E) / abs(c.camber_rad / DEG))
        limit = 0.9 / gamma_max_deg
        start["a12"] = float(np.clip(np.median(ratios_b), -0.5 * limit, 0.5 * limit)) if ratios_b else 0.0
        start["a13"] = float(np.clip(np.median(ratios_e), -0.5 * limit, 0.5 * limit)) if ratios_e else 0.0
    bounds = {name: (-np.inf, np.inf) for name in names}
    bounds["C"] = (low_c, high_c)
    if quantity == "side_force":
        bounds.update(a3=(0.0, np.inf), a4=(0.0, 2.0), a5=(0.0, 10.0))
    else:
        bounds.update(a5=(0.0, 10.0))
    if fit_camber:
        limit = 0.9 / gamma_max_deg
        bounds.update(a12=(-limit, limit), a13=(-limit, limit))
    # --- the data; the zero-camber shifts (one Sh, Sv per load, linear in load between) are
    # those of the per-curve fits at the start and are refined with the laws, so that the data
    # are "corrected for the shifts" by shifts consistent with the laws, not by each curve's noise
    slip_rows = getattr(data, _SLIP_OF[quantity])[rows_all]
    x = _abscissa(quantity, slip_rows)
    fz = data.fz_n[rows_all]
    gamma = data.gamma_rad[rows_all] if quantity != "brake_force" else np.zeros(rows_all.size)
    y = data.output(quantity)[rows_all]
    zero_label = _clusters(np.array([c.load_n for c in zero]), LOAD_GAP_N)
    shift_loads = np.array([np.mean([c.load_n for c, l in zip(zero, zero_label) if l == k])
                            for k in range(zero_label.max() + 1)])
    shift_h0 = np.array([np.mean([c.Sh for c, l in zip(zero, zero_label) if l == k])
                         for k in range(zero_label.max() + 1)])
    shift_v0 = np.array([np.mean([c.Sv for c, l in zip(zero, zero_label) if l == k])
                         for k in range(zero_label.max() + 1)])
    hold_sh = all("Sh" in c.fixed for c in zero)
    m = shift_loads.size
    interpolation = np.column_stack([np.interp(fz, shift_loads, np.eye(m)[j]) for j in range(m)])
    curve_index = np.concatenate([np.full(g.rows.size, i) for i, g in enumerate(groups)])
    group_peak = np.empty(len(groups))
    for i, g in enumerate(groups):
        match = [c for c in curve_fits if abs(c.load_n - g.load_n) < 1 and
                 abs(c.camber_rad - g.camber_rad) < 1e-9]
        group_peak[i] = abs(match[0].D) if match else abs(np.interp(
            g.load_n, [c.load_n for c in zero], [c.D for c in zero]))
    weight = 1.0 / group_peak[curve_index]
    n_law = len(names)
    sv_scale = float(np.max(group_peak))
    template = Characteristic(C=start["C"], a1=0, a2=0, a3=0, a4=0, a5=0, a6=0, a7=0, a8=0,
                              stiffness_law=SIN_ATAN if quantity == "side_force" else EXPONENTIAL)

    def characteristic(p):
        return dataclasses.replace(template, **{n: float(v) * factors[n] for n, v in zip(names, p)})

    def corrected(p):
        """(x, y) of the rows corrected for the zero-camber shifts in p (Sh in paper units)."""
        sh = p[n_law:n_law + m] * slip_unit
        sv = p[n_law + m:] * sv_scale
        return x + interpolation @ sh, y - interpolation @ sv

    def residual(p):
        x_c, y_c = corrected(p)
        return (_law_curve(characteristic(p[:n_law]), quantity, x_c, fz, gamma) - y_c) * weight

    # parameters: the laws' coefficients (paper units), then Sh per load (deg or %), then Sv per
    # load as a share of the largest peak
    p0 = np.concatenate([[start[n] for n in names], shift_h0 / slip_unit, shift_v0 / sv_scale])
    lower = np.concatenate([[bounds[n][0] for n in names], np.full(2 * m, -np.inf)])
    upper = np.concatenate([[bounds[n][1] for n in names], np.full(2 * m, np.inf)])
    free = np.concatenate([[not (n == "C" and shape_factor is not None) for n in names],
                           np.full(m, refine_shifts and not hold_sh),
                           np.full(m, refine_shifts)])
    share = float(np.median([c.rms_share_of_peak for c in curve_fits]))
    f_scale = max(3.0 * share, 1e-4)
    solution = _solve(residual, p0, lower, upper, free, "linear" if loss == "linear" else loss,
                      f_scale)
    if quantity == "side_force" and loss != "linear":
        # the sin-atan law is the one with distant local optima: try a plain-loss start as well
        alt = _solve(residual, p0, lower, upper, free, "linear", 1.0)
        alt = _solve(residual, alt.p, lower, upper, free, loss, f_scale)
        if alt.cost < solution.cost:
            solution = alt
    p = solution.p
    char = characteristic(p[:n_law])
    parameters = dict(zip(names, map(float, p[:n_law])))
    sd_all = np.zeros(p.size)
    sd_all[solution.free] = np.sqrt(np.clip(np.diag(solution.covariance), 0.0, None))
    standard_errors = {name: float(sd_all[i]) for i, name in enumerate(names)}
    x_c, y_c = corrected(p)
    shifts = tuple((float(load), float(p[n_law + j] * slip_unit), float(p[n_law + m + j] * sv_scale))
                   for j, load in enumerate(shift_loads))
    shift_errors = tuple((float(load), float(sd_all[n_law + j] * slip_unit),
                          float(sd_all[n_law + m + j] * sv_scale))
                         for j, load in enumerate(shift_loads))
    keep = np.isin(solution.free, np.arange(n_law))
    law_covariance = solution.covariance[np.ix_(keep, keep)]
    fixed = tuple(n for n, f in zip(names, free) if not f)
    if not fit_camber and quantity != "brake_force":
        fixed += ("a9", "a10", "a11", "a12", "a13")
    elif quantity == "side_force":
        fixed += ("a13",)
    where = f"{symbol} laws"
    warnings = []
    if not solution.success:
        warnings.append(f"{where}: the optimiser stopped without converging ({solution.message})")
    for i in solution.at_bound:
        warnings.append(f"{where}: {names[i]} = {p[i]:.4g} is at its bound")
    free_names = [names[i] for i in solution.free if i < n_law]
    for k, name in enumerate(free_names):
        value = parameters[name]
        if name != "C" and abs(value) > 0 and standard_errors[name] > _RELATIVE_ERROR_LIMIT * abs(value) \
                and name not in ("a6", "a7", "a8", "a9", "a10", "a11", "a12", "a13"):
            warnings.append(f"{where}: {name} = {value:.4g} +- {standard_errors[name]:.2g} is "
                            f"poorly determined")
    warnings += _correlation_warnings(free_names, law_covariance, where)
    model = _law_curve(char, quantity, x_c, fz, gamma)
    residuals = model - y_c
    qualities = []
    B, C, D, E, _, _ = mf87.load_laws(char, fz, gamma, _NP)
    for i, g in enumerate(groups):
        m = curve_index == i
        rms = float(np.sqrt(np.mean(residuals[m] ** 2)))
        peak = float(np.mean(np.abs(D[m])))
        qualities.append(CurveQuality(quantity, g.load_n, g.camber_rad, int(m.sum()), rms,
                                      rms / peak))
    total_share = float(np.sqrt(np.mean((residuals / np.abs(D)) ** 2)))
    slip_c = slip_rows + (x_c - x)   # the shifted slip; exact but for Fx in driving
    return CharacteristicFit(quantity=quantity, characteristic=char, parameters=parameters,
                             standard_errors=standard_errors, fixed=fixed, curves=tuple(qualities),
                             rms_share_of_peak=total_share, shifts=shifts,
                             shift_standard_errors=shift_errors,
                             warnings=tuple(warnings), slip=slip_c,
                             corrected=y_c, fz_n=fz, gamma_rad=data.gamma_rad[rows_all],
                             curve_index=curve_index)


# =========================================================================== combined slip


@dataclass(frozen=True)
class CombinedFit:
    """Combined-slip parameters fitted to combined cornering-and-braking data, pure laws fixed.

    ``combined`` the fitted :class:`~tyre.coefficients.CombinedSlip`; ``parameters`` and
    ``standard_errors``: beta [1/kN] (eq. 27), direction-factor centre and exponent, and, when Mz
    was measured, the compliance difference s = 1/C_cy - 1/C_cx [mm/kN] (eq. 30; only the
    difference is determined: C_cx is kept and C_cy solved from s). RMS shares of the peaks.
    """

    combined: CombinedSlip
    parameters: dict
    standard_errors: dict
    n_points: int
    rms_share_fx: float
    rms_share_fy: float
    rms_share_mz: float | None
    warnings: tuple = ()


def fit_combined(data: Measurements, coefficients: MF87Coefficients, shifts=None,
                 loss: str = "soft_l1") -> CombinedFit | None:
    """Fit beta, the direction-factor shape and s (eqs. 26, 27, 29, 30) to the combined rows.

    Combined rows have both |alpha| and |kappa| above the zero tolerances; None when there are
    none. The data are corrected, as the paper corrects Figs. 19-24, for the zero-camber shifts of
    the pure curves (rolling resistance on Fx; Sh, Sv of Fy on alpha and Fy; Sv of Mz on Mz).
    ``shifts``: quantity -> (load_n, Sh, Sv) rows, as :attr:`CharacteristicFit.shifts` (no
    correction for a quantity without them). Residuals are shares of the pure-slip peaks D(Fz).
    """
    shifts = dict(shifts or {})
    rows = np.flatnonzero(_combined_rows(data))
    if rows.size == 0:
        return None
    if data.fx_n is None or data.fy_n is None:
        raise TyreError(f"{data.source}: combined-slip rows need both fx_n and fy_n")
    if rows.size < 10:
        raise TyreError(f"{data.source}: {rows.size} combined-slip rows; the combined fit needs "
                        f"at least 10")
    fz = data.fz_n[rows]
    gamma = data.gamma_rad[rows]
    alpha = data.alpha_rad[rows].copy()
    kappa = data.kappa[rows].copy()
    fx = data.fx_n[rows].copy()
    fy = data.fy_n[rows].copy()
    mz = None if data.mz_nm is None else data.mz_nm[rows].copy()
    if shifts.get("side_force"):
        sh, sv = _interp_shift(shifts["side_force"], fz)
        alpha, fy = alpha + sh, fy - sv
    if shifts.get("brake_force"):
        sh, sv = _interp_shift(shifts["brake_force"], fz)
        kappa, fx = kappa + sh, fx - sv
    if mz is not None and shifts.get("aligning_torque"):
        mz = mz - _interp_shift(shifts["aligning_torque"], fz)[1]
    kappa = np.maximum(kappa, -1.0)
    dx = np.abs(mf87.load_laws(coefficients.brake_force, fz, 0.0, _NP)[2])
    dy = np.abs(mf87.load_laws(coefficients.side_force, fz, gamma, _NP)[2])
    dm = np.abs(mf87.load_laws(coefficients.aligning_torque, fz, gamma, _NP)[2])
    base = coefficients.combined
    names = ["beta_per_kn", "direction_factor_centre", "direction_factor_exponent"]
    p0 = [base.longitudinal_force_sensitivity_per_n * 1e3, base.direction_factor_centre,
          base.direction_factor_exponent]
    lower, upper = [0.0, 0.05, 0.3], [1.0, 20.0, 12.0]
    c_cx = base.longitudinal_carcass_stiffness_n_per_m
    if mz is not None:
        names.append("compliance_difference_mm_per_kn")
        p0.append(base.carcass_compliance_difference_m_per_n * 1e6)
        lower.append(-0.99e6 / c_cx)
        upper.append(1e3)

    def combined_of(p):
        changes = dict(longitudinal_force_sensitivity_per_n=p[0] * 1e-3,
                       direction_factor_centre=p[1], direction_factor_exponent=p[2])
        if mz is not None:
            changes["lateral_carcass_stiffness_n_per_m"] = 1.0 / (p[3] * 1e-6 + 1.0 / c_cx)
        return dataclasses.replace(base, **changes)

    def residual(p):
        c = coefficients.replace(combined=combined_of(p))
        mx, my, mm = mf87.forces(c, kappa, alpha, fz, gamma, _NP)
        parts = [(mx - fx) / dx, (my - fy) / dy]
        if mz is not None:
            parts.append((mm - mz) / dm)
        return np.concatenate(parts)

    lower, upper = np.array(lower), np.array(upper)
    free = np.ones(len(names), bool)
    first = None
    for centre in (p0[1], 0.5, 2.0):
        for exponent in (p0[2], 1.0, 4.0):
            trial = np.array(p0, float)
            trial[1], trial[2] = centre, exponent
            cost = float(np.sum(_finite(residual(trial)) ** 2))
            if first is None or cost < first[0]:
                first = (cost, trial)
    solution = _solve(residual, first[1], lower, upper, free, "linear", 1.0)
    if loss != "linear":
        sigma = 1.4826 * float(np.median(np.abs(solution.residuals)))
        solution = _solve(residual, solution.p, lower, upper, free, loss, max(2 * sigma, 1e-5))
    p = solution.p
    sd = np.sqrt(np.clip(np.diag(solution.covariance), 0.0, None))
    parameters = dict(zip(names, map(float, p)))
    standard_errors = dict(zip(names, map(float, sd)))
    warnings = []
    for i in solution.at_bound:
        warnings.append(f"combined slip: {names[i]} = {p[i]:.4g} is at its bound")
    for name in names:
        if abs(parameters[name]) > 0 and standard_errors[name] > _RELATIVE_ERROR_LIMIT * abs(parameters[name]):
            warnings.append(f"combined slip: {name} = {parameters[name]:.4g} +- "
                            f"{standard_errors[name]:.2g} is poorly determined")
    warnings += _correlation_warnings(names, solution.covariance, "combined slip")
    r = solution.residuals
    n = rows.size
    return CombinedFit(combined=combined_of(p), parameters=parameters,
                       standard_errors=standard_errors, n_points=n,
                       rms_share_fx=float(np.sqrt(np.mean(r[:n] ** 2))),
                       rms_share_fy=float(np.sqrt(np.mean(r[n:2 * n] ** 2))),
                       rms_share_mz=float(np.sqrt(np.mean(r[2 * n:] ** 2))) if mz is not None else None,
                       warnings=tuple(warnings))


# =========================================================================== the whole tyre


@dataclass(frozen=True)
class TyreFit:
    """Everything :func:`fit_tyre` found: the tyre, and how good each step was."""

    coefficients: MF87Coefficients
    curves: tuple                 # CurveFit, Table 1
    laws: dict                    # quantity -> CharacteristicFit (Tables 2, 3) for fitted ones
    combined: CombinedFit | None
    notes: tuple = ()
    data: Measurements = field(default=None, repr=False)

    @property
    def warnings(self) -> tuple:
        out = [w for c in self.curves for w in c.warnings]
        out += [w for law in self.laws.values() for w in law.warnings]
        if self.combined is not None:
            out += list(self.combined.warnings)
        return tuple(out)

    def write(self, path, units=None) -> Path:
        """The coefficient file (the paper's units unless ``units`` says otherwise)."""
        return _coefficients.write(self.coefficients, path, units)

    def summary(self) -> str:
        """A plain-text report: Table 1 per curve, Tables 2-3 with standard errors, quality."""
        lines = [f"tyre fit: {self.coefficients.name}  (source: {self.coefficients.source})", "",
                 "Per-curve fits (Table 1; slip in deg or %, B per deg or per %):",
                 f"  {'':3} {'load kN':>7} {'camber deg':>10} {'n':>4} {'B':>8} {'C':>6} "
                 f"{'D':>9} {'E':>7} {'Sh':>7} {'Sv':>8} {'BCD':>9} {'RMS':>8} {'% peak':>7}"]
        for c in self.curves:
            v = c.in_paper_units()
            lines.append(f"  {_SYMBOL[c.quantity]:3} {c.load_n / 1e3:7.2f} {c.camber_rad / DEG:10.2f}"
                         f" {c.n_points:4d} {v['B']:8.4f} {v['C']:6.3f} {v['D']:9.2f} {v['E']:7.3f}"
                         f" {v['Sh']:7.3f} {v['Sv']:8.2f} {v['BCD']:9.2f} {c.rms:8.3g}"
                         f" {100 * c.rms_share_of_peak:7.2f}")
        for quantity, law in self.laws.items():
            lines += ["", f"{_SYMBOL[quantity]} load and camber laws (Tables 2, 3; Fz in kN, "
                          f"gamma in deg): RMS {100 * law.rms_share_of_peak:.2f} % of the peak"]
            for name, value in law.parameters.items():
                se = law.standard_errors[name]
                lines.append(f"  {name:4} = {value:11.5g}  +- {se:.3g}" + (
                    "  (held)" if name in law.fixed else ""))
            held = [n for n in law.fixed if n not in law.parameters]
            if held:
                lines.append(f"  held at 0: {', '.join(held)}")
            slip_unit, to_display = (("%", 100.0) if quantity == "brake_force"
                                     else ("deg", 1.0 / DEG))
            lines.append("  zero-camber shifts removed from the data (not part of the tyre): " +
                         "; ".join(f"{load / 1e3:.3g} kN: Sh {sh * to_display:+.3f} {slip_unit}, "
                                   f"Sv {sv:+.4g} {_OUTPUT_UNIT[quantity]}"
                                   for load, sh, sv in law.shifts))
            for q in law.curves:
                lines.append(f"  {q.load_n / 1e3:6.2f} kN {q.camber_rad / DEG:6.2f} deg: RMS "
                             f"{q.rms:8.3g} {_OUTPUT_UNIT[quantity]:4} = "
                             f"{100 * q.rms_share_of_peak:5.2f} % of the peak ({q.n_points} points)")
        if self.combined is not None:
            c = self.combined
            lines += ["", f"Combined slip ({c.n_points} points): RMS Fx {100 * c.rms_share_fx:.2f} %,"
                          f" Fy {100 * c.rms_share_fy:.2f} %"
                      + (f", Mz {100 * c.rms_share_mz:.2f} %" if c.rms_share_mz is not None else "")
                      + " of the peaks"]
            for name, value in c.parameters.items():
                lines.append(f"  {name} = {value:.5g} +- {c.standard_errors[name]:.3g}")
        v = self.coefficients.validity
        lines += ["", f"Validity written to the file: load {v.load_min_n / 1e3:.3g}-"
                      f"{v.load_max_n / 1e3:.3g} kN, camber up to {v.camber_max_rad / DEG:.3g} deg"]
        if self.notes:
            lines += ["", "Notes:"] + [f"  - {n}" for n in self.notes]
        if self.warnings:
            lines += ["", "Warnings:"] + [f"  - {w}" for w in self.warnings]
        return "\n".join(lines)

    def plot(self, path):
        return plot(self, path)


def fit_tyre(data: Measurements, name: str = "fitted", shape_factors=None, loss: str = "soft_l1",
             missing_from=None, description: str = "", source: str = "",
             refine_shifts: bool = True) -> TyreFit:
    """Fit a whole 1987 tyre: per-curve fits, load and camber laws, combined slip.

    ``shape_factors``: None (fit C), "paper" (hold eq. 9's 1.30, 2.40, 1.65) or a dict
    quantity -> C. ``refine_shifts``: see :func:`fit_characteristic` (False: the paper's
    procedure, the laws fitted to data corrected by the per-curve shifts). ``missing_from``: a tyre name, path, :class:`tyre.MF87Tyre` or
    MF87Coefficients whose characteristics stand in for those the data lack (a note says so);
    without it, a characteristic without data is an error. The validity range of the result is
    load 0 to 1.5 times the largest measured load (the largest measured load if the laws break down
    beyond it), camber up to twice the largest measured camber (10 deg when no camber was measured;
    the camber laws are then 0).
    """
    if shape_factors == "paper":
        shape_factors = dict(PAPER_SHAPE_FACTORS)
    shape_factors = dict(shape_factors or {})
    for key in shape_factors:
        if key not in QUANTITIES:
            raise TyreError(f"shape_factors has unknown key {key!r}; expected {', '.join(QUANTITIES)}")
    notes = []
    fallback = None
    if missing_from is not None:
        fallback = _coefficients_of(missing_from)
    curve_fits = []
    for quantity in QUANTITIES:
        for g in curves(data, quantity):
            if g.rows.size < MIN_CURVE_POINTS:
                notes.append(f"{_SYMBOL[quantity]} at {g.load_n / 1e3:.3g} kN, camber "
                             f"{g.camber_rad / DEG:.3g} deg: {g.rows.size} points, too few for a "
                             f"per-curve fit; they enter the load laws only")
                continue
            # Table 1 is a free fit; the shape factors of eq. (9) are held only in the laws
            curve_fits.append(fit_curve(quantity, getattr(data, _SLIP_OF[quantity])[g.rows],
                                        data.output(quantity)[g.rows], g.load_n, g.camber_rad,
                                        None, loss))
    laws = {}
    characteristics = {}
    for quantity in QUANTITIES:
        has_data = data.output(quantity) is not None and bool(curves(data, quantity))
        if not has_data:
            if fallback is None:
                raise TyreError(f"{data.source}: no pure-slip {_SYMBOL[quantity]} data "
                                f"({_COLUMN_OF[quantity]} with {'alpha = 0' if quantity == 'brake_force' else 'kappa = 0'}); "
                                f"measure it or name a tyre to take it from (missing_from, "
                                f"--missing-from)")
            characteristics[quantity] = getattr(fallback, quantity)
            notes.append(f"{_SYMBOL[quantity]}: no data; taken from {fallback.name}")
            continue
        law = fit_characteristic(data, quantity, [c for c in curve_fits if c.quantity == quantity],
                                 shape_factors.get(quantity), loss, refine_shifts=refine_shifts)
        laws[quantity] = law
        characteristics[quantity] = law.characteristic
    loads_max = float(data.fz_n.max())
    gamma_max = float(np.max(np.abs(data.gamma_rad)))
    if gamma_max < CAMBER_GAP_RAD:
        camber_max = Validity().camber_max_rad
        notes.append("no camber data: the camber laws (a9-a13) are 0, camber has no effect")
    else:
        camber_max = min(2.0 * gamma_max, max(gamma_max, 10.0 * DEG))
    combined = fallback.combined if fallback is not None else CombinedSlip()
    coefficients = None
    for load_max in (1.5 * loads_max, loads_max):
        candidate = MF87Coefficients(
            side_force=characteristics["side_force"],
            aligning_torque=characteristics["aligning_torque"],
            brake_force=characteristics["brake_force"], combined=combined,
            validity=Validity(load_min_n=0.0, load_max_n=load_max, camber_max_rad=camber_max),
            name=name, description=description or f"fitted by tyre.fit to {data.source}",
            source=source or f"tyre.fit (1987 Magic Formula, SAE 870421) of {data.source}")
        try:
            _coefficients.check(candidate, name)
        except TyreError as error:
            last_error = error
            continue
        coefficients = candidate
        if load_max < 1.5 * loads_max:
            notes.append(f"the laws break down beyond the measured loads ({last_error}); validity "
                         f"limited to {load_max / 1e3:.3g} kN")
        break
    if coefficients is None:
        raise TyreError(f"{data.source}: the fitted laws are not a valid tyre over the measured "
                        f"loads: {last_error}")
    fitted_combined = fit_combined(data, coefficients,
                                   {q: law.shifts for q, law in laws.items()}, loss)
    if fitted_combined is not None:
        coefficients = coefficients.replace(combined=fitted_combined.combined)
        _coefficients.check(coefficients, name)
    else:
        notes.append("no combined-slip data: the combined-slip parameters are "
                     + (f"those of {fallback.name}" if fallback is not None else "the defaults of "
                        "tyre.coefficients.CombinedSlip"))
    return TyreFit(coefficients=coefficients, curves=tuple(curve_fits), laws=laws,
                   combined=fitted_combined, notes=tuple(notes), data=data)


def _coefficients_of(value) -> MF87Coefficients:
    if isinstance(value, MF87Coefficients):
        return value
    coefficients = getattr(value, "coefficients", None)
    if isinstance(coefficients, MF87Coefficients):
        return coefficients
    import tyre
    loaded = tyre.load(value)
    if not isinstance(getattr(loaded, "coefficients", None), MF87Coefficients):
        raise TyreError(f"missing_from = {value!r} is not a 1987 (MF87) tyre")
    return loaded.coefficients


# =========================================================================== plots


# fixed legend corners (matplotlib's "best" is slow with many points): where the curves are not
_LEGEND_PLACE = {"side_force": "lower right", "aligning_torque": "lower left",
                 "brake_force": "lower left"}


def plot(result: TyreFit, path):
    """Measured points against the fitted curves, like the paper's Figs. 3-8 (and 19-20).

    Left column: each measured curve with its own fit (Table 1, Figs. 3-5). Right column: the
    shift-corrected data with the load and camber laws (Tables 2-3, Figs. 6-8). A last row shows
    combined slip (Figs. 19-20) when the data have it. Writes a PNG and returns its path.
    """
    import matplotlib
    from matplotlib.figure import Figure   # no pyplot: leaves the user's backend and state alone

    quantities = [q for q in QUANTITIES if any(c.quantity == q for c in result.curves)]
    has_combined = result.combined is not None
    rows = len(quantities) + has_combined
    fig = Figure(figsize=(13, 4.2 * rows))
    axes = fig.subplots(rows, 2, squeeze=False)
    loads = sorted({round(c.load_n, -1) for c in result.curves})
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    colour_of = {fz: colours[i % len(colours)] for i, fz in enumerate(loads)}
    styles = ["-", "--", ":", "-."]
    for row, quantity in enumerate(quantities):
        symbol, unit = _SYMBOL[quantity], _OUTPUT_UNIT[quantity]
        to_display = 100.0 if quantity == "brake_force" else 1.0 / DEG
        xlabel = ("slip ratio kappa [%] (< 0 braking)" if quantity == "brake_force"
                  else "slip angle alpha [deg]")
        fits = [c for c in result.curves if c.quantity == quantity]
        cambers = sorted({round(c.camber_rad / DEG, 1) for c in fits})
        ax = axes[row][0]
        for c in fits:
            colour = colour_of[round(c.load_n, -1)]
            style = styles[cambers.index(round(c.camber_rad / DEG, 1)) % len(styles)]
            label = f"{c.load_n / 1e3:.3g} kN, {c.camber_rad / DEG:+.3g} deg"
            ax.plot(c.slip * to_display, c.measured, "o", ms=2.5, color=colour, alpha=0.5)
            grid = np.linspace(c.slip.min(), c.slip.max(), 300)
            ax.plot(grid * to_display, c.evaluate(grid), style, color=colour,
                    label=f"{label}: RMS {100 * c.rms_share_of_peak:.1f} %")
        ax.set_title(f"{symbol}: per-curve fits, eq. (5) (Table 1)")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{symbol} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6.5, title="load, camber: RMS share of peak", title_fontsize=6.5,
                  loc=_LEGEND_PLACE[quantity], ncol=2 if len(fits) > 6 else 1,
                  handlelength=1.5, columnspacing=0.8)
        ax = axes[row][1]
        law = result.laws.get(quantity)
        if law is None:
            ax.set_visible(False)
            continue
        for i, q in enumerate(law.curves):
            m = law.curve_index == i
            colour = colour_of.get(round(q.load_n, -1), "k")
            style = styles[cambers.index(round(q.camber_rad / DEG, 1)) % len(styles)] \
                if round(q.camber_rad / DEG, 1) in cambers else "-"
            slip = law.slip[m]
            ax.plot(slip * to_display, law.corrected[m], "o", ms=2.5, color=colour, alpha=0.5)
            grid = np.linspace(slip.min(), slip.max(), 300)
            ax.plot(grid * to_display, law.evaluate(grid, q.load_n, q.camber_rad), style,
                    color=colour, label=f"{q.load_n / 1e3:.3g} kN, {q.camber_rad / DEG:+.3g} deg:"
                                        f" RMS {100 * q.rms_share_of_peak:.1f} %")
        ax.set_title(f"{symbol}: load and camber laws (Tables 2, 3), data corrected for the "
                     f"zero-camber shifts\nRMS {100 * law.rms_share_of_peak:.2f} % of the peak",
                     fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{symbol} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6.5, title="load, camber: RMS share of peak", title_fontsize=6.5,
                  loc=_LEGEND_PLACE[quantity], ncol=2 if len(fits) > 6 else 1,
                  handlelength=1.5, columnspacing=0.8)
    if has_combined:
        data = result.data
        rows_c = np.flatnonzero(_combined_rows(data))
        load_label = _clusters(data.fz_n[rows_c], LOAD_GAP_N)
        alpha_label = _clusters(data.alpha_rad[rows_c], SLIP_ANGLE_TOLERANCE_RAD * 5)
        ax_x, ax_y = axes[-1]
        from tyre.model import MF87Tyre
        model = MF87Tyre(result.coefficients)
        k = 0
        for label in sorted(set(zip(load_label, alpha_label))):
            m = rows_c[(load_label == label[0]) & (alpha_label == label[1])]
            m = m[np.argsort(data.kappa[m])]
            fz, alpha = float(data.fz_n[m].mean()), float(data.alpha_rad[m].mean())
            colour = colours[k % len(colours)]
            k += 1
            grid = np.linspace(data.kappa[m].min(), data.kappa[m].max(), 200)
            fx, fy, _ = model.forces_unchecked(grid, alpha, fz, 0.0)
            text = f"{fz / 1e3:.3g} kN, alpha {alpha / DEG:.3g} deg"
            ax_x.plot(data.kappa[m] * 100, data.fx_n[m], "o", ms=2.5, color=colour, alpha=0.5)
            ax_x.plot(grid * 100, fx, "-", color=colour, label=text)
            ax_y.plot(data.kappa[m] * 100, data.fy_n[m], "o", ms=2.5, color=colour, alpha=0.5)
            ax_y.plot(grid * 100, fy, "-", color=colour, label=text)
        c = result.combined
        for ax, symbol, share in ((ax_x, "Fx", c.rms_share_fx), (ax_y, "Fy", c.rms_share_fy)):
            ax.set_title(f"Combined slip (Figs. 19-20): {symbol} against slip ratio, RMS "
                         f"{100 * share:.2f} % of the peak", fontsize=10)
            ax.set_xlabel("slip ratio kappa [%] (< 0 braking)")
            ax.set_ylabel(f"{symbol} [N]")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, title="points: data (shifted as measured); lines: fitted model",
                      title_fontsize=7, loc="lower left" if symbol == "Fx" else "upper left")
    fig.suptitle(f"Magic Formula (1987) fit of {result.coefficients.name}: measured points and "
                 f"fitted curves", fontsize=12)
    # fixed margins: tight_layout would draw the figure twice (seconds on a loaded machine)
    fig.subplots_adjust(left=0.065, right=0.985, bottom=0.045 / rows * 3, top=1 - 0.07 / rows * 3,
                        wspace=0.17, hspace=0.42)
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path
