"""The compiled integrator of one model: a batch's steps on the loaded library (ctypes)."""

from __future__ import annotations

import copy
import ctypes
import time

import numpy as np

from vehicle.compiled.build import LOCK, MAP_FLAGS, build, cached_library, require_compiler
from vehicle.compiled.codegen import (map_source, step_functions, structure_key, symbolically,
                                      theta_values)
from vehicle.compiled.machine import default_threads, find_compiler, machine_width

class CompiledIntegrator:
    """One model's compiled step (method, warm start): :meth:`stepper` advances every case
    once, :meth:`run` takes every step of a known input sequence in one call."""

    def __init__(self, model, method="ros2", warm=False, compiler=None, width=None):
        start = time.perf_counter()
        first, later, theta, values, nl = symbolically(
            "the model's equations", lambda: step_functions(model, method, warm))
        self.symbolic_time_s = time.perf_counter() - start
        self.library = build(first, later, nl, compiler, width)
        self.n_states, self.n_inputs, self.n_loads = first.size1_in(0), first.size1_in(1), nl
        self.theta_values = values           # (p, M) or None
        self.warm = nl > 0
        self.method = method

    _build_reported = False

    def for_model(self, model) -> "CompiledIntegrator":
        """This integrator (the same symbolic step and library) on another model of the same
        structure (:func:`.codegen.structure_key`): only the coefficients of its cases differ."""
        other = copy.copy(self)
        other.theta_values = theta_values(model)
        other.symbolic_time_s = 0.0
        other._build_reported = True            # the build was paid, and reported, once
        return other

    def take_build_time(self) -> float:
        """build_time_s the first time it is asked for, 0 afterwards (a result reports the
        build once, in the call that paid for it)."""
        if self._build_reported:
            return 0.0
        self._build_reported = True
        return self.build_time_s

    @property
    def width(self) -> int:
        return self.library.width

    @property
    def build_time_s(self) -> float:
        """Seconds this process spent generating and compiling (0 when cached)."""
        return self.library.build_time_s + (0.0 if self.library.cached else
                                            self.symbolic_time_s)

    def padded(self, M):
        w = self.library.width
        return -(-M // w) * w

    def _theta(self, M, Mp):
        values = self.theta_values
        if values is None:
            return np.zeros((0, Mp))
        if values.shape[1] != M:
            values = np.broadcast_to(values, (values.shape[0], M))
        return _pad(values, Mp)

    def stepper(self, M, dt, threads=None):
        """A function (x (n, M), u (m, M), first) -> x_next (n, M) of this batch."""
        Mp = self.padded(M)
        theta = self._theta(M, Mp)
        threads = _threads(threads, Mp, self.library.width)
        loads = [np.zeros((max(self.n_loads, 1), Mp)), np.zeros((max(self.n_loads, 1), Mp))]
        out = np.empty((self.n_states, Mp))
        handle = self.library.handle
        h = float(dt)

        def step(x, u, first):
            xp = _pad(x, Mp)
            up = _pad(np.broadcast_to(u, (self.n_inputs, M)), Mp)
            handle.vd_step(Mp, threads, 0 if first else 1, xp.ctypes.data, up.ctypes.data,
                           theta.ctypes.data, h, loads[0].ctypes.data, out.ctypes.data,
                           loads[1].ctypes.data)
            loads.reverse()
            return out[:, :M].copy()
        return step

    def run(self, x0, u_steps, dt, save_every, threads=None):
        """(saved (count, n, M), final (n, M)) for inputs u_steps (steps, m) or (steps, m, M)."""
        M = x0.shape[1]
        Mp = self.padded(M)
        steps = u_steps.shape[0]
        if u_steps.ndim == 2:
            u = np.ascontiguousarray(u_steps, dtype=float)
            u_cases = 1
        else:
            u = np.ascontiguousarray(_pad3(u_steps, Mp))
            u_cases = Mp
        count = -(-steps // save_every) + 1
        saved = np.empty((count, self.n_states, Mp))
        final = np.empty((self.n_states, Mp))
        xp = _pad(x0, Mp)
        theta = self._theta(M, Mp)
        self.library.handle.vd_run(Mp, _threads(threads, Mp, self.library.width), steps,
                                   save_every, xp.ctypes.data, u.ctypes.data, u_cases,
                                   theta.ctypes.data, float(dt), saved.ctypes.data,
                                   final.ctypes.data)
        return saved[:, :, :M], final[:, :M]


def _threads(threads, Mp, width):
    threads = default_threads() if threads is None else max(int(threads), 1)
    return max(min(threads, Mp // width), 1)


def _pad(a, Mp):
    """a (rows, M) as a C-contiguous float array (rows, Mp), the last column repeated."""
    a = np.asarray(a, dtype=float)
    M = a.shape[1]
    if M == Mp:
        return np.ascontiguousarray(a)
    out = np.empty((a.shape[0], Mp))
    out[:, :M] = a
    out[:, M:] = a[:, -1:]
    return out


def _pad3(a, Mp):
    a = np.asarray(a, dtype=float)
    M = a.shape[2]
    if M == Mp:
        return a
    out = np.empty(a.shape[:2] + (Mp,))
    out[:, :, :M] = a
    out[:, :, M:] = a[:, :, -1:]
    return out


SINGLE_CASE_LANES = 1   # a batch this small runs on scalar C (vector lanes would idle)


def lanes_for(cases: int):
    """The lanes for a batch of this many cases: 1 up to SINGLE_CASE_LANES cases (measured:
    one case on 8 lanes costs 1.5x the scalar code), else the machine's (None)."""
    return 1 if cases <= SINGLE_CASE_LANES else None


def is_loaded(model, method="ros2", warm=False, cases=None) -> bool:
    """True when :func:`integrator` has this model's step ready (no build left to pay): built
    for this model, or for another of the same structure (a sweep's earlier chunk)."""
    cache = model.__dict__.get("_compiled_integrators", {})
    width = None if cases is None else lanes_for(cases)

    def ready(key):
        return key[:2] == (method, bool(warm)) and (cases is None or key[3] == width)
    if any(ready(key) for key in cache):
        return True
    structure = structure_key(model) if _SHARED else None
    return structure is not None and any(shared == structure and ready(key)
                                         for shared, key in _SHARED)


def integrator(model, method="ros2", warm=False, compiler=None,
               cases=None) -> CompiledIntegrator:
    """The model's compiled integrator for batches of ``cases`` (kept on the model: built once
    per method, warm start and lanes; the library itself is cached on disk).
    CompiledUnavailable if it cannot be had."""
    width = None if cases is None else lanes_for(cases)
    key = (method, bool(warm), compiler or find_compiler(), width)
    return kept(model, "_compiled_integrators", key, _SHARED, 32,
                lambda: CompiledIntegrator(model, method, warm, compiler, width))


def kept(model, slot: str, key, shared: dict, limit: int, make):
    """``model.__dict__[slot][key]``, made once: by ``make()``, or, for a model with batch tyres,
    as ``.for_model(model)`` of the one made for another model of the same structure
    (:func:`.codegen.structure_key`: a sweep's chunks differ only in their cases' coefficients),
    kept in the process-wide dict ``shared`` (at most ``limit`` entries)."""
    cache = model.__dict__.setdefault(slot, {})
    if key not in cache:
        structure = structure_key(model)
        made = None if structure is None else shared.get((structure, key))
        if made is not None:
            cache[key] = made.for_model(model)
        else:
            cache[key] = make()
            if structure is not None:
                if len(shared) >= limit:
                    shared.pop(next(iter(shared)))
                shared[(structure, key)] = cache[key]
    return cache[key]


# structure key of a model with batch tyres -> its integrator: the chunks of a sweep differ
# only in theta (their cases' coefficients), not in the generated step (codegen.structure_key)
_SHARED: dict = {}



# --------------------------------------------------------------------------------------------
# any CasADi Function over many points (benchmarks: the tyre's forces)


def compile_map(function, compiler=None, missing="compile"):
    """A Python callable f(*arrays) -> tuple of arrays evaluating ``function`` (SX; dense
    column inputs and outputs) at M points, compiled (cached on disk): an input of n rows is
    an (n, M) array (a 1-row input may be a 1-D (M,) array), an output of n entries (a matrix
    column by column) comes back as (n, M), or (M,) for a scalar output.
    CompiledUnavailable if there is no compiler (or, with ``missing="refuse"``, when the library
    is not in the cache yet: load, never compile)."""
    compiler = require_compiler(compiler)
    sparse = [f"input {i}" for i in range(function.n_in())
              if not function.sparsity_in(i).is_dense()]
    sparse += [f"output {i}" for i in range(function.n_out())
               if not function.sparsity_out(i).is_dense()]
    if sparse:      # the generated code indexes nonzeros, the arrays hold every entry
        raise ValueError(f"compile_map({function.name()}): {', '.join(sparse)} not dense; "
                         f"expected dense columns (casadi.densify)")
    with LOCK:
        entry = cached_library(lambda w: map_source(function, w), machine_width(compiler),
                               compiler, "vd_map", MAP_FLAGS, missing)
        handle = ctypes.CDLL(entry.path)
    width = entry.width
    P = ctypes.c_void_p
    handle.vd_map.argtypes = [ctypes.c_long, ctypes.c_int, P, P]
    handle.vd_map.restype = None
    n_in, n_out = function.n_in(), function.n_out()
    rows_in = [function.numel_in(i) for i in range(n_in)]
    rows_out = [function.numel_out(i) for i in range(n_out)]

    def evaluate(*arrays, threads=None):
        if len(arrays) != n_in:
            raise TypeError(f"{function.name()}: {len(arrays)} inputs; expected {n_in}")
        # a 1-row input: any array of the M points (or a number); n rows: (n, M) (or a number)
        arrays = [np.asarray(a, dtype=float) for a in arrays]
        arrays = [a.reshape(1, -1) if rows == 1 and a.ndim else a
                  for a, rows in zip(arrays, rows_in)]
        M = max([a.shape[-1] for a in arrays if a.ndim] or [1])
        for i, (a, rows) in enumerate(zip(arrays, rows_in)):
            if a.ndim and a.shape != (rows, M):
                raise ValueError(f"{function.name()}: input {i} has shape {a.shape}; expected "
                                 f"({rows}, {M}) or a number")
        Mp = -(-M // width) * width
        inputs = [_pad(np.broadcast_to(a, (rows, M)), Mp) for a, rows in zip(arrays, rows_in)]
        outputs = [np.empty((rows, Mp)) for rows in rows_out]
        in_pointers = (ctypes.c_void_p * max(n_in, 1))(*[a.ctypes.data for a in inputs])
        out_pointers = (ctypes.c_void_p * n_out)(*[o.ctypes.data for o in outputs])
        handle.vd_map(Mp, _threads(threads, Mp, width), ctypes.cast(in_pointers, P),
                      ctypes.cast(out_pointers, P))
        return tuple(o[0, :M] if rows == 1 else o[:, :M]
                     for o, rows in zip(outputs, rows_out))
    evaluate.cached = entry.cached         # read by scenarios.ocp.condensed
    evaluate.width = width
    return evaluate
