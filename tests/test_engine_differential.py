"""Differential testing: random valid circuits run bit for bit the same in the fast and the naive engine.

The generator builds circuits that are valid by construction (Dale's law, twins, population
codes, band-pass units, modulated and scaled synapses, conditions in every phase with random
expressions, injections with and without reset, several instances with different parameters),
so every example compiles; the property is the engines' agreement on every unit after every
step and on every output.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nwn_testing import make_circuit, run_fast, run_naive

from nwn_dsl import compile_circuit

PHASES = ["pre", "before_clip", "after_clip", "post", "after_injections"]


def _canonical(a: np.ndarray) -> np.ndarray:
    """The bits of an array with every NaN replaced by one NaN (the payload of a NaN is not part of the contract)."""
    a = np.array(a, dtype=np.float64)
    a[np.isnan(a)] = np.nan
    return a.view(np.int64)


@st.composite
def expressions(draw, names: list[str], dynamic: list[str], depth: int = 0) -> str:
    choice = draw(st.integers(0, 8 if depth < 3 else 2))
    if choice == 0:
        return draw(st.sampled_from(["0", "1", "0.5", "2.5", "10", "0.001", "k", "g"]))
    if choice in (1, 2):
        return draw(st.sampled_from(names + ["step", "t"]))
    if choice in (3, 4):
        op = draw(st.sampled_from(["+", "-", "*", "<", ">=", "==", "!=", "and", "or"]))
        return f"({draw(expressions(names, dynamic, depth + 1))} {op} {draw(expressions(names, dynamic, depth + 1))})"
    if choice == 5:
        return f"({draw(expressions(names, dynamic, depth + 1))} / (1 + abs({draw(st.sampled_from(names))})))"
    if choice == 6:
        return f"({draw(st.sampled_from(['-', 'not ']))}({draw(expressions(names, dynamic, depth + 1))}))"
    if choice == 7:
        func = draw(st.sampled_from(["min", "max", "clip", "where", "abs", "sin", "cos"]))
        n = {"min": 2, "max": 3, "clip": 3, "where": 3, "abs": 1, "sin": 1, "cos": 1}[func]
        return f"{func}({', '.join(draw(expressions(names, dynamic, depth + 1)) for _ in range(n))})"
    return f"iapp({draw(st.sampled_from(dynamic))})"


@st.composite
def circuits(draw) -> tuple[str, str, str, int]:
    """(module body, dynamics, instance params, number of ticks)."""
    n = draw(st.integers(3, 7))
    kinds = [draw(st.sampled_from(["leaky", "leaky", "leaky", "bandpass", "input", "constant", "population"]))
             for _ in range(n)]
    kinds[0] = "leaky"
    units, lines = [], []
    signs: dict[str, str] = {}
    for i, kind in enumerate(kinds):
        name = f"u{i}"
        fields = [f"name: {name}", f"kind: {kind}", f"init: {draw(st.sampled_from([0, 1, 5, -2, 30]))}"]
        if kind == "bandpass":
            fields.append(f"bandpass: {{rise: {draw(st.sampled_from([0.001, 0.05, 0.5]))}, "
                          f"fall: {draw(st.sampled_from([0.01, 0.1, 0.3]))}}}")
        if kind in ("leaky", "bandpass", "population"):
            if draw(st.booleans()):
                fields.append(f"cm: {draw(st.sampled_from([1, 2, 4.5, 'k * 2']))}")
            if draw(st.booleans()):
                fields.append(f"max: {draw(st.sampled_from([3, 20, 45]))}")
        if kind == "population":
            fields.append(f"size: {draw(st.integers(1, 3))}")
        lines.append(fields)
        units.append((name, kind))
    # expressions may read every unit (population elements by their flat names)
    readable = []
    for (name, kind), fields in zip(units, lines):
        if kind == "population":
            size = int(next(f for f in fields if f.startswith("size")).split(": ")[1])
            readable += [f"{name}.{j}" for j in range(size)]
        else:
            readable.append(name)
    dynamic = [r for r in readable if next(k for nm, k in units if r == nm or r.startswith(nm + ".")) in
               ("leaky", "bandpass", "population")]
    ex = expressions(readable, dynamic)
    for (_, kind), fields in zip(units, lines):
        if kind == "population":
            fields.append(f"driver: '{draw(ex)}'")
        elif kind in ("leaky", "bandpass"):
            if draw(st.booleans()):
                fields.append(f"iapp: '{draw(ex)}'")
            if draw(st.integers(0, 4)) == 0:
                fields.append(f"clamp: '{draw(ex)}'")
    twin_of = "u0"
    twin_sign = draw(st.sampled_from(["excitatory", "inhibitory"]))
    signs["u0"] = "inhibitory" if twin_sign == "excitatory" else "excitatory"
    body = ["params: {k: 1}", "units:"]
    body += ["  - {" + ", ".join(fields) + "}" for fields in lines]
    body.append(f"  - {{name: u0.twin, twin_of: {twin_of}, sign: {twin_sign}}}")
    signs["u0.twin"] = twin_sign
    for r in readable:
        signs.setdefault(r, draw(st.sampled_from(["excitatory", "inhibitory"])))
    # synapses: Dale by construction (the arrow is the sign of the presynaptic unit)
    posts = [r for r in dynamic]
    synapses: list[str] = []
    for _ in range(draw(st.integers(1, 10))):
        pre = draw(st.sampled_from(readable + ["u0.twin"]))
        post = draw(st.sampled_from(posts))
        key = f"{pre} {'->' if signs[pre] == 'excitatory' else '-|'} {post}"
        if key in synapses or any(s.startswith(f"{pre} ") and s.endswith(f" {post}") for s in synapses):
            continue
        synapses.append(key)
    weights = [draw(st.sampled_from(["1", "0.5", "3", "g", f"'abs({draw(ex)})'"]))
               for _ in synapses]
    body.append("synapses:")
    body += [f"  {key}: {w}" for key, w in zip(synapses, weights)]
    conditions = []
    writable = [r for r in readable]
    for c in range(draw(st.integers(0, 5))):
        phase = draw(st.sampled_from(PHASES))
        actions = []
        for _ in range(draw(st.integers(1, 3))):
            kind = draw(st.sampled_from(["set", "iapp", "scale"] if phase == "pre" else ["set", "iapp"]))
            if kind == "set":
                actions.append(("set", draw(st.sampled_from(writable)), draw(ex)))
            elif kind == "iapp":
                actions.append(("iapp", draw(st.sampled_from(dynamic)), draw(ex)))
            else:
                actions.append(("scale", draw(st.sampled_from(synapses)), draw(ex)))
        groups: dict[str, dict[str, str]] = {}
        for kind, target, value in actions:
            groups.setdefault(kind, {})[target] = value
        parts = [f"name: c{c}", f"phase: {phase}", f"when: '{draw(ex)}'"]
        parts += [f"{kind}: {{" + ", ".join(f"'{t}': '{v}'" for t, v in acts.items()) + "}"
                  for kind, acts in groups.items()]
        conditions.append("  - {" + ", ".join(parts) + "}")
    if conditions:
        body.append("conditions:")
        body += conditions
    injections = []
    for j in range(draw(st.integers(0, 4))):
        source = draw(st.sampled_from(readable + ["u0.twin"]))
        target = draw(st.sampled_from(readable))
        injections.append(f"  - {{name: i{j}, source: {source}, target: {target}, "
                          f"gain: {draw(st.sampled_from(['0.5', '1', 'k']))}, reset: {draw(st.booleans())}}}")
    if injections:
        body.append("injections:")
        body += injections
    body.append("outputs:")
    body.append(f"  - {{name: o, expr: '{draw(ex)}', when: '{draw(ex)}'}}")
    rng = draw(st.sampled_from(["", "range: [0, 50], ", "range: [-10, 10], "]))
    out = draw(st.sampled_from(["", "output_range: [0, 50], "]))
    cap = draw(st.sampled_from(["", "input_cap: 80, ", "input_cap: 5, "]))
    dynamics = f"{{{rng}{out}{cap}steps_per_tick: {draw(st.integers(1, 3))}, cm: {draw(st.sampled_from([1, 2]))}}}"
    ks = draw(st.lists(st.sampled_from([0.5, 1, 2]), min_size=2, max_size=2))
    return "\n".join(body) + "\n", dynamics, f"{{k: [{ks[0]}, {ks[1]}]}}", draw(st.integers(5, 25))


@pytest.fixture(scope="module")
def workdir():
    d = Path(tempfile.mkdtemp(prefix="nwn_diff_", dir="/dev/shm" if Path("/dev/shm").is_dir() else None))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(spec=circuits(), seed=st.integers(0, 2 ** 16))
def test_random_circuits_run_identically_in_the_fast_and_the_naive_engine(workdir, spec, seed):
    module, dynamics, params, n_ticks = spec
    path = make_circuit(workdir, module, dynamics=dynamics, names=("A", "B"), instance_params=params,
                        circuit="params: {g: 1.5}\n")
    c = compile_circuit(path)
    inputs = np.random.default_rng(seed).uniform(-5, 60, size=(n_ticks, 1, len(c.input_units)))
    fast, fast_out = run_fast(c, n_ticks, inputs)
    naive, naive_out = run_naive(c, n_ticks, inputs)
    if not np.array_equal(_canonical(fast), _canonical(naive)):
        step, _, unit = np.argwhere(_canonical(fast) != _canonical(naive))[0]
        raise AssertionError(f"unit {c.names[unit]} differs after step {step + 1}: fast {fast[step, 0, unit]!r}, "
                             f"naive {naive[step, 0, unit]!r}\n{module}\ndynamics {dynamics}")
    assert np.array_equal(_canonical(fast_out), _canonical(naive_out)), f"outputs differ\n{module}"
    # the same circuit as copy 1 of a batch of 2 (copy 0 gets other inputs) gives the same run
    other = np.random.default_rng(seed + 1).uniform(-5, 60, size=inputs.shape)
    batch, batch_out = run_fast(c, n_ticks, np.concatenate([other, inputs], axis=1), batch=2)
    assert np.array_equal(_canonical(batch[:, 1:]), _canonical(fast)), f"batch copy differs\n{module}"
    assert np.array_equal(_canonical(batch_out[:, 1:]), _canonical(fast_out)), f"batch outputs differ\n{module}"
