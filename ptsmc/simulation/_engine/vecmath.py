r"""A vectorisable sine and cosine for the batch simulator's row loops.

numba's LLVM has no vector math library (no SVML in the PyPI llvmlite), so a loop that calls
``math.sin`` stays scalar. :func:`sincos` is written with arithmetic, ``floor`` and selects only, so
LLVM vectorises the loop around it (AVX2 / AVX-512 lanes over the batch rows).

Method (fdlibm's, branch-free): Cody-Waite reduction ``r = x - k pi/2`` with ``k = floor(x 2/pi +
1/2)`` and pi/2 split in three parts (the first two of 33 bits, so ``k * part`` is exact for
``|k| < 2^20``, i.e. ``|x| < 1.6e6``), then fdlibm's minimax polynomials ``__kernel_sin`` and
``__kernel_cos`` on ``|r| <= pi/4`` (errors below 1 ulp there), and the quadrant ``k mod 4`` picks
and signs them. Measured against the C library (``tests/test_vecmath.py``, 2e6 random arguments per
range): at most 1 ulp on ``|x| <= 100``, 2 ulp on ``|x| <= 1e6``, the range the simulator meets (a
state beyond ``MAX_STATE = 1e6`` is a failed row); it differs from the C library's result (itself
within 1 ulp) for 13-20 % of arguments. About 9x faster than scalar ``math.sin`` + ``math.cos``.
Beyond ``2^20 pi/2`` the reduction loses accuracy gradually; NaN and inf give NaN, like ``math.sin``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ptsmc.problem.elementwise import select

__all__ = ["sincos", "select", "ACCURATE_RANGE"]

#: |x| below which :func:`sincos` is tested to within 2 ulp of the C library
ACCURATE_RANGE = 1.0e6

_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00    # first 33 bits of pi/2
_PIO2_2 = 6.07710050630396597660e-11    # next 33 bits
_PIO2_3 = 2.02226624879595063154e-21    # pi/2 - _PIO2_1 - _PIO2_2, rounded
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@njit(inline="always", error_model="numpy")
def sincos(x):
    """Return ``(sin x, cos x)`` of a float, branch-free (vectorisable); 2 ulp for |x| <= 1e6.

    Parameters
    ----------
    x : float
        Angle [rad].

    Returns
    -------
    sin_x, cos_x : float
    """
    k = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    z = r * r
    s = r + (z * r) * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + z * (z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (
        _C5 + z * _C6)))))))
    quad = k - 4.0 * np.floor(k * 0.25)          # k mod 4 in {0, 1, 2, 3}
    odd = (quad == 1.0) | (quad == 3.0)
    sn = select(odd, c, s)
    cs = select(odd, s, c)
    sn = select(quad >= 2.0, -sn, sn)
    cs = select((quad == 1.0) | (quad == 2.0), -cs, cs)
    return sn, cs
