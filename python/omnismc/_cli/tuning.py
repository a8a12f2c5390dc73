"""Tuning a scenario file: ``tune``."""

from __future__ import annotations

import argparse

from .. import _args
from ..errors import ParameterError
from .common import Command, _distinct_outputs, _note_tables, _out_file, quiet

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
    from .._args import whole as _whole
    from .._sampling import SEED_END
    from ..files import known_keys, load_scenario
    from ..tuning import tune

    _distinct_outputs(args.file, out=args.out)
    scenario, extra = load_scenario(args.file, tables=("sweep", "tune"))
    _note_tables(args.file, {k: v for k, v in extra.items() if k != "tune"}, "tune")
    table = extra.get("tune") or {}
    if not isinstance(table, dict):
        raise _args.refuse("tune", table, "a table", shown="")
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
            from ..files import scenario_to_toml

            text = scenario_to_toml(result.best)
            out.write(lambda f: f.write(text))
            print(f"\ntuned scenario written to {args.out}")
    return 0


#: Each subcommand's examples, shown under its --help.
EPILOGS = {
    "tune": """examples:
  omnismc tune examples/scenarios/tune_asmc_rbf.toml
  omnismc tune examples/scenarios/tune_asmc_rbf.toml --out tuned.toml --quiet
  omnismc run tuned.toml                 the tuned scenario, run""",
}


def add(command: Command) -> None:
    """The subcommands tune, made with ``command`` (see `omnismc._cli`)."""
    tn = command("tune", "tune a scenario file's [tune] space over perturbed plants")
    tn.add_argument("file", help="the scenario file (TOML) with a [tune] table and its [tune.space]")
    tn.add_argument("--out", metavar="FILE", help="write the tuned scenario as TOML")
    quiet(tn)
    tn.set_defaults(func=_tune)
