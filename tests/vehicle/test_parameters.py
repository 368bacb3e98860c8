"""Vehicle files: shipped data, validation at load, copies."""

import math
from pathlib import Path

import numpy as np
import pytest

import tyre
import vehicle
from vehicle import parameters

DATA = Path(parameters.__file__).parent / "data"


def test_shipped_vehicles_are_two_of_different_character():
    names = vehicle.shipped()
    assert "midsize_sedan" in names and len(names) >= 2
    sedan, suv = vehicle.load("midsize_sedan"), vehicle.load("suv")
    assert suv.cg_height_m > 1.2 * sedan.cg_height_m and suv.mass_kg > 1.3 * sedan.mass_kg


def test_sedan_static_wheel_loads_suit_the_paper_tyre():
    p = vehicle.load("midsize_sedan")
    front, rear = p.static_wheel_loads_n
    assert 2000.0 <= rear < front <= 8000.0          # the 2-8 kN measured by Bakker et al.
    assert math.isclose(2 * (front + rear), p.mass_kg * p.gravity_m_s2)


@pytest.mark.parametrize("name", ["midsize_sedan", "suv"])
def test_every_key_has_a_source_and_plausible_dynamic_loads_stay_in_range(name):
    p = vehicle.load(name)
    keys = {k for k, _ in p.sources}
    for field in parameters._NUMBER_FIELDS + ["drive_layout", "tyre_front", "tyre_rear"]:
        assert field in keys, f"{name}: no source for {field}"
    # 1 g braking, and 0.7 g braking with 0.7 g cornering: the outer front wheel's load
    m = vehicle.two_track(p)
    g = p.gravity_m_s2
    for ax, ay in ((-g, 0.0), (-0.7 * g, 0.7 * g), (0.0, 0.9 * g)):
        loads = [m.static_loads_n[i] + m.transfer_x[i] * ax + m.transfer_y[i] * ay
                 for i in range(4)]
        assert max(loads) <= p.tyre_front.load_range_n[1]
        assert math.isclose(sum(loads), p.mass_kg * g)


def _write(tmp_path, replace=None, extra=""):
    text = (DATA / "midsize_sedan.toml").read_text()
    for old, new in (replace or {}).items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "car.toml"
    path.write_text(text + extra)
    return path


@pytest.mark.parametrize("old, new, words", [
    ("mass_kg = 1450.0", "mass_kg = -1450.0", ["mass_kg", "-1450.0", "kg"]),
    ("yaw_inertia_kg_m2 = 2300.0", "yaw_inertia_kg_m2 = -5.0", ["yaw_inertia_kg_m2", "kg m^2"]),
    ("cg_to_front_axle_m = 1.10", "cg_to_front_axle_m = 3.10",
     ["cg_to_front_axle_m", "3.1", "between the axles", "2.7"]),
    ("mass_kg = 1450.0", "mass_kg = 5000.0", ["static front wheel load", "bakker1987", "N"]),
    ("drive_layout = \"front\"", "drive_layout = \"middle\"", ["drive_layout", "middle"]),
    ("wheel_radius_m = 0.31", "wheel_radius_m = \"big\"", ["wheel_radius_m", "big"]),
    ("tyre_rear = \"bakker1987\"", "tyre_rear = \"no_such_tyre\"", ["tyre_rear", "no_such_tyre"]),
])
def test_bad_values_are_rejected_naming_file_key_value_and_unit(tmp_path, old, new, words):
    path = _write(tmp_path, {old: new})
    with pytest.raises(vehicle.VehicleError) as info:
        vehicle.load(path)
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message, message


def test_unknown_and_missing_keys_are_rejected(tmp_path):
    path = _write(tmp_path, {"mass_kg = 1450.0": "mass_kg = 1450.0\nmas_kg = 1450.0"})
    with pytest.raises(vehicle.VehicleError, match="unknown key 'mas_kg'"):
        vehicle.load(path)
    path = _write(tmp_path, {"mass_kg = 1450.0\n": ""})
    with pytest.raises(vehicle.VehicleError, match="missing key 'mass_kg'"):
        vehicle.load(path)
    with pytest.raises(vehicle.VehicleError, match="no such vehicle file"):
        vehicle.load(tmp_path / "absent.toml")
    with pytest.raises(vehicle.VehicleError, match="neither a shipped vehicle"):
        vehicle.load("no_such_car")


def test_replace_validates_and_with_tyres_takes_names_paths_and_objects(sedan):
    assert sedan.replace(mass_kg=1500.0).mass_kg == 1500.0
    with pytest.raises(vehicle.VehicleError, match="mass_kg"):
        sedan.replace(mass_kg=-1.0)
    with pytest.raises(vehicle.VehicleError, match="unknown parameter"):
        sedan.replace(mass=1.0)
    t = tyre.load("bakker1987")
    stiffer = t.replace(side_force=t.coefficients.side_force.__class__(
        **{**t.coefficients.side_force.__dict__, "a3": 1.2 * t.coefficients.side_force.a3}))
    p = sedan.with_tyres(rear=stiffer)
    assert p.tyre_rear is stiffer and p.tyre_front is sedan.tyre_front
    path = Path(tyre.__file__).parent / "data" / "bakker1987.toml"
    assert sedan.with_tyres(front=str(path)).tyre_front.name == "bakker1987"
    assert sedan.with_tyres(front="bakker1987").tyre_front.name == "bakker1987"
    with pytest.raises(vehicle.VehicleError):
        sedan.with_tyres(front=42)
    with pytest.raises(Exception):
        sedan.mass_kg = 3.0        # frozen


# ------------------------------------------------------------------ chassis and steering

@pytest.mark.parametrize("name", ["midsize_sedan", "suv"])
def test_every_chassis_and_steering_value_has_a_source(name):
    p = vehicle.load(name)
    keys = {k for k, _ in p.sources}
    for path in parameters.quantity_names():
        if path.startswith(("chassis.", "steering.")):
            assert path in keys, f"{name}: no source for {path}"
    assert not p.is_rigid and p.rigid().is_rigid
    assert p.roll_stiffness_front_fraction == p.chassis.roll_stiffness_front_fraction == 0.6


def test_a_file_without_chassis_tables_is_rigid_and_the_old_roll_key_is_accepted(tmp_path):
    text = (DATA / "midsize_sedan.toml").read_text()
    head, sources = text.split("\n[sources]\n")
    head = head[:head.index("\n# Chassis between the tyres")] + "\n"
    lines = [line for line in sources.splitlines() if not line.startswith(('"chassis.',
                                                                           '"steering.'))]
    path = tmp_path / "old.toml"
    path.write_text(head + "roll_stiffness_front_fraction = 0.55\n[sources]\n"
                    + "\n".join(lines) + "\n")
    p = vehicle.load(path)
    assert p.is_rigid and p.roll_stiffness_front_fraction == 0.55
    assert p.steering.ratio == 1.0 and "rigid" in p.source_of("chassis")
    # with a [chassis] table the old key is an error naming the new place
    path.write_text(text.replace("[chassis]\n", "[chassis]\n", 1).replace(
        "mass_kg = 1450.0", "mass_kg = 1450.0\nroll_stiffness_front_fraction = 0.55"))
    with pytest.raises(vehicle.VehicleError, match=r"chassis\.roll_stiffness_front_fraction"):
        vehicle.load(path)


@pytest.mark.parametrize("old, new, words", [
    ("roll_steer_deg_per_deg = 0.10", "roll_steer_deg_per_deg = 3.0",
     ["chassis.front", "roll_steer_deg_per_deg", "3.0", "deg/deg"]),
    ("roll_stiffness_n_m_per_rad = 93640.0", "roll_stiffness_n_m_per_rad = 5000.0",
     ["roll_stiffness_n_m_per_rad", "5000", "N m/rad"]),
    ("ratio = 15.0", "ratio = 0.5", ["steering", "ratio", "0.5"]),
    ("static_toe_rad = 0.00087", "static_toe = 0.00087", ["unknown key", "static_toe"]),
])
def test_bad_chassis_values_name_the_table_key_and_range(tmp_path, old, new, words):
    path = _write(tmp_path, {old: new})
    with pytest.raises(vehicle.VehicleError) as info:
        vehicle.load(path)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_chassis_coefficients_are_replaced_by_their_paths(sedan):
    p = sedan.replace(**{"chassis.front.roll_steer_deg_per_deg": 0.2, "steering.ratio": 16.0,
                         "chassis.roll_stiffness_n_m_per_rad": 1.2e5,
                         "roll_stiffness_front_fraction": 0.5})
    assert p.chassis.front.roll_steer_deg_per_deg == 0.2
    assert p.chassis.rear == sedan.chassis.rear and p.steering.ratio == 16.0
    assert p.chassis.roll_stiffness_n_m_per_rad == 1.2e5 and p.roll_stiffness_front_fraction == 0.5
    with pytest.raises(vehicle.VehicleError, match="unknown parameter 'chassis.front.toe'"):
        sedan.replace(**{"chassis.front.toe": 0.0})
    with pytest.raises(vehicle.VehicleError, match="roll_stiffness_n_m_per_rad"):
        sedan.replace(**{"chassis.roll_stiffness_n_m_per_rad": 100.0})   # below m g h'
    assert set(parameters.quantity_names()) >= {"mass_kg", "chassis.rear.static_toe_rad",
                                                "steering.stiffness_n_m_per_rad"}
