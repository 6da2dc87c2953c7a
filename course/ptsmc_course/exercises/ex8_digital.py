r"""Exercise 8 (notebook 08): the lowest sample rate that keeps a sampled loop stable.

The student writes ``lowest_rate(gains, q2, delay)``: for the proposed law with the gains
``gains`` on the arm of the data set, the lowest sample rate [Hz] at which its linear region,
discretised with ZOH (``control.c2d``), is stable at the elbow angle ``q2``, without or with a
one-sample computation delay (found by searching on the spectral radius). With it the student
reports, for the gains :data:`EX8_GAINS`, the lowest stable rate over the elbow range
:data:`EX8_Q2_RANGE` without and with the delay and the worst elbow angle.
:func:`check_lowest_rate` recomputes every answer with
:func:`ptsmc.analysis.digital.largest_stable_period` (never with the student's code); the
autograder's hidden test calls the student's function with :data:`EX8_HIDDEN_GAINS` at angles the
notebook does not use.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ptsmc.problem.linear import Q2_GRID
from ptsmc_course.exercises.feedback import Feedback

__all__ = ["EX8_GAINS", "EX8_HIDDEN_GAINS", "EX8_Q2_RANGE", "EX8_RTOL", "exercise8_controller",
           "exercise8_answer", "check_lowest_rate"]

#: the proposed law with a wider layer and a smaller h than Remark 3 (kp [N m/rad], h [N m],
#: c [1/s], phi [rad/s]): Kp_eff = kp + h c / phi = 2005 N m/rad, Kd_eff = h / phi = 500 N m s/rad
EX8_GAINS = {"kp": (5.0, 5.0), "h": (40.0, 40.0), "c": (4.0, 4.0), "phi": 0.08}
#: the gains of the autograder's hidden test, unequal joints (the notebook never uses them):
#: Kp_eff = (610, 603) N m/rad, Kd_eff = (100, 200) N m s/rad
EX8_HIDDEN_GAINS = {"kp": (10.0, 3.0), "h": (20.0, 40.0), "c": (6.0, 3.0), "phi": 0.2}
#: the elbow range to cover [rad] (M depends on cos q2: 0..pi is the whole circle)
EX8_Q2_RANGE = (0.0, math.pi)
#: relative tolerance on the rates (a grid of 20 degree steps and a 1e-3 bisection pass)
EX8_RTOL = 1e-2
#: tolerance on the worst elbow angle [rad]
_Q2_TOL = math.radians(5.0)
#: the package's elbow grid over EX8_Q2_RANGE (5 degree steps)
_GRID = Q2_GRID
#: where the function itself is compared: (q2 [rad], delay) for the notebook's gains and for
#: the hidden test's
_POINTS = ((0.0, 0), (0.0, 1), (math.pi / 2, 0), (math.pi, 1))
_HIDDEN_POINTS = ((0.3, 0), (0.3, 1), (2.2, 0), (2.2, 1))


def exercise8_controller(gains=None):
    """Build the law of exercise 8, a ProposedController.

    Parameters
    ----------
    gains : mapping, optional
        ``kp``, ``h``, ``c`` (pairs) and ``phi``; default :data:`EX8_GAINS`.

    Returns
    -------
    ProposedController
    """
    from ptsmc.problem.controllers import ProposedController

    return ProposedController(**(EX8_GAINS if gains is None else dict(gains)))


def _rate(plant, gains, q2: float, delay: int) -> float:
    return _rate_cached(plant, tuple((k, tuple(np.ravel(v))) for k, v in sorted(gains.items())),
                        float(q2), int(delay))


@functools.lru_cache(maxsize=64)
def _rate_cached(plant, gains: tuple, q2: float, delay: int) -> float:
    from ptsmc.analysis.digital import largest_stable_period

    g = {k: (v[0] if k == "phi" else v) for k, v in gains}
    return largest_stable_period(plant, exercise8_controller(g), delay, [q2]).rate


def exercise8_answer(plant) -> dict[str, float]:
    """Compute the expected answers on ``plant`` for :data:`EX8_GAINS`.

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
    return dict(_answer_cached(plant))


@functools.lru_cache(maxsize=4)
def _answer_cached(plant) -> dict[str, float]:
    from ptsmc.analysis.digital import largest_stable_period

    ctrl = exercise8_controller()
    a = largest_stable_period(plant, ctrl, 0, _GRID)
    b = largest_stable_period(plant, ctrl, 1, _GRID)
    return {"f_min": a.rate, "f_min_delay": b.rate, "q2_worst": a.q2,
            "f_min_at_pi": _rate(plant, EX8_GAINS, EX8_Q2_RANGE[1], 0)}


def _near(v: float, w: float) -> bool:
    return abs(v - w) <= EX8_RTOL * w


def _rate_hint(v: float, w: float, other: float, delay: int) -> str:
    """Return the hint for a wrong rate ``v`` (right ``w``; the other delay's rate ``other``)."""
    if v > 0 and _near(1.0 / v, w):
        return "give the rate in Hz, 1 / T, not the period in s"
    if _near(v, other):
        return ("that is the rate without delay: with the delay the applied torque u_{k-1} is a "
                "state, A_d = [[F, G], [-K, 0]]" if delay else
                "that is the rate with the delay: without it the loop is F - G K")
    if _near(v, 2 * math.pi * w) or _near(v, w / (2 * math.pi)):
        return "a rate in Hz is 1 / T, not an angular frequency 2 pi / T"
    if v < w:
        return ("the loop is unstable at that rate: check the spectral radius max |eig(A_d)| < 1 "
                "and take the first period where it reaches 1")
    return ("the loop is already stable at lower rates: bisect on the period between a stable "
            "and an unstable one")


def _check_function(fb: Feedback, lowest_rate, plant, gains, points, label: str) -> None:
    for q2, delay in points:
        call = f"lowest_rate({label}, q2={q2:.4g}, delay={delay})"
        v = fb.scalar(call, fb.call("lowest_rate", lowest_rate, dict(gains), q2, delay,
                                    where=f"as {call}"), "Hz")
        w = _rate(plant, gains, q2, delay)
        if not _near(v, w):
            other = _rate(plant, gains, q2, 1 - delay)
            hint = _rate_hint(v, w, other, delay)
            if gains != EX8_GAINS and _near(v, _rate(plant, EX8_GAINS, q2, delay)):
                hint = ("that is the rate of EX8_GAINS: build the loop from the gains the "
                        "function is given")
            fb.fail(call, want=f"{w:.4g} Hz (rtol {EX8_RTOL:g})", got=f"{v:.4g} Hz", hint=hint)


def check_lowest_rate(lowest_rate, f_min, f_min_delay, q2_worst, *, data, hidden: bool = False,
                      graded: bool = False) -> None:
    """Exercise 8: the lowest stable sample rates of the proposed law's linear region.

    Parameters
    ----------
    lowest_rate : callable ``lowest_rate(gains, q2, delay) -> float``
        The lowest stable rate [Hz] of the law with ``gains`` (a dict ``kp``, ``h``, ``c``:
        pairs, ``phi``: float) at the elbow angle ``q2`` [rad] with ``delay`` samples (0 or 1) of
        computation delay; within :data:`EX8_RTOL` (relative) of the package's.
    f_min, f_min_delay : float
        For :data:`EX8_GAINS`: the lowest stable rate [Hz] without and with the delay, worst
        over :data:`EX8_Q2_RANGE`; within :data:`EX8_RTOL`.
    q2_worst : float
        The elbow angle [rad] of the worst case without delay (mod 2 pi, either sign: M depends
        on cos q2), within 5 degrees.
    data : ptsmc.problem.dataset.Dataset
        Its plant is the arm.
    hidden : bool
        Also call ``lowest_rate`` with :data:`EX8_HIDDEN_GAINS` at other angles (the
        autograder's hidden test).
    graded : bool
        Graded mode: the messages give the hint but not the expected value.

    Raises
    ------
    ExerciseError
        A value is missing, of the wrong kind, or outside the tolerance; the message says why.
    """
    fb = Feedback(8, graded)
    plant = data.plant
    fb.given("lowest_rate", lowest_rate, "a function lowest_rate(gains, q2, delay) -> rate [Hz]")
    _check_function(fb, lowest_rate, plant, EX8_GAINS, _POINTS, "EX8_GAINS")
    if hidden:
        _check_function(fb, lowest_rate, plant, EX8_HIDDEN_GAINS, _HIDDEN_POINTS,
                        f"gains={EX8_HIDDEN_GAINS}")
    want = exercise8_answer(plant)
    for name, value, other, delay in (("f_min", f_min, "f_min_delay", 0),
                                      ("f_min_delay", f_min_delay, "f_min", 1)):
        v = fb.scalar(name, value, "Hz")
        w = want[name]
        if _near(v, w):
            continue
        hint = _rate_hint(v, w, want[other], delay)
        if name == "f_min" and _near(v, want["f_min_at_pi"]):
            hint = ("that is the rate at q2 = pi, the easiest angle: scan q2 over [0, pi] and keep "
                    "the highest rate")
        fb.fail(name, want=f"{w:.4g} Hz (rtol {EX8_RTOL:g})", got=f"{v:.4g} Hz", hint=hint)
    q = fb.scalar("q2_worst", q2_worst, "rad")
    if abs(abs(math.remainder(q, 2 * math.pi)) - want["q2_worst"]) > _Q2_TOL + 1e-12:
        fb.fail("q2_worst", want=f"{want['q2_worst']:.3g} rad (within 5 degrees, mod 2 pi)",
                got=f"{q:.3g} rad", hint="the fastest mode belongs to the smallest eigenvalue "
                "of M(q2): where is it smallest?")
    fb.ok()
