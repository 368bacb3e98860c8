"""Compiling the generated C once, keeping it in the cache directory and loading it (ctypes).

A library is stored under the SHA-256 of its source, the compiler and its flags and the processor
(``vd_<key>.so``, its source beside it as ``vd_<key>.c``). Processes that need the same library at
the same time (a sweep's workers) take a file lock on it: one compiles, the others then load it.
"""

from __future__ import annotations

import contextlib
import ctypes
import hashlib
import os
import platform
import re
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass

from vehicle.compiled.codegen import library_source
from vehicle.compiled.machine import (COMPILER_ENV, CompiledUnavailable, cache_directory,
                                      cpu_model, find_compiler, machine_width)

FLAGS = ["-O2", "-fPIC", "-shared", "-fno-math-errno", "-ffp-contract=off"]
# -O3 and -ffp-contract=fast (FMA) measured within 3 % of these here (benchmarks/
# bench_compiled.py); -ffast-math is not safe: the NaN tests of fmax/fmin/isfinite would go
# compile_map's libraries (straight-line code, often large: the condensed OCP's interval
# functions, the steady states): -O1 compiles in half the time of -O2 and runs as fast
# (measured on the OCP's first- and second-order functions: 3.6 / 6.9 s vs 7.0 / 11.7 s to
# compile, 0.26 / 0.38 ms a call at N = 150 with either)
MAP_FLAGS = ["-O1"] + FLAGS[1:]


def compile_library(compiler, source, target, width, flags=FLAGS):
    """Compile source into the shared library target; CompiledUnavailable with the compiler's
    message on failure. Tries with OpenMP, then without."""
    folder = os.path.dirname(target)
    with tempfile.NamedTemporaryFile("w", suffix=".c", dir=folder, delete=False) as handle:
        handle.write(source)
        c_path = handle.name
    temporary = c_path[:-2] + ".so"
    arch = ["-march=native"] if width > 1 else []
    libraries = (["-lmvec"] if width > 1 else []) + ["-lm"]
    errors = []
    try:
        for openmp in (["-fopenmp"], []):
            command = [compiler, *flags, *arch, *openmp, c_path, "-o", temporary,
                       "-Wl,-z,defs", *libraries]
            try:
                run = subprocess.run(command, capture_output=True, text=True, timeout=900)
            except (OSError, subprocess.SubprocessError) as error:
                errors.append(str(error))
                continue
            if run.returncode == 0:
                os.replace(temporary, target)
                return " ".join(command[:1] + list(flags) + arch + openmp)
            errors.append(run.stderr.strip().splitlines()[-1] if run.stderr.strip() else
                          f"exit status {run.returncode}")
    finally:
        for path in (c_path, temporary):
            if os.path.exists(path):
                os.remove(path)
    raise CompiledUnavailable(f"compiling with {compiler} failed: {errors[-1]}")


@contextlib.contextmanager
def _file_lock(path):
    """An exclusive lock on path (POSIX flock; nothing where there is none)."""
    try:
        import fcntl
    except ImportError:       # pragma: no cover - not POSIX
        yield
        return
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


@dataclass
class Cached:
    """A library file in the cache and how it came there."""
    path: str
    width: int
    key: str
    cached: bool               # True when it was found in the cache
    generate_time_s: float
    compile_time_s: float
    command: str


def cached_library(source_for, width, compiler, prefix="vd", flags=FLAGS,
                   missing="compile") -> Cached:
    """The library of ``source_for(width)`` (C source text) in the cache directory, compiled
    there first (with ``flags``) if it is missing (with W = 1 lanes when the vector build
    fails: no libmvec); ``missing="refuse"``: CompiledUnavailable instead of compiling."""
    start = time.perf_counter()
    source = source_for(width)
    generate = time.perf_counter() - start
    key = hashlib.sha256("\n".join([source, compiler, " ".join(flags), platform.machine(),
                                    platform.processor(), cpu_model()]).encode()
                         ).hexdigest()[:24]
    target = os.path.join(cache_directory(), f"{prefix}_{key}.so")
    command, compile_time, cached = "", 0.0, os.path.exists(target)
    if not cached and missing == "refuse":
        raise CompiledUnavailable("not compiled yet (not in the cache)")
    if not cached:
        with _file_lock(target[:-3] + ".lock"):
            cached = os.path.exists(target)          # another process compiled it meanwhile
            if not cached:
                begin = time.perf_counter()
                try:
                    command = _compile_beside(compiler, source, target, width, flags)
                except CompiledUnavailable:
                    if width == 1:
                        raise
                    width = 1                            # no vector library: plain C lanes
                    command = _compile_beside(compiler, source_for(1), target, 1, flags)
                compile_time = time.perf_counter() - begin
    if cached:
        width = _stored_width(target, width)
    return Cached(target, width, key, cached, generate, compile_time, command)


def _compile_beside(compiler, source, target, width, flags=FLAGS):
    """compile_library, the source kept beside the library (written first: a process that
    finds the library finds its source, and with it the lanes)."""
    with open(target[:-3] + ".c", "w") as handle:
        handle.write(source)
    return compile_library(compiler, source, target, width, flags)


def _stored_width(target, width):
    """The lanes of a cached library (its source is kept beside it; W = 1 when the vector
    build had failed and the plain one was stored under the same key)."""
    try:
        with open(target[:-3] + ".c") as handle:
            return int(re.search(r"#define VD_W (\d+)", handle.read()).group(1))
    except (OSError, AttributeError):
        return width


def require_compiler(compiler=None) -> str:
    compiler = compiler or find_compiler()
    if compiler is None:
        raise CompiledUnavailable(f"no C compiler found (${COMPILER_ENV}, $CC, cc, gcc, "
                                  f"clang)")
    return compiler


_LOADED: dict = {}
LOCK = threading.Lock()


@dataclass
class Library:
    """A loaded compiled step: the ctypes entry points and how it was made."""

    handle: object
    path: str
    width: int
    source_hash: str
    build_time_s: float        # generating + compiling in this process (0: loaded)
    generate_time_s: float
    compile_time_s: float
    cached: bool               # True when the library was found in the cache
    command: str


def _load(path):
    handle = ctypes.CDLL(path)
    P, L, I, D = ctypes.c_void_p, ctypes.c_long, ctypes.c_int, ctypes.c_double
    handle.vd_step.argtypes = [L, I, I, P, P, P, D, P, P, P]
    handle.vd_step.restype = None
    handle.vd_run.argtypes = [L, I, L, L, P, P, L, P, D, P, P]
    handle.vd_run.restype = None
    return handle


def build(first, later, nl, compiler=None, width=None) -> Library:
    """Generate the source, then load its library from the cache or compile it there.
    width: lanes (default: the machine's, :func:`machine_width`; 1 for a single case)."""
    compiler = require_compiler(compiler)
    width = machine_width(compiler) if width is None else int(width)
    with LOCK:
        entry = cached_library(lambda w: library_source(first, later, nl, w), width, compiler)
        if entry.key in _LOADED:
            return _LOADED[entry.key]
        try:
            handle = _load(entry.path)
        except OSError as error:
            raise CompiledUnavailable(f"loading {entry.path} failed: {error}") from None
        build_time = 0.0 if entry.cached else entry.generate_time_s + entry.compile_time_s
        library = Library(handle, entry.path, entry.width, entry.key, build_time,
                          entry.generate_time_s, entry.compile_time_s, entry.cached,
                          entry.command)
        _LOADED[entry.key] = library
        return library
