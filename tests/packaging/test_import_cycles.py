"""No import circle: no module of the repository imports, directly or through others,
a module that imports it back.

Every ``import`` statement counts, at module level or inside a function (a function's
import runs on its first call, and a circle through it still means two modules that
each need the other), except those under ``if TYPE_CHECKING:``, which never run.
Importing ``a.b.c`` also runs the packages ``a`` and ``a.b``, so it counts as importing
them too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("ship_landing_env", "predictors", "agents", "scripts")


def _module_files() -> dict[str, Path]:
    found: dict[str, Path] = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


def _known(name: str, modules: dict[str, Path]) -> str | None:
    """The module of ours that importing ``name`` runs last (``name`` itself, or the
    package holding the attribute it names); None for a module not of this repository."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _runtime_nodes(tree: ast.Module) -> list[ast.stmt]:
    """The import statements of ``tree`` outside ``if TYPE_CHECKING:`` blocks."""
    hidden: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            hidden.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return [
        n
        for n in ast.walk(tree)
        if isinstance(n, (ast.Import, ast.ImportFrom)) and id(n) not in hidden
    ]


def _targets(module: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The modules of ours that importing ``module`` imports."""
    out: set[str] = set()
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in _runtime_nodes(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            assert isinstance(node, ast.ImportFrom)
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*up, base] if base else up)
            # "from pkg import sub" imports the submodule pkg.sub when there is one
            names = [f"{base}.{a.name}" for a in node.names]
            names = [n if n in modules else base for n in names]
        for name in names:
            target = _known(name, modules)
            if target is None or target == module:
                continue
            out.add(target)
            parts = target.split(".")
            for i in range(1, len(parts)):  # the packages above it run first,
                outer = ".".join(parts[:i])  # unless they hold the importer
                if outer in modules and outer != module and not module.startswith(outer + "."):
                    out.add(outer)
    return out


def _graph() -> dict[str, set[str]]:
    modules = _module_files()
    return {m: _targets(m, p, modules) for m, p in modules.items()}


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan, without recursion)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                group = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    group.append(member)
                    if member == node:
                        break
                if len(group) > 1:
                    circles.append(sorted(group))
    return circles


def _describe(circle: list[str], graph: dict[str, set[str]]) -> str:
    links = [f"  {m} -> {', '.join(sorted(graph[m] & set(circle)))}" for m in circle]
    return "\n".join([f"{len(circle)} modules:", *links])


def test_the_checker_finds_a_circle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert _circles(graph) == [["a", "b", "c"]]


@pytest.mark.parametrize(
    "package",
    [
        "ship_landing_env",
        "scripts",
        pytest.param(
            "predictors",
            marks=pytest.mark.xfail(reason="predictors <-> predictors.blend, being removed"),
        ),
        pytest.param(
            "agents",
            marks=pytest.mark.xfail(
                reason="agents.policies.{ensemble,registry,sb3} and "
                "agents.evaluation.{backends,run}, being removed"
            ),
        ),
    ],
)
def test_no_import_circle(package: str) -> None:
    graph = _graph()
    ours = [c for c in _circles(graph) if any(m.split(".")[0] == package for m in c)]
    assert not ours, "import circles:\n" + "\n".join(_describe(c, graph) for c in ours)
