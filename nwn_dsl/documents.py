"""Data files other than circuits (figure catalogues, grids, studies, scenes): read safely, validated
by a pydantic model, every problem located.

A circuit is only one of the YAML documents nwn reads. The others are plain records, so they
need only what every document gets: the safe loader (no tags, no aliases, no duplicate keys)
and, for a bad value, ``file:line:col`` with what was found and what was expected. Their
models are strict (``extra="forbid"``), so a misspelt key is an error with a close-match hint.
"""

from __future__ import annotations

from pathlib import Path
from typing import TypeVar

from pydantic import BaseModel

from .errors import CircuitError, Location, ProblemList

__all__ = ["load_document"]

Model = TypeVar("Model", bound=BaseModel)


def load_document(path: str | Path, model: type[Model], kind: str) -> Model:
    """Read the YAML file ``path`` and validate it as ``model``.

    Parameters
    ----------
    path
        The YAML file.
    model
        A pydantic model of the whole document (strict models give "unknown key" hints).
    kind
        What the document is, for messages (e.g. ``"attractor map grid"``).

    Returns
    -------
    Model
        The validated record.

    Raises
    ------
    CircuitError
        Every problem of the file at once, each with its ``file:line:col``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from pydantic import BaseModel, ConfigDict
    >>> class Grid(BaseModel):
    ...     model_config = ConfigDict(extra="forbid")
    ...     velocities: list[float]
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> (folder / "grid.yaml").write_text("velocities: [15, 20]\\n")
    21
    >>> load_document(folder / "grid.yaml", Grid, "grid").velocities
    [15.0, 20.0]
    >>> (folder / "bad.yaml").write_text("velocity: [15]\\n")
    15
    >>> try:
    ...     load_document(folder / "bad.yaml", Grid, "grid")
    ... except CircuitError as exc:
    ...     for problem in exc.problems:
    ...         print(problem.location.line, problem.message)
    1 grid: missing required field 'velocities'
    1 grid: unknown key 'velocity' (did you mean 'velocities'?)
    """
    from .raw import Item, Source
    from .specs import validate_spec
    from .yamlio import load_yaml

    doc = load_yaml(path)
    if not isinstance(doc.data, dict):
        raise CircuitError(f"a {kind} is a mapping of keys to values", Location(str(path), 1, 1))
    problems = ProblemList()
    record = validate_spec(model, Item(doc.data, Source(doc, ())), kind, problems)
    problems.raise_if_any()
    return record
