"""Compilation of resolved expressions into the engine's vectorized register bytecode.

A *statement* is one declaration (a condition, a unit's applied current, an output ...)
executed for many *lanes* at once: every instance of a module (and, for population codes,
every element). All lanes of a statement share one instruction sequence; what differs
per lane (unit indices, folded parameter values) lives in per-lane operand tables. Each
instruction therefore acts on ``lanes × batch`` values in one tight loop of the engine
kernel, so a step has no Python loop at all.

Instruction layout (int64 rows): ``op, dst, a, b, c, lanes, offset``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import expr as ex

# opcodes (kept in sync with simulate.kernels)
LOAD_CONST, LOAD_V, LOAD_IAPP, LOAD_STEP, LOAD_TIME = 1, 2, 3, 4, 5
ADD, SUB, MUL, DIV, MIN, MAX, LT, LE, GT, GE, EQ, NE, AND, OR = range(10, 24)
NEG, ABS, NOT, SIN, COS = range(30, 35)
WHERE, CLIP = 40, 41
STORE_V, STORE_IAPP, SCALE_W, STORE_W, ACC = 50, 51, 52, 53, 54

BINARY_OPS = {"+": ADD, "-": SUB, "*": MUL, "/": DIV, "<": LT, "<=": LE, ">": GT, ">=": GE, "==": EQ, "!=": NE,
              "and": AND, "or": OR}
CALL_OPS = {"min": MIN, "max": MAX, "abs": ABS, "sin": SIN, "cos": COS, "where": WHERE, "clip": CLIP}
UNARY_OPS = {"neg": NEG, "not": NOT}
STORE_OPS = {"set": STORE_V, "iapp": STORE_IAPP, "scale": SCALE_W, "weight": STORE_W, "acc": ACC}

OP_NAMES = {v: k for k, v in globals().items() if k.isupper() and isinstance(v, int) and not k.endswith("OPS")}


def shape_of(node: ex.Node, local: dict[str, str]) -> str:
    """A signature that is equal for lanes that can share instructions.

    Numbers become ``#`` (they go to per-lane tables), unit names become their
    instance-free local names from ``local`` (flat name -> local name).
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
    """Instructions plus the per-lane operand tables they index."""

    code: list[list[int]] = field(default_factory=list)
    index: list[int] = field(default_factory=list)  # per-lane integer operands (unit / weight / output index)
    consts: list[float] = field(default_factory=list)  # per-lane float operands
    max_lanes: int = 1
    max_registers: int = 1

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        code = np.asarray(self.code, dtype=np.int64).reshape(-1, 7)
        return code, np.asarray(self.index, dtype=np.int64), np.asarray(self.consts, dtype=np.float64)


class LaneCompiler:
    """Emit the instructions of one statement for a list of lanes with equal shape."""

    def __init__(self, program: Program, unit_index: dict[str, int]):
        self.p = program
        self.unit_index = unit_index
        self.next_reg = 0

    def _reg(self) -> int:
        r = self.next_reg
        self.next_reg += 1
        self.p.max_registers = max(self.p.max_registers, self.next_reg)
        return r

    def _emit(self, op: int, dst: int = -1, a: int = -1, b: int = -1, c: int = -1, lanes: int = 1,
              offset: int = 0) -> None:
        self.p.code.append([op, dst, a, b, c, lanes, offset])

    def _index_table(self, values: list[int]) -> int:
        offset = len(self.p.index)
        self.p.index.extend(values)
        return offset

    def _const_table(self, values: list[float]) -> int:
        offset = len(self.p.consts)
        self.p.consts.extend(values)
        return offset

    def expression(self, nodes: list[ex.Node]) -> int:
        """Emit code computing ``nodes`` (one per lane, same shape); return its register."""
        lanes = len(nodes)
        self.p.max_lanes = max(self.p.max_lanes, lanes)
        first = nodes[0]
        if isinstance(first, ex.Num):
            r = self._reg()
            self._emit(LOAD_CONST, r, lanes=lanes, offset=self._const_table([n.value for n in nodes]))
            return r
        if isinstance(first, ex.Name):
            r = self._reg()
            if first.id == "step":
                self._emit(LOAD_STEP, r, lanes=lanes)
            elif first.id == "t":
                self._emit(LOAD_TIME, r, lanes=lanes)
            else:
                self._emit(LOAD_V, r, lanes=lanes, offset=self._index_table([self.unit_index[n.id] for n in nodes]))
            return r
        if isinstance(first, ex.Unary):
            a = self.expression([n.operand for n in nodes])
            r = self._reg()
            self._emit(UNARY_OPS[first.op], r, a, lanes=lanes)
            return r
        if isinstance(first, ex.Binary):
            a = self.expression([n.left for n in nodes])
            b = self.expression([n.right for n in nodes])
            r = self._reg()
            self._emit(BINARY_OPS[first.op], r, a, b, lanes=lanes)
            return r
        if isinstance(first, ex.Call):
            if first.func == "iapp":
                r = self._reg()
                self._emit(LOAD_IAPP, r, lanes=lanes,
                           offset=self._index_table([self.unit_index[n.args[0].id] for n in nodes]))
                return r
            args = [self.expression([n.args[i] for n in nodes]) for i in range(len(first.args))]
            r = self._reg()
            op = CALL_OPS[first.func]
            self._emit(op, r, *args, lanes=lanes)
            return r
        raise TypeError(first)

    def store(self, kind: str, value_reg: int, targets: list[int], mask_reg: int) -> None:
        lanes = len(targets)
        self._emit(STORE_OPS[kind], value_reg, mask_reg, lanes=lanes, offset=self._index_table(targets))


def disassemble(program: Program) -> str:
    """A readable listing of a program (for debugging and ``nwn info --program``)."""
    lines = []
    for op, dst, a, b, c, lanes, offset in program.code:
        lines.append(f"{OP_NAMES.get(op, op):>10} r{dst} <- {a} {b} {c} x{lanes} @{offset}")
    return "\n".join(lines)
