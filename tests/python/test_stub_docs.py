"""The API reference reads the compiled module's documentation from its stub (griffe reads
``_core.pyi`` statically): every docstring there is the one ``help()`` shows."""

import ast
import inspect
from pathlib import Path

import omnismc._core as core

STUB = Path(core.__file__).resolve().parent / "_core.pyi"
if not STUB.exists():  # a non-editable install: the stub beside the sources
    STUB = Path(__file__).resolve().parents[2] / "python" / "omnismc" / "_core.pyi"


def test_the_stub_docstrings_are_the_runtime_ones() -> None:
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    checked = 0
    for node in tree.body:
        if not isinstance(node, ast.ClassDef) or not hasattr(core, node.name):
            continue
        runtime = getattr(core, node.name)
        doc = ast.get_docstring(node)
        if doc is not None:
            assert doc == inspect.cleandoc(runtime.__doc__ or ""), node.name
            checked += 1
        for f in node.body:
            if isinstance(f, ast.FunctionDef) and not f.name.startswith("_"):
                doc = ast.get_docstring(f)
                if doc is not None:
                    assert doc == inspect.cleandoc(getattr(runtime, f.name).__doc__ or ""), f"{node.name}.{f.name}"
                    checked += 1
    assert checked >= 20
