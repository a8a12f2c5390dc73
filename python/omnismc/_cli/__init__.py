"""The command line's subcommands, one module a group (``python -m omnismc``'s parser is built
from them, in `GROUPS`' order).

A group module holds its subcommands' handlers (``def _name(args) -> int``: the exit code), its
``EPILOGS`` (each subcommand's examples, shown under its ``--help``) and ``add(command)``, which
makes each subcommand with ``command(name, help)`` (an ``argparse`` subparser, its epilog from
``EPILOGS``), adds its options (each with a help text) and sets ``func`` to its handler. To add a
subcommand: a module here (or a function in a group it belongs to), imported here and
listed in `GROUPS`; ``tests/python/test_cli.py`` lists the subcommands. Every mistake is a
[`omnismc.ParameterError`][omnismc.errors.ParameterError] (checked with ``omnismc._args``) raised before any long work,
printed by ``main`` as one ``error:`` line (exit code 2). The helpers every group shares (output
files and folders checked first, the ``--t-end`` check, notes, CSV) are in `.common`."""

from __future__ import annotations

from types import ModuleType
from typing import Tuple

from . import compare, export, pil, scenarios, studies, tuning

#: The group modules, in the order their subcommands are listed.
GROUPS: Tuple[ModuleType, ...] = (studies, scenarios, tuning, compare, export, pil)
