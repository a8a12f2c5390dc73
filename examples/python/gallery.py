"""The documentation's gallery: a few figures and the animation, drawn with the package's own
plotting functions from short runs (a few simulated seconds each, so that the docs build stays
fast). The docs build runs it (docs/hooks/gallery.py); by hand:

    pip install '.[plot]' && python examples/python/gallery.py OUT_DIR

writes the images into OUT_DIR and prints what each shows.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Tuple

import matplotlib

matplotlib.use("Agg")  # a script: no window (the package itself never switches the backend)

import matplotlib.pyplot as plt  # noqa: E402

import omnismc  # noqa: E402
from omnismc import plotting  # noqa: E402

#: (file name, title, caption) of every image, in the gallery's order.
Item = Tuple[str, str, str]


def _save(fig: object, path: Path) -> None:
    fig.savefig(path, dpi=90, bbox_inches="tight")  # type: ignore[attr-defined]
    plt.close(fig)  # type: ignore[arg-type]


def draw(out: Path) -> List[Item]:
    """Draws every gallery image into ``out``; returns what each shows."""
    out.mkdir(parents=True, exist_ok=True)
    items: List[Item] = []
    t_end = 3.0  # the paper runs 5 s; its steady state (from 2 s) is reached well before 3 s
    metrics = {"steady_state_from": 2.0}
    paper = {
        name: omnismc.simulate(omnismc.paper_scenario(name, t_end=t_end, metrics=metrics))
        for name in ("asmc_rbf", "smc")
    }

    _save(plotting.plot_path(paper), out / "fig8_path.png")
    e = paper["asmc_rbf"].metrics.steady_state_error
    items.append(
        (
            "fig8_path.png",
            "Figure 8: the paper's circle tracked",
            f"The paper's nominal scenario, {t_end:g} s: ASMC-RBF and SMC against the reference circle (31), "
            f"starting at rest on (0.3, 0). Steady-state error of ASMC-RBF: {e:.2e} m. "
            "`omnismc.plotting.plot_path`.",
        )
    )

    _save(plotting.plot_errors(paper), out / "errors.png")
    items.append(
        (
            "errors.png",
            "Figure 6: tracking errors",
            "|e_x|, |e_y| and |e_φ| of both controllers on log scales, as the largest error of each time bin: "
            "the 44 mm of the start-up fall to about 5e-5 m within 0.3 s. `omnismc.plotting.plot_errors`.",
        )
    )

    _save(paper["asmc_rbf"].plot(), out / "overview.png")
    items.append(
        (
            "overview.png",
            "One run at a glance",
            "`SimResult.plot()` of the ASMC-RBF run: the path, the errors, the wheel inputs (their chattering "
            "drawn as a band around the mean) and the sliding variables.",
        )
    )

    true_plant = omnismc.RobotParams().scaled(mass=1.3, wheel_friction=2.0, body_inertia=1.2)
    mismatch = [
        omnismc.simulate(omnismc.paper_scenario(name, t_end=t_end, metrics=metrics, plant_params=true_plant))
        for name in ("asmc_rbf", "smc", "asmc_rbf_normalized")
    ]
    labels = ["ASMC-RBF (paper)", "SMC", "ASMC-RBF (normalised)"]
    title = "A plant the controllers do not know (mass × 1.3, friction × 2, inertia × 1.2)"
    _save(plotting.compare(mismatch, labels=labels, title=title), out / "compare.png")
    errs = ", ".join(f"{r.metrics.steady_state_error:.1e} m" for r in mismatch)
    items.append(
        (
            "compare.png",
            "Controllers compared on a mismatched plant",
            "True plant: mass × 1.3, wheel friction × 2, body inertia × 1.2; every controller keeps Table 1's "
            f"model. Steady-state errors (paper ASMC-RBF, SMC, normalised ASMC-RBF): {errs}. "
            "`omnismc.plotting.compare`.",
        )
    )

    off = omnismc.paper_scenario(
        "asmc_rbf_normalized", t_end=1.0, initial_state=[0.5, 0, 0.5, 0, 0, 0], metrics={"steady_state_from": 0.5}
    )
    short = omnismc.simulate(off)
    anim = short.animate(str(out / "robot.gif"), speed=0.5, fps=20, dpi=60)
    plt.close("all")
    del anim
    items.append(
        (
            "robot.gif",
            "The robot, animated",
            "The normalised ASMC-RBF, started 0.2 m and 0.5 rad off the reference's start, over its first second "
            "at half speed: the body, its heading, the three wheels with their inputs as arrows, the reference "
            "(dashed) and its point now (a cross), and the trail. `SimResult.animate(path, speed=0.5)`.",
        )
    )
    return items


def main(argv: List[str]) -> int:
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    for name, title, caption in draw(Path(argv[0])):
        print(f"{name}: {title}. {caption}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
