"""Exercise 4: a Lyapunov LMI in PICOS and its certificate (eq. 31-35)."""

from __future__ import annotations

import math

import numpy as np

from ptsmc_course.exercises.feedback import Feedback, close

__all__ = ["EX4_A", "EX4_EPS", "check_lyapunov_lmi"]

#: a lightly damped joint, e'' + 0.5 e' + 2 e = 0
EX4_A = np.array([[0.0, 1.0], [-2.0, -0.5]])
EX4_A.setflags(write=False)
#: strictness margin of the LMI
EX4_EPS = 1e-6


def check_lyapunov_lmi(P_lyap, lmi_status, gamma_bound, A=EX4_A, eps: float = EX4_EPS, *,
                       optimal: bool = False, graded: bool = False) -> None:
    """Exercise 4: ``P_lyap`` certifies A^T P + P A < 0, P > 0, checked with numpy eigenvalues.

    Parameters
    ----------
    P_lyap : array_like, shape (n, n)
        The solver's P.
    lmi_status : str
        ``solution.claimedStatus`` of the picos solve; must be ``"optimal"``.
    gamma_bound : float
        eq. (35) for this P: ``lambda_min(Q) / (2 lambda_max(P))`` with ``Q = -(A^T P + P A)``.
    A : ndarray, shape (n, n)
        The Hurwitz matrix of the exercise (default :data:`EX4_A`).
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
        Wrong status, P not symmetric (abs 1e-8 max|P|), not positive definite, not a
        certificate, not the minimiser (``optimal``), or ``gamma_bound`` off by more than
        rtol 1e-4.
    ValueError
        A bad ``A`` or ``eps``.
    """
    from ptsmc.analysis.lmi.verify import gamma_bound as eq35

    fb = Feedback(4, graded)
    if isinstance(eps, bool) or not isinstance(eps, int | float | np.floating) \
            or not (math.isfinite(eps) and eps > 0):
        raise ValueError(f"eps must be a finite number > 0, got {eps!r}")
    A = np.asarray(A, float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or not np.all(np.isfinite(A)):
        raise ValueError(f"A must be a finite square matrix, got shape {A.shape}")
    fb.given("lmi_status", lmi_status, "the solution's claimedStatus, a string")
    if str(lmi_status) != "optimal":
        fb.problem(f"lmi_status should be 'optimal' (picos solution.claimedStatus), got "
                   f"{lmi_status!r} -- read the status before reading P.value")
    P = fb.array("P_lyap", P_lyap, shape=A.shape)
    scale = max(1.0, float(np.max(np.abs(P))))
    if not np.all(np.abs(P - P.T) <= 1e-8 * scale):
        fb.problem(f"P_lyap should be symmetric (|P - P^T| <= 1e-8 max|P|), got {P.tolist()} -- "
                   f"use picos.SymmetricVariable")
    P = 0.5 * (P + P.T)
    lam_p = np.linalg.eigvalsh(P)
    if lam_p.min() < eps / 2:
        fb.problem(f"P_lyap should be positive definite (eigenvalues >= {eps / 2:g}), its "
                   f"eigenvalues are {np.round(lam_p, 6).tolist()} -- add the constraint "
                   f"P >> eps I")
    L = A.T @ P + P @ A
    lam_l = np.linalg.eigvalsh(0.5 * (L + L.T))
    if lam_l.max() > -eps / 2:
        hint = ""
        Lw = A @ P + P @ A.T
        if np.linalg.eigvalsh(0.5 * (Lw + Lw.T)).max() < 0:
            hint = (" -- P solves A P + P A^T < 0, the transposed inequality (with "
                    "control.lyap, call lyap(A.T, Q))")
        fb.problem(f"A^T P + P A should be negative definite (eigenvalues <= {-eps / 2:g}); its "
                   f"eigenvalues for P_lyap are {np.round(lam_l, 6).tolist()}{hint}")
    if optimal:
        import control as ct

        want_p = ct.lyap(A.T, np.eye(A.shape[0]))
        if not np.all(np.abs(P - want_p) <= 1e-4 * max(1.0, float(np.max(np.abs(want_p))))):
            fb.fail("P_lyap", want=want_p, got=P,
                    why=" (the minimiser of tr P: A^T P + P A = -I)",
                    hint="minimise tr P subject to A^T P + P A << -I and P >> eps I")
    got = fb.scalar("gamma_bound", gamma_bound)
    gamma = eq35(P, -0.5 * (L + L.T))
    if not close(got, gamma, rtol=1e-4):
        hint = "Q = -(A^T P + P A) for your P (rtol 1e-4)"
        if close(got, float(np.min(-lam_l) / (2.0 * lam_p.min())), rtol=1e-4):
            hint = "divide by the largest eigenvalue of P, not the smallest"
        fb.fail("gamma_bound", want=f"lambda_min(Q) / (2 lambda_max(P)) = {gamma:.6g}", got=got,
                hint=hint)
    fb.ok()
