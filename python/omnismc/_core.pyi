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
    construction. The fields are those of a scenario's `params` table.

    Parameters
    ----------
    **fields : float
        The fields of `RobotParamsDict`; Table 1's values where
        not given: `mass` M 9.4 kg, `body_inertia` I_v 11.25 kg·m², `wheel_distance` L 0.178 m,
        `drive_gain` k 0.448, `wheel_friction` c 0.1889 kg·m²/s, `wheel_inertia` I_w 0.02108 kg·m²,
        `wheel_radius` r 0.0245 m.

    Raises
    ------
    ParameterError
        A field that is unknown, not a number or out of its range, naming it.

    Examples
    --------
    >>> import omnismc
    >>> p = omnismc.RobotParams(mass=12.0)
    >>> p.mass, p.wheel_radius
    (12.0, 0.0245)
    >>> omnismc.RobotParams(**p.to_dict()) == p
    True
    """
    def __new__(cls, **fields: Any) -> RobotParams: ...
    def __getattr__(self, name: str) -> float: ...
    def to_dict(self) -> RobotParamsDict:
        """Every field as a dict: `RobotParams(**p.to_dict()) == p`."""
    def coefficients(self) -> dict[str, float]:
        """The derived coefficients a1, a2, a2_body, a3, b1, b2."""
    def scaled(
        self, mass: Optional[float] = None, wheel_friction: Optional[float] = None, body_inertia: Optional[float] = None
    ) -> RobotParams:
        """The same robot with mass, wheel friction and body inertia multiplied by factors.

        Parameters
        ----------
        mass : float, optional
            The factor of the mass M (None: 1).
        wheel_friction : float, optional
            The factor of the wheel friction c (None: 1).
        body_inertia : float, optional
            The factor of the body inertia I_v (None: 1).

        Returns
        -------
        RobotParams
            The scaled parameters, validated.

        Raises
        ------
        ParameterError
            A factor that is not a real number (a str, a bool), naming it.

        Examples
        --------
        >>> import omnismc
        >>> round(omnismc.RobotParams().scaled(mass=1.3).mass, 6)
        12.22
        """
    def __reduce__(self) -> tuple[Any, tuple[RobotParamsDict]]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Plant:
    """The world-frame plant β̈ = A(φ̇) β̇ + B(φ) u + d, state [x, y, φ, ẋ, ẏ, φ̇] (m, m, rad,
    m/s, m/s, rad/s).

    Parameters
    ----------
    params : RobotParams or dict, optional
        The robot's parameters (a dict of `RobotParamsDict`'s
        fields); None: Table 1's.

    Raises
    ------
    ParameterError
        Parameters that are not valid, naming the field.

    Examples
    --------
    >>> import omnismc
    >>> plant = omnismc.Plant()
    >>> states = plant.integrate([0, 0, 0, 0, 0, 0], [1.0, 1.0, 1.0], 1e-3, 10)
    >>> states.shape
    (11, 6)
    """
    def __new__(cls, params: Optional[Union[RobotParams, RobotParamsDict]] = None) -> Plant: ...
    @property
    def params(self) -> RobotParams:
        """The robot parameters."""
    def derivative(
        self, state: _ArrayLike, u: _ArrayLike, disturbance: Optional[_ArrayLike] = None
    ) -> npt.NDArray[np.float64]:
        """The state derivative [ẋ, ẏ, φ̇, ẍ, ÿ, φ̈] at a state and input.

        Parameters
        ----------
        state : array_like, shape (6,)
            The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.
        u : array_like, shape (3,)
            The wheels' drive inputs (the model's input u, held constant).
        disturbance : array_like, shape (3,), optional
            The additive disturbance d on [ẍ, ÿ, φ̈] (m/s², m/s², rad/s²); None: zero.

        Returns
        -------
        numpy.ndarray, shape (6,)
            [ẋ, ẏ, φ̇, ẍ, ÿ, φ̈]: m/s, m/s, rad/s, m/s², m/s², rad/s².

        Raises
        ------
        ParameterError
            An argument of the wrong shape or not finite, naming it.
        """
    def matrices(self, state: _ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The model's matrices at a state: A(φ̇) with the true yaw rate, B(φ).

        Parameters
        ----------
        state : array_like, shape (6,)
            The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.

        Returns
        -------
        tuple of numpy.ndarray
            (A, B), each of shape (3, 3).

        Raises
        ------
        ParameterError
            An argument of the wrong shape or not finite, naming it.
        """
    def wheel_speeds(self, state: _ArrayLike) -> npt.NDArray[np.float64]:
        """The wheels' angular speeds at a state.

        Parameters
        ----------
        state : array_like, shape (6,)
            The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.

        Returns
        -------
        numpy.ndarray, shape (3,)
            The wheel angular speeds, rad/s.

        Raises
        ------
        ParameterError
            An argument of the wrong shape or not finite, naming it.
        """
    def kinetic_energy(self, state: _ArrayLike) -> float:
        """The kinetic energy of body and wheels at a state.

        Parameters
        ----------
        state : array_like, shape (6,)
            The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.

        Returns
        -------
        float
            The kinetic energy, J.

        Raises
        ------
        ParameterError
            An argument of the wrong shape or not finite, naming it.
        """
    def integrate(
        self,
        state: _ArrayLike,
        u: _ArrayLike,
        dt: float,
        steps: int,
        disturbance: Optional[_ArrayLike] = None,
    ) -> npt.NDArray[np.float64]:
        """RK4 integration with u (and the disturbance) held constant.

        Parameters
        ----------
        state : array_like, shape (6,)
            The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s. The start.
        u : array_like, shape (3,)
            The wheels' drive inputs (the model's input u, held constant).
        dt : float
            The RK4 step, s (> 0).
        steps : int
            The number of steps (≥ 0).
        disturbance : array_like, shape (3,), optional
            The additive disturbance d on [ẍ, ÿ, φ̈] (m/s², m/s², rad/s²); None: zero.

        Returns
        -------
        numpy.ndarray, shape (steps + 1, 6)
            The states, the start first.

        Raises
        ------
        ParameterError
            An argument of the wrong shape or not finite, naming it.
        """
    def simulate_segments(
        self,
        starts: Any,
        inputs: Any,
        times: Any,
        first: Any,
        lengths: Any,
        substeps: Optional[int] = None,
    ) -> npt.NDArray[np.float64]:
        """Many open-loop segments at once, each from its own start state, with the logged inputs held
        piecewise constant (zero-order hold): the output-error model of identification. The GIL is
        released while it runs; Ctrl-C stops a long call.

        Parameters
        ----------
        starts : array_like, shape (M, 6)
            Each segment's start state (m, m, rad, m/s, m/s, rad/s).
        inputs : array_like, shape (N, 3)
            `inputs[i]` is held over `[times[i], times[i+1])`.
        times : array_like, shape (N,)
            The samples' times, s, strictly increasing.
        first : array_like of int, shape (M,)
            Segment `j` starts at sample `first[j]`.
        lengths : array_like of int, shape (M,)
            Segment `j` covers `lengths[j]` samples (≥ 1, `first[j] + lengths[j] ≤ N`).
        substeps : int, optional
            RK4 steps of each sample interval (1 to 10 000).

        Returns
        -------
        numpy.ndarray, shape (Σ lengths, 6)
            The states at every segment's samples, segment after segment (the first row of a segment
            is its start).

        Raises
        ------
        ParameterError
            An invalid argument, naming it (and the entry).
        """

@final
class Scenario:
    """A closed-loop scenario: all settings of one run, validated (see
    `paper_scenario`). Each field is also an attribute. Every field, its
    unit and default: `ScenarioDict`; the rules of `replace`:
    docs/guide.md.

    Parameters
    ----------
    **fields
        The fields of `ScenarioDict`; missing ones take the paper's
        nominal values.

    Raises
    ------
    ParameterError
        A field that is unknown or invalid, naming its path (e.g. `surface.eta[1]`).

    Examples
    --------
    >>> import omnismc
    >>> s = omnismc.Scenario(t_end=2.0)
    >>> s.t_end, s.name
    (2.0, 'nominal')
    >>> omnismc.Scenario.from_toml(s.to_toml()) == s
    True
    """
    def __new__(cls, **fields: Any) -> Scenario: ...
    @staticmethod
    def paper(name: Optional[str] = None, controller: Optional[str] = None) -> Scenario:
        """One of the paper's scenarios with a controller preset.

        Parameters
        ----------
        name : str, optional
            One of `scenario_names`; None: `"nominal"`.
        controller : str, optional
            One of `controller_names`; None: `"asmc_rbf"`.

        Returns
        -------
        Scenario
            The paper's scenario.

        Raises
        ------
        ParameterError
            An unknown name or preset, naming the argument.

        Examples
        --------
        >>> import omnismc
        >>> omnismc.Scenario.paper("noise", "smc").name
        'noise'
        """
    @staticmethod
    def from_dict(fields: ScenarioDict) -> Scenario:
        """A scenario from a dict of fields.

        Parameters
        ----------
        fields : dict
            Fields of `ScenarioDict`; missing ones take their defaults.

        Returns
        -------
        Scenario
            The validated scenario: `Scenario.from_dict(s.to_dict()) == s`.

        Raises
        ------
        ParameterError
            A field that is unknown or invalid, naming its path.
        """
    @staticmethod
    def from_toml(text: str | bytes) -> Scenario:
        """A scenario from TOML text (the fields at the top level).

        Parameters
        ----------
        text : str or bytes
            The TOML text. A file with a `[sweep]` or `[tune]` table is read by
            `load_scenario`.

        Returns
        -------
        Scenario
            The validated scenario.

        Raises
        ------
        ParameterError
            Text that is not TOML, or a field that is unknown or invalid, naming it.
        """
    def replace(self, **overrides: Any) -> Scenario:
        """A copy with the given fields overridden, validated as a whole.

        The override rules: a dict merges into the current value, a new kind replaces it, None
        unsets.

        Parameters
        ----------
        **overrides
            Fields of `ScenarioDict` to override.

        Returns
        -------
        Scenario
            The new scenario (this one is unchanged).

        Raises
        ------
        ParameterError
            A field that is unknown or invalid, naming its path.

        Examples
        --------
        >>> import omnismc
        >>> s = omnismc.Scenario().replace(surface={"eta": [30, 30, 30]})
        >>> s.surface["eta"], s.surface["lambda"] == omnismc.Scenario().surface["lambda"]
        ([30.0, 30.0, 30.0], True)
        """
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
    when it is loaded: the copy continues bit for bit as the original would.

    Parameters
    ----------
    scenario : Scenario
        The scenario to advance.

    Raises
    ------
    ParameterError
        `scenario` is not a `Scenario`.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc._core import Stepper
    >>> stepper = Stepper(omnismc.paper_scenario(t_end=0.01))
    >>> while not stepper.done:
    ...     stepper.step(stepper.builtin())
    >>> round(stepper.time, 6), stepper.observe().shape
    (0.01, (9,))
    """
    def __new__(cls, scenario: Scenario) -> Stepper: ...
    def reset(self, seed: Optional[int] = None) -> None:
        """Back to the start.

        Parameters
        ----------
        seed : int, optional
            Re-seeds the sensor's random streams (noise, lost samples); None keeps the scenario's.

        Raises
        ------
        ParameterError
            A seed that is not a whole number in range, naming `seed`.
        """
    def step(self, u: _ArrayLike) -> None:
        """Holds `u` for one control period on the true plant and measures.

        Parameters
        ----------
        u : array_like, shape (3,)
            The wheels' drive inputs.

        Raises
        ------
        ParameterError
            `u` is not 3 numbers, naming it.
        DivergenceError
            The state left the finite region or the state bound, as a run's does.
        """
    def act(self, action: Any, bound: float, residual: bool = False) -> None:
        """An environment's step: the action clipped, plus the scenario's own controller's command when
        `residual`, held for one control period.

        Parameters
        ----------
        action : array_like, shape (3,)
            The wheels' drive inputs (±inf allowed; NaN refused naming `action`).
        bound : float
            The clip: the action is held within `[−bound, bound]` (≥ 0).
        residual : bool, default False
            Adds the scenario's own controller's command to the action.

        Raises
        ------
        ParameterError
            An action that is not 3 numbers or holds NaN, or a negative bound, naming it.
        DivergenceError
            The state left the finite region or the state bound, as a run's does.
        """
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
        """The reference pose at each of `times`.

        Parameters
        ----------
        times : sequence of float
            The times, s (a list, a 1-d array); anything else is refused naming it.

        Returns
        -------
        numpy.ndarray, shape (len(times), 3)
            The reference poses `[x_d, y_d, φ_d]`, m, m, rad.

        Raises
        ------
        ParameterError
            `times` is not a sequence of numbers.
        """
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
        scales other than 1), 3 the sliding-mode family."""
    @property
    def adaptation_len(self) -> int:
        """Values of the controller's adaptation state (0 for SMC; the family's internal state, 0
        to 12)."""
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
