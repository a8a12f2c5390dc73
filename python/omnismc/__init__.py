"""omnismc: adaptive sliding-mode control with RBF networks for a three-wheeled omnidirectional
robot, on a Rust core.

>>> import omnismc
>>> result = omnismc.simulate(omnismc.paper_scenario("asmc_rbf", t_end=1.0))
>>> result.metrics.settling_time < 0.3
True
"""

from . import logs
from . import plotting as plotting  # there after `import omnismc`, as after r.plot() it was before
from ._api import (
    Metrics,
    SimResult,
    controller_names,
    feasibility,
    paper_scenario,
    scenario_names,
    simulate,
    simulate_metrics,
)
from ._batch import lanes_info, simulate_batch
from ._core import Plant, RobotParams, Scenario, __version__
from ._extras import MissingExtraError
from ._pil import PilResult, pil
from .benchmark import CompareResult, compare, compare_budget
from .errors import (
    BoundWarning,
    DivergenceError,
    DroppedMessagesWarning,
    FeasibilityWarning,
    FitWarning,
    OmnismcError,
    ParameterError,
    ShortRunWarning,
    SimulationError,
    SweepError,
)
from .export import export_c, export_rust
from .identify import Identification, identify
from .montecarlo import MonteCarloResult, monte_carlo
from .studies import PaperReport, RobustnessReport, robustness_study, validate_paper
from .tuning import TuneResult, tune

__all__ = [
    "Plant",
    "RobotParams",
    "Scenario",
    "Metrics",
    "SimResult",
    "PaperReport",
    "paper_scenario",
    "simulate",
    "simulate_metrics",
    "simulate_batch",
    "lanes_info",
    "monte_carlo",
    "MonteCarloResult",
    "robustness_study",
    "tune",
    "TuneResult",
    "compare",
    "compare_budget",
    "CompareResult",
    "RobustnessReport",
    "validate_paper",
    "controller_names",
    "scenario_names",
    "OmnismcError",
    "ParameterError",
    "SimulationError",
    "DivergenceError",
    "SweepError",
    "FeasibilityWarning",
    "BoundWarning",
    "ShortRunWarning",
    "DroppedMessagesWarning",
    "FitWarning",
    "MissingExtraError",
    "feasibility",
    "logs",
    "identify",
    "Identification",
    "pil",
    "PilResult",
    "export_c",
    "export_rust",
    "__version__",
]
