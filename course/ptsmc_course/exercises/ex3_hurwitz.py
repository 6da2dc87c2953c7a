"""Exercise 3: A_new = [[0, I], [-Kp, 0]] of eq. (42) is never Hurwitz (eq. 40-45, 49)."""

from __future__ import annotations

import numpy as np

from ptsmc.problem.linear import closed_loop_matrix
from ptsmc_course.exercises.feedback import Feedback, close, fmt

__all__ = ["EX3_KP_GRID", "a_new", "check_not_hurwitz"]

#: the (kp1, kp2) pairs whose A_new poles the student computes [N m/rad]
EX3_KP_GRID = ((0.5, 0.5), (5.0, 5.0), (55.0, 2.0), (1000.0, 10.0))


def a_new(kp) -> np.ndarray:
    """A_new = [[0, I], [-Kp, 0]] of eq. (42) for Kp = diag(kp).

    Parameters
    ----------
    kp : pair of float
        Proportional gains [N m/rad].

    Returns
    -------
    ndarray, shape (4, 4)
    """
    return closed_loop_matrix(np.eye(2), np.asarray(kp, float), np.zeros(2))


def _same_multiset(got: np.ndarray, want: np.ndarray, tol: float) -> bool:
    rest = list(np.asarray(got, complex))
    for w in np.asarray(want, complex):
        if not rest:
            return False
        d = [abs(r - w) for r in rest]
        k = int(np.argmin(d))
        if d[k] > tol:
            return False
        rest.pop(k)
    return not rest


def check_not_hurwitz(A_new, A_new_poles, any_hurwitz, kp_grid=EX3_KP_GRID, *,
                      extra_kp: int = 0, seed: int = 3, graded: bool = False) -> None:
    """Exercise 3: A_new = [[0, I], [-Kp, 0]] has poles +-j sqrt(kp_i), never Hurwitz.

    Parameters
    ----------
    A_new : callable ``A_new(kp) -> ndarray, shape (4, 4)``
        The matrix of eq. (42) for ``kp = (kp1, kp2)`` [N m/rad].
    A_new_poles : sequence of array_like, shape (4,) each
        Poles of ``A_new(kp)`` for each ``kp`` in ``kp_grid``, in that order.
    any_hurwitz : bool
        Whether any kp > 0 makes A_new Hurwitz.
    kp_grid : sequence of pairs
        Default :data:`EX3_KP_GRID`.
    extra_kp : int
        Also check ``A_new`` at this many seeded random gains (log-uniform 1e-2 .. 1e4; the
        autograder's hidden test).
    seed : int
        Seed of those gains.
    graded : bool
        Graded mode: the hint, not the expected matrix or poles.

    Raises
    ------
    ExerciseError
        Wrong matrix (rtol 1e-6), poles not within 1e-6 (1 + |p|) of python-control's
        ``ss(A).poles()`` (:func:`ptsmc.analysis.lmi.verify.poles`), or a wrong ``any_hurwitz``.
    """
    from ptsmc.analysis.lmi.verify import poles

    fb = Feedback(3, graded)
    fb.given("A_new", A_new, "a function A_new(kp) returning a 4x4 array")
    rng = np.random.default_rng(seed)
    extra = [tuple(float(v) for v in 10.0 ** rng.uniform(-2, 4, 2)) for _ in range(extra_kp)]
    for kp in ((2.0, 7.0), *kp_grid, *extra):
        got = fb.array(f"A_new({kp})", fb.call("A_new", A_new, kp), shape=(4, 4),
                       expect="a 4x4 array")
        want = a_new(kp)
        if not close(got, want):
            hint = "x = (q, q'): rows 1-2 give q', rows 3-4 give q'' = -Kp q"
            plus = want.copy()
            plus[2:, :2] *= -1.0
            if close(got, -want):
                hint = "the sign is flipped"
            elif close(got, plus):
                hint = "q'' = -Kp q: the lower-left block is -Kp, not +Kp"
            elif close(got, want.T):
                hint = "that is the transpose: x = (q, q'), so rows 1-2 are q' and rows 3-4 q''"
            fb.fail(f"A_new({kp})", want=f"[[0, I], [-Kp, 0]] = {want.tolist()}",
                    got=got.tolist(), hint=hint)
    fb.given("A_new_poles", A_new_poles, "a list of arrays of 4 poles, one per kp in EX3_KP_GRID")
    try:
        poles_list = list(A_new_poles)
    except TypeError:
        fb.problem(f"A_new_poles should be a list with one array of 4 poles per kp in "
                   f"EX3_KP_GRID, got {type(A_new_poles).__name__}")
    if len(poles_list) != len(kp_grid):
        fb.problem(f"A_new_poles should have {len(kp_grid)} entries (one per kp in EX3_KP_GRID), "
                   f"got {len(poles_list)}")
    for kp, p in zip(kp_grid, poles_list, strict=True):
        got = fb.array(f"A_new_poles for kp = {kp}", p, shape=(4,), dtype=complex)
        want = poles(a_new(kp))
        tol = 1e-6 * (1.0 + float(np.max(np.abs(want))))
        if not _same_multiset(got, want, tol):
            fb.fail(f"A_new_poles for kp = {kp}", want=f"+-j sqrt(kp_i) = {fmt(want)}", got=got,
                    hint=f"use control.ss(A, B, C, D).poles() (tolerance {tol:.2g})")
    hurwitz = fb.boolean("any_hurwitz", any_hurwitz)
    if hurwitz:
        fb.fail("any_hurwitz", want=False, got=hurwitz,
                why=": det(sI - A_new) = (s^2 + kp1)(s^2 + kp2), so the poles are +-j sqrt(kp_i) "
                    "with real part 0 for every kp",
                hint="Hurwitz needs every real part < 0; look at the real parts of your poles")
    fb.ok()
