"""Validation: from a raw circuit to a typed, cross-checked :class:`~nwn_dsl.model.Circuit`.

Building (:mod:`nwn_dsl.build_modules`, :mod:`nwn_dsl.build_circuit`) gives every field its
schema record and every expression its parse; the checks (:mod:`nwn_dsl.checks`) then make
sure every name resolves, Dale's law holds, twins and ports are consistent. All problems
found are reported together, each with file, line and column.
"""

from __future__ import annotations

from .build_circuit import build_couplings, build_instances, build_recordings, build_relations, evaluate_params
from .build_modules import build_module
from .checks import check_circuit
from .errors import ProblemList
from .model import GLOBAL, Circuit
from .raw import RawCircuit
from .schema import DynamicsSpec
from .specs import validate_spec

__all__ = ["validate"]


def validate(raw: RawCircuit) -> Circuit:
    """Validate a raw circuit: the typed model and every cross-check (names, scopes, Dale's law, links, rules).

    Parameters
    ----------
    raw : RawCircuit
        As the loader assembled it from the files (and overlays).

    Returns
    -------
    Circuit

    Raises
    ------
    CircuitError
        Listing every problem found, each located.
    """
    problems = ProblemList()
    dynamics = DynamicsSpec()
    if raw.dynamics is not None:
        dynamics = validate_spec(DynamicsSpec, raw.dynamics, "dynamics", problems) or dynamics
    scope = build_module(raw.scope, problems)
    scope.name = GLOBAL
    modules = {name: build_module(m, problems) for name, m in raw.modules.items()}
    global_params = evaluate_params(scope.params, {}, "global param", problems)
    instances = build_instances(raw, modules, global_params, problems)
    for name in modules:
        if not any(i.module == name for i in instances):
            loc = raw.modules[name].source.locate() if raw.modules[name].source else raw.source.locate()
            problems.add(loc, f"module '{name}' is never instantiated (add an instances block)")
    relations = build_relations(raw, instances, problems)
    couplings = build_couplings(raw, relations, modules, instances, scope, global_params, problems)
    recordings = build_recordings(raw, modules, problems)
    circuit = Circuit(
        name=raw.name, description=raw.description, files=list(raw.files), overlays=list(raw.overlays),
        dynamics=dynamics, params=global_params, scope=scope, modules=modules, instances=instances,
        relations=relations, couplings=couplings, recordings=recordings, loc=raw.source.locate(),
        run={key: {"value": v.value, "source": str(v.locate())} for key, v in raw.run.items()},
    )
    check_circuit(circuit, problems)
    problems.raise_if_any()
    return circuit
