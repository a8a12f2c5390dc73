"""Scenarios, runs and metrics: the Python face of the Rust core. Scenario fields are defined
once, in Rust (``src/scenario/``); nothing here lists them."""

from __future__ import annotations

import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, cast

from . import _core
from ._args import flag, refuse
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

    ``controller``: a preset of :func:`controller_names` (``"asmc_rbf"``, ``"smc"`` with the
    nominal model, ``"smc_no_model"``, ``"asmc_rbf_normalized"``, or one of the sliding-mode
    family's: ``"super_twisting"``, ``"integral_smc"``, ``"terminal_smc"``,
    ``"nonsingular_terminal_smc"``, ``"fast_terminal_smc"``, ``"exponential_reaching_smc"``,
    ``"power_rate_smc"``, ``"eso_smc"``, ``"adaptive_gain_smc"``) or a controller table such as
    ``{"asmc_rbf": {"learning_rate": [1, 1, 1]}}`` (merged into the paper's ASMC-RBF) or
    ``{"sliding_mode": {"surface": {...}, "reaching": {...}, "estimator": ...}}``.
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
    """A :class:`omnismc.ShortRunWarning` at the user's line when a scenario's ``t_end`` does not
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
    """Runs ``scenario`` in the Rust core with the GIL released; Ctrl-C stops it within about
    20 ms (``KeyboardInterrupt``).

    ``controller``: your own, in place of the scenario's: ``fn(t, state, reference) -> u`` (3
    wheel inputs), or an object with ``update(t, state, reference, period) -> u`` and
    ``reset()`` (called before the run). ``state`` is the measured ``[x, y, φ, ẋ, ẏ, φ̇]``
    (numpy), ``reference`` has ``.position``, ``.velocity``, ``.acceleration`` (numpy, 3 each),
    ``period`` is the control period, s. It is sampled every ``control_period`` and held, like
    the built-in controllers, against the Rust plant with the scenario's disturbance, noise,
    actuator limits and metrics (the sliding variable from the scenario's ``surface``).

    ``reference``: your own, in place of the scenario's: ``fn(t) -> (position, velocity,
    acceleration)``, 3 numbers each; the actuator limits are checked against it.

    Either runs with the GIL held (each call is Python); an exception it raises propagates
    unchanged, with the run up to it as its ``result``.

    ``record_every`` overrides the scenario's trace decimation. ``progress=True`` shows a tqdm
    bar for a run estimated over 2 s. A diverging run raises :class:`omnismc.DivergenceError`
    carrying ``time``, ``state``, ``component`` and the partial ``result``; a trace that does
    not fit in memory raises ``MemoryError`` naming its size. A scenario whose ``t_end`` ends
    before its steady-state window (``metrics.steady_state_from``, whose ``steady_state_*`` and
    ``sliding_*`` metrics are then NaN) warns with :class:`omnismc.ShortRunWarning`.
    """
    progress = flag("progress", progress)
    if record_every is not None:
        scenario = scenario.replace(record_every=record_every)
    _warn_short([scenario])
    return _run(scenario, True, progress, controller, reference)


def simulate_metrics(
    scenario: Scenario, *, controller: Any = None, reference: Any = None, progress: bool = False
) -> Metrics:
    """The metrics of a run without its trace (about 300 bytes a run in Rust); ``controller``
    and ``reference`` as for :func:`simulate`."""
    progress = flag("progress", progress)
    _warn_short([scenario])
    return _run(scenario, False, progress, controller, reference).metrics


def simulate_batch(
    scenarios: Sequence[Scenario],
    threads: Optional[int] = None,
    *,
    trace: bool = True,
    raise_on_divergence: bool = True,
    controller: Any = None,
    reference: Any = None,
    precision: str = "exact",
    lanes_isa: Optional[str] = None,
) -> List[SimResult]:
    """Runs ``scenarios`` in parallel in Rust (rayon, GIL released), results in input order,
    bit-identical to running each with :func:`simulate` whatever ``threads`` is (None: one
    thread per core). ``trace=False`` keeps only the metrics (the arrays are then empty).

    Scenarios that differ only in the true plant, the start, the seed, the disturbance or the
    recording step together in SIMD lanes, 8 at a time. ``precision``: ``"exact"`` (the single
    run's arithmetic in every lane: every result bit-identical to :func:`simulate`), ``"fast"``
    (the same as ``"exact"`` since single runs share the lanes' vector ``sin``/``cos``; kept so
    that code asking for it keeps working), ``"f32"`` (single-precision lanes; see below) or
    ``"one_by_one"`` (one run after another, for comparison); their speeds are on docs/benchmarks.md ("SIMD lanes").
    ``lanes_isa``: the lanes' instruction set, ``"avx512"``, ``"avx2"`` or ``"baseline"`` (it
    must run on this CPU); None or ``"auto"``: the environment variable ``OMNISMC_LANES_ISA``'s,
    else the fastest on this CPU, measured once a process (:func:`omnismc.lanes_info`). It moves
    speed only: every instruction set gives the same bits. Each result's ``lanes_isa`` says
    which ran.

    What ``"f32"`` gives: every scenario runs in the f32 lanes (a group of one fills one lane, so
    that an f32 run is the same alone or grouped), and each result's ``precision`` says
    ``"f32"``. Every firmware-realism option and a drifting plant run in the f32 lanes too; a
    scenario whose values do not fit f32, and a Python ``controller`` or ``reference``, are
    refused with :class:`omnismc.ParameterError` at ``precision`` before any run. Its tracking
    figures differ from f64's by float rounding, which no percentage bounds where a controller
    tracks to a few f32 ulps of the position (one ulp is
    3e-8 m on the paper's 0.3 m circle): with a boundary layer (``tanh``, ``saturation``) the
    steady-state error moved by at most 7 ulps, which is +23 % of the nominal SMC's 2.5e-7 m;
    under sign switching (the paper's) the chattering amplifies it, to 16 ulps plus up to 41 % of
    a single run's error. The measured table and the bounds the tests hold: docs/benchmarks.md
    ("f32 accuracy"). Use it for sweeps whose errors are far above 1e-6 m, not to compare single
    runs.
    The first diverging scenario raises its :class:`omnismc.DivergenceError`: its message and
    ``index`` name the scenario, its ``results`` hold every run of the batch (the others
    complete). With ``raise_on_divergence=False`` a diverged run comes back with ``failure``
    set. The traces together may have at most 10 million rows. With a Python ``controller`` or
    ``reference`` (see :func:`simulate`) the runs go one by one in this thread.

    Like :func:`simulate`, warns (:class:`omnismc.ShortRunWarning`) when a scenario ends before
    its steady-state window."""
    trace, raise_on_divergence = flag("trace", trace), flag("raise_on_divergence", raise_on_divergence)
    if not isinstance(precision, str):  # None ran as the default
        raise refuse("precision", precision, f"one of {_core.PRECISIONS}")
    if not isinstance(scenarios, (str, bytes, Scenario)):
        try:
            scenarios = list(scenarios)
        except TypeError:
            pass  # the core refuses it, naming the argument
        else:
            _warn_short(scenarios)
    return _batch(scenarios, threads, trace, raise_on_divergence, controller, reference, precision, lanes_isa)


def lanes_info() -> Dict[str, Any]:
    """Which instruction set the SIMD lanes of :func:`simulate_batch` and
    :func:`omnismc.monte_carlo` run with here, and why: ``"available"`` (what this CPU runs,
    widest first), ``"env"`` (``OMNISMC_LANES_ISA``, None when unset) and, for each lane
    precision (``"exact"``, ``"fast"``, ``"f32"``), a dict of ``"isa"`` (the one a batch takes),
    ``"source"`` (``"env"`` or ``"measured"``), ``"measured_fastest"`` and
    ``"ns_per_lane_step"`` (the calibration's best time of one run's step on each instruction
    set, ns). The calibration runs once a process, at the first batch (a few milliseconds a
    precision): a wider instruction set is not always faster (docs/benchmarks.md, "SIMD
    lanes"). Raises :class:`omnismc.ParameterError` for an ``OMNISMC_LANES_ISA`` that is not
    one of ``"avx512"``, ``"avx2"``, ``"baseline"``, ``"auto"`` or that this CPU does not run."""
    return _core.lanes_info()


def _refuse_f32_in_python(precision: Any, controller: Any, reference: Any) -> None:
    """A Python ``controller`` or ``reference`` runs one by one in f64: refused with ``"f32"``
    (at ``precision``) rather than run in f64 under an f32 batch's name."""
    if precision == "f32" and (controller is not None or reference is not None):
        which = "controller" if controller is not None else "reference"
        raise refuse(
            "precision",
            precision,
            f'"exact" or "one_by_one" with a Python {which}: it runs one by one in f64, not in the f32 lanes',
        )


def _batch(
    scenarios: Any,
    threads: Optional[int],
    trace: bool,
    raise_on_divergence: bool,
    controller: Any,
    reference: Any,
    precision: str,
    lanes_isa: Optional[str] = None,
) -> List[SimResult]:
    """:func:`simulate_batch` without its warning (for the package's own batches)."""
    _refuse_f32_in_python(precision, controller, reference)
    if controller is not None or reference is not None:
        if isinstance(scenarios, (str, bytes, Scenario)):
            _core.simulate_batch(cast(Any, scenarios))  # raises the ParameterError naming the argument
        # The runs go one by one here, but threads, precision and lanes_isa are refused as the
        # core refuses them without a Python controller (a batch of no scenario checks them).
        _core.simulate_batch([], threads, trace, precision, lanes_isa)
        results = [
            _run(s, trace, False, controller, reference)
            if raise_on_divergence
            else _result(s, _core.simulate(s, trace, None, controller, reference))
            for s in scenarios
        ]
    else:
        raws = _core.simulate_batch(scenarios, threads, trace, precision, lanes_isa)
        results = [_result(s, raw) for s, raw in zip(scenarios, raws)]
    if raise_on_divergence:
        for i, r in enumerate(results):
            if r.failure is not None:
                r.failure.args = (f"scenario {i}: {r.failure.args[0]}",)
                r.failure.index = i
                r.failure.results = results
                raise r.failure
    return results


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
    "simulate_batch",
    "lanes_info",
    "ParameterError",
]
