"""Typed stubs of the Rust extension ``omnismc._core`` (checked by ``mypy.stubtest``)."""

from typing import Any, Callable, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

from .types import RobotParamsDict, ScenarioDict

_ArrayLike = Union[Sequence[float], npt.NDArray[np.float64]]

__all__ = [
    "RobotParams",
    "Plant",
    "Scenario",
    "ReferenceSample",
    "simulate",
    "simulate_batch",
    "feasibility",
    "controller_names",
    "scenario_names",
    "read_toml",
    "write_toml",
    "__version__",
]

__version__: str

@final
class RobotParams:
    def __new__(cls, **fields: Any) -> RobotParams:
        """Fields of :class:`omnismc.types.RobotParamsDict`; Table 1 values where not given:
        M 9.4 kg, I_v 11.25 kg·m², L 0.178 m, k 0.448, c 0.1889 kg·m²/s, I_w 0.02108 kg·m²,
        r 0.0245 m."""
    def __getattr__(self, name: str) -> float: ...
    def to_dict(self) -> RobotParamsDict: ...
    def coefficients(self) -> dict[str, float]: ...
    def scaled(self, mass: float = 1.0, wheel_friction: float = 1.0, body_inertia: float = 1.0) -> RobotParams: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], RobotParamsDict]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Plant:
    def __new__(cls, params: Optional[Union[RobotParams, RobotParamsDict]] = None) -> Plant: ...
    @property
    def params(self) -> RobotParams: ...
    def derivative(
        self, state: _ArrayLike, u: _ArrayLike, disturbance: Optional[_ArrayLike] = None
    ) -> npt.NDArray[np.float64]: ...
    def matrices(self, state: _ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def wheel_speeds(self, state: _ArrayLike) -> npt.NDArray[np.float64]: ...
    def kinetic_energy(self, state: _ArrayLike) -> float: ...
    def integrate(
        self,
        state: _ArrayLike,
        u: _ArrayLike,
        dt: float,
        steps: int,
        disturbance: Optional[_ArrayLike] = None,
    ) -> npt.NDArray[np.float64]: ...

@final
class Scenario:
    def __new__(cls, **fields: Any) -> Scenario:
        """Fields of :class:`omnismc.types.ScenarioDict`; missing ones take the paper's
        nominal values."""
    @staticmethod
    def paper(name: Optional[str] = None, controller: Optional[str] = None) -> Scenario:
        """None: "nominal" and "asmc_rbf"."""
    @staticmethod
    def from_dict(fields: ScenarioDict) -> Scenario: ...
    @staticmethod
    def from_toml(text: str) -> Scenario: ...
    def replace(self, **overrides: Any) -> Scenario: ...
    def to_dict(self) -> ScenarioDict: ...
    def to_toml(self) -> str: ...
    @property
    def start_state(self) -> list[float]: ...
    def __getattr__(self, name: str) -> Any: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], ScenarioDict]: ...
    def __eq__(self, other: object, /) -> bool: ...  # type: ignore[override]

@final
class ReferenceSample:
    @property
    def position(self) -> npt.NDArray[np.float64]: ...
    @property
    def velocity(self) -> npt.NDArray[np.float64]: ...
    @property
    def acceleration(self) -> npt.NDArray[np.float64]: ...

def simulate(
    scenario: Scenario,
    trace: bool = True,
    progress: Optional[Callable[[int, int], Any]] = None,
    controller: Any = None,
    reference: Optional[Callable[[float], Any]] = None,
) -> dict[str, Any]: ...
def simulate_batch(
    scenarios: Sequence[Scenario], threads: Optional[int] = None, trace: bool = True
) -> list[dict[str, Any]]: ...
def feasibility(scenario: Scenario) -> dict[str, Optional[float]]: ...
def controller_names() -> list[str]: ...
def scenario_names() -> list[str]: ...
def read_toml(text: str, extra: list[str] = ...) -> tuple[Scenario, dict[str, Any]]: ...
def write_toml(scenario: Scenario, extra: dict[str, Any]) -> str: ...
