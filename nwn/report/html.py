"""The page builder: self-contained HTML pages in which every value is escaped by construction.

Every page nwn writes (``nwn report``, the ``nwn figures`` gallery, and later the explorer and
the hypothesis report) is built here and nowhere else. Each function returns a
:class:`~markupsafe.Markup` fragment; anything else that is combined with a fragment (``str``,
numbers, values read from a manifest, a circuit or a ``figures.json``) is escaped when it is
combined, so text read from a file shows as text and never becomes markup. The only markup that
is marked safe is markup this module writes itself (its templates are string constants) or that
nwn's own renderers made (matplotlib and diagram SVGs, after :func:`_clean_svg`).
``tests/test_hostile_pages.py`` walks the source of every page module and fails on HTML built by
string formatting anywhere else.

A page opens anywhere and fetches nothing: styles are inline, figures are inline SVG or data
URIs, and a Content-Security-Policy allows only the page's own inline script and style sheet (by
their SHA-256), images as ``data:`` URIs and the run's video; every other source is
``'none'``. Links go only to relative paths that stay below the page's folder (``#anchors``
included); anything else (``javascript:``, absolute paths, ``../``) is shown as text.

The API::

    from nwn.report import html
    body = [html.section("Gait", html.figure(fig, caption="Footfall"), html.table(rows))]
    html.write_page("report.html", html.page("Run walk-30mV", body, toc=True))

A page of its own with a script and data: ``html.page(title, body, scripts=[html.Script(JS)],
data={"runs": rows})``; the data is embedded as ``<script type="application/json" id="runs">``
(JSON with ``<``, ``>`` and ``&`` escaped) and read by the script with ``JSON.parse``.
"""

from __future__ import annotations

import base64
import hashlib
import io
import itertools
import json
import math
import mimetypes
import posixpath
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import quote

from markupsafe import Markup, escape

__all__ = [
    "GENERATOR",
    "MAX_EMBED_BYTES",
    "STYLE",
    "Markup",
    "Script",
    "Section",
    "bullets",
    "check_page",
    "claims_table",
    "code",
    "content_security_policy",
    "element",
    "embed_file",
    "escape",
    "figure",
    "figure_png",
    "figure_svg",
    "format_value",
    "grid",
    "heading",
    "inside",
    "is_nwn_page",
    "join",
    "json_block",
    "key_values",
    "link",
    "note",
    "page",
    "paragraph",
    "safe_href",
    "section",
    "slug",
    "table",
    "text_with_code",
    "video",
    "write_page",
]

#: The page's whole style sheet (light, print-friendly, no web fonts). The last rule is the one
#: matplotlib puts into every SVG's own ``<style>``, which :func:`_clean_svg` removes.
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
svg * { stroke-linejoin: round; stroke-linecap: butt; }
"""

#: Marks the page as rendered; a browser test reads the attribute to know scripts ran cleanly.
_MARKER_SCRIPT = "document.documentElement.setAttribute('data-nwn-rendered', '1');"
#: The ``<meta name="generator">`` of every page: how ``write_page`` recognises a page of its own.
GENERATOR = "nwn"
_GENERATOR_TAG = str(Markup('<meta name="generator" content="{}">').format(GENERATOR)).encode()
#: Largest file :func:`embed_file` and :func:`video` inline (bytes): a page stays openable.
MAX_EMBED_BYTES = 256 * 1024 * 1024

_svg_counter = itertools.count()

#: Elements :func:`element` may write (no script, style, iframe, object, embed, form, base, meta).
_ELEMENTS = frozenset("""a abbr aside b blockquote br caption code dd details div dl dt em figcaption figure footer
h1 h2 h3 h4 h5 h6 header hr i kbd label li main nav ol p pre q s samp section small span strong sub summary sup
table tbody td tfoot th thead tr u ul var button input select option output progress meter canvas svg""".split())
_VOID = frozenset({"br", "hr", "input"})
#: Attribute names :func:`element` accepts (``data-*`` and ``aria-*`` too); never ``on*`` or ``style``.
_ATTRIBUTES = frozenset("""id class title lang dir role colspan rowspan scope headers open value min max step type name
checked disabled selected multiple placeholder for hidden tabindex width height href autocomplete""".split())
_ATTRIBUTE_NAME = re.compile(r"^(?:data|aria)-[a-z0-9][a-z0-9-]*$")
_JSON_ID = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


# ---------------------------------------------------------------- text


def _trusted(markup: str) -> Markup:
    """Mark ``markup`` that nwn itself generated (never text read from a file) as safe.

    The one place a non-constant becomes :class:`Markup`; the page-code test checks that."""
    return Markup(markup)


def format_value(value: Any, digits: int = 4) -> str:
    """Plain text of a table cell: numbers to ``digits`` significant digits, None as "—",
    booleans as yes/no, lists joined by commas.

    Parameters
    ----------
    value : object
    digits : int, optional

    Returns
    -------
    str
        Text (escaped where it is inserted).

    Examples
    --------
    >>> format_value(3.14159, 3), format_value(None), format_value([1, True])
    ('3.14', '—', '1, yes')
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


def join(parts: Iterable[Any], separator: str = "") -> Markup:
    """Fragments (and escaped text) one after the other, with the text ``separator`` between them.

    Parameters
    ----------
    parts : iterable
        Fragments of this module, or text (escaped); None is left out.
    separator : str, optional
        Text (escaped).

    Returns
    -------
    Markup

    Examples
    --------
    >>> str(join([link("a.png"), "b < c"], " · "))
    '<a href="a.png">a.png</a> · b &lt; c'
    """
    return escape(separator).join(p for p in parts if p is not None)


def element(tag: str, *children: Any, **attributes: Any) -> Markup:
    """One element of an allowed ``tag`` with escaped attributes and children.

    Attribute names are Python keywords with ``_`` for ``-`` (``class_`` → ``class``,
    ``data_run`` → ``data-run``); ``True`` writes the bare attribute, ``None``/``False`` none.
    ``href`` must pass :func:`safe_href` (else it is left out). Event handlers, ``style`` and
    ``src`` are refused: a page's scripts are :class:`Script` objects, its images data URIs.

    Parameters
    ----------
    tag : str
        One of the elements the builder writes (no ``script``, ``style``, ``iframe``, ``img``...).
    *children
        Fragments, or text (escaped).
    **attributes
        Attribute values (escaped).

    Returns
    -------
    Markup

    Raises
    ------
    ValueError
        A tag or attribute the builder does not write.

    Examples
    --------
    >>> str(element("td", "a < b", class_="num"))
    '<td class="num">a &lt; b</td>'
    """
    if tag not in _ELEMENTS:
        raise ValueError(f"element <{tag}> is not one the page builder writes")
    attrs = []
    for key, value in attributes.items():
        name = key.rstrip("_").replace("_", "-")
        if name not in _ATTRIBUTES and not _ATTRIBUTE_NAME.match(name):
            raise ValueError(f"attribute '{name}' is not one the page builder writes")
        if value is None or value is False:
            continue
        if name == "href":
            value = safe_href(str(value))
            if value is None:
                continue
        attrs.append(Markup(" {}").format(name) if value is True else Markup(' {}="{}"').format(name, value))
    opening = Markup("<{}{}>").format(tag, Markup("").join(attrs))
    if tag in _VOID:
        return opening
    return opening + Markup("").join(children) + Markup("</{}>").format(tag)


def heading(text: Any, level: int = 2, anchor: str | None = None) -> Markup:
    """``<hN>`` with an optional ``id`` for links from a table of contents.

    Parameters
    ----------
    text : object
        Text (escaped) or a fragment.
    level : int, optional
    anchor : str, optional

    Returns
    -------
    Markup

    Examples
    --------
    >>> str(heading("Gait <1>", 2, "gait")).strip()
    '<h2 id="gait">Gait &lt;1&gt;</h2>'
    """
    level = min(6, max(1, int(level)))
    return element(f"h{level}", text, id=anchor) + Markup("\n")


def paragraph(*parts: Any) -> Markup:
    """A paragraph of escaped text (and fragments of this module, e.g. links).

    Parameters
    ----------
    *parts
        Text (escaped) or fragments.

    Returns
    -------
    Markup
    """
    return element("p", *parts) + Markup("\n")


def note(*parts: Any) -> Markup:
    """A small grey paragraph: provenance, caveats, "not recorded in this run".

    Parameters
    ----------
    *parts
        Text (escaped) or fragments.

    Returns
    -------
    Markup
    """
    return element("p", *parts, class_="note") + Markup("\n")


def code(text: Any) -> Markup:
    """Inline ``<code>`` of escaped text.

    Parameters
    ----------
    text : object

    Returns
    -------
    Markup
    """
    return element("code", text)


def text_with_code(text: str) -> Markup:
    """Plain text with `backtick` spans as ``<code>`` (one paragraph of a markdown file).

    Parameters
    ----------
    text : str

    Returns
    -------
    Markup

    Examples
    --------
    >>> str(text_with_code("run `nwn report` <now>"))
    'run <code>nwn report</code> &lt;now&gt;'
    """
    pieces = text.strip().split("`")
    return Markup("").join(code(p) if k % 2 else escape(p) for k, p in enumerate(pieces))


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
    >>> slug("Circuit of FL")
    'circuit-of-fl'
    """
    return re.sub(r"[^a-z0-9]+", "-", str(text).lower()).strip("-") or "section"


# ---------------------------------------------------------------- links


def safe_href(href: str, parents: bool = False) -> str | None:
    """``href`` as a relative URL below the page's folder, or None when it is anything else.

    Accepted: ``#anchor`` and relative paths without a scheme, without control characters and
    (unless ``parents``) without ``..`` leaving the folder. The path is percent-encoded, so a
    colon or a space stays part of a file name.

    Parameters
    ----------
    href : str
        A path, e.g. from a ``figures.json`` or a manifest.
    parents : bool, optional
        Allow ``../`` (a path nwn computed between two files it checked).

    Returns
    -------
    str or None
        The encoded relative URL, or None.

    Examples
    --------
    >>> safe_href("00_R3i=1/report.html"), safe_href("javascript:alert(1)"), safe_href("../x")
    ('00_R3i=1/report.html', None, None)
    """
    if not isinstance(href, str) or not href or any(ord(c) < 0x20 or ord(c) == 0x7F for c in href):
        return None
    if href.startswith("#"):
        return "#" + quote(href[1:], safe="-._~")
    if href != href.strip() or "\\" in href or href.startswith("/") or re.match(r"^[A-Za-z][\w+.-]*:", href):
        return None
    path, _, anchor = href.partition("#")
    normal = posixpath.normpath(path)
    if normal.startswith("/") or (not parents and (normal == ".." or normal.startswith("../"))):
        return None
    quoted = quote(path, safe="/-._~=,+@")
    return quoted + ("#" + quote(anchor, safe="-._~") if anchor else "")


def link(href: str, text: Any = None) -> Markup:
    """A link to a relative path below the page (see :func:`safe_href`), else the text alone.

    Parameters
    ----------
    href : str
    text : object, optional
        The link's text (escaped; default: ``href``).

    Returns
    -------
    Markup

    Examples
    --------
    >>> str(link("javascript:alert(1)", "x")), str(link("a b.png"))
    ('x', '<a href="a%20b.png">a b.png</a>')
    """
    target = safe_href(href)
    label = href if text is None else text
    return _anchor(target, label) if target is not None else escape(label)


def _anchor(target: str, label: Any) -> Markup:
    """``<a>`` to a target :func:`safe_href` has already checked and encoded."""
    return Markup('<a href="{}">{}</a>').format(target, label)


def bullets(items: Iterable[Any], ordered: bool = False) -> Markup:
    """A ``<ul>`` (or ``<ol>``) of escaped items or fragments.

    Parameters
    ----------
    items : iterable
    ordered : bool, optional

    Returns
    -------
    Markup
    """
    return element("ol" if ordered else "ul", *(element("li", item) for item in items)) + Markup("\n")


def inside(root: str | Path, relative: str | Path) -> Path | None:
    """``root/relative`` if it is a regular file below ``root`` after resolving every link, else None.

    How a page decides what it may embed: a path read from a manifest or a ``figures.json``
    (``/etc/passwd``, ``../../x``, a link to either) gives None.

    Parameters
    ----------
    root : str or pathlib.Path
    relative : str or pathlib.Path

    Returns
    -------
    pathlib.Path or None
        The resolved file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> (root / "fig3.png").write_bytes(b"png") and None
    >>> inside(root, "fig3.png") is None, inside(root, "../fig3.png") is None, inside("/", "dev/zero") is None
    (False, True, True)
    """
    base = Path(root).resolve()
    try:
        target = (base / relative).resolve(strict=True)
    except (OSError, RuntimeError, ValueError):
        return None
    if not target.is_relative_to(base) or not target.is_file():
        return None
    return target


# ---------------------------------------------------------------- sections and layout


@dataclass(frozen=True)
class Section:
    """A ``<section>`` fragment with its title and anchor (the page's table of contents uses them).

    Attributes
    ----------
    title : str
    anchor : str
    markup : Markup
    """

    title: str
    anchor: str
    markup: Markup

    def __html__(self) -> Markup:
        return self.markup


def section(title: Any, *parts: Any, anchor: str | None = None, level: int = 2) -> Section:
    """A ``<section>`` with a heading followed by the given fragments (empty ones dropped).

    Parameters
    ----------
    title : object
    *parts
        Fragments, or text (escaped).
    anchor : str, optional
        Default: :func:`slug` of the title.
    level : int, optional

    Returns
    -------
    Section

    Examples
    --------
    >>> s = section("Gait", paragraph("x"))
    >>> s.anchor, str(s.markup).startswith('<section>')
    ('gait', True)
    """
    anchor = anchor or slug(str(title))
    inner = Markup("").join(p for p in parts if p)
    markup = Markup("<section>\n{}{}</section>\n").format(heading(title, level, anchor), inner)
    return Section(str(title), anchor, markup)


def grid(items: Iterable[Any], columns: int = 3) -> Markup:
    """Fragments side by side in ``columns`` columns (small multiples).

    Parameters
    ----------
    items : iterable
    columns : int, optional

    Returns
    -------
    Markup
    """
    cells = Markup("").join(Markup("<div>{}</div>\n").format(item) for item in items)
    return Markup('<div class="grid" style="--cols: {}">\n{}</div>\n').format(int(columns), cells)


# ---------------------------------------------------------------- figures


def _caption(caption: Any) -> Markup:
    """A ``<figcaption>`` of escaped text or of a fragment (e.g. a link); nothing for no caption."""
    return element("figcaption", caption) if caption else Markup("")


_SVG_DANGER = (
    re.compile(r"<script\b.*?</script\s*>", re.S | re.I),
    re.compile(r"<foreignObject\b.*?</foreignObject\s*>", re.S | re.I),
    re.compile(r"<style\b[^>]*>.*?</style\s*>", re.S | re.I),
    re.compile(r"""\son[a-z]+\s*=\s*(?:"[^"]*"|'[^']*'|[^\s>]+)""", re.I),
    re.compile(r"""\s(?:xlink:)?href\s*=\s*(?:"(?!#|data:image/)[^"]*"|'(?!#|data:image/)[^']*')""", re.I),
)


def _clean_svg(svg: str) -> Markup:
    """The ``<svg>`` element of an SVG document nwn rendered, ready to inline.

    The XML prolog goes, and so do ids nothing refers to (matplotlib and Graphviz number their
    groups per file, so two inline SVGs would share ids). Scripts, ``foreignObject``, event
    handlers, links other than ``#id`` and image data, and ``<style>`` (matplotlib's one rule is
    in :data:`STYLE`; the policy allows only the page's own sheet) are removed: labels come from
    circuit files, and an SVG is markup in the page.
    """
    start = svg.find("<svg")
    if start < 0:
        raise ValueError("not an SVG document")
    svg = svg[start:]
    for pattern in _SVG_DANGER:
        svg = pattern.sub("", svg)
    used = set(re.findall(r"#([\w.:-]+)", svg))
    return _trusted(re.sub(r'\sid="([^"]*)"', lambda m: m.group(0) if m.group(1) in used else "", svg))


def _svg_text(fig: Any) -> Markup:
    """A matplotlib figure as an ``<svg>`` element. Text stays text (smaller than glyph paths),
    and a unique hash salt keeps ids of several inline SVGs apart."""
    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": f"nwn{next(_svg_counter)}"}):
        fig.savefig(buf, format="svg", bbox_inches="tight")
    return _clean_svg(buf.getvalue())


def _labelled(svg: Markup, alt: Any) -> Markup:
    """``svg`` with ``role="img"`` and ``alt`` as its accessible label."""
    if not alt:
        return svg
    label = Markup('<svg role="img" aria-label="{}"').format(alt)
    return label + svg[len("<svg"):] if svg.startswith("<svg") else svg


def figure_svg(fig: Any, caption: Any = None, alt: Any = None) -> Markup:
    """A matplotlib :class:`~matplotlib.figure.Figure` as inline SVG in a ``<figure>``.

    Best for plots of few elements (bars, tables, diagrams): sharp and searchable.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    caption : object, optional
        Text (escaped) or a fragment (e.g. a link).
    alt : object, optional
        The SVG's accessible label.

    Returns
    -------
    Markup
    """
    return Markup("<figure>{}{}</figure>\n").format(_labelled(_svg_text(fig), alt), _caption(caption))


def _data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _img(data: bytes, mime: str, caption: Any, alt: Any) -> Markup:
    return Markup('<figure><img src="{}" alt="{}">{}</figure>\n').format(
        _data_uri(data, mime), alt or caption or "", _caption(caption))


def figure_png(fig: Any, caption: Any = None, alt: Any = None, dpi: int = 110) -> Markup:
    """A matplotlib figure as a PNG data URI in a ``<figure>``.

    Best for dense plots (long time series, many points) where SVG paths would be large.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    caption, alt : object, optional
    dpi : int, optional

    Returns
    -------
    Markup
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return _img(buf.getvalue(), "image/png", caption, alt)


def figure(fig: Any, caption: Any = None, alt: Any = None, fmt: str = "svg", dpi: int = 110) -> Markup:
    """:func:`figure_svg` or :func:`figure_png` by ``fmt`` ("svg" or "png").

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    caption, alt : object, optional
    fmt : str, optional
    dpi : int, optional

    Returns
    -------
    Markup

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


def _read_bounded(path: Path) -> bytes:
    if path.stat().st_size > MAX_EMBED_BYTES:
        raise ValueError(f"{path}: larger than {MAX_EMBED_BYTES // 2**20} MiB, too large to embed in a page")
    return path.read_bytes()


def embed_file(root: str | Path, relative: str | Path, caption: Any = None, alt: Any = None) -> Markup:
    """The image file ``root/relative`` (SVG inline, PNG/JPEG/GIF as a data URI) in a ``<figure>``.

    Only a regular file below ``root`` after resolving links (:func:`inside`) is embedded; any
    other path gives a note saying so. SVGs are cleaned as nwn's own are (:func:`_clean_svg`).

    Parameters
    ----------
    root : str or pathlib.Path
        The folder files may come from (the output folder, a scratch folder of nwn's).
    relative : str or pathlib.Path
    caption, alt : object, optional

    Returns
    -------
    Markup

    Raises
    ------
    ValueError
        The file is larger than :data:`MAX_EMBED_BYTES`.
    """
    path = inside(root, relative)
    if path is None:
        return note("not embedded: ", str(relative), " is not a file inside ", str(root))
    if path.suffix.lower() == ".svg":
        svg = _clean_svg(_read_bounded(path).decode("utf-8", errors="replace"))
        return Markup("<figure>{}{}</figure>\n").format(_labelled(svg, alt), _caption(caption))
    mime = mimetypes.guess_type(path.name)[0]
    if mime not in {"image/png", "image/jpeg", "image/gif", "image/webp"}:
        return note("not embedded: ", path.name, " is not an image file")
    return _img(_read_bounded(path), mime, caption, alt)


def video(href: str, caption: Any = None, embed: Path | None = None) -> Markup:
    """A video player for ``href`` (a path relative to the page), with a plain link below.

    With ``embed`` (the file itself, which the caller has checked with :func:`inside`) the
    video is inlined as a data URI instead, which makes the page self-contained but as large as
    the video. An ``href`` that is not a relative path gives no player.

    Parameters
    ----------
    href : str
        A relative path nwn computed from the page to the video (``../`` allowed).
    caption : object, optional
    embed : pathlib.Path, optional

    Returns
    -------
    Markup
    """
    target = safe_href(href, parents=True)
    if embed is not None:
        mime = mimetypes.guess_type(embed.name)[0] or "video/mp4"
        src = _data_uri(_read_bounded(Path(embed)), mime if mime.startswith("video/") else "video/mp4")
    elif target is not None:
        src = target
    else:
        return note("video not linked: ", href, " is not a relative path")
    extra = Markup(" ({})").format(_anchor(target, "open the video file")) if target is not None else Markup("")
    return Markup('<figure><video controls preload="metadata" src="{}"></video>'
                  "<figcaption>{}{}</figcaption></figure>\n").format(src, caption or "", extra)


# ---------------------------------------------------------------- tables


def _cell(value: Any, digits: int) -> Markup:
    if hasattr(value, "__html__"):
        return element("td", value)
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    return element("td", format_value(value, digits), class_="num" if number else None)


def _captioned(caption: Any, table_markup: Markup) -> Markup:
    """A table with its caption above it, as wide as the text (a ``<caption>`` would wrap to
    the width of a narrow table)."""
    cap = element("div", caption, class_="caption") if caption else Markup("")
    return Markup('<div class="table">{}{}</div>\n').format(cap, table_markup)


def table(records: Sequence[Mapping[str, Any]], columns: Sequence[str] | None = None,
          headers: Mapping[str, str] | None = None, caption: Any = None, digits: int = 4,
          css_class: str = "") -> Markup:
    """A table with one row per record (a mapping column → value).

    Parameters
    ----------
    records
        The rows; a missing key is an empty-looking "—" cell. A value that is a fragment of
        this module (e.g. a link) is inserted as it is; anything else is formatted and escaped.
    columns
        Column keys in order (default: the keys of the records in first-seen order).
    headers
        Display names for column keys (default: the keys themselves).
    caption
        Text above the table.
    digits
        Significant digits of floating-point cells.

    Examples
    --------
    >>> "<td>&lt;b&gt;</td>" in table([{"x": "<b>"}])
    True
    """
    if columns is None:
        columns = list(dict.fromkeys(k for r in records for k in r))
    headers = headers or {}
    head = Markup("").join(element("th", headers.get(c, c)) for c in columns)
    rows = Markup("").join(element("tr", *(_cell(r.get(c), digits) for c in columns)) + Markup("\n")
                           for r in records)
    body = Markup("<thead>{}</thead>\n<tbody>\n{}</tbody>").format(element("tr", head), rows)
    return _captioned(caption, element("table", body, class_=css_class or None))


def key_values(pairs: Mapping[str, Any] | Iterable[tuple[str, Any]], digits: int = 6) -> Markup:
    """A two-column definition list (label, value): the header block of a report.

    Parameters
    ----------
    pairs : mapping or iterable of (str, object)
        Values that are fragments of this module are inserted as they are; anything else is
        formatted with :func:`format_value` and escaped.
    digits : int, optional

    Returns
    -------
    Markup

    Examples
    --------
    >>> str(key_values({"circuit": "<b>x</b>"})).strip()
    '<dl class="kv"><dt>circuit</dt><dd>&lt;b&gt;x&lt;/b&gt;</dd></dl>'
    """
    items = pairs.items() if isinstance(pairs, Mapping) else pairs
    rows = Markup("").join(element("dt", label) + element("dd", value if hasattr(value, "__html__")
                                                          else format_value(value, digits))
                           for label, value in items)
    return element("dl", rows, class_="kv") + Markup("\n")


def claims_table(claims: Sequence[Mapping[str, Any]], columns: Sequence[str] = ("claim", "measured", "expected"),
                 caption: Any = None, digits: int = 4) -> Markup:
    """A table of claims, each row coloured by whether it holds.

    Every record has ``holds`` (True, False or None for "not checked"; anything else counts as
    None) and any of ``columns``; the "holds" column comes first and reads "✓ holds", "✗ fails"
    or "—".

    Parameters
    ----------
    claims : sequence of mapping
    columns : sequence of str, optional
    caption : object, optional
    digits : int, optional

    Returns
    -------
    Markup
    """
    head = element("tr", element("th", "holds"), *(element("th", c) for c in columns))
    rows = []
    for c in claims:
        holds = c.get("holds")
        cls, mark = {True: ("true", "✓ holds"), False: ("false", "✗ fails")}.get(
            holds if isinstance(holds, bool) else None, ("unknown", "—"))
        cells = [element("td", mark, class_="holds"), *(_cell(c.get(col), digits) for col in columns)]
        rows.append(element("tr", *cells, class_=cls) + Markup("\n"))
    body = Markup("<thead>{}</thead>\n<tbody>\n{}</tbody>").format(head, Markup("").join(rows))
    return _captioned(caption, element("table", body, class_="claims"))


# ---------------------------------------------------------------- the page


def _digest(text: str) -> str:
    """The CSP source of an inline script or style sheet: ``'sha256-...'``."""
    return "'sha256-" + base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode("ascii") + "'"


@dataclass(frozen=True)
class Script:
    """One inline script of nwn's own; the page's policy allows it by its SHA-256 (:attr:`source`).

    Attributes
    ----------
    code : str
        JavaScript written by nwn (a constant, never text read from a file; data goes in
        :func:`json_block`).

    Examples
    --------
    >>> Script("1;").source.startswith("'sha256-")
    True
    """

    code: str

    @property
    def source(self) -> str:
        return _digest(self.code)


_MARKER = Script(_MARKER_SCRIPT)


def content_security_policy(scripts: Sequence[Script], styles: Sequence[str], style_attributes: bool = True) -> str:
    """The page's policy: nothing but these inline scripts and style sheets (by hash), style
    attributes (the SVGs' fills), images as ``data:`` URIs and the run's video.

    Parameters
    ----------
    scripts : sequence of Script
    styles : sequence of str
        The text of each inline style sheet.
    style_attributes : bool, optional
        Allow ``style`` attributes (inline SVG figures carry them); a page whose script draws
        its figures needs none.

    Returns
    -------
    str
        The ``content`` of the page's ``Content-Security-Policy`` meta element.

    Examples
    --------
    >>> content_security_policy([], [])[:19]
    "default-src 'none';"
    """
    return "; ".join([
        "default-src 'none'",
        "script-src " + (" ".join(s.source for s in scripts) or "'none'"),
        "style-src " + (" ".join(_digest(s) for s in styles) or "'none'"),
        *(["style-src-attr 'unsafe-inline'"] if style_attributes else []),
        "img-src data:",
        "media-src 'self' data:",
        "base-uri 'none'",
        "form-action 'none'",
    ])


def json_block(ident: str, data: Any) -> Markup:
    """``data`` as ``<script type="application/json" id="ident">``, safe for any string inside.

    ``<``, ``>``, ``&`` and the two JavaScript line separators are written as ``\\u`` escapes,
    so no value can close the element; a script reads it with
    ``JSON.parse(document.getElementById(ident).textContent)``.

    Parameters
    ----------
    ident : str
        The element's id (letters, digits, ``-`` and ``_``).
    data : object
        Strict JSON.

    Returns
    -------
    Markup

    Raises
    ------
    ValueError
        A bad id, or data that is not strict JSON (NaN).

    Examples
    --------
    >>> str(json_block("d", {"x": "</script>"}))
    '<script type="application/json" id="d">{"x":"\\\\u003c/script\\\\u003e"}</script>\\n'
    """
    if not _JSON_ID.match(ident):
        raise ValueError(f"data block id '{ident}' must be letters, digits, '-' and '_'")
    text = json.dumps(data, allow_nan=False, separators=(",", ":"), ensure_ascii=False)
    for raw, escaped in (("<", "\\u003c"), (">", "\\u003e"), ("&", "\\u0026"), ("\u2028", "\\u2028"),
                         ("\u2029", "\\u2029")):
        text = text.replace(raw, escaped)
    return Markup('<script type="application/json" id="{}">{}</script>\n').format(ident, _trusted(text))


def page(title: Any, body: Any, subtitle: Any = None, *, toc: bool = False, scripts: Sequence[Script] = (),
         data: Mapping[str, Any] | None = None, extra_css: str = "", body_class: str | None = None,
         style_attributes: bool = True) -> Markup:
    """The whole document.

    Parameters
    ----------
    title, subtitle
        Text of the header (escaped).
    body
        A fragment, or a sequence of fragments (:func:`section` results among them).
    toc
        Put links to the body's sections first (a sequence ``body`` only).
    scripts
        nwn's own inline scripts, run after the body (the policy allows exactly these).
    data
        JSON blocks by id (:func:`json_block`), for the scripts to read.
    extra_css
        More of nwn's own style rules, after :data:`STYLE`.
    body_class
        The ``class`` of the ``<body>`` (for ``extra_css``).
    style_attributes
        Whether the policy allows ``style`` attributes (:func:`content_security_policy`).

    Returns
    -------
    Markup
        The document, with its Content-Security-Policy (:func:`content_security_policy`).

    Examples
    --------
    >>> doc = page("Run <x>", [section("Gait", "steps < 3")], toc=True)
    >>> "<title>Run &lt;x&gt;</title>" in doc, "Content-Security-Policy" in doc, "steps &lt; 3" in doc
    (True, True, True)
    """
    parts = [body] if isinstance(body, (str, Section)) or hasattr(body, "__html__") else list(body)
    inner = Markup("").join(p for p in parts if p)
    if toc:
        entries = [element("li", link("#" + p.anchor, p.title)) for p in parts if isinstance(p, Section)]
        if entries:
            inner = Markup('<nav class="contents">{}</nav>\n').format(element("ol", *entries)) + inner
    style = STYLE + extra_css
    all_scripts = [*scripts, _MARKER]
    policy = content_security_policy(all_scripts, [style], style_attributes)
    blocks = Markup("").join(json_block(k, v) for k, v in (data or {}).items())
    code_blocks = Markup("").join(Markup("<script>{}</script>\n").format(_trusted(s.code)) for s in all_scripts)
    header = Markup('<header class="page"><h1>{}</h1>{}</header>\n').format(
        title, element("div", subtitle, class_="subtitle") if subtitle else "")
    return Markup(
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta http-equiv="Content-Security-Policy" content="{policy}">\n'
        '<meta name="generator" content="{generator}">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        "<title>{title}</title>\n<style>{style}</style>\n</head>\n{body}\n{header}<main>\n{inner}</main>\n"
        "{blocks}{scripts}</body>\n</html>\n"
    ).format(policy=policy, generator=GENERATOR, title=title, style=_trusted(style), header=header, inner=inner,
             body=Markup("<body>") if body_class is None else Markup('<body class="{}">').format(body_class),
             blocks=blocks, scripts=code_blocks)


def is_nwn_page(path: str | Path) -> bool:
    """True when ``path`` is a page this module wrote (its ``<head>`` names nwn as generator).

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    bool
    """
    try:
        with open(path, "rb") as fh:
            return _GENERATOR_TAG in fh.read(4096)
    except OSError:
        return False


def check_page(path: str | Path) -> Path:
    """Fail early (before a page is built) when ``path`` may not be written.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    analysis.outputs.OutputError
        A folder, a link, or a file that is not a page of nwn's own.
    """
    from analysis.outputs import check_file

    return check_file(path, owned=is_nwn_page, what="page")


def write_page(path: str | Path, document: Markup) -> Path:
    """Write ``document`` as UTF-8 to ``path`` atomically; returns the path.

    A page of nwn's own (or nothing) at ``path`` is replaced; a folder or any other file is
    not, and a failure leaves nothing behind.

    Parameters
    ----------
    path : str or pathlib.Path
    document : Markup
        A :func:`page`.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    analysis.outputs.OutputError
        As :func:`check_page`.
    """
    from analysis.outputs import write_file

    return write_file(path, str(document).encode("utf-8"), owned=is_nwn_page, what="page")
