"""``DIR/index.html`` of ``nwn search``: the best setting and its overlay, the history, the best trials.

Built with :mod:`nwn.report.html` only: every value read from a file is passed as text and
escaped there.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from nwn.report import html

__all__ = ["search_page"]

DIGITS = 4
#: Trials listed in the table of the best ones.
SHOWN_TRIALS = 20


def _best_section(data: Mapping[str, Any]) -> html.Section:
    best = data.get("best")
    if best is None:
        return html.section("Best setting", html.paragraph("No trial has completed yet."), anchor="best")
    params = [{"parameter": p["name"], "value": best["params"].get(p["name"]), "low": p["low"], "high": p["high"]}
              for p in data["parameters"]]
    terms = [{"term": t["term"], "weight": t["weight"], "cost": t["cost"]} for t in best.get("terms") or []]
    outputs = [{"metric": k, "value": v} for k, v in (best.get("outputs") or {}).items()]
    claims = [{"run": run, "claim": c["claim"], "holds": c["holds"]} for run, cs in (best.get("claims") or {}).items()
              for c in cs]
    return html.section(
        "Best setting",
        html.paragraph(f"Trial {best['number']}: objective {best['value']:.{DIGITS}g} (0 would meet every term)."),
        html.table(params, digits=DIGITS, caption="The parameters of the best trial, and their ranges"),
        html.table(terms, digits=DIGITS, caption="The objective's terms for the best trial (cost × weight summed)"),
        html.table(outputs, digits=DIGITS, caption="The metrics of the best trial") if outputs else "",
        html.claims_table([{**c, "claim": f"{c['run']}: {c['claim']}"} for c in claims], columns=("claim",),
                          caption="The figure claims of the best trial") if claims else "",
        html.paragraph(f"Overlay: {data['files'].get('overlay', '—')}; apply it with: {data.get('apply', '—')}"),
        anchor="best")


def _trial_rows(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    done = [t for t in data["trials"] if t["state"] == "COMPLETE"]
    done.sort(key=lambda t: (t["value"], t["number"]))
    names = [p["name"] for p in data["parameters"]]
    return [{"trial": t["number"], "objective": t["value"], **{n: t["params"].get(n) for n in names}}
            for t in done[:SHOWN_TRIALS]]


def search_page(data: Mapping[str, Any], out: Path) -> str:
    """The page for a search.json document written in ``out``.

    Parameters
    ----------
    data : mapping
        The content of ``search.json`` (:func:`nwn.search.core.run_search`).
    out : pathlib.Path
        The folder the page is written in; the PNG plot named in ``data["files"]["plots"]`` is
        embedded from there when it exists.

    Returns
    -------
    Markup
        The whole HTML document.
    """
    header = html.key_values({
        "study": data["study"], "file": data["file"], "circuit": data["circuit"],
        "objective (minimised)": " + ".join(f"{t['weight']:g} × [{t['term']}]" for t in data["objective"]),
        "trials": f"{data['complete']} complete, {data['failed']} failed, {data['unfinished']} running, budget "
                  f"{data['budget']}", "sampler": data["sampler"], "generated": data["generated"],
        "wall time of this call (s)": data["wall_s"]["total"],
    })
    body = [header, html.paragraph(data["description"]), _best_section(data)]
    png = next((f for f in data["files"]["plots"] if f.endswith(".png")), None)
    if png and (out / png).is_file():
        body.append(html.section("History", html.embed_file(
            out, png, caption="Objective per trial with the best so far (red: the best trial), and the objective "
            "against each parameter"), anchor="history"))
    rows = _trial_rows(data)
    best = html.table(rows, digits=DIGITS, caption=f"The {len(rows)} best complete trials") if rows else \
        html.note("No complete trial.")
    body.append(html.section("Best trials", best, anchor="trials"))
    body.append(html.note(f"Study database: {data['files']['database']} (rerunning the command resumes it); "
                          f"trial runs: {data['files']['trials']}/"))
    return html.page(f"Search: {data['study']}", body, subtitle="a setting inside the ranges that meets the "
                     "objective (nwn search)", toc=True)

