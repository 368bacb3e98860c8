"""Quantities derived from a 1987 coefficient set: stiffnesses, peaks, slopes, trail, basic curves.

Everything here is read off the equations of :mod:`tyre.mf87` (the load laws of eqs. 6-13 and the
curve of eq. 5 via :mod:`tyre.magic_formula`); nothing is re-derived. All values SI:

* slip stiffnesses are the paper's "stiffness" B C D (the slope of the curve at the point where its
  argument alpha + Sh is zero; without camber that is the slope at the origin): cornering stiffness
  [N/rad], longitudinal slip stiffness [N per unit slip ratio], aligning stiffness [N m/rad]. With
  the paper's (and ISO-W) signs Mz = -t Fy, so the aligning stiffness and the aligning-torque peak
  D are negative (Table 1 prints them negative);
* peaks: the curve peaks where C arctan(B phi) = pi/2 (:func:`tyre.magic_formula.peak_argument`);
* dFy/dalpha (Figs. 9-10) from :func:`tyre.magic_formula.slope`;
* pneumatic trail t = -Mz0/Fy0 (Figs. 11-12), with the limit alpha -> 0 handled;
* the normalized basic curves Fx0(sigma*), Fy0(sigma*) of Fig. 15 (eqs. 16, 19).

Every function takes the coefficient set first, accepts floats, numpy arrays (broadcasting,
including a batch of tyres with (M,) coefficient fields) and CasADi expressions.
"""

from __future__ import annotations

from tyre import backend as _backend
from tyre import mf87
from tyre.coefficients import MF87Coefficients
from tyre.magic_formula import peak_argument, slope
from tyre.typing import ArrayLike

# below this |alpha| [rad] the trail is taken as its limit -BCD_Mz/BCD_Fy (relative error ~alpha^2)
TRAIL_LIMIT_SLIP_ANGLE_RAD = 1e-6


def _laws(characteristic, fz, gamma=0.0):
    bk = _backend.select(fz, gamma, mf87.backend_sample(characteristic))
    return mf87.load_laws(characteristic, fz, gamma, bk), bk


# ------------------------------------------------------------------- slip stiffnesses (BCD)

def cornering_stiffness(c: MF87Coefficients, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
    """B C D of the side force [N/rad]: eq. (7) with the camber reduction of eq. (13)."""
    (B, C, D, *_), _ = _laws(c.side_force, fz, gamma)
    return B * C * D


def longitudinal_stiffness(c: MF87Coefficients, fz: ArrayLike) -> ArrayLike:
    """B C D of the brake force [N per unit slip ratio]: eq. (8)."""
    (B, C, D, *_), _ = _laws(c.brake_force, fz)
    return B * C * D


def aligning_stiffness(c: MF87Coefficients, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
    """B C D of the aligning torque [N m/rad], negative with the paper's signs: eqs. (8), (13)."""
    (B, C, D, *_), _ = _laws(c.aligning_torque, fz, gamma)
    return B * C * D


# ------------------------------------------------------------------------------- peaks

def peak_slip_angle(c: MF87Coefficients, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
    """Slip angle [rad] > 0 at the positive peak of Fy0: u/B - Sh, u = B(alpha+Sh) at the peak."""
    (B, C, _, E, Sh, _), bk = _laws(c.side_force, fz, gamma)
    return peak_argument(C, E, bk) / B - Sh


def peak_slip_ratio(c: MF87Coefficients, fz: ArrayLike) -> ArrayLike:
    """Braking slip ratio (< 0) at the peak of Fx0 [1].

    In driving (the extension of :mod:`tyre.mf87`) the same peak force is reached at
    kappa_m/(1 - 2 kappa_m) with kappa_m the magnitude returned here.
    """
    (B, C, _, E, _, _), bk = _laws(c.brake_force, fz)
    return -peak_argument(C, E, bk) / B


def peak_aligning_slip_angle(c: MF87Coefficients, fz: ArrayLike,
                             gamma: ArrayLike = 0.0) -> ArrayLike:
    """Slip angle [rad] at the extreme of Mz0 (its negative peak for alpha > 0)."""
    (B, C, _, E, Sh, _), bk = _laws(c.aligning_torque, fz, gamma)
    return peak_argument(C, E, bk) / B - Sh


def peak_side_force(c: MF87Coefficients, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
    """Largest Fy0 [N]: D + Sv (eqs. 5, 6, 12)."""
    (_, _, D, _, _, Sv), _ = _laws(c.side_force, fz, gamma)
    return D + Sv


def peak_longitudinal_force(c: MF87Coefficients, fz: ArrayLike) -> ArrayLike:
    """Largest |Fx0| [N]: D of eq. (6); braking peaks at -D, driving at +D."""
    (_, _, D, *_), _ = _laws(c.brake_force, fz)
    return D


def peak_aligning_torque(c: MF87Coefficients, fz: ArrayLike, gamma: ArrayLike = 0.0) -> ArrayLike:
    """Extreme Mz0 for alpha > 0 [N m], negative: D + Sv (eqs. 5, 6, 12)."""
    (_, _, D, _, _, Sv), _ = _laws(c.aligning_torque, fz, gamma)
    return D + Sv


def side_friction_coefficient(c: MF87Coefficients, fz: ArrayLike) -> ArrayLike:
    """mu_y = D/Fz of the side force [1] (zero camber)."""
    (_, _, D, *_), _ = _laws(c.side_force, fz)
    return D / fz


def longitudinal_friction_coefficient(c: MF87Coefficients, fz: ArrayLike) -> ArrayLike:
    """mu_x = D/Fz of the brake force [1]."""
    (_, _, D, *_), _ = _laws(c.brake_force, fz)
    return D / fz


# ---------------------------------------------------------------- slope and trail, Figs. 9-12

def cornering_slope(c: MF87Coefficients, alpha: ArrayLike, fz: ArrayLike,
                    gamma: ArrayLike = 0.0) -> ArrayLike:
    """dFy0/dalpha [N/rad] at slip angle alpha [rad] (Fig. 9; against Fy0 it is Fig. 10)."""
    bk = _backend.select(alpha, fz, gamma, mf87.backend_sample(c))
    fz_eval, factor = mf87._load_floor(fz, bk)
    B, C, D, E, Sh, _ = mf87.load_laws(c.side_force, fz_eval, gamma, bk)
    return factor * slope(alpha, B, C, D, E, Sh, bk)


def pneumatic_trail(c: MF87Coefficients, alpha: ArrayLike, fz: ArrayLike, gamma: ArrayLike = 0.0,
                    limit_slip_angle_rad: float = TRAIL_LIMIT_SLIP_ANGLE_RAD) -> ArrayLike:
    """t = -Mz0/Fy0 [m] at slip angle alpha [rad] (Figs. 11-12).

    At alpha -> 0 (zero camber) both vanish; for |alpha| < ``limit_slip_angle_rad`` the trail is
    its limit -BCD_Mz/BCD_Fy (l'Hopital; the relative error of doing so is of order alpha^2).
    With camber Fy0 and Mz0 do not vanish together: the trail is unbounded where Fy0 = 0 (no
    limit is substituted there).
    """
    bk = _backend.select(alpha, fz, gamma, mf87.backend_sample(c))
    fy = mf87.fy0(c, alpha, fz, gamma, bk)
    mz = mf87.mz0(c, alpha, fz, gamma, bk)
    limit = -aligning_stiffness(c, fz, gamma) / cornering_stiffness(c, fz, gamma)
    use_limit = bk.where(gamma == 0.0, bk.abs(alpha) < limit_slip_angle_rad, False)
    return bk.where(use_limit, limit, -mz / bk.where(use_limit, 1.0, fy))


def slope_and_trail(c: MF87Coefficients, alpha: ArrayLike,
                    fz: ArrayLike) -> tuple[ArrayLike, ArrayLike, ArrayLike, ArrayLike]:
    """(Fy0 [N], dFy0/dalpha [N/rad], Mz0 [N m], t [m]) on a slip-angle grid at zero camber.

    Plot slope and trail against alpha (Figs. 9, 11) or against Fy0 (Figs. 10, 12).
    """
    return (mf87.fy0(c, alpha, fz), cornering_slope(c, alpha, fz),
            mf87.mz0(c, alpha, fz), pneumatic_trail(c, alpha, fz))


# --------------------------------------------------------------- normalized basic curves, Fig. 15

def normalized_basic_curves(c: MF87Coefficients, sigma_star: ArrayLike,
                            fz: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """(Fx0(sigma*), Fy0(sigma*)) [N], the magnitudes of the basic curves against normalized slip.

    The theoretical slip sigma = sigma* sigma_m (eq. 19) is turned back into the pure-slip input
    of the same |sigma| (eq. 16): braking slip kappa = -sigma/(1+sigma) for Fx0, slip angle
    alpha = arctan(sigma) for Fy0. Both curves peak at sigma* = 1 (zero camber).
    """
    bk = _backend.select(sigma_star, fz, mf87.backend_sample(c))
    sigma_xm, sigma_ym = mf87.peak_slips(c, fz, 0.0, bk)
    sigma_x = sigma_star * sigma_xm
    fx = -mf87.fx0(c, -sigma_x / (1.0 + sigma_x), fz, bk)
    fy = mf87.fy0(c, bk.atan(sigma_star * sigma_ym), fz, 0.0, bk)
    return fx, fy


def theoretical_slip(kappa: ArrayLike, alpha: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """(sigma_x, sigma_y) of eq. (16): -kappa/(1+kappa), -tan(alpha)/(1+kappa)."""
    bk = _backend.select(kappa, alpha)
    return -kappa / (1.0 + kappa), -bk.tan(alpha) / (1.0 + kappa)
