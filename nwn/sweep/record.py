"""A sweep folder as a record for notebooks and scripts: :class:`Sweep`.

One row per point (its axis values and its metrics, as ``results.csv`` has them) and a
:class:`~nwn.run.record.Run` per completed point, read from the folder on first use.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from nwn.errors import UsageError
from nwn_dsl.errors import Location

__all__ = ["Sweep", "load_sweep"]

_HERE = Location("nwn sweep")
SWEEP_FILE = "sweep.json"
RESULTS_CSV = "results.csv"
#: Largest results table read back (a million-point sweep's table is far below it).
MAX_RESULTS_BYTES = 512 * 1024 * 1024


@dataclass(frozen=True, eq=False)
class Sweep:
    """A sweep folder: its rows (axes and metrics), its runs and what failed.

    Attributes
    ----------
    path : Path
        The sweep folder.
    rows : tuple of dict
        One per point, in point order: ``run`` (its directory name), the axis values, the metrics
        of ``results.csv`` (or ``error``).
    errors : dict
        Run name → message, for the points that failed in this call.
    simulated, kept, batched : int
        Runs simulated by this call, runs kept from an earlier call, runs simulated in engine batches.
    wall_s : float
        Seconds this call spent running.
    """

    path: Path
    rows: tuple[dict[str, Any], ...]
    errors: dict[str, str] = field(default_factory=dict)
    simulated: int = 0
    kept: int = 0
    batched: int = 0
    wall_s: float = 0.0

    @cached_property
    def runs(self) -> list:
        """The :class:`~nwn.run.record.Run` of every point that completed, in point order."""
        from nwn.run.record import Run

        return [Run(self.path / row["run"]) for row in self.rows if "error" not in row]

    def to_dataframe(self):
        """The rows as a pandas table indexed by run name (axis columns first, then the metrics)."""
        import pandas as pd

        return pd.DataFrame(list(self.rows)).set_index("run")

    def table(self) -> str:
        """The rows as a markdown table (as ``nwn sweep`` prints it)."""
        from nwn.sweep.table import markdown

        return markdown(list(self.rows))

    def _repr_html_(self) -> str:
        return self.to_dataframe()._repr_html_()

    def __repr__(self) -> str:
        return f"Sweep({str(self.path)!r}, {len(self.rows)} points)"


def _cell(text: str) -> Any:
    """A CSV cell as the number, boolean or text it was written from."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def load_sweep(path: str | Path) -> Sweep:
    """The record of an existing sweep folder (``sweep.json`` and ``results.csv`` of ``nwn sweep``).

    Raises
    ------
    UsageError
        Not a sweep folder, or its results table is unreadable.
    """
    folder = Path(path)
    table = folder / RESULTS_CSV
    if not (folder / SWEEP_FILE).is_file() or not table.is_file():
        raise UsageError(f"{folder}: not a sweep folder (no {SWEEP_FILE} and {RESULTS_CSV}); run nwn sweep", _HERE)
    try:
        if table.stat().st_size > MAX_RESULTS_BYTES:
            raise UsageError(f"{table}: larger than {MAX_RESULTS_BYTES >> 20} MB, not a results table", _HERE)
        json.loads((folder / SWEEP_FILE).read_bytes())
        with table.open(newline="", encoding="utf-8") as fh:
            rows = tuple({key: _cell(value) for key, value in row.items()} for row in csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, ValueError, csv.Error) as exc:
        raise UsageError(f"{folder}: unreadable sweep folder ({exc})", _HERE) from None
    if rows and "run" not in rows[0]:
        raise UsageError(f"{table}: no 'run' column, not a results table of nwn sweep", _HERE)
    return Sweep(folder, rows)
