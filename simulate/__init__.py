"""simulate — the engine, bodies and the closed-loop runner."""

from importlib import import_module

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


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
