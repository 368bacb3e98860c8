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
process or any other, load it at once (processes that need it at the same time take a file
lock: one compiles, the others load). :func:`integrator` reports the time spent generating and
compiling (``build_time_s``, 0 when loaded from the cache).

**Tyre batches.** A model whose tyres hold arrays of M coefficients (a sweep's hypothetical
tyres) is compiled with those coefficients that differ between the cases as inputs (the
others, and the vehicle's parameters, are constants of the source): one library serves every
sweep of the same quantities, and in a process the symbolic step is built once for all the
chunks of a sweep (models that differ only in those coefficients' values,
:func:`.codegen.structure_key`; about 1 s of CPU a chunk before).

**Where the time goes** (benchmarks/bench_compiled.py; CPU time of one thread, two-track ROS2
with warm-started loads, this 2-core AVX-512 machine): 8 lanes 1.9 us per case and step, scalar
code 7.4 us a step, numpy 8.4 us per case and step at M = 10 000. A profile of the 8-lane step:
31 % in libmvec's atan and tan (19 atan, 9 tan, 4 sqrt, 2 exp per tyre evaluation, 16 tyre
evaluations a step: the curve's arctan and the half-angle tangent of its sine), 30 % the
step's ~10 000 arithmetic operations, the rest the kernel's zeroing of fresh pages for the
kept histories and Python around the batch. -O3, FMA contraction
and -ffast-math change it by under 7 % (and fast-math would break the NaN tests); inline
Cephes atan/tan (two divisions each) were 35 % slower than libmvec; AVX2 (4 lanes) 1.5x slower;
the Python loop of a closed-loop controller costs within the noise at M >= 1000.

**Other equations on the same lanes.** :func:`compile_map` evaluates any CasADi SX function
of column inputs at M points: the steady states of a sweep's chunk (:mod:`.steady`:
``vehicle.steady_state.solve_batch(..., jacobian="compiled")``, the residual and its
forward differences in one call; the sweep's "auto" uses it from 1 000 cases a chunk), the
condensed optimal-control problem's interval functions (scenarios.ocp.condensed, W intervals at
once) and the tyre forces of the benchmark.

**Availability.** No C compiler (``VEHICLE_CC`` names one, ``VEHICLE_CC=none`` hides it: the
way tests simulate a machine without one), a model that cannot be evaluated symbolically, or a
failed build raise :class:`CompiledUnavailable` with the reason; ``simulate_batch(...,
backend="auto")`` then runs numpy and says why (a warning and ``result.backend_reason``).

Modules: :mod:`.machine` (compiler, cache directory, cores, lanes), :mod:`.codegen` (the step on
symbols and its C), :mod:`.build` (compile once, cache, load), :mod:`.integrator` (a batch's
steps on the library; compile_map) and :mod:`.steady` (the steady states' residual).
"""

from vehicle.compiled.build import _LOADED, FLAGS, Library, build, cached_library
from vehicle.compiled.codegen import (FORMAT_VERSION, GAMMA_ROS2, lane_function, library_source,
                                      map_source, step_functions, symbolic_model)
from vehicle.compiled.integrator import (SINGLE_CASE_LANES, CompiledIntegrator, compile_map,
                                         integrator, is_loaded, lanes_for)
from vehicle.compiled.steady import SteadyMap, steady_map
from vehicle.compiled.machine import (CACHE_ENV, COMPILER_ENV, THREADS_ENV, WIDTH_ENV,
                                      CompiledUnavailable, cache_directory, default_threads,
                                      find_compiler, machine_width)

__all__ = ["CompiledUnavailable", "CompiledIntegrator", "integrator", "find_compiler",
           "cache_directory", "step_functions", "symbolic_model", "library_source",
           "compile_map", "is_loaded", "default_threads", "lanes_for", "build", "Library",
           "cached_library", "lane_function", "map_source", "machine_width",
           "CACHE_ENV", "COMPILER_ENV", "THREADS_ENV", "WIDTH_ENV", "FLAGS", "FORMAT_VERSION",
           "GAMMA_ROS2", "SINGLE_CASE_LANES", "SteadyMap", "steady_map"]
