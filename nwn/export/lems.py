"""LEMS ComponentTypes of a scheduled step: one per unit kind, one per distinct per-step program.

Every unit is one LEMS component with state ``v`` (its value, exposed as NeuroML's ``V``), ``a``
(its applied current), ``g`` (its output, ``v`` clipped to ``output_range``) and a micro-step
clock (``m``: 0 … K−1; ``n``: the nwn step, ``step`` in expressions). Connections read ``v``, ``a``
and ``g`` live (they are not exposures, which jLEMS copies only at the start of a component's
update); :mod:`nwn.export.program` schedules every operation so that nothing is read in a
micro-step in which it is written, whatever order jLEMS advances the components in.

The type of each kind of the registry (:data:`nwn_dsl.kinds.UNIT_KINDS`) is the program of a unit
of that kind without statements: the membrane update with capped sums, the subnormal flush, the
lower bound and ``max``, the band-pass stage, the range clip, the output (docs/language.md, "One
step, exactly"), its micro-steps given as parameters; inputs and constants hold their value. A
unit with statements (currents, clamps, conditions, population codes, per-step weights,
injections) gets a type that extends its kind's type and runs its own operations at their
micro-steps. Types are shared by the units whose programs are equal up to their numbers, which
become parameters ``c1, c2, …`` (the six legs of a circuit share one type per unit of the module).

Expressions become StateAssignments: arithmetic as written (left to right, fully
parenthesised, so the floating-point operations are nwn's); a comparison used as a number, and
``and``/``or``/``not``, ``where``, ``min``, ``max`` and ``clip``, become 0/1 indicators built from
LEMS's step function ``H`` and selections ``c * a + (1 - c) * b`` (:func:`compare`), exact for
finite values; a condition's ``when`` is a LEMS test, exact for every value. Numbers are written
in their shortest round-trip form (:func:`number`), so jLEMS reads nwn's doubles exactly.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from xml.sax.saxutils import quoteattr

from nwn_dsl import expr as ex
from nwn_dsl.compiler import CompiledCircuit
from nwn_dsl.kinds import DYNAMIC_KINDS, STATELESS_KINDS, UNIT_KINDS

from .program import Op, Program, Ref

__all__ = ["CORE_INCLUDES", "KIND_TYPE_PREFIX", "LINK_TYPES", "TypeLibrary", "UnitComponent", "component_types",
           "kind_type_name", "kinds_without_type", "nml_id", "number", "read_slot", "read_type"]

#: NeuroML core definitions the types build on (jNeuroML ships them).
CORE_INCLUDES = ("NeuroMLCoreDimensions.xml", "Cells.xml", "Networks.xml", "Simulation.xml")
KIND_TYPE_PREFIX = "nwn_"
#: The connection end types: a static synapse, the three kinds of read, and the presynaptic end.
LINK_TYPES = {"synapse": "nwnSynapse", "v": "nwnReadValue", "i": "nwnReadCurrent", "g": "nwnReadOutput",
              "source": "nwnSource"}
#: The smallest normal double: subnormal results are flushed to zeros of their sign.
TINY = sys.float_info.min

_NML_ID = re.compile(r"[^A-Za-z0-9_]")
_COMPARE = {"<": "lt", "<=": "leq", ">": "gt", ">=": "geq", "==": "eq", "!=": "neq"}


def compare(op: str, a: str, b: str) -> str:
    """The 0/1 indicator of ``a OP b`` from LEMS's step function ``H`` (0, 1/2, 1), exact for finite operands.

    >>> compare(">", "x", "y")
    'H(H(x - y) - 0.75)'
    """
    if op in ("<", "<="):
        op, a, b = {"<": ">", "<=": ">="}[op], b, a
    if op == ">":
        return f"H(H({a} - {b}) - 0.75)"
    if op == ">=":
        return f"H(H({a} - {b}) - 0.25)"
    equal = f"H(0.25 - abs(H({a} - {b}) - 0.5))"
    return equal if op == "==" else f"(1 - {equal})"


def nml_id(name: str) -> str:
    """A NeuroML id for a unit or type name: dots (and any other character) become underscores.

    Examples
    --------
    >>> nml_id("FL.alpha.pro.mn")
    'FL_alpha_pro_mn'
    """
    text = _NML_ID.sub("_", name)
    return text if text[:1].isalpha() or text[:1] == "_" else f"_{text}"


def kind_type_name(kind: str) -> str:
    """The LEMS ComponentType of a unit kind (``leaky`` → ``nwn_leaky``).

    Examples
    --------
    >>> kind_type_name("leaky")
    'nwn_leaky'
    """
    return f"{KIND_TYPE_PREFIX}{kind}"


def read_slot(ref: Ref, reader: str, instance_of: Mapping[str, str]) -> str:
    """The name under which ``reader`` sees ``ref``: the unit's name in the reader's module.

    A unit of the reader's own instance is named without the instance, so that every instance
    of a module reads ``state.swing`` under one name and the instances can share a type.

    Returns
    -------
    str
    """
    unit = ref.unit
    inst = instance_of.get(unit, "")
    if inst and inst == instance_of.get(reader, "") and unit.startswith(f"{inst}."):
        unit = unit[len(inst) + 1:]
    return f"{ref.var}_{nml_id(unit)}"


@dataclass
class UnitComponent:
    """One unit's LEMS component: its type, parameter values and the reads it needs.

    Attributes
    ----------
    unit : str
        The flat unit name.
    type_name : str
        Its ComponentType.
    params : dict
        Parameter values of the component.
    slots : dict
        Slot name → the value the unit reads there (:class:`~nwn.export.program.Ref`).
    """

    unit: str
    type_name: str
    params: dict[str, float]
    slots: dict[str, Ref]  # slot name → the value read (var "v", "i" or "g")


@dataclass
class _Settings:
    """The circuit-wide numbers every type uses (dynamics settings and the schedule)."""

    micro_steps: int
    dt: float
    steps_per_tick: int
    range: tuple[float, float] | None
    output_range: tuple[float, float] | None
    cap: float | None


def number(x: float) -> str:
    """A double in the shortest form that reads back to the same double (as Python's ``repr``).

    Examples
    --------
    >>> number(50.0), number(0.1), number(2.2250738585072014e-308)
    ('50', '0.1', '2.2250738585072014e-308')
    """
    if x != x or x in (float("inf"), float("-inf")):
        raise ValueError(f"{x} cannot be written as a LEMS number")
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


class _Emitter:
    """The dynamics of one component, built op by op (OnConditions in program order)."""

    def __init__(self, unit: str, kind: str, s: _Settings, instance_of: Mapping[str, str]) -> None:
        self.unit = unit
        self.kind = kind
        self.s = s
        self.instance_of = instance_of
        self.blocks: list[tuple[str, list[tuple[str, str]]]] = []
        self.params: list[tuple[str, float]] = []
        self.slots: dict[str, Ref] = {}
        self.states: list[str] = []
        self.temps = 0
        self.scales: dict[int, str] = {}
        self.gate = ""

    # -- names ---------------------------------------------------------------------------------
    def const(self, value: float) -> str:
        name = f"c{len(self.params) + 1}"
        self.params.append((name, float(value)))
        return name

    def state(self, name: str) -> str:
        if name not in self.states:
            self.states.append(name)
        return name

    def temp(self) -> str:
        self.temps += 1
        return self.state(f"x{self.temps}")

    def slot(self, ref: Ref) -> str:
        name = read_slot(ref, self.unit, self.instance_of)
        self.slots[name] = ref
        return name

    def block(self, test: str | None, *assignments: tuple[str, str]) -> None:
        full = self.gate if test is None else f"({self.gate} .and. {test})"
        if self.blocks and self.blocks[-1][0] == full:
            assigned = {v for v, _ in self.blocks[-1][1]}
            if not assigned & set(re.findall(r"[A-Za-z_]\w*", full)):
                self.blocks[-1][1].extend(assignments)
                return
        self.blocks.append((full, list(assignments)))

    # -- expressions ---------------------------------------------------------------------------
    def value(self, node: ex.Node) -> str:
        """A LEMS expression for ``node``; conditional parts become 0/1 indicators in temporaries.

        Arithmetic is written as nwn evaluates it (left to right, fully parenthesised). A
        comparison ``a > b`` is the indicator ``H(H(a - b) - 0.75)`` (``H`` is LEMS's step
        function, 0.5 at 0), which is exactly 1 or 0 for finite operands since ``a - b`` has the
        sign of the comparison; ``where``, ``min``, ``max`` and ``clip`` select with
        ``c * a + (1 - c) * b``, exact for finite values up to the sign of a zero.
        """
        if isinstance(node, ex.Num):
            return self.const(node.value)
        if isinstance(node, ex.Name):
            if node.id == "step":
                return "n"
            if node.id == "t":
                return "(n * DT)"
            return "v" if node.id == self.unit else self.slot(Ref(node.id, "v"))
        if isinstance(node, ex.Unary):
            if node.op == "neg":
                return f"(-({self.value(node.operand)}))"
            return self.keep(f"(1 - {self.truth(node.operand)})")
        if isinstance(node, ex.Binary):
            if node.op in ("+", "-", "*", "/"):
                return f"({self.value(node.left)} {node.op} {self.value(node.right)})"
            return self.indicator(node)
        if node.func == "iapp":
            unit = node.args[0].id
            return "a" if unit == self.unit else self.slot(Ref(unit, "i"))
        if node.func in ("abs", "sin", "cos"):
            return f"{node.func}({self.value(node.args[0])})"
        if node.func == "where":
            c = self.truth(node.args[0])
            return self.select(c, self.atom(node.args[1]), self.atom(node.args[2]))
        if node.func in ("min", "max"):
            return self.extreme(node.func, self.atom(node.args[0]), self.atom(node.args[1]))
        if node.func == "clip":
            low = self.extreme("max", self.atom(node.args[0]), self.atom(node.args[1]))
            return self.extreme("min", low, self.atom(node.args[2]))
        raise ValueError(f"no LEMS form for {ex.to_text(node)}")

    def keep(self, text: str) -> str:
        """Assign ``text`` to a new temporary (in the current block) and return its name."""
        x = self.temp()
        self.block(None, (x, text))
        return x

    def atom(self, node: ex.Node) -> str:
        """``node`` as a name or number (a temporary if compound), safe to use more than once."""
        text = self.value(node)
        return text if re.fullmatch(r"[A-Za-z_]\w*", text) else self.keep(text)

    def indicator(self, node: ex.Binary) -> str:
        """1 where the comparison or logical operator ``node`` holds, else 0."""
        if node.op in ("and", "or"):
            p, q = self.truth(node.left), self.truth(node.right)
            return self.keep(f"({p} * {q})" if node.op == "and" else f"(({p} + {q}) - ({p} * {q}))")
        a, b = self.atom(node.left), self.atom(node.right)
        return self.keep(compare(node.op, a, b))

    def truth(self, node: ex.Node) -> str:
        """1 where ``node`` is not 0, else 0 (a temporary unless ``node`` is itself 0/1)."""
        if isinstance(node, ex.Binary) and (node.op in _COMPARE or node.op in ("and", "or")):
            return self.indicator(node)
        if isinstance(node, ex.Unary) and node.op == "not":
            return self.value(node)
        return self.keep(f"((2 * H(abs({self.value(node)}))) - 1)")

    def select(self, c: str, a: str, b: str) -> str:
        """``a`` where the indicator ``c`` is 1, else ``b``."""
        return self.keep(f"(({c} * {a}) + ((1 - {c}) * {b}))")

    def extreme(self, func: str, a: str, b: str) -> str:
        """nwn's ``min(a, b) = b if b < a else a`` (``max``: ``b > a``)."""
        c = self.keep(compare("<" if func == "min" else ">", b, a))
        return self.select(c, b, a)

    def test(self, node: ex.Node) -> str:
        """A LEMS condition that holds where ``node`` is true (not 0), exact for every value."""
        if isinstance(node, ex.Binary) and node.op in _COMPARE:
            return f"({self.value(node.left)} .{_COMPARE[node.op]}. {self.value(node.right)})"
        if isinstance(node, ex.Binary) and node.op in ("and", "or"):
            sides = [side for side in (node.left, node.right)
                     if not (isinstance(side, ex.Num) and (side.value != 0.0) == (node.op == "and"))]
            if len(sides) == 1:
                return self.test(sides[0])
            return f"({self.test(node.left)} .{node.op}. {self.test(node.right)})"
        if isinstance(node, ex.Unary) and node.op == "not":
            return f"({self.value(node.operand)} .eq. 0)"
        return f"({self.value(node)} .neq. 0)"

    def clamp(self, x: str, low: str | None, high: str | None, enabled: str | None = None) -> None:
        """``x = min(max(x, low), high)`` as nwn computes it (``enabled``: a 0/1 parameter gating ``high``)."""
        if low is not None:
            c = self.keep(compare(">", low, x))
            self.block(None, (x, f"(({c} * {low}) + ((1 - {c}) * {x}))"))
        if high is not None:
            c = self.keep(compare("<", high, x) if enabled is None else f"({enabled} * {compare('<', high, x)})")
            self.block(None, (x, f"(({c} * {high}) + ((1 - {c}) * {x}))"))

    def flush(self, x: str) -> None:
        """Subnormal ``x`` becomes a zero of its sign (``x * 0``), exactly."""
        c = self.keep(compare("<", f"abs({x})", "TINY"))
        self.block(None, (x, f"(((1 - {c}) * {x}) + ({c} * ({x} * 0)))"))

    # -- operations ----------------------------------------------------------------------------
    def op(self, op: Op) -> None:
        self.gate = f"(m .eq. {op.step})"
        getattr(self, f"_op_{op.kind}")(op)

    def _gated(self, op: Op) -> None:
        latch = op.detail.get("latch")
        if latch is not None:
            held = latch if op.detail["owner"] == self.unit else self.slot(Ref(op.detail["owner"], latch))
            self.gate = f"({self.gate} .and. ({held} .eq. 1))"

    def _op_when(self, op: Op) -> None:
        latch = self.state(op.detail["latch"])
        test = self.test(op.value)
        self.block(None, (latch, "0"))
        self.block(test, (latch, "1"))

    def _op_set(self, op: Op) -> None:
        self._gated(op)
        self.block(None, ("v", self.value(op.value)))

    def _op_iapp(self, op: Op) -> None:
        self._gated(op)
        self.block(None, ("a", self.value(op.value)))

    def _scale_var(self, index: int) -> str:
        if index not in self.scales:
            self.scales[index] = self.state(f"s{len(self.scales) + 1}")
        return self.scales[index]

    def _op_scale(self, op: Op) -> None:
        var = self._scale_var(op.detail["synapse"])
        self._gated(op)
        self.block(None, (var, f"({var} * {self.value(op.value)})"))

    def _op_scale_reset(self, op: Op) -> None:
        self.block(None, (self._scale_var(op.detail["synapse"]), "1"))

    def _op_input(self, op: Op) -> None:
        tick_start = "(ceil((n - 1) / SPT) .eq. ((n - 1) / SPT))"
        schedule = op.detail["schedule"]
        self.block(tick_start, ("v", self.const(schedule[0][1])))
        for tick, value in schedule[1:]:
            self.block(f"({tick_start} .and. (n .geq. {self.const(tick * self.s.steps_per_tick + 1)}))",
                       ("v", self.const(value)))

    def _op_reset(self, op: Op) -> None:
        self.block(None, ("v", "0"))

    def _op_inject(self, op: Op) -> None:
        source = op.detail["source"]
        read = "v" if source == self.unit else self.slot(Ref(source, "v"))
        self.block(None, ("v", f"(v + ({self.const(op.detail['gain'])} * {read}))"))

    def _op_clip(self, op: Op) -> None:
        self.clamp("v", "LO", "HI")

    def _op_output(self, op: Op) -> None:
        self.block(None, ("g", "v"))
        if self.s.output_range is not None:
            self.clamp("g", "GLO", "GHI")

    def _op_membrane(self, op: Op) -> None:
        e, h, nx = self.state("e"), self.state("h"), self.state("nx")
        self.block(None, (e, "Es"), (h, "Is"))
        for d in op.detail["dyn"]:
            weight = self.value(d.weight)
            if d.scaled:
                weight = f"({weight} * {self._scale_var(d.index)})"
            total = e if d.excitatory else h
            self.block(None, (total, f"({total} + ({weight} * {self.slot(Ref(d.pre, 'g'))}))"))
        if self.s.cap is not None:
            self.clamp(e, None, "CAP")
            self.clamp(h, None, "CAP")
        self.block(None, (nx, f"(v + ((((-(v)) + ({e} + (-({h})))) + a) / cm))"))
        self.flush(nx)
        self.clamp(nx, "LO" if self.s.range is not None else None, "vmax", enabled="hasmax")
        if self.kind == "bandpass":
            aux, out, prev, k = (self.state(x) for x in ("aux", "out", "auxp", "k"))
            self.block(None, (prev, aux), (aux, f"({aux} + {out})"))
            self.flush(aux)
            rises = self.keep(compare(">", aux, prev))
            self.block(None, (k, f"(({rises} * rise) + ((1 - {rises}) * fall))"),
                       (out, f"({nx} - ({k} * {aux}))"))
            self.flush(out)
            positive = self.keep(compare(">", out, "0"))
            self.block(None, (nx, f"({positive} * {out})"))
        self.block(None, ("v", nx))

    # -- the type ------------------------------------------------------------------------------
    def dynamics(self, slot_derived: list[str]) -> list[str]:
        """The lines of the ``<Dynamics>`` element."""
        clocked = bool(self.blocks)
        lines = ["    <Dynamics>"]
        names = ["v", "a", "g", *(["m", "n"] if clocked else []), *self.states]
        lines += [f'      <StateVariable name="{name}" dimension="none"/>' for name in names]
        if self.kind in DYNAMIC_KINDS:
            lines += [f'      <DerivedVariable name="{x}s" dimension="none" select="synapses[kind=\'{x.lower()}\']/I" '
                      f'reduce="add"/>' for x in ("E", "I")]
        lines += slot_derived
        lines.append('      <DerivedVariable name="V" dimension="none" exposure="V" value="v"/>')
        start = [("v", "v0"), ("a", "a0"), ("g", "g0"),
                 *([("m", "K - 1"), ("n", "0")] if clocked else []), *((name, "0") for name in self.states)]
        lines.append("      <OnStart>")
        lines += [f'        <StateAssignment variable="{v}" value="{x}"/>' for v, x in start]
        lines.append("      </OnStart>")
        clock = ("(m .gt. -1)", [("m", "(m + 1) - (K * H((m + 1.5) - K))"), ("n", "n + H(0.5 - m)")])
        for test, assignments in ([clock] if clocked else []) + self.blocks:
            lines.append(f"      <OnCondition test={quoteattr(test)}>")
            lines += [f"        <StateAssignment variable=\"{v}\" value={quoteattr(x)}/>" for v, x in assignments]
            lines.append("      </OnCondition>")
        lines.append("    </Dynamics>")
        return lines


#: The micro-steps of the fixed operations of a dynamic unit, parameters of its kind's type.
STEP_PARAMETERS = {"membrane": "mm", "clip": "mk", "output": "mg"}


def _kind_parameters(kind: str, s: _Settings) -> list[str]:
    params = ["v0", "a0", "g0"]
    if kind in DYNAMIC_KINDS:
        params += ["cm", "hasmax", "vmax", "mm", *(["mk"] if s.range is not None else []), "mg"]
    if kind == "bandpass":
        params += ["rise", "fall"]
    return params


def _constants(s: _Settings) -> list[tuple[str, str, str]]:
    """Name, dimension and value of the circuit-wide constants (docs/interchange.md lists them)."""
    out = [("K", "none", str(s.micro_steps)), ("DT", "none", number(s.dt)), ("SPT", "none", str(s.steps_per_tick)),
           ("TINY", "none", number(TINY))]
    if s.range is not None:
        out += [("LO", "none", number(s.range[0])), ("HI", "none", number(s.range[1]))]
    if s.output_range is not None:
        out += [("GLO", "none", number(s.output_range[0])), ("GHI", "none", number(s.output_range[1]))]
    if s.cap is not None:
        out.append(("CAP", "none", number(s.cap)))
    return out


class TypeLibrary:
    """The distinct ComponentTypes of an export, named and deduplicated.

    Attributes
    ----------
    micro_steps, dt, steps_per_tick
        The export's LEMS steps per nwn step, the nwn step and steps per control tick.
    range, output_range, cap
        The circuit's clipping of values, outputs and inputs (``None``: no bound).
    """

    def __init__(self, s: _Settings) -> None:
        self.s = s
        self.bodies: dict[str, str] = {}
        self.names: set[str] = set()
        self.texts: list[str] = []

    def kind_type(self, kind: str, body: list[str]) -> str:
        name = kind_type_name(kind)
        params = [f'    <Parameter name="{p}" dimension="none"/>' for p in _kind_parameters(kind, self.s)]
        self.texts.append("\n".join([f'  <ComponentType name="{name}" extends="baseCellMembPotDL"',
                                     f'                 description="nwn unit kind {kind} (docs/language.md, '
                                     f'One step, exactly)">', *params, *self._common(), *body,
                                     "  </ComponentType>"]))
        self.names.add(name)
        return name

    def unit_type(self, kind: str, base: str, extra: list[str], body: list[str]) -> str:
        key = "\n".join([kind, *extra, *body])
        if key in self.bodies:
            return self.bodies[key]
        name, k = nml_id(base), 2
        while name in self.names:
            name, k = f"{nml_id(base)}_{k}", k + 1
        params = [f'    <Parameter name="{p}" dimension="none"/>' for p in extra]
        self.texts.append("\n".join([f'  <ComponentType name="{name}" extends="{kind_type_name(kind)}"',
                                     f'                 description="per-step program of nwn unit {base}">',
                                     *params, *self._common(), *body, "  </ComponentType>"]))
        self.bodies[key] = name
        self.names.add(name)
        return name

    def _common(self) -> list[str]:
        return [*(f'    <Constant name="{n}" dimension="{d}" value="{v}"/>' for n, d, v in _constants(self.s)),
                '    <Attachments name="synapses" type="nwnLink"/>']


def read_type(var: str) -> str:
    """The LEMS type of a read connection end for the variable ``var`` (``v``, ``i``, ``g`` or a latch ``wK``).

    Returns
    -------
    str
        The name of the ComponentType of that end.
    """
    return LINK_TYPES.get(var) or f"nwnReadLatch{var[1:]}"


def _link_types(s: _Settings, latches: Iterable[str]) -> str:
    """The connection end types: a static synapse (output × weight), the reads, the presynaptic end."""
    output = "g"

    def end(name: str, description: str, text: str | None, derived: list[str]) -> list[str]:
        out = [f'  <ComponentType name="{name}" extends="nwnLink" description="{description}">',
               '    <Property name="weight" dimension="none" defaultValue="1"/>']
        if text:
            out.append(f'    <Text name="{text}"/>')
        if not derived:
            return out + ["  </ComponentType>"]
        out.append('    <InstanceRequirement name="peer" type="baseGradedSynapse"/>')
        current = '      <StateVariable name="i" dimension="current" exposure="i"/>'
        return out + ["    <Dynamics>", current, *derived, "    </Dynamics>", "  </ComponentType>"]

    types = ['  <ComponentType name="nwnLink" extends="baseGradedSynapse"',
             '                 description="an end of a continuous connection between nwn units">',
             '    <Exposure name="I" dimension="none"/>', '  </ComponentType>',
             *end(LINK_TYPES["source"], "presynaptic end: readers find the unit through it", None, []),
             *end(LINK_TYPES["synapse"], "static synapse: weight times the presynaptic output", "kind",
                  [f'      <DerivedVariable name="x" dimension="none" select="peer/{output}"/>',
                   '      <DerivedVariable name="I" dimension="none" exposure="I" value="weight * x"/>'])]
    for var, value, description in (("v", "v", "read of a unit's value"),
                                     ("i", "a", "read of a unit's applied current"),
                                     ("g", output, "read of a unit's output (its value clipped to output_range)")):
        types += end(LINK_TYPES[var], description, "slot",
                     [f'      <DerivedVariable name="I" dimension="none" exposure="I" select="peer/{value}"/>'])
    for latch in sorted(set(latches), key=lambda w: int(w[1:])):
        types += end(read_type(latch), f"read of the latch {latch} of a condition evaluated by another unit", "slot",
                     [f'      <DerivedVariable name="I" dimension="none" exposure="I" select="peer/{latch}"/>'])
    return "\n".join(types)


def _settings(c: CompiledCircuit, program: Program) -> _Settings:
    dyn = c.dynamics
    rng, out, cap = dyn.get("range"), dyn.get("output_range"), dyn.get("input_cap")
    return _Settings(program.micro_steps, float(dyn["dt"]), int(dyn["steps_per_tick"]),
                     (float(rng[0]), float(rng[1])) if rng else None,
                     (float(out[0]), float(out[1])) if out else None, float(cap) if cap is not None else None)


@dataclass
class TypesResult:
    """The types file text and one component per unit."""

    text: str
    components: dict[str, UnitComponent] = field(default_factory=dict)
    kinds: list[str] = field(default_factory=list)


def _fixed(op: Op) -> bool:
    """The operations every dynamic unit has (membrane, clip, output at the end of the step)."""
    return op.kind in ("membrane", "clip") or (op.kind == "output" and op.detail.get("end", False))


def _symbolic(ops: list[Op]) -> list[Op]:
    """The fixed operations of a unit with their micro-steps as the kind type's parameters."""
    return [Op(op.unit, op.kind, op.reads, op.own, op.writes, op.group, op.value, op.detail, STEP_PARAMETERS[op.kind])
            if _fixed(op) else op for op in ops]


def _plain_ops(kind: str, s: _Settings) -> list[Op]:
    """The program of a unit of ``kind`` without statements (its kind's type)."""
    if kind not in DYNAMIC_KINDS:
        return []
    kinds = ["membrane", *(["clip"] if s.range is not None else []), "output"]
    return [Op("", k, (), (), ("g",) if k == "output" else ("v",), 0, detail={"dyn": [], "end": True},
               step=STEP_PARAMETERS[k]) for k in kinds]


def _clip(x: float, bounds: tuple[float, float] | None) -> float:
    if bounds is None:
        return x
    lo, hi = bounds
    x = lo if lo > x else x
    return hi if hi < x else x


def component_types(c: CompiledCircuit, program: Program, units: Iterable[str],
                    initial: Mapping[str, float]) -> TypesResult:
    """The ComponentTypes of ``units`` and their components.

    Parameters
    ----------
    c : CompiledCircuit
        The circuit.
    program : Program
        Its scheduled step (:func:`nwn.export.program.build_program`).
    units : iterable of str
        The units to export.
    initial : mapping
        Initial values that replace ``c.init`` (inputs that hold one value from the start).

    Returns
    -------
    TypesResult
        The text of the types file and one :class:`UnitComponent` per unit.
    """
    s = _settings(c, program)
    nodes = c.graph.nodes
    instance_of = {n: nodes[n].get("instance", "") for n in c.names}
    units = list(units)
    kinds = [k for k in UNIT_KINDS if any(nodes[u]["kind"] == k for u in units)]
    lib = TypeLibrary(s)
    plain: dict[str, str] = {}
    for kind in kinds:
        e = _Emitter("", kind, s, instance_of)
        for op in _plain_ops(kind, s):
            e.op(op)
        body = e.dynamics([])
        plain[kind] = "\n".join(body)
        lib.kind_type(kind, body)
    by_unit: dict[str, list[Op]] = {}
    for op in program.ops:
        by_unit.setdefault(op.unit, []).append(op)
    result = TypesResult("", kinds=kinds)
    for unit in units:
        i = c.index(unit)
        kind = nodes[unit]["kind"]
        ops = by_unit.get(unit, [])
        e = _Emitter(unit, kind, s, instance_of)
        for op in _symbolic(ops):
            e.op(op)
        slot_lines = [f'      <DerivedVariable name="{name}" dimension="none" '
                      f'select="synapses[slot=\'{name}\']/I" reduce="add"/>' for name in e.slots]
        body = e.dynamics(slot_lines)
        v0 = float(initial.get(unit, c.init[i]))
        params = {"v0": v0, "a0": float(c.iapp_init[i]), "g0": _clip(v0, s.output_range)}
        if kind in DYNAMIC_KINDS:
            vmax = float(c.vmax[i])
            has = vmax != float("inf")
            params.update(cm=float(c.cm[i]), hasmax=1.0 if has else 0.0, vmax=vmax if has else 0.0)
            params.update({STEP_PARAMETERS[op.kind]: float(op.step) for op in ops if _fixed(op)})
        if kind == "bandpass":
            m = int(list(c.bandpass_units).index(i))
            params.update(rise=float(c.bandpass_rise[m]), fall=float(c.bandpass_fall[m]))
        if "\n".join(body) == plain[kind] and not e.params:
            type_name = kind_type_name(kind)
        else:
            local = nodes[unit].get("local") or unit
            module = nodes[unit].get("module") or "global"
            type_name = lib.unit_type(kind, f"{module}.{local}", [p for p, _ in e.params], body)
        params.update(e.params)
        result.components[unit] = UnitComponent(unit, type_name, params, dict(e.slots))
    header = [f'<Lems description="LEMS ComponentTypes of nwn circuit {c.name}: one per unit kind '
              f'({", ".join(kinds)}), one per distinct per-step program">', "",
              *(f'  <Include file="{f}"/>' for f in CORE_INCLUDES), "",
              _link_types(s, [r.var for comp in result.components.values() for r in comp.slots.values()
                              if r.var not in LINK_TYPES]), ""]
    result.text = "\n".join(header + ["\n\n".join(lib.texts), "", "</Lems>", ""])
    return result


def kinds_without_type() -> list[str]:
    """Kinds of the registry that no rule above turns into a type (empty: all have one).

    Returns
    -------
    list of str
    """
    handled = set(DYNAMIC_KINDS) | set(STATELESS_KINDS)
    return [k for k in UNIT_KINDS if k not in handled]
