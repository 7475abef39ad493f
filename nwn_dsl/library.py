"""The packaged circuit library: where the circuits and body descriptions that ship with nwn live.

The files sit in the data package ``nwn_circuits`` (the repository's ``circuits/`` folder), found
through :mod:`importlib.resources`, so they are there after a normal wheel install as well as in
an editable checkout. Nothing here knows a particular model: a *circuit* is any top-level YAML
document with a ``circuit:`` key, its *experiments* and *hypotheses* are the overlays in the
folders of those names beside it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import yaml

from .inputs import InputFileError, read_input_file

__all__ = ["LibraryCircuit", "PACKAGE", "find_root", "library_circuits", "library_files", "library_path",
           "library_root", "named_documents"]

#: Import name of the data package that holds the shipped circuits.
PACKAGE = "nwn_circuits"
_OVERLAY_FOLDERS = ("experiments", "hypotheses")
#: The version key of every document of the language (the loader requires it).
_LANGUAGE_KEY = "nwn"
_DATA_SUFFIXES = {".yaml", ".yml", ".md", ".png", ".svg", ".txt"}


def library_root() -> Path:
    """The folder of the packaged circuits (``circuits/`` of the repository, the data package ``nwn_circuits``).

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> (library_root() / "neurowalknet" / "hexapod.yaml").is_file()
    True
    """
    return Path(str(resources.files(PACKAGE)))


def library_path(relative: str) -> Path:
    """A file of the packaged library by its path relative to the root.

    Parameters
    ----------
    relative : str
        E.g. ``"bodies/hector.yaml"``.

    Returns
    -------
    pathlib.Path
        The path (whether or not it exists).

    Examples
    --------
    >>> library_path("neurowalknet/figures.yaml").name
    'figures.yaml'
    """
    return library_root() / relative


def named_documents(folder: str, roots: Sequence[Path], name_of: Callable[[Path], str]) -> dict[str, Path]:
    """Name → file of the YAML documents in ``ROOT/folder/`` of each root, then in the library's.

    The first file of a name wins, so a library copied with ``nwn circuits --copy`` runs on its
    own, editable, bodies and scenes; ``name_of`` reads a document's name (and validates it).

    Parameters
    ----------
    folder : str
        The folder of each root (``bodies``, ``scenes``).
    roots : sequence of pathlib.Path
        Searched first, in order.
    name_of : callable
        Reads a document's name from its path.

    Returns
    -------
    dict of str to pathlib.Path
    """
    found: dict[str, Path] = {}
    for place in [Path(r) / folder for r in roots] + [library_path(folder)]:
        for path in sorted(place.glob("*.yaml")):
            found.setdefault(name_of(path), path)
    return found


def find_root(path: Path) -> Path:
    """The circuits root of a top-level file: the nearest ancestor named ``circuits``, else its folder.

    (Here rather than in the loader: a run finds its circuit's bodies without loading the schema.)

    Parameters
    ----------
    path : pathlib.Path
        A circuit file.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> find_root(library_path("neurowalknet/hexapod.yaml")) == library_root().resolve()
    True
    """
    for parent in path.resolve().parents:
        if parent.name == "circuits":
            return parent
    return path.resolve().parent


@dataclass(frozen=True)
class LibraryCircuit:
    """One circuit of a library folder, with the overlays that sit beside it.

    Attributes
    ----------
    path : pathlib.Path
        Its top-level file.
    name : str
        Its ``circuit:`` name.
    description : str
        Its ``description:``, on one line.
    experiments, hypotheses : tuple of str
        Names of the overlays in the ``experiments/`` and ``hypotheses/`` folders beside it.
    """

    path: Path
    name: str
    description: str
    experiments: tuple[str, ...]
    hypotheses: tuple[str, ...]


def _top_level(path: Path) -> dict:
    try:
        data = yaml.safe_load(read_input_file(path).decode("utf-8"))
    except (InputFileError, UnicodeDecodeError, yaml.YAMLError):
        return {}
    return data if isinstance(data, dict) else {}


def library_circuits(root: Path | None = None) -> list[LibraryCircuit]:
    """Every top-level circuit under ``root``, sorted by path.

    A circuit is a document of the language (``nwn:``) with a ``circuit:`` key that no other
    document includes (an included one is a part). Other data files that name a circuit under
    ``circuit:``, such as study files (``nwn_study:``), are not circuits.

    Parameters
    ----------
    root : pathlib.Path, optional
        Default: the packaged library.

    Returns
    -------
    list of LibraryCircuit

    Examples
    --------
    >>> hexapod = next(c for c in library_circuits() if c.name == "hexapod")
    >>> "backward" in hexapod.experiments, len(hexapod.hypotheses) > 0
    (True, True)
    """
    root = library_root() if root is None else Path(root)
    documents = {path: _top_level(path) for path in sorted(root.rglob("*.yaml"))
                 if path.parent.name not in _OVERLAY_FOLDERS}
    included = {(path.parent / str(name)).resolve() for path, data in documents.items()
                for name in (data.get("include") or []) if isinstance(data.get("include"), list)}
    found: list[LibraryCircuit] = []
    for path, data in documents.items():
        if "circuit" not in data or _LANGUAGE_KEY not in data or path.resolve() in included:
            continue
        overlays = {folder: tuple(sorted(p.stem for p in (path.parent / folder).glob("*.yaml")))
                    for folder in _OVERLAY_FOLDERS}
        description = " ".join(str(data.get("description") or "").split())
        found.append(LibraryCircuit(path, str(data["circuit"]), description, overlays["experiments"],
                                    overlays["hypotheses"]))
    return found


def library_files(root: Path | None = None) -> list[str]:
    """The library's data files, as paths relative to its root (``/``-separated), in order.

    ``nwn circuits --copy DIR`` copies them with the same layout (the application writes the
    copy, by its output rules: :func:`nwn.copy_circuits`).

    Parameters
    ----------
    root : pathlib.Path, optional
        Default: the packaged library.

    Returns
    -------
    list of str

    Examples
    --------
    >>> "neurowalknet/hexapod.yaml" in library_files()
    True
    """
    root = library_root() if root is None else Path(root)
    return [p.relative_to(root).as_posix() for p in sorted(root.rglob("*"))
            if p.is_file() and not p.is_symlink() and p.suffix in _DATA_SUFFIXES]
