"""Per-load Magic Formula fits (the paper's Table 1): one curve per characteristic and load.

    fits = tyre.per_load_fits("bakker1987_table1")          # or a .toml path
    fits.loads_n("side_force")                               # (2000.0, 4000.0, 6000.0, 8000.0)
    fits.get("side_force", 4000.0)                           # PerLoadFit in SI
    fits.evaluate("side_force", 4000.0, alpha)               # N, alpha in rad

The file format is documented at the top of tyre/data/bakker1987_table1.toml. A file stores its
own units; :func:`read` converts once to SI: load N, slip angle rad, slip ratio 1 (negative in
braking), force N, moment N m; B per rad or per unit slip ratio, stiffness N/rad, N m/rad or N.
"""

from __future__ import annotations

from tyre.coefficients import _number
from tyre.files import read_toml

from dataclasses import dataclass
from pathlib import Path

from tyre import backend as _backend
from tyre.coefficients import _UNITS
from tyre.errors import TyreError
from tyre.magic_formula import curve

CHARACTERISTICS = ("side_force", "aligning_torque", "brake_force")
_KEYS = ("load", "B", "C", "D", "E", "Sh", "Sv", "BCD")
_UNIT_KEYS = ("load", "slip_angle", "slip_ratio", "force", "moment")
# relative tolerance when looking up a load: 2 kN must find the row printed as 2
_LOAD_MATCH_RELATIVE = 1e-9


@dataclass(frozen=True)
class PerLoadFit:
    """One fitted curve (eq. 5) in SI.

    characteristic: "side_force" | "aligning_torque" | "brake_force"; load_n [N]; B [1/rad or 1/1];
    C, E [1]; D, Sv [N or N m]; Sh [rad or 1]; stiffness_printed: the BCD column as printed,
    converted to SI (N/rad, N m/rad, N per unit slip ratio), which may differ from B*C*D where the
    source has a misprint (see the data file).
    """

    characteristic: str
    load_n: float
    B: float
    C: float
    D: float
    E: float
    Sh: float
    Sv: float
    stiffness_printed: float

    @property
    def stiffness(self) -> float:
        """B C D [N/rad, N m/rad or N per unit slip ratio]: the slope at X = -Sh."""
        return self.B * self.C * self.D

    def evaluate(self, slip):
        """Y(slip) [N or N m]; slip in rad (side_force, aligning_torque) or as a ratio."""
        return curve(slip, self.B, self.C, self.D, self.E, self.Sh, self.Sv,
                     _backend.select(slip))


@dataclass(frozen=True)
class PerLoadFits:
    """A table of per-load fits: ``fits[characteristic]`` is a tuple sorted by load."""

    name: str
    description: str
    source: str
    fits: dict

    def loads_n(self, characteristic: str) -> tuple[float, ...]:
        return tuple(f.load_n for f in self._rows(characteristic))

    def get(self, characteristic: str, fz) -> PerLoadFit:
        """The fit at wheel load fz [N]; TyreError if that load is not in the table."""
        rows = self._rows(characteristic)
        try:
            fz = float(fz)
        except (TypeError, ValueError):
            raise TyreError(f"wheel load fz = {fz!r}; expected a number in N") from None
        for row in rows:
            if abs(row.load_n - fz) <= _LOAD_MATCH_RELATIVE * row.load_n:
                return row
        raise TyreError(f"{self.name}: no {characteristic} fit at fz = {fz!r} N; the table has "
                        f"loads {[r.load_n for r in rows]} N")

    def evaluate(self, characteristic: str, fz, slip):
        """Y [N or N m] of the fit at load fz [N] (one of the table's) and slip (rad or ratio)."""
        return self.get(characteristic, fz).evaluate(slip)

    def _rows(self, characteristic):
        if characteristic not in self.fits:
            raise TyreError(f"{self.name}: unknown characteristic {characteristic!r}; expected "
                            f"one of {list(self.fits)}")
        return self.fits[characteristic]


def from_dict(data: dict, where: str = "<dict>") -> PerLoadFits:
    template = data.get("template")
    if template != "MF87_PER_LOAD":
        raise TyreError(f"{where}: template = {template!r}; expected \"MF87_PER_LOAD\"")
    known = {"template", "name", "description", "source", "units", *CHARACTERISTICS}
    for key in data:
        if key not in known:
            raise TyreError(f"{where}: unknown key {key!r}; expected one of {sorted(known)}")
    units = data.get("units")
    if not isinstance(units, dict):
        raise TyreError(f"{where}: missing table [units] (keys {list(_UNIT_KEYS)})")
    scale = {}
    for key in units:
        if key not in _UNIT_KEYS:
            raise TyreError(f"{where}: [units] has unknown key {key!r}; expected {list(_UNIT_KEYS)}")
    for key in _UNIT_KEYS:
        if key not in units:
            raise TyreError(f"{where}: [units] is missing {key}")
        if units[key] not in _UNITS[key]:
            raise TyreError(f"{where}: [units] {key} = {units[key]!r} is not known; expected one "
                            f"of {sorted(_UNITS[key])}")
        scale[key] = _UNITS[key][units[key]]
    fits = {}
    for kind in CHARACTERISTICS:
        rows = data.get(kind)
        if not isinstance(rows, list) or not rows:
            raise TyreError(f"{where}: missing [[{kind}]] tables")
        slip = scale["slip_ratio"] if kind == "brake_force" else scale["slip_angle"]
        out = scale["moment"] if kind == "aligning_torque" else scale["force"]
        parsed = []
        for i, row in enumerate(rows):
            label = f"[[{kind}]] #{i + 1}"
            for key in row:
                if key not in _KEYS:
                    raise TyreError(f"{where}: {label} has unknown key {key!r}; expected {list(_KEYS)}")
            v = {}
            for key in _KEYS:
                if key not in row:
                    raise TyreError(f"{where}: {label} is missing {key}")
                v[key] = _number(row[key], where, f"{label} {key}")
            if not v["load"] > 0:
                raise TyreError(f"{where}: {label} load = {v['load']}; expected > 0")
            parsed.append(PerLoadFit(kind, v["load"] * scale["load"], v["B"] / slip, v["C"],
                                     v["D"] * out, v["E"], v["Sh"] * slip, v["Sv"] * out,
                                     v["BCD"] * out / slip))
        fits[kind] = tuple(sorted(parsed, key=lambda f: f.load_n))
    return PerLoadFits(str(data.get("name", Path(where).stem)), str(data.get("description", "")),
                       str(data.get("source", "")), fits)


def read(path) -> PerLoadFits:
    path = Path(path)
    data = read_toml(path, TyreError, "per-load fit file")
    return from_dict(data, str(path))
