"""Every figure of the package (needs the ``plot`` extra: matplotlib): a run at a glance
(:func:`plot_result`, ``SimResult.plot()``), runs overlaid (:func:`compare`), a run animated
(:func:`animate`, ``SimResult.animate()``), Figures 5–10 of the paper, the robustness, firmware
and tuning figures.

They follow matplotlib's habits:

- every function takes ``ax=`` (an ``Axes`` to draw in; a figure of several panels divides that
  Axes' place in its grid) and, when it has several panels, ``fig=`` (a ``Figure`` or
  ``SubFigure`` to fill); without either it makes its figure through pyplot, so that
  ``plt.show()``, ``fig.show()`` and Jupyter all show it. Each returns the ``Figure`` drawn in
  (:func:`animate`: the ``FuncAnimation``). The backend is never changed.
- one unit per axis (metres and radians on separate axes), legends outside the data, a title in
  words (the scenario and the controller, see :func:`describe`).
- long signals are drawn as their envelope: the range of each of :data:`BINS` time bins filled,
  its mean on top, so that a chattering input reads as a band around the input it averages to;
  errors, on a log scale, as the largest ``|e|`` of each bin (the error's envelope).

``write_figures``, ``write_robustness_figures`` and ``write_firmware_figure`` (the CLI's) draw
into figures of their own, without pyplot, save them and let them go.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union, cast

import numpy as np

from ._api import SimResult
from ._extras import require
from .errors import ParameterError
from .files import _umask
from .studies.firmware import BOUNDS, FirmwareReport
from .studies.paper import PaperReport
from .studies.robustness import RobustnessReport

LABELS = {
    "asmc_rbf": "ASMC-RBF",
    "smc": "SMC",
    "smc_no_model": "SMC (no model)",
    "asmc_rbf_normalized": "ASMC-RBF (normalised)",
}
STYLES: Dict[str, Dict[str, Any]] = {
    "asmc_rbf": dict(color="C0", ls="-", lw=1.4),
    "smc": dict(color="C1", ls="--", lw=1.2),
    "smc_no_model": dict(color="C2", ls=":", lw=2.0),
    "asmc_rbf_normalized": dict(color="C3", ls="-.", lw=1.2),
}
REFERENCE: Dict[str, Any] = dict(color="k", ls=(0, (4, 3)), lw=1.0, zorder=5)
FORMATS = ("png", "svg", "pdf")
#: Floor of the log-scale error axes: below it an error is drawn at the floor.
LOG_FLOOR = 1e-9
#: Time bins of a long signal's envelope: a signal of more than twice as many samples is drawn
#: as the range and mean of each bin (about one bin per pixel column of a figure).
BINS = 600
#: Line styles of the signals of one panel in :func:`compare` (the runs differ by colour).
SIGNAL_STYLES = ("-", "--", ":", "-.")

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
    "input": "wheel input u",
    "sliding": "sliding variable S",
    "estimate": "model estimate",
    "weights": "RBF weights",
}
#: The figure of a run at a glance: what :func:`plot_result` draws by default.
DEFAULT_SIGNALS = ("path", "error", "input", "sliding")


def _matplotlib(feature: str) -> None:
    require("plot", "matplotlib", feature)


def _pyplot(feature: str) -> Any:
    _matplotlib(feature)
    import matplotlib.pyplot as plt

    return plt


def _root(figure: Any) -> Any:
    """The top-level ``Figure`` of a Figure or SubFigure."""
    top = getattr(figure, "figure", None)
    return figure if top is None or top is figure else _root(top)


def _one_axes(ax: Any, figsize: Tuple[float, float], feature: str) -> Tuple[Any, Any]:
    """``(figure, axes)`` to draw one panel in: ``ax``, or a new pyplot figure's."""
    if ax is None:
        plt = _pyplot(feature)
        fig = plt.figure(figsize=figsize, layout="constrained")
        return fig, fig.add_subplot()
    _matplotlib(feature)
    return _root(ax.figure), ax


def _area(ax: Any, fig: Any, figsize: Tuple[float, float], feature: str) -> Tuple[Any, Any]:
    """``(figure, area)``: a Figure or SubFigure to lay several panels in — ``fig``, a SubFigure
    in the place of ``ax`` in its grid, or a new pyplot figure."""
    if ax is not None and fig is not None:
        raise ParameterError("give ax or fig, not both", field="ax", value=ax, expected="ax or fig, not both")
    if fig is not None:
        _matplotlib(feature)
        return _root(fig), fig
    if ax is not None:
        _matplotlib(feature)
        spec = ax.get_subplotspec()
        if spec is None:
            raise ParameterError(
                f"{feature} draws several panels: ax must be an Axes of a grid (from plt.subplots "
                "or fig.add_subplot), whose place they share; or give fig=",
                field="ax",
                value=ax,
                expected="an Axes of a grid, or fig=",
            )
        parent = ax.figure
        ax.remove()
        return _root(parent), parent.add_subfigure(spec)
    plt = _pyplot(feature)
    new = plt.figure(figsize=figsize, layout="constrained")
    return new, new


def _legend_right(ax: Any, **kw: Any) -> Any:
    """A legend beside the panel, to its right: never over the data."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8, **kw)


def _legend_below(ax: Any, ncol: int = 2, **kw: Any) -> Any:
    """A legend under the panel (and its x label): never over the data."""
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), borderaxespad=0.0, fontsize=8, ncol=ncol, **kw)


def _log_abs(v: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.maximum(np.abs(v), LOG_FLOOR)
    return out


# --- titles -------------------------------------------------------------------------------------


def controller_label(scenario: Any) -> str:
    """The scenario's controller in words: ``"ASMC-RBF"``, ``"ASMC-RBF (normalised)"``,
    ``"SMC"``, ``"SMC (no model)"``."""
    c = scenario.controller
    kind, table = (c, {}) if isinstance(c, str) else next(iter(dict(c).items()), ("controller", {}))
    fields: Dict[str, Any] = dict(table or {})
    if kind == "smc":
        model = fields.get("model", "nominal")
        return "SMC" if model == "nominal" else "SMC (no model)" if model == "none" else f"SMC ({model} model)"
    if kind == "asmc_rbf":
        scale = fields.get("input_scale")
        ones = isinstance(scale, list) and all(v == 1.0 for row in scale for v in row)
        return "ASMC-RBF" if scale is None or ones else "ASMC-RBF (normalised)"
    return str(kind)


def describe(scenario: Any) -> str:
    """A title in words: the scenario's name, its controller, its reference and its length,
    e.g. ``"nominal — ASMC-RBF, circle reference, 5 s"``."""
    ref = scenario.reference
    kind = next(iter(ref)) if isinstance(ref, dict) and ref else str(ref)
    return f"{scenario.name} — {controller_label(scenario)}, {kind.replace('_', ' ')} reference, {scenario.t_end:g} s"


# --- signals and panels -------------------------------------------------------------------------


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


def _bins(t: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The centre times, minimum, maximum and mean of :data:`BINS` bins of ``y`` (NaN ignored)."""
    starts = np.linspace(0, len(t), BINS + 1).astype(int)[:-1]
    finite = np.isfinite(y)
    counts = np.add.reduceat(finite.astype(float), starts)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.add.reduceat(np.where(finite, y, 0.0), starts) / counts
        centre = np.add.reduceat(t, starts) / np.diff(np.append(starts, len(t)))
    lo = np.fmin.reduceat(np.where(finite, y, np.nan), starts)
    hi = np.fmax.reduceat(np.where(finite, y, np.nan), starts)
    return centre, lo, hi, mean


def _signal(
    ax: Any,
    t: np.ndarray,
    y: np.ndarray,
    *,
    log: bool,
    color: str,
    ls: str = "-",
    lw: float = 1.0,
    label: Optional[str] = None,
) -> bool:
    """Draws one signal against time; returns whether it was drawn as an envelope. A long
    signal: the range of each bin filled and its mean on top (log: the largest ``|y|`` of each
    bin, the envelope of an error); a short one: as it is."""
    if log:
        y = _log_abs(y)
    if len(t) <= 2 * BINS:
        ax.plot(t, y, color=color, ls=ls, lw=lw, label=label)
        return False
    centre, lo, hi, mean = _bins(t, y)
    if log:
        ax.plot(centre, hi, color=color, ls=ls, lw=lw, label=label)
    else:
        ax.fill_between(centre, lo, hi, color=color, alpha=0.22, lw=0)
        ax.plot(centre, mean, color=color, ls=ls, lw=lw, label=label)
    return True


def _time_panels(
    make: Callable[[int, Any], Any],
    panels: List[Tuple[str, str, List[str]]],
    runs: Sequence[Tuple[str, SimResult, str]],
) -> List[Any]:
    """Draws ``panels`` of ``runs`` (``(label, result, colour)``) stacked in the Axes
    ``make(k, first)`` gives (``first``: the Axes to share the time axis with, None for the
    first). One run: a colour per signal; several: a colour per run, a line style per signal."""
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
        if k < len(panels) - 1:
            ax.tick_params(labelbottom=False)
    if axes:
        axes[-1].set_xlabel("t (s)")
    return axes


def _duration(seconds: float) -> str:
    return f"{seconds * 1e3:.2g} ms" if seconds < 1 else f"{seconds:.3g} s"


def _bin_width(r: SimResult) -> float:
    return float(r.t[-1] - r.t[0]) / BINS if len(r.t) > 1 else 0.0


def _draw_path(ax: Any, runs: Sequence[Tuple[str, SimResult, Dict[str, Any]]]) -> None:
    """Paths against the reference (drawn on top, dashed), with the start and the direction."""
    r0 = runs[0][1]
    for label, r, style in runs:
        ax.plot(r.state[:, 0], r.state[:, 1], label=label, **style)
    ax.plot(r0.reference[:, 0], r0.reference[:, 1], label="reference", **REFERENCE)
    ax.plot(*r0.reference[0, :2], "ko", ms=5, zorder=6, label="start of the reference")
    # The direction: a short arrow along the reference from its start.
    ref = r0.reference[:, :2]
    extent = max(float(np.ptp(ref, axis=0).max()), 1e-12) if len(ref) else 1.0
    away: Any = np.nonzero(np.linalg.norm(ref - ref[0], axis=1) > 0.12 * extent)[0] if len(ref) else []
    if len(away):
        ax.annotate(
            "",
            xy=tuple(ref[away[0]]),
            xytext=tuple(ref[0]),
            arrowprops=dict(arrowstyle="-|>", color="k", lw=1.5),
            zorder=6,
        )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)


def _overview(
    result_runs: Sequence[Tuple[str, SimResult, str]],
    signals: Sequence[str],
    ax: Any,
    fig: Any,
    title: str,
    feature: str,
) -> Any:
    """The figure of :func:`plot_result` and :func:`compare`: the path on the left, the time
    panels stacked on the right."""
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

    if ax is not None and fig is None and len(panels) + path == 1:
        # One panel: in the user's Axes, whatever it is, titled there.
        _matplotlib(feature)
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
    """One run at a glance; returns the ``Figure``.

    ``signals``: what to draw, in order — ``"path"`` (the robot's path against the reference,
    left), groups (``"pose"``, ``"velocity"``, ``"reference"``, ``"measured"``, ``"error"``,
    ``"input"``, ``"sliding"``, ``"estimate"``, ``"weights"``) and column names of
    :attr:`SimResult.columns` (e.g. ``"e_phi"``, ``"u2"``). The default: the path, the errors
    (log scale: the steady state is 1000 times smaller than the start-up), the wheel inputs and
    the sliding variables. Signals of one group and unit share a panel: metres and radians never
    do. ``ax``/``fig``: where to draw (see the module's documentation); ``title``: instead of
    :func:`describe` of the scenario."""
    return _overview([("run", result, "C0")], signals, ax, fig, title or describe(result.scenario), "SimResult.plot()")


def _labels(runs: Sequence[SimResult], labels: Optional[Sequence[str]]) -> List[str]:
    if labels is not None:
        out = [str(v) for v in labels]
        if len(out) != len(runs):
            raise ParameterError(
                f"invalid labels: {len(out)} labels for {len(runs)} runs",
                field="labels",
                value=list(labels),
                expected=f"{len(runs)} labels, one per run",
            )
        return out
    out = [controller_label(r.scenario) for r in runs]
    if len(set(out)) < len(out):
        out = [f"{lab}, {r.scenario.name}" for lab, r in zip(out, runs)]
    if len(set(out)) < len(out):
        out = [f"{lab} #{i + 1}" for i, lab in enumerate(out)]
    return out


def compare(
    runs: Union[Sequence[SimResult], Mapping[str, SimResult]],
    labels: Optional[Sequence[str]] = None,
    *,
    signals: Sequence[str] = ("path", "error", "input"),
    ax: Any = None,
    fig: Any = None,
    title: Optional[str] = None,
) -> Any:
    """Runs overlaid, one colour each (e.g. your controller against SMC); returns the
    ``Figure``. ``runs``: SimResults, or a mapping label → SimResult; ``labels``: one per run
    (default: each run's controller, see :func:`controller_label`). ``signals`` as for
    :func:`plot_result`, one signal per panel but for the errors (whose signals differ by line
    style); ``ax``/``fig`` as there."""
    if isinstance(runs, Mapping):
        labels = list(runs) if labels is None else labels
        runs = list(runs.values())
    runs = list(runs)
    if not runs or not all(isinstance(r, SimResult) for r in runs):
        raise ParameterError(
            "invalid runs: expected one or more omnismc.SimResult",
            field="runs",
            value=runs,
            expected="a sequence of SimResult, or a mapping label → SimResult",
        )
    names = _labels(runs, labels)
    if title is None:
        scenarios = {r.scenario.name for r in runs}
        where = f"{scenarios.pop()}: " if len(scenarios) == 1 else ""
        title = f"{where}{' vs '.join(names)}"
    return _overview(
        [(lab, r, f"C{i}") for i, (lab, r) in enumerate(zip(names, runs))],
        signals,
        ax,
        fig,
        title,
        "omnismc.plotting.compare()",
    )


# --- the paper's figures ------------------------------------------------------------------------

Runs = Union[Mapping[str, SimResult], Sequence[Tuple[str, SimResult]]]


def _runs(runs: Runs) -> List[Tuple[str, SimResult]]:
    return list(runs.items()) if isinstance(runs, Mapping) else [(n, r) for n, r in runs]


def _three(
    runs: Runs,
    data: Any,
    labels: Sequence[str],
    title: str,
    ax: Any,
    fig: Any,
    feature: str,
    *,
    ref: bool = False,
    log: bool = False,
) -> Any:
    """Three panels over time (x, y in m; φ in rad), one line per run (envelopes when long)."""
    pairs = _runs(runs)
    figure, area = _area(ax, fig, (9.0, 7.0), feature)
    axes = area.subplots(3, 1, sharex=True)
    for i, a in enumerate(axes):
        for name, r in pairs:
            style = STYLES.get(name, {})
            _signal(
                a,
                r.t,
                data(r)[:, i],
                log=log,
                color=style.get("color", "C0"),
                ls=style.get("ls", "-"),
                lw=style.get("lw", 1.0),
                label=LABELS.get(name, name),
            )
        if ref:
            r0 = pairs[0][1]
            a.plot(r0.t, r0.reference[:, i], label="reference", **REFERENCE)
        if log:
            a.set_yscale("log")
        a.set_ylabel(labels[i])
        a.grid(alpha=0.3, which="both")
    _legend_right(axes[0])
    axes[-1].set_xlabel("t (s)")
    area.suptitle(title)
    return figure


def plot_states(runs: Runs, *, ax: Any = None, fig: Any = None) -> Any:
    """Figure 5: x, y and φ of each run (``{"asmc_rbf": result, ...}``) against the reference."""
    return _three(
        runs,
        lambda r: r.state[:, :3],
        ["x (m)", "y (m)", "φ (rad)"],
        "Figure 5: control state performance",
        ax,
        fig,
        "plot_states",
        ref=True,
    )


def plot_errors(runs: Runs, *, ax: Any = None, fig: Any = None) -> Any:
    """Figure 6: ``|e_x|``, ``|e_y|``, ``|e_φ|`` of each run on log scales."""
    return _three(
        runs,
        lambda r: r.error,
        ["|e_x| (m)", "|e_y| (m)", "|e_φ| (rad)"],
        "Figure 6: error response (log scale: the start-up is 44 mm, the steady state ~5e-5 m)",
        ax,
        fig,
        "plot_errors",
        log=True,
    )


def plot_sliding(runs: Runs, *, ax: Any = None, fig: Any = None) -> Any:
    """Figure 7: the sliding variables of each run (their chattering as a band)."""
    return _three(
        runs,
        lambda r: r.sliding,
        ["S_x (m/s)", "S_y (m/s)", "S_φ (rad/s)"],
        "Figure 7: sliding surface",
        ax,
        fig,
        "plot_sliding",
    )


def plot_path(runs: Runs, *, ax: Any = None, title: str = "Figure 8: trajectory tracking") -> Any:
    """Figure 8: each run's path against the reference."""
    pairs = _runs(runs)
    figure, a = _one_axes(ax, (6.0, 6.5), "plot_path")
    _draw_path(a, [(LABELS.get(n, n), r, STYLES.get(n, {})) for n, r in pairs])
    _legend_below(a)
    a.set_title(title)
    return figure


def plot_path_zoom(runs: Runs, at: float = 3.0, *, ax: Any = None) -> Any:
    """Figure 9: a steady-state gap, magnified: the positions around time ``at`` relative to the
    reference point then, in micrometres (the paper's figure zooms on the start-up instead)."""
    pairs = _runs(runs)
    figure, a = _one_axes(ax, (6.0, 6.5), "plot_path_zoom")
    r0 = pairs[0][1]
    k = int(np.searchsorted(r0.t, min(at, r0.t[-1])))
    k = min(k, len(r0.t) - 1)
    centre = r0.reference[k, :2]
    window = slice(max(k - 2, 0), k + 3)
    for name, r in pairs:
        style = STYLES.get(name, {"color": "C0"})
        rel = (r.state[window, :2] - centre) * 1e6
        a.plot(rel[:, 0], rel[:, 1], marker="o", ms=4, label=LABELS.get(name, name), **style)
        gap = np.linalg.norm(r.error[k, :2]) * 1e6
        a.annotate(
            f"{gap:.0f} µm",
            xy=tuple((r.state[k, :2] - centre) * 1e6),
            xytext=(6, -12),
            textcoords="offset points",
            fontsize=8,
            color=style["color"],
        )
    rel = (r0.reference[window, :2] - centre) * 1e6
    a.plot(rel[:, 0], rel[:, 1], marker="x", ms=6, label="reference", **REFERENCE)
    half = 4 * max(max(abs(r.error[k, :2]).max() for _, r in pairs), 1e-6) * 1e6
    a.set_xlim(-half, half)
    a.set_ylim(-half, half)
    a.set_aspect("equal")
    a.set_xlabel(f"Δx from the reference point ({centre[0]:.3f}, {centre[1]:.3f}) m (µm)")
    a.set_ylabel("Δy (µm)")
    a.grid(alpha=0.3)
    _legend_below(a, ncol=3)
    step = float(r0.t[1] - r0.t[0]) if len(r0.t) > 1 else 0.0
    a.set_title(f"Figure 9: the steady-state gap at t = {r0.t[k]:.2f} s (samples {step * 1e3:g} ms apart)", fontsize=10)
    return figure


def plot_noise(runs: Runs, *, ax: Any = None, fig: Any = None) -> Any:
    """Figure 10: each run's path beside its noisy measured pose, one panel per run."""
    pairs = _runs(runs)
    figure, area = _area(ax, fig, (5.5 * len(pairs) + 1, 6.0), "plot_noise")
    axes = area.subplots(1, len(pairs), sharex=True, sharey=True, squeeze=False)[0]
    for a, (name, r) in zip(axes, pairs):
        a.plot(r.measured[:, 0], r.measured[:, 1], ".", ms=2, color="0.6", label="measured pose (noisy)")
        _draw_path(a, [(LABELS.get(name, name), r, STYLES.get(name, {}))])
        a.set_title(LABELS.get(name, name))
        _legend_below(a)
    area.suptitle("Figure 10: tracking under measurement noise, power 0.001 m²·s held 0.1 s (σ = 0.1 m)")
    return figure


def _new_figure(figsize: Tuple[float, float]) -> Any:
    """A figure for a file: no pyplot (nothing to show, nothing kept after it is saved)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _save(fig: Any, path: Path, paths: List[Path]) -> None:
    fig.savefig(path, dpi=120)
    paths.append(path)


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"invalid format {fmt!r}: expected one of {FORMATS}")


def write_figures(report: PaperReport, out: Path, fmt: str = "png") -> List[Path]:
    """Writes Figures 5–10 into ``out`` as ``fmt`` (png, svg or pdf) and returns their paths."""
    _check_format(fmt)
    _matplotlib("write_figures")
    out.mkdir(parents=True, exist_ok=True)
    nominal = [(c, report.results[f"{c}/nominal"]) for c in ("asmc_rbf", "smc") if f"{c}/nominal" in report.results]
    paths: List[Path] = []
    _save(plot_states(nominal, fig=_new_figure((9, 7))), out / f"fig5_states.{fmt}", paths)
    _save(plot_errors(nominal, fig=_new_figure((9, 7))), out / f"fig6_errors.{fmt}", paths)
    _save(plot_sliding(nominal, fig=_new_figure((9, 7))), out / f"fig7_sliding.{fmt}", paths)
    _save(plot_path(nominal, ax=_new_figure((6, 6.5)).add_subplot()), out / f"fig8_path.{fmt}", paths)
    _save(plot_path_zoom(nominal, ax=_new_figure((6, 6.5)).add_subplot()), out / f"fig9_path_zoom.{fmt}", paths)
    noisy = [(c, report.results[f"{c}/noise"]) for c in ("asmc_rbf", "smc") if f"{c}/noise" in report.results]
    if noisy:
        _save(plot_noise(noisy, fig=_new_figure((5.5 * len(noisy) + 1, 6))), out / f"fig10_path_noise.{fmt}", paths)
    return paths


# --- beyond the paper ---------------------------------------------------------------------------


def plot_mismatch(report: RobustnessReport, *, ax: Any = None) -> Any:
    """The mismatch runs' position error ``max(|e_x|, |e_y|)`` over time, log scale."""
    figure, a = _one_axes(ax, (9.0, 4.5), "plot_mismatch")
    for c, r in report.mismatch.items():
        style = STYLES.get(c, {})
        _signal(
            a,
            r.t,
            np.abs(r.error[:, :2]).max(axis=1),
            log=True,
            color=style.get("color", "C0"),
            ls=style.get("ls", "-"),
            lw=style.get("lw", 1.0),
            label=LABELS.get(c, c),
        )
    a.set_yscale("log")
    a.set_xlabel("t (s)")
    a.set_ylabel("max(|e_x|, |e_y|) (m)")
    a.set_title(
        "Model mismatch: mass ×1.3, friction ×2, inertia ×1.2\n"
        "(ASMC-RBF and SMC without a model coincide: the paper's nets output ≈ 0)",
        fontsize=9,
    )
    a.grid(alpha=0.3, which="both")
    _legend_right(a)
    return figure


def plot_monte_carlo(report: RobustnessReport, *, ax: Any = None, fig: Any = None) -> Any:
    """The Monte Carlo distributions per controller: steady-state error (m) and control energy."""
    figure, area = _area(ax, fig, (10.0, 4.5), "plot_monte_carlo")
    axes = area.subplots(1, 2)
    names = list(report.monte_carlo)
    errs = [report.monte_carlo[c].metrics["steady_state_error"] for c in names]
    energy = [report.monte_carlo[c].metrics["control_energy"] for c in names]
    axes[0].boxplot([e[np.isfinite(e)] for e in errs])
    axes[0].set_yscale("log")
    axes[0].set_ylabel("steady-state error (m)")
    axes[1].boxplot([u[np.isfinite(u)] for u in energy])
    axes[1].set_ylabel("control energy ∫uᵀu dt (drive input² · s)")
    for a in axes:
        a.set_xticks(range(1, len(names) + 1), [LABELS.get(c, c) for c in names])
        a.tick_params(axis="x", labelsize=8)
        a.grid(alpha=0.3, which="both")
    n = len(report.monte_carlo[names[0]].diverged) if names else 0
    area.suptitle(f"Monte Carlo: {n} plants, ±30 % mass, wheel friction, body inertia")
    return figure


def write_robustness_figures(report: RobustnessReport, out: Path, fmt: str = "png") -> List[Path]:
    """Mismatch error traces and the Monte Carlo distributions, as ``fmt``."""
    _check_format(fmt)
    _matplotlib("write_robustness_figures")
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    _save(plot_mismatch(report, ax=_new_figure((9, 4.5)).add_subplot()), out / f"robustness_mismatch.{fmt}", paths)
    if report.monte_carlo:
        _save(plot_monte_carlo(report, fig=_new_figure((10, 4.5))), out / f"robustness_monte_carlo.{fmt}", paths)
    return paths


def plot_firmware(report: FirmwareReport, *, ax: Any = None, fig: Any = None) -> Any:
    """Steady-state error against each swept software-in-the-loop field, one line per
    controller, the bound of the firmware operating point dashed."""
    figure, area = _area(ax, fig, (12.0, 4.6), "plot_firmware")
    axes = np.atleast_1d(area.subplots(1, max(len(report.sweeps), 1), sharey=True))
    titles = {
        "compute_delay": ("computation delay (ms)", 1e3),
        "encoder_resolution": ("encoder resolution (counts/rev)", 1.0),
        "encoder_bandwidth": ("encoder observer bandwidth (rad/s)", 1.0),
    }
    for a, sweep in zip(axes, report.sweeps):
        xlabel, scale = titles.get(sweep.field, (sweep.field, 1.0))
        finite = [v for v in sweep.values if v is not None]
        exact = 4.0 * max(finite) if len(finite) < len(sweep.values) else None
        x = np.array([exact if v is None else v * scale for v in sweep.values], dtype=float)
        for c, e in sweep.position.items():
            a.plot(x, e, marker="o", label=LABELS.get(c, c), **STYLES.get(c, {}))
        a.axhline(BOUNDS[0], color="k", ls="--", lw=0.8, label="1 mm bound")
        if sweep.field != "compute_delay":
            a.set_xscale("log")
            a.minorticks_off()
            a.set_xticks(x, ["exact" if v is None else f"{v:g}" for v in sweep.values], fontsize=8)
        a.set_yscale("log")
        a.set_xlabel(xlabel)
        a.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("steady-state position error (m)")
    _legend_right(axes[-1])
    area.suptitle(
        "Software in the loop at 1 kHz, yaw wrapped to ±π: each panel varies one field, the others at "
        "1 ms delay, 4096 counts/rev, 1000 rad/s",
        fontsize=9,
    )
    return figure


def write_firmware_figure(report: FirmwareReport, out: Path, fmt: str = "png") -> List[Path]:
    """The software-in-the-loop figure (:func:`plot_firmware`), as ``fmt``."""
    _check_format(fmt)
    _matplotlib("write_firmware_figure")
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    _save(plot_firmware(report, fig=_new_figure((12, 4.6))), out / f"firmware_sil.{fmt}", paths)
    return paths


def plot_tuning(result: Any, *, ax: Any = None) -> Any:
    """The convergence of a tuning (:class:`omnismc.TuneResult`): the best score against the
    candidates scored, with the untuned and tuned held-out scores."""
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


# --- the animation ------------------------------------------------------------------------------

#: Frames per second of :func:`animate` (the default).
FPS = 30
#: An animation's frame count above which :func:`animate` refuses (lower ``fps`` or raise ``speed``).
MAX_FRAMES = 20_000


def frame_times(result: SimResult, speed: float = 1.0, fps: float = FPS) -> np.ndarray:
    """The simulated instants :func:`animate` draws, s: from the trace's first to its last,
    ``speed / fps`` apart (and the last one): ``1 + ceil(duration · fps / speed)`` frames."""
    t = result.t
    if len(t) == 0:
        return np.zeros(0)
    duration = float(t[-1] - t[0])
    frames = 1 + math.ceil(round(duration * fps / speed, 9))
    times: np.ndarray = np.minimum(t[0] + np.arange(frames) * (speed / fps), t[-1])
    return times


def _positive(name: str, v: Any) -> float:
    if isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool):
        x = float(v)
        if math.isfinite(x) and x > 0:
            return x
    raise ParameterError(
        f"invalid {name} = {v!r}: expected a finite number > 0", field=name, value=v, expected="a finite number > 0"
    )


def _animation_suffix(path: Union[str, os.PathLike[str]], field: str = "path") -> str:
    """The animation file's suffix, ``.gif`` or ``.mp4``; anything else refused, naming ``field``."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ParameterError(
            f"invalid {field} = {str(path)!r}: expected a .gif or .mp4 file",
            field=field,
            value=str(path),
            expected="a file name ending in .gif or .mp4",
        )
    return suffix


def animate(
    result: SimResult,
    path: Union[str, os.PathLike[str], None] = None,
    speed: float = 1.0,
    *,
    fps: float = FPS,
    ax: Any = None,
    dpi: float = 80.0,
) -> Any:
    """The run as a ``matplotlib.animation.FuncAnimation``: the robot (its body, its heading,
    its three wheels at their angles and, as arrows along each wheel's rolling direction, the
    mean wheel input of the frame's interval: the 95th percentile of them 1.5 body radii long,
    none longer than ``omnismc.drawing.MAX_ARROW`` radii),
    the reference path and the reference's point now (a cross), the trail of the robot and the
    time. Drawn by :class:`omnismc.drawing.RobotDrawing`, as the gymnasium environment's
    frames are.

    ``speed``: simulated seconds per second of animation (0.25: four times slower); ``fps``:
    frames per second; frames fall at :func:`frame_times` (``1 + ceil(duration · fps /
    speed)`` of them). ``path``: also save it there, ``.gif`` (pillow) or ``.mp4`` (needs
    ffmpeg), at ``dpi`` (a 5.5-inch figure: 440 × 440 pixels at 80), written whole or not at
    all. ``ax``: draw in that Axes (default: a new pyplot figure). In Jupyter, show it with
    ``IPython.display.HTML(anim.to_jshtml())``."""
    speed = _positive("speed", speed)
    fps = _positive("fps", fps)
    dpi = _positive("dpi", dpi)
    suffix = None if path is None else _animation_suffix(path)
    if len(result.t) < 1:
        raise ParameterError(
            "the run has no trace to animate (run it with a trace)",
            field="result",
            value=result,
            expected="a SimResult with a trace",
        )
    times = frame_times(result, speed, fps)
    if len(times) > MAX_FRAMES:
        raise ParameterError(
            f"invalid speed = {speed:g}: {len(times)} frames at {fps:g} frames/s, more than "
            f"{MAX_FRAMES}; raise speed or lower fps",
            field="speed",
            value=speed,
            expected=f"at most {MAX_FRAMES} frames",
        )
    _matplotlib("SimResult.animate()")
    writer = tmp = None
    if path is not None:
        writer = _writer(Path(path), suffix or ".gif", fps)
        tmp = _temporary(Path(path), suffix or ".gif")  # the folder can be written: checked before drawing
    try:
        anim = _animation(result, times, ax, fps)
        if writer is not None and tmp is not None and path is not None:
            _save_animation(anim, writer, tmp, Path(path), dpi)
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return anim


def _animation(result: SimResult, times: np.ndarray, ax: Any, fps: float) -> Any:
    """The FuncAnimation of :func:`animate`, its frames at ``times``, ``fps`` a second."""
    figure, a = _one_axes(ax, (5.5, 5.5), "SimResult.animate()")
    from matplotlib.animation import FuncAnimation

    from .drawing import RobotDrawing, view_limits

    t, state, control = result.t, result.state, result.control
    rows = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    # The mean input of each frame's interval (a chattering input averages to what it drives).
    starts = np.concatenate([[0], rows[:-1] + 1])
    inputs = np.array(
        [control[min(s, e) : e + 1].mean(axis=0) if len(control) else np.zeros(3) for s, e in zip(starts, rows)]
    )
    plant = result.scenario.plant_params or result.scenario.params
    wheel_distance, wheel_radius = float(plant["wheel_distance"]), float(plant["wheel_radius"])
    # An arrow 1.5 body radii long for the 95th percentile of the inputs drawn (the start-up's
    # peak would shrink the rest to nothing), at most MAX_ARROW radii.
    finite = np.abs(inputs[np.isfinite(inputs)])
    scale = float(np.percentile(finite, 95)) / 1.5 if finite.size else 1.0
    limits = view_limits(np.vstack([result.reference[:, :2], state[:, :2]]), wheel_distance)
    drawing = RobotDrawing(a, result.reference, wheel_distance, wheel_radius, limits, input_scale=scale or 1.0)
    a.set_aspect("equal")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_title(describe(result.scenario), fontsize=9)
    clock = a.text(0.02, 0.98, "", transform=a.transAxes, va="top", ha="left", fontsize=9)
    # Thin a long trail to about 2000 points a frame (the line looks the same).
    stride = max(1, len(t) // 2000)

    def frame(k: int) -> List[Any]:
        i = int(rows[k])
        trail = state[: i + 1 : stride, :2]
        trail = np.vstack([trail, state[i, :2]])
        artists = drawing.update(state[i, :3], trail, inputs=inputs[k], reference=result.reference[i, :2])
        clock.set_text(f"t = {times[k]:.2f} s")
        return [*artists, clock]

    anim = FuncAnimation(figure, frame, frames=len(times), interval=1000.0 / fps, blit=False, repeat=True)
    anim.drawing = drawing  # type: ignore[attr-defined]  # for callers that move it further
    anim.frame_times = times  # type: ignore[attr-defined]
    return anim


def _writer(path: Path, suffix: str, fps: float) -> Any:
    """The writer of ``path``'s format: pillow for a GIF, ffmpeg for an MP4."""
    from matplotlib import animation

    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ParameterError(
                f"cannot write {str(path)!r}: an MP4 needs ffmpeg, which is not installed; write a .gif instead",
                field="path",
                value=str(path),
                expected="a .gif, or ffmpeg installed",
            )
        return animation.FFMpegWriter(fps=cast(Any, fps))  # a float rate is fine for ffmpeg
    return animation.PillowWriter(fps=cast(Any, fps))


def _temporary(path: Path, suffix: str) -> str:
    """A temporary file beside ``path`` (the same folder, so that a rename replaces it whole)."""
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=f".partial{suffix}")
        os.close(fd)
    except OSError as e:
        raise ParameterError(
            f"cannot write the file {str(path)!r}: {e.strerror or e}",
            field="path",
            value=str(path),
            expected="a file that can be written",
        ) from None
    return tmp


def _save_animation(anim: Any, writer: Any, tmp: str, path: Path, dpi: float) -> None:
    """Saves ``anim`` into ``tmp`` and renames it ``path``: the file whole or not at all."""
    try:
        anim.save(tmp, writer=writer, dpi=dpi)
        os.chmod(tmp, 0o666 & ~_umask())  # as a new file would be (mkstemp makes it 0600)
        os.replace(tmp, path)
    except OSError as e:
        raise ParameterError(
            f"cannot write the file {str(path)!r}: {e.strerror or e}",
            field="path",
            value=str(path),
            expected="a file that can be written",
        ) from None


__all__ = [
    "plot_result",
    "compare",
    "animate",
    "frame_times",
    "describe",
    "controller_label",
    "plot_states",
    "plot_errors",
    "plot_sliding",
    "plot_path",
    "plot_path_zoom",
    "plot_noise",
    "plot_mismatch",
    "plot_monte_carlo",
    "plot_firmware",
    "plot_tuning",
    "write_figures",
    "write_robustness_figures",
    "write_firmware_figure",
    "FORMATS",
    "GROUPS",
    "BINS",
    "DEFAULT_SIGNALS",
]
