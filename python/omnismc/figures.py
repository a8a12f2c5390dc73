"""Figures 5–10 of the paper from our runs (needs the ``plot`` extra: matplotlib)."""

from __future__ import annotations

from pathlib import Path
from typing import List

from ._api import SimResult
from .paper import PaperReport

LABELS = {"asmc_rbf": "ASMC-RBF", "smc": "SMC"}
AXES = ["x (m)", "y (m)", "φ (rad)"]


def _plt():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _three(plt, runs: List[tuple[str, SimResult]], key: str, title: str, ref: bool):  # type: ignore[no-untyped-def]
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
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


def write_figures(report: PaperReport, out: Path) -> List[Path]:
    """Writes fig5.png … fig10.png into ``out`` and returns their paths."""
    plt = _plt()
    out.mkdir(parents=True, exist_ok=True)
    nominal = [(c, report.results[f"{c}/nominal"]) for c in ("asmc_rbf", "smc") if f"{c}/nominal" in report.results]
    paths: List[Path] = []

    def save(fig, name: str) -> None:  # type: ignore[no-untyped-def]
        p = out / name
        fig.savefig(p, dpi=120)
        plt.close(fig)
        paths.append(p)

    save(_three(plt, nominal, "state", "Figure 5: control state performance", True), "fig5_states.png")
    save(_three(plt, nominal, "error", "Figure 6: error response", False), "fig6_errors.png")
    save(_three(plt, nominal, "sliding", "Figure 7: sliding surface", False), "fig7_sliding.png")

    for name, zoom in (("fig8_path.png", False), ("fig9_path_zoom.png", True)):
        fig, ax = plt.subplots(figsize=(6, 6))
        r0 = nominal[0][1]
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
        save(fig, name)

    noisy = report.results.get("asmc_rbf/noise")
    if noisy is not None:
        fig, ax = plt.subplots(figsize=(6, 6))
        ax.plot(noisy.reference[:, 0], noisy.reference[:, 1], "k--", lw=1.2, label="reference")
        ax.plot(noisy.state[:, 0], noisy.state[:, 1], lw=0.8, label="ASMC-RBF, noise power 0.001")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("Figure 10: tracking under measurement noise")
        fig.tight_layout()
        save(fig, "fig10_path_noise.png")
    return paths
