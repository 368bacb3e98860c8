"""Magic Formula 5.2 (PAC2002), 6.1 and 6.2 in steady state, from .tir property files.

One definition of the equations serves the three versions (they nest: a 5.2 file lacks the
pressure and later camber terms, which are then zero) and every backend of :mod:`tyre.backend`
(floats, numpy arrays, CasADi). The functions of this module work in the axes and sign conventions
of the property file -- ISO-W as MF-Tyre and MFeval use it: x forward, y left, z up, slip angle
tan(alpha_W) = V_sy/|V_cx| (so a .tir tyre has PKY1 < 0 and Fy < 0 for alpha_W > 0), inclination
gamma_W positive when the wheel top leans to -y -- and in SI. :class:`MF6Tyre` maps the project's
angles onto them (``alpha_W = -alpha``, ``gamma_W = -gamma``; the forces and moments are vectors in
the same axes and need no change).

Sources: Pacejka, "Tire and Vehicle Dynamics", 3rd ed. (2012), sec. 4.3.2, eqs. (4.E1)-(4.E78)
(the "book"); Besselink, Schmeitz & Pacejka, "An improved Magic Formula/Swift tyre model that can
handle inflation pressure changes", Vehicle System Dynamics 48 (2010) suppl., appendix eqs. (A..)
(the "paper"); the MF-Tyre/MF-Swift 6.1 and 6.2 equation manuals (TNO) for the 6.2 vertical model;
and, where the book and the TNO solver differ, the choices of MFeval 4.x (M. Furlan Tassara, BSD-3;
its sample files ship in tyre/data), which match the TNO solver:

* Amu (4.E8) = 1, so LMU' = LMU* (the book suggests Amu = 10; MFeval and its Julia port use 1,
  which they found to match the TNO solver); LMUV (4.E7) = 0: no speed decay of friction.
* Bt: paper (A58), (QBZ1 + QBZ2 dfz + QBZ3 dfz^2)(1 + QBZ4 gamma + QBZ5 |gamma|) LKY/LMUY*, instead
  of the book's (4.E40) with QBZ5|gamma*| + QBZ6 gamma*^2 (QBZ6 is in no file).
* Dt: paper (A60), Dt0 (1 + QDZ3 gamma + QDZ4 gamma^2), instead of the book's (4.E43) with
  QDZ3 |gamma*| (MFeval's notes: (4.E43) disagreed with the TNO solver at negative camber, (A60)
  matched it).
* s: paper (A56), R0 (SSZ1 + SSZ2 Fy/FNOMIN + (SSZ3 + SSZ4 dfz) gamma) LS (FNOMIN, not Fz0').
* alpha_t,eq and alpha_r,eq: paper (A54)-(A55) (atan(sqrt(tan^2 alpha + (Kxk/Kya')^2 kappa^2)) with
  the sign of alpha) instead of the book's (4.E77)-(4.E78).
* the combined trail t (4.E73) is multiplied by LFZO (MFeval, found to match TNO).
* mux (4.E13) with (1 - PDX3 gamma^2) of the camber angle itself (MFeval), not gamma*^2.
* Mx: the TNO manual form (QSX1..QSX14, PPMX1) with raw gamma and FNOMIN; My: paper (A48) for 6.x
  (-R0 FNOMIN LMY (...) (Fz/FNOMIN)^QSY7 (p/NOMPRES)^QSY8), the MF-Tyre 5.2 manual form for 5.2
  (-R0 Fz LMY (QSY1 + QSY2 Fx/FNOMIN + QSY3 |Vx/V0| + QSY4 (Vx/V0)^4)).
* alpha* = tan(alpha) and gamma* = sin(gamma) (book 4.E3-4.E4, forward rolling V_cx > 0);
  cos(alpha') = V_cx/V_c = 1/sqrt(1 + tan^2 alpha) exactly (MFeval adds 1e-6 to V_c, which moves
  the trail by ~1e-7 relative).

Where the versions differ:

* MF 5.2 (FITTYP 6 or 21, PAC2002): no inflation pressure (dpi = 0); SHy = (PHY1 + PHY2 dfz) LHY
  + PHY3 gamma* LKYC (5.2 manual) instead of (4.E27) with Kyg0 (PKY6, PKY7); Kya has the constant 2
  where 6.x has PKY4 (so PKY4 defaults to 2); Mz = -t (Fy - SVyk) + Mzr + s Fx instead of
  -t Fy' + Mzr + s Fx (4.E71)-(4.E74), Fy' = Gyk Fy0(gamma = 0); My as above; the loaded radius
  from the 6.1 form (a 5.2 file usually has no Q_FZ2, Q_FCX, Q_FCY: a linear spring). The 5.2
  camber scaling factors LGAX, LGAY, LGAZ are kept but not applied (as MFeval; a warning if one
  is not 1).
* MF 6.1 (FITTYP 61): the book/paper equations above; pressure through PPX*, PPY*, PPZ*, PPMX1,
  QSY8, PFZ1.
* MF 6.2 (FITTYP 62): the same force and moment equations as 6.1 (as MFeval evaluates them; the
  MFeval reference values of the tests confirm it for the 6.2 sample); the vertical model adds Q_FCY2 (explicit load dependence of the lateral-force
  effect on stiffness), Q_CAM1-Q_CAM3 (camber deflection) and Q_FYS1-Q_FYS3 (camber and slip
  angle shift of the lateral force in the stiffness), so the loaded radius is implicit and solved
  iteratively (:func:`loaded_radius`). Turn slip (PDXP*, PKYP*, ..., QDRP1, the zeta factors of
  the book) is not evaluated in any version: zeta_i = 1, the steady state of a wheel rolling
  straight (no spin); those keys are kept in the file and written back.

Validity ranges and other limits -- exactly what is clamped (:func:`prepare`):

* always: Fz -> max(Fz, 0) (a lifted wheel carries no force; the equations give 0 at Fz = 0
  through the EPSILON in their denominators); the curvature factors Ex, Ey, Et, Exa, Eyk <= 1
  (as the MF-Tyre and MFeval solvers do, since E > 1 folds the curve back).
* ``ranges="clamp"`` (the published behaviour, MFeval useMode 1xx): kappa to [KPUMIN, KPUMAX],
  alpha_W to [ALPMIN, ALPMAX], gamma_W to [CAMMIN, CAMMAX], Fz to [0, FZMAX], the inflation
  pressure to [PRESMIN, PRESMAX]; in Mz (and the loaded radius) a positive load below FZMIN counts
  as FZMIN; below FZMIN, Mx uses Fz (Fz/FZMIN)^2 and My Fz (Fz/FZMIN) (MFeval's low-load
  treatment). The slip angle used is the clamped one throughout.
* ``ranges="extrapolate"`` (MFeval useMode 2xx): none of the range clamps.
MFeval's low-speed reductions (|Vx| < VXLOW) and its backward-rolling terms are not part of this
steady state (V_cx > VXLOW > 0 is assumed).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
import weakref
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

from tyre import backend as _backend
from tyre.errors import TyreError
from tyre.magic_formula import curve
from tyre.typing import ArrayLike

EPSILON = 1e-6  # eq. (4.E6a): keeps the denominators of B, SHy, ... away from zero (MFeval 1e-6)
AMU = 1.0       # eq. (4.E8): digressive friction constant; 1 as MFeval/TNO (the book suggests 10)

VERSIONS = {6: "5.2", 21: "5.2", 61: "6.1", 62: "6.2"}   # FITTYP -> Magic Formula version

REQUIRED = ("FITTYP", "FNOMIN", "UNLOADED_RADIUS", "LONGVL", "VERTICAL_STIFFNESS",
            "PCX1", "PDX1", "PKX1", "PCY1", "PDY1", "PKY1", "PKY2", "QCZ1")
REQUIRED_6 = ("NOMPRES",)  # MF 6.x: dpi = (p - NOMPRES)/NOMPRES

_SCALING = ("LFZO LCX LMUX LEX LKX LHX LVX LCY LMUY LEY LKY LHY LVY LTR LRES LXAL LYKA LVYKA LS "
            "LKYC LKZC LVMX LMX LMY LMP LSGKP LSGAL").split()
_COEFFICIENTS = (
    # dimensions, vertical (SI)
    "WIDTH ASPECT_RATIO RIM_RADIUS RIM_WIDTH INFLPRES BREFF DREFF FREFF Q_V1 Q_V2 Q_FZ2 Q_FCX "
    "Q_FCY PFZ1 Q_FCY2 Q_CAM1 Q_CAM2 Q_CAM3 Q_FYS1 Q_FYS2 Q_FYS3 BOTTOM_OFFST BOTTOM_STIFF "
    "Q_RA1 Q_RA2 Q_RB1 Q_RB2 Q_A1 Q_A2 "
    # longitudinal
    "PDX2 PDX3 PEX1 PEX2 PEX3 PEX4 PKX2 PKX3 PHX1 PHX2 PVX1 PVX2 PPX1 PPX2 PPX3 PPX4 "
    "RBX1 RBX2 RBX3 RCX1 REX1 REX2 RHX1 "
    # overturning
    "QSX1 QSX2 QSX3 QSX4 QSX5 QSX6 QSX7 QSX8 QSX9 QSX10 QSX11 QSX12 QSX13 QSX14 PPMX1 "
    # lateral
    "PDY2 PDY3 PEY1 PEY2 PEY3 PEY4 PEY5 PKY3 PKY5 PKY6 PKY7 PHY1 PHY2 PHY3 PVY1 PVY2 PVY3 "
    "PVY4 PPY1 PPY2 PPY3 PPY4 PPY5 RBY1 RBY2 RBY3 RBY4 RCY1 REY1 REY2 RHY1 RHY2 "
    "RVY1 RVY2 RVY3 RVY4 RVY5 RVY6 "
    # rolling resistance
    "QSY1 QSY2 QSY3 QSY4 QSY5 QSY6 QSY7 QSY8 "
    # aligning
    "QBZ1 QBZ2 QBZ3 QBZ4 QBZ5 QBZ9 QBZ10 QDZ1 QDZ2 QDZ3 QDZ4 QDZ6 QDZ7 QDZ8 QDZ9 QDZ10 QDZ11 "
    "QEZ1 QEZ2 QEZ3 QEZ4 QEZ5 QHZ1 QHZ2 QHZ3 QHZ4 PPZ1 PPZ2 SSZ1 SSZ2 SSZ3 SSZ4 "
    # relaxation lengths (relaxation_lengths): MF 5.2's PTX*, PTY*; MF 6.x's carcass stiffnesses
    "PTX1 PTX2 PTX3 PTY1 PTY2 LONGITUDINAL_STIFFNESS LATERAL_STIFFNESS "
    "PCFX1 PCFX2 PCFX3 PCFY1 PCFY2 PCFY3").split()
_RANGES = {"FZMIN": 0.0, "FZMAX": math.inf, "KPUMIN": -math.inf, "KPUMAX": math.inf,
           "ALPMIN": -math.inf, "ALPMAX": math.inf, "CAMMIN": -math.inf, "CAMMAX": math.inf,
           "PRESMIN": 0.0, "PRESMAX": math.inf}

RANGE_FIELDS = tuple(_RANGES)
SCALING_FACTORS = tuple(_SCALING)   # the lambdas (1 = the fitted tyre)

# Defaults for keys a file may lack, each as the published model defines it:
#   scaling factors L* = 1 (the neutral value: lambda = 1 leaves the fitted tyre unchanged);
#   PKY4 = 2 (the constant of MF 5.2's Kya that 6.x made a coefficient; book 4.E25);
#   Q_RE0 = 1 (free radius = UNLOADED_RADIUS; paper eq. 1); VXLOW = 1 m/s (kept, unused here);
#   INFLPRES = NOMPRES (the nominal pressure);
#   every other coefficient 0: the term is absent (how the versions nest -- a 5.2 file has no
#   pressure terms); the relaxation-length keys (PTX1, PTY1-2 of MF 5.2, LONGITUDINAL_STIFFNESS,
#   LATERAL_STIFFNESS of MF 6.x) have no published default: relaxation_lengths refuses a file
#   without them (MF6Tyre.relaxation_lengths);
#   the validity ranges unbounded, FZMIN = 0, PRESMIN = 0 (a range the file does not give is not
#   clamped).
DEFAULTS = {**{k: 1.0 for k in _SCALING}, **{k: 0.0 for k in _COEFFICIENTS}, **_RANGES,
            "PKY4": 2.0, "Q_RE0": 1.0, "VXLOW": 1.0, "NOMPRES": 0.0}

FIELDS = REQUIRED + REQUIRED_6 + tuple(k for k in DEFAULTS if k not in REQUIRED_6) + ("PKY4",)
FIELDS = tuple(dict.fromkeys(FIELDS))  # unique, in order


def _make_parameters():
    fields = [("name", str), ("version", str)]
    fields += [(key, object) for key in FIELDS]
    fields += [("defaults_applied", tuple, dataclasses.field(default=()))]
    cls = dataclasses.make_dataclass("MF6Parameters", fields, frozen=True)
    cls.__doc__ = (
        "The coefficients of one .tir tyre for MF 5.2/6.1/6.2, SI, named as in the file.\n\n"
        "Field names and meanings are those of the MF-Tyre/MF-Swift 6.2 equation manual and of\n"
        "Pacejka (2012) sec. 4.3.2; every field is dimensionless except the dimensional ones of\n"
        ":data:`tyre.tir.DIMENSIONS` (SI). Fields may be floats, numpy arrays (a batch of\n"
        "hypothetical tyres) or CasADi symbols. ``defaults_applied`` lists the keys the file\n"
        "lacked and that took :data:`DEFAULTS`.")
    cls.replace = lambda self, **changes: dataclasses.replace(self, **changes)
    return cls


if TYPE_CHECKING:   # a class made at import (one field per .tir key): Any to the type checker
    MF6Parameters = Any
else:
    MF6Parameters = _make_parameters()


def version_of(tir) -> str:
    """The Magic Formula version ("5.2", "6.1", "6.2") of a :class:`tyre.tir.TirFile` (FITTYP)."""
    values = tir.parameters()
    if "FITTYP" not in values:
        raise TyreError(f"{tir.source}: no FITTYP (the Magic Formula version) in [MODEL]")
    fittyp = values["FITTYP"]
    if not isinstance(fittyp, float) or int(fittyp) not in VERSIONS or fittyp != int(fittyp):
        raise TyreError(f"{tir.where('FITTYP')}: FITTYP = {fittyp!r} is not supported; expected "
                        f"6 or 21 (MF 5.2/PAC2002), 61 (MF 6.1) or 62 (MF 6.2)")
    return VERSIONS[int(fittyp)]


def parameters_from_tir(tir) -> "MF6Parameters":
    """The parameter set of a :class:`tyre.tir.TirFile`; missing required keys raise TyreError."""
    values = tir.parameters()
    version = version_of(tir)
    required = REQUIRED + (REQUIRED_6 if version != "5.2" else ())
    missing = [k for k in required if k not in values]
    if missing:
        raise TyreError(f"{tir.source}: MF {version} file lacks required key(s) "
                        f"{', '.join(missing)} (no published default)")
    out, applied = {}, []
    for key in FIELDS:
        if key in values:
            value = values[key]
            if not isinstance(value, float) or not math.isfinite(value):
                raise TyreError(f"{tir.where(key)}: {key} = {value!r}; expected a finite number")
            out[key] = value
        elif key == "INFLPRES":
            out[key] = values.get("NOMPRES", 0.0)
            applied.append(key)
        else:
            out[key] = DEFAULTS[key]
            applied.append(key)
    for key in ("FNOMIN", "UNLOADED_RADIUS", "LONGVL", "VERTICAL_STIFFNESS", "LFZO"):
        if not out[key] > 0.0:
            raise TyreError(f"{tir.where(key)}: {key} = {out[key]!r}; expected a positive value")
    if version != "5.2" and not out["NOMPRES"] > 0.0:
        raise TyreError(f"{tir.where('NOMPRES')}: NOMPRES = {out['NOMPRES']!r} Pa; expected > 0")
    for low, high in (("FZMIN", "FZMAX"), ("KPUMIN", "KPUMAX"), ("ALPMIN", "ALPMAX"),
                      ("CAMMIN", "CAMMAX"), ("PRESMIN", "PRESMAX")):
        if not out[low] < out[high]:
            raise TyreError(f"{tir.where(low)}: validity range {low} = {out[low]!r} is not below "
                            f"{high} = {out[high]!r}")
    for key, neutral in (("LGAX", 1.0), ("LGAY", 1.0), ("LGAZ", 1.0), ("LMUV", 0.0)):
        if key in values and values[key] != neutral:
            warnings.warn(f"{tir.where(key)}: {key} = {values[key]!r} is not applied (MF 5.2's "
                          f"camber scaling LGA* and the speed decay LMUV are not part of this "
                          f"steady state, as in MFeval); the tyre behaves as if {key} = {neutral}",
                          UserWarning, stacklevel=3)
    name = Path(str(getattr(tir, "source", "tir"))).stem
    return MF6Parameters(name=name, version=version, defaults_applied=tuple(applied), **out)


# ------------------------------------------------------------------------------ helpers

def _sign1(x, bk):
    """sign(x) with sign(0) = +1 (the book's convention for the epsilon terms, p. 177)."""
    return bk.where(x >= 0.0, 1.0, -1.0)


def weighting(x, B, C, E, Sh=0.0, bk=None):
    """G = cos(C atan(B (x+Sh) - E (B (x+Sh) - atan(B (x+Sh))))): the cosine form of the curve.

    Combined-slip weighting functions (4.E51)-(4.E52), (4.E59)-(4.E60) and the pneumatic trail
    (4.E33), (4.E73) use it; the sine form is :func:`tyre.magic_formula.curve`.
    """
    bk = bk or _backend.select(x, B, C, E, Sh)
    bx = B * (x + Sh)
    return bk.cos(C * bk.atan((1.0 - E) * bx + E * bk.atan(bx)))


_WITNESSES: dict = {}


def witnesses(p):
    """At most two fields of p that are not plain floats (a CasADi symbol first, else an array),
    for :func:`tyre.backend.select`; cached per parameter object."""
    hit = _WITNESSES.get(id(p))
    if hit is not None and hit[0]() is p:
        return hit[1]
    others = [getattr(p, k) for k in FIELDS if not isinstance(getattr(p, k), float)]
    symbolic = [v for v in others if _backend.is_symbolic(v)]
    out = tuple(symbolic[:1] or others[:1])
    key = id(p)
    _WITNESSES[key] = (weakref.ref(p, lambda _, key=key: _WITNESSES.pop(key, None)), out)
    return out


def _increments(p, fz, pressure):
    fz0 = p.LFZO * p.FNOMIN                                    # eq. (4.E1)
    dfz = (fz - fz0) / fz0                                     # eq. (4.E2a)
    if p.version == "5.2":                                     # a version string, not a value
        dpi = 0.0                                              # MF 5.2 has no pressure terms
    else:
        dpi = (pressure - p.NOMPRES) / p.NOMPRES               # eq. (4.E2b)
    return fz0, dfz, dpi


def _lmu_prime(lmu_star):
    return AMU * lmu_star / (1.0 + (AMU - 1.0) * lmu_star)     # eq. (4.E8)


# ------------------------------------------------------------------------------ pure slip

def _fx0(p, kappa, fz, gamma, dfz, dpi, bk):
    """Pure longitudinal slip, eqs. (4.E9)-(4.E18): (Fx0, mux, Kxk, SVx).

    mux takes the camber angle itself, (1 - PDX3 gamma^2), as MFeval (the book's 4.E13 has
    gamma*^2 = sin^2 gamma; the two differ by gamma^4/3).
    """
    Cx = p.PCX1 * p.LCX                                                          # (4.E11)
    mux = ((p.PDX1 + p.PDX2 * dfz) * (1.0 + p.PPX3 * dpi + p.PPX4 * dpi * dpi)
           * (1.0 - p.PDX3 * gamma * gamma) * p.LMUX)                            # (4.E13)
    Dx = mux * fz                                                                # (4.E12)
    Kxk = (fz * (p.PKX1 + p.PKX2 * dfz) * bk.exp(p.PKX3 * dfz)
           * (1.0 + p.PPX1 * dpi + p.PPX2 * dpi * dpi) * p.LKX)                  # (4.E15)
    Bx = Kxk / (Cx * Dx + EPSILON)                                               # (4.E16)
    SHx = (p.PHX1 + p.PHX2 * dfz) * p.LHX                                        # (4.E17)
    SVx = fz * (p.PVX1 + p.PVX2 * dfz) * p.LVX * _lmu_prime(p.LMUX)              # (4.E18)
    kappa_x = kappa + SHx                                                        # (4.E10)
    Ex = bk.fmin((p.PEX1 + p.PEX2 * dfz + p.PEX3 * dfz * dfz)
                 * (1.0 - p.PEX4 * bk.sign(kappa_x)) * p.LEX, 1.0)               # (4.E14)
    return curve(kappa, Bx, Cx, Dx, Ex, SHx, SVx, bk), mux, Kxk, SVx             # (4.E9)


def _fy0(p, alpha_s, fz, gamma_s, fz0, dfz, dpi, bk):
    """Pure side slip, eqs. (4.E19)-(4.E30): (Fy0, muy, Kya, By, Cy, SHy, SVy)."""
    lmuy_prime = _lmu_prime(p.LMUY)
    abs_gs = bk.abs(gamma_s)
    Kya = (p.PKY1 * fz0 * (1.0 + p.PPY1 * dpi) * (1.0 - p.PKY3 * abs_gs)
           * bk.sin(p.PKY4 * bk.atan(fz / fz0 / ((p.PKY2 + p.PKY5 * gamma_s * gamma_s)
                                                 * (1.0 + p.PPY2 * dpi)))) * p.LKY)  # (4.E25)
    SVyg = fz * (p.PVY3 + p.PVY4 * dfz) * gamma_s * p.LKYC * lmuy_prime         # (4.E28)
    if p.version == "5.2":
        SHy = (p.PHY1 + p.PHY2 * dfz) * p.LHY + p.PHY3 * gamma_s * p.LKYC       # MF 5.2 manual
    else:
        Kyg0 = fz * (p.PKY6 + p.PKY7 * dfz) * (1.0 + p.PPY5 * dpi) * p.LKYC      # (4.E30)
        SHy = ((p.PHY1 + p.PHY2 * dfz) * p.LHY
               + (Kyg0 * gamma_s - SVyg) / (Kya + EPSILON * _sign1(Kya, bk)))    # (4.E27)
    SVy = fz * (p.PVY1 + p.PVY2 * dfz) * p.LVY * lmuy_prime + SVyg              # (4.E29)
    alpha_y = alpha_s + SHy                                                      # (4.E20)
    Cy = p.PCY1 * p.LCY                                                          # (4.E21)
    muy = ((p.PDY1 + p.PDY2 * dfz) * (1.0 + p.PPY3 * dpi + p.PPY4 * dpi * dpi)
           * (1.0 - p.PDY3 * gamma_s * gamma_s) * p.LMUY)                        # (4.E23)
    Dy = muy * fz                                                                # (4.E22)
    Ey = bk.fmin((p.PEY1 + p.PEY2 * dfz)
                 * (1.0 + p.PEY5 * gamma_s * gamma_s - (p.PEY3 + p.PEY4 * gamma_s)
                    * bk.sign(alpha_y)) * p.LEY, 1.0)                            # (4.E24)
    By = Kya / (Cy * Dy + EPSILON)                                               # (4.E26)
    Fy0 = curve(alpha_s, By, Cy, Dy, Ey, SHy, SVy, bk)                           # (4.E19)
    return Fy0, muy, Kya, By, Cy, SHy, SVy


def _trail_terms(p, alpha_s, fz, fz_mz, gamma, gamma_s, fz0, dfz, dpi, Kya, SHy, SVy, By, Cy, bk):
    """Pneumatic trail and residual torque factors, eqs. (4.E34)-(4.E47), (A58), (A60)."""
    R0 = p.UNLOADED_RADIUS
    Kya_p = Kya + EPSILON * _sign1(Kya, bk)                                      # (4.E39)
    SHf = SHy + SVy / Kya_p                                                      # (4.E38)
    alpha_r = alpha_s + SHf                                                      # (4.E37)
    SHt = p.QHZ1 + p.QHZ2 * dfz + (p.QHZ3 + p.QHZ4 * dfz) * gamma_s              # (4.E35)
    alpha_t = alpha_s + SHt                                                      # (4.E34)
    Bt = ((p.QBZ1 + p.QBZ2 * dfz + p.QBZ3 * dfz * dfz)
          * (1.0 + p.QBZ4 * gamma + p.QBZ5 * bk.abs(gamma)) * p.LKY / p.LMUY)    # (A58)
    Ct = p.QCZ1                                                                  # (4.E41)
    Dt0 = fz_mz * (R0 / fz0) * (p.QDZ1 + p.QDZ2 * dfz) * (1.0 - p.PPZ1 * dpi) * p.LTR  # (4.E42)
    Dt = Dt0 * (1.0 + p.QDZ3 * gamma + p.QDZ4 * gamma * gamma)                   # (A60)
    Et = bk.fmin((p.QEZ1 + p.QEZ2 * dfz + p.QEZ3 * dfz * dfz)
                 * (1.0 + (p.QEZ4 + p.QEZ5 * gamma_s) * (2.0 / math.pi)
                    * bk.atan(Bt * Ct * alpha_t)), 1.0)                          # (4.E44)
    Br = p.QBZ9 * p.LKY / p.LMUY + p.QBZ10 * By * Cy                             # (4.E45)
    Dr = (fz_mz * R0 * ((p.QDZ6 + p.QDZ7 * dfz) * p.LRES
                        + ((p.QDZ8 + p.QDZ9 * dfz) * (1.0 + p.PPZ2 * dpi)
                           + (p.QDZ10 + p.QDZ11 * dfz) * bk.abs(gamma_s)) * gamma_s * p.LKZC)
          * p.LMUY * bk.cos(alpha_s))                                            # (4.E47)
    return Kya_p, alpha_r, alpha_t, Bt, Ct, Dt, Et, Br, Dr                       # Cr = 1 (4.E46)


def _cos_alpha_prime(alpha_s, bk):
    """cos(alpha') = V_cx/V_c (4.E6) in steady state, V_cy = tan(alpha) V_cx: 1/sqrt(1+tan^2)."""
    return 1.0 / bk.sqrt(1.0 + alpha_s * alpha_s)


# ------------------------------------------------------------------------------ inputs

def prepare(p, kappa, alpha_w, fz, gamma_w, pressure, ranges="clamp", bk=None):
    """The inputs the equations see: (kappa, alpha_W, Fz, gamma_W, p, Fz of Mz, Fz of Mx, My).

    See the module docstring for what is clamped in each ``ranges`` mode.
    """
    bk = bk or _backend.select(kappa, alpha_w, fz, gamma_w, pressure)
    fz = bk.fmax(fz, 0.0)                                         # a lifted wheel: no load
    if ranges == "clamp":
        kappa = bk.fmin(bk.fmax(kappa, p.KPUMIN), p.KPUMAX)
        alpha_w = bk.fmin(bk.fmax(alpha_w, p.ALPMIN), p.ALPMAX)
        gamma_w = bk.fmin(bk.fmax(gamma_w, p.CAMMIN), p.CAMMAX)
        fz = bk.fmin(fz, p.FZMAX)
        pressure = bk.fmin(bk.fmax(pressure, p.PRESMIN), p.PRESMAX)
        low = fz < p.FZMIN
        fz_mz = bk.where(fz > 0.0, bk.fmax(fz, p.FZMIN), 0.0)
        ratio = fz / bk.where(low, p.FZMIN, 1.0)  # used only where fz < FZMIN (so FZMIN > 0)
        fz_mx = bk.where(low, fz * ratio * ratio, fz)
        fz_my = bk.where(low, fz * ratio, fz)
    elif ranges == "extrapolate":
        fz_mz = fz_mx = fz_my = fz
    else:
        raise TyreError(f"ranges = {ranges!r}; expected 'clamp' or 'extrapolate'")
    return kappa, alpha_w, fz, gamma_w, pressure, fz_mz, fz_mx, fz_my


# ------------------------------------------------------------------------------ public (ISO-W)

def fx0(p, kappa, fz, gamma_w=0.0, pressure=None, bk=None):
    """Pure longitudinal force Fx0 [N] (4.E9), file axes, inputs as given (no range clamps)."""
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(kappa, fz, gamma_w, pressure, *witnesses(p))
    _, dfz, dpi = _increments(p, fz, pressure)
    return _fx0(p, kappa, fz, gamma_w, dfz, dpi, bk)[0]


def fy0(p, alpha_w, fz, gamma_w=0.0, pressure=None, bk=None):
    """Pure side force Fy0 [N] (4.E19), file axes, inputs as given (no range clamps)."""
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(alpha_w, fz, gamma_w, pressure, *witnesses(p))
    fz0, dfz, dpi = _increments(p, fz, pressure)
    return _fy0(p, bk.tan(alpha_w), fz, bk.sin(gamma_w), fz0, dfz, dpi, bk)[0]


def mz0(p, alpha_w, fz, gamma_w=0.0, pressure=None, fz_mz=None, bk=None):
    """Pure aligning torque Mz0 [N m] (4.E31)-(4.E36), file axes, no range clamps."""
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(alpha_w, fz, gamma_w, pressure, *witnesses(p))
    fz_mz = fz if fz_mz is None else fz_mz
    fz0, dfz, dpi = _increments(p, fz, pressure)
    alpha_s, gamma_s = bk.tan(alpha_w), bk.sin(gamma_w)
    _, _, Kya, By, Cy, SHy, SVy = _fy0(p, alpha_s, fz, gamma_s, fz0, dfz, dpi, bk)
    fy0_g0 = _fy0(p, alpha_s, fz, 0.0, fz0, dfz, dpi, bk)[0]
    _, alpha_r, alpha_t, Bt, Ct, Dt, Et, Br, Dr = _trail_terms(
        p, alpha_s, fz, fz_mz, gamma_w, gamma_s, fz0, dfz, dpi, Kya, SHy, SVy, By, Cy, bk)
    cos_ap = _cos_alpha_prime(alpha_s, bk)
    t0 = Dt * weighting(alpha_t, Bt, Ct, Et, bk=bk) * cos_ap                     # (4.E33)
    mzr0 = Dr * bk.cos(bk.atan(Br * alpha_r)) * cos_ap                           # (4.E36)
    return -t0 * fy0_g0 + mzr0                                                   # (4.E31)-(4.E32)


@dataclass(frozen=True)
class FileAxesSteadyState:
    """Steady-state outputs in the file's axes and signs (arrays broadcast), SI; MF6Tyre.steady_state turns them into the project's SteadyState."""

    longitudinal_force_n: ArrayLike
    lateral_force_n: ArrayLike
    aligning_torque_nm: ArrayLike
    overturning_moment_nm: ArrayLike
    rolling_resistance_moment_nm: ArrayLike
    longitudinal_slip_stiffness_n: ArrayLike      # Kxk (4.E15), N per unit slip ratio
    cornering_stiffness_n_per_rad: ArrayLike      # Kya (4.E25), file sign (negative in ISO-W files)
    longitudinal_friction: ArrayLike              # mux (4.E13)
    lateral_friction: ArrayLike                   # muy (4.E23)
    pneumatic_trail_m: ArrayLike                  # t (4.E73)
    residual_torque_nm: ArrayLike                 # Mzr (4.E75)


def steady_state(p, kappa, alpha_w, fz, gamma_w=0.0, pressure=None, speed=None, ranges="clamp",
                 bk=None, moments=True) -> FileAxesSteadyState:
    """Combined slip with camber (4.E50)-(4.E78), Mx, My; file axes (ISO-W), SI.

    ``speed`` [m/s] (forward, > 0) enters only My; it defaults to LONGVL. Inputs are prepared by
    :func:`prepare` (``ranges`` says which clamps apply). ``moments=False`` skips Mx and My
    (returned as None), for :func:`forces`.
    """
    pressure = p.INFLPRES if pressure is None else pressure
    speed = p.LONGVL if speed is None else speed
    bk = bk or _backend.select(kappa, alpha_w, fz, gamma_w, pressure, speed, *witnesses(p))
    kappa, alpha_w, fz, gamma, pressure, fz_mz, fz_mx, fz_my = prepare(
        p, kappa, alpha_w, fz, gamma_w, pressure, ranges, bk)
    fz0, dfz, dpi = _increments(p, fz, pressure)
    alpha_s = bk.tan(alpha_w)                                                    # (4.E3)
    gamma_s = bk.sin(gamma)                                                      # (4.E4)

    fx0_, mux, Kxk, _ = _fx0(p, kappa, fz, gamma, dfz, dpi, bk)
    fy0_, muy, Kya, By, Cy, SHy, SVy = _fy0(p, alpha_s, fz, gamma_s, fz0, dfz, dpi, bk)

    # combined longitudinal force, (4.E50)-(4.E57)
    SHxa = p.RHX1                                                                # (4.E57)
    Exa = bk.fmin(p.REX1 + p.REX2 * dfz, 1.0)                                    # (4.E56)
    Bxa = (p.RBX1 + p.RBX3 * gamma_s * gamma_s) * bk.cos(bk.atan(p.RBX2 * kappa)) * p.LXAL  # (4.E54)
    Gxa = (weighting(alpha_s, Bxa, p.RCX1, Exa, SHxa, bk)                        # (4.E51), (4.E53)
           / weighting(SHxa, Bxa, p.RCX1, Exa, bk=bk))                           # (4.E52)
    fx = Gxa * fx0_                                                              # (4.E50)

    # combined lateral force, (4.E58)-(4.E67)
    DVyk = (muy * fz * (p.RVY1 + p.RVY2 * dfz + p.RVY3 * gamma_s)
            * bk.cos(bk.atan(p.RVY4 * alpha_s)))                                 # (4.E67)
    SVyk = DVyk * bk.sin(p.RVY5 * bk.atan(p.RVY6 * kappa)) * p.LVYKA            # (4.E66)
    SHyk = p.RHY1 + p.RHY2 * dfz                                                 # (4.E65)
    Eyk = bk.fmin(p.REY1 + p.REY2 * dfz, 1.0)                                    # (4.E64)
    Byk = ((p.RBY1 + p.RBY4 * gamma_s * gamma_s)
           * bk.cos(bk.atan(p.RBY2 * (alpha_s - p.RBY3))) * p.LYKA)              # (4.E62)
    Gyk = (weighting(kappa, Byk, p.RCY1, Eyk, SHyk, bk)                          # (4.E59), (4.E61)
           / weighting(SHyk, Byk, p.RCY1, Eyk, bk=bk))                           # (4.E60)
    fy = Gyk * fy0_ + SVyk                                                       # (4.E58)

    # combined aligning torque, (4.E71)-(4.E78) with (A54)-(A56)
    Kya_p, alpha_r, alpha_t, Bt, Ct, Dt, Et, Br, Dr = _trail_terms(
        p, alpha_s, fz, fz_mz, gamma, gamma_s, fz0, dfz, dpi, Kya, SHy, SVy, By, Cy, bk)
    slip_term = (Kxk / Kya_p) * (Kxk / Kya_p) * kappa * kappa
    tan_t, tan_r = bk.tan(alpha_t), bk.tan(alpha_r)
    alpha_t_eq = bk.atan(bk.sqrt(tan_t * tan_t + slip_term)) * bk.sign(alpha_t)  # (A55)
    alpha_r_eq = bk.atan(bk.sqrt(tan_r * tan_r + slip_term)) * bk.sign(alpha_r)  # (A54)
    R0 = p.UNLOADED_RADIUS
    s = R0 * (p.SSZ1 + p.SSZ2 * (fy / p.FNOMIN) + (p.SSZ3 + p.SSZ4 * dfz) * gamma) * p.LS  # (A56)
    mzr = Dr * bk.cos(bk.atan(Br * alpha_r_eq))                                  # (4.E75)
    trail = (Dt * weighting(alpha_t_eq, Bt, Ct, Et, bk=bk) * _cos_alpha_prime(alpha_s, bk)
             * p.LFZO)                                                           # (4.E73)
    if p.version == "5.2":
        mz = -trail * (fy - SVyk) + mzr + s * fx                                 # MF 5.2 manual
    else:
        fy_prime = Gyk * _fy0(p, alpha_s, fz, 0.0, fz0, dfz, dpi, bk)[0]         # (4.E74)
        mz = -trail * fy_prime + mzr + s * fx                                    # (4.E71)-(4.E72)

    if not moments:  # a flag of the call, not a value
        return FileAxesSteadyState(fx, fy, mz, None, None, Kxk, Kya, mux, muy, trail, mzr)

    # overturning moment (TNO manual form; book 4.E69)
    fn = p.FNOMIN
    mx = (R0 * fz_mx * p.LMX * (
        p.QSX1 * p.LVMX - p.QSX2 * gamma * (1.0 + p.PPMX1 * dpi) + p.QSX3 * fy / fn
        + p.QSX4 * bk.cos(p.QSX5 * bk.atan((p.QSX6 * fz_mx / fn) ** 2))
        * bk.sin(p.QSX7 * gamma + p.QSX8 * bk.atan(p.QSX9 * fy / fn))
        + p.QSX10 * bk.atan(p.QSX11 * fz_mx / fn) * gamma)
        + R0 * p.LMX * (fy * (p.QSX13 + p.QSX14 * bk.abs(gamma))
                        - fz_mx * p.QSX12 * gamma * bk.abs(gamma)))

    # rolling resistance moment, forward rolling
    v_ratio = speed / p.LONGVL
    core = p.QSY1 + p.QSY2 * fx / fn + p.QSY3 * bk.abs(v_ratio) + p.QSY4 * v_ratio ** 4
    if p.version == "5.2":
        my = -R0 * fz_my * p.LMY * core                                          # MF 5.2 manual
    else:
        my = (-R0 * fn * p.LMY * (core + (p.QSY5 + p.QSY6 * fz_my / fn) * gamma * gamma)
              * (fz_my / fn) ** p.QSY7 * (pressure / p.NOMPRES) ** p.QSY8)       # paper (A48)
    return FileAxesSteadyState(fx, fy, mz, mx, my, Kxk, Kya, mux, muy, trail, mzr)


def forces(p, kappa, alpha_w, fz, gamma_w=0.0, pressure=None, ranges="clamp", bk=None):
    """(Fx, Fy, Mz) of :func:`steady_state`, file axes."""
    out = steady_state(p, kappa, alpha_w, fz, gamma_w, pressure, None, ranges, bk, moments=False)
    return out.longitudinal_force_n, out.lateral_force_n, out.aligning_torque_nm


class ZeroSlip(NamedTuple):
    """What the pure-slip laws give at zero slip (project signs: both stiffnesses >= 0)."""

    longitudinal_stiffness_n: object       # |Kxk| (4.E15)
    cornering_stiffness_n_per_rad: object  # |Kya| (4.E25)
    peak_longitudinal_force_n: object      # Dx + |SVx| (4.E12, 4.E18): the largest |Fx0|
    peak_side_force_n: object              # Dy - SVy_W (4.E22, 4.E29): the largest Fy0, project axes


def zero_slip(p, fz, gamma_w=0.0, pressure=None, ranges="clamp", bk=None,
              mirrored=False) -> ZeroSlip:
    """Slip stiffnesses and peak forces at load fz [N] and camber gamma_w (file axes).

    The peaks are those of the curves, D + |Sv|, reached at a finite slip when C > 1. The side
    force's in the project's axes (Fy unchanged, alpha = -alpha_W) is the file's largest Fy0
    for alpha_W < 0: Dy + SVy, Dy > 0. ``mirrored`` (the tyre mounted on the other side than
    TYRESIDE, :meth:`tyre.mf6_tyre.MF6Tyre.mounted_on`): the largest of -Fy0, Dy - SVy.
    """
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(fz, gamma_w, pressure, *witnesses(p))
    kappa, alpha_w, fz, gamma, pressure, *_ = prepare(p, 0.0, 0.0, fz, gamma_w, pressure, ranges,
                                                      bk)
    fz0, dfz, dpi = _increments(p, fz, pressure)
    _, mux, Kxk, SVx = _fx0(p, kappa, fz, 0.0, dfz, dpi, bk)
    _, muy, Kya, _, _, _, SVy = _fy0(p, bk.tan(alpha_w), fz, bk.sin(gamma), fz0, dfz, dpi, bk)
    return ZeroSlip(bk.abs(Kxk), bk.abs(Kya), bk.abs(mux * fz) + bk.abs(SVx),
                    bk.abs(muy * fz) + (-SVy if mirrored else SVy))


def physical_violation(p, reference=None, pressure=None) -> str | None:
    """Where a (hypothetical) parameter set's pure-slip laws break down, or None: at 41 loads
    from 5 % of FNOMIN to FZMAX (3 FNOMIN when the file gives none) and the cambers 0, CAMMIN,
    CAMMAX (finite ones), file axes, no range clamps: the friction coefficients mux, muy
    (4.E13, 4.E23) and the slip stiffness Kxk (4.E15) must stay > 0 and the cornering stiffness
    Kya (4.E25) keep the sign it has in ``reference`` (the file's set) at FNOMIN -- wherever
    ``reference`` itself does (a file whose own laws fail at some load is not blamed on its
    variants). Numeric sets; fields may be arrays (M,) of a batch of tyres: the text names the
    first tyre that fails."""
    import numpy as np
    pressure = p.INFLPRES if pressure is None else pressure
    bk = _backend.NUMPY
    top = p.FZMAX if math.isfinite(float(np.max(p.FZMAX))) else 3.0 * p.FNOMIN
    loads = np.linspace(0.05 * p.FNOMIN, top, 41)[:, None, None]
    cambers = np.array([0.0] + [float(c) for c in (p.CAMMIN, p.CAMMAX)
                                if math.isfinite(float(c))])[None, :, None]
    ref = reference or p
    sign = float(np.sign(np.ravel(zero_slip_raw(ref, ref.FNOMIN, 0.0, ref.INFLPRES)[3])[0]) or -1)
    with np.errstate(all="ignore"):
        mux, muy, kxk, kya = zero_slip_raw(p, loads, cambers, pressure, bk)
        own = (zero_slip_raw(ref, loads, cambers, ref.INFLPRES, bk) if reference is not None
               else (1.0, 1.0, 1.0, sign))     # no reference: every point counts
        checks = (("longitudinal friction mux (4.E13)", mux, own[0], "> 0"),
                  ("lateral friction muy (4.E23)", muy, own[1], "> 0"),
                  ("slip stiffness Kxk (4.E15)", kxk, own[2], "> 0"),
                  ("cornering stiffness Kya (4.E25)", sign * kya, sign * own[3],
                   f"{'<' if sign < 0 else '>'} 0 as in the file"))
        for name, values, reference_values, expected in checks:
            values = np.broadcast_to(values, np.broadcast_shapes(np.shape(values),
                                                                 (41, cambers.size, 1)))
            bad = ~(values > 0.0) & (np.asarray(reference_values) > 0.0)
            if bad.any():
                i, j, k = np.unravel_index(int(np.argmax(bad)), bad.shape)
                tyre = f" (tyre {k} of the batch)" if values.shape[2] > 1 else ""
                shown = float(values[i, j, k]) * (sign if "Kya" in name else 1.0)
                return (f"{name} = {shown:.4g} at Fz = {float(loads[i, 0, 0]):.0f} N, camber "
                        f"{math.degrees(float(cambers[0, j, 0])):.1f} deg{tyre}; expected "
                        f"{expected} from 5 % of FNOMIN to FZMAX")
    return None


def zero_slip_raw(p, fz, gamma_w=0.0, pressure=None, bk=None):
    """(mux, muy, Kxk, Kya) at zero slip, load fz [N], camber gamma_w, file axes and signs, no
    range clamps (:func:`physical_violation`)."""
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(fz, gamma_w, pressure, *witnesses(p))
    fz0, dfz, dpi = _increments(p, fz, pressure)
    _, mux, kxk, _ = _fx0(p, 0.0, fz, 0.0, dfz, dpi, bk)
    _, muy, kya, *_ = _fy0(p, 0.0, fz, bk.sin(gamma_w), fz0, dfz, dpi, bk)
    return mux, muy, kxk, kya


# ------------------------------------------------------------------------------ relaxation

# the keys each version's relaxation lengths need from the file (no published default)
RELAXATION_KEYS = {"5.2": ("PTX1", "PTY1", "PTY2"),
                   "6.1": ("LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS"),
                   "6.2": ("LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS")}


def carcass_stiffnesses(p, fz, pressure=None, bk=None):
    """(C_x, C_y) [N/m], the overall longitudinal and lateral carcass stiffnesses of MF 6.1/6.2:
    LONGITUDINAL_STIFFNESS (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi) and the same with
    LATERAL_STIFFNESS, PCFY1-3 (Besselink, Schmeitz & Pacejka 2010, eqs. 17-18; MFeval's
    ``calculateRelax``)."""
    pressure = p.INFLPRES if pressure is None else pressure
    _, dfz, dpi = _increments(p, fz, pressure)
    cx = (p.LONGITUDINAL_STIFFNESS * (1.0 + p.PCFX1 * dfz + p.PCFX2 * dfz * dfz)
          * (1.0 + p.PCFX3 * dpi))
    cy = (p.LATERAL_STIFFNESS * (1.0 + p.PCFY1 * dfz + p.PCFY2 * dfz * dfz)
          * (1.0 + p.PCFY3 * dpi))
    return cx, cy


def relaxation_lengths(p, fz, pressure=None, ranges="clamp", bk=None):
    """(sigma_kappa, sigma_alpha) [m] at load fz [N], zero slip and camber, as MFeval's
    ``calculateRelax`` (which follows the MF-Tyre equation manuals and Besselink, Schmeitz &
    Pacejka 2010):

    * MF 5.2: sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) (R0/FNOMIN) LSGKP and
      sigma_alpha = PTY1 sin(2 atan(Fz/(PTY2 Fz0'))) R0 LFZO LSGAL (Fz0' = LFZO FNOMIN; the
      camber factor (1 - PKY3 |gamma|) is 1 at zero camber);
    * MF 6.1/6.2: sigma_kappa = |Kxk|/C_x and sigma_alpha = |Kya|/C_y (Besselink et al. 2010
      eq. 19), the slip stiffnesses (4.E15), (4.E25) over :func:`carcass_stiffnesses`.

    The load is prepared as for the forces (:func:`prepare`: Fz >= 0, clamped to FZMAX in clamp
    mode); a lifted wheel has zero relaxation lengths.
    """
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(fz, pressure, *witnesses(p))
    _, _, fz, _, pressure, *_ = prepare(p, 0.0, 0.0, fz, 0.0, pressure, ranges, bk)
    if p.version == "5.2":                                   # a version string, not a value
        fz0, dfz, _ = _increments(p, fz, pressure)
        R0 = p.UNLOADED_RADIUS
        sigma_kappa = (fz * (p.PTX1 + p.PTX2 * dfz) * bk.exp(-p.PTX3 * dfz)
                       * (R0 / p.FNOMIN) * p.LSGKP)
        sigma_alpha = (p.PTY1 * bk.sin(2.0 * bk.atan(fz / (p.PTY2 * fz0))) * R0 * p.LFZO
                       * p.LSGAL)
        return sigma_kappa, sigma_alpha
    stiff = zero_slip(p, fz, 0.0, pressure, "extrapolate", bk)   # fz is prepared already
    cx, cy = carcass_stiffnesses(p, fz, pressure, bk)
    return stiff.longitudinal_stiffness_n / cx, stiff.cornering_stiffness_n_per_rad / cy


# ------------------------------------------------------------------------------ radii

def _stiffness_pressure(p, pressure):
    dpi = 0.0 if p.version == "5.2" else (pressure - p.NOMPRES) / p.NOMPRES
    return 1.0 + p.PFZ1 * dpi


def free_radius(p, angular_speed, bk=None):
    """R_Omega = R0 (Q_RE0 + Q_V1 (Omega R0/V0)^2) [m] (paper eq. 1): the spinning free radius."""
    R0 = p.UNLOADED_RADIUS
    return R0 * (p.Q_RE0 + p.Q_V1 * (angular_speed * R0 / p.LONGVL) ** 2)


def effective_rolling_radius(p, fz, angular_speed, pressure=None, bk=None):
    """R_e = R_Omega - (FNOMIN/Cz)(DREFF atan(BREFF Fz/FNOMIN) + FREFF Fz/FNOMIN) [m].

    Paper eq. (7) with Cz = VERTICAL_STIFFNESS (1 + PFZ1 dpi) (paper eq. 5); ``angular_speed``
    [rad/s] is the wheel's spin rate, ``fz`` [N] >= 0.
    """
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(fz, angular_speed, pressure)
    fz = bk.fmax(fz, 0.0)
    cz = p.VERTICAL_STIFFNESS * _stiffness_pressure(p, pressure)
    fn = p.FNOMIN
    return (free_radius(p, angular_speed, bk)
            - fn / cz * (p.DREFF * bk.atan(p.BREFF * fz / fn) + p.FREFF * fz / fn))


def angular_speed(p, kappa, fz, speed, pressure=None, iterations=8, bk=None):
    """The spin rate [rad/s] of a wheel at slip kappa and forward speed [m/s]: Omega R_e = V(1+k).

    R_e depends on Omega only through Q_V1 (small), so a fixed number of fixed-point steps from
    Omega = V(1+kappa)/R0 converges (to 1e-12 relative in well under 8 steps for the samples).
    """
    bk = bk or _backend.select(kappa, fz, speed)
    omega = speed * (1.0 + kappa) / p.UNLOADED_RADIUS
    for _ in range(iterations):
        omega = speed * (1.0 + kappa) / effective_rolling_radius(p, fz, omega, pressure, bk)
    return omega


def _vertical_force(p, deflection, fx, fy, gamma_w, angular_speed, loaded, free, pressure, bk):
    """Fz of a deflection rho [m]: paper eqs. (2)-(4) (6.1); the 6.2 manual terms for 6.2."""
    R0, fn = p.UNLOADED_RADIUS, p.FNOMIN
    q_fz1 = bk.sqrt(bk.fmax((p.VERTICAL_STIFFNESS * R0 / fn) ** 2 - 4.0 * p.Q_FZ2, 0.0))
    speed_term = 1.0 + p.Q_V2 * (R0 / p.LONGVL) * bk.abs(angular_speed)
    fx_term = (p.Q_FCX * fx / fn) ** 2
    if p.version == "6.2":
        ratio = loaded / free
        shift = (p.Q_FYS1 + p.Q_FYS2 * ratio + p.Q_FYS3 * ratio * ratio) * gamma_w
        fy_term = ((deflection / R0) ** p.Q_FCY2 * p.Q_FCY * (fy - shift) / fn) ** 2
    else:
        fy_term = (p.Q_FCY * fy / fn) ** 2
    x = deflection / R0
    return ((speed_term - fx_term - fy_term) * _stiffness_pressure(p, pressure)
            * (q_fz1 * x + p.Q_FZ2 * x * x) * fn)


def loaded_radius(p, fz, fx=0.0, fy=0.0, gamma_w=0.0, angular_speed=0.0, pressure=None,
                  iterations=12, bk=None):
    """The loaded radius R_l [m] at load fz [N], file axes.

    MF 5.2/6.1: Fz = (1 + Q_V2 R0|Omega|/V0 - (Q_FCX Fx/Fz0)^2 - (Q_FCY Fy/Fz0)^2)(1 + PFZ1 dpi)
    (Q_FZ1 rho/R0 + Q_FZ2 (rho/R0)^2) Fz0 with Q_FZ1 = sqrt((Cz R0/Fz0)^2 - 4 Q_FZ2) (paper eqs.
    2-4), solved for rho in closed form (the root written without a division by Q_FZ2, so Q_FZ2 = 0
    works), R_l = R_Omega - rho. MF 6.2 adds, as the MF-Swift 6.2 manual and MFeval: the deflection
    rho_z = rho_zfr + rho_zg with the camber deflection rho_zg = ((Q_CAM1 Rl + Q_CAM2 Rl^2) gamma /
    (Q_CAM1 R_Omega + Q_CAM2 R_Omega^2) gamma)^2 (r_tw/8)|tan gamma| - Q_CAM3 rho_zfr |gamma|,
    r_tw = (1.075 - 0.5 ASPECT_RATIO) WIDTH, and the Fy term (rho_z/R0)^Q_FCY2 Q_FCY (Fy - S_fyg)/Fz0
    with S_fyg = (Q_FYS1 + Q_FYS2 Rl/R_Omega + Q_FYS3 (Rl/R_Omega)^2) gamma; Rl is implicit, found
    by a fixed number of secant steps (no value branches: CasADi too). No bottoming. Where the
    Fx, Fy terms exceed the stiffness (far outside the file's ranges) the stiffness factor is
    floored at 1e-15 N and R_l at 0, as MFeval does.
    """
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(fz, fx, fy, gamma_w, angular_speed, pressure)
    fz = bk.fmax(fz, 0.0)
    free = free_radius(p, angular_speed, bk)
    R0, fn = p.UNLOADED_RADIUS, p.FNOMIN
    q_fz1 = bk.sqrt(bk.fmax((p.VERTICAL_STIFFNESS * R0 / fn) ** 2 - 4.0 * p.Q_FZ2, 0.0))
    factor = ((1.0 + p.Q_V2 * (R0 / p.LONGVL) * bk.abs(angular_speed) - (p.Q_FCX * fx / fn) ** 2
               - (p.Q_FCY * fy / fn) ** 2) * _stiffness_pressure(p, pressure) * fn)
    c = fz / bk.fmax(factor, 1e-15)  # the force terms can exceed 1: floored as MFeval (1e-15 N)
    x = 2.0 * c / (q_fz1 + bk.sqrt(q_fz1 * q_fz1 + 4.0 * p.Q_FZ2 * c))  # root of Q_FZ2 x^2 + Q_FZ1 x = c
    rl_61 = bk.fmax(free - x * R0, 0.0)                               # R_l >= 0 (MFeval)
    if p.version != "6.2":
        return rl_61

    rtw = (1.075 - 0.5 * p.ASPECT_RATIO) * p.WIDTH
    abs_g = bk.abs(gamma_w)

    def residual(rl):
        rho_fr = bk.fmax(free - rl, 0.0)
        num = p.Q_CAM1 * rl + p.Q_CAM2 * rl * rl
        den = p.Q_CAM1 * free + p.Q_CAM2 * free * free
        den_safe = bk.where(bk.abs(den) > 0.0, den, 1.0)
        cam = bk.where(bk.abs(den) > 0.0, (num / den_safe) ** 2, 0.0)  # the gammas cancel
        rho_g = cam * (rtw / 8.0) * bk.abs(bk.tan(gamma_w)) - p.Q_CAM3 * rho_fr * abs_g
        rho = bk.fmax(rho_fr + rho_g, 1e-12)
        return _vertical_force(p, rho, fx, fy, gamma_w, angular_speed, rl, free, pressure, bk) - fz

    x0, x1 = rl_61, rl_61 - 1e-4 * R0
    y0, y1 = residual(x0), residual(x1)
    for _ in range(iterations):
        dy = y1 - y0
        ok = bk.abs(dy) > 1e-9 * fn
        x2 = bk.where(ok, x1 - y1 * (x1 - x0) / bk.where(ok, dy, 1.0), x1)
        x0, y0 = x1, y1
        x1 = x2
        y1 = residual(x1)
    return x1


def contact_patch(p, fz, pressure=None, bk=None):
    """(a, b): half length and half width [m] of the contact patch at load fz [N].

    MF 6.x (paper eqs. 9-10): a = R0 (Q_RA2 f + Q_RA1 sqrt(f)), b = WIDTH (Q_RB2 f + Q_RB1 f^(1/3)),
    f = Fz/(Cz R0), Cz = VERTICAL_STIFFNESS (1 + PFZ1 dpi). MF 5.2 (MF-Tyre 5.2, as MFeval):
    a = R0 (Q_A2 Fz/Fz0 + Q_A1 sqrt(Fz/Fz0)), b = WIDTH/2, and when the file gives neither Q_A1 nor
    Q_A2, Q_A1 = -0.0388 y^3 + 0.2509 y^2 - 0.6283 y + 0.6279, y = log10(R0 Cz/Fz0), Q_A2 = 1.693
    Q_A1^2. A load that would push the loaded radius below RIM_RADIUS + BOTTOM_OFFST counts as
    the load at that point (MFeval's bottoming).
    """
    pressure = p.INFLPRES if pressure is None else pressure
    bk = bk or _backend.select(fz, pressure)
    fz = bk.fmax(fz, 0.0)
    R0, fn = p.UNLOADED_RADIUS, p.FNOMIN
    cz = p.VERTICAL_STIFFNESS * _stiffness_pressure(p, pressure)
    travel = R0 - p.RIM_RADIUS - p.BOTTOM_OFFST
    fz = bk.where(R0 - fz / cz < p.RIM_RADIUS + p.BOTTOM_OFFST, travel * cz, fz)
    if p.version == "5.2":
        y = bk.log(R0 * p.VERTICAL_STIFFNESS / fn) / math.log(10.0)
        derived_a1 = ((-0.0388 * y + 0.2509) * y - 0.6283) * y + 0.6279
        given = (p.Q_A1 != 0.0) + (p.Q_A2 != 0.0) > 0    # coefficients of the file, either set
        q_a1 = bk.where(given, p.Q_A1, derived_a1)
        q_a2 = bk.where(given, p.Q_A2, 1.693 * derived_a1 * derived_a1)
        ratio = fz / fn
        return R0 * (q_a2 * ratio + q_a1 * bk.sqrt(ratio)), 0.5 * p.WIDTH + 0.0 * fz
    ratio = fz / (cz * R0)
    a = R0 * (p.Q_RA2 * ratio + p.Q_RA1 * bk.sqrt(ratio))
    b = p.WIDTH * (p.Q_RB2 * ratio + p.Q_RB1 * ratio ** (1.0 / 3.0))
    return a, b
