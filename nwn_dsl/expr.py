"""The small, safe expression grammar of circuits.

Expressions are parsed once into a tiny AST (numbers, names, operators, a fixed set of
functions). Nothing is ever passed to ``eval``. The AST is folded to constants where it
depends only on parameters, compiled to engine bytecode elsewhere, and can be evaluated
with numpy for analysis and for the naive reference engine.

Operators associate to the left and are evaluated in the order written, so the floating
point result of ``a * b * c`` is ``(a * b) * c`` everywhere.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from . import opcodes
from .errors import shorten

__all__ = ["COMPARISONS", "FUNCTIONS", "MAX_ARGUMENTS", "MAX_DEPTH", "Binary", "Call", "ExpressionError", "Name",
           "Node", "Num", "Unary", "constant_value", "evaluate", "fold", "names", "names_in_context", "non_finite",
           "parse", "scalar_binary", "scalar_call", "substitute", "to_text"]


class ExpressionError(ValueError):
    """A syntax or name error inside one expression.

    Parameters
    ----------
    message : str
    offset : int, optional
        Character position of the problem in the expression.

    Examples
    --------
    >>> try:
    ...     parse("a +")
    ... except ExpressionError as exc:
    ...     print(exc, "at", exc.offset)
    the expression ends too early at 3
    """

    def __init__(self, message: str, offset: int = 0):
        super().__init__(message)
        self.offset = offset


# ----------------------------------------------------------------------------- AST


@dataclass(frozen=True)
class Num:
    """A number constant.

    Attributes
    ----------
    pos : int
        Character position of the node in the expression text (for messages).
    value : float
    """
    value: float
    pos: int = 0


@dataclass(frozen=True)
class Name:
    """A name: a unit, parameter, alias or state flag.

    Attributes
    ----------
    pos : int
        Character position of the node in the expression text (for messages).
    id : str
    """
    id: str
    pos: int = 0


@dataclass(frozen=True)
class Unary:
    """A unary operation (``neg``, ``not``).

    Attributes
    ----------
    pos : int
        Character position of the node in the expression text (for messages).
    op : str
    operand : Node
    """
    op: str  # "neg" | "not"
    operand: Node
    pos: int = 0


@dataclass(frozen=True)
class Binary:
    """A binary operation (arithmetic, comparison, ``and``, ``or``).

    Attributes
    ----------
    pos : int
        Character position of the node in the expression text (for messages).
    op : str
    left, right : Node
    """
    op: str  # "+", "-", "*", "/", "<", "<=", ">", ">=", "==", "!=", "and", "or"
    left: Node
    right: Node
    pos: int = 0


@dataclass(frozen=True)
class Call:
    """A call of a built-in function (``where``, ``clip``, ``min``, ``max``, ``abs``, ``iapp``, ...).

    Attributes
    ----------
    pos : int
        Character position of the node in the expression text (for messages).
    func : str
    args : tuple of Node
    """
    func: str
    args: tuple[Node, ...]
    pos: int = 0


Node = Num | Name | Unary | Binary | Call

#: Arguments a variadic function (``min``, ``max``) accepts at most.
MAX_ARGUMENTS = 64
#: function name -> (minimum, maximum) number of arguments: the operations of the opcode table
#: spelled as calls, and ``iapp(unit)``, a reference to a unit's applied current
FUNCTIONS: dict[str, tuple[int, int]] = {
    **{o.spelling: (o.arity, MAX_ARGUMENTS if o.variadic else o.arity) for o in opcodes.OPERATIONS if o.form == "call"},
    "iapp": (1, 1),
}
_BINARY, _CALL, _UNARY = opcodes.by_spelling("infix"), opcodes.by_spelling("call"), opcodes.by_spelling("prefix")

COMPARISONS = ("<=", ">=", "==", "!=", "<", ">")

# ----------------------------------------------------------------------------- tokens

_TOKEN = re.compile(
    r"""
    (?P<ws>\s+)
  | (?P<num>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z0-9_]+)*)
  | (?P<op><=|>=|==|!=|[-+*/(),<>])
  """,
    re.VERBOSE,
)

_KEYWORDS = {"and", "or", "not"}


@dataclass(frozen=True)
class _Tok:
    kind: str  # num, name, op, kw, end
    text: str
    pos: int


def _tokenize(text: str) -> list[_Tok]:
    tokens: list[_Tok] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            ch = text[pos]
            hint = " ('**' is not supported; write x * x)" if text.startswith("**", pos) else ""
            raise ExpressionError(f"unexpected character {ch!r}{hint}", pos)
        kind = m.lastgroup
        if kind != "ws":
            value = m.group()
            if kind == "name" and value in _KEYWORDS:
                kind = "kw"
            if kind == "op" and value == "*" and text.startswith("**", pos):
                raise ExpressionError("'**' is not supported; write x * x", pos)
            tokens.append(_Tok(kind, value, pos))
        pos = m.end()
    tokens.append(_Tok("end", "", len(text)))
    return tokens


# ----------------------------------------------------------------------------- parser


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens = _tokenize(text)
        self.i = 0

    def peek(self) -> _Tok:
        return self.tokens[self.i]

    def take(self) -> _Tok:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def expect(self, text: str) -> _Tok:
        tok = self.take()
        if tok.text != text:
            found = f"'{tok.text}'" if tok.kind != "end" else "the end of the expression"
            raise ExpressionError(f"expected '{text}' but found {found}", tok.pos)
        return tok

    def parse(self) -> Node:
        if self.peek().kind == "end":
            raise ExpressionError("empty expression", 0)
        node = self.parse_or()
        tok = self.peek()
        if tok.kind != "end":
            raise ExpressionError(f"unexpected '{tok.text}'", tok.pos)
        return node

    def parse_or(self) -> Node:
        node = self.parse_and()
        while self.peek().text == "or" and self.peek().kind == "kw":
            tok = self.take()
            node = Binary("or", node, self.parse_and(), tok.pos)
        return node

    def parse_and(self) -> Node:
        node = self.parse_not()
        while self.peek().text == "and" and self.peek().kind == "kw":
            tok = self.take()
            node = Binary("and", node, self.parse_not(), tok.pos)
        return node

    def parse_not(self) -> Node:
        tok = self.peek()
        if tok.kind == "kw" and tok.text == "not":
            self.take()
            return Unary("not", self.parse_not(), tok.pos)
        return self.parse_comparison()

    def parse_comparison(self) -> Node:
        node = self.parse_sum()
        tok = self.peek()
        if tok.kind == "op" and tok.text in COMPARISONS:
            self.take()
            node = Binary(tok.text, node, self.parse_sum(), tok.pos)
            nxt = self.peek()
            if nxt.kind == "op" and nxt.text in COMPARISONS:
                raise ExpressionError("chained comparisons are not supported; combine them with 'and'", nxt.pos)
        return node

    def parse_sum(self) -> Node:
        node = self.parse_product()
        while self.peek().kind == "op" and self.peek().text in "+-" and self.peek().text:
            tok = self.take()
            node = Binary(tok.text, node, self.parse_product(), tok.pos)
        return node

    def parse_product(self) -> Node:
        node = self.parse_unary()
        while self.peek().kind == "op" and self.peek().text in ("*", "/"):
            tok = self.take()
            node = Binary(tok.text, node, self.parse_unary(), tok.pos)
        return node

    def parse_unary(self) -> Node:
        tok = self.peek()
        if tok.kind == "op" and tok.text in "+-" and tok.text:
            self.take()
            operand = self.parse_unary()
            if tok.text == "+":
                return operand
            if isinstance(operand, Num):
                return Num(-operand.value, tok.pos)
            return Unary("neg", operand, tok.pos)
        return self.parse_atom()

    def parse_atom(self) -> Node:
        tok = self.take()
        if tok.kind == "num":
            value = float(tok.text)
            if math.isinf(value):
                raise ExpressionError(f"the number {shorten(tok.text)} is beyond the double range "
                                      f"(finite numbers up to {sys.float_info.max:.4g})", tok.pos)
            return Num(value, tok.pos)
        if tok.kind == "name":
            if self.peek().text == "(":
                return self.parse_call(tok)
            return Name(tok.text, tok.pos)
        if tok.text == "(":
            node = self.parse_or()
            self.expect(")")
            return node
        if tok.kind == "end":
            raise ExpressionError("the expression ends too early", tok.pos)
        raise ExpressionError(f"unexpected '{tok.text}'", tok.pos)

    def parse_call(self, name_tok: _Tok) -> Node:
        func = name_tok.text
        if func not in FUNCTIONS:
            known = ", ".join(sorted(FUNCTIONS))
            raise ExpressionError(f"unknown function '{func}' (known: {known})", name_tok.pos)
        self.expect("(")
        args: list[Node] = []
        if self.peek().text != ")":
            args.append(self.parse_or())
            while self.peek().text == ",":
                self.take()
                args.append(self.parse_or())
        self.expect(")")
        lo, hi = FUNCTIONS[func]
        if not lo <= len(args) <= hi:
            want = str(lo) if lo == hi else f"at least {lo}"
            raise ExpressionError(f"{func}() takes {want} argument(s), got {len(args)}", name_tok.pos)
        if func == "iapp" and not isinstance(args[0], Name):
            raise ExpressionError("iapp() takes a unit name", name_tok.pos)
        if func in ("min", "max") and len(args) > 2:
            node: Node = Call(func, (args[0], args[1]), name_tok.pos)
            for arg in args[2:]:
                node = Call(func, (node, arg), name_tok.pos)
            return node
        return Call(func, tuple(args), name_tok.pos)


_CACHE: dict[str, Node] = {}


def parse(text: str | float | int) -> Node:
    """Parse an expression of the circuit language (docs/language.md, "Expressions"); nothing is evaluated.

    Parameters
    ----------
    text : str or float or int
        The expression; a number is accepted as a constant.

    Returns
    -------
    Node

    Raises
    ------
    ExpressionError
        A syntax error, an unknown function, a number beyond the double range or a tree deeper than
        :data:`MAX_DEPTH`; ``offset`` says where.

    Examples
    --------
    >>> to_text(parse("where(swing, 2 * a, -b) + iapp(c)"))
    '(where(swing, (2.0 * a), (-b)) + iapp(c))'
    """
    if isinstance(text, bool):
        raise ExpressionError("booleans are not expressions; write 1 or 0", 0)
    if isinstance(text, (int, float)):
        try:
            value = float(text)
        except OverflowError:
            raise ExpressionError(f"the number {shorten(repr(text))} is beyond the double range "
                                  f"(finite numbers up to {sys.float_info.max:.4g})", 0) from None
        if not math.isfinite(value):
            raise ExpressionError(f"{text!r} is not allowed: give a finite number", 0)
        return Num(value)
    if not isinstance(text, str):
        raise ExpressionError(f"expected an expression, got {type(text).__name__}", 0)
    node = _CACHE.get(text)
    if node is None:
        try:
            node = _Parser(text).parse()
        except RecursionError:
            raise ExpressionError("the expression is nested too deeply", 0) from None
        depth = _depth(node)
        if depth > MAX_DEPTH:
            raise ExpressionError(f"the expression is nested too deeply ({depth} levels, at most {MAX_DEPTH})", 0)
        _CACHE[text] = node
    return node


MAX_DEPTH = 200  # every later pass over an expression recurses once per level


def _depth(node: Node) -> int:
    """Depth of the tree, without recursion."""
    deepest, stack = 0, [(node, 1)]
    while stack:
        n, d = stack.pop()
        deepest = max(deepest, d)
        if isinstance(n, Unary):
            stack.append((n.operand, d + 1))
        elif isinstance(n, Binary):
            stack += [(n.left, d + 1), (n.right, d + 1)]
        elif isinstance(n, Call):
            stack += [(a, d + 1) for a in n.args]
    return deepest


# ----------------------------------------------------------------------------- utilities


def names(node: Node) -> list[Name]:
    """All name references of an expression (including ``iapp`` arguments), in order.

    Parameters
    ----------
    node : Node

    Returns
    -------
    list of Name

    Examples
    --------
    >>> [n.id for n in names(parse("where(swing, 2 * a, -b) + iapp(c)"))]
    ['swing', 'a', 'b', 'c']
    """
    return [name for name, _ in names_in_context(node)]


def non_finite(node: Node) -> Num | None:
    """The first constant of the tree that is ``inf`` or ``nan`` (folding can make one), or None.

    Parameters
    ----------
    node : Node

    Returns
    -------
    Num or None

    Examples
    --------
    >>> non_finite(parse("a * 2")) is None
    True
    """
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, Num) and not math.isfinite(n.value):
            return n
        if isinstance(n, Unary):
            stack.append(n.operand)
        elif isinstance(n, Binary):
            stack += [n.right, n.left]
        elif isinstance(n, Call):
            stack += reversed(n.args)
    return None


def names_in_context(node: Node, in_iapp: bool = False):
    """Yield ``(name, inside_iapp)`` for every name reference, in order.

    Parameters
    ----------
    node : Node
    in_iapp : bool, optional
        Whether ``node`` is already inside an ``iapp(...)``.

    Yields
    ------
    (Name, bool)

    Examples
    --------
    >>> [(n.id, inside) for n, inside in names_in_context(parse("a + iapp(c)"))]
    [('a', False), ('c', True)]
    """
    if isinstance(node, Name):
        yield node, in_iapp
    elif isinstance(node, Unary):
        yield from names_in_context(node.operand, in_iapp)
    elif isinstance(node, Binary):
        yield from names_in_context(node.left, in_iapp)
        yield from names_in_context(node.right, in_iapp)
    elif isinstance(node, Call):
        for arg in node.args:
            yield from names_in_context(arg, in_iapp or node.func == "iapp")


def substitute(node: Node, replace: Callable[[Name, bool], Node | None]) -> Node:
    """Rebuild the tree, replacing names.

    Parameters
    ----------
    node : Node
    replace : callable
        ``replace(name, inside_iapp)`` returns the replacement node, or None to keep the name.

    Returns
    -------
    Node

    Examples
    --------
    >>> to_text(substitute(parse("a + b"), lambda name, _: Num(1.0) if name.id == "a" else None))
    '(1.0 + b)'
    """

    def walk(n: Node, in_iapp: bool = False) -> Node:
        if isinstance(n, Name):
            r = replace(n, in_iapp)
            return n if r is None else r
        if isinstance(n, Unary):
            return Unary(n.op, walk(n.operand), n.pos)
        if isinstance(n, Binary):
            return Binary(n.op, walk(n.left), walk(n.right), n.pos)
        if isinstance(n, Call):
            return Call(n.func, tuple(walk(a, n.func == "iapp") for a in n.args), n.pos)
        return n

    return walk(node)


def to_text(node: Node) -> str:
    """A fully parenthesised rendering (for diagrams, hashes and messages).

    Parameters
    ----------
    node : Node

    Returns
    -------
    str

    Examples
    --------
    >>> to_text(parse("1 + 2 * x"))
    '(1.0 + (2.0 * x))'
    """
    if isinstance(node, Num):
        return repr(node.value)
    if isinstance(node, Name):
        return node.id
    if isinstance(node, Unary):
        return f"(-{to_text(node.operand)})" if node.op == "neg" else f"(not {to_text(node.operand)})"
    if isinstance(node, Binary):
        return f"({to_text(node.left)} {node.op} {to_text(node.right)})"
    return f"{node.func}({', '.join(to_text(a) for a in node.args)})"


# ----------------------------------------------------------------------------- scalar semantics


def _truth(x: float) -> bool:
    return x != 0.0


def scalar_binary(operator: str, a: float, b: float) -> float:
    """The value of a binary operator on two floats (the opcode table's; folding uses it).

    Raises
    ------
    ZeroDivisionError
        ``a / 0``.
    ExpressionError
        An unknown operator.

    Examples
    --------
    >>> scalar_binary("and", 2.0, -0.0), scalar_binary("-", 1.0, 3.0)
    (0.0, -2.0)
    """
    if operator not in _BINARY:
        raise ExpressionError(f"unknown operator {operator}")
    return opcodes.python_function(_BINARY[operator])(a, b)


def scalar_call(func: str, args: list[float]) -> float:
    """The value of a function on floats (the opcode table's; folding uses it).

    Raises
    ------
    ExpressionError
        A function that cannot be folded (``iapp``) or is unknown.

    Examples
    --------
    >>> scalar_call("clip", [5.0, 0.0, 2.0]), scalar_call("min", [float("nan"), 1.0])
    (2.0, nan)
    """
    if func not in _CALL:
        raise ExpressionError(f"{func}() cannot be folded")
    return opcodes.python_function(_CALL[func])(*args)


def fold(node: Node, lookup: Callable[[Name], float | None]) -> Node:
    """Fold every sub-tree whose names all have constant values.

    ``iapp(...)`` is never folded.

    Parameters
    ----------
    node : Node
    lookup : callable
        ``lookup(name)`` returns the name's constant value, or None when it varies.

    Returns
    -------
    Node

    Raises
    ------
    ExpressionError
        Division of a constant by a constant zero.

    Examples
    --------
    >>> to_text(fold(parse("k * a + 2 * 3"), lambda name: 2.0 if name.id == "k" else None))
    '((2.0 * a) + 6.0)'
    """

    def walk(n: Node) -> Node:
        if isinstance(n, Num):
            return n
        if isinstance(n, Name):
            value = lookup(n)
            return n if value is None else Num(float(value), n.pos)
        if isinstance(n, Unary):
            x = walk(n.operand)
            if isinstance(x, Num):
                return Num(opcodes.python_function(_UNARY[n.op])(x.value), n.pos)
            return Unary(n.op, x, n.pos)
        if isinstance(n, Binary):
            a, b = walk(n.left), walk(n.right)
            if isinstance(a, Num) and isinstance(b, Num):
                try:
                    return Num(scalar_binary(n.op, a.value, b.value), n.pos)
                except ZeroDivisionError:
                    raise ExpressionError("division by zero", n.pos) from None
            if n.op == "/" and isinstance(b, Num) and b.value == 0.0:
                raise ExpressionError("division by zero", n.pos)
            # A constant operand can decide a logical operator on its own (no side effects).
            for side in (a, b):
                if isinstance(side, Num):
                    if n.op == "and" and not _truth(side.value):
                        return Num(0.0, n.pos)
                    if n.op == "or" and _truth(side.value):
                        return Num(1.0, n.pos)
            return Binary(n.op, a, b, n.pos)
        if isinstance(n, Call):
            if n.func == "iapp":
                return n
            args = [walk(a) for a in n.args]
            if n.func == "where" and isinstance(args[0], Num):
                return args[1] if _truth(args[0].value) else args[2]
            if all(isinstance(a, Num) for a in args):
                return Num(scalar_call(n.func, [a.value for a in args]), n.pos)
            return Call(n.func, tuple(args), n.pos)
        raise TypeError(n)

    return walk(node)


def constant_value(text: str | float | int, values: Mapping[str, float]) -> float:
    """Evaluate an expression that may only use the given named constants.

    Parameters
    ----------
    text : str or float or int
    values : mapping of str to float

    Returns
    -------
    float

    Raises
    ------
    ExpressionError
        A syntax error, or a name without a value.

    Examples
    --------
    >>> constant_value("2 * k + 1", {"k": 3})
    7.0
    """
    node = fold(parse(text), lambda n: values.get(n.id))
    if not isinstance(node, Num):
        missing = [n.id for n in names(node) if n.id not in values]
        raise ExpressionError(f"unknown name '{missing[0]}'" if missing else "not a constant expression", 0)
    return node.value


# ----------------------------------------------------------------------------- numpy evaluation


def evaluate(node: Node, value_of: Callable[[Name], np.ndarray | float],
             iapp_of: Callable[[Name], np.ndarray] | None = None):
    """Evaluate with numpy, element-wise, with the opcode table's meaning of every operation.

    Parameters
    ----------
    node:
        A parsed (and usually folded) expression.
    value_of:
        The value of a name: an array or a number.
    iapp_of:
        The applied current of the unit named in ``iapp(...)``; ``None`` where there is none.

    Returns
    -------
    numpy.ndarray or numpy.float64
        The value; a division by zero or an overflow gives ±inf or NaN, as in the engine, without
        a warning.

    Raises
    ------
    ExpressionError
        ``iapp()`` without ``iapp_of``.

    Examples
    --------
    >>> float(evaluate(parse("max(x, 1) / 0"), lambda n: 3.0))
    inf
    """

    def walk(n: Node):
        if isinstance(n, Num):
            return np.float64(n.value)
        if isinstance(n, Name):
            return np.asarray(value_of(n), dtype=np.float64)
        if isinstance(n, Unary):
            return opcodes.numpy_function(_UNARY[n.op])(walk(n.operand))
        if isinstance(n, Binary):
            return opcodes.numpy_function(_BINARY[n.op])(walk(n.left), walk(n.right))
        if isinstance(n, Call):
            if n.func == "iapp":
                if iapp_of is None:
                    raise ExpressionError("iapp() is not available here", n.pos)
                return np.asarray(iapp_of(n.args[0]), dtype=np.float64)
            return opcodes.numpy_function(_CALL[n.func])(*[walk(a) for a in n.args])
        raise TypeError(n)

    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # IEEE values, as the engine's
        return walk(node)
