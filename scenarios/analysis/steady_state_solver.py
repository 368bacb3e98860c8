"""ISO 4138 branch tracing: steady-state curves by natural continuation over vehicle.steady_state.

Every point is a steady state of :mod:`vehicle.steady_state` (the one definition: unknowns z =
(dynamic states, road-wheel steer, longitudinal force command), the rhs zero, the path speed
held, and one closure: "radius", "steer" or "lateral_acceleration"); this module only traces a
branch of them. The limit is found by natural continuation: step the parameter, warm-start from
the last solution (secant predictor), halve the step on failure until it is below a tolerance;
the last converged point is the limit (a turning point of the branch or the end of existence of
steady states).

**Reachable start.** Newton from the slip-free guess converges at road radii and speeds, not
at a small radius at walking pace (the wheels' spin rows and the large steer make the cold
start's first step too long). A constant-radius branch therefore reaches its first point
(R, V0) by continuation from a point where the cold start converges, in speed and then in
curvature (:func:`vehicle.steady_state.reachable`). V0 = sqrt(a0 R) with a0 = max(start,
WALKING_PACE_M_S^2 / R): no branch starts below walking pace. A radius the car cannot drive
at V0 (beyond the steering's lock) is refused with the radius the continuation reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vehicle import steady_state as _steady
from vehicle.errors import VehicleError
from vehicle.steady_state import MODES, SteadyState, batched_newton  # noqa: F401 (re-exported)

from scenarios.errors import ScenarioError

STEER_REACH_RAD = 1.2     # a continuation point beyond this road-wheel steer is not accepted
WALKING_PACE_M_S = 1.0    # the lowest speed a constant-radius branch starts at


@dataclass
class SteadyStateCurve:
    """A branch of steady states, each column an array over the points, in the solve order."""
    columns: dict = field(default_factory=dict)
    states: list = field(default_factory=list)
    limit_reason: str = ""

    def __getitem__(self, key):
        return self.columns[key]

    def __len__(self):
        return len(self.states)


class SteadyStateSolver:
    """Steady states and ISO 4138 curves of model ``m`` (any vehicle model)."""

    def __init__(self, m, tolerance: float = 1e-9, max_iterations: int = 40):
        self.m = m
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.unknowns = _steady.unknowns(m)
        self.dynamic = [m.states.index(name) for name in m.dynamic_state_names]
        self.n = m.n_states

    @property
    def steer_limit_rad(self) -> float:
        """The largest steer a branch point may have: the steering's lock (max_steer_rad), at
        most STEER_REACH_RAD."""
        return min(STEER_REACH_RAD, self.m.params.max_steer_rad)

    @property
    def steer_position(self) -> int:
        """The position of the steer angle in z."""
        return self.unknowns.steer_angle_rad

    def newton(self, z0, parameter, mode):
        """z solving the steady state at parameter = (speed [m/s], value) from z0, or None."""
        speed, value = parameter
        return _steady.newton(self.m, z0, speed, mode, value, tolerance=self.tolerance,
                              max_iterations=self.max_iterations)

    def state_of(self, z) -> SteadyState:
        return _steady.state_of(self.m, z)

    def initial_guess(self, speed_m_s, steer_rad=0.0, yaw_rate_rad_s=0.0):
        """z of the vehicle rolling at the speed with the given steer and yaw rate."""
        return _steady.initial_guess(self.m, speed_m_s, steer_rad, yaw_rate_rad_s)

    def solve(self, speed_m_s, mode, value, guess=None) -> SteadyState:
        """One steady state; ScenarioError if the solver finds none."""
        if mode not in MODES:
            raise ScenarioError(f"steady-state mode {mode!r}; expected one of {MODES}")
        if guess is None:
            steer, yaw_rate = _steady.kinematic_guess(self.m, speed_m_s, mode, value)
            guess = self.initial_guess(speed_m_s, steer, yaw_rate)
        z = self.newton(guess, (speed_m_s, value), mode)
        if z is None:
            raise ScenarioError(f"no steady state at speed {speed_m_s:g} m/s with {mode} = "
                                f"{value:g}")
        return self.state_of(z)

    # -- continuation -------------------------------------------------------------------------
    def continuation(self, parameter_of, start, step, stop, min_step, z0, mode,
                     stop_when_decreasing=None):
        """Natural continuation in a scalar s from ``start`` towards ``stop``.

        parameter_of(s) -> (speed, value). Returns (list of (s, z), reason the branch ended)."""
        points = []
        s, z = start, z0
        first = self.newton(z, parameter_of(s), mode)
        if first is None:
            raise ScenarioError(f"no steady state at the start of the branch ({mode} "
                                f"{parameter_of(s)})")
        points.append((s, first))
        z = first
        while True:
            if s >= stop - 1e-12:
                return points, "end of the requested range"
            s_next = min(s + step, stop)
            guess = z
            if len(points) >= 2:  # secant predictor
                (s0, z_0), (s1, z_1) = points[-2], points[-1]
                guess = z_1 + (z_1 - z_0) * (s_next - s1) / (s1 - s0)
            z_next = self.newton(guess, parameter_of(s_next), mode)
            if z_next is None and guess is not z:
                z_next = self.newton(z, parameter_of(s_next), mode)
            at_lock = z_next is not None and not abs(z_next[self.steer_position]) <= \
                self.steer_limit_rad
            ok = z_next is not None and not at_lock
            if ok and stop_when_decreasing is not None:
                ok = stop_when_decreasing(z, z_next)
            if not ok:
                if step <= min_step:
                    return points, ("the steer reaches its lock (limit)" if at_lock else
                                    "no steady state beyond (limit)")
                step *= 0.5
                continue
            s, z = s_next, z_next
            points.append((s, z))

    def curve(self, points, reason) -> SteadyStateCurve:
        curve = SteadyStateCurve(limit_reason=reason)
        for _, z in points:
            curve.states.append(self.state_of(z))
        keys = list(curve.states[0].outputs)
        curve.columns = {k: np.array([s.outputs[k] for s in curve.states]) for k in keys}
        curve.columns["steer_angle_rad"] = np.array([s.steer_angle_rad for s in curve.states])
        curve.columns["longitudinal_force_n"] = np.array([s.longitudinal_force_n
                                                          for s in curve.states])
        return curve

    def constant_radius(self, radius_m, lateral_acceleration_step_m_s2=0.25,
                        maximum_m_s2=30.0, start_m_s2=0.05, min_step_m_s2=0.005):
        """ISO 4138 constant radius: speed rises; continuation in V^2/R up to the limit."""
        if radius_m <= 0:
            raise ScenarioError(f"radius {radius_m:g} m must be positive")

        def parameter_of(centripetal):
            return (math.sqrt(centripetal * radius_m), radius_m)

        start_m_s2 = max(start_m_s2, WALKING_PACE_M_S ** 2 / radius_m)
        speed0 = math.sqrt(start_m_s2 * radius_m)
        z0 = self.reachable_start(radius_m, speed0)
        points, reason = self.continuation(parameter_of, start_m_s2, lateral_acceleration_step_m_s2,
                                           maximum_m_s2, min_step_m_s2, z0, "radius")
        return self.curve(points, reason)

    def reachable_start(self, radius_m, speed_m_s):
        """z of the steady state on radius_m [m] at speed_m_s [m/s]: from the slip-free guess
        if Newton converges there, else by continuation from a reachable point
        (vehicle.steady_state.reachable); ScenarioError naming the radius it reached."""
        steer, yaw_rate = _steady.kinematic_guess(self.m, speed_m_s, "radius", radius_m)
        z = self.newton(self.initial_guess(speed_m_s, steer, yaw_rate), (speed_m_s, radius_m),
                        "radius")
        if z is not None:
            return z
        try:
            return _steady.reachable(self.m, speed_m_s, radius_m, tolerance=self.tolerance,
                                     max_iterations=self.max_iterations)
        except VehicleError as error:
            raise ScenarioError(str(error)) from None

    def constant_speed(self, speed_m_s, steer_step_rad=math.radians(0.25),
                       maximum_rad=math.radians(40.0), start_rad=math.radians(0.05),
                       min_step_rad=math.radians(0.002)):
        """ISO 4138 constant speed: steer rises; continuation in steer up to the peak of a_y."""
        if speed_m_s <= 0:
            raise ScenarioError(f"speed {speed_m_s:g} m/s must be positive")

        def parameter_of(steer):
            return (speed_m_s, steer)

        def increasing(z_old, z_new):
            return self._lateral(z_new) > self._lateral(z_old)

        z0 = self.initial_guess(speed_m_s, start_rad)
        points, reason = self.continuation(parameter_of, start_rad, steer_step_rad, maximum_rad,
                                           min_step_rad, z0, "steer", increasing)
        if reason.startswith("no steady"):
            reason = "lateral acceleration stops rising or no steady state beyond (limit)"
        return self.curve(points, reason)

    def _lateral(self, z):
        return self.state_of(z).outputs["lateral_acceleration_m_s2"]
