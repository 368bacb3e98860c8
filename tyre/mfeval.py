"""An MFeval-compatible entry point: MFeval's input columns, ISO-W signs, output columns and names.

    import tyre.mfeval
    # inputs as MFeval takes them: one row per point, columns [Fz kappa alpha gamma phit Vx (P) (omega)]
    # (N, -, rad, rad, 1/m, m/s, Pa, rad/s), alpha and gamma in ISO-W signs (positive alpha gives
    # NEGATIVE Fy with a .tir file, as in MF-Tyre, MFeval and a supplier's plots)
    out = tyre.mfeval.evaluate("my_tyre.tir", inputs, use_mode=121)   # (n, 30), MFeval's columns
    fy = out[:, tyre.mfeval.COLUMN["Fy"]]                              # or evaluate_columns(...)["Fy"]

Conventions. The rest of the project (``tyre.load(...).forces(kappa, alpha, fz, gamma)``, the
vehicle models) takes the slip angle and camber in the signs of the 1987 paper: tan(alpha) =
-V_sy/V_x, so positive alpha gives positive Fy, and positive gamma leans the wheel top towards +y.
MF-Tyre, MFeval and .tir files use ISO-W: tan(alpha_W) = V_sy/|V_x| and gamma_W positive leaning
towards -y. The axes (x forward, y left, z up) are the same, so:

    alpha_project = -alpha_ISO-W        gamma_project = -gamma_ISO-W
    kappa, Fz, Fx, Fy, Mz, Mx, My       unchanged

``evaluate`` does that conversion for you: its inputs and outputs are in ISO-W as MFeval's are,
and ``evaluate(t, [[Fz, kappa, alpha_W, gamma_W, 0, Vx]])`` gives the Fx, Fy, Mz of
``t.forces(kappa, -alpha_W, Fz, -gamma_W)``. The input order also differs: MFeval's rows are
[Fz, kappa, alpha, gamma, ...], the project's calls ``forces(kappa, alpha, fz, gamma)``.

TYRESIDE. A file or name is evaluated as written, whatever its TYRESIDE, as MFeval does; a tyre
mounted on the other side (``t.mounted_on("left")`` of a 'RIGHT' file) is evaluated mirrored, as
MF-Tyre would mount it: the file's tyre at -alpha_W, -gamma_W with Fy, Mx, Mz, Mzr negated.

Use modes (MFeval's three digits, e.g. 121):

* hundreds: 1 = limit checks (inputs outside the file's [*_RANGE] sections are clamped to them,
  with a :class:`tyre.mf6_tyre.RangeWarning` naming the input), 2 = no limit checks (extrapolate);
* tens: 2 = alpha* = tan(alpha) sign(Vx), gamma* = sin(gamma) (what this project always
  evaluates, book eqs. 4.E3-4.E4); 1 (MFeval's "revoke alpha_star": alpha* = alpha) is not
  implemented and raises TyreError;
* units: 1 = combined force/moment; 2 (turn slip) is not implemented and raises TyreError. The
  turn slip column phit must then be 0.

What is computed (MFeval's 30 columns, :data:`OUTPUTS`): for a .tir tyre (MF 5.2/6.1/6.2) every
column except iKya (NaN): the forces and moments, the inputs as used (after any clamping), the
effective rolling radius Re, the deflection rho = R_Omega - R_l, the contact patch 2a and 2b, the
trail t, mux, muy, the spin rate omega (from kappa and Vx unless given), the loaded radius Rl, Mzr,
the carcass stiffnesses Cx, Cy (MF 6.x; NaN where the file lacks them) and Cz, Kya (ISO-W sign),
the relaxation lengths sigmax, sigmay and Kxk. Known differences from MFeval: cos(alpha') is
exact (MFeval adds 1e-6 m/s to V_c: Mz differs by ~1e-7 of itself); no low-speed reduction
(Vx must exceed 0); Vx > 0 only (forward rolling). For a 1987 tyre (bakker1987, a fitted
.toml) only Fx, Fy, Mz, the inputs, Kya, Kxk, mux and muy (peak force over load at zero slip)
are filled; the other columns are NaN.
"""

from __future__ import annotations

import warnings
from os import PathLike
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from tyre.errors import TyreError
from tyre.typing import ArrayLike

if TYPE_CHECKING:
    from tyre.base import Tyre

__all__ = ["evaluate", "evaluate_columns", "evaluate_frame", "OUTPUTS", "COLUMN", "INPUTS",
           "project_angles", "iso_w_angles", "parse_use_mode"]

INPUTS = ("Fz", "kappa", "alpha", "gamma", "phit", "Vx", "P", "omega")
OUTPUTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz", "kappa", "alpha", "gamma", "phit", "Vx", "P", "Re",
           "rho", "2a", "t", "mux", "muy", "omega", "Rl", "2b", "Mzr", "Cx", "Cy", "Cz", "Kya",
           "sigmax", "sigmay", "iKya", "Kxk")
COLUMN = {name: i for i, name in enumerate(OUTPUTS)}   # output name -> column index (0-based)


def project_angles(alpha_iso_w: ArrayLike,
                   gamma_iso_w: ArrayLike = 0.0) -> tuple[ArrayLike, ArrayLike]:
    """(alpha, gamma) in the project's signs from ISO-W (MF-Tyre/MFeval) slip angle and camber."""
    return -np.asarray(alpha_iso_w, float), -np.asarray(gamma_iso_w, float)


def iso_w_angles(alpha: ArrayLike, gamma: ArrayLike = 0.0) -> tuple[ArrayLike, ArrayLike]:
    """(alpha_W, gamma_W) in ISO-W (MF-Tyre/MFeval) signs from the project's slip angle, camber."""
    return -np.asarray(alpha, float), -np.asarray(gamma, float)


def parse_use_mode(use_mode: int) -> tuple[str, bool, bool]:
    """(ranges, alpha_star, turn_slip) of an MFeval use mode; TyreError if it is not one."""
    if isinstance(use_mode, bool) or not isinstance(use_mode, (int, np.integer)) or \
            not 100 <= int(use_mode) <= 999:
        raise TyreError(f"use_mode = {use_mode!r}; expected MFeval's three digits, e.g. 121 "
                        f"(limits checked, alpha*, combined) or 221 (no limit checks)")
    hundreds, tens, units = (int(use_mode) // 100, int(use_mode) // 10 % 10, int(use_mode) % 10)
    if hundreds not in (1, 2) or tens not in (1, 2) or units not in (1, 2):
        raise TyreError(f"use_mode = {use_mode}: each digit is 1 or 2 (hundreds: limit checks "
                        f"1 on / 2 off; tens: alpha* 1 off / 2 on; units: 1 combined, 2 turn "
                        f"slip)")
    if tens == 1:
        raise TyreError(f"use_mode = {use_mode}: alpha* = alpha (MFeval's 'revoke alpha_star', "
                        f"tens digit 1) is not implemented; this project always evaluates alpha* "
                        f"= tan(alpha), gamma* = sin(gamma): use {hundreds}2{units}")
    if units == 2:
        raise TyreError(f"use_mode = {use_mode}: turn slip (units digit 2) is not implemented; "
                        f"use {hundreds}{tens}1 with phit = 0")
    return ("clamp" if hundreds == 1 else "extrapolate"), True, False


def _as_tyre(tyre_or_file):
    import tyre
    if isinstance(tyre_or_file, tyre.Tyre):
        return tyre_or_file
    return tyre.load(tyre_or_file)


def _inputs(inputs) -> np.ndarray:
    array = np.asarray(inputs, dtype=float)
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or not 6 <= array.shape[1] <= 8:
        raise TyreError(f"inputs have shape {np.shape(inputs)}; expected rows of 6 to 8 columns "
                        f"[Fz kappa alpha gamma phit Vx (P) (omega)] as MFeval takes them")
    if not np.all(np.isfinite(array)):
        row, col = np.argwhere(~np.isfinite(array))[0]
        raise TyreError(f"inputs[{row}, {col}] ({INPUTS[col]}) = {array[row, col]!r} is not a "
                        f"finite number")
    if np.any(array[:, 4] != 0.0):
        row = int(np.argmax(array[:, 4] != 0.0))
        raise TyreError(f"inputs[{row}, 4] (phit) = {array[row, 4]!r} 1/m: turn slip is not "
                        f"implemented; phit must be 0")
    if np.any(array[:, 5] <= 0.0):
        row = int(np.argmax(array[:, 5] <= 0.0))
        raise TyreError(f"inputs[{row}, 5] (Vx) = {array[row, 5]!r} m/s: only forward rolling "
                        f"(Vx > 0) is evaluated")
    return array


def evaluate(tyre_or_file: Tyre | str | PathLike[str], inputs: npt.ArrayLike,
             use_mode: int = 121) -> np.ndarray:
    """MFeval's ``mfeval(parameterSource, inputsMF, useMode)``: an (n, 30) array of the columns
    :data:`OUTPUTS` (NaN where not computed; module docstring), ISO-W signs and SI.

    ``tyre_or_file`` is a tyre.Tyre, a .tir path or a shipped name; ``inputs`` an (n, 6..8)
    array [Fz kappa alpha gamma phit Vx (P) (omega)] in ISO-W signs.
    """
    columns = evaluate_columns(tyre_or_file, inputs, use_mode)
    return np.column_stack([columns[name] for name in OUTPUTS])


def evaluate_frame(tyre_or_file: Tyre | str | PathLike[str], inputs: npt.ArrayLike,
                   use_mode: int = 121) -> Any:
    """:func:`evaluate` as a pandas DataFrame with MFeval's column names (needs pandas)."""
    try:
        import pandas as pd
    except ImportError:
        raise ModuleNotFoundError("evaluate_frame() needs pandas, which is not installed: pip "
                                  "install 'magic-formula-vd[pandas]'", name="pandas") from None
    return pd.DataFrame(evaluate_columns(tyre_or_file, inputs, use_mode))


def evaluate_columns(tyre_or_file: Tyre | str | PathLike[str], inputs: npt.ArrayLike,
                     use_mode: int = 121) -> dict[str, np.ndarray]:
    """:func:`evaluate` as a dict: MFeval's output name -> (n,) array."""
    ranges, _, _ = parse_use_mode(use_mode)
    t = _as_tyre(tyre_or_file)
    x = _inputs(inputs)
    from tyre.mf6_tyre import MF6Tyre
    if isinstance(t, MF6Tyre):
        return _mf6_columns(t, x, ranges)
    return _generic_columns(t, x)


def _nan(n: int) -> np.ndarray:
    return np.full(n, np.nan)


def _generic_columns(t, x: np.ndarray) -> dict[str, np.ndarray]:
    """Any project tyre through its interface: the angles mirrored into the project's signs."""
    n = len(x)
    fz, kappa, alpha_w, gamma_w, phit, vx = (x[:, i] for i in range(6))
    alpha, gamma = project_angles(alpha_w, gamma_w)
    fx, fy, mz = (np.broadcast_to(np.asarray(v, float), (n,)).copy()
                  for v in t.forces(kappa, alpha, fz, gamma))
    out = {name: _nan(n) for name in OUTPUTS}
    out.update(Fx=fx, Fy=fy, Fz=fz.copy(), Mz=mz, kappa=kappa.copy(), alpha=alpha_w.copy(),
               gamma=gamma_w.copy(), phit=phit.copy(), Vx=vx.copy())
    if x.shape[1] > 6:
        out["P"] = x[:, 6].copy()
    if x.shape[1] > 7:
        out["omega"] = x[:, 7].copy()

    def each(function, *args):
        try:
            return np.array([float(function(*a)) for a in zip(*args)])
        except (TyreError, TypeError, ValueError, AttributeError, NotImplementedError):
            return _nan(n)

    out["Kya"] = -each(t.cornering_stiffness, fz, gamma)          # ISO-W: Kya < 0
    out["Kxk"] = each(lambda f: t.longitudinal_stiffness(f), fz)
    with np.errstate(divide="ignore", invalid="ignore"):
        out["mux"] = each(lambda f: t.peak_longitudinal_force(f), fz) / fz
        out["muy"] = each(t.peak_side_force, fz, gamma) / fz
    return out


def _mf6_columns(t, x: np.ndarray, ranges: str) -> dict[str, np.ndarray]:
    from tyre import mf6
    from tyre.mf6_tyre import RangeWarning
    p = t.coefficients
    n = len(x)
    fz, kappa, alpha_w, gamma_w, phit, vx = (x[:, i].copy() for i in range(6))
    pressure = x[:, 6].copy() if x.shape[1] > 6 else np.full(n, float(t.pressure_pa))
    if p.version == "5.2":
        pressure = np.full(n, float(t.pressure_pa))   # MF 5.2 has no pressure terms
    if ranges == "clamp":
        alpha_p, gamma_p = project_angles(alpha_w, gamma_w)
        for message in t.out_of_range(kappa, alpha_p, fz, gamma_p):
            warnings.warn(RangeWarning(message + "; clamped to it (MFeval use mode 1xx)"),
                          stacklevel=3)
    # a tyre mounted on the other side than its TYRESIDE (MF6Tyre.mounted_on): the file's tyre
    # at -alpha_W, -gamma_W, with Fy, Mx, Mz, Mzr negated (tyre.mf6_tyre module docstring)
    side = -1.0 if t.mirrored else 1.0
    alpha_w, gamma_w = side * alpha_w, side * gamma_w
    out = mf6.steady_state(p, kappa, alpha_w, fz, gamma_w, pressure, vx, ranges)
    k, a, f, g, pr, fz_mz, _, _ = mf6.prepare(p, kappa, alpha_w, fz, gamma_w, pressure, ranges)
    omega = x[:, 7].copy() if x.shape[1] > 7 else mf6.angular_speed(p, k, f, vx, pr)
    re = mf6.effective_rolling_radius(p, f, omega, pr)
    rl = mf6.loaded_radius(p, fz_mz, out.longitudinal_force_n, out.lateral_force_n, g, omega, pr)
    half_length, half_width = mf6.contact_patch(p, f, pr)
    free = mf6.free_radius(p, omega)
    cz = p.VERTICAL_STIFFNESS * mf6._stiffness_pressure(p, pr)
    kxk = np.asarray(out.longitudinal_slip_stiffness_n, float)
    kya = np.asarray(out.cornering_stiffness_n_per_rad, float)
    if p.version == "5.2":
        try:
            sigma_x, sigma_y = mf6.relaxation_lengths(p, f, pr, ranges)
        except (TyreError, AttributeError, TypeError):
            sigma_x = sigma_y = _nan(n)
        cx = cy = _nan(n)
    else:
        missing = [key for key in mf6.RELAXATION_KEYS[p.version] if key in p.defaults_applied]
        if missing:
            cx = cy = sigma_x = sigma_y = _nan(n)
        else:
            cx, cy = mf6.carcass_stiffnesses(p, f, pr)
            sigma_x, sigma_y = np.abs(kxk) / cx, np.abs(kya) / cy   # at the point's slip, camber
    full = lambda v: np.broadcast_to(np.asarray(v, float), (n,)).copy()  # noqa: E731
    return {
        "Fx": full(out.longitudinal_force_n), "Fy": full(side * out.lateral_force_n),
        "Fz": full(fz), "Mx": full(side * out.overturning_moment_nm),
        "My": full(out.rolling_resistance_moment_nm), "Mz": full(side * out.aligning_torque_nm),
        "kappa": full(k), "alpha": full(side * a), "gamma": full(side * g),
        "phit": full(phit), "Vx": full(vx), "P": full(pr), "Re": full(re),
        "rho": full(np.maximum(free - rl, 0.0)), "2a": full(2.0 * half_length),
        "t": full(out.pneumatic_trail_m), "mux": full(out.longitudinal_friction),
        "muy": full(out.lateral_friction), "omega": full(omega), "Rl": full(rl),
        "2b": full(2.0 * half_width), "Mzr": full(side * out.residual_torque_nm), "Cx": full(cx),
        "Cy": full(cy), "Cz": full(cz), "Kya": full(kya), "sigmax": full(sigma_x),
        "sigmay": full(sigma_y), "iKya": _nan(n), "Kxk": full(kxk),
    }
