"""The numbers of a CSV log's data lines (see [`omnismc.logs.read_csv`][omnismc.logs.read_csv]), read in blocks of
whole lines into one array sized before the reading.

A block of plain numbers (digits, signs, ``.``, ``e``, the delimiter, spaces; each line with the
header's number of cells) is parsed at once: by pandas' C parser when pandas is installed and the
file is large enough for its import to pay, by numpy's otherwise. Any other block (comments,
blank lines, quotes, empty or missing cells, ``nan``, text, non-ASCII) is read line by line with
the `csv` module, each cell checked against the grammar of a number, so that an error names
the file's column, row and line. All three give the float Python's ``float()`` gives each cell."""

from __future__ import annotations

import csv
import importlib
import io
import math
import re
import sys
import warnings
from pathlib import Path
from typing import BinaryIO, List, Optional, Sequence, Tuple

import numpy as np

from ._log import _refuse

#: Bytes per block (whole lines are read; a longer line makes its block longer).
BLOCK = 1 << 22

#: A number as Python's float() reads it, without its '_' digit separators and non-ASCII digits.
NUMBER = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|nan|inf|infinity)\Z", re.IGNORECASE)

#: A line's end: ``\n``, ``\r\n`` or a lone ``\r``, as csv and universal newlines take them.
LINE_END = re.compile(r"\r\n|\r|\n")


def count_lines(f: BinaryIO) -> int:
    """The number of lines from ``f``'s position to its end (a last line without its end counts),
    read in blocks, ``f`` left at its end."""
    lines, last = 0, b"\n"
    while True:
        block = f.read(BLOCK)
        if not block:
            return lines + (last not in b"\r\n")
        lines += block.count(b"\n")
        if b"\r" in block:
            lines += block.count(b"\r") - block.count(b"\r\n")
        lines -= last == b"\r" and block[:1] == b"\n"  # a \r\n across two blocks
        last = block[-1:]


#: Files from this size (bytes) are read with pandas when it is installed (its import pays).
PANDAS_FROM = 8 << 20
#: Blocks from this many lines (fewer: numpy's parse costs less than pandas' call).
PANDAS_LINES = 1000


def _pandas_numbers(block: bytes, delimiter: str, n_cells: int, lines: int, size: int) -> Optional[np.ndarray]:
    """The block's numbers, (lines, n_cells), by pandas' C parser (the float nearest each
    text, as float() gives it: pandas 3.1 and later by default, earlier ones with
    float_precision="round_trip"; a missing cell NaN as in a careful read), or None when pandas
    is not installed, the file is small, or a line is not plain (a cell that is no number, a
    cell too many, a blank line)."""
    if "pandas" not in sys.modules and size < PANDAS_FROM:
        return None
    try:
        pandas = importlib.import_module("pandas")
    except ImportError:
        return None
    version = tuple(int(v) for v in re.findall(r"\d+", pandas.__version__)[:2])
    precision = {} if version >= (3, 1) else {"float_precision": "round_trip"}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            frame = pandas.read_csv(
                io.BytesIO(block),
                header=None,
                names=list(range(n_cells)),
                sep=delimiter,
                dtype=np.float64,
                na_filter=False,
                skip_blank_lines=False,
                engine="c",
                **precision,
            )
    except (ValueError, TypeError, pandas.errors.ParserError):
        return None
    values = frame.to_numpy(dtype=np.float64)
    return values if values.shape == (lines, n_cells) else None


class Cells:
    """Reads the cells ``picks`` (their indices in each line, ``names`` their columns) of the
    data lines of ``path`` (``size`` bytes) into `out`, one C-ordered array (lines, width)
    per group of ``widths`` consecutive picks, sized for ``lines`` (grown if there are more).
    `read` returns the number of rows read."""

    def __init__(
        self,
        path: Path,
        delimiter: str,
        n_cells: int,
        picks: Sequence[int],
        names: Sequence[str],
        lines: int,
        widths: Sequence[int],
        size: int = 0,
    ) -> None:
        self.path, self.delimiter, self.n_cells = path, delimiter, n_cells
        self.picks, self.names = list(picks), list(names)
        self.named: List[Tuple[int, str]] = list(zip(self.picks, self.names))
        bounds = np.cumsum([0, *widths])
        self.groups = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
        self.out = [np.empty((lines, w)) for w in widths]
        self.rows = 0
        self.line = 0
        code = delimiter.encode("utf-8")
        # Every byte a block of plain numbers may hold (a whitespace delimiter: not the other one).
        self.plain = b"0123456789+-.eE\n" + code + (b"" if delimiter in " \t" else b" \t")
        self.size = size
        self.code = code[0] if len(code) == 1 else -1

    def read(self, f: BinaryIO, head: bytes, first_line: int) -> int:
        """Reads from ``head`` (the rest of the header's line) then from ``f`` to its end."""
        self.line = first_line
        self._careful(head)
        rest = b""
        while True:
            block = f.read(BLOCK)
            if not block:
                break
            block = rest + block
            end = block.rfind(b"\n") + 1
            if end == 0:  # no line end yet: a long line, or lone \r ends read as one block
                rest = block
                continue
            rest = block[end:]
            self._block(block[:end])
        if rest:
            self._block(rest + b"\n")
        return self.rows

    def _block(self, block: bytes) -> None:
        """Whole lines, each ending with ``\\n``."""
        if b"\r" in block:
            block = block.replace(b"\r\n", b"\n")
        values = self._plain(block)
        if values is None:
            self._careful(block)
            return
        self._store(values[:, self.picks])
        self.line += values.shape[0]

    def _plain(self, block: bytes) -> Optional[np.ndarray]:
        """The block's numbers, (lines, n_cells), when it holds plain numbers only and every
        line has the header's number of cells; None otherwise (read it carefully)."""
        if self.code < 0 or block.translate(None, self.plain):
            return None  # a byte that is not part of a plain number (a lone \r among them)
        lines = block.count(b"\n")
        if lines >= PANDAS_LINES:
            values = _pandas_numbers(block, self.delimiter, self.n_cells, lines, self.size)
            if values is not None:
                return values
        a = np.frombuffer(block, np.uint8)
        ends = np.flatnonzero(a == 10)
        delimiters = np.flatnonzero(a == self.code)
        per_line = np.diff(np.searchsorted(delimiters, ends), prepend=0)
        if not (per_line == self.n_cells - 1).all():
            return None
        try:  # numpy skips the spaces around a number (and refuses one inside)
            values = np.fromstring(block.replace(b"\n", bytes([self.code])), dtype=np.float64, sep=self.delimiter)
        except ValueError:  # a cell that is no number (empty, "1-2", "e5"): read carefully
            return None
        if values.size != lines * self.n_cells:
            return None
        return values.reshape(lines, self.n_cells)

    def _careful(self, block: bytes) -> None:
        """Line by line: comments and blank lines skipped, a short line's missing cells NaN, a
        line with more cells than the header refused (unless the extra ones are empty: a trailing
        delimiter), each cell a number by `NUMBER` or empty (NaN)."""
        if not block:
            return
        try:
            text = block.decode("utf-8")
        except UnicodeDecodeError as e:
            line = self.line + len(LINE_END.findall(block[: e.start].decode("utf-8", "replace")))
            raise _refuse(
                "path",
                str(self.path),
                "a UTF-8 CSV file",
                f"{self.path}: line {line} is not UTF-8 text ({e.reason} at byte {e.start} of its block)",
            ) from None
        lines = LINE_END.split(text)
        if lines and lines[-1] == "":
            lines.pop()
        rows: List[List[float]] = []
        first = self.rows
        for k, text_line in enumerate(lines):
            number = self.line + k
            if text_line.lstrip().startswith("#"):
                continue
            cells = next(csv.reader([text_line], delimiter=self.delimiter), [])
            if not any(cell.strip() for cell in cells):
                continue
            if any(cell.strip() for cell in cells[self.n_cells :]):
                raise _refuse(
                    "path",
                    str(self.path),
                    f"{self.n_cells} cells a line, as the header has",
                    f"{self.path}: line {number} has {len(cells)} cells, the header {self.n_cells}: a cell too many "
                    "shifts the columns after it",
                )
            rows.append([self._number(cells, i, name, first + len(rows), number) for i, name in self.named])
        self.line += len(lines)
        if rows:
            self._store(np.array(rows, dtype=np.float64))

    def _number(self, cells: List[str], i: int, name: str, row: int, line: int) -> float:
        cell = cells[i].strip() if i < len(cells) else ""
        if not cell:
            return math.nan
        if NUMBER.match(cell):
            return float(cell)
        hint = " (without '_' digit separators)" if "_" in cell else ""
        raise _refuse(
            f"{name}[{row}]",
            cell,
            "a number",
            f"{self.path}: {name} at row {row} (line {line}) is {cell!r}: expected a number{hint}",
        )

    def _store(self, values: np.ndarray) -> None:
        """Rows of picked cells, (n, len(picks)), after those read; `out` grown when the
        lines counted before the reading were fewer (the file grew)."""
        n = values.shape[0]
        for k, (group, columns) in enumerate(zip(self.out, self.groups)):
            if self.rows + n > group.shape[0]:
                grown = np.empty((max(2 * group.shape[0], self.rows + n), group.shape[1]))
                grown[: self.rows] = group[: self.rows]
                self.out[k] = group = grown
            group[self.rows : self.rows + n] = values[:, columns]
        self.rows += n


__all__ = ["BLOCK", "NUMBER", "LINE_END", "count_lines", "Cells"]
