"""Every figure of the package (needs the ``plot`` extra: matplotlib): a run's overview
(:func:`plot_result`, ``SimResult.plot()``), Figures 5–10 of the paper and the robustness
figures. Figures are ``matplotlib.figure.Figure`` objects built directly: the user's backend is
never changed, and they show inline in Jupyter."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ._api import SimResult
from .studies.paper import PaperReport
from .studies.firmware import BOUNDS, FirmwareReport
from .studies.robustness import RobustnessReport

LABELS = {"asmc_rbf": "ASMC-RBF", "smc": "SMC", "smc_no_model": "SMC (no model)",
          "asmc_rbf_normalized": "ASMC-RBF (normalised)"}
STYLES = {"asmc_rbf": dict(color="C0", ls="-", lw=1.4), "smc": dict(color="C1", ls="--", lw=1.2),
          "smc_no_model": dict(color="C2", ls=":", lw=2.0), "asmc_rbf_normalized": dict(color="C3", ls="-.", lw=1.2)}
REFERENCE = dict(color="k", ls=(0, (4, 3)), lw=1.0, zorder=5)
POSE = ["x (m)", "y (m)", "φ (rad)"]
ERRORS = ["|e_x| (m)", "|e_y| (m)", "|e_φ| (rad)"]
SLIDING = ["S_x (m/s)", "S_y (m/s)", "S_φ (rad/s)"]
FORMATS = ("png", "svg", "pdf")
#: Floor of the log-scale error axes: below it an error is drawn at the floor.
LOG_FLOOR = 1e-9


def _figure(**kw: Any) -> Any:
    from matplotlib.figure import Figure

    return Figure(layout="constrained", **kw)


def _log_abs(v: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.maximum(np.abs(v), LOG_FLOOR)
    return out


def _path(ax: Any, runs: Sequence[Tuple[str, SimResult]], label_of: Dict[str, str]) -> None:
    """Paths against the reference (drawn on top, dashed), with the start and the direction."""
    r0 = runs[0][1]
    for name, r in runs:
        ax.plot(r.state[:, 0], r.state[:, 1], label=label_of.get(name, name), **STYLES.get(name, {}))
    ax.plot(r0.reference[:, 0], r0.reference[:, 1], label="reference", **REFERENCE)
    ax.plot(*r0.reference[0, :2], "ko", ms=5, zorder=6, label="start of the reference")
    # The direction: a short arrow along the reference from its start.
    ref = r0.reference[:, :2]
    extent = max(float(np.ptp(ref, axis=0).max()), 1e-12)
    away = np.nonzero(np.linalg.norm(ref - ref[0], axis=1) > 0.12 * extent)[0]
    if away.size:
        ax.annotate("", xy=tuple(ref[away[0]]), xytext=tuple(ref[0]),
                    arrowprops=dict(arrowstyle="-|>", color="k", lw=1.5), zorder=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)


def plot_result(result: SimResult, *, title: Optional[str] = None) -> Any:
    """One run at a glance: the path against the reference, the tracking errors on a log scale
    (the steady state is 1000 times smaller than the start-up), the wheel inputs and the sliding
    variables. Returns a ``matplotlib.figure.Figure``."""
    fig = _figure(figsize=(11, 7))
    grid = fig.add_gridspec(3, 2, width_ratios=(1, 1.4))
    path = fig.add_subplot(grid[:, 0])
    _path(path, [("run", result)], {"run": "robot"})
    path.legend(fontsize=8, loc="best")
    err = fig.add_subplot(grid[0, 1])
    for i, name in enumerate(["e_x", "e_y", "e_φ"]):
        err.semilogy(result.t, _log_abs(result.error[:, i]), lw=0.9, label=f"|{name}|")
    err.set_ylabel("|error| (m, rad)")
    err.legend(fontsize=8, ncol=3, loc="upper right")
    inp = fig.add_subplot(grid[1, 1], sharex=err)
    for i in range(3):
        inp.plot(result.t, result.control[:, i], lw=0.8, label=f"u{i + 1}")
    inp.set_ylabel("drive input u")
    inp.legend(fontsize=8, ncol=3, loc="upper right")
    sl = fig.add_subplot(grid[2, 1], sharex=err)
    for i, name in enumerate(["S_x", "S_y", "S_φ"]):
        sl.plot(result.t, result.sliding[:, i], lw=0.8, label=name)
    sl.set_ylabel("S (m/s, rad/s)")
    sl.set_xlabel("t (s)")
    sl.legend(fontsize=8, ncol=3, loc="upper right")
    for ax in (err, inp, sl):
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(title or repr(result.scenario), fontsize=9)
    return fig


def _three(runs: List[Tuple[str, SimResult]], data: Any, labels: List[str], title: str, *,
           ref: bool = False, log: bool = False) -> Any:
    fig = _figure(figsize=(8, 7))
    axes = fig.subplots(3, 1, sharex=True)
    for i, ax in enumerate(axes):
        for name, r in runs:
            y = data(r)[:, i]
            (ax.semilogy if log else ax.plot)(r.t, _log_abs(y) if log else y, label=LABELS.get(name, name),
                                              **STYLES.get(name, {}))
        if ref:
            r0 = runs[0][1]
            ax.plot(r0.t, r0.reference[:, i], label="reference", **REFERENCE)
        ax.set_ylabel(labels[i])
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(loc="best", fontsize=8, ncol=3, framealpha=0.9)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title)
    return fig


def _save(fig: Any, path: Path, paths: List[Path]) -> None:
    fig.savefig(path, dpi=120)
    paths.append(path)


def write_figures(report: PaperReport, out: Path, fmt: str = "png") -> List[Path]:
    """Writes Figures 5–10 into ``out`` as ``fmt`` (png, svg or pdf) and returns their paths."""
    if fmt not in FORMATS:
        raise ValueError(f"invalid format {fmt!r}: expected one of {FORMATS}")
    out.mkdir(parents=True, exist_ok=True)
    nominal = [(c, report.results[f"{c}/nominal"]) for c in ("asmc_rbf", "smc") if f"{c}/nominal" in report.results]
    paths: List[Path] = []
    _save(_three(nominal, lambda r: r.state[:, :3], POSE, "Figure 5: control state performance", ref=True),
          out / f"fig5_states.{fmt}", paths)
    _save(_three(nominal, lambda r: r.error, ERRORS,
                 "Figure 6: error response (log scale: the start-up is 44 mm, the steady state ~5e-5 m)", log=True),
          out / f"fig6_errors.{fmt}", paths)
    _save(_three(nominal, lambda r: r.sliding, SLIDING, "Figure 7: sliding surface"), out / f"fig7_sliding.{fmt}", paths)

    fig = _figure(figsize=(6, 6))
    ax = fig.subplots()
    _path(ax, nominal, LABELS)
    ax.legend(fontsize=8, loc="center")
    ax.set_title("Figure 8: trajectory tracking")
    _save(fig, out / f"fig8_path.{fmt}", paths)

    # Figure 9: a steady-state gap, magnified: positions relative to the reference at t = 3 s,
    # in micrometres (the paper's figure zooms on the start-up instead).
    fig = _figure(figsize=(6, 6))
    ax = fig.subplots()
    r0 = nominal[0][1]
    k = int(np.searchsorted(r0.t, min(3.0, r0.t[-1])))
    centre = r0.reference[k, :2]
    window = slice(max(k - 2, 0), k + 3)
    for name, r in nominal:
        rel = (r.state[window, :2] - centre) * 1e6
        ax.plot(rel[:, 0], rel[:, 1], marker="o", ms=4, label=LABELS[name], **STYLES[name])
        gap = np.linalg.norm(r.error[k, :2]) * 1e6
        ax.annotate(f"{gap:.0f} µm", xy=tuple((r.state[k, :2] - centre) * 1e6), xytext=(6, -12),
                    textcoords="offset points", fontsize=8, color=STYLES[name]["color"])
    rel = (r0.reference[window, :2] - centre) * 1e6
    ax.plot(rel[:, 0], rel[:, 1], marker="x", ms=6, label="reference", **REFERENCE)
    half = 4 * max(max(abs(r.error[k, :2]).max() for _, r in nominal), 1e-6) * 1e6
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_aspect("equal")
    ax.set_xlabel(f"Δx from the reference point ({centre[0]:.3f}, {centre[1]:.3f}) m, µm")
    ax.set_ylabel("Δy, µm")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"Figure 9: the steady-state gap at t = {r0.t[k]:.2f} s (samples 1 ms apart)", fontsize=10)
    _save(fig, out / f"fig9_path_zoom.{fmt}", paths)

    noisy = [(c, report.results[f"{c}/noise"]) for c in ("asmc_rbf", "smc") if f"{c}/noise" in report.results]
    if noisy:
        fig = _figure(figsize=(11, 5.5))
        axes = fig.subplots(1, len(noisy), sharex=True, sharey=True, squeeze=False)[0]
        for ax, (name, r) in zip(axes, noisy):
            ax.plot(r.measured[:, 0], r.measured[:, 1], ".", ms=2, color="0.6", label="measured pose (noisy)")
            _path(ax, [(name, r)], LABELS)
            ax.set_title(LABELS[name])
        axes[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=2)
        fig.suptitle("Figure 10: tracking under measurement noise, power 0.001 m²·s held 0.1 s (σ = 0.1 m)")
        _save(fig, out / f"fig10_path_noise.{fmt}", paths)
    return paths


def write_robustness_figures(report: RobustnessReport, out: Path, fmt: str = "png") -> List[Path]:
    """Mismatch error traces and the Monte Carlo distributions, as ``fmt``."""
    if fmt not in FORMATS:
        raise ValueError(f"invalid format {fmt!r}: expected one of {FORMATS}")
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    fig = _figure(figsize=(8, 4.5))
    ax = fig.subplots()
    for c, r in report.mismatch.items():
        ax.semilogy(r.t, _log_abs(np.abs(r.error[:, :2]).max(axis=1)), label=LABELS.get(c, c), **STYLES.get(c, {}))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max(|e_x|, |e_y|) (m)")
    ax.set_title("Model mismatch: mass ×1.3, friction ×2, inertia ×1.2\n"
                 "(ASMC-RBF and SMC without a model coincide: the paper's nets output ≈ 0)", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    _save(fig, out / f"robustness_mismatch.{fmt}", paths)
    if report.monte_carlo:
        fig = _figure(figsize=(10, 4.5))
        axes = fig.subplots(1, 2)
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
        n = len(report.monte_carlo[names[0]].diverged)
        fig.suptitle(f"Monte Carlo: {n} plants, ±30 % mass, wheel friction, body inertia")
        _save(fig, out / f"robustness_monte_carlo.{fmt}", paths)
    return paths


def write_firmware_figure(report: FirmwareReport, out: Path, fmt: str = "png") -> List[Path]:
    """Steady-state error against each swept software-in-the-loop field, one line per
    controller, the bound of the firmware operating point dashed; as ``fmt``."""
    if fmt not in FORMATS:
        raise ValueError(f"invalid format {fmt!r}: expected one of {FORMATS}")
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    fig = _figure(figsize=(12, 4.2))
    axes = fig.subplots(1, len(report.sweeps), sharey=True)
    titles = {"compute_delay": ("computation delay (ms)", 1e3),
              "encoder_resolution": ("encoder resolution (counts/rev)", 1.0),
              "encoder_bandwidth": ("encoder observer bandwidth (rad/s)", 1.0)}
    for ax, sweep in zip(axes, report.sweeps):
        xlabel, scale = titles.get(sweep.field, (sweep.field, 1.0))
        finite = [v for v in sweep.values if v is not None]
        exact = 4.0 * max(finite) if len(finite) < len(sweep.values) else None
        x = np.array([exact if v is None else v * scale for v in sweep.values], dtype=float)
        for c, e in sweep.position.items():
            ax.plot(x, e, marker="o", label=LABELS.get(c, c), **STYLES.get(c, {}))
        ax.axhline(BOUNDS[0], color="k", ls="--", lw=0.8)
        if sweep.field != "compute_delay":
            ax.set_xscale("log")
            ax.minorticks_off()
            ax.set_xticks(x, ["exact" if v is None else f"{v:g}" for v in sweep.values], fontsize=8)
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("steady-state position error (m)")
    axes[0].legend(fontsize=8)
    fig.suptitle("Software in the loop at 1 kHz, yaw wrapped to ±π: each panel varies one field, the others at "
                 "1 ms delay, 4096 counts/rev, 1000 rad/s (dashed: the 1 mm bound)", fontsize=9)
    _save(fig, out / f"firmware_sil.{fmt}", paths)
    return paths


def plot_tuning(result: Any) -> Any:
    """The convergence of a tuning (:class:`omnismc.TuneResult`): the best score against the
    candidates scored, with the untuned and tuned held-out scores."""
    fig = _figure(figsize=(7, 4))
    ax = fig.subplots()
    evals, best = zip(*result.history) if result.history else ((), ())
    ax.semilogy(evals, best, "o-", ms=3, label="best on the tuning plants")
    ax.axhline(result.baseline_test, color="k", ls="--", lw=1, label="untuned, held-out plants")
    ax.axhline(result.test, color="C3", ls=":", lw=1.5, label="tuned, held-out plants")
    ax.set_xlabel("candidates scored")
    ax.set_ylabel("objective")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(f"Tuning by {result.method}", fontsize=10)
    return fig


__all__ = ["plot_result", "plot_tuning", "write_figures", "write_robustness_figures", "FORMATS"]
