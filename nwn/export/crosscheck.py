"""Run an export in jNeuroML and compare it, unit by unit and step by step, with nwn's engine.

The export runs every nwn step as ``K`` LEMS steps, so the state after nwn step ``n`` is row
``K·n`` of jNeuroML's output: that is the whole update-order alignment (docs/interchange.md).
jNeuroML computes in 64-bit floats but writes 32-bit ones, so the comparison is in float32:
nwn's value rounded to float32 against jNeuroML's. The tolerance is one unit in the last place
of that float32 (:data:`TOLERANCE_ULPS`): an exact export gives equal values, and a difference
in the last bits of the doubles (sin and cos, UNSUPPORTED.md) can move a value across one
float32 rounding boundary, never more. Anything larger is a real difference.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from nwn.errors import UsageError, require
from nwn_dsl.errors import Location

from .api import RECORD_ALL, ExportResult, ExportSpec, export_circuit, load_units
from .inputs import plan_inputs

__all__ = ["TOLERANCE_ULPS", "CrossCheck", "check_export", "crosscheck", "find_java", "jneuroml_jar", "nwn_reference",
           "read_output", "run_jneuroml"]

#: Allowed difference, in units in the last place of the float32 that jNeuroML writes.
TOLERANCE_ULPS = 1
#: Java heap for jNeuroML (the hexapod needs about 1 GB).
JAVA_MEMORY = "2G"
_HERE = Location("nwn export --crosscheck")


@dataclass(frozen=True)
class CrossCheck:
    """The comparison of an export run in jNeuroML with nwn's engine.

    Attributes
    ----------
    export : ExportResult
        The export that ran.
    steps : int
        nwn steps compared (every step of the run).
    duration : float
        Simulated seconds.
    max_difference : float
        Largest ``|jNeuroML - nwn|`` over all units and steps (float32 values).
    max_ulps : int
        The same in units in the last place of the float32 value.
    by_group : dict
        Unit group (the ``group`` of the units, over all instances) → largest difference.
    worst : tuple
        (unit, step, nwn value, jNeuroML value) of the largest difference.
    tolerance_ulps : int
        The allowed difference (:data:`TOLERANCE_ULPS`).
    jnml_seconds, nwn_seconds : float
        Wall time of the jNeuroML run (including the start of the JVM and building the model)
        and of nwn's engine.
    """

    export: ExportResult
    steps: int
    duration: float
    max_difference: float
    max_ulps: int
    by_group: dict[str, float]
    worst: tuple[str, int, float, float]
    tolerance_ulps: int = TOLERANCE_ULPS
    jnml_seconds: float = 0.0
    nwn_seconds: float = 0.0
    jnml_output: str = field(default="", repr=False)

    @property
    def passed(self) -> bool:
        """True when every unit agrees within the tolerance at every step."""
        return self.max_ulps <= self.tolerance_ulps

    def summary(self) -> str:
        """A few lines for the command line and the tests."""
        unit, step, ref, got = self.worst
        where = (f", largest at {unit} step {step}: nwn {ref:.9g}, jNeuroML {got:.9g}" if self.max_difference > 0
                 else ": every unit equal at every step")
        lines = [f"cross-check {'passed' if self.passed else 'FAILED'}: {self.export.units} units, {self.steps} steps "
                 f"({self.duration:g} s), {self.export.micro_steps} LEMS steps per nwn step",
                 f"  max |jNeuroML - nwn| = {self.max_difference:.3g} ({self.max_ulps} float32 ulp; tolerance "
                 f"{self.tolerance_ulps} ulp){where}",
                 f"  jNeuroML {self.jnml_seconds:.1f} s wall, nwn {self.nwn_seconds:.2f} s",
                 "  max difference per unit group: "
                 + ", ".join(f"{g} {d:.3g}" for g, d in sorted(self.by_group.items()))]
        return "\n".join(lines)


def find_java() -> str | None:
    """The ``java`` executable on the PATH, or None.

    Returns
    -------
    str or None
    """
    return shutil.which("java")


def jneuroml_jar() -> Path:
    """The jNeuroML jar that ships inside the pyNeuroML wheel (extra ``neuroml``).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    MissingDependency
        pyNeuroML is not installed.
    """
    misc = require("pyneuroml.utils.misc", "neuroml", "running an export in jNeuroML")
    return Path(misc.get_path_to_jnml_jar()).resolve()


def run_jneuroml(result: ExportResult, timeout: float | None = None) -> tuple[str, float]:
    """Run the export's LEMS simulation in jNeuroML (in its folder); return (its output, wall seconds).

    Raises
    ------
    CircuitError
        Java is missing, or jNeuroML failed or did not write the data file.
    """
    java = find_java()
    if java is None:
        raise UsageError("java is not installed (Debian: apt-get install default-jre-headless)", _HERE)
    data = result.folder / result.output_file
    data.unlink(missing_ok=True)
    start = time.perf_counter()
    proc = subprocess.run([java, f"-Xmx{JAVA_MEMORY}", "-jar", str(jneuroml_jar()), result.lems_file, "-nogui"],
                          cwd=result.folder, capture_output=True, text=True, timeout=timeout)
    seconds = time.perf_counter() - start
    output = proc.stdout + proc.stderr
    if proc.returncode != 0 or not data.is_file():
        tail = " | ".join(line for line in output.splitlines()[-5:] if line.strip())
        raise UsageError(f"jNeuroML failed on {result.folder / result.lems_file} (exit {proc.returncode}): {tail}",
                         _HERE)
    return output, seconds


def read_output(result: ExportResult) -> np.ndarray:
    """jNeuroML's recorded values after every nwn step, ``[steps, recorded units]`` (float32).

    Row ``K·n`` of the data file is the state after nwn step ``n`` (its first column is time).

    Returns
    -------
    numpy.ndarray
        ``[steps, recorded units]``, float32.

    Raises
    ------
    UsageError
        The data file has another number of steps than the export ran.
    """
    k = result.micro_steps
    with open(result.folder / result.output_file, encoding="ascii") as f:
        lines = [line for i, line in enumerate(f) if i % k == 0 and i > 0]
    rows = np.array([line.split()[1:] for line in lines], dtype=np.float32).reshape(len(lines), -1)
    if len(rows) != result.steps:
        raise UsageError(f"{result.output_file}: {len(rows)} nwn steps, expected {result.steps}", _HERE)
    return rows


def nwn_reference(spec: ExportSpec, result: ExportResult) -> np.ndarray:
    """nwn's engine on the same circuit and inputs: the recorded units after every step, ``[steps, units]``.

    Returns
    -------
    numpy.ndarray
        ``[steps, recorded units]`` of the export's recorded units.
    """
    from simulate.engine import Engine

    compiled, plan = plan_inputs(spec.config)
    inputs = np.zeros((plan.ticks, 1, len(compiled.input_names)))
    for k, unit in enumerate(compiled.input_names):
        for tick, value in plan.changes[unit]:
            inputs[tick:, 0, k] = value
    _, recording = Engine(compiled).run(plan.ticks, inputs=inputs, record=list(result.recorded), every="step")
    return recording.values[:, 0, :]


def crosscheck(spec: ExportSpec, folder: str | Path | None = None, timeout: float | None = None) -> CrossCheck:
    """Export ``spec`` recording every unit, run it in jNeuroML, and compare it with nwn's engine.

    Parameters
    ----------
    spec : ExportSpec
        What to export (its ``record`` is replaced by every exported unit).
    folder : path, optional
        Where to write the export (default: ``spec.out``; if that is ``None`` too, a temporary
        folder, removed afterwards).
    timeout : float, optional
        Seconds after which jNeuroML is stopped.

    Returns
    -------
    CrossCheck
        The differences, per unit group and in total.
    """
    spec = replace(spec, record=(RECORD_ALL,))
    temporary = None
    if folder is not None:
        spec = replace(spec, out=Path(folder))
    elif spec.out is None:
        temporary = tempfile.mkdtemp(prefix="nwn-crosscheck-")
        spec = replace(spec, out=Path(temporary) / "export")
    try:
        return check_export(spec, export_circuit(spec), timeout=timeout)
    finally:
        if temporary is not None:
            shutil.rmtree(temporary, ignore_errors=True)


def check_export(spec: ExportSpec, result: ExportResult, timeout: float | None = None) -> CrossCheck:
    """Run the export ``result`` (written from ``spec``) in jNeuroML and compare it with nwn's engine.

    The export must record every unit (``record=("all",)``). Its files are read as they are
    now, so a changed file shows as a difference: that is how the tests see the check fail.

    Returns
    -------
    CrossCheck
        The differences per unit group and whether they are within the tolerance.

    Raises
    ------
    UsageError
        Java is missing or jNeuroML failed.
    """
    output, jnml_seconds = run_jneuroml(result, timeout=timeout)
    got = read_output(result)
    start = time.perf_counter()
    ref = nwn_reference(spec, result).astype(np.float32)
    nwn_seconds = time.perf_counter() - start
    groups = {u: entry["group"] for u, entry in load_units(result.folder, result.units_file)["units"].items()}
    return _compare(result, groups, got, ref, jnml_seconds, nwn_seconds, output)


def _compare(result: ExportResult, group_of: dict[str, str], got: np.ndarray, ref: np.ndarray, jnml_seconds: float,
             nwn_seconds: float, output: str) -> CrossCheck:
    diff = np.abs(got.astype(np.float64) - ref.astype(np.float64))
    ulps = np.abs(got.view(np.int32).astype(np.int64) - ref.view(np.int32).astype(np.int64))
    ulps = np.where(diff == 0, 0, ulps)  # +0.0 and -0.0 are equal
    groups: dict[str, float] = {}
    for k, unit in enumerate(result.recorded):
        group = group_of[unit] or "(none)"
        groups[group] = max(groups.get(group, 0.0), float(diff[:, k].max(initial=0.0)))
    step, col = np.unravel_index(int(np.argmax(diff)), diff.shape) if diff.size else (0, 0)
    worst = (result.recorded[col], int(step) + 1, float(ref[step, col]), float(got[step, col])) if diff.size \
        else ("", 0, 0.0, 0.0)
    return CrossCheck(result, result.steps, result.steps * result.dt, float(diff.max(initial=0.0)),
                      int(ulps.max(initial=0)), groups, worst, TOLERANCE_ULPS, jnml_seconds, nwn_seconds, output)
