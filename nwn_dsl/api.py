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
    r"""Read a circuit file with its includes, apply overlays in order, and validate it.

    Parameters
    ----------
    path : str or pathlib.Path
        The top-level circuit file.
    overlays : iterable of str or pathlib.Path, optional
        Overlay files (experiments, hypotheses), applied in order.
    params : mapping of str to float, optional
        Global parameters to override, as ``nwn run --set NAME=VALUE`` does.

    Returns
    -------
    Circuit
        The validated circuit model (modules, instances, relations, couplings, ...).

    Raises
    ------
    CircuitError
        Every problem of every file at once, each with its ``file:line:col``; also a ``params``
        name that is not a global parameter.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.yaml").write_text("nwn: 1\nmodule: m\nunits:\n  - {name: a, iapp: 10}\n  - {name: b}\n"
    ...                                    "synapses:\n  a -> b: 0.5\n")
    >>> _ = (folder / "c.yaml").write_text("nwn: 1\ncircuit: tiny\ndynamics: {}\ninclude: [m.yaml]\n"
    ...                                    "instances:\n  module: m\n  names: [L, R]\n")
    >>> circuit = load_circuit(folder / "c.yaml")
    >>> circuit.name, [instance.name for instance in circuit.instances]
    ('tiny', ['L', 'R'])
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
    r"""The flattened graph of a circuit file: one node per unit, one edge per synapse or injection.

    Parameters
    ----------
    path, overlays, params
        As for :func:`load_circuit`.

    Returns
    -------
    networkx.MultiDiGraph
        Nodes named ``instance.unit`` with their attributes; see :mod:`nwn_dsl.graph`.

    Raises
    ------
    CircuitError
        As :func:`load_circuit`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.yaml").write_text("nwn: 1\nmodule: m\nunits:\n  - {name: a, iapp: 10}\n  - {name: b}\n"
    ...                                    "synapses:\n  a -> b: 0.5\n")
    >>> _ = (folder / "c.yaml").write_text("nwn: 1\ncircuit: tiny\ndynamics: {}\ninclude: [m.yaml]\n"
    ...                                    "instances:\n  module: m\n  names: [L, R]\n")
    >>> graph = circuit_graph(folder / "c.yaml")
    >>> sorted(graph.nodes), sorted(graph.edges(data="weight"))
    (['L.a', 'L.b', 'R.a', 'R.b'], [('L.a', 'L.b', 0.5), ('R.a', 'R.b', 0.5)])
    """
    return build_graph(load_circuit(path, overlays, params))


def compile_circuit(path: str | Path, overlays: Iterable[str | Path] = (),
                    params: Mapping[str, float] | None = None) -> CompiledCircuit:
    r"""Read, patch, validate, flatten and compile a circuit file.

    Parameters
    ----------
    path, overlays, params
        As for :func:`load_circuit`.

    Returns
    -------
    CompiledCircuit
        Sparse weight matrices, per-unit arrays and the bytecode programs the engine runs.

    Raises
    ------
    CircuitError
        As :func:`load_circuit`, and problems found only when compiling (e.g. an expression
        that reads a unit it may not).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.yaml").write_text("nwn: 1\nmodule: m\nunits:\n  - {name: a, iapp: 10}\n  - {name: b}\n"
    ...                                    "synapses:\n  a -> b: 0.5\n")
    >>> _ = (folder / "c.yaml").write_text("nwn: 1\ncircuit: tiny\ndynamics: {}\ninclude: [m.yaml]\n"
    ...                                    "instances:\n  module: m\n  names: [L, R]\n")
    >>> compiled = compile_circuit(folder / "c.yaml")
    >>> compiled.names, compiled.we.toarray()[1].tolist()  # row = post-synaptic unit
    (['L.a', 'L.b', 'R.a', 'R.b'], [0.5, 0.0, 0.0, 0.0])
    """
    return compile_graph(circuit_graph(path, overlays, params))
