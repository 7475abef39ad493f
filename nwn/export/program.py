"""One step of a compiled circuit as operations of single units, scheduled into micro-steps.

LEMS advances every component once per time step, one after the other, and a component writes
only its own state. nwn's step (docs/language.md, "One step, exactly") is a sequence: currents
and clamps, ``pre`` conditions, population codes, synapses and membranes, ``before_clip``
conditions, the clip, ``after_clip`` and ``post`` conditions, injections, ``after_injections``
conditions; within a phase one statement after the other, each seeing the writes before it.

The export splits every nwn step into ``K`` LEMS steps, the *micro-steps*, and gives each
operation one of them. A component reads other units through read connections, evaluated when
jLEMS advances it, in an order the export does not control; so no unit may read a value in a
micro-step in which that value is written. An operation that reads what another unit wrote
earlier in the step runs in a later micro-step (read after write); one that overwrites what
another unit read earlier in the step runs in a later micro-step too (write after read); the
operations of one unit keep their order and read its own state live. Synapses read a unit's
output ``g`` (its value clipped to ``output_range``), which the unit updates after its pre-phase
writes and at the end of the step, apart from its value ``v``: so a membrane update (which writes
``v``) never clashes with another unit's synaptic sum (which reads ``g``). A
*simultaneous group* (the membranes of all units, the elements of one population code, the
copies of one action onto a unit and its twins) reads before any of its members writes, as the
engines do. A unit's reads of itself through its own synapses are evaluated at the start of
its micro-step, before its own writes.

Nothing here knows LEMS: :mod:`nwn.export.lems` turns the scheduled operations into dynamics.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from nwn_dsl import expr as ex
from nwn_dsl.compiler import CompiledCircuit
from nwn_dsl.kinds import DYNAMIC_KINDS, KIND_CODES
from nwn_dsl.model import BUILTINS
from nwn_dsl.statements import Statement

__all__ = ["DynSynapse", "Op", "Program", "Ref", "build_program", "expression_refs", "outside_reads", "part_units",
           "schedule"]

#: Statement phases run by the program, in the order of the step (outputs change no state).
_PRE, _AFTER_MEMBRANE, _LATE = ("pre_units", "pre"), ("before_clip",), ("after_clip", "post")


@dataclass(frozen=True)
class Ref:
    """A value of a unit that another component reads: its state ``v`` or applied current ``i``.

    Attributes
    ----------
    unit : str
        The unit whose value is read.
    var : str
        ``v`` (state) or ``i`` (applied current).
    """

    unit: str
    var: str  # "v" | "i"


@dataclass(frozen=True)
class DynSynapse:
    """A synapse whose weight is computed every step: modulated, or scaled by a ``pre`` condition.

    Attributes
    ----------
    index : int
        Its position in the compiled ``dyn_*`` arrays (the order of the sums).
    pre, post : str
        The synapse's units.
    excitatory : bool
    weight : nwn_dsl.expr.Node
        The weight's expression, or the static weight as a number.
    scaled : bool
        Scaled by a ``pre`` condition.
    key : str
        The synapse as written (``pre -> post``).
    """

    index: int  # position in the compiled dyn_* arrays (the order of the sums)
    pre: str
    post: str
    excitatory: bool
    weight: ex.Node  # the expression, or the static weight as a number
    scaled: bool
    key: str  # the synapse as written (``pre -> post``)


@dataclass
class Op:
    """One operation of one unit (its component) within the step.

    ``reads`` are values of units seen through read connections (other units, and the unit
    itself through its own synapses); ``own`` the unit's variables it reads live; ``writes``
    its variables it changes (``v``, ``i``, ``scale:K``, the latch ``wK`` of a condition,
    ``next``). A condition's ``when`` is evaluated once, by its first target, into a latch that
    the other targets read.

    Attributes
    ----------
    unit : str
        The unit whose component performs the operation.
    kind : str
        What the operation is.
    reads, own, writes
        As above.
    group : int
        Members of one simultaneous group read before any of them writes.
    value, detail
        The expression computed, and per-kind data (the latch of a gated op).
    step : int
        The micro-step, set by :func:`schedule`.
    """

    unit: str
    kind: str
    reads: tuple[Ref, ...]
    own: tuple[str, ...]
    writes: tuple[str, ...]
    group: int
    value: ex.Node | None = None
    detail: dict = field(default_factory=dict)  # "latch" (and its "owner") of a gated op, and per-kind data
    step: int = -1  # the micro-step, set by the schedule


@dataclass
class Program:
    """The scheduled operations of one step, in program order, and the micro-steps they need.

    Attributes
    ----------
    ops : list of Op
        In program order, each with its micro-step.
    micro_steps : int
        LEMS steps per nwn step.
    dyn_synapses : list of DynSynapse
        The synapses whose weights are computed every step.
    """

    ops: list[Op]
    micro_steps: int
    dyn_synapses: list[DynSynapse]

    def ops_of(self, unit: str) -> list[Op]:
        """The operations one unit's component runs, in program order."""
        return [op for op in self.ops if op.unit == unit]


def expression_refs(node: ex.Node, unit: str) -> tuple[list[Ref], list[str]]:
    """The values ``node`` reads when evaluated by ``unit``'s component: (other units, own variables).

    Returns
    -------
    (list of Ref, list of str)
    """
    cross: list[Ref] = []
    own: list[str] = []
    for name, in_iapp in ex.names_in_context(node):
        if name.id in BUILTINS:
            continue
        var = "i" if in_iapp else "v"
        if name.id == unit:
            own.append(var)
        else:
            cross.append(Ref(name.id, var))
    return list(dict.fromkeys(cross)), list(dict.fromkeys(own))


class _Builder:
    """Collects the operations of one step in program order (naive engine order, simulate/naive.py)."""

    def __init__(self, c: CompiledCircuit) -> None:
        self.c = c
        g = c.graph
        self.twins: dict[str, list[str]] = {}
        for name, attrs in g.nodes(data=True):
            if attrs.get("twin_of"):
                self.twins.setdefault(attrs["twin_of"], []).append(name)
        self.ops: list[Op] = []
        self.group = 0
        self.latches: dict[str, int] = {}
        self.dyn = _dyn_synapses(c)
        self.scaled: dict[tuple[str, str], list[DynSynapse]] = {}
        for d in self.dyn:
            if d.scaled:
                self.scaled.setdefault((g.nodes[d.post]["instance"], d.key), []).append(d)

    def _new_group(self) -> int:
        self.group += 1
        return self.group

    def add(self, unit: str, kind: str, group: int, *, reads=(), own=(), writes=(), **kw) -> Op:
        op = Op(unit, kind, tuple(dict.fromkeys(reads)), tuple(dict.fromkeys(own)), tuple(writes), group, **kw)
        self.ops.append(op)
        return op

    # -- statements --------------------------------------------------------------------------
    def statement(self, s: Statement) -> None:
        per_action: list[list[tuple[str, dict]]] = []
        for a in s.actions:
            if a.kind in ("set", "iapp"):
                per_action.append([(u, {}) for u in [a.target, *self.twins.get(a.target, [])]])
            elif a.kind == "scale":
                instance, key = a.target.split("|", 1)
                per_action.append([(d.post, {"synapse": d.index}) for d in self.scaled.get((instance, key), [])])
            else:
                raise ValueError(f"statement '{s.label}': action '{a.kind}' has no place in the program")
        units = list(dict.fromkeys(u for targets in per_action for u, _ in targets))
        latch = owner = None
        if s.when is not None and units:
            # One evaluation, by a target the condition reads (so it reads itself live), else the
            # first target: the other targets read its latch.
            read = {name.id for name in ex.names(s.when)}
            owner = next((u for u in units if u in read), units[0])
            self.latches[owner] = self.latches.get(owner, 0) + 1
            latch = f"w{self.latches[owner]}"
            cross, own = expression_refs(s.when, owner)
            self.add(owner, "when", self._new_group(), reads=cross, own=own, writes=(latch,), value=s.when,
                     detail={"latch": latch})
        for a, targets in zip(s.actions, per_action):
            group = self._new_group()
            for u, detail in targets:
                cross, own = expression_refs(a.value, u)
                if latch is not None:
                    detail = {**detail, "latch": latch, "owner": owner}
                    if u == owner:
                        own.append(latch)
                    else:
                        cross.append(Ref(owner, latch))
                if a.kind == "scale":
                    var = f"scale:{detail['synapse']}"
                    own.append(var)
                else:
                    var = "v" if a.kind == "set" else "i"
                self.add(u, a.kind, group, reads=cross, own=own, writes=(var,), value=a.value, detail=detail)

    # -- the fixed parts of the step ---------------------------------------------------------
    def step_start(self, inputs: Mapping[str, Sequence[tuple[int, float]]]) -> None:
        group = self._new_group()
        for unit, changes in inputs.items():
            self.add(unit, "input", group, writes=("v",), detail={"schedule": list(changes)})
        for d in self.dyn:
            if d.scaled:
                self.add(d.post, "scale_reset", group, writes=(f"scale:{d.index}",), detail={"synapse": d.index})

    def populations(self, statements: Sequence[Statement]) -> None:
        groups: dict[tuple, list[Statement]] = {}
        for s in statements:
            groups.setdefault((s.group, s.instance), []).append(s)
        for members in groups.values():
            group = self._new_group()
            for s in members:
                a = s.actions[0]
                for u in [a.target, *self.twins.get(a.target, [])]:
                    cross, own = expression_refs(a.value, u)
                    self.add(u, "set", group, reads=cross, own=own, writes=("v",), value=a.value)

    def membranes(self) -> None:
        c = self.c
        group = self._new_group()
        dyn_into: dict[str, list[DynSynapse]] = {}
        for d in self.dyn:
            dyn_into.setdefault(d.post, []).append(d)
        for i in np.flatnonzero(np.isin(c.kind, [KIND_CODES[k] for k in DYNAMIC_KINDS])):
            unit = c.names[i]
            reads = [Ref(c.names[j], "g") for w in (c.we, c.wi) for j in w.indices[w.indptr[i]:w.indptr[i + 1]]]
            own = ["v", "i"]
            for d in dyn_into.get(unit, []):
                reads.append(Ref(d.pre, "g"))
                cross, mine = expression_refs(d.weight, unit)
                reads += cross
                own += mine + ([f"scale:{d.index}"] if d.scaled else [])
            self.add(unit, "membrane", group, reads=reads, own=own, writes=("v",),
                     detail={"dyn": dyn_into.get(unit, [])})

    def outputs(self, units: Iterable[str], end: bool) -> None:
        """``g = clip(v, output_range)`` for ``units``: after their pre-phase writes, or at the end of the step."""
        group = self._new_group()
        for unit in units:
            self.add(unit, "output", group, own=("v",), writes=("g",), detail={"end": end})

    def clips(self) -> None:
        if not self.c.dynamics.get("range"):
            return
        group = self._new_group()
        for i in self.c.dynamic_units:
            self.add(self.c.names[i], "clip", group, own=("v",), writes=("v",))

    def injections(self) -> None:
        c = self.c
        group = self._new_group()
        for i in c.reset_units:
            self.add(c.names[i], "reset", group, writes=("v",))
        for s, t, w, label in zip(c.inj_source, c.inj_target, c.inj_gain, c.inj_names):
            source, target = c.names[s], c.names[t]
            reads = [] if source == target else [Ref(source, "v")]
            self.add(target, "inject", self._new_group(), reads=reads, own=("v",), writes=("v",),
                     detail={"source": source, "gain": float(w), "label": label})


def _dyn_synapses(c: CompiledCircuit) -> list[DynSynapse]:
    """The modulated and scaled synapses in the order of the compiled arrays (the order of the sums)."""
    result = []
    g = c.graph
    for k, (pre_i, post_i, exc) in enumerate(zip(c.dyn_pre, c.dyn_post, c.dyn_excitatory)):
        pre, post = c.names[pre_i], c.names[post_i]
        data = next(d for d in g[pre][post].values() if d["kind"] == "synapse")
        weight = data["weight_expr"] if data["modulated"] else ex.Num(float(data["weight"]))
        result.append(DynSynapse(k, pre, post, bool(exc), weight, not data["modulated"], data["synapse"]))
    return result


def _membrane_reads(c: CompiledCircuit) -> list[list[Ref]]:
    """The units whose output (``g``) the membranes read: presynaptic units of static and per-step synapses."""
    pres = [[Ref(c.names[j], "g") for j in w.indices] for w in (c.we, c.wi)]
    return pres + [[Ref(c.names[j], "g") for j in c.dyn_pre]]


def _constant_current_statements(statements: Sequence[Statement]) -> set[int]:
    """Positions of the ``iapp: NUMBER`` statements the compiler turned into initial currents.

    A constant unit current that nothing else writes holds from the start
    (``CompiledCircuit.iapp_init``); re-writing it every step would change nothing.
    """
    written: dict[str, int] = {}
    for s in statements:
        for a in s.actions:
            if a.kind == "iapp":
                written[a.target] = written.get(a.target, 0) + 1
    return {k for k, s in enumerate(statements)
            if s.phase == "pre_units" and len(s.actions) == 1 and s.actions[0].kind == "iapp"
            and isinstance(s.actions[0].value, ex.Num) and written[s.actions[0].target] == 1}


def build_program(c: CompiledCircuit, written_inputs: Mapping[str, Sequence[tuple[int, float]]] | None = None
                  ) -> Program:
    """The operations of one step of ``c`` in program order, scheduled into micro-steps.

    Parameters
    ----------
    c : CompiledCircuit
        The circuit (its graph's statements, synapses, injections and dynamics).
    written_inputs : mapping, optional
        Input units the export writes at the start of a control tick, each with its values as
        ``(first tick, value)`` changes; inputs not named hold their value from the start.

    Returns
    -------
    Program
        The operations with their micro-steps and ``micro_steps`` (``K``).
    """
    b = _Builder(c)
    statements = list(c.graph.graph["statements"])
    skipped = _constant_current_statements(statements)
    b.step_start(written_inputs or {})
    for k, s in enumerate(statements):
        if s.phase in _PRE and k not in skipped:
            b.statement(s)
    b.populations([s for s in statements if s.phase == "population"])
    read_as_output = {r.unit for op in _membrane_reads(c) for r in op}
    pre_written = [u for u in c.names if u in read_as_output and any(op.unit == u and "v" in op.writes for op in b.ops)]
    b.outputs(pre_written, end=False)
    b.membranes()
    for s in statements:
        if s.phase in _AFTER_MEMBRANE:
            b.statement(s)
    b.clips()
    for phase in _LATE:
        for s in statements:
            if s.phase == phase:
                b.statement(s)
    b.injections()
    for s in statements:
        if s.phase == "after_injections":
            b.statement(s)
    dynamic = set(np.asarray(c.names)[c.dynamic_units])
    b.outputs([u for u in c.names if u in dynamic or (u in read_as_output and u in {op.unit for op in b.ops
                                                                                     if "v" in op.writes})], end=True)
    return Program(b.ops, schedule(b.ops), b.dyn)


def schedule(ops: Sequence[Op]) -> int:
    """Give every op its micro-step (ASAP in program order); return the number of micro-steps.

    Rules (module docstring): read after a write → a later micro-step; write after another
    unit's read → a later micro-step; one unit's ops in order. The members of a simultaneous
    group read before any of them writes: their reads are placed first, then their writes.

    Returns
    -------
    int
        Micro-steps per nwn step.
    """
    last_write: dict[tuple[str, str], int] = {}
    readers: dict[tuple[str, str], list[tuple[int, str]]] = {}
    unit_at: dict[str, int] = {}
    i = 0
    while i < len(ops):
        j = i
        while j < len(ops) and ops[j].group == ops[i].group:
            j += 1
        members = ops[i:j]
        for op in members:
            step = unit_at.get(op.unit, 0)
            for r in op.reads:
                if (r.unit, r.var) in last_write:
                    step = max(step, last_write[(r.unit, r.var)] + 1)
            for w in op.writes:
                for at, reader in readers.get((op.unit, w), []):
                    if reader != op.unit:
                        step = max(step, at + 1)
            op.step = step
        _order_group(members)
        for op in members:
            unit_at[op.unit] = max(unit_at.get(op.unit, 0), op.step)
            for r in op.reads:
                readers.setdefault((r.unit, r.var), []).append((op.step, op.unit))
        for op in members:
            for w in op.writes:
                last_write[(op.unit, w)] = max(last_write.get((op.unit, w), 0), op.step)
                readers[(op.unit, w)] = []
        i = j
    return max((op.step for op in ops), default=0) + 1


def _order_group(members: Sequence[Op]) -> None:
    """Within a simultaneous group: a member that writes what another member reads goes later.

    So every member reads the values from before the group; ops of one unit keep their order.
    """
    written = {(op.unit, w): op for op in members for w in op.writes}
    changed = True
    while changed:
        changed = False
        last: dict[str, int] = {}
        for op in members:
            if op.step < last.get(op.unit, 0):
                op.step, changed = last[op.unit], True
            last[op.unit] = op.step
            for r in op.reads:
                writer = written.get((r.unit, r.var))
                if writer is not None and writer.unit != op.unit and writer.step <= op.step:
                    writer.step, changed = op.step + 1, True


def part_units(c: CompiledCircuit, instances: Sequence[str]) -> list[str]:
    """The units of ``instances`` and the global units, in circuit order.

    Returns
    -------
    list of str
    """
    nodes = c.graph.nodes
    keep = set(instances)
    return [n for n in c.names if nodes[n].get("instance", "") in keep or not nodes[n].get("instance")]


def outside_reads(program: Program, units: Iterable[str]) -> dict[str, list[str]]:
    """For a part of the circuit: the units outside it that its units read (unit → outside units).

    Returns
    -------
    dict
        Unit of the part → the units outside the part it reads (empty: the part is closed).
    """
    inside = set(units)
    found: dict[str, list[str]] = {}
    for op in program.ops:
        if op.unit in inside:
            for r in op.reads:
                if r.unit not in inside:
                    found.setdefault(op.unit, []).append(r.unit)
    return {u: list(dict.fromkeys(v)) for u, v in found.items()}
