"""The attractor map as a picture: which disturbances switch the walk's tetrapod version.

One panel per velocity; a row per disturbed leg, a column per disturbance duration, and in
each cell one square per onset time, coloured by the outcome of that run: the version was
kept, switched to its mirror image, or left undecided (no single version in the last
cycles). A cross marks a run in which the disturbance never took hold (the leg made no
qualifying swing after the onset). Reads only the records, so it can redraw a stored map
(``attractors.json`` of ``nwn.figures.attractors.run_map``, whose ``leg_order`` gives the rows).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from .plots import save_figure

__all__ = ["OUTCOME_COLOURS", "load_attractor_records", "plot_attractor_map"]

#: Fill colour of each outcome.
OUTCOME_COLOURS: dict[str, str] = {"kept": "0.82", "switched": "black", "undecided": "#d9a441"}


def load_attractor_records(path: str | Path) -> dict[str, Any]:
    """Read ``attractors.json`` of an attractor-map run.

    Parameters
    ----------
    path : str or pathlib.Path
        The file, or the folder holding it.

    Returns
    -------
    dict
        The records as written by :mod:`nwn.figures.attractors`.

    Raises
    ------
    OSError
        The file does not exist or cannot be read.
    ValueError
        It is not JSON.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "attractors.json"
    return json.loads(path.read_text(encoding="utf-8"))


def _sorted_unique(values) -> list:
    return sorted({v for v in values if v is not None})


def _leg_rows(legs: Sequence[str], order: Sequence[str] | None) -> list[str]:
    present = list(dict.fromkeys(legs))
    known = [leg for leg in (order or ()) if leg in present]
    return known + [leg for leg in present if leg not in known]


def plot_attractor_map(
    records: Sequence[dict[str, Any]],
    path_stem: str | Path,
    baseline: dict[str, str] | None = None,
    leg_order: Sequence[str] | None = None,
    title: str = "Swing prolongation: does the tetrapod version switch?",
) -> list[Path]:
    """Draw the map of ``records`` and write ``<path_stem>.png`` and ``.svg``.

    Parameters
    ----------
    records
        One dict per disturbed run with ``velocity``, ``leg``, ``onset``, ``duration``,
        ``outcome`` (``kept``, ``switched`` or ``undecided``) and ``held_at`` (None when the
        disturbance never took hold).
    path_stem
        Output path without suffix, e.g. ``DIR/attractors``.
    baseline
        Velocity (as ``f"{v:g}"``) → the undisturbed run's version, shown in panel titles.
    leg_order
        Rows from the top, e.g. the run topology's footfall order (``Topology.plot_order``);
        legs it does not name follow in the order of the records.
    title
        Figure title.

    Returns
    -------
    list of Path
        The written files.
    """
    velocities = _sorted_unique(r["velocity"] for r in records)
    legs = _leg_rows([r["leg"] for r in records], leg_order)
    durations = _sorted_unique(r["duration"] for r in records)
    if not (velocities and legs and durations):
        raise ValueError("no disturbed runs to draw")
    by_key = {(r["velocity"], r["leg"], r["onset"], r["duration"]): r for r in records}
    n = len(velocities)
    fig = Figure(figsize=(3.0 + 2.6 * n, 1.2 + 0.42 * len(legs)), dpi=120)
    axes = fig.subplots(1, n, squeeze=False)[0]
    for ax, velocity in zip(axes, velocities, strict=True):
        onsets = _sorted_unique(r["onset"] for r in records if r["velocity"] == velocity)
        width = 1.0 / len(onsets)
        for row, leg in enumerate(legs):
            for col, duration in enumerate(durations):
                for k, onset in enumerate(onsets):
                    rec = by_key.get((velocity, leg, onset, duration))
                    if rec is None:
                        continue
                    x = col - 0.45 + 0.9 * k * width
                    colour = OUTCOME_COLOURS.get(rec["outcome"], "white")
                    ax.add_patch(Rectangle((x, row - 0.4), 0.9 * width * 0.92, 0.8, facecolor=colour,
                                           edgecolor="0.4", linewidth=0.5))
                    if rec.get("held_at") is None:
                        ax.plot([x + 0.45 * width * 0.92], [row], marker="x", color="#b22222", markersize=5)
        ax.set_xlim(-0.6, len(durations) - 0.4)
        ax.set_ylim(len(legs) - 0.5, -0.5)
        ax.set_xticks(range(len(durations)), [f"{d:g}" for d in durations])
        ax.set_yticks(range(len(legs)), legs)
        ax.set_xlabel("prolonged by (s)")
        label = f"{velocity:g} mV, first swing after {' / '.join(f'{o:g}' for o in onsets)} s"
        if baseline and f"{velocity:g}" in baseline:
            label += f"\nundisturbed: {baseline[f'{velocity:g}']}"
        ax.set_title(label, fontsize=9)
        for side in ("top", "right"):
            ax.spines[side].set_visible(False)
    axes[0].set_ylabel("disturbed leg")
    handles = [Patch(facecolor=c, edgecolor="0.4", label=name) for name, c in OUTCOME_COLOURS.items()]
    handles.append(Patch(facecolor="white", edgecolor="0.4", label="x: never took hold"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False, fontsize=8,
               title="version in the last cycles; one square per onset, in the order of the title",
               title_fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.12, 1, 0.95))
    return save_figure(fig, path_stem)
