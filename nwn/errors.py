"""The errors and warnings of the application: what a script catches, what the command line prints.

Bad input is one of two kinds: a circuit, overlay or data file that is wrong
(:class:`nwn_dsl.errors.CircuitError`, with ``file:line:col``), or arguments that are wrong
(:class:`UsageError`: a flag or a keyword argument, an impossible combination, a folder that may
not be written). The command line prints either as one line per problem and exits 2; a missing
optional package is :class:`MissingDependency`, which names the extra to install.
"""

from __future__ import annotations

from importlib import import_module
from types import ModuleType

from nwn_dsl.errors import CircuitError

__all__ = ["CircuitError", "MissingDependency", "NwnWarning", "UsageError", "require"]


class UsageError(CircuitError):
    """Bad arguments to a command or to a function of :mod:`nwn` (not a circuit file).

    A subclass of :class:`~nwn_dsl.errors.CircuitError`, so that code catching any bad input
    catches both; its one problem is located at the command (e.g. ``nwn run: ...``).

    Examples
    --------
    >>> from nwn_dsl.errors import Location
    >>> str(UsageError("--duration must be positive, got -1", Location("nwn run")).problems[0])
    'nwn run: --duration must be positive, got -1'
    """


class MissingDependency(ImportError):
    """An optional package a command needs is not installed; the message says how to install it.

    See Also
    --------
    require : raises it.
    """


class NwnWarning(UserWarning):
    """A setting that runs, but not as written (e.g. a clipped input); the message names the better option.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warnings.warn("velocity 80 mV is clipped to 50 mV", NwnWarning)
    >>> caught[0].category.__name__
    'NwnWarning'
    """


def require(module: str, extra: str, what: str) -> ModuleType:
    """Import ``module`` or raise :class:`MissingDependency` naming the extra that brings it.

    Examples
    --------
    >>> require("json", "test", "reading JSON").__name__
    'json'
    >>> require("no_such_module_here", "video", "a video")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    nwn.errors.MissingDependency: a video needs ... 'no_such_module_here': pip install 'nwn-toolkit[video]'
    """
    try:
        return import_module(module)
    except ImportError:
        raise MissingDependency(f"{what} needs the Python package '{module.split('.')[0]}': "
                                f"pip install 'nwn-toolkit[{extra}]'") from None
