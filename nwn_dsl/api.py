"""The public entry points: read, patch, validate, flatten and compile a circuit."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

import networkx as nx

from .compiler import CompiledCircuit, compile_graph
from .errors import CircuitError, Location, suggest
from .graph import build_graph
from .loader import load_raw_circuit
from .model import Circuit
from .overlay import apply_overlay
from .ranges import FINITE
from .raw import Source, Value
from .validation import validate

__all__ = ["circuit_graph", "compile_circuit", "load_circuit"]


def load_circuit(path: str | Path, overlays: Iterable[str | Path] = (),
                 params: Mapping[str, float] | None = None) -> Circuit:
    """Read a circuit file with its includes, apply overlays in order, and validate it.

    ``params`` overrides global parameters (as ``nwn run --set NAME=VALUE`` does); names that
    are not global parameters raise :class:`~nwn_dsl.errors.CircuitError`.
    """
    raw = load_raw_circuit(path)
    for overlay in overlays:
        apply_overlay(raw, overlay)
    for name, value in (params or {}).items():
        if name not in raw.scope.params:
            raise CircuitError(f"--set {name}: no global param '{name}'{suggest(name, raw.scope.params)}",
                               Location("<command line>"))
        problem = FINITE.problem(value)
        if problem is not None:
            raise CircuitError(f"--set {name}={value!r}: {problem}", Location("<command line>"))
        old = raw.scope.params[name]
        raw.scope.params[name] = Value(value, Source(old.source.doc, old.source.path))
    return validate(raw)


def circuit_graph(path: str | Path, overlays: Iterable[str | Path] = (),
                  params: Mapping[str, float] | None = None) -> nx.MultiDiGraph:
    """The flattened graph of a circuit file (see :mod:`nwn_dsl.graph`)."""
    return build_graph(load_circuit(path, overlays, params))


def compile_circuit(path: str | Path, overlays: Iterable[str | Path] = (),
                    params: Mapping[str, float] | None = None) -> CompiledCircuit:
    """Read, patch, validate, flatten and compile a circuit file."""
    return compile_graph(circuit_graph(path, overlays, params))
