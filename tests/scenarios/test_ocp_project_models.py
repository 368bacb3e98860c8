"""VD-OCP-1 on the project's models (scenarios.ocp.models): the single track's force commands
bounded by its tyres' peaks, tyre factors as NLP parameters (models.parametric) and the sweep
engine's ``scenario = "vd_ocp_1"`` with ``model = "single_track" | "two_track"``."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import vehicle
from scenarios import ocp
from scenarios.errors import ScenarioError
from scenarios.ocp import models, vd_ocp_1
from scenarios.studies.factors import with_factors
from scenarios.studies.sweep.spec import parse_spec

CONDENSED = ocp.Transcription(condensed=True)
FACTORS = ("tyres.peak", "front.cornering_stiffness")


@pytest.fixture(scope="module")
def car():
    return models.vd_ocp_1_car()


@pytest.fixture(scope="module")
def reference():
    return vd_ocp_1.solve(intervals=15)


def _condensed_nlp(problem):
    built = ocp.build(problem, ocp.SolverOptions(evaluation="casadi"))
    return built, built.condensed.nlp


def test_single_track_command_utilisation_is_a_path_constraint(car):
    """Each wheel's command over its tyre's peak |Fx0| at its load: the single track has four
    such constraints at COMMAND_UTILISATION_LIMIT, the two-track none; the value is the wheel's
    share of the axle command (70 % front under braking) over the tyre's peak at the wheel
    load the model reports."""
    single = models.curvilinear(vehicle.single_track(car))
    names = [c.name for c in single.path_constraints]
    assert names == ["power_fraction"] + [f"command_utilisation_{c}" for c in
                                          ("fl", "fr", "rl", "rr")]
    assert all(c.upper == models.COMMAND_UTILISATION_LIMIT for c in single.path_constraints[1:])
    assert [c.name for c in models.curvilinear(vehicle.two_track(car)).path_constraints] == \
        ["power_fraction"]
    m = vehicle.single_track(car)
    x = np.array([25.0, 0.3, 0.2, 0.5, 0.05, 0.04])     # vx, vy, r, n, xi, delta
    u = np.array([0.0, -9000.0])                          # braking 9 kN
    values = single.path_values(x, u)
    full = np.zeros(m.n_states)
    for name, value in zip(("vx_m_s", "vy_m_s", "yaw_rate_rad_s"), x[:3]):
        full[m.state_index(name)] = value
    out = m.outputs(full, m.control(0.04, -9000.0))
    for value, (corner, axle) in zip(values[1:], models.CORNERS):
        share = car.brake_front_fraction if axle == "front" else 1.0 - car.brake_front_fraction
        peak = car.tyre_front.peak_longitudinal_force(out[f"wheel_load_{corner}_n"])
        assert float(value) == pytest.approx(-0.5 * share * 9000.0 / peak, rel=1e-12)


def test_parametric_nlp_equals_the_fixed_model_at_its_factors(car, reference):
    """The condensed NLP with tyre factors as NLP parameters evaluates, at theta = (0.9, 1.1),
    the same constraints, objective gradient and jacobian as the NLP of the model built with
    those factors (to round-off), and at theta = (1, 1) those of the unmodified car."""
    road = vd_ocp_1.road()
    parametric = models.parametric("single_track", car, FACTORS, road, 15, guess=reference,
                                   transcription=CONDENSED)
    built, nlp = _condensed_nlp(parametric)
    v = np.array(built.x0).ravel()
    for theta in ((0.9, 1.1), (1.0, 1.0)):
        fixed_model = vehicle.single_track(with_factors(car, dict(zip(FACTORS, theta))))
        fixed, fixed_nlp = _condensed_nlp(models.problem(fixed_model, road, 15, guess=reference,
                                                         transcription=CONDENSED))
        np.testing.assert_allclose(np.array(fixed.x0).ravel(), v, rtol=0, atol=0)
        theta = np.array(theta)
        g, g_fixed = nlp.g(v, theta), fixed_nlp.g(v, np.zeros(0))
        assert np.abs(g - g_fixed).max() < 1e-9 * (1 + np.abs(g_fixed).max())
        np.testing.assert_allclose(nlp.grad_f(v, theta), fixed_nlp.grad_f(v, np.zeros(0)),
                                   rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(nlp.jac_g(v, theta), fixed_nlp.jac_g(v, np.zeros(0)),
                                   rtol=1e-8, atol=1e-10)
    # and the factors matter: 0.9 and 1.1 move the constraints
    assert np.abs(nlp.g(v, np.array([0.9, 1.1])) - nlp.g(v, np.array([1.0, 1.0]))).max() > 1e-3


def test_single_track_optimum_keeps_the_commands_within_the_bound(car, reference):
    """Solved with tyres 5 % above and below the car's peak (N = 15, from the benchmark's
    optimum): both converge, the bound binds (some wheel within 1e-3 of it) and holds at every
    collocation point, and more grip takes less time (by more than 0.1 s: 10 % of peak)."""
    times = {}
    for peak in (1.05, 0.95):
        m = vehicle.single_track(with_factors(car, {"tyres.peak": peak}))
        problem = models.problem(m, vd_ocp_1.road(), 15, guess=reference,
                                 transcription=CONDENSED)
        result = ocp.solve(problem, ocp.SolverOptions(evaluation="casadi"))
        assert result.success, result.report()
        utilisation = np.array([result.outputs[f"command_utilisation_{c}"]
                                for c, _ in models.CORNERS])
        limit = models.COMMAND_UTILISATION_LIMIT
        assert np.abs(utilisation).max() <= limit + 1e-6
        assert np.abs(utilisation).max() > limit - 1e-3
        times[peak] = result.manoeuvre_time_s
    assert times[0.95] - times[1.05] > 0.1


def test_single_track_with_5_percent_more_grip_converges_at_30_intervals(car):
    """tyres.peak = 1.05 at N = 30 from the benchmark's optimum: it stopped at 500 iterations
    (primal infeasibility 1e-4..1e-3) while the model's command split (its slope jumps at F = 0)
    and the tyre's 0.999 D hold at the load-transfer loop's guessed loads were kinks at the
    optimum; with the OCP's command smoothing (models.COMMAND_BLEND_N, COMMAND_HOLD_FROM) it
    converges well within 300 iterations, the bound holds, and T is above the benchmark
    model's at the same N, as with the car's own tyres (results/vd_ocp_1_fidelity)."""
    guess = vd_ocp_1.solve(intervals=30)
    m = vehicle.single_track(with_factors(car, {"tyres.peak": 1.05}))
    result = ocp.solve(models.problem(m, vd_ocp_1.road(), 30, guess=guess,
                                      transcription=CONDENSED),
                       ocp.SolverOptions(evaluation="casadi", max_iterations=300))
    assert result.success, result.report()
    utilisation = max(np.abs(result.outputs[f"command_utilisation_{c}"]).max()
                      for c, _ in models.CORNERS)
    assert utilisation <= models.COMMAND_UTILISATION_LIMIT + 1e-6
    assert guess.manoeuvre_time_s < result.manoeuvre_time_s


def test_two_track_with_5_percent_more_grip_converges_at_30_intervals(car):
    """tyres.peak = 1.05 on the two-track at N = 30 (its Opti NLP, as the sweep builds it):
    it stopped at 500 iterations while the split of its force command into drive and brake
    torques (fmax(+-F, 0), its slope jumping at F = 0) was crossed by the late iterates at the
    optimum's F = 0 on interval 11; with the blend models.curvilinear turns on
    (COMMAND_BLEND_N) it converges within 200 iterations, and T is above the benchmark
    model's at the same N (results/vd_ocp_1_fidelity)."""
    from scenarios.ocp.studies import PROJECT_MODEL_OPTIONS

    guess = vd_ocp_1.solve(intervals=30)
    m = vehicle.two_track(with_factors(car, {"tyres.peak": 1.05}))
    options = dataclasses.replace(PROJECT_MODEL_OPTIONS, max_iterations=200)
    result = ocp.solve(models.problem(m, vd_ocp_1.road(), 30, guess=guess), options)
    assert result.success, result.report()
    assert guess.manoeuvre_time_s < result.manoeuvre_time_s


def test_parametric_refuses_a_factor_of_no_axle_and_an_unknown_quantity(car):
    """A name without front./rear./tyres. would change nothing: refused in one line, as is a
    quantity the tyre does not vary (the tyre's own error)."""
    import tyre

    with pytest.raises(ocp.OCPError, match=r"factor 'peak'; expected front.Q, rear.Q or tyres.Q"):
        models.parametric("single_track", car, ["peak"], vd_ocp_1.road(), 3)
    with pytest.raises(tyre.TyreError, match="grip"):
        models.parametric("single_track", car, ["tyres.grip"], vd_ocp_1.road(), 3)


def test_lifted_nlp_refuses_other_parameter_values(car):
    """The Opti formulation holds the parameter values it was built with: solving it at other
    values is a one-line OCPError naming both (it used to solve the built values silently)."""
    problem = models.parametric("single_track", car, {"tyres.peak": 1.0}, vd_ocp_1.road(), 3)
    built = ocp.build(problem, ocp.SolverOptions(expand=False))
    with pytest.raises(ocp.OCPError, match=r"tyres.peak.*0.9.*built with.*1.0.*condensed=True"):
        ocp.solve(built, parameters={"tyres.peak": 0.9})


def test_a_solve_ending_on_non_finite_points_is_a_result_not_an_exception(car):
    """The two-track from the project models' constant guess (zero slip, wheel speeds vx/R)
    stops at IPOPT's Invalid_Number_Detected: the result says so, with no outputs, instead of
    the model's outputs raising on NaN states."""
    problem = models.problem(vehicle.two_track(car), vd_ocp_1.road(), 6,
                             transcription=CONDENSED)
    result = ocp.solve(problem, ocp.SolverOptions(evaluation="casadi", max_iterations=20))
    assert not result.success
    assert result.status == "Invalid_Number_Detected"
    assert not np.all(np.isfinite(result.states_points["vx_m_s"]))
    assert result.outputs == {}


def _spec(**sweep):
    data = {"sweep": {"name": "project", "scenario": "vd_ocp_1", **sweep},
            "parameter": [{"name": "tyres.peak", "values": [1.05]}]}
    return data


def test_sweep_spec_on_a_project_model():
    """model = single_track: the VD-OCP-1 car by default, N = 30 by default, tyre factors as
    parameters; the benchmark's own quantities are refused there, tyre factors on the benchmark
    model, and backend on either, each in one line naming the key."""
    spec = parse_spec(_spec(model="single_track"))
    assert (spec.model, spec.vehicle, spec.settings["N"]) == ("single_track", "vd_ocp_1_car", 30)
    assert parse_spec({"sweep": {"name": "b", "scenario": "vd_ocp_1"}, "parameter": [
        {"name": "friction_coefficient", "values": [1.0]}]}).model == "benchmark"
    with pytest.raises(ScenarioError, match="sweep.backend does not apply"):
        parse_spec(_spec(model="two_track", backend="numpy"))
    with pytest.raises(ScenarioError, match=r"parameter\[0\].name = 'tyres.peak' is not an NLP "
                                            r"parameter of vd_ocp_1"):
        parse_spec(_spec())
    bad = _spec(model="single_track")
    bad["parameter"] = [{"name": "friction_coefficient", "values": [1.0]}]
    with pytest.raises(ScenarioError, match="friction_coefficient"):
        parse_spec(bad)
    with pytest.raises(ScenarioError, match="sweep.model = 'bicycle'"):
        parse_spec(_spec(model="bicycle"))


def test_sweep_on_the_single_track_matches_a_direct_solve(tmp_path, car, reference):
    """One case through the sweep engine (the single track's parametric condensed NLP) gives
    the T of a direct solve of the model built with that tyre, from the same start, to 1e-9 s."""
    from scenarios.studies import sweep

    data = _spec(model="single_track")
    data["settings"] = {"N": 15}
    spec = parse_spec(data)
    table = sweep.run(spec, tmp_path / "out", workers=1, progress=False)
    assert list(table.columns["status"]) == ["ok"]
    direct = ocp.solve(models.problem(vehicle.single_track(with_factors(car, {"tyres.peak": 1.05})),
                                      vd_ocp_1.road(), 15, guess=reference,
                                      transcription=CONDENSED),
                       ocp.SolverOptions(evaluation="casadi"))
    assert direct.success
    assert table.columns["manoeuvre_time_s"][0] == pytest.approx(direct.manoeuvre_time_s,
                                                                 abs=1e-9)
    assert table.columns["neighbour_start"][0] == 0.0
