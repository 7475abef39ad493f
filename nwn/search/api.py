"""``nwn.search``: a setting of a study's parameters that meets its objective, from a script or a notebook."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from nwn.search.record import SearchResult

__all__ = ["search"]


def search(study: str | Path, *, out: str | Path, circuit: str | Path | None = None, trials: int | None = None,
           workers: int | None = None, scheduler: str | None = None, batch: bool = True,
           progress: bool = False) -> SearchResult:
    """Search a study's parameter ranges for the setting that minimises its objective (``nwn search``).

    Parameters
    ----------
    study
        The study file: runs, parameters with ranges, metrics and a ``search:`` block (the
        objective's terms, the trial budget, trials per batch, the sampler).
    out
        The output folder. The Optuna study lives in ``OUT/study.db``: calling again resumes
        it, and several processes may share it.
    circuit
        Overrides the study's circuit.
    trials
        The trial budget (default: the study's); every trial of the study counts.
    workers, scheduler
        Worker processes (default: the cores), or a Dask scheduler ``tcp://HOST:PORT``.
    batch
        Run frozen-body trials that share a circuit as one engine batch (same results).
    progress
        Progress lines on stderr.

    Returns
    -------
    SearchResult
        ``.best``, ``.overlay`` (``OUT/best.yaml``), ``.trials``, ``.to_dataframe()``.

    Raises
    ------
    CircuitError
        The study file (every problem with its ``file:line:col``), its circuit or an overlay.
    UsageError
        A budget below one, a folder holding another study's search.
    MissingDependency
        Optuna is missing (``pip install 'nwn-toolkit[study]'``).
    """
    from nwn.search.core import SearchSpec, run_search
    from nwn.search.record import SearchResult

    spec = SearchSpec(study=Path(study), out=Path(out), circuit=Path(circuit) if circuit is not None else None,
                      trials=trials, workers=workers, scheduler=scheduler, batch=batch, progress=progress)
    return SearchResult(spec.out, run_search(spec))
