"""Condensed collocation (scenarios.ocp.condensed) and the OCP sweep (scenarios.ocp.studies.sweep).

What could be false: the condensed NLP (collocation states eliminated by Newton per interval) is
the same discretisation as the lifted Opti NLP, so both must reach the same T and J; its
hand-assembled derivatives (implicit-function theorem) must match finite differences of its own
g and f; the optimum must satisfy the benchmark's constraints when re-simulated with an adaptive
integrator; one build with mu as an NLP parameter must give, per value, what a rebuilt NLP gives;
a warm start from a solution must stay there; a resumed sweep must not solve finished values.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from scenarios import ocp
from scenarios.ocp import condensed, studies, vd_ocp_1
from scenarios.ocp.transcription import _scales, collocation_coefficients

CONDENSED = ocp.Transcription(condensed=True)


@pytest.fixture(scope="module")
def pair():
    """VD-OCP-1 at N = 30: lifted (Opti, IPOPT) and condensed (IPOPT with callbacks)."""
    lifted = vd_ocp_1.solve(intervals=30)
    built = ocp.build(vd_ocp_1.problem(intervals=30, transcription=CONDENSED))
    return lifted, built, ocp.solve(built)


def test_condensed_reaches_the_lifted_optimum(pair):
    lifted, built, result = pair
    assert lifted.success and result.success, (lifted.report(), result.report())
    assert result.manoeuvre_time_s == pytest.approx(lifted.manoeuvre_time_s, abs=1e-7)
    assert result.objective_s == pytest.approx(lifted.objective_s, abs=1e-7)
    # 8 variables per interval (6 states + 2 controls) and the final state, not 26
    assert result.n_variables == 30 * 8 + 6
    for name in lifted.states:
        np.testing.assert_allclose(result.states[name], lifted.states[name],
                                   atol=1e-4 * (1 + np.abs(lifted.states[name]).max()))
    # the collocation states, recovered by Newton, are those of the lifted NLP
    for name in lifted.states_points:
        np.testing.assert_allclose(result.states_points[name], lifted.states_points[name],
                                   atol=1e-4 * (1 + np.abs(lifted.states_points[name]).max()))
    assert result.constraint_violation < 1e-6
    assert result.transcription.endswith("/condensed")


def test_condensed_optimum_holds_on_a_fine_resimulation():
    """N = 150 as the benchmark: adaptive DOP853 on the optimal piecewise-constant controls
    reproduces T within 1e-5 s (section 6: 2e-6), the friction ellipses and the power limit (the
    model's own normalised path values) hold on a fine grid within 1e-3, the lane within 1 cm;
    T is the benchmark's 6.1239 s."""
    result = ocp.solve(vd_ocp_1.problem(intervals=150, transcription=CONDENSED))
    assert result.success, result.report()
    assert result.manoeuvre_time_s == pytest.approx(vd_ocp_1.REFERENCE_TIME_S, rel=5e-4)
    model = vd_ocp_1.model()
    states, time_s = ocp.simulate_controls(result, model, rtol=1e-10, atol=1e-10)
    assert time_s[-1] == pytest.approx(result.manoeuvre_time_s, abs=1e-5)
    from scipy.integrate import solve_ivp

    tau = collocation_coefficients(3, "legendre")[0][1:]
    at_points, between, lane = 0.0, 0.0, 0.0
    for k in range(len(result.s_m) - 1):
        u = [float(result.controls[n][k]) for n in model.control_names]
        kap = float(result.curvature_1_m[k])

        def fun(s, z, u=u, kap=kap):
            return model.spatial_derivatives(list(z), u, kap)[0]

        s0, h = result.s_m[k], result.s_m[k + 1] - result.s_m[k]
        grid = np.sort(np.concatenate([s0 + h * tau, np.linspace(s0, s0 + h, 8)]))
        sol = solve_ivp(fun, (s0, s0 + h), states[:, k], method="DOP853", t_eval=grid,
                        rtol=1e-10, atol=1e-10)
        values = np.array(model.path_values(sol.y, np.array(u)[:, None] * np.ones_like(sol.y[0])))
        collocation = np.isin(grid, s0 + h * tau)
        at_points = max(at_points, float(values[:, collocation].max()))
        between = max(between, float(values.max()))
        lane = max(lane, float(np.abs(sol.y[3]).max()))
    # at the collocation points, where the NLP imposes them, within the integration error;
    # between them the exact flow may exceed them by O(h) (about 1 % at h = 1 m)
    assert at_points <= 1.0 + 1e-4
    assert between <= 1.02
    assert lane <= 3.0 + 0.01


def _off_solution_point(seed):
    """The condensed NLP of VD-OCP-1 at N = 6 and a point that is not a solution (a steady
    corner at 22 m/s, perturbed by 5 %); the random generator that perturbed it."""
    problem = vd_ocp_1.problem(intervals=6, transcription=CONDENSED)
    xs, us = _scales(problem)
    mesh, curvature = problem.road.mesh(6)
    nlp = condensed.Condensed(problem, xs, us, mesh, curvature,
                              collocation_coefficients(3, "legendre"))
    rng = np.random.default_rng(seed)
    v = np.tile(np.array([22.0, 0.3, 0.2, 1.0, 0.05, 0.04, 0.3, 1500.0])
                / np.concatenate([xs, us]), 6)
    v = np.concatenate([v, np.array([22.0, 0.3, 0.2, 1.0, 0.05, 0.04]) / xs])
    return nlp, v * (1.0 + 0.05 * rng.normal(size=v.size)), rng


def test_condensed_derivatives_match_finite_differences():
    """jac_g, grad_f and hess_lag of the condensed NLP against central differences of its own
    g, f and gradients, at a point that is not a solution and with arbitrary multipliers."""
    nlp, v, rng = _off_solution_point(seed=1)
    theta = np.zeros(0)
    lam = rng.normal(size=nlp.n_con)
    sigma = 0.7
    step = 1e-6
    J = np.zeros((nlp.n_con, nlp.n_var))
    H = np.zeros((nlp.n_var, nlp.n_var))
    grad = nlp.grad_f(v.copy(), theta)

    def lagrangian_gradient(w):
        jac = np.array(ca_dense(nlp.jac_sparsity, nlp.jac_g(w, theta)))
        return sigma * nlp.grad_f(w, theta) + jac.T @ lam

    fd_grad = np.zeros(nlp.n_var)
    for i in range(nlp.n_var):
        e = np.zeros(nlp.n_var)
        e[i] = step
        J[:, i] = (nlp.g(v + e, theta) - nlp.g(v - e, theta)) / (2 * step)
        fd_grad[i] = (nlp.f(v + e, theta) - nlp.f(v - e, theta)) / (2 * step)
        H[:, i] = (lagrangian_gradient(v + e) - lagrangian_gradient(v - e)) / (2 * step)
    jac = np.array(ca_dense(nlp.jac_sparsity, nlp.jac_g(v, theta)))
    np.testing.assert_allclose(jac, J, atol=1e-5 * np.abs(J).max())
    np.testing.assert_allclose(grad, fd_grad, atol=1e-6 * np.abs(fd_grad).max())
    upper = np.array(ca_dense(nlp.hess_sparsity, nlp.hess_lag(v, theta, sigma, lam)))
    hess = np.triu(upper) + np.triu(upper, 1).T
    np.testing.assert_allclose(hess, 0.5 * (H + H.T), atol=1e-4 * np.abs(H).max())


def test_newton_start_is_the_tangent_prediction_of_the_collocation_states():
    """z_w of the first-order function (the next point's Newton start z_last + z_w (W - W_last))
    against central differences of z(W) solved by Newton from the Euler guess; the prediction
    for a step eps dW is then O(eps^2) from the solution, where the last point's z is O(eps)."""
    nlp, v, rng = _off_solution_point(seed=4)
    theta = np.zeros(0)
    nlp.grad_f(v, theta)                       # derivatives at v: z_w kept for the prediction
    W, th = nlp._stage_inputs(v, theta)
    dW = 0.01 * rng.normal(size=W.shape)
    step = 1e-5
    plus = nlp._newton(W + step * dW, th, None)
    minus = nlp._newton(W - step * dW, th, None)
    tangent = np.einsum("kij,kj->ki", nlp._last_zw, dW)
    np.testing.assert_allclose(tangent, (plus - minus) / (2 * step),
                               atol=1e-6 * np.abs(tangent).max())
    for eps in (1e-2, 1e-3):
        solved = nlp._newton(W + eps * dW, th, None)
        previous = np.abs(solved - nlp._last_z).max()
        predicted = np.abs(solved - nlp._predicted(W + eps * dW)).max()
        assert predicted < 10 * eps * previous, (eps, predicted, previous)


def ca_dense(sparsity, values):
    import casadi as ca

    return ca.DM(sparsity, values).full()


def test_compiled_and_casadi_evaluations_agree():
    problem = vd_ocp_1.problem(intervals=6, transcription=CONDENSED)
    xs, us = _scales(problem)
    mesh, curvature = problem.road.mesh(6)
    args = (problem, xs, us, mesh, curvature, collocation_coefficients(3, "legendre"))
    from vehicle.compiled import find_compiler
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    a = condensed.Condensed(*args, evaluation="compiled")
    b = condensed.Condensed(*args, evaluation="casadi")
    assert a.evaluation == "compiled" and b.evaluation == "casadi"
    rng = np.random.default_rng(2)
    for name in a.functions:
        stages = 0.5 + 0.1 * rng.normal(size=(6, a.functions[name].n_in))
        # libmvec's vector atan/tan against libm's: a few units in the last place, which the
        # symbolic inverse of R_z at these random (not collocation) stages amplifies to ~1e-12
        np.testing.assert_allclose(a.functions[name](stages), b.functions[name](stages),
                                   rtol=1e-10, atol=1e-10, err_msg=name)


def test_one_build_with_mu_as_parameter_equals_rebuilt_problems():
    """mu as an NLP parameter of one condensed build: the same T as the lifted NLP built for
    each value; a warm start from a solution stays at it (no iteration, same T)."""
    built = ocp.build(vd_ocp_1.problem(intervals=30, transcription=CONDENSED,
                                       parameters=("friction_coefficient",)))
    for mu in (0.8, 1.1):
        result = ocp.solve(built, parameters={"friction_coefficient": mu})
        reference = vd_ocp_1.solve(vd_ocp_1.Parameters(friction_coefficient=mu), intervals=30)
        assert result.success and reference.success
        assert result.manoeuvre_time_s == pytest.approx(reference.manoeuvre_time_s, abs=1e-7)
        assert result.parameters == {"friction_coefficient": mu}
        # outputs are evaluated at this solve's mu: the front friction utilisation <= 1
        assert result.outputs["friction_utilisation_front"].max() <= 1.0 + 1e-6
        again = ocp.solve(built, parameters={"friction_coefficient": mu}, start=result)
        assert again.success and again.iterations <= 2
        assert again.manoeuvre_time_s == pytest.approx(result.manoeuvre_time_s, abs=1e-9)


def test_sweep_writes_rows_as_it_goes_and_resumes(tmp_path):
    out = tmp_path / "sweep.csv"
    lines = []
    rows = studies.sweep("friction_coefficient", [1.0, 0.9], intervals=30, start="cold",
                         progress=lines.append, out=out)
    assert [r["value"] for r in rows] == [0.9, 1.0]            # sorted
    assert len(lines) == 2 and "friction_coefficient = 0.9" in lines[0]
    with open(out, newline="") as handle:
        written = list(csv.DictReader(handle))
    assert [float(r["value"]) for r in written] == [0.9, 1.0]
    assert all(r["success"] == "True" for r in written)
    # cold starts: each T is that of an independent cold solve
    reference = vd_ocp_1.solve(vd_ocp_1.Parameters(friction_coefficient=0.9), intervals=30)
    assert float(written[0]["manoeuvre_time_s"]) == pytest.approx(reference.manoeuvre_time_s,
                                                                  abs=1e-7)
    # resume: the finished values are read back, only the new one is solved
    lines.clear()
    rows = studies.sweep("friction_coefficient", [0.9, 1.0, 1.1], intervals=30, start="cold",
                         progress=lines.append, out=out)
    assert len(lines) == 1 and "= 1.1" in lines[0]
    assert len(rows) == 3 and isinstance(rows[0]["manoeuvre_time_s"], float)
    with open(out, newline="") as handle:
        assert len(list(csv.DictReader(handle))) == 3


def test_parallel_sweep_equals_the_serial_one(tmp_path):
    """Two processes, each its own build and a contiguous run of the values, write one CSV and
    give the serial cold-start answers."""
    values = [0.85, 0.9, 0.95, 1.0]
    serial = studies.sweep("friction_coefficient", values, intervals=30, start="cold")
    out = tmp_path / "parallel.csv"
    parallel = studies.sweep("friction_coefficient", values, intervals=30, start="cold",
                             out=out, workers=2)
    assert [r["value"] for r in parallel] == values
    for a, b in zip(serial, parallel):
        assert b["manoeuvre_time_s"] == pytest.approx(a["manoeuvre_time_s"], abs=1e-9)
    with open(out, newline="") as handle:
        assert sorted(float(r["value"]) for r in csv.DictReader(handle)) == values


def test_neighbour_start_is_a_solution_of_the_same_problem():
    """A neighbour start may end in another local minimum of this multimodal corner, but it is a
    solution of the same NLP: feasible, and no worse than the cold start by more than the
    spread of local minima measured here (0.1 %)."""
    cold = studies.sweep("friction_coefficient", [0.95, 1.0], intervals=30, start="cold")
    warm = studies.sweep("friction_coefficient", [0.95, 1.0], intervals=30, start="neighbour")
    assert [r["start"] for r in warm] == ["cold", "neighbour"]
    for c, w in zip(cold, warm):
        assert w["success"] and w["max_constraint_violation_ratio"] < 1e-6
        assert w["manoeuvre_time_s"] == pytest.approx(c["manoeuvre_time_s"], rel=1e-3)


def test_bad_sweep_and_condensed_input_names_the_value():
    with pytest.raises(ocp.OCPError, match="sweep parameter"):
        studies.sweep("mass", [1.0])
    with pytest.raises(ocp.OCPError, match="friction_coefficient"):
        studies.sweep("friction_coefficient", [-1.0])
    with pytest.raises(ocp.OCPError, match="condensed"):
        ocp.Transcription("multiple_shooting", condensed=True)
    with pytest.raises(ocp.OCPError, match="IPOPT"):
        ocp.build(vd_ocp_1.problem(intervals=6, transcription=CONDENSED),
                  ocp.SolverOptions(solver="fatrop"))
    with pytest.raises(ocp.OCPError, match="parameter_values"):
        problem = vd_ocp_1.problem(intervals=6, parameters=("friction_coefficient",))
        ocp.build(ocp.Problem(**{**problem.__dict__, "parameter_values": {}}))


def test_solve_refuses_an_unknown_parameter_name_before_solving():
    from scenarios.ocp import studies
    built = studies._built_for(6, ("friction_coefficient",))
    with pytest.raises(ocp.OCPError, match="unknown \\['mu'\\]"):
        ocp.solve(built, parameters={"mu": 1.0})
