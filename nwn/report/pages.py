"""``nwn report``: one self-contained HTML page for a run directory or a sweep folder.

A run page has the run's provenance (experiment, circuit hash, overlays and what they change,
velocity schedule, duration, seed, body, real-time factor, versions), the footfall plot (motor
neuron bursts for a frozen body), the gait per leg and per time window, phases over time, the
body's path and attitude, one leg's joint angles and motor neurons, that leg's groups with a
link to the circuit's explorer page (written beside the report) and the run's video. A sweep
page has the results table and a small footfall per run. Pages are written with
:mod:`nwn.report.html`: no network, figures inline.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from nwn.errors import UsageError
from nwn.report import html
from nwn_dsl.errors import Location

__all__ = ["DEFAULT_NAME", "is_sweep", "run_header", "run_page", "sweep_page", "write_report"]

DEFAULT_NAME = "report.html"
#: Shortest window of the gait-class timeline (s), and its least number of step periods.
GAIT_WINDOW = 5.0
WINDOW_PERIODS = 3
_HERE = Location("nwn report")


# ---------------------------------------------------------------- entry points


def is_sweep(path: Path) -> bool:
    """Whether ``path`` is a sweep folder: ``results.csv`` of ``nwn sweep``, or run directories below and no trace.

    Parameters
    ----------
    path : pathlib.Path

    Returns
    -------
    bool
    """
    from analysis.run_dir import TRACE_NAME

    if (path / TRACE_NAME).is_file():
        return False
    return (path / "results.csv").is_file() or any((p / TRACE_NAME).is_file() for p in path.iterdir() if p.is_dir())


def write_report(path: str | Path, out: str | Path | None = None, leg: str | None = None,
                 video: str | Path | None = None, embed_video: bool = False) -> Path:
    """Write the page of a run directory or a sweep folder (``nwn report``).

    Parameters
    ----------
    path : str or pathlib.Path
    out : str or pathlib.Path, optional
        Default: ``PATH/report.html``.
    leg : str, optional
        The leg whose traces and circuit are shown (default: the first).
    video : str or pathlib.Path, optional
    embed_video : bool, optional

    Returns
    -------
    pathlib.Path

    Raises
    ------
    UsageError
        ``path`` is neither, ``leg`` is not a leg of the run, or the run directory is
        incomplete or changed.
    """
    from analysis import RunDirectoryError

    path = Path(path)
    if not path.is_dir():
        raise UsageError(f"{path} is not a run directory or a sweep folder", _HERE)
    target = Path(out) if out else path / DEFAULT_NAME
    try:
        if is_sweep(path):
            document = sweep_page(path)
        else:
            document = run_page(path, target, leg=leg, video=video, embed_video=embed_video)
    except RunDirectoryError as exc:
        raise UsageError(str(exc), _HERE) from None
    return html.write_page(target, document)


# ---------------------------------------------------------------- a run


def _schedule_text(points: Sequence[Sequence[float]] | None) -> str:
    if not points:
        return "—"
    return ", ".join(f"{v:g} mV from {t:g} s" for t, v in points)


def _header(run, summary: dict, manifest) -> str:
    body, circuit, timing = manifest.body, manifest.circuit, manifest.timing
    velocity = manifest.settings.get("velocity")
    pairs = [
        ("experiment", manifest.experiment or "none (base circuit)"),
        ("circuit", f"{circuit.name} — {circuit.path}"),
        ("circuit hash", f"<code>{html.escape(circuit.hash)}</code>"),
        ("overlays", ", ".join(Path(o.path).name for o in circuit.overlays) or "none"),
        ("velocity schedule", _schedule_text(velocity.value if velocity is not None else None)),
        ("duration", f"{manifest.duration:g} s ({run.n_samples} samples of {run.dt:g} s)"),
        ("analysis window", f"{summary['window']['t_start']:g} – {summary['window']['t_end']:g} s"),
        ("seed", manifest.seed),
        ("body", ", ".join(f"{k} {v}" for k, v in (("", body.kind), ("posture", body.posture),
                                                    ("physics dt", body.physics_dt)) if v is not None)
         .strip() or "—"),
        ("real-time factor", f"{timing.real_time_factor:.2f}× ({timing.total_s:.1f} s wall clock)"),
        ("started", manifest.started or "—"),
        ("command", f"<code>{html.escape(' '.join(manifest.command_line))}</code>"),
        ("versions", ", ".join(f"{k} {v}" for k, v in manifest.versions.items() if v) or "—"),
    ]
    rows = [{"setting": k, "value": _schedule_text(v.value) if k == "velocity" and isinstance(v.value, list)
             else v.value, "from": v.source} for k, v in manifest.settings.items()]
    return html.key_values(pairs) + (html.table(rows, caption="Run settings and where each came from") if rows
                                     else "")


def run_header(run, summary: dict) -> str:
    """The provenance of a run as an HTML fragment (the report's first section; ``Run._repr_html_``).

    Parameters
    ----------
    run : Run
    summary : dict

    Returns
    -------
    str
        An HTML fragment (every value escaped).
    """
    return html.key_values([("run", str(run.path))]) + _header(run, summary, run.manifest)


def _window_width(summary: dict) -> float:
    """Gait-class windows of at least :data:`GAIT_WINDOW` s and at least three step periods (a
    class needs a few steps of every leg)."""
    import math

    periods = [s.get("period_mean") for s in ((summary.get("gait") or {}).get("legs") or {}).values()]
    finite = sorted(p for p in periods if isinstance(p, (int, float)) and math.isfinite(p))
    typical = finite[len(finite) // 2] if finite else 0.0
    return float(max(GAIT_WINDOW, math.ceil(WINDOW_PERIODS * typical)))


def _gait_tables(summary: dict, windows: list[dict], width: float) -> str:
    gait = summary.get("gait")
    if not gait:
        return html.note("No swing phases in the analysis window, so there is no gait to describe.")
    phase = gait.get("phase") or {}
    rows = [{"leg": leg, "steps": s.get("n_steps"), "period (s)": s.get("period_mean"),
             "swing (s)": s.get("swing_mean"), "stance (s)": s.get("stance_mean"), "duty": s.get("duty_factor"),
             f"phase vs {gait.get('reference_leg', '')}": phase.get(leg)} for leg, s in gait["legs"].items()]
    parts = [html.paragraph(f"Gait class over the analysis window: {gait.get('gait_class')} "
                            f"(by legs on the ground: {gait.get('ground_class')})."),
             html.table(rows, caption="Per leg, over the analysis window (phases in cycles of the reference leg)")]
    pairs = [{"pair": k, "kind": kind, "phase": v, "concentration": (gait.get("phase_concentration") or {}).get(k)}
             for kind, key in (("contralateral", "contralateral_phase"), ("ipsilateral", "ipsilateral_phase"))
             for k, v in (gait.get(key) or {}).items()]
    if pairs:
        parts.append(html.table(pairs, caption="Phase of a leg's swing onset in its reference leg's cycle "
                                "(leg/reference; 0.5 is anti-phase; concentration 1 is perfectly regular)"))
    if windows:
        parts.append(html.table([{"window (s)": f"{w['t_start']:g}–{w['t_end']:g}", "gait class": w["gait_class"],
                                  "by legs on the ground": w["ground_class"], "most legs in swing": w["max_in_swing"]}
                                 for w in windows],
                                caption=f"Gait class in windows of {width:g} s (at least {WINDOW_PERIODS} step "
                                        "periods each)"))
    return "".join(parts)


def _burst_tables(summary: dict) -> str:
    deaff = summary.get("deafferented")
    if not deaff:
        return ""
    channel = deaff.get("phase_channel", "depressor")
    rows = []
    for leg, d in (deaff.get("legs") or {}).items():
        stats = d.get(channel) or {}
        rows.append({"leg": leg, f"{channel} bursts": stats.get("n_bursts"), "period (s)": stats.get("period_mean"),
                     "duty": stats.get("duty"), "phase": d.get("phase"),
                     "levator/depressor": d.get("levator_depressor_ratio")})
    contra = [{"pair": k, "phase": v} for k, v in (deaff.get("contralateral_phase") or {}).items()]
    parts = [html.table(rows, caption=f"Motor-neuron bursts ({channel} > {deaff.get('threshold_mV', 0):g} mV) "
                        f"per leg; phases relative to {deaff.get('reference_leg')}")]
    if contra:
        parts.append(html.table(contra, caption="Contralateral burst phases (right relative to left)"))
    silent = deaff.get("legs_without_bursts") or []
    if silent:
        parts.append(html.note(f"Legs without bursts: {', '.join(silent)}."))
    return "".join(parts)


def _video_fragment(run_dir: Path, page: Path, manifest, video: str | Path | None, embed: bool) -> str:
    candidates = [Path(video)] if video else []
    if manifest.video:
        recorded = Path(manifest.video)
        candidates.append(recorded if recorded.is_absolute() else run_dir / recorded)
    candidates += sorted(run_dir.glob("*.mp4"))
    found = next((c for c in candidates if c.is_file()), None)
    if found is None:
        return ""
    href = os.path.relpath(found.resolve(), page.resolve().parent)
    return html.section("Video", html.video(Path(href).as_posix(), caption=f"{found.name}",
                                            embed=found if embed else None))


def _pairs(run) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(leg, reference) pairs from the run's topology: each contralateral partner relative to the
    first side's leg, each posterior leg relative to its anterior neighbour."""
    topology = run.topology
    return ([(b, a) for a, b in topology.contralateral_pairs()],
            [(post, ant) for ant, post in topology.ipsilateral_pairs()])


def _phase_section(title: str, run, active, pairs, t_range, mark, cycle: str, event: str) -> str:
    """Contralateral and ipsilateral phases per cycle of ``active`` (swing or bursts) over time."""
    from analysis.report_plots import phase_series_figure
    from analysis.timeline import pair_phase_series

    contra, ipsi = pairs
    groups = {"contralateral (right relative to left)": pair_phase_series(active, run.t, run.legs, contra),
              "ipsilateral (rear relative to front neighbour)": pair_phase_series(active, run.t, run.legs, ipsi)}
    return html.section(title, html.figure(
        phase_series_figure(groups, t_range, mark),
        caption=f"Each point is one {cycle} of the reference leg, placed at its start: where in that cycle the "
                f"other leg's {event} began."))


def run_page(run_dir: str | Path, page: str | Path | None = None, leg: str | None = None,
             video: str | Path | None = None, embed_video: bool = False) -> str:
    """The HTML document of one run directory.

    Parameters
    ----------
    run_dir : str or pathlib.Path
    page : str or pathlib.Path, optional
        Where the page will live, for relative links.
    leg : str, optional
    video : str or pathlib.Path, optional
    embed_video : bool, optional

    Returns
    -------
    str

    Raises
    ------
    UsageError
        ``leg`` is not a leg of the run.
    """
    import json

    from analysis import load_run, summarize
    from analysis.deafferented import activity
    from analysis.plots import bar_figure
    from analysis.report_plots import body_figure, leg_traces_figure
    from analysis.run_dir import SUMMARY_NAME
    from analysis.timeline import gait_windows
    from nwn.report.circuit import circuit_context, diagram_fragment, explorer_fragment, overlay_fragment

    run_dir = Path(run_dir)
    page = Path(page) if page else run_dir / DEFAULT_NAME
    run = load_run(run_dir)
    manifest = run.manifest
    leg = leg or run.legs[0]
    if leg not in run.legs:
        raise UsageError(f"--leg {leg}: not a leg of this run; legs: {', '.join(run.legs)}", _HERE)
    saved = run_dir / SUMMARY_NAME
    t_start = json.loads(saved.read_text())["window"]["t_start"] if saved.is_file() \
        else manifest.analysis.t_start
    summary = summarize(run, t_start=t_start)
    mark = summary["window"]["t_start"]
    t_range = (float(run.t[0]), float(run.t[-1] + run.dt))
    swing, mn = run.get("swing"), run.get("mn")
    walking = summary["kind"] == "walking"
    order = run.topology.plot_order()
    ctx, warnings = circuit_context(manifest)

    sections = [html.section("Run", _header(run, summary, manifest),
                             "".join(html.note(f"Warning: {w}") for w in warnings)),
                html.section("Overlays", overlay_fragment(ctx, manifest))]
    if walking and swing is not None:
        fig = bar_figure(run.t, swing, run.legs, "swing (black)", t_range, mark, order)
        sections.append(html.section("Footfall", html.figure(
            fig, caption="Swing phases per leg (black); the dashed line is the start of the analysis window.")))
        width = _window_width(summary)
        windows = gait_windows(swing, run.t, run.topology, width)
        sections.append(html.section("Gait", _gait_tables(summary, windows, width)))
        sections.append(_phase_section("Phases over time", run, swing, _pairs(run), t_range, mark,
                                       "step cycle", "swing"))
    elif mn is not None:
        channel = (summary.get("deafferented") or {}).get("phase_channel", "depressor")
        active = activity(mn)[:, :, run.channel_index(channel)]
        fig = bar_figure(run.t, active, run.legs, f"{channel} motor neurons active (black)", t_range, mark, order)
        sections.append(html.section("Motor-neuron bursts", html.note(
            "The body is frozen (no stepping), so the bursts of the motor neurons take the footfall's place."),
            html.figure(fig, caption=f"{channel} > threshold per leg (black)."), _burst_tables(summary)))
        sections.append(_phase_section("Burst phases over time", run, active, _pairs(run), t_range, mark,
                                       f"{channel} burst cycle", "burst"))
    pos = run.get("body_pos")
    if walking and pos is not None:
        body = summary.get("body") or {}
        labels = {"net_speed": "net speed (m/s)", "mean_speed": "mean speed (m/s)", "distance": "distance (m)",
                  "displacement": "displacement (m)", "heading_change": "heading change (rad)",
                  "mean_height": "mean height (m)", "fell": "fell", "fall_time": "fall time (s)"}
        facts = {label: body.get(k) for k, label in labels.items() if k in body}
        sections.append(html.section("Body", html.figure(
            body_figure(run.t, pos, run.get("body_rpy"), mark), fmt="png",
            caption="Path of the body seen from above, and its height, roll and pitch."),
            html.key_values(facts) if facts else ""))
    li = run.leg_index(leg)
    joints = run.get("joint_pos")
    joint_names = run.topology.joint_names
    fig = leg_traces_figure(run.t, None if joints is None else joints[:, li, :], joint_names,
                            None if mn is None else mn[:, li, :], run.mn_channels, leg,
                            swing[:, li] if swing is not None and swing[:, li].any() else None, t_range)
    sections.append(html.section(f"Leg {leg}", html.figure(
        fig, fmt="png", caption=f"Joint angles and motor-neuron outputs of {leg} (choose another leg with --leg).")))
    sections.append(html.section(f"Circuit of {leg}", explorer_fragment(ctx, run_dir, page),
                                 diagram_fragment(ctx, leg)))
    sections.append(_video_fragment(run_dir, page, manifest, video, embed_video))
    gait = (summary.get("gait") or {}).get("gait_class")
    subtitle = " · ".join(p for p in (manifest.experiment or "base circuit",
                                      f"{manifest.duration:g} s",
                                      f"body {manifest.body.kind}",
                                      f"gait {gait}" if gait else "") if p)
    return html.page(f"Run {run_dir.name}", "".join(sections), subtitle, toc=True)


# ---------------------------------------------------------------- a sweep


def _read_results(folder: Path) -> list[dict[str, Any]]:
    import csv

    path = folder / "results.csv"
    if not path.is_file():
        return []
    with path.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return [{k: _number(v) for k, v in row.items()} for row in rows]


def _number(text: str) -> Any:
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def _small_multiple(run_dir: Path) -> str:
    from analysis import load_run
    from analysis.deafferented import activity
    from analysis.report_plots import small_bars

    run = load_run(run_dir)
    swing, mn = run.get("swing"), run.get("mn")
    if run.has_body_motion and swing is not None:
        fig = small_bars(run.t, swing, run.legs, f"{run_dir.name}: swing", row_order=run.topology.plot_order())
    elif mn is not None:
        channel = "depressor" if "depressor" in run.mn_channels else run.mn_channels[0]
        fig = small_bars(run.t, activity(mn)[:, :, run.channel_index(channel)], run.legs,
                         f"{run_dir.name}: {channel} bursts", row_order=run.topology.plot_order())
    else:
        return html.note(f"{run_dir.name}: nothing to plot")
    own = run_dir / DEFAULT_NAME
    link = html.link(f"{run_dir.name}/{DEFAULT_NAME}", "the run's page") if own.is_file() else None
    return html.figure_svg(fig, caption_html=link)


def _markdown_paragraph(text: str) -> str:
    """A paragraph of results.md: plain text with `code` spans."""
    pieces = text.strip().split("`")
    inner = "".join(f"<code>{html.escape(p)}</code>" if k % 2 else html.escape(p) for k, p in enumerate(pieces))
    return f"<p>{inner}</p>\n"


def sweep_page(folder: str | Path) -> str:
    """The HTML document of a sweep folder: the results table, then one small footfall per run.

    Parameters
    ----------
    folder : str or pathlib.Path

    Returns
    -------
    str
    """
    from analysis.run_dir import TRACE_NAME

    folder = Path(folder)
    runs = sorted(p for p in folder.iterdir() if p.is_dir() and (p / TRACE_NAME).is_file())
    rows = _read_results(folder)
    md = folder / "results.md"
    intro = md.read_text(encoding="utf-8").split("\n\n")[1:3] if md.is_file() else []
    parts = [html.section("Sweep", *(_markdown_paragraph(p) for p in intro if not p.startswith("|")),
                          html.table(rows, caption="results.csv") if rows else html.note("No results.csv.")),
             html.section("Runs", html.note("One diagram per run, in the order of the table; black marks swing "
                                            "(walking) or depressor bursts (frozen body)."),
                          html.grid((_small_multiple(r) for r in runs), columns=3))]
    return html.page(f"Sweep {folder.name}", "".join(parts), f"{len(runs)} runs")
