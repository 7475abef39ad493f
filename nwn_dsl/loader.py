"""Reading circuit files: documents, includes and the merge of module parts.

The result is a :class:`~nwn_dsl.raw.RawCircuit` of plain items that remember their
source. Overlays are applied to it (:mod:`nwn_dsl.overlay`) before validation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .errors import CircuitError, Location, ProblemList, display_path, suggest
from .inputs import input_file_problem
from .library import find_root
from .raw import (
    Item,
    RawCircuit,
    RawModule,
    RawSynapse,
    Source,
    Value,
    expand_templates,
    parse_synapse_key,
    synapse_key,
)
from .run_block import merge_run_block
from .yamlio import LocatedDocument, load_yaml

__all__ = [
    "CIRCUIT_KEYS", "FORMAT_VERSION", "MODULE_KEYS", "OVERLAY_KEYS", "add_items", "add_synapses", "add_values",
    "load_raw_circuit", "merge_circuit_part", "merge_module_part", "read_document",
]

FORMAT_VERSION = 1

CIRCUIT_KEYS = {"nwn", "circuit", "description", "include", "dynamics", "params", "units", "aliases", "conditions",
                "outputs", "instances", "relations", "couplings", "recordings", "run"}
MODULE_KEYS = {"nwn", "module", "description", "include", "params", "ports", "units", "synapses", "aliases",
               "conditions", "injections", "outputs"}
OVERLAY_KEYS = {"nwn", "overlay", "description", "params", "add_params", "dynamics", "instances", "units", "aliases",
                "conditions", "outputs", "modules", "couplings", "relations", "recordings", "run"}


def read_document(path: Path) -> tuple[LocatedDocument, str]:
    """Read a document and tell its kind.

    Parameters
    ----------
    path : pathlib.Path

    Returns
    -------
    (LocatedDocument, str)
        The document and ``"circuit"``, ``"module"`` or ``"overlay"``.

    Raises
    ------
    CircuitError
        Unreadable, not a mapping, without ``nwn: 1``, or of no known kind.
    """
    doc = load_yaml(path)
    data = doc.data
    if not isinstance(data, dict):
        raise CircuitError("a circuit document is a mapping with 'nwn: 1' and one of circuit/module/overlay",
                           doc.locate(()))
    if "nwn" not in data:
        raise CircuitError("missing 'nwn: 1' at the top of the document (the format version)", doc.locate(()))
    if data["nwn"] != FORMAT_VERSION or isinstance(data["nwn"], bool):
        raise CircuitError(f"unsupported format version nwn: {data['nwn']!r}; this nwn reads version 1",
                           doc.locate(("nwn",)))
    kinds = [k for k in ("circuit", "module", "overlay") if k in data]
    if len(kinds) != 1:
        raise CircuitError("a document declares exactly one of 'circuit: NAME', 'module: NAME' or 'overlay: NAME'",
                           doc.locate(()))
    kind = kinds[0]
    allowed = {"circuit": CIRCUIT_KEYS, "module": MODULE_KEYS, "overlay": OVERLAY_KEYS}[kind]
    problems = ProblemList()
    for key in data:
        if key not in allowed:
            problems.add(doc.locate((key, "<key>")),
                         f"unknown key '{key}' in a {kind} document{suggest(str(key), allowed)}")
    if not isinstance(data[kind], str) or not data[kind]:
        problems.add(doc.locate((kind,)), f"'{kind}' must be a non-empty name")
    problems.raise_if_any()
    return doc, kind


def _expect(value: Any, typ: type | tuple, what: str, loc: Location) -> Any:
    if not isinstance(value, typ) or isinstance(value, bool) and typ is not bool:
        tname = {dict: "a mapping", list: "a list", str: "a string"}.get(typ, str(typ))
        raise CircuitError(f"{what} must be {tname}", loc)
    return value


def _add_named(target: dict, item: Item, kind: str, problems: ProblemList) -> None:
    name = item.data.get("name") if isinstance(item.data, dict) else None
    if not isinstance(name, str) or not name:
        problems.add(item.locate(), f"every {kind} needs a 'name'")
        return
    if name in target:
        problems.add(item.locate("name"),
                     f"{kind} '{name}' is declared twice (first at {target[name].locate('name')})")
        return
    target[name] = item


def add_items(target: dict, entries: Any, source: Source, kind: str, problems: ProblemList) -> None:
    """Add a YAML list of named entries (templates expanded) to ``target``.

    Parameters
    ----------
    target : dict of str to Item
    entries : object
        The list as read.
    source : Source
    kind : str
        For messages (``"unit"``).

    problems : ProblemList
        Problems are added here, located; nothing is raised.
    """
    if entries is None:
        return
    _expect(entries, list, f"'{source.path[-1]}'", source.locate())
    for entry, src in expand_templates(entries, source):
        if not isinstance(entry, dict):
            problems.add(src.locate(), f"each {kind} is a mapping with a 'name'")
            continue
        _add_named(target, Item(dict(entry), src), kind, problems)


def add_synapses(target: dict[str, RawSynapse], entries: Any, source: Source, problems: ProblemList) -> None:
    """Add synapses written as a mapping ``PRE -> POST: w`` or a list of such mappings.

    Parameters
    ----------
    target : dict of str to RawSynapse
    entries : object
    source : Source

    problems : ProblemList
        Problems are added here, located; nothing is raised.
    """
    if entries is None:
        return
    if isinstance(entries, dict):
        entries = [entries]
        source_list = [(entries[0], source)]
    else:
        _expect(entries, list, "'synapses'", source.locate())
        source_list = expand_templates(entries, source)
    for block, src in source_list:
        if not isinstance(block, dict):
            problems.add(src.locate(), "synapses are written as 'PRE -> POST: weight' mappings")
            continue
        for key, weight in block.items():
            loc = src.locate(key, "<key>")
            try:
                pre, post, sign = parse_synapse_key(key, loc)
            except CircuitError as exc:
                problems.problems.extend(exc.problems)
                continue
            syn = RawSynapse(pre, post, sign, weight, src.child(key))
            if syn.key in target:
                problems.add(loc, f"synapse '{syn.key}' is declared twice (first at {target[syn.key].locate()})")
                continue
            opposite = synapse_key(pre, post, "inhibitory" if sign == "excitatory" else "excitatory")
            if opposite in target:
                problems.add(loc, f"synapse '{syn.key}' contradicts '{opposite}' (at {target[opposite].locate()}): "
                                  "a pair of units has one synapse")
                continue
            target[syn.key] = syn


def add_values(target: dict[str, Value], entries: Any, source: Source, what: str, problems: ProblemList) -> None:
    """Add a mapping of names to values (params, aliases).

    Parameters
    ----------
    target : dict of str to Value
    entries : object
    source : Source
    what : str
        For messages.

    problems : ProblemList
        Problems are added here, located; nothing is raised.
    """
    if entries is None:
        return
    _expect(entries, dict, f"'{what}'", source.locate())
    for key, value in entries.items():
        if key in target:
            problems.add(source.locate(key, "<key>"),
                         f"{what[:-1] if what.endswith('s') else what} '{key}' is declared twice "
                         f"(first at {target[key].locate()})")
            continue
        if isinstance(value, dict) and what == "params":
            extra = set(value) - {"value", "doc"}
            if "value" not in value or extra:
                problems.add(source.locate(key), f"param '{key}': write a value, or {{value: ..., doc: ...}}")
                continue
            target[key] = Value(value["value"], source.child(key, "value"))
        else:
            target[key] = Value(value, source.child(key))


def merge_module_part(module: RawModule, data: dict, doc: LocatedDocument, problems: ProblemList) -> None:
    """Merge one module document (or part) into ``module``; a name defined twice is a problem.

    Parameters
    ----------
    module : RawModule
    data : dict
    doc : LocatedDocument

    problems : ProblemList
        Problems are added here, located; nothing is raised.
    """
    root = Source(doc, ())
    if module.source is None:
        module.source = root.child("module")
    if data.get("description") and not module.description:
        module.description = str(data["description"])
    add_values(module.params, data.get("params"), root.child("params"), "params", problems)
    add_values(module.aliases, data.get("aliases"), root.child("aliases"), "aliases", problems)
    ports = data.get("ports")
    if ports is not None:
        _expect(ports, list, "'ports'", root.locate("ports"))
        for i, port in enumerate(ports):
            if not isinstance(port, str):
                problems.add(root.locate("ports", i), "a port is a unit name")
            elif port in module.ports:
                problems.add(root.locate("ports", i), f"port '{port}' is listed twice")
            else:
                module.ports[port] = Value(port, root.child("ports", i))
    add_items(module.units, data.get("units"), root.child("units"), "unit", problems)
    add_synapses(module.synapses, data.get("synapses"), root.child("synapses"), problems)
    add_items(module.conditions, data.get("conditions"), root.child("conditions"), "condition", problems)
    add_items(module.injections, data.get("injections"), root.child("injections"), "injection", problems)
    add_items(module.outputs, data.get("outputs"), root.child("outputs"), "output", problems)


def merge_circuit_part(circuit: RawCircuit, data: dict, doc: LocatedDocument, problems: ProblemList) -> None:
    """Merge one circuit document (or part) into ``circuit``: its global units, instances, relations, couplings, ...

    Parameters
    ----------
    circuit : RawCircuit
    data : dict
    doc : LocatedDocument

    problems : ProblemList
        Problems are added here, located; nothing is raised.
    """
    root = Source(doc, ())
    merge_module_part(circuit.scope, {k: v for k, v in data.items() if k in MODULE_KEYS}, doc, problems)
    if data.get("description") and not circuit.description:
        circuit.description = str(data["description"])
    if "dynamics" in data:
        if circuit.dynamics is not None:
            problems.add(root.locate("dynamics", "<key>"),
                         f"'dynamics' is declared twice (first at {circuit.dynamics.locate()})")
        else:
            _expect(data["dynamics"], dict, "'dynamics'", root.locate("dynamics"))
            circuit.dynamics = Item(dict(data["dynamics"]), root.child("dynamics"))
    if "instances" in data:
        blocks = data["instances"]
        if isinstance(blocks, dict):
            circuit.instances.append(Item(dict(blocks), root.child("instances")))
        else:
            _expect(blocks, list, "'instances'", root.locate("instances"))
            for i, block in enumerate(blocks):
                _expect(block, dict, "an instances block", root.locate("instances", i))
                circuit.instances.append(Item(dict(block), root.child("instances", i)))
    if "relations" in data:
        rels = _expect(data["relations"], dict, "'relations'", root.locate("relations"))
        for name, rel in rels.items():
            if name in circuit.relations:
                problems.add(root.locate("relations", name, "<key>"), f"relation '{name}' is declared twice")
                continue
            _expect(rel, dict, f"relation '{name}'", root.locate("relations", name))
            circuit.relations[name] = Item(dict(rel), root.child("relations", name))
    add_items(circuit.couplings, data.get("couplings"), root.child("couplings"), "coupling", problems)
    if "recordings" in data:
        if circuit.recordings is not None:
            problems.add(root.locate("recordings", "<key>"), "'recordings' is declared twice")
        else:
            _expect(data["recordings"], dict, "'recordings'", root.locate("recordings"))
            circuit.recordings = Item(dict(data["recordings"]), root.child("recordings"))
    merge_run_block(circuit, data.get("run"), root.child("run"), problems)


def load_raw_circuit(path: str | Path) -> RawCircuit:
    """Read a top-level circuit file and everything it includes, unvalidated.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    RawCircuit

    Raises
    ------
    CircuitError
        Every problem of every file (missing includes, include cycles, bad keys), located.
    """
    path = Path(path)
    doc, kind = read_document(path)
    root_dir = find_root(path)
    if kind != "circuit":
        raise CircuitError(f"{display_path(path)} is a {kind} document; give the circuit file "
                           "(the one with 'circuit: NAME')", doc.locate((kind,)))
    circuit = RawCircuit(name=doc.data["circuit"], source=Source(doc, ("circuit",)), root=root_dir)
    problems = ProblemList()
    _load_into(circuit, path.resolve(), doc, kind, root_dir, [], problems)
    problems.raise_if_any()
    return circuit


def _load_into(circuit: RawCircuit, path: Path, doc: LocatedDocument, kind: str, root_dir: Path,
               stack: list[Path], problems: ProblemList) -> None:
    circuit.files.append(str(path))
    stack = stack + [path]
    data = doc.data
    if kind == "circuit":
        merge_circuit_part(circuit, data, doc, problems)
    elif kind == "module":
        module = circuit.modules.setdefault(data["module"], RawModule(data["module"]))
        merge_module_part(module, data, doc, problems)
    includes = data.get("include")
    if includes is None:
        return
    if isinstance(includes, str):
        includes = [includes]
    _expect(includes, list, "'include'", doc.locate(("include",)))
    for i, inc in enumerate(includes):
        loc = doc.locate(("include", i))
        if not isinstance(inc, str):
            problems.add(loc, "an include is a file path relative to this file")
            continue
        try:
            target = (path.parent / inc).resolve()
            target.is_file()
        except RuntimeError:  # Path.resolve of a symbolic link loop (Python < 3.13)
            problems.add(loc, f"include '{inc}': {input_file_problem(path.parent / inc)}")
            continue
        except (ValueError, OSError) as exc:
            problems.add(loc, f"include {inc!r} is not a usable file path ({exc})")
            continue
        if root_dir not in target.parents and target != root_dir:
            problems.add(loc, f"include '{inc}' points outside the circuits root {display_path(root_dir)}")
            continue
        if target in stack:
            problems.add(loc, f"include '{inc}' forms a cycle ({' -> '.join(p.name for p in stack + [target])})")
            continue
        if str(target) in circuit.files:
            problems.add(loc, f"'{inc}' is included twice")
            continue
        problem = input_file_problem(target)
        if problem is not None:
            problems.add(loc, f"included file '{inc}' not found (looked at {display_path(target)})" if problem.missing
                         else f"include '{inc}': {problem}")
            continue
        try:
            sub_doc, sub_kind = read_document(target)
        except CircuitError as exc:
            problems.problems.extend(exc.problems)
            continue
        if sub_kind == "overlay":
            problems.add(loc, f"'{inc}' is an overlay; overlays are applied with -o, not included")
            continue
        _load_into(circuit, target, sub_doc, sub_kind, root_dir, stack, problems)
