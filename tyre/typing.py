"""The type aliases of the public API (``from tyre.typing import ArrayLike``).

Every tyre and vehicle equation is one definition for three backends (:mod:`tyre.backend`): plain
Python floats, numpy arrays (vectorised, broadcasting) and CasADi expressions (exact derivatives,
optimal control). A slip, a load or a coefficient may therefore be any of them, and the result is
of the same kind. The signatures of the packages say so with these names rather than ``Any``:

* ``Numeric`` — a float or a numpy array (an ``int`` is accepted where a float is);
* ``Symbolic`` — a CasADi expression, ``casadi.SX`` or ``casadi.MX`` (``casadi.DM`` is numeric to
  CasADi and accepted where ``Symbolic`` is, as a matrix);
* ``ArrayLike`` — any of the three: what a backend-generic function takes and returns;
* ``FloatArray`` — a numpy array of float64, what the numeric-only paths return;
* ``Backend`` — one of the namespaces of :mod:`tyre.backend` (``NUMPY``, ``MATH``, ``CASADI``).

To a type checker (``./run typecheck``, mypy) ``ArrayLike``, ``Numeric`` and ``Symbolic`` mean
"any value": as unions, every backend-generic equation would be rejected, since a checker tries
each pair of members in ``a * b`` and CasADi's SX and MX do not mix (nor may they at run time: a
function is called with one kind, which a union cannot say). The unions above are what they mean
to a reader, to ``help()`` and to the documentation; ``FloatArray`` and ``Backend`` are checked
as written. Keep the aliases few: a new one belongs here only when several modules need it.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, TypeAlias, Union

import casadi
import numpy as np
import numpy.typing as npt

__all__ = ["ArrayLike", "Numeric", "Symbolic", "FloatArray", "Backend"]

if TYPE_CHECKING:   # the static meaning: see the module docstring
    Numeric: TypeAlias = Any
    Symbolic: TypeAlias = Any
    ArrayLike: TypeAlias = Any
else:
    Numeric: TypeAlias = Union[float, np.ndarray]
    Symbolic: TypeAlias = Union[casadi.SX, casadi.MX, casadi.DM]
    ArrayLike: TypeAlias = Union[float, np.ndarray, casadi.SX, casadi.MX, casadi.DM]
FloatArray: TypeAlias = npt.NDArray[np.float64]
Backend: TypeAlias = SimpleNamespace
