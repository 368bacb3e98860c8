"""Figures of a sweep table: a metric against one swept input, a filled map of a 2-D grid (with the
neutral-steer line of an understeer gradient) or scatter against each input (Latin hypercube)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from scenarios.studies.factors import TYRE_TARGETS

if TYPE_CHECKING:  # the table module imports this one to plot itself
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from scenarios.studies.sweep.table import SweepTable

__all__ = ["plot", "draw", "filled_map", "label"]


def plot(table: SweepTable, path: str | os.PathLike[str] | None = None,
         metrics: Sequence[str] | None = None, title: str | None = None,
         ax: Axes | None = None) -> Figure:
    """Metric against parameter (one swept input), a filled map with contours (a 2-D grid, the
    zero contour of an understeer gradient drawn as the neutral-steer line) or scatter against
    each input (Latin hypercube), one panel per metric (at most four). With ``ax`` (a matplotlib
    Axes) only the first metric is drawn, into it. Returns the figure; saved to path when
    given."""
    if ax is not None:
        chosen = list(metrics or table.metrics)[:1]
        draw(table, chosen[0], ax) if chosen else None
        if path is not None:
            ax.figure.savefig(path, dpi=110)
        return ax.figure
    import matplotlib.pyplot as plt
    metrics = list(metrics or table.metrics)[:4]
    fig, axes = plt.subplots(1, max(len(metrics), 1), figsize=(5.0 * max(len(metrics), 1), 4.2),
                             squeeze=False)
    for panel, metric in zip(axes[0], metrics):
        draw(table, metric, panel)
    failed = int(table.failed().sum())
    fig.suptitle(title or f"sweep: {len(table)} cases, {failed} failed")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def draw(table: SweepTable, metric: str, ax):
    """One metric of the table into the Axes ``ax`` (the panel :func:`plot` draws)."""
    ok = ~table.failed()
    inputs = table.inputs
    values = np.asarray(table.columns[metric], float)
    text = label(metric)
    unique = [np.unique(table.columns[name]) for name in inputs]
    grid2 = len(inputs) == 2 and len(unique[0]) * len(unique[1]) == len(table)
    if grid2:
        x, y = unique
        z = np.full((len(y), len(x)), np.nan)
        ix = np.searchsorted(x, table.columns[inputs[0]])
        iy = np.searchsorted(y, table.columns[inputs[1]])
        z[iy, ix] = np.where(ok, values, np.nan)
        finite = z[np.isfinite(z)]
        filled_map(ax, x, y, z, text)
        if "understeer_gradient" in metric and finite.size and finite.min() < 0.0 < finite.max():
            line = ax.contour(x, y, z, levels=[0.0], colors="white", linewidths=2.0)
            ax.clabel(line, fmt={0.0: "neutral steer"}, fontsize=8)
        ax.set_xlabel(label(inputs[0]))
        ax.set_ylabel(label(inputs[1]))
    elif len(inputs) == 1:
        ax.plot(table.columns[inputs[0]][ok], values[ok], "o-", label=text)
        ax.set_xlabel(label(inputs[0]))
        ax.set_ylabel(text)
    else:
        for name in inputs:
            ax.plot(table.columns[name][ok], values[ok], ".", label=label(name))
        ax.set_xlabel("input value (factor or SI)")
        ax.set_ylabel(text)
        ax.legend(fontsize=7)
    ax.set_title(text)
    ax.grid(True, alpha=0.3)
    return ax


def filled_map(ax, x, y, z, text: str):
    """contourf of z (len(y), len(x)) on round levels (the colour bar's ticks are round numbers,
    at most about 7 of them), with its colour bar labelled ``text``; returns the bar."""
    from matplotlib.ticker import MaxNLocator
    finite = z[np.isfinite(z)]
    if finite.size and finite.min() < finite.max():
        levels = MaxNLocator(nbins=12).tick_values(finite.min(), finite.max())
    else:
        levels = 14
    mesh = ax.contourf(x, y, z, levels=levels, cmap="viridis")
    bar = ax.figure.colorbar(mesh, ax=ax, label=text)
    bar.locator = MaxNLocator(nbins=7)
    bar.update_ticks()
    return bar


def label(name: str) -> str:
    """An axis label from a column name: words and the unit in brackets (m/s² everywhere)."""
    units = {"_deg_per_g": "deg/g", "_m_s2": "m/s²", "_1_per_s": "1/s", "_m_s": "m/s",
             "_rad_s": "rad/s", "_deg": "deg", "_rad": "rad", "_hz": "Hz", "_s": "s",
             "_kg": "kg", "_m": "m", "_n": "N", "_ratio": "-", "_count": "-"}
    for suffix, unit in units.items():
        if name.endswith(suffix):
            return f"{name[: -len(suffix)].replace('_', ' ')} [{unit}]"
    target, _, quantity = name.partition(".")
    if target in TYRE_TARGETS:
        return f"{target} {quantity.replace('_', ' ')} factor [-]"
    if target == "vehicle" and quantity:
        return label(quantity)
    return name.replace("_", " ")
