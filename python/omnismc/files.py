"""Scenarios as TOML files: ``omnismc run FILE.toml``, ``omnismc sweep FILE.toml`` and
``omnismc tune FILE.toml``.

A file holds scenario fields at the top level, as ``Scenario.to_toml()`` writes them (any
subset: a missing field takes its default, the paper's nominal value), read and written by the
Rust core; a sweep's settings go in a ``[sweep]`` table (``n``, ``seed``, ``chunk_size`` and
``[sweep.perturb]``), a tuning's in a ``[tune]`` table (see [`omnismc.tune`][omnismc.tune]).
[`load_scenario`][omnismc.files.load_scenario] is the one reader of such files, for the command
line and for Python (``Scenario.from_toml`` reads scenario fields only, and points here when it
meets one of these tables).

Output files ([`OutputFile`][omnismc.files.OutputFile]) are written whole or not at all: into a
temporary file in the same folder, renamed over the target once complete.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path
from typing import IO, Any, Callable, Dict, Optional, Tuple, Union

from . import _args, _core
from ._core import Scenario
from .errors import ParameterError

#: The tables a scenario file may hold beside the scenario's fields, and who reads them.
KNOWN_TABLES: Dict[str, str] = {"sweep": "omnismc sweep", "tune": "omnismc tune"}

#: An error message's lines echoed from a file (by the TOML parser), and a key or value it quotes,
#: are cut to this length.
MAX_LINE = 200


def _echo_gutter(line: str) -> int:
    """Where the text of a line echoed from a file starts (after its ``N | `` gutter), else 0."""
    bar = line.find("| ", 0, 12)
    return bar + 2 if bar > 0 and line[:bar].strip().isdigit() and line[bar - 1] == " " else 0


def shorten_lines(text: str, limit: int = MAX_LINE) -> str:
    """``text`` with every line echoed from a file (``N | text``, as TOML parse errors show
    one) longer than ``limit`` characters cut to a window of about ``limit`` characters, marked
    by "…"; with a caret line under it, the same window of both, around the caret. The
    message's own lines (what is wrong, the valid keys, a hint) are never cut."""
    lines = text.split("\n")
    if all(len(line) <= limit for line in lines):
        return text
    out = list(lines)
    i = 0
    while i < len(lines):
        line = lines[i]
        gutter = _echo_gutter(line)
        if len(line) <= limit or not gutter:
            i += 1
            continue
        caret = lines[i + 1] if i + 1 < len(lines) else ""
        at = caret.find("^")
        width = max(limit - gutter, 1)
        if caret[:gutter].strip() == "|" and at >= gutter and not caret[at:].strip("^ "):
            # The echoed line and its caret: the same window of both, around the caret.
            start = max(gutter, min(at - width // 2, max(len(line), at + 1) - width))
            head = "…" if start > gutter else ""
            tail = "…" if start + width < len(line) else ""
            out[i] = line[:gutter] + head + line[start : start + width] + tail
            out[i + 1] = caret[:gutter] + (" " if head else "") + caret[start : start + width].rstrip()
            i += 2
            continue
        out[i] = f"{line[: gutter + width]}… ({len(line) - gutter - width} more characters)"
        i += 1
    return "\n".join(out)


def _cut(text: str, limit: int = MAX_LINE) -> str:
    return text if len(text) <= limit else f"{text[:limit]}… ({len(text) - limit} more characters)"


def _shortened(e: ParameterError) -> ParameterError:
    """``e`` with what its message quotes from the file cut: a long key or value (``invalid
    KEY = VALUE: expected ...``) and the lines the parser echoed; its own words never."""
    text = str(e)
    short = text
    name = e.field or "scenario"
    head, tail = f"invalid {name}", f": expected {e.expected}"
    if text.startswith(head) and text.endswith(tail) and len(head) + len(tail) <= len(text):
        body = text[len(head) : len(text) - len(tail)]
        if body.startswith(" = "):
            body = " = " + _cut(body[3:])
        short = f"invalid {_cut(name)}{body}{tail}"
    short = shorten_lines(short)
    if short != text:
        e.args = (short,)
    return e


def read_text(path: Union[str, Path]) -> str:
    """A scenario file's text.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    str
        Its text.

    Raises
    ------
    ParameterError
        Anything but a readable regular UTF-8 file (a folder, ``/dev/zero``, a FIFO), at once.
    """
    p = _args.path("path", path)
    expected = "a readable UTF-8 TOML file"
    try:
        info = os.stat(p)
    except OSError as e:
        raise _args.cannot("", p, "read scenario file", e, expected) from None
    if not stat.S_ISREG(info.st_mode):
        kind = (
            "a folder"
            if stat.S_ISDIR(info.st_mode)
            else "a FIFO"
            if stat.S_ISFIFO(info.st_mode)
            else "a device"
            if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode)
            else "not a regular file"
        )
        raise _args.cannot("", p, "read scenario file", f"it is {kind}, not a regular file", expected)
    try:
        return p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise _args.cannot("", p, "read scenario file", str(e), expected) from None


def load_scenario(path: Union[str, Path], tables: Optional[Tuple[str, ...]] = None) -> Tuple[Scenario, Any]:
    """Reads a scenario file: its scenario fields and its ``[sweep]`` and ``[tune]`` tables.

    A ``[sweep]`` or ``[tune]`` table is always taken out, so that any file written for
    ``omnismc sweep`` or ``omnismc tune`` also gives its scenario.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file.
    tables : tuple of str, optional
        Top-level tables to take out beside the scenario's fields.

    Returns
    -------
    scenario : Scenario
        The file's scenario.
    extra : dict or None
        Without ``tables``: its ``[sweep]`` table, checked (or None). With ``tables``: a dict of
        the named tables present.

    Raises
    ------
    ParameterError
        An unreadable or invalid file, naming the field (a TOML error names the file, line and
        column).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import omnismc
    >>> from omnismc.files import load_scenario, scenario_to_toml
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "sweep.toml"
    >>> _ = path.write_text(scenario_to_toml(omnismc.paper_scenario(t_end=2.0), {"n": 8}))
    >>> scenario, sweep = load_scenario(path)
    >>> scenario.t_end, sweep
    (2.0, {'n': 8})
    """
    text = read_text(path)
    if tables is not None and not (isinstance(tables, (tuple, list)) and all(isinstance(t, str) for t in tables)):
        raise _args.refuse("tables", tables, "a tuple of table names, e.g. ('sweep', 'mine')")
    names = list(dict.fromkeys([*KNOWN_TABLES, *(tables or ())]))
    try:
        scenario, extra = _core.read_toml(text, names)
    except ParameterError as e:
        if "TOML parse error" in str(e):
            e.args = (f"{path}: {e}",)  # which file the line and column are of
        raise _shortened(e) from None
    if tables is not None:
        return scenario, {k: v for k, v in extra.items() if k in tables}
    sweep = extra.get("sweep")
    return scenario, None if sweep is None else check_sweep(sweep)


#: The keys of a ``[sweep]`` table (the keywords of [`omnismc.monte_carlo`][omnismc.monte_carlo] it gives).
SWEEP_KEYS = ("n", "seed", "chunk_size", "perturb")


def check_sweep(sweep: Any) -> Dict[str, Any]:
    """A ``[sweep]`` table's keys checked; its values are checked by
    [`monte_carlo`][omnismc.monte_carlo].

    Parameters
    ----------
    sweep : dict or None
        The table.

    Returns
    -------
    dict
        A copy of it (empty for None).

    Raises
    ------
    ParameterError
        A table that is not a dict, or an unknown key (a typo such as ``nn = 3``, naming
        ``sweep.nn`` and the keys it takes).
    """
    if sweep is None:
        return {}
    if not isinstance(sweep, dict):
        raise _args.refuse("sweep", sweep, "a table", shown="")
    known_keys("sweep", sweep, SWEEP_KEYS)
    return dict(sweep)


def known_keys(table: str, d: Dict[str, Any], keys: Tuple[str, ...]) -> None:
    """Refuses a file table's unknown keys (a typo).

    Parameters
    ----------
    table : str
        The table's name, e.g. ``"sweep"``.
    d : dict
        The table.
    keys : tuple of str
        The keys it takes.

    Raises
    ------
    ParameterError
        An unknown key, naming the first as ``table.key`` and the keys the table takes.
    """
    unknown = sorted(set(d) - set(keys))
    if unknown:
        raise ParameterError(
            f"unknown [{table}] key(s) {unknown}: expected {list(keys)}",
            field=f"{table}.{unknown[0]}",
            expected=f"one of {list(keys)}",
        )


def scenario_to_toml(scenario: Scenario, sweep: Optional[Dict[str, Any]] = None) -> str:
    """``scenario`` as TOML, with an optional ``[sweep]`` table.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    sweep : dict, optional
        The ``[sweep]`` table (the keywords of [`monte_carlo`][omnismc.monte_carlo] it gives).

    Returns
    -------
    str
        TOML text that [`load_scenario`][omnismc.files.load_scenario] reads back equal.
    """
    return _core.write_toml(scenario, {"sweep": sweep} if sweep else {})


class OutputFile:
    """A file to be written whole or not at all, checked when made (before any long work).

    A regular file (or a new one) is written into a temporary file in its folder, made now, and
    renamed over it by [`write`][omnismc.files.OutputFile.write] once complete: a failed write (a
    full disk) leaves the old file, or none. Anything else (``/dev/stdout``, a FIFO) is written
    directly. Call [`discard`][omnismc.files.OutputFile.discard] (or use it as a context manager)
    when the output is not wanted after all: the temporary file goes.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    field : str
        The argument a failure names (e.g. ``"out"``).

    Raises
    ------
    ParameterError
        A path that cannot be written (a folder, no permission), naming ``field``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from omnismc.files import OutputFile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "table.csv"
    >>> OutputFile(path, "out").write(lambda f: f.write("t,x"))
    >>> path.read_text()
    't,x'
    """

    def __init__(self, path: Union[str, Path], field: str) -> None:
        self._tmp: Optional[str] = None  # first: __del__ discards it even when a check below raises
        self.path = str(_args.path(field, path))
        self.field = field
        target = os.path.realpath(self.path)
        try:
            info: Optional[os.stat_result] = os.stat(target)
        except FileNotFoundError:
            info = None
        except OSError as e:
            raise self._error(e) from None
        if info is not None and stat.S_ISDIR(info.st_mode):
            raise self._error(IsADirectoryError(21, "Is a directory"))
        self._direct = info is not None and not stat.S_ISREG(info.st_mode)
        self._target = target
        if self._direct:
            if not os.access(target, os.W_OK):
                raise self._error(PermissionError(13, "Permission denied"))
            return
        if info is not None and not os.access(target, os.W_OK):
            raise self._error(PermissionError(13, "Permission denied"))
        folder = os.path.dirname(target) or "."
        try:
            fd, self._tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(target)}.", suffix=".partial")
            os.close(fd)
        except OSError as e:
            raise self._error(e) from None
        self._mode = stat.S_IMODE(info.st_mode) if info is not None else 0o666 & ~_umask()

    def _error(self, e: BaseException) -> ParameterError:
        reason = getattr(e, "strerror", None) or str(e) or type(e).__name__
        return ParameterError(
            f"cannot write the file {self.path!r}: {reason}",
            field=self.field,
            value=self.path,
            expected="a file that can be written",
        )

    def write(self, fill: Callable[[IO[str]], None]) -> None:
        """Writes the file with ``fill(text_file)``; on any failure nothing is left but the old file.

        Parameters
        ----------
        fill : callable
            ``fill(f)`` writes the text into the open text file ``f``.

        Raises
        ------
        ParameterError
            A write that fails (a full disk), or a second write, naming the file's ``field``.
        """
        if self._direct:
            try:
                with open(self._target, "w", encoding="utf-8", newline="") as f:
                    fill(f)
            except OSError as e:
                raise self._error(e) from None
            return
        if self._tmp is None:
            raise ParameterError(
                f"the file {self.path!r} was already written or discarded",
                field=self.field,
                value=self.path,
                expected="one write",
            )
        try:
            with open(self._tmp, "w", encoding="utf-8", newline="") as f:
                fill(f)
                f.flush()
                os.fsync(f.fileno())
            os.chmod(self._tmp, self._mode)
            os.replace(self._tmp, self._target)
            self._tmp = None
        except OSError as e:
            self.discard()
            raise self._error(e) from None
        except BaseException:
            self.discard()
            raise

    def discard(self) -> None:
        """Removes the temporary file, if any (the target is left as it was)."""
        if self._tmp is not None:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None

    def __enter__(self) -> OutputFile:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.discard()

    def __del__(self) -> None:
        self.discard()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


__all__ = [
    "load_scenario",
    "scenario_to_toml",
    "read_text",
    "OutputFile",
    "KNOWN_TABLES",
    "SWEEP_KEYS",
    "check_sweep",
    "known_keys",
]
