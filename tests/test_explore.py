"""``nwn explore``: the page's data and safety in Python, and the page itself in headless Chromium.

The browser tests drive the installed Chromium through its DevTools protocol
(:mod:`nwn_browser`) and skip with the reason without it. What the page shows is checked
against the circuit graph, never against numbers written into the test.
"""

from __future__ import annotations

import base64
import hashlib
import html
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from nwn_browser import Browser, browser_executable
from nwn_testing import write_rich

from nwn.explore import explorer_path, write_explorer
from nwn.explore.document import display_loc
from nwn_dsl import circuit_graph
from nwn_dsl import diagram as D
from nwn_dsl.diff import diff_graphs, focus, highlight_graph
from nwn_dsl.views import collapse_groups, group_key, resolve_units

ROOT = Path(__file__).resolve().parents[1]
HEXAPOD = ROOT / "circuits" / "neurowalknet" / "hexapod.yaml"
INVERTED = ROOT / "circuits" / "neurowalknet" / "hypotheses" / "backward_inverted_rules.yaml"
DATA = re.compile(r'<script type="application/json" id="nwn-explorer-data">(.*?)</script>', re.S)

#: A circuit whose every free text is markup that would run a script if it reached the page as HTML.
HOSTILE_MODULE = """\
nwn: 1
module: m
units:
  - {name: a, group: "<img src=x onerror=window.__pwned=1>", label: "<script>window.__pwned=2</script>",
     doc: "<b onmouseover=window.__pwned=3>doc</b>", ref: 1}
  - {name: b, group: "g&amp;<i>", label: "b</title><svg onload=window.__pwned=4>"}
synapses:
  a -> b: 1
"""
HOSTILE_CIRCUIT = """\
nwn: 1
circuit: "<img src=x onerror=window.__pwned=5>"
description: "</script><script>window.__pwned=6</script>"
include: [m.yaml]
instances:
  module: m
  names: [A]
"""
HOSTILE_OVERLAY_NAME = "<svg onload=window.__pwned=9>.yaml"
HOSTILE_OVERLAY = """\
nwn: 1
overlay: "<svg onload=window.__pwned=7>"
modules:
  m:
    units:
      override:
        a: {label: "<img src=y onerror=window.__pwned=8>"}
"""


def nwn(*args, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


def page_data(page: Path) -> dict:
    return json.loads(DATA.search(page.read_text(encoding="utf-8")).group(1))


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[str, Path]:
    """The Done-when pages: the hexapod, and the hexapod with the inverted backward rules."""
    root = tmp_path_factory.mktemp("explore")
    x, y = root / "x.html", root / "y.html"
    r = nwn("explore", "--out", x)
    assert r.returncode == 0, r.stderr
    r = nwn("explore", "-o", INVERTED, "--out", y)
    assert r.returncode == 0, r.stderr
    assert "changes marked" in r.stdout
    return {"x": x, "y": y}


@pytest.fixture(scope="module")
def graphs() -> dict:
    base = circuit_graph(HEXAPOD)
    inverted = circuit_graph(HEXAPOD, [INVERTED])
    return {"base": base, "inverted": inverted, "diff": diff_graphs(base, inverted)}


@pytest.fixture()
def hostile(tmp_path: Path) -> Path:
    (tmp_path / "m.yaml").write_text(HOSTILE_MODULE)
    (tmp_path / "c.yaml").write_text(HOSTILE_CIRCUIT)
    (tmp_path / HOSTILE_OVERLAY_NAME).write_text(HOSTILE_OVERLAY)
    page = tmp_path / "h.html"
    write_explorer(page, tmp_path / "c.yaml", [tmp_path / HOSTILE_OVERLAY_NAME])
    return page


# ----------------------------------------------------------------------------- the document


def test_the_page_holds_every_unit_and_connection_of_the_graph(pages, graphs):
    data = page_data(pages["x"])
    G = graphs["base"]
    assert [u["name"] for u in data["units"]] == list(G)
    assert len(data["edges"]) == G.number_of_edges()
    assert {g["key"] for g in data["groups"]} == set(collapse_groups(G))
    for e, (u, v, d) in zip(data["edges"], G.edges(data=True)):
        assert (data["units"][e["from"]]["name"], data["units"][e["to"]]["name"]) == (u, v)
        assert e["text"] == D.edge_label(d)
    unit = data["units"][list(G).index("FL.state.swing")]
    assert unit["loc"] == display_loc(G.nodes["FL.state.swing"]["loc"], HEXAPOD.parent)
    assert re.fullmatch(r"[\w/]+\.yaml:\d+:\d+", unit["loc"])
    assert any(data["statements"][i]["kind"] == "condition" for i, _ in unit.get("statements", []))


def test_the_overlay_changes_are_those_of_nwn_diff(pages, graphs):
    data = page_data(pages["y"])
    diff = graphs["diff"]
    assert data["changes"]["summary"] == diff.summary()
    assert [c["text"] for c in data["changes"]["items"]] == [c.text() for c in diff.changes]
    names = [u["name"] for u in data["units"]]
    marked = {(names[e["from"]], names[e["to"]]) for e in data["edges"] if e.get("mark")}
    assert {c.edge[:2] for c in diff.of("couplings", "added")} <= marked
    H = highlight_graph(graphs["base"], graphs["inverted"], diff, None)
    assert {u["name"] for u in data["units"] if u.get("changed")} == set(focus(H, 0))


def test_the_page_is_below_5_mb_and_fetches_nothing(pages):
    for page in pages.values():
        text = page.read_text(encoding="utf-8")
        assert page.stat().st_size < 5 * 1024 * 1024
        assert not re.search(r"""(?:src|href)\s*=|<link\b|@import|url\(\s*["']?(?!#)""", text), "a fetch in the page"


def test_markup_in_names_stays_text(hostile):
    text = hostile.read_text(encoding="utf-8")
    block = DATA.search(text).group(1)
    outside = text.replace(block, "")
    assert "<" not in block and ">" not in block and "&" not in block
    assert "__pwned" in outside and not re.search(r"<[^>]*__pwned", outside)  # only in escaped text
    assert outside.count("<script") == 3  # the data, the explorer's and the page builder's own
    assert "&lt;img src=x onerror=window.__pwned=5&gt;" in outside  # the circuit's name, escaped in the title
    assert json.loads(block)["units"][0]["label"] == "<img src=y onerror=window.__pwned=8>"


def test_the_policy_allows_only_the_pages_own_script_and_style(hostile):
    text = hostile.read_text(encoding="utf-8")
    policy = html.unescape(re.search(r'http-equiv="Content-Security-Policy" content="([^"]+)"', text).group(1))
    assert "default-src 'none'" in policy and "unsafe" not in policy
    script = re.findall(r"<script>(.*?)</script>", text, re.S)
    style = re.findall(r"<style>(.*?)</style>", text, re.S)
    assert len(script) == 2 and len(style) == 1
    for body, directive in ((script[0], "script-src"), (script[1], "script-src"), (style[0], "style-src")):
        digest = base64.b64encode(hashlib.sha256(body.encode()).digest()).decode()
        sources = next(part for part in policy.split(";") if part.strip().startswith(directive + " "))
        assert f"'sha256-{digest}'" in sources.split()


def test_a_file_nwn_did_not_write_is_not_replaced(tmp_path, hostile):
    mine = tmp_path / "notes.html"
    mine.write_text("<p>my notes</p>")
    r = nwn("explore", tmp_path / "c.yaml", "--out", mine)
    assert r.returncode == 2 and "is not a page of nwn explore" in r.stderr and r.stderr.count("\n") == 1
    assert mine.read_text() == "<p>my notes</p>"
    assert write_explorer(hostile, tmp_path / "c.yaml").path == hostile  # its own page is replaced


def test_the_python_api_writes_the_same_page(tmp_path, hostile):
    import nwn

    page = nwn.explore(tmp_path / "c.yaml", out=tmp_path / "api.html", overlays=[tmp_path / HOSTILE_OVERLAY_NAME])
    assert isinstance(page, nwn.ExplorerPage) and page.path.is_file() and page.bytes == page.path.stat().st_size
    assert (page.units, page.connections, page.changes, page.traces) == (2, 1, 1, 0)
    assert page_data(page.path) == page_data(hostile)


@pytest.mark.parametrize("args, message", [
    (["--run", "/no/such/run"], "not a run directory|no such|does not exist"),
    (["--set", "nope=1"], "no global param 'nope'"),
])
def test_bad_input_is_one_line(tmp_path, args, message):
    r = nwn("explore", *args, "--out", tmp_path / "x.html", cwd=tmp_path)
    assert r.returncode == 2 and re.search(message, r.stderr) and r.stderr.count("\n") == 1, r.stderr


def test_explorer_path_sits_beside_the_page():
    assert explorer_path(Path("a/report.html")) == Path("a/report.circuit.html")


# ----------------------------------------------------------------------------- headless Chromium


@pytest.fixture(scope="module")
def chromium(tmp_path_factory):
    browser_executable()
    with Browser(tmp_path_factory.mktemp("chromium") / "profile") as b:
        yield b


@pytest.fixture()
def browser(chromium):
    """The module's browser with fresh records (each test opens its own page)."""
    chromium.console.clear()
    chromium.requests.clear()
    return chromium


def test_the_browser_sees_messages_errors_and_requests(tmp_path, browser):
    page = tmp_path / "noisy.html"
    page.write_text("<!DOCTYPE html><html><body><img src='http://127.0.0.1:9/x.png'><script>"
                    "console.log('hello'); document.documentElement.dataset.nwnRendered = '1';"
                    " throw new Error('boom');</script></body></html>")
    browser.open(page)
    assert any("hello" in m for m in browser.console) and any("boom" in m for m in browser.console)
    assert "http://127.0.0.1:9/x.png" in browser.requests


def test_the_hexapod_page_opens_clean(pages, browser):
    browser.open(pages["x"])
    assert browser.console == []
    assert browser.requests == [pages["x"].resolve().as_uri()]
    data = page_data(pages["x"])
    assert browser.evaluate("document.querySelectorAll('svg [data-group]').length") == len(data["groups"])
    assert browser.evaluate("document.querySelectorAll('svg [data-unit]').length") == 0  # collapsed at first
    assert browser.evaluate("document.querySelectorAll('svg [data-instance]').length") == len(data["instances"])


def test_collapsed_groups_show_the_summed_weights_of_collapse_groups(pages, graphs, browser):
    browser.open(pages["x"])
    shown = browser.evaluate("[...document.querySelectorAll('line.edge')].map(l => "
                             "[l.dataset.from, l.dataset.to, l.querySelector('title').textContent])")
    H = collapse_groups(graphs["base"])
    expected = {}
    for u, v, d in H.edges(data=True):
        expected.setdefault((u, v), []).append((d.get("gain") if d["kind"] == "injection" else d["weight"],
                                                d["count"]))
    got = {}
    for a, b, title in shown:
        total, count = re.search(r"Σ×?(-?[\d.e+-]+) \((\d+)\)", title).groups()
        got.setdefault((a, b), []).append((float(total), int(count)))
    assert set(got) == set(expected)
    for key, values in expected.items():
        assert sorted(c for _, c in got[key]) == sorted(c for _, c in values), key
        assert sum(t for t, _ in got[key]) == pytest.approx(sum(t for t, _ in values), rel=1e-3), key


def test_search_lists_the_swing_units_of_all_six_legs(pages, graphs, browser):
    browser.open(pages["x"])
    browser.type_into("#search", "swing")
    hits = browser.evaluate("[...document.querySelectorAll('#hits [data-hit]')].map(e => e.dataset.hit)")
    G = graphs["base"]
    expected = [n for n, d in G.nodes(data=True) if "swing" in n.lower() or "swing" in str(d["label"]).lower()]
    assert hits == expected
    legs = list(G.graph["instances"])
    assert all(f"{leg}.state.swing" in hits for leg in legs) and len(legs) == 6
    assert browser.evaluate("document.querySelectorAll('svg .has-hit, svg .unit.hit').length") > 0
    browser.evaluate("document.querySelector('#search').value = ''")
    browser.type_into("#search", "FL.state.swing")
    unit = "document.querySelector('svg [data-unit=\"FL.state.swing\"]')"
    assert "hit" in browser.evaluate(f"{unit}.getAttribute('class')")
    assert browser.console == []


def test_a_recorded_signal_finds_the_units_it_reads(pages, graphs, browser):
    browser.open(pages["x"])
    browser.type_into("#search", "FL.swing")
    hits = browser.evaluate("[...document.querySelectorAll('#hits [data-hit]')].map(e => e.dataset.hit)")
    assert hits == resolve_units(graphs["base"], "FL.swing")  # what nwn diagram --focus FL.swing draws
    browser.click('#hits [data-hit="FL.state.swing"] button')
    assert browser.evaluate("document.querySelector('#details').dataset.unitDetails") == "FL.state.swing"


def test_the_papers_number_finds_a_unit(pages, graphs, browser):
    browser.open(pages["x"])
    ref = graphs["base"].nodes["FL.state.swing"]["ref"]
    browser.type_into("#search", str(ref))
    hits = browser.evaluate("[...document.querySelectorAll('#hits [data-hit]')].map(e => e.dataset.hit)")
    assert "FL.state.swing" in hits
    assert hits == [n for n, d in graphs["base"].nodes(data=True)
                    if d["ref"] == ref or str(ref) in n or str(ref) in str(d["label"])]


def test_clicking_a_unit_lists_its_inputs_with_weights_and_file_lines(pages, graphs, browser):
    browser.open(pages["x"])
    browser.type_into("#search", "FL.state.swing")
    browser.click('#hits [data-hit="FL.state.swing"] button')  # opens its group and centres on it
    browser.evaluate("(() => { const d = document.querySelector('#details'); d.replaceChildren();"
                     " d.dataset.unitDetails = ''; })()")
    browser.click('svg [data-unit="FL.state.swing"]')
    assert browser.evaluate("document.querySelector('#details').dataset.unitDetails") == "FL.state.swing"
    rows = browser.evaluate("[...document.querySelectorAll('#details table.inputs tbody tr')].map(r => "
                            "[...r.cells].map(c => c.querySelector('button') ? c.querySelector('button').textContent"
                            " : c.textContent))")
    G = graphs["base"]
    expected = [[u, D.edge_label(d), d["sign"], display_loc(d["loc"], HEXAPOD.parent)]
                for u, _, d in G.in_edges("FL.state.swing", data=True)]
    assert sorted(rows) == sorted(expected)
    assert browser.console == []


def test_groups_open_and_close_by_click(pages, graphs, browser):
    browser.open(pages["x"])
    members = [n for n, d in graphs["base"].nodes(data=True) if group_key(d["instance"], d["group"]) == "FL.motivation"]
    browser.evaluate("(() => { const g = document.querySelector('[data-group=\"FL.motivation\"] rect');"
                     " const b = g.getBBox(); const s = document.getElementById('canvas');"
                     " s.setAttribute('viewBox', (b.x - 50) + ' ' + (b.y - 50) + ' ' + (b.width + 100) + ' '"
                     " + (b.height + 100)); })()")
    browser.click('svg [data-group="FL.motivation"]')
    units = browser.evaluate("[...document.querySelectorAll('svg [data-unit]')].map(e => e.dataset.unit)")
    assert sorted(units) == sorted(members)
    browser.click('svg [data-group="FL.motivation"] text')
    assert browser.evaluate("document.querySelectorAll('svg [data-unit]').length") == 0


def test_the_inverted_couplings_are_marked(pages, graphs, browser):
    browser.open(pages["y"])
    assert browser.console == []
    marked = browser.evaluate("[...document.querySelectorAll('line[data-mark]')].map(l => "
                              "[l.dataset.from, l.dataset.to, l.dataset.mark])")
    G = graphs["inverted"]

    def group_of(n: str) -> str:
        return group_key(G.nodes[n]["instance"], G.nodes[n]["group"])

    added = graphs["diff"].of("couplings", "added")
    assert added
    for c in added:
        u, v, _ = c.edge
        assert [group_of(u), group_of(v), "added"] in marked, c.text()
    browser.click("#changed-only")
    shown = set(browser.evaluate("[...document.querySelectorAll('svg [data-unit]')].map(e => e.dataset.unit)"))
    H = highlight_graph(graphs["base"], G, graphs["diff"], None)
    assert shown == set(focus(H, 0))
    lines = browser.evaluate("[...document.querySelectorAll('line[data-mark=\"added\"]')].map(l => "
                             "[l.dataset.from, l.dataset.to])")
    assert all([u, v] in lines for u, v, _ in (c.edge for c in added))
    assert browser.console == []


def test_hostile_names_run_no_script_and_show_as_text(hostile, browser):
    browser.open(hostile)
    assert browser.console == []
    assert browser.requests == [hostile.resolve().as_uri()]
    assert browser.evaluate("window.__pwned === undefined")
    assert browser.evaluate("document.querySelectorAll('img, main svg svg, b, i').length") == 0
    assert "<img src=x onerror=window.__pwned=5>" in browser.evaluate("document.querySelector('h1').textContent")
    browser.type_into("#search", "img")
    hits = browser.evaluate("document.querySelector('#hits').textContent")
    assert "<img src=y onerror=window.__pwned=8>" in hits
    browser.click('#hits [data-hit="A.a"] button')
    details = browser.evaluate("document.querySelector('#details').textContent")
    assert "<b onmouseover=window.__pwned=3>doc</b>" in details
    assert browser.evaluate("window.__pwned === undefined") and browser.console == []


def test_a_runs_traces_are_in_the_unit_panels(tmp_path, browser):
    run = tmp_path / "run"
    r = nwn("run", "--body", "frozen", "--duration", "1", "--record", "FL.state.swing", "--out", run, "--quiet")
    assert r.returncode == 0, r.stderr
    page = tmp_path / "t.html"
    r = nwn("explore", "--run", run, "--out", page)
    assert r.returncode == 0 and "traces" in r.stdout, r.stderr
    data = page_data(page)
    traced = {u["name"] for u in data["units"] if "trace" in u}
    G = circuit_graph(HEXAPOD)
    mn = G.graph["recordings"]["signals"]["mn"]["units"]
    assert traced == {"FL.state.swing"} | {f"{leg}.{u}" for leg in G.graph["instances"] for u in mn}
    browser.open(page)
    browser.type_into("#search", "FL.state.swing")
    browser.click('#hits [data-hit="FL.state.swing"] button')
    assert browser.evaluate("document.querySelectorAll('#details svg.trace polyline').length") == 1
    browser.click('#hits [data-hit="FL.state.swing_gate"] button')
    assert "not recorded" in browser.evaluate("document.querySelector('#details').textContent")
    assert browser.console == []


def test_every_construct_of_the_language_renders(tmp_path, browser):
    circuit = write_rich(tmp_path)
    page = write_explorer(tmp_path / "rich.html", circuit, [tmp_path / "o.yaml"], {"gain": 4.0}).path
    data = page_data(page)
    removed = [u["name"] for u in data["units"] if u.get("mark") == "removed"]
    assert removed  # the overlay removes a unit; the page still shows it, marked
    browser.open(page)
    browser.click("#expand-all")
    shown = browser.evaluate("[...document.querySelectorAll('svg [data-unit]')].map(e => [e.dataset.unit, "
                             "e.dataset.mark || null])")
    assert sorted(n for n, _ in shown) == sorted(u["name"] for u in data["units"])
    assert all([n, "removed"] in shown for n in removed)
    for name in ("B.out", "velocity", removed[0]):
        browser.evaluate(f"(() => {{ const s = document.querySelector('#search'); s.value = {json.dumps(name)};"
                         " s.dispatchEvent(new Event('input')); })()")
        browser.click(f'#hits [data-hit="{name}"] button')
        assert browser.evaluate("document.querySelector('#details').dataset.unitDetails") == name
    assert browser.console == []
