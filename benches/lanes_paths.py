"""The lanes on each instruction set this CPU runs: ns per lane-step (one run's step) and the
speed-up over the same runs one by one with ``simulate_metrics``, for each precision on 1 and 2
threads, with the path the calibration picks. Rounds are interleaved and shuffled, so that
machine noise hits every variant alike; each ratio is the median of the rounds' own ratios.

    python benches/lanes_paths.py [--runs 64] [--t-end 0.5] [--rounds 5] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import platform
import random
import statistics
import sys
import time
from typing import Dict, List, Tuple

import omnismc
from omnismc.montecarlo import _sample

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3, "disturbance": 0.5}


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def measure(runs: int, t_end: float, rounds: int) -> Tuple[Dict[Tuple[str, str, int], List[Tuple[float, float]]], int]:
    """(precision, isa, threads) → per round (ns per lane-step, × one by one)."""
    base = omnismc.paper_scenario("asmc_rbf", t_end=t_end, metrics={"steady_state_from": t_end / 2})
    build = _sample(base, runs, PERTURB, 0)[0]
    scenarios = [build(j) for j in range(runs)]
    steps = runs * (round(t_end / base.dt) + 1)
    available = omnismc.lanes_info()["available"]
    variants = [(p, isa, th) for p in ("exact", "fast", "f32") for isa in available for th in (1, 2)]
    out: Dict[Tuple[str, str, int], List[Tuple[float, float]]] = {v: [] for v in variants}
    rng = random.Random(1)
    for _ in range(rounds):
        t0 = time.perf_counter()
        for s in scenarios:
            omnismc.simulate_metrics(s)
        alone = time.perf_counter() - t0
        order = list(variants)
        rng.shuffle(order)
        for precision, isa, threads in order:
            t0 = time.perf_counter()
            omnismc.simulate_batch(scenarios, threads, trace=False, precision=precision, lanes_isa=isa)
            took = time.perf_counter() - t0
            out[(precision, isa, threads)].append((took * 1e9 / steps, alone / took))
    return out, steps


def main(argv: List[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=0.5)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args(argv)
    info = omnismc.lanes_info()
    figures, _ = measure(args.runs, args.t_end, args.rounds)
    print(
        f"{cpu_name()}; omnismc {omnismc.__version__}; {args.runs} paper runs of {args.t_end} s, {args.rounds} rounds"
    )
    print(
        "calibration picks: "
        + ", ".join(f"{p} {info[p]['isa']} ({info[p]['source']})" for p in ("exact", "fast", "f32"))
    )
    print("| precision | path | threads | ns per lane-step | × one by one (median, range) |")
    print("|---|---|---|---|---|")
    rows = []
    for (precision, isa, threads), v in figures.items():
        ns = statistics.median(x for x, _ in v)
        r = [x for _, x in v]
        picked = " (picked)" if info[precision]["isa"] == isa else ""
        print(
            f"| {precision} | {isa}{picked} | {threads} | {ns:.1f} | "
            f"{statistics.median(r):.2f} ({min(r):.2f}–{max(r):.2f}) |"
        )
        rows.append({"precision": precision, "isa": isa, "threads": threads, "ns": ns, "ratios": r})
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"cpu": cpu_name(), "info": info, "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
