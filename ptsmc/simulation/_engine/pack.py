"""The kernel's lane tables: batch rows grouped into blocks of equal law, sampling and gravity.

:func:`pack` turns arrays of plants, controllers and scenarios into the float, integer and block
tables of :mod:`ptsmc.simulation._engine.kernel` (a block padded to ``BLOCK`` lanes with copies of
its last row), with the held feedback noise of every (noise model, stream) the rows use;
:func:`pack_rows` does it for a list of rows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ptsmc._util.validate import (
    nonnegative_int,
)
from ptsmc.errors import InputError
from ptsmc.problem.scenario import Scenario
from ptsmc.simulation._engine import kernel as _k
from ptsmc.simulation._engine.streams import uniform_streams

__all__ = [
    "pack",
    "pack_rows",
]


def _control_substeps(sc: Scenario, dt: float, label: str) -> int:
    """RK4 steps per controller sample (0: continuous controller); T_s must be a multiple of dt."""
    if not sc.sampled:
        return 0
    nsub = round(sc.control_period / dt)
    if nsub < 1 or abs(nsub * dt - sc.control_period) > 1e-9 * sc.control_period:
        raise InputError(f"{label}: control_period = {sc.control_period:g} s must be a whole "
                         f"multiple of the RK4 step dt = {dt:g} s (the substeps between samples)")
    return nsub


def _controller_table(ctrls) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the codes (C,), gains (C, 8) and nominal models (C, 9) of distinct controllers."""
    codes = np.empty(len(ctrls), np.int64)
    gains = np.zeros((len(ctrls), 8))
    noms = np.zeros((len(ctrls), 9))    # model-free laws carry zeros(8): no gravity slot
    for j, c in enumerate(ctrls):
        code, g, nom = c.packed()
        codes[j] = code
        gains[j] = g
        noms[j, :nom.size] = nom
    return codes, gains, noms


def _scenario_fields(sc: Scenario, q0, dq0) -> np.ndarray:
    """Return the lane fields ``F_X0 ..`` of one scenario (initial state, limits, encoder, ...)."""
    f = np.zeros(_k.N_FIELDS)
    f[_k.F_X0:_k.F_X0 + 2] = sc.q0 if q0 is None else q0
    f[_k.F_X0 + 2:_k.F_X0 + 4] = sc.dq0 if dq0 is None else dq0
    f[_k.F_LIM:_k.F_LIM + 2] = sc.torque_limit
    f[_k.F_ENC] = sc.encoder_step
    f[_k.F_VDIFF] = 1.0 if sc.velocity_estimate == "difference" else 0.0
    f[_k.F_VFILT] = 1.0 if sc.velocity_cutoff != math.inf else 0.0
    f[_k.F_VGAIN] = sc.velocity_filter_gain
    f[_k.F_DELAY] = float(sc.control_delay)
    return f


def _noise_table(scens, scen_of, streams, seed, duration):
    """Draw the held noise of every (noise model, stream) the rows use, as :meth:`Scenario.noise`.

    Rows whose scenarios share (amplitude, hold, signals) and the stream share one realisation.
    The streams are drawn by :func:`ptsmc.simulation._engine.streams.uniform_streams` (the same numbers,
    bit for bit); the first of each model is compared with :meth:`Scenario.noise`, which draws
    them all should the two ever differ.

    Returns
    -------
    NOISE : ndarray, shape (n_noise, n_hold, 4)
    index : ndarray of int, shape (n,)
        Each row's realisation (-1: no noise).
    hold : float
        The shared hold [s].
    """
    index = np.full(scen_of.size, -1, np.int64)
    kinds: dict = {}
    kind_of = np.full(len(scens), -1, np.int64)
    for j, sc in enumerate(scens):
        if sc.noise_amplitude > 0:
            key = (sc.noise_amplitude, sc.noise_hold, sc.noise_signals)
            kind_of[j] = kinds.setdefault(key, (len(kinds), sc))[0]
    kind = kind_of[scen_of]
    noisy = np.flatnonzero(kind >= 0)
    if noisy.size == 0:
        return np.zeros((1, 1, 4)), index, 1.0
    holds = {key[1] for key in kinds}
    if len(holds) > 1:
        raise InputError(f"rows of one batch must share noise_hold, got {sorted(holds)}")
    # distinct (model, stream) pairs, in order of first appearance
    uniq, first, inverse = np.unique(np.stack([kind[noisy], streams[noisy]], axis=1), axis=0,
                                     return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    index[noisy] = rank[inverse.reshape(-1)]
    uniq = uniq[order]
    parts = []
    for k, sc in kinds.values():
        sel = np.flatnonzero(uniq[:, 0] == k)
        ids = uniq[sel, 1]
        ref = sc.noise(seed, int(ids[0]), duration)        # validates the span, the first row
        out = uniform_streams(seed, ids, -sc.noise_amplitude, sc.noise_amplitude, ref.shape)
        mask = sc.noise_mask()
        if not np.all(mask == 1.0):     # x * 1.0 is x: skip the pass over the table
            out *= mask
        if not np.array_equal(out[0], ref):
            for m, i in enumerate(ids.tolist()):    # Scenario.noise changed: follow it
                out[m] = sc.noise(seed, i, duration)
        parts.append((sel, out))
    if len(parts) == 1:
        NOISE = parts[0][1]
    else:
        NOISE = np.empty((uniq.shape[0], *parts[0][1].shape[1:]))
        for sel, out in parts:
            NOISE[sel] = out
    return NOISE, index, holds.pop()


def pack(plants, ctrls, ctrl_of, scens, scen_of, streams, seed, duration, dt, q0, dq0,
          reference, label):
    """Build the kernel's lane tables: rows grouped into blocks of equal law, sampling, gravity.

    Row ``i`` is the arm ``plants[i]`` (m1..p2, gravity) under ``ctrls[ctrl_of[i]]`` in
    ``scens[scen_of[i]]`` with noise stream ``streams[i]``; ``label(i)`` names it in messages.
    Groups keep the order of first appearance; a sampled group's rows of one sample period sit
    side by side (stable order), so only a block at a period boundary mixes periods (kernel
    ``K_NSUB = -1``: its lanes sample at their own steps). A group's last block is padded with
    copies of its last row (padding lanes write no output).

    Parameters
    ----------
    plants : ndarray, shape (n, 9)
        The real arm of each row (``Plant.packed()``: m1, m2, L1, L2, v1, v2, p1, p2, gravity).
    ctrls : sequence of Controller
        The distinct controllers; ``ctrl_of`` (ndarray of int, shape (n,)) indexes them.
    ctrl_of : ndarray of int, shape (n,)
    scens : sequence of Scenario
        The distinct scenarios; ``scen_of`` (ndarray of int, shape (n,)) indexes them.
    scen_of : ndarray of int, shape (n,)
    streams : ndarray of int, shape (n,)
        Noise stream of each row.
    seed : int
        Noise seed.
    duration, dt : float
        Simulated time and RK4 step [s].
    q0, dq0 : pair of float or None
        Initial state of every row; None: each scenario's.
    reference : Reference
        Eq. (67), shared by the batch.
    label : callable
        ``label(i) -> str``, the row's name in messages.

    Returns
    -------
    tuple
        ``(K, F, IX, REF, DIST, NOISE, hold)``: block table (blocks, ``N_KFIELDS``), float and
        integer lane tables (blocks, fields x ``BLOCK``), the reference coefficients, the
        disturbance table, the held noise (realisations, holds, 4) and its hold [s].

    Raises
    ------
    InputError
        A sample period that is not a whole number of steps, or noise models of one batch with
        different holds.
    """
    n = plants.shape[0]
    B = _k.BLOCK
    codes, gains, noms = _controller_table(ctrls)
    scen_f = np.stack([_scenario_fields(sc, q0, dq0) for sc in scens])
    firsts = np.unique(scen_of, return_index=True)
    nsub = np.zeros(len(scens), np.int64)
    for j, i in zip(firsts[0].tolist(), firsts[1].tolist(), strict=True):
        nsub[j] = _control_substeps(scens[j], dt, f"row {i} ({label(i)})")
    dist = {(0.0, 0.0): 0}
    dist_of = np.empty(len(scens), np.int64)
    for j, sc in enumerate(scens):
        dkey = (sc.disturbance_amplitude, sc.disturbance_frequency)
        if sc.disturbance_amplitude == 0.0:
            dkey = (0.0, 0.0)
        dist_of[j] = dist.setdefault(dkey, len(dist))
    rowF = np.zeros((n, _k.N_FIELDS))
    rowF[:, _k.F_PLANT:_k.F_PLANT + 9] = plants
    rowF[:, _k.F_NOM:_k.F_NOM + 9] = noms[ctrl_of]
    rowF[:, _k.F_GAIN:_k.F_GAIN + 8] = gains[ctrl_of]
    rowF[:, _k.F_X0:] = scen_f[scen_of, _k.F_X0:]
    rowI = np.empty((n, _k.N_IFIELDS), np.int64)
    rowI[:, _k.I_ROW] = np.arange(n)
    rowI[:, _k.I_DIST] = dist_of[scen_of]
    rowI[:, _k.I_NSUB] = nsub[scen_of]
    rowF[:, _k.F_TS] = nsub[scen_of] * dt
    NOISE, rowI[:, _k.I_NOISE], hold = _noise_table(scens, scen_of, streams, seed, duration)
    keys = np.empty((n, 3), np.int64)
    keys[:, 0] = codes[ctrl_of]
    keys[:, 1] = nsub[scen_of] > 0  # sampled: any periods in one block (I_NSUB per lane)
    keys[:, 2] = (rowF[:, _k.F_PLANT + 8] != 0.0) | (rowF[:, _k.F_NOM + 8] != 0.0)
    DIST = np.array(list(dist), float).reshape(-1, 2)
    # ---- group rows by block key (stable), pad each group to whole blocks ----
    uniq, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")      # groups in order of first appearance
    lanes, kblocks = [], []
    inverse = inverse.reshape(-1)
    row_nsub = rowI[:, _k.I_NSUB]
    for gidx in order:
        members = np.flatnonzero(inverse == gidx)
        # rows of one sample period side by side: their blocks gate the sample pass as a whole
        members = members[np.argsort(row_nsub[members], kind="stable")]
        nb = -(-members.size // B)
        padded = np.concatenate([members, np.full(nb * B - members.size, members[-1])])
        blocks = padded.reshape(nb, B)
        lanes.append(blocks)
        per = row_nsub[blocks]
        key = np.repeat(uniq[gidx][None, :], nb, axis=0)
        key[:, 1] = np.where((per == per[:, :1]).all(axis=1), per[:, 0], -1)  # -1: mixed periods
        kblocks.append(key)
    lane_rows = np.concatenate(lanes)                         # (n_blocks, B) row of each lane
    F = np.ascontiguousarray(rowF[lane_rows].transpose(0, 2, 1))      # (n_blocks, field, lane)
    IX = np.ascontiguousarray(rowI[lane_rows].transpose(0, 2, 1))
    pad = np.zeros(lane_rows.shape, bool)                 # padding: repeats of the last row
    pad[:, 1:] = lane_rows[:, 1:] == lane_rows[:, :-1]
    IX[:, _k.I_ROW, :][pad] = -1
    K = np.ascontiguousarray(np.concatenate(kblocks), np.int64)
    nb = K.shape[0]
    return (K, F.reshape(nb, -1), IX.reshape(nb, -1), reference.as_array(), DIST, NOISE, hold)


def pack_rows(rows: Sequence, seed, duration, dt, q0, dq0, reference):
    """Return :func:`pack` of a list of rows, distinct controllers and scenarios by identity.

    Parameters
    ----------
    rows : sequence of Row
        The closed loops (:class:`ptsmc.simulation.rows.Row`).
    seed, duration, dt, q0, dq0, reference
        As for :func:`pack`.

    Returns
    -------
    tuple
        As :func:`pack`.
    """
    ctrls: dict = {}
    scens: dict = {}
    plants: dict = {}
    n = len(rows)
    ctrl_of = np.empty(n, np.int64)
    scen_of = np.empty(n, np.int64)
    plant_of = np.empty(n, np.int64)
    streams = np.empty(n, np.int64)
    for i, r in enumerate(rows):
        ctrl_of[i] = ctrls.setdefault(id(r.controller), (len(ctrls), r.controller))[0]
        scen_of[i] = scens.setdefault(id(r.scenario), (len(scens), r.scenario))[0]
        plant_of[i] = plants.setdefault(id(r.plant), (len(plants), r.plant))[0]
        streams[i] = (nonnegative_int(r.noise_stream, "stream") if r.scenario.noise_amplitude > 0
                      else 0)     # validated where it is used, as Scenario.noise does
    table = np.array([p.packed() for _, p in plants.values()]).reshape(-1, 9)
    return pack(table[plant_of], [c for _, c in ctrls.values()], ctrl_of,
                 [s for _, s in scens.values()], scen_of, streams, seed, duration, dt, q0, dq0,
                 reference, lambda i: rows[i].label)
