"""The result of ``nwn hypothesis`` as a record: :class:`HypothesisReport`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["HypothesisReport"]


@dataclass(frozen=True, eq=False)
class HypothesisReport:
    """The output folder of ``nwn hypothesis``: ``hypothesis.json``, ``index.html``, ``base/``, ``hypothesis/``.

    Attributes
    ----------
    path : Path
        The output folder.
    data : dict
        The content of ``hypothesis.json``.
    """

    path: Path
    data: dict[str, Any]

    @property
    def claims(self) -> list[dict[str, Any]]:
        """One record per claim: figure, claim, base and hypothesis (measured, holds), changed, difference."""
        return list(self.data["claims"])

    @property
    def changed(self) -> list[dict[str, Any]]:
        """The claims that hold on one side and not on the other."""
        return [c for c in self.claims if c["changed"]]

    @property
    def metrics(self) -> list[dict[str, Any]]:
        """One record per measured number: figure, metric, both sides described, the difference and its interval."""
        return list(self.data["metrics"])

    def to_dataframe(self):
        """One row per claim: figure, claim, holds on each side, the shares over the builds, changed (pandas)."""
        import pandas as pd

        return pd.DataFrame([{"figure": c["figure"], "claim": c["claim"], "base_holds": c["base"]["holds"],
                              "hypothesis_holds": c["hypothesis"]["holds"],
                              "base_share": c["base"]["holds_share"],
                              "hypothesis_share": c["hypothesis"]["holds_share"], "changed": c["changed"]}
                             for c in self.claims])

    def metrics_dataframe(self):
        """One row per measured number: base and hypothesis mean, the difference and its interval (pandas)."""
        import pandas as pd

        return pd.DataFrame([{"figure": m["figure"], "metric": m["metric"], "circular": m["circular"],
                              "base_mean": m["base"]["mean"], "base_n": m["base"]["n"],
                              "hypothesis_mean": m["hypothesis"]["mean"], "hypothesis_n": m["hypothesis"]["n"],
                              "difference": m["value"], "ci_low": (m["ci"] or (None, None))[0],
                              "ci_high": (m["ci"] or (None, None))[1]} for m in self.metrics])

    def __repr__(self) -> str:
        s = self.data["summary"]
        return f"HypothesisReport({str(self.path)!r}, {s['changed']} of {s['claims']} claims change)"
