"""Command line: ``omnismc paper|robustness|firmware|run|sweep|tune|export`` (also ``python -m omnismc``).

Every mistake (a bad argument, an unreadable or invalid file, an output that cannot be
written) is one ``error:`` line on stderr and exit code 2, found before any long work."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Dict, List, Optional

from .errors import OmnismcError, ParameterError


def _out_dir(path: str) -> Path:
    """A folder figures can be written to, made now (not after the run)."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        probe = p / ".omnismc-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise ParameterError(f"cannot write to the folder {path!r}: {e.strerror or e}", field="out", value=path,
                             expected="a folder that can be written") from None
    return p


def _out_file(path: Optional[str], field: str) -> Any:
    """An output file checked now (not after the run), written whole or not at all; a no-op
    context without a path."""
    from contextlib import nullcontext

    from .files import OutputFile

    return OutputFile(path, field) if path else nullcontext()


def _note_tables(file: str, present: Any, command: str) -> None:
    """Says on stderr which known tables of ``file`` this command does not read."""
    from .files import KNOWN_TABLES

    for name in present or {}:
        print(f"note: {file}: the [{name}] table is ignored by omnismc {command} (it is read by "
              f"{KNOWN_TABLES[name]})", file=sys.stderr)


def _has_matplotlib() -> bool:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("\nfigures skipped: matplotlib is not installed (pip install 'omnismc[plot]')")
        return False
    return True


def _paper(args: argparse.Namespace) -> int:
    from .studies.paper import validate_paper

    out = _out_dir(args.out)
    report = validate_paper(t_end=args.t_end)
    print("Table 4 of the paper next to our runs (dt 1e-4 s, controller every step):\n")
    print(report.table())
    if _has_matplotlib():
        from .plotting import write_figures

        paths = write_figures(report, out, args.format)
        print(f"\nfigures 5–10 written to {out.resolve()}:")
        for p in paths:
            print(f"  {p.name}")
    return 0 if report.passed else 1


def _robustness(args: argparse.Namespace) -> int:
    from .studies.robustness import robustness_study, switching_study, switching_table

    out = _out_dir(args.out)
    if not args.t_end > 2.0:
        raise ParameterError(f"invalid --t-end = {args.t_end}: expected more than the steady-state window's start (2 s)",
                             field="t_end", value=args.t_end, expected="a number > 2")
    if args.n < 0:
        raise ParameterError(f"invalid --n = {args.n}: expected a whole number >= 0", field="n", value=args.n,
                             expected="a whole number >= 0")
    report = robustness_study(n=args.n, seed=args.seed, t_end=args.t_end, progress=not args.quiet)
    print(report.table())
    print("\nSwitching functions (nominal plant): chattering against tracking\n")
    print(switching_table(switching_study(t_end=args.t_end)))
    if _has_matplotlib():
        from .plotting import write_robustness_figures

        for p in write_robustness_figures(report, out, args.format):
            print(f"wrote {p}")
    return 0 if report.passed else 1


def _firmware(args: argparse.Namespace) -> int:
    from .studies.firmware import firmware_study

    out = _out_dir(args.out)
    if not args.t_end > 2.0:
        raise ParameterError(f"invalid --t-end = {args.t_end}: expected more than the steady-state window's start (2 s)",
                             field="t_end", value=args.t_end, expected="a number > 2")
    report = firmware_study(t_end=args.t_end)
    print(report.table())
    if _has_matplotlib():
        from .plotting import write_firmware_figure

        for p in write_firmware_figure(report, out, args.format):
            print(f"wrote {p}")
    return 0 if report.passed else 1


def _metrics_table(m: Any) -> str:
    from dataclasses import fields

    rows = []
    for f in fields(m):
        v = getattr(m, f.name)
        text = ", ".join(f"{x:.4g}" for x in v) if isinstance(v, tuple) else f"{v:.6g}"
        rows.append(f"  {f.name:<24} {text}")
    return "\n".join(rows)


def _run(args: argparse.Namespace) -> int:
    from ._api import simulate
    from .files import KNOWN_TABLES, load_scenario

    scenario, present = load_scenario(args.file, tables=tuple(KNOWN_TABLES))
    _note_tables(args.file, present, "run")
    with _out_file(args.csv, "csv") as csv:
        result = simulate(scenario, progress=not args.quiet)
        print(f"{scenario!r}\n")
        print(_metrics_table(result.metrics))
        if csv is not None:
            import numpy as np

            columns, units = result.columns, result.units
            names = ["t", *columns]
            table = np.column_stack([result.t, *columns.values()])
            header = ",".join(f"{n} ({units[n]})" for n in names)
            csv.write(lambda f: np.savetxt(f, table, delimiter=",", header=header, comments=""))
            print(f"\ntrace written to {args.csv}: {len(names)} signals, units in the header")
    return 0


def _csv_rows(f: Any, cols: Dict[str, Any], whole: Any = ()) -> None:
    """Writes ``cols`` (name → array, one value a row) as CSV: integer columns, and the real
    ones named in ``whole``, as integers (an empty field for NaN: no value), the others in the
    shortest text that reads back the same float64."""
    import numpy as np

    f.write(",".join(cols) + "\n")
    formats = []
    for name, v in cols.items():
        if np.issubdtype(v.dtype, np.integer) or v.dtype == np.bool_:
            formats.append([str(int(x)) for x in v.tolist()])
        elif name in whole:
            formats.append(["" if x != x else str(int(x)) for x in v.tolist()])
        else:
            formats.append([repr(float(x)) for x in v.tolist()])
    for row in zip(*formats):
        f.write(",".join(row) + "\n")


SWEEP_KEYS = ("n", "seed", "chunk_size", "perturb")


def _sweep(args: argparse.Namespace) -> int:
    from .files import load_scenario

    scenario, present = load_scenario(args.file, tables=("sweep", "tune"))
    _note_tables(args.file, {k: v for k, v in present.items() if k != "sweep"}, "sweep")
    with _out_file(args.csv, "csv") as csv:
        return _sweep_to(args, scenario, present.get("sweep"), csv)


def _sweep_to(args: argparse.Namespace, scenario: Any, sweep: Any, csv: Any) -> int:
    import numpy as np

    from .montecarlo import monte_carlo

    if sweep is not None and not isinstance(sweep, dict):
        raise ParameterError("invalid sweep: expected a table", field="sweep", value=sweep, expected="a table")
    sweep = dict(sweep or {})
    unknown = sorted(set(sweep) - set(SWEEP_KEYS))
    if unknown:
        raise ParameterError(f"unknown [sweep] key(s) {unknown}: expected {list(SWEEP_KEYS)}",
                             field=f"sweep.{unknown[0]}", expected=f"one of {list(SWEEP_KEYS)}")
    n = args.n if args.n is not None else sweep.get("n", 100)
    mc = monte_carlo(scenario, n, perturb=sweep.get("perturb"), seed=sweep.get("seed", 0),
                     chunk_size=sweep.get("chunk_size", "auto"), progress=not args.quiet)
    print(f"{scenario!r}: {n} runs, {int(mc.diverged.sum())} diverged\n")
    print(f"  {'metric':<24} {'median':>11} {'p95':>11} {'max':>11}")
    for k in ("steady_state_error", "settling_time", "control_energy", "chattering", "max_control"):
        v = mc.metrics[k]
        if np.isnan(v).all():
            print(f"  {k:<24} {'—':>11} {'—':>11} {'—':>11}   (no samples in its window)")
            continue
        print(f"  {k:<24} {np.nanmedian(v):>11.4g} {np.nanpercentile(v, 95):>11.4g} {np.nanmax(v):>11.4g}")
    if csv is not None:
        cols: Dict[str, Any] = {"run": np.arange(n, dtype=np.int64), "seed": mc.seeds.astype(np.uint64),
                                "diverged": mc.diverged.astype(np.int64)}
        cols.update({f"{k}_factor": v for k, v in mc.factors.items()})
        cols.update({f"offset_{a}": mc.disturbance[:, i] for i, a in enumerate(("x", "y", "phi"))})
        for k, v in mc.metrics.items():
            if v.ndim == 1:
                cols[k] = v
            else:
                cols.update({f"{k}_{a}": v[:, i] for i, a in enumerate(("x", "y", "phi"))})
        # "samples" is a count: an integer, empty for a run that diverged (as its other metrics are NaN).
        csv.write(lambda f: _csv_rows(f, cols, whole=("samples",)))
        print(f"\none row per run written to {args.csv}")
    return 0


TUNE_KEYS = ("space", "perturb", "n_plants", "objective", "seed", "max_evaluations", "time_limit", "method",
             "penalties")


def _tune(args: argparse.Namespace) -> int:
    from .files import load_scenario
    from .tuning import tune

    scenario, extra = load_scenario(args.file, tables=("sweep", "tune"))
    _note_tables(args.file, {k: v for k, v in extra.items() if k != "tune"}, "tune")
    table = extra.get("tune") or {}
    if not isinstance(table, dict):
        raise ParameterError("invalid tune: expected a table", field="tune", value=table, expected="a table")
    table = dict(table)
    if not table:
        raise ParameterError(f"{args.file} has no [tune] table (space, perturb, n_plants, ...)", field="tune",
                             expected="a [tune] table with at least a [tune.space] table")
    unknown = sorted(set(table) - set(TUNE_KEYS))
    if unknown:
        raise ParameterError(f"unknown [tune] key(s) {unknown}: expected {list(TUNE_KEYS)}",
                             field=f"tune.{unknown[0]}", expected=f"one of {list(TUNE_KEYS)}")
    with _out_file(args.out, "out") as out:
        result = tune(scenario, table.pop("space", None), progress=not args.quiet, **table)
        print(result.table())
        if out is not None:
            from .files import scenario_to_toml

            text = scenario_to_toml(result.best)
            out.write(lambda f: f.write(text))
            print(f"\ntuned scenario written to {args.out}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from .export import export_c, export_rust
    from .files import KNOWN_TABLES, load_scenario

    scenario, present = load_scenario(args.file, tables=tuple(KNOWN_TABLES))
    _note_tables(args.file, present, "export")
    write = export_c if args.language == "c" else export_rust
    with _out_file(args.out, "out") as out:
        text = write(scenario, source=args.file, reference=not args.no_reference)
        if out is None:
            sys.stdout.write(text)
        else:
            out.write(lambda f: f.write(text))
            print(f"{args.language} settings of {args.file} written to {args.out}")
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    from . import __version__
    from .plotting import FORMATS

    parser = argparse.ArgumentParser(prog="omnismc", description="ASMC-RBF for an omnidirectional robot")
    parser.add_argument("--version", action="version", version=f"omnismc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("paper", help="reproduce the paper: Table 4 and Figures 5-10")
    p.add_argument("--out", default="out", help="folder for the figures (default: ./out)")
    p.add_argument("--format", choices=FORMATS, default="png", help="figure file format (default png)")
    p.add_argument("--t-end", type=float, default=5.0, help="run length, s (default 5; more than 2)")
    p.set_defaults(func=_paper)
    r = sub.add_parser("robustness", help="model mismatch, Monte Carlo over parameter spread, switching")
    r.add_argument("--out", default="out", help="folder for the figures (default: ./out)")
    r.add_argument("--format", choices=FORMATS, default="png", help="figure file format (default png)")
    r.add_argument("--n", type=int, default=200, help="Monte Carlo plants (default 200)")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--t-end", type=float, default=5.0)
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_robustness)
    fw = sub.add_parser("firmware", help="software in the loop: delay, encoder resolution, observer bandwidth")
    fw.add_argument("--out", default="out", help="folder for the figure (default: ./out)")
    fw.add_argument("--format", choices=FORMATS, default="png", help="figure file format (default png)")
    fw.add_argument("--t-end", type=float, default=5.0, help="run length, s (default 5; more than 2)")
    fw.set_defaults(func=_firmware)
    run = sub.add_parser("run", help="simulate a scenario file (TOML) and report its metrics")
    run.add_argument("file")
    run.add_argument("--csv", help="also write the trace as CSV")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=_run)
    sw = sub.add_parser("sweep", help="Monte Carlo over a scenario file's [sweep] table")
    sw.add_argument("file")
    sw.add_argument("--n", type=int, help="runs (default: the file's sweep.n, else 100)")
    sw.add_argument("--csv", help="also write one row per run: seed, factors, offsets, metrics")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(func=_sweep)
    tn = sub.add_parser("tune", help="tune a scenario file's [tune] space over perturbed plants")
    tn.add_argument("file")
    tn.add_argument("--out", help="write the tuned scenario as TOML")
    tn.add_argument("--quiet", action="store_true", help="no progress bar")
    tn.set_defaults(func=_tune)
    ex = sub.add_parser("export", help="a scenario file's controller as C initialisers or Rust consts for firmware")
    ex.add_argument("language", choices=("c", "rust"), help="c: for the C API's settings structs; rust: for a "
                    "no_std crate")
    ex.add_argument("file")
    ex.add_argument("--out", help="write it here (default: standard output)")
    ex.add_argument("--no-reference", action="store_true", help="leave the reference out (the firmware samples its own)")
    ex.set_defaults(func=_export)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except OmnismcError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except MemoryError as e:
        print(f"error: out of memory: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
