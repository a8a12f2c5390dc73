"""Logs read from CSV files (:func:`read_csv`, see :mod:`omnismc.logs`), their units converted
to SI; :meth:`omnismc.logs.Log.to_csv` writes what this reads."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from ..errors import ParameterError
from ._log import CONVERSIONS, COUNTS, INPUTS, POSE, UNITS, UNITS_COMMENT, WHEELS, Log, _refuse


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
    """A :class:`Log` from a CSV file with a header line.

    ``columns`` maps a role (``t, x, y, phi, u1, u2, u3``, optionally ``w1, w2, w3`` wheel
    speeds or ``c1, c2, c3`` encoder counts) to the file's column name; a role not given takes
    its own name, so a file written from ``SimResult.to_pandas()`` (``df.to_csv(path)``), by
    ``omnismc run --csv`` or by :meth:`Log.to_csv` reads as is. Lines starting with ``#`` are
    comments; one before the header that starts ``# units:`` (``# units: t [s], x [m], …``, as
    those two write it) gives the columns' units. A unit there, in the header itself (``x (m)``
    or ``x [m]``), or given in ``units`` (role → unit: ``ms``, ``mm``, ``deg``, ``rpm``, …; this
    one first) is converted to SI. Wheel speeds and counts are read when their three columns
    are there. Errors name the file's column and row (the first data row is row 0) and line."""
    p = Path(path)
    from ..files import read_text

    try:
        text = read_text(p)
    except ParameterError as e:
        raise ParameterError(
            str(e).replace("scenario file", "log file"), field="path", value=str(p), expected="a readable CSV file"
        ) from None
    # Each non-empty, non-comment line with its line number (from 1); a units comment before the
    # header gives the columns' units.
    rows: List[List[str]] = []
    lines: List[int] = []
    commented: Dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if line.lstrip().startswith("#"):
            if not rows and line.strip().startswith(UNITS_COMMENT):
                commented.update(_units_comment(line, delimiter))
            continue
        row = next(csv.reader([line], delimiter=delimiter), [])
        if any(cell.strip() for cell in row):
            rows.append(row)
            lines.append(number)
    if not rows:
        raise _refuse("path", str(p), "a CSV file with a header line", f"{p}: the file is empty")
    header = [_split_unit(h) for h in rows[0]]
    header = [(name, unit if unit is not None else commented.get(name)) for name, unit in header]
    index = {name: i for i, (name, _) in enumerate(header)}
    wanted = dict(columns or {})
    for role in wanted:
        if role not in UNITS:
            raise _refuse(
                f"columns.{role}",
                wanted[role],
                f"one of {list(UNITS)}",
                f"unknown column role {role!r}: expected one of {list(UNITS)}",
            )
    for role in units or {}:
        if role not in UNITS:
            raise _refuse(
                f"units.{role}",
                (units or {})[role],
                f"one of {list(UNITS)}",
                f"unknown unit role {role!r}: expected one of {list(UNITS)}",
            )
    names = {role: wanted.get(role, role) for role in UNITS}
    required = ["t", *POSE, *INPUTS]
    missing = [names[r] for r in required if names[r] not in index]
    if missing:
        raise _refuse(
            f"columns.{[r for r in required if names[r] not in index][0]}",
            missing[0],
            f"a column of the file: {[h for h, _ in header]}",
            f"{p}: no column {missing[0]!r} (also missing: {missing[1:]}); the file has "
            f"{[h for h, _ in header]}: name yours with columns={{'x': ..., ...}}",
        )
    optional = [group for group in (WHEELS, COUNTS) if all(names[r] in index for r in group)]
    roles = required + [r for g in optional for r in g]
    data = np.empty((len(rows) - 1, len(roles)))
    for k, row in enumerate(rows[1:]):
        for j, role in enumerate(roles):
            i = index[names[role]]
            cell = row[i].strip() if i < len(row) else ""
            try:
                data[k, j] = float(cell) if cell else math.nan
            except ValueError:
                raise _refuse(
                    f"{names[role]}[{k}]",
                    cell,
                    "a number",
                    f"{p}: {names[role]} at row {k} (line {lines[k + 1]}) is {cell!r}: expected a number",
                ) from None
    for j, role in enumerate(roles):
        unit = (units or {}).get(role, header[index[names[role]]][1])
        data[:, j] *= _factor(role, unit, names[role])
    col = {r: data[:, j] for j, r in enumerate(roles)}
    counts = np.column_stack([col[r] for r in COUNTS]) if COUNTS in optional else None
    if counts is not None and counts_per_rev is None:
        raise _refuse(
            "counts_per_rev",
            None,
            "a whole number >= 1",
            f"{p}: the file has encoder counts ({', '.join(names[r] for r in COUNTS)}): give "
            "counts_per_rev= (counts per wheel revolution)",
        )
    return Log(
        col["t"],
        np.column_stack([col[r] for r in POSE]),
        np.column_stack([col[r] for r in INPUTS]),
        wheel_speeds=np.column_stack([col[r] for r in WHEELS]) if WHEELS in optional else None,
        encoder_counts=counts,
        counts_per_rev=counts_per_rev if counts is not None else None,
        columns=names,
        source=str(p),
    )
