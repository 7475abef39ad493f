"""The circuit part of a run report: what the run's overlays change, and one leg's diagram.

Both need the circuit files the manifest names. They are read again from disk, so a report
says when a file is missing or differs from the one that ran (its SHA-256 in the manifest).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from analysis.manifest import Manifest
from nwn.report import html
from nwn.run.manifest import file_digest
from nwn_dsl.errors import CircuitError

__all__ = ["CircuitContext", "circuit_context", "diagram_fragment", "overlay_description", "overlay_fragment"]


class CircuitContext:
    """The run's circuit re-read from disk: base graph, run graph and the diff between them."""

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


def _changed_files(manifest: Manifest) -> list[str]:
    """Files of the run that are missing now or whose content differs from the recorded digest."""
    out = []
    for entry in (*manifest.circuit.files, *manifest.circuit.overlays):
        path = Path(entry.path)
        if not path.is_file():
            out.append(f"{path} (missing)")
        elif file_digest(path) != entry.sha256:
            out.append(f"{path} (changed since the run)")
    return out


def circuit_context(manifest: Manifest) -> tuple[CircuitContext | None, list[str]]:
    """The context, or None with the reasons it could not be built (and file warnings)."""
    warnings = _changed_files(manifest)
    path = Path(manifest.circuit.path)
    overlays = [Path(o.path) for o in manifest.circuit.overlays]
    if not path.is_file() or any(not o.is_file() for o in overlays):
        return None, warnings + ["the circuit files are not available, so the overlay summary and the diagram "
                                 "are left out"]
    try:
        return CircuitContext(path, overlays, dict(manifest.param_overrides)), warnings
    except CircuitError as exc:
        return None, warnings + [f"the circuit no longer loads: {exc.problems[0]}"]


def overlay_description(path: Path) -> str:
    """The ``description`` of an overlay file on one line (empty when it has none or cannot be read)."""
    import yaml

    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return ""
    text = doc.get("description") if isinstance(doc, dict) else ""
    return " ".join(str(text or "").split())


def overlay_fragment(ctx: CircuitContext | None, manifest: Manifest) -> str:
    """A table: each overlay, its description and what it changes on top of the ones before it;
    then the total against the base circuit, with the changed global parameters spelled out."""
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
    return "".join(parts)


def diagram_fragment(ctx: CircuitContext | None, instance: str) -> str:
    """The SVG diagram of one instance; with overlays, the parts they change are marked."""
    from nwn_dsl import diagram
    from nwn_dsl.diff import focus, highlight_graph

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
        figures.append((graph, f"The whole circuit of instance {instance} as run, changes marked."))
    else:
        figures.append((diagram.select(ctx.graph, instance=instance),
                        f"Circuit of instance {instance} (nwn diagram --instance {instance})."))
    import matplotlib

    parts = []
    # text stays text when matplotlib draws (no Graphviz): a third smaller than glyph outlines
    with tempfile.TemporaryDirectory() as tmp, matplotlib.rc_context({"svg.fonttype": "none"}):
        for k, (graph, caption) in enumerate(figures):
            target = Path(tmp) / f"diagram{k}.svg"
            renderer = diagram.render(graph, target, "svg")
            parts.append(html.embed_file(target, caption=f"{caption} Drawn by {renderer}."))
    return "".join(parts)
