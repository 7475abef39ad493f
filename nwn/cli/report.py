"""``nwn report``: a self-contained HTML page for a run directory or a sweep folder (see nwn.report.pages)."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["register"]


def cmd_report(ns: argparse.Namespace) -> int:
    from nwn.report.pages import write_report

    path = write_report(ns.run, ns.out, leg=ns.leg, embed_video=ns.embed_video)
    print(f"report: {path} ({Path(path).stat().st_size / 1024:.0f} KB)")
    return 0


def register(sub) -> None:
    """Add ``report`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("report", help="write one self-contained HTML page for a run or a sweep folder")
    p.add_argument("run", metavar="RUN", help="run directory (or sweep folder)")
    p.add_argument("--out", metavar="FILE.html", help="output page (default RUN/report.html)")
    p.add_argument("--leg", help="leg whose joint angles, motor neurons and circuit are shown (default: the first)")
    p.add_argument("--embed-video", action="store_true",
                   help="inline the run's video in the page instead of linking it by relative path")
    p.set_defaults(func=cmd_report)
