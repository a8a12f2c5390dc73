"""What the studies beyond the paper share: a list of checked claims, whether they all hold, and
how they are printed."""

from __future__ import annotations

from typing import List, Tuple


class ClaimsReport:
    """A study's report with ``claims`` (text, holds) and a ``table()``; ``str()`` is the table."""

    claims: List[Tuple[str, bool]]

    @property
    def passed(self) -> bool:
        """Every claim holds."""
        return all(ok for _, ok in self.claims)

    def claim_lines(self) -> List[str]:
        """The claims as the table's last lines."""
        return ["", "claims:"] + [f"  [{'ok' if ok else 'MISSED'}] {text}" for text, ok in self.claims]

    def table(self) -> str:
        raise NotImplementedError

    def __str__(self) -> str:
        return self.table()
