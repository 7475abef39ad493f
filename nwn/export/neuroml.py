"""The NeuroML network document, the LEMS components and the LEMS simulation file of an export.

The network is NeuroML: one population per unit (a ``populationList`` of one instance), one
``continuousProjection`` per pair of connected units, holding ``continuousConnectionInstanceW``
elements: the static synapses (weight, synapse component of the sign) and the reads a unit's
per-step program needs (weight 1, a read component named by the slot). Projections are written
post unit by post unit, presynaptic units in circuit order, so jLEMS sums each unit's synapses in
nwn's order (docs/language.md: "each sum runs over the unit's static synapses in presynaptic
index order").

The unit components are instances of custom ComponentTypes, which NeuroML documents cannot hold:
they are LEMS (``*.components.xml``), as NeuroML's own examples keep new types in LEMS files.
Numbers are written in their shortest round-trip form, so jLEMS reads nwn's doubles exactly.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from nwn_dsl.compiler import CompiledCircuit

from .lems import CORE_INCLUDES, LINK_TYPES, UnitComponent, nml_id, number, read_type
from .program import Ref

__all__ = ["METADATA", "Naming", "components_document", "network_document", "simulation_document"]

NEUROML_SCHEMA = ("http://www.neuroml.org/schema/neuroml2 "
                  "https://raw.github.com/NeuroML/NeuroML2/development/Schemas/NeuroML2/NeuroML_v2.3.xsd")
SOURCE_COMPONENT = "nwn_source"
#: Unit metadata kept as population properties (not part of the dynamics).
METADATA = ("ref", "group", "label")
SYNAPSE_COMPONENTS = {True: "nwn_excitatory", False: "nwn_inhibitory"}


@dataclass(frozen=True)
class Naming:
    """NeuroML ids of the exported units: population, cell component and the path of its value.

    Attributes
    ----------
    population, cell : dict
        Unit name → its population id and its cell component id.
    """

    population: dict[str, str]
    cell: dict[str, str]

    @classmethod
    def of(cls, units: Sequence[str]) -> Naming:
        """Ids from the unit names (``FL.alpha.pro.mn`` → population ``FL_alpha_pro_mn``), made unique."""
        population: dict[str, str] = {}
        taken: set[str] = set()
        for unit in units:
            base = nml_id(unit)
            name, k = base, 2
            while name in taken:
                name, k = f"{base}_{k}", k + 1
            taken.add(name)
            population[unit] = name
        return cls(population, {u: f"cell_{p}" for u, p in population.items()})

    def path(self, unit: str) -> str:
        """The instance path of a unit in the network (``POP/0/CELL``)."""
        return f"{self.population[unit]}/0/{self.cell[unit]}"


def read_component(slot: str) -> str:
    """The component id of the read end named ``slot``."""
    return f"read_{slot}"


def _connections(c: CompiledCircuit, units: Sequence[str], components: Mapping[str, UnitComponent]):
    """(pre, post) → list of (post component, weight), posts in circuit order, pres in circuit order."""
    inside = set(units)
    pairs: dict[str, dict[int, list[tuple[str, float]]]] = {}
    for post in units:
        i = c.index(post)
        per_pre: dict[int, list[tuple[str, float]]] = {}
        for w, excitatory in ((c.we, True), (c.wi, False)):
            for k in range(w.indptr[i], w.indptr[i + 1]):
                j = int(w.indices[k])
                if c.names[j] not in inside:
                    raise ValueError(f"synapse {c.names[j]} -> {post} comes from outside the exported units")
                per_pre.setdefault(j, []).append((SYNAPSE_COMPONENTS[excitatory], float(w.data[k])))
        for slot, ref in components[post].slots.items():
            per_pre.setdefault(c.index(ref.unit), []).append((read_component(slot), 1.0))
        pairs[post] = per_pre
    return pairs


def network_document(c: CompiledCircuit, name: str, units: Sequence[str], components: Mapping[str, UnitComponent],
                     naming: Naming, notes: str) -> tuple[str, int, int]:
    """The NeuroML document of the network; also the number of projections and connections.

    Returns
    -------
    (str, int, int)
        The XML text, the number of continuous projections and of connections.
    """
    net = f"{nml_id(name)}_network"
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<neuroml xmlns="http://www.neuroml.org/schema/neuroml2" '
             f'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:schemaLocation="{NEUROML_SCHEMA}" '
             f'id={quoteattr(nml_id(name))}>',
             f"    <notes>{_escape(notes)}</notes>",
             f'    <network id="{net}">']
    nodes = c.graph.nodes
    for unit in units:
        lines.append(f'        <population id="{naming.population[unit]}" component="{naming.cell[unit]}" size="1" '
                     f'type="populationList">')
        lines.append(f"            <notes>{_escape(unit)}</notes>")
        for tag in METADATA:
            value = nodes[unit].get(tag)
            if value not in (None, ""):
                lines.append(f'            <property tag="{tag}" value={quoteattr(str(value))}/>')
        lines.append('            <instance id="0"><location x="0" y="0" z="0"/></instance>')
        lines.append("        </population>")
    projections = connections = 0
    for post, per_pre in _connections(c, units, components).items():
        for j in sorted(per_pre):
            pre = c.names[j]
            projections += 1
            lines.append(f'        <continuousProjection id="j{projections}" '
                         f'presynapticPopulation="{naming.population[pre]}" '
                         f'postsynapticPopulation="{naming.population[post]}">')
            for k, (component, weight) in enumerate(per_pre[j]):
                connections += 1
                lines.append(f'            <continuousConnectionInstanceW id="{k}" preCell="../{naming.path(pre)}" '
                             f'postCell="../{naming.path(post)}" preComponent="{SOURCE_COMPONENT}" '
                             f'postComponent="{component}" weight="{number(weight)}"/>')
            lines.append("        </continuousProjection>")
    lines += ["    </network>", "</neuroml>", ""]
    return "\n".join(lines), projections, connections


def components_document(name: str, types_file: str, units: Sequence[str], components: Mapping[str, UnitComponent],
                        naming: Naming) -> str:
    """The LEMS components: connection ends (source, the two synapses, one read per slot) and one cell per unit.

    Returns
    -------
    str
        The XML text.
    """
    lines = [f'<Lems description="LEMS components of nwn circuit {_escape(name)}: one per unit, and the '
             f'ends of its connections">', f'  <Include file="{types_file}"/>', "",
             f'  <Component id="{SOURCE_COMPONENT}" type="{LINK_TYPES["source"]}"/>']
    for excitatory, component in SYNAPSE_COMPONENTS.items():
        sign = "e" if excitatory else "i"
        lines.append(f'  <Component id="{component}" type="{LINK_TYPES["synapse"]}" kind="{sign}"/>')
    slots: dict[str, Ref] = {}
    for unit in units:
        slots.update(components[unit].slots)
    for slot in sorted(slots):
        lines.append(f'  <Component id="{read_component(slot)}" type="{read_type(slots[slot].var)}" slot="{slot}"/>')
    lines.append("")
    for unit in units:
        comp = components[unit]
        attrs = " ".join(f'{k}="{number(v)}"' for k, v in comp.params.items())
        lines.append(f'  <Component id="{naming.cell[unit]}" type="{comp.type_name}" {attrs}/>')
    lines += ["", "</Lems>", ""]
    return "\n".join(lines)


def simulation_document(name: str, includes: Sequence[str], network: str, duration_steps: int, dt: float,
                        micro_steps: int, recorded: Sequence[str], naming: Naming, output_file: str) -> str:
    """The LEMS simulation: ``duration_steps`` nwn steps of ``micro_steps`` LEMS steps each, recording ``v``.

    Returns
    -------
    str
        The XML text of the LEMS simulation file.
    """
    step = dt / micro_steps
    lines = [f'<Lems description="Simulation of nwn circuit {_escape(name)}: {duration_steps} steps of '
             f'{number(dt)} s, each {micro_steps} LEMS steps (docs/interchange.md)">', "",
             '  <Target component="sim"/>', ""]
    lines += [f'  <Include file="{f}"/>' for f in (*CORE_INCLUDES, *includes)]
    lines += ["", f'  <Simulation id="sim" length="{number(duration_steps * dt)}s" step="{number(step)}s" '
                  f'target="{network}">',
              f'    <OutputFile id="units" fileName="{output_file}">']
    for unit in recorded:
        lines.append(f'      <OutputColumn id="{naming.population[unit]}" quantity="{naming.path(unit)}/v"/>')
    lines += ["    </OutputFile>", "  </Simulation>", "", "</Lems>", ""]
    return "\n".join(lines)


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")
