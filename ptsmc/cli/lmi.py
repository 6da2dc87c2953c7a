"""``python -m ptsmc lmi``: the paper's LMI, its free-X relaxation and the verified design."""

from __future__ import annotations

import json

import numpy as np

__all__ = ["add_lmi_command", "register", "lmi_summary"]


def lmi_summary(eps: float = 1e-6, solver: str = "cvxopt", kp=(5.0, 5.0), h=(55.0, 55.0),
                c=(5.0, 5.0), phi: float = 0.05, bounds=None) -> dict:
    """The JSON object of ``ptsmc lmi --json``: ``paper``, ``paper_free_X`` and ``design``.

    ``paper["status"]`` is "infeasible" when the solver's problem status is (its claimed word is
    ``solver_claimed_status``) and ``paper["infeasibility_proof"]`` is the solver-independent
    proof (eigenvector argument and a numpy-checked dual certificate). ``design`` certifies the
    given gains with :func:`ptsmc.analysis.lmi_design.certify_boundary_layer` in the acceleration
    channel ``B = [0; I]`` (named in ``design["channel"]``), unweighted; "A" and "P" are the
    binding vertex matrix and the Lyapunov matrix in unscaled coordinates, "lmi_max_eig" the
    largest eigenvalue of the Schur block ``[[PA + A^TP + I, PB], [B^TP, -I/gamma^2]]`` there.
    ``bounds`` is the Assumption 1 box (default: that of the packaged Table 2 plant).

    Raises
    ------
    LMIInfeasible
        The design has no certificate.
    ValueError
        Invalid eps, solver or gains.
    """
    from ptsmc.analysis.lmi_design import certify_boundary_layer
    from ptsmc.analysis.lmi_paper import paper_lmi, paper_lmi_free_X
    from ptsmc.model.plant import load_plant

    if bounds is None:
        bounds = load_plant().inertia_bounds()
    paper = paper_lmi(kp_structure=True, kp=kp, eps=eps, solver=solver)
    free = paper_lmi_free_X(eps=eps, solver=solver)
    cert = certify_boundary_layer(kp, h, c, phi, bounds, eps=eps, solver=solver)
    return {"paper": paper.to_dict(), "paper_free_X": free.to_dict(), "design": cert.to_dict()}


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
