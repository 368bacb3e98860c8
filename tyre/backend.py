"""Elementary functions for the three ways the equations are evaluated.

Every tyre and vehicle equation in the project takes its elementary functions from one of these
namespaces, so a single definition serves

* ``NUMPY``  — arrays, vectorised and broadcasting;
* ``MATH``   — plain Python floats (the cheapest path for one vehicle's four wheels);
* ``CASADI`` — SX/MX/DM expressions (exact derivatives, optimal control, code generation).

Equations never branch with a Python ``if`` on a value: they call ``bk.where(cond, a, b)``.
``select(*values)`` picks the namespace from the inputs: CasADi if any input is symbolic, ``math``
if every input is a plain Python number, numpy otherwise.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

try:  # casadi is a declared dependency, but the numeric paths must not need it
    import casadi as _ca
except ImportError:  # pragma: no cover - exercised only on a broken install
    _ca = None  # type: ignore[assignment]


def _math_where(condition, if_true, if_false):
    return if_true if condition else if_false


def _math_sign(x):
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)   # also for numpy scalars (no bool arithmetic)


NUMPY = SimpleNamespace(
    name="numpy",
    sin=np.sin, cos=np.cos, tan=np.tan, atan=np.arctan, atan2=np.arctan2, tanh=np.tanh,
    sqrt=np.sqrt, exp=np.exp, log=np.log, abs=np.abs, sign=np.sign, hypot=np.hypot,
    fmin=np.minimum, fmax=np.maximum, where=np.where, pi=math.pi,
)

MATH = SimpleNamespace(
    name="math",
    sin=math.sin, cos=math.cos, tan=math.tan, atan=math.atan, atan2=math.atan2, tanh=math.tanh,
    sqrt=math.sqrt, exp=math.exp, log=math.log, abs=abs, sign=_math_sign, hypot=math.hypot,
    fmin=min, fmax=max, where=_math_where, pi=math.pi,
)

if _ca is not None:
    CASADI = SimpleNamespace(
        name="casadi",
        sin=_ca.sin, cos=_ca.cos, tan=_ca.tan, atan=_ca.atan, atan2=_ca.atan2, tanh=_ca.tanh,
        sqrt=_ca.sqrt, exp=_ca.exp, log=_ca.log, abs=_ca.fabs, sign=_ca.sign,
        hypot=lambda a, b: _ca.sqrt(a * a + b * b),
        fmin=_ca.fmin, fmax=_ca.fmax, where=_ca.if_else, pi=math.pi,
    )
    _CASADI_TYPES = (_ca.SX, _ca.MX, _ca.DM)
else:  # pragma: no cover
    CASADI = None
    _CASADI_TYPES = ()

_SCALAR_TYPES = (float, int)


def is_symbolic(value) -> bool:
    """True for CasADi SX/MX/DM values."""
    return isinstance(value, _CASADI_TYPES)


def select(*values):
    """The backend namespace for these inputs (CasADi > numpy > math)."""
    scalar = True
    for value in values:
        if isinstance(value, _CASADI_TYPES):
            return CASADI
        if scalar and not (isinstance(value, _SCALAR_TYPES) and not isinstance(value, bool)):
            scalar = False
    return MATH if scalar else NUMPY
