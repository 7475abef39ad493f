"""Node positions computed ahead of drawing: Graphviz ``dot`` when it is installed, the grid of
:mod:`nwn_dsl.diagram`'s fallback otherwise.

Pages that draw a circuit themselves (the explorer of :mod:`nwn.explore`) need coordinates,
not pictures. :func:`positions` lays out many small graphs at once: with Graphviz in one ``dot``
run (left to right, every node the same size), without it as a grid in declaration order, the
arrangement the matplotlib diagrams use. Coordinates are in points, y downwards, with the
top-left corner of the layout at (0, 0).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from collections.abc import Sequence
from typing import NamedTuple

import networkx as nx

__all__ = ["LAYOUTS", "Layout", "grid_positions", "positions"]

#: ``positions(..., renderer=)``: as the diagram renderers, ``auto`` uses Graphviz when present.
LAYOUTS = ("auto", "graphviz", "grid")
_TIMEOUT = 300.0
_PLAIN_NODE = re.compile(r"^node (n\d+) (\S+) (\S+) ")
_PLAIN_GRAPH = re.compile(r"^graph (\S+) (\S+) (\S+)")


class Layout(NamedTuple):
    """Positions of one graph.

    Attributes
    ----------
    pos : dict
        Node → (x, y) of its centre.
    width, height : float
        What the layout covers.
    """

    pos: dict[str, tuple[float, float]]
    width: float
    height: float


def grid_positions(nodes: Sequence[str], cell: tuple[float, float]) -> Layout:
    """Nodes row by row in a grid about 1.6 times as wide as high (the diagrams' fallback).

    Parameters
    ----------
    nodes : sequence of str
    cell : (float, float)
        Width and height of a cell.

    Returns
    -------
    Layout

    Examples
    --------
    >>> grid_positions(["a", "b", "c"], (10, 5))
    Layout(pos={'a': (5.0, 2.5), 'b': (15.0, 2.5), 'c': (25.0, 2.5)}, width=30.0, height=5.0)
    """
    from .diagram import _box_shape

    if not nodes:
        return Layout({}, 0.0, 0.0)
    cols, rows = _box_shape(len(nodes))
    pos = {n: ((i % cols + 0.5) * cell[0], (i // cols + 0.5) * cell[1]) for i, n in enumerate(nodes)}
    return Layout(pos, float(cols * cell[0]), float(rows * cell[1]))


def _dot_text(G: nx.MultiDiGraph, index: dict[str, str], size: tuple[float, float]) -> str:
    lines = ["digraph {", "  graph [rankdir=LR, nodesep=0.12, ranksep=0.3, splines=false];",
             f"  node [shape=box, fixedsize=true, width={size[0] / 72:.3f}, height={size[1] / 72:.3f}, label=\"\"];"]
    lines += [f"  {index[n]};" for n in G]
    lines += [f"  {index[u]} -> {index[v]};" for u, v in G.edges() if u != v]
    return "\n".join(lines + ["}"]) + "\n"


def _graphviz(graphs: Sequence[nx.MultiDiGraph], size: tuple[float, float], dot: str) -> list[Layout]:
    """All graphs in one ``dot -Tplain`` run (dot lays out each graph of its input in turn)."""
    indices = [{n: f"n{i}" for i, n in enumerate(G)} for G in graphs]
    text = "".join(_dot_text(G, index, size) for G, index in zip(graphs, indices))
    result = subprocess.run([dot, "-Tplain"], input=text.encode(), capture_output=True, timeout=_TIMEOUT)
    if result.returncode != 0:
        message = result.stderr.decode(errors="replace").strip()
        raise subprocess.CalledProcessError(result.returncode, result.args, stderr=message or "(no message)")
    layouts: list[Layout] = []
    names = iter(indices)
    current: dict[str, tuple[float, float]] = {}
    width = height = 0.0
    back: dict[str, str] = {}
    for line in result.stdout.decode().splitlines():
        if m := _PLAIN_GRAPH.match(line):
            back = {v: k for k, v in next(names).items()}
            current, width, height = {}, float(m[2]) * 72, float(m[3]) * 72
        elif m := _PLAIN_NODE.match(line):
            current[back[m[1]]] = (float(m[2]) * 72, height - float(m[3]) * 72)
        elif line == "stop":
            layouts.append(Layout(current, width, height))
    if len(layouts) != len(graphs):
        raise subprocess.SubprocessError(f"dot returned {len(layouts)} layouts for {len(graphs)} graphs")
    return layouts


def positions(graphs: Sequence[nx.MultiDiGraph], size: tuple[float, float], renderer: str = "auto",
              cell: tuple[float, float] | None = None) -> tuple[list[Layout], str]:
    """Lay out every graph; returns the layouts and what computed them ("graphviz" or "grid").

    Parameters
    ----------
    graphs
        The graphs; their node order is the grid's order.
    size
        Width and height of every node in points (Graphviz keeps them apart).
    renderer
        One of :data:`LAYOUTS`; ``auto`` falls back to the grid if ``dot`` is missing or fails.
    cell
        The grid's cell (default: ``size`` with a margin).

    Raises
    ------
    ValueError
        For an unknown renderer.
    RuntimeError
        For ``graphviz`` without the ``dot`` program.
    """
    if renderer not in LAYOUTS:
        raise ValueError(f"unknown layout '{renderer}'; use {', '.join(LAYOUTS)}")
    if renderer in ("auto", "graphviz") and graphs:
        dot = shutil.which("dot")
        if dot is None and renderer == "graphviz":
            raise RuntimeError("the Graphviz layout needs the 'dot' program (e.g. apt-get install graphviz)")
        if dot is not None:
            try:
                return _graphviz(graphs, size, dot), "graphviz"
            except (subprocess.SubprocessError, OSError):
                if renderer == "graphviz":
                    raise
    cell = cell or (size[0] * 1.25, size[1] * 1.3)
    return [grid_positions(list(G), cell) for G in graphs], "grid"
