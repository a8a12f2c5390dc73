"""Scenarios, runs and metrics: the Python face of the Rust core."""

from __future__ import annotations

import copyreg
from dataclasses import dataclass, fields
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core
import warnings

from .errors import DivergenceError, FeasibilityWarning, ParameterError

Scenario = _core.Scenario
RobotParams = _core.RobotParams

PARAM_FIELDS = ("mass", "body_inertia", "wheel_distance", "drive_gain", "wheel_friction", "wheel_inertia",
                "wheel_radius")


def _robot_params(kwargs: Dict[str, float]) -> RobotParams:
    return RobotParams(**kwargs)


def _scenario(fields_: Dict[str, Any]) -> Scenario:
    return Scenario.paper().replace(**fields_)


# Pickling (for process pools and dask workers): by value, through the validated constructors.
copyreg.pickle(RobotParams, lambda p: (_robot_params, ({f: getattr(p, f) for f in PARAM_FIELDS},)))
copyreg.pickle(Scenario, lambda s: (_scenario, (s.to_dict(),)))


def paper_scenario(controller: str = "asmc_rbf", scenario: str = "nominal", **overrides: Any) -> Scenario:
    """One of the paper's scenarios, with fields overridden.

    ``controller``: one of :func:`controller_names` (``"asmc_rbf"``, ``"smc"`` with the nominal
    model, ``"smc_no_model"``). ``scenario``: one of :func:`scenario_names` (``"nominal"``,
    ``"disturbance"``, ``"varying"``, ``"noise"``). Overrides: any of
    :func:`omnismc._core.scenario_fields`, e.g. ``t_end``, ``dt``, ``control_period``,
    ``initial_state``, ``params`` (the controller's model), ``plant_params`` (the true plant),
    ``disturbance``, ``noise_power``, ``seed``. Invalid values raise
    :class:`omnismc.ParameterError`.
    """
    return _core.Scenario.paper(scenario, controller).replace(**overrides)


def controller_names() -> list[str]:
    """The controller names :func:`paper_scenario` accepts."""
    return list(_core.controller_names())


def scenario_names() -> list[str]:
    """The paper's scenario names."""
    return list(_core.scenario_names())


@dataclass(frozen=True)
class Metrics:
    """Performance of one run. Errors are the true ``e = β − β_d`` (not the measured one), in
    m, m, rad; per-axis tuples are ``(x, y, φ)``; integrals are rectangle sums over every
    integration step ``dt`` (the trace's decimation does not matter)."""

    settling_time: float
    """First time after which ``max(|e_x|, |e_y|)`` stays inside ``settling_band`` (default
    6 mm, 2 % of the radius), s; 0 if it never leaves, ``inf`` if outside at the end."""
    steady_state_error: float
    """``max(|e_x|, |e_y|)`` over ``t ≥ steady_state_from`` (default 2 s), m: the paper's
    "steady-state error"."""
    steady_state_yaw_error: float
    """``max |e_φ|`` over ``t ≥ steady_state_from``, rad."""
    overshoot_percent: float
    """Peak of ``max(|e_x|, |e_y|)`` over the run relative to the reference amplitude
    ``max(|x_d|, |y_d|)``, in %. The paper does not define overshoot for tracking."""
    iae: Tuple[float, float, float]
    """``∫ |eᵢ| dt`` per axis."""
    ise: Tuple[float, float, float]
    """``∫ eᵢ² dt`` per axis."""
    itae: Tuple[float, float, float]
    """``∫ t |eᵢ| dt`` per axis."""
    rmse: Tuple[float, float, float]
    """Root-mean-square error over the run, per axis."""
    steady_state_rmse: Tuple[float, float, float]
    """Root-mean-square error over ``t ≥ steady_state_from``, per axis."""
    sliding_max: Tuple[float, float, float]
    """``max |Sᵢ|`` over ``t ≥ steady_state_from``, per axis (m/s, m/s, rad/s)."""
    sliding_rms: Tuple[float, float, float]
    """RMS of ``Sᵢ`` over ``t ≥ steady_state_from``, per axis."""
    control_energy: float
    """``∫ uᵀu dt`` (input units² · s)."""
    max_control: float
    """``max |uᵢ|`` over the run."""
    chattering: float
    """Total variation of the input per second, ``Σₖ ‖u_k − u_{k−1}‖₁ / t_end`` over control
    samples (input units / s): large for sign switching, small for a boundary layer."""
    duration: float
    """Time covered, s."""
    samples: int
    """Integration steps seen, including the initial state."""

    @classmethod
    def _from_dict(cls, d: Dict[str, Any]) -> "Metrics":
        kw = {f.name: tuple(d[f.name]) if isinstance(d[f.name], list) else d[f.name] for f in fields(cls)}
        return cls(**kw)


@dataclass(frozen=True)
class SimResult:
    """A closed-loop run: arrays of N recorded instants (every ``record_every``-th step and the
    last) and the metrics over every step."""

    scenario: Scenario
    t: np.ndarray
    """Time, s, (N,)."""
    state: np.ndarray
    """True state ``[x, y, φ, ẋ, ẏ, φ̇]``, (N, 6)."""
    reference: np.ndarray
    """Reference ``β_d = [x_d, y_d, φ_d]``, (N, 3)."""
    error: np.ndarray
    """True tracking error ``β − β_d``, (N, 3)."""
    control: np.ndarray
    """Wheel inputs in force, (N, 3)."""
    sliding: np.ndarray
    """Sliding variable ``S = ė + Λe`` at the latest control sample, (N, 3)."""
    estimate: np.ndarray
    """Model estimate ``[f1, f2, f3]`` (≈ a1, a2, a3), (N, 3)."""
    weights: np.ndarray
    """RBF output weights ``[W, V, Z]`` after each sample, (N, 3, 5); zero for SMC."""
    metrics: Metrics


def feasibility(scenario: Scenario) -> Dict[str, Optional[float]]:
    """What the reference needs of the actuators against the scenario's limits:
    ``peak_input`` and ``peak_rate`` of the feed-forward ``u_ff = B(φ_d)⁻¹(β̈_d − A β̇_d)`` on the
    controller's model, ``input_limit``, ``rate_limit`` and ``margin`` (the smallest
    limit / need ratio; None without limits). A scenario whose limits are below the need is
    refused with :class:`omnismc.ParameterError` when it is built."""
    need = dict(_core.feasibility(scenario))
    ratios = []
    if scenario.input_limit is not None:
        ratios.append(scenario.input_limit / max(need["peak_input"], 1e-300))
    if scenario.rate_limit is not None:
        ratios.append(scenario.rate_limit / max(need["peak_rate"], 1e-300))
    return {**need, "input_limit": scenario.input_limit, "rate_limit": scenario.rate_limit,
            "margin": min(ratios) if ratios else None}


def _warn_if_tight(scenario: Scenario) -> None:
    if not isinstance(scenario, Scenario):
        raise ParameterError(f"invalid scenario: expected omnismc.Scenario, got {scenario!r}")
    if scenario.input_limit is None and scenario.rate_limit is None:
        return
    f = feasibility(scenario)
    if f["margin"] is not None and f["margin"] < 1.25:
        warnings.warn(f"the reference needs {1 / f['margin']:.0%} of an actuator limit (peak feed-forward "
                      f"input {f['peak_input']:.3g}, rate {f['peak_rate']:.3g}/s): little is left for feedback",
                      FeasibilityWarning, stacklevel=3)


def _raise_failure(raw: Dict[str, Any], result: Optional[SimResult], index: Optional[int] = None) -> None:
    err = raw["failure"]
    if err is not None:
        where = "" if index is None else f"scenario {index}: "
        raise DivergenceError(
            where + err["message"], time=err.get("time", float("nan")), step=err.get("step", -1),
            state=err.get("state"), result=result,
        )


def _result(scenario: Scenario, raw: Dict[str, Any]) -> SimResult:
    arrays = {k: raw[k] for k in ("t", "state", "reference", "error", "control", "sliding", "estimate", "weights")}
    return SimResult(scenario=scenario, metrics=Metrics._from_dict(raw["metrics"]), **arrays)


def simulate(scenario: Scenario, *, record_every: int | None = None) -> SimResult:
    """Runs ``scenario`` in the Rust core with the GIL released.

    ``record_every`` overrides the scenario's trace decimation. A diverging run raises
    :class:`omnismc.DivergenceError` carrying ``time``, ``state`` and the partial ``result``.
    """
    _warn_if_tight(scenario)
    if record_every is not None:
        scenario = scenario.replace(record_every=record_every)
    raw = _core.simulate(scenario)
    result = _result(scenario, raw)
    _raise_failure(raw, result)
    return result


def simulate_metrics(scenario: Scenario) -> Metrics:
    """The metrics of a run without its trace (about 300 bytes a run in Rust)."""
    raw = _core.simulate(scenario, trace=False)
    _raise_failure(raw, None)
    return Metrics._from_dict(raw["metrics"])


def simulate_batch(scenarios: Sequence[Scenario], threads: Optional[int] = None, *,
                   trace: bool = True) -> List[SimResult]:
    """Runs ``scenarios`` in parallel in Rust (rayon, GIL released), results in input order,
    bit-identical to running each with :func:`simulate` whatever ``threads`` is (None: one
    thread per core). ``trace=False`` keeps only the metrics (the arrays are then empty).
    The first diverging scenario raises :class:`omnismc.DivergenceError` naming its index."""
    if isinstance(scenarios, (str, bytes, Scenario)):
        raise ParameterError(f"invalid scenarios: expected a sequence of omnismc.Scenario, got {scenarios!r}")
    try:
        scenarios = list(scenarios)
    except TypeError:
        raise ParameterError(f"invalid scenarios: expected a sequence of omnismc.Scenario, got {scenarios!r}") from None
    raws = _core.simulate_batch(scenarios, threads, trace)
    results = [_result(s, raw) for s, raw in zip(scenarios, raws)]
    for i, (raw, result) in enumerate(zip(raws, results)):
        _raise_failure(raw, result, i)
    return results
