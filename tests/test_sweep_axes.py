"""Sweep axes: parsing of velocities, seeds and overlay sets, the grid and the run names."""

from __future__ import annotations

from pathlib import Path

import pytest

from nwn.sweep.axes import Axes, parse_overlay_set, parse_param, parse_seeds, parse_velocities, points
from nwn_dsl.errors import CircuitError


def test_parse_seeds() -> None:
    assert parse_seeds("0-3") == (0, 1, 2, 3)
    assert parse_seeds("1,5,9") == (1, 5, 9)
    assert parse_seeds("0-1, 7") == (0, 1, 7)
    assert parse_seeds(None) is None


@pytest.mark.parametrize("text", ["3-1", "a", "1,1", "0-2,2", "-1", ""])
def test_parse_seeds_rejects(text: str) -> None:
    with pytest.raises(CircuitError):
        parse_seeds(text)


def test_parse_velocities_list_is_an_axis_single_value_and_schedule_are_not() -> None:
    assert parse_velocities("50,40,30") == (50.0, 40.0, 30.0)
    assert parse_velocities("30") is None
    assert parse_velocities("0:0,2:30") is None
    with pytest.raises(CircuitError, match="repeated"):
        parse_velocities("30,30")


def test_parse_overlay_set(tmp_path: Path) -> None:
    a = tmp_path / "a.yaml"
    a.write_text("nwn: 1\n")
    assert parse_overlay_set(f"{a},none") == (a, None)
    with pytest.raises(CircuitError, match="does not exist"):
        parse_overlay_set(f"{tmp_path / 'missing.yaml'}")
    with pytest.raises(CircuitError, match="share the name"):
        parse_overlay_set(f"{a},{a}")


def test_points_span_the_grid_in_axis_order_and_name_every_run(tmp_path: Path) -> None:
    a = tmp_path / "hyp.yaml"
    axes = Axes(params=(parse_param("R5ch=0.1,0.3"),), velocities=(50.0, 30.0), seeds=(0, 1), overlays=(None, a))
    pts = points(axes)
    assert len(pts) == 2 * 2 * 2 * 2
    assert pts[0].name == "00_ov=none_v=50_R5ch=0.1_seed=0"
    assert pts[1].name == "01_ov=none_v=50_R5ch=0.1_seed=1"
    assert pts[-1].name == "15_ov=hyp_v=30_R5ch=0.3_seed=1"
    assert len({p.name for p in pts}) == len(pts)
    assert pts[-1].row(axes) == {"overlay": "hyp", "velocity": 30.0, "R5ch": 0.3, "seed": 1}
    assert axes.columns() == ["overlay", "velocity", "R5ch", "seed"]


def test_seeds_alone_are_a_sweep_and_wide_sweeps_get_wider_indices() -> None:
    pts = points(Axes(seeds=tuple(range(120))))
    assert pts[0].name == "000_seed=0" and pts[-1].name == "119_seed=119"
    with pytest.raises(CircuitError, match="nothing to sweep"):
        Axes()
