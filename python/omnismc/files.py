"""Scenarios as TOML files: ``omnismc run FILE.toml`` and ``omnismc sweep FILE.toml``.

A file holds scenario fields at the top level, as ``Scenario.to_toml()`` writes them (any
subset: a missing field takes its default, the paper's nominal value), read and written by the
Rust core; a sweep's settings go in a ``[sweep]`` table (``n``, ``seed``, ``chunk_size`` and
``[sweep.perturb]``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Optional, Tuple, Union

from . import _core
from ._api import Scenario
from .errors import ParameterError


def load_scenario(path: Union[str, Path], tables: Optional[Tuple[str, ...]] = None) -> Tuple[Scenario, Any]:
    """Reads a scenario file; returns the scenario and its ``[sweep]`` table (or None). With
    ``tables``, the named top-level tables are taken out instead, returned as a dict."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ParameterError(f"cannot read scenario file {str(p)!r}: {e}", field="", value=str(p),
                             expected="a readable UTF-8 TOML file") from None
    scenario, extra = _core.read_toml(text, list(tables or ("sweep",)))
    if tables is not None:
        return scenario, extra
    sweep = extra.get("sweep")
    if sweep is not None and not isinstance(sweep, dict):
        raise ParameterError("invalid sweep: expected a table", field="sweep", value=sweep, expected="a table")
    return scenario, sweep


def scenario_to_toml(scenario: Scenario, sweep: Optional[Dict[str, Any]] = None) -> str:
    """``scenario`` as TOML with an optional ``[sweep]`` table; :func:`load_scenario` reads it
    back equal."""
    return _core.write_toml(scenario, {"sweep": sweep} if sweep else {})


__all__ = ["load_scenario", "scenario_to_toml"]
