"""Validation of an export with libNeuroML and pyNeuroML.

Three checks: the network document against the NeuroML schema (libNeuroML); pyNeuroML's
validation of the network document (``validate_neuroml2``: the schema, then jNeuroML's content
tests); and the LEMS simulation file loaded and built by jNeuroML without running
(``jnml LEMS -norun``, what pyNeuroML's ``validate_neuroml2_lems_file`` does).

One content test cannot pass for a model with its own cell types: test 10020 ("Component in
population should exist") looks for each population's component among the NeuroML elements of
the document, and NeuroML has no element for a component of a custom ComponentType; such
components live in LEMS (here ``*.components.xml``). :attr:`Validation.only_custom_components`
says whether every failing test is that one, for a component the LEMS components file defines;
any other failure is a real error.
"""

from __future__ import annotations

import contextlib
import io
import logging
import re
from dataclasses import dataclass
from pathlib import Path

from nwn.errors import require

from .api import ExportResult

__all__ = ["CUSTOM_COMPONENT_TEST", "Validation", "validate_export"]

#: jNeuroML's content test that a population's component is a NeuroML element of the document.
CUSTOM_COMPONENT_TEST = 10020


@dataclass(frozen=True)
class Validation:
    """The results of validating an export.

    Attributes
    ----------
    schema_valid : bool
        The network document is valid against the NeuroML schema (libNeuroML).
    pynml_valid : bool
        pyNeuroML's ``validate_neuroml2`` passed (schema and all content tests).
    failures : tuple of str
        The content tests that failed, one line each.
    only_custom_components : bool
        Every failure is test 10020 for a component defined in the LEMS components file.
    lems_loads : bool
        jNeuroML read and built the LEMS simulation file.
    messages : str
        The output of the jNeuroML runs.
    """

    schema_valid: bool
    pynml_valid: bool
    failures: tuple[str, ...]
    only_custom_components: bool
    lems_loads: bool
    messages: str

    @property
    def passed(self) -> bool:
        """Schema valid, no content failure but the custom components', and the LEMS file loads."""
        return self.schema_valid and (self.pynml_valid or self.only_custom_components) and self.lems_loads

    def summary(self) -> str:
        content = "all content tests pass" if self.pynml_valid else (
            f"{len(self.failures)} content-test failures, all test {CUSTOM_COMPONENT_TEST} for custom components "
            "(defined in LEMS)" if self.only_custom_components else f"{len(self.failures)} content-test failures")
        return (f"validation {'passed' if self.passed else 'FAILED'}: NeuroML schema "
                f"{'valid' if self.schema_valid else 'INVALID'} (libNeuroML); pyNeuroML validate_neuroml2: {content}; "
                f"LEMS file {'loads' if self.lems_loads else 'does NOT load'} in jNeuroML")


@contextlib.contextmanager
def _quiet():
    """Silence the INFO and ERROR lines pyNeuroML logs for each jNeuroML run (the results are returned)."""
    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        yield
    finally:
        logging.disable(previous)


def validate_export(result: ExportResult, network_file: str | None = None, components_file: str | None = None
                    ) -> Validation:
    """Validate the export ``result`` (its network document and LEMS simulation file).

    Returns
    -------
    Validation
        The schema and content checks of pyNeuroML and whether jNeuroML loads the LEMS file.

    Raises
    ------
    MissingDependency
        libNeuroML or pyNeuroML is not installed.
    """
    with _quiet():
        return _validate(result, network_file, components_file)


def _validate(result: ExportResult, network_file: str | None, components_file: str | None) -> Validation:
    utils = require("neuroml.utils", "neuroml", "validating an export")
    validators = require("pyneuroml.validators", "neuroml", "validating an export")
    runners = require("pyneuroml.runners", "neuroml", "validating an export")
    folder = Path(result.folder).resolve()
    network = folder / (network_file or next(f for f in result.files if f.endswith(".net.nml")))
    components = folder / (components_file or next(f for f in result.files if f.endswith(".components.xml")))
    quiet = io.StringIO()
    try:
        with contextlib.redirect_stdout(quiet):
            utils.validate_neuroml2(str(network))
        schema_valid = True
    except Exception:  # lxml's DocumentInvalid, raised for an invalid document
        schema_valid = False
    with contextlib.redirect_stdout(quiet):
        pynml_valid, output = validators.validate_neuroml2(str(network), verbose_validate=False, return_string=True)
        loads, lems_output = runners.run_jneuroml("", str(folder / result.lems_file), "-norun", exec_in_dir=str(folder),
                                                  verbose=False, report_jnml_output=False, exit_on_fail=False,
                                                  return_string=True)
    failures = tuple(line.strip() for line in output.splitlines() if re.search(r"Test: \d+ .* failed", line))
    defined = set(re.findall(r'<Component id="([^"]+)"', components.read_text(encoding="utf-8")))
    custom = bool(failures) and all(f"Test: {CUSTOM_COMPONENT_TEST} " in f and _component_of(f) in defined
                                    for f in failures)
    schema_line = "Valid against schema" in output
    return Validation(schema_valid and schema_line, bool(pynml_valid), failures, custom,
                      bool(loads) and "Finished reading and building" in lems_output, output + lems_output)


def _component_of(failure: str) -> str:
    match = re.search(r"Component: (\S+) in ", failure)
    return match.group(1) if match else ""
