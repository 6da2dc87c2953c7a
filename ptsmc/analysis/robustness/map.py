r"""Dense robustness maps of the proposed law: a (kp, h) grid x several noise streams, one batch.

The proposed law of eq. (8), ``tau_i = kp e_i + h sat(s_i / phi)``, ``s_i = e_i' + c e_i``, with
both joints sharing each gain, is simulated at every point of a ``K x H`` grid of (kp, h), in one
scenario, once per noise stream: ``S x K x H`` closed loops as one call of the batch simulator
(metrics only, no trajectories). Stream ``s`` draws its feedback noise from
``SeedSequence([seed, s])`` (:meth:`ptsmc.problem.scenario.Scenario.noise`), so every grid point
of a stream sees the same noise and the streams are independent: a verdict read off the map can be
checked against the noise realisation by comparing the streams.

:func:`ptsmc.analysis.robustness.sweep.gain_sweep` sweeps (phi, kp, h) with one noise stream; this module
adds the stream axis, for maps whose colour should not be one noise draw's accident.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ptsmc._util.validate import finite_array, instance
from ptsmc.errors import InputError
from ptsmc.problem.controllers import ProposedController
from ptsmc.problem.plant import Plant
from ptsmc.problem.scenario import Scenario
from ptsmc.simulation.metrics import MetricTable, select_joint
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate
from ptsmc.simulation.steps import auto_step

__all__ = ["RobustnessMap", "robustness_map"]

#: at most this many closed loops in one map (memory of the metrics: 128 bytes per loop)
MAX_ROWS = 200_000


@dataclass(frozen=True)
class RobustnessMap(MetricTable):
    """Metrics of the proposed law over a (kp, h) grid for several noise streams.

    Attributes
    ----------
    kp : ndarray, shape (K,)
        Proportional gains [N m/rad] (both joints).
    h : ndarray, shape (H,)
        Switching gains [N m] (both joints).
    phi : float
        Boundary layer [rad/s].
    c : tuple of float
        Sliding slopes [1/s].
    scenario : str
        Scenario name.
    seed : int
        Noise seed.
    streams : int
        Number of noise streams S (stream s uses ``SeedSequence([seed, s])``).
    dt : float
        The RK4 step used [s].
    metrics : ndarray, shape (S, K, H, 8, 2)
        Every metric of ``METRIC_NAMES`` per joint; NaN where a loop failed.
    failed : ndarray of bool, shape (S, K, H)
    """

    kp: np.ndarray
    h: np.ndarray
    phi: float
    c: tuple
    scenario: str
    seed: int
    streams: int
    dt: float
    metrics: np.ndarray
    failed: np.ndarray

    def metric(self, name: str, joint: int | None = None) -> np.ndarray:
        """Return one metric, shape (S, K, H), for one joint or the worse of the two.

        Parameters
        ----------
        name : str
            One of ``METRIC_NAMES``.
        joint : {1, 2}, optional
            One joint; ``None``: the worse of the two.

        Returns
        -------
        ndarray, shape (S, K, H)

        Raises
        ------
        InputError
            Unknown metric name or joint.
        """
        return select_joint(super().metric(name), joint)

    def worst(self, name: str, joint: int | None = None) -> np.ndarray:
        """Return the metric's worst value over the streams (every metric: larger is worse).

        Parameters
        ----------
        name : str
            One of ``METRIC_NAMES``.
        joint : {1, 2}, optional
            One joint; ``None``: the worse of the two.

        Returns
        -------
        ndarray, shape (K, H)
        """
        return self.metric(name, joint).max(axis=0)

    def stream_spread(self, name: str, joint: int | None = None) -> np.ndarray:
        """Return (max - min) / max of the metric over the streams: 0 = noise-independent.

        Parameters
        ----------
        name : str
            One of ``METRIC_NAMES``.
        joint : {1, 2}, optional
            One joint; ``None``: the worse of the two.

        Returns
        -------
        ndarray, shape (K, H)
            In [0, 1]; 0 where the metric's maximum is 0.
        """
        m = self.metric(name, joint)
        top = m.max(axis=0)
        return np.divide(top - m.min(axis=0), top, out=np.zeros_like(top), where=top > 0)


def _grid(values, name: str) -> np.ndarray:
    a = finite_array(values, name, what="a 1-D sequence of numbers")   # no strings, no bools
    if a.ndim != 1 or a.size == 0:
        raise InputError(f"{name} must be a non-empty 1-D sequence, got shape {a.shape}")
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise InputError(f"{name} must be finite and >= 0, got {a.tolist()}")
    if a.size > 1 and np.any(np.diff(a) <= 0):
        raise InputError(f"{name} must be strictly increasing")
    return a


def _count(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InputError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def robustness_map(nominal: Plant, scenario: Scenario, kp_values, h_values, *, phi: float,
                   c: tuple[float, float], streams: int = 3, seed: int = 0,
                   workers: int | None = None, scheduler: str | None = None, client=None,
                   chunk: int | None = None) -> RobustnessMap:
    r"""Simulate the proposed law, eq. (8), over a (kp, h) grid x ``streams`` noise streams.

    Parameters
    ----------
    nominal : Plant
        The nominal arm (Table 2); the simulated arm is ``scenario.true_plant(nominal)``.
    scenario : Scenario
        The test condition (e.g. ``noise``: the feedback noise of section 6.2).
    kp_values, h_values : sequence of float
        Strictly increasing grids of kp [N m/rad] and h [N m], >= 0.
    phi : float
        Boundary layer [rad/s], > 0 (paper: 0.05).
    c : pair of float
        Sliding slopes [1/s], > 0 (paper: 5).
    streams : int
        Noise streams S >= 1; stream s draws from ``SeedSequence([seed, s])``.
    seed : int
        Noise seed, >= 0.
    workers : int, optional
        Threads of the batch simulator (results do not depend on it), or worker processes
        with ``scheduler="local"``.
    scheduler : str, optional
        Run the map on Dask in chunks of loops: ``"local"`` or a scheduler address
        (:func:`ptsmc.analysis.robustness.distributed.simulate_rows`); the metrics are the same, bit for bit.
    client : distributed.Client, optional
        An already connected Dask client (instead of ``scheduler``).
    chunk : int, optional
        Loops per Dask task (default planned from the map size and the workers).

    Returns
    -------
    RobustnessMap
        ``metrics`` of shape (S, K, H, 8, 2); ``dt`` is the RK4 step, ``DEFAULT_DT`` unless the
        stiffest grid point (largest h / phi) needs a halved one
        (:func:`ptsmc.simulation.steps.auto_step`).

    Raises
    ------
    InputError
        Bad grids, ``streams`` or ``seed``, more than ``MAX_ROWS`` loops, or invalid gains.
    """
    instance(nominal, Plant, "nominal")
    instance(scenario, Scenario, "scenario")
    kp = _grid(kp_values, "kp_values")
    h = _grid(h_values, "h_values")
    streams = _count(streams, "streams")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be an integer >= 0, got {seed!r}")
    n_rows = streams * kp.size * h.size
    if n_rows > MAX_ROWS:
        raise InputError(f"{streams} streams x {kp.size} kp x {h.size} h = {n_rows:,} loops; "
                         f"at most {MAX_ROWS:,} in one map")
    laws = [ProposedController(kp=(a, a), h=(b, b), c=c, phi=phi) for a in kp for b in h]
    plant = scenario.true_plant(nominal)
    rows = [Row(plant, law, scenario, noise_stream=s) for s in range(streams) for law in laws]
    dt = auto_step(rows, scenario.duration)
    if scheduler is None and client is None:
        res = simulate(rows, dt=dt, seed=int(seed), record_every=0, workers=workers,
                       on_failure="nan", check_step=False)
        metrics, failed = res.metrics, res.failed
    else:
        from ptsmc.analysis.robustness import distributed as dist

        metrics, failed = dist.simulate_rows(rows, client=client, scheduler=scheduler,
                                             n_workers=workers, chunk=chunk, dt=dt,
                                             seed=int(seed))
    shape = (streams, kp.size, h.size)
    law = laws[0]
    return RobustnessMap(kp=kp, h=h, phi=float(law.phi), c=tuple(law.c), scenario=scenario.name,
                         seed=int(seed), streams=streams, dt=float(dt),
                         metrics=metrics.reshape(shape + metrics.shape[1:]),
                         failed=failed.reshape(shape))
