"""The LMI report of ``ptsmc lmi`` and ``reproduce``: the paper's LMI, its relaxation, the design.

:func:`lmi_summary` is the full object (``ptsmc lmi --json``: every matrix at full precision,
for re-checking the certificates). :func:`lmi_record` is the part ``reproduce`` stores in
``data/results/lmi.json``, each number at a precision that reruns reproduce byte for byte on any
machine (:data:`PRECISION` says which). :func:`format_summary` is the human summary of either.
"""

from __future__ import annotations

import math

import numpy as np

from ptsmc._util.validate import instance
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import ProposedController
from ptsmc.problem.plant import Plant

__all__ = ["lmi_summary", "lmi_record", "format_summary", "PRECISION"]

#: what ``data/results/lmi.json`` stores, and at which precision (stored in the file too)
PRECISION = {
    "exact": "the gains, B, W, the inertia vertices, the eigenvalues of A_new (closed form) and "
             "the Farkas certificate Z, W, u (closed form, ptsmc.analysis.lmi.paper."
             "diagonal_kp_certificate): written as computed, the same on every machine",
    "numpy, 10 significant digits": "the vertex loops A(M), the H-infinity ceilings, eq. (49) "
                                    "on an eigenvector (numpy only, no solver); the numpy check "
                                    "of the Farkas certificate is stored as valid / tol",
    "solver, 4 significant digits": "gamma, gamma_opt, beta and the diagonal of the free-X K "
                                    "(cvxopt's interior point: about 1e-15 relative between "
                                    "machines and BLAS thread counts here)",
    "solver, 3 significant digits": "the certificate's margins lmi_max_eig, lmi_margin, "
                                    "finsler_max_eig (about 1e-6 relative)",
    "solver, as a power-of-ten bound": "the free-X K's off-diagonal entries relative to its "
                                       "diagonal, and the residual of cvxopt's Farkas ray",
    "not stored": "the solver's matrices P, G and the full K, and the entries of cvxopt's "
                  "Farkas ray: they differ between machines by up to 1e-5 relative (any of "
                  "them is a valid certificate). ptsmc lmi --json prints them in full",
}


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
        solver-independent proof (the eigenvector argument; the Farkas certificate Z, W, u itself
        with the LMI's data and how it is formed, so that it can be re-checked from the JSON
        alone; and cvxopt's own Farkas ray checked by the same code). ``design`` is the
        boundary-layer certificate in the acceleration channel ``B = [0; I]`` (named in
        ``design["channel"]``), unweighted, in unscaled coordinates: "A" and "P" are the binding
        vertex matrix and the Lyapunov matrix, "lmi_max_eig" the largest eigenvalue of the Schur
        block ``[[PA + A^TP + I, PB], [B^TP, -I/gamma^2]]`` there.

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
        raise InputTypeError(f"law must be a ProposedController, got {type(law).__name__}")
    instance(plant, Plant, "plant")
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


def _sig(x, digits: int):
    """``x`` (a number, or nested lists of numbers) rounded to ``digits`` significant digits."""
    if isinstance(x, list | tuple | np.ndarray):
        return [_sig(v, digits) for v in x]
    if x is None or isinstance(x, bool):
        return x
    x = float(x)
    if x == 0.0 or not math.isfinite(x):
        return x
    return float(f"{x:.{digits}g}")


def _pow10(x: float) -> float:
    """Return the least power of ten above ``|x|`` (0 for 0): a bound stable under rounding noise."""
    x = abs(float(x))
    return 10.0 ** math.ceil(math.log10(x)) if x > 0 else 0.0


def lmi_record(out: dict) -> dict:
    """Return the part of :func:`lmi_summary` that ``reproduce`` stores, at a stated precision.

    The solver's numbers differ between machines and BLAS thread counts (its matrices by up to
    1e-5 relative): stored in full, ``data/results/lmi.json`` would change on every machine.
    Every number here is at the precision of :data:`PRECISION` (stored as ``precision``), at
    which it is the same everywhere; what the solver alone determines beyond that is not
    stored (``ptsmc lmi --json`` prints it).

    Parameters
    ----------
    out : dict
        From :func:`lmi_summary`.

    Returns
    -------
    dict
        ``precision``, ``paper``, ``paper_free_X``, ``design`` (JSON-ready).

    Raises
    ------
    InputError
        ``out`` lacks a part of :func:`lmi_summary`'s object.
    """
    try:
        p, f, d = out["paper"], out["paper_free_X"], out["design"]
    except (KeyError, TypeError):
        raise InputError("out must be the object of lmi_summary (paper, paper_free_X, design)") \
            from None
    words = ("structure", "kp", "status", "solver_claimed_status", "problem_status",
             "primal_status", "proportional", "reason")
    paper = {k: p[k] for k in words}
    paper["beta"] = _sig(p["beta"], 4)
    proof = p.get("infeasibility_proof")
    if proof is not None:
        cert = dict(proof["certificate"])
        cert["check"] = {"valid": cert["check"]["valid"], "tol": cert["check"]["tol"]}
        paper["infeasibility_proof"] = {
            "argument": proof["argument"], "eigenvalues": proof["eigenvalues"],
            "trace_A": proof["trace_A"],
            "eq49_on_eigenvector": _sig(proof["eq49_on_eigenvector"], 10), "certificate": cert}
        sd = proof.get("solver_dual")
        if sd is not None:
            paper["infeasibility_proof"]["solver_dual"] = {
                "valid": sd["valid"], "tol": sd["tol"], "residual_below": _pow10(sd["residual"]),
                "note": sd["note"]}
    free = {k: f[k] for k in ("structure", "status", "solver_claimed_status", "problem_status",
                              "primal_status", "proportional", "reason")}
    free["beta"] = _sig(f["beta"], 4)
    free["gamma"] = _sig(f["gamma"], 4)
    if f["K"] is not None:
        K = np.asarray(f["K"], float)
        diag = np.diag(K)
        free["K_diagonal"] = _sig(diag.tolist(), 4)
        free["K_offdiagonal_over_diagonal_below"] = _pow10(
            np.abs(K - np.diag(diag)).max() / np.abs(diag).min())
        free["K_is"] = ("about K_diagonal times I: a uniform damping of every state, the "
                        "kinematic rows included, which no torque can produce; not [[0, 0], "
                        "[Kp, 0]]")
    design = {k: d[k] for k in ("kp", "h", "c", "phi", "channel", "channel_description", "B",
                                "weight", "W", "coordinates", "M_vertices", "hurwitz", "status",
                                "status_stage1", "backoff")}
    design.update({"gamma": _sig(d["gamma"], 4), "gamma_opt": _sig(d["gamma_opt"], 4),
                   "ceiling": _sig(d["ceiling"], 10),
                   "vertex_ceilings": _sig(d["vertex_ceilings"], 10),
                   "A_vertices": _sig(d["A_vertices"], 10),
                   "lmi_max_eig": _sig(d["lmi_max_eig"], 3),
                   "lmi_margin": _sig(d["lmi_margin"], 3),
                   "finsler_max_eig": _sig(d["finsler_max_eig"], 3)})
    return {"precision": PRECISION, "paper": paper, "paper_free_X": free, "design": design}


def _fmt(x) -> str:
    return "none" if x is None else f"{x:.6g}"


def format_summary(out: dict, eps: float = 1e-6) -> str:
    """Return the human summary of :func:`lmi_summary`'s (or :func:`lmi_record`'s) object.

    Parameters
    ----------
    out : dict
        As returned by :func:`lmi_summary` or :func:`lmi_record`.
    eps : float
        The margin it was solved with (printed as the floor of beta).

    Returns
    -------
    str
        Several lines, with 4 significant digits for the solver's numbers.
    """
    p, f, d = out["paper"], out["paper_free_X"], out["design"]
    K = f.get("K_diagonal")
    if K is None and f.get("K") is not None:
        K = np.diag(np.asarray(f["K"], float)).tolist()
    proof = p.get("infeasibility_proof")
    lines = [
        f"Paper LMI (64)-(65) with X = P K, K = [[0,0],[Kp,0]] (our reading; (64) has X free), "
        f"Kp = diag{tuple(p['kp'])}: {p['status']}",
        f"  solver: claimed={p['solver_claimed_status']} problem={p['problem_status']} "
        f"primal={p['primal_status']}; beta={_fmt(p['beta'])}",
    ]
    if proof is not None:
        chk = proof["certificate"]["check"]
        lines.append(f"  proof without the solver: A_new has eigenvalues on the imaginary axis "
                     f"(trace {proof['trace_A']:.3g}); Farkas certificate (Z, W, u in the JSON) "
                     f"valid: {chk['valid']} (tol {chk['tol']:g})")
        if "solver_dual" in proof:
            sd = proof["solver_dual"]
            lines.append(f"  cvxopt's Farkas ray checked in numpy: valid {sd['valid']} "
                         f"(tol {sd['tol']:g})")
    free_K = ("none" if K is None else
              f"about {np.mean(K):.4g} I (every diagonal entry, the kinematic rows included)")
    return "\n".join(lines + [
        "Paper LMI with X free (relaxation):",
        f"  status {f['status']}; beta={f['beta']:.4g} (floor eps={eps:g}); "
        f"K proportional: {f['proportional']}; K = P^-1 X is {free_K}",
        f"Boundary-layer certificate (polytopic descriptor LMI over the Assumption 1 box), "
        f"kp={d['kp']}, h={d['h']}, c={d['c']}, phi={d['phi']:g}:",
        f"  channel {d['channel_description']}; weight (w_e, w_de) = {tuple(d['weight'])}",
        f"  certified gamma = {d['gamma']:.4g} [rad/s^2 per unit |x|] (stage 1 "
        f"{d['gamma_opt']:.4g}, ceiling 1/||G||_inf {d['ceiling']:.4g}); unit-free margin "
        f"{d['lmi_margin']:.3g}; Hurwitz: {d['hurwitz']}",
    ])
