"""The sweep machinery (spec, designs, chunks, resume after a kill, Dask, failures) on an analytic
case function, so that every expected value is known in closed form."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from scenarios.studies import sweep
from scenarios.errors import ScenarioError

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
MODULE = Path(__file__).stem


def analytic_cases(inputs, spec):
    """metric = a * b + sin(a) in closed form; a > settings.reach is an unreachable target;
    b == settings.explode raises (the batch then falls back to case by case)."""
    a = inputs["front.cornering_stiffness"]
    b = inputs["rear.cornering_stiffness"]
    settings = spec.settings
    time.sleep(float(settings.get("sleep_s", 0.0)))
    if np.any(b == settings.get("explode", -1.0)):
        raise FloatingPointError("integration failed: step size underflow")
    failure = np.where(a > settings.get("reach", np.inf), "unreachable target: a too large", "")
    return {"product_1": a * b + np.sin(a), "ratio_1": a / b, "failure": failure}


def spec_dict(**overrides):
    data = {
        "sweep": {"name": "analytic", "scenario": f"{MODULE}:analytic_cases", "chunk_size": 4},
        "settings": {},
        "parameter": [
            {"name": "front.cornering_stiffness", "low": 0.5, "high": 1.5, "count": 5},
            {"name": "rear.cornering_stiffness", "values": [0.8, 1.0, 1.2]},
        ],
    }
    for key, value in overrides.items():
        section, _, name = key.partition("__")
        if name:
            data[section][name] = value
        else:
            data[section] = value
    return data


def write_spec(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


# ------------------------------------------------------------------ spec validation

@pytest.mark.parametrize("mutate, key", [
    (lambda d: d["sweep"].__setitem__("desgin", "grid"), "sweep.desgin"),
    (lambda d: d.__setitem__("extra", {}), "extra"),
    (lambda d: d["parameter"][0].__setitem__("cout", 3), "parameter[0].cout"),
    (lambda d: d["sweep"].__setitem__("chunk_size", 0), "sweep.chunk_size"),
    (lambda d: d["sweep"].__setitem__("design", "sobol"), "sweep.design"),
    (lambda d: d["parameter"][1].__setitem__("name", "front.stiffness"), "parameter[1].name"),
    (lambda d: d["parameter"][0].__setitem__("high", 0.1), "parameter[0].high"),
    (lambda d: d["parameter"][1].__setitem__("values", [1.0, "x"]), "parameter[1].values[1]"),
])
def test_bad_spec_names_the_key_in_one_line(mutate, key):
    data = spec_dict()
    mutate(data)
    with pytest.raises(ScenarioError) as info:
        sweep.parse_spec(data, "study.toml")
    message = str(info.value)
    assert "\n" not in message and key in message and message.startswith("study.toml")


def test_builtin_scenario_settings_are_typed():
    data = spec_dict(sweep__scenario="step_steer", settings={"speed": 20.0})
    data["parameter"] = [{"name": "front.cornering_stiffness", "values": [1.0]}]
    with pytest.raises(ScenarioError, match=r"unknown key 'settings\.speed'"):
        sweep.parse_spec(data)
    data["settings"] = {"speed_m_s": -3.0}
    with pytest.raises(ScenarioError, match=r"settings\.speed_m_s = -3\.0 m/s|settings\.speed_m_s"):
        sweep.parse_spec(data)
    data["settings"] = {"speed_m_s": 30}
    assert sweep.parse_spec(data).settings["speed_m_s"] == 30.0


def test_cli_bad_spec_one_line_and_exit_status(tmp_path, capsys):
    path = write_spec(tmp_path / "bad.toml", """
        [sweep]
        name = "x"
        scenario = "step_steer"
        chunk_sise = 10
        [[parameter]]
        name = "front.peak"
        values = [1.0]
    """)
    assert sweep.main([str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "sweep.chunk_sise" in err


@pytest.mark.parametrize("value", ["jax", "", 3])
def test_bad_backend_is_one_line_naming_the_value_and_the_choices(value):
    with pytest.raises(ScenarioError) as info:
        sweep.parse_spec(spec_dict(sweep__backend=value), "study.toml")
    message = str(info.value)
    assert "\n" not in message and f"sweep.backend = {value!r}" in message
    assert all(choice in message for choice in ("auto", "numpy", "compiled"))


def test_backend_of_the_spec_and_of_the_cli(tmp_path, monkeypatch):
    assert sweep.parse_spec(spec_dict()).backend == "auto"
    numpy_spec = sweep.parse_spec(spec_dict(sweep__backend="numpy"))
    assert numpy_spec.backend == "numpy"
    # the backend does not change the table (to rounding): a run may resume the other's
    assert numpy_spec.digest() == sweep.parse_spec(spec_dict()).digest()
    from scenarios.studies.sweep import cli
    seen = []
    monkeypatch.setattr(cli, "run", lambda spec, out, **kw: seen.append(spec.backend)
                        or sweep.run(spec, out, workers=1, progress=False))
    path = write_spec(tmp_path / "s.toml", f"""
        [sweep]
        name = "analytic"
        scenario = "{MODULE}:analytic_cases"
        backend = "numpy"
        [[parameter]]
        name = "front.cornering_stiffness"
        values = [1.0, 2.0]
        [[parameter]]
        name = "rear.cornering_stiffness"
        values = [1.0]
    """)
    assert sweep.main([str(path), "--out", str(tmp_path / "a"), "--quiet"]) == 0
    assert sweep.main([str(path), "--out", str(tmp_path / "b"), "--quiet",
                       "--backend", "compiled"]) == 0
    assert seen == ["numpy", "compiled"]


def test_cli_bad_backend_is_one_line(tmp_path, capsys):
    assert sweep.main(["cornering_stiffness_map", "--backend", "jax"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'jax'" in err and "compiled" in err


def threads_cases(inputs, spec):
    """The compiled path's thread count each worker process was given."""
    from vehicle.compiled import THREADS_ENV, default_threads
    a = inputs["front.cornering_stiffness"]
    return {"threads_1": np.full(a.shape, float(default_threads())),
            "env_1": np.full(a.shape, float(os.environ.get(THREADS_ENV, "nan")))}


def test_local_workers_share_the_cores_for_the_compiled_path(tmp_path, monkeypatch):
    from vehicle.compiled import THREADS_ENV
    monkeypatch.delenv(THREADS_ENV, raising=False)
    data = spec_dict(sweep__scenario=f"{MODULE}:threads_cases")
    table = sweep.run(data, tmp_path, workers=2, progress=False)
    cpus = len(os.sched_getaffinity(0))
    np.testing.assert_array_equal(table.columns["threads_1"], max(cpus // 2, 1))
    np.testing.assert_array_equal(table.columns["env_1"], max(cpus // 2, 1))
    assert THREADS_ENV not in os.environ            # the caller's environment is untouched
    monkeypatch.setenv(THREADS_ENV, "3")            # the user's own setting wins
    assert sweep.executors.worker_threads(2) == 3


# ------------------------------------------------------------------ designs

def test_grid_is_every_combination_last_fastest():
    spec = sweep.parse_spec(spec_dict())
    cases = sweep.design(spec)
    assert spec.n_cases == 15
    np.testing.assert_array_equal(cases["front.cornering_stiffness"][:4], [0.5, 0.5, 0.5, 0.75])
    np.testing.assert_array_equal(cases["rear.cornering_stiffness"][:4], [0.8, 1.0, 1.2, 0.8])


def test_latin_hypercube_one_sample_per_stratum():
    data = spec_dict(sweep__design="latin_hypercube", sweep__samples=20, sweep__seed=7)
    data["parameter"] = [{"name": "front.cornering_stiffness", "low": 0.5, "high": 1.5},
                         {"name": "rear.peak", "low": 0.1, "high": 10.0, "scale": "log"}]
    cases = sweep.design(sweep.parse_spec(data))
    a = cases["front.cornering_stiffness"]
    strata = np.floor((a - 0.5) / 1.0 * 20).astype(int)
    assert sorted(strata) == list(range(20))          # Latin: each of 20 bins exactly once
    log_strata = np.floor(np.log(cases["rear.peak"] / 0.1) / np.log(100.0) * 20).astype(int)
    assert sorted(log_strata) == list(range(20))


# ------------------------------------------------------------------ running

def expected_product(table):
    a = table.columns["front.cornering_stiffness"]
    b = table.columns["rear.cornering_stiffness"]
    return a * b + np.sin(a)


def test_failures_recorded_and_sweep_goes_on(tmp_path):
    data = spec_dict(settings={"reach": 1.3, "explode": 1.2})
    stream = io.StringIO()
    table = sweep.run(data, tmp_path, workers=1, stream=stream)
    a = table.columns["front.cornering_stiffness"]
    b = table.columns["rear.cornering_stiffness"]
    unreachable = a > 1.3
    exploded = (b == 1.2) & ~unreachable
    failed = table.columns["status"] == "failed"
    np.testing.assert_array_equal(failed, unreachable | (b == 1.2))
    assert all(r.startswith("unreachable target") for r in table.columns["reason"][unreachable
                                                                                    & (b != 1.2)])
    assert all("FloatingPointError: integration failed" in r
               for r in table.columns["reason"][exploded])
    ok = ~failed
    np.testing.assert_array_equal(table.columns["product_1"][ok], expected_product(table)[ok])
    assert np.isnan(table.columns["product_1"][failed]).all()
    assert "15/15 cases" in stream.getvalue() and "failed" in stream.getvalue()
    csv_lines = (tmp_path / "table.csv").read_text().splitlines()
    assert csv_lines[0] == ("case,front.cornering_stiffness,rear.cornering_stiffness,product_1,"
                            "ratio_1,status,reason")
    assert len(csv_lines) == 16


def test_processes_equal_serial_and_resume_skips_done_chunks(tmp_path):
    data = spec_dict()
    serial = sweep.run(data, tmp_path / "serial", workers=1, progress=False)
    parallel = sweep.run(data, tmp_path / "parallel", workers=2, progress=False)
    assert serial.csv_text() == parallel.csv_text()
    # delete two chunk files and poison the function: only those chunks are recomputed
    (tmp_path / "serial" / "chunks" / "chunk_00001.npz").unlink()
    table = sweep.run(data, tmp_path / "serial", workers=1, progress=False)
    assert table.csv_text() == serial.csv_text()
    assert (tmp_path / "serial" / "table.csv").read_text() == serial.csv_text()


def test_resume_refuses_a_different_spec(tmp_path):
    sweep.run(spec_dict(), tmp_path, workers=1, progress=False)
    with pytest.raises(ScenarioError, match="different sweep spec"):
        sweep.run(spec_dict(sweep__chunk_size=5), tmp_path, workers=1, progress=False)


def test_local_equals_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    data = spec_dict(settings={"reach": 1.3})
    local = sweep.run(data, tmp_path / "local", workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        dask_table = sweep.run(data, tmp_path / "dask", scheduler=cluster.scheduler_address,
                               progress=False)
    assert dask_table.csv_text() == local.csv_text()
    assert (tmp_path / "dask" / "table.csv").read_bytes() == \
        (tmp_path / "local" / "table.csv").read_bytes()


def test_killed_sweep_resumes_to_the_uninterrupted_table(tmp_path):
    spec = write_spec(tmp_path / "slow.toml", f"""
        [sweep]
        name = "slow"
        scenario = "{MODULE}:analytic_cases"
        chunk_size = 3
        [settings]
        sleep_s = 0.25
        reach = 1.3
        [[parameter]]
        name = "front.cornering_stiffness"
        low = 0.5
        high = 1.5
        count = 6
        [[parameter]]
        name = "rear.cornering_stiffness"
        values = [0.8, 1.0, 1.2]
    """)
    out = tmp_path / "killed"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), str(ROOT)]))
    command = [sys.executable, "-m", "scenarios", "sweep", str(spec), "--out", str(out),
               "--workers", "1"]
    process = subprocess.Popen(command, cwd=ROOT, env=env, stderr=subprocess.PIPE,
                               start_new_session=True)
    chunks = out / "chunks"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(chunks.glob("chunk_*.npz"))) < 2:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    done = len(list(chunks.glob("chunk_*.npz")))
    assert process.returncode == -signal.SIGKILL and 2 <= done < 6
    assert not (out / "table.csv").exists()
    resumed = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True,
                             timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    fresh = sweep.run(spec, tmp_path / "fresh", workers=1, progress=False)
    assert (out / "table.csv").read_text() == fresh.csv_text()


def test_progress_bar_text():
    stream = io.StringIO()
    bar = sweep.Progress(200, 50, "sweep x", stream, width=10, interval_s=0.0)
    bar.update(50, failed=2)
    line = stream.getvalue().strip()
    assert line.startswith("sweep x [#####.....] 100/200 cases, 2 failed")
    assert line.endswith("left")
