"""Command line: ``omnismc paper|robustness|firmware|run|sweep|tune|compare|export`` (also ``python -m omnismc``).

Every mistake (a bad argument, an unreadable or invalid file, an output that cannot be
written) is one ``error:`` line on stderr and exit code 2, found before any long work. The
subcommands live in `omnismc._cli`, one module a group (its docstring says how to add one)."""

from __future__ import annotations

import argparse
import sys
from typing import Dict, List, Optional

from ._cli import GROUPS
from .errors import OmnismcError

#: Each subcommand's examples, shown under its --help (every group's, in order).
EPILOGS: Dict[str, str] = {name: text for group in GROUPS for name, text in group.EPILOGS.items()}


def _parser() -> argparse.ArgumentParser:
    """The command line: every option with its help, every subcommand with examples."""
    from . import __version__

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

    for group in GROUPS:
        group.add(command)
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
