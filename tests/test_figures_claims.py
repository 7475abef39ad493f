"""The claim checkers of `nwn figures` on synthetic swing patterns whose answer is known.

Each pattern is built from swing-onset phases per leg (fraction of a cycle) and a swing
duration: a tripod, the two mirror-image tetrapods (D1+D2: HL+MR and ML+FR together; D3+D4:
HR+ML and MR+FL together) and a pentapod wave. The checkers must name the gait, the version,
the hind → middle → front order, locks, burst counts and the turning circle correctly.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.coordination import (
    bursts_per_cycle,
    fit_circle,
    heading_crossing_time,
    increasing,
    lock_to_reference,
    sequence_span,
    spearman,
    stance_onsets,
)
from analysis.gait import classify_gait, swing_onsets
from analysis.tetrapod_version import name_versions, tetrapod_pairings, tetrapod_version
from analysis.topology import Topology
from nwn.figures.walking import chains

LEGS = ("FL", "FR", "ML", "MR", "HL", "HR")
TOPOLOGY = Topology(LEGS, {leg: "left" if leg[1] == "L" else "right" for leg in LEGS},
                    {leg: {"F": "front", "M": "middle", "H": "hind"}[leg[0]] for leg in LEGS},
                    ("left", "right"), ("front", "middle", "hind"))
#: The two mirror versions by name: D1+D2 (HL+MR, ML+FR) and D3+D4 (HR+ML, MR+FL).
VERSIONS = name_versions(tetrapod_pairings(TOPOLOGY))
PERIOD = 4.0
DT = 0.01

#: Swing-onset phase of each leg and the swing duration (fraction of the period).
PATTERNS = {
    "tripod": ({"FL": 0, "MR": 0, "HL": 0, "FR": 0.5, "ML": 0.5, "HR": 0.5}, 0.4),
    "tetrapod D1+D2": ({"HL": 0, "MR": 0, "ML": 1 / 3, "FR": 1 / 3, "FL": 2 / 3, "HR": 2 / 3}, 0.3),
    "tetrapod D3+D4": ({"HR": 0, "ML": 0, "MR": 1 / 3, "FL": 1 / 3, "FR": 2 / 3, "HL": 2 / 3}, 0.3),
    "pentapod": ({"HR": 0, "MR": 1 / 6, "FR": 2 / 6, "HL": 3 / 6, "ML": 4 / 6, "FL": 5 / 6}, 0.15),
}


def pattern(phases: dict[str, float], swing: float, cycles: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Swing [T, 6] and time for ``cycles`` periods; onsets at ``phase`` of every cycle."""
    t = np.arange(int(cycles * PERIOD / DT)) * DT
    out = np.zeros((t.size, len(LEGS)), dtype=bool)
    for i, leg in enumerate(LEGS):
        local = np.mod(t / PERIOD - phases[leg], 1.0)
        out[:, i] = local < swing
    out[0] = False  # no swing in the first sample, so every onset is an edge
    return out, t


def reverse(phases: dict[str, float]) -> dict[str, float]:
    """The same pattern walked with the swing wave running front to back."""
    return {leg: -p for leg, p in phases.items()}


@pytest.mark.parametrize("name, expected", [("tripod", "tripod"), ("tetrapod D1+D2", "tetrapod"),
                                            ("tetrapod D3+D4", "tetrapod"), ("pentapod", "pentapod")])
def test_gait_class_of_each_pattern(name, expected):
    swing, _ = pattern(*PATTERNS[name])
    assert classify_gait(swing, TOPOLOGY).name == expected


@pytest.mark.parametrize("name, version", [("tetrapod D1+D2", "D1+D2"), ("tetrapod D3+D4", "D3+D4"),
                                           ("pentapod", "none"), ("tripod", "both")])
def test_tetrapod_version_names_the_pattern(name, version):
    """The version Fig 4's claim reads (a tripod satisfies both versions' pairs, a pentapod neither)."""
    swing, _ = pattern(*PATTERNS[name])
    assert tetrapod_version(swing, LEGS, VERSIONS).version == version


def test_chains_run_hind_to_front():
    assert sorted(chains(TOPOLOGY)) == [("HL", "ML", "FL"), ("HR", "MR", "FR")]


@pytest.mark.parametrize("name", list(PATTERNS))
def test_sequence_span_hind_middle_front(name):
    phases, swing_frac = PATTERNS[name]
    swing, t = pattern(phases, swing_frac)
    onsets = dict(zip(LEGS, swing_onsets(swing, t), strict=True))
    spans = [sequence_span([onsets[leg] for leg in chain]) for chain in chains(TOPOLOGY)]
    expected = {"tripod": 1.0, "tetrapod D1+D2": 2 / 3, "tetrapod D3+D4": 2 / 3, "pentapod": 1 / 3}[name]
    assert spans == pytest.approx([expected, expected], abs=0.01)
    if name != "tripod":  # the reversed wave runs front to back: one pass wraps past a cycle
        swing, t = pattern(reverse(phases), swing_frac)
        onsets = dict(zip(LEGS, swing_onsets(swing, t), strict=True))
        assert all(sequence_span([onsets[leg] for leg in c]) > 1.1 for c in chains(TOPOLOGY))


def test_lock_to_stance_of_a_tetrapod():
    """D1+D2: HL starts its swing a third of a period after FL touches down (FL swings 0.3)."""
    swing, t = pattern(*PATTERNS["tetrapod D1+D2"])
    ref = stance_onsets(swing[:, LEGS.index("FL")], t)
    onsets = dict(zip(LEGS, swing_onsets(swing, t), strict=True))
    hl = lock_to_reference(ref, onsets["HL"])
    assert hl.phase == pytest.approx(1 / 3 - 0.3, abs=0.01)
    assert hl.period_ratio == pytest.approx(1.0, abs=1e-2)
    assert hl.in_phase(0.15, 0.1)
    fr = lock_to_reference(ref, onsets["FR"])  # a third of a cycle later: not in phase
    assert not fr.in_phase(0.15, 0.1)


def test_bursts_per_cycle():
    swing, t = pattern(*PATTERNS["tripod"])
    ref = swing_onsets(swing, t)[0]
    twice = np.mod(t / (PERIOD / 2), 1.0) < 0.2
    assert bursts_per_cycle(ref, twice, t) == pytest.approx(2.0, abs=0.2)
    assert bursts_per_cycle(ref, swing[:, 1], t) == pytest.approx(1.0, abs=0.2)


def test_fit_circle_and_heading():
    angle = np.linspace(0, np.pi / 2, 200)
    xy = np.column_stack([1.5 + 0.8 * np.cos(angle), -2.0 + 0.8 * np.sin(angle)])
    fit = fit_circle(xy)
    assert (fit.cx, fit.cy, fit.radius) == pytest.approx((1.5, -2.0, 0.8), abs=1e-9)
    t = np.linspace(0, 60, 601)
    yaw = np.mod(-np.deg2rad(3.0) * t + np.pi, 2 * np.pi) - np.pi  # a right turn of 3 deg/s, wrapped
    assert heading_crossing_time(t, yaw, np.pi / 2) == pytest.approx(30.0, abs=0.11)
    assert np.isnan(heading_crossing_time(t[:100], yaw[:100], np.pi / 2))


def test_rank_checks():
    assert spearman([1, 2, 3, 4], [0.1, 0.5, 0.4, 2.0]) == pytest.approx(0.8)
    assert increasing([0.01, 0.02, 0.05]) and not increasing([0.01, 0.03, 0.02])
    assert np.isnan(spearman([1, 2], [3, 4]))
