"""Scenarios, runs and metrics: the Python face of the Rust core. Scenario fields are defined
once, in Rust (``src/scenario/``); nothing here lists them."""

from __future__ import annotations

import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from . import _core
from ._args import flag
from ._extras import optional
from ._results import METRIC_UNITS as METRIC_UNITS
from ._results import Axes as Axes
from ._results import Metrics, SimResult
from .errors import ParameterError, ShortRunWarning, user_stacklevel

Scenario = _core.Scenario
RobotParams = _core.RobotParams


#: The robot's parameters in the core's order (``RobotParams.to_dict()``'s): the one list of
#: their names for the exports, identification and tests.
ROBOT_FIELDS: Tuple[str, ...] = tuple(RobotParams().to_dict())


def paper_scenario(
    controller: Union[str, Dict[str, Any]] = "asmc_rbf", scenario: str = "nominal", **overrides: Any
) -> Scenario:
    """One of the paper's scenarios, with fields overridden.

    Parameters
    ----------
    controller : str or dict, default "asmc_rbf"
        A preset of [`controller_names`][omnismc.controller_names] (``"asmc_rbf"``, ``"smc"``
        with the nominal model, ``"smc_no_model"``, ``"asmc_rbf_normalized"``, or one of the
        sliding-mode family's: ``"super_twisting"``, ``"integral_smc"``, ``"terminal_smc"``,
        ``"nonsingular_terminal_smc"``, ``"fast_terminal_smc"``, ``"exponential_reaching_smc"``,
        ``"power_rate_smc"``, ``"eso_smc"``, ``"adaptive_gain_smc"``), or a controller table such
        as ``{"asmc_rbf": {"learning_rate": [1, 1, 1]}}`` (merged into the paper's ASMC-RBF) or
        ``{"sliding_mode": {"surface": {...}, "reaching": {...}, "estimator": ...}}``.
    scenario : str, default "nominal"
        One of [`scenario_names`][omnismc.scenario_names].
    **overrides
        Any scenario field (see ``Scenario.to_dict()``), e.g. ``t_end`` (s), ``plant_params``,
        ``surface={"eta": [30, 30, 30]}``, ``reference={"line": {...}}``, applied by the
        override rules of [`Scenario.replace`][omnismc.Scenario.replace].

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ParameterError
        An unknown preset or scenario, or an invalid field value, naming the field.

    Examples
    --------
    >>> import omnismc
    >>> s = omnismc.paper_scenario("smc", "disturbance", t_end=2.0)
    >>> s.name, s.t_end
    ('disturbance', 2.0)
    """
    if isinstance(controller, str):
        return _core.Scenario.paper(scenario, controller).replace(**overrides)
    return _core.Scenario.paper(scenario).replace(controller=controller, **overrides)


def controller_names() -> List[str]:
    """The controller presets [`paper_scenario`][omnismc.paper_scenario] accepts.

    Returns
    -------
    list of str
        The presets' names, the paper's first.

    Examples
    --------
    >>> import omnismc
    >>> omnismc.controller_names()[:3]
    ['asmc_rbf', 'smc', 'smc_no_model']
    """
    return list(_core.controller_names())


def scenario_names() -> List[str]:
    """The paper's scenario names.

    Returns
    -------
    list of str
        The names [`paper_scenario`][omnismc.paper_scenario] accepts as ``scenario``.

    Examples
    --------
    >>> import omnismc
    >>> omnismc.scenario_names()
    ['nominal', 'disturbance', 'varying', 'noise']
    """
    return list(_core.scenario_names())


def feasibility(scenario: Scenario) -> Dict[str, Optional[float]]:
    """What the reference needs of the actuators against the scenario's limits.

    A scenario whose limits are below the need is refused with
    [`ParameterError`][omnismc.errors.ParameterError] when it is built; a margin under 1.25 warns
    with [`FeasibilityWarning`][omnismc.errors.FeasibilityWarning] when it runs.

    Parameters
    ----------
    scenario : Scenario
        The scenario whose reference and actuator limits are compared.

    Returns
    -------
    dict of str to float or None
        ``peak_input`` and ``peak_rate`` of the feed-forward ``u_ff = B(φ_d)⁻¹(β̈_d − A β̇_d)``
        on the controller's model (input units, input units/s), ``input_limit``, ``rate_limit``
        and ``margin`` (the smallest limit / need ratio; None without limits), and the same
        figures on the true plant (``plant_peak_input``, ``plant_peak_rate``, ``plant_margin``).

    Raises
    ------
    ParameterError
        ``scenario`` is not a [`Scenario`][omnismc.Scenario].

    Examples
    --------
    >>> import omnismc
    >>> need = omnismc.feasibility(omnismc.paper_scenario())
    >>> need["peak_input"] > 0, need["margin"] is None
    (True, True)
    """
    return dict(_core.feasibility(scenario))


def _result(scenario: Scenario, raw: Dict[str, Any]) -> SimResult:
    failure = raw["failure"]
    arrays = {
        k: raw[k] for k in ("t", "state", "reference", "measured", "error", "control", "sliding", "estimate", "weights")
    }
    metrics = Metrics._from_dict(raw["metrics"])
    result = SimResult(
        scenario=scenario,
        metrics=metrics,
        failure=failure,
        lanes_isa=raw.get("lanes_isa"),
        precision=raw["precision"],
        **arrays,
    )
    if failure is not None:
        failure.result = result
    return result


#: The cost of one closed-loop step of the paper's ASMC-RBF in the Rust core, s: an estimate,
#: from the step's time on docs/benchmarks.md ("One closed loop"), to size chunks and to decide
#: on progress bars.
STEP_COST = 250e-9
#: A run estimated longer than this shows a progress bar when ``progress=True``, s.
PROGRESS_AFTER = 2.0


def _bar(scenario: Scenario, progress: bool) -> Any:
    """A tqdm bar for a long run (None for a short one, or without tqdm)."""
    steps = round(scenario.t_end / scenario.dt)
    if not progress or steps * STEP_COST < PROGRESS_AFTER:
        return None
    tqdm = optional("progress", "tqdm.auto", "the progress bar")
    if tqdm is None:
        return None
    return tqdm.tqdm(total=steps, unit="step", unit_scale=True, desc=scenario.name)


def _run(scenario: Scenario, trace: bool, progress: bool, controller: Any = None, reference: Any = None) -> SimResult:
    if not isinstance(scenario, Scenario):
        _core.simulate(scenario)  # raises the ParameterError naming the argument
    user = controller is not None or reference is not None
    bar = None if user else _bar(scenario, progress)
    try:
        update = None if bar is None else (lambda done, total: bar.update(done - bar.n))
        raw = _core.simulate(scenario, trace, update, controller, reference)
    except BaseException as e:
        # The user's own exception, unchanged, with the run up to it attached.
        partial = getattr(e, "omnismc_partial", None)
        if partial is not None:
            delattr(e, "omnismc_partial")
            e.result = _result(scenario, partial)  # type: ignore[attr-defined]
        raise
    finally:
        if bar is not None:
            bar.close()
    result = _result(scenario, raw)
    if result.failure is not None:
        raise result.failure
    return result


def _short_runs(scenarios: Sequence[Any]) -> List[int]:
    """The indices of the scenarios that end before their steady-state window."""
    return [i for i, s in enumerate(scenarios) if isinstance(s, Scenario) and s.t_end < s.metrics["steady_state_from"]]


def _warn_short(scenarios: Sequence[Any]) -> None:
    """A ``ShortRunWarning`` at the user's line when a scenario's ``t_end`` does not
    reach its steady-state window (its ``steady_state_*`` and ``sliding_*`` metrics will be NaN)."""
    short = _short_runs(scenarios)
    if not short:
        return
    s = scenarios[short[0]]
    which = (
        "" if len(scenarios) == 1 else f"{len(short)} of {len(scenarios)} scenarios (the first: scenario {short[0]}): "
    )
    warnings.warn(
        f"{which}t_end = {s.t_end:g} s ends before the steady-state window (metrics.steady_state_from = "
        f"{s.metrics['steady_state_from']:g} s): the steady_state_* and sliding_* metrics will be NaN; "
        "lengthen t_end or move metrics.steady_state_from",
        ShortRunWarning,
        stacklevel=user_stacklevel(),
    )


def simulate(
    scenario: Scenario,
    *,
    controller: Any = None,
    reference: Any = None,
    record_every: Optional[int] = None,
    progress: bool = False,
) -> SimResult:
    """Runs ``scenario`` in the Rust core with the GIL released.

    Ctrl-C stops it within about 20 ms (``KeyboardInterrupt``). A Python ``controller`` or
    ``reference`` runs with the GIL held (each call is Python); an exception it raises
    propagates unchanged, with the run up to it as its ``result``.

    Parameters
    ----------
    scenario : Scenario
        The run's settings (see [`paper_scenario`][omnismc.paper_scenario]).
    controller : callable or object, optional
        Your own, in place of the scenario's: ``fn(t, state, reference) -> u`` (3 wheel
        inputs), or an object with ``update(t, state, reference, period) -> u`` and ``reset()``
        (called before the run). ``state`` is the measured ``[x, y, φ, ẋ, ẏ, φ̇]`` (m, m, rad,
        m/s, m/s, rad/s; numpy), ``reference`` has ``.position``, ``.velocity``,
        ``.acceleration`` (numpy, 3 each), ``period`` is the control period, s. It is sampled
        every ``control_period`` and held, like the built-in controllers, against the Rust plant
        with the scenario's disturbance, noise, actuator limits and metrics (the sliding
        variable from the scenario's ``surface``).
    reference : callable, optional
        Your own, in place of the scenario's: ``fn(t) -> (position, velocity, acceleration)``,
        3 numbers each (m, m, rad and their rates); the actuator limits are checked against it.
    record_every : int, optional
        Overrides the scenario's trace decimation: every ``record_every``-th step is recorded.
    progress : bool, default False
        Shows a tqdm bar for a run estimated over 2 s.

    Returns
    -------
    SimResult
        The trace and its [`Metrics`][omnismc.Metrics].

    Raises
    ------
    ParameterError
        An argument that is not what it should be, naming it.
    DivergenceError
        The run diverged; it carries ``time``, ``state``, ``component`` and the partial
        ``result``.
    MemoryError
        The trace does not fit in memory (the message names its size).

    Warns
    -----
    ShortRunWarning
        ``t_end`` ends before the steady-state window (``metrics.steady_state_from``): the
        ``steady_state_*`` and ``sliding_*`` metrics are then NaN.

    Examples
    --------
    >>> import omnismc
    >>> result = omnismc.simulate(omnismc.paper_scenario("asmc_rbf", t_end=3.0))
    >>> result.state.shape[1], result.metrics.steady_state_error < 1e-3
    (6, True)

    Your own controller in place of the scenario's (here one that does nothing):

    >>> idle = omnismc.simulate(omnismc.paper_scenario(t_end=3.0), controller=lambda t, x, ref: [0.0, 0.0, 0.0])
    >>> idle.metrics.steady_state_error > 0.1
    True
    """
    progress = flag("progress", progress)
    if record_every is not None:
        scenario = scenario.replace(record_every=record_every)
    _warn_short([scenario])
    return _run(scenario, True, progress, controller, reference)


def simulate_metrics(
    scenario: Scenario, *, controller: Any = None, reference: Any = None, progress: bool = False
) -> Metrics:
    """The metrics of a run without its trace (about 300 bytes a run in Rust).

    Parameters
    ----------
    scenario : Scenario
        The run's settings.
    controller : callable or object, optional
        As for [`simulate`][omnismc.simulate].
    reference : callable, optional
        As for [`simulate`][omnismc.simulate].
    progress : bool, default False
        Shows a tqdm bar for a run estimated over 2 s.

    Returns
    -------
    Metrics
        The same figures as ``simulate(scenario).metrics``.

    Raises
    ------
    ParameterError
        An argument that is not what it should be, naming it.
    DivergenceError
        The run diverged.

    Examples
    --------
    >>> import omnismc
    >>> m = omnismc.simulate_metrics(omnismc.paper_scenario(t_end=3.0))
    >>> m.steady_state_error < 1e-3
    True
    """
    progress = flag("progress", progress)
    _warn_short([scenario])
    return _run(scenario, False, progress, controller, reference).metrics


__all__ = [
    "Scenario",
    "RobotParams",
    "paper_scenario",
    "controller_names",
    "scenario_names",
    "Metrics",
    "METRIC_UNITS",
    "SimResult",
    "STEP_COST",
    "feasibility",
    "simulate",
    "simulate_metrics",
    "ParameterError",
]
