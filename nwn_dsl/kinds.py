"""Unit kinds, signs and step phases: the one place where the language spells them.

The schema's ``Literal`` types, the validator, the graph, the compiler, the diagrams and the
engines all take these names (and the integer codes of the compiled ``kind`` array) from here,
so a new kind or phase is added in one line.
"""

from __future__ import annotations

from typing import Literal

__all__ = [
    "BANDPASS",
    "CONDITION_PHASES",
    "CONSTANT",
    "DYNAMIC_KINDS",
    "INPUT",
    "KIND_CODES",
    "LEAKY",
    "POPULATION",
    "PROGRAM_OF_PHASE",
    "PROGRAM_PHASES",
    "SIGNS",
    "STATELESS_KINDS",
    "STATEMENT_PHASES",
    "ConditionPhase",
    "Sign",
    "UNIT_KINDS",
    "UnitKind",
]

#: integer codes of the compiled ``kind`` array (engines compare against these)
LEAKY, BANDPASS, POPULATION, INPUT, CONSTANT = 0, 1, 2, 3, 4
KIND_CODES: dict[str, int] = {"leaky": LEAKY, "bandpass": BANDPASS, "population": POPULATION, "input": INPUT,
                              "constant": CONSTANT}
UNIT_KINDS: tuple[str, ...] = tuple(KIND_CODES)
#: kinds with a membrane (they integrate synapses and applied currents)
DYNAMIC_KINDS: tuple[str, ...] = ("leaky", "bandpass", "population")
#: kinds whose value is written from outside (sensor, runner) or fixed
STATELESS_KINDS: tuple[str, ...] = ("input", "constant")

SIGNS: tuple[str, ...] = ("excitatory", "inhibitory")

#: the phases a condition may name, in the order of the step
CONDITION_PHASES: tuple[str, ...] = ("pre", "before_clip", "after_clip", "post", "after_injections")
#: the phases of resolved statements in the flattened graph, in the order of the step
STATEMENT_PHASES: tuple[str, ...] = ("pre_units", "pre", "population", "weights", "before_clip", "after_clip",
                                     "outputs", "post", "after_injections")
#: the bytecode programs of a compiled circuit, in the order of the step
PROGRAM_PHASES: tuple[str, ...] = ("pre", "before_clip", "after_clip", "outputs", "post", "after_injections")
#: which statement phases end up in which program
PROGRAM_OF_PHASE: dict[str, str] = {"pre_units": "pre", "pre": "pre", "population": "pre", "weights": "pre",
                                    "before_clip": "before_clip", "after_clip": "after_clip", "outputs": "outputs",
                                    "post": "post", "after_injections": "after_injections"}

# typing.Literal accepts a tuple of values: the schema's types follow the tuples above.
UnitKind = Literal[UNIT_KINDS]  # type: ignore[valid-type]
Sign = Literal[SIGNS]  # type: ignore[valid-type]
ConditionPhase = Literal[CONDITION_PHASES]  # type: ignore[valid-type]
