"""simulate — the engine, bodies and the experiment runner."""

from .engine import Engine, Recording

__all__ = ["Engine", "Recording"]
