"""The Magic Formula tyre model of Bakker, Nyborg & Pacejka (1987) and its later versions.

    import tyre
    t = tyre.load("bakker1987")
    t.fy0(alpha, fz, gamma)             # N; alpha in rad, fz in N, gamma in rad
    fx, fy, mz = t.forces(kappa, alpha, fz, gamma)

Every tyre is a :class:`tyre.Tyre` (:mod:`tyre.base`: the one interface the other packages use);
the data file's template key picks its class (:mod:`tyre.registry`).
"""

from __future__ import annotations

from pathlib import Path
from os import PathLike

from tyre.errors import TyreError
from tyre.base import CHARACTERISTICS, Tyre
from tyre.model import EllipseTyre, MF87Tyre
from tyre.mf6_tyre import MF6Tyre
from tyre import coefficients, derived, per_load, registry, typifying
from tyre.typifying import CharacteristicQuantities, hypothetical

__all__ = ["TyreError", "Tyre", "MF87Tyre", "EllipseTyre", "MF6Tyre", "CHARACTERISTICS", "load",
           "shipped", "coefficients", "derived", "registry", "typifying", "hypothetical",
           "CharacteristicQuantities", "per_load_fits"]

DATA = Path(__file__).parent / "data"


def shipped() -> list[str]:
    """Names of the coefficient sets that ship with the package."""
    names = [p.stem for p in DATA.glob("*.toml") if not p.stem.endswith("_table1")]
    return sorted(names + [p.stem for p in DATA.glob("*.tir")])


def load(name_or_path: str | PathLike[str]) -> Tyre:
    """A shipped tyre by name (``"bakker1987"``) or a data file by path: a TOML coefficient file
    or a .tir property file, read by the class its template key names (:mod:`tyre.registry`)."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == "":
        for suffix in (".toml", ".tir"):
            if (DATA / f"{text}{suffix}").exists():
                path = DATA / f"{text}{suffix}"
                break
    if path.suffix.lower() not in (".toml", ".tir"):
        raise TyreError(f"{text!r} is neither a shipped tyre ({', '.join(shipped())}) nor a .toml "
                        f"coefficient file nor a .tir property file")
    return registry.read(path)


def per_load_fits(name_or_path: str | PathLike[str]) -> "per_load.PerLoadFits":
    """Per-load fits (the paper's Table 1) by shipped name ("bakker1987_table1") or .toml path."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == "" and (DATA / f"{text}.toml").exists():
        path = DATA / f"{text}.toml"
    if path.suffix.lower() != ".toml":
        raise TyreError(f"{text!r} is neither a shipped per-load fit table nor a .toml file")
    return per_load.read(path)
