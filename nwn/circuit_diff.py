"""``nwn.diff``: what overlays (or a second circuit) change in the compiled circuit."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from nwn_dsl.diff import CircuitDiff

__all__ = ["diff"]


def diff(circuit: str | Path | None = None, overlays: Iterable[str | Path] = (), against: str | Path | None = None,
         against_overlays: Iterable[str | Path] = ()) -> CircuitDiff:
    """The changes between two circuits as ``nwn diff`` lists them.

    Without ``against``: ``circuit`` against ``circuit`` with ``overlays``. With it: ``circuit``
    with ``overlays`` against ``against`` with ``against_overlays``.

    Parameters
    ----------
    circuit
        The circuit file (default: the packaged neuroWalknet hexapod).
    overlays, against, against_overlays
        As above.

    Returns
    -------
    nwn_dsl.diff.CircuitDiff
        ``.changes`` (units, synapses, couplings, conditions, parameters: added, removed,
        changed), ``.summary()``, ``.text()``, ``.to_dict()``.

    Raises
    ------
    CircuitError
        A file is missing or invalid.

    Examples
    --------
    >>> import nwn
    >>> from nwn_dsl.library import library_path
    >>> d = nwn.diff(overlays=[library_path("neurowalknet/experiments/backward.yaml")])
    >>> bool(d), d.counts()["params"]["changed"] > 0
    (True, True)
    """
    from nwn.run.settings import default_circuit
    from nwn_dsl.diff import diff_files
    from nwn_dsl.errors import CircuitError, Location

    circuit = Path(circuit) if circuit is not None else default_circuit()
    for path in (circuit, against, *overlays, *against_overlays):
        if path is not None and not Path(path).is_file():
            raise CircuitError("file not found", Location(str(path)))
    return diff_files(circuit, list(overlays), against, list(against_overlays))[2]
