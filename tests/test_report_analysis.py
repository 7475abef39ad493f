"""The report's analysis pieces on synthetic step patterns whose phases and gait are known."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.events import cycle_phase_series, cycle_phases
from analysis.report_plots import body_figure, leg_traces_figure, phase_series_figure, small_bars
from analysis.timeline import gait_windows, pair_phase_series
from analysis.topology import Topology

LEGS = ("FL", "FR", "ML", "MR", "HL", "HR")
TOPOLOGY = Topology(LEGS, {leg: "left" if leg.endswith("L") else "right" for leg in LEGS},
                    {leg: {"F": "front", "M": "middle", "H": "hind"}[leg[0]] for leg in LEGS},
                    ("left", "right"), ("front", "middle", "hind"))
DT = 0.01


def tripod(duration: float = 12.0, period: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Swing [T, 6]: {FL, MR, HL} swing in the first half of each cycle, the others in the second."""
    t = np.arange(0, duration, DT)
    first = (t % period) < period / 2 - DT
    second = ((t + period / 2) % period) < period / 2 - DT
    group = {"FL": first, "MR": first, "HL": first, "FR": second, "ML": second, "HR": second}
    return t, np.stack([group[leg] for leg in LEGS], axis=1)


def test_cycle_phase_series_gives_the_cycle_start_and_the_phase():
    times, phases = cycle_phase_series(np.array([0.0, 1.0, 2.0, 3.0]), np.array([0.25, 1.5, 2.75]))
    assert times.tolist() == [0.0, 1.0, 2.0]
    assert phases.tolist() == pytest.approx([0.25, 0.5, 0.75])
    assert cycle_phases(np.array([0.0, 1.0, 2.0, 3.0]), np.array([0.25, 1.5, 2.75])).tolist() == \
        pytest.approx([0.25, 0.5, 0.75])


def test_pair_phases_of_a_tripod_are_half_a_cycle():
    t, swing = tripod()
    series = pair_phase_series(swing, t, LEGS, [("FR", "FL"), ("ML", "FL"), ("HL", "FL"), ("XX", "FL")])
    assert set(series) == {"FR/FL", "ML/FL", "HL/FL"}
    for key in ("FR/FL", "ML/FL"):
        times, phases = series[key]
        assert len(times) == len(phases) >= 10
        assert phases == pytest.approx(0.5, abs=DT)
    assert series["HL/FL"][1] == pytest.approx(0.0, abs=DT)


def test_gait_windows_follow_a_change_of_pattern():
    t, swing = tripod(duration=20.0)
    # from 10 s on, only one leg swings at a time: a wave gait
    later = t >= 10.0
    wave = np.zeros_like(swing)
    for i in range(len(LEGS)):
        wave[:, i] = ((t - i / 6) % 1.0) < 1 / 6 - DT
    swing[later] = wave[later]
    windows = gait_windows(swing, t, TOPOLOGY, window=5.0)
    assert [w["t_start"] for w in windows] == [0.0, 5.0, 10.0, 15.0]
    assert [w["gait_class"] for w in windows] == ["tripod", "tripod", "pentapod", "pentapod"]
    assert [w["max_in_swing"] for w in windows] == [3, 3, 1, 1]


def test_a_short_last_window_joins_the_one_before():
    t, swing = tripod(duration=12.0)
    windows = gait_windows(swing, t, TOPOLOGY, window=5.0)
    assert [(w["t_start"], round(w["t_end"], 6)) for w in windows] == [(0.0, 5.0), (5.0, 12.0)]
    with pytest.raises(ValueError, match="window must be positive"):
        gait_windows(swing, t, TOPOLOGY, window=0)


def test_report_figures_have_their_panels():
    t, swing = tripod()
    groups = {"contralateral": pair_phase_series(swing, t, LEGS, [("FR", "FL")]), "ipsilateral": {}}
    assert len(phase_series_figure(groups, (0.0, 12.0), 3.0).axes) == 2
    pos = np.stack([0.01 * t, np.zeros_like(t), np.full_like(t, 0.2)], axis=1)
    assert len(body_figure(t, pos, np.zeros_like(pos)).axes) == 4
    assert len(body_figure(t, pos).axes) == 2
    angles, mn = np.zeros((t.size, 3)), np.zeros((t.size, 6))
    assert len(leg_traces_figure(t, angles, ("a", "b", "c"), mn, tuple("123456"), "FL", swing[:, 0]).axes) == 2
    assert len(leg_traces_figure(t, None, (), mn, tuple("123456"), "FL").axes) == 1
    assert small_bars(t, swing, LEGS, "x").get_size_inches().tolist() == [4.0, 1.9]
