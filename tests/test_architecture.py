"""The layers of docs/architecture.md, checked on every import statement (function-level ones too).

``nwn_dsl`` (the language) imports no other project package; ``simulate`` imports only
``nwn_dsl``; ``analysis`` imports none of them; ``nwn`` (the application) may import all. No
import cycle joins two project modules, and no experiment of the circuit library is named in
Python: experiments say how they run in their own ``run:`` blocks.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("nwn_dsl", "simulate", "analysis", "nwn")
#: What each package may import from the project (besides itself).
ALLOWED = {"nwn_dsl": set(), "simulate": {"nwn_dsl"}, "analysis": set(), "nwn": {"nwn_dsl", "simulate", "analysis"}}
HEAVY = ("numba", "pybullet", "matplotlib")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """Every module an import statement of ``path`` names, relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            found.append((node.lineno, base))
            found += [(node.lineno, f"{base}.{alias.name}") for alias in node.names]
    return found


def project_files() -> list[Path]:
    return [p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))]


def project_modules() -> set[str]:
    return {module_name(p) for p in project_files()}


def test_every_import_respects_the_layers() -> None:
    violations = []
    for path in project_files():
        own = path.relative_to(ROOT).parts[0]
        for line, name in imported_modules(path):
            top = name.split(".")[0]
            if top in PACKAGES and top != own and top not in ALLOWED[own]:
                violations.append(f"{path.relative_to(ROOT)}:{line} imports {name}")
    assert not violations, "imports against the layers:\n" + "\n".join(violations)


def test_no_import_cycle_between_project_modules() -> None:
    modules = project_modules()
    graph = nx.DiGraph()
    for path in project_files():
        source = module_name(path)
        graph.add_node(source)
        for _, name in imported_modules(path):
            target = name if name in modules else name.rpartition(".")[0]
            if target in modules and target != source and not source.startswith(f"{target}."):
                graph.add_edge(source, target)
    cycles = list(nx.simple_cycles(graph))
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c + c[:1]) for c in cycles[:5])


def test_the_layer_check_sees_function_level_and_relative_imports(tmp_path) -> None:
    """The checker itself: a lazy import inside a function and a relative import are both found."""
    sample = ROOT / "nwn" / "cli" / "run.py"
    names = {name for _, name in imported_modules(sample)}
    assert "nwn.run.orchestrate" in names  # imported inside cmd_run
    assert "nwn.cli.common" in names  # "from .common import ..."


def library_names() -> tuple[set[str], set[str]]:
    """The experiment and hypothesis names of the circuit library, and their families.

    A family is the part before the last ``_`` that two or more names share (``knebel`` of
    ``knebel_all`` and ``knebel_meta``): code that builds a name from it is naming experiments.
    """
    names = {p.stem for p in (ROOT / "circuits").rglob("*.yaml") if p.parent.name in {"experiments", "hypotheses"}}
    stems = [n.rpartition("_")[0] for n in names if "_" in n]
    families = {s for s in stems if stems.count(s) > 1 or s in names}
    return names, families


def docstring_nodes(tree: ast.AST) -> set[int]:
    """The ids of the docstring constants of ``tree`` (documentation may show an experiment)."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                found.add(id(first.value))
    return found


def experiment_names_in(files: list[Path]) -> list[str]:
    """String constants (f-string parts too) of ``files`` that name an experiment or hypothesis.

    Exact and of any length: a constant equal to a name or a family; a word of a constant equal
    to a name that cannot be plain English (it has ``_`` or a digit: ``runs/knebel_meta``), or
    beginning with a family and ``_`` (``f"saxler_{part}"``); a plain-word name (``curve``) as
    a file or folder (``curve.yaml``, ``experiments/curve``). Docstrings are not scanned.
    """
    names, families = library_names()
    coined = {n for n in names if not n.isalpha()}
    files_of = {n for n in names if n.isalpha()}
    hits = []
    for path in files:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = docstring_nodes(tree)
        for node in ast.walk(tree):
            if not (isinstance(node, ast.Constant) and isinstance(node.value, str)) or id(node) in skip:
                continue
            text = node.value.strip()
            words = set(re.findall(r"[A-Za-z0-9_]+", text))
            named = text in names | families or words & coined or \
                any(w.startswith(f"{f}_") for w in words for f in families) or \
                any(re.search(rf"(^|/){re.escape(n)}(\.ya?ml|/|$)", text) for n in files_of)
            if named:
                hits.append((path.relative_to(ROOT), node.lineno, node.col_offset, text))
    return [f"{path}:{line} {text!r}" for path, line, _, text in sorted(hits)]


def test_no_experiment_is_named_in_python() -> None:
    """The body, posture and duration of an experiment come from its run: block, not from its name."""
    hits = experiment_names_in(project_files())
    assert not hits, "experiment names in Python:\n" + "\n".join(hits)


def test_the_experiment_name_check_finds_short_planted_names() -> None:
    """Names of any length, inside paths and f-strings, and built from a family, are caught."""
    names, families = library_names()
    assert {"curve", "knebel_pro", "saxler_a"} <= names and {"knebel", "saxler"} <= families
    planted = ROOT / "nwn" / "_planted_for_test.py"
    planted.write_text('"""Docstrings may show curve and knebel_pro."""\n'
                       'def f(part, run):\n'
                       '    """nwn.run(experiment="saxler_a")"""\n'
                       '    a = "curve"\n'
                       '    b = f"runs/{run}/saxler_a/trace.npz"\n'
                       '    c = f"saxler_{part}"\n'
                       '    d = "experiments/curve.yaml"\n'
                       '    e = ("knebel", "a curve walk", "forward (m)", "build_saxler")\n')
    try:
        hits = experiment_names_in([planted])
    finally:
        planted.unlink()
    assert [int(h.split(":")[1].split()[0]) for h in hits] == [4, 5, 6, 7, 8], hits
    assert [h.split(" ", 1)[1] for h in hits] == ["'curve'", "'/saxler_a/trace.npz'", "'saxler_'",
                                                   "'experiments/curve.yaml'", "'knebel'"], hits


def test_every_circuit_folder_ships_in_the_wheel() -> None:
    """pyproject lists every folder of circuits/ that holds data as a package of nwn_circuits."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    packaged = set(config["tool"]["setuptools"]["packages"])
    folders = {p.parent for p in (ROOT / "circuits").rglob("*") if p.is_file() and p.suffix in {".yaml", ".md"}}
    missing = sorted(".".join(["nwn_circuits", *f.relative_to(ROOT / "circuits").parts]) for f in folders)
    missing = [m for m in missing if m not in packaged]
    assert not missing, f"add to [tool.setuptools] packages (and package-data): {missing}"


def test_package_data_names_only_files_that_exist_and_every_data_file() -> None:
    """Each package-data pattern matches a file of its folder, and each data file of circuits/ is matched."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    package_dir = config["tool"]["setuptools"]["package-dir"]
    patterns = config["tool"]["setuptools"]["package-data"]

    def folder(package: str) -> Path:
        top, *rest = package.split(".")
        return ROOT / package_dir.get(top, top) / Path(*rest)

    empty = [f"{pkg}: {pat}" for pkg, pats in patterns.items() for pat in pats if not list(folder(pkg).glob(pat))]
    assert not empty, f"package-data patterns that match no file: {empty}"
    shipped = {p for pkg, pats in patterns.items() for pat in pats for p in folder(pkg).glob(pat)}
    data = {p for p in (ROOT / "circuits").rglob("*") if p.is_file() and p.suffix not in {".py", ".pyc"}}
    unshipped = sorted(str(p.relative_to(ROOT)) for p in data - shipped if "__pycache__" not in p.parts)
    assert not unshipped, f"data files no package-data pattern ships: {unshipped}"


def test_every_python_package_ships_in_the_wheel() -> None:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    packaged = set(config["tool"]["setuptools"]["packages"])
    found = {module_name(p) for p in project_files() if p.name == "__init__.py"}
    assert found <= packaged, f"add to [tool.setuptools] packages: {sorted(found - packaged)}"


@pytest.mark.parametrize("args", [["--help"], ["validate"], ["circuits"], ["info", "--json"]])
def test_light_commands_import_no_engine_physics_or_plotting(args) -> None:
    probe = ("import sys, contextlib, io\nfrom nwn.cli import main\n"
             "with contextlib.redirect_stdout(io.StringIO()):\n"
             "    try:\n        main(sys.argv[1:])\n    except SystemExit:\n        pass\n"
             f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]", proc.stdout


def cli_imports(files: list[Path]) -> list[str]:
    """Import statements of ``argparse`` or ``nwn.cli`` in ``files`` outside ``nwn/cli/`` (and ``python -m nwn``)."""
    hits = []
    for path in files:
        if path.is_relative_to(ROOT / "nwn" / "cli") or path == ROOT / "nwn" / "__main__.py":
            continue
        for line, name in imported_modules(path):
            if name.split(".")[0] == "argparse" or name == "nwn.cli" or name.startswith("nwn.cli."):
                hits.append(f"{path.relative_to(ROOT)}:{line} imports {name}")
    return hits


def test_the_python_api_does_not_depend_on_the_command_line() -> None:
    """Only ``nwn/cli/`` knows argparse: every use case is callable from a script with plain values."""
    assert not cli_imports(project_files())


def test_the_command_line_check_finds_a_planted_import(tmp_path) -> None:
    planted = ROOT / "nwn" / "_planted_for_test.py"
    planted.write_text("def f():\n    import argparse\n    from nwn.cli.common import config_from_args\n")
    try:
        hits = cli_imports([planted])
    finally:
        planted.unlink()
    assert [h.split(" imports ")[1] for h in hits] == ["argparse", "nwn.cli.common", "nwn.cli.common.config_from_args"]


def test_no_flat_sweep_or_bench_modules_remain() -> None:
    """The application is laid out by use case: sweeps in nwn/sweep/, benchmarks in nwn/bench/."""
    flat = sorted(p.name for p in (ROOT / "nwn").glob("*.py") if p.stem.startswith(("sweep", "bench")))
    assert not flat, f"move into nwn/sweep/ or nwn/bench/: {flat}"
