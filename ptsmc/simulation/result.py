"""The result of a batch run: trajectories, the eq. (67) reference and the metrics, batch axis first."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ptsmc.errors import InputError
from ptsmc.simulation.metrics import METRIC_NAMES

__all__ = [
    "SimulationResult",
]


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
            raise InputError(f"unknown metric {name!r}; choose one of {', '.join(METRIC_NAMES)}")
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
        raise InputError(f"no row {controller}/{scenario} in this result")
