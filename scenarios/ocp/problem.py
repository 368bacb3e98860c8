"""What an optimal-control problem along a road states: the road, the vehicle in curvilinear
coordinates, the transcription, the problem (bounds, weights, guess) and the solver options.

:mod:`scenarios.ocp.transcription` turns a :class:`Problem` into an NLP and solves it.

* a :class:`Road` — a centre line of piecewise-constant curvature with a width, parametrised by
  its arc length s (the independent variable of the transcription);
* a :class:`CurvilinearModel` — a vehicle written in curvilinear coordinates: time derivatives of
  its states, the progress rate ds/dt and named path constraints, all as functions of
  ``(x, u, curvature)`` that take their elementary functions from :mod:`tyre.backend`, so the same
  definition is evaluated symbolically (CasADi SX, for the NLP) and numerically (numpy/math, for
  the forward simulation that checks the solution);
* a :class:`Transcription` — direct collocation (Legendre or Radau points, any degree) or multiple
  shooting (RK4 with a number of steps per interval), controls piecewise constant per interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from scenarios.errors import ScenarioError

__all__ = ["OCPError", "Road", "PathConstraint", "CurvilinearModel", "Transcription", "Problem",
           "SolverOptions", "SOLVERS"]


class OCPError(ScenarioError):
    """Bad optimal-control input; the message names the value, its unit and the valid range."""


# --------------------------------------------------------------------------------------------
# road
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Road:
    """Centre line of piecewise-constant curvature.

    segment_lengths_m: arc length of each segment [m]; segment_curvatures_1_m: curvature of each
    segment [1/m], left turn positive (ISO 8855); width_m: paved width [m] (for plots);
    lateral_limit_m: the largest |n| the CG may take [m] (n > 0 is left of the centre line).
    """

    segment_lengths_m: tuple[float, ...]
    segment_curvatures_1_m: tuple[float, ...]
    width_m: float
    lateral_limit_m: float

    def __post_init__(self):
        if len(self.segment_lengths_m) != len(self.segment_curvatures_1_m) or not self.segment_lengths_m:
            raise OCPError("Road: segment_lengths_m and segment_curvatures_1_m need the same, "
                           "non-zero number of entries")
        for length in self.segment_lengths_m:
            if not (length > 0 and math.isfinite(length)):
                raise OCPError(f"Road: segment length {length!r} m must be finite and > 0")
        for kappa in self.segment_curvatures_1_m:
            if not math.isfinite(kappa):
                raise OCPError(f"Road: curvature {kappa!r} 1/m must be finite")
        if not (self.lateral_limit_m >= 0 and math.isfinite(self.lateral_limit_m)):
            raise OCPError(f"Road: lateral_limit_m = {self.lateral_limit_m!r} m must be >= 0")

    @property
    def length_m(self) -> float:
        return float(sum(self.segment_lengths_m))

    def mesh(self, intervals: int) -> tuple[np.ndarray, np.ndarray]:
        """Mesh points s_k [m] (intervals + 1) and the curvature of each interval [1/m].

        Every segment gets intervals/len(segments) equal intervals, so the curvature is constant
        within each interval (VD-OCP-1, section 4)."""
        count = len(self.segment_lengths_m)
        if not isinstance(intervals, (int, np.integer)) or intervals < count or intervals % count:
            raise OCPError(f"N = {intervals!r} intervals: must be a positive multiple of the "
                           f"number of road segments ({count})")
        per = intervals // count
        edges = np.concatenate([[0.0], np.cumsum(self.segment_lengths_m)])
        s = [np.linspace(edges[i], edges[i + 1], per + 1)[:-1] for i in range(count)]
        mesh = np.concatenate(s + [[edges[-1]]])
        curvature = np.repeat(np.asarray(self.segment_curvatures_1_m, float), per)
        return mesh, curvature

    def curvature(self, s_m):
        """Curvature [1/m] at arc length s (right-continuous at the junctions)."""
        edges = np.cumsum(self.segment_lengths_m)
        index = np.searchsorted(edges, np.asarray(s_m, float), side="right")
        index = np.minimum(index, len(edges) - 1)
        return np.asarray(self.segment_curvatures_1_m, float)[index]

    def centre_line(self, s_m):
        """Global x [m], y [m] and tangent heading [rad] of the centre line at s (closed form,
        piecewise circles/straights; start at the origin heading along +x)."""
        s_m = np.atleast_1d(np.asarray(s_m, float))
        x = np.zeros_like(s_m)
        y = np.zeros_like(s_m)
        psi = np.zeros_like(s_m)
        x0 = y0 = psi0 = 0.0
        start = 0.0
        for length, kappa in zip(self.segment_lengths_m, self.segment_curvatures_1_m):
            end = start + length
            inside = (s_m >= start) & (s_m <= end) if end < self.length_m else (s_m >= start)
            ds = np.clip(s_m - start, 0.0, length)
            if kappa == 0.0:
                xs = x0 + ds * math.cos(psi0)
                ys = y0 + ds * math.sin(psi0)
                ps = psi0 + 0.0 * ds
            else:
                ps = psi0 + kappa * ds
                xs = x0 + (np.sin(ps) - math.sin(psi0)) / kappa
                ys = y0 - (np.cos(ps) - math.cos(psi0)) / kappa
            x = np.where(inside, xs, x)
            y = np.where(inside, ys, y)
            psi = np.where(inside, ps, psi)
            x0, y0, psi0 = _end(x0, y0, psi0, length, kappa)
            start = end
        return x, y, psi

    def global_path(self, s_m, lateral_offset_m):
        """Global x, y [m] of a point at arc length s and lateral offset n (left positive)."""
        x, y, psi = self.centre_line(s_m)
        n = np.asarray(lateral_offset_m, float)
        return x - n * np.sin(psi), y + n * np.cos(psi)


def _end(x0, y0, psi0, length, kappa):
    if kappa == 0.0:
        return x0 + length * math.cos(psi0), y0 + length * math.sin(psi0), psi0
    psi1 = psi0 + kappa * length
    return (x0 + (math.sin(psi1) - math.sin(psi0)) / kappa,
            y0 - (math.cos(psi1) - math.cos(psi0)) / kappa, psi1)


# --------------------------------------------------------------------------------------------
# model and problem
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PathConstraint:
    """A named path constraint lower <= value(x, u) <= upper (value normalised by the model)."""

    name: str
    lower: float
    upper: float


@dataclass(frozen=True)
class CurvilinearModel:
    """A vehicle in curvilinear road coordinates, backend-generic (numpy, math, CasADi).

    time_derivatives(x, u, curvature) -> (sequence of dx_i/dt, ds/dt)
    path_values(x, u) -> sequence of values, one per entry of ``path_constraints``
    outputs(x, u, curvature) -> dict of named signals (numpy evaluation, for plots and CSV)
    x and u are indexable sequences (numpy arrays, lists of floats or CasADi column vectors).
    """

    name: str
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    time_derivatives: Callable
    path_constraints: tuple[PathConstraint, ...] = ()
    path_values: Callable | None = None
    outputs: Callable | None = None
    state_scale: tuple[float, ...] | None = None
    control_scale: tuple[float, ...] | None = None
    # NLP parameters: the names of model quantities that time_derivatives/path_values read from
    # ``parameter_symbols`` (a CasADi SX column, one entry per name) instead of a number, so that
    # one built NLP serves every value (Problem.parameter_values); empty for a fixed model
    parameter_names: tuple[str, ...] = ()
    parameter_symbols: object = None
    bind: Callable | None = None   # bind(values: name -> value) -> the numeric model at them

    def numeric(self, values) -> "CurvilinearModel":
        """The model with its NLP parameters at ``values`` (itself when it has none)."""
        if not self.parameter_names:
            return self
        if self.bind is None:
            raise OCPError(f"{self.name}: a model with NLP parameters needs ``bind``")
        return self.bind({n: float(values[n]) for n in self.parameter_names})

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_controls(self) -> int:
        return len(self.control_names)

    def spatial_derivatives(self, x, u, curvature):
        """dx/ds and dt/ds (the transcription's right-hand side)."""
        derivatives, progress = self.time_derivatives(x, u, curvature)
        dt_ds = 1.0 / progress
        return [d * dt_ds for d in derivatives], dt_ds


@dataclass(frozen=True)
class Transcription:
    """method: "collocation" or "multiple_shooting"; scheme: "legendre" or "radau" (collocation);
    degree: collocation polynomial degree; steps: RK4 steps per interval (multiple shooting);
    condensed (collocation only): the collocation states are eliminated interval by interval
    (Newton on the collocation equations inside every NLP evaluation, exact first and second
    derivatives by the implicit-function theorem; :mod:`scenarios.ocp.condensed`) — the same
    discretisation and optimum with only x_k, u_k as NLP variables."""

    method: str = "collocation"
    scheme: str = "legendre"
    degree: int = 3
    steps: int = 4
    condensed: bool = False

    def __post_init__(self):
        if self.method not in ("collocation", "multiple_shooting"):
            raise OCPError(f"transcription method {self.method!r}: valid are 'collocation', "
                           f"'multiple_shooting'")
        if self.scheme not in ("legendre", "radau"):
            raise OCPError(f"collocation scheme {self.scheme!r}: valid are 'legendre', 'radau'")
        if not (isinstance(self.degree, int) and 1 <= self.degree <= 9):
            raise OCPError(f"collocation degree {self.degree!r}: valid range 1..9")
        if not (isinstance(self.steps, int) and 1 <= self.steps <= 100):
            raise OCPError(f"shooting steps {self.steps!r} per interval: valid range 1..100")
        if self.condensed and self.method != "collocation":
            raise OCPError(f"condensed = True needs method 'collocation', not {self.method!r}")

    def describe(self) -> str:
        if self.method == "collocation":
            return (f"collocation/{self.scheme}/d={self.degree}"
                    + ("/condensed" if self.condensed else ""))
        return f"multiple_shooting/rk4x{self.steps}"


@dataclass(frozen=True)
class Problem:
    """A minimum-time problem along a road.

    initial_state: name -> value for the states fixed at s = 0 (others free);
    state_bounds / control_bounds: name -> (lower, upper) in SI (omitted names are free);
    control_square_weights: name -> w, adds w * sum_k h_k u_k^2 [h_k in m];
    control_rate_weights: name -> (w, scale), adds w * sum_{k>=1} ((u_k - u_{k-1})/scale)^2;
    initial_guess: name -> constant value, or array of mesh values (N+1,) for states /
    interval values (N,) for controls; omitted names are 0.
    time_weight: weight of T (1: minimum time; 0 with terminal_weights: e.g. the lowest final
    speed, the most deceleration on a given line).
    """

    model: CurvilinearModel
    road: Road
    intervals: int
    transcription: Transcription = Transcription()
    initial_state: Mapping[str, float] = field(default_factory=dict)
    state_bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    control_bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    control_square_weights: Mapping[str, float] = field(default_factory=dict)
    control_rate_weights: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    initial_guess: Mapping[str, object] = field(default_factory=dict)
    lateral_offset_state: str | None = None  # bounded by road.lateral_limit_m when given
    time_weight: float = 1.0                 # weight of the manoeuvre time T in the objective
    terminal_weights: Mapping[str, float] = field(default_factory=dict)  # adds w * x_name(S)
    parameter_values: Mapping[str, float] = field(default_factory=dict)  # model.parameter_names

    def parameter_vector(self) -> np.ndarray:
        """The values of the model's NLP parameters, in the order of ``model.parameter_names``."""
        names = self.model.parameter_names
        missing = [n for n in names if n not in self.parameter_values]
        unknown = sorted(set(self.parameter_values) - set(names))
        if missing or unknown:
            raise OCPError(f"parameter_values: missing {missing}, unknown {unknown}; the model's "
                           f"parameters are {list(names)}")
        return np.array([float(self.parameter_values[n]) for n in names], float)

    def check(self):
        names = set(self.model.state_names)
        controls = set(self.model.control_names)
        for label, mapping, valid in (("initial_state", self.initial_state, names),
                                      ("state_bounds", self.state_bounds, names),
                                      ("control_bounds", self.control_bounds, controls),
                                      ("control_square_weights", self.control_square_weights, controls),
                                      ("control_rate_weights", self.control_rate_weights, controls),
                                      ("initial_guess", self.initial_guess, names | controls),
                                      ("terminal_weights", self.terminal_weights, names)):
            unknown = set(mapping) - valid
            if unknown:
                raise OCPError(f"{label}: unknown name(s) {sorted(unknown)}; valid: {sorted(valid)}")
        for label, mapping in (("state_bounds", self.state_bounds), ("control_bounds", self.control_bounds)):
            for key, (lower, upper) in mapping.items():
                if not lower <= upper:
                    raise OCPError(f"{label}[{key!r}] = ({lower}, {upper}): lower must be <= upper")
        self.road.mesh(self.intervals)
        self.parameter_vector()


SOLVERS = ("ipopt", "fatrop")


def scaled_state_bounds(problem: Problem, xs):
    """(the transcriptions' common bounds: indices of the bounded states, their scaled (lower, upper) by index): the problem's state
    bounds and the road's lateral limit on the lateral-offset state."""
    sn = problem.model.state_names
    bounded = [i for i, n in enumerate(sn)
               if n in problem.state_bounds or n == problem.lateral_offset_state]
    bounds = {}
    for i in bounded:
        lo, hi = problem.state_bounds.get(sn[i], (-math.inf, math.inf))
        if sn[i] == problem.lateral_offset_state:
            limit = problem.road.lateral_limit_m
            lo, hi = max(lo, -limit), min(hi, limit)
        bounds[i] = (lo / xs[i], hi / xs[i])
    return bounded, bounds


@dataclass(frozen=True)
class SolverOptions:
    """solver: "ipopt" or "fatrop"; tolerance: the solver's tol; max_iterations; extra: further
    plugin options (dict, passed to the solver as they are); evaluation (condensed collocation):
    "auto" (compiled C when a compiler is found and N >= 100 or the C is in the cache, else
    CasADi's SX map: scenarios.ocp.condensed.AUTO_COMPILE_MIN_INTERVALS), "compiled", "casadi"."""

    solver: str = "ipopt"
    tolerance: float = 1e-8
    max_iterations: int = 3000
    linear_solver: str = "mumps"
    print_level: int = 0
    detect_simple_bounds: bool = True
    expand: bool = True
    jit: bool = False
    extra: Mapping[str, object] = field(default_factory=dict)
    evaluation: str = "auto"

    def __post_init__(self):
        if self.solver not in SOLVERS:
            raise OCPError(f"solver {self.solver!r}: valid are {SOLVERS}")
        if not (self.tolerance > 0):
            raise OCPError(f"solver tolerance {self.tolerance!r}: must be > 0")
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise OCPError(f"max_iterations {self.max_iterations!r}: must be an integer >= 1")
        if self.evaluation not in ("auto", "compiled", "casadi"):
            raise OCPError(f"evaluation {self.evaluation!r}: valid are 'auto', 'compiled', "
                           f"'casadi'")
