"""The data classes of a validated circuit.

:func:`nwn_dsl.validation.validate` builds them from a :class:`~nwn_dsl.raw.RawCircuit`
(:mod:`nwn_dsl.build_modules`, :mod:`nwn_dsl.build_circuit`) and cross-checks them
(:mod:`nwn_dsl.checks`). Here they are plain records: every field has passed its schema,
every expression is parsed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import expr as ex
from .errors import Location
from .raw import synapse_key
from .schema import DynamicsSpec

__all__ = ["BUILTINS", "GLOBAL", "Action", "Circuit", "Condition", "Coupling", "Expression", "Injection", "Instance",
           "Module", "Output", "Recordings", "Relation", "Synapse", "Unit"]

BUILTINS = ("step", "t")
GLOBAL = ""  # the name of the circuit's own scope


@dataclass
class Expression:
    """A parsed expression with its source text and location."""

    node: ex.Node
    text: str
    loc: Location


@dataclass
class Unit:
    name: str
    kind: str
    sign: str | None
    init: Expression
    loc: Location
    cm: Expression | None = None
    max: Expression | None = None
    iapp: Expression | None = None
    clamp: Expression | None = None
    rise: Expression | None = None
    fall: Expression | None = None
    driver: Expression | None = None
    pop_index: int | None = None
    sensor: str | None = None
    twin_of: str | None = None
    ref: int | None = None
    group: str | None = None
    label: str | None = None
    colour: str | None = None
    doc: str | None = None


@dataclass
class Synapse:
    pre: str
    post: str
    sign: str
    weight: Expression
    loc: Location

    @property
    def key(self) -> str:
        return synapse_key(self.pre, self.post, self.sign)


@dataclass
class Action:
    kind: str  # "set" | "iapp" | "scale"
    target: str  # unit name, or synapse key for scale
    value: Expression
    loc: Location


@dataclass
class Condition:
    name: str
    phase: str
    when: Expression
    actions: list[Action]
    loc: Location
    doc: str | None = None


@dataclass
class Injection:
    name: str
    source: str
    target: str
    gain: Expression
    reset: bool
    loc: Location


@dataclass
class Output:
    name: str
    expr: Expression
    when: Expression
    command: str | None
    loc: Location


@dataclass
class Module:
    name: str
    params: dict[str, Expression] = field(default_factory=dict)
    ports: dict[str, Location] = field(default_factory=dict)
    units: dict[str, Unit] = field(default_factory=dict)
    synapses: list[Synapse] = field(default_factory=list)
    aliases: dict[str, Expression] = field(default_factory=dict)
    conditions: list[Condition] = field(default_factory=list)
    injections: list[Injection] = field(default_factory=list)
    outputs: list[Output] = field(default_factory=list)
    description: str = ""


@dataclass
class Instance:
    name: str
    module: str
    params: dict[str, float]
    loc: Location


@dataclass
class Relation:
    name: str
    roles: tuple[str, str]
    pairs: list[tuple[str, str]]
    loc: Location


@dataclass
class Coupling:
    name: str
    relation: str
    from_role: str | None
    to_role: str | None
    both: bool
    source: str
    target: str
    gains: dict[tuple[str, str], Expression]  # per pair (members in relation order)
    reset: bool
    loc: Location


@dataclass
class Recordings:
    module: str | None
    #: per signal: an expression, a list of units, or a mapping channel name -> unit
    signals: dict[str, Expression | list[str] | dict[str, str]]
    loc: Location
    #: how the motor-burst analysis reads a channel signal (``bursts:``; see BurstsSpec)
    bursts: dict | None = None


@dataclass
class Circuit:
    """A complete, validated circuit."""

    name: str
    description: str
    files: list[str]
    overlays: list[str]
    dynamics: DynamicsSpec
    params: dict[str, float]
    scope: Module
    modules: dict[str, Module]
    instances: list[Instance]
    relations: dict[str, Relation]
    couplings: list[Coupling]
    recordings: Recordings | None
    loc: Location
    #: The merged ``run:`` blocks: ``{key: {"value": v, "source": "file:line:col"}}`` (nwn_dsl.run_block).
    run: dict = field(default_factory=dict)

    def instance(self, name: str) -> Instance:
        for inst in self.instances:
            if inst.name == name:
                return inst
        raise KeyError(name)

    def instances_of(self, module: str) -> list[Instance]:
        return [i for i in self.instances if i.module == module]
