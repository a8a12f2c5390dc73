"""Command line: ``omnismc paper|robustness|firmware|run|sweep|tune|export`` (also ``python -m omnismc``).

Every mistake (a bad argument, an unreadable or invalid file, an output that cannot be
written) is one ``error:`` line on stderr and exit code 2, found before any long work."""

from __future__ import annotations

import argparse
import sys
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional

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
        raise ParameterError(
            f"cannot write to the folder {path!r}: {e.strerror or e}",
            field="out",
            value=path,
            expected="a folder that can be written",
        ) from None
    return p


def _out_file(path: Optional[str], field: str) -> Any:
    """An output file checked now (not after the run), written whole or not at all; a no-op
    context without a path."""
    from contextlib import nullcontext

    from .files import OutputFile

    if path == "":
        raise ParameterError(
            f"invalid --{field} = '': expected a file path", field=field, value=path, expected="a file path"
        )
    return OutputFile(path, field) if path is not None else nullcontext()


def _distinct_outputs(file: str, **outputs: Optional[str]) -> None:
    """Refuses, before any work, an output that is the input ``file`` itself (it would be
    overwritten) or two outputs on one path (the first would be lost)."""
    import os

    def same(a: str, b: str) -> bool:
        try:
            return os.path.samefile(a, b)
        except OSError:  # one does not exist (yet)
            return os.path.realpath(a) == os.path.realpath(b)

    given = [(name, path) for name, path in outputs.items() if path]
    for i, (name, path) in enumerate(given):
        if same(path, file):
            raise ParameterError(
                f"invalid --{name} = {path!r}: it is the scenario file itself, which it would overwrite",
                field=name,
                value=path,
                expected="a path other than the scenario file's",
            )
        for other, earlier in given[:i]:
            if same(path, earlier):
                raise ParameterError(
                    f"invalid --{name} = {path!r}: --{other} writes there too, and one would be lost",
                    field=name,
                    value=path,
                    expected=f"a path other than --{other}'s",
                )


def _note_tables(file: str, present: Any, command: str) -> None:
    """Says on stderr which known tables of ``file`` this command does not read."""
    from .files import KNOWN_TABLES

    for name in present or {}:
        print(
            f"note: {file}: the [{name}] table is ignored by omnismc {command} (it is read by {KNOWN_TABLES[name]})",
            file=sys.stderr,
        )


def _has_matplotlib() -> bool:
    from ._extras import MissingExtraError, require

    try:
        require("plot", "matplotlib", "figures")
    except MissingExtraError as e:
        print(f"\nfigures skipped: {e}")
        return False
    return True


def _t_end(args: argparse.Namespace) -> None:
    """The one check of ``--t-end`` (paper, robustness, firmware), in the option's name."""
    if not args.t_end > 2.0:
        raise ParameterError(
            f"invalid --t-end = {args.t_end:g}: expected more than the steady-state window's start (2 s)",
            field="t_end",
            value=args.t_end,
            expected="a number > 2",
        )


def _paper(args: argparse.Namespace) -> int:
    from .studies.paper import validate_paper, write_figures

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
    from .studies.robustness import robustness_study, switching_study, switching_table, write_robustness_figures

    out = _out_dir(args.out)
    _t_end(args)
    if args.n < 0:
        raise ParameterError(
            f"invalid --n = {args.n}: expected a whole number >= 0",
            field="n",
            value=args.n,
            expected="a whole number >= 0",
        )
    report = robustness_study(n=args.n, seed=args.seed, t_end=args.t_end, progress=not args.quiet)
    print(report.table())
    print("\nSwitching functions (nominal plant): chattering against tracking\n")
    print(switching_table(switching_study(t_end=args.t_end)))
    if _has_matplotlib():
        for p in write_robustness_figures(report, out, args.format):
            print(f"wrote {p}")
    return 0 if report.passed else 1


def _firmware(args: argparse.Namespace) -> int:
    from .studies.firmware import firmware_study, write_firmware_figure

    out = _out_dir(args.out)
    _t_end(args)
    report = firmware_study(t_end=args.t_end)
    print(report.table())
    if _has_matplotlib():
        for p in write_firmware_figure(report, out, args.format):
            print(f"wrote {p}")
    return 0 if report.passed else 1


AXES = ("x", "y", "φ")


@contextmanager
def _notes() -> Iterator[List[str]]:
    """Collects the ShortRunWarnings of a run as notes for its table (the others are shown as
    warnings are)."""
    from .errors import ShortRunWarning

    notes: List[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield notes
        finally:
            for w in caught:
                if issubclass(w.category, ShortRunWarning):
                    notes.append(str(w.message))
                else:
                    warnings.showwarning(w.message, w.category, w.filename, w.lineno)


def _print_notes(notes: List[str]) -> None:
    for n in notes:
        print(f"\nnote: {n}")


def _metrics_table(m: Any) -> str:
    """The metrics, one a line, each with its unit; per-axis ones labelled x, y and φ."""
    from dataclasses import fields

    rows = []
    for f in fields(m):
        v = getattr(m, f.name)
        unit = m.units.get(f.name, "")
        if isinstance(v, tuple):
            units = unit if isinstance(unit, tuple) else (unit,) * len(v)
            text = "   ".join(f"{a} {x:<10.4g} {u:<7}" for a, x, u in zip(AXES, v, units)).rstrip()
        else:
            text = f"{v:.6g} {unit}".rstrip()
        rows.append(f"  {f.name:<24} {text}")
    rows.append("  (x, y, φ: the axes; u: the wheels' drive input)")
    return "\n".join(rows)


def _run(args: argparse.Namespace) -> int:
    from ._api import simulate
    from .files import KNOWN_TABLES, check_sweep, load_scenario

    if args.speed is not None and args.animate is None:
        raise ParameterError(
            "--speed is the animation's: give --animate FILE.gif too",
            field="speed",
            value=args.speed,
            expected="--speed with --animate",
        )
    speed = 1.0 if args.speed is None else args.speed
    _distinct_outputs(args.file, csv=args.csv, animate=args.animate)
    if args.animate is not None:
        from ._animation import _animation_suffix
        from ._args import positive as _positive
        from ._extras import require

        # Refused now, not after the run.
        _positive("speed", speed)
        _animation_suffix(args.animate, "animate")
        require("plot", "matplotlib", "--animate")
    scenario, present = load_scenario(args.file, tables=tuple(KNOWN_TABLES))
    check_sweep(present.get("sweep"))  # a typo in the file is refused whichever command reads it
    _note_tables(args.file, present, "run")
    with _out_file(args.csv, "csv") as csv, _out_file(args.animate, "animate"):
        with _notes() as notes:
            result = simulate(scenario, progress=not args.quiet)
        print(f"{scenario!r}\n")
        print(_metrics_table(result.metrics))
        _print_notes(notes)
        if csv is not None:
            units = result.units
            cols = {"t": result.t, **{n: result[n] for n in result.columns}}
            comment = _units_line(cols, units)
            csv.write(lambda f: _csv_rows(f, cols, comment=comment))
            print(f"\ntrace written to {args.csv}: {len(cols)} columns, their units in the first line")
        if args.animate is not None:
            anim = result.animate(args.animate, speed=speed)
            import matplotlib.pyplot as plt

            plt.close(anim.drawing.ax.figure)
            print(f"\nanimation written to {args.animate}: {len(anim.frame_times)} frames, {speed:g} simulated s per s")
    return 0


def _units_line(cols: Dict[str, Any], units: Dict[str, str]) -> str:
    """The CSV's first line: ``# units: t [s], x [m], …`` (a name without a unit stands alone)."""
    return "# units: " + ", ".join(f"{n} [{units[n]}]" if units.get(n) else n for n in cols)


def _csv_rows(f: Any, cols: Dict[str, Any], whole: Any = (), comment: str = "") -> None:
    """Writes ``cols`` (name → array, one value a row) as CSV, after ``comment`` (a line
    starting with ``#``, e.g. the units, that ``pandas.read_csv(..., comment="#")`` skips):
    flags as ``True``/``False``, integer columns, and the real ones named in ``whole``, as
    integers (an empty field for NaN: no value), the others in the shortest text that reads back
    the same float64 (Python's ``repr``)."""
    import numpy as np

    if comment:
        f.write(comment.rstrip("\n") + "\n")
    f.write(",".join(cols) + "\n")
    formats = []
    for name, v in cols.items():
        if v.dtype == np.bool_:
            formats.append(["True" if x else "False" for x in v.tolist()])
        elif np.issubdtype(v.dtype, np.integer):
            formats.append([str(int(x)) for x in v.tolist()])
        elif name in whole:
            formats.append(["" if x != x else str(int(x)) for x in v.tolist()])
        else:
            formats.append([repr(float(x)) for x in v.tolist()])
    for row in zip(*formats):
        f.write(",".join(row) + "\n")


def _sweep(args: argparse.Namespace) -> int:
    from .files import load_scenario

    _distinct_outputs(args.file, csv=args.csv)
    scenario, present = load_scenario(args.file, tables=("sweep", "tune"))
    _note_tables(args.file, {k: v for k, v in present.items() if k != "sweep"}, "sweep")
    with _out_file(args.csv, "csv") as csv:
        return _sweep_to(args, scenario, present.get("sweep"), csv)


def _sweep_to(args: argparse.Namespace, scenario: Any, sweep: Any, csv: Any) -> int:
    import numpy as np

    from ._args import whole as _whole
    from ._sampling import SEED_END
    from .files import check_sweep
    from .montecarlo import monte_carlo

    sweep = check_sweep(sweep)
    n = args.n if args.n is not None else sweep.get("n", 100)
    seed = _whole("sweep.seed", sweep.get("seed", 0), 0, SEED_END)
    with _notes() as notes:
        mc = monte_carlo(
            scenario,
            n,
            perturb=sweep.get("perturb"),
            seed=seed,
            chunk_size=sweep.get("chunk_size", "auto"),
            progress=not args.quiet,
        )
    print(f"{scenario!r}: {n} runs, {int(mc.diverged.sum())} diverged\n")

    def percentile(x: Any, q: float) -> float:
        """numpy's (linear) percentile of the runs' values, inf where it lies on or past an inf
        (settling_time of a run that never settles) rather than numpy's NaN and warning."""
        import math

        x = np.sort(x)
        at = q / 100 * (len(x) - 1)
        lo = int(at)
        a, b = float(x[lo]), float(x[min(lo + 1, len(x) - 1)])
        return a if at == lo or a == b or math.isinf(a) else b if math.isinf(b) else a + (at - lo) * (b - a)

    print(f"  {'metric':<24} {'median':>11} {'p95':>11} {'max':>11}")
    for k in ("steady_state_error", "settling_time", "control_energy", "chattering", "max_control"):
        v = mc.metrics[k]
        if np.isnan(v).all():
            print(f"  {k:<24} {'—':>11} {'—':>11} {'—':>11}   (no samples in its window)")
            continue
        v = v[~np.isnan(v)]
        print(f"  {k:<24} {percentile(v, 50):>11.4g} {percentile(v, 95):>11.4g} {np.max(v):>11.4g}")
    _print_notes(notes)
    if csv is not None:
        # The columns of mc.to_pandas(), its index "run" first.
        cols: Dict[str, Any] = {"run": np.arange(n, dtype=np.int64), **mc.to_dict()}
        units = mc.units
        comment = _units_line(cols, units)
        # "samples" is a count: an integer, empty for a run that diverged (as its other metrics are NaN).
        csv.write(lambda f: _csv_rows(f, cols, whole=("samples",), comment=comment))
        print(f"\none row per run written to {args.csv}, their units in the first line")
    return 0


TUNE_KEYS = (
    "space",
    "perturb",
    "n_plants",
    "objective",
    "seed",
    "max_evaluations",
    "time_limit",
    "method",
    "penalties",
)


def _tune(args: argparse.Namespace) -> int:
    from ._args import whole as _whole
    from ._sampling import SEED_END
    from .files import known_keys, load_scenario
    from .tuning import tune

    _distinct_outputs(args.file, out=args.out)
    scenario, extra = load_scenario(args.file, tables=("sweep", "tune"))
    _note_tables(args.file, {k: v for k, v in extra.items() if k != "tune"}, "tune")
    table = extra.get("tune") or {}
    if not isinstance(table, dict):
        raise ParameterError("invalid tune: expected a table", field="tune", value=table, expected="a table")
    table = dict(table)
    if not table:
        raise ParameterError(
            f"{args.file} has no [tune] table (space, perturb, n_plants, ...)",
            field="tune",
            expected="a [tune] table with at least a [tune.space] table",
        )
    known_keys("tune", table, TUNE_KEYS)
    if "seed" in table:
        table["seed"] = _whole("tune.seed", table["seed"], 0, SEED_END)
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

    _distinct_outputs(args.file, out=args.out)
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
    "run": """examples:
  omnismc run examples/scenarios/paper_nominal.toml
  omnismc run examples/scenarios/smc_line_short.toml --csv trace.csv
  omnismc run examples/scenarios/paper_noise.toml --animate robot.gif --speed 0.5

the CSV reads back with pandas.read_csv("trace.csv", comment="#", index_col="t"): the
same names and values as SimResult.to_pandas(), its first line the units.""",
    "sweep": """examples:
  omnismc sweep examples/scenarios/robustness_sweep.toml
  omnismc sweep examples/scenarios/robustness_sweep.toml --n 1000 --csv runs.csv

the CSV reads back with pandas.read_csv("runs.csv", comment="#", index_col="run"): the
columns of MonteCarloResult.to_pandas(), its first line the units.""",
    "tune": """examples:
  omnismc tune examples/scenarios/tune_asmc_rbf.toml
  omnismc tune examples/scenarios/tune_asmc_rbf.toml --out tuned.toml --quiet
  omnismc run tuned.toml                 the tuned scenario, run""",
    "export": """examples:
  omnismc export c examples/scenarios/paper_nominal.toml --out settings.h
  omnismc export rust examples/scenarios/paper_nominal.toml --out settings.rs
  omnismc export c tuned.toml --no-reference  the firmware samples its own reference

C: initialisers for the C API's settings structs (include/omnismc.h); Rust: consts for a
no_std crate; every value its shortest round-trip decimal.""",
}


def _parser() -> argparse.ArgumentParser:
    """The command line: every option with its help, every subcommand with examples."""
    from . import __version__
    from ._figure import FORMATS

    parser = argparse.ArgumentParser(
        prog="omnismc",
        description="ASMC-RBF for an omnidirectional robot: the paper reproduced, scenario files run, swept and tuned",
        epilog="omnismc COMMAND --help shows a command's options and examples",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--version", action="version", version=f"omnismc {__version__}", help="show the version and exit"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", help="one of:")

    def command(name: str, text: str) -> argparse.ArgumentParser:
        return sub.add_parser(
            name,
            help=text,
            description=text,
            epilog=EPILOGS[name],
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )

    def figures(p: argparse.ArgumentParser, what: str) -> None:
        p.add_argument("--out", default="out", help=f"folder for the {what} (default: ./out)")
        p.add_argument("--format", choices=FORMATS, default="png", help="figure file format (default: png)")

    def quiet(p: argparse.ArgumentParser) -> None:
        p.add_argument("--quiet", action="store_true", help="no progress bar")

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
    run = command("run", "simulate a scenario file (TOML) and report its metrics")
    run.add_argument("file", help="the scenario file (TOML; its [sweep] and [tune] tables are ignored)")
    run.add_argument(
        "--csv",
        metavar="FILE",
        help="also write the trace as CSV: a units line, then a column per "
        "signal (t first) as SimResult.to_pandas() names them",
    )
    run.add_argument(
        "--animate",
        metavar="FILE",
        help="also write an animation of the robot: FILE.gif, or FILE.mp4 with ffmpeg (needs the plot extra)",
    )
    run.add_argument(
        "--speed", type=float, help="simulated seconds per second of animation (default: 1; with --animate)"
    )
    quiet(run)
    run.set_defaults(func=_run)
    sw = command("sweep", "Monte Carlo over a scenario file's [sweep] table")
    sw.add_argument(
        "file", help="the scenario file (TOML) with an optional [sweep] table: n, seed, chunk_size, perturb"
    )
    sw.add_argument("--n", type=int, help="runs (default: the file's sweep.n, else 100)")
    sw.add_argument(
        "--csv",
        metavar="FILE",
        help="also write one row per run: seed, factors, offsets, metrics, as MonteCarloResult.to_pandas() names them",
    )
    quiet(sw)
    sw.set_defaults(func=_sweep)
    tn = command("tune", "tune a scenario file's [tune] space over perturbed plants")
    tn.add_argument("file", help="the scenario file (TOML) with a [tune] table and its [tune.space]")
    tn.add_argument("--out", metavar="FILE", help="write the tuned scenario as TOML")
    quiet(tn)
    tn.set_defaults(func=_tune)
    ex = command("export", "a scenario file's controller as C initialisers or Rust consts for firmware")
    ex.add_argument(
        "language", choices=("c", "rust"), help="c: for the C API's settings structs; rust: for a no_std crate"
    )
    ex.add_argument("file", help="the scenario file (TOML; its [sweep] and [tune] tables are ignored)")
    ex.add_argument("--out", metavar="FILE", help="write it here (default: standard output)")
    ex.add_argument(
        "--no-reference", action="store_true", help="leave the reference out (the firmware samples its own)"
    )
    ex.set_defaults(func=_export)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    from ._extras import MissingExtraError

    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (OmnismcError, MissingExtraError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except MemoryError as e:
        print(f"error: out of memory: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`omnismc sweep ... | head`): quietly, as a Unix tool does; stdout
        # is pointed at devnull so that Python's flush at exit does not complain again.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
