"""What [`omnismc.tune`][omnismc.tune] minimises: the objective over a batch of plants, its penalties, and
the checked map of candidates to scores."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np

from ._api import Scenario
from ._args import refuse
from ._batch import _batch
from ._tuning_space import Vector, _Space
from .errors import ParameterError

#: The score of a candidate that fails (a plant diverges, a setting is refused, a metric has no
#: samples): worse than any real score, finite so that the optimisers' statistics stay numbers.
FAILURE = 1e9


Objective = Union[str, Callable[[Dict[str, np.ndarray]], float]]


OBJECTIVES = ("p95_steady_state_error", "max_steady_state_error", "mean_iae")


#: The metric each named objective reads.
OBJECTIVE_METRICS = {
    "p95_steady_state_error": "steady_state_error",
    "max_steady_state_error": "steady_state_error",
    "mean_iae": "iae",
}


def _objective_name(objective: Objective) -> str:
    return objective if isinstance(objective, str) else getattr(objective, "__qualname__", repr(objective))


def _raw(objective: Objective, penalties: Dict[str, float], metrics: Dict[str, np.ndarray]) -> float:
    """The objective plus the penalties on ``metrics``, NaN or infinite as it comes."""
    if callable(objective):
        out = objective(metrics)
        if (
            isinstance(out, (bool, np.bool_))
            or not isinstance(out, (numbers.Real, np.ndarray))
            or np.ndim(out) != 0
            or not np.isrealobj(out)
        ):
            shown = repr(out)
            shown = shown if len(shown) <= 80 else shown[:80] + "…"
            raise refuse(
                "objective",
                out,
                "a callable returning one real number",
                shown=_objective_name(objective),
                why=f"it returned {shown} ({type(out).__name__}), expected one real number (a score, lower is better)",
            )
        value = float(out)
    elif objective == "p95_steady_state_error":
        value = float(np.percentile(metrics["steady_state_error"], 95))
    elif objective == "max_steady_state_error":
        value = float(np.max(metrics["steady_state_error"]))
    else:  # mean_iae: the position IAE, x and y
        value = float(np.mean(metrics["iae"][:, 0] + metrics["iae"][:, 1]))
    for name, weight in penalties.items():
        value += weight * float(np.mean(metrics[name]))
    return value


def _score(
    objective: Objective, penalties: Dict[str, float], metrics: Dict[str, np.ndarray], diverged: np.ndarray
) -> float:
    if diverged.any():
        return FAILURE
    value = _raw(objective, penalties, metrics)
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

    def plants(self, scenario: Scenario) -> List[Scenario]:
        return [scenario.replace(**d) for d in self.draws]

    def results(self, scenario: Scenario) -> List[Any]:
        return _batch(self.plants(scenario), self.threads, False, False, None, None, "exact")

    def runs(self, scenario: Scenario) -> Tuple[Dict[str, np.ndarray], np.ndarray]:
        return _arrays(self.results(scenario))

    def __call__(self, x: Vector) -> float:
        try:
            plants = self.plants(self.scenario(x))
        except ParameterError:  # e.g. a limit the candidate cannot meet
            return FAILURE
        runs = _batch(plants, self.threads, False, False, None, None, "exact")
        return _score(self.objective, self.penalties, *_arrays(runs))

    def why_unscored(self, x: Vector) -> ParameterError:
        """Why candidate ``x`` scores `FAILURE`, as the error [`tune`][omnismc.tune] raises when no
        candidate could be scored."""
        head = "no candidate could be scored"

        def refused(why: str, e: ParameterError) -> ParameterError:
            return ParameterError(
                f"{head}: {why}: {e}",
                field="space",
                value=self.space.settings(x),
                expected="bounds with valid scenarios inside",
            )

        try:
            sc = self.scenario(x)
        except ParameterError as e:
            return refused("the best candidate's settings are refused", e)
        try:
            plants = self.plants(sc)
        except ParameterError as e:
            return refused("the best candidate is refused on a tuning plant", e)
        runs = _batch(plants, self.threads, False, False, None, None, "exact")
        failed = [j for j, r in enumerate(runs) if r.failure is not None]
        if failed:
            first = runs[failed[0]].failure
            return ParameterError(
                f"{head}: with every candidate tried, a plant diverges (the best: {len(failed)} of "
                f"{len(runs)} plants, plant {failed[0]}: {first})",
                field="space",
                value=self.space.settings(x),
                expected="bounds within which the plants track",
            )
        metrics, _ = _arrays(runs)
        return _why_not_finite(head, self.base, self.objective, self.penalties, metrics)


def _arrays(runs: List[Any]) -> Tuple[Dict[str, np.ndarray], np.ndarray]:
    names = list(runs[0].metrics.to_dict())
    metrics = {k: np.array([np.asarray(getattr(r.metrics, k), dtype=float) for r in runs]) for k in names}
    return metrics, np.array([r.failure is not None for r in runs])


def _why_not_finite(
    head: str,
    scenario: Scenario,
    objective: Objective,
    penalties: Dict[str, float],
    metrics: Dict[str, np.ndarray],
    where: str = "on every candidate tried",
) -> ParameterError:
    """The error for a score that is not finite although no plant diverged: an empty metric
    window, the objective itself, or a penalty."""
    value = _raw(objective, {}, metrics)
    window = (
        f"its window starts at metrics.steady_state_from = {scenario.metrics['steady_state_from']:g} s, "
        f"at or after t_end = {scenario.t_end:g} s"
    )
    if not math.isfinite(value):
        metric = OBJECTIVE_METRICS.get(objective) if isinstance(objective, str) else None
        if metric is not None and np.isnan(metrics[metric]).all():
            return ParameterError(
                f"{head}: the objective {objective} is NaN: {metric} has no samples ({window})",
                field="metrics.steady_state_from",
                value=scenario.metrics["steady_state_from"],
                expected=f"a time before t_end = {scenario.t_end:g} s",
            )
        return ParameterError(
            f"{head}: the objective {_objective_name(objective)} gives {value} {where}",
            field="objective",
            value=objective,
            expected="an objective finite on the runs",
        )
    for name, weight in penalties.items():
        mean = float(np.mean(metrics[name]))
        if not math.isfinite(weight * mean):
            why = f" ({name} has no samples: {window})" if np.isnan(metrics[name]).all() else ""
            return ParameterError(
                f"{head}: the penalty on {name} is {weight * mean}{why}",
                field=f"penalties.{name}",
                value=weight,
                expected="a penalty on a metric that is finite on the runs",
            )
    return ParameterError(
        f"{head}: every candidate scored {FAILURE:g}",
        field="space",
        value=None,
        expected="bounds with valid scenarios inside",
    )


class _Escape(Exception):
    """Carries an error of ours through the optimiser (scipy turns a ``ValueError`` raised by the
    map into a ``RuntimeError`` of its own); [`tune`][omnismc.tune] raises the error it carries."""

    def __init__(self, error: BaseException) -> None:
        super().__init__(str(error))
        self.error = error


def _is_score(v: Any) -> bool:
    """What a candidate's score is (see `_score`): a finite real number, not a bool."""
    if not isinstance(v, numbers.Real) or isinstance(v, (bool, np.bool_)):
        return False
    try:
        return math.isfinite(float(v))
    except Exception:  # a number whose float() fails
        return False


def _checked_map(mapper: Any, executor: Any) -> Callable[[Any, Any], List[float]]:
    """``mapper`` with its output checked: one real number per candidate given."""

    def run(fn: Any, candidates: Any) -> List[float]:
        try:
            return checked(fn, candidates)
        except Exception as e:  # ours, the objective's, the executor's: through scipy unchanged
            raise _Escape(e) from None

    def checked(fn: Any, candidates: Any) -> List[float]:
        xs = list(candidates)
        out = list(mapper(fn, xs))
        if len(out) != len(xs):
            raise refuse(
                "executor",
                executor,
                "an executor whose map(fn, items) returns one result per item",
                why=f"its map returned {len(out)} results for {len(xs)} candidates",
            )
        bad = next((i for i, v in enumerate(out) if not _is_score(v)), None)
        if bad is not None:
            raise refuse(
                "executor",
                executor,
                "an executor whose map(fn, items) returns fn's results",
                why=f"its map returned {out[bad]!r}, not a score (a finite number)",
            )
        return [float(v) for v in out]

    return run
