# Type stubs of sdre (the compiled sdre._sdre re-exported by sdre/__init__.py), for editors.
import enum
from typing import Any, Callable, Iterator, Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
MatrixArg = Union[ArrayLike, Callable[[np.ndarray], ArrayLike]]

class DTypeError(TypeError, ValueError): ...
class CareError(RuntimeError): ...

class CareStatus(enum.StrEnum):
    NOT_RUN = "not_run"
    SOLVED = "solved"
    NOT_STABILIZABLE = "not_stabilizable"
    NOT_DETECTABLE = "not_detectable"
    IMAGINARY_AXIS_EIGENVALUES = "imaginary_axis_eigenvalues"
    ILL_CONDITIONED = "ill_conditioned"
    NO_STABILIZING_SOLUTION = "no_stabilizing_solution"
    RESIDUAL_TOO_LARGE = "residual_too_large"

class CareMethod(enum.StrEnum):
    AUTO = "auto"
    SCHUR = "schur"
    CLOSED_FORM = "closed_form"
    NEWTON = "newton"
    PENCIL = "pencil"

class PlaceStatus(enum.StrEnum):
    NOT_RUN = "not_run"
    PLACED = "placed"
    NOT_CONTROLLABLE = "not_controllable"
    INACCURATE = "inaccurate"

class RunStatus(enum.StrEnum):
    NOT_RUN = "not_run"
    REGULATED = "regulated"
    NOT_REGULATED = "not_regulated"
    DIVERGED = "diverged"
    TOLERANCE_NOT_MET = "tolerance_not_met"
    CONTROLLER_FAILED = "controller_failed"
    INTEGRATION_FAILED = "integration_failed"

class CostStatus(enum.StrEnum):
    NOT_RUN = "not_run"
    OK = "ok"
    IN_DOUBT = "in_doubt"
    SKIPPED = "skipped"
    DIVERGED = "diverged"
    UNAVAILABLE = "unavailable"

class ControlMode(enum.StrEnum):
    CONTINUOUS = "continuous"
    SAMPLED = "sampled"
    TRIGGERED = "triggered"

class Hold(enum.StrEnum):
    INPUT = "input"
    GAIN = "gain"

class Integrator(enum.StrEnum):
    ODE45 = "ode45"
    RK4 = "rk4"
    EULER = "euler"

class CareResult:
    """sdre.care's result; unpacks as python-control's care: X, L, G."""
    @property
    def status(self) -> CareStatus: ...
    @property
    def ok(self) -> bool: ...
    @property
    def P(self) -> np.ndarray | None: ...
    @property
    def K(self) -> np.ndarray | None: ...
    @property
    def eigenvalues(self) -> np.ndarray: ...
    @property
    def residual(self) -> float: ...
    @property
    def rcond(self) -> float: ...
    @property
    def closed_loop_abscissa(self) -> float: ...
    @property
    def refinement_steps(self) -> int: ...
    @property
    def method(self) -> CareMethod: ...
    @property
    def method_requested(self) -> CareMethod: ...
    @property
    def note(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def warning(self) -> str: ...
    def __bool__(self) -> bool: ...
    def __iter__(self) -> Iterator[np.ndarray]: ...

class LqrResult(CareResult):
    """sdre.lqr's result; unpacks as python-control's lqr: K, S, E."""

class PlaceResult:
    @property
    def status(self) -> PlaceStatus: ...
    @property
    def K(self) -> np.ndarray | None: ...
    @property
    def achieved(self) -> np.ndarray: ...
    max_pole_error: float
    controllability_measure: float
    message: str

def care(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, *, method: str = "auto", **options: Any) -> CareResult:
    """Solve A'P + PA - PBR^-1B'P + Q = 0 for the stabilizing P."""

def lqr(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, *, method: str = "auto", **options: Any) -> LqrResult:
    """The LQR gain of x' = Ax + Bu; unpacks as K, S, E."""

def place(A: ArrayLike, B: ArrayLike, poles: Sequence[complex]) -> PlaceResult:
    """K with eig(A - BK) = poles."""

class Model:
    """x' = A(x)x + B(x)u with cost x'Q(x)x + u'R(x)u; arrays or callables of x."""
    def __init__(self, states: int | Sequence[str], inputs: int | Sequence[str], A: MatrixArg, B: MatrixArg,
                 Q: MatrixArg, R: MatrixArg, *, f: Callable[[np.ndarray], ArrayLike] | None = None,
                 g: MatrixArg | None = None, name: str = "model", u_min: Sequence[float] | None = None,
                 u_max: Sequence[float] | None = None, state_labels: Sequence[str] | None = None,
                 input_labels: Sequence[str] | None = None) -> None: ...
    name: str
    num_states: int
    num_inputs: int
    @property
    def state_names(self) -> list[str]: ...
    @property
    def input_names(self) -> list[str]: ...
    @property
    def state_labels(self) -> list[str]: ...
    @property
    def input_labels(self) -> list[str]: ...
    @property
    def u_min(self) -> np.ndarray | None: ...
    @property
    def u_max(self) -> np.ndarray | None: ...
    def evaluate(self, x: ArrayLike, t: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...

def expression_model(states: Sequence[str], inputs: Sequence[str], A: Sequence[Sequence[str | float]],
                     B: Sequence[Sequence[str | float]], Q: Sequence[Sequence[str | float]],
                     R: Sequence[Sequence[str | float]], *, constants: Mapping[str, float] | None = None,
                     f: Sequence[str] | None = None, g: Sequence[Sequence[str | float]] | None = None,
                     name: str = "model", expressions: Mapping[str, str] | None = None,
                     time_varying: bool | None = None, u_min: Sequence[float] | None = None,
                     u_max: Sequence[float] | None = None, state_labels: Sequence[str] | None = None,
                     input_labels: Sequence[str] | None = None) -> Model: ...

def paper_model() -> Model: ...

class Scenario:
    name: str
    model: Model
    constants: dict[str, float]
    @property
    def controllers(self) -> list[str]: ...
    @property
    def x0(self) -> np.ndarray: ...
    @property
    def t_final(self) -> float: ...

def load_scenario(path: str) -> Scenario: ...
def paper_scenario() -> Scenario: ...

class Run:
    controller: str
    message: str
    cost: float
    cost_trapz: float
    cost_check: float
    cost_error_estimate: float
    t_end: float
    time_s: float
    warnings: list[str]
    @property
    def status(self) -> RunStatus: ...
    @property
    def cause(self) -> str: ...
    @property
    def control(self) -> ControlMode: ...
    @property
    def t(self) -> np.ndarray: ...
    @property
    def x(self) -> np.ndarray: ...
    @property
    def u(self) -> np.ndarray: ...
    @property
    def K(self) -> np.ndarray: ...
    @property
    def cost_status(self) -> CostStatus: ...
    @property
    def x_end(self) -> np.ndarray: ...
    @property
    def stats(self) -> dict[str, int]: ...
    @property
    def diagnostics(self) -> dict[str, float]: ...

def simulate(system: Model | Scenario, controller: str | Mapping[str, Any] = "sdre", **options: Any) -> Run:
    """Simulate the closed loop; options as the scenario file's [simulation] table."""

def simulation_options(system: Model | Scenario | None = None, **options: Any) -> dict[str, Any]:
    """The [simulation] options simulate would use, every key; ValueError as simulate gives."""

def simulation_option_keys() -> list[dict[str, Any]]:
    """The keys of [simulation]: name, flag, default, range, doc."""

def run_scenario(scenario: Scenario) -> list[Run]: ...

class SweepResult:
    axis_names: list[str]
    controllers: list[str]
    not_run: int
    wall_s: float
    threads: int
    @property
    def points(self) -> np.ndarray: ...
    @property
    def rows(self) -> dict[str, Any]: ...
    def csv(self) -> str: ...

def sweep(scenario: str | Scenario, axes: Mapping[str, tuple[float, float, int] | str] | None = None, *,
          seeds: tuple[int, int] | None = None, samples: int | None = None, sample_seed: int = 1,
          controllers: Sequence[str] | None = None, threads: int = 0, max_time: float = 0.0,
          max_points: int | None = None, force: bool = False) -> SweepResult:
    """Runs over a grid or samples of initial states and constants, and seeds, on all cores."""

class LearnStatus(enum.StrEnum):
    NOT_RUN = "not_run"
    CONVERGED = "converged"
    COMPLETED = "completed"
    STALLED = "stalled"
    MAX_ITERATIONS = "max_iterations"
    RANK_DEFICIENT = "rank_deficient"
    NOT_POSITIVE_DEFINITE = "not_positive_definite"
    NON_FINITE = "non_finite"

class LearnResult:
    iterations: int
    rank: int
    unknowns: int
    condition: float
    message: str
    @property
    def status(self) -> LearnStatus: ...
    @property
    def usable(self) -> bool: ...
    @property
    def P(self) -> np.ndarray | None: ...
    @property
    def K(self) -> np.ndarray | None: ...
    @property
    def history(self) -> list[tuple[int, float, float]]: ...
    warnings: list[str]
    @property
    def sampling(self) -> dict[str, Any]: ...

def learn(t: ArrayLike, x: ArrayLike, u: ArrayLike, *, Q: ArrayLike, R: ArrayLike, K0: ArrayLike,
          B: ArrayLike | None = None, interval: float = 0.01, quadrature: str = "trapezoid",
          tolerance: float = 1e-12, max_iterations: int = 50) -> LearnResult:
    """P, K learned from samples (B known, or model-free when B is None), as `sdre learn`."""
