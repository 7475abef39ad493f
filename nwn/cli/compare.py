"""``nwn compare A B [--out DIR]``: two runs or two ensembles side by side (logic in :mod:`nwn.compare.core`)."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["register"]


def _default_out(a: str, b: str) -> Path:
    return Path("runs") / f"compare-{Path(a).resolve().name}-vs-{Path(b).resolve().name}"


def cmd_compare(ns: argparse.Namespace) -> int:
    """Load both sides, print the table, write compare.json and the figure."""
    from analysis.compare import Bootstrap
    from nwn.compare.core import compare, format_table, load_side, write_outputs
    from nwn_dsl.errors import CircuitError, Location

    if ns.bootstrap < 100:
        raise CircuitError(f"--bootstrap needs at least 100 resamples, got {ns.bootstrap}", Location("nwn compare"))
    a = load_side(ns.a, ns.t_start)
    b = load_side(ns.b, ns.t_start)
    result = compare(a, b, Bootstrap(n=ns.bootstrap, seed=ns.seed))
    out = Path(ns.out) if ns.out else _default_out(ns.a, ns.b)
    written = write_outputs(result, a, b, out)
    print(format_table(result))
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


def register(sub) -> None:
    """Add ``compare`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("compare", help="compare two run directories or two sweep folders (ensembles)")
    p.add_argument("a", metavar="A", help="run directory or sweep folder (a folder of run directories)")
    p.add_argument("b", metavar="B", help="run directory or sweep folder to compare with A")
    p.add_argument("--out", metavar="DIR", help="where compare.json and compare.png/.svg go "
                   "(default runs/compare-<A>-vs-<B>)")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="analysis window start (s); default: the analysis default (skip min(25%%, 10 s))")
    p.add_argument("--bootstrap", type=int, default=2000, metavar="N", help="bootstrap resamples (default 2000)")
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed (default 0): same inputs, same interval")
    p.set_defaults(func=cmd_compare)
