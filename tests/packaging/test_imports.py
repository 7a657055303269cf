"""The house's import graph, read from the source (module-level and function-level
imports alike; ``if TYPE_CHECKING:`` blocks excluded): no circle anywhere, and
every package imports only its own floor or the floors below it."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FLOORS = ("predictors", "ship_landing_env", "agents", "scripts")
"""Lowest first: the forecasters know nothing of the env, the env nothing of the
agents, the agents nothing of the scripts."""


def _modules() -> dict[str, Path]:
    out = {}
    for floor in FLOORS:
        for path in sorted((ROOT / floor).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


def _owner(name: str, modules: dict[str, Path]) -> str | None:
    """The repository module that ``import name`` runs (``a.b.C`` -> ``a.b``)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip |= {id(n) for n in ast.walk(node)}
    return skip


def import_graph() -> dict[str, set[str]]:
    """Module -> the repository modules it imports, parent packages included
    (importing ``a.b.c`` runs ``a`` and ``a.b`` first)."""
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in modules.items():
        tree = ast.parse(path.read_text(), str(path))
        skip = _type_checking_nodes(tree)
        package = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        targets: list[str] = []
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
            if isinstance(node, ast.Import):
                targets += [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package[: len(package) - (node.level - 1)]
                    base = ".".join([*up, base] if base else up)
                targets += [f"{base}.{a.name}" for a in node.names]
        for target in targets:
            owner = _owner(target, modules)
            if owner is None or owner == mod:
                continue
            graph[mod].add(owner)
            parts = owner.split(".")
            for i in range(1, len(parts)):  # the packages that run first
                parent = ".".join(parts[:i])
                if parent in modules and parent != mod and not mod.startswith(parent + "."):
                    graph[mod].add(parent)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_checker_finds_a_circle() -> None:
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycle() -> None:
    graph = import_graph()
    assert len(graph) > 100  # the walk found the house
    found = cycles(graph)
    detail = [" <-> ".join(c) for c in found]
    assert not found, "import cycles:\n" + "\n".join(detail)


def test_no_package_imports_a_floor_above_its_own() -> None:
    graph = import_graph()
    floor = {f: i for i, f in enumerate(FLOORS)}
    bad = sorted(
        f"{mod} -> {dep}"
        for mod, deps in graph.items()
        for dep in deps
        if floor[dep.split(".")[0]] > floor[mod.split(".")[0]]
    )
    assert not bad, "imports from a floor above:\n" + "\n".join(bad)
