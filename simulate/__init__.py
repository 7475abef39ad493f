"""simulate — the engine, bodies and the experiment runner."""

from .engine import Engine, Recording
from .parallel import ParallelEngine
from .runner import Runner, RunResult, Schedule, bind, run_circuit

__all__ = ["Engine", "ParallelEngine", "Recording", "RunResult", "Runner", "Schedule", "bind", "run_circuit"]
