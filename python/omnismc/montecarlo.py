"""Monte Carlo sweeps: seeded perturbations, chunked batches, any executor (dask, processes)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Optional, Tuple, Union

import numpy as np

from . import _core
from ._api import METRIC_UNITS, STEP_COST, Metrics, Scenario, SimResult, _warn_short
from ._args import flag as _flag
from ._args import one_of as _one_of
from ._args import refuse as _refuse
from ._args import whole as _whole
from ._batch import _batch, _refuse_f32_in_python
from ._extras import optional, require
from ._sampling import SEED_END, _memory_limit, _sample
from .errors import ParameterError, SweepError

#: Work per chunk that pays for a task's overhead in dask or a process pool, s.
CHUNK_SECONDS = 0.1
#: The axes of per-axis quantities, as column names end: ``iae_x``, ``offset_phi``.
AXES = ("x", "y", "phi")
#: Bytes a sweep keeps per run (metrics, factors, offsets, seed, flags), for the memory check.
BYTES_PER_RUN = 8 * (8 + 7 * 3) + 8 * 7 + 8 * 3 + 8 + 2


@dataclass
class MonteCarloResult:
    """A sweep of ``n`` runs (what [`monte_carlo`][omnismc.monte_carlo] returns).

    Attributes
    ----------
    metrics : dict of str to numpy.ndarray
        Each [`Metrics`][omnismc.Metrics] field, an array of shape (n,) or (n, 3), in the field's
        unit (NaN where a run diverged or did not complete).
    diverged : numpy.ndarray of bool, shape (n,)
        The runs stopped by [`DivergenceError`][omnismc.errors.DivergenceError].
    factors : dict of str to numpy.ndarray
        Each perturbed parameter's sampled multipliers, shape (n,).
    disturbance : numpy.ndarray, shape (n, 3)
        The sampled constant offsets, m/s², m/s², rad/s².
    seeds : numpy.ndarray, shape (n,)
        The runs' noise seeds, all distinct.
    chunks : int
        The chunks the runs went in.
    results : list of SimResult or None
        The runs' traces, when asked for (``trajectories=True``).
    completed : numpy.ndarray of bool or None
        The runs that finished (all of them, unless the sweep failed: see
        [`SweepError`][omnismc.errors.SweepError]).
    lanes_isa : tuple of str
        The instruction sets the SIMD lanes ran with (sorted; empty when every run went alone:
        see [`lanes_info`][omnismc.lanes_info]).
    precision : tuple of str
        The floating-point types the runs ran in, as each run's
        [`SimResult.precision`][omnismc.SimResult.precision] (sorted: ``("f32",)`` for a sweep with
        ``precision="f32"``, ``("f64",)`` otherwise).

    Examples
    --------
    >>> import omnismc
    >>> sweep = omnismc.monte_carlo(omnismc.paper_scenario(t_end=3.0), 8, {"mass": 0.3}, progress=False)
    >>> sweep.metrics["steady_state_error"].shape, bool(sweep.diverged.any())
    ((8,), False)
    >>> bool(((sweep.factors["mass"] >= 0.7) & (sweep.factors["mass"] <= 1.3)).all())
    True
    """

    metrics: Dict[str, np.ndarray]
    diverged: np.ndarray
    factors: Dict[str, np.ndarray]
    disturbance: np.ndarray
    seeds: np.ndarray
    chunks: int
    results: Optional[List[SimResult]] = field(default=None, repr=False)
    completed: Optional[np.ndarray] = None
    lanes_isa: Tuple[str, ...] = ()
    precision: Tuple[str, ...] = ()

    def to_dict(self) -> Dict[str, np.ndarray]:
        """A column per quantity, a row per run, as [`to_pandas`][omnismc.MonteCarloResult.to_pandas]
        and ``omnismc sweep --csv`` name them.

        Returns
        -------
        dict of str to numpy.ndarray
            ``seed``, ``diverged``, ``completed``, each perturbed parameter's factor
            (``mass_factor`` …), the constant disturbance (``offset_x``, ``offset_y``,
            ``offset_phi``) and every metric, per-axis ones as ``iae_x``, ``iae_y``, ``iae_phi``; their
            units in [`units`][omnismc.MonteCarloResult.units].
        """
        n = len(self.diverged)
        cols: Dict[str, np.ndarray] = {
            "seed": np.asarray(self.seeds, dtype=np.uint64),
            "diverged": np.asarray(self.diverged, dtype=bool),
            "completed": (np.ones(n, dtype=bool) if self.completed is None else np.asarray(self.completed, dtype=bool)),
        }
        cols.update({f"{k}_factor": np.asarray(v, dtype=float) for k, v in self.factors.items()})
        cols.update({f"offset_{a}": self.disturbance[:, i] for i, a in enumerate(AXES)})
        for k, v in self.metrics.items():
            if v.ndim == 1:
                cols[k] = v
            else:
                cols.update({f"{k}_{a}": v[:, i] for i, a in enumerate(AXES)})
        return cols

    @property
    def units(self) -> Dict[str, str]:
        """The unit of each column of [`to_dict`][omnismc.MonteCarloResult.to_dict]: ``""`` for a
        count, a flag or a seed, ``"1"`` for a factor; ``u`` is the wheels' drive input.
        """
        units: Dict[str, str] = {"run": "", "seed": "", "diverged": "", "completed": ""}
        units.update({f"{k}_factor": "1" for k in self.factors})
        units.update({"offset_x": "m/s²", "offset_y": "m/s²", "offset_phi": "rad/s²"})
        for k in self.metrics:
            unit = METRIC_UNITS.get(k, "")
            if isinstance(unit, tuple):
                units.update({f"{k}_{a}": u for a, u in zip(AXES, unit)})
            else:
                units[k] = unit
        return units

    def to_pandas(self) -> Any:
        """The sweep as a ``pandas.DataFrame``, a row per run. Needs pandas (``pip install pandas``).

        Returns
        -------
        pandas.DataFrame
            Indexed by ``run`` (0 … n − 1), the columns of
            [`to_dict`][omnismc.MonteCarloResult.to_dict]; ``df.attrs["units"]`` holds
            [`units`][omnismc.MonteCarloResult.units].

        Raises
        ------
        MissingExtraError
            pandas is not installed.
        """
        pd = require("pandas", "pandas", "MonteCarloResult.to_pandas()")
        df = pd.DataFrame(self.to_dict(), index=pd.RangeIndex(len(self.diverged), name="run"))
        df.attrs["units"] = self.units
        return df


#: The largest chunk ``chunk_size="auto"`` makes, runs: enough to keep every thread and lane
#: busy, small enough that a chunk's scenarios (a few KB each) fit under a tight memory limit.
MAX_AUTO_CHUNK = 4096


def _run_chunk(
    scenarios: List[Scenario],
    threads: Optional[int],
    trajectories: bool,
    controller: Any = None,
    precision: str = "exact",
    lanes_isa: Optional[str] = None,
) -> List[SimResult]:
    """One task: a Rust batch; module-level so that it pickles for remote workers."""
    return _batch(scenarios, threads, trajectories, False, controller, None, precision, lanes_isa)


def _run_chunk_args(args: Tuple[Any, ...]) -> List[SimResult]:
    return _run_chunk(*args)


#: Chunks in flight at once on an executor: enough to keep a cluster busy, few enough that
#: the scenarios and results of a large sweep are never all in memory.
MAX_IN_FLIGHT = 64


def monte_carlo(
    scenario: Scenario,
    n: int,
    perturb: Optional[Dict[str, float]] = None,
    seed: int = 0,
    executor: Optional[Any] = None,
    chunk_size: Union[int, str] = "auto",
    progress: bool = True,
    *,
    map: Optional[Callable[[Callable[[Any], Any], Iterable[Any]], Iterable[Any]]] = None,
    trajectories: bool = False,
    threads: Optional[int] = None,
    controller: Any = None,
    precision: str = "exact",
    lanes_isa: Optional[str] = None,
) -> MonteCarloResult:
    """``n`` runs of ``scenario`` with the true plant, disturbance and noise seed sampled.

    Runs go in chunks of ``chunk_size`` through ``executor.submit``, or through
    ``map(fn, chunks)``, or, with neither, in this process on ``threads`` threads. The results are
    identical whichever way, on any number of threads and whatever the chunk size. The runs of a
    chunk step together in SIMD lanes, 8 at a time. Ctrl-C stops an in-process sweep within about
    20 ms (``KeyboardInterrupt``).

    Parameters
    ----------
    scenario : Scenario
        The nominal scenario the runs are drawn around.
    n : int
        The number of runs (≥ 1).
    perturb : dict of str to float, optional
        A [`RobotParams`][omnismc.RobotParams] field to a relative spread ``r`` (its true value is
        multiplied by ``U(1 − r, 1 + r)``), and ``"disturbance"`` to an amplitude ``a`` (a constant
        disturbance ``U(−a, a)`` per axis, m/s², rad/s², added to the scenario's); e.g.
        ``{"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3}``. Every run gets its own
        noise seed.
    seed : int, default 0
        Seeds the draws: a whole number in [0, 2**63), as a scenario's seed is.
    executor : concurrent.futures.Executor, optional
        Runs the chunks (e.g. ``dask.distributed.Client.get_executor()``).
    chunk_size : int or "auto", default "auto"
        Runs a chunk (``"auto"``: about 0.1 s of work each).
    progress : bool, default True
        Shows a tqdm bar when tqdm is installed and there is more than one chunk.
    map : callable, optional
        ``map(fn, chunks)`` in place of an executor (e.g. a Ray pool's ``map``).
    trajectories : bool, default False
        Keeps every run's trace in ``results``.
    threads : int, optional
        Threads of an in-process sweep; None: one per core.
    controller : callable or object, optional
        Your own, as for [`simulate`][omnismc.simulate] (it must pickle to go to an executor's
        workers).
    precision : str, default "exact"
        As for [`simulate_batch`][omnismc.simulate_batch]: ``"exact"`` gives every run bit for bit
        as [`simulate`][omnismc.simulate] would, as does ``"fast"`` (now the same); ``"f32"`` trades
        that for speed: every run in the f32 lanes (a chunk's last group of one too), its tracking
        figures a few f32 ulps of the position from f64's with a boundary layer, tens of ulps and
        of percent under sign switching (the measured table: docs/benchmarks.md, "f32 accuracy");
        every firmware-realism option and a drifting plant run in it too. Neither the chunk size
        nor the threads nor the executor moves an f32 run.
    lanes_isa : str, optional
        The lanes' instruction set as for [`simulate_batch`][omnismc.simulate_batch] (on an
        executor's workers it must run on theirs); the result's ``lanes_isa`` says which ran.

    Returns
    -------
    MonteCarloResult
        The sampled factors, disturbances and seeds and every run's metrics.

    Raises
    ------
    ParameterError
        An invalid argument, naming it; a sweep whose results would take more than half the
        physical memory, at ``n``; a Python ``controller`` with ``"f32"``, at ``precision``;
        all before any run.
    SweepError
        A task failed: its ``partial`` keeps every finished run; the chunks not yet started are
        cancelled.

    Warns
    -----
    ShortRunWarning
        ``scenario`` ends before its steady-state window.

    Examples
    --------
    >>> import omnismc
    >>> sweep = omnismc.monte_carlo(omnismc.paper_scenario(t_end=3.0), 16, {"mass": 0.3}, seed=1, progress=False)
    >>> df = sweep.to_pandas()
    >>> len(df), df.attrs["units"]["steady_state_error"]
    (16, 'm')
    """
    if not isinstance(scenario, Scenario):
        raise _refuse("scenario", scenario, "an omnismc.Scenario")
    progress, trajectories = _flag("progress", progress), _flag("trajectories", trajectories)
    n = _whole("n", n, 1)
    seed = _whole("seed", seed, 0, SEED_END)
    if executor is not None and map is not None:
        raise ParameterError("give executor or map, not both", field="map", expected="executor or map, not both")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise _refuse("executor", executor, "a concurrent.futures.Executor (with submit)")
    if map is not None and not callable(map):
        raise _refuse("map", map, "a callable map(fn, iterable)")
    if perturb is not None and not isinstance(perturb, dict):
        raise _refuse("perturb", perturb, "a dict of spreads")
    if precision != "scalar":  # its name before 0.2
        _one_of("precision", precision, _core.PRECISIONS)
    _refuse_f32_in_python(precision, controller, None)
    if lanes_isa is not None:
        _core.simulate_batch([], lanes_isa=lanes_isa)  # the core's rules: a ParameterError naming it
    need = n * BYTES_PER_RUN
    if need > _memory_limit():
        raise _refuse(
            "n",
            n,
            f"at most {_memory_limit() // BYTES_PER_RUN} runs here",
            why=f"the sweep's results need {need / 1e9:.3g} GB, more than half of the memory this process may use "
            "(the machine's, or its address-space limit); split it into smaller sweeps",
        )
    if chunk_size == "auto":
        steps = scenario.t_end / scenario.dt
        size = max(1, int(CHUNK_SECONDS / max(steps * STEP_COST, 1e-9)))
        if executor is None and map is None:
            size *= 8  # in-process: bigger batches keep every thread busy
        # At most MAX_AUTO_CHUNK runs a chunk: a batch's scenarios are held in memory at once.
        size = min(size, MAX_AUTO_CHUNK)
        size = -(-size // _core.LANES) * _core.LANES  # whole groups of lanes
    else:
        size = _whole("chunk_size", chunk_size, 1)
    build, factors, disturbance, seeds, _ = _sample(scenario, n, dict(perturb or {}), seed)
    _warn_short([scenario])  # the draws change the plant, never t_end or the windows
    bounds = [(i, min(i + size, n)) for i in range(0, n, size)]

    def chunk(k: int) -> List[Scenario]:
        lo, hi = bounds[k]
        return [build(j) for j in range(lo, hi)]

    # Results go straight into arrays as chunks finish: a sweep keeps ~0.3 KB a run.
    fields_ = list(Metrics.__dataclass_fields__)
    metrics: Dict[str, np.ndarray] = {}
    diverged = np.zeros(n, dtype=bool)
    completed = np.zeros(n, dtype=bool)
    results: Optional[List[SimResult]] = [] if trajectories else None
    isas: set[str] = set()
    precisions: set[str] = set()

    def store(k: int, runs: List[SimResult]) -> None:
        lo, hi = bounds[k]
        if not isinstance(runs, list):
            try:
                shown = repr(runs)
            except Exception:  # a repr that fails: the object's own
                shown = object.__repr__(runs)
            shown = shown if len(shown) <= 80 else shown[:80] + "…"
            raise SweepError(f"chunk {k} came back as {shown} ({type(runs).__name__}), not a list of {hi - lo} results")
        if len(runs) != hi - lo:
            raise SweepError(f"chunk {k} came back with {len(runs)} results for {hi - lo} runs")
        for j, run in zip(range(lo, hi), runs):
            if run.lanes_isa is not None:
                isas.add(run.lanes_isa)
            precisions.add(run.precision)
            failed = run.failure is not None
            diverged[j] = failed
            completed[j] = True
            for f in fields_:
                v = np.asarray(getattr(run.metrics, f), dtype=float)
                if f not in metrics:
                    metrics[f] = np.full((n,) + v.shape, np.nan)
                if not failed:
                    metrics[f][j] = v
        if results is not None:
            results.extend(runs)
        if bar is not None:
            bar.update(hi - lo)

    def partial() -> MonteCarloResult:
        for f, spec in Metrics.__dataclass_fields__.items():  # per-axis fields are tuples
            metrics.setdefault(f, np.full((n, 3) if spec.type in (tuple, "tuple") else (n,), np.nan))
        return MonteCarloResult(
            metrics=metrics,
            diverged=diverged,
            factors=factors,
            disturbance=disturbance,
            seeds=seeds,
            chunks=len(bounds),
            results=results,
            completed=completed,
            lanes_isa=tuple(sorted(isas)),
            precision=tuple(sorted(precisions)),
        )

    bar = None
    if progress and len(bounds) > 1:
        tqdm = optional("progress", "tqdm.auto", "the progress bar")
        bar = None if tqdm is None else tqdm.tqdm(total=n, unit="run", desc="monte carlo")
    pending: Dict[int, Any] = {}
    try:
        if executor is not None:
            for k in range(len(bounds)):
                pending[k] = executor.submit(_run_chunk, chunk(k), 1, trajectories, controller, precision, lanes_isa)
                done = k - MAX_IN_FLIGHT + 1
                if done >= 0:
                    store(done, pending.pop(done).result())
            for k in sorted(pending):
                store(k, pending[k].result())
                del pending[k]
        else:
            args = (
                (chunk(k), 1 if map is not None else threads, trajectories, controller, precision, lanes_isa)
                for k in range(len(bounds))
            )
            outs: Iterable[Any] = map(_run_chunk_args, args) if map is not None else (_run_chunk_args(a) for a in args)
            count = 0
            for k, out in enumerate(outs):
                if k >= len(bounds):
                    raise SweepError(f"map gave more results than the {len(bounds)} chunks it was given")
                store(k, out)
                count += 1
            if count != len(bounds):
                raise SweepError(f"map gave {count} results for {len(bounds)} chunks")
    except (SweepError, ParameterError) as e:
        for f in pending.values():
            f.cancel()
        if isinstance(e, SweepError):
            e.partial = partial()
        raise
    except Exception as e:
        for f in pending.values():
            f.cancel()
        done_runs = int(completed.sum())
        raise SweepError(
            f"a sweep task failed after {done_runs} of {n} runs: {type(e).__name__}: {e}", partial=partial()
        ) from e
    except BaseException:  # KeyboardInterrupt: stop what has not started
        for f in pending.values():
            f.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()
    return partial()


__all__ = ["monte_carlo", "MonteCarloResult"]
