"""``nwn.hypothesis``: what a hypothesis changes across the figures' claims, from a script or a notebook."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from nwn.hypothesis.record import HypothesisReport

__all__ = ["hypothesis"]


def hypothesis(overlay: str | Path, *, out: str | Path, overlays: Iterable[str | Path] = (),
               circuit: str | Path | None = None, only: Iterable[str] | None = None, seeds: int = 0,
               workers: int | None = None, scheduler: str | None = None, base: str | Path | None = None,
               quick: bool = False, bootstrap: int = 2000, seed: int = 0, progress: bool = False) -> HypothesisReport:
    """Run every figure for the base circuit and under a hypothesis, and compare them (``nwn hypothesis``).

    Parameters
    ----------
    overlay
        The hypothesis: an overlay file, applied on top of each figure run's experiment.
    out
        The output folder: ``hypothesis.json``, ``index.html``, ``base/`` and ``hypothesis/``
        (each an ``nwn figures`` folder). Calling again reuses every matching run.
    overlays
        Further overlays applied after ``overlay`` (``-o``).
    circuit
        The circuit (default: the packaged neuroWalknet hexapod, whose folder holds figures.yaml).
    only
        Figure ids (``["fig7"]``); default: every figure of the catalogue.
    seeds
        Random start postures per walking run, for both sides; every difference then gets a
        bootstrap interval over the figure's own runs and these.
    workers, scheduler
        Worker processes (default: the cores), or a Dask scheduler ``tcp://HOST:PORT``.
    base
        An ``nwn figures`` folder holding (or to hold) the base runs; default ``OUT/base``.
    quick
        Short runs for a smoke test.
    bootstrap, seed
        Resamples and seed of the intervals (same inputs and seed, same intervals).
    progress
        Lines per run and figure on stderr.

    Returns
    -------
    HypothesisReport
        ``.claims``, ``.changed``, ``.metrics``, ``.to_dataframe()``.

    Raises
    ------
    UsageError
        An unknown figure id, negative seeds, fewer than one worker or 100 resamples.
    CircuitError
        The circuit, the hypothesis or the catalogue is invalid.
    """
    from analysis.compare import Bootstrap
    from nwn.hypothesis.core import HypothesisSpec, run_hypothesis
    from nwn.hypothesis.record import HypothesisReport

    spec = HypothesisSpec(overlays=(Path(overlay), *(Path(o) for o in overlays)), out=Path(out),
                          circuit=Path(circuit) if circuit is not None else None,
                          only=tuple(only) if only is not None else None, seeds=int(seeds), workers=workers,
                          scheduler=scheduler, base=Path(base) if base is not None else None, quick=quick,
                          bootstrap=Bootstrap(n=int(bootstrap), seed=int(seed)), progress=progress)
    return HypothesisReport(spec.out, run_hypothesis(spec))
