"""The limits of every count a flag or a file can set, checked before anything is allocated.

A typo (``--duration 1e12``, ``--seeds 0-1000000000``, ``--physics-dt 1e-12``) must be one line
and exit 2 at once, not an out-of-memory kill or a run that never ends. Each check names the
flag (or the file and line the value came from), the value, what it amounts to and the limit.

=================================  ==========================  ===================================
limit                              value                       flags
=================================  ==========================  ===================================
:data:`MAX_TICKS`                  1,000,000 control ticks     ``--duration`` (and ``run:`` blocks)
                                   per run                     × the body's control rate;
                                                               ``bench --duration``,
                                                               ``--sweep-duration``, ``--ticks``
:data:`MAX_PHYSICS_STEPS_PER_TICK` 1,000                       ``--physics-dt`` (and the body's
                                                               ``physics_dt``)
:data:`MAX_SWEEP_POINTS`           100,000 runs per sweep      ``--seeds``, ``--param``,
                                                               ``--velocity``, ``--overlay-set``
:data:`MAX_BOOTSTRAP`              100,000 resamples           ``compare --bootstrap``
:data:`MAX_REPEATS`                100                         ``bench --sweep-repeats``
:data:`MAX_WORKERS`                512 processes               ``--workers``
:data:`MAX_SEED`                   2**63 - 1                   ``--seed``
=================================  ==========================  ===================================

Files of run directories have limits of their own (:mod:`analysis.bounded`), and so do the
language's input files (:mod:`nwn_dsl`).
"""

from __future__ import annotations

import math

from nwn.errors import UsageError
from nwn_dsl.errors import Location

__all__ = ["MAX_BOOTSTRAP", "MAX_PHYSICS_STEPS_PER_TICK", "MAX_REPEATS", "MAX_SEED", "MAX_SWEEP_POINTS",
           "MAX_TICKS", "MAX_WORKERS", "check_count", "check_duration", "check_physics_step"]

MAX_TICKS = 1_000_000
MAX_PHYSICS_STEPS_PER_TICK = 1_000
MAX_SWEEP_POINTS = 100_000
MAX_BOOTSTRAP = 100_000
MAX_REPEATS = 100
MAX_WORKERS = 512
MAX_SEED = 2**63 - 1


def check_count(value: float, what: str, high: int, low: int = 1, unit: str = "",
                where: Location | None = None) -> int:
    """``value`` as an int in ``low .. high``.

    Parameters
    ----------
    value : int or float
    what : str
        The flag, for the message (``--workers``).
    high, low : int
        The limits (inclusive).
    unit : str, optional
        What is counted, for the message.
    where : Location, optional
        Where the message is located (the command).

    Returns
    -------
    int

    Raises
    ------
    UsageError
        Not a whole number, or outside the limits.

    Examples
    --------
    >>> check_count(8, "--workers", MAX_WORKERS)
    8
    >>> try:
    ...     check_count(0, "--ticks", MAX_TICKS)
    ... except UsageError as exc:
    ...     print(exc.problems[0].message)
    --ticks 0: must be from 1 to 1000000
    """
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) \
            or value != int(value):
        raise UsageError(f"{what} {value}: must be a whole number from {low} to {high}", where)
    count = int(value)
    suffix = f" {unit}" if unit else ""
    if count < low:
        raise UsageError(f"{what} {count}: must be from {low} to {high}{suffix}", where)
    if count > high:
        raise UsageError(f"{what} {count}{suffix}: more than the limit of {high}{suffix}", where)
    return count


def check_duration(seconds: float, control_dt: float, what: str = "--duration",
                   where: Location | None = None) -> int:
    """The control ticks of a run of ``seconds`` (positive, finite, at most :data:`MAX_TICKS`).

    Parameters
    ----------
    seconds : float
    control_dt : float
        The body's control interval (s).
    what : str, optional
        The flag or setting, for the message.
    where : Location, optional
        The command, or the file and line the duration came from.

    Returns
    -------
    int

    Raises
    ------
    UsageError
        Not a positive finite number, or more ticks than the limit.

    Examples
    --------
    >>> check_duration(30, 0.01)
    3000
    >>> try:
    ...     check_duration(1e12, 0.01)
    ... except UsageError as exc:
    ...     print(exc.problems[0].message)
    --duration 1e+12 s is 1e+14 control ticks of 0.01 s: more than the limit of 1000000 ticks (10000 s) per run
    """
    if not isinstance(seconds, (int, float)) or not math.isfinite(seconds) or seconds <= 0:
        raise UsageError(f"{what} must be a positive number of seconds, got {seconds}", where)
    ticks = seconds / control_dt
    if ticks > MAX_TICKS:
        raise UsageError(f"{what} {seconds:g} s is {ticks:.3g} control ticks of {control_dt:g} s: more than the "
                           f"limit of {MAX_TICKS} ticks ({MAX_TICKS * control_dt:g} s) per run", where)
    return max(1, round(ticks))


def check_physics_step(physics_dt: float, control_dt: float, what: str = "--physics-dt",
                       where: Location | None = None) -> int:
    """Physics steps per control tick for ``physics_dt`` (at most :data:`MAX_PHYSICS_STEPS_PER_TICK`).

    Parameters
    ----------
    physics_dt, control_dt : float
        The physics step and the control interval (s).
    what : str, optional
        The flag or field, for the message.
    where : Location, optional

    Returns
    -------
    int

    Raises
    ------
    UsageError
        Not a positive finite number, or more steps per tick than the limit.

    Examples
    --------
    >>> check_physics_step(0.002, 0.01)
    5
    """
    if not isinstance(physics_dt, (int, float)) or not math.isfinite(physics_dt) or physics_dt <= 0:
        raise UsageError(f"{what} must be a positive number of seconds, got {physics_dt}", where)
    steps = control_dt / physics_dt
    if steps > MAX_PHYSICS_STEPS_PER_TICK:
        raise UsageError(f"{what} {physics_dt:g} s is {steps:.3g} physics steps per control tick of "
                           f"{control_dt:g} s: more than the limit of {MAX_PHYSICS_STEPS_PER_TICK} (use "
                           f"{what} {control_dt / MAX_PHYSICS_STEPS_PER_TICK:g} or more)", where)
    return max(1, round(steps))
