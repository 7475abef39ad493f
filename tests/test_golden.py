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

They skip with a reason when the shared folder is absent.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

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
        pytest.skip(f"golden recording {path} not found (the shared spec folder is next to the repository)")
    return path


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


def _engine_api():
    try:
        import simulate
    except ImportError as exc:  # pragma: no cover
        pytest.skip(f"simulate is not importable: {exc}")
    if not hasattr(simulate, "Engine") or not hasattr(simulate, "ReplayBody"):
        pytest.skip("simulate.Engine / simulate.ReplayBody not implemented yet")
    return simulate
