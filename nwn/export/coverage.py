"""How every construct of the circuit language appears in a NeuroML/LEMS export, or why it does not.

The keys name the constructs as the language's registries do (the unit kinds and phases of
:mod:`nwn_dsl.kinds`, the fields of the schema models, the operators and functions of the
expression grammar, the document keys of the loader, the run-block keys); the test
``tests/test_export_neuroml.py`` derives the list from those registries and fails on a construct
missing here, so a new construct of the language needs a line in this table. Constructs that
do not export, or only approximately, are what ``UNSUPPORTED.md`` lists.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["APPROXIMATE", "COMPILED", "COVERAGE", "EXPORTED", "NOT_EXPORTED", "Entry", "unsupported"]

EXPORTED = "exported"
COMPILED = "resolved by the compiler"
APPROXIMATE = "approximate"
NOT_EXPORTED = "not exported"


@dataclass(frozen=True)
class Entry:
    """One construct: its status and how it maps (or why it has no LEMS form).

    Attributes
    ----------
    status : str
        ``exported``, ``compiled`` (expanded before the export), ``approximate`` or ``not exported``.
    how : str
        How it maps to LEMS, or why it does not.
    """

    status: str
    how: str


def _e(how: str) -> Entry:
    return Entry(EXPORTED, how)


def _c(how: str = "expanded before the export; the export is of the flattened, compiled circuit") -> Entry:
    return Entry(COMPILED, how)


#: Measured (Java 17, numpy 2) on 250,000 arguments in [-1e6, 1e6]; docs/interchange.md.
_TRIG = ("they differ for 0.17 % of the arguments, by one unit in the last place (at most 1.1e-16); circuits "
         "that use sin or cos only in parameter expressions (folded by the compiler) are exact")
_META = "metadata, not part of the dynamics: a property of the unit's population"
_BODY = ("the body loop is not part of the export: outputs are motor commands that nwn's runner sums over a "
         "control tick and sends to the body, which LEMS does not have")

COVERAGE: dict[str, Entry] = {
    # ---- unit kinds (nwn_dsl.kinds.UNIT_KINDS) ----
    "kind:leaky": _e("ComponentType nwn_leaky: membrane update with capped sums, subnormal flush, lower bound, max, "
                     "range clip and output at their micro-steps"),
    "kind:bandpass": _e("ComponentType nwn_bandpass: nwn_leaky with the non-linear high-pass stage (state aux, out)"),
    "kind:population": _e("ComponentType nwn_population; each element gets the thermometer code of its driver as a "
                          "per-step program"),
    "kind:input": _e("ComponentType nwn_input: holds its value; a value that changes during the run (a velocity "
                     "schedule) is written at the start of each control tick"),
    "kind:constant": _e("ComponentType nwn_constant: holds its value until a condition sets it"),
    # ---- unit fields (nwn_dsl.schema.UnitSpec) ----
    "unit.name": _e("population id (dots become underscores) and the population's notes"),
    "unit.kind": _e("the unit's ComponentType (its kind's, or a per-step program extending it)"),
    "unit.sign": _e("the synapse component of its outgoing synapses: nwn_excitatory or nwn_inhibitory"),
    "unit.init": _e("parameter v0"),
    "unit.cm": _e("parameter cm"),
    "unit.max": _e("parameters hasmax and vmax"),
    "unit.iapp": _e("parameter a0 (a number) or a StateAssignment of a in the pre micro-steps (an expression)"),
    "unit.clamp": _e("a StateAssignment of v in the pre micro-steps"),
    "unit.bandpass": _e("parameters rise and fall of nwn_bandpass"),
    "unit.size": _e("one population (and component) per element NAME.i"),
    "unit.driver": _e("per-step program of each element: v = 1 if i < driver else 0"),
    "unit.sensor": Entry(APPROXIMATE, "input value: the body's sensor at the run's posture, held for the whole run "
                                      "(exact for a frozen body; the closed loop with a simulated body is not "
                                      "exported)"),
    "unit.twin_of": _e("a component of its own that receives copies of the original's synapses and writes"),
    "unit.ref": _e(_META),
    "unit.group": _e(_META),
    "unit.label": _e(_META),
    "unit.colour": Entry(NOT_EXPORTED, "presentation only (diagrams)"),
    "unit.doc": Entry(NOT_EXPORTED, "documentation only"),
    "bandpass.rise": _e("parameter rise"),
    "bandpass.fall": _e("parameter fall"),
    # ---- synapses ----
    "synapse:static": _e("continuousConnectionInstanceW with the weight; jLEMS sums each unit's synapses in nwn's "
                         "order"),
    "synapse:modulated": _e("the post unit reads the pre unit's output and computes weight x output in its membrane "
                            "micro-step"),
    # ---- conditions (nwn_dsl.schema.ConditionSpec, nwn_dsl.kinds.CONDITION_PHASES) ----
    "condition.name": Entry(NOT_EXPORTED, "documentation only (the generated types name their units)"),
    "condition.phase": _e("the micro-steps the condition's operations are scheduled in (nwn.export.program)"),
    "condition.when": _e("an OnCondition test, evaluated once into a latch w<k> before the actions"),
    "condition.set": _e("StateAssignment of v, gated by the latch"),
    "condition.iapp": _e("StateAssignment of a, gated by the latch"),
    "condition.scale": _e("a per-step factor s<k> of the synapse, reset to 1 at the start of the step"),
    "condition.doc": Entry(NOT_EXPORTED, "documentation only"),
    "phase:pre": _e("scheduled after the currents and clamps, before the population codes"),
    "phase:before_clip": _e("scheduled after the membrane update, before the range clip of the units it touches"),
    "phase:after_clip": _e("scheduled after the clip"),
    "phase:post": _e("scheduled after after_clip (the outputs change no state)"),
    "phase:after_injections": _e("scheduled after the injections"),
    # ---- the operations of the step programs (nwn_dsl.bytecode.STORE_OPS) ----
    "action:set": _e("StateAssignment of v"),
    "action:iapp": _e("StateAssignment of a"),
    "action:scale": _e("StateAssignment of the synapse's factor s<k>"),
    "action:weight": _e("the modulated weight, computed by the post unit in its membrane micro-step"),
    "action:acc": Entry(NOT_EXPORTED, _BODY),
    # ---- injections and couplings ----
    "injection.name": Entry(NOT_EXPORTED, "documentation only"),
    "injection.source": _e("a read connection from the source unit"),
    "injection.target": _e("the target's per-step program: v = v + gain * source, in nwn's order"),
    "injection.gain": _e("a parameter of the target's program"),
    "injection.reset": _e("v = 0 before the injections of the step"),
    "injection.doc": Entry(NOT_EXPORTED, "documentation only"),
    **{f"coupling.{f}": _c("expanded into injections over the relation's pairs by the compiler")
       for f in ("name", "relation", "from_", "to", "both", "source", "target", "gain", "reset", "doc")},
    **{f"relation.{f}": _c("used by the compiler to expand couplings") for f in ("roles", "pairs", "doc")},
    **{f"instances.{f}": _c("instances are flattened: units are named INSTANCE.UNIT and the instances of a module "
                            "share one type per unit, their numbers as parameters") for f in ("module", "names",
                                                                                                  "params")},
    # ---- outputs ----
    **{f"output.{f}": Entry(NOT_EXPORTED, _BODY) for f in ("name", "expr", "when", "command", "doc")},
    # ---- dynamics settings ----
    "dynamics.dt": _e("the Simulation step is dt / K (K micro-steps per nwn step); t = n * DT"),
    "dynamics.steps_per_tick": _e("constant SPT: inputs that change are written at the start of a tick"),
    "dynamics.cm": _e("the cm parameter of units without their own"),
    "dynamics.range": _e("constants LO and HI: lower bound in the membrane update, range clip after before_clip"),
    "dynamics.output_range": _e("constants GLO and GHI: every unit keeps its output g = clip(v, GLO, GHI)"),
    "dynamics.input_cap": _e("constant CAP: each sum is capped before the membrane update"),
    # ---- expressions (nwn_dsl.expr.FUNCTIONS, nwn_dsl.bytecode.BINARY_OPS / UNARY_OPS, nwn_dsl.model.BUILTINS) --
    **{f"operator:{op}": _e("the same arithmetic, fully parenthesised, evaluated left to right")
       for op in ("+", "-", "*", "/", "neg")},
    **{f"operator:{op}": _e("in a condition: the LEMS test; as a number: the 0/1 indicator H(H(a - b) - 0.75) and "
                            "its variants, exact for finite operands") for op in ("<", "<=", ">", ">=", "==", "!=")},
    **{f"operator:{op}": _e("in a condition: .and./.or./== 0; as a number: products of 0/1 indicators")
       for op in ("and", "or", "not")},
    "function:min": _e("selection c * b + (1 - c) * a with c the indicator of b < a"),
    "function:max": _e("selection c * b + (1 - c) * a with c the indicator of b > a"),
    "function:clip": _e("max then min, as nwn computes it"),
    "function:where": _e("selection by the 0/1 truth of the condition"),
    "function:abs": _e("LEMS abs()"),
    "function:iapp": _e("the unit's own a, or a read connection of another unit's applied current"),
    "function:sin": Entry(APPROXIMATE, f"LEMS sin() is Java's Math.sin, nwn's numpy's: {_TRIG}"),
    "function:cos": Entry(APPROXIMATE, f"LEMS cos() is Java's Math.cos, nwn's numpy's: {_TRIG}"),
    "builtin:step": _e("the step counter n of every component"),
    "builtin:t": _e("n * DT, the product nwn computes"),
    # ---- documents (nwn_dsl.loader.*_KEYS) ----
    "document:nwn": _c("the format version"),
    "document:circuit": _e("the name of the NeuroML document and network"),
    "document:module": _c(),
    "document:overlay": _c("applied before the export; the README names them"),
    "document:description": _e("the network's notes"),
    "document:include": _c(),
    "document:params": _c("folded into the numbers of the export; the README lists the --set parameters"),
    "document:add_params": _c(),
    "document:units": _e("see the unit entries"),
    "document:aliases": _c("substituted into the expressions"),
    "document:conditions": _e("see the condition entries"),
    "document:outputs": Entry(NOT_EXPORTED, _BODY),
    "document:instances": _c(),
    "document:relations": _c(),
    "document:couplings": _c("expanded into injections"),
    "document:recordings": Entry(NOT_EXPORTED, "run-directory signals of nwn's runner; the LEMS simulation records "
                                               "unit values instead (by default the units the recordings read)"),
    "document:run": _e("the run settings give the inputs' values and the simulation's duration"),
    "document:dynamics": _e("see the dynamics entries"),
    "document:ports": _c("couplings may only connect ports; checked by the compiler"),
    "document:synapses": _e("see the synapse entries"),
    "document:injections": _e("see the injection entries"),
    "document:modules": _c("overlay patches of modules"),
    "template:for": _c("templates are expanded by the loader"),
    # ---- run blocks (nwn_dsl.run_block.RUN_KEYS) ----
    "run:body": Entry(APPROXIMATE, "the inputs hold the body's sensors at the posture: exact for a frozen body, "
                                   "the starting reading for a simulated one (no physics in the export)"),
    "run:posture": _e("the posture whose joint angles the inputs hold"),
    "run:velocity": _e("the velocity input: a value, or a schedule written at the start of the ticks"),
    "run:velocity_input": _e("which input unit the velocity value or schedule is written into"),
    "run:duration": _e("the Simulation length (override with --duration)"),
    "run:analysis": Entry(NOT_EXPORTED, "the analysis window of nwn's run directories"),
    "run:scene": Entry(NOT_EXPORTED, "the world the body walks in: the export has no physics"),
    "run:push": Entry(NOT_EXPORTED, "a force on the body: the export has no physics"),
    "run:slip": Entry(NOT_EXPORTED, "a foot's friction: the export has no physics"),
    "run:amputation": Entry(NOT_EXPORTED, "a body with legs cut short: the export has no physics, and the "
                                          "network is exported whole"),
    # ---- semantics of the step ----
    "semantics:synchronous": _e("K micro-steps per step; no unit reads a value in a micro-step that writes it, so "
                                "jLEMS's order of updates does not matter (docs/interchange.md)"),
    "semantics:flush": _e("subnormal results become zeros of their sign, exactly as nwn"),
    "semantics:non-finite": Entry(APPROXIMATE, "the 0/1 indicators and selections are exact for finite values; with "
                                               "an infinite or NaN operand they give NaN where nwn gives 0 or 1 (nwn's "
                                               "runner stops a run whose state is not finite)"),
    "semantics:signed-zero": Entry(APPROXIMATE, "a selection can turn -0.0 into +0.0; no sum, comparison or "
                                                "recording tells them apart, only a division by that zero"),
    "semantics:body-loop": Entry(NOT_EXPORTED, _BODY),
}


def unsupported() -> dict[str, Entry]:
    """The constructs that do not export exactly: not exported, or approximate.

    Returns
    -------
    dict
        Construct key → :class:`Entry`, for the ones UNSUPPORTED.md lists.
    """
    return {key: e for key, e in COVERAGE.items() if e.status in (NOT_EXPORTED, APPROXIMATE)}
