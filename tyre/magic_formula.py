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


def peak_argument(C, E, bk=None, iterations: int = 8):
    """u = B x at the peak of the curve without shifts: (1-E) u + E arctan(u) = tan(pi/(2C)).

    The curve peaks where C arctan(B phi) = pi/2, which exists for C > 1; for E < 1 the left side
    is strictly increasing in u and convex or concave on u > 0, so Newton's method converges
    monotonically after its first step from any start. A fixed number of steps keeps the
    function free of value branches (it serves CasADi as well); 7 steps reach machine precision
    (relative 1e-15) for 1.02 <= C <= 2.4 and -10 <= E <= 0.99 (checked against 60 steps), 8 are
    taken.
    """
    bk = bk or _backend.select(C, E)
    target = bk.tan(0.5 * bk.pi / C)
    u = target  # exact for E = 0
    for _ in range(iterations):
        f = (1.0 - E) * u + E * bk.atan(u) - target
        u = u - f / ((1.0 - E) + E / (1.0 + u * u))
    return u
