"""Time histories of simulation results, drawn by ``SimulationResult.plot`` and ``BatchResult.plot``.

In python-control's style (``TimeResponseData.plot``): the result draws itself and returns the
axes, and ``ax=`` puts everything into an Axes of your own::

    result = vehicle.simulate(m, x0, 5.0, control)
    axes = result.plot()                                   # yaw rate, a_y, sideslip, speed
    result.plot(names=["yaw_rate_rad_s"], ax=my_ax, label="two_track")   # overlay in your figure
    batch.plot(cases={"steer_angle_rad": steer})           # one line per case

A quantity is any state, input or output name; its unit comes from the name's suffix and angles
are shown in degrees (``_rad`` -> deg, ``_rad_s`` -> deg/s; ``degrees=False`` keeps radians),
``_m_s2`` -> m/s², ``_m_s`` -> m/s, ``_n`` -> N, ``_n_m`` -> N m. Without ``ax=``, one axes per
quantity family (the quantities that share a displayed unit), stacked over a shared time axis;
with ``ax=``, every line on that one Axes. matplotlib is imported here only, so ``import
vehicle`` does not need it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from vehicle.errors import VehicleError

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from vehicle.simulate import BatchResult, SimulationResult

__all__ = ["DEFAULT_NAMES", "MAX_CASES", "display_unit", "label", "simulation", "batch"]

DEFAULT_NAMES = ("yaw_rate_rad_s", "lateral_acceleration_m_s2", "sideslip_angle_rad", "speed_m_s")
MAX_CASES = 20   # the lines a batch draws per quantity at most (evenly spread over its cases)

_DEG = 180.0 / math.pi
# (name suffix, unit text, factor to that unit, unit text and factor with degrees=False);
# longest suffixes first so that _rad_s wins over _s and _m_s2 over _m_s
_SUFFIXES: tuple[tuple[str, str, float, str, float], ...] = (
    ("_rad_s2", "deg/s²", _DEG, "rad/s²", 1.0),
    ("_rad_s", "deg/s", _DEG, "rad/s", 1.0),
    ("_deg_s", "deg/s", 1.0, "deg/s", 1.0),
    ("_m_s2", "m/s²", 1.0, "m/s²", 1.0),
    ("_m_s", "m/s", 1.0, "m/s", 1.0),
    ("_n_m", "N m", 1.0, "N m", 1.0),
    ("_rad", "deg", _DEG, "rad", 1.0),
    ("_deg", "deg", 1.0, "deg", 1.0),
    ("_hz", "Hz", 1.0, "Hz", 1.0),
    ("_kg", "kg", 1.0, "kg", 1.0),
    ("_n", "N", 1.0, "N", 1.0),
    ("_m", "m", 1.0, "m", 1.0),
    ("_s", "s", 1.0, "s", 1.0),
)


def display_unit(name: str, degrees: bool = True) -> tuple[str, str, float]:
    """(quantity text, unit text, factor) of a result name: ``"yaw_rate_rad_s"`` -> ("yaw rate",
    "deg/s", 180/pi); a name without a unit suffix is dimensionless ("-", 1)."""
    for suffix, unit, factor, si_unit, si_factor in _SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            quantity = name[: -len(suffix)].replace("_", " ")
            return (quantity, unit, factor) if degrees else (quantity, si_unit, si_factor)
    return name.replace("_", " "), "-", 1.0


def label(name: str, degrees: bool = True) -> str:
    """The axis/legend text of a result name with its unit: ``"lateral acceleration [m/s²]"``."""
    quantity, unit, _ = display_unit(name, degrees)
    return f"{quantity} [{unit}]"


def _series(result: SimulationResult | BatchResult, names: Sequence[str] | None,
            what: str) -> dict[str, np.ndarray]:
    """name -> the result's array, for the names asked (default: DEFAULT_NAMES it has)."""
    available: dict[str, Any] = {}
    for group in (result.states, result.inputs, result.outputs):
        for key, values in group.items():
            available.setdefault(key, values)
    if names is None:
        chosen = [n for n in DEFAULT_NAMES if n in available]
    else:
        chosen = [names] if isinstance(names, str) else list(names)
        for name in chosen:
            if name not in available:
                raise VehicleError(f"{what}.plot: no quantity {name!r}; valid names: "
                                   + ", ".join(available))
    if not chosen:
        raise VehicleError(f"{what}.plot: nothing to draw (names is empty)")
    return {n: np.asarray(available[n], dtype=float) for n in chosen}


def _layout(names: Sequence[str], ax: Axes | None,
            degrees: bool) -> tuple[np.ndarray, dict[str, Axes]]:
    """The axes array and name -> its Axes: one per displayed unit, or everything on ``ax``."""
    if ax is not None:
        return np.array([ax], dtype=object), {n: ax for n in names}
    import matplotlib.pyplot as plt
    families = list(dict.fromkeys(display_unit(n, degrees)[1] for n in names))
    fig, grid = plt.subplots(len(families), 1, sharex=True, squeeze=False,
                             figsize=(8.0, 2.2 + 1.8 * len(families)))
    axes = grid[:, 0]
    where = {n: axes[families.index(display_unit(n, degrees)[1])] for n in names}
    return axes, where


def _style(axes: np.ndarray, where: Mapping[str, Axes], degrees: bool,
           note: str | None = None) -> None:
    for ax in axes:
        mine = [n for n, a in where.items() if a is ax]
        units = list(dict.fromkeys(display_unit(n, degrees)[1] for n in mine))
        if len(mine) == 1:
            ax.set_ylabel(label(mine[0], degrees))
        elif len(units) == 1:
            ax.set_ylabel(f"[{units[0]}]")
        else:
            ax.set_ylabel("value (units in the legend)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    axes[-1].set_xlabel("time [s]")
    if note:
        axes[0].text(0.99, 0.98, note, transform=axes[0].transAxes, ha="right", va="top",
                     fontsize="small", color="0.35")


def simulation(result: SimulationResult, ax: Axes | None = None,
               names: Sequence[str] | None = None, degrees: bool = True,
               **kwargs: Any) -> np.ndarray:
    """Draw the named time histories of one simulation (see the module docstring); returns the
    axes array. ``kwargs`` go to ``Axes.plot`` (a ``label`` is put before each quantity's text)."""
    series = _series(result, names, "SimulationResult")
    axes, where = _layout(list(series), ax, degrees)
    tag = kwargs.pop("label", None)
    for name, values in series.items():
        text = label(name, degrees)
        where[name].plot(result.t, values * display_unit(name, degrees)[2],
                         label=f"{tag}: {text}" if tag else text, **kwargs)
    _style(axes, where, degrees)
    return axes


def _case_labels(cases: Sequence[Any] | Mapping[str, Sequence[Any]] | None, count: int) -> list[str]:
    if cases is None:
        return [f"case {i}" for i in range(count)]
    if isinstance(cases, Mapping):
        columns = {k: list(np.atleast_1d(np.asarray(v))) for k, v in cases.items()}
        bad = [k for k, v in columns.items() if len(v) != count]
        if bad:
            raise VehicleError(f"BatchResult.plot: cases[{bad[0]!r}] needs one value per case "
                               f"({count}), got {len(columns[bad[0]])}")
        return [", ".join(f"{k}={_text(v[i])}" for k, v in columns.items()) for i in range(count)]
    labels = [str(c) for c in cases]
    if len(labels) != count:
        raise VehicleError(f"BatchResult.plot: cases needs one label per case ({count}), "
                           f"got {len(labels)}")
    return labels


def _text(value: Any) -> str:
    return f"{value:g}" if isinstance(value, (float, np.floating)) else str(value)


def batch(result: BatchResult, ax: Axes | None = None, names: Sequence[str] | None = None,
          cases: Sequence[Any] | Mapping[str, Sequence[Any]] | None = None,
          max_cases: int | None = None, degrees: bool = True, **kwargs: Any) -> np.ndarray:
    """Draw the named time histories of a batch, one line per case (see the module docstring).

    ``cases``: a label per case, or name -> (M,) values as for ``to_pandas(cases=...)`` (the
    legend shows "name=value"); default "case i". At most ``max_cases`` (default MAX_CASES) cases are drawn, spread
    evenly over the batch and always including the first and last; a note on the first axes says
    how many of how many. A failed case is drawn (until its state became non-finite) and marked
    "(failed)". Each case keeps its colour on every axes. Returns the axes array.
    """
    max_cases = MAX_CASES if max_cases is None else max_cases
    if max_cases < 1:
        raise VehicleError(f"BatchResult.plot: max_cases = {max_cases} must be >= 1")
    series = _series(result, names, "BatchResult")
    count = int(np.shape(result.failed)[0])
    labels = _case_labels(cases, count)
    shown = (np.arange(count) if count <= max_cases else
             np.unique(np.linspace(0, count - 1, max_cases).round().astype(int)))
    note = f"{len(shown)} of {count} cases shown" if len(shown) < count else None
    axes, where = _layout(list(series), ax, degrees)
    import matplotlib.pyplot as plt
    colours = plt.rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    several = len({id(a) for a in where.values()}) < len(where)   # names share an Axes
    dashes = ("-", "--", ":", "-.")
    for j, (name, values) in enumerate(series.items()):
        factor = display_unit(name, degrees)[2]
        for k, case in enumerate(shown):
            text = labels[case] + (" (failed)" if result.failed[case] else "")
            style = {"color": colours[k % len(colours)],
                     "linestyle": dashes[j % len(dashes)] if several else "-", **kwargs}
            where[name].plot(result.t, values[:, case] * factor,
                             label=f"{label(name, degrees)}, {text}" if several else text,
                             **style)
    _style(axes, where, degrees, note)
    return axes
