"""Command line: ``python -m omnismc paper [--out DIR]`` (also the ``omnismc`` script)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional

from .paper import validate_paper


def _paper(args: argparse.Namespace) -> int:
    report = validate_paper(t_end=args.t_end)
    print("Table 4 of the paper next to our runs (dt 1e-4 s, controller every step):\n")
    print(report.table())
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("\nfigures skipped: matplotlib is not installed (pip install 'omnismc[plot]')")
    else:
        from .figures import write_figures

        paths = write_figures(report, Path(args.out))
        print(f"\nfigures 5–10 written to {Path(args.out).resolve()}:")
        for p in paths:
            print(f"  {p.name}")
    return 0 if report.passed else 1


def _robustness(args: argparse.Namespace) -> int:
    from .robustness import robustness_study, switching_study, switching_table

    report = robustness_study(n=args.n, seed=args.seed, t_end=args.t_end, progress=not args.quiet)
    print(report.table())
    print("\nSwitching functions (nominal plant): chattering against tracking\n")
    print(switching_table(switching_study(t_end=args.t_end)))
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("\nfigures skipped: matplotlib is not installed (pip install 'omnismc[plot]')")
    else:
        from .robustness import write_robustness_figures

        for p in write_robustness_figures(report, Path(args.out)):
            print(f"wrote {p}")
    return 0 if report.passed else 1


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="omnismc", description="ASMC-RBF for an omnidirectional robot")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("paper", help="reproduce the paper: Table 4 and Figures 5-10")
    p.add_argument("--out", default="out", help="folder for the figures (default: ./out)")
    p.add_argument("--t-end", type=float, default=5.0, help="run length, s (default 5)")
    p.set_defaults(func=_paper)
    r = sub.add_parser("robustness", help="model mismatch, Monte Carlo over parameter spread, switching")
    r.add_argument("--out", default="out", help="folder for the figures (default: ./out)")
    r.add_argument("--n", type=int, default=200, help="Monte Carlo plants (default 200)")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--t-end", type=float, default=5.0)
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_robustness)
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
