"""Monte Carlo sweeps: seeded perturbations, chunked batches, any executor (dask, processes)."""

from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Optional, Union

import numpy as np

from ._api import Metrics, Scenario, SimResult, simulate_batch
from .errors import ParameterError

#: Measured cost of one closed-loop step of the paper's ASMC-RBF in the Rust core, s (a 2-core
#: x86_64 machine; see the README's benchmarks). Used only to size chunks.
STEP_COST = 250e-9
#: Work per chunk that pays for a task's overhead in dask or a process pool, s.
CHUNK_SECONDS = 0.1


@dataclass
class MonteCarloResult:
    """A sweep of ``n`` runs. ``metrics`` maps each :class:`omnismc.Metrics` field to an array of
    shape (n,) or (n, 3) (NaN where a run diverged); ``diverged`` (n,) marks runs stopped by
    :class:`omnismc.DivergenceError`; ``factors`` maps each perturbed parameter to its sampled
    multipliers (n,); ``disturbance`` holds the sampled constant offsets (n, 3) and ``seeds`` the
    noise seeds (n,), all distinct. ``results`` holds the runs' traces when asked for."""

    metrics: Dict[str, np.ndarray]
    diverged: np.ndarray
    factors: Dict[str, np.ndarray]
    disturbance: np.ndarray
    seeds: np.ndarray
    chunks: int
    results: Optional[List[SimResult]] = field(default=None, repr=False)


def _run_chunk(scenarios: List[Scenario], threads: Optional[int], trajectories: bool) -> List[SimResult]:
    """One task: a Rust batch; module-level so that it pickles for remote workers."""
    return simulate_batch(scenarios, threads, trace=trajectories, raise_on_divergence=False)


def _run_chunk_args(args: tuple) -> List[SimResult]:
    return _run_chunk(*args)


def _sample(base: Scenario, n: int, perturb: Dict[str, float], seed: int) -> tuple:
    plant = base.plant_params  # a dict of the RobotParams fields
    for key, spread in perturb.items():
        if key not in plant and key != "disturbance":
            raise ParameterError(f"unknown perturb key {key!r}: expected one of {list(plant) + ['disturbance']}",
                                 field=f"perturb.{key}", expected=f"one of {list(plant) + ['disturbance']}")
        if not (isinstance(spread, (int, float)) and math.isfinite(spread) and spread >= 0):
            raise ParameterError(f"invalid perturb[{key!r}] = {spread!r}: expected a finite number >= 0",
                                 field=f"perturb.{key}", value=spread, expected="a finite number >= 0")
        if key != "disturbance" and spread >= 1:
            raise ParameterError(f"invalid perturb[{key!r}] = {spread!r}: a relative spread must be < 1",
                                 field=f"perturb.{key}", value=spread, expected="a relative spread < 1")
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
    keys = sorted(k for k in perturb if k != "disturbance")
    factors = {k: rng.uniform(1 - perturb[k], 1 + perturb[k], n) for k in keys}
    amp = float(perturb.get("disturbance", 0.0))
    disturbance = rng.uniform(-amp, amp, (n, 3)) if amp > 0 else np.zeros((n, 3))
    # Distinct by construction: consecutive seeds from a random base (Xoshiro expands each
    # through SplitMix64, so neighbouring seeds give unrelated streams).
    # Seeds are below 2**63 (TOML's integers), n of them from a base below 2**62.
    base_seed = int(rng.integers(0, 2**62))
    seeds = (np.uint64(base_seed) + np.arange(n, dtype=np.uint64)).astype(np.uint64)

    def build(j: int) -> Scenario:
        over: Dict[str, Any] = {"plant_params": {k: plant[k] * factors[k][j] for k in keys}, "seed": int(seeds[j])}
        if amp > 0:
            # Merged into the scenario's disturbance: its sinusoid, if any, is kept.
            over["disturbance"] = {"sinusoid": {"offset": disturbance[j].tolist()}}
        return base.replace(**over)

    return build, factors, disturbance, seeds


#: Chunks in flight at once on an executor: enough to keep a cluster busy, few enough that
#: the scenarios and results of a large sweep are never all in memory.
MAX_IN_FLIGHT = 64


def monte_carlo(
    scenario: Scenario,
    n: int,
    perturb: Optional[Dict[str, float]] = None,
    seed: int = 0,
    executor: Optional[Executor] = None,
    chunk_size: Union[int, str] = "auto",
    progress: bool = True,
    *,
    map: Optional[Callable[[Callable[[Any], Any], Iterable[Any]], Iterable[Any]]] = None,
    trajectories: bool = False,
    threads: Optional[int] = None,
) -> MonteCarloResult:
    """``n`` runs of ``scenario`` with the true plant, disturbance and noise seed sampled from
    a stream seeded by ``seed``.

    ``perturb`` maps a :class:`omnismc.RobotParams` field to a relative spread ``r`` (its true
    value is multiplied by ``U(1 − r, 1 + r)``) and ``"disturbance"`` to an amplitude ``a``
    (a constant disturbance ``U(−a, a)`` per axis, m/s², rad/s²); e.g. ``{"mass": 0.3,
    "wheel_friction": 0.3, "body_inertia": 0.3}``. Every run gets its own noise seed.

    Runs go in chunks of ``chunk_size`` (``"auto"``: about 0.1 s of work each) through
    ``executor.submit`` (any :class:`concurrent.futures.Executor`, e.g.
    ``dask.distributed.Client.get_executor()``), or through ``map(fn, chunks)`` (e.g. a Ray pool's
    ``map``), or, with neither, in this process on ``threads`` threads. The results are identical
    whichever way and whatever the chunk size. ``progress`` shows a tqdm bar when tqdm is
    installed and there is more than one chunk.
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ParameterError(f"invalid n = {n!r}: expected a whole number >= 1", field="n", value=n,
                             expected="a whole number >= 1")
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**64:
        raise ParameterError(f"invalid seed = {seed!r}: expected a whole number in [0, 2**64)", field="seed",
                             value=seed, expected="a whole number in [0, 2**64)")
    if executor is not None and map is not None:
        raise ParameterError("give executor or map, not both", field="map", expected="executor or map, not both")
    build, factors, disturbance, seeds = _sample(scenario, n, dict(perturb or {}), seed)
    if chunk_size == "auto":
        steps = scenario.t_end / scenario.dt
        size = max(1, int(CHUNK_SECONDS / max(steps * STEP_COST, 1e-9)))
        if executor is None and map is None:
            size *= 8  # in-process: bigger batches keep every thread busy
    elif isinstance(chunk_size, int) and not isinstance(chunk_size, bool) and chunk_size >= 1:
        size = chunk_size
    else:
        raise ParameterError(f"invalid chunk_size = {chunk_size!r}: expected 'auto' or a whole number >= 1",
                             field="chunk_size", value=chunk_size, expected="'auto' or a whole number >= 1")
    bounds = [(i, min(i + size, n)) for i in range(0, n, size)]

    def chunk(k: int) -> List[Scenario]:
        lo, hi = bounds[k]
        return [build(j) for j in range(lo, hi)]

    # Results go straight into arrays as chunks finish: a sweep keeps ~1 KB a run.
    fields_ = list(Metrics.__dataclass_fields__)
    metrics: Dict[str, np.ndarray] = {}
    diverged = np.zeros(n, dtype=bool)
    results: Optional[List[SimResult]] = [] if trajectories else None

    def store(k: int, runs: List[SimResult], scenarios: Optional[List[Scenario]]) -> None:
        lo, hi = bounds[k]
        for j, run in zip(range(lo, hi), runs):
            failed = run.failure is not None
            diverged[j] = failed
            for f in fields_:
                v = np.asarray(getattr(run.metrics, f), dtype=float)
                if f not in metrics:
                    metrics[f] = np.full((n,) + v.shape, np.nan)
                if not failed:
                    metrics[f][j] = v
        if results is not None:
            results.extend(runs)

    bar = None
    if progress and len(bounds) > 1:
        try:
            from tqdm.auto import tqdm
        except ImportError:  # progress is optional
            bar = None
        else:
            bar = tqdm(total=n, unit="run", desc="monte carlo")
    try:
        if executor is not None:
            pending: Dict[int, Any] = {}
            kept: Dict[int, List[Scenario]] = {}
            for k in range(len(bounds)):
                c = chunk(k)
                pending[k] = executor.submit(_run_chunk, c, 1, trajectories)
                if trajectories:
                    kept[k] = c
                done = k - MAX_IN_FLIGHT + 1
                if done >= 0:
                    store(done, pending.pop(done).result(), kept.pop(done, None))
                    if bar is not None:
                        bar.update(bounds[done][1] - bounds[done][0])
            for k in sorted(pending):
                store(k, pending.pop(k).result(), kept.pop(k, None))
                if bar is not None:
                    bar.update(bounds[k][1] - bounds[k][0])
        else:
            chunks_in = ((chunk(k), 1 if map is not None else threads, trajectories) for k in range(len(bounds)))
            if map is not None:
                args = list(chunks_in)
                outs: Iterable[Any] = map(_run_chunk_args, args)
                pairs = zip(range(len(bounds)), args, outs)
            else:
                pairs = ((k, a, _run_chunk_args(a)) for k, a in enumerate(chunks_in))
            for k, a, out in pairs:
                store(k, out, a[0] if trajectories else None)
                if bar is not None:
                    bar.update(bounds[k][1] - bounds[k][0])
    finally:
        if bar is not None:
            bar.close()
    return MonteCarloResult(metrics=metrics, diverged=diverged, factors=factors, disturbance=disturbance,
                            seeds=seeds, chunks=len(bounds), results=results)


__all__ = ["monte_carlo", "MonteCarloResult"]
