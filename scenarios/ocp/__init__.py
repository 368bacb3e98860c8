"""Optimal control on the project's vehicle models (CasADi Opti, IPOPT or FATROP).

``scenarios.ocp`` itself offers the problem statement (``scenarios.ocp.problem``: road,
curvilinear model, transcription, problem, solver options) and its transcription into an NLP
(``scenarios.ocp.transcription``: build, solve, result, checks), so
``from scenarios import ocp; ocp.solve(ocp.Problem(...))`` works; ``condensed`` is the
transcription with the collocation states eliminated per interval (``Transcription(condensed=
True)``: 8 NLP variables per interval for VD-OCP-1, compiled interval functions, NLP parameters
for sweeps). ``models`` holds the vehicle
models written for optimal control, ``vd_ocp_1`` the benchmark, ``braking``, ``studies``,
``fidelity`` the problems and studies built on it, ``plots`` their figures.
"""

from scenarios.ocp.problem import (SOLVERS, CurvilinearModel, OCPError, PathConstraint,
                                   Problem, Road, SolverOptions, Transcription)
from scenarios.ocp.transcription import (Built, OCPResult, build, collocation_coefficients,
                                         simulate_controls, simulated_guess, solve, with_guess)

__all__ = ["SOLVERS", "CurvilinearModel", "OCPError", "PathConstraint", "Problem", "Road",
           "SolverOptions", "Transcription", "Built", "OCPResult", "build",
           "collocation_coefficients", "simulate_controls", "simulated_guess", "solve",
           "with_guess"]
