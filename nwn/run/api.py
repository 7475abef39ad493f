"""``nwn.run`` and ``nwn.load_run``: one run from a script or a notebook, as ``nwn run`` makes it."""

from __future__ import annotations

import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from nwn.run.record import Run

__all__ = ["load_run", "run"]


def run(circuit: str | Path | None = None, *, overlays: Iterable[str | Path] = (), experiment: str | None = None,
        velocity: Any = None, duration: float | None = None, body: str | None = None, posture: str | None = None,
        seed: int | None = None, params: Mapping[str, float] | None = None, out: str | Path | None = None,
        record: Iterable[str] = (), physics_dt: float | None = None, t_start: float | None = None,
        plots: bool = False, force: bool = False, progress: bool = True) -> Run:
    """Run a circuit on its body and write a run directory, with the settings and precedence of ``nwn run``.

    Parameters
    ----------
    circuit
        The circuit file (default: the packaged neuroWalknet hexapod).
    overlays
        Overlay files (hypotheses) applied after the experiment, in order.
    experiment
        An experiment of the circuit by name (``nwn circuits`` lists them), e.g. ``"backward"``.
    velocity
        mV, steps as text ``"0:0,2:30"`` or ``[(t, v), ...]``; None: as the run blocks say.
    duration, body, posture
        Simulated seconds, the body (``"hector"``, ``"frozen"``), the start posture
        (``"default"``, ``"start"``, ``"random"``); None: as the run blocks say.
    seed
        The run's seed: it draws ``posture="random"`` (None is 0).
    params
        Global parameters to set, e.g. ``{"R3i": 0.5}`` (``nwn run --set R3i=0.5``).
    out
        The run directory; None writes into a new temporary folder that the returned record
        keeps (it is removed when the record is garbage-collected).
    record
        Flat unit names recorded as well (``"FL.state.swing"``); in ``run.trace["units"]``.
    physics_dt, t_start
        The physics step (s) and the analysis window's start (s).
    plots
        Also draw the footfall and burst plots into the run directory.
    force
        Replace an existing run directory at ``out``.
    progress
        Show a progress bar while the run is simulated.

    Returns
    -------
    Run
        The record of the run directory: ``.manifest``, ``.summary``, ``.trace``,
        ``.to_dataframe()``, ``.plot_footfall()``.

    Raises
    ------
    UsageError
        Settings that cannot be run (an unknown experiment, a negative duration, ``out`` exists).
    CircuitError
        The circuit or an overlay is invalid (every problem with its file:line:col).

    Examples
    --------
    >>> import nwn
    >>> walk = nwn.run(velocity=30, duration=1, posture="default", progress=False)
    >>> walk.manifest.duration, walk.trace.sizes["leg"]
    (1.0, 6)
    """
    from nwn.run.orchestrate import run_experiment
    from nwn.run.record import Run
    from nwn.run.settings import make_spec

    spec = make_spec(circuit, overlays=overlays, experiment=experiment, velocity=velocity, duration=duration,
                     body=body, posture=posture, seed=seed, params=params, physics_dt=physics_dt, record=record,
                     t_start=t_start)
    folder = None
    if out is None:
        folder = tempfile.TemporaryDirectory(prefix="nwn-run-")
        out = Path(folder.name) / "run"
    result = run_experiment(spec, out, force=force, quiet=not progress, plots=plots)
    return Run(result.path, result.summary, folder)


def load_run(path: str | Path) -> Run:
    """The record of an existing run directory, its files verified against the manifest.

    Parameters
    ----------
    path
        A run directory written by ``nwn run``, ``nwn sweep``, ``nwn figures`` or :func:`run`.

    Returns
    -------
    Run

    Raises
    ------
    UsageError
        Not a complete run directory of this nwn version (a missing, truncated or changed
        file; an ``INCOMPLETE`` marker; a manifest of another version).

    Examples
    --------
    >>> import nwn
    >>> nwn.load_run("tests/data/walk_small").summary["gait"]["gait_class"]
    'other'
    """
    from nwn.run.record import load_run_record

    return load_run_record(path)
