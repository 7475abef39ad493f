"""Arguments shared by the command modules, and the run configuration built from them.

Nothing here imports the engine, the bodies or matplotlib: the CLI modules import this at start-up.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from nwn.errors import UsageError
from nwn.run.settings import RunSpec, check_input_file, default_circuit, make_spec, parse_assignments
from nwn.run.world import split_assignments
from nwn_dsl.errors import CircuitError, Location

__all__ = ["add_circuit_argument", "add_setting_arguments", "circuit_path", "config_from_args", "count",
           "default_circuit", "overlay_path", "parse_assignments"]

_HERE = Location("nwn run")
def count(text: str) -> int:
    """An argparse type for counts: a whole number, also spelt ``1e5`` (the limits are checked
    by the command, which names the flag and its limit).

    Parameters
    ----------
    text : str

    Returns
    -------
    int

    Raises
    ------
    argparse.ArgumentTypeError
        Not a whole number.

    Examples
    --------
    >>> count("2000"), count("1e15")
    (2000, 1000000000000000)
    """
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
        if value == int(value):
            return int(value)
    except (ValueError, OverflowError):
        pass
    raise argparse.ArgumentTypeError(f"expects a whole number, got '{text}'")


def add_circuit_argument(p: argparse.ArgumentParser) -> None:
    """Add the optional circuit-file positional, defaulting to the packaged neuroWalknet hexapod.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    p.add_argument("circuit", nargs="?", default=None,
                   help="circuit file (the one with 'circuit: NAME'; default: the packaged neuroWalknet hexapod)")


def circuit_path(text: str | None) -> Path:
    """The circuit file named on the command line, or the default.

    Parameters
    ----------
    text : str or None

    Returns
    -------
    pathlib.Path

    Raises
    ------
    CircuitError
        The file does not exist (one line, exit 2).
    """
    circuit = Path(text) if text else default_circuit()
    check_input_file(circuit, "a circuit file")
    return circuit


def overlay_path(text: str) -> Path:
    """An overlay file named on the command line; a clear error if it does not exist.

    Parameters
    ----------
    text : str
        The path as given.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    CircuitError
        There is no file at that path (one line, exit 2).
    """
    path = Path(text)
    if not path.is_file():
        raise CircuitError("file not found (an overlay file does not exist here)", Location(str(path)))
    return path


def add_setting_arguments(p: argparse.ArgumentParser) -> None:
    """Add the circuit, overlays, parameters and the run settings that override the circuit's ``run:`` blocks.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    add_circuit_argument(p)
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="overlay file applied after the experiment's (repeatable)")
    p.add_argument("--experiment", metavar="NAME", help="apply <circuit dir>/experiments/NAME.yaml")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="set_params",
                   help="override a global parameter, or a disturbance of the body: push.at, push.duration, "
                   "push.force.x|y|z (N), slip.leg, slip.at, slip.duration, slip.friction (repeatable)")
    p.add_argument("--scene", default=None, metavar="NAME",
                   help="the ground: a scene of circuits/scenes (flat, slope, rough, steps, ...; nwn circuits "
                   "lists them; nwn sweep: A,B,... is an axis); default: the run: blocks, else flat")
    p.add_argument("--velocity", metavar="MV", help="velocity input: a value, or T:V,T:V,... steps "
                   "(e.g. 0:0,2:30,20:0); default: the run: blocks, else the circuit's initial value")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="simulated seconds (default: the run: blocks, else 30)")
    p.add_argument("--body", default=None, metavar="NAME",
                   help="body: a description of circuits/bodies (hector) or frozen (joints held); "
                   "default: the run: blocks")
    p.add_argument("--posture", default=None, metavar="NAME",
                   help="start posture of the body description (default, start), or random (drawn from --seed); "
                   "default: the run: blocks")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="analysis window start in s (default: the run: blocks, else skip min(25%%, 10 s))")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the run (draws --posture random), recorded in the manifest (default 0)")


def config_from_args(ns: argparse.Namespace) -> RunSpec:
    """The run spec the arguments ask for; settings not given stay None (the run blocks decide).

    Parameters
    ----------
    ns : argparse.Namespace

    Returns
    -------
    RunSpec

    Raises
    ------
    UsageError
        A bad ``--set``, ``--velocity`` or experiment name.
    """
    try:
        circuit_items, world = split_assignments(ns.set_params)
        params = parse_assignments(circuit_items)
    except CircuitError as exc:
        raise UsageError("; ".join(p.message for p in exc.problems), _HERE) from None
    return make_spec(ns.circuit, overlays=ns.overlay, experiment=ns.experiment,
                     velocity=getattr(ns, "velocity", None), duration=getattr(ns, "duration", None),
                     body=getattr(ns, "body", None), posture=getattr(ns, "posture", None), seed=ns.seed,
                     params=params, physics_dt=getattr(ns, "physics_dt", None), record=getattr(ns, "record", []),
                     t_start=getattr(ns, "t_start", None), gui=getattr(ns, "gui", False),
                     video=getattr(ns, "video", None), scene=getattr(ns, "scene", None), world=world)
