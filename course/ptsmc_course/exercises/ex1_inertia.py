"""Exercise 1: the inertia matrix of eq. (66) and the bounds of Assumption 1 (eq. 11)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.plant import Plant
from ptsmc_course.exercises.feedback import RTOL, Feedback, close, fmt

__all__ = ["EX1_ARM", "EX1_Q2_RANGE", "EX1_HIDDEN_RANGES", "check_inertia_bounds"]

#: Exercise 1's arm: lighter than Table 2 [kg, m, N m s, N m] (friction plays no part here).
EX1_ARM = Plant(m1=4.0, m2=2.0, L1=0.6, L2=0.4, v1=0.1, v2=0.1, p1=0.1, p2=0.1, gravity=0.0)
#: its joint-2 range [rad]: -60 deg .. 120 deg
EX1_Q2_RANGE = (-math.pi / 3, 2 * math.pi / 3)
#: the ranges of the autograder's hidden test [rad], none of them the notebook's: one with
#: neither 0 nor pi inside (both extremes at the ends), one on the negative side, one holding 0
#: but not pi, one reaching nearly a full turn (cos q2 near -1 at both ends)
EX1_HIDDEN_RANGES = ((0.5, 2.5), (-2.8, -1.0), (-1.2, 0.4), (-3.1, 3.1))

_KEYS = ("m11", "m12", "m22")
_ENTRIES = {"m11": (0, 0), "m12": (0, 1), "m22": (1, 1)}


def _endpoint_bounds(arm: Plant, lo: float, hi: float) -> dict:
    """Return the bounds from the two ends of the range only (forgetting q2 = 0 or pi)."""
    a, b = arm.mass_matrix([0.0, lo]), arm.mass_matrix([0.0, hi])
    return {k: (min(a[ij], b[ij]), max(a[ij], b[ij])) for k, ij in _ENTRIES.items()}


def _check_bounds(fb: Feedback, M_bounds_of, arm: Plant, q2_range) -> None:
    lo_q, hi_q = q2_range
    call = f"M_bounds_of({lo_q:.6g}, {hi_q:.6g})"
    want_b = arm.inertia_bounds(q2_range)
    full_b = arm.inertia_bounds()
    got = fb.call("M_bounds_of", M_bounds_of, lo_q, hi_q, where=f"as {call}")
    fb.given(call, got, "a dict {'m11': (lo, hi), 'm12': (lo, hi), 'm22': (lo, hi)}")
    if not isinstance(got, Mapping) or set(got) != set(_KEYS):
        keys = sorted(map(str, got)) if isinstance(got, Mapping) else type(got).__name__
        fb.problem(f"{call} should return a dict with keys 'm11', 'm12', 'm22', got {keys}")
    ends = _endpoint_bounds(arm, lo_q, hi_q)
    for key in _KEYS:
        pair = fb.array(f"{call}[{key!r}]", got[key], shape=(2,), expect="(lower, upper)")
        if pair[0] > pair[1]:
            fb.problem(f"{call}[{key!r}] should be (lower, upper), got lower {pair[0]:.6g} > "
                       f"upper {pair[1]:.6g}")
        for k, side in enumerate(("lower", "upper")):
            want = getattr(want_b, key)[k]
            if close(pair[k], want):
                continue
            hint = "M is affine in cos q2: its extremes are where cos q2 is extreme on the range"
            if close(pair[k], getattr(full_b, key)[k]) and not close(want, getattr(full_b, key)[k]):
                hint = ("that is the bound over all q2 (cos q2 = -1 or 1); on this joint range "
                        "cos q2 does not reach that value")
            elif close(pair[k], ends[key][k]):
                hint = ("that is the value at an end of the range, but cos q2 is extreme inside "
                        "it (at q2 = 0 or pi): include the multiples of pi that lie in the range")
            fb.fail(f"the {side} bound of {key.upper()}, {call}[{key!r}][{k}],", want=want,
                    got=pair[k], hint=f"{hint} (rtol {RTOL:g})")


def check_inertia_bounds(M_of, M_bounds_of, *, arm: Plant = EX1_ARM,
                         q2_range: tuple[float, float] = EX1_Q2_RANGE, extra_points: int = 0,
                         extra_ranges=(), seed: int = 1, graded: bool = False) -> None:
    """Exercise 1: ``M_of(q2)`` is M(q) of eq. (66), ``M_bounds_of`` the bounds of eq. (11).

    Parameters
    ----------
    M_of : callable ``M_of(q2: float) -> array_like, shape (2, 2)``
        Inertia matrix of ``arm`` [kg m^2] at joint-2 angle ``q2`` [rad].
    M_bounds_of : callable ``M_bounds_of(q2_lo, q2_hi) -> mapping``
        The bounds over the joint range ``[q2_lo, q2_hi]`` [rad] (within [-pi, pi]): a mapping
        with keys ``"m11"``, ``"m12"``, ``"m22"``, each a pair ``(lower, upper)`` [kg m^2].
    arm : Plant
        The arm of the exercise (default :data:`EX1_ARM`).
    q2_range : pair of float
        Joint-2 range [rad] of the notebook (default :data:`EX1_Q2_RANGE`).
    extra_points : int
        Also compare ``M_of`` at this many seeded random angles over a full turn (the hidden
        test of the autograder uses 50).
    extra_ranges : sequence of pairs
        Also check ``M_bounds_of`` on these ranges [rad] (the hidden test uses
        :data:`EX1_HIDDEN_RANGES`).
    seed : int
        Seed of the extra angles (``numpy.random.default_rng``).
    graded : bool
        Graded mode: messages give the hint, not the expected value.

    Raises
    ------
    ExerciseError
        An entry differs from :meth:`Plant.mass_matrix` by more than rtol 1e-6 (abs 1e-9), or a
        bound from :meth:`Plant.inertia_bounds`.
    InputTypeError
        ``arm`` is not a Plant.
    InputError
        ``q2_range`` or an extra range is not a finite pair low <= high, or ``extra_points`` is
        not an integer >= 0.
    """
    fb = Feedback(1, graded)
    if not isinstance(arm, Plant):
        raise InputTypeError(f"arm must be a Plant, got {type(arm).__name__}")
    ranges = [tuple(q2_range), *(tuple(r) for r in extra_ranges)]
    for r in ranges:
        arm.inertia_bounds(r)  # validates each range (InputError naming q2_range)
    if isinstance(extra_points, bool) or not isinstance(extra_points, int) or extra_points < 0:
        raise InputError(f"extra_points must be an integer >= 0, got {extra_points!r}")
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
            fb.problem(f"M_of({tag}) should be symmetric (M12 = M21), got {fmt(got)}")
        for key in _KEYS:
            i, j = _ENTRIES[key]
            if not close(got[i, j], want[i, j]):
                hint = ("check the constant part, (m1 + m2) L1^2 + m2 L2^2 for M11, m2 L2^2 "
                        "for M12 and M22" if tag == "pi/2" else "check the cos q2 term")
                fb.fail(f"{key.upper()} at q2 = {tag}", want=want[i, j], got=got[i, j],
                        hint=f"{hint} (rtol {RTOL:g})")
    fb.given("M_bounds_of", M_bounds_of, "a function M_bounds_of(q2_lo, q2_hi) returning a dict")
    for r in ranges:
        _check_bounds(fb, M_bounds_of, arm, r)
    fb.ok()
