"""Tyre speed and memory: t.fy0 and t.forces per point against a plain inline numpy curve.

Targets (issue 2): fy0 within 1.3x of the inline expression, forces within 6x, both with an
array of slips and a scalar load; per-point loads are reported too. Times are the best of several
repeats, all measured in this run; memory is the tracemalloc peak divided by the number of points.
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np

import tyre

N = 1_000_000
REPEATS = 15  # interleaved; the minimum filters out the other users of the machine
TARGETS = {"fy0": 1.3, "forces": 6.0}


def _best(function, repeats=REPEATS):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def _peak_bytes(function):
    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def main():
    t = tyre.load("bakker1987")
    rng = np.random.default_rng(1)
    alpha = rng.uniform(-0.25, 0.25, N)
    kappa = rng.uniform(-0.3, 0.1, N)
    fz_points = rng.uniform(2000.0, 8000.0, N)
    fz = 4000.0
    # the pure-slip curve written inline, with this tyre's numbers at 4 kN
    from tyre import mf87
    B, C, D, E, _, _ = mf87.load_laws(t.coefficients.side_force, fz)

    def inline():
        bx = B * alpha
        return D * np.sin(C * np.arctan((1.0 - E) * bx + E * np.arctan(bx)))

    cases = {
        "inline numpy curve": inline,
        "fy0": lambda: t.fy0(alpha, fz),
        "forces": lambda: t.forces(kappa, alpha, fz),
        "fy0, per-point loads": lambda: t.fy0(alpha, fz_points),
        "forces, per-point loads": lambda: t.forces(kappa, alpha, fz_points),
        "forces, ellipse": lambda: t.with_combination("ellipse").forces(kappa, alpha, fz),
    }
    assert np.allclose(inline(), t.fy0(alpha, fz), rtol=1e-12, atol=1e-9)
    # interleave the repeats so that a noisy neighbour affects every case alike
    best = {name: float("inf") for name in cases}
    for _ in range(REPEATS):
        for name, function in cases.items():
            best[name] = min(best[name], _best(function, 1))
    reference = best["inline numpy curve"]
    print(f"{N:.0e} points, best of {REPEATS}; ratios to the inline numpy curve measured now")
    print(f"{'case':28s} {'ns/point':>9s} {'ratio':>7s} {'target':>7s} {'bytes/point':>12s}")
    for name, function in cases.items():
        ns = best[name] / N * 1e9
        ratio = best[name] / reference
        target = TARGETS.get(name)
        memory = _peak_bytes(function) / N
        verdict = "" if target is None else ("  ok" if ratio <= target else "  MISSED")
        print(f"{name:28s} {ns:9.1f} {ratio:7.2f} {target or '':>7} {memory:12.1f}{verdict}")


if __name__ == "__main__":
    main()
