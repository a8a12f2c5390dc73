"""The API reference's sources: numpydoc docstrings (mkdocstrings renders them with
``docstring_style: numpy``), no Sphinx role left (a role shows as literal text there), no
skipped example, and a Parameters section for every public callable that takes parameters: the
``__all__`` of each public module and the compiled module's stub ``_core.pyi``."""

from __future__ import annotations

import ast
import importlib
import inspect
import re
from pathlib import Path
from typing import Any, Dict, Iterator, List, Tuple

import pytest

import omnismc
import omnismc._core as core

PACKAGE = Path(omnismc.__file__).resolve().parent
STUB = PACKAGE / "_core.pyi"
if not STUB.exists():  # a non-editable install: the stub beside the sources
    STUB = Path(__file__).resolve().parents[2] / "python" / "omnismc" / "_core.pyi"
SOURCES = sorted(PACKAGE.rglob("*.py")) + [STUB]
ROLE = re.compile(r":[a-z]+:`")
SKIP = re.compile(r"doctest:\s*\+SKIP")
SECTION = re.compile(r"^\s*Parameters\s*\n\s*-{3,}\s*$", re.M)
# A result class users do not build (a dataclass) documents its fields as Attributes.
FIELDS = re.compile(r"^\s*(Parameters|Attributes)\s*\n\s*-{3,}\s*$", re.M)
PUBLIC = [
    "omnismc",
    "omnismc.plotting",
    "omnismc.logs",
    "omnismc.files",
    "omnismc.errors",
    "omnismc.interop",
    "omnismc.export",
    "omnismc.identify",
    "omnismc.studies",
    "omnismc.montecarlo",
    "omnismc.tuning",
    "omnismc.envs",
    "omnismc.drawing",
]


def relative(path: Path) -> str:
    return path.relative_to(PACKAGE).as_posix()


@pytest.mark.parametrize("name", [relative(p) for p in SOURCES])
def test_no_sphinx_role_or_skipped_example(name: str) -> None:
    text = (PACKAGE / name).read_text(encoding="utf-8")
    roles = [f"{n}: {line.strip()}" for n, line in enumerate(text.splitlines(), 1) if ROLE.search(line)]
    skips = [f"{n}: {line.strip()}" for n, line in enumerate(text.splitlines(), 1) if SKIP.search(line)]
    assert not roles and not skips, "\n".join(roles + skips)


def takes_parameters(obj: Any, method: bool) -> bool:
    try:
        names = list(inspect.signature(obj).parameters)
    except (TypeError, ValueError):  # a compiled callable without a signature: the stub says
        return True
    return bool(names[1:] if method and names[:1] in (["self"], ["cls"]) else names)


def public_callables() -> Iterator[Tuple[str, Any, bool, str]]:
    """(path, object, is a method, its defining file) of every public function, class and public
    method of a class in a public module's ``__all__`` (the compiled ones are the stub's)."""
    seen: Dict[int, str] = {}
    for module_name in PUBLIC:
        module = importlib.import_module(module_name)
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.ismodule(obj) or not callable(obj) or id(obj) in seen:
                continue
            if getattr(obj, "__module__", "") == "omnismc._core" or type(obj).__module__ == "typing":
                continue  # the stub's, checked from it; typing aliases
            if inspect.isclass(obj) and obj.__module__ == "omnismc.types":
                continue  # TypedDicts: their fields are documented one by one
            seen[id(obj)] = path = f"{module_name}.{name}"
            source = relative(Path(inspect.getfile(obj)))
            yield path, obj, False, source
            if inspect.isclass(obj):
                for member, value in vars(obj).items():
                    if isinstance(value, (staticmethod, classmethod)):
                        value = value.__func__
                    if not member.startswith("_") and inspect.isfunction(value):
                        yield f"{path}.{member}", value, True, source


def class_takes(obj: type) -> bool:
    """A class takes parameters when its constructor does (an exception: its own ``__init__``); its
    docstring documents them as Parameters or, for a dataclass of results, as Attributes."""
    if issubclass(obj, BaseException) and "__init__" not in vars(obj):
        return False
    return takes_parameters(obj, False)


def missing_sections() -> Dict[str, List[str]]:
    """The public callables that take parameters with no Parameters section, by defining file."""
    missing: Dict[str, List[str]] = {}
    for path, obj, method, source in public_callables():
        takes = class_takes(obj) if inspect.isclass(obj) else takes_parameters(obj, method)
        if takes and not (FIELDS if inspect.isclass(obj) else SECTION).search(inspect.getdoc(obj) or ""):
            missing.setdefault(source, []).append(path)
    missing.update({"_core.pyi": stub_missing()})
    return missing


def stub_missing() -> List[str]:
    """The stub's public classes and their methods without the section. (Its functions are the
    core's entry points that the public ones wrap, ``omnismc.simulate`` and the rest, documented
    there.)"""
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    names = set(core.__all__)
    missing = []
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in names and not node.name.startswith("_"):
            for f in node.body:
                if not isinstance(f, ast.FunctionDef) or (f.name.startswith("_") and f.name != "__new__"):
                    continue
                args = [a.arg for a in f.args.args + f.args.kwonlyargs][1:] + [
                    a.arg for a in (f.args.vararg, f.args.kwarg) if a is not None
                ]
                if f.name == "__new__":
                    doc = (ast.get_docstring(node) or "") + (ast.get_docstring(f) or "")
                else:
                    doc = ast.get_docstring(f) or ""
                is_property = any(isinstance(d, ast.Name) and d.id == "property" for d in f.decorator_list)
                if args and not is_property and not SECTION.search(doc):
                    missing.append(f"{node.name}.{f.name}")
    return missing


MISSING = missing_sections()


@pytest.mark.parametrize("source", sorted({*MISSING, "_api.py", "_core.pyi"}))
def test_every_public_callable_has_a_parameters_section(source: str) -> None:
    assert not MISSING.get(source), MISSING.get(source)


def test_the_callables_are_found() -> None:
    """The walk above finds the package's API (so that an empty walk cannot pass)."""
    found = {path for path, *_ in public_callables()}
    assert {"omnismc.simulate", "omnismc.tune", "omnismc.identify", "omnismc.logs.Log.to_csv"} <= found
    assert len(found) >= 80, len(found)
