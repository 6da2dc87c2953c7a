"""The LMI report of ``ptsmc lmi`` and ``reproduce``: the paper's LMI, its relaxation, the design.

One JSON-ready object (:func:`lmi_summary`) and its human summary (:func:`format_summary`), so the
command line and :mod:`ptsmc.reproduce` print and store the same numbers.
"""

from __future__ import annotations

import numpy as np

from ptsmc.control.controllers import ProposedController
from ptsmc.errors import InputError
from ptsmc.model.plant import Plant

__all__ = ["lmi_summary", "format_summary"]


def lmi_summary(law: ProposedController, plant: Plant, eps: float = 1e-6,
                solver: str = "cvxopt") -> dict:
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

    Returns
    -------
    dict
        ``paper``, ``paper_free_X`` and ``design`` (:meth:`to_dict` of the results); "A" and "P"
        of ``design`` are the certificate's binding vertex matrix and Lyapunov matrix,
        "lmi_max_eig" the largest eigenvalue of the eq. (61) block there.

    Raises
    ------
    LMIInfeasible
        The design has no certificate.
    InputError
        Invalid eps, solver, law or plant.
    """
    from ptsmc.analysis.lmi_design import certify_boundary_layer
    from ptsmc.analysis.lmi_paper import paper_lmi, paper_lmi_free_X

    if not isinstance(law, ProposedController):
        raise InputError(f"law must be a ProposedController, got {type(law).__name__}")
    if not isinstance(plant, Plant):
        raise InputError(f"plant must be a Plant, got {type(plant).__name__}")
    paper = paper_lmi(kp_structure=True, kp=law.kp, eps=eps, solver=solver)
    free = paper_lmi_free_X(eps=eps, solver=solver)
    cert = certify_boundary_layer(law.kp, law.h, law.c, law.phi, plant.inertia_bounds(), eps=eps,
                                  solver=solver)
    return {"paper": paper.to_dict(), "paper_free_X": free.to_dict(), "design": cert.to_dict()}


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
    return "\n".join([
        f"Paper LMI (64)-(65), X = P K with K = [[0,0],[Kp,0]], Kp = diag{tuple(p['kp'])}:",
        f"  solver status: claimed={p['status']} problem={p['problem_status']} "
        f"primal={p['primal_status']}; beta={_fmt(p['beta'])}",
        f"  {p['reason'] or 'certified'}",
        "Paper LMI with X free (relaxation):",
        f"  status {f['status']}; beta={_fmt(f['beta'])} (floor eps={eps:g}); "
        f"K proportional: {f['proportional']}; max |K| = {_fmt(kmax)}",
        f"Boundary-layer design (polytopic descriptor LMI over the Assumption 1 box), "
        f"kp={d['kp']}, h={d['h']}, c={d['c']}, phi={d['phi']:g}:",
        f"  certified gamma = {d['gamma']:.6g} (solver optimum {d['gamma_opt']:.6g}); "
        f"max eig of eq. (61) block = {d['lmi_max_eig']:.3g}; Hurwitz: {d['hurwitz']}",
    ])
