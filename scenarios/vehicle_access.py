"""The scenarios' one door to the vehicle package (issue 3's contract), so that a change of a
field name there is fixed in one place here. Imports vehicle lazily: `list` works without it."""

from __future__ import annotations

import math

import numpy as np

from scenarios.errors import ScenarioError

STANDARD_GRAVITY_M_S2 = 9.80665  # ISO 80000-3


def vehicle_module():
    try:
        import vehicle
    except ImportError as error:
        raise ScenarioError(f"the vehicle package is not available ({error})") from None
    needed = ("load", "single_track", "two_track", "simulate")
    missing = [n for n in needed if not hasattr(vehicle, n)]
    if missing:
        raise ScenarioError(f"the vehicle package lacks {', '.join(missing)} (issue 3 not "
                            f"finished); vehicle scenarios cannot run yet")
    return vehicle


def tyre_object(value):
    """A tyre from a shipped name, a file path or a tyre.Tyre; ``NAME@factor=value,...`` is a
    hypothetical variant (tyre.Tyre.variant), e.g. ``bakker1987@cornering_stiffness=1.15``."""
    import tyre
    if value is None or isinstance(value, tyre.Tyre):
        return value
    text = str(value)
    base, sep, spec = text.partition("@")
    loaded = tyre.load(base)
    if not sep:
        return loaded
    factors = {}
    for item in spec.split(","):
        key, eq, number = item.partition("=")
        try:
            factors[key.strip()] = float(number)
            if not eq or not math.isfinite(factors[key.strip()]) or factors[key.strip()] <= 0:
                raise ValueError
        except ValueError:
            raise ScenarioError(f"tyre variant {text!r}: {item!r} is not factor=value with a "
                                f"positive number (e.g. {base}@cornering_stiffness=1.15)") from None
    if not hasattr(loaded, "variant"):
        raise ScenarioError(f"tyre {base!r} has no variant(); cannot build {text!r}")
    return loaded.variant(name=text, **factors)


_tyre_object = tyre_object


def _first_attribute(obj, names, what):
    for name in names:
        value = obj
        try:
            for part in name.split("."):
                value = getattr(value, part)
        except AttributeError:
            continue
        return value
    raise ScenarioError(f"vehicle parameters have no {what} (looked for {', '.join(names)})")


def axle_tyres(p):
    """(front, rear) tyre objects of vehicle parameters p."""
    front = _first_attribute(p, ("front_tyre", "tyre_front", "tyres.front", "front.tyre"),
                             "front tyre")
    rear = _first_attribute(p, ("rear_tyre", "tyre_rear", "tyres.rear", "rear.tyre"),
                            "rear tyre")
    return _tyre_object(front), _tyre_object(rear)


def combine(tyre_object, combination: str):
    """The tyre with the chosen combined-slip law ("mf87" = the paper's, unchanged)."""
    if combination == "mf87":
        return tyre_object
    if not hasattr(tyre_object, "with_combination"):
        raise ScenarioError(f"combined_slip = {combination!r}: tyre {tyre_object.name!r} has no "
                            f"with_combination() yet (issue 2); use combined_slip=mf87")
    return tyre_object.with_combination(combination)


def build_parameters(setup, combination: str = "mf87"):
    vehicle = vehicle_module()
    chosen = setup.vehicle or "midsize_sedan"
    p = chosen if not isinstance(chosen, (str, bytes)) and hasattr(chosen, "with_tyres") \
        else vehicle.load(chosen)
    front, rear = setup.axle_tyres()
    front, rear = _tyre_object(front), _tyre_object(rear)
    if front is not None or rear is not None:
        p = p.with_tyres(front=front, rear=rear)
    if combination != "mf87":
        f, r = axle_tyres(p)
        p = p.with_tyres(front=combine(f, combination), rear=combine(r, combination))
    return p


def build_model(p, kind: str = "two_track"):
    vehicle = vehicle_module()
    if kind == "single_track":
        return vehicle.single_track(p)
    if kind == "two_track":
        return vehicle.two_track(p)
    raise ScenarioError(f"model = {kind!r} is invalid; expected single_track|two_track")


def mass_kg(p) -> float:
    return float(_first_attribute(p, ("mass_kg", "total_mass_kg"), "mass"))


def wheelbase_m(p) -> float:
    return float(_first_attribute(p, ("wheelbase_m",), "wheelbase"))


def cg_to_front_axle_m(p) -> float:
    try:
        return float(_first_attribute(p, ("cg_to_front_axle_m", "a_m", "front_axle_to_cg_m",
                                          "cg_front_distance_m"), "CG position"))
    except ScenarioError:
        rear_share = float(_first_attribute(p, ("front_axle_load_fraction",
                                                "weight_distribution_front"), "CG position"))
        return (1.0 - rear_share) * wheelbase_m(p)


def cg_to_rear_axle_m(p) -> float:
    return wheelbase_m(p) - cg_to_front_axle_m(p)


def track_m(p) -> float:
    try:
        front = float(_first_attribute(p, ("track_front_m", "front_track_m"), "track"))
        rear = float(_first_attribute(p, ("track_rear_m", "rear_track_m"), "track"))
        return max(front, rear)
    except ScenarioError:
        return float(_first_attribute(p, ("track_m",), "track"))


def vehicle_width_m(p) -> float:
    """Overall width: the vehicle's own if it has one, else the widest track + 0.25 m (a tyre
    width and the body beyond it; a documented estimate)."""
    try:
        return float(_first_attribute(p, ("width_m", "overall_width_m", "body_width_m"), "width"))
    except ScenarioError:
        return track_m(p) + 0.25


def vehicle_length_m(p) -> float:
    """Overall length: the vehicle's own, else wheelbase + 1.9 m of overhangs (estimate)."""
    try:
        return float(_first_attribute(p, ("length_m", "overall_length_m"), "length"))
    except ScenarioError:
        return wheelbase_m(p) + 1.9


def state_index(m, candidates) -> int:
    for name in candidates:
        if name in m.state_names:
            return m.state_names.index(name)
    raise ScenarioError(f"model {m.name} has none of the states {candidates}")


def dynamic_indices(m) -> list[int]:
    return [m.state_names.index(n) for n in m.dynamic_state_names]


def speed_input_force(m, x0, u0) -> float:
    """The longitudinal force command held by u0 (inverse of m.control at the same steer)."""
    lo = np.asarray(m.control(0.0, 0.0), dtype=float)
    hi = np.asarray(m.control(0.0, 1000.0), dtype=float)
    direction = hi - lo
    norm = float(direction @ direction)
    if norm == 0.0:
        raise ScenarioError("m.control does not depend on the longitudinal force")
    return float((np.asarray(u0, dtype=float) - lo) @ direction / norm * 1000.0)


def output(m, x, u, name):
    values = m.outputs(x, u)
    if name not in values:
        raise ScenarioError(f"model {m.name} has no output {name!r}")
    return values[name]


def check_simulation(result, what: str):
    if getattr(result, "status", "success") != "success":
        raise ScenarioError(f"{what}: integration failed ({result.message})".replace("\n", " "))
    return result


LONGITUDINAL_VELOCITY_STATES = ("vx_m_s", "longitudinal_velocity_m_s", "vx")


def gravity_m_s2(p) -> float:
    """The vehicle's own gravity if it states one, else standard gravity."""
    return float(getattr(p, "gravity_m_s2", STANDARD_GRAVITY_M_S2))


class SpeedController:
    """Steer from a function of time (and state), longitudinal force holding a target speed:
    F = F_ff + m (V - v_x) / time_constant. A proportional law: with time_constant = 0.1 s a
    1 kN change in resistance leaves about 0.07 m/s of speed error on a 1.5 t car."""

    def __init__(self, m, speed_m_s, feedforward_n, steer_of, time_constant_s=0.1):
        """feedforward_n: a force [N] or a function of time giving one; steer_of(t, x) [rad]."""
        self.m = m
        self.speed = speed_m_s
        self.feedforward = feedforward_n if callable(feedforward_n) else (lambda t: feedforward_n)
        self.steer_of = steer_of
        self.gain = mass_kg(m.params) / time_constant_s
        self.vx = state_index(m, LONGITUDINAL_VELOCITY_STATES)

    def force(self, t, x):
        return self.feedforward(t) + self.gain * (self.speed - x[self.vx])

    def __call__(self, t, x):
        return np.asarray(self.m.control(self.steer_of(t, x), self.force(t, x)), dtype=float)


def simulate(m, x0, t_end, controller, what, max_step=0.01, **options):
    vehicle = vehicle_module()
    result = vehicle.simulate(m, np.asarray(x0, dtype=float), t_end, controller,
                              max_step=max_step, **options)
    return check_simulation(result, what)
