"""``nwn export``: a circuit as NeuroML2/LEMS files, validated and cross-checked on request (docs/interchange.md)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import add_setting_arguments, config_from_args

__all__ = ["register"]


def _instances(text: str | None) -> tuple[str, ...]:
    return tuple(part.strip() for part in text.split(",") if part.strip()) if text else ()


def cmd_export(ns: argparse.Namespace) -> int:
    from nwn.export import ExportSpec, crosscheck, export_circuit, validate_export

    spec = ExportSpec(config_from_args(ns), Path(ns.out), ns.format, instances=_instances(ns.instances),
                      record=tuple(ns.record), force=ns.force)
    status = 0
    if ns.crosscheck:
        check = crosscheck(spec, folder=spec.out)
        result = check.export
    else:
        result = export_circuit(spec)
    print(f"wrote {result.folder}: {result.units} units, {result.types} LEMS types, {result.projections} continuous "
          f"projections ({result.connections} connections), {result.micro_steps} LEMS steps per nwn step; run it "
          f"with `pynml {result.folder / result.lems_file} -nogui`")
    if ns.crosscheck:
        print(check.summary())
        status = 0 if check.passed else 1
    if ns.validate:
        validation = validate_export(result)
        print(validation.summary())
        status = status or (0 if validation.passed else 1)
    return status


def register(sub) -> None:
    """Add ``nwn export`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("export", help="write the circuit as NeuroML2/LEMS files (validate, cross-check in jNeuroML)",
                       description="Write the compiled circuit as a NeuroML2 network with LEMS ComponentTypes and a "
                                   "LEMS simulation file that runs nwn's step exactly (docs/interchange.md). The run "
                                   "settings are those of nwn run: they give the inputs their values and the "
                                   "simulation its duration.")
    add_setting_arguments(p)
    p.add_argument("--format", required=True, metavar="FORMAT", help="the format to write: neuroml")
    p.add_argument("--out", required=True, metavar="DIR", help="the export folder (a new folder, or an earlier export "
                   "with --force)")
    p.add_argument("--force", action="store_true", help="replace an earlier nwn export in DIR")
    p.add_argument("--instances", metavar="A,B,...", help="export only these instances and the global units (the part "
                   "must not read units outside it)")
    p.add_argument("--record", action="append", default=[], metavar="UNIT",
                   help="unit the LEMS simulation records (repeatable; 'all': every unit; default: the units the "
                        "circuit's recordings read)")
    p.add_argument("--validate", action="store_true", help="validate the files with libNeuroML and pyNeuroML")
    p.add_argument("--crosscheck", action="store_true", help="run the export in jNeuroML (recording every unit) and "
                   "compare it with nwn's engine, unit by unit and step by step")
    p.set_defaults(func=cmd_export)
