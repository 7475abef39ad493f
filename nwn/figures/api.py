"""``nwn.figures``: the paper's figures regenerated, from a script or a notebook."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from nwn.figures.record import FigureSet

__all__ = ["figures"]


def figures(only: Iterable[str] | None = None, out: str | Path = "figures_out", *, workers: int | None = None,
            quick: bool = False, circuit: str | Path | None = None, overlays: Iterable[str | Path] = (),
            scheduler: str | None = None, progress: bool = False) -> FigureSet:
    """Regenerate the paper's figures and check their claims (``nwn figures``).

    Parameters
    ----------
    only
        Figure ids (``["fig3", "fig6"]``); default: every figure of the circuit's ``figures.yaml``.
    out
        The output folder: ``figures.json``, one plot per figure, ``index.html``, ``runs/``.
        Complete runs of an earlier call with the same configuration are reused.
    workers
        Runs in parallel processes (default: the cores).
    scheduler
        A Dask scheduler ``tcp://HOST:PORT`` to run the runs on instead.
    quick
        Short runs for a smoke test; every claim is then marked quick.
    circuit
        The circuit (default: the packaged neuroWalknet hexapod, whose folder holds figures.yaml).
    overlays
        A hypothesis: overlay files applied on top of every figure's experiment; each run keeps
        the settings (body, posture, velocity, duration, window) it has without them
        (``nwn figures -o HYP.yaml``).
    progress
        Print a line per figure and per run.

    Returns
    -------
    FigureSet
        ``.claims`` (records: figure, claim, paper, measured, tolerance, holds), ``.to_dataframe()``.

    Raises
    ------
    UsageError
        An unknown figure id, fewer than one worker.
    CircuitError
        The circuit, an overlay or the catalogue is invalid.
    """
    from nwn.figures.build import build_figures
    from nwn.figures.record import FigureSet
    from nwn.run.settings import default_circuit
    from nwn_dsl.errors import CircuitError, Location

    target = Path(out)
    files = [Path(o) for o in overlays]
    for path in files:
        if not path.is_file():
            raise CircuitError("file not found (an overlay file does not exist here)", Location(str(path)))
    data = build_figures(target, only=list(only) if only is not None else None, workers=workers, quick=quick,
                         circuit=Path(circuit) if circuit is not None else default_circuit(), quiet=not progress,
                         overlays=files, scheduler=scheduler)
    return FigureSet(target, data)
