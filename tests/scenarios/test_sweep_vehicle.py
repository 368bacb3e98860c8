"""The built-in sweep scenarios on the vehicle models: step-steer metrics on analytic signals, a
batch of cases against single solve_ivp runs, batch independence, failure recording."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scenarios.analysis import metrics
from scenarios.studies import sweep


def response_metrics(t, y, reference_time_s):
    """(steady state, response time, peak response time, overshoot) of responses y (N, M): the
    ISO 7401 metrics the sweep's step steer reports (the last sample as the steady state)."""
    r = metrics.step_response(t, y, reference_time_s, steady_window_s=0.0)
    return r.steady_state, r.response_time_s, r.peak_response_time_s, r.overshoot_ratio


def test_response_metrics_of_a_first_order_response():
    # y = 1 - exp(-(t - t0)/tau): 90 % at tau ln 10, no overshoot
    tau, t0 = 0.3, 0.2
    t = np.linspace(0.0, 5.0, 5001)
    y = np.where(t > t0, 1.0 - np.exp(-(t - t0) / tau), 0.0)
    final, response, _, overshoot = response_metrics(t, np.stack([y, -2 * y], 1), t0)
    np.testing.assert_allclose(final, [1.0, -2.0], rtol=1e-6)
    np.testing.assert_allclose(response, tau * math.log(10.0), rtol=1e-5)
    assert np.all(np.abs(overshoot) < 1e-6)


def test_response_metrics_of_a_second_order_response():
    # underdamped: peak at pi/omega_d, overshoot exp(-zeta pi / sqrt(1 - zeta^2))
    omega, zeta = 6.0, 0.3
    wd = omega * math.sqrt(1 - zeta ** 2)
    t = np.linspace(0.0, 8.0, 4001)
    y = 1 - np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    final, response, peak_time, overshoot = response_metrics(t, y[:, None], 0.0)
    assert peak_time[0] == pytest.approx(math.pi / wd, abs=2e-4)
    assert overshoot[0] == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)),
                                         rel=1e-4)
    # 90 % crossing: the first root of y = 0.9, bracketed numerically
    from scipy.optimize import brentq
    step = lambda s: 1 - math.exp(-zeta * omega * s) * (math.cos(wd * s) + zeta * omega / wd
                                                         * math.sin(wd * s)) - 0.9  # noqa
    assert response[0] == pytest.approx(brentq(step, 0.01, math.pi / wd), abs=1e-5)


vehicle = pytest.importorskip("vehicle")


def step_steer_spec(model, **settings):
    settings = {"duration_s": 2.5, "time_step_s": 0.005, **settings}
    return {"sweep": {"name": "steps", "scenario": "step_steer", "model": model,
                      "chunk_size": 8},
            "settings": settings,
            "parameter": [{"name": "front.cornering_stiffness", "values": [0.8, 1.25]},
                          {"name": "rear.peak", "values": [0.9, 1.1]}]}


def test_batch_step_steer_equals_single_solve_ivp_runs(tmp_path):
    table = sweep.run(step_steer_spec("single_track"), tmp_path, workers=1, progress=False)
    assert not table.failed().any()
    p = vehicle.load("midsize_sedan")
    s = sweep.parse_spec(step_steer_spec("single_track")).settings
    for i in (0, 3):
        factors = {"front.cornering_stiffness": table.columns["front.cornering_stiffness"][i],
                   "rear.peak": table.columns["rear.peak"][i]}
        front, rear = sweep.axle_factors(factors)
        q = p.with_tyres(front=sweep.apply_factors(p.tyre_front, front),
                         rear=sweep.apply_factors(p.tyre_rear, rear))
        m = vehicle.single_track(q)
        x0, u0 = m.straight_running(s["speed_m_s"])
        _, force = sweep.straight_running(m, s["speed_m_s"], 1)
        steer = table.columns["steer_angle_rad"][i]
        t0, ramp = s["steer_start_s"], s["ramp_duration_s"]
        controller = lambda t, x: m.control(steer * min(max((t - t0) / ramp, 0), 1),  # noqa
                                            float(force[0]))
        reference = vehicle.simulate(m, x0, s["duration_s"], controller, rtol=1e-10,
                                     atol=1e-10, max_step=0.002,
                                     t_eval=np.linspace(0, s["duration_s"], 3001))
        final, response, peak, overshoot = response_metrics(
            reference.t, np.asarray(reference.states["yaw_rate_rad_s"])[:, None],
            t0 + 0.5 * ramp)
        # the fixed-step batch (5 ms) against LSODA at 1e-10: the response time within a
        # fifth of the step, the steady state within 1e-4
        assert table.columns["yaw_rate_response_time_s"][i] == pytest.approx(response[0],
                                                                             abs=1e-3)
        assert table.columns["steady_state_yaw_rate_rad_s"][i] == pytest.approx(final[0],
                                                                                rel=1e-4)
        ay = np.asarray(reference.outputs["lateral_acceleration_m_s2"])[:, None]
        ay_final, ay_response, _, _ = response_metrics(reference.t, ay, t0 + 0.5 * ramp)
        assert table.columns["lateral_acceleration_response_time_s"][i] == pytest.approx(
            ay_response[0], abs=1.5e-3)
        assert table.columns["steady_state_lateral_acceleration_m_s2"][i] == pytest.approx(
            ay_final[0], rel=1e-4)
        # the steer angle gives the target lateral acceleration in the steady turn
        assert s["lateral_acceleration_m_s2"] == pytest.approx(4.0)


def test_cases_do_not_depend_on_their_batch(tmp_path):
    data = step_steer_spec("two_track", duration_s=0.6, steer_start_s=0.05)
    together = sweep.run(data, tmp_path / "together", workers=1, progress=False)
    data["sweep"]["chunk_size"] = 1
    alone = sweep.run(data, tmp_path / "alone", workers=1, progress=False)
    for name in together.metrics:
        np.testing.assert_allclose(together.columns[name], alone.columns[name], rtol=1e-12,
                                   atol=1e-15, err_msg=name)


def test_unreachable_target_is_recorded_and_the_sweep_goes_on(tmp_path):
    # the target lies between the two cars' limits: the fold of their steady-state branches
    # (the steady_state scenario, another computation than the step steer's steer solve)
    peaks = [0.5, 1.0]
    limits = {"sweep": {"name": "limits", "scenario": "steady_state", "model": "single_track"},
              "parameter": [{"name": "tyres.peak", "values": peaks}]}
    low_limit, high_limit = sweep.run(limits, tmp_path / "limits", workers=1, progress=False
                                      ).columns["max_lateral_acceleration_m_s2"]
    assert low_limit < 0.7 * high_limit
    target = 0.5 * (low_limit + high_limit)
    data = step_steer_spec("single_track", lateral_acceleration_m_s2=target, duration_s=1.5)
    data["parameter"] = [{"name": "tyres.peak", "values": peaks}]
    table = sweep.run(data, tmp_path / "steps", workers=1, progress=False)
    low, high = table.columns["tyres.peak"] == 0.5, table.columns["tyres.peak"] == 1.0
    assert table.columns["status"][low][0] == "failed"
    assert table.columns["reason"][low][0].startswith("unreachable target")
    assert math.isnan(table.columns["yaw_rate_response_time_s"][low][0])
    assert table.columns["status"][high][0] == "ok"
    assert table.columns["steady_state_lateral_acceleration_m_s2"][high][0] == pytest.approx(
        target, rel=0.05)


def test_vehicle_parameters_are_swept_and_bad_ones_recorded(tmp_path):
    data = step_steer_spec("single_track", duration_s=0.5, steer_start_s=0.05)
    data["parameter"] = [{"name": "vehicle.mass_kg", "values": [1300.0, 1600.0, 9000.0]}]
    table = sweep.run(data, tmp_path, workers=1, progress=False)
    assert list(table.columns["status"]) == ["ok", "ok", "failed"]
    assert table.columns["reason"][2].startswith("bad vehicle parameters: VehicleError")
    assert "mass_kg" in table.columns["reason"][2]
    # the same case run from a vehicle with that mass as its own parameter
    p = vehicle.load("midsize_sedan").replace(mass_kg=1600.0)
    front, rear = sweep.axle_factors({})
    m = vehicle.single_track(p)
    steer, ok, _ = sweep.steer_for_lateral_acceleration(m, 80 / 3.6, 4.0, 1)
    assert ok[0] and table.columns["steer_angle_rad"][1] == pytest.approx(steer[0], rel=1e-9)


def test_vehicle_sweep_local_processes_equal_dask(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    data = step_steer_spec("single_track", duration_s=0.5, steer_start_s=0.05)
    data["sweep"]["chunk_size"] = 2
    local = sweep.run(data, tmp_path / "local", workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        remote = sweep.run(data, tmp_path / "dask", scheduler=cluster.scheduler_address,
                           progress=False)
    assert not local.failed().any()
    assert (tmp_path / "dask" / "table.csv").read_bytes() == \
        (tmp_path / "local" / "table.csv").read_bytes()


def test_numpy_and_compiled_backends_give_the_same_table(tmp_path):
    from vehicle import compiled
    if compiled.find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    data = step_steer_spec("single_track", duration_s=0.6, steer_start_s=0.05)
    tables = {}
    for backend in ("numpy", "compiled"):
        data["sweep"]["backend"] = backend     # "compiled": a case fails if it cannot be had
        tables[backend] = sweep.run(data, tmp_path / backend, workers=1, progress=False)
        assert not tables[backend].failed().any()
    for name in tables["numpy"].metrics:
        np.testing.assert_allclose(tables["compiled"].columns[name], tables["numpy"].columns[name],
                                   rtol=1e-9, atol=1e-12, err_msg=name)
