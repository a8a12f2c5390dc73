"""The README's Python example runs as written and prints what the README shows (its numbers
within 5 %: sign-switching control is not bit-stable across platforms)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def blocks(kind: str) -> list:
    return re.findall(rf"^```{kind}\n(.*?)^```", README.read_text(), flags=re.S | re.M)


def test_the_readmes_python_example_prints_what_it_shows() -> None:
    pytest.importorskip("matplotlib")
    (code,), (shown,) = blocks("python")[:1], blocks("text")[:1]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    got, want = out.stdout.strip().splitlines(), shown.strip().splitlines()
    assert len(got) == len(want), out.stdout
    for g, w in zip(got, want):
        assert NUMBER.sub("#", g) == NUMBER.sub("#", w), (g, w)
        for a, b in zip(NUMBER.findall(g), NUMBER.findall(w)):
            assert float(a) == pytest.approx(float(b), rel=0.05), (g, w)


def test_the_readme_gives_the_two_commands_and_stays_short() -> None:
    text = README.read_text()
    assert len(text.encode()) <= 12 * 1024
    assert text.count("<!-- test-command") == 1
    assert "python -m omnismc paper" in text
