"""A scenario file's controller for firmware: ``export``."""

from __future__ import annotations

import argparse
import sys

from .common import Command, _distinct_outputs, _note_tables, _out_file


def _export(args: argparse.Namespace) -> int:
    from ..export import export_c, export_rust
    from ..files import KNOWN_TABLES, load_scenario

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
    "export": """examples:
  omnismc export c examples/scenarios/paper_nominal.toml --out settings.h
  omnismc export rust examples/scenarios/paper_nominal.toml --out settings.rs
  omnismc export c tuned.toml --no-reference  the firmware samples its own reference
  omnismc export rust examples/scenarios/firmware_export_family.toml  a sliding-mode family composition

C: initialisers for the C API's settings structs (include/omnismc.h); Rust: consts for a
no_std crate; every value its shortest round-trip decimal.""",
}


def add(command: Command) -> None:
    """The subcommands export, made with ``command`` (see `omnismc._cli`)."""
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
