"""The Magic Formula curve, Y = D sin(C arctan(B phi)) + Sv, and nothing else.

Written once (eq. 5 of Bakker, Nyborg & Pacejka 1987); every characteristic of every tyre model in
the project evaluates it through here, on any backend of :mod:`tyre.backend`.
"""

from __future__ import annotations

from tyre import backend as _backend


def curve(x, B, C, D, E, Sh=0.0, Sv=0.0, bk=None):
    """eq. (5): Y = D sin(C arctan(B phi)) + Sv, phi = (1-E)(x+Sh) + (E/B) arctan(B(x+Sh)).

    ``B phi`` is formed as ``(1-E) B x + E arctan(B x)``, which needs no division by B.
    """
    bk = bk or _backend.select(x, B, C, D, E, Sh, Sv)
    bx = B * (x + Sh)
    return D * bk.sin(C * bk.atan((1.0 - E) * bx + E * bk.atan(bx))) + Sv


def slope(x, B, C, D, E, Sh=0.0, bk=None):
    """dY/dx of :func:`curve`, in closed form (eq. 5 differentiated)."""
    bk = bk or _backend.select(x, B, C, D, E, Sh)
    bx = B * (x + Sh)
    bphi = (1.0 - E) * bx + E * bk.atan(bx)
    dbphi = B * ((1.0 - E) + E / (1.0 + bx * bx))
    return D * bk.cos(C * bk.atan(bphi)) * C * dbphi / (1.0 + bphi * bphi)


def peak_argument(C, E, bk=None, iterations: int = 12):
    """u = B x at the peak of the curve without shifts: (1-E) u + E arctan(u) = tan(pi/(2C)).

    The curve peaks where C arctan(B phi) = pi/2, which exists for C > 1; for E < 1 the left side
    is strictly increasing in u and convex or concave on u > 0, so Newton's method converges
    monotonically after its first step from any start. A fixed number of steps keeps the
    function free of value branches (it serves CasADi as well); 12 steps reach machine precision
    for E in (-10, 1).
    """
    bk = bk or _backend.select(C, E)
    target = bk.tan(0.5 * bk.pi / C)
    u = target  # exact for E = 0
    for _ in range(iterations):
        f = (1.0 - E) * u + E * bk.atan(u) - target
        u = u - f / ((1.0 - E) + E / (1.0 + u * u))
    return u
