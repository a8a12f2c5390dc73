"""Scenarios, runs and metrics: the Python face of the Rust core. Scenario fields are defined
once, in Rust (``src/scenario/``); nothing here lists them."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from .errors import DivergenceError, ParameterError

Scenario = _core.Scenario
RobotParams = _core.RobotParams


def paper_scenario(controller: Union[str, Dict[str, Any]] = "asmc_rbf", scenario: str = "nominal",
                   **overrides: Any) -> Scenario:
    """One of the paper's scenarios, with fields overridden.

    ``controller``: a preset of :func:`controller_names` (``"asmc_rbf"``, ``"smc"`` with the
    nominal model, ``"smc_no_model"``, ``"asmc_rbf_normalized"``) or a controller table such as
    ``{"asmc_rbf": {"learning_rate": [1, 1, 1]}}`` (merged into the paper's ASMC-RBF).
    ``scenario``: one of :func:`scenario_names`. ``overrides``: any scenario field (see
    ``Scenario.to_dict()``), e.g. ``t_end``, ``plant_params``, ``surface={"eta": [30, 30, 30]}``,
    ``reference={"line": {...}}``, applied by the override rules of ``Scenario.replace``.
    Invalid values raise :class:`omnismc.ParameterError` naming the field.
    """
    if isinstance(controller, str):
        return _core.Scenario.paper(scenario, controller).replace(**overrides)
    return _core.Scenario.paper(scenario).replace(controller=controller, **overrides)


def controller_names() -> List[str]:
    """The controller presets :func:`paper_scenario` accepts."""
    return list(_core.controller_names())


def scenario_names() -> List[str]:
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
    iae: tuple
    """``∫ |eᵢ| dt`` per axis."""
    ise: tuple
    """``∫ eᵢ² dt`` per axis."""
    itae: tuple
    """``∫ t |eᵢ| dt`` per axis."""
    rmse: tuple
    """Root-mean-square error over the run, per axis."""
    steady_state_rmse: tuple
    """Root-mean-square error over ``t ≥ steady_state_from``, per axis."""
    sliding_max: tuple
    """``max |Sᵢ|`` over ``t ≥ steady_state_from``, per axis (m/s, m/s, rad/s)."""
    sliding_rms: tuple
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
        return cls(**{f.name: tuple(d[f.name]) if isinstance(d[f.name], list) else d[f.name] for f in fields(cls)})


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
    """The controller's adaptation state after each sample: for ASMC-RBF the output weights
    ``[W, V, Z]``, (N, 3, 5); (N, 0) for SMC, which does not adapt."""
    metrics: Metrics
    failure: Optional[DivergenceError] = None
    """Why the run stopped early (only with ``simulate_batch(..., raise_on_divergence=False)``)."""


def feasibility(scenario: Scenario) -> Dict[str, Optional[float]]:
    """What the reference needs of the actuators against the scenario's limits:
    ``peak_input`` and ``peak_rate`` of the feed-forward ``u_ff = B(φ_d)⁻¹(β̈_d − A β̇_d)`` on the
    controller's model, ``input_limit``, ``rate_limit`` and ``margin`` (the smallest
    limit / need ratio; None without limits). A scenario whose limits are below the need is
    refused with :class:`omnismc.ParameterError` when it is built; a margin under 1.25 warns
    with :class:`omnismc.FeasibilityWarning` when it runs."""
    return dict(_core.feasibility(scenario))


def _result(scenario: Scenario, raw: Dict[str, Any]) -> SimResult:
    failure = raw["failure"]
    arrays = {k: raw[k] for k in ("t", "state", "reference", "error", "control", "sliding", "estimate", "weights")}
    result = SimResult(scenario=scenario, metrics=Metrics._from_dict(raw["metrics"]), failure=failure, **arrays)
    if failure is not None:
        failure.result = result
    return result


def simulate(scenario: Scenario, *, record_every: Optional[int] = None) -> SimResult:
    """Runs ``scenario`` in the Rust core with the GIL released.

    ``record_every`` overrides the scenario's trace decimation. A diverging run raises
    :class:`omnismc.DivergenceError` carrying ``time``, ``state``, ``component`` and the
    partial ``result``.
    """
    if record_every is not None:
        scenario = scenario.replace(record_every=record_every)
    result = _result(scenario, _core.simulate(scenario))
    if result.failure is not None:
        raise result.failure
    return result


def simulate_metrics(scenario: Scenario) -> Metrics:
    """The metrics of a run without its trace (about 300 bytes a run in Rust)."""
    result = _result(scenario, _core.simulate(scenario, trace=False))
    if result.failure is not None:
        raise result.failure
    return result.metrics


def simulate_batch(scenarios: Sequence[Scenario], threads: Optional[int] = None, *, trace: bool = True,
                   raise_on_divergence: bool = True) -> List[SimResult]:
    """Runs ``scenarios`` in parallel in Rust (rayon, GIL released), results in input order,
    bit-identical to running each with :func:`simulate` whatever ``threads`` is (None: one
    thread per core). ``trace=False`` keeps only the metrics (the arrays are then empty).
    The first diverging scenario raises its :class:`omnismc.DivergenceError` (the message names
    its index); with ``raise_on_divergence=False`` it comes back with ``failure`` set."""
    if not isinstance(scenarios, (str, bytes, Scenario)):
        try:
            scenarios = list(scenarios)
        except TypeError:
            pass  # the core refuses it, naming the argument
    raws = _core.simulate_batch(scenarios, threads, trace)
    results = [_result(s, raw) for s, raw in zip(scenarios, raws)]
    if raise_on_divergence:
        for i, r in enumerate(results):
            if r.failure is not None:
                r.failure.args = (f"scenario {i}: {r.failure.args[0]}",)
                raise r.failure
    return results


__all__ = ["Scenario", "RobotParams", "paper_scenario", "controller_names", "scenario_names", "Metrics",
           "SimResult", "feasibility", "simulate", "simulate_metrics", "simulate_batch", "ParameterError"]
