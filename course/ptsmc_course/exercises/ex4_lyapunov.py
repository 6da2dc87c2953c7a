"""Exercise 4: a Lyapunov LMI in PICOS and its certificate (eq. 31-35)."""

from __future__ import annotations

import math

import numpy as np

from ptsmc.errors import InputError
from ptsmc_course.exercises.feedback import Feedback, close, fmt

__all__ = ["EX4_A", "EX4_EPS", "EX4_HIDDEN_A", "check_lyapunov_lmi"]

#: a lightly damped joint, e'' + 0.5 e' + 2 e = 0
EX4_A = np.array([[0.0, 1.0], [-2.0, -0.5]])
EX4_A.setflags(write=False)
#: strictness margin of the LMI
EX4_EPS = 1e-6
#: the autograder's hidden test: a third-order chain with poles -1, -2, -3 (companion form of
#: (s + 1)(s + 2)(s + 3) = s^3 + 6 s^2 + 11 s + 6), a matrix the notebook never uses
EX4_HIDDEN_A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-6.0, -11.0, -6.0]])
EX4_HIDDEN_A.setflags(write=False)


def _gamma_hint(got: float, P: np.ndarray, Q: np.ndarray) -> str:
    """Return the hint for a wrong gamma: recognise the usual slips of eq. (35)."""
    lp, lq = np.linalg.eigvalsh(P), np.linalg.eigvalsh(Q)
    slips = [
        (lq.min() / lp.max(), "eq. (35) has a factor 2 in the denominator: "
                              "lambda_min(Q) / (2 lambda_max(P))"),
        (lq.min() / (2.0 * lp.min()), "divide by the largest eigenvalue of P, not the smallest"),
        (lq.max() / (2.0 * lp.max()), "take the smallest eigenvalue of Q, not the largest"),
        (lp.min() / (2.0 * lq.max()), "P and Q are swapped: lambda_min(Q) / (2 lambda_max(P))"),
        (1.0 / (2.0 * lp.max()), "Q is -(A^T P + P A) for your P, not the identity"),
    ]
    for value, text in slips:
        if close(got, value, rtol=1e-4):
            return text
    return ("eq. (35): lambda_min(Q) / (2 lambda_max(P)) with Q = -(A^T P + P A) for the P your "
            "function returns")


def check_lyapunov_lmi(lyapunov_lmi, *, A=EX4_A, eps: float = EX4_EPS, optimal: bool = False,
                       graded: bool = False) -> None:
    """Exercise 4: ``lyapunov_lmi(A, eps)`` certifies A^T P + P A < 0, P > 0 (numpy eigenvalues).

    Parameters
    ----------
    lyapunov_lmi : callable ``lyapunov_lmi(A, eps) -> (status, P, gamma)``
        Poses and solves the LMI in PICOS for a Hurwitz ``A`` (ndarray, shape (n, n)) and
        returns ``solution.claimedStatus`` (str, must be ``"optimal"``), ``P`` (array, shape
        (n, n)) and ``gamma`` (float), eq. (35) for this P:
        ``lambda_min(Q) / (2 lambda_max(P))`` with ``Q = -(A^T P + P A)``.
    A : ndarray, shape (n, n)
        The Hurwitz matrix to call it with (default :data:`EX4_A`; the hidden test uses
        :data:`EX4_HIDDEN_A`).
    eps : float
        Strictness margin: eigenvalues of P must be >= eps / 2 and of A^T P + P A <= -eps / 2
        (half the margin, for solver round-off).
    optimal : bool
        Also check that P minimises tr P subject to A^T P + P A <= -I: it must equal the
        solution of the Lyapunov equation A^T P + P A = -I (python-control ``lyap(A.T, I)``)
        within 1e-4 max|P| (the autograder's hidden test).
    graded : bool
        Graded mode: the hint, not the expected value.

    Raises
    ------
    ExerciseError
        A stub or a failing call, a wrong status, P not symmetric (abs 1e-8 max|P|), not
        positive definite, not a certificate, not the minimiser (``optimal``), or ``gamma`` off
        by more than rtol 1e-4.
    InputError
        A bad ``A`` (not a finite square matrix) or ``eps`` (not a finite number > 0).
    """
    from ptsmc.analysis.lmi.verify import gamma_bound as eq35

    fb = Feedback(4, graded)
    if isinstance(eps, bool) or not isinstance(eps, int | float | np.floating) \
            or not (math.isfinite(eps) and eps > 0):
        raise InputError(f"eps must be a finite number > 0, got {eps!r}")
    A = np.asarray(A, float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or not np.all(np.isfinite(A)):
        raise InputError(f"A must be a finite square matrix, got shape {A.shape}")
    n = A.shape[0]
    rows = ", ".join("[" + ", ".join(f"{v:g}" for v in row) + "]" for row in A)
    where = f"lyapunov_lmi(A, {eps:g}) for A = [{rows}]"
    fb.given("lyapunov_lmi", lyapunov_lmi, "a function lyapunov_lmi(A, eps) -> (status, P, gamma)")
    out = fb.call("lyapunov_lmi", lyapunov_lmi, A.copy(), eps, where=f"as {where}")
    fb.given(where, out, "a tuple (status, P, gamma)")
    if not isinstance(out, tuple | list) or len(out) != 3:
        fb.problem(f"{where} should return a tuple (status, P, gamma), got "
                   f"{type(out).__name__}{f' of length {len(out)}' if hasattr(out, '__len__') else ''}")
    status, P_got, gamma_got = out
    fb.given(f"the status from {where}", status, "the solution's claimedStatus, a string")
    if str(status) != "optimal":
        fb.problem(f"the status from {where} should be 'optimal' (picos solution.claimedStatus), "
                   f"got {status!r} -- read the status before reading P.value")
    P = fb.array(f"P from {where}", P_got, shape=(n, n))
    scale = max(1.0, float(np.max(np.abs(P))))
    if not np.all(np.abs(P - P.T) <= 1e-8 * scale):
        fb.problem(f"P from {where} should be symmetric (|P - P^T| <= 1e-8 max|P|), got "
                   f"{fmt(P)} -- use picos.SymmetricVariable")
    P = 0.5 * (P + P.T)
    lam_p = np.linalg.eigvalsh(P)
    if lam_p.min() < eps / 2:
        fb.problem(f"P from {where} should be positive definite (eigenvalues >= {eps / 2:g}), "
                   f"its eigenvalues are {fmt(lam_p)} -- add the constraint P >> eps I")
    L = A.T @ P + P @ A
    lam_l = np.linalg.eigvalsh(0.5 * (L + L.T))
    if lam_l.max() > -eps / 2:
        hint = ""
        Lw = A @ P + P @ A.T
        if np.linalg.eigvalsh(0.5 * (Lw + Lw.T)).max() < 0:
            hint = (" -- P solves A P + P A^T < 0, the transposed inequality (with "
                    "control.lyap, call lyap(A.T, Q))")
        fb.problem(f"A^T P + P A should be negative definite (eigenvalues <= {-eps / 2:g}); its "
                   f"eigenvalues for the P from {where} are {fmt(lam_l)}{hint}")
    if optimal:
        import control as ct

        want_p = ct.lyap(A.T, np.eye(n))
        if not np.all(np.abs(P - want_p) <= 1e-4 * max(1.0, float(np.max(np.abs(want_p))))):
            fb.fail(f"P from {where}", want=want_p, got=P,
                    why=" (the minimiser of tr P: A^T P + P A = -I)",
                    hint="minimise tr P subject to A^T P + P A << -I and P >> eps I")
    got = fb.scalar(f"gamma from {where}", gamma_got)
    Q = -0.5 * (L + L.T)
    gamma = eq35(P, Q)
    if not close(got, gamma, rtol=1e-4):
        fb.fail(f"gamma from {where}", want=f"lambda_min(Q) / (2 lambda_max(P)) = {gamma:.6g}",
                got=got, hint=f"{_gamma_hint(got, P, Q)} (rtol 1e-4)")
    fb.ok()
