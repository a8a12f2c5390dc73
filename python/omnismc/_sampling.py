"""What Monte Carlo sweeps (`omnismc.montecarlo`) and tunings (`omnismc.tuning`) share:
the seeded draws of perturbed plants and the
memory a sweep may keep (the argument rules are `omnismc._args`)."""

from __future__ import annotations

import math
import os
from typing import Any, Callable, Dict, List, Tuple

import numpy as np

from ._args import nonnegative as _real
from ._args import refuse, unknown
from ._core import Scenario
from .errors import ParameterError

#: Every seed (a scenario's, a sweep's, a tuning's) is a whole number in [0, SEED_END).
SEED_END = 2**63


def _sample(base: Scenario, n: int, perturb: Dict[str, Any], seed: int) -> Tuple[Any, ...]:
    plant = base.plant_params  # a dict of the RobotParams fields
    known = list(plant) + ["disturbance"]
    spreads: Dict[str, float] = {}
    for key, spread in perturb.items():
        if key not in known:
            raise unknown(f"perturb.{key}", spread, f"perturb key {key!r}", known)
        spreads[key] = _real(f"perturb.{key}", spread)
        if key != "disturbance" and spreads[key] >= 1:
            raise refuse(f"perturb.{key}", spread, "a relative spread < 1", why="a relative spread must be < 1")
        # The draws' extremes must be numbers: U(−a, a) needs 2a, a factor gives value × (1 + r).
        extreme = 2 * spreads[key] if key == "disturbance" else plant[key] * (1 + spreads[key])
        if not math.isfinite(extreme):
            what = (
                f"the draw U(-{spread!r}, {spread!r}) overflows"
                if key == "disturbance"
                else f"{key} × (1 + {spread!r}) = {plant[key]:g} × {1 + spreads[key]:g} overflows"
            )
            expected = (
                f"an amplitude at most {_MAX_AMPLITUDE:g}"
                if key == "disturbance"
                else "a spread whose extremes are finite"
            )
            raise refuse(f"perturb.{key}", spread, expected, why=what)
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
    keys = sorted(k for k in spreads if k != "disturbance")
    factors = {k: rng.uniform(1 - spreads[k], 1 + spreads[k], n) for k in keys}
    amp = spreads.get("disturbance", 0.0)
    disturbance = rng.uniform(-amp, amp, (n, 3)) if amp > 0 else np.zeros((n, 3))
    # Distinct by construction: consecutive seeds from a random base (Xoshiro expands each
    # through SplitMix64, so neighbouring seeds give unrelated streams); below 2**63 for TOML.
    base_seed = int(rng.integers(0, 2**62))
    seeds = (np.uint64(base_seed) + np.arange(n, dtype=np.uint64)).astype(np.uint64)

    def draw(j: int) -> Dict[str, Any]:
        """Run j's overrides: its plant, its noise seed, its constant disturbance."""
        over: Dict[str, Any] = {
            "plant_params": {k: plant[k] * float(factors[k][j]) for k in keys},
            "seed": int(seeds[j]),
        }
        if amp > 0:
            # Merged into the scenario's disturbance: its sinusoid, if any, is kept.
            over["disturbance"] = {"sinusoid": {"offset": disturbance[j].tolist()}}
        return over

    def build(j: int) -> Scenario:
        return _build(base, draw(j), j, perturb)

    return build, factors, disturbance, seeds, draw


#: The largest disturbance amplitude whose draws U(−a, a) do not overflow.
_MAX_AMPLITUDE = np.finfo(np.float64).max / 2


def _build(base: Scenario, over: Dict[str, Any], j: int, perturb: Dict[str, Any]) -> Scenario:
    """``base`` with run ``j``'s draw ``over``; a draw the scenario refuses is an error naming the
    ``perturb`` key behind it."""
    try:
        return base.replace(**over)
    except ParameterError as e:
        field_ = e.field or ""
        key = None
        if field_.startswith("plant_params."):
            key = field_.split(".")[1].split("[")[0]
        elif field_.startswith("plant_params"):
            key = next((k for k in sorted(perturb) if k != "disturbance"), None)
        elif field_.startswith("disturbance"):
            key = "disturbance"
        if key is None or key not in perturb:
            raise
        raise refuse(
            f"perturb.{key}",
            perturb[key],
            "a spread whose draws give valid scenarios",
            why=f"run {j}'s draw gives a scenario that is refused: {e}",
        ) from e


def _valid_draws(
    base: Scenario, draw: Callable[[int], Dict[str, Any]], n: int, perturb: Dict[str, Any]
) -> List[Dict[str, Any]]:
    """The draws of runs 0…n−1, each checked on ``base`` (see `_build`)."""
    out = []
    for j in range(n):
        over = draw(j)
        _build(base, over, j, perturb)
        out.append(over)
    return out


def _memory_limit() -> int:
    """What a sweep may keep, bytes: half the physical memory, and no more than half of what the
    process's address-space limit (``ulimit -v``, ``prlimit --as``) leaves it. Past that limit an
    allocation in the core fails, and Rust aborts the process rather than raise."""
    return _memory_room() // 2


def _memory_room() -> int:
    """What this process can still allocate, bytes: the physical memory, and no more than what
    its address-space limit (``ulimit -v``, ``prlimit --as``) leaves it."""
    try:
        room = int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        room = 16 << 30
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):  # pragma: no cover - not POSIX
        return room
    if soft == resource.RLIM_INFINITY:
        return room
    return min(room, max(0, soft - _address_space_in_use()))


def _address_space_in_use() -> int:
    """This process's virtual memory now, bytes (0 where /proc does not say)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError, AttributeError):
        return 0
