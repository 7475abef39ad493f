"""``nwn run`` and ``nwn demo``: the simulation commands (``nwn bench --closed-loop`` is nwn.bench.loop).

``nwn.cli.main`` builds the parser and calls :func:`register_commands`. Bad input raises
``CircuitError`` (one line on stderr, exit 2); run-time failures of the network raise
``FloatingPointError``, reported the same way.
"""

from __future__ import annotations

import argparse
import datetime as dt
from pathlib import Path

from nwn.errors import UsageError
from nwn_dsl.errors import Location

from .common import add_setting_arguments, config_from_args, default_circuit

__all__ = ["register"]

_HERE = Location("nwn run")


def _float_text(value: float) -> str:
    return f"{value:g}".replace(".", "p")


def default_out(experiment: str | None, velocity) -> Path:
    """``runs/<experiment>-<velocity>mV-<time>`` for a run without ``--out``."""
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    if velocity is None:
        vel = "default"
    else:
        vel = _float_text(max((v for _, v in velocity.points), key=abs)) + "mV"
    return Path("runs") / f"{experiment or 'walk'}-{vel}-{stamp}"


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    add_setting_arguments(p)
    p.add_argument("--out", metavar="DIR", help="run directory (default runs/<experiment>-<velocity>mV-<time>)")
    p.add_argument("--record", action="append", default=[], metavar="UNIT", help="also record this flat unit "
                   "name, e.g. FL.state.swing (repeatable)")
    p.add_argument("--video", metavar="FILE.mp4", help="render a headless mp4 (needs the 'video' extra)")
    p.add_argument("--gui", action="store_true", help="open the PyBullet GUI")
    p.add_argument("--physics-dt", type=float, default=None, metavar="S",
                   help="physics step in s (default: the body description's physics_dt; its "
                   "reference_physics_dt is the step of the authors' simulator)")
    p.add_argument("--force", action="store_true", help="replace an existing run directory")
    p.add_argument("--quiet", action="store_true", help="no progress bar, only the result line")


def _video_hooks(path: str | None):
    if not path:
        return []
    from simulate.video import VideoRecorder, require_ffmpeg

    require_ffmpeg()
    return [lambda body: VideoRecorder(body, path)]


def _report(run) -> None:
    path, manifest, summary = run.path, run.manifest, run.summary
    timing = manifest.timing
    print(f"run directory: {path}")
    files = ", ".join(summary.get("files", [])) if summary else "summary.json"
    print(f"  manifest.json, trace.npz, {files}")
    body = summary.get("body") or {}
    gait = summary.get("gait") or {}
    parts = [f"{manifest.duration:g} s simulated in {timing.total_s:.1f} s "
             f"({timing.real_time_factor:.1f}x real time)"]
    if gait:
        parts.append(f"gait {gait.get('gait_class')}")
    if body:
        parts.append(f"net speed {body.get('net_speed') or 0:.3f} m/s, fell {'yes' if body.get('fell') else 'no'}")
    print("  " + "; ".join(parts))
    footfall = path / "footfall.png"
    if footfall.exists():
        print(f"  footfall plot: {footfall}")
    elif not summary or summary.get("files") == ["summary.json"]:
        print(f"  plots: none asked for (--plots, or later: nwn analyze {path})")


def cmd_run(ns: argparse.Namespace) -> int:
    from nwn.run.orchestrate import run_experiment


    config = config_from_args(ns)
    out = Path(ns.out) if ns.out else default_out(config.experiment, config.velocity)
    hooks = _video_hooks(ns.video)
    try:
        run = run_experiment(config, out, force=ns.force, quiet=ns.quiet, hooks=hooks, plots=ns.plots)
    except FloatingPointError as exc:
        raise UsageError(str(exc), _HERE) from None
    _report(run)
    if ns.video:
        print(f"  video: {ns.video}")
    if ns.report:
        _write_page(run.path, ns.video)
    return 0


def _write_page(run_dir: Path, video: str | None = None) -> None:
    from nwn.report.pages import write_report

    print(f"  report: {write_report(run_dir, video=video)}")


def cmd_demo(ns: argparse.Namespace) -> int:
    from nwn.run.orchestrate import run_experiment
    from nwn.run.settings import make_spec
    from nwn_dsl import compile_circuit

    out = Path(ns.out)
    circuit = default_circuit()
    compiled = compile_circuit(circuit)
    s = compiled.summary()
    print(f"validated {circuit}: {s['units']} units, {s['synapses']} synapses, hash {s['hash'][:12]}")
    out.mkdir(parents=True, exist_ok=True)
    _demo_diagram(circuit, out, compiled)
    config = make_spec(circuit, velocity=ns.velocity, duration=ns.duration)
    run = run_experiment(config, out / "walk", force=True, quiet=ns.quiet, plots=True)
    _report(run)
    _write_page(run.path)
    return 0


def _demo_diagram(circuit: Path, out: Path, compiled) -> None:
    try:
        from nwn_dsl import diagram
    except ImportError:
        print("diagram: skipped (nwn_dsl.diagram is not available)")
        return
    instance = (compiled.recordings or {}).get("instances", [None])[0]
    target = out / f"leg_{instance}.svg"
    try:
        path, renderer = diagram.export(str(circuit), str(target), "svg", instance=instance)
    except Exception as exc:  # a broken diagram must not stop the demo walk
        print(f"diagram: skipped ({type(exc).__name__}: {exc})")
        return
    print(f"diagram: {path} ({renderer})")


def register(sub) -> None:
    """Add ``run`` and ``demo`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("run", help="run a circuit on a body and write a run directory")
    add_run_arguments(p)
    p.add_argument("--plots", action="store_true", help="also draw the footfall and burst plots (png and svg) "
                   "into the run directory; without it only the manifest, trace and summary are written "
                   "(nwn analyze RUN draws them later)")
    p.add_argument("--report", action="store_true", help="also write RUN/report.html (see nwn report; it "
                   "draws its own figures)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("demo", help="validate, draw one leg, walk 30 s at 30 mV, write report.html")
    p.add_argument("--out", default="demo_out", metavar="DIR", help="output folder (default demo_out)")
    p.add_argument("--velocity", type=float, default=30.0, metavar="MV", help="velocity input (default 30)")
    p.add_argument("--duration", type=float, default=30.0, metavar="S", help="simulated seconds (default 30)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_demo)

