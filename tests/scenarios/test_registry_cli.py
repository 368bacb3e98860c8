"""The registry's typed parameters, atomic output and the CLI end to end (subprocess)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import scenarios
from scenarios import registry
from scenarios.errors import ScenarioError

ROOT = Path(__file__).resolve().parents[2]
GALLERY = ["steady_state_cornering", "step_steer", "braking_in_turn", "sine_with_dwell",
           "frequency_response", "double_lane_change", "tyre_pure_slip", "tyre_slope_and_trail",
           "tyre_basic_curves", "tyre_combined_slip"]


def cli(*args, timeout=240):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "scenarios", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_every_gallery_scenario_is_registered():
    assert set(GALLERY) <= set(registry.names())
    for name in GALLERY:
        entry = registry.get(name)
        assert entry.description and "\n" not in entry.description


def test_parameters_parse_and_reject_with_key_value_unit_and_range():
    entry = registry.get("step_steer")
    p = entry.resolve({"speed": "25", "model": "single_track"})
    assert p.speed_m_s == 25.0 and p.model == "single_track"
    with pytest.raises(ScenarioError, match=r"speed_m_s = '-5' m/s .*\[1, 90\] m/s"):
        entry.resolve({"speed": "-5"})
    with pytest.raises(ScenarioError, match=r"speed_m_s = 'fast'"):
        entry.resolve({"speed_m_s": "fast"})
    with pytest.raises(ScenarioError, match=r"model = 'three_track'.*single_track\|two_track"):
        entry.resolve({"model": "three_track"})
    with pytest.raises(ScenarioError, match=r"unknown parameter 'sped'"):
        entry.resolve({"sped": "20"})
    family = registry.get("braking_in_turn").resolve({"decelerations": "2, 4.5"})
    assert family.decelerations_m_s2 == (2.0, 4.5)
    with pytest.raises(ScenarioError, match="decelerations_m_s2"):
        registry.get("braking_in_turn").resolve({"decelerations": "2,-1"})


def test_outputs_are_written_whole_or_not_at_all(tmp_path):
    from matplotlib.figure import Figure

    class Broken(Figure):
        def savefig(self, *args, **kwargs):
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        registry.write_outputs(tmp_path, "x", {"metrics": {}}, {"a": [1.0, 2.0]}, Broken())
    assert list(tmp_path.iterdir()) == []


def in_process(capsys, *args):
    """The CLI's main() in this process (no interpreter start-up): (status, stdout, stderr)."""
    from scenarios.__main__ import main
    status = main(list(args))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_cli_list_and_a_bad_value_in_a_subprocess():
    listing = cli("list")
    assert listing.returncode == 0
    for name in GALLERY:
        assert name in listing.stdout
    result = cli("run", "step_steer", "--set", "speed=-5")
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "speed_m_s = '-5' m/s" in lines[0] and "[1, 90]" in lines[0]


def test_cli_errors_are_one_line(capsys, tmp_path):
    for args, expected in ((("run", "step_steer", "--set", "speed=-5"), "speed_m_s"),
                           (("run", "step_steer", "--set", "bogus=1"), "unknown parameter"),
                           (("run", "no_such_scenario"), "unknown scenario"),
                           (("run", "step_steer", "--vehicle", "no_such_car"), "no_such_car"),
                           (("run", "step_steer", "--tyre", "no_such_tyre.toml"),
                            "no_such_tyre")):
        status, _, err = in_process(capsys, *args, "--out", str(tmp_path))
        assert status != 0, args
        lines = err.strip().splitlines()
        assert len(lines) == 1 and expected in lines[0], (args, err)


def test_cli_runtime_input_errors(capsys, tmp_path):
    status, _, err = in_process(capsys, "run", "steady_state_cornering", "--out", str(tmp_path),
                                "--set", "radius=2", "--set", "model=single_track", "--set",
                                "ramp_check=false")
    assert status != 0
    assert "smallest turning radius" in err and len(err.strip().splitlines()) == 1
    status, _, err = in_process(capsys, "run", "step_steer", "--out", str(tmp_path), "--set",
                                "lateral_acceleration=14", "--set", "model=single_track")
    assert status != 0 and "not reachable" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []          # nothing half-written


def test_cli_run_end_to_end(tmp_path):
    result = cli("run", "step_steer", "--out", str(tmp_path), "--set", "model=single_track",
                 "--set", "duration=2.5", "--set", "sample_time=0.01", "--rear-tyre",
                 "bakker1987")
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["step_steer.csv", "step_steer.json", "step_steer.png"]
    document = json.loads((tmp_path / "step_steer.json").read_text())
    assert document["scenario"] == "step_steer"
    assert document["package_version"]
    assert document["inputs"]["parameters"]["model"] == "single_track"
    assert document["inputs"]["rear_tyre"] == "bakker1987"
    metrics = document["metrics"]
    for key in ("yaw_rate_response_time_s", "yaw_rate_peak_response_time_s",
                "yaw_rate_overshoot_ratio", "yaw_rate_gain_1_per_s",
                "lateral_acceleration_response_time_s"):
        assert key in metrics
    assert 0.05 < metrics["yaw_rate_response_time_s"] < 1.0
    header = (tmp_path / "step_steer.csv").read_text().splitlines()[0].split(",")
    assert "time_s" in header and "yaw_rate_rad_s" in header
    assert (tmp_path / "step_steer.png").read_bytes()[:4] == b"\x89PNG"


def test_sweep_is_delegated():
    result = cli("sweep", "--help")
    # scenarios.sweep (issue 5) answers itself; without it a one-line message
    assert "Traceback" not in result.stderr
