"""nwn_dsl — the circuit language: schema, loading, validation, compilation, graph export.

Typical use::

    from nwn_dsl import compile_circuit
    circuit = compile_circuit("circuits/neurowalknet/hexapod.yaml",
                              overlays=["circuits/neurowalknet/experiments/backward.yaml"])
    circuit.index("FL.stance"), circuit.we, circuit.summary()

The names below are imported on first use: ``from nwn_dsl.errors import CircuitError`` (what
every command imports at start-up) or reading a cached compiled circuit does not build the
pydantic schema or load the validation checks.
"""

from importlib import import_module

#: Public name → submodule that defines it.
_LAZY = {
    "Circuit": "model",
    "CircuitError": "errors",
    "CompiledCircuit": "compiler",
    "Location": "errors",
    "Problem": "errors",
    "build_graph": "graph",
    "circuit_graph": "api",
    "compile_circuit": "api",
    "compile_graph": "compiler",
    "load_circuit": "api",
    "validate": "validation",
}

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


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{_LAZY[name]}", __name__), name)


def __dir__() -> list[str]:
    return sorted(__all__)
