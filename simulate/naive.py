"""A deliberately plain implementation of the step semantics, for checking and comparison.

:class:`NaiveEngine` reads the flattened graph's statements and evaluates their
expressions with numpy, one statement and one instance at a time, and sums the synapses as
dense running sums over full weight matrices. It is slow and obviously correct by inspection; the fast
:class:`~simulate.engine.Engine` must give bit-identical results (tests and
``nwn bench`` check this). Every operation, store and constant of the step comes from the opcode
table (:mod:`nwn_dsl.opcodes`), evaluated with numpy: the reference needs no numba.
"""

from __future__ import annotations

import numpy as np

from nwn_dsl import expr as ex
from nwn_dsl import opcodes as op
from nwn_dsl.compiler import CompiledCircuit
from nwn_dsl.kinds import DYNAMIC_KINDS, KIND_CODES
from nwn_dsl.statements import Statement

#: The meaning of the names the step defines (``step``, ``t``) and of the actions' stores.
_LOADS = {name: op.numpy_function(code) for name, code in op.by_spelling("name").items()}
_STORES = {kind: op.numpy_function(code) for kind, code in op.by_spelling("store").items()}
_WEIGHT = op.numpy_function(op.STORE_W)

__all__ = ["NaiveEngine"]

_PHASES_BY_PROGRAM = {
    "pre": ("pre_units", "pre", "population"),
    "before_clip": ("before_clip",),
    "after_clip": ("after_clip",),
    "outputs": ("outputs",),
    "post": ("post",),
    "after_injections": ("after_injections",),
}


def _at_least(x, lo):
    """``lo if lo > x else x`` element-wise: the comparison the kernels and ``clip()`` use."""
    return np.where(lo > x, lo, x)


def _at_most(x, hi):
    return np.where(hi < x, hi, x)


def _flush(x):
    """Subnormal values become zeros of their sign, as in the kernels' state updates."""
    return np.where(np.abs(x) < op.TINY, x * 0.0, x)


class NaiveEngine:
    """Single-copy reference engine: interpreted statements, dense running sums.

    It implements docs/language.md's step literally and slowly; the fast engine is checked
    against it bit for bit (tests/test_engine_differential.py).

    Parameters
    ----------
    circuit : CompiledCircuit

    Attributes
    ----------
    v : numpy.ndarray, shape (N,)
        Unit values.
    """

    def __init__(self, circuit: CompiledCircuit):
        self.c = circuit
        self.index = {n: i for i, n in enumerate(circuit.names)}
        g = circuit.graph
        self.statements: list[Statement] = list(g.graph["statements"])
        self.twins: dict[int, list[int]] = {}
        for name, attrs in g.nodes(data=True):
            if attrs.get("twin_of"):
                self.twins.setdefault(self.index[attrs["twin_of"]], []).append(self.index[name])
        dyn = circuit.dynamics
        self.range = dyn.get("range") or (-np.inf, np.inf)
        self.out_range = dyn.get("output_range") or (-np.inf, np.inf)
        self.cap = dyn.get("input_cap") or np.inf
        self.dynamic = np.isin(circuit.kind, [KIND_CODES[k] for k in DYNAMIC_KINDS])
        self.dyn_edges = []
        for pre_i, post_i in zip(circuit.dyn_pre, circuit.dyn_post):
            pre, post = circuit.names[pre_i], circuit.names[post_i]
            data = next(d for d in g[pre][post].values() if d["kind"] == "synapse")
            self.dyn_edges.append((pre, post, data))
        self.output_index = {name: i for i, name in enumerate(circuit.output_names)}
        self.we_dense = circuit.we.toarray()
        self.wi_dense = circuit.wi.toarray()
        self.reset()

    def reset(self) -> None:
        n = self.c.n_units
        self.v = self.c.init.astype(np.float64).copy()
        self.iapp = self.c.iapp_init.copy()
        self.aux = np.zeros(n)
        self.out = np.zeros(n)
        self.acc = np.zeros(len(self.c.output_names))
        self.step_count = 0

    # -- expression evaluation ------------------------------------------------------------------
    def _eval(self, node: ex.Node) -> float:
        def value_of(name: ex.Name) -> float:
            if name.id in _LOADS:
                return _LOADS[name.id](step=self.step_count, dt=self.c.dt)
            return self.v[self.index[name.id]]

        def iapp_of(name: ex.Name) -> float:
            return self.iapp[self.index[name.id]]

        return float(ex.evaluate(node, value_of, iapp_of))

    def _store(self, kind: str, target: str, value: float, scale: dict) -> None:
        """One action: the opcode table's store of ``kind`` applied to its target's old value."""
        write = _STORES[kind]
        if kind in ("set", "iapp"):
            values = self.v if kind == "set" else self.iapp
            i = self.index[target]
            for j in [i] + self.twins.get(i, []):
                values[j] = write(value, d=values[j])
        elif kind == "scale":
            key = tuple(target.split("|", 1))
            scale[key] = write(value, d=scale.get(key, 1.0))
        elif kind == "acc":
            o = self.output_index[target]
            self.acc[o] = write(value, d=self.acc[o])

    def _run(self, phases: tuple[str, ...], scale: dict) -> None:
        for s in self.statements:
            if s.phase not in phases or s.phase == "population":
                continue
            if s.when is not None and self._eval(s.when) == 0.0:
                continue
            for a in s.actions:
                self._store(a.kind, a.target, self._eval(a.value), scale)

    def _population_codes(self) -> None:
        """Populations in order; each one's driver is read once, before its elements are written."""
        groups: dict[tuple, list[Statement]] = {}
        for s in self.statements:
            if s.phase == "population":
                groups.setdefault((s.group, s.instance), []).append(s)
        for members in groups.values():
            values = [self._eval(s.actions[0].value) for s in members]
            for s, value in zip(members, values):
                self._store("set", s.actions[0].target, value, {})

    def _sums(self, w, dense: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Each row's sum in column order, from 0 (as the docs define).

        The dense running sum (zeros add nothing) gives the same values while every output
        is finite; with an infinite output (0 · inf = nan) only the stored synapses count.
        """
        if np.all(np.isfinite(g)):
            return 0.0 + np.cumsum(dense * g, axis=1)[:, -1] if len(g) else np.zeros(0)
        out = np.zeros(len(g))
        for i in range(len(g)):
            total = 0.0
            for k in range(w.indptr[i], w.indptr[i + 1]):
                total += w.data[k] * g[w.indices[k]]
            out[i] = total
        return out

    # -- one step --------------------------------------------------------------------------------
    def step(self) -> None:
        self.step_count += 1
        scale: dict = {}
        self._run(_PHASES_BY_PROGRAM["pre"], scale)
        self._population_codes()
        lo_g, hi_g = self.out_range
        g = _at_most(_at_least(self.v, lo_g), hi_g)
        se = self._sums(self.c.we, self.we_dense, g)
        si = self._sums(self.c.wi, self.wi_dense, g)
        for pre, post, d in self.dyn_edges:
            instance = self.c.graph.nodes[post]["instance"]
            w = self._eval(d["weight_expr"]) if d["modulated"] else d["weight"]
            w = _WEIGHT(w, c=scale.get((instance, d["synapse"]), 1.0))
            if d["sign"] == "excitatory":
                se[self.index[post]] += w * g[self.index[pre]]
            else:
                si[self.index[post]] += w * g[self.index[pre]]
        e = _at_most(se, self.cap)
        inh = _at_most(si, self.cap)
        with np.errstate(all="ignore"):
            new = _flush(self.v + (((-self.v) + (e + (-inh))) + self.iapp) / self.c.cm)
        new = _at_most(_at_least(new, self.range[0]), self.c.vmax)
        for m, i in enumerate(self.c.bandpass_units):
            a_prev = self.aux[i]
            a_new = _flush(a_prev + self.out[i])
            k = self.c.bandpass_rise[m] if a_new > a_prev else self.c.bandpass_fall[m]
            y = _flush(new[i] - k * a_new)
            self.aux[i], self.out[i] = a_new, y
            new[i] = y if y > 0.0 else 0.0
        self.v = np.where(self.dynamic, new, self.v)
        self._run(_PHASES_BY_PROGRAM["before_clip"], scale)
        self.v = np.where(self.dynamic, _at_most(_at_least(self.v, self.range[0]), self.range[1]), self.v)
        self._run(_PHASES_BY_PROGRAM["after_clip"], scale)
        self._run(_PHASES_BY_PROGRAM["outputs"], scale)
        self._run(_PHASES_BY_PROGRAM["post"], scale)
        self.v[self.c.reset_units] = 0.0
        for s, t, w in zip(self.c.inj_source, self.c.inj_target, self.c.inj_gain):
            self.v[t] = self.v[t] + w * self.v[s]
        self._run(_PHASES_BY_PROGRAM["after_injections"], scale)

    def tick(self, inputs: np.ndarray | None = None) -> np.ndarray:
        """One control tick (inputs in ``circuit.input_names`` order); returns the outputs."""
        if inputs is not None:
            self.v[self.c.input_units] = inputs
        for _ in range(self.c.steps_per_tick):
            self.step()
        out = self.acc.copy()
        self.acc[:] = 0.0
        return out
