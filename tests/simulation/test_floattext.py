"""The compiled float text is Python's ``repr``, byte for byte, and reads back to the same double."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from ptsmc.errors import InputError
from ptsmc.simulation.floattext import float_rows


def _bits(u: int) -> float:
    return struct.unpack("<d", struct.pack("<Q", u))[0]


def _check(values):
    vals = [float(v) for v in values]
    got = float_rows(np.array(vals).reshape(-1, 1))
    assert got == [repr(v) for v in vals]
    for v, text in zip(vals, got, strict=True):  # and the text reads back to the same double
        back = float(text)
        assert (math.isnan(v) and math.isnan(back)) or struct.pack("<d", back) == struct.pack("<d", v)


ADVERSARIAL = [
    0.0, -0.0, 5e-324, -5e-324, 1e-323, 2.2250738585072014e-308, 2.225073858507201e-308,
    2.2250738585072009e-308, 1e-300, 1e300, 1.7976931348623157e308, -1.7976931348623157e308,
    math.inf, -math.inf, math.nan, -math.nan, 1.0, -1.0, 0.1, 0.2, 0.3, 1 / 3, 2 / 3,
    1e16, 1e15, 9999999999999998.0, 1e17, 123456789012345680.0, 1e-5, 1e-4, 0.00012, 1e22, 1e23,
    2.0**53, 2.0**53 + 2, 9007199254740993.0, 0.5, 2.5, 1e-7, 1.0000000000000002,
    0.9999999999999999, 5e-310, 4.9406564584124654e-324, 1.5e-323, 123.0, 1234567890123456.0,
    12345678901234567.0, 0.001, 0.000123456789, 1e-4 * (1 - 2**-52), 2.0**-1022, 2.0**1023,
    # halfway cases of the shortest digits: 17 significant digits ending in 5
    0.30000000000000004, 1.2345678901234565, 9.5367431640625e-07, 5.000000000000001e-324 * 3,
]


def test_adversarial_floats():
    _check(ADVERSARIAL)


def test_every_power_of_two_and_its_neighbours():
    xs = []
    for e in range(-1074, 1024):
        x = 2.0**e
        xs += [x, math.nextafter(x, 0.0), math.nextafter(x, math.inf), -x]
    _check(xs)


def test_every_decimal_exponent_and_the_notation_switch():
    xs = [m * 10.0**e for e in range(-300, 300) for m in (1.0, 1.5, 9.999999999999999, 4.35)]
    xs += [float(f"{m}e{e}") for e in range(-324, -299) for m in (1, 2.5, 4.9)]
    xs += [float(f"1e{e}") for e in range(300, 309)]
    _check(xs)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.integers(0, 2**64 - 1), min_size=1, max_size=50))
@example([0x8000000000000000])  # -0.0
@example([1])                   # the smallest subnormal
@example([0x000FFFFFFFFFFFFF])  # the largest subnormal
@example([0x7FF0000000000001])  # a NaN
def test_any_bit_pattern(us):
    _check([_bits(u) for u in us])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True), min_size=1,
                max_size=50))
def test_any_float(xs):
    _check(xs)


@settings(max_examples=300, deadline=None)
@given(st.integers(10**16, 10**17 - 1), st.integers(-320, 290))
def test_near_ties(digits, exp):
    """Decimals of 17 digits ending in 5 lie near the midpoint of two shortest candidates."""
    x = float(f"{digits // 10 * 10 + 5}e{exp}")
    _check([x, math.nextafter(x, -math.inf), math.nextafter(x, math.inf)])


def test_rows_are_comma_joined_reprs():
    rng = np.random.default_rng(7)
    x = rng.standard_normal((50, 6)) * np.exp(rng.uniform(-40, 40, (50, 6)))
    assert float_rows(x) == [",".join(map(repr, r)) for r in x.tolist()]
    assert float_rows(np.zeros((0, 3))) == []
    assert float_rows(np.zeros((2, 0))) == ["", ""]


def test_not_two_dimensional_is_refused():
    with pytest.raises(InputError, match=r"X must be 2-D, got shape \(3,\)"):
        float_rows(np.zeros(3))
