"""``OUT/index.html`` of ``nwn hypothesis``: what changes at the top, then the circuit diff, then per figure.

Per figure: the base and hypothesis plots side by side, the effects plot (differences with
their bootstrap intervals), the claims with both sides and the intervals of their numbers,
and every measured number. Built with :mod:`nwn.report.html` only: every value read from a
file is passed as text and escaped there.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from nwn.figures.catalog import Catalog
from nwn.figures.gallery import readable
from nwn.report import html
from nwn.report.circuit import overlay_description

__all__ = ["hypothesis_page", "write_page"]

#: Digits of the numbers in the tables.
DIGITS = 3


def _holds_text(side: Mapping[str, Any]) -> str:
    holds = side.get("holds")
    word = "holds" if holds else "fails" if holds is not None else "not measured"
    n = side.get("n") or 0
    return f"{word} ({side.get('held_in')} of {n} builds)" if n > 1 else word


def _interval(d: Mapping[str, Any]) -> str:
    value, ci = d.get("value"), d.get("ci")
    if value is None:
        return "—"
    text = f"{value:+.{DIGITS}g}"
    return text + (f" [{ci[0]:+.{DIGITS}g}, {ci[1]:+.{DIGITS}g}]" if ci else " (no interval: one build per side)")


def _differences(claim: Mapping[str, Any]) -> str:
    parts = [f"{path}: {_interval(d)}" for path, d in (claim.get("difference") or {}).items()]
    return "; ".join(parts) or "—"


def _claim_rows(claims: Sequence[Mapping[str, Any]], with_figure: bool) -> list[dict[str, Any]]:
    rows = []
    for c in claims:
        row = {"figure": c["figure"]} if with_figure else {}
        row.update({"claim": c["claim"], "holds": c["hypothesis"]["holds"],
                    "base": _holds_text(c["base"]), "hypothesis": _holds_text(c["hypothesis"]),
                    "base measured": readable(c["base"]["measured"]),
                    "hypothesis measured": readable(c["hypothesis"]["measured"]),
                    "hypothesis − base [95 % interval]": _differences(c)})
        rows.append(row)
    return rows


def _changed_section(data: Mapping[str, Any]) -> html.Section:
    changed = [c for c in data["claims"] if c["changed"]]
    if not changed:
        return html.section("Claims that change", html.paragraph(
            f"No claim changes: each of the {len(data['claims'])} claims holds (or fails) on both sides alike."),
            anchor="changed")
    columns = ("figure", "claim", "base", "hypothesis", "base measured", "hypothesis measured")
    return html.section("Claims that change", html.claims_table(
        _claim_rows(changed, True), columns=columns, digits=DIGITS,
        caption="Claims that hold on one side and not on the other (on the figures' own runs); the mark is the "
                "hypothesis side's"), anchor="changed")


def _change_rows(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The circuit changes grouped by category, action and name (the instances they touch listed)."""
    groups: dict[tuple[str, str, str], list[str]] = {}
    for category, actions in data["diff"]["changes"].items():
        for action, items in actions.items():
            for item in items:
                instance = item.get("instance", "")
                name = item["name"].replace(f"{instance}.", "") if instance else item["name"]
                groups.setdefault((category, action, name), []).append(instance)
    return [{"category": c, "action": a, "name": n, "instances": ", ".join(i for i in inst if i) or "global"}
            for (c, a, n), inst in groups.items()]


def _circuit_section(data: Mapping[str, Any]) -> html.Section:
    overlays = [{"overlay": Path(p).name, "description": overlay_description(Path(p))} for p in data["overlays"]]
    rows = _change_rows(data)
    return html.section(
        "What the hypothesis changes in the circuit",
        html.table(overlays, caption="The hypothesis, in the order applied (on top of each figure run's experiment)"),
        html.paragraph(f"Against the base circuit (nwn diff): {data['diff']['summary']}."),
        html.paragraph("Every unit with its inputs and outputs, where each is declared, and what the hypothesis "
                       "changes marked: ", html.link(data["explorer"], "open the circuit explorer"), ".")
        if data.get("explorer") else "",
        html.table(rows, caption="Each change, with the instances it touches") if rows else "",
        anchor="circuit")


def _plots(fig_id: str, published: Mapping[str, Any], folders: Mapping[str, Path]) -> html.Markup:
    """Each side's plot of the figure, from that side's own ``figures.json`` entry."""
    items = []
    for side, label in (("base", "base circuit"), ("hypothesis", "under the hypothesis")):
        fig = (published[side].get("figures") or {}).get(fig_id) or {}
        png = next((f for f in fig.get("files") or [] if isinstance(f, str) and f.endswith(".png")), None)
        items.append(html.embed_file(folders[side], png, caption=label, alt=f"{fig_id}, {label}") if png
                     else html.note(f"{label}: no plot (the figure's runs are missing)"))
    return html.grid(items, columns=2)


def _metric_rows(metrics: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    return [{"number": m["metric"], "base mean": m["base"]["mean"], "base n": m["base"]["n"],
             "hypothesis mean": m["hypothesis"]["mean"], "hypothesis n": m["hypothesis"]["n"],
             "hypothesis − base": m.get("value"), "95 % interval": readable(m.get("ci")) if m.get("ci") else "—"}
            for m in metrics]


def _figure_section(fig_id: str, data: Mapping[str, Any], published: Mapping[str, Any], out: Path,
                    folders: Mapping[str, Path], catalog: Catalog) -> html.Section:
    entry = catalog.figures[fig_id]
    claims = [c for c in data["claims"] if c["figure"] == fig_id]
    metrics = [m for m in data["metrics"] if m["figure"] == fig_id]
    seeds = data["seeds"].get(fig_id) or []
    effects = next((f for f in data["files"].get(fig_id, []) if f.endswith(".svg")), None)
    builds = (f"Each side: the figure's own runs and {len(seeds)} random start postures per walking run "
              f"(seeds {', '.join(map(str, seeds))})" if seeds else
              "Each side: the figure's own runs only (no random starts: the runs are deterministic or --seeds is 0)")
    return html.section(
        entry.title, _plots(fig_id, published, folders),
        html.note(builds + "; intervals are seeded 95 % bootstrap intervals of the difference of the means."),
        html.embed_file(out, effects, caption="Differences, hypothesis − base, with their intervals (largest "
                        "first): phases in cycles, the other numbers relative to the base value")
        if effects and (out / effects).is_file() else "",
        html.claims_table(_claim_rows(claims, False), columns=("claim", "base", "hypothesis", "base measured",
                          "hypothesis measured", "hypothesis − base [95 % interval]"), digits=DIGITS,
                          caption="Every claim of the figure; the mark is the hypothesis side's"),
        html.table(_metric_rows(metrics), digits=DIGITS, caption="Every number the figure measures") if metrics
        else "",
        anchor=fig_id)


def hypothesis_page(data: Mapping[str, Any], folders: Mapping[str, Path], out: Path, catalog: Catalog) -> str:
    """The page for a hypothesis.json document written in ``out``.

    Parameters
    ----------
    data : mapping
        The content of ``hypothesis.json`` (:func:`nwn.hypothesis.core.run_hypothesis`).
    folders : mapping of str to pathlib.Path
        ``"base"`` and ``"hypothesis"`` → the side's ``nwn figures`` folder (its ``figures.json``
        is read, its plots embedded).
    out : pathlib.Path
        The folder the page is written in (the effects plots named in ``data["files"]`` are there).
    catalog : Catalog
        The figure catalogue (the figures' titles).

    Returns
    -------
    Markup
        The whole HTML document.

    Raises
    ------
    OSError, analysis.bounded.JsonFileError
        A side's ``figures.json`` is missing, not JSON or beyond the run-directory limits.
    """
    from analysis.bounded import read_json

    published = {side: read_json(folders[side] / "figures.json") for side in ("base", "hypothesis")}
    summary = data["summary"]
    names = ", ".join(Path(p).name for p in data["overlays"])
    header = html.key_values({
        "hypothesis": names, "circuit": data["circuit"], "figures": ", ".join(data["figures"]),
        "claims holding": f"base {summary['base_held']} of {summary['claims']}, hypothesis "
                          f"{summary['hypothesis_held']} of {summary['claims']}",
        "claims that change": summary["changed"], "command": data["command"], "generated": data["generated"],
        "wall time (s)": data["wall_s"]["total"],
        "folders": f"base: {data['folders']['base']}, hypothesis: {data['folders']['hypothesis']}",
    })
    quick = html.note("Quick runs (smoke test): the claims are not the paper comparison.") if data["quick"] else ""
    body = [header, quick, html.note(
        "Each run keeps the settings of its figure (body, posture, velocity, duration, analysis window): the "
        "hypothesis changes the circuit only; its own run: block is not used."),
        _changed_section(data), _circuit_section(data)]
    body += [_figure_section(fig_id, data, published, out, folders, catalog) for fig_id in data["figures"]]
    return html.page(f"Hypothesis: {names}", body, subtitle="what it changes across the figures' claims "
                     "(nwn hypothesis)", toc=True)


def write_page(path: Path, data: Mapping[str, Any], folders: Mapping[str, Path], catalog: Catalog) -> Path:
    """Write the page; return its path.

    Parameters
    ----------
    path : pathlib.Path
        ``OUT/index.html``; its folder is the ``out`` of :func:`hypothesis_page`.
    data, folders, catalog
        As :func:`hypothesis_page`.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    analysis.outputs.OutputError
        ``path`` is a folder or a file that is not an nwn page (:func:`nwn.report.html.write_page`).
    OSError, json.JSONDecodeError
        As :func:`hypothesis_page`.
    """
    return html.write_page(path, hypothesis_page(data, folders, path.parent, catalog))
