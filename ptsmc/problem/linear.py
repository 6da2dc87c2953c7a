r"""Linear closed loops of the arm: the one assembly of ``[[0, I], [-M^-1 K, -M^-1 D]]``.

Near the reference (inside any boundary layer) every law of :mod:`ptsmc.problem.controllers` is a
PD in torque space, ``tau = K e + D e'``; with ``M(q) e'' = -(K e + D e')`` (eq. 1 linearised,
the reference's acceleration and the model terms left in the perturbation ``g`` of eq. (29)) the
error ``x = (e, e')`` obeys ``x' = A x`` with

.. math::  A(M) = \begin{bmatrix} 0 & I \\ -M^{-1} K & -M^{-1} D \end{bmatrix}.

With ``M = I`` and ``D = 0`` this is the paper's ``A_new`` of eq. (43) and (57). The simulator's
step limit, the boundary-layer LMI and the certificate checks all build A here.
"""

from __future__ import annotations

import numpy as np

from ptsmc.errors import InputError

__all__ = ["closed_loop_matrix"]


def closed_loop_matrix(M, K, D) -> np.ndarray:
    """Return ``A = [[0, I], [-M^-1 K, -M^-1 D]]`` for the error state ``x = (e, e')``.

    Parameters
    ----------
    M : array_like, shape (..., 2, 2)
        Inertia matrix (matrices) [kg m^2], invertible.
    K, D : array_like, shape (2, 2), (2,) or (..., 2, 2)
        Torque-space stiffness [N m/rad] and damping [N m s/rad]; a shape (2,) is a diagonal.

    Returns
    -------
    ndarray, shape (..., 4, 4)

    Raises
    ------
    InputError
        Shapes that do not fit, or non-finite entries.
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    D = np.asarray(D, dtype=float)
    K = np.diag(K) if K.shape == (2,) else K
    D = np.diag(D) if D.shape == (2,) else D
    for a, n in ((M, "M"), (K, "K"), (D, "D")):
        if a.ndim < 2 or a.shape[-2:] != (2, 2):
            raise InputError(f"{n} must have shape (..., 2, 2), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise InputError(f"{n} must be finite")
    shape = np.broadcast_shapes(M.shape[:-2], K.shape[:-2], D.shape[:-2])
    A = np.zeros(shape + (4, 4))
    A[..., :2, 2:] = np.eye(2)
    Mb = np.broadcast_to(M, shape + (2, 2))
    # "+ 0.0" turns the -0.0 of a zero block into 0.0 (printed eigenvalues stay "0", not "-0")
    A[..., 2:, :2] = -np.linalg.solve(Mb, np.broadcast_to(K, shape + (2, 2))) + 0.0
    A[..., 2:, 2:] = -np.linalg.solve(Mb, np.broadcast_to(D, shape + (2, 2))) + 0.0
    return A
