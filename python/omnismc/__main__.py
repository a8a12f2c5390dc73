"""Command line: ``python -m omnismc paper [--out DIR]`` (also the ``omnismc`` script)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional

from .studies.paper import validate_paper


def _paper(args: argparse.Namespace) -> int:
    report = validate_paper(t_end=args.t_end)
    print("Table 4 of the paper next to our runs (dt 1e-4 s, controller every step):\n")
    print(report.table())
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("\nfigures skipped: matplotlib is not installed (pip install 'omnismc[plot]')")
    else:
        from .plotting import write_figures

        paths = write_figures(report, Path(args.out))
        print(f"\nfigures 5–10 written to {Path(args.out).resolve()}:")
        for p in paths:
            print(f"  {p.name}")
    return 0 if report.passed else 1


def _robustness(args: argparse.Namespace) -> int:
    from .studies.robustness import robustness_study, switching_study, switching_table

    report = robustness_study(n=args.n, seed=args.seed, t_end=args.t_end, progress=not args.quiet)
    print(report.table())
    print("\nSwitching functions (nominal plant): chattering against tracking\n")
    print(switching_table(switching_study(t_end=args.t_end)))
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("\nfigures skipped: matplotlib is not installed (pip install 'omnismc[plot]')")
    else:
        from .plotting import write_robustness_figures

        for p in write_robustness_figures(report, Path(args.out)):
            print(f"wrote {p}")
    return 0 if report.passed else 1


def _metrics_table(m) -> str:  # type: ignore[no-untyped-def]
    from dataclasses import fields

    rows = []
    for f in fields(m):
        v = getattr(m, f.name)
        text = ", ".join(f"{x:.4g}" for x in v) if isinstance(v, tuple) else f"{v:.6g}"
        rows.append(f"  {f.name:<24} {text}")
    return "\n".join(rows)


def _run(args: argparse.Namespace) -> int:
    from ._api import simulate
    from .errors import OmnismcError
    from .files import load_scenario

    try:
        scenario, _ = load_scenario(args.file)
        result = simulate(scenario)
    except OmnismcError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{scenario!r}\n")
    print(_metrics_table(result.metrics))
    if args.csv:
        import numpy as np

        table = np.column_stack([result.t, result.state, result.reference, result.error, result.control])
        header = "t,x,y,phi,xdot,ydot,phidot,x_d,y_d,phi_d,e_x,e_y,e_phi,u1,u2,u3"
        np.savetxt(args.csv, table, delimiter=",", header=header, comments="")
        print(f"\ntrace written to {args.csv}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    import numpy as np

    from .errors import OmnismcError
    from .files import load_scenario
    from .montecarlo import monte_carlo

    try:
        scenario, sweep = load_scenario(args.file)
        sweep = dict(sweep or {})
        n = int(args.n if args.n is not None else sweep.pop("n", 100))
        sweep.pop("n", None)
        mc = monte_carlo(scenario, n, perturb=sweep.pop("perturb", None), seed=int(sweep.pop("seed", 0)),
                         chunk_size=sweep.pop("chunk_size", "auto"), progress=not args.quiet)
    except OmnismcError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if sweep:
        print(f"note: unused [sweep] keys {sorted(sweep)}", file=sys.stderr)
    print(f"{scenario!r}: {n} runs, {int(mc.diverged.sum())} diverged\n")
    print(f"  {'metric':<24} {'median':>11} {'p95':>11} {'max':>11}")
    for k in ("steady_state_error", "settling_time", "control_energy", "chattering", "max_control"):
        v = mc.metrics[k]
        print(f"  {k:<24} {np.nanmedian(v):>11.4g} {np.nanpercentile(v, 95):>11.4g} {np.nanmax(v):>11.4g}")
    return 0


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
    run = sub.add_parser("run", help="simulate a scenario file (TOML) and report its metrics")
    run.add_argument("file")
    run.add_argument("--csv", help="also write the trace as CSV")
    run.set_defaults(func=_run)
    sw = sub.add_parser("sweep", help="Monte Carlo over a scenario file's [sweep] table")
    sw.add_argument("file")
    sw.add_argument("--n", type=int, help="runs (default: the file's sweep.n, else 100)")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(func=_sweep)
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
