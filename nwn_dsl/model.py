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
    """A parsed expression with its source text and location.

    Attributes
    ----------
    node : Node
        The parsed tree (:mod:`nwn_dsl.expr`).
    text : str
        As written.
    loc : Location
        ``file:line:col`` of the text.
    """

    node: ex.Node
    text: str
    loc: Location


@dataclass
class Unit:
    """A unit of a module, as declared (docs/language.md, "Units").

    Attributes
    ----------
    name : str
    kind : str
        ``leaky``, ``bandpass``, ``population``, ``input``, ``constant``.
    sign : str or None
        ``excitatory`` or ``inhibitory`` (Dale's law), or None when it has no outgoing synapse.
    init, cm, max, iapp, clamp, rise, fall, driver : Expression
        Start value, membrane constant, upper bound, applied current, clamp, band-pass rates,
        population driver (None where not given).
    pop_index : int or None
        Position in its population.
    sensor : str or None
        The body sensor channel an input unit reads.
    twin_of : str or None
        The unit it is a Dale twin of (identical trajectory, the other sign).
    ref, group, label, colour, doc
        Reference number in the authors' code, diagram group, label, colour, documentation.
    loc : Location
    """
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
    """A static or modulated synapse ``pre -> post`` (excitatory) or ``pre -| post`` (inhibitory).

    Attributes
    ----------
    pre, post : str
        Unit names in the module.
    sign : str
        ``excitatory`` or ``inhibitory``.
    weight : Expression
        Non-negative; an expression of state makes it modulated (per step).
    loc : Location
    """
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
    """One action of a condition: ``set`` a unit, add to its ``iapp``, or ``scale`` a synapse.

    Attributes
    ----------
    kind : str
        ``set``, ``iapp`` or ``scale``.
    target : str
        A unit (or synapse key).
    value : Expression
    loc : Location
    """
    kind: str  # "set" | "iapp" | "scale"
    target: str  # unit name, or synapse key for scale
    value: Expression
    loc: Location


@dataclass
class Condition:
    """A condition of a module: in its phase of the step, when ``when`` holds, its actions run.

    Attributes
    ----------
    name : str
    phase : str
        ``pre``, ``before_clip``, ``after_clip``, ``post``, ...
    when : Expression
    actions : list of Action
    loc : Location
    doc : str or None
    """
    name: str
    phase: str
    when: Expression
    actions: list[Action]
    loc: Location
    doc: str | None = None


@dataclass
class Injection:
    """An injection inside a module: ``gain × source`` is added to ``target``'s input each step.

    Attributes
    ----------
    name, source, target : str
    gain : Expression
    reset : bool
        Whether the target is reset where the injection applies.
    loc : Location
    """
    name: str
    source: str
    target: str
    gain: Expression
    reset: bool
    loc: Location


@dataclass
class Output:
    """An output of a module: an expression sent to the body as a command.

    Attributes
    ----------
    name : str
    expr, when : Expression
        The value, and when it is sent (else the command is 0).
    command : str or None
        The body's command channel.
    loc : Location
    """
    name: str
    expr: Expression
    when: Expression
    command: str | None
    loc: Location


@dataclass
class Module:
    """A module: its parameters, ports, units, synapses, aliases, conditions, injections and outputs.

    Attributes
    ----------
    name : str
    params : dict of str to Expression
        Parameter defaults (instances may override them).
    ports : dict of str to Location
        Units other instances may couple to.
    units : dict of str to Unit
    synapses : list of Synapse
    aliases : dict of str to Expression
    conditions : list of Condition
    injections : list of Injection
    outputs : list of Output
    description : str
    """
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
    """An instance of a module with its parameter values.

    Attributes
    ----------
    name : str
        E.g. ``"FL"``; its units are named ``FL.<unit>``.
    module : str
    params : dict of str to float
        Folded parameter values.
    loc : Location
    """
    name: str
    module: str
    params: dict[str, float]
    loc: Location


@dataclass
class Relation:
    """A named relation between instances, with two roles (``ipsilateral``: anterior, posterior).

    Attributes
    ----------
    name : str
    roles : (str, str)
    pairs : list of (str, str)
        Instance pairs, first in the first role.
    loc : Location
    """
    name: str
    roles: tuple[str, str]
    pairs: list[tuple[str, str]]
    loc: Location


@dataclass
class Coupling:
    """A coupling rule over a relation: an injection from ``source`` of one instance to ``target`` of the other.

    Attributes
    ----------
    name, relation : str
    from_role, to_role : str or None
        Which role sends and which receives.
    both : bool
        Both directions.
    source, target : str
        Ports of the modules the relation pairs.
    gains : dict of (str, str) to Expression
        Per instance pair.
    reset : bool
    loc : Location
    """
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
    """What the runner records besides the standard signals (the ``recordings:`` block).

    Attributes
    ----------
    module : str or None
        The recorded module.
    signals : dict
        Signal name to an expression, a list of units, or a mapping (e.g. motor-neuron channels).
    loc : Location
    """
    module: str | None
    #: per signal: an expression, a list of units, or a mapping channel name -> unit
    signals: dict[str, Expression | list[str] | dict[str, str]]
    loc: Location


@dataclass
class Circuit:
    """A complete, validated circuit.

    Attributes
    ----------
    name, description : str
    files, overlays : list of str
        Every file read and the overlays applied.
    dynamics : DynamicsSpec
    params : dict of str to float
        Global parameters.
    scope : Module
        The global scope (global units and their synapses).
    modules : dict of str to Module
    instances : list of Instance
    relations : dict of str to Relation
    couplings : list of Coupling
    recordings : Recordings or None
    loc : Location
    run : dict
        The merged ``run:`` settings with their sources.
    """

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
