"""The explorer's HTML document: a fixed skeleton, the data as JSON, nwn's own script and style.

Safe by construction: nothing of the circuit, the overlays, the run or a file name is written
as markup. The data goes into ``<script type="application/json">`` with ``<``, ``>`` and ``&``
escaped (so no text can close the element), the script builds the page with ``textContent``
and ``setAttribute`` only, and a Content-Security-Policy allows nothing but the page's own
inline script and style, by hash: no other script runs and nothing is fetched.

This module is the one place to switch when the project's shared page builder arrives.
"""

from __future__ import annotations

import base64
import hashlib
import json
from importlib import resources
from typing import Any

from nwn.report import html

__all__ = ["GENERATOR", "csp", "explorer_html", "json_for_script"]

#: ``<meta name="generator">`` of an explorer page: how nwn recognises a file it wrote.
GENERATOR = "nwn explore"

_SKELETON = """<div class="toolbar">
<input id="search" type="search" placeholder="search: unit name, label or the paper's number" autocomplete="off"
 aria-label="search units">
<label class="toggle"><input id="changed-only" type="checkbox"> only what the overlays change</label>
<button id="expand-all" type="button">expand all</button>
<button id="collapse-all" type="button">collapse all</button>
<button id="fit" type="button">fit</button>
<span id="status" class="note"></span>
</div>
<div class="explorer">
<div id="canvas-box"><svg id="canvas" role="img" aria-label="circuit"></svg></div>
<aside id="side">
<section id="search-box" hidden><h2>Found</h2><p id="hit-count" class="note"></p><ol id="hits"></ol></section>
<section id="details"><p class="note">Click a group to open it, a unit to see its connections.</p></section>
<section id="changes-box" hidden><h2>What the overlays change</h2><p id="changes-summary" class="note"></p>
<ol id="changes"></ol></section>
</aside>
</div>
<noscript><p class="note">The explorer needs JavaScript.</p></noscript>
"""


def _asset(name: str) -> str:
    return resources.files("nwn.explore").joinpath(name).read_text(encoding="utf-8")


def _sha256(text: str) -> str:
    return "sha256-" + base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode("ascii")


def json_for_script(data: Any) -> str:
    """JSON that cannot end its ``<script>`` element or start markup: ``<``, ``>``, ``&`` (and the
    two JavaScript line separators) as ``\\u`` escapes.

    Parameters
    ----------
    data
        Anything :func:`json.dumps` takes (no NaN).

    Returns
    -------
    str

    Examples
    --------
    >>> json_for_script({"name": "</script><b>&"})
    '{"name":"\\\\u003c/script\\\\u003e\\\\u003cb\\\\u003e\\\\u0026"}'
    """
    text = json.dumps(data, ensure_ascii=False, allow_nan=False, separators=(",", ":"))
    for char, escaped in (("<", "\\u003c"), (">", "\\u003e"), ("&", "\\u0026"), ("\u2028", "\\u2028"),
                          ("\u2029", "\\u2029")):
        text = text.replace(char, escaped)
    return text


def csp(script: str, style: str) -> str:
    """The page's Content-Security-Policy: only these inline script and style texts, no fetches.

    Parameters
    ----------
    script, style : str
        The page's one inline script and one style sheet, as written into the page.

    Returns
    -------
    str
        The policy (``default-src 'none'``, the two hashes, data images only).
    """
    return (f"default-src 'none'; script-src '{_sha256(script)}'; style-src '{_sha256(style)}'; img-src data:; "
            "base-uri 'none'; form-action 'none'")


def explorer_html(document: dict, title: str, subtitle: str) -> str:
    """The whole page for a document of :func:`nwn.explore.document.explorer_document`.

    Parameters
    ----------
    document : dict
        The page's data.
    title, subtitle : str
        Text of the header (escaped).

    Returns
    -------
    str
        The HTML document.
    """
    script = _asset("explorer.js")
    colours = "".join(f"--{mark}: {colour}; " for mark, colour in document.get("colours", {}).items())
    style = html.STYLE + _asset("explorer.css") + f":root {{ {colours}}}\n"
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<meta http-equiv=\"Content-Security-Policy\" content=\"{html.escape(csp(script, style))}\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<meta name=\"generator\" content=\"{GENERATOR}\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{style}</style>\n</head>\n<body class=\"explorer-page\">\n"
            f'<header class="page"><h1>{html.escape(title)}</h1><div class="subtitle">{html.escape(subtitle)}</div>'
            "</header>\n<main>\n" + _SKELETON + "</main>\n"
            f'<script type="application/json" id="nwn-explorer-data">{json_for_script(document)}</script>\n'
            f"<script>{script}</script>\n</body>\n</html>\n")
