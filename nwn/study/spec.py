"""What ``nwn sensitivity`` and ``nwn search`` are both asked to do, and the start they share."""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from analysis.outputs import OutputKind, check_target, claim
from nwn.errors import UsageError
from nwn_dsl.errors import Location

from .document import StudyDocument, load_study
from .evaluate import StudyContext, study_context

__all__ = ["StudySpec", "open_study"]


@dataclass(frozen=True)
class StudySpec:
    """A study file, the output folder and how to run its points.

    Attributes
    ----------
    study : Path
        The study file.
    out : Path
        The output folder; calling again resumes (complete runs are kept).
    circuit : Path or None
        Overrides the study's circuit.
    workers, scheduler, batch, progress
        As :class:`nwn.sweep.core.SweepSpec` takes them.
    """

    study: Path
    out: Path
    circuit: Path | None = None
    workers: int | None = None
    scheduler: str | None = None
    batch: bool = True
    progress: bool = True


def open_study(spec: StudySpec, require: str, where: Location,
               kind: OutputKind) -> tuple[StudyDocument, StudyContext, Callable[[str], None] | None]:
    """Load and resolve the study (it needs the ``require`` block), check the workers, claim the folder.

    Parameters
    ----------
    spec : StudySpec
    require : {"sensitivity", "search"}
        The block the study file must have.
    where : Location
        The command, for the workers error.
    kind : analysis.outputs.OutputKind
        The kind of output folder the command writes (an existing folder of another kind is
        refused; the marker is written).

    Returns
    -------
    (StudyDocument, StudyContext, callable or None)
        The study, its context and the progress log (lines to stderr; None when quiet).

    Raises
    ------
    CircuitError
        The study file (located), its circuit, a figure catalogue or an overlay is invalid or
        missing, or a parameter is unknown to a run's circuit.
    UsageError
        Fewer than one worker, a figure run whose experiment is absent, settings that cannot be run.
    analysis.outputs.OutputError
        The output folder is not one nwn may write.
    """
    if spec.workers is not None and spec.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {spec.workers}", where)
    check_target(spec.out, kind)
    study = load_study(spec.study, require=require)
    ctx = study_context(study, Path(spec.study), spec.circuit)
    claim(spec.out, kind)
    return study, ctx, (lambda line: print(line, file=sys.stderr)) if spec.progress else None
