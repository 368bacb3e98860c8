"""The one validation layer (scenarios.validation): every bad input of issue 16 is refused by
every entry point before any work, in one line with exit status 2, naming the bad value and
what was expected, writing nothing; good inputs still run (property-style, hypothesis)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import scenarios
import tyre
from scenarios import registry, validation
from scenarios.__main__ import main
from scenarios.errors import ScenarioError
from scenarios.studies import sweep

MODULE = Path(__file__).stem


def linear_cases(inputs, spec):
    """A closed-form custom sweep scenario: metric = a * b."""
    a = inputs["front.cornering_stiffness"]
    b = inputs.get("rear.cornering_stiffness", np.ones_like(a))
    if spec.settings.get("interrupt_at", math.inf) <= float(np.max(a)):
        raise KeyboardInterrupt
    return {"product_1": a * b}


def spec_text(factors=(0.8, 1.2), vehicle=None, front_tyre=None, extra=""):
    lines = ['[sweep]', 'name = "v"', f'scenario = "{MODULE}:linear_cases"', 'chunk_size = 2']
    if vehicle is not None:
        lines.append(f'vehicle = "{vehicle}"')
    if front_tyre is not None:
        lines.append(f'front_tyre = "{front_tyre}"')
    lines += [extra, '[[parameter]]', 'name = "front.cornering_stiffness"',
              f'values = [{", ".join(str(f) for f in factors)}]']
    return "\n".join(lines) + "\n"


@pytest.fixture
def place(tmp_path):
    """The files the bad inputs name: a plain file, a spec, a non-UTF-8 spec and vehicle."""
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "good.toml").write_text(spec_text())
    (tmp_path / "latin1.toml").write_bytes(spec_text().encode() + b"# caf\xe9\n")
    (tmp_path / "latin1_vehicle.toml").write_bytes(b'[vehicle]\nname = "caf\xe9"\n')
    for name, text in {"negative": spec_text((-1.0, 1.0)), "zero": spec_text((0.0, 1.0)),
                       "nan": spec_text(("nan", 1.0)), "inf": spec_text(("inf", 1.0)),
                       "no_vehicle": spec_text(vehicle="missing_car.toml"),
                       "no_tyre": spec_text(front_tyre="no_such_tyre"),
                       "peak_ten": '[sweep]\nname = "p"\nscenario = "step_steer"\n'
                                   '[[parameter]]\nname = "front.peak"\nvalues = [1.0, 10.0]\n'
                       }.items():
        (tmp_path / f"{name}.toml").write_text(text)
    return tmp_path


# argv (with {d} the folder), then the texts the one-line message must contain
BAD = [
    (["run", "tyre_pure_slip", "--out", "{d}/a_file"], ["a_file", "expected a folder"]),
    (["run", "tyre_pure_slip", "--out", "{d}/a_file/sub"], ["a_file/sub", "expected a folder"]),
    (["all", "--out", "{d}/a_file"], ["a_file", "expected a folder"]),
    (["sweep", "{d}/good.toml", "--out", "{d}/a_file"], ["a_file", "expected a folder"]),
    (["sweep", "{d}/good.toml", "--out", "{d}/a_file/sub"], ["a_file/sub", "expected a folder"]),
    (["sweep", "{d}/good.toml", "--out", "{d}/o", "--scheduler", "foo://host:8786"],
     ["'foo'", "expected one of", "tcp"]),
    (["sweep", "{d}/good.toml", "--out", "{d}/o", "--scheduler", "tcp://host:notaport"],
     ["'notaport'", "expected"]),
    (["sweep", "{d}/good.toml", "--out", "{d}/o", "--scheduler", "tcp://host"],
     ["'host'", "not HOST:PORT", "expected"]),
    (["sweep", "{d}/good.toml", "--out", "{d}/o", "--scheduler", "tcp://host:70000"],
     ["'70000'", "1..65535"]),
    (["sweep", "{d}/good.toml", "--out", "{d}/o", "--scheduler", "tcp://a b:1"],
     ["'a b:1'", "expected"]),
    (["sweep", "{d}/latin1.toml", "--out", "{d}/o"], ["latin1.toml", "UTF-8"]),
    (["sweep", "{d}/negative.toml", "--out", "{d}/o"], ["-1.0", "> 0"]),
    (["sweep", "{d}/zero.toml", "--out", "{d}/o"], ["0.0", "> 0"]),
    (["sweep", "{d}/nan.toml", "--out", "{d}/o"], ["nan", "finite"]),
    (["sweep", "{d}/inf.toml", "--out", "{d}/o"], ["inf", "finite"]),
    (["sweep", "{d}/no_vehicle.toml", "--out", "{d}/o"], ["missing_car.toml", "no such"]),
    (["sweep", "{d}/no_tyre.toml", "--out", "{d}/o"], ["no_such_tyre", "shipped tyre"]),
    (["sweep", "{d}/peak_ten.toml", "--out", "{d}/o"],
     ["front.peak = 10.0", "beyond wheel lock", "expected peak in (0, 3.87"]),
    (["run", "step_steer", "--tyre", "bakker1987@peak=10", "--out", "{d}/o"],
     ["peak = 10", "eq. 19", "expected peak in (0, 3.87"]),
    (["run", "steady_state_cornering", "--set", "radius_m=3", "--out", "{d}/o"],
     ["radius_m = 3 m", "smallest turning radius", "4.26"]),
    (["run", "step_steer", "--vehicle", "{d}/latin1_vehicle.toml", "--out", "{d}/o"],
     ["latin1_vehicle.toml", "UTF-8"]),
    (["run", "tyre_pure_slip", "--tyre", "bakker1987@name=2", "--out", "{d}/o"],
     ["'name'", "reserved", "cornering_stiffness"]),
    (["run", "tyre_pure_slip", "--tyre", "MagicFormula61_Parameters@scaling=2", "--out", "{d}/o"],
     ["'scaling'", "reserved", "LMUY"]),
    (["run", "tyre_pure_slip", "--tyre", "bakker1987@peak=abc", "--out", "{d}/o"],
     ["'abc'", "factor > 0"]),
    (["run", "tyre_pure_slip", "--tyre", "bakker1987@peak=-2", "--out", "{d}/o"],
     ["'-2'", "factor > 0"]),
    (["run", "tyre_pure_slip", "--tyre", "bakker1987@peek=1.1", "--out", "{d}/o"],
     ["'peek'", "peak"]),
    (["run", "tyre_pure_slip", "--tyre", "bakker1987@", "--out", "{d}/o"], ["nothing after"]),
    (["run", "step_steer", "--rear-tyre", "bakker1987@load_sensitivity_reference_n=2",
      "--out", "{d}/o"], ["'load_sensitivity_reference_n'", "reserved"]),
    (["all", "--tyre", "bakker1987@name=2", "--out", "{d}/o"], ["'name'", "reserved"]),
    (["run", "tyre_pure_slip", "--set", "loads=20000", "--out", "{d}/o"],
     ["20000", "bakker1987", "12000"]),
    (["run", "tyre_combined_slip", "--set", "load_n=13000", "--out", "{d}/o"],
     ["13000", "12000"]),
    (["run", "tyre_pure_slip", "--set", "camber_deg=12", "--out", "{d}/o"], ["12", "[-10, 10]"]),
]


@pytest.mark.parametrize("argv, needles", BAD, ids=[" ".join(a[:2] + a[2:4]) for a, _ in BAD])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(argv, needles, place, capsys):
    status = main([a.format(d=place) for a in argv])
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err and err.count("\n") == 1 and err.startswith("error: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    assert not (place / "o").exists(), "a refused input created its output folder"


def test_unwritable_folder_is_refused_for_run_and_sweep(place, capsys, monkeypatch):
    folder = place / "locked"
    folder.mkdir()
    monkeypatch.setattr(validation.os, "access", lambda path, mode: False)  # root can write
    for argv in (["run", "tyre_pure_slip", "--out", str(folder)],
                 ["sweep", str(place / "good.toml"), "--out", str(folder)]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "not writable" in err and str(folder) in err, err
    assert list(folder.iterdir()) == []


def test_the_python_api_validates_first(place):
    with pytest.raises(ScenarioError, match="expected a folder"):
        scenarios.run("tyre_pure_slip", out_dir=place / "a_file")
    with pytest.raises(tyre.TyreError, match="'name' is reserved"):
        scenarios.run("tyre_pure_slip", registry.Setup(tyre="bakker1987@name=2"))
    with pytest.raises(ScenarioError, match="unknown scheme 'udp'"):
        sweep.run(place / "good.toml", place / "o", scheduler="udp://h:1", progress=False)
    with pytest.raises(ScenarioError, match="workers = 0"):
        sweep.run(place / "good.toml", place / "o", workers=0, progress=False)
    with pytest.raises(ScenarioError, match="> 0"):
        sweep.run(place / "negative.toml", place / "o", progress=False)
    assert not (place / "o").exists()


# ------------------------------------------------------------------ nothing half-done

def test_sweep_json_only_with_the_table_and_stale_temporaries_cleaned(place):
    out = place / "o"
    (out / "chunks").mkdir(parents=True)
    dead = 2**22 + 12345   # above Linux's default pid_max: no such process
    stale = [out / f".table.csv.{dead}.abcd.tmp", out / "chunks" / f".chunk_00000.npz.{dead}.x.tmp",
             out / ".table.npz.old.tmp"]
    for path in stale:
        path.write_text("partial")
    interrupted = spec_text((0.8, 1.0, 1.2, 1.4), extra="[settings]\ninterrupt_at = 1.2")
    (place / "interrupted.toml").write_text(interrupted)
    with pytest.raises(KeyboardInterrupt):
        sweep.run(place / "interrupted.toml", out, workers=1, progress=False)
    assert not any(p.exists() for p in stale)
    assert not (out / "sweep.json").exists() and not (out / "table.csv").exists()
    assert (out / "chunks" / "chunk_00000.npz").exists()    # the finished chunk is kept
    table = sweep.run(place / "good.toml", place / "o2", workers=1, progress=False)
    manifest = json.loads((place / "o2" / "sweep.json").read_text())
    assert manifest["digest"] and (place / "o2" / "table.csv").exists()
    assert list(table.columns["product_1"]) == [0.8, 1.2]
    assert not list((place / "o2").glob("**/.*.tmp"))


def test_a_run_cleans_the_temporaries_a_killed_run_left(place):
    dead = 2**22 + 54321
    stale = place / f".tyre_pure_slip.csv.{dead}.zz.tmp"
    other = place / f".other.csv.{dead}.zz.tmp"     # another scenario's: not ours to judge
    stale.write_text("partial")
    other.write_text("partial")
    scenarios.run("tyre_pure_slip", settings={"loads_n": "4000", "alpha_max_deg": "5"},
                  out_dir=place)
    assert not stale.exists() and other.exists()
    assert (place / "tyre_pure_slip.csv").exists()


# ------------------------------------------------------------------ good inputs still run

QUANTITIES = ("cornering_stiffness", "peak", "longitudinal_stiffness", "side_force.a3")
# within what the tyre's laws allow together (peak/stiffness ratios below 3.8: tyre.typifying)
factors = st.floats(0.6, 1.6, allow_nan=False, allow_infinity=False)


@settings(max_examples=25, deadline=None)
@given(st.dictionaries(st.sampled_from(QUANTITIES), factors, min_size=1, max_size=3),
       st.booleans())
def test_good_variants_parse_and_load(chosen, spaces):
    sep = " , " if spaces else ","
    text = "bakker1987@" + sep.join(f"{k}={v!r}" for k, v in chosen.items())
    base, parsed = validation.tyre_variant(text)
    assert base == "bakker1987" and parsed == pytest.approx(chosen)
    loaded = registry.tyre_from_spec(text)
    assert loaded.name == text


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(["tcp", "tls", "ws", "wss", None]),
       st.one_of(st.from_regex(r"[a-z][a-z0-9\-]{0,10}(\.[a-z0-9]{1,6}){0,2}", fullmatch=True),
                 st.ip_addresses(v=4).map(str), st.ip_addresses(v=6).map(lambda a: f"[{a}]")),
       st.integers(1, 65535))
def test_good_scheduler_addresses_pass(scheme, host, port):
    address = f"{host}:{port}" if scheme is None else f"{scheme}://{host}:{port}"
    assert validation.scheduler_address(address) == address


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.floats(0.05, 20.0), min_size=1, max_size=4, unique=True))
def test_good_sweep_specs_run(tmp_path, values):
    folder = tmp_path / f"s{abs(hash(tuple(values)))}"
    folder.mkdir()
    (folder / "s.toml").write_text(spec_text(tuple(values)))
    table = sweep.run(folder / "s.toml", folder / "out", workers=1, progress=False)
    assert list(table.columns["status"]) == ["ok"] * len(values)
    np.testing.assert_allclose(table.columns["product_1"], values)


@settings(max_examples=6, deadline=None)
@given(st.lists(st.floats(500.0, 12000.0), min_size=1, max_size=3, unique=True))
def test_loads_within_the_tyres_range_run(loads):
    document, _ = scenarios.run("tyre_slope_and_trail", settings={
        "loads_n": ",".join(repr(v) for v in loads), "alpha_max_deg": "4"})
    assert document["metrics"]


def test_gallery_defaults_fit_a_tyre_with_a_small_load_range():
    t = tyre.load("FSAE_Defaults")
    assert t.load_range_n[1] < 8000.0
    document, result = scenarios.run("tyre_pure_slip", registry.Setup(tyre="FSAE_Defaults"),
                                     {"alpha_max_deg": "5"})
    assert document["metrics"]
    assert registry.get("tyre_pure_slip").parameter("loads_n").range_text() == \
        "values in [1, the tyre's maximum load] N"
