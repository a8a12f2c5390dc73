"""How far ``precision="f32"`` runs are from exact f64 ones: every controller preset × true
plants within ±30 % of Table 1 (seeded draws) × switching kinds, on short runs. Prints the table
docs/benchmarks.md ("f32 accuracy") shows:

    python benches/f32_accuracy.py [--draws N] [--t-end S] [--seed K] [--metric M]

Rows: preset × switching; columns: the f64 metric's smallest value over the plants, the largest
|Δ| (f32 − f64) in m and in f32 ulps of the position scale (the reference's largest |x|, |y|:
the resolution of an f32 position there), and the largest relative Δ.
tests/python/test_f32_accuracy.py asserts the bounds that hold on the same measurement
(``measure``).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Callable, Dict, List, Sequence, Tuple

import numpy as np

import omnismc

#: The switching kinds measured: the paper's sign, and boundary layers of two widths.
SWITCHINGS: Sequence[object] = ("sign", {"saturation": 0.02}, {"tanh": 0.02}, {"tanh": 0.005})
#: The true plant's parameters drawn, each a factor in [1 − SPREAD, 1 + SPREAD] of Table 1's.
DRAWN = ("mass", "wheel_friction", "body_inertia")
SPREAD = 0.3
#: The tracking metrics compared, all in m: the steady-state error and the steady-state RMS
#: error of x and of y.
METRICS: Dict[str, Callable[[omnismc.Metrics], float]] = {
    "steady_state_error": lambda m: m.steady_state_error,
    "steady_state_rmse_x": lambda m: m.steady_state_rmse[0],
    "steady_state_rmse_y": lambda m: m.steady_state_rmse[1],
}


def switching_name(s: object) -> str:
    """``"sign"``, ``"saturation 0.02"``, ``"tanh 0.005"``."""
    if isinstance(s, dict):
        ((kind, width),) = s.items()
        return f"{kind} {width:g}"
    return str(s)


@dataclass
class Row:
    """One preset × switching over its plants: each metric's f64 and f32 values (one per plant),
    and the position scale, m."""

    preset: str
    switching: str
    scale: float
    f64: Dict[str, np.ndarray]
    f32: Dict[str, np.ndarray]

    def gap(self, metric: str) -> np.ndarray:
        """|f32 − f64| of ``metric`` per plant, m."""
        return np.abs(self.f32[metric] - self.f64[metric])

    def ulps(self, metric: str) -> np.ndarray:
        """:meth:`gap` in f32 ulps of the position scale."""
        return self.gap(metric) / ulp32(self.scale)


def ulp32(x: float) -> float:
    """The spacing of f32 values at ``x``, m."""
    return float(np.spacing(np.float32(abs(x))))


def plants(base: omnismc.Scenario, draws: int, seed: int) -> List[omnismc.Scenario]:
    """``base`` itself (Table 1's plant: where a model-based controller tracks best, its error
    smallest) and ``draws - 1`` copies with their true plant's ``DRAWN`` parameters drawn."""
    table = base.to_dict()["plant_params"]
    rng = np.random.default_rng(seed)
    out = [base]
    for _ in range(draws - 1):
        f = rng.uniform(1 - SPREAD, 1 + SPREAD, len(DRAWN))
        out.append(base.replace(plant_params={k: table[k] * x for k, x in zip(DRAWN, f)}))
    return out


def switchings(preset: str) -> List[Tuple[object, Dict[str, object]]]:
    """The switching kinds measured for ``preset`` with the overrides that set them: each of
    :data:`SWITCHINGS` for SMC and ASMC-RBF (the scenario's ``surface``); a sliding-mode family
    preset's own (its reaching law's; ``"sign"`` for the power-rate and super-twisting laws, whose
    terms are ``|s|^α sign(s)``), the scenario's ``surface`` not being its."""
    controller = omnismc.paper_scenario(preset).to_dict()["controller"]
    if not isinstance(controller, dict) or "sliding_mode" not in controller:
        return [(s, {"surface": {"switching": s}}) for s in SWITCHINGS]
    ((_, law),) = controller["sliding_mode"]["reaching"].items()
    return [(law.get("switching", "sign"), {})]


def measure(draws: int = 8, t_end: float = 1.5, seed: int = 0) -> List[Row]:
    """Each preset × switching over ``draws`` plants, runs of ``t_end`` s (the steady-state
    window their second half), in f32 and in exact f64."""
    rows = []
    for k, preset in enumerate(omnismc.controller_names()):
        for switching, overrides in switchings(preset):
            base = omnismc.paper_scenario(
                preset,
                t_end=t_end,
                metrics={"steady_state_from": t_end / 2},
                **overrides,
            )
            (alone,) = omnismc.simulate_batch([base], threads=1)
            scale = float(np.abs(alone.reference[:, :2]).max())
            scs = plants(base, draws, seed * 1000 + k)
            runs = {p: omnismc.simulate_batch(scs, threads=1, trace=False, precision=p) for p in ("exact", "f32")}
            if any(r.precision != "f32" for r in runs["f32"]):
                raise AssertionError("an f32 batch ran a scenario in f64")
            values = {
                p: {m: np.array([of(r.metrics) for r in v]) for m, of in METRICS.items()} for p, v in runs.items()
            }
            rows.append(Row(preset, switching_name(switching), scale, values["exact"], values["f32"]))
    return rows


def table(rows: Sequence[Row], metric: str = "steady_state_error") -> str:
    """A Markdown table of ``metric``'s gaps."""
    head = (
        f"| preset | switching | f64 {metric}, m (smallest) | max \\|Δ\\|, m "
        "| max \\|Δ\\|, f32 ulps of the position | max relative Δ |"
    )
    lines = [
        head,
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        rel = r.gap(metric) / r.f64[metric]
        lines.append(
            f"| {r.preset} | {r.switching} | {r.f64[metric].min():.2e} | {r.gap(metric).max():.2e} "
            f"| {r.ulps(metric).max():.1f} | {100 * rel.max():.2g} % |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=32, help="plants per preset and switching")
    parser.add_argument("--t-end", type=float, default=3.0, help="run length, s")
    parser.add_argument("--seed", type=int, default=0, help="seed of the plant draws")
    parser.add_argument("--metric", default="steady_state_error", choices=list(METRICS))
    a = parser.parse_args()
    rows = measure(a.draws, a.t_end, a.seed)
    scale = rows[0].scale
    print(
        f"{a.draws} plants a row (Table 1's and {a.draws - 1} drawn: ±{SPREAD:.0%} {', '.join(DRAWN)}, "
        f"seed {a.seed}), {a.t_end:g} s runs, "
        f"steady state from {a.t_end / 2:g} s; position scale {scale:g} m, one f32 ulp there "
        f"{ulp32(scale):.3g} m\n"
    )
    print(table(rows, a.metric))


if __name__ == "__main__":
    main()
