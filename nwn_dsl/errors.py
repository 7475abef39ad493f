"""Errors of the circuit language: every one names a file, line and column.

Messages quote names, labels and values from files, so :func:`printable` escapes what a
terminal would act on (escape sequences, carriage returns, bidirectional overrides): a problem
is printed as text, one line, whatever the file contains. Every layer's command-line printing
uses it for user-provided strings.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

__all__ = ["MAX_MESSAGE", "UNKNOWN", "CircuitError", "Location", "Problem", "ProblemList", "display_path",
           "printable", "shorten", "suggest"]


@dataclass(frozen=True)
class Location:
    """A place in a source file (1-based line and column; 0 when unknown).

    Attributes
    ----------
    file : str
    line, column : int

    Examples
    --------
    >>> str(Location("leg.yaml", 12, 5)), str(Location("nwn run"))
    ('leg.yaml:12:5', 'nwn run')
    """

    file: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.column}"
        return self.file


UNKNOWN = Location("<unknown>")
#: a validation message quoting a 100,000-character name is cut to its two ends
MAX_MESSAGE = 1000


def display_path(path: str | Path) -> str:
    """A path relative to the working directory when it lies below it, for readable messages.

    A path that cannot be resolved (a symbolic link loop, a deleted working directory) is
    shown as given: naming a bad file must not fail.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    str

    Examples
    --------
    >>> import pathlib
    >>> display_path(pathlib.Path.cwd() / "circuits" / "leg.yaml")
    'circuits/leg.yaml'
    """
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except (ValueError, OSError, RuntimeError):
        return str(p)


def _escape(char: str) -> str:
    code = ord(char)
    if code < 0x100:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def printable(text: object) -> str:
    """``str(text)`` with every character Python does not call printable shown as an escape.

    Control characters (ESC, BEL, carriage return, newline, ...), C1 controls, bidirectional
    and zero-width format characters, unpaired surrogates of undecodable file names and
    unassigned code points become ``\\x1b``, ``\\u202e``, ...: a label cannot clear the screen,
    retitle the window or start a new line. Backslashes stay as they are. Idempotent.

    Examples
    --------
    >>> printable("title\\x1b]0;pwned\\x07 and \\x1b[2J")
    'title\\\\x1b]0;pwned\\\\x07 and \\\\x1b[2J'
    >>> printable("FL.alpha.pro → 3.5 µm")
    'FL.alpha.pro → 3.5 µm'
    """
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else _escape(c) for c in text)


@dataclass(frozen=True)
class Problem:
    """One validation problem at one place.

    Attributes
    ----------
    location : Location
    message : str
        What was found, what was expected, and the fix where there is one.

    Examples
    --------
    >>> str(Problem(Location("leg.yaml", 3, 7), "unknown key 'sing' (did you mean 'sign'?)"))
    "leg.yaml:3:7: unknown key 'sing' (did you mean 'sign'?)"
    """

    location: Location
    message: str

    def __str__(self) -> str:
        return printable(f"{self.location}: {self.message}")


class CircuitError(Exception):
    """One or more problems in circuit input (or any data file); ``str()`` lists them, one per line.

    Parameters
    ----------
    problems : iterable of Problem, Problem or str
        A message alone is placed at ``location``.
    location : Location, optional
        Where a single message applies.

    Attributes
    ----------
    problems : list of Problem

    Examples
    --------
    >>> err = CircuitError("no unit 'x'", Location("c.yaml", 4, 3))
    >>> str(err), len(err.problems)
    ("c.yaml:4:3: no unit 'x'", 1)
    """

    def __init__(self, problems: Iterable[Problem] | Problem | str, location: Location | None = None):
        if isinstance(problems, str):
            problems = [Problem(location or UNKNOWN, problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems: list[Problem] = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


def shorten(text: str, limit: int = 40, tail: int = 8) -> str:
    """``text`` as it is, or its two ends when it is longer than ``limit`` (a 400-digit number in a message).

    Parameters
    ----------
    text : str
    limit : int, optional
    tail : int, optional
        Characters kept at the end.

    Returns
    -------
    str

    Examples
    --------
    >>> shorten("9" * 50, limit=10, tail=3)
    '99999...999 (50 characters)'
    """
    return text if len(text) <= limit else f"{text[:limit // 2]}...{text[-tail:]} ({len(text)} characters)"


def suggest(name: str, candidates: Iterable[str]) -> str:
    """A ``" (did you mean 'x'?)"`` suffix for a misspelt name, or an empty string.

    The closest candidate with a difflib ratio of at least 0.6 is suggested: ``sing`` → ``sign``,
    while a two-letter name that differs in one letter (``cn`` for ``cm``, ratio 0.5) gets none.

    Parameters
    ----------
    name : str
    candidates : iterable of str

    Returns
    -------
    str

    Examples
    --------
    >>> suggest("sing", ["sign", "init", "cm"]), suggest("cn", ["sign", "init", "cm"])
    (" (did you mean 'sign'?)", '')
    """
    matches = difflib.get_close_matches(str(name), [str(c) for c in candidates], n=1, cutoff=0.6)
    return f" (did you mean '{matches[0]}'?)" if matches else ""


class ProblemList:
    """Collects problems so that one run reports all of them, not just the first.

    Attributes
    ----------
    problems : list of Problem

    Examples
    --------
    >>> found = ProblemList()
    >>> found.add(Location("c.yaml", 1, 1), "first")
    >>> found.add(None, "second")
    >>> try:
    ...     found.raise_if_any()
    ... except CircuitError as exc:
    ...     print(exc)
    c.yaml:1:1: first
    <unknown>: second
    """

    def __init__(self) -> None:
        self.problems: list[Problem] = []

    def add(self, location: Location | None, message: str) -> None:
        self.problems.append(Problem(location or UNKNOWN, shorten(message, MAX_MESSAGE, MAX_MESSAGE // 3)))

    def raise_if_any(self) -> None:
        if self.problems:
            raise CircuitError(self.problems)

    def __bool__(self) -> bool:
        return bool(self.problems)
