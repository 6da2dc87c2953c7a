"""Exercise 5: the smallest h of condition (18) of Theorem 1 on a recorded trajectory."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ptsmc.errors import InputTypeError
from ptsmc.problem.controllers import ProposedController
from ptsmc.problem.plant import InertiaBounds, Plant
from ptsmc_course.exercises.feedback import RTOL, Feedback, close, fmt
from ptsmc_course.exercises.problems import proposed_gains

__all__ = ["EX5_START_OFFSET", "EX5_HIDDEN_OFFSET", "EX5_HIDDEN_LAW", "Trajectory",
           "exercise5_q0", "exercise5_trajectory", "h_min_condition18", "check_smallest_h"]

#: where the recorded closed loop starts, q(0) - qd(0) [rad], at rest: 0.05 rad off the
#: reference on each joint (in opposite directions), so that the error terms of (18) (kp |e|,
#: c |e'|) are not negligible next to the reference's acceleration; q(0) itself is computed
#: from the data set's reference (:func:`exercise5_q0`)
EX5_START_OFFSET = (-0.05, 0.05)
#: the autograder's hidden case, which the notebook never shows: another start and another law
#: (a stiffer joint 1, a softer joint 2, other slopes) on the same arm and task
EX5_HIDDEN_OFFSET = (0.08, -0.03)
EX5_HIDDEN_LAW = ProposedController(kp=(20.0, 2.0), h=(80.0, 30.0), c=(3.0, 8.0), phi=0.05)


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


def exercise5_q0(data, offset=EX5_START_OFFSET) -> tuple[float, float]:
    """Return exercise 5's initial angles [rad]: the reference at t = 0 plus ``offset``.

    Parameters
    ----------
    data : ptsmc.problem.dataset.Dataset
        Its ``nominal`` scenario gives the reference of eq. (67).
    offset : pair of float
        q(0) - qd(0) [rad] (default :data:`EX5_START_OFFSET`).

    Returns
    -------
    tuple of float
        (q1(0), q2(0)) [rad]; (0.25, 0.45) for the packaged data.
    """
    qd0, _, _ = data.scenario("nominal").reference(0.0)
    return tuple(float(a + b) for a, b in zip(np.asarray(qd0, float), offset, strict=True))


@functools.lru_cache(maxsize=8)
def exercise5_trajectory(data, offset=EX5_START_OFFSET, law=None) -> Trajectory:
    """Simulate exercise 5's trajectory: the proposed law, nominal scenario, 0-5 s, every 10 ms.

    Simulated with :func:`ptsmc.simulation.simulate.simulate` (RK4, dt = 1 ms) on the data
    set's arm from rest at :func:`exercise5_q0` ``(data, offset)``; accelerations from
    :meth:`Plant.forward_dynamics` with the recorded torque.

    Parameters
    ----------
    data : ptsmc.problem.dataset.Dataset
        Plant, proposed gains and the ``nominal`` scenario (with its reference).
    offset : pair of float
        q(0) - qd(0) [rad] (default :data:`EX5_START_OFFSET`).
    law : ProposedController, optional
        The law to simulate; default the data set's (Remark 3).

    Returns
    -------
    Trajectory
        Read-only arrays.
    """
    from ptsmc.simulation.rows import make_rows
    from ptsmc.simulation.simulate import simulate

    sc = data.scenario("nominal")
    ctrl = ProposedController(**proposed_gains(data)) if law is None else law
    if not isinstance(ctrl, ProposedController):
        raise InputTypeError(f"law must be a ProposedController, got {type(ctrl).__name__}")
    res = simulate(make_rows([ctrl], [sc], data.plant), record_every=10,
                   q0=exercise5_q0(data, offset), dq0=(0.0, 0.0))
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
    division by m_ii^-), ``lower_outside`` (m_ii^- in front of the bracket), ``no_upper`` (no
    m_ii^+ in front of the bracket).
    """
    from ptsmc.analysis.theorem1 import condition18_rhs

    ddq = traj.ddq[:, ::-1] if variant == "own_ddq" else traj.ddq
    lo, hi = (bounds.m11[0], bounds.m22[0]), (bounds.m11[1], bounds.m22[1])
    front, below = {"no_inverse": (hi, (1.0, 1.0)), "lower_outside": (lo, lo),
                    "no_upper": ((1.0, 1.0), lo)}.get(variant, (hi, lo))
    # condition18_rhs reads m_ii^+ (the factor in front) from the upper and m_ii^- (the divisor)
    # from the lower ends of the diagonal bounds; m12 stays
    bounds = InertiaBounds(m11=(below[0], front[0]), m12=bounds.m12, m22=(below[1], front[1]),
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
    "no_upper": "the whole bracket of (18) is multiplied by m_ii^+ (the factor in front is "
                "missing)",
}


def _check_case(fb: Feedback, smallest_h, traj: Trajectory, plant: Plant, law, label: str):
    """Compare ``smallest_h(traj, kp, c)`` with the package on one trajectory; return it."""
    kp, c = tuple(float(v) for v in law.kp), tuple(float(v) for v in law.c)
    call = f"smallest_h(traj, kp={kp}, c={c}){label}"
    got = fb.array(call, fb.call("smallest_h", smallest_h, traj, kp, c, where=f"as {call}"),
                   shape=(2,), expect="an array of shape (2,) [N m]")
    want = h_min_condition18(traj, plant, kp, c)
    for i in range(2):
        if close(got[i], want[i]):
            continue
        hint = ("take the maximum over all samples of the right side minus kp_i |e_i|, and "
                "at least 0")
        for v, text in _HINTS.items():
            alt = h_min_condition18(traj, plant, kp, c, v)[i]
            if not close(alt, want[i]) and close(got[i], alt):
                hint = text
                break
        fb.fail(f"{call}[{i}] (joint {i + 1}) [N m]", want=want[i], got=got[i],
                hint=f"{hint} (rtol {RTOL:g})")
    return want


def check_smallest_h(smallest_h, h_paper_enough, *, data, hidden: bool = False,
                     graded: bool = False) -> None:
    """Exercise 5: ``smallest_h(traj, kp, c)`` is the smallest h per joint meeting (18) on traj.

    Condition (18), with the Table 2 inertia bounds of Assumption 1 over all q2 and the Coriolis,
    friction and acceleration terms evaluated on the trajectory::

        h_i + kp_i |e_i| > m_ii^+ [c_i |e_i'| + |qd_i''| + (|n_i| + |f_i| + m_ij^+ |q_j''|) / m_ii^-]

    so ``h_min_i = max over the samples of (right side - kp_i |e_i|)``, at least 0.

    Parameters
    ----------
    smallest_h : callable ``smallest_h(traj, kp, c) -> array_like, shape (2,)``
        Smallest h_1, h_2 [N m] (the supremum of the strict inequality) on a
        :class:`Trajectory` of the data set's arm, for the law's gains ``kp`` [N m/rad] and
        ``c`` [1/s] (pairs).
    h_paper_enough : bool
        Whether the paper's h (Remark 3) meets the condition on the notebook's trajectory.
    data : ptsmc.problem.dataset.Dataset
        The arm (its inertia bounds, N and F) and the proposed gains.
    hidden : bool
        Also check ``smallest_h`` on the hidden case (:data:`EX5_HIDDEN_OFFSET`,
        :data:`EX5_HIDDEN_LAW`), the autograder's hidden test.
    graded : bool
        Graded mode: the hint, not the expected value.

    Raises
    ------
    ExerciseError
        A value off by more than rtol 1e-6, or a wrong ``h_paper_enough``.
    """
    fb = Feedback(5, graded)
    plant = data.plant
    fb.given("smallest_h", smallest_h, "a function smallest_h(traj, kp, c) returning 2 gains")
    paper = ProposedController(**proposed_gains(data))
    want = _check_case(fb, smallest_h, exercise5_trajectory(data), plant, paper, "")
    if hidden:
        traj = exercise5_trajectory(data, EX5_HIDDEN_OFFSET, EX5_HIDDEN_LAW)
        _check_case(fb, smallest_h, traj, plant, EX5_HIDDEN_LAW,
                    f" on a run from q(0) - qd(0) = {EX5_HIDDEN_OFFSET} rad")
    enough = fb.boolean("h_paper_enough", h_paper_enough)
    truth = bool(np.all(np.asarray(paper.h) > want))
    if enough != truth:
        fb.fail("h_paper_enough", want=truth, got=enough,
                why=f": the paper's h = {fmt(np.asarray(paper.h))} vs the smallest h = "
                    f"{fmt(want)} N m",
                hint="compare the paper's h with h_min, joint by joint")
    fb.ok()
