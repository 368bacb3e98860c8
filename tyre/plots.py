"""Standard tyre plots in the manner of the paper's figures (SAE 870421, Figs. 6-24).

Each function returns ``(figure, columns, metrics)``:

* ``figure``  a matplotlib Figure (nothing is shown or saved here);
* ``columns`` dict name -> 1-D numpy array, all of one length, for a CSV file; every name carries
  its unit (``slip_angle_deg``, ``side_force_n_fz4000n`` ...);
* ``metrics`` dict name -> float, the unit in each name.

Axes show slip angles in degrees and slip ratios in percent (as the paper does); everything else
is SI (N, N m, m). Signs are the project's (the paper's; see docs/conventions.md): positive slip
angle gives positive Fy, braking slip and brake force are negative, Mz = -t Fy is negative for
positive slip angle. A .tir tyre is drawn in the same signs, so its side-force curve is the mirror
image of MFeval's or a supplier's ISO-W plot (alpha = -alpha_ISO-W; :mod:`tyre.mfeval`).

Your own figure: every function takes ``ax=`` -- the Axes to draw into (for the composite
figures a sequence of them, one per panel, in the order the docstring gives) -- and ``label=``
(appended to each legend entry) and ``linestyle=``, so two tyres overlay::

    fig, ax = plt.subplots()
    tyre.plots.side_force(tyre.load("bakker1987"), ax=ax, label="bakker1987")
    tyre.plots.side_force(tyre.load("MagicFormula61_Parameters"), ax=ax, label=".tir",
                          linestyle="--")

The columns carry their cases: ``columns.cases`` maps the tag in a column name
(``side_force_n_fz4000n`` has ``_fz4000n``) to that case's values (``{"vertical_load_n": 4000.0}``),
which the scenarios' CSV writer uses for a long-format table.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np

from tyre import derived, mf87
if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from tyre.base import Tyre

DEG = math.pi / 180.0
LOADS_N = (2000.0, 4000.0, 6000.0, 8000.0)
_POINTS = 601


class Columns(dict):
    """The columns of a figure (name -> 1-D array) with ``cases``: tag in the name -> the case's
    values (see the module docstring)."""

    def __init__(self, columns: Mapping[str, Any] | Iterable[tuple[str, Any]] = (),
                 cases: Mapping[str, Any] | None = None) -> None:
        super().__init__(columns)
        self.cases = dict(cases or {})


def _axes(ax, count: int, what: str):
    """``count`` Axes from what the caller passed (one Axes, a sequence or an array of them)."""
    items = list(np.ravel(np.asarray(ax, dtype=object)))
    if len(items) < count:
        raise ValueError(f"{what}: ax= needs {count} Axes (one per panel), got {len(items)}")
    return items[:count]


def _tagged(text, label):
    return f"{text}, {label}" if label else text


def _colours(n):
    return [plt.get_cmap("viridis")(x) for x in np.linspace(0.05, 0.85, n)]


def _style(ax, xlabel, ylabel, title=None):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, color="0.88", linewidth=0.7)
    ax.axhline(0.0, color="0.5", linewidth=0.6)
    ax.axvline(0.0, color="0.5", linewidth=0.6)


def _figure(rows, cols, title, width=11.0, height=8.0):
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), constrained_layout=True,
                             squeeze=False)
    fig.suptitle(title, fontsize=12)
    return fig, axes


def _label(fz):
    return f"$F_z$ = {fz / 1000:g} kN"


def _slug(text):
    """A metric/column name part: lower case, words joined by underscores ("2.5" -> "2p5")."""
    import re
    return re.sub(r"[^a-z0-9]+", "_", text.lower().replace(".", "p")).strip("_")


def _key(fz):
    return f"fz{int(round(fz))}n"


def _is_mf87(tyre):
    """True when the tyre carries 1987 coefficients (the closed forms of tyre.derived apply)."""
    from tyre.coefficients import MF87Coefficients
    return isinstance(getattr(tyre, "coefficients", None), MF87Coefficients)


def _derivative(function, x, step):
    """Central difference of function at x (numpy arrays) with the given step."""
    return (function(x + step) - function(x - step)) / (2.0 * step)


def _typifying(tyre, fz, gamma):
    """The typifying quantities of the pure-slip curves at load fz [N] and camber gamma [rad].

    A 1987 tyre has closed forms (tyre.derived); any other Tyre (e.g. a .tir MF 6.1 tyre) gets
    them from its force functions: stiffnesses from its own cornering/longitudinal stiffness or a
    central difference at zero slip (step 1e-6), peaks and peak slips as the largest value on a
    dense grid (alpha in [0, 45] deg by 0.005 deg, braking kappa in [-1, 0] by 1e-5); the
    aligning stiffness is dMz0/dalpha at zero slip (negative, ISO-W sign as tyre.derived's).
    """
    if _is_mf87(tyre):
        return {"cornering_stiffness": tyre.cornering_stiffness(fz, gamma),
                "longitudinal_stiffness": tyre.longitudinal_stiffness(fz),
                "aligning_stiffness": tyre.aligning_stiffness(fz, gamma),
                "peak_side_force": tyre.peak_side_force(fz, gamma),
                "peak_longitudinal_force": tyre.peak_longitudinal_force(fz),
                "peak_aligning_torque": tyre.peak_aligning_torque(fz, gamma),
                "peak_slip_angle": tyre.peak_slip_angle(fz, gamma),
                "peak_slip_ratio": tyre.peak_slip_ratio(fz)}
    alpha = np.linspace(0.0, 45.0 * DEG, 9001)
    kappa = np.linspace(-1.0, 0.0, 100001)
    fy = np.asarray(tyre.fy0(alpha, fz, gamma), float)
    mz = np.asarray(tyre.mz0(alpha, fz, gamma), float)
    fx = np.asarray(tyre.fx0(kappa, fz), float)
    i, j = int(np.argmax(fy)), int(np.argmin(fx))
    h = 1e-6
    return {"cornering_stiffness": tyre.cornering_stiffness(fz, gamma),
            "longitudinal_stiffness": tyre.longitudinal_stiffness(fz),
            "aligning_stiffness": float(_derivative(
                lambda a: np.asarray(tyre.mz0(a, fz, gamma), float), np.array([0.0]), h)[0]),
            "peak_side_force": fy[i], "peak_longitudinal_force": -fx[j],
            "peak_aligning_torque": float(mz[int(np.argmax(np.abs(mz)))]),  # signed
            "peak_slip_angle": alpha[i], "peak_slip_ratio": kappa[j]}  # braking: < 0


def side_force(tyre: Tyre, ax: Axes | None = None, loads_n: Sequence[float] = LOADS_N,
               alpha_max_deg: float = 15.0, gamma_deg: float = 0.0, label: str | None = None,
               linestyle: str = "-") -> Axes:
    """Pure-slip side force Fy0 [N] against slip angle [deg] at each load (cf. Fig. 6) into
    ``ax`` (a new figure when None). Returns the Axes."""
    return _characteristic(tyre, "side_force", ax, loads_n, alpha_max_deg, (-100.0, 50.0),
                           gamma_deg, label, linestyle)


def aligning_torque(tyre: Tyre, ax: Axes | None = None, loads_n: Sequence[float] = LOADS_N,
                    alpha_max_deg: float = 15.0, gamma_deg: float = 0.0, label: str | None = None,
                    linestyle: str = "-") -> Axes:
    """Pure-slip aligning torque Mz0 [N m] against slip angle [deg] at each load (cf. Fig. 7)
    into ``ax`` (a new figure when None). Returns the Axes."""
    return _characteristic(tyre, "aligning_torque", ax, loads_n, alpha_max_deg, (-100.0, 50.0),
                           gamma_deg, label, linestyle)


def longitudinal_force(tyre: Tyre, ax: Axes | None = None, loads_n: Sequence[float] = LOADS_N,
                       kappa_range_percent: tuple[float, float] = (-100.0, 50.0),
                       label: str | None = None, linestyle: str = "-") -> Axes:
    """Pure-slip longitudinal force Fx0 [N] against slip ratio [%] at each load (cf. Fig. 8)
    into ``ax`` (a new figure when None). Returns the Axes."""
    return _characteristic(tyre, "longitudinal_force", ax, loads_n, 15.0, kappa_range_percent,
                           0.0, label, linestyle)


_TITLES = {"side_force": "Side force (cf. Fig. 6)",
           "aligning_torque": "Self-aligning torque (cf. Fig. 7)",
           "longitudinal_force": "Longitudinal force (cf. Fig. 8; driving by eq. (16))"}


def _characteristic(tyre, which, ax, loads_n, alpha_max_deg, kappa_range_percent, gamma_deg,
                    label, linestyle):
    if ax is None:
        _, ax = plt.subplots(figsize=(6.0, 4.5), constrained_layout=True)
    alpha_deg = np.linspace(-alpha_max_deg, alpha_max_deg, _POINTS)
    kappa_pct = np.linspace(kappa_range_percent[0], kappa_range_percent[1], _POINTS)
    gamma = gamma_deg * DEG
    for fz, colour in zip(loads_n, _colours(len(loads_n))):
        if which == "side_force":
            x, y = alpha_deg, tyre.fy0(alpha_deg * DEG, fz, gamma)
        elif which == "aligning_torque":
            x, y = alpha_deg, tyre.mz0(alpha_deg * DEG, fz, gamma)
        else:
            x, y = kappa_pct, tyre.fx0(kappa_pct / 100.0, fz)
        ax.plot(x, y, color=colour, linestyle=linestyle, label=_tagged(_label(fz), label))
    _style_characteristic(ax, which)
    ax.legend(fontsize=8, loc="best")
    return ax


def _style_characteristic(ax, which):
    if which == "side_force":
        _style(ax, r"slip angle $\alpha$ [deg]", r"side force $F_{y0}$ [N]", _TITLES[which])
    elif which == "aligning_torque":
        _style(ax, r"slip angle $\alpha$ [deg]", r"aligning torque $M_{z0}$ [N m]",
               _TITLES[which])
    else:
        _style(ax, r"slip ratio $\kappa$ [%]  (< 0 braking)", r"longitudinal force $F_{x0}$ [N]",
               _TITLES[which])


def pure_slip(tyre: Tyre, loads_n: Sequence[float] = LOADS_N, alpha_max_deg: float = 15.0,
              kappa_range_percent: tuple[float, float] = (-100.0, 50.0), gamma_deg: float = 0.0,
              ax: Axes | Sequence[Axes] | None = None, label: str | None = None,
              linestyle: str = "-") -> tuple[Figure, Columns, dict[str, Any]]:
    """Fy0 and Mz0 against slip angle, Fx0 against slip ratio at several loads (Figs. 6-8).

    ``ax``: three Axes (Fy0, Mz0, Fx0) to draw into instead of a new figure with its table of
    typifying quantities; ``label``/``linestyle`` tell this tyre's curves apart."""
    alpha_deg = np.linspace(-alpha_max_deg, alpha_max_deg, _POINTS)
    kappa_pct = np.linspace(kappa_range_percent[0], kappa_range_percent[1], _POINTS)
    gamma = gamma_deg * DEG
    if ax is None:
        fig, axes = _figure(2, 2, f"Pure slip characteristics, {tyre.name}"
                            + (f", camber {gamma_deg:g} deg" if gamma_deg else ""))
        ax_fy, ax_mz, ax_fx, ax_tab = axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1]
    else:
        (ax_fy, ax_mz, ax_fx), ax_tab = _axes(ax, 3, "pure_slip"), None
        fig = ax_fy.figure
    columns = Columns({"slip_angle_deg": alpha_deg, "slip_ratio_percent": kappa_pct})
    metrics = {}
    rows = []
    for fz, colour in zip(loads_n, _colours(len(loads_n))):
        fy = tyre.fy0(alpha_deg * DEG, fz, gamma)
        mz = tyre.mz0(alpha_deg * DEG, fz, gamma)
        fx = tyre.fx0(kappa_pct / 100.0, fz)
        name = _tagged(_label(fz), label)
        ax_fy.plot(alpha_deg, fy, color=colour, linestyle=linestyle, label=name)
        ax_mz.plot(alpha_deg, mz, color=colour, linestyle=linestyle, label=name)
        ax_fx.plot(kappa_pct, fx, color=colour, linestyle=linestyle, label=name)
        k = _key(fz)
        columns.cases[f"_{k}"] = {"vertical_load_n": float(fz)}
        columns[f"side_force_n_{k}"] = fy
        columns[f"aligning_torque_n_m_{k}"] = mz
        columns[f"longitudinal_force_n_{k}"] = fx
        q = _typifying(tyre, fz, gamma)
        values = {
            f"cornering_stiffness_n_per_deg_{k}": q["cornering_stiffness"] * DEG,
            f"longitudinal_stiffness_n_per_percent_{k}": q["longitudinal_stiffness"] / 100,
            f"aligning_stiffness_n_m_per_deg_{k}": q["aligning_stiffness"] * DEG,
            f"peak_side_force_n_{k}": q["peak_side_force"],
            f"peak_longitudinal_force_n_{k}": q["peak_longitudinal_force"],
            f"peak_aligning_torque_n_m_{k}": q["peak_aligning_torque"],
            f"peak_slip_angle_deg_{k}": q["peak_slip_angle"] / DEG,
            f"peak_slip_ratio_percent_{k}": q["peak_slip_ratio"] * 100,
        }
        metrics.update({name: float(v) for name, v in values.items()})
        rows.append([f"{fz / 1000:g}", f"{values[f'cornering_stiffness_n_per_deg_{k}']:.0f}",
                     f"{values[f'peak_side_force_n_{k}']:.0f}",
                     f"{values[f'peak_slip_angle_deg_{k}']:.1f}",
                     f"{values[f'longitudinal_stiffness_n_per_percent_{k}']:.0f}",
                     f"{values[f'peak_longitudinal_force_n_{k}']:.0f}",
                     f"{values[f'peak_slip_ratio_percent_{k}']:.1f}",
                     f"{values[f'aligning_stiffness_n_m_per_deg_{k}']:.1f}"])
    _style_characteristic(ax_fy, "side_force")
    _style_characteristic(ax_mz, "aligning_torque")
    _style_characteristic(ax_fx, "longitudinal_force")
    for panel in (ax_fy, ax_mz, ax_fx):
        panel.legend(fontsize=8, loc="best")
    if ax_tab is None:
        return fig, columns, metrics
    ax_tab.axis("off")
    table = ax_tab.table(
        cellText=rows, loc="center", cellLoc="center",
        colLabels=["$F_z$\n[kN]", "BCD$_y$\n[N/deg]", "$D_y$\n[N]", r"$\alpha_m$" + "\n[deg]",
                   "BCD$_x$\n[N/%]", "$D_x$\n[N]", r"$\kappa_m$" + "\n[%]",
                   "BCD$_z$\n[N m/deg]"])
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    table.scale(1.0, 2.2)
    ax_tab.set_title("Typifying quantities (stiffness BCD, peak D, peak slip)", fontsize=10)
    return fig, columns, metrics


def slope_and_trail(tyre: Tyre, loads_n: Sequence[float] = LOADS_N, alpha_max_deg: float = 15.0,
                    ax: Axes | Sequence[Axes] | None = None, label: str | None = None,
                    linestyle: str = "-") -> tuple[Figure, Columns, dict[str, Any]]:
    """dFy0/dalpha and pneumatic trail against slip angle and side force (Figs. 9-12).

    ``ax``: four Axes (slope vs alpha, slope vs Fy, trail vs alpha, trail vs Fy) to draw into.

    A 1987 tyre uses the closed forms of tyre.derived; any other Tyre its force functions: the
    slope by a central difference (step 1e-6 rad), the trail -Mz0/Fy0 with its limit at alpha = 0
    taken from the first grid point (-dMz0/dalpha / dFy0/dalpha at zero slip, l'Hopital).
    """
    alpha_deg = np.linspace(0.0, alpha_max_deg, _POINTS)
    alpha = alpha_deg * DEG
    if ax is None:
        fig, axes = _figure(2, 2, f"Slope of the side force and pneumatic trail, {tyre.name}")
    else:
        axes = np.array(_axes(ax, 4, "slope_and_trail"), dtype=object).reshape(2, 2)
        fig = axes[0, 0].figure
    columns = Columns({"slip_angle_deg": alpha_deg})
    metrics = {}
    for fz, colour in zip(loads_n, _colours(len(loads_n))):
        if _is_mf87(tyre):
            fy, dfy, mz, trail = derived.slope_and_trail(tyre.coefficients, alpha, fz)
        else:
            fy, dfy, mz, trail = _slope_and_trail_numeric(tyre, alpha, fz)
        k = _key(fz)
        columns.cases[f"_{k}"] = {"vertical_load_n": float(fz)}
        line = dict(color=colour, linestyle=linestyle, label=_tagged(_label(fz), label))
        axes[0, 0].plot(alpha_deg, dfy * DEG, **line)
        axes[0, 1].plot(fy, dfy * DEG, **line)
        axes[1, 0].plot(alpha_deg, trail, **line)
        axes[1, 1].plot(fy, trail, **line)
        columns[f"side_force_n_{k}"] = fy
        columns[f"cornering_slope_n_per_deg_{k}"] = dfy * DEG
        columns[f"aligning_torque_n_m_{k}"] = mz
        columns[f"pneumatic_trail_m_{k}"] = trail
        metrics[f"pneumatic_trail_at_zero_slip_m_{k}"] = float(trail[0])
        # slip angle where the trail vanishes (Mz0 changes sign), if inside the range
        crossing = np.nonzero(np.diff(np.sign(trail)) != 0)[0]
        if crossing.size:
            i = crossing[0]
            a0 = alpha_deg[i] - trail[i] * (alpha_deg[i + 1] - alpha_deg[i]) / (trail[i + 1] - trail[i])
            metrics[f"zero_trail_slip_angle_deg_{k}"] = float(a0)
    _style(axes[0, 0], r"slip angle $\alpha$ [deg]", r"$dF_{y0}/d\alpha$ [N/deg]",
           r"Slope against slip angle (cf. Fig. 9)")
    _style(axes[0, 1], r"side force $F_{y0}$ [N]", r"$dF_{y0}/d\alpha$ [N/deg]",
           r"Slope against side force (cf. Fig. 10)")
    _style(axes[1, 0], r"slip angle $\alpha$ [deg]", r"pneumatic trail $t = -M_{z0}/F_{y0}$ [m]",
           "Trail against slip angle (cf. Fig. 11)")
    _style(axes[1, 1], r"side force $F_{y0}$ [N]", r"pneumatic trail $t = -M_{z0}/F_{y0}$ [m]",
           "Trail against side force (cf. Fig. 12)")
    for panel in axes.flat:
        panel.legend(fontsize=8, loc="best")
    return fig, columns, metrics


def _slope_and_trail_numeric(tyre, alpha, fz, step=1e-6):
    """(Fy0, dFy0/dalpha, Mz0, t) of any Tyre from its force functions (zero camber)."""
    fy0 = lambda a: np.asarray(tyre.fy0(a, fz, 0.0), float)  # noqa: E731
    mz0 = lambda a: np.asarray(tyre.mz0(a, fz, 0.0), float)  # noqa: E731
    fy, mz = fy0(alpha), mz0(alpha)
    dfy = _derivative(fy0, alpha, step)
    small = np.abs(fy) < 1e-9 * max(1.0, float(np.max(np.abs(fy))))
    with np.errstate(all="ignore"):
        trail = np.where(small, -_derivative(mz0, alpha, step) / dfy,
                         -mz / np.where(small, 1.0, fy))
    return fy, dfy, mz, trail


def normalized_basic_curves(tyre: Tyre, loads_n: Sequence[float] = LOADS_N,
                            sigma_star_max: float = 4.0, ax: Axes | Sequence[Axes] | None = None,
                            label: str | None = None) -> tuple[Figure, Columns, dict[str, Any]]:
    """The basic curves Fx0, Fy0 against normalized slip sigma* (Fig. 15; eqs. 16, 19).

    ``ax``: two Axes (the basic forces, the forces over their peaks) to draw into.

    The normalized slip and the basic curves are the 1987 model's combined-slip construction:
    a tyre without 1987 coefficients raises tyre.TyreError.
    """
    if not _is_mf87(tyre):
        from tyre.errors import TyreError
        raise TyreError(f"normalized basic curves need a 1987 (MF87) tyre; got {tyre.name}"
                        f" (MF {getattr(tyre, 'version', '?')})")
    c = tyre.coefficients
    s = np.linspace(0.0, sigma_star_max, _POINTS)
    if ax is None:
        fig, axes = _figure(1, 2, f"Normalized basic characteristics, {tyre.name}", height=4.6)
    else:
        axes = np.array(_axes(ax, 2, "normalized_basic_curves"), dtype=object).reshape(1, 2)
        fig = axes[0, 0].figure
    columns = Columns({"normalized_slip": s})
    metrics = {}
    for fz, colour in zip(loads_n, _colours(len(loads_n))):
        fx, fy = derived.normalized_basic_curves(c, s, fz)
        k = _key(fz)
        columns.cases[f"_{k}"] = {"vertical_load_n": float(fz)}
        fy_name = _tagged(rf"$F_{{y0}}$, {_label(fz)}", label)
        fx_name = _tagged(rf"$F_{{x0}}$, {_label(fz)}", label)
        axes[0, 0].plot(s, fy, color=colour, label=fy_name)
        axes[0, 0].plot(s, fx, color=colour, linestyle="--", label=fx_name)
        axes[0, 1].plot(s, fy / fy.max(), color=colour, label=fy_name)
        axes[0, 1].plot(s, fx / fx.max(), color=colour, linestyle="--", label=fx_name)
        columns[f"basic_side_force_n_{k}"] = fy
        columns[f"basic_longitudinal_force_n_{k}"] = fx
        sigma_xm, sigma_ym = mf87.peak_slips(c, fz)
        metrics[f"peak_theoretical_slip_x_{k}"] = float(sigma_xm)
        metrics[f"peak_theoretical_slip_y_{k}"] = float(sigma_ym)
        metrics[f"direction_factor_limit_{k}"] = float(sigma_ym / sigma_xm)
    _style(axes[0, 0], r"normalized slip $\sigma^*$ [-]", "basic force [N]",
           r"$F_{x0}(\sigma^*)$ (dashed), $F_{y0}(\sigma^*)$ (solid) (cf. Fig. 15)")
    _style(axes[0, 1], r"normalized slip $\sigma^*$ [-]", "basic force / its peak [-]",
           r"Both peak at $\sigma^*$ = 1")
    axes[0, 0].legend(fontsize=7, ncol=2, loc="lower right")
    axes[0, 1].axvline(1.0, color="0.4", linestyle=":", linewidth=0.8,
                       label=r"$\sigma^*$ = 1 (peak)")
    axes[0, 1].legend(fontsize=7, ncol=2, loc="lower right")
    return fig, columns, metrics


def combined_slip(tyre: Tyre, alphas_deg: Sequence[float] = (2.0, 5.0), fz: float = 4000.0,
                  kappa_min_percent: float = -100.0, compare_with: Tyre | None = None,
                  compare_label: str | None = None, ax: Axes | Sequence[Axes] | None = None,
                  label: str | None = None,
                  linestyle: str = "-") -> tuple[Figure, Columns, dict[str, Any]]:
    """Combined braking and cornering at fixed slip angles (cf. Figs. 19-24).

    Fx and Fy against kappa, Fy against Fx, Mz against Fx and against kappa. ``compare_with``
    (another Tyre, e.g. ``tyre.with_combination("ellipse")``) is drawn dashed. ``ax``: four Axes
    (those panels, in that order) to draw into; ``label``/``linestyle`` for this tyre's curves.
    """
    kappa_pct = np.linspace(kappa_min_percent, 0.0, _POINTS)
    kappa = kappa_pct / 100.0
    if ax is None:
        fig, axes = _figure(2, 2, f"Combined braking and cornering, {tyre.name}, "
                            f"$F_z$ = {fz / 1000:g} kN")
    else:
        axes = np.array(_axes(ax, 4, "combined_slip"), dtype=object).reshape(2, 2)
        fig = axes[0, 0].figure
    columns = Columns({"slip_ratio_percent": kappa_pct})
    metrics = {}
    tyres: list[tuple[Tyre, Any, str]] = [(tyre, label or "", linestyle)]
    if compare_with is not None:
        tyres = [(tyre, label or getattr(tyre, "combination", "reference"), linestyle),
                 (compare_with, compare_label or getattr(compare_with, "combination", "other"),
                  "--")]
    colours = plt.get_cmap("tab10")
    for j, alpha_deg in enumerate(alphas_deg):
        for t, tag, style in tyres:
            fx, fy, mz = t.forces(kappa, alpha_deg * DEG, fz)
            name = rf"$\alpha$ = {alpha_deg:g} deg" + (f" ({tag})" if tag else "")
            colour = colours(j)
            axes[0, 0].plot(kappa_pct, fy, color=colour, linestyle=style, label=name)
            axes[0, 0].plot(kappa_pct, fx, color=colour, linestyle=style)
            axes[0, 1].plot(fx, fy, color=colour, linestyle=style, label=name)
            axes[1, 0].plot(fx, mz, color=colour, linestyle=style, label=name)
            axes[1, 1].plot(kappa_pct, mz, color=colour, linestyle=style, label=name)
            # names: quantity, the case (slip angle, combination law), the unit last
            key = _slug(f"alpha_{alpha_deg:g}deg" + (f"_{tag}" if tag else ""))
            columns.cases[f"_{key}"] = {"slip_angle_deg": float(alpha_deg),
                                        **({"label": tag} if tag else {})}
            columns[f"longitudinal_force_{key}_n"] = fx
            columns[f"side_force_{key}_n"] = fy
            columns[f"aligning_torque_{key}_n_m"] = mz
            i = int(np.argmin(fx))
            metrics[f"largest_brake_force_{key}_n"] = float(-fx[i])
            metrics[f"slip_ratio_at_largest_brake_force_{key}_percent"] = float(kappa_pct[i])
            metrics[f"side_force_at_zero_slip_ratio_{key}_n"] = float(fy[-1])
            metrics[f"side_force_at_lock_{key}_n"] = float(fy[0])
    _style(axes[0, 0], r"slip ratio $\kappa$ [%]  (< 0 braking)", "force [N]",
           r"$F_x$, $F_y$ against slip ratio (cf. Figs. 19-20)")
    _style(axes[0, 1], r"longitudinal force $F_x$ [N]", r"side force $F_y$ [N]",
           r"$F_y$ against $F_x$ (cf. Figs. 21-22)")
    _style(axes[1, 0], r"longitudinal force $F_x$ [N]", r"aligning torque $M_z$ [N m]",
           r"$M_z$ against $F_x$ (cf. Figs. 23-24)")
    _style(axes[1, 1], r"slip ratio $\kappa$ [%]  (< 0 braking)", r"aligning torque $M_z$ [N m]",
           r"$M_z$ against slip ratio")
    axes[0, 0].text(0.03, 0.93, r"$F_y$ (> 0)", transform=axes[0, 0].transAxes, fontsize=9)
    axes[0, 0].text(0.03, 0.05, r"$F_x$ (< 0, braking)", transform=axes[0, 0].transAxes,
                    fontsize=9)
    for panel in axes.flat:
        panel.legend(fontsize=7, loc="best")
    axes[0, 0].legend(fontsize=7, loc="center left")
    return fig, columns, metrics
