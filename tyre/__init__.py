"""The Magic Formula tyre model of Bakker, Nyborg & Pacejka (1987) and its later versions.

    import tyre
    t = tyre.load("bakker1987")
    t.fy0(alpha, fz, gamma)             # N; alpha in rad, fz in N, gamma in rad
    fx, fy, mz = t.forces(kappa, alpha, fz, gamma)
"""

from __future__ import annotations

from pathlib import Path

from tyre.errors import TyreError
from tyre.model import EllipseTyre, MF87Tyre, Tyre
from tyre import coefficients, derived, per_load
from tyre.hypothetical import CharacteristicQuantities, hypothetical

__all__ = ["TyreError", "Tyre", "MF87Tyre", "EllipseTyre", "load", "shipped", "coefficients",
           "derived", "hypothetical", "CharacteristicQuantities", "per_load_fits"]

DATA = Path(__file__).parent / "data"


def shipped() -> list[str]:
    """Names of the coefficient sets that ship with the package."""
    names = [p.stem for p in DATA.glob("*.toml") if not p.stem.endswith("_table1")]
    return sorted(names + [p.stem for p in DATA.glob("*.tir")])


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
    if path.suffix == "" and (DATA / f"{text}.tir").exists():  # shipped .tir samples (issue 8)
        path = DATA / f"{text}.tir"
    if path.suffix.lower() == ".tir":  # MF 5.2/6.1/6.2 property file: tyre.mf6_tyre
        from tyre.mf6_tyre import MF6Tyre
        if not path.exists():
            raise TyreError(f"{path}: no such tyre property file")
        return MF6Tyre.read(path)
    raise TyreError(f"{text!r} is neither a shipped tyre ({', '.join(shipped())}) nor a .toml "
                    f"coefficient file nor a .tir property file")


def per_load_fits(name_or_path) -> "per_load.PerLoadFits":
    """Per-load fits (the paper's Table 1) by shipped name ("bakker1987_table1") or .toml path."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == "" and (DATA / f"{text}.toml").exists():
        path = DATA / f"{text}.toml"
    if path.suffix.lower() != ".toml":
        raise TyreError(f"{text!r} is neither a shipped per-load fit table nor a .toml file")
    return per_load.read(path)
