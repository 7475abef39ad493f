"""Property-based robustness of the loader, validator and compiler.

Random mutations of a small but complete circuit (circuit, two module parts and an overlay):
random keys, types and values, broken references, deleted and duplicated entries, random
expressions and random text. Whatever the input, reading it either succeeds or raises
:class:`nwn_dsl.errors.CircuitError` whose every problem has a location in one of the files
(with a line number unless the problem is about the whole file) — never any other exception.
"""

from __future__ import annotations

import copy
import shutil
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nwn_testing import RICH_FILES as FILES

from nwn_dsl import CircuitError, compile_circuit

# ----------------------------------------------------------------------------- strategies

NAMES = st.sampled_from(["x", "y", "out", "out.inh", "recv", "code", "code.1", "ring.0", "velocity", "gain", "k",
                         "cell", "A", "B", "pair", "left", "c1", "zz", "x.y", "1x", "", "and", "step", "iapp",
                         "ports", "units", "name", "kind", "->", "x -> y", "y -| x", "a -> a", "for", "{i}"])
KEYS = st.one_of(NAMES, st.sampled_from(["nwn", "module", "circuit", "overlay", "include", "params", "units",
                                         "synapses", "conditions", "add", "remove", "override", "phase", "when",
                                         "set", "iapp", "scale", "gain", "from", "to", "both", "roles", "pairs",
                                         "bandpass", "rise", "fall", "size", "driver", "twin_of", "sign", "init",
                                         "cm", "max", "range", "modules", "add_params", "value", "doc", "<<"]),
                 st.integers(-3, 3), st.booleans(), st.none(), st.text(max_size=6))

_OPS = ["+", "-", "*", "/", "<", "<=", ">", ">=", "==", "!=", "and", "or", "**", ",", ".", "[", "]", ":"]


@st.composite
def expressions(draw, depth: int = 0) -> str:
    """Mostly well-formed expressions of the grammar, with some junk tokens mixed in."""
    choice = draw(st.integers(0, 9 if depth < 3 else 2))
    if choice == 0:
        return draw(st.sampled_from(["0", "1", "2.5", "1e3", ".5", "0.0", "1e999", "99999999999999999999"]))
    if choice in (1, 2):
        return draw(NAMES)
    if choice in (3, 4, 5):
        return f"{draw(expressions(depth + 1))} {draw(st.sampled_from(_OPS))} {draw(expressions(depth + 1))}"
    if choice == 6:
        return f"({draw(expressions(depth + 1))})"
    if choice == 7:
        return f"{draw(st.sampled_from(['-', 'not ', '+', '']))}{draw(expressions(depth + 1))}"
    if choice == 8:
        func = draw(st.sampled_from(["min", "max", "abs", "clip", "sin", "cos", "where", "iapp", "exp", "x.y"]))
        args = draw(st.lists(expressions(depth + 1), max_size=4))
        return f"{func}({', '.join(args)})"
    return draw(st.text(alphabet="ab1.()+-*/<>=!, _'\"[]{}:#&*!|\\\t", max_size=12))


SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10, 10), st.integers(), st.floats(), NAMES,
                    expressions(), st.text(max_size=10))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(KEYS, inner, max_size=3)), max_leaves=6)


def _containers(node, path=()):
    """Every (path, container) in a document."""
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            if isinstance(v, (dict, list)):
                yield from _containers(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            if isinstance(v, (dict, list)):
                yield from _containers(v, path + (i,))


_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _dump(doc) -> str:
    return yaml.dump(doc, Dumper=_DUMPER, sort_keys=False, allow_unicode=True)


BASE_TEXTS = {name: _dump(doc) for name, doc in FILES.items()}


@st.composite
def mutated_documents(draw) -> dict[str, str]:
    docs = copy.deepcopy(FILES)
    for _ in range(draw(st.integers(1, 4))):
        doc = docs[draw(st.sampled_from(sorted(docs)))]
        containers = list(_containers(doc))
        _, node = draw(st.sampled_from(containers))
        op = draw(st.sampled_from(["replace", "delete", "duplicate", "add", "rename", "expression"]))
        if isinstance(node, dict):
            keys = list(node)
            if not keys:
                node[draw(KEYS)] = draw(VALUES)
                continue
            key = draw(st.sampled_from(keys))
            if op == "replace":
                node[key] = draw(VALUES)
            elif op == "delete":
                del node[key]
            elif op == "duplicate" or op == "add":
                node[draw(KEYS)] = copy.deepcopy(node[key]) if op == "duplicate" else draw(VALUES)
            elif op == "rename":
                node[draw(KEYS)] = node.pop(key)
            else:
                node[key] = draw(expressions())
        else:
            if not node:
                node.append(draw(VALUES))
                continue
            i = draw(st.integers(0, len(node) - 1))
            if op == "replace":
                node[i] = draw(VALUES)
            elif op == "delete":
                del node[i]
            elif op == "duplicate":
                node.insert(i, copy.deepcopy(node[i]))
            elif op == "add" or op == "rename":
                node.insert(i, draw(VALUES))
            else:
                node[i] = draw(expressions())
    texts = {name: _dump(doc) if doc != FILES[name] else BASE_TEXTS[name] for name, doc in docs.items()}
    for _ in range(draw(st.integers(0, 2))):
        name = draw(st.sampled_from(sorted(texts)))
        lines = texts[name].splitlines(keepends=True)
        op = draw(st.sampled_from(["dup_line", "del_line", "insert", "tag", "truncate"]))
        i = draw(st.integers(0, max(len(lines) - 1, 0)))
        if op == "dup_line" and lines:
            lines.insert(i, lines[i])
        elif op == "del_line" and lines:
            del lines[i]
        elif op == "insert":
            lines.insert(i, draw(st.text(max_size=20)) + "\n")
        elif op == "tag" and lines:
            tag = draw(st.sampled_from(["!!python/object:os.system ", "!!python/name:os.system ", "!!str ", "!!int ",
                                        "!custom ", "&anchor ", "*anchor ", "!!binary ", "!!set ", "? "]))
            line = lines[i]
            cut = line.find(": ")
            lines[i] = line[:cut + 2] + tag + line[cut + 2:] if cut >= 0 else tag + line
        elif op == "truncate":
            lines = lines[:i]
        texts[name] = "".join(lines)
    return texts


# ----------------------------------------------------------------------------- the property


@pytest.fixture(scope="module")
def workdir():
    shm = Path("/dev/shm")
    d = Path(tempfile.mkdtemp(prefix="nwn_fuzz_", dir=shm if shm.is_dir() else None))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def test_the_unmodified_base_circuit_compiles_with_and_without_its_overlay(workdir):
    for name, doc in FILES.items():
        (workdir / name).write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
        _WRITTEN.pop(workdir / name, None)
    plain = compile_circuit(workdir / "c.yaml")
    patched = compile_circuit(workdir / "c.yaml", [workdir / "o.yaml"])
    assert plain.n_units > 30 and patched.n_units == plain.n_units - 3 + 1 + 3  # -bias +new +speed, per instance
    assert plain.content_hash() != patched.content_hash()


_WRITTEN: dict[Path, str] = {}


def _check(workdir: Path, texts: dict[str, str], with_overlay: bool) -> None:
    for name, text in texts.items():
        path = workdir / name
        if _WRITTEN.get(path) != text:  # writing is slow on some file systems: only what changed
            path.write_text(text, encoding="utf-8")
            _WRITTEN[path] = text
    files = {str((workdir / n).resolve()) for n in texts} | {n for n in texts}
    try:
        compile_circuit(workdir / "c.yaml", [workdir / "o.yaml"] if with_overlay else [])
    except CircuitError as err:
        assert err.problems, "a CircuitError lists at least one problem"
        for p in err.problems:
            loc = p.location
            assert loc.file != "<unknown>", f"problem without a file: {p}"
            assert any(loc.file.endswith(Path(f).name) for f in files), f"problem outside the circuit files: {p}"
            assert loc.line >= 1 or "read" in p.message or "not found" in p.message, f"problem without a line: {p}"
            assert "Traceback" not in p.message


@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                    HealthCheck.too_slow,
                                                                    HealthCheck.data_too_large])
@given(texts=mutated_documents(), with_overlay=st.booleans())
def test_mutated_documents_fail_only_with_located_circuit_errors(workdir, texts, with_overlay):
    _check(workdir, texts, with_overlay)


YAML_ALPHABET = st.sampled_from(list("abcnw1: -[]{},'\"\n\t#&*!|>?%@`\\<=.")
                                + ["\x00", "\x1d", "é", "\ufeff", "nwn: 1\n", "!!python/object ", "<<: "])


@settings(max_examples=1000, deadline=None)
@given(text=st.lists(YAML_ALPHABET, max_size=40).map("".join))
def test_random_text_fails_to_parse_only_with_a_located_circuit_error(text):
    from nwn_dsl.yamlio import parse_yaml

    try:
        parse_yaml(text, "f.yaml")
    except CircuitError as err:
        assert all(p.location.file == "f.yaml" and p.location.line >= 1 for p in err.problems), str(err)


@settings(max_examples=1000, deadline=None)
@given(text=st.one_of(expressions(), st.text(max_size=20)))
def test_random_expressions_fail_to_parse_only_with_an_expression_error(text):
    from nwn_dsl import expr as ex

    try:
        node = ex.parse(text)
    except ex.ExpressionError as err:
        assert 0 <= err.offset <= len(text)
        return
    try:
        ex.fold(node, lambda name: 1.0)
    except ex.ExpressionError as err:
        assert "division by zero" in str(err)
