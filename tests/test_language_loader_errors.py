"""Every loader error path: message and file:line:col."""

from __future__ import annotations

import pytest
from nwn_testing import assert_problem, errors_of, make_circuit, write

from nwn_dsl import CircuitError, compile_circuit
from nwn_dsl.yamlio import parse_yaml

# In a module file written by make_circuit, line 1 is `nwn: 1`, line 2 `module: m`, the body starts on line 3.


def test_unknown_key_of_a_unit_is_located_and_suggests_the_right_one(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: x, kidn: leaky}
        """))
    assert_problem(err, r"^unit 'x': unknown key 'kidn' \(did you mean 'kind'\?\)$", "m.yaml", 4, 15)


def test_unknown_top_level_key_suggests_the_right_one(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        unist:
          - {name: x}
        """))
    assert_problem(err, r"unknown key 'unist' in a module document \(did you mean 'units'\?\)", "m.yaml", 3, 1)


def test_unknown_key_in_a_block_mapping_points_at_the_key(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - name: x
            iap: 3
        """))
    assert_problem(err, r"unit 'x': unknown key 'iap' \(did you mean 'iapp'\?\)", "m.yaml", 5, 5)


def test_unknown_key_in_circuit_dynamics(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units: [{name: x}]\n", dynamics="{steps_per_tik: 2}"))
    assert_problem(err, r"dynamics: unknown key 'steps_per_tik' \(did you mean 'steps_per_tick'\?\)", "c.yaml", 3)


def test_dangling_synapse_end_names_the_synapse_and_suggests(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: y}
          - {name: z}
        synapses:
          y -> x: 1
          yy -| z: 1
        """))
    assert_problem(err, r"^synapse 'y -> x': no unit 'x'$", "m.yaml", 7, 11)
    assert_problem(err, r"^synapse 'yy -\| z': no unit 'yy' \(did you mean 'y'\?\)$", "m.yaml", 8, 12)


def test_malformed_synapse_key(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: a}
          - {name: b}
        synapses:
          a => b: 1
        """))
    assert_problem(err, r"synapse 'a => b': write 'PRE -> POST' for excitation or 'PRE -\| POST' for inhibition",
                   "m.yaml", 7, 3)


def test_contradicting_synapses_between_one_pair(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: a}
          - {name: b}
        synapses:
          a -> b: 1
          a -| b: 1
        """))
    assert_problem(err, r"synapse 'a -\| b' contradicts 'a -> b'", "m.yaml", 8, 3)


@pytest.mark.parametrize("text, line, col", [
    ("units:\n  - {name: x}\nsynapses: {}\nunits: []\n", 6, 1),
    ("units:\n  - {name: x, init: 1, init: 2}\n", 4, 24),
    ("units:\n  - name: x\n    name: y\n", 5, 5),
])
def test_duplicate_keys_are_errors_naming_the_first_line(tmp_path, text, line, col):
    err = errors_of(make_circuit(tmp_path, text))
    assert_problem(err, r"duplicate key '\w+' \(first defined at line \d+\); each key may appear once",
                   "m.yaml", line, col)


def test_a_unit_declared_twice_names_both_places(tmp_path):
    write(tmp_path, "more.yaml", "nwn: 1\nmodule: m\nunits:\n  - {name: a}\n")
    err = errors_of(make_circuit(tmp_path, "include: [more.yaml]\nunits:\n  - {name: a}\n"))
    problem = err.problems[0]
    assert len(err.problems) == 1
    assert problem.location.file.endswith("more.yaml") and problem.location.line == 4
    assert "unit 'a' is declared twice (first at " in problem.message and "m.yaml:5:12" in problem.message


@pytest.mark.parametrize("tagged", [
    "!!python/object/apply:os.system ['touch PWNED']",
    "!!python/object:os.system {name: x}",
    "!!python/name:os.system",
    "!!str x",
    "!!float 1",
    "!custom 3",
    "!!binary aGVsbG8=",
])
def test_yaml_tags_are_rejected_and_never_executed(tmp_path, monkeypatch, tagged):
    monkeypatch.chdir(tmp_path)
    err = errors_of(make_circuit(tmp_path, f"units:\n  - {{name: x}}\n  - {tagged}\n"))
    assert_problem(err, r"YAML tag '!.*' is not allowed: circuits are plain data", "m.yaml", 5, 5)
    assert not (tmp_path / "PWNED").exists()


@pytest.mark.parametrize("text, what", [
    ("a: &x [*x]\n", "anchors"),
    ("a: 1\nb: *x\n", "aliases"),
])
def test_yaml_anchors_and_aliases_are_rejected(text, what):
    with pytest.raises(CircuitError) as info:
        parse_yaml(text, "f.yaml")
    assert what in str(info.value) and "f.yaml:" in str(info.value)


def test_yaml_merge_keys_are_rejected():
    with pytest.raises(CircuitError, match=r"f.yaml:2:3: YAML merge keys"):
        parse_yaml("a:\n  <<: {b: 1}\n", "f.yaml")


def test_keys_that_yaml_reads_as_booleans_must_be_quoted(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {on: 1}\nunits: [{name: x}]\n"))
    assert_problem(err, r"key 'on' reads as YAML boolean True; quote it", "m.yaml", 3, 10)


def test_yaml_syntax_error_is_located(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units: [{name: a}\n"))
    assert_problem(err, r"YAML syntax error", "m.yaml", 4, 1)


def test_control_characters_are_located():
    with pytest.raises(CircuitError) as info:
        parse_yaml("a: 1\nb: x\x07y\n", "f.yaml")
    assert str(info.value).startswith("f.yaml:2:5: ")


def test_deeply_nested_documents_are_rejected():
    with pytest.raises(CircuitError, match="f.yaml:1:"):
        parse_yaml("a: " + "[" * 3000 + "]" * 3000 + "\n", "f.yaml")


def test_include_outside_the_circuits_root_is_rejected(tmp_path):
    root = tmp_path / "circuits"
    write(tmp_path, "outside.yaml", "nwn: 1\nmodule: m\nunits: [{name: b}]\n")
    path = make_circuit(root / "sub", "include: [../../outside.yaml]\nunits: [{name: a}]\n")
    err = errors_of(path)
    assert_problem(err, r"include '\.\./\.\./outside\.yaml' points outside the circuits root", "m.yaml", 3, 11)


def test_the_circuits_root_is_the_nearest_ancestor_named_circuits(tmp_path):
    root = tmp_path / "circuits"
    write(root, "shared.yaml", "nwn: 1\nmodule: m\nunits: [{name: b}]\n")
    path = make_circuit(root / "sub", "include: [../shared.yaml]\nunits: [{name: a}]\n")
    assert compile_circuit(path).names == ["A.a", "A.b"]


def test_absolute_include_outside_the_root_is_rejected(tmp_path):
    err = errors_of(make_circuit(tmp_path, "include: [/etc/passwd]\nunits: [{name: a}]\n"))
    assert_problem(err, r"include '/etc/passwd' points outside the circuits root", "m.yaml", 3, 11)


def test_include_cycle_is_reported_with_the_chain(tmp_path):
    write(tmp_path, "m2.yaml", "nwn: 1\nmodule: m\ninclude: [m.yaml]\n")
    err = errors_of(make_circuit(tmp_path, "include: [m2.yaml]\nunits: [{name: a}]\n"))
    assert_problem(err, r"include 'm\.yaml' forms a cycle \(c\.yaml -> m\.yaml -> m2\.yaml -> m\.yaml\)",
                   "m2.yaml", 3, 11)


def test_include_of_a_missing_file(tmp_path):
    err = errors_of(make_circuit(tmp_path, "include: [nothere.yaml]\nunits: [{name: a}]\n"))
    assert_problem(err, r"included file 'nothere\.yaml' not found", "m.yaml", 3, 11)


def test_a_file_included_twice(tmp_path):
    write(tmp_path, "m2.yaml", "nwn: 1\nmodule: m\nunits: [{name: b}]\n")
    err = errors_of(make_circuit(tmp_path, "include: [m2.yaml, m2.yaml]\nunits: [{name: a}]\n"))
    assert_problem(err, r"'m2\.yaml' is included twice", "m.yaml", 3, 20)


def test_missing_top_level_file(tmp_path):
    err = errors_of(tmp_path / "nope.yaml")
    assert len(err.problems) == 1
    assert err.problems[0].location.file.endswith("nope.yaml")
    assert "file not found" in err.problems[0].message


def test_including_an_overlay_is_rejected(tmp_path):
    write(tmp_path, "o.yaml", "nwn: 1\noverlay: o\n")
    err = errors_of(make_circuit(tmp_path, "include: [o.yaml]\nunits: [{name: a}]\n"))
    assert_problem(err, r"'o\.yaml' is an overlay; overlays are applied with -o, not included", "m.yaml", 3, 11)


def test_giving_a_module_file_as_the_circuit(tmp_path):
    make_circuit(tmp_path, "units: [{name: a}]\n")
    err = errors_of(tmp_path / "m.yaml")
    assert_problem(err, r"is a module document; give the circuit file", "m.yaml", 2, 9)


@pytest.mark.parametrize("header, message, line, col", [
    ("nwn: 2\nmodule: m\n", r"unsupported format version nwn: 2; this nwn reads version 1", 1, 6),
    ("nwn: true\nmodule: m\n", r"unsupported format version nwn: True", 1, 6),
    ("nwn: '1'\nmodule: m\n", r"unsupported format version nwn: '1'", 1, 7),  # inside the quotes
    ("module: m\n", r"missing 'nwn: 1' at the top of the document", 1, 1),
    ("nwn: 1\nmodule: m\ncircuit: x\n", r"declares exactly one of 'circuit: NAME', 'module: NAME'", 1, 1),
    ("nwn: 1\n", r"declares exactly one of", 1, 1),
    ("nwn: 1\nmodule: [m]\n", r"'module' must be a non-empty name", 2, 1),
    ("- 1\n- 2\n", r"a circuit document is a mapping", 1, 1),
    ("", r"the document is empty", 1, 1),
    ("nwn: 1\nmodule: m\n---\nnwn: 1\n", r"YAML syntax error: but found another document", 3, 1),
])
def test_document_header_errors(tmp_path, header, message, line, col):
    write(tmp_path, "part.yaml", header)
    err = errors_of(make_circuit(tmp_path, "include: [part.yaml]\nunits: [{name: a}]\n"))
    assert_problem(err, message, "part.yaml", line, col)


def test_a_file_that_is_not_utf8_names_the_line_and_column_of_the_bad_byte(tmp_path):
    (tmp_path / "part.yaml").write_bytes(b"nwn: 1\nmodule: m\ndescription: \xff\xfe\n")
    err = errors_of(make_circuit(tmp_path, "include: [part.yaml]\nunits: [{name: a}]\n"))
    assert_problem(err, r"not UTF-8 text: byte 0xff cannot be decoded", "part.yaml", 3, 14)


@pytest.mark.parametrize("body, message, line, col", [
    ("units: {name: a}\n", r"'units' must be a list", 3, 1),
    ("params: [1]\nunits: []\n", r"'params' must be a mapping", 3, 1),
    ("units: [{name: a}, {name: a}]\n", r"unit 'a' is declared twice \(first at .*m\.yaml:3:16\)", 3, 27),
    ("units: [{init: 3}]\n", r"every unit needs a 'name'", 3, 9),
    ("units: [{name: 'a b'}]\n", r"unit 'a b': field 'name': 'a b' is not a valid name", 3, 17),
    ("units: [{name: step}]\n", r"'step' is a reserved word", 3, 16),
    ("units: [{name: a, kind: leaky2}]\n", r"unit 'a': field 'kind': Input should be", 3, 25),
    ("units: [{name: a, kind: population, size: 0, driver: 1}]\n",
     r"field 'size': out of range; allowed: integers in \[1, 100000\] \(got 0\)", 3, 43),
    ("units: [{name: a, kind: bandpass}]\n", r"a bandpass unit declares bandpass: \{rise", 3, 25),
    ("units: [{name: a, kind: input, iapp: 3}]\n", r"an input unit has no dynamics, so no 'iapp'", 3, 38),
    ("units: [{name: a, sensor: s}]\n", r"only input units bind a sensor", 3, 27),
    ("units: [{name: a}]\nports: [b]\n", r"port 'b': no unit 'b'", 4, 9),
    ("units: [{name: a}, {name: b, kind: constant}]\nsynapses: {a -> b: 1}\n",
     r"'b' is an constant unit and takes no synapses", 4, 20),
    ("units: [{name: a}, {name: b}]\nsynapses: {a -> b: -1}\n", r"weight -1.0 is negative", 4, 20),
    ("units: [{name: a}]\nconditions: [{name: c, phase: prr, set: {a: 1}}]\n",
     r"condition 'c': field 'phase': Input should be 'pre', 'before_clip'", 4, 31),
    ("units: [{name: a}]\nconditions: [{name: c, phase: pre}]\n", r"condition 'c' has no action", 4, 21),
    ("units: [{name: a}]\nconditions: [{name: c, phase: pre, set: {b: 1}}]\n", r"condition 'c': no unit 'b'", 4, 45),
    ("units: [{name: a}, {name: b}]\nsynapses: {a -> b: 1}\nconditions: [{name: c, phase: post, scale: {a -> b: 2}}]\n",
     r"'scale' changes this step's weights, so it needs phase: pre", 5, 37),
    ("units: [{name: a}]\ninjections: [{name: i, source: a, target: q}]\n", r"injection 'i': no unit 'q'", 4, 21),
    ("units: [{name: a, iapp: p}]\naliases: {p: q, q: p}\n", r"alias 'p' refers to itself \(p -> q -> p\)", 4, 14),
    ("units: [{for: {i: 0..x}, name: 'u{i}'}]\n", r"a 'for' range is 'LO\.\.HI'", 3, 10),
    ("units: [{for: {i: 0..2}, name: 'u{j}'}]\n", r"template placeholder '\{j\}': unknown name 'j'", 3, 10),
    ("units: [{name: a, init: 1" + "0" * 400 + "}]\n",
     r"field 'init': beyond the double range; allowed: finite numbers \(got 1000", 3, 25),
])
def test_structural_errors_are_located(tmp_path, body, message, line, col):
    err = errors_of(make_circuit(tmp_path, body))
    assert_problem(err, message, "m.yaml", line, col)


def test_all_problems_of_one_run_are_reported_together(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: a, kidn: leaky}
          - {name: b, iapp: nosuch + 1}
        synapses:
          a -> zz: 1
        """))
    assert_problem(err, r"unit 'a': unknown key 'kidn'", "m.yaml", 4, 15)
    assert_problem(err, r"unit 'b' iapp: unknown name 'nosuch'", "m.yaml", 5, 21)
    assert_problem(err, r"synapse 'a -> zz': no unit 'zz'", "m.yaml", 7, 12)


def test_instances_errors(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {k: 1}\nunits: [{name: a, iapp: k}]\n", names=("A", "B", "A"),
                                 instance_params="{k: [1, 2], kk: 3}"))
    assert_problem(err, r"instances: param 'k' has 2 values for 3 instances", "c.yaml")
    assert_problem(err, r"instances: module 'm' has no param 'kk' \(did you mean 'k'\?\)", "c.yaml")


def test_instance_declared_twice(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units: [{name: a}]\n", names=("A", "B", "A")))
    assert_problem(err, r"instance 'A' is declared twice", "c.yaml", 7, 17)


def test_unknown_module_in_instances_and_uninstantiated_module(tmp_path):
    path = make_circuit(tmp_path, "units: [{name: a}]\n")
    path.write_text(path.read_text().replace("module: m\n", "module: mm\n"))
    err = errors_of(path)
    assert_problem(err, r"instances: no module 'mm' \(did you mean 'm'\?\)", "c.yaml", 6, 11)
    assert_problem(err, r"module 'm' is never instantiated", "m.yaml")


def test_relation_and_coupling_errors(tmp_path):
    err = errors_of(make_circuit(tmp_path, "ports: [a]\nunits: [{name: a}, {name: b}]\n", names=("A", "B"),
                                 circuit="""
        relations:
          pair: {roles: [left, right], pairs: [[A, C], [B, B]]}
        couplings:
          - {name: k1, relation: pairs, from: left, to: right, source: a, target: a}
          - {name: k2, relation: pair, from: lef, to: right, source: a, target: b}
          - {name: k3, relation: pair, both: true, source: a, target: a, gain: {A-D: 1}}
          - {name: k4, relation: pair, from: left, to: right, source: a, target: b}
        """))
    assert_problem(err, r"relation 'pair': no instance 'C'", "c.yaml", 9, 44)
    assert_problem(err, r"relation 'pair': a pair needs two different instances", "c.yaml", 9, 48)
    assert_problem(err, r"coupling 'k1': no relation 'pairs' \(did you mean 'pair'\?\)", "c.yaml", 11, 26)
    assert_problem(err, r"coupling 'k2': 'lef' is not a role of relation 'pair' \(did you mean 'left'\?\)",
                   "c.yaml", 12, 38)
    assert_problem(err, r"coupling 'k4': target 'b' is not a port of module 'm' \(add it to the module's ports\)",
                   "c.yaml", 14, 12)
    assert_problem(err, r"coupling 'k3': 'A-D' is not a pair of relation 'pair'", "c.yaml", 13, 73)


def test_param_that_is_both_local_and_global_is_an_error(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {k: 1}\nunits: [{name: a, iapp: k}]\n", circuit="params: {k: 2}\n"))
    assert_problem(err, r"'k' in module 'm' is also a global name", "m.yaml", 3, 13)


def test_set_of_an_unknown_global_param(tmp_path):
    from nwn_dsl import load_circuit

    path = make_circuit(tmp_path, "units: [{name: a}]\n", circuit="params: {gain: 2}\n")
    with pytest.raises(CircuitError, match=r"--set gainn: no global param 'gainn' \(did you mean 'gain'\?\)"):
        load_circuit(path, params={"gainn": 1.0})


def test_non_string_names_in_a_mapping_do_not_break_suggestions(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {1: 2}\nunits:\n  - {name: a, iapp: b}\n"))
    assert_problem(err, r"'1' is not a valid name", "m.yaml", 3)
    assert_problem(err, r"unit 'a' iapp: unknown name 'b'", "m.yaml", 5, 21)


def test_include_path_with_a_null_byte(tmp_path):
    err = errors_of(make_circuit(tmp_path, 'include: ["a\\0b"]\nunits: [{name: a}]\n'))
    assert_problem(err, r"include 'a\\x00b' is not a usable file path", "m.yaml", 3, 12)


def test_recordings_module_must_be_a_name(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units: [{name: a}]\n", circuit="recordings: {module: [m], x: a}\n"))
    assert_problem(err, r"recordings: 'module' is a module name", "c.yaml", 8)


@pytest.mark.parametrize("body, message", [
    ("units:\n  - {for: {i: 0..1000000000}, name: 'u{i}'}\n", r"'for' range '0\.\.1000000000' has 1000000001 values"),
    ("units:\n  - {for: {i: 0..999, j: 0..999}, name: 'u{i}.{j}'}\n", r"'for' expands to more than 100000 entries"),
    ("units:\n  - {name: code, kind: population, size: 1000000000, driver: 1}\n",
     r"field 'size': out of range; allowed: integers in \[1, 100000\]"),
])
def test_huge_expansions_are_rejected_quickly(tmp_path, body, message):
    import time

    start = time.perf_counter()
    err = errors_of(make_circuit(tmp_path, body))
    assert time.perf_counter() - start < 5
    assert_problem(err, message, "m.yaml", 4)


def test_a_value_of_the_wrong_type_is_one_problem_saying_what_the_field_takes(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units: [{name: a, init: [1]}, {name: int, cm: {int: 2}}]\n"))
    init = [p for p in err.problems if "field 'init'" in p.message]
    assert len(init) == 1 and "expected a number or a string (an expression or a name)" in init[0].message
    assert_problem(err, r"unit 'int': field 'cm': expected a number or a string", "m.yaml", 3)


def test_a_key_named_like_a_type_is_located(tmp_path):
    # pydantic's error paths mix type names ('int', 'str') with keys; a key of that name is still found.
    err = errors_of(make_circuit(tmp_path, "units: [{name: a}]\n", dynamics="{int: 0.001}"))
    assert_problem(err, r"dynamics: unknown key 'int'", "c.yaml", 3)


def test_a_very_long_name_is_cut_in_the_message_but_keeps_its_location_and_hint(tmp_path):
    name = "x" * 100_000
    err = errors_of(make_circuit(tmp_path, f"units: [{{name: a, sign: inhibitory, twin_of: {name}}}]\n"))
    assert_problem(err, r"unit 'a': twin_of 'x+\.\.\.x+' is not a unit of this module \(\d+ characters\)", "m.yaml", 3)
    assert all(len(p.message) < 1000 for p in err.problems)


@pytest.mark.parametrize("text, outcome", [
    ("\ufeffnwn: 1\nmodule: m\nunits: [{name: a}]\n", 1),                       # a BOM at the start is allowed
    ("nwn: 1\nmodule: m\nunits: [{name: a},\ufeff {name: b}]\n", (3, 21)),      # ... not inside a line
    ("nwn: 1\r\nmodule: m\r\nunits:\r\n  - {name: a}\r\n  - {name: b}\r\n", 2),  # CRLF line ends
    ("nwn: 1\rmodule: m\runits:\r  - {name: a}\r", 1),                           # lone CRs
    ("nwn: 1\nmodule: m\nunits: [{name: a}]\u2028", 1),                          # a Unicode line separator
    ("nwn: 1\nmodule: m\nunits:\n\t- {name: a}\n", (4, 1)),                      # a tab as indentation
    ("nwn: 1\nmodule: m\nunits: [{name:\ta}]\n", 1),                             # a tab as a separator
    ("nwn: 1\nmodule: m\nunits: [{name: a\x07}]\n", (3, 17)),                   # a control character
    ("nwn: 1\nmodule: m\nunits: [{name: é}]\n", (3, 16)),                        # a non-ASCII name
    ("nwn: 1\nmodule: m\nunits: [" + ", ".join(f"{{name: u{i}}}" for i in range(3000)) + "]\n", 3000),
    ("", (1, 1)), ("\n\n", (1, 1)), ("# a comment\n", (1, 1)), ("---\n...\n", (2, 1)),
])
def test_text_level_mutations_of_the_fuzzer_compile_or_are_located(tmp_path, text, outcome):
    path = make_circuit(tmp_path, "")
    (tmp_path / "m.yaml").write_text(text, encoding="utf-8", newline="")
    if isinstance(outcome, int):
        assert compile_circuit(path).n_units == outcome
    else:
        err = errors_of(path)
        assert (err.problems[0].location.line, err.problems[0].location.column) == outcome, str(err)
        assert err.problems[0].location.file.endswith("m.yaml")
