"""The figure of a run at a glance ([`plot_result`][omnismc.plotting.plot_result],
``SimResult.plot()``) and of runs overlaid ([`compare`][omnismc.plotting.compare]): the path on
the left, time panels of the signals asked for on the right, one unit per panel. Drawn through
``omnismc._figure``; imported by ``omnismc._api`` for ``SimResult.plot()``, so it names
``SimResult`` in annotations only."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _args
from ._figure import (
    BINS,
    SIGNAL_STYLES,
    _area,
    _draw_path,
    _duration,
    _legend_below,
    _legend_right,
    _matplotlib,
    _root,
    _signal,
    describe,
)
from .errors import ParameterError

if TYPE_CHECKING:  # the results live in _api, which draws its runs through this module
    from ._api import SimResult


#: The signal groups ``signals=`` accepts besides column names and ``"path"``.
GROUPS: Dict[str, Tuple[str, ...]] = {
    "pose": ("x", "y", "phi"),
    "velocity": ("vx", "vy", "omega"),
    "reference": ("x_ref", "y_ref", "phi_ref"),
    "measured": ("x_meas", "y_meas", "phi_meas"),
    "error": ("e_x", "e_y", "e_phi"),
    "input": ("u1", "u2", "u3"),
    "sliding": ("s_x", "s_y", "s_phi"),
    "estimate": ("f1", "f2", "f3"),
}
#: What each group's axis is labelled.
GROUP_TITLES = {
    "pose": "pose",
    "velocity": "velocity",
    "reference": "reference",
    "measured": "measured pose",
    "error": "|error|",
    "input": "wheel input torque u",
    "sliding": "sliding variable S",
    "estimate": "model estimate",
    "weights": "RBF weights",
}
#: The figure of a run at a glance: what ``plot_result`` draws by default.
DEFAULT_SIGNALS = ("path", "error", "input", "sliding")


def _pretty(name: str) -> str:
    """A column name as a label: ``phi`` → ``φ``, ``s_x`` → ``S_x``, ``omega`` → ``φ̇``."""
    words = {"phi": "φ", "omega": "φ̇", "vx": "ẋ", "vy": "ẏ"}
    if name in words:
        return words[name]
    head, _, tail = name.partition("_")
    if tail:
        head = "S" if head == "s" else words.get(head, head)
        return f"{head}_{words.get(tail, tail)}"
    return name


def _group(name: str) -> str:
    for g, names in GROUPS.items():
        if name in names:
            return g
    return "weights"


def _unit_text(unit: str) -> str:
    return "dimensionless" if unit == "1" else unit


def _panels(
    result: SimResult, signals: Sequence[str], split: bool = False
) -> Tuple[bool, List[Tuple[str, str, List[str]]]]:
    """``(path, panels)``: whether the path is drawn, and the time panels as ``(group, unit,
    names)`` in the order the signals come, one unit per panel; ``split``: one signal per panel
    but for the errors (runs overlaid as bands would hide each other)."""
    if isinstance(signals, str):
        signals = (signals,)
    elif not (isinstance(signals, (list, tuple)) and all(isinstance(s, str) for s in signals)):
        raise _args.refuse("signals", signals, "a signal name or a list of them, e.g. ['path', 'error']")
    known = set(result.columns)
    weights = tuple(n for n in result.columns if _group(n) == "weights")
    path = False
    names: List[str] = []
    for s in signals:
        if s == "path":
            path = True
            continue
        expanded = GROUPS.get(s) or (weights if s == "weights" else (s,) if s in known else None)
        if expanded is None or (s == "weights" and not weights):
            choices = ["path", *GROUPS, "weights", *result.columns]
            raise ParameterError(
                f"invalid signals entry {s!r}: expected 'path', a group ({', '.join(GROUPS)}, "
                "weights for an adaptive controller) or a column of SimResult.columns",
                field="signals",
                value=s,
                expected=f"one of {choices}",
            )
        names += [n for n in expanded if n not in names]
    units = result.units
    panels: Dict[Tuple[str, ...], List[str]] = {}
    for n in names:
        group = _group(n)
        panels.setdefault((group, units[n]) if group == "error" or not split else (group, units[n], n), []).append(n)
    return path, [(key[0], key[1], ns) for key, ns in panels.items()]


def _time_panels(
    make: Callable[[int, Any], Any],
    panels: List[Tuple[str, str, List[str]]],
    runs: Sequence[Tuple[str, SimResult, str]],
    stacked: bool = True,
) -> List[Any]:
    """Draws ``panels`` of ``runs`` (``(label, result, colour)``) in the Axes ``make(k,
    first)`` gives (``first``: the Axes to share the time axis with, None for the first);
    ``stacked``: one above the other, the time labelled under the last only (else under each).
    One run: a colour per signal; several: a colour per run, a line style per signal."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    axes: List[Any] = []
    for k, (group, unit, names) in enumerate(panels):
        ax = make(k, axes[0] if axes else None)
        axes.append(ax)
        log = group == "error"
        banded = False
        for _, r, colour in runs:
            for i, n in enumerate(names):
                one = len(runs) == 1
                banded |= _signal(
                    ax,
                    r.t,
                    r[n],
                    log=log,
                    color=f"C{i}" if one else colour,
                    ls="-" if one else SIGNAL_STYLES[i % len(SIGNAL_STYLES)],
                    label=(_pretty(n) if one else None),
                )
        if log:
            ax.set_yscale("log")
        name = _pretty(names[0]) if len(runs) > 1 and len(names) == 1 and not log else GROUP_TITLES.get(group, group)
        ax.set_ylabel(f"{name} ({_unit_text(unit)})")
        ax.grid(alpha=0.3, which="both")
        handles, labels = ax.get_legend_handles_labels()
        if len(runs) > 1:
            handles = [Line2D([], [], color=c, lw=1.5) for _, _, c in runs]
            labels = [lab for lab, _, _ in runs]
            if len(names) > 1:
                handles += [
                    Line2D([], [], color="0.3", ls=SIGNAL_STYLES[i % len(SIGNAL_STYLES)]) for i in range(len(names))
                ]
                labels += [_pretty(n) for n in names]
        if banded and not log:
            handles += [Patch(color="0.5", alpha=0.3), Line2D([], [], color="0.3", lw=1.0)]
            labels += [f"range per {_duration(_bin_width(runs[0][1]))}", "its mean"]
        elif banded:
            handles.append(Line2D([], [], color="0.3", lw=1.0))
            labels.append(f"largest per {_duration(_bin_width(runs[0][1]))}")
        _legend_right(ax, handles=handles, labels=labels)
        if stacked and k < len(panels) - 1:
            ax.tick_params(labelbottom=False)
        elif not stacked:
            ax.set_xlabel("t (s)")
    if axes:
        axes[-1].set_xlabel("t (s)")
    return axes


def _panel_names(path: bool, panels: List[Tuple[str, str, List[str]]]) -> List[str]:
    """What each panel shows, in the order they are drawn: ``"path"``, then each time panel's
    group (with its unit when the group is split by unit: ``"error in m"``, ``"error in
    rad"``; its signals when it holds some of a group)."""
    groups = [g for g, _, _ in panels]
    names = ["path"] if path else []
    for g, unit, ns in panels:
        if len(ns) == 1 and g != "error" and groups.count(g) == len(GROUPS.get(g, ns)) > 1:
            names.append(ns[0])  # one signal a panel (runs overlaid)
        elif groups.count(g) > 1:
            names.append(f"{g} in {_unit_text(unit)}")
        else:
            names.append(g if len(ns) == len(GROUPS.get(g, ns)) else ", ".join(ns))
    return names


def _in_axes(
    cells: Any,
    path: bool,
    panels: List[Tuple[str, str, List[str]]],
    runs: Sequence[Tuple[str, SimResult, str]],
    draw_path: Callable[[Any], None],
    title: str,
) -> Any:
    """The panels drawn one in each of the user's Axes (``cells``: as ``plt.subplots`` returns
    them, any shape, flattened; one per panel, the path first), the title over their figure."""
    axes = _args.axes_array("ax", cells, _panel_names(path, panels))
    if path:
        draw_path(axes[0])
    _time_panels(lambda k, first: axes[path + k], panels, runs, stacked=False)
    axes[0].figure.suptitle(title, fontsize=10)
    return _root(axes[0].figure)


def _bin_width(r: SimResult) -> float:
    return float(r.t[-1] - r.t[0]) / BINS if len(r.t) > 1 else 0.0


def _overview(
    result_runs: Sequence[Tuple[str, SimResult, str]],
    signals: Sequence[str],
    ax: Any,
    fig: Any,
    title: str,
    feature: str,
) -> Any:
    """The figure of ``plot_result`` and ``omnismc.plotting.compare``: the path on the left,
    the time panels stacked on the right."""
    for label, r, _ in result_runs:
        if len(r.t) < 1:
            raise ParameterError(
                f"run {label!r} has no trace to plot (it ran with trace=False): run it with a trace",
                field="runs" if len(result_runs) > 1 else "result",
                value=r,
                expected="a SimResult with a trace (simulate, or simulate_batch(..., trace=True))",
            )
    split = len(result_runs) > 1
    path, panels = _panels(result_runs[0][1], signals, split)
    for _, r, _ in result_runs[1:]:
        _panels(r, signals)  # every run has the signals asked for
    if not path and not panels:
        raise ParameterError(
            "signals is empty: expected 'path', groups or column names",
            field="signals",
            value=list(signals),
            expected="at least one signal",
        )

    def draw_path(where: Any) -> None:
        single = len(result_runs) == 1
        _draw_path(
            where,
            [("robot" if single else lab, r, dict(color="C0" if single else c, lw=1.3)) for lab, r, c in result_runs],
        )
        _legend_below(where)

    if fig is None and isinstance(ax, (list, tuple, np.ndarray)):
        # Several Axes (plt.subplots' array): one panel in each.
        _matplotlib(feature)
        return _in_axes(ax, path, panels, result_runs, draw_path, title)
    if ax is not None and fig is None and len(panels) + path == 1:
        # One panel: in the user's Axes, in a grid or not, titled there.
        _matplotlib(feature)
        _args.axes("ax", ax)
        if path:
            draw_path(ax)
        else:
            _time_panels(lambda k, first: ax, panels, result_runs)
        ax.set_title(title, fontsize=9)
        return _root(ax.figure)
    rows = max(len(panels), 1)
    figure, area = _area(ax, fig, (12.0 if path and panels else 8.0, max(4.5, 1.9 * rows + 1.2)), feature)
    if path and panels:
        grid = area.add_gridspec(rows, 2, width_ratios=(1.0, 1.35))
        left = area.add_subplot(grid[:, 0])
        cells = [grid[k, 1] for k in range(rows)]
    else:
        grid = area.add_gridspec(rows, 1)
        left = area.add_subplot(grid[0, 0]) if path else None
        cells = [grid[k, 0] for k in range(rows)]
    if left is not None:
        draw_path(left)
    _time_panels(lambda k, first: area.add_subplot(cells[k], sharex=first), panels, result_runs)
    area.suptitle(title, fontsize=10)
    return figure


def plot_result(
    result: SimResult,
    signals: Sequence[str] = DEFAULT_SIGNALS,
    *,
    ax: Any = None,
    fig: Any = None,
    title: Optional[str] = None,
) -> Any:
    """One run at a glance: the path on the left, time panels of the signals on the right.

    Parameters
    ----------
    result : SimResult
        The run.
    signals : sequence of str, default ("path", "error", "input", "sliding")
        What to draw, in order: ``"path"`` (the robot's path against the reference, left),
        groups (``"pose"``, ``"velocity"``, ``"reference"``, ``"measured"``, ``"error"``,
        ``"input"``, ``"sliding"``, ``"estimate"``, ``"weights"``) and column names of
        [`SimResult.columns`][omnismc.SimResult.columns] (e.g. ``"e_phi"``, ``"u2"``). The
        default: the path, the errors (log scale: the steady state is 1000 times smaller than
        the start-up), the wheel inputs and the sliding variables. Signals of one group and unit
        share a panel: metres and radians never do.
    ax : matplotlib.axes.Axes or numpy.ndarray of Axes, optional
        An Axes of a grid whose place the panels share, or the array of Axes ``plt.subplots``
        returns (any shape, flattened), one panel in each: the path first, then the time panels
        in order, as many Axes as panels.
    fig : matplotlib.figure.Figure or SubFigure, optional
        A figure to fill instead; with neither, a new pyplot figure.
    title : str, optional
        Default: the scenario in words ([`describe`][omnismc.plotting.describe]).

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``signals`` (an unknown one), ``ax`` (not an Axes of a grid; an array not holding
        one Axes per panel) or ``fig``; ``ax`` and ``fig`` both given.
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_result
    >>> r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
    >>> fig = plot_result(r, ["path", "error"])  # the errors in m, then in rad: two panels
    >>> len(fig.axes), fig.get_suptitle()
    (3, 'SMC — plant = model; circle reference, 0.3 s')
    """
    return _overview([("run", result, "C0")], signals, ax, fig, title or describe(result.scenario), "SimResult.plot()")
