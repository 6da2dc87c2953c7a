r"""Exercise 8 (notebook 08): the lowest sample rate that keeps a sampled loop stable.

Messages follow the exercises' format: ``Exercise 8: <what> should be <expected>, got <value> --
<hint>``, and with ``graded=True`` ``Exercise 8: <what> is not right (got <value>) -- <hint>``
(the expected value left out); a stub (``None`` or ``...``) gets "fill in the cell above".

The student is given the proposed law with other gains than Remark 3 (:data:`EX8_GAINS`) on the
arm of the data set and finds, by discretising the law's linear region with ZOH (``control.c2d``)
and searching on the spectral radius, the lowest stable sample rate over the elbow range
:data:`EX8_Q2_RANGE`, without and with a one-sample computation delay, and the elbow angle of the
worst case. :func:`check_lowest_rate` recomputes the answer with
:func:`ptsmc.analysis.digital.largest_stable_period` (never with the student's code).
"""

from __future__ import annotations

import math

import numpy as np

from ptsmc.problem.linear import Q2_GRID
from ptsmc_course.exercises import ExerciseError

__all__ = ["EX8_GAINS", "EX8_Q2_RANGE", "EX8_RTOL", "exercise8_controller", "exercise8_answer",
           "check_lowest_rate"]

#: the proposed law with a wider layer and a smaller h than Remark 3 (kp [N m/rad], h [N m],
#: c [1/s], phi [rad/s]): Kp_eff = kp + h c / phi = 2005 N m/rad, Kd_eff = h / phi = 500 N m s/rad
EX8_GAINS = {"kp": (5.0, 5.0), "h": (40.0, 40.0), "c": (4.0, 4.0), "phi": 0.08}
#: the elbow range to cover [rad] (M depends on cos q2: 0..pi is the whole circle)
EX8_Q2_RANGE = (0.0, math.pi)
#: relative tolerance on the rates (a grid of 10 degree steps and a 1e-3 bisection pass)
EX8_RTOL = 1e-2
#: tolerance on the worst elbow angle [rad]
_Q2_TOL = math.radians(5.0)
#: the package's elbow grid over EX8_Q2_RANGE (5 degree steps)
_GRID = Q2_GRID


def exercise8_controller():
    """Build the law of exercise 8 (:data:`EX8_GAINS`), a ProposedController.

    Returns
    -------
    ProposedController
        With :data:`EX8_GAINS`.
    """
    from ptsmc.problem.controllers import ProposedController

    return ProposedController(**EX8_GAINS)


def exercise8_answer(plant) -> dict[str, float]:
    """Compute the expected answers on ``plant``.

    ``f_min``, ``f_min_delay`` [Hz], ``q2_worst`` [rad], and ``f_min_at_pi`` (the easiest
    angle, for the hint).

    Parameters
    ----------
    plant : Plant
        The arm (the data set's).

    Returns
    -------
    dict
        ``f_min``, ``f_min_delay``, ``f_min_at_pi`` [Hz] and ``q2_worst`` [rad].
    """
    from ptsmc.analysis.digital import largest_stable_period

    ctrl = exercise8_controller()
    a = largest_stable_period(plant, ctrl, 0, _GRID)
    b = largest_stable_period(plant, ctrl, 1, _GRID)
    at_pi = largest_stable_period(plant, ctrl, 0, [EX8_Q2_RANGE[1]])
    return {"f_min": a.rate, "f_min_delay": b.rate, "q2_worst": a.q2, "f_min_at_pi": at_pi.rate}


def _near(v: float, w: float) -> bool:
    return abs(v - w) <= EX8_RTOL * w


class _Feedback:
    """The message format of the exercises (what ``exercises.feedback.Feedback`` does)."""

    def __init__(self, graded: bool):
        if not isinstance(graded, bool | np.bool_):
            raise ValueError(f"graded must be True or False, got {graded!r}")
        self.graded = bool(graded)

    def problem(self, text: str):
        raise ExerciseError(f"Exercise 8: {text}")

    def fail(self, what: str, *, want: str, got: str, hint: str):
        if self.graded:
            self.problem(f"{what} is not right (got {got}) -- {hint}")
        self.problem(f"{what} should be {want}, got {got} -- {hint}")

    def scalar(self, name: str, value, unit: str) -> float:
        if value is None or value is Ellipsis:
            what = "None" if value is None else "still ..."
            self.problem(f"{name} is {what} -- fill in the cell above (expected a number [{unit}])")
        try:
            if isinstance(value, bool | np.bool_):
                raise TypeError
            v = float(value)
        except (TypeError, ValueError):
            self.problem(f"{name} should be a number [{unit}], got {value!r}")
        if not math.isfinite(v):
            self.problem(f"{name} should be finite, got {v}")
        return v

    @staticmethod
    def ok() -> None:
        print("Exercise 8: correct")


def check_lowest_rate(f_min, f_min_delay, q2_worst, *, data, graded: bool = False) -> None:
    """Exercise 8: the lowest stable sample rates of the law :data:`EX8_GAINS`, worst over q2.

    Parameters
    ----------
    f_min, f_min_delay : float
        The lowest stable rate [Hz] without and with a one-sample computation delay, worst over
        :data:`EX8_Q2_RANGE`; within :data:`EX8_RTOL` (relative).
    q2_worst : float
        The elbow angle [rad] of the worst case without delay (mod 2 pi, either sign: M depends
        on cos q2), within 5 degrees.
    data : ptsmc.problem.dataset.Dataset
        Its plant is the arm.
    graded : bool
        Autograder mode: the messages give the hint but not the expected value.

    Raises
    ------
    ExerciseError
        A value is missing, of the wrong kind, or outside the tolerance; the message says why.
    """
    fb = _Feedback(graded)
    want = exercise8_answer(data.plant)
    for name, value, other in (("f_min", f_min, "f_min_delay"),
                               ("f_min_delay", f_min_delay, "f_min")):
        v = fb.scalar(name, value, "Hz")
        w = want[name]
        if _near(v, w):
            continue
        if 0 < v < 1:
            hint = "give the rate in Hz, 1 / T, not the period in s"
        elif _near(v, want[other]):
            hint = ("that is the rate without delay: with the delay the applied torque u_{k-1} is "
                    "a state, A_d = [[F, G], [-K, 0]]" if name == "f_min_delay" else
                    "that is the rate with the delay: without it the loop is F - G K")
        elif name == "f_min" and _near(v, want["f_min_at_pi"]):
            hint = ("that is the rate at q2 = pi, the easiest angle: scan q2 over [0, pi] and keep "
                    "the highest rate")
        elif v < w:
            hint = ("the loop is unstable at that rate for some q2: check the spectral radius "
                    "max |eig(A_d)| < 1 at every q2 in [0, pi]")
        else:
            hint = ("the loop is already stable at lower rates: bisect on the period between a "
                    "stable and an unstable one")
        fb.fail(name, want=f"{w:.4g} Hz (rtol {EX8_RTOL:g})", got=f"{v:.4g} Hz", hint=hint)
    q = fb.scalar("q2_worst", q2_worst, "rad")
    if abs(abs(math.remainder(q, 2 * math.pi)) - want["q2_worst"]) > _Q2_TOL + 1e-12:
        fb.fail("q2_worst", want=f"{want['q2_worst']:.3g} rad (within 5 degrees, mod 2 pi)",
                got=f"{q:.3g} rad", hint="the fastest mode belongs to the smallest eigenvalue "
                "of M(q2): where is it smallest?")
    fb.ok()
