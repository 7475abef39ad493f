"""The result of ``nwn search`` as a record: :class:`SearchResult`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["SearchResult"]


@dataclass(frozen=True, eq=False)
class SearchResult:
    """The output folder of ``nwn search``: ``study.db``, ``search.json``, ``best.yaml``, ``index.html``, ``trials/``.

    Attributes
    ----------
    path : Path
        The output folder.
    data : dict
        The content of ``search.json``.
    """

    path: Path
    data: dict[str, Any]

    @property
    def best(self) -> dict[str, Any] | None:
        """The best complete trial: number, value (the objective), params, terms, outputs."""
        return self.data.get("best")

    @property
    def overlay(self) -> Path | None:
        """The overlay file of the best setting (``nwn run -o``), if a trial completed."""
        name = self.data["files"].get("overlay")
        return self.path / name if name else None

    @property
    def trials(self) -> list[dict[str, Any]]:
        return list(self.data["trials"])

    def to_dataframe(self):
        """One row per trial: number, state, objective and parameter values (pandas)."""
        import pandas as pd

        return pd.DataFrame([{"trial": t["number"], "state": t["state"], "objective": t["value"], **t["params"]}
                             for t in self.trials]).set_index("trial")

    def __repr__(self) -> str:
        best = self.best
        value = f"best {best['value']:.4g}" if best else "no complete trial"
        return f"SearchResult({str(self.path)!r}, {self.data['complete']} trials, {value})"
