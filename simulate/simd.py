"""Fixed-width float64 vectors for the batch kernels (numba intrinsics on LLVM vector types).

The batch kernels work on tiles of ``W`` copies whose values of one item lie in ``W``
consecutive slots. Written as loops over copies, every such loop pays a run-time alias check
(all items live in one array, so the compiler cannot prove that a destination does not overlap
an operand) and a trip-count check; accumulators go through memory. These intrinsics load the
``W`` slots of an item as one vector value, compute on vector values, and store them back: no
alias analysis is needed (all loads of an operation happen before its store), accumulators
stay in registers, and the width is a compile-time constant.

The width is carried by a *token*, a tuple of ``W`` floats (``width_token(W)``), whose type
fixes ``W``: kernels specialise per width, and numba caches each specialisation.

Each operation is the IEEE operation the scalar code compiles to (numba's ``-x`` is
``-0.0 - x``, ``!=`` the unordered comparison, the others ordered), element by element, with
no fast-math flags: results are bit-identical to the scalar loops.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, models, register_model

__all__ = ["Mask", "Vec", "vabs", "vadd", "vand", "vany", "vdiv", "veq", "vfma", "vge", "vgt", "vle", "vload",
           "vlt", "vmax", "vmin", "vmul", "vne", "vneg", "vor", "vselect", "vsplat", "vstore", "vsub", "vugt",
           "width_token"]


def width_token(width: int) -> tuple[float, ...]:
    """The value whose type tells the kernels the tile width: a tuple of ``width`` zeros.

    Parameters
    ----------
    width : int

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> width_token(4)
    (0.0, 0.0, 0.0, 0.0)
    """
    return (0.0,) * width


class Vec(types.Type):
    """Numba type of ``W`` float64 values (an LLVM ``<W x double>``).

    Parameters
    ----------
    width : int
    """

    def __init__(self, width: int):
        self.width = width
        super().__init__(name=f"Vec{width}")


class Mask(types.Type):
    """Numba type of ``W`` booleans (an LLVM ``<W x i1>``): the result of a comparison.

    Parameters
    ----------
    width : int
    """

    def __init__(self, width: int):
        self.width = width
        super().__init__(name=f"Mask{width}")


@register_model(Vec)
class _VecModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, ir.VectorType(ir.DoubleType(), fe_type.width))


@register_model(Mask)
class _MaskModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, ir.VectorType(ir.IntType(1), fe_type.width))


def _width(token) -> int | None:
    if isinstance(token, types.UniTuple) and token.dtype == types.float64:
        return token.count
    return None


def _float_array(arr) -> bool:
    return isinstance(arr, types.Array) and arr.dtype == types.float64 and arr.ndim == 1


def _vector_pointer(context, builder, arr_type, arr, start, width):
    data = context.make_array(arr_type)(context, builder, value=arr).data
    return builder.bitcast(builder.gep(data, [start]), ir.VectorType(ir.DoubleType(), width).as_pointer())


@intrinsic
def vload(typingctx, arr, start, token):
    """The ``W`` values ``arr[start:start + W]`` (``arr``: contiguous float64, no bounds check).

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    arr : float64 array
    start : int
    token : tuple
        :func:`width_token` of ``W``.

    Returns
    -------
    Vec
    """
    width = _width(token)
    if width is None or not _float_array(arr) or not isinstance(start, types.Integer):
        return None

    def codegen(context, builder, sig, args):
        return builder.load(_vector_pointer(context, builder, sig.args[0], args[0], args[1], width), align=8)

    return Vec(width)(arr, start, token), codegen


@intrinsic
def vstore(typingctx, arr, start, value):
    """Write ``value`` to ``arr[start:start + W]``.

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    arr : float64 array
    start : int
    value : Vec

    Returns
    -------
    None
    """
    if not isinstance(value, Vec) or not _float_array(arr) or not isinstance(start, types.Integer):
        return None

    def codegen(context, builder, sig, args):
        builder.store(args[2], _vector_pointer(context, builder, sig.args[0], args[0], args[1], value.width), align=8)
        return context.get_dummy_value()

    return types.none(arr, start, value), codegen


@intrinsic
def vsplat(typingctx, x, token):
    """``W`` copies of the float ``x``.

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    x : float
    token : tuple

    Returns
    -------
    Vec
    """
    width = _width(token)
    if width is None or not isinstance(x, types.Float):
        return None

    def codegen(context, builder, sig, args):
        value = context.cast(builder, args[0], sig.args[0], types.float64)
        vec = ir.Constant(ir.VectorType(ir.DoubleType(), width), ir.Undefined)
        vec = builder.insert_element(vec, value, ir.Constant(cgutils.int32_t, 0))
        return builder.shuffle_vector(vec, vec, ir.Constant(ir.VectorType(cgutils.int32_t, width), [0] * width))

    return Vec(width)(x, token), codegen


def _elementwise(operand: type, result: type | None, build):
    """An intrinsic of two operands of the type ``operand`` (equal widths) whose LLVM instruction
    is ``build(builder, x, y)``; the result has the operands' type, or ``result`` of their width."""

    def typer(typingctx, a, b):
        if not (isinstance(a, operand) and isinstance(b, operand) and a.width == b.width):
            return None
        out = a if result is None else result(a.width)
        return out(a, b), lambda context, builder, sig, args: build(builder, *args)

    return intrinsic(typer)


def _binary(build):
    return _elementwise(Vec, None, build)


def _compare(build):
    return _elementwise(Vec, Mask, build)


vadd = _binary(lambda b, x, y: b.fadd(x, y))
vsub = _binary(lambda b, x, y: b.fsub(x, y))
vmul = _binary(lambda b, x, y: b.fmul(x, y))
vdiv = _binary(lambda b, x, y: b.fdiv(x, y))
vlt = _compare(lambda b, x, y: b.fcmp_ordered("<", x, y))
vle = _compare(lambda b, x, y: b.fcmp_ordered("<=", x, y))
vgt = _compare(lambda b, x, y: b.fcmp_ordered(">", x, y))
vge = _compare(lambda b, x, y: b.fcmp_ordered(">=", x, y))
veq = _compare(lambda b, x, y: b.fcmp_ordered("==", x, y))
vne = _compare(lambda b, x, y: b.fcmp_unordered("!=", x, y))
vugt = _compare(lambda b, x, y: b.fcmp_unordered(">", x, y))  # greater, or either is NaN
#: ``min(x, y)`` and ``max(x, y)`` as numba (and Python) compute them: ``y if y < x else x`` and
#: ``y if y > x else x``, so a NaN ``x`` is kept and a NaN ``y`` is not chosen.
vmin = _binary(lambda b, x, y: b.select(b.fcmp_ordered("<", y, x), y, x))
vmax = _binary(lambda b, x, y: b.select(b.fcmp_ordered(">", y, x), y, x))


@intrinsic
def vneg(typingctx, a):
    """``-a`` as numba negates a float: ``-0.0 - a``.

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    a : Vec

    Returns
    -------
    Vec
    """
    if not isinstance(a, Vec):
        return None

    def codegen(context, builder, sig, args):
        return builder.fsub(ir.Constant(args[0].type, [-0.0] * a.width), args[0])

    return a(a), codegen


@intrinsic
def vabs(typingctx, a):
    """``abs(a)`` (``llvm.fabs``, as numba's ``abs`` of a float).

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    a : Vec

    Returns
    -------
    Vec
    """
    if not isinstance(a, Vec):
        return None

    def codegen(context, builder, sig, args):
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(args[0].type, [args[0].type]),
                                            f"llvm.fabs.v{a.width}f64")
        return builder.call(fn, [args[0]])

    return a(a), codegen


def _mask_binary(build):
    return _elementwise(Mask, None, build)


vand = _mask_binary(lambda b, x, y: b.and_(x, y))
vor = _mask_binary(lambda b, x, y: b.or_(x, y))


@intrinsic
def vselect(typingctx, mask, a, b):
    """``a`` where ``mask``, else ``b``, element by element.

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    mask : Mask
    a, b : Vec

    Returns
    -------
    Vec
    """
    if not (isinstance(mask, Mask) and isinstance(a, Vec) and a == b and mask.width == a.width):
        return None

    def codegen(context, builder, sig, args):
        return builder.select(*args)

    return a(mask, a, b), codegen


@intrinsic
def vfma(typingctx, a, b, c):
    """``a * b + c`` rounded once (``llvm.fma``: an exact fused operation, not a contraction).

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    a, b, c : Vec

    Returns
    -------
    Vec
    """
    if not (isinstance(a, Vec) and a == b == c):
        return None

    def codegen(context, builder, sig, args):
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(args[0].type, [args[0].type] * 3),
                                            f"llvm.fma.v{a.width}f64")
        return builder.call(fn, list(args))

    return a(a, b, c), codegen


@intrinsic
def vany(typingctx, mask):
    """Whether any element of ``mask`` is set.

    Parameters
    ----------
    typingctx
        Numba's typing context (supplied by ``@intrinsic``).
    mask : Mask

    Returns
    -------
    bool
    """
    if not isinstance(mask, Mask):
        return None

    def codegen(context, builder, sig, args):
        bits = builder.bitcast(args[0], ir.IntType(mask.width))
        return builder.icmp_unsigned("!=", bits, ir.Constant(ir.IntType(mask.width), 0))

    return types.boolean(mask), codegen
