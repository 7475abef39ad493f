"""The manifest of a run directory as a typed, frozen record, checked whenever it is read.

``manifest.json`` says what was run (circuit files and hashes, overlays, parameters, settings
with their sources, seed, versions), on which legs (the topology the analysis reads instead of
tables of its own), how fast, and which files the run consists of (size and SHA-256 of each, so
a truncated or edited file is seen as such). Every reader goes through :func:`parse_manifest`,
so a manifest that does not have this shape is refused with the field that is wrong, never
half-read.

A run that stopped early (a unit became non-finite) leaves a :class:`StoppedManifest` instead,
with the reason, and no trace.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .topology import Topology

__all__ = [
    "BodyRecord",
    "CircuitFile",
    "CircuitRecord",
    "FailureRecord",
    "FileRecord",
    "MANIFEST_SCHEMA",
    "Manifest",
    "ManifestError",
    "SettingRecord",
    "StoppedManifest",
    "SweepRecord",
    "TimingRecord",
    "TopologyRecord",
    "parse_manifest",
]

#: Schema of the manifests this version writes and reads.
MANIFEST_SCHEMA = "nwn.run.manifest/3"
#: Schemas of older nwn versions, with what to do about them.
_OLD_SCHEMAS = {"nwn.run.manifest/1": "0.1", "nwn.run.manifest/2": "0.2"}
_SHA256 = r"^[0-9a-f]{64}$"


class _Record(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class ManifestError(ValueError):
    """A manifest that is not a manifest of this version; the message names the field that is wrong.

    See Also
    --------
    parse_manifest : raises it.
    """


class CircuitFile(_Record):
    """A circuit or overlay file the run read.

    Attributes
    ----------
    path : str
        As the run found it.
    sha256 : str
        SHA-256 of its content at the time (64 hex digits).
    """

    path: str
    sha256: str = Field(pattern=_SHA256)


class CircuitRecord(_Record):
    """The circuit of the run.

    Attributes
    ----------
    path : str
        Its top-level file.
    name : str
        The ``circuit:`` name.
    files : tuple of CircuitFile
        Every file read (includes), with their SHA-256.
    overlays : tuple of CircuitFile
        Experiment and hypothesis overlays in the order applied.
    hash : str
        Content hash of the compiled circuit (:meth:`nwn_dsl.compiler.CompiledCircuit.content_hash`).
    """

    path: str
    name: str
    files: tuple[CircuitFile, ...]
    overlays: tuple[CircuitFile, ...] = ()
    hash: str


class SettingRecord(_Record):
    """One resolved run setting and where it came from.

    Attributes
    ----------
    value : object
        The setting's value (duration in s, velocity schedule ``[[t, mV], ...]``, body name, ...).
    source : str
        ``"default"``, ``"command line"`` or the ``file:line:col`` of the ``run:`` block that set it.
    """

    value: Any
    source: str


class AnalysisRecord(_Record):
    """The analysis window the run was made with (``None``: the analysis default)."""

    t_start: float | None = None


class BodyRecord(_Record):
    """The body the circuit drove.

    Attributes
    ----------
    kind : str
        ``"hector"``, ``"frozen"``, ``"replay"``.
    posture : str
        The start posture's name (``"default"``, ``"start"``, ``"random"``).
    posture_angles : dict of str to dict of str to float, optional
        The joint angles (rad) the body started from, per leg and joint.
    physics_dt : float, optional
        The physics step (s), for a simulated body.
    control_dt : float
        Seconds per control tick (the trace's sample spacing).
    description : str, optional
        The body description file; ``description_sha256`` its SHA-256.
    sensors, commands : int
        Numbers of sensor and command channels.
    """

    kind: str
    posture: str
    posture_angles: dict[str, dict[str, float]] | None = None
    physics_dt: float | None = None
    control_dt: float = Field(gt=0)
    description: str | None = None
    description_sha256: str | None = Field(default=None, pattern=_SHA256)
    sensors: int = Field(ge=0)
    commands: int = Field(ge=0)


class TopologyRecord(_Record):
    """The legs of the run: the facts the analysis reads instead of tables of its own.

    Attributes
    ----------
    legs : tuple of str
        Trace order (axis 1 of the per-leg arrays).
    side, segment : dict of str to str
        Each leg's side and segment.
    sides, segments : tuple of str
        Side names (plot order) and segments from front to back.
    mn_channels : tuple of str
        Names of axis 2 of ``mn``.
    joint_names : tuple of str
        Names of axis 2 of ``joint_pos``, ``motor_pos`` and ``cmd_vel``.
    plot_order : tuple of str
        Legs from the top row down in footfall plots.
    relations : dict
        Derived (ipsilateral and contralateral pairs, diagonal pairs), for readers; never read back.
    """

    legs: tuple[str, ...]
    side: dict[str, str]
    segment: dict[str, str]
    sides: tuple[str, ...]
    segments: tuple[str, ...]
    mn_channels: tuple[str, ...] = ()
    joint_names: tuple[str, ...] = ()
    plot_order: tuple[str, ...] = ()
    relations: dict[str, Any] = Field(default_factory=dict)

    def to_topology(self) -> Topology:
        """The topology the metrics use (raises :class:`analysis.topology.TopologyError` if inconsistent)."""
        return Topology.from_json(self.model_dump())


class NeuralRecord(_Record):
    """The neural step and how many of them one control tick takes."""

    dt: float = Field(gt=0)
    steps_per_tick: int = Field(ge=1)


class TimingRecord(_Record):
    """Wall-clock seconds of the run and their split.

    Attributes
    ----------
    total_s, physics_s, neural_s, bookkeeping_s : float
        The whole run and its parts.
    physics_step_s, sensors_s, commands_s, glue_s : float, optional
        The body's own parts, where it timed them.
    real_time_factor : float
        Simulated seconds per wall-clock second.
    share : dict of str to float
        Fractions of ``total_s``.
    """

    total_s: float
    physics_s: float
    neural_s: float
    bookkeeping_s: float
    physics_step_s: float | None = None
    sensors_s: float | None = None
    commands_s: float | None = None
    glue_s: float | None = None
    real_time_factor: float
    share: dict[str, float]


class SweepRecord(_Record):
    """Where a run sits in a sweep.

    Attributes
    ----------
    name : str
        The point's run-directory name (``"01_v=20"``).
    index : int
        Its index in the sweep.
    point_hash : str
        Hash of the point's whole configuration; resume keeps the run only if it matches.
    values : dict
        The point's axis values.
    plots : bool
        Whether the sweep drew plots for it.
    """

    name: str
    index: int = Field(ge=0)
    point_hash: str
    values: dict[str, Any]
    plots: bool = False


class FileRecord(_Record):
    """Size and SHA-256 of one file of the run directory, as written.

    Attributes
    ----------
    size : int
        Bytes.
    sha256 : str
        64 hex digits.
    """

    size: int = Field(ge=0)
    sha256: str = Field(pattern=_SHA256)


class Manifest(_Record):
    """The manifest of a complete run (``manifest.json``, schema ``nwn.run.manifest/3``).

    Attributes
    ----------
    circuit : the circuit's files, overlays and content hash.
    params, instance_params : the global and per-instance parameter values the run used.
    param_overrides : the parameters set for this run (``--set``).
    settings : every resolved run setting with its source.
    inputs : the input schedules (``[[t, value], ...]`` per input).
    body, topology, neural : what ran and on which legs.
    files : size and SHA-256 of every other file of the run directory, as written.
    """

    schema_: Literal["nwn.run.manifest/3"] = Field(MANIFEST_SCHEMA, alias="schema")
    completed: Literal[True] = True
    experiment: str | None = None
    circuit: CircuitRecord
    params: dict[str, float]
    instance_params: dict[str, dict[str, float]]
    param_overrides: dict[str, float] = Field(default_factory=dict)
    settings: dict[str, SettingRecord]
    analysis: AnalysisRecord = AnalysisRecord()
    inputs: dict[str, Any]
    duration: float = Field(gt=0)
    n_ticks: int = Field(ge=1)
    seed: int | None = None
    body: BodyRecord
    topology: TopologyRecord
    neural: NeuralRecord
    recorded_units: tuple[str, ...] = ()
    versions: dict[str, str | None]
    command_line: tuple[str, ...] = ()
    started: str
    timing: TimingRecord
    video: str | None = None
    sweep: SweepRecord | None = None
    files: dict[str, FileRecord] = Field(default_factory=dict)

    @property
    def circuit_hash(self) -> str:
        """The compiled circuit's content hash (``circuit.hash``)."""
        return self.circuit.hash

    @property
    def control_dt(self) -> float:
        """Seconds per control tick (``body.control_dt``)."""
        return self.body.control_dt

    def to_json(self) -> dict[str, Any]:
        """The JSON object written to ``manifest.json``."""
        return self.model_dump(mode="json", by_alias=True, exclude_none=False)


class FailureRecord(_Record):
    """Where a stopped run's state became non-finite.

    Attributes
    ----------
    unit : str, optional
        The first unit that did.
    t : float, optional
        Simulated time (s).
    declared_at : str, optional
        ``file:line:col`` of the unit's declaration.
    """

    unit: str | None = None
    t: float | None = None
    declared_at: str | None = None


class StoppedManifest(_Record):
    """The manifest of a run that did not finish: the request and why it stopped (no trace).

    Attributes
    ----------
    completed : False
    stop_reason : str
    failure : FailureRecord, optional
    experiment : str, optional
    circuit, circuit_hash : str
        The circuit file and content hash.
    overlays : tuple of str
    param_overrides : dict of str to float
    settings : dict of str to SettingRecord
    seed : int, optional
    started : str
        ISO time the run started.
    """

    schema_: Literal["nwn.run.manifest/3"] = Field(MANIFEST_SCHEMA, alias="schema")
    completed: Literal[False] = False
    stop_reason: str
    failure: FailureRecord | None = None
    experiment: str | None = None
    circuit: str
    circuit_hash: str
    overlays: tuple[str, ...] = ()
    param_overrides: dict[str, float] = Field(default_factory=dict)
    settings: dict[str, SettingRecord] = Field(default_factory=dict)
    seed: int | None = None
    started: str

    def to_json(self) -> dict[str, Any]:
        return self.model_dump(mode="json", by_alias=True)


def _field(error: dict[str, Any]) -> str:
    return ".".join(str(p) for p in error["loc"]) or "(top level)"


def parse_manifest(data: Any, where: str = "manifest.json") -> Manifest | StoppedManifest:
    """The manifest record of ``data`` (a parsed ``manifest.json``).

    Parameters
    ----------
    data
        The JSON object.
    where
        The file, for messages.

    Returns
    -------
    Manifest or StoppedManifest
        By ``completed``.

    Raises
    ------
    ManifestError
        ``data`` is not a manifest of this version; the message names the first wrong field
        (or says which nwn version wrote an older one).

    Examples
    --------
    >>> parse_manifest({"schema": "nwn.run.manifest/2"})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    analysis.manifest.ManifestError: manifest.json: written by nwn 0.2 (...); run it again with this version
    >>> parse_manifest({"schema": MANIFEST_SCHEMA, "completed": False, "stop_reason": "NaN in FL.swing",
    ...                 "circuit": "hexapod.yaml", "circuit_hash": "abc", "started": "2026-01-01"}).stop_reason
    'NaN in FL.swing'
    """
    if not isinstance(data, dict):
        raise ManifestError(f"{where}: not a JSON object")
    schema = data.get("schema")
    if schema in _OLD_SCHEMAS:
        raise ManifestError(f"{where}: written by nwn {_OLD_SCHEMAS[schema]} (schema {schema}); "
                            "run it again with this version")
    if schema != MANIFEST_SCHEMA:
        raise ManifestError(f"{where}: schema {str(schema)[:60]!r} is not {MANIFEST_SCHEMA!r} "
                            "(not a manifest of this nwn version)")
    model = StoppedManifest if data.get("completed") is False else Manifest
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        raise ManifestError(f"{where}: field '{_field(first)[:80]}': {first['msg'][:120]}{more}") from None
