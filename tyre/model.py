"""The ``Tyre`` interface and the 1987 tyre behind it.

A Tyre evaluates forces in SI on floats, numpy arrays (broadcasting) or CasADi expressions. Numeric
inputs are checked first (finite, in range) and a bad value raises :class:`tyre.TyreError`
naming it; symbolic inputs are passed straight to the equations.
"""

from __future__ import annotations

import importlib
import math

import numpy as np

from tyre import backend as _backend
from tyre import coefficients as _coefficients
from tyre import derived as _derived
from tyre import ellipse as _ellipse
from tyre import mf87
from tyre.errors import TyreError

_HALF_PI = 0.5 * math.pi + 1e-12


def _hypothetical():
    """The module tyre.hypothetical (the package rebinds the name tyre.hypothetical to its
    function of the same name, so the module is fetched by its full name)."""
    return importlib.import_module("tyre.hypothetical")


def _check_numeric(name: str, value, unit: str, low=-math.inf, high=math.inf):
    """Raise TyreError unless every element of a numeric input is finite and within [low, high]."""
    if _backend.is_symbolic(value):
        return
    if isinstance(value, (float, int)) and not isinstance(value, bool):
        ok = math.isfinite(value) and low <= value <= high
        if not ok:
            raise TyreError(f"{name} = {value!r} {unit}; expected a finite value in "
                            f"[{low:g}, {high:g}] {unit}")
        return
    array = np.asarray(value)
    if array.dtype.kind not in "fiu":
        raise TyreError(f"{name} has dtype {array.dtype}; expected numbers in {unit}")
    # two passes: min and max are finite exactly when every element is (NaN propagates)
    lo, hi = array.min(initial=math.inf), array.max(initial=-math.inf)
    if array.size and not (math.isfinite(lo) and math.isfinite(hi)):
        bad = array[~np.isfinite(array)].flat[0]
        raise TyreError(f"{name} contains {bad!r}; expected finite values in {unit}")
    if low > -math.inf or high < math.inf:
        if lo < low or hi > high:
            bad = lo if lo < low else hi
            raise TyreError(f"{name} = {bad!r} {unit} is out of range; expected values in "
                            f"[{low:g}, {high:g}] {unit}")


# block size of large numpy evaluations: temporaries of 125 KiB, which stay in cache and below
# glibc's 128 KiB threshold for serving an allocation by mmap (fresh pages on every allocation)
CHUNK_POINTS = 16000


def _in_chunks(function, kappa, alpha, fz, gamma, bk, allowed=True):
    """function(kappa, alpha, fz, gamma) -> tuple of arrays, evaluated block by block.

    Only for numeric inputs with more than 2 CHUNK_POINTS points after broadcasting and plain
    coefficients (``allowed``); anything else (floats, CasADi, batches of tyres) is passed through
    whole. Every equation is elementwise, so blocks give the same numbers as one call.
    """
    inputs = (kappa, alpha, fz, gamma)
    if not allowed or any(_backend.is_symbolic(v) for v in inputs):
        return function(*inputs)
    shapes = [np.shape(v) for v in inputs]
    shape = np.broadcast_shapes(*shapes)
    size = math.prod(shape)
    if size <= 2 * CHUNK_POINTS:
        return function(*inputs)
    flat = [float(v) if np.ndim(v) == 0 else
            np.broadcast_to(np.asarray(v, dtype=float), shape).reshape(-1) for v in inputs]
    out = None
    for start in range(0, size, CHUNK_POINTS):
        block = slice(start, start + CHUNK_POINTS)
        results = function(*(v if isinstance(v, float) else v[block] for v in flat))
        if out is None:
            out = [np.empty(size) for _ in results]
        for target, value in zip(out, results):
            target[block] = value
    return tuple(o.reshape(shape) for o in out)


class Tyre:
    """What every tyre model offers: pure and combined slip forces in SI, tyre axes (ISO-W).

    ``fx0(kappa, fz)``, ``fy0(alpha, fz, gamma)``, ``mz0(alpha, fz, gamma)`` and
    ``forces(kappa, alpha, fz, gamma) -> (fx, fy, mz)``; kappa is the slip ratio (-1 at lock),
    alpha the slip angle [rad], fz the wheel load [N], gamma the camber [rad].
    """

    name: str = "tyre"
    load_range_n: tuple[float, float] = (0.0, math.inf)
    camber_max_rad: float = math.inf

    def _check(self, kappa=None, alpha=None, fz=None, gamma=None):
        if kappa is not None:
            _check_numeric("slip ratio kappa", kappa, "(1)", -1.0, math.inf)
        if alpha is not None:
            _check_numeric("slip angle alpha", alpha, "rad", -_HALF_PI, _HALF_PI)
        if fz is not None:
            _check_numeric("wheel load fz", fz, "N", -math.inf, self.load_range_n[1])
        if gamma is not None:
            _check_numeric("camber gamma", gamma, "rad", -self.camber_max_rad,
                           self.camber_max_rad)

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r}>"


class MF87Tyre(Tyre):
    """The tyre of Bakker, Nyborg & Pacejka (1987): see :mod:`tyre.mf87` for the equations."""

    def __init__(self, coefficients: _coefficients.MF87Coefficients):
        self.coefficients = coefficients
        self.name = coefficients.name
        v = coefficients.validity
        self.load_range_n = (v.load_min_n, v.load_max_n)
        self.camber_max_rad = v.camber_max_rad

    def fx0(self, kappa, fz):
        self._check(kappa=kappa, fz=fz)
        c = self.coefficients
        return _in_chunks(lambda k, a, f, g: (mf87.fx0(c, k, f),), kappa, 0.0, fz, 0.0, None,
                          self._plain_coefficients)[0]

    def fy0(self, alpha, fz, gamma=0.0):
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        c = self.coefficients
        return _in_chunks(lambda k, a, f, g: (mf87.fy0(c, a, f, g),), 0.0, alpha, fz, gamma, None,
                          self._plain_coefficients)[0]

    def mz0(self, alpha, fz, gamma=0.0):
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        c = self.coefficients
        return _in_chunks(lambda k, a, f, g: (mf87.mz0(c, a, f, g),), 0.0, alpha, fz, gamma, None,
                          self._plain_coefficients)[0]

    def forces(self, kappa, alpha, fz, gamma=0.0):
        self._check(kappa=kappa, alpha=alpha, fz=fz, gamma=gamma)
        return self.forces_unchecked(kappa, alpha, fz, gamma)

    def forces_unchecked(self, kappa, alpha, fz, gamma=0.0, bk=None):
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
            return _in_chunks(lambda k, a, f, g: mf87.forces(c, k, a, f, g, bk, laws),
                              kappa, alpha, fz, gamma, bk)
        return _in_chunks(lambda k, a, f, g: mf87.forces(c, k, a, f, g, bk),
                          kappa, alpha, fz, gamma, bk, self._plain_coefficients)

    @property
    def _plain_coefficients(self) -> bool:
        """True when every coefficient is a plain number (not a batch of tyres, not symbolic)."""
        sample = mf87.backend_sample(self.coefficients)
        return isinstance(sample, float) and sample == 0.0

    def replace(self, **changes) -> "MF87Tyre":
        """A copy with some fields of the coefficient set replaced."""
        return self._with_coefficients(self.coefficients.replace(**changes))

    def _with_coefficients(self, coefficients) -> "MF87Tyre":
        """The same kind of tyre (same combination law) on another coefficient set."""
        return MF87Tyre(coefficients)

    # ------------------------------------------------ hypothetical tyres and combination laws

    combination = "mf87"

    def variant(self, name=None, **factors) -> "MF87Tyre":
        """A tyre whose typifying quantities are these factors times this one's, nothing else.

        t.variant(cornering_stiffness=1.2, peak=0.9): see :func:`tyre.hypothetical.variant` for
        the factors. Arrays (M,) of factors give a batch of M tyres in one Tyre.
        """
        return self._with_coefficients(_hypothetical().variant(self.coefficients, name, **factors))

    def typifying(self, nominal_load_n):
        """The typifying quantities at a nominal load: :func:`tyre.hypothetical.typifying`."""
        return _hypothetical().typifying(self.coefficients, nominal_load_n)

    def with_combination(self, law: str, **options) -> "MF87Tyre":
        """This tyre's pure-slip curves combined by ``law``: "mf87" (the paper's eqs. 14-30) or
        "ellipse" (a plain friction ellipse, :mod:`tyre.ellipse`; option ``smoothing``)."""
        if law == "mf87":
            if options:
                raise TyreError(f"combination 'mf87' takes no options; got {sorted(options)}")
            return MF87Tyre(self.coefficients)
        if law == "ellipse":
            return EllipseTyre(self.coefficients, **options)
        raise TyreError(f"unknown combination law {law!r}; expected 'mf87' or 'ellipse'")

    # ------------------------------------------------------- derived quantities (tyre.derived)

    def _check_positive_load(self, fz):
        """Derived quantities need a wheel on the ground: fz from FZ_FLOOR_N to the load limit."""
        _check_numeric("wheel load fz", fz, "N", mf87.FZ_FLOOR_N, self.load_range_n[1])

    def cornering_stiffness(self, fz, gamma=0.0):
        """B C D of Fy0 [N/rad] at load fz [N]."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.cornering_stiffness(self.coefficients, fz, gamma)

    def longitudinal_stiffness(self, fz):
        """B C D of Fx0 [N per unit slip ratio] at load fz [N]."""
        self._check_positive_load(fz)
        return _derived.longitudinal_stiffness(self.coefficients, fz)

    def aligning_stiffness(self, fz, gamma=0.0):
        """B C D of Mz0 [N m/rad], negative (Mz = -t Fy), at load fz [N]."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.aligning_stiffness(self.coefficients, fz, gamma)

    def peak_slip_angle(self, fz, gamma=0.0):
        """Slip angle [rad] of the Fy0 peak."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.peak_slip_angle(self.coefficients, fz, gamma)

    def peak_slip_ratio(self, fz):
        """Braking slip ratio (< 0) of the Fx0 peak."""
        self._check_positive_load(fz)
        return _derived.peak_slip_ratio(self.coefficients, fz)

    def peak_side_force(self, fz, gamma=0.0):
        """Largest Fy0 [N]."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.peak_side_force(self.coefficients, fz, gamma)

    def peak_longitudinal_force(self, fz):
        """Largest |Fx0| [N]."""
        self._check_positive_load(fz)
        return _derived.peak_longitudinal_force(self.coefficients, fz)

    def peak_aligning_torque(self, fz, gamma=0.0):
        """Extreme Mz0 for alpha > 0 [N m] (negative)."""
        self._check(gamma=gamma)
        self._check_positive_load(fz)
        return _derived.peak_aligning_torque(self.coefficients, fz, gamma)

    def side_friction_coefficient(self, fz):
        """D/Fz of Fy0 [1]."""
        self._check_positive_load(fz)
        return _derived.side_friction_coefficient(self.coefficients, fz)

    def longitudinal_friction_coefficient(self, fz):
        """D/Fz of Fx0 [1]."""
        self._check_positive_load(fz)
        return _derived.longitudinal_friction_coefficient(self.coefficients, fz)

    def cornering_slope(self, alpha, fz, gamma=0.0):
        """dFy0/dalpha [N/rad] (Figs. 9-10)."""
        self._check(alpha=alpha, gamma=gamma)
        self._check_positive_load(fz)
        return _derived.cornering_slope(self.coefficients, alpha, fz, gamma)

    def pneumatic_trail(self, alpha, fz, gamma=0.0):
        """t = -Mz0/Fy0 [m], with its alpha -> 0 limit (Figs. 11-12)."""
        self._check(alpha=alpha, gamma=gamma)
        self._check_positive_load(fz)
        return _derived.pneumatic_trail(self.coefficients, alpha, fz, gamma)

    def normalized_basic_curves(self, sigma_star, fz):
        """(Fx0(sigma*), Fy0(sigma*)) [N] (Fig. 15)."""
        self._check_positive_load(fz)
        _check_numeric("normalized slip sigma*", sigma_star, "(1)", 0.0, math.inf)
        return _derived.normalized_basic_curves(self.coefficients, sigma_star, fz)

    def save(self, path, units=None):
        """Write the coefficient file (the paper's units unless ``units`` says otherwise)."""
        if not self._plain_coefficients:
            raise TyreError(f"{self.name}: a batch of tyres (array or symbolic coefficients) "
                            f"cannot be written to one coefficient file; save each tyre")
        return _coefficients.write(self.coefficients, path, units)


class EllipseTyre(MF87Tyre):
    """The same pure-slip curves as :class:`MF87Tyre`, combined by a plain friction ellipse.

    ``forces`` follows :func:`tyre.ellipse.forces` (its docstring gives the law and source); the
    pure-slip methods, derived quantities and variants are those of the 1987 model.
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

    def forces(self, kappa, alpha, fz, gamma=0.0):
        self._check(kappa=kappa, alpha=alpha, fz=fz, gamma=gamma)
        return self.forces_unchecked(kappa, alpha, fz, gamma)

    def forces_unchecked(self, kappa, alpha, fz, gamma=0.0, bk=None):
        c, smoothing = self.coefficients, self.smoothing
        if bk is not None and bk is not _backend.NUMPY:
            return _ellipse.forces(c, kappa, alpha, fz, gamma, smoothing, bk)
        return _in_chunks(lambda k, a, f, g: _ellipse.forces(c, k, a, f, g, smoothing, bk),
                          kappa, alpha, fz, gamma, bk, self._plain_coefficients)
