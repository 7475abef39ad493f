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

from nwn_dsl import CircuitError, compile_circuit

MODULE = {
    "nwn": 1,
    "module": "cell",
    "description": "a cell",
    "params": {"k": 1, "gain2": "k * 2", "on": 1},
    "ports": ["out", "recv"],
    "aliases": {"active": "x > 1", "both": "active and on"},
    "include": ["cell_more.yaml"],
    "units": [
        {"name": "x", "iapp": "velocity * k", "ref": 1},
        {"name": "y", "kind": "bandpass", "bandpass": {"rise": 0.001, "fall": "0.1 * k"}, "max": 20},
        {"name": "out", "init": "k", "cm": 3},
        {"name": "out.inh", "twin_of": "out", "sign": "inhibitory"},
        {"name": "recv"},
        {"name": "code", "kind": "population", "size": 3, "driver": "x / 10", "ref": 10},
        {"name": "sensor", "kind": "input", "sensor": "angle", "init": 2},
        {"name": "bias", "kind": "constant", "init": 3},
        {"for": {"i": "0..2"}, "name": "ring.{i}", "ref": "20 + i"},
    ],
    "synapses": {
        "x -> y": 1,
        "y -| out": 0.5,
        "x -> out": "2 / (1 + y)",
        "out.inh -| recv": 0.5,
        "out -> recv": 1,
        "code.1 -> recv": "gain2",
    },
    "conditions": [
        {"name": "c", "phase": "post", "when": "both and step > 2", "iapp": {"out": 5}},
        {"name": "kick", "phase": "pre", "when": "on", "set": {"x": "x + 1"}, "scale": {"x -> y": 2}},
        {"name": "late", "phase": "after_injections", "set": {"recv": "min(recv, 40)"}},
    ],
    "injections": [{"name": "copy", "source": "x", "target": "recv", "gain": 0.5}],
    "outputs": [{"name": "o", "expr": "x - y", "command": "vel", "when": "not active"}],
}

MODULE_MORE = {
    "nwn": 1,
    "module": "cell",
    "units": [{"for": {"j": [0, 1]}, "name": "extra.{j}", "iapp": "iapp(x) + j"}],
    "synapses": [{"for": {"j": "0..1"}, "extra.{j} -> ring.{j}": 1, "ring.{j+1} -| extra.{j}": 2}],
}

CIRCUIT = {
    "nwn": 1,
    "circuit": "tiny",
    "description": "fuzz base",
    "dynamics": {"dt": 0.001, "steps_per_tick": 2, "cm": 4.5, "range": [0, 50], "output_range": [0, 50],
                 "input_cap": 80},
    "params": {"gain": 2, "half": "gain / 2"},
    "units": [{"name": "velocity", "kind": "input", "init": 30}],
    "aliases": {"fast": "velocity > 40"},
    "instances": {"module": "cell", "names": ["A", "B", "C"], "params": {"k": [1, 2, "half"], "on": [1, 0, 1]}},
    "relations": {
        "pair": {"roles": ["left", "right"], "pairs": [["A", "B"], ["B", "C"]]},
        "ring": {"roles": ["front", "back"], "pairs": [["A", "C"]]},
    },
    "couplings": [
        {"name": "c1", "relation": "pair", "from": "left", "to": "right", "source": "out", "target": "recv",
         "gain": "gain", "reset": True},
        {"name": "c2", "relation": "pair", "both": True, "source": "recv", "target": "recv",
         "gain": {"A-B": 1, "B-C": "half"}},
        {"name": "c3", "relation": "ring", "from": "back", "to": "front", "source": "out", "target": "recv"},
    ],
    "recordings": {"module": "cell", "swing": "x > y", "mn": ["x", "y"]},
    "include": ["cell.yaml"],
}

OVERLAY = {
    "nwn": 1,
    "overlay": "patch",
    "params": {"gain": 3},
    "add_params": {"extra": 1},
    "dynamics": {"steps_per_tick": 1},
    "instances": {"params": {"on": [0, 0, 1]}},
    "units": {"add": [{"name": "speed", "kind": "constant", "init": 1}]},
    "modules": {
        "cell": {
            "params": {"k": 2},
            "units": {"override": {"out": {"init": 2}}, "add": [{"name": "new"}], "remove": ["bias"]},
            "synapses": {"override": {"x -> y": 2}, "remove": ["out -> recv"], "add": {"new -> out": 1}},
            "conditions": {"override": {"c": {"when": "x > 3"}}, "remove": ["late"],
                           "add": [{"name": "d", "phase": "before_clip", "set": {"new": 1}}]},
            "aliases": {"override": {"active": "x > 2"}},
        }
    },
    "couplings": {"override": {"c1": {"gain": 0}}, "remove": ["c3"]},
    "relations": {"add": {"other": {"roles": ["p", "q"], "pairs": [["C", "A"]]}}},
}

FILES = {"c.yaml": CIRCUIT, "cell.yaml": MODULE, "cell_more.yaml": MODULE_MORE, "o.yaml": OVERLAY}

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
    texts = {name: yaml.safe_dump(doc, sort_keys=False, allow_unicode=True) for name, doc in docs.items()}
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
    d = Path(tempfile.mkdtemp(prefix="nwn_fuzz_"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def test_the_unmodified_base_circuit_compiles_with_and_without_its_overlay(workdir):
    for name, doc in FILES.items():
        (workdir / name).write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    plain = compile_circuit(workdir / "c.yaml")
    patched = compile_circuit(workdir / "c.yaml", [workdir / "o.yaml"])
    assert plain.n_units > 30 and patched.n_units == plain.n_units - 3 + 1 + 3  # -bias +new +speed, per instance
    assert plain.content_hash() != patched.content_hash()


def _check(workdir: Path, texts: dict[str, str], with_overlay: bool) -> None:
    for name, text in texts.items():
        (workdir / name).write_text(text, encoding="utf-8")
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
