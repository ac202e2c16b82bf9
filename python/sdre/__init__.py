"""sdre: optimal regulation of nonlinear input-affine systems by the State-Dependent Riccati
Equation (SDRE) and its Integral-Reinforcement-Learning variant (IRL-SDRE).

The system x' = f(x) + g(x) u is written in state-dependent coefficient form f(x) = A(x) x,
g(x) = B(x); at every state the controller solves the algebraic Riccati equation

    A(x)'P + P A(x) - P B(x) R^-1 B(x)' P + Q = 0

and applies u = -K(x) x with K = R^-1 B' P.

    >>> import numpy as np, sdre
    >>> r = sdre.care(np.array([[0., 1.], [0., 0.]]), np.array([[0.], [1.]]), np.eye(2), np.eye(1))
    >>> str(r.status)
    'solved'
    >>> run = sdre.simulate(sdre.paper_scenario(), "sdre")
    >>> run.x.shape[1]
    2

Linear algebra: care, lqr, place. Models: Model (arrays and Python callables),
expression_model (expression strings), paper_model. Scenario files: load_scenario,
paper_scenario, run_scenario. Simulation: simulate, Run, simulation_options, simulation_option_keys. Many runs: sweep, SweepResult. Learning from data: learn, LearnResult. Statuses are enum.StrEnum classes
(CareStatus, RunStatus, ...): str(status) is the name the tool prints. Bad input raises ValueError
with the tool's message (DTypeError, also a TypeError, for an array of the wrong dtype).
"""

from ._sdre import (  # noqa: F401
    __version__,
    CareError,
    CareMethod,
    CareResult,
    CareStatus,
    ControlMode,
    CostStatus,
    DTypeError,
    Hold,
    Integrator,
    LearnResult,
    LearnStatus,
    LqrResult,
    Model,
    PlaceResult,
    PlaceStatus,
    Run,
    RunStatus,
    Scenario,
    SweepResult,
    care,
    expression_model,
    load_scenario,
    learn,
    lqr,
    paper_model,
    paper_scenario,
    place,
    run_scenario,
    simulate,
    simulation_option_keys,
    simulation_options,
    sweep,
)

__all__ = [
    "__version__", "CareError", "CareMethod", "CareResult", "CareStatus", "ControlMode", "CostStatus",
    "DTypeError", "Hold", "Integrator", "LearnResult", "LearnStatus", "LqrResult", "Model", "PlaceResult", "PlaceStatus", "Run",
    "RunStatus", "Scenario", "SweepResult", "care", "expression_model", "learn", "load_scenario", "lqr", "paper_model",
    "paper_scenario", "place", "run_scenario", "simulate", "simulation_option_keys",
    "simulation_options", "sweep",
]
