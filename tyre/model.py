"""The 1987 tyre behind the :class:`tyre.Tyre` interface: :class:`MF87Tyre` and its
friction-ellipse sibling :class:`EllipseTyre` (the same pure-slip curves, another combination law).

The equations are those of :mod:`tyre.mf87` (and :mod:`tyre.ellipse`); this module checks inputs,
picks the backend, and maps the interface (stiffnesses, peaks, variants, parameter vectors) onto
the coefficient set.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from tyre import backend as _backend
from tyre import coefficients as _coefficients
from tyre import derived as _derived
from tyre import ellipse as _ellipse
from tyre import mf87
from tyre import typifying as _typifying
from tyre.base import CHUNK_POINTS  # noqa: F401 (block size of large evaluations)
from tyre.base import Tyre, check_numeric, in_chunks, unsupported_quantities
from tyre.coefficients import COEFFICIENT_NAMES
from tyre.errors import TyreError
from tyre.registry import register
from tyre.typing import ArrayLike, Backend

# the coefficient fields of a 1987 set as one vector (MF87Tyre.parameter_names)
PARAMETER_NAMES = COEFFICIENT_NAMES + tuple(
    f"combined.{f.name}" for f in dataclasses.fields(_coefficients.CombinedSlip))


@register("MF87")
class MF87Tyre(Tyre):
    """The tyre of Bakker, Nyborg & Pacejka (1987): see :mod:`tyre.mf87` for the equations."""

    coefficients: _coefficients.MF87Coefficients

    file_suffixes = (".toml",)

    @classmethod
    def read(cls, path: str | Path) -> "MF87Tyre":
        """The tyre of a TOML coefficient file (:func:`tyre.coefficients.read`)."""
        return cls(_coefficients.read(path))

    def __init__(self, coefficients: _coefficients.MF87Coefficients):
        self.coefficients = coefficients
        self.name = coefficients.name
        v = coefficients.validity
        self.load_range_n = (v.load_min_n, v.load_max_n)
        self.camber_max_rad = v.camber_max_rad

    @property
    def validity(self) -> _coefficients.Validity:
        """Load range [N] and camber magnitude [rad] of the coefficient set."""
        return self.coefficients.validity

    def fx0(self, kappa: ArrayLike, fz: ArrayLike) -> ArrayLike:
        self._check(kappa=kappa, fz=fz)
        c = self.coefficients
        return in_chunks(lambda k, a, f, g: (mf87.fx0(c, k, f),), kappa, 0.0, fz, 0.0, None,
                         self._plain_coefficients)[0]

    def fy0(self, alpha: ArrayLike, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        c = self.coefficients
        return in_chunks(lambda k, a, f, g: (mf87.fy0(c, a, f, g),), 0.0, alpha, fz, gamma, None,
                         self._plain_coefficients)[0]

    def mz0(self, alpha: ArrayLike, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        c = self.coefficients
        return in_chunks(lambda k, a, f, g: (mf87.mz0(c, a, f, g),), 0.0, alpha, fz, gamma, None,
                         self._plain_coefficients)[0]

    def forces_unchecked(self, kappa: ArrayLike, alpha: ArrayLike, fz: ArrayLike,
                         gamma: ArrayLike = 0.0,
                         bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
        """:meth:`forces` without the input checks, for inner loops that validated their inputs.

        Large numpy inputs are evaluated in blocks of :data:`CHUNK_POINTS` points, so that the
        temporaries of the combined-slip equations stay in cache (the same equations, the same
        results); with a scalar load and camber the per-load laws are evaluated once.
        """
        c = self.coefficients
        if (bk is not None and bk is not _backend.NUMPY) or any(
                _backend.is_symbolic(v) for v in (kappa, alpha, fz, gamma)):
            return mf87.forces(c, kappa, alpha, fz, gamma, bk)
        if np.ndim(fz) == 0 and np.ndim(gamma) == 0 and self._plain_coefficients:
            laws = mf87.combined_laws(c, float(fz), float(gamma))
            return in_chunks(lambda k, a, f, g: mf87.forces(c, k, a, f, g, bk, laws),
                             kappa, alpha, fz, gamma, bk)
        return in_chunks(lambda k, a, f, g: mf87.forces(c, k, a, f, g, bk),
                         kappa, alpha, fz, gamma, bk, self._plain_coefficients)

    # ------------------------------------------------------------------ at a load

    def slip_ratio_for_force(self, fx_target: ArrayLike, fz: ArrayLike,  # type: ignore[override]
                             bk: Backend | None = None) -> ArrayLike:  # (no steps: closed form)
        """The closed-form inverse of Fx0 (:func:`tyre.mf87.slip_ratio_for_force`)."""
        return mf87.slip_ratio_for_force(self.coefficients, fx_target, fz,
                                         bk or self._select(fx_target, fz))

    def stiffnesses(self, fz: ArrayLike, bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
        """(|B C D| of Fx0, |B C D| of Fy0) of eqs. (7)-(8) (:func:`tyre.mf87.stiffnesses`)."""
        return mf87.stiffnesses(self.coefficients, fz, bk or self._select(fz))

    def relaxation_lengths(self, fz: ArrayLike,
                           bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
        """(C_kappa/C_cx, C_alpha/C_cy) [m]: :func:`tyre.mf87.relaxation_lengths` (the slip
        stiffnesses over the carcass stiffnesses of eq. 30; source in :mod:`tyre.mf87`)."""
        return mf87.relaxation_lengths(self.coefficients, fz, bk or self._select(fz))

    @property
    def _plain_coefficients(self) -> bool:
        """True when every coefficient is a plain number (not a batch of tyres, not symbolic)."""
        sample = mf87.backend_sample(self.coefficients)
        return isinstance(sample, float) and sample == 0.0

    def replace(self, **changes: Any) -> "MF87Tyre":
        """A copy with some fields of the coefficient set replaced."""
        return self._with_coefficients(self.coefficients.replace(**changes))

    def _with_coefficients(self, coefficients) -> "MF87Tyre":
        """The same kind of tyre (same combination law) on another coefficient set."""
        return MF87Tyre(coefficients)

    # ------------------------------------------------ hypothetical tyres and combination laws

    combination = "mf87"
    native_combination = "mf87"

    def variant_quantities(self) -> tuple[str, ...]:
        """:data:`tyre.typifying.VARIANT_QUANTITIES`: the typifying quantities, ``shape`` and
        ``curvature`` of the side force, and every coefficient (``side_force.a3``, ...)."""
        return _typifying.VARIANT_QUANTITIES

    def variant(self, name: str | None = None,
                load_sensitivity_reference_n: float = _typifying.LOAD_SENSITIVITY_REFERENCE_N,
                **factors: ArrayLike) -> "MF87Tyre":
        """A tyre whose typifying quantities are these factors times this one's, nothing else.

        t.variant(cornering_stiffness=1.2, peak=0.9): see :func:`tyre.typifying.variant` for
        the factors. Arrays (M,) of factors give a batch of M tyres in one Tyre, CasADi symbols
        a symbolic tyre; the combination law is kept.
        """
        unsupported_quantities(self, factors)
        return self._with_coefficients(_typifying.variant(
            self.coefficients, name, load_sensitivity_reference_n, **factors))

    # ------------------------------------------------------------------ parameters

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """``"side_force.C"``, ``"side_force.a1"`` ... ``"brake_force.a8"`` (the coefficients of
        the file, SI), then ``"combined.<field>"`` (:class:`tyre.coefficients.CombinedSlip`)."""
        return PARAMETER_NAMES

    def _parameter_values(self) -> list:
        c = self.coefficients
        return [getattr(getattr(c, part), field)
                for part, field in (name.split(".") for name in PARAMETER_NAMES)]

    def with_parameters(self, vector: ArrayLike) -> "MF87Tyre":
        """This tyre (same class, combination law, name, validity) with the coefficients of
        ``vector`` (numeric or CasADi SX/MX) in the order of :attr:`parameter_names`."""
        c = self.coefficients
        changes: dict[str, dict] = {}
        for name, value in zip(PARAMETER_NAMES, self._vector_entries(vector)):
            part, field = name.split(".")
            changes.setdefault(part, {})[field] = value
        return self._with_coefficients(c.replace(**{
            part: dataclasses.replace(getattr(c, part), **fields)
            for part, fields in changes.items()}))

    def typifying(self, nominal_load_n: float) -> dict[str, float]:
        """The typifying quantities at a nominal load: :func:`tyre.typifying.typifying`."""
        return _typifying.typifying(self.coefficients, nominal_load_n)

    def combination_laws(self) -> tuple[str, ...]:
        return ("native", "mf87", "ellipse")

    def with_combination(self, law: str, **options: float) -> "Tyre":
        """This tyre's pure-slip curves combined by ``law``: "mf87" or "native" (the paper's
        eqs. 14-30) or "ellipse" (the friction ellipse on the pure-slip curves, a sliding tyre's
        force along the slip velocity: :mod:`tyre.ellipse`; option ``smoothing``, the zero-slip
        rounding width in theoretical slip, 1e-3 for exact Hessians)."""
        if law == "ellipse":
            return EllipseTyre(self.coefficients, **options)
        return super().with_combination(law, **options)

    def _native(self) -> "MF87Tyre":
        return MF87Tyre(self.coefficients)

    # ------------------------------------------------------- derived quantities (tyre.derived)

    def _check_positive_load(self, fz):
        """Derived quantities need a wheel on the ground: fz from FZ_FLOOR_N to the load limit."""
        check_numeric("wheel load fz", fz, "N", mf87.FZ_FLOOR_N, self.load_range_n[1])

    def cornering_stiffness(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """B C D of Fy0 [N/rad] at load fz [N]."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.cornering_stiffness(self.coefficients, fz, gamma)

    def longitudinal_stiffness(self, fz: ArrayLike) -> ArrayLike:
        """B C D of Fx0 [N per unit slip ratio] at load fz [N]."""
        self._check_positive_load(fz)
        return _derived.longitudinal_stiffness(self.coefficients, fz)

    def aligning_stiffness(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """B C D of Mz0 [N m/rad], negative (Mz = -t Fy), at load fz [N]."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.aligning_stiffness(self.coefficients, fz, gamma)

    def peak_slip_angle(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Slip angle [rad] of the Fy0 peak."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.peak_slip_angle(self.coefficients, fz, gamma)

    def peak_slip_ratio(self, fz: ArrayLike) -> ArrayLike:
        """Braking slip ratio (< 0) of the Fx0 peak."""
        self._check_positive_load(fz)
        return _derived.peak_slip_ratio(self.coefficients, fz)

    def peak_side_force(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Largest Fy0 [N]."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.peak_side_force(self.coefficients, fz, gamma)

    def peak_longitudinal_force(self, fz: ArrayLike) -> ArrayLike:
        """Largest |Fx0| [N]."""
        self._check_positive_load(fz)
        return _derived.peak_longitudinal_force(self.coefficients, fz)

    def peak_aligning_torque(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Extreme Mz0 for alpha > 0 [N m] (negative)."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.peak_aligning_torque(self.coefficients, fz, gamma)

    def side_friction_coefficient(self, fz: ArrayLike) -> ArrayLike:
        """D/Fz of Fy0 [1]."""
        self._check_positive_load(fz)
        return _derived.side_friction_coefficient(self.coefficients, fz)

    def longitudinal_friction_coefficient(self, fz: ArrayLike) -> ArrayLike:
        """D/Fz of Fx0 [1]."""
        self._check_positive_load(fz)
        return _derived.longitudinal_friction_coefficient(self.coefficients, fz)

    def cornering_slope(self, alpha: ArrayLike, fz: ArrayLike,
                        gamma: ArrayLike = 0.0) -> ArrayLike:
        """dFy0/dalpha [N/rad] (Figs. 9-10)."""
        self._check(alpha=alpha, gamma=gamma)
        self._check_positive_load(fz)
        return _derived.cornering_slope(self.coefficients, alpha, fz, gamma)

    def pneumatic_trail(self, alpha: ArrayLike, fz: ArrayLike,
                        gamma: ArrayLike = 0.0) -> ArrayLike:
        """t = -Mz0/Fy0 [m], with its alpha -> 0 limit (Figs. 11-12)."""
        self._check(alpha=alpha, gamma=gamma)
        self._check_positive_load(fz)
        return _derived.pneumatic_trail(self.coefficients, alpha, fz, gamma)

    def normalized_basic_curves(self, sigma_star: ArrayLike,
                                fz: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
        """(Fx0(sigma*), Fy0(sigma*)) [N] (Fig. 15)."""
        self._check_positive_load(fz)
        check_numeric("normalized slip sigma*", sigma_star, "(1)", 0.0, math.inf)
        return _derived.normalized_basic_curves(self.coefficients, sigma_star, fz)

    def save(self, path: str | Path, units: dict[str, str] | None = None) -> Path:
        """Write the coefficient file (the paper's units unless ``units`` says otherwise)."""
        if not self._plain_coefficients:
            raise TyreError(f"{self.name}: a batch of tyres (array or symbolic coefficients) "
                            f"cannot be written to one coefficient file; save each tyre")
        return _coefficients.write(self.coefficients, path, units)


class EllipseTyre(MF87Tyre):
    """The same pure-slip curves as :class:`MF87Tyre`, combined by the friction ellipse.

    ``forces`` follows :func:`tyre.ellipse.forces` (its docstring gives the law and sources: the
    force on the ellipse of the pure-slip forces, pointing along the slip velocity when the
    tyre slides); the pure-slip methods, derived quantities, variants and relaxation lengths are
    those of the 1987 model.
    """

    combination = "ellipse"

    def __init__(self, coefficients: _coefficients.MF87Coefficients, smoothing: float = 0.0):
        super().__init__(coefficients)
        if not (isinstance(smoothing, (int, float)) and math.isfinite(smoothing)
                and smoothing >= 0.0):
            raise TyreError(f"ellipse smoothing = {smoothing!r}; expected a finite number >= 0")
        self.smoothing = float(smoothing)

    def _with_coefficients(self, coefficients) -> "EllipseTyre":
        return EllipseTyre(coefficients, self.smoothing)

    def forces_unchecked(self, kappa: ArrayLike, alpha: ArrayLike, fz: ArrayLike,
                         gamma: ArrayLike = 0.0,
                         bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
        c, smoothing = self.coefficients, self.smoothing
        if bk is not None and bk is not _backend.NUMPY:
            return _ellipse.forces(c, kappa, alpha, fz, gamma, smoothing, bk)
        return in_chunks(lambda k, a, f, g: _ellipse.forces(c, k, a, f, g, smoothing, bk),
                         kappa, alpha, fz, gamma, bk, self._plain_coefficients)
