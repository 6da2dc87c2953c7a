r"""Independent stability checks: Hurwitz, Lyapunov equation, eq. (31)-(35), and LMI certificates.

Everything here is computed with numpy and python-control, never with the solver (picos/cvxopt)
that produced a certificate, so :mod:`ptsmc.analysis.lmi.design` can re-verify what it returns.

Conventions
-----------
* ``ct.lyap(A, Q)`` solves ``A X + X A^T + Q = 0``; the Lyapunov equation of eq. (31),
  ``P A + A^T P = -Q``, is therefore ``ct.lyap(A.T, Q)``. On a non-Hurwitz ``A`` lyap warns and
  returns garbage, so :func:`lyapunov_P` checks Hurwitz first and raises.
* The certificate block of eq. (61) is ``[[P A + A^T P + I, P], [P, -I / gamma^2]]``; by the Schur
  complement (eq. 60) it is negative definite exactly when eq. (49),
  ``P A + A^T P + gamma^2 P P + I < 0``, holds. That is the perturbation g entering every row
  (``B = I``). For ``x' = A x + B g`` with a channel B (the boundary-layer loop: ``B = [0; I]``)
  and a state weighting W the block is ``[[P A + A^T P + W^T W, P B], [B^T P, -I / gamma^2]]``
  (:func:`schur_block`, :func:`check_certificate` with ``B=``, ``W=``), and the largest gamma
  it can certify is ``1 / ||W (sI - A)^-1 B||_inf`` (:func:`hinf_norm`, :func:`gamma_ceiling`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np

from ptsmc._util.validate import (
    integer,
    number_array,
    positive_float,
    square_matrix,
    symmetric_matrix,
)
from ptsmc.errors import InputError, InputTypeError, SolverError
from ptsmc.problem.controllers import boundary_layer_gains
from ptsmc.problem.linear import closed_loop_matrix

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
    "HinfNorm",
    "hinf_norm",
    "gamma_ceiling",
    "gamma_ceiling_dc",
    "schur_block",
    "check_certificate",
    "schur_complement_demo",
    "perturbation_ratio",
    "UltimateBound",
    "ultimate_bound",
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
    InputError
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
    """Tell whether every pole of ``x' = A x`` has negative real part (eq. 29 i), by both libraries.

    Parameters
    ----------
    A : array_like, shape (n, n)

    Returns
    -------
    bool
    """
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
    InputError
        ``A`` is not square/finite or not Hurwitz; ``Q`` is not symmetric positive definite of
        ``A``'s size.
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    Q = np.eye(n) if Q is None else symmetric_matrix(Q, "Q", n)
    if np.linalg.eigvalsh(Q).min() <= 0:
        raise InputError("Q must be positive definite (eq. 32)")
    chk = hurwitz_check(A)
    if not chk.hurwitz:
        raise InputError(f"A is not Hurwitz (max real part of its eigenvalues {chk.max_real:.6g}); "
                         "the Lyapunov equation (31) has no positive definite solution")
    P = np.asarray(ct.lyap(A.T, Q), dtype=float)
    return 0.5 * (P + P.T)


def lyapunov_residual(A, P, Q=None) -> float:
    """Frobenius norm of ``P A + A^T P + Q``, the residual of eq. (31).

    Parameters
    ----------
    A, P : array_like, shape (n, n)
        State matrix and symmetric candidate solution.
    Q : array_like, shape (n, n), optional
        Default the identity.

    Returns
    -------
    float
    """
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

    Returns
    -------
    float

    Raises
    ------
    InputTypeError
        ``P`` or ``Q`` not numbers (a string, a bool, None, a ragged list).
    InputError
        Not symmetric, not positive definite, NaN, or mismatched sizes.
    """
    P = symmetric_matrix(P, "P")
    Q = symmetric_matrix(Q, "Q", P.shape[0])
    lp, lq = np.linalg.eigvalsh(P), np.linalg.eigvalsh(Q)
    if lp.min() <= 0:
        raise InputError(f"P must be positive definite, got lambda_min(P) = {lp.min():.6g}")
    if lq.min() <= 0:
        raise InputError(f"Q must be positive definite, got lambda_min(Q) = {lq.min():.6g}")
    return float(lq.min() / (2.0 * lp.max()))


def _channel(B, n: int, name: str = "B") -> np.ndarray:
    """Input matrix ``B`` (n x m, default the identity) as a finite float array."""
    if B is None:
        return np.eye(n)
    arr = number_array(B, name, "a real numeric matrix")
    if arr.ndim != 2 or arr.shape[0] != n or arr.shape[1] == 0:
        raise InputError(f"{name} must have shape ({n}, m) with m >= 1, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite (no NaN or inf)")
    return arr


def _output(W, n: int) -> np.ndarray:
    """State weighting ``W`` (p x n, default the identity) as a finite float array."""
    if W is None:
        return np.eye(n)
    arr = number_array(W, "W", "a real numeric matrix")
    if arr.ndim != 2 or arr.shape[1] != n or arr.shape[0] == 0:
        raise InputError(f"W must have shape (p, {n}) with p >= 1, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError("W must be finite (no NaN or inf)")
    return arr


@dataclass(frozen=True)
class HinfNorm:
    """H-infinity norm of ``G(s) = W (sI - A)^-1 B`` (the perturbed loop's gain from g to W x).

    Attributes
    ----------
    norm : float
        ``sup_omega sigma_max(G(j omega))`` (a lower bound within ``rtol`` of the true value).
    omega : float
        Frequency of the peak [rad/s] (0 for a peak at DC).
    iterations : int
        Hamiltonian iterations used.
    """

    norm: float
    omega: float
    iterations: int


def _sigma(A, B, W, w: float) -> float:
    n = A.shape[0]
    return float(np.linalg.norm(W @ np.linalg.solve(1j * w * np.eye(n) - A, B), 2))


def hinf_norm(A, B=None, W=None, rtol: float = 1e-9, max_iter: int = 60) -> HinfNorm:
    r"""H-infinity norm of ``W (sI - A)^-1 B`` for Hurwitz ``A``, numpy only (no solver).

    Boyd--Balakrishnan iteration: for a level ``r`` above the current lower bound, the
    frequencies where ``sigma_max(G(j w)) = r`` are the imaginary eigenvalues ``j w`` of the
    Hamiltonian

    .. math::  H(r) = \begin{bmatrix} A & B B^T / r^2 \\ -W^T W & -A^T \end{bmatrix};

    the next lower bound is the largest ``sigma_max`` at the midpoints of those intervals, and the
    iteration stops when ``H((1 + 2 rtol) r)`` has no imaginary eigenvalue. It is the quantity the
    bounded-real lemma ties to eq. (49): (A, P, gamma) with
    ``[[P A + A^T P + W^T W, P B], [B^T P, -I/gamma^2]] < 0`` exists iff ``||G||_inf < 1/gamma``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Hurwitz state matrix.
    B : array_like, shape (n, m), optional
        Perturbation channel; default the identity (eq. 49's ``g`` in every row).
    W : array_like, shape (p, n), optional
        Output (state weighting); default the identity (``|x|``).
    rtol : float
        Relative accuracy, > 0.
    max_iter : int
        Iteration cap (the iteration converges quadratically; a few are typical).

    Returns
    -------
    HinfNorm

    Raises
    ------
    InputTypeError
        ``A``, ``B`` or ``W`` not numbers (a string, a bool, None, a ragged list).
    InputError
        ``A`` not Hurwitz, bad shapes, non-finite input, or no convergence in ``max_iter``.
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    B, W = _channel(B, n), _output(W, n)
    rtol = positive_float(rtol, "rtol")
    ev = np.linalg.eigvals(A)
    if ev.real.max() >= 0:
        raise InputError(f"A is not Hurwitz (max real part {ev.real.max():.6g}): "
                         "the H-infinity norm is infinite")
    cand = np.unique(np.concatenate([[0.0], np.abs(ev.imag), np.abs(ev)]))
    vals = [_sigma(A, B, W, w) for w in cand]
    k = int(np.argmax(vals))
    lo, w_peak = vals[k], float(cand[k])
    BB, WW = B @ B.T, W.T @ W
    for it in range(1, max_iter + 1):
        r = (1.0 + 2.0 * rtol) * lo
        H = np.block([[A, BB / r**2], [-WW, -A.T]])
        lam = np.linalg.eigvals(H)
        scale = np.max(np.abs(lam)) + 1.0
        im = np.sort(lam.imag[(np.abs(lam.real) <= 1e-9 * scale) & (lam.imag >= 0)])
        if im.size < 2:
            return HinfNorm(float(lo), w_peak, it)
        mids = 0.5 * (im[:-1] + im[1:])
        vals = [_sigma(A, B, W, w) for w in mids]
        k = int(np.argmax(vals))
        if vals[k] <= lo:
            return HinfNorm(float(lo), w_peak, it)
        lo, w_peak = vals[k], float(mids[k])
    raise SolverError(f"hinf_norm did not converge in {max_iter} iterations")


def gamma_ceiling(A, B=None, W=None) -> float:
    r"""Largest gamma any certificate of eq. (49) (channel B, weighting W) can have: ``1/||G||_inf``.

    If ``[[P A + A^T P + W^T W, P B], [B^T P, -I/gamma^2]] < 0`` with ``P > 0`` (eq. 49 in its
    Schur form (61), ``x' = A x + B g``), then ``V = x^T P x`` has
    ``V' < -|W x|^2 + |g|^2 / gamma^2``, so the L2 gain from g to ``W x`` is below ``1/gamma``:
    ``||W (sI - A)^-1 B||_inf < 1/gamma`` (bounded-real lemma; for one A the converse holds too,
    so the ceiling is the supremum of the certifiable gamma). Computed with :func:`hinf_norm`,
    numpy only: a certificate whose gamma exceeds it is wrong.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m), optional
        Default the identity (the paper's eq. (49) as printed).
    W : array_like, shape (p, n), optional
        Default the identity.

    Returns
    -------
    float
        ``1 / ||W (sI - A)^-1 B||_inf``; 0.0 when ``A`` is not Hurwitz (no gamma works).
    """
    A = square_matrix(A, "A")
    if not hurwitz_check(A).hurwitz:
        return 0.0
    return float(1.0 / hinf_norm(A, B, W).norm)


def gamma_ceiling_dc(A, B=None, W=None) -> float:
    r"""Return the s = 0 (DC) form of the ceiling, ``1 / ||W A^-1 B||_2`` >= :func:`gamma_ceiling`.

    ``G(0) = -W A^-1 B``, so ``||G||_inf >= ||W A^-1 B||_2``: a closed-form necessary condition
    (for the boundary-layer loop with ``B = [0; I]``, ``A^-1 B = [-K_t^-1 M; 0]``, so it reads
    ``gamma < 1 / ||K_t^-1 M||_2``).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m), optional
        Default the identity.
    W : array_like, shape (p, n), optional
        Default the identity.

    Returns
    -------
    float
        0.0 when ``A`` is not Hurwitz.
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    B, W = _channel(B, n), _output(W, n)
    if not hurwitz_check(A).hurwitz:
        return 0.0
    return float(1.0 / np.linalg.norm(W @ np.linalg.solve(A, B), 2))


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
    block_eigs : ndarray, shape (n + m,)
        Eigenvalues of ``[[P A + A^T P + W^T W, P B], [B^T P, -I/gamma^2]]`` (must all be < 0;
        ``B = W = I`` by default, eq. 61 as printed).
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


def schur_block(A, P, gamma, B=None, W=None) -> np.ndarray:
    """Return the LMI block of eq. (61) for ``x' = A x + B g``, symmetrised.

    ``[[P A + A^T P + W^T W, P B], [B^T P, -I / gamma^2]]``; the defaults ``B = I``, ``W = I`` are
    eq. (61) as printed.

    Parameters
    ----------
    A, P : array_like, shape (n, n)
        State matrix and symmetric Lyapunov matrix.
    gamma : float
        > 0.
    B : array_like, shape (n, m), optional
        Perturbation channel.
    W : array_like, shape (p, n), optional
        State weighting.

    Returns
    -------
    ndarray, shape (n + m, n + m)
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    P = symmetric_matrix(P, "P", n)
    B, W = _channel(B, n), _output(W, n)
    g = positive_float(gamma, "gamma")
    top = P @ A + A.T @ P + W.T @ W
    S = np.block([[top, P @ B], [B.T @ P, -np.eye(B.shape[1]) / g**2]])
    return 0.5 * (S + S.T)


def check_certificate(A, P, gamma, tol: float = 0.0, B=None, W=None) -> CertificateCheck:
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
    B : array_like, shape (n, m), optional
        Perturbation channel of ``x' = A x + B g``; default the identity (eq. 49 as printed).
        The boundary-layer certificate uses ``B = [0; I]`` (``lmi_design.channel_matrix``).
    W : array_like, shape (p, n), optional
        State weighting (``|W x|`` in place of ``|x|``); default the identity.

    Returns
    -------
    CertificateCheck

    Raises
    ------
    InputError
        Non-square, non-symmetric or non-finite input, mismatched sizes, gamma <= 0.
    """
    S = schur_block(A, P, gamma, B, W)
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
    InputError
        ``S`` not symmetric/finite/square, or ``k`` out of range.
    """
    S = symmetric_matrix(S, "S")
    n = S.shape[0]
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 < k < n:
        raise InputError(f"k must be an integer with 0 < k < {n}, got {k!r}")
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


def _perturbation(result, row, gains):
    """Return x = (e, e'), g = x' - A(M(q)) x per sample, and M(q) (NaN rows where x is NaN)."""
    if result.x.shape[1] == 0:
        raise InputError("result has no recorded trajectories; simulate with record_every >= 1")
    n = len(result.rows)
    integer(row, "row", 0, n - 1)
    missing = [k for k in ("kp", "h", "c", "phi") if not hasattr(gains, k)]
    if missing:
        raise InputTypeError(f"certificate must have attributes kp, h, c, phi; "
                         f"{type(gains).__name__} lacks {', '.join(missing)}")
    q = result.q[row]
    ok = np.isfinite(result.x[row]).all(axis=1)
    M = np.full((q.shape[0], 2, 2), np.nan)
    M[ok] = result.rows[row].plant.mass_matrix(q[ok])
    A = np.full((q.shape[0], 4, 4), np.nan)
    kt, kd = boundary_layer_gains(gains.kp, gains.h, gains.c, gains.phi)
    A[ok] = closed_loop_matrix(M[ok], kt, kd)
    x = np.concatenate([result.e[row], result.de[row]], axis=1)
    xdot = np.concatenate([result.de[row], result.dde[row]], axis=1)
    g = xdot - np.einsum("tij,tj->ti", A, x)
    return x, g, M


def perturbation_ratio(result, row: int, certificate) -> np.ndarray:
    r"""Measured perturbation gain ``||g(x)|| / ||x||`` along a simulated row, eq. (40)-(45).

    Section 4 writes the closed loop as the perturbed linear system ``x' = A x + g(x)`` of
    eq. (29)-(30) and asks for ``||g(x)|| <= gamma ||x||`` with gamma below the bound (35) or the
    certified gamma of eq. (49). Here ``A = A(M(q(t)))`` is the boundary-layer loop of
    :func:`ptsmc.analysis.lmi.design.closed_loop_A` (numpy only, no solver) at the row's true inertia, and

    .. math::  x = (e, \dot e), \qquad \dot x = (\dot e, \ddot e), \qquad
               g = \dot x - A(M(q))\,x,

    with ``e'' = qd'' - q''`` from :attr:`ptsmc.simulation.result.SimulationResult.dde` (eq. 1). A ratio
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
    InputError
        No recorded trajectories, ``row`` out of range, or ``certificate`` lacks a gain.
    """
    x, g, _ = _perturbation(result, row, certificate)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.linalg.norm(g, axis=1) / np.linalg.norm(x, axis=1)


@dataclass(frozen=True)
class UltimateBound:
    """What a boundary-layer certificate implies along a simulated row (a posteriori).

    Attributes
    ----------
    t : ndarray, shape (T,)
        Recorded times [s].
    x_norm : ndarray, shape (T,)
        Measured ``|x(t)|``, x = (e, e') [rad, rad/s mixed, unweighted].
    g_norm : ndarray, shape (T,)
        Measured ``|g(t)|`` of the certificate's channel [rad/s^2] (``g = B^+ (x' - A(M(q)) x)``).
    g_outside : float
        Largest ``|x' - A x - B g|``: the part of the residual outside the channel (0 up to
        rounding for the acceleration channel: the kinematic rows are exact).
    bound : ndarray, shape (T,)
        ``|x(t)| <= sqrt(Vbar(t) / lambda_min(P))`` with ``Vbar' = -alpha Vbar + beta |g|^2``,
        ``Vbar(0) = x(0)^T P x(0)``, ``alpha = lambda_min(W^T W) / lambda_max(P)``, the comparison
        lemma applied to ``V' <= -|W x|^2 + |g|^2/gamma^2``; |g| between samples is taken as the
        larger of its two end values.
    steady : float
        ``sup_{t >= t_late} |g| / gamma * sqrt(lambda_max(P) / (lambda_min(P) lambda_min(W^T W)))``:
        the ultimate bound on |x| for the late-time size of g (inf when W is singular).
    s_bound : float
        ``sqrt(1 + c_max^2) * steady``: the bound it implies on ``max_i |s_i|`` [rad/s].
    phi : float
        Boundary-layer width, to compare with ``s_bound``: the linear model A(M) is the law
        only for ``|s_i| <= phi``.
    in_box : bool
        ``M(q(t))`` stays in the certificate's inertia box at every sample (else the bound is void).
    decay_rate : float
        ``alpha`` [1/s].
    """

    t: np.ndarray
    x_norm: np.ndarray
    g_norm: np.ndarray
    g_outside: float
    bound: np.ndarray
    steady: float
    s_bound: float
    phi: float
    in_box: bool
    decay_rate: float


def ultimate_bound(result, row: int, certificate, t_late: float = 1.0) -> UltimateBound:
    r"""Bound |x| along a run as a boundary-layer certificate implies, from the measured g (eq. 49).

    The certificate gives ``V' <= -|W x|^2 + |g|^2 / gamma^2`` for ``V = x^T P x`` along
    ``x' = A(M(t)) x + B g`` whenever M(t) stays in its box. With
    ``lambda_min(P)|x|^2 <= V <= lambda_max(P)|x|^2`` and ``|W x|^2 >= lambda_min(W^T W)|x|^2``
    this is ``V' <= -alpha V + |g|^2/gamma^2``; integrated along the row with the *measured*
    ``|g(t)|`` it bounds ``|x(t)|``, and for ``|g| <= g_late`` it bounds ``limsup |x|`` by
    ``g_late/gamma * sqrt(lambda_max(P) / (lambda_min(P) lambda_min(W^T W)))``. Since g is
    measured on the same run, this is an a-posteriori consistency check, not a prediction.

    Parameters
    ----------
    result : SimulationResult
        Run with recorded trajectories.
    row : int
        Row index.
    certificate : BoundaryLayerCertificate
        Supplies kp, h, c, phi, P, gamma, B, W and M_vertices.
    t_late : float
        Start of the window for ``steady`` [s], >= 0.

    Returns
    -------
    UltimateBound

    Raises
    ------
    InputError
        No trajectories, bad row, a certificate without the needed attributes, or a failed row.
    """
    from ptsmc._util.validate import nonnegative_float

    t_late = nonnegative_float(t_late, "t_late")
    for k in ("P", "gamma", "B", "W", "M_vertices"):
        if not hasattr(certificate, k):
            raise InputTypeError(f"certificate must have attribute {k}; "
                             f"{type(certificate).__name__} lacks it")
    x, r, M = _perturbation(result, row, certificate)
    if not np.all(np.isfinite(x)):
        raise InputError(f"row {row} has non-finite states (a failed row)")
    B = np.asarray(certificate.B, float)
    Bp = np.linalg.pinv(B)
    g = r @ Bp.T
    outside = float(np.abs(r - g @ B.T).max())
    P = np.asarray(certificate.P, float)
    W = np.asarray(certificate.W, float)
    lp = np.linalg.eigvalsh(P)
    lw = float(np.linalg.eigvalsh(W.T @ W).min())
    alpha = lw / lp.max()
    beta = 1.0 / certificate.gamma**2
    gn = np.linalg.norm(g, axis=1)
    t = np.asarray(result.t, float)
    V = np.empty(t.size)
    V[0] = float(x[0] @ P @ x[0])
    gmax2 = np.maximum(gn[:-1], gn[1:]) ** 2
    dt = np.diff(t)
    if alpha > 0:
        decay = np.exp(-alpha * dt)
        gain = (1.0 - decay) / alpha
    else:
        decay, gain = np.ones_like(dt), dt
    for k in range(dt.size):
        V[k + 1] = decay[k] * V[k] + beta * gmax2[k] * gain[k]
    late = t >= t_late
    g_late = float(gn[late].max()) if late.any() else float("nan")
    steady = (g_late / certificate.gamma * math.sqrt(lp.max() / (lp.min() * lw))
              if lw > 0 else math.inf)
    Mv = np.asarray(certificate.M_vertices, float)
    lo, hi = Mv.min(axis=0), Mv.max(axis=0)
    tol = 1e-9 * max(1.0, float(np.abs(Mv).max()))
    in_box = bool(np.all(M >= lo - tol) and np.all(M <= hi + tol))
    cmax = float(np.max(certificate.c))
    return UltimateBound(t, np.linalg.norm(x, axis=1), gn, outside, np.sqrt(V / lp.min()),
                         steady, math.sqrt(1.0 + cmax**2) * steady, float(certificate.phi),
                         in_box, float(alpha))
