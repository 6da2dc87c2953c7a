"""Exercise 5: the smallest h of condition (18) of Theorem 1 on a recorded trajectory."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ptsmc.problem.plant import InertiaBounds, Plant
from ptsmc_course.exercises.feedback import RTOL, Feedback, close
from ptsmc_course.exercises.problems import proposed_gains

__all__ = ["EX5_Q0", "Trajectory", "exercise5_trajectory", "h_min_condition18",
           "check_smallest_h"]

#: initial angles of the recorded closed loop [rad]: at rest, 0.05 rad off qd(0) = (0.3, 0.4)
EX5_Q0 = (0.25, 0.45)


@dataclass(frozen=True)
class Trajectory:
    """A recorded closed loop: every array has shape (T, 2) (joint axis last), ``t`` (T,) [s]."""

    t: np.ndarray
    q: np.ndarray  # [rad]
    dq: np.ndarray  # [rad/s]
    ddq: np.ndarray  # [rad/s^2], from the plant's forward dynamics with the applied torque
    qd: np.ndarray  # [rad], eq. (67)
    dqd: np.ndarray  # [rad/s]
    ddqd: np.ndarray  # [rad/s^2]
    tau: np.ndarray  # [N m]

    @property
    def e(self) -> np.ndarray:
        """Tracking error e = qd - q [rad], eq. (5)."""
        return self.qd - self.q

    @property
    def de(self) -> np.ndarray:
        """Error rate e' = qd' - q' [rad/s], eq. (6)."""
        return self.dqd - self.dq


@functools.lru_cache(maxsize=4)
def exercise5_trajectory(data) -> Trajectory:
    """Simulate exercise 5's trajectory: proposed law (Remark 3), nominal scenario, 0-5 s, 10 ms.

    Simulated with :func:`ptsmc.simulation.simulate.simulate` (RK4, dt = 1 ms) on the data
    set's arm from rest at ``q0 = EX5_Q0`` (0.05 rad off the reference, so the kp |e| term of
    (18) matters); accelerations from :meth:`Plant.forward_dynamics` with the recorded torque.

    Parameters
    ----------
    data : ptsmc.problem.dataset.Dataset
        Plant, proposed gains and the ``nominal`` scenario (with its reference).

    Returns
    -------
    Trajectory
        Read-only arrays.
    """
    from ptsmc.problem.controllers import ProposedController
    from ptsmc.simulation.rows import make_rows
    from ptsmc.simulation.simulate import simulate

    sc = data.scenario("nominal")
    res = simulate(make_rows([ProposedController(**proposed_gains(data))], [sc], data.plant),
                   record_every=10, q0=EX5_Q0, dq0=(0.0, 0.0))
    q, dq, tau = res.q[0], res.dq[0], res.tau[0]
    ddq = data.plant.forward_dynamics(q, dq, tau)
    qd, dqd, ddqd = sc.reference(res.t)
    arrays = [np.array(a, copy=True) for a in (res.t, q, dq, ddq, qd, dqd, ddqd, tau)]
    for a in arrays:
        a.setflags(write=False)
    return Trajectory(*arrays)


def _rhs(traj: Trajectory, plant: Plant, bounds: InertiaBounds, kp, c,
         variant: str = "") -> np.ndarray:
    """Right side of eq. (18) minus kp_i |e_i| at every sample, shape (T, 2).

    ``variant`` names a typical mistake (for hints only), made by feeding
    :func:`ptsmc.analysis.theorem1.condition18_rhs` the wrong ingredient: ``no_kp`` (kp = 0),
    ``own_ddq`` (the joint's own acceleration as the coupling term), ``no_inverse`` (no
    division by m_ii^-), ``lower_outside`` (m_ii^- in front of the bracket).
    """
    from ptsmc.analysis.theorem1 import condition18_rhs

    ddq = traj.ddq[:, ::-1] if variant == "own_ddq" else traj.ddq
    if variant == "no_inverse":
        bounds = InertiaBounds(m11=(1.0, bounds.m11[1]), m12=bounds.m12, m22=(1.0, bounds.m22[1]),
                               q2_range=bounds.q2_range)
    elif variant == "lower_outside":
        bounds = InertiaBounds(m11=(bounds.m11[0],) * 2, m12=bounds.m12, m22=(bounds.m22[0],) * 2,
                               q2_range=bounds.q2_range)
    return condition18_rhs(traj.q, traj.dq, ddq, traj.ddqd, traj.e, traj.de, plant=plant,
                           kp=(0.0, 0.0) if variant == "no_kp" else kp, c=c, bounds=bounds)


def h_min_condition18(traj: Trajectory, plant: Plant, kp, c, variant: str = "") -> np.ndarray:
    """Smallest h per joint meeting eq. (18) at every sample of ``traj`` (at least 0), shape (2,).

    Parameters
    ----------
    traj : Trajectory
    plant : Plant
        Gives N, F and the Assumption 1 bounds over all q2.
    kp, c : pair of float
        The law's proportional gain [N m/rad] and sliding slope [1/s].
    variant : str
        A typical mistake to reproduce (hints only; see the module source), or ``""``.

    Returns
    -------
    ndarray, shape (2,)
        [N m].
    """
    bounds = plant.inertia_bounds()
    return np.maximum(_rhs(traj, plant, bounds, kp, c, variant).max(axis=0), 0.0)


_HINTS = {
    "no_kp": "you did not subtract kp_i |e_i| (it is on the left side of (18))",
    "own_ddq": "the coupling term uses the other joint's acceleration q_j'', j != i",
    "no_inverse": "the coupling torques n_i + f_i + m_ij^+ |q_j''| are divided by m_ii^-",
    "lower_outside": "the bracket of (18) is multiplied by the upper bound m_ii^+",
}


def check_smallest_h(h_min, h_paper_enough, traj: Trajectory | None = None, *, data,
                     graded: bool = False) -> None:
    """Exercise 5: ``h_min`` is the smallest h (per joint) meeting condition (18) on ``traj``.

    Condition (18), with the Table 2 inertia bounds of Assumption 1 over all q2 and the Coriolis,
    friction and acceleration terms evaluated on the trajectory::

        h_i + kp_i |e_i| > m_ii^+ [c_i |e_i'| + |qd_i''| + (|n_i| + |f_i| + m_ij^+ |q_j''|) / m_ii^-]

    so ``h_min_i = max over the samples of (right side - kp_i |e_i|)``, at least 0.

    Parameters
    ----------
    h_min : array_like, shape (2,)
        Smallest h_1, h_2 [N m] (the supremum of the strict inequality).
    h_paper_enough : bool
        Whether the paper's h (Remark 3) meets the condition on the whole trajectory.
    traj : Trajectory, optional
        Default :func:`exercise5_trajectory` ``(data)``.
    data : ptsmc.problem.dataset.Dataset
        The arm (its inertia bounds, N and F) and the proposed gains.
    graded : bool
        Graded mode: the hint, not the expected value.

    Raises
    ------
    ExerciseError
        ``h_min`` off by more than rtol 1e-6, or a wrong ``h_paper_enough``.
    """
    fb = Feedback(5, graded)
    traj = exercise5_trajectory(data) if traj is None else traj
    if not isinstance(traj, Trajectory):
        raise ValueError(f"traj must be a Trajectory (see exercise5_trajectory), got "
                         f"{type(traj).__name__}")
    plant = data.plant
    g = proposed_gains(data)
    got = fb.array("h_min", h_min, shape=(2,), expect="an array of shape (2,) [N m]")
    want = h_min_condition18(traj, plant, g["kp"], g["c"])
    for i in range(2):
        if close(got[i], want[i]):
            continue
        hint = "take the maximum over all samples of the right side minus kp_i |e_i|"
        for v, text in _HINTS.items():
            alt = h_min_condition18(traj, plant, g["kp"], g["c"], v)[i]
            if not close(alt, want[i]) and close(got[i], alt):
                hint = text
                break
        fb.fail(f"h_min[{i}] (joint {i + 1}) [N m]", want=want[i], got=got[i],
                hint=f"{hint} (rtol {RTOL:g})")
    enough = fb.boolean("h_paper_enough", h_paper_enough)
    truth = bool(np.all(np.asarray(g["h"]) > want))
    if enough != truth:
        fb.fail("h_paper_enough", want=truth, got=enough,
                why=f": the paper's h = {g['h']} vs the smallest h = {np.round(want, 6).tolist()} N m",
                hint="compare the paper's h with your h_min, joint by joint")
    fb.ok()
