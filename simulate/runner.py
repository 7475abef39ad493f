"""The closed-loop runner: body sensors → circuit inputs → one engine tick → body commands.

Everything is matched by name: an input unit's ``sensor`` channel must be one of the body's
sensor names, an output's command one of the body's command names, and global inputs without a
body channel (the velocity command) are driven by schedules. Bodies that ignore their commands
(``open_loop = True``: frozen, replay) are stepped in large compiled engine calls instead; they
provide ``sensors_block(start, n)``, ``receive_block(commands)`` and ``observe_block(start, n)``,
and the result is bit-identical to stepping them tick by tick (tested).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from nwn_dsl.compiler import CompiledCircuit
from nwn_dsl.errors import CircuitError, Location
from nwn_dsl.expr import evaluate, names

from .bodies.protocol import BodyTimeSplit
from .engine import Engine

__all__ = [
    "Binding", "CHECK_EVERY", "NonFiniteState", "OPEN_LOOP_CHUNK", "PROGRESS_MIN_DURATION", "Point", "RunResult",
    "Runner", "Schedule", "Signal", "TickHook", "Timing", "bind", "evaluate_signals", "recording_plan", "run_circuit",
]

#: Runs shorter than this (simulated s) get no progress bar.
PROGRESS_MIN_DURATION = 5.0
#: Ticks between non-finite checks and progress updates.
CHECK_EVERY = 100
#: Ticks per compiled engine call on the open-loop fast path.
OPEN_LOOP_CHUNK = 1000

_RUNNER = Location("nwn run")

Point = tuple[float, float]


@dataclass(frozen=True)
class Schedule:
    """A piecewise-constant input: ``points`` (t, value), each value holding from its t on.

    Attributes
    ----------
    points : tuple of (float, float)
        Increasing times (s) and values; before the first time the first value holds.

    Examples
    --------
    ``Schedule.parse(30)`` is constant; ``[(0, 0), (2, 30)]`` starts at 2 s:

    >>> import numpy as np
    >>> steps = Schedule.parse([(0, 0), (2, 30)])
    >>> steps.values(np.array([0.0, 1.0, 2.0, 3.0])), steps == Schedule.from_text("0:0,2:30")
    (array([ 0.,  0., 30., 30.]), True)
    >>> steps.to_json()
    [[0.0, 0.0], [2.0, 30.0]]
    """

    points: tuple[Point, ...]

    @classmethod
    def parse(cls, spec: float | Sequence[Point] | Schedule) -> Schedule:
        if isinstance(spec, Schedule):
            return spec
        if isinstance(spec, (int, float)):
            if not math.isfinite(spec):
                raise CircuitError(f"an input value must be a finite number, got {spec}", _RUNNER)
            return cls(((0.0, float(spec)),))
        points = tuple((float(t), float(v)) for t, v in spec)
        if not all(math.isfinite(x) for point in points for x in point):
            raise CircuitError(f"schedule values and times must be finite numbers, got {list(points)}", _RUNNER)
        if not points:
            raise CircuitError("a schedule needs at least one (time, value) point", _RUNNER)
        if any(b[0] <= a[0] for a, b in zip(points, points[1:])):
            raise CircuitError(f"schedule times must increase: {list(points)}", _RUNNER)
        if points[0][0] > 0:
            points = ((0.0, points[0][1]), *points)
        return cls(points)

    @classmethod
    def from_text(cls, text: str) -> Schedule:
        """``"30"`` or ``"0:0,2:30,20:0"`` (time:value pairs)."""
        try:
            if ":" not in text:
                return cls.parse(float(text))
            return cls.parse([tuple(float(x) for x in item.split(":")) for item in text.split(",")])
        except ValueError:
            raise CircuitError(f"--velocity: '{text}' is neither a number nor T:V,T:V,... pairs", _RUNNER) from None

    def values(self, t: np.ndarray) -> np.ndarray:
        """Value at each time of ``t`` (a step function, right-continuous)."""
        times = np.array([p[0] for p in self.points])
        vals = np.array([p[1] for p in self.points])
        return vals[np.searchsorted(times, t, side="right") - 1]

    def to_json(self) -> list[list[float]]:
        return [list(p) for p in self.points]


class NonFiniteState(FloatingPointError):
    """A unit's state became NaN or infinite: the run stops at the next check.

    Parameters
    ----------
    unit : str
        The first such unit.
    t : float
        Simulated time (s).
    declared_at : str, optional
        ``file:line:col`` of its declaration.

    Attributes
    ----------
    unit, t, declared_at
    """

    def __init__(self, unit: str, t: float, declared_at: str | None = None) -> None:
        where = f" (declared at {declared_at})" if declared_at else ""
        super().__init__(f"non-finite state of unit '{unit}'{where} at t = {t:.2f} s")
        self.unit, self.t, self.declared_at = unit, t, declared_at


@dataclass(frozen=True)
class Binding:
    """Where every engine input comes from and where every output goes.

    Attributes
    ----------
    sensor_src : numpy.ndarray of int
        Per input, the body sensor index it reads (-1: scheduled).
    scheduled : dict of int to Schedule
        Per scheduled input, its schedule.
    command_dst : numpy.ndarray of int
        Per output, the body command index it drives.
    n_commands : int
    """

    sensor_src: np.ndarray
    scheduled: dict[int, Schedule]
    command_dst: np.ndarray
    n_commands: int


def bind(compiled: CompiledCircuit, sensor_names: Sequence[str], command_names: Sequence[str],
         schedules: dict[str, Schedule]) -> Binding:
    """Match circuit inputs and outputs to body channels by name.

    Parameters
    ----------
    compiled : CompiledCircuit
    sensor_names, command_names : sequence of str
        The body's channels.
    schedules : dict of str to Schedule
        Inputs that no sensor drives (``velocity``).

    Returns
    -------
    Binding

    Raises
    ------
    CircuitError
        Every unbound input, unknown channel and unscheduled input at once (with suggestions).
    """
    sensors = {n: i for i, n in enumerate(sensor_names)}
    commands = {n: i for i, n in enumerate(command_names)}
    problems: list[str] = []
    src = np.full(len(compiled.input_names), -1, dtype=np.int64)
    scheduled: dict[int, Schedule] = {}
    for i, (name, channel) in enumerate(zip(compiled.input_names, compiled.input_channels)):
        if name in schedules:
            scheduled[i] = schedules[name]
        elif channel is not None and channel in sensors:
            src[i] = sensors[channel]
        elif channel is None and name in sensors:
            src[i] = sensors[name]
        elif channel is None:
            problems.append(f"input '{name}' has no body channel and no schedule")
        else:
            problems.append(f"input '{name}' is bound to unknown body channel '{channel}'")
    for name in schedules:
        if name not in compiled.input_names:
            problems.append(f"schedule for '{name}', which is not an input unit of the circuit")
    dst = np.full(len(compiled.output_names), -1, dtype=np.int64)
    for k, (name, command) in enumerate(zip(compiled.output_names, compiled.output_commands)):
        if command in commands:
            dst[k] = commands[command]
        else:
            problems.append(f"output '{name}' drives unknown body command '{command}'")
    if len(set(dst.tolist())) != len(dst):
        problems.append("several outputs drive the same body command")
    if problems:
        known = f"body sensors: {', '.join(sensor_names[:6])}, ... ({len(sensor_names)}); " \
                f"commands: {', '.join(command_names[:3])}, ... ({len(command_names)})"
        raise CircuitError("; ".join(problems) + f" [{known}]", _RUNNER)
    return Binding(src, scheduled, dst, len(command_names))


@dataclass(frozen=True)
class Signal:
    """One recorded signal of the circuit: per instance either unit values or an expression.

    Attributes
    ----------
    name : str
        The trace array it becomes (``swing``, ``mn``).
    units : list of list of str, optional
        Per instance the flat units (a channel axis when several).
    expr : list, optional
        Per instance an expression.
    """

    name: str
    units: list[list[str]] | None  # [instance][k] flat unit names
    expr: list | None  # [instance] resolved expression


def recording_plan(compiled: CompiledCircuit, extra_units: Sequence[str] = ()) -> tuple[list[Signal], list[str]]:
    """The circuit's recordings as signals, and the flat units the runner must record for them.

    Parameters
    ----------
    compiled : CompiledCircuit
    extra_units : sequence of str, optional
        Units recorded as well (``nwn run --record``).

    Returns
    -------
    (list of Signal, list of str)

    Raises
    ------
    CircuitError
        An extra unit that does not exist (with a suggestion).
    """
    rec = compiled.recordings or {}
    instances = list(rec.get("instances", []))
    signals: list[Signal] = []
    needed: list[str] = []
    for name, spec in (rec.get("signals") or {}).items():
        if "units" in spec:
            units = [[f"{inst}.{u}" for u in spec["units"]] for inst in instances]
            signals.append(Signal(name, units, None))
            needed += [u for row in units for u in row]
        else:
            exprs = [spec["expr"][inst] for inst in instances]
            signals.append(Signal(name, None, exprs))
            needed += [n.id for e in exprs for n in names(e)]
    missing = [u for u in extra_units if u not in set(compiled.names)]
    if missing:
        raise CircuitError(f"--record: unknown unit(s) {', '.join(missing)}", _RUNNER)
    order = list(dict.fromkeys([*needed, *extra_units]))
    return signals, order


def evaluate_signals(signals: list[Signal], unit_names: list[str], values: np.ndarray) -> dict[str, np.ndarray]:
    """The trace arrays of the signals, from the recorded unit values.

    Parameters
    ----------
    signals : list of Signal
    unit_names : list of str
        Columns of ``values``.
    values : numpy.ndarray, shape (T, K)

    Returns
    -------
    dict of str to numpy.ndarray
        Per signal ``[T, n_instances]`` or ``[T, n_instances, k]``.
    """
    col = {n: i for i, n in enumerate(unit_names)}
    out: dict[str, np.ndarray] = {}
    for s in signals:
        if s.units is not None:
            out[s.name] = np.stack([values[:, [col[u] for u in row]] for row in s.units], axis=1)
        else:
            cols = [np.asarray(evaluate(e, lambda n: values[:, col[n.id]]), dtype=np.float64)
                    * np.ones(len(values)) for e in s.expr]
            out[s.name] = np.stack(cols, axis=1)
    return out


@dataclass
class Timing:
    """Wall time of a run and its split (s); bookkeeping is everything but physics and engine.

    Attributes
    ----------
    physics, neural, bookkeeping, total : float
    body : BodyTimeSplit or None
        The split of ``physics`` into the physics engine's step, sensor reads and command writes,
        for bodies that time themselves (``time_split``).
    """

    physics: float = 0.0
    neural: float = 0.0
    bookkeeping: float = 0.0
    total: float = 0.0
    body: BodyTimeSplit | None = None

    def to_dict(self, simulated: float) -> dict[str, float]:
        rtf = simulated / self.total if self.total > 0 else float("inf")
        parts = {"physics": self.physics, "neural": self.neural, "bookkeeping": self.bookkeeping}
        if self.body is not None:
            parts.update(physics_step=self.body.step, sensors=self.body.sensors, commands=self.body.commands,
                         glue=max(self.total - self.body.step - self.body.sensors - self.body.commands
                                  - self.neural, 0.0))
        share = {k: (v / self.total if self.total > 0 else 0.0) for k, v in parts.items()}
        return {"total_s": self.total, **{f"{k}_s": v for k, v in parts.items()}, "real_time_factor": rtf,
                "share": share}


@dataclass
class RunResult:
    """What a run produced: control-rate arrays (the trace.npz layout) and its timing.

    Attributes
    ----------
    trace : dict of str to numpy.ndarray
        ``t``, ``legs``, ``swing``, ``mn``, ``joint_pos``, ... (docs/analysis.md).
    timing : Timing
    n_ticks : int
    control_dt : float
    schedules : dict of str to Schedule
    duration : float
        ``n_ticks * control_dt``.
    """

    trace: dict[str, np.ndarray]
    timing: Timing
    n_ticks: int
    control_dt: float
    schedules: dict[str, Schedule] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.n_ticks * self.control_dt


TickHook = Callable[[int], None]


class Runner:
    """Runs one compiled circuit on one body: every control tick, sensors in, neural steps, commands out.

    Parameters
    ----------
    compiled : CompiledCircuit
    body : Body
        E.g. :class:`~simulate.bodies.hector.PyBulletHector` or
        :class:`~simulate.bodies.frozen.FrozenBody`.
    schedules : dict of str to Schedule or float or sequence of (t, value)
        The global inputs by name (``{"velocity": 30}``).
    record : sequence of str, optional
        Flat unit names added to the trace (``units``, ``unit_names``).
    hooks : sequence of callable, optional
        Called with the tick number after every tick (e.g. a video recorder).

    Raises
    ------
    CircuitError
        The circuit's inputs and outputs do not match the body's channels.
    """

    def __init__(self, compiled: CompiledCircuit, body, schedules: dict[str, Schedule | float | Sequence[Point]],
                 record: Sequence[str] = (), hooks: Sequence[TickHook] = ()) -> None:
        self.compiled = compiled
        self.body = body
        self.schedules = {k: Schedule.parse(v) for k, v in schedules.items()}
        self.binding = bind(compiled, body.sensor_names, body.command_names, self.schedules)
        self.signals, self.rec_units = recording_plan(compiled, record)
        self.extra_units = list(record)
        self.legs = list((compiled.recordings or {}).get("instances", []))
        self.hooks = list(hooks)

    @cached_property
    def engine(self) -> Engine:
        """The runner's own one-copy engine, built on first use (a batch of runners shares one)."""
        return Engine(self.compiled)

    def run(self, duration: float, seed: int | None = None, quiet: bool = True) -> RunResult:
        """Simulate ``duration`` seconds (rounded to whole control ticks)."""
        dt = float(self.body.control_dt)
        n = int(round(duration / dt))
        if n < 1:
            raise CircuitError(f"duration {duration} s is shorter than one control tick ({dt} s)", _RUNNER)
        t_start = np.arange(n) * dt
        sched = np.zeros((n, len(self.compiled.input_names)))
        for i, s in self.binding.scheduled.items():
            sched[:, i] = s.values(t_start + 1e-9 * dt)
        timing = Timing()
        wall0 = time.perf_counter()
        self.engine.reset()
        sensors = np.asarray(self.body.reset(seed), dtype=np.float64)
        progress = _progress(n, dt, quiet)
        try:
            if getattr(self.body, "open_loop", False):
                rec = self._run_open_loop(n, sched, timing, progress)
            else:
                rec = self._run_closed_loop(n, sched, sensors, timing, progress)
        finally:
            if progress is not None:
                progress.close()
        trace = self._assemble(n, dt, rec)
        timing.total = time.perf_counter() - wall0
        timing.bookkeeping = max(timing.total - timing.physics - timing.neural, 0.0)
        split = getattr(self.body, "time_split", None)
        timing.body = BodyTimeSplit(split.step, split.sensors, split.commands) if split is not None else None
        return RunResult(trace, timing, n, dt, self.schedules)

    # -- loops ------------------------------------------------------------------------------

    def _run_closed_loop(self, n: int, sched: np.ndarray, sensors: np.ndarray, timing: Timing, progress) -> dict:
        b = self.binding
        engine, body = self.engine, self.body
        from_body = np.flatnonzero(b.sensor_src >= 0)
        src = b.sensor_src[from_body]
        rec_idx = self.compiled.indices(self.rec_units)
        obs0 = body.observe()
        rec = _Buffers(n, len(rec_idx), len(self.binding.command_dst), obs0)
        commands = np.zeros(b.n_commands)
        inputs = sched[0].copy()
        perf = time.perf_counter
        physics = neural = 0.0
        for i in range(n):
            t0 = perf()
            inputs[:] = sched[i]
            inputs[from_body] = sensors[src]
            out = engine.tick(inputs[None])[0]
            t1 = perf()
            commands[b.command_dst] = out
            sensors = body.step(commands)
            obs = body.observe()
            t2 = perf()
            rec.units[i] = engine.v[0, rec_idx]
            rec.outputs[i] = out
            rec.store(i, obs)
            for hook in self.hooks:
                hook(i)
            if (i + 1) % CHECK_EVERY == 0 or i + 1 == n:
                self._check_finite(i, progress)
            physics += t2 - t1
            neural += t1 - t0
        timing.physics += physics
        timing.neural += neural
        return rec.as_dict()

    def _run_open_loop(self, n: int, sched: np.ndarray, timing: Timing, progress) -> dict:
        b = self.binding
        engine, body = self.engine, self.body
        from_body = np.flatnonzero(b.sensor_src >= 0)
        src = b.sensor_src[from_body]
        rec = _Buffers(n, len(self.rec_units), len(b.command_dst), body.observe())
        done = 0
        while done < n:
            m = min(OPEN_LOOP_CHUNK, n - done)
            inputs = sched[done:done + m].copy()
            inputs[:, from_body] = body.sensors_block(done, m)[:, src]
            t1 = time.perf_counter()
            out, recording = engine.run(m, inputs=inputs[:, None, :], record=self.rec_units or None)
            t2 = time.perf_counter()
            commands = np.zeros((m, b.n_commands))
            commands[:, b.command_dst] = out[:, 0]
            body.receive_block(commands)
            rec.outputs[done:done + m] = out[:, 0]
            if recording is not None:
                rec.units[done:done + m] = recording.values[:, 0]
            rec.store_block(done, m, body.observe_block(done, m))
            done += m
            self._check_finite(done - 1, progress, advance=m)
            timing.neural += t2 - t1
        return rec.as_dict()

    def _check_finite(self, i: int, progress, advance: int | None = None) -> None:
        v = self.engine.v[0]
        if not np.isfinite(v).all():
            bad = self.compiled.names[int(np.flatnonzero(~np.isfinite(v))[0])]
            declared_at = self.compiled.graph.nodes[bad].get("loc") if bad in self.compiled.graph else None
            raise NonFiniteState(bad, (i + 1) * self.body.control_dt, declared_at)
        if progress is not None:
            progress.update(advance if advance is not None else (i % CHECK_EVERY) + 1)

    # -- trace ------------------------------------------------------------------------------

    def _assemble(self, n: int, dt: float, rec: dict) -> dict[str, np.ndarray]:
        signals = evaluate_signals(self.signals, self.rec_units, rec["units"])
        n_legs = len(self.legs)
        body_legs = list(getattr(self.body, "leg_names", self.legs))
        order = [body_legs.index(leg) for leg in self.legs] if set(self.legs) <= set(body_legs) else list(range(n_legs))
        trace: dict[str, np.ndarray] = {"t": (np.arange(n) + 1) * dt, "legs": np.array(self.legs, dtype=str)}
        for key, value in signals.items():
            trace[key] = value
        if "swing" in trace:
            trace["swing"] = trace["swing"] != 0
        cmd = np.zeros((n, self.binding.n_commands))
        cmd[:, self.binding.command_dst] = rec["outputs"]
        if self.binding.n_commands % max(len(body_legs), 1) == 0 and body_legs:
            trace["cmd_vel"] = cmd.reshape(n, len(body_legs), -1)[:, order]
        for key in ("joint_pos", "motor_pos", "contact"):
            if key in rec:
                trace[key] = rec[key][:, order]
        for key in ("body_pos", "body_rpy"):
            if key in rec:
                trace[key] = rec[key]
        if "contact" in trace:
            trace["contact"] = trace["contact"].astype(bool)
        if self.extra_units:
            cols = [self.rec_units.index(u) for u in self.extra_units]
            trace["unit_names"] = np.array(self.extra_units, dtype=str)
            trace["units"] = rec["units"][:, cols]
        return trace


class _Buffers:
    """Preallocated per-tick storage of unit values, outputs and body observations."""

    KEYS = ("joint_pos", "motor_pos", "body_pos", "body_rpy", "contact")

    def __init__(self, n: int, n_units: int, n_outputs: int, first_obs: dict[str, np.ndarray]) -> None:
        self.units = np.zeros((n, n_units))
        self.outputs = np.zeros((n, n_outputs))
        self.obs = {k: np.zeros((n, *np.shape(first_obs[k])), dtype=np.asarray(first_obs[k]).dtype)
                    for k in self.KEYS if k in first_obs}

    def store(self, i: int, obs: dict[str, np.ndarray]) -> None:
        for k, buf in self.obs.items():
            buf[i] = obs[k]

    def store_block(self, start: int, m: int, obs: dict[str, np.ndarray]) -> None:
        """``obs[k]`` is one observation (broadcast over the block) or ``[m, ...]`` rows."""
        for k, buf in self.obs.items():
            buf[start:start + m] = obs[k]

    def as_dict(self) -> dict[str, np.ndarray]:
        return {"units": self.units, "outputs": self.outputs, **self.obs}


def _progress(n: int, dt: float, quiet: bool):
    if quiet or n * dt < PROGRESS_MIN_DURATION:
        return None
    from tqdm import tqdm

    return tqdm(total=n, unit="tick", desc="simulating", leave=False, mininterval=0.5)


def run_circuit(compiled: CompiledCircuit, body, duration: float, schedules: dict, seed: int | None = None,
                record: Sequence[str] = (), quiet: bool = True, hooks: Sequence[TickHook] = ()) -> RunResult:
    """One call for scripts and tests: bind, run, return the result.

    Parameters
    ----------
    compiled : CompiledCircuit
    body : Body
    duration : float
        Simulated seconds (whole control ticks).
    schedules : dict
        As for :class:`Runner`.
    seed : int, optional
    record : sequence of str, optional
    quiet : bool, optional
        No progress bar.
    hooks : sequence of callable, optional

    Returns
    -------
    RunResult

    Raises
    ------
    CircuitError
        Binding problems, or a duration shorter than one tick.
    NonFiniteState
        A unit became NaN or infinite.

    Examples
    --------
    >>> from nwn_dsl import compile_circuit
    >>> from nwn_dsl.library import library_path
    >>> from simulate.bodies.frozen import FrozenBody
    >>> compiled = compile_circuit(library_path("neurowalknet/hexapod.yaml"))
    >>> with FrozenBody(posture="default") as body:
    ...     result = run_circuit(compiled, body, 0.1, {"velocity": 30})
    >>> result.n_ticks, result.trace["mn"].shape
    (10, (10, 6, 6))
    """
    return Runner(compiled, body, schedules, record=record, hooks=hooks).run(duration, seed=seed, quiet=quiet)
