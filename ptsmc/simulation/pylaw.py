r"""Python-callable control laws on the batch RK4: the simulator's conventions in numpy.

The compiled engine behind :func:`ptsmc.simulation.simulate.simulate` runs the package's laws
(:mod:`ptsmc.problem.controllers`). A law written as a Python function (an exercise, a law under
design) runs here instead, through the same front-end objects: wrap it in a :class:`PythonLaw`,
put it in :class:`~ptsmc.simulation.rows.Row` objects and call :func:`simulate_python`, which
returns a :class:`~ptsmc.simulation.result.SimulationResult` like :func:`simulate`.

The integration is the engine's, step for step, in numpy over the rows of the batch:

- the state ``x = (q, q')`` advances by the classic RK4 step of eq. (1),
  ``x_{k+1} = x_k + dt/6 (D1 + 2 D2 + 2 D3 + D4)``, stage ``s`` evaluated at
  ``x_k + c_s D_{s-1}`` (``c = 0, dt/2, dt/2, dt``) and time ``t_k + c_s``;
- at every stage the law is given the measured state ``x + n`` (the scenario's held feedback
  noise ``n``, sample j acting from the first grid point ``t_k >= j * hold``) and the reference
  of eq. (67) at the stage time, its torque is clipped to the scenario's torque limits, and the
  arm (:func:`ptsmc.problem.plant.forward_dynamics_from_trig`, the one statement of eq. (66))
  receives it plus the disturbance d(t) at the stage time;
- the metrics are :func:`ptsmc.simulation.metrics.trajectory_metrics` of the grid points'
  error and torque (the torque at ``t_k`` is the first stage's);
- a row whose state leaves ``|x| < MAX_STATE`` (or turns non-finite) has failed: NaN metrics,
  NaN state and torque from that step on, as in :func:`simulate`.

The law is called once per stage for all the rows that share it, with arrays of shape (n, 2).
Continuous-time controllers only: a sampled-data scenario (``control_period > 0``) is refused
(its encoder, delay line and hold are the engine's, and :func:`simulate_reference` checks them).
The package's own laws run here too (their numpy :meth:`Controller.torque`): that is how this
module is tested against the compiled engine.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ptsmc._util.validate import check_steps, nonnegative_int, number_array, pair, positive_float
from ptsmc.errors import InputError, InputTypeError, SimulationError
from ptsmc.problem.controllers import Controller
from ptsmc.problem.elementwise import clip
from ptsmc.problem.plant import forward_dynamics_from_trig
from ptsmc.problem.reference import Reference
from ptsmc.simulation.metrics import trajectory_metrics
from ptsmc.simulation.result import SimulationResult
from ptsmc.simulation.rows import Row
from ptsmc.simulation.steps import DEFAULT_DT, MAX_STATE

__all__ = ["PythonLaw", "simulate_python"]


@dataclass(frozen=True, eq=False)
class PythonLaw(Controller):
    """A control law given as a Python function, for :func:`simulate_python`.

    Parameters
    ----------
    function : callable ``(t, q, dq, qd, dqd, ddqd) -> tau``
        The interface of :meth:`Controller.torque`: ``t`` a float [s]; ``q, dq`` the measured
        angles [rad] and velocities [rad/s], ``qd, dqd, ddqd`` the reference of eq. (67), each
        of shape (n, 2) (batch axis first); returns the torques [N m], shape (n, 2).
    name : str
        The law's name in results and messages (``Row.label``).
    label : str, optional
        Display name; default ``name``.

    Notes
    -----
    The compiled engine does not run it (:meth:`packed` and :meth:`stiffness` refuse), so
    :func:`simulate` does not either: its linear region, and so the RK4 step limit, is not known.
    """

    function: Callable
    name: str = "python law"
    label: str = ""
    kind: ClassVar[str] = "python"

    def __post_init__(self):
        if not callable(self.function):
            raise InputTypeError(f"function must be callable (t, q, dq, qd, dqd, ddqd) -> tau, "
                                 f"got {type(self.function).__name__}")
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.label, str):
            raise InputTypeError(f"label must be a string, got {type(self.label).__name__}")
        if not self.label:
            object.__setattr__(self, "label", self.name)

    def torque(self, t, q, dq, qd, dqd, ddqd) -> np.ndarray:
        """Call the function; see :meth:`Controller.torque`.

        Parameters
        ----------
        t : float
            Time [s].
        q, dq, qd, dqd, ddqd : ndarray, shape (n, 2)
            Measured state and reference.

        Returns
        -------
        ndarray, shape like ``q``
            [N m].

        Raises
        ------
        InputTypeError
            The function returned something that is not numbers (strings, bools, None).
        InputError
            The function returned another shape than ``q``'s.
        """
        out = self.function(t, q, dq, qd, dqd, ddqd)
        try:
            tau = number_array(out, "tau")
        except InputTypeError:  # strings, bools, None, a ragged list
            of = f" of {out.dtype}" if isinstance(out, np.ndarray) else ""
            raise InputTypeError(f"{self.name}: the law must return numbers (torques [N m]), "
                                 f"got {type(out).__name__}{of}") from None
        if tau.shape != np.shape(q):
            raise InputError(f"{self.name}: the law returned shape {tau.shape} for inputs of "
                             f"shape {np.shape(q)}")
        return tau

    def packed(self):
        """Refuse: the compiled engine runs the package's laws only.

        Returns
        -------
        None
            Never: it raises.

        Raises
        ------
        InputTypeError
            Always.
        """
        raise InputTypeError(f"{self.name}: a PythonLaw runs on "
                             "ptsmc.simulation.pylaw.simulate_python, not on the compiled engine")

    def stiffness(self, q2):
        """Refuse: the linear region of a Python function is not known.

        Parameters
        ----------
        q2 : float or array_like
            Elbow angle(s) [rad].

        Returns
        -------
        None
            Never: it raises.

        Raises
        ------
        InputError
            Always.
        """
        raise InputError(f"{self.name}: the linear region (and so the RK4 step limit) of a "
                         "PythonLaw is not known; simulate it with simulate_python")


def _rows(rows) -> list[Row]:
    items = [rows] if isinstance(rows, Row) else rows
    if isinstance(items, str | bytes) or not hasattr(items, "__iter__"):
        raise InputTypeError(f"rows must be a Row or a sequence of Row, got {type(rows).__name__}")
    items = list(items)
    if not items:
        raise InputError("rows must contain at least one Row")
    for i, r in enumerate(items):
        if not isinstance(r, Row):
            raise InputTypeError(f"rows[{i}] must be a Row, got {type(r).__name__}")
        if r.scenario.sampled:
            raise InputError(f"rows[{i}] ({r.label}): scenario {r.scenario.name!r} has a sampled "
                             "controller (control_period > 0); simulate_python runs continuous-"
                             "time laws (use simulate, or simulate_reference)")
    return items


def _shared(rows: list[Row], what: str, value: Callable):
    """Return the one value of ``value(row)`` the rows share; else an InputError naming ``what``."""
    values = {value(r) for r in rows}
    if len(values) > 1:
        raise InputError(f"rows have different {what} {sorted(map(repr, values))}; simulate "
                         "them in separate batches")
    return values.pop()


def simulate_python(rows, *, duration: float | None = None, dt: float = DEFAULT_DT,
                    seed: int = 0, q0=None, dq0=None, reference: Reference | None = None,
                    record_every: int = 1, on_failure: str = "raise") -> SimulationResult:
    """Simulate closed loops of eq. (1) with any :class:`Controller`, in numpy (the engine's RK4).

    See the module docstring for the conventions; they are :func:`simulate`'s, so the package's
    laws give the compiled engine's trajectories and metrics to round-off.

    Parameters
    ----------
    rows : Row or sequence of Row
        The closed loops (continuous-time scenarios); a row's controller may be a
        :class:`PythonLaw`.
    duration : float, optional
        Simulated time [s], a whole number of steps; default the scenarios' (which must agree).
    dt : float
        RK4 step [s], > 0 (no step check: the linear region of a Python law is unknown).
    seed : int
        Seed of the noise generator (scenario 2), as :func:`simulate`.
    q0, dq0 : pair of float, optional
        Initial angles [rad] / velocities [rad/s] for every row; default each scenario's.
    reference : Reference, optional
        Desired trajectory; default the rows' scenarios' (which must agree).
    record_every : int
        Record every k-th step (1: all; 0: nothing, metrics only).
    on_failure : {"raise", "nan"}
        A row that leaves the bounds: raise :class:`SimulationError`, or NaN (``result.failed``).

    Returns
    -------
    SimulationResult

    Raises
    ------
    InputTypeError, InputError
        Bad rows or options, a sampled scenario, or a law that returns a wrong shape.
    SimulationError
        A row left the bounds and ``on_failure="raise"``.
    """
    rows = _rows(rows)
    if duration is None:
        duration = _shared(rows, "durations", lambda r: r.scenario.duration)
    duration, dt = positive_float(duration, "duration"), positive_float(dt, "dt")
    check_steps(duration, dt)
    n_steps = int(round(duration / dt))
    if n_steps < 1 or abs(n_steps * dt - duration) > 1e-9 * duration:
        raise InputError(f"duration ({duration} s) must be a whole number of steps dt = {dt} s")
    seed = nonnegative_int(seed, "seed")
    stride = nonnegative_int(record_every, "record_every")
    if on_failure not in ("raise", "nan"):
        raise InputError(f"on_failure must be 'raise' or 'nan', got {on_failure!r}")
    if reference is None:
        reference = _shared(rows, "references", lambda r: r.scenario.reference)
    if not isinstance(reference, Reference):
        raise InputTypeError(f"reference must be a Reference, got {type(reference).__name__}")
    transient = _shared(rows, "metric transients", lambda r: r.scenario.transient)
    n = len(rows)
    x = np.array([[*(r.scenario.q0 if q0 is None else pair(q0, "q0")),
                   *(r.scenario.dq0 if dq0 is None else pair(dq0, "dq0"))] for r in rows], float)
    arms = np.array([r.plant.packed() for r in rows]).T          # (9, n): eq. (66) by columns
    limit = np.array([r.scenario.torque_limit for r in rows])
    groups: dict = {}
    for i, r in enumerate(rows):
        groups.setdefault(id(r.controller), (r.controller, []))[1].append(i)
    groups = [(c, np.array(idx)) for c, idx in groups.values()]
    tk = np.arange(n_steps + 1) * dt
    stage_t = (tk, tk + 0.5 * dt, tk + dt)
    refs = [reference(ts) for ts in stage_t]                       # per stage: qd, dqd, ddqd
    dist = [np.stack([r.scenario.disturbance(ts)[:, 0] for r in rows], -1) for ts in stage_t]
    noise = np.empty((n_steps + 1, n, 4))                          # held sample at each t_k
    for i, r in enumerate(rows):
        sc = r.scenario
        held = sc.noise(seed, r.noise_stream, duration)
        noise[:, i] = held[(tk / sc.noise_hold + 1e-9).astype(np.int64)]

    def derivative(st, k, y, nz):
        """Return (D, tau): the state derivative at stage ``st`` of step ``k`` and the applied torque."""
        qd, dqd, ddqd = (np.broadcast_to(a[k], (n, 2)) for a in refs[st])
        m = y + nz
        lost = ~np.isfinite(m).all(axis=1)  # a row diverging within the step: its torque is NaN
        if lost.any():
            m = np.where(lost[:, None], 0.0, m)
        tau = np.empty((n, 2))
        for ctrl, idx in groups:
            tau[idx] = ctrl.torque(stage_t[st][k], m[idx, :2], m[idx, 2:], qd[idx], dqd[idx],
                                   ddqd[idx])
        tau[lost] = np.nan
        tau = clip(tau, limit)
        u = tau + dist[st][k][:, None]
        q1, q2, w1, w2 = y.T
        a1, a2 = forward_dynamics_from_trig(*arms, np.sin(q2), np.cos(q2), np.cos(q1),
                                            np.cos(q1 + q2), w1, w2, u[:, 0], u[:, 1])
        return np.column_stack([w1, w2, a1, a2]), tau

    X = np.empty((n, n_steps + 1, 4))
    TAU = np.empty((n, n_steps + 1, 2))
    fail = np.full(n, -1, np.int64)
    h2 = 0.5 * dt
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(n_steps + 1):
            nz = noise[k]
            d1, tau = derivative(0, k, x, nz)
            X[:, k], TAU[:, k] = x, tau
            if k == n_steps:
                break
            d2, _ = derivative(1, k, x + h2 * d1, nz)
            d3, _ = derivative(1, k, x + h2 * d2, nz)
            d4, _ = derivative(2, k, x + dt * d3, nz)
            x = x + dt / 6.0 * (((d1 + 2.0 * d2) + 2.0 * d3) + d4)
            bad = ~np.all(np.abs(x) < MAX_STATE, axis=1) & (fail < 0)
            if bad.any():
                fail[bad] = k + 1
                x[bad] = 0.0                    # frozen; NaN from this step on, below
    failed = fail >= 0
    for i in np.flatnonzero(failed):
        X[i, fail[i]:] = np.nan
        TAU[i, fail[i]:] = np.nan
    if failed.any() and on_failure == "raise":
        i = int(np.flatnonzero(failed)[0])
        raise SimulationError(f"row {i} ({rows[i].label}): state non-finite or beyond "
                              f"{MAX_STATE:g} at t = {fail[i] * dt:.4f} s")
    metrics = trajectory_metrics(tk, refs[0][0][None] - X[..., :2], TAU, transient)
    metrics[failed] = math.nan
    take = slice(0, None, stride) if stride > 0 else slice(0, 0)
    t = np.arange(n_steps // stride + 1) * (dt * stride) if stride > 0 else np.zeros(0)
    rq, rdq, rddq = (a.reshape(-1, 2) for a in reference(t))
    return SimulationResult(rows=rows, t=t, x=X[:, take].copy(), tau=TAU[:, take].copy(),
                            qd=rq, dqd=rdq, ddqd=rddq, metrics=metrics, dt=dt,
                            transient=transient, failed=failed)
