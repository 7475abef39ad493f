"""Loading a run directory written by the runner.

Analysis never talks to the simulator: everything it knows about a run comes
from ``manifest.json`` and ``trace.npz`` in the run directory.  This module is
the single place that knows the file layout and validates array shapes, so
metric code can assume consistent ``[T, ...]`` arrays.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

MANIFEST_NAME = "manifest.json"
TRACE_NAME = "trace.npz"
SUMMARY_NAME = "summary.json"

#: Leg order used when a trace lacks a ``legs`` array (documented contract order).
DEFAULT_LEGS: tuple[str, ...] = ("FL", "FR", "ML", "MR", "HL", "HR")

#: Motor-neuron channel order of ``mn[..., k]`` (documented contract order).
#: A manifest may override it with an ``mn_channels`` list.
DEFAULT_MN_CHANNELS: tuple[str, ...] = (
    "protractor",
    "retractor",
    "levator",
    "depressor",
    "flexor",
    "extensor",
)

#: Control interval assumed when neither ``t`` nor ``manifest['control_dt']`` exist.
DEFAULT_CONTROL_DT = 0.01

#: Arrays whose first axis is time and second axis (if any) is the leg.
_PER_LEG_ARRAYS = ("swing", "joint_pos", "motor_pos", "cmd_vel", "contact", "mn")
_TIME_ARRAYS = _PER_LEG_ARRAYS + ("body_pos", "body_rpy", "units")


class RunDirectoryError(Exception):
    """A run directory is missing, incomplete or unreadable."""


@dataclass(frozen=True)
class Run:
    """One run: its manifest and its control-rate trace arrays."""

    path: Path
    manifest: dict[str, Any]
    arrays: dict[str, np.ndarray]
    t: np.ndarray
    legs: tuple[str, ...]
    mn_channels: tuple[str, ...] = DEFAULT_MN_CHANNELS
    unit_names: tuple[str, ...] = field(default_factory=tuple)

    @property
    def dt(self) -> float:
        """Control interval in s: median sample spacing (robust to jitter),
        rounded to 12 significant digits to drop float noise of ``k * dt`` axes."""
        if self.t.size >= 2:
            return float(f"{np.median(np.diff(self.t)):.12g}")
        return float(self.manifest.get("control_dt", DEFAULT_CONTROL_DT))

    @property
    def n_samples(self) -> int:
        return int(self.t.size)

    @property
    def duration(self) -> float:
        """Covered time span including the last sample's interval."""
        if self.t.size == 0:
            return 0.0
        return float(self.t[-1] - self.t[0] + self.dt)

    def get(self, name: str) -> np.ndarray | None:
        """Array ``name`` or None when the runner did not record it."""
        return self.arrays.get(name)

    def leg_index(self, leg: str) -> int:
        try:
            return self.legs.index(leg)
        except ValueError:
            raise KeyError(f"leg {leg!r} not in run legs {self.legs}") from None

    def channel_index(self, channel: str) -> int:
        try:
            return self.mn_channels.index(channel)
        except ValueError:
            raise KeyError(f"motor-neuron channel {channel!r} not in {self.mn_channels}") from None

    @property
    def has_body_motion(self) -> bool:
        """True when the body actually moved or touched ground (not a frozen run)."""
        pos = self.get("body_pos")
        contact = self.get("contact")
        moved = pos is not None and pos.size > 0 and bool(np.ptp(pos, axis=0).max() > 1e-9)
        touched = contact is not None and bool(np.any(contact))
        return moved or touched

    def to_dataframe(self) -> Any:
        """Wide pandas table, one row per sample, one column per scalar signal.

        Column names are ``<array>_<leg>[_<joint|channel>]`` (e.g.
        ``swing_FL``, ``mn_HR_depressor``) and ``body_x`` … ``body_yaw``.
        Requires pandas, which is an optional dependency of analysis.
        """
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on environment
            raise ImportError("Run.to_dataframe() needs pandas (pip install pandas)") from exc
        columns: dict[str, np.ndarray] = {}
        joints = ("alpha", "beta", "gamma")
        for name in _PER_LEG_ARRAYS:
            arr = self.get(name)
            if arr is None:
                continue
            sub = self.mn_channels if name == "mn" else joints
            for li, leg in enumerate(self.legs):
                if arr.ndim == 2:
                    columns[f"{name}_{leg}"] = arr[:, li]
                else:
                    for k in range(arr.shape[2]):
                        label = sub[k] if k < len(sub) else str(k)
                        columns[f"{name}_{leg}_{label}"] = arr[:, li, k]
        for name, labels in (("body_pos", ("x", "y", "z")), ("body_rpy", ("roll", "pitch", "yaw"))):
            arr = self.get(name)
            if arr is not None:
                for k, label in enumerate(labels[: arr.shape[1]]):
                    columns[f"body_{label}"] = arr[:, k]
        units = self.get("units")
        if units is not None:
            for k, unit in enumerate(self.unit_names):
                columns[f"unit_{unit}"] = units[:, k]
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t"))


def _read_manifest(path: Path) -> dict[str, Any]:
    file = path / MANIFEST_NAME
    if not file.exists():
        return {}
    try:
        manifest = json.loads(file.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RunDirectoryError(f"{file}: unreadable manifest ({exc})") from exc
    if not isinstance(manifest, dict):
        raise RunDirectoryError(f"{file}: manifest is not a JSON object")
    return manifest


def _read_trace(path: Path) -> dict[str, np.ndarray]:
    file = path / TRACE_NAME
    if not file.is_file():
        raise RunDirectoryError(f"{path}: no {TRACE_NAME} (not a run directory?)")
    try:
        with np.load(file, allow_pickle=False) as npz:
            return {name: np.asarray(npz[name]) for name in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise RunDirectoryError(f"{file}: corrupt trace ({exc})") from exc


def _strings(arr: np.ndarray | None) -> tuple[str, ...] | None:
    if arr is None:
        return None
    return tuple(x.decode() if isinstance(x, bytes) else str(x) for x in arr.ravel().tolist())


def _validate(arrays: dict[str, np.ndarray], n_t: int, n_legs: int, file: Path) -> None:
    for name in _TIME_ARRAYS:
        arr = arrays.get(name)
        if arr is None:
            continue
        if arr.ndim == 0 or arr.shape[0] != n_t:
            raise RunDirectoryError(
                f"{file}: {name} has shape {arr.shape}, expected {n_t} samples on axis 0"
            )
        if name in _PER_LEG_ARRAYS and (arr.ndim < 2 or arr.shape[1] != n_legs):
            raise RunDirectoryError(
                f"{file}: {name} has shape {arr.shape}, expected {n_legs} legs on axis 1"
            )


def load_run(path: str | Path) -> Run:
    """Load and validate a run directory; raise RunDirectoryError if unusable."""
    root = Path(path)
    if not root.is_dir():
        raise RunDirectoryError(f"{root}: run directory does not exist")
    manifest = _read_manifest(root)
    arrays = _read_trace(root)
    trace_file = root / TRACE_NAME

    legs = _strings(arrays.pop("legs", None)) or DEFAULT_LEGS
    unit_names = _strings(arrays.pop("unit_names", None)) or ()
    channels = tuple(manifest.get("mn_channels") or DEFAULT_MN_CHANNELS)
    for name in ("swing", "contact"):
        if name in arrays:
            arrays[name] = arrays[name].astype(bool)

    if "t" in arrays:
        t = np.asarray(arrays.pop("t"), dtype=float).ravel()
    else:
        lengths = {a.shape[0] for n, a in arrays.items() if n in _TIME_ARRAYS and a.ndim}
        if len(lengths) != 1:
            raise RunDirectoryError(f"{trace_file}: no time axis 't' and no consistent length")
        dt = float(manifest.get("control_dt", DEFAULT_CONTROL_DT))
        t = np.arange(lengths.pop()) * dt
    if t.size == 0:
        raise RunDirectoryError(f"{trace_file}: trace is empty")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise RunDirectoryError(f"{trace_file}: time axis 't' is not strictly increasing")
    _validate(arrays, t.size, len(legs), trace_file)
    mn = arrays.get("mn")
    if mn is not None and (mn.ndim != 3 or mn.shape[2] != len(channels)):
        raise RunDirectoryError(
            f"{trace_file}: mn has shape {mn.shape}, expected {len(channels)} channels {channels}"
        )
    if (
        "units" in arrays
        and arrays["units"].ndim == 2
        and len(unit_names) != arrays["units"].shape[1]
    ):
        raise RunDirectoryError(f"{trace_file}: unit_names does not match units columns")
    return Run(
        path=root,
        manifest=manifest,
        arrays=arrays,
        t=t,
        legs=legs,
        mn_channels=channels,
        unit_names=unit_names,
    )
