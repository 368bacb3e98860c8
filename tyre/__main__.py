"""Command line of the tyre package.

    python -m tyre fit DATA.csv --out MY_TYRE.toml [--plot FIT.png] [--name NAME]
                       [--shape-factors fit|paper] [--shifts refined|paper]
                       [--missing-from TYRE] [--ignore COLUMN ...]
                       [--loss soft_l1|huber|linear] [--units paper|si] [--quiet]

``fit`` fits the 1987 Magic Formula (Bakker, Nyborg & Pacejka, SAE 870421) to measurements in CSV
(columns: see :data:`tyre.fit.COLUMNS`), prints the per-curve fits (Table 1), the load and camber
laws (Tables 2, 3) with standard errors, the fit quality and warnings, and writes a coefficient
file that ``tyre.load`` reads. Bad input ends with a one-line reason on stderr and exit status 1
(2 for a bad command line).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from tyre.errors import TyreError


def _fit(args) -> int:
    from tyre import coefficients, fit

    if not args.out.lower().endswith(".toml"):
        raise TyreError(f"--out {args.out!r}: expected a .toml path")
    data = fit.read_csv(args.data, ignore=args.ignore)
    name = args.name or Path(args.out).stem
    result = fit.fit_tyre(data, name=name,
                          shape_factors="paper" if args.shape_factors == "paper" else None,
                          loss=args.loss, missing_from=args.missing_from,
                          refine_shifts=args.shifts == "refined")
    units = coefficients.SI_UNITS if args.units == "si" else None
    path = result.write(args.out, units)
    coefficients.read(path)  # what tyre.load will do: fail here, not in the user's next step
    if not args.quiet:
        print(result.summary())
    if args.plot:
        fit.plot(result, args.plot)
        if not args.quiet:
            print(f"\nplot: {args.plot}")
    print(f"wrote {path} ({len(result.curves)} curves fitted, "
          f"{len(result.warnings)} warnings)")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tyre",
                                     description="Tools for the 1987 Magic Formula tyre model.")
    commands = parser.add_subparsers(dest="command", required=True)
    p = commands.add_parser("fit", help="fit the 1987 Magic Formula to measured data (CSV)",
                            description=__doc__.split("\n\n")[2],
                            formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("data", help="CSV with a header: alpha_rad|alpha_deg, kappa|kappa_percent, "
                                "fz_n|fz_kn, gamma_rad|gamma_deg, fx_n, fy_n, mz_nm (or _kn, _knm)")
    p.add_argument("--out", required=True, help="coefficient file to write (.toml)")
    p.add_argument("--plot", help="PNG of measured points against fitted curves")
    p.add_argument("--name", help="name of the tyre in the file (default: the file's stem)")
    p.add_argument("--shape-factors", choices=("fit", "paper"), default="fit",
                   help="fit C per characteristic (default) or hold the paper's 1.30, 2.40, 1.65 "
                        "(eq. 9) in the load laws")
    p.add_argument("--shifts", choices=("refined", "paper"), default="refined",
                   help="zero-camber shifts removed from the data: refined with the load laws "
                        "(default) or held at the per-curve fits (the paper's procedure)")
    p.add_argument("--missing-from", metavar="TYRE",
                   help="take characteristics the data lack from this tyre (name or .toml)")
    p.add_argument("--ignore", action="append", default=[], metavar="COLUMN",
                   help="a CSV column to ignore (repeatable)")
    p.add_argument("--loss", choices=("soft_l1", "huber", "linear"), default="soft_l1",
                   help="least-squares loss (default soft_l1, robust to outliers)")
    p.add_argument("--units", choices=("paper", "si"), default="paper",
                   help="units of the written file: the paper's kN, deg, percent (default) or SI")
    p.add_argument("--quiet", action="store_true", help="print only the last line")
    p.set_defaults(run=_fit)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except TyreError as error:
        print(f"tyre {args.command}: error: " + " ".join(str(error).split()), file=sys.stderr)
        return 1
    except OSError as error:
        print(f"tyre {args.command}: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
