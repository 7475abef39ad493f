"""Compilation of resolved expressions into the engine's vectorized register bytecode.

A *statement* is one declaration (a condition, a unit's applied current, an output ...)
executed for many *lanes* at once: every instance of a module (and, for population codes,
every element). All lanes of a statement share one instruction sequence; what differs
per lane (unit indices, folded parameter values) lives in per-lane operand tables. Each
instruction therefore acts on ``lanes × batch`` values in one tight loop of the engine
kernel, so a step has no Python loop at all.

Instruction layout (int64 rows): ``op, dst, a, b, c, lanes, offset, mode_a, mode_b, mode_c``.
An operand is a register, a unit value or applied current (``a`` is then an offset into
the per-lane index table) or a constant (an offset into the per-lane constant table), so
most expressions need no separate load instructions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import expr as ex
from . import opcodes

__all__ = ["BINARY_OPS", "CALL_OPS", "CONST", "CURRENT", "LOAD_OPS", "MODE_NAMES", "N_COLUMNS", "OP_NAMES", "REG",
           "STORE_OPS", "UNARY_OPS", "VALUE", "LaneCompiler", "Program", "disassemble", "shape_of"]

# Opcodes and what they mean: nwn_dsl.opcodes (one table, read by every engine).
BINARY_OPS = opcodes.by_spelling("infix")
CALL_OPS = opcodes.by_spelling("call")
UNARY_OPS = opcodes.by_spelling("prefix")
LOAD_OPS = opcodes.by_spelling("name")
STORE_OPS = opcodes.by_spelling("store")

# operand modes
REG, VALUE, CONST, CURRENT = 0, 1, 2, 3
MODE_NAMES = {REG: "r", VALUE: "v", CONST: "c", CURRENT: "i"}
N_COLUMNS = 10

OP_NAMES = {code: operation.name for code, operation in opcodes.BY_CODE.items()}


def shape_of(node: ex.Node, local: dict[str, str]) -> str:
    """A signature that is equal for lanes that can share instructions.

    Numbers become ``#`` (they go to per-lane tables), unit names their instance-free local names.

    Parameters
    ----------
    node : Node
    local : dict of str to str
        Flat name → local name.

    Returns
    -------
    str

    Examples
    --------
    >>> from nwn_dsl.expr import parse
    >>> shape_of(parse("2 * L.a + b"), {"L.a": "a"}) == shape_of(parse("3 * R.a + b"), {"R.a": "a"})
    True
    """
    if isinstance(node, ex.Num):
        return "#"
    if isinstance(node, ex.Name):
        return local.get(node.id, node.id)
    if isinstance(node, ex.Unary):
        return f"{node.op}({shape_of(node.operand, local)})"
    if isinstance(node, ex.Binary):
        return f"({shape_of(node.left, local)}{node.op}{shape_of(node.right, local)})"
    return f"{node.func}({','.join(shape_of(a, local) for a in node.args)})"


@dataclass
class Program:
    """Instructions plus the per-lane operand tables they index.

    Attributes
    ----------
    code : list of list of int
        One instruction per row (opcode, operands).
    index : list of int
        Unit indices per lane.
    consts : list of float
        Constants per lane.
    max_lanes : int
        Widest instruction (lanes).
    max_registers : int
        Registers the program needs.
    """

    code: list[list[int]] = field(default_factory=list)
    index: list[int] = field(default_factory=list)  # per-lane integer operands (unit / weight / output index)
    consts: list[float] = field(default_factory=list)  # per-lane float operands
    max_lanes: int = 1
    max_registers: int = 1

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        code = np.asarray(self.code, dtype=np.int64).reshape(-1, N_COLUMNS)
        return code, np.asarray(self.index, dtype=np.int64), np.asarray(self.consts, dtype=np.float64)


Operand = tuple[int, int]  # (mode, register number or table offset)


class LaneCompiler:
    """Emit the instructions of one statement for a list of lanes with equal shape.

    Parameters
    ----------
    program : Program
        Instructions and operand tables are appended to it.
    unit_index : dict of str to int
        Flat unit name → index in the engine's state.

    See Also
    --------
    shape_of : which lanes share instructions.
    """

    def __init__(self, program: Program, unit_index: dict[str, int]):
        self.p = program
        self.unit_index = unit_index
        self.next_reg = 0

    def _reg(self) -> int:
        r = self.next_reg
        self.next_reg += 1
        self.p.max_registers = max(self.p.max_registers, self.next_reg)
        return r

    def _emit(self, op: int, dst: int, lanes: int, *operands: Operand, offset: int = 0) -> None:
        refs = [ref for _, ref in operands] + [-1] * (3 - len(operands))
        modes = [mode for mode, _ in operands] + [REG] * (3 - len(operands))
        self.p.code.append([op, dst, refs[0], refs[1], refs[2], lanes, offset, *modes])

    def _index_table(self, values: list[int]) -> int:
        offset = len(self.p.index)
        self.p.index.extend(values)
        return offset

    def _const_table(self, values: list[float]) -> int:
        offset = len(self.p.consts)
        self.p.consts.extend(values)
        return offset

    def expression(self, nodes: list[ex.Node]) -> Operand:
        """Emit code for ``nodes`` (one per lane, same shape); return the operand holding it."""
        lanes = len(nodes)
        self.p.max_lanes = max(self.p.max_lanes, lanes)
        first = nodes[0]
        if isinstance(first, ex.Num):
            return CONST, self._const_table([n.value for n in nodes])
        if isinstance(first, ex.Name):
            if first.id in LOAD_OPS:
                r = self._reg()
                self._emit(LOAD_OPS[first.id], r, lanes)
                return REG, r
            return VALUE, self._index_table([self.unit_index[n.id] for n in nodes])
        if isinstance(first, ex.Unary):
            a = self.expression([n.operand for n in nodes])
            r = self._reg()
            self._emit(UNARY_OPS[first.op], r, lanes, a)
            return REG, r
        if isinstance(first, ex.Binary):
            a = self.expression([n.left for n in nodes])
            b = self.expression([n.right for n in nodes])
            r = self._reg()
            self._emit(BINARY_OPS[first.op], r, lanes, a, b)
            return REG, r
        if isinstance(first, ex.Call):
            if first.func == "iapp":
                return CURRENT, self._index_table([self.unit_index[n.args[0].id] for n in nodes])
            args = [self.expression([n.args[i] for n in nodes]) for i in range(len(first.args))]
            r = self._reg()
            self._emit(CALL_OPS[first.func], r, lanes, *args)
            return REG, r
        raise TypeError(first)

    def mask(self, nodes: list[ex.Node]) -> Operand:
        """A condition evaluated once into a register, so that later actions cannot change it."""
        operand = self.expression(nodes)
        if operand[0] == REG:
            return operand
        r = self._reg()
        self._emit(opcodes.NE, r, len(nodes), operand, (CONST, self._const_table([0.0] * len(nodes))))
        return REG, r

    def store(self, kind: str, value: Operand, targets: list[int], mask: Operand | None) -> None:
        """Write ``value`` to the targets (units, currents, weights, outputs) where ``mask`` holds."""
        mask = mask if mask is not None else (REG, -1)
        self._emit(STORE_OPS[kind], -1, len(targets), value, mask, offset=self._index_table(targets))


def disassemble(program: Program) -> str:
    """A readable listing of a program, one instruction per line (for debugging).

    Parameters
    ----------
    program : Program

    Returns
    -------
    str
    """
    lines = []
    for op, dst, a, b, c, lanes, offset, ma, mb, mc in program.code:
        args = " ".join(f"{MODE_NAMES[m]}{x}" for m, x in ((ma, a), (mb, b), (mc, c)) if x >= 0)
        lines.append(f"{OP_NAMES.get(op, op):>10} r{dst} <- {args} x{lanes} @{offset}")
    return "\n".join(lines)
