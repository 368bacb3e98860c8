"""The batch integrator's steps as compiled C, generated from the model's own equations.

:func:`vehicle.simulate_batch` with ``backend="compiled"`` (or ``"auto"``) runs here. Nothing in
this module restates an equation: the model's ``batch_stage`` / ``rhs_and_jacobian_estimate``
are evaluated once on CasADi SX symbols, the same ROS2 / RK4 step as the numpy path
(:mod:`vehicle.simulate`, including its sparse LU of W = I - gamma h J) is formed from them
symbolically, and CasADi writes that step as C. Any change to a model's equations changes the
generated source, hence its hash, hence the library that runs.

**Lanes.** CasADi's C for an SX function is one statement per operation on scalar locals. It is
rewritten statement by statement onto GCC vector types of W doubles (W = 4 with AVX2, 8 with
AVX-512, 2 with SSE2; 1, plain C, elsewhere): W cases advance together, the elementary
functions taken from glibc's vector math library (libmvec, ``_ZGVdN4v_atan`` and so on; a few
units in the last place, like numpy's own SIMD loops). Blocks of W cases are shared among the
cores with OpenMP. Without libmvec (another C library, another processor) the same statements
are compiled with W = 1 against libm.

**Build and cache.** The library is compiled once (``cc -O2``) and kept in the cache directory
(``VEHICLE_COMPILED_CACHE``, else ``$XDG_CACHE_HOME/magic-formula-vd/compiled``, else
``~/.cache/...``) under the SHA-256 of its source and compiler command; later runs, in this
process or any other, load it at once. :func:`integrator` reports the time spent generating
and compiling (``build_time_s``, 0 when loaded from the cache).

**Tyre batches.** A model whose tyres hold arrays of M coefficients (a sweep's hypothetical
tyres) is compiled with those coefficients that differ between the cases as inputs (the
others, and the vehicle's parameters, are constants of the source): one library serves every
sweep of the same quantities.

**Availability.** No C compiler (``VEHICLE_CC`` names one, ``VEHICLE_CC=none`` hides it: the
way tests simulate a machine without one), a model that cannot be evaluated symbolically, or a
failed build raise :class:`CompiledUnavailable` with the reason; ``simulate_batch(...,
backend="auto")`` then runs numpy and says why (a warning and ``result.backend_reason``).
"""

from __future__ import annotations

import ctypes
import hashlib
import inspect
import math
import os
import platform
import re
import shutil
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass

import numpy as np

from tyre import backend as _backend

from vehicle.errors import VehicleError

GAMMA_ROS2 = 1.0 + 1.0 / math.sqrt(2.0)
COMPILER_ENV = "VEHICLE_CC"
CACHE_ENV = "VEHICLE_COMPILED_CACHE"
THREADS_ENV = "VEHICLE_COMPILED_THREADS"
WIDTH_ENV = "VEHICLE_COMPILED_WIDTH"      # lanes (1, 2, 4, 8): for measurements only
FORMAT_VERSION = "1"          # bump when the translation or the drivers change


class CompiledUnavailable(VehicleError):
    """The compiled path cannot serve this model or machine (the message says why)."""


# --------------------------------------------------------------------------------------------
# compiler, cache directory, threads


def find_compiler() -> str | None:
    """The C compiler command: ``$VEHICLE_CC`` (``none`` or empty: no compiler), else ``$CC``,
    else the first of cc, gcc, clang on the PATH; None if there is none."""
    name = os.environ.get(COMPILER_ENV)
    if name is not None:
        name = name.strip()
        if name.lower() in ("", "none", "0", "false", "off"):
            return None
        return shutil.which(name) or (name if os.path.isfile(name) else None)
    for candidate in (os.environ.get("CC"), "cc", "gcc", "clang"):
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


def default_threads() -> int:
    value = os.environ.get(THREADS_ENV)
    if value:
        return max(int(value), 1)
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:   # pragma: no cover - not Linux
        return max(os.cpu_count() or 1, 1)


# --------------------------------------------------------------------------------------------
# the symbolic model


def _rebuild(model, params):
    """The same model class with other parameters and the same options (read back from the
    model's attributes of the constructor's keyword names)."""
    signature = inspect.signature(type(model).__init__)
    options = {}
    for name, parameter in list(signature.parameters.items())[2:]:
        if parameter.kind in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD):
            continue
        if not hasattr(model, name):
            raise CompiledUnavailable(f"{type(model).__name__}: option {name!r} is not kept as "
                                      f"an attribute; cannot rebuild it with symbolic tyres")
        options[name] = getattr(model, name)
    return type(model)(params, **options)


def symbolic_model(model):
    """(model for CasADi, theta symbols (SX column), theta values (p, M) or None).

    Scalar tyres: the model itself (every coefficient a constant of the source). Tyres holding
    arrays: a copy whose tyres take the coefficients that differ between the cases from theta.
    """
    import casadi as ca
    from vehicle.model import Model
    if not isinstance(model, Model):
        raise CompiledUnavailable(f"{type(model).__name__} is not a vehicle.model.Model (its "
                                  f"jacobian estimate is not symbolic)")
    if model._coefficient_backend is _backend.CASADI:
        raise CompiledUnavailable("the model's tyres hold CasADi symbols")
    if not model.tyres_are_batch:
        return model, ca.SX(0, 1), None
    p = model.params
    size = model.tyre_batch_size
    symbols, values, tyres = [], [], {}
    for axle, t in (("front", p.tyre_front), ("rear", p.tyre_rear)):
        key = id(t)
        if key in tyres:
            continue
        entries = []
        for name, value in zip(t.parameter_names, t.parameter_values()):
            array = np.asarray(value, dtype=float)
            if array.ndim == 0 or np.all(array == array.ravel()[0]):
                entries.append(float(array.ravel()[0]))
                continue
            symbol = ca.SX.sym(f"{axle}.{name}")
            symbols.append(symbol)
            values.append(np.broadcast_to(array, (size,)))
            entries.append(symbol)
        tyres[key] = t.with_parameters(entries)
    params = p.with_tyres(front=tyres[id(p.tyre_front)], rear=tyres[id(p.tyre_rear)])
    theta = ca.vertcat(*symbols) if symbols else ca.SX(0, 1)
    return (_rebuild(model, params), theta,
            np.array(values) if values else np.zeros((0, size)))


def _entries_solver(entries, h):
    """The numpy path's solver of W = I - h J, on lists of SX scalars."""
    from vehicle.simulate import _linear_solver
    return _linear_solver(entries, h)


def step_functions(model, method="ros2", warm=False):
    """CasADi Functions of one integrator step, exactly the numpy path's (vehicle.simulate):

    (first, later) with inputs (x (n), u (m), theta, h (1)[, loads]) and outputs (x_next[,
    loads]); ``first`` is the first step (the loads' cold start when warm), ``later`` every
    further one (the same Function when not warm). Returns (first, later, theta, values, nl).
    """
    import casadi as ca
    sym, theta, values = symbolic_model(model)
    n, m = sym.n_states, sym.n_inputs
    x = ca.SX.sym("x", n)
    u = ca.SX.sym("u", m)
    h = ca.SX.sym("h")
    warm = bool(warm) and method == "ros2" and sym.supports_warm_start

    def split(v):
        return [v[i] for i in range(v.numel())]

    def stage(xv, jacobian, loads):
        f, entries, new = sym.batch_stage(xv, u, jacobian, loads,
                                          None if loads is None else 1)
        return split(f), entries, new

    def ros2(loads_in):
        xs = split(x)
        if warm:
            f0, entries, loads = stage(x, True, loads_in)
        else:
            f0_, entries = sym.rhs_and_jacobian_estimate(x, u)
            f0, loads = split(f0_), None
        solve = _entries_solver(entries, GAMMA_ROS2 * h)
        k1 = solve(list(f0))
        x1 = ca.vertcat(*[xs[i] + h * k1[i] for i in range(n)])
        if warm:
            f1, _, loads = stage(x1, False, loads)
        else:
            f1 = split(sym.rhs(x1, u))
        k2 = solve([f1[i] - 2.0 * k1[i] for i in range(n)])
        xn = ca.vertcat(*[xs[i] + (1.5 * h) * k1[i] + (0.5 * h) * k2[i] for i in range(n)])
        return xn, loads

    def rk4():
        k1 = sym.rhs(x, u)
        k2 = sym.rhs(x + 0.5 * h * k1, u)
        k3 = sym.rhs(x + 0.5 * h * k2, u)
        k4 = sym.rhs(x + h * k3, u)
        return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    # common subexpressions merged (identical expressions: the same numbers, fewer operations)
    options = {"cse": True}
    if method == "rk4":
        step = ca.Function("first", [x, u, theta, h], [rk4()], options)
        return step, step, theta, values, 0
    if not warm:
        xn, _ = ros2(None)
        step = ca.Function("first", [x, u, theta, h], [xn], options)
        return step, step, theta, values, 0
    xn, loads = ros2(None)
    nl = len(loads)
    loads_in = ca.SX.sym("loads", nl)
    first = ca.Function("first", [x, u, theta, h, loads_in], [xn, ca.vertcat(*loads)], options)
    xn, loads = ros2(split(loads_in))
    later = ca.Function("later", [x, u, theta, h, loads_in], [xn, ca.vertcat(*loads)], options)
    return first, later, theta, values, nl


# --------------------------------------------------------------------------------------------
# C source: CasADi's statements on W lanes


_VECTOR_FUNCTIONS = {"atan": 1, "tan": 1, "sin": 1, "cos": 1, "exp": 1, "log": 1, "tanh": 1,
                     "pow": 2, "atan2": 2}
_OPERAND = r"(?:a\d+|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"


def _prelude(width: int) -> str:
    lines = ["#include <math.h>", "#include <string.h>", "#include <stdint.h>",
             f"#define VD_W {width}"]
    if width == 1:
        lines += ["typedef double V;",
                  "#define B2D(m) ((double)(m))",
                  "#define SEL(m, a, b) ((m) ? (a) : (b))",
                  "#define VC(c) ((double)(c))",
                  "static inline V vd_fabs(V x) { return fabs(x); }",
                  "static inline V vd_sqrt(V x) { return sqrt(x); }"]
        for name, arity in _VECTOR_FUNCTIONS.items():
            lines.append(f"#define vd_{name} {name}")
        return "\n".join(lines) + "\n"
    isa = {2: "b", 4: "d", 8: "e"}[width]
    lines += [f"typedef double V __attribute__((vector_size({8 * width})));",
              f"typedef long long VL __attribute__((vector_size({8 * width})));",
              "#define B2D(m) __builtin_convertvector(-(m), V)",
              "#define SEL(m, a, b) ((V)(((VL)(m) & (VL)(a)) | (~(VL)(m) & (VL)(b))))",
              "#define VC(c) ((V){0} + (double)(c))",
              "static inline V vd_fabs(V x) "
              "{ return (V)((VL)x & ((VL){0} + 0x7fffffffffffffffLL)); }",
              "static inline V vd_sqrt(V x) { V r; for (int l = 0; l < VD_W; ++l) "
              "r[l] = __builtin_sqrt(x[l]); return r; }"]
    for name, arity in _VECTOR_FUNCTIONS.items():
        symbol = f"_ZGV{isa}N{width}{'v' * arity}_{name}"
        lines.append(f"V {symbol}({', '.join(['V'] * arity)});")
        lines.append(f"#define vd_{name} {symbol}")
    return "\n".join(lines) + "\n"


def _operand(token: str) -> str:
    return token if token.startswith("a") else f"VC({token})"


def _translate(statement: str) -> str:
    """One statement of CasADi's SX code as the same operation on V lanes."""
    s = statement.strip()
    m = re.fullmatch(r"(a\d+)=arg\[(\d+)\]\? arg\[\2\]\[(\d+)\] : 0;", s)
    if m:
        a, i, j = m.groups()
        return f"  memcpy(&{a}, i{i} + {j} * r{i}, sizeof(V));"
    m = re.fullmatch(r"if \(res\[(\d+)\]!=0\) res\[\1\]\[(\d+)\]=(a\d+);", s)
    if m:
        i, j, a = m.groups()
        return f"  memcpy(o{i} + {j} * q{i}, &{a}, sizeof(V));"
    m = re.fullmatch(r"(a\d+)=(.*);", s)
    if not m:
        raise CompiledUnavailable(f"untranslatable statement {s!r}")
    a, e = m.groups()
    o = _OPERAND
    patterns = [
        (rf"({o})", lambda p: _operand(p[0])),
        (rf"\(({o})([-+*/])({o})\)", lambda p: f"({_operand(p[0])}{p[1]}{_operand(p[2])})"),
        (rf"\(-({o})\)", lambda p: f"(-{_operand(p[0])})"),
        (rf"\(!({o})\)", lambda p: f"B2D({_operand(p[0])}==0)"),
        (rf"\(({o})(<=|<|==|!=|>=|>)({o})\)",
         lambda p: f"B2D({_operand(p[0])}{p[1]}{_operand(p[2])})"),
        (rf"\(({o})&&({o})\)", lambda p: f"B2D(({_operand(p[0])}!=0)&({_operand(p[1])}!=0))"),
        (rf"\(({o})\|\|({o})\)",
         lambda p: f"B2D(({_operand(p[0])}!=0)|({_operand(p[1])}!=0))"),
        (rf"\(({o})\?({o}):({o})\)",
         lambda p: f"SEL({_operand(p[0])}!=0, {_operand(p[1])}, {_operand(p[2])})"),
        (rf"casadi_sq\(({o})\)", lambda p: f"({_operand(p[0])}*{_operand(p[0])})"),
        (rf"casadi_fabs\(({o})\)", lambda p: f"vd_fabs({_operand(p[0])})"),
        (rf"fabs\(({o})\)", lambda p: f"vd_fabs({_operand(p[0])})"),
        (rf"sqrt\(({o})\)", lambda p: f"vd_sqrt({_operand(p[0])})"),
        # numpy's maximum/minimum: a NaN argument gives NaN
        (rf"casadi_fmax\(({o}),({o})\)",
         lambda p: f"SEL(({_operand(p[0])}>{_operand(p[1])})|({_operand(p[0])}!="
                   f"{_operand(p[0])}), {_operand(p[0])}, {_operand(p[1])})"),
        (rf"casadi_fmin\(({o}),({o})\)",
         lambda p: f"SEL(({_operand(p[0])}<{_operand(p[1])})|({_operand(p[0])}!="
                   f"{_operand(p[0])}), {_operand(p[0])}, {_operand(p[1])})"),
        (rf"casadi_sign\(({o})\)",
         lambda p: f"SEL({_operand(p[0])}<0, VC(-1.0), SEL({_operand(p[0])}>0, VC(1.0), "
                   f"{_operand(p[0])}))"),
    ]
    for name, arity in _VECTOR_FUNCTIONS.items():
        args = ",".join([f"({o})"] * arity)
        patterns.append((rf"{name}\({args}\)",
                         lambda p, name=name: f"vd_{name}({', '.join(_operand(t) for t in p)})"))
    for pattern, render in patterns:
        m = re.fullmatch(pattern, e)
        if m:
            return f"  {a}={render(m.groups())};"
    raise CompiledUnavailable(f"untranslatable statement {s!r}")


def _function_body(source: str):
    m = re.search(r"static int casadi_f0\(const casadi_real\*\* arg, casadi_real\*\* res, "
                  r"casadi_int\* iw, casadi_real\* w, int mem\) \{\n(.*?)\n  return 0;\n\}",
                  source, re.S)
    if not m:
        raise CompiledUnavailable("unexpected CasADi code layout (no casadi_f0 body)")
    return m.group(1).split("\n")


def lane_function(function, name: str) -> str:
    """C of ``static void NAME(const double* i0, long r0, ..., double* o0, long q0, ...)``:
    the CasADi Function on W lanes (rows strided by r / q, lanes contiguous)."""
    import casadi as ca
    with tempfile.TemporaryDirectory() as folder:
        generator = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        generator.add(function)
        generator.generate(folder + os.sep)
        with open(os.path.join(folder, f"{name}.c")) as handle:
            source = handle.read()
    body = []
    for line in _function_body(source):
        s = line.strip()
        if s.startswith("casadi_real "):
            body.append("  V " + s[len("casadi_real "):])
        elif s:
            body.append(_translate(s))
    ins = ", ".join(f"const double* restrict i{i}, long r{i}" for i in range(function.n_in()))
    outs = ", ".join(f"double* restrict o{i}, long q{i}" for i in range(function.n_out()))
    return (f"static void {name}({ins}, {outs}) {{\n" + "\n".join(body) + "\n}\n")


_DRIVERS = r"""
/* one step of every case: arrays (rows, M) with M a multiple of VD_W, h scalar */
void vd_step(long M, int threads, int later, const double* x, const double* u,
             const double* theta, double h, const double* loads, double* x_out,
             double* loads_out) {
  #pragma omp parallel for schedule(static) num_threads(threads) if(threads > 1)
  for (long k = 0; k < M; k += VD_W) {
    double hb[VD_W];
    for (int l = 0; l < VD_W; ++l) hb[l] = h;
    if (later)
      vd_later(x + k, M, u + k, M, theta + k, M, hb, 0 STEP_LOADS_IN(loads + k, M),
               x_out + k, M STEP_LOADS_OUT(loads_out + k, M));
    else
      vd_first(x + k, M, u + k, M, theta + k, M, hb, 0 STEP_LOADS_IN(loads + k, M),
               x_out + k, M STEP_LOADS_OUT(loads_out + k, M));
  }
}

/* every step of every case: u (steps, NU, Mu) with Mu = M or 1 (shared inputs); saved
   (count, NX, M) gets the states of the steps k % save_every == 0 and the last one */
void vd_run(long M, int threads, long steps, long save_every, const double* x0,
            const double* u, long u_cases, const double* theta, double h, double* saved,
            double* x_final) {
  #pragma omp parallel for schedule(static) num_threads(threads) if(threads > 1)
  for (long k = 0; k < M; k += VD_W) {
    double xb[2][NX * VD_W], ub[NU * VD_W + 1], hb[VD_W];
    double lb[2][NL * VD_W + 1];
    int c = 0;
    long slot = 0;
    for (int l = 0; l < VD_W; ++l) hb[l] = h;
    for (int i = 0; i < NX; ++i)
      for (int l = 0; l < VD_W; ++l) xb[0][i * VD_W + l] = x0[i * M + k + l];
    for (long s = 0; s < steps; ++s) {
      if (s % save_every == 0) {
        for (int i = 0; i < NX; ++i)
          for (int l = 0; l < VD_W; ++l) saved[(slot * NX + i) * M + k + l] = xb[c][i * VD_W + l];
        ++slot;
      }
      const double* us = u + s * NU * u_cases;
      for (int i = 0; i < NU; ++i)
        for (int l = 0; l < VD_W; ++l)
          ub[i * VD_W + l] = u_cases == 1 ? us[i] : us[i * u_cases + k + l];
      if (s == 0)
        vd_first(xb[c], VD_W, ub, VD_W, theta + k, M, hb, 0 STEP_LOADS_IN(lb[c], VD_W),
                 xb[1 - c], VD_W STEP_LOADS_OUT(lb[1 - c], VD_W));
      else
        vd_later(xb[c], VD_W, ub, VD_W, theta + k, M, hb, 0 STEP_LOADS_IN(lb[c], VD_W),
                 xb[1 - c], VD_W STEP_LOADS_OUT(lb[1 - c], VD_W));
      c = 1 - c;
    }
    for (int i = 0; i < NX; ++i)
      for (int l = 0; l < VD_W; ++l) {
        saved[(slot * NX + i) * M + k + l] = xb[c][i * VD_W + l];
        x_final[i * M + k + l] = xb[c][i * VD_W + l];
      }
  }
}
"""


def library_source(first, later, nl: int, width: int) -> str:
    n, m = first.size1_in(0), first.size1_in(1)
    parts = [f"/* magic-formula-vd compiled batch step, format {FORMAT_VERSION} */",
             _prelude(width), f"#define NX {n}", f"#define NU {m}", f"#define NL {nl}"]
    if nl:
        parts += ["#define STEP_LOADS_IN(p, r) , p, r", "#define STEP_LOADS_OUT(p, r) , p, r"]
    else:
        parts += ["#define STEP_LOADS_IN(p, r)", "#define STEP_LOADS_OUT(p, r)"]
    parts.append(lane_function(first, "vd_first"))
    parts.append(lane_function(later, "vd_later") if later is not first
                 else "#define vd_later vd_first\n")
    parts.append(_DRIVERS)
    return "\n".join(parts)


# --------------------------------------------------------------------------------------------
# compiling and loading


def _machine_width(compiler: str) -> int:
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


_FLAGS = ["-O2", "-fPIC", "-shared", "-fno-math-errno", "-ffp-contract=off"]


def _compile(compiler, source, target, width):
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
            command = [compiler, *_FLAGS, *arch, *openmp, c_path, "-o", temporary,
                       "-Wl,-z,defs", *libraries]
            try:
                run = subprocess.run(command, capture_output=True, text=True, timeout=900)
            except (OSError, subprocess.SubprocessError) as error:
                errors.append(str(error))
                continue
            if run.returncode == 0:
                os.replace(temporary, target)
                return " ".join(command[:1] + _FLAGS + arch + openmp)
            errors.append(run.stderr.strip().splitlines()[-1] if run.stderr.strip() else
                          f"exit status {run.returncode}")
    finally:
        for path in (c_path, temporary):
            if os.path.exists(path):
                os.remove(path)
    raise CompiledUnavailable(f"compiling with {compiler} failed: {errors[-1]}")


_LOADED: dict = {}
_LOCK = threading.Lock()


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
    width: lanes (default: the machine's, :func:`_machine_width`; 1 for a single case)."""
    compiler = compiler or find_compiler()
    if compiler is None:
        raise CompiledUnavailable(f"no C compiler found (${COMPILER_ENV}, $CC, cc, gcc, "
                                  f"clang)")
    start = time.perf_counter()
    width = _machine_width(compiler) if width is None else int(width)
    source = library_source(first, later, nl, width)
    generate = time.perf_counter() - start
    key = hashlib.sha256("\n".join([source, compiler, " ".join(_FLAGS), platform.machine(),
                                    platform.processor(), _cpu_model()]).encode()
                         ).hexdigest()[:24]
    with _LOCK:
        if key in _LOADED:
            return _LOADED[key]
        folder = cache_directory()
        target = os.path.join(folder, f"vd_{key}.so")
        cached = os.path.exists(target)
        command = ""
        compile_time = 0.0
        if not cached:
            begin = time.perf_counter()
            try:
                command = _compile(compiler, source, target, width)
            except CompiledUnavailable:
                if width == 1:
                    raise
                width = 1                            # no vector library: plain C lanes
                source = library_source(first, later, nl, 1)
                command = _compile(compiler, source, target, 1)
            compile_time = time.perf_counter() - begin
            with open(target[:-3] + ".c", "w") as handle:
                handle.write(source)
        else:
            width = _stored_width(target, width)
        try:
            handle = _load(target)
        except OSError as error:
            raise CompiledUnavailable(f"loading {target} failed: {error}") from None
        library = Library(handle, target, width, key,
                          0.0 if cached else generate + compile_time, generate, compile_time,
                          cached, command)
        _LOADED[key] = library
        return library


def _stored_width(target, width):
    """The lanes of a cached library (its source is kept beside it; W = 1 when the vector
    build had failed and the plain one was stored under the same key)."""
    try:
        with open(target[:-3] + ".c") as handle:
            return int(re.search(r"#define VD_W (\d+)", handle.read()).group(1))
    except (OSError, AttributeError):
        return width


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith(("model name", "flags")):
                    return line
    except OSError:
        pass
    return ""


# --------------------------------------------------------------------------------------------
# any CasADi Function over many points (benchmarks: the tyre's forces)


def map_source(function, width: int) -> str:
    """C of ``vd_map(M, threads, const double** inputs, double** outputs)``: the Function of
    scalar (column) inputs evaluated at M points, arrays (rows, M), M a multiple of W."""
    n_in, n_out = function.n_in(), function.n_out()
    calls = ", ".join([f"in[{i}] + k, M" for i in range(n_in)]
                      + [f"out[{i}] + k, M" for i in range(n_out)])
    return "\n".join([
        f"/* magic-formula-vd compiled map, format {FORMAT_VERSION} */", _prelude(width),
        lane_function(function, "vd_point"),
        "void vd_map(long M, int threads, const double** in, double** out) {",
        "  #pragma omp parallel for schedule(static) num_threads(threads) if(threads > 1)",
        "  for (long k = 0; k < M; k += VD_W)",
        f"    vd_point({calls});",
        "}"])


def compile_map(function, compiler=None):
    """A Python callable f(*arrays) -> tuple of arrays evaluating ``function`` (scalar inputs
    and outputs, SX) at every point of equal-length 1-D arrays, compiled (cached on disk).
    CompiledUnavailable if there is no compiler."""
    compiler = compiler or find_compiler()
    if compiler is None:
        raise CompiledUnavailable("no C compiler found")
    width = _machine_width(compiler)
    source = map_source(function, width)
    key = hashlib.sha256("\n".join([source, compiler, " ".join(_FLAGS), _cpu_model()])
                         .encode()).hexdigest()[:24]
    target = os.path.join(cache_directory(), f"vd_map_{key}.so")
    with _LOCK:
        if not os.path.exists(target):
            _compile(compiler, source, target, width)
        handle = ctypes.CDLL(target)
    P = ctypes.c_void_p
    handle.vd_map.argtypes = [ctypes.c_long, ctypes.c_int, P, P]
    handle.vd_map.restype = None
    n_in, n_out = function.n_in(), function.n_out()

    def evaluate(*arrays, threads=None):
        arrays = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in arrays])
        M = arrays[0].size
        Mp = -(-M // width) * width
        inputs = [_pad(a.reshape(1, M), Mp) for a in arrays]
        outputs = [np.empty((1, Mp)) for _ in range(n_out)]
        in_pointers = (ctypes.c_void_p * n_in)(*[a.ctypes.data for a in inputs])
        out_pointers = (ctypes.c_void_p * n_out)(*[o.ctypes.data for o in outputs])
        handle.vd_map(Mp, _threads(threads, Mp, width), ctypes.cast(in_pointers, P),
                      ctypes.cast(out_pointers, P))
        return tuple(o[0, :M] for o in outputs)
    return evaluate


# --------------------------------------------------------------------------------------------
# the integrator


class CompiledIntegrator:
    """One model's compiled step (method, warm start): :meth:`step` advances every case once,
    :meth:`run` takes every step of a known input sequence in one call."""

    def __init__(self, model, method="ros2", warm=False, compiler=None, width=None):
        start = time.perf_counter()
        try:
            first, later, theta, values, nl = step_functions(model, method, warm)
        except CompiledUnavailable:
            raise
        except Exception as error:  # noqa: BLE001 - a model that is not symbolic
            raise CompiledUnavailable(f"the model's equations cannot be evaluated on CasADi "
                                      f"symbols: {type(error).__name__}: {error}") from None
        self.symbolic_time_s = time.perf_counter() - start
        self.library = build(first, later, nl, compiler, width)
        self.n_states, self.n_inputs, self.n_loads = first.size1_in(0), first.size1_in(1), nl
        self.theta_values = values           # (p, M) or None
        self.warm = nl > 0
        self.method = method

    _build_reported = False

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
    """True when :func:`integrator` has this model's step ready (no build left to pay)."""
    cache = model.__dict__.get("_compiled_integrators", {})
    width = None if cases is None else lanes_for(cases)
    return any(key[:2] == (method, bool(warm)) and (cases is None or key[3] == width)
               for key in cache)


def integrator(model, method="ros2", warm=False, compiler=None,
               cases=None) -> CompiledIntegrator:
    """The model's compiled integrator for batches of ``cases`` (kept on the model: built once
    per method, warm start and lanes; the library itself is cached on disk).
    CompiledUnavailable if it cannot be had."""
    cache = model.__dict__.setdefault("_compiled_integrators", {})
    width = None if cases is None else lanes_for(cases)
    key = (method, bool(warm), compiler or find_compiler(), width)
    if key not in cache:
        cache[key] = CompiledIntegrator(model, method, warm, compiler, width)
    return cache[key]


__all__ = ["CompiledUnavailable", "CompiledIntegrator", "integrator", "find_compiler",
           "cache_directory", "step_functions", "symbolic_model", "library_source",
           "compile_map", "is_loaded"]
