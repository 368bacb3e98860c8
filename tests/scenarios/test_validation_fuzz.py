"""Fuzzing the readers and the command lines (issue 16, deliver 3): random and mutated inputs --
vehicle TOML, tyre TOML, .tir, fit CSV, sweep specs, ``python -m scenarios`` and ``python -m
tyre fit`` argument lists -- never give a traceback (only the packages' own one-line errors), a
NaN in the output metrics, a hang (TIME_LIMIT_S per case) or a partial file.

Seeds: every test runs derandomized (hypothesis ``derandomize=True``, no example database), so a
run tries the same inputs each time and a failure prints its input and reproduces as is. Run with
``-s`` to see the corpus counts per reader (inputs tried, read, refused in one line); a crash
fails the test.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import signal
import tempfile
import warnings
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import scenarios
import tyre
import vehicle
from scenarios.__main__ import main as scenarios_main
from scenarios.errors import ScenarioError
from scenarios.studies.sweep import spec as sweep_spec
from tyre.__main__ import main as tyre_main

ROOT = Path(__file__).resolve().parents[2]
MODULE = Path(__file__).stem
TIME_LIMIT_S = 60
KNOWN = (ScenarioError, tyre.TyreError, vehicle.VehicleError)
FUZZ = settings(derandomize=True, database=None, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                       HealthCheck.function_scoped_fixture])
COUNTS: dict[str, Counter] = {}


def fuzz(examples):
    return settings(FUZZ, max_examples=examples)


class Hang(BaseException):
    """A case ran longer than TIME_LIMIT_S (not an Exception: no reader may swallow it)."""


@contextlib.contextmanager
def time_limit(seconds=TIME_LIMIT_S):
    def stop(signum, frame):
        raise Hang(f"the case took longer than {seconds} s")
    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.fixture(scope="module", autouse=True)
def corpus_counts():
    yield
    for target, counts in sorted(COUNTS.items()):
        print(f"\nfuzz corpus {target}: {counts['tried']} tried, {counts['read']} read or run, "
              f"{counts['refused']} refused in one line, 0 crashes")


def quiet():
    return contextlib.redirect_stdout(io.StringIO())


def count(target, outcome):
    counts = COUNTS.setdefault(target, Counter())
    counts["tried"] += 1
    counts[outcome] += 1


def one_line(error):
    text = str(error)
    assert text and "\n" not in text and "Traceback" not in text, repr(text)


# ------------------------------------------------------------------ mutations of a text

TOKENS = ("nan", "inf", "-inf", "-1", "0", "0.0", "1e308", "-1e308", "1e-308", "1e999", '"abc"',
          '""', "[]", "{}", "true", "\u00e9", "\x00", "1.5.2", "=", "[", "]]", "#", "\n", ",",
          "[sweep]", "[[parameter]]", "-", "12,5", "  ")
NUMBER = re.compile(r"(?<![A-Za-z_])-?\d+(\.\d+)?([eE][-+]?\d+)?")
OPERATIONS = ("number", "delete_line", "duplicate_line", "truncate", "insert", "swap_lines",
              "bytes")


def mutate(text: str, operations) -> bytes:
    """text changed by each (operation, position, token): a number replaced by a token, a line
    deleted, duplicated or swapped, the text cut or a token inserted, or random bytes."""
    for operation, position, token in operations:
        lines = text.split("\n")
        if operation == "number":
            numbers = list(NUMBER.finditer(text))
            if numbers:
                m = numbers[position % len(numbers)]
                text = text[:m.start()] + token + text[m.end():]
        elif operation == "delete_line":
            del lines[position % len(lines)]
            text = "\n".join(lines)
        elif operation == "duplicate_line":
            i = position % len(lines)
            text = "\n".join(lines[:i + 1] + lines[i:])
        elif operation == "swap_lines":
            i, j = position % len(lines), (position // 7) % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif operation == "truncate":
            text = text[:position % (len(text) + 1)]
        elif operation == "insert":
            i = position % (len(text) + 1)
            text = text[:i] + token + text[i:]
        else:
            i = position % (len(text) + 1)
            return text[:i].encode() + bytes([position % 256, 0xFF, 0xC3]) + text[i:].encode()
    return text.encode("utf-8", "surrogatepass")


MUTATIONS = st.lists(st.tuples(st.sampled_from(OPERATIONS), st.integers(0, 10**6),
                               st.sampled_from(TOKENS)), min_size=1, max_size=4)


def mutated_file(folder: Path, source: Path, operations, name=None) -> Path:
    path = folder / (name or source.name)
    path.write_bytes(mutate(source.read_text(encoding="utf-8"), operations))
    return path


# ------------------------------------------------------------------ the readers

def tyre_forces_are_physical(t):
    """Finite forces on a slip grid, bounded by the tyre's own peaks (|Fx|, |Fy| <= 1.05 x the
    larger pure-slip peak; |Mz| <= its peak + 1 m x that force: a trail of a metre is no tyre)."""
    kappa = np.array([-1.0, -0.2, -0.02, 0.0, 0.02, 0.2, 1.0])
    alpha = np.radians([-60.0, -10.0, -1.0, 0.0, 1.0, 10.0, 60.0])
    K, A = np.meshgrid(kappa, alpha)
    top = t.load_range_n[1]
    for fz in (0.3 * top, top):
        fx, fy, mz = t.forces(K, A, fz)
        assert np.all(np.isfinite(fx)) and np.all(np.isfinite(fy)) and np.all(np.isfinite(mz))
        force = max(abs(float(t.peak_side_force(fz))), abs(float(t.peak_longitudinal_force(fz))))
        moment = float(np.max(np.abs(t.mz0(np.radians(np.linspace(-30, 30, 61)), fz))))
        assert max(np.abs(fx).max(), np.abs(fy).max()) <= 1.05 * force + 1e-9
        assert np.abs(mz).max() <= moment + 1.0 * force


def read_or_refused(target, read, check):
    """read() within the time limit: the package's one-line error (counted "refused") or a
    result that passes check(result) (counted "read"); any other exception fails the test."""
    with time_limit(), warnings.catch_warnings():
        warnings.simplefilter("ignore")          # RangeWarning: a value clamped, MF-Tyre style
        try:
            result = read()
        except KNOWN as error:
            one_line(error)
            return count(target, "refused")
        check(result)
    count(target, "read")


@fuzz(120)
@given(MUTATIONS)
def test_mutated_tyre_toml_is_read_or_refused(tmp_path, operations):
    path = mutated_file(tmp_path, ROOT / "tyre" / "data" / "bakker1987.toml", operations)
    read_or_refused("tyre TOML", lambda: tyre.load(path), tyre_forces_are_physical)


def tir_forces(path):
    t = tyre.load(path)
    return t.forces(np.array([-0.1, 0.0, 0.1]), np.array([0.1, 0.0, -0.1]),
                    0.5 * t.load_range_n[1])


@fuzz(80)
@given(MUTATIONS)
def test_mutated_tir_is_read_or_refused(tmp_path, operations):
    path = mutated_file(tmp_path, ROOT / "tyre" / "data" / "MagicFormula61_Parameters.tir",
                        operations)
    read_or_refused(".tir", lambda: tir_forces(path),
                    lambda forces: np.testing.assert_array_equal(np.isfinite(forces), True))


def straight_running(path):
    """The single-track model of the vehicle file at 20 m/s straight running: (model, dx/dt)."""
    model = vehicle.single_track(vehicle.load(path))
    x, u = model.straight_running(20.0)
    return model, np.asarray(model.rhs(x, u), dtype=float)


def at_rest_in_the_flow(result):
    model, dx = result
    assert np.all(np.isfinite(dx)) and abs(dx[model.states.vx_m_s]) < 1e-6


@fuzz(100)
@given(MUTATIONS)
def test_mutated_vehicle_toml_is_read_or_refused(tmp_path, operations):
    path = mutated_file(tmp_path, ROOT / "vehicle" / "data" / "midsize_sedan.toml", operations)
    read_or_refused("vehicle TOML", lambda: straight_running(path), at_rest_in_the_flow)


@fuzz(100)
@given(MUTATIONS, st.sampled_from(["cornering_stiffness_map", "tyre_lhs_steady_state"]))
def test_mutated_sweep_spec_is_parsed_or_refused(tmp_path, operations, shipped):
    path = mutated_file(tmp_path, ROOT / "scenarios" / "data" / f"{shipped}.toml", operations)
    read_or_refused("sweep spec", lambda: sweep_spec.load_spec(path),
                    lambda spec: spec.n_cases >= 1 or pytest.fail("a spec without cases"))


def linear_cases(inputs, spec):
    """A closed-form custom sweep scenario: metric = a * b."""
    a = inputs["front.cornering_stiffness"]
    return {"product_1": a * inputs.get("rear.cornering_stiffness", np.ones_like(a))}


LINEAR_SPEC = f"""[sweep]
name = "fuzz"
scenario = "{MODULE}:linear_cases"
chunk_size = 2
[[parameter]]
name = "front.cornering_stiffness"
values = [0.8, 1.2, 1.5]
[[parameter]]
name = "rear.cornering_stiffness"
low = 0.9
high = 1.1
count = 2
"""


@fuzz(30)
@given(MUTATIONS)
def test_a_mutated_sweep_runs_whole_or_writes_nothing(tmp_path, operations):
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    path = folder / "spec.toml"
    path.write_bytes(mutate(LINEAR_SPEC, operations))
    out = folder / "out"
    stderr = io.StringIO()
    with time_limit(), contextlib.redirect_stderr(stderr), quiet():
        status = scenarios_main(["sweep", str(path), "--out", str(out), "--workers", "1"])
    err = stderr.getvalue()
    assert "Traceback" not in err, err
    if status == 0:
        table = (out / "table.csv").read_text()
        assert (out / "sweep.json").exists() and "nan" not in table.lower()
        count("sweep run", "read")
    else:
        assert status == 2 and err.strip().count("\n") == 0 and "error" in err, err
        assert not (out / "sweep.json").exists() and not (out / "table.csv").exists()
        count("sweep run", "refused")


# ------------------------------------------------------------------ the fit CSV and its CLI

@fuzz(12)
@given(MUTATIONS)
def test_fit_on_a_mutated_csv_writes_a_tyre_or_refuses(tmp_path, operations):
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    data = mutated_file(folder, ROOT / "tyre" / "data" / "sample_measurements.csv", operations)
    out = folder / "fitted.toml"
    stderr = io.StringIO()
    with time_limit(), contextlib.redirect_stderr(stderr), quiet():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                status = tyre_main(["fit", str(data), "--out", str(out), "--quiet"])
            except SystemExit as exit_:       # argparse
                status = exit_.code
    err = stderr.getvalue()
    assert "Traceback" not in err, err
    if status == 0:
        tyre_forces_are_physical(tyre.load(out))
        count("fit CSV", "read")
    else:
        assert err.strip().count("\n") == 0 and "error" in err, err
        assert not out.exists(), "a refused fit left its output file"
        count("fit CSV", "refused")


# ------------------------------------------------------------------ the scenarios CLI

VALUES = st.sampled_from(["1", "0", "-1", "1e9", "nan", "inf", "", "abc", "2,4", "4000",
                          "13000", "0.5", "true", "89", "100", "5"])
FAST = ("tyre_pure_slip", "tyre_slope_and_trail", "tyre_combined_slip")
TYRES = ("bakker1987", "bakker1987@peak=10", "bakker1987@peak=1.2,cornering_stiffness=0.9",
         "bakker1987@shape=2", "bakker1987@=", "MagicFormula61_Parameters@LMUY=0.8",
         "FSAE_Defaults", "no_such_tyre", "bakker1987@side_force.a3=0.001")


def parameter_names(name):
    return [p.name for p in scenarios.registry.get(name).parameters]


@st.composite
def command_lines(draw, folder):
    command = draw(st.sampled_from(["run", "run", "run", "list", "bogus"]))
    if command != "run":
        return [command]
    name = draw(st.sampled_from(FAST + ("nope",)))
    argv = ["run", name, "--out", str(folder / draw(st.sampled_from(["o", "a_file",
                                                                       "a_file/sub"])))]
    keys = parameter_names(name) if name != "nope" else []
    for _ in range(draw(st.integers(0, 3))):
        key = draw(st.sampled_from(keys + ["bogus", "=", ""]))
        argv += ["--set", f"{key}={draw(VALUES)}"]
    if draw(st.booleans()):
        argv += ["--tyre", draw(st.sampled_from(TYRES))]
    return argv


def finite_metrics(metrics):
    for key, value in metrics.items():
        values = value if isinstance(value, list) else [value]
        for v in values:
            assert v is None or isinstance(v, str) or math.isfinite(v), (key, value)


@fuzz(30)
@given(st.data())
def test_the_scenarios_command_line_runs_or_refuses_in_one_line(tmp_path, data):
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    (folder / "a_file").write_text("x")
    argv = data.draw(command_lines(folder))
    stderr = io.StringIO()
    with time_limit(), contextlib.redirect_stderr(stderr), quiet():
        status = scenarios_main(argv)
    err = stderr.getvalue()
    assert "Traceback" not in err, err
    out = folder / "o"
    if status == 0:
        if argv[0] == "run":
            document = json.loads((out / f"{argv[1]}.json").read_text())
            finite_metrics(document["metrics"])
            assert (out / f"{argv[1]}.csv").exists() and (out / f"{argv[1]}.png").exists()
        count("scenarios CLI", "read")
    else:
        assert status == 2, (status, err)
        assert err.strip().splitlines()[-1].count("error") >= 1, err
        if argv[0] == "run":
            assert not list(out.glob(f"{argv[1]}.*")), "a refused run wrote a file"
        count("scenarios CLI", "refused")
