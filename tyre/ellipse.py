"""Combined slip by a plain friction ellipse: the usual simple alternative to the 1987 model.

The law (one definition for every backend):

    Fx = Fx0(kappa, Fz)                                  pure-slip longitudinal force, unchanged
    Fy = Fy0(alpha, Fz, gamma) * r,   Mz = Mz0(alpha, Fz, gamma) * r
    r  = sqrt(1 - (Fx/Dx)^2)                             Dx = a1 Fz^2 + a2 Fz, the Fx0 peak (eq. 6)

i.e. the side force available at a given longitudinal force is bounded by the ellipse
(Fx/Dx)^2 + (Fy/Fy0)^2 = 1, with the pure-slip side force Fy0 at the same slip angle as its lateral
semi-axis; the longitudinal force has priority and the pneumatic trail Mz/Fy of pure cornering is
kept. This is the "friction ellipse" concept for combined braking and cornering as presented in
J. Y. Wong, Theory of Ground Vehicles (Wiley, 3rd ed. 2001), ch. 1 (cornering properties of
tyres): (Fy/Fyo)^2 + (Fx/(mu W))^2 = 1 with Fyo the side force at the same slip angle without
braking and mu W the peak braking force, here Dx. It uses only the tyre's own pure-slip curves.

Beyond the peak slip ratio kappa_m the tyre slides in the longitudinal direction and Fx0 falls
again; the ellipse is then taken at its end, s = Fx/Dx -> sign(kappa), so the side force does not
return as the wheel approaches lock (Fy = 0 from kappa_m on, and at wheel lock). Unlike the 1987
model the ellipse never turns the force against the slip velocity.
"""

from __future__ import annotations

from tyre import backend as _backend
from tyre import mf87
from tyre.coefficients import MF87Coefficients
from tyre.magic_formula import peak_argument


def forces(c: MF87Coefficients, kappa, alpha, fz, gamma=0.0, smoothing=0.0, bk=None):
    """(Fx [N], Fy [N], Mz [N m]) by the friction ellipse above; equal to pure slip at kappa = 0."""
    bk = bk or _backend.select(kappa, alpha, fz, gamma, mf87.backend_sample(c))
    fx = mf87.fx0(c, kappa, fz, bk)
    fy = mf87.fy0(c, alpha, fz, gamma, bk)
    mz = mf87.mz0(c, alpha, fz, gamma, bk)
    fz_eval, _ = mf87._load_floor(fz, bk)
    Bx, Cx, Dx, Ex, _, _ = mf87.load_laws(c.brake_force, fz_eval, 0.0, bk)   # eqs. (6)-(11)
    kappa_m = peak_argument(Cx, Ex, bk) / Bx                                  # peak slip ratio
    sliding = bk.abs(mf87._signed_braking_slip(kappa, bk)) >= kappa_m
    s = bk.where(sliding, bk.sign(kappa), fx / bk.where(sliding, 1.0, Dx))
    eps2 = smoothing * smoothing
    root = bk.sqrt(bk.fmax(1.0 - s * s, 0.0) + eps2)
    r = (root - smoothing) / ((1.0 + eps2) ** 0.5 - smoothing)
    return fx, fy * r, mz * r
