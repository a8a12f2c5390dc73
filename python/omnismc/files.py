"""Scenarios as TOML files: ``omnismc run FILE.toml`` and ``omnismc sweep FILE.toml``.

A file holds every field of :meth:`omnismc.Scenario.to_dict` at the top level (any subset:
missing fields keep the values of the paper preset named by ``preset``, default ``"nominal"``),
robot parameters as tables (``[params]``, ``[plant_params]``, ``[drift.target]``), the reference
as ``[reference]`` with its ``kind``, and, for sweeps, a ``[sweep]`` table with ``n``, ``seed``,
``chunk_size`` and ``[sweep.perturb]``. :func:`scenario_to_toml` writes such a file.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from ._api import PARAM_FIELDS, RobotParams, Scenario
from .errors import ParameterError


def _load_toml(text: str) -> Dict[str, Any]:
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python 3.9/3.10
        try:
            import tomli as tomllib
        except ImportError as e:
            raise ImportError("reading TOML on Python < 3.11 needs tomli: pip install 'omnismc[toml]'") from e
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ParameterError(f"invalid scenario file: {e}") from None


def _params(table: Any, where: str) -> RobotParams:
    if not isinstance(table, dict):
        raise ParameterError(f"invalid {where}: expected a table of {', '.join(PARAM_FIELDS)}")
    unknown = set(table) - set(PARAM_FIELDS)
    if unknown:
        raise ParameterError(f"unknown {where} field(s) {sorted(unknown)}: expected {list(PARAM_FIELDS)}")
    return RobotParams(**table)


def scenario_from_dict(data: Dict[str, Any]) -> Tuple[Scenario, Optional[Dict[str, Any]]]:
    """A scenario (and the sweep table, if any) from a parsed file."""
    data = dict(data)
    preset = data.pop("preset", "nominal")
    sweep = data.pop("sweep", None)
    controller = data.pop("controller", "asmc_rbf")
    for key in ("params", "plant_params"):
        if key in data:
            data[key] = _params(data[key], key)
    if isinstance(data.get("drift"), dict) and "target" in data["drift"]:
        data["drift"] = {**data["drift"], "target": _params(data["drift"]["target"], "drift.target")}
    scenario = Scenario.paper(preset, controller).replace(**data)
    if sweep is not None and not isinstance(sweep, dict):
        raise ParameterError("invalid sweep: expected a table")
    return scenario, sweep


def load_scenario(path: Union[str, Path]) -> Tuple[Scenario, Optional[Dict[str, Any]]]:
    """Reads a scenario file; returns the scenario and its ``[sweep]`` table (or None)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise ParameterError(f"cannot read scenario file {str(p)!r}: {e.strerror}") from None
    return scenario_from_dict(_load_toml(text))


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, np.ndarray):
        return _value(v.tolist())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


def scenario_to_toml(scenario: Scenario, sweep: Optional[Dict[str, Any]] = None) -> str:
    """Every field of ``scenario`` as TOML (None-valued fields are left out: they mean the
    default), with an optional ``[sweep]`` table; :func:`load_scenario` reads it back equal."""
    d = scenario.to_dict()
    lines = [f"# omnismc scenario {d['name']!r}", f"controller = {_value(d.pop('controller'))}"]
    tables: Dict[str, Dict[str, Any]] = {}
    for key, v in d.items():
        if v is None:
            continue
        if isinstance(v, RobotParams):
            tables[key] = {f: getattr(v, f) for f in PARAM_FIELDS}
        elif isinstance(v, dict):
            tables[key] = v
        else:
            lines.append(f"{key} = {_value(v)}")
    for name, table in tables.items():
        lines.append(f"\n[{name}]")
        nested = {}
        for k, v in table.items():
            if isinstance(v, RobotParams):
                nested[k] = {f: getattr(v, f) for f in PARAM_FIELDS}
            elif v is not None:
                lines.append(f"{k} = {_value(v)}")
        for k, t in nested.items():
            lines.append(f"\n[{name}.{k}]")
            lines += [f"{f} = {_value(x)}" for f, x in t.items()]
    if sweep:
        lines.append("\n[sweep]")
        perturb = sweep.get("perturb")
        lines += [f"{k} = {_value(v)}" for k, v in sweep.items() if k != "perturb"]
        if perturb:
            lines.append("\n[sweep.perturb]")
            lines += [f"{k} = {_value(v)}" for k, v in perturb.items()]
    return "\n".join(lines) + "\n"


__all__ = ["load_scenario", "scenario_from_dict", "scenario_to_toml"]
