"""Batches of runs: many scenarios in parallel in the Rust core (rayon threads, SIMD lanes), and
which instruction set the lanes take."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, cast

from . import _core
from ._api import Scenario, SimResult, _result, _run, _warn_short
from ._args import flag, refuse


def simulate_batch(
    scenarios: Sequence[Scenario],
    threads: Optional[int] = None,
    *,
    trace: bool = True,
    raise_on_divergence: bool = True,
    controller: Any = None,
    reference: Any = None,
    precision: str = "exact",
    lanes_isa: Optional[str] = None,
) -> List[SimResult]:
    """Runs ``scenarios`` in parallel in Rust (rayon, GIL released), results in input order.

    Every result is bit-identical to running its scenario with [`simulate`][omnismc.simulate]
    whatever ``threads`` is. Scenarios that differ only in the true plant, the start, the seed,
    the disturbance or the recording step together in SIMD lanes, 8 at a time. The traces
    together may have at most 10 million rows. With a Python ``controller`` or ``reference``
    (see [`simulate`][omnismc.simulate]) the runs go one by one in this thread.

    What ``"f32"`` gives: every scenario runs in the f32 lanes (a group of one fills one lane, so
    that an f32 run is the same alone or grouped), and each result's ``precision`` says
    ``"f32"``. Every firmware-realism option and a drifting plant run in the f32 lanes too. Its
    tracking figures differ from f64's by float rounding, which no percentage bounds where a
    controller tracks to a few f32 ulps of the position (one ulp is 3e-8 m on the paper's 0.3 m
    circle): with a boundary layer (``tanh``, ``saturation``) the steady-state error moved by
    at most 7 ulps, which is +23 % of the nominal SMC's 2.5e-7 m; under sign switching (the
    paper's) the chattering amplifies it, to 16 ulps plus up to 41 % of a single run's error.
    The measured table and the bounds the tests hold: docs/benchmarks.md ("f32 accuracy"). Use
    it for sweeps whose errors are far above 1e-6 m, not to compare single runs.

    Parameters
    ----------
    scenarios : sequence of Scenario
        The runs' settings.
    threads : int, optional
        Worker threads; None: one per core.
    trace : bool, default True
        False keeps only the metrics (the arrays are then empty).
    raise_on_divergence : bool, default True
        False returns a diverged run with ``failure`` set instead of raising.
    controller : callable or object, optional
        As for [`simulate`][omnismc.simulate], for every run.
    reference : callable, optional
        As for [`simulate`][omnismc.simulate], for every run.
    precision : str, default "exact"
        ``"exact"`` (the single run's arithmetic in every lane: every result bit-identical to
        [`simulate`][omnismc.simulate]), ``"fast"`` (the same as ``"exact"`` since single runs
        share the lanes' vector ``sin``/``cos``; kept so that code asking for it keeps
        working), ``"f32"`` (single-precision lanes; see above) or ``"one_by_one"`` (one run
        after another, for comparison); their speeds are on docs/benchmarks.md ("SIMD lanes").
    lanes_isa : str, optional
        The lanes' instruction set, ``"avx512"``, ``"avx2"`` or ``"baseline"`` (it must run on
        this CPU); None or ``"auto"``: the environment variable ``OMNISMC_LANES_ISA``'s, else
        the fastest on this CPU, measured once a process ([`lanes_info`][omnismc.lanes_info]).
        It moves speed only: every instruction set gives the same bits. Each result's
        ``lanes_isa`` says which ran.

    Returns
    -------
    list of SimResult
        One result a scenario, in input order.

    Raises
    ------
    ParameterError
        An argument that is not what it should be, naming it; at ``precision``, a scenario
        whose values do not fit f32, or a Python ``controller`` or ``reference``, with
        ``"f32"``, before any run.
    DivergenceError
        The first diverging scenario's: its message and ``index`` name the scenario, its
        ``results`` hold every run of the batch (the others complete).

    Warns
    -----
    ShortRunWarning
        A scenario ends before its steady-state window.

    Examples
    --------
    >>> import omnismc
    >>> base = omnismc.paper_scenario(t_end=3.0)
    >>> runs = omnismc.simulate_batch([base.replace(seed=seed) for seed in range(4)], threads=2)
    >>> len(runs), all(r.metrics.steady_state_error < 1e-3 for r in runs)
    (4, True)
    """
    trace, raise_on_divergence = flag("trace", trace), flag("raise_on_divergence", raise_on_divergence)
    if not isinstance(precision, str):  # None ran as the default
        raise refuse("precision", precision, f"one of {_core.PRECISIONS}")
    if not isinstance(scenarios, (str, bytes, Scenario)):
        try:
            scenarios = list(scenarios)
        except TypeError:
            pass  # the core refuses it, naming the argument
        else:
            _warn_short(scenarios)
    return _batch(scenarios, threads, trace, raise_on_divergence, controller, reference, precision, lanes_isa)


def lanes_info() -> Dict[str, Any]:
    """Which instruction set the SIMD lanes run with here, and why.

    The lanes are those of [`simulate_batch`][omnismc.simulate_batch] and
    [`monte_carlo`][omnismc.monte_carlo]. The calibration runs once a process, at the first
    batch (a few milliseconds a precision): a wider instruction set is not always faster
    (docs/benchmarks.md, "SIMD lanes").

    Returns
    -------
    dict
        ``"available"`` (what this CPU runs, widest first), ``"env"`` (``OMNISMC_LANES_ISA``,
        None when unset) and, for each lane precision (``"exact"``, ``"fast"``, ``"f32"``), a
        dict of ``"isa"`` (the one a batch takes), ``"source"`` (``"env"`` or ``"measured"``),
        ``"measured_fastest"`` and ``"ns_per_lane_step"`` (the calibration's best time of one
        run's step on each instruction set, ns).

    Raises
    ------
    ParameterError
        An ``OMNISMC_LANES_ISA`` that is not one of ``"avx512"``, ``"avx2"``, ``"baseline"``,
        ``"auto"`` or that this CPU does not run.

    Examples
    --------
    >>> import omnismc
    >>> info = omnismc.lanes_info()
    >>> info["exact"]["isa"] in info["available"]
    True
    """
    return _core.lanes_info()


def _refuse_f32_in_python(precision: Any, controller: Any, reference: Any) -> None:
    """A Python ``controller`` or ``reference`` runs one by one in f64: refused with ``"f32"``
    (at ``precision``) rather than run in f64 under an f32 batch's name."""
    if precision == "f32" and (controller is not None or reference is not None):
        which = "controller" if controller is not None else "reference"
        raise refuse(
            "precision",
            precision,
            f'"exact" or "one_by_one" with a Python {which}: it runs one by one in f64, not in the f32 lanes',
        )


def _batch(
    scenarios: Any,
    threads: Optional[int],
    trace: bool,
    raise_on_divergence: bool,
    controller: Any,
    reference: Any,
    precision: str,
    lanes_isa: Optional[str] = None,
) -> List[SimResult]:
    """``simulate_batch`` without its warning (for the package's own batches)."""
    _refuse_f32_in_python(precision, controller, reference)
    if controller is not None or reference is not None:
        if isinstance(scenarios, (str, bytes, Scenario)):
            _core.simulate_batch(cast(Any, scenarios))  # raises the ParameterError naming the argument
        # The runs go one by one here, but threads, precision and lanes_isa are refused as the
        # core refuses them without a Python controller (a batch of no scenario checks them).
        _core.simulate_batch([], threads, trace, precision, lanes_isa)
        results = [
            _run(s, trace, False, controller, reference)
            if raise_on_divergence
            else _result(s, _core.simulate(s, trace, None, controller, reference))
            for s in scenarios
        ]
    else:
        raws = _core.simulate_batch(scenarios, threads, trace, precision, lanes_isa)
        results = [_result(s, raw) for s, raw in zip(scenarios, raws)]
    if raise_on_divergence:
        for i, r in enumerate(results):
            if r.failure is not None:
                r.failure.args = (f"scenario {i}: {r.failure.args[0]}",)
                r.failure.index = i
                r.failure.results = results
                raise r.failure
    return results


__all__ = ["simulate_batch", "lanes_info"]
