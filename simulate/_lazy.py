"""Package attributes that import their submodule on first use (PEP 562).

The engine pulls in numba and the robot PyBullet: importing ``simulate`` for one name must not
load both, and the command line's start-up must not load either.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib import import_module

__all__ = ["lazy_attributes"]


def lazy_attributes(package: str, names: Mapping[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for a package whose names live in submodules, imported on first use.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : mapping of str to str
        Public name → the submodule (relative to ``package``) that defines it.

    Returns
    -------
    (callable, callable)
        ``__getattr__`` (raises ``AttributeError`` for other names) and ``__dir__``.

    Examples
    --------
    >>> getattr_, dir_ = lazy_attributes("simulate.bodies", {"body_names": "registry"})
    >>> getattr_("body_names")()[:2], dir_()
    (['hector', 'frozen'], ['body_names'])
    """
    def getattr_(name: str) -> object:
        if name in names:
            value = getattr(import_module(f".{names[name]}", package), name)
            import_module(package).__dict__[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def dir_() -> list[str]:
        return sorted(names)

    return getattr_, dir_
