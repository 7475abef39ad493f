"""The language package stays readable: short functions, no import cycles, one place per concept."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

PACKAGE = Path(__file__).resolve().parents[1] / "nwn_dsl"
MAX_FUNCTION_LINES = 80


def _modules() -> dict[str, ast.Module]:
    result = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        result[name] = ast.parse(path.read_text(encoding="utf-8"))
    return result


def _imports(name: str, tree: ast.Module, known: set[str]) -> set[str]:
    """Project modules that ``name`` imports (function-level imports too)."""
    package = name if any(k.startswith(name + ".") for k in known) else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                full = f"{base}.{alias.name}"
                found.add(full if full in known else base)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return {m for m in found if m in known and m != name}


def test_no_function_of_the_language_is_longer_than_80_lines():
    long = [f"{name}.{node.name}: {node.end_lineno - node.lineno + 1} lines"
            for name, tree in _modules().items() for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long, long


def test_the_language_modules_import_each_other_without_cycles():
    modules = _modules()
    graph = nx.DiGraph()
    for name, tree in modules.items():
        graph.add_node(name)
        graph.add_edges_from((name, other) for other in _imports(name, tree, set(modules)))
    assert ("nwn_dsl.checks", "nwn_dsl.model") in graph.edges  # the walk sees the imports
    cycles = list(nx.simple_cycles(graph))
    assert not cycles, cycles


def test_unit_kinds_and_phases_are_spelled_in_one_module():
    # The tuples of kinds and phases exist once (nwn_dsl/kinds.py); other modules import them.
    spelled = []
    for name, tree in _modules().items():
        if name == "nwn_dsl.kinds":
            continue
        for node in ast.walk(tree):
            if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
                values = {e.value for e in node.elts if isinstance(e, ast.Constant)}
                if {"leaky", "bandpass", "population"} <= values or {"before_clip", "after_clip"} <= values:
                    spelled.append(f"{name}:{node.lineno}")
    assert not spelled, spelled
