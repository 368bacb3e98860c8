"""C source of the compiled path, generated from the model's own equations: the integrator step
on CasADi symbols (the numpy path's ROS2 / RK4 step, :mod:`vehicle.simulate`), then CasADi's C for
it rewritten statement by statement onto W lanes (GCC vector types, libmvec), with the drivers that
loop over the cases and the steps."""

from __future__ import annotations

import dataclasses
import math
import os
import re
import tempfile

import numpy as np

from tyre import backend as _backend

from vehicle.batch_linear import linear_solver
from vehicle.compiled.machine import CompiledUnavailable
from vehicle.errors import VehicleError

GAMMA_ROS2 = 1.0 + 1.0 / math.sqrt(2.0)
FORMAT_VERSION = "1"          # bump when the translation or the drivers change


# --------------------------------------------------------------------------------------------
# the symbolic model


def _options(model) -> dict:
    """The model's constructor options (:meth:`vehicle.model.Model.constructor_options`)."""
    try:
        return model.constructor_options()
    except VehicleError as error:
        raise CompiledUnavailable(f"{error}; cannot rebuild it with symbolic tyres") from error


def _rebuild(model, params):
    """The same model class with other parameters and the same options."""
    return type(model)(params, **_options(model))


def _tyre_coefficients(model):
    """[(axle, tyre, [(name, value, varies)])] per distinct tyre of a model whose tyres hold
    arrays: value a float where every case has the same, else the (M,) array."""
    p = model.params
    size = model.tyre_batch_size
    out, seen = [], set()
    for axle, t in (("front", p.tyre_front), ("rear", p.tyre_rear)):
        if id(t) in seen:
            continue
        seen.add(id(t))
        entries = []
        for name, value in zip(t.parameter_names, t.parameter_values()):
            array = np.asarray(value, dtype=float)
            if array.ndim == 0 or np.all(array == array.ravel()[0]):
                entries.append((name, float(array.ravel()[0]), False))
            else:
                entries.append((name, np.broadcast_to(array, (size,)), True))
        out.append((axle, t, entries))
    return out


def theta_values(model):
    """The (p, M) coefficients that differ between the cases (:func:`symbolic_model`'s theta),
    None for scalar tyres."""
    if not model.tyres_are_batch:
        return None
    values = [v for _, _, entries in _tyre_coefficients(model) for _, v, varies in entries
              if varies]
    return np.array(values) if values else np.zeros((0, model.tyre_batch_size))


def structure_key(model):
    """A key of everything the generated code of a model with batch tyres depends on — its
    class and options, the vehicle parameters, each tyre's kind and settings and its
    coefficients, those that differ between the cases marked, not valued — so that chunks of
    a sweep (the same quantities varied) share one symbolic step and library; None for scalar
    tyres (the model itself is the key) and for what is not a vehicle.model.Model."""
    from vehicle.model import Model
    if not isinstance(model, Model) or not model.tyres_are_batch:
        return None
    p = model.params
    fields = tuple((f.name, _settings(getattr(p, f.name))) for f in dataclasses.fields(p)
                   if f.name not in ("tyre_front", "tyre_rear") + _METADATA)
    tyres = []
    for axle, t, entries in _tyre_coefficients(model):
        blank = t.with_parameters([0.0] * len(entries))     # the settings, no coefficients
        settings = {k: v for k, v in vars(blank).items() if not k.startswith("_")}  # no caches
        tyres.append((axle, type(t).__module__, type(t).__qualname__, _settings(settings),
                      tuple((name, None if varies else value) for name, value, varies
                            in entries)))
    return (type(model).__module__, type(model).__qualname__, repr(_options(model)), fields,
            tuple(tyres), p.tyre_front is p.tyre_rear)


_METADATA = ("name", "description", "source", "sources")   # words, not equations


def _settings(value):
    """A value as nested tuples of reprs, its metadata fields left out."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return tuple((f.name, _settings(getattr(value, f.name)))
                     for f in dataclasses.fields(value) if f.name not in _METADATA)
    if isinstance(value, dict):
        return tuple((k, _settings(v)) for k, v in value.items() if k not in _METADATA)
    if isinstance(value, (list, tuple)):
        return tuple(_settings(v) for v in value)
    return repr(value)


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
    symbols, tyres = [], {}
    for axle, t, entries in _tyre_coefficients(model):
        values = []
        for name, value, varies in entries:
            if varies:
                symbols.append(ca.SX.sym(f"{axle}.{name}"))
            values.append(symbols[-1] if varies else value)
        tyres[id(t)] = t.with_parameters(values)
    params = p.with_tyres(front=tyres[id(p.tyre_front)], rear=tyres[id(p.tyre_rear)])
    theta = ca.vertcat(*symbols) if symbols else ca.SX(0, 1)
    return _rebuild(model, params), theta, theta_values(model)


def symbolically(what: str, build):
    """``build()``, which evaluates a model's equations on CasADi symbols; a model that cannot
    be (a numeric-only branch, an unsupported tyre) raises CompiledUnavailable naming ``what``
    and the reason."""
    try:
        return build()
    except CompiledUnavailable:
        raise
    except Exception as error:  # noqa: BLE001 - a model that is not symbolic
        raise CompiledUnavailable(f"{what} cannot be evaluated on CasADi symbols: "
                                  f"{type(error).__name__}: {error}") from None


def _entries_solver(entries, h):
    """The numpy path's solver of W = I - h J, on lists of SX scalars."""
    return linear_solver(entries, h)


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

