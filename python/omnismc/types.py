"""Typed views of a scenario's dicts (``Scenario.to_dict()`` and ``replace`` arguments), for
type checkers and editors. The scenario is defined in Rust (``src/scenario/``); a test checks
these against what the core writes. Units and defaults: see the Rust documentation of each
field, or ``docs/architecture.md``."""

from __future__ import annotations

import sys
from typing import Dict, List, Literal, Optional, Union

if sys.version_info >= (3, 11):
    from typing import TypedDict
else:  # pragma: no cover
    from typing_extensions import TypedDict

#: The controller presets (``omnismc.controller_names()``).
ControllerName = Literal[
    "asmc_rbf",
    "smc",
    "smc_no_model",
    "asmc_rbf_normalized",
    "super_twisting",
    "integral_smc",
    "terminal_smc",
    "nonsingular_terminal_smc",
    "fast_terminal_smc",
    "exponential_reaching_smc",
    "power_rate_smc",
    "eso_smc",
    "adaptive_gain_smc",
]
#: The paper's scenarios (``omnismc.scenario_names()``).
ScenarioName = Literal["nominal", "disturbance", "varying", "noise"]

Vec3 = List[float]


class RobotParamsDict(TypedDict, total=False):
    mass: float
    body_inertia: float
    wheel_distance: float
    drive_gain: float
    wheel_friction: float
    wheel_inertia: float
    wheel_radius: float


class DriftDict(TypedDict, total=False):
    target: RobotParamsDict
    start: float
    duration: float


class SinusoidDict(TypedDict, total=False):
    offset: Vec3
    amplitude: Vec3
    frequency: Vec3
    phase: Vec3


class DisturbanceDict(TypedDict, total=False):
    sinusoid: SinusoidDict


class NoiseDict(TypedDict, total=False):
    power: float
    sample_time: float


#: ``"sign"``, ``{"saturation": width}`` or ``{"tanh": width}`` (m/s, rad/s).
SwitchingValue = Union[str, Dict[str, float]]


# "lambda" is a Python keyword: the functional form gives the key.
SurfaceDict = TypedDict("SurfaceDict", {"lambda": Vec3, "eta": Vec3, "switching": SwitchingValue}, total=False)


class SmcDict(TypedDict, total=False):
    model: str


class AsmcRbfDict(TypedDict, total=False):
    learning_rate: Vec3
    momentum: float
    centers: List[List[float]]
    widths: List[float]
    initial_weights: List[List[float]]
    input_scale: Union[str, List[List[float]]]
    leakage: float
    weight_bound: Optional[float]
    adaptation_band: Optional[float]
    e_modification: float
    estimate_range: Optional[float]


LinearSurfaceDict = TypedDict("LinearSurfaceDict", {"lambda": Vec3}, total=False)
IntegralSurfaceDict = TypedDict(
    "IntegralSurfaceDict", {"lambda": Vec3, "k_i": Vec3, "integral_bound": Vec3}, total=False
)


class TerminalSurfaceDict(TypedDict, total=False):
    beta: Vec3
    power: float
    region: float


class NonsingularTerminalSurfaceDict(TypedDict, total=False):
    beta: Vec3
    power: float


class FastTerminalSurfaceDict(TypedDict, total=False):
    alpha: Vec3
    beta: Vec3
    power: float
    region: float


class FamilySurfaceDict(TypedDict, total=False):
    """One of the sliding-mode family's surfaces (``controller.sliding_mode.surface``)."""

    linear: LinearSurfaceDict
    integral: IntegralSurfaceDict
    terminal: TerminalSurfaceDict
    nonsingular_terminal: NonsingularTerminalSurfaceDict
    fast_terminal: FastTerminalSurfaceDict


class ConstantReachingDict(TypedDict, total=False):
    eta: Vec3
    switching: SwitchingValue


class ExponentialReachingDict(TypedDict, total=False):
    eta: Vec3
    k: Vec3
    switching: SwitchingValue


class PowerRateReachingDict(TypedDict, total=False):
    k: Vec3
    alpha: float


class SuperTwistingReachingDict(TypedDict, total=False):
    k1: Vec3
    k2: Vec3
    integrator_bound: Vec3


class ReachingDict(TypedDict, total=False):
    """One of the family's reaching laws (``controller.sliding_mode.reaching``)."""

    constant: ConstantReachingDict
    exponential: ExponentialReachingDict
    power_rate: PowerRateReachingDict
    super_twisting: SuperTwistingReachingDict


class EsoDict(TypedDict, total=False):
    bandwidth: Vec3


class AdaptiveGainDict(TypedDict, total=False):
    gamma: Vec3
    decay: Vec3
    band: float
    eta_min: Vec3
    eta_max: Vec3


class EstimatorDict(TypedDict, total=False):
    """The family's estimator as a table (or ``"none"`` / ``"nominal"``)."""

    eso: EsoDict
    adaptive_gain: AdaptiveGainDict


class SlidingModeDict(TypedDict, total=False):
    """The sliding-mode family (``controller.sliding_mode``): a surface, a reaching law and an
    estimator; the input limit is the scenario's ``input_limit``."""

    surface: FamilySurfaceDict
    reaching: ReachingDict
    estimator: Union[Literal["none", "nominal"], EstimatorDict]


class ControllerDict(TypedDict, total=False):
    smc: SmcDict
    asmc_rbf: AsmcRbfDict
    sliding_mode: SlidingModeDict


class CircleDict(TypedDict, total=False):
    radius: float
    frequency: float
    yaw_rate: float


class LineDict(TypedDict, total=False):
    start: Vec3
    velocity: Vec3


class FigureEightDict(TypedDict, total=False):
    width: float
    height: float
    frequency: float
    yaw_rate: float


class WaypointsDict(TypedDict, total=False):
    times: List[float]
    points: List[Vec3]


class SamplesDict(TypedDict, total=False):
    times: List[float]
    values: List[Vec3]


class ReferenceDict(TypedDict, total=False):
    circle: CircleDict
    line: LineDict
    figure_eight: FigureEightDict
    waypoints: WaypointsDict
    samples: SamplesDict


class MetricsSettingsDict(TypedDict, total=False):
    steady_state_from: float
    settling_band: float


class ScenarioDict(TypedDict, total=False):
    """Every field of a scenario (``Scenario.to_dict()``), its unit and default (the paper's
    nominal scenario with its ASMC-RBF). Defined in Rust, ``src/scenario/mod.rs``.

    - ``name``: for reports. Default ``"nominal"``.
    - ``dt``: integration step, s (> 0). Default 1e-4.
    - ``t_end``: duration, s (at least one step). Default 5.
    - ``control_period``: a whole multiple of ``dt``, s; the controller is sampled and held.
      Default 1e-4.
    - ``initial_state``: ``[x, y, φ, ẋ, ẏ, φ̇]`` (m, m, rad, m/s, m/s, rad/s), or None: at rest
      on the reference's start pose (default).
    - ``params``: the robot the controller believes in ([`RobotParamsDict`][omnismc.types.RobotParamsDict]). Table 1.
    - ``plant_params``: the true plant at t = 0. Table 1.
    - ``drift``: the true plant's parameters drifting to ``target`` over ``[start, start +
      duration]`` s ([`DriftDict`][omnismc.types.DriftDict]), or None (default).
    - ``disturbance``: ``{"sinusoid": {offset, amplitude, frequency, phase}}`` on the
      accelerations (m/s², rad/s²; Hz; rad), or None (default).
    - ``noise``: ``{power (m²·s), sample_time (s)}`` band-limited white noise on the measured
      pose, or None (default).
    - ``seed``: of the noise, in [0, 2⁶³). Default 0.
    - ``surface``: ``lambda`` (1/s), ``eta`` (m/s², rad/s²), ``switching`` (``"sign"``,
      ``{"saturation": w}``, ``{"tanh": w}``, w in m/s). Table 2.
    - ``controller``: a preset name or ``{"smc": {...}}`` / ``{"asmc_rbf": {...}}``
      ([`ControllerDict`][omnismc.types.ControllerDict]). The paper's ASMC-RBF.
    - ``reference``: ``{"circle" | "line" | "figure_eight" | "waypoints" | "samples": {...}}``
      ([`ReferenceDict`][omnismc.types.ReferenceDict]). The paper's circle (31).
    - ``metrics``: ``steady_state_from`` (s, default 2), ``settling_band`` (m, default 0.006).
    - ``record_every``: trace decimation (≥ 1). Default 10.
    - ``state_bound``: divergence bound on every state component, SI units. Default 1e6.
    - ``input_limit``: wheel input saturation (drive input units), or None (default).
    - ``rate_limit``: wheel input rate limit (per second), or None (default).
    - ``compute_delay``: software in the loop, s: each output takes effect this long after its
      sample (a whole multiple of ``dt``, at most ``control_period``), or None (default).
    - ``encoder_resolution``: wheel encoders of this many counts per revolution; the
      controller's velocities come from an observer on the counts. None (default): exact.
    - ``encoder_bandwidth``: that observer's bandwidth, rad/s, or None (default: 1000).
    - ``heading_wrap``: the measured yaw wrapped to (−π, π]. Default False.
    - ``pwm_resolution``: inputs quantised to ``input_limit / pwm_resolution``, or None.
    - ``sensor_dropout``: probability a sample's measurement is lost (NaN; the controller
      holds), or None (default).
    """

    name: str
    dt: float
    t_end: float
    control_period: float
    initial_state: Optional[List[float]]
    params: RobotParamsDict
    plant_params: RobotParamsDict
    drift: Optional[DriftDict]
    disturbance: Optional[DisturbanceDict]
    noise: Optional[NoiseDict]
    seed: int
    surface: SurfaceDict
    controller: Union[ControllerName, ControllerDict]
    reference: ReferenceDict
    metrics: MetricsSettingsDict
    record_every: int
    state_bound: float
    input_limit: Optional[float]
    rate_limit: Optional[float]
    compute_delay: Optional[float]
    encoder_resolution: Optional[int]
    encoder_bandwidth: Optional[float]
    heading_wrap: bool
    pwm_resolution: Optional[int]
    sensor_dropout: Optional[float]


__all__ = [name for name in dir() if name.endswith("Dict")] + [
    "Vec3",
    "SwitchingValue",
    "ControllerName",
    "ScenarioName",
]
