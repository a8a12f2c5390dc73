"""Two builds of omnismc compared in one process, rounds interleaved: on a shared, noisy machine
a difference of a few percent between two commits shows here and drowns between processes.

Each build is a folder holding an ``omnismc`` package with its extension, e.g. made with
``pip install --no-deps --target /tmp/a .`` at one commit and ``--target /tmp/b`` at another.
Both are imported (the second after the first's modules are set aside; each extension is its own
shared library). Every round runs, in shuffled order and for each build: the runs one by one
(``simulate_metrics``), ``simulate_batch`` in each lane precision on one thread, and
``monte_carlo`` exact on two. Printed: per build, × one by one (medians of the rounds) and the
instruction set the calibration picked.

    python benches/two_builds.py /tmp/a /tmp/b --runs 256 --t-end 1 --rounds 25
"""

from __future__ import annotations

import argparse
import importlib
import json
import random
import statistics
import sys
import time
from types import ModuleType
from typing import Any, Dict, List, Tuple

import numpy as np

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3, "disturbance": 0.5}
VARIANTS = [("exact", 1), ("fast", 1), ("f32", 1), ("monte_carlo", 2)]


def load(folder: str) -> ModuleType:
    """The ``omnismc`` package in ``folder``, imported beside any other already loaded."""
    for name in [k for k in sys.modules if k == "omnismc" or k.startswith("omnismc.")]:
        del sys.modules[name]
    sys.path.insert(0, folder)
    try:
        return importlib.import_module("omnismc")
    finally:
        sys.path.remove(folder)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--runs", type=int, default=256)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--rounds", type=int, default=25)
    args = ap.parse_args()
    setup: Dict[str, Tuple[Any, Any, List[Any]]] = {}
    for label, folder in (("a", args.a), ("b", args.b)):
        om = load(folder)
        base = om.paper_scenario("asmc_rbf", t_end=args.t_end, metrics={"steady_state_from": args.t_end / 2})
        rng = np.random.default_rng(0)
        plants = [
            {k: base.plant_params[k] * rng.uniform(0.7, 1.3) for k in ("mass", "wheel_friction", "body_inertia")}
            for _ in range(args.runs)
        ]
        scenarios = [base.replace(plant_params=p, seed=j) for j, p in enumerate(plants)]
        om.simulate_batch(scenarios[:8], 1, trace=False)  # the calibration, outside the timing
        setup[label] = (om, base, scenarios)
    jobs = [(b, "single", 1) for b in setup] + [(b, p, th) for b in setup for p, th in VARIANTS]
    times: Dict[Tuple[str, str, int], List[float]] = {}
    order = random.Random(1)
    for _ in range(args.rounds):
        order.shuffle(jobs)
        for b, p, th in jobs:
            om, base, scenarios = setup[b]
            t0 = time.perf_counter()
            if p == "single":
                for s in scenarios:
                    om.simulate_metrics(s)
            elif p == "monte_carlo":
                om.monte_carlo(base, args.runs, perturb=PERTURB, threads=th, precision="exact", progress=False)
            else:
                om.simulate_batch(scenarios, th, trace=False, precision=p)
            times.setdefault((b, p, th), []).append(time.perf_counter() - t0)
    out: Dict[str, Any] = {}
    for b, (om, _, _) in setup.items():
        single = statistics.median(times[(b, "single", 1)])
        out[b] = {
            "single ms a run": round(single / args.runs * 1e3, 3),
            **{f"{p}/{th}": round(single / statistics.median(times[(b, p, th)]), 2) for p, th in VARIANTS},
            "isa": {p: om.lanes_info()[p]["isa"] for p in ("exact", "fast", "f32")},
        }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
