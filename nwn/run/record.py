"""A run directory as a record for notebooks and scripts: :class:`Run`.

Everything a run produced is in its folder; this record reads it on first use and keeps it:
the manifest (typed, verified), the summary, the trace as an :class:`xarray.Dataset` with named
dimensions, a per-leg table for pandas, and the footfall plot. A run made into a temporary
folder (``nwn.run(out=None)``) keeps that folder as long as the record lives.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from analysis.manifest import Manifest
from analysis.run_dir import SUMMARY_NAME, RunDirectoryError, load_run, read_run_file
from nwn.errors import UsageError
from nwn_dsl.errors import Location

__all__ = ["Run", "load_run_record"]

_HERE = Location("nwn")
#: Trace arrays with a leg axis and a third axis, and the name of that axis.
_THIRD_AXIS = {"joint_pos": "joint", "motor_pos": "joint", "cmd_vel": "joint", "mn": "channel"}
#: Body arrays [time, 3] and the labels of their axis.
_BODY_AXES = {"body_pos": ("axis", ("x", "y", "z")), "body_rpy": ("angle", ("roll", "pitch", "yaw"))}


@dataclass(frozen=True, eq=False)
class Run:
    """One run directory: its manifest, summary and trace, read on first use.

    Attributes
    ----------
    path : Path
        The run directory.
    manifest : analysis.manifest.Manifest
        What was run, with what, on which legs (verified: every file of the run is as written).
    summary : dict
        The metrics of ``summary.json`` (gait, body, deafferented bursts, the analysis window).
    trace : xarray.Dataset
        The control-rate arrays with dimensions ``time``, ``leg``, ``joint``, ``channel`` (and
        ``unit`` for recorded units, ``axis``/``angle`` for the body's position and attitude).
    data : analysis.run_dir.Run
        The arrays as numpy, for the functions of :mod:`analysis`.

    Examples
    --------
    >>> import nwn
    >>> run = nwn.load_run("tests/data/walk_small")
    >>> run.manifest.body.kind, run.trace["swing"].dims
    ('hector', ('time', 'leg'))
    >>> run.to_dataframe().loc["FL", ["side", "segment"]].tolist()
    ['left', 'front']
    """

    path: Path
    _summary: dict[str, Any] | None = field(default=None, repr=False)
    _folder: Any = field(default=None, repr=False)

    @cached_property
    def data(self):
        """The run's arrays, loaded and verified (:func:`analysis.run_dir.load_run`)."""
        return load_run(self.path)

    @property
    def manifest(self) -> Manifest:
        return self.data.manifest

    @cached_property
    def summary(self) -> dict[str, Any]:
        if self._summary is not None:
            return self._summary
        try:
            return json.loads(read_run_file(self.path, SUMMARY_NAME, self.manifest))
        except ValueError as exc:
            raise RunDirectoryError(f"{self.path}: unreadable {SUMMARY_NAME} ({exc})") from None

    @cached_property
    def trace(self):
        """The trace as an :class:`xarray.Dataset` with named dimensions (needs xarray)."""
        import xarray as xr

        run = self.data
        topology = run.topology
        coords: dict[str, Any] = {"time": ("time", run.t), "leg": ("leg", list(run.legs))}
        if topology.joint_names:
            coords["joint"] = ("joint", list(topology.joint_names))
        if topology.mn_channels:
            coords["channel"] = ("channel", list(topology.mn_channels))
        variables: dict[str, Any] = {}
        for name, values in run.arrays.items():
            if name == "units":
                coords["unit"] = ("unit", list(run.unit_names))
                variables[name] = (("time", "unit"), values)
            elif name in _BODY_AXES:
                axis, labels = _BODY_AXES[name]
                coords[axis] = (axis, list(labels[: values.shape[1]]))
                variables[name] = (("time", axis), values)
            elif values.ndim == 2:
                variables[name] = (("time", "leg"), values)
            elif values.ndim == 3:
                variables[name] = (("time", "leg", _THIRD_AXIS.get(name, f"{name}_axis")), values)
        attrs = {"run": str(self.path), "experiment": self.manifest.experiment or "",
                 "circuit": self.manifest.circuit.name, "circuit_hash": self.manifest.circuit_hash,
                 "seed": -1 if self.manifest.seed is None else self.manifest.seed}
        return xr.Dataset(variables, coords=coords, attrs=attrs)

    def to_dataframe(self):
        """One row per leg: side, segment and the per-leg metrics of the summary (pandas).

        A walking run gives the gait metrics (steps, period, swing, stance, duty factor, phase
        relative to the reference leg); a frozen run the burst metrics of its motor neurons.
        """
        import pandas as pd

        topology = self.data.topology
        gait = self.summary.get("gait") or {}
        deafferented = self.summary.get("deafferented") or {}
        rows = []
        for leg in self.data.legs:
            row: dict[str, Any] = {"leg": leg, "side": topology.side[leg], "segment": topology.segment[leg]}
            if leg in (gait.get("legs") or {}):
                row.update(gait["legs"][leg])
                row["phase"] = (gait.get("phase") or {}).get(leg)
            elif leg in (deafferented.get("legs") or {}):
                legs = deafferented["legs"][leg]
                for channel, stats in legs.items():
                    if isinstance(stats, dict):
                        row.update({f"{channel}_{k}": v for k, v in stats.items() if not isinstance(v, (list, dict))})
                    elif not isinstance(stats, list):
                        row[channel] = stats
            rows.append(row)
        return pd.DataFrame(rows).set_index("leg")

    def plot_footfall(self, ax=None):
        """Draw the footfall (swing phases per leg; motor-neuron bursts for a frozen body) on ``ax``.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new pyplot figure when None.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from analysis.deafferented import activity
        from analysis.plots import draw_bars

        run = self.data
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(10, 0.35 * len(run.legs) + 1.2))
        mark = (self.summary.get("window") or {}).get("t_start")
        swing = run.get("swing")
        if swing is not None and swing.any():
            draw_bars(ax, run.t, swing, run.legs, "swing (black)", t_mark=mark, row_order=run.topology.plot_order())
        elif run.get("mn") is not None:
            channel = (self.summary.get("deafferented") or {}).get("phase_channel") or run.mn_channels[0]
            active = activity(run.get("mn"))[:, :, run.channel_index(channel)]
            draw_bars(ax, run.t, active, run.legs, f"{channel} motor neurons active (black)", t_mark=mark,
                      row_order=run.topology.plot_order())
        else:
            raise UsageError(f"{self.path}: the run recorded neither swing phases nor motor neurons", _HERE)
        return ax

    def _repr_html_(self) -> str:
        from nwn.report.pages import run_header

        return str(run_header(self.data, self.summary))

    def __repr__(self) -> str:
        return f"Run({str(self.path)!r})"


def load_run_record(path: str | Path) -> Run:
    """The :class:`Run` of an existing run directory, checked now (not on first use).

    Raises
    ------
    UsageError
        ``path`` is not a complete run directory of this nwn version (the message says why).
    """
    run = Run(Path(path))
    try:
        run.data  # noqa: B018
    except RunDirectoryError as exc:
        raise UsageError(str(exc), _HERE) from None
    return run
