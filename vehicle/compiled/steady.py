"""The steady-state equations of many cases as compiled C: F(z) and its forward-difference
jacobian.

:func:`vehicle.steady_state.solve_batch` with ``jacobian="compiled"`` runs here. Nothing is
restated: :func:`vehicle.steady_state.residual` (the one residual) is evaluated on CasADi
symbols on the model of :func:`.codegen.symbolic_model` (a sweep's tyre coefficients that differ
between the cases as inputs theta) and compiled once over W lanes
(:func:`.integrator.compile_map`; the library cached on disk under the hash of its source).
The jacobian is solve_batch's forward differences (step 1e-7 max(1, |z_j|)), its nz + 1
residuals taken in one call of the compiled map over M (nz + 1) points.

Why differences and not CasADi's exact jacobian compiled: measured on the two-track sedan
(2 cores), the exact F and J generated about 400 s of C to compile for a 2x faster solve;
F alone builds in seconds (like the integrator's step) and the differences cost nz + 1
vectorised evaluations.
"""

from __future__ import annotations

import time

import numpy as np

from vehicle.compiled.codegen import structure_key, symbolic_model, symbolically, theta_values
from vehicle.compiled.build import require_compiler
from vehicle.compiled.integrator import compile_map, kept
from vehicle.compiled.machine import find_compiler


class SteadyMap:
    """F (nz, M) and J (M, nz, nz) of a model's steady-state residual at M points (compiled)."""

    def __init__(self, model, mode: str, held_speed: str, compiler=None):
        import casadi as ca
        from vehicle import steady_state
        compiler = require_compiler(compiler)          # before any symbolic work
        start = time.perf_counter()

        def equations():
            sym, theta, _ = symbolic_model(model)
            z = ca.SX.sym("z", len(steady_state.unknowns(sym)))
            p = ca.SX.sym("p", 2)
            F = steady_state.residual(sym, z, p[0], mode, p[1], held_speed=held_speed)
            return z, p, theta, F
        z, p, theta, F = symbolically("the steady-state equations", equations)
        self.symbolic_time_s = time.perf_counter() - start
        self.nz = z.numel()
        self._run = compile_map(ca.Function("steady_map", [z, p, theta], [ca.densify(F)]),
                                compiler)
        self.theta_values = theta_values(model)

    def for_model(self, model) -> "SteadyMap":
        """This map (the same library) on another model of the same structure."""
        other = object.__new__(SteadyMap)
        other.__dict__.update(self.__dict__)
        other.theta_values = theta_values(model)
        return other

    def residual(self, z, speed, level, threads=None, copies=1):
        """F (nz, M) at z (nz, M), speed and level (M,) [the mode's target]; ``copies``: z
        holds that many blocks of the cases side by side (the tyres' coefficients repeated)."""
        z = np.asarray(z, dtype=float)
        m = z.shape[1]
        p = np.vstack([np.broadcast_to(speed, (m,)), np.broadcast_to(level, (m,))])
        values = self.theta_values
        theta = np.zeros((0, m)) if values is None else np.tile(
            np.broadcast_to(values, (values.shape[0], m // copies)), copies)
        return self._run(z, p, theta, threads=threads)[0].reshape(self.nz, m)

    def __call__(self, z, speed, level, threads=None):
        """(F (nz, M), J (M, nz, nz)): the residual and its forward differences (step
        1e-7 max(1, |z_j|), as :func:`vehicle.steady_state.solve_batch`), in one call."""
        z = np.asarray(z, dtype=float)
        nz, m = z.shape
        points = np.repeat(z[:, None, :], nz + 1, axis=1)          # (nz, nz + 1, M)
        steps = 1e-7 * np.maximum(1.0, np.abs(z))                  # (nz, M)
        for j in range(nz):
            points[j, j + 1] += steps[j]
        tiled = [np.tile(np.broadcast_to(a, (m,)), nz + 1) for a in (speed, level)]
        F = self.residual(points.reshape(nz, -1), *tiled, threads=threads, copies=nz + 1)
        F = F.reshape(nz, nz + 1, m)
        g = F[:, 0]
        J = ((F[:, 1:] - g[:, None]) / steps[None]).transpose(2, 0, 1)  # (M, nz(F), nz(z))
        return g, J


def steady_map(model, mode: str, held_speed: str = "path", compiler=None) -> SteadyMap:
    """The model's compiled steady-state map (kept on the model; for batch tyres shared by
    every model of the same structure, :func:`.codegen.structure_key`, e.g. a sweep's chunks).
    CompiledUnavailable when it cannot be had."""
    key = (mode, held_speed, compiler or find_compiler())
    return kept(model, "_steady_compiled", key, _SHARED, 16,
                lambda: SteadyMap(model, mode, held_speed, compiler))


_SHARED: dict = {}


def is_built(model, mode: str, held_speed: str = "path", compiler=None) -> bool:
    """True when :func:`steady_map` has this model's map ready (built for it, or for another
    model of the same structure: a sweep's earlier chunk)."""
    key = (mode, held_speed, compiler or find_compiler())
    if key in model.__dict__.get("_steady_compiled", {}):
        return True
    if not _SHARED:
        return False
    structure = structure_key(model)
    return structure is not None and (structure, key) in _SHARED
