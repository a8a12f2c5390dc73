"""The studies of the paper: ``paper``, ``robustness``, ``firmware``."""

from __future__ import annotations

import argparse

from .. import _args
from .common import Command, _has_matplotlib, _out_dir, _t_end, figures, quiet


def _paper(args: argparse.Namespace) -> int:
    from ..studies.paper import validate_paper, write_figures

    out = _out_dir(args.out)
    _t_end(args)
    report = validate_paper(t_end=args.t_end)
    print("Table 4 of the paper next to our runs (dt 1e-4 s, controller every step):\n")
    print(report.table())
    if _has_matplotlib():
        paths = write_figures(report, out, args.format)
        print(f"\nfigures 5–10 written to {out.resolve()}:")
        for p in paths:
            print(f"  {p.name}")
    return 0 if report.passed else 1


def _robustness(args: argparse.Namespace) -> int:
    from ..studies.robustness import robustness_study, switching_study, switching_table, write_robustness_figures

    out = _out_dir(args.out)
    _t_end(args)
    if args.n < 0:
        raise _args.refuse("n", args.n, "a whole number >= 0", option="--n")
    report = robustness_study(n=args.n, seed=args.seed, t_end=args.t_end, progress=not args.quiet)
    print(report.table())
    print("\nSwitching functions (nominal plant): chattering against tracking\n")
    print(switching_table(switching_study(t_end=args.t_end)))
    if _has_matplotlib():
        for p in write_robustness_figures(report, out, args.format):
            print(f"wrote {p}")
    return 0 if report.passed else 1


def _firmware(args: argparse.Namespace) -> int:
    from ..studies.firmware import firmware_study, write_firmware_figure

    out = _out_dir(args.out)
    _t_end(args)
    report = firmware_study(t_end=args.t_end)
    print(report.table())
    if _has_matplotlib():
        for p in write_firmware_figure(report, out, args.format):
            print(f"wrote {p}")
    return 0 if report.passed else 1


#: Each subcommand's examples, shown under its --help.
EPILOGS = {
    "paper": """examples:
  omnismc paper                          Table 4 and Figures 5-10 as PNG in ./out
  omnismc paper --out figs --format svg  the figures as SVG in ./figs
  omnismc paper --t-end 10               longer runs (the steady state from 2 s)""",
    "robustness": """examples:
  omnismc robustness                     mismatch, 200 Monte Carlo plants, switching functions
  omnismc robustness --n 50 --quiet      a quicker sweep without a progress bar
  omnismc robustness --seed 1 --format pdf --out figs""",
    "firmware": """examples:
  omnismc firmware                       delay, encoder resolution and observer bandwidth swept
  omnismc firmware --format svg --out figs""",
}


def add(command: Command) -> None:
    """The subcommands paper, robustness and firmware, made with ``command`` (see `omnismc._cli`)."""
    p = command("paper", "reproduce the paper: Table 4 and Figures 5-10")
    figures(p, "figures")
    p.add_argument("--t-end", type=float, default=5.0, help="run length, s (default: 5; more than 2)")
    p.set_defaults(func=_paper)
    r = command("robustness", "model mismatch, Monte Carlo over parameter spread, switching functions")
    figures(r, "figures")
    r.add_argument("--n", type=int, default=200, help="Monte Carlo plants (default: 200)")
    r.add_argument("--seed", type=int, default=0, help="seed of the Monte Carlo draws (default: 0)")
    r.add_argument("--t-end", type=float, default=5.0, help="run length, s (default: 5; more than 2)")
    quiet(r)
    r.set_defaults(func=_robustness)
    fw = command("firmware", "software in the loop: delay, encoder resolution, observer bandwidth")
    figures(fw, "figure")
    fw.add_argument("--t-end", type=float, default=5.0, help="run length, s (default: 5; more than 2)")
    fw.set_defaults(func=_firmware)
