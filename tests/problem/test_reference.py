"""ptsmc.reference: eq. (67) and its derivatives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import mentions, reference_with

from ptsmc.errors import InputError, InputTypeError


def test_values_by_hand(reference):
    # t = 0: qd = (0.3 + 0, 0.3 + 0.1) ; qd' = (0.1 cos 0, -0.1 sin 0) ; qd'' = (-0.1 sin 0, -0.1 cos 0)
    qd, dqd, ddqd = reference(0.0)
    np.testing.assert_allclose(qd, [0.3, 0.4])
    np.testing.assert_allclose(dqd, [0.1, 0.0], atol=1e-17)
    np.testing.assert_allclose(ddqd, [0.0, -0.1], atol=1e-17)
    # t = pi/2: qd = (0.4, 0.3), qd' = (0, -0.1), qd'' = (-0.1, 0)
    qd, dqd, ddqd = reference(math.pi / 2)
    np.testing.assert_allclose(qd, [0.4, 0.3], atol=1e-16)
    np.testing.assert_allclose(dqd, [0.0, -0.1], atol=1e-16)
    np.testing.assert_allclose(ddqd, [-0.1, 0.0], atol=1e-16)


def test_other_parameters_by_hand():
    r = reference_with(o1=1.0, o2=-1.0, a1=0.5, a2=2.0, w=2.0)
    # t = pi/4, w t = pi/2: qd = (1 + 0.5, -1 + 0), qd' = (0, -2*2*1), qd'' = (-0.5*4, 0)
    qd, dqd, ddqd = r(math.pi / 4)
    np.testing.assert_allclose(np.r_[qd, dqd, ddqd], [1.5, -1.0, 0.0, -4.0, -2.0, 0.0], atol=1e-14)


def test_derivatives_match_finite_differences(reference):
    t = np.linspace(0.0, 7.0, 71)
    h = 1e-5
    qd_p, dqd_p, _ = reference(t + h)
    qd_m, dqd_m, _ = reference(t - h)
    _, dqd, ddqd = reference(t)
    np.testing.assert_allclose((qd_p - qd_m) / (2 * h), dqd, atol=1e-10)
    np.testing.assert_allclose((dqd_p - dqd_m) / (2 * h), ddqd, atol=1e-10)


def test_batched_equals_looped(reference):
    t = np.linspace(0.0, 5.0, 11)
    batched = reference(t)
    for k, tk in enumerate(t):
        for b, s in zip(batched, reference(tk), strict=True):
            np.testing.assert_array_equal(b[k], s)
    assert [a.shape for a in batched] == [(11, 2)] * 3


def test_bounds(reference):
    b = reference.bounds()
    np.testing.assert_allclose(b["qd"], [0.4, 0.4])
    np.testing.assert_allclose(b["dqd"], [0.1, 0.1])
    np.testing.assert_allclose(b["ddqd"], [0.1, 0.1])
    qd, dqd, ddqd = reference(np.linspace(0, 2 * math.pi, 1001))
    assert np.all(np.abs(qd) <= b["qd"] + 1e-15) and np.all(np.abs(dqd) <= b["dqd"] + 1e-15)
    assert np.all(np.abs(ddqd) <= b["ddqd"] + 1e-15)


@pytest.mark.parametrize("kw, exc, facts", [
    ({"a1": -0.1}, InputError, ("a1", ">= 0", "-0.1")),
    ({"w": -1.0}, InputError, ("w", ">= 0", "-1.0")),
    ({"o2": math.nan}, InputError, ("o2", "finite", "nan")),
    ({"o1": "x"}, InputTypeError, ("o1", "a number", "'x'")),
], ids=["a1-negative", "w-negative", "o2-nan", "o1-str"])
def test_rejects_bad_parameters(kw, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        reference_with(**kw)


def test_rejects_bad_times(reference):
    with pytest.raises(InputError, match=mentions("t", "1-D", "(2, 2)")):
        reference(np.zeros((2, 2)))
    with pytest.raises(InputError, match=mentions("t", "finite", "[0.0, nan]")):
        reference([0.0, math.nan])
    with pytest.raises(InputError, match=mentions("t", "finite", "inf")):
        reference(math.inf)


@pytest.mark.parametrize("t", ["a", "1.5", None, True, [0.0, "1"], [[0.0, 1.0], [2.0]]],
                         ids=["str", "numeric-str", "None", "bool", "str-item", "ragged"])
def test_rejects_times_that_are_not_numbers(reference, t):
    with pytest.raises(InputTypeError, match=mentions("t", "a number", repr(t))):
        reference(t)
