"""MF 6.1 (.tir) against the 1987 model: time per combined-slip point, 10^6 points, one run.

    ./run bench tir

Both tyres evaluate ``forces(kappa, alpha, fz, gamma)`` (checked: input validation and, for the
.tir tyre, the range report) and ``forces_unchecked`` on the same 10^6 random combined-slip points
(numpy backend); the ratio MF 6.1 / 1987 is printed, each time the best of a few repetitions.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

import tyre

POINTS = 1_000_000
REPEATS = 3


def _best(function, *args):
    best = np.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        function(*args)
        best = min(best, time.perf_counter() - start)
    return best


def main():
    rng = np.random.default_rng(61)
    kappa = rng.uniform(-0.3, 0.3, POINTS)
    alpha = rng.uniform(-0.2, 0.2, POINTS)
    fz = rng.uniform(2000.0, 8000.0, POINTS)
    gamma = rng.uniform(-0.05, 0.05, POINTS)
    paper = tyre.load("bakker1987")
    mf61 = tyre.load("MagicFormula61_Parameters")
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # the points are inside the file's ranges: no reports
        for method in ("forces", "forces_unchecked"):
            t87 = _best(getattr(paper, method), kappa, alpha, fz, gamma)
            t61 = _best(getattr(mf61, method), kappa, alpha, fz, gamma)
            rows.append((method, t87, t61))
        # one vehicle's wheel: a scalar call on floats (the math backend)
        point = (-0.05, 0.03, 4000.0, 0.01)
        calls = 2000
        scalar = []
        for t in (paper, mf61):
            start = time.perf_counter()
            for _ in range(calls):
                t.forces_unchecked(*point)
            scalar.append((time.perf_counter() - start) / calls)
    print(f"combined slip, {POINTS:.0e} points, numpy, best of {REPEATS}")
    print(f"{'call':<18}{'1987 [ns/point]':>18}{'MF 6.1 [ns/point]':>20}{'ratio 6.1/1987':>16}")
    for label, t87, t61 in rows:
        print(f"{label:<18}{t87 / POINTS * 1e9:>18.1f}{t61 / POINTS * 1e9:>20.1f}"
              f"{t61 / t87:>16.2f}")
    print(f"{'scalar call':<18}{scalar[0] * 1e9:>18.0f}{scalar[1] * 1e9:>20.0f}"
          f"{scalar[1] / scalar[0]:>16.2f}   (ns per call, floats, forces_unchecked)")


if __name__ == "__main__":
    main()
