"""The batch kernels' vector arithmetic: the exact quotient equals IEEE division bit for bit."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from simulate import kernels
from simulate.lowering import exact_inverse, tile_width
from simulate.simd import vload, vsplat, vstore, width_token

WIDTH = 8


@nb.njit(error_model="numpy", boundscheck=False)
def _quotients(a, c, y, out, tok):
    for i in range(0, a.size, len(tok)):
        vstore(out, i, kernels._quotient(vload(a, i, tok), vsplat(c, tok), vsplat(y, tok), vsplat(-y, tok), tok))


def _numerators(rng: np.random.Generator) -> np.ndarray:
    """Values of every magnitude, random bit patterns (subnormals, infinities, NaN) and edges."""
    parts = [rng.standard_normal(4000) * 10.0 ** e for e in (-310, -300, -280, -20, 0, 3, 20, 280, 300)]
    parts.append(rng.integers(0, 2 ** 63, 8000, dtype=np.int64).view(np.float64))
    parts.append(-rng.integers(0, 2 ** 63, 8000, dtype=np.int64).view(np.float64))
    parts.append(np.array([0.0, -0.0, 1.0, -3.0, -0.0, 0.0, 7.5, -0.0]))  # zeros among normal numbers
    parts.append(np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, -5e-324, 2.0 ** -900, -2.0 ** -900,
                           2.0 ** 900, np.nextafter(2.0 ** 900, np.inf), np.nextafter(2.0 ** -900, 0.0),
                           np.finfo(np.float64).max, np.finfo(np.float64).tiny]))
    a = np.concatenate(parts)
    return np.concatenate([a, np.zeros(-len(a) % WIDTH)])


#: Capacitances of neuroWalknet and other divisors with short significands (up to 41 bits).
DIVISORS = [4.5, 5.0, 10.0, 80.0, 3.5, 100.0, 3.0, 7.0, 0.75, 1000.125, 2.0 ** -60 * 9, 2.0 ** 40 + 1]


@pytest.mark.parametrize("divisor", DIVISORS)
def test_the_fused_quotient_is_the_ieee_quotient(divisor):
    y = exact_inverse(divisor)
    assert y == 1.0 / divisor
    a = _numerators(np.random.default_rng(7))
    out = np.empty_like(a)
    _quotients(a, divisor, y, out, width_token(WIDTH))
    with np.errstate(all="ignore"):
        expected = a / divisor
    assert np.array_equal(out.view(np.int64), expected.view(np.int64))


def test_divisors_outside_the_proof_are_divided():
    assert exact_inverse(0.1) == 0.0  # 53 significant bits
    assert exact_inverse(2.0 ** 61) == 0.0 and exact_inverse(np.inf) == 0.0 and exact_inverse(-4.5) == 0.0
    assert exact_inverse(2.0 ** 40 + 1) == 1.0 / (2.0 ** 40 + 1)  # 41 bits


def test_tile_widths_are_compile_time_vector_widths():
    assert tile_width(1) == 1
    for batch in range(2, 200):
        w = tile_width(batch)
        assert w in kernels.WIDTHS and (batch <= kernels.TILE or w >= 8)
    assert tile_width(16) == 16 and tile_width(64) == kernels.TILE
