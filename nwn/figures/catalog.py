"""The figure catalogue: which runs each paper figure needs and what its claims expect, as data.

``circuits/neurowalknet/figures.yaml`` lists, per figure id, its title and caption, the family
that draws and checks it, its runs (experiment, velocity, duration, body, or a reference to
another figure's run), the paper's values its claims compare against and the wording of its
claims. This module validates that file strictly (unknown keys and bad values are located
errors) and resolves references.
"""

from __future__ import annotations

import string
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from nwn_dsl.errors import CircuitError, Location, Problem, display_path
from nwn_dsl.yamlio import load_yaml

__all__ = ["Catalog", "ClaimWording", "FigureEntry", "RunEntry", "catalog_path", "load_catalog"]

CATALOG_NAME = "figures.yaml"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RunEntry(_Strict):
    """One run of a figure, or ``ref: <figure>/<run>`` to share another figure's run.

    Attributes
    ----------
    name : str
    ref : str, optional
    experiment : str, optional
    velocity : float or str, optional
    duration, quick_duration : float, optional
    body, posture : str, optional
    set : dict of str to float
    overlays : list of str
    label : str, optional
        The panel label.
    window_last : float, optional
        The analysed window: the last seconds of the run.
    """

    name: str
    ref: str | None = None
    experiment: str | None = None
    velocity: float | str | None = None
    duration: float | None = Field(default=None, gt=0)
    quick_duration: float | None = Field(default=None, gt=0)
    body: str | None = None
    posture: str | None = None
    set: dict[str, float] = Field(default_factory=dict)
    overlays: list[str] = Field(default_factory=list)
    label: str | None = None
    window_last: float | None = Field(default=None, gt=0)

    @field_validator("ref")
    @classmethod
    def _ref_form(cls, value: str | None) -> str | None:
        if value is not None and value.count("/") != 1:
            raise ValueError(f"ref must be '<figure>/<run>', got '{value}'")
        return value


class ClaimWording(_Strict):
    """How one claim of a figure reads: text templates with ``{name}`` places.

    The family fills the places with what it measured (``{run}``, ``{reference}``, ...) and with
    the figure's claim parameters (``{phase_tolerance}``); numbers read as ``:g``, lists are
    joined with ``join``. A place is a bare name: no attribute, index, conversion or format.

    Attributes
    ----------
    claim
        The claim's sentence.
    paper, tolerance
        The paper's value and the tolerance where they are words, not numbers.
    note
        Added when the claim does not hold.
    item
        One entry of a list claim; the entries, joined, fill ``{items}``.
    join
        What joins list values and items (default ``", "``).

    Examples
    --------
    >>> ClaimWording(claim="{run}: in phase", paper="in phase").paper
    'in phase'
    >>> try:
    ...     ClaimWording(claim="{run.__class__}")
    ... except ValueError as exc:
    ...     print(exc.errors()[0]["msg"])
    Value error, '{run.__class__}': a place is a bare name such as {run}
    """

    claim: str
    paper: str | None = None
    tolerance: str | None = None
    note: str | None = None
    item: str | None = None
    join: str = ", "

    @field_validator("claim", "paper", "tolerance", "note", "item")
    @classmethod
    def _bare_places(cls, value: str | None) -> str | None:
        for _, name, spec, conversion in string.Formatter().parse(value or ""):
            if name is not None and (not name.isidentifier() or spec or conversion):
                raise ValueError(f"'{{{name}{'!' + conversion if conversion else ''}{':' + spec if spec else ''}}}': "
                                 "a place is a bare name such as {run}")
        return value


class FigureEntry(_Strict):
    """One figure: the family that builds it, its runs, its claim parameters and their wording.

    Attributes
    ----------
    title, caption : str
    family : str
        The Python that draws and checks it (``FAMILIES`` of :mod:`nwn.figures.build`).
    runs : list of RunEntry
    window_last, show_last : float, optional
    claims : dict
        The values the claims compare against (thresholds, channels, legs, tolerances).
    wording : dict of str to ClaimWording
        How the claims read.
    notes : str, optional
    """

    title: str
    caption: str
    family: str
    runs: list[RunEntry]
    window_last: float | None = Field(default=None, gt=0)
    show_last: float | None = Field(default=None, gt=0)
    claims: dict[str, Any] = Field(default_factory=dict)
    wording: dict[str, ClaimWording] = Field(default_factory=dict)
    notes: str | None = None


class Catalog(_Strict):
    """The whole catalogue (figures in file order).

    Attributes
    ----------
    nwn_figures : int
        Format version.
    description : str
    quick_duration : float
    figures : dict of str to FigureEntry

    Examples
    --------
    >>> from nwn_dsl.library import library_path
    >>> catalog = load_catalog(catalog_path(library_path("neurowalknet/hexapod.yaml")))
    >>> catalog.run("fig5", "v15")[0], list(catalog.figures)[:3]
    ('fig3', ['fig3', 'fig4', 'fig5'])
    """

    nwn_figures: int
    description: str
    quick_duration: float = Field(gt=0)
    figures: dict[str, FigureEntry]

    def run(self, figure: str, name: str) -> tuple[str, RunEntry]:
        """The owning figure and entry of a run, following one ``ref``."""
        entry = self._find(figure, name)
        if entry.ref is None:
            return figure, entry
        owner, target = entry.ref.split("/")
        found = self._find(owner, target)
        if found.ref is not None:
            raise CircuitError(f"{figure}/{name}: ref {entry.ref} points at another ref", Location(CATALOG_NAME))
        return owner, found

    def _find(self, figure: str, name: str) -> RunEntry:
        fig = self.figures.get(figure)
        run = next((r for r in fig.runs if r.name == name), None) if fig else None
        if run is None:
            raise CircuitError(f"unknown run {figure}/{name} in the figure catalogue", Location(CATALOG_NAME))
        return run


def catalog_path(circuit: Path) -> Path:
    """``figures.yaml`` next to the circuit file.

    Parameters
    ----------
    circuit : pathlib.Path

    Returns
    -------
    pathlib.Path
    """
    return circuit.parent / CATALOG_NAME


def load_catalog(path: Path) -> Catalog:
    """Read and validate a figure catalogue.

    Parameters
    ----------
    path : pathlib.Path

    Returns
    -------
    Catalog

    Raises
    ------
    CircuitError
        Every problem with its ``file:line:col``: unknown keys, bad values, a run without a
        duration, a ``ref`` to an unknown run or to another ``ref``.
    """
    doc = load_yaml(path)
    try:
        catalog = Catalog.model_validate(doc.data)
    except ValidationError as exc:
        problems = [Problem(doc.locate(tuple(err["loc"])), f"{'.'.join(map(str, err['loc']))}: {err['msg']}")
                    for err in exc.errors()]
        raise CircuitError(problems) from None
    problems = []
    for fig_id, fig in catalog.figures.items():
        for i, run in enumerate(fig.runs):
            where = doc.locate(("figures", fig_id, "runs", i))
            if run.ref is not None:
                try:
                    catalog.run(fig_id, run.name)
                except CircuitError as exc:
                    problems += [Problem(where, p.message) for p in exc.problems]
            elif run.duration is None:
                problems.append(Problem(where, f"{fig_id}/{run.name}: a run needs a duration (or a ref)"))
    if problems:
        raise CircuitError(problems)
    if not catalog.figures:
        raise CircuitError(f"{display_path(path)}: no figures", Location(str(path)))
    return catalog
