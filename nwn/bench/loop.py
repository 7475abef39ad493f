"""Closed-loop real-time factor: the 80 s forward walk on PyBullet Hector, with its time split.

Simulated seconds per wall second and the shares of PyBullet's own step, sensor reads
(``getJointStates`` every physics step; base pose and contacts every tick), command writes (the
drive law and ``setJointMotorControlArray`` every physics step), the neural engine (one
compiled tick per control tick) and glue (the rest: binding, recording, the trace). No run
directory is written: this measures the loop, not the disk. ``nwn bench`` (``--closed-loop``)
and ``benchmarks/closed_loop.py`` call :func:`measure`.

On a shared machine the wall clock also counts the time other processes hold the cores, so
the result also gives the real-time factor over this process's CPU time
(``real_time_factor_cpu``), which is what the loop itself costs.
"""

from __future__ import annotations

import os
import time

__all__ = ["DURATION", "VELOCITY", "closed_loop_benchmarks", "format_timing", "measure", "physics_steps",
           "variants"]

TARGET = 20.0
#: The reported split of a tick: keys of the runner's timing and their labels.
SPLIT = (("physics_step", "PyBullet step"), ("sensors", "sensor reads"), ("commands", "command writes"),
         ("neural", "neural engine"), ("glue", "glue"))
DURATION = 80.0
VELOCITY = 30.0


def measure(duration: float = DURATION, velocity: float = VELOCITY, physics_dt: float | None = None,
            posture: str = "start", specialise: bool | None = None) -> dict:
    """One timed walk of the closed loop.

    Parameters
    ----------
    duration : float, optional
        Simulated seconds.
    velocity : float, optional
        mV.
    physics_dt : float, optional
        None: the body's default.
    posture : str, optional
    specialise : bool, optional
        As :class:`simulate.engine.Engine` (None: ``NWN_SPECIALISE``).

    Returns
    -------
    dict
        The run's timing (wall, physics, neural, real-time factor) and the load average.
    """
    from nwn.run.orchestrate import make_body, resolve_run
    from nwn.run.settings import make_spec
    from simulate.engine import Engine
    from simulate.runner import Runner

    spec = make_spec(velocity=velocity, posture=posture, physics_dt=physics_dt)
    compiled, settings = resolve_run(spec)
    with make_body(settings, spec) as body:
        runner = Runner(compiled, body, settings.inputs)
        runner.engine = Engine(compiled, specialise=specialise)
        generated = runner.engine.specialised
        runner.run(0.1)  # load the compiled kernels before timing
        cpu = time.process_time()
        result = runner.run(duration)
        cpu = time.process_time() - cpu
        timing = result.timing.to_dict(result.duration)
        timing["physics_dt"] = body.physics_dt
        timing["generated_kernels"] = generated
        timing["default_step"] = physics_dt is None
    timing.update(cpu_s=cpu, real_time_factor_cpu=result.duration / cpu if cpu > 0 else float("inf"))
    timing.update(duration=duration, velocity=velocity, posture=posture, load_average=os.getloadavg()[0])
    return timing


def format_timing(t: dict) -> str:
    """Two lines: the real-time factor, then where the loop's wall time went.

    Parameters
    ----------
    t : dict
        :func:`measure`'s result.

    Returns
    -------
    str
    """
    share = t["share"]
    kernels = ", generated kernels" if t.get("generated_kernels") else ""
    head = (f"closed loop, {t['duration']:g} s at {t['velocity']:g} mV, physics step {t['physics_dt'] * 1e3:g} ms"
            f"{kernels}: "
            f"{t['total_s']:.2f} s wall, {t['real_time_factor']:.1f}x real time "
            f"({t['real_time_factor_cpu']:.1f}x over CPU time"
            + (f"; target {TARGET:g}x)" if t.get("default_step", True) else ")"))
    parts = SPLIT if "physics_step_s" in t else (("physics", "physics"), ("neural", "neural engine"),
                                                 ("bookkeeping", "bookkeeping"))
    split = ", ".join(f"{label} {t[key + '_s']:.2f} s ({share[key]:.0%})" for key, label in parts)
    return f"{head}\n  {split}; load average {t['load_average']:.2f}"


def variants() -> list[dict]:
    """What ``nwn bench`` measures: the default physics step with the default engine and with the
    generated kernels (``NWN_SPECIALISE=1``), then the reference step, if it differs.

    Returns
    -------
    list of dict
        Keyword arguments of :func:`measure`.
    """
    steps = physics_steps()
    return [{"physics_dt": steps[0]}, {"physics_dt": steps[0], "specialise": True}] + \
        [{"physics_dt": dt} for dt in steps[1:]]


def physics_steps() -> list[float | None]:
    """The body's default physics step (None) and, if it differs, its reference step.

    Returns
    -------
    list of float or None
    """
    from simulate.bodies.description import load_body_description

    reference = load_body_description().physics.reference_physics_dt
    return [None] if reference is None else [None, reference]


def closed_loop_benchmarks(duration: float = DURATION) -> list[dict]:
    """``nwn bench --closed-loop``: one timed walk per :func:`variants`.

    Parameters
    ----------
    duration : float, optional

    Returns
    -------
    list of dict
    """
    return [measure(duration, **variant) for variant in variants()]
