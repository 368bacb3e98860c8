"""The 1987 Magic Formula tyre model (Bakker, Nyborg & Pacejka, SAE 870421), in SI.

Axes and signs (DESIGN.md, the paper's eqs. 16-17, ISO-W): x forward in the wheel plane, y to the
left, z up. tan(alpha) = -V_sy/V_x, so positive alpha gives positive Fy; kappa = -V_sx/V_x, negative
when braking, so a braked wheel has Fx < 0; Mz = -t Fy with a positive trail. Camber gamma is
positive when the top of the wheel leans towards +y (to the left, seen from behind): with Table 3
(a11 > 0) positive gamma then gives a positive camber force, i.e. the force points the way the
wheel leans, as camber thrust does.

Every function takes its elementary functions from a backend namespace (:mod:`tyre.backend`), so the
same source evaluates floats, numpy arrays and CasADi expressions.

Treatments the paper leaves open, each stated once here:

* **Driving slip.** The brake-force formula is extended to kappa > 0 through the theoretical slip
  of eq. (16), sigma_x = -kappa/(1+kappa): one basic curve Fx0(sigma) serves braking and driving,
  as the brush model implies. Braking is exactly the printed formula; a driving slip kappa acts
  as the braking slip kappa/(1+2 kappa) with the sign of kappa, so driving peaks at the same
  force but at a larger slip ratio (kappa_m/(1-2 kappa_m)). The slope at kappa = 0 is
  continuous (BCD on both sides).
* **Lifted wheel.** For Fz <= 0 every force and torque is 0. Between 0 and ``FZ_FLOOR_N`` the
  laws are evaluated at FZ_FLOOR_N and scaled by Fz/FZ_FLOOR_N, so the forces go continuously to
  zero without the 0/0 of B = BCD/(C D) at Fz = 0.
* **Direction factor.** eqs. (25)-(26) with eps_d acting on the direction of the resultant only:
  its magnitude is that of eq. (20). This is what the paper asks of eps_d ("controls the direction
  of the total horizontal force"); it makes the model exact in pure cornering at any slip
  (where eps_d != 1 would otherwise rescale Fy), gives eqs. (21)-(22) at small slip and eqs.
  (23)-(24), direction and magnitude, at large slip with equal friction.
* **Wheel lock and |alpha| -> 90 deg.** The normalized slip is formed as a ratio
  n/d with n = hypot(kappa cos(alpha)/sigma_xm, sin(alpha)/sigma_ym) and d = (1+kappa)cos(alpha),
  (both multiplied by 1 + tan^2(alpha/2) in the code, which changes no ratio and lets one tan
  replace a cos and a sin), so every quantity stays finite when d -> 0 (kappa = -1, or
  alpha = +-90 deg): sigma* -> inf, the
  basic curves are evaluated at their sliding end (kappa -> 1, alpha -> 90 deg); the force
  points exactly against the slip velocity where the two sliding ends are equal,
  Fx0(lock) = Fy0(90 deg) (eqs. 23-24 assume equal friction), and within a few degrees of it
  otherwise (bakker1987 at 4 kN, alpha = 10 deg: 1.5 deg; at most 4.1 deg, near 43 deg;
  docs/deviations.md).
* **Camber shift at |alpha| -> 90 deg.** The effective slip angle alpha + dSh_y is held within
  +-90 deg (the input alpha is checked to lie there), so the camber shift cannot carry a sliding
  tyre past sideways and turn its longitudinal force round.
* **Relaxation lengths** (the paper has no transient model): sigma_kappa = C_kappa/C_cx and
  sigma_alpha = C_alpha/C_cy, the slip stiffnesses of eqs. (7)-(8) (at the load) over the
  longitudinal and lateral carcass stiffnesses C_cx, C_cy of eq. (30) (CombinedSlip; defaults
  400 and 150 kN/m). This is the relation of the single-contact-point (stretched-string)
  transient model, sigma = C_F/C_c (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, ch. 7),
  which MF 6.1/6.2 use with the file's overall carcass stiffnesses (Besselink, Schmeitz &
  Pacejka 2010, eq. 19; :func:`tyre.mf6.relaxation_lengths`). bakker1987 at 4 kN: 0.32 m and
  0.39 m, within the passenger-car ranges 0.1-0.35 m and 0.3-0.6 m of the MF 6.1 sample sets.
  The carcass stiffnesses are taken independent of the load, so sigma follows C(Fz).
* **Camber in combined slip** (the paper's combined model is at zero camber). The camber
  horizontal shift acts as a slip angle (alpha + dSh_y in sigma_y), the stiffness and curvature
  changes enter the basic curves, the vertical shifts dSv are added unchanged; the aligning torque
  keeps its own horizontal shift through a correction evaluated at the signed equivalent slip
  angle. Combined slip then equals the pure formulas exactly when kappa = 0 at any camber, and
  when alpha = 0 at zero camber.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from tyre import backend as _backend
from tyre.coefficients import MF87Coefficients
from tyre.coefficients import backend_sample, load_laws  # noqa: F401 (the laws, eqs. 6-13)
from tyre.magic_formula import curve, peak_argument
from tyre.typing import ArrayLike

FZ_FLOOR_N = 1.0  # below this load the forces are scaled linearly to zero (see module docstring)


def _load_floor(fz, bk):
    """(load at which the laws are evaluated, factor on the result): the lifted-wheel treatment."""
    fz_eval = bk.fmax(fz, FZ_FLOOR_N)
    return fz_eval, bk.fmax(fz, 0.0) / fz_eval


def signed_braking_slip(kappa, bk):
    """The braking slip ratio that has the same theoretical slip |sigma_x| as kappa, signed.

    kappa for kappa <= 0 (the printed formula); kappa/(1+2 kappa) for driving (eq. 16 applied to
    both sides): kappa / (1 + kappa + |kappa|).
    """
    return kappa / (1.0 + kappa + bk.abs(kappa))


_signed_braking_slip = signed_braking_slip   # the former private name (tyre.fit)


def fx0(c: MF87Coefficients, kappa, fz, bk=None):
    """Pure-slip longitudinal force [N] at slip ratio kappa and load fz [N]. Appendix, brake force."""
    bk = bk or _backend.select(kappa, fz, backend_sample(c))
    fz_eval, factor = _load_floor(fz, bk)
    B, C, D, E, _, _ = load_laws(c.brake_force, fz_eval, 0.0, bk)
    return factor * curve(signed_braking_slip(kappa, bk), B, C, D, E, bk=bk)


def stiffnesses(c: MF87Coefficients, fz, bk=None):
    """(C_kappa, C_alpha) = (|B C D| of Fx0, |B C D| of Fy0) at load fz [N], zero camber (eqs. 7-8).

    Evaluated at max(fz, FZ_FLOOR_N) without the lifted-wheel factor, so a model jacobian built
    on them stays regular when a wheel lifts.
    """
    bk = bk or _backend.select(fz, backend_sample(c))
    fz_eval = bk.fmax(fz, FZ_FLOOR_N)
    bx, cx, dx, *_ = load_laws(c.brake_force, fz_eval, 0.0, bk)
    by, cy, dy, *_ = load_laws(c.side_force, fz_eval, 0.0, bk)
    return bk.abs(bx * cx * dx), bk.abs(by * cy * dy)


def relaxation_lengths(c: MF87Coefficients, fz, bk=None):
    """(sigma_kappa, sigma_alpha) [m] = (C_kappa / C_cx, C_alpha / C_cy) at load fz [N]
    (module docstring, "Relaxation lengths"): the slip stiffnesses of :func:`stiffnesses` over
    the carcass stiffnesses of eq. (30)."""
    bk = bk or _backend.select(fz, backend_sample(c))
    c_kappa, c_alpha = stiffnesses(c, fz, bk)
    return (c_kappa / c.combined.longitudinal_carcass_stiffness_n_per_m,
            c_alpha / c.combined.lateral_carcass_stiffness_n_per_m)


FORCE_RATIO_MAX = 0.999   # slip_ratio_for_force holds commands beyond the peak at this fraction of D
INVERSE_NEWTON_STEPS = 8


def slip_ratio_for_force(c: MF87Coefficients, fx_target, fz, bk=None):
    """The slip ratio kappa at which Fx0 (:func:`fx0`) is fx_target [N] at load fz [N].

    The closed-form inverse of eq. (5) with the brake-force laws (eqs. 6-11) on the rising
    branch: arcsin(F/D)/C = arctan(B phi), then (1-E) u + E arctan(u) = B phi solved for
    u = B kappa by a fixed number of Newton steps (convex in u, started at B phi); the driving
    extension of this module (a driving kappa acts as the braking slip kappa/(1+2 kappa)) is
    undone at the end. A command beyond the peak D is held at FORCE_RATIO_MAX D (the one
    non-smooth spot).
    """
    bk = bk or _backend.select(fx_target, fz, backend_sample(c))
    fz_eval = bk.fmax(fz, FZ_FLOOR_N)
    factor = bk.fmax(fz, 0.0) / fz_eval
    B, C, D, E, _, _ = load_laws(c.brake_force, fz_eval, 0.0, bk)
    peak = factor * D
    ratio = fx_target / bk.where(peak > 0.0, peak, 1.0)
    ratio = bk.fmin(bk.fmax(ratio, -FORCE_RATIO_MAX), FORCE_RATIO_MAX)
    angle = bk.atan(ratio / bk.sqrt(1.0 - ratio * ratio)) / C        # arcsin(ratio) / C
    target = bk.tan(angle)                                           # = B phi
    u = target
    for _ in range(INVERSE_NEWTON_STEPS):                            # (1-E) u + E atan(u) = B phi
        u = u - ((1.0 - E) * u + E * bk.atan(u) - target) / ((1.0 - E) + E / (1.0 + u * u))
    braking_slip = u / B
    return braking_slip / (1.0 - braking_slip - bk.abs(braking_slip))


def fy0(c: MF87Coefficients, alpha, fz, gamma=0.0, bk=None):
    """Pure-slip side force [N] at slip angle alpha [rad], load fz [N], camber gamma [rad]."""
    bk = bk or _backend.select(alpha, fz, gamma, backend_sample(c))
    fz_eval, factor = _load_floor(fz, bk)
    B, C, D, E, Sh, Sv = load_laws(c.side_force, fz_eval, gamma, bk)
    return factor * curve(alpha, B, C, D, E, Sh, Sv, bk)


def mz0(c: MF87Coefficients, alpha, fz, gamma=0.0, bk=None):
    """Pure-slip aligning torque [N m] at slip angle alpha [rad], load fz [N], camber gamma [rad]."""
    bk = bk or _backend.select(alpha, fz, gamma, backend_sample(c))
    fz_eval, factor = _load_floor(fz, bk)
    B, C, D, E, Sh, Sv = load_laws(c.aligning_torque, fz_eval, gamma, bk)
    return factor * curve(alpha, B, C, D, E, Sh, Sv, bk)


def peak_slips(c: MF87Coefficients, fz, gamma=0.0, bk=None):
    """(sigma_xm, sigma_ym): theoretical slips at the peaks of the basic curves (eq. 19).

    The peaks are those of the curves with E included (:func:`tyre.magic_formula.peak_argument`):
    kappa_m = u_x/B_x, sigma_xm = kappa_m/(1-kappa_m) (eq. 16 in braking); alpha_m = u_y/B_y,
    sigma_ym = tan(alpha_m).
    """
    bk = bk or _backend.select(fz, gamma, backend_sample(c))
    Bx, Cx, _, Ex, _, _ = load_laws(c.brake_force, fz, 0.0, bk)
    By, Cy, _, Ey, _, _ = load_laws(c.side_force, fz, gamma, bk)
    kappa_m = peak_argument(Cx, Ex, bk) / Bx
    alpha_m = peak_argument(Cy, Ey, bk) / By
    return kappa_m / (1.0 - kappa_m), bk.tan(alpha_m)


def sliding_weight(c: MF87Coefficients, n2, d2, bk=None):
    """w = q^p / (1 + q^p), q = sigma*/centre, at sigma*^2 = n2/d2: 0 at zero slip (adhesion),
    1 at full sliding (CombinedSlip.direction_factor_centre, _exponent = p).

    Taking sigma*^2 as the ratio n2/d2 keeps w finite at wheel lock (d2 = 0, where w = 1).
    The transition of the direction factor (:func:`direction_factor`) and of the friction
    ellipse's direction (:mod:`tyre.ellipse`).
    """
    bk = bk or _backend.select(n2, d2)
    half_p = 0.5 * c.combined.direction_factor_exponent
    num = n2 ** half_p
    den = (c.combined.direction_factor_centre ** 2 * d2) ** half_p + num
    return num / bk.fmax(den, _TINY)       # den = 0 only with num = 0: w = 0


def direction_factor(c: MF87Coefficients, n2, d2, sigma_xm, sigma_ym, bk=None):
    """eps_d at sigma*^2 = n2/d2: 1 at small sigma*, sigma_ym/sigma_xm at large (CombinedSlip).

    Taking sigma*^2 as the ratio n2/d2 keeps eps_d finite at wheel lock (d2 = 0).
    """
    bk = bk or _backend.select(n2, d2, sigma_xm, sigma_ym)
    return 1.0 + (sigma_ym / sigma_xm - 1.0) * sliding_weight(c, n2, d2, bk)


# Guards the divisions whose numerator vanishes with the denominator (zero slip, zero force):
# x / fmax(y, _TINY) equals x / y wherever y > 0 and gives 0 where x = y = 0.
_TINY = 1e-300
_HALF_PI = 0.5 * math.pi
# Floor of the squared normalized slip n^2 (see forces): slips below 1e-100 count as zero slip.
_N2_FLOOR = 1e-200


class CombinedLaws(NamedTuple):
    """What the combined model needs of the load and camber laws at one load (and camber)."""

    factor: ArrayLike           # lifted-wheel factor on the results (1 for fz >= FZ_FLOOR_N)
    x: tuple                 # B, C, D, E, Sh, Sv of the brake force
    y: tuple                 # ... of the side force
    m: tuple                 # ... of the aligning torque
    sigma_xm: ArrayLike         # eq. (19)
    sigma_ym: ArrayLike


def combined_laws(c: MF87Coefficients, fz, gamma=0.0, bk=None) -> CombinedLaws:
    """The per-load part of :func:`forces`: load laws and peak slips (eqs. 6-13, 19).

    Evaluated once per load: with a scalar load and camber and plain-number coefficients this
    runs on Python floats, however many slips follow.
    """
    bk = bk or _backend.select(fz, gamma, backend_sample(c))
    fz_eval, factor = _load_floor(fz, bk)
    x = load_laws(c.brake_force, fz_eval, 0.0, bk)
    y = load_laws(c.side_force, fz_eval, gamma, bk)
    m = load_laws(c.aligning_torque, fz_eval, gamma, bk)
    # peak slips of the basic curves, eq. (19)
    kappa_m = peak_argument(x[1], x[3], bk) / x[0]
    sigma_ym = bk.tan(peak_argument(y[1], y[3], bk) / y[0])
    return CombinedLaws(factor, x, y, m, kappa_m / (1.0 - kappa_m), sigma_ym)


def forces(c: MF87Coefficients, kappa, alpha, fz, gamma=0.0, bk=None, laws=None):
    """Combined cornering and braking (eqs. 14-30): (Fx [N], Fy [N], Mz [N m]).

    Equals :func:`fx0`, :func:`fy0`, :func:`mz0` when alpha = 0 (at zero camber) or kappa = 0.
    ``laws`` (from :func:`combined_laws` at the same fz and gamma) skips the per-load part.
    """
    bk = bk or _backend.select(kappa, alpha, fz, gamma, backend_sample(c))
    L = laws if laws is not None else combined_laws(c, fz, gamma)
    Bx, Cx, Dx, Ex, _, _ = L.x
    By, Cy, Dy, Ey, Shy, Svy = L.y
    Bm, Cm, Dm, Em, Shm, Svm = L.m
    sigma_xm, sigma_ym = L.sigma_xm, L.sigma_ym

    # normalized slip sigma* = n/d, eqs. (16), (19), with numerator and denominator scaled by
    # (1+kappa) cos(alpha) (1 + tau^2), tau = tan(alpha/2): then cos(alpha)(1 + tau^2) = 1 - tau^2
    # and sin(alpha)(1 + tau^2) = 2 tau, so one vectorised tan replaces numpy's (scalar-loop)
    # cos and sin. Everything below depends on n and d only through their ratio or direction.
    # the camber horizontal shift acts as a slip angle; held within +-90 deg (module docstring)
    alpha_y = bk.fmin(bk.fmax(alpha + Shy, -_HALF_PI), _HALF_PI)
    tau = bk.tan(0.5 * alpha_y)
    cos_scaled = 1.0 - tau * tau               # cos(alpha_y) (1 + tau^2) >= 0 for |alpha_y| <= pi/2
    nx = kappa * cos_scaled * (1.0 / sigma_xm)  # -sigma_x* times the scale
    ny = tau * (2.0 / sigma_ym)                # -sigma_y* times the scale
    # floored, so that at exactly zero slip sqrt and the power in eps_d have finite derivatives
    # (CasADi's jacobian there is then the small-slip one, eqs. 21-22); no value changes, since
    # the direction cosines below are exactly 0 wherever the floor acts
    # (CombinedSlip.zero_slip_smoothing = epsilon > 0 rounds the cone at zero slip: |sigma*|
    # becomes sqrt(|sigma*|^2 + epsilon^2), twice differentiable, for exact Hessians)
    smoothing2 = c.combined.zero_slip_smoothing ** 2
    n2_exact = nx * nx + ny * ny
    n2 = bk.fmax(n2_exact + smoothing2, _N2_FLOOR)
    n = bk.sqrt(n2)
    d = (1.0 + kappa) * cos_scaled
    inverse_n = 1.0 / bk.fmax(n, _TINY)
    cx = nx * inverse_n                        # -sigma_x*/sigma*, the force's direction cosines
    cy = ny * inverse_n                        # -sigma_y*/sigma*
    n_sigma_xm = n * sigma_xm
    kappa_eq = n_sigma_xm / (d + n_sigma_xm)   # braking slip of sigma = sigma* sigma_xm
    alpha_eq = bk.atan2(n * sigma_ym, d)       # slip angle of sigma = sigma* sigma_ym

    # the basic curves at the normalized slip, eqs. (18)-(20)
    fx_basic = curve(kappa_eq, Bx, Cx, Dx, Ex, bk=bk)
    fy_basic = curve(alpha_eq, By, Cy, Dy, Ey, bk=bk)

    # direction factor, eqs. (25)-(26), on the direction only: the magnitude is that of eq. (20)
    eps_d = direction_factor(c, n2_exact, d * d, sigma_xm, sigma_ym, bk)
    ax = cx * fx_basic
    ay = cy * fy_basic
    ax2 = ax * ax
    ay2 = ay * ay
    # the magnitude of eq. (20) over that of the eps_d-directed force; 1 at zero slip. With
    # smoothing, the term (epsilon/|sigma*|)^2 (fx_basic^2 + fy_basic^2) keeps both sums apart
    # from zero, so the ratio is smooth at zero slip too (it vanishes for epsilon = 0).
    rounding = smoothing2 / n2 * (fx_basic * fx_basic + fy_basic * fy_basic) + _TINY
    scale = bk.sqrt((ax2 + ay2 + rounding) / (ax2 + eps_d * eps_d * ay2 + rounding))

    fx = scale * ax                                                      # eq. (25)
    # eq. (27): the side-force curve stiffens under braking, B' = B (1 - beta Fx)
    stiffening = 1.0 - c.combined.longitudinal_force_sensitivity_per_n * fx
    fy_c = (scale * eps_d * cy) * curve(alpha_eq, By * stiffening, Cy, Dy, Ey, bk=bk)  # eq. (26)
    fy = fy_c + Svy

    # aligning torque, eqs. (28)-(30): Mz' = -t(sigma*) Fy with t = -Mz0/Fy0 of pure cornering at
    # the equivalent slip angle (fy_basic > 0 wherever alpha_eq > 0; both vanish together)
    mz_basic = curve(alpha_eq, Bm, Cm, Dm, Em, bk=bk)
    alpha_signed = cy * alpha_eq                # equals alpha_y in pure cornering
    shift_correction = (curve(alpha_signed, Bm, Cm, Dm, Em, Shm - Shy, bk=bk)
                        - curve(alpha_signed, Bm, Cm, Dm, Em, bk=bk))
    mz_trail = fy_c * (mz_basic / bk.fmax(fy_basic, _TINY)) + shift_correction  # eq. (28)
    mz = mz_trail + Svm - c.combined.carcass_compliance_difference_m_per_n * fx * fy  # eq. (29)
    factor = L.factor
    return factor * fx, factor * fy, factor * mz
