r"""Exercise 8 of notebook 08: the lowest sample rate that keeps a sampled loop stable.

The student is given the proposed law with other gains than Remark 3 (:data:`EX8_GAINS`) on the
Table 2 arm and finds, by discretising the law's linear region with ZOH (``control.c2d``) and
searching on the spectral radius, the lowest stable sample rate over the elbow range
:data:`EX8_Q2_RANGE`, without and with a one-sample computation delay, and the elbow angle of the
worst case. :func:`check_lowest_rate` recomputes the answer with
:func:`ptsmc.analysis.digital.largest_stable_period` (never with the student's code) and prints
``Exercise 8: correct`` or raises :class:`~ptsmc.teaching.exercises.ExerciseError` naming the
variable, the expected value with its tolerance, and a hint.
"""

from __future__ import annotations

import math

import numpy as np

from ptsmc.analysis.digital import largest_stable_period
from ptsmc.control.controllers import ProposedController
from ptsmc.model.plant import Plant
from ptsmc.teaching.exercises import ExerciseError

__all__ = ["EX8_GAINS", "EX8_Q2_RANGE", "EX8_RTOL", "exercise8_controller", "exercise8_answer",
           "check_lowest_rate"]

#: Exercise 8: the proposed law with a wider layer and a smaller h than Remark 3
#: (kp [N m/rad], h [N m], c [1/s], phi [rad/s]): Kp_eff = 2005 N m/rad, Kd_eff = 500 N m s/rad.
EX8_GAINS = {"kp": (5.0, 5.0), "h": (40.0, 40.0), "c": (4.0, 4.0), "phi": 0.08}
#: the elbow range to cover [rad] (M depends on cos q2: 0..pi is the whole circle)
EX8_Q2_RANGE = (0.0, math.pi)
#: relative tolerance on the rates (a grid of 5 degree steps and a 1e-3 bisection pass)
EX8_RTOL = 1e-2
_N = 8
_GRID = np.linspace(*EX8_Q2_RANGE, 37)


def exercise8_controller() -> ProposedController:
    """The law of exercise 8 (:data:`EX8_GAINS`)."""
    return ProposedController(**EX8_GAINS)


def exercise8_answer(plant: Plant) -> dict[str, float]:
    """The expected answers on ``plant``: ``f_min``, ``f_min_delay`` [Hz], ``q2_worst`` [rad]."""
    ctrl = exercise8_controller()
    a = largest_stable_period(plant, ctrl, 0, _GRID)
    b = largest_stable_period(plant, ctrl, 1, _GRID)
    best = largest_stable_period(plant, ctrl, 0, [EX8_Q2_RANGE[1]])
    return {"f_min": a.rate, "f_min_delay": b.rate, "q2_worst": a.q2,
            "f_min_best_q2": best.rate}


def _fail(msg: str):
    raise ExerciseError(f"Exercise {_N}: {msg}")


def _number(name: str, value, unit: str) -> float:
    if value is None:
        _fail(f"{name} is None -- fill in the cell above")
    if isinstance(value, bool | np.bool_):
        _fail(f"{name} should be a number [{unit}], got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        _fail(f"{name} should be a number [{unit}], got {type(value).__name__} {value!r}")
    if not math.isfinite(v):
        _fail(f"{name} should be finite [{unit}], got {v}")
    return v


def check_lowest_rate(f_min, f_min_delay, q2_worst, plant: Plant, graded: bool = False) -> None:
    """Exercise 8: the lowest stable sample rates of the law :data:`EX8_GAINS`, worst over q2.

    Parameters
    ----------
    f_min, f_min_delay : float
        The student's lowest stable rate [Hz] without and with a one-sample computation delay,
        worst over :data:`EX8_Q2_RANGE`; within :data:`EX8_RTOL`.
    q2_worst : float
        The elbow angle [rad] of the worst case (mod 2 pi, either sign: M depends on cos q2).
    plant : Plant
        The Table 2 arm the notebook uses.
    graded : bool
        Autograder mode: the messages give the hint but not the expected value.

    Raises
    ------
    ExerciseError
        A value is missing, of the wrong kind, or outside the tolerance; the message says why.
    """
    if not isinstance(plant, Plant):
        raise TypeError(f"plant must be a Plant, got {type(plant).__name__}")
    want = exercise8_answer(plant)
    for name, value, key in (("f_min", f_min, "f_min"), ("f_min_delay", f_min_delay,
                                                          "f_min_delay")):
        v = _number(name, value, "Hz")
        w = want[key]
        if abs(v - w) <= EX8_RTOL * w:
            continue
        exp = "" if graded else f" {w:.4g} Hz (rtol {EX8_RTOL:g}),"
        if 0 < v < 1:
            hint = "give the rate in Hz, 1 / T, not the period in s"
        elif key == "f_min_delay" and abs(v - want["f_min"]) <= EX8_RTOL * want["f_min"]:
            hint = ("that is the rate without delay: with the delay the applied torque u_{k-1} is "
                    "a state, A_d = [[F, G], [-K, 0]]")
        elif key == "f_min" and abs(v - want["f_min_delay"]) <= EX8_RTOL * want["f_min_delay"]:
            hint = "that is the rate with the delay: without it the loop is F - G K"
        elif key == "f_min" and abs(v - want["f_min_best_q2"]) <= EX8_RTOL * want["f_min_best_q2"]:
            hint = ("that is the rate at q2 = pi, the easiest case: scan q2 over [0, pi] and keep "
                    "the highest rate")
        elif v < w:
            hint = ("the loop is unstable at that rate for some q2: check the spectral radius "
                    "max |eig(A_d)| < 1 at every q2 in [0, pi]")
        else:
            hint = ("the loop is already stable at lower rates: bisect on the period between a "
                    "stable and an unstable one")
        _fail(f"{name} should be{exp} got {v:.4g} Hz -- {hint}")
    q = _number("q2_worst", q2_worst, "rad")
    dist = abs(abs(math.remainder(q, 2 * math.pi)) - want["q2_worst"])
    if dist > math.radians(5.0) + 1e-9:
        exp = "" if graded else f" {want['q2_worst']:.3g} rad (within 5 degrees, mod 2 pi),"
        _fail(f"q2_worst should be{exp} got {q:.3g} rad -- the fastest mode belongs to the "
              "smallest eigenvalue of M(q2): where is it smallest?")
    print(f"Exercise {_N}: correct")
