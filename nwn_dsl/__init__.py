"""nwn_dsl — the circuit language: schema, loading, validation, compilation, graph export.

Typical use::

    from nwn_dsl import compile_circuit
    circuit = compile_circuit("circuits/neurowalknet/hexapod.yaml",
                              overlays=["circuits/neurowalknet/experiments/backward.yaml"])
    circuit.index("FL.stance"), circuit.we, circuit.summary()
"""

from .api import circuit_graph, compile_circuit, load_circuit
from .compiler import CompiledCircuit, compile_graph
from .errors import CircuitError, Location, Problem
from .graph import build_graph
from .model import Circuit
from .validation import validate

__all__ = [
    "Circuit",
    "CircuitError",
    "CompiledCircuit",
    "Location",
    "Problem",
    "build_graph",
    "circuit_graph",
    "compile_circuit",
    "compile_graph",
    "load_circuit",
    "validate",
]
