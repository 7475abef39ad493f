"""A comparison of two runs or ensembles as a record: :class:`Comparison`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["Comparison"]


@dataclass(frozen=True, eq=False)
class Comparison:
    """Side A, side B and per metric their description and the difference B − A with its interval.

    Attributes
    ----------
    result : dict
        The content of ``compare.json``: ``a``, ``b`` (path, kind, runs), ``bootstrap``,
        ``gait_class`` counts per side and ``metrics`` (one entry per metric).
    """

    result: dict[str, Any]
    _sides: tuple[Any, Any]

    @property
    def metrics(self) -> list[dict[str, Any]]:
        return self.result["metrics"]

    def to_dataframe(self):
        """One row per metric: its unit, A's and B's mean, sd and n, and B − A with its interval (pandas)."""
        import pandas as pd

        rows = []
        for m in self.metrics:
            ci = m["difference"].get("ci") or (None, None)
            rows.append({"metric": m["name"], "unit": m["unit"], "circular": m["circular"],
                         "a_mean": m["a"].get("mean"), "a_sd": m["a"].get("sd"), "a_n": m["a"].get("n"),
                         "b_mean": m["b"].get("mean"), "b_sd": m["b"].get("sd"), "b_n": m["b"].get("n"),
                         "difference": m["difference"].get("value"), "ci_low": ci[0], "ci_high": ci[1]})
        return pd.DataFrame(rows).set_index("metric")

    def table(self) -> str:
        """The comparison as the fixed-width table ``nwn compare`` prints."""
        from nwn.compare.core import format_table

        return format_table(self.result)

    def plot(self):
        """The comparison figure: the footfall of A above B, and the differences with their intervals.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from analysis.compare_plot import compare_figure
        from nwn_dsl.errors import display_path

        a, b = self._sides
        return compare_figure(a.runs[0], b.runs[0], display_path(a.runs[0].path), display_path(b.runs[0].path),
                              self.metrics)

    def write(self, out: str | Path) -> list[Path]:
        """Write ``compare.json`` and ``compare.png``/``.svg`` into ``out``; return the paths."""
        from nwn.compare.core import write_outputs

        return write_outputs(self.result, *self._sides, Path(out))

    def _repr_html_(self) -> str:
        return self.to_dataframe()._repr_html_()

    def __repr__(self) -> str:
        return f"Comparison(A={self.result['a']['path']!r}, B={self.result['b']['path']!r})"
