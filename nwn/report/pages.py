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

    ``out`` must be a new file name or a page of nwn's own (checked before the page is built);
    everything read from the run directory is text in the page, and only files inside it are
    embedded (:mod:`nwn.report.html`).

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
    OutputError
        ``out`` is a folder, a link or a file that is not a page of nwn's own.
    """
    from analysis import RunDirectoryError

    path = Path(path)
    if not path.is_dir():
        raise UsageError(f"{path} is not a run directory or a sweep folder", _HERE)
    target = html.check_page(Path(out) if out else path / DEFAULT_NAME)
    try:
        if is_sweep(path):
            document = sweep_page(path)
        else:
            document = run_page(path, target, leg=leg, video=video, embed_video=embed_video)
    except RunDirectoryError as exc:
        raise UsageError(str(exc), _HERE) from None
    return html.write_page(target, document)


# ---------------------------------------------------------------- a run


def _schedule_text(points: Any) -> str:
    """``[[t, v], ...]`` as text (anything else as "—")."""
    if not isinstance(points, (list, tuple)) or not all(
            isinstance(p, (list, tuple)) and len(p) == 2 and all(isinstance(x, (int, float)) for x in p)
            for p in points) or not points:
        return "—"
    return ", ".join(f"{v:g} mV from {t:g} s" for t, v in points)


def _header(run, summary: dict, manifest) -> html.Markup:
    body, circuit, timing = manifest.body, manifest.circuit, manifest.timing
    velocity = manifest.settings.get("velocity")
    pairs = [
        ("experiment", manifest.experiment or "none (base circuit)"),
        ("circuit", f"{circuit.name} — {circuit.path}"),
        ("circuit hash", html.code(circuit.hash)),
        ("overlays", ", ".join(Path(o.path).name for o in circuit.overlays) or "none"),
        ("velocity schedule", _schedule_text(velocity.value if velocity is not None else None)),
        ("duration", f"{manifest.duration:g} s ({run.n_samples} samples of {run.dt:g} s)"),
        ("analysis window", f"{summary['window']['t_start']:g} – {summary['window']['t_end']:g} s"),
        ("seed", manifest.seed),
        ("body", ", ".join(f"{k} {v}" for k, v in (("", body.kind), ("posture", body.posture),
                                                    ("physics dt", body.physics_dt)) if v is not None)
         .strip() or "—"),
        *_world_pairs(manifest),
        ("real-time factor", f"{timing.real_time_factor:.2f}× ({timing.total_s:.1f} s wall clock)"),
        ("started", manifest.started or "—"),
        ("command", html.code(" ".join(manifest.command_line))),
        ("versions", ", ".join(f"{k} {v}" for k, v in manifest.versions.items() if v) or "—"),
    ]
    rows = [{"setting": k, "value": _schedule_text(v.value) if k == "velocity" and isinstance(v.value, list)
             else v.value, "from": v.source} for k, v in manifest.settings.items()]
    return html.key_values(pairs) + (html.table(rows, caption="Run settings and where each came from") if rows
                                     else "")


def _world_pairs(manifest) -> list[tuple[str, str]]:
    """The scene (name, description, file digest), the disturbances and the amputation of a run
    (plain text: :func:`html.key_values` escapes it)."""
    scene, push, slip = manifest.scene, manifest.world.push, manifest.world.slip
    pairs = []
    if scene is not None:
        pairs.append(("scene", f"{scene.name} — {scene.description} (SHA-256 {scene.sha256[:12]}…)"))
    if push is not None:
        force = ", ".join(f"{f:g}" for f in push.force)
        pairs.append(("push", f"({force}) N on the main body from {push.at:g} s for {push.duration:g} s"))
    if slip is not None:
        pairs.append(("slip", f"{slip.leg}'s foot friction {slip.friction:g} from {slip.at:g} s for "
                              f"{slip.duration:g} s"))
    cuts = manifest.body.amputation
    if cuts:
        pairs.append(("amputation", ", ".join(f"{leg} below the {cut}" for leg, cut in cuts.items())))
    return pairs


def _robustness_fragment(summary: dict) -> html.Markup | str:
    """Falls, height and attitude ranges, distance made good, stumbles and slips over the whole run."""
    import math

    r = summary.get("robustness")
    if not r:
        return ""

    def degrees(span: dict | None) -> str:
        return "—" if not span else f"{math.degrees(span['min']):.1f}° to {math.degrees(span['max']):.1f}°"

    fell = r.get("fell")
    facts = {"fell": "—" if fell is None else (f"yes, at {r['fall_time']:.2f} s" if fell else "no"),
             "height above the ground (m)": f"{r['height']['min']:.3f} – {r['height']['max']:.3f} "
                                            f"(mean {r['height']['mean']:.3f})",
             "roll": degrees(r.get("roll")), "pitch": degrees(r.get("pitch")),
             "distance made good (m)": f"{r['distance_made_good']:.3f}"}
    push = r.get("push")
    if push:
        facts["push"] = ("survived" if push["survived"] else
                         f"fell {push['fall_delay']:.2f} s after its start" if push["fell_after"] else
                         "fell before it" if push["fell_before"] else "the run ended during it")
    stumbles, slips = r.get("stumbles"), r.get("slips")
    if stumbles:
        facts["stumbles"] = f"{stumbles['count']} ({stumbles['missed_steps']} missed steps, {stumbles['hits']} hits)"
    if slips:
        facts["slips"] = str(slips["count"])
    rows = [{"leg": leg, "stumbles": (stumbles or {}).get("per_leg", {}).get(leg),
             "slips": (slips or {}).get("per_leg", {}).get(leg),
             "largest slide (m)": (slips or {}).get("largest_slide", {}).get(leg)}
            for leg in ((stumbles or slips or {}).get("per_leg") or {})]
    criteria = r.get("criteria") or {}
    note = html.note("Whole run, against the body's criteria (from its description): "
                     + "; ".join(f"{k} {v}" for k, v in criteria.items() if v) + ".")
    return html.key_values(list(facts.items())) + (html.table(rows, caption="Per leg") if rows else "") + note


def run_header(run, summary: dict) -> html.Markup:
    """The provenance of a run as an HTML fragment (the report's first section; ``Run._repr_html_``).

    Parameters
    ----------
    run : Run
    summary : dict

    Returns
    -------
    markupsafe.Markup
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
    return html.join(parts)


def _burst_tables(summary: dict) -> str:
    deaff = summary.get("deafferented")
    if not deaff:
        return ""
    channel = deaff.get("phase_channel")
    ratio = deaff.get("duty_ratio_channels")
    rows = []
    for leg, d in (deaff.get("legs") or {}).items():
        stats = d.get(channel) or {}
        row = {"leg": leg, f"{channel} bursts": stats.get("n_bursts"), "period (s)": stats.get("period_mean"),
               "duty": stats.get("duty"), "phase": d.get("phase")}
        if ratio:
            row[f"{ratio[0]}/{ratio[1]} duty"] = d.get("duty_ratio")
        rows.append(row)
    contra = [{"pair": k, "phase": v} for k, v in (deaff.get("contralateral_phase") or {}).items()]
    parts = [html.table(rows, caption=f"Motor-neuron bursts ({channel} > {deaff.get('threshold_mV', 0):g} mV) "
                        f"per leg; phases relative to {deaff.get('reference_leg')}")]
    if contra:
        parts.append(html.table(contra, caption="Contralateral burst phases (right relative to left)"))
    silent = deaff.get("legs_without_bursts") or []
    if silent:
        parts.append(html.note(f"Legs without bursts: {', '.join(silent)}."))
    return html.join(parts)


def _video_fragment(run_dir: Path, page: Path, manifest: dict, video: str | Path | None, embed: bool) -> str:
    """The run's video: the one given (by the user, e.g. ``nwn run --video``), else the
    manifest's ``video`` or an ``.mp4`` file, both only if they are files inside the run directory.
    Only a file inside the run directory (links resolved) is embedded."""
    candidates: list[Path] = []
    if video and Path(video).is_file():
        candidates.append(Path(video))
    recorded = manifest.video
    for name in ([recorded] if recorded else []) + sorted(p.name for p in run_dir.glob("*.mp4")):
        found = html.inside(run_dir, name)
        if found is not None:
            candidates.append(found)
    if not candidates:
        return ""
    chosen = candidates[0]
    href = os.path.relpath(chosen.resolve(), page.resolve().parent)
    inline = html.inside(run_dir, chosen.resolve()) if embed else None
    if embed and inline is None:
        return html.section("Video", html.note(f"{chosen.name} is not inside the run directory, so it is linked, "
                                               "not embedded."), html.video(Path(href).as_posix(), chosen.name))
    return html.section("Video", html.video(Path(href).as_posix(), caption=chosen.name, embed=inline))


def _pairs(topology) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(leg, reference) pairs from a topology: each contralateral partner relative to the
    first side's leg, each posterior leg relative to its anterior neighbour."""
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
             video: str | Path | None = None, embed_video: bool = False) -> html.Markup:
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
    markupsafe.Markup
        The document (:func:`nwn.report.html.page`).

    Raises
    ------
    UsageError
        ``leg`` is not a leg of the run.
    """
    from analysis import load_run, summarize
    from analysis.deafferented import activity
    from analysis.plots import bar_figure
    from analysis.report_plots import body_figure, leg_traces_figure
    from analysis.timeline import gait_windows
    from nwn.report.circuit import circuit_context, diagram_fragment, explorer_fragment, overlay_fragment

    run_dir = Path(run_dir)
    page = Path(page) if page else run_dir / DEFAULT_NAME
    run = load_run(run_dir)
    manifest = run.manifest
    leg = leg or run.legs[0]
    if leg not in run.legs:
        raise UsageError(f"--leg {leg}: not a leg of this run; legs: {', '.join(run.legs)}", _HERE)
    summary = summarize(run, t_start=_saved_window(run_dir, manifest))
    mark = summary["window"]["t_start"]
    t_range = (float(run.t[0]), float(run.t[-1] + run.dt))
    swing, mn = run.get("swing"), run.get("mn")
    walking = summary["kind"] == "walking"
    order = run.topology.plot_order()
    ctx, warnings = circuit_context(manifest)

    sections = [html.section("Run", _header(run, summary, manifest),
                             *(html.note(f"Warning: {w}") for w in warnings)),
                html.section("Overlays", overlay_fragment(ctx, manifest))]
    if walking and swing is not None:
        amputated = run.topology.amputated
        fig = bar_figure(run.t, swing, run.legs, "swing (black)", t_range, mark, order, absent=amputated)
        cut = (f" Amputated legs ({', '.join(amputated)}) are hatched: their controllers run on, but they have no "
               "foot to step with, so gait and phases are of the other legs.") if amputated else ""
        sections.append(html.section("Footfall", html.figure(
            fig, caption="Swing phases per leg (black); the dashed line is the start of the analysis window." + cut)))
        stepping = run.topology.stepping()
        columns = [run.legs.index(leg) for leg in stepping.legs]
        width = _window_width(summary)
        windows = gait_windows(swing[:, columns], run.t, stepping, width)
        sections.append(html.section("Gait", _gait_tables(summary, windows, width)))
        sections.append(_phase_section("Phases over time", run, swing, _pairs(run.topology.stepping()), t_range,
                                       mark, "step cycle", "swing"))
    elif mn is not None:
        channel = (summary.get("deafferented") or {}).get("phase_channel")
        active = activity(mn)[:, :, run.channel_index(channel)]
        fig = bar_figure(run.t, active, run.legs, f"{channel} motor neurons active (black)", t_range, mark, order)
        sections.append(html.section("Motor-neuron bursts", html.note(
            "The body is frozen (no stepping), so the bursts of the motor neurons take the footfall's place."),
            html.figure(fig, caption=f"{channel} > threshold per leg (black)."), _burst_tables(summary)))
        sections.append(_phase_section("Burst phases over time", run, active, _pairs(run.topology), t_range, mark,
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
        robustness = _robustness_fragment(summary)
        if robustness:
            sections.append(html.section("Robustness", robustness))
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
    return html.page(f"Run {run_dir.name}", [s for s in sections if s], subtitle, toc=True)


def _saved_window(run_dir: Path, manifest) -> float | None:
    """The analysis window's start the run was summarised with (summary.json, else the manifest)."""
    from analysis.bounded import JsonFileError, read_json
    from analysis.run_dir import SUMMARY_NAME, RunDirectoryError

    saved = run_dir / SUMMARY_NAME
    if saved.is_file():
        try:
            summary = read_json(saved)
        except JsonFileError as exc:  # it names the file and why
            raise RunDirectoryError(str(exc)) from None
        except OSError as exc:
            raise RunDirectoryError(f"{saved}: {exc.strerror or exc}") from None
        window = summary.get("window") if isinstance(summary, dict) else None
        t_start = window.get("t_start") if isinstance(window, dict) else None
        return float(t_start) if isinstance(t_start, (int, float)) and not isinstance(t_start, bool) else None
    return manifest.analysis.t_start


# ---------------------------------------------------------------- a sweep


def _read_results(folder: Path) -> list[dict[str, Any]]:
    """The rows of ``results.csv`` (UTF-8, within the table size limit; RunDirectoryError otherwise)."""
    import csv
    import io

    from analysis.bounded import JsonFileError, read_text
    from analysis.run_dir import RunDirectoryError

    path = folder / "results.csv"
    if not path.is_file():
        return []
    try:
        rows = list(csv.DictReader(io.StringIO(read_text(path), newline="")))
    except JsonFileError as exc:  # it names the file and why
        raise RunDirectoryError(str(exc)) from None
    except (OSError, csv.Error) as exc:
        raise RunDirectoryError(f"{path}: not a results table ({exc})") from None
    return [{str(k): _parsed(v) for k, v in row.items()} for row in rows]


def _parsed(text: Any) -> Any:
    if text is None or text == "":
        return None
    if isinstance(text, list):  # a row with more cells than the header (csv's rest key)
        return ", ".join(map(str, text))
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
        channel = run.topology.bursts.phase
        fig = small_bars(run.t, activity(mn)[:, :, run.channel_index(channel)], run.legs,
                         f"{run_dir.name}: {channel} bursts", row_order=run.topology.plot_order())
    else:
        return html.note(f"{run_dir.name}: nothing to plot")
    own = run_dir / DEFAULT_NAME
    link = html.link(f"{run_dir.name}/{DEFAULT_NAME}", "the run's page") if own.is_file() else None
    return html.figure_svg(fig, caption=link)


def sweep_page(folder: str | Path) -> html.Markup:
    """The HTML document of a sweep folder: the results table, then one small footfall per run.

    Parameters
    ----------
    folder : str or pathlib.Path

    Returns
    -------
    markupsafe.Markup
        The document (:func:`nwn.report.html.page`).

    Raises
    ------
    RunDirectoryError
        ``results.csv`` or ``results.md`` is not UTF-8, too large or not a table, or a run is
        incomplete.
    """
    from analysis.run_dir import TRACE_NAME

    folder = Path(folder)
    runs = sorted(p for p in folder.iterdir() if p.is_dir() and (p / TRACE_NAME).is_file())
    rows = _read_results(folder)
    intro = _markdown_intro(folder / "results.md")
    parts = [html.section("Sweep", *(html.paragraph(html.text_with_code(p)) for p in intro if not p.startswith("|")),
                          html.table(rows, caption="results.csv") if rows else html.note("No results.csv.")),
             html.section("Runs", html.note("One diagram per run, in the order of the table; black marks swing "
                                            "(walking) or the phase channel's bursts (frozen body)."),
                          html.grid((_small_multiple(r) for r in runs), columns=3))]
    return html.page(f"Sweep {folder.name}", parts, f"{len(runs)} runs")


def _markdown_intro(path: Path) -> list[str]:
    """The paragraphs after the title of ``results.md`` (the command and the columns)."""
    from analysis.bounded import JsonFileError, read_text
    from analysis.run_dir import RunDirectoryError

    if not path.is_file():
        return []
    try:
        return read_text(path).split("\n\n")[1:3]
    except JsonFileError as exc:  # it names the file and why
        raise RunDirectoryError(str(exc)) from None
    except OSError as exc:
        raise RunDirectoryError(f"{path}: {exc.strerror or exc}") from None
