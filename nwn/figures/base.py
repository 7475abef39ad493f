"""What every figure family shares: the claim record, the figure's view of its runs, the result.

A family (``walking``, ``motor``, ...) receives a :class:`FigureContext` — the figure's catalogue
entry, its loaded runs and their analysis windows — and returns a :class:`FigureResult`: the
files it drew, the numbers it measured and its claims, each compared with the paper.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from analysis.run_dir import Run, RunDirectoryError, load_run

from .catalog import Catalog, ClaimWording, FigureEntry, RunEntry
from .runs import RunOutcome, run_dir

__all__ = ["Claim", "FigureContext", "FigureResult", "FigureRun", "claim_value", "rounded"]


@dataclass
class Claim:
    """One statement of the paper, its value there, ours, the tolerance and whether it holds.

    Attributes
    ----------
    claim : str
        The sentence (its wording comes from the catalogue).
    paper : object
        The paper's value or words.
    measured : object
        Ours, rounded (:func:`rounded`).
    tolerance : object
    holds : bool
    note : str
        Why a claim fails, where documented (or why it is not measured).
    quick : bool
        From a ``--quick`` build: no comparison with the paper.
    """

    claim: str
    paper: Any
    measured: Any
    tolerance: Any
    holds: bool
    note: str = ""
    quick: bool = False

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["holds"] = bool(self.holds)
        if not self.note:
            del out["note"]
        return out


@dataclass
class FigureResult:
    """A built figure.

    Attributes
    ----------
    files : list of str
        Names of the files written in the output folder.
    measured : dict
        The numbers measured per run.
    claims : list of Claim
    """

    files: list[str] = field(default_factory=list)
    measured: dict[str, Any] = field(default_factory=dict)
    claims: list[Claim] = field(default_factory=list)


@dataclass(frozen=True)
class FigureRun:
    """One of a figure's runs as it stands.

    Attributes
    ----------
    entry : RunEntry
        The figure's entry.
    source : RunEntry
        The entry it resolves to (the same unless it is a ``ref``).
    key : str
        ``"<owner figure>/<run>"``.
    run : Run or None
        The loaded run, or None.
    problem : str
        Why there is none.
    label : str
        The panel label.
    short : str
        A short name for claims: the velocity in mV when the run sets one, else the name.
    """

    entry: RunEntry
    source: RunEntry
    key: str
    run: Run | None
    problem: str = ""

    @property
    def label(self) -> str:
        """The panel label: the figure's own, else the shared run's, else the name."""
        return self.entry.label or self.source.label or self.entry.name

    @property
    def short(self) -> str:
        """A short name for claims: the velocity in mV when the run sets one, else the name."""
        velocity, experiment = self.source.velocity, self.source.experiment
        if isinstance(velocity, (int, float)):
            return f"{experiment}, {velocity:g} mV" if experiment else f"{velocity:g} mV"
        return self.entry.name


def rounded(value: Any, digits: int = 3) -> Any:
    """Numbers rounded for figures.json (NaN becomes None); containers recursively.

    Parameters
    ----------
    value : object
    digits : int, optional

    Returns
    -------
    object

    Examples
    --------
    >>> rounded({"phase": 0.123456, "n": 3, "bad": float("nan"), "legs": ("FL", 0.5)})
    {'phase': 0.123, 'n': 3, 'bad': None, 'legs': ['FL', 0.5]}
    """
    if isinstance(value, dict):
        return {k: rounded(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [rounded(v, digits) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return round(float(value), digits) if np.isfinite(value) else None
    return value


def claim_value(claims: dict[str, Any], key: str, fig_id: str) -> Any:
    """A claim parameter from the catalogue.

    Parameters
    ----------
    claims : dict
        The figure's ``claims``.
    key : str
    fig_id : str

    Returns
    -------
    object

    Raises
    ------
    CircuitError
        The key is missing (the message names the figure and the key).

    Examples
    --------
    >>> claim_value({"threshold": 0}, "threshold", "fig8")
    0
    """
    from nwn_dsl.errors import CircuitError, Location

    if key not in claims:
        raise CircuitError(f"figure {fig_id}: claims.{key} is missing in the figure catalogue",
                           Location("figures.yaml"))
    return claims[key]


@dataclass
class FigureContext:
    """The figure being built: its id, catalogue entry, output folder, quick flag and runs.

    Families read everything model-specific through it: :meth:`param` (a claim parameter),
    :meth:`wording` (a claim's text), :meth:`window` (the analysed samples of a run).
    ``locate(owner, run)`` says where a run directory is (default: ``out/runs/<owner>/<run>``;
    a replicate from a random start lives elsewhere); with ``draw`` False the family only
    measures and checks (the plots of replicates are not drawn).

    Attributes
    ----------
    fig_id : str
    entry : FigureEntry
    catalog : Catalog
    out : pathlib.Path
    quick : bool
    outcomes : dict of str to RunOutcome
        What happened to each run (``ran``, ``reused``, ``missing``, ``failed``).
    locate : callable or None
        ``locate(owner, run)`` → the run directory (None: under ``out/runs``).
    draw : bool
        Draw the figure's plots (False: measure and check only).
    """

    fig_id: str
    entry: FigureEntry
    catalog: Catalog
    out: Path
    quick: bool
    outcomes: dict[str, RunOutcome]
    locate: Callable[[str, str], Path] | None = None
    draw: bool = True

    def runs(self) -> list[FigureRun]:
        """The figure's runs in catalogue order (shared runs loaded from their owner's folder)."""
        found = []
        for ref in self.entry.runs:
            owner, entry = self.catalog.run(self.fig_id, ref.name)
            key = f"{owner}/{entry.name}"
            outcome = self.outcomes.get(key)
            if outcome is not None and outcome.status in ("missing", "failed"):
                found.append(FigureRun(ref, entry, key, None, f"{outcome.status}: {outcome.message}"))
                continue
            path = self.locate(owner, entry.name) if self.locate else run_dir(self.out, owner, entry.name)
            try:
                found.append(FigureRun(ref, entry, key, load_run(path)))
            except RunDirectoryError as exc:
                found.append(FigureRun(ref, entry, key, None, str(exc)))
        return found

    def save(self, fig: Any) -> list[str]:
        """Write ``fig`` as ``DIR/<id>.png`` and ``.svg``; the file names (none when not drawing)."""
        from analysis.plots import save_figure

        return [p.name for p in save_figure(fig, self.out / self.fig_id)] if self.draw else []

    def by_name(self) -> dict[str, FigureRun]:
        return {r.entry.name: r for r in self.runs()}

    def claims(self) -> dict[str, Any]:
        return self.entry.claims

    def param(self, key: str) -> Any:
        return claim_value(self.entry.claims, key, self.fig_id)

    def wording(self, key: str, items: Sequence[dict[str, Any]] = (), **fields: Any) -> ClaimWording:
        """The catalogue's wording ``key`` of this figure, its places filled.

        ``fields`` and the figure's claim parameters fill the places (``fields`` win); each of
        ``items`` fills the wording's ``item`` template, and the joined entries fill ``{items}``.
        """
        from nwn_dsl.errors import CircuitError, Location

        found = self.entry.wording.get(key)
        if found is None:
            raise CircuitError(f"figure {self.fig_id}: wording.{key} is missing in the figure catalogue",
                               Location("figures.yaml"))

        def fill(template: str | None, values: dict[str, Any]) -> str | None:
            if template is None:
                return None
            try:
                return template.format_map({k: _words(v, found.join) for k, v in values.items()})
            except KeyError as exc:
                raise CircuitError(f"figure {self.fig_id}: wording.{key} has a place {{{exc.args[0]}}} that this "
                                   f"claim does not fill (it fills {', '.join(sorted(values))})",
                                   Location("figures.yaml")) from None

        values = {**self.entry.claims, **fields}
        if items:
            values["items"] = found.join.join(fill(found.item or "", {**values, **item}) or "" for item in items)
        return found.model_copy(update={name: fill(getattr(found, name), values)
                                        for name in ("claim", "paper", "tolerance", "note")})

    def window(self, r: FigureRun) -> slice:
        """The analysed samples of a run: its entry's (else the figure's) ``window_last`` seconds
        at the end; quick runs: their second half."""
        seconds = r.entry.window_last or r.source.window_last or self.entry.window_last
        return _last(r.run.t, None if self.quick else seconds)

    def shown(self, run: Run) -> tuple[float, float]:
        """The plotted time span: the last ``show_last`` s of the run (all of it if unset)."""
        t = run.t
        span = self.entry.show_last
        lo = float(t[0]) if span is None else max(float(t[0]), float(t[-1]) - span)
        return lo, float(t[-1]) + run.dt

    def claim(self, claim: str, paper: Any, measured: Any, tolerance: Any, holds: bool, note: str = "") -> Claim:
        """A claim of this figure, marked quick in a smoke-test build."""
        return Claim(claim, rounded(paper), rounded(measured), rounded(tolerance), bool(holds), note, self.quick)

    def missing_claim(self, claim: str, paper: Any, runs: Sequence[FigureRun]) -> Claim:
        """A claim that cannot be checked because runs are absent: it does not hold, and says why."""
        why = "; ".join(f"{r.key}: {r.problem}" for r in runs if r.run is None)
        return self.claim(claim, paper, None, None, False, f"not measured: {why}")


def _words(value: Any, join: str) -> str:
    """A value as it reads in a claim: numbers as ``:g``, lists joined."""
    if isinstance(value, (list, tuple)):
        return join.join(_words(v, join) for v in value)
    if isinstance(value, (float, np.floating)) and not isinstance(value, bool):
        return f"{float(value):g}"
    return str(value)


def _last(t: np.ndarray, seconds: float | None) -> slice:
    if seconds is None:
        start = float(t[0]) + 0.5 * float(t[-1] - t[0])
    else:
        start = max(float(t[0]), float(t[-1]) - seconds)
    return slice(int(np.searchsorted(t, start, side="left")), t.size)
