"""The result of ``nwn sensitivity`` as a record: :class:`SensitivityAnalysis`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["SensitivityAnalysis"]


@dataclass(frozen=True, eq=False)
class SensitivityAnalysis:
    """The output folder of ``nwn sensitivity``: ``sensitivity.json``, ``samples.csv``, ``index.html``, ``runs/``.

    Attributes
    ----------
    path : Path
        The output folder.
    data : dict
        The content of ``sensitivity.json``.
    """

    path: Path
    data: dict[str, Any]

    @property
    def outputs(self) -> list[dict[str, Any]]:
        """One record per output (a metric at one velocity): indices, ranking, dominant parameters."""
        return list(self.data["outputs"])

    def dominant(self) -> dict[str, list[str]]:
        """Output name → the parameters that dominate it."""
        return {o["name"]: list(o["dominant"]) for o in self.outputs}

    def to_dataframe(self):
        """One row per (output, parameter): the indices and their intervals (pandas)."""
        import pandas as pd

        rows = [{"output": o["name"], "parameter": p, **values, "dominant": p in o["dominant"]}
                for o in self.outputs for p, values in (o["indices"] or {}).items()]
        return pd.DataFrame(rows)

    def samples(self):
        """The design's points with their outputs (``samples.csv``, pandas)."""
        import pandas as pd

        return pd.read_csv(self.path / self.data["files"]["samples"])

    def __repr__(self) -> str:
        return f"SensitivityAnalysis({str(self.path)!r}, {self.data['method']['method']}, {len(self.outputs)} outputs)"
