"""The README and UNSUPPORTED.md of an export folder."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from .coverage import APPROXIMATE, COVERAGE, NOT_EXPORTED, unsupported

__all__ = ["readme", "unsupported_markdown"]


def _section(title: str, rows: Sequence[tuple[str, str]]) -> list[str]:
    if not rows:
        return []
    return [f"## {title}", "", "| construct | why |", "|---|---|",
            *(f"| `{key}` | {text} |" for key, text in rows), ""]


def unsupported_markdown(measured: Mapping[str, str] | None = None) -> str:
    """What of the language has no exact LEMS form in this export, and why.

    ``measured`` adds measured differences to the approximate constructs (construct → text).

    Returns
    -------
    str
        The text of UNSUPPORTED.md.
    """
    gaps = unsupported()
    measured = dict(measured or {})
    approx = [(k, e.how + (f" Measured: {measured[k]}." if k in measured else "")) for k, e in gaps.items()
              if e.status == APPROXIMATE]
    missing = [(k, e.how) for k, e in gaps.items() if e.status == NOT_EXPORTED]
    lines = ["# What does not export", "",
             "Every construct of the nwn circuit language either exports exactly to LEMS (the "
             f"{sum(1 for e in COVERAGE.values() if e.status != NOT_EXPORTED and e.status != APPROXIMATE)} "
             "constructs listed as exported in docs/interchange.md) or is listed here. Constructs are "
             "named as the language's registries name them (kinds, schema fields, operators, "
             "functions, document and run keys).", "",
             *_section("Approximate", approx), *_section("Not exported", missing)]
    return "\n".join(lines)


def readme(*, name: str, description: str, circuit: str, overlays: Sequence[str], params: Mapping[str, float],
           experiment: str | None, content_hash: str, settings: Mapping[str, Mapping], instances: Sequence[str],
           held_body: str | None, files: Mapping[str, str], lems_file: str, output_file: str, micro_steps: int,
           dt: float, steps: int, units: int, connections: int, recorded: int, version: str) -> str:
    """The README of an export: what it was made from and how to run it.

    Returns
    -------
    str
        The text of README.md.
    """
    def code(x: object) -> str:
        return f"`{x}`"

    rows = [("circuit", code(circuit)), ("overlays", ", ".join(code(o) for o in overlays) or "none"),
            ("experiment", code(experiment) if experiment else "none"),
            ("parameters set", ", ".join(f"`{k}={v:g}`" for k, v in params.items()) or "none"),
            ("content hash", code(content_hash)),
            ("part", ", ".join(code(i) for i in instances) + " and the global units" if instances else "whole circuit"),
            ("units", str(units)), ("nwn", code(version))]
    lines = [f"# {name}: nwn circuit in NeuroML2/LEMS", "", description.strip(), "",
             "Exported by `nwn export --format neuroml` (docs/interchange.md). nwn's compiled step "
             "(docs/language.md, \"One step, exactly\") runs here as LEMS dynamics, exactly: every "
             f"nwn step of {dt:g} s is {micro_steps} LEMS steps of {dt / micro_steps:.6g} s (the "
             "*micro-steps*); the state after nwn step n is the state after LEMS step "
             f"{micro_steps}·n.", "", "| | |", "|---|---|", *(f"| {k} | {v} |" for k, v in rows), "",
             "## Run settings", "", "| setting | value | from |", "|---|---|---|",
             *(f"| {k} | `{s.get('value')}` | {s.get('source')} |" for k, s in settings.items()), ""]
    if held_body:
        lines += [f"The run's body is simulated; the export holds its sensors at the posture ({held_body}). "
                  "The closed loop is not part of the export (UNSUPPORTED.md).", ""]
    lines += ["## Run it", "", "```", f"pynml {lems_file} -nogui        # or: jnml {lems_file} -nogui", "```", "",
              f"jNeuroML writes `{output_file}`: time, then one column per recorded unit ({recorded}; the "
              f"order is `columns` in the units file), one row per LEMS step ({steps * micro_steps} rows after "
              f"the initial one for {steps} nwn steps). Rows {micro_steps}, {2 * micro_steps}, … are the "
              "states after each nwn step; values are written as 32-bit floats.", "",
              f"jNeuroML advances {units + 2 * connections} components (the units and both ends of each of "
              f"the {connections} connections) {micro_steps} times per nwn step, some 3 µs each: expect "
              f"about {(units + 2 * connections) * micro_steps / dt * 3e-6:.0f} s of CPU per simulated "
              "second (docs/interchange.md).", "",
              "## Files", "", "| file | what |", "|---|---|", *(f"| `{f}` | {w} |" for f, w in files.items()), ""]
    return "\n".join(lines)
