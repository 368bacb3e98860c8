"""Planar vehicle models on the 1987 Magic Formula tyre: single-track and two-track.

    import vehicle
    p = vehicle.load("midsize_sedan")          # shipped name or TOML path -> VehicleParameters
    m = vehicle.two_track(p)                   # or vehicle.single_track(p, linear=False)
    x0, u0 = m.straight_running(25.0)               # an equilibrium; u0 holds the speed
    force = m.longitudinal_command(u0)              # N
    result = vehicle.simulate(m, x0, 5.0, lambda t, x: m.control(0.02 * (t > 1), force))
    result.states["yaw_rate_rad_s"], result.outputs["wheel_load_fl_n"], result.to_columns()

See notes/contract.md for the interface; vehicle.model for the low-speed treatment and the
load-transfer solve; vehicle.simulate for the integrators.
"""

from vehicle.errors import VehicleError
from vehicle.parameters import VehicleParameters, load, shipped
from vehicle.single_track import SingleTrack, single_track
from vehicle.two_track import TwoTrack, two_track
from vehicle.simulate import (BatchResult, SimulationResult, simulate, simulate_batch,
                              simulate_casadi)
from vehicle.linearize import linearize

__all__ = ["VehicleError", "VehicleParameters", "load", "shipped", "single_track",
           "two_track", "SingleTrack", "TwoTrack", "simulate", "simulate_batch",
           "simulate_casadi", "SimulationResult", "BatchResult", "linearize"]
