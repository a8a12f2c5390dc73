"""Every figure of the package (needs the ``plot`` extra: matplotlib): Figures 5–10 of the paper
and the robustness figures. Figures are built as ``matplotlib.figure.Figure`` objects, so the
user's backend is never changed."""

from __future__ import annotations

from pathlib import Path
from typing import Any, List

import numpy as np

from ._api import SimResult
from .studies.paper import PaperReport
from .studies.robustness import RobustnessReport

LABELS = {"asmc_rbf": "ASMC-RBF", "smc": "SMC"}
AXES = ["x (m)", "y (m)", "φ (rad)"]


def _figure(**kw: Any) -> Any:
    from matplotlib.figure import Figure

    return Figure(**kw)


def _three(runs: List[tuple], key: str, title: str, ref: bool) -> Any:
    fig = _figure(figsize=(8, 7))
    axes = fig.subplots(3, 1, sharex=True)
    for i, ax in enumerate(axes):
        if ref:
            r0 = runs[0][1]
            ax.plot(r0.t, r0.reference[:, i], "k--", lw=1.2, label="reference")
        for name, r in runs:
            data = getattr(r, key) if key != "state" else r.state[:, :3]
            ax.plot(r.t, data[:, i], lw=1.0, label=LABELS.get(name, name))
        ax.set_ylabel(AXES[i] if key in ("state", "error") else ["S_x (m/s)", "S_y (m/s)", "S_φ (rad/s)"][i])
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _save(fig: Any, path: Path, paths: List[Path]) -> None:
    fig.savefig(path, dpi=120)
    paths.append(path)


def write_figures(report: PaperReport, out: Path) -> List[Path]:
    """Writes fig5.png … fig10.png into ``out`` and returns their paths."""
    out.mkdir(parents=True, exist_ok=True)
    nominal = [(c, report.results[f"{c}/nominal"]) for c in ("asmc_rbf", "smc") if f"{c}/nominal" in report.results]
    paths: List[Path] = []
    _save(_three(nominal, "state", "Figure 5: control state performance", True), out / "fig5_states.png", paths)
    _save(_three(nominal, "error", "Figure 6: error response", False), out / "fig6_errors.png", paths)
    _save(_three(nominal, "sliding", "Figure 7: sliding surface", False), out / "fig7_sliding.png", paths)

    for name, zoom in (("fig8_path.png", False), ("fig9_path_zoom.png", True)):
        fig = _figure(figsize=(6, 6))
        ax = fig.subplots()
        r0: SimResult = nominal[0][1]
        ax.plot(r0.reference[:, 0], r0.reference[:, 1], "k--", lw=1.2, label="reference")
        for c, r in nominal:
            ax.plot(r.state[:, 0], r.state[:, 1], lw=1.0, label=LABELS[c])
        if zoom:
            ax.set_xlim(0.25, 0.32)
            ax.set_ylim(-0.02, 0.12)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("Figure 9: trajectory tracking, zoomed" if zoom else "Figure 8: trajectory tracking")
        fig.tight_layout()
        _save(fig, out / name, paths)

    noisy = report.results.get("asmc_rbf/noise")
    if noisy is not None:
        fig = _figure(figsize=(6, 6))
        ax = fig.subplots()
        ax.plot(noisy.reference[:, 0], noisy.reference[:, 1], "k--", lw=1.2, label="reference")
        ax.plot(noisy.state[:, 0], noisy.state[:, 1], lw=0.8, label="ASMC-RBF, noise power 0.001")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("Figure 10: tracking under measurement noise")
        fig.tight_layout()
        _save(fig, out / "fig10_path_noise.png", paths)
    return paths


def write_robustness_figures(report: RobustnessReport, out: Path) -> List[Path]:
    """Mismatch error traces and the Monte Carlo distributions, as PNG."""
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    fig = _figure(figsize=(8, 4))
    ax = fig.subplots()
    for (c, r), style in zip(report.mismatch.items(), ["-", "--", ":", "-."]):
        ax.semilogy(r.t, np.maximum(np.abs(r.error[:, :2]).max(axis=1), 1e-9), style, lw=1.0, label=c)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max(|e_x|, |e_y|) (m)")
    ax.set_title("Model mismatch: mass x1.3, friction x2, inertia x1.2")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out / "robustness_mismatch.png", paths)
    if report.monte_carlo:
        fig = _figure(figsize=(10, 4))
        axes = fig.subplots(1, 2)
        names = list(report.monte_carlo)
        errs = [np.log10(report.monte_carlo[c].metrics["steady_state_error"]) for c in names]
        energy = [report.monte_carlo[c].metrics["control_energy"] for c in names]
        axes[0].boxplot([e[np.isfinite(e)] for e in errs])
        axes[0].set_ylabel("log10 steady-state error (m)")
        axes[1].boxplot([u[np.isfinite(u)] for u in energy])
        axes[1].set_ylabel("control energy ∫uᵀu dt")
        for a in axes:
            a.set_xticks(range(1, len(names) + 1), names)
            a.tick_params(axis="x", labelsize=8)
            a.grid(alpha=0.3)
        fig.suptitle("Monte Carlo: ±30 % mass, wheel friction, body inertia")
        fig.tight_layout()
        _save(fig, out / "robustness_monte_carlo.png", paths)
    return paths


__all__ = ["write_figures", "write_robustness_figures"]
