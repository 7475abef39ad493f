"""The explorer's HTML document: a fixed skeleton, the data as JSON, nwn's own script and style.

Safe by construction, through the project's page builder (:mod:`nwn.report.html`): nothing of
the circuit, the overlays, the run or a file name is written as markup. The data goes into a
JSON block (``<``, ``>`` and ``&`` escaped, so no text can close the element), the script
builds the page with ``textContent`` and ``setAttribute`` only, and the page's
Content-Security-Policy allows nothing but its own inline scripts and style, by hash: no other
script runs and nothing is fetched.
"""

from __future__ import annotations

from importlib import resources

from nwn.report import html

__all__ = ["DATA_ID", "explorer_html", "skeleton"]

#: The id of the page's JSON block (``explorer.js`` reads it).
DATA_ID = "nwn-explorer-data"


def _asset(name: str) -> str:
    return resources.files("nwn.explore").joinpath(name).read_text(encoding="utf-8")


def skeleton() -> html.Markup:
    """The fixed elements the script fills: the toolbar, the canvas and the side panels.

    The test contract's ids are here: ``#search`` (the search field) and ``#details`` (the
    unit panel).

    Returns
    -------
    markupsafe.Markup

    Examples
    --------
    >>> 'id="search"' in skeleton() and 'id="details"' in skeleton()
    True
    """
    e = html.element
    toolbar = e("div",
                e("input", id="search", type="search", placeholder="search: unit name, label or the paper's number",
                  autocomplete="off", aria_label="search units"),
                e("label", e("input", id="changed-only", type="checkbox"), " only what the overlays change",
                  class_="toggle"),
                e("button", "expand all", id="expand-all", type="button"),
                e("button", "collapse all", id="collapse-all", type="button"),
                e("button", "fit", id="fit", type="button"),
                e("span", id="status", class_="note"), class_="toolbar")
    side = e("aside",
             e("section", e("h2", "Found"), e("p", id="hit-count", class_="note"), e("ol", id="hits"),
               id="search-box", hidden=True),
             e("section", e("p", "Click a group to open it, a unit to see its connections.", class_="note"),
               id="details"),
             e("section", e("h2", "What the overlays change"), e("p", id="changes-summary", class_="note"),
               e("ol", id="changes"), id="changes-box", hidden=True),
             id="side")
    canvas = e("div", e("svg", id="canvas", role="img", aria_label="circuit"), id="canvas-box")
    return html.join([toolbar, e("div", canvas, side, class_="explorer")], "\n")


def explorer_html(document: dict, title: str, subtitle: str) -> html.Markup:
    """The whole page for a document of :func:`nwn.explore.document.explorer_document`.

    Parameters
    ----------
    document : dict
        The page's data.
    title, subtitle : str
        Text of the header (escaped).

    Returns
    -------
    markupsafe.Markup
        The HTML document.
    """
    colours = "".join(f"--{mark}: {colour}; " for mark, colour in document.get("colours", {}).items())
    style = _asset("explorer.css") + f":root {{ {colours}}}\n"
    return html.page(title, skeleton(), subtitle, scripts=[html.Script(_asset("explorer.js"))],
                     data={DATA_ID: document}, extra_css=style, body_class="explorer-page", style_attributes=False)
