r"""Shortest round-trip text of float64 values, compiled: the bytes of Python's ``repr``, fast.

Python's ``repr(float)`` prints the shortest decimal string that reads back to the same double
(correctly rounded, ties to the nearest candidate), in fixed notation for a decimal exponent
``-4 <= e < 16`` and in exponent notation (``1e-05``, ``1.5e+16``) outside it. It works with big
integers (``dtoa.c``) and holds the GIL. :func:`format_rows`
produces the same bytes with the Ryu algorithm (Ulf Adams, "Ryu: fast float-to-string
conversion", PLDI 2018: the shortest digits from 128-bit fixed-point products with tables of
powers of 5, no bignum), compiled with ``nogil`` so a writer thread formats one chunk while the
kernel simulates the next. The tables are computed here, exactly, with Python integers.

128-bit products are emulated with 64-bit halves; every integer is a ``uint64`` (numba turns a
mix of signed and unsigned integers into a float, hence the explicit ``_U`` conversions).
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

from ptsmc.errors import InputError

__all__ = ["format_rows", "POW5_INV_SPLIT", "POW5_SPLIT"]

_POW5_INV_BITCOUNT = 125
_POW5_BITCOUNT = 125
_POW5_INV_TABLE_SIZE = 342
_POW5_TABLE_SIZE = 326


def _tables() -> tuple[np.ndarray, np.ndarray]:
    """Ryu's tables: 5^i and 2^k / 5^i as 125-bit fixed-point numbers, split into (low, high)."""
    mask = (1 << 64) - 1
    inv = np.empty((_POW5_INV_TABLE_SIZE, 2), np.uint64)
    for i in range(_POW5_INV_TABLE_SIZE):
        p = 5**i
        v = (1 << (p.bit_length() - 1 + _POW5_INV_BITCOUNT)) // p + 1
        inv[i] = (v & mask, v >> 64)
    pos = np.empty((_POW5_TABLE_SIZE, 2), np.uint64)
    for i in range(_POW5_TABLE_SIZE):
        p = 5**i
        shift = p.bit_length() - _POW5_BITCOUNT
        v = p >> shift if shift >= 0 else p << -shift
        pos[i] = (v & mask, v >> 64)
    return inv, pos


#: Ryu's tables: row i is floor(2^(bitlength(5^i) - 1 + 125) / 5^i) + 1, and 5^i to 125 bits,
#: each as (low 64 bits, high 64 bits)
POW5_INV_SPLIT, POW5_SPLIT = _tables()

_U = uint64
_M32 = np.uint64(0xFFFFFFFF)


@njit(cache=True, nogil=True, inline="always")
def _umul128(a, b):
    """(high, low) 64-bit halves of the 128-bit product a b."""
    a_lo = a & _M32
    a_hi = a >> _U(32)
    b_lo = b & _M32
    b_hi = b >> _U(32)
    p0 = a_lo * b_lo
    p1 = a_lo * b_hi
    p2 = a_hi * b_lo
    p3 = a_hi * b_hi
    mid = (p0 >> _U(32)) + (p1 & _M32) + (p2 & _M32)
    lo = (p0 & _M32) | (mid << _U(32))
    hi = p3 + (p1 >> _U(32)) + (p2 >> _U(32)) + (mid >> _U(32))
    return hi, lo


@njit(cache=True, nogil=True, inline="always")
def _mul_shift(m, lo, hi, j):
    """((m * (hi 2^64 + lo)) >> j) for 64 <= j < 128 (Ryu's mulShift64)."""
    h0, _ = _umul128(m, lo)
    h2, l2 = _umul128(m, hi)
    s_lo = l2 + h0
    s_hi = h2 + (_U(1) if s_lo < h0 else _U(0))
    s = j - _U(64)
    if s == _U(0):
        return s_lo
    return (s_hi << (_U(64) - s)) | (s_lo >> s)


@njit(cache=True, nogil=True, inline="always")
def _pow5bits(e):
    return ((e * _U(1217359)) >> _U(19)) + _U(1)


@njit(cache=True, nogil=True, inline="always")
def _pow5_factor(v):
    n = _U(0)
    while v % _U(5) == _U(0):
        v //= _U(5)
        n += _U(1)
    return n


@njit(cache=True, nogil=True)
def _shortest(bits):
    """(digits, decimal exponent) of a finite nonzero double's shortest round-trip decimal."""
    mant = bits & _U((1 << 52) - 1)
    expo = (bits >> _U(52)) & _U(0x7FF)
    # the value is m2 2^e2 with e2 = expo - 1075 (1 - 1075 for subnormals); kept as e2 + 1077 >= 0
    if expo == _U(0):
        m2 = mant
        e2 = np.int64(1) - np.int64(1077)
    else:
        m2 = mant | _U(1 << 52)
        e2 = np.int64(expo) - np.int64(1077)
    even = (m2 & _U(1)) == _U(0)
    mv = _U(4) * m2
    mm_shift = _U(1) if (mant != _U(0) or expo <= _U(1)) else _U(0)
    vm_tz = False
    vr_tz = False
    if e2 >= 0:
        e2u = _U(e2)
        q = (e2u * _U(78913)) >> _U(18)
        if e2u > _U(3):
            q -= _U(1)
        e10 = np.int64(q)
        k = _U(_POW5_INV_BITCOUNT) + _pow5bits(q) - _U(1)
        i = q + k - e2u
        lo = POW5_INV_SPLIT[q, 0]
        hi = POW5_INV_SPLIT[q, 1]
        vr = _mul_shift(mv, lo, hi, i)
        vp = _mul_shift(mv + _U(2), lo, hi, i)
        vm = _mul_shift(mv - _U(1) - mm_shift, lo, hi, i)
        if q <= _U(21):
            if mv % _U(5) == _U(0):
                vr_tz = _pow5_factor(mv) >= q
            elif even:
                vm_tz = _pow5_factor(mv - _U(1) - mm_shift) >= q
            elif _pow5_factor(mv + _U(2)) >= q:
                vp -= _U(1)
    else:
        ne2 = _U(-e2)
        q = (ne2 * _U(732923)) >> _U(20)
        if ne2 > _U(1):
            q -= _U(1)
        e10 = np.int64(q) + e2
        i = ne2 - q
        j = q + _U(_POW5_BITCOUNT) - _pow5bits(i)
        lo = POW5_SPLIT[i, 0]
        hi = POW5_SPLIT[i, 1]
        vr = _mul_shift(mv, lo, hi, j)
        vp = _mul_shift(mv + _U(2), lo, hi, j)
        vm = _mul_shift(mv - _U(1) - mm_shift, lo, hi, j)
        if q <= _U(1):
            vr_tz = True
            if even:
                vm_tz = mm_shift == _U(1)
            else:
                vp -= _U(1)
        elif q < _U(63):
            vr_tz = (mv & ((_U(1) << q) - _U(1))) == _U(0)
    removed = np.int64(0)
    last = _U(0)
    if vm_tz or vr_tz:
        while vp // _U(10) > vm // _U(10):
            vm_tz = vm_tz and vm % _U(10) == _U(0)
            vr_tz = vr_tz and last == _U(0)
            last = vr % _U(10)
            vr //= _U(10)
            vp //= _U(10)
            vm //= _U(10)
            removed += 1
        if vm_tz:
            while vm % _U(10) == _U(0):
                vr_tz = vr_tz and last == _U(0)
                last = vr % _U(10)
                vr //= _U(10)
                vp //= _U(10)
                vm //= _U(10)
                removed += 1
        if vr_tz and last == _U(5) and vr % _U(2) == _U(0):
            last = _U(4)  # exactly halfway: round to even
        up = (vr == vm and (not even or not vm_tz)) or last >= _U(5)
        out = vr + (_U(1) if up else _U(0))
    else:
        up = False
        if vp // _U(100) > vm // _U(100):
            r100 = vr % _U(100)
            up = r100 >= _U(50)
            vr //= _U(100)
            vp //= _U(100)
            vm //= _U(100)
            removed += 2
        while vp // _U(10) > vm // _U(10):
            up = vr % _U(10) >= _U(5)
            vr //= _U(10)
            vp //= _U(10)
            vm //= _U(10)
            removed += 1
        out = vr + (_U(1) if (vr == vm or up) else _U(0))
    return out, e10 + removed


@njit(cache=True, nogil=True)
def _write_float(buf, pos, bits, digits):
    """Write ``repr(x)`` at ``buf[pos:]``, x the double of IEEE bits ``bits``; return the end."""
    neg = (bits >> _U(63)) != _U(0)
    expo = (bits >> _U(52)) & _U(0x7FF)
    mant = bits & _U((1 << 52) - 1)
    if expo == _U(0x7FF):
        if mant != _U(0):
            buf[pos] = 110  # nan (repr drops the sign of a NaN)
            buf[pos + 1] = 97
            buf[pos + 2] = 110
            return pos + 3
        if neg:
            buf[pos] = 45
            pos += 1
        buf[pos] = 105  # inf
        buf[pos + 1] = 110
        buf[pos + 2] = 102
        return pos + 3
    if neg:
        buf[pos] = 45  # '-'
        pos += 1
    if expo == _U(0) and mant == _U(0):
        buf[pos] = 48  # 0.0
        buf[pos + 1] = 46
        buf[pos + 2] = 48
        return pos + 3
    out, e10 = _shortest(bits)
    n = 0
    while out > _U(0):
        digits[n] = np.uint8(48 + np.int64(out % _U(10)))
        out //= _U(10)
        n += 1
    # digits[n-1] .. digits[0] most significant first; the value is 0.d1d2..dn x 10^decpt
    decpt = e10 + n
    if decpt <= -4 or decpt > 16:
        buf[pos] = digits[n - 1]
        pos += 1
        if n > 1:
            buf[pos] = 46
            pos += 1
            for k in range(n - 2, -1, -1):
                buf[pos] = digits[k]
                pos += 1
        buf[pos] = 101  # e
        pos += 1
        e = decpt - 1
        if e < 0:
            buf[pos] = 45
            e = -e
        else:
            buf[pos] = 43
        pos += 1
        if e >= 100:
            buf[pos] = 48 + e // 100
            pos += 1
        buf[pos] = 48 + (e // 10) % 10
        buf[pos + 1] = 48 + e % 10
        return pos + 2
    if decpt <= 0:
        buf[pos] = 48
        buf[pos + 1] = 46
        pos += 2
        for _ in range(-decpt):
            buf[pos] = 48
            pos += 1
        for k in range(n - 1, -1, -1):
            buf[pos] = digits[k]
            pos += 1
        return pos
    if decpt >= n:
        for k in range(n - 1, -1, -1):
            buf[pos] = digits[k]
            pos += 1
        for _ in range(decpt - n):
            buf[pos] = 48
            pos += 1
        buf[pos] = 46
        buf[pos + 1] = 48
        return pos + 2
    for k in range(n - 1, -1, -1):
        buf[pos] = digits[k]
        pos += 1
        if n - k == decpt:
            buf[pos] = 46
            pos += 1
    return pos


@njit(cache=True, nogil=True)
def _format_rows(B, buf):
    digits = np.empty(20, np.uint8)
    pos = 0
    for r in range(B.shape[0]):
        for c in range(B.shape[1]):
            if c:
                buf[pos] = 44  # ','
                pos += 1
            pos = _write_float(buf, pos, B[r, c], digits)
        buf[pos] = 10  # '\n'
        pos += 1
    return pos


#: the longest ``repr`` of a float64 (``-2.2250738585072014e-308``), plus its separator
MAX_CHARS = 25


def format_rows(X: np.ndarray) -> list[str]:
    """Return one string per row of ``X``: its values' ``repr`` joined by commas.

    Parameters
    ----------
    X : ndarray of float64, shape (n, k)

    Returns
    -------
    list of str
        ``",".join(map(repr, row))`` of each row, byte for byte.

    Raises
    ------
    InputError
        ``X`` is not 2-D.
    """
    X = np.ascontiguousarray(X, dtype=np.float64)
    if X.ndim != 2:
        raise InputError(f"X must be 2-D, got shape {X.shape}")
    if not _format_rows.overloads:  # compile or load it once, never two processes at once
        from ptsmc.simulation._engine.cache import cache_lock

        with cache_lock():
            _format_rows(np.zeros((1, 1), np.uint64), np.empty(MAX_CHARS + 1, np.uint8))
    if X.shape[0] == 0:
        return []
    if X.shape[1] == 0:
        return [""] * X.shape[0]
    buf = np.empty(X.shape[0] * (X.shape[1] * MAX_CHARS + 1), np.uint8)
    n = _format_rows(X.view(np.uint64), buf)
    return buf[:n].tobytes().decode("ascii").split("\n")[:-1]
