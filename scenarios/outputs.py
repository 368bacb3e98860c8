"""How a run's results are written: the tidy (long-format) CSV columns, NAME.json / NAME.csv /
NAME.png written atomically with the mode open() would give them, and the provenance of the
input files (path and SHA-256). Split out of :mod:`scenarios.registry`, which re-exports every
name here (``registry.write_outputs``, ``registry.tidy_columns``, ``registry.input_files``,
``registry.package_version``, ``registry.file_mode``)."""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import math
import os
import tempfile
from glob import escape as glob_escape
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from scenarios.errors import ScenarioError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from scenarios.registry import Setup


def _padded(a: np.ndarray, rows: int) -> np.ndarray:
    if len(a) == rows:
        return a
    if a.dtype.kind in "fc":
        fill = np.full(rows - len(a), np.nan, a.dtype)
    elif a.dtype.kind in "iub":
        a, fill = a.astype(float), np.full(rows - len(a), np.nan)
    else:
        a, fill = a.astype(object), np.full(rows - len(a), None, object)
    return np.concatenate([a, fill])


def _case_tags(cases: dict):
    """(tag, case values) per case; ScenarioError for a bad declaration."""
    out = []
    for tag, values in cases.items():
        if not isinstance(tag, str) or not tag.strip("_"):
            raise ScenarioError(f"case tag {tag!r} must be a non-empty part of column names")
        if not isinstance(values, dict):
            raise ScenarioError(f"case {tag!r}: its values must be a dict, got {values!r}")
        out.append((tag, values))
    return out


def tidy_columns(columns: dict, cases: dict) -> dict[str, np.ndarray]:
    """Long-format columns of ``columns`` split by the case tags (module docstring).

    Each column belongs to the case whose tag its name contains (the longest tag wins); without
    the tag, its name is the quantity's name in the long table (``mf87_deceleration_1_m_s2_time_s``
    with the tag ``mf87_deceleration_1_m_s2_`` is ``time_s``). The result has the case values
    first (in the order the cases name them), then every quantity; each case contributes as many
    rows as its longest column, shorter columns and quantities it lacks are empty (NaN, or ""
    for text). A column that holds no tag is shared: repeated in every case with that many rows,
    or given rows of its own (empty case values) when no case has its length.
    """
    tags = _case_tags(cases)
    keys: list[str] = []
    for _, values in tags:
        keys += [k for k in values if k not in keys]
    members: dict[int, dict[str, np.ndarray]] = {i: {} for i in range(len(tags))}
    shared: dict[str, np.ndarray] = {}
    for name, value in columns.items():
        array = np.atleast_1d(np.asarray(value))
        best = None
        for i, (tag, _) in enumerate(tags):
            if tag in name and (best is None or len(tag) > len(tags[best][0])):
                best = i
        if best is None:
            shared[name] = array
            continue
        quantity = name.replace(tags[best][0], "_", 1).strip("_").replace("__", "_")
        if quantity in members[best]:
            raise ScenarioError(f"columns {name!r} and another of case {tags[best][0]!r} both "
                                f"become {quantity!r} in the long table")
        members[best][quantity] = array
    blocks = []  # (case values, {quantity: array}, rows)
    for i, (_, values) in enumerate(tags):
        rows = max((len(a) for a in members[i].values()), default=0)
        block = {n: a for n, a in shared.items() if len(a) == rows}   # shared columns first
        block.update(members[i])
        blocks.append((values, block, rows))
    lengths = {rows for _, _, rows in blocks}
    for name, array in shared.items():
        if len(array) not in lengths:
            blocks.append(({}, {name: array}, len(array)))
    quantities: list[str] = []
    for _, block, _ in blocks:
        quantities += [n for n in block if n not in quantities]
    clash = [q for q in quantities if q in keys]
    if clash:
        raise ScenarioError(f"case value {clash[0]!r} is also a column name; rename one")
    out: dict[str, np.ndarray] = {}
    for key in keys:
        texts = [values.get(key) for values, _, _ in blocks]
        numeric = all(v is None or (isinstance(v, (int, float, np.number))
                                    and not isinstance(v, bool)) for v in texts)
        parts = [np.full(rows, np.nan if v is None else float(v)) if numeric else
                 np.full(rows, "" if v is None else str(v), dtype=object)
                 for (values, _, rows), v in zip(blocks, texts)]
        out[key] = np.concatenate(parts) if parts else np.array([])
    for name in quantities:
        parts = []
        for _, block, rows in blocks:
            array = block.get(name)  # type: ignore[assignment]  # None: the block lacks it
            if array is None:
                parts.append(np.full(rows, np.nan))
            else:
                parts.append(_padded(array, rows))
        kinds = {p.dtype.kind for p in parts}
        if kinds <= set("fciub"):
            out[name] = np.concatenate([p.astype(float) for p in parts])
        else:
            out[name] = np.concatenate([p.astype(object) for p in parts])
    return out


# --------------------------------------------------------------------------------------------
# Running and writing

def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if value is None or isinstance(value, str):
        return value
    if dataclasses.is_dataclass(value):
        return _jsonable(dataclasses.asdict(value))
    return str(value)


def _csv_text(columns: dict) -> str:
    names_ = list(columns)
    arrays = [np.atleast_1d(np.asarray(columns[n])) for n in names_]
    for n, a in zip(names_, arrays):
        if a.ndim != 1:
            raise ScenarioError(f"CSV column {n} is not one-dimensional (shape {a.shape})")
    rows = max((len(a) for a in arrays), default=0)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names_)
    for i in range(rows):
        row = []
        for a in arrays:
            if i >= len(a):
                row.append("")
                continue
            v = a[i]
            if isinstance(v, (float, np.floating)):
                row.append("" if not math.isfinite(v) else repr(float(v)))
            else:
                row.append(str(v))
        writer.writerow(row)
    return buffer.getvalue()


def package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("magic-formula-vd")
    except PackageNotFoundError:  # not installed: the source tree's version
        return "0.1.0+source"


def file_mode() -> int:
    """The mode a new file gets from open(): 0o666 less the process's umask (read without
    changing it where the platform allows: /proc/self/status)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _temporary(out: Path, target: Path) -> tuple[int, Path]:
    """A temporary file beside target, with the mode open() would give target (mkstemp's is
    0600: colleagues and cluster jobs could not read the result)."""
    from scenarios.validation import temporary_prefix
    fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(target), suffix=".tmp", dir=out)
    try:
        os.fchmod(fd, file_mode())
    except (AttributeError, OSError):  # pragma: no cover - platforms without fchmod
        os.chmod(tmp, file_mode())
    return fd, Path(tmp)


def write_outputs(out_dir: str | os.PathLike[str], name: str, document: dict, columns: dict,
                  figure: Figure | None, cases: dict | None = None) -> list[Path]:
    """Write NAME.json, NAME.csv and NAME.png atomically: all three go to temporary files in
    out_dir first and are renamed only when all three are complete. The files get the mode
    open() would give them (0o666 less the umask). With ``cases`` the CSV is long format
    (:func:`tidy_columns`)."""
    from scenarios.validation import clean_stale_temporaries
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    targets = [out / f"{name}.json", out / f"{name}.csv", out / f"{name}.png"]
    for target in targets:   # left by a write that was killed
        clean_stale_temporaries(out, f".{glob_escape(target.name)}.*.tmp")
    temporaries = []
    try:
        json_text = json.dumps(_jsonable(document), indent=2, allow_nan=False) + "\n"
        csv_text = _csv_text(tidy_columns(columns, cases) if cases else columns)
        for target, text in zip(targets[:2], (json_text, csv_text)):
            fd, tmp = _temporary(out, target)
            temporaries.append(tmp)
            with os.fdopen(fd, "w", encoding="utf-8") as handle:
                handle.write(text)
        fd, tmp = _temporary(out, targets[2])
        os.close(fd)
        temporaries.append(tmp)
        if figure is None:
            raise ScenarioError(f"scenario {name} produced no figure")
        figure.savefig(tmp, format="png", dpi=110)
        for tmp, target in zip(temporaries, targets):
            os.replace(tmp, target)
        temporaries = []
    finally:
        for tmp in temporaries:
            try:
                tmp.unlink()
            except OSError:
                pass
        if figure is not None:
            import matplotlib.pyplot as plt
            plt.close(figure)
    return targets


# --------------------------------------------------------------------------------------------
# Provenance: which files the inputs came from

def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 16), b""):
            digest.update(block)
    return digest.hexdigest()


def _shipped_or_path(spec, folder: Path, suffixes: tuple[str, ...]) -> Path | None:
    """The file a vehicle or tyre spec names: a path as given (relative to folder), or the
    shipped file of that name (tyre/data for .tir or tyre suffixes, vehicle/data for a vehicle);
    None for objects, variants' factors aside."""
    if spec is None or not isinstance(spec, (str, os.PathLike)):
        return None
    text = os.fspath(spec).partition("@")[0]
    path = Path(text)
    if path.suffix:
        return path if path.is_absolute() else folder / path
    package = "vehicle" if suffixes == (".toml",) else "tyre"
    for suffix in suffixes:
        candidate = Path(__file__).resolve().parent.parent / package / "data" / f"{text}{suffix}"
        if candidate.exists():
            return candidate
    return None


def _vehicle_file_tyres(path: Path) -> dict[str, str]:
    """tyre_front/tyre_rear of a vehicle file (names or paths relative to its folder)."""
    import tomllib
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    table = data.get("vehicle", data) if isinstance(data.get("vehicle"), dict) else data
    return {k: v for k, v in table.items() if k in ("tyre_front", "tyre_rear")
            and isinstance(v, str)}


def input_files(setup: Setup, uses_vehicle: bool = True) -> dict[str, dict]:
    """role -> {"path": absolute path, "sha256": digest} of every file the run's vehicle and
    tyres were read from (shipped files included; objects passed from a script have none)."""
    records: dict[str, Path] = {}
    cwd = Path.cwd()
    front, rear = setup.axle_tyres()
    if uses_vehicle:
        vehicle_path = _shipped_or_path(setup.vehicle or "midsize_sedan", cwd, (".toml",))
        if vehicle_path is not None and vehicle_path.suffix.lower() == ".toml":
            records["vehicle"] = vehicle_path
            own = _vehicle_file_tyres(vehicle_path) if vehicle_path.exists() else {}
            if front is None and "tyre_front" in own:
                front_path = _shipped_or_path(own["tyre_front"], vehicle_path.parent,
                                              (".toml", ".tir"))
                if front_path is not None:
                    records["front_tyre"] = front_path
            if rear is None and "tyre_rear" in own:
                rear_path = _shipped_or_path(own["tyre_rear"], vehicle_path.parent,
                                             (".toml", ".tir"))
                if rear_path is not None:
                    records["rear_tyre"] = rear_path
        for role, spec in (("front_tyre", front), ("rear_tyre", rear)):
            path = _shipped_or_path(spec, cwd, (".toml", ".tir"))
            if path is not None:
                records[role] = path
    else:
        path = _shipped_or_path(front if front is not None else "bakker1987", cwd,
                                (".toml", ".tir"))
        if path is not None:
            records["tyre"] = path
    out = {}
    for role, path in records.items():
        if path.is_file():
            out[role] = {"path": str(path.resolve()), "sha256": _sha256(path)}
    return out
