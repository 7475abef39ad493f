"""``nwn export --format neuroml``: every construct accounted for, valid files, exact in jNeuroML.

The jNeuroML tests need ``java`` and pyNeuroML (extra ``neuroml``): a clone without them skips
them with the reason; with ``CI`` set they fail instead (``.ci/run`` installs Java). The
cross-check of neuroWalknet runs one leg of ``knebel_all`` (the legs decoupled, so that one leg is
a closed network of 270 units) for 2 s: jNeuroML needs about 22 s of CPU for it, the whole
hexapod about ten times as much (docs/interchange.md).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from nwn_testing import error_line

from nwn.export import RECORD_ALL, ExportSpec, crosscheck, export_circuit, validate_export
from nwn.export.coverage import APPROXIMATE, COVERAGE, NOT_EXPORTED
from nwn.export.crosscheck import check_export
from nwn.export.folder import MARKER, write_folder
from nwn.export.lems import kinds_without_type
from nwn.export.program import build_program
from nwn.run.settings import RunSpec
from nwn_dsl import expr as ex
from nwn_dsl import kinds, loader, model, run_block, schema
from nwn_dsl.bytecode import BINARY_OPS, STORE_OPS, UNARY_OPS
from nwn_dsl.cache import compile_cached
from nwn_dsl.errors import CircuitError

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data" / "export"
ALL_CONSTRUCTS = DATA / "all_constructs" / "c.yaml"
DECOUPLED = DATA / "decoupled_legs.yaml"
HEXAPOD = REPO / "circuits" / "neurowalknet" / "hexapod.yaml"
KNEBEL_ALL = REPO / "circuits" / "neurowalknet" / "experiments" / "knebel_all.yaml"


def _jneuroml_missing() -> str | None:
    if shutil.which("java") is None:
        return "java is not installed (Debian: apt-get install default-jre-headless)"
    try:
        import pyneuroml  # noqa: F401
    except ImportError:
        return "pyNeuroML is not installed (pip install 'nwn-toolkit[neuroml]')"
    return None


@pytest.fixture
def jneuroml() -> None:
    """Skip without java or pyNeuroML, but fail on CI, which must run these tests."""
    reason = _jneuroml_missing()
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"CI runs the jNeuroML tests: {reason}")
        pytest.skip(reason)


@pytest.fixture(scope="module")
def hexapod_export(tmp_path_factory):
    return export_circuit(ExportSpec(RunSpec(HEXAPOD), tmp_path_factory.mktemp("hexapod") / "nml"))


def language_constructs() -> list[str]:
    """Every construct of the language, named from its own registries."""
    fields = {"unit": schema.UnitSpec, "bandpass": schema.Bandpass, "condition": schema.ConditionSpec,
              "injection": schema.InjectionSpec, "coupling": schema.CouplingSpec, "relation": schema.RelationSpec,
              "instances": schema.InstancesSpec, "output": schema.OutputSpec, "dynamics": schema.DynamicsSpec}
    found = [f"{prefix}.{name}" for prefix, spec in fields.items() for name in spec.model_fields]
    found += [f"kind:{k}" for k in kinds.UNIT_KINDS] + [f"phase:{p}" for p in kinds.CONDITION_PHASES]
    found += [f"action:{a}" for a in STORE_OPS] + [f"function:{f}" for f in ex.FUNCTIONS]
    found += [f"operator:{op}" for op in [*BINARY_OPS, *UNARY_OPS]] + [f"builtin:{b}" for b in model.BUILTINS]
    found += [f"document:{k}" for k in sorted(loader.CIRCUIT_KEYS | loader.MODULE_KEYS | loader.OVERLAY_KEYS)]
    found += [f"run:{k}" for k in run_block.RUN_KEYS]
    return found


# ----------------------------------------------------------------------------- coverage


def test_every_construct_of_the_language_is_exported_or_listed_in_unsupported(hexapod_export) -> None:
    missing = [key for key in language_constructs() if key not in COVERAGE]
    assert not missing, f"constructs of the language with no line in nwn/export/coverage.py: {missing}"
    text = (hexapod_export.folder / "UNSUPPORTED.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^\| `([^`]+)` \|", text, re.M))
    gaps = {key for key, entry in COVERAGE.items() if entry.status in (NOT_EXPORTED, APPROXIMATE)}
    assert listed == gaps, f"UNSUPPORTED.md lists {sorted(listed ^ gaps)} wrongly"
    assert kinds_without_type() == []
    types = (hexapod_export.folder / "hexapod.types.xml").read_text(encoding="utf-8")
    assert all(f'<ComponentType name="nwn_{k}"' in types for k in kinds.UNIT_KINDS)


def test_the_test_circuit_uses_every_construct_that_exports() -> None:
    """So that its cross-check below exercises every kind, phase, action, function and operator."""
    c = compile_cached(ALL_CONSTRUCTS)
    statements = c.graph.graph["statements"]
    nodes = [s.when for s in statements if s.when is not None] + [a.value for s in statements for a in s.actions]
    nodes += [d["weight_expr"] for _, _, d in c.graph.edges(data=True) if d.get("modulated")]
    used: set[str] = set()
    for node in nodes:
        stack = [node]
        while stack:
            n = stack.pop()
            if isinstance(n, ex.Binary):
                used.add(n.op)
                stack += [n.left, n.right]
            elif isinstance(n, ex.Unary):
                used.add(n.op)
                stack.append(n.operand)
            elif isinstance(n, ex.Call):
                used.add(n.func)
                stack += list(n.args)
            elif isinstance(n, ex.Name) and n.id in model.BUILTINS:
                used.add(n.id)
    assert set(BINARY_OPS) | set(UNARY_OPS) | set(ex.FUNCTIONS) | set(model.BUILTINS) <= used
    assert {c.graph.nodes[n]["kind"] for n in c.names} == set(kinds.UNIT_KINDS)
    assert {s.phase for s in statements} >= set(kinds.CONDITION_PHASES)
    assert {a.kind for s in statements for a in s.actions} >= {"set", "iapp", "scale"}
    assert len(c.dyn_names) >= 2 and len(c.inj_names) >= 2 and c.reset_units.size > 0
    assert any(c.graph.nodes[n].get("twin_of") for n in c.names)


@pytest.mark.parametrize("circuit, overlays", [(HEXAPOD, [KNEBEL_ALL]), (ALL_CONSTRUCTS, [])])
def test_every_read_sees_the_writes_before_it_and_none_after(circuit, overlays) -> None:
    """The schedule's rule (nwn/export/program.py), checked on the scheduled step itself.

    A read of another unit's value must come after every write of that value earlier in the
    step (in program order; a simultaneous group reads before it writes) and before every later
    one; never in the same micro-step, since jLEMS's order of updates is not known.
    """
    program = build_program(compile_cached(circuit, overlays))
    writes: dict[tuple[str, str], list[tuple[int, int]]] = {}
    for op in program.ops:
        for w in op.writes:
            writes.setdefault((op.unit, w), []).append((op.group, op.step))
    wrong = []
    for op in program.ops:
        for r in op.reads:
            if r.unit == op.unit:
                continue
            for group, step in writes.get((r.unit, r.var), []):
                before = group < op.group
                if (before and not step < op.step) or (not before and not step > op.step):
                    wrong.append((op.unit, op.kind, op.step, r, group, step))
    assert not wrong, wrong[:5]
    assert 2 <= program.micro_steps <= 12


# ----------------------------------------------------------------------------- jNeuroML


def test_every_construct_runs_exactly_in_jneuroml(jneuroml) -> None:
    check = crosscheck(ExportSpec(RunSpec(ALL_CONSTRUCTS)))
    print(check.summary())
    assert check.passed, check.summary()
    assert check.steps == 300 and check.export.units == 37


def test_one_leg_of_knebel_all_equals_nwn_unit_by_unit_for_two_seconds(jneuroml, tmp_path) -> None:
    config = RunSpec(HEXAPOD, overlays=[KNEBEL_ALL, DECOUPLED], duration=2.0)
    check = crosscheck(ExportSpec(config, tmp_path / "fl", instances=("FL",)))
    print(check.summary())
    assert check.passed, check.summary()
    assert check.steps == 2000 and check.export.units == 270
    assert {"motivation", "alpha_pro", "ring_net", "swing_stance"} <= set(check.by_group)


def test_the_crosscheck_fails_when_the_export_differs_from_nwn(jneuroml, tmp_path) -> None:
    spec = ExportSpec(RunSpec(ALL_CONSTRUCTS), tmp_path / "x", record=(RECORD_ALL,))
    result = export_circuit(spec)
    components = result.folder / "sink.components.xml"
    text = components.read_text(encoding="utf-8")
    changed = re.sub(r'(id="cell_FL_a" [^>]*cm=")3(")', r"\g<1>3.0001\g<2>", text)
    assert changed != text
    components.write_text(changed, encoding="utf-8")
    check = check_export(spec, result)
    assert not check.passed and check.max_difference > 1e-6, check.summary()


def test_the_hexapod_export_passes_validation(jneuroml, hexapod_export) -> None:
    v = validate_export(hexapod_export)
    print(v.summary())
    assert v.schema_valid and v.lems_loads, v.messages[-2000:]
    # The one content test a custom cell type cannot pass (nwn/export/validate.py), nothing else.
    assert v.pynml_valid or v.only_custom_components, v.failures[:5]
    assert v.passed


# ----------------------------------------------------------------------------- the folder and the CLI


def nwn(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def test_cli_writes_an_export_and_replaces_only_its_own(tmp_path) -> None:
    out = tmp_path / "nml"
    proc = nwn("export", str(ALL_CONSTRUCTS), "--format", "neuroml", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "wrote" in proc.stdout and (out / "LEMS_sink.xml").is_file() and (out / "README.md").is_file()
    marker = json.loads((out / MARKER).read_text(encoding="utf-8"))
    assert marker["written_by"] == "nwn export" and "LEMS_sink.xml" in marker["files"]
    error_line(nwn("export", str(ALL_CONSTRUCTS), "--format", "neuroml", "--out", str(out)), "--force")
    (out / "note.txt").write_text("mine")
    error_line(nwn("export", str(ALL_CONSTRUCTS), "--format", "neuroml", "--out", str(out), "--force"), "note.txt")
    assert (out / "note.txt").read_text() == "mine"
    (out / "note.txt").unlink()
    assert nwn("export", str(ALL_CONSTRUCTS), "--format", "neuroml", "--out", str(out), "--force").returncode == 0
    assert (out / MARKER).is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nml"]


def test_cli_refuses_a_folder_nwn_did_not_write_and_a_bad_format(tmp_path) -> None:
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "data.txt").write_text("keep")
    error_line(nwn("export", str(ALL_CONSTRUCTS), "--format", "neuroml", "--out", str(foreign), "--force"),
                   "not an nwn export")
    assert (foreign / "data.txt").read_text() == "keep" and len(list(foreign.iterdir())) == 1
    error_line(nwn("export", str(ALL_CONSTRUCTS), "--format", "sbml", "--out", str(tmp_path / "x")),
                   "--format sbml", "neuroml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


@pytest.mark.parametrize("options, message", [
    ({"instances": ("XX",)}, "no instance XX"),
    ({"record": ("FL.nothing",)}, "--record: no exported unit FL.nothing"),
    ({"format": "sbml"}, "--format sbml"),
])
def test_bad_options_are_input_errors_and_write_nothing(tmp_path, options, message) -> None:
    with pytest.raises(CircuitError, match=re.escape(message)):
        export_circuit(ExportSpec(RunSpec(ALL_CONSTRUCTS), tmp_path / "x", **options))
    (tmp_path / "file").write_text("x")
    with pytest.raises(CircuitError, match="not a folder"):
        export_circuit(ExportSpec(RunSpec(ALL_CONSTRUCTS), tmp_path / "file"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_a_part_that_reads_outside_itself_is_refused() -> None:
    config = RunSpec(HEXAPOD, overlays=[KNEBEL_ALL])
    with pytest.raises(CircuitError, match="not closed"):
        export_circuit(ExportSpec(config, Path("never-written"), instances=("FL",)))
    assert not Path("never-written").exists()


def test_a_full_disk_leaves_no_export_behind(mount) -> None:
    folder = mount("size=16k")
    with pytest.raises(OSError, match="No space left"):
        export_circuit(ExportSpec(RunSpec(ALL_CONSTRUCTS), folder / "nml"))
    assert not any(folder.iterdir()), list(folder.iterdir())


def test_a_failed_replacement_keeps_the_earlier_export(tmp_path) -> None:
    target = write_folder(tmp_path / "x", {"a.txt": "old"}, {"format": "neuroml"})
    with pytest.raises(UnicodeEncodeError):
        write_folder(target, {"a.txt": "new", "b.txt": "\ud800"}, {"format": "neuroml"}, force=True)
    assert (target / "a.txt").read_text() == "old" and not (target / "b.txt").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x"]
