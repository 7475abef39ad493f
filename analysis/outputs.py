"""What nwn may write, replace and delete: the one set of rules for every output of every command.

Output folders (a run directory, a sweep folder, a figures folder, a demo folder, a copy of the
circuit library, a comparison) and output files (pages) follow the same rules:

1. **Only into its own kind of output.** A command writes into a folder that does not exist,
   an empty one, or one it recognises as its own kind (:class:`OutputKind`: a marker file
   ``.nwn-output`` naming the kind, or the JSON file such a folder always holds, e.g. a run
   directory's ``manifest.json``). Any other existing folder is refused with a message that says
   how to proceed; nothing in it is touched. A file is replaced only if nwn wrote it (a page
   carries ``<meta name="generator" content="nwn">``).
2. **``--force`` replaces only nwn's own outputs.** A run directory is replaced with ``--force``
   only when it is a run directory and holds nothing but files nwn writes into one; a user's file
   in it stops the command before anything is written.
3. **One writer at a time.** :func:`lock` takes an exclusive lock (``flock``) on
   ``.NAME.nwn-lock`` beside the target for as long as the command writes it; a second writer of
   the same folder fails at once, naming the first one's process id. The kernel releases the
   lock when a process dies, so a killed writer never blocks the next one.
4. **No link followed out of the target.** The target itself must not be a symbolic link, and
   every folder nwn creates or writes into below it is checked not to be one (:func:`child`);
   files are written by renaming a new file over the name, which replaces a link instead of
   writing through it.
5. **Failures leave nothing behind.** Files are written to a temporary name beside the target
   and renamed into place when complete; folders are built in a hidden temporary folder and
   renamed (:func:`publish_dir`); folders a failed command created are removed again; leftovers
   of a killed writer are removed by the next writer of the same target.

This module imports nothing but the standard library, so the run-directory writer
(:mod:`analysis.run_dir`) and every command of ``nwn`` use it.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import uuid
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

__all__ = [
    "CIRCUITS",
    "COMPARE",
    "DEMO",
    "FIGURES",
    "LOCK_SUFFIX",
    "MARKER_NAME",
    "OutputError",
    "OutputKind",
    "RUN",
    "SWEEP",
    "atomic_write",
    "atomic_write_text",
    "check_file",
    "check_target",
    "child",
    "claim",
    "clean_leftovers",
    "copy_files",
    "lock",
    "publish_dir",
    "write_file",
]

#: The marker file of an output folder: ``{"schema": "nwn.output/1", "kind": NAME}``.
MARKER_NAME = ".nwn-output"
MARKER_SCHEMA = "nwn.output/1"
#: Suffix of the lock file beside a target (``.NAME.nwn-lock``).
LOCK_SUFFIX = ".nwn-lock"
#: Largest marker or signature file read to recognise a folder (bytes).
_SIGNATURE_BYTES = 1 << 20
#: mkstemp creates private files; results are meant to be shared like normal output.
_FILE_MODE = 0o644


class OutputError(Exception):
    """nwn will not write there; the message names the target, why, and what to do instead.

    Examples
    --------
    >>> str(OutputError("D exists and is not a sweep folder"))
    'D exists and is not a sweep folder'
    """


# ----------------------------------------------------------------------------- kinds


@dataclass(frozen=True)
class OutputKind:
    """A kind of output folder: how it is recognised and which of its entries are nwn's.

    Attributes
    ----------
    name
        The kind in the marker file (``run``, ``sweep``, ...).
    noun
        How messages call it ("run directory").
    files
        Names of the top-level entries nwn writes into such a folder (``--force`` replaces a
        folder only if it holds nothing else).
    signature
        ``(file name, schema prefix)``: a JSON file whose ``schema`` starts with the prefix marks
        folders of this kind written before the marker existed (and run directories, which
        have no marker: their manifest is written last).
    replaced
        Written whole and replaced (``--force``), not updated in place.
    """

    name: str
    noun: str
    files: frozenset[str] = field(default_factory=frozenset)
    signature: tuple[str, str] | None = None
    replaced: bool = False

    def recognises(self, folder: Path) -> bool:
        """True when ``folder`` is an output of this kind (marker or signature file)."""
        marker = _read_json(folder / MARKER_NAME)
        if isinstance(marker, dict) and marker.get("schema") == MARKER_SCHEMA:
            return marker.get("kind") == self.name
        if self.signature is None:
            return False
        data = _read_json(folder / self.signature[0])
        return isinstance(data, dict) and str(data.get("schema", "")).startswith(self.signature[1])

    def foreign(self, folder: Path) -> list[str]:
        """Top-level entries of ``folder`` that nwn does not write into this kind of folder: not
        among :attr:`files` and not recorded under ``files`` of its signature file (a run's
        manifest records every file of the run)."""
        recorded = _read_json(folder / self.signature[0]) if self.signature else None
        listed = recorded.get("files") if isinstance(recorded, dict) else None
        own = self.files | (set(listed) if isinstance(listed, dict) else set())
        return sorted(e.name for e in _entries(folder) if e.name not in own and e.name != MARKER_NAME)


#: A run directory (``analysis.run_dir``): replaced whole, recognised by its manifest.
RUN = OutputKind("run", "run directory", frozenset({
    "manifest.json", "trace.npz", "summary.json", "INCOMPLETE", "report.html",
    "footfall.png", "footfall.svg", "motor_bursts.png", "motor_bursts.svg"}),
    signature=("manifest.json", "nwn.run.manifest/"), replaced=True)
#: A sweep folder (``nwn sweep``): updated in place (complete runs are kept).
SWEEP = OutputKind("sweep", "sweep folder", signature=("sweep.json", "nwn.sweep"))
#: A figures folder (``nwn figures``): updated in place (matching runs are reused).
FIGURES = OutputKind("figures", "figures folder", signature=("figures.json", "nwn.figures/"))
#: A demo folder (``nwn demo``): the leg diagram and the walk's run directory.
DEMO = OutputKind("demo", "demo folder")
#: A copy of the circuit library (``nwn circuits --copy``): files are added, never overwritten.
CIRCUITS = OutputKind("circuits", "copy of the circuit library")
#: A comparison (``nwn compare --out``): compare.json and its figure.
COMPARE = OutputKind("compare", "comparison folder", signature=("compare.json", "nwn.compare"))
#: A hypothesis report (``nwn hypothesis``): updated in place (its figures folders' runs are reused).
HYPOTHESIS = OutputKind("hypothesis", "hypothesis folder", signature=("hypothesis.json", "nwn.hypothesis/"))
#: A sensitivity analysis (``nwn sensitivity``): updated in place (complete runs are kept).
SENSITIVITY = OutputKind("sensitivity", "sensitivity folder", signature=("sensitivity.json", "nwn.sensitivity/"))
#: A parameter search (``nwn search``): its study database, shared by every process that runs it.
SEARCH = OutputKind("search", "search folder", signature=("search.json", "nwn.search/"))


def _read_json(path: Path) -> object:
    """A small JSON file's content, or None (missing, a link, too large, not JSON)."""
    try:
        if path.is_symlink() or not path.is_file() or path.stat().st_size > _SIGNATURE_BYTES:
            return None
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None


def _leftover(name: str) -> bool:
    """Hidden entries nwn itself leaves beside or inside a target (temporary folders and files, locks)."""
    return name.startswith(".") and (".tmp" in name or ".old-" in name or name.endswith(LOCK_SUFFIX))


def _entries(folder: Path) -> list[os.DirEntry]:
    with os.scandir(folder) as it:
        return [e for e in it if not _leftover(e.name)]


def _first(names: Iterable[str]) -> str:
    names = list(names)
    more = f" and {len(names) - 1} more" if len(names) > 1 else ""
    return f"'{names[0]}'{more}"


# ----------------------------------------------------------------------------- checking a target


def _writable(target: Path) -> None:
    """The nearest existing ancestor of ``target`` is a folder that accepts a file now."""
    ancestor = target.absolute().parent
    while not ancestor.exists() and not ancestor.is_symlink():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(f"cannot write {target}: {ancestor} is not a folder")
    try:
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {ancestor} does not accept files ({exc.strerror or exc})") from None


def check_target(target: str | Path, kind: OutputKind, force: bool = False) -> Path:
    """Whether a command may write an output of ``kind`` at ``target``; raise OutputError if not.

    A missing target is fine (its parent folders are created when it is written). An existing
    one must be a real folder (not a link), and either empty or of ``kind``; a kind that is
    replaced whole needs ``force`` and must hold only files nwn writes into it.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> (d / "notes.txt").write_text("mine") and None
    >>> try:
    ...     check_target(d, SWEEP)
    ... except OutputError as exc:
    ...     print(str(exc).split(";")[0].replace(str(d), "D"))
    D exists and is not a sweep folder (it holds 'notes.txt')
    """
    target = Path(target)
    if target.is_symlink():
        raise OutputError(f"{target} is a symbolic link; nwn writes only into real folders: give the folder "
                          "itself or another output path")
    if target.exists():
        if not target.is_dir():
            raise OutputError(f"{target} exists and is not a folder; choose another output path")
        entries = _entries(target)
        if kind.recognises(target):
            if kind.replaced and not force:
                raise OutputError(f"{target} already exists (a {kind.noun}; use --force to replace it)")
            foreign = kind.foreign(target) if kind.replaced else []
            if foreign:
                raise OutputError(f"{target} holds {_first(foreign)}, which nwn does not write into a {kind.noun}; "
                                  "--force replaces only nwn's own files: move them out or choose another output "
                                  "path")
        elif entries:
            raise OutputError(f"{target} exists and is not a {kind.noun} (it holds {_first(e.name for e in entries)}); "
                              "nwn writes only into new or empty folders or its own outputs: choose another output "
                              "path, or empty the folder yourself")
        elif kind.replaced and not force:
            raise OutputError(f"{target} already exists (an empty folder; use --force to replace it)")
    _writable(target)
    return target


def check_file(path: str | Path, owned: Callable[[Path], bool], what: str = "file") -> Path:
    """Whether a command may write the file ``path``: a new name, or a file nwn wrote.

    Parameters
    ----------
    path : str or pathlib.Path
    owned : callable
        ``owned(path)`` is true for a file of nwn's own (a page: its generator tag).
    what : str, optional
        What the file is, for the message ("page").

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    OutputError
        ``path`` is a folder, a link, another file, or its folder accepts no files.
    """
    path = Path(path)
    if path.is_symlink():
        raise OutputError(f"{path} is a symbolic link; nwn does not write through links: choose another file name")
    if path.is_dir():
        raise OutputError(f"{path} is a folder; give a file name for the {what}")
    if path.exists() and not owned(path):
        raise OutputError(f"{path} exists and is not a {what} nwn wrote; nwn replaces only its own files: choose "
                          "another file name, or remove it yourself")
    _writable(path)
    return path


def write_file(path: str | Path, data: bytes, owned: Callable[[Path], bool], what: str = "file") -> Path:
    """Write ``data`` to ``path`` atomically, replacing only a file for which ``owned(path)`` holds.

    Missing parent folders are created (and removed again if the write fails).

    Parameters
    ----------
    path : str or pathlib.Path
    data : bytes
    owned : callable
        As :func:`check_file`.
    what : str, optional

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    OutputError
        As :func:`check_file`, before anything is written.
    """
    path = check_file(path, owned, what)
    created = _make_parents(path.parent)
    try:
        return atomic_write(path, lambda fh: fh.write(data))
    except BaseException:
        _remove_empty(created, path.parent)
        raise


# ----------------------------------------------------------------------------- writing


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], None]) -> Path:
    """Call ``write`` on a temporary file beside ``path`` and rename it into place.

    Readers (and a crashed writer) never see half a file; a link at ``path`` is replaced, not
    followed.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write.
    write : callable
        Called with the open binary temporary file; writes the content.

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> atomic_write(target, lambda fh: fh.write(b"ok")).read_bytes()
    b'ok'
    """
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def atomic_write_text(path: str | Path, text: str) -> Path:
    """:func:`atomic_write` of ``text`` as UTF-8.

    Parameters
    ----------
    path : str or pathlib.Path
    text : str

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


def child(root: str | Path, *parts: str, create: bool = True) -> Path:
    """``root/parts...`` with every folder on the way below ``root`` a real folder.

    nwn never writes through a link placed inside its output. The last part is not created (it
    is what the caller writes).

    Parameters
    ----------
    root : str or pathlib.Path
        The output folder (created if missing, with ``create``).
    *parts : str
        Plain names, no separators or ``..``.
    create : bool, optional
        Create the missing folders on the way (default); else only check the existing ones.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    OutputError
        A folder on the way is a link or a file, or a part is not a plain name.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> child(root, "runs", "fig3", "v50").relative_to(root).as_posix(), (root / "runs" / "fig3").is_dir()
    ('runs/fig3/v50', True)
    >>> (root / "link").symlink_to(tempfile.mkdtemp())
    >>> child(root, "link", "x")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    analysis.outputs.OutputError: .../link is a symbolic link inside the output ...
    """
    path = Path(root)
    if path.is_symlink():
        raise OutputError(f"{path} is a symbolic link; nwn writes only into real folders: give the folder itself "
                          "or another output path")
    if create:
        path.mkdir(parents=True, exist_ok=True)
    for k, part in enumerate(parts):
        if part in ("", ".", "..") or "/" in part or "\\" in part:
            raise OutputError(f"{root}: '{part}' is not a plain name inside the output")
        path = path / part
        if path.is_symlink():
            raise OutputError(f"{path} is a symbolic link inside the output {root}; nwn does not write through "
                              "links: remove it or choose another output path")
        if k < len(parts) - 1:
            if path.exists() and not path.is_dir():
                raise OutputError(f"{path} is in the way: a file where the output {root} needs a folder")
            if create:
                path.mkdir(exist_ok=True)
    return path


def claim(folder: str | Path, kind: OutputKind) -> Path:
    """Create ``folder`` (if missing) and write its marker, so later commands recognise it.

    Parameters
    ----------
    folder : str or pathlib.Path
    kind : OutputKind

    Returns
    -------
    pathlib.Path
        ``folder``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = claim(pathlib.Path(tempfile.mkdtemp()) / "demo", DEMO)
    >>> DEMO.recognises(folder), SWEEP.recognises(folder)
    (True, False)
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    marker = folder / MARKER_NAME
    if not kind.recognises(folder) or not marker.is_file():
        atomic_write_text(marker, json.dumps({"schema": MARKER_SCHEMA, "kind": kind.name}) + "\n")
    return folder


def copy_files(sources: Iterable[tuple[Path, str]], destination: str | Path) -> list[Path]:
    """Copy each ``(source file, relative path)`` below ``destination``; never overwrite, never follow a link.

    Every file is created new (``O_EXCL | O_NOFOLLOW``) in real folders (:func:`child`); one
    that exists already stops the copy before anything is written. On a failure the files and
    folders copied so far are removed.

    Parameters
    ----------
    sources : iterable of (pathlib.Path, str)
        The file to copy and its ``/``-separated path below ``destination``.
    destination : str or pathlib.Path

    Returns
    -------
    list of pathlib.Path
        The copies.

    Raises
    ------
    OutputError
        A file would be overwritten, or a folder on the way is a link.
    """
    destination = Path(destination)
    items = [(Path(src), [p for p in rel.split("/") if p]) for src, rel in sources]
    clashes = [destination.joinpath(*parts) for _, parts in items if os.path.lexists(destination.joinpath(*parts))]
    if clashes:
        raise OutputError(f"{clashes[0]} already exists ({len(clashes)} file(s) would be overwritten); copy into "
                          "a new or empty folder")
    copies: list[Path] = []
    created = _make_parents(destination)
    folders = set(_folders(destination)) if created is None else set()
    try:
        for source, parts in items:
            target = child(destination, *parts)
            flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_BINARY", 0)
            fd = os.open(target, flags, _FILE_MODE)
            copies.append(target)
            with os.fdopen(fd, "wb") as out, open(source, "rb") as src:
                shutil.copyfileobj(src, out)
            shutil.copystat(source, target)
    except BaseException:
        for path in copies:
            path.unlink(missing_ok=True)
        for folder in sorted((p for p in _folders(destination) if p not in folders), reverse=True):
            _remove_empty(folder, folder)
        _remove_empty(created, destination)
        raise
    return copies


def _folders(root: Path) -> list[Path]:
    """Every real folder below ``root`` (links are not followed)."""
    return [Path(top) / name for top, names, _ in os.walk(root) for name in names
            if not (Path(top) / name).is_symlink()]


def _make_parents(folder: Path) -> Path | None:
    """Create ``folder`` and its missing parents; return the topmost one created (None: all existed)."""
    missing = []
    probe = folder.absolute()
    while not probe.exists() and not probe.is_symlink():
        missing.append(probe)
        probe = probe.parent
    folder.mkdir(parents=True, exist_ok=True)
    return missing[-1] if missing else None


def _remove_empty(top: Path | None, folder: Path) -> None:
    """Remove ``folder`` and its parents up to ``top`` (folders this process created) while empty."""
    if top is None:
        return
    probe = folder.absolute()
    while True:
        try:
            probe.rmdir()
        except OSError:
            return
        if probe == top:
            return
        probe = probe.parent


def clean_leftovers(target: Path) -> None:
    """Remove what a killed writer of ``target`` left beside it: its temporary folders.

    A previous version is put back if the writer died between moving it aside and renaming the
    new one into place.

    Parameters
    ----------
    target : pathlib.Path
    """
    parent = target.parent
    if not parent.is_dir():
        return
    for stale in sorted(parent.glob(f".{target.name}.tmp-*")):
        if stale.is_dir() and not stale.is_symlink():
            shutil.rmtree(stale, ignore_errors=True)
    olds = sorted((p for p in parent.glob(f".{target.name}.old-*") if p.is_dir() and not p.is_symlink()),
                  key=lambda p: p.stat().st_mtime)
    if olds and not os.path.lexists(target):
        os.replace(olds.pop(), target)
    for stale in olds:
        shutil.rmtree(stale, ignore_errors=True)


def publish_dir(target: Path, fill: Callable[[Path], object]) -> Path:
    """Build a folder in a hidden temporary folder beside ``target``, then rename it into place.

    ``fill(tmp)`` writes the files. An existing ``target`` (checked by :func:`check_target`)
    is replaced only once the new one is complete; on any failure (a full disk, Ctrl-C) the
    temporary folder is removed, the old folder, if any, is put back, and parent folders this
    call created are removed, so nothing half-written ever has the target's name.

    Parameters
    ----------
    target : pathlib.Path
    fill : callable
        ``fill(tmp)`` writes the files into the temporary folder.

    Returns
    -------
    pathlib.Path
        ``target``.

    Raises
    ------
    OutputError
        ``target`` is a link.
    """
    if target.is_symlink():
        raise OutputError(f"{target} is a symbolic link; nwn does not replace links: remove it or choose another "
                          "output path")
    created = _make_parents(target.parent)
    clean_leftovers(target)
    tag = uuid.uuid4().hex[:8]
    tmp = target.parent / f".{target.name}.tmp-{tag}"
    old = target.parent / f".{target.name}.old-{tag}"
    try:
        tmp.mkdir()
        fill(tmp)
        if target.is_symlink():
            raise OutputError(f"{target} became a symbolic link while it was written; nothing was replaced")
        if target.exists():
            os.replace(target, old)
        os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old.exists() and not os.path.lexists(target):
            os.replace(old, target)
        _remove_empty(created, target.parent)
        raise
    shutil.rmtree(old, ignore_errors=True)
    return target


# ----------------------------------------------------------------------------- one writer at a time

#: Locks this process holds: lock-file path → (descriptor, depth), so a command may lock a
#: target it is writing again (``nwn run`` holds the run directory's lock while it writes it).
_held: dict[str, list[int]] = {}


def _lock_path(target: Path) -> Path:
    return target.parent / f".{target.name}{LOCK_SUFFIX}"


def _try_lock(fd: int) -> bool:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: the O_EXCL file is the lock
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def _holder(path: Path) -> str:
    try:
        text = path.read_text(encoding="ascii", errors="replace").strip()[:20]
    except OSError:
        return "another nwn process"
    return f"another nwn process (pid {text})" if text.isdigit() else "another nwn process"


def _open_lock(path: Path, target: Path) -> int:
    """The descriptor of the locked lock file, or OutputError (naming ``target``) if another process holds it."""
    posix = os.name == "posix"
    flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    if not posix:  # pragma: no cover
        flags |= os.O_EXCL
    for _ in range(100):
        try:
            fd = os.open(path, flags, _FILE_MODE)
        except FileExistsError:  # pragma: no cover - not POSIX
            raise OutputError(f"{target} is being written by {_holder(path)} (or {path} is stale: remove "
                              "it)") from None
        except OSError as exc:
            raise OutputError(f"cannot lock {path}: {exc.strerror or exc}") from None
        if not _try_lock(fd):
            os.close(fd)
            raise OutputError(f"{target} is being written by {_holder(path)}; wait for it to finish or choose "
                              "another output path")
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(path, follow_symlinks=False))
        except FileNotFoundError:
            same = False
        if same:  # else the previous holder removed the file between our open and our lock: again
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            return fd
        os.close(fd)
    raise OutputError(f"cannot lock {path}: it keeps changing")  # pragma: no cover


@contextmanager
def lock(target: str | Path) -> Iterator[Path]:
    """Hold the lock of ``target`` (``.NAME.nwn-lock`` beside it) while the block runs.

    The lock file is removed afterwards, and so are parent folders created for it that are
    still empty (the block failed, or wrote nothing). The same process may lock a target it
    holds again.

    Parameters
    ----------
    target : str or pathlib.Path

    Yields
    ------
    pathlib.Path
        ``target``.

    Raises
    ------
    OutputError
        Another process holds the lock (the message names its process id), or the target's
        folder accepts no files.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with lock(folder / "run"):
    ...     sorted(p.name for p in folder.iterdir())
    ['.run.nwn-lock']
    >>> list(folder.iterdir())
    []
    """
    target = Path(target)
    path = _lock_path(target.absolute())
    key = str(path)
    if key in _held and _held[key][1] > 0:
        _held[key][1] += 1
        try:
            yield target
        finally:
            _held[key][1] -= 1
        return
    _writable(target)  # a read-only file system or a file in the way: one line, before any folder is made
    created = _make_parents(path.parent)
    try:
        fd = _open_lock(path, target)
    except BaseException:
        _remove_empty(created, path.parent)
        raise
    _held[key] = [fd, 1]
    try:
        yield target
    finally:
        del _held[key]
        try:
            path.unlink()
        except OSError:
            pass
        os.close(fd)
        _remove_empty(created, path.parent)
