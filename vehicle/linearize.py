"""Linearisation at an operating point into a python-control StateSpace, with CasADi's exact
jacobian of the same rhs (no finite differences): the one linearisation of the project.

    x0, u0 = m.straight_running(30.0)            # or m.steady_cornering(30.0, steer_angle_rad)
    sys = vehicle.linearize(m, x0, u0, inputs=["steer_angle_rad"],
                            outputs=["yaw_rate_rad_s", "lateral_acceleration_m_s2"])
    from vehicle.linearize import jacobians; A, B = jacobians(m, x0, u0)    # full size

The states default to the dynamic states (the path states x, y, yaw angle do not feed back into
the dynamics); inputs default to all of the model's inputs, outputs to the chosen states. The
CasADi Function of the jacobians is built once per model and output list and cached on the
model (building it costs about a second for the two-track; evaluating it some 10-100 us), so a
scan over many operating points calls :func:`linearize` at each point.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import casadi as ca
import control
import numpy as np

from vehicle.errors import VehicleError

if TYPE_CHECKING:
    from vehicle.model import Model

MAX_CACHED_OUTPUT_LISTS = 8


def jacobian_function(model: Model, outputs: Sequence[str] = ()) -> ca.Function:
    """casadi.Function("linearisation", [x, u], [A, B, C, D]): A = d rhs/dx, B = d rhs/du (full
    size), C = dy/dx, D = dy/du for y the named outputs (states or model.outputs() signals);
    cached per model and output list."""
    outputs = tuple(outputs)
    cache = model.__dict__.setdefault("_linearisation_functions", {})
    if outputs in cache:
        return cache[outputs]
    if model.tyres_are_batch:
        raise VehicleError("linearize needs scalar tyre coefficients; this model's tyres hold "
                           "arrays (a batch)")
    x = ca.SX.sym("x", model.n_states)
    u = ca.SX.sym("u", model.n_inputs)
    f = model.rhs(x, u)
    signals = model.outputs(x, u) if any(n not in model.states for n in outputs) else {}
    rows = []
    for name in outputs:
        if name in model.states:
            rows.append(x[model.states.index(name)])
        elif name in signals:
            rows.append(ca.SX(signals[name]))
        else:
            raise VehicleError(f"unknown output {name!r}; expected a state {model.state_names} "
                               f"or one of {sorted(signals)}")
    y = ca.vertcat(*rows) if rows else ca.SX(0, 1)
    function = ca.Function("linearisation", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u),
                                                     ca.jacobian(y, x), ca.jacobian(y, u)],
                           ["x", "u"], ["A", "B", "C", "D"])
    if len(cache) >= MAX_CACHED_OUTPUT_LISTS:
        cache.pop(next(iter(cache)))
    cache[outputs] = function
    return function


def _point(model, x0, u0):
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    if x0.shape != (model.n_states,) or u0.shape != (model.n_inputs,):
        raise VehicleError(f"x0 has shape {x0.shape}, u0 {u0.shape}; expected "
                           f"({model.n_states},) and ({model.n_inputs},)")
    return x0, u0


def jacobians(model: Model, x0: np.ndarray, u0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) = (d rhs/dx, d rhs/du) at (x0, u0), full size, from CasADi's exact jacobian."""
    x0, u0 = _point(model, x0, u0)
    A, B, _, _ = jacobian_function(model)(x0, u0)
    return np.array(A), np.array(B)


def linearize(model: Model, x0: np.ndarray, u0: np.ndarray,
              states: Sequence[str] | None = None, inputs: Sequence[str] | None = None,
              outputs: Sequence[str] | None = None) -> control.StateSpace:
    """The linearisation dx = A dx + B du, y = C dx + D du at (x0, u0) as a StateSpace.

    states / inputs: names from model.state_names / model.input_names (default: the dynamic
    states / every input); outputs: names of states or of model.outputs() signals (default: the
    selected states).
    """
    x0, u0 = _point(model, x0, u0)
    states = tuple(model.dynamic_state_names if states is None else states)
    inputs = tuple(model.input_names if inputs is None else inputs)
    outputs = tuple(states if outputs is None else outputs)
    si = list(model.states.indices(*states))
    ui = list(model.inputs.indices(*inputs))
    A, B, C, D = (np.array(v) for v in jacobian_function(model, outputs)(x0, u0))
    return control.ss(A[np.ix_(si, si)], B[np.ix_(si, ui)], C[:, si], D[:, ui],
                      states=list(states), inputs=list(inputs), outputs=list(outputs),
                      name=f"{model.name}_linear")
