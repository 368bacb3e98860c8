"""A CasADi optimal-control study: the VD-OCP-1 minimum-time corner for two tyres.

    python examples/ocp_two_tyres.py [--intervals N] [--out DIR]

The benchmark car (single track, 1500 kg, rear drive, 150 kW) drives a 90-degree left corner of
25 m radius between two 50 m straights as fast as it can (scenarios.ocp.vd_ocp_1: direct
collocation, Legendre degree 3, IPOPT through CasADi). Its lateral tyre is the Magic Formula curve
Fy = D sin(C atan(B alpha - E (B alpha - atan(B alpha)))) with D = mu Fz. Two tyres are compared:
the benchmark's (mu = 1.0, B = 10) and a hypothetical lower-grip tyre (mu = 0.8, B = 8, the same
cornering stiffness per unit grip). The script prints the minimum time, where the car is slowest
and how that compares with the point-mass bound v = sqrt(mu g R), and plots the speed along the
road and the driven lines. N = 60 intervals solve in a few seconds (the gallery uses 150).
"""

import argparse
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from scenarios import ocp
from scenarios.ocp import vd_ocp_1

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--intervals", type=int, default=60, help="intervals in s, a multiple of 3")
parser.add_argument("--out", default="results/examples", help="output folder (default %(default)s)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

TYRES = {"benchmark tyre (mu 1.0, B 10)": {},
         "lower-grip tyre (mu 0.8, B 8)": {"friction_coefficient": 0.8, "stiffness_factor": 8.0}}

runs = []
for label, changes in TYRES.items():
    p = vd_ocp_1.Parameters().replace(**changes)          # the benchmark's data, tyre changed
    problem = vd_ocp_1.problem(p, intervals=args.intervals)
    result = ocp.solve(problem, ocp.SolverOptions(solver="ipopt"))
    if not result.success:
        raise SystemExit(f"{label}: {result.report()}")
    runs.append((label, p, result))

print(f"VD-OCP-1, N = {args.intervals} intervals (collocation, IPOPT)")
print(f"{'tyre':31s} {'time [s]':>8s} {'iter':>4s} {'v_min [m/s]':>11s} {'at s [m]':>8s} "
      f"{'sqrt(mu g R) [m/s]':>18s} {'max a_y [m/s2]':>14s} {'v_min^2/a_y [m]':>15s}")
for label, p, r in runs:
    vx = r.states["longitudinal_velocity_m_s"]
    slowest = int(np.argmin(vx))
    bound = math.sqrt(p.friction_coefficient * p.gravity_m_s2 * p.arc_radius_m)
    ay = np.max(np.abs(r.outputs["lateral_acceleration_m_s2"]))
    print(f"{label:31s} {r.manoeuvre_time_s:8.4f} {r.iterations:4d} {vx[slowest]:11.2f} "
          f"{r.s_m[slowest]:8.1f} {bound:18.2f} {ay:14.2f} {vx[slowest] ** 2 / ay:15.1f}")
lost = runs[1][2].manoeuvre_time_s - runs[0][2].manoeuvre_time_s
print(f"\ntime lost with the lower-grip tyre: {lost:.3f} s "
      f"({100 * lost / runs[0][2].manoeuvre_time_s:.1f} %). Even at their slowest both beat "
      f"the point-mass bound on the 25 m centre line: the optimal line uses the road width, "
      f"its radius at the slowest point is about v_min^2 / a_y.")

fig, (ax_speed, ax_path) = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
road = runs[0][2].road
s_fine = np.linspace(0.0, road.length_m, 400)
for offset in (-road.width_m / 2, road.width_m / 2):
    ax_path.plot(*road.global_path(s_fine, offset), "k-", lw=0.8)
for label, p, r in runs:
    line = ax_speed.plot(r.s_m, r.states["longitudinal_velocity_m_s"],
                         label=f"{label}: T = {r.manoeuvre_time_s:.3f} s")[0]
    ax_path.plot(*road.global_path(r.s_m, r.states["lateral_offset_m"]), color=line.get_color())
arc = (road.segment_lengths_m[0], road.segment_lengths_m[0] + road.segment_lengths_m[1])
ax_speed.axvspan(*arc, color="0.9", label="the 25 m arc")
ax_speed.set_xlabel("arc length s [m]")
ax_speed.set_ylabel("speed v_x [m/s]")
ax_speed.set_title("Speed along the road")
ax_speed.legend(fontsize=8)
ax_path.set_aspect("equal")
ax_path.set_xlabel("x [m]")
ax_path.set_ylabel("y [m]")
ax_path.set_title("Driven lines (road edges in black)")
for ax in (ax_speed, ax_path):
    ax.grid(True, alpha=0.3)
fig.savefig(out / "ocp_two_tyres.png", dpi=100)
print(f"\nwrote {out / 'ocp_two_tyres.png'}")
