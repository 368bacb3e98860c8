"""``python -m scenarios sweep SPEC [--out DIR] [--scheduler ADDRESS] [--workers N]
[--backend auto|numpy|compiled]``.

SPEC is a TOML file (relative to the current folder) or the name of a shipped spec
(``cornering_stiffness_map``). The output goes to ``./results/sweeps/NAME`` of the current folder
unless ``--out`` says otherwise.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Sequence

from scenarios.errors import ScenarioError
from scenarios.validation import output_directory, scheduler_address
from scenarios.studies.sweep.engine import default_out, run
from scenarios.studies.sweep.plots import plot
from scenarios.studies.sweep.spec import load_spec, shipped_specs
from vehicle.simulate import BATCH_BACKENDS

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        print(f"error: usage error: {' '.join(message.split())}", file=sys.stderr)
        raise SystemExit(2)


def _parser(prog: str) -> argparse.ArgumentParser:
    from scenarios.registry import package_version
    parser = _Parser(prog=prog, description="Run or resume a parameter sweep (TOML spec).")
    parser.add_argument("--version", action="version",
                        version=f"magic-formula-vd {package_version()}")
    parser.add_argument("spec", help="sweep spec: a TOML file (format: "
                        "scenarios/studies/sweep/spec.py) or a shipped spec's name: "
                        + ", ".join(shipped_specs()))
    parser.add_argument("--out", help="output directory (default: ./results/sweeps/NAME of "
                        "the current folder)")
    parser.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://host:8786 "
                        "(needs pip install 'magic-formula-vd[dask]')")
    parser.add_argument("--workers", type=int, help="local worker processes (default: CPUs)")
    parser.add_argument("--backend", choices=BATCH_BACKENDS,
                        help="batch integration backend (overrides the spec's sweep.backend)")
    parser.add_argument("--plot", action="store_true", help="also write DIR/table.png")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def _known_errors():
    import tyre
    import vehicle
    return (ScenarioError, tyre.TyreError, vehicle.VehicleError)


def main(argv: Sequence[str] | None = None, prog: str = "python -m scenarios sweep") -> int:
    """python -m scenarios sweep SPEC [--out DIR] [--scheduler ADDRESS] [--workers N]
    [--backend B]"""
    try:
        args = _parser(prog).parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    try:
        spec = load_spec(args.spec)       # every field checked, vehicle and tyres resolved
        if args.backend is not None:
            spec = dataclasses.replace(spec, backend=args.backend)
        scheduler_address(args.scheduler)
        out = args.out if args.out is not None else default_out(spec)
        output_directory(out)
        table = run(spec, out,
                    scheduler=args.scheduler, workers=args.workers, progress=not args.quiet)
        if args.plot:
            import matplotlib.pyplot as plt
            plt.close(plot(table, table.path.with_suffix(".png")))
    except _known_errors() as error:
        print(f"error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ninterrupted: finished chunks are saved; run the same command to resume",
              file=sys.stderr)
        return 130
    failed = int(table.failed().sum())
    print(f"{table.path}: {len(table)} cases, {failed} failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
