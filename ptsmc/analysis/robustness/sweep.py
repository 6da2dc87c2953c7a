"""Gain sweeps of the proposed law and the four laws side by side, in one batch each.

:func:`gain_sweep` runs the proposed law (eq. 8) over a (kp, h, phi) grid on one scenario
(the Dask option of :mod:`ptsmc.analysis.robustness.distributed` splits the grid);
:func:`compare_controllers` re-simulates the four compared laws in milliseconds (the function
behind notebook 06's gain explorer).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ptsmc._util.validate import (
    check_keys,
    check_steps,
    integer,
    number_array,
    pair,
    positive_float,
)
from ptsmc._util.validate import workers as _workers
from ptsmc.analysis.robustness.arguments import controller_names, scenario_of
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import COMPARED, ProposedController
from ptsmc.problem.dataset import Dataset, check_dataset
from ptsmc.problem.scenario import Scenario
from ptsmc.simulation.metrics import MetricTable
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate
from ptsmc.simulation.steps import DEFAULT_DT, auto_step, stable_step_limits

__all__ = [
    "GainSweep",
    "gain_sweep",
    "compare_controllers",
]


@dataclass(frozen=True)
class GainSweep(MetricTable):
    """Metrics of the proposed law over a (phi, kp, h) grid, both joints sharing each gain.

    ``metric(name, joint=None)`` (shape (F, K, H, 2), or (F, K, H) for one joint) and
    ``worse_joint(name)`` (F, K, H) read the metrics
    (:class:`~ptsmc.simulation.metrics.MetricTable`).

    Attributes
    ----------
    kp : ndarray, shape (K,)
        Proportional gains [N m/rad].
    h : ndarray, shape (H,)
        Switching gains [N m].
    phi : ndarray, shape (F,)
        Boundary-layer widths [rad/s].
    metrics : ndarray, shape (F, K, H, 8, 2)
        Metric (``METRIC_NAMES``) per joint; NaN where the row failed.
    failed : ndarray of bool, shape (F, K, H)
    c : pair of float
        Sliding slope [1/s].
    scenario : str
    dt : float
        The RK4 step used [s].
    """

    kp: np.ndarray
    h: np.ndarray
    phi: np.ndarray
    c: tuple
    scenario: str
    dt: float
    metrics: np.ndarray
    failed: np.ndarray


def _values(v, name) -> np.ndarray:
    a = np.atleast_1d(number_array(v, name, "a non-empty 1-D sequence of numbers"))
    if a.ndim != 1 or a.size == 0:
        raise InputError(f"{name} must be a non-empty 1-D sequence, got shape {a.shape}")
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise InputError(f"{name} must be finite and >= 0, got {a.tolist()}")
    return a


def gain_sweep(kp_values, h_values, phi_values=None, *, data: Dataset, c=None,
               scenario: str | Scenario = "nominal", seed: int = 0, dt: float | None = None,
               duration: float | None = None, workers: int | None = None,
               scheduler: str | None = None, client=None, chunk: int | None = None) -> GainSweep:
    """Simulate the proposed law, eq. (8) with sat(s/phi), over every (phi, kp, h), as one batch.

    Parameters
    ----------
    kp_values : sequence of float, shape (K,)
        kp [N m/rad], >= 0 (both joints).
    h_values : sequence of float, shape (H,)
        h [N m], >= 0 (both joints).
    phi_values : sequence of float, shape (F,), optional
        Boundary layer phi [rad/s], > 0; default the proposed law's of ``data`` alone.
    data : Dataset
        Nominal plant, the proposed law's gains, the scenarios.
    c : pair of float, optional
        Sliding slope [1/s]; default the proposed law's of ``data``.
    scenario : str or Scenario
        The test condition (the plant as the scenario says).
    seed : int
        Noise seed (noise scenario): all grid points see the same noise.
    dt : float, optional
        RK4 step [s]. Default: ``DEFAULT_DT`` (1 ms), or, when a grid point's stiffness
        (h / phi) puts 1 ms above its RK4 stability limit, the largest step ``duration / n``
        below 0.8 x the smallest limit of the grid (``GainSweep.dt`` says which).
    duration : float, optional
        Simulated time [s] (default the scenario's).
    workers : int, optional
        Threads of the compiled kernel (here), or worker processes (``scheduler="local"``).
    scheduler : str, optional
        Run the grid on Dask in chunks of grid points: ``"local"`` or a scheduler address
        (see :func:`monte_carlo_csv`). The metrics are the same, bit for bit.
    client : distributed.Client, optional
        An already connected Dask client (instead of ``scheduler``).
    chunk : int, optional
        Grid points per Dask task (default planned from the grid size and the workers).

    Returns
    -------
    GainSweep
        ``metrics`` of shape (F, K, H, 8, 2).

    Raises
    ------
    InputTypeError, InputError
        Bad grids (a string or a bool is not a number: InputTypeError), unknown scenario, or
        a grid point whose stiffness h/phi needs a smaller dt (the message names the row).
    """
    law = check_dataset(data).controller("proposed")
    kp = _values(kp_values, "kp_values")
    h = _values(h_values, "h_values")
    phi = _values((law.phi,) if phi_values is None else phi_values, "phi_values")
    if np.any(phi <= 0):
        raise InputError(f"phi_values must be > 0, got {phi.tolist()}")
    c = pair(law.c if c is None else c, "c", positive=True)
    sc = scenario_of(scenario, data)
    plant = sc.true_plant(data.plant)
    grid = [(float(f), float(a), float(b)) for f in phi for a in kp for b in h]
    rows = _sweep_rows(plant, sc, c, grid, 0, len(grid))
    duration = sc.duration if duration is None else positive_float(duration, "duration")
    auto = dt is None
    if auto:
        dt = auto_step(rows, duration)  # already below every row's stability limit
    else:
        check_steps(duration, positive_float(dt, "dt"))
    seed = integer(seed, "seed", 0)
    shape = (phi.size, kp.size, h.size)
    if scheduler is None and client is None:
        res = simulate(rows, duration=duration, dt=dt, seed=seed, record_every=0,
                       workers=_workers(workers), on_failure="nan", check_step=not auto)
        metrics, failed, used_dt = res.metrics, res.failed, res.dt
    else:
        if not auto:  # the step check, once, here: the tasks skip it
            limits = stable_step_limits(rows)
            bad = np.flatnonzero(dt > limits)
            if bad.size:
                raise InputError(f"dt = {dt:g} s is above the RK4 stability limit "
                                 f"{limits[bad[0]]:.3g} s of grid point {int(bad[0])} "
                                 f"({rows[int(bad[0])].label})")
        from ptsmc.analysis.robustness import distributed as dist

        metrics, failed = dist.simulate_rows(
            rows, client=client, scheduler=scheduler, n_workers=_workers(workers),
            chunk=None if chunk is None else integer(chunk, "chunk", 1),
            duration=duration, dt=dt, seed=seed)
        used_dt = dt
    return GainSweep(kp=kp, h=h, phi=phi, c=c, scenario=sc.name, dt=used_dt,
                     metrics=metrics.reshape(shape + metrics.shape[1:]),
                     failed=failed.reshape(shape))


def _sweep_rows(plant, scenario, c, grid, start, stop) -> list[Row]:
    """Simulate the proposed law at grid points ``start .. stop-1`` of ``grid`` [(phi, kp, h)]."""
    return [Row(plant, ProposedController(kp=(a, a), h=(b, b), c=c, phi=f), scenario)
            for f, a, b in grid[start:stop]]


def compare_controllers(scenario: str | Scenario = "nominal", *, data: Dataset,
                        proposed: dict | None = None,
                        controllers: Sequence[str] = COMPARED, record_every: int = 5,
                        seed: int = 0, workers: int | None = None):
    """All compared controllers in one scenario, re-simulated (the function behind a gain slider).

    Parameters
    ----------
    scenario : str or Scenario
        A scenario of ``data`` by name, or a Scenario.
    data : Dataset
        Nominal plant and gains.
    proposed : dict, optional
        Gains of the proposed law (keys kp, h, c, phi) that replace ``data``'s.
    controllers : sequence of str
    record_every : int
        Record every k-th point of the 1 ms grid (5: 1001 points over 5 s), also when stiff gains
        need a finer step (:func:`auto_step`; the result's ``dt`` says which).

    Returns
    -------
    SimulationResult
        One row per controller, in ``controllers`` order. Takes a few milliseconds for 4 x 5 s.
    """
    names = controller_names(controllers)
    sc = scenario_of(scenario, data)
    nominal = data.plant
    table = dict(data.controllers)
    if proposed is not None:
        if not isinstance(proposed, Mapping):
            raise InputTypeError(f"proposed must be a dict of gains (keys kp, h, c, phi), got "
                             f"{type(proposed).__name__}")
        check_keys(proposed, ("kp", "h", "c", "phi"), "proposed")
        table["proposed"] = ProposedController(**{**_gains(table["proposed"]), **proposed})
    rows = [Row(sc.true_plant(nominal), table[n], sc) for n in names]
    dt = auto_step(rows, sc.duration)
    every = integer(record_every, "record_every", 0)
    return simulate(rows, seed=integer(seed, "seed", 0), dt=dt,
                    record_every=every * int(round(DEFAULT_DT / dt)),
                    workers=_workers(workers), on_failure="nan", check_step=False)


def _gains(c: ProposedController) -> dict:
    return {"kp": c.kp, "h": c.h, "c": c.c, "phi": c.phi}
