"""Scenario files run and swept: ``run``, ``sweep``."""

from __future__ import annotations

import argparse
from typing import Any, Dict

from ..errors import ParameterError
from .common import (
    Command,
    _csv_rows,
    _distinct_outputs,
    _note_tables,
    _notes,
    _out_file,
    _print_notes,
    _units_line,
    quiet,
)

AXES = ("x", "y", "φ")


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
    rows.append("  (x, y, φ: the axes; u: the wheels' input torque, N·m)")
    return "\n".join(rows)


def _run(args: argparse.Namespace) -> int:
    from .._api import simulate
    from ..files import KNOWN_TABLES, check_sweep, load_scenario

    if args.speed is not None and args.animate is None:
        raise ParameterError(
            "--speed is the animation's: give --animate FILE.gif too",
            field="speed",
            value=args.speed,
            expected="--speed with --animate",
        )
    speed = 1.0 if args.speed is None else args.speed
    if args.file is None and args.controller is None:
        from .._args import refuse

        raise refuse(
            "file",
            None,
            "a scenario file (TOML), or --controller NAME (one of omnismc.controller_names()) to run "
            "the paper's nominal scenario with that preset",
            shown="",
        )
    # Without a file, only the outputs are compared (with each other).
    _distinct_outputs(args.file or "", csv=args.csv, animate=args.animate)
    if args.animate is not None:
        from .._animation import _animation_suffix
        from .._args import positive as _positive
        from .._extras import require

        # Refused now, not after the run.
        _positive("speed", speed)
        _animation_suffix(args.animate, "animate")
        require("plot", "matplotlib", "--animate")
    if args.file is None:
        from .._api import paper_scenario

        scenario = paper_scenario(scenario="nominal")
    else:
        scenario, present = load_scenario(args.file, tables=tuple(KNOWN_TABLES))
        check_sweep(present.get("sweep"))  # a typo in the file is refused whichever command reads it
        _note_tables(args.file, present, "run")
    if args.controller is not None:
        # A preset name: the scenario's controller replaced by it, refused naming `controller`.
        scenario = scenario.replace(controller=args.controller)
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


def _sweep(args: argparse.Namespace) -> int:
    from ..files import load_scenario

    _distinct_outputs(args.file, csv=args.csv)
    scenario, present = load_scenario(args.file, tables=("sweep", "tune"))
    _note_tables(args.file, {k: v for k, v in present.items() if k != "sweep"}, "sweep")
    with _out_file(args.csv, "csv") as csv:
        return _sweep_to(args, scenario, present.get("sweep"), csv)


def _sweep_to(args: argparse.Namespace, scenario: Any, sweep: Any, csv: Any) -> int:
    import numpy as np

    from .._args import whole as _whole
    from .._sampling import SEED_END
    from ..files import check_sweep
    from ..montecarlo import monte_carlo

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


#: Each subcommand's examples, shown under its --help.
EPILOGS = {
    "run": """examples:
  omnismc run examples/scenarios/paper_nominal.toml
  omnismc run examples/scenarios/smc_line_short.toml --csv trace.csv
  omnismc run examples/scenarios/paper_noise.toml --animate robot.gif --speed 0.5
  omnismc run --controller super_twisting      the paper's nominal circle, a family preset

the CSV reads back with pandas.read_csv("trace.csv", comment="#", index_col="t"): the
same names and values as SimResult.to_pandas(), its first line the units.""",
    "sweep": """examples:
  omnismc sweep examples/scenarios/robustness_sweep.toml
  omnismc sweep examples/scenarios/robustness_sweep.toml --n 1000 --csv runs.csv

the CSV reads back with pandas.read_csv("runs.csv", comment="#", index_col="run"): the
columns of MonteCarloResult.to_pandas(), its first line the units.""",
}


def add(command: Command) -> None:
    """The subcommands run and sweep, made with ``command`` (see `omnismc._cli`)."""
    run = command("run", "simulate a scenario file (TOML) and report its metrics")
    run.add_argument(
        "file",
        nargs="?",
        help="the scenario file (TOML; its [sweep] and [tune] tables are ignored); "
        "without one, the paper's nominal scenario (give --controller)",
    )
    run.add_argument(
        "--controller",
        metavar="NAME",
        help="run with this controller preset instead of the file's (one of omnismc.controller_names(), "
        "e.g. super_twisting)",
    )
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
