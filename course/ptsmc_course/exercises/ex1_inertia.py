"""Exercise 1: the inertia matrix of eq. (66) and the bounds of Assumption 1 (eq. 11)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ptsmc.problem.plant import Plant
from ptsmc_course.exercises.feedback import RTOL, Feedback, close

__all__ = ["EX1_ARM", "EX1_Q2_RANGE", "check_inertia_bounds"]

#: Exercise 1's arm: lighter than Table 2 [kg, m, N m s, N m] (friction plays no part here).
EX1_ARM = Plant(m1=4.0, m2=2.0, L1=0.6, L2=0.4, v1=0.1, v2=0.1, p1=0.1, p2=0.1, gravity=0.0)
#: its joint-2 range [rad]: -60 deg .. 120 deg
EX1_Q2_RANGE = (-math.pi / 3, 2 * math.pi / 3)

_KEYS = ("m11", "m12", "m22")
_ENTRIES = {"m11": (0, 0), "m12": (0, 1), "m22": (1, 1)}


def check_inertia_bounds(M_of, M_bounds, *, arm: Plant = EX1_ARM,
                         q2_range: tuple[float, float] = EX1_Q2_RANGE, extra_points: int = 0,
                         seed: int = 1, graded: bool = False) -> None:
    """Exercise 1: ``M_of(q2)`` is M(q) of eq. (66) and ``M_bounds`` the bounds of eq. (11).

    Parameters
    ----------
    M_of : callable ``M_of(q2: float) -> array_like, shape (2, 2)``
        Inertia matrix of ``arm`` [kg m^2] at joint-2 angle ``q2`` [rad].
    M_bounds : mapping with keys ``"m11"``, ``"m12"``, ``"m22"``
        Each a pair ``(lower, upper)`` [kg m^2] over ``q2_range``.
    arm : Plant
        The arm of the exercise (default :data:`EX1_ARM`).
    q2_range : pair of float
        Joint-2 range [rad] (default :data:`EX1_Q2_RANGE`).
    extra_points : int
        Also compare ``M_of`` at this many seeded random angles over a full turn (the hidden
        test of the autograder uses 50).
    seed : int
        Seed of those angles (``numpy.random.default_rng``).
    graded : bool
        Graded mode: messages give the hint, not the expected value.

    Raises
    ------
    ExerciseError
        An entry differs from :meth:`Plant.mass_matrix` by more than rtol 1e-6 (abs 1e-9), or a
        bound from :meth:`Plant.inertia_bounds`.
    ValueError
        ``arm`` is not a Plant, or ``q2_range`` is not a finite pair low <= high.
    """
    fb = Feedback(1, graded)
    if not isinstance(arm, Plant):
        raise ValueError(f"arm must be a Plant, got {type(arm).__name__}")
    want_b = arm.inertia_bounds(q2_range)  # validates q2_range
    if isinstance(extra_points, bool) or not isinstance(extra_points, int) or extra_points < 0:
        raise ValueError(f"extra_points must be an integer >= 0, got {extra_points!r}")
    lo_q, hi_q = q2_range
    points = [(math.pi / 2, "pi/2"), (0.0, "0"), (hi_q, f"{hi_q:.6g}"), (lo_q, f"{lo_q:.6g}"),
              (1.0, "1.0")]
    rng = np.random.default_rng(seed)
    points += [(float(q), f"{q:.6g}") for q in rng.uniform(-math.pi, math.pi, extra_points)]
    fb.given("M_of", M_of, "a function M_of(q2) returning a 2x2 array")
    for q2, tag in points:
        want = arm.mass_matrix([0.0, q2])
        got = fb.array(f"M_of({tag})", fb.call("M_of", M_of, q2), shape=(2, 2),
                       expect="a 2x2 array [kg m^2]")
        if not close(got, got.T):
            fb.problem(f"M_of({tag}) should be symmetric (M12 = M21), got {got.tolist()}")
        for key in _KEYS:
            i, j = _ENTRIES[key]
            if not close(got[i, j], want[i, j]):
                hint = ("check the constant part, (m1 + m2) L1^2 + m2 L2^2 for M11, m2 L2^2 "
                        "for M12 and M22" if tag == "pi/2" else "check the cos q2 term")
                fb.fail(f"{key.upper()} at q2 = {tag}", want=want[i, j], got=got[i, j],
                        hint=f"{hint} (rtol {RTOL:g})")
    fb.given("M_bounds", M_bounds, "a dict {'m11': (lo, hi), 'm12': (lo, hi), 'm22': (lo, hi)}")
    if not isinstance(M_bounds, Mapping) or set(M_bounds) != set(_KEYS):
        keys = sorted(map(str, M_bounds)) if isinstance(M_bounds, Mapping) \
            else type(M_bounds).__name__
        fb.problem(f"M_bounds should be a dict with keys 'm11', 'm12', 'm22', got {keys}")
    full_b = arm.inertia_bounds()
    for key in _KEYS:
        pair = fb.array(f"M_bounds[{key!r}]", M_bounds[key], shape=(2,), expect="(lower, upper)")
        if pair[0] > pair[1]:
            fb.problem(f"M_bounds[{key!r}] should be (lower, upper), got lower {pair[0]:.6g} > "
                       f"upper {pair[1]:.6g}")
        for k, side in enumerate(("lower", "upper")):
            want = getattr(want_b, key)[k]
            if close(pair[k], want):
                continue
            hint = "M is affine in cos q2: its extremes are where cos q2 is extreme on the range"
            if close(pair[k], getattr(full_b, key)[k]) and not close(want, getattr(full_b, key)[k]):
                hint = ("that is the bound over all q2 (cos q2 = -1); on the exercise's joint "
                        "range cos q2 does not reach -1")
            fb.fail(f"the {side} bound of {key.upper()}, M_bounds[{key!r}][{k}],", want=want,
                    got=pair[k], hint=f"{hint} (rtol {RTOL:g})")
    fb.ok()
