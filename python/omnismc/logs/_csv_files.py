"""Logs read from CSV files ([`read_csv`][omnismc.logs.read_csv], see
[`omnismc.logs`][omnismc.logs]), their units converted
to SI; [`omnismc.logs.Log.to_csv`][omnismc.logs.Log.to_csv] writes what this reads."""

from __future__ import annotations

import csv
import os
import stat
from pathlib import Path
from typing import BinaryIO, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from .. import _args
from .._sampling import _memory_room
from ._csv_parse import BLOCK, LINE_END, Cells, count_lines
from ._log import CONVERSIONS, COUNTS, INPUTS, POSE, UNITS, UNITS_COMMENT, WHEELS, Log, _refuse, adopting

#: Bytes per value read: the arrays the lines are read into, which the log keeps, and a margin
#: as large for what the log computes from them (its checks' masks, the counts as int64).
BYTES_PER_VALUE = 16
#: Bytes the reading needs besides: a block's text, its numbers and the rows of a careful read.
READING_BYTES = 16 * BLOCK


def _split_unit(header: str) -> Tuple[str, Optional[str]]:
    """``"x (m)"`` or ``"x [m]"`` → ``("x", "m")``; ``"x"`` → ``("x", None)``."""
    h = header.strip()
    for opening, closing in ("()", "[]"):
        if h.endswith(closing) and opening in h:
            name, unit = h[:-1].rsplit(opening, 1)
            return name.strip(), unit.strip()
    return h, None


def _units_comment(line: str, delimiter: str) -> Dict[str, str]:
    """Column name → unit from a ``# units: t [s], x [m], …`` line (a name without a unit
    stands alone and is left out)."""
    text = line.strip()[len(UNITS_COMMENT) :]
    found = {}
    for item in text.split("," if delimiter == "," else delimiter):
        name, unit = _split_unit(item)
        if name and unit is not None:
            found[name] = unit
    return found


def _factor(role: str, unit: Optional[str], column: str) -> float:
    if unit is None:
        return 1.0
    si = UNITS[role]
    known = CONVERSIONS[si]
    if unit not in known:
        raise _refuse(
            f"units.{role}",
            unit,
            f"one of {sorted(k for k in known if k)}",
            f"invalid unit {unit!r} for column {column!r} ({role}): expected one of {sorted(k for k in known if k)}",
        )
    return known[unit]


def read_csv(
    path: Union[str, Path],
    columns: Optional[Mapping[str, str]] = None,
    units: Optional[Mapping[str, str]] = None,
    delimiter: str = ",",
    counts_per_rev: Optional[int] = None,
) -> Log:
    """A [`Log`][omnismc.logs.Log] from a CSV file (UTF-8, a byte order mark ignored) with a header
    line.

    Lines starting with ``#`` are comments; one before the header that starts ``# units:``
    (``# units: t [s], x [m], …``, as ``omnismc run --csv`` and
    [`Log.to_csv`][omnismc.logs.Log.to_csv] write it) gives the columns' units. A unit there, in
    the header itself (``x (m)`` or ``x [m]``), or given in ``units`` (this one first) is converted
    to SI. Wheel speeds and counts are read when their three columns are there. A cell is a number
    as Python writes one (``1``, ``-2.5e-3``, ``nan``), without ``_`` digit separators; an empty or
    missing cell is NaN, refused by the log with its row.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    columns : mapping of str to str, optional
        A role (``t, x, y, phi, u1, u2, u3``, optionally ``w1, w2, w3`` wheel speeds or
        ``c1, c2, c3`` encoder counts) to the file's column name; a role not given takes its own
        name, so a file written from ``SimResult.to_pandas()`` (``df.to_csv(path)``), by
        ``omnismc run --csv`` or by ``Log.to_csv`` reads as is.
    units : mapping of str to str, optional
        A role to its unit in the file (``ms``, ``mm``, ``deg``, ``rpm``, …).
    delimiter : str, default ","
        The cells' separator, one character.
    counts_per_rev : int, optional
        Encoder counts per wheel revolution (required when the file has counts).

    Returns
    -------
    Log
        The log, in SI units, its ``columns`` naming the file's.

    Raises
    ------
    ParameterError
        Before the numbers are read: arguments of another kind, a header naming a column twice, a
        file larger than the memory left to the process (the physical memory, or ``ulimit -v``);
        then errors name the file's column and row (the first data row is row 0) and line.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from omnismc.logs import read_csv
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "robot.csv"
    >>> _ = path.write_text("time (ms),x (mm),y,phi (deg),u1,u2,u3\\n0,0,0,0,1,1,1\\n10,5,0,90,1,1,1\\n")
    >>> log = read_csv(path, columns={"t": "time"})
    >>> log.t.tolist(), log.pose[1].round(4).tolist()
    ([0.0, 0.01], [0.005, 0.0, 1.5708])
    """
    p = _args.path("path", path)
    wanted = _args.name_map("columns", columns, list(UNITS), "a column name of the file (str)")
    given_units = _args.name_map("units", units, list(UNITS), "a unit (str)")
    for role, given in given_units.items():
        _factor(role, given, wanted.get(role, role))
    delimiter = _args.character("delimiter", delimiter, '\r\n"#0123456789.+-eE')
    if counts_per_rev is not None:
        _args.whole("counts_per_rev", counts_per_rev, 1)
    size = _regular_size(p)
    with open(p, "rb") as f:
        header, commented, head, first_line = _header(p, f, delimiter)
        names = {role: wanted.get(role, role) for role in UNITS}
        twice = [r for r in UNITS if list(names.values()).count(names[r]) > 1]
        if twice:
            raise _refuse(
                f"columns.{twice[0]}",
                names[twice[0]],
                "a column no other role reads",
                f"{p}: columns reads {' and '.join(twice)} from one column, {names[twice[0]]!r}: give each role "
                "its own column",
            )
        index = _columns(p, header, names, first_line - 1)
        for group, what in ((WHEELS, "wheel speeds"), (COUNTS, "encoder counts")):
            have = [names[r] for r in group if names[r] in index]
            if have and len(have) < len(group):
                missing = [names[r] for r in group if names[r] not in index]
                raise _refuse(
                    "columns",
                    have,
                    f"all of {[names[r] for r in group]} or none",
                    f"{p}: the file has {what} {have} but not {missing}: give all three columns (or rename them "
                    "with columns=) or none",
                )
        optional = [group for group in (WHEELS, COUNTS) if all(names[r] in index for r in group)]
        roles = ["t", *POSE, *INPUTS] + [r for g in optional for r in g]
        if COUNTS in optional and counts_per_rev is None:
            raise _refuse(
                "counts_per_rev",
                None,
                "a whole number >= 1",
                f"{p}: the file has encoder counts ({', '.join(names[r] for r in COUNTS)}): give "
                "counts_per_rev= (counts per wheel revolution)",
            )
        factors = []
        for role in roles:
            own = header[index[names[role]]][1]
            unit = given_units.get(role, own if own is not None else commented.get(names[role]))
            factors.append(_factor(role, unit, names[role]))
        start = f.tell()
        lines = count_lines(f) + len(LINE_END.findall(head.decode("utf-8", "replace")))
        _fits(p, size, lines, len(roles))
        f.seek(start)
        try:
            picks = [index[names[r]] for r in roles]
            widths = [1, len(POSE), len(INPUTS)] + [len(g) for g in optional]
            cells = Cells(p, delimiter, len(header), picks, [names[r] for r in roles], lines, widths, size)
            n = cells.read(f, head, first_line)
            groups = [g[:n] for g in cells.out]
            return _log(
                p, groups, [["t"], list(POSE), list(INPUTS), *map(list, optional)], factors, names, counts_per_rev
            )
        except MemoryError:
            raise _too_large(p, size, lines, len(roles), "ran out of memory reading it") from None


def _log(
    p: Path,
    groups: List[np.ndarray],
    roles: List[List[str]],
    factors: List[float],
    names: Dict[str, str],
    counts_per_rev: Optional[int],
) -> Log:
    """The log of the numbers read, a (rows, k) array for each group of ``roles`` (t, the pose,
    the inputs, then wheel speeds and counts when there), converted to SI in place by the
    ``factors`` of the roles in turn; the log keeps these arrays (no copy)."""
    scale = iter(factors)
    for group, members in zip(groups, roles):
        for j, _ in enumerate(members):
            factor = next(scale)
            if factor != 1.0:
                group[:, j] *= factor
    by_group = {members[0]: group for group, members in zip(groups, roles)}
    counts = by_group.get(COUNTS[0])
    with adopting():
        return Log(
            by_group["t"][:, 0],
            by_group[POSE[0]],
            by_group[INPUTS[0]],
            wheel_speeds=by_group.get(WHEELS[0]),
            encoder_counts=counts,
            counts_per_rev=counts_per_rev if counts is not None else None,
            columns=names,
            source=str(p),
        )


def _regular_size(p: Path) -> int:
    """The size of the regular file ``p``, bytes; anything else (missing, a folder, a FIFO, a
    device) refused at once."""
    expected = "a readable CSV file"
    try:
        info = os.stat(p)
    except OSError as e:
        raise _refuse("path", str(p), expected, f"cannot read log file {str(p)!r}: {e.strerror or e}") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise _refuse("path", str(p), expected, f"cannot read log file {str(p)!r}: it is {kind}")
    return int(info.st_size)


def _header(p: Path, f: BinaryIO, delimiter: str) -> Tuple[List[Tuple[str, Optional[str]]], Dict[str, str], bytes, int]:
    """The header's columns (name, unit) read from ``f``, the units of a ``# units:`` comment
    before it, the rest of its line of the file (lines after a lone ``\r``) and the number of
    the line after it; ``f`` left after the header's line."""
    commented: Dict[str, str] = {}
    number = 0
    while True:
        raw = f.readline()
        if not raw:
            raise _refuse("path", str(p), "a CSV file with a header line", f"{p}: the file is empty")
        if number == 0 and raw.startswith(b"\xef\xbb\xbf"):
            raw = raw[3:]
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise _refuse(
                "path", str(p), "a UTF-8 CSV file", f"{p}: line {number + 1} is not UTF-8 text ({e.reason})"
            ) from None
        lines = LINE_END.split(text)
        if lines[-1] == "":
            lines.pop()
        for k, line in enumerate(lines):
            number += 1
            if line.lstrip().startswith("#"):
                if line.strip().startswith(UNITS_COMMENT):
                    commented.update(_units_comment(line, delimiter))
                continue
            cells = next(csv.reader([line], delimiter=delimiter), [])
            if any(cell.strip() for cell in cells):
                rest = lines[k + 1 :]
                head = ("\n".join(rest) + "\n").encode("utf-8") if rest else b""
                return [_split_unit(h) for h in cells], commented, head, number + 1


def _columns(p: Path, header: List[Tuple[str, Optional[str]]], names: Dict[str, str], line: int) -> Dict[str, int]:
    """Each column name of the header → its cell; a name given twice, or a role's column not
    there, refused."""
    index: Dict[str, int] = {}
    for i, (name, _) in enumerate(header):
        if name in index and name:
            raise _refuse(
                name,
                name,
                "column names that differ",
                f"{p}: line {line}: the header names column {name!r} twice (cells {index[name]} and {i}): "
                "expected column names that differ (rename one)",
            )
        index[name] = i
    required = ["t", *POSE, *INPUTS]
    missing = [r for r in required if names[r] not in index]
    if missing:
        raise _refuse(
            f"columns.{missing[0]}",
            names[missing[0]],
            f"a column of the file: {[h for h, _ in header]}",
            f"{p}: no column {names[missing[0]]!r} (also missing: {[names[r] for r in missing[1:]]}); the file "
            f"has {[h for h, _ in header]}: name yours with columns={{'x': ..., ...}}",
        )
    return index


def _fits(p: Path, size: int, lines: int, roles: int) -> None:
    """Refuses a file whose numbers would not fit in the memory the process has left."""
    need = lines * roles * BYTES_PER_VALUE + READING_BYTES
    room = _memory_room()
    if need > room:
        raise _too_large(p, size, lines, roles, f"about {need / 1e9:.2f} GB, more than the {room / 1e9:.2f} GB free")


def _too_large(p: Path, size: int, lines: int, roles: int, why: str) -> Exception:
    return _refuse(
        "path",
        str(p),
        "a log that fits in the memory left to the process (physical memory, ulimit -v)",
        f"{p}: {size / 1e6:.1f} MB, {lines} lines of {roles} columns: reading it needs "
        f"{lines * roles * BYTES_PER_VALUE / 1e9:.2f} GB or more: {why} (physical memory, ulimit -v): "
        "read a part of it (split the file)",
    )
