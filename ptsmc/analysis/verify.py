r"""Independent stability checks: Hurwitz, Lyapunov equation, eq. (31)-(35), and LMI certificates.

Everything here is computed with numpy and python-control, never with the solver (picos/cvxopt)
that produced a certificate, so :mod:`ptsmc.lmi` can re-verify what it returns.

Conventions
-----------
* ``ct.lyap(A, Q)`` solves ``A X + X A^T + Q = 0``; the Lyapunov equation of eq. (31),
  ``P A + A^T P = -Q``, is therefore ``ct.lyap(A.T, Q)``. On a non-Hurwitz ``A`` lyap warns and
  returns garbage, so :func:`lyapunov_P` checks Hurwitz first and raises.
* The certificate block of eq. (61) is ``[[P A + A^T P + I, P], [P, -I / gamma^2]]``; by the Schur
  complement (eq. 60) it is negative definite exactly when eq. (49),
  ``P A + A^T P + gamma^2 P P + I < 0``, holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ptsmc.control.controllers import boundary_layer_gains
from ptsmc.control.linear import closed_loop_matrix
from ptsmc.validate import positive_float, square_matrix, symmetric_matrix

__all__ = [
    "HurwitzCheck",
    "CertificateCheck",
    "SchurDemo",
    "poles",
    "hurwitz_check",
    "is_hurwitz",
    "lyapunov_P",
    "lyapunov_residual",
    "gamma_bound",
    "gamma_ceiling",
    "schur_block",
    "check_certificate",
    "schur_complement_demo",
    "perturbation_ratio",
]


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# Hurwitz and Lyapunov, eq. (29)-(35)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HurwitzCheck:
    """Poles of ``x' = A x`` from python-control and from numpy, and the verdict (eq. 29 i).

    Attributes
    ----------
    poles_control, poles_numpy : ndarray, shape (n,)
        ``ct.ss(A, 0, 0, 0).poles()`` and ``numpy.linalg.eigvals(A)``.
    max_real : float
        Largest real part (numpy) [1/s].
    agree : bool
        Every numpy eigenvalue has a python-control pole within ``1e-8 (1 + |lambda|)``.
    hurwitz : bool
        ``max_real < 0`` by both computations.
    """

    poles_control: np.ndarray
    poles_numpy: np.ndarray
    max_real: float
    agree: bool
    hurwitz: bool


def poles(A) -> np.ndarray:
    """Poles of ``x' = A x`` computed by python-control: ``ct.ss(A, B0, C0, D0).poles()``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.

    Returns
    -------
    ndarray of complex, shape (n,)
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    sys = ct.ss(A, np.zeros((n, 1)), np.zeros((1, n)), np.zeros((1, 1)))
    return np.asarray(sys.poles(), dtype=complex)


def hurwitz_check(A) -> HurwitzCheck:
    """Hurwitz test of eq. (29 i) by python-control and numpy, with their agreement.

    Parameters
    ----------
    A : array_like, shape (n, n)

    Returns
    -------
    HurwitzCheck

    Raises
    ------
    ValueError
        ``A`` is not a finite square matrix.
    """
    A = square_matrix(A, "A")
    pc_ = poles(A)
    pn = np.linalg.eigvals(A).astype(complex)
    dist = np.abs(pn[:, None] - pc_[None, :]).min(axis=1)
    agree = bool(np.all(dist <= 1e-8 * (1.0 + np.abs(pn))))
    hurwitz = bool(np.max(pn.real) < 0 and np.max(pc_.real) < 0)
    return HurwitzCheck(pc_, pn, float(np.max(pn.real)), agree, hurwitz)


def is_hurwitz(A) -> bool:
    """True when every pole of ``x' = A x`` has negative real part (eq. 29 i), by both libraries."""
    return hurwitz_check(A).hurwitz


def lyapunov_P(A, Q=None) -> np.ndarray:
    """Solution P of the Lyapunov equation ``P A + A^T P = -Q``, eq. (31), by python-control.

    Calls ``ct.lyap(A.T, Q)`` (lyap solves ``A X + X A^T + Q = 0``) after checking that ``A`` is
    Hurwitz, since lyap returns garbage otherwise.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Hurwitz state matrix.
    Q : array_like, shape (n, n), optional
        Symmetric positive definite, eq. (32); default the identity.

    Returns
    -------
    ndarray, shape (n, n)
        Symmetric positive definite P, eq. (33).

    Raises
    ------
    ValueError
        ``A`` is not square/finite or not Hurwitz; ``Q`` is not symmetric positive definite of
        ``A``'s size.
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    Q = np.eye(n) if Q is None else symmetric_matrix(Q, "Q", n)
    if np.linalg.eigvalsh(Q).min() <= 0:
        raise ValueError("Q must be positive definite (eq. 32)")
    chk = hurwitz_check(A)
    if not chk.hurwitz:
        raise ValueError(f"A is not Hurwitz (max real part of its eigenvalues {chk.max_real:.6g}); "
                         "the Lyapunov equation (31) has no positive definite solution")
    P = np.asarray(ct.lyap(A.T, Q), dtype=float)
    return 0.5 * (P + P.T)


def lyapunov_residual(A, P, Q=None) -> float:
    """Frobenius norm of ``P A + A^T P + Q``, the residual of eq. (31)."""
    A = square_matrix(A, "A")
    n = A.shape[0]
    P = symmetric_matrix(P, "P", n)
    Q = np.eye(n) if Q is None else symmetric_matrix(Q, "Q", n)
    return float(np.linalg.norm(P @ A + A.T @ P + Q))


def gamma_bound(P, Q) -> float:
    """Largest admissible perturbation gain, eq. (35): ``lambda_min(Q) / (2 lambda_max(P))``.

    The paper's (34)-(35) print ``lambda_min(P)`` but define it as "the maximum eigenvalue of P";
    the bound ``2 x^T P g <= 2 lambda_max(P) gamma |x|^2`` needs the maximum, used here.

    Parameters
    ----------
    P, Q : array_like, shape (n, n)
        Symmetric positive definite.

    Raises
    ------
    ValueError
        Not symmetric, not positive definite, NaN, or mismatched sizes.
    """
    P = symmetric_matrix(P, "P")
    Q = symmetric_matrix(Q, "Q", P.shape[0])
    lp, lq = np.linalg.eigvalsh(P), np.linalg.eigvalsh(Q)
    if lp.min() <= 0:
        raise ValueError(f"P must be positive definite, got lambda_min(P) = {lp.min():.6g}")
    if lq.min() <= 0:
        raise ValueError(f"Q must be positive definite, got lambda_min(Q) = {lq.min():.6g}")
    return float(lq.min() / (2.0 * lp.max()))


def gamma_ceiling(A) -> float:
    r"""Upper bound on any gamma that eq. (49) can certify for ``A``: ``1 / ||A^-1||_2``.

    If ``P A + A^T P + gamma^2 P P + I < 0`` with ``P > 0`` (eq. 49), then along
    ``x' = A x + w``, ``V = x^T P x`` has ``V' < -|x|^2 - gamma^2 |P x|^2 + 2 x^T P w
    <= -|x|^2 + |w|^2 / gamma^2``, so the L2 gain from w to x is below ``1/gamma`` (the
    bounded-real lemma with B = C = I): ``||(j omega I - A)^-1||_2 < 1/gamma`` at every frequency
    omega. At ``omega = 0`` this gives

    .. math::  \gamma < 1 / \|A^{-1}\|_2 .

    It is a *necessary* condition, computed with numpy only (no solver): a certificate whose gamma
    exceeds it is wrong, and an LMI optimum that meets it is the best eq. (49) can do.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.

    Returns
    -------
    float
        ``1 / ||A^-1||_2``; 0.0 when ``A`` is not Hurwitz (eq. 49 then holds for no gamma).

    Raises
    ------
    ValueError
        ``A`` is not a finite square matrix.
    """
    A = square_matrix(A, "A")
    if not hurwitz_check(A).hurwitz:
        return 0.0
    return float(1.0 / np.linalg.norm(np.linalg.solve(A, np.eye(A.shape[0])), 2))


# --------------------------------------------------------------------------------------------
# Certificates, eq. (49), (60)-(61)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CertificateCheck:
    """Independent (numpy) check of a certificate (A, P, gamma) of eq. (49)/(61).

    Attributes
    ----------
    gamma : float
    P_eigs : ndarray, shape (n,)
        Eigenvalues of P (must all be > 0).
    block_eigs : ndarray, shape (2n,)
        Eigenvalues of ``[[P A + A^T P + I, P], [P, -I/gamma^2]]`` (must all be < 0).
    max_block_eig : float
        Largest of ``block_eigs``, the "lmi_max_eig" of the CLI.
    ok : bool
        ``min(P_eigs) > tol`` and ``max_block_eig < -tol``.
    """

    gamma: float
    P_eigs: np.ndarray
    block_eigs: np.ndarray
    max_block_eig: float
    ok: bool


def schur_block(A, P, gamma) -> np.ndarray:
    """The LMI block of eq. (61): ``[[P A + A^T P + I, P], [P, -I / gamma^2]]``, shape (2n, 2n)."""
    A = square_matrix(A, "A")
    n = A.shape[0]
    P = symmetric_matrix(P, "P", n)
    g = positive_float(gamma, "gamma")
    top = P @ A + A.T @ P + np.eye(n)
    S = np.block([[top, P], [P, -np.eye(n) / g**2]])
    return 0.5 * (S + S.T)


def check_certificate(A, P, gamma, tol: float = 0.0) -> CertificateCheck:
    """Check eq. (49) for (A, P, gamma) independently: eigenvalues of P and of the eq. (61) block.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Closed-loop state matrix.
    P : array_like, shape (n, n)
        Symmetric candidate Lyapunov matrix.
    gamma : float
        Perturbation gain, > 0 (``||g(x)|| <= gamma ||x||``).
    tol : float
        Required margin: ``P > tol I`` and block ``< -tol I``.

    Returns
    -------
    CertificateCheck

    Raises
    ------
    ValueError
        Non-square, non-symmetric or non-finite input, mismatched sizes, gamma <= 0.
    """
    S = schur_block(A, P, gamma)
    P = symmetric_matrix(P, "P")
    tol = float(tol)
    pe = np.linalg.eigvalsh(P)
    be = np.linalg.eigvalsh(S)
    ok = bool(pe.min() > tol and be.max() < -tol)
    return CertificateCheck(float(gamma), pe, be, float(be.max()), ok)


@dataclass(frozen=True)
class SchurDemo:
    """Schur complement lemma (eq. 60), negative-definite form, checked numerically.

    For symmetric ``S = [[A, B], [B^T, D]]``: ``S < 0`` iff ``A < 0`` and ``D - B^T A^-1 B < 0``
    (and equally iff ``D < 0`` and ``A - B D^-1 B^T < 0``).

    Attributes
    ----------
    block_max_eig : float
        Largest eigenvalue of S.
    a_max_eig, complement_max_eig : float
        Largest eigenvalues of the (1,1) block A and of ``D - B^T A^-1 B`` (nan when A is not
        negative definite: the complement is then not used).
    d_max_eig, complement_d_max_eig : float
        The same for the (2,2) pivot D and ``A - B D^-1 B^T``.
    block_negative, parts_negative, parts_negative_d : bool
        ``S < 0``; ``A < 0 and its complement < 0``; ``D < 0 and its complement < 0``.
    agree : bool
        The three verdicts coincide (the lemma holds for this S).
    """

    block_max_eig: float
    a_max_eig: float
    complement_max_eig: float
    d_max_eig: float
    complement_d_max_eig: float
    block_negative: bool
    parts_negative: bool
    parts_negative_d: bool
    agree: bool


def schur_complement_demo(S, k: int) -> SchurDemo:
    """Demonstrate the Schur complement lemma of eq. (60) on a symmetric matrix ``S``.

    Parameters
    ----------
    S : array_like, shape (n, n)
        Symmetric matrix, split as ``[[A, B], [B^T, D]]`` with ``A = S[:k, :k]``.
    k : int
        Size of the (1,1) block, ``0 < k < n``.

    Returns
    -------
    SchurDemo

    Raises
    ------
    ValueError
        ``S`` not symmetric/finite/square, or ``k`` out of range.
    """
    S = symmetric_matrix(S, "S")
    n = S.shape[0]
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 < k < n:
        raise ValueError(f"k must be an integer with 0 < k < {n}, got {k!r}")
    A, B, D = S[:k, :k], S[:k, k:], S[k:, k:]
    smax = float(np.linalg.eigvalsh(S).max())
    amax = float(np.linalg.eigvalsh(A).max())
    dmax = float(np.linalg.eigvalsh(D).max())
    cmax = (float(np.linalg.eigvalsh(D - B.T @ np.linalg.solve(A, B)).max())
            if amax < 0 else float("nan"))
    cdmax = (float(np.linalg.eigvalsh(A - B @ np.linalg.solve(D, B.T)).max())
             if dmax < 0 else float("nan"))
    neg = smax < 0
    parts = bool(amax < 0 and cmax < 0)
    parts_d = bool(dmax < 0 and cdmax < 0)
    return SchurDemo(smax, amax, cmax, dmax, cdmax, bool(neg), parts, parts_d,
                     bool(neg == parts == parts_d))


# --------------------------------------------------------------------------------------------
# The perturbed linear system along a trajectory, eq. (29)-(35) and (40)-(45)
# --------------------------------------------------------------------------------------------


def perturbation_ratio(result, row: int, certificate) -> np.ndarray:
    r"""Measured perturbation gain ``||g(x)|| / ||x||`` along a simulated row, eq. (40)-(45).

    Section 4 writes the closed loop as the perturbed linear system ``x' = A x + g(x)`` of
    eq. (29)-(30) and asks for ``||g(x)|| <= gamma ||x||`` with gamma below the bound (35) or the
    certified gamma of eq. (49). Here ``A = A(M(q(t)))`` is the boundary-layer loop of
    :func:`ptsmc.control.linear.closed_loop_matrix` with the gains of
    :func:`ptsmc.control.controllers.boundary_layer_gains` (numpy only, no solver) at the row's
    true inertia, and

    .. math::  x = (e, \dot e), \qquad \dot x = (\dot e, \ddot e), \qquad
               g = \dot x - A(M(q))\,x,

    with ``e'' = qd'' - q''`` from :attr:`ptsmc.simulate.SimulationResult.dde` (eq. 1). A ratio
    above gamma at a sample means the assumption behind the certificate fails there.

    Parameters
    ----------
    result : SimulationResult
        A run with recorded trajectories (``record_every >= 1``).
    row : int
        Row index into ``result.rows``, ``0 <= row < len(result.rows)``.
    certificate : BoundaryLayerCertificate
        Supplies the gains ``kp``, ``h``, ``c`` [pairs] and ``phi`` of ``A(M)``; any object with
        these attributes will do (e.g. the row's :class:`ProposedController`).

    Returns
    -------
    ndarray, shape (T,)
        ``||g(x(t))|| / ||x(t)||`` per recorded sample [1/s]; ``inf`` where ``x = 0`` and
        ``g != 0``, NaN where the state is NaN (a failed row).

    Raises
    ------
    ValueError
        No recorded trajectories, ``row`` out of range, or ``certificate`` lacks a gain.
    """
    if result.x.shape[1] == 0:
        raise ValueError("result has no recorded trajectories; simulate with record_every >= 1")
    n = len(result.rows)
    if isinstance(row, bool) or not isinstance(row, int | np.integer) or not 0 <= row < n:
        raise ValueError(f"row must be an integer in 0..{n - 1}, got {row!r}")
    missing = [k for k in ("kp", "h", "c", "phi") if not hasattr(certificate, k)]
    if missing:
        raise ValueError(f"certificate must have attributes kp, h, c, phi; "
                         f"{type(certificate).__name__} lacks {', '.join(missing)}")
    q = result.q[row]
    ok = np.isfinite(result.x[row]).all(axis=1)
    M = np.full((q.shape[0], 2, 2), np.nan)
    M[ok] = result.rows[row].plant.mass_matrix(q[ok])
    A = np.full((q.shape[0], 4, 4), np.nan)
    kt, kd = boundary_layer_gains(certificate.kp, certificate.h, certificate.c, certificate.phi)
    A[ok] = closed_loop_matrix(M[ok], kt, kd)
    x = np.concatenate([result.e[row], result.de[row]], axis=1)
    xdot = np.concatenate([result.de[row], result.dde[row]], axis=1)
    g = xdot - np.einsum("tij,tj->ti", A, x)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.linalg.norm(g, axis=1) / np.linalg.norm(x, axis=1)
