"""The paper's figures regenerated, as a record: :class:`FigureSet` with its claims as records."""

from __future__ import annotations

from dataclasses import MISSING, dataclass, field, fields, make_dataclass
from pathlib import Path
from typing import Any

from nwn.figures.base import Claim as FigureClaim

__all__ = ["Claim", "FigureSet"]

#: One claim of the paper about a figure, as a frozen record: the figure's id, then the fields of
#: :class:`nwn.figures.base.Claim` (what the paper says, what nwn measured, the tolerance, whether it holds).
Claim = make_dataclass("Claim", [("figure", str)] + [
    (f.name, f.type) if f.default is MISSING else (f.name, f.type, field(default=f.default))
    for f in fields(FigureClaim)], frozen=True)
Claim.__module__ = __name__


@dataclass(frozen=True, eq=False)
class FigureSet:
    """The output folder of ``nwn figures``: ``figures.json``, the plots and ``index.html``.

    Attributes
    ----------
    path : Path
        The output folder.
    data : dict
        The content of ``figures.json``.
    """

    path: Path
    data: dict[str, Any]

    @property
    def claims(self) -> list[Claim]:
        """Every claim of every figure built, in catalogue order."""
        known = {f.name for f in fields(Claim)}
        return [Claim(figure=fig_id, **{k: v for k, v in claim.items() if k in known})
                for fig_id, fig in self.data["figures"].items() for claim in fig["claims"]]

    @property
    def held(self) -> int:
        return sum(c.holds for c in self.claims)

    def to_dataframe(self):
        """One row per claim: figure, claim, paper value, measured value, tolerance, holds (pandas)."""
        from dataclasses import asdict

        import pandas as pd

        return pd.DataFrame([asdict(c) for c in self.claims])

    def __repr__(self) -> str:
        return f"FigureSet({str(self.path)!r}, {len(self.data['figures'])} figures, {self.held}/{len(self.claims)} " \
               "claims hold)"
