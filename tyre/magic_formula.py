"""The Magic Formula curve, Y = D sin(C arctan(B phi)) + Sv, and nothing else.

Written once (eq. 5 of Bakker, Nyborg & Pacejka 1987); every characteristic of every tyre model in
the project evaluates it through here, on any backend of :mod:`tyre.backend`.
"""

from __future__ import annotations

from tyre import backend as _backend


def curve(x, B, C, D, E, Sh=None, Sv=None, bk=None):
    """eq. (5): Y = D sin(C arctan(B phi)) + Sv, phi = (1-E)(x+Sh) + (E/B) arctan(B(x+Sh)).

    ``B phi`` is formed as ``(1-E) B x + E arctan(B x)``, which needs no division by B. A shift
    left out (None) is zero and costs no array operation. The sine is evaluated through the
    half-angle tangent, sin u = 2 tan(u/2) / (1 + tan(u/2)^2): numpy's float64 tan is vectorised
    and its sin is not (about 3x the time); the identity holds for every u reached here
    (|u| < C pi/2, so |u/2| < pi/2 for C < 2, and for C >= 2 tan(u/2) only grows large, where the
    quotient tends to 2/tan(u/2) -> sin u), to a few units in the last place.
    """
    bk = bk or _backend.select(x, B, C, D, E, 0.0 if Sh is None else Sh,
                               0.0 if Sv is None else Sv)
    bx = B * x if Sh is None else B * (x + Sh)
    y = sin_arctan(C, (1.0 - E) * bx + E * bk.atan(bx), D, bk)   # D sin(C arctan(B phi))
    return y if Sv is None else y + Sv


def sin_arctan(C, y, D=1.0, bk=None):
    """D sin(C arctan(y)), the sine taken through its half-angle tangent (see :func:`curve`).

    Also the form of the cornering-stiffness law, eq. (7): a3 sin(a4 arctan(a5 Fz)).
    """
    bk = bk or _backend.select(C, y, D)
    half = bk.tan((0.5 * C) * bk.atan(y))
    return (2.0 * D) * half / (1.0 + half * half)


def slope(x, B, C, D, E, Sh=0.0, bk=None):
    """dY/dx of :func:`curve`, in closed form (eq. 5 differentiated)."""
    bk = bk or _backend.select(x, B, C, D, E, Sh)
    bx = B * (x + Sh)
    bphi = (1.0 - E) * bx + E * bk.atan(bx)
    dbphi = B * ((1.0 - E) + E / (1.0 + bx * bx))
    return D * bk.cos(C * bk.atan(bphi)) * C * dbphi / (1.0 + bphi * bphi)


def peak_argument(C, E, bk=None, iterations: int = 3):
    """u = B x at the peak of the curve without shifts: (1-E) u + E arctan(u) = tan(pi/(2C)).

    The curve peaks where C arctan(B phi) = pi/2, which exists for C > 1 and E < 1. Branch-free
    (it serves CasADi as well): a closed-form starting guess, then a fixed number of steps.

    * **Guess.** arctan(u) is replaced by the rational function alpha u / (1 + gamma u) that
      equals it at u = 0, at u = t = tan(pi/(2C)) (the root for E = 0) and as u -> inf
      (alpha/gamma = pi/2); the equation becomes the quadratic A u^2 + b u - t = 0 with
      A = (1-E) gamma > 0, b = 1 - t gamma + E (alpha - 1), whose positive root is taken in the
      form 2t / (b + sqrt(b^2 + 4 A t)) (no cancellation for b > 0). Exact for E = 0; relative
      error at most 0.21 over 1.02 <= C <= 2.4, -10 <= E <= 0.99 (largest at E = -10).
    * **Steps.** With f(u) = (1-E) u + E arctan(u) - t, f' = (1 + (1-E) u^2)/(1 + u^2) (as
      1 - E + E = 1) and f'' = -2 E u / (1 + u^2)^2: Halley's method (cubic convergence) for
      all steps but the last, which is a Newton step. With the default 3 steps (Halley, Halley,
      Newton) the relative error is below 2e-15 (a few units in the last place) over that range
      of C and E: checked against 60 Newton steps in tests/tyre/test_peak_argument.py. The
      earlier plain Newton iteration from u = t needed 7 steps for the same accuracy.
    """
    bk = bk or _backend.select(C, E)
    half_pi = 0.5 * bk.pi
    target = bk.tan(half_pi / C)                     # t; a plain number when C is one
    atan_target = bk.atan(target)
    gamma = atan_target / (target * (half_pi - atan_target))
    one_minus_E = 1.0 - E
    b = (1.0 - target * gamma) + E * (half_pi * gamma - 1.0)
    u = (2.0 * target) / (b + bk.sqrt(b * b + (4.0 * target * gamma) * one_minus_E))
    for step in range(iterations):
        uu = u * u
        slope_scaled = 1.0 + one_minus_E * uu        # f'(u) (1 + u^2)
        ratio = (one_minus_E * u + E * bk.atan(u) - target) / slope_scaled
        newton = ratio * (1.0 + uu)                  # f / f'
        if step < iterations - 1:                    # Halley: f/f' / (1 - f f''/(2 f'^2))
            newton = newton / (1.0 + (E * u) * ratio / slope_scaled)
        u = u - newton
    return u
