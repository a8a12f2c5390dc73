"""The firmware's cost table for docs/firmware.md: flash, RAM (.data + .bss), stack (painted) and
instructions per update (mean, max) of the Rust PIL firmware for SMC, ASMC-RBF and the
normalised ASMC-RBF (the paper's nominal scenario with each preset), on Cortex-M4F and M0+, at
opt-level "s" (the firmware profile) and 3, each measured by a short ``omnismc.pil`` run; with
the highest control rate each allows at a typical clock (168 MHz M4F, 48 MHz M0+).

Instructions are QEMU's (``-icount``), a lower bound on cycles: flash wait states, pipeline
refills on branches, multi-cycle loads and (on the M4F) the FPU's divide and square root come on
top, so the rates are upper bounds.

Run: ``PYTHONPATH=python python benches/firmware_cost.py [--t-end 0.05] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
from typing import Any, Dict, List

import omnismc

CLOCKS = {"cortex-m4f": 168e6, "cortex-m0plus": 48e6}
CONTROLLERS = ("smc", "asmc_rbf", "asmc_rbf_normalized")
PROFILES = {"firmware": '"s"', "firmware-o3": "3"}


def measure(t_end: float) -> List[Dict[str, Any]]:
    rows = []
    for target in CLOCKS:
        for profile in PROFILES:
            for controller in CONTROLLERS:
                scenario = omnismc.paper_scenario(controller=controller)
                r = omnismc.pil(scenario, target=target, t_end=t_end, profile=profile)
                row = r.to_dict()
                row["profile"] = profile
                rows.append(row)
                print(f"{target} {profile} {controller}: {row['instructions_per_update']}", flush=True)
    return rows


def table(rows: List[Dict[str, Any]]) -> str:
    lines = [
        "| target | opt-level | controller | flash B | RAM B | stack B | instructions mean | max "
        "| highest rate (max) | sil_equal |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ins = r["instructions_per_update"]
        rate = CLOCKS[r["target"]] / ins["max"]
        lines.append(
            f"| {r['target']} | {PROFILES[r['profile']]} | {r['controller']} | {r['flash_bytes']} | {r['ram_bytes']} "
            f"| {r['stack_bytes']} | {ins['mean']:.0f} | {ins['max']:.0f} | {rate / 1e3:.1f} kHz "
            f"| {'yes' if r['sil_equal'] else 'NO'} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--t-end", type=float, default=0.05, help="PIL horizon per row, s (default 0.05)")
    ap.add_argument("--json", help="also write the rows as JSON here")
    args = ap.parse_args()
    rows = measure(args.t_end)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    print(table(rows))


if __name__ == "__main__":
    main()
