"""``nwn.sensitivity``: which parameters govern each metric of a study, from a script or a notebook."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from nwn.sensitivity.record import SensitivityAnalysis

__all__ = ["sensitivity"]


def sensitivity(study: str | Path, *, out: str | Path, circuit: str | Path | None = None, workers: int | None = None,
                scheduler: str | None = None, batch: bool = True, progress: bool = False) -> SensitivityAnalysis:
    """Run a study's Morris or Sobol design and compute its sensitivity indices (``nwn sensitivity``).

    Parameters
    ----------
    study
        The study file (``circuits/neurowalknet/studies/gait_sensitivity.yaml``): runs,
        parameters with ranges, metrics and a ``sensitivity:`` block.
    out
        The output folder: ``sensitivity.json``, ``samples.csv``, ``index.html``, ``runs/``.
        Calling again keeps every complete run and does the rest.
    circuit
        Overrides the study's circuit.
    workers, scheduler
        Worker processes (default: the cores), or a Dask scheduler ``tcp://HOST:PORT``.
    batch
        Run frozen-body points that share a circuit as one engine batch (same results).
    progress
        A progress bar and a line per sweep on stderr.

    Returns
    -------
    SensitivityAnalysis
        ``.outputs``, ``.dominant()``, ``.to_dataframe()``, ``.samples()``.

    Raises
    ------
    CircuitError
        The study file (every problem with its ``file:line:col``), its circuit or an overlay.
    MissingDependency
        SALib is missing (``pip install 'nwn-toolkit[study]'``).
    """
    from nwn.sensitivity.core import SensitivitySpec, run_sensitivity
    from nwn.sensitivity.record import SensitivityAnalysis

    spec = SensitivitySpec(study=Path(study), out=Path(out), circuit=Path(circuit) if circuit is not None else None,
                           workers=workers, scheduler=scheduler, batch=batch, progress=progress)
    return SensitivityAnalysis(spec.out, run_sensitivity(spec))
