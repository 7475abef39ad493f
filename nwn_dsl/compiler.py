"""From the flattened graph to the arrays the engine steps.

The compiled circuit holds per-unit vectors (membrane constants, bounds, initial values),
index sets per unit kind, the static excitatory and inhibitory weights as scipy CSR
matrices (row = postsynaptic unit), the modulated synapses, the injection list in its
exact order, and one bytecode program per phase of the step (see docs/language.md).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp

from . import bytecode as bc
from . import expr as ex
from .errors import suggest
from .kinds import DYNAMIC_KINDS, KIND_CODES, PROGRAM_OF_PHASE, PROGRAM_PHASES, STATEMENT_PHASES
from .raw import parse_synapse_key, synapse_key
from .statements import Action, Statement

if TYPE_CHECKING:
    from collections.abc import Collection

    import networkx as nx

__all__ = ["HASHED_ARRAYS", "PROGRAM_CONSTANTS", "CompiledCircuit", "compile_graph", "KIND_CODES", "PROGRAM_PHASES"]

#: The arrays :meth:`CompiledCircuit.content_hash` covers, in order (dotted: an attribute of one).
HASHED_ARRAYS = ("kind", "init", "iapp_init", "cm", "vmax", "bandpass_units", "bandpass_rise", "bandpass_fall",
                 "input_units", "we.indptr", "we.indices", "we.data", "wi.indptr", "wi.indices", "wi.data",
                 "dyn_post", "dyn_pre", "dyn_excitatory", "inj_source", "inj_target", "inj_gain", "reset_units")
#: The name that makes :meth:`CompiledCircuit.content_hash` leave out the programs' constants.
PROGRAM_CONSTANTS = "program_constants"


@dataclass
class CompiledCircuit:
    """The arrays and programs of one circuit, ready for :class:`simulate.Engine`.

    Attributes
    ----------
    names : list of str
        Flat unit names; the index of a unit in every array.
    kind, init, iapp_init, cm, vmax, unit_ref : numpy.ndarray, shape (N,)
        Per unit: kind code, initial value, constant applied current, membrane constant, upper
        bound before the band-pass stage, reference number (-1: none).
    we, wi : scipy.sparse.csr_matrix, shape (N, N)
        Static excitatory and inhibitory weights, row = post-synaptic unit.
    dyn_post, dyn_pre, dyn_excitatory, dyn_names
        The modulated (per-step) synapses.
    inj_source, inj_target, inj_gain, inj_names
        The couplings' injections.
    input_names, input_channels
        Input units and the body sensor each is bound to.
    output_names, output_commands
        Outputs and the body command each drives.
    programs : dict of str to Program
        Bytecode per phase of the step.
    graph : networkx.MultiDiGraph
        The flattened graph it was compiled from.
    run_settings, recordings, params, instance_params, files, overlays
        What the run needs besides the arrays.

    See Also
    --------
    nwn_dsl.api.compile_circuit : makes one from a circuit file.
    """

    name: str
    names: list[str]
    kind: np.ndarray  # [N] int codes, see KIND_CODES
    init: np.ndarray  # [N]
    iapp_init: np.ndarray  # [N] applied currents at the start (constant ``iapp:`` of units)
    cm: np.ndarray  # [N]
    vmax: np.ndarray  # [N] upper bound before the band-pass stage (inf if none)
    unit_ref: np.ndarray  # [N] reference number or -1
    dynamic_units: np.ndarray  # indices of leaky, bandpass and population units
    bandpass_units: np.ndarray
    bandpass_rise: np.ndarray
    bandpass_fall: np.ndarray
    input_units: np.ndarray
    late_clip_units: np.ndarray  # units before_clip conditions write or read (clipped after that phase)
    input_names: list[str]  # flat unit names of the input units
    input_channels: list[str | None]  # bound sensor channel per input (None: set by the runner)
    we: sp.csr_matrix  # static excitatory weights [N, N], row = post
    wi: sp.csr_matrix  # static inhibitory weights
    dyn_post: np.ndarray  # modulated / scaled synapses
    dyn_pre: np.ndarray
    dyn_excitatory: np.ndarray  # bool
    dyn_names: list[str]
    inj_source: np.ndarray
    inj_target: np.ndarray
    inj_gain: np.ndarray
    inj_names: list[str]
    reset_units: np.ndarray
    output_names: list[str]
    output_commands: list[str | None]
    programs: dict[str, bc.Program]
    dynamics: dict
    graph: nx.MultiDiGraph
    recordings: dict = field(default_factory=dict)
    #: Run settings of the ``run:`` blocks, with their sources (not part of the content hash).
    run_settings: dict = field(default_factory=dict)
    files: list[str] = field(default_factory=list)
    overlays: list[str] = field(default_factory=list)
    params: dict = field(default_factory=dict)
    #: Parameter values per instance (``instance_params`` of the graph), for the manifest.
    instance_params: dict = field(default_factory=dict)
    _index: dict[str, int] = field(default_factory=dict, repr=False)

    # -- the graph on first use ------------------------------------------------------------------
    # A circuit read from the cache carries its graph packed (deflated JSON) and unpacks it when
    # ``graph`` is first read: a run from the cache never needs it, nor networkx.
    @classmethod
    def with_lazy_graph(cls, fields: dict[str, Any], packed_graph: bytes) -> CompiledCircuit:
        """A circuit from its field values and its packed graph (:func:`nwn_dsl.codec.pack_graph`)."""
        circuit = cls.__new__(cls)
        circuit.__dict__.update(fields)
        circuit.__dict__["_packed_graph"] = packed_graph
        return circuit

    def __getattr__(self, name: str) -> Any:
        pending = self.__dict__.get("_packed_graph")
        if name != "graph" or pending is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        from .codec import unpack_graph

        graph = self.__dict__["graph"] = unpack_graph(pending)
        del self.__dict__["_packed_graph"]
        return graph

    # -- lookup --------------------------------------------------------------------------------
    @property
    def n_units(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of a flat unit name (``FL.alpha.pro.mn``)."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"no unit '{name}'{suggest(name, self._index)}") from None

    def indices(self, names: list[str]) -> np.ndarray:
        return np.array([self.index(n) for n in names], dtype=np.int64)

    def unit_name(self, index: int) -> str:
        return self.names[index]

    @property
    def steps_per_tick(self) -> int:
        return int(self.dynamics["steps_per_tick"])

    @property
    def dt(self) -> float:
        return float(self.dynamics["dt"])

    # -- summary and hash ----------------------------------------------------------------------
    def summary(self) -> dict:
        kinds = {k: int(np.sum(self.kind == code)) for k, code in KIND_CODES.items()}
        g = self.graph
        signs: dict[str, int] = {}
        for _, attrs in g.nodes(data=True):
            key = attrs.get("sign") or "none"
            signs[key] = signs.get(key, 0) + 1
        syn = [d for _, _, d in g.edges(data=True) if d["kind"] == "synapse"]
        statements: list[Statement] = g.graph["statements"]
        conditions = {s.group for s in statements if s.group[1] == "condition"}
        return {
            "name": self.name,
            "units": self.n_units,
            "units_by_kind": kinds,
            "units_by_sign": signs,
            "synapses": len(syn),
            "synapses_excitatory": sum(1 for d in syn if d["sign"] == "excitatory"),
            "synapses_inhibitory": sum(1 for d in syn if d["sign"] == "inhibitory"),
            "modulated_synapses": len(self.dyn_names),
            "conditions": g.graph.get("declared_conditions", len(conditions)),
            "conditions_active": len(conditions),
            "condition_instances": sum(1 for s in statements if s.group[1] == "condition"),
            "injections": len(self.inj_names),
            "outputs": len(self.output_names),
            "inputs": len(self.input_names),
            "modules": {m: sum(1 for i in g.graph["instances"].values() if i == m) for m in g.graph["modules"]},
            "instances": list(g.graph["instances"]),
            "instructions": {p: len(prog.code) for p, prog in self.programs.items()},
            "hash": self.content_hash(),
        }

    def content_hash(self, exclude: Collection[str] = ()) -> str:
        """SHA-256 over everything that determines the dynamics (same inputs → same hash).

        ``exclude`` leaves out arrays named in :data:`HASHED_ARRAYS` and, with
        ``"program_constants"``, the constants of the programs: the engine batches copies whose
        hashes agree without the numbers it keeps per copy.
        """
        unknown = set(exclude) - set(HASHED_ARRAYS) - {PROGRAM_CONSTANTS}
        if unknown:
            raise ValueError(f"content_hash: cannot exclude {sorted(unknown)}; choose from {HASHED_ARRAYS}")
        h = hashlib.sha256()
        for name in HASHED_ARRAYS:
            if name in exclude:
                continue
            value: Any = self
            for part in name.split("."):
                value = getattr(value, part)
            a = np.ascontiguousarray(value)
            h.update(str(a.dtype).encode())
            h.update(str(a.shape).encode())
            h.update(a.tobytes())
        for phase in PROGRAM_PHASES:
            code, idx, consts = self.programs[phase].arrays()
            for arr in (code, idx) if PROGRAM_CONSTANTS in exclude else (code, idx, consts):
                h.update(np.ascontiguousarray(arr).tobytes())
        h.update(json.dumps([self.names, self.input_channels, self.output_commands, self.dynamics],
                            sort_keys=True, default=str).encode())
        return h.hexdigest()


# ----------------------------------------------------------------------------- compile


def compile_graph(g: nx.MultiDiGraph) -> CompiledCircuit:
    """Compile a flattened graph into arrays and bytecode.

    Parameters
    ----------
    g : networkx.MultiDiGraph
        From :func:`nwn_dsl.graph.build_graph`.

    Returns
    -------
    CompiledCircuit

    Raises
    ------
    CircuitError
        Problems found while compiling (every one, located).
    """
    names = list(g.nodes)
    index = {n: i for i, n in enumerate(names)}
    nodes = [g.nodes[n] for n in names]
    n = len(names)
    dyn = g.graph["dynamics"]
    kind = np.array([KIND_CODES[a["kind"]] for a in nodes], dtype=np.int64)
    init = np.array([a["init"] for a in nodes], dtype=np.float64)
    cm = np.array([a["cm"] for a in nodes], dtype=np.float64)
    vmax = np.array([np.inf if a.get("max") is None else a["max"] for a in nodes], dtype=np.float64)
    refs = np.array([-1 if a.get("ref") is None else a["ref"] for a in nodes], dtype=np.int64)
    bp = [i for i, a in enumerate(nodes) if a["kind"] == "bandpass"]
    twins: dict[int, list[int]] = {}
    for i, a in enumerate(nodes):
        if a.get("twin_of"):
            twins.setdefault(index[a["twin_of"]], []).append(i)

    we, wi, dyn_edges = _synapses(g, index, n)
    dyn_id = {(pre, post, key): k for k, (pre, post, key, _) in enumerate(dyn_edges)}
    inj_src, inj_tgt, inj_gain, inj_names, resets = _injections(g, index, names, twins)

    # programs
    statements, iapp_init = _constant_currents(list(g.graph["statements"]), index, twins, n)
    statements += _weight_statements(dyn_edges)
    outputs: list[str] = []
    commands: list[str | None] = []
    for s in statements:
        if s.phase == "outputs":
            outputs.append(s.actions[0].target)
            commands.append(s.extra.get("command"))
    output_index = {name: i for i, name in enumerate(outputs)}
    local = {name: (a.get("local") or name) for name, a in zip(names, nodes)}
    programs = {p: bc.Program() for p in PROGRAM_PHASES}
    order = {phase: i for i, phase in enumerate(STATEMENT_PHASES)}
    statements.sort(key=lambda s: order[s.phase])  # stable: weights stay behind the graph's pre statements
    for group in _groups(statements):
        program = programs[PROGRAM_OF_PHASE[group[0].phase]]
        _compile_group(group, program, index, local, twins, dyn_id, output_index, g)

    inputs = [i for i, a in enumerate(nodes) if a["kind"] == "input"]
    return CompiledCircuit(
        name=g.graph["name"], names=names, kind=kind, init=init, iapp_init=iapp_init, cm=cm, vmax=vmax, unit_ref=refs,
        dynamic_units=np.array([i for i, a in enumerate(nodes) if a["kind"] in DYNAMIC_KINDS],
                               dtype=np.int64),
        bandpass_units=np.array(bp, dtype=np.int64),
        bandpass_rise=np.array([nodes[i]["rise"] for i in bp], dtype=np.float64),
        bandpass_fall=np.array([nodes[i]["fall"] for i in bp], dtype=np.float64),
        input_units=np.array(inputs, dtype=np.int64),
        late_clip_units=_late_clip_units(statements, index, twins),
        input_names=[names[i] for i in inputs],
        input_channels=[nodes[i].get("sensor") for i in inputs],
        we=we, wi=wi,
        dyn_post=np.array([index[post] for _, post, _, _ in dyn_edges], dtype=np.int64),
        dyn_pre=np.array([index[pre] for pre, _, _, _ in dyn_edges], dtype=np.int64),
        dyn_excitatory=np.array([d["sign"] == "excitatory" for *_, d in dyn_edges], dtype=np.bool_),
        dyn_names=[synapse_key(pre, post, d["sign"]) for pre, post, _, d in dyn_edges],
        inj_source=np.array(inj_src, dtype=np.int64), inj_target=np.array(inj_tgt, dtype=np.int64),
        inj_gain=np.array(inj_gain, dtype=np.float64), inj_names=inj_names,
        reset_units=np.array(resets, dtype=np.int64),
        output_names=outputs, output_commands=commands, programs=programs, dynamics=dict(dyn), graph=g,
        recordings=g.graph.get("recordings", {}), run_settings=g.graph.get("run", {}), files=g.graph.get("files", []),
        overlays=g.graph.get("overlays", []), params=g.graph.get("params", {}),
        instance_params=g.graph.get("instance_params", {}), _index=index,
    )


def _synapses(g: nx.MultiDiGraph, index: dict[str, int], n: int):
    """Static excitatory and inhibitory CSR matrices, and the modulated or scaled edges apart."""
    scaled = _scaled_edges(g, index)
    rows = {"excitatory": ([], [], []), "inhibitory": ([], [], [])}
    dyn_edges = []
    for pre, post, key, d in g.edges(keys=True, data=True):
        if d["kind"] != "synapse":
            continue
        if d["modulated"] or (pre, post, key) in scaled:
            dyn_edges.append((pre, post, key, d))
        else:
            r, c, v = rows[d["sign"]]
            r.append(index[post])
            c.append(index[pre])
            v.append(d["weight"])
    return _csr(rows["excitatory"], n), _csr(rows["inhibitory"], n), dyn_edges


def _injections(g: nx.MultiDiGraph, index: dict[str, int], names: list[str], twins: dict[int, list[int]]):
    """Injection sources, targets (twins included), gains, labels and reset units, in their exact order."""
    injections = sorted(((d["order"], u, v, d) for u, v, d in g.edges(data=True) if d["kind"] == "injection"),
                        key=lambda t: t[0])
    inj_src, inj_tgt, inj_gain, inj_names, resets = [], [], [], [], []
    for _, u, v, d in injections:
        for target in [index[v]] + twins.get(index[v], []):
            inj_src.append(index[u])
            inj_tgt.append(target)
            inj_gain.append(d["gain"])
            inj_names.append(f"{d['rule']}: {u} -> {names[target]}")
            if d["reset"] and target not in resets:
                resets.append(target)
    return inj_src, inj_tgt, inj_gain, inj_names, resets


def _constant_currents(statements: list[Statement], index, twins, n: int) -> tuple[list[Statement], np.ndarray]:
    """Move constant unit currents that nothing else writes out of the step program.

    ``iapp: 50`` on a unit holds from the start; re-writing it every step would change
    nothing, so it becomes the unit's initial applied current instead.
    """
    written: dict[str, int] = {}
    for s in statements:
        for a in s.actions:
            if a.kind == "iapp":
                written[a.target] = written.get(a.target, 0) + 1
    iapp_init = np.zeros(n)
    kept = []
    for s in statements:
        a = s.actions[0] if len(s.actions) == 1 else None
        if (s.phase == "pre_units" and a is not None and a.kind == "iapp" and isinstance(a.value, ex.Num)
                and written[a.target] == 1):
            i = index[a.target]
            for j in [i] + twins.get(i, []):
                iapp_init[j] = a.value.value
            continue
        kept.append(s)
    return kept, iapp_init


def _late_clip_units(statements: list[Statement], index, twins) -> np.ndarray:
    """Units that before_clip conditions write or read: their range clip must wait for that phase."""
    units: set[int] = set()

    def add(name: str) -> None:
        if name in index:
            i = index[name]
            units.update([i] + twins.get(i, []))

    for s in statements:
        if s.phase != "before_clip":
            continue
        nodes = [a.value for a in s.actions] + ([s.when] if s.when is not None else [])
        for node in nodes:
            for name, in_iapp in ex.names_in_context(node):
                if not in_iapp:
                    add(name.id)
        for a in s.actions:
            if a.kind == "set":
                add(a.target)
    return np.array(sorted(units), dtype=np.int64)


def _csr(rcv: tuple[list, list, list], n: int) -> sp.csr_matrix:
    r, c, v = rcv
    order = np.lexsort((np.asarray(c, dtype=np.int64), np.asarray(r, dtype=np.int64))) if r else np.array([], int)
    r_s = np.asarray(r, dtype=np.int64)[order]
    c_s = np.asarray(c, dtype=np.int64)[order]
    v_s = np.asarray(v, dtype=np.float64)[order]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.add.at(indptr, r_s + 1, 1)
    indptr = np.cumsum(indptr)
    return sp.csr_matrix((v_s, c_s, indptr), shape=(n, n))


def _scaled_edges(g: nx.MultiDiGraph, index: dict[str, int]) -> set:
    """Edges targeted by a ``scale`` action (they need per-copy weights)."""
    found = set()
    for s in g.graph["statements"]:
        for a in s.actions:
            if a.kind == "scale":
                found.update(_scale_targets(g, a.target))
    return found


def _scale_targets(g: nx.MultiDiGraph, target: str) -> list[tuple[str, str, str]]:
    instance, key = target.split("|", 1)
    pre, post, _ = parse_synapse_key(key, None)
    prefix = f"{instance}." if instance else ""
    pre, post = prefix + pre, prefix + post
    edges = [(pre, post, f"syn:{key}")]
    for twin, attrs in g.nodes(data=True):
        if attrs.get("twin_of") == post:
            edges.append((pre, twin, f"syn:{key}"))
    return edges


def _weight_statements(dyn_edges) -> list[Statement]:
    """One statement per modulated or scaled synapse, grouped over instances."""
    result = []
    for pre, post, key, d in dyn_edges:
        value = d["weight_expr"] if d["modulated"] else ex.Num(d["weight"])
        group = (d["module"], "weight", d["synapse"], bool(d.get("twin_copy")))
        result.append(Statement("weights", group, post.split(".", 1)[0] if "." in post else "", None,
                                [Action("weight", d["synapse"], value)], None, f"weight {d['synapse']}",
                                extra={"dyn": (pre, post, key)}, seq=group))
    result.sort(key=lambda s: s.seq)
    return result


def _groups(statements: list[Statement]) -> list[list[Statement]]:
    """Consecutive statements of one declaration (same group key) form one group."""
    groups: list[list[Statement]] = []
    for s in statements:
        if groups and groups[-1][0].group == s.group and groups[-1][0].phase == s.phase:
            groups[-1].append(s)
        else:
            groups.append([s])
    return groups


def _compile_group(group: list[Statement], program: bc.Program, index, local, twins, dyn_id, output_index,
                   g: nx.MultiDiGraph) -> None:
    # Partition lanes by the shape of their expressions, keeping the original order.
    partitions: dict[str, list[Statement]] = {}
    for s in group:
        key = "|".join([bc.shape_of(s.when, local) if s.when is not None else "-"]
                       + [f"{a.kind}:{len(twins.get(index.get(a.target, -1), []))}:{bc.shape_of(a.value, local)}"
                          for a in s.actions])
        partitions.setdefault(key, []).append(s)
    for lanes in partitions.values():
        lc = bc.LaneCompiler(program, index)
        mask = lc.mask([s.when for s in lanes]) if lanes[0].when is not None else None
        for k, action in enumerate(lanes[0].actions):
            values = [s.actions[k].value for s in lanes]
            value = lc.expression(values)
            kind = action.kind
            if kind == "weight":
                lc.store(kind, value, [dyn_id[s.extra["dyn"]] for s in lanes], mask)
            elif kind == "scale":
                per_lane = [_scale_targets(g, s.actions[k].target) for s in lanes]
                for j in range(len(per_lane[0])):
                    lc.store(kind, value, [dyn_id[edges[j]] for edges in per_lane], mask)
            elif kind == "acc":
                lc.store(kind, value, [output_index[s.actions[k].target] for s in lanes], mask)
            else:
                targets = [index[s.actions[k].target] for s in lanes]
                lc.store(kind, value, targets, mask)
                for j in range(len(twins.get(targets[0], []))):
                    lc.store(kind, value, [twins[t][j] for t in targets], mask)

