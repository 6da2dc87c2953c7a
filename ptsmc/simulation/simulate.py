r"""Closed-loop simulation: a compiled fixed-step RK4 over a batch of (plant, controller, scenario).

One batch row is one closed loop, eq. (1) with a control law of :mod:`ptsmc.controllers`:

.. math::  M(q)\,\ddot q + N(q,\dot q) + F(\dot q) = \tau(t, q + n_q, \dot q + n_{\dot q}) + d(t)

where ``n`` is the held feedback noise of the scenario and ``d`` its disturbance. The kernel is
compiled with numba (``cache=True``: the first call in a fresh environment compiles for a few
seconds, later runs load it from ``ptsmc/__pycache__``) and runs the rows in parallel
(``workers`` threads). Each row is computed independently, so results are bit-identical whatever
the number of workers.

Metrics (see :mod:`ptsmc.metrics`) accumulate while the batch steps, so a run needs no trajectory
memory when ``record_every=0``.

Default step: ``DEFAULT_DT = 1e-3`` s, chosen by the convergence study kept in
``tests/test_simulate.py`` (the proposed law's boundary layer makes the loop stiff: eigenvalues near
-1.6e3 1/s at q2 = 0, RK4 stable only below about 1.8 ms). :func:`stable_step_limit` computes the
limit for any row and :func:`simulate` refuses a larger step.
"""

from __future__ import annotations

import hashlib
import math
import os
from collections.abc import Iterable, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

from ptsmc._io import write_text_atomic
from ptsmc.control.controllers import Controller, control_terms
from ptsmc.control.linear import closed_loop_matrix
from ptsmc.csvfile import float_g
from ptsmc.csvfile import write_csv as write_csv_file
from ptsmc.errors import InputError, InputTypeError, OutputError, SimulationError
from ptsmc.model.plant import Plant, acceleration_terms, coriolis_terms, friction_terms, inertia_terms
from ptsmc.model.reference import Reference, reference_terms
from ptsmc.simulation.metrics import (
    M_CHATTERING,
    M_ENERGY,
    M_IAE,
    M_ISE,
    M_ITAE,
    M_PEAK_E,
    M_PEAK_TAU,
    M_RMS,
    METRIC_NAMES,
    N_METRICS,
)
from ptsmc.simulation.scenarios import Scenario
from ptsmc.validate import MAX_STEPS, check_steps, nonnegative_int, pair, positive_float
from ptsmc.validate import workers as check_workers

__all__ = [
    "DEFAULT_DT",
    "Row",
    "auto_step",
    "SimulationError",
    "SimulationResult",
    "make_rows",
    "simulate",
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
# The compiled kernel
# --------------------------------------------------------------------------------------------


def _drop_stale_kernel_cache() -> None:
    """Delete numba's cached kernel when the physics or control-law sources changed.

    numba keys its cache on ``simulate.py`` alone, but the kernel inlines the kernels of
    ``plant.py``, ``controllers.py`` and ``reference.py`` (and the metric slots of ``metrics.py``):
    an edit there would otherwise run an old
    compiled kernel. A hash of the four sources is kept beside the cache; on mismatch the cached
    ``simulate.*.nbi/nbc`` files are removed (the kernel then recompiles once).
    """
    here = Path(__file__).resolve().parent
    root = here.parent
    try:
        digest = hashlib.sha256(b"".join(
            (root / n).read_bytes()
            for n in ("model/plant.py", "control/controllers.py", "model/reference.py",
                      "simulation/metrics.py", "simulation/simulate.py"))).hexdigest()
        cache = here / "__pycache__"
        stamp = cache / "simulate-kernel.sha256"
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for f in list(cache.glob("simulate.*.nbi")) + list(cache.glob("simulate.*.nbc")):
            f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        write_text_atomic(stamp, digest)  # two processes starting at once: never a torn stamp
    except (OSError, OutputError):  # read-only install: numba falls back to its own cache
        pass


_drop_stale_kernel_cache()


@njit(cache=True, inline="always")
def _closed_loop(p, code, g, nom, r, da, dw, t, q1, q2, w1, w2, n0, n1, n2, n3):
    """State derivative and applied torque of one row at time t (measured = true + noise).

    ``r`` holds the reference (qd1, qd2, qd1', qd2', qd1'', qd2'') at ``t``, eq. (67).
    """
    tau1, tau2 = control_terms(code, g, nom, q1 + n0, q2 + n1, w1 + n2, w2 + n3,
                               r[0], r[1], r[2], r[3], r[4], r[5])
    d = da * math.sin(dw * t) if da != 0.0 else 0.0  # no sin() call without a disturbance
    m11, m12, m22 = inertia_terms(p[0], p[1], p[2], p[3], q2)
    c1, c2 = coriolis_terms(p[1], p[2], p[3], q2, w1, w2)
    f1, f2 = friction_terms(p[4], p[5], p[6], p[7], w1, w2)
    a1, a2 = acceleration_terms(m11, m12, m22, tau1 + d - c1 - f1, tau2 + d - c2 - f2)
    return a1, a2, tau1, tau2


@njit(cache=True, parallel=True)
def _kernel(P, NOM, CODE, G, REF, DIST, NOISE, NIDX, hold, X0, dt, n_steps, transient,
            stride, XREC, TREC, MET, FAIL, max_state):
    """Integrate every row (``prange``: rows are independent) with RK4; metrics on the fly.

    The reference of eq. (67) depends on time only, so it is evaluated once per batch on the
    three RK4 stage times of every step (``RT[k, 0]`` at t_k, ``RT[k, 1]`` at t_k + dt/2,
    ``RT[k, 2]`` at t_k + dt, the very expressions the stages use) and shared by all rows.
    """
    n_rows = P.shape[0]
    h2 = 0.5 * dt
    RT = np.empty((n_steps + 1, 3, 6))
    for kk in range(n_steps + 1):
        tk = kk * dt
        for st in range(3):
            ts = tk if st == 0 else (tk + h2 if st == 1 else tk + dt)
            rr = reference_terms(REF[0], REF[1], REF[2], REF[3], REF[4], ts)
            for m in range(6):
                RT[kk, st, m] = rr[m]
    for i in prange(n_rows):
        p = P[i]
        nom = NOM[i]
        g = G[i]
        code = CODE[i]
        da = DIST[i, 0]
        dw = DIST[i, 1]
        ni = NIDX[i]
        q1, q2, w1, w2 = X0[i, 0], X0[i, 1], X0[i, 2], X0[i, 3]
        acc = np.zeros((N_METRICS, 2))
        n_after = 0
        prev1 = 0.0
        prev2 = 0.0
        FAIL[i] = -1
        for k in range(n_steps + 1):
            t = k * dt
            if ni >= 0:
                j = int(t / hold + 1e-9)  # sample j acts from the first step at t >= j*hold
                n0, n1, n2, n3 = NOISE[ni, j, 0], NOISE[ni, j, 1], NOISE[ni, j, 2], NOISE[ni, j, 3]
            else:
                n0 = n1 = n2 = n3 = 0.0
            rk = RT[k]
            a1, a2, tau1, tau2 = _closed_loop(p, code, g, nom, rk[0], da, dw, t,
                                              q1, q2, w1, w2, n0, n1, n2, n3)
            # ---- metrics on the grid point t_k (trapezoid weights) ----
            e1 = rk[0, 0] - q1
            e2 = rk[0, 1] - q2
            wt = 0.5 * dt if (k == 0 or k == n_steps) else dt
            ae1, ae2 = abs(e1), abs(e2)
            acc[M_IAE, 0] += wt * ae1
            acc[M_IAE, 1] += wt * ae2
            acc[M_ISE, 0] += wt * e1 * e1
            acc[M_ISE, 1] += wt * e2 * e2
            acc[M_ITAE, 0] += wt * t * ae1
            acc[M_ITAE, 1] += wt * t * ae2
            if t >= transient - 1e-12:
                n_after += 1
                acc[M_RMS, 0] += e1 * e1
                acc[M_RMS, 1] += e2 * e2
                acc[M_PEAK_E, 0] = max(acc[M_PEAK_E, 0], ae1)
                acc[M_PEAK_E, 1] = max(acc[M_PEAK_E, 1], ae2)
            acc[M_PEAK_TAU, 0] = max(acc[M_PEAK_TAU, 0], abs(tau1))
            acc[M_PEAK_TAU, 1] = max(acc[M_PEAK_TAU, 1], abs(tau2))
            acc[M_ENERGY, 0] += wt * tau1 * tau1
            acc[M_ENERGY, 1] += wt * tau2 * tau2
            if k > 0:
                acc[M_CHATTERING, 0] += abs(tau1 - prev1)
                acc[M_CHATTERING, 1] += abs(tau2 - prev2)
            prev1 = tau1
            prev2 = tau2
            if stride > 0 and k % stride == 0:
                r = k // stride
                XREC[i, r, 0] = q1
                XREC[i, r, 1] = q2
                XREC[i, r, 2] = w1
                XREC[i, r, 3] = w2
                TREC[i, r, 0] = tau1
                TREC[i, r, 1] = tau2
            if k == n_steps:
                break
            # ---- one RK4 step; the noise sample is held over the step ----
            th = t + h2
            b1, b2, _, _ = _closed_loop(p, code, g, nom, rk[1], da, dw, th, q1 + h2 * w1,
                                        q2 + h2 * w2, w1 + h2 * a1, w2 + h2 * a2, n0, n1, n2, n3)
            y3, y4 = w1 + h2 * a1, w2 + h2 * a2
            c1, c2, _, _ = _closed_loop(p, code, g, nom, rk[1], da, dw, th, q1 + h2 * y3,
                                        q2 + h2 * y4, w1 + h2 * b1, w2 + h2 * b2, n0, n1, n2, n3)
            z3, z4 = w1 + h2 * b1, w2 + h2 * b2
            u3, u4 = w1 + dt * c1, w2 + dt * c2
            d1, d2, _, _ = _closed_loop(p, code, g, nom, rk[2], da, dw, t + dt, q1 + dt * z3,
                                        q2 + dt * z4, u3, u4, n0, n1, n2, n3)
            q1 = q1 + dt / 6.0 * (w1 + 2.0 * y3 + 2.0 * z3 + u3)
            q2 = q2 + dt / 6.0 * (w2 + 2.0 * y4 + 2.0 * z4 + u4)
            w1 = w1 + dt / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
            w2 = w2 + dt / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
            if not (abs(q1) < max_state and abs(q2) < max_state
                    and abs(w1) < max_state and abs(w2) < max_state):
                FAIL[i] = k + 1
                break
        T = n_steps * dt
        for jj in range(2):
            MET[i, M_IAE, jj] = acc[M_IAE, jj]
            MET[i, M_ISE, jj] = acc[M_ISE, jj]
            MET[i, M_ITAE, jj] = acc[M_ITAE, jj]
            MET[i, M_RMS, jj] = math.sqrt(acc[M_RMS, jj] / n_after) if n_after > 0 else math.nan
            MET[i, M_PEAK_E, jj] = acc[M_PEAK_E, jj] if n_after > 0 else math.nan
            MET[i, M_PEAK_TAU, jj] = acc[M_PEAK_TAU, jj]
            MET[i, M_ENERGY, jj] = acc[M_ENERGY, jj]
            MET[i, M_CHATTERING, jj] = acc[M_CHATTERING, jj] / T
        if FAIL[i] >= 0:
            for m in range(N_METRICS):
                MET[i, m, 0] = math.nan
                MET[i, m, 1] = math.nan


@contextmanager
def _threads(workers):
    if workers is None:
        yield
        return
    old = numba.get_num_threads()
    numba.set_num_threads(workers)
    try:
        yield
    finally:
        numba.set_num_threads(old)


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
        """One metric for every row, shape (N, 2) (joint 1, joint 2)."""
        if name not in METRIC_NAMES:
            raise ValueError(f"unknown metric {name!r}; choose one of {', '.join(METRIC_NAMES)}")
        return self.metrics[:, METRIC_NAMES.index(name), :]

    def index(self, controller: str, scenario: str) -> int:
        """Row index of (controller name, scenario name)."""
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
    """
    return float(stable_step_limits([row])[0])


def stable_step_limits(rows: Sequence[Row]) -> np.ndarray:
    """:func:`stable_step_limit` of every row, shape (N,), vectorised over distinct rows [s]."""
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
    """The RK4 step for rows that may be stiffer than the default: ``DEFAULT_DT / 2**k``.

    ``DEFAULT_DT`` when every row's :func:`stable_step_limits` allows it; otherwise the smallest
    k >= 1 with ``dt <= margin x`` the stiffest row's limit (a stiff boundary layer, large h / phi,
    needs a finer step). Halving keeps every 1 ms grid point on the grid. Raises ``ValueError``
    when that takes more than ``MAX_STEPS`` steps over ``duration``.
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


def _pack(rows: Sequence[Row], seed, duration, q0, dq0, reference):
    n = len(rows)
    P = np.empty((n, 8))
    NOM = np.empty((n, 8))
    CODE = np.empty(n, np.int64)
    G = np.empty((n, 8))
    DIST = np.empty((n, 2))
    X0 = np.empty((n, 4))
    NIDX = np.full(n, -1, np.int64)
    noise_keys: dict = {}
    noises = []
    holds = set()
    for i, r in enumerate(rows):
        P[i] = r.plant.as_array()
        CODE[i], G[i], NOM[i] = r.controller.packed()
        DIST[i] = r.scenario.disturbance_amplitude, r.scenario.disturbance_frequency
        X0[i, :2] = r.scenario.q0 if q0 is None else q0
        X0[i, 2:] = r.scenario.dq0 if dq0 is None else dq0
        sc = r.scenario
        if sc.noise_amplitude > 0:
            key = (sc.noise_amplitude, sc.noise_hold, sc.noise_signals, r.noise_stream)
            if key not in noise_keys:
                noise_keys[key] = len(noises)
                noises.append(sc.noise(seed, r.noise_stream, duration))
            NIDX[i] = noise_keys[key]
            holds.add(sc.noise_hold)
    if len(holds) > 1:
        raise ValueError(f"rows of one batch must share noise_hold, got {sorted(holds)}")
    hold = holds.pop() if holds else 1.0
    NOISE = np.stack(noises) if noises else np.zeros((1, 1, 4))
    return P, NOM, CODE, G, DIST, NOISE, NIDX, hold, X0, reference.as_array()


def _batch_reference(rows) -> Reference:
    """The reference every row's scenario shares (the kernel evaluates one per batch)."""
    refs = {r.scenario.reference for r in rows}
    if len(refs) > 1:
        raise InputError(f"rows have different references {sorted(map(repr, refs))}; "
                         "simulate them in separate batches or pass reference=")
    return refs.pop()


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
        Threads for the row loop (default: numba's, i.e. all cores).
    on_failure : {"raise", "nan"}
        What an exploding or non-finite row does: raise :class:`SimulationError` naming the time
        and the row, or leave NaN metrics and state for that row (``result.failed``).

    Returns
    -------
    SimulationResult
    """
    if isinstance(rows, Row):
        rows = [rows]
    if isinstance(rows, str | bytes) or not isinstance(rows, Sequence | Iterable):
        raise InputTypeError(f"rows must be a Row or a sequence of Row, got "
                             f"{type(rows).__name__}")
    rows = list(rows)
    if not rows:
        raise ValueError("rows must contain at least one Row")
    for i, r in enumerate(rows):
        if not isinstance(r, Row):
            raise InputTypeError(f"rows[{i}] must be a Row, got {type(r).__name__}")
    if duration is None:
        durs = {r.scenario.duration for r in rows}
        if len(durs) > 1:
            raise ValueError(f"rows have different durations {sorted(durs)}; pass duration=")
        duration = durs.pop()
    duration = positive_float(duration, "duration")
    dt = positive_float(dt, "dt")
    if dt > duration:
        raise ValueError(f"dt must be <= duration ({duration} s), got {dt}")
    check_steps(duration, dt)
    q0 = None if q0 is None else pair(q0, "q0")
    dq0 = None if dq0 is None else pair(dq0, "dq0")
    reference = _batch_reference(rows) if reference is None else reference
    if not isinstance(reference, Reference):
        raise InputTypeError(f"reference must be a Reference, got {type(reference).__name__}")
    if isinstance(record_every, bool) or not isinstance(record_every, int | np.integer) \
            or record_every < 0:
        raise ValueError(f"record_every must be an integer >= 0, got {record_every!r}")
    seed = nonnegative_int(seed, "seed")  # validated even without noise: nothing ignored silently
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan', got {on_failure!r}")
    workers = check_workers(workers)
    if check_step:
        limits = stable_step_limits(rows)
        bad = np.flatnonzero(dt > limits)
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"dt = {dt:g} s is above the RK4 stability limit "
                             f"{limits[i]:.3g} s of row {i} ({rows[i].label})")
    n_steps = int(round(duration / dt))
    if abs(n_steps * dt - duration) > 1e-9 * duration:
        raise ValueError(f"duration ({duration} s) must be a whole number of steps dt = {dt} s")
    transients = {r.scenario.transient for r in rows}
    if len(transients) > 1:
        raise ValueError(f"rows have different metric transients {sorted(transients)} s; "
                         "simulate them in separate batches")
    transient = transients.pop()
    P, NOM, CODE, G, DIST, NOISE, NIDX, hold, X0, REF = _pack(rows, seed, duration, q0, dq0,
                                                             reference)
    n = len(rows)
    stride = int(record_every)
    n_rec = n_steps // stride + 1 if stride > 0 else 0
    XREC = np.zeros((n, n_rec, 4))
    TREC = np.zeros((n, n_rec, 2))
    MET = np.zeros((n, N_METRICS, 2))
    FAIL = np.full(n, -1, np.int64)
    with _threads(workers):
        _kernel(P, NOM, CODE, G, REF, DIST, NOISE, NIDX, hold, X0, dt, n_steps, transient,
                stride, XREC, TREC, MET, FAIL, MAX_STATE)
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
    t = np.arange(n_rec) * (dt * stride) if stride > 0 else np.zeros(0)
    qd, dqd, ddqd = reference(t)
    return SimulationResult(rows=rows, t=t, x=XREC, tau=TREC, qd=qd.reshape(-1, 2),
                            dqd=dqd.reshape(-1, 2), ddqd=ddqd.reshape(-1, 2), metrics=MET, dt=dt,
                            transient=transient, failed=failed)


def simulate_reference(row: Row, *, duration: float | None = None, seed: int = 0,
                       t_eval=None, rtol: float = 1e-10, atol: float = 1e-12,
                       method: str = "RK45", reference: Reference | None = None,
                       q0=None, dq0=None):
    """The same closed loop with scipy ``solve_ivp`` (adaptive, tight tolerances), for cross-checks.

    Uses only the numpy API (``Plant.forward_dynamics``, ``Controller.torque``,
    ``Scenario.noise``/``disturbance``), so it checks the compiled kernel independently.

    Returns
    -------
    scipy.integrate.OdeResult
        ``t`` (T,), ``y`` (4, T) as from solve_ivp.
    """
    from scipy.integrate import solve_ivp

    if not isinstance(row, Row):
        raise ValueError(f"row must be a Row, got {type(row).__name__}")
    sc = row.scenario
    duration = sc.duration if duration is None else positive_float(duration, "duration")
    reference = sc.reference if reference is None else reference
    noise = sc.noise(seed, row.noise_stream, duration)
    x0 = np.r_[sc.q0 if q0 is None else pair(q0, "q0"), sc.dq0 if dq0 is None else pair(dq0, "dq0")]

    def rhs(t, x):
        n = noise[int(t / sc.noise_hold + 1e-9)]
        qd, dqd, ddqd = reference(t)
        tau = row.controller.torque(t, x[:2] + n[:2], x[2:] + n[2:], qd, dqd, ddqd)
        acc = row.plant.forward_dynamics(x[:2], x[2:], tau, sc.disturbance(t))
        return np.r_[x[2:], acc]

    return solve_ivp(rhs, (0.0, duration), x0, method=method, rtol=rtol, atol=atol,
                     t_eval=t_eval)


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
