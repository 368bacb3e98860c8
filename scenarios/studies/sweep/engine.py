"""The sweep engine: the design of experiments, its chunks, resuming, running, progress.

:func:`run` expands the spec into cases (:func:`design`), cuts them into chunks fixed by the spec
alone, keeps the chunk files a previous run of the same spec left in the output directory,
evaluates the missing chunks on an executor (:mod:`.executors`) and writes each chunk file the
moment it arrives, then the table (:mod:`.table`). The table of a resumed run is therefore
identical to that of an uninterrupted one: every case is computed independently of its batch.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import numpy as np

from scenarios.errors import ScenarioError
import scenarios.studies.sweep.executors as executors
from scenarios.studies.sweep.cases import evaluate_chunk
from scenarios.studies.sweep.spec import SweepSpec, load_spec, parse_spec
from scenarios.studies.sweep.table import (SweepTable, assemble, atomic_write, chunk_path,
                                           read_chunk, write_chunk, write_table)

if TYPE_CHECKING:
    from distributed import Client

__all__ = ["design", "chunk_bounds", "run", "default_out", "Progress", "DEFAULT_ROOT"]

DEFAULT_ROOT = Path("results") / "sweeps"   # relative: under ./results of the current folder


def default_out(spec: SweepSpec) -> Path:
    """Where a sweep writes when no output directory is given: ./results/sweeps/NAME."""
    return DEFAULT_ROOT / spec.name


# --------------------------------------------------------------------------------------------
# Design of experiments and chunks

def design(spec: SweepSpec) -> dict[str, np.ndarray]:
    """The cases: parameter name -> (N,) values. Grid: every combination, the last parameter
    varying fastest. Latin hypercube: scipy.stats.qmc.LatinHypercube(d, seed) scaled to each
    parameter's [low, high] (linearly, or in log space for scale = "log")."""
    if spec.design == "grid":
        rows = np.array(list(itertools.product(*[p.levels for p in spec.parameters])), float)
        return {p.name: rows[:, i].copy() for i, p in enumerate(spec.parameters)}
    from scipy.stats import qmc
    unit = qmc.LatinHypercube(d=len(spec.parameters), seed=spec.seed).random(spec.samples)
    out = {}
    for i, p in enumerate(spec.parameters):
        if p.scale == "log":
            out[p.name] = np.exp(np.log(p.low) + unit[:, i] * (np.log(p.high) - np.log(p.low)))
        else:
            out[p.name] = p.low + unit[:, i] * (p.high - p.low)
    return out


def chunk_bounds(spec: SweepSpec) -> list[tuple[int, int]]:
    n = spec.n_cases
    return [(start, min(start + spec.chunk_size, n)) for start in range(0, n, spec.chunk_size)]



# --------------------------------------------------------------------------------------------
# Progress

class Progress:
    """A plain-text progress bar on stderr: cases done, rate, time left.

    On a terminal the line is redrawn in place; otherwise a line is printed at most every
    ``interval_s`` seconds and at the end, so logs stay short.
    """

    def __init__(self, total: int, done: int = 0, label: str = "sweep",
                 stream: TextIO | None = None, width: int = 30, interval_s: float = 2.0):
        self.total, self.done, self.label, self.width = total, done, label, width
        self.stream = stream if stream is not None else sys.stderr
        self.start_done, self.start = done, time.perf_counter()
        self.interval_s, self.last = interval_s, -math.inf
        self.failed = 0
        self.printed = None
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def line(self) -> str:
        fraction = self.done / self.total if self.total else 1.0
        filled = int(round(fraction * self.width))
        elapsed = time.perf_counter() - self.start
        rate = (self.done - self.start_done) / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else math.inf
        eta = "--" if not math.isfinite(left) else f"{left:.0f} s"
        failed = f", {self.failed} failed" if self.failed else ""
        return (f"{self.label} [{'#' * filled}{'.' * (self.width - filled)}] "
                f"{self.done}/{self.total} cases{failed}, {rate:.3g} cases/s, {eta} left")

    def update(self, cases: int, failed: int = 0, final: bool = False) -> None:
        self.done += cases
        self.failed += failed
        now = time.perf_counter()
        if not final and not self.tty and now - self.last < self.interval_s:
            return
        self.last = now
        state = (self.done, self.failed)
        if final and self.printed == state and not self.tty:
            return
        self.printed = state
        end = "\n" if (final or not self.tty) else ""
        self.stream.write(("\r" if self.tty else "") + self.line() + end)
        self.stream.flush()

    def close(self) -> None:
        self.update(0, final=True)



# --------------------------------------------------------------------------------------------
# Running and resuming

def _as_spec(spec) -> SweepSpec:
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, dict):
        return parse_spec(spec)
    return load_spec(spec)


MANIFEST = "sweep.json"             # written with the table only: it marks a finished sweep
CLAIM = Path("chunks") / "spec.json"  # the spec whose chunks the folder holds (for resuming)


def _claim_output(out: Path, spec: SweepSpec):
    """Create out/chunks and out/chunks/spec.json (the spec and its digest); ScenarioError if
    out holds the results of another spec. Temporary files of a killed write are removed."""
    from scenarios.validation import clean_stale_temporaries
    digest = spec.digest()
    for existing in (out / MANIFEST, out / CLAIM):
        if existing.exists():
            try:
                previous = json.loads(existing.read_text(encoding="utf-8")).get("digest")
            except (OSError, ValueError, AttributeError):
                previous = None
            if previous != digest:
                raise ScenarioError(f"{out} holds the results of a different sweep spec; choose "
                                    f"another --out or delete that directory")
    (out / "chunks").mkdir(parents=True, exist_ok=True)
    if not (out / CLAIM).exists():
        atomic_write(out / CLAIM, lambda h: h.write(_manifest_text(spec)), "w")
    for folder in (out, out / "chunks"):  # a write interrupted by a kill
        clean_stale_temporaries(folder)


def _manifest_text(spec: SweepSpec) -> str:
    document = {"digest": spec.digest(), "spec": spec.to_dict(), "format": "chunks/*.npz, "
                "table.csv, table.npz (Parquet not written: pyarrow is not installed)"}
    return json.dumps(document, indent=2, default=repr) + "\n"


def finished_chunks(out: Path, bounds) -> dict[int, dict]:
    """index -> columns of the chunk files already in out (complete ones only)."""
    parts = {}
    for index, (start, stop) in enumerate(bounds):
        path = chunk_path(out, index)
        if path.exists():
            part = read_chunk(path)
            if part is not None and len(part.get("status", ())) == stop - start:
                parts[index] = part
    return parts


def _executor(spec, todo, chunk_inputs, scheduler, workers):
    if scheduler is not None:
        return executors.dask(evaluate_chunk, spec, todo, chunk_inputs, scheduler)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise ScenarioError(f"workers = {workers}; expected an integer >= 1")
    workers = min(workers, len(todo))
    if workers > 1:
        return executors.processes(evaluate_chunk, spec, todo, chunk_inputs, workers)
    return executors.serial(evaluate_chunk, spec, todo, chunk_inputs)


def run(spec: SweepSpec | str | os.PathLike[str] | dict[str, Any],
        out_dir: str | os.PathLike[str] | None = None, scheduler: str | Client | None = None,
        workers: int | None = None, progress: bool = True,
        stream: TextIO | None = None) -> SweepTable:
    """Run (or resume) a sweep; returns its table and writes out_dir/table.csv and table.npz.

    spec: a SweepSpec, a spec file path, a shipped spec's name or a dict (the parsed TOML).
    out_dir: default ./results/sweeps/NAME (:func:`default_out`), relative to the current folder. scheduler: None (local processes), a Dask scheduler address
    ("tcp://host:8786") or a dask.distributed.Client. workers: local processes (default: the
    CPU count; 1 runs in this process).
    """
    from scenarios import validation
    spec = _as_spec(spec)              # parsed and checked: vehicle, tyres, factors
    validation.scheduler_address(scheduler)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ScenarioError(f"workers = {workers!r}; expected an integer >= 1")
    out = Path(out_dir) if out_dir is not None else default_out(spec)
    validation.output_directory(out)
    _claim_output(out, spec)
    cases = design(spec)
    bounds = chunk_bounds(spec)
    chunk_inputs = {i: {k: v[a:b] for k, v in cases.items()} for i, (a, b) in enumerate(bounds)}
    parts = finished_chunks(out, bounds)
    todo = [i for i in range(len(bounds)) if i not in parts]

    bar = None
    if progress:
        bar = Progress(spec.n_cases, sum(len(p["status"]) for p in parts.values()),
                       f"sweep {spec.name}", stream)
        bar.failed = sum(int((p["status"] == "failed").sum()) for p in parts.values())
    for index, columns in _executor(spec, todo, chunk_inputs, scheduler, workers):
        write_chunk(out, index, columns)
        parts[index] = columns
        if bar is not None:
            bar.update(len(columns["status"]), int((columns["status"] == "failed").sum()))
    if bar is not None:
        bar.close()

    table = assemble(cases, [parts[i] for i in range(len(bounds))])
    write_table(out, table)
    atomic_write(out / MANIFEST, lambda h: h.write(_manifest_text(spec)), "w")  # with the table
    return table
