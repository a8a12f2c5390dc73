"""The paper's claims (Table 4 and the robustness remarks) checked against our runs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .._api import SimResult, paper_scenario, simulate
from .._args import refuse
from .._figure import (
    LABELS,
    REFERENCE,
    STYLES,
    _area,
    _draw_path,
    _legend_below,
    _legend_right,
    _matplotlib,
    _new_figure,
    _one_axes,
    _out_dir,
    _save,
    _signal,
    conditions,
    titled,
)

#: Table 4 of the paper: steady-state error (m), settling time (s), overshoot (%).
PAPER_TABLE4: Dict[str, Dict[str, float]] = {
    "asmc_rbf": {"steady_state_error": 6.25e-5, "settling_time": 0.3, "overshoot_percent": 0.0399e-4},
    "smc": {"steady_state_error": 6.66e-5, "settling_time": 0.3, "overshoot_percent": 0.0401e-4},
}

#: What "still tracks" means for the perturbed scenarios (the paper shows figures, no numbers):
#: steady-state position error bound per scenario, m.
ROBUSTNESS_BOUND: Dict[str, float] = {"disturbance": 1e-3, "varying": 1e-3, "noise": 0.5}
"""The noise bound is five noise standard deviations (σ = √(0.001 / 0.1 s) = 0.1 m): bounded,
not precise, tracking; the others allow 16 times the nominal Table 4 figure."""


@dataclass
class Check:
    """One claim of the paper and what our run gave."""

    controller: str
    scenario: str
    quantity: str
    paper: Optional[float]
    ours: float
    bound: Optional[float]
    passed: Optional[bool]
    note: str = ""


@dataclass
class PaperReport:
    """Our runs against the paper (what [`validate_paper`][omnismc.validate_paper] returns);
    ``passed`` is False when a checked claim fails.

    Attributes
    ----------
    checks : list of Check
        Each claim: the controller, scenario and quantity, the paper's figure, ours, the bound
        checked (None: reported only) and whether it held (None: not checked).
    results : dict of str to SimResult
        Every run, keyed ``"controller/scenario"`` (``"asmc_rbf/nominal"`` …), for figures.

    Examples
    --------
    >>> import omnismc
    >>> report = omnismc.validate_paper(t_end=2.5, scenarios=["nominal"])
    >>> report.passed, sorted(report.results)
    (True, ['asmc_rbf/nominal', 'smc/nominal', 'smc_no_model/nominal'])
    >>> print(report.table().splitlines()[-1])
    all checked claims hold
    """

    checks: List[Check] = field(default_factory=list)
    results: Dict[str, SimResult] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Every checked claim holds, and there is at least one."""
        return any(c.passed for c in self.checks) and all(c.passed is not False for c in self.checks)

    def table(self) -> str:
        """The report as a fixed-width text table."""
        head = f"{'controller':<12} {'scenario':<12} {'quantity':<20} {'paper':>11} {'ours':>11} {'bound':>11}  result"
        lines = [head, "-" * len(head)]

        def fmt(v: Optional[float]) -> str:
            return "—" if v is None else f"{v:.4g}"

        for c in self.checks:
            verdict = {True: "ok", False: "MISSED", None: "reported"}[c.passed]
            lines.append(
                f"{c.controller:<12} {c.scenario:<12} {c.quantity:<20} {fmt(c.paper):>11} {fmt(c.ours):>11} "
                f"{fmt(c.bound):>11}  {verdict}{'  (' + c.note + ')' if c.note else ''}"
            )
        lines.append("")
        lines.append("all checked claims hold" if self.passed else "some claims are MISSED")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def validate_paper(t_end: float = 5.0, scenarios: Optional[List[str]] = None) -> PaperReport:
    """Runs the paper's scenarios for ASMC-RBF and SMC and checks its claims.

    Nominal: Table 4, steady-state error at or under the paper's and settling within 0.3 s
    (overshoot is reported, not checked: the paper does not define it for tracking). Disturbance,
    parameter drift and noise: the run stays bounded with the steady-state error under
    ``omnismc.studies.paper.ROBUSTNESS_BOUND`` (1 mm; 0.5 m under noise: the paper claims
    stability and shows figures only). ASMC-RBF and SMC run every scenario, SMC without its
    model the nominal one (reported, not checked).

    Parameters
    ----------
    t_end : float, default 5.0
        Each run's length, s: longer than the steady-state window's start (2 s).
    scenarios : list of str, optional
        Among ``"nominal"``, ``"disturbance"``, ``"varying"`` and ``"noise"``; None: all four.

    Returns
    -------
    PaperReport
        The claims checked and every run.

    Raises
    ------
    ParameterError
        Naming ``t_end`` when the runs would end before the steady-state window opens.

    Examples
    --------
    >>> import omnismc
    >>> report = omnismc.validate_paper(t_end=2.5, scenarios=["nominal"])
    >>> [c.passed for c in report.checks if c.controller == "asmc_rbf"]
    [True, True, None]
    """
    steady = paper_scenario().metrics["steady_state_from"]
    if not (isinstance(t_end, (int, float)) and t_end > steady):
        # Every claim is about t >= steady_state_from: a shorter run cannot check any.
        longer = f"a run longer than the steady-state window's start ({steady:g} s), or no claim can be checked"
        raise refuse("t_end", t_end, longer)
    report = PaperReport()
    names = scenarios or ["nominal", "disturbance", "varying", "noise"]
    for controller in ("asmc_rbf", "smc", "smc_no_model"):
        for name in names if controller != "smc_no_model" else ["nominal"]:
            result = simulate(paper_scenario(controller, name, t_end=t_end))
            report.results[f"{controller}/{name}"] = result
            m = result.metrics
            if controller == "smc_no_model":
                # The paper's "traditional SMC" may be this one (README, errata 8): reported.
                for q in ("steady_state_error", "settling_time", "overshoot_percent"):
                    report.checks.append(
                        Check(
                            controller,
                            name,
                            q,
                            PAPER_TABLE4["smc"][q],
                            getattr(m, q),
                            None,
                            None,
                            "another reading of the paper's SMC",
                        )
                    )
            elif name == "nominal":
                paper = PAPER_TABLE4[controller]
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "steady_state_error",
                        paper["steady_state_error"],
                        m.steady_state_error,
                        paper["steady_state_error"],
                        m.steady_state_error <= paper["steady_state_error"],
                        "max |e_x|,|e_y| for t >= 2 s",
                    )
                )
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "settling_time",
                        paper["settling_time"],
                        m.settling_time,
                        paper["settling_time"],
                        m.settling_time <= paper["settling_time"],
                        "6 mm band",
                    )
                )
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "overshoot_percent",
                        paper["overshoot_percent"],
                        m.overshoot_percent,
                        None,
                        None,
                        "definition differs, see docs",
                    )
                )
            else:
                bound = ROBUSTNESS_BOUND[name]
                ok = math.isfinite(m.steady_state_error) and m.steady_state_error <= bound
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "steady_state_error",
                        None,
                        m.steady_state_error,
                        bound,
                        ok,
                        "paper: tracking is kept",
                    )
                )
    return report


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
    area.suptitle(titled(title, [r.scenario for _, r in pairs]))
    return figure


def plot_states(runs: Runs, *, ax: Any = None, fig: Any = None) -> Any:
    """Figure 5: x, y and φ of each run against the reference, three panels over time (m, m,
    rad).

    Parameters
    ----------
    runs : mapping of str to SimResult, or sequence of (str, SimResult)
        The runs by controller name (``{"asmc_rbf": result, "smc": other}``); a preset's name
        gives its label and line style.
    ax : matplotlib.axes.Axes, optional
        An Axes of a grid whose place the panels share.
    fig : matplotlib.figure.Figure or SubFigure, optional
        A figure to fill instead; with neither, a new pyplot figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``ax`` or ``fig`` (not an Axes or Figure; both given).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_states
    >>> short = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
    >>> runs = {c: omnismc.simulate(omnismc.paper_scenario(c, **short)) for c in ("asmc_rbf", "smc")}
    >>> len(plot_states(runs).axes)
    3
    """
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
    """Figure 6: ``|e_x|``, ``|e_y|`` (m) and ``|e_φ|`` (rad) of each run on log scales.

    Parameters
    ----------
    runs : mapping of str to SimResult, or sequence of (str, SimResult)
        The runs by controller name (``{"asmc_rbf": result, "smc": other}``); a preset's name
        gives its label and line style.
    ax : matplotlib.axes.Axes, optional
        An Axes of a grid whose place the panels share.
    fig : matplotlib.figure.Figure or SubFigure, optional
        A figure to fill instead; with neither, a new pyplot figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``ax`` or ``fig`` (not an Axes or Figure; both given).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_errors
    >>> short = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
    >>> runs = {c: omnismc.simulate(omnismc.paper_scenario(c, **short)) for c in ("asmc_rbf", "smc")}
    >>> [a.get_yscale() for a in plot_errors(runs).axes]
    ['log', 'log', 'log']
    """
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
    """Figure 7: the sliding variables ``S_x``, ``S_y`` (m/s) and ``S_φ`` (rad/s) of each run
    (their chattering as a band).

    Parameters
    ----------
    runs : mapping of str to SimResult, or sequence of (str, SimResult)
        The runs by controller name (``{"asmc_rbf": result, "smc": other}``); a preset's name
        gives its label and line style.
    ax : matplotlib.axes.Axes, optional
        An Axes of a grid whose place the panels share.
    fig : matplotlib.figure.Figure or SubFigure, optional
        A figure to fill instead; with neither, a new pyplot figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``ax`` or ``fig`` (not an Axes or Figure; both given).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_sliding
    >>> short = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
    >>> runs = {c: omnismc.simulate(omnismc.paper_scenario(c, **short)) for c in ("asmc_rbf", "smc")}
    >>> [a.get_ylabel() for a in plot_sliding(runs).axes]
    ['S_x (m/s)', 'S_y (m/s)', 'S_φ (rad/s)']
    """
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
    """Figure 8: each run's path against the reference (m, equal scales).

    Parameters
    ----------
    runs : mapping of str to SimResult, or sequence of (str, SimResult)
        The runs by controller name (``{"asmc_rbf": result, "smc": other}``); a preset's name
        gives its label and line style.
    ax : matplotlib.axes.Axes, optional
        The Axes to draw in; default: a new pyplot figure's.
    title : str, default "Figure 8: trajectory tracking"
        Followed by the conditions the runs share.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``ax`` (not an Axes).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_path
    >>> short = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
    >>> runs = {c: omnismc.simulate(omnismc.paper_scenario(c, **short)) for c in ("asmc_rbf", "smc")}
    >>> plot_path(runs).axes[0].get_title()
    'Figure 8: trajectory tracking — plant = model'
    """
    pairs = _runs(runs)
    figure, a = _one_axes(ax, (6.0, 6.5), "plot_path")
    _draw_path(a, [(LABELS.get(n, n), r, STYLES.get(n, {})) for n, r in pairs])
    _legend_below(a)
    a.set_title(titled(title, [r.scenario for _, r in pairs]))
    return figure


def plot_path_zoom(runs: Runs, at: float = 3.0, *, ax: Any = None) -> Any:
    """Figure 9: a steady-state gap, magnified: the positions around time ``at`` relative to the
    reference point then, in micrometres (the paper's figure zooms on the start-up instead).

    Parameters
    ----------
    runs : mapping of str to SimResult, or sequence of (str, SimResult)
        The runs by controller name (``{"asmc_rbf": result, "smc": other}``); a preset's name
        gives its label and line style.
    at : float, default 3.0
        The time looked at, s (the run's last instant when it ends before).
    ax : matplotlib.axes.Axes, optional
        The Axes to draw in; default: a new pyplot figure's.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``ax`` (not an Axes).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_path_zoom
    >>> short = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
    >>> runs = {c: omnismc.simulate(omnismc.paper_scenario(c, **short)) for c in ("asmc_rbf", "smc")}
    >>> plot_path_zoom(runs, at=0.2).axes[0].get_ylabel()
    'Δy (µm)'
    """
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
    x0, y0 = (round(float(v), 3) + 0.0 for v in centre)  # + 0.0: no "-0.000" for a tiny negative
    a.set_xlabel(f"Δx from the reference point ({x0:.3f}, {y0:.3f}) m (µm)")
    a.set_ylabel("Δy (µm)")
    a.grid(alpha=0.3)
    _legend_below(a, ncol=3)
    step = float(r0.t[1] - r0.t[0]) if len(r0.t) > 1 else 0.0
    a.set_title(f"Figure 9: the steady-state gap at t = {r0.t[k]:.2f} s (samples {step * 1e3:g} ms apart)", fontsize=10)
    return figure


def plot_noise(runs: Runs, *, ax: Any = None, fig: Any = None) -> Any:
    """Figure 10: each run's path beside its noisy measured pose (m), one panel per run.

    Parameters
    ----------
    runs : mapping of str to SimResult, or sequence of (str, SimResult)
        The runs by controller name (``{"asmc_rbf": result, "smc": other}``); a preset's name
        gives its label and line style.
    ax : matplotlib.axes.Axes, optional
        An Axes of a grid whose place the panels share.
    fig : matplotlib.figure.Figure or SubFigure, optional
        A figure to fill instead; with neither, a new pyplot figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``ax`` or ``fig`` (not an Axes or Figure; both given).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_noise
    >>> short = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
    >>> runs = {c: omnismc.simulate(omnismc.paper_scenario(c, "noise", **short)) for c in ("asmc_rbf", "smc")}
    >>> len(plot_noise(runs).axes)
    2
    """
    pairs = _runs(runs)
    figure, area = _area(ax, fig, (5.5 * len(pairs) + 1, 6.0), "plot_noise")
    axes = area.subplots(1, len(pairs), sharex=True, sharey=True, squeeze=False)[0]
    for a, (name, r) in zip(axes, pairs):
        a.plot(r.measured[:, 0], r.measured[:, 1], ".", ms=2, color="0.6", label="measured pose (noisy)")
        _draw_path(a, [(LABELS.get(name, name), r, STYLES.get(name, {}))])
        a.set_title(f"{LABELS.get(name, name)}: {conditions(r.scenario)}", fontsize=10)
        _legend_below(a)
    area.suptitle("Figure 10: tracking under measurement noise")
    return figure


def paper_figures(report: PaperReport) -> List[Tuple[str, Any]]:
    """Figures 5–10 of ``report``'s runs, each in a figure of its own (no pyplot).

    Parameters
    ----------
    report : PaperReport
        What [`validate_paper`][omnismc.validate_paper] gave (its nominal runs; its noise runs
        for Figure 10).

    Returns
    -------
    list of (str, matplotlib.figure.Figure)
        Each figure's file stem (``"fig5_states"`` …) and the figure, in order.
    """
    _matplotlib("write_figures")
    nominal = [(c, report.results[f"{c}/nominal"]) for c in ("asmc_rbf", "smc") if f"{c}/nominal" in report.results]
    figures = [
        ("fig5_states", plot_states(nominal, fig=_new_figure((9, 7)))),
        ("fig6_errors", plot_errors(nominal, fig=_new_figure((9, 7)))),
        ("fig7_sliding", plot_sliding(nominal, fig=_new_figure((9, 7)))),
        ("fig8_path", plot_path(nominal, ax=_new_figure((6, 6.5)).add_subplot())),
        ("fig9_path_zoom", plot_path_zoom(nominal, ax=_new_figure((6, 6.5)).add_subplot())),
    ]
    noisy = [(c, report.results[f"{c}/noise"]) for c in ("asmc_rbf", "smc") if f"{c}/noise" in report.results]
    if noisy:
        figures.append(("fig10_path_noise", plot_noise(noisy, fig=_new_figure((5.5 * len(noisy) + 1, 6)))))
    return figures


def write_figures(report: PaperReport, out: Path, fmt: str = "png") -> List[Path]:
    """Writes Figures 5–10 (``paper_figures``) into ``out``.

    Parameters
    ----------
    report : PaperReport
        What [`validate_paper`][omnismc.validate_paper] gave.
    out : path
        The folder (made if needed).
    fmt : {"png", "svg", "pdf"}
        The files' format.

    Returns
    -------
    list of pathlib.Path
        The files written, in order; every text of each inside its picture.

    Raises
    ------
    ParameterError
        Naming ``fmt`` (not one of the three) or ``out`` (not a folder that can be made),
        before any figure is drawn.

    Examples
    --------
    >>> import tempfile
    >>> import omnismc
    >>> from omnismc.plotting import write_figures
    >>> report = omnismc.validate_paper(t_end=2.5, scenarios=["nominal"])
    >>> with tempfile.TemporaryDirectory() as out:
    ...     [p.name for p in write_figures(report, out)]
    ['fig5_states.png', 'fig6_errors.png', 'fig7_sliding.png', 'fig8_path.png', 'fig9_path_zoom.png']
    """
    out = _out_dir(out, fmt)
    _matplotlib("write_figures")
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    for stem, figure in paper_figures(report):
        _save(figure, out / f"{stem}.{fmt}", paths)
    return paths
