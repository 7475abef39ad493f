"""Exports of compiled circuits to other formats: NeuroML2/LEMS, cross-checked in jNeuroML.

``export_circuit(ExportSpec(...))`` writes the folder (:mod:`nwn.export.api`); ``validate_export``
validates it with libNeuroML and pyNeuroML (:mod:`nwn.export.validate`); ``crosscheck`` runs it in
jNeuroML and compares it with nwn's engine (:mod:`nwn.export.crosscheck`). See docs/interchange.md.
The parts: :mod:`~nwn.export.program` (the step as scheduled per-unit operations),
:mod:`~nwn.export.lems` (ComponentTypes), :mod:`~nwn.export.neuroml` (network, components,
simulation), :mod:`~nwn.export.coverage` (what maps to what), :mod:`~nwn.export.folder`.
"""

from __future__ import annotations

from .api import FORMATS, RECORD_ALL, ExportResult, ExportSpec, export_circuit
from .crosscheck import CrossCheck, crosscheck
from .validate import Validation, validate_export

__all__ = ["FORMATS", "RECORD_ALL", "CrossCheck", "ExportResult", "ExportSpec", "Validation", "crosscheck",
           "export_circuit", "validate_export"]
