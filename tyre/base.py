"""The ``Tyre`` interface: what every tyre model offers, and the little they share.

Every tyre model of the package (:class:`tyre.MF87Tyre`, :class:`tyre.EllipseTyre`,
:class:`tyre.MF6Tyre`) is a subclass of :class:`Tyre` found through :mod:`tyre.registry`; the
vehicle models, scenarios, sweeps, sensitivities and optimal control use only the methods declared
here, never a coefficient or the kind of tyre. To add a tyre model: subclass :class:`Tyre`,
implement the abstract methods (the equations on a backend of :mod:`tyre.backend`), register the
class under its data file's template key (``@tyre.registry.register("NAME")`` with a ``read``
classmethod) and run tests/tyre/test_contract.py, which checks the invariants on every registered
class.

Numeric inputs of the checked methods are checked first (finite, in range) and a bad value raises
:class:`tyre.TyreError` naming it; symbolic inputs are passed straight to the equations.
"""

from __future__ import annotations

import abc
import math
from typing import Any

import numpy as np

from tyre import backend as _backend
from tyre.errors import TyreError
from tyre.typing import ArrayLike, Backend

_HALF_PI = 0.5 * math.pi + 1e-12

# the three pure-slip characteristics of every Magic Formula tyre, in the paper's order: THE list
CHARACTERISTICS = ("side_force", "aligning_torque", "brake_force")


def check_numeric(name: str, value, unit: str, low=-math.inf, high=math.inf):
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


SIDES = ("left", "right")   # the sides of a vehicle a tyre is mounted on (Tyre.mounted_on)


def check_side(side) -> str:
    """"left" or "right" (any case), else TyreError naming the value."""
    text = side.strip().lower() if isinstance(side, str) else None
    if text not in SIDES:
        raise TyreError(f"tyre side = {side!r}; expected 'left' or 'right'")
    return text


def check_factor(key, value):
    """A variant factor as a float or a 1-D array (a batch of tyres), or TyreError unless every
    entry is finite and > 0. CasADi symbols pass through (exact sensitivities)."""
    if _backend.is_symbolic(value):
        return value
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if not (math.isfinite(value) and value > 0):
            raise TyreError(f"variant: {key} = {value!r}; expected a finite factor > 0")
        return float(value)
    array = np.asarray(value, dtype=float)
    if array.ndim > 1:
        raise TyreError(f"variant: {key} has shape {array.shape}; expected a number or a 1-D "
                        f"array (a batch of tyres)")
    if not (np.all(np.isfinite(array)) and np.all(array > 0)):
        raise TyreError(f"variant: {key} = {value!r}; expected finite factors > 0")
    return array if array.ndim == 1 else float(array)


def unsupported_quantities(tyre, factors, hint: str = "") -> None:
    """TyreError naming the factors this tyre's variant() does not support, listing those it does."""
    supported = tyre.variant_quantities()
    unknown = [key for key in factors if key not in supported]
    if unknown:
        raise TyreError(f"variant: unknown factor {', '.join(repr(k) for k in unknown)} for "
                        f"{tyre.name} ({type(tyre).__name__}); expected one of "
                        f"{list(supported)}{hint}")


def factor_label(factors: dict) -> str:
    """``"peak x0.9, cornering_stiffness x[1.1, 1.2]"`` for a variant's name (1 left out)."""
    parts = []
    for key, value in factors.items():
        if _backend.is_symbolic(value):
            parts.append(f"{key} x{value}")
        elif not (np.ndim(value) == 0 and value == 1.0):
            parts.append(f"{key} x{np.round(value, 4).tolist()}")
    return ", ".join(parts)


# block size of large numpy evaluations: temporaries of 125 KiB, which stay in cache and below
# glibc's 128 KiB threshold for serving an allocation by mmap (fresh pages on every allocation)
CHUNK_POINTS = 16000


def in_chunks(function, kappa, alpha, fz, gamma, bk, allowed=True):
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


def _leaf_values(item):
    """The non-string field values of a (nested) dataclass of coefficients, depth first."""
    stack = [item]
    while stack:
        current = stack.pop()
        for name in getattr(current, "__dataclass_fields__", {}):
            value = getattr(current, name)
            if hasattr(value, "__dataclass_fields__"):
                stack.append(value)
            elif not isinstance(value, str):
                yield value


# the generic slip inversion (Tyre.slip_ratio_for_force)
KAPPA_SEARCH_DRIVE = 1.0     # kappa is searched in [-0.95, 1.0]
KAPPA_SEARCH_BRAKE = 0.95
SLIP_STEP_FOR_SLOPE = 1e-6   # forward-difference step of the slope dFx/dkappa
SLIP_INVERSION_STEPS = 12    # safeguarded Newton steps (each: two tyre evaluations)


class Tyre(abc.ABC):
    """What every tyre model offers: pure and combined slip forces in SI, tyre axes (ISO-W).

    Forces: ``fx0(kappa, fz)``, ``fy0(alpha, fz, gamma)``, ``mz0(alpha, fz, gamma)`` and
    ``forces(kappa, alpha, fz, gamma) -> (fx, fy, mz)``, checked; ``forces_unchecked`` is the
    same without the input checks (inner loops), on a given backend. kappa is the slip ratio (-1
    at lock, < 0 braking), alpha the slip angle [rad] (> 0 gives Fy > 0), fz the wheel load [N],
    gamma the camber [rad] (the paper's signs: DESIGN.md). Inputs broadcast like numpy; CasADi
    SX/MX inputs give expressions.

    At a load: ``stiffnesses(fz)`` (C_kappa [N], C_alpha [N/rad]), ``relaxation_lengths(fz)``
    (sigma_kappa [m], sigma_alpha [m]), ``cornering_stiffness``,
    ``longitudinal_stiffness``, ``peak_side_force``, ``peak_longitudinal_force``,
    ``slip_ratio_for_force(fx, fz)``. Where it may be evaluated: ``load_range_n``,
    ``camber_max_rad`` (and the model's own ``validity`` object). Backends: ``backend()``,
    ``is_batch``, ``batch_size``. Hypothetical tyres: ``variant(**factors)`` on the quantities
    of ``variant_quantities()``; ``with_combination(law)`` on ``combination_laws()``;
    ``without_offsets()`` (the mirror-symmetric tyre). Mounting: ``side`` (the side of the car
    the coefficients were measured for, or None), ``mounted_on(side)`` (the tyre as mounted on
    "left" or "right": mirrored when measured on the other side), ``mirrored``. Size, where the
    file gives it: ``unloaded_radius_m``, ``effective_rolling_radius(fz)`` (None otherwise), and
    ``source``, the file it was read from. Coefficients as numbers:
    ``parameter_names``, ``parameter_vector()``, ``with_parameters(vector)`` (numeric or CasADi
    symbols). ``template`` is the registry key of the data file it was read from.
    """

    name: str = "tyre"
    template: str = ""                              # the registry key (tyre.registry)
    load_range_n: tuple[float, float] = (0.0, math.inf)
    camber_max_rad: float = math.inf
    coefficients: Any = None                        # the model's typed coefficient set
    side: str | None = None     # "left"/"right": the car's side the coefficients stand for
    mirrored: bool = False      # True: mounted on the other side than measured (mounted_on)
    unloaded_radius_m: float | None = None          # the free radius, where the data gives one
    source: str = ""                                # the data file it was read from, if any

    # ------------------------------------------------------------------ forces

    @abc.abstractmethod
    def fx0(self, kappa: ArrayLike, fz: ArrayLike) -> ArrayLike:
        """Pure-slip longitudinal force [N] at slip ratio kappa, load fz [N], zero camber."""

    @abc.abstractmethod
    def fy0(self, alpha: ArrayLike, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Pure-slip side force [N] at slip angle alpha [rad], load fz [N], camber gamma [rad]."""

    @abc.abstractmethod
    def mz0(self, alpha: ArrayLike, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Pure-slip aligning torque [N m] at slip angle alpha [rad], load fz [N], camber [rad]."""

    def forces(self, kappa: ArrayLike, alpha: ArrayLike, fz: ArrayLike,
               gamma: ArrayLike = 0.0) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
        """Combined slip: (Fx [N], Fy [N], Mz [N m]); equals pure slip when one slip is 0 (at
        zero camber; the model's docstring says what holds with camber)."""
        self._check(kappa=kappa, alpha=alpha, fz=fz, gamma=gamma)
        return self.forces_unchecked(kappa, alpha, fz, gamma)

    @abc.abstractmethod
    def forces_unchecked(self, kappa: ArrayLike, alpha: ArrayLike, fz: ArrayLike,
                         gamma: ArrayLike = 0.0,
                         bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
        """:meth:`forces` without the input checks, for inner loops that validated their inputs;
        ``bk`` a namespace of :mod:`tyre.backend` (None: chosen from the inputs and
        coefficients)."""

    # ------------------------------------------------------------------ backends

    def backend(self) -> Backend:
        """The backend for numeric inputs: CASADI if a coefficient is symbolic, NUMPY if the
        coefficients are arrays (a batch of tyres), MATH otherwise."""
        return self._coefficient_kind()[0]

    @property
    def is_batch(self) -> bool:
        """True when coefficients hold numpy arrays (M,): one Tyre standing for M tyres."""
        return self.batch_size is not None

    @property
    def batch_size(self) -> int | None:
        """M of a batch of tyres (the largest array size among the coefficients), else None."""
        return self._coefficient_kind()[1]

    def _coefficient_kind(self):
        """(backend, batch size) of the coefficients, remembered for the (immutable) set."""
        cached = self.__dict__.get("_kind_of")
        if cached is not None and cached[0] is self.coefficients:
            return cached[1]
        values = list(_leaf_values(self.coefficients))
        sizes = [v.size for v in values if isinstance(v, np.ndarray)]
        if any(_backend.is_symbolic(v) for v in values):
            chosen = _backend.CASADI
        else:
            chosen = _backend.NUMPY if sizes else _backend.MATH
        kind = (chosen, max(sizes) if sizes else None)
        self.__dict__["_kind_of"] = (self.coefficients, kind)
        return kind

    def _select(self, *values):
        """The backend for these inputs together with this tyre's coefficients."""
        own = self.backend()
        if own is _backend.CASADI:
            return own
        chosen = _backend.select(*values)
        return _backend.NUMPY if own is _backend.NUMPY and chosen is _backend.MATH else chosen

    # ------------------------------------------------------------------ mounting and size

    def mounted_on(self, side: str) -> "Tyre":
        """The tyre as mounted on the ``side`` ("left" or "right") of a vehicle. A tyre without
        a measured side (:attr:`side` None, as every 1987 coefficient set) is the same on both
        sides and returns itself; a .tir tyre measured on the other side is mirrored
        (:class:`tyre.MF6Tyre`)."""
        check_side(side)
        return self

    def effective_rolling_radius(self, fz: ArrayLike) -> ArrayLike | None:
        """The effective rolling radius [m] at load fz [N] rolling freely, or None when the
        tyre's data give no radius (the 1987 tables)."""
        return None

    # ------------------------------------------------------------------ at a load

    def slip_ratio_for_force(self, fx_target: ArrayLike, fz: ArrayLike, bk: Backend | None = None,
                             steps: int = SLIP_INVERSION_STEPS) -> ArrayLike:
        """The slip ratio kappa [1] at which the tyre's pure longitudinal force (its combined
        model at zero slip angle and camber, through ``forces_unchecked``) is fx_target [N] at
        load fz [N], on the rising branch. Backend-generic (floats, arrays, CasADi).

        This default reads no coefficient: a fixed number of safeguarded Newton steps
        (Newton-Raphson kept inside a bisection bracket, as in Press et al., Numerical Recipes,
        3rd ed., 2007, sec. 9.4 ``rtsafe``), written without value branches (bk.where). With
        s = sign(fx_target - Fx(0)) the search runs along z = s kappa in [0, z_max] (z_max = 1.0
        driving, 0.95 braking) on F(z) = s (Fx(s z) - fx_target); the slope is a forward
        difference (step 1e-6) of the tyre's own curve. A point with F < 0 on the rising branch
        (slope > 0) moves the near end of the bracket, any other the far end; a Newton step
        leaving the bracket is replaced by bisection. The iteration therefore converges to the
        smallest slip giving the force on the rising branch, and a command beyond the tyre's
        peak ends at the peak's slip (bisection there: within z_max 2^-steps). A lifted wheel
        (no force at any slip) gets 0. Models with a closed form override it.

        Floats and numpy arrays first take a shorter way to the same answer: the same steps
        from the linear-stiffness start z = |fx_target - Fx(0)| / C_kappa (below the root on
        the rising branch: the curve lies under its tangent at zero slip), stopped once every
        entry's Newton step is below 1e-8; an entry not settled within ``steps`` (a command
        beyond the peak, where the answer is the bisection's) is solved again the way above.
        Then one Newton step more on the last slope. Typically 3-5 steps instead of 12 (the
        same root to rounding: tests/tyre/test_tyre_contract.py, benchmarks/bench_tir.py).
        """
        bk = bk or self._select(fx_target, fz)
        if bk is not _backend.CASADI:
            return self._slip_ratio_fast(fx_target, fz, bk, steps)
        return self._slip_ratio_newton(fx_target, fz, bk, steps)

    def _slip_ratio_fast(self, fx_target, fz, bk, steps):
        """slip_ratio_for_force on floats or arrays: the linear-stiffness start (docstring)."""
        f = self.forces_unchecked
        scalar = bk is _backend.MATH
        if not scalar:
            fx_target, fz = np.broadcast_arrays(np.asarray(fx_target, dtype=float),
                                                np.asarray(fz, dtype=float))
            if fx_target.ndim == 0 and not self.is_batch:
                fx_target, fz = float(fx_target), float(fz)
        zero = 0.0 * fx_target + 0.0 * fz

        def force(kappa):
            return f(kappa, zero, fz, zero, bk)[0]

        f0 = force(zero)
        driving = fx_target >= f0
        s = bk.where(driving, 1.0, -1.0)
        hi = bk.where(driving, KAPPA_SEARCH_DRIVE, KAPPA_SEARCH_BRAKE) + zero
        stiffness = self.stiffnesses(fz, bk)[0]
        done = 0.0 * zero
        subsets = not scalar and not self.is_batch and np.ndim(zero) > 0
        with np.errstate(all="ignore"):
            z = bk.fmin(bk.fmax(bk.abs(fx_target - f0)
                                / bk.where(stiffness > 0.0, stiffness, 1.0), 0.0), hi)
            z = bk.where(stiffness > 0.0, z, zero)
            lo = zero
            h = SLIP_STEP_FOR_SLOPE
            settled = False
            for _ in range(steps):
                value = s * (force(s * z) - fx_target)
                slope = (s * (force(s * (z + h)) - fx_target) - value) / h
                rising = slope > 0.0
                near = bk.where(value < 0.0, bk.where(rising, 1.0, 0.0), 0.0)
                lo = bk.where(near > 0.5, z, lo)
                hi = bk.where(near > 0.5, hi, z)
                mid = 0.5 * (lo + hi)
                newton = z - value / bk.where(rising, slope, 1.0)
                inside = bk.where(newton >= lo, bk.where(newton <= hi, 1.0, 0.0), 0.0)
                step_ok = bk.where(rising, bk.where(inside > 0.5, 1.0, 0.0), 0.0)
                z_next = bk.where(step_ok > 0.5, newton, mid)
                # settled: a Newton step below 1e-8 leaves z_next within ~1e-13 of the root
                # (quadratic convergence; the forward-difference slope adds ~1e-5 of the step)
                done = bk.where(step_ok > 0.5, bk.where(bk.abs(z_next - z) <= 1e-8, 1.0, 0.0),
                                0.0)
                z = z_next
                if scalar:
                    if done > 0.5:
                        settled = True
                        break
                    continue
                settled_share = float(np.mean(np.asarray(done) > 0.5))
                if settled_share == 1.0:
                    settled = True
                    break
                if subsets and settled_share >= 0.9:    # the rest again from zero slip
                    break
            # one more Newton step on the last slope (one evaluation): from within ~1e-13 of
            # the root to rounding, as the fixed steps end
            value = s * (force(s * z) - fx_target)
            z = z - bk.where(done > 0.5, bk.where(rising, value / bk.where(rising, slope, 1.0),
                                                  0.0), 0.0)
        if settled:
            return s * z
        if scalar:                                   # beyond the peak: the bisection's answer
            return self._slip_ratio_newton(fx_target, fz, bk, steps)
        kappa = np.asarray(s * z, dtype=float).copy()
        redo = ~(np.asarray(done) > 0.5)
        if kappa.ndim == 0 or self.is_batch:        # coefficients per entry: no subsets
            return np.where(redo, self._slip_ratio_newton(fx_target, fz, bk, steps), kappa)
        kappa[redo] = self._slip_ratio_newton(fx_target[redo], fz[redo], bk, steps)
        return kappa

    def _slip_ratio_newton(self, fx_target, fz, bk, steps):
        """slip_ratio_for_force from zero slip, a fixed number of steps (any backend)."""
        f = self.forces_unchecked
        zero = 0.0 * fx_target + 0.0 * fz

        def force(kappa):
            return f(kappa, zero, fz, zero, bk)[0]

        f0 = force(zero)
        s = bk.where(fx_target >= f0, 1.0, -1.0)
        lo = zero
        hi = bk.where(fx_target >= f0, KAPPA_SEARCH_DRIVE, KAPPA_SEARCH_BRAKE) + zero
        z = zero
        h = SLIP_STEP_FOR_SLOPE
        value = s * (f0 - fx_target)
        for step in range(steps):
            if step > 0:
                value = s * (force(s * z) - fx_target)
            slope = (s * (force(s * (z + h)) - fx_target) - value) / h
            rising = slope > 0.0
            near = bk.where(value < 0.0, bk.where(rising, 1.0, 0.0), 0.0)   # z below the answer
            lo = bk.where(near > 0.5, z, lo)
            hi = bk.where(near > 0.5, hi, z)
            mid = 0.5 * (lo + hi)
            newton = z - value / bk.where(rising, slope, 1.0)
            inside = bk.where(newton >= lo, bk.where(newton <= hi, 1.0, 0.0), 0.0)
            z = bk.where(rising, bk.where(inside > 0.5, newton, mid), mid)
        return s * z

    @abc.abstractmethod
    def stiffnesses(self, fz: ArrayLike, bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
        """(C_kappa [N per unit slip ratio], C_alpha [N/rad]) at load fz [N], zero slip and
        camber, both >= 0; unchecked and backend-generic (for model jacobians)."""

    @abc.abstractmethod
    def relaxation_lengths(self, fz: ArrayLike,
                           bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
        """(sigma_kappa [m], sigma_alpha [m]): the longitudinal and lateral relaxation lengths at
        load fz [N], zero slip and camber -- the distances the tyre rolls while its slip forces
        follow a step in slip to 1 - 1/e (first-order, the transient tyre of
        :mod:`vehicle.relaxation`). Positive for a loaded wheel, tending to 0 as it lifts;
        unchecked and backend-generic. The model's docstring gives its law and source."""

    @abc.abstractmethod
    def cornering_stiffness(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """dFy/dalpha [N/rad] at zero slip (the shifted origin with camber), load fz [N]."""

    @abc.abstractmethod
    def longitudinal_stiffness(self, fz: ArrayLike) -> ArrayLike:
        """dFx/dkappa [N per unit slip ratio] at zero slip, load fz [N]."""

    @abc.abstractmethod
    def peak_side_force(self, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
        """Largest pure-slip side force Fy0 [N] at load fz [N]."""

    @abc.abstractmethod
    def peak_longitudinal_force(self, fz: ArrayLike) -> ArrayLike:
        """Largest pure-slip |Fx0| [N] at load fz [N]."""

    # ------------------------------------------------------------------ hypothetical tyres

    @abc.abstractmethod
    def variant_quantities(self) -> tuple[str, ...]:
        """The names :meth:`variant` takes as factors."""

    @abc.abstractmethod
    def variant(self, name: str | None = None, **factors: ArrayLike) -> "Tyre":
        """A tyre whose typifying quantities are these factors times this one's (1 = unchanged;
        a float, a numpy array (M,) for a batch of M tyres, or a CasADi symbol). A quantity not
        in :meth:`variant_quantities` raises TyreError naming it."""

    combination: str = "native"          # the combined-slip law of this tyre
    native_combination: str = "native"   # the model's own law (with_combination("native"))

    def combination_laws(self) -> tuple[str, ...]:
        """The laws :meth:`with_combination` takes."""
        return ("native", self.native_combination)

    def with_combination(self, law: str, **options: float) -> "Tyre":
        """This tyre's pure-slip curves combined by ``law``; "native" is the model's own
        combined-slip law. A law the model does not offer raises TyreError listing those it does."""
        laws = self.combination_laws()
        if law not in laws:
            raise TyreError(f"unknown combination law {law!r} for {self.name} "
                            f"({type(self).__name__}); expected one of {list(laws)}")
        if law in ("native", self.native_combination):
            if options:
                raise TyreError(f"combination {law!r} takes no options; got {sorted(options)}")
            return self._native()
        raise NotImplementedError(f"{type(self).__name__}.with_combination({law!r})")

    def _native(self) -> "Tyre":
        """This tyre with its model's own combination law."""
        return self

    # ------------------------------------------------------------------ parameters

    @property
    @abc.abstractmethod
    def parameter_names(self) -> tuple[str, ...]:
        """The names of the coefficients in :meth:`parameter_vector` (SI values)."""

    def parameter_vector(self) -> np.ndarray:
        """The coefficients named by :attr:`parameter_names`, as floats (a single tyre)."""
        values = self._parameter_values()
        try:
            return np.array([float(v) for v in values])
        except TypeError:
            raise TyreError(f"{self.name}: parameter_vector() needs one tyre with numeric "
                            f"coefficients (this one holds a batch or symbols)") from None

    def parameter_values(self) -> list:
        """The coefficients named by :attr:`parameter_names` as they are held: floats, (M,)
        arrays for a batch of tyres, or CasADi expressions (vehicle.compiled reads which of a
        batch's coefficients differ between its cases)."""
        return list(self._parameter_values())

    @abc.abstractmethod
    def _parameter_values(self) -> list:
        """The coefficient values in the order of :attr:`parameter_names`."""

    @abc.abstractmethod
    def with_parameters(self, vector: ArrayLike) -> "Tyre":
        """A tyre of the same class whose coefficients are the entries of ``vector`` (in the
        order of :attr:`parameter_names`); numeric, or CasADi SX/MX (then forces are
        expressions in those symbols, and :meth:`backend` is CASADI)."""

    # parameters through which the tyre is not mirror symmetric or gives a force at zero slip
    offset_parameters: tuple[str, ...] = ()

    def without_offsets(self) -> "Tyre":
        """This tyre with its :attr:`offset_parameters` set to zero: then forces(kappa, -alpha,
        fz, -gamma) = (Fx, -Fy, -Mz) (mirror symmetry) and zero slip at zero camber gives no
        force. The slip stiffnesses are unchanged (tests/tyre/test_contract.py)."""
        if not self.offset_parameters:
            return self
        vector = self.parameter_vector()
        for name in self.offset_parameters:
            vector[self.parameter_names.index(name)] = 0.0
        return self.with_parameters(vector)

    def _vector_entries(self, vector) -> list:
        """The entries of a parameter vector (numeric or CasADi), its length checked."""
        n = len(self.parameter_names)
        if _backend.is_symbolic(vector):
            if vector.numel() != n:
                raise TyreError(f"{self.name}: parameter vector has {vector.numel()} entries; "
                                f"expected {n} ({type(self).__name__}.parameter_names)")
            return [vector[i] for i in range(n)]
        values = list(vector)
        if len(values) != n:
            raise TyreError(f"{self.name}: parameter vector has {len(values)} entries; "
                            f"expected {n} ({type(self).__name__}.parameter_names)")
        return [float(v) if isinstance(v, (np.floating, np.integer, int)) else v for v in values]

    # ------------------------------------------------------------------ checks

    def _check(self, kappa=None, alpha=None, fz=None, gamma=None):
        if kappa is not None:
            check_numeric("slip ratio kappa", kappa, "(1)", -1.0, math.inf)
        if alpha is not None:
            check_numeric("slip angle alpha", alpha, "rad", -_HALF_PI, _HALF_PI)
        if fz is not None:
            check_numeric("wheel load fz", fz, "N", -math.inf, self.load_range_n[1])
        if gamma is not None:
            check_numeric("camber gamma", gamma, "rad", -self.camber_max_rad,
                          self.camber_max_rad)

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r}>"
