"""Documented as the scientific Python stack documents: ``__all__`` first, NumPy sections, examples.

Every module of the four packages defines ``__all__`` before its first function or class;
every function and class it lists has a docstring with a NumPy section (Parameters, Returns,
Yields, Raises, Examples, Attributes or See Also); and the docstrings hold at least 40
examples, which ``--doctest-modules`` runs in ``make test``. The checks read the source (no
import), so they are fast and see every module.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("nwn", "nwn_dsl", "simulate", "analysis")
SECTION = re.compile(r"^\s*(Parameters|Returns|Yields|Raises|Examples|Attributes|See Also)\n\s*-{3,}\s*$", re.M)
MIN_EXAMPLES = 40


def _all_node(tree: ast.Module) -> ast.stmt | None:
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) \
            else []
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return node
    return None


def undocumented(files: list[Path]) -> list[str]:
    """Modules without ``__all__`` before their definitions, and listed definitions without NumPy sections."""
    found = []
    for path in files:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        where = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
        node = _all_node(tree)
        defs = [n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))]
        if node is None:
            found.append(f"{where}: no __all__")
            continue
        if defs and node.lineno > defs[0].lineno:
            found.append(f"{where}:{node.lineno}: __all__ after the first definition (line {defs[0].lineno})")
        try:
            listed = set(ast.literal_eval(node.value))
        except ValueError:  # computed (a package's lazy names): they are defined elsewhere
            listed = set()
        for d in defs:
            if d.name in listed and not SECTION.search(ast.get_docstring(d) or ""):
                found.append(f"{where}:{d.lineno}: {d.name} has no NumPy section")
    return found


def example_count(files: list[Path]) -> int:
    """Docstrings with at least one ``>>>`` example (each is one doctest item)."""
    count = 0
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                count += ">>> " in (ast.get_docstring(node) or "")
    return count


def package_files() -> list[Path]:
    return [p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))]


def test_every_public_definition_has_numpy_sections_and_every_module_all_first() -> None:
    problems = undocumented(package_files())
    assert not problems, "\n".join(problems)


def test_the_docstrings_hold_enough_examples() -> None:
    assert example_count(package_files()) >= MIN_EXAMPLES


def test_the_check_finds_a_planted_module(tmp_path: Path) -> None:
    planted = tmp_path / "planted.py"
    planted.write_text('"""A module."""\n\ndef early():\n    """One line."""\n\n__all__ = ["early", "late"]\n\n'
                       'def late(x):\n    """Sections.\n\n    Parameters\n    ----------\n    x : int\n    """\n')
    missing = tmp_path / "missing.py"
    missing.write_text("def f():\n    pass\n")
    found = undocumented([planted, missing])
    assert [f.split(": ", 1)[1] for f in found] == ["__all__ after the first definition (line 3)",
                                                    "early has no NumPy section", "no __all__"], found
    assert example_count([planted]) == 0
