"""``DIR/index.html`` of ``nwn sensitivity``: the dominant parameters per output, the plot, every index.

Built with :mod:`nwn.report.html` only: every value read from a file is passed as text and
escaped there.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from nwn.report import html

__all__ = ["sensitivity_page"]

DIGITS = 3


def _dominant_rows(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    valid = "trajectories used" if data["method"]["method"] == "morris" else "points measured"
    rows = []
    for o in data["outputs"]:
        rows.append({"output": o["name"], "dominant parameters": ", ".join(o["dominant"]) or "none",
                     "ranking": ", ".join(o["ranking"]) or "—", valid: o["n_valid"],
                     "mean": o.get("mean"), "sd": o.get("sd"), "note": o.get("note", "")})
    return rows


def _index_rows(data: Mapping[str, Any], output: Mapping[str, Any]) -> list[dict[str, Any]]:
    method = data["method"]["method"]
    rows = []
    for name in output["ranking"]:
        v = output["indices"][name]
        row = {"parameter": name, "dominant": name in output["dominant"]}
        if method == "morris":
            row.update({"μ*": v["mu_star"], "μ* interval ±": v["mu_star_conf"], "μ": v["mu"], "σ": v["sigma"]})
        else:
            row.update({"S1": v["S1"], "S1 interval ±": v["S1_conf"], "ST": v["ST"], "ST interval ±": v["ST_conf"]})
        rows.append(row)
    return rows


def sensitivity_page(data: Mapping[str, Any], out: Path) -> str:
    """The page for a sensitivity.json document written in ``out``.

    Parameters
    ----------
    data : mapping
        The content of ``sensitivity.json`` (:func:`nwn.sensitivity.core.run_sensitivity`).
    out : pathlib.Path
        The folder the page is written in; the PNG plot named in ``data["files"]["plots"]`` is
        embedded from there when it exists.

    Returns
    -------
    Markup
        The whole HTML document.
    """
    method = data["method"]
    level = round(100 * method["level"])
    design = (f"Morris, {method['trajectories']} trajectories on {method['levels']} levels" if method["method"] ==
              "morris" else f"Sobol (Saltelli), N = {method['samples']} base samples")
    header = html.key_values({
        "study": data["study"], "file": data["file"], "circuit": data["circuit"], "design": design,
        "samples": data["samples"], "parameters": ", ".join(p["name"] for p in data["parameters"]),
        "generated": data["generated"], "wall time (s)": data["wall_s"]["total"],
    })
    rule = (f"A parameter dominates an output when its index ({'μ*' if method['method'] == 'morris' else 'ST'}) is "
            f"at least {data['dominance']:g} of the largest and its {level} % interval excludes zero.")
    body = [header, html.paragraph(data["description"])]
    body.append(html.section(
        "Dominant parameters", html.note(rule),
        html.table(_dominant_rows(data), digits=DIGITS, caption="Per output (a metric at one velocity): the "
                   "parameters that dominate it, and all of them by their index"),
        anchor="dominant"))
    png = next((f for f in data["files"]["plots"] if f.endswith(".png")), None)
    if png and (out / png).is_file():
        body.append(html.section("Indices", html.embed_file(out, png, caption=(
            "μ* (x) against σ (y) per parameter, the μ* interval as a bar; red: dominant" if method["method"] ==
            "morris" else "S1 (grey) and ST (black) per parameter with their intervals")), anchor="plot"))
    parts = [html.table(_index_rows(data, o), digits=DIGITS, caption=f"{o['name']} ({level} % intervals)")
             if o["indices"] else html.note(f"{o['name']}: no indices ({o.get('note', '')})") for o in data["outputs"]]
    body.append(html.section("Every index", *parts, anchor="indices"))
    params = [{"parameter": p["name"], "low": p["low"], "high": p["high"], "scale": "log" if p["log"] else "linear"}
              for p in data["parameters"]]
    runs = [{"run": k, **{key: html.format_value(v) for key, v in r.items()}} for k, r in data["runs"].items()]
    body.append(html.section(
        "The study", html.table(params, caption="Parameters and their ranges"),
        html.table(runs, caption="What every sample runs"),
        html.note(f"Runs: {data['files']['runs']}/ (one sweep folder per run); samples and outputs: "
                  f"{data['files']['samples']}"),
        html.note("Errors: " + "; ".join(data["errors"])) if data["errors"] else "",
        anchor="study"))
    return html.page(f"Sensitivity: {data['study']}", body, subtitle="which parameters govern each metric "
                     "(nwn sensitivity)", toc=True)

