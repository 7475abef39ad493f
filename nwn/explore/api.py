"""``nwn.explore``: the interactive page of a circuit, from a script or a notebook."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from nwn.explore import ExplorerPage

__all__ = ["explore"]


def explore(circuit: str | Path | None = None, *, out: str | Path, overlays: Iterable[str | Path] = (),
            params: Mapping[str, float] | None = None, run: Any = None, layout: str = "auto") -> ExplorerPage:
    """Write the explorer page of a circuit (``nwn explore``).

    Parameters
    ----------
    circuit
        The circuit file (default: the packaged neuroWalknet hexapod; with ``run`` alone, the
        run's own circuit, overlays and parameters).
    out
        The page to write; an existing file is replaced only if nwn explore wrote it.
    overlays, params
        Overlays applied in order and global parameters set (``-o``, ``--set``); what they
        change against the base circuit is marked.
    run
        A :class:`nwn.Run` or a run directory: the units it recorded show their traces.
    layout
        ``auto`` (Graphviz when installed), ``graphviz`` or ``grid``.

    Returns
    -------
    ExplorerPage
        The page's path and size, what it shows and what laid it out.

    Raises
    ------
    UsageError
        An ``out`` that nwn did not write, or a ``run`` that is not a complete run directory.
    CircuitError
        A circuit or overlay that does not load.
    """
    from nwn.explore import write_explorer

    path = getattr(run, "path", run)
    return write_explorer(out, circuit, overlays, params, run=path, layout=layout)
