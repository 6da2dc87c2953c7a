r"""A certificate for the boundary-layer loop: a polytopic descriptor LMI (Finsler's lemma).

:func:`certify_boundary_layer` and :func:`design_boundary_layer` return certificates (gains,
gamma, P, the vertex matrices A) that :func:`ptsmc.analysis.lmi.verify.check_certificate` re-checks
with numpy. The derivation, step by step with a numeric check after each step, is notebook 04
(sections 5-7); in short:

* Inside ``|s_i| <= phi`` eq. (8) is the PD ``tau = Kt e + Kd e'`` (:func:`boundary_layer_gains`),
  so ``x = (e, e')`` obeys ``x' = A(M) x + B g`` with ``g = M^-1 (M qd'' + N + F - d)``.
* ``channel="acceleration"`` (default): ``B = [0; I]``, g enters the acceleration rows only, as in
  the paper's eq. (40)-(45). ``channel="full"`` (``B = I``, eq. (61) as printed) is a labelled
  contrast: it caps gamma below 1 for any gains.
* Eq. (49) for that channel, ``V' <= -|W x|^2 + |g|^2 / gamma^2`` with ``V = x^T P x``, is imposed
  in descriptor form with Finsler's multiplier G (:func:`finsler_block`), affine in M, at every
  vertex of the Assumption 1 box (eq. 11): one ``(P, G, beta = 1/gamma^2)`` for all vertices, a
  common Lyapunov function also for time-varying M(q(t)). ``weight = (w_e, w_de)`` is W.
* The ceiling ``gamma < 1 / ||W (sI - A(M))^-1 B||_inf`` (:func:`channel_ceiling`,
  :func:`ptsmc.analysis.lmi.verify.gamma_ceiling`) bounds what any certificate can reach.
* Stage 1 minimises beta; stage 2 fixes ``beta = (1 + backoff) beta_1`` and maximises the margin
  ``t`` so that the certificate is strictly feasible and survives rounding. Only an "optimal"
  stage 2 (picos' ``claimedStatus``) whose (P, gamma) pass the numpy check at every vertex is
  returned; anything else raises :class:`LMIInfeasible`. The solver sees the channel scaled by the
  ceiling (beta near 1); every reported number is unscaled.

It certifies the boundary-layer dynamics only: reaching the layer is Theorem 1's eq. (18).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import picos as pc

from ptsmc._util.validate import finite_vector, nonnegative_float, number_array, positive_float
from ptsmc.analysis.lmi.sdp import LMIInfeasible, check_eps, check_solver, gain_pair, solve, variable_value
from ptsmc.analysis.lmi.verify import check_certificate, gamma_ceiling, hurwitz_check, schur_block
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import boundary_layer_gains
from ptsmc.problem.linear import closed_loop_matrix
from ptsmc.problem.plant import InertiaBounds

__all__ = [
    "CHANNELS",
    "BoundaryLayerCertificate",
    "BoundaryLayerDesign",
    "boundary_layer_matrices",
    "channel_matrix",
    "weight_matrix",
    "channel_ceiling",
    "inertia_vertices",
    "closed_loop_A",
    "finsler_block",
    "certify_boundary_layer",
    "design_boundary_layer",
]

#: The perturbation channels of ``x' = A x + B g`` (step 2 of the module docstring).
CHANNELS = {
    "acceleration": "B = [0; I]: g enters the acceleration rows only (the paper's eq. 40-45, 52)",
    "full": "B = I: g enters all four rows (contrast only: overstates the channel)",
}


def boundary_layer_matrices(kp, h, c, phi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inside-the-layer PD gains of eq. (8) with sat: ``Kt = kp + h c/phi``, ``Kd = h/phi``.

    Parameters
    ----------
    kp, h : pair of float
        Proportional gain [N m/rad] and switching gain [N m], >= 0
        (:func:`ptsmc.problem.controllers.boundary_layer_gains`, the one definition).
    c : pair of float
        Sliding slope [1/s], > 0.
    phi : float
        Boundary-layer width [rad/s], > 0 (Remark 3: 0.05).

    Returns
    -------
    Abar : ndarray, shape (4, 4)
        ``[[0, I], [-Kt, -Kd]]`` (the descriptor matrix: ``E(M) x' = Abar x``).
    Kt, Kd : ndarray, shape (2, 2)
        Diagonal stiffness [N m/rad] and damping [N m s/rad].
    """
    kt, kd = boundary_layer_gains(kp, h, c, phi)
    Kt, Kd = np.diag(kt), np.diag(kd)
    Abar = closed_loop_matrix(np.eye(2), Kt, Kd)      # [[0, I], [-Kt, -Kd]]
    return Abar, Kt, Kd


def channel_matrix(channel: str = "acceleration") -> np.ndarray:
    """Input matrix B of the perturbation g in ``x' = A x + B g`` (module docstring, step 2).

    Parameters
    ----------
    channel : {"acceleration", "full"}
        ``"acceleration"``: ``B = [0; I]`` (4 x 2), the paper's channel. ``"full"``: ``B = I``
        (4 x 4), the overstated contrast.

    Returns
    -------
    ndarray, shape (4, 2) or (4, 4)
    """
    if channel == "acceleration":
        return np.vstack([np.zeros((2, 2)), np.eye(2)])
    if channel == "full":
        return np.eye(4)
    raise InputError(f"channel must be one of {', '.join(CHANNELS)}, got {channel!r}")


def weight_matrix(weight=(1.0, 1.0)) -> np.ndarray:
    """State weighting ``W = diag(w_e I, w_de I)`` of ``|W x|``, x = (e [rad], e' [rad/s]).

    Parameters
    ----------
    weight : pair of float
        ``(w_e, w_de)``, each >= 0, not both 0. ``(1, 1)`` is the unweighted norm; ``(c, 1)``
        with c [1/s] puts both parts in rad/s, as in s = e' + c e.

    Returns
    -------
    ndarray, shape (4, 4)
    """
    w = gain_pair(weight, "weight")
    if not np.any(w > 0):
        raise InputError(f"weight must have a component > 0, got {tuple(w)}")
    return np.diag([w[0], w[0], w[1], w[1]])


def channel_ceiling(kp, h, c, phi, bounds: InertiaBounds, weight=(1.0, 1.0)) -> dict:
    r"""Closed-form ceiling of the acceleration-channel gamma over the box (step 6), equal joint gains.

    With ``Kt = kt I``, ``Kd = kd I`` the loop ``M e'' + kd e' + kt e = M g`` decouples along the
    eigenvectors of M into modes with inertia lambda. For one mode and
    ``W = diag(w_e, w_de)``, with ``u = omega^2``,

    .. math::  |G(j\omega)|^2 = \frac{\lambda^2 (w_e^2 + w_{de}^2 u)}{(k_t - \lambda u)^2 + k_d^2 u},

    stationary where ``w_de^2 lambda^2 u^2 + 2 w_e^2 lambda^2 u - (w_de^2 kt^2 + 2 w_e^2 lambda kt
    - w_e^2 kd^2) = 0``; the peak is the largest value at ``u = 0`` and the non-negative roots.
    It grows with lambda, so the worst mode of the box is ``lambda = max lambda_max(M)``, reached
    at a vertex (lambda_max is convex in M).

    Parameters
    ----------
    kp, h, c : pair of float
        Gains of eq. (8); each pair must have equal entries (else the modes do not decouple).
    phi : float
    bounds : InertiaBounds
    weight : pair of float
        ``(w_e, w_de)`` of :func:`weight_matrix`.

    Returns
    -------
    dict
        ``gamma_dc = kt / (w_e lambda)`` (the s = 0 bound, inf when w_e = 0), ``gamma = 1 / peak``
        (the bounded-real ceiling), ``omega`` [rad/s] of the peak, ``lambda_max`` [kg m^2].

    Raises
    ------
    InputError
        Unequal joint gains, or invalid gains, bounds or weight.
    """
    _, Kt, Kd = boundary_layer_matrices(kp, h, c, phi)
    kt, kd = np.diag(Kt), np.diag(Kd)
    if kt[0] != kt[1] or kd[0] != kd[1]:
        raise InputError("channel_ceiling needs equal gains on both joints (kt1 = kt2, kd1 = kd2); "
                         "use ptsmc.analysis.lmi.verify.gamma_ceiling for unequal gains")
    kt, kd = float(kt[0]), float(kd[0])
    w = np.diag(weight_matrix(weight))[[0, 2]]
    a, b = float(w[0]) ** 2, float(w[1]) ** 2
    lam = max(float(np.linalg.eigvalsh(M).max()) for M in inertia_vertices(bounds))
    roots = np.roots([b * lam**2, 2 * a * lam**2, -(b * kt**2 + 2 * a * lam * kt - a * kd**2)]) \
        if b > 0 else np.roots([2 * a * lam**2, -(2 * a * lam * kt - a * kd**2)])
    us = [0.0] + [float(r.real) for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and r.real >= 0]
    f = [lam**2 * (a + b * u) / ((kt - lam * u) ** 2 + kd**2 * u) for u in us]
    k = int(np.argmax(f))
    return {"gamma_dc": math.inf if a == 0 else kt / (math.sqrt(a) * lam),
            "gamma": 1.0 / math.sqrt(f[k]), "omega": math.sqrt(us[k]), "lambda_max": lam}


def inertia_vertices(bounds: InertiaBounds) -> np.ndarray:
    """Vertices of the Assumption 1 box, eq. (11): every (m11, m12, m22) bound combination.

    Parameters
    ----------
    bounds : InertiaBounds
        The box (e.g. ``plant.inertia_bounds()``).

    Returns
    -------
    ndarray, shape (V, 2, 2)
        Distinct symmetric vertex matrices (a degenerate range gives one value).

    Raises
    ------
    InputError
        ``bounds`` is not an InertiaBounds, or a vertex is not positive definite (then the box
        contains singular inertias and no certificate can cover it).
    """
    if not isinstance(bounds, InertiaBounds):
        raise InputTypeError(f"bounds must be an InertiaBounds, got {type(bounds).__name__}")
    out: list[np.ndarray] = []
    for a, m, d in itertools.product(sorted(set(bounds.m11)), sorted(set(bounds.m12)),
                                     sorted(set(bounds.m22))):
        M = np.array([[a, m], [m, d]], dtype=float)
        if np.linalg.eigvalsh(M).min() <= 0:
            raise InputError(f"inertia box vertex {M.tolist()} is not positive definite")
        out.append(M)
    return np.array(out)


def closed_loop_A(M, kp, h, c, phi) -> np.ndarray:
    """Boundary-layer closed loop ``A(M) = [[0, I], [-M^-1 Kt, -M^-1 Kd]]`` for x = (e, e').

    Parameters
    ----------
    M : array_like, shape (2, 2) or (V, 2, 2)
        Inertia matrix (matrices) [kg m^2].

    Returns
    -------
    ndarray, shape (4, 4) or (V, 4, 4)

    Raises
    ------
    InputTypeError
        ``M`` not numbers (a string, a bool, None, a ragged list).
    InputError
        ``M`` of another shape, or gains out of range.
    """
    _, Kt, Kd = boundary_layer_matrices(kp, h, c, phi)
    M = number_array(M, "M", "an array of numbers of shape (2, 2) or (V, 2, 2)")
    if M.shape[-2:] != (2, 2) or M.ndim not in (2, 3):
        raise InputError(f"M must have shape (2, 2) or (V, 2, 2), got {M.shape}")
    return closed_loop_matrix(M, Kt, Kd)


def _E(M) -> np.ndarray:
    return np.block([[np.eye(2), np.zeros((2, 2))], [np.zeros((2, 2)), np.asarray(M, float)]])


def finsler_block(Abar, M, P, G, beta, B=None, W=None) -> np.ndarray:
    """Return the descriptor (Finsler) block ``Theta + G N + N^T G^T`` of step 5 at one M (numpy).

    ``Theta = [[W^T W, P, 0], [P, 0, 0], [0, 0, -beta I]]``, ``N = [Abar, -E, E B]``,
    ``E = diag(I, M)``, ``G = [G1; G2; G3]`` of shape (8 + m, 4).

    Parameters
    ----------
    Abar : ndarray, shape (4, 4)
        ``[[0, I], [-Kt, -Kd]]`` (:func:`boundary_layer_matrices`).
    M : array_like, shape (2, 2)
        Inertia [kg m^2].
    P : ndarray, shape (4, 4)
        Lyapunov matrix.
    G : ndarray, shape (8 + m, 4)
        Finsler multiplier.
    beta : float
        ``1 / gamma^2``.
    B : array_like, shape (4, m), optional
        Perturbation channel; default the identity.
    W : array_like, shape (p, 4), optional
        State weighting; default the identity.

    Returns
    -------
    ndarray, shape (8 + m, 8 + m)
        Symmetric; negative definite at every vertex means the certificate covers the box.
    """
    n = Abar.shape[0]
    B = np.eye(n) if B is None else np.asarray(B, float)
    W = np.eye(n) if W is None else np.asarray(W, float)
    m = B.shape[1]
    E = _E(M)
    N = np.hstack([Abar, -E, E @ B])
    Theta = np.zeros((2 * n + m, 2 * n + m))
    Theta[:n, :n] = W.T @ W
    Theta[:n, n:2 * n] = P
    Theta[n:2 * n, :n] = P
    Theta[2 * n:, 2 * n:] = -beta * np.eye(m)
    S = Theta + G @ N + N.T @ G.T
    return 0.5 * (S + S.T)


@dataclass(frozen=True)
class BoundaryLayerCertificate:
    """A verified certificate for the boundary-layer closed loop over the inertia box.

    Every array is in the physical (unscaled) coordinates x = (e [rad], e' [rad/s]).

    Attributes
    ----------
    kp, h, c : ndarray, shape (2,)
    phi : float
    channel : str
        ``"acceleration"`` (B = [0; I]) or ``"full"`` (B = I), :data:`CHANNELS`.
    B : ndarray, shape (4, m)
    weight : ndarray, shape (2,)
        ``(w_e, w_de)`` of ``W = diag(w_e I, w_de I)``.
    gamma : float
        Certified gain: ``V' <= -|W x|^2 + |g|^2 / gamma^2`` for ``x' = A(M(t)) x + B g`` and
        every M(t) in the box; any ``|g| <= gamma' |W x|`` with ``gamma' < gamma`` keeps the origin
        exponentially stable. [rad/s^2 per unit of |W x|] for the acceleration channel.
    gamma_opt : float
        ``1/sqrt(beta_1)`` of stage 1 (the solver's best, before the back-off).
    ceiling : float
        ``min over the vertices of 1/||W (sI - A(M))^-1 B||_inf`` (numpy): no common-P
        certificate can exceed it.
    vertex_ceilings : ndarray, shape (V,)
        ``1/||W (sI - A(M))^-1 B||_inf`` at each vertex (the per-vertex ceiling).
    P : ndarray, shape (4, 4)
    G : ndarray, shape (8 + m, 4)
        Finsler multiplier ``[G1; G2; G3]`` (unscaled).
    M_vertices : ndarray, shape (V, 2, 2)
    A_vertices : ndarray, shape (V, 4, 4)
        ``A(M)`` at the vertices; each passes :func:`ptsmc.analysis.lmi.verify.check_certificate`.
    A : ndarray, shape (4, 4)
        The vertex matrix with the largest Schur-block eigenvalue (the binding one).
    lmi_max_eig : float
        Largest eigenvalue of the Schur block ``[[PA + A^TP + W^TW, PB], [B^TP, -I/gamma^2]]`` over
        the vertices (numpy, < 0). Its size is in mixed units (the g rows scale with 1/gamma^2).
    lmi_margin : float
        Largest eigenvalue of the same block with g measured in units of gamma,
        ``[[PA + A^TP + W^TW, gamma PB], [gamma B^TP, -I]]`` (numpy, < 0): the unit-free margin.
    finsler_max_eig : float
        Largest eigenvalue of the descriptor block over the vertices (numpy, < 0): this is what
        proves the claim for the whole box.
    hurwitz : bool
        Every ``A_vertices`` is Hurwitz (python-control and numpy agree).
    backoff : float
        ``beta_2 / beta_1 - 1`` actually used.
    status_stage1, status_stage2 : dict
        Solver status words of both stages.
    """

    kp: np.ndarray
    h: np.ndarray
    c: np.ndarray
    phi: float
    channel: str
    B: np.ndarray = field(repr=False)
    weight: np.ndarray
    gamma: float
    gamma_opt: float
    ceiling: float
    vertex_ceilings: np.ndarray = field(repr=False)
    P: np.ndarray = field(repr=False)
    G: np.ndarray = field(repr=False)
    M_vertices: np.ndarray = field(repr=False)
    A_vertices: np.ndarray = field(repr=False)
    A: np.ndarray = field(repr=False)
    lmi_max_eig: float
    lmi_margin: float
    finsler_max_eig: float
    hurwitz: bool
    backoff: float
    status_stage1: dict
    status_stage2: dict

    @property
    def W(self) -> np.ndarray:
        """``diag(w_e I, w_de I)``."""
        return weight_matrix(self.weight)

    def to_dict(self) -> dict:
        """JSON-ready summary (the ``design`` entry of ``ptsmc lmi --json``), unscaled.

        Returns
        -------
        dict
            Lists and floats only; the channel is named in ``channel`` and ``channel_description``.
        """
        return {"kp": self.kp.tolist(), "h": self.h.tolist(), "c": self.c.tolist(),
                "phi": self.phi, "channel": self.channel,
                "channel_description": CHANNELS[self.channel], "B": self.B.tolist(),
                "weight": self.weight.tolist(), "W": self.W.tolist(),
                "coordinates": "x = (e1, e2, e1', e2') [rad, rad/s], unscaled",
                "gamma": self.gamma, "gamma_opt": self.gamma_opt, "ceiling": self.ceiling,
                "vertex_ceilings": self.vertex_ceilings.tolist(),
                "backoff": self.backoff,
                "A": self.A.tolist(), "P": self.P.tolist(),
                "A_vertices": self.A_vertices.tolist(),
                "M_vertices": self.M_vertices.tolist(),
                "lmi_max_eig": self.lmi_max_eig, "lmi_margin": self.lmi_margin,
                "finsler_max_eig": self.finsler_max_eig, "hurwitz": self.hurwitz,
                "status": self.status_stage2["claimedStatus"],
                "status_stage1": self.status_stage1["claimedStatus"]}


def _descriptor_problem(Abar, Ms, B, W, eps, *, beta_fixed=None, p_trace=None):
    n, m = Abar.shape[0], B.shape[1]
    P = pc.SymmetricVariable("P", n)
    G1 = pc.RealVariable("G1", (n, n))
    G2 = pc.RealVariable("G2", (n, n))
    G3 = pc.RealVariable("G3", (m, n))
    beta = pc.RealVariable("beta")
    t = pc.RealVariable("t")
    Ab = pc.Constant("Abar", Abar)
    WtW = pc.Constant("WtW", W.T @ W)
    prob = pc.Problem()
    margin = eps if beta_fixed is None else t
    for i, M in enumerate(Ms):
        En = _E(M)
        E, EB = pc.Constant(f"E{i}", En), pc.Constant(f"EB{i}", En @ B)
        L12 = P - G1 * E + Ab.T * G2.T
        L13 = G1 * EB + Ab.T * G3.T
        L23 = G2 * EB - E.T * G3.T
        L = pc.block([[WtW + G1 * Ab + Ab.T * G1.T, L12, L13],
                      [L12.T, -(G2 * E + E.T * G2.T), L23],
                      [L13.T, L23.T, -beta * np.eye(m) + G3 * EB + EB.T * G3.T]])
        prob.add_constraint(L << -margin * np.eye(2 * n + m))
    prob.add_constraint(P >> margin * np.eye(n))
    if p_trace is not None:
        prob.add_constraint(pc.trace(P) <= p_trace)
    if beta_fixed is None:
        prob.add_constraint(beta >= eps)
        prob.set_objective("min", beta)
    else:
        prob.add_constraint(beta == beta_fixed)
        prob.add_constraint(t <= 1.0)
        prob.set_objective("max", t)
    return prob, P, (G1, G2, G3), beta, t


def _stage1(Abar, Ms, B, W, eps, solver):
    prob, P, _, beta, _ = _descriptor_problem(Abar, Ms, B, W, eps)
    status, reason = solve(prob, solver, max_iterations=100, stall="status")
    if status["claimedStatus"] in ("infeasible", "failure", "solver error") or \
            status["problemStatus"] == "infeasible" or not beta.valued:
        raise LMIInfeasible(f"boundary-layer LMI (stage 1, min beta) has no solution, i.e. no one P "
                            f"for every M of the box (lightly damped loops may have none): "
                            f"{reason or 'no values'}", status, reason)
    Pv = variable_value(P)
    trace = float(np.trace(Pv)) if Pv is not None else math.nan
    return float(beta.value), status, trace


def _setup(kp, h, c, phi, bounds, channel, weight):
    Abar, _, _ = boundary_layer_matrices(kp, h, c, phi)
    B, W = channel_matrix(channel), weight_matrix(weight)
    Ms = inertia_vertices(bounds)
    As = closed_loop_A(Ms, kp, h, c, phi)
    ceilings = np.array([gamma_ceiling(A, B, W) for A in As])
    if not ceilings.min() > 0:
        raise LMIInfeasible("a vertex loop A(M) is not Hurwitz: no certificate exists")
    return Abar, B, W, Ms, As, ceilings


def certify_boundary_layer(kp, h, c, phi: float, bounds: InertiaBounds, *,
                           channel: str = "acceleration", weight=(1.0, 1.0), eps: float = 1e-6,
                           backoff: float = 0.05, solver: str = "cvxopt",
                           p_trace: float | None = None) -> BoundaryLayerCertificate:
    """Certify eq. (49) for the boundary-layer loop, channel B, over the Assumption 1 inertia box.

    Polytopic descriptor LMI of the module docstring (steps 3-5, conservative), solved in two
    stages and re-checked with numpy and python-control.

    Parameters
    ----------
    kp, h, c : pair of float
        Gains of eq. (8) (Remark 3: 5, 55, 5).
    phi : float
        Boundary-layer width, > 0 (Remark 3: 0.05).
    bounds : InertiaBounds
        Assumption 1 box, e.g. ``plant.inertia_bounds()`` (Table 2, all q2).
    channel : {"acceleration", "full"}
        Perturbation channel (:func:`channel_matrix`); "full" is the overstated contrast.
    weight : pair of float
        ``(w_e, w_de)`` of the state weighting :func:`weight_matrix`; (1, 1) unweighted.
    eps : float
        Strictness margin of stage 1, > 0.
    backoff : float
        Relative back-off of beta for stage 2, > 0: ``beta = (1 + backoff) beta_1``, doubled up to
        three times if cvxopt does not reach "optimal".
    solver : str
        picos solver (default ``"cvxopt"``).
    p_trace : float, optional
        Normalisation ``trace P <= p_trace`` of stage 2, > 0; default ten times the trace of
        stage 1's P (stage 1 has no such bound, so it cannot make a feasible problem infeasible).

    Returns
    -------
    BoundaryLayerCertificate

    Raises
    ------
    LMIInfeasible
        Stage 1 or 2 has no solution, stage 2 is not "optimal", or the independent check fails.
    InputError
        Invalid gains, channel, weight, eps, backoff, solver or bounds.
    """
    Abar, B, W, Ms, As, ceilings = _setup(kp, h, c, phi, bounds, channel, weight)
    ceiling = float(ceilings.min())
    eps = check_eps(eps)
    backoff = positive_float(backoff, "backoff")
    p_trace = None if p_trace is None else positive_float(p_trace, "p_trace")
    solver = check_solver(solver)
    sigma = ceiling                       # scale g so that the solver sees beta near 1
    Bs = sigma * B
    beta1, status1, trace1 = _stage1(Abar, Ms, Bs, W, eps, solver)
    if p_trace is None:
        p_trace = 10.0 * trace1 if math.isfinite(trace1) and trace1 > 0 else None
    for attempt in range(4):  # back off further (x2) while cvxopt stalls on the boundary
        used = backoff * 2**attempt
        beta2 = beta1 * (1.0 + used)
        prob, P, Gs, beta, t = _descriptor_problem(Abar, Ms, Bs, W, eps, beta_fixed=beta2,
                                                   p_trace=p_trace)
        status2, reason2 = solve(prob, solver, max_iterations=100, stall="status")
        margin = float(t.value) if t.valued else float("nan")
        if status2["claimedStatus"] == "optimal" and P.valued and margin > 0:
            break
    else:
        raise LMIInfeasible(
            f"boundary-layer LMI (stage 2, beta = {beta2 / sigma**2:.6g}) gave no certificate: "
            f"{reason2 or f'margin t = {margin:.3g} <= 0'}", status2, reason2)
    Pv = variable_value(P)
    Pv = 0.5 * (Pv + Pv.T)
    G1, G2, G3 = (variable_value(g) for g in Gs)
    # unscaled: with g = sigma g_s the physical block is D^-1 S_s D^-1, D = diag(I, I, sigma I),
    # so G3 (the rows of g) is divided by sigma
    Gv = np.vstack([G1, G2, G3 / sigma])
    gamma = sigma / math.sqrt(beta2)
    beta_phys = beta2 / sigma**2
    checks = [check_certificate(A, Pv, gamma, B=B, W=W) for A in As]
    fins = [float(np.linalg.eigvalsh(finsler_block(Abar, M, Pv, Gv, beta_phys, B, W)).max())
            for M in Ms]
    hur = [hurwitz_check(A) for A in As]
    worst = int(np.argmax([ch.max_block_eig for ch in checks]))
    D = np.diag(np.concatenate([np.ones(4), np.full(B.shape[1], gamma)]))
    lmi_margin = max(float(np.linalg.eigvalsh(D @ schur_block(A, Pv, gamma, B, W) @ D).max())
                 for A in As)
    if not (all(ch.ok for ch in checks) and max(fins) < 0 and lmi_margin < 0 and all(x.hurwitz for x in hur)):
        raise LMIInfeasible(
            "solver claimed a certificate but the independent numpy check fails: "
            f"max Schur-block eigenvalue {checks[worst].max_block_eig:.3g}, "
            f"max descriptor eigenvalue {max(fins):.3g}", status2, "independent check failed")
    return BoundaryLayerCertificate(
        kp=gain_pair(kp, "kp"), h=gain_pair(h, "h"), c=gain_pair(c, "c"), phi=float(phi),
        channel=channel, B=B, weight=np.diag(W)[[0, 2]].copy(), gamma=gamma,
        gamma_opt=sigma / math.sqrt(beta1), ceiling=ceiling, vertex_ceilings=ceilings, P=Pv, G=Gv,
        M_vertices=Ms,
        A_vertices=As, A=As[worst], lmi_max_eig=checks[worst].max_block_eig,
        lmi_margin=lmi_margin, finsler_max_eig=max(fins), hurwitz=all(x.hurwitz and x.agree for x in hur),
        backoff=used, status_stage1=status1, status_stage2=status2)


@dataclass(frozen=True)
class BoundaryLayerDesign:
    """Line search over kp (kp1 = kp2) with h, c, phi fixed; each kp a convex SDP.

    Attributes
    ----------
    kp_grid : ndarray, shape (K,)
        The grid (with ``keep`` added if it was not on it), in the order given [N m/rad].
    gamma_opt : ndarray, shape (K,)
        Stage-1 gamma for each kp (nan where infeasible).
    gamma_ceiling : ndarray, shape (K,)
        ``min over the vertices of 1/||W (sI - A(M))^-1 B||_inf`` (numpy only): no common-P
        gamma can exceed it.
    gamma_rtol : float
        Certificates with ``gamma_opt >= (1 - gamma_rtol) max(gamma_opt)`` count as equal.
    equal : ndarray of bool, shape (K,)
        Which kp of the grid have a certificate equal to the best in that sense.
    keep : float
        The kp to keep unless the certificate prefers another (the gains' own kp).
    certificate : BoundaryLayerCertificate
        Verified certificate at the chosen kp: ``keep`` when it is among the ``equal`` ones (the
        LMI cannot tell it from the best), else the kp of the largest gamma.
    """

    kp_grid: np.ndarray
    gamma_opt: np.ndarray
    gamma_ceiling: np.ndarray
    gamma_rtol: float
    equal: np.ndarray
    keep: float
    certificate: BoundaryLayerCertificate

    @property
    def kp(self) -> float:
        """The chosen kp (both joints) [N m/rad]."""
        return float(self.certificate.kp[0])

    @property
    def kept(self) -> bool:
        """The chosen kp is ``keep``: the certificate gives no reason for another."""
        return self.kp == self.keep


def design_boundary_layer(h, c, phi: float, bounds: InertiaBounds,
                          kp_grid: Sequence[float] = (0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0), *,
                          keep: float, channel: str = "acceleration", weight=(1.0, 1.0),
                          eps: float = 1e-6, backoff: float = 0.05, solver: str = "cvxopt",
                          gamma_rtol: float = 0.01) -> BoundaryLayerDesign:
    r"""Ask the polytopic boundary-layer LMI which kp of eq. (8) it prefers; keep ``keep`` if none.

    For each kp of ``kp_grid`` (kp1 = kp2) stage 1 of :func:`certify_boundary_layer` gives
    gamma_opt(kp), the largest perturbation gain the LMI certifies over the inertia box.

    Design rule
    -----------
    The certificates within ``gamma_rtol`` of the best one,

    .. math::  \gamma_{opt}(k_p) \ge (1 - \mathrm{gamma\_rtol})\,\max_{grid}\gamma_{opt},

    count as equal: differences far below 1 % in gamma are not a robustness difference anyone can
    use (gamma bounds an unknown perturbation gain, and the certified gamma already gives away the
    back-off). If ``keep`` (the gains' own kp, the paper's 5) is among them, the LMI gives no
    reason to change it and it is kept; otherwise the kp of the largest gamma is taken. In the
    acceleration channel gamma is set by the damping ``h/phi`` and the largest inertia (module
    docstring, step 6) and moves in the fifth digit with kp, so the LMI does **not** determine kp:
    every kp of a moderate grid is an equal certificate, and the design keeps ``keep``.

    Parameters
    ----------
    h, c : pair of float
        Switching gain [N m] and sliding slope [1/s], > 0 (Remark 3: 55, 5).
    phi : float
        Boundary-layer width, > 0 (0.05).
    bounds : InertiaBounds
        Assumption 1 box.
    kp_grid : sequence of float
        Candidate kp values, finite, >= 0.
    keep : float
        The kp kept unless the certificate prefers another (>= 0; the paper's 5).
    channel, weight, eps, backoff, solver
        As in :func:`certify_boundary_layer`.
    gamma_rtol : float
        Relative tolerance of "equal certificate", ``0 <= gamma_rtol < 1`` (0: plain argmax).

    Returns
    -------
    BoundaryLayerDesign

    Raises
    ------
    LMIInfeasible
        No kp of the grid is feasible, or the chosen one fails :func:`certify_boundary_layer`.
    InputError
        Empty or invalid grid or keep, gamma_rtol outside [0, 1), or invalid h, c, phi, eps,
        solver.
    """
    grid = finite_vector(kp_grid, "kp_grid")   # no strings, no bools; not empty
    if np.any(grid < 0):
        raise InputError(f"kp_grid must be a non-empty sequence of finite values >= 0, got {kp_grid!r}")
    keep = nonnegative_float(keep, "keep")
    if keep not in grid:
        grid = np.append(grid, keep)
    gamma_rtol = nonnegative_float(gamma_rtol, "gamma_rtol")
    if gamma_rtol >= 1.0:
        raise InputError(f"gamma_rtol must be < 1, got {gamma_rtol}")
    eps = check_eps(eps)
    solver = check_solver(solver)
    gam = np.full(grid.size, np.nan)
    ceil = np.empty(grid.size)
    for i, k in enumerate(grid):
        Abar, B, W, Ms, _, ceils = _setup((k, k), h, c, phi, bounds, channel, weight)
        ceil[i] = ceils.min()
        try:
            gam[i] = ceil[i] / math.sqrt(_stage1(Abar, Ms, ceil[i] * B, W, eps, solver)[0])
        except LMIInfeasible:
            continue
    if np.all(np.isnan(gam)):
        raise LMIInfeasible("no kp of kp_grid gives a feasible boundary-layer LMI")
    with np.errstate(invalid="ignore"):
        equal = gam >= (1.0 - gamma_rtol) * np.nanmax(gam)
    chosen = keep if equal[int(np.flatnonzero(grid == keep)[0])] else float(grid[np.nanargmax(gam)])
    cert = certify_boundary_layer((chosen, chosen), h, c, phi, bounds, channel=channel,
                                  weight=weight, eps=eps, backoff=backoff, solver=solver)
    return BoundaryLayerDesign(grid, gam, ceil, gamma_rtol, equal, keep, cert)
