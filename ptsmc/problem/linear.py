r"""The linearised arm and its closed loops: the one assembly of ``[[0, I], [-M^-1 K, -M^-1 D]]``.

Near the reference (inside any boundary layer) every law of :mod:`ptsmc.problem.controllers` is a
PD in torque space, ``tau = K e + D e'``; with ``M(q) e'' = -(K e + D e')`` (eq. 1 linearised,
the reference's acceleration and the model terms left in the perturbation ``g`` of eq. (29)) the
error ``x = (e, e')`` obeys ``x' = A x`` with

.. math::  A(M) = \begin{bmatrix} 0 & I \\ -M^{-1} K & -M^{-1} D \end{bmatrix}.

With ``M = I`` and ``D = 0`` this is the paper's ``A_new`` of eq. (43) and (57). The arm alone
(eq. 1 about a point with q2 frozen, the viscous friction V kept, N(q, q') and the Coulomb
friction dropped) is ``x' = A x + B tau`` with ``A = A(M)`` for ``K = 0, D = V`` and
``B = [0; M^-1]`` (:func:`linearised_arm`); a law's linear region closes it to
``A(M)`` with ``K = Kp_eff``, ``D = Kd_eff + V`` (:func:`linear_loop`). Its zero-order-hold
discretisation is :func:`zoh`. The simulator's step limit, the boundary-layer LMI, the
certificate checks and the sampled-data analysis all build A, B and their ZOH here.

M(q) depends on cos q2 only, so the elbow angles q2 in [0, pi] meet every inertia the arm has:
:data:`Q2_GRID` is the one grid of them that the step limit and the sampled-data analysis scan.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from ptsmc._util.validate import instance, number_array
from ptsmc.errors import InputError
from ptsmc.problem.controllers import Controller
from ptsmc.problem.plant import Plant

__all__ = ["Q2_POINTS", "Q2_GRID", "closed_loop_matrix", "input_matrix", "linearised_arm",
           "linear_loop", "zoh"]

#: points of :data:`Q2_GRID`: 5 degree steps, so a worst angle is reported to 5 degrees (the
#: sampled loop's limit varies smoothly with q2; the RK4 step limit is worst at q2 = 0, a point
#: of every such grid)
Q2_POINTS = 37
#: elbow angles q2 = k pi / (Q2_POINTS - 1), k = 0 .. Q2_POINTS - 1 [rad]: M(q) depends on cos q2
#: only, so [0, pi] covers the whole circle
Q2_GRID = np.linspace(0.0, math.pi, Q2_POINTS)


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
    InputTypeError
        A matrix that is not numbers (a string, a bool, None, a ragged list).
    InputError
        Shapes that do not fit, or non-finite entries.
    """
    M = _matrices(M, "M")
    K = _matrices(K, "K")
    D = _matrices(D, "D")
    shape = np.broadcast_shapes(M.shape[:-2], K.shape[:-2], D.shape[:-2])
    A = np.zeros(shape + (4, 4))
    A[..., :2, 2:] = np.eye(2)
    Mb = np.broadcast_to(M, shape + (2, 2))
    # "+ 0.0" turns the -0.0 of a zero block into 0.0 (printed eigenvalues stay "0", not "-0")
    A[..., 2:, :2] = -np.linalg.solve(Mb, np.broadcast_to(K, shape + (2, 2))) + 0.0
    A[..., 2:, 2:] = -np.linalg.solve(Mb, np.broadcast_to(D, shape + (2, 2))) + 0.0
    return A


def input_matrix(M) -> np.ndarray:
    """Return ``B = [0; M^-1]``: how a torque enters the state ``x = (q, q')`` of eq. (1).

    Parameters
    ----------
    M : array_like, shape (..., 2, 2)
        Inertia matrix (matrices) [kg m^2], invertible.

    Returns
    -------
    ndarray, shape (..., 4, 2)
        [1/(kg m^2)] in the velocity rows.

    Raises
    ------
    InputTypeError
        ``M`` not numbers (a string, a bool, None, a ragged list).
    InputError
        A shape other than (..., 2, 2), or non-finite entries.
    """
    M = _matrices(M, "M")
    B = np.zeros(M.shape[:-2] + (4, 2))
    B[..., 2:, :] = np.linalg.solve(M, np.broadcast_to(np.eye(2), M.shape))
    return B


def linearised_arm(plant: Plant, q2) -> tuple[np.ndarray, np.ndarray]:
    """Linearise eq. (1) at the elbow angle(s) ``q2``: ``x' = A x + B tau``, ``x = (q, q')``.

    ``A = [[0, I], [0, -M^-1 V]]`` (:func:`closed_loop_matrix` with ``K = 0``, ``D = V``) and
    ``B = [0; M^-1]`` (:func:`input_matrix`), with M(q2) of eq. (66) and the viscous friction
    ``V = diag(v1, v2)`` of the plant. N(q, q') (quadratic in the velocities) and the Coulomb
    friction (not differentiable at rest) are left out.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    q2 : float or array_like, shape (Q,)
        Elbow angle(s) [rad] at which M is frozen.

    Returns
    -------
    A : ndarray, shape (4, 4) or (Q, 4, 4)
    B : ndarray, shape (4, 2) or (Q, 4, 2)

    Raises
    ------
    InputTypeError
        ``plant`` is not a Plant.
    InputError
        A non-finite angle.
    """
    M = _plant(plant).mass_matrix_q2(q2)
    return closed_loop_matrix(M, np.zeros(2), _viscous(plant)), input_matrix(M)


def linear_loop(plant: Plant, controller: Controller, q2) -> np.ndarray:
    """Return the state matrix of a law's linear region on the arm, ``A - B [Kp_eff, Kd_eff]``.

    ``[[0, I], [-M^-1 Kp_eff, -M^-1 (Kd_eff + V)]]`` (:func:`closed_loop_matrix`) with
    ``(Kp_eff, Kd_eff) = controller.stiffness(q2)`` (inside any boundary layer) and the plant's
    viscous friction V: the loop whose eigenvalues bound the RK4 step and set the fastest mode
    of the sampled loop.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    q2 : float or array_like, shape (Q,)
        Elbow angle(s) [rad].

    Returns
    -------
    ndarray, shape (4, 4) or (Q, 4, 4)

    Raises
    ------
    InputTypeError
        ``plant`` is not a Plant or ``controller`` not a Controller.
    InputError
        A non-finite angle.
    """
    instance(controller, Controller, "controller")
    kp, kd = controller.stiffness(q2)
    return closed_loop_matrix(_plant(plant).mass_matrix_q2(q2), kp, kd + _viscous(plant))


def zoh(A, B, period) -> tuple[np.ndarray, np.ndarray]:
    r"""Zero-order-hold discretisation of ``x' = A x + B u``: ``x_{k+1} = F x_k + G u_k``.

    ``F = e^{A T}``, ``G = \int_0^T e^{A s} ds B``: the top block row of the exponential of the
    augmented matrix ``[[A, B], [0, 0]] T`` (Van Loan), by :func:`scipy.linalg.expm`, batched
    over the leading axes. The same matrices as python-control's ``c2d(sys, T, "zoh")``, which
    computes this exponential too.

    Parameters
    ----------
    A : array_like, shape (..., n, n)
        State matrix.
    B : array_like, shape (..., n, m)
        Input matrix.
    period : float or array_like, shape (...)
        Sample period(s) T [s], > 0, one per matrix or one for all.

    Returns
    -------
    F : ndarray, shape (..., n, n)
    G : ndarray, shape (..., n, m)

    Raises
    ------
    InputTypeError
        ``A``, ``B`` or ``period`` not numbers (a string, a bool, None, a ragged list).
    InputError
        Shapes that do not fit, non-finite entries, or a period that is not positive and finite.
    """
    A = number_array(A, "A", "an array of numbers of shape (..., n, n)")
    B = number_array(B, "B", "an array of numbers of shape (..., n, m)")
    if A.ndim < 2 or A.shape[-1] != A.shape[-2]:
        raise InputError(f"A must have shape (..., n, n), got {A.shape}")
    n = A.shape[-1]
    if B.ndim < 2 or B.shape[-2] != n:
        raise InputError(f"B must have shape (..., {n}, m) like A {A.shape}, got {B.shape}")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise InputError("A and B must be finite")
    T = number_array(period, "period", "a number or an array of numbers [s]")
    if not (np.all(np.isfinite(T)) and np.all(T > 0)):
        raise InputError(f"period must be positive and finite [s], got {T.tolist()}")
    shape = np.broadcast_shapes(A.shape[:-2], B.shape[:-2], T.shape)
    m = B.shape[-1]
    aug = np.zeros(shape + (n + m, n + m))
    aug[..., :n, :n] = A
    aug[..., :n, n:] = B
    E = expm(aug * np.broadcast_to(T, shape)[..., None, None])
    return E[..., :n, :n], E[..., :n, n:]


def _matrices(a, name: str) -> np.ndarray:
    """Return ``a`` as float matrices of shape (..., 2, 2); a shape (2,) is a diagonal."""
    a = number_array(a, name, "an array of numbers of shape (..., 2, 2) or (2,)")
    a = np.diag(a) if a.shape == (2,) else a
    if a.ndim < 2 or a.shape[-2:] != (2, 2):
        raise InputError(f"{name} must have shape (..., 2, 2), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite")
    return a


def _plant(plant) -> Plant:
    return instance(plant, Plant, "plant")


def _viscous(plant: Plant) -> np.ndarray:
    """Return the viscous friction matrix V = diag(v1, v2) of eq. (66) [N m s]."""
    return np.diag([plant.v1, plant.v2])
