"""The experiments of a circuit: the overlays in the ``experiments/`` folder beside it, by name.

An experiment is data like everything else (an overlay with a ``run:`` block); this registry
only finds one by its name, lists the others, and suggests the closest name for a misspelt one,
as the body registry does for bodies.
"""

from __future__ import annotations

from pathlib import Path

from nwn.errors import UsageError
from nwn_dsl.errors import Location, suggest

__all__ = ["EXPERIMENTS_FOLDER", "available_experiments", "experiment_path"]

#: Folder beside a circuit file that holds its experiments.
EXPERIMENTS_FOLDER = "experiments"


def available_experiments(circuit: str | Path) -> list[str]:
    """The names of the experiments of ``circuit`` (``<circuit dir>/experiments/NAME.yaml``), sorted.

    Examples
    --------
    >>> from nwn_dsl.library import library_path
    >>> names = available_experiments(library_path("neurowalknet/hexapod.yaml"))
    >>> "backward" in names and "knebel_all" in names
    True
    """
    folder = Path(circuit).parent / EXPERIMENTS_FOLDER
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def experiment_path(circuit: str | Path, name: str) -> Path:
    """The overlay file of the experiment ``name`` of ``circuit``.

    Raises
    ------
    UsageError
        No such experiment; the message lists the available ones and the closest name.

    Examples
    --------
    >>> from nwn_dsl.library import library_path
    >>> experiment_path(library_path("neurowalknet/hexapod.yaml"), "backward").name
    'backward.yaml'
    >>> experiment_path(library_path("neurowalknet/hexapod.yaml"), "backwards")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    nwn.errors.UsageError: ...unknown experiment 'backwards' (did you mean 'backward'?); available: ...
    """
    folder = Path(circuit).parent / EXPERIMENTS_FOLDER
    path = folder / f"{name}.yaml"
    if Path(name).name == name and path.is_file():
        return path
    available = available_experiments(circuit)
    raise UsageError(f"unknown experiment '{name}'{suggest(name, available)}; available: "
                     f"{', '.join(available) or 'none'} (in {folder})", Location("nwn run"))
