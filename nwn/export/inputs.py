"""The values nwn's runner would write into the input units, for an export without its body.

An export has no body: the closed loop (sensors in, motor commands out) is not part of it. Its
input units get the values the run's settings give them: a schedule (the velocity command) at
the start of every control tick, and the sensors of the run's body description at its posture
(the reading of the frozen body, for which this is exact; for a simulated body it is the
reading at the start, held). This is the one module of the export that reads the run settings
and the bodies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nwn.run.orchestrate import make_body, resolve_run
from nwn.run.settings import RunSpec
from nwn_dsl.compiler import CompiledCircuit
from simulate.bodies.registry import FROZEN
from simulate.runner import bind

__all__ = ["InputPlan", "plan_inputs"]


@dataclass(frozen=True)
class InputPlan:
    """What an export writes into its inputs, and the run it describes.

    Attributes
    ----------
    changes : dict
        Input unit → ``[(first tick, value), ...]``, the first at tick 0.
    ticks : int
        Control ticks of the run (its duration).
    body : str
        The body whose sensors the inputs hold (a frozen body).
    held_from_body : bool
        True when the run's body is simulated and the export holds its sensors at the posture.
    settings : dict
        The run settings with their sources (as ``manifest.json`` records them).
    """

    changes: dict[str, list[tuple[int, float]]]
    ticks: int
    body: str
    held_from_body: bool
    settings: dict

    def constant(self) -> dict[str, float]:
        """The inputs that hold one value for the whole run (their start value)."""
        return {unit: values[0][1] for unit, values in self.changes.items() if len(values) == 1}

    def scheduled(self) -> dict[str, list[tuple[int, float]]]:
        """The inputs whose value changes during the run."""
        return {unit: values for unit, values in self.changes.items() if len(values) > 1}


def plan_inputs(config: RunSpec) -> tuple[CompiledCircuit, InputPlan]:
    """Compile ``config``'s circuit and work out the values of its inputs over its run.

    Raises
    ------
    CircuitError
        For bad settings (an unknown body, a bad velocity schedule), as ``nwn run`` does.
    """
    compiled, settings = resolve_run(config)
    held = not settings.body.startswith(FROZEN)
    if held:
        settings.body = f"{FROZEN}:{settings.body}"
    body = make_body(settings, config)
    try:
        binding = bind(compiled, body.sensor_names, body.command_names, settings.inputs)
        sensors = np.asarray(body.reset(config.seed), dtype=np.float64)
        dt = float(body.control_dt)
    finally:
        body.close()
    ticks = max(int(round(settings.duration / dt)), 1)
    tick_starts = np.arange(ticks) * dt
    changes: dict[str, list[tuple[int, float]]] = {}
    for k, unit in enumerate(compiled.input_names):
        if k in binding.scheduled:
            values = binding.scheduled[k].values(tick_starts + 1e-9 * dt)
            steps = [0, *(int(i) for i in np.flatnonzero(np.diff(values)) + 1)]
            changes[unit] = [(i, float(values[i])) for i in steps]
        else:
            changes[unit] = [(0, float(sensors[binding.sensor_src[k]]))]
    return compiled, InputPlan(changes, ticks, settings.body, held, settings.to_json())

