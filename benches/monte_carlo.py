"""Monte Carlo throughput: ``monte_carlo`` in lanes (each precision, 1 and 2 threads) and the
batch before lanes, against the same runs one by one with ``simulate_metrics``; the repeats are
interleaved, so that machine noise hits every variant alike, and each ratio is a median.

    python benches/monte_carlo.py [--runs 128] [--t-end 1] [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Dict, List, Tuple

import omnismc
from omnismc.montecarlo import _sample

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3, "disturbance": 0.5}
VARIANTS: Dict[str, Tuple[str, int]] = {
    "batch before lanes, 2 threads": ("one_by_one", 2),
    "lanes exact, 1 thread": ("exact", 1),
    "lanes exact, 2 threads": ("exact", 2),
    "lanes fast, 2 threads": ("fast", 2),
    "lanes f32, 2 threads": ("f32", 2),
}


def measure(runs: int = 128, t_end: float = 1.0, repeat: int = 5) -> Dict[str, List[float]]:
    """Each variant's speed-up over the same runs one by one, one value per interleaved repeat."""
    base = omnismc.paper_scenario("asmc_rbf", t_end=t_end, metrics={"steady_state_from": t_end / 2})
    build = _sample(base, runs, PERTURB, 0)[0]
    scenarios = [build(j) for j in range(runs)]
    ratios: Dict[str, List[float]] = {k: [] for k in VARIANTS}
    for _ in range(repeat):
        t0 = time.perf_counter()
        for s in scenarios:
            omnismc.simulate_metrics(s)
        one_by_one = time.perf_counter() - t0
        for name, (precision, threads) in VARIANTS.items():
            t0 = time.perf_counter()
            omnismc.monte_carlo(base, runs, perturb=PERTURB, threads=threads, precision=precision, progress=False)
            ratios[name].append(one_by_one / (time.perf_counter() - t0))
    return ratios


def main(argv: List[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=128)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    ratios = measure(args.runs, args.t_end, args.repeat)
    print(f"{args.runs} paper runs of {args.t_end} s, x the same runs one by one (median, range of {args.repeat}):")
    for name, v in ratios.items():
        print(f"  {name:<32} {statistics.median(v):5.2f}x  ({min(v):.2f}-{max(v):.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
