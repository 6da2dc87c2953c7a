"""The LMI report of ``ptsmc lmi`` and ``reproduce``: the paper's LMI, its relaxation, the design.

One JSON-ready object (:func:`lmi_summary`) and its human summary (:func:`format_summary`), so the
command line and :mod:`ptsmc.audit.reproduce` print and store the same numbers.
"""

from __future__ import annotations

import numpy as np

from ptsmc.errors import InputError
from ptsmc.problem.controllers import ProposedController
from ptsmc.problem.plant import Plant

__all__ = ["lmi_summary", "format_summary"]


def lmi_summary(law: ProposedController, plant: Plant, eps: float = 1e-6,
                solver: str = "cvxopt", progress=None) -> dict:
    """Solve the paper's LMI (64)-(65), its free-X relaxation and the boundary-layer design.

    Parameters
    ----------
    law : ProposedController
        The gains: ``kp`` enters the paper's LMI (K = [[0, 0], [Kp, 0]]); kp, h, c, phi the
        boundary-layer certificate.
    plant : Plant
        Its Assumption 1 inertia box (all q2) is the polytope of the certificate.
    eps : float
        Strictness margin, > 0.
    solver : str
        picos solver.
    progress : callable, optional
        ``progress(message)`` is called before each of the three solves (the command line
        prints it on a terminal).

    Returns
    -------
    dict
        ``paper``, ``paper_free_X`` and ``design`` (the ``to_dict()`` of each result).
        ``paper["status"]`` is "infeasible" when the solver's problem status is (cvxopt's claimed
        word is ``paper["solver_claimed_status"]``); ``paper["infeasibility_proof"]`` is the
        solver-independent proof (eigenvector argument, a numpy-checked dual certificate, and
        cvxopt's Farkas ray checked by the same code). ``design`` is the boundary-layer
        certificate in the acceleration channel ``B = [0; I]`` (named in ``design["channel"]``),
        unweighted, in unscaled coordinates: "A" and "P" are the binding vertex matrix and the
        Lyapunov matrix, "lmi_max_eig" the largest eigenvalue of the Schur block
        ``[[PA + A^TP + I, PB], [B^TP, -I/gamma^2]]`` there.

    Raises
    ------
    LMIInfeasible
        The design has no certificate.
    SolverError
        A solve ran out of its iteration or time budget (:func:`ptsmc.analysis.lmi.sdp.solve`); the
        message names the problem.
    InputError
        Invalid eps, solver, law or plant (checked before any solve; the law's gains were
        checked by :class:`ProposedController`, the rules of ``gains.toml``: kp >= 0).
    """
    from ptsmc.analysis.lmi.design import certify_boundary_layer
    from ptsmc.analysis.lmi.paper import paper_lmi, paper_lmi_free_X
    from ptsmc.analysis.lmi.sdp import check_eps, check_solver
    from ptsmc.errors import SolverError

    if not isinstance(law, ProposedController):
        raise InputError(f"law must be a ProposedController, got {type(law).__name__}")
    if not isinstance(plant, Plant):
        raise InputError(f"plant must be a Plant, got {type(plant).__name__}")
    eps = check_eps(eps)  # every option checked before the first solve
    solver = check_solver(solver)
    bounds = plant.inertia_bounds()
    parts = {}
    for key, what, run in [
            ("paper", "paper LMI (64)-(65) with K = [[0,0],[Kp,0]]",
             lambda: paper_lmi(kp_structure=True, kp=law.kp, eps=eps, solver=solver)),
            ("paper_free_X", "paper LMI with X free",
             lambda: paper_lmi_free_X(eps=eps, solver=solver)),
            ("design", "boundary-layer design",
             lambda: certify_boundary_layer(law.kp, law.h, law.c, law.phi, bounds, eps=eps,
                                            solver=solver))]:
        if progress is not None:
            progress(f"lmi: solving the {what}")
        try:
            parts[key] = run().to_dict()
        except SolverError as exc:  # name the problem that stalled
            raise SolverError(f"{what}, eps = {eps:g}: {exc}") from None
    return parts


def _fmt(x) -> str:
    return "none" if x is None else f"{x:.6g}"


def format_summary(out: dict, eps: float = 1e-6) -> str:
    """Return the human summary of :func:`lmi_summary`'s object.

    Parameters
    ----------
    out : dict
        As returned by :func:`lmi_summary`.
    eps : float
        The margin it was solved with (printed as the floor of beta).

    Returns
    -------
    str
        Several lines.
    """
    p, f, d = out["paper"], out["paper_free_X"], out["design"]
    kmax = None if f["K"] is None else float(np.max(np.abs(f["K"])))
    proof = p.get("infeasibility_proof")
    lines = [
        f"Paper LMI (64)-(65) with X = P K, K = [[0,0],[Kp,0]] (our reading; (64) has X free), "
        f"Kp = diag{tuple(p['kp'])}: {p['status']}",
        f"  solver: claimed={p['solver_claimed_status']} problem={p['problem_status']} "
        f"primal={p['primal_status']}; beta={_fmt(p['beta'])}",
    ]
    if proof is not None:
        lines.append(f"  proof without the solver: A_new has max real part "
                     f"{proof['max_real_part']:.3g} (trace {proof['trace_A']:.3g}); dual "
                     f"certificate valid: {proof['dual']['valid']} (residual "
                     f"{proof['dual']['residual']:.1e}, <Z, F0> = {proof['dual']['objective']:.3g})")
        if "solver_dual" in proof:
            sd = proof["solver_dual"]
            lines.append(f"  cvxopt's Farkas ray checked in numpy: valid {sd['valid']} "
                         f"(residual {sd['residual']:.1e}, tol 1e-6)")
    return "\n".join(lines + [
        "Paper LMI with X free (relaxation):",
        f"  status {f['status']}; beta={_fmt(f['beta'])} (floor eps={eps:g}); "
        f"K proportional: {f['proportional']}; max |K| = {_fmt(kmax)}",
        f"Boundary-layer certificate (polytopic descriptor LMI over the Assumption 1 box), "
        f"kp={d['kp']}, h={d['h']}, c={d['c']}, phi={d['phi']:g}:",
        f"  channel {d['channel_description']}; weight (w_e, w_de) = {tuple(d['weight'])}",
        f"  certified gamma = {d['gamma']:.6g} [rad/s^2 per unit |x|] (stage 1 {d['gamma_opt']:.6g}, "
        f"ceiling 1/||G||_inf {d['ceiling']:.6g}); unit-free margin {d['lmi_margin']:.3g}; "
        f"Hurwitz: {d['hurwitz']}",
    ])
