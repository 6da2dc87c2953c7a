r"""A boundary-layer design that certifies: a polytopic descriptor LMI (Finsler's lemma).

3. **A corrected design** (:func:`certify_boundary_layer`, :func:`design_boundary_layer`), derived
   below. It returns a certificate (gains, gamma, P, the vertex matrices A) that passes
   :func:`ptsmc.verify.check_certificate` independently.

Derivation of the corrected design
----------------------------------
Inside the boundary layer ``|s_i| <= phi`` the law (8) with ``sat`` is the stiff PD
``tau = Kt e + Kd e'``, ``Kt = diag(kp + h c / phi)``, ``Kd = diag(h / phi)``. With
``e = qd - q`` the plant (1) gives ``M(q) e'' = -Kt e - Kd e' + w``, ``w = M qd'' + N + F - d``.
For ``x = (e, e')``:

.. math::  E(M)\,\dot x = \bar A x + E(M) g, \qquad E(M) = \mathrm{diag}(I, M),\quad
           \bar A = \begin{bmatrix} 0 & I \\ -K_t & -K_d \end{bmatrix},

i.e. ``x' = A(M) x + g`` with ``A(M) = E(M)^-1 Abar = [[0, I], [-M^-1 Kt, -M^-1 Kd]]`` and
``g = (0, M^-1 w)`` the paper's perturbation. ``A(M)`` depends on ``M^-1``, not affinely on M, so
checking eq. (49) at inertia vertices proves nothing for the interior. The descriptor form is
affine in M. Eq. (49) for ``A(M)`` says ``2 x^T P y + x^T (I + gamma^2 P P) x < 0`` for all
``x != 0`` with ``Abar x - E(M) y = 0`` (``y = x'``). By Finsler's lemma this holds if (and, for
one M, only if) some ``G = [G1; G2]`` (2n x n each) gives

.. math::  \begin{bmatrix} I + G_1 \bar A + \bar A^T G_1^T & P - G_1 E + \bar A^T G_2^T & P \\
           \star & -(G_2 E + E^T G_2^T) & 0 \\ P & 0 & -\beta I \end{bmatrix} \prec 0,
           \qquad \beta = 1/\gamma^2

(the last row/column is the Schur complement of ``gamma^2 P P``). This is linear in
``(P, G1, G2, beta)`` and affine in ``E(M)``. Imposing it with one common ``(P, G, beta)`` at every
vertex of the Assumption 1 box ``m_ij^- <= m_ij <= m_ij^+`` (eq. 11) makes it hold on the whole
box by convexity. So ``V = x^T P x`` satisfies eq. (49) for every ``M`` in the box, also when
``M(q(t))`` varies in time (a common quadratic Lyapunov function). The formulation is therefore
**conservative, not exact**: a common G for all vertices, and the box is larger than the set of
``M(q)`` the arm really reaches. It certifies only the boundary-layer dynamics: reaching the layer
is Theorem 1's job, eq. (18) (:mod:`ptsmc.theorem1`).

What it can and cannot say about the gains
------------------------------------------
* **A ceiling, below 1 for any gains.** Eq. (49) with ``P > 0`` implies the bounded-real bound
  ``||(sI - A)^-1||_inf < 1/gamma`` (:func:`ptsmc.verify.gamma_ceiling`), so at ``s = 0``
  ``gamma < 1/||A^-1||_2``. Here ``A(M)^-1 = [[-Kt^-1 Kd, -Kt^-1 M], [I, 0]]``; applied to
  ``(w1, 0)`` it gives ``(-Kt^-1 Kd w1, w1)``, hence for every M

  .. math::  \gamma < \frac{c'}{\sqrt{1 + c'^2}} < 1, \qquad
             c' = \min_i \frac{K_{t,i}}{K_{d,i}} = \min_i \Big(c_i + \frac{k_{p,i}\,\phi}{h_i}\Big).

  The kinematic row ``e' = e'`` cannot be sped up.
* **The LMI optimum meets the ceiling.** Over the Table 2 box the stage-1 gamma equals
  ``min over vertices of 1/||A(M)^-1||_2`` to solver accuracy (:class:`BoundaryLayerDesign`
  reports both; the test suite checks it). So gamma depends on the gains only through ``c'``:
  it rises with kp and c, falls with h, and tends to 1 as ``c' -> oo`` with no maximiser. With
  the paper's h and phi, ``kp phi / h = kp / 1100`` 1/s against ``c = 5`` 1/s: kp moves gamma in
  the fourth digit. "Maximise gamma" over a grid of kp therefore returns the grid's largest kp,
  an artefact of the grid. The LMI cannot decide kp (nor h or c: maximising gamma over them runs
  away the same way, c -> oo). :func:`design_boundary_layer` applies the least-gain rule stated
  there instead; h and c stay those of Remark 3, to be decided by what this LMI does not see
  (reaching, condition (18), noise on s against phi).

Each certificate is computed in two stages. Stage 1 minimises beta. cvxopt often ends this
degenerate problem with status "unknown" near the optimum. Stage 2 fixes
``beta = (1 + backoff) beta_1`` and maximises the margin ``t`` (``LMI << -t I``, ``P >> t I``,
``trace P <= p_trace``). Only an "optimal" stage 2 whose (P, gamma) pass the numpy check at every
vertex is returned. Anything else raises :class:`LMIInfeasible` with the solver's words.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import picos as pc

from ptsmc.analysis.sdp import LMIInfeasible, check_eps, check_solver, gain_pair, solve, variable_value
from ptsmc.analysis.verify import check_certificate, gamma_ceiling, hurwitz_check
from ptsmc.control.controllers import boundary_layer_gains
from ptsmc.control.linear import closed_loop_matrix
from ptsmc.model.plant import InertiaBounds
from ptsmc.validate import nonnegative_float, positive_float

__all__ = [
    "BoundaryLayerCertificate",
    "BoundaryLayerDesign",
    "boundary_layer_matrices",
    "inertia_vertices",
    "closed_loop_A",
    "finsler_block",
    "certify_boundary_layer",
    "design_boundary_layer",
]

# --------------------------------------------------------------------------------------------
# The corrected (boundary-layer, polytopic descriptor) design
# --------------------------------------------------------------------------------------------


def boundary_layer_matrices(kp, h, c, phi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inside-the-layer PD gains of eq. (8) with sat: ``Kt = kp + h c/phi``, ``Kd = h/phi``.

    Parameters
    ----------
    kp, h : pair of float
        Proportional gain [N m/rad] (>= 0) and switching gain [N m] (> 0).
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
    Abar = np.block([[np.zeros((2, 2)), np.eye(2)], [-Kt, -Kd]])
    return Abar, Kt, Kd


def inertia_vertices(bounds: InertiaBounds) -> np.ndarray:
    """Vertices of the Assumption 1 box, eq. (11): every (m11, m12, m22) bound combination.

    Returns
    -------
    ndarray, shape (V, 2, 2)
        Distinct symmetric vertex matrices (a degenerate range gives one value).

    Raises
    ------
    ValueError
        ``bounds`` is not an InertiaBounds, or a vertex is not positive definite (then the box
        contains singular inertias and no certificate can cover it).
    """
    if not isinstance(bounds, InertiaBounds):
        raise ValueError(f"bounds must be an InertiaBounds, got {type(bounds).__name__}")
    out: list[np.ndarray] = []
    for a, m, d in itertools.product(sorted(set(bounds.m11)), sorted(set(bounds.m12)),
                                     sorted(set(bounds.m22))):
        M = np.array([[a, m], [m, d]], dtype=float)
        if np.linalg.eigvalsh(M).min() <= 0:
            raise ValueError(f"inertia box vertex {M.tolist()} is not positive definite")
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
    """
    _, Kt, Kd = boundary_layer_matrices(kp, h, c, phi)
    M = np.asarray(M, dtype=float)
    if M.shape[-2:] != (2, 2) or M.ndim not in (2, 3):
        raise ValueError(f"M must have shape (2, 2) or (V, 2, 2), got {M.shape}")
    return closed_loop_matrix(M, Kt, Kd)


def finsler_block(Abar, M, P, G, beta) -> np.ndarray:
    """The descriptor (Finsler) LMI block of the corrected design at one inertia M (numpy).

    ``[[I + G1 Abar + Abar^T G1^T, P - G1 E + Abar^T G2^T, P], [*, -(G2 E + E^T G2^T), 0],
    [P, 0, -beta I]]`` with ``E = diag(I, M)`` and ``G = [G1; G2]``; shape (12, 12).
    """
    n = Abar.shape[0]
    E = np.block([[np.eye(2), np.zeros((2, 2))], [np.zeros((2, 2)), np.asarray(M, float)]])
    G1, G2 = G[:n], G[n:]
    L12 = P - G1 @ E + Abar.T @ G2.T
    Z = np.zeros((n, n))
    S = np.block([[np.eye(n) + G1 @ Abar + Abar.T @ G1.T, L12, P],
                  [L12.T, -(G2 @ E + E.T @ G2.T), Z],
                  [P, Z, -beta * np.eye(n)]])
    return 0.5 * (S + S.T)


@dataclass(frozen=True)
class BoundaryLayerCertificate:
    """A verified certificate for the boundary-layer closed loop over the inertia box.

    Attributes
    ----------
    kp, h, c : ndarray, shape (2,)
    phi : float
    gamma : float
        Certified perturbation gain: any ``||g(x)|| <= gamma ||x||`` in ``x' = A(M(t)) x + g``
        keeps the origin exponentially stable for every M(t) in the box.
    gamma_opt : float
        ``1/sqrt(beta_1)`` of stage 1 (the solver's best, before the back-off).
    P : ndarray, shape (4, 4)
    G : ndarray, shape (8, 4)
        Finsler multiplier ``[G1; G2]``.
    M_vertices : ndarray, shape (V, 2, 2)
    A_vertices : ndarray, shape (V, 4, 4)
        ``A(M)`` at the vertices; each passes :func:`ptsmc.verify.check_certificate`.
    A : ndarray, shape (4, 4)
        The vertex matrix with the largest eq. (61) eigenvalue (the binding one).
    lmi_max_eig : float
        Largest eigenvalue of the eq. (61) block over the vertices (numpy, < 0).
    finsler_max_eig : float
        Largest eigenvalue of the descriptor block over the vertices (numpy, < 0): this is what
        proves the claim for the whole box.
    hurwitz : bool
        Every ``A_vertices`` is Hurwitz (python-control and numpy agree).
    status_stage1, status_stage2 : dict
        Solver status words of both stages.
    """

    kp: np.ndarray
    h: np.ndarray
    c: np.ndarray
    phi: float
    gamma: float
    gamma_opt: float
    P: np.ndarray = field(repr=False)
    G: np.ndarray = field(repr=False)
    M_vertices: np.ndarray = field(repr=False)
    A_vertices: np.ndarray = field(repr=False)
    A: np.ndarray = field(repr=False)
    lmi_max_eig: float
    finsler_max_eig: float
    hurwitz: bool
    status_stage1: dict
    status_stage2: dict

    def to_dict(self) -> dict:
        """JSON-ready summary (the ``design`` entry of ``ptsmc lmi --json``)."""
        return {"kp": self.kp.tolist(), "h": self.h.tolist(), "c": self.c.tolist(),
                "phi": self.phi, "gamma": self.gamma, "gamma_opt": self.gamma_opt,
                "A": self.A.tolist(), "P": self.P.tolist(),
                "A_vertices": self.A_vertices.tolist(),
                "M_vertices": self.M_vertices.tolist(),
                "lmi_max_eig": self.lmi_max_eig, "finsler_max_eig": self.finsler_max_eig,
                "hurwitz": self.hurwitz, "status": self.status_stage2["claimedStatus"]}


def _descriptor_problem(Abar, Ms, eps, *, beta_fixed=None, p_trace=1e3):
    n = Abar.shape[0]
    P = pc.SymmetricVariable("P", n)
    G1 = pc.RealVariable("G1", (n, n))
    G2 = pc.RealVariable("G2", (n, n))
    beta = pc.RealVariable("beta")
    t = pc.RealVariable("t")
    Ab = pc.Constant("Abar", Abar)
    In = pc.Constant("I", np.eye(n))
    Z = pc.Constant("0", np.zeros((n, n)))
    prob = pc.Problem()
    margin = eps if beta_fixed is None else t
    for i, M in enumerate(Ms):
        E = pc.Constant(f"E{i}", np.block([[np.eye(2), np.zeros((2, 2))],
                                            [np.zeros((2, 2)), M]]))
        L12 = P - G1 * E + Ab.T * G2.T
        L = pc.block([[In + G1 * Ab + Ab.T * G1.T, L12, P],
                      [L12.T, -(G2 * E + E.T * G2.T), Z],
                      [P, Z, -beta * In]])
        prob.add_constraint(L << -margin * np.eye(3 * n))
    prob.add_constraint(P >> margin * np.eye(n))
    prob.add_constraint(pc.trace(P) <= p_trace)
    if beta_fixed is None:
        prob.add_constraint(beta >= eps)
        prob.set_objective("min", beta)
    else:
        prob.add_constraint(beta == beta_fixed)
        prob.add_constraint(t <= 1.0)
        prob.set_objective("max", t)
    return prob, P, G1, G2, beta, t


def _stage1(Abar, Ms, eps, solver):
    prob, P, G1, G2, beta, _ = _descriptor_problem(Abar, Ms, eps)
    status, reason = solve(prob, solver, max_iterations=100)
    if status["claimedStatus"] in ("infeasible", "failure", "solver error") or \
            status["problemStatus"] == "infeasible" or not beta.valued:
        raise LMIInfeasible(f"boundary-layer LMI (stage 1, min beta) has no solution: "
                            f"{reason or 'no values'}", status, reason)
    return float(beta.value), status


def certify_boundary_layer(kp, h, c, phi: float, bounds: InertiaBounds, eps: float = 1e-6,
                           backoff: float = 0.1, solver: str = "cvxopt",
                           p_trace: float = 1e3) -> BoundaryLayerCertificate:
    """Certify eq. (49) for the boundary-layer closed loop over the Assumption 1 inertia box.

    Polytopic descriptor LMI of the module docstring (conservative), solved in two stages and
    re-checked with numpy and python-control.

    Parameters
    ----------
    kp, h, c : pair of float
        Gains of eq. (8) (the proposed law's: ``load_dataset().controllers["proposed"]``).
    phi : float
        Boundary-layer width, > 0.
    bounds : InertiaBounds
        Assumption 1 box (e.g. ``plant.inertia_bounds()``: all q2).
    eps : float
        Strictness margin of stage 1, > 0.
    backoff : float
        Relative back-off of beta for stage 2, > 0: ``beta = (1 + backoff) beta_1``, doubled up to
        three times if cvxopt does not reach "optimal".
    solver : str
        picos solver (default ``"cvxopt"``).
    p_trace : float
        Normalisation ``trace P <= p_trace`` of both stages, > 0.

    Returns
    -------
    BoundaryLayerCertificate

    Raises
    ------
    LMIInfeasible
        Stage 1 or 2 has no solution, stage 2 is not "optimal", or the independent check fails.
    ValueError
        Invalid gains, eps, backoff, solver or bounds.
    """
    Abar, _, _ = boundary_layer_matrices(kp, h, c, phi)
    eps = check_eps(eps)
    backoff = positive_float(backoff, "backoff")
    p_trace = positive_float(p_trace, "p_trace")
    solver = check_solver(solver)
    Ms = inertia_vertices(bounds)
    beta1, status1 = _stage1(Abar, Ms, eps, solver)
    for attempt in range(4):  # back off further (x2) while cvxopt stalls on the boundary
        beta2 = beta1 * (1.0 + backoff * 2**attempt)
        prob, P, G1, G2, beta, t = _descriptor_problem(Abar, Ms, eps, beta_fixed=beta2,
                                                       p_trace=p_trace)
        status2, reason2 = solve(prob, solver, max_iterations=100)
        margin = float(t.value) if t.valued else float("nan")
        if status2["claimedStatus"] == "optimal" and P.valued and margin > 0:
            break
    else:
        raise LMIInfeasible(
            f"boundary-layer LMI (stage 2, beta = {beta2:.6g}) gave no certificate: "
            f"{reason2 or f'margin t = {margin:.3g} <= 0'}", status2, reason2)
    Pv, Gv = variable_value(P), np.vstack([variable_value(G1), variable_value(G2)])
    Pv = 0.5 * (Pv + Pv.T)
    gamma = 1.0 / math.sqrt(beta2)
    As = closed_loop_A(Ms, kp, h, c, phi)
    checks = [check_certificate(A, Pv, gamma) for A in As]
    fins = [float(np.linalg.eigvalsh(finsler_block(Abar, M, Pv, Gv, beta2)).max()) for M in Ms]
    hur = [hurwitz_check(A) for A in As]
    worst = int(np.argmax([ch.max_block_eig for ch in checks]))
    if not (all(ch.ok for ch in checks) and max(fins) < 0 and all(x.hurwitz for x in hur)):
        raise LMIInfeasible(
            "solver claimed a certificate but the independent numpy check fails: "
            f"max eq. (61) eigenvalue {checks[worst].max_block_eig:.3g}, "
            f"max descriptor eigenvalue {max(fins):.3g}", status2, "independent check failed")
    return BoundaryLayerCertificate(
        kp=gain_pair(kp, "kp"), h=gain_pair(h, "h"), c=gain_pair(c, "c"), phi=float(phi),
        gamma=gamma, gamma_opt=1.0 / math.sqrt(beta1), P=Pv, G=Gv, M_vertices=Ms,
        A_vertices=As, A=As[worst], lmi_max_eig=checks[worst].max_block_eig,
        finsler_max_eig=max(fins), hurwitz=all(x.hurwitz and x.agree for x in hur),
        status_stage1=status1, status_stage2=status2)


@dataclass(frozen=True)
class BoundaryLayerDesign:
    """Line search over kp (kp1 = kp2) with h, c, phi fixed; each kp a convex SDP.

    Attributes
    ----------
    kp_grid : ndarray, shape (K,)
        The grid, in the order given [N m/rad].
    gamma_opt : ndarray, shape (K,)
        Stage-1 gamma for each kp (nan where infeasible).
    gamma_ceiling : ndarray, shape (K,)
        ``min over the vertices of 1/||A(M)^-1||_2`` (:func:`ptsmc.verify.gamma_ceiling`, numpy
        only): no gamma of eq. (49) can exceed it, and ``gamma_opt`` meets it.
    gamma_rtol : float
        Certificates with ``gamma_opt >= (1 - gamma_rtol) max(gamma_opt)`` count as equal.
    equal : ndarray of bool, shape (K,)
        Which kp of the grid have a certificate equal to the best in that sense.
    certificate : BoundaryLayerCertificate
        Verified certificate at the chosen kp, the smallest kp among the ``equal`` ones.
    """

    kp_grid: np.ndarray
    gamma_opt: np.ndarray
    gamma_ceiling: np.ndarray
    gamma_rtol: float
    equal: np.ndarray
    certificate: BoundaryLayerCertificate

    @property
    def kp(self) -> float:
        """The chosen kp (both joints) [N m/rad]."""
        return float(self.certificate.kp[0])


def design_boundary_layer(h, c, phi: float,
                          kp_grid: Sequence[float] = (0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0),
                          *, bounds: InertiaBounds, eps: float = 1e-6,
                          backoff: float = 0.1, solver: str = "cvxopt",
                          gamma_rtol: float = 0.01) -> BoundaryLayerDesign:
    r"""Choose kp for eq. (8) with the polytopic boundary-layer LMI: least gain among equal gammas.

    For each kp of ``kp_grid`` (kp1 = kp2) stage 1 of :func:`certify_boundary_layer` gives
    gamma_opt(kp), the largest perturbation gain eq. (49) certifies over the inertia box.

    Design rule
    -----------
    Among the kp whose certificate is as good as the best one within ``gamma_rtol``,

    .. math::  \gamma_{opt}(k_p) \ge (1 - \mathrm{gamma\_rtol})\,\max_{grid}\gamma_{opt},

    take the *smallest* kp, and certify it. Why not the largest gamma: gamma_opt meets the numpy
    ceiling ``1/||A^-1||_2 <= c'/sqrt(1 + c'^2)``, ``c' = c + kp phi/h`` (module docstring), which
    rises with kp for ever, so its maximiser on a grid is the grid's top value, an artefact. Why a
    tolerance: differences far below 1 % in gamma are not a robustness difference anyone can use,
    since gamma bounds an unknown perturbation gain and the certified gamma already gives away
    ``1 - 1/sqrt(1 + backoff)`` (4.7 % at the default back-off). Why the least gain: a larger kp buys
    nothing the certificate can see, but costs torque (kp |e| outside the layer) and passes more
    measurement noise. The result says what the LMI can decide: if every grid point is equal, the
    rule returns the grid's smallest kp, i.e. the certificate gives no reason for a larger kp; it
    does *not* say that this kp is better than the paper's 5.

    Parameters
    ----------
    h, c : pair of float
        Switching gain [N m] and sliding slope [1/s], > 0.
    phi : float
        Boundary-layer width, > 0.
    kp_grid : sequence of float
        Candidate kp values, finite, >= 0.
    bounds, eps, backoff, solver
        As in :func:`certify_boundary_layer`.
    gamma_rtol : float
        Relative tolerance of "equal certificate", ``0 <= gamma_rtol < 1`` (0: plain argmax, ties
        to the smaller kp).

    Returns
    -------
    BoundaryLayerDesign

    Raises
    ------
    LMIInfeasible
        No kp of the grid is feasible, or the chosen one fails :func:`certify_boundary_layer`.
    ValueError
        Empty or invalid grid, gamma_rtol outside [0, 1), or invalid h, c, phi, eps, solver.
    """

    try:
        grid = np.asarray(kp_grid, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"kp_grid must be a sequence of numbers, got {kp_grid!r}") from None
    if grid.size == 0 or not np.all(np.isfinite(grid)) or np.any(grid < 0):
        raise ValueError(f"kp_grid must be a non-empty sequence of finite values >= 0, got {kp_grid!r}")
    gamma_rtol = nonnegative_float(gamma_rtol, "gamma_rtol")
    if gamma_rtol >= 1.0:
        raise ValueError(f"gamma_rtol must be < 1, got {gamma_rtol}")
    eps = check_eps(eps)
    solver = check_solver(solver)
    Ms = inertia_vertices(bounds)
    gam = np.full(grid.size, np.nan)
    ceil = np.empty(grid.size)
    for i, k in enumerate(grid):
        Abar, _, _ = boundary_layer_matrices((k, k), h, c, phi)
        ceil[i] = min(gamma_ceiling(A) for A in closed_loop_A(Ms, (k, k), h, c, phi))
        try:
            gam[i] = 1.0 / math.sqrt(_stage1(Abar, Ms, eps, solver)[0])
        except LMIInfeasible:
            continue
    if np.all(np.isnan(gam)):
        raise LMIInfeasible("no kp of kp_grid gives a feasible boundary-layer LMI")
    with np.errstate(invalid="ignore"):
        equal = gam >= (1.0 - gamma_rtol) * np.nanmax(gam)
    chosen = float(grid[equal].min())
    cert = certify_boundary_layer((chosen, chosen), h, c, phi, bounds=bounds, eps=eps,
                                  backoff=backoff, solver=solver)
    return BoundaryLayerDesign(grid, gam, ceil, gamma_rtol, equal, cert)
