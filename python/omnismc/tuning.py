"""Robust gain tuning: the scenario's settings tuned over a *distribution* of plants, checked on
plants it never saw.

>>> import omnismc
>>> r = omnismc.tune(omnismc.paper_scenario("smc", t_end=2.2), {"surface.lambda": (5, 100)},
...                  {"mass": 0.3}, n_plants=2, max_evaluations=10, progress=False)
>>> r.evaluations, all(5 <= v <= 100 for v in r.settings["surface.lambda"])
(10, True)
"""

from __future__ import annotations

import math
import numbers
import time
import warnings
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

from ._api import Scenario
from ._args import flag as _flag
from ._args import refuse as _refuse
from ._args import whole as _whole
from ._extras import optional, require
from ._sampling import SEED_END, _memory_limit, _sample, _valid_draws
from ._tuning_objective import (
    FAILURE,
    OBJECTIVES,
    Objective,
    _checked_map,
    _Escape,
    _Evaluate,
    _raw,
    _score,
    _why_not_finite,
)
from ._tuning_result import TuneResult as TuneResult
from ._tuning_result import plot_tuning as plot_tuning
from ._tuning_space import Bounds, Vector, _Space
from ._tuning_space import gain_space as gain_space
from ._tuning_table import Candidate, objective_unit, recording
from .errors import BoundWarning

#: The most candidates a generation may hold (``popsize`` times the parameters searched).
MAX_POPULATION = 100_000


#: A tuned value this close to a bound of its range (a fraction of the range's width) warns.
AT_BOUND = 0.01
#: Memory a tuning keeps per plant while it scores a candidate (the plant's scenario in Python
#: and in Rust, its result), bytes: for the up-front check against the machine's memory
#: (above the peak measured: docs/benchmarks.md, "Memory and identification").
BYTES_PER_PLANT = 24 << 10
_DE = "differential_evolution"
#: What needs each method's package, for the message when it is missing.
_NEEDS = {_DE: "tune(method='differential_evolution') (scipy)", "cmaes": "tune(method='cmaes') (cmaes)"}


def held_out_seed(seed: int) -> int:
    """The seed of the held-out plants [`tune`][omnismc.tune] scores its best candidate on.

    Parameters
    ----------
    seed : int
        The tuning's ``seed``, a whole number in [0, 2**63).

    Returns
    -------
    int
        A seed in [0, 2**63), distinct from ``seed``: ``monte_carlo(result.best, n_plants,
        perturb, seed=held_out_seed(seed))`` runs the plants a result's ``test`` (with
        ``scenario = result.best``) and ``baseline_test`` scored.

    Examples
    --------
    >>> from omnismc.tuning import held_out_seed
    >>> held_out_seed(0) != 0, 0 <= held_out_seed(0) < 2**63
    (True, True)
    """
    return int(np.random.SeedSequence([seed, 1]).generate_state(1, np.uint64)[0] >> np.uint64(1))


def _optimiser_seed(seed: int) -> int:
    """The 32-bit seed the optimiser (scipy's or CMA-ES, both take 32 bits) gets for
    ``tune(..., seed=seed)``: ``seed`` itself below 2**32, else
    ``numpy.random.SeedSequence(seed).generate_state(1)[0]``."""
    return seed if seed < 2**32 else int(np.random.SeedSequence(seed).generate_state(1)[0])


def tune(
    scenario: Scenario,
    space: Dict[str, Any],
    perturb: Optional[Dict[str, float]] = None,
    n_plants: int = 32,
    objective: Objective = "p95_steady_state_error",
    seed: int = 0,
    max_evaluations: Optional[int] = None,
    time_limit: Optional[float] = None,
    method: str = "differential_evolution",
    executor: Any = None,
    progress: bool = True,
    *,
    penalties: Optional[Dict[str, float]] = None,
    popsize: int = 10,
) -> TuneResult:
    """Tunes ``scenario``'s ``space`` over ``n_plants`` plants drawn from ``perturb``: the same plants
    for every candidate.

    The best candidate is then scored on a separate draw of ``n_plants`` plants (``test``) next to
    the untuned scenario (``baseline_test``), so that over-fitting shows. That draw's seed is
    [`held_out_seed(seed)`][omnismc.tuning.held_out_seed] (``result.test_seed``):
    ``monte_carlo(result.best, n_plants, perturb, seed=result.test_seed)`` runs those plants, and
    the objective on its metrics is ``test``. The same ``seed`` and ``max_evaluations`` give the
    same result, serial or on any ``executor``.

    Parameters
    ----------
    scenario : Scenario
        The scenario to tune.
    space : dict
        A field path of ``Scenario.to_dict()`` to ``(low, high)``: one value for all axes of a
        vector field, or a list of bounds per axis; e.g. ``{"surface.lambda": (5, 100),
        "surface.eta": [(5, 60), (5, 60), (5, 60)], "controller.asmc_rbf.learning_rate": (1, 1e4),
        "surface.switching.saturation": (1e-3, 0.1)}`` (or
        [`gain_space`][omnismc.tuning.gain_space]'s). Fields that set the robot, the task or the
        run itself (``t_end``, ``dt``, ``metrics.*``, ``plant_params.*``, ``reference.*``, the
        start, disturbance, noise and drift) are refused: tuning them games the objective.
    perturb : dict of str to float, optional
        The plants' spreads, as [`monte_carlo`][omnismc.monte_carlo] draws them.
    n_plants : int, default 32
        Plants a candidate is scored on (and held-out plants).
    objective : str or callable, default "p95_steady_state_error"
        ``"p95_steady_state_error"`` or ``"max_steady_state_error"`` (m), ``"mean_iae"`` (m·s, x
        and y), or a callable on the metrics arrays (``{name: (n_plants,) or (n_plants, 3)}``)
        returning one real number. Lower is better. A candidate any of whose plants diverges, or
        that a setting refuses, scores ``FAILURE``.
    seed : int, default 0
        Draws the plants: a whole number in [0, 2**63), as monte_carlo's and a scenario's seed.
        Both methods take a 32-bit seed: below 2**32 they get ``seed`` itself, above it
        ``numpy.random.SeedSequence(seed).generate_state(1)[0]``.
    max_evaluations : int, optional
        Bounds the candidates scored (default 40 per tuned parameter, at least one generation).
    time_limit : float, optional
        Stops after the generation that passes it, s (which makes the result depend on the
        machine).
    method : str, default "differential_evolution"
        ``"differential_evolution"`` (scipy) or ``"cmaes"`` (the ``cmaes`` package).
    executor : concurrent.futures.Executor, optional
        Scores the candidates of a generation on its workers (the scenario must pickle).
    progress : bool, default True
        Shows a tqdm bar when tqdm is installed.
    penalties : dict of str to float, optional
        Adds ``weight × mean`` of other metrics, e.g. ``{"chattering": 1e-9,
        "control_energy": 1e-7}``.
    popsize : int, default 10
        Candidates a generation, per tuned parameter (≥ 2).

    Returns
    -------
    TuneResult
        The tuned scenario, its scores and the search's history.

    Raises
    ------
    ParameterError
        Up front, naming the argument: ``n_plants`` whose runs would not fit in half the machine's
        memory, a ``perturb`` whose draws overflow or give invalid scenarios, an objective that
        returns anything but one real number, or that is NaN on the untuned scenario's runs for want
        of samples (a metric window after ``t_end``), an ``executor`` whose ``map`` does not return
        one score per candidate. When no candidate can be scored (every one has a plant that
        diverges, or the objective is never finite), it says so and why, naming the field to change.
    MissingExtraError
        The method's package (scipy or cmaes) is not installed.

    Warns
    -----
    BoundWarning
        A tuned value within 1 % of a bound of its range: the best value may lie beyond it.

    Examples
    --------
    >>> import omnismc
    >>> r = omnismc.tune(omnismc.paper_scenario("smc", t_end=2.2), {"surface.lambda": (5, 100)},
    ...                  {"mass": 0.3}, n_plants=2, max_evaluations=10, progress=False)
    >>> r.evaluations, r.parameters
    (10, ['surface.lambda'])
    >>> monte = omnismc.monte_carlo(r.best, 2, {"mass": 0.3}, seed=r.test_seed, progress=False)
    >>> import numpy as np
    >>> bool(np.percentile(monte.metrics["steady_state_error"], 95) == r.test)
    True
    """
    if not isinstance(scenario, Scenario):
        raise _refuse("scenario", scenario, "an omnismc.Scenario")
    progress = _flag("progress", progress)
    n_plants = _whole("n_plants", n_plants, 1)
    seed = _whole("seed", seed, 0, SEED_END)
    popsize = _whole("popsize", popsize, 2)
    if not (callable(objective) or objective in OBJECTIVES):
        raise _refuse("objective", objective, f"one of {list(OBJECTIVES)} or a callable")
    penalties = dict(penalties or {})
    known = _metric_names()
    for name, w in penalties.items():
        if name not in known or not isinstance(w, numbers.Real) or isinstance(w, (bool, np.bool_)) or not w >= 0:
            said = "expected a metric name and a weight >= 0"
            raise _refuse(
                f"penalties.{name}", w, f"a weight >= 0 on one of {known}", option=f"penalties[{name!r}]", why=said
            )
    if method not in ("differential_evolution", "cmaes"):
        raise _refuse("method", method, "'differential_evolution' or 'cmaes'")
    # The optimiser's package now, before any plant is drawn or run.
    require("tune", "scipy.optimize" if method == _DE else "cmaes", _NEEDS[method])
    if time_limit is not None and not (
        isinstance(time_limit, numbers.Real) and not isinstance(time_limit, (bool, np.bool_)) and time_limit > 0
    ):
        raise _refuse("time_limit", time_limit, "seconds > 0")
    if executor is not None and not callable(getattr(executor, "map", None)):
        raise _refuse("executor", executor, "a concurrent.futures.Executor")
    parsed = _Space.parse(scenario, space)
    ndim = len(parsed.bounds)
    population = popsize * ndim
    # A generation is a population of candidates, each a batch of n_plants runs: one beyond
    # MAX_POPULATION is no search but a memory error (popsize = 10**9 blamed max_evaluations).
    if population > MAX_POPULATION:
        raise _refuse(
            "popsize",
            popsize,
            f"a whole number in [2, {MAX_POPULATION // ndim}] for {ndim} parameters",
            shown=f"{popsize}",
            why=f"a generation of {population} candidates ({ndim} parameters), more than {MAX_POPULATION}",
        )
    if max_evaluations is None:
        max_evaluations = max(40 * ndim, population)
    max_evaluations = _whole("max_evaluations", max_evaluations, population)
    # Memory: each candidate runs as a batch of n_plants scenarios, and the draws are kept.
    need = n_plants * BYTES_PER_PLANT
    if need > _memory_limit():
        raise _refuse(
            "n_plants",
            n_plants,
            f"at most {_memory_limit() // BYTES_PER_PLANT} plants here",
            shown=f"{n_plants}",
            why=f"scoring a candidate needs {need / 1e9:.3g} GB, more than half of the memory this process may use "
            "(the machine's, or its address-space limit)",
        )
    perturb = dict(perturb or {})
    _, _, _, _, draw = _sample(scenario, n_plants, perturb, seed)
    test_seed = held_out_seed(seed)
    _, _, _, _, draw_test = _sample(scenario, n_plants, perturb, test_seed)
    threads = 1 if executor is not None else None
    train = _Evaluate(scenario, parsed, _valid_draws(scenario, draw, n_plants, perturb), objective, penalties, threads)
    test = _Evaluate(scenario, parsed, _valid_draws(scenario, draw_test, n_plants, perturb), objective, penalties, None)
    # The untuned scenario first: an objective that is no score (not one number) or a metric
    # window without samples shows now, not after the search.
    base_metrics, base_diverged = train.runs(scenario)
    base_raw = _raw(objective, penalties, base_metrics)
    base_train = base_raw if math.isfinite(base_raw) and not base_diverged.any() else FAILURE
    if not base_diverged.any() and not math.isfinite(base_raw) and not _touches_window(parsed):
        raise _why_not_finite(
            "no candidate can be scored", scenario, objective, penalties, base_metrics, "on the untuned scenario's runs"
        )
    scored: List[Candidate] = []
    mapper = recording(_checked_map(executor.map if executor is not None else map, executor), scored)
    history: List[Tuple[int, float]] = []
    history_best: List[List[float]] = []
    start = time.perf_counter()
    bar = _bar(progress, max_evaluations)

    def record(evaluations: int, best: float, x: Vector) -> bool:
        history.append((evaluations, best))
        history_best.append([float(v) for v in x])
        if bar is not None:
            bar.update(evaluations - bar.n)
            bar.set_postfix(best=f"{best:.3g}")
        return time_limit is not None and time.perf_counter() - start > time_limit

    escaped: Optional[BaseException] = None
    try:
        if method == "differential_evolution":
            x = _differential_evolution(train, parsed.bounds, popsize, max_evaluations, seed, mapper, record)
        else:
            x = _cmaes(train, parsed.bounds, population, max_evaluations, seed, mapper, record)
    except _Escape as e:
        escaped = e.error
    except RuntimeError as e:  # scipy's word for an error of the map it was given
        if not isinstance(e.__cause__, _Escape):
            raise
        escaped = e.__cause__.error
    finally:
        if bar is not None:
            bar.close()
    if escaped is not None:  # raised here, out of the handler: the error as it was, its own cause kept
        raise escaped
    train_score = train(x)
    if train_score >= FAILURE:
        raise train.why_unscored(x)
    best = train.scenario(x)
    at_bounds = _at_bounds(parsed, x)
    if at_bounds:
        warnings.warn(
            f"tune: {'; '.join(at_bounds)}: the best value may lie beyond; widen the range", BoundWarning, stacklevel=2
        )
    return TuneResult(
        best=best,
        settings=parsed.settings(x),
        train=train_score,
        test=_score(objective, penalties, *test.runs(best)),
        baseline_train=base_train,
        baseline_test=_score(objective, penalties, *test.runs(scenario)),
        history=history,
        evaluations=history[-1][0] if history else 0,
        seconds=time.perf_counter() - start,
        method=method,
        seed=seed,
        test_seed=test_seed,
        at_bounds=[a.split(" = ")[0] for a in at_bounds],
        parameters=parsed.names(),
        history_best=history_best,
        candidates=scored,
        objective_unit=objective_unit(objective, penalties),
    )


def _touches_window(space: _Space) -> bool:
    """Whether a tuned field moves the metric windows (then the untuned scenario's say nothing)."""
    return any(p == "t_end" or p.startswith("metrics") for p in space.paths)


def _at_bounds(space: _Space, x: Vector) -> List[str]:
    """The tuned parameters within `AT_BOUND` of a bound of their range, described."""
    out = []
    for name, (lo, hi), v in zip(space.names(), space.bounds, x):
        v = float(v)
        near = AT_BOUND * (hi - lo)
        if v - lo <= near or hi - v <= near:
            side = "lower" if v - lo <= near else "upper"
            out.append(f"{name} = {v:.6g} is on the {side} bound of its range ({lo:g}, {hi:g})")
    return out


def _metric_names() -> List[str]:
    from ._api import Metrics

    return list(Metrics.__dataclass_fields__)


def _bar(progress: bool, total: int) -> Any:
    if not progress:
        return None
    tqdm = optional("progress", "tqdm.auto", "the progress bar")
    return None if tqdm is None else tqdm.tqdm(total=total, unit="candidate", desc="tune")


def _differential_evolution(
    fn: _Evaluate,
    bounds: List[Bounds],
    popsize: int,
    max_evaluations: int,
    seed: int,
    mapper: Any,
    record: Callable[[int, float, Vector], bool],
) -> np.ndarray:
    differential_evolution = require("tune", "scipy.optimize", _NEEDS[_DE]).differential_evolution

    population = popsize * len(bounds)
    generations = max_evaluations // population - 1  # the first generation is the initial population
    done = [population]

    def callback(intermediate_result: Any) -> bool:
        done[0] += population
        return record(done[0], float(intermediate_result.fun), intermediate_result.x)

    out = differential_evolution(
        fn,
        bounds,
        popsize=popsize,
        maxiter=max(generations, 0),
        seed=_optimiser_seed(seed),
        polish=False,
        updating="deferred",
        workers=mapper,
        callback=callback,
        tol=0,
        atol=0,
    )
    if done[0] == population:  # no generation after the initial population
        record(population, float(out.fun), out.x)
    x: np.ndarray = np.asarray(out.x, dtype=float)
    return x


def _cmaes(
    fn: _Evaluate,
    bounds: List[Bounds],
    population: int,
    max_evaluations: int,
    seed: int,
    mapper: Any,
    record: Callable[[int, float, Vector], bool],
) -> np.ndarray:
    CMA = require("tune", "cmaes", _NEEDS["cmaes"]).CMA
    b = np.array(bounds, dtype=float)
    # CMA-ES in the unit cube: every parameter on the same scale.
    opt = CMA(
        mean=np.full(len(b), 0.5),
        sigma=0.3,
        bounds=np.array([[0.0, 1.0]] * len(b)),
        seed=_optimiser_seed(seed),
        population_size=max(population, 4),
    )
    best_x, best_f, evaluations = b.mean(axis=1), math.inf, 0
    while evaluations + opt.population_size <= max_evaluations:
        unit = [opt.ask() for _ in range(opt.population_size)]
        xs = [b[:, 0] + u * (b[:, 1] - b[:, 0]) for u in unit]
        scores = list(mapper(fn, xs))
        evaluations += len(xs)
        opt.tell(list(zip(unit, scores)))
        k = int(np.argmin(scores))
        if scores[k] < best_f:
            best_f, best_x = scores[k], xs[k]
        if record(evaluations, best_f, best_x):
            break
    return np.asarray(best_x, dtype=float)


__all__ = ["tune", "TuneResult", "FAILURE", "OBJECTIVES", "held_out_seed"]
