"""Overlays: small YAML files that patch a circuit by name.

A hypothesis is an overlay applied on top of the base circuit. Every section offers
``add``, ``remove`` and ``override``; removing or overriding a name that does not exist,
or adding one that does, is an error that names it. Overlays apply in the order given.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .errors import CircuitError, ProblemList, display_path, suggest
from .loader import add_items, add_synapses, add_values, read_document
from .raw import Item, RawCircuit, RawModule, RawSynapse, Source, Value, parse_synapse_key, synapse_key
from .run_block import merge_run_block

__all__ = ["apply_overlay"]

_PATCH_KEYS = {"add", "remove", "override"}


def _patch_section(section: Any, src: Source, what: str, problems: ProblemList) -> dict:
    if section is None:
        return {}
    if not isinstance(section, dict):
        problems.add(src.locate(), f"'{what}' in an overlay takes add / remove / override")
        return {}
    for key in section:
        if key not in _PATCH_KEYS:
            problems.add(src.locate(key, "<key>"),
                         f"unknown key '{key}' in overlay section '{what}'{suggest(str(key), _PATCH_KEYS)}; "
                         "use add, remove or override")
    return section


def _names(section: dict, key: str, src: Source, kind: str, problems: ProblemList) -> list[tuple[int, str]]:
    """``section[key]`` as a list of (position, name); problems for anything else."""
    value = section.get(key)
    if value is None:
        return []
    if not isinstance(value, list):
        problems.add(src.locate(key), f"'{key}' takes a list of {kind} names")
        return []
    result = []
    for i, name in enumerate(value):
        if isinstance(name, str):
            result.append((i, name))
        else:
            problems.add(src.locate(key, i), f"'{key}' takes a list of {kind} names, got {name!r}")
    return result


def _mapping(section: dict, key: str, src: Source, what: str, problems: ProblemList) -> dict:
    """``section[key]`` as a mapping (empty, with a problem, for anything else)."""
    value = section.get(key)
    if value is None:
        return {}
    if not isinstance(value, dict):
        problems.add(src.locate(key), f"'{key}' maps {what}")
        return {}
    return value


def _missing(kind: str, name: str, existing, loc, problems: ProblemList) -> None:
    problems.add(loc, f"cannot patch {kind} '{name}': it does not exist{suggest(name, existing)}")


def _patch_items(items: dict[str, Item], section: Any, src: Source, kind: str, problems: ProblemList) -> None:
    section = _patch_section(section, src, kind + "s", problems)
    for i, name in _names(section, "remove", src, kind, problems):
        if name not in items:
            _missing(kind, str(name), items, src.locate("remove", i), problems)
        else:
            del items[name]
    override = _mapping(section, "override", src, f"{kind} names to the fields to change", problems)
    for name, fields in override.items():
        loc = src.locate("override", name, "<key>")
        if name not in items:
            _missing(kind, str(name), items, loc, problems)
            continue
        if not isinstance(fields, dict):
            problems.add(loc, f"override of {kind} '{name}' is a mapping of fields to new values")
            continue
        if "name" in fields:
            problems.add(src.locate("override", name, "name"), "an override cannot rename; remove and add instead")
            continue
        item = items[name]
        for key, value in fields.items():
            if value is None:
                item.data.pop(key, None)
            else:
                item.data[key] = value
            item.field_sources[key] = src.child("override", name, key)
    added: dict[str, Item] = {}
    add_items(added, section.get("add"), src.child("add"), kind, problems)
    for name, item in added.items():
        if name in items:
            problems.add(item.locate("name"), f"cannot add {kind} '{name}': it already exists "
                                              f"(at {items[name].locate('name')}); use override")
        else:
            items[name] = item


def _patch_values(values: dict[str, Value], section: Any, src: Source, kind: str, problems: ProblemList) -> None:
    section = _patch_section(section, src, kind + "s", problems)
    for i, name in _names(section, "remove", src, kind, problems):
        if name not in values:
            _missing(kind, str(name), values, src.locate("remove", i), problems)
        else:
            del values[name]
    for name, value in _mapping(section, "override", src, f"{kind} names to new values", problems).items():
        if name not in values:
            _missing(kind, str(name), values, src.locate("override", name, "<key>"), problems)
        else:
            values[name] = Value(value, src.child("override", name))
    added: dict[str, Value] = {}
    add_values(added, section.get("add"), src.child("add"), kind + "s", problems)
    for name, value in added.items():
        if name in values:
            problems.add(value.locate(), f"cannot add {kind} '{name}': it already exists; use override")
        else:
            values[name] = value


def _patch_synapses(synapses: dict[str, RawSynapse], section: Any, src: Source, problems: ProblemList) -> None:
    section = _patch_section(section, src, "synapses", problems)

    def normal(key: Any, loc) -> str | None:
        try:
            pre, post, sign = parse_synapse_key(key, loc)
        except CircuitError as exc:
            problems.problems.extend(exc.problems)
            return None
        return synapse_key(pre, post, sign)

    remove = section.get("remove") or []
    if not isinstance(remove, list):
        problems.add(src.locate("remove"), "'remove' takes a list of synapses ('PRE -> POST')")
        remove = []
    for i, key in enumerate(remove):
        k = normal(key, src.locate("remove", i))
        if k is not None and k not in synapses:
            _missing("synapse", k, synapses, src.locate("remove", i), problems)
        elif k is not None:
            del synapses[k]
    for key, weight in _mapping(section, "override", src, "synapses to new weights", problems).items():
        loc = src.locate("override", key, "<key>")
        k = normal(key, loc)
        if k is None:
            continue
        if k not in synapses:
            _missing("synapse", k, synapses, loc, problems)
            continue
        old = synapses[k]
        synapses[k] = RawSynapse(old.pre, old.post, old.sign, weight, src.child("override", key))
    added: dict[str, RawSynapse] = {}
    add_synapses(added, section.get("add"), src.child("add"), problems)
    for key, syn in added.items():
        if key in synapses:
            problems.add(syn.locate(), f"cannot add synapse '{key}': it already exists; use override")
        else:
            synapses[key] = syn


def _set_params(values: dict[str, Value], entries: Any, src: Source, scope: str, problems: ProblemList) -> None:
    if entries is None:
        return
    if not isinstance(entries, dict):
        problems.add(src.locate(), "'params' maps parameter names to new values")
        return
    for name, value in entries.items():
        if name not in values:
            problems.add(src.locate(name, "<key>"),
                         f"cannot set {scope} param '{name}': it does not exist{suggest(str(name), values)} "
                         "(declare new ones under add_params)")
            continue
        values[name] = Value(value, src.child(name))


def _patch_module(module: RawModule, patch: Any, src: Source, problems: ProblemList) -> None:
    if not isinstance(patch, dict):
        problems.add(src.locate(), "a module patch is a mapping of sections")
        return
    allowed = {"params", "add_params", "ports", "units", "synapses", "aliases", "conditions", "injections", "outputs"}
    for key in patch:
        if key not in allowed:
            problems.add(src.locate(key, "<key>"), f"unknown module patch section '{key}'{suggest(str(key), allowed)}")
    _set_params(module.params, patch.get("params"), src.child("params"), f"module '{module.name}'", problems)
    if patch.get("add_params") is not None:
        _patch_values(module.params, {"add": patch["add_params"]}, src.child("add_params"), "param", problems)
    if patch.get("ports") is not None:
        ports = patch["ports"]
        section = _patch_section(ports, src.child("ports"), "ports", problems)
        for i, name in _names(section, "remove", src.child("ports"), "port", problems):
            if name in module.ports:
                del module.ports[name]
            else:
                _missing("port", str(name), module.ports, src.locate("ports", "remove", i), problems)
        for i, name in _names(section, "add", src.child("ports"), "port", problems):
            if name in module.ports:
                problems.add(src.locate("ports", "add", i), f"cannot add port '{name}': it already exists")
            else:
                module.ports[name] = Value(name, src.child("ports", "add", i))
    _patch_items(module.units, patch.get("units"), src.child("units"), "unit", problems)
    _patch_synapses(module.synapses, patch.get("synapses"), src.child("synapses"), problems)
    _patch_values(module.aliases, patch.get("aliases"), src.child("aliases"), "alias", problems)
    _patch_items(module.conditions, patch.get("conditions"), src.child("conditions"), "condition", problems)
    _patch_items(module.injections, patch.get("injections"), src.child("injections"), "injection", problems)
    _patch_items(module.outputs, patch.get("outputs"), src.child("outputs"), "output", problems)


def apply_overlay(circuit: RawCircuit, path: str | Path) -> None:
    """Patch ``circuit`` in place with the overlay file at ``path`` (docs/language.md, "Overlays").

    Parameters
    ----------
    circuit : RawCircuit
    path : str or pathlib.Path
        An ``overlay:`` document: add, remove or override units, synapses, conditions, relations,
        parameters, instance parameters, recordings and the ``run:`` block.

    Raises
    ------
    CircuitError
        Removing or overriding what does not exist, adding what exists, or setting an unknown
        parameter (each with a suggestion and its location).
    """
    doc, kind = read_document(Path(path))
    if kind != "overlay":
        raise CircuitError(f"{display_path(path)} is a {kind} document, not an overlay "
                           "(an overlay starts with 'overlay: NAME')", doc.locate((kind,)))
    data = doc.data
    src = Source(doc, ())
    problems = ProblemList()
    scope = circuit.scope
    _set_params(scope.params, data.get("params"), src.child("params"), "global", problems)
    if data.get("add_params") is not None:
        _patch_values(scope.params, {"add": data["add_params"]}, src.child("add_params"), "param", problems)
    if data.get("dynamics") is not None:
        if not isinstance(data["dynamics"], dict):
            problems.add(src.locate("dynamics"), "'dynamics' is a mapping")
        else:
            if circuit.dynamics is None:
                circuit.dynamics = Item({}, src.child("dynamics"))
            for key, value in data["dynamics"].items():
                circuit.dynamics.data[key] = value
                circuit.dynamics.field_sources[key] = src.child("dynamics", key)
    _patch_items(scope.units, data.get("units"), src.child("units"), "unit", problems)
    _patch_values(scope.aliases, data.get("aliases"), src.child("aliases"), "alias", problems)
    _patch_items(scope.conditions, data.get("conditions"), src.child("conditions"), "condition", problems)
    _patch_items(scope.outputs, data.get("outputs"), src.child("outputs"), "output", problems)
    modules = data.get("modules") or {}
    if not isinstance(modules, dict):
        problems.add(src.locate("modules"), "'modules' maps module names to patches")
        modules = {}
    for name, patch in modules.items():
        if name not in circuit.modules:
            _missing("module", str(name), circuit.modules, src.locate("modules", name, "<key>"), problems)
            continue
        _patch_module(circuit.modules[name], patch, src.child("modules", name), problems)
    if data.get("instances") is not None:  # after the modules: a module param added above can be set per instance
        _patch_instances(circuit, data["instances"], src.child("instances"), problems)
    _patch_items(circuit.couplings, data.get("couplings"), src.child("couplings"), "coupling", problems)
    if data.get("relations") is not None:
        _patch_relations(circuit, data["relations"], src.child("relations"), problems)
    if data.get("recordings") is not None:
        if not isinstance(data["recordings"], dict):
            problems.add(src.locate("recordings"), "'recordings' is a mapping")
        elif circuit.recordings is None:
            circuit.recordings = Item(dict(data["recordings"]), src.child("recordings"))
        else:
            for key, value in data["recordings"].items():
                circuit.recordings.data[key] = value
                circuit.recordings.field_sources[key] = src.child("recordings", key)
    merge_run_block(circuit, data.get("run"), src.child("run"), problems)
    problems.raise_if_any()
    circuit.overlays.append(str(Path(path).resolve()))
    circuit.files.append(str(Path(path).resolve()))


def _patch_instances(circuit: RawCircuit, patch: Any, src: Source, problems: ProblemList) -> None:
    if not isinstance(patch, dict) or set(patch) - {"params"}:
        problems.add(src.locate(), "'instances' in an overlay takes {params: {NAME: value or [one per instance]}}")
        return
    params = patch.get("params") or {}
    if not isinstance(params, dict):
        problems.add(src.locate("params"), "'params' maps instance parameter names to values")
        params = {}
    # Blocks whose own params are not a mapping are left alone: validating the base reports them.
    patchable = [b for b in circuit.instances if isinstance(b.data.get("params"), (dict, type(None)))]
    for name, value in params.items():
        blocks = [b for b in patchable if name in (b.data.get("params") or {})]
        if not blocks:
            module_blocks = [b for b in patchable
                             if isinstance(b.data.get("module"), str)
                             and name in circuit.modules.get(b.data["module"], RawModule("")).params]
            if not module_blocks:
                malformed = [b for b in circuit.instances if all(b is not q for q in patchable)]
                if malformed:
                    reason = f"the base's instance 'params' at {malformed[0].locate('params')} is not a mapping"
                else:
                    known = {p for b in patchable for p in (b.data.get("params") or {})}
                    reason = f"no instantiated module has it{suggest(str(name), known)}"
                problems.add(src.locate("params", name, "<key>"), f"cannot set instance param '{name}': {reason}")
                continue
            blocks = module_blocks
        for block in blocks:
            params = dict(block.data.get("params") or {})
            params[name] = value
            block.data["params"] = params
            block.field_sources[f"params.{name}"] = src.child("params", name)


def _patch_relations(circuit: RawCircuit, patch: Any, src: Source, problems: ProblemList) -> None:
    section = _patch_section(patch, src, "relations", problems)
    for i, name in _names(section, "remove", src, "relation", problems):
        if name not in circuit.relations:
            _missing("relation", str(name), circuit.relations, src.locate("remove", i), problems)
        else:
            del circuit.relations[name]
    for name, fields in _mapping(section, "override", src, "relation names to new fields", problems).items():
        if name not in circuit.relations:
            _missing("relation", str(name), circuit.relations, src.locate("override", name, "<key>"), problems)
        elif not isinstance(fields, dict):
            problems.add(src.locate("override", name), "a relation override is a mapping (roles, pairs)")
        else:
            for key, value in fields.items():
                circuit.relations[name].data[key] = value
                circuit.relations[name].field_sources[key] = src.child("override", name, key)
    for name, rel in _mapping(section, "add", src, "new relation names to relations", problems).items():
        if name in circuit.relations:
            problems.add(src.locate("add", name, "<key>"), f"cannot add relation '{name}': it already exists")
        elif not isinstance(rel, dict):
            problems.add(src.locate("add", name), "a relation is a mapping (roles, pairs)")
        else:
            circuit.relations[name] = Item(dict(rel), src.child("add", name))
