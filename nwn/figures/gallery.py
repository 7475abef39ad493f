"""``index.html``: the figures, their captions and claims tables on one self-contained page."""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

__all__ = ["GALLERY_NAME", "gallery_html", "write_gallery"]

GALLERY_NAME = "index.html"

_STYLE = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
figure { margin: 0 0 0.5em 0; } img { max-width: 100%; border: 1px solid #ddd; }
table { border-collapse: collapse; font-size: 0.85em; margin-bottom: 2.5em; width: 100%; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
td.yes { background: #e3f4e3; } td.no { background: #f8e0e0; }
code { font-size: 0.9em; } .quick { color: #a60; font-weight: bold; }
"""


def _value(value: Any) -> str:
    if isinstance(value, str):
        return html.escape(value)
    return f"<code>{html.escape(json.dumps(value))}</code>"


def _claims_table(claims: list[dict[str, Any]]) -> str:
    rows = ["<tr><th>claim</th><th>paper</th><th>measured</th><th>tolerance</th><th>holds</th></tr>"]
    for c in claims:
        holds = "yes" if c["holds"] else "no"
        note = f"<br><small>{html.escape(c['note'])}</small>" if c.get("note") else ""
        rows.append(f"<tr><td>{html.escape(c['claim'])}{note}</td><td>{_value(c['paper'])}</td>"
                    f"<td>{_value(c['measured'])}</td><td>{_value(c['tolerance'])}</td>"
                    f"<td class=\"{holds}\">{holds}{' (quick)' if c.get('quick') else ''}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


def gallery_html(data: dict[str, Any]) -> str:
    """The page for a figures.json document."""
    parts = [f"<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>nwn figures</title>"
             f"<style>{_STYLE}</style></head><body><h1>neuroWalknet: the paper's figures</h1>"]
    claims = [c for fig in data["figures"].values() for c in fig["claims"]]
    held = sum(c["holds"] for c in claims)
    quick = ""
    if data.get("quick"):
        quick = "<span class=\"quick\">quick runs (smoke test): not the paper comparison.</span> "
    parts.append(f"<p>{quick}Generated {html.escape(data['generated'])} by <code>{html.escape(data['command'])}"
                 f"</code>; {held} of {len(claims)} claims hold.</p><ul>")
    parts += [f"<li><a href=\"#{fid}\">{html.escape(fig['title'])}</a></li>" for fid, fig in data["figures"].items()]
    parts.append("</ul>")
    for fid, fig in data["figures"].items():
        parts.append(f"<h2 id=\"{fid}\">{html.escape(fig['title'])}</h2>")
        png = next((f for f in fig["files"] if f.endswith(".png")), None)
        if png:
            parts.append(f"<figure><a href=\"{html.escape(png)}\"><img src=\"{html.escape(png)}\" "
                         f"alt=\"{html.escape(fid)}\"></a></figure>")
        parts.append(f"<p>{html.escape(fig['caption'])}</p>")
        if fig.get("notes"):
            parts.append(f"<p><small>{html.escape(fig['notes'])}</small></p>")
        parts.append(_claims_table(fig["claims"]))
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_gallery(out: Path, data: dict[str, Any]) -> Path:
    """Write ``DIR/index.html``; return its path."""
    path = out / GALLERY_NAME
    path.write_text(gallery_html(data), encoding="utf-8")
    return path
