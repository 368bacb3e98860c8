"""Linearisation at an operating point into a python-control StateSpace, with CasADi's exact
jacobian of the same rhs (no finite differences).

    x0, u0 = m.straight_running(30.0)            # or m.steady_cornering(30.0, steer_angle_rad)
    sys = vehicle.linearize(m, x0, u0, inputs=["steer_angle_rad"],
                            outputs=["yaw_rate_rad_s", "lateral_acceleration_m_s2"])

The states default to the dynamic states (the path states x, y, yaw angle do not feed back into
the dynamics); inputs default to all of the model's inputs, outputs to the chosen states.
"""

from __future__ import annotations

import casadi as ca
import control
import numpy as np

from vehicle.errors import VehicleError


def jacobians(model, x0, u0):
    """(A, B) = (d rhs/dx, d rhs/du) at (x0, u0), full size, from CasADi's exact jacobian."""
    x = ca.SX.sym("x", model.n_states)
    u = ca.SX.sym("u", model.n_inputs)
    f = model.rhs(x, u)
    function = ca.Function("rhs_jacobians", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u)])
    A, B = function(np.asarray(x0, dtype=float), np.asarray(u0, dtype=float))
    return np.array(A), np.array(B)


def linearize(model, x0, u0, states=None, inputs=None, outputs=None) -> control.StateSpace:
    """The linearisation dx = A dx + B du, y = C dx + D du at (x0, u0) as a StateSpace.

    states / inputs: names from model.state_names / model.input_names (default: the dynamic
    states / every input); outputs: names of states or of model.outputs() signals (default: the
    selected states).
    """
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    if x0.shape != (model.n_states,) or u0.shape != (model.n_inputs,):
        raise VehicleError(f"x0 has shape {x0.shape}, u0 {u0.shape}; expected "
                           f"({model.n_states},) and ({model.n_inputs},)")
    states = tuple(model.dynamic_state_names if states is None else states)
    inputs = tuple(model.input_names if inputs is None else inputs)
    outputs = tuple(states if outputs is None else outputs)
    si = [model.state_index(n) for n in states]
    ui = [model.input_index(n) for n in inputs]
    x = ca.SX.sym("x", model.n_states)
    u = ca.SX.sym("u", model.n_inputs)
    f = model.rhs(x, u)
    signals = model.outputs(x, u)
    rows = []
    for name in outputs:
        if name in model.state_names:
            rows.append(x[model.state_index(name)])
        elif name in signals:
            rows.append(signals[name] + 0 * x[0])
        else:
            raise VehicleError(f"unknown output {name!r}; expected a state {model.state_names} "
                               f"or one of {sorted(signals)}")
    y = ca.vertcat(*rows)
    function = ca.Function("linearisation", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u),
                                          ca.jacobian(y, x), ca.jacobian(y, u)])
    A, B, C, D = (np.array(v) for v in function(x0, u0))
    return control.ss(A[np.ix_(si, si)], B[np.ix_(si, ui)], C[:, si], D[:, ui],
                      states=list(states), inputs=list(inputs), outputs=list(outputs),
                      name=f"{model.name}_linear")
