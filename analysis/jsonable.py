"""Plain JSON from analysis results: numpy scalars and arrays, NaN and infinities, paths."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["jsonable"]


def jsonable(obj: Any) -> Any:
    """A plain-JSON copy of ``obj``: numpy values become Python ones, NaN and inf None, tuples lists.

    Parameters
    ----------
    obj : object
        Dicts, lists, tuples, numbers, strings, numpy values, nested.

    Returns
    -------
    object
        Something ``json.dumps(..., allow_nan=False)`` accepts.

    Examples
    --------
    >>> import numpy as np
    >>> jsonable({"period": np.float64(2.5), "phase": float("nan"), "legs": ("FL", "FR"), "n": np.arange(2)})
    {'period': 2.5, 'phase': None, 'legs': ['FL', 'FR'], 'n': [0, 1]}
    """
    kind = type(obj)
    if kind is str or kind is int or kind is bool or obj is None:  # most leaves of a manifest
        return obj
    if kind is float:
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj
