"""Circuit operations of the API: ``nwn.diff`` (what overlays change) and ``nwn.copy_circuits``."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from nwn_dsl.diff import CircuitDiff

__all__ = ["copy_circuits", "diff"]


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


def copy_circuits(destination: str | Path) -> list[Path]:
    """Copy the packaged circuits, experiments, hypotheses and bodies out for editing (``nwn circuits --copy``).

    The copy keeps the library's layout, so ``DESTINATION/neurowalknet/hexapod.yaml`` validates
    and runs as it is, on the body descriptions of the copy.

    Parameters
    ----------
    destination
        A folder that does not hold any of the library's files yet.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    UsageError
        A file of the copy would replace one that is there already.

    Examples
    --------
    >>> import nwn, tempfile, pathlib
    >>> copies = nwn.copy_circuits(pathlib.Path(tempfile.mkdtemp()) / "circuits")
    >>> any(p.name == "hexapod.yaml" for p in copies)
    True
    """
    from nwn.errors import UsageError
    from nwn_dsl.errors import Location
    from nwn_dsl.library import copy_library

    try:
        return copy_library(destination)
    except FileExistsError as exc:
        raise UsageError(str(exc), Location("nwn circuits")) from None
