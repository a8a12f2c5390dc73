"""Beyond the paper: model mismatch, a Monte Carlo over parameter spread, and switching functions."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from .._api import RobotParams, SimResult, paper_scenario, simulate
from .._args import flag as _flag
from .._args import positive as _positive
from .._args import whole as _whole
from .._figure import (
    LABELS,
    STYLES,
    _area,
    _legend_right,
    _matplotlib,
    _new_figure,
    _one_axes,
    _out_dir,
    _save,
    _signal,
)
from .._sampling import SEED_END
from ..montecarlo import MonteCarloResult, monte_carlo
from .claims import ClaimsReport

#: The true plant of the mismatch study: the controller keeps the Table 1 model.
MISMATCH = {"mass": 1.3, "wheel_friction": 2.0, "body_inertia": 1.2}
CONTROLLERS = ["asmc_rbf", "smc", "smc_no_model", "asmc_rbf_normalized"]
MC_CONTROLLERS = ["smc", "asmc_rbf", "asmc_rbf_normalized"]


@dataclass
class RobustnessReport(ClaimsReport):
    """What [`robustness_study`][omnismc.robustness_study] found; ``str()`` is its table.

    Attributes
    ----------
    mismatch : dict of str to SimResult
        The mismatch run (true plant mass ×1.3, wheel friction ×2, body inertia ×1.2; the
        controllers keep Table 1) per controller.
    monte_carlo : dict of str to MonteCarloResult
        The Monte Carlo sweep per controller (common random plants).
    claims : list of (str, bool)
        The checked claims, each with whether it holds; ``passed``: all of them.
    """

    mismatch: Dict[str, SimResult]
    monte_carlo: Dict[str, MonteCarloResult]
    claims: List[Tuple[str, bool]] = field(default_factory=list)

    def table(self) -> str:
        """The report as text: a row per controller, then the claims.

        Returns
        -------
        str
            The table.
        """
        lines = [
            "Model mismatch: true plant mass x1.3, wheel friction x2, body inertia x1.2; controllers keep Table 1\n",
            f"{'controller':<22} {'steady-state error m':>21} {'settling s':>11} {'control energy':>15}",
        ]
        for c, r in self.mismatch.items():
            m = r.metrics
            lines.append(f"{c:<22} {m.steady_state_error:>21.3e} {m.settling_time:>11.3f} {m.control_energy:>15.4g}")
        if self.monte_carlo:
            n = len(next(iter(self.monte_carlo.values())).diverged)
            lines += [
                "",
                f"Monte Carlo: {n} plants, mass, wheel friction, body inertia each x U(0.7, 1.3)\n",
                f"{'controller':<22} {'ss error median':>16} {'p95':>10} {'max':>10} "
                f"{'energy median':>14} {'p95':>10} {'diverged':>9}",
            ]
            for c, mc in self.monte_carlo.items():
                e, u = mc.metrics["steady_state_error"], mc.metrics["control_energy"]
                lines.append(
                    f"{c:<22} {np.nanmedian(e):>16.3e} {np.nanpercentile(e, 95):>10.3e} {np.nanmax(e):>10.3e} "
                    f"{np.nanmedian(u):>14.4g} {np.nanpercentile(u, 95):>10.4g} {int(mc.diverged.sum()):>9}"
                )
        lines += self.claim_lines()
        return "\n".join(lines)


def robustness_study(
    n: int = 200, seed: int = 0, t_end: float = 5.0, spread: float = 0.3, executor: Any = None, progress: bool = True
) -> RobustnessReport:
    """Runs the mismatch scenario for every controller and a Monte Carlo of plants around it.

    The controllers are SMC, SMC without a model, the paper's ASMC-RBF and the normalised
    ASMC-RBF; the Monte Carlo spreads mass, wheel friction and body inertia by ±``spread``, the
    same plants for each controller (common random numbers).

    Parameters
    ----------
    n : int, default 200
        Plants of the Monte Carlo, a whole number >= 0 (0: no Monte Carlo).
    seed : int, default 0
        Seeds the draws, a whole number in [0, 2**63).
    t_end : float, default 5.0
        Each run's length, s.
    spread : float, default 0.3
        The parameters' relative spread.
    executor : concurrent.futures.Executor, optional
        Runs the sweeps' chunks (as for [`monte_carlo`][omnismc.monte_carlo]).
    progress : bool, default True
        Shows the sweeps' progress bars.

    Returns
    -------
    RobustnessReport
        The runs, the sweeps and the claims checked on them.

    Raises
    ------
    ParameterError
        An invalid ``n``, ``seed``, ``t_end`` or ``progress``, naming it, before any run.

    Examples
    --------
    >>> import omnismc
    >>> report = omnismc.robustness_study(n=0, t_end=2.5, progress=False)
    >>> sorted(report.mismatch), report.monte_carlo
    (['asmc_rbf', 'asmc_rbf_normalized', 'smc', 'smc_no_model'], {})
    """
    n = _whole("n", n, 0)
    seed = _whole("seed", seed, 0, SEED_END)
    progress, t_end = _flag("progress", progress), _positive("t_end", t_end)
    true_plant = RobotParams().scaled(**MISMATCH)
    mismatch = {c: simulate(paper_scenario(c, plant_params=true_plant, t_end=t_end)) for c in CONTROLLERS}
    perturb = {"mass": spread, "wheel_friction": spread, "body_inertia": spread}
    mcs = (
        {
            c: monte_carlo(
                paper_scenario(c, t_end=t_end), n, perturb=perturb, seed=seed, executor=executor, progress=progress
            )
            for c in MC_CONTROLLERS
        }
        if n > 0
        else {}
    )
    report = RobustnessReport(mismatch=mismatch, monte_carlo=mcs)
    paper_err = mismatch["asmc_rbf"].metrics.steady_state_error
    norm_err = mismatch["asmc_rbf_normalized"].metrics.steady_state_error
    report.claims.append(
        (
            f"the paper's ASMC-RBF loses tracking under mismatch (steady-state error {paper_err:.2e} m > 1e-3 m)",
            paper_err > 1e-3,
        )
    )
    report.claims.append(
        (f"the normalised ASMC-RBF holds it (steady-state error {norm_err:.2e} m <= 1e-4 m)", norm_err <= 1e-4)
    )
    if "asmc_rbf_normalized" in mcs:
        worst = float(np.nanmax(mcs["asmc_rbf_normalized"].metrics["steady_state_error"]))
        report.claims.append(
            (
                f"the normalised ASMC-RBF tracks every Monte Carlo plant (worst {worst:.2e} m "
                f"<= 1e-4 m, none diverged)",
                worst <= 1e-4 and not mcs["asmc_rbf_normalized"].diverged.any(),
            )
        )
    return report


def switching_study(t_end: float = 5.0, widths: Tuple[float, ...] = (0.005, 0.02, 0.1)) -> List[Dict[str, Any]]:
    """Sign, saturation and tanh switching for SMC and the normalised ASMC-RBF: chattering index
    against tracking error.

    Parameters
    ----------
    t_end : float, default 5.0
        Each run's length, s.
    widths : tuple of float, default (0.005, 0.02, 0.1)
        The boundary layers' widths of saturation and tanh (m/s: the sliding variable's unit).

    Returns
    -------
    list of dict
        One row per (controller, switching, width): ``controller``, ``switching``, ``width``,
        ``chattering`` (1/s), ``steady_state_error`` (m), ``rmse_x`` (m), ``control_energy``.

    Examples
    --------
    >>> from omnismc.studies import switching_study
    >>> rows = switching_study(t_end=2.2, widths=(0.02,))
    >>> [(r["controller"], r["switching"]) for r in rows][:3]
    [('smc', 'sign'), ('asmc_rbf_normalized', 'sign'), ('smc', 'saturation')]
    """
    rows: List[Dict[str, Any]] = []
    sweeps: List[Tuple[str, Optional[float]]] = [("sign", None)] + [
        (k, w) for k in ("saturation", "tanh") for w in widths
    ]
    for sw, w in sweeps:
        over: Dict[str, Any] = {"surface": {"switching": sw if w is None else {sw: w}}, "t_end": t_end}
        for c in ("smc", "asmc_rbf_normalized"):
            m = simulate(paper_scenario(c, **over)).metrics
            rows.append(
                {
                    "controller": c,
                    "switching": sw,
                    "width": w,
                    "chattering": m.chattering,
                    "steady_state_error": m.steady_state_error,
                    "rmse_x": m.steady_state_rmse[0],
                    "control_energy": m.control_energy,
                }
            )
    return rows


def switching_table(rows: List[Dict[str, Any]]) -> str:
    """The rows of [`switching_study`][omnismc.studies.switching_study] as a text table.

    Parameters
    ----------
    rows : list of dict
        The study's rows.

    Returns
    -------
    str
        A line a row, with a header.
    """
    lines = [
        f"{'controller':<22} {'switching':<11} {'width m/s':>9} {'chattering /s':>14} "
        f"{'ss error m':>11} {'ss RMSE x m':>12}"
    ]
    for r in rows:
        w = "—" if r["width"] is None else f"{r['width']:g}"
        lines.append(
            f"{r['controller']:<22} {r['switching']:<11} {w:>9} {r['chattering']:>14.4g} "
            f"{r['steady_state_error']:>11.3e} {r['rmse_x']:>12.3e}"
        )
    return "\n".join(lines)


# --- figures ------------------------------------------------------------------------------------


def plot_mismatch(report: RobustnessReport, *, ax: Any = None) -> Any:
    """The mismatch runs' position error ``max(|e_x|, |e_y|)`` (m) over time, log scale.

    Parameters
    ----------
    report : RobustnessReport
        The study to draw.
    ax : matplotlib.axes.Axes, optional
        Draws in this Axes; None: a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plot_mismatch
    >>> figure = plot_mismatch(omnismc.robustness_study(n=0, t_end=2.5, progress=False))
    >>> len(figure.axes)
    1
    """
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
    """The Monte Carlo distributions per controller: steady-state error (m) and control energy.

    Parameters
    ----------
    report : RobustnessReport
        The study to draw (with a Monte Carlo: ``n`` > 0).
    ax : matplotlib.axes.Axes, optional
        Draws in the area of this Axes; None: a new figure.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draws in this figure instead.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    MissingExtraError
        matplotlib is not installed.
    """
    figure, area = _area(ax, fig, (10.0, 4.5), "plot_monte_carlo")
    axes = area.subplots(1, 2)
    names = list(report.monte_carlo)
    errs = [report.monte_carlo[c].metrics["steady_state_error"] for c in names]
    energy = [report.monte_carlo[c].metrics["control_energy"] for c in names]
    axes[0].boxplot([e[np.isfinite(e)] for e in errs])
    axes[0].set_yscale("log")
    axes[0].set_ylabel("steady-state error (m)")
    axes[1].boxplot([u[np.isfinite(u)] for u in energy])
    axes[1].set_ylabel("control energy ∫uᵀu dt (N²·m²·s)")
    for a in axes:
        a.set_xticks(range(1, len(names) + 1), [LABELS.get(c, c) for c in names])
        a.tick_params(axis="x", labelsize=8)
        a.grid(alpha=0.3, which="both")
    n = len(report.monte_carlo[names[0]].diverged) if names else 0
    area.suptitle(f"Monte Carlo: {n} plants, ±30 % mass, wheel friction, body inertia")
    return figure


def write_robustness_figures(report: RobustnessReport, out: Path, fmt: str = "png") -> List[Path]:
    """The mismatch error traces and the Monte Carlo distributions, written as ``fmt``.

    Parameters
    ----------
    report : RobustnessReport
        The study to draw.
    out : os.PathLike
        The folder the files go into (made when missing).
    fmt : str, default "png"
        The files' format (a matplotlib one: ``"png"``, ``"pdf"``, ``"svg"`` …).

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ParameterError
        A format matplotlib does not write, or a folder that cannot be made, naming it.
    MissingExtraError
        matplotlib is not installed.
    """
    out = _out_dir(out, fmt)
    _matplotlib("write_robustness_figures")
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    _save(plot_mismatch(report, ax=_new_figure((9, 4.5)).add_subplot()), out / f"robustness_mismatch.{fmt}", paths)
    if report.monte_carlo:
        _save(plot_monte_carlo(report, fig=_new_figure((10, 4.5))), out / f"robustness_monte_carlo.{fmt}", paths)
    return paths


__all__ = [
    "robustness_study",
    "RobustnessReport",
    "switching_study",
    "switching_table",
    "MISMATCH",
    "plot_mismatch",
    "plot_monte_carlo",
    "write_robustness_figures",
]
