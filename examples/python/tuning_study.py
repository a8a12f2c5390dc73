"""The README's tuning study: the paper's gains against gains tuned over a plant distribution,
for SMC and both ASMC-RBFs, on held-out plants.

    pip install '.[tune,plot]' && python examples/python/tuning_study.py [--out docs]

Each controller's Λ and η are tuned (differential evolution, 400 candidates) for the p95
steady-state error over 16 plants with mass, wheel friction and body inertia each × U(0.7, 1.3),
3 s runs; then the paper's and the tuned gains run on 64 other plants from the same distribution.
"""

import argparse
import time
from pathlib import Path

import numpy as np

import omnismc

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3}
SPACE = {"surface.lambda": (5.0, 100.0), "surface.eta": (5.0, 60.0)}
CONTROLLERS = ["smc", "asmc_rbf", "asmc_rbf_normalized"]


def tune_and_hold_out(
    controller: str, n_plants: int = 16, objective: str = "p95_steady_state_error", max_evaluations: int = 400
) -> tuple:
    """Λ and η of ``controller`` tuned for ``objective`` over ``n_plants`` plants (seed 0), then
    the paper's and the tuned gains on 64 held-out plants (seed 12345). Returns the two rows
    (controller, label, median, p95, max m, diverged, chattering /s and energy medians, tuning
    s, settings) and the tuning."""
    base = omnismc.paper_scenario(controller, t_end=3.0)
    t0 = time.perf_counter()
    r = omnismc.tune(
        base,
        SPACE,
        PERTURB,
        n_plants=n_plants,
        seed=0,
        max_evaluations=max_evaluations,
        objective=objective,
        progress=False,
    )
    seconds = time.perf_counter() - t0
    rows = []
    for label, sc in (("paper", base), ("tuned", r.best)):
        mc = omnismc.monte_carlo(sc, 64, perturb=PERTURB, seed=12345, progress=False)
        e = mc.metrics["steady_state_error"]
        rows.append(
            (
                controller,
                label,
                np.median(e),
                np.percentile(e, 95),
                np.max(e),
                int(mc.diverged.sum()),
                np.median(mc.metrics["chattering"]),
                np.median(mc.metrics["control_energy"]),
                seconds if label == "tuned" else None,
                r.settings if label == "tuned" else None,
            )
        )
    return rows[0], rows[1], r


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default="docs")
    args = parser.parse_args()
    rows, tunings = [], {}
    for c in CONTROLLERS:
        paper_row, tuned_row, tunings[c] = tune_and_hold_out(c)
        rows += [paper_row, tuned_row]
    print(
        f"{'controller':<21} {'gains':<6} {'median m':>9} {'p95 m':>9} {'max m':>9} {'div':>4} "
        f"{'chatter /s':>11} {'energy':>8} {'tuning s':>9}"
    )
    for c, label, med, p95, mx, div, ch, en, s, settings in rows:
        print(
            f"{c:<21} {label:<6} {med:>9.2e} {p95:>9.2e} {mx:>9.2e} {div:>4} {ch:>11.3g} {en:>8.3g} "
            f"{'' if s is None else f'{s:.0f}':>9}"
        )
        if settings:
            print("    " + ", ".join(f"{k} = {np.round(v, 2).tolist()}" for k, v in settings.items()))
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return
    fig = Figure(figsize=(10, 4), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    for c, r in tunings.items():
        ev, best = zip(*r.history)
        ax.semilogy(ev, best, label=c)
    ax.set_xlabel("candidates scored")
    ax.set_ylabel("p95 steady-state error, tuning plants (m)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    short = {"smc": "SMC", "asmc_rbf": "ASMC-RBF", "asmc_rbf_normalized": "normalised"}
    labels = [f"{short[c]}\n{label}" for c, label, *_ in rows]
    bx.bar(range(len(rows)), [r[3] for r in rows], color=["0.6", "C3"] * len(CONTROLLERS))
    bx.set_yscale("log")
    bx.set_xticks(range(len(rows)), labels, fontsize=7)
    bx.set_ylabel("p95 steady-state error, 64 held-out plants (m)")
    bx.grid(alpha=0.3, which="both", axis="y")
    fig.suptitle("Robust tuning of Λ and η over ±30 % plants")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "tuning.png", dpi=110)
    print(f"figure: {out / 'tuning.png'}")


if __name__ == "__main__":
    main()
