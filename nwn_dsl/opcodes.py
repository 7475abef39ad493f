"""The operations of the engine bytecode: one table, from which every engine takes their meaning.

Each row of :data:`OPERATIONS` is one operation: its opcode, how the circuit language spells it,
its arity and one *scalar template*, a Python expression over the operands that defines its
value. The expression language folds constants with the templates (:func:`python_function`),
:func:`nwn_dsl.expr.evaluate` and the naive reference engine evaluate them with numpy
(:func:`numpy_function`), and the compiled engine generates its scalar, vector-tile and
straight-line kernels from them (:mod:`simulate.dispatch`). An operation is added in one row.

Templates. ``{a}``, ``{b}``, ``{c}`` are the operands, in order; a store's ``{d}`` is the old
value of its target. They may use ``+ - * /``, unary ``-``, one comparison (a truth value),
``&`` and ``|`` of truth values, a truth value ``* 1.0`` (1.0 or 0.0), number literals, the names
``step`` (the step count) and ``dt`` (the step length), and the functions ``float``,
``pick(c, x, y)`` (``x`` where ``c`` holds, else ``y``), ``min(x, y)`` (``y if y < x else x``, so
``min(nan, 1.0)`` is nan), ``max(x, y)`` (``y if y > x else x``), ``abs``, ``sin`` and ``cos``.
Every backend binds these names to functions with exactly this meaning, element by element,
so each performs the same IEEE operations in the same order. The templates are constants of
this package; no text read from a circuit ever reaches them.

Stores. A store writes its template's value to its target where its mask ``{b}`` is not 0
(:data:`MASKED_STORE`; without a mask, always). ``STORE_W``'s ``{c}`` is the scale of the
weight it writes; the lowering of :mod:`simulate.lowering` supplies it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

__all__ = [
    "ACC",
    "BY_CODE",
    "COPY",
    "Form",
    "LOWERED",
    "MASKED_STORE",
    "NE",
    "OPERATIONS",
    "Operation",
    "SCALE_W",
    "STORE_IAPP",
    "STORE_V",
    "STORE_W",
    "TINY",
    "by_spelling",
    "masked",
    "numpy_function",
    "python_function",
]

#: How the language writes an operation: a name read each step (``step``), a prefix operator
#: (``neg``, ``not``), an infix operator (``+``), a function call (``min``), the action of a
#: statement (``set``), or nothing (``internal``: only in lowered programs).
Form = Literal["name", "prefix", "infix", "call", "store", "internal"]

#: Operand placeholders of a template, in operand order (``d``: a store's target).
OPERANDS = ("a", "b", "c")


@dataclass(frozen=True)
class Operation:
    """One row of the opcode table.

    Attributes
    ----------
    name:
        Upper-case name (``disassemble`` prints it).
    form:
        How the language spells it (:data:`Form`).
    spelling:
        The operator, function, name or action kind (``"+"``, ``"min"``, ``"t"``, ``"acc"``).
    arity:
        Operands the template reads (``{a}``, ``{b}``, ``{c}``; a store's mask is extra).
    template:
        The scalar template (see the module docstring).
    variadic:
        The language accepts more arguments and folds them from the left (``min(x, y, z)`` is
        ``min(min(x, y), z)``).
    lowered_as:
        Name of the operation this one becomes in lowered programs (``STORE_IAPP``: a plain
        store, the slot address tells which item it writes), or ``None``.
    code:
        Opcode in the bytecode: the row's position in :data:`OPERATIONS`. Numbers are
        identities only; no engine infers anything from them (the :attr:`form` says what an
        operation is).
    """

    name: str
    form: Form
    spelling: str | None
    arity: int
    template: str
    variadic: bool = False
    lowered_as: str | None = None
    code: int = -1

    @property
    def is_store(self) -> bool:
        """Whether the operation writes a target (units, currents, weights, outputs) under a mask."""
        return self.form == "store"

    def placeholders(self) -> tuple[str, ...]:
        """The placeholders of the template, in first-use order (``d`` included for stores)."""
        return tuple(dict.fromkeys(re.findall(r"\{([abcd])\}", self.template)))


def _numbered(*rows: Operation) -> tuple[Operation, ...]:
    return tuple(replace(row, code=position) for position, row in enumerate(rows))


OPERATIONS: tuple[Operation, ...] = _numbered(
    Operation("LOAD_STEP", "name", "step", 0, "float(step)"),
    Operation("LOAD_TIME", "name", "t", 0, "step * dt"),
    Operation("ADD", "infix", "+", 2, "{a} + {b}"),
    Operation("SUB", "infix", "-", 2, "{a} - {b}"),
    Operation("MUL", "infix", "*", 2, "{a} * {b}"),
    Operation("DIV", "infix", "/", 2, "{a} / {b}"),
    Operation("MIN", "call", "min", 2, "min({a}, {b})", variadic=True),
    Operation("MAX", "call", "max", 2, "max({a}, {b})", variadic=True),
    Operation("LT", "infix", "<", 2, "({a} < {b}) * 1.0"),
    Operation("LE", "infix", "<=", 2, "({a} <= {b}) * 1.0"),
    Operation("GT", "infix", ">", 2, "({a} > {b}) * 1.0"),
    Operation("GE", "infix", ">=", 2, "({a} >= {b}) * 1.0"),
    Operation("EQ", "infix", "==", 2, "({a} == {b}) * 1.0"),
    Operation("NE", "infix", "!=", 2, "({a} != {b}) * 1.0"),
    Operation("AND", "infix", "and", 2, "(({a} != 0.0) & ({b} != 0.0)) * 1.0"),
    Operation("OR", "infix", "or", 2, "(({a} != 0.0) | ({b} != 0.0)) * 1.0"),
    Operation("NEG", "prefix", "neg", 1, "-{a}"),
    Operation("ABS", "call", "abs", 1, "abs({a})"),
    Operation("NOT", "prefix", "not", 1, "({a} == 0.0) * 1.0"),
    Operation("SIN", "call", "sin", 1, "sin({a})"),
    Operation("COS", "call", "cos", 1, "cos({a})"),
    Operation("COPY", "internal", None, 1, "{a}"),
    Operation("WHERE", "call", "where", 3, "pick({a} != 0.0, {b}, {c})"),
    Operation("CLIP", "call", "clip", 3, "min(max({a}, {b}), {c})"),
    Operation("STORE_V", "store", "set", 1, "{a}"),
    Operation("STORE_IAPP", "store", "iapp", 1, "{a}", lowered_as="STORE_V"),
    Operation("SCALE_W", "store", "scale", 1, "{d} * {a}"),
    Operation("STORE_W", "store", "weight", 2, "{a} * {c}"),
    Operation("ACC", "store", "acc", 1, "{d} + {a}"),
)

#: The operation of each opcode.
BY_CODE: Mapping[int, Operation] = {op.code: op for op in OPERATIONS}
_BY_NAME: Mapping[str, Operation] = {op.name: op for op in OPERATIONS}

#: The opcodes the compiler and the lowering name: masks compare with 0, stores, the copy.
NE, COPY = _BY_NAME["NE"].code, _BY_NAME["COPY"].code
STORE_V, STORE_IAPP, SCALE_W, STORE_W, ACC = (_BY_NAME[n].code for n in
                                              ("STORE_V", "STORE_IAPP", "SCALE_W", "STORE_W", "ACC"))
#: Opcode in lowered programs of each opcode.
LOWERED: Mapping[int, int] = {op.code: _BY_NAME[op.lowered_as or op.name].code for op in OPERATIONS}

#: The value a store writes under a mask: its template's ``{value}`` where ``{b}`` is not 0.
MASKED_STORE = "pick({b} != 0.0, {value}, {d})"

#: Smallest normal float64. Decaying states end up a few units of the last place above zero,
#: where ``x - x / cm`` rounds back to ``x`` forever; such subnormal numbers cost about a
#: hundred times a normal operation on x86, so the step flushes its state updates to a zero of
#: the same sign below this magnitude (docs/language.md, "One step, exactly", step 4).
TINY = float(np.finfo(np.float64).tiny)


def by_spelling(form: Form) -> dict[str, int]:
    """Opcode of each spelling of one form.

    Parameters
    ----------
    form:
        ``"infix"``, ``"call"``, ``"prefix"``, ``"name"`` or ``"store"``.

    Returns
    -------
    dict
        Spelling → opcode, in table order.

    Examples
    --------
    >>> list(by_spelling("prefix"))
    ['neg', 'not']
    """
    return {op.spelling: op.code for op in OPERATIONS if op.form == form}


def masked(op: Operation) -> str:
    """The template of a store under its mask ``{b}``.

    Parameters
    ----------
    op:
        A store (``op.is_store``).

    Returns
    -------
    str
        :data:`MASKED_STORE` around the store's template.

    Examples
    --------
    >>> masked(BY_CODE[ACC])
    'pick({b} != 0.0, {d} + {a}, {d})'
    """
    return MASKED_STORE.replace("{value}", op.template)


# ----------------------------------------------------------------------------- Python and numpy


def _ieee(f: Callable[[float], float]) -> Callable[[float], float]:
    """``math.sin`` or ``math.cos`` as IEEE defines them at infinity (NaN; ``math`` raises)."""
    return lambda x: math.nan if math.isinf(x) else f(x)


def _where_min(x, y):
    return np.where(y < x, y, x)


def _where_max(x, y):
    return np.where(y > x, y, x)


#: What a template's function names mean on Python floats (folding constants) and on numpy
#: arrays and scalars (evaluation). Python's ``min`` and ``max`` of two numbers are the
#: template's (they return the first argument unless the second compares smaller or greater).
_PYTHON = {"pick": lambda c, x, y: x if c else y, "min": min, "max": max, "abs": abs, "float": float,
           "sin": _ieee(math.sin), "cos": _ieee(math.cos)}
_NUMPY = {"pick": np.where, "min": _where_min, "max": _where_max, "abs": abs, "float": float,
          "sin": np.sin, "cos": np.cos}


def _function(op: Operation, namespace: dict) -> Callable:
    body = op.template.format(a="a", b="b", c="c", d="d")
    source = f"lambda a=None, b=None, c=None, *, d=None, step=None, dt=None: {body}"
    return eval(compile(source, f"<opcode {op.name}>", "eval"), dict(namespace))  # a table template, not input


_PYTHON_FUNCTIONS = {op.code: _function(op, _PYTHON) for op in OPERATIONS}
_NUMPY_FUNCTIONS = {op.code: _function(op, _NUMPY) for op in OPERATIONS}


def python_function(code: int) -> Callable[..., float]:
    """The operation ``code`` on Python floats: operands by position, ``d``, ``step``, ``dt`` by keyword.

    Division by zero raises :class:`ZeroDivisionError` (folding reports it); everything else
    is the engines' IEEE value.

    Parameters
    ----------
    code:
        An opcode of :data:`OPERATIONS`.

    Returns
    -------
    callable
        ``f(a, b, c, *, d, step, dt)``, taking the operands the template reads.

    Examples
    --------
    >>> python_function(by_spelling("call")["clip"])(5.0, 0.0, 2.0)
    2.0
    >>> python_function(by_spelling("name")["t"])(step=3, dt=0.5)
    1.5
    """
    return _PYTHON_FUNCTIONS[code]


def numpy_function(code: int) -> Callable[..., np.ndarray]:
    """The operation ``code`` element-wise on numpy arrays and scalars (see :func:`python_function`).

    Division by zero gives ±inf or NaN, with numpy's warning unless the caller silences it.

    Parameters
    ----------
    code:
        An opcode of :data:`OPERATIONS`.

    Returns
    -------
    callable
        ``f(a, b, c, *, d, step, dt)`` on arrays or numpy scalars (broadcasting as numpy does).

    Examples
    --------
    >>> numpy_function(by_spelling("infix")["<"])(np.array([1.0, 3.0]), 2.0)
    array([1., 0.])
    """
    return _NUMPY_FUNCTIONS[code]
