"""Golden equality of circuits/neurowalknet against the authors' reference recordings.

The golden recordings (../shared/spec/golden/*.npz, next to the repository) hold, per leg,
the reference network's constructor weights as COO triplets, the membrane constants and
the initial state, and 1 kHz / per-tick traces of five replayed scenarios.  These tests

* compile the circuit for each scenario and compare, for every leg, the static weights
  mapped through the units' ``ref`` numbers with the golden constructor weights, and
  ``cm`` / ``init`` with ``Cmem`` / ``v_init``;
* replay each scenario (the recorded joint angles are fed as the body sensors every tick)
  and compare every unit of every leg at every tick, the key units at every 1 ms step, and
  the joint velocity commands.

They skip with a reason when the shared folder is absent, and fail when the environment variable
``CI`` is set (a CI run without the recordings would otherwise pass without checking anything).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import simulate

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("NWN_SHARED", REPO.parent / "shared"))
GOLDEN = SHARED / "spec" / "golden"
CIRCUIT = REPO / "circuits" / "neurowalknet" / "hexapod.yaml"
EXPERIMENTS = CIRCUIT.parent / "experiments"
LEGS = ["FL", "FR", "ML", "MR", "HL", "HR"]
N_SLOTS = 327

#: scenario -> overlays (relative to circuits/neurowalknet/experiments) and whether the body is frozen
SCENARIOS = {
    "forward_air": ([], False),
    "forward_air_fast": (["velocity50.yaml"], False),
    "backward_air": (["backward.yaml"], False),
    "knebel_all": (["knebel_all.yaml"], True),
    "knebel_meta": (["knebel_meta.yaml"], True),
}

#: entries the reference writes at run time (constructor value 0, or overwritten before the
#: first sum): 260<-169 and 66-|260 are the static weight `vellocal` in the circuit (compare
#: with the weights after the first tick); 53<-54 is a modulated synapse (checked to exist)
RUNTIME_EXC = [(260, 169)]
RUNTIME_INH = [(66, 260)]
MODULATED = [(53, 54)]

TOL = 1e-6


def _need_golden(name: str) -> Path:
    path = GOLDEN / f"{name}.npz"
    if not path.is_file():
        reason = f"golden recording {path} not found (the shared spec folder is next to the repository)"
        if os.environ.get("CI"):
            pytest.fail(f"{reason}; CI is set, so the golden tests must run")
        pytest.skip(reason)
    return path


@pytest.mark.parametrize("ci", [True, False])
def test_missing_recordings_fail_in_ci_and_skip_elsewhere(tmp_path, ci) -> None:
    """A golden test with a shared folder that does not exist: failed under ``CI``, skipped without."""
    env = {k: v for k, v in os.environ.items() if k != "CI"} | {"NWN_SHARED": str(tmp_path / "missing")}
    if ci:
        env["CI"] = "1"
    test = f"{Path(__file__).name}::test_constructor_weights_cm_init[forward_air]"
    proc = subprocess.run([sys.executable, "-m", "pytest", test, "-q", "-rfs", "-p", "no:cacheprovider"],
                          cwd=Path(__file__).parent, env=env, capture_output=True, text=True, timeout=300)
    assert "golden recording" in proc.stdout and str(tmp_path / "missing") in proc.stdout, proc.stdout
    if ci:
        assert proc.returncode == 1 and "1 failed" in proc.stdout and "CI is set" in proc.stdout, proc.stdout
    else:
        assert proc.returncode == 0 and "1 skipped" in proc.stdout, proc.stdout


def _compile(name: str):
    try:
        from nwn_dsl import compile_circuit
    except ImportError:  # pragma: no cover - older layouts
        from nwn_dsl.api import compile_circuit
    overlays, _ = SCENARIOS[name]
    return compile_circuit(CIRCUIT, overlays=[EXPERIMENTS / o for o in overlays])


_CACHE: dict = {}


def _golden(name: str):
    if name not in _CACHE:
        _CACHE[name] = np.load(_need_golden(name), allow_pickle=False)
    return _CACHE[name]


def _is_twin(cc, i: int) -> bool:
    return bool(cc.graph.nodes[cc.names[i]].get("twin_of"))


def _leg_weights(cc, leg: str):
    """Our weights of one leg as two dense 327x327 arrays indexed by reference number.

    Twin rows are skipped (they copy the original's inputs, checked separately); twin columns
    map onto the ref of their original, so a Dale-split unit's synapses are merged again.
    Scaled (not modulated) synapses are taken with their static base weight.
    """
    ref = cc.unit_ref
    mats = {"excitatory": np.zeros((N_SLOTS, N_SLOTS)), "inhibitory": np.zeros((N_SLOTS, N_SLOTS))}
    origin: dict = {}
    problems = []
    modulated = []
    prefix = leg + "."
    for pre, post, d in cc.graph.edges(data=True):
        if d.get("kind") != "synapse" or not post.startswith(prefix):
            continue
        if cc.graph.nodes[post].get("twin_of"):
            continue
        i, j = cc.index(post), cc.index(pre)
        if ref[i] < 0 or ref[j] < 0:
            problems.append(f"synapse {pre} -> {post} touches a unit without ref")
            continue
        key = (d["sign"], int(ref[i]), int(ref[j]))
        if d.get("modulated"):
            modulated.append(key)
            continue
        w = float(d["weight"])
        if w == 0.0:
            continue
        if key in origin:
            problems.append(f"two synapses map onto {key}: {origin[key]} and {pre}->{post}")
        origin[key] = f"{pre}->{post}"
        mats[d["sign"]][ref[i], ref[j]] = w
    return mats["excitatory"], mats["inhibitory"], modulated, origin, problems


def _gold_matrix(g, which: str, leg_index: int) -> np.ndarray:
    m = np.zeros((N_SLOTS, N_SLOTS))
    m[g[f"{which}_rows_{leg_index}"], g[f"{which}_cols_{leg_index}"]] = g[f"{which}_vals_{leg_index}"]
    return m


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_constructor_weights_cm_init(scenario):
    g = _golden(scenario)
    cc = _compile(scenario)
    failures = []
    for L, leg in enumerate(LEGS):
        we, wi, modulated, origin, problems = _leg_weights(cc, leg)
        failures += [f"{leg}: {p}" for p in problems]
        gold_e = _gold_matrix(g, "we", L)
        gold_i = _gold_matrix(g, "wi", L)
        rt_e = _gold_matrix(g, "we_rt", L)
        rt_i = _gold_matrix(g, "wi_rt", L)
        for a, b in RUNTIME_EXC:
            gold_e[a, b] = rt_e[a, b]
        for a, b in RUNTIME_INH:
            gold_i[a, b] = rt_i[a, b]
        for a, b in MODULATED:
            assert ("excitatory", a, b) in modulated, f"{leg}: {a}<-{b} should be a modulated synapse"
            gold_e[a, b] = 0.0
        for sign, ours, gold in (("excitatory", we, gold_e), ("inhibitory", wi, gold_i)):
            for a, b in np.argwhere(ours != gold):
                failures.append(f"{scenario} {leg} {sign} {a}<-{b}: ours {ours[a, b]!r} "
                                f"({origin.get((sign, int(a), int(b)), 'no synapse')}), golden {gold[a, b]!r}")
        # twins: same inputs as their originals (identical rows), same cm and init
        for i, name in enumerate(cc.names):
            if not name.startswith(leg + ".") or not _is_twin(cc, i):
                continue
            o = cc.index(cc.graph.nodes[name]["twin_of"])
            for mat in (cc.we, cc.wi):
                if (mat[i] != mat[o]).nnz:
                    failures.append(f"twin {name}: inputs differ from its original")
            if cc.cm[i] != cc.cm[o] or cc.init[i] != cc.init[o] or cc.unit_ref[i] != cc.unit_ref[o]:
                failures.append(f"twin {name}: cm/init/ref differ from its original")
        # cm, init; every used slot is present, no unused slot is
        present = set()
        for i, name in enumerate(cc.names):
            if not name.startswith(leg + ".") or cc.unit_ref[i] < 0:
                continue
            r = int(cc.unit_ref[i])
            present.add(r)
            if cc.cm[i] != g["Cmem"][L, r]:
                failures.append(f"{scenario} {name} (ref {r}): cm {cc.cm[i]} != golden {g['Cmem'][L, r]}")
            if cc.init[i] != g["v_init"][L, r]:
                failures.append(f"{scenario} {name} (ref {r}): init {cc.init[i]} != golden {g['v_init'][L, r]}")
        gold_used = set(np.unique(np.concatenate([g[f"{w}_{k}_{L}"] for w in ("we", "wi", "we_rt", "wi_rt")
                                                  for k in ("rows", "cols")])).tolist())
        gold_used |= set(np.nonzero(g["v_init"][L])[0].tolist()) | set(np.nonzero(g["Iapp_init"][L])[0].tolist())
        missing = gold_used - present
        if missing:
            failures.append(f"{leg}: golden slots without a unit: {sorted(missing)}")
    assert not failures, "\n".join(failures[:40])


# ----------------------------------------------------------------------------- replay


def _replay_inputs(cc, g, scenario: str, ticks: slice) -> np.ndarray:
    """Body sensor values per tick, ``[T, 1, n_inputs]`` in ``cc.input_names`` order.

    Every leg reads the recorded motor-side (``in_pos``) and joint-side (``out_pos``) angles;
    the frozen Knebel scenarios simply hold the start posture (that is what was recorded).
    The global velocity input holds the scenario's velocity.
    """
    meta = json.loads(str(g["meta_json"]))
    in_pos, out_pos = g["in_pos"][ticks], g["out_pos"][ticks]
    values = np.zeros((in_pos.shape[0], 1, len(cc.input_names)))
    joints = ["alpha", "beta", "gamma"]
    for k, name in enumerate(cc.input_names):
        if name == "velocity":
            values[:, 0, k] = float(meta["velocity"])
            continue
        leg, joint, side = name.split(".")
        src = {"motor": in_pos, "joint": out_pos}[side]
        values[:, 0, k] = src[:, LEGS.index(leg), joints.index(joint)]
    return values


def _leg_units(cc):
    """(leg index, ref, flat name, index of the original for twins or -1) of every unit with a ref."""
    rows = []
    for i, name in enumerate(cc.names):
        leg = name.split(".", 1)[0]
        if leg in LEGS and cc.unit_ref[i] >= 0:
            twin_of = cc.graph.nodes[name].get("twin_of")
            rows.append((LEGS.index(leg), int(cc.unit_ref[i]), name, cc.index(twin_of) if twin_of else -1))
    return rows


CHUNK = 250  # ticks per engine call (bounds the memory of the 1 kHz recording)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_replay(scenario):
    g = _golden(scenario)
    cc = _compile(scenario)
    T = g["in_pos"].shape[0]
    spt = cc.steps_per_tick
    assert spt == 10

    units = _leg_units(cc)
    names = [u[2] for u in units]
    col = {u[2]: c for c, u in enumerate(units)}
    key_units = [int(u) for u in g["key_units"]]
    key_col = {r: k for k, r in enumerate(key_units)}
    v_ms, v_tick, cmd_gold = g["v_ms"], g["v_tick"], g["cmd_vel"]

    # unused slots are identically 0 in the reference, so nothing is skipped silently
    present = np.zeros((6, N_SLOTS), dtype=bool)
    for L, r, _, _ in units:
        present[L, r] = True
    for L in range(6):
        unused = ~present[L]
        assert not np.any(v_tick[:, L, unused]), f"{LEGS[L]}: a slot the circuit omits is nonzero in v_tick"
        assert not np.any(g["Iapp_tick"][:, L, unused]), f"{LEGS[L]}: an omitted slot has a nonzero Iapp"
    assert set(key_units) <= {r for _, r, _, _ in units}

    joints = ["alpha", "beta", "gamma"]
    out_map = []
    for name in cc.output_names:
        leg, joint = name.split(".")[:2]
        out_map.append((LEGS.index(leg), joints.index(joint)))

    engine = simulate.Engine(cc, batch=1)
    worst = {"v_ms": 0.0, "v_tick": 0.0, "cmd_vel": 0.0}
    first: list[tuple] = []  # (step, what, leg, name, ref, ours, golden)
    for t0 in range(0, T, CHUNK):
        t1 = min(T, t0 + CHUNK)
        ticks = slice(t0, t1)
        outputs, rec = engine.run(t1 - t0, inputs=_replay_inputs(cc, g, scenario, ticks), record=names,
                                  every="step")
        ours = rec.values[:, 0, :]  # [steps, K] float64
        ours32 = ours.astype(np.float32)
        m0, m1 = t0 * spt, t1 * spt
        # twins are bit-identical to their originals
        for c, (_leg, _ref, name, orig) in enumerate(units):
            if orig >= 0:
                oc = col[cc.names[orig]]
                assert np.array_equal(ours[:, c], ours[:, oc]), f"twin {name} diverges from {cc.names[orig]}"
        for c, (L, r, name, orig) in enumerate(units):
            if orig >= 0:
                continue
            if r in key_col:
                gold = v_ms[m0:m1, L, key_col[r]]
                err = np.abs(ours32[:, c].astype(np.float64) - gold)
                worst["v_ms"] = max(worst["v_ms"], float(err.max()))
                bad = np.flatnonzero(err > TOL)
                if bad.size:
                    s = m0 + int(bad[0])
                    first.append((s, "v_ms", LEGS[L], name, r, float(ours[bad[0], c]), float(gold[bad[0]])))
            gold = v_tick[t0:t1, L, r]
            err = np.abs(ours32[spt - 1::spt, c].astype(np.float64) - gold)
            worst["v_tick"] = max(worst["v_tick"], float(err.max()))
            bad = np.flatnonzero(err > TOL)
            if bad.size:
                s = (t0 + int(bad[0])) * spt + spt - 1
                first.append((s, "v_tick", LEGS[L], name, r, float(ours[spt - 1 + bad[0] * spt, c]),
                              float(gold[bad[0]])))
        for k, (L, j) in enumerate(out_map):
            err = np.abs(outputs[:, 0, k] - cmd_gold[t0:t1, L, j])
            worst["cmd_vel"] = max(worst["cmd_vel"], float(err.max()))
            bad = np.flatnonzero(err > TOL)
            if bad.size:
                s = (t0 + int(bad[0])) * spt + spt - 1
                first.append((s, "cmd_vel", LEGS[L], cc.output_names[k], -1, float(outputs[bad[0], 0, k]),
                              float(cmd_gold[t0 + bad[0], L, j])))
        if first:
            break
    print(f"{scenario}: max abs error " + ", ".join(f"{k} {v:.3g}" for k, v in worst.items()))
    if first:
        first.sort()
        s, what, leg, name, r, o, gv = first[0]
        pytest.fail(f"{scenario}: first mismatch in {what} at step {s + 1} (tick {s // spt}, "
                    f"t = {(s + 1) * cc.dt:.3f} s): "
                    f"{name} (ref {r}, leg {leg}) ours {o!r}, golden {gv!r}; "
                    f"{len(first)} mismatching series in that chunk")
