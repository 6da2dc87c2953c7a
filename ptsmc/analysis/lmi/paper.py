r"""The paper's LMI (eq. 57-65) in picos and its audit.

1. **The paper's problem, eq. (64)-(65).** Minimise ``beta = 1/gamma^2`` subject to

   .. math::  \begin{bmatrix} P A_I - X C + A_I^T P - C^T X^T + I & P \\ P & -\beta I \end{bmatrix}
              \prec 0, \quad P \succ 0, \quad \beta > 0,

   ``A_I = [[0, I], [0, 0]]``, ``C = I``, ``X = P K``, ``K = [[0, 0], [Kp, 0]]``. Strict
   inequalities become ``<< -eps I``, ``>> eps I``, ``beta >= eps`` (``eps`` explicit, > 0).

   *The structure is an interpretation.* The paper's (64) leaves X a free variable and recovers
   ``K = P^-1 X`` afterwards (eq. 65); nothing in (64) forces that K to be a proportional gain.
   Keeping ``X = P K`` with ``K = [[0, 0], [Kp, 0]]`` is our reading of what Theorem 3 needs for
   a P controller (a sound one); it is not the paper's problem as printed.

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

2. **Solver-independent proof** of infeasibility: :func:`anew_eigenvalues`,
   :func:`eq49_on_eigenvectors` (the eigenvector argument) and a dual (Farkas) certificate,
   :func:`infeasibility_certificate` / :func:`check_infeasibility_certificate`, checked in numpy.

   *The dual certificate* (derived in notebook 04, section 3, step 4). With the LMI written as
   ``F0 + F_P(P) + beta F_b < 0``, ``F0 = diag(I, 0)``, ``F_P(P) = [[P A + A^T P, P], [P, 0]]``,
   ``F_b = diag(0, -I)``: ``Z >= 0``, ``W >= 0``,
   ``u >= 0`` with ``<Z, F_P(E)> = <W, E>`` for every symmetric E, ``<Z, F_b> = u`` and
   ``<Z, F0> >= 0`` exclude every (P, beta); an eigenpair of ``A_new`` with ``Re lambda >= 0``
   gives one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import picos as pc

from ptsmc._util.validate import positive_float, square_matrix, symmetric_matrix
from ptsmc.analysis.lmi.sdp import (
    N_JOINTS,
    LMIInfeasible,
    check_eps,
    check_solver,
    gain_pair,
    solve,
    variable_value,
)
from ptsmc.errors import InputError
from ptsmc.problem.linear import closed_loop_matrix

__all__ = [
    "DualCertificate",
    "LMIInfeasible",
    "PaperLMIResult",
    "anew",
    "anew_eigenvalues",
    "CERTIFICATE_FORM",
    "check_infeasibility_certificate",
    "diagonal_kp_certificate",
    "eq49_on_eigenvectors",
    "infeasibility_proof",
    "infeasibility_certificate",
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
        Diagonal of Kp [N m/rad], >= 0 (as in ``gains.toml``; kp = 0 gives a double
        eigenvalue 0, as far from Hurwitz as any other kp).

    Returns
    -------
    ndarray, shape (4, 4)
    """
    k = gain_pair(kp, "kp")  # >= 0, as gains.toml allows
    return closed_loop_matrix(np.eye(2), np.diag(k), np.zeros((2, 2)))


def anew_eigenvalues(kp) -> np.ndarray:
    """Eigenvalues of ``A_new``, eq. (43): exactly ``+-j sqrt(kp_i)``, never in the open left half.

    Parameters
    ----------
    kp : float or pair of float
        Diagonal of Kp, > 0.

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
# A dual (theorem-of-alternatives) certificate of infeasibility, checked in numpy
# --------------------------------------------------------------------------------------------


def _sym_basis(n: int):
    for i in range(n):
        for j in range(i, n):
            E = np.zeros((n, n))
            E[i, j] = E[j, i] = 1.0
            yield E


@dataclass(frozen=True)
class DualCertificate:
    """A Farkas certificate that ``F(P, beta) < 0, P > 0, beta > 0`` has no solution (module doc).

    Attributes
    ----------
    Z : ndarray, shape (2n, 2n)
        Dual matrix of the LMI block, ``>= 0``.
    W : ndarray, shape (n, n)
        Dual matrix of ``P > 0``, ``>= 0``.
    u : float
        Dual of ``beta > 0``, ``>= 0``.
    eigenvalue : complex
        The eigenvalue of A it was built from (``Re >= 0``); NaN for a solver's dual.
    """

    Z: np.ndarray = field(repr=False)
    W: np.ndarray = field(repr=False)
    u: float
    eigenvalue: complex


@dataclass(frozen=True)
class DualCheck:
    """Numerical check of a :class:`DualCertificate` (numpy only).

    Attributes
    ----------
    Z_min_eig, W_min_eig : float
        Smallest eigenvalues (must be >= -tol).
    u : float
        Must be >= -tol.
    residual : float
        Largest ``|<Z, F_P(E)> - <W, E>|`` over a basis of symmetric E, and ``|<Z, F_b> - u|``
        (must be <= tol): the certificate's defining identities.
    objective : float
        ``<Z, F0>`` (must be > tol).
    valid : bool
        All of the above: infeasibility is proved.
    """

    Z_min_eig: float
    W_min_eig: float
    u: float
    residual: float
    objective: float
    valid: bool


def infeasibility_certificate(A) -> DualCertificate:
    r"""Dual certificate that eq. (49)/(61) has no (P, beta) for the state matrix ``A``.

    Built from an eigenpair ``A v = lambda v`` with the largest real part, which must be
    ``>= 0`` (``A`` not Hurwitz; for ``A_new`` guaranteed by ``trace(A_new) = 0``):
    ``Z = Re(z z^*)``, ``z = (v, 0)``, ``W = 2 Re(lambda) Re(v v^*)``, ``u = 0``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        E.g. :func:`anew` for any Kp, or ``[[0, I], [-Kp, 0]]`` with a non-diagonal Kp.

    Returns
    -------
    DualCertificate

    Raises
    ------
    InputError
        ``A`` is Hurwitz (then eq. 49 may be feasible and no such certificate exists), or not a
        finite square matrix.
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    lam, V = np.linalg.eig(A)
    k = int(np.argmax(lam.real))
    if lam[k].real < -1e-12 * max(1.0, abs(lam[k])):
        raise InputError(f"A is Hurwitz (max real part {lam[k].real:.6g}): no eigenvector "
                         "certificate of infeasibility")
    v = V[:, k] / np.linalg.norm(V[:, k])
    z = np.concatenate([v, np.zeros(n)])
    Z = np.real(np.outer(z, z.conj()))
    W = 2.0 * max(lam[k].real, 0.0) * np.real(np.outer(v, v.conj()))
    return DualCertificate(0.5 * (Z + Z.T), 0.5 * (W + W.T), 0.0, complex(lam[k]))


def check_infeasibility_certificate(A, cert: DualCertificate, tol: float = 1e-9) -> DualCheck:
    """Check a :class:`DualCertificate` for ``F(P, beta) = [[PA + A^TP + I, P], [P, -beta I]]``.

    Independent of any solver: eigenvalues of Z and W, the defining identities over a basis of
    symmetric matrices, and ``<Z, F0> > 0`` (module docstring). A valid certificate proves that
    eq. (61) (and so eq. (49), and problem (64) with ``X = P K`` for this Kp) is infeasible for
    every margin eps >= 0.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The state matrix of the LMI (``A_new`` for problem 64).
    cert : DualCertificate
        ``Z`` (2n x 2n), ``W`` (n x n), ``u``.
    tol : float
        Tolerance of every test (exact certificates pass at 1e-9; a solver's at its accuracy).

    Returns
    -------
    DualCheck
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    Z = symmetric_matrix(cert.Z, "Z", 2 * n)
    W = symmetric_matrix(cert.W, "W", n)
    tol = float(tol)
    res = 0.0
    for E in _sym_basis(n):
        FE = np.block([[E @ A + A.T @ E, E], [E, np.zeros((n, n))]])
        res = max(res, abs(float(np.sum(Z * FE)) - float(np.sum(W * E))))
    Fb = np.block([[np.zeros((n, n)), np.zeros((n, n))], [np.zeros((n, n)), -np.eye(n)]])
    res = max(res, abs(float(np.sum(Z * Fb)) - cert.u))
    F0 = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), np.zeros((n, n))]])
    obj = float(np.sum(Z * F0))
    zmin, wmin = float(np.linalg.eigvalsh(Z).min()), float(np.linalg.eigvalsh(W).min())
    valid = bool(zmin >= -tol and wmin >= -tol and cert.u >= -tol and res <= tol and obj > tol)
    return DualCheck(zmin, wmin, float(cert.u), res, obj, valid)


def diagonal_kp_certificate(kp) -> DualCertificate:
    r"""Build the Farkas certificate of :func:`infeasibility_certificate` for a diagonal Kp, by hand.

    For ``A_new = [[0, I], [-Kp, 0]]`` with diagonal ``Kp`` pick the joint i with the smallest
    ``kp_i``; ``v = (e_i, j sqrt(kp_i) e_i) / sqrt(1 + kp_i)`` is a unit eigenvector for
    ``lambda = j sqrt(kp_i)`` (Re lambda = 0), so ``Z = Re(z z^*)``, ``z = (v, 0)``, is diagonal
    with ``1 / (1 + kp_i)`` at position i and ``kp_i / (1 + kp_i)`` at position n + i,
    ``W = 0`` and ``u = 0``. Written without an eigenvalue solver, its numbers are the same on
    every machine (the eigenvectors of a repeated eigenvalue are not).

    Parameters
    ----------
    kp : float or pair of float
        Diagonal of Kp [N m/rad], >= 0.

    Returns
    -------
    DualCertificate
        ``eigenvalue`` is ``j sqrt(kp_i)``.
    """
    k = gain_pair(kp, "kp")
    n = 2 * N_JOINTS
    i = int(np.argmin(k))
    Z = np.zeros((2 * n, 2 * n))
    Z[i, i] = 1.0 / (1.0 + k[i])
    Z[N_JOINTS + i, N_JOINTS + i] = k[i] / (1.0 + k[i])
    return DualCertificate(Z, np.zeros((n, n)), 0.0, complex(0.0, math.sqrt(k[i])))


#: how the LMI of a :class:`DualCertificate` is formed, for a reader who re-checks it by hand
CERTIFICATE_FORM = (
    "F(P, beta) = F0 + F_P(P) + beta F_b < 0, P > 0, beta > 0 with F0 = diag(I_n, 0_n), "
    "F_P(E) = [[E A + A^T E, E], [E, 0_n]], F_b = diag(0_n, -I_n), n = 4, "
    "A = A_new = [[0, I], [-Kp, 0]]. Z (2n x 2n), W (n x n), u prove infeasibility if Z >= 0, "
    "W >= 0, u >= 0, <Z, F_P(E)> = <W, E> for every symmetric E (the basis E_ij = E_ji = 1), "
    "<Z, F_b> = u and <Z, F0> > 0 (<X, Y> = trace(X^T Y))")


def infeasibility_proof(kp) -> dict:
    """Solver-independent proof that the structured problem (64) is infeasible for diagonal ``kp``.

    Parameters
    ----------
    kp : float or pair of float
        Diagonal of Kp [N m/rad], >= 0.

    Returns
    -------
    dict
        ``argument`` (the eigenvector argument, in words), ``eigenvalues`` of ``A_new`` in
        closed form (``[0, +-sqrt(kp_i)]`` pairs), ``trace_A`` (0), ``eq49_on_eigenvector``
        (``v^* L v`` with L of eq. 49 for P = I, gamma = 1: positive for every P), and
        ``certificate``: the Farkas certificate itself (``A``, ``Z``, ``W``, ``u``,
        :func:`diagonal_kp_certificate`), how its LMI is formed (``form``), and its numpy check
        (``check``: the :class:`DualCheck` fields).
    """
    k = gain_pair(kp, "kp")
    A = anew(k)
    cert = diagonal_kp_certificate(k)
    chk = check_infeasibility_certificate(A, cert)
    ev = sorted((0.0, s * math.sqrt(x)) for x in k for s in (-1.0, 1.0))
    return {"argument": "A_new has eigenvalues on the imaginary axis (trace A_new = 0): for "
                        "A v = j w v, v*(PA + A^T P + gamma^2 PP + I) v = gamma^2 |Pv|^2 + |v|^2 > 0",
            "eigenvalues": [list(z) for z in ev], "trace_A": float(np.trace(A)),
            "eq49_on_eigenvector": float(eq49_on_eigenvectors(np.eye(4), k, 1.0)[:, 0].min()),
            "certificate": {"form": CERTIFICATE_FORM, "A": A.tolist(), "Z": cert.Z.tolist(),
                            "W": cert.W.tolist(), "u": cert.u,
                            "check": {"Z_min_eig": chk.Z_min_eig, "W_min_eig": chk.W_min_eig,
                                      "residual": chk.residual, "objective": chk.objective,
                                      "valid": chk.valid, "tol": 1e-9}}}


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
    solver_dual : DualCertificate or None
        The solver's dual values of the three constraints (LMI block, ``P > 0``, ``beta > 0``) when
        it returned them: for an infeasible problem, its Farkas ray, which
        :func:`check_infeasibility_certificate` checks in numpy.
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
    solver_dual: DualCertificate | None = field(default=None, repr=False)

    @property
    def feasible(self) -> bool:
        """The solver claims an optimal solution and the values are there."""
        return self.claimed_status == "optimal" and self.P is not None

    def design(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the design (Kp diagonal, P) if the solver certified a proportional K, eq. (65).

        Returns
        -------
        kp : ndarray, shape (2,)
        P : ndarray, shape (4, 4)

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
        """JSON-ready summary (the ``paper`` / ``paper_free_X`` entries of ``ptsmc lmi --json``).

        ``status`` is "infeasible" when the solver's problem status is infeasible (cvxopt then
        often *claims* "unknown": that word is kept in ``solver_claimed_status``), else the claimed
        status. An infeasible structured problem carries ``infeasibility_proof``
        (:func:`infeasibility_proof`), which does not depend on the solver.

        Returns
        -------
        dict
        """
        status = "infeasible" if self.problem_status == "infeasible" else self.claimed_status
        out = {"structure": self.structure,
                "kp": None if self.kp is None else self.kp.tolist(),
                "status": status, "solver_claimed_status": self.claimed_status,
                "problem_status": self.problem_status,
                "primal_status": self.primal_status, "beta": self.beta, "gamma": self.gamma,
                "K": None if self.K is None else self.K.tolist(),
                "proportional": self.proportional, "reason": self.reason}
        if status == "infeasible" and self.kp is not None:
            out["infeasibility_proof"] = infeasibility_proof(self.kp)
            if self.solver_dual is not None:
                chk = check_infeasibility_certificate(anew(self.kp), self.solver_dual, tol=1e-6)
                out["infeasibility_proof"]["solver_dual"] = {
                    "Z_min_eig": chk.Z_min_eig, "W_min_eig": chk.W_min_eig, "u": chk.u,
                    "residual": chk.residual, "objective": chk.objective, "valid": chk.valid,
                    "tol": 1e-6,
                    "note": "cvxopt's Farkas ray, normalised to <Z, F0> = 1, checked in numpy"}
        return out


def _is_proportional(K: np.ndarray, rtol: float = 1e-6) -> bool:
    tol = rtol * max(1.0, float(np.max(np.abs(K))))
    off = np.abs(K[:2, :]).max() > tol or np.abs(K[2:, 2:]).max() > tol
    offdiag = abs(K[2, 1]) > tol or abs(K[3, 0]) > tol
    return not (off or offdiag)


def paper_lmi(kp_structure: bool = True, kp=None, eps: float = 1e-6,
              solver: str = "cvxopt") -> PaperLMIResult:
    """Problem (64)-(65) of Theorem 3 in picos, with ``X = P K`` imposed (our interpretation).

    The paper's (64) has X free (``kp_structure=False`` solves that); the structured version is
    the reading that makes K a proportional gain (module docstring).

    ``min beta`` s.t. ``[[P A_I - X C + A_I^T P - C^T X^T + I, P], [P, -beta I]] << -eps I``,
    ``P >> eps I``, ``beta >= eps``, with ``A_I = [[0, I], [0, 0]]``, ``C = I`` and, when
    ``kp_structure``, ``X = P K = [P[:, n:] Kp, 0]`` for the given diagonal ``Kp`` (a linear
    equality in P: see the module docstring for why this is the honest convex encoding).

    Solver statuses (picos): ``claimedStatus`` "optimal" (tolerances met), "unknown" (stopped
    without a verdict it vouches for), "infeasible"; ``problemStatus`` "feasible"/"infeasible"
    is cvxopt's verdict on the problem (for the structured problem: "infeasible" with claimed
    "unknown").

    Parameters
    ----------
    kp_structure : bool
        Keep ``X = P K`` with ``K = [[0, 0], [Kp, 0]]`` (True) or leave X free (False).
    kp : float or pair of float
        Diagonal of Kp, >= 0 as ``gains.toml`` allows: required with ``kp_structure`` (the
        paper's is the proposed law's ``kp``), ignored without.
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
    InputError
        ``eps <= 0``, ``kp`` negative, unknown solver.
    SolverError
        The solver ran out of its iteration or time budget (:func:`ptsmc.analysis.lmi.sdp.solve`).
    """
    eps = check_eps(eps)
    solver = check_solver(solver)
    n = N_JOINTS
    if kp_structure and kp is None:
        raise InputError("paper_lmi(kp_structure=True) needs kp (the diagonal of Kp)")
    k = gain_pair(kp, "kp") if kp_structure else None  # kp >= 0, as gains.toml allows
    A_I = pc.Constant("A_I", closed_loop_matrix(np.eye(n), np.zeros(n), np.zeros(n)))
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
    cons = (prob.add_constraint(pc.block([[top, P], [P, -beta * I2n]]) << -eps * np.eye(4 * n)),
            prob.add_constraint(P >> eps * np.eye(2 * n)),
            prob.add_constraint(beta >= eps))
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
        proportional=None if Kv is None else _is_proportional(Kv), reason=reason,
        solver_dual=_solver_dual(cons) if status["problemStatus"] == "infeasible" else None)


def _solver_dual(cons) -> DualCertificate | None:
    """Return the solver's duals of (LMI, P > 0, beta > 0), normalised to <Z, F0> = 1, or None."""
    try:
        Z, W, u = (np.array(c.dual, dtype=float) for c in cons)
    except (TypeError, ValueError, AttributeError):   # picos raises or returns None when absent
        return None
    n = W.shape[0]
    obj = float(np.trace(Z[:n, :n]))
    if not np.isfinite(obj) or obj <= 0:
        return None
    return DualCertificate(0.5 * (Z + Z.T) / obj, 0.5 * (W + W.T) / obj, float(u.reshape(-1)[0]) / obj,
                           complex("nan"))


def paper_lmi_free_X(eps: float = 1e-6, solver: str = "cvxopt") -> PaperLMIResult:
    """Problem (64)-(65) with X free (the structure ``X = P K`` dropped), eq. (62)-(65).

    What it is: a relaxation whose optimum is ``beta = eps`` (the floor) with a huge, full
    ``K = P^-1 X``, which is not of the form ``[[0, 0], [Kp, 0]]``: not a P controller.

    Parameters
    ----------
    eps : float
        Strictness margin, > 0.
    solver : str
        A picos solver name.

    Returns
    -------
    PaperLMIResult
    """
    return paper_lmi(kp_structure=False, eps=eps, solver=solver)
