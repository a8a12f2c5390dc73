"""A fair benchmark of the sliding-mode family: every controller tuned by
[`tune`][omnismc.tune] on the same plants with the same budget, then scored on plants the tuning never saw.

```python
import omnismc
r = omnismc.compare(["smc", "super_twisting"], **omnismc.compare_budget("quick"))  # ≈ 30 s of CPU
r.to_pandas()  # a row per controller and scenario
r.plot()  # the p95 steady-state error of each, per scenario
```

What is held equal: the training plants (``n_train`` plants, mass, body inertia and wheel friction
each × U(1 − ``spread``, 1 + ``spread``), drawn by ``seed``), the objective (``tune``'s
``objective``), the search (differential evolution over
[`gain_space`][omnismc.tuning.gain_space], each gain from its preset's value / ``gain_spread``
to × ``gain_spread``) and its budget (``budget`` candidates a controller). What is scored:
``n_test`` held-out plants from the same spread (drawn by ``test_seed``) in each of the paper's
four scenarios ([`scenario_names`][omnismc.scenario_names]), and ``n_monte_carlo`` plants
beyond it (``monte_carlo``: ± ``MC_SPREAD``, 30 %, and a constant disturbance up to
``MC_DISTURBANCE``, 1 m/s² and 1 rad/s²), each batch of plants one
[`simulate_batch`][omnismc.simulate_batch].
"""

from __future__ import annotations

import os
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ._api import controller_names, paper_scenario, scenario_names
from ._args import flag, fraction, one_of, real, refuse, whole
from ._batch import _batch
from ._compare_result import METRICS, CompareResult, plot_comparison
from ._extras import optional
from ._sampling import SEED_END, _sample
from ._tuning_objective import OBJECTIVES
from ._tuning_space import _merge, _nested, gain_space
from .errors import BoundWarning
from .tuning import MAX_POPULATION, TuneResult, held_out_seed, tune

#: The robot parameters the plants are spread over (``perturb`` keys of ``omnismc.monte_carlo``).
SPREAD_PARAMETERS = ("mass", "body_inertia", "wheel_friction")
#: The Monte Carlo row: the plants' relative spread, wider than the tuning's (±30 %, as
#: ``omnismc robustness``), and the amplitude of a constant disturbance on each axis
#: (m/s², m/s², rad/s²), none of which the tuning saw.
MC_SPREAD = 0.3
MC_DISTURBANCE = 1.0
#: The name of the Monte Carlo row beside the paper's scenarios.
MONTE_CARLO = "monte_carlo"
#: Generations of differential evolution the budget is shared into: each controller's
#: population is ``budget // (GENERATIONS × its gains)`` candidates a gain (at least 2), so that
#: every controller gets about as many generations whatever its number of gains.
GENERATIONS = 5
#: The start of the steady-state window of the paper's scenarios, s (``metrics.steady_state_from``).
STEADY_STATE_FROM = 2.0

#: The budgets: ``default`` (``omnismc compare``; measured on docs/compare.md) and ``quick``
#: (``omnismc compare --quick``, for CI: about a minute on 2 cores for every controller).
BUDGETS: Dict[str, Dict[str, Any]] = {
    "default": {"budget": 150, "n_train": 8, "n_test": 32, "n_monte_carlo": 128, "t_end": 5.0},
    "quick": {"budget": 36, "n_train": 3, "n_test": 8, "n_monte_carlo": 16, "t_end": 3.0},
}


def compare_budget(name: str = "default") -> Dict[str, Any]:
    """The keywords of [`compare`][omnismc.compare] for a named budget.

    Parameters
    ----------
    name : str, default "default"
        ``"default"`` (``omnismc compare``, measured on docs/compare.md) or ``"quick"``
        (``omnismc compare --quick``, for CI: about a minute on 2 cores for every controller).

    Returns
    -------
    dict of str to int or float
        ``budget``, ``n_train``, ``n_test``, ``n_monte_carlo`` and ``t_end`` (s), a new dict:
        ``compare(**compare_budget("quick"))``.

    Raises
    ------
    ParameterError
        Naming ``name``: not one of the two.

    Examples
    --------
    >>> import omnismc
    >>> omnismc.compare_budget("quick")
    {'budget': 36, 'n_train': 3, 'n_test': 8, 'n_monte_carlo': 16, 't_end': 3.0}
    """
    one_of("name", name, list(BUDGETS))
    return dict(BUDGETS[name])


def _controllers(v: Any) -> List[str]:
    """The controller names: None (every preset), or a list or tuple of distinct preset names."""
    known = controller_names()
    if v is None:
        return known
    expected = f"a list of distinct controller names among {known}"
    if isinstance(v, str) or not isinstance(v, (list, tuple)) or not v:
        one = " (a str is one name: give a list)" if isinstance(v, str) else ""
        raise refuse("controllers", v, expected + one)
    bad = [c for c in v if not (isinstance(c, str) and c in known)]
    if bad:
        raise refuse("controllers", v, expected, why=f"{bad[0]!r} is no controller preset: expected one of {known}")
    twice = sorted({c for c in v if v.count(c) > 1})
    if twice:
        raise refuse("controllers", v, expected, why=f"{twice[0]!r} is given twice")
    return list(v)


def _popsize(budget: int, gains: int) -> int:
    """Candidates a gain in each generation: the budget shared into ``GENERATIONS``."""
    return max(2, budget // (GENERATIONS * gains))


def _patch(settings: Dict[str, Any]) -> Dict[str, Any]:
    """A tuning's settings (field path → value) as one override of ``Scenario.replace``."""
    patch: Dict[str, Any] = {}
    for path, value in settings.items():
        patch = _merge(patch, _nested(path, value))
    return patch


def _score(
    scenario: Any, n: int, perturb: Dict[str, float], seed: int, threads: int
) -> Tuple[Dict[str, np.ndarray], float]:
    """``n`` plants of ``scenario`` drawn from ``perturb`` by ``seed`` (as ``omnismc.monte_carlo``
    draws them), run as one batch in lanes: each metric of ``METRICS`` per plant (NaN where a
    plant diverged) with ``diverged``, and the batch's wall time per run, s."""
    build = _sample(scenario, n, perturb, seed)[0]
    plants = [build(j) for j in range(n)]
    start = time.perf_counter()
    runs = _batch(plants, threads, False, False, None, None, "exact")
    per_run = (time.perf_counter() - start) / n
    out: Dict[str, np.ndarray] = {}
    diverged = np.array([r.failure is not None for r in runs])
    for name, field in METRICS.items():
        values = np.array([float(getattr(r.metrics, field)) for r in runs])
        out[name] = np.where(diverged, np.nan, values)
    out["diverged"] = diverged
    return out, per_run


def compare(
    controllers: Optional[Sequence[str]] = None,
    *,
    budget: int = BUDGETS["default"]["budget"],
    n_train: int = BUDGETS["default"]["n_train"],
    n_test: int = BUDGETS["default"]["n_test"],
    n_monte_carlo: int = BUDGETS["default"]["n_monte_carlo"],
    t_end: float = BUDGETS["default"]["t_end"],
    spread: float = 0.2,
    gain_spread: float = 4.0,
    objective: str = "p95_steady_state_error",
    seed: int = 0,
    test_seed: Optional[int] = None,
    threads: Optional[int] = None,
    progress: bool = True,
) -> CompareResult:
    """Tunes each of ``controllers`` by [`tune`][omnismc.tune] on the same training plants with
    the same budget, then scores it on held-out plants: ``n_test`` of them in each of the
    paper's scenarios and ``n_monte_carlo`` in the ``monte_carlo`` row. A tuning that ends worse
    on the training plants than the preset (the search does not start from it) keeps the preset,
    and ``CompareResult.kept_preset`` says so. The same arguments give the same numbers, on any
    number of threads, but for the times.

    Parameters
    ----------
    controllers : sequence of str, optional
        Distinct preset names; None: every preset of
        [`controller_names`][omnismc.controller_names].
    budget : int, default 150
        Candidates scored a controller; each one's population is shared into 5 generations (at
        least 2 candidates a gain), so the budget must hold one generation of the controller
        with the most gains, and at most 500 000 (a generation of at most tune's
        ``MAX_POPULATION`` candidates).
    n_train : int, default 8
        Training plants (≥ 1).
    n_test : int, default 32
        Held-out plants in each of the paper's scenarios (≥ 1).
    n_monte_carlo : int, default 128
        Held-out plants of the ``monte_carlo`` row (±30 %, a constant disturbance up to 1 m/s²
        and 1 rad/s²); 0: no such row.
    t_end : float, default 5.0
        Every run's length, tuning and scoring, s: more than the steady-state window's start
        (2 s).
    spread : float, default 0.2
        The plants' relative spread in (0, 1): mass, body inertia and wheel friction each
        × U(1 − spread, 1 + spread).
    gain_spread : float, default 4.0
        Each gain searched from its preset's value / gain_spread to × gain_spread (> 1;
        [`gain_space`][omnismc.tuning.gain_space]).
    objective : str, default "p95_steady_state_error"
        What the tuning minimises on the training plants: one of ``omnismc.tuning.OBJECTIVES``.
    seed : int, default 0
        Draws the training plants, a whole number in [0, 2**63).
    test_seed : int, optional
        Draws the held-out plants, the same for every controller; default:
        [`held_out_seed`][omnismc.tuning.held_out_seed] of ``seed`` (the plants of
        ``TuneResult.test``). It must differ from ``seed``.
    threads : int, optional
        The candidates of a generation are scored on that many threads at once (each a batch of
        the training plants in lanes, the GIL released), the held-out batches on as many; None:
        one per core.
    progress : bool, default True
        A progress bar (tqdm, when installed), a step per controller.

    Returns
    -------
    CompareResult
        ``.to_pandas()``: a row per controller and scenario.

    Raises
    ------
    ParameterError
        Naming the argument, before any run: an unknown controller (the known ones listed), a
        budget smaller than one generation of the controller with the most gains, a seed out of
        range, ``test_seed`` equal to ``seed``.

    Examples
    --------
    A small benchmark (about 2 s; [`compare_budget`][omnismc.compare_budget] gives the real
    ones):

    >>> import omnismc
    >>> small = dict(budget=12, n_train=1, n_test=2, n_monte_carlo=0, t_end=2.2, progress=False)
    >>> r = omnismc.compare(["smc"], **small)
    >>> r.scenarios
    ['nominal', 'disturbance', 'varying', 'noise']
    >>> int(r.to_pandas().loc[("smc", "nominal"), "plants"])
    2
    """
    chosen = _controllers(controllers)
    st = _settings(budget, n_train, n_test, n_monte_carlo, t_end, spread, gain_spread, objective, seed, test_seed)
    st["threads"] = (os.cpu_count() or 1) if threads is None else whole("threads", threads, 1)
    progress = flag("progress", progress)
    bases = {c: paper_scenario(c, t_end=st["t_end"]) for c in chosen}
    spaces = {c: gain_space(bases[c], st["gain_spread"]) for c in chosen}
    gains = {c: sum(len(b) for b in spaces[c].values()) for c in chosen}
    widest = max(chosen, key=lambda c: gains[c])
    if st["budget"] < 2 * gains[widest]:
        least = 2 * gains[widest]
        why = f"a generation of {widest} is {least} candidates (2 a gain, {gains[widest]} gains)"
        raise refuse("budget", budget, f"a whole number >= {least}", why=f"{why}: expected a whole number >= {least}")
    scenarios = scenario_names() + ([MONTE_CARLO] if st["n_monte_carlo"] else [])
    start = time.perf_counter()
    tunings: Dict[str, TuneResult] = {}
    kept: Dict[str, bool] = {}
    samples: Dict[str, Dict[str, Dict[str, np.ndarray]]] = {}
    per_run: Dict[str, Dict[str, float]] = {}
    bar = _bar(progress, len(chosen))
    pool = ThreadPoolExecutor(st["threads"]) if st["threads"] > 1 else None
    try:
        for c in chosen:
            if bar is not None:
                bar.set_postfix(controller=c)
            tunings[c] = _tune(bases[c], spaces[c], _popsize(st["budget"], gains[c]), st, pool)
            kept[c] = not tunings[c].train <= tunings[c].baseline_train
            patch = {} if kept[c] else _patch(tunings[c].settings)
            samples[c], per_run[c] = _held_out(c, patch, scenarios, st)
            if bar is not None:
                bar.update(1)
    finally:
        if pool is not None:
            pool.shutdown()
        if bar is not None:
            bar.close()
    perturb = _perturb(st["spread"])
    return CompareResult(
        controllers=chosen,
        scenarios=scenarios,
        samples=samples,
        seconds_per_run=per_run,
        tunings=tunings,
        kept_preset=kept,
        settings=st,
        train_factors=_sample(bases[chosen[0]], st["n_train"], perturb, st["seed"])[1],
        test_factors=_sample(bases[chosen[0]], st["n_test"], perturb, st["test_seed"])[1],
        seconds=time.perf_counter() - start,
    )


def _settings(
    budget: Any,
    n_train: Any,
    n_test: Any,
    n_monte_carlo: Any,
    t_end: Any,
    spread: Any,
    gain_spread: Any,
    objective: Any,
    seed: Any,
    test_seed: Any,
) -> Dict[str, Any]:
    """``compare``'s numbers checked, by name (``CompareResult.settings``)."""
    seed = whole("seed", seed, 0, SEED_END)
    test_seed = held_out_seed(seed) if test_seed is None else whole("test_seed", test_seed, 0, SEED_END)
    if test_seed == seed:
        why = "it is seed's: the held-out plants would be the training plants"
        raise refuse("test_seed", test_seed, "a seed other than seed's", why=why)
    return {
        # A generation is a fifth of the budget: no more than tune's MAX_POPULATION candidates.
        "budget": whole("budget", budget, 1, GENERATIONS * MAX_POPULATION + 1),
        "n_train": whole("n_train", n_train, 1),
        "n_test": whole("n_test", n_test, 1),
        "n_monte_carlo": whole("n_monte_carlo", n_monte_carlo, 0),
        "t_end": real("t_end", t_end, STEADY_STATE_FROM, open_lo=True),
        "spread": fraction("spread", spread),
        "gain_spread": real("gain_spread", gain_spread, 1.0, open_lo=True),
        "objective": one_of("objective", objective, OBJECTIVES),
        "seed": seed,
        "test_seed": test_seed,
        "monte_carlo_seed": held_out_seed(test_seed),
    }


def _perturb(spread: float, disturbance: float = 0.0) -> Dict[str, float]:
    """The plants' spread as ``omnismc.monte_carlo``'s ``perturb`` (with a constant
    disturbance's amplitude when it is > 0)."""
    out = {k: spread for k in SPREAD_PARAMETERS}
    if disturbance > 0:
        out["disturbance"] = disturbance
    return out


def _tune(base: Any, space: Dict[str, Any], popsize: int, st: Dict[str, Any], pool: Any) -> TuneResult:
    """One controller tuned on the training plants (``st``: ``compare``'s checked arguments)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BoundWarning)  # the result keeps them: at_bounds
        return tune(
            base,
            space,
            _perturb(st["spread"]),
            n_plants=st["n_train"],
            objective=st["objective"],
            seed=st["seed"],
            max_evaluations=st["budget"],
            popsize=popsize,
            executor=pool,
            progress=False,
        )


def _held_out(
    controller: str, patch: Dict[str, Any], scenarios: List[str], st: Dict[str, Any]
) -> Tuple[Dict[str, Dict[str, np.ndarray]], Dict[str, float]]:
    """One controller, its tuned ``patch`` applied, scored in each scenario on the held-out plants."""
    samples: Dict[str, Dict[str, np.ndarray]] = {}
    per_run: Dict[str, float] = {}
    for s in scenarios:
        mc = s == MONTE_CARLO
        sc = paper_scenario(controller, "nominal" if mc else s, t_end=st["t_end"]).replace(**patch)
        if mc:
            plants = (st["n_monte_carlo"], _perturb(MC_SPREAD, MC_DISTURBANCE), st["monte_carlo_seed"])
        else:
            plants = (st["n_test"], _perturb(st["spread"]), st["test_seed"])
        samples[s], per_run[s] = _score(sc, *plants, st["threads"])
    return samples, per_run


def _bar(progress: bool, total: int) -> Any:
    if not progress:
        return None
    tqdm = optional("progress", "tqdm.auto", "the progress bar")
    return None if tqdm is None else tqdm.tqdm(total=total, unit="controller", desc="compare")


__all__ = ["compare", "compare_budget", "CompareResult", "plot_comparison", "BUDGETS", "MC_SPREAD", "MC_DISTURBANCE"]
