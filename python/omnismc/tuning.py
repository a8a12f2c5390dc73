"""Robust gain tuning: the scenario's settings tuned over a *distribution* of plants, checked on
plants it never saw.

>>> import omnismc   # doctest: +SKIP
>>> r = omnismc.tune(omnismc.paper_scenario("smc", t_end=3.0), {"surface.lambda": (5, 100)},
...                  {"mass": 0.3, "wheel_friction": 0.3}, n_plants=16, max_evaluations=200)
>>> r.test, r.baseline_test, r.best
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._api import Scenario, simulate_batch
from .errors import ParameterError, SimulationError
from .montecarlo import _sample, _whole

#: The score of a candidate that fails (a plant diverges, a setting is refused, a metric has no
#: samples): worse than any real score, finite so that the optimisers' statistics stay numbers.
FAILURE = 1e9

Bounds = Tuple[float, float]
#: A candidate: the tuned parameters in the order of the space.
Vector = Union[Sequence[float], np.ndarray]
Objective = Union[str, Callable[[Dict[str, np.ndarray]], float]]
OBJECTIVES = ("p95_steady_state_error", "max_steady_state_error", "mean_iae")


@dataclass
class TuneResult:
    """A tuning. ``best`` is the tuned scenario and ``settings`` its tuned fields (path → value);
    ``train`` its score on the tuning plants, ``test`` on as many other plants drawn from the
    same distribution, ``baseline_train``/``baseline_test`` the untuned scenario's on the same
    plants (lower is better, see ``objective``). ``history`` holds ``(evaluations, best score)``
    after each generation; ``evaluations`` the candidates scored; ``seconds`` the wall time."""

    best: Scenario
    settings: Dict[str, Any]
    train: float
    test: float
    baseline_train: float
    baseline_test: float
    history: List[Tuple[int, float]] = field(default_factory=list)
    evaluations: int = 0
    seconds: float = 0.0
    method: str = "differential_evolution"

    def plot(self) -> Any:
        """The convergence as a matplotlib ``Figure`` (needs matplotlib)."""
        from .plotting import plot_tuning

        return plot_tuning(self)

    def table(self) -> str:
        rows = [f"{'':<10} {'train':>11} {'held-out':>11}",
                f"{'baseline':<10} {self.baseline_train:>11.4g} {self.baseline_test:>11.4g}",
                f"{'tuned':<10} {self.train:>11.4g} {self.test:>11.4g}", "",
                f"{self.evaluations} candidates by {self.method} in {self.seconds:.1f} s; settings:"]
        rows += [f"  {k} = {v}" for k, v in self.settings.items()]
        return "\n".join(rows)


def _lookup(d: Any, path: str) -> Any:
    for key in path.split("."):
        if not isinstance(d, dict) or key not in d:
            raise KeyError(key)
        d = d[key]
    return d


def _nested(path: str, value: Any) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    head = out
    keys = path.split(".")
    for key in keys[:-1]:
        head[key] = {}
        head = head[key]
    head[keys[-1]] = value
    return out


def _merge(a: Dict[str, Any], b: Dict[str, Any]) -> Dict[str, Any]:
    out = dict(a)
    for k, v in b.items():
        out[k] = _merge(out[k], v) if isinstance(out.get(k), dict) and isinstance(v, dict) else v
    return out


@dataclass
class _Space:
    """The tuned fields: for each, its path, how many parameters it takes (1 for a scalar or a
    vector tuned as one, its length when tuned per axis) and whether the field is a vector."""

    paths: List[str]
    sizes: List[int]
    vectors: List[Optional[int]]
    bounds: List[Bounds]

    @classmethod
    def parse(cls, scenario: Scenario, space: Dict[str, Any]) -> "_Space":
        if not isinstance(space, dict) or not space:
            raise ParameterError(f"invalid space = {space!r}: expected a dict of field paths to (low, high)",
                                 field="space", value=space, expected="a dict of field paths to (low, high) bounds")
        fields = scenario.to_dict()
        out = cls([], [], [], [])
        for path, b in space.items():
            try:
                current = _lookup(fields, path)
            except KeyError:
                raise ParameterError(f"unknown field {path!r} in space: expected a path of Scenario.to_dict(), "
                                     "e.g. 'surface.eta' or 'controller.asmc_rbf.learning_rate'",
                                     field=f"space.{path}", value=b, expected="a numeric scenario field") from None
            pair = cls._pair(path, b)
            if isinstance(current, int) and not isinstance(current, bool):
                raise ParameterError(f"field {path!r} is a whole number: only real-valued fields can be tuned",
                                     field=f"space.{path}", value=b, expected="a real-valued scenario field")
            if isinstance(current, list) and all(isinstance(v, float) for v in current):
                if pair is not None:
                    out._add(path, 1, len(current), [pair])
                elif isinstance(b, (list, tuple)) and len(b) == len(current):
                    pairs = [cls._pair(f"{path}[{i}]", x) for i, x in enumerate(b)]
                    if any(p is None for p in pairs):
                        raise cls._bad(path, b)
                    out._add(path, len(current), len(current), [p for p in pairs if p is not None])
                else:
                    raise cls._bad(path, b, f"(low, high), or {len(current)} of them (one per axis)")
            elif isinstance(current, float):
                if pair is None:
                    raise cls._bad(path, b)
                out._add(path, 1, None, [pair])
            else:
                raise ParameterError(f"field {path!r} holds {current!r}: only numbers and vectors of numbers can be tuned",
                                     field=f"space.{path}", value=b, expected="a numeric scenario field")
        return out

    def _add(self, path: str, size: int, vector: Optional[int], bounds: List[Bounds]) -> None:
        self.paths.append(path)
        self.sizes.append(size)
        self.vectors.append(vector)
        self.bounds.extend(bounds)

    @staticmethod
    def _pair(path: str, b: Any) -> Optional[Bounds]:
        if (isinstance(b, (list, tuple)) and len(b) == 2 and all(isinstance(v, numbers.Real) and
                                                                  not isinstance(v, bool) for v in b)):
            lo, hi = float(b[0]), float(b[1])
            if math.isfinite(lo) and math.isfinite(hi) and lo < hi:
                return lo, hi
        return None

    @staticmethod
    def _bad(path: str, b: Any, expected: str = "(low, high) with low < high, both finite") -> ParameterError:
        return ParameterError(f"invalid space[{path!r}] = {b!r}: expected {expected}", field=f"space.{path}",
                              value=b, expected=expected)

    def settings(self, x: Vector) -> Dict[str, Any]:
        out: Dict[str, Any] = {}
        i = 0
        for path, size, vector in zip(self.paths, self.sizes, self.vectors):
            values = [float(v) for v in x[i:i + size]]
            i += size
            out[path] = values[0] if vector is None else (values * vector if size == 1 else values)
        return out

    def patch(self, x: Vector) -> Dict[str, Any]:
        patch: Dict[str, Any] = {}
        for path, value in self.settings(x).items():
            patch = _merge(patch, _nested(path, value))
        return patch


def _score(objective: Objective, penalties: Dict[str, float], metrics: Dict[str, np.ndarray],
           diverged: np.ndarray) -> float:
    if diverged.any():
        return FAILURE
    if callable(objective):
        value = float(objective(metrics))
    elif objective == "p95_steady_state_error":
        value = float(np.percentile(metrics["steady_state_error"], 95))
    elif objective == "max_steady_state_error":
        value = float(np.max(metrics["steady_state_error"]))
    else:  # mean_iae: the position IAE, x and y
        value = float(np.mean(metrics["iae"][:, 0] + metrics["iae"][:, 1]))
    for name, weight in penalties.items():
        value += weight * float(np.mean(metrics[name]))
    return value if math.isfinite(value) else FAILURE


@dataclass
class _Evaluate:
    """Scores candidates on fixed plants (common random numbers); picklable for executors."""

    base: Scenario
    space: _Space
    draws: List[Dict[str, Any]]
    objective: Objective
    penalties: Dict[str, float]
    threads: Optional[int]

    def scenario(self, x: Vector) -> Scenario:
        return self.base.replace(**self.space.patch(x))

    def runs(self, scenario: Scenario) -> Tuple[Dict[str, np.ndarray], np.ndarray]:
        runs = simulate_batch([scenario.replace(**d) for d in self.draws], self.threads, trace=False,
                              raise_on_divergence=False)
        names = list(runs[0].metrics.to_dict())
        metrics = {k: np.array([np.asarray(getattr(r.metrics, k), dtype=float) for r in runs]) for k in names}
        return metrics, np.array([r.failure is not None for r in runs])

    def __call__(self, x: Vector) -> float:
        try:
            sc = self.scenario(x)
        except ParameterError:  # e.g. a limit the candidate cannot meet
            return FAILURE
        return _score(self.objective, self.penalties, *self.runs(sc))


def tune(scenario: Scenario, space: Dict[str, Any], perturb: Optional[Dict[str, float]] = None, n_plants: int = 32,
         objective: Objective = "p95_steady_state_error", seed: int = 0, max_evaluations: Optional[int] = None,
         time_limit: Optional[float] = None, method: str = "differential_evolution", executor: Any = None,
         progress: bool = True, *, penalties: Optional[Dict[str, float]] = None, popsize: int = 10) -> TuneResult:
    """Tunes ``scenario``'s ``space`` over ``n_plants`` plants drawn from ``perturb`` (as
    :func:`omnismc.monte_carlo` draws them) by ``seed``: the same plants for every candidate.

    ``space`` maps a field path of ``Scenario.to_dict()`` to ``(low, high)``: one value for all
    axes of a vector field, or a list of bounds per axis; e.g. ``{"surface.lambda": (5, 100),
    "surface.eta": [(5, 60), (5, 60), (5, 60)], "controller.asmc_rbf.learning_rate": (1, 1e4),
    "surface.switching.saturation": (1e-3, 0.1)}``.

    ``objective``: ``"p95_steady_state_error"`` or ``"max_steady_state_error"`` (m),
    ``"mean_iae"`` (m·s, x and y), or a callable on the metrics arrays (``{name: (n_plants,)
    or (n_plants, 3)}``); ``penalties`` adds ``weight × mean`` of other metrics, e.g.
    ``{"chattering": 1e-9, "control_energy": 1e-7}``. Lower is better. A candidate any of whose
    plants diverges, or that a setting refuses, scores :data:`FAILURE`.

    ``method``: ``"differential_evolution"`` (scipy) or ``"cmaes"`` (the ``cmaes`` package).
    ``max_evaluations`` bounds the candidates scored (default 40 per tuned parameter, at least
    one generation); ``time_limit`` (s) stops after the generation that passes it, which makes
    the result depend on the machine. The same ``seed`` and ``max_evaluations`` give the same
    result, serial or on any ``executor`` (a ``concurrent.futures.Executor``: candidates of a
    generation go to its workers; the scenario must pickle).

    The best candidate is then scored on a separate draw of ``n_plants`` plants (``test``)
    next to the untuned scenario (``baseline_test``), so that over-fitting shows.
    """
    if not isinstance(scenario, Scenario):
        raise ParameterError(f"invalid scenario = {scenario!r}: expected an omnismc.Scenario", field="scenario",
                             value=scenario, expected="an omnismc.Scenario")
    n_plants = _whole("n_plants", n_plants, 1)
    seed = _whole("seed", seed, 0, 2**63)
    popsize = _whole("popsize", popsize, 2)
    if not (callable(objective) or objective in OBJECTIVES):
        raise ParameterError(f"invalid objective = {objective!r}: expected one of {list(OBJECTIVES)} or a callable",
                             field="objective", value=objective, expected=f"one of {list(OBJECTIVES)} or a callable")
    penalties = dict(penalties or {})
    known = _metric_names()
    for name, w in penalties.items():
        if name not in known or not isinstance(w, numbers.Real) or not w >= 0:
            raise ParameterError(f"invalid penalties[{name!r}] = {w!r}: expected a metric name and a weight >= 0",
                                 field=f"penalties.{name}", value=w, expected=f"a weight >= 0 on one of {known}")
    if method not in ("differential_evolution", "cmaes"):
        raise ParameterError(f"invalid method = {method!r}: expected 'differential_evolution' or 'cmaes'",
                             field="method", value=method, expected="'differential_evolution' or 'cmaes'")
    if time_limit is not None and not (isinstance(time_limit, numbers.Real) and time_limit > 0):
        raise ParameterError(f"invalid time_limit = {time_limit!r}: expected seconds > 0", field="time_limit",
                             value=time_limit, expected="a number of seconds > 0")
    if executor is not None and not callable(getattr(executor, "map", None)):
        raise ParameterError(f"invalid executor = {executor!r}: expected a concurrent.futures.Executor",
                             field="executor", value=executor, expected="an object with map(fn, iterable)")
    parsed = _Space.parse(scenario, space)
    ndim = len(parsed.bounds)
    population = popsize * ndim
    if max_evaluations is None:
        max_evaluations = max(40 * ndim, population)
    max_evaluations = _whole("max_evaluations", max_evaluations, population)
    _, _, _, _, draw = _sample(scenario, n_plants, dict(perturb or {}), seed)
    test_seed = int(np.random.SeedSequence([seed, 1]).generate_state(1, np.uint64)[0] >> np.uint64(1))
    _, _, _, _, draw_test = _sample(scenario, n_plants, dict(perturb or {}), test_seed)
    threads = 1 if executor is not None else None
    train = _Evaluate(scenario, parsed, [draw(j) for j in range(n_plants)], objective, penalties, threads)
    test = _Evaluate(scenario, parsed, [draw_test(j) for j in range(n_plants)], objective, penalties, None)
    mapper = executor.map if executor is not None else map
    history: List[Tuple[int, float]] = []
    start = time.perf_counter()
    bar = _bar(progress, max_evaluations)

    def record(evaluations: int, best: float) -> bool:
        history.append((evaluations, best))
        if bar is not None:
            bar.update(evaluations - bar.n)
            bar.set_postfix(best=f"{best:.3g}")
        return time_limit is not None and time.perf_counter() - start > time_limit

    try:
        if method == "differential_evolution":
            x = _differential_evolution(train, parsed.bounds, popsize, max_evaluations, seed, mapper, record)
        else:
            x = _cmaes(train, parsed.bounds, population, max_evaluations, seed, mapper, record)
    finally:
        if bar is not None:
            bar.close()
    try:
        best = train.scenario(x)
    except ParameterError as e:
        raise ParameterError(f"no candidate in the space gives a valid scenario (the best one: {e})",
                             field="space", value=space, expected="bounds with valid scenarios inside") from e
    base_train = _score(objective, penalties, *train.runs(scenario))
    return TuneResult(best=best, settings=parsed.settings(x), train=train(x), test=_score(objective, penalties,
                      *test.runs(best)), baseline_train=base_train,
                      baseline_test=_score(objective, penalties, *test.runs(scenario)), history=history,
                      evaluations=history[-1][0] if history else 0, seconds=time.perf_counter() - start, method=method)


def _metric_names() -> List[str]:
    from ._api import Metrics

    return list(Metrics.__dataclass_fields__)


def _bar(progress: bool, total: int) -> Any:
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm  # type: ignore[import-untyped, unused-ignore]
    except ImportError:
        return None
    return tqdm(total=total, unit="candidate", desc="tune")


def _differential_evolution(fn: _Evaluate, bounds: List[Bounds], popsize: int, max_evaluations: int, seed: int,
                            mapper: Any, record: Callable[[int, float], bool]) -> np.ndarray:
    from scipy.optimize import differential_evolution  # type: ignore[import-untyped, import-not-found, unused-ignore]

    population = popsize * len(bounds)
    generations = max_evaluations // population - 1  # the first generation is the initial population
    done = [population]

    def callback(intermediate_result: Any) -> bool:
        done[0] += population
        return record(done[0], float(intermediate_result.fun))

    out = differential_evolution(fn, bounds, popsize=popsize, maxiter=max(generations, 0), seed=seed, polish=False,
                                 updating="deferred", workers=mapper, callback=callback, tol=0, atol=0)
    if done[0] == population:  # no generation after the initial population
        record(population, float(out.fun))
    x: np.ndarray = np.asarray(out.x, dtype=float)
    return x


def _cmaes(fn: _Evaluate, bounds: List[Bounds], population: int, max_evaluations: int, seed: int,
           mapper: Any, record: Callable[[int, float], bool]) -> np.ndarray:
    try:
        from cmaes import CMA  # type: ignore[import-untyped, import-not-found, unused-ignore]
    except ImportError as e:
        raise SimulationError("method='cmaes' needs the cmaes package: pip install cmaes") from e
    b = np.array(bounds, dtype=float)
    # CMA-ES in the unit cube: every parameter on the same scale.
    opt = CMA(mean=np.full(len(b), 0.5), sigma=0.3, bounds=np.array([[0.0, 1.0]] * len(b)), seed=seed,
              population_size=max(population, 4))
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
        if record(evaluations, best_f):
            break
    return np.asarray(best_x, dtype=float)


__all__ = ["tune", "TuneResult", "FAILURE", "OBJECTIVES"]
