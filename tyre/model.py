"""The ``Tyre`` interface and the 1987 tyre behind it.

A Tyre evaluates forces in SI on floats, numpy arrays (broadcasting) or CasADi expressions. Numeric
inputs are checked first (finite, in range) and a bad value raises :class:`tyre.TyreError`
naming it; symbolic inputs are passed straight to the equations.
"""

from __future__ import annotations

import math

import numpy as np

from tyre import backend as _backend
from tyre import coefficients as _coefficients
from tyre import mf87
from tyre.errors import TyreError

_HALF_PI = 0.5 * math.pi + 1e-12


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
    finite = np.isfinite(array)
    if not finite.all():
        bad = array[~finite].flat[0]
        raise TyreError(f"{name} contains {bad!r}; expected finite values in {unit}")
    if low > -math.inf or high < math.inf:
        lo, hi = array.min(initial=math.inf), array.max(initial=-math.inf)
        if lo < low or hi > high:
            bad = lo if lo < low else hi
            raise TyreError(f"{name} = {bad!r} {unit} is out of range; expected values in "
                            f"[{low:g}, {high:g}] {unit}")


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
        return mf87.fx0(self.coefficients, kappa, fz)

    def fy0(self, alpha, fz, gamma=0.0):
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        return mf87.fy0(self.coefficients, alpha, fz, gamma)

    def mz0(self, alpha, fz, gamma=0.0):
        self._check(alpha=alpha, fz=fz, gamma=gamma)
        return mf87.mz0(self.coefficients, alpha, fz, gamma)

    def forces(self, kappa, alpha, fz, gamma=0.0):
        self._check(kappa=kappa, alpha=alpha, fz=fz, gamma=gamma)
        return mf87.forces(self.coefficients, kappa, alpha, fz, gamma)

    def forces_unchecked(self, kappa, alpha, fz, gamma=0.0, bk=None):
        """:meth:`forces` without the input checks, for inner loops that validated their inputs."""
        return mf87.forces(self.coefficients, kappa, alpha, fz, gamma, bk)

    def replace(self, **changes) -> "MF87Tyre":
        """A copy with some fields of the coefficient set replaced."""
        return MF87Tyre(self.coefficients.replace(**changes))

    def save(self, path, units=None):
        """Write the coefficient file (the paper's units unless ``units`` says otherwise)."""
        return _coefficients.write(self.coefficients, path, units)
