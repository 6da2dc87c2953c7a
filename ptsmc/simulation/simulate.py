r"""The batch simulator's front end: a compiled fixed-step RK4 over rows (plant, controller, scenario).

One batch row (:class:`~ptsmc.simulation.rows.Row`) is one closed loop, eq. (1) with a control law
of :mod:`ptsmc.problem.controllers`:

.. math::  M(q)\,\ddot q + N(q,\dot q) + F(\dot q) + G(q) = \tau(t, q + n_q, \dot q + n_{\dot q}) + d(t)

where ``n`` is the held feedback noise of the scenario and ``d`` its disturbance (a sampled-data
controller, torque limits and encoders as the scenario says: :mod:`ptsmc.problem.scenario`).
The compiled engine (:mod:`ptsmc.simulation._engine`, numba, cached on disk: the first simulation
in a fresh environment compiles it for every law, once per environment, or use
:func:`precompile`; later runs load it from ``ptsmc/simulation/_engine/__pycache__``) runs blocks
of rows in SIMD lanes and the blocks in parallel (``workers`` threads, the compiled block
releasing the GIL). Each row's arithmetic depends on that row only, so results are bit-identical
whatever the batch composition and the number of workers. This module is the engine's only
door: :func:`simulate` (rows), :func:`simulate_arms` (arrays of arms, metrics only),
:data:`BLOCK` and :func:`uniform_streams` (the engine's lanes per block and its vectorised
per-sample random streams, for callers that draw per-sample parameters).

Metrics (:mod:`ptsmc.simulation.metrics`) accumulate while the batch steps, so a run needs no
trajectory memory when ``record_every=0``. The step is checked against
:func:`ptsmc.simulation.steps.stable_step_limits`.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from ptsmc._util.csvfile import float_g
from ptsmc._util.csvfile import write_csv as write_csv_file
from ptsmc._util.validate import (
    check_steps,
    default_workers,
    instance,
    integer,
    nonnegative_int,
    number_array,
    pair,
    positive_float,
)
from ptsmc._util.validate import workers as check_workers
from ptsmc.errors import InputError, InputTypeError, SimulationError
from ptsmc.problem.controllers import Controller
from ptsmc.problem.dataset import check_dataset, check_plausible_overrides
from ptsmc.problem.plant import PLANT_TOML_FIELDS, inertia_terms
from ptsmc.problem.reference import Reference
from ptsmc.problem.scenario import Scenario
from ptsmc.simulation._engine import kernel as _k
from ptsmc.simulation._engine.kernel import BLOCK
from ptsmc.simulation._engine.pack import pack, pack_rows
from ptsmc.simulation._engine.streams import uniform_streams
from ptsmc.simulation.metrics import N_METRICS
from ptsmc.simulation.result import SimulationResult
from ptsmc.simulation.rows import Row
from ptsmc.simulation.steps import DEFAULT_DT, MAX_STATE, stable_step_limits

__all__ = [
    "precompile",
    "simulate",
    "simulate_arms",
    "check_arms",
    "ARM_FIELDS",
    "simulate_reference",
    "simulate_named",
    "write_csv",
    "CSV_COLUMNS",
    "MAX_STATE",
    "MAX_BATCH_BYTES",
    "estimate_batch_bytes",
    "BLOCK",
    "uniform_streams",
]

#: largest batch memory :func:`simulate` and :func:`simulate_arms` start without
#: ``allow_large=True`` [bytes] (estimated up front by :func:`estimate_batch_bytes`)
MAX_BATCH_BYTES = 4 * 1024**3
#: bytes per row besides the records: lane tables and metrics (about 1.1 kB peak, measured with
#: tracemalloc while packing the rows)
_ROW_BYTES = 1200
#: bytes per recorded sample of a row: the state (4 floats) and the torque (2 floats)
_RECORD_BYTES = 6 * 8
#: bytes per held noise sample of a noisy row (4 floats)
_NOISE_BYTES = 4 * 8






# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------




# --------------------------------------------------------------------------------------------
# Step-size limit
# --------------------------------------------------------------------------------------------











# --------------------------------------------------------------------------------------------
# The public simulator
# --------------------------------------------------------------------------------------------


def precompile(processes: int | None = None) -> float:
    """Compile the batch kernel into numba's cache (or load it from there).

    The first :func:`simulate` in a fresh environment compiles the kernel, every controller law and
    both gravity flags. The result is cached on disk, so this needs doing once per installation;
    ``precompile`` does it ahead, e.g. before a class, with the lane loops of the arm without and
    with gravity compiled in two processes (the test suite does the same in a background process
    as its workers start).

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


def estimate_batch_bytes(n_rows: int, n_steps: int, record_every: int = 0, noise_rows: int = 0,
                         noise_samples: int = 0) -> int:
    """Estimate the peak memory of a batch before it is packed: lane tables, records, noise.

    Parameters
    ----------
    n_rows : int
        Rows of the batch, >= 1.
    n_steps : int
        RK4 steps per row, >= 1.
    record_every : int
        Record every k-th step (0: no records), as for :func:`simulate`.
    noise_rows, noise_samples : int
        Rows with feedback noise, and held noise samples per such row.

    Returns
    -------
    int
        Bytes: ``n_rows`` x (1.2 kB + records x 48 B) + ``noise_rows`` x ``noise_samples`` x
        32 B. The rows themselves (the caller's objects) are not counted.
    """
    n_rows = integer(n_rows, "n_rows", 1)
    n_steps = integer(n_steps, "n_steps", 1)
    record_every = nonnegative_int(record_every, "record_every")
    n_rec = n_steps // record_every + 1 if record_every else 0
    return (n_rows * (_ROW_BYTES + n_rec * _RECORD_BYTES)
            + nonnegative_int(noise_rows, "noise_rows") * nonnegative_int(noise_samples,
                                                                          "noise_samples")
            * _NOISE_BYTES)


def _check_batch_size(n_rows: int, n_steps: int, record_every: int, noise_rows: int,
                      noise_samples: int, allow_large) -> None:
    """Refuse a batch estimated beyond :data:`MAX_BATCH_BYTES` unless ``allow_large``."""
    if not isinstance(allow_large, bool):
        raise InputTypeError(f"allow_large must be True or False, got {allow_large!r}")
    est = estimate_batch_bytes(n_rows, n_steps, record_every, noise_rows, noise_samples)
    if est > MAX_BATCH_BYTES and not allow_large:
        what = (f"{n_steps // record_every + 1:,} recorded samples each" if record_every
                else "metrics only")
        raise InputError(f"batch too large: {n_rows:,} rows x {n_steps:,} RK4 steps ({what}) need "
                         f"about {est / 2**30:.3g} GiB, more than the {MAX_BATCH_BYTES / 2**30:g} GiB "
                         f"allowed (record_every=0 keeps metrics only; fewer rows, or "
                         f"allow_large=True to run it anyway)")


def simulate(rows, *, duration: float | None = None, dt: float = DEFAULT_DT, seed: int = 0,
             q0=None, dq0=None, reference: Reference | None = None, record_every: int = 1,
             workers: int | None = None, on_failure: str = "raise",
             check_step: bool = True, allow_large: bool = False) -> SimulationResult:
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
        Initial angles [rad] / velocities [rad/s] for every row; default each scenario's. Checked
        against the packaged plausibility bounds (``bounds.toml``: |q0| <= 10 rad, |dq0| <= 100
        rad/s), as ``simulate --q0`` is.
    reference : Reference, optional
        Desired trajectory; default the rows' scenarios' (``Scenario.reference``, which must
        then agree).
    record_every : int
        Record every k-th step (1: all; 0: nothing, metrics only).
    workers : int, optional
        Threads for the blocks of rows (default :func:`ptsmc._util.validate.default_workers`: the cores
        numba sees). Results do not depend on it.
    on_failure : {"raise", "nan"}
        What an exploding or non-finite row does: raise :class:`SimulationError` naming the time
        and the row, or leave NaN metrics and state for that row (``result.failed``).
    check_step : bool
        Refuse a ``dt`` above a row's RK4 stability limit (True or False, nothing else).
    allow_large : bool
        Run a batch estimated beyond :data:`MAX_BATCH_BYTES` (4 GiB, :func:`estimate_batch_bytes`)
        anyway; otherwise it is refused before any memory is allocated.

    Returns
    -------
    SimulationResult

    Raises
    ------
    InputTypeError
        An argument of the wrong type (``rows``, ``reference``, ``check_step``, a number given as
        a string, ...).
    InputError
        A value out of range (the message names the argument): rows of different durations or
        transients without ``duration=``, a duration that is not a whole number of steps, ``dt``
        above the stability limit, too many steps, a batch too large.
    DataError
        ``q0`` or ``dq0`` outside the plausibility bounds.
    SimulationError
        A row exploded and ``on_failure="raise"``.
    """
    rows = _nonempty_list([rows] if isinstance(rows, Row) else rows, Row, "rows",
                          "a Row or a sequence of Row")
    if duration is None:
        durs = {r.scenario.duration for r in rows}
        if len(durs) > 1:
            raise InputError(f"rows have different durations {sorted(durs)}; pass duration=")
        duration = durs.pop()
    duration, dt, q0, dq0, seed, workers = _run_options(duration, dt, q0, dq0, seed, on_failure,
                                                        workers)
    reference = _batch_reference(rows) if reference is None else reference
    if not isinstance(reference, Reference):
        raise InputTypeError(f"reference must be a Reference, got {type(reference).__name__}")
    nonnegative_int(record_every, "record_every")
    if not isinstance(check_step, bool):
        raise InputTypeError(f"check_step must be True or False, got {check_step!r}")
    n_steps = _n_steps(duration, dt)
    noisy = [r.scenario for r in rows if r.scenario.noise_amplitude > 0]
    _check_batch_size(len(rows), n_steps, record_every, len(noisy),
                      max((int(duration / s.noise_hold) + 2 for s in noisy), default=0),
                      allow_large)
    if check_step:
        limits = stable_step_limits(rows)
        bad = np.flatnonzero(dt > limits)
        if bad.size:
            i = int(bad[0])
            raise InputError(f"dt = {dt:g} s is above the RK4 stability limit "
                             f"{limits[i]:.3g} s of row {i} ({rows[i].label})")
    transients = {r.scenario.transient for r in rows}
    if len(transients) > 1:
        raise InputError(f"rows have different metric transients {sorted(transients)} s; "
                         "simulate them in separate batches")
    transient = transients.pop()
    tables = pack_rows(rows, seed, duration, dt, q0, dq0, reference)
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
        raise InputError(f"dt must be <= duration ({duration} s), got {dt}")
    check_steps(duration, dt)
    q0 = None if q0 is None else pair(q0, "q0")
    dq0 = None if dq0 is None else pair(dq0, "dq0")
    check_plausible_overrides({"q0": q0, "dq0": dq0}, where="simulate()")  # the packaged bounds
    seed = nonnegative_int(seed, "seed")
    if not isinstance(on_failure, str) or on_failure not in ("raise", "nan"):
        raise InputError(f"on_failure must be 'raise' or 'nan', got {on_failure!r}")
    return duration, dt, q0, dq0, seed, check_workers(workers)


def _n_steps(duration: float, dt: float) -> int:
    """RK4 steps over ``duration``, which must be a whole number of steps ``dt``."""
    n_steps = int(round(duration / dt))
    if abs(n_steps * dt - duration) > 1e-9 * duration:
        raise InputError(f"duration ({duration} s) must be a whole number of steps dt = {dt} s")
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


def _arm_table(arms, name: str = "arms") -> np.ndarray:
    """Return ``arms`` as a float array of shape (A, 9), A >= 1; its values unchecked.

    A float64 array is not copied, so that a batch too large is refused before any copy.
    """
    try:
        a = number_array(arms, name)
    except InputTypeError:  # a string, a bool, None, a ragged list
        raise InputTypeError(f"{name} must be an array of numbers of shape (A, "
                             f"{len(ARM_FIELDS)}), got {type(arms).__name__}") from None
    if a.ndim != 2 or a.shape[1] != len(ARM_FIELDS) or a.shape[0] == 0:
        raise InputError(f"{name} must have shape (A, {len(ARM_FIELDS)}) with A >= 1 (columns "
                         f"{', '.join(ARM_FIELDS)}), got shape {a.shape}")
    return a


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
        Not numbers (a string, a bool, None, a ragged list).
    InputError
        Wrong shape, a value out of its range (the message names the arm, the field and the
        value), or an arm whose inertia matrix M(q) overflows or is not positive definite.
    """
    a = np.ascontiguousarray(_arm_table(arms, name))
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
                  on_failure: str = "raise", allow_large: bool = False) -> tuple[np.ndarray, np.ndarray]:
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
        As for :func:`simulate` (``duration`` default the scenario's; ``q0``, ``dq0`` checked
        against the packaged plausibility bounds).
    on_failure : {"raise", "nan"}
        As for :func:`simulate`.
    allow_large : bool
        As for :func:`simulate`.

    Returns
    -------
    metrics : ndarray, shape (A * C, 8, 2)
        Metric (order ``METRIC_NAMES``) per row and joint; NaN for failed rows.
    failed : ndarray of bool, shape (A * C,)

    Raises
    ------
    InputTypeError, InputError
        Bad arms (strings or bools: InputTypeError), controllers, scenario or noise streams;
        other arguments as :func:`simulate`.
    DataError
        ``q0`` or ``dq0`` outside the plausibility bounds.
    SimulationError
        A row exploded and ``on_failure="raise"``.
    """
    arms = _arm_table(arms)              # the shape; the values once the size is allowed
    if isinstance(controllers, Controller):
        raise InputTypeError("controllers must be a sequence of Controller, got Controller")
    ctrls = _nonempty_list(controllers, Controller, "controllers", "a sequence of Controller")
    instance(scenario, Scenario, "scenario")
    n_arms, nc = arms.shape[0], len(ctrls)
    if noise_streams is None:
        streams = np.zeros(n_arms, np.int64)
    else:
        s = np.asarray(noise_streams)
        what = f"noise_streams must be integers >= 0 of shape ({n_arms},)"
        if not np.issubdtype(s.dtype, np.integer):
            raise InputTypeError(f"{what}, got {s.dtype} of shape {s.shape}")
        if s.shape != (n_arms,):
            raise InputError(f"{what}, got {s.dtype} of shape {s.shape}")
        if s.size and int(s.min()) < 0:
            raise InputError(f"{what}, got {int(s.min())} for arm {int(s.argmin())}")
        streams = s.astype(np.int64)
    duration, dt, q0, dq0, seed, workers = _run_options(
        scenario.duration if duration is None else duration, dt, q0, dq0, seed, on_failure, workers)
    n_steps = _n_steps(duration, dt)
    n = n_arms * nc
    _check_batch_size(n, n_steps, 0, n if scenario.noise_amplitude > 0 else 0,
                      int(duration / scenario.noise_hold) + 2, allow_large)
    arms = check_arms(arms)
    ctrl_of = np.tile(np.arange(nc), n_arms)

    def label(i):
        return f"arm {i // nc}, {ctrls[i % nc].name}/{scenario.name}"

    tables = pack(np.repeat(arms, nc, axis=0), ctrls, ctrl_of, [scenario],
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
    :mod:`ptsmc.problem.scenario`).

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
        raise InputTypeError(f"row must be a Row, got {type(row).__name__}")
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
        The plant, gains and scenarios (:func:`ptsmc.problem.dataset.load_dataset`).
    controller, scenario : str
        Keys of ``data.controllers`` and ``data.scenarios``.
    duration, dt, q0, dq0, seed
        As for :func:`simulate` (``dt`` default :data:`DEFAULT_DT`).

    Returns
    -------
    SimulationResult
        One row: ``scenario.true_plant(data.plant)`` under the controller.

    Raises
    ------
    InputTypeError
        ``data`` is not a Dataset; other arguments as :func:`simulate`.
    InputError
        Unknown controller or scenario (the message lists the valid names).
    DataError
        ``q0`` or ``dq0`` outside the plausibility bounds of ``data``'s folder (its
        ``bounds.toml``, or the packaged one), as ``simulate --data DIR --q0`` checks them.
    """
    data = check_dataset(data)
    ctrl = data.controller(controller)
    sc = data.scenario(scenario)
    q0 = None if q0 is None else pair(q0, "q0")
    dq0 = None if dq0 is None else pair(dq0, "dq0")
    check_plausible_overrides({"q0": q0, "dq0": dq0}, data, where="simulate_named()")
    if q0 is not None or dq0 is not None:  # the start becomes the scenario's: checked just above
        sc = dataclasses.replace(sc, q0=sc.q0 if q0 is None else q0,
                                 dq0=sc.dq0 if dq0 is None else dq0)
    row = Row(sc.true_plant(data.plant), ctrl, sc)
    return simulate([row], duration=duration, dt=DEFAULT_DT if dt is None else dt, seed=seed)


#: the columns of a trajectory CSV (:func:`write_csv`)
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
    OutputError
        ``path`` is refused as the command line refuses ``--csv`` (checked before writing,
        :func:`ptsmc._util.atomic.check_target`): an empty name or NUL byte, a folder, a device
        or pipe, a read-only file, a dangling link or a link loop, a file of the installed ptsmc
        package or of its data package ``ptsmc.data`` (through symbolic or hard links). A
        result does not know which ``--data`` folder it came from: writing into your own data
        folder is not refused here.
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
