"""Kernel source generated from the opcode table: the interpreter's dispatch and straight-line lanes.

:mod:`nwn_dsl.opcodes` gives every operation one scalar template. From it this module writes

* the scalar interpreter ``_instruction`` (one copy, or ``w`` copies in a loop) and the tile
  interpreter ``_instruction_tile`` (``W`` copies as one LLVM vector, :mod:`simulate.simd`),
  which :mod:`simulate.kernels` compiles once at import: one branch per lowered opcode, each a
  loop over the instruction's lanes;
* the statement of one lane for :mod:`simulate.codegen` (:func:`scalar_statement`).

A tile computes a template on vectors where every part of it has a vector form (arithmetic,
comparisons, ``&``, ``|``, ``pick``, ``min``, ``max``, ``abs``: :func:`vector_expression`),
else element by element with the scalar template (``sin``, ``cos``). Either way each element
sees the IEEE operations of the scalar template, so tiles are bit-identical to single copies.
Dispatch compares the opcode with each code in turn (compiled to one jump table); nothing
depends on how opcodes are numbered.
"""

from __future__ import annotations

import ast
from collections.abc import Callable

from nwn_dsl import opcodes
from nwn_dsl.opcodes import Operation

__all__ = ["interpreter_source", "lowered_operations", "scalar_statement", "vector_expression"]

_VECTOR_ARITHMETIC = {ast.Add: "vadd", ast.Sub: "vsub", ast.Mult: "vmul", ast.Div: "vdiv"}
_VECTOR_COMPARE = {ast.Lt: "vlt", ast.LtE: "vle", ast.Gt: "vgt", ast.GtE: "vge", ast.Eq: "veq", ast.NotEq: "vne"}
_VECTOR_LOGIC = {ast.BitAnd: "vand", ast.BitOr: "vor"}
_VECTOR_CALL = {"min": "vmin", "max": "vmax", "abs": "vabs"}


class _NoVectorForm(Exception):
    """A part of a template that has no vector intrinsic."""


def lowered_operations() -> list[Operation]:
    """The operations lowered programs contain, in table order (``STORE_IAPP`` is a ``STORE_V``).

    Returns
    -------
    list of Operation
        The rows of :data:`nwn_dsl.opcodes.OPERATIONS` without ``lowered_as``.

    Examples
    --------
    >>> "STORE_IAPP" in [op.name for op in lowered_operations()]
    False
    """
    return [op for op in opcodes.OPERATIONS if op.lowered_as is None]


def scalar_statement(op: Operation, ref: Callable[[str], str], masked: bool = False) -> str:
    """The assignment of one element: ``ref("d") = template``, operands written as ``ref(name)``.

    Parameters
    ----------
    op:
        The operation.
    ref:
        The expression of a slot: ``"d"`` (destination or store target), ``"a"``, ``"b"``, ``"c"``.
    masked:
        A store under the mask in slot ``b`` (:data:`nwn_dsl.opcodes.MASKED_STORE`).

    Examples
    --------
    >>> add = opcodes.BY_CODE[opcodes.by_spelling("infix")["+"]]
    >>> scalar_statement(add, lambda s: f"m[{s}]")
    'm[d] = m[a] + m[b]'
    """
    template = opcodes.masked(op) if masked else op.template
    return f"{ref('d')} = " + template.format(**{s: ref(s) for s in "abcd"})


def vector_expression(template: str, operand: Callable[[str], str]) -> str | None:
    """A template on vectors of :mod:`simulate.simd`, or ``None`` where a part has no vector form.

    Numbers, ``step`` and ``dt`` are scalars, splat where they meet a vector; a comparison is a
    mask, ``mask * 1.0`` selects 1.0 or 0.0, ``pick`` selects, ``min(x, y)`` is ``vmin`` (``y``
    where ``y < x``, as the scalar ``min``).

    Parameters
    ----------
    template:
        A scalar template with placeholders ``{a}`` .. ``{d}``.
    operand:
        The vector expression of a placeholder (e.g. ``"va"``).

    Returns
    -------
    str or None
        An expression over ``operand(...)``, the intrinsics of :mod:`simulate.simd` and ``tok``
        (the width token).

    Examples
    --------
    >>> vector_expression("({a} < {b}) * 1.0", lambda s: "v" + s)
    'vselect(vlt(va, vb), vsplat(1.0, tok), vsplat(0.0, tok))'
    >>> vector_expression("sin({a})", lambda s: "v" + s) is None
    True
    """
    tree = ast.parse(template.format(a="a", b="b", c="c", d="d"), mode="eval").body
    try:
        code, kind = _vector(tree, operand)
    except _NoVectorForm:
        return None
    if kind == "mask":
        return None
    return code if kind == "vector" else _splat(code)


def _splat(code: str) -> str:
    return f"vsplat({code}, tok)"


def _as_vector(part: tuple[str, str]) -> str:
    code, kind = part
    if kind == "mask":
        raise _NoVectorForm("a truth value where a number is needed")
    return code if kind == "vector" else _splat(code)


def _vector(node: ast.expr, operand: Callable[[str], str]) -> tuple[str, str]:
    """``(code, kind)``: kind is ``"scalar"`` (one float), ``"vector"`` or ``"mask"``."""
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return repr(float(node.value)), "scalar"
    if isinstance(node, ast.Name):
        if node.id in ("a", "b", "c", "d"):
            return operand(node.id), "vector"
        return node.id, "scalar"
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        code, kind = _vector(node.operand, operand)
        if kind == "scalar":
            return f"(-{code})", "scalar"
        return f"vneg({_as_vector((code, kind))})", "vector"
    if isinstance(node, ast.BinOp):
        left, right = _vector(node.left, operand), _vector(node.right, operand)
        kinds = {left[1], right[1]}
        if type(node.op) in _VECTOR_LOGIC and kinds == {"mask"}:
            return f"{_VECTOR_LOGIC[type(node.op)]}({left[0]}, {right[0]})", "mask"
        if isinstance(node.op, ast.Mult) and left[1] == "mask" and right == ("1.0", "scalar"):
            return f"vselect({left[0]}, {_splat('1.0')}, {_splat('0.0')})", "vector"
        if type(node.op) not in _VECTOR_ARITHMETIC or "mask" in kinds:
            raise _NoVectorForm(ast.unparse(node))
        if kinds == {"scalar"}:
            return f"({ast.unparse(node)})", "scalar"
        return f"{_VECTOR_ARITHMETIC[type(node.op)]}({_as_vector(left)}, {_as_vector(right)})", "vector"
    if isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in _VECTOR_COMPARE:
        left, right = _vector(node.left, operand), _vector(node.comparators[0], operand)
        return f"{_VECTOR_COMPARE[type(node.ops[0])]}({_as_vector(left)}, {_as_vector(right)})", "mask"
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        args = [_vector(arg, operand) for arg in node.args]
        if all(kind == "scalar" for _, kind in args):
            return ast.unparse(node), "scalar"
        if node.func.id == "pick" and len(args) == 3 and args[0][1] == "mask":
            return f"vselect({args[0][0]}, {_as_vector(args[1])}, {_as_vector(args[2])})", "vector"
        if node.func.id in _VECTOR_CALL:
            return f"{_VECTOR_CALL[node.func.id]}({', '.join(_as_vector(arg) for arg in args)})", "vector"
    raise _NoVectorForm(ast.unparse(node))


# ----------------------------------------------------------------------------- the interpreter

_SLOT_COLUMN = {"d": "t", "a": "a0", "b": "b0", "c": "c0"}


def _lane_loop(slots: list[str], body: list[str]) -> list[str]:
    """A loop over the lanes that computes the slot addresses ``slots`` of each lane, then ``body``."""
    lines = ["for lane in range(n):"]
    lines += [f"    {s} = _slot(addr, {_SLOT_COLUMN[s]} + lane, off)" for s in slots]
    return lines + ["    " + line for line in body]


def _scalar_case(op: Operation, masked: bool, copies: str) -> list[str]:
    """One branch of an interpreter: lanes, then copies ``e`` one at a time (``copies`` of them)."""
    slots = _slots(op, masked)
    statement = scalar_statement(op, lambda s: f"mem[{s} + e]", masked)
    return _lane_loop(slots, [f"for e in range({copies}):", f"    {statement}"])


def _tile_case(op: Operation, masked: bool) -> list[str]:
    """One branch of the tile interpreter: each lane's ``W`` copies as one vector, where possible."""
    template = opcodes.masked(op) if masked else op.template
    code = vector_expression(template, lambda s: f"v{s}")
    if code is None:
        return _scalar_case(op, masked, "len(tok)")
    loads = [f"v{s} = vload(mem, {s}, tok)" for s in _reads(op, masked)]
    return _lane_loop(_slots(op, masked), loads + [f"vstore(mem, d, {code})"])


def _reads(op: Operation, masked: bool) -> list[str]:
    """The slots whose values a branch reads (a masked store also reads its mask and target)."""
    used = set(op.placeholders()) | ({"b", "d"} if masked else set())
    return [s for s in ("d", "a", "b", "c") if s in used]


def _slots(op: Operation, masked: bool) -> list[str]:
    """The slots whose addresses a branch computes: the destination and those it reads."""
    return ["d"] + [s for s in _reads(op, masked) if s != "d"]


def _dispatch(case: Callable[[Operation, bool], list[str]]) -> list[str]:
    """``if op == code: ...`` for every lowered operation; stores branch on whether they have a mask."""
    lines = []
    for k, op in enumerate(lowered_operations()):
        lines.append(f"{'if' if k == 0 else 'elif'} op == {op.code}:  # {op.name}")
        if op.is_store:
            lines.append("    if addr[b0] < 0:  # no mask: the store always happens")
            lines += ["        " + line for line in case(op, False)]
            lines.append("    else:  # where the mask in slot b is not 0")
            lines += ["        " + line for line in case(op, True)]
        else:
            lines += ["    " + line for line in case(op, False)]
    return lines


def interpreter_source() -> str:
    """Source of ``_instruction`` (scalar) and ``_instruction_tile`` (vectors), from the opcode table.

    Both run one instruction over its ``n`` lanes; ``addr[t + s * n + l]`` is slot ``s``
    (0 destination, 1-3 operands) of lane ``l``, offset by ``off`` copies. ``_instruction``
    computes ``w`` copies per lane, ``_instruction_tile`` the ``len(tok)`` copies of a tile.
    The names they use (``_slot``, ``pick``, ``sin``, the vector intrinsics) are bound by
    :mod:`simulate.kernels`.

    Returns
    -------
    str
        The Python source of the two functions.
    """
    head = ["    a0, b0, c0 = t + n, t + 2 * n, t + 3 * n"]
    scalar = _dispatch(lambda op, masked: _scalar_case(op, masked, "w"))
    tile = _dispatch(_tile_case)
    return "\n".join(["def _instruction(op, mem, addr, t, n, off, w, step, dt):", *head,
                      *["    " + line for line in scalar], "", "",
                      "def _instruction_tile(op, mem, addr, t, n, off, tok, step, dt):", *head,
                      *["    " + line for line in tile]]) + "\n"
