"""MF 6.1 (.tir) against the 1987 model: time per combined-slip point, 10^6 points, one run.

    ./run bench tir

Then the slip-for-force inversion of the .tir tyre (tyre.base.Tyre.slip_ratio_for_force, the
single-track model's longitudinal command): the shorter way (linear-stiffness start, stopped when
settled) against the fixed 12 safeguarded Newton steps from zero slip, same answers (largest
difference printed), on floats, on arrays and in a single-track step steer on the .tir tyres.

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
    slip_inversion()


def slip_inversion():
    from tyre import backend
    import vehicle
    t = tyre.load("MagicFormula61_Parameters")
    rng = np.random.default_rng(5)
    fz = rng.uniform(1500.0, 7000.0, 2000)
    peak = np.array([t.peak_longitudinal_force(f) for f in fz])
    target = rng.uniform(-0.95, 0.95, fz.size) * peak        # reachable commands
    fixed = type(t)._slip_ratio_fast

    def old_way(self, fx, load, bk, steps):
        return self._slip_ratio_newton(fx, load, bk, steps)

    rows = []
    for label, run in (
            ("floats (2000 calls)", lambda: [t.slip_ratio_for_force(float(a), float(b))
                                             for a, b in zip(target, fz)]),
            ("array of 2000", lambda: t.slip_ratio_for_force(target, fz))):
        new_time = _best(run)
        new = np.array(run(), dtype=float)
        type(t)._slip_ratio_fast = old_way
        try:
            old_time = _best(run)
            old = np.array(run(), dtype=float)
        finally:
            type(t)._slip_ratio_fast = fixed
        rows.append((label, old_time, new_time, float(np.max(np.abs(new - old)))))
    p = vehicle.load("midsize_sedan").with_tyres(front=t, rear=t)
    m = vehicle.single_track(p)
    x0, u0 = m.straight_running(25.0)
    force = m.longitudinal_command(u0)
    M = 4
    X0 = np.repeat(x0[:, None], M, axis=1)
    before, after = m.control(np.zeros(M), np.full(M, force)), m.control(
        np.linspace(0.01, 0.03, M), np.full(M, force))

    def manoeuvre():
        return vehicle.simulate_batch(m, X0, 1.0, 0.005, lambda tk, X: after if tk >= 0.2
                                      else before, backend="numpy").final_state
    new_time = _best(manoeuvre)
    new = manoeuvre()
    type(t)._slip_ratio_fast = old_way
    try:
        old_time = _best(manoeuvre)
        old = manoeuvre()
    finally:
        type(t)._slip_ratio_fast = fixed
    rows.append(("single-track step steer, M=4, 1 s", old_time, new_time,
                 float(np.max(np.abs(new - old) / (np.abs(old) + 1e-3)))))
    print("\nslip-for-force inversion of the .tir tyre: fixed 12 steps vs settled start")
    print(f"{'case':<36}{'12 steps [s]':>14}{'now [s]':>10}{'ratio now/12':>14}"
          f"{'max difference':>16}")
    for label, old_time, new_time, diff in rows:
        print(f"{label:<36}{old_time:>14.4f}{new_time:>10.4f}{new_time / old_time:>14.2f}"
              f"{diff:>16.1e}")


if __name__ == "__main__":
    main()
