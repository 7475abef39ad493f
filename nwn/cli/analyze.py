"""``nwn analyze``: recompute the summary and plots of a run directory, and print them."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, TextIO

__all__ = ["add_analyze_arguments", "format_table", "register", "run_analyze"]

#: Exit code for an unusable run directory or window (usage-type error).
EXIT_BAD_INPUT = 2
#: Exit code when results cannot be written into the run directory.
EXIT_WRITE_FAILED = 1


def add_analyze_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``DIR [--t-start S] [--quiet] [--json]`` to ``parser``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    """
    parser.add_argument("dir", metavar="DIR", help="run directory (contains trace.npz)")
    parser.add_argument(
        "--t-start",
        type=float,
        default=None,
        metavar="S",
        help="start of the analysed window in s (default: skip min(25%% of run, 10 s))",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def _num(value: Any, fmt: str = ".3f") -> str:
    return "-" if value is None else format(value, fmt)


def format_table(summary: dict[str, Any]) -> str:
    """A short human-readable rendering of a summary (what ``nwn analyze`` prints).

    Parameters
    ----------
    summary : dict
        As :func:`analysis.summary.summarize` returns it.

    Returns
    -------
    str

    Examples
    --------
    >>> import json
    >>> summary = json.load(open("tests/data/walk_small/summary.json"))
    >>> format_table(summary).splitlines()[0].startswith("run ")
    True
    """
    win = summary["window"]
    lines = [
        (
            f"run {summary['run']['path']}  kind {summary['kind']}  "
            f"window {win['t_start']:.2f}-{win['t_end']:.2f} s"
        )
    ]
    body = summary.get("body")
    if body:
        fell = f"yes at {body['fall_time']:.2f} s" if body["fell"] else "no"
        lines.append(
            f"net speed {_num(body['net_speed'])} m/s  displacement {_num(body['displacement'])} m  "
            f"path {_num(body['distance'])} m  "
            f"heading change {_num(body['heading_change'], '+.3f')} rad  "
            f"fell {fell}"
        )
    gait = summary.get("gait")
    if gait:
        lines.append(
            f"gait {gait['gait_class']} (by legs on the ground: {gait.get('ground_class', '-')})  "
            f"3L1 {_num(gait['lag_3L1'].get('mean'))} s  "
            f"phase rel. {gait['reference_leg']}"
        )
        evidence = gait.get("gait_evidence") or {}
        if "pair_synchrony" in evidence:
            lines.append(
                f"synchrony: diagonal triplets {_num(evidence.get('triplet_synchrony'), '.2f')}, "
                f"neighbouring diagonal pairs {_num(evidence.get('pair_synchrony'), '.2f')}, "
                f"outer diagonal pair {_num(evidence.get('outer_pair_synchrony'), '.2f')}"
            )
        version = gait.get("tetrapod_version")
        if version:
            lines.append(format_version(version))
        lines.append(f"{'leg':<4}{'steps':>6}{'period s':>10}{'duty':>7}{'phase':>7}")
        for leg, st in gait["legs"].items():
            lines.append(
                f"{leg:<4}{st['n_steps']:>6}{_num(st['period_mean']):>10}"
                f"{_num(st['duty_factor'], '.2f'):>7}{_num(gait['phase'].get(leg), '.2f'):>7}"
            )
    if gait:
        lines += format_sequences(gait.get("ipsilateral_sequence") or {})
    deaff = summary.get("deafferented")
    if deaff:
        ch = deaff["phase_channel"]
        lines.append(
            f"{ch} bursts (> {deaff['threshold_mV']:g} mV), phase rel. {deaff['reference_leg']}; "
            f"all in phase: {'yes' if deaff['all_in_phase'] else 'no'}"
        )
        lines.append(
            f"{'':<4}{ch:>24}{'retractor':>18}\n"
            f"{'leg':<4}{'bursts':>7}{'period s':>10}{'duty':>7}{'period s':>11}{'duty':>7}"
            f"{'phase':>8}{'lev:dep':>9}"
        )
        for leg, st in deaff["legs"].items():
            b = st[ch]
            r = st.get("retractor", {})
            lines.append(
                f"{leg:<4}{b['n_bursts']:>7}{_num(b['period_mean']):>10}{_num(b['duty'], '.2f'):>7}"
                f"{_num(r.get('period_mean')):>11}{_num(r.get('duty'), '.2f'):>7}"
                f"{_num(_signed_phase(st['phase']), '+.2f'):>8}{_num(st['levator_depressor_ratio'], '.2f'):>9}"
            )
        lines.append("(phase shown in -0.5..0.5: a leg slightly ahead of FL reads -0.01, not 0.99)")
    return "\n".join(lines)


def format_version(version: dict[str, Any]) -> str:
    """One line on the tetrapod's mirror-image version: window, last cycles, switches."""
    pairs = version.get("pairs") or {}
    scores = version.get("scores") or {}
    named = ", ".join(f"{name} ({' '.join(pairs.get(name, []))}) {_num(scores.get(name), '.2f')}"
                      for name in pairs)
    switches = version.get("switches") or []
    moved = "; ".join(f"{s['from']} -> {s['to']} at {s['t']:.1f} s" for s in switches) or "none"
    return (f"tetrapod version {version.get('version')} (pair synchrony: {named}); "
            f"last cycles {version.get('final')}; switches: {moved}")


def format_sequences(sequences: dict[str, Any]) -> list[str]:
    """One line per ipsilateral chain: the fraction of cycles in each swing order."""
    lines = []
    for label, seq in sequences.items():
        reverse = ">".join(reversed(seq["chain"]))
        lines.append(
            f"ipsilateral sequence {label} {_num(seq.get(label), '.2f')}, {reverse} "
            f"{_num(seq.get(reverse), '.2f')}, undecided {_num(seq.get('undecided'), '.2f')} "
            f"({seq['n_cycles']} cycles of {seq['chain'][0]})"
        )
    return lines


def _signed_phase(phase: float | None) -> float | None:
    if phase is None:
        return None
    return (phase + 0.5) % 1.0 - 0.5


def run_analyze(
    ns: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None
) -> int:
    """Run ``nwn analyze`` on parsed arguments.

    Parameters
    ----------
    ns : argparse.Namespace
    out, err : text streams, optional
        Default: stdout and stderr.

    Returns
    -------
    int
        0 on success; 2 with a one-line message for bad input (not a run directory, a window
        outside the run); 1 when the results cannot be written.
    """
    from analysis.run_dir import RunDirectoryError
    from analysis.summary import analyze
    from analysis.window import AnalysisWindowError

    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    try:
        summary = analyze(ns.dir, t_start=ns.t_start, quiet=ns.quiet or ns.json)
    except (RunDirectoryError, AnalysisWindowError) as exc:
        print(f"nwn analyze: error: {exc}", file=err)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"nwn analyze: error: cannot write results: {exc}", file=err)
        return EXIT_WRITE_FAILED
    if ns.json:
        print(json.dumps(summary, indent=2, allow_nan=False), file=out)
    elif not ns.quiet:
        print(format_table(summary), file=out)
    return 0


def register(sub) -> None:
    """Add ``analyze`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("analyze", help="recompute summary.json and plots of a run directory")
    add_analyze_arguments(p)
    p.set_defaults(func=run_analyze)
