"""simulate — the engine, bodies and the closed-loop runner."""

from simulate._lazy import lazy_attributes

#: Public name → submodule that defines it. Submodules are imported on first use, so importing
#: the package (for one function, or the CLI's start-up) does not load everything.
_LAZY = {
    "Engine": "engine",
    "Recording": "engine",
    "ParallelEngine": "parallel",
    "Runner": "runner",
    "RunResult": "runner",
    "Schedule": "runner",
    "bind": "runner",
    "run_circuit": "runner",
}

__all__ = ["Engine", "ParallelEngine", "Recording", "RunResult", "Runner", "Schedule", "bind", "run_circuit"]

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
