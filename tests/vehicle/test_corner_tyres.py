"""Issue 14: the vehicle mounts each corner's tyre on its side (a .tir tyre's TYRESIDE), and warns
when its wheel radius and the tyre file's rolling radius differ by more than 5 %."""

import warnings

import pytest

import tyre
import vehicle
from vehicle.parameters import WheelRadiusWarning

RIGHT = "MagicFormula61_Parameters"     # TYRESIDE = 'RIGHT', conicity and ply steer
LEFT = "PacejkaBook_Defaults"           # TYRESIDE = 'Left', effective rolling radius ~0.307 m


def _quiet(p, **tyres):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WheelRadiusWarning)
        return p.with_tyres(**tyres)


def test_tyres_without_a_side_are_the_same_object_at_every_corner(sedan):
    fl, fr, rl, rr = sedan.corner_tyres
    assert fl is fr is sedan.tyre_front and rl is rr is sedan.tyre_rear


def test_a_tir_tyre_is_mirrored_on_the_side_it_was_not_measured_on(sedan):
    p = _quiet(sedan, front=RIGHT, rear=LEFT)
    fl, fr, rl, rr = p.corner_tyres
    assert (fl.side, fr.side, rl.side, rr.side) == ("left", "right", "left", "right")
    assert fl.mirrored and not fr.mirrored and not rl.mirrored and rr.mirrored
    assert fr is p.tyre_front and rl is p.tyre_rear
    assert p.corner_tyres[0] is fl                      # cached: the models group by identity


def test_mirrored_corners_cancel_conicity_in_straight_running(sedan):
    # zero slip, the static camber mirrored (+gamma on the left tyre, -gamma on the right):
    # mounted as MF-Tyre mounts them the two side forces cancel; both as measured they add up
    p = _quiet(sedan, front=RIGHT, rear=RIGHT)
    fz, gamma = p.static_wheel_loads_n[0], p.static_camber_front_rad
    assert gamma != 0.0
    fl, fr, _, _ = p.corner_tyres
    fy_left = float(fl.forces(0.0, 0.0, fz, gamma)[1])
    fy_right = float(fr.forces(0.0, 0.0, fz, -gamma)[1])
    assert fy_left + fy_right == pytest.approx(0.0, abs=1e-9)
    as_measured = float(p.tyre_front.forces(0.0, 0.0, fz, gamma)[1]) + fy_right
    assert abs(as_measured) > 50.0


def _warnings(function):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        function()
    return [w for w in caught if issubclass(w.category, WheelRadiusWarning)]


def test_a_wheel_radius_5_percent_off_the_tir_rolling_radius_warns_with_both_values(sedan):
    assert sedan.wheel_radius_m == 0.31
    caught = _warnings(lambda: sedan.with_tyres(front=RIGHT))
    assert len(caught) == 1
    message = str(caught[0].message)
    radius = tyre.load(RIGHT).effective_rolling_radius(sedan.static_wheel_loads_n[0])
    assert 0.38 < radius < 0.3943                          # below UNLOADED_RADIUS 0.3943 m
    assert "wheel_radius_m = 0.31 m" in message and f"{radius:.4g} m" in message
    assert "UNLOADED_RADIUS 0.3943 m" in message and "tyre_front" in message
    assert f"{RIGHT}.tir" in message and "\n" not in message
    assert f"{100 * (radius - 0.31) / radius:.1f} %" in message
    # the paper's tyre gives no radius, the book's tyre is within 5 % of 0.31 m: no warning
    assert _warnings(lambda: sedan.with_tyres(front="bakker1987")) == []
    assert _warnings(lambda: sedan.with_tyres(front=LEFT, rear=LEFT)) == []


def test_the_5_percent_bound(sedan):
    p = _quiet(sedan, front=RIGHT, rear=RIGHT)
    radii = [tyre.load(RIGHT).effective_rolling_radius(load) for load in p.static_wheel_loads_n]
    inside = 0.5 * (min(radii) + max(radii))               # within 5 % of both axles' radii
    assert _warnings(lambda: p.replace(wheel_radius_m=inside)) == []
    caught = _warnings(lambda: p.replace(wheel_radius_m=1.06 * max(radii)))
    assert {"tyre_front" in str(w.message) for w in caught} == {True, False}   # both axles
    assert len(_warnings(lambda: p.replace(wheel_radius_m=0.94 * min(radii)))) == 2


def test_a_vehicle_file_names_itself_in_the_warning(tmp_path):
    text = (vehicle.parameters.DATA / "midsize_sedan.toml").read_text()
    path = tmp_path / "my_car.toml"
    path.write_text(text.replace('tyre_front = "bakker1987"', f'tyre_front = "{RIGHT}"', 1))
    caught = _warnings(lambda: vehicle.load(path))
    assert len(caught) == 1 and str(caught[0].message).startswith(f"{path}: wheel_radius_m")


@pytest.mark.parametrize("build", [vehicle.single_track, vehicle.two_track])
def test_straight_running_on_a_one_sided_tir_tyre_needs_no_steer(sedan, build):
    # mounted as MF-Tyre mounts it (mirrored on the left), the ply steer and conicity of the
    # 'RIGHT' file cancel between the wheels of an axle: zero steer runs straight
    p = _quiet(sedan, front=RIGHT, rear=RIGHT)
    m = build(p)
    x0, u0 = m.straight_running(25.0)
    dx = m.rhs(x0, u0)
    lateral = [abs(dx[m.state_index(n)]) for n in ("vy_m_s", "yaw_rate_rad_s")]
    assert max(lateral) < 1e-9
    # the same coefficients without a side (no TYRESIDE: as measured on both sides) pull
    from tyre.mf6_tyre import MF6Tyre
    sideless = MF6Tyre(p.tyre_front.coefficients)
    assert sideless.side is None
    q = _quiet(p, front=sideless, rear=sideless)
    one_sided = build(q)
    x1, u1 = one_sided.straight_running(25.0)
    dx1 = one_sided.rhs(x1, u1)
    assert max(abs(dx1[one_sided.state_index(n)]) for n in ("vy_m_s", "yaw_rate_rad_s")) > 1e-3
