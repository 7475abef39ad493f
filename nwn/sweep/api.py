"""``nwn.sweep``: many runs of one experiment over a grid, from a script or a notebook."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from nwn.sweep.record import Sweep

__all__ = ["load_sweep", "sweep"]


def _velocity_axis(velocity: Any) -> tuple[tuple[float, ...] | None, Any]:
    """(the velocity axis, the fixed velocity): a list of several values is an axis."""
    if isinstance(velocity, (list, tuple, range)) and len(velocity) > 1 and \
            all(isinstance(v, (int, float)) for v in velocity):
        return tuple(float(v) for v in velocity), None
    if isinstance(velocity, (list, tuple)) and len(velocity) == 1 and isinstance(velocity[0], (int, float)):
        return None, float(velocity[0])
    return None, velocity


def sweep(circuit: str | Path | None = None, *, out: str | Path, overlays: Iterable[str | Path] = (),
          experiment: str | None = None, velocity: Any = None, params: Mapping[str, Sequence[float]] | None = None,
          seeds: Iterable[int] | str | None = None, overlay_set: Iterable[str | Path | None] | None = None,
          zip: bool = False, fixed: Mapping[str, float] | None = None, duration: float | None = None,
          body: str | None = None, posture: str | None = None, t_start: float | None = None,
          physics_dt: float | None = None, record: Iterable[str] = (), metrics: Iterable[str] = (),
          workers: int | None = None, scheduler: str | None = None, batch: bool = True, plots: bool = False,
          force: bool = False, progress: bool = True) -> Sweep:
    """Run an experiment over a grid of velocities, parameters, seeds and overlays (``nwn sweep``).

    Parameters
    ----------
    circuit, overlays, experiment, duration, body, posture, t_start, physics_dt, record
        The base run, as :func:`nwn.run` takes it.
    out
        The sweep folder: one run directory per point and ``results.csv``/``.md``. Calling
        again with the same arguments keeps the complete runs and does the rest.
    velocity
        Several values (``[50, 30, 15]``) are an axis; one value or steps ``"0:0,2:30"`` the
        fixed input of every run.
    params
        Swept parameters: name → values, global (``{"R5chD": [0.1, 0.3]}``) or per leg
        (``{"pep[FL,HR]": [6, 9]}``); several form a grid, or vary together with ``zip``.
    seeds
        The ensemble axis (``range(8)`` or ``"0-7"``); with ``posture="random"``, start postures.
    overlay_set
        A hypothesis axis: one extra overlay file per value, ``None`` for none.
    fixed
        Global parameters set in every run (``nwn sweep --set``).
    metrics
        Extra columns: dotted paths into ``summary.json``.
    workers, scheduler
        Worker processes (default: the cores), or a Dask scheduler ``tcp://HOST:PORT``.
    batch
        Run frozen-body points that share a compiled circuit as one engine batch (same results).
    plots, force, progress
        Draw each run's plots; redo every run; show a progress bar.

    Returns
    -------
    Sweep
        ``.rows``, ``.runs`` and ``.to_dataframe()`` (one row per point: its axes and metrics).

    Raises
    ------
    UsageError
        Nothing to sweep, an unknown parameter or leg, a folder that is not a sweep folder.
    CircuitError
        The circuit or an overlay is invalid.

    Examples
    --------
    >>> import nwn, tempfile
    >>> folder = tempfile.mkdtemp()
    >>> bursts = nwn.sweep(experiment="knebel_all", velocity=[10, 30], duration=1, out=folder,
    ...                    workers=1, progress=False)
    >>> bursts.to_dataframe()["velocity"].tolist()
    [10.0, 30.0]
    """
    from nwn.run.settings import make_spec
    from nwn.sweep.axes import Axes, param_axis, parse_overlay_set, seed_axis
    from nwn.sweep.core import SweepSpec, run_sweep

    velocities, fixed_velocity = _velocity_axis(velocity)
    base = make_spec(circuit, overlays=overlays, experiment=experiment, velocity=fixed_velocity, duration=duration,
                     body=body, posture=posture, params=fixed, physics_dt=physics_dt, record=record,
                     t_start=t_start)
    overlay_text = None if overlay_set is None else ",".join("none" if o is None else str(o) for o in overlay_set)
    axes = Axes(params=tuple(param_axis(label, values) for label, values in (params or {}).items()), zipped=zip,
                velocities=velocities, seeds=seed_axis(seeds), overlays=parse_overlay_set(overlay_text))
    spec = SweepSpec(base=base, axes=axes, out=Path(out), workers=workers, scheduler=scheduler, batch=batch,
                     plots=plots, force=force, metrics=tuple(metrics), progress=progress)
    return run_sweep(spec)


def load_sweep(path: str | Path) -> Sweep:
    """The record of an existing sweep folder.

    Raises
    ------
    UsageError
        Not a sweep folder of ``nwn sweep``.
    """
    from nwn.sweep.record import load_sweep as load

    return load(path)
