"""The sweep's files: chunk files written by atomic rename, the assembled table, reading it back.

Layout of an output directory: ``chunks/chunk_NNNNN.npz`` (one file per finished chunk, written
the moment it completes) and ``chunks/spec.json`` (the spec and its digest, for resuming); when
the sweep finishes ``table.csv``, ``table.npz`` and ``sweep.json`` (the spec and its digest: the
mark of a finished sweep) (case, the swept inputs, the metrics with units in their names, status, reason).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from scenarios.errors import ScenarioError

if TYPE_CHECKING:
    import pandas
    import xarray
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["SweepTable", "read_table", "write_table", "atomic_write", "chunk_path", "write_chunk",
           "read_chunk", "assemble"]


def atomic_write(path: Path, write: Callable[[Any], None], mode: str = "wb") -> None:
    """Write path through a temporary file renamed into place; the file gets the mode open()
    would give it (0o666 less the umask), not mkstemp's 0600."""
    from scenarios.registry import file_mode
    from scenarios.validation import temporary_prefix
    fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(path), suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, file_mode())
        with os.fdopen(fd, mode) as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def chunk_path(out: Path, index: int) -> Path:
    return out / "chunks" / f"chunk_{index:05d}.npz"


def write_chunk(out: Path, index: int, columns: dict) -> None:
    atomic_write(chunk_path(out, index), lambda h: np.savez(h, **columns))


def read_chunk(path: Path) -> dict | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except Exception:  # noqa: BLE001 - an unreadable chunk (cannot happen with atomic writes)
        return None     # is recomputed


@dataclass
class SweepTable:
    """The sweep's table: columns in order (case, inputs, metrics, status, reason)."""
    columns: dict
    inputs: tuple[str, ...]
    metrics: tuple[str, ...]
    path: Path | None = None

    def __len__(self):
        return len(self.columns["case"])

    def failed(self) -> np.ndarray:
        return self.columns["status"] == "failed"

    def to_pandas(self) -> pandas.DataFrame:
        """The table as a pandas DataFrame: one row per case (``case``, the swept inputs, the
        metrics with units in their names, ``status``, ``reason``); needs pandas
        (``pip install 'magic-formula-vd[pandas]'``)."""
        from vehicle.frames import require
        pd = require("pandas", "SweepTable.to_pandas() needs pandas")
        return pd.DataFrame({name: np.asarray(values) for name, values in self.columns.items()})

    def to_xarray(self) -> xarray.Dataset:
        """The table as an xarray Dataset. A full grid (every combination of the swept levels
        once) has one dimension per swept input, so ``ds["understeer_gradient_deg_per_g"]`` is
        the map; any other design has the dimension ``case`` with the inputs as coordinates.
        Needs xarray (``pip install 'magic-formula-vd[xarray]'``)."""
        from vehicle.frames import require
        require("xarray", "SweepTable.to_xarray() needs xarray")
        frame = self.to_pandas()
        inputs = list(self.inputs)
        levels = [frame[name].nunique() for name in inputs]
        if inputs and int(np.prod(levels)) == len(frame) and \
                not frame.duplicated(subset=inputs).any():
            return frame.set_index(inputs).to_xarray()
        dataset = frame.set_index("case").to_xarray()
        return dataset.set_coords(inputs)

    def plot(self, ax: Axes | None = None, metrics: Sequence[str] | None = None,
             title: str | None = None) -> Figure:
        """The standard figure of the table (:func:`scenarios.studies.sweep.plots.plot`); with
        ``ax`` the first metric is drawn into that Axes. Returns the figure."""
        from scenarios.studies.sweep.plots import plot
        return plot(self, metrics=metrics, title=title, ax=ax)

    def csv_text(self) -> str:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        names_ = list(self.columns)
        writer.writerow(names_)
        arrays = [self.columns[n] for n in names_]
        for i in range(len(self)):
            row = []
            for a in arrays:
                v = a[i]
                if a.dtype.kind == "f":
                    row.append(repr(float(v)) if math.isfinite(v) else "")
                else:
                    row.append(str(v))
            writer.writerow(row)
        return buffer.getvalue()


def assemble(cases: dict, parts: list[dict]) -> SweepTable:
    """The table of a design's cases (name -> (N,) inputs) from its chunks' columns, in order."""
    metric_names = list(dict.fromkeys(k for part in parts for k in part
                                      if k not in ("status", "reason")))
    columns = {"case": np.arange(len(next(iter(cases.values()))))}
    columns.update({name: np.asarray(values, float) for name, values in cases.items()})
    for name in metric_names:
        columns[name] = np.concatenate([part[name] if name in part else
                                        np.full(len(part["status"]), np.nan) for part in parts])
    columns["status"] = np.concatenate([part["status"] for part in parts]).astype(str)
    columns["reason"] = np.concatenate([part["reason"] for part in parts]).astype(str)
    return SweepTable(columns, tuple(cases), tuple(metric_names))


def read_table(out_dir: str | os.PathLike[str]) -> SweepTable:
    """The table a finished sweep wrote into out_dir (from table.npz)."""
    out = Path(out_dir)
    path = out / "table.npz"
    if not path.exists():
        raise ScenarioError(f"{path}: no sweep table (run the sweep first)")
    with np.load(path, allow_pickle=False) as data:
        columns = {k: data[k] for k in data.files}
    manifest_path = out / "sweep.json"
    if not manifest_path.exists():
        manifest_path = out / "chunks" / "spec.json"
    manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    inputs = tuple(p["name"] for p in manifest["spec"]["parameters"])
    metrics = tuple(k for k in columns if k not in ("case", "status", "reason", *inputs))
    return SweepTable(columns, inputs, metrics, path)


def write_table(out: Path, table: SweepTable) -> None:
    """out/table.csv and out/table.npz (each by atomic rename); table.path becomes the CSV."""
    atomic_write(out / "table.csv", lambda h: h.write(table.csv_text()), "w")
    atomic_write(out / "table.npz", lambda h: np.savez(h, **table.columns))
    table.path = out / "table.csv"
