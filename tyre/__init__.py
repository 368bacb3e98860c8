"""The Magic Formula tyre model of Bakker, Nyborg & Pacejka (1987) and its later versions.

    import tyre
    t = tyre.load("bakker1987")
    t.fy0(alpha, fz, gamma)             # N; alpha in rad, fz in N, gamma in rad
    fx, fy, mz = t.forces(kappa, alpha, fz, gamma)
"""

from __future__ import annotations

from pathlib import Path

from tyre.errors import TyreError
from tyre.model import MF87Tyre, Tyre
from tyre import coefficients

__all__ = ["TyreError", "Tyre", "MF87Tyre", "load", "shipped", "coefficients"]

DATA = Path(__file__).parent / "data"


def shipped() -> list[str]:
    """Names of the coefficient sets that ship with the package."""
    return sorted(p.stem for p in DATA.glob("*.toml") if not p.stem.endswith("_table1"))


def load(name_or_path) -> Tyre:
    """A shipped tyre by name (``"bakker1987"``) or a coefficient file (.toml) by path."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == "" and (DATA / f"{text}.toml").exists():
        path = DATA / f"{text}.toml"
    if path.suffix.lower() == ".toml":
        if not path.exists():
            raise TyreError(f"{path}: no such coefficient file")
        return MF87Tyre(coefficients.read(path))
    raise TyreError(f"{text!r} is neither a shipped tyre ({', '.join(shipped())}) nor a .toml "
                    f"coefficient file")
