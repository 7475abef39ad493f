"""The ``nwn`` command line: the parser assembled from the command-group modules, and the error policy.

Every command turns bad input into one line per problem on stderr and exit status 2. An
unexpected exception prints one line and exits 3; ``--debug`` shows its traceback instead.
Messages quote file names and values from files, so control characters in them are printed
escaped (:func:`nwn_dsl.errors.printable`).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
import warnings

from nwn._version import __version__
from nwn_dsl.errors import CircuitError, printable

__all__ = ["build_parser", "main"]

EXIT_INPUT = 2
EXIT_INTERNAL = 3
EXIT_INTERRUPTED = 130

#: Modules of :mod:`nwn.cli` that each add their commands with ``register(subparsers)``.
COMMAND_GROUPS = ("circuit", "run", "analyze", "compare", "sweep", "bench", "diff", "report", "figures", "export",
                  "explore", "hypothesis", "study")


def build_parser() -> argparse.ArgumentParser:
    """The ``nwn`` parser with every command group registered.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = argparse.ArgumentParser(prog="nwn", description="Declarative neural circuits for insect walking.")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback of an internal error")
    parser.add_argument("--version", action="version", version=f"nwn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for group in COMMAND_GROUPS:
        importlib.import_module(f"{__package__}.{group}").register(sub)
    return parser


def _input_errors() -> tuple[type[Exception], ...]:
    """Errors of the other layers that mean bad input (imported only when one is handled)."""
    from analysis.outputs import OutputError
    from analysis.run_dir import RunDirectoryError
    from analysis.window import AnalysisWindowError
    from nwn.errors import MissingDependency

    return RunDirectoryError, AnalysisWindowError, MissingDependency, OutputError


def _one_line_warnings() -> None:
    """Warnings to the user are one line, ``nwn: warning: ...``, without the source line."""
    def show(message, category, filename, lineno, file=None, line=None) -> None:
        print(printable(f"nwn: warning: {message}"), file=sys.stderr if file is None else file)

    warnings.showwarning = show


def _error(text: str) -> None:
    """One message line on stderr, control characters escaped."""
    print(printable(text), file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run one ``nwn`` command.

    Parameters
    ----------
    argv : list of str, optional
        Default: ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0, 1 (the command failed, e.g. a run stopped), 2 (bad input, one line on
        stderr), 3 (an unexpected error, one line; ``--debug`` shows the traceback).

    Examples
    --------
    >>> main(["--version"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    SystemExit: 0
    """
    _one_line_warnings()
    parser = build_parser()
    ns = parser.parse_args(argv)
    try:
        return int(ns.func(ns) or 0)
    except CircuitError as exc:
        for problem in exc.problems:
            _error(str(problem))
        return EXIT_INPUT
    except ModuleNotFoundError as exc:
        _error(f"nwn {ns.command}: error: the Python package '{exc.name}' is not installed "
               "(pip install nwn-toolkit brings everything nwn needs)")
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:
        _error(f"nwn: error: {exc}")
        return EXIT_INPUT
    except Exception as exc:  # the last line of defence: never a raw traceback unless asked
        if isinstance(exc, _input_errors()):
            _error(f"nwn {ns.command}: error: {exc}")
            return EXIT_INPUT
        if ns.debug:
            traceback.print_exc()
        else:
            _error(f"nwn: internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback)")
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())

