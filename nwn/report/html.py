"""Self-contained HTML pages: one template with inline CSS, and the pieces to fill it.

Every page this project writes (``nwn report``, the ``nwn figures`` gallery) is one file that
opens anywhere: styles are inline, figures are inline SVG or PNG data URIs, nothing is fetched
from the network. The one inline script only marks the page as rendered
(``<html data-nwn-rendered="1">``), so a headless-browser test can tell that scripts ran
without error; the page reads fine with scripts disabled.

The API is a handful of functions that each return an HTML fragment (a ``str``); a page is
the concatenation of fragments passed to :func:`page`::

    from nwn.report import html
    body = html.section("Gait", html.figure(fig, caption="Footfall"), html.table(rows))
    html.write_page("report.html", html.page("Run walk-30mV", body))

Text arguments are escaped; arguments named ``*_html`` or fragments returned by this module
are inserted as they are.
"""

from __future__ import annotations

import base64
import io
import itertools
import math
import mimetypes
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "STYLE",
    "claims_table",
    "escape",
    "embed_file",
    "figure",
    "figure_png",
    "figure_svg",
    "format_value",
    "grid",
    "heading",
    "key_values",
    "link",
    "note",
    "page",
    "paragraph",
    "section",
    "slug",
    "table",
    "video",
    "write_page",
]

#: The page's whole style sheet (light, print-friendly, no web fonts).
STYLE = """
:root { --fg: #1d1d1f; --muted: #5f6368; --line: #d9dce1; --bg-alt: #f6f7f9; --accent: #2f5d8a;
        --ok: #1e7d32; --ok-bg: #e6f4ea; --bad: #b3261e; --bad-bg: #fce8e6; }
* { box-sizing: border-box; }
body { margin: 0 auto; max-width: 1180px; padding: 1.2rem 1.6rem 3rem; color: var(--fg);
       font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; }
header.page { border-bottom: 2px solid var(--accent); margin-bottom: 1rem; padding-bottom: .4rem; }
header.page h1 { margin: 0 0 .2rem; font-size: 1.6rem; }
header.page .subtitle { color: var(--muted); }
h2 { font-size: 1.25rem; margin: 1.8rem 0 .6rem; border-bottom: 1px solid var(--line); padding-bottom: .2rem; }
h3 { font-size: 1.05rem; margin: 1.2rem 0 .4rem; }
p { margin: .4rem 0 .8rem; }
.note { color: var(--muted); font-size: .9rem; }
code, .mono { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; font-size: .88em; }
a { color: var(--accent); }
figure { margin: .6rem 0 1.2rem; }
figure svg, figure img, figure video { max-width: 100%; height: auto; display: block; }
figcaption { color: var(--muted); font-size: .88rem; margin-top: .3rem; }
div.table { margin: .4rem 0 1rem; overflow-x: auto; }
div.table .caption { color: var(--muted); font-size: .9rem; padding-bottom: .3rem; }
table { border-collapse: collapse; font-size: .9rem; }
th, td { border: 1px solid var(--line); padding: .25rem .55rem; text-align: left; vertical-align: top; }
th { background: var(--bg-alt); font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tbody tr:nth-child(even) td { background: #fbfbfc; }
dl.kv { display: grid; grid-template-columns: max-content 1fr; gap: .15rem 1rem; margin: .4rem 0 1rem; }
dl.kv dt { color: var(--muted); }
dl.kv dd { margin: 0; }
table.claims td.holds { font-weight: 600; text-align: center; white-space: nowrap; }
table.claims tr.true td.holds { color: var(--ok); background: var(--ok-bg); }
table.claims tr.false td.holds { color: var(--bad); background: var(--bad-bg); }
table.claims tr.unknown td.holds { color: var(--muted); }
nav.contents ol { columns: 3; margin: .2rem 0 1rem; padding-left: 1.4rem; font-size: .92rem; }
.grid { display: grid; gap: .8rem; grid-template-columns: repeat(var(--cols, 3), minmax(0, 1fr)); }
.grid figure { margin: 0; }
@media print { body { max-width: none; } h2 { break-after: avoid; } figure { break-inside: avoid; } }
"""

#: Marks the page as rendered; a browser test reads the attribute to know scripts ran cleanly.
_MARKER_SCRIPT = "document.documentElement.setAttribute('data-nwn-rendered', '1');"

_svg_counter = itertools.count()


# ---------------------------------------------------------------- text


def escape(text: Any) -> str:
    """HTML-escape ``str(text)``, quotes included.

    Parameters
    ----------
    text : object

    Returns
    -------
    str

    Examples
    --------
    >>> escape('<b title="x">R&D</b>')
    '&lt;b title=&quot;x&quot;&gt;R&amp;D&lt;/b&gt;'
    """
    return (str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;").replace("'", "&#39;"))


def format_value(value: Any, digits: int = 4) -> str:
    """Plain text of a table cell.

    Parameters
    ----------
    value : object
    digits : int, optional
        Significant digits of numbers.

    Returns
    -------
    str
        Numbers to ``digits`` significant digits, None as "—", booleans as yes/no, lists joined
        by commas.

    Examples
    --------
    >>> format_value(3.14159265, 3), format_value(None), format_value(True), format_value([1, 2])
    ('3.14', '—', 'yes', '1, 2')
    """
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "—" if math.isnan(value) else f"{value:.{digits}g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(format_value(v, digits) for v in value)
    return str(value)


def heading(text: str, level: int = 2, anchor: str | None = None) -> str:
    """``<hN>`` with an optional ``id`` for links from a table of contents.

    Parameters
    ----------
    text : str
    level : int, optional
    anchor : str, optional

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    level = min(6, max(1, int(level)))
    ident = f' id="{escape(anchor)}"' if anchor else ""
    return f"<h{level}{ident}>{escape(text)}</h{level}>\n"


def paragraph(text: str) -> str:
    """A paragraph of escaped text.

    Parameters
    ----------
    text : str

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    return f"<p>{escape(text)}</p>\n"


def note(text: str) -> str:
    """A small grey paragraph: provenance, caveats, "not recorded in this run".

    Parameters
    ----------
    text : str

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    return f'<p class="note">{escape(text)}</p>\n'


def link(href: str, text: str | None = None) -> str:
    """A link (relative paths keep a page and its run directory movable together).

    Parameters
    ----------
    href : str
    text : str, optional
        Default: ``href``.

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    return f'<a href="{escape(href)}">{escape(text or href)}</a>'


def slug(text: str) -> str:
    """An anchor name for a heading: lower case, runs of other characters as one hyphen.

    Parameters
    ----------
    text : str

    Returns
    -------
    str

    Examples
    --------
    >>> slug("Gait & phases (last 30 s)")
    'gait-phases-last-30-s'
    """
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"


def section(title: str, *parts: str, anchor: str | None = None, level: int = 2) -> str:
    """A ``<section>`` with a heading followed by the given fragments (empty ones dropped).

    Parameters
    ----------
    title : str
    *parts : str
        HTML fragments of this module.
    anchor : str, optional
        Default: :func:`slug` of the title.
    level : int, optional

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    inner = "".join(p for p in parts if p)
    return f"<section>\n{heading(title, level, anchor or slug(title))}{inner}</section>\n"


def grid(items: Iterable[str], columns: int = 3) -> str:
    """Fragments side by side in ``columns`` columns (small multiples).

    Parameters
    ----------
    items : iterable of str
    columns : int, optional

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    cells = "".join(f"<div>{item}</div>\n" for item in items)
    return f'<div class="grid" style="--cols: {int(columns)}">\n{cells}</div>\n'


# ---------------------------------------------------------------- figures


def _caption(caption: str | None, caption_html: str | None = None) -> str:
    """A ``<figcaption>`` of escaped text, or of a fragment of this module (e.g. a link)."""
    if caption_html:
        return f"<figcaption>{caption_html}</figcaption>"
    return f"<figcaption>{escape(caption)}</figcaption>" if caption else ""


def _svg_text(fig: Any) -> str:
    """A matplotlib figure as an ``<svg>`` element without the XML prolog. Text stays text
    (smaller than glyph paths), and a unique hash salt keeps ids of several inline SVGs apart."""
    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": f"nwn{next(_svg_counter)}"}):
        fig.savefig(buf, format="svg", bbox_inches="tight")
    return _strip_prolog(buf.getvalue())


def _strip_prolog(svg: str) -> str:
    """The ``<svg>`` element alone, without the ids nothing refers to: matplotlib and Graphviz
    number their groups (``axes_1``, ``node1``) per file, so two inline SVGs would share ids."""
    start = svg.find("<svg")
    if start < 0:
        raise ValueError("not an SVG document")
    svg = svg[start:]
    used = set(re.findall(r"#([\w.:-]+)", svg))
    return re.sub(r'\sid="([^"]*)"', lambda m: m.group(0) if m.group(1) in used else "", svg)


def figure_svg(fig: Any, caption: str | None = None, alt: str | None = None,
               caption_html: str | None = None) -> str:
    """A matplotlib figure as inline SVG in a ``<figure>``.

    Best for plots of few elements (bars, tables, diagrams): sharp and searchable.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    caption : str, optional
        Text below the figure (escaped).
    alt : str, optional
        Accessible label.
    caption_html : str, optional
        A caption that is already HTML (made by this module).

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    svg = _svg_text(fig)
    if alt:
        svg = svg.replace("<svg", f'<svg role="img" aria-label="{escape(alt)}"', 1)
    return f"<figure>{svg}{_caption(caption, caption_html)}</figure>\n"


def figure_png(fig: Any, caption: str | None = None, alt: str | None = None, dpi: int = 110) -> str:
    """A matplotlib figure as a PNG data URI in a ``<figure>``.

    Best for dense plots (long time series, many points) where SVG paths would be large.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    caption : str, optional
        Text below the figure (escaped).
    alt : str, optional
        Accessible label.
    dpi : int, optional

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return _img(buf.getvalue(), "image/png", caption, alt)


def figure(fig: Any, caption: str | None = None, alt: str | None = None, fmt: str = "svg",
           dpi: int = 110) -> str:
    """:func:`figure_svg` or :func:`figure_png` by ``fmt``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    caption : str, optional
        Text below the figure (escaped).
    alt : str, optional
        Accessible label.
    fmt : str, optional
        ``"svg"`` or ``"png"``.
    dpi : int, optional

    Returns
    -------
    str

    Raises
    ------
    ValueError
        Another format.
    """
    if fmt == "svg":
        return figure_svg(fig, caption, alt)
    if fmt == "png":
        return figure_png(fig, caption, alt, dpi)
    raise ValueError(f"figure format must be svg or png, got '{fmt}'")


def _img(data: bytes, mime: str, caption: str | None, alt: str | None) -> str:
    uri = f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"
    return f'<figure><img src="{uri}" alt="{escape(alt or caption or "")}">{_caption(caption)}</figure>\n'


def embed_file(path: str | Path, caption: str | None = None, alt: str | None = None) -> str:
    """An image file in a ``<figure>``: SVG inline (its XML prolog removed), other images as a data URI.

    Parameters
    ----------
    path : str or pathlib.Path
    caption : str, optional
        Text below the figure (escaped).
    alt : str, optional
        Accessible label.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        Not an image file.
    """
    path = Path(path)
    if path.suffix.lower() == ".svg":
        svg = _strip_prolog(path.read_text(encoding="utf-8"))
        return f"<figure>{svg}{_caption(caption)}</figure>\n"
    mime = mimetypes.guess_type(path.name)[0]
    if mime is None or not mime.startswith("image/"):
        raise ValueError(f"{path}: not an image file")
    return _img(path.read_bytes(), mime, caption, alt)


def video(href: str, caption: str | None = None, embed: Path | None = None) -> str:
    """A video player for ``href`` (a path relative to the page), with a plain link below.

    Parameters
    ----------
    href : str
    caption : str, optional
    embed : pathlib.Path, optional
        The file itself: inlined as a data URI, which makes the page self-contained but as large
        as the video.

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    src = href
    if embed is not None:
        mime = mimetypes.guess_type(embed.name)[0] or "video/mp4"
        src = f"data:{mime};base64,{base64.b64encode(Path(embed).read_bytes()).decode('ascii')}"
    text = _caption(caption) or "<figcaption></figcaption>"
    text = text.replace("</figcaption>", f" ({link(href, 'open the video file')})</figcaption>")
    return f'<figure><video controls preload="metadata" src="{escape(src)}"></video>{text}</figure>\n'


# ---------------------------------------------------------------- tables


def _cell(value: Any, digits: int) -> str:
    cls = ' class="num"' if isinstance(value, (int, float)) and not isinstance(value, bool) else ""
    return f"<td{cls}>{escape(format_value(value, digits))}</td>"


def _captioned(caption: str | None, table_html: str) -> str:
    """A table with its caption above it, as wide as the text (a ``<caption>`` would wrap to
    the width of a narrow table)."""
    cap = f'<div class="caption">{escape(caption)}</div>' if caption else ""
    return f'<div class="table">{cap}{table_html}</div>\n'


def table(records: Sequence[Mapping[str, Any]], columns: Sequence[str] | None = None,
          headers: Mapping[str, str] | None = None, caption: str | None = None, digits: int = 4,
          css_class: str = "") -> str:
    """A table with one row per record (a mapping column → value).

    Parameters
    ----------
    records
        The rows; a missing key is an empty-looking "—" cell.
    columns
        Column keys in order (default: the keys of the records in first-seen order).
    headers
        Display names for column keys (default: the keys themselves).
    caption
        Text above the table.
    digits
        Significant digits of floating-point cells.
    """
    if columns is None:
        columns = list(dict.fromkeys(k for r in records for k in r))
    headers = headers or {}
    head = "".join(f"<th>{escape(headers.get(c, c))}</th>" for c in columns)
    rows = "".join("<tr>" + "".join(_cell(r.get(c), digits) for c in columns) + "</tr>\n" for r in records)
    cls = f' class="{escape(css_class)}"' if css_class else ""
    return _captioned(caption, f"<table{cls}><thead><tr>{head}</tr></thead>\n<tbody>\n{rows}</tbody></table>")


def key_values(pairs: Mapping[str, Any] | Iterable[tuple[str, Any]], digits: int = 6) -> str:
    """A two-column definition list (label, value): the header block of a report.

    Values that are fragments of this module (strings starting with ``<``) are inserted as HTML;
    anything else is formatted with :func:`format_value` and escaped.

    Parameters
    ----------
    pairs : mapping or iterable of (str, object)
    digits : int, optional

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    items = pairs.items() if isinstance(pairs, Mapping) else pairs
    rows = []
    for label, value in items:
        text = value if isinstance(value, str) and value.startswith("<") else escape(format_value(value, digits))
        rows.append(f"<dt>{escape(label)}</dt><dd>{text}</dd>")
    return '<dl class="kv">' + "".join(rows) + "</dl>\n"


def claims_table(claims: Sequence[Mapping[str, Any]], columns: Sequence[str] = ("claim", "measured", "expected"),
                 caption: str | None = None, digits: int = 4) -> str:
    """A table of claims, each row coloured by whether it holds.

    Every record has ``holds`` (True, False or None for "not checked") and any of ``columns``; the
    "holds" column comes first and reads "✓ holds", "✗ fails" or "—".

    Parameters
    ----------
    claims : sequence of mapping
    columns : sequence of str, optional
    caption : str, optional
    digits : int, optional

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    head = "<th>holds</th>" + "".join(f"<th>{escape(c)}</th>" for c in columns)
    rows = []
    for c in claims:
        holds = c.get("holds")
        cls, mark = {True: ("true", "✓ holds"), False: ("false", "✗ fails")}.get(holds, ("unknown", "—"))
        cells = "".join(_cell(c.get(col), digits) for col in columns)
        rows.append(f'<tr class="{cls}"><td class="holds">{mark}</td>{cells}</tr>\n')
    return _captioned(caption, f'<table class="claims"><thead><tr>{head}</tr></thead>\n<tbody>\n{"".join(rows)}'
                               "</tbody></table>")


# ---------------------------------------------------------------- the page


def page(title: str, body_html: str, subtitle: str | None = None, extra_css: str = "",
         toc: bool = False) -> str:
    """The whole document: ``<head>`` with the inline style sheet and content security policy, a header, then the body.

    Parameters
    ----------
    title : str
    body_html : str
        Fragments of this module.
    subtitle : str, optional
    extra_css : str, optional
    toc : bool, optional
        Links to the ``<h2>`` sections first.

    Returns
    -------
    str
    """
    sub = f'<div class="subtitle">{escape(subtitle)}</div>' if subtitle else ""
    if toc:
        found = re.findall(r'<h2 id="([^"]+)">(.*?)</h2>', body_html)
        entries = "".join(f'<li><a href="#{anchor}">{text}</a></li>' for anchor, text in found)
        body_html = f'<nav class="contents"><ol>{entries}</ol></nav>\n{body_html}' if found else body_html
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<title>{escape(title)}</title>\n<style>{STYLE}{extra_css}</style>\n</head>\n<body>\n"
            f'<header class="page"><h1>{escape(title)}</h1>{sub}</header>\n<main>\n{body_html}</main>\n'
            f"<script>{_MARKER_SCRIPT}</script>\n</body>\n</html>\n")


def write_page(path: str | Path, document: str) -> Path:
    """Write ``document`` as UTF-8, parent folders created.

    Parameters
    ----------
    path : str or pathlib.Path
    document : str

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(document, encoding="utf-8")
    tmp.replace(path)
    return path
