"""Typed stubs of the Rust extension ``omnismc._core`` (checked by ``mypy.stubtest``)."""

from typing import Any, Callable, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

from .types import RobotParamsDict, ScenarioDict

_ArrayLike = Union[Sequence[float], npt.NDArray[np.float64]]

__all__ = [
    "_robot_params",
    "_sample_error",
    "_ERRORS",
    "RobotParams",
    "Plant",
    "Scenario",
    "ReferenceSample",
    "Stepper",
    "_FirmwareLoop",
    "simulate",
    "simulate_batch",
    "lanes_info",
    "feasibility",
    "controller_names",
    "scenario_names",
    "read_toml",
    "write_toml",
    "__version__",
    "LANES",
    "PRECISIONS",
    "LANES_ISAS",
    "ASMC_RBF_FIELDS",
]

__version__: str
#: Runs a group of SIMD lanes steps together.
LANES: int
#: The batch precisions: "exact", "fast", "f32", "one_by_one" ("scalar", its
#: name before 0.2, is still accepted).
PRECISIONS: list[str]
#: The lanes' instruction sets: "avx512", "avx2", "baseline".
LANES_ISAS: list[str]
#: The ASMC-RBF's settings table, in order (a scenario's ``controller.asmc_rbf``, the C API's
#: ``OmnismcAsmcRbfSettings``).
ASMC_RBF_FIELDS: list[str]
#: The names of the ``omnismc.errors`` classes the extension makes (``src/py/errors.rs``).
_ERRORS: list[str]

@final
class RobotParams:
    """Physical parameters of the robot (Table 1 where not given), SI units; validated on
    construction. The fields are those of a scenario's `params` table."""
    def __new__(cls, **fields: Any) -> RobotParams:
        """Fields of :class:`omnismc.types.RobotParamsDict`; Table 1 values where not given:
        M 9.4 kg, I_v 11.25 kg·m², L 0.178 m, k 0.448, c 0.1889 kg·m²/s, I_w 0.02108 kg·m²,
        r 0.0245 m."""
    def __getattr__(self, name: str) -> float: ...
    def to_dict(self) -> RobotParamsDict:
        """Every field as a dict: `RobotParams(**p.to_dict()) == p`."""
    def coefficients(self) -> dict[str, float]:
        """The derived coefficients a1, a2, a2_body, a3, b1, b2."""
    def scaled(
        self, mass: Optional[float] = None, wheel_friction: Optional[float] = None, body_inertia: Optional[float] = None
    ) -> RobotParams:
        """The same robot with mass, wheel friction and body inertia multiplied by factors.
        A factor that is not a real number (a str, a bool) is refused naming it; None is 1."""
    def __reduce__(self) -> tuple[Any, tuple[RobotParamsDict]]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Plant:
    """The world-frame plant β̈ = A(φ̇) β̇ + B(φ) u + d, state [x, y, φ, ẋ, ẏ, φ̇]."""
    def __new__(cls, params: Optional[Union[RobotParams, RobotParamsDict]] = None) -> Plant: ...
    @property
    def params(self) -> RobotParams:
        """The robot parameters."""
    def derivative(
        self, state: _ArrayLike, u: _ArrayLike, disturbance: Optional[_ArrayLike] = None
    ) -> npt.NDArray[np.float64]:
        """The state derivative [ẋ, ẏ, φ̇, ẍ, ÿ, φ̈], shape (6,)."""
    def matrices(self, state: _ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(A, B) at the state, each (3, 3): A(φ̇) with the true yaw rate, B(φ)."""
    def wheel_speeds(self, state: _ArrayLike) -> npt.NDArray[np.float64]:
        """Wheel angular speeds, rad/s, shape (3,)."""
    def kinetic_energy(self, state: _ArrayLike) -> float:
        """Kinetic energy of body and wheels, J."""
    def integrate(
        self,
        state: _ArrayLike,
        u: _ArrayLike,
        dt: float,
        steps: int,
        disturbance: Optional[_ArrayLike] = None,
    ) -> npt.NDArray[np.float64]:
        """RK4 with u (and the disturbance) held constant: shape (steps + 1, 6)."""
    def simulate_segments(
        self,
        starts: Any,
        inputs: Any,
        times: Any,
        first: Any,
        lengths: Any,
        substeps: Optional[int] = None,
    ) -> npt.NDArray[np.float64]: ...

@final
class Scenario:
    """A closed-loop scenario: all settings of one run, validated (see `omnismc.paper_scenario`).
    `Scenario(**fields)` builds one from its fields (missing ones take the paper's nominal
    values); each field is also an attribute. Every field, its unit and default:
    `help(omnismc.types.ScenarioDict)`; the rules of `replace`: `docs/guide.md`."""
    def __new__(cls, **fields: Any) -> Scenario:
        """Fields of :class:`omnismc.types.ScenarioDict`; missing ones take the paper's
        nominal values."""
    @staticmethod
    def paper(name: Optional[str] = None, controller: Optional[str] = None) -> Scenario:
        """One of the paper's scenarios (`scenario_names()`) with a controller preset
        (`controller_names()`)."""
    @staticmethod
    def from_dict(fields: ScenarioDict) -> Scenario:
        """A scenario from a dict of fields (missing ones take their defaults)."""
    @staticmethod
    def from_toml(text: str | bytes) -> Scenario:
        """A scenario from TOML text (the fields at the top level). A file with a `[sweep]` or
        `[tune]` table is read by `omnismc.files.load_scenario`."""
    def replace(self, **overrides: Any) -> Scenario:
        """A copy with the given fields overridden by the override rules (a dict merges into the
        current value, a new kind replaces it, None unsets), validated as a whole."""
    def to_dict(self) -> ScenarioDict:
        """Every field as plain data (None for unset optional fields): `Scenario(**s.to_dict()) == s`."""
    def to_toml(self) -> str:
        """The scenario as TOML text; `Scenario.from_toml` reads it back equal."""
    @property
    def start_state(self) -> list[float]:
        """The initial state `[x, y, φ, ẋ, ẏ, φ̇]` the run starts from."""
    @property
    def t_end(self) -> float:
        """`t_end`, s, as `to_dict()` gives it (read directly, without converting the scenario)."""
    @property
    def dt(self) -> float:
        """`dt`, s, as `to_dict()` gives it (read directly)."""
    @property
    def metrics(self) -> dict[str, Any]:
        """The metrics' settings, as `to_dict()` gives them (read directly)."""
    def input_ranges(self) -> list[list[float]]: ...
    @property
    def adaptation_names(self) -> list[str]:
        """The names of the rows of a result's `weights` (the controller's adaptation state):
        `["W", "V", "Z"]` for ASMC-RBF, the sliding-mode family's state vectors (`integral`,
        `twist_v`, `eso_z1`, `eso_z2`, `eta`: three values each, one per axis) for it, none for
        SMC."""
    @property
    def gain_paths(self) -> list[str]:
        """The paths of the controller's per-axis gains (`surface.lambda`, `surface.eta`, …; for the
        sliding-mode family its parts', e.g. `controller.sliding_mode.surface.integral.k_i`):
        the fields `omnismc.tuning.gain_space` spans."""
    @property
    def adaptation_columns(self) -> list[str]:
        """The names of the values of a result's `weights` row, in order: `W0` … `Z4` (net,
        neuron) for ASMC-RBF, `integral[0]` … `eta[2]` (vector, axis x, y, φ) for the
        sliding-mode family, none for SMC (a result's columns of the adaptation state)."""
    def __getattr__(self, name: str) -> Any: ...
    def __reduce__(self) -> tuple[Any, tuple[ScenarioDict]]: ...
    def __eq__(self, other: object, /) -> bool: ...

def _robot_params(fields: RobotParamsDict) -> RobotParams:
    """``RobotParams(**fields)``: what a pickled RobotParams is rebuilt with."""

def _sample_error(name: str) -> BaseException:
    """An instance of the ``omnismc.errors`` class ``name`` (one of ``_ERRORS``) made by the
    extension's constructor of it, with sample values: for the binding's error contract test."""

@final
class ReferenceSample:
    """One sample of the reference, as a user's controller sees it."""
    @property
    def position(self) -> npt.NDArray[np.float64]:
        """`β_d = [x_d, y_d, φ_d]`, m, m, rad."""
    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """`β̇_d`, m/s, m/s, rad/s."""
    @property
    def acceleration(self) -> npt.NDArray[np.float64]:
        """`β̈_d`, m/s², m/s², rad/s²."""

@final
class Stepper:
    """A scenario advanced one control period at a time: `step(u)` holds the wheel inputs `u` for
    one control period on the true plant (disturbance, actuator limits) and measures.

    It copies (`copy.copy`, `copy.deepcopy`) and pickles with its whole state: the plant, the
    controller, the sensor and its random streams, the time. A pickle holds the scenario, the
    seed of the last `reset` and every `step` and `builtin` since (25 bytes a step), replayed
    when it is loaded: the copy continues bit for bit as the original would."""
    def __new__(cls, scenario: Scenario) -> Stepper: ...
    def reset(self, seed: Optional[int] = None) -> None:
        """Back to the start; `seed` re-seeds the sensor's random streams (noise, lost samples)."""
    def step(self, u: _ArrayLike) -> None:
        """Holds `u` for one control period; raises `DivergenceError` as a run does."""
    def act(self, action: Any, bound: float, residual: bool = False) -> None:
        """An environment's step: `action` (3 numbers, ±inf allowed, NaN refused naming `action`)
        clipped to `[−bound, bound]`, plus the scenario's own controller's command when
        `residual`, held for one control period; raises `DivergenceError` as a run does."""
    def observe(self) -> npt.NDArray[np.float64]:
        """`[e, ė, β̇]` from the measurement: pose error (m, m, rad), its rate (m/s, m/s, rad/s)
        and the velocity (m/s, m/s, rad/s), shape (9,). A lost sample holds the last one
        (`lost` says so; zeros before any), so that every value is finite."""
    @property
    def lost(self) -> bool:
        """Whether this sample's measurement was lost (`sensor_dropout`): `observe()` holds the last."""
    def error(self) -> npt.NDArray[np.float64]:
        """The true pose error `β − β_d` now, shape (3,); the heading's modulo 2π, in (−π, π], as
        a run's `error` takes it."""
    def builtin(self) -> npt.NDArray[np.float64]:
        """The scenario's own controller's command now (its adaptation advances)."""
    def reference_path(self, times: _ArrayLike) -> npt.NDArray[np.float64]:
        """The reference pose `[x_d, y_d, φ_d]` at each of `times` (s), shape (len(times), 3).
        `times` is a sequence of numbers (a list, a 1-d array); anything else is refused naming it."""
    def __copy__(self) -> Stepper: ...
    def __deepcopy__(self, memo: Any) -> Stepper: ...
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __setstate__(self, state: Any) -> None: ...
    @property
    def input(self) -> npt.NDArray[np.float64]:
        """The input in force (after the actuator limits)."""
    @property
    def state(self) -> npt.NDArray[np.float64]:
        """The true state `[x, y, φ, ẋ, ẏ, φ̇]` now."""
    @property
    def time(self) -> float:
        """The time now, s."""
    @property
    def done(self) -> bool:
        """Whether the scenario's `t_end` is reached."""

@final
class _FirmwareLoop:
    """The host's side of a PIL run: see the module documentation."""
    def __new__(cls, scenario: Scenario) -> _FirmwareLoop: ...
    @property
    def kind(self) -> int:
        """The protocol's controller kind: 0 SMC, 1 ASMC-RBF, 2 the normalised ASMC-RBF (input
        scales other than 1)."""
    @property
    def adaptation_len(self) -> int:
        """Values of the controller's adaptation state (0 for SMC)."""
    def sample(self) -> bytes:
        """This control period's SAMPLE payload (68 bytes: t s, the measured state, the reference
        position, velocity and acceleration, the period s; each rounded to `f32`)."""
    def host_update(self, payload: bytes) -> tuple[bytes, int]:
        """The host's `f32` controller on a SAMPLE payload: `(u bytes (3 f32), status)`, the
        status as the C API's (`0` ok, `4` held last)."""
    def step(self, u: bytes) -> None:
        """Holds the target's output `u` (3 f32 as little-endian bytes) for one control period on
        the true plant (actuator limits, delay) and measures; raises `DivergenceError` as a run
        does."""
    @property
    def time(self) -> float:
        """The time now, s."""
    @property
    def done(self) -> bool:
        """Whether the scenario's `t_end` is reached."""
    @property
    def steady_state_error(self) -> float:
        """`max(|e_x|, |e_y|)` of the true state, sampled each control period over the metrics'
        steady-state window so far, m (NaN before the window opens)."""

#: The result dict: the trace arrays, "metrics", "failure" and "precision" ("f64": a single run).
def simulate(
    scenario: Scenario,
    trace: bool = True,
    progress: Optional[Callable[[int, int], Any]] = None,
    controller: Any = None,
    reference: Optional[Callable[[float], Any]] = None,
) -> dict[str, Any]: ...

#: Each result dict, as ``simulate``'s, has "precision": the floating-point type the run ran
#: in, "f64" or "f32" (every run of a precision="f32" batch; a scenario the f32 lanes cannot
#: run is refused at ``precision``), and "lanes_isa" (None when it ran alone).
def simulate_batch(
    scenarios: Sequence[Scenario],
    threads: Optional[int] = None,
    trace: bool = True,
    precision: Optional[str] = None,
    lanes_isa: Optional[str] = None,
) -> list[dict[str, Any]]: ...
def lanes_info() -> dict[str, Any]: ...
def feasibility(scenario: Scenario) -> dict[str, Optional[float]]: ...
def controller_names() -> list[str]: ...
def scenario_names() -> list[str]: ...
def read_toml(text: str, extra: list[str] = ...) -> tuple[Scenario, dict[str, Any]]: ...
def write_toml(scenario: Scenario, extra: dict[str, Any]) -> str: ...
