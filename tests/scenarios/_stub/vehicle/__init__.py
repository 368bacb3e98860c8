"""A development stand-in for the contract's vehicle API (issue 3), used ONLY when the real
vehicle package is absent. A plain nonlinear single-track model with the MF87 tyre; both
"single_track" and "two_track" return it. Not part of the product."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import tyre
from tyre import backend


class VehicleError(ValueError):
    pass


@dataclass(frozen=True)
class VehicleParameters:
    name: str = "midsize_sedan"
    mass_kg: float = 1500.0
    yaw_inertia_kg_m2: float = 2500.0
    wheelbase_m: float = 2.7
    cg_to_front_axle_m: float = 1.2
    cg_height_m: float = 0.55
    track_front_m: float = 1.55
    track_rear_m: float = 1.55
    tyre_front: object = None
    tyre_rear: object = None

    def with_tyres(self, front=None, rear=None):
        f = self.tyre_front if front is None else (front if isinstance(front, tyre.Tyre) else tyre.load(front))
        r = self.tyre_rear if rear is None else (rear if isinstance(rear, tyre.Tyre) else tyre.load(rear))
        return dataclasses.replace(self, tyre_front=f, tyre_rear=r)

    def replace(self, **kw):
        return dataclasses.replace(self, **kw)


def shipped():
    return ["midsize_sedan"]


def load(name):
    if name != "midsize_sedan":
        raise VehicleError(f"{name!r}: no such vehicle")
    t = tyre.load("bakker1987")
    return VehicleParameters(tyre_front=t, tyre_rear=t)


class Model:
    state_names = ("vx_m_s", "vy_m_s", "yaw_rate_rad_s", "x_m", "y_m", "yaw_angle_rad")
    dynamic_state_names = state_names[:3]
    input_names = ("steer_angle_rad", "longitudinal_force_n")

    def __init__(self, p, name):
        self.params, self.name = p, name
        self.n_states, self.n_inputs = 6, 2

    def control(self, steer, force, rear_steer_angle=0.0):
        if backend.is_symbolic(steer) or backend.is_symbolic(force):
            import casadi
            return casadi.vertcat(steer, force)
        return np.array([steer, force], dtype=float) if np.ndim(steer) == 0 else np.vstack([steer, force])

    def _forces(self, x, u):
        p = self.params
        bk = backend.select(x[0], u[0])
        vx, vy, r, psi = x[0], x[1], x[2], x[5]
        steer, force = u[0], u[1]
        a = p.cg_to_front_axle_m
        b = p.wheelbase_m - a
        g = 9.81
        fzf = p.mass_kg * g * b / p.wheelbase_m / 2
        fzr = p.mass_kg * g * a / p.wheelbase_m / 2
        af = steer - bk.atan2(vy + a * r, vx)
        ar = -bk.atan2(vy - b * r, vx)
        fxf = bk.fmin(force, 0.0) * 0.6
        fxr = bk.fmax(force, 0.0) + bk.fmin(force, 0.0) * 0.4
        fyf = 2 * p.tyre_front.forces_unchecked(0.0, af, fzf, 0.0, bk)[1]
        fyr = 2 * p.tyre_rear.forces_unchecked(0.0, ar, fzr, 0.0, bk)[1]
        muf, mur = 2 * 1.0 * fzf, 2 * 1.0 * fzr
        fyf = fyf * bk.sqrt(bk.fmax(1 - (fxf / muf) ** 2, 0.01))
        fyr = fyr * bk.sqrt(bk.fmax(1 - (fxr / mur) ** 2, 0.01))
        drag = 0.4 * vx * vx + 150.0
        fx_body = fxf * bk.cos(steer) - fyf * bk.sin(steer) + fxr - drag
        fy_body = fxf * bk.sin(steer) + fyf * bk.cos(steer) + fyr
        mz = a * (fxf * bk.sin(steer) + fyf * bk.cos(steer)) - b * fyr
        return bk, vx, vy, r, psi, af, ar, fx_body, fy_body, mz

    def rhs(self, x, u):
        p = self.params
        bk, vx, vy, r, psi, af, ar, fx, fy, mz = self._forces(x, u)
        dx = [fx / p.mass_kg + vy * r, fy / p.mass_kg - vx * r, mz / p.yaw_inertia_kg_m2,
              vx * bk.cos(psi) - vy * bk.sin(psi), vx * bk.sin(psi) + vy * bk.cos(psi), r]
        if backend.is_symbolic(x):
            import casadi
            return casadi.vertcat(*dx)
        return np.array(dx) if np.ndim(x) == 1 else np.stack(dx)

    def outputs(self, x, u):
        p = self.params
        bk, vx, vy, r, psi, af, ar, fx, fy, mz = self._forces(x, u)
        return {"speed_m_s": bk.sqrt(vx * vx + vy * vy), "longitudinal_velocity_m_s": vx,
                "lateral_velocity_m_s": vy, "yaw_rate_rad_s": r,
                "sideslip_angle_rad": bk.atan2(vy, vx),
                "lateral_acceleration_m_s2": fy / p.mass_kg,
                "longitudinal_acceleration_m_s2": fx / p.mass_kg,
                "steer_angle_rad": u[0], "slip_angle_front_rad": af, "slip_angle_rear_rad": ar}

    def straight_running(self, speed):
        x0 = np.array([speed, 0, 0, 0, 0, 0.0])
        return x0, self.control(0.0, 0.4 * speed * speed + 150.0)


def single_track(p, linear=False):
    return Model(p, "single_track")


def two_track(p):
    return Model(p, "two_track")


@dataclass
class SimulationResult:
    t: np.ndarray
    states: dict
    inputs: dict
    outputs: dict
    status: str
    message: str

    def to_columns(self):
        return {"time_s": self.t, **self.states, **{f"input_{k}": v for k, v in self.inputs.items()},
                **self.outputs}


def simulate(m, x0, t_end, controller, method="LSODA", rtol=1e-8, atol=1e-8, max_step=0.01, t_eval=None):
    from scipy.integrate import solve_ivp
    sol = solve_ivp(lambda t, x: m.rhs(x, controller(t, x)), (0, t_end), np.asarray(x0, float),
                    method=method, rtol=rtol, atol=atol, max_step=max_step, t_eval=t_eval)
    U = np.array([controller(t, x) for t, x in zip(sol.t, sol.y.T)]).T
    outs = m.outputs(sol.y, U)
    return SimulationResult(sol.t, dict(zip(m.state_names, sol.y)), dict(zip(m.input_names, U)),
                            {k: np.asarray(v) * np.ones_like(sol.t) for k, v in outs.items()},
                            "success" if sol.success else "failed", sol.message)


def linearize(m, x0, u0, states=None, inputs=None, outputs=None):
    import control
    states = list(states or m.state_names)
    inputs = list(inputs or m.input_names)
    outputs = list(outputs or [])
    si = [m.state_names.index(s) for s in states]
    ui = [m.input_names.index(s) for s in inputs]
    h = 1e-6
    x0 = np.asarray(x0, float); u0 = np.asarray(u0, float)
    def f(x, u):
        o = m.outputs(x, u)
        return m.rhs(x, u)[si], np.array([o[k] for k in outputs], float)
    A = np.zeros((len(si), len(si))); B = np.zeros((len(si), len(ui)))
    C = np.zeros((len(outputs), len(si))); D = np.zeros((len(outputs), len(ui)))
    for j, k in enumerate(si):
        e = np.zeros_like(x0); e[k] = h
        (fa, oa), (fb, ob) = f(x0 + e, u0), f(x0 - e, u0)
        A[:, j] = (fa - fb) / 2 / h; C[:, j] = (oa - ob) / 2 / h
    for j, k in enumerate(ui):
        e = np.zeros_like(u0); e[k] = h
        (fa, oa), (fb, ob) = f(x0, u0 + e), f(x0, u0 - e)
        B[:, j] = (fa - fb) / 2 / h; D[:, j] = (oa - ob) / 2 / h
    return control.ss(A, B, C, D, states=states, inputs=inputs, outputs=outputs)
