"""Named layouts of state, input and unknown vectors: read every entry by its name.

    s = model.states                       # Layout("vx_m_s", "vy_m_s", "yaw_rate_rad_s", ...)
    s.yaw_rate_rad_s                       # -> 2, the position of that state
    s.index("yaw_rate_rad_s")              # the same; VehicleError naming the valid names
    s.indices("vx_m_s", "vy_m_s")          # -> (0, 1)
    s.vector(vx_m_s=25.0)                  # numpy vector, the entries not named are 0
    s.ordered(vx_m_s=dvx, vy_m_s=dvy, ...) # list in layout order; every name exactly once

A misspelt or renamed entry fails at its first use (:class:`UnknownName`, both a VehicleError
and an AttributeError, so ``hasattr`` keeps working).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from vehicle.errors import VehicleError


class UnknownName(VehicleError, AttributeError):
    """A name that is not in a layout (the message lists the valid ones)."""


class Layout:
    """An ordered tuple of entry names (SI unit in each name) with lookups by name.

    Each name is also an instance attribute holding its position (a plain attribute lookup:
    cheap enough for the models' equations, which read every state by name)."""

    names: tuple[str, ...]
    what: str
    _position: dict[str, int]

    def __init__(self, names: Iterable[str], what: str = "entry"):
        names = tuple(names)
        if len(set(names)) != len(names):
            raise VehicleError(f"{what} names {names} are not unique")
        reserved = [name for name in names if hasattr(Layout, name) or name.startswith("_")
                    or name in ("names", "what")]
        if reserved:
            raise VehicleError(f"{what} names {reserved} clash with the Layout's own attributes")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "what", what)
        object.__setattr__(self, "_position", {name: i for i, name in enumerate(names)})
        for i, name in enumerate(names):
            object.__setattr__(self, name, i)

    def __setattr__(self, name, value):
        raise AttributeError("a Layout is immutable")

    def __len__(self) -> int:
        return len(self.names)

    def __iter__(self):
        return iter(self.names)

    def __contains__(self, name) -> bool:
        return name in self._position

    def __eq__(self, other) -> bool:
        return isinstance(other, Layout) and other.names == self.names

    def __hash__(self) -> int:
        return hash(self.names)

    def __repr__(self) -> str:
        return f"Layout{self.names}"

    def __getattr__(self, name: str) -> int:       # only called for names not in the layout
        if name.startswith("_"):
            raise AttributeError(name)
        return self.index(name)

    def __getstate__(self):
        return (self.names, self.what)

    def __setstate__(self, state):
        Layout.__init__(self, *state)

    def index(self, name: str) -> int:
        """The position of ``name``; UnknownName (a VehicleError) listing the valid names."""
        try:
            return self._position[name]
        except (KeyError, TypeError):
            raise UnknownName(f"unknown {self.what} {name!r}; expected one of {self.names}") \
                from None

    def indices(self, *names: str) -> tuple:
        """The positions of several names, in the order given."""
        return tuple(self.index(name) for name in names)

    def vector(self, **values: float) -> np.ndarray:
        """A float vector (len,) from named values; the entries not named are 0."""
        x = np.zeros(len(self.names))
        for name, value in values.items():
            x[self.index(name)] = value
        return x

    def ordered(self, **values: Any) -> list:
        """The values as a list in layout order (floats, arrays or CasADi expressions); every
        name of the layout must be given exactly once."""
        if len(values) == len(self.names):
            try:
                return [values[name] for name in self.names]
            except KeyError:
                pass
        for name in values:
            self.index(name)
        missing = [name for name in self.names if name not in values]
        if missing:
            raise VehicleError(f"{self.what} values missing for {missing}")
        return [values[name] for name in self.names]

    def select(self, vector: Sequence | Any, *names: str) -> list:
        """The entries of ``vector`` (a sequence, array or CasADi vector) at the named
        positions, as a list."""
        try:
            return [vector[self._position[name]] for name in names]
        except KeyError:
            return [vector[self.index(name)] for name in names]
