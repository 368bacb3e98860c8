"""The machine side of the compiled path: the C compiler, the cache directory, the cores and
the vector lanes, and the exception that says why the compiled path cannot be had."""

from __future__ import annotations

import functools
import os
import platform
import shutil
import subprocess

from vehicle.errors import VehicleError

COMPILER_ENV = "VEHICLE_CC"
CACHE_ENV = "VEHICLE_COMPILED_CACHE"
THREADS_ENV = "VEHICLE_COMPILED_THREADS"
WIDTH_ENV = "VEHICLE_COMPILED_WIDTH"      # lanes (1, 2, 4, 8): for measurements only


class CompiledUnavailable(VehicleError):
    """The compiled path cannot serve this model or machine (the message says why)."""


# --------------------------------------------------------------------------------------------
# compiler, cache directory, threads


def find_compiler() -> str | None:
    """The C compiler command: ``$VEHICLE_CC`` (``none`` or empty: no compiler), else ``$CC``,
    else the first of cc, gcc, clang on the PATH; None if there is none. (Looked up once per
    value of those variables: the search costs a few file lookups, a one-vehicle run 0.3 ms.)"""
    return _find_compiler(os.environ.get(COMPILER_ENV), os.environ.get("CC"),
                          os.environ.get("PATH"))


@functools.lru_cache(maxsize=16)
def _find_compiler(name, cc, path_variable) -> str | None:
    if name is not None:
        name = name.strip()
        if name.lower() in ("", "none", "0", "false", "off"):
            return None
        return shutil.which(name) or (name if os.path.isfile(name) else None)
    for candidate in (cc, "cc", "gcc", "clang"):
        if candidate:
            path = shutil.which(candidate)
            if path:
                return path
    return None


def cache_directory() -> str:
    """Where compiled libraries are kept (see the module docstring)."""
    path = os.environ.get(CACHE_ENV)
    if not path:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                  ".cache")
        path = os.path.join(base, "magic-formula-vd", "compiled")
    os.makedirs(path, exist_ok=True)
    return path


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the platform has one)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:   # pragma: no cover - not Linux
        return max(os.cpu_count() or 1, 1)


def default_threads() -> int:
    """Threads of the compiled path: ``$VEHICLE_COMPILED_THREADS`` when set (a positive whole
    number, else VehicleError naming it), otherwise every available CPU."""
    value = os.environ.get(THREADS_ENV)
    if value:
        try:
            threads = int(value)
        except ValueError:
            threads = 0
        if threads < 1:
            raise VehicleError(f"{THREADS_ENV} = {value!r}; expected a whole number of threads "
                               f">= 1 (or unset: every available CPU)")
        return threads
    return available_cpus()


def machine_width(compiler: str) -> int:
    """Lanes for this machine: 8 (AVX-512) / 4 (AVX2) / 2 (SSE2) with glibc's libmvec, else 1."""
    if os.environ.get(WIDTH_ENV):
        return int(os.environ[WIDTH_ENV])
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return 1
    try:
        macros = subprocess.run([compiler, "-march=native", "-dM", "-E", "-x", "c", os.devnull],
                                capture_output=True, text=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError):
        return 1
    if "__AVX512F__" in macros:
        return 8          # measured 1.1-2x faster than 4 lanes here (benchmarks/bench_compiled.py)
    if "__AVX2__" in macros:
        return 4
    return 2 if "__SSE2__" in macros else 1

def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith(("model name", "flags")):
                    return line
    except OSError:
        pass
    return ""
