"""Write docs/api.md, the API reference, from the packages' own docstrings and signatures.

    python docs/build_api.py            # rewrite docs/api.md
    python docs/build_api.py --out FILE # somewhere else (the tests do that)

The public interface is what each module lists in ``__all__`` (the packages ``tyre``, ``vehicle``,
``scenarios`` and the modules named in MODULES below). For every name: its signature and the first
paragraph of its docstring; for a class, its public methods and properties too. Only the standard
library is used, so it runs wherever the project is installed.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import sys
from pathlib import Path

MODULES = (
    ("tyre", "Tyres: load a shipped set or a file, evaluate forces"),
    ("tyre.mfeval", "MFeval-compatible entry point (ISO-W signs, MFeval's columns)"),
    ("tyre.plots", "Tyre characteristic plots (every function takes ax=)"),
    ("tyre.derived", None),
    ("tyre.typifying", None),
    ("vehicle", "Vehicle parameters and models, simulation, linearisation"),
    ("vehicle.frames", "Simulation results as pandas / xarray tables"),
    ("vehicle.plots", "Simulation and batch results drawn into matplotlib axes (ax=)"),
    ("vehicle.steady_state", None),
    ("vehicle.linearize", None),
    ("scenarios", "Scenarios: run a manoeuvre, its metrics, CSV/JSON/PNG"),
    ("scenarios.registry", None),
    ("scenarios.studies.sweep", "Parameter sweeps (TOML spec in, one table out)"),
    ("scenarios.studies.sweep.table", None),
)


def first_paragraph(obj) -> str:
    doc = inspect.getdoc(obj) or ""
    paragraph = doc.split("\n\n", 1)[0].strip()
    return " ".join(line.strip() for line in paragraph.splitlines())


def signature(obj) -> str:
    try:
        text = str(inspect.signature(obj))
    except (TypeError, ValueError):
        return ""
    return text if len(text) < 160 else text[:157] + "...)"


def _members(cls):
    out = []
    for name, member in sorted(vars(cls).items()):
        if name.startswith("_"):
            continue
        if isinstance(member, property):
            out.append((name, "property", member.fget))
        elif isinstance(member, (staticmethod, classmethod)):
            out.append((name, "method", member.__func__))
        elif inspect.isfunction(member):
            out.append((name, "method", member))
    return out


def document(module_name: str, title: str | None) -> list[str]:
    module = importlib.import_module(module_name)
    lines = [f"## `{module_name}`" + (f" — {title}" if title else ""), ""]
    summary = first_paragraph(module)
    if summary:
        lines += [summary, ""]
    names = list(getattr(module, "__all__", ()))
    if not names:
        return lines + ["(no `__all__`)", ""]
    for name in names:
        obj = getattr(module, name, None)
        if obj is None:
            lines.append(f"- `{name}` — *listed in `__all__` but missing*")
            continue
        if inspect.ismodule(obj):
            lines.append(f"- `{name}` (module `{obj.__name__}`) — {first_paragraph(obj)}")
        elif inspect.isclass(obj):
            lines.append(f"- **class** `{name}{signature(obj)}` — {first_paragraph(obj)}")
            for member, kind, function in _members(obj):
                text = first_paragraph(function)
                sig = "" if kind == "property" else signature(function)
                lines.append(f"    - `{member}{sig}`" + (f" — {text}" if text else ""))
        elif callable(obj):
            lines.append(f"- `{name}{signature(obj)}` — {first_paragraph(obj)}")
        else:
            value = repr(obj)
            lines.append(f"- `{name}` = `{value if len(value) < 80 else value[:77] + '...'}`")
    return lines + [""]


def build() -> str:
    lines = ["# API reference", "",
             "Generated from the docstrings by `python docs/build_api.py` (do not edit by hand; "
             "rerun it after changing a public interface). Conventions (units, signs, ISO-W): "
             "[conventions.md](conventions.md); where each equation lives: "
             "[architecture.md](architecture.md); the design: [design.md](design.md).", ""]
    for module_name, title in MODULES:
        lines += document(module_name, title)
    return "\n".join(lines).rstrip() + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Write the API reference (docs/api.md).")
    parser.add_argument("--out", default=str(Path(__file__).resolve().parent / "api.md"))
    args = parser.parse_args(argv)
    Path(args.out).write_text(build(), encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
