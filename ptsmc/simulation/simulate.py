r"""Closed-loop simulation: a compiled fixed-step RK4 over a batch of (plant, controller, scenario).

One batch row is one closed loop, eq. (1) with a control law of :mod:`ptsmc.controllers`:

.. math::  M(q)\,\ddot q + N(q,\dot q) + F(\dot q) + G(q) = \tau(t, q + n_q, \dot q + n_{\dot q}) + d(t)

where ``n`` is the held feedback noise of the scenario and ``d`` its disturbance (a sampled-data
controller, torque limits and encoders as the scenario says: :mod:`ptsmc.simulation.scenarios`).
The compiled kernel (:mod:`ptsmc.simulation.kernel`, numba, ``cache=True``: the first simulation
in a fresh environment compiles it for every law, about 17 s on one core, or use
:func:`precompile`; later runs load it from ``ptsmc/simulation/__pycache__``) runs blocks of rows
in SIMD lanes and the blocks in parallel (``workers`` threads, the compiled block releasing the
GIL). Each row's arithmetic depends on that row only, so results are bit-identical whatever the
batch composition and the number of workers.

Metrics (see :mod:`ptsmc.metrics`) accumulate while the batch steps, so a run needs no trajectory
memory when ``record_every=0``.

Default step: ``DEFAULT_DT = 1e-3`` s, chosen by the convergence study kept in
``tests/test_simulate.py`` (the proposed law's boundary layer makes the loop stiff: eigenvalues near
-1.6e3 1/s at q2 = 0, RK4 stable only below about 1.8 ms). :func:`stable_step_limit` computes the
limit for any row and :func:`simulate` refuses a larger step.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ptsmc.control.controllers import Controller
from ptsmc.control.linear import closed_loop_matrix
from ptsmc.csvfile import float_g
from ptsmc.csvfile import write_csv as write_csv_file
from ptsmc.errors import InputError, InputTypeError, SimulationError
from ptsmc.model.plant import PLANT_TOML_FIELDS, Plant, inertia_terms
from ptsmc.model.reference import Reference
from ptsmc.simulation import kernel as _k
from ptsmc.simulation.metrics import METRIC_NAMES, N_METRICS
from ptsmc.simulation.scenarios import Scenario
from ptsmc.simulation.streams import uniform_streams
from ptsmc.validate import (
    MAX_STEPS,
    check_steps,
    default_workers,
    integer,
    nonnegative_int,
    pair,
    positive_float,
)
from ptsmc.validate import workers as check_workers

__all__ = [
    "DEFAULT_DT",
    "precompile",
    "Row",
    "auto_step",
    "SimulationError",
    "SimulationResult",
    "make_rows",
    "simulate",
    "simulate_arms",
    "check_arms",
    "ARM_FIELDS",
    "simulate_reference",
    "stable_step_limit",
    "stable_step_limits",
]

DEFAULT_DT = 1e-3
#: a state component beyond this magnitude counts as an explosion [rad, rad/s]
MAX_STATE = 1e6


@dataclass(frozen=True)
class Row:
    """One closed loop of a batch: the real plant, the controller and the scenario.

    ``plant`` is the arm as it really is (already perturbed for scenario 1); the controller keeps
    its own nominal model. ``noise_stream`` selects the noise realisation: rows with equal
    ``(seed, noise_stream)`` see identical noise (fair comparison of controllers).
    """

    plant: Plant
    controller: Controller
    scenario: Scenario
    noise_stream: int = 0

    def __post_init__(self):
        if not isinstance(self.plant, Plant):
            raise ValueError(f"plant must be a Plant, got {type(self.plant).__name__}")
        if not isinstance(self.controller, Controller):
            raise ValueError(f"controller must be a Controller, got {type(self.controller).__name__}")
        if not isinstance(self.scenario, Scenario):
            raise ValueError(f"scenario must be a Scenario, got {type(self.scenario).__name__}")

    @property
    def label(self) -> str:
        """``"controller/scenario"``, e.g. ``"proposed/noise"`` (used in messages)."""
        return f"{self.controller.name}/{self.scenario.name}"


def make_rows(controllers, scenarios, nominal: Plant) -> list[Row]:
    """Every controller x scenario combination, the plant perturbed as each scenario says.

    Parameters
    ----------
    controllers : sequence of Controller (or dict name -> Controller)
        The laws.
    scenarios : sequence of Scenario (or dict name -> Scenario)
        The test conditions.
    nominal : Plant
        The nominal arm (``load_dataset().plant``); each row's plant is
        ``scenario.true_plant(nominal)``.

    Returns
    -------
    list of Row
        Controller-major order.
    """
    if not isinstance(nominal, Plant):
        raise InputError(f"nominal must be a Plant, got {type(nominal).__name__}")
    cs = list(controllers.values()) if isinstance(controllers, dict) else list(controllers)
    ss = list(scenarios.values()) if isinstance(scenarios, dict) else list(scenarios)
    return [Row(sc.true_plant(nominal), c, sc) for c in cs for sc in ss]


# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SimulationResult:
    """Trajectories and metrics of a batch run (batch axis first).

    Attributes
    ----------
    rows : list of Row
    t : ndarray, shape (T,)
        Recorded times [s].
    x : ndarray, shape (N, T, 4)
        True state (q1, q2, q1', q2') [rad, rad/s]; empty (N, 0, 4) when not recorded.
    tau : ndarray, shape (N, T, 2)
        Applied torque [N m].
    qd, dqd, ddqd : ndarray, shape (T, 2)
        Reference of eq. (67) at ``t`` [rad, rad/s, rad/s^2].
    metrics : ndarray, shape (N, 8, 2)
        Per row, metric (order ``METRIC_NAMES``) and joint; accumulated on every step.
    dt : float
        Integration step [s].
    """

    rows: list
    t: np.ndarray
    x: np.ndarray
    tau: np.ndarray
    qd: np.ndarray
    dqd: np.ndarray
    ddqd: np.ndarray
    metrics: np.ndarray
    dt: float
    transient: float
    failed: np.ndarray = field(repr=False)

    @property
    def q(self) -> np.ndarray:
        """Joint angles [rad], shape (N, T, 2)."""
        return self.x[..., :2]

    @property
    def dq(self) -> np.ndarray:
        """Joint velocities [rad/s], shape (N, T, 2)."""
        return self.x[..., 2:]

    @property
    def e(self) -> np.ndarray:
        """Tracking error e = qd - q [rad], eq. (5), shape (N, T, 2)."""
        return self.qd[None] - self.q

    @property
    def de(self) -> np.ndarray:
        """Error rate e' = qd' - q' [rad/s], eq. (6), shape (N, T, 2)."""
        return self.dqd[None] - self.dq

    @property
    def ddq(self) -> np.ndarray:
        """Joint accelerations q'' [rad/s^2] of eq. (1), shape (N, T, 2).

        ``q'' = M(q)^-1 (tau + d(t) - N(q, q') - F(q'))`` from each row's true plant
        (``Row.plant``), the recorded torque ``tau`` and the scenario's disturbance d(t), by
        :meth:`Plant.forward_dynamics`: the derivative the integrator used at each recorded sample
        (feedback noise enters through ``tau`` only). Computed on access; NaN where the state is
        NaN (rows of ``failed`` under ``on_failure="nan"``).
        """
        out = np.full(self.tau.shape, np.nan)
        for i, row in enumerate(self.rows):
            ok = np.isfinite(self.x[i]).all(axis=1) & np.isfinite(self.tau[i]).all(axis=1)
            if ok.any():
                out[i, ok] = row.plant.forward_dynamics(
                    self.q[i, ok], self.dq[i, ok], self.tau[i, ok],
                    row.scenario.disturbance(self.t[ok]))
        return out

    @property
    def dde(self) -> np.ndarray:
        """Error acceleration e'' = qd'' - q'' [rad/s^2], shape (N, T, 2); see :attr:`ddq`."""
        return self.ddqd[None] - self.ddq

    def metric(self, name: str) -> np.ndarray:
        """Return one metric for every row.

        Parameters
        ----------
        name : str
            One of :data:`~ptsmc.simulation.metrics.METRIC_NAMES`.

        Returns
        -------
        ndarray, shape (N, 2)
            Joint 1, joint 2 (unit :data:`~ptsmc.simulation.metrics.METRIC_UNITS`).
        """
        if name not in METRIC_NAMES:
            raise ValueError(f"unknown metric {name!r}; choose one of {', '.join(METRIC_NAMES)}")
        return self.metrics[:, METRIC_NAMES.index(name), :]

    def index(self, controller: str, scenario: str) -> int:
        """Return the row index of a (controller, scenario) pair.

        Parameters
        ----------
        controller, scenario : str
            Names.

        Returns
        -------
        int
        """
        for i, r in enumerate(self.rows):
            if r.controller.name == controller and r.scenario.name == scenario:
                return i
        raise ValueError(f"no row {controller}/{scenario} in this result")


# --------------------------------------------------------------------------------------------
# Step-size limit
# --------------------------------------------------------------------------------------------

#: M(q) depends on cos q2 only, so q2 in [0, pi] covers the whole circle (10 degree steps)
_RK4_GRID_Q2 = np.linspace(0.0, math.pi, 19)


def _rk4_stable(z) -> np.ndarray:
    """``|R(z)| <= 1`` for the RK4 amplification factor R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24."""
    r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0))))
    return r.real * r.real + r.imag * r.imag <= 1.0 + 1e-12


def stable_step_limit(row: Row) -> float:
    """Largest RK4 step [s] for which the row's linearised closed loop is stable.

    The linear part of each law (``Controller.stiffness``: inside any boundary layer) gives
    ``e'' = -M(q)^-1 (Kp_eff e + (Kd_eff + V) e')``; its eigenvalues over q2 in [0, pi] (M depends
    on cos q2 only), scaled by dt, must lie in the RK4 stability region
    ``|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1``. The limit is found by bisection (relative accuracy
    1e-4). It bounds the stiffness, not the accuracy. See :func:`stable_step_limits` for a batch.

    Parameters
    ----------
    row : Row
        The closed loop.

    Returns
    -------
    float
        [s]; ``inf`` when no step is unstable (e.g. the free arm).
    """
    return float(stable_step_limits([row])[0])


def stable_step_limits(rows: Sequence[Row]) -> np.ndarray:
    """Return :func:`stable_step_limit` of every row, vectorised over the distinct rows.

    Parameters
    ----------
    rows : sequence of Row
        The closed loops.

    Returns
    -------
    ndarray, shape (N,)
        [s].
    """
    keys: dict = {}
    index = np.empty(len(rows), np.int64)
    for i, r in enumerate(rows):
        index[i] = keys.setdefault((r.plant, r.controller), len(keys))
    q2 = _RK4_GRID_Q2
    A = np.zeros((len(keys), q2.size, 4, 4))
    for k, (plant, ctrl) in enumerate(keys):
        kp, kd = ctrl.stiffness(q2)
        A[k] = closed_loop_matrix(plant.mass_matrix_q2(q2), kp, kd + np.diag([plant.v1, plant.v2]))
    lam = np.linalg.eigvals(A).reshape(len(keys), -1)
    lam = np.where(np.abs(lam) > 1e-12, lam, 0.0)
    big = np.abs(lam).max(axis=1)
    limit = np.full(len(keys), math.inf)
    live = big > 0
    lam, big = lam[live], big[live]
    hi = 10.0 / big
    lo = np.zeros_like(hi)
    unbounded = np.all(_rk4_stable(lam * hi[:, None]), axis=1)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        ok = np.all(_rk4_stable(lam * mid[:, None]), axis=1)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
        if np.all(hi - lo < 1e-4 * hi):
            break
    out = np.where(unbounded, np.where(np.all(lam.real >= 0, axis=1), math.inf, 10.0 / big), lo)
    limit[live] = out
    return limit[index]


def auto_step(rows: Sequence[Row], duration: float, margin: float = 0.8) -> float:
    """Choose the RK4 step for rows that may be stiffer than the default: ``DEFAULT_DT / 2**k``.

    ``DEFAULT_DT`` when every row's :func:`stable_step_limits` allows it; otherwise the smallest
    k >= 1 with ``dt <= margin x`` the stiffest row's limit (a stiff boundary layer, large h / phi,
    needs a finer step). Halving keeps every 1 ms grid point on the grid.

    Parameters
    ----------
    rows : sequence of Row
        The closed loops.
    duration : float
        Simulated time [s].
    margin : float
        Fraction of the stiffest row's stability limit the step may use.

    Returns
    -------
    float
        The step [s].

    Raises
    ------
    InputError
        The step needs more than ``MAX_STEPS`` steps over ``duration``.
    """
    limits = stable_step_limits(rows)
    lim = float(limits.min())
    k = 0 if DEFAULT_DT <= lim else math.ceil(math.log2(DEFAULT_DT / (margin * lim)))
    dt = DEFAULT_DT / 2**k
    if duration / dt > MAX_STEPS:
        raise ValueError(f"the stiffest row ({rows[int(np.argmin(limits))].label}) "
                         f"needs dt < {lim:.3g} s: more than {MAX_STEPS:,} RK4 steps over "
                         f"{duration:g} s; lower h or raise phi")
    return dt


# --------------------------------------------------------------------------------------------
# The public simulator
# --------------------------------------------------------------------------------------------


def precompile(processes: int | None = None) -> float:
    """Compile the batch kernel into numba's cache (or load it from there).

    The first :func:`simulate` in a fresh environment compiles the kernel, every controller law and
    both gravity flags: about 17 s on one core. The result is cached on disk, so this
    needs doing once per installation; ``precompile`` does it ahead, e.g. before a class, with the
    lane loops of the arm without and with gravity compiled in two processes (about 11 s in all on
    two cores; the test suite does the same in a background process as its workers start).

    Parameters
    ----------
    processes : int, optional
        1: compile in this process; 2 (the default on a machine with two or more CPUs): the
        lane loops of one gravity flag in a second process. More than 2 runs as 2.

    Returns
    -------
    float
        Compile (or cache-load) time [s].

    Raises
    ------
    InputError
        ``processes`` not an integer >= 1.
    """
    import time

    n_proc = min(2, os.cpu_count() or 1) if processes is None else integer(processes, "processes", 1)
    t0 = time.perf_counter()
    _k.compile_kernel(n_proc)
    return time.perf_counter() - t0


def _control_substeps(sc: Scenario, dt: float, label: str) -> int:
    """RK4 steps per controller sample (0: continuous controller); T_s must be a multiple of dt."""
    if not sc.sampled:
        return 0
    nsub = round(sc.control_period / dt)
    if nsub < 1 or abs(nsub * dt - sc.control_period) > 1e-9 * sc.control_period:
        raise ValueError(f"{label}: control_period = {sc.control_period:g} s must be a whole "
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
    The streams are drawn by :func:`ptsmc.simulation.streams.uniform_streams` (the same numbers,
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
        raise ValueError(f"rows of one batch must share noise_hold, got {sorted(holds)}")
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


def _pack(plants, ctrls, ctrl_of, scens, scen_of, streams, seed, duration, dt, q0, dq0,
          reference, label):
    """Build the kernel's lane tables: rows grouped into blocks of equal law, sampling, gravity.

    Row ``i`` is the arm ``plants[i]`` (m1..p2, gravity) under ``ctrls[ctrl_of[i]]`` in
    ``scens[scen_of[i]]`` with noise stream ``streams[i]``; ``label(i)`` names it in messages.
    Groups keep the order of first appearance; a sampled group's rows of one sample period sit
    side by side (stable order), so only a block at a period boundary mixes periods (kernel
    ``K_NSUB = -1``: its lanes sample at their own steps). A group's last block is padded with
    copies of its last row (padding lanes write no output).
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


def _pack_rows(rows: Sequence[Row], seed, duration, dt, q0, dq0, reference):
    """:func:`_pack` of a list of Row: distinct controllers and scenarios by identity."""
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
    return _pack(table[plant_of], [c for _, c in ctrls.values()], ctrl_of,
                 [s for _, s in scens.values()], scen_of, streams, seed, duration, dt, q0, dq0,
                 reference, lambda i: rows[i].label)


def _batch_reference(rows) -> Reference:
    """Return the reference every row's scenario shares (the kernel evaluates one per batch)."""
    refs = {r.scenario.reference for r in rows}
    if len(refs) > 1:
        raise InputError(f"rows have different references {sorted(map(repr, refs))}; "
                         "simulate them in separate batches or pass reference=")
    return refs.pop()


def _nonempty_list(values, cls, name: str, expected: str) -> list:
    """``values`` as a non-empty list of ``cls`` instances; the error names the bad item."""
    if isinstance(values, str | bytes) or not isinstance(values, Sequence | Iterable):
        raise InputTypeError(f"{name} must be {expected}, got {type(values).__name__}")
    items = list(values)
    if not items:
        raise InputError(f"{name} must contain at least one {cls.__name__}")
    for i, v in enumerate(items):
        if not isinstance(v, cls):
            raise InputTypeError(f"{name}[{i}] must be a {cls.__name__}, got {type(v).__name__}")
    return items


def simulate(rows, *, duration: float | None = None, dt: float = DEFAULT_DT, seed: int = 0,
             q0=None, dq0=None, reference: Reference | None = None, record_every: int = 1,
             workers: int | None = None, on_failure: str = "raise",
             check_step: bool = True) -> SimulationResult:
    """Simulate a batch of closed loops with fixed-step RK4 (eq. 1 with eq. 8 or a comparison law).

    Parameters
    ----------
    rows : Row or sequence of Row
        The closed loops; see :func:`make_rows`.
    duration : float, optional
        Simulated time [s]; default the scenarios' (which must then agree).
    dt : float
        RK4 step [s], > 0 and below :func:`stable_step_limit` of every row (``check_step``).
    seed : int
        Seed of the noise generator (scenario 2); same seed, bit-identical result.
    q0, dq0 : pair of float, optional
        Initial angles [rad] / velocities [rad/s] for every row; default each scenario's.
    reference : Reference, optional
        Desired trajectory; default the rows' scenarios' (``Scenario.reference``, which must
        then agree).
    record_every : int
        Record every k-th step (1: all; 0: nothing, metrics only).
    workers : int, optional
        Threads for the blocks of rows (default :func:`ptsmc.validate.default_workers`: the cores
        numba sees). Results do not depend on it.
    on_failure : {"raise", "nan"}
        What an exploding or non-finite row does: raise :class:`SimulationError` naming the time
        and the row, or leave NaN metrics and state for that row (``result.failed``).

    Returns
    -------
    SimulationResult
    """
    rows = _nonempty_list([rows] if isinstance(rows, Row) else rows, Row, "rows",
                          "a Row or a sequence of Row")
    if duration is None:
        durs = {r.scenario.duration for r in rows}
        if len(durs) > 1:
            raise ValueError(f"rows have different durations {sorted(durs)}; pass duration=")
        duration = durs.pop()
    duration, dt, q0, dq0, seed, workers = _run_options(duration, dt, q0, dq0, seed, on_failure,
                                                        workers)
    reference = _batch_reference(rows) if reference is None else reference
    if not isinstance(reference, Reference):
        raise InputTypeError(f"reference must be a Reference, got {type(reference).__name__}")
    nonnegative_int(record_every, "record_every")
    if check_step:
        limits = stable_step_limits(rows)
        bad = np.flatnonzero(dt > limits)
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"dt = {dt:g} s is above the RK4 stability limit "
                             f"{limits[i]:.3g} s of row {i} ({rows[i].label})")
    n_steps = _n_steps(duration, dt)
    transients = {r.scenario.transient for r in rows}
    if len(transients) > 1:
        raise ValueError(f"rows have different metric transients {sorted(transients)} s; "
                         "simulate them in separate batches")
    transient = transients.pop()
    tables = _pack_rows(rows, seed, duration, dt, q0, dq0, reference)
    stride = int(record_every)
    XREC, TREC, MET, FAIL = _integrate(tables, len(rows), dt, n_steps, transient, stride, workers)
    failed = FAIL >= 0
    if failed.any():
        if on_failure == "raise":
            i = int(np.flatnonzero(failed)[0])
            raise SimulationError(
                f"row {i} ({rows[i].label}): state non-finite or beyond {MAX_STATE:g} "
                f"at t = {FAIL[i] * dt:.4f} s")
        for i in np.flatnonzero(failed):
            if stride > 0:
                first = -(-FAIL[i] // stride)  # first record not written: step FAIL[i] onwards
                XREC[i, first:] = np.nan
                TREC[i, first:] = np.nan
    t = np.arange(XREC.shape[1]) * (dt * stride) if stride > 0 else np.zeros(0)
    qd, dqd, ddqd = reference(t)
    return SimulationResult(rows=rows, t=t, x=XREC, tau=TREC, qd=qd.reshape(-1, 2),
                            dqd=dqd.reshape(-1, 2), ddqd=ddqd.reshape(-1, 2), metrics=MET, dt=dt,
                            transient=transient, failed=failed)


def _run_options(duration, dt, q0, dq0, seed, on_failure, workers):
    """Validate the run options :func:`simulate` and :func:`simulate_arms` share.

    Returns ``(duration, dt, q0, dq0, seed, workers)`` normalised; the seed is validated even
    without noise (nothing is ignored silently).
    """
    duration = positive_float(duration, "duration")
    dt = positive_float(dt, "dt")
    if dt > duration:
        raise ValueError(f"dt must be <= duration ({duration} s), got {dt}")
    check_steps(duration, dt)
    q0 = None if q0 is None else pair(q0, "q0")
    dq0 = None if dq0 is None else pair(dq0, "dq0")
    seed = nonnegative_int(seed, "seed")
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan', got {on_failure!r}")
    return duration, dt, q0, dq0, seed, check_workers(workers)


def _n_steps(duration: float, dt: float) -> int:
    """RK4 steps over ``duration``, which must be a whole number of steps ``dt``."""
    n_steps = int(round(duration / dt))
    if abs(n_steps * dt - duration) > 1e-9 * duration:
        raise ValueError(f"duration ({duration} s) must be a whole number of steps dt = {dt} s")
    return n_steps


def _integrate(tables, n: int, dt: float, n_steps: int, transient: float, stride: int, workers):
    """Run the compiled kernel on packed lane tables: records, metrics and failure steps."""
    K, F, IX, REF, DIST, NOISE, hold = tables
    n_rec = n_steps // stride + 1 if stride > 0 else 0
    XREC = np.zeros((n, n_rec, 4))
    TREC = np.zeros((n, n_rec, 2))
    MET = np.zeros((n, N_METRICS, 2))
    FAIL = np.full(n, -1, np.int64)
    _k.compile_kernel()  # once per process: compile, or wait for another process's and load it
    RT, DT = _k.tables(REF, DIST, dt, n_steps)
    _k.run_blocks(K, F, IX, RT, DT, NOISE, hold, dt, n_steps, transient, stride, XREC, TREC, MET,
                  FAIL, MAX_STATE, workers=default_workers() if workers is None else workers)
    return XREC, TREC, MET, FAIL


#: column of each field in the ``arms`` array of :func:`simulate_arms`
ARM_FIELDS = PLANT_TOML_FIELDS


def check_arms(arms, name: str = "arms") -> np.ndarray:
    """Validate an array of plants as :class:`Plant` validates one (the batch form of Plant).

    Parameters
    ----------
    arms : array_like, shape (A, 9)
        Columns :data:`ARM_FIELDS`: m1, m2 [kg], L1, L2 [m] > 0; v1, v2 [N m s], p1, p2 [N m],
        gravity [m/s^2] >= 0; all finite.
    name : str
        The argument's name, for the messages.

    Returns
    -------
    ndarray of float, shape (A, 9)
        C-contiguous.

    Raises
    ------
    InputTypeError
        Not numbers.
    InputError
        Wrong shape, a value out of its range (the message names the arm, the field and the
        value), or an arm whose inertia matrix M(q) overflows or is not positive definite.
    """
    try:
        a = np.ascontiguousarray(arms, dtype=float)
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be an array of numbers of shape (A, "
                             f"{len(ARM_FIELDS)}), got {type(arms).__name__}") from None
    if a.ndim != 2 or a.shape[1] != len(ARM_FIELDS) or a.shape[0] == 0:
        raise InputError(f"{name} must have shape (A, {len(ARM_FIELDS)}) with A >= 1 (columns "
                         f"{', '.join(ARM_FIELDS)}), got shape {a.shape}")
    positive = np.zeros(len(ARM_FIELDS), bool)
    positive[:4] = True                           # m1, m2, L1, L2
    bad = ~np.isfinite(a) | np.where(positive, a <= 0, a < 0)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        what = "finite" if not math.isfinite(a[i, j]) else "> 0" if positive[j] else ">= 0"
        raise InputError(f"{name}[{i}, {j}] ({ARM_FIELDS[j]}) must be {what}, "
                         f"got {float(a[i, j])!r}")
    with np.errstate(over="ignore", invalid="ignore"):
        m11, m12, m22 = inertia_terms(a[:, 0], a[:, 1], a[:, 2], a[:, 3], 0.0)
        det = m11 * m22 - m12 * m12
    ok = np.isfinite(m11) & np.isfinite(m12) & np.isfinite(m22) & np.isfinite(det) & \
        (m11 > 0) & (det > 0)
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        raise InputError(f"{name}[{i}]: inertia matrix M(q) of {a[i].tolist()} is not finite "
                         f"and positive definite; use SI units of a realistic arm")
    return a


def simulate_arms(arms, controllers, scenario: Scenario, *, noise_streams=None,
                  duration: float | None = None, dt: float = DEFAULT_DT, seed: int = 0,
                  q0=None, dq0=None, workers: int | None = None,
                  on_failure: str = "raise") -> tuple[np.ndarray, np.ndarray]:
    """Simulate every arm under every controller in one scenario, metrics only (no Row objects).

    The array form of :func:`simulate` with ``record_every=0`` for a product batch: row
    ``r = a * C + c`` (arm-major, C = ``len(controllers)``) is the closed loop
    ``Row(Plant(*arms[a, :8], gravity=arms[a, 8]), controllers[c], scenario,
    noise_stream=noise_streams[a])``, and its metrics are those :func:`simulate` gives that Row,
    bit for bit (the same lane tables; ``tests/test_simulate.py``). For batches of many arms
    (Monte Carlo): no Plant or Row is built per row.

    ``arms`` are the real plants (apply the scenario's own scaling first, as
    :meth:`Scenario.true_plant` does); the controllers keep their own nominal models. There is no
    step check per row (:func:`stable_step_limits` needs Rows): the caller bounds ``dt`` (Monte
    Carlo checks the corners of its parameter box), and a row that explodes is reported.

    Parameters
    ----------
    arms : array_like, shape (A, 9)
        The real plants, columns :data:`ARM_FIELDS` (m1, m2, L1, L2, v1, v2, p1, p2, gravity;
        validated by :func:`check_arms`).
    controllers : sequence of Controller, length C >= 1
        The laws; every arm runs under each.
    scenario : Scenario
        The test condition of every row (reference, initial state, noise, disturbance, digital
        settings).
    noise_streams : array_like of int, shape (A,), optional
        Noise stream of each arm's rows, >= 0 (default 0 for every arm).
    duration, dt, seed, q0, dq0, workers
        As for :func:`simulate` (``duration`` default the scenario's).
    on_failure : {"raise", "nan"}
        As for :func:`simulate`.

    Returns
    -------
    metrics : ndarray, shape (A * C, 8, 2)
        Metric (order ``METRIC_NAMES``) per row and joint; NaN for failed rows.
    failed : ndarray of bool, shape (A * C,)

    Raises
    ------
    InputTypeError, InputError
        Bad arms, controllers, scenario or noise streams; other arguments as :func:`simulate`.
    SimulationError
        A row exploded and ``on_failure="raise"``.
    """
    arms = check_arms(arms)
    if isinstance(controllers, Controller):
        raise InputTypeError("controllers must be a sequence of Controller, got Controller")
    ctrls = _nonempty_list(controllers, Controller, "controllers", "a sequence of Controller")
    if not isinstance(scenario, Scenario):
        raise InputTypeError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    n_arms, nc = arms.shape[0], len(ctrls)
    if noise_streams is None:
        streams = np.zeros(n_arms, np.int64)
    else:
        s = np.asarray(noise_streams)
        if s.shape != (n_arms,) or not np.issubdtype(s.dtype, np.integer) or \
                (s.size and int(s.min()) < 0):
            raise InputError(f"noise_streams must be integers >= 0 of shape ({n_arms},), got "
                             f"{s.dtype} of shape {s.shape}")
        streams = s.astype(np.int64)
    duration, dt, q0, dq0, seed, workers = _run_options(
        scenario.duration if duration is None else duration, dt, q0, dq0, seed, on_failure, workers)
    n_steps = _n_steps(duration, dt)
    n = n_arms * nc
    ctrl_of = np.tile(np.arange(nc), n_arms)

    def label(i):
        return f"arm {i // nc}, {ctrls[i % nc].name}/{scenario.name}"

    tables = _pack(np.repeat(arms, nc, axis=0), ctrls, ctrl_of, [scenario],
                   np.zeros(n, np.int64), np.repeat(streams, nc), seed, duration, dt, q0, dq0,
                   scenario.reference, label)
    _, _, MET, FAIL = _integrate(tables, n, dt, n_steps, scenario.transient, 0, workers)
    failed = FAIL >= 0
    if failed.any() and on_failure == "raise":
        i = int(np.flatnonzero(failed)[0])
        raise SimulationError(f"row {i} ({label(i)}): state non-finite or beyond {MAX_STATE:g} "
                              f"at t = {FAIL[i] * dt:.4f} s")
    return MET, failed


def simulate_reference(row: Row, *, duration: float | None = None, seed: int = 0,
                       t_eval=None, rtol: float = 1e-10, atol: float = 1e-12,
                       method: str = "RK45", reference: Reference | None = None,
                       q0=None, dq0=None):
    """Integrate the same closed loop with scipy ``solve_ivp`` (adaptive, tight tolerances).

    Uses only the numpy API (``Plant.forward_dynamics``, ``Controller.torque``,
    ``Scenario.noise``/``disturbance``) and its own numpy code for the digital settings, so it
    checks the compiled kernel independently. A continuous controller is integrated as one ODE
    (the torque limit clips the law's torque). A sampled-data controller (``control_period`` T_s
    > 0) is integrated sample by sample: at t_k the encoder, the velocity estimate, the law, the
    delay line and the limit give the torque held on [t_k, t_k + T_s), and solve_ivp integrates
    the arm over that interval with the torque fixed (the semantics of
    :mod:`ptsmc.simulation.scenarios`).

    Parameters
    ----------
    row : Row
        The closed loop.
    duration : float, optional
        Simulated time [s]; default the scenario's.
    seed : int
        Noise seed (as :func:`simulate`).
    t_eval : array_like, optional
        Output times [s] (solve_ivp's).
    rtol, atol : float
        solve_ivp's tolerances.
    method : str
        solve_ivp's method.
    reference : Reference, optional
        Default the scenario's.
    q0, dq0 : pair of float, optional
        Initial state; default the scenario's.

    Returns
    -------
    scipy.integrate.OdeResult
        Continuous: as from solve_ivp, ``t`` (T,), ``y`` (4, T). Sampled (an OptimizeResult with
        the same fields): ``t`` the sample times
        k T_s (k = 0..K), ``y`` (4, K + 1) the state there and ``tau`` (K + 1, 2) the applied
        torque from each sample on; ``t_eval`` is not used.
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import OptimizeResult

    if not isinstance(row, Row):
        raise ValueError(f"row must be a Row, got {type(row).__name__}")
    sc = row.scenario
    duration = sc.duration if duration is None else positive_float(duration, "duration")
    reference = sc.reference if reference is None else reference
    noise = sc.noise(seed, row.noise_stream, duration)
    x0 = np.r_[sc.q0 if q0 is None else pair(q0, "q0"), sc.dq0 if dq0 is None else pair(dq0, "dq0")]
    lim = np.array(sc.torque_limit)

    if not sc.sampled:
        def rhs(t, x):
            n = noise[int(t / sc.noise_hold + 1e-9)]
            qd, dqd, ddqd = reference(t)
            tau = np.clip(row.controller.torque(t, x[:2] + n[:2], x[2:] + n[2:], qd, dqd, ddqd),
                          -lim, lim)
            acc = row.plant.forward_dynamics(x[:2], x[2:], tau, sc.disturbance(t))
            return np.r_[x[2:], acc]

        return solve_ivp(rhs, (0.0, duration), x0, method=method, rtol=rtol, atol=atol,
                         t_eval=t_eval)

    Ts = sc.control_period
    K = int(round(duration / Ts))
    step = sc.encoder_step
    ts, xs, taus = [], [], []
    x = x0.astype(float)
    q_prev = None
    v_filt = np.zeros(2)
    u_prev = np.zeros(2)
    a = sc.velocity_filter_gain
    for k in range(K + 1):
        t = k * Ts
        q_m = step * np.floor(x[:2] / step + 0.5) if step > 0 else x[:2].copy()
        q_prev = q_m if q_prev is None else q_prev
        v = (q_m - q_prev) / Ts
        if sc.velocity_cutoff != math.inf:
            v = v_filt + a * (v - v_filt)
            v_filt = v
        q_prev = q_m
        v_fb = v if sc.velocity_estimate == "difference" else x[2:]
        n = noise[int(t / sc.noise_hold + 1e-9)]
        qd, dqd, ddqd = reference(t)
        u = row.controller.torque(t, q_m + n[:2], v_fb + n[2:], qd, dqd, ddqd)
        cmd = u_prev if sc.control_delay else u
        u_prev = u
        tau = np.clip(cmd, -lim, lim)
        ts.append(t)
        xs.append(x.copy())
        taus.append(tau)
        if k == K:
            break

        def rhs(t, x, tau=tau):
            acc = row.plant.forward_dynamics(x[:2], x[2:], tau, sc.disturbance(t))
            return np.r_[x[2:], acc]

        sol = solve_ivp(rhs, (t, t + Ts), x, method=method, rtol=rtol, atol=atol)
        x = sol.y[:, -1]
    return OptimizeResult(t=np.array(ts), y=np.array(xs).T, tau=np.array(taus), success=True)


def simulate_named(data, controller: str, scenario: str, *, duration: float | None = None,
                   dt: float | None = None, q0=None, dq0=None, seed: int = 0) -> SimulationResult:
    """Simulate one controller in one scenario, both by name, from a dataset.

    Parameters
    ----------
    data : Dataset
        The plant, gains and scenarios (:func:`ptsmc.dataset.load_dataset`).
    controller, scenario : str
        Keys of ``data.controllers`` and ``data.scenarios``.
    duration, dt, q0, dq0, seed
        As for :func:`simulate` (``dt`` default :data:`DEFAULT_DT`).

    Returns
    -------
    SimulationResult
        One row: ``scenario.true_plant(data.plant)`` under the controller.
    """
    ctrl = data.controller(controller)
    sc = data.scenario(scenario)
    row = Row(sc.true_plant(data.plant), ctrl, sc)
    return simulate([row], duration=duration, dt=DEFAULT_DT if dt is None else dt, q0=q0,
                    dq0=dq0, seed=seed)


CSV_COLUMNS = ("t", "q1", "q2", "dq1", "dq2", "qd1", "qd2", "e1", "e2", "tau1", "tau2")


def write_csv(path, result: SimulationResult, row: int = 0) -> Path:
    """Write one row of a result as CSV (columns :data:`CSV_COLUMNS`, 10 significant digits).

    Parameters
    ----------
    path : str or path-like or text file
        The file (written atomically; parent folders created), or an open text file such as
        ``sys.stdout`` (``simulate --csv -``).
    result : SimulationResult
        A run with recorded trajectories.
    row : int
        Row index into ``result.rows``, 0 <= row < len(rows) (negative indices are refused, not
        wrapped).

    Returns
    -------
    pathlib.Path
        (or the text file given)

    Raises
    ------
    InputTypeError
        ``result`` is not a SimulationResult, ``path`` not a file name or text file.
    InputError
        ``row`` out of range, or no recorded trajectory (``record_every=0``).
    """
    if not isinstance(result, SimulationResult):
        raise InputTypeError(f"result must be a SimulationResult, got {type(result).__name__}")
    if not hasattr(path, "write") and not isinstance(path, str | os.PathLike):
        raise InputTypeError(f"path must be a file name or an open text file, got "
                             f"{type(path).__name__}")
    row = nonnegative_int(row, "row")
    if row >= len(result.rows):
        raise InputError(f"row must be < {len(result.rows)}, got {row}")
    if result.t.size == 0:
        raise InputError("result holds no recorded trajectory (simulated with record_every=0)")
    data = np.column_stack([result.t, result.x[row], result.qd, result.e[row], result.tau[row]])
    return write_csv_file(path, CSV_COLUMNS, data.tolist(), float_g(10))
