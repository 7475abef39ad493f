"""simulate — the engine, bodies and the experiment runner."""

from .engine import Engine, Recording
from .runner import Runner, RunResult, Schedule, bind, run_circuit

__all__ = ["Engine", "Recording", "RunResult", "Runner", "Schedule", "bind", "run_circuit"]
