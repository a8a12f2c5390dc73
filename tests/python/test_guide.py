"""Every Python block of docs/guide.md runs, in order, in one namespace."""

import re
from pathlib import Path

import pytest

GUIDE = Path(__file__).resolve().parents[2] / "docs" / "guide.md"


def test_the_guide_runs() -> None:
    pytest.importorskip("control")
    pytest.importorskip("gymnasium")
    blocks = re.findall(r"```python\n(.*?)```", GUIDE.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 8
    namespace: dict = {}
    for i, block in enumerate(blocks):
        try:
            exec(compile(block, f"{GUIDE.name} block {i + 1}", "exec"), namespace)
        except Exception as e:  # pragma: no cover - the message says which block
            raise AssertionError(f"docs/guide.md block {i + 1} failed: {e!r}\n{block}") from e
