"""``python -m ptsmc lmi``: the paper's LMI, its free-X relaxation and the verified design."""

from __future__ import annotations

import json

import numpy as np

__all__ = ["add_lmi_command", "register", "lmi_summary"]


def lmi_summary(eps: float = 1e-6, solver: str = "cvxopt", kp=(5.0, 5.0), h=(55.0, 55.0),
                c=(5.0, 5.0), phi: float = 0.05) -> dict:
    """The JSON object of ``ptsmc lmi --json``: ``paper``, ``paper_free_X`` and ``design``.

    ``design`` certifies the given gains (Remark 3 by default) with
    :func:`ptsmc.lmi.certify_boundary_layer`; "A" and "P" are the certificate's binding vertex
    matrix and Lyapunov matrix, "lmi_max_eig" the largest eigenvalue of the eq. (61) block there.

    Every argument is validated before the first solve, the gains by the same rules as
    ``gains.toml`` (:class:`~ptsmc.control.controllers.ProposedController`: kp >= 0, h >= 0,
    c > 0, phi > 0). Each solve is bounded in iterations and wall time
    (:func:`ptsmc.analysis.sdp.solve`).

    Raises
    ------
    LMIInfeasible
        The design has no certificate.
    SolverError
        A solve ran out of its iteration or time budget; the message names the problem.
    ValueError
        Invalid eps, solver or gains.
    """
    from ptsmc.analysis.lmi_design import certify_boundary_layer
    from ptsmc.analysis.lmi_paper import paper_lmi, paper_lmi_free_X
    from ptsmc.analysis.sdp import check_eps, check_solver
    from ptsmc.control.controllers import ProposedController
    from ptsmc.errors import SolverError

    eps = check_eps(eps)
    solver = check_solver(solver)
    law = ProposedController(kp=kp, h=h, c=c, phi=phi)  # the gains.toml rules, before solving
    kp, h, c, phi = law.kp, law.h, law.c, law.phi
    parts = {}
    for key, what, run in [
            ("paper", "paper LMI (64)-(65) with K = [[0,0],[Kp,0]]",
             lambda: paper_lmi(kp_structure=True, kp=kp, eps=eps, solver=solver)),
            ("paper_free_X", "paper LMI with X free",
             lambda: paper_lmi_free_X(eps=eps, solver=solver)),
            ("design", "boundary-layer design",
             lambda: certify_boundary_layer(kp, h, c, phi, eps=eps, solver=solver))]:
        try:
            parts[key] = run().to_dict()
        except SolverError as exc:
            raise SolverError(f"{what}, eps = {eps:g}: {exc}") from None
    return parts


def _fmt(x) -> str:
    return "none" if x is None else f"{x:.6g}"


def _handler(args) -> int:
    from ptsmc.cli.main import parse_pair

    kp = parse_pair(args.kp, "--kp")
    h = parse_pair(args.h, "--h")
    c = parse_pair(args.c, "--c")
    out = lmi_summary(eps=args.eps, solver=args.solver, kp=kp, h=h, c=c, phi=args.phi)
    if args.json:
        print(json.dumps(out))
        return 0
    print(format_summary(out, eps=args.eps))
    return 0


def format_summary(out: dict, eps: float = 1e-6) -> str:
    """Human summary of :func:`lmi_summary`'s object (printed by ``lmi`` and ``reproduce``)."""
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


def add_lmi_command(subparsers) -> None:
    """Add the ``lmi`` sub-command to an argparse ``subparsers`` object."""
    s = subparsers.add_parser("lmi", help="paper LMI audit and verified boundary-layer design")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--eps", type=float, default=1e-6, help="strictness margin (> 0)")
    s.add_argument("--solver", default="cvxopt", help="picos solver (default cvxopt)")
    s.add_argument("--kp", default="5,5", help="KP1,KP2 (default 5,5)")
    s.add_argument("--h", default="55,55", help="H1,H2 (default 55,55)")
    s.add_argument("--c", default="5,5", help="C1,C2 (default 5,5)")
    s.add_argument("--phi", type=float, default=0.05, help="boundary layer (default 0.05)")
    s.set_defaults(func=_handler)


#: ``ptsmc.cli`` calls ``register(subparsers)`` for each module of its ``_EXTENSIONS``.
register = add_lmi_command
