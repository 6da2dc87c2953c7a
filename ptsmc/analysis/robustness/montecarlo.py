r"""Monte Carlo robustness: many perturbed arms, every compared controller, metrics only.

The paper tests one +10 % perturbation (section 6, scenario 1). Here each *sample* is a plausible
arm: its parameters m1, m2, L1, L2, v1, v2, p1, p2 are drawn independently and uniformly within
``+-spread`` of Table 2,

.. math::  \theta_k = \bar\theta_k\,(1 + u_k), \qquad u_k \sim \mathcal U(-\mathrm{spread}, \mathrm{spread}),

and every chosen controller runs on it (the model-based ones, CTC and SMC, keep the *nominal*
Table 2 model, as in scenario 1). The default spread is the data's (``montecarlo.toml``, the
paper's 10 %, with its reason: :class:`ptsmc.problem.dataset.MonteCarloSettings`). The
scenario's own scaling (``mass_scale``, ``length_scale``) applies on top of the draw; for
``nominal`` it is 1.

Reproducibility
---------------
Sample ``i`` of seed ``s`` draws its parameters from
``Generator(PCG64(SeedSequence([s, i], spawn_key=(1,))))`` and uses the noise stream ``i``
(``SeedSequence([s, i])``, as :meth:`Scenario.noise` draws it); the distinct spawn key keeps
parameters and noise independent. So a sample is a pure function of ``(seed, i)``, and a *chunk*
of samples ``[start, stop)`` is a pure function of ``(seed, start, stop)`` (:func:`run_chunk`).
Each batch row is integrated independently by the compiled kernel, so results are bit-identical
whatever the chunk size and the number of worker threads.

Speed
-----
A chunk builds no Python object per sample: the streams are seeded vectorised
(:mod:`ptsmc.simulation._engine.streams`, numpy's numbers bit for bit), the perturbed arms are one
array and :func:`ptsmc.simulation.simulate.simulate_arms` packs them into the kernel's lane
tables directly. The result equals that of a Plant and a Row per (sample, controller) through
:func:`~ptsmc.simulation.simulate.simulate`, bit for bit (``tests/test_montecarlo.py``). The
nominal plant's gravity is kept by every perturbed arm (the environment, not a drawn parameter).

Memory
------
Rows are simulated ``chunk`` samples at a time with ``record_every=0``: no trajectory is stored,
the metrics accumulate while the batch steps, and per chunk only the lane tables and (noise
scenario) the held noise, shape (chunk, n_hold, 4), are alive.

Scale-out
---------
Chunks can be mapped by any engine (Dask, multiprocessing, a batch queue); concatenating their
results in ``start`` order with :meth:`MonteCarloResult.concat` gives the same arrays as one
:func:`monte_carlo` call.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import itertools
import math
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ptsmc._util.csvfile import write_csv_columns
from ptsmc._util.validate import (
    check_steps,
    default_workers,
    finite_float,
    instance,
    integer,
    positive_float,
)
from ptsmc._util.validate import workers as _workers
from ptsmc.analysis.robustness.arguments import controller_names, scenario_of
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import COMPARED
from ptsmc.problem.dataset import Dataset, check_dataset, data_folder_inputs
from ptsmc.problem.plant import PLANT_FIELDS as PARAM_NAMES
from ptsmc.problem.plant import PLANT_UNITS as PARAM_UNITS
from ptsmc.problem.plant import Plant
from ptsmc.problem.scenario import Scenario
from ptsmc.simulation.floattext import float_rows
from ptsmc.simulation.metrics import METRIC_NAMES, METRIC_UNITS, MetricTable, select_joint
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import BLOCK, MAX_BATCH_BYTES, simulate_arms, uniform_streams
from ptsmc.simulation.steps import DEFAULT_DT, stable_step_limits

__all__ = [
    "COMPARED",
    "PARAM_NAMES",
    "PARAM_UNITS",
    "MonteCarloResult",
    "monte_carlo",
    "run_chunk",
    "draw_parameters",
    "write_csv",
    "monte_carlo_csv",
    "StreamSummary",
    "DEFAULT_CHUNK",
]

#: default number of samples per simulated chunk (bounds the memory; see module docstring): a
#: multiple of the kernel's block of lanes, so each law's rows of a chunk fill whole blocks (1000
#: samples padded 24 lanes per law, 2.4 % of the work); results do not depend on it
DEFAULT_CHUNK = 32 * BLOCK

#: run-size estimates: assumed throughput [trajectory-steps/s per worker thread]. Measured with
#: the four compared laws on the project's 2-core machine: 2e6 (loaded) to 1e7 (proposed law
#: alone, idle; ``benchmarks/bench_montecarlo.py``); the estimate takes a middle value.
EST_STEPS_PER_SECOND = 4e6
#: run-size estimates: bytes per (sample, controller) row: the result's arrays (about 240 B)
#: plus the CSV columns as Python objects while writing (about 1.1 kB), measured with tracemalloc
EST_BYTES_PER_ROW = 1500
#: largest run :func:`monte_carlo` starts without ``allow_large=True`` (``--allow-large``)
MAX_RUN_SECONDS = 3600.0
#: largest result :func:`monte_carlo` holds in memory without ``allow_large=True``
MAX_RUN_BYTES = MAX_BATCH_BYTES
#: spawn key of the parameter generator (the noise generator has none): keeps them independent
_PARAM_SPAWN_KEY = (1,)


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------


def _spread(value, data: Dataset | None = None) -> float:
    """Return a relative half-width in [0, 1); None: the data's (``montecarlo.toml``)."""
    if value is None and data is not None:
        return check_dataset(data).montecarlo.spread
    s = finite_float(value, "spread")
    if not 0.0 <= s < 1.0:
        raise InputError(f"spread must be in [0, 1), got {s}")
    return s


def _plant(nominal, name: str = "nominal") -> Plant:
    instance(nominal, Plant, f"{name}")
    return nominal


# --------------------------------------------------------------------------------------------
# Draws
# --------------------------------------------------------------------------------------------


def draw_parameters(seed: int, start: int, stop: int, spread: float, nominal: Plant) -> np.ndarray:
    """Plant parameters of samples ``start .. stop-1``, uniform within +-spread of the nominal.

    Parameters
    ----------
    seed : int
        Monte Carlo seed, >= 0.
    start, stop : int
        Sample index range, 0 <= start < stop.
    spread : float
        Relative half-width, 0 <= spread < 1: ``theta = nominal * (1 + u)``, u ~ U(-spread, spread).
    nominal : Plant
        Centre of the box (``load_dataset().plant``: Table 2).

    Returns
    -------
    ndarray, shape (stop - start, 8)
        Columns :data:`PARAM_NAMES <ptsmc.problem.plant.PLANT_FIELDS>` (m1, m2, L1, L2, v1, v2, p1,
        p2) in :data:`PARAM_UNITS <ptsmc.problem.plant.PLANT_UNITS>`.
        Row ``i - start`` depends on ``(seed, i)`` only.
    """
    seed = integer(seed, "seed", 0)
    start = integer(start, "start", 0)
    stop = integer(stop, "stop", start + 1)
    spread = _spread(spread)
    centre = _plant(nominal).as_array()
    # one SeedSequence([seed, i], spawn_key=(1,)) per sample, seeded vectorised (the engine's
    # streams, ptsmc.simulation.simulate.uniform_streams)
    u = uniform_streams(seed, np.arange(start, stop), -spread, spread, (len(PARAM_NAMES),),
                        spawn_key=_PARAM_SPAWN_KEY)
    return centre * (1.0 + u)


def _true_arms(scenario: Scenario, nominal: Plant, params: np.ndarray) -> np.ndarray:
    """Return the real arms of drawn samples: ``scenario.true_plant(Plant(*p, gravity=g))`` packed.

    Vectorised: masses x ``mass_scale``, lengths x ``length_scale``, the nominal plant's gravity
    (the environment, not a drawn parameter). The first sample is checked against
    :meth:`Scenario.true_plant` itself, which builds every arm should the two ever differ.
    """
    g = nominal.gravity
    arms = np.empty((params.shape[0], len(PARAM_NAMES) + 1))
    arms[:, :-1] = params
    arms[:, -1] = g
    arms[:, 0:2] *= scenario.mass_scale
    arms[:, 2:4] *= scenario.length_scale
    if not np.array_equal(arms[0], scenario.true_plant(Plant(*params[0], gravity=g)).packed()):
        arms = np.array([scenario.true_plant(Plant(*p, gravity=g)).packed() for p in params])
    return arms


# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MonteCarloResult(MetricTable):
    """Metrics of a Monte Carlo run: one row per (sample, controller), sample-major.

    Attributes
    ----------
    seed : int
    spread : float
    scenario : str
    controllers : tuple of str
        Controller names, in the order each sample's rows follow.
    sample : ndarray of int, shape (R,)
        Sample index of each row (R = samples x len(controllers)).
    controller : ndarray of str, shape (R,)
    params : ndarray, shape (R, 8)
        The drawn plant parameters (:data:`PARAM_NAMES <ptsmc.problem.plant.PLANT_FIELDS>`, before
        the scenario's own scaling).
    metrics : ndarray, shape (R, 8, 2)
        Metric (order :data:`ptsmc.simulation.metrics.METRIC_NAMES`) per joint; NaN for failed
        rows (read by ``metric`` and ``worse_joint``,
        :class:`~ptsmc.simulation.metrics.MetricTable`).
    failed : ndarray of bool, shape (R,)
        Rows whose state exploded (left as NaN metrics).
    dt, duration : float
        RK4 step and simulated time of every row [s].
    elapsed : float
        Wall time of the simulation [s] (not compared by ``==``).
    """

    seed: int
    spread: float
    scenario: str
    controllers: tuple
    sample: np.ndarray
    controller: np.ndarray
    params: np.ndarray
    metrics: np.ndarray
    failed: np.ndarray
    dt: float
    duration: float
    elapsed: float = field(default=0.0, compare=False)

    @property
    def n_samples(self) -> int:
        """Number of distinct samples (perturbed arms) in the result."""
        return len(np.unique(self.sample))

    def __len__(self) -> int:
        return len(self.sample)

    def select(self, controller: str) -> np.ndarray:
        """Return the boolean mask of the rows of one controller.

        Parameters
        ----------
        controller : str
            A controller of the run.

        Returns
        -------
        ndarray of bool, shape (R,)
        """
        if not isinstance(controller, str) or controller not in self.controllers:
            raise InputError(f"controller {controller!r} not in this result; "
                             f"choose from {', '.join(self.controllers)}")
        return self.controller == controller

    def metric(self, name: str, controller: str | None = None, joint: int | None = None):
        """Return one metric of every row (or of one controller's rows, or one joint).

        Parameters
        ----------
        name : str
            One of :data:`METRIC_NAMES`.
        controller : str, optional
            Only this controller's rows.
        joint : {1, 2}, optional
            Only this joint.

        Returns
        -------
        ndarray, shape (R, 2), (S, 2), (R,) or (S,)

        Raises
        ------
        InputError
            Unknown metric, controller or joint.
        """
        m = super().metric(name, joint)
        return m if controller is None else m[self.select(controller)]

    def worse_joint(self, name: str, controller: str | None = None) -> np.ndarray:
        """Return one metric of the worse of the two joints, of every row or one controller's.

        Parameters
        ----------
        name : str
            One of :data:`METRIC_NAMES`.
        controller : str, optional
            Only this controller's rows.

        Returns
        -------
        ndarray, shape (R,) or (S,)

        Raises
        ------
        InputError
            Unknown metric or controller.
        """
        v = super().worse_joint(name)
        return v if controller is None else v[self.select(controller)]

    def param(self, name: str, controller: str | None = None) -> np.ndarray:
        """Return one drawn parameter (m1 .. p2) of every row, or of one controller's rows.

        Parameters
        ----------
        name : str
            One of :data:`PARAM_NAMES <ptsmc.problem.plant.PLANT_FIELDS>`.
        controller : str, optional
            Only this controller's rows.

        Returns
        -------
        ndarray, shape (R,) or (S,)
            In :data:`PARAM_UNITS <ptsmc.problem.plant.PLANT_UNITS>`.
        """
        if name not in PARAM_NAMES:
            raise InputError(f"unknown parameter {name!r}; choose one of {', '.join(PARAM_NAMES)}")
        v = self.params[:, PARAM_NAMES.index(name)]
        return v if controller is None else v[self.select(controller)]

    def worst(self, metric: str = "rms", controller: str = "proposed", joint: int | None = None,
              n: int = 5) -> np.ndarray:
        """Return the row indices of the ``n`` worst rows of one controller.

        Worst: largest metric (max over joints unless ``joint`` is given), failed rows first.

        Parameters
        ----------
        metric : str
            One of :data:`METRIC_NAMES`.
        controller : str
            A controller of the run.
        joint : {1, 2}, optional
            One joint instead of the max over both.
        n : int
            How many, >= 1.

        Returns
        -------
        ndarray of int
            Indices into the result's rows, worst first.
        """
        idx = np.flatnonzero(self.select(controller))
        score = select_joint(self.metric(metric)[idx], joint)
        score = np.where(np.isnan(score), np.inf, score)
        order = np.argsort(-score, kind="stable")
        return idx[order[:integer(n, "n", 1)]]

    def columns(self) -> dict[str, np.ndarray]:
        """Flatten into columns: sample, controller, scenario, parameters, metrics, failed.

        Returns
        -------
        dict of str to ndarray
            Metrics as ``<metric>_<joint>`` (e.g. ``rms_1``), one value per row.
        """
        cols = {"sample": self.sample, "controller": self.controller,
                "scenario": np.full(len(self), self.scenario)}
        for k, p in enumerate(PARAM_NAMES):
            cols[p] = self.params[:, k]
        for k, m in enumerate(METRIC_NAMES):
            for j in range(2):
                cols[f"{m}_{j + 1}"] = self.metrics[:, k, j]
        cols["failed"] = self.failed.astype(int)
        return cols

    @classmethod
    def concat(cls, parts: Sequence[MonteCarloResult]) -> MonteCarloResult:
        """Join chunk results of one run into one result, in sample order.

        Parameters
        ----------
        parts : sequence of MonteCarloResult
            Chunks of one run (same seed, spread, scenario, controllers, dt, duration) covering
            consecutive sample ranges, in any order.

        Returns
        -------
        MonteCarloResult

        Raises
        ------
        InputTypeError
            ``parts`` is not a sequence of MonteCarloResult.
        InputError
            ``parts`` is empty, the parts come from different runs, or their sample ranges
            overlap or leave a gap.
        """
        if isinstance(parts, MonteCarloResult | str) or not isinstance(parts, Iterable):
            raise InputTypeError(f"parts must be a sequence of MonteCarloResult, got "
                                 f"{type(parts).__name__}")
        parts = list(parts)
        bad = [type(p).__name__ for p in parts if not isinstance(p, MonteCarloResult)]
        if bad:
            raise InputTypeError(f"parts must all be MonteCarloResult, got {', '.join(bad)}")
        parts = sorted((p for p in parts if len(p)), key=lambda r: int(r.sample[0]))
        if not parts:
            raise InputError("parts must contain at least one non-empty MonteCarloResult")
        for prev, nxt in itertools.pairwise(parts):
            end, start = int(prev.sample[-1]), int(nxt.sample[0])
            if start != end + 1:
                raise InputError(f"parts must cover consecutive sample ranges: a part starting "
                                 f"at sample {start} follows one ending at sample {end} "
                                 f"({'overlap' if start <= end else 'gap'})")
        a = parts[0]
        for b in parts[1:]:
            if (b.seed, b.spread, b.scenario, b.controllers, b.dt, b.duration) != \
                    (a.seed, a.spread, a.scenario, a.controllers, a.dt, a.duration):
                raise InputError("parts come from different runs (seed, spread, scenario, "
                                 "controllers, dt or duration differ)")
        cat = np.concatenate
        return cls(seed=a.seed, spread=a.spread, scenario=a.scenario, controllers=a.controllers,
                   sample=cat([p.sample for p in parts]),
                   controller=cat([p.controller for p in parts]),
                   params=cat([p.params for p in parts]), metrics=cat([p.metrics for p in parts]),
                   failed=cat([p.failed for p in parts]), dt=a.dt, duration=a.duration,
                   elapsed=sum(p.elapsed for p in parts))

    def summary(self, metrics=("rms", "peak_tau", "chattering")) -> str:
        """Tabulate the median and 95th percentile per controller (max over joints), 3 digits.

        Each column header names the metric, its unit and the percentile.

        Parameters
        ----------
        metrics : sequence of str
            Names of :data:`METRIC_NAMES`.

        Returns
        -------
        str
        """
        units = dict(zip(METRIC_NAMES, METRIC_UNITS, strict=True))
        width = max(14, *(len(f"{m} p50 [{units[m]}]") for m in metrics))
        head = f"{'controller':<10} {'failed':>6} " + " ".join(
            f"{f'{m} p50 [{units[m]}]':>{width}} {f'{m} p95 [{units[m]}]':>{width}}"
            for m in metrics)
        lines = [head, "-" * len(head)]
        for c in self.controllers:
            sel = self.select(c)
            cells = []
            for m in metrics:
                v = self.worse_joint(m, c)
                v = v[np.isfinite(v)]
                p50, p95 = (np.percentile(v, [50, 95]) if v.size else (math.nan, math.nan))
                cells.append(f"{p50:>{width}.3g} {p95:>{width}.3g}")
            lines.append(f"{c:<10} {int(self.failed[sel].sum()):>6} " + " ".join(cells))
        return "\n".join(lines)

    def __eq__(self, other):  # arrays compared bit for bit (NaN equal to NaN)
        if not isinstance(other, MonteCarloResult):
            return NotImplemented
        return ((self.seed, self.spread, self.scenario, self.controllers, self.dt, self.duration)
                == (other.seed, other.spread, other.scenario, other.controllers, other.dt,
                    other.duration)
                and all(np.array_equal(getattr(self, k), getattr(other, k), equal_nan=k in
                                       ("params", "metrics"))
                        for k in ("sample", "controller", "params", "metrics", "failed")))

    __hash__ = None


# --------------------------------------------------------------------------------------------
# Running
# --------------------------------------------------------------------------------------------


def _check_step(centre: Plant, spread: float, ctrls, scenario: Scenario, dt: float) -> None:
    """RK4 stability at dt for the corners of the (m1, m2, L1, L2) box, lowest friction.

    The linearised stiffness grows as the inertia falls; the corners bracket it (exact where M
    is monotone in the parameters). A row that still blows up is reported as failed (NaN).
    """
    lo, hi = 1.0 - spread, 1.0 + spread
    rows = []
    for bits in range(16):
        f = [hi if bits >> k & 1 else lo for k in range(4)]
        p = Plant(m1=centre.m1 * f[0], m2=centre.m2 * f[1], L1=centre.L1 * f[2],
                  L2=centre.L2 * f[3], v1=centre.v1 * lo, v2=centre.v2 * lo,
                  p1=centre.p1 * lo, p2=centre.p2 * lo, gravity=centre.gravity)
        rows += [Row(scenario.true_plant(p), c, scenario) for c in ctrls]
    limits = stable_step_limits(rows)
    for r, lim in zip(rows, limits, strict=True):
        if dt > lim:
            raise InputError(f"dt = {dt:g} s is above the RK4 stability limit {lim:.3g} s of "
                             f"{r.controller.name} at a corner of spread {spread:g}; lower dt or spread")


def _setup(seed, spread, controllers, scenario, workers, dt, duration, data):
    data = check_dataset(data)
    seed = integer(seed, "seed", 0)
    spread = _spread(spread, data)
    names = controller_names(controllers)
    sc = scenario_of(scenario, data)
    workers = _workers(workers)
    dt = positive_float(dt, "dt")
    duration = sc.duration if duration is None else positive_float(duration, "duration")
    check_steps(duration, dt)
    return seed, spread, names, sc, workers, dt, duration


def run_chunk(seed: int, start: int, stop: int, *, data: Dataset, spread: float | None = None,
              controllers: Sequence[str] | str = COMPARED, scenario: str | Scenario = "nominal",
              workers: int | None = None, dt: float = DEFAULT_DT, duration: float | None = None,
              check_step: bool = True) -> MonteCarloResult:
    """Run samples ``start .. stop-1`` of a Monte Carlo run: a pure function of its arguments.

    Parameters are those of :func:`monte_carlo`; ``start``/``stop`` (0 <= start < stop) select
    the samples. Mapping this over disjoint ranges (any engine: Dask, multiprocessing) and joining
    with :meth:`MonteCarloResult.concat` gives the result of one :func:`monte_carlo` call, bit for
    bit.

    Parameters
    ----------
    seed : int
        Run seed, >= 0.
    start, stop : int
        Sample range, 0 <= start < stop.
    data, spread, controllers, scenario, workers, dt, duration
        As for :func:`monte_carlo`.
    check_step : bool
        Check RK4 stability at the corners of the parameter box first.

    Returns
    -------
    MonteCarloResult
    """
    seed, spread, names, sc, workers, dt, duration = _setup(seed, spread, controllers, scenario,
                                                            workers, dt, duration, data)
    start = integer(start, "start", 0)
    stop = integer(stop, "stop", start + 1)
    nominal = data.plant
    table = data.controllers
    ctrls = [table[n] for n in names]
    if check_step:
        _check_step(nominal, spread, ctrls, sc, dt)
    params = draw_parameters(seed, start, stop, spread, nominal)
    arms = _true_arms(sc, nominal, params)
    t0 = time.perf_counter()
    metrics, failed = simulate_arms(arms, ctrls, sc, noise_streams=np.arange(start, stop),
                                    duration=duration, dt=dt, seed=seed, workers=workers,
                                    on_failure="nan")
    elapsed = time.perf_counter() - t0
    nc = len(names)
    return MonteCarloResult(
        seed=seed, spread=spread, scenario=sc.name, controllers=names,
        sample=np.repeat(np.arange(start, stop), nc),
        controller=np.tile(np.array(names), stop - start),
        params=np.repeat(params, nc, axis=0), metrics=metrics, failed=failed,
        dt=dt, duration=duration, elapsed=elapsed)


@dataclass(frozen=True)
class RunEstimate:
    """Estimated size of a Monte Carlo run (see :func:`estimate_run`).

    Attributes
    ----------
    rows : int
        Closed loops (samples x controllers).
    steps : int
        RK4 steps per closed loop.
    seconds : float
        Estimated wall time [s] at :data:`EST_STEPS_PER_SECOND` per worker.
    bytes : float
        Estimated peak memory [B] at :data:`EST_BYTES_PER_ROW`.
    workers : int
    """

    rows: int
    steps: int
    seconds: float
    bytes: float
    workers: int

    @property
    def too_large(self) -> bool:
        """Beyond :data:`MAX_RUN_SECONDS` or :data:`MAX_RUN_BYTES`."""
        return self.seconds > MAX_RUN_SECONDS or self.bytes > MAX_RUN_BYTES

    def describe(self) -> str:
        """One line: rows, steps, estimated time and memory."""
        return (f"{self.rows:,} closed loops x {self.steps:,} RK4 steps: estimated "
                f"{_duration_text(self.seconds)} on {self.workers} worker(s) and "
                f"{_bytes_text(self.bytes)} of memory")


def _duration_text(s: float) -> str:
    if s < 120:
        return f"{s:.2g} s"
    if s < 3600:
        return f"{s / 60:.3g} min"
    if s < 3 * 86400:
        return f"{s / 3600:.3g} h"
    return f"{s / 86400:.3g} days"


def _bytes_text(b: float) -> str:
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b / 2**10:.3g} KiB"


def estimate_run(samples: int, n_controllers: int, duration: float, dt: float,
                 workers: int | None = None, *, chunk: int | None = None) -> RunEstimate:
    """Estimate the wall time and memory of :func:`monte_carlo` before running it.

    Parameters
    ----------
    samples, n_controllers : int
        Samples (>= 1) and controllers per sample (>= 1).
    duration, dt : float
        Simulated time and RK4 step [s], > 0.
    workers : int, optional
        Worker threads (default: the CPUs this process may use).
    chunk : int, optional
        Samples per chunk when the rows are streamed to a file chunk by chunk
        (:func:`monte_carlo_csv`): the memory then holds one chunk. Default: everything in
        memory (:func:`monte_carlo`).

    Returns
    -------
    RunEstimate
        A rough estimate (within a factor of a few): the throughput depends on the machine,
        the laws and the load; memory grows linearly with the rows.
    """
    samples = integer(samples, "samples", 1)
    n_controllers = integer(n_controllers, "n_controllers", 1)
    duration = positive_float(duration, "duration")
    dt = positive_float(dt, "dt")
    w = default_workers() if workers is None else _workers(workers)
    rows = samples * n_controllers
    held = rows if chunk is None else min(samples, integer(chunk, "chunk", 1)) * n_controllers
    steps = int(math.ceil(duration / dt - 1e-9))
    return RunEstimate(rows=rows, steps=steps,
                       seconds=rows * steps / (EST_STEPS_PER_SECOND * w),
                       bytes=float(held) * EST_BYTES_PER_ROW, workers=w)


def check_run_size(estimate: RunEstimate, allow_large: bool = False,
                   flag: str = "allow_large=True, --allow-large on the command line,") -> None:
    """Refuse a run beyond :data:`MAX_RUN_SECONDS` or :data:`MAX_RUN_BYTES` unless allowed.

    Raises
    ------
    InputError
        The estimate exceeds a bound and ``allow_large`` is False; the message gives the
        estimate, the bounds and ``flag`` (how to ask for it anyway).
    """
    from ptsmc.errors import InputError

    if estimate.too_large and not allow_large:
        raise InputError(f"run too large: {estimate.describe()}; the limit is "
                         f"{_duration_text(MAX_RUN_SECONDS)} and {_bytes_text(MAX_RUN_BYTES)} "
                         f"(pass {flag} to run it anyway, or lower the samples)")


def _progress_enabled(progress) -> bool:
    if progress is not None and not isinstance(progress, bool | np.bool_):
        raise InputTypeError(f"progress must be True, False or None, got {progress!r}")
    if progress is None:
        return sys.stderr.isatty()
    return bool(progress) and sys.stderr.isatty()


class _NoBar:
    """What :func:`_progress_bar` gives when nothing is shown: a bar whose updates do nothing."""

    def update(self, n: int) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> bool:
        return False


def _progress_bar(samples: int, name: str, progress):
    """Return a tqdm bar on stderr over ``samples`` when progress is shown, else a :class:`_NoBar`.

    Progress is shown as :func:`_progress_enabled` says; without it tqdm is not imported, so a
    run without a terminal starts sooner.
    """
    if not _progress_enabled(progress):
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=samples, unit="sample", desc=f"monte carlo ({name})", file=sys.stderr)


def monte_carlo(samples: int, seed: int = 0, spread: float | None = None, *, data: Dataset,
                controllers: Sequence[str] | str = COMPARED, scenario: str | Scenario = "nominal",
                workers: int | None = None, chunk: int = DEFAULT_CHUNK, progress: bool | None = None,
                dt: float = DEFAULT_DT, duration: float | None = None,
                allow_large: bool = False) -> MonteCarloResult:
    """Run every chosen controller on ``samples`` randomly perturbed arms (metrics only).

    Parameters
    ----------
    samples : int
        Number of arms, >= 1.
    data : Dataset
        Nominal plant, gains and scenarios (:func:`ptsmc.problem.dataset.load_dataset`).
    seed : int
        Seed, >= 0: sample i depends on (seed, i) only (see the module docstring).
    spread : float, optional
        Each of m1, m2, L1, L2, v1, v2, p1, p2 is drawn uniformly within +-spread (relative) of
        ``data.plant``; 0 <= spread < 1. Default the data's (``data.montecarlo.spread``, from
        ``montecarlo.toml``: the paper's 10 %).
    controllers : sequence of str or comma-separated str
        Names from ``CONTROLLER_NAMES``; gains from ``data``. Default the four compared.
    scenario : str or Scenario
        A scenario of ``data`` by name, or a Scenario.
    workers : int, optional
        Threads of the compiled kernel, >= 1 (default all cores). Results do not depend on it.
    chunk : int
        Samples simulated per batch, >= 1 (bounds the memory). Results do not depend on it.
    progress : bool, optional
        tqdm bar on stderr; shown only when stderr is a terminal (None: whenever it is).
    dt, duration : float
        RK4 step [s] and simulated time [s] (default the scenario's, 5 s).
    allow_large : bool
        Run even if :func:`estimate_run` exceeds :data:`MAX_RUN_SECONDS` (1 h) or
        :data:`MAX_RUN_BYTES` (4 GiB); otherwise such a run is refused before it starts.

    Returns
    -------
    MonteCarloResult
        ``samples x len(controllers)`` rows, sample-major.

    Raises
    ------
    InputTypeError
        An argument of the wrong type (``data`` not a Dataset, a number given as a string, ...).
    InputError
        samples <= 0, spread outside [0, 1), unknown controllers or scenario, workers <= 0,
        chunk <= 0, dt above the RK4 stability limit of a corner of the parameter box, or a run
        estimated beyond the size bounds without ``allow_large``.
    """
    samples = integer(samples, "samples", 1)
    chunk = integer(chunk, "chunk", 1)
    seed, spread, names, sc, workers, dt, duration = _setup(seed, spread, controllers, scenario,
                                                            workers, dt, duration, data)
    if not isinstance(allow_large, bool):
        raise InputTypeError(f"allow_large must be True or False, got {allow_large!r}")
    est = estimate_run(samples, len(names), duration, dt, workers)
    check_run_size(est, allow_large)
    if _progress_enabled(progress):
        print(f"monte carlo: {est.describe()}", file=sys.stderr)
    nominal = data.plant
    table = data.controllers
    _check_step(nominal, spread, [table[n] for n in names], sc, dt)
    parts = []
    with _progress_bar(samples, sc.name, progress) as bar:
        for start in range(0, samples, chunk):
            stop = min(samples, start + chunk)
            parts.append(run_chunk(seed, start, stop, data=data, spread=spread, controllers=names,
                                   scenario=sc, workers=workers, dt=dt, duration=duration,
                                   check_step=False))
            bar.update(stop - start)
    return MonteCarloResult.concat(parts)


def write_csv(result: MonteCarloResult, path) -> Path:
    """Write one line per (sample, controller): :meth:`MonteCarloResult.columns`.

    Floats are written as ``repr`` writes them (the shortest decimal that reads back to the same
    double: :func:`ptsmc.simulation.floattext.float_rows`), so equal results give byte-identical
    files. ``path`` is a file name (written atomically with
    :func:`ptsmc._util.atomic.atomic_write`, parent folders created) or an open text file
    (``sys.stdout``).

    Parameters
    ----------
    result : MonteCarloResult
        A run.
    path : str, path-like or text file
        The CSV file, or an open text file.

    Returns
    -------
    pathlib.Path or the file object
    """
    if not isinstance(result, MonteCarloResult):
        raise InputTypeError(f"result must be a MonteCarloResult, got {type(result).__name__}")
    cols = result.columns()
    return write_csv_columns(path if hasattr(path, "write") else Path(path), list(cols),
                             [list(cols.values())], float_rows)


@dataclass
class StreamSummary:
    """Per-controller statistics accumulated chunk by chunk (no row is kept).

    For each controller: rows, failed rows, and for each metric of ``metrics`` the mean and the
    maximum of the larger of the two joints' values over the rows where it is finite (NaN when
    there is none: failed rows, or a metric "after the transient" of a run shorter than it).
    """

    controllers: tuple
    metrics: tuple = ("rms", "peak_tau", "chattering")
    rows: dict = field(default_factory=dict)
    failed: dict = field(default_factory=dict)
    total: dict = field(default_factory=dict)
    count: dict = field(default_factory=dict)
    peak: dict = field(default_factory=dict)
    elapsed: float = 0.0

    def add(self, part: MonteCarloResult) -> None:
        """Fold one chunk's result in.

        Parameters
        ----------
        part : MonteCarloResult
            One chunk of the run.
        """
        self.elapsed += part.elapsed
        for c in self.controllers:
            sel = part.select(c)
            self.rows[c] = self.rows.get(c, 0) + int(sel.sum())
            self.failed[c] = self.failed.get(c, 0) + int(part.failed[sel].sum())
            for m in self.metrics:
                v = part.worse_joint(m, c)
                v = v[np.isfinite(v)]
                self.total[c, m] = self.total.get((c, m), 0.0) + float(v.sum())
                self.count[c, m] = self.count.get((c, m), 0) + int(v.size)
                if v.size:
                    self.peak[c, m] = max(self.peak.get((c, m), -math.inf), float(v.max()))

    def format(self) -> str:
        """Mean and maximum per controller (max over joints), 3 significant digits.

        Returns
        -------
        str
        """
        head = f"{'controller':<10} {'failed':>6} " + " ".join(
            f"{m + ' mean':>15} {m + ' max':>14}" for m in self.metrics)
        lines = [head, "-" * len(head)]
        for c in self.controllers:
            cells = []
            for m in self.metrics:
                n = self.count.get((c, m), 0)
                mean = self.total.get((c, m), 0.0) / n if n else math.nan
                cells.append(f"{mean:>15.3g} {self.peak.get((c, m), math.nan):>14.3g}")
            lines.append(f"{c:<10} {self.failed.get(c, 0):>6} " + " ".join(cells))
        return "\n".join(lines)


def monte_carlo_csv(path, samples: int, seed: int = 0, spread: float | None = None, *,
                    data: Dataset,
                    controllers: Sequence[str] | str = COMPARED,
                    scenario: str | Scenario = "nominal", workers: int | None = None,
                    chunk: int | None = None, progress: bool | None = None,
                    dt: float = DEFAULT_DT, duration: float | None = None,
                    scheduler: str | None = None, client=None,
                    connect_timeout: float | None = None,
                    allow_large: bool = False) -> StreamSummary:
    """:func:`monte_carlo` streamed to a CSV file chunk by chunk, here or on a Dask cluster.

    The file is the one :func:`write_csv` writes for ``monte_carlo(samples, seed, ...)``, byte for
    byte, whatever the chunking, the worker count or where the chunks ran (the same writer,
    :func:`ptsmc._util.csvfile.write_csv_columns`, fed chunk by chunk). Chunks are written in
    sample order as they become available, each by a background thread while the next one is
    simulated, so the memory does not grow with ``samples`` and the formatting is not added to
    the simulation's time; the file appears (atomically) only when every chunk is written: an
    interrupt or a failure leaves the previous file, or none.

    Parameters
    ----------
    path : str or path-like or text file
        Output CSV file (or an open text file such as ``sys.stdout``, written as it goes). A
        file is checked before any work as the command line checks ``--csv``
        (:func:`ptsmc._util.atomic.check_target`): never a file of ``data``'s folder, of the
        data package or of the installed package, a folder, a device or a link loop.
    samples, seed, spread, data, controllers, scenario, dt, duration
        As for :func:`monte_carlo`.
    workers : int, optional
        Here: the compiled kernel's threads. With ``scheduler="local"``: the number of worker
        processes. Refused with a remote scheduler or ``client`` (whose workers are whatever
        joined it).
    chunk : int, optional
        Samples per chunk. Default: ``DEFAULT_CHUNK`` here; on Dask, planned from ``samples``
        and the cluster's workers (:func:`ptsmc.analysis.robustness.distributed.plan_chunks`).
    progress : bool, optional
        tqdm bar on stderr following the completed chunks (shown only on a terminal).
    scheduler : str, optional
        None: run here. ``"local"``: a Dask LocalCluster on this machine. Otherwise the address
        of a Dask scheduler (``tcp://host:8786``). Dask is imported only in the last two cases.
    client : distributed.Client, optional
        An already connected Dask client (instead of ``scheduler``).
    connect_timeout : float, optional
        Seconds the whole connection to ``scheduler`` may take, handshake included (default
        :data:`ptsmc.analysis.robustness.distributed.CONNECT_TIMEOUT`, 10 s); refused without
        ``scheduler``.
    allow_large : bool
        Run here (or on ``scheduler="local"``) even if :func:`estimate_run` exceeds
        :data:`MAX_RUN_SECONDS`; otherwise such a run is refused before it starts. The memory
        holds one chunk. On a remote cluster its size decides, and no bound is applied.

    Returns
    -------
    StreamSummary
        Rows, failures, mean and maximum of the summary metrics per controller.

    Raises
    ------
    InputTypeError, InputError
        As :func:`monte_carlo`; ``connect_timeout`` without ``scheduler``, ``workers`` with a
        remote scheduler or a client.
    OutputError
        ``path`` refused (before any work).
    ptsmc.analysis.robustness.distributed.SchedulerError
        The scheduler cannot be reached or is not a Dask scheduler (before any work), or a chunk
        failed on the cluster.
    """
    from ptsmc._util.atomic import check_target

    samples = integer(samples, "samples", 1)
    if chunk is not None:
        chunk = integer(chunk, "chunk", 1)
    seed, spread, names, sc, workers, dt, duration = _setup(seed, spread, controllers, scenario,
                                                            workers, dt, duration, data)
    from ptsmc.analysis.robustness import distributed as dist

    if connect_timeout is not None and scheduler is None:
        raise InputError("connect_timeout needs scheduler= (it bounds the connection to a Dask "
                         "scheduler; a run here or on a given client connects to nothing)")
    if workers is not None and (client is not None or scheduler not in (None, dist.LOCAL)):
        raise InputError("workers has no effect on a remote Dask scheduler or a given client (its "
                         "workers are whatever joined it); leave it out")
    inputs = data_folder_inputs(data.folder)
    check_target(path, "path", inputs=inputs)  # before any work
    _check_step(data.plant, spread, [data.controllers[n] for n in names], sc, dt)
    if not isinstance(allow_large, bool):
        raise InputTypeError(f"allow_large must be True or False, got {allow_large!r}")
    if client is None and scheduler in (None, "local"):  # this machine: bound the run first
        est = estimate_run(samples, len(names), duration, dt,
                           workers if scheduler is None else None, chunk=chunk or DEFAULT_CHUNK)
        check_run_size(est, allow_large)
        if _progress_enabled(progress):
            print(f"monte carlo: {est.describe()}", file=sys.stderr)
    summary = StreamSummary(controllers=names)
    local = scheduler is None and client is None
    fn = functools.partial(_chunk_task, seed=seed, data=data, spread=spread, controllers=names,
                           scenario=sc, workers=workers if local else 1, dt=dt,
                           duration=duration)
    with contextlib.ExitStack() as stack:
        if not local and client is None:
            client = stack.enter_context(dist.connect(
                scheduler, workers, dist.CONNECT_TIMEOUT if connect_timeout is None
                else connect_timeout))
        if local:
            ranges = dist.plan_chunks(samples, 1, chunk or DEFAULT_CHUNK)
        else:
            ranges = dist.plan_chunks(samples, dist.n_workers_of(client), chunk)
        bar = stack.enter_context(_progress_bar(samples, sc.name, progress))
        parts = dist.map_ordered(fn, ranges, client=client, key="ptsmc-mc",
                                 on_done=lambda a, b: bar.update(b - a))
        stack.callback(parts.close)  # chunks in flight cancelled before the client closes
        first = next(parts)
        header = list(first.columns())
        float_rows(np.zeros((1, 1)))  # the formatter compiled or loaded before the writer starts

        def blocks():
            for part in itertools.chain([first], parts):
                summary.add(part)
                yield list(part.columns().values())

        write_csv_columns(path if hasattr(path, "write") else Path(path), header, blocks(),
                          float_rows, inputs=inputs)
    return summary


def _chunk_task(start: int, stop: int, **kw) -> MonteCarloResult:
    """:func:`run_chunk` with the range first (the signature the chunk mappers call)."""
    return run_chunk(kw.pop("seed"), start, stop, check_step=False, **kw)


def read_csv(path) -> dict[str, np.ndarray]:
    """Columns of a file written by :func:`write_csv` (floats exact).

    Raises
    ------
    InputTypeError
        ``path`` is not a file name.
    DataError
        The file is missing, not readable, empty, lacks the header, has a line of another
        length than the header, or a value that does not parse; the message names the file
        and the line.
    """
    from ptsmc.errors import DataError

    if not isinstance(path, str | Path) or not str(path):
        raise InputTypeError(f"path must be a file name, got {path!r}")
    try:
        with Path(path).open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise DataError(f"{path}: {(exc.strerror or str(exc)).lower()}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise DataError(f"{path}: not a ptsmc montecarlo CSV ({exc})") from None
    if not rows:
        raise DataError(f"{path}: empty file (no header line)")
    head, body = rows[0], rows[1:]
    want = ("sample", "controller", "scenario", *PARAM_NAMES)
    if tuple(head[:len(want)]) != want or "failed" not in head:
        raise DataError(f"{path}: line 1 is not a ptsmc montecarlo header (expected "
                        f"{','.join(want)},...,failed)")
    for i, r in enumerate(body):
        if len(r) != len(head):
            raise DataError(f"{path}: line {i + 2} has {len(r)} values, the header {len(head)}")
    out = {}
    for k, name in enumerate(head):
        vals = [r[k] for r in body]
        try:
            if name in ("controller", "scenario"):
                out[name] = np.array(vals, dtype=str)
            elif name in ("sample", "failed"):
                out[name] = np.array([int(v) for v in vals], dtype=int)
            else:
                out[name] = np.array([float(v) for v in vals], dtype=float)
        except ValueError:
            bad = next(i for i, v in enumerate(vals) if not _parses(v, name))
            kind = "an integer" if name in ("sample", "failed") else "a number"
            raise DataError(f"{path}: line {bad + 2}, column {name}: {vals[bad]!r} is not "
                            f"{kind}") from None
    return out


def _parses(v: str, name: str) -> bool:
    try:
        (int if name in ("sample", "failed") else float)(v)
    except ValueError:
        return False
    return True


# --------------------------------------------------------------------------------------------
# Gain sweep and the interactive re-simulation
# --------------------------------------------------------------------------------------------












