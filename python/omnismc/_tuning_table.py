"""The tables of a tuning (``TuneResult.to_pandas``): one row per candidate scored, or one per
generation (the search's history), with the tuned parameters' units."""

from __future__ import annotations

import re
from typing import Any, Callable, Dict, List, Sequence, Tuple

import numpy as np

from ._extras import require

#: A candidate scored: its generation (1, 2, …), its values in the order of the tuned
#: parameters and its score.
Candidate = Tuple[int, List[float], float]

#: The unit of a tuned field by its path (per axis ``(x, y, φ)`` where they differ); a path not
#: here has no unit on record ("").
FIELD_UNITS: Dict[str, Tuple[str, str, str]] = {
    "surface.lambda": ("1/s", "1/s", "1/s"),
    "surface.eta": ("m/s²", "m/s²", "rad/s²"),
    "surface.switching.saturation": ("m/s", "m/s", "m/s"),
    "surface.switching.tanh": ("m/s", "m/s", "m/s"),
    "control_period": ("s", "s", "s"),
    "compute_delay": ("s", "s", "s"),
    "params.mass": ("kg", "kg", "kg"),
    "params.body_inertia": ("kg·m²", "kg·m²", "kg·m²"),
    "params.wheel_distance": ("m", "m", "m"),
    "params.wheel_radius": ("m", "m", "m"),
    "params.wheel_friction": ("kg·m²/s", "kg·m²/s", "kg·m²/s"),
    "params.wheel_inertia": ("kg·m²", "kg·m²", "kg·m²"),
}
#: The unit of each built-in objective.
OBJECTIVE_UNITS = {"p95_steady_state_error": "m", "max_steady_state_error": "m", "mean_iae": "m·s"}


def parameter_unit(name: str) -> str:
    """The unit of a tuned parameter named as ``TuneResult.parameters`` names it: a field path,
    with ``[axis]`` when tuned per axis (``"surface.eta[2]"`` → ``"rad/s²"``); "" when none is
    on record."""
    match = re.fullmatch(r"(.*)\[(\d+)\]", name)
    path, axis = (match.group(1), int(match.group(2))) if match else (name, 0)
    units = FIELD_UNITS.get(path)
    return units[min(axis, 2)] if units else ""


def recording(mapper: Callable[[Any, Any], Any], into: List[Candidate]) -> Callable[[Any, Any], List[float]]:
    """``mapper`` (``map``-like: ``mapper(fn, candidates)`` → their scores), each call one
    generation, recording every candidate and its score ``into``."""

    def scored(fn: Any, candidates: Any) -> List[float]:
        xs = [np.asarray(x, dtype=float) for x in candidates]
        scores = list(mapper(fn, xs))
        generation = 1 + (into[-1][0] if into else 0)
        into.extend((generation, [float(v) for v in x], float(s)) for x, s in zip(xs, scores))
        return scores

    return scored


def candidates_frame(result: Any) -> Any:
    """Every candidate ``result`` (a ``TuneResult``) scored, a row each, in the order scored:
    the columns ``generation``, ``candidate`` (its index in its generation, from 0), each tuned
    parameter by its name, ``objective`` (its score; lower is better) and ``best_so_far``
    (whether no candidate before scored lower); ``attrs["units"]``: each column's unit."""
    pd = require("pandas", "pandas", "TuneResult.to_pandas()")
    rows: Sequence[Candidate] = result.candidates
    generation = np.array([g for g, _, _ in rows], dtype=np.int64)
    values = np.array([x for _, x, _ in rows], dtype=float).reshape(len(rows), len(result.parameters))
    score = np.array([s for _, _, s in rows], dtype=float)
    starts = np.searchsorted(generation, generation, side="left")
    before = np.minimum.accumulate(np.concatenate([[np.inf], score]))[:-1]
    cols: Dict[str, Any] = {"generation": generation, "candidate": np.arange(len(rows)) - starts}
    cols.update({name: values[:, i] for i, name in enumerate(result.parameters)})
    cols.update({"objective": score, "best_so_far": score < before})
    df = pd.DataFrame(cols)
    df.index.name = "evaluation"
    units = {name: parameter_unit(name) for name in result.parameters}
    df.attrs["units"] = {"generation": "", "candidate": "", **units, "objective": result.objective_unit}
    df.attrs.update(seed=result.seed, test_seed=result.test_seed, method=result.method)
    return df


def generations_frame(result: Any) -> Any:
    """The search's history, a row per generation indexed by ``generation`` (1, 2, …):
    ``evaluations`` (candidates scored so far), ``best`` (the best score so far) and the best
    candidate's value of each tuned parameter; ``attrs["units"]`` as ``candidates_frame``'s."""
    pd = require("pandas", "pandas", "TuneResult.to_pandas()")
    cols: Dict[str, Any] = {
        "evaluations": np.array([e for e, _ in result.history], dtype=np.int64),
        "best": np.array([b for _, b in result.history], dtype=float),
    }
    values = np.array(result.history_best, dtype=float).reshape(len(result.history_best), len(result.parameters))
    if len(values) == len(result.history):
        cols.update({name: values[:, i] for i, name in enumerate(result.parameters)})
    df = pd.DataFrame(cols, index=pd.RangeIndex(1, len(result.history) + 1, name="generation"))
    units = {name: parameter_unit(name) for name in result.parameters}
    df.attrs["units"] = {"evaluations": "", "best": result.objective_unit, **units}
    return df


def objective_unit(objective: Any, penalties: Dict[str, float]) -> str:
    """The unit of ``tune``'s objective: a built-in one's without penalties, else "" (a
    callable's, or a sum of metrics of several units)."""
    return OBJECTIVE_UNITS.get(objective, "") if isinstance(objective, str) and not penalties else ""
