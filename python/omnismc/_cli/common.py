"""What the subcommands share: output files and folders checked before the work, the
``--t-end`` check, the options every figure-writing command has, notes and CSV."""

from __future__ import annotations

import argparse
import sys
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Optional

from .. import _args

#: ``command(name, help)``: a new subcommand's parser (given to each group's ``add``).
Command = Callable[[str, str], argparse.ArgumentParser]


def _out_dir(path: str) -> Path:
    """A folder figures can be written to, made now (not after the run); not ``''`` (which
    `Path` reads as the working folder)."""
    if path == "":
        raise _args.refuse("out", path, "a folder path", option="--out")
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        probe = p / ".omnismc-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise _args.cannot("out", path, "write to the folder", e, "a folder that can be written") from None
    return p


def _out_file(path: Optional[str], field: str) -> Any:
    """An output file checked now (not after the run), written whole or not at all; a no-op
    context without a path."""
    from contextlib import nullcontext

    from ..files import OutputFile

    if path == "":
        raise _args.refuse(field, path, "a file path", option=f"--{field}")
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
            raise _args.refuse(
                name,
                path,
                "a path other than the scenario file's",
                option=f"--{name}",
                why="it is the scenario file itself, which it would overwrite",
            )
        for other, earlier in given[:i]:
            if same(path, earlier):
                raise _args.refuse(
                    name,
                    path,
                    f"a path other than --{other}'s",
                    option=f"--{name}",
                    why=f"--{other} writes there too, and one would be lost",
                )


def _note_tables(file: str, present: Any, command: str) -> None:
    """Says on stderr which known tables of ``file`` this command does not read."""
    from ..files import KNOWN_TABLES

    for name in present or {}:
        print(
            f"note: {file}: the [{name}] table is ignored by omnismc {command} (it is read by {KNOWN_TABLES[name]})",
            file=sys.stderr,
        )


def _has_matplotlib() -> bool:
    from .._extras import MissingExtraError, require

    try:
        require("plot", "matplotlib", "figures")
    except MissingExtraError as e:
        print(f"\nfigures skipped: {e}")
        return False
    return True


def _t_end(args: argparse.Namespace) -> None:
    """The one check of ``--t-end`` (paper, robustness, firmware), in the option's name."""
    if not args.t_end > 2.0:
        raise _args.refuse(
            "t_end",
            args.t_end,
            "more than the steady-state window's start (2 s)",
            option="--t-end",
            shown=f"{args.t_end:g}",
        )


def figures(p: argparse.ArgumentParser, what: str) -> None:
    """The options of a command that writes figures: ``--out`` (a folder) and ``--format``."""
    from .._figure import FORMATS

    p.add_argument("--out", default="out", help=f"folder for the {what} (default: ./out)")
    p.add_argument("--format", choices=FORMATS, default="png", help="figure file format (default: png)")


def quiet(p: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress bar."""
    p.add_argument("--quiet", action="store_true", help="no progress bar")


@contextmanager
def _notes() -> Iterator[List[str]]:
    """Collects the ShortRunWarnings of a run as notes for its table (the others are shown as
    warnings are)."""
    from ..errors import ShortRunWarning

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


def _units_line(cols: Dict[str, Any], units: Dict[str, str]) -> str:
    """The CSV's first line: ``# units: t [s], x [m], …`` (a name without a unit stands alone)."""
    return "# units: " + ", ".join(f"{n} [{units[n]}]" if units.get(n) else n for n in cols)


def _csv_rows(f: Any, cols: Dict[str, Any], whole: Any = (), comment: str = "") -> None:
    """Writes ``cols`` (name → array, one value a row) as CSV, after ``comment`` (a line
    starting with ``#``, e.g. the units, that ``pandas.read_csv(..., comment="#")`` skips):
    flags as ``True``/``False``, names as they are, integer columns, and the real ones named in ``whole``, as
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
        elif v.dtype.kind == "U":  # names (a controller's, a scenario's), written as they are
            formats.append([str(x) for x in v.tolist()])
        elif np.issubdtype(v.dtype, np.integer):
            formats.append([str(int(x)) for x in v.tolist()])
        elif name in whole:
            formats.append(["" if x != x else str(int(x)) for x in v.tolist()])
        else:
            formats.append([repr(float(x)) for x in v.tolist()])
    for row in zip(*formats):
        f.write(",".join(row) + "\n")
