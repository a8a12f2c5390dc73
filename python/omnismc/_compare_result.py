"""What [`compare`][omnismc.compare] returns: the per-plant figures of every controller in every
scenario, their summary as a table or a DataFrame, and its figure (the data and the plot apart)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List

import numpy as np

from ._args import one_of
from ._extras import require
from ._figure import _legend_right, _one_axes
from .tuning import TuneResult

#: The figures scored per plant: column name → ``omnismc.Metrics`` field.
METRICS = {
    "steady_state_error": "steady_state_error",
    "settling_time": "settling_time",
    "chattering": "chattering",
    "effort": "control_energy",
}
#: The unit of each column of ``CompareResult.to_dict`` (``u``: the wheels' drive input).
UNITS = {
    "steady_state_error": "m",
    "settling_time": "s",
    "chattering": "u/s",
    "effort": "u²·s",
    "seconds_per_run": "s",
    "train": "objective",
    "baseline_train": "objective",
}


def p95(x: np.ndarray) -> float:
    """The 95th percentile of the plants that did not diverge (NaN: none did), linear between
    samples as ``omnismc.tune``'s objective; with an infinite sample (a settling time never
    reached) the nearest sample above, so that it is ``inf`` rather than NaN."""
    x = x[~np.isnan(x)]
    if not len(x):
        return math.nan
    return float(np.percentile(x, 95, method="higher" if np.isinf(x).any() else "linear"))


def median(x: np.ndarray) -> float:
    """The median of the plants that did not diverge (NaN: none did)."""
    x = x[~np.isnan(x)]
    return float(np.median(x)) if len(x) else math.nan


@dataclass
class CompareResult:
    """A benchmark by [`compare`][omnismc.compare].

    Attributes
    ----------
    controllers : list of str
        The controllers, in order.
    scenarios : list of str
        The paper's scenarios, then ``"monte_carlo"`` when that row was scored.
    samples : dict
        ``samples[controller][scenario]``: each scored figure (``steady_state_error``, m;
        ``settling_time``, s; ``chattering``, u/s; ``effort``, the
        [`Metrics`][omnismc.Metrics] ``control_energy``, u²·s) per held-out plant, an array
        (NaN where it diverged), and ``diverged``, an array of bool.
    seconds_per_run : dict
        ``seconds_per_run[controller][scenario]``: the wall time of the scenario's batch per
        run, s (in SIMD lanes, on every core).
    tunings : dict of str to TuneResult
        Each controller's [`TuneResult`][omnismc.TuneResult].
    kept_preset : dict of str to bool
        Whether the controller's tuning ended worse on the training plants than the preset,
        which was then scored instead.
    settings : dict
        The arguments, checked (``budget``, ``n_train``, ``seed``, ``test_seed`` …).
    train_factors, test_factors : dict of str to numpy.ndarray
        The training and held-out plants' multipliers of each spread parameter.
    seconds : float
        The whole benchmark's wall time, s.

    Examples
    --------
    >>> import omnismc
    >>> small = dict(budget=12, n_train=1, n_test=2, n_monte_carlo=0, t_end=2.2, progress=False)
    >>> r = omnismc.compare(["smc"], **small)
    >>> r.controllers, r.kept_preset["smc"] in (True, False), r.samples["smc"]["nominal"]["diverged"].tolist()
    (['smc'], True, [False, False])
    >>> print(r.table().splitlines()[0])
    nominal:
    """

    controllers: List[str]
    scenarios: List[str]
    samples: Dict[str, Dict[str, Dict[str, np.ndarray]]]
    seconds_per_run: Dict[str, Dict[str, float]]
    tunings: Dict[str, TuneResult]
    kept_preset: Dict[str, bool]
    settings: Dict[str, Any] = field(default_factory=dict)
    train_factors: Dict[str, np.ndarray] = field(default_factory=dict)
    test_factors: Dict[str, np.ndarray] = field(default_factory=dict)
    seconds: float = 0.0

    def to_dict(self) -> Dict[str, np.ndarray]:
        """A column per quantity, a row per controller and scenario (controllers in order, the
        scenarios of each in order).

        Returns
        -------
        dict of str to numpy.ndarray
            ``controller``, ``scenario``, each scored figure (``steady_state_error``,
            ``settling_time``, ``chattering``, ``effort``) as its median over the plants and its
            ``_p95``, ``diverged`` (plants), ``plants``, ``seconds_per_run`` and the tuning's
            ``evaluations``, ``train`` (its objective on the training plants, the preset's if
            kept), ``baseline_train`` (the preset's) and ``kept_preset``; their units in
            [`units`][omnismc.CompareResult.units].
        """
        rows: List[Dict[str, Any]] = []
        for c in self.controllers:
            t = self.tunings[c]
            for s in self.scenarios:
                got = self.samples[c][s]
                row: Dict[str, Any] = {"controller": c, "scenario": s}
                for name in METRICS:
                    row[name] = median(got[name])
                    row[f"{name}_p95"] = p95(got[name])
                row["diverged"] = int(np.count_nonzero(got["diverged"]))
                row["plants"] = len(got["diverged"])
                row["seconds_per_run"] = self.seconds_per_run[c][s]
                row["evaluations"] = t.evaluations
                row["train"] = t.baseline_train if self.kept_preset[c] else t.train
                row["baseline_train"] = t.baseline_train
                row["kept_preset"] = self.kept_preset[c]
                rows.append(row)
        names = list(rows[0]) if rows else ["controller", "scenario"]
        return {k: np.array([r[k] for r in rows]) for k in names}

    @property
    def units(self) -> Dict[str, str]:
        """The unit of each column of [`to_dict`][omnismc.CompareResult.to_dict] (``""``: a
        name, a count or a flag; ``u``: the wheels' drive input, N·m)."""
        out = {k: "" for k in self.to_dict()}
        for k in out:
            base = k[: -len("_p95")] if k.endswith("_p95") else k
            out[k] = UNITS.get(base, "")
        return out

    def to_pandas(self) -> Any:
        """The benchmark as a ``pandas.DataFrame``. Needs pandas (``pip install pandas``).

        Returns
        -------
        pandas.DataFrame
            Indexed by ``(controller, scenario)``, the other columns of
            [`to_dict`][omnismc.CompareResult.to_dict]; ``df.attrs["units"]`` holds
            [`units`][omnismc.CompareResult.units].

        Raises
        ------
        MissingExtraError
            pandas is not installed.
        """
        pd = require("pandas", "pandas", "CompareResult.to_pandas()")
        cols = self.to_dict()
        names = ["controller", "scenario"]
        index = pd.MultiIndex.from_arrays([cols.pop(n) for n in names], names=names)
        df = pd.DataFrame(cols, index=index)
        df.attrs["units"] = self.units
        return df

    def best(self, column: str = "steady_state_error_p95") -> Dict[str, str]:
        """The best controller of each scenario.

        Parameters
        ----------
        column : str, default "steady_state_error_p95"
            A scored figure, ``steady_state_error``, ``settling_time``, ``chattering`` or
            ``effort``, with ``_p95`` (over the plants) or without (the median).

        Returns
        -------
        dict of str to str
            Scenario → the controller with the lowest ``column`` there; a controller any of
            whose plants diverged is not chosen (a scenario where all did is left out).

        Raises
        ------
        ParameterError
            Naming ``column``: not one of those.

        Examples
        --------
        >>> import omnismc
        >>> small = dict(budget=12, n_train=1, n_test=2, n_monte_carlo=0, t_end=2.2, progress=False)
        >>> r = omnismc.compare(["smc"], **small)
        >>> r.best("settling_time")
        {'nominal': 'smc', 'disturbance': 'smc', 'varying': 'smc', 'noise': 'smc'}
        """
        known = [k for name in METRICS for k in (name, f"{name}_p95")]
        one_of("column", column, known)
        cols = self.to_dict()
        out: Dict[str, str] = {}
        for s in self.scenarios:
            at = [i for i, v in enumerate(cols["scenario"]) if v == s and cols["diverged"][i] == 0]
            if at:
                out[s] = str(cols["controller"][min(at, key=lambda i: cols[column][i])])
        return out

    def table(self) -> str:
        """The summary as text: a block per scenario, a line per controller."""
        cols = self.to_dict()
        head = (
            f"{'controller':<26} {'ss error m':>10} {'p95':>9} {'settling s':>10} {'p95':>7} "
            f"{'chatter u/s':>11} {'effort u²s':>10} {'div':>4} {'ms/run':>7}"
        )
        lines: List[str] = []
        for s in self.scenarios:
            lines += ["", f"{s}:", head]
            for i in (i for i, v in enumerate(cols["scenario"]) if v == s):
                c = str(cols["controller"][i]) + (" (preset)" if cols["kept_preset"][i] else "")
                lines.append(
                    f"{c:<26} {cols['steady_state_error'][i]:>10.2e} {cols['steady_state_error_p95'][i]:>9.2e} "
                    f"{cols['settling_time'][i]:>10.3f} {cols['settling_time_p95'][i]:>7.3f} "
                    f"{cols['chattering'][i]:>11.3g} {cols['effort'][i]:>10.3g} {cols['diverged'][i]:>4d} "
                    f"{1e3 * cols['seconds_per_run'][i]:>7.2f}"
                )
        st = self.settings
        lines += [
            "",
            f"tuned: {st.get('budget')} candidates each on {st.get('n_train')} plants (±{st.get('spread', 0):.0%}, "
            f"seed {st.get('seed')}); scored on {st.get('n_test')} held-out plants (seed {st.get('test_seed')}) "
            f"a scenario; {self.seconds:.0f} s in all",
        ]
        return "\n".join(lines[1:])

    def plot(self, **kwargs: Any) -> Any:
        """The figure of [`plot_comparison`][omnismc.plotting.plot_comparison]. Needs matplotlib.

        Parameters
        ----------
        **kwargs
            ``column=`` and ``ax=`` (an Axes to draw in), as for ``plot_comparison``.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn in.
        """
        return plot_comparison(self, **kwargs)


#: The marker of each scenario in ``plot_comparison``.
MARKERS = ("o", "s", "^", "D", "v", "P")


def plot_comparison(result: CompareResult, column: str = "steady_state_error_p95", *, ax: Any = None) -> Any:
    """A dot chart of a benchmark: a row per controller, ``column`` on a log scale, a marker per
    scenario; a controller some of whose plants diverged is drawn hollow.

    Parameters
    ----------
    result : CompareResult
        What [`compare`][omnismc.compare] gave.
    column : str, default "steady_state_error_p95"
        A scored figure of [`CompareResult.to_dict`][omnismc.CompareResult.to_dict]:
        ``steady_state_error``, ``settling_time``, ``chattering`` or ``effort``, with ``_p95``
        or without (the median).
    ax : matplotlib.axes.Axes, optional
        The Axes to draw in; default: a new pyplot figure's.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``column`` (not a scored figure) or ``ax`` (not an Axes).
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> import omnismc
    >>> small = dict(budget=12, n_train=1, n_test=2, n_monte_carlo=0, t_end=2.2, progress=False)
    >>> r = omnismc.compare(["smc"], **small)
    >>> fig = r.plot(column="settling_time")
    >>> fig.axes[0].get_xlabel(), fig.axes[0].get_xscale()
    ('settling time, median over plants (s)', 'log')
    """
    known = [k for name in METRICS for k in (name, f"{name}_p95")]
    one_of("column", column, known)
    figure, a = _one_axes(ax, (8.0, 0.9 + 0.38 * len(result.controllers)), "CompareResult.plot()")
    cols = result.to_dict()
    rows = {c: i for i, c in enumerate(result.controllers)}
    for k, s in enumerate(result.scenarios):
        at = [i for i, v in enumerate(cols["scenario"]) if v == s]
        y = np.array([rows[str(cols["controller"][i])] for i in at]) + (k - (len(result.scenarios) - 1) / 2) * 0.12
        x = np.array([cols[column][i] for i in at], dtype=float)
        bad = np.array([cols["diverged"][i] > 0 for i in at], dtype=bool)
        m, colour = MARKERS[k % len(MARKERS)], f"C{k}"
        a.scatter(x[~bad], y[~bad], marker=m, color=colour, s=28, label=s.replace("_", " "))
        if bad.any():
            a.scatter(x[bad], y[bad], marker=m, facecolors="none", edgecolors=colour, s=28)
    a.set_yticks(range(len(result.controllers)), result.controllers)
    a.invert_yaxis()
    a.set_xscale("log")
    base = column[: -len("_p95")] if column.endswith("_p95") else column
    what = base.replace("_", " ") + (", p95 over plants" if column.endswith("_p95") else ", median over plants")
    a.set_xlabel(f"{what} ({UNITS[base]})")
    a.grid(alpha=0.3, which="both", axis="x")
    _legend_right(a, title="scenario")
    st = result.settings
    a.set_title(
        f"Tuned by the same budget ({st.get('budget')} candidates, {st.get('n_train')} plants), "
        f"scored on {st.get('n_test')} held-out plants",
        fontsize=10,
    )
    return figure


__all__ = ["CompareResult", "plot_comparison", "METRICS", "UNITS"]
