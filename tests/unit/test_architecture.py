"""The package's layers, read from its source with ``ast``: imports point one way, no module imports
another's private names, and no import cycle hides inside a function.

Layers, lowest first: curves -> physics -> foam -> evaluators -> optimize -> study -> figures -> cli.
A module may import its own subpackage and any lower layer; every import counts, at module level or
inside a function.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "workflow" / "sloshopt"
LAYERS = ("curves", "physics", "foam", "evaluators", "optimize", "study", "figures", "cli")


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(name: str) -> list[tuple[str, list[str], int]]:
    """(imported module, names taken from it, line) for every sloshopt import of module ``name``."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(a.name, [], node.lineno) for a in node.names if a.name.split(".")[0] == "sloshopt"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "sloshopt":
                continue
            names = [a.name for a in node.names]
            submodules = [n for n in names if f"{target}.{n}" in MODULES]
            out += [(f"{target}.{n}", [], node.lineno) for n in submodules]
            if len(submodules) < len(names):
                out.append((target, [n for n in names if n not in submodules], node.lineno))
    return out


def _layer(name: str) -> int | None:
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def test_the_layers_are_the_subpackages():
    """Every module lives in one layer's subpackage (the package's __init__ only re-exports)."""
    assert {name.split(".")[1] for name in MODULES if name != "sloshopt"} == set(LAYERS)
    assert (PACKAGE / "cli.py").is_file()


@pytest.mark.parametrize("name", sorted(n for n in MODULES if n != "sloshopt"))
def test_imports_point_down_the_layers(name):
    own = _layer(name)
    upward = [
        f"line {line}: {target}"
        for target, _, line in _imports(name)
        if target != "sloshopt" and _layer(target) is not None and _layer(target) > own
    ]
    assert not upward, f"{name} ({LAYERS[own]}) imports a higher layer: {'; '.join(upward)}"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_private_name_crosses_a_module(name):
    private = [
        f"line {line}: {target}.{n}"
        for target, names, line in _imports(name)
        for n in names
        if n.startswith("_") and target != name
    ]
    assert not private, f"{name} imports private names: {'; '.join(private)}"


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph[v]:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle():
    graph = defaultdict(set)
    for name in MODULES:
        graph[name] |= {t for t, _, _ in _imports(name) if t in MODULES and t != name}
    assert _cycles(graph) == []


def test_the_cycle_finder_finds_a_cycle():
    """The check above can fail: a three-module ring and a self-import are cycles, a chain is not."""
    ring = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}}
    assert _cycles(defaultdict(set, ring)) == [["a", "b", "c"], ["e"]]
    assert _cycles(defaultdict(set, {"a": {"b"}, "b": set()})) == []


def test_tests_use_public_names_only():
    """The suite imports nothing private from the package (what two places share is public)."""
    private = []
    for path in sorted((ROOT / "tests").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("sloshopt"):
                private += [
                    f"{path.relative_to(ROOT)}:{node.lineno} {node.module}.{a.name}"
                    for a in node.names
                    if a.name.startswith("_")
                ]
    assert not private, "; ".join(private)
