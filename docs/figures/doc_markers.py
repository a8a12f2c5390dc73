"""The pages' figure markers: find, fill and compare them.

A measured number on a page sits between HTML comments that Markdown leaves out of the page:

    <!-- figure: NAME -->4.25e-5 m<!-- /figure -->        one number (or a short phrase) in a sentence
    <!-- table: NAME -->                                  a whole table, blank lines around it
    | ... |
    <!-- /table -->
    <!-- stamp: SOURCE -->(measured on ..., commit ..., date)<!-- /stamp -->

NAME is a figure of ``doc_registry.FIGURES``; a stamp says where and when a source's timing or
size figures were measured (or that a slow source is rechecked only on request).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from itertools import zip_longest
from pathlib import Path
from typing import Callable, Dict, List

ROOT = Path(__file__).resolve().parents[2]
#: The pages whose figures are generated: docs/*.md (the README's are checked by test_readme.py).
PAGES = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").glob("*.md"))
MARK = re.compile(r"<!-- (figure|table|stamp): ([\w.-]+) -->(.*?)<!-- /\1 -->", re.S)
#: What a stamp holds: the machine, the commit and the date of the measurement.
STAMP = re.compile(r"measured on .+?, commit [0-9a-f]{7,}\+?, \d{4}-\d{2}-\d{2}")


@dataclass
class Mark:
    page: str
    kind: str  # "figure", "table" or "stamp"
    name: str
    printed: str  # the text between the markers, as the page shows it


def body(kind: str, text: str) -> str:
    """What goes between the markers: a table keeps a blank line on each side (Markdown needs
    them to see a table next to an HTML comment)."""
    return f"\n\n{text.strip()}\n\n" if kind == "table" else text


def printed(kind: str, between: str) -> str:
    return between.strip() if kind == "table" else between


def marks(page: str, text: str) -> List[Mark]:
    return [Mark(page, m.group(1), m.group(2), printed(m.group(1), m.group(3))) for m in MARK.finditer(text)]


def read_marks(pages: List[str] = PAGES) -> List[Mark]:
    out: List[Mark] = []
    for page in pages:
        out += marks(page, (ROOT / page).read_text(encoding="utf-8"))
    return out


def fill(text: str, fresh: Callable[[str, str], str | None]) -> str:
    """``text`` with every marker's content replaced by ``fresh(kind, name)`` (None: kept)."""

    def one(m: re.Match[str]) -> str:
        new = fresh(m.group(1), m.group(2))
        if new is None:
            return m.group(0)
        return f"<!-- {m.group(1)}: {m.group(2)} -->{body(m.group(1), new)}<!-- /{m.group(1)} -->"

    return MARK.sub(one, text)


def words(text: str) -> str:
    """A figure's text as Markdown reads it: a line break in a sentence is a space."""
    return " ".join(text.split()) if "|" not in text else "\n".join(line.strip() for line in text.strip().splitlines())


def disagreements(found: List[Mark], fresh: Dict[str, str]) -> List[str]:
    """One line per figure whose page shows other digits than a fresh run prints: page,
    figure, printed and fresh values (for a table, the rows that differ)."""
    out = []
    for m in found:
        if m.kind == "stamp" or m.name not in fresh:
            continue
        page, run = words(m.printed), words(fresh[m.name])
        if page == run:
            continue
        if m.kind == "table":
            rows = list(zip_longest(page.splitlines(), run.splitlines(), fillvalue="(none)"))
            shown = "; ".join(
                f"row {i}: the page prints {a!r}, a fresh run {b!r}" for i, (a, b) in enumerate(rows) if a != b
            )
            out.append(f"{m.page}: table {m.name}: {shown}")
        else:
            out.append(f"{m.page}: figure {m.name}: the page prints {page!r}, a fresh run {run!r}")
    return out
