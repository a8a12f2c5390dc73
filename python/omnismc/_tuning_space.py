"""The tuned fields of [`omnismc.tune`][omnismc.tune]: their paths in a scenario's dict, sizes and bounds,
and candidates written into scenarios."""

from __future__ import annotations

import math
import numbers
import sys
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._api import Scenario
from ._args import refuse
from .errors import ParameterError

Bounds = Tuple[float, float]


#: A candidate: the tuned parameters in the order of the space.
Vector = Union[Sequence[float], np.ndarray]


#: Fields that set the robot, the task or how a run is simulated and measured, not what the
#: controller does: tuning them games the objective (a shorter ``t_end`` ends the run before
#: its errors, a lighter true plant is easier to track). ``params``, the controller's model of
#: the robot, stays tunable.
UNTUNABLE = (
    "t_end",
    "dt",
    "state_bound",
    "record_every",
    "metrics",
    "plant_params",
    "drift",
    "disturbance",
    "noise",
    "initial_state",
    "reference",
)


def _untunable(path: str) -> bool:
    return path.split(".")[0] in UNTUNABLE


def _unused(d: Any, path: str) -> bool:
    """Whether ``path`` is the scenario's ``surface``, which the sliding-mode family does not use
    (its surface and reaching law are ``controller.sliding_mode``'s)."""
    controller = d.get("controller") if isinstance(d, dict) else None
    return path.split(".")[0] == "surface" and isinstance(controller, dict) and "sliding_mode" in controller


def _lookup(d: Any, path: str) -> Any:
    for key in path.split("."):
        if not isinstance(d, dict) or key not in d:
            raise KeyError(key)
        d = d[key]
    return d


def _tunable(d: Any, prefix: str = "") -> List[str]:
    """The paths of ``d`` (a ``Scenario.to_dict()``) that hold a real number or a vector of them."""
    out: List[str] = []
    for key, v in d.items():
        if isinstance(v, dict):
            out += _tunable(v, f"{prefix}{key}.")
        elif isinstance(v, float) or (isinstance(v, list) and v and all(isinstance(x, float) for x in v)):
            if not _untunable(f"{prefix}{key}"):
                out.append(f"{prefix}{key}")
    return out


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
    def parse(cls, scenario: Scenario, space: Dict[str, Any]) -> _Space:
        if not isinstance(space, dict) or not space:
            raise refuse("space", space, "a dict of field paths to (low, high)")
        fields = scenario.to_dict()
        out = cls([], [], [], [])
        for path, b in space.items():
            try:
                current = _lookup(fields, path)
            except KeyError:
                raise cls._unknown(fields, path, b) from None
            if _untunable(path):
                raise ParameterError(
                    f"field {path!r} sets the robot, the task or how the run is simulated or measured, not the "
                    "controller: it cannot be tuned (fix it in the scenario)",
                    field=f"space.{path}",
                    value=b,
                    expected="a controller, surface or other real-valued setting of the closed loop",
                )
            pair = cls._pair(path, b)
            if isinstance(current, int) and not isinstance(current, bool):
                raise ParameterError(
                    f"field {path!r} is a whole number: only real-valued fields can be tuned",
                    field=f"space.{path}",
                    value=b,
                    expected="a real-valued scenario field",
                )
            if isinstance(current, list) and all(isinstance(v, float) for v in current):
                if pair is not None:
                    out._add(path, 1, len(current), [pair])
                elif (
                    isinstance(b, (list, tuple))
                    and len(b) == len(current)
                    and all(isinstance(x, (list, tuple)) for x in b)
                ):
                    pairs = [cls._pair(f"{path}[{i}]", x) for i, x in enumerate(b)]
                    bad = next((i for i, p in enumerate(pairs) if p is None), None)
                    if bad is not None:
                        raise cls._bad(f"{path}[{bad}]", b[bad])
                    out._add(path, len(current), len(current), [p for p in pairs if p is not None])
                else:
                    raise cls._bad(
                        path, b, f"(low, high) with low < high, both finite, or {len(current)} of them (one per axis)"
                    )
            elif isinstance(current, float):
                if pair is None:
                    raise cls._bad(path, b)
                out._add(path, 1, None, [pair])
            else:
                raise ParameterError(
                    f"field {path!r} holds {current!r}: only numbers and vectors of numbers can be tuned",
                    field=f"space.{path}",
                    value=b,
                    expected="a numeric scenario field",
                )
        out._ends_valid(scenario)
        return out

    def _ends_valid(self, scenario: Scenario) -> None:
        """Refuses bounds that reach values the fields cannot take (``surface.lambda: (-10, 10)``),
        checked at the lows and at the highs: every candidate would score FAILURE there."""
        for which, ends in (("low", [b[0] for b in self.bounds]), ("high", [b[1] for b in self.bounds])):
            try:
                scenario.replace(**self.patch(ends))
            except ParameterError as e:
                raise refuse(
                    f"space.{e.field}",
                    e.value,
                    f"bounds within what the field takes: {e.expected}",
                    option="space",
                    shown="",
                    why=f"at the {which} ends of its bounds the scenario is refused: {e}",
                ) from None

    @staticmethod
    def _unknown(fields: Any, path: str, b: Any) -> ParameterError:
        """The error for a path this scenario does not have: where it stops, and the paths it has."""
        d: Any = fields
        keys = path.split(".")
        depth, key = 0, keys[0]
        for key in keys:
            if not isinstance(d, dict) or key not in d:
                break
            d = d[key]
            depth += 1
        where = ".".join(keys[:depth])
        if isinstance(d, dict):
            inside = f"{where!r} holds {sorted(d)}" if where else "the scenario has no such field"
            why = f"{inside}, not {key!r}" if where else inside
        else:
            why = f"{where!r} is {d!r} in this scenario"
        tunable = ", ".join(p for p in _tunable(fields) if not _unused(fields, p))
        return ParameterError(
            f"unknown field {path!r} in space: {why}; the real-valued fields of this scenario are {tunable}",
            field=f"space.{path}",
            value=b,
            expected=f"a real-valued field of this scenario: {tunable}",
        )

    def _add(self, path: str, size: int, vector: Optional[int], bounds: List[Bounds]) -> None:
        self.paths.append(path)
        self.sizes.append(size)
        self.vectors.append(vector)
        self.bounds.extend(bounds)

    @staticmethod
    def _pair(path: str, b: Any) -> Optional[Bounds]:
        if (
            isinstance(b, (list, tuple))
            and len(b) == 2
            and all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in b)
        ):
            lo, hi = float(b[0]), float(b[1])
            if math.isfinite(lo) and math.isfinite(hi) and lo < hi:
                return lo, hi
        return None

    @staticmethod
    def _bad(path: str, b: Any, expected: str = "(low, high) with low < high, both finite") -> ParameterError:
        return refuse(f"space.{path}", b, expected, option=f"space[{path!r}]")

    def names(self) -> List[str]:
        """The name of each tuned parameter: its path, with ``[axis]`` when tuned per axis."""
        out: List[str] = []
        for path, size in zip(self.paths, self.sizes):
            out += [path] if size == 1 else [f"{path}[{i}]" for i in range(size)]
        return out

    def settings(self, x: Vector) -> Dict[str, Any]:
        out: Dict[str, Any] = {}
        i = 0
        for path, size, vector in zip(self.paths, self.sizes, self.vectors):
            values = [float(v) for v in x[i : i + size]]
            i += size
            out[path] = values[0] if vector is None else (values * vector if size == 1 else values)
        return out

    def patch(self, x: Vector) -> Dict[str, Any]:
        patch: Dict[str, Any] = {}
        for path, value in self.settings(x).items():
            patch = _merge(patch, _nested(path, value))
        return patch


def gain_space(scenario: Scenario, spread: float = 4.0) -> Dict[str, List[Bounds]]:
    """A search space for [`tune`][omnismc.tune] over ``scenario``'s controller gains.

    Each of ``scenario.gain_paths`` (``surface.lambda`` and ``surface.eta`` for SMC and ASMC-RBF,
    with the ASMC-RBF's learning rate; for the sliding-mode family its parts' gains, e.g.
    ``controller.sliding_mode.surface.integral.k_i``) per axis, from its value / ``spread`` to its
    value × ``spread``. A gain that is 0 on an axis (an adaptive gain's ``decay`` of 0) is left
    out: it has no scale. A ``spread`` so wide that a bound is no normal finite float
    (25 × 1e308) is refused, naming the gain it overflows.

    Parameters
    ----------
    scenario : Scenario
        The scenario whose gains span the space.
    spread : float, default 4.0
        The factor each bound is from the gain (> 1).

    Returns
    -------
    dict of str to list of (float, float)
        A field path to its bounds per axis, as ``tune``'s ``space`` takes it.

    Raises
    ------
    ParameterError
        ``scenario`` is not a [`Scenario`][omnismc.Scenario], or ``spread`` is not above 1 or
        makes a bound overflow or underflow.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.tuning import gain_space
    >>> gain_space(omnismc.paper_scenario("smc"), 2.0)["surface.lambda"]
    [(12.5, 50.0), (12.5, 50.0), (29.0, 116.0)]
    """
    from ._args import real

    if not isinstance(scenario, Scenario):
        raise refuse("scenario", scenario, "an omnismc.Scenario")
    spread = real("spread", spread, 1.0, open_lo=True)
    fields = scenario.to_dict()
    space: Dict[str, List[Bounds]] = {}
    for path in scenario.gain_paths:
        values = _lookup(fields, path)
        if all(isinstance(v, float) and v > 0 for v in values):
            bounds = [(v / spread, v * spread) for v in values]
            # A spread so wide that a bound overflows, or underflows to a subnormal, spans no gain.
            normal = [sys.float_info.min <= lo and hi < math.inf for lo, hi in bounds]
            bad = next((i for i, ok in enumerate(normal) if not ok), None)
            if bad is not None:
                raise refuse(
                    "spread",
                    spread,
                    "a spread > 1 with which each gain's value / spread and value × spread stay normal finite numbers",
                    why=f"{path}[{bad}] = {values[bad]!r} spans {bounds[bad]}, beyond what a float holds",
                )
            space[path] = bounds
    return space
