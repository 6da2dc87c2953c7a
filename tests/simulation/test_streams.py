"""ptsmc.simulation._engine.streams: many numpy random streams at once, bit for bit numpy's own."""

from __future__ import annotations

import numpy as np
import pytest

from ptsmc.simulation._engine import streams
from ptsmc.simulation._engine.streams import pcg64_states, uniform_streams

#: entropy words at the edges: 0, one word, the largest one-word value, two words
SEEDS = [0, 1, 11, 2**31, 2**32 - 1, 2**32, 12345678901234567890]
SPAWN_KEYS = [(), (0,), (1,), (1, 2), (2**32 - 1,), (2**40,)]
INDEX = np.array([0, 1, 2, 7, 1000, 2**31, 2**32 - 1, 2**32, 2**40])


def numpy_uniform(seed, i, low, high, shape, spawn_key=()):
    ss = np.random.SeedSequence([seed, int(i)], spawn_key=spawn_key)
    return np.random.Generator(np.random.PCG64(ss)).uniform(low, high, shape)


#: pcg64_states restates the seeding for one-word spawn keys only (longer ones take numpy's objects,
#: covered by test_uniform_streams_equal_numpys_generator below)
ONE_WORD_KEYS = [k for k in SPAWN_KEYS if max(k, default=0) <= 2**32 - 1]


@pytest.mark.parametrize("spawn_key", ONE_WORD_KEYS, ids=str)
@pytest.mark.parametrize("seed", SEEDS[:5])
def test_seeded_states_are_numpys(seed, spawn_key):
    index = INDEX[:7]
    got = pcg64_states(seed, index, spawn_key)
    for (state, inc), i in zip(got, index, strict=True):
        ref = np.random.PCG64(np.random.SeedSequence([seed, int(i)], spawn_key=spawn_key))
        assert (state, inc) == (ref.state["state"]["state"], ref.state["state"]["inc"])


@pytest.mark.parametrize("shape, low, high", [((8,), -0.1, 0.1), ((3, 4), -0.015, 0.015),
                                              ((1,), 0.0, 1.0), ((64,), 1.0, 3.0),
                                              ((65,), -2.0, 5.0), ((502, 4), -0.015, 0.015)],
                         ids=["params", "2d", "one", "vector-limit", "one-by-one", "noise"])
@pytest.mark.parametrize("spawn_key", SPAWN_KEYS, ids=str)
@pytest.mark.parametrize("seed", SEEDS)
def test_uniform_streams_equal_numpys_generator(seed, spawn_key, shape, low, high):
    got = uniform_streams(seed, INDEX, low, high, shape, spawn_key)
    ref = np.array([numpy_uniform(seed, i, low, high, shape, spawn_key) for i in INDEX])
    assert got.shape == ref.shape == (INDEX.size, *shape)
    assert np.array_equal(got, ref)      # bit for bit


def test_many_consecutive_streams():
    index = np.arange(3000, 5000)
    got = uniform_streams(7, index, -0.2, 0.2, (8,), (1,))
    ref = np.array([numpy_uniform(7, i, -0.2, 0.2, 8, (1,)) for i in index])
    assert np.array_equal(got, ref)


def test_empty_index():
    assert uniform_streams(0, [], -1.0, 1.0, (3, 4)).shape == (0, 3, 4)


def test_a_platform_that_computes_otherwise_gets_numpys_numbers(monkeypatch):
    """Should the vectorised draw ever differ from numpy's (the first stream is checked), every
    stream comes from numpy's objects."""
    monkeypatch.setattr(streams, "_doubles", lambda seed, index, spawn_key, count:
                        np.full((index.size, count), 0.5))
    got = uniform_streams(3, np.arange(5), -1.0, 1.0, (8,))
    assert np.array_equal(got, np.array([numpy_uniform(3, i, -1.0, 1.0, 8) for i in range(5)]))
