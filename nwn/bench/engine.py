"""Engine benchmark: a synthetic circuit, the fast engine against the naive one.

The synthetic circuit is generated as YAML text and goes through the ordinary loader and
compiler, so the benchmark measures exactly what users run. Its instances and the relations
between them are data (``circuits/benchmarks/synthetic.yaml``, shaped like a hexapod
controller: instances joined by ipsilateral and contralateral relations); the module is drawn at
random for the requested size, with leaky and band-pass units, sparse synapses of both signs,
conditions in several phases, state-dependent currents, and injections between neighbours.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

__all__ = ["LAYOUT_FILE", "TARGETS", "SyntheticLayout", "SyntheticShape", "benchmark_circuit", "figures",
           "format_figures", "format_results", "run_benchmarks", "synthetic_circuit_text", "synthetic_layout",
           "write_synthetic_circuit"]

#: The synthetic circuit's instances and relations, relative to the circuit library.
LAYOUT_FILE = "benchmarks/synthetic.yaml"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SyntheticRelation(_Strict):
    """A relation of the synthetic circuit: its two roles and its instance pairs."""

    roles: tuple[str, str]
    pairs: list[tuple[str, str]] = Field(min_length=1)


class SyntheticLayout(_Strict):
    """The instances of the synthetic circuit and the relations its couplings run over.

    Attributes
    ----------
    instances
        Instance names of the one module, in order.
    relations
        Relation name to roles and pairs; couplings alternate between them in this order.
    """

    nwn_bench_circuit: Literal[1]
    instances: list[str] = Field(min_length=1)
    relations: dict[str, SyntheticRelation] = Field(min_length=1)


def synthetic_layout(path: str | Path | None = None) -> SyntheticLayout:
    """Read the synthetic circuit's instances and relations.

    Parameters
    ----------
    path
        The layout file; None: ``benchmarks/synthetic.yaml`` of the packaged circuit library.

    Returns
    -------
    SyntheticLayout
        The validated layout.

    Raises
    ------
    CircuitError
        The file is not a valid layout (every problem with its ``file:line:col``).

    Examples
    --------
    >>> layout = synthetic_layout()
    >>> len(layout.instances), sorted(layout.relations)
    (6, ['contra', 'ipsi'])
    """
    from nwn_dsl.documents import load_document
    from nwn_dsl.library import library_path

    return load_document(library_path(LAYOUT_FILE) if path is None else path, SyntheticLayout,
                         "synthetic benchmark circuit")


@dataclass(frozen=True)
class SyntheticShape:
    """Size of the synthetic circuit (totals over its instances).

    Attributes
    ----------
    units, synapses, conditions, bandpass, injections : int
    seed : int
        Draws the module.
    """

    units: int = 2000
    synapses: int = 2500
    conditions: int = 120
    bandpass: int = 60
    injections: int = 60
    seed: int = 1


def synthetic_circuit_text(shape: SyntheticShape = SyntheticShape(),
                           layout: SyntheticLayout | None = None) -> tuple[str, str]:
    """YAML of the synthetic circuit: ``(circuit document, module document)``.

    Parameters
    ----------
    shape
        The totals to draw (units, synapses, conditions, band-pass units, injections) and the seed.
    layout
        Instances and relations; None: :func:`synthetic_layout`.

    Returns
    -------
    tuple of str
        The circuit document (it includes ``cell.yaml``) and the module document ``cell.yaml``.

    Examples
    --------
    >>> circuit, module = synthetic_circuit_text(SyntheticShape(units=180, synapses=120, conditions=6,
    ...                                                         bandpass=6, injections=14))
    >>> circuit.splitlines()[1], module.splitlines()[1]
    ('circuit: synthetic', 'module: cell')
    >>> sum(line.startswith("  - {name: k") for line in circuit.splitlines())  # ipsi (8), contra (6)
    2
    """
    layout = synthetic_layout() if layout is None else layout
    rng = np.random.default_rng(shape.seed)
    n_inst = len(layout.instances)
    per = shape.units // n_inst
    n_bp = shape.bandpass // n_inst
    n_syn = shape.synapses // n_inst
    n_cond = shape.conditions // n_inst
    names = [f"u{i}" for i in range(per)]
    module = ["nwn: 1", "module: cell", "params: {drive: 20, threshold: 10}",
              f"ports: [{', '.join(names[:4])}]", "units:"]
    for i, name in enumerate(names):
        if i < n_bp:
            module.append(f"  - {{name: {name}, kind: bandpass, bandpass: {{rise: 0.0001, fall: 0.1}}}}")
        elif i < n_bp + 20:
            module.append(f"  - {{name: {name}, iapp: drive * (1 + 0.1 * {i % 7}) - 0.2 * u{(i * 7) % per}}}")
        else:
            module.append(f"  - {{name: {name}, cm: {4 if i % 5 else 6}}}")
    # Each unit is excitatory or inhibitory (Dale's law); synapses pick random pre/post pairs.
    signs = rng.random(per) < 0.7
    pairs: set[tuple[int, int]] = set()
    while len(pairs) < n_syn:
        pre, post = (int(x) for x in rng.integers(0, per, 2))
        if pre != post:
            pairs.add((pre, post))
    module.append("synapses:")
    for pre, post in sorted(pairs):
        arrow = "->" if signs[pre] else "-|"
        module.append(f"  u{pre} {arrow} u{post}: {round(float(rng.uniform(0.05, 2.0)), 4)}")
    module.append("conditions:")
    phases = ("pre", "post", "before_clip", "after_clip")
    for c in range(n_cond):
        a, b, t = (int(x) for x in rng.integers(n_bp + 20, per, 3))
        phase = phases[c % len(phases)]
        if c % 2:
            action = f"iapp: {{u{t}: {round(float(rng.uniform(0, 30)), 3)}}}"
        else:
            action = f"set: {{u{t}: 0.5 * u{t} + 1}}"
        module.append(f"  - {{name: c{c}, phase: {phase}, when: u{a} > u{b} + threshold and u{b} < 40, {action}}}")
    module.append("outputs:")
    module.append("  - {name: out, expr: u0 - u1}")
    circuit = ["nwn: 1", "circuit: synthetic", "include: [cell.yaml]",
               "dynamics: {steps_per_tick: 10, cm: 4, range: [0, 60], output_range: [0, 60], input_cap: 90}",
               "params: {gain: 0.5}",
               "instances:", "  module: cell", f"  names: [{', '.join(layout.instances)}]",
               "relations:"]
    for name, relation in layout.relations.items():
        pairs = ", ".join(f"[{a}, {b}]" for a, b in relation.pairs)
        circuit.append(f"  {name}: {{roles: [{', '.join(relation.roles)}], pairs: [{pairs}]}}")
    circuit.append("couplings:")
    # Each coupling runs both directions over every pair of its relation; the relations alternate.
    relations = list(layout.relations.items())
    k = injections = 0
    while injections < shape.injections:
        rel, relation = relations[k % len(relations)]
        injections += 2 * len(relation.pairs)
        circuit.append(f"  - {{name: k{k}, relation: {rel}, both: true, source: u{k % 4}, target: u{(k + 1) % 4}, "
                       f"gain: gain, reset: {'true' if k == 0 else 'false'}}}")
        k += 1
    return "\n".join(circuit) + "\n", "\n".join(module) + "\n"


def write_synthetic_circuit(folder: Path, shape: SyntheticShape = SyntheticShape()) -> Path:
    """Write the synthetic circuit (``synthetic.yaml`` and ``cell.yaml``) into ``folder``.

    Parameters
    ----------
    folder : pathlib.Path
    shape : SyntheticShape, optional

    Returns
    -------
    pathlib.Path
        The circuit file.
    """
    circuit, module = synthetic_circuit_text(shape)
    (folder / "cell.yaml").write_text(module)
    path = folder / "synthetic.yaml"
    path.write_text(circuit)
    return path


def _time_per_step(run, steps_per_call: int, repeats: int, clock=time.perf_counter) -> float:
    """Best of ``repeats`` calls; ``clock`` is wall time, or ``time.process_time`` for the CPU
    time of this process (robust on a shared machine, for single-threaded work)."""
    run(1)
    best = np.inf
    for _ in range(repeats):
        start = clock()
        run(steps_per_call)
        best = min(best, clock() - start)
    return best / steps_per_call


def benchmark_circuit(compiled, ticks: int = 200, batches: tuple[int, ...] = (16, 64), naive_ticks: int = 20,
                      repeats: int = 5) -> dict:
    """Time the fast engine (single copy and batches) and the naive engine on one circuit.

    Each timing is the best of ``repeats`` calls, per step; the engines' results are checked
    equal first.

    Parameters
    ----------
    compiled : CompiledCircuit
    ticks : int, optional
        Control ticks per timed call.
    batches : tuple of int, optional
        Batch sizes timed besides one copy.
    naive_ticks : int, optional
    repeats : int, optional

    Returns
    -------
    dict
        Seconds per step of each engine and batch, and the speed-ups.

    Raises
    ------
    AssertionError
        The fast and the naive engine disagree.
    """
    from simulate.engine import Engine
    from simulate.naive import NaiveEngine
    from simulate.parallel import ParallelEngine

    spt = compiled.steps_per_tick
    fast = Engine(compiled, batch=1, specialise=False)
    special = Engine(compiled, batch=1, specialise=True)
    naive = NaiveEngine(compiled)
    for _ in range(naive_ticks):
        out_fast = fast.tick()[0]
        out_naive = naive.tick()
        out_special = special.tick()[0]
        if not (np.array_equal(fast.v[0], naive.v) and np.array_equal(out_fast, out_naive)
                and np.array_equal(special.v[0], naive.v) and np.array_equal(out_special, out_naive)):
            raise AssertionError("fast and naive engines disagree; the benchmark is invalid")
    identical_steps = naive_ticks * spt
    result = {
        "units": compiled.n_units,
        "summary": {k: v for k, v in compiled.summary().items() if k in ("synapses", "conditions",
                                                                         "condition_instances", "injections")},
        "bandpass": int(len(compiled.bandpass_units)),
        "identical_steps_checked": identical_steps,
        "single_us": 1e6 * _time_per_step(fast.run, ticks, repeats) / spt,
        "single_us_cpu": 1e6 * _time_per_step(fast.run, ticks, repeats, time.process_time) / spt,
        "single_generated": special._run_ticks is not fast._run_ticks,
        "single_us_generated": 1e6 * _time_per_step(special.run, ticks, repeats) / spt,
        "single_us_generated_cpu": 1e6 * _time_per_step(special.run, ticks, repeats, time.process_time) / spt,
        "naive_us": 1e6 * _time_per_step(lambda n: [naive.tick() for _ in range(n)], max(2, naive_ticks // 4),
                                         2) / spt,
        "batch_us_per_copy": {},
    }
    result["parallel_us_per_copy"] = {}
    for b in batches:
        engine = Engine(compiled, batch=b)
        result.setdefault("tile_width", {})[b] = engine._lowered.layout.width
        per_step = _time_per_step(engine.run, max(10, ticks // 4), repeats) / spt
        result["batch_us_per_copy"][b] = 1e6 * per_step / b
        per_step = _time_per_step(engine.run, max(10, ticks // 4), repeats, time.process_time) / spt
        result.setdefault("batch_us_per_copy_cpu", {})[b] = 1e6 * per_step / b
        parallel = ParallelEngine(compiled, batch=b)
        check = Engine(compiled, batch=b)
        if not np.array_equal(parallel.run(5)[0], check.run(5)[0]) or not np.array_equal(parallel.v, check.v):
            raise AssertionError("the parallel engine disagrees with the single-thread engine")
        per_step = _time_per_step(parallel.run, max(10, ticks // 4), repeats) / spt
        result["parallel_us_per_copy"][b] = 1e6 * per_step / b
        result["threads"] = parallel.threads
        parallel.close()
    result["speedup_single"] = result["naive_us"] / result["single_us"]
    return result


def run_benchmarks(circuit_paths: list[Path] = (), ticks: int = 200, shape: SyntheticShape = SyntheticShape()
                   ) -> dict:
    """Benchmark the synthetic circuit and any given circuit files (``nwn bench``).

    Parameters
    ----------
    circuit_paths : list of pathlib.Path, optional
    ticks : int, optional
    shape : SyntheticShape, optional

    Returns
    -------
    dict
        Per circuit, :func:`benchmark_circuit`'s result, with the machine and load average.
    """
    from nwn_dsl import compile_circuit
    from nwn_dsl.cache import compile_cached

    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = write_synthetic_circuit(Path(tmp), shape)
        results["synthetic"] = benchmark_circuit(compile_circuit(path), ticks=ticks)
    for p in circuit_paths:
        results[str(p)] = benchmark_circuit(compile_cached(p), ticks=ticks)
    return results


#: The speed targets of issue 11 (µs per step, real-time factor, seconds).
TARGETS = {"neural_single_us": 8.0, "neural_b64_us_per_copy": 1.0, "closed_loop_rtf": 20.0, "cli_overhead_s": 1.0}


def figures(engine: dict, loops: list[dict] | None = None, cli: dict | None = None) -> dict:
    """The headline figures, each with its target.

    neuroWalknet single copy and B=64 per copy, closed-loop real-time factors per physics step,
    CLI overhead of a short run.

    Parameters
    ----------
    engine : dict
        :func:`run_benchmarks`' result.
    loops : list of dict, optional
        :func:`nwn.bench.loop.closed_loop_benchmarks`' result.
    cli : dict, optional
        :func:`nwn.bench.startup.measure_cli`'s result.

    Returns
    -------
    dict
    """
    hexapod = next((r for name, r in engine.items() if name != "synthetic"), None)
    out: dict = {"targets": TARGETS}
    if hexapod is not None:
        out["neural_single_us"] = hexapod["single_us"]
        out["neural_single_us_cpu"] = hexapod["single_us_cpu"]
        if hexapod["single_generated"]:
            out["neural_single_us_generated"] = hexapod["single_us_generated"]
            out["neural_single_us_generated_cpu"] = hexapod["single_us_generated_cpu"]
        out["neural_b64_us_per_copy_cpu"] = hexapod["batch_us_per_copy_cpu"].get(64)
        out["neural_b64_us_per_copy"] = hexapod["batch_us_per_copy"].get(64)
        out["neural_b64_us_per_copy_threads"] = hexapod["parallel_us_per_copy"].get(64)
    for t in loops or []:
        key = f"{t['physics_dt'] * 1e3:g}ms" + ("_generated" if t.get("generated_kernels") else "")
        out[f"closed_loop_rtf_{key}"] = t["real_time_factor"]
        out[f"closed_loop_rtf_cpu_{key}"] = t["real_time_factor_cpu"]
    if cli is not None:
        out["cli_overhead_s"] = cli["warm"]["overhead_s"]
        out["cli_overhead_cold_s"] = cli["cold"]["overhead_s"]
        if "fixed_s" in cli:
            out["cli_fixed_s"] = cli["fixed_s"]
    return out


def _wall_and_cpu(label: str, f: dict, key: str, sense: str, target: float | None) -> list[tuple]:
    """The rows of one figure measured as wall and as CPU time (``key`` and ``key + "_cpu"``)."""
    return [(label.format(clock="wall"), f.get(key), sense, target),
            (label.format(clock="CPU"), f.get(f"{key}_cpu"), sense, target)]


def format_figures(f: dict) -> str:
    """The headline figures of :func:`figures` as text, one per line with its target.

    Parameters
    ----------
    f : dict

    Returns
    -------
    str
    """
    single, batch = TARGETS["neural_single_us"], TARGETS["neural_b64_us_per_copy"]
    rows = [*_wall_and_cpu("neural engine, one copy (µs/step, {clock})", f, "neural_single_us", "<=", single),
            *_wall_and_cpu("  generated kernels (NWN_SPECIALISE=1), {clock}", f, "neural_single_us_generated", "<=",
                           single),
            *_wall_and_cpu("neural engine, B=64 (µs/step/copy, {clock})", f, "neural_b64_us_per_copy", "<=", batch),
            ("  the same on all cores", f.get("neural_b64_us_per_copy_threads"), "<=", batch)]
    for key in sorted(k for k in f if k.startswith("closed_loop_rtf_") and "_cpu_" not in k):
        variant = key.removeprefix("closed_loop_rtf_")
        step, _, generated = variant.partition("_")
        label = f"closed loop {step} physics" + (", generated kernels" if generated else "")
        # the issue's target is for the 2 ms step; the authors' 1 ms step is reported beside it
        target = TARGETS["closed_loop_rtf"] if step == "2ms" else None
        rows.append((f"{label} (x real time, wall)", f[key], ">=", target))
        rows.append((f"{label} (x real time, CPU)", f[f"closed_loop_rtf_cpu_{variant}"], ">=", target))
    if "cli_overhead_s" in f:
        rows.append(("CLI overhead of a 3 s run (s, wall - loop)", f["cli_overhead_s"], "<=",
                     TARGETS["cli_overhead_s"]))
    if "cli_fixed_s" in f:
        rows.append(("  fixed cost, kernel loading included (s)", f["cli_fixed_s"], "<=", TARGETS["cli_overhead_s"]))
    lines = []
    for label, value, sense, target in rows:
        if value is None:
            continue
        if target is None:
            lines.append(f"  {label:<56} {value:>8.2f}   (no target)")
            continue
        met = value <= target if sense == "<=" else value >= target
        lines.append(f"  {label:<56} {value:>8.2f}   target {sense} {target:g}   {'met' if met else 'NOT met'}")
    return "figures:\n" + "\n".join(lines)


def format_results(results: dict) -> str:
    """:func:`run_benchmarks`' result as a text table.

    Parameters
    ----------
    results : dict

    Returns
    -------
    str
    """
    first = next(iter(results.values()))
    batches = list(first["batch_us_per_copy"])
    head = [f"B={b} µs/copy" for b in batches] + [f"B={b} {first['threads']} thr" for b in batches]
    lines = [f"{'circuit':<24} {'units':>6} {'single µs/step':>15} {'generated':>10} {'naive µs/step':>14} "
             f"{'ratio':>7} "
             + " ".join(f"{h:>14}" for h in head)]
    for name, r in results.items():
        cells = list(r["batch_us_per_copy"].values()) + list(r["parallel_us_per_copy"].values())
        generated = f"{r['single_us_generated']:.1f}" if r["single_generated"] else "-"
        lines.append(f"{Path(name).name:<24} {r['units']:>6} {r['single_us']:>15.1f} {generated:>10} "
                     f"{r['naive_us']:>14.0f} "
                     f"{r['speedup_single']:>6.0f}x " + " ".join(f"{v:>14.2f}" for v in cells))
    widths = ", ".join(f"B={b}: {w}" for b, w in first.get("tile_width", {}).items())
    lines.append(f"(fast and naive engines checked bit-identical over {first['identical_steps_checked']} steps, "
                 "and the threaded batches against the single-thread engine, before timing; "
                 f"copies per vector tile: {widths})")
    return "\n".join(lines)
