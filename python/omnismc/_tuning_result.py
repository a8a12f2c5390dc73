"""What [`tune`][omnismc.tune] returns: [`TuneResult`][omnismc.TuneResult] (the tuned scenario,
its scores on the tuning and the held-out plants, every candidate scored) and its figure,
[`plot_tuning`][omnismc.plotting.plot_tuning]. Both are importable from ``omnismc.tuning`` (and
``omnismc.TuneResult``, ``omnismc.plotting.plot_tuning``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Tuple

from ._api import Scenario
from ._args import one_of as _one_of
from ._figure import _legend_right, _one_axes
from ._tuning_table import Candidate, candidates_frame, generations_frame


@dataclass
class TuneResult:
    """A tuning: what [`tune`][omnismc.tune] returns. Scores: lower is better (see ``objective``).

    ``monte_carlo(result.best, n_plants, perturb, seed=result.test_seed)`` runs the very plants
    ``test`` scored, so that it can be recomputed (``baseline_test``: the same with the untuned
    scenario).

    Attributes
    ----------
    best : Scenario
        The tuned scenario.
    settings : dict
        Its tuned fields, path → value.
    train : float
        Its score on the tuning plants.
    test : float
        Its score on as many other plants drawn from the same distribution.
    baseline_train, baseline_test : float
        The untuned scenario's on the same plants.
    history : list of (int, float)
        ``(evaluations, best score)`` after each generation.
    evaluations : int
        The candidates scored.
    seconds : float
        The wall time, s.
    method : str
        ``"differential_evolution"`` or ``"cmaes"``.
    seed : int
        Drew the tuning plants.
    test_seed : int
        Drew the held-out ones ([`held_out_seed`][omnismc.tuning.held_out_seed] of ``seed``).
    at_bounds : list of str
        The tuned values within 1 % of a bound of their range (a
        [`BoundWarning`][omnismc.errors.BoundWarning] said so).
    parameters : list of str
        The tuned parameters' names: a field's path, with ``[axis]`` when tuned per axis.
    history_best : list of list of float
        The best candidate after each generation, its values in the order of ``parameters``;
        [`to_pandas`][omnismc.TuneResult.to_pandas] puts them together.
    candidates : list of Candidate
        Every candidate scored, ``(generation, values, score)``, in the order scored.
    objective_unit : str
        The score's unit ("" when none is on record).
    """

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
    seed: int = 0
    test_seed: int = 0
    at_bounds: List[str] = field(default_factory=list)
    parameters: List[str] = field(default_factory=list)
    history_best: List[List[float]] = field(default_factory=list)
    candidates: List[Candidate] = field(default_factory=list)
    objective_unit: str = ""

    def to_pandas(self, per: str = "candidate") -> Any:
        """The search as a ``pandas.DataFrame``. Needs pandas.

        Parameters
        ----------
        per : {"candidate", "generation"}
            ``"candidate"``: a row per candidate scored, in the order scored (indexed by
            ``evaluation``, from 0), with ``generation`` (1, 2, …: the batches scored
            together, the initial population the first), ``candidate`` (its index in it),
            each of ``parameters`` by its field path, ``objective`` (its score on the
            tuning plants, lower is better) and ``best_so_far`` (no candidate before scored
            lower). ``"generation"``: the history as before, a row per
            generation indexed by ``generation``: ``evaluations`` (candidates scored so far),
            ``best`` (the best score so far) and the best candidate's parameters.

        Returns
        -------
        pandas.DataFrame
            ``attrs["units"]``: each column's unit ("" for a count, or when none is on
            record: a callable objective's); per candidate, ``attrs`` also holds ``seed`` (the
            tuning plants' draw, the same for every candidate), ``test_seed`` and ``method``.

        Raises
        ------
        omnismc.ParameterError
            Naming ``per`` when it is neither.

        Examples
        --------
        >>> import omnismc
        >>> sc = omnismc.paper_scenario("smc", t_end=0.6, metrics={"steady_state_from": 0.3})
        >>> r = omnismc.tune(sc, {"surface.lambda": (5, 100)}, {"mass": 0.2}, n_plants=2,
        ...                  max_evaluations=20, popsize=10, progress=False)
        >>> df = r.to_pandas()
        >>> len(df), list(df.columns)
        (20, ['generation', 'candidate', 'surface.lambda', 'objective', 'best_so_far'])
        >>> df.attrs["units"]["surface.lambda"], df.attrs["units"]["objective"]
        ('1/s', 'm')
        """
        per = _one_of("per", per, ("candidate", "generation"))
        return candidates_frame(self) if per == "candidate" else generations_frame(self)

    def plot(self, **kwargs: Any) -> Any:
        """The convergence as a matplotlib figure. Needs matplotlib.

        Parameters
        ----------
        **kwargs
            As for [`plot_tuning`][omnismc.plotting.plot_tuning]: ``ax=`` draws in yours.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn in.
        """
        return plot_tuning(self, **kwargs)

    def table(self) -> str:
        """The tuning as text: the scores of the untuned and the tuned scenario on the tuning
        and the held-out plants, then the search and the tuned settings (and those on a bound
        of their range).

        Returns
        -------
        str
            A table, a line a row.

        Examples
        --------
        >>> import omnismc
        >>> sc = omnismc.paper_scenario("smc", t_end=0.6, metrics={"steady_state_from": 0.3})
        >>> r = omnismc.tune(sc, {"surface.lambda": (5, 100)}, {"mass": 0.2}, n_plants=2,
        ...                  max_evaluations=20, popsize=10, progress=False)
        >>> print(r.table().splitlines()[0])
                         train    held-out
        """
        rows = [
            f"{'':<10} {'train':>11} {'held-out':>11}",
            f"{'baseline':<10} {self.baseline_train:>11.4g} {self.baseline_test:>11.4g}",
            f"{'tuned':<10} {self.train:>11.4g} {self.test:>11.4g}",
            "",
            f"{self.evaluations} candidates by {self.method} in {self.seconds:.1f} s; settings:",
        ]
        rows += [f"  {k} = {v}" for k, v in self.settings.items()]
        if self.at_bounds:
            rows.append(f"on a bound of its range (widen it?): {', '.join(self.at_bounds)}")
        return "\n".join(rows)


def plot_tuning(result: TuneResult, *, ax: Any = None) -> Any:
    """The convergence of a tuning: the best score against the candidates scored, with the untuned
    and tuned held-out scores.

    Parameters
    ----------
    result : TuneResult
        The tuning to draw.
    ax : matplotlib.axes.Axes, optional
        Draws in this Axes; None: a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``ax``: not an Axes.
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_tuning
    >>> sc = omnismc.paper_scenario("smc", t_end=0.6, metrics={"steady_state_from": 0.3})
    >>> r = omnismc.tune(sc, {"surface.lambda": (5, 100)}, {"mass": 0.2}, n_plants=2,
    ...                  max_evaluations=20, popsize=10, progress=False)
    >>> plot_tuning(r).axes[0].get_xlabel()
    'candidates scored'
    """
    figure, a = _one_axes(ax, (8.0, 4.0), "TuneResult.plot()")
    evals, best = zip(*result.history) if result.history else ((), ())
    a.semilogy(evals, best, "o-", ms=3, label="best on the tuning plants")
    a.axhline(result.baseline_test, color="k", ls="--", lw=1, label="untuned, held-out plants")
    a.axhline(result.test, color="C3", ls=":", lw=1.5, label="tuned, held-out plants")
    a.set_xlabel("candidates scored")
    a.set_ylabel("objective")
    a.grid(alpha=0.3, which="both")
    _legend_right(a)
    a.set_title(f"Tuning by {result.method.replace('_', ' ')}: {len(result.settings)} setting(s)", fontsize=10)
    return figure


__all__ = ["TuneResult", "plot_tuning"]
