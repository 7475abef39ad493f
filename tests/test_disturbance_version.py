"""Naming the mirror-image tetrapod versions (D1+D2, D3+D4) on synthetic swing patterns,
and drawing the attractor map from records."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from test_analysis import DT, LEGS, TETRAPOD, TOPOLOGY, TRIPOD, WAVE, periodic_swing, walking_arrays, write_run

from analysis import analyze
from analysis.attractor_plot import load_attractor_records, plot_attractor_map
from analysis.tetrapod_version import (
    BOTH,
    NONE,
    name_versions,
    tetrapod_pairings,
    tetrapod_version,
    version_report,
    version_timeline,
)
from nwn.cli.analyze import format_table
from nwn.figures.attractors import outcome

#: The mirror image of test_analysis.TETRAPOD: HR+ML, MR+FL (and FR+HL) swing together.
MIRROR = {"HR": 0.0, "ML": 0.0, "MR": 0.3, "FL": 0.3, "FR": 0.6, "HL": 0.6}
PAIRINGS = tetrapod_pairings(TOPOLOGY)
VERSIONS = name_versions(PAIRINGS)


def test_versions_are_numbered_like_the_paper_dummies() -> None:
    """From the hexapod topology (sides left, right; segments front to back) the paper's D1..D4."""
    assert VERSIONS == {"D1+D2": (("HL", "MR"), ("ML", "FR")), "D3+D4": (("HR", "ML"), ("MR", "FL"))}
    assert list(name_versions([[("A", "B")], [("C", "D"), ("E", "F")]])) == ["D1", "D2+D3"]


@pytest.mark.parametrize(("pattern", "period", "swing_s", "expected"), [
    (TETRAPOD, 0.9, 0.3, "D1+D2"), (MIRROR, 0.9, 0.3, "D3+D4"), (TRIPOD, 1.0, 0.5, BOTH), (WAVE, 1.2, 0.2, NONE)])
def test_version_of_ideal_patterns(pattern: dict[str, float], period: float, swing_s: float, expected: str) -> None:
    """Tetrapod and mirror tetrapod by name; a tripod has every diagonal pair, a wave gait none."""
    swing = periodic_swing(1800, period, swing_s, pattern)
    call = tetrapod_version(swing, LEGS, VERSIONS)
    assert call.version == expected
    if expected in VERSIONS:
        other = next(name for name in VERSIONS if name != expected)
        assert call.scores[expected] == pytest.approx(1.0)
        assert call.scores[other] == pytest.approx(0.0)


def test_pairs_are_arguments_not_a_table() -> None:
    """Any leg names and pairs work; legs the pairs do not name are ignored."""
    swing = periodic_swing(1800, 0.9, 0.3, TETRAPOD)
    renamed = tuple(f"leg{i}" for i in range(len(LEGS)))
    versions = name_versions([[("leg4", "leg3")], [("leg5", "leg2")]])   # HL+MR vs HR+ML
    assert tetrapod_version(swing, renamed, versions).version == "D1"
    missing = tetrapod_version(swing, LEGS, name_versions([[("HL", "XX")]]))
    assert missing.version == NONE and np.isnan(missing.scores["D1"])


def test_switch_from_one_version_to_its_mirror() -> None:
    n = 5400
    swing = np.concatenate([periodic_swing(n // 2, 0.9, 0.3, TETRAPOD), periodic_swing(n // 2, 0.9, 0.3, MIRROR)])
    t = np.arange(n) * DT
    timeline = version_timeline(swing, t, LEGS, VERSIONS, cycles=2)
    assert timeline[0]["version"] == "D1+D2" and timeline[-1]["version"] == "D3+D4"
    assert all(b["t_start"] == pytest.approx(a["t_end"]) for a, b in zip(timeline, timeline[1:]))
    report = version_report(swing, t, LEGS, PAIRINGS, cycles=2)
    assert report["final"] == "D3+D4"
    assert [(s["from"], s["to"]) for s in report["switches"]] == [("D1+D2", "D3+D4")]
    assert abs(report["switches"][0]["t"] - n // 2 * DT) <= 2 * 0.9 * 1.5   # within one stretch
    assert report["pairs"] == {"D1+D2": ["HL+MR", "ML+FR"], "D3+D4": ["HR+ML", "MR+FL"]}


def test_summary_and_table_name_the_version(tmp_path: Path) -> None:
    path = write_run(tmp_path / "m", walking_arrays(periodic_swing(3000, 0.9, 0.3, MIRROR)))
    summary = analyze(path, quiet=True)
    version = summary["gait"]["tetrapod_version"]
    assert version["version"] == "D3+D4" and version["final"] == "D3+D4" and version["switches"] == []
    stored = json.loads((path / "summary.json").read_text())
    assert stored["gait"]["tetrapod_version"]["version"] == "D3+D4"
    assert "tetrapod version D3+D4" in format_table(summary)


def test_outcome_names() -> None:
    names = list(VERSIONS)
    assert outcome("D1+D2", "D1+D2", names) == "kept"
    assert outcome("D3+D4", "D1+D2", names) == "switched"
    assert outcome(NONE, "D1+D2", names) == "undecided"


def test_attractor_map_is_drawn_from_records(tmp_path: Path) -> None:
    records = [{"velocity": v, "leg": leg, "onset": o, "duration": d, "held_at": None if d > 5 else o + 1.0,
                "outcome": "switched" if leg == "ML" and d == 4 else "kept"}
               for v in (15, 20) for leg in ("ML", "MR") for o in (8, 14) for d in (1, 4, 7)]
    (tmp_path / "attractors.json").write_text(json.dumps({"records": records, "baseline": {"15": "D1+D2"}}))
    loaded = load_attractor_records(tmp_path)
    files = plot_attractor_map(loaded["records"], tmp_path / "attractors", baseline=loaded["baseline"],
                               leg_order=TOPOLOGY.plot_order())
    assert [f.suffix for f in files] == [".png", ".svg"]
    assert all(f.stat().st_size > 1000 for f in files)
    with pytest.raises(ValueError, match="no disturbed runs"):
        plot_attractor_map([], tmp_path / "empty")
