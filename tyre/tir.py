"""Reading and writing tyre property files (.tir, the TYDEX/ADAMS format of MF-Tyre and MFeval).

A .tir file is a sequence of sections::

    [MDI_HEADER]
    FILE_TYPE                =    'tir'
    $---------------------------------------------------------------- comment
    [UNITS]
    LENGTH                   =    'meter'
    ...
    [VERTICAL]
    FNOMIN                   =    6752           $Nominal wheel load
    ! a whole-line comment
    [SHAPE]
    {radial width}
     1.0    0.0

``KEY = value`` lines carry a number, a quoted string ('...' or "...") or a bare word; ``$`` and
``!`` start a comment anywhere outside quotes (the text after ``$`` on a value line is kept as that
key's description). A ``{...}`` line opens a table: the lines after it hold rows of numbers (the
obsolete [SHAPE] section of MF 5.2 files) and are kept as they are.

Units. The [UNITS] section (LENGTH, FORCE, ANGLE, MASS, TIME) is honoured: every *dimensional*
parameter listed in :data:`DIMENSIONS` (radii, loads, stiffnesses, pressures, speeds, masses,
inertias, the validity ranges, ...) is converted to SI once, on reading, so a :class:`TirFile`
always holds SI values and its ``units`` remember what the file said. The Magic Formula
coefficients themselves (P*, Q*, R*, S* and the scaling factors L*) are dimensionless by
construction of MF 5.2/6.x -- loads enter as Fz/FNOMIN, lengths as ratios to UNLOADED_RADIUS,
slip angles in radians (MF-Tyre/MF-Swift 6.1 and 6.2 equation manuals; Pacejka, "Tire and Vehicle
Dynamics", 3rd ed. 2012, sec. 4.3.2) -- and are never converted. A key that is neither in
DIMENSIONS nor a coefficient of the model is kept unconverted; when the file's units are not SI
such keys are listed in ``TirFile.unconverted``.

Errors raise :class:`tyre.TyreError` with the file name and line number. Unknown keys are kept
(and written back). :func:`write` writes a file that :func:`read` reads back to the same values
(SI units, [UNITS] rewritten to SI).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from tyre.errors import TyreError

# name of a unit as .tir files spell it -> its value in SI, per base dimension
UNIT_FACTORS = {
    "LENGTH": {"meter": 1.0, "metre": 1.0, "m": 1.0, "millimeter": 1e-3, "millimetre": 1e-3,
               "mm": 1e-3, "centimeter": 1e-2, "centimetre": 1e-2, "cm": 1e-2,
               "kilometer": 1e3, "km": 1e3, "inch": 0.0254, "in": 0.0254, "foot": 0.3048,
               "feet": 0.3048, "ft": 0.3048},
    "FORCE": {"newton": 1.0, "n": 1.0, "kilonewton": 1e3, "kn": 1e3, "pound_force": 4.4482216152605,
              "lbf": 4.4482216152605, "kilogram_force": 9.80665, "kgf": 9.80665},
    "ANGLE": {"radians": 1.0, "radian": 1.0, "rad": 1.0, "degrees": math.pi / 180.0,
              "degree": math.pi / 180.0, "deg": math.pi / 180.0},
    "MASS": {"kg": 1.0, "kilogram": 1.0, "gram": 1e-3, "g": 1e-3, "tonne": 1e3,
             "pound_mass": 0.45359237, "lbm": 0.45359237, "slug": 14.593902937206364},
    "TIME": {"second": 1.0, "sec": 1.0, "s": 1.0, "millisecond": 1e-3, "ms": 1e-3,
             "minute": 60.0, "min": 60.0, "hour": 3600.0, "hr": 3600.0},
}
# an optional PRESSURE entry of [UNITS] names the unit of the pressure keys (else FORCE/LENGTH^2)
PRESSURE_FACTORS = {"pascal": 1.0, "pa": 1.0, "kpa": 1e3, "kilopascal": 1e3, "mpa": 1e6,
                    "bar": 1e5, "psi": 6894.757293168361}
_PRESSURE_KEYS = ("INFLPRES", "NOMPRES", "PRESMIN", "PRESMAX")
SI_UNITS = {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians", "MASS": "kg",
            "TIME": "second"}

# Dimensional parameters: key -> exponents of (LENGTH, FORCE, ANGLE, MASS, TIME).
_L, _F, _A, _M, _T = "LENGTH", "FORCE", "ANGLE", "MASS", "TIME"
DIMENSIONS = {
    # [MODEL]
    "LONGVL": {_L: 1, _T: -1}, "VXLOW": {_L: 1, _T: -1}, "ROAD_INCREMENT": {_L: 1},
    "HMAX_LOCAL": {_T: 1}, "TIME_SWITCH_INTEG": {_T: 1},
    # [DIMENSION]
    "UNLOADED_RADIUS": {_L: 1}, "WIDTH": {_L: 1}, "RIM_RADIUS": {_L: 1}, "RIM_WIDTH": {_L: 1},
    # [OPERATING_CONDITIONS], [INFLATION_PRESSURE_RANGE]
    "INFLPRES": {_F: 1, _L: -2}, "NOMPRES": {_F: 1, _L: -2},
    "PRESMIN": {_F: 1, _L: -2}, "PRESMAX": {_F: 1, _L: -2},
    # [INERTIA]
    "MASS": {_M: 1}, "IXX": {_M: 1, _L: 2}, "IYY": {_M: 1, _L: 2}, "BELT_MASS": {_M: 1},
    "BELT_IXX": {_M: 1, _L: 2}, "BELT_IYY": {_M: 1, _L: 2}, "GRAVITY": {_L: 1, _T: -2},
    "MBELT": {_M: 1},
    # [VERTICAL]
    "FNOMIN": {_F: 1}, "VERTICAL_STIFFNESS": {_F: 1, _L: -1},
    "VERTICAL_DAMPING": {_F: 1, _T: 1, _L: -1}, "BOTTOM_OFFST": {_L: 1},
    "BOTTOM_STIFF": {_F: 1, _L: -1},
    "Q_CAM1": {_L: -1}, "Q_CAM2": {_L: -2},              # MF 6.2: (Q_CAM1 Rl + Q_CAM2 Rl^2)
    "Q_FYS1": {_F: 1}, "Q_FYS2": {_F: 1}, "Q_FYS3": {_F: 1},  # MF 6.2: camber force shift [N]
    # [STRUCTURAL]
    "LONGITUDINAL_STIFFNESS": {_F: 1, _L: -1}, "LATERAL_STIFFNESS": {_F: 1, _L: -1},
    "YAW_STIFFNESS": {_F: 1, _L: 1, _A: -1},
    "FREQ_LONG": {_T: -1}, "FREQ_LAT": {_T: -1}, "FREQ_YAW": {_T: -1}, "FREQ_WINDUP": {_T: -1},
    # [CONTACT_PATCH]
    "ELLIPS_MAX_STEP": {_L: 1},
    # [VERTICAL_FORCE_RANGE], [SLIP_ANGLE_RANGE], [INCLINATION_ANGLE_RANGE]
    "FZMIN": {_F: 1}, "FZMAX": {_F: 1},
    "ALPMIN": {_A: 1}, "ALPMAX": {_A: 1}, "CAMMIN": {_A: 1}, "CAMMAX": {_A: 1},
}

# keys that are coefficients of the Magic Formula (dimensionless by construction, never converted)
_COEFFICIENT = re.compile(r"^(P|Q|R|S|L)[A-Z]{1,4}[0-9]*$|^Q_[A-Z0-9_]+$|^[BDF]REFF$|^PCF[XY][0-9]$"
                          r"|^PCMZ1$|^PFZ1$|^PPMX1$|^ENV_C[12]$")

# dimensionless keys that are not Magic Formula coefficients (never converted, never reported)
DIMENSIONLESS = frozenset(
    "FITTYP FILE_VERSION USER_SUB_ID N_TIRE_STATES USE_MODE ROAD_DIRECTION ASPECT_RATIO "
    "KPUMIN KPUMAX DAMP_LONG DAMP_LAT DAMP_YAW DAMP_WINDUP DAMP_RESIDUAL DAMP_VLOW "
    "ELLIPS_SHIFT ELLIPS_LENGTH ELLIPS_HEIGHT ELLIPS_ORDER ELLIPS_NWIDTH ELLIPS_NLENGTH".split())

_SECTION = re.compile(r"^\[\s*([A-Za-z0-9_ ]+?)\s*\]$")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Entry:
    """One ``KEY = value`` line: the value in SI, the value as the file wrote it, its comment."""

    key: str
    value: object          # float or str, in SI
    file_value: object     # float or str, in the file's units
    comment: str
    line: int


@dataclass(frozen=True)
class TirFile:
    """The contents of a .tir file, values in SI.

    ``sections``: section name (upper case) -> {KEY: Entry} in file order; ``tables``: section
    name -> the raw lines of a ``{...}`` table; ``units``: the [UNITS] of the file (base dimension
    -> unit name); ``source``: file name used in messages.
    """

    source: str
    sections: MappingProxyType
    tables: MappingProxyType
    units: MappingProxyType
    unconverted: tuple = ()

    def parameters(self) -> dict:
        """All KEY -> SI value pairs outside [MDI_HEADER] and [UNITS] (keys are unique there)."""
        out = {}
        for name, entries in self.sections.items():
            if name in ("MDI_HEADER", "UNITS"):
                continue
            for key, entry in entries.items():
                out[key] = entry.value
        return out

    def entry(self, key: str):
        """The Entry of a parameter key (not in [MDI_HEADER]/[UNITS]), or None."""
        for name, entries in self.sections.items():
            if name not in ("MDI_HEADER", "UNITS") and key in entries:
                return entries[key]
        return None

    def where(self, key: str) -> str:
        """'file:line' of a key, for messages."""
        entry = self.entry(key)
        return f"{self.source}:{entry.line}" if entry else self.source

    def replace_values(self, values: dict) -> "TirFile":
        """A copy with some parameter values (SI floats) replaced; new keys go to their section.

        ``values`` maps KEY -> (section, value) for new keys or KEY -> value for existing ones.
        """
        sections = {name: dict(entries) for name, entries in self.sections.items()}
        for key, value in values.items():
            section, value = value if isinstance(value, tuple) else (None, value)
            for name, entries in sections.items():
                if name not in ("MDI_HEADER", "UNITS") and key in entries:
                    old = entries[key]
                    entries[key] = Entry(key, value, value, old.comment, old.line)
                    break
            else:
                name = section or "MODEL"
                sections.setdefault(name, {})[key] = Entry(key, value, value, "", 0)
        return TirFile(self.source, MappingProxyType({k: MappingProxyType(v)
                                                      for k, v in sections.items()}),
                       self.tables, self.units, self.unconverted)


def _strip_comment(text: str) -> tuple[str, str]:
    """(code, comment) of a line: the comment starts at the first $ or ! outside quotes."""
    quote = None
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "$!":
            return text[:i], text[i + 1:].strip()
    return text, ""


def _parse_value(text: str, where: str):
    text = text.strip()
    if not text:
        raise TyreError(f"{where}: missing value after '='")
    if text[0] in "'\"":
        if len(text) < 2 or text[-1] != text[0]:
            raise TyreError(f"{where}: unterminated string {text!r}")
        return text[1:-1].strip()
    try:
        return float(text)
    except ValueError:
        pass
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.]*", text):
        return text  # a bare word (e.g. TYRESIDE = LEFT)
    raise TyreError(f"{where}: {text!r} is neither a number nor a quoted string")


def _factor(dimension: dict, units: dict) -> float:
    value = 1.0
    for base, exponent in dimension.items():
        value *= UNIT_FACTORS[base][units[base].lower()] ** exponent
    return value


def parse(text: str, source: str = "<string>") -> TirFile:
    """Parse the text of a .tir file (see the module docstring); errors name source:line."""
    raw: dict[str, dict[str, tuple]] = {}
    tables: dict[str, list[str]] = {}
    section = None
    in_table = False
    for number, line in enumerate(text.splitlines(), start=1):
        where = f"{source}:{number}"
        code, comment = _strip_comment(line)
        code = code.strip()
        if not code:
            continue
        match = _SECTION.match(code)
        if match:
            section = match.group(1).strip().upper().replace(" ", "_")
            if section in raw:
                raise TyreError(f"{where}: section [{section}] appears twice")
            raw[section] = {}
            in_table = False
            continue
        if section is None:
            raise TyreError(f"{where}: {code!r} before the first [SECTION] header")
        if code.startswith("{"):
            in_table = True
            tables.setdefault(section, []).append(code)
            continue
        if in_table and "=" not in code:
            try:
                [float(x) for x in code.split()]
            except ValueError:
                raise TyreError(f"{where}: table row {code!r} in [{section}] is not numbers") from None
            tables[section].append(code)
            continue
        if "=" not in code:
            raise TyreError(f"{where}: expected 'KEY = value', got {code!r}")
        key, value_text = code.split("=", 1)
        key = key.strip().upper()
        if not _KEY.match(key):
            raise TyreError(f"{where}: {key!r} is not a valid key")
        if key in raw[section]:
            first = raw[section][key][2]
            raise TyreError(f"{where}: {key} appears twice in [{section}] (first at line {first})")
        raw[section][key] = (_parse_value(value_text, where), comment, number)

    # units: the file's [UNITS], SI where it says nothing
    units = dict(SI_UNITS)
    pressure_factor = None
    for base, (name, _, number) in raw.get("UNITS", {}).items():
        if base == "PRESSURE":
            if not isinstance(name, str) or name.lower() not in PRESSURE_FACTORS:
                raise TyreError(f"{source}:{number}: unknown PRESSURE unit {name!r}; known: "
                                f"{', '.join(PRESSURE_FACTORS)}")
            pressure_factor = PRESSURE_FACTORS[name.lower()]
            continue
        if base not in UNIT_FACTORS:
            continue  # kept in the section, not used
        if not isinstance(name, str) or name.lower() not in UNIT_FACTORS[base]:
            raise TyreError(f"{source}:{number}: unknown {base} unit {name!r}; known: "
                            f"{', '.join(UNIT_FACTORS[base])}")
        units[base] = name
    si = all(UNIT_FACTORS[b][units[b].lower()] == 1.0 for b in units)
    si = si and pressure_factor in (None, 1.0)

    sections = {}
    seen: dict[str, tuple[str, int]] = {}
    unconverted = []
    for name, entries in raw.items():
        converted = {}
        for key, (value, comment, number) in entries.items():
            si_value = value
            if name not in ("MDI_HEADER", "UNITS"):
                if key in seen:
                    other, first = seen[key]
                    raise TyreError(f"{source}:{number}: {key} appears in [{name}] and in "
                                    f"[{other}] (line {first})")
                seen[key] = (name, number)
                if isinstance(value, float):
                    if key in _PRESSURE_KEYS and pressure_factor is not None:
                        si_value = value * pressure_factor
                    elif key in DIMENSIONS:
                        si_value = value * _factor(DIMENSIONS[key], units)
                    elif not si and key not in DIMENSIONLESS and not _COEFFICIENT.match(key):
                        unconverted.append(key)
            converted[key] = Entry(key, si_value, value, comment, number)
        sections[name] = MappingProxyType(converted)
    return TirFile(source, MappingProxyType(sections),
                   MappingProxyType({k: tuple(v) for k, v in tables.items()}),
                   MappingProxyType(units), tuple(unconverted))


def read(path) -> TirFile:
    """Read a .tir file (see the module docstring)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as error:
        raise TyreError(f"{path}: cannot read the tyre property file ({error.strerror})") from None
    return parse(text, str(path))


def _format(value) -> str:
    if isinstance(value, str):
        return f"'{value}'"
    value = float(value)
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def dumps(tir: TirFile, comments=()) -> str:
    """The text of a .tir file with the values of ``tir`` in SI ([UNITS] says so).

    ``comments``: lines written first, each as a ``$`` comment (what :func:`parse` skips).
    """
    lines = [f"$ {line}".rstrip() for text in comments for line in str(text).splitlines()]
    names = list(tir.sections)
    if "UNITS" not in names:
        names.insert(1 if names and names[0] == "MDI_HEADER" else 0, "UNITS")
    for name in names:
        lines.append(f"${'-' * (70 - len(name))}{name.lower()}")
        lines.append(f"[{name}]")
        entries = tir.sections.get(name, {})
        if name == "UNITS":  # the values are SI now; a PRESSURE entry becomes pascal
            for key, value in SI_UNITS.items():
                lines.append(f"{key:<25}= {_format(value)}")
            if "PRESSURE" in entries:
                lines.append(f"{'PRESSURE':<25}= 'pascal'")
            continue
        for key, entry in entries.items():
            value = entry.value
            if not isinstance(value, (str, float, int)):
                raise TyreError(f"{key} = {value!r} cannot be written to a .tir file "
                                f"(expected a number or a string)")
            comment = f" ${entry.comment}" if entry.comment else ""
            lines.append(f"{key:<25}= {_format(value):<20}{comment}".rstrip())
        for row in tir.tables.get(name, ()):
            lines.append(row)
    return "\n".join(lines) + "\n"


def write(tir: TirFile, path, comments=()) -> Path:
    """Write ``tir`` to ``path`` (SI units); :func:`read` gives the same values back.

    ``comments``: header lines, written as ``$`` comments before the first section.
    """
    path = Path(path)
    path.write_text(dumps(tir, comments), encoding="utf-8")
    return path
