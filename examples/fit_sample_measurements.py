"""Fitting the 1987 Magic Formula to measured data: the shipped sample measurements, the fit's
quality, a coefficient file, and the fitted tyre against the tyre the data came from.

    python examples/fit_sample_measurements.py [--csv FILE.csv] [--out DIR]

tyre/data/sample_measurements.csv holds noisy steady-state rig data (pure side slip at three loads
and three cambers, pure longitudinal slip, combined slip) made from the shipped MF 6.1 sample tyre,
so the fitted 1987 tyre can be compared with the truth. ``tyre.fit.fit_tyre`` runs the paper's
three steps (per-curve fits, load and camber laws, combined slip); the result is written as a
coefficient file that ``tyre.load`` reads back, and plotted against the measured points.
Same as the command line: ``python -m tyre fit tyre/data/sample_measurements.csv --out DIR/x.toml``.
"""

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import tyre
import tyre.fit
import tyre.plots

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--csv", default=str(tyre.DATA / "sample_measurements.csv"),
                    help="measurements CSV (default: the shipped sample)")
parser.add_argument("--out", default="results/examples", help="output folder (default %(default)s)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# 1. read the measurements (alpha, kappa, Fz, gamma -> Fx, Fy, Mz; the file states its signs)
data = tyre.fit.read_csv(args.csv)
loads = ", ".join(f"{fz:.0f}" for fz in sorted(set(np.round(data.fz_n))))
print(f"{len(data.fz_n)} measured points at loads {loads} N")

# 2. fit: per-curve B, C, D, E, Sh, Sv (Table 1), then the load and camber laws (Tables 2, 3)
fit = tyre.fit.fit_tyre(data, name="fitted_sample")
# quality: rms residual of the laws over each curve's peak. Mz fits worst: the 1987 aligning torque
# is one Magic Formula curve, MF 6.1's (the data's source) a trail times Fy plus a residual torque
print("\nfit quality (rms residual / peak of each curve, over all curves of a characteristic):")
for quantity, law in fit.laws.items():
    print(f"  {quantity:16s} {100 * law.rms_share_of_peak:5.2f} % over {len(law.curves)} curves")
print(f"  {len(fit.warnings)} warnings on poorly determined coefficients (fit.warnings), e.g.:")
print("  ", fit.warnings[-1] if fit.warnings else "none")

# 3. the coefficient file, read back as a tyre
path = fit.write(out / "fitted_sample.toml")
fitted = tyre.load(path)
truth = tyre.load("MagicFormula61_Parameters")    # the tyre the sample was generated from

# 4. what a vehicle model sees: cornering stiffness and peak side force per load
print("\n  load [N]   cornering stiffness [kN/rad]     peak side force [kN]")
print("             fitted   MF 6.1 source          fitted   MF 6.1 source")
for fz in (3376.0, 6752.0, 10128.0):
    print(f"  {fz:7.0f}    {fitted.cornering_stiffness(fz) / 1e3:6.1f}   "
          f"{truth.cornering_stiffness(fz) / 1e3:6.1f}               "
          f"{fitted.peak_side_force(fz) / 1e3:5.2f}    {truth.peak_side_force(fz) / 1e3:5.2f}")

# 5. measured points against the fitted curves (tyre.fit's own figure), and the two tyres overlaid
figure_path = fit.plot(out / "fit_sample_measurements_points.png")
fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
tyre.plots.pure_slip(fitted, loads_n=(3376.0, 6752.0, 10128.0), ax=axes, label="fitted 1987")
tyre.plots.pure_slip(truth, loads_n=(3376.0, 6752.0, 10128.0), ax=axes, label="MF 6.1 source",
                     linestyle="--")
fig.suptitle("The fitted 1987 tyre (solid) against the tyre the measurements came from (dashed)")
fig.savefig(out / "fit_sample_measurements.png", dpi=100)
print(f"\nwrote {path}, {figure_path} and {out / 'fit_sample_measurements.png'}")
