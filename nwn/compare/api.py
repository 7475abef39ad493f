"""``nwn.compare``: two runs or two ensembles side by side, from a script or a notebook."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from nwn.compare.record import Comparison

__all__ = ["compare"]


def _path(side: Any) -> Path:
    """A run or sweep record, or a path, as the folder it stands for."""
    return Path(getattr(side, "path", side))


def compare(a: Any, b: Any, *, t_start: float | None = None, bootstrap: int = 2000, seed: int = 0,
            out: str | Path | None = None) -> Comparison:
    """Compare A with B: per metric each side's mean, sd and n and B − A with a bootstrap 95 % interval.

    Parameters
    ----------
    a, b
        A run (:class:`nwn.Run` or a run directory) or an ensemble (:class:`nwn.Sweep` or a
        folder of run directories).
    t_start
        The analysis window's start (s); default: the analysis default.
    bootstrap, seed
        Resamples of the seeded bootstrap (same inputs and seed, same interval).
    out
        Also write ``compare.json`` and ``compare.png``/``.svg`` there.

    Returns
    -------
    Comparison
        ``.to_dataframe()`` (one row per metric), ``.plot()``, ``.table()``, ``.result``.

    Raises
    ------
    UsageError
        A side that is neither a run nor a folder of runs, sides with different legs, fewer than
        100 resamples.

    Examples
    --------
    >>> import nwn
    >>> c = nwn.compare("tests/data/walk_small", "tests/data/walk_small", bootstrap=200)
    >>> float(c.to_dataframe().loc["net speed", "difference"])
    0.0
    """
    from analysis.compare import Bootstrap
    from nwn.compare.core import compare as compare_sides
    from nwn.compare.core import load_side
    from nwn.compare.record import Comparison
    from nwn.errors import UsageError
    from nwn_dsl.errors import Location

    if not 100 <= bootstrap:
        raise UsageError(f"--bootstrap needs at least 100 resamples, got {bootstrap}", Location("nwn compare"))
    side_a, side_b = load_side(_path(a), t_start), load_side(_path(b), t_start)
    comparison = Comparison(compare_sides(side_a, side_b, Bootstrap(n=bootstrap, seed=seed)), (side_a, side_b))
    if out is not None:
        comparison.write(out)
    return comparison
