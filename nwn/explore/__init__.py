"""``nwn explore``: one self-contained HTML page to read a circuit by clicking through it.

The circuit is drawn as nested boxes, instance → group → unit, collapsed to groups at first
with the connections between groups summed; a click opens or closes a group. The search finds
units by name, label or the paper's number. A unit's panel lists its kind and parameters, its
inputs and outputs with weights and signs, the conditions, currents and outputs that read or
write it, and where each is declared (file:line:column). With overlays, what they add, remove
or change is marked (the changes of ``nwn diff``) and a toggle shows only that; with a run,
the unit's recorded trace is in its panel. Positions are computed ahead (Graphviz when
installed), so the page opens fast.

Typical use::

    import nwn
    page = nwn.explore(out="circuit.html", overlays=["circuits/neurowalknet/experiments/backward.yaml"])
    page.path, page.bytes, page.changes

(``nwn.explore`` is :func:`nwn.explore.api.explore`, a keyword form of :func:`write_explorer`.)

Modules: :mod:`.document` (graph → the page's JSON), :mod:`.layout` (positions),
:mod:`.traces` (a run's unit traces), :mod:`.page` (the HTML, its CSP), ``explorer.js`` and
``explorer.css`` (the page's own script and style).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from nwn.errors import UsageError
from nwn_dsl.errors import CircuitError, Location

if TYPE_CHECKING:  # networkx is imported when a page is built, not with ``import nwn``
    import networkx as nx

__all__ = ["ExplorerPage", "explorer_path", "write_explorer", "write_explorer_of_graphs"]

_HERE = Location("nwn explore")


@dataclass(frozen=True)
class ExplorerPage:
    """What :func:`write_explorer` wrote.

    Attributes
    ----------
    path
        The page.
    bytes
        Its size.
    units, groups, connections
        What it shows (removed parts of an overlay included).
    changes
        Changes of the overlays and parameters against the base circuit (``nwn diff``).
    traces
        Units with a recorded trace from the run (0 without a run).
    layout
        What computed the positions: ``graphviz`` or ``grid``.
    warnings
        Things the reader should know (e.g. a circuit file changed since the run).
    """

    path: Path
    bytes: int
    units: int
    groups: int
    connections: int
    changes: int
    traces: int
    layout: str
    warnings: tuple[str, ...] = ()


def explorer_path(page: str | Path) -> Path:
    """Where a report page's explorer lives: beside it, ``NAME.circuit.html``.

    Parameters
    ----------
    page : str or pathlib.Path
        The report page.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> explorer_path("runs/walk/report.html").as_posix()
    'runs/walk/report.circuit.html'
    """
    page = Path(page)
    return page.with_name(f"{page.stem}.circuit.html")


def _check_target(out: Path) -> None:
    """Replace only a page nwn wrote (recognised by its generator tag), never another file."""
    from nwn.report import html

    if out.is_dir():
        raise UsageError(f"--out {out}: is a folder; give the name of the page to write", _HERE)
    if (out.exists() or out.is_symlink()) and (not out.is_file() or out.is_symlink() or not html.is_nwn_page(out)):
        raise UsageError(f"--out {out}: exists and is not a page of nwn explore; choose another file name "
                         "or remove it first", _HERE)


def write_explorer_of_graphs(out: str | Path, base: nx.MultiDiGraph, graph: nx.MultiDiGraph, *, circuit: Path,
                             overlays: Iterable[str | Path] = (), params: Mapping[str, float] | None = None,
                             run: str | Path | None = None, layout: str = "auto",
                             warnings: Iterable[str] = ()) -> ExplorerPage:
    """Write the explorer of already built graphs: ``base`` without, ``graph`` with the overlays.

    Parameters
    ----------
    out
        The page to write (an existing file is replaced only if nwn explore wrote it).
    base, graph
        Graphs of :func:`nwn_dsl.circuit_graph`; their difference is marked.
    circuit, overlays, params
        What the graphs were built from (for the page's header and relative file names).
    run
        A run directory whose recorded unit traces go into the units' panels.
    layout
        ``auto`` (Graphviz when installed), ``graphviz`` or ``grid``.

    Raises
    ------
    CircuitError
        When ``out`` is a file nwn did not write, or ``run`` is not a readable run directory.
    """
    from analysis import RunDirectoryError
    from nwn.report import html
    from nwn_dsl.diff import diff_graphs

    from .document import explorer_document
    from .page import explorer_html
    from .traces import unit_traces

    out = Path(out)
    _check_target(out)
    overlays = [Path(o) for o in overlays]
    params = dict(params or {})
    diff = diff_graphs(base, graph)
    traces = None
    if run is not None:
        try:
            traces = unit_traces(run, graph)
        except RunDirectoryError as exc:
            raise UsageError(f"--run {run}: {exc}", _HERE) from None
    document, lay = explorer_document(base, graph, diff, circuit=Path(circuit), overlays=overlays, params=params,
                                      traces=traces, layout=layout)
    name = document["circuit"]["name"] or Path(circuit).stem
    parts = [Path(circuit).name] + [f"+ {o.name}" for o in overlays]
    parts += [f"{k}={v}" for k, v in document["circuit"]["params"].items()]
    if traces is not None:
        parts.append(f"traces of run {traces['run']}")
    written = html.write_page(out, explorer_html(document, f"Circuit {name}", " ".join(parts)))
    return ExplorerPage(written, written.stat().st_size, len(document["units"]), len(document["groups"]),
                        len(document["edges"]), len(diff), len((traces or {}).get("units", {})), lay.renderer,
                        tuple(warnings))


def _run_circuit(run: Path) -> tuple[Path, list[Path], dict[str, float], list[str]]:
    """The circuit file, overlays and ``--set`` parameters a run recorded, with file warnings."""
    from analysis import RunDirectoryError, load_run
    from nwn.run.manifest import changed_files

    try:
        manifest = load_run(run).manifest
    except RunDirectoryError as exc:
        raise UsageError(f"--run {run}: {exc}", _HERE) from None
    path = Path(manifest.circuit.path)
    overlays = [Path(o.path) for o in manifest.circuit.overlays]
    for p in [path, *overlays]:
        if not p.is_file():
            raise UsageError(f"--run {run}: the run's circuit file {p} is missing; give the circuit and "
                             "overlays on the command line", _HERE)
    return path, overlays, dict(manifest.param_overrides), changed_files(manifest)


def write_explorer(out: str | Path, circuit: str | Path | None = None, overlays: Iterable[str | Path] = (),
                   params: Mapping[str, float] | None = None, run: str | Path | None = None,
                   layout: str = "auto") -> ExplorerPage:
    """Write the explorer page of a circuit file (default: the packaged neuroWalknet hexapod).

    Parameters
    ----------
    out
        The page to write (an existing file is replaced only if nwn explore wrote it).
    circuit, overlays, params
        The circuit, the overlays applied in order and global parameters to set. With ``run``
        and none of them, the run's own circuit, overlays and parameters.
    run
        A run directory: each unit it recorded shows its trace in its panel.
    layout
        ``auto`` (Graphviz when installed), ``graphviz`` or ``grid``.

    Returns
    -------
    ExplorerPage
        Where the page is and what it shows.

    Raises
    ------
    CircuitError
        For a circuit or overlay that does not load, a file that is not there, or an ``out``
        that nwn did not write.

    Examples
    --------
    >>> page = write_explorer("x.html", overlays=["experiments/backward.yaml"])  # doctest: +SKIP
    >>> page.changes, page.layout  # doctest: +SKIP
    (137, 'grid')
    """
    from nwn.run.settings import default_circuit
    from nwn_dsl import circuit_graph

    warnings: list[str] = []
    overlays = [Path(o) for o in overlays]
    if run is not None and circuit is None and not overlays and not params:
        circuit, overlays, params, warnings = _run_circuit(Path(run))
    circuit = Path(circuit) if circuit is not None else default_circuit()
    for label, p in [("circuit", circuit)] + [("overlay", o) for o in overlays]:
        if not p.is_file():
            raise CircuitError(f"file not found (a {label} file does not exist here)", Location(str(p)))
    base = circuit_graph(circuit)
    graph = circuit_graph(circuit, overlays, params) if overlays or params else base
    return write_explorer_of_graphs(out, base, graph, circuit=circuit, overlays=overlays, params=params, run=run,
                                    layout=layout, warnings=warnings)
