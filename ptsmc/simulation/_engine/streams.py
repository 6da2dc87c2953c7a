r"""Many numpy random streams at once: ``Generator(PCG64(SeedSequence([seed, i], ...)))`` for i in a range.

A Monte Carlo chunk draws one stream per sample (its plant parameters,
:mod:`ptsmc.analysis.robustness.montecarlo`)
and one per noise realisation (:meth:`ptsmc.problem.scenario.Scenario.noise`). Building
``SeedSequence``, ``PCG64`` and ``Generator`` objects per stream costs about as much as
simulating a quarter of a closed loop; this module computes the same streams, bit for bit,
vectorised over the stream index:

* the seeding is numpy's own algorithm restated on uint32 arrays: ``SeedSequence``'s entropy
  pool (``mix_entropy``, pool size 4) and ``generate_state(4, uint64)``, then PCG64's
  ``srandom`` (``state = 0; inc = 2 initseq + 1; step; state += initstate; step``, the 128-bit LCG
  step ``state = state * M + inc``);
* the numbers themselves still come from numpy: one ``PCG64`` whose state is set to each stream's
  in turn and a ``Generator`` on it (``uniform``), so the floating-point part is numpy's code.

Only integer arithmetic is restated, so the result cannot depend on the platform's floating
point; ``tests/test_streams.py`` checks it against numpy's objects over seeds, indices and spawn
keys. Entropy words of 2**32 and more (a seed or an index of 32 bits or more) take numpy's
objects directly: same result, slower.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["pcg64_states", "uniform_streams"]

_MASK32 = 0xFFFFFFFF
_MASK64 = (1 << 64) - 1
_MASK128 = (1 << 128) - 1
# numpy/random/bit_generator.pyx (SeedSequence)
_INIT_A = 0x43B0D7E5
_MULT_A = 0x931E8875
_INIT_B = 0x8B51F9DD
_MULT_B = 0x58F38DED
_MIX_MULT_L = np.uint32(0xCA01F9DD)
_MIX_MULT_R = np.uint32(0x4973F715)
_XSHIFT = np.uint32(16)
_POOL_SIZE = 4
# numpy/random/src/pcg64/pcg64.h: PCG_DEFAULT_MULTIPLIER_128
_PCG_MULT = (2549297995355413924 << 64) + 4865540595714422341


def _words(n: int) -> list[int]:
    """Split a non-negative int into ``SeedSequence``'s uint32 words (least significant first)."""
    out = [n & _MASK32]
    n >>= 32
    while n > 0:
        out.append(n & _MASK32)
        n >>= 32
    return out


class _Hash:
    """``hashmix`` of SeedSequence: the multiplier constant advances with every call."""

    def __init__(self):
        self.const = _INIT_A

    def __call__(self, value: np.ndarray) -> np.ndarray:
        value = value ^ np.uint32(self.const)
        self.const = (self.const * _MULT_A) & _MASK32
        value = value * np.uint32(self.const)
        return value ^ (value >> _XSHIFT)


def _mix(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r = _MIX_MULT_L * x - _MIX_MULT_R * y
    return r ^ (r >> _XSHIFT)


def _pool(entropy: list[np.ndarray]) -> list[np.ndarray]:
    """Mix the entropy words into the pool of 4 uint32 words per stream (``mix_entropy``)."""
    h = _Hash()
    zero = np.zeros_like(entropy[0])
    mixer = [h(entropy[i] if i < len(entropy) else zero) for i in range(_POOL_SIZE)]
    for i_src in range(_POOL_SIZE):
        for i_dst in range(_POOL_SIZE):
            if i_src != i_dst:
                mixer[i_dst] = _mix(mixer[i_dst], h(mixer[i_src]))
    for i_src in range(_POOL_SIZE, len(entropy)):
        for i_dst in range(_POOL_SIZE):
            mixer[i_dst] = _mix(mixer[i_dst], h(entropy[i_src]))
    return mixer


def _generate_state(pool: list[np.ndarray]) -> list[np.ndarray]:
    """Return four uint64 words per stream, as ``SeedSequence.generate_state(4, np.uint64)``."""
    const = _INIT_B
    words = []
    for i in range(8):
        v = pool[i % _POOL_SIZE] ^ np.uint32(const)
        const = (const * _MULT_B) & _MASK32
        v = v * np.uint32(const)
        words.append((v ^ (v >> _XSHIFT)).astype(np.uint64))
    return [words[2 * k] | (words[2 * k + 1] << np.uint64(32)) for k in range(4)]


_U64 = np.uint64
_M32 = _U64(_MASK32)
_MULT_HI = _U64(_PCG_MULT >> 64)
_MULT_LO = _U64(_PCG_MULT & _MASK64)


def _mulhi(a: np.ndarray, b: np.uint64) -> np.ndarray:
    """Return the high 64 bits of the 128-bit products a * b (uint64, by 32-bit halves)."""
    a0, a1 = a & _M32, a >> _U64(32)
    b0, b1 = b & _M32, b >> _U64(32)
    p01, p10 = a0 * b1, a1 * b0
    mid = ((a0 * b0) >> _U64(32)) + (p01 & _M32) + (p10 & _M32)
    return a1 * b1 + (p01 >> _U64(32)) + (p10 >> _U64(32)) + (mid >> _U64(32))


def _step(sh, sl, ih, il):
    """Advance PCG64 one LCG step, state * M + inc (mod 2**128), on (high, low) uint64 halves."""
    hi = _mulhi(sl, _MULT_LO) + sl * _MULT_HI + sh * _MULT_LO
    lo = sl * _MULT_LO
    lo2 = lo + il
    return hi + ih + (lo2 < lo).astype(np.uint64), lo2


def _seeded(seed: int, index: np.ndarray, spawn_key: tuple):
    """Return the PCG64 state and increment (high, low uint64 halves) after seeding, per stream."""
    n = index.size
    run = [np.full(n, w, np.uint32) for w in _words(int(seed))] + [index.astype(np.uint32)]
    spawn = [np.full(n, w, np.uint32) for k in spawn_key for w in _words(int(k))]
    if spawn and len(run) < _POOL_SIZE:  # SeedSequence.get_assembled_entropy
        run += [np.zeros(n, np.uint32)] * (_POOL_SIZE - len(run))
    s0, s1, i0, i1 = _generate_state(_pool(run + spawn))
    # pcg64_set_seed: initstate = (s0, s1), initseq = (i0, i1); srandom: inc = 2 initseq + 1,
    # state = 0, one step (state = inc), state += initstate, one step
    ih = (i0 << _U64(1)) | (i1 >> _U64(63))
    il = (i1 << _U64(1)) | _U64(1)
    lo = il + s1
    hi = ih + s0 + (lo < il).astype(np.uint64)
    sh, sl = _step(hi, lo, ih, il)
    return sh, sl, ih, il


def pcg64_states(seed: int, index, spawn_key: tuple = ()) -> list[tuple[int, int]]:
    """Return the ``(state, inc)`` of ``PCG64(SeedSequence([seed, i], spawn_key=spawn_key))`` per i.

    Parameters
    ----------
    seed : int
        0 <= seed < 2**32.
    index : array_like of int, shape (n,)
        Stream indices, 0 <= i < 2**32.
    spawn_key : tuple of int
        ``SeedSequence``'s spawn key (each entry 0 <= k < 2**32).

    Returns
    -------
    list of (int, int)
        The 128-bit LCG state and increment of each stream, as ``PCG64().state["state"]``
        holds them right after seeding.
    """
    with np.errstate(over="ignore"):
        sh, sl, ih, il = _seeded(seed, np.asarray(index, dtype=np.int64).reshape(-1), spawn_key)
    return [((a << 64) | b, (c << 64) | d) for a, b, c, d in
            zip(sh.tolist(), sl.tolist(), ih.tolist(), il.tolist(), strict=True)]


def _fast(seed: int, index: np.ndarray, spawn_key: tuple) -> bool:
    return (index.size > 0 and int(index.min()) >= 0 and int(index.max()) <= _MASK32
            and 0 <= seed <= _MASK32 and all(0 <= k <= _MASK32 for k in spawn_key))


def _doubles(seed: int, index: np.ndarray, spawn_key: tuple, count: int) -> np.ndarray:
    """Return the first ``count`` ``next_double`` of every stream, shape (n, count), at once."""
    out = np.empty((index.size, count))
    with np.errstate(over="ignore"):
        sh, sl, ih, il = _seeded(seed, index, spawn_key)
        for k in range(count):
            sh, sl = _step(sh, sl, ih, il)
            v = sh ^ sl                                   # XSL-RR output of the new state
            rot = sh >> _U64(58)
            r = (v >> rot) | (v << ((_U64(64) - rot) & _U64(63)))
            out[:, k] = (r >> _U64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)
    return out


#: streams of at most this many numbers are drawn all at once (numpy arrays over the streams);
#: longer ones one by one through numpy's Generator with the state set
_VECTOR_DRAWS = 64


def uniform_streams(seed: int, index, low: float, high: float, shape, spawn_key: tuple = ()
                    ) -> np.ndarray:
    """Draw ``Generator(PCG64(SeedSequence([seed, i], spawn_key))).uniform(low, high, shape)`` per i.

    Parameters
    ----------
    seed : int
        >= 0 (validated by the caller).
    index : array_like of int, shape (n,)
        Stream indices, >= 0.
    low, high : float
        As for ``Generator.uniform``.
    shape : tuple of int
        Shape of one stream's draw.
    spawn_key : tuple of int
        ``SeedSequence``'s spawn key.

    Returns
    -------
    ndarray, shape (n, ...)
        Row k equals numpy's draw for stream ``index[k]``, bit for bit; ``shape`` after the
        first axis.

    Notes
    -----
    ``uniform`` is ``low + (high - low) * next_double`` in numpy's C code. The first stream is
    drawn by numpy's objects as well and compared: should a platform's numpy compute it otherwise
    (a fused multiply-add), every stream is drawn by numpy's objects.
    """
    index = np.asarray(index, dtype=np.int64).reshape(-1)
    shape = tuple(int(d) for d in shape)
    count = math.prod(shape)
    out = np.empty((index.size, count))
    if index.size == 0:
        return out.reshape(0, *shape)

    def numpy_draw(i):
        ss = np.random.SeedSequence([seed, int(i)], spawn_key=spawn_key)
        return np.random.Generator(np.random.PCG64(ss)).uniform(low, high, count)

    if not _fast(seed, index, spawn_key):
        for k, i in enumerate(index.tolist()):
            out[k] = numpy_draw(i)
        return out.reshape(-1, *shape)
    if count <= _VECTOR_DRAWS:
        out[:] = _doubles(seed, index, spawn_key, count)
    else:
        bg = np.random.PCG64(0)
        gen = np.random.Generator(bg)
        for k, (state, inc) in enumerate(pcg64_states(seed, index, spawn_key)):
            bg.state = {"bit_generator": "PCG64", "state": {"state": state, "inc": inc},
                        "has_uint32": 0, "uinteger": 0}
            gen.random(out=out[k])
    span = float(high) - float(low)
    out *= span
    out += float(low)
    if not np.array_equal(out[0], numpy_draw(index[0])):
        for k, i in enumerate(index.tolist()):
            out[k] = numpy_draw(i)
    return out.reshape(-1, *shape)
