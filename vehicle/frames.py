"""Simulation results as tables: pandas DataFrames and xarray Datasets.

    import vehicle
    result = vehicle.simulate(m, x0, 3.0, controller)
    df = vehicle.frames.to_pandas(result)        # columns time_s, every state, input, output
    df.plot(x="time_s", y="yaw_rate_rad_s")

    batch = vehicle.simulate_batch(m, x0, 3.0, 0.005, controller)     # M cases at once
    long = vehicle.frames.to_pandas(batch, cases={"speed_m_s": speeds})  # tidy: case, time_s, ...
    ds = vehicle.frames.to_xarray(batch)         # variables over dims (time_s, case)

pandas and xarray are optional: ``pip install 'magic-formula-vd[pandas]'`` (or ``[xarray]``);
without them these functions raise ModuleNotFoundError naming the extra to install. Column names
are the result's own (units in every name), so a table round-trips through CSV unchanged.
"""

from __future__ import annotations

import importlib
from typing import Any, Mapping
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas
    from typing_extensions import TypeIs
    import xarray

    from vehicle.simulate import BatchResult, SimulationResult

__all__ = ["require", "to_pandas", "to_xarray", "simulation_columns", "batch_columns"]

# module -> the optional extra of this distribution that installs it
EXTRAS = {"pandas": "pandas", "xarray": "xarray", "dask": "dask", "dask.distributed": "dask"}
DISTRIBUTION = "magic-formula-vd"


def require(module: str, purpose: str | None = None) -> Any:
    """Import an optional dependency, or raise ModuleNotFoundError with a one-line hint naming
    the extra that installs it (``pip install 'magic-formula-vd[pandas]'``)."""
    try:
        return importlib.import_module(module)
    except ImportError:
        extra = EXTRAS.get(module, module.split(".")[0])
        what = purpose or f"this needs {module.split('.')[0]}"
        raise ModuleNotFoundError(
            f"{what}, which is not installed: pip install '{DISTRIBUTION}[{extra}]' "
            f"(or pip install {module.split('.')[0]})", name=module) from None


def _is_batch(result: SimulationResult | BatchResult) -> TypeIs[BatchResult]:
    return hasattr(result, "failed") and hasattr(result, "final_state") and \
        not callable(getattr(result, "final_state"))


def simulation_columns(result: SimulationResult) -> dict[str, np.ndarray]:
    """time_s, then every state, input and output of a SimulationResult, as 1-D arrays."""
    if hasattr(result, "to_columns"):
        return dict(result.to_columns())
    columns = {"time_s": np.asarray(result.t)}
    for group in (result.states, result.inputs, result.outputs):
        for name, values in group.items():
            columns.setdefault(name, np.asarray(values))
    return columns


def batch_columns(result: BatchResult,
                  cases: Mapping[str, Any] | None = None) -> dict[str, np.ndarray]:
    """Long (tidy) columns of a BatchResult: ``case`` (0..M-1), the ``cases`` values given
    (name -> (M,) values, e.g. the swept speeds), ``time_s``, then every state, input and
    output; N*M rows, case by case."""
    t = np.asarray(result.t, float)
    n = len(t)
    groups = (result.states, result.inputs, result.outputs)
    first = next(iter(result.states.values()))
    m = np.asarray(first).shape[1] if np.ndim(first) == 2 else 1
    columns: dict[str, np.ndarray] = {"case": np.repeat(np.arange(m), n)}
    for name, values in (cases or {}).items():
        values = np.asarray(values)
        if values.shape != (m,):
            raise ValueError(f"cases[{name!r}] has shape {values.shape}; expected ({m},), one "
                             f"value per case of the batch")
        columns[name] = np.repeat(values, n)
    columns["time_s"] = np.tile(t, m)
    for group in groups:
        for name, values in group.items():
            if name in columns:
                continue
            array = np.asarray(values)
            if array.ndim == 1 and array.shape[0] == n:
                array = array[:, None]
            array = np.broadcast_to(array, (n, m))
            columns[name] = array.T.reshape(-1)  # case-major: case 0's samples first
    return columns


def to_pandas(result: SimulationResult | BatchResult,
              cases: Mapping[str, Any] | None = None) -> pandas.DataFrame:
    """A DataFrame of a SimulationResult (one row per sample) or of a BatchResult (long format:
    one row per sample and case, see :func:`batch_columns`)."""
    pd = require("pandas", "to_pandas() needs pandas")
    if _is_batch(result):
        return pd.DataFrame(batch_columns(result, cases))
    if cases:
        raise ValueError("cases= is for a BatchResult; a SimulationResult is one case")
    return pd.DataFrame(simulation_columns(result))


def to_xarray(result: SimulationResult | BatchResult,
              cases: Mapping[str, Any] | None = None) -> xarray.Dataset:
    """An xarray Dataset: every state, input and output over dims ``time_s`` (and ``case`` for a
    BatchResult, with the ``cases`` values as coordinates along it, and ``failed``)."""
    xr = require("xarray", "to_xarray() needs xarray")
    t = np.asarray(result.t, float)
    if not _is_batch(result):
        columns = simulation_columns(result)
        columns.pop("time_s")
        return xr.Dataset({k: ("time_s", np.asarray(v)) for k, v in columns.items()},
                          coords={"time_s": t}, attrs={"model": str(result.model)})
    first = next(iter(result.states.values()))
    m = np.asarray(first).shape[1] if np.ndim(first) == 2 else 1
    variables: dict[str, Any] = {}
    for group in (result.states, result.inputs, result.outputs):
        for name, values in group.items():
            array = np.asarray(values)
            if array.ndim == 1:
                array = array[:, None]
            variables.setdefault(name, (("time_s", "case"), np.broadcast_to(array, (len(t), m))))
    coords: dict[str, Any] = {"time_s": t, "case": np.arange(m)}
    for name, values in (cases or {}).items():
        coords[name] = ("case", np.asarray(values))
    variables["failed"] = ("case", np.asarray(result.failed, bool))
    return xr.Dataset(variables, coords=coords, attrs={"model": str(result.model)})
