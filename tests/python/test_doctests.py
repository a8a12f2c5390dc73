"""Every ``>>>`` example of the package's docstrings runs and shows what it says: those of the
Python modules (each module's own objects, every module of the package walked) and those of the
compiled module's stub ``_core.pyi`` (read with ``ast``, run against the built extension).
Figures draw with matplotlib's Agg backend. Each example runs as a reader would paste it: with
no names but those it imports."""

from __future__ import annotations

import ast
import doctest
import importlib
import os
import pkgutil
import warnings
from pathlib import Path
from typing import List

import pytest

os.environ["MPLBACKEND"] = "Agg"  # before any example imports matplotlib.pyplot

import omnismc  # noqa: E402
import omnismc._core as core  # noqa: E402

STUB = Path(core.__file__).resolve().parent / "_core.pyi"
if not STUB.exists():  # a non-editable install: the stub beside the sources
    STUB = Path(__file__).resolve().parents[2] / "python" / "omnismc" / "_core.pyi"
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
MODULES = sorted(m.name for m in pkgutil.walk_packages(omnismc.__path__, "omnismc."))
# The examples counted when this floor was set; fewer means examples were lost (or none found).
MIN_EXAMPLES = 380


def module_tests(name: str) -> List[doctest.DocTest]:
    module = importlib.import_module(name)
    tests = doctest.DocTestFinder(exclude_empty=True).find(module, name, globs={})
    return [t for t in tests if t.examples]


def stub_tests() -> List[doctest.DocTest]:
    """The examples of the stub's docstrings (module, classes, their members, functions)."""
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    parser = doctest.DocTestParser()
    found: List[doctest.DocTest] = []

    def visit(node: ast.AST, prefix: str) -> None:
        doc = ast.get_docstring(node, clean=True) if hasattr(node, "body") else None
        if doc and ">>>" in doc:
            found.append(parser.get_doctest(doc, {}, prefix, str(STUB), getattr(node, "lineno", 0)))
        for child in getattr(node, "body", []):
            if isinstance(child, (ast.ClassDef, ast.FunctionDef)):
                visit(child, f"{prefix}.{child.name}")

    visit(tree, "omnismc._core")
    return found


def run(tests: List[doctest.DocTest]) -> int:
    """Runs the tests; fails naming every failing example. Returns the examples run."""
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    failures: List[str] = []
    for t in tests:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a short example run may warn (ShortRunWarning)
            result = runner.run(t, out=failures.append, clear_globs=True)
        assert result.attempted == len(t.examples), t.name
    assert not failures, "".join(failures)
    return sum(len(t.examples) for t in tests)


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_of_each_module_run(name: str) -> None:
    run(module_tests(name))


def test_the_examples_of_the_compiled_module_run() -> None:
    assert run(stub_tests()) >= 5


def test_the_examples_are_there() -> None:
    """The floor: examples are counted, so that losing them (or finding none) fails."""
    counted = sum(len(t.examples) for name in MODULES for t in module_tests(name))
    counted += sum(len(t.examples) for t in stub_tests())
    assert counted >= MIN_EXAMPLES, counted
