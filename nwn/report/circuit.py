"""The circuit part of a run report: what the run's overlays change, one leg's groups, and the
link to the circuit's explorer page (written beside the report, with the run's traces).

Both need the circuit files the manifest names. They are read again from disk, so a report
says when a file is missing or differs from the one that ran (its SHA-256 in the manifest).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from analysis.bounded import JsonFileError, read_text
from analysis.manifest import Manifest
from nwn.report import html
from nwn.run.manifest import changed_files
from nwn_dsl.errors import CircuitError

__all__ = ["CircuitContext", "circuit_context", "diagram_fragment", "explorer_fragment", "overlay_description",
           "overlay_fragment"]


class CircuitContext:
    """The run's circuit re-read from disk: the base graph, the run's graph and the diff between them.

    Parameters
    ----------
    path : pathlib.Path
        The circuit file.
    overlays : list of pathlib.Path
    params : dict of str to float
        The run's ``--set`` values.

    Raises
    ------
    CircuitError
        The circuit no longer loads.
    """

    def __init__(self, path: Path, overlays: list[Path], params: dict[str, float]):
        from nwn_dsl import circuit_graph
        from nwn_dsl.diff import diff_graphs

        self.path, self.overlays, self.params = path, overlays, params
        graphs = [circuit_graph(path)] + [circuit_graph(path, overlays[: k + 1]) for k in range(len(overlays))]
        self.base = graphs[0]
        self.graph = circuit_graph(path, overlays, params) if params else graphs[-1]
        self.diff = diff_graphs(self.base, self.graph)
        #: what each overlay changes on top of the ones before it
        self.steps = [diff_graphs(a, b) for a, b in zip(graphs[:-1], graphs[1:], strict=True)]


def circuit_context(manifest: Manifest) -> tuple[CircuitContext | None, list[str]]:
    """The circuit context of a run, or None with the reasons it could not be built.

    Parameters
    ----------
    manifest : Manifest

    Returns
    -------
    (CircuitContext or None, list of str)
        The context, and warnings (circuit files changed or missing since the run).
    """
    warnings = changed_files(manifest)
    path = Path(manifest.circuit.path)
    overlays = [Path(o.path) for o in manifest.circuit.overlays]
    if not path.is_file() or any(not o.is_file() for o in overlays):
        return None, warnings + ["the circuit files are not available, so the overlay summary and the diagram "
                                 "are left out"]
    try:
        return CircuitContext(path, overlays, dict(manifest.param_overrides)), warnings
    except CircuitError as exc:
        return None, warnings + [f"the circuit no longer loads: {exc.problems[0]}"]


#: Largest overlay file whose description the report reads again (bytes).
MAX_OVERLAY_BYTES = 16 * 1024 * 1024


def overlay_description(path: Path) -> str:
    """The ``description`` of an overlay file on one line (empty when it has none or cannot be read).

    Parameters
    ----------
    path : pathlib.Path
        The overlay file (YAML); read up to :data:`MAX_OVERLAY_BYTES`.

    Returns
    -------
    str
        The description with its whitespace runs collapsed to single spaces; ``""`` when the file
        is missing, too large, not UTF-8, not YAML, not a mapping or has no description.

    Examples
    --------
    >>> overlay_description(Path("no-such-overlay.yaml"))
    ''
    """
    import yaml

    try:
        doc = yaml.safe_load(read_text(path, MAX_OVERLAY_BYTES))
    except (OSError, JsonFileError, yaml.YAMLError):
        return ""
    text = doc.get("description") if isinstance(doc, dict) else ""
    return " ".join(str(text or "").split())


def overlay_fragment(ctx: CircuitContext | None, manifest: Manifest) -> str:
    """A table of the run's overlays: each with its description and what it changes on top of the ones before it.

    Then the total against the base circuit, with the changed global parameters spelled out.

    Parameters
    ----------
    ctx : CircuitContext or None
    manifest : Manifest

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    overlays = [o.path for o in manifest.circuit.overlays]
    overrides = manifest.param_overrides
    if not overlays and not overrides:
        return html.note("No overlays: the base circuit as it is.")
    parts = []
    if ctx is not None and overlays:
        rows = [{"overlay": Path(p).name, "description": overlay_description(Path(p)), "changes": d.summary()}
                for p, d in zip(overlays, ctx.steps, strict=True)]
        parts.append(html.table(rows, caption="Overlays in the order applied; changes are relative to the "
                                "circuit before each overlay (nwn diff)"))
        params = [{"parameter": c.name, "base": c.fields["value"][0], "this run": c.fields["value"][1]}
                  for c in ctx.diff.of("params", "changed") if not c.instance]
        parts.append(html.paragraph(f"Total against the base circuit: {ctx.diff.summary()}."))
        if params:
            parts.append(html.table(params, caption="Global parameters that differ from the base circuit"))
    elif overlays:
        parts.append(html.table([{"overlay": p} for p in overlays]))
    if overrides:
        parts.append(html.table([{"parameter": k, "value": v} for k, v in overrides.items()],
                                caption="Parameters set on the command line (--set)"))
    return html.join(parts)


def explorer_fragment(ctx: CircuitContext | None, run_dir: Path, page: Path) -> str:
    """Write the explorer of the run's circuit beside ``page`` (with the run's traces) and return
    the paragraph that links it; a note instead when it cannot be written.

    Parameters
    ----------
    ctx : CircuitContext or None
    run_dir : pathlib.Path
        The run whose recorded traces go into the explorer.
    page : pathlib.Path
        Where the report page is written (the explorer goes beside it).

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    from nwn.explore import explorer_path, write_explorer_of_graphs

    if ctx is None:
        return html.note("The circuit explorer needs the circuit files (see the warnings above).")
    target = explorer_path(page)
    try:
        write_explorer_of_graphs(target, ctx.base, ctx.graph, circuit=ctx.path, overlays=ctx.overlays,
                                 params=ctx.params, run=run_dir)
    except CircuitError as exc:
        return html.note(f"The circuit explorer was not written: {exc.problems[0]}")
    text = ("Every unit of the circuit, its inputs and outputs with weights, where each is declared and the "
            "traces this run recorded: ")
    return html.paragraph(text, html.link(target.name, "open the circuit explorer"), ".")


def diagram_fragment(ctx: CircuitContext | None, instance: str) -> str:
    """The groups of one instance (one box per group, connections summed) and, with overlays,
    the parts they change and their neighbours.

    Parameters
    ----------
    ctx : CircuitContext or None
    instance : str

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    from nwn_dsl import diagram
    from nwn_dsl.diff import focus, highlight_graph
    from nwn_dsl.views import collapse_groups

    if ctx is None:
        return html.note("The circuit diagram needs the circuit files (see the warnings above).")
    if instance not in ctx.graph.graph.get("instances", {}):
        return html.note(f"The circuit has no instance '{instance}' to draw.")
    figures = []
    if ctx.diff:
        graph = highlight_graph(ctx.base, ctx.graph, ctx.diff, instance)
        if any(c.instance == instance for c in ctx.diff.changes):
            figures.append((focus(graph), f"What the overlays change in {instance}: the changed parts and their "
                            "neighbours (nwn diff --focus; added purple, removed dashed grey, changed orange)."))
        figures.append((collapse_groups(graph), f"The groups of instance {instance} as run, the connections "
                        "between two groups summed, changes marked (nwn diagram --collapse groups)."))
    else:
        figures.append((collapse_groups(diagram.select(ctx.graph, instance=instance)),
                        f"The groups of instance {instance}: the connections between two groups summed "
                        f"(nwn diagram --instance {instance} --collapse groups)."))
    import matplotlib

    parts = []
    # text stays text when matplotlib draws (no Graphviz): a third smaller than glyph outlines
    with tempfile.TemporaryDirectory() as tmp, matplotlib.rc_context({"svg.fonttype": "none"}):
        for k, (graph, caption) in enumerate(figures):
            target = Path(tmp) / f"diagram{k}.svg"
            renderer = diagram.render(graph, target, "svg")
            parts.append(html.embed_file(tmp, target.name, caption=f"{caption} Drawn by {renderer}."))
    return html.join(parts)
