r"""The paper's LMI (eq. 57-65) in picos and its audit.

1. **The paper's problem, eq. (64)-(65).** Minimise ``beta = 1/gamma^2`` subject to

   .. math::  \begin{bmatrix} P A_I - X C + A_I^T P - C^T X^T + I & P \\ P & -\beta I \end{bmatrix}
              \prec 0, \quad P \succ 0, \quad \beta > 0,

   ``A_I = [[0, I], [0, 0]]``, ``C = I``, ``X = P K``, ``K = [[0, 0], [Kp, 0]]``. Strict
   inequalities become ``<< -eps I``, ``>> eps I``, ``beta >= eps`` (``eps`` explicit, > 0).

   *How the structure is imposed.* With ``Kp`` unknown, ``X = P K`` is bilinear:
   ``X = [P[:, n:] Kp, 0]``. No exact convex encoding of "``P^-1 X`` has the pattern of K" with
   both unknown is known in general (it is static output feedback through ``C = [I 0]``). Its
   obvious linear consequence, ``X[:, n:] = 0``, is a relaxation, not the paper's problem: it lets
   ``P^-1 X`` grow a top-left block, i.e. a term ``x1' = -K11 x1 + x2`` that no torque can produce
   (cvxopt then returns such a K, with beta near 1), so it proves nothing. The
   encoding used here is exact: ``Kp`` is a given diagonal gain (the paper's 5, 5 by default, or
   any value of a sweep) and ``X = [P[:, n:] Kp, 0]`` is then a *linear* equality in P. For every
   fixed Kp the SDP is the paper's problem exactly; :func:`anew_eigenvalues` and
   :func:`eq49_on_eigenvectors` cover all Kp > 0 analytically (``A_new`` has eigenvalues
   ``+-j sqrt(kp_i)``, so eq. (49) fails for every P). cvxopt reports it infeasible.

   ``kp_structure=False`` (:func:`paper_lmi_free_X`) leaves X free: then ``beta`` runs to its floor
   ``eps`` and ``K = P^-1 X`` is large and full, not a proportional controller.

2. **Proof check** of the fact above: :func:`anew_eigenvalues`, :func:`eq49_on_eigenvectors`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import picos as pc

from ptsmc.analysis.sdp import (
    N_JOINTS,
    LMIInfeasible,
    check_eps,
    check_solver,
    gain_pair,
    solve,
    variable_value,
)
from ptsmc.control.linear import closed_loop_matrix
from ptsmc.errors import InputError
from ptsmc.validate import positive_float, symmetric_matrix

__all__ = [
    "LMIInfeasible",
    "PaperLMIResult",
    "anew",
    "anew_eigenvalues",
    "eq49_on_eigenvectors",
    "paper_lmi",
    "paper_lmi_free_X",
]

# --------------------------------------------------------------------------------------------
# The paper's matrices and the eigenvector argument, eq. (42)-(45), (49), (57)
# --------------------------------------------------------------------------------------------


def anew(kp) -> np.ndarray:
    """``A_new = A_I - K C = [[0, I], [-Kp, 0]]``, eq. (43) and (57); shape (4, 4).

    Parameters
    ----------
    kp : float or pair of float
        Diagonal of Kp [N m/rad], > 0.
    """
    k = gain_pair(kp, "kp", positive=True)
    return closed_loop_matrix(np.eye(2), np.diag(k), np.zeros((2, 2)))


def anew_eigenvalues(kp) -> np.ndarray:
    """Eigenvalues of ``A_new``, eq. (43): exactly ``+-j sqrt(kp_i)``, never in the open left half.

    Returns
    -------
    ndarray of complex, shape (4,)
        ``numpy.linalg.eigvals(anew(kp))`` sorted by imaginary part.
    """
    ev = np.linalg.eigvals(anew(kp))
    return ev[np.argsort(ev.imag)]


def eq49_on_eigenvectors(P, kp, gamma) -> np.ndarray:
    r"""Eq. (49) evaluated on the eigenvectors of ``A_new``: why it fails for *every* P.

    For ``A v = j w v`` (w real) and symmetric P, ``v^* (P A + A^T P) v = j w v^*P v - j w v^*P v
    = 0``, hence

    .. math:: v^*(P A + A^T P + \gamma^2 P P + I) v = \gamma^2 |P v|^2 + |v|^2 > 0,

    so the matrix of eq. (49) is never negative definite.

    Parameters
    ----------
    P : array_like, shape (4, 4)
        Any symmetric matrix.
    kp : float or pair of float
        Diagonal of Kp, > 0.
    gamma : float
        > 0.

    Returns
    -------
    ndarray, shape (4, 2)
        Per eigenvector (unit norm): column 0 the real part of ``v^* L v`` with L the matrix of
        eq. (49), column 1 ``gamma^2 |P v|^2 + |v|^2``. The columns agree and are > 0.
    """
    P = symmetric_matrix(P, "P", 4)
    g = positive_float(gamma, "gamma")
    A = anew(kp)
    L = P @ A + A.T @ P + g**2 * P @ P + np.eye(4)
    _, V = np.linalg.eig(A)
    out = np.empty((4, 2))
    for i in range(4):
        v = V[:, i] / np.linalg.norm(V[:, i])
        out[i, 0] = float(np.real(np.conj(v) @ L @ v))
        out[i, 1] = float(g**2 * np.linalg.norm(P @ v) ** 2 + np.linalg.norm(v) ** 2)
    return out


# --------------------------------------------------------------------------------------------
# The paper's problem (64)-(65)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PaperLMIResult:
    """Outcome of problem (64)-(65) as the solver reports it (values only when valued).

    Attributes
    ----------
    structure : str
        ``"X = P[:, n:] Kp (Kp given)"`` or ``"X free"``.
    kp : ndarray or None
        The Kp used for the structured problem.
    claimed_status, problem_status, primal_status : str
        picos ``Solution.claimedStatus``, ``.problemStatus``, ``.primalStatus`` (or a solver error).
    beta, gamma : float or None
        ``beta`` and ``gamma = 1/sqrt(beta)``, eq. (63)-(64).
    P, X, K : ndarray, shape (4, 4), or None
        ``K = P^-1 X`` (``numpy.linalg.solve``).
    proportional : bool or None
        Whether K has the pattern ``[[0, 0], [Kp, 0]]`` with Kp diagonal (rtol 1e-6 of max |K|).
    reason : str
        Why there is no design ("" when the solver claims optimal).
    """

    structure: str
    kp: np.ndarray | None
    claimed_status: str
    problem_status: str
    primal_status: str
    beta: float | None
    gamma: float | None
    P: np.ndarray | None = field(repr=False)
    X: np.ndarray | None = field(repr=False)
    K: np.ndarray | None = field(repr=False)
    proportional: bool | None
    reason: str

    @property
    def feasible(self) -> bool:
        """The solver claims an optimal solution and the values are there."""
        return self.claimed_status == "optimal" and self.P is not None

    def design(self) -> tuple[np.ndarray, np.ndarray]:
        """The design (Kp diagonal, P) if the solver certified a proportional K, eq. (65).

        Raises
        ------
        LMIInfeasible
            No optimal solution (with the solver's status words), or K is not ``[[0, 0], [Kp, 0]]``.
        """
        status = {"claimedStatus": self.claimed_status, "problemStatus": self.problem_status,
                  "primalStatus": self.primal_status}
        if not self.feasible:
            raise LMIInfeasible(f"paper LMI ({self.structure}) has no certificate: {self.reason}",
                                status, self.reason)
        if not self.proportional:
            why = "K = P^-1 X is not of the form [[0, 0], [Kp, 0]]: not a P controller"
            raise LMIInfeasible(f"paper LMI ({self.structure}): {why}", status, why)
        return np.diag(self.K[2:, :2]).copy(), self.P

    def to_dict(self) -> dict:
        """JSON-ready summary (the ``paper`` / ``paper_free_X`` entries of ``ptsmc lmi --json``)."""
        return {"structure": self.structure,
                "kp": None if self.kp is None else self.kp.tolist(),
                "status": self.claimed_status, "problem_status": self.problem_status,
                "primal_status": self.primal_status, "beta": self.beta, "gamma": self.gamma,
                "K": None if self.K is None else self.K.tolist(),
                "proportional": self.proportional, "reason": self.reason}


def _is_proportional(K: np.ndarray, rtol: float = 1e-6) -> bool:
    tol = rtol * max(1.0, float(np.max(np.abs(K))))
    off = np.abs(K[:2, :]).max() > tol or np.abs(K[2:, 2:]).max() > tol
    offdiag = abs(K[2, 1]) > tol or abs(K[3, 0]) > tol
    return not (off or offdiag)


def paper_lmi(kp_structure: bool = True, kp=None, eps: float = 1e-6,
              solver: str = "cvxopt") -> PaperLMIResult:
    """Problem (64)-(65) of Theorem 3 in picos, exactly as the paper states it.

    ``min beta`` s.t. ``[[P A_I - X C + A_I^T P - C^T X^T + I, P], [P, -beta I]] << -eps I``,
    ``P >> eps I``, ``beta >= eps``, with ``A_I = [[0, I], [0, 0]]``, ``C = I`` and, when
    ``kp_structure``, ``X = P K = [P[:, n:] Kp, 0]`` for the given diagonal ``Kp`` (a linear
    equality in P: see the module docstring for why this is the honest convex encoding).

    Parameters
    ----------
    kp_structure : bool
        Keep ``X = P K`` with ``K = [[0, 0], [Kp, 0]]`` (True) or leave X free (False).
    kp : float or pair of float
        Diagonal of Kp, > 0: required with ``kp_structure`` (the paper's is the proposed law's
        ``kp``), ignored without.
    eps : float
        Strictness margin, > 0.
    solver : str
        A picos solver name (default ``"cvxopt"``).

    Returns
    -------
    PaperLMIResult
        Does not raise for infeasibility: the status words say it. Use
        :meth:`PaperLMIResult.design` to get gains, which raises :class:`LMIInfeasible`.

    Raises
    ------
    ValueError
        ``eps <= 0``, ``kp`` not positive, unknown solver.
    """
    eps = check_eps(eps)
    solver = check_solver(solver)
    n = N_JOINTS
    if kp_structure and kp is None:
        raise InputError("paper_lmi(kp_structure=True) needs kp (the diagonal of Kp)")
    k = gain_pair(kp, "kp", positive=True) if kp_structure else None
    A_I = pc.Constant("A_I", np.block([[np.zeros((n, n)), np.eye(n)],
                                       [np.zeros((n, n)), np.zeros((n, n))]]))
    C = pc.Constant("C", np.eye(2 * n))
    I2n = pc.Constant("I", np.eye(2 * n))
    P = pc.SymmetricVariable("P", 2 * n)
    beta = pc.RealVariable("beta")
    prob = pc.Problem()
    if kp_structure:
        Kp = pc.Constant("Kp", np.diag(k))
        X = (P[:, n:] * Kp) & pc.Constant("0", np.zeros((2 * n, n)))
        structure = "X = P[:, n:] Kp (Kp given)"
    else:
        X = pc.RealVariable("X", (2 * n, 2 * n))
        structure = "X free"
    top = P * A_I - X * C + A_I.T * P - C.T * X.T + I2n
    prob.add_constraint(pc.block([[top, P], [P, -beta * I2n]]) << -eps * np.eye(4 * n))
    prob.add_constraint(P >> eps * np.eye(2 * n))
    prob.add_constraint(beta >= eps)
    prob.set_objective("min", beta)
    status, reason = solve(prob, solver)
    Pv = variable_value(P) if status["claimedStatus"] == "optimal" else None
    b = float(beta.value) if (Pv is not None and beta.valued) else None
    Xv = np.array(X.value, dtype=float) if Pv is not None else None
    Kv = np.linalg.solve(Pv, Xv) if Pv is not None else None
    if Pv is None and not reason:
        reason = "solver returned no values"
    return PaperLMIResult(
        structure=structure, kp=k, claimed_status=status["claimedStatus"],
        problem_status=status["problemStatus"], primal_status=status["primalStatus"],
        beta=b, gamma=None if b is None else 1.0 / math.sqrt(b), P=Pv, X=Xv, K=Kv,
        proportional=None if Kv is None else _is_proportional(Kv), reason=reason)


def paper_lmi_free_X(eps: float = 1e-6, solver: str = "cvxopt") -> PaperLMIResult:
    """Problem (64)-(65) with X free (the structure ``X = P K`` dropped), eq. (62)-(65).

    What it is: a relaxation whose optimum is ``beta = eps`` (the floor) with a huge, full
    ``K = P^-1 X``, which is not of the form ``[[0, 0], [Kp, 0]]``: not a P controller.
    """
    return paper_lmi(kp_structure=False, eps=eps, solver=solver)
