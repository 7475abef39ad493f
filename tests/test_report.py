"""``nwn report`` and ``nwn run --report`` on real short runs, and the pages in headless Chromium.

The browser tests need Chromium (``chromium`` on PATH; ``.ci/run`` installs it in CI) and
skip with the reason when it is missing.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from nwn_testing import load

from nwn.report import html

MAX_PAGE_BYTES = 3 * 1024 * 1024
#: Attributes that would make a page fetch something (matplotlib's xmlns URLs are names, not fetches).
FETCHING = re.compile(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//|<link\b|@import|url\(\s*["']?https?:""", re.I)


def nwn(*args, cwd: Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


def ok(result: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert result.returncode == 0, result.stdout + result.stderr
    return result


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """A short walk written with ``nwn run --report``, a short frozen-body run and a two-run sweep."""
    root = tmp_path_factory.mktemp("report")
    walk, frozen, sweep = root / "walk", root / "frozen", root / "sweep"
    ok(nwn("run", "--velocity", "30", "--duration", "4", "--out", walk, "--quiet", "--report"))
    ok(nwn("run", "--experiment", "knebel_all", "--duration", "3", "--out", frozen, "--quiet"))
    ok(nwn("sweep", "--velocity", "30", "--param", "R3i=1,0.5", "--duration", "3", "--out", sweep, "--quiet"))
    return {"walk": walk, "frozen": frozen, "sweep": sweep}


def assert_self_contained(page: Path) -> str:
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and text.rstrip().endswith("</html>")
    assert not FETCHING.search(text), FETCHING.search(text).group(0)
    assert page.stat().st_size < MAX_PAGE_BYTES
    return text


# ----------------------------------------------------------------------------- pages


def test_run_report_flag_writes_a_walking_page(runs):
    import json

    page = runs["walk"] / "report.html"
    text = assert_self_contained(page)
    manifest = json.loads((runs["walk"] / "manifest.json").read_text())
    assert manifest["circuit"]["hash"] in text
    for heading in ("Footfall", "Gait", "Phases over time", "Body", "Leg FL", "Circuit of FL"):
        assert f">{heading}</h2>" in text, heading
    assert "Motor-neuron bursts" not in text
    assert text.count("<svg") >= 3 and "data:image/png;base64," in text
    explorer = runs["walk"] / "report.circuit.html"
    assert '<a href="report.circuit.html">open the circuit explorer</a>' in text
    page = explorer.read_text(encoding="utf-8")
    assert 'id="nwn-explorer-data"' in page and '"trace":{' in page


def test_report_of_another_leg_to_another_file(runs, tmp_path):
    out = tmp_path / "hr.html"
    r = ok(nwn("report", runs["walk"], "--leg", "HR", "--out", out))
    assert str(out) in r.stdout
    text = assert_self_contained(out)
    assert ">Leg HR</h2>" in text and ">Circuit of HR</h2>" in text


def test_frozen_run_shows_motor_neuron_bursts_and_the_overlay_changes(runs):
    ok(nwn("report", runs["frozen"]))
    text = assert_self_contained(runs["frozen"] / "report.html")
    assert ">Motor-neuron bursts</h2>" in text and ">Burst phases over time</h2>" in text
    assert ">Footfall</h2>" not in text and ">Body</h2>" not in text
    assert "knebel_all.yaml" in text
    assert re.search(r"params: \d+ changed", text), "the overlay's changes are summarised"
    assert "changed orange" in text  # the leg diagram marks what the overlay changes


def test_sweep_report_has_the_table_and_one_small_multiple_per_run(runs):
    ok(nwn("report", runs["sweep"] / "00_R3i=1"))
    ok(nwn("report", runs["sweep"]))
    text = assert_self_contained(runs["sweep"] / "report.html")
    assert ">Sweep</h2>" in text and "R3i" in text
    grid = text[text.index('<div class="grid"'):]
    assert grid.count("<svg") == 2
    assert all(f"{name}: swing" in text for name in ("00_R3i=1", "01_R3i=0.5"))
    assert '<a href="00_R3i=1/report.html">' in text and "01_R3i=0.5/report.html" not in text


def test_a_video_in_the_run_directory_is_linked_by_relative_path(runs, tmp_path):
    video = runs["walk"] / "walk.mp4"
    video.write_bytes(b"\x00\x00\x00\x18ftypmp42")  # only its name and place matter to the page
    try:
        ok(nwn("report", runs["walk"], "--out", tmp_path / "page.html"))
        text = (tmp_path / "page.html").read_text()
        rel = Path(os.path.relpath(video, tmp_path)).as_posix()
        assert f'<video controls preload="metadata" src="{rel}"' in text
    finally:
        video.unlink()


@pytest.mark.parametrize("args, message", [
    (["/no/such/run"], "is not a run directory"),
    (["{empty}"], "no manifest.json"),
    (["{walk}", "--leg", "XX"], "--leg XX: not a leg of this run"),
])
def test_bad_inputs_are_one_line_errors(runs, tmp_path, args, message):
    (tmp_path / "empty").mkdir()
    argv = [a.format(empty=tmp_path / "empty", walk=runs["walk"]) for a in args]
    r = nwn("report", *argv, "--out", tmp_path / "x.html")
    assert r.returncode == 2 and message in r.stderr and r.stderr.count("\n") == 1, r.stderr


# ----------------------------------------------------------------------------- the page module


def test_html_escapes_text_and_marks_claims():
    doc = html.page("a <b>", html.claims_table([{"claim": "x < y", "holds": True}, {"claim": "z", "holds": False},
                                                {"claim": "w", "holds": None}]))
    assert "<title>a &lt;b&gt;</title>" in doc and "x &lt; y" in doc
    assert [m for m in re.findall(r'<tr class="(\w+)">', doc)] == ["true", "false", "unknown"]
    table = html.table([{"n": 1.23456789, "s": None, "b": True}])
    assert "1.235" in table and "—" in table and "yes" in table


def test_inline_svgs_of_one_page_have_distinct_ids():
    fig = Figure(figsize=(3, 2))
    fig.add_subplot().plot(np.arange(5))
    first, second = html.figure_svg(fig), html.figure_svg(fig)
    ids = [set(re.findall(r'id="([^"]+)"', s)) for s in (first, second)]
    assert ids[0] and not ids[0] & ids[1]


# ----------------------------------------------------------------------------- headless Chromium


def test_the_browser_check_sees_script_errors(tmp_path):
    bad = tmp_path / "bad.html"
    bad.write_text(html.page("broken", [], scripts=[html.Script("throw new Error('boom');")]))
    _, console, dom = load(bad, tmp_path / "bad.png", height=400)
    assert any("boom" in line for line in console)
    assert 'data-nwn-rendered="1"' in dom  # the page's own marker script still ran


@pytest.mark.parametrize("name", ["walk", "frozen", "sweep"])
def test_pages_render_in_headless_chromium(runs, tmp_path, name):
    page = runs[name] / "report.html"
    if not page.exists():
        ok(nwn("report", runs[name]))
    pixels, console, dom = load(page, tmp_path / f"{name}.png")
    assert console == [], console
    assert 'data-nwn-rendered="1"' in dom, "the page's script did not run"
    assert pixels.shape[1] == 1280 and pixels.std() > 0.05, "blank screenshot"
    dark = (pixels.mean(axis=2) < 0.5).mean()
    assert 0.005 < dark < 0.5, f"{dark:.3f} of the pixels are dark: not a page of text and plots"
