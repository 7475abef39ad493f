"""Random command lines for every command: exit 0 or 2 (or argparse's 2), never a traceback or exit 3.

Arguments are drawn from each command's own options plus junk: numbers of every kind (nan,
inf, negative, huge), names that exist and names that do not, files that are missing. Runs are
kept to a fraction of a second so the property test stays fast.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nwn.cli import build_parser, main

REPO = Path(__file__).resolve().parents[1]
STORED_RUN = REPO / "tests" / "data" / "walk_small"
NUMBERS = ["0", "-1", "0.05", "1e308", "-1e308", "nan", "inf", "-inf", "5e-324", "1e999", "abc", ""]
WORDS = ["knebel_all", "nope", "FL", "R5chD=0.1", "R5chD=nan", "x=1", "=", "velocity=1", "frozen", "hector",
         "start", "default", "random_thing", "missing.yaml", "0:0,1:30", "1:1,0:0"]
SHORT = ["--duration", "0.05"]


def commands() -> list[str]:
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    return sorted(sub.choices)


def options_of(command: str) -> list[str]:
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    return sorted({s for a in sub.choices[command]._actions for s in a.option_strings if s not in ("-h", "--help")})


#: Commands whose work is long or leaves the sandbox however it is called; checked elsewhere.
SLOW = {"demo", "bench", "figures"}


@st.composite
def command_lines(draw) -> list[str]:
    command = draw(st.sampled_from([c for c in commands() if c not in SLOW]))
    options = options_of(command)
    tokens = draw(st.lists(st.one_of(st.sampled_from(options), st.sampled_from(NUMBERS), st.sampled_from(WORDS)),
                           max_size=6))
    return [command, *tokens]


def run_main(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: usage errors exit 2
            code = exc.code if isinstance(exc.code, int) else 2
    return code, err.getvalue()


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(argv=command_lines())
def test_random_command_lines_never_crash(argv, tmp_path_factory) -> None:
    folder = tmp_path_factory.mktemp("cli")
    old = os.getcwd()
    os.chdir(folder)
    try:
        if argv[0] in ("run", "sweep"):
            argv = [*argv, *SHORT, "--out", str(folder / "out")]
            if argv[0] == "run":
                argv.append("--quiet")
        elif argv[0] in ("analyze", "report", "compare"):
            run = folder / "stored_run"
            shutil.copytree(STORED_RUN, run)  # commands write into a run directory: never into the repository
            argv = [argv[0], str(run), *argv[1:]] if "--json" not in argv else argv
        code, err = run_main(argv)
    finally:
        os.chdir(old)
    assert code in (0, 2), (argv, code, err)
    assert "Traceback" not in err and "internal error" not in err, (argv, err)


@pytest.mark.parametrize("command", sorted(set(commands()) - SLOW))
def test_each_command_rejects_an_unknown_option_with_exit_2(command) -> None:
    code, err = run_main([command, "--no-such-option"])
    assert code == 2 and "unrecognized arguments" in err or "required" in err, err


def test_an_unexpected_error_is_one_line_and_exit_3(monkeypatch) -> None:
    """A fault injected into a command: one line naming the type, exit 3; --debug shows the traceback."""
    import nwn.cli.circuit as circuit

    def broken(ns):
        raise ZeroDivisionError("injected fault")

    monkeypatch.setattr(circuit, "cmd_validate", broken)
    code, err = run_main(["validate"])
    assert code == 3
    assert err.strip() == ("nwn: internal error: ZeroDivisionError: injected fault "
                           "(run with --debug for the traceback)")
    code, err = run_main(["--debug", "validate"])
    assert code == 3 and "Traceback" in err and "injected fault" in err
