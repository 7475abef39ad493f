"""``nwn figures``: regenerate the paper's figures, their claims table and the gallery page."""

from __future__ import annotations

import argparse
from pathlib import Path

from nwn.limits import MAX_WORKERS, check_count
from nwn_dsl.errors import Location

from .common import circuit_path, overlay_path

__all__ = ["register"]

_HERE = Location("nwn figures")


def ids_argument(text: str) -> list[str]:
    """``fig7,fig8`` → the figure ids (argparse type)."""
    ids = [part.strip() for part in text.split(",") if part.strip()]
    if not ids:
        raise argparse.ArgumentTypeError("expects figure ids, e.g. fig3,fig6")
    return ids


def cmd_figures(ns: argparse.Namespace) -> int:
    from nwn.figures.build import build_figures

    if ns.workers is not None:
        check_count(ns.workers, "--workers", MAX_WORKERS, where=_HERE)
    circuit = circuit_path(ns.circuit)
    overlays = [overlay_path(o) for o in ns.overlay]
    data = build_figures(Path(ns.out), only=ns.only, workers=ns.workers, quick=ns.quick, circuit=circuit,
                         quiet=ns.quiet, overlays=overlays, scheduler=ns.scheduler)
    if ns.attractors:
        _attractor_map(circuit, Path(ns.out), ns.workers)
    claims = [c for fig in data["figures"].values() for c in fig["claims"]]
    held = sum(c["holds"] for c in claims)
    print(f"figures: {len(data['figures'])} in {ns.out}; claims {held}/{len(claims)} hold"
          f"{' (quick runs: not the paper comparison)' if ns.quick else ''}; gallery {Path(ns.out) / 'index.html'}")
    return 0


def _attractor_map(circuit: Path, out: Path, workers: int | None) -> None:
    from nwn.figures.attractors import run_map_of_circuit

    result, files = run_map_of_circuit(circuit, out, workers)
    print(f"attractor map: {result['n_runs']} runs; {', '.join(str(f) for f in files)}")


def register(sub) -> None:
    """Add ``figures`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("figures", help="regenerate the paper's figures, figures.json and index.html")
    p.add_argument("circuit", nargs="?", default=None, help="circuit file (default: the neuroWalknet hexapod; "
                   "its folder holds figures.yaml)")
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="apply this overlay (a hypothesis) on top of every figure's experiment; each run keeps its "
                   "figure's settings (repeatable)")
    p.add_argument("--only", type=ids_argument, default=None, metavar="IDS",
                   help="comma-separated figure ids (fig3 fig4 fig5 fig6 fig7 fig8 fig9 fig10 s2 s3 s4)")
    p.add_argument("--out", default="figures_out", metavar="DIR", help="output folder (default figures_out)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="runs in parallel processes (default: the number of cores)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run the runs on this Dask cluster instead (needs the dask extra)")
    p.add_argument("--quick", action="store_true", help="short runs for a smoke test; every claim is marked quick")
    p.add_argument("--attractors", action="store_true",
                   help="also run the tetrapod attractor map of attractor_map.yaml (about 5 min on 2 cores) and "
                   "draw DIR/attractors.png")
    p.add_argument("--quiet", action="store_true", help="no progress output, only the result line")
    p.set_defaults(func=cmd_figures)
