"""``export_circuit``: a compiled circuit as NeuroML2/LEMS files in a folder.

The spec names the run (an :class:`~nwn.run.settings.RunSpec`: circuit, overlays,
parameters, run settings), the folder and the options; the result records what was written.
:mod:`nwn.cli.export` is the command line over it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from nwn.errors import UsageError
from nwn.run.settings import RunSpec
from nwn_dsl.compiler import CompiledCircuit
from nwn_dsl.errors import Location

from .coverage import unsupported
from .folder import check_folder, write_folder
from .inputs import InputPlan, plan_inputs
from .lems import component_types, nml_id
from .neuroml import Naming, components_document, network_document, simulation_document
from .notes import readme, unsupported_markdown
from .program import build_program, outside_reads, part_units

__all__ = ["FORMATS", "RECORD_ALL", "UNITS_SCHEMA", "ExportResult", "ExportSpec", "export_circuit"]

#: The formats ``nwn export`` writes.
FORMATS = ("neuroml",)
#: ``record`` value: every exported unit.
RECORD_ALL = "all"
UNITS_SCHEMA = "nwn.export.neuroml.units/1"
_HERE = Location("nwn export")


@dataclass(frozen=True)
class ExportSpec:
    """What to export and where.

    Attributes
    ----------
    config : RunSpec
        The circuit, overlays, parameters and run settings (as for ``nwn run``).
    out : Path
        The export folder (refused if it exists and is not an nwn export).
    format : str
        One of :data:`FORMATS`.
    instances : tuple of str
        Export only these instances and the global units; the part must not read units outside
        it (a part of a coupled circuit is refused, naming the reads that cross).
    record : tuple of str
        Units the LEMS simulation records: ``()`` for the units the circuit's recordings read
        (all units if it has none), ``("all",)`` for every exported unit, or unit names.
    force : bool
        Replace an earlier export at ``out``.
    """

    config: RunSpec
    out: Path | None = None
    format: str = "neuroml"
    instances: tuple[str, ...] = ()
    record: tuple[str, ...] = ()
    force: bool = False


@dataclass(frozen=True)
class ExportResult:
    """What an export wrote.

    Attributes
    ----------
    folder : Path
        The export folder.
    files : dict
        File name → size in bytes.
    lems_file, output_file, units_file : str
        The LEMS simulation file, the data file jNeuroML writes when it runs it, and the map of
        units to NeuroML ids and output columns.
    content_hash : str
        The compiled circuit's hash.
    units, types, projections, connections : int
        Exported units, distinct ComponentTypes, continuous projections and connections.
    micro_steps : int
        LEMS steps per nwn step.
    steps : int
        nwn steps the simulation runs.
    recorded : tuple of str
        The units the simulation records, in column order.
    unsupported : tuple of str
        Constructs of the language without an exact LEMS form (UNSUPPORTED.md).
    """

    folder: Path
    files: dict[str, int]
    lems_file: str
    output_file: str
    units_file: str
    content_hash: str
    units: int
    types: int
    projections: int
    connections: int
    micro_steps: int
    steps: int
    dt: float
    recorded: tuple[str, ...]
    unsupported: tuple[str, ...] = field(default=())


def _recorded(c: CompiledCircuit, units: list[str], record: tuple[str, ...]) -> list[str]:
    inside = set(units)
    if record == (RECORD_ALL,):
        return units
    if record:
        unknown = [u for u in record if u not in inside]
        if unknown:
            raise UsageError(f"--record: no exported unit {', '.join(unknown[:5])}", _HERE)
        return list(dict.fromkeys(record))
    from simulate.runner import recording_plan

    _, needed = recording_plan(c)
    chosen = [u for u in needed if u in inside]
    return chosen or units


def _part(c: CompiledCircuit, program, instances: tuple[str, ...]) -> list[str]:
    if not instances:
        return list(c.names)
    known = list(c.graph.graph["instances"])
    unknown = [i for i in instances if i not in known]
    if unknown:
        raise UsageError(f"--instances: no instance {', '.join(unknown)} (instances: {', '.join(known)})", _HERE)
    units = part_units(c, instances)
    crossing = outside_reads(program, units)
    if crossing:
        unit, outside = next(iter(crossing.items()))
        raise UsageError(f"--instances {','.join(instances)}: the part is not closed: {len(crossing)} of its units "
                           f"read units outside it (e.g. {unit} reads {', '.join(outside[:3])}); remove the couplings "
                           "with an overlay, or export more instances", _HERE)
    return units


def _input_ops(plan: InputPlan, c: CompiledCircuit) -> dict[str, list[tuple[int, float]]]:
    """Inputs written at tick starts: those whose value changes, and those a statement writes."""
    written = {a.target for s in c.graph.graph["statements"] for a in s.actions if a.kind == "set"}
    return {u: v for u, v in plan.changes.items() if len(v) > 1 or u in written}


def export_circuit(spec: ExportSpec) -> ExportResult:
    """Write the NeuroML2/LEMS export of ``spec.config``'s circuit into ``spec.out``.

    Parameters
    ----------
    spec : ExportSpec
        Circuit, settings, folder and options.

    Returns
    -------
    ExportResult
        The files written and the sizes of the model.

    Raises
    ------
    CircuitError
        Bad input: the circuit, its settings, an unknown instance or unit, a part that is not
        closed, an output folder nwn may not write.

    Examples
    --------
    >>> from nwn.run.settings import RunSpec, default_circuit
    >>> spec = ExportSpec(RunSpec(default_circuit()), Path("nml"))  # doctest: +SKIP
    >>> export_circuit(spec).files["hexapod.net.nml"] > 0  # doctest: +SKIP
    True
    """
    if spec.format not in FORMATS:
        raise UsageError(f"--format {spec.format}: nwn exports {', '.join(FORMATS)}", _HERE)
    if spec.out is None:
        raise UsageError("--out: name the export folder", _HERE)
    check_folder(spec.out, spec.force)
    c, plan = plan_inputs(spec.config)
    program = build_program(c, _input_ops(plan, c))
    units = _part(c, program, tuple(spec.instances))
    recorded = _recorded(c, units, tuple(spec.record))
    types = component_types(c, program, units, plan.constant())
    naming = Naming.of(units)
    name = nml_id(c.name)
    steps = plan.ticks * c.steps_per_tick
    files_of = {"types": f"{name}.types.xml", "components": f"{name}.components.xml", "network": f"{name}.net.nml",
                "lems": f"LEMS_{name}.xml", "units": f"{name}.units.json", "data": f"{name}.v.dat"}
    description = c.graph.graph.get("description") or f"nwn circuit {c.name}"
    network, projections, connections = network_document(c, name, units, types.components, naming, description)
    texts = {
        files_of["types"]: types.text,
        files_of["components"]: components_document(c.name, files_of["types"], units, types.components, naming),
        files_of["network"]: network,
        files_of["lems"]: simulation_document(c.name, [files_of["types"], files_of["components"], files_of["network"]],
                                              f"{name}_network", steps, c.dt, program.micro_steps, recorded, naming,
                                              files_of["data"]),
    }
    units_map = {"schema": UNITS_SCHEMA, "circuit": c.name, "content_hash": c.content_hash(),
                 "micro_steps": program.micro_steps, "dt": c.dt, "steps_per_tick": c.steps_per_tick, "steps": steps,
                 "output_file": files_of["data"], "columns": recorded,
                 "units": {u: {"population": naming.population[u], "cell": naming.cell[u],
                               "type": types.components[u].type_name, "path": naming.path(u),
                               "instance": c.graph.nodes[u].get("instance", ""),
                               "group": c.graph.nodes[u].get("group", "")} for u in units}}
    texts[files_of["units"]] = json.dumps(units_map, separators=(",", ":")) + "\n"
    texts["UNSUPPORTED.md"] = unsupported_markdown()
    described = {files_of["lems"]: "LEMS simulation: includes the rest, runs the network, records the units",
                 files_of["network"]: "NeuroML network: one population per unit, continuous projections",
                 files_of["components"]: "LEMS components: one per unit, and the ends of the connections",
                 files_of["types"]: "LEMS ComponentTypes: one per unit kind, one per distinct per-step program",
                 files_of["units"]: "map of nwn unit names to NeuroML ids, types and output columns",
                 "UNSUPPORTED.md": "what of the language has no exact LEMS form, and why",
                 "nwn-export.json": "marker: this folder is an nwn export"}
    version = _version("nwn-toolkit")
    texts["README.md"] = readme(
        name=c.name, description=description, circuit=str(spec.config.circuit),
        overlays=[str(o) for o in spec.config.overlays], params=dict(spec.config.params),
        experiment=spec.config.experiment, content_hash=c.content_hash(), settings=plan.settings,
        instances=list(spec.instances), held_body=plan.body if plan.held_from_body else None, files=described,
        lems_file=files_of["lems"], output_file=files_of["data"], micro_steps=program.micro_steps, dt=c.dt,
        steps=steps, units=len(units), connections=connections, recorded=len(recorded), version=version)
    marker = {"format": spec.format, "circuit": c.name, "content_hash": c.content_hash(), "nwn": version}
    folder = write_folder(spec.out, texts, marker, force=spec.force)
    sizes = {f: (folder / f).stat().st_size for f in sorted(p.name for p in folder.iterdir())}
    return ExportResult(folder, sizes, files_of["lems"], files_of["data"], files_of["units"], c.content_hash(),
                        len(units), len({t.type_name for t in types.components.values()}), projections, connections,
                        program.micro_steps, steps, c.dt, tuple(recorded), tuple(unsupported()))


def _version(distribution: str) -> str:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "unknown"


def load_units(folder: str | Path, units_file: str) -> dict:
    """The units file of an export (its map of units to ids and output columns)."""
    return json.loads((Path(folder) / units_file).read_text(encoding="utf-8"))
