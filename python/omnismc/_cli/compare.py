"""The benchmark of the sliding-mode family: ``compare``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, List, Optional

from .common import Command, _csv_rows, _has_matplotlib, _out_dir, _units_line, figures, quiet


def _names(text: Optional[str]) -> Optional[List[str]]:
    """``--controllers a,b``: the names, spaces around them dropped (None: every preset)."""
    if text is None:
        return None
    return [n.strip() for n in text.split(",")]


def write_comparison(result: Any, out: Path, fmt: str) -> List[Path]:
    """``compare.csv`` (a row per controller and scenario, units on its first line) and, with
    matplotlib, ``compare.FMT`` (``omnismc.plotting.plot_comparison``) in ``out``."""
    paths = [out / "compare.csv"]
    cols = result.to_dict()
    with open(paths[0], "w", encoding="utf-8", newline="") as f:
        _csv_rows(f, cols, comment=_units_line(cols, result.units))
    if _has_matplotlib():
        from .._compare_result import plot_comparison
        from .._figure import _new_figure

        fig = _new_figure((8.0, 0.9 + 0.38 * len(result.controllers)))
        plot_comparison(result, ax=fig.add_subplot())
        paths.append(out / f"compare.{fmt}")
        fig.savefig(paths[-1], dpi=120)
    return paths


def _compare(args: argparse.Namespace) -> int:
    from .._args import whole
    from .._sampling import SEED_END
    from ..benchmark import _controllers, compare, compare_budget

    names = _controllers(_names(args.controllers))  # refused before the folder is made
    whole("seed", args.seed, 0, SEED_END)
    out = _out_dir(args.out)
    budget = compare_budget("quick" if args.quick else "default")
    result = compare(names, seed=args.seed, progress=not args.quiet, **budget)
    print(result.table())
    for p in write_comparison(result, out, args.format):
        print(f"wrote {p}")
    return 0


#: Each subcommand's examples, shown under its --help.
EPILOGS = {
    "compare": """examples:
  omnismc compare                        every controller tuned and scored (minutes)
  omnismc compare --quick                a small budget, about a minute (CI)
  omnismc compare --controllers smc,super_twisting,asmc_rbf_normalized --out bench""",
}


def add(command: Command) -> None:
    """The subcommand compare, made with ``command`` (see ``omnismc._cli``)."""
    c = command("compare", "benchmark the controllers: each tuned alike, scored on held-out plants")
    figures(c, "table (CSV) and the figure")
    c.add_argument("--quick", action="store_true", help="the quick budget (omnismc.compare_budget('quick'))")
    c.add_argument("--controllers", metavar="A,B", help="controller presets, comma-separated (default: all)")
    c.add_argument("--seed", type=int, default=0, help="seed of the training plants (default: 0)")
    quiet(c)
    c.set_defaults(func=_compare)
