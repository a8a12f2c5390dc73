"""The package's modules import one another without a cycle.

The graph: every ``import`` and ``from ... import`` of an omnismc module in python/omnismc, read
with ``ast``, at module level or inside a function (an import deferred into a function is still
a dependency, only a later one), relative imports resolved. ``from X import name`` depends on
the module ``X.name`` when there is one, else on ``X``; importing ``a.b.c`` from outside the
package ``a.b`` also runs ``a.b``'s ``__init__``, an edge too. Imports under ``if
TYPE_CHECKING:`` are left out: they never run, and a name only they bring would be a NameError
if it were used at run time, so they cannot hide a dependency.
"""

import ast
from pathlib import Path
from typing import Dict, List, NamedTuple, Optional, Set, Tuple

PACKAGE = Path(__file__).resolve().parents[2] / "python" / "omnismc"


class Edge(NamedTuple):
    source: str
    target: str
    where: str  # file:line, and how


def modules(package: Path) -> Dict[str, Optional[Path]]:
    """Module name → its source file (None for a compiled module known by its stub only)."""
    out: Dict[str, Optional[Path]] = {}
    for path in sorted(package.rglob("*.py*")):
        if path.suffix not in (".py", ".pyi") or "__pycache__" in path.parts:
            continue
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        name = ".".join(parts)
        if path.suffix == ".py":
            out[name] = path
        else:
            out.setdefault(name, None)
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


class _Imports(ast.NodeVisitor):
    """The imports of one module: (dotted name, names imported from it or None, line, in a function)."""

    def __init__(self) -> None:
        self.found: List[Tuple[int, str, Optional[List[str]], int, bool]] = []
        self.depth = 0

    def visit_If(self, node: ast.If) -> None:
        if _is_type_checking(node.test):
            for child in node.orelse:
                self.visit(child)
            return
        self.generic_visit(node)

    def _function(self, node: ast.AST) -> None:
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1

    visit_FunctionDef = visit_AsyncFunctionDef = _function

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self.found.append((0, alias.name, None, node.lineno, self.depth > 0))

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        names = [a.name for a in node.names]
        self.found.append((node.level, node.module or "", names, node.lineno, self.depth > 0))


def graph(package: Path) -> Dict[str, List[Edge]]:
    """Module name → its edges to the package's modules."""
    known = modules(package)
    root = package.name
    edges: Dict[str, List[Edge]] = {name: [] for name in known}
    for name, path in known.items():
        if path is None:
            continue
        is_package = path.name == "__init__.py"
        own = name if is_package else name.rpartition(".")[0]
        visitor = _Imports()
        visitor.visit(ast.parse(path.read_text(encoding="utf-8"), str(path)))
        for level, module, names, line, lazy in visitor.found:
            if level:
                base = own.split(".")
                base = base[: len(base) - (level - 1)]
                target = ".".join(base + ([module] if module else []))
            else:
                target = module
            if target != root and not target.startswith(root + "."):
                continue
            where = f"{path.relative_to(package.parent)}:{line}, {'in a function' if lazy else 'at module level'}"
            targets = []
            for n in names or [None]:
                sub = f"{target}.{n}" if n is not None else None
                if sub is not None and sub in known:
                    targets.append(sub)
                else:
                    assert target in known, f"{where}: imports {target!r}, which is no module of {root}"
                    targets.append(target)
            for t in dict.fromkeys(targets):
                if t != name:
                    edges[name].append(Edge(name, t, where))
                # The packages above t that the importer is not inside run their __init__ first.
                parts = t.split(".")
                for k in range(1, len(parts)):
                    parent = ".".join(parts[:k])
                    if parent != name and not (name + ".").startswith(parent + "."):
                        edges[name].append(Edge(name, parent, f"{where} (the package of {t})"))
    return edges


def cycles(edges: Dict[str, List[Edge]]) -> List[Tuple[Set[str], List[Edge]]]:
    """Each strongly connected component of more than one module (Tarjan), with the shortest
    cycle through its first module."""
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on: Set[str] = set()
    components: List[Set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for e in edges[v]:
            if e.target not in index:
                visit(e.target)
                low[v] = min(low[v], low[e.target])
            elif e.target in on:
                low[v] = min(low[v], index[e.target])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(component)

    for v in sorted(edges):
        if v not in index:
            visit(v)
    found = []
    for component in components:
        start = min(component)
        # The shortest way back to start, inside the component (breadth first).
        came: Dict[str, Edge] = {}
        frontier = [start]
        while frontier and start not in came:
            nxt = []
            for v in frontier:
                for e in edges[v]:
                    if e.target in component and e.target not in came:
                        came[e.target] = e
                        nxt.append(e.target)
            frontier = nxt
        path = [came[start]]
        while path[-1].source != start:
            path.append(came[path[-1].source])
        found.append((component, path[::-1]))
    return found


def describe(component: Set[str], cycle: List[Edge]) -> str:
    head = " → ".join([e.source for e in cycle] + [cycle[0].source])
    return "\n".join(
        [head]
        + [f"    {e.source} → {e.target}  ({e.where})" for e in cycle]
        + [f"  (the modules on its cycles: {', '.join(sorted(component))})"]
    )


def test_the_package_imports_without_a_cycle() -> None:
    edges = graph(PACKAGE)
    assert "omnismc._api" in edges and sum(map(len, edges.values())) > 20  # the graph was read
    found = cycles(edges)
    assert not found, "import cycles in python/omnismc:\n" + "\n".join(describe(*c) for c in found)


def test_the_check_sees_an_import_deferred_into_a_function(tmp_path: Path) -> None:
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import f\n")
    (pkg / "a.py").write_text("def f():\n    from .sub.c import g\n    return g\n")
    (pkg / "b.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import f\n")
    (pkg / "sub" / "__init__.py").write_text("from ..b import *\n")
    (pkg / "sub" / "c.py").write_text("from .. import a\ng = a\n")
    edges = graph(pkg)
    assert {e.target for e in edges["pkg.a"]} == {"pkg.sub.c", "pkg.sub"}
    assert edges["pkg.b"] == []  # under TYPE_CHECKING: no edge
    assert {e.target for e in edges["pkg.sub.c"]} == {"pkg.a"}
    ((component, cycle),) = cycles(edges)
    assert component == {"pkg.a", "pkg.sub.c"}
    assert [e.source for e in cycle] == ["pkg.a", "pkg.sub.c"]
    assert "pkg/a.py:2, in a function" in describe(component, cycle)
