"""SimulationResult.plot / BatchResult.plot (vehicle.plots): the lines carry the data, the labels
the units, ax= is honoured, bad names are refused in one line."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import vehicle  # noqa: E402
from vehicle import plots  # noqa: E402
from tests.vehicle.test_frames import runs  # noqa: E402,F401  (the same three runs)

DEG = 180.0 / math.pi


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_units_from_the_name_suffix():
    assert plots.display_unit("yaw_rate_rad_s") == ("yaw rate", "deg/s", DEG)
    assert plots.display_unit("yaw_rate_rad_s", degrees=False) == ("yaw rate", "rad/s", 1.0)
    assert plots.label("lateral_acceleration_m_s2") == "lateral acceleration [m/s²]"
    assert plots.label("speed_m_s") == "speed [m/s]"
    assert plots.label("sideslip_angle_rad") == "sideslip angle [deg]"
    assert plots.label("aligning_torque_fl_n_m") == "aligning torque fl [N m]"
    assert plots.label("wheel_load_fl_n") == "wheel load fl [N]"
    assert plots.label("slip_ratio_fl") == "slip ratio fl [-]"


def test_default_plot_one_axes_per_family_with_the_converted_data(runs):
    one, _, _ = runs
    axes = one.plot()
    assert len(axes) == 4 and len({a.figure for a in axes}) == 1
    expected = {"yaw_rate_rad_s": ("yaw rate [deg/s]", DEG),
                "lateral_acceleration_m_s2": ("lateral acceleration [m/s²]", 1.0),
                "sideslip_angle_rad": ("sideslip angle [deg]", DEG),
                "speed_m_s": ("speed [m/s]", 1.0)}
    for ax, (name, (text, factor)) in zip(axes, expected.items()):
        assert len(ax.lines) == 1
        np.testing.assert_array_equal(ax.lines[0].get_xdata(), one.t)
        np.testing.assert_allclose(ax.lines[0].get_ydata(), one.outputs[name] * factor,
                                   rtol=0, atol=0)
        assert ax.get_ylabel() == text and ax.lines[0].get_label() == text
        assert ax.get_legend() is not None
    assert axes[-1].get_xlabel() == "time [s]"
    assert "m/s^2" not in " ".join(a.get_ylabel() for a in axes)


def test_ax_is_honoured_and_no_figure_is_created(runs):
    one, _, _ = runs
    fig, ax = plt.subplots()
    before = plt.get_fignums()
    axes = one.plot(ax=ax, names=["yaw_rate_rad_s", "steer_angle_rad", "vx_m_s"], color="k")
    assert plt.get_fignums() == before and list(axes) == [ax]
    assert len(ax.lines) == 3 and all(line.get_color() == "k" for line in ax.lines)
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), one.states["yaw_rate_rad_s"] * DEG)
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), one.inputs["steer_angle_rad"] * DEG)
    np.testing.assert_array_equal(ax.lines[2].get_ydata(), one.states["vx_m_s"])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "yaw rate [deg/s]", "steer angle [deg]", "vx [m/s]"]


def test_same_family_shares_an_axes_and_radians_on_request(runs):
    one, _, _ = runs
    names = ["slip_angle_front_rad", "slip_angle_rear_rad", "yaw_rate_rad_s"]
    axes = one.plot(names=names, degrees=False, label="sedan")
    assert len(axes) == 2 and len(axes[0].lines) == 2
    assert axes[0].get_ylabel() == "[rad]" and axes[1].get_ylabel() == "yaw rate [rad/s]"
    np.testing.assert_array_equal(axes[0].lines[1].get_ydata(), one.outputs["slip_angle_rear_rad"])
    assert axes[0].lines[0].get_label() == "sedan: slip angle front [rad]"


def test_unknown_name_is_refused_in_one_line(runs):
    one, batch, _ = runs
    for result in (one, batch):
        with pytest.raises(vehicle.VehicleError, match="no quantity 'yaw_rate'") as error:
            result.plot(names=["yaw_rate"])
        message = str(error.value)
        assert "\n" not in message and "yaw_rate_rad_s" in message
    assert plt.get_fignums() == []     # refused before a figure was made


def test_batch_one_line_per_case_with_case_labels(runs):
    _, batch, steer = runs
    fig, ax = plt.subplots()
    before = plt.get_fignums()
    axes = batch.plot(ax=ax, names=["yaw_rate_rad_s"], cases={"steer_rad": steer})
    assert plt.get_fignums() == before and list(axes) == [ax]
    assert len(ax.lines) == 3
    for i, line in enumerate(ax.lines):
        np.testing.assert_array_equal(line.get_ydata(), batch.states["yaw_rate_rad_s"][:, i] * DEG)
        assert line.get_label() == f"steer_rad={steer[i]:g}"
    assert ax.get_ylabel() == "yaw rate [deg/s]"
    axes = batch.plot(cases=["small", "medium", "large"])
    assert len(axes) == 4 and all(len(a.lines) == 3 for a in axes)
    np.testing.assert_array_equal(axes[1].lines[2].get_ydata(),
                                  batch.outputs["lateral_acceleration_m_s2"][:, 2])
    assert axes[1].get_ylabel() == "lateral acceleration [m/s²]"
    assert [line.get_color() for line in axes[0].lines] == [line.get_color()
                                                           for line in axes[3].lines]
    with pytest.raises(vehicle.VehicleError, match="one label per case"):
        batch.plot(cases=["a"])


def test_batch_caps_the_lines_with_a_note(runs):
    _, batch, _ = runs
    axes = batch.plot(names=["yaw_rate_rad_s"], max_cases=2)
    ax = axes[0]
    assert len(ax.lines) == 2
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), batch.states["yaw_rate_rad_s"][:, 2] * DEG)
    assert any(t.get_text() == "2 of 3 cases shown" for t in ax.texts)


def test_scenario_result_plot():
    from scenarios.registry import ScenarioError, ScenarioResult
    fig = plt.figure()
    result = ScenarioResult({}, {}, fig)
    assert result.plot() is fig
    _, ax = plt.subplots()
    with pytest.raises(ScenarioError, match="cannot redraw"):
        result.plot(ax=ax)
    drawn = ScenarioResult({}, {}, fig, draw=lambda a: a.plot([0, 1], [2, 3]))
    assert drawn.plot(ax=ax)[0] is ax.lines[0]
    with pytest.raises(ScenarioError, match="no figure"):
        ScenarioResult({}, {}).plot()


def test_the_plotting_module_is_imported_only_when_plotting():
    """vehicle.plots (and through it matplotlib) is loaded by .plot(), not by ``import vehicle``
    (python-control, which vehicle.linearize uses, imports matplotlib itself today)."""
    import subprocess
    import sys
    code = "import sys, vehicle; print('vehicle.plots' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_step_steer_redraws_into_ax_and_labels_carry_m_s2():
    from scenarios import registry
    _, result = registry.run("step_steer", settings={"duration_s": 3.0})
    assert result.plot() is result.figure
    texts = [result.figure._suptitle.get_text()] + [
        a.get_xlabel() + a.get_ylabel() for a in result.figure.axes]
    assert "m/s²" in " ".join(texts) and "m/s^2" not in " ".join(texts)
    fig, ax = plt.subplots()
    before = plt.get_fignums()
    axes = result.plot(ax=ax)
    assert plt.get_fignums() == before and list(axes) == [ax] and len(ax.lines) == 4
    np.testing.assert_array_equal(ax.lines[0].get_ydata(),
                                  result.columns["yaw_rate_rad_s"] * DEG)
