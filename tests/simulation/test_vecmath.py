"""ptsmc.simulation._engine.vecmath: the kernel's vectorisable sine and cosine against the C library."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from ptsmc.simulation._engine.vecmath import ACCURATE_RANGE, select, sincos


@njit(error_model="numpy")
def _both(x, s, c):
    for i in range(x.size):
        s[i], c[i] = sincos(x[i])


@njit
def _libm(x, s, c):
    for i in range(x.size):
        s[i] = math.sin(x[i])
        c[i] = math.cos(x[i])


def _ulp_errors(x):
    s, c, ls, lc = (np.empty_like(x) for _ in range(4))
    _both(x, s, c)
    _libm(x, ls, lc)
    return (np.abs(s - ls) / np.spacing(np.abs(ls)), np.abs(c - lc) / np.spacing(np.abs(lc)),
            np.abs(s - ls).max(), np.abs(c - lc).max())


@pytest.mark.parametrize("span, ulps", [(4.0, 1.0), (100.0, 1.0), (1e4, 2.0),
                                        (ACCURATE_RANGE, 2.0)])
def test_within_a_few_ulp_of_the_c_library(span, ulps):
    x = np.random.default_rng(7).uniform(-span, span, 400_000)
    us, uc, _, _ = _ulp_errors(x)
    assert us.max() <= ulps and uc.max() <= ulps   # measured 1, 1, 2, 2 ulp over 2e6 samples


def test_near_multiples_of_half_pi_the_reduction_keeps_its_accuracy():
    # where sin or cos is tiny, relative error needs the three-part pi/2 of the reduction
    k = np.arange(-600_000, 600_000, 7.0) * (math.pi / 2)
    x = np.concatenate([k, np.nextafter(k, np.inf), np.nextafter(k, -np.inf)])
    us, uc, ds, dc = _ulp_errors(x)
    assert us.max() <= 1.0 and uc.max() <= 1.0
    assert ds < 1e-25 and dc < 1e-25                 # measured 2.6e-26, 1.3e-26


def test_special_values():
    x = np.array([0.0, math.pi / 6, -math.pi / 4, 1e-300, math.inf, -math.inf, math.nan])
    s, c = np.empty_like(x), np.empty_like(x)
    _both(x, s, c)
    np.testing.assert_allclose(s[:4], [0.0, 0.5, -math.sqrt(0.5), 1e-300], rtol=2e-16)
    np.testing.assert_allclose(c[:4], [1.0, math.sqrt(3) / 2, math.sqrt(0.5), 1.0], rtol=2e-16)
    assert np.all(np.isnan(s[4:])) and np.all(np.isnan(c[4:]))   # like math.sin: NaN, not 0


def test_select_is_a_branch_free_ternary():
    @njit
    def f(c, a, b):
        return select(c, a, b)

    assert f(True, 1.5, 2.5) == 1.5 and f(False, 1.5, 2.5) == 2.5
    assert f(True, 3, 4) == 3
