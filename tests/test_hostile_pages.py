"""Hostile input in pages: markup in circuits, overlays, manifests and figures files stays text.

Every page is opened in headless Chromium: no injected script runs (it would set
``data-pwned`` on the page), nothing is requested from a trap web server on 127.0.0.1 (an
injected ``<img src>`` or ``@import`` would reach it), the console is silent (a policy violation
would mean something became markup) and the markup shows as text. The page code itself is
walked (AST): HTML is built only by :mod:`nwn.report.html`.
"""

from __future__ import annotations

import ast
import base64
import json
import re
import shutil
from pathlib import Path
from types import SimpleNamespace

import pytest
from nwn_testing import PROBE_TIMEOUT, REPO, nwn, render, request_trap

from nwn.report import html

#: Sets the marker a test looks for; any payload that manages to run shows it.
MARK = "document.documentElement.setAttribute('data-pwned','1')"
PWNED = re.compile(r'<html\b[^>]*\sdata-pwned="1"')


def payloads(trap: str) -> list[str]:
    """Markup that runs the marker or fetches from the trap if it ever becomes markup."""
    return [f'<img src="{trap}/img" onerror="{MARK}">', f"<svg onload={MARK}>", f'<script src="{trap}/js"></script>',
            f"<script>{MARK}</script>", f'"><img src=x onerror={MARK}>', f"javascript:{MARK}",
            f'<a href="javascript:{MARK}">x</a>', f'<iframe src="{trap}/frame"></iframe>',
            f"<style>@import url({trap}/css);</style>", f'<link rel="stylesheet" href="{trap}/link">',
            f"</textarea></title></script><img src={trap}/close>"]


def assert_inert(page: Path, scratch: Path, seen: list[str], texts: list[str] = ()) -> str:
    """``page`` ran no injected script, requested nothing, logged nothing, and shows ``texts`` as text."""
    dom, console = render(page, scratch)
    assert "data-nwn-rendered" in dom, "the page's own script did not run"
    assert not PWNED.search(dom), "an injected script ran"
    assert seen == [], f"the page requested {seen}"
    assert console == [], console
    for text in texts:
        assert as_dom_text(text) in dom, text
    return dom


def as_dom_text(text: str) -> str:
    """``text`` as Chromium serialises a text node (``--dump-dom``)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("\xa0", "&nbsp;")


# ----------------------------------------------------------------------------- the page code


#: Element names that make a string constant HTML.
_TAG = re.compile(r"<\s*/?\s*(?:a|b|body|br|code|dd|div|dl|dt|em|embed|figcaption|figure|form|h[1-6]|head|header|hr|"
                  r"html|i|iframe|img|input|li|link|main|meta|nav|object|ol|p|pre|script|section|span|strong|style|"
                  r"svg|table|tbody|td|th|thead|title|tr|ul|video)\b", re.I)
#: Calls that read (search, compare, match) a string with a tag in the builder, not write it.
_READING = {"find", "startswith", "endswith", "compile", "search", "match", "findall", "len", "index"}
BUILDER = REPO / "nwn" / "report" / "html.py"


def _name(func: ast.AST) -> str:
    return func.attr if isinstance(func, ast.Attribute) else func.id if isinstance(func, ast.Name) else ""


def page_code_violations(source: str, builder: bool = False) -> list[str]:
    """Where ``source`` builds HTML by string formatting instead of through the page builder.

    Outside the builder: no string constant (f-string parts included) with an HTML tag, no
    ``Markup`` and no ``markupsafe``. In the builder: a constant with a tag only as the one
    argument of ``Markup(...)`` (its templates) or of a reading call (``find``, ``re.compile``);
    ``Markup`` of anything but a constant only inside ``_trusted``. Docstrings are prose.
    """
    tree = ast.parse(source)
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    docstrings = {id(n.body[0].value) for n in ast.walk(tree)
                  if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and n.body
                  and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    found = []

    def function_of(node: ast.AST) -> str:
        while node in parents:
            node = parents[node]
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                return node.name
        return ""

    for node in ast.walk(tree):
        where = f"line {getattr(node, 'lineno', '?')}"
        if isinstance(node, (ast.Import, ast.ImportFrom)) and not builder:
            names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
            if any(n.split(".")[0] == "markupsafe" for n in names):
                found.append(f"{where}: imports markupsafe outside the page builder")
        if isinstance(node, ast.Call) and _name(node.func) == "Markup":
            constant = len(node.args) == 1 and isinstance(node.args[0], ast.Constant)
            if not builder:
                found.append(f"{where}: Markup() outside the page builder")
            elif not constant and function_of(node) != "_trusted":
                found.append(f"{where}: Markup() of a non-constant outside _trusted")
        if not (isinstance(node, ast.Constant) and isinstance(node.value, str) and _TAG.search(node.value)):
            continue
        if id(node) in docstrings:
            continue
        parent = parents.get(node)
        if builder and isinstance(parent, ast.Call) and parent.args and node in parent.args and (
                _name(parent.func) == "Markup" and len(parent.args) == 1 or _name(parent.func) in _READING):
            continue
        kind = "an f-string" if isinstance(parent, ast.JoinedStr) else "a string constant"
        found.append(f"{where}: HTML in {kind}: {node.value[:60]!r}")
    return found


def is_page_code(source: str) -> bool:
    """A module that writes pages: it uses the page builder, markupsafe, or names an ``.html`` file."""
    return bool(re.search(r"nwn\.report(?:\.html| import [^\n]*\bhtml\b)|markupsafe|\.html\b|text/html", source))


def test_page_code_builds_html_only_through_the_builder():
    sources = {p: p.read_text(encoding="utf-8") for p in sorted((REPO / "nwn").rglob("*.py"))}
    pages = [p for p, text in sources.items() if is_page_code(text)]
    assert {BUILDER, REPO / "nwn/report/pages.py", REPO / "nwn/figures/gallery.py"} <= set(pages)
    problems = {str(p.relative_to(REPO)): page_code_violations(sources[p], p == BUILDER) for p in pages}
    assert {k: v for k, v in problems.items() if v} == {}


@pytest.mark.parametrize("planted", [
    'def f(x):\n    return f"<p>{x}</p>"\n',
    'def f(x):\n    return "<td>" + x + "</td>"\n',
    'def f(x):\n    return "<b>%s</b>" % x\n',
    'def f(x):\n    return "<i>{}</i>".format(x)\n',
    'from markupsafe import Markup\n\ndef f(x):\n    return Markup(x)\n',
    'def f(html, x):\n    return html.Markup(x)\n',
])
def test_the_page_code_check_finds_a_planted_violation(planted):
    assert page_code_violations(planted)


@pytest.mark.parametrize("planted", ['def f(x):\n    return Markup(x)\n', 'def f(x):\n    return f"<p>{x}</p>"\n'])
def test_the_page_code_check_finds_a_planted_violation_in_the_builder(planted):
    assert page_code_violations(planted, builder=True)


# ----------------------------------------------------------------------------- the builder


@pytest.mark.parametrize("href", ["javascript:alert(1)", "JaVaScRiPt:alert(1)", " javascript:alert(1)",
                                  "java\tscript:alert(1)", "java\nscript:x", "data:text/html,<script>x</script>",
                                  "vbscript:x", "//evil.example/x", "http://evil.example/x", "/etc/passwd",
                                  "../../etc/passwd", "a/../../b", "file:///etc/passwd", "\\\\host\\share",
                                  "..", ""])
def test_links_only_to_relative_paths_below_the_page(href):
    assert html.safe_href(href) is None
    fragment = str(html.link(href, "label"))
    assert "<a" not in fragment and fragment == "label"


@pytest.mark.parametrize("href, expected", [("fig3.png", "fig3.png"),
                                            ("runs/a b/report.html", "runs/a%20b/report.html"),
                                            ("a:b.png/x", None), ("#fig3", "#fig3"),
                                            ("x/./y.svg", "x/./y.svg")])
def test_relative_links_are_kept_and_encoded(href, expected):
    assert html.safe_href(href) == expected


def test_values_are_escaped_wherever_they_go():
    text = '<img src=x onerror="alert(1)">'
    fragments = [html.paragraph(text), html.note(text), html.heading(text), html.table([{text: text}], caption=text),
                 html.key_values({text: text}), html.claims_table([{"claim": text, "holds": text}]),
                 html.section(text, text), html.bullets([text]), html.code(text), html.text_with_code(text),
                 html.element("span", text, title=text, data_x=text), html.video(text, text)]
    for fragment in fragments:
        markup = str(html.join([fragment]))
        assert "<img" not in markup and "&lt;img" in markup, markup


def test_the_element_builder_refuses_scripts_handlers_and_styles():
    for tag in ("script", "style", "iframe", "object", "embed", "meta", "base", "form", "img"):
        with pytest.raises(ValueError):
            html.element(tag)
    for attribute in ("onclick", "onerror", "style", "src", "srcdoc", "formaction"):
        with pytest.raises(ValueError):
            html.element("div", **{attribute: "x"})


def test_embedded_files_come_only_from_inside_the_folder(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    secret = tmp_path / "secret.png"
    secret.write_bytes(b"\x89PNG secret")
    (folder / "link.png").symlink_to(secret)
    (folder / "ok.png").write_bytes(b"\x89PNG fine")
    for name in ("../secret.png", str(secret), "link.png", "/etc/hostname", "missing.png"):
        assert base64.b64encode(b"\x89PNG secret").decode() not in html.embed_file(folder, name)
        assert "<img" not in html.embed_file(folder, name)
    assert base64.b64encode(b"\x89PNG fine").decode() in html.embed_file(folder, "ok.png")


def test_svg_from_a_renderer_loses_scripts_handlers_and_foreign_links(tmp_path):
    (tmp_path / "d.svg").write_text('<?xml version="1.0"?><svg xmlns="http://www.w3.org/2000/svg" onload="x()">'
                                    '<script>x()</script><a href="javascript:x()"><text>t</text></a>'
                                    '<foreignObject><div>y</div></foreignObject><style>*{}</style>'
                                    '<use href="#a"/><image href="data:image/png;base64,AA"/></svg>')
    svg = str(html.embed_file(tmp_path, "d.svg"))
    for bad in ("onload", "<script", "javascript:", "foreignObject", "<style"):
        assert bad not in svg, bad
    assert 'href="#a"' in svg and 'href="data:image/png;base64,AA"' in svg


# ----------------------------------------------------------------------------- pages in Chromium


def test_the_policy_stops_markup_that_escaped_escaping(tmp_path):
    """Defence in depth: markup planted past the escaping (as a bug would) still runs nothing."""
    with request_trap() as (trap, seen):
        planted = html._trusted("".join(payloads(trap)))
        page = tmp_path / "planted.html"
        page.write_text(html.page("planted", [html.section("Planted", planted)]), encoding="utf-8")
        dom, console = render(page, tmp_path)
        assert "data-nwn-rendered" in dom and not PWNED.search(dom)
        assert console, "the policy reports what it blocked"
        assert seen == [], f"the page requested {seen}"


def test_json_data_reaches_a_script_intact_and_runs_nothing(tmp_path):
    with request_trap() as (trap, seen):
        data = {"labels": payloads(trap), "nested": {"</script>": "<!--", "line": "\u2028\u2029&amp;"}}
        reader = html.Script("const d = JSON.parse(document.getElementById('runs').textContent);"
                             "document.documentElement.setAttribute('data-json', JSON.stringify(d));")
        page = tmp_path / "data.html"
        html.write_page(page, html.page("data", [html.paragraph("x")], scripts=[reader], data={"runs": data}))
        dom, console = render(page, tmp_path)
        assert not PWNED.search(dom) and seen == [] and console == []
        attribute = re.search(r'<html[^>]*data-json="([^"]*)"', dom).group(1)
        import html as stdlib_html

        assert json.loads(stdlib_html.unescape(attribute)) == data


@pytest.fixture(scope="module")
def hostile_run(tmp_path_factory) -> dict[str, Path]:
    """A short frozen-body run of a circuit named with markup, through an overlay whose file name is markup."""
    root = tmp_path_factory.mktemp("hostile_pages")
    library = root / "lib"
    assert nwn("circuits", "--copy", library).returncode == 0
    circuit = library / "neurowalknet" / "hexapod.yaml"
    name = f"<img src=x onerror={MARK}>"
    circuit.write_text(circuit.read_text(encoding="utf-8").replace("circuit: hexapod", f'circuit: "{name}"', 1),
                       encoding="utf-8")
    overlay = library / f"<svg onload={MARK}>.yaml"
    shutil.copy(library / "neurowalknet" / "experiments" / "knebel_all.yaml", overlay)
    run = root / "run"
    proc = nwn("run", circuit, "-o", overlay, "--duration", "1", "--out", run, "--quiet", timeout=180)
    assert proc.returncode == 0, proc.stderr
    return {"root": root, "run": run, "name": name, "overlay": overlay}


def test_a_circuit_and_an_overlay_named_with_markup_stay_text(hostile_run, tmp_path):
    page = tmp_path / "page.html"
    proc = nwn("report", hostile_run["run"], "--out", page, timeout=PROBE_TIMEOUT * 2)
    assert proc.returncode == 0, proc.stderr
    assert_inert(page, tmp_path, [], [hostile_run["name"], hostile_run["overlay"].name])


def test_a_tampered_manifest_stays_text(hostile_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(hostile_run["run"], run)
    with request_trap() as (trap, seen):
        evil = payloads(trap)
        manifest = json.loads((run / "manifest.json").read_text())
        manifest.update(experiment=evil[0], started=evil[1], command_line=evil[2:6], versions={evil[6]: evil[7]},
                        param_overrides={evil[8]: 1.0}, video=evil[5])
        manifest["circuit"].update(name=evil[10], path=evil[0])
        manifest["circuit"]["overlays"][0]["path"] = f"/x/{evil[4]}.yaml"
        manifest["body"].update(kind=evil[2], posture=evil[3])
        manifest["settings"]["duration"]["source"] = evil[4]
        manifest["settings"][evil[6]] = {"value": evil[7], "source": evil[8]}
        manifest["settings"]["velocity"]["source"] = evil[9]
        (run / "manifest.json").write_text(json.dumps(manifest))
        page = tmp_path / "page.html"
        proc = nwn("report", run, "--out", page, timeout=PROBE_TIMEOUT * 2)
        assert proc.returncode == 0, proc.stderr
        assert_inert(page, tmp_path, seen, [evil[0], evil[10]])


def test_a_manifest_video_outside_the_run_is_never_embedded(hostile_run, tmp_path):
    from nwn.report.pages import _video_fragment

    run = tmp_path / "run"
    shutil.copytree(hostile_run["run"], run)
    secret = tmp_path / "secret.mp4"
    secret.write_bytes(b"secret bytes of the machine")
    encoded = base64.b64encode(secret.read_bytes()).decode()
    manifest = json.loads((run / "manifest.json").read_text())
    (run / "link.mp4").symlink_to(secret)
    for video in (str(secret), "../secret.mp4", "/etc/hostname", "link.mp4", "/dev/zero"):
        recorded = SimpleNamespace(video=video)
        fragment = str(html.join([_video_fragment(run, run / "report.html", recorded, None, True)]))
        assert encoded not in fragment and "data:video" not in fragment, video
    (run / "manifest.json").write_text(json.dumps({**manifest, "video": str(secret)}))
    page = tmp_path / "page.html"
    proc = nwn("report", run, "--out", page, "--embed-video", timeout=PROBE_TIMEOUT * 2)
    assert proc.returncode == 0, proc.stderr
    assert encoded not in page.read_text() and "data:video" not in page.read_text()
    (run / "link.mp4").unlink()
    (run / "walk.mp4").write_bytes(b"a video of the run")
    fragment = str(html.join([_video_fragment(run, run / "report.html", SimpleNamespace(video="walk.mp4"), None,
                                              True)]))
    assert base64.b64encode(b"a video of the run").decode() in fragment


#: File names of a tampered figures.json entry: none may become a link or an embedded image.
BAD_FILES = [f"javascript:{MARK}", "../../etc/passwd", "/etc/passwd", "http://127.0.0.1:9/file.png",
             "../secret.png", "JAVASCRIPT:x.png"]


@pytest.fixture(scope="module")
def figures_folder(tmp_path_factory) -> dict:
    """``nwn figures --only fig7 --quick`` of a circuit in a folder named with markup, into a folder
    whose earlier figures.json holds a tampered entry (kept) and a wrongly typed one (left out)."""
    root = tmp_path_factory.mktemp("hostile_figures")
    library = root / f"<svg onload={MARK}>"
    assert nwn("circuits", "--copy", library).returncode == 0
    out = root / "figures"
    out.mkdir()
    (root / "secret.png").write_bytes(b"\x89PNG secret of the machine")
    evil = payloads("http://127.0.0.1:9")
    old = {"schema": "nwn.figures/1", "quick": True, "figures": {
        "fig3": {"title": evil[0], "caption": evil[1], "family": evil[2], "files": BAD_FILES,
                 "runs": [{"run": evil[3], "status": evil[4]}], "measured": {evil[5]: 1},
                 "claims": [{"claim": evil[6], "holds": True, "paper": evil[7], "measured": {evil[8]: [evil[9]]},
                             "tolerance": evil[10]}], "notes": evil[1]},
        "fig4": {"title": 5, "claims": "not a list"}}}
    (out / "figures.json").write_text(json.dumps(old))
    proc = nwn("figures", library / "neurowalknet" / "hexapod.yaml", "--only", "fig7", "--quick", "--out", out,
               "--workers", "1", "--quiet", timeout=300)
    assert proc.returncode == 0, proc.stderr
    return {"out": out, "library": library, "evil": evil, "stderr": proc.stderr}


def test_a_circuit_path_with_markup_stays_text_in_the_gallery(figures_folder, tmp_path):
    assert_inert(figures_folder["out"] / "index.html", tmp_path, [], [str(figures_folder["library"])])


def test_entries_kept_from_an_old_figures_json_give_no_links_and_no_script(figures_folder, tmp_path):
    evil, page = figures_folder["evil"], figures_folder["out"] / "index.html"
    assert "fig4" in figures_folder["stderr"] and "left out" in figures_folder["stderr"]
    dom = assert_inert(page, tmp_path, [], [evil[0], evil[6]])
    links = re.findall(r'<a href="([^"]*)"', dom)
    assert links and all(re.match(r"^(#|[\w.=%-]+(/[\w.=%-]+)*$)", href) and ".." not in href
                         for href in links), links
    assert base64.b64encode(b"\x89PNG secret").decode()[:12] not in page.read_text()
    kept = json.loads((figures_folder["out"] / "figures.json").read_text())["figures"]
    assert set(kept) == {"fig3", "fig7"}
