r"""The compiled batch kernel behind :func:`ptsmc.simulation.simulate.simulate`.

Fixed-step RK4 over a batch of closed loops, written the way a batch vectorises: rows are grouped
into *blocks* of :data:`BLOCK` lanes that share the controller law, the sampling mode and whether
gravity is modelled; inside a block the loop over lanes is the inner loop, over a structure of
arrays (one row of a lane table per parameter), so LLVM compiles it to SIMD code (AVX2 / AVX-512)
with no branch on the law (a block's law is picked at run time once per pass, outside the lane loops:
one compiled kernel serves every law). The sine and cosine are :func:`ptsmc.simulation._engine.vecmath.sincos`
(numba has no vector math library). Blocks are independent: :func:`run_blocks` runs them on
threads, each block one call of the compiled ``_run_block``, which releases the GIL.

Bit-identical results whatever the batch composition, the chunk size or the number of threads:
every lane of every block runs the same instructions (a block is padded to :data:`BLOCK` lanes
by repeating its last row; padding lanes write nothing), each lane's arithmetic depends on that
row's data only, and the block key (law, sampling, gravity) is a property of the row itself.

The kernel never allocates per step and keeps no trajectory unless asked (``stride > 0``); the
metrics of :mod:`ptsmc.simulation.metrics` accumulate on the step grid as the lanes advance.
"""

from __future__ import annotations

import itertools
import math
import threading
from pathlib import Path

import numpy as np
from numba import literally, njit, typeof, types

from ptsmc._util.validate import integer
from ptsmc.errors import InputTypeError
from ptsmc.problem.controllers import CODES, MODEL_BASED_CODES, control_from_trig
from ptsmc.problem.elementwise import clip
from ptsmc.problem.plant import forward_dynamics_from_trig
from ptsmc.problem.reference import reference_terms
from ptsmc.simulation._engine.cache import cache_lock, drop_stale_kernel_cache
from ptsmc.simulation._engine.vecmath import select, sincos
from ptsmc.simulation.metrics import (
    M_CHATTERING,
    M_ENERGY,
    M_IAE,
    M_ISE,
    M_ITAE,
    M_PEAK_E,
    M_PEAK_TAU,
    M_RMS,
    N_METRICS,
)

__all__ = ["BLOCK", "N_FIELDS", "N_IFIELDS", "N_KFIELDS", "tables", "run_blocks", "compile_kernel",
           "compile_leaves", "LEAF_GROUPS", "cache_lock"]

#: lanes per block: a multiple of the widest vector (8 doubles), small enough to stay in L1
BLOCK = 32

# ---- lane tables: F[block, field * BLOCK + lane] (float), IX[block, ...] (int) --------------
F_PLANT = 0       # 9: m1 m2 L1 L2 v1 v2 p1 p2 gravity of the real arm
F_NOM = 9         # 9: the controller's nominal model (zeros for model-free laws)
F_GAIN = 18       # 8: packed gains of the law
F_X0 = 26         # 4: initial state q1 q2 q1' q2'
F_LIM = 30        # 2: torque limits [N m] (inf: none)
F_ENC = 32        # encoder step D [rad] (0: exact position)
F_VDIFF = 33      # 1.0: velocity by backward difference of the encoder positions
F_VFILT = 34      # 1.0: differenced velocity low-pass filtered
F_VGAIN = 35      # filter coefficient a
F_DELAY = 36      # 1.0: one-sample computation delay
F_TS = 37         # sample period T_s = nsub dt [s] (sampled controller)
N_FIELDS = 38
I_ROW = 0         # original row index (-1: padding lane)
I_NOISE = 1       # noise realisation (-1: none)
I_DIST = 2        # disturbance table (0: none, all zeros)
I_NSUB = 3        # RK4 steps per controller sample (0: continuous-time controller)
N_IFIELDS = 4
# ---- block table: K[block, field] -----------------------------------------------------------
K_CODE = 0        # controller code (ptsmc.problem.controllers.CODES)
K_NSUB = 1        # RK4 steps per controller sample, shared by the block's lanes; 0: continuous-time
                  # controller; -1: sampled, the lanes' periods differ (I_NSUB)
K_GRAV = 2        # 1: gravity in the real arm or in the nominal model
N_KFIELDS = 3






# --------------------------------------------------------------------------------------------
# One lane: the law and the arm (inlined into the lane loops)
# --------------------------------------------------------------------------------------------


# The law is ptsmc.problem.controllers.control_from_trig and the arm is
# ptsmc.problem.plant.forward_dynamics_from_trig: the one statement of eq. (8), the comparison laws and
# eq. (66) in ptsmc, compiled here with the vectorisable sincos. The helpers below take scalars and
# tuples only: an array argument of an inlined function costs reference-count calls inside the
# loop, which stop vectorisation.

_inline = njit(inline="always", error_model="numpy")


@_inline
def _law(code, grav, g, n, q1, q2, w1, w2, r):
    """Torque of law ``code`` at the measured state; ``g`` gains (8), ``n`` nominal model (9).

    ``r`` is the reference (qd1, qd2, qd1', qd2', qd1'', qd2'') at the evaluation time.
    """
    s2, c2 = sincos(q2)
    e1, e2, de1, de2 = r[0] - q1, r[1] - q2, r[2] - w1, r[3] - w2
    if grav:
        return control_from_trig(code, g, n, n[8], s2, c2, sincos(q1)[1], sincos(q1 + q2)[1],
                                 w1, w2, e1, e2, de1, de2, r[4], r[5])
    return control_from_trig(code, g, n, None, s2, c2, 0.0, 0.0, w1, w2, e1, e2, de1, de2,
                             r[4], r[5])


@_inline
def _accel(grav, p, q1, q2, w1, w2, u1, u2):
    """Return q'' of eq. (1) of the real arm p = (m1..p2, g) under the total torque u = tau + d."""
    s2, c2 = sincos(q2)
    if grav:
        return forward_dynamics_from_trig(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8],
                                          s2, c2, sincos(q1)[1], sincos(q1 + q2)[1], w1, w2,
                                          u1, u2)
    return forward_dynamics_from_trig(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], None,
                                      s2, c2, 0.0, 0.0, w1, w2, u1, u2)


# --------------------------------------------------------------------------------------------
# Lane loops of one block
# --------------------------------------------------------------------------------------------
# A block's working state lives in ONE flat array W of slots of BLOCK lanes at compile-time
# offsets, and its parameters in one flat array F (field f of lane i at f * BLOCK + i): LLVM then
# sees every access of a lane loop at a constant distance and vectorises it with a single aliasing
# check (W against F). RK4 stage s evaluates the derivative at y = x + c_s D_{s-1}
# (c = 0, dt/2, dt/2, dt) and accumulates S = D1 + 2 D2 + 2 D3 + D4 in that order: the very
# arithmetic of the classic scalar form.
#
# A stage is two lane loops: the law at the measured stage state (_law_lanes, one loop per (law,
# gravity) pair; the sampled controller's encoder and velocity estimate are _sample_measure) and
# the arm (_arm_lanes, one per gravity flag). Both compute the stage state y from x and the
# previous derivative with the same expression, so y is not stored. Only _law_lanes depends on the
# law: what a law adds to the compiled kernel is that one loop; which law a block runs is chosen at
# run time, once per pass, outside the lane loops (_law_any): one kernel serves every law.

_L = BLOCK
W_X = 0 * _L          # 4 slots: q1 q2 q1' q2'
W_DP = 4 * _L         # 4: the previous stage's derivative (q1', q2', q1'', q2'')
W_S = 8 * _L          # 4: D1 + 2 D2 + 2 D3 + D4
W_NZ = 12 * _L        # 4: held feedback noise
W_DZ = 16 * _L        # 1 (of 3 reserved): disturbance at the current stage's time
W_TK = 19 * _L        # 2: applied torque at t_k (sampled: held)
W_A = 21 * _L         # 16: metric accumulators, two slots (joints 1, 2) each, at W_A + A_*:
A_IAE = 0 * _L        #   integral of |e| (trapezoid)
A_ISE = 2 * _L        #   integral of e^2
A_ITAE = 4 * _L       #   integral of t |e|
A_SQ_AFTER = 6 * _L   #   sum of e^2 on the grid after the transient (RMS)
A_PEAK_E = 8 * _L     #   max |e| after the transient
A_PEAK_TAU = 10 * _L  #   max |tau|
A_ENERGY = 12 * _L    #   integral of tau^2
A_PREV_TAU = 14 * _L  #   the previous grid point's torque (chattering)
W_TV = 37 * _L        # 2: torque total variation
W_QP = 39 * _L        # 2: previous encoder positions
W_VF = 41 * _L        # 2: filtered velocity estimate
W_UP = 43 * _L        # 2: previous command (delay line)
W_M = 45 * _L         # 4: the state the sampled controller is given (encoder, estimate, noise)
W_U = 49 * _L         # 2: the law's torque (before the limit)
W_DO = 51 * _L        # 1: 1.0 where the lane samples at this step (sampled controller)
N_SLOTS = 52


@_inline
def _law_lanes(code, grav, F, W, c, first, given, r):
    """Torque of law ``code`` into slots U, for every lane of the block.

    The law is given the measured stage state y + noise, y = x + c D_prev (x itself at the
    first stage), or with ``given`` the state in the M slots (the sampled controller's, written by
    :func:`_sample_measure`).
    """
    rr = (r[0], r[1], r[2], r[3], r[4], r[5])
    for i in range(BLOCK):
        y1 = select(first, W[W_X + i], W[W_X + i] + c * W[W_DP + i])
        y2 = select(first, W[W_X + _L + i], W[W_X + _L + i] + c * W[W_DP + _L + i])
        y3 = select(first, W[W_X + 2 * _L + i], W[W_X + 2 * _L + i] + c * W[W_DP + 2 * _L + i])
        y4 = select(first, W[W_X + 3 * _L + i], W[W_X + 3 * _L + i] + c * W[W_DP + 3 * _L + i])
        m1 = select(given, W[W_M + i], y1 + W[W_NZ + i])
        m2 = select(given, W[W_M + _L + i], y2 + W[W_NZ + _L + i])
        m3 = select(given, W[W_M + 2 * _L + i], y3 + W[W_NZ + 2 * _L + i])
        m4 = select(given, W[W_M + 3 * _L + i], y4 + W[W_NZ + 3 * _L + i])
        g = (F[(F_GAIN) * _L + i], F[(F_GAIN + 1) * _L + i], F[(F_GAIN + 2) * _L + i],
             F[(F_GAIN + 3) * _L + i], F[(F_GAIN + 4) * _L + i], F[(F_GAIN + 5) * _L + i],
             F[(F_GAIN + 6) * _L + i], F[(F_GAIN + 7) * _L + i])
        n = (F[(F_NOM) * _L + i], F[(F_NOM + 1) * _L + i], F[(F_NOM + 2) * _L + i],
             F[(F_NOM + 3) * _L + i], F[(F_NOM + 4) * _L + i], F[(F_NOM + 5) * _L + i],
             F[(F_NOM + 6) * _L + i], F[(F_NOM + 7) * _L + i], F[(F_NOM + 8) * _L + i])
        t1, t2 = _law(code, grav, g, n, m1, m2, m3, m4, rr)
        W[W_U + i] = t1
        W[W_U + _L + i] = t2


# Two dispatchers, one per gravity flag, each specialising on the literal law code. numba keeps one
# cache index per dispatcher and writes it without a lock, so two processes compiling different
# signatures of ONE dispatcher at once can lose an entry or pair an entry with the other's code
# (numba's IndexDataCacheFile.save); precompile therefore compiles each dispatcher in one process.
#
# Every lane loop below is its own cached dispatcher, typed and compiled once, and ``forceinline``:
# LLVM inlines its machine-level body at each call site in _run_block, so a pass costs no call
# (numba passes each array argument as seven fields; called, not inlined, the passes made the
# kernel 12-15 % slower, measured back to back). Inlining changes no arithmetic (no fast-math).

@njit(cache=True, forceinline=True, error_model="numpy")
def _law_pass_flat(code, F, W, c, first, given, r):
    """:func:`_law_lanes` of the literal ``code`` for the arm without gravity."""
    literally(code)
    _law_lanes(code, False, F, W, c, first, given, r)


@njit(cache=True, forceinline=True, error_model="numpy")
def _law_pass_grav(code, F, W, c, first, given, r):
    """:func:`_law_lanes` of the literal ``code`` for the arm (and nominal model) with gravity."""
    literally(code)
    _law_lanes(code, True, F, W, c, first, given, r)


# the controller codes, as compile-time constants of _law_any (ptsmc.problem.controllers.CODES)
_PROPOSED, _CTC, _SMC, _PDSMC, _ZERO = (CODES[n] for n in
                                        ("proposed", "ctc", "smc", "pdsmc", "zero"))
assert sorted(CODES.values()) == sorted((_PROPOSED, _CTC, _SMC, _PDSMC, _ZERO)), \
    "kernel._law_any dispatches every code of ptsmc.problem.controllers.CODES"


#: the laws whose torque depends on the gravity flag: the model-based ones
#: (:data:`ptsmc.problem.controllers.MODEL_BASED_CODES`), whose nominal model has G(q). The
#: model-free laws (proposed, PD-SMC, zero) read neither the model nor its angles, so a block with
#: gravity runs their pass without gravity (the same numbers; tested) and their gravity pass is
#: never compiled.
MODEL_BASED = MODEL_BASED_CODES
assert sorted(MODEL_BASED) == sorted((_CTC, _SMC)), \
    "kernel._law_any runs the gravity pass of exactly the model-based laws"


@_inline
def _law_any(code, grav, F, W, c, first, given, r):
    """Run the law pass of the run-time (``code``, ``grav``): one branch per pass, not per lane."""
    if grav and code == _CTC:
        _law_pass_grav(_CTC, F, W, c, first, given, r)
    elif grav and code == _SMC:
        _law_pass_grav(_SMC, F, W, c, first, given, r)
    elif code == _PROPOSED:
        _law_pass_flat(_PROPOSED, F, W, c, first, given, r)
    elif code == _CTC:
        _law_pass_flat(_CTC, F, W, c, first, given, r)
    elif code == _SMC:
        _law_pass_flat(_SMC, F, W, c, first, given, r)
    elif code == _PDSMC:
        _law_pass_flat(_PDSMC, F, W, c, first, given, r)
    else:
        _law_pass_flat(_ZERO, F, W, c, first, given, r)


@_inline
def _arm_lanes(grav, F, W, c, wgt, first, law):
    """RK4 stage: the arm's derivative at y = x + c D_prev under torque + disturbance; S += wgt D.

    ``law``: the torque is the law's (slots U, :func:`_law_lanes` at the same y) under the limit,
    kept in the TK slots at the first stage (the torque at t_k); otherwise the held torque of the
    TK slots (sampled-data controller).
    """
    keep = law & first
    for i in range(BLOCK):
        y1 = select(first, W[W_X + i], W[W_X + i] + c * W[W_DP + i])
        y2 = select(first, W[W_X + _L + i], W[W_X + _L + i] + c * W[W_DP + _L + i])
        y3 = select(first, W[W_X + 2 * _L + i], W[W_X + 2 * _L + i] + c * W[W_DP + 2 * _L + i])
        y4 = select(first, W[W_X + 3 * _L + i], W[W_X + 3 * _L + i] + c * W[W_DP + 3 * _L + i])
        p = (F[i], F[_L + i], F[2 * _L + i], F[3 * _L + i], F[4 * _L + i], F[5 * _L + i],
             F[6 * _L + i], F[7 * _L + i], F[8 * _L + i])
        t1 = select(law, clip(W[W_U + i], F[F_LIM * _L + i]), W[W_TK + i])
        t2 = select(law, clip(W[W_U + _L + i], F[(F_LIM + 1) * _L + i]), W[W_TK + _L + i])
        d = W[W_DZ + i]
        a1, a2 = _accel(grav, p, y1, y2, y3, y4, t1 + d, t2 + d)
        W[W_TK + i] = select(keep, t1, W[W_TK + i])
        W[W_TK + _L + i] = select(keep, t2, W[W_TK + _L + i])
        W[W_DP + i] = y3
        W[W_DP + _L + i] = y4
        W[W_DP + 2 * _L + i] = a1
        W[W_DP + 3 * _L + i] = a2
        W[W_S + i] = select(first, y3, W[W_S + i] + wgt * y3)
        W[W_S + _L + i] = select(first, y4, W[W_S + _L + i] + wgt * y4)
        W[W_S + 2 * _L + i] = select(first, a1, W[W_S + 2 * _L + i] + wgt * a1)
        W[W_S + 3 * _L + i] = select(first, a2, W[W_S + 3 * _L + i] + wgt * a2)


@njit(cache=True, forceinline=True, error_model="numpy")
def _stage_arm_flat(F, W, c, wgt, first, law):
    """:func:`_arm_lanes` of the arm without gravity."""
    _arm_lanes(False, F, W, c, wgt, first, law)


@njit(cache=True, forceinline=True, error_model="numpy")
def _stage_arm_grav(F, W, c, wgt, first, law):
    """:func:`_arm_lanes` of the arm with gravity."""
    _arm_lanes(True, F, W, c, wgt, first, law)


@_inline
def _stage_arm_any(grav, F, W, c, wgt, first, law):
    """Run the arm pass of the run-time ``grav``."""
    if grav:
        _stage_arm_grav(F, W, c, wgt, first, law)
    else:
        _stage_arm_flat(F, W, c, wgt, first, law)


@njit(cache=True, forceinline=True, error_model="numpy")
def _load_dist(W, IX, DT, k, st):
    """Put every lane's disturbance at RK4 stage time ``st`` (0: t_k, 1: t_k + dt/2, 2: t_k + dt)."""
    for i in range(BLOCK):
        W[W_DZ + i] = DT[IX[I_DIST * _L + i], k, st]


@njit(cache=True, forceinline=True, error_model="numpy")
def _combine(W, dt, FK, k1, max_state):
    """x_{k+1} = x_k + dt/6 (D1 + 2 D2 + 2 D3 + D4); mark lanes whose state left the bound."""
    h6 = dt / 6.0
    for i in range(BLOCK):
        x1 = W[W_X + i] + h6 * W[W_S + i]
        x2 = W[W_X + _L + i] + h6 * W[W_S + _L + i]
        x3 = W[W_X + 2 * _L + i] + h6 * W[W_S + 2 * _L + i]
        x4 = W[W_X + 3 * _L + i] + h6 * W[W_S + 3 * _L + i]
        W[W_X + i] = x1
        W[W_X + _L + i] = x2
        W[W_X + 2 * _L + i] = x3
        W[W_X + 3 * _L + i] = x4
        ok = (abs(x1) < max_state) & (abs(x2) < max_state) & (abs(x3) < max_state) \
            & (abs(x4) < max_state)
        FK[i] = select(ok | (FK[i] >= 0), FK[i], k1)


@njit(cache=True, forceinline=True, error_model="numpy")
def _metrics_pass(W, r, wt, tw, af):
    """Accumulate every lane's metrics at the grid point t_k (see ptsmc.simulation.metrics).

    ``wt`` trapezoid weight, ``tw = wt t``, ``af`` 1.0 after the transient else 0.0; slot
    A_PREV_TAU holds the previous torque (the first torque at k = 0, so no jump into it is counted).
    """
    r0 = r[0]
    r1 = r[1]
    for i in range(BLOCK):
        t1 = W[W_TK + i]
        t2 = W[W_TK + _L + i]
        e1 = r0 - W[W_X + i]
        e2 = r1 - W[W_X + _L + i]
        W[W_TV + i] += abs(t1 - W[W_A + A_PREV_TAU + i])
        W[W_TV + _L + i] += abs(t2 - W[W_A + A_PREV_TAU + _L + i])
        ae1 = abs(e1)
        ae2 = abs(e2)
        W[W_A + A_IAE + i] += wt * ae1
        W[W_A + A_IAE + _L + i] += wt * ae2
        W[W_A + A_ISE + i] += wt * e1 * e1
        W[W_A + A_ISE + _L + i] += wt * e2 * e2
        W[W_A + A_ITAE + i] += tw * ae1
        W[W_A + A_ITAE + _L + i] += tw * ae2
        W[W_A + A_SQ_AFTER + i] += af * e1 * e1
        W[W_A + A_SQ_AFTER + _L + i] += af * e2 * e2
        W[W_A + A_PEAK_E + i] = max(W[W_A + A_PEAK_E + i], af * ae1)
        W[W_A + A_PEAK_E + _L + i] = max(W[W_A + A_PEAK_E + _L + i], af * ae2)
        W[W_A + A_PEAK_TAU + i] = max(W[W_A + A_PEAK_TAU + i], abs(t1))
        W[W_A + A_PEAK_TAU + _L + i] = max(W[W_A + A_PEAK_TAU + _L + i], abs(t2))
        W[W_A + A_ENERGY + i] += wt * t1 * t1
        W[W_A + A_ENERGY + _L + i] += wt * t2 * t2
        W[W_A + A_PREV_TAU + i] = t1
        W[W_A + A_PREV_TAU + _L + i] = t2


@njit(cache=True, forceinline=True, error_model="numpy")
def _sample_measure(F, W, first):
    """Measure for the sampled controller at a sample instant: encoder, velocity estimate, noise.

    Slots QP: previous encoder positions, VF: filtered velocities, updated where the lane samples
    (slot DO); the given state goes to the M slots. See ptsmc.problem.scenario.
    """
    for i in range(BLOCK):
        do = W[W_DO + i] != 0.0
        Ts = F[F_TS * _L + i]
        D = F[F_ENC * _L + i]
        q1 = W[W_X + i]
        q2 = W[W_X + _L + i]
        m1 = select(D > 0.0, D * np.floor(q1 / D + 0.5), q1)
        m2 = select(D > 0.0, D * np.floor(q2 / D + 0.5), q2)
        p1 = select(first, m1, W[W_QP + i])
        p2 = select(first, m2, W[W_QP + _L + i])
        v1 = (m1 - p1) / Ts
        v2 = (m2 - p2) / Ts
        a = F[F_VGAIN * _L + i]
        filt = F[F_VFILT * _L + i] != 0.0
        f1 = select(filt, W[W_VF + i] + a * (v1 - W[W_VF + i]), v1)
        f2 = select(filt, W[W_VF + _L + i] + a * (v2 - W[W_VF + _L + i]), v2)
        diff = F[F_VDIFF * _L + i] != 0.0
        v1 = select(diff, f1, W[W_X + 2 * _L + i])
        v2 = select(diff, f2, W[W_X + 3 * _L + i])
        W[W_QP + i] = select(do, m1, W[W_QP + i])
        W[W_QP + _L + i] = select(do, m2, W[W_QP + _L + i])
        W[W_VF + i] = select(do, f1, W[W_VF + i])
        W[W_VF + _L + i] = select(do, f2, W[W_VF + _L + i])
        W[W_M + i] = m1 + W[W_NZ + i]
        W[W_M + _L + i] = m2 + W[W_NZ + _L + i]
        W[W_M + 2 * _L + i] = v1 + W[W_NZ + 2 * _L + i]
        W[W_M + 3 * _L + i] = v2 + W[W_NZ + 3 * _L + i]


@njit(cache=True, forceinline=True, error_model="numpy")
def _sample_hold(F, W):
    """Hold the sampled command where the lane samples: delay line (UP), limit, into the TK slots."""
    for i in range(BLOCK):
        do = W[W_DO + i] != 0.0
        u1 = W[W_U + i]
        u2 = W[W_U + _L + i]
        delay = F[F_DELAY * _L + i] != 0.0
        c1 = select(delay, W[W_UP + i], u1)
        c2 = select(delay, W[W_UP + _L + i], u2)
        W[W_UP + i] = select(do, u1, W[W_UP + i])
        W[W_UP + _L + i] = select(do, u2, W[W_UP + _L + i])
        W[W_TK + i] = select(do, clip(c1, F[F_LIM * _L + i]), W[W_TK + i])
        W[W_TK + _L + i] = select(do, clip(c2, F[(F_LIM + 1) * _L + i]), W[W_TK + _L + i])


@njit(cache=True, forceinline=True, error_model="numpy")
def _sample_due(W, IX, k):
    """Mark the lanes that sample at step ``k`` (slot DO) in a block of differing sample periods."""
    due = False
    for i in range(BLOCK):
        d = k % IX[I_NSUB * _L + i] == 0
        W[W_DO + i] = 1.0 if d else 0.0
        due |= d
    return due


@njit(cache=True, nogil=True, error_model="numpy")
def _run_block(code, grav, nsub, F, IX, RT, DT, NOISE, hold, dt, n_steps, transient, stride,
               XREC, TREC, MET, FAIL, max_state):
    """Integrate one block of lanes from t = 0 to n_steps dt; write its rows' outputs.

    ``code`` (the law), ``grav`` and ``nsub`` are the block's, as run-time values: the law's own
    lane loop is chosen once per pass (:func:`_law_any`). ``nsub`` -1: a sampled block whose
    lanes sample at different periods (each its own ``I_NSUB``): the sample pass then runs at every
    step where some lane samples, and only those lanes take its result (slot DO).
    """
    h2 = 0.5 * dt
    # The stage flags as run-time values: a literal argument (True, False) would make numba compile
    # a separate copy of each lane loop per call site. The stage's disturbance goes to one fixed
    # slot (_load_dist) so that every access of a lane loop stays at a constant offset.
    yes = n_steps >= 0
    no = n_steps < 0
    law = nsub == 0  # continuous: the law at every stage; sampled: the held torque
    W = np.zeros(N_SLOTS * _L)
    W[W_DO:W_DO + _L] = 1.0  # a block of one sample period: every lane samples when the block does
    FK = np.full(BLOCK, -1, np.int64)
    for i in range(BLOCK):
        for c in range(4):
            W[W_X + c * _L + i] = F[(F_X0 + c) * _L + i]
    has_noise = False
    has_dist = False  # disturbance table 0 is all zeros: the DZ slots stay 0.0 without loads
    for i in range(BLOCK):
        has_noise |= IX[I_NOISE * _L + i] >= 0
        has_dist |= IX[I_DIST * _L + i] != 0
    j_prev = -1
    n_after = 0
    for k in range(n_steps + 1):
        t = k * dt
        if has_noise:
            j = int(t / hold + 1e-9)  # sample j acts from the first step at t >= j*hold
            if j != j_prev:
                for i in range(BLOCK):
                    ni = IX[I_NOISE * _L + i]
                    for c in range(4):
                        W[W_NZ + c * _L + i] = NOISE[ni, j, c] if ni >= 0 else 0.0
                j_prev = j
        rk = RT[k]
        wt = 0.5 * dt if (k == 0 or k == n_steps) else dt
        after = t >= transient - 1e-12
        af = 1.0 if after else 0.0
        n_after += 1 if after else 0
        record = stride > 0 and k % stride == 0
        if record:
            rr = k // stride
            for i in range(BLOCK):
                row = IX[I_ROW * _L + i]
                if row >= 0:
                    for c in range(4):
                        XREC[row, rr, c] = W[W_X + c * _L + i]
        # ---- the torque at t_k and the first stage ----
        if law:
            if has_dist:
                _load_dist(W, IX, DT, k, 0)
            _law_any(code, grav, F, W, 0.0, yes, no, rk[0])
            _stage_arm_any(grav, F, W, 0.0, 1.0, yes, law)
        else:
            if (k % nsub == 0) if nsub > 0 else _sample_due(W, IX, k):
                _sample_measure(F, W, k == 0)
                _law_any(code, grav, F, W, 0.0, yes, yes, rk[0])
                _sample_hold(F, W)
            if k < n_steps and has_dist:
                _load_dist(W, IX, DT, k, 0)
            if k < n_steps:
                _stage_arm_any(grav, F, W, 0.0, 1.0, yes, law)
        if k == 0:  # chattering counts no jump into the first torque
            for i in range(BLOCK):
                W[W_A + A_PREV_TAU + i] = W[W_TK + i]
                W[W_A + A_PREV_TAU + _L + i] = W[W_TK + _L + i]
        _metrics_pass(W, rk[0], wt, wt * t, af)
        if record:
            rr = k // stride
            for i in range(BLOCK):
                row = IX[I_ROW * _L + i]
                if row >= 0:
                    TREC[row, rr, 0] = W[W_TK + i]
                    TREC[row, rr, 1] = W[W_TK + _L + i]
        if k == n_steps:
            break
        # ---- stages 2-4 (the noise sample and, sampled, the torque are held over the step) ----
        for st in range(3):
            if st != 1 and has_dist:
                _load_dist(W, IX, DT, k, 1 if st == 0 else 2)
            c = dt if st == 2 else h2
            if law:
                _law_any(code, grav, F, W, c, no, no, rk[1 if st < 2 else 2])
            _stage_arm_any(grav, F, W, c, 1.0 if st == 2 else 2.0, no, law)
        _combine(W, dt, FK, k + 1, max_state)
        alive = 0
        for i in range(BLOCK):
            alive += 1 if FK[i] < 0 else 0
        if alive == 0:
            break
    T = n_steps * dt
    for i in range(BLOCK):
        row = IX[I_ROW * _L + i]
        if row < 0:
            continue
        FAIL[row] = FK[i]
        for jj in range(2):
            a = W_A + jj * _L + i
            MET[row, M_IAE, jj] = W[a + A_IAE]
            MET[row, M_ISE, jj] = W[a + A_ISE]
            MET[row, M_ITAE, jj] = W[a + A_ITAE]
            MET[row, M_RMS, jj] = math.sqrt(W[a + A_SQ_AFTER] / n_after) if n_after > 0 else math.nan
            MET[row, M_PEAK_E, jj] = W[a + A_PEAK_E] if n_after > 0 else math.nan
            MET[row, M_PEAK_TAU, jj] = W[a + A_PEAK_TAU]
            MET[row, M_ENERGY, jj] = W[a + A_ENERGY]
            MET[row, M_CHATTERING, jj] = W[W_TV + jj * _L + i] / T
        if FK[i] >= 0:
            for m in range(N_METRICS):
                MET[row, m, 0] = math.nan
                MET[row, m, 1] = math.nan


@njit(cache=True, error_model="numpy")
def tables(REF, DIST, dt, n_steps):
    """Tabulate reference and disturbance on the RK4 stage times, shared by the batch's rows.

    The reference of eq. (67) depends on time only: ``RT[k, 0]`` at t_k, ``RT[k, 1]`` at
    t_k + dt/2, ``RT[k, 2]`` at t_k + dt (the very expressions the stages use), each row
    (qd1, qd2, qd1', qd2', qd1'', qd2''); ``DT[d, k, st]`` = a_d sin(w_d t) on the same times for
    each distinct disturbance (row 0 of ``DIST`` is (0, 0): no disturbance).

    Parameters
    ----------
    REF : ndarray, shape (5,)
        The reference's (o1, o2, a1, a2, w), eq. (67).
    DIST : ndarray, shape (D, 2)
        Distinct disturbances (amplitude [N m], frequency [rad/s]).
    dt : float
        RK4 step [s].
    n_steps : int
        Number of steps.

    Returns
    -------
    RT : ndarray, shape (n_steps + 1, 3, 6)
    DT : ndarray, shape (D, n_steps + 1, 3)
    """
    h2 = 0.5 * dt
    RT = np.empty((n_steps + 1, 3, 6))
    DT = np.zeros((DIST.shape[0], n_steps + 1, 3))
    for kk in range(n_steps + 1):
        tk = kk * dt
        for st in range(3):
            ts = tk if st == 0 else (tk + h2 if st == 1 else tk + dt)
            rr = reference_terms(REF[0], REF[1], REF[2], REF[3], REF[4], ts)
            for m in range(6):
                RT[kk, st, m] = rr[m]
            for dd in range(DIST.shape[0]):
                da = DIST[dd, 0]
                DT[dd, kk, st] = da * math.sin(DIST[dd, 1] * ts) if da != 0.0 else 0.0
    return RT, DT


def run_blocks(K, F, IX, RT, DT, NOISE, hold, dt, n_steps, transient, stride, XREC, TREC, MET,
               FAIL, max_state, workers: int = 1) -> None:
    """Integrate every block, each with its own law, sampling and gravity, on ``workers`` threads.

    Each thread takes the next block that no thread has taken yet and runs ``_run_block`` on it,
    compiled with ``nogil``, so the threads compute at once (the Python call around a block is
    small against the block's own work). A block writes only its own rows,
    and its arithmetic does not depend on which thread ran it nor when: the results are
    bit-identical whatever ``workers``. An exception in any thread (a KeyboardInterrupt reaches the
    calling thread between two of its blocks) stops every thread after its current block and is
    raised here.

    Parameters
    ----------
    K : int64 (n_blocks, N_KFIELDS)
        Per block: controller code (``ptsmc.problem.controllers.CODES``), RK4 steps per controller
        sample (0: continuous), gravity flag.
    F : float64 (n_blocks, N_FIELDS * BLOCK)
        Lane table of parameters: field f of lane i at ``f * BLOCK + i`` (fields ``F_*``).
    IX : int64 (n_blocks, N_IFIELDS * BLOCK)
        Lane table of indices, same layout (fields ``I_*``).
    RT, DT : float64
        Tables of :func:`tables`.
    NOISE : float64 (n_noise, n_hold, 4)
        Held noise realisations, sample j acting on [j hold, (j + 1) hold).
    hold, dt, n_steps, transient, stride, max_state
        Noise hold [s], RK4 step [s], number of steps, metrics transient [s], record every
        ``stride`` steps (0: none), state bound.
    XREC, TREC, MET, FAIL
        Outputs by original row: records (N, T, 4) and (N, T, 2), metrics (N, 8, 2), first failed
        step (-1: none).
    workers : int
        Threads, >= 1 (the calling thread is one of them).

    Returns
    -------
    None

    Raises
    ------
    InputError
        ``workers`` not an integer >= 1.
    """
    workers = integer(workers, "workers", 1)
    n = K.shape[0]
    taken = itertools.count()  # next() on it is atomic: no two threads get one block
    failed = []

    def work():
        try:
            while not failed:
                b = next(taken)
                if b >= n:
                    return
                _run_block(K[b, K_CODE], K[b, K_GRAV] != 0, K[b, K_NSUB], F[b], IX[b], RT, DT,
                           NOISE, hold, dt, n_steps, transient, stride, XREC, TREC, MET, FAIL,
                           max_state)
        except BaseException as exc:  # every thread stops after its block; raised below
            failed.append(exc)

    helpers = [threading.Thread(target=work, name=f"ptsmc-blocks-{k}")
               for k in range(1, min(workers, n))]
    for t in helpers:
        t.start()
    work()
    try:
        for t in helpers:
            t.join()
    except BaseException as exc:  # interrupted while waiting: the helpers stop after their block
        failed.append(exc)
        for t in helpers:
            t.join()
    if failed:
        raise failed[0]


#: the lane loops that depend on the law or on gravity, by dispatcher: the arm without gravity and
#: its five laws, the arm with gravity and its model-based laws. ``precompile`` compiles the two
#: groups in two processes (never one dispatcher in two: see the note at _law_pass_flat);
#: ``_run_block`` then loads them from numba's cache.
LEAF_GROUPS = (False, True)


def compile_leaves(grav: bool) -> None:
    """Compile the lane loops of one gravity flag (or load them from numba's cache).

    Parameters
    ----------
    grav : bool
        The group of :data:`LEAF_GROUPS`: the arm without (False) or with (True) gravity, and the
        law passes for it (False: all five laws; True: the :data:`MODEL_BASED` laws and the
        law-independent lane loops).

    Returns
    -------
    None

    Raises
    ------
    InputTypeError
        ``grav`` is not a bool.
    """
    if not isinstance(grav, bool):
        raise InputTypeError(f"grav must be a bool, got {grav!r}")
    F = np.zeros(N_FIELDS * BLOCK)
    W = np.zeros(N_SLOTS * BLOCK)
    law_pass, arm = (_law_pass_grav, _stage_arm_grav) if grav else (_law_pass_flat, _stage_arm_flat)
    r = np.zeros(6)
    with np.errstate(all="ignore"):
        for code in (MODEL_BASED if grav else sorted(CODES.values())):
            # the literal signature itself: a call from Python would first try (and drop) an
            # int64 one before numba.literally asks for the literal
            law_pass.compile((types.literal(code), typeof(F), typeof(W), types.float64,
                              types.boolean, types.boolean, typeof(r)))
        arm(F, W, 0.0, 1.0, True, True)
        if grav:  # the law-independent loops too, to balance the two groups
            IX = np.zeros(N_IFIELDS * BLOCK, np.int64)
            _sample_measure(F, W, True)
            _sample_due(W, np.ones(N_IFIELDS * BLOCK, np.int64), 0)
            _sample_hold(F, W)
            _metrics_pass(W, np.zeros(6), 1e-3, 0.0, 1.0)
            _combine(W, 1e-3, np.full(BLOCK, -1, np.int64), 1, 1e6)
            _load_dist(W, IX, np.zeros((1, 1, 3)), 0, 0)




def compile_kernel(processes: int = 1, *, locked: bool = False) -> None:
    """Compile ``_run_block`` (every law, both gravity flags), or load it from numba's cache.

    Runs one step of one padding block (no row, nothing written), so the call costs only the
    compilation (the first time) or the cache load, under :func:`cache_lock`, after
    :func:`drop_stale_kernel_cache`. Does nothing when this process has it already.

    Parameters
    ----------
    processes : int
        1: compile in this process; 2 or more: the lane loops of the arm with gravity (group
        ``LEAF_GROUPS[1]``) in a second process meanwhile (each dispatcher in one process only),
        unless the cache holds ``_run_block`` already (then it is only loaded).
    locked : bool
        The caller holds :func:`cache_lock` already (a second lock in one process would wait for
        itself).

    Returns
    -------
    None
    """
    if _run_block.overloads:
        return
    if not locked:
        with cache_lock():
            compile_kernel(processes, locked=True)
        return
    drop_stale_kernel_cache()   # before anything of the kernel is compiled or loaded
    cache = Path(__file__).resolve().parent / "__pycache__"
    if processes >= 2 and not any(cache.glob("kernel._run_block-*.nbi")):  # else: a cache load
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        # spawn: a fresh interpreter (fork after numba's threads start is unsafe)
        with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
            other = pool.submit(compile_leaves, LEAF_GROUPS[1])
            compile_leaves(LEAF_GROUPS[0])
            other.result()
    K = np.zeros((1, N_KFIELDS), np.int64)
    F = np.zeros((1, N_FIELDS * BLOCK))
    IX = np.zeros((1, N_IFIELDS * BLOCK), np.int64)
    IX[0, :BLOCK] = -1          # padding lanes: no original row
    IX[0, BLOCK:2 * BLOCK] = -1  # no noise
    RT, DT = tables(np.zeros(5), np.zeros((1, 2)), 1e-3, 1)
    with np.errstate(all="ignore"):
        run_blocks(K, F, IX, RT, DT, np.zeros((1, 1, 4)), 1.0, 1e-3, 1, 0.0, 0,
                   np.zeros((0, 1, 4)), np.zeros((0, 1, 2)), np.zeros((0, N_METRICS, 2)),
                   np.zeros(0, np.int64), 1e6)

